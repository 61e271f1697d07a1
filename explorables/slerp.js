// Slerp against the rest (chapters/interpolation.md): two key orientations (Z-Y-X angles, intrinsic), and
// the path between them by slerp, by nlerp, and by interpolating the Euler angles linearly; the trail of the
// body's x axis on the sphere and the angular speed over t. Short or long way: the sign of q0 . q1.
(function () {
  "use strict";
  const R = window.RotMath, E = window.RotlibExplorables;
  const SAMPLES = 60;
  const METHODS = [["slerp", "slerp", "rx-c-z"], ["nlerp", "nlerp", "rx-c-o"], ["euler", "Euler angles, linear", "rx-c-p"]];
  function keys(ex) {
    const start = [0, 1, 2].map((i) => R.radians(ex.controls[`s${i}`].get())), end = [0, 1, 2].map((i) => R.radians(ex.controls[`e${i}`].get()));
    const q0 = R.matrixToQuat(R.eulerToMatrix(start, "ZYX")), q1raw = R.matrixToQuat(R.eulerToMatrix(end, "ZYX"));
    // Equal keys have no long way (a full turn about an undefined axis): then the short way is used.
    const same = R.quatDistance(q0, q1raw) < 1e-9;
    const dot = R.quatDot(q0, q1raw), long = ex.controls.way.get() === "long" && !same;
    const flip = long ? dot >= 0 : dot < 0;
    return { start, end, q0, q1raw, dot, q1: flip ? q1raw.map((x) => -x) : q1raw, long, same };
  }
  function at(k, t) {
    return {
      slerp: R.quatToMatrix(R.slerpArc(k.q0, k.q1, t)),
      nlerp: R.quatToMatrix(R.nlerp(k.q0, k.q1, t, false)),
      euler: R.eulerToMatrix(k.start.map((a, i) => a + t * (k.end[i] - a)), "ZYX"),
    };
  }
  E.register("slerp", {
    defaults: { start: [0, 0, 0], end: [150, 40, 60], way: "short" },
    presets: [{ label: "Big turn", state: { start: [0, 0, 0], end: [150, 40, 60] } }, { label: "Near the lock", state: { start: [-60, 80, 0], end: [60, 80, 0] } }],
    build(ex) {
      ex.v = ex.view({ size: 300, extent: 1.35, elevation: 25, azimuth: -50, label: "Trails of the body x axis on the unit sphere for the three methods" });
      ex.plot = E.svgEl("svg", { viewBox: "0 0 300 170", class: "rx-view rx-plot", role: "img", "aria-label": "Angular speed over t for the three methods" });
      ex.figures.append(E.el("figure", { class: "rx-figure" }, ex.plot, E.el("figcaption", { text: "Angular speed (degrees per unit t) over t: slerp blue (solid), nlerp amber (dashed), Euler angles purple" })));
      ex.presetButtons((state) => {
        if (state.start) { state.start.forEach((a, i) => ex.controls[`s${i}`].set(a)); }
        if (state.end) { state.end.forEach((a, i) => ex.controls[`e${i}`].set(a)); }
        if (state.way) { ex.controls.way.set(state.way); }
      });
      ex.slider("t", "t, from start (0) to end (1)", { min: 0, max: 1, step: 0.01, value: 0.5, unit: "" });
      ex.button("Play t from 0 to 1", () => ex.animate(3000, (u) => { ex.controls.t.set(u); ex.update("play"); }, () => ex.announce()));
      ex.select("way", "Way round", [["short", "short way (q0 · q1 ≥ 0)"], ["long", "long way (q0 · q1 < 0)"]], ex.state.way);
      for (const [prefix, name, values] of [["s", "Start", ex.state.start], ["e", "End", ex.state.end]]) {
        const g = ex.group(`${name} orientation: Z-Y-X angles (intrinsic)`);
        ["α, yaw", "β, pitch", "γ, roll"].forEach((label, i) => ex.slider(`${prefix}${i}`, `${name.toLowerCase()} ${label}`, { min: i === 1 ? -90 : -180, max: i === 1 ? 90 : 180, value: values[i], parent: g }));
      }
    },
    update(ex) {
      const k = keys(ex), t = ex.controls.t.get();
      const v = ex.v;
      v.clear();
      v.sphere(1);
      const trails = { slerp: [], nlerp: [], euler: [] }, frames = [];
      for (let i = 0; i <= SAMPLES; i++) {
        const f = at(k, i / SAMPLES);
        frames.push(f);
        for (const m of Object.keys(trails)) { trails[m].push(R.column(f[m], 0)); }
      }
      for (const [m, , cls] of METHODS) { v.depthPolyline(trails[m], `${cls} ${m === "slerp" ? "" : "rx-thin"}${m === "nlerp" ? " rx-dashed" : ""}`); }
      const now = at(k, t);
      v.frame(now.slerp, { length: 1, name: "" });
      for (const [m, , cls] of METHODS) {
        const [x, y] = v.project(R.column(now[m], 0));
        v.add(E.svgEl("circle", { cx: x.toFixed(2), cy: y.toFixed(2), r: 5, class: cls }));
      }
      drawSpeeds(ex.plot, frames, t);
      const qs = R.slerpArc(k.q0, k.q1, t), qn = R.nlerp(k.q0, k.q1, t, false);
      ex.table("quats", "Quaternions [w, x, y, z] (q1 with the sign the chosen way needs)", [k.q0, k.q1, qs, qn],
        { digits: 4, header: ["w", "x", "y", "z"], rowHeader: ["q0", "q1", "slerp(t)", "nlerp(t)"] });
      ex.table("euler", "Euler path at t: R(lerp of the Z-Y-X angles)", now.euler, { digits: 4 });
      const total = R.quatDistance(k.q0, k.q1);
      const arc = 2 * 2 * Math.atan2(R.norm(k.q0.map((x, i) => x - k.q1[i])), R.norm(k.q0.map((x, i) => x + k.q1[i])));
      ex.value("dot", "q0 · q1 (as used)", E.fmt(R.quatDot(k.q0, k.q1), 4));
      ex.value("turned", "Angle turned from start to end along this path", E.deg(arc, 2));
      ex.say((k.same ? "The two keys are the same orientation, so there is no long way round. " : "") + `t = ${E.fmt(t, 2)}, ${k.long ? "long" : "short"} way: slerp turns ${E.deg(arc, 1)} at a constant speed ` +
        `(the rotation between the keys is ${E.deg(total, 1)}); nlerp and the Euler path arrive at the same end at uneven speeds.`);
    },
  });
  function drawSpeeds(svg, frames, t) {
    svg.replaceChildren();
    const W = 300, H = 170, left = 44, bottom = 150, top = 12, right = 290;  // (left: room for "374°" at a phone's larger labels)
    const speeds = {};
    let max = 1;
    for (const [m] of METHODS) {
      speeds[m] = [];
      for (let i = 0; i < SAMPLES; i++) {
        const s = R.degrees(R.geodesicDistance(frames[i][m], frames[i + 1][m])) * SAMPLES;
        speeds[m].push(s);
        max = Math.max(max, s);
      }
    }
    max *= 1.1;
    const X = (u) => left + (right - left) * u, Y = (s) => bottom - (bottom - top) * s / max;
    svg.append(E.svgEl("line", { x1: left, y1: bottom, x2: right, y2: bottom, class: "rx-grid" }));
    svg.append(E.svgEl("line", { x1: left, y1: top, x2: left, y2: bottom, class: "rx-grid" }));
    for (const [text, x, y, anchor] of [["0", left + 4, bottom + 16, "middle"], ["1", right, bottom + 16, "middle"], ["t", (left + right) / 2, bottom + 16, "middle"],
      [`${max.toFixed(0)}°`, left - 3, top + 8, "end"], ["0°", left - 3, bottom - 4, "end"]]) {
      const el = E.svgEl("text", { x, y, class: "rx-label", "text-anchor": anchor });
      el.textContent = text;
      svg.append(el);
    }
    for (const [m, , cls] of METHODS) {
      const d = speeds[m].map((s, i) => `${i ? "L" : "M"}${X((i + 0.5) / SAMPLES).toFixed(1)} ${Y(s).toFixed(1)}`).join("");
      svg.append(E.svgEl("path", { d, class: `${cls}${m === "nlerp" ? " rx-dashed" : ""}`, fill: "none", "stroke-width": m === "slerp" ? 3 : 2 }));
    }
    svg.append(E.svgEl("line", { x1: X(t), y1: top, x2: X(t), y2: bottom, class: "rx-line rx-thin rx-dashed" }));
  }
})();
