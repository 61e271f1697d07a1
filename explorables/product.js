// The quaternion product (chapters/quaternions.md): p and q from axis and angle, q = [cos(t/2), sin(t/2) n]
// (scalar first, Hamilton product); the body turned by pq and by qp, side by side.
(function () {
  "use strict";
  const R = window.RotMath, E = window.RotlibExplorables;
  function quatOf(ex, name) {
    const axis = [0, 1, 2].map((i) => ex.controls[`${name}${i}`].get());
    if (R.norm(axis) < 1e-9) { return { q: [1, 0, 0, 0], axis: null }; }
    return { q: R.axisAngleToQuat(axis, R.radians(ex.controls[`${name}angle`].get())), axis };
  }
  E.register("product", {
    defaults: { p: [1, 0, 0, 90], q: [0, 1, 0, 90] },
    presets: [{ label: "90° about x and 90° about y", state: { p: [1, 0, 0, 90], q: [0, 1, 0, 90] } },
      { label: "Same axis: they commute", state: { p: [0, 0, 1, 60], q: [0, 0, 1, 45] } }],
    build(ex) {
      ex.left = ex.view({ size: 260, extent: 1.3, label: "The body turned by pq", caption: "pq (q first, then p about the fixed axes)" });
      ex.right = ex.view({ size: 260, extent: 1.3, label: "The body turned by qp", caption: "qp (p first, then q)" });
      for (const [a, b] of [[ex.left, ex.right], [ex.right, ex.left]]) {
        const turn = a.turnByScreen.bind(a);
        a.turnByScreen = (...args) => { turn(...args); b.camera = a.camera; ex.update("view"); };
      }
      ex.presetButtons((state) => {
        for (const name of ["p", "q"]) { if (state[name]) { state[name].forEach((x, i) => ex.controls[i < 3 ? `${name}${i}` : `${name}angle`].set(x)); } }
      });
      for (const name of ["p", "q"]) {
        const g = ex.group(`${name}: axis (normalized) and angle`);
        ["x", "y", "z"].forEach((c, i) => ex.slider(`${name}${i}`, `${name} axis ${c}`, { min: -1, max: 1, step: 0.01, value: ex.state[name][i], unit: "", parent: g }));
        ex.slider(`${name}angle`, `${name} angle`, { value: ex.state[name][3], parent: g });
      }
    },
    update(ex) {
      const p = quatOf(ex, "p"), q = quatOf(ex, "q");
      const pq = R.quatMul(p.q, q.q), qp = R.quatMul(q.q, p.q);
      for (const [view, quat] of [[ex.left, pq], [ex.right, qp]]) {
        view.clear();
        view.frame(R.identity(), { dashed: true, faint: true });
        view.frame(R.quatToMatrix(quat), { name: "B" });
      }
      ex.table("quats", "Quaternions [w, x, y, z]", [p.q, q.q, pq, qp], { digits: 4, header: ["w", "x", "y", "z"], rowHeader: ["p", "q", "pq", "qp"] });
      const between = R.quatDistance(pq, qp);
      ex.value("between", "Angle between the rotations pq and qp", E.deg(between, 2));
      const missing = [p, q].some((x) => !x.axis);
      ex.say((missing ? "An axis of length zero stands for no rotation. " : "") +
        `pq = [${pq.map((x) => E.fmt(x, 3)).join(", ")}], qp = [${qp.map((x) => E.fmt(x, 3)).join(", ")}]: ` +
        (between < 1e-9 ? "they are equal, p and q commute." : `they differ by a rotation of ${E.deg(between, 1)}.`));
    },
  });
})();
