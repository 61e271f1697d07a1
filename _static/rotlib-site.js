/* Rotations book: site-wide behaviour on top of sphinx-book-theme.
 * - The book-wide code switch: one button ("Show all code", aria-pressed) that opens or closes every
 *   collapsed code cell of the page (cells tagged `hide-input`) and remembers the choice for every page
 *   (localStorage "rotlib-code": "shown" or "hidden").
 * - Buttons of the theme (colour mode, search, sidebars) keep the keyboard focus after they are used.
 * - The phone's sidebar drawers close on a tap of an entry and on Escape.
 * - Downloads save their file, also from file:// (notebooks, sources and the PDF from their script copies).
 * - Search (the search page): chapters whose title matches first; a snippet for each result, from the text
 *   the build writes (formulas as "[formula]"), also from file://. */
(function () {
  "use strict";
  var STORAGE_KEY = "rotlib-code";
  var CELLS = ".tag_hide-input > details.hide";

  function stored() {
    try { return window.localStorage.getItem(STORAGE_KEY); } catch (error) { return null; }
  }

  function store(value) {
    try { window.localStorage.setItem(STORAGE_KEY, value); } catch (error) { /* private mode: no memory */ }
  }

  function codeCells() {
    return Array.prototype.slice.call(document.querySelectorAll(CELLS));
  }

  function setAllCode(shown, button) {
    codeCells().forEach(function (details) { details.open = shown; });
    button.setAttribute("aria-pressed", shown ? "true" : "false");
  }

  /* The switch is in the page (_ext/downloads.py writes it under the title): inserting it here, before the
   * article's content, made Chromium restyle the whole article. */
  function wireCodeSwitch() {
    var button = document.querySelector("button.rotlib-code-switch");
    if (!button || !codeCells().length) { return; }
    setAllCode(stored() === "shown", button);
    button.addEventListener("click", function () {
      var show = button.getAttribute("aria-pressed") !== "true";
      setAllCode(show, button);
      store(show ? "shown" : "hidden");
    });
  }

  /* The theme's buttons re-render or open dialogs, and sphinx-book-theme's own click handler blurs them, which
   * drops the focus on <body>; give it back to the pressed button before the press's task ends (a screen
   * reader, or a script asking, never finds it on <body>), and once more after the task, for a theme script
   * that drops it later. */
  var FOCUS_KEEPERS = ".theme-switch-button, .search-button, .search-button-field, .sidebar-toggle";

  function giveFocusBack(button) {
    var active = document.activeElement;
    if (!active || active === document.body || active === document.documentElement) { button.focus(); }
  }

  function keepFocus() {
    var last = null;
    var pressed = null;  // the button of the click being dispatched, until the click reaches the document again
    document.addEventListener("click", function (event) {
      var button = event.target.closest ? event.target.closest(FOCUS_KEEPERS) : null;
      // (a click passed on to a hidden button, see forwardSidebarToggles: the reader pressed another one)
      if (button && !button.getClientRects().length) { return; }
      pressed = button;
      if (!button) { return; }
      last = button;
      setTimeout(function () { giveFocusBack(button); }, 0);
    }, true);
    document.addEventListener("click", function () {  // after the theme's handlers, in the same task
      if (pressed) { giveFocusBack(pressed); }
      pressed = null;
    });
    // A dialog (search, the sidebar on a phone) closed: back to the button that opened it.
    document.addEventListener("close", function () {
      if (!last) { return; }
      var target = last;
      setTimeout(function () { giveFocusBack(target); }, 0);
    }, true);
  }

  /* Each sidebar has two buttons: one in the top bar, one in the article's header. Both themes' scripts bind
   * the first in the page (document.querySelector), the top bar's, which sphinx-book-theme hides; the button
   * the reader sees did nothing (no site navigation nor page contents on a phone or a tablet, no collapsing
   * of the navigation on a wide screen). A press on any other one is passed on to the bound one; focus
   * returns to the pressed button when the sidebar's dialog closes (the theme returns it to the element that
   * had it). */
  function forwardSidebarToggles() {
    ["primary-toggle", "secondary-toggle"].forEach(function (name) {
      var toggles = document.querySelectorAll("." + name);
      var bound = toggles[0];
      Array.prototype.slice.call(toggles, 1).forEach(function (toggle) {
        toggle.addEventListener("click", function (event) {
          event.preventDefault();
          event.stopPropagation();
          bound.click();
        });
      });
    });
  }

  /* The page's contents on a phone (the theme's <dialog>): a tap on one of its entries closes it, then goes
   * there (it stayed open over 3/4 of the screen, the page jumping behind it); Escape closes it too, and the
   * theme gives the focus back to the button that opened it. */
  function closeDrawerOnEntry() {
    document.addEventListener("click", function (event) {
      var link = event.target.closest ? event.target.closest("dialog[open] a[href]") : null;
      if (!link) { return; }
      var dialog = link.closest("dialog");
      var target = new URL(link.href, location.href);
      var samePage = target.origin === location.origin && target.pathname === location.pathname;
      if (!samePage || !target.hash) { dialog.close(); return; }
      event.preventDefault();
      dialog.close();
      setTimeout(function () {  // after the theme put the focus back on the button (that would scroll back up)
        var section = document.getElementById(decodeURIComponent(target.hash.slice(1)));
        history.pushState(null, "", target.hash);
        if (section) {
          section.scrollIntoView();
          if (!section.hasAttribute("tabindex")) { section.setAttribute("tabindex", "-1"); }
          section.focus({preventScroll: true});
        }
      }, 0);
    });
    document.addEventListener("keydown", function (event) {
      if (event.key !== "Escape") { return; }
      var dialog = document.querySelector("dialog.bd-sidebar-primary[open], dialog.bd-sidebar-secondary[open], " +
                                          "dialog[id$='-sidebar-modal'][open]");
      if (dialog) { dialog.close(); }
    }, true);
  }

  /* Search (the search page only): chapters whose title holds the query come first, and each result gets a
   * snippet of the text around the first word of the query, from the page's readable text, which the build
   * writes as a script (_ext/search_snippets.py): no fetch of each result's page (every one failed from
   * file://), no contents list or TeX in the snippets, a snippet for API results too. */
  var SEARCH_TEXT_DIR = "_static/rotlib-search/";
  var loadedTexts = {};

  function queryWords() {
    var query = new URLSearchParams(location.search).get("q") || "";
    return query.toLowerCase().split(/[\s,;:.!?()\[\]{}"'`]+/).filter(function (word) { return word.length > 1; });
  }

  function rankChaptersFirst() {
    // (searchtools.js declares `var Scorer`, a global; its score() is called for every result)
    if (typeof Scorer === "undefined" || Scorer.rotlibRanked) { return; }  // eslint-disable-line no-undef
    var scorer = Scorer;  // eslint-disable-line no-undef
    var base = scorer.score;
    scorer.score = function (result) {
      var score = base ? base(result) : result[4];
      var docname = String(result[0]), anchor = result[2];
      if (docname.indexOf("chapters/") !== 0) { return score; }
      var title = String(result[1] || "").split(" > ")[0].toLowerCase(), words = queryWords();
      var matches = words.length && words.every(function (word) { return title.indexOf(word) >= 0; });
      if (matches && !anchor) { return score + 1000 + Math.round(100 * words.join(" ").length / title.length); }
      return score + 5;  // a chapter before an API page of the same score
    };
    scorer.rotlibRanked = true;
  }

  function pageText(docname) {
    if (!loadedTexts[docname]) {
      loadedTexts[docname] = new Promise(function (resolve) {
        var script = document.createElement("script");
        var root = document.documentElement.getAttribute("data-content_root") || "";
        script.src = root + SEARCH_TEXT_DIR + docname.replace(/\//g, "--") + ".js";
        script.onload = function () { resolve((window.rotlibSearchText || {})[docname] || ""); };
        script.onerror = function () { resolve(""); };
        document.head.appendChild(script);
      });
    }
    return loadedTexts[docname];
  }

  function snippet(text, words) {
    var lower = text.toLowerCase(), at = -1;
    words.forEach(function (word) {
      var found = lower.indexOf(word);
      if (found >= 0 && (at < 0 || found < at)) { at = found; }
    });
    var start = Math.max((at < 0 ? 0 : at) - 100, 0);
    if (start > 0) {  // start at a word
      var space = text.indexOf(" ", start);
      start = space >= 0 && space < (at < 0 ? start + 20 : at) ? space + 1 : start;
    }
    var end = Math.min(start + 240, text.length);
    return (start > 0 ? "\u2026" : "") + text.slice(start, end).trim() + (end < text.length ? "\u2026" : "");
  }

  function addSnippet(item) {
    item.setAttribute("data-rotlib-snippet", "");
    var link = item.querySelector("a[href]");
    if (!link) { return; }
    var suffix = (typeof DOCUMENTATION_OPTIONS !== "undefined" && DOCUMENTATION_OPTIONS.LINK_SUFFIX) || ".html";
    var docname = link.getAttribute("href").split("#")[0];
    if (docname.slice(-suffix.length) === suffix) { docname = docname.slice(0, -suffix.length); }
    pageText(docname).then(function (text) {
      if (!text) { return; }
      var line = document.createElement("p");
      line.className = "context";
      line.textContent = snippet(text, queryWords());
      item.appendChild(line);
    });
  }

  function searchSnippets() {
    var results = document.getElementById("search-results");
    if (typeof Search === "undefined" || !results || typeof DOCUMENTATION_OPTIONS === "undefined") { return; }  // eslint-disable-line no-undef
    DOCUMENTATION_OPTIONS.SHOW_SEARCH_SUMMARY = false;  // (no fetch of each page: the snippets come from here)
    rankChaptersFirst();
    new MutationObserver(function () {
      results.querySelectorAll("ul.search > li:not([data-rotlib-snippet])").forEach(addSnippet);
    }).observe(results, {childList: true, subtree: true});
  }

  /* Downloads save the file (the notebook, the zip, the wheel, the PDF): the header's download menu gets the
   * download attribute the links under the title have (the theme's template cannot give one). From file://
   * Chromium ignores the attribute (a file URL is another origin) and navigates: the notebook's JSON and the
   * page's source show in the tab and the PDF opens in the browser's viewer (the zip and the wheel are saved
   * anyway). For those, the script copy beside the file (_ext/downloads.py file_url_copy writes <name>.js) is
   * loaded at the click and saved as the file; without one the link does what the browser does. */
  var DOWNLOADS = "a.rotlib-download, a.btn-download-notebook-button, a.btn-download-source-button";
  var SCRIPT_COPY = /\.(ipynb|pdf|md|rst)$/;

  function saveBlob(name, blob) {
    var link = document.createElement("a");
    link.href = URL.createObjectURL(blob);
    link.download = name;
    document.body.appendChild(link);
    link.click();
    setTimeout(function () { URL.revokeObjectURL(link.href); link.remove(); }, 1000);
  }

  function copyBlob(copy) {
    if (copy && typeof copy.text === "string") { return new Blob([copy.text], {type: copy.type}); }
    if (!copy || typeof copy.base64 !== "string") { return null; }
    var binary = atob(copy.base64), bytes = new Uint8Array(binary.length);
    for (var i = 0; i < binary.length; i++) { bytes[i] = binary.charCodeAt(i); }
    return new Blob([bytes], {type: copy.type});
  }

  function wireDownloads() {
    document.querySelectorAll(DOWNLOADS).forEach(function (link) {
      link.setAttribute("download", "");
      link.removeAttribute("target");
    });
    if (location.protocol !== "file:") { return; }
    document.addEventListener("click", function (event) {
      var link = event.target.closest ? event.target.closest("a[download]") : null;
      if (!link || !SCRIPT_COPY.test(link.pathname)) { return; }
      event.preventDefault();
      var name = decodeURIComponent(link.pathname.split("/").pop());
      var script = document.createElement("script");
      script.src = link.href + ".js";
      script.onload = function () {
        var blob = copyBlob((window.rotlibDownloads || {})[name]);
        if (blob) { saveBlob(name, blob); } else { location.href = link.href; }
        script.remove();
        if (window.rotlibDownloads) { delete window.rotlibDownloads[name]; }  // (the PDF's copy is 20 MB)
      };
      script.onerror = function () { script.remove(); location.href = link.href; };
      document.head.appendChild(script);
    });
  }

  function init() {
    wireCodeSwitch();
    keepFocus();
    forwardSidebarToggles();
    closeDrawerOnEntry();
    searchSnippets();
    wireDownloads();
  }

  if (document.readyState === "loading") {
    document.addEventListener("DOMContentLoaded", init);
  } else {
    init();
  }
})();
