"""``{rotlib-exercises} <stem>``: every exercise of one chapter from ``rotlib.exercises``, and its answer files.

Each exercise shows the statement and solution of each precomputed variant (parsed as MyST) and an answer box
that ``_static/rotlib-exercises.js`` checks in the browser with ``RotlibChecker``. The variants' ``web_spec``
(with the reference answer) is not in the page: the build writes it to ``_static/rotlib-answers/<page>.js``,
which the first Check loads; the variants after the first wait inert in a ``<template>`` (LATER_VARIANT). The
printable build (printable.py) keeps the first variant's statement only.
"""
from __future__ import annotations

import html
import shutil
from pathlib import Path

from docutils import nodes
from sphinx.util import logging
from sphinx.util.docutils import SphinxDirective

from printable import INTERACTIVE, OTHER_VARIANT, SOLUTION, printing
from rotlib_book import json_for_script, raw_html, source_version

LOGGER = logging.getLogger(__name__)

# The variants after the first are written inside <template class="rotlib-later-variant">: parsed but inert (not in
# the document, not in the accessibility tree, as their display: none kept them out of it before) until
# _static/rotlib-exercises.js puts them in the page, at the first "New variant" or kept answer of that exercise.
# Hidden in place they were a third of a chapter's elements (two fifths in Averaging, three fifths in Poses), which
# every script that walks the page went through (axe-core: a chapter's check took a third less time). The reader's
# browser did not style or lay them out under display: none either: load, style and layout times are the same
# (bench/bench_pages.py --compare-with, 25 Dec 2026).
LATER_VARIANT = "rotlib-later-variant"

SELF_ASSESSMENT_NOTE = (
    "These exercises are for self-assessment: your answer is checked in your browser, nothing is sent "
    "anywhere, and the answers are in this page (that is how the browser can check them), so peeking only "
    "cheats you. Type the answer in the form each exercise asks for: numbers as plain decimals (`0.5`, "
    "`-1.2e-3`), vectors and quaternions as lists `[a, b, c]`, matrices as lists of rows `[[..], [..], [..]]`, "
    "angles in radians unless the exercise says otherwise. "
    "In the downloaded notebook the same exercises are checked by `check(...)`."
)


def load_exercise_bank():
    """Return the module ``rotlib.exercises``, or None while it does not exist yet."""
    try:
        import rotlib.exercises as bank
    except ModuleNotFoundError as error:
        if error.name not in ("rotlib.exercises", "rotlib"):
            raise  # the bank exists but something it imports is missing: that is a real error
        return None
    return bank


class RotlibExercises(SphinxDirective):
    """``{rotlib-exercises} CHAPTER``: all exercises of one chapter, checked in the browser."""

    required_arguments = 1
    has_content = False

    def run(self):
        stem = self.arguments[0].strip()
        bank = load_exercise_bank()
        if bank is None:
            LOGGER.info(f"rotlib.exercises is not importable yet: exercises of {stem!r} not rendered")
            note = nodes.admonition(classes=["warning", "rotlib-exercises-missing"])
            note += nodes.title(text="Exercises unavailable")
            note += nodes.paragraph(text=f"The exercises of this chapter ({stem}) come from rotlib.exercises, "
                                         "which is not installed in this build.")
            return [note]
        try:
            ids = bank.for_chapter(stem)
        except KeyError as error:
            LOGGER.warning(f"rotlib-exercises: {error.args[0] if error.args else error}", location=self.get_location())
            return []
        if not ids:
            LOGGER.warning(f"rotlib-exercises: no exercises for chapter {stem!r}", location=self.get_location())
            return []
        for source in sorted(Path(bank.__file__).parent.rglob("*.py")):  # re-render when the bank changes
            self.env.note_dependency(str(source))
        result = [self.self_assessment_note()]
        for number, exercise_id in enumerate(ids, start=1):
            result.append(self.render_exercise(bank, exercise_id, number))
        return result

    def self_assessment_note(self) -> nodes.Node:
        note = nodes.admonition(classes=["note", "rotlib-self-assessment", INTERACTIVE])
        note += nodes.title(text="Self-assessment")
        note += self.parse_text_to_nodes(SELF_ASSESSMENT_NOTE)
        return note

    def render_exercise(self, bank, exercise_id: str, number: int) -> nodes.Node:
        seeds = list(bank.variants(exercise_id)) or [0]
        box = nodes.container(classes=["rotlib-exercise"], ids=[f"exercise-{exercise_id}"])
        title_nodes, _ = self.parse_inline(bank.title(exercise_id))
        title = nodes.paragraph("", "", nodes.strong("", f"Exercise {number}: ", *title_nodes),
                                classes=["rotlib-exercise-title"])
        if not printing():
            box += title
        for index, seed in enumerate(seeds):
            later = bool(index) and not printing()
            variant = nodes.container(classes=["rotlib-variant"] + ([OTHER_VARIANT, "rotlib-hidden"] if index else []))
            spec = nodes.container(classes=[INTERACTIVE])  # the reference answer loads on demand: not printed
            spec += raw_html(f'<div class="rotlib-variant-data" data-seed="{int(seed)}" hidden></div>')
            answers_of(self.env).setdefault(self.env.docname, {})[answer_key(exercise_id, seed)] = \
                bank.web_spec(exercise_id, seed)
            variant += spec
            statement = self.parse_text_to_nodes(bank.statement(exercise_id, seed))
            if printing() and index == 0 and statement:
                # on paper the title and the statement's first block are one unbreakable head (print CSS)
                head = nodes.container(classes=["rotlib-exercise-head"])
                head += title
                head += statement[0]
                statement = [head, *statement[1:]]
            variant += statement
            solution = nodes.container(classes=[SOLUTION])
            solution += raw_html('<details class="rotlib-solution"><summary>Show solution</summary>'
                                 '<div class="rotlib-solution-body">')
            solution += self.parse_text_to_nodes(bank.solution_text(exercise_id, seed))
            solution += raw_html("</div></details>")
            variant += solution
            if later:  # inert until "New variant" (or a kept answer) asks for it: see LATER_VARIANT
                box += raw_html(f'<template class="{LATER_VARIANT}">')
            box += variant
            if later:
                box += raw_html("</template>")
        answer = nodes.container(classes=[INTERACTIVE])
        answer += raw_html(answer_box_html(exercise_id, randomized=len(seeds) > 1,
                                           input_format=str(bank.web_spec(exercise_id, seeds[0]).get("format", "")),
                                           answers=answers_file(self.env.docname)))
        box += answer
        box += nodes.paragraph(text="In the notebook:", classes=["rotlib-notebook-label"])
        code = nodes.literal_block(text=notebook_code(bank, exercise_id), language="python",
                                   classes=["rotlib-notebook-code"])
        box += code
        return box

