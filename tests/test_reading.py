"""Math first, code on demand: the one code-visibility rule of docs GUIDE, checked for every chapter.

* Setup/import cells are removed from the page (`remove-cell`): no visible code on a page imports anything.
* Verification cells (asserts, rotlib.verify checks) are collapsed (`hide-input`) or removed: no visible code
  on a page asserts or verifies; the cell's output (the verdict, the sympy result) stays on the page.
* The downloaded notebook keeps every code cell of the chapter, removed and collapsed ones included, in order.

The source-level tests read the chapters' MyST files (fast); the page-level tests read the built site's HTML
(what a reader gets; `book` marker, the site is built once per session).
"""
from __future__ import annotations

import functools
import re
import sys
from dataclasses import dataclass
from pathlib import Path

import jupytext
import nbformat
import pytest
from bs4 import BeautifulSoup

from conftest import ROOT, chapter_stems

sys.path.insert(0, str(ROOT / "tools"))
import build_notebooks  # noqa: E402

IMPORT_LINE = re.compile(r"^\s*(?:import\s+\w|from\s+[\w.]+\s+import\s)", re.M)
VERIFICATION_LINE = re.compile(r"^\s*assert\b|\bverify\.against\(|\.assert_close\(", re.M)
HIDDEN_INPUT_TAGS = {"remove-cell", "remove-input", "hide-input", "hide-cell"}
REMOVED_TAGS = {"remove-cell", "remove-input"}

STEMS = chapter_stems()


def code_cells(stem: str) -> list:
    notebook = jupytext.read(ROOT / "chapters" / f"{stem}.md", fmt="md:myst")
    return [cell for cell in notebook.cells if cell.cell_type == "code"]


def tags(cell) -> set[str]:
    return set(cell.metadata.get("tags", []))


def first_line(source: str, pattern: re.Pattern) -> str:
    match = pattern.search(source)
    return source[source.rfind("\n", 0, match.start()) + 1:source.find("\n", match.start())].strip() if match else ""


# ---------------------------------------------------------------------------------------------------------
# The rule on the chapter sources


def test_the_patterns_recognise_setup_and_verification_code():
    """The two patterns the tests below rely on, on code that must and must not match."""
    assert IMPORT_LINE.search("x = 1\nimport numpy as np\n")
    assert IMPORT_LINE.search("    from rotlib.plot import BLUE, finish\n")
    assert not IMPORT_LINE.search("important = 1\n# we import nothing\nfrom_here = 2\n")
    assert VERIFICATION_LINE.search("y = 2\nassert y == 2\n")
    assert VERIFICATION_LINE.search("print(verify.against(expr, (t,), f).assert_close(1e-12))\n")
    assert not VERIFICATION_LINE.search("asserted = 1\nprint('assert nothing')\n")


@pytest.mark.parametrize("stem", STEMS)
def test_setup_cells_are_removed_from_the_page(stem):
    """A cell that imports is setup (`remove-cell`) or figure/verification code (collapsed), never shown."""
    shown = [first_line(cell.source, IMPORT_LINE) for cell in code_cells(stem)
             if IMPORT_LINE.search(cell.source) and not tags(cell) & HIDDEN_INPUT_TAGS]
    assert shown == [], f"{stem}: code cells that import but are shown on the page: {shown}"
    first = code_cells(stem)[:1]
    if first and IMPORT_LINE.search(first[0].source):
        assert tags(first[0]) & REMOVED_TAGS, f"{stem}: the setup cell is collapsed, not removed (remove-cell)"


@pytest.mark.parametrize("stem", STEMS)
def test_verification_cells_are_collapsed_or_removed(stem):
    shown = [first_line(cell.source, VERIFICATION_LINE) for cell in code_cells(stem)
             if VERIFICATION_LINE.search(cell.source) and not tags(cell) & HIDDEN_INPUT_TAGS]
    assert shown == [], f"{stem}: verification code shown on the page: {shown}"


