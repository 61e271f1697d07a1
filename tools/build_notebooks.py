"""Export every chapter as a clean Jupyter notebook, zip them, and build the rotlib wheel the site serves.

Clean means: plain Jupyter Markdown + LaTeX (MyST directives become blockquotes or bold headings, roles
become plain text or links to the sibling notebooks, equation labels become \\tag{n}), code cells without
MyST metadata, every `{rotlib-exercises} <stem>` directive expanded into the exercise bank's notebook cells,
no solutions. The first cells carry the book's rotlib and install it when `import rotlib` would not give it.

Usage: python tools/build_notebooks.py [--site DIR] [--out DIR] [--no-wheel]
  --site DIR  the built site (default _build/html): writes DIR/_downloads/notebooks/<stem>.ipynb,
              DIR/_downloads/notebooks.zip and DIR/_downloads/rotations_rotlib-<version>-py3-none-any.whl
  --out DIR   only write the notebooks into DIR (e.g. `--out notebooks` for the launch buttons)
"""
from __future__ import annotations

import argparse
import base64
import io
import json
import lzma
import os
import re
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

import jupytext
import nbformat
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "_ext"), str(ROOT)]  # the extension's site paths; this checkout's rotlib
import downloads  # noqa: E402  (site paths shared with the Sphinx extension)
import exercises  # noqa: E402  (the bank, as the book loads it)
from rotlib import identity  # noqa: E402  (the book's distribution name and wheel name)

BOOK_TITLE = "Rotations: an interactive textbook"

# ```{name} argument   or   :::{name} argument   (fences of 3+ backticks or colons)
FENCE_OPEN = re.compile(r"^(?P<indent>\s*)(?P<fence>`{3,}|:{3,})\{(?P<name>[\w:.-]+)\}[ \t]*(?P<arg>.*?)\s*$")
OPTION_LINE = re.compile(r"^\s*:(?P<key>[\w-]+):\s*(?P<value>.*)$")
TARGET_LINE = re.compile(r"^\s*\((?P<label>[\w:.-]+)\)=\s*$")
MYST_COMMENT = re.compile(r"^\s*%.*$")
ROLE = re.compile(r"\{(?P<name>[\w:.-]+)\}`(?P<body>[^`]*)`")
EQUATION_LABEL = re.compile(r"\$\$(?P<body>.+?)\$\$[ \t]*\((?P<label>[\w:.-]+)\)", re.S)
HEADING = re.compile(r"^#{1,6}\s+(?P<text>.+?)\s*$")

ADMONITION_TITLES = {
    "note": "Note", "warning": "Warning", "tip": "Tip", "important": "Important", "caution": "Caution",
    "attention": "Attention", "danger": "Danger", "error": "Error", "hint": "Hint", "seealso": "See also",
    "margin": "Aside", "sidebar": "Aside", "epigraph": "", "topic": "", "admonition": "",
    "exercise": "Exercise", "dropdown": "",
}
PROOF_KINDS = {"theorem", "lemma", "definition", "corollary", "proposition", "conjecture", "axiom", "example",
               "remark", "property", "observation", "criterion", "algorithm", "assumption", "notation"}
DROPPED = {"solution", "solution-start", "solution-end", "glue", "toctree", "tableofcontents", "bibliography"}


# ---------------------------------------------------------------------------------------------------------
# Labels: what {ref}/{doc}/{eq} point to, across all chapters


def chapter_files() -> list[Path]:
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    files = [toc["root"]]
    for part in toc.get("parts", []):
        files += [chapter["file"] for chapter in part.get("chapters", [])
                  if str(chapter.get("file", "")).startswith("chapters/")]  # the Reference part has no notebooks
    files += [chapter["file"] for chapter in toc.get("chapters", [])]
    return [ROOT / f"{name}.md" for name in files]


