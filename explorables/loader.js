// Loader of the explorables (added by _ext/explorables.py only to pages that have one). It shows the
// placeholders, and when one comes near the viewport loads the stylesheet, the rotation module, the shared
// drawing code and that explorable's own file, all from this directory of the site; nothing before.
(function () {
  "use strict";
  const script = document.currentScript;
  const base = new URL(".", script ? script.src : document.baseURI).href;
  const boxes = Array.from(document.querySelectorAll(".rotlib-explorable"));
  if (!boxes.length) { return; }
  const cache = new Map();
  function load(file) {
    if (!cache.has(file)) {
      cache.set(file, new Promise((resolve, reject) => {
        const css = file.endsWith(".css");
        const el = document.createElement(css ? "link" : "script");
        if (css) { el.rel = "stylesheet"; el.href = base + file; } else { el.src = base + file; el.async = false; }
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
    Promise.all([load("explorables.css"), load("rotmath.js"), load("core.js")])
      .then(() => load(`${name}.js`))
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
  }, { rootMargin: "200px 0px" });
  boxes.forEach((box) => observer.observe(box));
})();
