"""The reader's progress (issue 23), in Debian's Chromium over http and from file:// URLs.

Answers and verdicts come back after a reload (per exercise and per variant), solved / attempted / not started
shows at the exercise's title, in the sidebar and under the chapter's title, and on the progress page; export,
reset and import give the same state back; malformed, oversized and foreign files are refused with nothing
changed; storage that is disabled, full or corrupted leaves the book working, with one note on the progress page;
exercises the site no longer has are dropped without an error; the answer data still loads at the first Check
only. The truth the tests compare with: the exercise bank's reference answers and the localStorage the page
wrote, read back by the test itself.
"""
from __future__ import annotations

import datetime
import json

import pytest

from conftest import open_context, wait_for_math
from test_browser import exercise_bank, web_text, wrong_text
from page_survey import AXE_RUN, AXE_TAGS

pytestmark = [pytest.mark.book, pytest.mark.browser]

KEY = "rotlib-progress"
CHAPTER = "quaternions"
WAIT_MS = 60000


@pytest.fixture(params=["http", "file"])
def site(request, chromium, built_book):
    """(make_context, base URL): the site over http (the session's server) or opened from file:// URLs."""
    if request.param == "http":
        base = request.getfixturevalue("site_url")
    else:
        base = built_book.site.resolve().as_uri()
    contexts = []

    def make(**options):
        context, record = open_context(chromium, base, **options)
        contexts.append(context)
        return context, record

    yield make, base
    for context in contexts:
        context.close()


def visit(page, url: str):
    page.goto(url, wait_until="load")
    page.wait_for_function("() => document.readyState === 'complete' && !!window.rotlibExercises"
                           " || !document.querySelector('.rotlib-exercise')", timeout=WAIT_MS)
    wait_for_math(page)
    return page


def chapter(base: str, stem: str = CHAPTER) -> str:
    return f"{base}/chapters/{stem}.html"


def check(page, exercise_id: str, text: str) -> bool:
    box = page.locator(f"#exercise-{exercise_id}")
    box.locator(".rotlib-answer").fill(text)
    box.locator(".rotlib-check").click()
    page.wait_for_function("(el) => el.textContent.length > 0", arg=box.locator(".rotlib-feedback").element_handle(),
                           timeout=WAIT_MS)
    return "rotlib-correct" in (box.locator(".rotlib-feedback").get_attribute("class") or "").split()


def stored(page):
    text = page.evaluate(f"() => localStorage.getItem('{KEY}')")
    return None if text is None else json.loads(text)


def box_state(page, exercise_id: str) -> dict:
    return page.evaluate("""(id) => { const box = document.getElementById('exercise-' + id);
        const status = box.querySelector('.rotlib-exercise-title .rotlib-status');
        return {answer: box.querySelector('.rotlib-answer').value,
                feedback: box.querySelector('.rotlib-feedback').className,
                status: status.getAttribute('data-status'), text: status.textContent,
                variant: box.querySelector('.rotlib-variant:not(.rotlib-hidden) .rotlib-variant-data').dataset.seed};
    }""", exercise_id)


def sidebar_count(page, stem: str = CHAPTER) -> dict:
    return page.evaluate("""(stem) => { const link = [...document.querySelectorAll('#pst-primary-sidebar a')]
            .find(a => (a.getAttribute('href') || '').split('#')[0].endsWith(stem + '.html')
                       || (a.classList.contains('current') && location.pathname.endsWith(stem + '.html')));
        const count = link && link.querySelector('.rotlib-toc-progress');
        return count ? {shown: count.querySelector('.rotlib-toc-count').textContent,
                        spoken: count.querySelector('.visually-hidden').textContent} : null; }""", stem)


def progress_counts(page) -> dict:
    return page.evaluate("""() => Object.fromEntries([...document.querySelectorAll('.rotlib-progress-chapter')]
        .map(s => [s.querySelector('h2 a').getAttribute('href'), s.querySelector('.rotlib-progress-counts').textContent]))""")


