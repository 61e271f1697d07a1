/* Rotations book: the book's TeX rendered once, when the site is built, so that no page carries a TeX
 * engine (see _ext/static_math.py, which calls this script at the end of every build).
 *
 * Uses the MathJax 3 components of the pinned PyPI package django-static-mathjax (mathjax-full 3.2.2, the
 * same files whose fonts the site serves) under node, with MathJax's own LiteDOM.
 *
 *   node tools/render_math.js <mathjax es5 dir> < request.json > reply.json
 *
 * request: {"tex": {...MathJax tex options...}, "fontURL": "...", "formulas": [[tex, display], ...]}
 * reply:   {"html": [outerHTML of each formula's mjx-container], "css": "<the stylesheet for all of them>",
 *           "errors": [[index, message], ...]}
 * Each container holds the CHTML drawing (aria-hidden) and a MathML copy for assistive technology
 * (a11y/assistive-mml), the same markup MathJax produces in a browser. A formula MathJax cannot read is an
 * error (no red "undefined macro" box in the published page): noundefined is left out of the packages. */
"use strict";

const path = require("path");

const es5 = path.resolve(process.argv[2] || "");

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
  global.MathJax = {
    loader: {paths: {mathjax: es5}, require: require,
             load: ["adaptors/liteDOM", "input/tex-full", "output/chtml", "a11y/assistive-mml"]},
    tex: tex,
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
        html.push(adaptor.outerHTML(MathJax.tex2chtml(source, {display: !!display})));
      } catch (error) {
        html.push("");
        errors.push([index, String(error && error.message ? error.message : error)]);
      }
    });
    const css = adaptor.textContent(MathJax.chtmlStylesheet());
    process.stdout.write(JSON.stringify({html, css, errors, version: MathJax.version}));
  });
}).catch((error) => {
  process.stderr.write("render_math.js: " + (error && error.stack ? error.stack : error) + "\n");
  process.exit(1);
});
