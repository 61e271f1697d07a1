"""A page's stylesheets as one file and its scripts off the parser's path: the first paint waits for fewer
requests, and no script stops the HTML parser.

What Sphinx and the theme write in each page's head: thirteen stylesheets (one of them @imports a
fourteenth), each a request the first paint waits for, and eleven plain ``<script src>`` tags, each of which
stops the parser until it has arrived and run. On a phone's connection (40 ms a round trip, six connections
per host) that is four or five round trips before the page can be drawn.

- :func:`bundle_stylesheets` puts the head's stylesheets, in their order, into one file
  (``_static/rotlib-styles-<hash>.css``, every page with the same list sharing it), with each ``@import``
  inlined and each ``url()`` rewritten for the bundle's place. The hash is of the bundle's text: a reader's
  browser keeps a stylesheet by its address, and a book rebuilt with a changed stylesheet must not be drawn
  with the copy kept from before (a name from the list of files alone stayed the same). The link keeps the
  list (``data-sources``): an incremental build remakes the bundle from the current files and relinks every
  page, also those it did not rewrite; a bundle no page links any more is removed.
- :func:`defer_scripts` gives the head's plain external scripts ``defer`` (they run in the same order, after
  parsing, before DOMContentLoaded: every one of them waits for DOMContentLoaded anyway) and inlines the
  one that an inline script needs during parsing (``documentation_options.js``: ``DOCUMENTATION_OPTIONS``).

- :func:`lazy_images` lets the browser fetch a figure when it comes near the screen (``loading="lazy"``),
  not with the scripts the page needs to start (a chapter's figures are up to 100 KB), and gives it its
  pixel size (``width``/``height``) so that the text below does not move when it arrives.

The search page is left as it is: its scripts (searchtools.js, the index) come after the book's, whose
start-up expects them to have run.
"""
from __future__ import annotations

import hashlib
import html
import posixpath
import re
from pathlib import Path

BUNDLE_PREFIX = "_static/rotlib-styles-"
STYLESHEET_LINK = re.compile(r'[ \t]*<link (?=[^>]*rel="stylesheet")[^>]*>\n?')
HREF = re.compile(r'href="([^"]+)"')
SOURCES = re.compile(r'data-sources="([^"]*)"')
IMPORT = re.compile(r'@import\s+(?:url\()?\s*["\']?([^"\')\s]+)["\']?\s*\)?\s*;')
URL = re.compile(r'url\(\s*(["\']?)([^"\')]+)\1\s*\)')
CHARSET = re.compile(r'@charset\s+"[^"]*";')
HEAD_END = "</head>"
PLAIN_SCRIPT = re.compile(r'<script (?![^>]*\b(?:defer|async|type)\b)([^>]*?)src="([^"]+)"([^>]*)></script>')
OPTIONS_SCRIPT = "documentation_options.js"
IMAGE = re.compile(r"<img\b[^>]*>")


class AssetError(RuntimeError):
    """A stylesheet a page links that is not in the site, or an @import that cannot be inlined."""


def linked_path(page: Path, href: str) -> Path:
    """The file that ``href`` (relative to ``page``, maybe with ?v=... or #...) names."""
    return (page.parent / href.split("?", 1)[0].split("#", 1)[0]).resolve()


def site_path(page: Path, site: Path, href: str) -> Path:
    """The file in the site that ``href`` names (see :func:`linked_path`); one outside the site is an error."""
    path = linked_path(page, href)
    if site.resolve() not in path.parents:
        raise AssetError(f"{page.relative_to(site)}: a file outside the site: {href}")
    return path


def inlined(css_file: Path, site: Path, bundle_dir: Path, seen: frozenset = frozenset()) -> str:
    """The stylesheet's text with its @imports inlined and its url()s relative to ``bundle_dir``."""
    if css_file in seen:
        raise AssetError(f"{css_file.relative_to(site)}: @import cycle")
    if not css_file.is_file():
        raise AssetError(f"stylesheet not in the site: {css_file.relative_to(site)}")
    text = CHARSET.sub("", css_file.read_text(encoding="utf-8"))

    def rebase(match: re.Match) -> str:
        target = match.group(2)
        if re.match(r"^(?:[a-z]+:|/|#)", target, re.I):
            return match.group(0)  # data:, absolute, or a fragment
        path = posixpath.normpath(posixpath.join(css_file.parent.as_posix(), target))
        return f'url("{posixpath.relpath(path, bundle_dir.as_posix())}")'

    def inline_import(match: re.Match) -> str:
        target = match.group(1)
        if re.match(r"^(?:[a-z]+:|/)", target, re.I):
            raise AssetError(f"{css_file.relative_to(site)}: cannot inline @import {target}")
        return inlined((css_file.parent / target).resolve(), site, bundle_dir, seen | {css_file})

    text = URL.sub(rebase, text)
    return IMPORT.sub(inline_import, text)


