"""The built site as a reader with a keyboard, a screen reader or a phone meets it (Debian's Chromium, offline).

- axe-core (pinned in package-lock.json, installed by `make node-deps`) finds no WCAG 2.1 A/AA violation on
  any page, in light and in dark mode, after all math is typeset;
- keyboard: a skip link first, formulas are not Tab stops, the theme's buttons keep the focus, the
  book-wide code switch is a real toggle button that remembers its state;
- screen readers: every formula has a text form before and after typesetting, "New variant" is announced;
- no display equation or code block is clipped or wider than the page at 375 px and 1280 px;
- exercises: answer data loads only at the first Check, a verdict is cleared when the answer changes,
  yes/no questions take yes/no/true/false/1/0; the search index loads only on the search page.
"""
from __future__ import annotations

from pathlib import Path

import pytest

from conftest import ROOT, chapter_stems, open_page, wait_for_math, wait_until
from page_survey import DESKTOP, PHONE, assert_axe_clean

pytestmark = [pytest.mark.book, pytest.mark.browser]

STEMS = chapter_stems()


def site_pages(site: Path) -> list[str]:
    """Every reader-facing HTML page of the site (relative URLs), chapters first."""
    pages = [f"chapters/{stem}.html" for stem in STEMS]
    pages += sorted(p.name for p in site.glob("*.html") if p.name != "index.html")
    return pages


@pytest.mark.parametrize("mode", ["light", "dark"])
def test_axe_finds_no_wcag_violation_on_any_page(page_survey, built_book, mode):
    seen = {name: page_survey(name, "desktop" if mode == "light" else "desktop-dark")
            for name in site_pages(built_book.site)}
    for name, result in seen.items():
        assert result["status"] == 200, (name, result["status"])
        assert result["theme"] == mode, name
    assert_axe_clean(seen, "axe")


def test_start_page_has_language_title_and_link(built_book):
    text = (built_book.site / "index.html").read_text(encoding="utf-8")
    assert '<html lang="en">' in text and "<title>" in text and f'href="chapters/{STEMS[0]}.html"' in text


def test_unrendered_theme_templates_are_not_published(built_book):
    for name in ("webpack-macros.html", "sbt-webpack-macros.html"):
        assert not (built_book.site / "_static" / name).exists(), name
    for page in built_book.site.rglob("*.html"):
        assert "{{ pathto(" not in page.read_text(encoding="utf-8"), page


# ---------------------------------------------------------------------------------------------------------
# Keyboard


def tab_until(page, selector: str, limit: int = 400) -> tuple[int, list[str]]:
    """Press Tab until the focus is on ``selector``: (presses, descriptions of what took the focus)."""
    seen = []
    for presses in range(1, limit + 1):
        page.keyboard.press("Tab")
        state = page.evaluate("""(selector) => {
            const e = document.activeElement;
            return {hit: !!(e && e.matches(selector)), math: !!(e && e.closest('mjx-container, .math')),
                    what: e ? e.tagName.toLowerCase() + (e.className && typeof e.className === 'string'
                                                           ? '.' + e.className.split(' ')[0] : '') : 'none'};
        }""", selector)
        seen.append(("MATH " if state["math"] else "") + state["what"])
        if state["hit"]:
            return presses, seen
    pytest.fail(f"{selector} not reached in {limit} Tabs: {seen[:40]}")


def test_formulas_are_not_tab_stops(browser_context, site_url):
    """Gimbal lock: the first answer box is reached without stopping on any formula (it took 191 Tabs, 122 of
    them on formulas, when every formula was a Tab stop)."""
    context, record = browser_context(viewport=DESKTOP)
    page = open_page(context, f"{site_url}/chapters/gimbal_lock.html")
    assert page.evaluate("() => document.querySelectorAll('mjx-container').length") > 50
    presses, seen = tab_until(page, "input.rotlib-answer")
    on_math = [s for s in seen if s.startswith("MATH")]
    assert on_math == [], f"formulas took the focus: {on_math[:5]}"
    # every stop is a control or a block that scrolls (links, buttons, toggles, a wide code block, the
    # explorable's figure and its sliders): how many there are depends on the sidebar and on whether the
    # explorable has loaded yet, not on the formulas
    controls = ("a", "button", "summary", "input", "select", "textarea", "pre", "div.rotlib-scroll", "svg")
    odd = [stop for stop in seen if stop.split(".")[0] not in controls and stop not in controls]
    assert odd == [], f"{presses} Tabs to the first answer box; not controls: {odd}"
    assert record.problems() == [], record.problems()


