"""The downloadable notebooks: clean Jupyter Markdown (no MyST syntax left), no solutions, the exercise
answer cells empty with their check(...) calls, and each runs top to bottom in a fresh kernel started in
an empty temporary folder (rotlib importable from the venv). The first cells carry the book's rotlib
(tests/test_book_rotlib.py installs a downloaded notebook in a fresh environment)."""
from __future__ import annotations

import base64
import copy
import io
import lzma
import re
import sys
import time
import zipfile
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import build_book  # noqa: E402
import build_notebooks  # noqa: E402

from conftest import PROCESS_CEILING_S, chapter_stems  # noqa: E402

import rotlib  # noqa: E402
from rotlib import identity  # noqa: E402

WHEEL_CELL_METADATA = {"jupyter": {"source_hidden": True}, "cellView": "form"}

MYST_LEFTOVERS = {
    "directive fence": re.compile(r"^\s*(`{3,}|:{3,})\s*\{[\w:.-]+\}", re.M),
    "role": re.compile(r"\{[\w:.-]+\}`"),
    "target": re.compile(r"^\s*\([\w:.-]+\)=\s*$", re.M),
    "labelled equation": re.compile(r"\$\$\s*\([\w:.-]+\)"),
    "directive option": re.compile(r"^\s*:(label|class|tags|name|alt|width|align|nonumber):", re.M),
}


@pytest.fixture(scope="module")
def notebooks(tmp_path_factory) -> dict[str, nbformat.NotebookNode]:
    out = tmp_path_factory.mktemp("notebooks")
    paths = build_notebooks.export_notebooks(out)
    return {path.stem: nbformat.read(path, as_version=4) for path in paths}


def markdown_of(notebook) -> str:
    return "\n\n".join(cell.source for cell in notebook.cells if cell.cell_type == "markdown")


def test_one_valid_notebook_per_chapter(notebooks):
    assert sorted(notebooks) == sorted(chapter_stems())
    for stem, notebook in notebooks.items():
        nbformat.validate(notebook)
        assert notebook.metadata["rotlib"] == {"chapter": stem, "variant": 0}
        assert notebook.metadata["kernelspec"]["name"] == "python3"


@pytest.mark.parametrize("stem", chapter_stems())
def test_no_myst_syntax_left(notebooks, stem):
    text = markdown_of(notebooks[stem])
    leftovers = {name: pattern.findall(text)[:3] for name, pattern in MYST_LEFTOVERS.items() if pattern.search(text)}
    assert leftovers == {}, f"{stem}: MyST left in the notebook: {leftovers}"
    for index, cell in enumerate(notebooks[stem].cells):
        allowed = WHEEL_CELL_METADATA if index == 1 else {}  # the collapsed wheel (Jupyter; Colab's form)
        assert cell.metadata == allowed, f"{stem}: cell metadata kept: {cell.metadata}"
        if cell.cell_type == "code":
            assert cell.outputs == [] and cell.execution_count is None


@pytest.mark.parametrize("stem", chapter_stems())
def test_setup_cells_carry_the_books_rotlib(notebooks, stem):
    """Markdown that explains, the wheel as text (collapsed), the setup cell that installs it with %pip."""
    intro, data, setup = notebooks[stem].cells[:3]
    wheel_name = identity.wheel_name(rotlib.__version__)
    assert intro.cell_type == "markdown" and f"`{identity.DISTRIBUTION}` {rotlib.__version__}" in intro.source
    assert "`%pip`" in intro.source and "this notebook is all you need" in intro.source
    assert data.cell_type == "code" and data.metadata == WHEEL_CELL_METADATA and wheel_name in data.source
    assert setup.cell_type == "code" and "%pip install --quiet {wheel} sympy matplotlib" in setup.source
    assert f'"{wheel_name}"' in setup.source and f'version = "{rotlib.__version__}"' in setup.source
    assert len(setup.source.splitlines()) <= 25, "the setup cell stays short"
    assert not re.search(r"pip install\s+['\"]?rotlib\b", intro.source + setup.source)


def test_the_embedded_wheel_holds_the_wheels_files(notebooks):
    """The text in the notebook decodes to a wheel with the same files as the wheel pip builds of this checkout."""
    namespace: dict = {}
    exec(notebooks["intro"].cells[1].source, namespace)
    embedded = zipfile.ZipFile(io.BytesIO(lzma.decompress(base64.b64decode(namespace["BOOK_ROTLIB_WHEEL"]))))
    with zipfile.ZipFile(build_notebooks.checkout_wheel()) as built:
        assert sorted(embedded.namelist()) == sorted(built.namelist())
        assert all(embedded.read(name) == built.read(name) for name in built.namelist())
    assert "rotlib/identity.py" in embedded.namelist() and "rotlib/exercises/__init__.py" in embedded.namelist()


def test_exercises_become_empty_answer_cells_without_solutions(notebooks):
    bank = pytest.importorskip("rotlib.exercises", reason="the exercise bank is not importable yet")
    for stem, notebook in notebooks.items():
        code = "\n".join(cell.source for cell in notebook.cells if cell.cell_type == "code")
        text = markdown_of(notebook)
        chapter_ids = bank.for_chapter(stem) if stem in bank.CHAPTERS else []
        for exercise_id in chapter_ids:
            assert re.search(rf"check\(\s*[\"']{re.escape(exercise_id)}[\"']", code), f"{stem}: no check({exercise_id!r})"
            for seed in bank.variants(exercise_id):
                solution = bank.solution_text(exercise_id, seed).strip()
                assert solution not in text, f"{stem}: the solution of {exercise_id} (seed {seed}) is in the notebook"
        if chapter_ids:
            answer_lines = [line for line in code.splitlines() if re.match(r"^answer\s*=", line)]
            assert answer_lines and all(re.match(r"^answer\s*=\s*None\b", line) for line in answer_lines), answer_lines