def test_a_solved_exercise_is_kept_in_the_box_the_sidebar_and_the_progress_page(site):
    make, base = site
    bank = exercise_bank()
    ids = bank.for_chapter(CHAPTER)
    first, second = ids[0], ids[1]
    context, record = make()
    requests = []
    context.on("request", lambda r: requests.append(r.url))
    page = visit(context.new_page(), chapter(base))
    assert box_state(page, first)["status"] == "new" and box_state(page, first)["text"] == "Status: not started"
    right = web_text(bank.solution(first, 0))
    assert check(page, first, right)
    assert not check(page, second, wrong_text(bank.solution(second, 0)))
    kept = stored(page)
    assert kept["format"] == "rotlib-progress" and kept["schema"] == 1
    assert kept["exercises"][first]["variants"]["0"]["answer"] == right
    requests.clear()
    visit(page, chapter(base))
    state = box_state(page, first)
    assert state["answer"] == right and "rotlib-correct" in state["feedback"].split(), state
    assert state["status"] == "solved" and state["text"] == "Status: solved", state
    assert box_state(page, second)["status"] == "tried" and box_state(page, second)["text"] == "Status: attempted"
    assert box_state(page, ids[2])["status"] == "new"
    assert [u for u in requests if "rotlib-answers" in u] == [], "keeping progress loaded the answer data"
    assert sidebar_count(page) == {"shown": f"1/{len(ids)}", "spoken": f", exercises solved: 1 of {len(ids)}"}
    assert page.locator(".rotlib-chapter-progress .rotlib-chapter-count").text_content() == \
        f"Exercises solved: 1/{len(ids)}"
    # another chapter's page shows the count in its sidebar too
    other = next(stem for stem in bank.CHAPTERS if stem != CHAPTER)
    visit(page, chapter(base, other))
    assert sidebar_count(page)["shown"] == f"1/{len(ids)}"
    # the progress page: linked from the chapter; counts, the date, the total
    page.locator(".rotlib-chapter-progress a").click()
    page.wait_for_url("**/progress.html", timeout=WAIT_MS)
    page.wait_for_function("() => document.querySelector('.rotlib-progress-total').textContent.startsWith('In all')",
                           timeout=WAIT_MS)
    today = datetime.date.today().isoformat()
    counts = progress_counts(page)
    assert counts[f"chapters/{CHAPTER}.html"] == f"1 solved, 1 attempted, {len(ids) - 2} left; last attempt {today}"
    assert counts[f"chapters/{other}.html"] == f"0 solved, 0 attempted, {len(bank.for_chapter(other))} left"
    total = len(bank.ids())
    assert page.locator(".rotlib-progress-total").text_content() == \
        f"In all: 1 of {total} exercises solved, 1 attempted, {total - 2} not started. Last attempt: {today}."
    links = page.evaluate("() => [...document.querySelectorAll('.rotlib-progress-chapter li a')].map(a => a.getAttribute('href'))")
    assert links == [f"chapters/{stem}.html#exercise-{i}" for stem in bank.CHAPTERS for i in bank.for_chapter(stem)]
    assert page.locator(".rotlib-progress-note").is_hidden()
    assert "never sent anywhere" in page.locator("article").inner_text()
    assert record.problems() == [], "\n".join(record.problems())


def test_each_variant_keeps_its_own_answer(browser_context, site_url):
    bank = exercise_bank()
    exercise_id = next(i for i in bank.for_chapter(CHAPTER) if len(bank.variants(i)) > 1)
    seeds = bank.variants(exercise_id)
    context, record = browser_context()
    page = visit(context.new_page(), chapter(site_url))
    box = page.locator(f"#exercise-{exercise_id}")
    first = wrong_text(bank.solution(exercise_id, seeds[0]))
    assert not check(page, exercise_id, first)
    box.locator(".rotlib-new-variant").click()
    assert box_state(page, exercise_id)["answer"] == "", "a new variant starts empty"
    second = web_text(bank.solution(exercise_id, seeds[1]))
    assert check(page, exercise_id, second)
    visit(page, chapter(site_url))  # the last variant shown comes back, with its answer
    state = box_state(page, exercise_id)
    assert (state["variant"], state["answer"], state["status"]) == (str(seeds[1]), second, "solved"), state
    for _ in seeds[2:]:
        box.locator(".rotlib-new-variant").click()
        assert box_state(page, exercise_id)["answer"] == ""
    box.locator(".rotlib-new-variant").click()  # round to the first variant: its answer, kept
    state = box_state(page, exercise_id)
    assert (state["variant"], state["answer"]) == (str(seeds[0]), first), state
    assert "rotlib-incorrect" in state["feedback"].split()
    assert record.problems() == [], "\n".join(record.problems())


def open_progress(context, base: str):
    page = context.new_page()
    page.goto(f"{base}/progress.html", wait_until="load")
    page.wait_for_function("() => document.querySelector('.rotlib-progress-total').textContent.startsWith('In all')",
                           timeout=WAIT_MS)
    return page


def progress_texts(page) -> dict:
    return {"total": page.locator(".rotlib-progress-total").text_content(), "chapters": progress_counts(page),
            "statuses": page.evaluate("() => [...document.querySelectorAll('.rotlib-progress-chapter .rotlib-status')]"
                                      ".map(s => s.dataset.status)")}


def solve_some(page, base: str):
    bank = exercise_bank()
    ids = bank.for_chapter(CHAPTER)
    visit(page, chapter(base))
    assert check(page, ids[0], web_text(bank.solution(ids[0], 0)))
    assert not check(page, ids[1], wrong_text(bank.solution(ids[1], 0)))


