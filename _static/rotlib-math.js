/* Rotations book: the page's math arrives rendered (MathJax's CHTML and its MathML copy for screen readers,
 * made when the site is built: _ext/static_math.py); no TeX engine runs here. This script only marks the
 * display formulas that are wider than their column. `window.rotlibMath.done` resolves once the math
 * fonts are in and the formulas are measured (the tests and the PDF build wait for it). */
(function () {
  "use strict";

  /* A display formula wider than its column scrolls inside its box (rotlib-book.css); it becomes a Tab stop
   * so that a keyboard can scroll it too, and `data-more` (left, right, both) says on which side it
   * continues (the CSS fades that edge). Formulas that fit are never Tab stops. */
  function markEdges(box) {
    var left = box.scrollLeft > 1;
    var right = box.scrollLeft + box.clientWidth < box.scrollWidth - 1;
    var more = left && right ? "both" : left ? "left" : right ? "right" : null;
    if (more) { box.setAttribute("data-more", more); } else { box.removeAttribute("data-more"); }
  }

  function markScrollable() {
    document.querySelectorAll('mjx-container[display="true"]').forEach(function (box) {
      var scrolls = box.scrollWidth > box.clientWidth + 1;
      if (scrolls && !box.hasAttribute("tabindex")) { box.setAttribute("tabindex", "0"); }
      if (!scrolls && box.getAttribute("tabindex") === "0") { box.removeAttribute("tabindex"); }
      markEdges(box);
    });
  }

  document.addEventListener("scroll", function (event) {
    var box = event.target;
    if (box && box.matches && box.matches('mjx-container[display="true"]')) { markEdges(box); }
  }, true);

  var resizeTimer = null;
  window.addEventListener("resize", function () {
    clearTimeout(resizeTimer);
    resizeTimer = setTimeout(markScrollable, 150);
  });

  // Measured once the math fonts are in: before, the glyphs are laid out in a fallback font.
  function start() {
    return (document.fonts && document.fonts.ready ? document.fonts.ready : Promise.resolve()).then(markScrollable);
  }

  var started = document.readyState === "loading"
    ? new Promise(function (resolve) { document.addEventListener("DOMContentLoaded", resolve); })
    : Promise.resolve();
  window.rotlibMath = { done: started.then(start) };
})();
