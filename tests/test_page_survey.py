"""The page survey: its cache, shared by xdist workers that each serve the site on a port of their own, and the
same measurements from both of Debian's Chromium builds."""
from __future__ import annotations

import pytest

import page_survey
from page_survey import SCREENS, measure, moved_text


def test_a_page_measured_by_one_worker_reads_under_another_workers_origin(tmp_path, monkeypatch):
    loads = []

    def measure(open_context, chromium, site_url, page_name, screen, axe_source):
        loads.append(site_url)
        return {"status": 200, "figures": [{"src": f"{site_url}/_images/a.png", "natural": 10}],
                "problems": [f"console error at {site_url}/chapters/x.html: boom"]}

    monkeypatch.setattr(page_survey, "measure", measure)
    first = page_survey.survey(tmp_path, None, None, "http://127.0.0.1:41345", "chapters/x.html", "phone", None)
    second = page_survey.survey(tmp_path, None, None, "http://127.0.0.1:39887", "chapters/x.html", "phone", None)

    assert loads == ["http://127.0.0.1:41345"], "the page was loaded again instead of read from the cache"
    assert first["figures"][0]["src"] == "http://127.0.0.1:41345/_images/a.png"
    assert second["figures"][0]["src"] == "http://127.0.0.1:39887/_images/a.png"
    assert second["problems"] == ["console error at http://127.0.0.1:39887/chapters/x.html: boom"]
    assert second["status"] == 200


CHAPTER_WITH_EVERYTHING = "chapters/averaging.html"  # wide and long formulas, explorables, figures, exercises


def without_times(results: dict) -> dict:
    """A survey's results without what depends on when things happened: the layout shifts, of which only the
    verdict is kept (page_survey.moved_text; a shift's size and time follow the machine's load)."""
    kept = dict(results)
    if "layout_shifts" in kept:
        kept["layout_shifts"] = moved_text(kept["layout_shifts"])
    return kept


@pytest.mark.book
@pytest.mark.browser
def test_the_browser_and_its_headless_shell_measure_a_chapter_alike(chromium, site_url, page_survey, axe_source):
    """The run measures pages in chromium-headless-shell (tools/site_browser.py); a reader has chromium. Both, of
    one release, find the same on a chapter with every kind of content, on every screen and by every probe:
    clipping, wide formulas, each formula's fit, brackets, figures, contrast, axe-core's findings."""
    from conftest import open_context
    from site_browser import CHROMIUM, CHROMIUM_ARGS

    browser = chromium.browser_type.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS, headless=True)
    try:
        assert browser.version == chromium.version, (browser.version, chromium.version)
        for screen in SCREENS:
            shell = without_times(page_survey(CHAPTER_WITH_EVERYTHING, screen))
            full = without_times(measure(open_context, browser, site_url, CHAPTER_WITH_EVERYTHING, screen,
                                         lambda: axe_source))
            assert full.keys() == shell.keys()
            differ = {probe: (full[probe], shell[probe]) for probe in full if full[probe] != shell[probe]}
            assert differ == {}, f"{screen}: chromium and chromium-headless-shell measured differently: {differ}"
    finally:
        browser.close()
    compared = {screen: len(page_survey(CHAPTER_WITH_EVERYTHING, screen)["math_fit"]["inline"])
                for screen in ("desktop", "phone")}
    assert min(compared.values()) > 50, compared  # each formula's size in its line, hundreds of them, compared
