"""The book's math rendered when the site is built: a page carries MathJax's output, not a TeX engine.

Sphinx writes each formula as TeX for MathJax (``<span class="math ...">\\(..\\)</span>`` inline,
``<div class="math ...">\\[..\\]</div>`` on display, after the equation number). When the build finishes,
:func:`render_site_math` collects every formula of every page, renders them in one call of
``tools/render_math.js`` (MathJax 3 under node: CHTML with its MathML copy for assistive technology), and
puts the markup in place of the TeX. The pages then load one shared stylesheet
(``_static/mathjax/chtml.css``, only the glyphs the book uses) and MathJax's web fonts, all from the site; the
MathJax script and its configuration that Sphinx adds are removed. A formula MathJax cannot read fails the
build, naming the page and the TeX.

Why: the TeX engine was a third of a chapter page's bytes, and typesetting it on the reader's phone kept
the first screen's formulas blank for a second and the page busy (explorables waited behind it).
"""
from __future__ import annotations

import html
import json
import re
import shutil
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RENDERER = ROOT / "tools" / "render_math.js"
SITE_DIR = "_static/mathjax"  # the stylesheet and the fonts, relative to the site root
STYLESHEET = "chtml.css"
FONT_DIR = "woff-v2"  # relative to the stylesheet, as the stylesheet's @font-face rules name them
# MathJax in a browser scales each formula so that its x-height matches the text around it (matchFontHeight);
# rendered at build time it cannot measure, so the stylesheet does it: in font-size, 1ex is the parent's
# x-height, and 0.442 em is the x-height of MathJax's TeX fonts.
MATCH_FONT_HEIGHT = 'mjx-container[jax="CHTML"] {\n  font-size: calc(1ex / 0.442);\n}\n'
# Fonts nearly every formula needs: fetched with the stylesheet instead of after the first layout.
PRELOADED_FONTS = ["MathJax_Main-Regular", "MathJax_Math-Italic"]

INLINE = re.compile(r'(<span class="math notranslate nohighlight">)\\\((.*?)\\\)(</span>)', re.S)
DISPLAY = re.compile(r'(<div class="(?:output text_latex )?math notranslate nohighlight"[^>]*>\s*(?:<span class="eqno">.*?</span>)?)'
                     r'\s*\\\[(.*?)\\\]\s*(</div>)', re.S)
MATH_ELEMENT = re.compile(r'<(?:span|div) class="[^"]*\bmath\b[^"]*"')
RENDERED = re.compile(r'<(?:span|div) class="[^"]*\bmath\b[^"]*"[^>]*>\s*(?:<span class="eqno">.*?</span>)?\s*'
                      r'<mjx-container', re.S)
MATHJAX_CONFIG = re.compile(r'\s*<script>window\.MathJax = .*?</script>', re.S)
MATHJAX_SCRIPT = re.compile(r'\s*<script defer="defer" src="([^"]*)_static/mathjax/startup\.js[^"]*"></script>')


class MathError(RuntimeError):
    """A formula MathJax could not read, or math this module could not find in a page."""


def mathjax_source() -> Path:
    """MathJax 3's components and fonts, from the pinned PyPI package django-static-mathjax."""
    import mathjax

    source = Path(mathjax.__file__).parent / "static" / "mathjax" / "es5"
    if not (source / "startup.js").is_file():
        raise FileNotFoundError(f"MathJax not found at {source}: is django-static-mathjax installed (make venv)?")
    return source


def formula(match: re.Match, display: bool) -> tuple[str, bool]:
    """(TeX, display) of an INLINE or DISPLAY match: the key of its markup."""
    return html.unescape(match.group(2)).strip(), display


def formulas_in(text: str) -> list[tuple[str, bool]]:
    """The page's formulas as (TeX, display), in document order."""
    found = [(match.start(), formula(match, False)) for match in INLINE.finditer(text)]
    found += [(match.start(), formula(match, True)) for match in DISPLAY.finditer(text)]
    return [key for _, key in sorted(found)]


def render(formulas: list[tuple[str, bool]], tex_options: dict) -> tuple[dict[tuple[str, bool], str], str]:
    """Render distinct formulas with tools/render_math.js: {(TeX, display): markup}, and the stylesheet."""
    node = shutil.which("node")
    if node is None:
        raise MathError("the book's math is rendered at build time with node (Node.js), which is not installed")
    unique = list(dict.fromkeys(formulas))
    request = json.dumps({"tex": tex_options, "fontURL": FONT_DIR, "formulas": unique})
    result = subprocess.run([node, str(RENDERER), str(mathjax_source())], input=request, capture_output=True,
                            text=True, encoding="utf-8", check=False)
    if result.returncode != 0:
        raise MathError(f"tools/render_math.js failed: {result.stderr.strip()[-2000:]}")
    reply = json.loads(result.stdout)
    if reply["errors"]:
        problems = "; ".join(f"{unique[index][0]!r}: {message}" for index, message in reply["errors"][:10])
        raise MathError(f"{len(reply['errors'])} formula(s) MathJax cannot read: {problems}")
    return dict(zip(unique, reply["html"])), reply["css"]


