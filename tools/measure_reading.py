"""Measure how a chapter page reads: how much of it is prose and how much visible code, and how much of the
first screen code takes. Runs on a built site in Debian's Chromium (headless, offline).

For every chapter page, with the page as it loads (collapsed cells collapsed, closed <details> closed):

* prose lines: rendered lines of the text blocks outside code cells (paragraphs, list items, headings, table
  cells, definition lists, display equations, theorem/proof/admonition bodies, exercise statements), each
  block's height divided by its line height, at the 1280 px layout;
* prose characters: the characters of those blocks' text, math left out (MathJax draws glyphs, not text);
* code lines and characters: every visible code box (`pre` in a highlight block) outside cell outputs;
  split into notebook cells (`.cell_input`) and the rest (the exercises' "in the notebook" snippets);
* first screen: of the first 800 px of the page (scrolled to the top), how many pixels visible code
  boxes cover, at 1280 px and at 375 px width (phone; device scale factor 2).

A code box counts as visible if it has a rendered size and is not inside a closed <details> (MyST-NB's
`hide-input` toggle, a solution) or a hidden element. Cell outputs (printed text, sympy results, figures)
are counted apart as "output" lines: they are the derived results, neither prose nor code.

Usage: python tools/measure_reading.py [--site _build/html] [--json out.json] [--markdown]
Prints one row per chapter; --json writes every number; --markdown prints a table for docs/reading.md.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
from site_browser import launch, serve, wait_for_math  # noqa: E402

SCREEN_HEIGHT = 800
WIDTHS = (1280, 375)

# One JS function: everything measured on the page as laid out now.
MEASURE_JS = """(screenHeight) => {
  const article = document.querySelector('article.bd-article') || document.querySelector('main') || document.body;
  const hiddenByDetails = (el) => {
    for (let d = el.closest('details'); d; d = d.parentElement && d.parentElement.closest('details')) {
      if (!d.open && !el.closest('summary')) return true;
    }
    return false;
  };
  const visible = (el) => {
    if (hiddenByDetails(el) || el.closest('[hidden]')) return false;
    const r = el.getBoundingClientRect();
    if (r.width === 0 || r.height === 0) return false;
    const style = getComputedStyle(el);
    return style.visibility !== 'hidden' && style.display !== 'none';
  };
  const textWithoutMath = (el) => {
    let n = 0;
    const walker = document.createTreeWalker(el, NodeFilter.SHOW_TEXT);
    while (walker.nextNode()) {
      const node = walker.currentNode;
      if (node.parentElement.closest('mjx-container, script, style, .MathJax')) continue;
      n += node.textContent.replace(/\\s+/g, ' ').trim().length;
    }
    return n;
  };
  const lineHeight = (el) => {
    const style = getComputedStyle(el);
    const lh = parseFloat(style.lineHeight);
    return Number.isFinite(lh) && lh > 0 ? lh : 1.5 * parseFloat(style.fontSize);
  };
  const bodyLineHeight = lineHeight(article.querySelector('p') || article);

  // Code boxes: a highlight <pre> not inside a cell's output.
  const code = {cell_lines: 0, cell_chars: 0, other_lines: 0, other_chars: 0, boxes: 0, hidden_boxes: 0,
                first_screen_px: 0};
  const codeBoxes = [];
  for (const pre of article.querySelectorAll('div.highlight pre')) {
    if (pre.closest('.cell_output, .output')) continue;
    const box = pre.closest('div.highlight') || pre;
    if (!visible(box)) { code.hidden_boxes += 1; continue; }
    code.boxes += 1;
    codeBoxes.push(box);
    const text = pre.innerText.replace(/\\n+$/, '');
    const lines = text ? text.split('\\n').length : 0;
    const inCell = !!pre.closest('.cell_input');
    code[inCell ? 'cell_lines' : 'other_lines'] += lines;
    code[inCell ? 'cell_chars' : 'other_chars'] += text.replace(/\\s+/g, ' ').trim().length;
    const r = box.getBoundingClientRect();
    const top = r.top + window.scrollY, bottom = r.bottom + window.scrollY;
    code.first_screen_px += Math.max(0, Math.min(bottom, screenHeight) - Math.max(top, 0));
  }

  // Prose blocks: leaf text blocks outside code cells, exercise forms and navigation.
  const PROSE = 'p, li, dt, dd, th, td, h1, h2, h3, h4, h5, h6, div.math, figcaption, caption';
  const excluded = (el) => el.closest('.cell, div.highlight, form, nav, .rotlib-variant-data, .headerlink, '
                                      + 'summary, .toctree-wrapper, .prev-next-area, footer');
  let proseLines = 0, proseChars = 0, proseBlocks = 0;
  for (const el of article.querySelectorAll(PROSE)) {
    if (excluded(el) || !visible(el)) continue;
    if (el.querySelector(PROSE)) continue;  // count the innermost blocks only (li > p, td > p ...)
    const height = el.getBoundingClientRect().height;
    const isMath = el.matches('div.math');
    proseLines += Math.max(1, Math.round(height / (isMath ? bodyLineHeight : lineHeight(el))));
    proseChars += textWithoutMath(el);
    proseBlocks += 1;
  }

  // Outputs of cells (printed lines, sympy results, figures): counted apart.
  let outputLines = 0, figures = 0;
  for (const out of article.querySelectorAll('.cell_output')) {
    if (!visible(out)) continue;
    for (const pre of out.querySelectorAll('pre')) {
      if (visible(pre)) outputLines += pre.innerText.replace(/\\n+$/, '').split('\\n').length;
    }
    for (const m of out.querySelectorAll('div.math, mjx-container[display="true"]')) {
      if (visible(m) && !m.parentElement.closest('div.math, mjx-container[display="true"]')) {
        outputLines += Math.max(1, Math.round(m.getBoundingClientRect().height / bodyLineHeight));
      }
    }
    figures += [...out.querySelectorAll('img')].filter(visible).length;
  }

  const cells = [...article.querySelectorAll('div.cell')];
  const cellInputs = cells.map(c => c.querySelector('.cell_input')).filter(Boolean);
  return {
    prose_lines: proseLines, prose_chars: proseChars, prose_blocks: proseBlocks,
    code_lines: code.cell_lines + code.other_lines, code_chars: code.cell_chars + code.other_chars,
    cell_code_lines: code.cell_lines, other_code_lines: code.other_lines,
    code_boxes: code.boxes, hidden_code_boxes: code.hidden_boxes,
    cells: cells.length, visible_cell_inputs: cellInputs.filter(visible).length,
    output_lines: outputLines, figures: figures,
    first_screen_code_px: Math.round(code.first_screen_px),
    page_height: Math.round(document.documentElement.scrollHeight),
  };
}"""


def chapter_pages(site: Path) -> list[str]:
    """The chapter stems in book order (from _toc.yml), those with a page in the site."""
    import yaml

    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    files = [toc["root"]] + [c["file"] for part in toc.get("parts", []) for c in part.get("chapters", [])
                             if "file" in c]  # the Reference part also has a glob entry
    stems = [Path(name).name for name in files]
    return [s for s in stems if (site / "chapters" / f"{s}.html").is_file()]


def measure_page(browser, url: str, width: int) -> dict:
    options = {"viewport": {"width": width, "height": SCREEN_HEIGHT}}
    if width < 600:
        options.update(device_scale_factor=2, is_mobile=True, has_touch=True)
    context = browser.new_context(**options)
    try:
        page = context.new_page()
        page.goto(url, wait_until="load")
        wait_for_math(page)
        page.evaluate("() => window.scrollTo(0, 0)")
        return page.evaluate(MEASURE_JS, SCREEN_HEIGHT)
    finally:
        context.close()


def measure_site(site: Path, stems: list[str] | None = None) -> dict[str, dict]:
    from playwright.sync_api import sync_playwright

    server, base = serve(site)
    results: dict[str, dict] = {}
    try:
        with sync_playwright() as playwright:
            browser = launch(playwright)
            try:
                for stem in stems or chapter_pages(site):
                    url = f"{base}/chapters/{stem}.html"
                    wide = measure_page(browser, url, WIDTHS[0])
                    phone = measure_page(browser, url, WIDTHS[1])
                    results[stem] = summarize(wide, phone)
            finally:
                browser.close()
    finally:
        server.shutdown()
        server.server_close()
    return results


def ratio(prose: float, code: float) -> float | None:
    return round(prose / code, 2) if code else None


def summarize(wide: dict, phone: dict) -> dict:
    return {
        **{key: wide[key] for key in ("prose_lines", "prose_chars", "code_lines", "code_chars", "cell_code_lines",
                                      "other_code_lines", "code_boxes", "hidden_code_boxes", "cells",
                                      "visible_cell_inputs", "output_lines", "figures")},
        "prose_to_code_lines": ratio(wide["prose_lines"], wide["code_lines"]),
        "prose_to_code_chars": ratio(wide["prose_chars"], wide["code_chars"]),
        "first_screen_code_px_1280": wide["first_screen_code_px"],
        "first_screen_code_px_375": phone["first_screen_code_px"],
        "first_screen_code_pct_1280": round(100 * wide["first_screen_code_px"] / SCREEN_HEIGHT),
        "first_screen_code_pct_375": round(100 * phone["first_screen_code_px"] / SCREEN_HEIGHT),
    }


def show_ratio(value: float | None) -> str:
    return "no code" if value is None else f"{value:.2f}"


def markdown_table(results: dict[str, dict]) -> str:
    head = ("| chapter | prose lines | visible code lines (cells + exercise snippets) | prose : code (lines) "
            "| prose : code (chars) | visible / all code cells | first 800 px that is code, 1280 px | at 375 px |\n"
            "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n")
    rows = []
    for stem, r in results.items():
        rows.append(f"| {stem} | {r['prose_lines']} | {r['code_lines']} ({r['cell_code_lines']} + "
                    f"{r['other_code_lines']}) | {show_ratio(r['prose_to_code_lines'])} | "
                    f"{show_ratio(r['prose_to_code_chars'])} | {r['visible_cell_inputs']} / {r['cells']} | "
                    f"{r['first_screen_code_px_1280']} px ({r['first_screen_code_pct_1280']} %) | "
                    f"{r['first_screen_code_px_375']} px ({r['first_screen_code_pct_375']} %) |")
    return head + "\n".join(rows) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--site", type=Path, default=ROOT / "_build" / "html")
    parser.add_argument("--json", type=Path, default=None, help="write every number to this file")
    parser.add_argument("--markdown", action="store_true", help="print a Markdown table")
    parser.add_argument("chapters", nargs="*", help="chapter stems (default: every chapter of _toc.yml)")
    args = parser.parse_args(argv)
    if not (args.site / "index.html").is_file():
        print(f"no built site in {args.site}: run tools/build_book.py first", file=sys.stderr)
        return 2
    results = measure_site(args.site, args.chapters or None)
    if args.json:
        args.json.write_text(json.dumps(results, indent=1) + "\n")
    if args.markdown:
        print(markdown_table(results), end="")
    else:
        for stem, r in results.items():
            print(f"{stem:<22} prose {r['prose_lines']:4d} lines, code {r['code_lines']:4d} lines "
                  f"(ratio {show_ratio(r['prose_to_code_lines'])}), visible cells "
                  f"{r['visible_cell_inputs']:2d}/{r['cells']:2d}, first screen code "
                  f"{r['first_screen_code_px_1280']:3d} px @1280, {r['first_screen_code_px_375']:3d} px @375")
    return 0


if __name__ == "__main__":
    sys.exit(main())
