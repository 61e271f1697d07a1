// Loader of the explorables (added by _ext/explorables.py only to pages that have one). It shows the
// placeholders, and when one comes within a screen and a half of the viewport loads its bundle (the stylesheet, the
// rotation module, the shared drawing code and the explorable's own code) from this directory of the site;
// nothing before (a jump inside the page starts the ones near its target when it is asked for).
(function () {
  "use strict";
  const script = document.currentScript;
  const base = new URL(".", script ? script.src : document.baseURI).href;
  const boxes = Array.from(document.querySelectorAll(".rotlib-explorable"));
  if (!boxes.length) { return; }
  const cache = new Map();
  // One request per explorable: bundle-<name>.js (made by _ext/explorables.py from rotmath.js, core.js, the
  // stylesheet and <name>.js).
  function load(file) {
    if (!cache.has(file)) {
      cache.set(file, new Promise((resolve, reject) => {
        const el = document.createElement("script");
        el.src = base + file;
        el.onload = () => resolve(el);
        el.onerror = () => reject(new Error(`explorables: could not load ${file}`));
        document.head.appendChild(el);
      }));
    }
    return cache.get(file);
  }
  function start(box) {
    const name = box.dataset.explorable;
    performance.mark(`explorable-start:${box.id}`);
    load(`bundle-${name}.js`)
      .then(() => window.RotlibExplorables.mount(box))
      .catch((error) => {
        box.classList.add("rx-failed");
        box.querySelector(".rotlib-explorable-waiting").textContent =
          "This interactive figure could not load; the static figure shows the same idea.";
        console.warn(error);
      });
  }
  for (const box of boxes) { box.hidden = false; }
  const started = new Set();
  function startOnce(box) {
    if (started.has(box)) { return; }
    started.add(box);
    if (observer) { observer.unobserve(box); }
    start(box);
  }
  const observer = "IntersectionObserver" in window ? new IntersectionObserver((entries) => {
    for (const entry of entries) { if (entry.isIntersecting) { startOnce(entry.target); } }
  }, { rootMargin: "150% 0px" }) : null;  // "near": a screen and a half ahead, so that neither a scrolling
  // reader nor one paging down (Page Down and the space bar move by almost a screen) finds it loading
  if (!observer) { boxes.forEach(startOnce); return; }
  boxes.forEach((box) => observer.observe(box));
  // A jump by script (scrollIntoView, find in page) gives no hint before it. Its scroll event comes at the start
  // of the frame that shows the new place, before that frame is painted; the observer reports after the paint.
  function nearViewport() {
    for (const box of boxes) {
      if (started.has(box)) { continue; }
      const { top, bottom } = box.getBoundingClientRect();
      if (bottom > -1.5 * window.innerHeight && top < 2.5 * window.innerHeight) { startOnce(box); }  // the observer's margin
    }
    if (started.size === boxes.length) { window.removeEventListener("scroll", nearViewport); }
  }
  window.addEventListener("scroll", nearViewport, { passive: true });

  // A jump (a link to a place in this page, the address's #fragment, the back button) lands far from where
  // the page was: the explorables near its target start as soon as the jump is asked for, one frame before
  // the observer would see them (on a pointer, already when the button goes down on the link).
  function nearTarget(hash) {
    let target = null;
    try { target = hash && hash.length > 1 ? document.getElementById(decodeURIComponent(hash.slice(1))) : null; }
    catch (error) { target = null; }  // a malformed %-escape: no target
    if (!target) { return; }
    const top = target.getBoundingClientRect().top;
    for (const box of boxes) {
      const offset = box.getBoundingClientRect().top - top;
      if (offset > -1.5 * window.innerHeight && offset < 2.5 * window.innerHeight) { startOnce(box); }
    }
  }
  function linkHash(event) {
    const link = event.target instanceof Element ? event.target.closest("a[href]") : null;
    if (!link || link.origin !== location.origin || link.pathname !== location.pathname) { return null; }
    return link.hash;
  }
  document.addEventListener("pointerdown", (event) => nearTarget(linkHash(event)), { capture: true, passive: true });
  document.addEventListener("click", (event) => nearTarget(linkHash(event)), { capture: true, passive: true });
  window.addEventListener("hashchange", () => nearTarget(location.hash));
  nearTarget(location.hash);
})();