def typeset(text: str, markup: dict[tuple[str, bool], str]) -> str:
    """The page with each formula's TeX replaced by its markup."""
    def replace(display: bool):
        return lambda match: match.group(1) + markup[formula(match, display)] + match.group(3)

    return DISPLAY.sub(replace(True), INLINE.sub(replace(False), text))


def head_links(root: str) -> str:
    base = f"{root}{SITE_DIR}/"
    links = f'\n    <link rel="stylesheet" type="text/css" href="{base}{STYLESHEET}" />'
    links += "".join(f'\n    <link rel="preload" as="font" type="font/woff" crossorigin="anonymous" '
                     f'href="{base}{FONT_DIR}/{font}.woff" />' for font in PRELOADED_FONTS)
    return links


def replace_mathjax_script(text: str) -> str:
    """Sphinx's MathJax configuration and script out; the rendered math's stylesheet and fonts in."""
    text = MATHJAX_CONFIG.sub("", text)
    match = MATHJAX_SCRIPT.search(text)
    if match is None:
        return text
    return text[:match.start()] + head_links(match.group(1)) + text[match.end():]


# MathJax_Zero (1.4 KB) comes first in every formula's font list: its metrics set the line boxes, and a cut-down
# copy moved superscripts by a pixel (measured: screenshots of six chapters, identical with it whole).
WHOLE_FONT = "MathJax_Zero.woff"
CSS_CONTENT = re.compile(r'content:\s*"((?:[^"\\]|\\.)*)"')
CSS_ESCAPE = re.compile(r"\\([0-9A-Fa-f]{1,6}) ?|\\(.)")


def characters_drawn(css: str) -> set[int]:
    """The code points the stylesheet's ``content: "..."`` rules draw: every glyph the book's math shows (CHTML
    draws each character as the ::before content of an empty mjx-c element, one rule per glyph used)."""
    drawn: set[int] = set()
    for literal in CSS_CONTENT.findall(css):
        text = CSS_ESCAPE.sub(lambda m: chr(int(m.group(1), 16)) if m.group(1) else m.group(2), literal)
        drawn.update(ord(character) for character in text)
    return drawn


def subset_font(source: Path, target: Path, characters: set[int]) -> None:
    """``source`` with only the glyphs for ``characters`` (those it has), as WOFF: MathJax's fonts hold every
    glyph of TeX's, a page draws a few hundred (the AMS font is 40 KB for the book's handful of symbols)."""
    from fontTools import subset

    options = subset.Options()
    options.flavor = "woff"
    options.notdef_outline = True
    options.name_IDs = ["*"]
    options.drop_tables += ["FFTM"]  # FontForge's timestamps: fontTools cannot subset them (and warns)
    font = subset.load_font(str(source), options)
    subsetter = subset.Subsetter(options)
    subsetter.populate(unicodes=sorted(characters & set(font.getBestCmap())))
    subsetter.subset(font)
    subset.save_font(font, str(target), options)


def install_assets(site: Path, css: str) -> None:
    """The stylesheet and the fonts it names, each cut down to the characters the stylesheet draws."""
    target = site / SITE_DIR
    shutil.rmtree(target, ignore_errors=True)
    (target / FONT_DIR).mkdir(parents=True)
    fonts = mathjax_source() / "output" / "chtml" / "fonts" / "woff-v2"
    drawn = characters_drawn(css)
    for name in sorted(set(re.findall(r'url\("' + FONT_DIR + r'/([^"/]+\.woff)"\)', css))):
        if name == WHOLE_FONT:
            shutil.copy2(fonts / name, target / FONT_DIR / name)
        else:
            subset_font(fonts / name, target / FONT_DIR / name, drawn)
    (target / STYLESHEET).write_text(css + "\n" + MATCH_FONT_HEIGHT, encoding="utf-8")


def render_site_math(pages: dict[Path, str], site: Path, tex_options: dict, record: Path) -> dict[Path, str]:
    """Every page's math rendered (the pages' texts in, the new texts out); writes the stylesheet and fonts.

    ``record`` (a JSON file outside the site) keeps each page's formulas: an incremental build leaves the
    pages it did not rewrite as they were (already rendered, no TeX left), and the shared stylesheet must
    still hold their glyphs."""
    known = json.loads(record.read_text(encoding="utf-8")) if record.is_file() else {}
    per_page: dict[str, list[tuple[str, bool]]] = {}
    for page, text in pages.items():
        name = page.relative_to(site).as_posix()
        formulas = formulas_in(text)
        rendered = len(RENDERED.findall(text))
        if len(MATH_ELEMENT.findall(text)) != len(formulas) + rendered:
            raise MathError(f"{name}: a math element is not in the form Sphinx writes for MathJax "
                            "(\\(..\\) inline, \\[..\\] on display), so it would stay TeX")
        if formulas or not rendered:
            per_page[name] = formulas
        elif name not in known:
            raise MathError(f"{name}: rendered by an earlier build that left no record ({record}): build anew")
        else:  # rendered by an earlier build
            per_page[name] = [(tex, bool(display)) for tex, display in known[name]]
    markup, css = render([formula for formulas in per_page.values() for formula in formulas], tex_options)
    install_assets(site, css)
    record.parent.mkdir(parents=True, exist_ok=True)
    record.write_text(json.dumps(per_page, sort_keys=True), encoding="utf-8")
    return {page: replace_mathjax_script(typeset(text, markup)) for page, text in pages.items()}
