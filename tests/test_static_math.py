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
    out = static_math.render_site_math({site / n: t for n, t in pages.items()}, site, {"tags": "ams"})
    for path, text in out.items():
        path.write_text(text)
    return {path.relative_to(site).as_posix(): text for path, text in out.items()}


def glyph_definitions(text: str) -> dict[str, str]:
    cache = re.search(r'<body><svg id="rotlib-math-glyphs" style="display: none" aria-hidden="true"><defs>(.*?)</defs>'
                      r'</svg>', text, re.S)
    assert cache, "the glyphs are not defined at the start of the body"
    return dict(re.findall(r'<path id="([^"]+)" d="([^"]+)"></path>', cache.group(1)))


def test_formulas_become_markup_with_mathml_and_the_page_loads_no_engine(tmp_path):
    out = render_pages(tmp_path, {"chapters/a.html": page_with(
        "<p>", inline(r"a &lt; b"), " and ", inline(r"\frac{1}{2}"), "</p>", display(r"\theta^2", "eq-x"))})
    text = out["chapters/a.html"]
    assert "window.MathJax" not in text and "startup.js" not in text
    assert '<link rel="stylesheet" type="text/css" href="../_static/mathjax/math.css" />' in text
    assert "woff" not in text  # drawn with paths: no web font
    assert mathml(text) == [
        '<mathxmlns="http://www.w3.org/1998/Math/MathML"><mi>a</mi><mo>&lt;</mo><mi>b</mi></math>',
        '<mathxmlns="http://www.w3.org/1998/Math/MathML"><mfrac><mn>1</mn><mn>2</mn></mfrac></math>',
        '<mathxmlns="http://www.w3.org/1998/Math/MathML"display="block"><msup><mi>\u03b8</mi><mn>2</mn></msup></math>',
    ]
    assert '<span class="eqno">(1)' in text and re.search(r'<mjx-container class="MathJax" jax="SVG"[^>]* display="true"', text)
    assert r"\(" not in text and r"\[" not in text
    # drawn in the text colour (each drawing: "a < b" is two pieces, that may wrap at the <)
    assert text.count('role="img"') == text.count('aria-hidden="true"><g stroke="currentColor" fill="currentColor"') >= 3


def test_each_page_defines_exactly_the_glyphs_it_draws(tmp_path):
    out = render_pages(tmp_path, {"a.html": page_with(inline(r"\mathbb{R}^3 \ni \boldsymbol{\omega}")),
                                  "b.html": page_with(display(r"\left[\begin{matrix}a\\b\\c\\d\end{matrix}\right]")),
                                  "c.html": page_with("<p>no math</p>")})
    for name in ("a.html", "b.html"):
        defined = glyph_definitions(out[name])
        used = re.findall(r'<use\b[^>]*? href="#([^"]+)"', out[name])
        assert used and set(used) == set(defined), name  # each glyph drawn is defined, and nothing more
        assert len(re.findall(r'<path id=', out[name])) == len(defined)  # once
    # MathJax 4's font variants (New Computer Modern, NCM): the double-struck R (DS), the bold italic omega (BI);
    # the tall bracket of b is built from pieces (upper, extension and lower corner: U+23A1..23A3), not [ itself
    assert {"MJX-NCM-DS-211D", "MJX-NCM-BI-1D74E"} <= set(glyph_definitions(out["a.html"]))
    assert {"MJX-NCM-N-23A1", "MJX-NCM-N-23A2", "MJX-NCM-N-23A3"} <= set(glyph_definitions(out["b.html"]))
    assert "MJX-NCM-N-5B" not in glyph_definitions(out["b.html"])
    assert "rotlib-math-glyphs" not in out["c.html"]  # a page without math carries no glyphs
    for attribute in ("xlink", "data-c=", "data-latex"):  # only what the browser needs
        assert attribute not in out["a.html"]


def test_the_stylesheet_styles_svg_math_and_its_glyph_stroke(tmp_path):
    render_pages(tmp_path, {"p.html": page_with(inline("x"))})
    css = (tmp_path / "site" / "_static" / "mathjax" / "math.css").read_text()
    assert 'mjx-container[jax="SVG"]' in css and "mjx-assistive-mml" in css
    assert re.search(r'mjx-container\[jax="SVG"\] use \{\s*stroke-width: 3;', css)  # glyphs thickened as MathJax does
    assert [p.name for p in (tmp_path / "site" / "_static" / "mathjax").iterdir()] == ["math.css"]


def test_the_printed_book_gets_chtml_with_its_fonts(tmp_path):
    """The singlehtml build that is printed to PDF: CHTML drawn with MathJax's fonts (a PDF embeds a font once,
    an SVG path each time it is drawn), no glyph paths in the page, each font the stylesheet names in place."""
    site = tmp_path / "site"
    site.mkdir()
    page = site / "book.html"
    out = static_math.render_site_math({page: page_with(inline(r"\mathbb{R}^3 \ni \omega"))}, site, {}, "chtml")[page]
    assert '<mjx-container class="MathJax" jax="CHTML"' in out and "rotlib-math-glyphs" not in out
    assert len(mathml(out)) == 1
    mathjax = site / "_static" / "mathjax"
    css = (mathjax / "math.css").read_text()
    assert "font-size: calc(1ex / 0.442)" in css  # formulas match the x-height of the text around them
    fonts = re.findall(r'url\("([^"]+\.woff)"\)', css)
    assert "woff-v2/MathJax_AMS-Regular.woff" in fonts and all((mathjax / font).is_file() for font in fonts)
    with pytest.raises(ValueError, match="output must be"):
        static_math.render_site_math({page: page_with(inline("x"))}, site, {}, "png")


