"""Page weight, first-screen math and load time per chapter page, in headless Debian Chromium (offline).

For each chapter page of a built site (served on 127.0.0.1 by a stdlib http.server thread that gzips text
and keeps connections open as a web host would; every request elsewhere listed), on a cold cache:

- weight: bytes on the wire (gzipped), requests, the heaviest single resource, and whether the search
  index was fetched (it should only be when the reader searches);
- first-screen math: time from navigation start until the first viewport (1280x800) is parsed and every
  formula whose box starts in it is typeset (holds an ``mjx-container``) and drawn: for math drawn with web
  fonts (MathJax's CHTML, an older build), every font its glyphs name is loaded (``document.fonts.check``);
  on localhost;
- all math: time until every formula of the page is typeset (forced with ``lazyTypesetAll`` where the site
  typesets lazily, as scrolling through the page would do);
- DOMContentLoaded with Chromium's network emulation at 10 Mbit/s down and up, 40 ms latency.

Targets (issue 12): <= 450 KiB gzipped per cold page, no resource > 200 KiB gzipped, first-screen math
<= 0.5 s on localhost (the median of the runs, the worst run reported beside it: stricter than Lighthouse CI's
recommended setup, which asserts first-contentful-paint on the best of 5 runs, "aggregationMethod": "optimistic"),
DOMContentLoaded <= 1.5 s at 10 Mbit/s / 40 ms (median). A reference page, one paragraph with the site's
stylesheet, is loaded in turns with the chapters: its first paint is what the machine alone costs, and its spread
is how far a single run of a page strays on this shared machine.

Usage: python bench/bench_pages.py [--site DIR] [--runs N] [--write docs/site_benchmarks.md]
Builds the site first (tools/build_book.py) when --site is not given and _build/html does not exist.
"""
from __future__ import annotations

import argparse
import functools
import gzip
import http.server
import re
import statistics
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "tests"), str(ROOT / "tools"), str(ROOT / "bench")]
from conftest import chapter_stems  # noqa: E402
from site_browser import QuietHandler, launch  # noqa: E402
import bench_build as site_report  # noqa: E402  (shared report helpers)

TARGETS = {"page_kib": 450, "resource_kib": 200, "first_screen_s": 0.5, "dcl_throttled_s": 1.5}
THROTTLE = {"offline": False, "latency": 40, "downloadThroughput": 10e6 / 8, "uploadThroughput": 10e6 / 8}
VIEWPORT = {"width": 1280, "height": 800}
COMPRESSIBLE = (".html", ".js", ".css", ".json", ".svg", ".txt", ".map", ".ttf", ".otf", ".woff")

# Runs before any page script: records when the first screen's math and all math are typeset.
TIMING_SCRIPT = """
(() => {
  // typeset: MathJax's output is in place (ui/lazy leaves an empty mjx-container holding mjx-lazy until then)
  const typeset = e => !!e.querySelector('mjx-container') && !e.querySelector('mjx-lazy');
  // drawn: its glyphs' fonts are loaded (the browser shows no text in a web font before that); SVG math has none
  const families = e => [...e.querySelectorAll('mjx-c')].flatMap(c => getComputedStyle(c).fontFamily.split(','))
                        .map(f => f.trim().replace(/^"|"$/g, ''));
  const drawn = e => families(e).every(f => document.fonts.check('16px "' + f + '"'));
  const firstScreen = () => [...document.querySelectorAll('.math')].filter(e => {
      const box = e.getBoundingClientRect();  // shown (not display: none) and starting on the first screen
      return e.getClientRects().length > 0 && box.top < innerHeight && box.bottom > 0;
  });
  // math rendered at build time: the page loads no MathJax (older builds typeset in the page, with its script)
  const rendered = () => !window.MathJax && !document.querySelector('script[src*="mathjax" i]');
  // the first screen is parsed: the last element of the main column so far starts below it (or parsing is over)
  const parsedPastFirstScreen = () => {
    if (document.readyState !== 'loading') return true;
    const all = document.querySelectorAll('#main-content *');
    return all.length > 0 && all[all.length - 1].getBoundingClientRect().top > innerHeight;
  };
  let forced = false;
  const poll = () => {
    if (document.readyState !== 'loading' || rendered()) {
      const first = firstScreen();
      // (typeset in the page: a first screen without a formula counts once the page is parsed)
      const ready = rendered() ? parsedPastFirstScreen() && first.every(e => typeset(e) && drawn(e))
                              : window.__mathDone !== undefined && first.every(typeset)
                                && (first.length > 0 || document.readyState !== 'loading');
      if (window.__firstAt === undefined && ready) {
        window.__firstAt = performance.now();
      }
      const all = [...document.querySelectorAll('.math')];
      if (window.__firstAt !== undefined && window.__mathDone !== undefined && all.every(typeset)) {
        window.__allAt = Math.max(performance.now(), window.__mathDone); return;
      }
      if (window.__firstAt !== undefined && !forced && window.MathJax && MathJax.startup && MathJax.startup.document
          && MathJax.startup.document.lazyTypesetAll) {
        forced = true; MathJax.startup.document.lazyTypesetAll();
      }
    }
    requestAnimationFrame(poll);
  };
  // All math: rendered at build time, when rotlibMath.done resolves (every font in); typeset in the page (an
  // older build), once MathJax's startup promise ran and every formula holds MathJax's output.
  const wait = setInterval(() => {
    if (!window.MathJax && window.rotlibMath && window.rotlibMath.done) {
      clearInterval(wait); window.rotlibMath.done.then(() => { window.__mathDone = performance.now(); });
    } else if (window.MathJax && MathJax.startup && MathJax.startup.promise) {
      clearInterval(wait); MathJax.startup.promise.then(() => { window.__mathDone = performance.now(); });
    } else if (document.readyState === 'complete' && !document.querySelector('.math')) {
      clearInterval(wait); window.__mathDone = window.__firstAt = window.__allAt = performance.now();
    }
  }, 2);
  requestAnimationFrame(poll);
})();
"""


