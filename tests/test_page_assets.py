"""A page's stylesheets as one bundle, its head scripts deferred (_ext/page_assets.py): on small hand-made sites."""
from __future__ import annotations

import hashlib
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "_ext"))
import page_assets  # noqa: E402

HEAD = """<!DOCTYPE html>
<html><head>
  <link href="{root}_static/styles/theme.css?digest=1" rel="stylesheet" />
    <link rel="stylesheet" type="text/css" href="{root}_static/pygments.css?v=2" />
    <script>let early = 1;</script>
    <link rel="stylesheet" type="text/css" href="{root}_static/book.css" />
</head><body><p>text</p></body></html>"""


def make_site(tmp_path: Path) -> Path:
    site = tmp_path / "site"
    (site / "_static" / "styles").mkdir(parents=True)
    (site / "_static" / "fonts").mkdir()
    (site / "_static" / "fonts" / "icons.woff").write_bytes(b"wOFF")
    (site / "_static" / "basic.css").write_text('div.body { background: url("file.png"); }\n')
    (site / "_static" / "file.png").write_bytes(b"\x89PNG")
    (site / "_static" / "styles" / "theme.css").write_text(
        '@charset "utf-8";\n@import "../basic.css";\n'
        '@font-face { font-family: icons; src: url("../fonts/icons.woff") format("woff"); }\n'
        'a { color: red; background: url(data:image/png;base64,AAAA); }\n')
    (site / "_static" / "pygments.css").write_text(".hll { color: green; }\n")
    (site / "_static" / "book.css").write_text("a { color: blue; }  /* last: wins over the theme's red */\n")
    return site


def pages_of(site: Path) -> dict[Path, str]:
    pages = {site / "index.html": HEAD.format(root=""), site / "chapters" / "a.html": HEAD.format(root="../")}
    for path, text in pages.items():
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return pages


def linked(page: Path, text: str) -> list[Path]:
    head = text[:text.index("</head>")]
    return [(page.parent / href).resolve() for href in re.findall(r'<link rel="stylesheet"[^>]*href="([^"?]+)', head)]


def test_the_head_stylesheets_become_one_shared_bundle_in_their_order(tmp_path):
    site = make_site(tmp_path)
    out = page_assets.bundle_stylesheets(pages_of(site), site)
    bundles = {page: linked(page, text) for page, text in out.items()}
    assert all(len(files) == 1 for files in bundles.values()), bundles
    assert len(set(files[0] for files in bundles.values())) == 1  # the same list of files: one bundle for both
    bundle = next(iter(bundles.values()))[0]
    assert bundle.parent == (site / "_static").resolve() and bundle.name.startswith("rotlib-styles-")
    css = bundle.read_text()
    assert "@import" not in css and "@charset" not in css
    assert css.index("div.body") < css.index("color: red") < css.index(".hll") < css.index("color: blue")
    for url in re.findall(r'url\("?([^")]+)"?\)', css):  # every file a url() names is there, seen from the bundle
        assert url.startswith("data:") or (bundle.parent / url).is_file(), url
    assert "<script>let early = 1;</script>" in out[site / "index.html"]  # what stood between the links stays


def test_an_incremental_build_remakes_the_bundle_of_a_page_it_did_not_rewrite(tmp_path):
    site = make_site(tmp_path)
    first = page_assets.bundle_stylesheets(pages_of(site), site)
    assert page_assets.bundle_stylesheets(first, site) == first  # nothing changed: the same pages, the same bundle
    (site / "_static" / "book.css").write_text("a { color: purple; }\n")
    again = page_assets.bundle_stylesheets(first, site)  # the pages as the first build left them
    bundles = {page: linked(page, text) for page, text in again.items()}
    assert all(len(files) == 1 for files in bundles.values()) and len(set(map(tuple, bundles.values()))) == 1
    bundle = bundles[site / "index.html"][0]
    assert "purple" in bundle.read_text() and "blue" not in bundle.read_text()


def test_a_changed_stylesheet_reaches_a_reader_who_kept_the_old_bundle(tmp_path):
    """A browser keeps a stylesheet by its address: when a file of the bundle changes, every page links a bundle
    of another name (the old name stayed while the list of files did, so a returning reader was drawn with the
    copy kept from before), and the old bundle is gone from the site; the name is the hash of the bundle's text."""
    site = make_site(tmp_path)
    first = page_assets.bundle_stylesheets(pages_of(site), site)
    old = linked(site / "index.html", first[site / "index.html"])[0]
    (site / "_static" / "pygments.css").write_text(".hll { color: olive; }\n")
    again = page_assets.bundle_stylesheets(first, site)
    new = {linked(page, text)[0] for page, text in again.items()}
    assert len(new) == 1 and old not in new, (old, new)
    bundle = new.pop()
    assert not old.exists() and [p.name for p in bundle.parent.glob("rotlib-styles-*")] == [bundle.name]
    assert bundle.name == f"rotlib-styles-{hashlib.sha256(bundle.read_bytes()).hexdigest()[:12]}.css"
    assert "olive" in bundle.read_text()