def test_a_formula_mathjax_cannot_read_fails_the_build_naming_it(tmp_path):
    with pytest.raises(static_math.MathError, match=r"\\rotatez.*Undefined control sequence"):
        render_pages(tmp_path, {"p.html": page_with(inline(r"x"), inline(r"\rotatez{x}"))})
    with pytest.raises(static_math.MathError, match="Missing close brace"):
        render_pages(tmp_path, {"p.html": page_with(inline(r"\frac{1}{2"))})


def test_math_in_a_form_it_does_not_know_is_an_error_not_left_as_tex(tmp_path):
    with pytest.raises(static_math.MathError, match="p.html: a math element"):
        render_pages(tmp_path, {"p.html": page_with('<span class="math notranslate nohighlight">$x$</span>')})


def test_an_incremental_build_leaves_rendered_pages_as_they_are(tmp_path):
    render_pages(tmp_path, {"a.html": page_with(inline(r"\mathfrak{so}")), "b.html": page_with(inline("y"))})
    already = (tmp_path / "site" / "a.html").read_text()  # rendered: no TeX left in it, its glyphs in it
    out = render_pages(tmp_path, {"a.html": already, "b.html": page_with(inline("z"))})
    assert out["a.html"] == already and already.count("rotlib-math-glyphs") == 1
    assert "MJX-NCM-I-1D467" in glyph_definitions(out["b.html"])  # z, rendered anew
    with pytest.raises(static_math.MathError, match="rendered math and TeX"):
        render_pages(tmp_path, {"a.html": already.replace("</body>", inline("w") + "</body>")})


def drawings(text: str) -> list[str]:
    """The SVG drawings of a page's first formula: their data-fit levels ("" for a formula drawn once)."""
    container = re.search(r"<mjx-container.*?</mjx-container>", text, re.S).group(0)
    return [re.search(r'data-fit="(\d)"', svg).group(1) if "data-fit" in svg else ""
            for svg in re.findall(r'<svg\b[^>]*role="img"[^>]*>', container)]


def test_a_long_inline_formula_breaks_like_text_at_its_relations_and_operators(tmp_path):
    tex = r"pq = (ae - bf - cg - dh) + (af + be + ch - dg)i + (ag - bh + ce + df)j + (ah + bg - cf + de)k"
    text = render_pages(tmp_path, {"p.html": page_with("<p>", inline(tex), "</p>")})["p.html"]
    container = re.search(r"<mjx-container.*?</mjx-container>", text, re.S).group(0)
    pieces = container.count('role="img"')
    # a piece ends before each top-level = + - (TeX's in-line break points), with a breakable space between them
    assert pieces == tex.count("=") + tex.count("+") + tex.count("-") + 1, pieces
    assert container.count("<mjx-break") == pieces - 1
    assert len(mathml(text)) == 1  # one MathML copy for the whole formula


def test_an_inline_formula_never_breaks_right_after_an_opening_bracket(tmp_path):
    """TeX's rule: a minus right after an opening bracket is unary, no place to break; MathJax 4 put a break
    point there ("1·((" at a line's end on a phone, issue 21). It keeps its space but is no break (nowrap)."""
    tex = r"x = (-\sin\alpha, \cos\alpha, 0) + \bigl(-a\bigr) + [-b]"
    text = render_pages(tmp_path, {"p.html": page_with("<p>", inline(tex), "</p>")})["p.html"]
    breaks = re.findall(r"<mjx-break[^>]*>", re.search(r"<mjx-container.*?</mjx-container>", text, re.S).group(0))
    kept = [b for b in breaks if "data-nobreak" in b]
    assert len(kept) == tex.count("(-") + tex.count("[-"), breaks
    assert len(breaks) - len(kept) == tex.count("=") + tex.count("+"), breaks  # before each top-level = and +
    css = (tmp_path / "site" / static_math.SITE_DIR / "math.css").read_text()
    assert re.search(r"mjx-break\[data-nobreak\]\s*\{\s*white-space:\s*nowrap", css), css[-500:]


def test_a_long_display_formula_gets_a_second_drawing_broken_for_a_phone(tmp_path):
    long = (r"\dot{\mathbf v}' = \dot q\,\mathbf v\,q^* + q\,\mathbf v\,\dot q^* = 	frac12(\omega\mathbf v' - "
            r"\mathbf v'\omega) = 	frac12(\omega\mathbf v' - \mathbf v'\omega) = oldsymbol\omega	imes\mathbf v'")
    out = render_pages(tmp_path, {"long.html": page_with(display(long)), "short.html": page_with(display("a = b"))})
    assert drawings(out["short.html"]) == [""]  # fits a phone: drawn once
    assert drawings(out["long.html"]) == ["0", "1"]
    container = re.search(r"<mjx-container.*?</mjx-container>", out["long.html"], re.S).group(0)
    widths = [float(re.search(r' width="([\d.]+)ex"', svg).group(1)) for svg in re.findall(r"<svg\b[^>]*>", container)]
    assert widths[0] > static_math.DISPLAY_WIDTHS[1] >= widths[1], widths  # the phone's drawing fits its column
    fit = re.search(r'class="MathJax rotlib-fit1-(\d+)"', container)
    assert fit and int(fit.group(1)) > widths[0]
    css = (tmp_path / "site" / "_static" / "mathjax" / "math.css").read_text()
    # shown instead of the wide drawing where the column is narrower than it
    assert re.search(rf"@container \(max-width: {fit.group(1)}ex\) {{\s*mjx-container.rotlib-fit1-{fit.group(1)} > "
                     r'svg\[data-fit="0"\] {\s*display: none;', css)
    assert len(mathml(out["long.html"])) == 1  # the drawings share one MathML copy