def test_skip_link_is_first_and_moves_to_the_content(browser_context, site_url):
    context, _ = browser_context(viewport=DESKTOP)
    page = open_page(context, f"{site_url}/chapters/{STEMS[1]}.html")
    page.keyboard.press("Tab")
    first = page.evaluate("() => ({text: document.activeElement.textContent.trim(),"
                          " href: document.activeElement.getAttribute('href'),"
                          " visible: document.activeElement.getBoundingClientRect().height > 0})")
    assert first["text"] == "Skip to main content" and first["visible"], first
    target = first["href"].lstrip("#")
    page.keyboard.press("Enter")
    page.keyboard.press("Tab")
    inside = page.evaluate("(id) => !!document.activeElement.closest('#' + id)", target)
    assert inside, "after the skip link, Tab does not continue inside the main content"


BUTTON_EFFECT = """() => document.documentElement.dataset.mode + ' ' +
    document.querySelector('#pst-primary-sidebar').getBoundingClientRect().right"""


@pytest.mark.parametrize("selector", [".theme-switch-button", "button.search-button-field", ".bd-header-article .primary-toggle"])
def test_theme_buttons_keep_the_focus(browser_context, site_url, selector):
    context, record = browser_context(viewport=DESKTOP)
    page = open_page(context, f"{site_url}/chapters/{STEMS[1]}.html")
    button = page.locator(selector).locator("visible=true").first
    button.focus()
    before = page.evaluate(BUTTON_EFFECT)
    page.keyboard.press("Enter")
    if selector == "button.search-button-field":  # the search dialog opens and takes the focus
        wait_until(page, "() => !!document.activeElement.closest('dialog[open]')", "the search dialog to take the focus")
        page.keyboard.press("Escape")
        wait_until(page, "() => !document.querySelector('dialog[open]')", "the search dialog to close on Escape")
    else:  # the theme switch changes the colour mode; the article header's button folds the navigation
        wait_until(page, f"(before) => ({BUTTON_EFFECT})() !== before", f"{selector} to do what it does", arg=before)
    focused = page.evaluate("(el) => document.activeElement === el", button.element_handle())
    assert focused, f"{selector}: focus went to {page.evaluate('() => document.activeElement.tagName')}"
    if selector != "button.search-button-field":
        # The theme's own handler blurs the button; the focus must be back before the press's task ends,
        # not only later (a busy machine ran the question above first, and found <body>).
        same_task = page.evaluate("(el) => { el.click(); return document.activeElement.tagName + ' ' + "
                                  "(document.activeElement === el) }", button.element_handle())
        assert same_task.endswith(" true"), f"{selector}: right after the press the focus is on {same_task}"
    assert record.problems() == [], record.problems()


@pytest.mark.parametrize("viewport, kind", [(PHONE, "primary"), (PHONE, "secondary"),
                                            ({"width": 900, "height": 800}, "secondary")])