class GzipHandler(QuietHandler):
    """Serves text files gzipped (Content-Encoding: gzip) when the browser accepts it, and keeps connections
    open (HTTP/1.1), as a web host does. (http.server's default, HTTP/1.0, opens a connection per request: with
    Chromium's six per host, a page's 35 requests took 300 ms on localhost.)"""

    protocol_version = "HTTP/1.1"

    def send_head(self):
        path = Path(self.translate_path(self.path))
        if (path.suffix in COMPRESSIBLE and path.is_file()
                and "gzip" in self.headers.get("Accept-Encoding", "")):
            body = gzipped_bytes(path)
            self.send_response(200)
            self.send_header("Content-Type", self.guess_type(str(path)))
            self.send_header("Content-Encoding", "gzip")
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)
            return None
        return super().send_head()


@functools.lru_cache(maxsize=None)
def gzipped_bytes(path: Path) -> bytes:
    return gzip.compress(path.read_bytes(), compresslevel=6, mtime=0)


class KeepAliveServer(http.server.ThreadingHTTPServer):
    def handle_error(self, request, client_address):
        if not isinstance(sys.exc_info()[1], ConnectionError):  # a browser closing a kept-alive connection is not
            super().handle_error(request, client_address)     # an error


def serve_gzip(directory: Path):
    handler = functools.partial(GzipHandler, directory=str(directory))
    server = KeepAliveServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server, f"http://127.0.0.1:{server.server_address[1]}"


def new_page(browser, base: str, outside: list[str]):
    """A fresh context (cold cache) whose requests outside ``base`` are listed in ``outside``. They are seen, not
    intercepted: routing each request through playwright costs a round trip to this process, which delayed a
    page's first paint by 150 ms. The machine is offline, so a request outside gets no answer anyway."""
    context = browser.new_context(viewport=VIEWPORT)
    page = context.new_page()
    page.on("request", lambda request: None if request.url.startswith((base, "data:")) else outside.append(request.url))
    return context, page


