// Loader of the explorables (added by _ext/explorables.py only to pages that have one). It shows the
// placeholders, and when one comes within 600 px of the viewport loads its bundle (the stylesheet, the
// rotation module, the shared drawing code and the explorable's own code) from this directory of the site;
// nothing before.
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
  if (!("IntersectionObserver" in window)) { boxes.forEach(start); return; }
  const observer = new IntersectionObserver((entries) => {
    for (const entry of entries) {
      if (entry.isIntersecting) { observer.unobserve(entry.target); start(entry.target); }
    }
  }, { rootMargin: "600px 0px" });  // "near": as MathJax's lazy typesetting (lazyMargin)
  boxes.forEach((box) => observer.observe(box));
})();