def bundle_stylesheets(pages: dict[Path, str], site: Path) -> dict[Path, str]:
    """Each page's head stylesheets as one shared bundle (the pages' texts in, the new texts out)."""
    root, bundle_dir = site.resolve(), (site / BUNDLE_PREFIX).parent
    texts: dict[tuple[str, ...], str] = {}  # each list of files: its bundle's text
    bundles: dict[str, str] = {}  # each bundle's name: its text
    out = {}
    for page, text in pages.items():
        head_end = text.find(HEAD_END)
        links = list(STYLESHEET_LINK.finditer(text, 0, head_end if head_end >= 0 else 0))
        if not links:
            out[page] = text
            continue
        sources: list[str] = []
        for link in links:
            listed = SOURCES.search(link.group(0))
            if listed:  # a bundle made by an earlier build
                sources += html.unescape(listed.group(1)).split()
            else:
                href = HREF.search(link.group(0))
                if href is None:
                    raise AssetError(f"{page.relative_to(site)}: a stylesheet link without href")
                sources.append(site_path(page, site, html.unescape(href.group(1))).relative_to(site.resolve()).as_posix())
        key = tuple(sources)
        if key not in texts:
            texts[key] = "\n".join(f"/* {source} */\n" + inlined(root / source, root, bundle_dir.resolve())
                                   for source in sources)
        name = BUNDLE_PREFIX + hashlib.sha256(texts[key].encode()).hexdigest()[:12] + ".css"
        bundles[name] = texts[key]
        href = posixpath.relpath(name, page.parent.relative_to(site).as_posix() or ".")
        tag = (f'    <link rel="stylesheet" type="text/css" href="{href}" '
               f'data-sources="{html.escape(" ".join(sources))}" />\n')
        first, last = links[0], links[-1]
        middle = text[first.start():last.end()]
        middle = STYLESHEET_LINK.sub("", middle)
        out[page] = text[:first.start()] + tag + middle + text[last.end():]
    for name, text in bundles.items():
        (site / name).write_text(text, encoding="utf-8")
    if bundles:  # (every page of the site is passed, _ext/lighten.py: a bundle none of them links is stale)
        for old in bundle_dir.glob(Path(BUNDLE_PREFIX).name + "*.css"):
            if old.relative_to(site).as_posix() not in bundles:
                old.unlink()
    return out


def defer_scripts(page: Path, text: str, site: Path) -> str:
    """The head's plain external scripts deferred, documentation_options.js inlined (see the module's text)."""
    head_end = text.find(HEAD_END)
    if head_end < 0:
        return text
    head = text[:head_end]

    def defer(match: re.Match) -> str:
        before, src, after = match.groups()
        if linked_path(page, src).name == OPTIONS_SCRIPT:
            options = site_path(page, site, src).read_text(encoding="utf-8").strip()
            return f"<script>{options}</script>"
        return f'<script defer {before}src="{src}"{after}></script>'

    return PLAIN_SCRIPT.sub(defer, head) + text[head_end:]


def lazy_images(page: Path, text: str, site: Path) -> str:
    """Each <img> of the page's body fetched lazily, with its pixel size (see the module's text)."""
    from PIL import Image

    body = text.find("<body")
    if body < 0:
        return text

    def lazy(match: re.Match) -> str:
        tag = match.group(0)
        if re.search(r"\sloading=", tag):
            return tag
        extra = ' loading="lazy" decoding="async"'
        src = re.search(r'\ssrc="([^"]+)"', tag)
        if src and not re.search(r"\s(?:width|height)=", tag) and not src.group(1).startswith(("data:", "http")):
            path = linked_path(page, html.unescape(src.group(1)))
            if path.suffix.lower() in (".png", ".jpg", ".jpeg", ".webp", ".gif") and path.is_file():
                with Image.open(path) as image:
                    extra += f' width="{image.width}" height="{image.height}"'
        closing = " />" if tag.endswith("/>") else ">"
        return tag[:-len(closing.strip())].rstrip() + extra + closing

    return text[:body] + IMAGE.sub(lazy, text[body:])