def test_the_shown_sidebar_buttons_open_their_sidebar_and_give_the_focus_back(browser_context, site_url,
                                                                              viewport, kind):
    """On a phone or a tablet the site navigation and the page's contents are behind the article header's
    buttons. (Both themes bind only the first such button in the page, the hidden top-bar one: the shown
    button did nothing.)"""
    context, record = browser_context(viewport=viewport)
    page = open_page(context, f"{site_url}/chapters/quaternions.html")
    button = page.locator(f".bd-header-article .{kind}-toggle").locator("visible=true")
    assert button.count() == 1
    button.focus()
    page.keyboard.press("Enter")
    wait_until(page, "() => !!document.querySelector('dialog[open]')", f"the {kind} sidebar's dialog to open")
    shown = page.evaluate("""() => { const d = document.querySelector('dialog[open]');
        return d ? {links: [...d.querySelectorAll('a')].filter(a => a.getClientRects().length).map(a => a.getAttribute('href')),
                    focusInside: d.contains(document.activeElement)} : null }""")
    assert shown is not None, f"the {kind} sidebar's button opened nothing"
    assert shown["focusInside"]
    if kind == "primary":  # the site navigation: every other chapter (this one is its current entry)
        assert {f"{stem}.html" for stem in STEMS if stem != "quaternions"} <= {h.split("#")[0] for h in shown["links"]}
    else:  # the page's contents: its sections
        sections = page.evaluate("() => [...document.querySelectorAll('article section[id]')].map(s => '#' + s.id)")
        assert set(shown["links"]) and set(shown["links"]) <= set(sections)
    page.keyboard.press("Escape")
    wait_until(page, "(el) => !document.querySelector('dialog[open]') && document.activeElement === el",
               f"the {kind} sidebar to close on Escape and give the focus back to its button",
               arg=button.element_handle())
    assert record.problems() == [], record.problems()


def test_the_navigation_button_folds_the_sidebar_away_on_a_wide_screen(browser_context, site_url):
    context, record = browser_context(viewport=DESKTOP)
    page = open_page(context, f"{site_url}/chapters/quaternions.html")
    button = page.locator(".bd-header-article .primary-toggle").locator("visible=true")
    sidebar = page.locator("#pst-primary-sidebar")
    width = page.evaluate("() => document.querySelector('article').getBoundingClientRect().width")
    assert sidebar.is_visible()
    button.click()
    wait_until(page, """() => { const r = document.querySelector('#pst-primary-sidebar').getBoundingClientRect();
                               return !(r.right > 0 && r.width > 0) }""", "the navigation to fold out of view")
    wait_until(page, "(width) => document.querySelector('article').getBoundingClientRect().width > width",
               "the article to widen into the navigation's place", arg=width)
    button.click()
    wait_until(page, "() => document.querySelector('#pst-primary-sidebar').getBoundingClientRect().right > 0",
               "the navigation to unfold")
    sidebar.wait_for(state="visible")
    assert sidebar.is_visible()
    assert record.problems() == [], record.problems()


def code_switch_page() -> str:
    for stem in STEMS:
        if "hide-input" in (ROOT / "chapters" / f"{stem}.md").read_text(encoding="utf-8"):
            return stem
    pytest.skip("no chapter tags a cell hide-input")


def test_code_switch_shows_and_hides_all_code_and_remembers(browser_context, site_url):
    stem = code_switch_page()
    context, record = browser_context(viewport=DESKTOP)
    page = open_page(context, f"{site_url}/chapters/{stem}.html")
    switch = page.locator("button.rotlib-code-switch")
    assert switch.count() == 1
    assert switch.get_attribute("type") == "button" and switch.get_attribute("aria-pressed") == "false"
    name = switch.evaluate("b => b.textContent.trim()")
    assert name == "Show all code" and switch.get_attribute("aria-label") is None  # name = visible text

    def states():
        return page.evaluate("() => [...document.querySelectorAll('.tag_hide-input > details')].map(d => d.open)")

    assert states() and not any(states()), "collapsed cells start closed"
    switch.focus()
    page.keyboard.press("Enter")
    assert all(states()) and switch.get_attribute("aria-pressed") == "true"
    assert page.evaluate("(el) => document.activeElement === el", switch.element_handle()), "focus kept"
    # remembered on the next page load, and on another page with collapsed code
    page.reload(wait_until="load")
    assert all(states()) and page.locator("button.rotlib-code-switch").get_attribute("aria-pressed") == "true"
    page.locator("button.rotlib-code-switch").click()
    assert not any(states())
    page.reload(wait_until="load")
    assert not any(states()) and page.locator("button.rotlib-code-switch").get_attribute("aria-pressed") == "false"
    assert record.problems() == [], record.problems()


