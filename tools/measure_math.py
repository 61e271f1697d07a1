"""Measure how the book's mathematics fits the column: every inline and display formula of every page, at a
phone's width (375 px) and a desktop's (1280 px), in Debian's Chromium (headless, offline).

Each page is measured with everything a reader can open opened: every exercise variant shown (the page shows
one at a time, "New variant" the next), every <details> open (solutions, hidden cells) and every explorable
mounted (they load when they near the screen, explorables/loader.js: each is scrolled into view and awaited).
For each formula that is laid out (not inside a hidden element):

* inline: how many pixels of it lie outside what the reader can see: beyond its text block (the paragraph,
  list item, table cell, caption... it sits in), beyond an ancestor that clips its overflow, or beyond the
  viewport. More than 1 px is "clipped".
* display: whether it scrolls sideways (its box's content is wider than the box), and by how much.
* size: the formula's font size over the font size of the text around it, times how much its drawing is shrunk
  (the SVG's drawn width over its width in ex); below 0.85 is "shrunk".
* the page: whether it scrolls sideways (the document wider than the viewport).
* punctuation: a mark right after an inline formula (a comma, a full stop...) that does not stand right after
  the formula's last piece, on its line.
* an explorable's formulas: explorables/*.js write them as Unicode text ("R = I + sin θ [n]× + ...") in their
  captions, legends, labels, read-outs and the aria-live sentence, not as MathJax. Every run of formula words
  there (a word with a Greek letter, an operator, a sub- or superscript, a bracket, _ or ^; a single letter,
  a number or a function name next to them) is measured like an inline formula: the pixels of it outside what
  the reader can see (its text block, the explorable's column, a clipping box, the viewport), whether it lies
  in a box that scrolls sideways and that box's cue, and its font size over the running text's around the
  explorable.

Usage: python tools/measure_math.py [--site _build/html] [--width 375] [--json out.json] [pages ...]
(pages as paths inside the site, e.g. chapters/gimbal_lock.html; default: every chapter and reference page)
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
from site_browser import after_layout, launch, serve, wait_for_math, wait_until  # noqa: E402

WIDTHS = (375, 1280)
HEIGHT = 812
SHRINK_LIMIT = 0.85

# Every variant shown and every <details> opened, then (after the layout this causes) every formula measured.
# (The variants after an exercise's first wait in a <template> until the page's script puts them in: it is
# asked for them here as "New variant" asks, _static/rotlib-exercises.js.)
PUT_IN_EVERY_VARIANT_JS = """document.querySelectorAll('.rotlib-exercise').forEach(e => window.rotlibExercises
  && window.rotlibExercises.variants(e));"""
OPEN_EVERYTHING_JS = """() => {
  """ + PUT_IN_EVERY_VARIANT_JS + """
  document.querySelectorAll('.rotlib-hidden').forEach(e => e.classList.remove('rotlib-hidden'));
  document.querySelectorAll('details').forEach(d => { d.open = true; });
}"""

# Every explorable started: each is scrolled into view in turn (the loader's IntersectionObserver sees it
# within a frame), then the page goes back to its top. EXPLORABLES_MOUNTED says when all have mounted or failed.
MOUNT_EXPLORABLES_JS = """async () => {
  const boxes = [...document.querySelectorAll('.rotlib-explorable')];
  for (const box of boxes) {
    if (box.hasAttribute('data-ready') || box.classList.contains('rx-failed')) continue;
    box.scrollIntoView({block: 'center'});
    await new Promise(seen => requestAnimationFrame(() => requestAnimationFrame(seen)));
  }
  window.scrollTo(0, 0);
  return boxes.length;
}"""
EXPLORABLES_MOUNTED = """() => [...document.querySelectorAll('.rotlib-explorable')]
  .every(box => box.hasAttribute('data-ready') || box.classList.contains('rx-failed'))"""

MEASURE_JS = """() => {
  const BLOCK = new Set(['block', 'list-item', 'table-cell', 'flow-root', 'table-caption', 'flex', 'grid']);
  const shown = el => el.checkVisibility({visibilityProperty: true}) && el.getClientRects().length > 0;
  const textBlock = el => {
    for (let e = el.parentElement; e; e = e.parentElement) {
      if (BLOCK.has(getComputedStyle(e).display)) return e;
    }
    return document.body;
  };
  const label = el => {
    const mml = el.querySelector('mjx-assistive-mml');
    return (mml ? mml.textContent : el.textContent).replace(/\\s+/g, ' ').trim().slice(0, 90);
  };
  const where = el => {
    const id = el.closest('[id]');
    const section = el.closest('section[id]');
    return (section ? section.id : '') + (id && id !== section ? ' #' + id.id : '');
  };
  const exOf = el => {
    const probe = document.createElement('span');
    probe.style.cssText = 'position:absolute;visibility:hidden;width:10ex;height:0;padding:0;border:0';
    el.appendChild(probe);
    const ex = probe.getBoundingClientRect().width / 10;
    probe.remove();
    return ex;
  };
  // The part of the page the element can show: the viewport, narrowed by every ancestor that clips its
  // overflow; one that scrolls (a wide table's box) shows all it scrolls over.
  const visibleSpan = el => {
    let left = -Infinity, right = Infinity;
    for (let e = el.parentElement; e && e !== document.documentElement && e !== document.body; e = e.parentElement) {
      const style = getComputedStyle(e);
      if (style.overflowX === 'visible' || style.display === 'inline') continue;  // (inline boxes clip nothing)
      const r = e.getBoundingClientRect();
      const start = r.left + e.clientLeft;
      if ((style.overflowX === 'auto' || style.overflowX === 'scroll') && e.scrollWidth > e.clientWidth) {
        return [Math.max(left, start - e.scrollLeft), Math.min(right, start - e.scrollLeft + e.scrollWidth)];
      }
      left = Math.max(left, start);
      right = Math.min(right, start + e.clientWidth);
    }
    return [Math.max(left, 0), Math.min(right, document.documentElement.clientWidth)];
  };
  // The box that scrolls sideways around an element (its content wider than it), if any.
  const scrollerOf = el => {
    for (let e = el.parentElement; e && e !== document.body; e = e.parentElement) {
      const overflow = getComputedStyle(e).overflowX;
      if ((overflow === 'auto' || overflow === 'scroll') && e.scrollWidth > e.clientWidth + 1) return e;
    }
    return null;
  };
  const size = el => {
    const own = parseFloat(getComputedStyle(el).fontSize);
    const around = parseFloat(getComputedStyle(el.parentElement).fontSize);
    const ex = exOf(el);
    let drawn = 1;
    for (const svg of el.querySelectorAll(':scope > svg')) {
      const widthEx = parseFloat(svg.getAttribute('width'));
      if (!shown(svg) || !(widthEx > 0.5)) continue;
      drawn = Math.min(drawn, svg.getBoundingClientRect().width / (widthEx * ex));
    }
    return own / around * drawn;
  };
  // A punctuation mark right after the formula (", then"): whether it stands apart from the formula's last piece
  // (a broken formula is drawn as several SVGs, one per piece): not on that piece's line, or not right after it
  // (a mark starting the next line; a mark at the end of the first line of a formula laid out as one box).
  const punctuationAfter = el => {
    const next = el.parentElement.nextSibling;
    if (!next || next.nodeType !== Node.TEXT_NODE || !/^[,.;:!?)\\]}\\u2019\\u201d]/.test(next.data)) return {};
    const pieces = el.querySelectorAll(':scope > svg');
    const range = document.createRange();
    range.setStart(next, 0);
    range.setEnd(next, 1);
    const mark = range.getClientRects()[0], last = pieces.length && pieces[pieces.length - 1].getBoundingClientRect();
    if (!mark || !last) return {};
    const onItsLine = mark.top < last.bottom - 2 && mark.bottom > last.top + 2;
    return {punctuation: next.data[0],
            punctuationApart: !onItsLine || mark.left < last.left || Math.abs(mark.left - last.right) > 4};
  };
  // How many of the formula's drawings (an SVG each: the pieces of a broken inline formula, or a display
  // formula's drawings for each column width) are drawn, of how many there are.
  const drawings = el => {
    const all = [...el.querySelectorAll(':scope > svg')];
    return {drawings: all.length, drawn: all.filter(svg => svg.getBoundingClientRect().width > 0).length};
  };
  const inline = [], display = [];
  for (const el of document.querySelectorAll('mjx-container[jax]')) {
    if (!shown(el) || el.closest('mjx-assistive-mml')) continue;
    if (el.getAttribute('display') === 'true') {
      const scroll = el.scrollWidth - el.clientWidth;
      display.push({where: where(el), tex: label(el), scrolls: scroll > 1, hidden: Math.max(0, scroll),
                    width: el.clientWidth, tabindex: el.getAttribute('tabindex'), more: el.getAttribute('data-more'),
                    size: size(el), ...drawings(el)});
      continue;
    }
    const block = textBlock(el).getBoundingClientRect();
    const [left, right] = visibleSpan(el);
    const lo = Math.max(left, block.left), hi = Math.min(right, block.right);
    let hidden = 0;
    for (const rect of el.getClientRects()) {
      hidden = Math.max(hidden, rect.right - hi, lo - rect.left);
    }
    for (const svg of el.querySelectorAll(':scope > svg')) {
      const rect = svg.getBoundingClientRect();
      if (rect.width > 0) hidden = Math.max(hidden, rect.right - hi, lo - rect.left);
    }
    inline.push({where: where(el), tex: label(el), clipped: hidden > 1, hidden: Math.round(hidden),
                 tabindex: el.getAttribute('tabindex'), size: size(el), ...punctuationAfter(el), ...drawings(el)});
  }
  // The explorables' formulas, written by explorables/*.js as Unicode text (see the module's docstring).
  const CAPTIONS = '.rx-title, figcaption, caption, legend, label, .rx-value, .rx-live, .rx-note, .rx-msg, ' +
                   '.rx-preset, .rx-table th';
  // (Greek; = + − × ·; super- and subscripts ² ³ ¹ ⁰-ₜ ᵀ-ᵪ; primes; ∑ √ ≈-≥ →; _ ^ | [ ] * /)
  const MARK = new RegExp('[\\u0370-\\u03ff=+\\u2212\\u00d7\\u00b7\\u00b2\\u00b3\\u00b9\\u2070-\\u209f\\u1d40-\\u1d6a' +
                          '\\u2032-\\u2034\\u2211\\u221a\\u2248-\\u2265\\u2192_^|\\\\[\\\\]*/]');
  const FUNCTION = /^(sin|cos|tan|exp|log|det|max|min|atan2|arccos|lerp|nlerp|slerp|R[xyz]\\(.*)$/;
  const PROSE_PAIR = /^(of|to|by|in|is|at|on|or|an|as|it|be|if|up|no|so|we|do)$/i;
  const formulaWord = word => {
    if (MARK.test(word)) return true;
    const bare = word.replace(/^[(\\[{"'\\u201c\\u2018]+|[)\\]},.;:!?"'\\u201d\\u2019]+$/g, '');
    return /^[A-Za-z]$/.test(bare) && bare !== 'a' || /^[A-Za-z]{2}$/.test(bare) && !PROSE_PAIR.test(bare)
      || /^[\\u2212+-]?\\d[\\d.,]*\\u00b0?$/.test(bare) || FUNCTION.test(bare);
  };
  const formulasOf = caption => {  // [[start node, offset], [end node, offset], text] per run of formula words
    const chars = [];
    const walker = document.createTreeWalker(caption, NodeFilter.SHOW_TEXT);
    for (let node = walker.nextNode(); node; node = walker.nextNode()) {
      const owner = node.parentElement;
      if (owner.closest(CAPTIONS) !== caption || owner.closest('.rx-sr') || !shown(owner)) continue;
      for (let i = 0; i < node.length; i++) chars.push([node, i, node.data[i]]);
    }
    const words = [];
    for (let k = 0; k < chars.length; k++) {
      if (/\\s/.test(chars[k][2])) continue;
      let end = k;
      while (end + 1 < chars.length && !/\\s/.test(chars[end + 1][2])) end++;
      words.push([k, end, chars.slice(k, end + 1).map(c => c[2]).join('')]);
      k = end;
    }
    const runs = [];
    for (let w = 0; w < words.length; w++) {
      if (!formulaWord(words[w][2])) continue;
      let last = w;
      while (last + 1 < words.length && formulaWord(words[last + 1][2])) last++;
      const [from, to] = [chars[words[w][0]], chars[words[last][1]]];
      runs.push([from, to, words.slice(w, last + 1).map(x => x[2]).join(' ')]);
      w = last;
    }
    return runs;
  };
  const explorables = [], captions = [];
  for (const box of document.querySelectorAll('.rotlib-explorable')) {
    explorables.push({id: box.id, name: box.dataset.explorable, ready: box.hasAttribute('data-ready'),
                      failed: box.classList.contains('rx-failed')});
    const frame = box.getBoundingClientRect(), style = getComputedStyle(box);
    const columnLeft = frame.left + box.clientLeft + parseFloat(style.paddingLeft);
    const columnRight = frame.left + box.clientLeft + box.clientWidth - parseFloat(style.paddingRight);
    const text = parseFloat(getComputedStyle(box.parentElement).fontSize);
    for (const caption of box.querySelectorAll(CAPTIONS)) {
      if (!shown(caption)) continue;
      const ownBlock = getComputedStyle(caption).display !== 'inline';
      const block = (ownBlock ? caption : textBlock(caption)).getBoundingClientRect();
      const scroller = scrollerOf(caption);
      let [left, right] = visibleSpan(caption);
      if (!scroller) { left = Math.max(left, columnLeft); right = Math.min(right, columnRight); }
      const lo = Math.max(left, block.left), hi = Math.min(right, block.right);
      const seen = scroller && scroller.getBoundingClientRect();
      const cue = !!scroller && !!scroller.dataset.more &&
        /gradient/.test(getComputedStyle(scroller).maskImage || getComputedStyle(scroller).webkitMaskImage || '');
      for (const [[startNode, start], [endNode, end], tex] of formulasOf(caption)) {
        const range = document.createRange();
        range.setStart(startNode, start);
        range.setEnd(endNode, end + 1);
        let hidden = 0, width = 0, outOfView = false;
        for (const rect of range.getClientRects()) {
          if (rect.width <= 0) continue;
          width = Math.max(width, rect.width);
          hidden = Math.max(hidden, rect.right - hi, lo - rect.left);
          const inside = seen && seen.left + scroller.clientLeft;
          if (seen && (rect.right > inside + scroller.clientWidth + 1 || rect.left < inside - 1)) outOfView = true;
        }
        const kind = caption.tagName.toLowerCase() + (caption.className ? '.' + caption.className.split(' ')[0] : '');
        const own = parseFloat(getComputedStyle(startNode.parentElement).fontSize);
        captions.push({where: box.id + ' ' + kind, tex: tex.slice(0, 90), clipped: hidden > 1,
                       hidden: Math.round(hidden), width: Math.round(width), column: Math.round(columnRight - columnLeft),
                       scrolls: outOfView, cue, size: Math.round(own / text * 1000) / 1000});
      }
    }
  }
  const root = document.documentElement;
  return {pageScroll: root.scrollWidth - root.clientWidth, inline, display, explorables, captions};
}"""


def site_pages(site: Path) -> list[str]:
    """The chapters (in the table of contents' order) and the Reference part's pages, as paths in the site."""
    sys.path.insert(0, str(ROOT / "tests"))
    from conftest import chapter_stems  # the table of contents' chapters

    chapters = [f"chapters/{stem}.html" for stem in chapter_stems() if (site / "chapters" / f"{stem}.html").is_file()]
    reference = sorted(p.relative_to(site).as_posix() for p in (site / "reference").rglob("*.html"))
    return chapters + reference


def measure_page(page, url: str) -> dict:
    """One page's numbers (MEASURE_JS) with every variant shown, every <details> open, every explorable mounted."""
    response = page.goto(url, wait_until="load")
    if response is None or not response.ok:
        raise RuntimeError(f"{url}: HTTP {response.status if response else 'no response'}")
    wait_for_math(page, timeout_ms=60000)
    open_everything(page)
    return page.evaluate(MEASURE_JS)


def open_everything(page) -> None:
    """Show every variant, open every <details>, mount every explorable, and return once that is laid out."""
    page.evaluate(OPEN_EVERYTHING_JS)
    page.evaluate(MOUNT_EXPLORABLES_JS)
    wait_until(page, EXPLORABLES_MOUNTED, "every explorable of the page to mount (data-ready) or fail (rx-failed)")
    after_layout(page)


def unfit(formula: dict) -> bool:
    """An explorable's formula the reader cannot read whole: cut off, in a box that scrolls without a cue, or
    drawn below SHRINK_LIMIT of the text's size."""
    return formula["clipped"] or formula["scrolls"] and not formula["cue"] or formula["size"] < SHRINK_LIMIT


def summary(results: dict[str, dict]) -> dict:
    """Counts over pages: formulas, clipped inline formulas, scrolling displays (of the chapters apart), shrunk."""
    out = {"inline": 0, "clipped": 0, "display": 0, "scrolls": 0, "chapter_display": 0, "chapter_scrolls": 0,
           "shrunk": 0, "pages_scrolling": 0, "punctuation_after": 0, "punctuation_apart": 0,
           "explorables": 0, "explorables_unmounted": 0, "explorable_formulas": 0, "explorable_formulas_unfit": 0}
    for name, result in results.items():
        out["inline"] += len(result["inline"])
        out["clipped"] += sum(f["clipped"] for f in result["inline"])
        out["display"] += len(result["display"])
        out["scrolls"] += sum(f["scrolls"] for f in result["display"])
        if name.startswith("chapters/"):
            out["chapter_display"] += len(result["display"])
            out["chapter_scrolls"] += sum(f["scrolls"] for f in result["display"])
        out["shrunk"] += sum(f["size"] < SHRINK_LIMIT for f in result["inline"] + result["display"])
        out["pages_scrolling"] += result["pageScroll"] > 1
        out["punctuation_after"] += sum("punctuation" in f for f in result["inline"])
        out["punctuation_apart"] += sum(bool(f.get("punctuationApart")) for f in result["inline"])
        out["explorables"] += len(result["explorables"])
        out["explorables_unmounted"] += sum(not e["ready"] for e in result["explorables"])
        out["explorable_formulas"] += len(result["captions"])
        out["explorable_formulas_unfit"] += sum(map(unfit, result["captions"]))
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--site", type=Path, default=ROOT / "_build" / "html")
    parser.add_argument("--width", type=int, action="append", help="viewport width(s); default 375 and 1280")
    parser.add_argument("--json", type=Path)
    parser.add_argument("pages", nargs="*")
    args = parser.parse_args()
    from playwright.sync_api import sync_playwright

    pages = args.pages or site_pages(args.site)
    server, url = serve(args.site)
    report = {}
    try:
        with sync_playwright() as playwright:
            browser = launch(playwright)
            for width in args.width or WIDTHS:
                context = browser.new_context(viewport={"width": width, "height": HEIGHT})
                page = context.new_page()
                results = {name: measure_page(page, f"{url}/{name}") for name in pages}
                context.close()
                report[width] = {"summary": summary(results), "pages": results}
                s = report[width]["summary"]
                print(f"{width} px: {s['inline']} inline, {s['clipped']} clipped; {s['display']} display, "
                      f"{s['scrolls']} scroll (chapters {s['chapter_scrolls']}/{s['chapter_display']}); "
                      f"{s['shrunk']} shrunk; {s['pages_scrolling']} pages scroll sideways; "
                      f"{s['punctuation_apart']} of {s['punctuation_after']} punctuation marks after a formula "
                      f"stand apart from it; {s['explorables']} explorables "
                      f"({s['explorables_unmounted']} not mounted), "
                      f"{s['explorable_formulas_unfit']} of their {s['explorable_formulas']} formulas do not fit")
                for name, result in results.items():
                    clipped = [f for f in result["inline"] if f["clipped"]]
                    scrolls = [f for f in result["display"] if f["scrolls"]]
                    unfit_formulas = [f for f in result["captions"] if unfit(f)]
                    print(f"  {name}: {len(clipped)} clipped, {len(scrolls)}/{len(result['display'])} scroll, "
                          f"page +{result['pageScroll']}px; explorables' formulas "
                          f"{len(unfit_formulas)}/{len(result['captions'])} unfit; worst inline: "
                          + "; ".join(f"{f['hidden']}px {f['tex'][:50]!r}" for f in
                                      sorted(clipped, key=lambda f: -f["hidden"])[:2]))
            browser.close()
    finally:
        server.shutdown()
    if args.json:
        args.json.write_text(json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
