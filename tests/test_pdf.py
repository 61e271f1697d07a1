"""The whole-book PDF (tools/build_pdf.py): it has pages, every chapter's title, typeset math (no raw TeX),
the figures, the exercise statements, and no solution text. Text is read with pdftotext (poppler-utils)."""
from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest
import yaml

from conftest import ROOT, chapter_stems

pytestmark = [pytest.mark.book, pytest.mark.browser]


def poppler(tool: str) -> str:
    path = shutil.which(tool)
    if path:
        return path
    message = f"{tool} is missing: install Debian's poppler-utils (make browser-deps) to check the PDF"
    if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
        pytest.fail(message, pytrace=False)
    pytest.skip(message)


@pytest.fixture(scope="module")
def pdf_text(built_pdf: Path) -> str:
    text = subprocess.run([poppler("pdftotext"), "-layout", str(built_pdf), "-"], capture_output=True, text=True,
                          check=True).stdout
    return normalize(text)


def normalize(text: str) -> str:
    """Whitespace collapsed, typographic quotes and hyphen breaks undone, for substring comparisons."""
    text = text.replace("\u2019", "'").replace("\u2018", "'").replace("\u201c", '"').replace("\u201d", '"')
    text = re.sub(r"-\s*\n\s*", "-", text)
    return re.sub(r"\s+", " ", text)


MATH_OR_MARKUP = re.compile(r"\$\$.*?\$\$|\$[^$]*\$|`[^`]*`|[*_#>\[\]()]|\n\s*\n", re.S)


def plain_words(markdown: str) -> str:
    """The prose of a Markdown snippet: math and markup removed."""
    return normalize(MATH_OR_MARKUP.sub(" ", markdown)).strip()


def fragments(markdown: str, min_length: int = 25) -> list[str]:
    """Runs of plain prose between math and markup, as they appear verbatim in any rendering."""
    parts = (normalize(part).strip(" .,;:") for part in MATH_OR_MARKUP.split(markdown))
    return [part for part in parts if len(part) >= min_length]


def chapter_title(stem: str) -> str:
    source = (ROOT / "chapters" / f"{stem}.md").read_text()
    match = re.search(r"^# (.+)$", source, re.M)
    assert match, f"chapters/{stem}.md has no title"
    return match.group(1)


def test_pdf_has_pages(built_pdf):
    info = subprocess.run([poppler("pdfinfo"), str(built_pdf)], capture_output=True, text=True, check=True).stdout
    pages = int(re.search(r"^Pages:\s+(\d+)", info, re.M).group(1))
    assert pages >= len(chapter_stems()), f"only {pages} pages for {len(chapter_stems())} chapters"
    assert built_pdf.read_bytes().startswith(b"%PDF-")


@pytest.mark.parametrize("stem", chapter_stems())
def test_pdf_contains_chapter_title(pdf_text, stem):
    words = [w for w in plain_words(chapter_title(stem)).split() if len(w) >= 3]
    assert words, f"no plain words in the title of {stem}"
    missing = [w for w in words if w.lower() not in pdf_text.lower()]
    assert missing == [], f"{stem}: title words missing from the PDF: {missing}"


def test_math_is_typeset_not_raw_tex(pdf_text):
    """Sphinx wraps math as \\( .. \\) and \\[ .. \\] for MathJax: left in the text means not typeset.
    (TeX inside code cells, e.g. sympy.latex calls, is legitimately shown as code.)"""
    raw = re.findall(r"\\\(.{0,30}|\\\[.{0,30}", pdf_text)
    assert raw == [], f"untypeset math in the PDF: {raw[:10]}"
    assert "θ" in pdf_text or "π" in pdf_text, "no typeset Greek letter in the whole book"