def test_the_code_switch_is_drawn_with_the_page_and_hidden_without_javascript(browser_context, site_url):
    """The switch is in the HTML (with JavaScript off, no script can have put it there; a script inserting it
    moved the text down after the first paint), and a reader without JavaScript, for whom it would do nothing,
    does not see it."""
    stem = code_switch_page()
    context_off, _ = browser_context(viewport=DESKTOP, java_script_enabled=False)
    page_off = context_off.new_page()
    page_off.goto(f"{site_url}/chapters/{stem}.html", wait_until="load")
    assert page_off.locator("button.rotlib-code-switch").count() == 1
    assert not page_off.locator("button.rotlib-code-switch").is_visible()
    assert page_off.locator(".tag_hide-input > details summary").first.is_visible()  # each cell still opens


def test_show_code_toggles_are_named_by_their_text(browser_context, site_url):
    stem = code_switch_page()
    context, _ = browser_context(viewport=DESKTOP)
    page = open_page(context, f"{site_url}/chapters/{stem}.html")
    summaries = page.evaluate("() => [...document.querySelectorAll('.tag_hide-input > details > summary')]"
                              ".map(s => ({label: s.getAttribute('aria-label'), text: s.innerText.trim()}))")
    assert summaries
    for summary in summaries:
        assert summary["label"] is None and summary["text"] == "Show code cell source", summary


# ---------------------------------------------------------------------------------------------------------
# Screen readers


def test_every_formula_has_a_text_form_before_and_after_typesetting(browser_context, site_url):
    context, _ = browser_context(viewport=DESKTOP)
    page = context.new_page()
    page.goto(f"{site_url}/chapters/rotation_matrices.html", wait_until="domcontentloaded")
    # Before MathJax reaches a formula its TeX source is the text; after, the MathML copy for assistive
    # technology carries it. Sampled at once (math far below the first screen is not typeset yet):
    empty_early = page.evaluate("""() => [...document.querySelectorAll('.math')].filter(e => {
        const mml = e.querySelector('mjx-assistive-mml');
        const text = mml ? mml.textContent : (e.querySelector('mjx-container') ? '' : e.textContent);
        return !text.trim();
    }).length""")
    assert empty_early == 0
    wait_for_math(page)
    empty = page.evaluate("""() => [...document.querySelectorAll('mjx-container')]
        .filter(c => !(c.querySelector('mjx-assistive-mml math') || {textContent: ''}).textContent.trim()).length""")
    assert empty == 0
    assert page.evaluate("() => document.querySelectorAll('mjx-container').length") > 100


@pytest.mark.parametrize("stem", ["quaternions", "averaging"])
def test_the_accessibility_tree_holds_every_shown_formula_as_mathml(browser_context, site_url, stem):
    """What a screen reader gets is the browser's accessibility tree, not the DOM: every formula the page shows
    must be a MathML node there, with each identifier of its MathML copy. (Hiding the copies from layout with
    content-visibility or display: contents empties the tree of mathematics while the DOM looks the same.)"""
    context, _ = browser_context(viewport=DESKTOP)
    page = open_page(context, f"{site_url}/chapters/{stem}.html")
    shown = page.evaluate("""() => {
        const shown = [...document.querySelectorAll('mjx-assistive-mml math')].filter(m => m.checkVisibility());
        return {math: shown.length, identifiers: shown.reduce((n, m) => n + m.querySelectorAll('mi').length, 0)};
    }""")
    session = context.new_cdp_session(page)
    roles: dict[str, int] = {}
    for node in session.send("Accessibility.getFullAXTree")["nodes"]:
        if not node.get("ignored"):
            role = node.get("role", {}).get("value")
            roles[role] = roles.get(role, 0) + 1
    assert shown["math"] > 100 and shown["identifiers"] > shown["math"]
    assert (roles.get("MathMLMath", 0), roles.get("MathMLIdentifier", 0)) == (shown["math"], shown["identifiers"])