class Labels:
    """Chapter labels -> (stem, title); equation labels -> (stem, number)."""

    def __init__(self, chapters: list[Path]):
        self.chapters: dict[str, tuple[str, str]] = {}
        self.titles: dict[str, str] = {}
        self.equations: dict[str, tuple[str, int]] = {}
        self.targets: dict[str, tuple[str, str]] = {}
        for path in chapters:
            self.read(path)

    def read(self, path: Path) -> None:
        stem, lines = path.stem, path.read_text().splitlines()
        pending: list[str] = []
        directive = ("", "")  # (name, argument) of the last directive opened: what a :label: names
        for line in lines:
            opening = FENCE_OPEN.match(line)
            if opening:
                directive = (opening["name"], opening["arg"])
            target = TARGET_LINE.match(line)
            heading = HEADING.match(line)
            if target:
                pending.append(target["label"])
            elif heading and pending:
                text = plain_heading(heading["text"])
                for label in pending:
                    self.targets[label] = (stem, text)
                    if len(line) - len(line.lstrip("#")) == 1:
                        self.chapters[label] = (stem, text)
                pending = []
            elif line.strip():
                pending = []
            if heading and stem not in self.titles and line.startswith("# "):
                self.titles[stem] = plain_heading(heading["text"])
            option = OPTION_LINE.match(line)
            if option and option["key"] == "label":
                self.targets[option["value"].strip()] = (stem, directive_caption(*directive))
        for number, match in enumerate(EQUATION_LABEL.finditer(path.read_text()), start=1):
            self.equations[match["label"]] = (stem, number)


def directive_caption(name: str, arg: str) -> str:
    """How a reference to a labelled block reads: "Theorem (Double cover)", "Figure", ..."""
    kind = name.split(":", 1)[-1].replace("-", " ").capitalize() if name else ""
    title = plain_heading(arg) if arg else ""
    return f"{kind} ({title})" if kind and title else kind or title


def plain_heading(text: str) -> str:
    return ROLE.sub(lambda m: role_text(m["body"]), text)


def role_text(body: str) -> str:
    """`text <target>` -> text; `target` -> target; `~a.b.c` -> c."""
    explicit = re.match(r"^(?P<text>.*?)\s*<(?P<target>[^<>]+)>$", body, re.S)
    if explicit and explicit["text"]:
        return explicit["text"]
    return body.lstrip("~").split(".")[-1] if body.startswith("~") else body


def role_target(body: str) -> str:
    explicit = re.match(r"^.*?<(?P<target>[^<>]+)>$", body, re.S)
    return (explicit["target"] if explicit else body).strip()


# ---------------------------------------------------------------------------------------------------------
# MyST -> Jupyter Markdown


