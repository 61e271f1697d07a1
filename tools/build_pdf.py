"""Build the whole book as one PDF: the singlehtml build printed by Debian's Chromium after MathJax typeset it.

The printable build (ROTLIB_BOOK_PRINT=1) keeps each exercise's statement and drops answer boxes, solutions
and download links (see _ext/rotlib_book.py); print CSS hides the site's navigation.
Output: DIR/_build/pdf/book.pdf, also copied into the web site as DIR/_build/html/_downloads/book.pdf.

Usage: python tools/build_pdf.py [--path-output DIR]   (DIR defaults to the project root)
"""
from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import build_book  # noqa: E402
from site_browser import CHROMIUM, launch, serve, wait_for_math  # noqa: E402

PRINT_CSS = """
  .bd-header, .bd-sidebar-primary, .bd-sidebar-secondary, .bd-footer, .bd-footer-content, .prev-next-area,
  .header-article, #pst-skip-link, .headerlink, .rotlib-interactive, .rotlib-solution-part, ul.rotlib-downloads,
  .search-button-field, .theme-switch-button { display: none !important; }
  .bd-main .bd-content .bd-article-container { max-width: 100% !important; }
  mjx-container[display="true"] { overflow: visible !important; }
  span[id^="document-"] + section { break-before: page; }  /* each chapter on a new page */
  img { break-inside: avoid; }
  pre { white-space: pre-wrap !important; overflow-wrap: anywhere; }  /* wrap long code lines, never clip */
"""


def print_to_pdf(page_file: Path, pdf: Path) -> int:
    """Serve the singlehtml folder on 127.0.0.1, open the page, wait for MathJax, print. Returns page count."""
    from playwright.sync_api import sync_playwright

    server, base = serve(page_file.parent)
    outside: list[str] = []
    try:
        with sync_playwright() as playwright:
            browser = launch(playwright)
            page = browser.new_page()

            def route(route_, request):
                if request.url.startswith(base) or request.url.startswith("data:"):
                    route_.continue_()
                else:
                    outside.append(request.url)
                    route_.abort()

            page.route("**/*", route)
            page.emulate_media(media="print", color_scheme="light")
            # the whole book in one page: on a loaded machine its load event can take over a minute
            page.goto(f"{base}/{page_file.name}", wait_until="load", timeout=240000)
            page.add_style_tag(content=PRINT_CSS)
            wait_for_math(page, timeout_ms=120000)
            untypeset = page.evaluate("() => [...document.querySelectorAll('.math')]"
                                      ".filter(e => !e.querySelector('mjx-container')).length"
                                      " + document.querySelectorAll('mjx-merror').length")
            if untypeset:
                raise RuntimeError(f"{untypeset} formulas were not typeset (or have TeX errors): not printing")
            page.evaluate("() => Promise.all([...document.images].map(i => i.decode().catch(() => null)))")
            pdf.parent.mkdir(parents=True, exist_ok=True)
            page.pdf(path=str(pdf), format="A4", print_background=True, display_header_footer=True,
                     header_template="<span></span>",
                     footer_template='<div style="font-size:8px;width:100%;text-align:center">'
                                     '<span class="pageNumber"></span> / <span class="totalPages"></span></div>',
                     margin={"top": "18mm", "bottom": "18mm", "left": "16mm", "right": "16mm"})
            browser.close()
    finally:
        server.shutdown()
        server.server_close()
    if outside:
        raise RuntimeError(f"the printed page requested outside URLs: {outside[:5]}")
    return pdf.read_bytes().count(b"/Type /Page") - pdf.read_bytes().count(b"/Type /Pages")


def build(path_output: Path | None = None) -> Path:
    base = path_output or ROOT
    build_book.jupyter_book("singlehtml", path_output, env={"ROTLIB_BOOK_PRINT": "1"})
    single = base / "_build" / "singlehtml"
    # singlehtml writes the root document (chapters/intro.html) with links relative to the site root, so it
    # is printed from a copy at the root.
    written = single / f"{build_book.root_doc()}.html"
    if not written.is_file():
        raise FileNotFoundError(f"singlehtml build has no {written}")
    root_page = single / "book.html"
    shutil.copy2(written, root_page)
    pdf = base / "_build" / "pdf" / "book.pdf"
    pages = print_to_pdf(root_page, pdf)
    site_copy = base / "_build" / "html" / "_downloads" / "book.pdf"
    site_copy.parent.mkdir(parents=True, exist_ok=True)
    shutil.copy2(pdf, site_copy)
    print(f"pdf: {pdf} ({pages} pages, {pdf.stat().st_size / 1e6:.1f} MB); copied to {site_copy}")
    return pdf


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--path-output", type=Path, default=None)
    args = parser.parse_args(argv)
    if not CHROMIUM.is_file():
        print(f"{CHROMIUM} is missing: run `make browser-deps` (apt-get install chromium)", file=sys.stderr)
        return 2
    try:
        build(args.path_output)
    except subprocess.CalledProcessError as error:
        print(f"singlehtml build failed (exit {error.returncode})", file=sys.stderr)
        return error.returncode or 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