def test_figures_have_real_alt_texts(page_survey):
    weak = []
    for stem in STEMS:
        for image in page_survey(f"chapters/{stem}.html", "desktop")["alt_texts"]:
            alt = image["alt"].strip()
            if len(alt.split()) < 4 or alt.lower() in ("png", "image", "figure", "<figure>") or alt.endswith(".png"):
                weak.append((stem, alt))
    assert weak == [], weak


# ---------------------------------------------------------------------------------------------------------
# Nothing clipped, nothing wider than the page

@pytest.mark.parametrize("screen", ["phone", "desktop"], ids=["375px", "1280px"])
def test_no_equation_or_code_block_is_clipped(page_survey, built_book, screen):
    failures, problems = {}, {}
    for name in site_pages(built_book.site):
        seen = page_survey(name, screen)
        if seen["clipping"]:
            failures[name] = seen["clipping"][:6]
        if seen["problems"]:
            problems[name] = seen["problems"]
    assert failures == {}, failures
    assert problems == {}, problems


def test_a_wide_equation_gets_a_scroll_cue_and_a_keyboard_stop(browser_context, site_url, page_survey):
    """The clipping test must not pass vacuously: at 375 px some real equation is wider than its box; it is a
    Tab stop, its right edge fades (more to the right), and scrolled to the end the cue moves to the left."""
    context, _ = browser_context(viewport=PHONE, is_mobile=True)
    # (the chapters where the phone survey found a display wider than its box, so that one load is enough)
    wide = [stem for stem in STEMS if page_survey(f"chapters/{stem}.html", "phone")["wide_equations"]["boxes"]]
    for stem in wide:
        page = open_page(context, f"{site_url}/chapters/{stem}.html")
        state = page.evaluate("""async () => {
            const box = [...document.querySelectorAll('mjx-container[display="true"]')]
                .find(e => e.getClientRects().length && e.scrollWidth > e.clientWidth + 1);
            if (!box) return null;
            const before = {more: box.dataset.more, tab: box.tabIndex};
            box.scrollLeft = box.scrollWidth;
            await new Promise(r => setTimeout(r, 100));
            return {...before, after: box.dataset.more};
        }""")
        page.close()
        if state:
            assert state == {"more": "right", "tab": 0, "after": "left"}, (stem, state)
            return
    pytest.fail("no display equation is wider than a phone's column: the clipping test checks nothing")


# ---------------------------------------------------------------------------------------------------------
# Exercises and search


def exercise_page(context, site_url: str):
    page = open_page(context, f"{site_url}/chapters/gimbal_lock.html")
    return page


def test_answer_data_loads_at_the_first_check_only(browser_context, site_url):
    context, record = browser_context(viewport=DESKTOP)
    requests = []
    context.on("request", lambda r: requests.append(r.url))
    page = exercise_page(context, site_url)
    html = page.content()
    assert '"reference"' not in html, "the page itself carries reference answers"
    assert not [u for u in requests if "rotlib-answers" in u]
    box = page.locator("#exercise-gl-detect")
    box.locator(".rotlib-answer").fill("1")
    box.locator(".rotlib-check").click()
    page.wait_for_function("() => document.querySelector('#exercise-gl-detect .rotlib-feedback').textContent")
    assert len([u for u in requests if "rotlib-answers" in u]) == 1
    assert record.problems() == [], record.problems()


def test_verdict_is_cleared_when_the_answer_changes(browser_context, site_url):
    context, _ = browser_context(viewport=DESKTOP)
    page = exercise_page(context, site_url)
    box = page.locator("#exercise-gl-detect")
    feedback = box.locator(".rotlib-feedback")
    box.locator(".rotlib-answer").fill("0.3")
    box.locator(".rotlib-check").click()
    page.wait_for_function("(el) => el.textContent.length > 0", arg=feedback.element_handle())
    assert "rotlib-incorrect" in feedback.get_attribute("class")
    box.locator(".rotlib-answer").press("End")
    box.locator(".rotlib-answer").type("1")
    assert feedback.text_content() == "" and "rotlib-incorrect" not in feedback.get_attribute("class")


