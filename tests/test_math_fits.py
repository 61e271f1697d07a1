"""The mathematics fits the column, at a phone's width (375 px) and a desktop's (1280 px): every inline and
display formula of every chapter (every exercise variant shown, every solution and <details> open) and every
Reference page, measured in Debian's Chromium by tools/measure_math.py.

- no inline formula is cut off (any part of it outside its text block, a clipping box or the viewport);
- at 375 px at most 5 % of the chapters' display formulas scroll sideways, at 1280 px none of any page does;
  one that still scrolls is a Tab stop with its cue, one that fits is not;
- no page scrolls sideways;
- no formula is shrunk below 0.85 of the text's size to fit;
- a punctuation mark right after an inline formula stands right after the formula's last piece;
- every explorable is measured mounted, and no formula in its captions, legends, labels, read-outs or aria-live
  sentence is cut off, lies beyond the column (unless in a box that scrolls, with its cue) or is drawn below
  0.85 of the running text's size.
And the Reference part typesets its docstrings' math as math and their prose as prose: no formula holds a
visible `$` or a run of words.
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import measure_math  # noqa: E402

pytestmark = [pytest.mark.book, pytest.mark.browser]

HEIGHT = measure_math.HEIGHT
# (13 of 330 scroll: an equation number wraps above a formula it would crowd, an exercise keeps 0.5rem padding)
MAX_SCROLLING_SHARE = 0.05
EXPLORABLE_DIRECTIVE = re.compile(r"^```\{explorable\}\s+(\w+)", re.M)


# The widths measured and the page survey's screen of each (tests/page_survey.py: a phone with touch, a desktop)
SCREENS = {375: "phone", 1280: "desktop"}
assert tuple(SCREENS) == measure_math.WIDTHS


@pytest.fixture(scope="module")
def measured(built_book, page_survey):
    """{width: {page: measurements}} for every chapter and Reference page, at 375 and 1280 px."""
    pages = measure_math.site_pages(built_book.site)
    assert any(p.startswith("chapters/") for p in pages) and any(p.startswith("reference/") for p in pages), pages
    out = {}
    for width, screen in SCREENS.items():
        out[width] = {}
        for name in pages:
            seen = page_survey(name, screen)
            assert seen["status"] == 200, (name, seen["status"])
            # (offline, every file there; the pages' script errors are test_reader_site.py's)
            assert [p for p in seen["problems"] if not p.startswith(("console error", "page error"))] == [], \
                (name, seen["problems"])
            out[width][name] = seen["math_fit"]
    return out


def formulas(results: dict, kind: str):
    return [(name, formula) for name, result in results.items() for formula in result[kind]]


@pytest.mark.parametrize("width", measure_math.WIDTHS)
def test_no_inline_formula_is_cut_off(measured, width):
    inline = formulas(measured[width], "inline")
    assert len(inline) > 1000, f"only {len(inline)} inline formulas measured"
    clipped = sorted(((f["hidden"], name, f["where"], f["tex"]) for name, f in inline if f["clipped"]), reverse=True)
    assert clipped == [], (f"{len(clipped)} inline formula(s) cut off at {width} px (px hidden, page, where, "
                           "formula):\n" + "\n".join(map(str, clipped[:25])))


@pytest.mark.parametrize("width", measure_math.WIDTHS)
def test_a_punctuation_mark_after_an_inline_formula_stands_right_after_it(measured, width):
    """A comma or full stop right after an inline formula stands right after the formula's last piece, on its
    line: on a phone Chromium put it alone at the start of the next line after about one formula in twenty that
    MathJax breaks (_ext/lighten.py keeps the mark with the formula), and while the theme laid out an inline
    formula as one inline-flex box, a broken formula's mark stood at the end of its first line (issue 21)."""
    followed = [(name, f) for name, f in formulas(measured[width], "inline") if "punctuation" in f]
    assert len(followed) > 500, f"only {len(followed)} inline formulas with a punctuation mark after them measured"
    apart = [(name, f["where"], f["punctuation"], f["tex"][:60]) for name, f in followed if f["punctuationApart"]]
    assert apart == [], (f"{len(apart)} punctuation mark(s) after an inline formula stand apart from it at {width} "
                         "px (page, where, mark, formula):\n" + "\n".join(map(str, apart[:25])))