def measure(browser, url: str, base: str) -> dict:
    """One cold load on localhost: weight and math times."""
    outside: list[str] = []
    context, page = new_page(browser, base, outside)
    page.add_init_script(TIMING_SCRIPT)
    finished: list = []
    # (sizes are asked for after the load: each ask is a round trip to the browser, which slowed the page it measured)
    page.on("requestfinished", lambda request: finished.append(request))
    # the browser's own count of its style and layout work (CPU time, far less noisy than the clock on a
    # shared machine): what a page costs to lay out, beside when it appears
    session = context.new_cdp_session(page)
    session.send("Performance.enable")
    page.goto(url, wait_until="load")
    page.wait_for_function("() => window.__allAt !== undefined", timeout=60000, polling=50)
    metrics = {m["name"]: m["value"] for m in session.send("Performance.getMetrics")["metrics"]}
    # (nothing is seen before the first paint: the first screen counts from it at the earliest)
    first_ms, all_ms = page.evaluate("""() => [Math.max(window.__firstAt, ...performance.getEntriesByType('paint')
        .filter(e => e.name === 'first-contentful-paint').map(e => e.startTime)), window.__allAt]""")
    page.wait_for_timeout(300)  # late requests (fonts MathJax asks for after typesetting)
    math = page.evaluate("() => document.querySelectorAll('.math').length")
    resources = [(sizes["responseBodySize"] + sizes["responseHeadersSize"], request.url)
                 for request in finished for sizes in [request.sizes()]]
    context.close()
    heaviest = max(resources)
    return {"bytes": sum(size for size, _ in resources), "requests": len(resources),
            "heaviest": heaviest[0], "heaviest_url": heaviest[1].removeprefix(base).split("?")[0],
            "search_index": any("searchindex.js" in u for _, u in resources),
            "first_s": first_ms / 1000, "all_s": all_ms / 1000, "math": math, "outside": outside,
            "style_ms": metrics["RecalcStyleDuration"] * 1000, "layout_ms": metrics["LayoutDuration"] * 1000}


def measure_throttled(browser, url: str, base: str, attempts: int = 3) -> float:
    """DOMContentLoaded (s) of one cold load at 10 Mbit/s, 40 ms latency (Chromium network emulation).

    On this shared machine an emulated load now and then stalls for good: such a load is tried again."""
    from playwright.sync_api import TimeoutError as PlaywrightTimeout

    for attempt in range(attempts):
        try:
            return throttled_load(browser, url)
        except PlaywrightTimeout:
            if attempt == attempts - 1:
                raise
    raise AssertionError("unreachable")


def throttled_load(browser, url: str) -> float:
    context = browser.new_context(viewport=VIEWPORT)  # no request routing: it defeats the emulation
    page = context.new_page()
    session = context.new_cdp_session(page)
    session.send("Network.enable")
    session.send("Network.emulateNetworkConditions", THROTTLE)
    try:
        page.goto(url, wait_until="domcontentloaded", timeout=60000)
    except Exception:
        context.close()
        raise
    dcl = page.evaluate("() => performance.getEntriesByType('navigation')[0].domContentLoadedEventEnd")
    context.close()
    return dcl / 1000


REFERENCE_PAGE = ('<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><title>Reference</title>{stylesheets}'
                  '</head><body><p>One paragraph.</p></body></html>')


def reference_site(site: Path, directory: Path) -> Path:
    """A page of one paragraph with the site's stylesheet, beside the site's _static/: its first paint, measured
    in the same run as the chapters, shows what the machine alone costs (a new renderer, the stylesheet) and how
    much a single run of the same page spreads on it."""
    chapter = site / "chapters" / f"{chapter_stems()[0]}.html"
    links = re.findall(r'<link rel="stylesheet"[^>]*?href="\.\./(_static/[^"]+)"', chapter.read_text(encoding="utf-8"))
    if not links:
        raise SystemExit(f"{chapter} links no stylesheet of _static/: no reference page to build")
    (directory / "_static").symlink_to(site / "_static", target_is_directory=True)
    stylesheets = "".join(f'<link rel="stylesheet" href="{href}">' for href in links)
    (directory / "reference.html").write_text(REFERENCE_PAGE.format(stylesheets=stylesheets), encoding="utf-8")
    return directory


def first_paint(browser, url: str) -> float:
    """First contentful paint (s) of one cold load."""
    context = browser.new_context(viewport=VIEWPORT)
    page = context.new_page()
    page.goto(url, wait_until="load")
    paint = page.wait_for_function("() => performance.getEntriesByType('paint')"
                                   ".find(e => e.name === 'first-contentful-paint')?.startTime").json_value()
    context.close()
    return paint / 1000


