/* Rotations book: wires the exercise answer boxes rendered by the `rotlib-exercises` directive.
 * Each exercise holds one `.rotlib-variant` per precomputed seed. The checker specs (with the reference
 * answers) are not in the page: the first Check loads the page's answer data, a script named by the form's
 * `data-answers` (relative to the site root), which fills `window.rotlibAnswers["<exercise>/<seed>"]`.
 * The check runs here, with RotlibChecker (_static/rotlib-checker.js): no server. Feedback is set with
 * textContent only; it is cleared as soon as the typed answer changes.
 * Each verdict and each change of variant is announced to other scripts as a DOM event on the exercise
 * ("rotlib:checked" with {exercise, seed, answer, correct, feedback}; "rotlib:variant" with {exercise, seed}):
 * _static/rotlib-progress.js keeps them. window.rotlibExercises.restore() puts a kept answer back. */
(function () {
  "use strict";

  /* Every variant of the exercise, in order. The variants after the first wait inert in a <template> (no style,
   * no layout: _ext/exercises.py, LATER_VARIANT) until the first call here puts them in the page, hidden. */
  function variantsOf(exercise) {
    exercise.querySelectorAll("template.rotlib-later-variant").forEach(function (later) {
      later.replaceWith(document.importNode(later.content, true));
    });
    return Array.prototype.slice.call(exercise.querySelectorAll(".rotlib-variant"));
  }

  function shownIndex(exercise) {
    return Number(exercise.getAttribute("data-variant-index") || "0");
  }

  /* The seed of the variant shown (the first one until another is asked for: no variant is put in the page). */
  function seedShown(exercise) {
    return seedOf(shownIndex(exercise) ? currentVariant(exercise) : exercise.querySelector(".rotlib-variant"));
  }

  function currentVariant(exercise) {
    var variants = variantsOf(exercise);
    return variants[shownIndex(exercise)] || variants[0];
  }

  var loading = {};

  function siteRoot() {
    var root = document.documentElement.getAttribute("data-content_root");
    if (root === null && window.DOCUMENTATION_OPTIONS) { root = DOCUMENTATION_OPTIONS.URL_ROOT || ""; }
    return root || "";
  }

  function loadAnswers(form) {
    var path = form.getAttribute("data-answers");
    if (!path) { return Promise.reject(new Error("this page names no answer data")); }
    if (!loading[path]) {
      loading[path] = new Promise(function (resolve, reject) {
        var script = document.createElement("script");
        script.src = siteRoot() + path;
        script.onload = function () { resolve(); };
        script.onerror = function () {
          delete loading[path];
          reject(new Error("the answer data (" + path + ") did not load"));
        };
        document.head.appendChild(script);
      });
    }
    return loading[path];
  }

  function specOf(exercise, form, variant) {
    var key = form.getAttribute("data-exercise") + "/" + variant.querySelector(".rotlib-variant-data").getAttribute("data-seed");
    var spec = (window.rotlibAnswers || {})[key];
    if (!spec) { throw new Error("no answer data for " + key); }
    return spec;
  }

  function showFeedback(form, correct, message) {
    var line = form.querySelector(".rotlib-feedback");
    line.textContent = message;
    line.classList.toggle("rotlib-correct", correct === true);
    line.classList.toggle("rotlib-incorrect", correct === false);
  }

  function seedOf(variant) {
    return Number(variant.querySelector(".rotlib-variant-data").getAttribute("data-seed"));
  }

  function announce(exercise, name, detail) {
    detail.exercise = exercise.querySelector(".rotlib-answer-form").getAttribute("data-exercise");
    detail.seed = seedShown(exercise);
    exercise.dispatchEvent(new CustomEvent(name, {bubbles: true, detail: detail}));
  }

  function check(exercise, form) {
    var text = form.querySelector(".rotlib-answer").value;
    loadAnswers(form).then(function () {
      if (typeof RotlibChecker === "undefined") {
        throw new Error("the checker script (rotlib-checker.js) did not load");
      }
      if (form.querySelector(".rotlib-answer").value !== text) { return; }  // changed meanwhile: no stale verdict
      var result = RotlibChecker.check(specOf(exercise, form, currentVariant(exercise)), text);
      var correct = result.correct === true;
      var message = result.feedback || (correct ? "Correct." : "Not correct.");
      showFeedback(form, correct, (correct ? "\u2713 " : "\u2717 ") + message);
      announce(exercise, "rotlib:checked", {answer: text, correct: correct, feedback: message});
    }).catch(function (error) {
      showFeedback(form, null, "Could not check this answer: " + error.message);
    });
  }

  /* What a screen reader says when "New variant" changes the statement: the statement's text, with each
   * formula as its MathML text (typeset) or its TeX source (not typeset yet). */
  function statementText(variant) {
    var parts = [];
    Array.prototype.forEach.call(variant.children, function (child) {
      if (child.matches(".rotlib-interactive, .rotlib-solution-part")) { return; }
      var copy = child.cloneNode(true);
      copy.querySelectorAll("mjx-container").forEach(function (math) {
        var mml = math.querySelector("mjx-assistive-mml");
        math.replaceWith(document.createTextNode(" " + (mml ? mml.textContent : "") + " "));
      });
      parts.push(copy.textContent);
    });
    return parts.join(" ").replace(/\s+/g, " ").trim();
  }

  function showVariant(exercise, index) {
    var variants = variantsOf(exercise);
    index = ((index % variants.length) + variants.length) % variants.length;
    variants.forEach(function (variant, i) {
      variant.classList.toggle("rotlib-hidden", i !== index);
      var details = variant.querySelector("details.rotlib-solution");
      if (details) { details.open = false; }
    });
    exercise.setAttribute("data-variant-index", String(index));
    var form = exercise.querySelector(".rotlib-answer-form");
    if (form) {
      form.querySelector(".rotlib-answer").value = "";
      showFeedback(form, null, "");
      var status = form.querySelector(".rotlib-variant-status");
      if (status) {
        status.textContent = "New variant (" + (index + 1) + " of " + variants.length + "): " +
          statementText(variants[index]);
      }
      announce(exercise, "rotlib:variant", {});
    }
  }

  /* A kept answer back in its box: the variant of that seed shown, the answer typed, the verdict it got
   * (correct: true, false, or null for none). No answer data is loaded. */
  function restore(exercise, seed, answer, correct, feedback) {
    var form = exercise.querySelector(".rotlib-answer-form");
    if (!form) { return false; }
    var shown = shownIndex(exercise);
    var index = Number(seed) === seedShown(exercise) ? shown : variantsOf(exercise).map(seedOf).indexOf(Number(seed));
    if (index < 0) { return false; }
    if (index !== shown) {
      variantsOf(exercise).forEach(function (variant, i) { variant.classList.toggle("rotlib-hidden", i !== index); });
      exercise.setAttribute("data-variant-index", String(index));
    }
    form.querySelector(".rotlib-answer").value = answer || "";
    showFeedback(form, correct === true || correct === false ? correct : null,
                 correct === true || correct === false ? (correct ? "\u2713 " : "\u2717 ") + (feedback || "") : "");
    return true;
  }

  window.rotlibExercises = {restore: restore, seedShown: seedShown, variants: variantsOf};

  function wire(exercise) {
    var form = exercise.querySelector(".rotlib-answer-form");
    if (!form) { return; }
    exercise.setAttribute("data-variant-index", "0");
    form.addEventListener("submit", function (event) {
      event.preventDefault();
      check(exercise, form);
    });
    // A verdict belongs to the answer it judged: editing the answer clears it.
    form.querySelector(".rotlib-answer").addEventListener("input", function () {
      if (form.querySelector(".rotlib-feedback").textContent) { showFeedback(form, null, ""); }
    });
    var next = form.querySelector(".rotlib-new-variant");
    if (next) {
      next.addEventListener("click", function () {
        showVariant(exercise, shownIndex(exercise) + 1);
      });
    }
  }

  function init() {
    document.querySelectorAll(".rotlib-exercise").forEach(wire);
  }

  if (document.readyState === "loading") {
    document.addEventListener("DOMContentLoaded", init);
  } else {
    init();
  }
})();
