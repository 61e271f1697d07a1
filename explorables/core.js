// Shared code of the explorables: controls (labelled range inputs with number boxes, selects, toggles,
// preset buttons), a tiny orthographic projection drawn as SVG, trackball dragging (mouse, pen and touch)
// and arrow keys, number tables, the aria-live sentence, and performance marks around every redraw.
// Angles are degrees here, at the reader's edge; RotMath (rotmath.js) works in radians.
(function () {
  "use strict";
  if (window.RotlibExplorables) { return; }  // a second bundle on the same page: keep the first registry
  const R = window.RotMath;
  const SVG_NS = "http://www.w3.org/2000/svg";
  const registry = new Map();
  const reducedMotion = () => window.matchMedia && window.matchMedia("(prefers-reduced-motion: reduce)").matches;

  function el(tag, attrs = {}, ...children) {
    const node = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs)) {
      if (v === undefined || v === null || v === false) { continue; }
      if (k === "text") { node.textContent = v; } else if (k === "class") { node.className = v; } else { node.setAttribute(k, v === true ? "" : v); }
    }
    for (const child of children) { if (child) { node.append(child); } }
    return node;
  }
  function svgEl(tag, attrs = {}) {
    const node = document.createElementNS(SVG_NS, tag);
    for (const [k, v] of Object.entries(attrs)) { if (v !== undefined && v !== null) { node.setAttribute(k, v); } }
    return node;
  }

  // Numbers as text: fixed decimals, a real minus sign, no "-0".
  function fmt(x, digits = 3) {
    let text = Number(x).toFixed(digits);
    if (/^-0\.?0*$/.test(text)) { text = text.slice(1); }
    return text.replace("-", "\u2212");
  }
  const deg = (rad, digits = 1) => `${fmt(R.degrees(rad), digits)}°`;

  // ---- the 3D view: orthographic projection along the camera direction (elevation, azimuth in degrees)
  function cameraMatrix(elevation, azimuth) {
    const e = R.radians(elevation), a = R.radians(azimuth);
    const ce = Math.cos(e), se = Math.sin(e), ca = Math.cos(a), sa = Math.sin(a);
    return [[-sa, ca, 0], [-se * ca, -se * sa, ce], [ce * ca, ce * sa, se]];  // rows: right, up, toward viewer
  }

  class View {
    constructor(ex, { size = 300, extent = 1.4, elevation = 20, azimuth = -55, label = "3D view", onTurn = null } = {}) {
      this.ex = ex;
      this.size = size;
      this.scale = size / (2 * extent);
      this.camera = cameraMatrix(elevation, azimuth);
      this.onTurn = onTurn;  // (worldAxis, angle) -> void; default: turn the view
      // role="application": a screen reader passes the arrow keys to the figure (they turn it) instead of reading on.
      this.svg = svgEl("svg", { viewBox: `0 0 ${size} ${size}`, class: "rx-view", role: "application", tabindex: "0",
        "aria-roledescription": "interactive figure", "aria-label": `${label}. Arrow keys turn it; drag it with a pointer.`,
        "aria-describedby": `${ex.id}-live` });
      this.layer = svgEl("g");
      this.svg.append(this.layer);
      this.dragging = null;
      this.svg.addEventListener("pointerdown", (e) => this.pointerDown(e));
      this.svg.addEventListener("pointermove", (e) => this.pointerMove(e));
      this.svg.addEventListener("pointerup", (e) => this.pointerUp(e));
      this.svg.addEventListener("pointercancel", (e) => this.pointerUp(e));
      this.svg.addEventListener("keydown", (e) => this.key(e));
    }
    project(p) {
      const s = R.matVec(this.camera, p);
      return [this.size / 2 + this.scale * s[0], this.size / 2 - this.scale * s[1], s[2]];
    }
    depth(p) { return R.dot(this.camera[2], p); }
    clear() { this.layer.replaceChildren(); }
    add(node) { this.layer.append(node); return node; }
    line(a, b, cls, extra = {}) {
      const [x1, y1] = this.project(a), [x2, y2] = this.project(b);
      return this.add(svgEl("line", { x1: x1.toFixed(2), y1: y1.toFixed(2), x2: x2.toFixed(2), y2: y2.toFixed(2), class: cls, ...extra }));
    }
    polyline(points, cls, closed = false) {
      const d = points.map((p, i) => { const [x, y] = this.project(p); return `${i ? "L" : "M"}${x.toFixed(2)} ${y.toFixed(2)}`; }).join("");
      return this.add(svgEl("path", { d: d + (closed ? "Z" : ""), class: cls }));
    }
    // A polyline split into the parts in front of the origin's plane (solid) and behind it (dashed).
    depthPolyline(points, cls) {
      let run = [], front = null;
      const flush = () => { if (run.length > 1) { this.polyline(run, `${cls} ${front ? "" : "rx-behind"}`); } };
      for (const p of points) {
        const f = this.depth(p) >= 0;
        if (front !== null && f !== front) { run.push(p); flush(); run = [p]; } else { run.push(p); }
        front = f;
      }
      flush();
    }
    arrow(from, to, cls, label = null) {
      const [x1, y1] = this.project(from), [x2, y2] = this.project(to);
      const dx = x2 - x1, dy = y2 - y1, len = Math.hypot(dx, dy);
      this.add(svgEl("line", { x1: x1.toFixed(2), y1: y1.toFixed(2), x2: x2.toFixed(2), y2: y2.toFixed(2), class: `rx-shaft ${cls}` }));
      if (len > 2) {
        const ux = dx / len, uy = dy / len, h = Math.min(9, 0.4 * len), w = 0.45 * h;
        const pts = [[x2, y2], [x2 - h * ux + w * uy, y2 - h * uy - w * ux], [x2 - h * ux - w * uy, y2 - h * uy + w * ux]];
        this.add(svgEl("polygon", { points: pts.map((p) => p.map((v) => v.toFixed(2)).join(",")).join(" "), class: `rx-head ${cls}` }));
      }
      if (label) { this.text(R.add(to, R.scale(R.sub(to, from), 0.12)), label, `rx-label ${cls}`); }
    }
    text(p, content, cls = "rx-label") {
      const [x, y] = this.project(p);
      const t = svgEl("text", { x: x.toFixed(2), y: (y + 4).toFixed(2), class: cls, "text-anchor": "middle" });
      t.textContent = content;
      return this.add(t);
    }
    // The circle of radius r about `normal` through `center`, as 72 points.
    circlePoints(center, normal, r, from = 0, to = 2 * Math.PI, count = 72) {
      const n = R.scale(normal, 1 / R.norm(normal));
      const helper = Math.abs(n[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0];
      const u = R.cross(n, helper), un = R.scale(u, 1 / R.norm(u)), v = R.cross(n, un);
      const pts = [];
      for (let k = 0; k <= count; k++) {
        const t = from + (to - from) * k / count;
        pts.push(R.add(center, R.add(R.scale(un, r * Math.cos(t)), R.scale(v, r * Math.sin(t)))));
      }
      return pts;
    }
    // The axes of a frame (columns of R) in the book's colours: x vermillion, y bluish green, z blue.
    frame(M, { origin = [0, 0, 0], length = 1, name = "", dashed = false, faint = false } = {}) {
      ["x", "y", "z"].forEach((axis, j) => {
        const tip = R.add(origin, R.scale(R.column(M, j), length));
        const cls = `rx-axis-${axis}${dashed ? " rx-dashed" : ""}${faint ? " rx-faint" : ""}`;
        this.arrow(origin, tip, cls, faint ? null : `${axis}${name ? "_" + name : ""}`);
      });
    }
    sphere(radius = 1) {
      const [cx, cy] = this.project([0, 0, 0]);
      this.add(svgEl("circle", { cx, cy, r: (radius * this.scale).toFixed(2), class: "rx-sphere" }));
      this.depthPolyline(this.circlePoints([0, 0, 0], [0, 0, 1], radius), "rx-grid");
    }
    // Trackball: a drag by (dx, dy) pixels turns about the screen axis perpendicular to it.
    turnByScreen(dx, dyUp, radiansPerPixel = 0.01) {
      const length = Math.hypot(dx, dyUp);
      if (!length) { return; }
      const axisScreen = [-dyUp / length, dx / length, 0];
      const axisWorld = R.matVec(R.transpose(this.camera), axisScreen);
      const angle = length * radiansPerPixel;
      if (this.onTurn) { this.onTurn(axisWorld, angle); } else {
        this.camera = R.matMul(this.camera, R.axisAngleToMatrix(axisWorld, angle));
        this.ex.update("view");
      }
    }
    pointerDown(e) {
      if (e.button !== undefined && e.button > 0) { return; }
      this.dragging = { id: e.pointerId, x: e.clientX, y: e.clientY };
      this.svg.setPointerCapture(e.pointerId);
      this.svg.classList.add("rx-grabbing");
      e.preventDefault();
    }
    pointerMove(e) {
      if (!this.dragging || e.pointerId !== this.dragging.id) { return; }
      const box = this.svg.getBoundingClientRect(), perPixel = this.size / Math.max(box.width, 1);
      const dx = (e.clientX - this.dragging.x) * perPixel, dy = (e.clientY - this.dragging.y) * perPixel;
      this.dragging.x = e.clientX; this.dragging.y = e.clientY;
      if (this.onDrag) { this.onDrag(e, box); } else { this.turnByScreen(dx, -dy); }
    }
    pointerUp(e) {
      if (!this.dragging || e.pointerId !== this.dragging.id) { return; }
      this.dragging = null;
      this.svg.classList.remove("rx-grabbing");
      this.ex.announce();
    }
    key(e) {
      const step = e.shiftKey ? 15 : 5, rad = R.radians(step) / 0.01;  // pixels equivalent to `step` degrees
      const moves = { ArrowLeft: [-rad, 0], ArrowRight: [rad, 0], ArrowUp: [0, rad], ArrowDown: [0, -rad] };
      if (!moves[e.key]) { return; }
      e.preventDefault();
      if (this.onKey) { this.onKey(e.key, step); } else { this.turnByScreen(...moves[e.key]); }
      this.ex.announce();
    }
  }

  // ---- one explorable instance
  class Explorable {
    constructor(box, config, spec) {
      this.box = box;
      this.id = box.id;
      this.name = config.name;
      this.spec = spec;
      this.state = Object.assign(JSON.parse(JSON.stringify(spec.defaults || {})), config.state || {});
      this.presets = (config.presets && config.presets.length ? config.presets : spec.presets || []);
      this.controls = {};
      this.timings = [];
      this.liveTimer = null;
      box.replaceChildren();
      box.classList.add("rx-box", `rx-${config.name}`);
      this.heading = el("p", { class: "rx-title", text: config.title });
      this.figures = el("div", { class: "rx-figures" });
      this.controlArea = el("div", { class: "rx-controls" });
      this.readouts = el("div", { class: "rx-readouts" });
      this.live = el("p", { class: "rx-live", id: `${this.id}-live`, "aria-live": "polite", role: "status" });
      this.note = el("p", { class: "rx-note", text: spec.note || "Angles in degrees. Drag the figure or focus it and use the arrow keys to turn it." });
      box.append(this.heading, this.figures, this.controlArea, this.readouts, this.live, this.note);
    }
    view(options) {
      const v = new View(this, options);
      const wrap = el("figure", { class: "rx-figure" }, v.svg);
      if (options && options.caption) { wrap.append(el("figcaption", { text: options.caption })); }
      this.figures.append(wrap);
      return v;
    }
    group(label) {
      const g = el("fieldset", { class: "rx-group" }, el("legend", { text: label }));
      this.controlArea.append(g);
      return g;
    }
    // A labelled range input with a number box; both stay in step. Values in the unit shown (degrees).
    slider(key, label, { min = -180, max = 180, step = 1, value = 0, unit = "°", parent = null } = {}) {
      const ident = `${this.id}-${key}`;
      const range = el("input", { type: "range", id: ident, min, max, step, value, class: "rx-range", "data-key": key });
      const number = el("input", { type: "number", min, max, step: "any", value, class: "rx-number", "data-key": key,
        "aria-label": `${label}${unit ? " in " + (unit === "°" ? "degrees" : unit) : ""}` });
      const row = el("div", { class: "rx-slider" }, el("label", { for: ident, text: label }), range,
        el("span", { class: "rx-number-wrap" }, number, unit ? el("span", { class: "rx-unit", text: unit }) : null));
      (parent || this.controlArea).append(row);
      const control = {
        range, number, row,
        get: () => Number(number.value),
        set: (v, silent = true) => {
          const clamped = Math.min(max, Math.max(min, v));
          range.value = String(clamped);
          number.value = String(Math.round(clamped * 1000) / 1000);
          if (!silent) { this.update(key); }
        },
      };
      range.addEventListener("input", () => { number.value = range.value; this.update(key); });
      range.addEventListener("change", () => this.announce());
      number.addEventListener("input", () => {
        const v = Number(number.value);
        if (number.value !== "" && Number.isFinite(v)) { range.value = String(Math.min(max, Math.max(min, v))); this.update(key); }
      });
      number.addEventListener("change", () => { control.set(Number(number.value) || 0); this.update(key); this.announce(); });
      this.controls[key] = control;
      return control;
    }
    select(key, label, options, value, parent = null) {
      const ident = `${this.id}-${key}`;
      const select = el("select", { id: ident, class: "rx-select", "data-key": key });
      for (const [v, text] of options) { select.append(el("option", { value: v, text, selected: v === value })); }
      (parent || this.controlArea).append(el("div", { class: "rx-select-row" }, el("label", { for: ident, text: label }), select));
      select.addEventListener("change", () => { this.update(key); this.announce(); });
      const control = { select, get: () => select.value, set: (v) => { select.value = v; } };
      this.controls[key] = control;
      return control;
    }
    toggle(key, label, value = false, parent = null) {
      const ident = `${this.id}-${key}`;
      const input = el("input", { type: "checkbox", id: ident, class: "rx-toggle", "data-key": key, checked: value });
      (parent || this.controlArea).append(el("div", { class: "rx-toggle-row" }, input, el("label", { for: ident, text: label })));
      input.addEventListener("change", () => { this.update(key); this.announce(); });
      const control = { input, get: () => input.checked, set: (v) => { input.checked = !!v; } };
      this.controls[key] = control;
      return control;
    }
    button(label, onClick, parent = null, cls = "rx-button") {
      const b = el("button", { type: "button", class: cls, text: label });
      b.addEventListener("click", onClick);
      (parent || this.controlArea).append(b);
      return b;
    }
    // Axis n as longitude phi and latitude lambda (sliders "lon", "lat"): n = (cos l cos p, cos l sin p, sin l).
    axisSliders(label, axis) {
      const g = this.group(label);
      this.slider("lon", "φ, longitude of n", { value: 0, parent: g });
      this.slider("lat", "λ, latitude of n", { min: -90, max: 90, value: 90, parent: g });
      this.setAxis(axis);
    }
    setAxis(axis) {
      const n = R.scale(axis, 1 / R.norm(axis));
      this.controls.lon.set(R.degrees(Math.atan2(n[1], n[0])));
      this.controls.lat.set(R.degrees(Math.asin(Math.max(-1, Math.min(1, n[2])))));
    }
    axis() {
      const lon = R.radians(this.controls.lon.get()), lat = R.radians(this.controls.lat.get());
      return [Math.cos(lat) * Math.cos(lon), Math.cos(lat) * Math.sin(lon), Math.sin(lat)];
    }
    vectorSliders(label, vector) {
      const g = this.group(label);
      ["x", "y", "z"].forEach((c, i) => this.slider(`v${i}`, `v ${c}`, { min: -1.2, max: 1.2, step: 0.01, value: vector[i], unit: "", parent: g }));
    }
    vector() { return [0, 1, 2].map((i) => this.controls[`v${i}`].get()); }
    // Presets of the axis-angle explorables: any of axis, angle (the slider "theta") and vector.
    axisAnglePresets() {
      this.presetButtons((state) => {
        if (state.axis) { this.setAxis(state.axis); }
        if (state.angle) { this.controls.theta.set(state.angle[0]); }
        if (state.vector) { state.vector.forEach((x, i) => this.controls[`v${i}`].set(x)); }
      });
    }
    presetButtons(apply) {
      if (!this.presets.length) { return; }
      const row = el("div", { class: "rx-presets", role: "group", "aria-label": "Presets" }, el("span", { text: "Presets: " }));
      for (const preset of this.presets) {
        this.button(preset.label, () => { apply(preset.state); this.update("preset"); this.announce(); }, row, "rx-button rx-preset");
      }
      this.controlArea.prepend(row);
    }
    // A table of numbers; each cell carries data-out="key" data-i / data-j for the tests.
    table(key, caption, rows, { digits = 3, header = null, rowHeader = null, unit = "" } = {}) {
      let box = this.readouts.querySelector(`[data-table="${key}"]`);
      if (!box) {
        box = el("div", { class: "rx-table-wrap", "data-table": key });
        this.readouts.append(box);
      }
      const table = el("table", { class: "rx-table" }, el("caption", { text: caption }));
      if (header) { table.append(el("thead", {}, el("tr", {}, ...(rowHeader ? [el("th", { text: "" })] : []), ...header.map((h) => el("th", { scope: "col", text: h }))))); }
      const body = el("tbody");
      rows.forEach((row, i) => {
        const tr = el("tr");
        if (rowHeader) { tr.append(el("th", { scope: "row", text: rowHeader[i] })); }
        row.forEach((v, j) => {
          const text = typeof v === "number" ? fmt(v, digits) + unit : String(v);
          tr.append(el("td", { "data-out": key, "data-i": i, "data-j": j, text }));
        });
        body.append(tr);
      });
      table.append(body);
      box.replaceChildren(table);
      return table;
    }
    value(key, label, text) {
      let row = this.readouts.querySelector(`[data-value-row="${key}"]`);
      if (!row) {
        row = el("p", { class: "rx-value", "data-value-row": key }, el("span", { class: "rx-value-label", text: `${label}: ` }), el("output", { "data-out": key }));
        this.readouts.append(row);
      }
      row.querySelector("output").textContent = text;
    }
    // The aria-live sentence: set on every redraw, spoken after the reader pauses (no chatter while dragging).
    say(sentence) { this.sentence = sentence; this.live.dataset.sentence = sentence; }
    announce() {
      clearTimeout(this.liveTimer);
      this.liveTimer = setTimeout(() => { this.live.textContent = this.sentence || ""; }, 250);
    }
    update(reason = "") {
      const t0 = performance.now();
      performance.mark(`explorable-redraw-start:${this.id}`);
      this.spec.update.call(this, this, reason);
      performance.mark(`explorable-redraw-end:${this.id}`);
      performance.measure(`explorable-redraw:${this.id}`, `explorable-redraw-start:${this.id}`, `explorable-redraw-end:${this.id}`);
      this.timings.push(performance.now() - t0);
      this.box.dataset.redraws = String(this.timings.length);
      if (reason === "preset" || reason === "init") { this.live.textContent = this.sentence || ""; }
    }
    // Animation on request only (a Play button); with prefers-reduced-motion the end state is shown at once.
    animate(durationMs, step, done) {
      if (this.frameRequest) { cancelAnimationFrame(this.frameRequest); }
      if (reducedMotion()) { step(1); done && done(); return; }
      const t0 = performance.now();
      const tick = (now) => {
        const u = Math.min(1, (now - t0) / durationMs);
        step(u);
        if (u < 1) { this.frameRequest = requestAnimationFrame(tick); } else { this.frameRequest = null; done && done(); }
      };
      this.frameRequest = requestAnimationFrame(tick);
    }
  }

  function addStyle(css) {
    if (document.getElementById("rotlib-explorables-css")) { return; }
    const style = el("style", { id: "rotlib-explorables-css" });
    style.textContent = css;
    document.head.append(style);
  }

  function mount(box) {
    if (box.dataset.ready) { return; }
    performance.mark(`explorable-mount:${box.id}`);
    const config = JSON.parse(box.querySelector(".rotlib-explorable-config").textContent);
    const spec = registry.get(config.name);
    if (!spec) { throw new Error(`explorables: ${config.name} is not registered`); }
    const ex = new Explorable(box, config, spec);
    spec.build.call(ex, ex);
    ex.update("init");
    box.explorable = ex;
    box.dataset.ready = "true";
    performance.mark(`explorable-ready:${box.id}`);
  }

  window.RotlibExplorables = { register: (name, spec) => registry.set(name, spec), mount, addStyle, fmt, deg, el, svgEl, reducedMotion };
})();
