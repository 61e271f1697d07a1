/* Rotations book: typesets the page's math progressively with the self-hosted MathJax (see _config.yml and
 * _ext/rotlib_book.py). MathJax starts with `startup.typeset: false`; then the formulas on and near the
 * first screen are typeset at once, the rest in small batches in document order (the page stays
 * responsive). Until a formula is typeset its TeX source stays in the page, so a screen reader always has a
 * text form (typeset formulas carry MathML for assistive technology, a11y/assistive-mml).
 * `window.rotlibMath.done` resolves when every formula is typeset (the tests and the PDF build wait for it).
 * The printable build typesets everything during MathJax's startup instead (startup.typeset stays true). */
(function () {
  "use strict";
  var BATCH = 25;
  var MARGIN = 400; // px above and below the viewport counted as "first screen"
  var resolveDone;
  window.rotlibMath = { done: new Promise(function (resolve) { resolveDone = resolve; }) };

  function pending() {
    return Array.prototype.filter.call(document.querySelectorAll(".math"), function (element) {
      return !element.querySelector("mjx-container");
    });
  }

  function nearScreen(element) {
    var box = element.getBoundingClientRect();
    return box.bottom > -MARGIN && box.top < window.innerHeight + MARGIN;
  }

  function nextTick() {
    return new Promise(function (resolve) { setTimeout(resolve, 0); });
  }

  function typesetRest(rest) {
    if (!rest.length) { return Promise.resolve(); }
    return nextTick().then(function () {
      return MathJax.typesetPromise(rest.slice(0, BATCH));
    }).then(function () { return typesetRest(rest.slice(BATCH)); });
  }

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

  function start() {
    if (!window.MathJax || !MathJax.startup || !MathJax.startup.promise) { resolveDone(); return; }
    var progressive = !!(MathJax.config && MathJax.config.startup && MathJax.config.startup.typeset === false);
    MathJax.startup.promise.then(function () {
      if (!progressive) { return null; }
      var all = pending();
      var first = all.filter(nearScreen);
      var rest = all.filter(function (element) { return first.indexOf(element) < 0; });
      return MathJax.typesetPromise(first).then(function () { return typesetRest(rest); });
    }).then(function () { markScrollable(); resolveDone(); }, function (error) {
      if (window.console) { console.error("MathJax: " + (error && error.message ? error.message : error)); }
      resolveDone();
    });
  }

  // MathJax's script is deferred: it has run (MathJax.startup exists) when DOMContentLoaded fires.
  if (document.readyState === "loading") {
    document.addEventListener("DOMContentLoaded", start);
  } else {
    start();
  }
})();