YES_NO = [("yes", ""), ("TRUE", "'true' was read as yes"), ("1", "1 was read as yes"), ("no", ""),
          ("false", "'false' was read as no"), ("0", "0 was read as no")]
YES_NO_VERDICTS: dict[str, dict] = {}  # typed -> the verdict's classes and text, for this worker's tests


def yes_no_verdicts(browser_context, site_url: str) -> dict[str, dict]:
    """Every YES_NO answer typed into the yes/no box in turn, on one load (each differs from the one before, so
    typing it clears the last verdict), and the verdict it got."""
    if not YES_NO_VERDICTS:
        context, _ = browser_context(viewport=DESKTOP)
        page = exercise_page(context, site_url)
        box = page.locator("#exercise-gl-locked")
        feedback = box.locator(".rotlib-feedback")
        for typed, _ in YES_NO:
            box.locator(".rotlib-answer").fill(typed)
            assert feedback.text_content() == "", "the last verdict stayed after the answer changed"
            box.locator(".rotlib-check").click()
            page.wait_for_function("(el) => el.textContent.length > 0", arg=feedback.element_handle())
            YES_NO_VERDICTS[typed] = {"classes": feedback.get_attribute("class"), "text": feedback.text_content()}
    return YES_NO_VERDICTS


@pytest.mark.parametrize("typed,note", YES_NO)
def test_yes_no_question_takes_words_and_numbers(browser_context, site_url, typed, note):
    from rotlib import exercises as bank

    verdict = yes_no_verdicts(browser_context, site_url)[typed]
    reference = bank.solution("gl-locked", 0)
    says_yes = typed.lower() in ("yes", "true", "1")
    assert ("rotlib-correct" in verdict["classes"]) == (says_yes == (reference == 1))
    assert note in verdict["text"]
    assert bank.check("gl-locked", typed, seed=0).correct == (says_yes == (reference == 1))


def test_new_variant_is_announced(browser_context, site_url):
    context, _ = browser_context(viewport=DESKTOP)
    page = exercise_page(context, site_url)
    box = page.locator("#exercise-gl-detect")
    status = box.locator(".rotlib-variant-status")
    assert status.get_attribute("aria-live") == "polite" and status.text_content() == ""
    box.locator(".rotlib-new-variant").click()
    text = status.text_content()
    assert text.startswith("New variant (2 of ") and "gimbal reports the orientation" in text, text
    assert "\\(" not in text and "mjx" not in text


def test_no_opening_bracket_alone_at_a_line_end_on_a_phone(page_survey):
    failures = {}
    for stem in STEMS:
        found = page_survey(f"chapters/{stem}.html", "phone")["brackets"]
        if found:
            failures[stem] = found[:5]
    assert failures == {}, failures


def test_search_index_only_on_the_search_page_and_snippets_without_tex(browser_context, site_url):
    context, record = browser_context(viewport=DESKTOP)
    requests = []
    context.on("request", lambda r: requests.append(r.url))
    page = open_page(context, f"{site_url}/chapters/{STEMS[2]}.html")
    assert not [u for u in requests if "searchindex" in u or "searchtools" in u]
    boxes = page.evaluate("() => [...document.querySelectorAll('.search-button-field, form.bd-search input')]"
                          ".filter(e => e.getClientRects().length && getComputedStyle(e).visibility !== 'hidden').length")
    assert boxes == 1, f"{boxes} search boxes on a desktop page"
    page.close()
    search = context.new_page()
    search.goto(f"{site_url}/search.html?q=rotation", wait_until="load")
    search.wait_for_function("() => document.querySelectorAll('#search-results p.context').length > 0", timeout=20000)
    snippets = search.evaluate("() => [...document.querySelectorAll('#search-results p.context')].map(p => p.textContent)")
    assert [s for s in snippets if "\\(" in s or "\\[" in s or "\\begin" in s or "\\mathbf" in s] == []
    assert [u for u in requests if "searchindex" in u]
    assert record.problems() == [], record.problems()