def test_export_reset_import_gives_the_same_state_back(site, tmp_path):
    make, base = site
    context, record = make(accept_downloads=True)
    page = context.new_page()
    solve_some(page, base)
    page = open_progress(context, base)
    before, kept_before = progress_texts(page), stored(page)
    assert before["statuses"].count("solved") == 1 and before["statuses"].count("tried") == 1
    with page.expect_download(timeout=WAIT_MS) as download:
        page.locator(".rotlib-progress-export").click()
    path = tmp_path / download.value.suggested_filename
    download.value.save_as(path)
    assert path.name.startswith("rotations-progress-") and path.suffix == ".json"
    exported = json.loads(path.read_text())
    assert exported["format"] == "rotlib-progress" and exported["schema"] == 1
    assert exported["exercises"] == kept_before["exercises"]
    assert path.stat().st_size < 10000  # a small file
    page.once("dialog", lambda dialog: dialog.dismiss())  # reset asks first: "no" keeps everything
    page.locator(".rotlib-progress-reset").click()
    assert progress_texts(page) == before and stored(page) == kept_before
    page.once("dialog", lambda dialog: dialog.accept())
    page.locator(".rotlib-progress-reset").click()
    page.wait_for_function("() => document.querySelector('.rotlib-progress-message').textContent === 'Progress erased.'",
                           timeout=WAIT_MS)
    assert stored(page) is None
    assert set(progress_texts(page)["statuses"]) == {"new"}
    page.locator(".rotlib-progress-import").set_input_files(str(path))
    page.wait_for_function("() => document.querySelector('.rotlib-progress-message').textContent.startsWith('Imported')",
                           timeout=WAIT_MS)
    assert progress_texts(page) == before
    assert stored(page)["exercises"] == kept_before["exercises"]
    visit(page, chapter(base))
    assert box_state(page, exercise_bank().for_chapter(CHAPTER)[0])["status"] == "solved"
    assert record.problems() == [], "\n".join(record.problems())


BAD_FILES = {
    "malformed": (b"{\"format\": \"rotlib-progress\", \"schema\": 1, \"exercises\": {", "the file is not JSON"),
    "oversized": (b"{\"format\": \"rotlib-progress\", \"schema\": 1, \"exercises\": {}, \"pad\": \""
                  + b"x" * 300_000 + b"\"}", "the file is too large"),
    "foreign": (json.dumps({"cells": [], "nbformat": 4}).encode(), "it is not a progress file of this book"),
    "newer": (json.dumps({"format": "rotlib-progress", "schema": 2, "exercises": {}}).encode(),
              "made by a newer version of the book"),
    "bad-entry": (json.dumps({"format": "rotlib-progress", "schema": 1,
                              "exercises": {"q-multiply": {"variants": {"0": {"answer": 42}}}}}).encode(),
                  "an answer or a verdict is not text"),
}


@pytest.mark.parametrize("kind", sorted(BAD_FILES))
def test_a_bad_file_is_refused_and_nothing_changes(browser_context, site_url, tmp_path, kind):
    content, reason = BAD_FILES[kind]
    context, record = browser_context()
    page = context.new_page()
    solve_some(page, site_url)
    page = open_progress(context, site_url)
    before, kept_before = progress_texts(page), stored(page)
    path = tmp_path / f"{kind}.json"
    path.write_bytes(content)
    page.locator(".rotlib-progress-import").set_input_files(str(path))
    page.wait_for_function("() => document.querySelector('.rotlib-progress-message').textContent.startsWith('Not imported')",
                           timeout=WAIT_MS)
    text = page.locator(".rotlib-progress-message").text_content()
    assert reason in text and text.endswith("Nothing was changed."), text
    assert progress_texts(page) == before and stored(page) == kept_before
    assert record.problems() == [], "\n".join(record.problems())


DISABLED = """Object.defineProperty(window, 'localStorage', {configurable: true,
    get() { throw new DOMException('The operation is insecure.', 'SecurityError'); }});"""
FULL = """(() => { const real = Storage.prototype.setItem;
    Storage.prototype.setItem = function (key, value) {
        if (String(key).startsWith('rotlib-progress')) { throw new DOMException('quota', 'QuotaExceededError'); }
        return real.call(this, key, value); }; })();"""
CORRUPTED = '{"format": "rotlib-progress", "schema": 1, "exerc'  # stored once, by the test, in the page