@pytest.mark.parametrize("width", measure_math.WIDTHS)
def test_every_formula_is_drawn(measured, width):
    """A display formula shows exactly one of its drawings (the one broken for the column, tools/render_math.js),
    an inline formula every piece. Until the stylesheet's base rule stopped outweighing the container queries,
    a display formula with a phone drawing showed neither at 375 px: drawn as nothing, and never "cut off"."""
    display = formulas(measured[width], "display")
    inline = formulas(measured[width], "inline")
    assert len(display) > 200 and sum(f["drawings"] > 1 for _, f in display) > 100, "too few display formulas"
    undrawn = [(name, f["where"], f["drawn"], f["drawings"], f["tex"][:60]) for name, f in display if f["drawn"] != 1]
    assert undrawn == [], (f"{len(undrawn)} display formula(s) at {width} px not drawn once (page, where, drawn, "
                           "drawings, formula):\n" + "\n".join(map(str, undrawn[:25])))
    missing = [(name, f["where"], f["drawn"], f["drawings"], f["tex"][:60]) for name, f in inline
               if f["drawings"] == 0 or f["drawn"] != f["drawings"]]
    assert missing == [], (f"{len(missing)} inline formula(s) at {width} px with pieces not drawn (page, where, drawn, "
                           "pieces, formula):\n" + "\n".join(map(str, missing[:25])))


def test_few_display_formulas_scroll_on_a_phone_and_none_on_a_desktop(measured):
    chapters = {name: result for name, result in measured[375].items() if name.startswith("chapters/")}
    display = formulas(chapters, "display")
    assert len(display) > 200, f"only {len(display)} display formulas measured in the chapters"
    scrolling = [(name, f["where"], f["hidden"], f["tex"][:70]) for name, f in display if f["scrolls"]]
    share = len(scrolling) / len(display)
    assert share <= MAX_SCROLLING_SHARE, (f"{len(scrolling)} of {len(display)} display formulas ({share:.0%}) scroll "
                                          "sideways at 375 px:\n" + "\n".join(map(str, scrolling[:40])))
    wide = [(name, f["where"], f["hidden"], f["tex"][:70]) for name, f in formulas(measured[1280], "display")
            if f["scrolls"]]
    assert wide == [], "display formulas that scroll sideways at 1280 px:\n" + "\n".join(map(str, wide))


@pytest.mark.parametrize("width", measure_math.WIDTHS)
def test_a_display_is_a_tab_stop_with_its_cue_only_while_it_scrolls(measured, width):
    wrong = [(name, f["where"], f["scrolls"], f["tabindex"], f["more"], f["tex"][:50])
             for name, f in formulas(measured[width], "display")
             if (f["tabindex"] == "0") != f["scrolls"] or (f["more"] is not None) != f["scrolls"]]
    assert wrong == [], "(page, where, scrolls, tabindex, cue, formula):\n" + "\n".join(map(str, wrong[:20]))
    inline_stops = [(name, f["tex"][:50]) for name, f in formulas(measured[width], "inline") if f["tabindex"]]
    assert inline_stops == []


@pytest.mark.parametrize("width", measure_math.WIDTHS)
def test_no_page_scrolls_sideways(measured, width):
    wide = {name: result["pageScroll"] for name, result in measured[width].items() if result["pageScroll"] > 1}
    assert wide == {}, f"pages wider than the {width} px viewport (px too wide): {wide}"


@pytest.mark.parametrize("width", measure_math.WIDTHS)
def test_no_formula_is_shrunk_to_fit(measured, width):
    shrunk = [(name, round(f["size"], 3), f["where"], f["tex"][:60])
              for name, f in formulas(measured[width], "inline") + formulas(measured[width], "display")
              if f["size"] < measure_math.SHRINK_LIMIT]
    assert shrunk == [], f"formulas drawn below {measure_math.SHRINK_LIMIT} of the text's size:\n" + \
        "\n".join(map(str, shrunk[:20]))


# Prose typeset as math: its words become runs of single italic letters (a MathML <mi> per letter, nothing
# between them); a formula's own products run to a few letters at most (abc, q_k q_k^T), its words are \text{}.
LETTER_RUN = re.compile(r"(?:<mi>[A-Za-z]</mi>\s*){8,}")
CODE_OR_MATH = re.compile(r"<(script|style|pre|code|mjx-container)\b.*?</\1>", re.S)


