"""Each page of the built site loaded once per screen for the whole test run, and measured for every test.

Many tests ask the same pages the same kind of question (is something clipped, does the text move, what does
axe-core find, are the figures readable). Loading a chapter (hundreds of formulas) is most of what such a
test costs, so a page is loaded once per screen (``SCREENS``) and every probe of that screen runs on that one
load, in a fixed order: read-only probes first, then axe-core (it adds a script), and last the
mathematics' fit, which opens every solution and variant and mounts every explorable. The results are kept as JSON in the run's
build directory (one file per page and screen, written under a lock), so every xdist worker shares them;
each test then asserts on the probes it is about, exactly as it did on its own load.

Each load has a context of its own, so what the browser reported for that page (requests that left the site,
console and page errors, failed responses) is kept with it, as ``problems``.
"""
from __future__ import annotations

import fcntl
import json
import re
from pathlib import Path

from measure_math import MEASURE_JS, open_everything
from site_browser import after_layout, wait_for_math, wait_until

DESKTOP = {"width": 1280, "height": 800}
PHONE = {"width": 375, "height": 812}
DARK_STORAGE = "try { localStorage.setItem('mode', 'dark'); localStorage.setItem('theme', 'dark'); } catch (e) {}"
LIGHT_STORAGE = "try { localStorage.setItem('mode', 'light'); localStorage.setItem('theme', 'light'); } catch (e) {}"
AXE_TAGS = ["wcag2a", "wcag2aa", "wcag21a", "wcag21aa"]

# ---------------------------------------------------------------------------------------------------------
# The probes (each a function of no argument, run with page.evaluate)

LAYOUT_SHIFTS = """() => new Promise(done => {
    const shifts = [];
    new PerformanceObserver(list => list.getEntries().forEach(entry => shifts.push({
        value: entry.value, at: Math.round(entry.startTime), input: entry.hadRecentInput,
        // (a table drawn before all its rows were parsed widens its columns as they come: the browser's own
        // progressive rendering, not a script's doing)
        inArticle: entry.sources.some(s => s.node && s.node.nodeType === 1 && !!s.node.closest('article.bd-article')
                                           && !s.node.closest('table')),
        // (a shift of table parts alone, the browser widening a table while its rows arrive)
        inTableOnly: entry.sources.length > 0 && entry.sources.every(s => s.node && s.node.nodeType === 1
                                                                          && !!s.node.closest('table')),
        sources: entry.sources.map(s => s.node && s.node.nodeType === 1 ? s.node.tagName + '.' + s.node.className
                                                                      : String(s.node && s.node.nodeName))})))
      .observe({type: 'layout-shift', buffered: true});
    const parsed = performance.getEntriesByType('navigation')[0].domInteractive;
    setTimeout(() => done({parsed: Math.round(parsed), shifts}), 100);
})"""


def moved_text(layout: dict) -> dict:
    """What LAYOUT_SHIFTS found, judged (tests/test_browser.py says why so): {} when no text of the article moved
    after the page was parsed and the shifts add up to at most 0.025 of the screen (the shifts of a table still
    being parsed left out); otherwise when the page was parsed and its shifts."""
    shifts = [s for s in layout["shifts"] if not s["input"]]
    text_moved = [s for s in shifts if s["inArticle"] and s["at"] >= layout["parsed"]]
    table_parsing = [s for s in shifts if s["at"] < layout["parsed"] and s["inTableOnly"]]
    if text_moved or sum(s["value"] for s in shifts if s not in table_parsing) > 0.025:
        return {"parsed at": layout["parsed"], "shifts": shifts}
    return {}


CLIPPING = """() => {
    const width = document.documentElement.clientWidth;
    const problems = [];
    const selector = 'mjx-container[display="true"], div.math, div.highlight, div.highlight pre, div.cell_output, div.output';
    for (const e of document.querySelectorAll(selector)) {
        if (!e.getClientRects().length || e.closest('.rotlib-hidden, details:not([open]), .d-none')) continue;
        const box = e.getBoundingClientRect();
        const style = getComputedStyle(e);
        const what = e.tagName.toLowerCase() + '.' + (e.className || '').toString().split(' ')[0];
        if (box.right > width + 1 || box.left < -1) problems.push(what + ' sticks out of the page: ' + box.left + '..' + box.right);
        if (e.scrollWidth > e.clientWidth + 1 && !['auto', 'scroll'].includes(style.overflowX)) {
            problems.push(what + ' is clipped: ' + e.scrollWidth + ' px of content in ' + e.clientWidth + ' px, overflow ' + style.overflowX);
        }
        if (e.matches('mjx-container') && e.scrollWidth > e.clientWidth + 1) {
            const mask = style.maskImage || style.webkitMaskImage || '';
            if (!e.dataset.more || !mask.includes('gradient')) problems.push(what + ' scrolls without a visible cue');
            if (e.tabIndex < 0) problems.push(what + ' scrolls but cannot be scrolled by keyboard');
        }
    }
    if (document.documentElement.scrollWidth > width + 1) problems.push('page is ' + document.documentElement.scrollWidth + ' px wide');
    return problems;
}"""

