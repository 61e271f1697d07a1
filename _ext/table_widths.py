"""Column widths a chapter gives a table (``{table}`` with ``:widths:``) reach the page.

MyST marks every Markdown table ``colwidths-auto``, and the ``{table}`` directive adds ``colwidths-given`` beside
it; Sphinx's HTML writer sees ``colwidths-auto`` first and writes no ``<colgroup>``, so the widths were lost.
Given widths matter for a table on the first screen: a browser paints it before its last rows are parsed, and
columns sized by their content re-balance when those rows arrive (a layout shift under the reader's eyes).
"""
from __future__ import annotations

from docutils import nodes


def keep_given_widths(app, doctree) -> None:
    for table in doctree.findall(nodes.table):
        if "colwidths-given" in table["classes"] and "colwidths-auto" in table["classes"]:
            table["classes"].remove("colwidths-auto")


def setup(app):
    app.connect("doctree-read", keep_given_widths)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