# Answer data (each variant's checker spec, with the reference answer) is not in the page: the first Check
# loads _static/rotlib-answers/<page>.js (a script, so that it also works from file:// when offline).
ANSWERS_DIR = "_static/rotlib-answers"


def answer_key(exercise_id: str, seed) -> str:
    return f"{exercise_id}/{int(seed)}"


def answers_file(docname: str) -> str:
    return f"{ANSWERS_DIR}/{docname.replace('/', '--')}.js"


def answers_of(env) -> dict:
    if not hasattr(env, "rotlib_answers"):
        env.rotlib_answers = {}
    return env.rotlib_answers


def purge_answers(app, env, docname):
    answers_of(env).pop(docname, None)


def merge_answers(app, env, docnames, other):
    for docname in docnames:
        if docname in answers_of(other):
            answers_of(env)[docname] = answers_of(other)[docname]


def write_answers(app, exception):
    if exception is not None or app.builder.format != "html" or printing():
        return
    target = Path(app.outdir) / ANSWERS_DIR
    shutil.rmtree(target, ignore_errors=True)
    target.mkdir(parents=True, exist_ok=True)
    for docname, specs in sorted(answers_of(app.env).items()):
        (Path(app.outdir) / answers_file(docname)).write_text(
            "window.rotlibAnswers = window.rotlibAnswers || {};\n"
            f"Object.assign(window.rotlibAnswers, {json_for_script(specs)});\n", encoding="utf-8")


def answer_box_html(exercise_id: str, randomized: bool, input_format: str = "", answers: str = "") -> str:
    """The answer form; ``answers`` is the site path of the page's answer data (loaded at the first Check)."""
    ident = html.escape(exercise_id, quote=True)
    new_variant = '<button type="button" class="rotlib-new-variant">New variant</button>' if randomized else ""
    help_line = (f'<p class="rotlib-format" id="format-{ident}">{html.escape(input_format)}</p>'
                 if input_format else "")
    described = f' aria-describedby="format-{ident}"' if input_format else ""
    # Announces the statement of a new variant to screen readers (the visible statement changes silently).
    announcer = '<p class="rotlib-variant-status visually-hidden" aria-live="polite"></p>' if randomized else ""
    return (f'<form class="rotlib-answer-form" data-exercise="{ident}" data-answers="{html.escape(answers, quote=True)}" '
            f'autocomplete="off">'
            f'<label for="answer-{ident}">Your answer</label>{help_line}'
            f'<input type="text" id="answer-{ident}" class="rotlib-answer" spellcheck="false"{described}>'
            f'<button type="submit" class="rotlib-check">Check</button>{new_variant}'
            f'<p class="rotlib-feedback" role="status" aria-live="polite"></p>{announcer}</form>')


def notebook_code(bank, exercise_id: str) -> str:
    """The code cells a notebook user gets for this exercise (from the bank, so both always agree)."""
    cells = bank.notebook_cells(exercise_id)
    return "\n".join(cell["source"].rstrip() for cell in cells if cell["cell_type"] == "code")


def setup(app):
    app.add_directive("rotlib-exercises", RotlibExercises)
    app.connect("build-finished", write_answers)
    app.connect("env-purge-doc", purge_answers)
    app.connect("env-merge-info", merge_answers)
    return {"parallel_read_safe": True, "parallel_write_safe": True, "env_version": source_version(Path(__file__))}
