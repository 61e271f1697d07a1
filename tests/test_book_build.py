"""The book builds (every chapter executed, warnings are errors), and what the build puts in the site:
exercise blocks with the bank's specs, download links, self-hosted MathJax, nothing that names an outside
script. Small throw-away books check that a failing cell or a warning fails the build and that launch
buttons open the clean notebooks."""
from __future__ import annotations

import html
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import PROCESS_CEILING_S, ROOT, chapter_stems, copy_project

pytestmark = pytest.mark.book

OUTSIDE_RESOURCE = re.compile(
    r"<(?:script|link|img|iframe|source|audio|video|embed)\b[^>]*\b(?:src|href)\s*=\s*[\"']?(?:https?:)?//[^\"'\s>]+"
    r"|url\(\s*[\"']?(?:https?:)?//|@import\s+[\"']?(?:https?:)?//"
    r"|unpkg\.com|cdn\.jsdelivr|cdnjs\.|googleapis|googletagmanager|plausible\.io|thebe",
    re.I)


def page(built_book, stem: str) -> str:
    return (built_book.site / "chapters" / f"{stem}.html").read_text()


def test_every_chapter_has_a_page(built_book):
    missing = [s for s in chapter_stems() if not (built_book.site / "chapters" / f"{s}.html").is_file()]
    assert missing == []
    assert (built_book.site / "index.html").is_file()


def test_no_page_names_an_outside_resource(built_book):
    """No script, style, font or image from outside, and not even a configuration naming a CDN."""
    offenders = {}
    for path in sorted(built_book.site.rglob("*.html")):
        hits = OUTSIDE_RESOURCE.findall(path.read_text(errors="replace"))
        if hits:
            offenders[str(path.relative_to(built_book.site))] = hits[:3]
    assert offenders == {}, offenders
    for css in built_book.site.joinpath("_static").rglob("*.css"):
        assert not re.search(r"url\(\s*[\"']?(?:https?:)?//|@import\s+[\"']?(?:https?:)?//", css.read_text(errors="replace")), css


def test_a_page_waits_for_one_stylesheet_and_no_script_before_it_is_drawn(built_book):
    """Each page's head links one stylesheet (the theme's, the extensions' and the book's, bundled in their
    order, their @imports inlined), and no external script in the head stops the parser (all are deferred),
    except on the search page (_ext/page_assets.py)."""
    checked = 0
    for path in sorted(built_book.site.rglob("*.html")):
        if "_static" in path.parts or path.name in ("search.html", "index.html"):
            continue
        text = path.read_text(encoding="utf-8")
        head = text[:text.index("</head>")]
        links = re.findall(r'<link rel="stylesheet"[^>]*href="([^"]+)"', head)
        name = path.relative_to(built_book.site)
        assert len(links) == 1 and "rotlib-styles-" in links[0], f"{name}: {links}"
        bundle = (path.parent / links[0]).resolve()
        css = bundle.read_text(encoding="utf-8")
        assert "@import" not in css, f"{bundle.name}: an @import left (a request the first paint would wait for)"
        for url in set(re.findall(r'url\("([^"]+)"\)', css)):
            assert url.startswith("data:") or (bundle.parent / url).is_file(), f"{bundle.name}: {url} is not there"
        for source in stylesheets_of(text):
            assert (built_book.site / source).is_file(), f"{name}: bundles {source}, which is not in the site"
            original = (built_book.site / source).read_text(encoding="utf-8")
            if not re.search(r"url\(|@import|@charset", original):  # taken in as it is: the file as it ends up
                assert original in css, f"{bundle.name}: holds another version of {source}"
        blocking = [tag for tag in re.findall(r"<script\b[^>]*\bsrc=[^>]*>", head)
                    if not re.search(r"\b(?:defer|async)\b|type=\"module\"", tag)]
        assert blocking == [], f"{name}: scripts that stop the parser: {blocking}"
        checked += 1
    assert checked > 20


