"""The built site in Debian's Chromium, offline: every request outside 127.0.0.1 is blocked and recorded.

Per page: math typeset with no MathJax errors, no console/page errors, nothing requested from outside,
every image with alt text, no sideways scrolling at phone width, figures readable in dark mode. Exercises:
a right answer (the bank's reference solution, typed) is accepted, a wrong one rejected, user input is
echoed as text only, "New variant" switches the statement. Download links return their files.
"""
from __future__ import annotations

import json

import pytest

from conftest import chapter_stems, open_page, wait_for_math
from page_survey import PHONE, moved_text

pytestmark = [pytest.mark.book, pytest.mark.browser]

STEMS = chapter_stems()


def chapter_url(site_url: str, stem: str) -> str:
    return f"{site_url}/chapters/{stem}.html"


@pytest.mark.parametrize("stem", STEMS)
def test_page_is_typeset_offline_and_clean(page_survey, stem):
    seen = page_survey(f"chapters/{stem}.html", "desktop")
    assert seen["status"] == 200, f"{stem}: HTTP {seen['status']}"
    math_state = seen["typeset"]
    assert math_state["untypeset"] == [], f"{stem}: math left untypeset: {math_state['untypeset'][:5]}"
    assert math_state["errors"] == [], f"{stem}: MathJax errors: {math_state['errors'][:5]}"
    if math_state["sources"]:
        assert math_state["containers"] >= math_state["sources"]
    images = seen["images"]  # (figures load lazily, when they come near the screen: each was asked for)
    assert [i["src"] for i in images if not i["alt"].strip()] == [], f"{stem}: images without alt text"
    assert [i["src"] for i in images if not i["ok"]] == [], f"{stem}: images that did not load"
    assert seen["problems"] == [], f"{stem}: " + "\n".join(seen["problems"])


def test_book_has_math_somewhere(page_survey):
    """The typesetting check above must not pass vacuously: the book's pages carry math."""
    counts = {stem: page_survey(f"chapters/{stem}.html", "desktop")["math_count"] for stem in STEMS}
    assert sum(counts.values()) > 0, f"no typeset math on any page: {counts}"


def first_page_with_math(context, site_url: str):
    for stem in STEMS:
        page = context.new_page()
        page.goto(chapter_url(site_url, stem), wait_until="load")
        if wait_for_math(page):
            return page
        page.close()
    pytest.fail("no page of the book loads MathJax")


@pytest.mark.parametrize("stem", STEMS)
def test_phone_width_does_not_scroll_sideways(page_survey, stem):
    seen = page_survey(f"chapters/{stem}.html", "phone")
    width = seen["wide_equations"]["pageWidth"]
    assert width <= PHONE["width"] + 1, f"{stem}: page is {width}px wide at {PHONE['width']}px"
    for box in seen["wide_equations"]["boxes"]:  # a wide equation must scroll inside its own box
        assert box["overflow"] in ("auto", "scroll"), f"{stem}: a wide equation does not scroll: {box}"
        assert box["width"] <= PHONE["width"]
    assert seen["problems"] == [], f"{stem}: " + "\n".join(seen["problems"])


def test_wide_equation_scrolls_inside_its_box(browser_context, site_url):
    """A formula that MathJax cannot break narrow enough for a phone (gimbal lock's two ZYX matrices side by side;
    most long formulas now break to the column, tests/test_math_fits.py) scrolls in its own box, the page
    does not, and the box says on which side it continues. (The world-frame rate, this test's formula before,
    fits but for 19 px since a theorem box's content takes the box's whole width on a phone.)"""
    context, _ = browser_context(viewport=PHONE, is_mobile=True)
    page = open_page(context, chapter_url(site_url, "gimbal_lock"))
    result = page.evaluate("""() => {
        const box = document.querySelector('#equation-eq-gimbal-zyx mjx-container[display="true"]');
        return {page: document.documentElement.scrollWidth, inner: box.scrollWidth, outer: box.clientWidth,
                overflow: getComputedStyle(box).overflowX, more: box.getAttribute('data-more'),
                tabindex: box.getAttribute('tabindex')};
    }""")
    assert result["inner"] > result["outer"] + 20, result  # the test equation really is wider than its box
    assert result["page"] <= PHONE["width"] + 1, result
    assert result["overflow"] in ("auto", "scroll") and result["outer"] <= PHONE["width"], result
    assert result["more"] == "right" and result["tabindex"] == "0", result  # a keyboard can scroll it