WIDE_EQUATIONS = """() => ({
    pageWidth: document.documentElement.scrollWidth,
    boxes: [...document.querySelectorAll('mjx-container[display="true"]')]
        .filter(e => e.scrollWidth > e.clientWidth + 1)
        .map(e => ({overflow: getComputedStyle(e).overflowX, width: e.clientWidth})),
})"""

# An opening bracket whose next character (or formula: its first piece, since an inline formula flows with the
# text and may break, its own text is not the page's) starts a later line.
BRACKET_AT_LINE_END = """() => {
    const found = [];
    const inFormula = n => n.parentElement && n.parentElement.closest('mjx-container');
    const accept = n => inFormula(n) ? NodeFilter.FILTER_REJECT
        : n.nodeType === Node.ELEMENT_NODE && !n.matches('mjx-container') ? NodeFilter.FILTER_SKIP : NodeFilter.FILTER_ACCEPT;
    for (const root of document.querySelectorAll('.rotlib-variant:not(.rotlib-hidden), .rotlib-exercise-title, .rotlib-format')) {
        const walker = document.createTreeWalker(root, NodeFilter.SHOW_TEXT | NodeFilter.SHOW_ELEMENT, {acceptNode: accept});
        const items = [];  // [text node, offset] per character, or [formula, -1]
        for (let node = walker.nextNode(); node; node = walker.nextNode()) {
            if ((node.parentElement || node).closest('script, .rotlib-interactive, details')) continue;
            if (node.nodeType === Node.ELEMENT_NODE) { items.push([node, -1]); continue; }
            for (let i = 0; i < node.length; i++) items.push([node, i]);
        }
        const rect = ([node, i]) => {
            if (i < 0) return [...node.querySelectorAll(':scope > svg')].map(s => s.getBoundingClientRect())
                                  .find(r => r.width > 0);
            const r = document.createRange(); r.setStart(node, i); r.setEnd(node, i + 1);
            return r.getClientRects()[0];
        };
        const blank = ([node, i]) => i >= 0 && /\\s/.test(node.data[i]);
        for (let k = 0; k < items.length; k++) {
            const [node, i] = items[k];
            if (i < 0 || !'([{'.includes(node.data[i])) continue;
            let j = k + 1;
            while (j < items.length && blank(items[j])) j++;
            if (j >= items.length) continue;
            const a = rect(items[k]), b = rect(items[j]);
            if (a && b && b.top > a.bottom - 2) found.push(node.data.slice(Math.max(0, i - 20), i + 20));
        }
    }
    return found;
}"""

# Each shown numbered display formula: whether its number stands beside it (on its line, to its right) or above it,
# the formula's width and the column's, and whether the formula scrolls.
EQUATION_NUMBERS = """() => [...document.querySelectorAll('div.math')].filter(m => m.querySelector(':scope > span.eqno')
        && m.getClientRects().length && !m.closest('details:not([open]), .rotlib-hidden')).map(m => {
    const number = m.querySelector(':scope > span.eqno').getBoundingClientRect();
    const box = m.querySelector(':scope > mjx-container');
    const formula = box.getBoundingClientRect();
    return {id: m.id, column: m.clientWidth, width: Math.round(formula.width),
            scrolls: box.scrollWidth > box.clientWidth + 1,
            above: number.bottom <= formula.top + 1,
            beside: number.top < formula.bottom && number.bottom > formula.top && number.left >= formula.right - 1};
})"""

ARTICLE_ALT_TEXTS = "() => [...document.querySelectorAll('article img')].map(i => ({src: i.src, alt: i.alt}))"

MATH_COUNT = "() => document.querySelectorAll('mjx-container').length"

THEME = "() => document.documentElement.dataset.theme"

TYPESET = """() => ({
    sources: document.querySelectorAll('.math').length,
    untypeset: [...document.querySelectorAll('.math')].filter(e => !e.querySelector('mjx-container'))
                  .map(e => e.textContent.slice(0, 80)),
    containers: document.querySelectorAll('mjx-container').length,
    errors: [...document.querySelectorAll('mjx-merror, [data-mjx-error], g[data-mml-node="merror"]')]
                  .map(e => e.getAttribute('data-mjx-error') || e.textContent),
})"""