class Converter:
    def __init__(self, stem: str, labels: Labels, bank):
        self.stem, self.labels, self.bank = stem, labels, bank

    # Roles ----------------------------------------------------------------------------------------------
    def convert_role(self, match: re.Match) -> str:
        name, body = match["name"], match["body"]
        if name == "math":
            return f"${body}$"
        if name in ("eq", "numref") and role_target(body) in self.labels.equations:
            stem, number = self.labels.equations[role_target(body)]
            where = "" if stem == self.stem else f" of [{self.chapter_title(stem)}]({stem}.ipynb)"
            return f"({number}){where}"
        if name == "doc":
            stem = Path(role_target(body)).stem
            text = role_text(body) if "<" in body else self.chapter_title(stem)
            return f"[{text}]({stem}.ipynb)"
        if name in ("ref", "prf:ref", "numref"):
            target = role_target(body)
            if target in self.labels.chapters:
                stem, title = self.labels.chapters[target]
                text = role_text(body) if "<" in body else title
                return f"[{text}]({stem}.ipynb)" if stem != self.stem else text
            if target in self.labels.targets:
                stem, title = self.labels.targets[target]
                text = role_text(body) if "<" in body else (title or target.replace("-", " "))
                return f"[{text}]({stem}.ipynb)" if stem != self.stem else text
            return role_text(body) if "<" in body else target.replace("-", " ")
        if name == "abbr":
            return re.sub(r"\s*\(.*\)$", "", body)
        return role_text(body)

    def chapter_title(self, stem: str) -> str:
        return self.labels.titles.get(stem, stem.replace("_", " "))

    def inline(self, text: str) -> str:
        text = EQUATION_LABEL.sub(lambda m: self.tagged_equation(m), text)
        return ROLE.sub(self.convert_role, text)

    def tagged_equation(self, match: re.Match) -> str:
        label = match["label"]
        number = self.labels.equations.get(label, (self.stem, None))[1]
        body = match["body"].rstrip()
        return f"$${body} \\tag{{{number}}}$$" if number else f"$${body}$$"

    # Blocks ---------------------------------------------------------------------------------------------
    def markdown(self, text: str) -> list[str]:
        """Convert one MyST markdown cell into a list of pieces: str = markdown, or ('cells', [...])."""
        lines = text.splitlines()
        pieces: list = []
        buffer: list[str] = []  # converted markdown lines of the current piece
        prose: list[str] = []  # lines still to convert (roles, labelled equations span several lines)

        def convert_prose():
            if prose:
                buffer.extend(self.inline("\n".join(prose)).splitlines())
                prose.clear()

        def flush():
            convert_prose()
            text = re.sub(r"\n{3,}", "\n\n", "\n".join(buffer)).strip("\n")
            if text:
                pieces.append(text)
            buffer.clear()

        i = 0
        while i < len(lines):
            line = lines[i]
            opening = FENCE_OPEN.match(line)
            if opening:
                end = closing_fence(lines, i, opening["fence"])
                options, body = split_options(lines[i + 1:end])
                converted = self.directive(opening["name"], opening["arg"], options, body)
                if isinstance(converted, list):
                    flush()
                    pieces.append(("cells", converted))
                else:
                    convert_prose()
                    if converted is not None:  # a block of its own: blank lines keep it apart
                        buffer.extend(["", *converted.splitlines(), ""])
                i = end + 1
                continue
            if TARGET_LINE.match(line) or MYST_COMMENT.match(line):
                i += 1
                continue
            fence = re.match(r"^\s*(`{3,}|~{3,})", line)
            if fence:  # a plain code block: copied verbatim
                end = closing_fence(lines, i, fence.group(1))
                convert_prose()
                buffer.extend(lines[i:end + 1])
                i = end + 1
                continue
            prose.append(line)
            i += 1
        flush()
        return pieces

    def directive(self, name: str, arg: str, options: dict, body: list[str]):
        if name in DROPPED or "solution" in arg.lower() or "solution" in options.get("class", ""):
            return None
        if name == "rotlib-exercises":
            return self.exercise_cells(arg.strip())
        inner = "\n".join(self.render_body(body))
        if name in ("math",):
            return f"$$\n{inner.strip()}\n$$"
        if name in ("code-block", "code", "sourcecode"):
            return f"```{arg}\n" + "\n".join(body) + "\n```"
        if name == "figure":
            alt = options.get("alt", "figure")
            return f"![{alt}]({arg})\n\n{inner}".strip()
        if name == "image":
            return f"![{options.get('alt', 'image')}]({arg})"
        if name.startswith("prf:"):
            kind = name.split(":", 1)[1]
            if kind == "proof":
                return quote(f"*Proof.* {inner.strip()} $\\blacksquare$")
            heading = kind.capitalize() + (f" ({arg})" if arg else "")
            return quote(f"**{heading}.**\n\n{inner.strip()}")
        if name in ADMONITION_TITLES:
            title = arg or ADMONITION_TITLES[name]
            heading = f"**{self.inline(title)}.**\n\n" if title else ""
            return quote(f"{heading}{inner.strip()}")
        # Unknown directive: keep its content, never its syntax.
        heading = f"**{self.inline(arg)}**\n\n" if arg else ""
        return f"{heading}{inner.strip()}"

    def render_body(self, body: list[str]) -> list[str]:
        rendered = []
        for piece in self.markdown("\n".join(body)):
            if isinstance(piece, str):
                rendered.append(piece)
            else:
                raise ValueError(f"{self.stem}: a rotlib-exercises directive nested in another directive")
        return rendered

    def exercise_cells(self, stem: str) -> list:
        if self.bank is None:
            raise RuntimeError("rotlib.exercises is not importable: cannot export the exercises")
        cells = [cell for exercise_id in self.bank.for_chapter(stem) for cell in self.bank.notebook_cells(exercise_id)]
        return cells


def closing_fence(lines: list[str], start: int, fence: str) -> int:
    char, length = fence[0], len(fence)
    for j in range(start + 1, len(lines)):
        stripped = lines[j].strip()
        if stripped and set(stripped) == {char} and len(stripped) >= length:
            return j
    return len(lines)  # unclosed: runs to the end of the cell, as in CommonMark


