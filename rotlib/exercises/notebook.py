"""The cells an exercise becomes in a downloaded notebook, and the setup cells before them.

The answer cell is ``p = params(id)`` (the statement's numbers, so code can compute the answer for
any variant), ``answer = None  # ...`` and ``check(id, answer)``, whose result displays a verdict.
"""
from __future__ import annotations

import importlib
from typing import Any


def nbformat_module() -> Any:
    """nbformat (untyped), imported only where notebooks are written or read."""
    return importlib.import_module("nbformat")


def notebook_setup_cells(variant: int = 0) -> list[Any]:
    """Imports and ``set_variant``; the notebook metadata ``rotlib.variant`` should hold the same seed."""
    nbformat = nbformat_module()

    text = (
        "# Exercise helpers: check(id, answer) prints a verdict and a hint; params(id) gives the numbers\n"
        "# of a statement. Radians, quaternions [w, x, y, z], active rotations, A_R_B maps B to A coordinates.\n"
        "import numpy as np\n"
        "import rotlib\n"
        "from rotlib.exercises import check, params, set_variant\n"
        f"set_variant({int(variant)})  # the variant of this notebook (the grader reads metadata rotlib.variant)"
    )
    return [nbformat.v4.new_code_cell(text, metadata={"tags": ["rotlib-setup"]})]


def notebook_cells(exercise_id: str, seed: int | None = None) -> list[Any]:
    """Markdown statement + an empty answer cell with its ``check`` call, for one exercise."""
    nbformat = nbformat_module()
    from . import statement
    from .registry import get

    exercise = get(exercise_id)
    markdown = f"### Exercise: {exercise.title}\n\n`{exercise_id}`\n\n{statement(exercise_id, seed)}"
    code = (
        f'p = params("{exercise_id}")  # the numbers of the statement above\n'
        f"answer = None  # your answer: {spec_expect(exercise_id, seed)}\n"
        f'check("{exercise_id}", answer)'
    )
    meta = {"rotlib": {"exercise": exercise_id}}
    return [nbformat.v4.new_markdown_cell(markdown, metadata=meta),
            nbformat.v4.new_code_cell(code, metadata={**meta, "tags": ["rotlib-answer"]})]


def spec_expect(exercise_id: str, seed: int | None) -> str:
    from . import web_spec

    return str(web_spec(exercise_id, seed)["expect"])


def show(exercise_id: str, seed: int | None = None) -> None:
    """Display the statement in a notebook (Markdown), or return it as text outside IPython."""
    from . import statement

    text = statement(exercise_id, seed)
    try:
        display: Any = importlib.import_module("IPython.display")
        display.display(display.Markdown(text))
    except ImportError:
        print(text)
    return None


def assignment_notebook(title: str, exercise_ids: list[str], variant: int, metadata: dict[str, Any]) -> Any:
    """A whole notebook of exercises for one variant (the grader's ``--release`` writes one per student)."""
    nbformat = nbformat_module()
    intro = nbformat.v4.new_markdown_cell(
        f"# {title}\n\nAnswer each exercise in its code cell (replace `None`), run it, and hand this notebook in. "
        "`check` tells you whether an answer is right; the grader runs the notebook again and checks it.")
    cells = [intro, *notebook_setup_cells(variant)]
    for exercise_id in exercise_ids:
        cells += notebook_cells(exercise_id, variant)
    nb = nbformat.v4.new_notebook(cells=cells)
    nb.metadata = {"kernelspec": {"display_name": "Python 3", "language": "python", "name": "python3"},
                   "language_info": {"name": "python"}, "rotlib": {**metadata, "variant": int(variant)}}
    return nb