# (figures load lazily, when they come near the screen: each is asked for now; this moves the page, so it
# comes after the probes that measure the page as it was loaded)
IMAGES_LOADED = """async () => { for (const i of document.images) { i.loading = 'eager';
    await i.decode().catch(() => null); }
    return [...document.images].map(i => ({src: i.getAttribute('src'), alt: i.alt,
                                            ok: i.complete && i.naturalWidth > 0})); }"""

FIGURE_WIDTHS = """async () => {
    const images = [...document.querySelectorAll('.cell_output img, figure img')];
    for (const img of images) {
        img.loading = 'eager';
        img.scrollIntoView();
        await img.decode().catch(() => null);
    }
    window.scrollTo(0, 0);
    return images.map(img => ({src: img.src, natural: img.naturalWidth,
                               rendered: img.getBoundingClientRect().width}));
}"""

READABILITY = """async () => {
    const lum = (r, g, b) => {
        const f = c => { c /= 255; return c <= 0.03928 ? c / 12.92 : Math.pow((c + 0.055) / 1.055, 2.4); };
        return 0.2126 * f(r) + 0.7152 * f(g) + 0.0722 * f(b);
    };
    const parse = css => (css.match(/[\\d.]+/g) || ['0', '0', '0', '0']).map(Number);
    const backdrop = el => {  // the first opaque background behind the image (its own, then its ancestors')
        for (let e = el; e; e = e.parentElement) {
            const [r, g, b, a = 1] = parse(getComputedStyle(e).backgroundColor);
            if (a > 0.5) return [r, g, b];
        }
        return [255, 255, 255];
    };
    const out = [];
    for (const img of document.querySelectorAll('.cell_output img, figure img, img.rotlib-figure')) {
        img.loading = 'eager';  // (figures load lazily, when they come near the screen)
        await img.decode().catch(() => null);
        const w = Math.min(img.naturalWidth, 400), h = Math.min(img.naturalHeight, 400);
        if (!w || !h) { out.push({src: img.src, error: 'not loaded'}); continue; }
        const canvas = document.createElement('canvas');
        canvas.width = w; canvas.height = h;
        const ctx = canvas.getContext('2d');
        const [br, bg, bb] = backdrop(img);
        ctx.fillStyle = `rgb(${br},${bg},${bb})`;  // composite over what the reader sees behind the image
        ctx.fillRect(0, 0, w, h);
        ctx.drawImage(img, 0, 0, w, h);
        const data = ctx.getImageData(0, 0, w, h).data;
        const values = [];
        for (let i = 0; i < data.length; i += 4 * 7) values.push(lum(data[i], data[i + 1], data[i + 2]));
        values.sort((a, b) => a - b);
        const corner = [0, w - 1, (h - 1) * w, h * w - 1]
            .map(p => lum(data[4 * p], data[4 * p + 1], data[4 * p + 2]));
        const background = corner.reduce((a, b) => a + b) / 4;
        const ink = background > 0.5 ? values[Math.floor(values.length * 0.01)]
                                     : values[Math.floor(values.length * 0.99)];
        const contrast = (Math.max(background, ink) + 0.05) / (Math.min(background, ink) + 0.05);
        out.push({src: img.src, background, contrast});
    }
    return out;
}"""

AXE_RUN = """async (tags) => {
    const result = await axe.run(document, {runOnly: {type: 'tag', values: tags}, resultTypes: ['violations'],
                                            rules: {'label-content-name-mismatch': {enabled: true}}});
    return result.violations.map(v => ({id: v.id, impact: v.impact,
        nodes: v.nodes.slice(0, 4).map(n => n.target.join(' ') + ': ' + n.failureSummary.split('\\n')[1])}));
}"""

def assert_axe_clean(seen: dict[str, dict], violations: str) -> None:
    """No axe-core violation (the list under ``violations`` in each page's results) and nothing the browser
    reported (``problems``), for every page of ``seen``; a failure names the pages and what was found."""
    failures = {name: result[violations] for name, result in seen.items() if result[violations]}
    problems = {name: result["problems"] for name, result in seen.items() if result["problems"]}
    assert failures == {}, failures
    assert problems == {}, problems


# The favicon the page names (every page must name the same one).
ICON = """() => { const l = document.querySelector('link[rel~="icon"]'); return l && l.href; }"""