def split_options(body: list[str]) -> tuple[dict, list[str]]:
    """Directive options: `:key: value` lines at the start, or a `---` YAML block."""
    options: dict = {}
    if body and body[0].strip() == "---":
        end = next((k for k in range(1, len(body)) if body[k].strip() == "---"), None)
        if end is not None:
            options = yaml.safe_load("\n".join(body[1:end])) or {}
            return {str(k): str(v) for k, v in options.items()}, body[end + 1:]
    k = 0
    while k < len(body) and OPTION_LINE.match(body[k]):
        match = OPTION_LINE.match(body[k])
        options[match["key"]] = match["value"]
        k += 1
    return options, body[k:]


def quote(text: str) -> str:
    return "\n".join(f"> {line}" if line.strip() else ">" for line in text.strip().splitlines())


# ---------------------------------------------------------------------------------------------------------
# Notebooks


# The setup: the book's rotlib travels inside every notebook (one download is enough, also offline or on a hosted
# notebook service): its wheel, repacked uncompressed, xz-compressed and base64-encoded (131 KB for 0.2.0, 186 KB
# as the plain wheel's base64), in a collapsed first code cell; the next cell checks which rotlib `import rotlib`
# would load, with the wheel's own rotlib/identity.py (from its metadata, importing none), and if that is not the
# book's rotlib of this version installs it into the kernel's own environment with %pip.
WHEEL_LINE = 100  # characters per line of the base64 text
# Every archive the build writes dates its files here (the zip format's earliest date), so that the same files
# give the same bytes whenever and wherever they are built.
FIXED_DATE = (1980, 1, 1, 0, 0, 0)
FIXED_EPOCH = "315532800"  # FIXED_DATE as SOURCE_DATE_EPOCH, for the wheel's own build


def write_dated(archive: zipfile.ZipFile, name: str, data: bytes | str, external_attr: int = 0o644 << 16) -> None:
    """One file into ``archive``, dated FIXED_DATE, compressed as the archive is."""
    info = zipfile.ZipInfo(name, date_time=FIXED_DATE)
    info.compress_type = archive.compression
    info.external_attr = external_attr
    archive.writestr(info, data)


def wheel_payload(wheel: Path) -> str:
    """The wheel as text: its files in one uncompressed zip (fixed order and dates: the same files give the same
    text), xz-compressed (the files compress together), base64 in lines of WHEEL_LINE characters."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(wheel) as source, zipfile.ZipFile(buffer, "w", zipfile.ZIP_STORED) as stored:
        for name in sorted(source.namelist()):
            write_dated(stored, name, source.read(name), source.getinfo(name).external_attr)
    text = base64.b64encode(lzma.compress(buffer.getvalue(), preset=9 | lzma.PRESET_EXTREME)).decode("ascii")
    return "\n".join(text[i:i + WHEEL_LINE] for i in range(0, len(text), WHEEL_LINE))


def setup_cells(stem: str, wheel: Path, version: str) -> list:
    payload = wheel_payload(wheel)
    kilobytes = round(len(payload) / 1000)
    intro = (f"**{BOOK_TITLE}** — notebook of the chapter *{stem.replace('_', ' ')}*.\n\n"
             "**Setup.** The chapter's code uses `rotlib`, the book's small rotation library, and numpy, sympy, "
             "matplotlib. The next two code cells make sure that `import rotlib` gives *the book's* rotlib, the "
             f"distribution `{identity.DISTRIBUTION}` {version} (the package index has an unrelated package also "
             "imported as `rotlib`). The first, collapsed, is the book's wheel "
             f"`{wheel.name}` written as text ({kilobytes} KB): this notebook is all you need. The second "
             "looks up which rotlib is installed (from its installation metadata, without importing it) and, "
             "when it is missing, another package or another version, installs the book's rotlib from that text "
             "into this kernel's own environment with `%pip` (replacing the other one), with sympy and matplotlib. "
             "It installs nothing when the book's rotlib is already there. Run the cells from the top.")
    data = (f"# @title The book's rotlib: the wheel {wheel.name}, xz-compressed, base64 (used by the next cell)\n"
            f'BOOK_ROTLIB_WHEEL = """\n{payload}\n"""')
    code = f"""# Setup (see above): the book's rotlib {version} in this kernel's environment.
