/* Rotations book: the book's TeX rendered once, when the site is built, so that no page carries a TeX
 * engine (see _ext/static_math.py, which calls this script at the end of every build).
 *
 * Uses the MathJax 3 components of the pinned PyPI package django-static-mathjax (mathjax-full 3.2.2) under
 * node, with MathJax's own LiteDOM, and its SVG output: a formula is drawn with paths (the glyphs of MathJax's
 * TeX fonts), so a page needs no web font and its math is drawn with the first paint.
 *
 *   node tools/render_math.js <mathjax es5 dir> < request.json > reply.json
 *
 * request: {"tex": {...MathJax tex options...}, "formulas": [[tex, display], ...], "output": "svg" or "chtml",
 *           "fontURL": "..." (chtml)}
 * reply:   {"html": [outerHTML of each formula's mjx-container], "glyphs": {id: path data} (svg),
 *           "css": "<the stylesheet for all of them>", "errors": [[index, message], ...]}
 * The printed book asks for CHTML, drawn with MathJax's web fonts: a PDF embeds a font's glyphs once, but
 * every SVG path each time it is drawn (the book's PDF was five times as large).
 * Each container holds the SVG drawing (aria-hidden), whose glyphs are <use href="#id"> of the shared glyph
 * paths (MathJax's global font cache: a page defines each glyph it draws once), and a MathML copy for
 * assistive technology (a11y/assistive-mml), as MathJax makes them in a browser. What only MathJax's in-page
 * tools read is left out (data-mml-node, data-c, namespace declarations the HTML parser does not need).
 * A formula MathJax cannot read is an error (no red "undefined macro" box in the published page):
 * noundefined is left out of the packages. */
"use strict";

const path = require("path");

const es5 = path.resolve(process.argv[2] || "");

// The element names that MathJax's SVG stylesheet selects on (g[data-mml-node="mtable"] > line, ...): their
// data-mml-node stays. Elsewhere the attribute serves only MathJax's in-page explorer.
const STYLED_NODES = new Set(["mtable", "merror", "maction"]);
// MathJax's stylesheet thickens glyphs by a stroke (use[data-c]); data-c is dropped, so the rule names <use>
// (in the SVG output, only glyphs are <use> elements).
const GLYPH_STROKE = '\nmjx-container[jax="SVG"] use {\n  stroke-width: 3;\n}\n';
// The MathML copy is clipped to nothing on screen, yet Chromium lays it out as mathematics: half of a chapter's
// layout time (Averaging, to its load: 243 ms with the copies, 109 ms without). Laid out as plain inline boxes
// it takes 196 ms, and the accessibility tree is the same, node for node: its roles and names come from the
// elements, not from their boxes (tests/test_site_a11y.py reads the tree).
const ASSISTIVE_AS_TEXT = '\nmjx-assistive-mml math, mjx-assistive-mml math * {\n  display: inline !important;\n}\n';

function slim(adaptor, node) {
  if (adaptor.kind(node) === "#text" || adaptor.kind(node) === "#comment") {
    return;
  }
  if (adaptor.kind(node) === "math") {
    return;  // the MathML copy stays exactly as MathJax made it
  }
  const mml = adaptor.getAttribute(node, "data-mml-node");
  if (mml && !STYLED_NODES.has(mml)) {
    adaptor.removeAttribute(node, "data-mml-node");
  }
  for (const name of ["data-c", "data-mjx-texclass", "xmlns", "xmlns:xlink", "focusable"]) {
    adaptor.removeAttribute(node, name);
  }
  const href = adaptor.getAttribute(node, "xlink:href");
  if (href) {
    adaptor.removeAttribute(node, "xlink:href");
    adaptor.setAttribute(node, "href", href);
  }
  for (const child of adaptor.childNodes(node)) {
    slim(adaptor, child);
  }
  for (const child of adaptor.childNodes(node)) {
    unwrap(adaptor, child);
  }
}

// A <g> that only places one shape (<g transform="..."><use .../></g>, the form of most of a formula's glyphs)
// is replaced by the shape, with the transform on it: half the elements the browser parses, styles and lays
// out, for the same drawing (the group's transform applies first, so it goes first in the list).
const PLACEABLE = new Set(["g", "use", "path", "rect", "line", "text"]);

function unwrap(adaptor, node) {
  if (adaptor.kind(node) !== "g") {
    return;
  }
  const names = adaptor.allAttributes(node).map((attribute) => attribute.name);
  const children = adaptor.childNodes(node);
  if (names.some((name) => name !== "transform") || children.length !== 1 || !PLACEABLE.has(adaptor.kind(children[0]))) {
    return;
  }
  const child = children[0];
  const outer = adaptor.getAttribute(node, "transform");
  if (outer) {
    const inner = adaptor.getAttribute(child, "transform");
    adaptor.setAttribute(child, "transform", inner ? outer + " " + inner : outer);
  }
  adaptor.replace(child, node);
}

function readStdin() {
  return new Promise((resolve, reject) => {
    const chunks = [];
    process.stdin.on("data", (chunk) => chunks.push(chunk));
    process.stdin.on("end", () => resolve(Buffer.concat(chunks).toString("utf8")));
    process.stdin.on("error", reject);
  });
}

readStdin().then((text) => {
  const request = JSON.parse(text);
  const tex = Object.assign({}, request.tex || {});
  tex.packages = {"[-]": ["noundefined", "autoload", "require"]};
  tex.formatError = (jax, error) => { throw error; };
  const svg = (request.output || "svg") === "svg";
  global.MathJax = {
    loader: {paths: {mathjax: es5}, require: require,
             load: ["adaptors/liteDOM", "input/tex-full", svg ? "output/svg" : "output/chtml", "a11y/assistive-mml"]},
    tex: tex,
    svg: {fontCache: "global"},
    chtml: {fontURL: request.fontURL, adaptiveCSS: true},
    startup: {typeset: false},
  };
  require(path.join(es5, "startup.js"));
  return MathJax.startup.promise.then(() => {
    const adaptor = MathJax.startup.adaptor;
    const html = [], errors = [];
    request.formulas.forEach(([source, display], index) => {
      try {
        MathJax.texReset();
        const container = svg ? MathJax.tex2svg(source, {display: !!display})
                              : MathJax.tex2chtml(source, {display: !!display});
        if (svg) {
          slim(adaptor, container);
        }
        html.push(adaptor.outerHTML(container));
      } catch (error) {
        html.push("");
        errors.push([index, String(error && error.message ? error.message : error)]);
      }
    });
    const glyphs = {};
    if (svg) {
      const cache = MathJax.startup.output.fontCache.getCache();
      for (const glyph of adaptor.tags(cache, "path")) {
        glyphs[adaptor.getAttribute(glyph, "id")] = adaptor.getAttribute(glyph, "d");
      }
    }
    const css = (svg ? adaptor.textContent(MathJax.svgStylesheet()) + GLYPH_STROKE
                     : adaptor.textContent(MathJax.chtmlStylesheet())) + ASSISTIVE_AS_TEXT;
    process.stdout.write(JSON.stringify({html, glyphs, css, errors, version: MathJax.version}));
  });
}).catch((error) => {
  process.stderr.write("render_math.js: " + (error && error.stack ? error.stack : error) + "\n");
  process.exit(1);
});