def test_a_stylesheet_missing_from_the_site_is_an_error_naming_it(tmp_path):
    site = make_site(tmp_path)
    (site / "_static" / "pygments.css").unlink()
    with pytest.raises(page_assets.AssetError, match="pygments.css"):
        page_assets.bundle_stylesheets(pages_of(site), site)


def test_a_stylesheet_outside_the_site_is_refused(tmp_path):
    site = make_site(tmp_path)
    page = site / "a.html"
    with pytest.raises(page_assets.AssetError, match="outside the site"):
        page_assets.bundle_stylesheets({page: HEAD.format(root="../../")}, site)


SCRIPTS = """<html><head>
<script data-cfasync="false">document.documentElement.dataset.mode = "auto";</script>
<script src="../_static/documentation_options.js?v=1"></script>
<script src="../_static/doctools.js?v=2"></script>
<script>let toggleHintShow = 'Click to show';</script>
<script data-prefix="x-" src="../_static/design-tabs.js"></script>
<script defer src="../_static/already.js"></script>
<script async src="../_static/whenever.js"></script>
<script type="module" src="../_static/module.js"></script>
<script>DOCUMENTATION_OPTIONS.pagename = 'chapters/a';</script>
</head><body><script src="../_static/in-body.js"></script></body></html>"""


def test_head_scripts_are_deferred_in_order_and_the_options_inlined(tmp_path):
    site = tmp_path / "site"
    (site / "_static").mkdir(parents=True)
    (site / "_static" / "documentation_options.js").write_text("const DOCUMENTATION_OPTIONS = {VERSION: ''};\n")
    page = site / "chapters" / "a.html"
    text = page_assets.defer_scripts(page, SCRIPTS, site)
    head, body = text.split("</head>")
    external = re.findall(r"<script ([^>]*)src=\"([^\"]+)\"", head)
    assert [src for _, src in external] == ["../_static/doctools.js?v=2", "../_static/design-tabs.js",
                                            "../_static/already.js", "../_static/whenever.js", "../_static/module.js"]
    assert [attributes for attributes, _ in external] == ["defer ", "defer data-prefix=\"x-\" ", "defer ", "async ",
                                                          'type="module" ']
    # the options an inline script reads while the page is parsed are there before it, inline
    assert head.index("const DOCUMENTATION_OPTIONS = {VERSION: ''};") < head.index("DOCUMENTATION_OPTIONS.pagename")
    assert "documentation_options.js" not in head
    assert "<script>let toggleHintShow = 'Click to show';</script>" in head  # inline scripts as they were
    assert body == '<body><script src="../_static/in-body.js"></script></body></html>'  # the body is not touched


def test_figures_load_lazily_with_their_pixel_size(tmp_path):
    from PIL import Image

    site = tmp_path / "site"
    (site / "_images").mkdir(parents=True)
    Image.new("RGB", (612, 380), "white").save(site / "_images" / "fig.png")
    page = site / "chapters" / "a.html"
    text = ('<html><head><link rel="icon" href="x.png"></head><body>'
            '<img alt="A figure" src="../_images/fig.png" />'
            '<img alt="Sized" src="../_images/fig.png" width="100" />'
            '<img alt="Eager" src="../_images/fig.png" loading="eager">'
            '<img alt="Inline" src="data:image/png;base64,AAAA"></body></html>')
    out = page_assets.lazy_images(page, text, site)
    images = re.findall(r"<img\b[^>]*>", out)
    assert images[0] == ('<img alt="A figure" src="../_images/fig.png" loading="lazy" decoding="async" '
                         'width="612" height="380" />')
    assert images[1] == '<img alt="Sized" src="../_images/fig.png" width="100" loading="lazy" decoding="async" />'
    assert images[2] == '<img alt="Eager" src="../_images/fig.png" loading="eager">'  # a choice made is kept
    assert images[3] == '<img alt="Inline" src="data:image/png;base64,AAAA" loading="lazy" decoding="async">'
    assert out.startswith('<html><head><link rel="icon" href="x.png"></head>')  # the head is not touched