def test_an_equation_number_goes_above_its_formula_only_where_both_do_not_fit(page_survey):
    """On a phone the number of a formula wider than what the number leaves of the column stands on a line of
    its own, above it at the right, and the formula takes the whole column (Euler angles' (14), two products of
    matrices: 278 px beside its number, where it scrolled; it fits 343); a narrow numbered formula keeps its
    number beside it, as every numbered formula of every chapter does at 1280 px."""
    phone = {stem: page_survey(f"chapters/{stem}.html", "phone")["equation_numbers"] for stem in STEMS}
    order = next(n for n in phone["euler_angles"] if n["id"] == "equation-eq-order-matters")
    assert order["above"] and order["width"] >= order["column"] - 1 and not order["scrolls"], order
    numbered = [n for numbers in phone.values() for n in numbers]
    assert any(n["beside"] for n in numbered), numbered  # (not every number goes above on a phone)
    assert [n for n in numbered if not (n["above"] or n["beside"])] == [], numbered
    desktop = {stem: page_survey(f"chapters/{stem}.html", "desktop")["equation_numbers"] for stem in STEMS}
    assert sum(map(len, desktop.values())) >= 30, desktop
    assert {stem: [n["id"] for n in numbers if not n["beside"]] for stem, numbers in desktop.items()
            if any(not n["beside"] for n in numbers)} == {}, desktop


@pytest.mark.parametrize("stem", STEMS)
def test_figures_stay_readable_in_dark_mode(page_survey, stem):
    seen = page_survey(f"chapters/{stem}.html", "desktop-dark")
    assert seen["theme"] == "dark"
    for figure in seen["readability"]:
        assert "error" not in figure, figure
        # WCAG's 3:1 for graphics: the figure's lines stand out from the background the reader sees.
        assert figure["contrast"] >= 3, f"{stem}: figure unreadable in dark mode: {figure}"
    assert seen["problems"] == [], f"{stem}: " + "\n".join(seen["problems"])


# ---------------------------------------------------------------------------------------------------------
# Exercises


def exercise_bank():
    return pytest.importorskip("rotlib.exercises", reason="the exercise bank rotlib.exercises is not importable")


def web_text(value) -> str:
    """A reference answer as a student types it: numbers to 12 significant digits, lists of rows."""
    if isinstance(value, str):
        return value
    if isinstance(value, bool):
        raise TypeError(f"unexpected boolean answer {value!r}")
    if isinstance(value, (int, float)):
        return f"{value:.12g}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(web_text(v) for v in value) + "]"
    if hasattr(value, "tolist"):
        return web_text(value.tolist())
    raise TypeError(f"cannot type an answer of type {type(value).__name__}")


def wrong_text(value) -> str:
    """A clearly wrong answer of the right shape: every number shifted by 0.7 (strings: plus 7)."""
    if isinstance(value, str):
        return f"({value}) + 7"
    if isinstance(value, (int, float)):
        return f"{value + 0.7:.12g}"
    if hasattr(value, "tolist"):
        value = value.tolist()
    return "[" + ", ".join(wrong_text(v) for v in value) + "]"


def exercise_pages() -> list[tuple[str, str]]:
    bank = exercise_bank()
    return [(stem, exercise_id) for stem in STEMS if stem in bank.CHAPTERS for exercise_id in bank.for_chapter(stem)]


def submit(page, exercise_id: str, text: str) -> dict:
    box = page.locator(f"#exercise-{exercise_id}")
    box.locator(".rotlib-answer").fill(text)
    box.locator(".rotlib-check").click()
    feedback = box.locator(".rotlib-feedback")
    feedback.wait_for(state="visible")
    page.wait_for_function("(el) => el.textContent.length > 0", arg=feedback.element_handle())
    return {"text": feedback.text_content(), "classes": feedback.get_attribute("class") or ""}


def accepted(result: dict) -> bool:
    return "rotlib-correct" in result["classes"].split()


HOSTILE = ["<img src=x onerror=\"window.__pwned=1\">", "", "1,5", "0x10", "1abc", "1e400", "\u22121", "[[1, 2], [3]]",
           "__import__('os')"]
HOSTILE_SEEN: dict[str, dict] = {}  # hostile text -> hostile_feedback(), for this worker's tests


def hostile_feedback(page, exercise_id: str, text: str, record) -> dict:
    """What the box of ``exercise_id`` answers to ``text`` typed and checked (an empty box checked as it is): the
    verdict, the number of elements inside the feedback (it must be text), whether the page ran a script that
    the text carried; and what the browser reported so far."""
    if text or page.locator(f"#exercise-{exercise_id} .rotlib-answer").input_value():
        result = submit(page, exercise_id, text)
    else:  # an empty box: the form still answers
        box = page.locator(f"#exercise-{exercise_id}")
        box.locator(".rotlib-check").click()
        page.wait_for_function("(el) => el.textContent.length > 0", arg=box.locator(".rotlib-feedback").element_handle())
        result = {"text": box.locator(".rotlib-feedback").text_content(), "classes": ""}
    return {**result, "elements": page.evaluate("() => document.querySelectorAll('.rotlib-feedback *').length"),
            "pwned": page.evaluate("() => window.__pwned"), "problems": record.problems()}