import base64, importlib, lzma, pathlib, sys, tempfile, types, zipfile

version = "{version}"
wheel = pathlib.Path(tempfile.mkdtemp(), "{wheel.name}")
wheel.write_bytes(lzma.decompress(base64.b64decode(BOOK_ROTLIB_WHEEL)))
identity = types.ModuleType("book_rotlib_identity")  # the wheel's own rotlib/identity.py, run without any rotlib
exec(zipfile.ZipFile(wheel).read("rotlib/identity.py"), identity.__dict__)

found = identity.find_rotlib()  # what `import rotlib` would load here, by its metadata (not imported)
if identity.problem(found, version):
    print(identity.problem(found, version), "This cell does that now, in this kernel's environment:", sys.executable)
    others = identity.to_uninstall(found)
    if others:
        %pip uninstall --yes {{others}}
    %pip install --quiet {{wheel}} sympy matplotlib
    importlib.invalidate_caches()
    found = identity.find_rotlib()
    if identity.problem(found, version):
        raise RuntimeError(identity.problem(found, version))
    print("No restart needed (pip's note above): no rotlib had been imported in this kernel.")
print("rotlib:", found.describe())"""
    hidden = {"jupyter": {"source_hidden": True}, "cellView": "form"}  # collapsed in Jupyter, a form in Colab
    return [nbformat.v4.new_markdown_cell(intro), nbformat.v4.new_code_cell(data, metadata=hidden),
            nbformat.v4.new_code_cell(code)]


def clean_code_cell(cell) -> nbformat.NotebookNode:
    return nbformat.v4.new_code_cell(cell["source"])


def convert_chapter(path: Path, labels: Labels, bank, setup: list):
    notebook = jupytext.read(path, fmt="md:myst")
    converter = Converter(path.stem, labels, bank)
    cells = list(setup)
    setup_done = False
    for cell in notebook.cells:
        if cell["cell_type"] == "code":
            cells.append(clean_code_cell(cell))
            continue
        if cell["cell_type"] == "raw":
            continue
        for piece in converter.markdown(cell["source"]):
            if isinstance(piece, str):
                if piece.strip():
                    cells.append(nbformat.v4.new_markdown_cell(piece.strip("\n")))
                continue
            if not setup_done:
                cells.extend(bank.notebook_setup_cells())
                setup_done = True
            cells.extend(piece[1])
    clean = nbformat.v4.new_notebook(cells=[fresh_cell(cell) for cell in cells])
    clean.metadata = {
        "kernelspec": {"display_name": "Python 3", "language": "python", "name": "python3"},
        "language_info": {"name": "python"},
        "rotlib": {"chapter": path.stem, "variant": 0},
    }
    nbformat.validate(clean)
    return clean


def fresh_cell(cell):
    """A copy without ids/outputs/metadata from elsewhere (nbformat assigns new ids); only the collapsed state of the
    wheel's cell stays."""
    source = cell["source"] if isinstance(cell["source"], str) else "".join(cell["source"])
    if cell["cell_type"] == "code":
        kept = {key: value for key, value in cell.get("metadata", {}).items() if key in ("jupyter", "cellView")}
        return nbformat.v4.new_code_cell(source, metadata=kept)
    return nbformat.v4.new_markdown_cell(source)


def checkout_wheel() -> Path:
    """A wheel of this checkout, built once per process into a temporary folder (for notebooks without a site)."""
    global _CHECKOUT_WHEEL
    if _CHECKOUT_WHEEL is None or not _CHECKOUT_WHEEL.is_file():
        _CHECKOUT_WHEEL = build_wheel(Path(tempfile.mkdtemp(prefix="rotlib-notebook-wheel-")))
    return _CHECKOUT_WHEEL


_CHECKOUT_WHEEL: Path | None = None