@pytest.fixture(scope="module")
def notebook_dir(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("reading-notebooks")
    build_notebooks.export_notebooks(out)
    return out


@pytest.mark.parametrize("stem", chapter_stems())
def test_downloaded_notebook_keeps_every_cell(stem, notebook_dir):
    """Every code cell of the chapter, whatever its tags, is in the notebook, in the chapter's order."""
    notebook = nbformat.read(notebook_dir / f"{stem}.ipynb", as_version=4)
    exported = [cell.source for cell in notebook.cells if cell.cell_type == "code"]
    position = 0
    for cell in code_cells(stem):
        assert cell.source in exported[position:], (
            f"{stem}: a code cell (tags {sorted(tags(cell))}) is missing from the notebook or out of order: "
            f"{cell.source[:80]!r}")
        position = exported.index(cell.source, position) + 1
    removed = [cell for cell in code_cells(stem) if tags(cell) & REMOVED_TAGS]
    for cell in removed:
        assert cell.source in exported
    assert all("tags" not in cell.metadata for cell in notebook.cells)  # clean: the tags are page-only


# ---------------------------------------------------------------------------------------------------------
# The rule on the built pages


def visible_code_boxes(html: str | BeautifulSoup) -> list[str]:
    """The text of every code box a reader sees on load: not in a cell output, not in a closed <details>."""
    soup = html if isinstance(html, BeautifulSoup) else BeautifulSoup(html, "html.parser")
    article = soup.select_one("article.bd-article") or soup
    texts = []
    for pre in article.select("div.highlight pre"):
        if pre.find_parent(class_=("cell_output", "output")):
            continue
        if any(not details.has_attr("open") for details in pre.find_parents("details")):
            continue
        if pre.find_parent(attrs={"hidden": True}):
            continue
        texts.append(pre.get_text())
    return texts


def test_visible_code_boxes_skips_collapsed_and_output_code():
    html = """<article class="bd-article">
      <div class="cell"><div class="cell_input"><div class="highlight"><pre>x = 1</pre></div></div>
        <div class="cell_output"><div class="highlight"><pre>import printed</pre></div></div></div>
      <details class="hide above-input"><summary>Show</summary>
        <div class="cell_input"><div class="highlight"><pre>assert x == 1</pre></div></div></details>
      <details open><div class="highlight"><pre>y = 2</pre></div></details>
    </article>"""
    assert visible_code_boxes(html) == ["x = 1", "y = 2"]


@dataclass(frozen=True)
class CollapsedCell:
    output: bool  # it shows an output: text or a figure
    output_collapsed: bool  # that output sits in a <details>


@dataclass(frozen=True)
class BuiltChapter:
    shown_code: tuple[str, ...]  # visible_code_boxes
    collapsed: tuple[CollapsedCell, ...]  # each div.cell.tag_hide-input, in order


@functools.lru_cache(maxsize=None)
def built_chapter(site: Path, stem: str) -> BuiltChapter:
    """What this file's tests read of a built chapter, its HTML parsed once for both (1-1.4 MB of it, a second or
    more each time; the parsed trees are not kept, tens of MB each)."""
    soup = BeautifulSoup((site / "chapters" / f"{stem}.html").read_text(), "html.parser")
    collapsed = []
    for cell in soup.select("div.cell.tag_hide-input"):
        output = cell.select_one("div.cell_output")
        collapsed.append(CollapsedCell(
            output=output is not None and bool(output.get_text(strip=True) or output.select("img")),
            output_collapsed=output is not None and output.find_parent("details") is not None))
    return BuiltChapter(tuple(visible_code_boxes(soup)), tuple(collapsed))


@pytest.mark.book
@pytest.mark.parametrize("stem", STEMS)
def test_page_shows_no_setup_or_verification_code(built_book, stem):
    shown = built_chapter(built_book.site, stem).shown_code
    imports = [first_line(text, IMPORT_LINE) for text in shown if IMPORT_LINE.search(text)]
    checks = [first_line(text, VERIFICATION_LINE) for text in shown if VERIFICATION_LINE.search(text)]
    assert imports == [], f"{stem}: import lines visible on the page: {imports}"
    assert checks == [], f"{stem}: verification lines visible on the page: {checks}"


@pytest.mark.book
@pytest.mark.parametrize("stem", chapter_stems())
def test_collapsed_cells_keep_their_output_on_the_page(built_book, stem):
    """hide-input collapses the code only: every such cell that prints or draws still shows it."""
    collapsed = built_chapter(built_book.site, stem).collapsed
    sources = [cell for cell in code_cells(stem) if "hide-input" in tags(cell)]
    assert len(collapsed) == len(sources), f"{stem}: {len(collapsed)} collapsed cells on the page, {len(sources)} tagged"
    for page_cell, source_cell in zip(collapsed, sources):
        prints = re.search(r"\bprint\(|\bdisplay\(|\bfinish\(|\.show\(", source_cell.source)
        if prints:
            assert page_cell.output, f"{stem}: a collapsed cell lost its output: {source_cell.source[:80]!r}"
            assert not page_cell.output_collapsed, f"{stem}: the output of a collapsed cell is collapsed too"


# ---------------------------------------------------------------------------------------------------------
# The measurement of docs/reading.md (tools/measure_reading.py) on a page with known content


@pytest.mark.browser
def test_measure_reading_counts_only_visible_code(chromium):
    import measure_reading

    page = chromium.new_page(viewport={"width": 1280, "height": 800})
    page.set_content("""<html><body style="margin:0; font: 16px/24px sans-serif">
      <article class="bd-article">
        <div class="cell"><div class="cell_input"><div class="highlight"><pre style="margin:0">import numpy
x = 1
y = 2</pre></div></div>
          <div class="cell_output"><pre>printed output</pre></div></div>
        <p>One line of prose.</p>
        <details><summary>Show code</summary>
          <div class="cell_input"><div class="highlight"><pre>assert x == 1
assert y == 2</pre></div></div></details>
        <p style="margin-top: 2000px">Another line far below the first screen.</p>
        <div class="highlight"><pre>check("id", answer)</pre></div>
      </article></body></html>""")
    result = page.evaluate(measure_reading.MEASURE_JS, measure_reading.SCREEN_HEIGHT)
    page.close()
    assert (result["cell_code_lines"], result["other_code_lines"]) == (3, 1)
    assert (result["code_boxes"], result["hidden_code_boxes"]) == (2, 1)
    assert result["prose_lines"] == 2 and result["output_lines"] == 1
    assert 3 * 24 <= result["first_screen_code_px"] <= 3 * 24 + 10  # the 3-line cell, not the snippet below
