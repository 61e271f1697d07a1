"""Shared fixtures: the book built once per session, served on 127.0.0.1, and Debian's Chromium.

The build goes to ``_build/test`` (or ``$ROTLIB_TEST_BUILD_DIR``) so that the next session only re-executes
the chapters that changed (jupyter-cache); a lock keeps two sessions from building into it at once.
Set ``ROTLIB_TEST_SITE=<dir>`` to test an already built site without building (its PDF, if any, is
``<dir>/_downloads/book.pdf``).
"""
from __future__ import annotations

import fcntl
import os
import shutil
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # this checkout's rotlib, also under a bare `pytest` (installed or not)
    sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tools"))
from site_browser import CHROMIUM, launch, serve, wait_for_math  # noqa: E402,F401  (re-exported for the tests)


def chapter_stems() -> list[str]:
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    files = [toc["root"]] + [c["file"] for part in toc.get("parts", []) for c in part.get("chapters", [])
                             if str(c.get("file", "")).startswith("chapters/")]  # not the Reference part
    return [Path(name).name for name in files]


@dataclass
class BuiltBook:
    output: Path  # the --path-output directory
    site: Path  # the html site
    log: str = ""
    pdf_log: str = field(default="")

    @property
    def pdf(self) -> Path:
        return self.site / "_downloads" / "book.pdf"


def build_dir() -> Path:
    return Path(os.environ.get("ROTLIB_TEST_BUILD_DIR", ROOT / "_build" / "test"))


def run_tool(args: list[str], what: str) -> str:
    process = subprocess.run([sys.executable, *args], cwd=ROOT, capture_output=True, text=True)
    log = process.stdout + process.stderr
    if process.returncode != 0:
        pytest.fail(f"{what} failed (exit {process.returncode}); end of its log:\n{log[-6000:]}", pytrace=False)
    return log


@pytest.fixture(scope="session")
def built_book() -> BuiltBook:
    """The whole book built with tools/build_book.py (every chapter executed, warnings are errors)."""
    given = os.environ.get("ROTLIB_TEST_SITE")
    if given:
        site = Path(given)
        assert (site / "index.html").is_file(), f"ROTLIB_TEST_SITE={given} holds no built site"
        return BuiltBook(output=site.parent.parent, site=site)
    output = build_dir()
    output.mkdir(parents=True, exist_ok=True)
    with open(output / ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        log = run_tool(["tools/build_book.py", "--path-output", str(output)], "the book build")
    return BuiltBook(output=output, site=output / "_build" / "html", log=log)


@pytest.fixture(scope="session")
def built_pdf(built_book: BuiltBook) -> Path:
    """The whole-book PDF (tools/build_pdf.py), copied into the site as _downloads/book.pdf."""
    if os.environ.get("ROTLIB_TEST_SITE"):
        assert built_book.pdf.is_file(), "ROTLIB_TEST_SITE has no _downloads/book.pdf: run make pdf"
        return built_book.pdf
    require_chromium()
    with open(built_book.output / ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        built_book.pdf_log = run_tool(["tools/build_pdf.py", "--path-output", str(built_book.output)], "the PDF build")
    assert built_book.pdf.is_file(), f"tools/build_pdf.py did not write {built_book.pdf}"
    return built_book.pdf


@pytest.fixture(scope="session")
def site_url(built_book: BuiltBook):
    """Base URL (no trailing slash) of the built site served by a stdlib http.server thread."""
    server, url = serve(built_book.site)
    yield url
    server.shutdown()
    server.server_close()


def require_chromium() -> None:
    """Skip without Chromium on a developer machine; in CI (CI=true) a missing browser is a failure."""
    if CHROMIUM.is_file() and os.access(CHROMIUM, os.X_OK):
        return
    message = (f"Debian's chromium is missing ({CHROMIUM}): run `make browser-deps` "
               "(apt-get install chromium) to run the browser tests")
    if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
        pytest.fail(message, pytrace=False)
    pytest.skip(message)


@pytest.fixture(scope="session")
def chromium():
    """Debian's Chromium driven by python playwright (never a browser downloaded by playwright)."""
    require_chromium()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        browser = launch(playwright)
        yield browser
        browser.close()


@dataclass
class PageRecord:
    """What one browser context saw: requests that tried to leave the site, errors, failed responses."""
    outside: list[str] = field(default_factory=list)
    console_errors: list[str] = field(default_factory=list)
    page_errors: list[str] = field(default_factory=list)
    failed: list[str] = field(default_factory=list)

    def problems(self) -> list[str]:
        return ([f"request left the site: {u}" for u in self.outside]
                + [f"console error: {m}" for m in self.console_errors]
                + [f"page error: {m}" for m in self.page_errors]
                + [f"failed response: {m}" for m in self.failed])


def open_context(chromium, site_url: str, **options):
    """A browser context where every request outside ``site_url`` is aborted and recorded."""
    context = chromium.new_context(**options)
    record = PageRecord()

    def route(route_, request):
        if request.url.startswith(site_url + "/") or request.url == site_url:
            route_.continue_()
        elif request.url.startswith(("data:", "blob:", "about:")):
            route_.continue_()
        else:
            record.outside.append(request.url)
            route_.abort()

    context.route("**/*", route)

    def watch(page):
        page.on("console", lambda msg: record.console_errors.append(msg.text) if msg.type == "error" else None)
        page.on("pageerror", lambda error: record.page_errors.append(str(error)))
        page.on("response", lambda r: record.failed.append(f"{r.status} {r.url}") if r.status >= 400 else None)

    context.on("page", watch)
    return context, record


@pytest.fixture
def browser_context(chromium, site_url):
    """Factory: ``browser_context(viewport=..., color_scheme=...)`` -> (context, record); closed afterwards."""
    contexts = []

    def make(**options):
        context, record = open_context(chromium, site_url, **options)
        contexts.append(context)
        return context, record

    yield make
    for context in contexts:
        context.close()


def copy_project(destination: Path, extra_ignore: tuple[str, ...] = ()) -> Path:
    """A copy of the project sources (no builds, no venv) for tests that build a modified book."""
    ignore = shutil.ignore_patterns(".git", ".venv", "_build", ".jupyter_cache", "__pycache__", ".pytest_cache",
                                    ".mypy_cache", ".hypothesis", "*.egg-info", *extra_ignore)
    shutil.copytree(ROOT, destination, ignore=ignore)
    return destination