def export_notebooks(out: Path, wheel: Path | None = None) -> list[Path]:
    """Write one clean notebook per chapter into ``out``, each carrying ``wheel`` (default: one built from this
    checkout); return the paths."""
    bank = exercises.load_exercise_bank()
    chapters = chapter_files()
    labels = Labels(chapters)
    wheel = wheel or checkout_wheel()
    version = wheel.name.split("-")[1]
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for path in chapters:
        notebook = convert_chapter(path, labels, bank, setup_cells(path.stem, wheel, version))
        for index, cell in enumerate(notebook.cells):
            cell.id = f"{path.stem}-{index}"  # (nbformat would draw random ones: a new notebook at every build)
        target = out / f"{path.stem}.ipynb"
        nbformat.write(notebook, target)
        written.append(target)
    return written


def build_wheel(target_dir: Path) -> Path:
    """`pip wheel --no-deps` of a clean copy of the project (no build artefacts in the work tree)."""
    name = Path(downloads.wheel_path()).name
    with tempfile.TemporaryDirectory(prefix="rotlib-wheel-") as tmp:
        source = Path(tmp) / "src"
        source.mkdir()
        for item in ("pyproject.toml", "README.md"):
            shutil.copy(ROOT / item, source / item)
        shutil.copytree(ROOT / "rotlib", source / "rotlib", ignore=shutil.ignore_patterns("__pycache__", "*.pyc"),
                        copy_function=shutil.copy)
        environment = {**os.environ, "SOURCE_DATE_EPOCH": FIXED_EPOCH}  # the wheel's files dated FIXED_DATE
        command = [sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", str(source), "-w", str(Path(tmp) / "dist")]
        # The venv's own setuptools first (no download); a Python without one gets an isolated build env.
        if subprocess.run(command + ["--no-build-isolation"], capture_output=True, env=environment).returncode != 0:
            subprocess.run(command, check=True, capture_output=True, env=environment)
        target_dir.mkdir(parents=True, exist_ok=True)
        for stale in [*target_dir.glob("rotlib-*.whl"), *target_dir.glob(identity.wheel_name("*"))]:
            if stale.name != name:  # the wheel of an earlier version or name: the site serves one
                stale.unlink()
        shutil.copy2(Path(tmp) / "dist" / name, target_dir / name)
    return target_dir / name


def zip_readme(wheel_name: str) -> str:
    return (f"{BOOK_TITLE}: the chapters as Jupyter notebooks.\n\n"
            "Each notebook carries the book's rotlib: its setup cell installs it into the kernel's environment\n"
            "when it is missing (or another package named rotlib is installed). To install it by hand, in this folder:\n"
            f"    python -m pip install {wheel_name} sympy matplotlib jupyterlab\n"
            "then `jupyter lab` and open a chapter. Exercises: type your answer into `answer = ...` and run the\n"
            "check(...) line.\n")


def build_site_downloads(site: Path, wheel: bool = True) -> dict[str, Path]:
    notebook_dir = site / downloads.NOTEBOOK_DIR
    shutil.rmtree(notebook_dir, ignore_errors=True)
    wheel_file = site / downloads.wheel_path()
    if wheel:
        build_wheel(wheel_file.parent)
    notebooks = export_notebooks(notebook_dir, wheel_file if wheel_file.is_file() else None)
    for notebook in notebooks:
        downloads.file_url_copy(notebook)  # (for a page opened from file://)
    archive = site / downloads.ZIP_PATH
    with zipfile.ZipFile(archive, "w", zipfile.ZIP_DEFLATED) as zf:
        write_dated(zf, "rotations-notebooks/README.txt", zip_readme(wheel_file.name))
        for path in notebooks + ([wheel_file] if wheel_file.is_file() else []):
            write_dated(zf, f"rotations-notebooks/{path.name}", path.read_bytes())
    return {"notebooks": notebook_dir, "zip": archive, "wheel": wheel_file}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--site", type=Path, default=ROOT / "_build" / "html")
    parser.add_argument("--out", type=Path, default=None)
    parser.add_argument("--no-wheel", action="store_true")
    args = parser.parse_args(argv)
    if args.out is not None:
        for path in export_notebooks(args.out):
            print(path)
        return 0
    for kind, path in build_site_downloads(args.site, wheel=not args.no_wheel).items():
        print(f"{kind}: {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