def test_reference_pages_typeset_math_as_math_and_prose_as_prose(built_book):
    pages = sorted((built_book.site / "reference").rglob("*.html"))
    assert len(pages) >= 10, pages
    problems = []
    for page in pages:
        html = page.read_text(encoding="utf-8")
        for mathml in re.findall(r"<mjx-assistive-mml[^>]*>(.*?)</mjx-assistive-mml>", html, re.S):
            spoken = re.sub(r"<[^>]+>", "", mathml)
            if "$" in spoken:
                problems.append((page.name, "a $ inside a formula", spoken[:80]))
            for run in LETTER_RUN.findall(mathml):
                problems.append((page.name, "prose as math", re.sub(r"<[^>]+>|\s", "", run)))
        text = re.sub(r"<[^>]+>", "", CODE_OR_MATH.sub("", html))
        if "$" in text:
            at = text.index("$")
            problems.append((page.name, "a visible $", text[max(0, at - 40):at + 40]))
    assert problems == [], "\n".join(map(str, problems[:20]))


def explorables_in_sources(pages) -> dict[str, list[str]]:
    """{page: [explorable names]} as the chapters' sources place them (```{explorable} NAME)."""
    found = {}
    for name in pages:
        source = ROOT / (name.removesuffix(".html") + ".md")
        if name.startswith("chapters/") and source.is_file():
            found[name] = EXPLORABLE_DIRECTIVE.findall(source.read_text(encoding="utf-8"))
    return {name: names for name, names in found.items() if names}


@pytest.mark.parametrize("width", measure_math.WIDTHS)
def test_every_explorable_is_measured_mounted(measured, width):
    """The explorables load when they near the screen (explorables/loader.js): the measurement starts every one
    of them, far down the page too, and waits for it, so that their formulas are measured as a reader sees them."""
    expected = explorables_in_sources(measured[width])
    assert sum(map(len, expected.values())) >= 10, expected
    seen = {name: [e["name"] for e in result["explorables"]] for name, result in measured[width].items()
            if result["explorables"]}
    assert seen == expected
    unmounted = [(name, e["id"], "failed" if e["failed"] else "not mounted")
                 for name, result in measured[width].items() for e in result["explorables"] if not e["ready"]]
    assert unmounted == [], f"explorables not mounted when measured at {width} px: {unmounted}"
    without = [name for name in expected if not measured[width][name]["captions"]]
    assert without == [], f"pages whose explorable showed no formula to measure at {width} px: {without}"


@pytest.mark.parametrize("width", measure_math.WIDTHS)
def test_every_formula_of_an_explorable_fits(measured, width):
    """Issue 21, point 3: the formulas an explorable writes into its captions, legends, labels, read-outs and
    aria-live sentence (Unicode text, "R = I + sin θ [n]× + (1 − cos θ)[n]×²") are wholly visible, none runs
    past the explorable's column unless it lies in a box that scrolls with its cue, and none is drawn below
    0.85 of the running text's size."""
    captions = formulas(measured[width], "captions")
    assert len(captions) > 100, f"only {len(captions)} formulas measured in the explorables"
    assert any("=" in f["tex"] for _, f in captions) and any(re.search("[α-ω]", f["tex"]) for _, f in captions)
    clipped = sorted(((f["hidden"], name, f["where"], f["tex"]) for name, f in captions if f["clipped"]),
                     reverse=True)
    uncued = [(name, f["where"], f["tex"]) for name, f in captions if f["scrolls"] and not f["cue"]]
    shrunk = sorted((f["size"], name, f["where"], f["tex"][:60]) for name, f in captions
                    if f["size"] < measure_math.SHRINK_LIMIT)
    assert (clipped, uncued, shrunk) == ([], [], []), (
        f"at {width} px, explorables' formulas cut off (px hidden, page, where, formula):\n"
        + "\n".join(map(str, clipped[:15])) + "\nin a box that scrolls without a cue:\n"
        + "\n".join(map(str, uncued[:15])) + f"\ndrawn below {measure_math.SHRINK_LIMIT} of the text's size:\n"
        + "\n".join(map(str, shrunk[:15])))