def run(site: Path, runs: int) -> tuple[list[dict], list[float]]:
    from playwright.sync_api import sync_playwright

    server, base = serve_gzip(site)
    scratch = tempfile.TemporaryDirectory()
    reference_server, reference_base = serve_gzip(reference_site(site, Path(scratch.name)))
    rows, reference = [], []
    try:
        with sync_playwright() as playwright:
            browser = launch(playwright)
            measure(browser, f"{base}/chapters/{chapter_stems()[0]}.html", base)  # warm the browser process
            for stem in chapter_stems():
                url = f"{base}/chapters/{stem}.html"
                samples = [measure(browser, url, base) for _ in range(runs)]
                reference += [first_paint(browser, f"{reference_base}/reference.html") for _ in range(runs)]
                dcl = [measure_throttled(browser, url, base) for _ in range(runs)]
                first = samples[0]
                rows.append({**{k: first[k] for k in ("bytes", "requests", "heaviest", "heaviest_url",
                                                      "search_index", "math")},
                             "stem": stem, "first_s": statistics.median(s["first_s"] for s in samples),
                             "first_max_s": max(s["first_s"] for s in samples),
                             "all_s": statistics.median(s["all_s"] for s in samples),
                             "style_ms": statistics.median(s["style_ms"] for s in samples),
                             "layout_ms": statistics.median(s["layout_ms"] for s in samples),
                             "dcl_s": statistics.median(dcl), "dcl_max_s": max(dcl),
                             "outside": sorted({u for s in samples for u in s["outside"]})})
            browser.close()
    finally:
        server.shutdown()
        reference_server.shutdown()
        scratch.cleanup()
    return rows, reference