def test_pdf_includes_the_figures(built_pdf, built_book):
    site_images = {img for page in built_book.site.joinpath("chapters").glob("*.html")
                   for img in re.findall(r"<img[^>]+src=\"([^\"]+)\"", page.read_text())}
    listing = subprocess.run([poppler("pdfimages"), "-list", str(built_pdf)], capture_output=True, text=True,
                             check=True).stdout.splitlines()[2:]
    if site_images:
        assert len(listing) >= 1, "the site has figures but the PDF holds no image"
        assert len(listing) >= min(len(site_images), 2)


def exercise_bank():
    return pytest.importorskip("rotlib.exercises", reason="the exercise bank rotlib.exercises is not importable")


def test_exercise_statements_without_solutions(pdf_text):
    bank = exercise_bank()
    chapters_with_directive = [s for s in chapter_stems()
                               if "{rotlib-exercises}" in (ROOT / "chapters" / f"{s}.md").read_text()]
    checked = statement_fragments = statement_found = 0
    for stem in chapters_with_directive:
        for exercise_id in bank.for_chapter(stem):
            title = plain_words(bank.title(exercise_id))
            assert title in pdf_text, f"{exercise_id}: its title {title!r} is not in the PDF"
            statement = fragments(bank.statement(exercise_id, 0)) or fragments(bank.statement(exercise_id, 0), 12)
            statement_fragments += len(statement)
            statement_found += sum(f in pdf_text for f in statement)
            for seed in bank.variants(exercise_id):
                statement_text = normalize(bank.statement(exercise_id, seed))
                for fragment in fragments(bank.solution_text(exercise_id, seed)):
                    if fragment in statement_text:
                        continue  # shared with the statement: not a giveaway
                    assert fragment not in pdf_text, f"{exercise_id} (seed {seed}): solution text in the PDF: {fragment!r}"
                    checked += 1
    if chapters_with_directive:
        assert checked > 0, "no solution fragment was long enough to look for"
        # math beside a line break can split a fragment in the PDF's text, so not every one is found
        assert statement_found >= 0.7 * statement_fragments, (statement_found, statement_fragments)
    assert "Show solution" not in pdf_text and "New variant" not in pdf_text


def test_printed_page_holds_no_solution(built_pdf, built_book):
    """The HTML the PDF is printed from (exact text, unlike the PDF's): no solution block, no answer box."""
    bank = exercise_bank()
    page = (built_book.output / "_build" / "singlehtml" / "book.html")
    if not page.is_file():
        pytest.skip("the printed HTML is not kept next to this site")
    text = page.read_text()
    assert "rotlib-solution" not in text and "rotlib-answer" not in text and "rotlib-spec" not in text
    prose = normalize(re.sub(r"<[^>]+>", " ", text))
    for exercise_id in bank.ids():
        for seed in bank.variants(exercise_id):
            statement_text = normalize(bank.statement(exercise_id, seed))
            leaked = [f for f in fragments(bank.solution_text(exercise_id, seed)) if f not in statement_text and f in prose]
            assert leaked == [], f"{exercise_id} (seed {seed}): solution text in the printed page: {leaked[:2]}"


# ---------------------------------------------------------------------------------------------------------
# The PDF as a book: cover, contents with page numbers, outline, running heads, page breaks


def page_texts(pdf: Path) -> list[str]:
    """The text of every page (pdftotext -layout; pages are separated by form feeds)."""
    text = subprocess.run([poppler("pdftotext"), "-layout", str(pdf), "-"], capture_output=True, text=True,
                          check=True).stdout
    return text.split("\f")[:-1] if text.endswith("\f") else text.split("\f")


@pytest.fixture(scope="module")
def pages(built_pdf: Path) -> list[str]:
    return page_texts(built_pdf)


def outline_tree(pdf: Path) -> list[tuple[str, int, list]]:
    """[(title, 1-based page, children)] of the PDF's bookmarks."""
    from pypdf import PdfReader

    reader = PdfReader(str(pdf))

    def convert(nodes) -> list:
        items: list = []
        for node in nodes:
            if isinstance(node, list):
                items[-1][2].extend(convert(node))
            else:
                items.append((str(node.title), reader.get_destination_page_number(node) + 1, []))
        return items

    return convert(reader.outline)


