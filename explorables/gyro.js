// Integrating a gyroscope (chapters/angular_velocity.md): the chapter's tumble R_true(t) = Rz(a(t)) Ry(b(t)) Rx(c(t))
// with a = 0.4 t + 0.6 sin 0.7t, b = 0.5 sin(0.9t + 0.4), c = 0.8 sin 1.3t; the gyro reads its body rates
// (R^T R' = [w_B]x) at the middle of each step. The reader picks the integrator (eq-euler-step, eq-exp-step, with
// or without renormalizing), the step and the frame, and watches the estimate leave the rotations
// (max |R^T R - I|) and drift from the truth (the angle between them), as RotMath.integrateAngularVelocity
// (a port of rotlib.integrate_angular_velocity) computes it.
(function () {
  "use strict";
  const R = window.RotMath, E = window.RotlibExplorables;
  const DURATION = 60, COLUMNS = 120, FLOOR = 1e-16, LONGEST = 1.35;
  const SCHEMES = {  // name: [label, representation, method, renormalize]
    euler: ["Euler on R: R + Δt R[ω]×", "matrix", "euler", false],
    "gram-schmidt": ["Euler on R, then Gram–Schmidt", "matrix", "euler", true],
    quaternion: ["Euler on q, then q / |q|", "quat", "euler", true],
    exp: ["Exponential step: R exp(Δt[ω]×)", "matrix", "exp", false],
  };
  const FRAMES = {  // name: [label, frame passed to the integrator, rates fed to it, in a sentence]
    body: ["body: ω_B, the step on the right", "body", "body", "in the body frame"],
    world: ["world: ω = R ω_B, step on the left", "world", "world", "in the world frame"],
    slip: ["wrong: body rates as world rates", "world", "body", "with the body rates used as world rates"],
  };
  const angles = (t) => [0.4 * t + 0.6 * Math.sin(0.7 * t), 0.5 * Math.sin(0.9 * t + 0.4), 0.8 * Math.sin(1.3 * t)];
  const truth = (t) => R.eulerToMatrix(angles(t), "ZYX");
  // omega_B of the Z-Y-X path (the chapter's SymPy formula): [c' - a' sin b, b' cos c + a' cos b sin c, a' cos b cos c - b' sin c]
  function bodyRate(t) {
    const [, b, c] = angles(t), da = 0.4 + 0.42 * Math.cos(0.7 * t), db = 0.45 * Math.cos(0.9 * t + 0.4), dc = 1.04 * Math.cos(1.3 * t);
    const sb = Math.sin(b), cb = Math.cos(b), sc = Math.sin(c), cc = Math.cos(c);
    return [dc - da * sb, db * cc + da * cb * sc, da * cb * cc - db * sc];
  }
  const stepCount = (dt) => Math.floor(DURATION / dt + 1e-9);
  const stepAt = (t, dt) => Math.min(stepCount(dt), Math.floor(t / dt + 1e-9));
  // The gyro's readings over the whole 60 s for one step and one kind of rate (body, or world ω = R ω_B), kept
  // for the last few steps: the body rates serve the body frame and the mistake alike, and every integrator.
  const readings = new Map();
  function rates(dt, which) {
    const key = `${dt} ${which}`;
    if (!readings.has(key)) {
      const omega = [];
      for (let k = 0, n = stepCount(dt); k < n; k++) {
        const mid = (k + 0.5) * dt, wB = bodyRate(mid);
        omega.push(which === "world" ? R.matVec(truth(mid), wB) : wB);
      }
      readings.set(key, omega);
      if (readings.size > 4) { readings.delete(readings.keys().next().value); }
    }
    return readings.get(key);
  }
  // The run for one choice of integrator, frame and step: every step's state from one call of the integrator,
  // packed (9 or 4 numbers a step), and COLUMNS + 1 samples of it measured for the trails and the plot.
  const asMatrix = (state, kind) => (kind === "quat" ? R.quatToMatrix(state) : state);
  function run(scheme, frameName, dt) {
    const [, kind, method, renormalize] = SCHEMES[scheme], [, frame, which] = FRAMES[frameName], R0 = truth(0);
    const states = R.integrateAngularVelocity(kind === "quat" ? R.matrixToQuat(R0) : R0, rates(dt, which), dt, frame, method, renormalize);
    const width = kind === "quat" ? 4 : 9, packed = new Float64Array(width * states.length);
    states.forEach((state, k) => {
      const o = width * k;
      if (kind === "quat") { for (let i = 0; i < 4; i++) { packed[o + i] = state[i]; } } else {
        for (let i = 0; i < 3; i++) { for (let j = 0; j < 3; j++) { packed[o + 3 * i + j] = state[i][j]; } }
      }
    });
    const r = { scheme, frameName, dt, kind, n: states.length - 1, packed, samples: [] };
    for (let j = 0; j <= COLUMNS; j++) {
      const k = Math.round(j * r.n / COLUMNS), M = asMatrix(states[k], kind);
      r.samples.push({ k, t: k * dt, M, ...measure(M, k * dt, scheme) });
    }
    r.highest = Math.max(1, ...r.samples.map((p) => Math.max(p.defect, p.error)));
    return r;
  }
  function estimateAt(r, k) {
    const a = r.packed, o = (r.kind === "quat" ? 4 : 9) * k;
    return r.kind === "quat" ? R.quatToMatrix([a[o], a[o + 1], a[o + 2], a[o + 3]])
      : [[a[o], a[o + 1], a[o + 2]], [a[o + 3], a[o + 4], a[o + 5]], [a[o + 6], a[o + 7], a[o + 8]]];
  }
  // The angle to the truth: of the estimate itself when it is a rotation, else of its nearest rotation.
  function measure(M, t, scheme) {
    const T = truth(t), rotation = scheme === "euler" ? R.nearestRotation(M) : M;
    return { defect: R.orthogonalityDefect(M), error: R.degrees(R.geodesicDistance(rotation, T)), truth: T };
  }
  // Small and large numbers: three significant digits, "3.45e−5" below 0.01 and from 10^4.
  function sci(x) {
    if (x === 0) { return "0"; }
    if (Math.abs(x) >= 0.01 && Math.abs(x) < 1e4) { return E.fmt(x, Math.max(0, 2 - Math.floor(Math.log10(Math.abs(x))))); }
    return x.toExponential(2).replace("e+", "e").replace(/-/g, "\u2212");
  }
  E.register("gyro", {
    defaults: { scheme: "euler", frame: "body", dt: [0.01], time: [60] },
    presets: [{ label: "The chapter's run: 100 Hz, Euler on R", state: { scheme: "euler", frame: "body", dt: [0.01], time: [60] } }],
    note: "Time in seconds. Drag the figure or focus it and use the arrow keys to turn the view; Play runs the 60 s.",
    build(ex) {
      ex.v = ex.view({ size: 300, extent: 1.45, elevation: 22, azimuth: -50, label: "The body frame as integrated (solid) and the true one (dashed), with the trails of their x axes" });
      ex.plot = E.svgEl("svg", { viewBox: "0 0 300 200", class: "rx-view rx-plot", role: "img", "aria-label": "max |RᵀR − I| and the angle error over time, logarithmic scale" });
      ex.figures.append(E.el("figure", { class: "rx-figure" }, ex.plot, E.el("figcaption", { text: "Over t (log scale): max |RᵀR − I| (vermillion) and the angle to the truth in degrees (blue, dashed)" })));
      const s = ex.state;
      ex.presetButtons((state) => {
        if (state.scheme) { ex.controls.scheme.set(state.scheme); }
        if (state.frame) { ex.controls.frame.set(state.frame); }
        if (state.dt) { ex.controls.dt.set(state.dt[0]); }
        if (state.time) { ex.controls.t.set(state.time[0]); }
      });
      ex.select("scheme", "Integrator", Object.entries(SCHEMES).map(([k, v]) => [k, v[0]]), s.scheme);
      ex.select("frame", "Frame", Object.entries(FRAMES).map(([k, v]) => [k, v[0]]), s.frame);
      ex.slider("dt", "Δt, the step", { min: 0.01, max: 0.2, step: 0.005, value: [].concat(s.dt)[0], unit: "s" });
      ex.slider("t", "t, the time shown", { min: 0, max: DURATION, step: 0.1, value: [].concat(s.time)[0], unit: "s" });
      ex.button("Play from t = 0 to 60 s", () => ex.animate(8000, (u) => { ex.controls.t.set(DURATION * u); ex.update("play"); }, () => ex.announce()));
    },
    update(ex) {
      const scheme = ex.controls.scheme.get(), frameName = ex.controls.frame.get(), dt = ex.controls.dt.get(), t = ex.controls.t.get();
      const key = `${scheme} ${frameName} ${dt}`, runs = ex.runs = ex.runs || new Map();
      if (!runs.has(key)) { runs.set(key, run(scheme, frameName, dt)); if (runs.size > 12) { runs.delete(runs.keys().next().value); } }
      const r = runs.get(key), k = stepAt(t, dt), tk = k * dt, M = estimateAt(r, k), now = measure(M, tk, scheme);
      const v = ex.v;
      v.clear();
      v.sphere(1);
      const shown = r.samples.filter((p) => p.k <= k);
      v.depthPolyline(shown.map((p) => R.column(p.truth, 0)), "rx-c-ink rx-thin rx-dashed");
      v.depthPolyline(shown.map((p) => capped(R.column(p.M, 0))), "rx-c-x rx-thin");
      v.frame(now.truth, { length: 1, dashed: true, faint: true });
      const drawn = [0, 1, 2].map((j) => capped(R.column(M, j)));
      const stretch = Math.max(...[0, 1, 2].map((j) => R.norm(R.column(M, j))));
      ["x", "y", "z"].forEach((axis, j) => v.arrow([0, 0, 0], drawn[j], `rx-axis-${axis}`, `${axis}_est`));
      drawPlot(ex, r, tk, k);
      ex.table("estimate", `The estimate R_k at t = ${E.fmt(tk, 2)} s (step ${k} of ${r.n})`, M, { digits: 4 });
      ex.table("truth", "The true orientation R_true(t_k)", now.truth, { digits: 4 });
      ex.value("time", "Step k and its time t_k = k Δt (s)", `${k}, ${E.fmt(tk, 3)}`);
      ex.value("defect", "max |RᵀR − I|", sci(now.defect));
      ex.value("error", scheme === "euler" ? "Angle to the truth (of the nearest rotation), degrees" : "Angle to the truth, degrees", sci(now.error));
      const name = SCHEMES[scheme][0].split(":")[0];
      ex.say(`t = ${E.fmt(tk, 2)} s after ${k} steps of ${E.fmt(dt, 3)} s, ${name} ${FRAMES[frameName][3]}: ` +
        `max |RᵀR − I| = ${sci(now.defect)}${now.defect > 0.01 ? " (no longer a rotation)" : ""}; the estimate is ${sci(now.error)}° from the true orientation` +
        `${stretch > LONGEST ? `; its longest axis is ${E.fmt(stretch, 2)} long, drawn shortened` : ""}.`);
    },
  });
  const capped = (u) => { const n = R.norm(u); return n > LONGEST ? R.scale(u, LONGEST / n) : u; };
  // The plot's frame (axes, decades, labels) is drawn again only when its scale changes; a redraw sets the two
  // curves (each one path, up to t) and the line at t.
  const PLOT = { left: 60, right: 292, top: 40, bottom: 176, lo: -16 };  // (left: room for "1e−16" at a phone's larger labels)
  const plotX = (t) => PLOT.left + (PLOT.right - PLOT.left) * t / DURATION;
  function plotFrame(svg, hi) {
    const { left, right, top, bottom, lo } = PLOT, Y = (x) => plotY(x, hi);
    const text = (x, y, content, anchor, cls = "rx-label") => { const el = E.svgEl("text", { x, y, class: cls, "text-anchor": anchor }); el.textContent = content; return el; };
    const parts = [E.svgEl("line", { x1: left, y1: bottom, x2: right, y2: bottom, class: "rx-grid" }),
      E.svgEl("line", { x1: left, y1: top, x2: left, y2: bottom, class: "rx-grid" })];
    for (let d = lo; d <= hi; d += (hi - lo) / 2) {
      parts.push(E.svgEl("line", { x1: left, y1: Y(10 ** d), x2: right, y2: Y(10 ** d), class: "rx-grid rx-faint" }),
        text(left - 4, Y(10 ** d) + 4, d === 0 ? "1" : `1e${d}`.replace("-", "\u2212"), "end"));
    }
    parts.push(text(left, bottom + 18, "0", "middle"), text(right - 8, bottom + 18, "60 s", "middle"), text((left + right) / 2, bottom + 18, "t", "middle"),
      text(left + 2, 14, "max |RᵀR − I|", "start", "rx-label rx-c-x"), text(left + 2, 32, "angle error (°), dashed", "start", "rx-label rx-c-z"));
    const curves = { defect: E.svgEl("path", { class: "rx-c-x", fill: "none", "stroke-width": 2.5 }),
      error: E.svgEl("path", { class: "rx-c-z rx-dashed", fill: "none", "stroke-width": 2.5 }) };
    const now = E.svgEl("line", { y1: top, y2: bottom, class: "rx-line rx-thin rx-dashed" });
    svg.replaceChildren(...parts, curves.defect, curves.error, now);
    return { hi, curves, now };
  }
  const plotY = (x, hi) => PLOT.bottom - (PLOT.bottom - PLOT.top) * (Math.log10(Math.max(x, FLOOR)) - PLOT.lo) / (hi - PLOT.lo);
  const setAttribute = (node, name, value) => { if (node.getAttribute(name) !== value) { node.setAttribute(name, value); } };
  function drawPlot(ex, r, tk, k) {
    const hi = Math.ceil(Math.log10(r.highest) / 4) * 4;  // decades, in steps of four
    if (!ex.plotted || ex.plotted.hi !== hi) { ex.plotted = plotFrame(ex.plot, hi); }
    if (!r.curves) {  // each sample's step of the two paths
      r.curves = {};
      for (const key of ["defect", "error"]) { r.curves[key] = r.samples.map((p, i) => `${i ? "L" : "M"}${plotX(p.t).toFixed(1)} ${plotY(p[key], hi).toFixed(1)}`); }
    }
    const upto = r.samples.filter((p) => p.k <= k).length;
    for (const key of ["defect", "error"]) { setAttribute(ex.plotted.curves[key], "d", upto < 2 ? "" : r.curves[key].slice(0, upto).join("")); }
    setAttribute(ex.plotted.now, "x1", String(plotX(tk)));
    setAttribute(ex.plotted.now, "x2", String(plotX(tk)));
  }
})();