def test_every_exercise_box_accepts_right_and_rejects_wrong(browser_context, site_url):
    """(Its load of the first exercise's page also types every HOSTILE text into that box, first, for the hostile
    input test below.)"""
    bank = exercise_bank()
    pairs = exercise_pages()
    assert pairs, "no exercises in the bank"
    context, record = browser_context()
    failures = []
    for stem in sorted({stem for stem, _ in pairs}):
        page = open_page(context, chapter_url(site_url, stem))
        ids_on_page = page.evaluate("() => [...document.querySelectorAll('.rotlib-exercise')].map(e => e.id)")
        assert ids_on_page == [f"exercise-{i}" for i in bank.for_chapter(stem)], f"{stem}: exercises on the page"
        if stem == pairs[0][0]:
            for hostile in HOSTILE:
                HOSTILE_SEEN[hostile] = hostile_feedback(page, pairs[0][1], hostile, record)
        for exercise_id in bank.for_chapter(stem):
            reference = bank.solution(exercise_id, 0)
            right = submit(page, exercise_id, web_text(reference))
            if not accepted(right):
                failures.append(f"{exercise_id}: reference {web_text(reference)!r} rejected: {right['text']}")
            wrong = submit(page, exercise_id, wrong_text(reference))
            if accepted(wrong) or bank.check(exercise_id, wrong_text(reference), seed=0).correct:
                failures.append(f"{exercise_id}: wrong answer {wrong_text(reference)!r} accepted")
        page.close()
    assert failures == [], "\n".join(failures)
    assert record.problems() == [], "\n".join(record.problems())


def test_new_variant_switches_statement_and_answer(browser_context, site_url):
    bank = exercise_bank()
    randomized = [(stem, i) for stem, i in exercise_pages() if len(bank.variants(i)) > 1]
    if not randomized:
        pytest.skip("no randomized exercise in the bank")
    stem, exercise_id = randomized[0]
    context, record = browser_context()
    page = open_page(context, chapter_url(site_url, stem))
    box = page.locator(f"#exercise-{exercise_id}")
    visible = box.locator(".rotlib-variant:not(.rotlib-hidden)")
    assert visible.count() == 1
    # the other variants wait inert (a <template>: not styled, not laid out, not in the accessibility tree) until
    # asked for; so does every exercise's of the page
    seeds = bank.variants(exercise_id)
    assert (box.locator(".rotlib-variant").count(), box.locator("template.rotlib-later-variant").count()) == \
        (1, len(seeds) - 1)
    assert page.locator(".rotlib-variant").count() == page.locator(".rotlib-exercise").count()
    first_statement = visible.inner_text()
    box.locator(".rotlib-new-variant").click()
    assert visible.count() == 1
    assert (box.locator(".rotlib-variant").count(), box.locator("template.rotlib-later-variant").count()) == \
        (len(seeds), 0)
    assert box.locator(".rotlib-variant-data").evaluate_all("ds => ds.map(d => Number(d.dataset.seed))") == \
        [int(seed) for seed in seeds]  # in their order
    seed = int(visible.locator(".rotlib-variant-data").get_attribute("data-seed"))
    assert seed == bank.variants(exercise_id)[1]
    second = bank.solution(exercise_id, seed)
    if web_text(second) != web_text(bank.solution(exercise_id, 0)):
        assert visible.inner_text() != first_statement
    assert accepted(submit(page, exercise_id, web_text(second)))
    # the solution stays hidden until asked for
    details = visible.locator("details.rotlib-solution")
    assert details.count() == 1 and not details.evaluate("d => d.open")
    assert not visible.locator(".rotlib-solution-body").is_visible()
    details.locator("summary").click()
    assert visible.locator(".rotlib-solution-body").is_visible()
    assert record.problems() == [], "\n".join(record.problems())


