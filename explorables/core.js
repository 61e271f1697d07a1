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
  const textOf = (part) => (part instanceof Node ? part.textContent : String(part));  // of a caption or header part
  const decimals = (x) => { const text = String(x); return text.includes(".") ? text.split(".")[1].length : 0; };

  // A typed number: decimal digits with an optional sign (- or the real minus) and exponent, nothing else.
  // -> {value, message} (value clamped into [min, max]; message "" when used as typed) or {refused, message}.
  const NUMBER_TEXT = /^[+\-\u2212]?(\d+\.?\d*|\.\d+)(e[+\-\u2212]?\d+)?$/i;
  function judgeNumber(raw, min, max, rangeText, kept) {
    const text = String(raw).trim();
    const refuse = (why) => ({ refused: why, message: `${why}; kept ${kept.replace("-", "\u2212")}.` });
    if (text === "") { return refuse(`Empty: type a number from ${rangeText}`); }
    if (/^[+\-\u2212]?0x/i.test(text)) { return refuse(`“${text}” is not a decimal number (no hexadecimal)`); }
    if (/^[+\-\u2212]?\d*,\d*$/.test(text) && /\d/.test(text)) { return refuse(`“${text}”: write decimals with a point, as in 1.5`); }
    if (!NUMBER_TEXT.test(text)) { return refuse(`“${text}” is not a number`); }
    const v = Number(text.replace(/\u2212/g, "-"));
    if (!Number.isFinite(v)) { return refuse(`“${text}” is too large to be a number`); }
    if (v < min || v > max) {
      const used = Math.min(max, Math.max(min, v));
      return { value: used, message: `${text} is outside the range ${rangeText}: using ${fmt(used, decimals(used))}.` };
    }
    return { value: v, message: "" };
  }
  // A letter with a dot over it (a time derivative), as an element: a drawn dot centred over the letter,
  // not a combining character (which fonts place off the letter, or not at all); read as "α dot".
  function dotted(letter) {
    return el("span", { class: "rx-dotted" }, el("span", { class: "rx-dot-base", text: letter }),
      el("span", { class: "rx-dot", "aria-hidden": "true" }), el("span", { class: "rx-sr", text: " dot" }));
  }
  const deg = (rad, digits = 1) => `${fmt(R.degrees(rad), digits)}°`;

  // Does the segment [x1, y1, x2, y2] pass through the box [left, top, right, bottom]? (Liang-Barsky)
  function segmentHitsBox([x1, y1, x2, y2], [l, t, r, b]) {
    let lo = 0, hi = 1;
    const dx = x2 - x1, dy = y2 - y1;
    for (const [p, q] of [[-dx, x1 - l], [dx, r - x1], [-dy, y1 - t], [dy, b - y1]]) {
      if (p === 0) { if (q < 0) { return false; } } else {
        const u = q / p;
        if (p < 0) { lo = Math.max(lo, u); } else { hi = Math.min(hi, u); }
        if (lo > hi) { return false; }
      }
    }
    return true;
  }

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
      this.pending = []; this.shafts = [];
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
    clear() { this.layer.replaceChildren(); this.pending = []; this.shafts = []; }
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
      this.shafts.push([x1, y1, x2, y2]);
      if (len > 2) {
        const ux = dx / len, uy = dy / len, h = Math.min(9, 0.4 * len), w = 0.45 * h;
        const pts = [[x2, y2], [x2 - h * ux + w * uy, y2 - h * uy - w * ux], [x2 - h * ux - w * uy, y2 - h * uy + w * ux]];
        this.add(svgEl("polygon", { points: pts.map((p) => p.map((v) => v.toFixed(2)).join(",")).join(" "), class: `rx-head ${cls}` }));
      }
      if (label) { this.pending.push({ x: x2, y: y2, ux: len > 1e-6 ? dx / len : 0, uy: len > 1e-6 ? dy / len : -1, content: label, cls: `rx-label ${cls}` }); }
    }
    // The arrows' labels, placed once everything is drawn: each at the spot near its arrow's tip (ahead of it
    // first, then turning round it) where it overlaps no label placed before it or already in the figure,
    // crosses as few arrows as possible and stays inside the figure. Sizes are measured (getBBox), so a
    // larger font on a small screen is placed as well; each text's size is measured once per width of the
    // window (the stylesheet's font sizes follow the width), as measuring lays out the whole page first.
    textBox(node) {
      if (this.sizesAt !== window.innerWidth) { this.sizes = new Map(); this.sizesAt = window.innerWidth; }
      const x = Number(node.getAttribute("x")), y = Number(node.getAttribute("y"));
      const key = `${node.getAttribute("class")}\u0000${node.getAttribute("text-anchor")}\u0000${node.textContent}`;
      if (!this.sizes.has(key)) {
        const b = node.getBBox();
        if (!b.width) { return null; }  // not rendered (a hidden figure): measured when it shows
        this.sizes.set(key, [b.x - x, b.y - y, b.width, b.height]);
      }
      const [dx, dy, w, h] = this.sizes.get(key);
      return [x + dx, y + dy, x + dx + w, y + dy + h];
    }
    placeLabels() {
      if (!this.pending || !this.pending.length) { return; }
      const boxes = [];
      for (const t of this.layer.querySelectorAll("text")) { const b = this.textBox(t); if (b) { boxes.push(b); } }
      const nodes = this.pending.map((p) => {
        const t = svgEl("text", { x: 0, y: 0, class: p.cls, "text-anchor": "middle" });
        t.textContent = p.content;
        return this.add(t);
      });
      const sizes = nodes.map((t, i) => {
        const b = this.textBox(t);  // at (0, 0)
        const em = b ? 0 : parseFloat(getComputedStyle(t).fontSize) || 13;
        return b ? [b[2] - b[0], b[3] - b[1], -b[1]] : [0.62 * em * this.pending[i].content.length, 1.2 * em, 0.9 * em];
      });
      const margin = 2, S = this.size;
      this.pending.forEach((p, i) => {
        const [w, h, ascent] = sizes[i];
        let best = null;
        for (const d of [0.5, 0.8, 1.2, 1.7, 2.4]) {
          for (const turn of [0, 30, -30, 60, -60, 90, -90, 120, -120, 150, -150, 180]) {
            const a = turn * Math.PI / 180, c = Math.cos(a), sn = Math.sin(a);
            const ux = p.ux * c - p.uy * sn, uy = p.ux * sn + p.uy * c;
            const reach = d * (Math.abs(ux) * w / 2 + Math.abs(uy) * h / 2) + 4;  // from the tip to the box centre
            const cx = p.x + ux * reach, cy = p.y + uy * reach;
            const box = [cx - w / 2 - margin, cy - h / 2 - margin, cx + w / 2 + margin, cy + h / 2 + margin];
            let cost = d * 2 + Math.abs(turn) / 30;
            for (const b of boxes) { cost += 1000 * Math.max(0, Math.min(box[2], b[2]) - Math.max(box[0], b[0])) * Math.max(0, Math.min(box[3], b[3]) - Math.max(box[1], b[1])); }
            for (const sgm of this.shafts) { if (segmentHitsBox(sgm, box)) { cost += 40; } }
            const outside = Math.max(0, -box[0]) + Math.max(0, box[2] - S) + Math.max(0, -box[1]) + Math.max(0, box[3] - S);
            cost += 1000 * outside;
            if (!best || cost < best.cost) { best = { cost, cx, cy, box }; }
          }
          if (best && best.cost < 20) { break; }
        }
        nodes[i].setAttribute("x", best.cx.toFixed(2));
        nodes[i].setAttribute("y", (best.cy - h / 2 + ascent).toFixed(2));
        boxes.push(best.box);
      });
      this.pending = [];
    }
    text(p, content, cls = "rx-label") {
      const [x, y] = this.project(p);
      const t = svgEl("text", { x: x.toFixed(2), y: (y + 4).toFixed(2), class: cls, "text-anchor": "middle" });
      t.textContent = content;
      return this.add(t);
    }
    // The circle of radius r about `normal` through `center`, as 72 points.
    // Angles t are measured from `zero` (projected into the circle's plane; by default some direction in
    // it) towards normal x zero, counter-clockwise seen from the tip of `normal`.
    circlePoints(center, normal, r, from = 0, to = 2 * Math.PI, count = 72, zero = null) {
      const n = R.scale(normal, 1 / R.norm(normal));
      const helper = Math.abs(n[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0];
      const inPlane = zero ? R.sub(zero, R.scale(n, R.dot(zero, n))) : null;
      const u = inPlane && R.norm(inPlane) > 1e-12 ? inPlane : R.cross(n, helper), un = R.scale(u, 1 / R.norm(u)), v = R.cross(n, un);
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
      (this.views = this.views || []).push(v);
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
    // The box is a text field (so that what was typed can be judged, not a browser's guess of it): a value in
    // the range is used as typed, one outside it is clamped (the box says so and names the range), anything
    // else is refused and the last good value kept (the box says why). The figure, the slider and the box
    // always show the value in use; the message goes to the aria-live sentence too when the reader stops.
    slider(key, label, { min = -180, max = 180, step = 1, value = 0, unit = "°", parent = null } = {}) {
      const ident = `${this.id}-${key}`, unitName = unit ? " in " + (unit === "°" ? "degrees" : unit) : "";
      const range = el("input", { type: "range", id: ident, min, max, step, value, class: "rx-range", "data-key": key });
      const number = el("input", { type: "text", value: String(value), class: "rx-number", "data-key": key, "data-min": min, "data-max": max,
        autocomplete: "off", spellcheck: "false", enterkeyhint: "done", "aria-describedby": `${ident}-msg`,
        "aria-label": `${label}${unitName}, from ${fmt(min, decimals(min))} to ${fmt(max, decimals(max))}` });
      const message = el("span", { class: "rx-msg", id: `${ident}-msg`, "data-msg": key });
      const row = el("div", { class: "rx-slider" }, el("label", { for: ident, text: label }), range,
        el("span", { class: "rx-number-wrap" }, number, el("span", { class: "rx-unit", text: unit })), message);
      (parent || this.controlArea).append(row);
      const shown = (v) => String(Math.round(v * 1000) / 1000);
      const rangeText = `${fmt(min, decimals(min))} to ${fmt(max, decimals(max))}${unit === "°" ? "°" : ""}`;
      const say = (text) => {
        message.textContent = text;
        if (text) { number.setAttribute("aria-invalid", "true"); } else { number.removeAttribute("aria-invalid"); }
        this.notice = text ? `${label}: ${text}` : "";
      };
      const control = {
        range, number, row, message, min, max, value: Math.min(max, Math.max(min, value)),
        get: () => control.value,
        set: (v, silent = true) => {
          const clamped = Math.round(Math.min(max, Math.max(min, v)) * 1000) / 1000;
          control.value = clamped;
          range.value = String(clamped);
          number.value = shown(clamped);
          say("");
          if (!silent) { this.update(key); }
        },
        // What the box holds: {value} to use (clamped to the range) or {refused: reason}; and the message.
        // the last value settled on (before the reader started typing): what a refused entry falls back to
        committed: Math.min(max, Math.max(min, value)),
        judge: (text) => judgeNumber(text, min, max, rangeText, shown(control.committed)),
      };
      const setSilently = control.set;
      control.set = (v, silent = true) => { setSilently(v, true); control.committed = control.value; if (!silent) { this.update(key); } };
      range.addEventListener("input", () => { control.value = control.committed = Number(range.value); number.value = range.value; say(""); this.update(key); });
      range.addEventListener("change", () => this.announce());
      const fromBox = () => {
        const verdict = control.judge(number.value);
        control.value = "value" in verdict ? Math.round(verdict.value * 1000) / 1000 : control.committed;
        range.value = String(control.value);
        say(verdict.message);
        this.update(key);
        return verdict;
      };
      number.addEventListener("input", () => { fromBox(); });
      number.addEventListener("change", () => { fromBox(); control.committed = control.value; number.value = shown(control.value); this.announce(); });
      number.addEventListener("keydown", (e) => {  // the arrow keys step the value, as on the slider
        const direction = { ArrowUp: 1, ArrowDown: -1 }[e.key];
        if (!direction) { return; }
        e.preventDefault();
        control.set(control.value + direction * step * (e.shiftKey ? 10 : 1));
        this.update(key);
        this.announce();
      });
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
    // A table of numbers; each cell carries data-out="key" data-i / data-j for the tests. A redraw with the
    // same headers and shape only rewrites the cells (and the caption) whose text changed.
    table(key, caption, rows, { digits = 3, header = null, rowHeader = null, unit = "" } = {}) {
      let box = this.readouts.querySelector(`[data-table="${key}"]`);
      if (!box) {
        box = el("div", { class: "rx-table-wrap", "data-table": key });
        this.readouts.append(box);
      }
      const texts = rows.map((row) => row.map((v) => (typeof v === "number" ? fmt(v, digits) + unit : String(v))));
      const shape = JSON.stringify([header && header.map(textOf), rowHeader, texts.map((row) => row.length)]);
      const captionText = [].concat(caption).map(textOf).join("");
      if (box.rxTable && box.rxTable.shape === shape) {
        const { table, cells } = box.rxTable;
        if (table.caption.textContent !== captionText) { table.caption.replaceChildren(...[].concat(caption)); }
        texts.flat().forEach((text, n) => { if (cells[n].textContent !== text) { cells[n].textContent = text; } });
        return table;
      }
      const table = el("table", { class: "rx-table" }, el("caption", {}, ...[].concat(caption)));
      if (header) { table.append(el("thead", {}, el("tr", {}, ...(rowHeader ? [el("th", { text: "" })] : []), ...header.map((h) => el("th", { scope: "col" }, h))))); }
      const body = el("tbody"), cells = [];
      texts.forEach((row, i) => {
        const tr = el("tr");
        if (rowHeader) { tr.append(el("th", { scope: "row", text: rowHeader[i] })); }
        row.forEach((text, j) => { const td = el("td", { "data-out": key, "data-i": i, "data-j": j, text }); cells.push(td); tr.append(td); });
        body.append(tr);
      });
      table.append(body);
      box.replaceChildren(table);
      box.rxTable = { shape, table, cells };
      return table;
    }
    value(key, label, text) {
      let row = this.readouts.querySelector(`[data-value-row="${key}"]`);
      if (!row) {
        row = el("p", { class: "rx-value", "data-value-row": key }, el("span", { class: "rx-value-label", text: `${label}: ` }), el("output", { "data-out": key }));
        this.readouts.append(row);
      }
      const name = row.querySelector(".rx-value-label"), output = row.querySelector("output");
      if (name.textContent !== `${label}: `) { name.textContent = `${label}: `; }  // (gyro's names its scheme's angle)
      if (output.textContent !== text) { output.textContent = text; }
    }
    // The aria-live sentence: set on every redraw, spoken after the reader pauses (no chatter while dragging).
    say(sentence) { this.sentence = sentence; this.live.dataset.sentence = sentence; }
    announce() {
      clearTimeout(this.liveTimer);
      this.liveTimer = setTimeout(() => { this.live.textContent = this.spoken(); }, 250);
    }
    // The live sentence, after what a number box last said about a value it clamped or refused.
    spoken() { return [this.notice, this.sentence].filter(Boolean).join(" "); }
    update(reason = "") {
      const t0 = performance.now();
      performance.mark(`explorable-redraw-start:${this.id}`);
      this.spec.update.call(this, this, reason);
      for (const v of this.views || []) { v.placeLabels(); }
      performance.mark(`explorable-redraw-end:${this.id}`);
      performance.measure(`explorable-redraw:${this.id}`, `explorable-redraw-start:${this.id}`, `explorable-redraw-end:${this.id}`);
      this.timings.push(performance.now() - t0);
      this.box.dataset.redraws = String(this.timings.length);
      if (reason === "preset" || reason === "init") { this.live.textContent = this.spoken(); }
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

  // The stylesheet keeps the figures on the screen of a phone (sticky, side by side when there are several);
  // it needs the height of the page's own sticky header (--rx-top) and of the figures (--rx-figures-height).
  function stickyHeaderBottom() {
    let bottom = 0;
    for (const x of [innerWidth / 2, 8, innerWidth - 8]) {
      for (let node = document.elementFromPoint(x, 1); node && node !== document.body; node = node.parentElement) {
        const style = getComputedStyle(node);
        if (style.position === "sticky" || style.position === "fixed") {
          const r = node.getBoundingClientRect();
          if (r.top <= 1 && r.height < innerHeight / 3) { bottom = Math.max(bottom, r.bottom); }
        }
      }
    }
    return bottom;
  }
  // Measured after the first drawing (whose labels are measured too): the page is laid out once for both.
  function phoneLayout(ex) {
    const measure = () => {
      ex.box.style.setProperty("--rx-top", `${Math.round(stickyHeaderBottom())}px`);
      ex.box.style.setProperty("--rx-figures-height", `${Math.round(ex.figures.getBoundingClientRect().height)}px`);
    };
    measure();
    if (window.ResizeObserver) { new ResizeObserver(measure).observe(ex.figures); }
  }

  function mount(box) {
    if (box.dataset.ready) { return; }
    performance.mark(`explorable-mount:${box.id}`);
    const config = JSON.parse(box.querySelector(".rotlib-explorable-config").textContent);
    const spec = registry.get(config.name);
    if (!spec) { throw new Error(`explorables: ${config.name} is not registered`); }
    const ex = new Explorable(box, config, spec);
    spec.build.call(ex, ex);
    if (ex.figures.children.length > 1) { box.classList.add("rx-many"); }  // (the labels' size depends on it)
    ex.update("init");
    phoneLayout(ex);
    box.explorable = ex;
    box.dataset.ready = "true";
    performance.mark(`explorable-ready:${box.id}`);
  }

  window.RotlibExplorables = { register: (name, spec) => registry.set(name, spec), mount, addStyle, fmt, deg, el, svgEl, reducedMotion, dotted };
})();
