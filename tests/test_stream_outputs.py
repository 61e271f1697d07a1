"""A cell's printed output is the same text however the kernel cut it into pieces (_ext/rotlib_book.py)."""
from __future__ import annotations

import sys
from pathlib import Path

import nbformat
import pytest
from myst_nb.core.utils import coalesce_streams

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "_ext"))
from rotlib_book import joined_streams  # noqa: E402

PRINTED = "components averaged  :  59.91 deg\nrotlib.rotation_mean :  39.92 deg\n"  # two print() calls


def pieces(*texts: str, name: str = "stdout") -> list:
    return [nbformat.v4.new_output("stream", name=name, text=text) for text in texts]


@pytest.mark.parametrize("cut", [len("components averaged  :  59.91 deg"), len("components averaged  :  59.91 deg\n"),
                                 5, len(PRINTED) - 1])
def test_a_stream_cut_anywhere_comes_out_as_printed(cut):
    outputs = joined_streams(pieces(PRINTED[:cut], PRINTED[cut:]))
    assert [o["text"] for o in outputs] == [PRINTED]


def test_myst_nb_alone_adds_a_blank_line_where_the_newline_came_in_the_next_piece():
    cut = len("components averaged  :  59.91 deg")
    alone = coalesce_streams(pieces(PRINTED[:cut], PRINTED[cut:]))
    assert alone[0]["text"] == PRINTED.replace("\n", "\n\n", 1)  # the defect joined_streams removes


def test_other_outputs_and_the_other_stream_keep_their_places():
    image = nbformat.v4.new_output("display_data", data={"text/plain": "<Figure>"})
    outputs = joined_streams(pieces("a") + [image] + pieces("\nb\n") + pieces("warn\n", name="stderr"))
    assert [(o["output_type"], o.get("name"), o.get("text")) for o in outputs] == [
        ("stream", "stdout", "a\nb\n"), ("display_data", None, None), ("stream", "stderr", "warn\n")]


def test_the_book_build_renders_with_joined_streams():
    from myst_nb.core import render
    import rotlib_book

    class App:
        def setup_extension(self, name):
            pass

        def connect(self, event, handler):
            pass

    rotlib_book.setup(App())
    assert render.coalesce_streams is joined_streams
