/* Rotations book: the reader's progress, kept in this browser (localStorage "rotlib-progress"), never sent.
 *
 * - Answer boxes: what was typed and the last verdict come back after a reload, per exercise and per
 *   variant (seed); the last variant shown comes back too. The status at each exercise's title (solved /
 *   attempted / not started) and the line under a chapter's title are updated in place (the build writes them,
 *   _ext/progress.py, so that nothing moves when they change).
 * - The sidebar: "solved/total" beside each chapter with exercises (data-exercises lists their ids).
 * - progress.html: per chapter solved / attempted / left, the date of the last attempt, a total; export to a
 *   JSON file, import (refusing malformed, oversized or foreign files: nothing is changed), reset.
 *
 * Stored (and exported) as {"format": "rotlib-progress", "schema": 1, "exercises": {"<id>": {"current": seed,
 * "variants": {"<seed>": {"answer": text, "correct": true|false|null, "feedback": text, "at": ISO date or null,
 * "solved": true|false}}}}} ("correct" and "feedback" are the verdict of the answer as typed, null when it was
 * edited since; "at" the last Check; "solved" whether that variant was ever answered right)
 * (README.md, "Progress"). Exercises or variants the site no longer has are dropped without a word. Storage
 * that is disabled, full or unreadable leaves the book working (progress kept for this page only) and is said
 * once, quietly, on the progress page. The answer data is not loaded here. */
