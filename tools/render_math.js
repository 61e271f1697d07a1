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

const dir = path.resolve(process.argv[2] || "");  // MathJax: 4 (svg) or 3's es5 directory (chtml)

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

function dropLatex(adaptor, node) {
  if (adaptor.kind(node) === "#text" || adaptor.kind(node) === "#comment") {
    return;
  }
  adaptor.removeAttribute(node, "data-latex");
  adaptor.removeAttribute(node, "data-latex-item");
  for (const child of adaptor.childNodes(node)) {
    dropLatex(adaptor, child);
  }
}

function slim(adaptor, node) {
  if (adaptor.kind(node) === "#text" || adaptor.kind(node) === "#comment") {
    return;
  }
  if (adaptor.kind(node) === "math") {
    dropLatex(adaptor, node);  // the MathML copy stays as MathJax made it, less its TeX source (data-latex)
    return;
  }
  const mml = adaptor.getAttribute(node, "data-mml-node");
  if (mml && !STYLED_NODES.has(mml)) {
    adaptor.removeAttribute(node, "data-mml-node");
  }
  for (const name of ["data-c", "data-mjx-texclass", "data-latex", "data-latex-item", "data-mjx-linebox",
                      "data-mjx-linestack", "data-mjx-lineno", "xmlns", "xmlns:xlink", "focusable"]) {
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

// MathJax 4 (the site's SVG): inline formulas break like text, at a top-level relation or operator (TeX's rule):
// MathJax splits the drawing into pieces with a breakable space between them, and the browser wraps them.
// A display formula is broken by MathJax to the width it is given, `widths[0]` ex (the desktop column) for the
// drawing every reader gets; where that is wider than `widths[1]` ex (a phone's column), a second drawing broken
// to that width, which the stylesheet shows instead when the column is narrower than the first drawing (fitRule),
// and so on down the list. The drawings share the container and its one MathML copy. (MathJax 3 has no line
// breaking: it renders the printed book, CHTML, in the wide layout.)
const EX = 8;  // MathJax's px per ex for its width arithmetic (widths are asked and answered in ex)
const FIT_MARGIN = 7;  // ex beside a display formula: its equation number, where it stands beside it, and the padding
// (the base rule's selector inside :where() weighs nothing: a fitRule's (class, attribute) selector must outweigh
// it, or the drawing it shows stays hidden and, in a narrow column, the formula is drawn as nothing)
const FIT_BASE = '\nmjx-container[jax="SVG"] > svg:where([data-fit]:not([data-fit="0"])) {\n  display: none;\n}\n' +
                 'div.math {\n  container-type: inline-size;\n}\n';
function fitRule([level, width]) {
  const box = `mjx-container.rotlib-fit${level}-${width}`;
  return `@container (max-width: ${width}ex) {\n  ${box} > svg[data-fit="${level - 1}"] {\n    display: none;\n  }\n` +
         `  ${box} > svg[data-fit="${level}"] {\n    display: inline;\n  }\n}\n`;
}

// TeX never breaks right after an opening bracket (an operator there is unary), MathJax 4's inline breaking
// did ("1·((" at a line's end, "−sin α)" starting the next): such a break point stays, as its space, but not
// as a place to break (data-nobreak, NO_BREAK_AFTER_OPENING below).
const OPENING = new Set(["28", "5B", "7B", "27E8", "230A", "2308"]);  // ( [ { ⟨ ⌊ ⌈, any size (MathJax's glyph ids end in the code)
const NO_BREAK_AFTER_OPENING = '\nmjx-container[jax="SVG"] mjx-break[data-nobreak] {\n  white-space: nowrap;\n}\n';

function keepOpeningsWithWhatFollows(adaptor, container) {
  let before = null;
  for (const node of adaptor.childNodes(container)) {
    if (adaptor.kind(node) === "svg") {
      before = node;
    } else if (adaptor.kind(node) === "mjx-break" && before) {
      const glyphs = adaptor.tags(before, "use");
      const last = glyphs.length ? adaptor.getAttribute(glyphs[glyphs.length - 1], "href") || "" : "";
      if (OPENING.has(last.slice(last.lastIndexOf("-") + 1))) {
        adaptor.setAttribute(node, "data-nobreak", "");
      }
    }
  }
}

function svgOf(adaptor, container) {
  return adaptor.childNodes(container).find((node) => adaptor.kind(node) === "svg");
}

function widthEx(adaptor, container) {
  return parseFloat(adaptor.getAttribute(svgOf(adaptor, container), "width"));
}

async function renderV4(request, dir) {
  const tex = Object.assign({}, request.tex || {});
  tex.packages = {"[-]": ["noundefined", "require"]};
  tex.formatError = (jax, error) => { throw error; };
  global.MathJax = {
    loader: {paths: {mathjax: dir, "mathjax-newcm": path.join(dir, "..", "@mathjax", "mathjax-newcm-font")},
             require: require, load: ["adaptors/liteDOM", "input/tex", "output/svg", "a11y/assistive-mml"]},
    tex: tex,
    svg: {fontCache: "global", linebreaks: {inline: true, width: "100%"}, displayOverflow: "linebreak"},
    startup: {typeset: false},
  };
  require(path.join(dir, "startup.js"));
  await MathJax.startup.promise;
  const adaptor = MathJax.startup.adaptor;
  const widths = request.widths && request.widths.length ? request.widths : [1000];
  const render = async (source, display, width) => {
    MathJax.texReset();
    const container = await MathJax.tex2svgPromise(source, {display, em: 2 * EX, ex: EX, containerWidth: width * EX});
    slim(adaptor, container);
    return container;
  };
  const html = [], errors = [], fits = new Map();
  for (const [index, [source, display]] of request.formulas.entries()) {
    try {
      const container = await render(source, !!display, widths[0]);
      if (!display) {
        keepOpeningsWithWhatFollows(adaptor, container);
      }
      if (display) {
        let last = svgOf(adaptor, container), lastWidth = widthEx(adaptor, container), drawings = 1;
        for (const target of widths.slice(1)) {
          if (lastWidth <= target) {
            break;
          }
          const narrower = await render(source, true, target);
          const width = widthEx(adaptor, narrower);
          if (width > lastWidth - 0.5) {
            continue;  // no better break at this width
          }
          const fit = Math.ceil(lastWidth + FIT_MARGIN);
          const svg = svgOf(adaptor, narrower);
          adaptor.setAttribute(last, "data-fit", String(drawings - 1));
          adaptor.setAttribute(svg, "data-fit", String(drawings));
          adaptor.insert(svg, adaptor.next(last));
          adaptor.addClass(container, `rotlib-fit${drawings}-${fit}`);
          fits.set(`${drawings}-${fit}`, [drawings, fit]);
          [last, lastWidth, drawings] = [svg, width, drawings + 1];
        }
      }
      html.push(adaptor.outerHTML(container));
    } catch (error) {
      html.push("");
      errors.push([index, String(error && error.message ? error.message : error)]);
    }
  }
  const glyphs = {};
  const cache = MathJax.startup.output.fontCache.getCache();
  for (const glyph of adaptor.tags(cache, "path")) {
    glyphs[adaptor.getAttribute(glyph, "id")] = adaptor.getAttribute(glyph, "d");
  }
  // (a narrower drawing's rule after a wider one's: where both apply, the narrower wins)
  const rules = [...fits.values()].sort((a, b) => a[0] - b[0] || b[1] - a[1]).map(fitRule).join("");
  const css = adaptor.textContent(MathJax.svgStylesheet()) + GLYPH_STROKE + ASSISTIVE_AS_TEXT + NO_BREAK_AFTER_OPENING +
              FIT_BASE + rules;
  return {html, glyphs, css, errors, version: MathJax.version};
}

// MathJax 3, CHTML with its web fonts: the printed book.
async function renderV3(request, es5) {
  const tex = Object.assign({}, request.tex || {});
  tex.packages = {"[-]": ["noundefined", "autoload", "require"]};
  tex.formatError = (jax, error) => { throw error; };
  global.MathJax = {
    loader: {paths: {mathjax: es5}, require: require,
             load: ["adaptors/liteDOM", "input/tex-full", "output/chtml", "a11y/assistive-mml"]},
    tex: tex,
    chtml: {fontURL: request.fontURL, adaptiveCSS: true},
    startup: {typeset: false},
  };
  require(path.join(es5, "startup.js"));
  await MathJax.startup.promise;
  const adaptor = MathJax.startup.adaptor;
  const html = [], errors = [];
  request.formulas.forEach(([source, display], index) => {
    try {
      MathJax.texReset();
      html.push(adaptor.outerHTML(MathJax.tex2chtml(source, {display: !!display})));
    } catch (error) {
      html.push("");
      errors.push([index, String(error && error.message ? error.message : error)]);
    }
  });
  const css = adaptor.textContent(MathJax.chtmlStylesheet()) + ASSISTIVE_AS_TEXT;
  return {html, glyphs: {}, css, errors, version: MathJax.version};
}

readStdin().then((text) => {
  const request = JSON.parse(text);
  const output = request.output || "svg";
  if (output !== "svg" && output !== "chtml") {
    throw new Error(`output must be "svg" or "chtml", not ${JSON.stringify(output)}`);
  }
  return output === "svg" ? renderV4(request, dir) : renderV3(request, dir);
}).then((reply) => {
  process.stdout.write(JSON.stringify(reply));
}).catch((error) => {
  process.stderr.write("render_math.js: " + (error && error.stack ? error.stack : error) + "\n");
  process.exit(1);
});