def toc_parts_and_chapters() -> list[tuple[str, list[str]]]:
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    parts = []
    for index, part in enumerate(toc["parts"]):
        files = ([toc["root"]] if index == 0 else []) + [c["file"] for c in part["chapters"] if "file" in c]
        parts.append((part["caption"], [f for f in files if f.startswith("chapters/")]))
    return parts


def squash(text: str) -> str:
    return re.sub(r"[^a-z0-9]", "", normalize(text).lower())


def page_starting_with(pages: list[str], title: str) -> list[int]:
    """Pages (1-based) whose text, after the running head, begins with ``title`` (the page of a chapter's title)."""
    want = squash(title)[:30]
    return [n for n, text in enumerate(pages, start=1) if want in squash(text)[:len(want) + 80]]


def test_outline_has_parts_chapters_and_sections(built_pdf, pages):
    tree = outline_tree(built_pdf)
    assert tree[0][0] == "Contents"
    by_part = {squash(title): children for title, _, children in tree[1:]}
    for caption, files in toc_parts_and_chapters():
        part = next((children for key, children in by_part.items() if squash(caption) in key), None)
        assert part is not None, f"no bookmark for the part {caption!r}: {[t for t, _, _ in tree]}"
        titles = [squash(t) for t, _, _ in part]
        for file in files:
            title = chapter_title(Path(file).name)
            assert squash(plain_words(title)) in titles or squash(title) in titles, f"no bookmark for {file}"
            chapter = part[titles.index(squash(plain_words(title)) if squash(plain_words(title)) in titles
                                        else squash(title))]
            assert chapter[2], f"the bookmark of {file} has no sections"
            words = [w for w in plain_words(title).split() if len(w) > 3]
            assert all(w.lower() in normalize(pages[chapter[1] - 1]).lower() for w in words), (
                f"the bookmark of {title!r} points to page {chapter[1]}, which does not show it")
            for section, page, _ in chapter[2]:
                section_words = [w for w in re.findall(r"[A-Za-z]{5,}", section)][:3]
                assert all(w.lower() in normalize(pages[page - 1]).lower() for w in section_words), (
                    f"the bookmark {section!r} points to page {page}, which does not show it")


def contents_entries(pages: list[str]) -> list[tuple[str, int]]:
    """(title, page number) of the lines of the table of contents (the pages after the cover up to Part I)."""
    entries = []
    for text in pages[1:8]:
        for line in text.splitlines():
            match = re.match(r"\s*(\S.*?\S)\s*(?:\.{2,}|_{2,}|\s{2,})?\s+(\d{1,4})\s*$", line)
            if match and not re.fullmatch(r"\s*\d+\s*", line):
                entries.append((match[1].rstrip(" ._"), int(match[2])))
    return entries


def test_contents_list_every_chapter_with_its_page(pages):
    """The printed table of contents names every chapter with a page number, and that page (counted from the
    cover as 1, as the footers count) is the one that starts the chapter."""
    assert "Contents" in pages[1]
    entries = contents_entries(pages)
    assert len(entries) >= 20, entries[:5]
    for _, files in toc_parts_and_chapters():
        for file in files:
            title = plain_words(chapter_title(Path(file).name))
            found = [number for text, number in entries if squash(text).startswith(squash(title)[:25])]
            assert found, f"{file}: {title!r} is not in the table of contents"
            number = found[0]
            assert squash(title)[:25] in squash(pages[number - 1]), f"{title!r}: page {number} does not show it"
            assert re.search(rf"(^|\s){number}\s*$", pages[number - 1].rstrip()), f"page {number}'s footer is not {number}"
            # (a page that begins with the title, after its running head: prose that names the next chapter
            # near the top of a page, as Interpolation's last paragraph does, is not the chapter's start)
            starts = [n for n in page_starting_with(pages, title) if n != 2]  # (page 2: the contents)
            assert not [n for n in starts if number - 3 < n < number], f"{title!r} already starts before page {number}"