# How the mathematics fits the column (tools/measure_math.py), measured after measure_math.open_everything:
# every exercise variant shown, every <details> open, every explorable mounted (those far down the page too).
# It changes the page, so it comes last.
MATH_FIT = "math_fit"

AXE = "axe"  # the probe that injects axe-core and runs AXE_RUN: after the read-only ones, it adds a script

# Late scripts have run: the explorables that the loader starts at once (those within a screen and a half of
# the first one) are drawn or have said they failed, and the browser has had an idle moment after that.
SETTLED = """() => {
    const near = [...document.querySelectorAll('.rotlib-explorable')]
        .filter(box => box.getBoundingClientRect().top < 2.5 * innerHeight);
    return near.every(box => box.hasAttribute('data-ready') || box.classList.contains('rx-failed'))
        && new Promise(idle => (window.requestIdleCallback || setTimeout)(() => idle(true), {timeout: 1000}));
}"""

# A screen: the browser context's options, a script run before the page's own, and the probes, in order.
SCREENS = {
    "desktop": {"options": {"viewport": DESKTOP, "color_scheme": "light"}, "init": LIGHT_STORAGE,
                "probes": {"layout_shifts": LAYOUT_SHIFTS, "clipping": CLIPPING, "alt_texts": ARTICLE_ALT_TEXTS,
                           "math_count": MATH_COUNT, "theme": THEME, "typeset": TYPESET, "icon": ICON,
                           "equation_numbers": EQUATION_NUMBERS, "images": IMAGES_LOADED, AXE: AXE_RUN, MATH_FIT: MEASURE_JS}},
    "desktop-dark": {"options": {"viewport": DESKTOP, "color_scheme": "dark"}, "init": DARK_STORAGE,
                     "probes": {"theme": THEME, "readability": READABILITY, AXE: AXE_RUN}},
    "phone": {"options": {"viewport": PHONE, "device_scale_factor": 2, "is_mobile": True, "has_touch": True},
              "init": "",
              "probes": {"layout_shifts": LAYOUT_SHIFTS, "wide_equations": WIDE_EQUATIONS, "clipping": CLIPPING,
                         "brackets": BRACKET_AT_LINE_END, "equation_numbers": EQUATION_NUMBERS,
                         "figures": FIGURE_WIDTHS, MATH_FIT: MEASURE_JS}},
}


# Each xdist worker serves the site on a port of its own, and a page measured by one worker is read by the
# others: the cache keeps URLs of the site with this in place of the measuring worker's origin, and a reader
# gets them back under its own (a URL it gets names the file on the server it knows).
SITE_ORIGIN = "@rotlib-test-site@"


def cache_file(folder: Path, page: str, screen: str) -> Path:
    return folder / screen / (re.sub(r"[^A-Za-z0-9._-]+", "_", page) + ".json")


def measure(open_context, chromium, site_url: str, page_name: str, screen: str, axe_source) -> dict:
    """Load ``page_name`` on ``screen`` in a context of its own and run every probe of the screen on it."""
    spec = SCREENS[screen]
    context, record = open_context(chromium, site_url, **spec["options"])
    try:
        if spec["init"]:
            context.add_init_script(spec["init"])
        page = context.new_page()
        response = page.goto(f"{site_url}/{page_name}", wait_until="load")
        status = response.status if response is not None else None
        wait_for_math(page)
        wait_until(page, SETTLED, "the explorables near the first screen to start (data-ready)")
        after_layout(page)
        results = {"status": status}
        for name, probe in spec["probes"].items():
            if name == AXE:
                page.add_script_tag(content=axe_source())
                results[name] = page.evaluate(probe, AXE_TAGS)
            elif name == MATH_FIT:
                open_everything(page)
                results[name] = page.evaluate(probe)
            else:
                results[name] = page.evaluate(probe)
        results["problems"] = record.problems()
        return results
    finally:
        context.close()


def survey(folder: Path, open_context, chromium, site_url: str, page_name: str, screen: str, axe_source) -> dict:
    """The probes' results for ``page_name`` on ``screen``, measured by whichever test (and worker) asks first.
    ``axe_source()`` gives axe-core's script (asked for only on a screen that runs it)."""
    target = cache_file(folder, page_name, screen)
    target.parent.mkdir(parents=True, exist_ok=True)
    with open(target.with_suffix(".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not target.is_file():
            results = measure(open_context, chromium, site_url, page_name, screen, axe_source)
            partial = target.with_suffix(".partial")
            partial.write_text(json.dumps(results).replace(site_url, SITE_ORIGIN))
            partial.replace(target)
        return json.loads(target.read_text().replace(SITE_ORIGIN, site_url))