def test_converter_turns_myst_into_plain_markdown():
    """The MyST constructs the chapters use, on a hand-written sample with the expected Jupyter Markdown."""
    labels = build_notebooks.Labels([])
    labels.chapters["quaternions"] = ("quaternions", "Quaternions")
    labels.titles["quaternions"] = "Quaternions"
    labels.equations["eq-rz"] = ("sample", 1)
    labels.equations["eq-qmul"] = ("quaternions", 3)
    converter = build_notebooks.Converter("sample", labels, bank=None)
    source = "\n".join([
        "(sec-x)=", "## Title", "",
        "$$", "R = I", "$$ (eq-rz)", "",
        "By {eq}`eq-rz` and {eq}`eq-qmul`, see {ref}`quaternions` and {doc}`quaternions`, {math}`x^2`.",
        "", "````{prf:theorem} Euler", ":label: thm-euler", "", "Every rotation has an axis.",
        "```{math}", "R a = a", "```", "````", "",
        "```{prf:proof}", "Eigenvalues.", "```", "",
        ":::{note}", "Careful.", ":::", "",
        "```{solution} ex-1", ":class: dropdown", "SECRET", "```", "",
        "% a MyST comment", "```python", "{eq}`kept-in-code`", "```",
    ])
    [markdown] = converter.markdown(source)
    assert "(sec-x)=" not in markdown and "## Title" in markdown
    assert "$$\nR = I \\tag{1}$$" in markdown
    assert "By (1) and (3) of [Quaternions](quaternions.ipynb), see [Quaternions](quaternions.ipynb) and " \
           "[Quaternions](quaternions.ipynb), $x^2$." in markdown
    assert "> **Theorem (Euler).**\n>\n> Every rotation has an axis.\n>\n> $$\n> R a = a\n> $$" in markdown
    assert "> *Proof.* Eigenvalues. $\\blacksquare$" in markdown
    assert "> **Note.**\n>\n> Careful." in markdown
    assert "SECRET" not in markdown and "MyST comment" not in markdown
    assert "```python\n{eq}`kept-in-code`\n```" in markdown  # code blocks are copied verbatim


@pytest.mark.slow
@pytest.mark.parametrize("stem", chapter_stems())
def test_notebook_runs_in_a_fresh_kernel_in_an_empty_folder(notebooks, stem, tmp_path, monkeypatch):
    # "once rotlib is installed": the kernel imports this checkout's rotlib (as `pip install .` would give)
    monkeypatch.setenv("PYTHONPATH", build_book.with_rotlib_path()["PYTHONPATH"])
    notebook = copy.deepcopy(notebooks[stem])
    client = NotebookClient(notebook, timeout=PROCESS_CEILING_S, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}})
    client.execute(cwd=str(tmp_path))
    outputs = [output for cell in notebook.cells if cell.cell_type == "code" for output in cell.outputs]
    errors = [o for o in outputs if o.output_type == "error"]
    assert errors == []
    setup_output = "".join(o.get("text", "") for o in notebook.cells[2].outputs)
    # this checkout's rotlib (its editable install's metadata) is the book's: nothing is installed
    assert setup_output.startswith(f"rotlib: the distribution {identity.DISTRIBUTION} {rotlib.__version__}"), setup_output
    assert "%pip" not in setup_output and "does that now" not in setup_output
    checks = [cell for cell in notebook.cells
              if cell.cell_type == "code" and re.search(r"^check\(\s*[\"']", cell.source, re.M)]
    if "{rotlib-exercises}" in (ROOT / "chapters" / f"{stem}.md").read_text():
        assert checks, f"{stem}: the chapter has exercises but its notebook no check(...) cell"
    for cell in checks:  # empty answer cells: each check says there is no answer yet, without an error
        text = " ".join(output_text(o) for o in cell.outputs)
        assert "no answer" in text.lower(), f"{stem}: check output {text!r}"


def output_text(output) -> str:
    if "text" in output:
        return output["text"]
    data = output.get("data", {})
    return " ".join(v if isinstance(v, str) else "".join(v) for k, v in data.items() if k.startswith("text/"))


@pytest.mark.slow
def test_the_downloads_are_the_same_bytes_at_every_build(tmp_path):
    """Two builds of the downloads from one checkout, seconds apart (the zip's dates are to 2 s): every file the
    site serves (notebooks and their file:// copies, the zip, the wheel) has the same bytes; the notebooks' cell
    ids say where the cell is, and the zip's and the wheel's files carry one fixed date."""
    built = []
    for name in ("first", "second"):
        site = tmp_path / name
        site.mkdir()
        build_notebooks.build_site_downloads(site)
        built.append({path.relative_to(site): path.read_bytes() for path in sorted(site.rglob("*")) if path.is_file()})
        time.sleep(2.1)
    first, second = built
    assert sorted(first) == sorted(second) and len(first) >= 2 * len(chapter_stems()) + 2, sorted(first)
    assert [str(path) for path in first if first[path] != second[path]] == []
    notebook = nbformat.reads(first[Path("_downloads/notebooks/intro.ipynb")].decode(), as_version=4)
    assert [cell.id for cell in notebook.cells] == [f"intro-{index}" for index in range(len(notebook.cells))]
    for archive in (Path("_downloads/notebooks.zip"), Path(build_notebooks.downloads.wheel_path())):
        with zipfile.ZipFile(io.BytesIO(first[archive])) as opened:
            assert {info.date_time for info in opened.infolist()} == {build_notebooks.FIXED_DATE}, archive