def test_math_is_rendered_in_the_pages(built_book):
    """Every formula of every page is MathJax's SVG, made at build time (its MathML copy for screen readers
    included); each glyph a page draws is defined in the page; no page loads a TeX engine or a math font."""
    pages = [path for path in built_book.site.rglob("*.html") if "_static" not in path.parts]
    rendered = 0
    for path in pages:
        text = path.read_text(encoding="utf-8")
        name = path.relative_to(built_book.site)
        assert "window.MathJax" not in text and "mathjax/startup.js" not in text, f"{name}: loads MathJax"
        elements = re.findall(r'<(?:span|div) class="[^"]*\bmath notranslate nohighlight"[^>]*>\s*'
                              r'(?:<span class="eqno">.*?</span>)?\s*(.{0,80})', text, re.S)
        left = [start for start in elements if not re.match(r'<mjx-container class="MathJax( rotlib-fit[\w-]*)?" jax="SVG"', start)]
        assert left == [], f"{name}: math left as TeX or not SVG: {left[:3]}"
        assert text.count("<mjx-assistive-mml") == text.count("<mjx-container"), f"{name}: math without MathML"
        if elements:
            assert "_static/mathjax/math.css" in stylesheets_of(text), f"{name}: math but no math stylesheet"
            defined = set(re.findall(r'<path id="(MJX-[^"]+)"', text))
            drawn = set(re.findall(r'<use\b[^>]*? href="#([^"]+)"', text))
            assert drawn and drawn <= defined, f"{name}: glyphs drawn but not defined: {sorted(drawn - defined)[:5]}"
        rendered += len(elements)
    assert rendered > 3000  # the book's ~4000 formulas: the check above is not vacuous
    mathjax = built_book.site / "_static" / "mathjax"
    assert [path.name for path in mathjax.iterdir()] == ["math.css"]  # no engine, no component, no font


def stylesheets_of(text: str) -> list[str]:
    """The stylesheets a page's head links, as files of the site (a bundle lists its sources)."""
    head = text[:text.index("</head>")]
    sources = re.findall(r'<link rel="stylesheet"[^>]*data-sources="([^"]*)"', head)
    return [source for listed in sources for source in listed.split()]


def test_rendered_formula_says_what_its_tex_says(built_book):
    """Independent check of one rendering: the quaternion's definition, as MathML, reads q = w + x i + ..."""
    text = page(built_book, "quaternions")
    block = re.search(r'id="equation-eq-quaternion".*?<mjx-assistive-mml[^>]*>(.*?)</mjx-assistive-mml>', text, re.S)
    assert block, "the equation eq-quaternion is not rendered"
    mathml = re.sub(r"\s+", "", block.group(1))
    assert mathml.startswith('<mathxmlns="http://www.w3.org/1998/Math/MathML"display="block"><mi>q</mi><mo>=</mo>'
                             '<mi>w</mi><mo>+</mo><mi>x</mi>'), mathml[:200]
    assert "<mo>\u2208</mo>" in mathml, mathml  # ... in
    assert '<mi mathvariant="double-struck">R</mi>' in block.group(1), mathml  # the reals


def answer_data(built_book, stem: str) -> dict:
    """The answer data a chapter page loads at its first Check (``window.rotlibAnswers`` entries)."""
    text = (built_book.site / "_static" / "rotlib-answers" / f"chapters--{stem}.js").read_text()
    match = re.search(r"Object\.assign\(window\.rotlibAnswers, (.*)\);\s*$", text, re.S)
    assert match, f"{stem}: unexpected answer data file"
    return json.loads(match.group(1))


def test_exercise_blocks_carry_the_bank_specs(built_book):
    bank = pytest.importorskip("rotlib.exercises", reason="the exercise bank is not importable yet")
    found = 0
    for stem in chapter_stems():
        text = page(built_book, stem)
        directive = "{rotlib-exercises}" in (ROOT / "chapters" / f"{stem}.md").read_text()
        assert "Exercises unavailable" not in text
        blocks = re.findall(r'<div class="rotlib-exercise[^"]*" id="exercise-([\w-]+)"', text)
        if not directive:
            assert blocks == []
            continue
        assert blocks == bank.for_chapter(stem), f"{stem}: exercise blocks on the page"
        assert "Self-assessment" in text
        for exercise_id in blocks:
            start = text.index(f'id="exercise-{exercise_id}"')
            end = text.find('<div class="rotlib-exercise', start + 1)
            block = text[start:end if end > 0 else len(text)]
            seeds = [int(seed) for seed in re.findall(r'class="rotlib-variant-data" data-seed="(\d+)" hidden>', block)]
            assert seeds == list(bank.variants(exercise_id)), exercise_id
            assert '"reference"' not in block and "rotlib-spec" not in block  # answer data loads on demand
            answers = answer_data(built_book, stem)
            for seed in seeds:
                spec = answers[f"{exercise_id}/{seed}"]
                assert spec == json.loads(json.dumps(bank.web_spec(exercise_id, seed))), exercise_id
                found += 1
            specs = seeds
            assert f'check("{exercise_id}"' in html.unescape(re.sub(r"<[^>]+>", "", block)), exercise_id
            assert block.count("<details class=\"rotlib-solution\">") == len(specs)
            assert ("rotlib-new-variant" in block) == (len(specs) > 1)
    assert found > 0 or not any("{rotlib-exercises}" in (ROOT / "chapters" / f"{s}.md").read_text()
                                for s in chapter_stems())


