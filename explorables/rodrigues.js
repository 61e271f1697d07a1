// Rodrigues' formula (chapters/axis_angle.md): v turned by theta about the unit axis n sweeps a cone;
// v_rot = cos t v + sin t (n x v) + (1 - cos t)(n . v) n, drawn as the parallel part (n . v) n, the
// perpendicular part v - (n . v) n and n x v. The axis: longitude phi and latitude lambda, or drag it.
(function () {
  "use strict";
  const R = window.RotMath, E = window.RotlibExplorables;
  E.register("rodrigues", {
    defaults: { axis: [0, 0, 1], angle: 90, vector: [1, 0, 0.5] },
    presets: [{ label: "90° about z", state: { axis: [0, 0, 1], angle: 90, vector: [1, 0, 0.5] } },
      { label: "120° about (1, 1, 1)", state: { axis: [1, 1, 1], angle: 120, vector: [1, 0, 0] } }],
    note: "Angles in degrees. Drag on the sphere to place the axis n (Shift+drag turns the view); focus the figure and use the arrow keys to turn the view.",
    build(ex) {
      ex.v = ex.view({ size: 320, extent: 1.45, elevation: 20, azimuth: -55, label: "The axis n on the unit sphere, v, its cone and the turned vector" });
      const dragAxis = (e, box) => {
        if (e.shiftKey) { return false; }
        const sx = ((e.clientX - box.left) * ex.v.size / box.width - ex.v.size / 2) / ex.v.scale;
        const sy = (ex.v.size / 2 - (e.clientY - box.top) * ex.v.size / box.height) / ex.v.scale;
        const r2 = sx * sx + sy * sy, k = r2 > 1 ? 1 / Math.sqrt(r2) : 1;
        const screen = [sx * k, sy * k, Math.sqrt(Math.max(0, 1 - r2 * k * k))];
        ex.setAxis(R.matVec(R.transpose(ex.v.camera), screen));
        ex.update("drag");
        return true;
      };
      const move = ex.v.pointerMove.bind(ex.v);
      ex.v.onDrag = null;
      ex.v.pointerMove = (e) => {
        if (ex.v.dragging && !e.shiftKey) { dragAxis(e, ex.v.svg.getBoundingClientRect()); return; }
        move(e);
      };
      const down = ex.v.pointerDown.bind(ex.v);
      ex.v.pointerDown = (e) => { down(e); if (!e.shiftKey) { dragAxis(e, ex.v.svg.getBoundingClientRect()); } };
      ex.axisAnglePresets();
      ex.axisSliders("Axis n (a unit vector): n = (cos λ cos φ, cos λ sin φ, sin λ)", ex.state.axis);
      ex.slider("theta", "θ, angle about n", { min: -360, max: 360, value: [].concat(ex.state.angle)[0] });
      ex.vectorSliders("The vector v", ex.state.vector);
    },
    update(ex) {
      const n = ex.axis();
      const thetaDeg = ex.controls.theta.get(), theta = R.radians(thetaDeg);
      const vec = ex.vector();
      const turned = R.rodrigues(vec, n, theta), parts = R.rodriguesParts(vec, n);
      const M = R.axisAngleToMatrix(n, theta), q = R.axisAngleToQuat(n, theta);
      const v = ex.v;
      v.clear();
      v.sphere(1);
      v.line(R.scale(n, -1.25), R.scale(n, 1.25), "rx-line rx-thin rx-dashed");
      v.arrow([0, 0, 0], n, "rx-c-ink", "n");
      const radius = R.norm(parts.perpendicular);
      if (radius > 1e-9) {
        const cone = [], swept = [];
        for (let k = 0; k <= 72; k++) { cone.push(R.rodrigues(vec, n, 2 * Math.PI * k / 72)); swept.push(R.rodrigues(vec, n, theta * k / 72)); }
        v.depthPolyline(cone, "rx-c-o rx-thin rx-dashed");
        v.polyline(swept, "rx-c-o");
      }
      v.arrow([0, 0, 0], parts.parallel, "rx-c-y rx-thin", "(n·v)n");
      v.arrow(parts.parallel, vec, "rx-c-o rx-thin", "v⊥");
      v.arrow(parts.parallel, R.add(parts.parallel, parts.cross), "rx-c-p rx-thin", "n×v");
      v.arrow([0, 0, 0], vec, "rx-c-z", "v");
      v.arrow([0, 0, 0], turned, "rx-c-x", "v_rot");
      ex.table("vectors", "Vectors (n is the unit axis)", [n, vec, parts.parallel, parts.perpendicular, parts.cross, turned],
        { digits: 4, header: ["x", "y", "z"], rowHeader: ["n", "v", "(n·v)n", "v⊥", "n×v", "v_rot"] });
      ex.table("matrix", "R = I + sin θ [n]× + (1 − cos θ)[n]×²", M, { digits: 4 });
      ex.table("quat", "q = [cos(θ/2), sin(θ/2) n]", [q], { digits: 4, header: ["w", "x", "y", "z"] });
      ex.say(`v = (${vec.map((x) => E.fmt(x, 2)).join(", ")}) turned by ${E.fmt(thetaDeg, 1)}° about n = (${n.map((x) => E.fmt(x, 2)).join(", ")}) ` +
        `is (${turned.map((x) => E.fmt(x, 2)).join(", ")}); it stays on a cone of radius ${E.fmt(radius, 2)} about n.`);
    },
  });
})();