def band_texts(pdf: Path, top_mm: float, height_mm: float) -> list[str]:
    """The text of one horizontal band of every page (A4: 595 x 842 pt), e.g. the header or the footer margin."""
    pt = 72 / 25.4
    text = subprocess.run([poppler("pdftotext"), "-layout", "-x", "0", "-y", str(int(top_mm * pt)), "-W", "595",
                           "-H", str(int(height_mm * pt)), str(pdf), "-"], capture_output=True, text=True,
                          check=True).stdout
    return [normalize(t).strip() for t in text.split("\f")[: len(page_texts(pdf))]]


def test_footers_number_the_pages_and_headers_name_the_chapter(built_pdf, pages):
    starts = sorted((page, title) for _, _, chapters in outline_tree(built_pdf)[1:] for title, page, _ in chapters)
    footers = band_texts(built_pdf, 297 - 12, 12)  # the footer sits 7 mm above the paper's edge
    headers = band_texts(built_pdf, 0, 16)  # the header 11 mm below it
    assert not re.findall(r"\w+", footers[0] + headers[0]), "the cover has a header or footer"
    for number in range(2, len(pages) + 1):
        # (stretched math delimiters report a glyph box of the whole page height: only words count)
        assert re.findall(r"\w+", footers[number - 1]) == [str(number)], f"page {number}'s footer is {footers[number - 1]!r}"
    checked = 0
    for (start, title), (next_start, _) in zip(starts, starts[1:] + [(len(pages) + 1, "")]):
        assert headers[start - 1] == "", f"page {start} starts {title!r} but has the header {headers[start - 1]!r}"
        for number in range(start + 1, next_start):
            assert squash(headers[number - 1]).startswith(squash(title)[:20]), (
                f"page {number}: header {headers[number - 1]!r} in the chapter {title!r}")
            checked += 1
    assert checked > 40


def plain_print(browser, book_html: Path, pdf: Path) -> int:
    """Chromium's own print of the printed page (what Ctrl+P gives): A4, its default margins.

    ``browser`` is the session's Chromium (one playwright per test session: a second sync playwright in the
    same thread refuses to start)."""
    from conftest import serve, wait_for_math

    server, base = serve(book_html.parent)
    page = browser.new_page()
    try:
        page.set_default_timeout(300_000)
        page.emulate_media(media="print", color_scheme="light")
        page.goto(f"{base}/{book_html.name}", wait_until="load")
        wait_for_math(page, timeout_ms=300_000)
        page.pdf(path=str(pdf), format="A4", print_background=True)
    finally:
        page.close()
        server.shutdown()
        server.server_close()
    return len(page_texts(pdf))


def test_page_count_close_to_the_printed_html(built_pdf, built_book, pages, tmp_path, chromium):
    """The book is about as long as Chromium's own print of the same page: at most 10 % longer, and at most 20 %
    shorter, since it sets its text at 10.5 pt (the plain print at the site's 16 px) without the site's frame.
    (183 pages of plain print: the book had 170 while the theme's row of formula and number set a gap above every
    display formula on paper, 160 since the row wraps.)"""
    book_html = built_book.output / "_build" / "singlehtml" / "book.html"
    if not book_html.is_file():
        pytest.skip("the printed HTML is not kept next to this site")
    plain = plain_print(chromium, book_html, tmp_path / "plain.pdf")
    print(f"the book: {len(pages)} pages; the printed HTML: {plain} pages")
    assert 0.80 * plain <= len(pages) <= 1.10 * plain, f"the book has {len(pages)} pages, the printed HTML {plain}"