def compare(site: Path, other: Path, runs: int, stems: list[str]) -> str:
    """Both sites measured in turns, page by page, so that the machine's load hits both alike."""
    from playwright.sync_api import sync_playwright

    servers = [serve_gzip(site), serve_gzip(other)]
    rows = []
    try:
        with sync_playwright() as playwright:
            browser = launch(playwright)
            measure(browser, f"{servers[0][1]}/chapters/{stems[0]}.html", servers[0][1])  # warm up
            for stem in stems:
                samples: dict[int, list] = {0: [], 1: []}
                for _ in range(runs):
                    for i, (_, base) in enumerate(servers):
                        url = f"{base}/chapters/{stem}.html"
                        samples[i].append((measure(browser, url, base), measure_throttled(browser, url, base)))
                rows.append((stem, *[(statistics.median(m["first_s"] for m, _ in samples[i]),
                                      statistics.median(m["all_s"] for m, _ in samples[i]),
                                      statistics.median(d for _, d in samples[i]), samples[i][0][0]["bytes"],
                                      statistics.median(m["style_ms"] for m, _ in samples[i]),
                                      statistics.median(m["layout_ms"] for m, _ in samples[i]))
                                     for i in (0, 1)]))
            browser.close()
    finally:
        for server, _ in servers:
            server.shutdown()
    lines = [f"This site against `{other}`, measured in turns ({runs} runs each, medians), so that the load of "
             "the machine weighs on both alike. Same measures as the table above.", "",
             "| page | KiB this / other | first screen s this / other | all math s this / other "
             "| DCL 10 Mbit s this / other | style ms this / other | layout ms this / other |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    for stem, this, that in rows:
        lines.append(f"| {stem} | {this[3] / 1024:.0f} / {that[3] / 1024:.0f} | {this[0]:.2f} / {that[0]:.2f} "
                     f"| {this[1]:.2f} / {that[1]:.2f} | {this[2]:.2f} / {that[2]:.2f} "
                     f"| {this[4]:.0f} / {that[4]:.0f} | {this[5]:.0f} / {that[5]:.0f} |")
    lines += ["", site_report.machine_line()]
    return "\n".join(lines)


def verdict(value: float, target: float) -> str:
    return "meets" if value <= target else "MISSES"


def table(rows: list[dict], runs: int, reference: list[float]) -> str:
    lines = [f"Per chapter page, cold cache, {runs} runs each, served gzipped from 127.0.0.1 (viewport 1280x800). "
             "*KiB*: bytes on the wire, gzipped as a web host sends text. *Heaviest*: the largest single resource. "
             "*First screen*: median (worst single run) time from navigation start until the first viewport is "
             "parsed and every formula starting in it is drawn. The target is asserted on the median (Lighthouse CI's "
             "recommended setup asserts first-contentful-paint on the best of 5 runs): a single run measures the "
             "machine's load as much as the page (see the reference page below). *All math*: until every formula of the page is typeset. *DCL 10 Mbit*: "
             "DOMContentLoaded, median (worst), with Chromium's network emulation at 10 Mbit/s, 40 ms latency. "
             "*Style*, *layout*: the browser's own count of the time it spent computing styles and laying out, from "
             "navigation until all math is drawn (median; CPU work, far steadier than the clock on a shared machine). "
             f"Targets: <= {TARGETS['page_kib']} KiB per page, no resource > {TARGETS['resource_kib']} KiB, first "
             f"screen <= {TARGETS['first_screen_s']} s, DCL <= {TARGETS['dcl_throttled_s']} s.", "",
             "| page | KiB | requests | heaviest resource (KiB) | search index loaded | formulas "
             "| first screen s | all math s | DCL 10 Mbit s | style ms | layout ms | outside requests |",
             "|---|---:|---:|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        lines.append(f"| {r['stem']} | {r['bytes'] / 1024:.0f} | {r['requests']} | {r['heaviest_url']} "
                     f"({r['heaviest'] / 1024:.0f}) | {'yes' if r['search_index'] else 'no'} | {r['math']} "
                     f"| {r['first_s']:.2f} ({r['first_max_s']:.2f}) | {r['all_s']:.2f} "
                     f"| {r['dcl_s']:.2f} ({r['dcl_max_s']:.2f}) | {r['style_ms']:.0f} | {r['layout_ms']:.0f} "
                     f"| {len(r['outside'])} |")
    page_kib = max(r["bytes"] for r in rows) / 1024
    resource_kib = max(r["heaviest"] for r in rows) / 1024
    first = max(r["first_s"] for r in rows)
    worst_run = max(r["first_max_s"] for r in rows)
    dcl = max(r["dcl_s"] for r in rows)
    lines += ["", f"Heaviest page {page_kib:.0f} KiB ({verdict(page_kib, TARGETS['page_kib'])} the "
              f"{TARGETS['page_kib']} KiB target); heaviest resource {resource_kib:.0f} KiB "
              f"({verdict(resource_kib, TARGETS['resource_kib'])} {TARGETS['resource_kib']} KiB); slowest median first "
              f"screen {first:.2f} s ({verdict(first, TARGETS['first_screen_s'])} {TARGETS['first_screen_s']} s; the "
              f"worst single run {worst_run:.2f} s); slowest "
              f"median DCL at 10 Mbit/s {dcl:.2f} s ({verdict(dcl, TARGETS['dcl_throttled_s'])} "
              f"{TARGETS['dcl_throttled_s']} s). Reference page (one paragraph with the site's stylesheet, "
              f"{len(reference)} loads in turns with the chapters): first paint median "
              f"{statistics.median(reference):.2f} s, worst {max(reference):.2f} s. "
              f"{site_report.chromium_version()}. {site_report.machine_line()}"]
    return "\n".join(lines)


def met(rows: list[dict]) -> bool:
    return (max(r["bytes"] for r in rows) / 1024 <= TARGETS["page_kib"]
            and max(r["heaviest"] for r in rows) / 1024 <= TARGETS["resource_kib"]
            and max(r["first_s"] for r in rows) <= TARGETS["first_screen_s"]
            and max(r["dcl_s"] for r in rows) <= TARGETS["dcl_throttled_s"]
            and not any(r["outside"] for r in rows) and not any(r["search_index"] for r in rows))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--site", type=Path, default=None)
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--write", type=Path, default=ROOT / "docs" / "site_benchmarks.md")
    parser.add_argument("--heading", default="Page weight and time to typeset")
    parser.add_argument("--compare-with", type=Path, default=None,
                        help="another built site (e.g. of main) to measure in turns with this one, instead")
    parser.add_argument("--pages", nargs="*", default=None, help="chapter stems for --compare-with")
    args = parser.parse_args(argv)
    site = args.site or ROOT / "_build" / "html"
    if not (site / "index.html").is_file():
        subprocess.run([sys.executable, str(ROOT / "tools" / "build_book.py")], check=True, cwd=ROOT)
    if args.compare_with:
        text = compare(site, args.compare_with, args.runs, args.pages or chapter_stems())
        print(text)
        if args.write:
            site_report.update_section(args.write, "Same-moment comparison with the site before", text)
        return 0
    rows, reference = run(site, args.runs)
    text = table(rows, args.runs, reference)
    print(text)
    if args.write:
        site_report.update_section(args.write, args.heading, text)
    return 0 if met(rows) else 1


if __name__ == "__main__":
    sys.exit(main())
