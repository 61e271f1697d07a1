"""The downloaded notebook keeps every code cell of its chapter, also those the page removes or folds.

The page hides setup cells (tag ``remove-cell``) and folds checks and figure code (``hide-input``); the
reader who runs the notebook needs all of them, the imports first of all, in the chapter's order.
"""
from __future__ import annotations

import sys
from pathlib import Path

import jupytext
import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import build_notebooks  # noqa: E402

from conftest import chapter_stems  # noqa: E402

HIDING_TAGS = {"remove-cell", "remove-input", "hide-input", "hide-cell"}


@pytest.fixture(scope="module")
def notebooks(tmp_path_factory) -> dict[str, nbformat.NotebookNode]:
    out = tmp_path_factory.mktemp("notebooks")
    return {path.stem: nbformat.read(path, as_version=4) for path in build_notebooks.export_notebooks(out)}


def chapter_code_cells(stem: str) -> list[tuple[str, set[str]]]:
    chapter = jupytext.read(ROOT / "chapters" / f"{stem}.md")
    return [(cell.source.strip(), set(cell.metadata.get("tags", []))) for cell in chapter.cells
            if cell.cell_type == "code"]


@pytest.mark.parametrize("stem", chapter_stems())
def test_notebook_keeps_every_code_cell_in_order(notebooks, stem):
    sources = [cell.source.strip() for cell in notebooks[stem].cells if cell.cell_type == "code"]
    position = 0
    for source, tags in chapter_code_cells(stem):
        assert source in sources[position:], f"{stem}: a code cell ({sorted(tags)}) is missing:\n{source[:200]}"
        position = sources.index(source, position) + 1


def test_the_setup_cells_the_pages_remove_exist():
    """Not vacuous: chapters do remove their setup cells from the page (and those hold the imports)."""
    removed = [source for stem in chapter_stems() for source, tags in chapter_code_cells(stem)
               if "remove-cell" in tags]
    assert removed and all("import" in source for source in removed)