def test_download_links_and_files(built_book):
    for stem in chapter_stems():
        text = page(built_book, stem)
        assert f'href="../_downloads/notebooks/{stem}.ipynb"' in text, f"{stem}: no notebook link"
        notebook = json.loads((built_book.site / "_downloads" / "notebooks" / f"{stem}.ipynb").read_text())
        assert notebook["metadata"]["rotlib"]["chapter"] == stem
    start = page(built_book, chapter_stems()[0])
    for target in ("_downloads/notebooks.zip", "_downloads/book.pdf", "_downloads/rotations_rotlib-"):
        assert f'href="../{target}' in start, f"start page: no link to {target}"
    import zipfile

    with zipfile.ZipFile(built_book.site / "_downloads" / "notebooks.zip") as archive:
        names = {Path(n).name for n in archive.namelist()}
    assert {f"{s}.ipynb" for s in chapter_stems()} <= names
    assert any(n.startswith("rotations_rotlib-") and n.endswith(".whl") for n in names)


# ---------------------------------------------------------------------------------------------------------
# Throw-away one-page books


TINY_TOC = "format: jb-book\nroot: chapters/intro\n"
PAGE_HEAD = """---
jupytext:
  text_representation: {extension: .md, format_name: myst}
kernelspec: {display_name: Python 3, language: python, name: python3}
---

(intro)=
# A tiny book

"""


@pytest.fixture(scope="module")
def tiny_book(tmp_path_factory) -> Path:
    project = copy_project(tmp_path_factory.mktemp("tiny") / "book", extra_ignore=("chapters",))
    (project / "chapters").mkdir()
    (project / "_toc.yml").write_text(TINY_TOC)
    return project


def build_tiny(project: Path, body: str, config_extra: str = "") -> subprocess.CompletedProcess:
    (project / "chapters" / "intro.md").write_text(PAGE_HEAD + body)
    config = (ROOT / "_config.yml").read_text()
    (project / "_config.yml").write_text(config + config_extra)
    return subprocess.run([sys.executable, "tools/build_book.py", "--no-downloads"], cwd=project,
                          capture_output=True, text=True, timeout=PROCESS_CEILING_S)


def test_failing_cell_fails_the_build(tiny_book):
    result = build_tiny(tiny_book, "```{code-cell} python\nraise ValueError('broken chapter')\n```\n")
    assert result.returncode != 0
    assert "broken chapter" in result.stdout + result.stderr


def test_warning_fails_the_build(tiny_book):
    result = build_tiny(tiny_book, "See {ref}`no-such-label`.\n\n```{code-cell} python\n1 + 1\n```\n")
    assert result.returncode != 0
    assert "no-such-label" in result.stdout + result.stderr


def test_unknown_exercise_chapter_fails_the_build(tiny_book):
    result = build_tiny(tiny_book, "```{rotlib-exercises} no_such_chapter\n```\n")
    assert result.returncode != 0
    assert "no_such_chapter" in result.stdout + result.stderr


def test_a_changed_script_reaches_the_site_when_no_page_changed(tiny_book):
    """Sphinx copies static files only when it writes a page; a rebuild after editing only a script must still
    publish it, and every page must link the new version (its ``?v=`` checksum)."""
    first = build_tiny(tiny_book, "Some text.\n")
    assert first.returncode == 0, first.stdout[-3000:] + first.stderr[-3000:]
    script = tiny_book / "_static" / "rotlib-site.js"
    site_copy = tiny_book / "_build" / "html" / "_static" / "rotlib-site.js"
    page = tiny_book / "_build" / "html" / "chapters" / "intro.html"
    linked_before = re.search(r'rotlib-site\.js\?v=(\w+)', page.read_text()).group(1)
    script.write_text(script.read_text() + "\n/* a later edit */\n")

    def rebuild() -> subprocess.CompletedProcess:  # no source touched: no document is out of date
        result = subprocess.run([sys.executable, "tools/build_book.py", "--no-downloads"], cwd=tiny_book,
                                capture_output=True, text=True, timeout=PROCESS_CEILING_S)
        assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
        return result

    rebuild()
    assert site_copy.read_text() == script.read_text()
    assert re.search(r'rotlib-site\.js\?v=(\w+)', page.read_text()).group(1) != linked_before
    assert "no targets are out of date" in re.sub(r"\x1b\[[0-9;]*m", "", rebuild().stdout)  # and then, nothing
    (tiny_book / "_static" / ".cache").mkdir()
    (tiny_book / "_static" / ".cache" / "backup.js").write_text("// Sphinx never copies a hidden path\n")
    assert "every page is written again" not in rebuild().stdout  # nor for a file Sphinx's copy leaves out