(function () {
  "use strict";
  var KEY = "rotlib-progress";
  var FORMAT = "rotlib-progress";
  var SCHEMA = 1;
  var MAX_FILE_BYTES = 256 * 1024;
  var MAX_TEXT = 4000;
  var state = {exercises: {}};
  var problem = "";  // why the progress is not kept ("" when it is)

  /* ---- storage ---- */

  function storage() {  // (the page's stand-in for a storage the browser refuses keeps nothing: _ext/lighten.py)
    try { var store = window.localStorage; return store && !store.rotlibMemory ? store : null; } catch (error) { return null; }
  }

  function load() {
    var store = storage();
    var text = null;
    if (!store) { problem = "disabled"; return; }
    try { text = store.getItem(KEY); } catch (error) { problem = "disabled"; return; }
    if (text === null) { return; }
    var parsed = null;
    try { parsed = JSON.parse(text); } catch (error) { parsed = null; }
    var checked = parsed && validate(parsed);
    if (!checked || checked.error) { problem = "corrupted"; return; }
    state = checked.value;
  }

  function save() {
    var store = storage();
    if (!store) { problem = "disabled"; return false; }
    if (problem === "corrupted") { problem = ""; }  // the reader's new work replaces what could not be read
    try {
      store.setItem(KEY, JSON.stringify({format: FORMAT, schema: SCHEMA, exercises: state.exercises}));
      if (problem === "full") { problem = ""; }
      return true;
    } catch (error) {
      problem = error && (error.name === "QuotaExceededError" || error.code === 22) ? "full" : "disabled";
      return false;
    }
  }

  /* ---- the schema: a stored or imported object, checked field by field ---- */

  function isPlainObject(value) {
    return value !== null && typeof value === "object" && !Array.isArray(value);
  }

  function validate(data) {
    if (!isPlainObject(data)) { return {error: "malformed", reason: "it is not a JSON object"}; }
    if (data.format !== FORMAT) {
      return {error: "foreign", reason: "it is not a progress file of this book (no \"format\": \"" + FORMAT + "\")"};
    }
    if (typeof data.schema !== "number" || Math.floor(data.schema) !== data.schema) {
      return {error: "malformed", reason: "its \"schema\" is not a whole number"};
    }
    if (data.schema > SCHEMA) {
      return {error: "foreign", reason: "it was made by a newer version of the book (schema " + data.schema + ")"};
    }
    if (data.schema < 1) { return {error: "malformed", reason: "its \"schema\" is " + data.schema}; }
    if (!isPlainObject(data.exercises)) { return {error: "malformed", reason: "it has no \"exercises\" object"}; }
    var out = {};
    var ids = Object.keys(data.exercises);
    for (var i = 0; i < ids.length; i++) {
      var id = ids[i], entry = data.exercises[id];
      var where = "exercise \"" + id.slice(0, 60) + "\"";
      if (!isPlainObject(entry) || !isPlainObject(entry.variants)) {
        return {error: "malformed", reason: where + " has no \"variants\" object"};
      }
      if (entry.current !== undefined && !isSeed(entry.current)) {
        return {error: "malformed", reason: where + ": \"current\" is not a variant number"};
      }
      var variants = {};
      var seeds = Object.keys(entry.variants);
      for (var j = 0; j < seeds.length; j++) {
        var seed = seeds[j], kept = entry.variants[seed];
        if (!/^[0-9]{1,6}$/.test(seed) || !isPlainObject(kept)) {
          return {error: "malformed", reason: where + ": variant \"" + seed.slice(0, 20) + "\" is not a variant record"};
        }
        if (typeof kept.answer !== "string" || kept.answer.length > MAX_TEXT
            || (kept.feedback !== undefined && (typeof kept.feedback !== "string" || kept.feedback.length > MAX_TEXT))) {
          return {error: "malformed", reason: where + ": an answer or a verdict is not text (or is too long)"};
        }
        if (kept.correct !== true && kept.correct !== false && kept.correct !== null && kept.correct !== undefined) {
          return {error: "malformed", reason: where + ": \"correct\" is not true, false or null"};
        }
        if (kept.at !== undefined && kept.at !== null && (typeof kept.at !== "string" || isNaN(Date.parse(kept.at)))) {
          return {error: "malformed", reason: where + ": \"at\" is not a date"};
        }
        if (kept.solved !== undefined && typeof kept.solved !== "boolean") {
          return {error: "malformed", reason: where + ": \"solved\" is not true or false"};
        }
        variants[seed] = {answer: kept.answer, correct: kept.correct === undefined ? null : kept.correct,
                          feedback: kept.feedback || "", at: kept.at || null,
                          solved: kept.solved === true || kept.correct === true};
      }
      out[id] = {current: entry.current === undefined ? 0 : entry.current, variants: variants};
    }
    return {value: {exercises: out}};
  }

  function isSeed(value) {
    return typeof value === "number" && Math.floor(value) === value && value >= 0 && value < 1e6;
  }

  /* What this site still has: exercise ids with their seeds, from the page (answer boxes, the sidebar, the
   * progress page). Only the exercises this page knows are pruned; the others are kept as they are. */
  function known() {
    var map = {};
    document.querySelectorAll("[data-rotlib-seeds]").forEach(function (node) {
      map[node.getAttribute("data-rotlib-exercise")] = node.getAttribute("data-rotlib-seeds").split(" ");
    });
    return map;
  }

  var dropped = 0;

  function prune(exercises, siteExercises) {
    var all = document.querySelector("[data-rotlib-all-exercises]");  // the progress page lists every exercise
    Object.keys(exercises).forEach(function (id) {
      var seeds = siteExercises[id];
      if (!seeds) {
        if (all) { delete exercises[id]; dropped += 1; }
        return;
      }
      Object.keys(exercises[id].variants).forEach(function (seed) {
        if (seeds.indexOf(seed) < 0) { delete exercises[id].variants[seed]; dropped += 1; }
      });
      if (seeds.indexOf(String(exercises[id].current)) < 0) { exercises[id].current = Number(seeds[0]); }
    });
    return exercises;
  }

  /* ---- status ---- */

  function statusOf(id) {
    var entry = state.exercises[id];
    if (!entry) { return "new"; }
    var status = "new";
    Object.keys(entry.variants).forEach(function (seed) {
      var kept = entry.variants[seed];
      if (kept.solved) { status = "solved"; } else if (kept.at && status !== "solved") { status = "tried"; }
    });
    return status;
  }

  var STATUS_TEXT = {solved: "solved", tried: "attempted", "new": "not started"};

  function lastAttempt(ids) {
    var last = null;
    ids.forEach(function (id) {
      var entry = state.exercises[id];
      if (!entry) { return; }
      Object.keys(entry.variants).forEach(function (seed) {
        var at = entry.variants[seed].at;
        if (at && (!last || at > last)) { last = at; }
      });
    });
    return last;
  }

  function day(iso) {
    var date = new Date(iso);
    return date.getFullYear() + "-" + String(date.getMonth() + 1).padStart(2, "0") + "-" +
      String(date.getDate()).padStart(2, "0");
  }

  function counts(ids) {
    var result = {solved: 0, tried: 0, "new": 0, total: ids.length};
    ids.forEach(function (id) { result[statusOf(id)] += 1; });
    return result;
  }

  function idsOf(node) {
    return (node.getAttribute("data-exercises") || "").split(" ").filter(Boolean);
  }

  function setText(node, text) {
    if (node && node.textContent !== text) { node.textContent = text; }
  }

  function render() {
    document.querySelectorAll(".rotlib-status[data-rotlib-exercise]").forEach(function (badge) {
      var status = statusOf(badge.getAttribute("data-rotlib-exercise"));
      badge.setAttribute("data-status", status);
      setText(badge.querySelector(".rotlib-status-text"), STATUS_TEXT[status]);
    });
    document.querySelectorAll(".rotlib-toc-progress").forEach(function (node) {
      var c = counts(idsOf(node));
      setText(node.querySelector(".rotlib-toc-count"), c.solved + "/" + c.total);
      setText(node.querySelector(".visually-hidden"), ", exercises solved: " + c.solved + " of " + c.total);
    });
    document.querySelectorAll(".rotlib-chapter-progress").forEach(function (node) {
      var c = counts(idsOf(node));
      // (as long as the build's text: nothing under the title moves)
      setText(node.querySelector(".rotlib-chapter-count"), "Exercises solved: " + c.solved + "/" + c.total);
    });
    document.querySelectorAll(".rotlib-progress-chapter").forEach(function (node) {
      var ids = idsOf(node), c = counts(ids), last = lastAttempt(ids);
      setText(node.querySelector(".rotlib-progress-counts"), c.solved + " solved, " + c.tried + " attempted, " +
        (c["new"]) + " left" + (last ? "; last attempt " + day(last) : ""));
    });
    document.querySelectorAll(".rotlib-progress-when[data-rotlib-exercise]").forEach(function (node) {
      var last = lastAttempt([node.getAttribute("data-rotlib-exercise")]);
      setText(node, last ? "last attempt " + day(last) : "");
    });
    var total = document.querySelector(".rotlib-progress-total");
    if (total) {
      var everything = idsOf(total), c = counts(everything), last = lastAttempt(everything);
      setText(total, "In all: " + c.solved + " of " + c.total + " exercises solved, " + c.tried + " attempted, " +
        c["new"] + " not started." + (last ? " Last attempt: " + day(last) + "." : " No attempt yet."));
    }
    var note = document.querySelector(".rotlib-progress-note");
    if (note) {
      var text = {
        disabled: "This browser does not let the book keep anything (storage is disabled, as in a private " +
          "window): your answers are kept only until you leave the page.",
        full: "This browser's storage for the book is full: your latest answers could not be kept.",
        corrupted: "The progress kept in this browser could not be read; it starts afresh (your next answer " +
          "replaces it)."
      }[problem] || "";
      setText(note, text);
      note.hidden = !text;
    }
  }

  /* ---- answer boxes ---- */

  function exerciseOf(node) { return node.closest ? node.closest(".rotlib-exercise") : null; }

  function entryFor(id) {
    if (!state.exercises[id]) { state.exercises[id] = {current: 0, variants: {}}; }
    return state.exercises[id];
  }

  function restoreBoxes() {
    if (!window.rotlibExercises) { return; }
    document.querySelectorAll(".rotlib-exercise .rotlib-answer-form").forEach(function (form) {
      var entry = state.exercises[form.getAttribute("data-exercise")];
      if (!entry) { return; }
      var kept = entry.variants[String(entry.current)];
      window.rotlibExercises.restore(exerciseOf(form), entry.current, kept ? kept.answer : "",
                                     kept ? kept.correct : null, kept ? kept.feedback : "");
    });
  }

  function wireBoxes() {
    document.addEventListener("rotlib:checked", function (event) {
      var d = event.detail, entry = entryFor(d.exercise);
      entry.current = d.seed;
      var before = entry.variants[String(d.seed)];
      entry.variants[String(d.seed)] = {answer: String(d.answer).slice(0, MAX_TEXT), correct: d.correct === true,
                                        feedback: String(d.feedback || "").slice(0, MAX_TEXT),
                                        at: new Date().toISOString(),
                                        solved: d.correct === true || !!(before && before.solved)};
      save();
      render();
    });
    document.addEventListener("rotlib:variant", function (event) {
      var d = event.detail, entry = entryFor(d.exercise);
      entry.current = d.seed;
      var kept = entry.variants[String(d.seed)];
      if (kept) { window.rotlibExercises.restore(event.target, d.seed, kept.answer, kept.correct, kept.feedback); }
      save();
    });
    var pending = null;
    document.addEventListener("input", function (event) {
      var input = event.target;
      if (!input.classList || !input.classList.contains("rotlib-answer")) { return; }
      var form = input.closest(".rotlib-answer-form"), exercise = exerciseOf(input);
      var seed = window.rotlibExercises.seedShown(exercise);
      var entry = entryFor(form.getAttribute("data-exercise"));
      entry.current = seed;
      var kept = entry.variants[String(seed)];
      // a typed answer is kept; its verdict went with the previous text (the box clears it too)
      entry.variants[String(seed)] = {answer: input.value.slice(0, MAX_TEXT), correct: null, feedback: "",
                                      at: kept ? kept.at : null, solved: !!(kept && kept.solved)};
      clearTimeout(pending);
      pending = setTimeout(save, 300);
    });
  }

  /* ---- the progress page ---- */

  function message(text) {
    setText(document.querySelector(".rotlib-progress-message"), text);
  }

  function exportFile() {
    var data = {format: FORMAT, schema: SCHEMA, exported: new Date().toISOString(), exercises: state.exercises};
    var blob = new Blob([JSON.stringify(data, null, 1)], {type: "application/json"});
    var link = document.createElement("a");
    link.href = URL.createObjectURL(blob);
    link.download = "rotations-progress-" + day(data.exported) + ".json";
    document.body.appendChild(link);
    link.click();
    setTimeout(function () { URL.revokeObjectURL(link.href); link.remove(); }, 1000);
    message("Progress saved as " + link.download + ".");
  }

  function importFile(file) {
    if (!file) { return; }
    if (file.size > MAX_FILE_BYTES) {
      message("Not imported: the file is too large (" + Math.round(file.size / 1024) + " KB; a progress file is " +
              "at most " + MAX_FILE_BYTES / 1024 + " KB). Nothing was changed.");
      return;
    }
    var reader = new FileReader();
    reader.onload = function () {
      var data = null;
      try { data = JSON.parse(String(reader.result)); } catch (error) {
        message("Not imported: the file is not JSON (" + error.message + "). Nothing was changed.");
        return;
      }
      var checked = validate(data);
      if (checked.error) {
        message("Not imported: " + checked.reason + ". Nothing was changed.");
        return;
      }
      state = {exercises: prune(checked.value.exercises, known())};
      var kept = save();
      render();
      message("Imported: " + counts(idsOf(document.querySelector(".rotlib-progress-total"))).solved +
              " exercises solved." + (kept ? "" : " (This browser cannot keep it beyond this page.)"));
    };
    reader.onerror = function () { message("Not imported: the file could not be read. Nothing was changed."); };
    reader.readAsText(file);
  }

  function reset() {
    if (!window.confirm("Erase all your answers and progress kept in this browser? This cannot be undone " +
                        "(export them first to keep a copy).")) {
      message("Nothing was erased.");
      return;
    }
    state = {exercises: {}};
    var store = storage();
    try { if (store) { store.removeItem(KEY); } } catch (error) { /* disabled: nothing was kept */ }
    if (problem === "corrupted" || problem === "full") { problem = ""; }
    render();
    message("Progress erased.");
  }

  function wireProgressPage() {
    var exportButton = document.querySelector(".rotlib-progress-export");
    if (!exportButton) { return; }
    exportButton.addEventListener("click", exportFile);
    var input = document.querySelector(".rotlib-progress-import");
    input.addEventListener("change", function () {
      importFile(input.files && input.files[0]);
      input.value = "";
    });
    document.querySelector(".rotlib-progress-reset").addEventListener("click", reset);
    if (!problem) {  // the note says whether the browser keeps anything at all
      var store = storage();
      try { store.setItem(KEY + "-probe", "1"); store.removeItem(KEY + "-probe"); } catch (error) {
        problem = error && (error.name === "QuotaExceededError" || error.code === 22) ? "full" : "disabled";
      }
    }
  }

  function init() {
    load();
    state.exercises = prune(state.exercises, known());
    if (dropped && !problem) { save(); }  // what the site no longer has goes, without a word
    wireBoxes();
    restoreBoxes();
    wireProgressPage();
    render();
  }

  if (document.readyState === "loading") {
    document.addEventListener("DOMContentLoaded", init);
  } else {
    init();
  }
})();
