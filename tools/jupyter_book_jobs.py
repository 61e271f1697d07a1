"""`jupyter-book` (its command line, unchanged) with Sphinx reading several documents at once.

Jupyter Book 1's command line has no `-j`, though its `build_sphinx` takes Sphinx's `jobs`: this runs the same
command line with `jobs` set. Reading a chapter executes its notebook (on a fresh build, most of the build's
time), so with two jobs two chapters' kernels run at once. Sphinx reads in parallel only if every extension says
it may (_ext/rotlib_book.py says so for the two of Jupyter Book's that do not say).

Sphinx hands each process a run of documents in name order (ten or more at a time), which puts most chapters in
one process while the other reads the Reference pages; here each process takes the next document when it is done
with one, so the chapters' executions spread over the jobs.

Usage: python tools/jupyter_book_jobs.py JOBS build ...   (the arguments of `jupyter-book`)
"""
from __future__ import annotations

import functools
import sys

import jupyter_book.cli.main as cli
import jupyter_book.sphinx
import sphinx.builders


def one_by_one(arguments, nproc: int, maxbatch: int = 10) -> list[list]:
    """sphinx.util.parallel.make_chunks with one document per chunk."""
    return [[argument] for argument in arguments]


def main(argv: list[str]) -> int:
    jobs, arguments = int(argv[0]), argv[1:]
    # (the build command imports build_sphinx from jupyter_book.sphinx when it runs)
    jupyter_book.sphinx.build_sphinx = functools.partial(jupyter_book.sphinx.build_sphinx, jobs=jobs)
    sphinx.builders.make_chunks = one_by_one
    return cli.main(args=arguments, prog_name="jupyter-book", standalone_mode=True)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
