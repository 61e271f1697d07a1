"""Shared fixtures: the book built once per test run, served on 127.0.0.1, and Debian's Chromium.

The build goes to ``_build/test`` (or ``$ROTLIB_TEST_BUILD_DIR``) so that the next session only re-executes
the chapters that changed (jupyter-cache). It starts in the background as soon as the tests are collected
(tests/shared_build.py), once per run however many xdist workers there are, and the tests that need the site
wait for it while the others run; the tests that need no site run first. A lock keeps two sessions from
building into it at once. Set ``ROTLIB_TEST_SITE=<dir>`` to test an already built site without building (its
PDF, if any, is ``<dir>/_downloads/book.pdf``).
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # this checkout's rotlib, also under a bare `pytest` (installed or not)
    sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tools"))
from site_browser import (CHROMIUM, HEADLESS_SHELL, WAIT_MS, after_layout, launch, open_page,  # noqa: E402,F401
                          serve, wait_for_math, wait_until)

import page_survey as page_survey_module  # noqa: E402  (tests/, on the path as the conftest's folder)
import run_timeline  # noqa: E402
import shared_build  # noqa: E402

SITE_FIXTURES = {"built_book", "built_pdf", "site_url"}
PROCESS_CEILING_S = 1200  # the ceiling of a helper process a test runs (node, a tool): minutes on a busy machine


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


def run_id() -> str:
    """One id per test run, the same in every xdist worker (their controller's testrunuid)."""
    return os.environ.get("PYTEST_XDIST_TESTRUNUID") or os.environ.setdefault("ROTLIB_TEST_RUN", uuid.uuid4().hex)


@pytest.hookimpl(trylast=True)  # after -m and -k have deselected what will not run
def pytest_collection_modifyitems(session, config, items):
    """Tests that need no site first (they run while the book builds), then the rest; and the shared build
    started at once if any test that will run needs the site (make check starts none)."""
    needs_site = [bool(SITE_FIXTURES & set(item.fixturenames)) for item in items]
    order = sorted(range(len(items)), key=lambda i: needs_site[i])
    items[:] = [items[i] for i in order]
    if any(needs_site) and not os.environ.get("ROTLIB_TEST_SITE"):
        pdf = any("built_pdf" in item.fixturenames for item in items)
        if shared_build.claim(build_dir(), run_id()):
            shared_build.start(build_dir(), run_id(), pdf)


def shared_step(step: str, what: str) -> str:
    record = shared_build.wait_for(build_dir(), run_id(), step)
    if record["returncode"] != 0:
        pytest.fail(f"{what} failed (exit {record['returncode']}); end of its log:\n{record['log'][-6000:]}",
                    pytrace=False)
    return record["log"]


@pytest.fixture(scope="session")
def built_book() -> BuiltBook:
    """The whole book built with tools/build_book.py (every chapter executed, warnings are errors)."""
    given = os.environ.get("ROTLIB_TEST_SITE")
    if given:
        site = Path(given)
        assert (site / "index.html").is_file(), f"ROTLIB_TEST_SITE={given} holds no built site"
        return BuiltBook(output=site.parent.parent, site=site)
    output = build_dir()
    if shared_build.claim(output, run_id()):  # (False when the collection hook has started it)
        shared_build.start(output, run_id(), pdf=True)  # a test collected by a path the hook did not see
    log = shared_step("book", "the book build")
    return BuiltBook(output=output, site=output / "_build" / "html", log=log)


@pytest.fixture(scope="session")
def built_pdf(built_book: BuiltBook) -> Path:
    """The whole-book PDF (tools/build_pdf.py), copied into the site as _downloads/book.pdf."""
    if os.environ.get("ROTLIB_TEST_SITE"):
        assert built_book.pdf.is_file(), "ROTLIB_TEST_SITE has no _downloads/book.pdf: run make pdf"
        return built_book.pdf
    require_chromium()
    built_book.pdf_log = shared_step("pdf", "the PDF build")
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
    """Skip without Debian's two Chromium builds on a developer machine; in CI (CI=true) a missing one is a
    failure."""
    missing = [str(path) for path in (CHROMIUM, HEADLESS_SHELL) if not (path.is_file() and os.access(path, os.X_OK))]
    if not missing:
        return
    message = (f"Debian's Chromium is missing ({', '.join(missing)}): run `make browser-deps` "
               "(apt-get install chromium chromium-headless-shell) to run the browser tests")
    if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
        pytest.fail(message, pytrace=False)
    pytest.skip(message)


@pytest.fixture(scope="session")
def chromium():
    """The run's browser: Debian's chromium-headless-shell (the browser's engine without its own layer,
    tools/site_browser.py) driven by python playwright (never a browser downloaded by playwright)."""
    require_chromium()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        browser = launch(playwright, HEADLESS_SHELL)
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
    context.set_default_timeout(WAIT_MS)  # every wait has a condition; this ceiling is for a busy machine
    context.set_default_navigation_timeout(WAIT_MS)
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


AXE = ROOT / "node_modules" / "axe-core" / "axe.min.js"


def axe_script() -> str:
    """axe-core's script (pinned in package-lock.json); a skip on a developer machine without it, a failure in CI."""
    if not AXE.is_file():
        message = "axe-core is not installed: run `make node-deps` (npm ci, versions pinned in package-lock.json)"
        if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
            pytest.fail(message, pytrace=False)
        pytest.skip(message)
    return AXE.read_text(encoding="utf-8")


@pytest.fixture(scope="session")
def axe_source() -> str:
    return axe_script()


@pytest.fixture(scope="session")
def page_survey(chromium, site_url):
    """``page_survey(page, screen)``: what every probe of ``screen`` measured on ``page`` (a site-relative URL),
    from one load of it for the whole run (tests/page_survey.py)."""
    folder = build_dir() / f".survey-{run_id()}" if not os.environ.get("ROTLIB_TEST_SITE") else \
        Path(os.environ.get("ROTLIB_TEST_SURVEY_DIR", "/tmp")) / f"rotlib-survey-{run_id()}"

    def measured(page: str, screen: str) -> dict:
        return page_survey_module.survey(folder, open_context, chromium, site_url, page, screen, axe_script)

    return measured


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


# ---------------------------------------------------------------------------------------------------------
# What the run was: written by the controller (never a worker) to _build/test-run.json, for the README's
# numbers (tools/test_run_stats.py) and for comparing runs.

RUN_RECORD = ROOT / "_build" / "test-run.json"


def pytest_sessionstart(session):
    session.config._rotlib_started = time.time()
    session.config._rotlib_machine_busy = run_timeline.machine_busy_seconds()


def pytest_configure(config):
    if not hasattr(config, "workerinput"):  # the controlling process: every report, a worker's too, comes here
        config._rotlib_timeline = run_timeline.Timeline()
        config.pluginmanager.register(config._rotlib_timeline, "rotlib-timeline")
    if hasattr(config, "workerinput") or not getattr(config.option, "numprocesses", None):  # where tests run
        config.pluginmanager.register(run_timeline.CpuMeter(), "rotlib-cpu-meter")


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    if hasattr(config, "workerinput") or not hasattr(config, "_rotlib_started"):
        return
    ended = time.time()
    counts = {kind: len(terminalreporter.stats.get(kind, [])) for kind in ("passed", "failed", "skipped", "error")}
    record = {
        "args": list(config.invocation_params.args),
        "whole_suite": not config.option.markexpr and not config.option.keyword and not config.option.file_or_dir,
        "counts": counts,
        "seconds": round(ended - config._rotlib_started, 1),
        "workers": getattr(config.option, "numprocesses", None) or 0,
        "cpus": os.cpu_count(),
        "load_average_at_end": [round(x, 2) for x in os.getloadavg()],
        "exit_status": int(exitstatus),
        "date": time.strftime("%Y-%m-%d"),
        "timeline": config._rotlib_timeline.summary(
            config._rotlib_started, run_timeline.build_steps(build_dir(), config._rotlib_started), ended,
            os.cpu_count() or 1, run_timeline.machine_busy_seconds() - config._rotlib_machine_busy),
    }
    terminalreporter.write_sep("-", "where the time went (tests/run_timeline.py)")
    for line in run_timeline.report_lines(record["timeline"]):
        terminalreporter.write_line(line)
    RUN_RECORD.parent.mkdir(parents=True, exist_ok=True)
    RUN_RECORD.write_text(json.dumps(record, indent=1) + "\n")
