"""What the PDF build, the browser tests and the page benchmark share: Debian's Chromium as python
playwright launches it here (never a browser playwright downloads), and a built site served on 127.0.0.1
by a stdlib http.server thread.

Two builds of the same Chromium release, both Debian's (one source package, one version):

- ``CHROMIUM``, the browser (``chromium``): what a reader runs. It prints the PDF, the page benchmark measures
  it, and the tests of what only the whole browser does (its own content settings) start it.
- ``HEADLESS_SHELL`` (``chromium-headless-shell``): the same engine (Blink's layout, fonts, V8, printing)
  without the browser's own layer (profiles, settings, extensions, window UI); the build playwright itself runs
  for headless tests. The tests' session browser: an empty context costs about a third of the browser's CPU
  there, a chapter loaded about half, and the suite opens hundreds. tests/test_page_survey.py checks that both
  measure a chapter alike.
"""
from __future__ import annotations

import contextlib
import functools
import http.server
import threading
from pathlib import Path

CHROMIUM = Path("/usr/bin/chromium")
HEADLESS_SHELL = Path("/usr/bin/chromium-headless-shell")
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking"]
# Waits are for a condition; this is only their ceiling, generous because a busy machine is slow, not wrong.
WAIT_MS = 180_000
MATH_ELEMENT = ".math"  # Sphinx's class for every formula (inline, display, a notebook's LaTeX output)


class QuietHandler(http.server.SimpleHTTPRequestHandler):
    extensions_map = {**http.server.SimpleHTTPRequestHandler.extensions_map,
                      ".ipynb": "application/x-ipynb+json", ".whl": "application/zip", ".js": "text/javascript"}

    def log_message(self, format, *args):  # noqa: A002 - the stdlib's signature
        pass


def serve(directory: Path) -> tuple[http.server.ThreadingHTTPServer, str]:
    """Serve ``directory`` on 127.0.0.1 (a free port) in a daemon thread: (server, base URL without slash)."""
    handler = functools.partial(QuietHandler, directory=str(directory))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server, f"http://127.0.0.1:{server.server_address[1]}"


def launch(playwright, executable: Path = CHROMIUM):
    """Chromium started headless by ``playwright`` (a sync playwright) from ``executable``: Debian's browser
    unless told otherwise."""
    return playwright.chromium.launch(executable_path=str(executable), args=CHROMIUM_ARGS, headless=True)


@contextlib.contextmanager
def browser_on_site(directory: Path):
    """The built site in ``directory`` served (``serve``) and Chromium launched (``launch``) for a tool's
    session: yields (browser, base URL); both are stopped afterwards, whatever happened."""
    from playwright.sync_api import sync_playwright

    server, base = serve(directory)
    try:
        with sync_playwright() as playwright:
            browser = launch(playwright)
            try:
                yield browser, base
            finally:
                browser.close()
    finally:
        server.shutdown()


def wait_until(page, condition: str, what: str, arg=None, timeout_ms: int = WAIT_MS):
    """``page.wait_for_function(condition, arg)``; on running out of time an AssertionError that says what was
    awaited, on which page (playwright's own message names neither)."""
    from playwright.sync_api import TimeoutError as PlaywrightTimeout

    try:
        return page.wait_for_function(condition, arg=arg, timeout=timeout_ms)
    except PlaywrightTimeout:
        raise AssertionError(f"waited {timeout_ms / 1000:g} s for {what} on {page.url}") from None


def after_layout(page) -> None:
    """Return once the browser has laid out and painted what the page holds now (two animation frames)."""
    page.evaluate("() => new Promise(done => requestAnimationFrame(() => requestAnimationFrame(done)))")


def wait_for_math(page, timeout_ms: int = WAIT_MS) -> bool:
    """Wait until the page's math is ready to read; False if the page holds no math.

    The math arrives rendered (made when the site is built, _ext/static_math.py); _static/rotlib-math.js's
    ``rotlibMath.done`` resolves once wide formulas are measured and marked."""
    if not page.evaluate(f"() => !!document.querySelector('{MATH_ELEMENT}')"):
        return False
    wait_until(page, "() => window.rotlibMath && window.rotlibMath.done", "the math to be measured (rotlibMath.done)",
               timeout_ms=timeout_ms)
    page.evaluate("() => window.rotlibMath.done")
    return True


def open_page(context, url: str):
    """A new page of ``context`` at ``url``, loaded (HTTP OK) and with its math ready to read."""
    page = context.new_page()
    response = page.goto(url, wait_until="load")
    assert response is not None and response.ok, f"{url}: HTTP {response.status if response else 'no response'}"
    wait_for_math(page)
    return page
