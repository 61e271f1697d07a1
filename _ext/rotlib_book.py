"""The Rotations book's Sphinx extension: the rooms it is made of, set up in one place, and the helpers they share.

Each room is a Sphinx extension with one job (``setup`` below loads them; _config.yml names this module only):

- ``downloads.py``: each chapter page's download links (and the code switch) under its title, the header's
  download menu and launch buttons pointed at the clean notebooks;
- ``printable.py``: the printable build (``ROTLIB_BOOK_PRINT=1``, tools/build_pdf.py): what paper leaves out;
- ``exercises.py``: the ``{rotlib-exercises}`` directive and the answer files its Check loads;
- ``lighten.py``: the written pages post-processed when the build finishes (icons inlined, icon font subset,
  figures compressed, redirect page completed, search assets on the search page only; math rendered by
  static_math.py, stylesheets and scripts by page_assets.py);
- ``stale_static.py``: incremental builds rewrite every page when a file of the book's ``_static/`` changed;
- ``table_widths.py``: the column widths a chapter gives a table (``{table}`` with ``:widths:``) reach the page.

The book's other extensions (explorables.py, rotlib_api.py) are named in _config.yml themselves.
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

from docutils import nodes
from myst_nb.core.utils import coalesce_streams

# In this order: the handlers that two rooms connect to one event (doctree-resolved: downloads, printable) run in
# it.
ROOMS = ["downloads", "printable", "exercises", "lighten", "stale_static", "table_widths"]


def json_for_script(value) -> str:
    """JSON that is safe inside ``<script type="application/json">`` (no ``</script>``, no ``<!--``)."""
    text = json.dumps(value, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def raw_html(text: str) -> nodes.raw:
    return nodes.raw("", text, format="html")


def source_version(*paths: Path) -> int:
    """An extension's ``env_version``: a hash of the files that make what it writes. Sphinx compares it with the
    pickled one, so a new version of any of them re-reads and rewrites every document (a page the build does not
    rewrite keeps what the previous version made of it)."""
    return int(hashlib.sha256(b"".join(Path(path).read_bytes() for path in paths)).hexdigest()[:8], 16)


# Jupyter Book's extensions that do not say whether Sphinx may read documents in parallel (so Sphinx reads one at a
# time, with a warning): sphinx_multitoc_numbering only replaces the numbering of sections, which Sphinx runs in the
# main process after reading; sphinx_jupyterbook_latex does its work for LaTeX builders only.
PARALLEL_SAFE_UNDECLARED = ["sphinx_multitoc_numbering", "sphinx_jupyterbook_latex"]


def declare_parallel_safe(app) -> None:
    for name in PARALLEL_SAFE_UNDECLARED:
        extension = app.extensions.get(name)
        if extension is not None and extension.parallel_read_safe is None:
            extension.parallel_read_safe = True
            extension.parallel_write_safe = True


def merge_nothing(domain, docnames, otherdata) -> None:
    """sphinx_proof's domain keeps nothing of its own to merge after a parallel read (its proofs are in
    ``env.proof_list``, which sphinx_proof merges itself), yet lacks this method, which Sphinx calls."""


def joined_streams(outputs: list) -> list:
    """A cell's outputs with each stream (stdout, stderr) in one piece, then MyST-NB's coalesce_streams. That one
    strips every later piece of a stream of its trailing newline and adds one back: a line whose text and newline
    the kernel happened to send in two pieces (``"a"``, then ``"\\nb\\n"``) came out as ``"a\\n\\nb\\n"``, a
    blank line that comes and goes with the kernel's timing (a busy machine, two chapters executed at once).
    Joined first, the text is what the cell printed, whatever the pieces."""
    merged, streams = [], {}
    for output in outputs:
        if output["output_type"] == "stream" and output["name"] in streams:
            streams[output["name"]]["text"] += output["text"]
            continue
        if output["output_type"] == "stream":
            streams[output["name"]] = output
        merged.append(output)
    return coalesce_streams(merged)


def setup(app):
    from myst_nb.core import render

    render.coalesce_streams = joined_streams  # (render.py calls it by this name, imported from myst_nb.core.utils)
    for room in ROOMS:
        app.setup_extension(room)  # _ext/ is on the path (sys.path in _config.yml)
    app.connect("builder-inited", declare_parallel_safe)
    from sphinx_proof.domain import ProofDomain

    if "merge_domaindata" not in vars(ProofDomain) and not ProofDomain.initial_data:
        ProofDomain.merge_domaindata = merge_nothing
    return {"parallel_read_safe": True, "parallel_write_safe": True, "env_version": source_version(Path(__file__))}