def test_exercises_degrade_clearly_without_the_bank(tmp_path):
    """Before rotlib.exercises existed the directive said so on the page (and only then)."""
    project = copy_project(tmp_path / "book", extra_ignore=("chapters", "exercises"))
    # What Python says of a package that does not exist yet (an editable install of the real checkout would
    # still find the real bank if the folder were merely missing from this copy).
    (project / "rotlib" / "exercises").mkdir()
    (project / "rotlib" / "exercises" / "__init__.py").write_text(
        "raise ModuleNotFoundError(\"No module named 'rotlib.exercises'\", name='rotlib.exercises')\n")
    (project / "chapters").mkdir()
    (project / "_toc.yml").write_text(TINY_TOC)
    result = build_tiny(project, "## Exercises\n\n```{rotlib-exercises} rotation_matrices\n```\n")
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    text = (project / "_build" / "html" / "chapters" / "intro.html").read_text()
    assert "Exercises unavailable" in text and "rotlib.exercises" in text
    assert "rotlib-exercise " not in text and "rotlib-spec" not in text


def test_a_broken_bank_is_an_error_not_a_missing_one(monkeypatch):
    """Only a missing rotlib.exercises degrades; a bank that fails on one of its own imports raises."""
    sys.path.insert(0, str(ROOT / "_ext"))
    import exercises

    monkeypatch.setitem(sys.modules, "rotlib.exercises", None)  # import now fails as if it did not exist
    assert exercises.load_exercise_bank() is None
    broken = ModuleNotFoundError("No module named 'yaml_of_the_bank'", name="yaml_of_the_bank")

    def failing_import(name, *args, **kwargs):
        if name == "rotlib.exercises":
            raise broken
        return real_import(name, *args, **kwargs)

    import builtins

    real_import = builtins.__import__
    monkeypatch.delitem(sys.modules, "rotlib.exercises")
    monkeypatch.setattr(builtins, "__import__", failing_import)
    with pytest.raises(ModuleNotFoundError, match="yaml_of_the_bank"):
        exercises.load_exercise_bank()


def test_launch_buttons_open_the_clean_notebooks(tiny_book):
    config = ("\nrepository:\n  url: https://github.com/example-org/rotations-book\n  branch: main\n"
              "launch_buttons:\n  colab_url: https://colab.research.google.com\n  binderhub_url: https://mybinder.org\n"
              "  notebook_interface: classic\n  thebe: false\n")
    result = build_tiny(tiny_book, "Some text.\n\n```{code-cell} python\n1 + 1\n```\n", config)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    text = (tiny_book / "_build" / "html" / "chapters" / "intro.html").read_text()
    launch = [html.unescape(u) for u in re.findall(r'href="(https://(?:colab|mybinder)[^"]+)"', text)]
    assert launch, "no launch buttons although repository.url and colab/binder URLs are set"
    for url in launch:
        assert "notebooks/intro.ipynb" in url and "chapters/intro.md" not in url, url
    assert any(u.startswith("https://colab.research.google.com/github/example-org/rotations-book/blob/main/"
                            "notebooks/intro.ipynb") for u in launch), launch


def test_served_wheel_installs_and_imports(built_book, tmp_path):
    """The wheel on the site is what a notebook reader installs: it must hold rotlib and its exercise bank."""
    [wheel] = built_book.site.joinpath("_downloads").glob("rotations_rotlib-*-py3-none-any.whl")
    target = tmp_path / "site-packages"
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-index", "--target",
                    str(target), str(wheel)], check=True, capture_output=True)
    probe = ("import rotlib, rotlib.exercises, numpy as np; "
             "assert np.allclose(rotlib.rot_z(np.pi / 2) @ [1, 0, 0], [0, 1, 0]); "
             "assert rotlib.exercises.ids(); print(rotlib.__file__)")
    result = subprocess.run([sys.executable, "-I", "-c", f"import sys; sys.path.insert(0, {str(target)!r}); {probe}"],
                            cwd=tmp_path, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.strip().startswith(str(target)), result.stdout


def test_a_table_keeps_the_column_widths_its_chapter_gives(built_book):
    """Conventions' table gives ``:widths: 20 80`` (it is on the first screen: columns sized by their content
    re-balance when the last rows are parsed, a layout shift); the page carries them, and a table without given
    widths stays sized by its content (_ext/table_widths.py)."""
    tables = re.findall(r"<table[^>]*>(.*?)</table>", page(built_book, "conventions"), re.S)
    widths = [[float(w) for w in re.findall(r"<col style=\"width: ([\d.]+)%\"", table)] for table in tables]
    assert widths[0] == [20, 80], widths
    assert all(w == [] for w in widths[1:]), widths  # the libraries' table: no widths given, none written