@pytest.mark.parametrize("hostile", HOSTILE)
def test_hostile_input_gets_feedback_as_text(browser_context, site_url, hostile):
    """Typed on the load of the test above; if that did not reach it in this worker, on a load of its own."""
    pairs = exercise_pages()
    if not pairs:
        pytest.skip("no exercises in the bank")
    stem, exercise_id = pairs[0]
    if hostile not in HOSTILE_SEEN:
        context, record = browser_context()
        HOSTILE_SEEN[hostile] = hostile_feedback(open_page(context, chapter_url(site_url, stem)), exercise_id, hostile,
                                                 record)
    result = HOSTILE_SEEN[hostile]
    assert result["text"].strip(), f"no feedback for {hostile!r}"
    assert not accepted(result)
    assert result["elements"] == 0
    assert result["pwned"] is None
    assert result["problems"] == [], "\n".join(result["problems"])


# ---------------------------------------------------------------------------------------------------------
# Downloads


def test_download_links_return_files(browser_context, site_url, built_pdf):
    context, record = browser_context(accept_downloads=True)
    links = {}
    for stem in STEMS:
        page = context.new_page()
        page.goto(chapter_url(site_url, stem), wait_until="domcontentloaded")
        hrefs = page.evaluate("() => [...document.querySelectorAll('a.rotlib-download')].map(a => a.href)")
        notebook_links = [h for h in hrefs if h.endswith(f"/{stem}.ipynb")]
        assert notebook_links, f"{stem}: no 'Download notebook' link"
        for href in hrefs:
            links[href] = stem
        page.close()
    root = context.new_page()
    root.goto(f"{site_url}/index.html")
    root.wait_for_url(chapter_url(site_url, STEMS[0]))  # index.html forwards to the start page
    wait_for_math(root)
    start_links = root.evaluate("() => [...document.querySelectorAll('a.rotlib-download')].map(a => a.href)")
    assert any(h.endswith("notebooks.zip") for h in start_links), "start page: no 'all notebooks' zip link"
    assert any(h.endswith(".pdf") for h in start_links), "start page: no PDF link"
    for href in links:
        response = context.request.get(href)
        assert response.status == 200, f"{href}: HTTP {response.status}"
        body = response.body()
        if href.endswith(".ipynb"):
            notebook = json.loads(body)
            assert notebook["nbformat"] == 4 and notebook["cells"], href
        elif href.endswith(".zip") or href.endswith(".whl"):
            assert body[:2] == b"PK", f"{href} is not a zip file"
        elif href.endswith(".pdf"):
            assert body[:5] == b"%PDF-", f"{href} is not a PDF"
    assert record.problems() == [], "\n".join(record.problems())


@pytest.mark.parametrize("mode", ["light", "dark"])
def test_math_arrives_drawn_in_the_text_colour_with_no_engine_and_no_font(browser_context, site_url, mode):
    """No TeX engine runs in the page and no math font is fetched: each formula is MathJax's SVG from the build,
    each glyph a <use> of a path the page defines (a missing one would draw nothing), drawn in the colour of
    the text around it, in light and in dark mode."""
    context, record = browser_context(color_scheme=mode)
    requested = []
    context.on("request", lambda request: requested.append(request.url))
    page = open_page(context, chapter_url(site_url, "quaternions"))
    state = page.evaluate("""() => {
        const uses = [...document.querySelectorAll('mjx-container svg use')];
        const target = u => document.getElementById((u.getAttribute('href') || '').slice(1));
        const lost = uses.filter(u => !target(u) || target(u).tagName !== 'path').map(u => u.getAttribute('href'));
        // a glyph with ink (a space's path is empty) in a drawing that is shown has an extent (a long display
        // formula has a second drawing for narrow columns, not shown at this width)
        const inked = uses.filter(u => target(u) && target(u).getAttribute('d')
                                       && u.closest('mjx-container > svg').checkVisibility());
        const blank = inked.filter(u => u.getBBox().width === 0).map(u => u.getAttribute('href'));
        const formula = document.querySelector('#equation-eq-quaternion mjx-container');
        const drawing = formula.querySelector('svg > g');
        const box = formula.querySelector('svg').getBoundingClientRect();
        return {engine: typeof window.MathJax,
                scripts: [...document.scripts].map(s => s.src).filter(s => /mathjax/i.test(s)),
                uses: uses.length, inked: inked.length, lost, blank,
                fill: getComputedStyle(drawing).fill, text: getComputedStyle(formula.closest('div.math')).color,
                background: getComputedStyle(document.body).backgroundColor, width: box.width, height: box.height};
    }""")
    assert state["engine"] == "undefined" and state["scripts"] == [], state
    assert state["uses"] > 500 and state["lost"] == [], state["lost"][:5]
    assert state["inked"] > 500 and state["blank"] == [], state["blank"][:5]
    assert state["fill"] == state["text"], state
    luminance = sum(int(c) for c in state["fill"][4:-1].split(",")[:3]) / 3
    assert (luminance > 160) if mode == "dark" else (luminance < 100), state  # light ink on dark, dark on light
    assert state["width"] > 100 and 10 < state["height"] < 60, state  # one line of a display formula
    assert not [url for url in requested if "/_static/mathjax/" in url and not url.endswith(".css")], requested
    assert not [url for url in requested if url.endswith((".woff", ".woff2")) and "rotlib-icons" not in url]
    assert record.problems() == [], "\n".join(record.problems())


