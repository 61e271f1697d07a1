// Frame explorer (chapters/rotation_matrices.md): {B} turned against {A} by Z-Y-X angles or by dragging.
// A_R_B = Rz(alpha) Ry(beta) Rx(gamma) (intrinsic "ZYX"); its columns are B's axes written in {A}.
(function () {
  "use strict";
  const R = window.RotMath, E = window.RotlibExplorables;
  const NAMES = [["alpha", "α, yaw about z"], ["beta", "β, pitch about y′"], ["gamma", "γ, roll about x″"]];
  E.register("frame", {
    defaults: { angles: [30, 0, 0], point: [1.732, 1, 0] },
    presets: [{ label: "Slides: 30° about z", state: { angles: [30, 0, 0] } }, { label: "Identity", state: { angles: [0, 0, 0] } }],
    note: "Angles in degrees (the rotation itself is computed in radians). Drag the figure, or focus it and use the arrow keys, to turn {B}; hold Shift while dragging to turn the view instead.",
    build(ex) {
      ex.v = ex.view({ size: 320, extent: 2.0, elevation: 25, azimuth: -60, label: "Frame A dashed and frame B solid, with the point P" });
      // A drag or an arrow key turns {B} about a screen axis; the angles shown (to 0.001°) then define {B}.
      const turnB = (axis, angle) => {
        const current = R.eulerToMatrix(NAMES.map(([k]) => R.radians(ex.controls[k].get())), "ZYX");
        R.matrixToEuler(R.matMul(R.axisAngleToMatrix(axis, angle), current), "ZYX").forEach((a, i) => ex.controls[NAMES[i][0]].set(R.degrees(a)));
        ex.update("drag");
      };
      ex.v.onTurn = turnB;
      const original = ex.v.pointerMove.bind(ex.v);
      ex.v.pointerMove = (e) => { ex.v.onTurn = e.shiftKey ? null : turnB; original(e); ex.v.onTurn = turnB; };
      ex.presetButtons((state) => {
        if (state.angles) { state.angles.forEach((a, i) => ex.controls[NAMES[i][0]].set(a)); }
        if (state.point) { state.point.forEach((p, i) => ex.controls[`p${i}`].set(p)); }
      });
      const angles = ex.group("A_R_B = Rz(α) Ry(β) Rx(γ), intrinsic Z-Y-X");
      NAMES.forEach(([key, label], i) => ex.slider(key, label, { min: key === "beta" ? -90 : -180, max: key === "beta" ? 90 : 180, value: ex.state.angles[i], parent: angles }));
      const point = ex.group("Point P, fixed in {B} (B-coordinates)");
      ["x", "y", "z"].forEach((c, i) => ex.slider(`p${i}`, `${c}_B`, { min: -2, max: 2, step: 0.01, value: ex.state.point[i], unit: "", parent: point }));
    },
    update(ex, reason) {
      const M = R.eulerToMatrix(NAMES.map(([k]) => R.radians(ex.controls[k].get())), "ZYX"), bP = [0, 1, 2].map((i) => ex.controls[`p${i}`].get()), aP = R.matVec(M, bP);
      const v = ex.v;
      v.clear();
      v.frame(R.identity(), { length: 1.5, name: "A", dashed: true });
      v.frame(M, { length: 1.5, name: "B" });
      v.line([0, 0, 0], aP, "rx-line rx-c-p rx-thin rx-dashed");
      v.arrow([0, 0, 0], aP, "rx-c-p", "P");
      ex.table("matrix", "A_R_B (columns: x_B, y_B, z_B in {A})", M, { digits: 4 });
      ex.readouts.querySelectorAll('[data-out="matrix"]').forEach((td) => td.classList.add(`rx-col-${td.dataset.j}`));
      const cosines = M.map((row) => row.map((c) => R.degrees(Math.acos(Math.max(-1, Math.min(1, c))))));
      ex.table("cosines", "Direction angles: angle between row axis of {A} and column axis of {B}", cosines,
        { digits: 1, unit: "°", header: ["x_B", "y_B", "z_B"], rowHeader: ["x_A", "y_A", "z_A"] });
      ex.table("point", "P in {B} and in {A} (A_P = A_R_B B_P)", [bP, aP], { digits: 3, rowHeader: ["B_P", "A_P"], header: ["x", "y", "z"] });
      const { axis, angle } = R.matrixToAxisAngle(M);
      const [a, b, c] = NAMES.map(([k]) => ex.controls[k].get());
      ex.say(`{B} is {A} turned by yaw ${E.fmt(a, 1)}°, pitch ${E.fmt(b, 1)}°, roll ${E.fmt(c, 1)}° (Z-Y-X, intrinsic): ` +
        `${E.deg(angle)} about the axis (${axis.map((x) => E.fmt(x, 2)).join(", ")}). ` +
        `P is (${aP.map((x) => E.fmt(x, 2)).join(", ")}) in {A}.`);
    },
  });
})();
