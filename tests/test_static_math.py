"""Build-time math (_ext/static_math.py with tools/render_math.js): on small hand-written pages."""
from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "_ext"))
import static_math  # noqa: E402

HEAD = ('<head>\n    <script>window.MathJax = {"tex": {"tags": "ams"}}</script>\n'
        '    <script defer="defer" src="../_static/mathjax/startup.js"></script>\n</head>')


def page_with(*bodies: str) -> str:
    return HEAD + "<body>" + "".join(bodies) + "</body>"


def inline(tex: str) -> str:
    return f'<span class="math notranslate nohighlight">\\({tex}\\)</span>'


def display(tex: str, label: str = "") -> str:
    eqno = f'<span class="eqno">(1)<a class="headerlink" href="#{label}">#</a></span>' if label else ""
    return f'<div class="math notranslate nohighlight" id="{label}">\n{eqno}\\[\n{tex}\n\\]</div>'


def mathml(text: str) -> list[str]:
    return [re.sub(r"\s+", "", m) for m in re.findall(r"<mjx-assistive-mml[^>]*>(.*?)</mjx-assistive-mml>", text, re.S)]


def render_pages(tmp_path: Path, pages: dict[str, str]) -> dict[str, str]:
    site = tmp_path / "site"
    for name, text in pages.items():
        (site / name).parent.mkdir(parents=True, exist_ok=True)
        (site / name).write_text(text)
    out = static_math.render_site_math({site / n: t for n, t in pages.items()}, site, {"tags": "ams"},
                                       tmp_path / "record.json")
    for path, text in out.items():
        path.write_text(text)
    return {path.relative_to(site).as_posix(): text for path, text in out.items()}


def test_formulas_become_markup_with_mathml_and_the_page_loads_no_engine(tmp_path):
    out = render_pages(tmp_path, {"chapters/a.html": page_with(
        "<p>", inline(r"a &lt; b"), " and ", inline(r"\frac{1}{2}"), "</p>", display(r"\theta^2", "eq-x"))})
    text = out["chapters/a.html"]
    assert "window.MathJax" not in text and "startup.js" not in text
    assert '<link rel="stylesheet" type="text/css" href="../_static/mathjax/chtml.css" />' in text
    assert re.search(r'<link rel="preload" as="font"[^>]*href="\.\./_static/mathjax/woff-v2/MathJax_Main-Regular\.woff"',
                     text)
    assert mathml(text) == [
        '<mathxmlns="http://www.w3.org/1998/Math/MathML"><mi>a</mi><mo>&lt;</mo><mi>b</mi></math>',
        '<mathxmlns="http://www.w3.org/1998/Math/MathML"><mfrac><mn>1</mn><mn>2</mn></mfrac></math>',
        '<mathxmlns="http://www.w3.org/1998/Math/MathML"display="block"><msup><mi>\u03b8</mi><mn>2</mn></msup></math>',
    ]
    assert '<span class="eqno">(1)' in text and '<mjx-container class="MathJax" jax="CHTML" display="true"' in text
    assert r"\(" not in text and r"\[" not in text


def test_stylesheet_holds_the_glyphs_used_and_its_fonts_exist(tmp_path):
    render_pages(tmp_path, {"p.html": page_with(inline(r"\mathbb{R}^3 \ni \boldsymbol{\omega}"))})
    mathjax = tmp_path / "site" / "_static" / "mathjax"
    css = (mathjax / "chtml.css").read_text()
    assert ".mjx-c211D.TEX-A" in css or "mjx-c.mjx-c211D.TEX-A" in css  # the double-struck R, from AMS
    assert "font-size: calc(1ex / 0.442)" in css  # formulas match the x-height of the text around them
    for font in re.findall(r'url\("([^"]+\.woff)"\)', css):
        assert (mathjax / font).is_file(), font


def test_fonts_keep_exactly_the_glyphs_the_stylesheet_draws(tmp_path):
    from fontTools.ttLib import TTFont

    render_pages(tmp_path, {"p.html": page_with(inline(r"\mathbb{R}^3 \ni \boldsymbol{\omega} = \hat{x} \times y"),
                                                display(r"\left[\begin{matrix}a\\b\\c\\d\end{matrix}\right]"))})
    mathjax = tmp_path / "site" / "_static" / "mathjax"
    css = (mathjax / "chtml.css").read_text()
    drawn = static_math.characters_drawn(css)
    assert {ord("R"), ord("a"), ord("="), ord("^")} <= drawn  # "^": the glyph of the hat accent
    source = static_math.mathjax_source() / "output" / "chtml" / "fonts" / "woff-v2"
    written = sorted((mathjax / "woff-v2").glob("*.woff"))
    assert {path.name for path in written} >= {"MathJax_Main-Regular.woff", "MathJax_AMS-Regular.woff",
                                                "MathJax_Size4-Regular.woff", "MathJax_Zero.woff"}
    for path in written:
        original = set(TTFont(source / path.name).getBestCmap() or {})
        kept = set(TTFont(path).getBestCmap() or {})
        if path.name == static_math.WHOLE_FONT:
            assert kept == original
        else:
            assert kept >= original & drawn, (path.name, (original & drawn) - kept)  # no glyph the math draws is lost
            # the rest is dropped (a few stay as parts of kept glyphs, such as a space or a composite's base)
            assert len(kept - drawn) <= 4, (path.name, kept - drawn)
            assert path.stat().st_size < (source / path.name).stat().st_size, path.name


def test_a_formula_mathjax_cannot_read_fails_the_build_naming_it(tmp_path):
    with pytest.raises(static_math.MathError, match=r"\\rotatez.*Undefined control sequence"):
        render_pages(tmp_path, {"p.html": page_with(inline(r"x"), inline(r"\rotatez{x}"))})
    with pytest.raises(static_math.MathError, match="Missing close brace"):
        render_pages(tmp_path, {"p.html": page_with(inline(r"\frac{1}{2"))})


def test_math_in_a_form_it_does_not_know_is_an_error_not_left_as_tex(tmp_path):
    with pytest.raises(static_math.MathError, match="p.html: a math element"):
        render_pages(tmp_path, {"p.html": page_with('<span class="math notranslate nohighlight">$x$</span>')})


def test_an_incremental_build_keeps_the_glyphs_of_pages_it_did_not_rewrite(tmp_path):
    render_pages(tmp_path, {"a.html": page_with(inline(r"\mathfrak{so}")), "b.html": page_with(inline("y"))})
    css = lambda: (tmp_path / "site" / "_static" / "mathjax" / "chtml.css").read_text()  # noqa: E731
    assert "TEX-FR" in css()
    already = (tmp_path / "site" / "a.html").read_text()  # rendered: no TeX left in it
    out = render_pages(tmp_path, {"a.html": already, "b.html": page_with(inline("z"))})
    assert out["a.html"] == already and "TEX-FR" in css()  # a's fraktur glyphs are still styled
    (tmp_path / "record.json").unlink()
    with pytest.raises(static_math.MathError, match="build anew"):
        render_pages(tmp_path, {"a.html": already})