@pytest.mark.parametrize("kind, script, note", [
    ("disabled", DISABLED, "does not let the book keep anything"),
    ("full", FULL, "storage for the book is full"),
    ("corrupted", CORRUPTED, "could not be read"),
])
def test_storage_disabled_full_or_corrupted_leaves_the_book_working(site, kind, script, note):
    make, base = site
    bank = exercise_bank()
    first = bank.for_chapter(CHAPTER)[0]
    context, record = make()
    if kind == "corrupted":
        # stored from the page, then read by the page loaded again (an init script that stored it on its first
        # run only, marked so in the storage, was seen to store it again on a later page: twice in 4 clean-clone
        # runs of 24 Dec, file:// only)
        page = visit(context.new_page(), chapter(base))
        page.evaluate("([key, text]) => localStorage.setItem(key, text)", [KEY, script])
        page = visit(page, chapter(base))
        assert page.evaluate("(key) => localStorage.getItem(key)", KEY) == script
    else:
        context.add_init_script(script)
        page = visit(context.new_page(), chapter(base))
    assert check(page, first, web_text(bank.solution(first, 0)))  # the box still checks
    assert box_state(page, first)["status"] == "solved"  # and this page still shows it
    page = open_progress(context, base)
    notes = page.evaluate("() => [...document.querySelectorAll('.rotlib-progress-note')]"
                          ".filter(n => !n.hidden).map(n => n.textContent)")
    if kind == "corrupted":  # the check above replaced what could not be read: kept from now on
        assert notes == [] and progress_texts(page)["statuses"].count("solved") == 1
        page.evaluate("() => localStorage.setItem('rotlib-progress', 'not json')")
        page.reload(wait_until="load")
        page.wait_for_function("() => !document.querySelector('.rotlib-progress-note').hidden", timeout=WAIT_MS)
        notes = [page.locator(".rotlib-progress-note").text_content()]
    assert len(notes) == 1 and note in notes[0], notes
    assert record.problems() == [], "\n".join(record.problems())  # (the theme's scripts too: _ext/lighten.py)


def test_what_the_site_no_longer_has_is_dropped_without_a_word(browser_context, site_url):
    bank = exercise_bank()
    first = bank.for_chapter(CHAPTER)[0]
    old = {"format": "rotlib-progress", "schema": 1, "exercises": {
        "renamed-long-ago": {"current": 0, "variants": {"0": {"answer": "1", "correct": True, "solved": True,
                                                               "at": "2026-01-02T03:04:05Z"}}},
        first: {"current": 0, "variants": {
            "0": {"answer": "[1, 0, 0, 0]", "correct": False, "feedback": "Not correct.", "at": "2026-01-02T03:04:05Z"},
            "977": {"answer": "2", "correct": True, "solved": True, "at": "2026-01-02T03:04:05Z"}}}}}
    context, record = browser_context()
    context.add_init_script(f"try {{ if (!localStorage.getItem('test-seeded')) {{ localStorage.setItem('test-seeded', '1');"
                            f" localStorage.setItem('{KEY}', {json.dumps(json.dumps(old))}); }} }} catch (e) {{}}")
    page = open_progress(context, site_url)
    assert page.locator(".rotlib-progress-note").is_hidden()
    texts = progress_texts(page)
    assert texts["statuses"].count("tried") == 1 and "solved" not in texts["statuses"]
    kept = stored(page)["exercises"]
    assert set(kept) == {first} and set(kept[first]["variants"]) == {"0"}
    visit(page, chapter(site_url))
    assert box_state(page, first)["answer"] == "[1, 0, 0, 0]"
    assert record.problems() == [], "\n".join(record.problems())


@pytest.mark.parametrize("mode", ["light", "dark"])
def test_progress_marks_are_accessible(browser_context, site_url, axe_source, mode):
    """axe-core finds nothing on a chapter with a solved and an attempted exercise, nor on the progress page, in
    light and dark mode; the controls are reachable with the keyboard and named."""
    context, record = browser_context(color_scheme=mode)
    context.add_init_script(f"try {{ localStorage.setItem('mode', '{mode}'); localStorage.setItem('theme', '{mode}'); }}"
                            " catch (e) {}")
    page = context.new_page()
    solve_some(page, site_url)
    failures = {}
    for url in (chapter(site_url), f"{site_url}/progress.html"):
        visit(page, url)
        page.add_script_tag(content=axe_source)
        violations = page.evaluate(AXE_RUN, AXE_TAGS)
        if violations:
            failures[url] = violations
    assert failures == {}, failures
    names = page.evaluate("""() => [...document.querySelectorAll('.rotlib-progress-actions button, .rotlib-progress-import')]
        .map(e => e.labels && e.labels.length ? e.labels[0].textContent.trim() : e.textContent.trim())""")
    assert names == ["Export progress (JSON file)", "Import progress from a file", "Reset progress\u2026"], names
    reached = set()
    for _ in range(200):
        page.keyboard.press("Tab")
        reached.add(page.evaluate("() => document.activeElement.className"))
        if {"rotlib-progress-export", "rotlib-progress-import", "rotlib-progress-reset"} <= reached:
            break
    assert {"rotlib-progress-export", "rotlib-progress-import", "rotlib-progress-reset"} <= reached, reached
    assert record.problems() == [], "\n".join(record.problems())