def test_no_page_is_left_a_fourth_blank(built_pdf, pages, tmp_path):
    """Every page but a chapter's last (and the cover and contents) is filled to at least 3/4 of its height:
    nothing that cannot be split (a figure, a table, an exercise) leaves a hole at the foot of a page."""
    import numpy as np
    from PIL import Image

    subprocess.run([poppler("pdftoppm"), "-r", "20", "-gray", str(built_pdf), str(tmp_path / "p")], check=True)
    images = sorted(tmp_path.glob("p-*.pgm"))
    assert len(images) == len(pages)
    entries = contents_entries(pages)
    starts = {number for _, number in entries}
    first_chapter = min(starts)
    holes = []
    for number, path in enumerate(images, start=1):
        if number < first_chapter or number + 1 in starts or number == len(images):
            continue
        with Image.open(path) as image:
            gray = np.asarray(image.convert("L"))
        height = gray.shape[0]
        body = gray[int(height * 20 / 297): int(height * 279 / 297)]  # between the header and footer margins
        dark_rows = np.flatnonzero((body < 200).any(axis=1))
        fill = (dark_rows.max() + 1) / body.shape[0] if dark_rows.size else 0.0
        if fill < 0.75:
            holes.append((number, round(fill, 2)))
    assert holes == [], f"pages filled to less than 3/4 (page, fill): {holes}"


def visible_code_comments(book_html: str) -> list[str]:
    """Comments of the code cells the PDF shows (not those collapsed behind 'show code')."""
    html_text = re.sub(r"<details.*?</details>", "", book_html, flags=re.S)
    comments = []
    for block in re.findall(r'<div class="cell_input[^"]*".*?<pre>(.*?)</pre>', html_text, re.S):
        code = re.sub(r"<[^>]+>", "", block)
        code = code.replace("&lt;", "<").replace("&gt;", ">").replace("&amp;", "&").replace("&quot;", '"').replace(
            "&#39;", "'")
        comments += [line.split("#", 1)[1] for line in code.splitlines() if "#" in line and "'#" not in line
                     and '"#' not in line]
    return comments


def test_code_comments_wrap_between_words(built_book, pdf_text):
    book_html = built_book.output / "_build" / "singlehtml" / "book.html"
    if not book_html.is_file():
        pytest.skip("the printed HTML is not kept next to this site")
    words = {w for comment in visible_code_comments(book_html.read_text()) for w in re.findall(r"[A-Za-z]{7,}", comment)}
    # the chapters show little code (checks and figure code are collapsed and not printed): a few comments remain
    assert len(words) >= 5, words
    squashed = pdf_text.replace("-", "")
    broken = sorted(w for w in words if w not in squashed)
    assert broken == [], f"words of code comments broken across lines in the PDF: {broken[:10]}"


def test_exercise_titles_stay_with_their_statements(pages):
    bank = exercise_bank()
    checked = 0
    for stem in chapter_stems():
        if "{rotlib-exercises}" not in (ROOT / "chapters" / f"{stem}.md").read_text():
            continue
        for number, exercise_id in enumerate(bank.for_chapter(stem), start=1):
            title = plain_words(bank.title(exercise_id))
            heading = f"Exercise {number}: {title}"
            on = [n for n, text in enumerate(pages) if squash(heading) in squash(text)]
            assert on, f"{exercise_id}: {heading!r} not found"
            first = (fragments(bank.statement(exercise_id, 0), 12) or [""])[0]
            words = [w for w in re.findall(r"[A-Za-z]{4,}", first)][:3]
            # on the title's page (the text layer's order within a page follows the drawing, not the reading:
            # a statement below its title may come first in it)
            text = normalize(pages[on[0]])
            assert all(w in text for w in words), (f"{exercise_id}: its title is on page {on[0] + 1} but its statement "
                                                   f"({first[:40]!r}) is not")
            checked += 1
    assert checked >= 20
