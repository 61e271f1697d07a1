"""What the PDF build, the browser tests and the page benchmark share: Debian's Chromium as python
playwright launches it here (never a browser playwright downloads), and a built site served on 127.0.0.1
by a stdlib http.server thread."""
from __future__ import annotations

import functools
import http.server
import threading
from pathlib import Path

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking"]
MATHJAX_SCRIPT = 'script[src*="_static/mathjax/"]'  # Sphinx adds MathJax only to pages that hold math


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


def launch(playwright):
    return playwright.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS, headless=True)


def wait_for_math(page, timeout_ms: int = 15000, everything: bool = True) -> bool:
    """Wait until MathJax has typeset the page; False if the page loads no MathJax.

    The site typesets the first screen first and the rest in batches (_static/rotlib-math.js, whose
    ``rotlibMath.done`` says when all is typeset): with ``everything`` this waits for the rest too (an older
    build's lazy typesetting, ui/lazy, is forced as scrolling through the page would do)."""
    if not page.evaluate(f"() => !!document.querySelector('{MATHJAX_SCRIPT}')"):
        return False
    page.wait_for_function("() => window.MathJax && MathJax.startup && MathJax.startup.promise", timeout=timeout_ms)
    page.evaluate("() => MathJax.startup.promise")
    if everything:
        page.evaluate("""async () => {
            if (window.rotlibMath) { await window.rotlibMath.done; }
            const doc = MathJax.startup.document;
            if (doc && doc.lazyTypesetAll) { await doc.lazyTypesetAll(); }
        }""")
    return True