@pytest.mark.parametrize("mode", ["light", "dark"])
def test_the_colour_theme_is_set_once_before_the_page_is_drawn(browser_context, site_url, mode):
    """The theme is resolved (light or dark, as the system says) by the first script in the head, so the theme's
    own script later sets the same value: a change of data-theme after the body is parsed restyles every
    element of the page (_ext/lighten.py, THEME_RESOLVED_EARLY)."""
    context, record = browser_context(color_scheme=mode)
    page = context.new_page()
    page.add_init_script("""(() => {
        window.__themes = [];
        new MutationObserver(changes => changes.forEach(c => window.__themes.push(
            [c.oldValue, document.documentElement.getAttribute('data-theme'), !!document.body])))
          .observe(document, {subtree: true, attributes: true, attributeFilter: ['data-theme'], attributeOldValue: true});
        document.addEventListener('DOMContentLoaded', () => { window.__atDomContentLoaded =
            document.documentElement.getAttribute('data-theme'); });
    })()""")
    page.goto(chapter_url(site_url, "gimbal_lock"), wait_until="load")
    changes = page.evaluate("() => window.__themes.filter(([before, after]) => before !== after)")
    assert page.evaluate("() => window.__themes.length") > 0  # the observer saw the theme's scripts set it
    assert page.evaluate("() => document.documentElement.dataset.theme") == mode
    assert page.evaluate("() => window.__atDomContentLoaded") == mode
    assert [change for change in changes if change[2]] == [], changes  # no change once the body exists
    assert record.problems() == [], "\n".join(record.problems())


def test_page_contents_come_before_the_article_yet_stand_on_its_right(browser_context, site_url):
    """The page's table of contents is drawn with the first screen (it comes before the article in the HTML,
    _ext/lighten.py page_toc_first), and still stands in the right-hand column, level with the article."""
    context, record = browser_context(viewport={"width": 1280, "height": 800})
    page = open_page(context, chapter_url(site_url, "quaternions"))
    state = page.evaluate("""() => {
        const toc = document.querySelector('#pst-secondary-sidebar'), article = document.querySelector('article');
        const a = article.getBoundingClientRect(), t = toc.getBoundingClientRect();
        return {before: !!(toc.compareDocumentPosition(article) & Node.DOCUMENT_POSITION_FOLLOWING),
                tocLeft: t.left, articleRight: a.right, tocTop: t.top, articleTop: a.top,
                links: [...toc.querySelectorAll('nav a')].map(l => l.getAttribute('href'))};
    }""")
    assert state["before"], state
    assert state["tocLeft"] >= state["articleRight"] - 1 and abs(state["tocTop"] - state["articleTop"]) < 80, state
    assert "#hamilton-s-rules" in state["links"] and "#exercises" in state["links"], state
    assert record.problems() == [], "\n".join(record.problems())


@pytest.mark.parametrize("screen", ["phone", "desktop"], ids=["375px", "1280px"])
def test_the_text_does_not_move_while_the_page_loads(page_survey, screen):
    """Nothing in the article moves once the page is parsed (Chromium's layout-shift entries, every chapter): no
    script or late resource pushes the text. The code switch, inserted at DOMContentLoaded, pushed it down by
    its height a second after the first paint (a shift of 0.07-0.09 of the screen on a phone) and made
    Chromium restyle the whole article; it is now in the page from the start. A table drawn before all its
    rows were parsed may widen a column (0.0014 of the screen, in a run on a loaded machine), and a header
    button parsed after the first paint may nudge its neighbours (0.003-0.006): those stay under 0.025 in
    total. The table's own widening while its rows are still being parsed (only table cells move, before the
    page is parsed) is the browser's progressive rendering, and on a slow machine it paints a long table more
    often: a clean-clone run at load 10 saw 0.074 in Conventions. It is not counted in that total."""
    moved, problems = {}, {}
    for stem in STEMS:
        seen = page_survey(f"chapters/{stem}.html", screen)  # measured once late scripts have run
        found = moved_text(seen["layout_shifts"])
        if found:
            moved[stem] = found
        if seen["problems"]:
            problems[stem] = seen["problems"]
    assert moved == {}, moved
    assert problems == {}, problems
