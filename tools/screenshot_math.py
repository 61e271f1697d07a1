"""Screenshots of the three formulas issue 21 names as the worst on a phone, at 375 px, light and dark.

The formulas: the proof under the Jacobian theorem in Gimbal lock ("det J_A = 1·((−sin α)(sin α cos β)
− …"), the projection in "Job two" of Rotation matrices ("ᴬP_x = P·X̂_A = (X̂_B·X̂_A)ᴮP_x + …") and the solution of the
quaternion product exercise in Quaternions, opened ("pq = (ae − bf − cg − dh) + …"). Each shot is the block
that holds the formula (its paragraph; in the solution, from its "Show solution" on), the viewport's whole
width, on the page survey's phone (tests/page_survey.py: 375 x 812 CSS px, touch, device scale 2), in Debian's
Chromium; stored as palette PNGs (`docs/screenshots/phone-math/<page>-<label>-<light|dark>.png`).

Usage: python tools/screenshot_math.py --site _build/html --label after [--out docs/screenshots/phone-math]
(``--label before`` for a build of the commit before the change, e.g. d48f9cc^, built in a scratch clone)
"""
from __future__ import annotations

import argparse
import io
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "tools"), str(ROOT / "tests")]
from page_survey import DARK_STORAGE, LIGHT_STORAGE, PHONE  # noqa: E402
from measure_math import PUT_IN_EVERY_VARIANT_JS  # noqa: E402
from site_browser import after_layout, browser_on_site, wait_for_math  # noqa: E402

# page name (of the PNG) -> (the page in the site, a text of the block that holds the formula (prose, outside
# the formula), whether it is in a solution to open first)
SHOTS = {
    "gimbal_lock": ("chapters/gimbal_lock.html", "along its first column", False),
    "rotation_matrices": ("chapters/rotation_matrices.html", "is its projection on", False),
    "quaternions": ("chapters/quaternions.html", "With $p = a + bi + cj + dk$ and $q = e + fi + gj + hk$:", True),
}
MODES = {"light": ("light", LIGHT_STORAGE), "dark": ("dark", DARK_STORAGE)}
MARGIN = 12  # CSS px above and below the block
PALETTE = 64  # colours of the stored PNG (anti-aliased text on one background needs few)

# The innermost paragraph or list item whose own text (formulas left out) holds the anchor's (its $...$ left
# out); in a solution, the <details> is opened (and the variant shown) first.
FIND_JS = """([anchor, solution]) => {
    """ + PUT_IN_EVERY_VARIANT_JS + """
    const prose = el => [...el.childNodes].map(n => n.nodeType === Node.TEXT_NODE ? n.data
        : n.nodeType === Node.ELEMENT_NODE && !n.matches('mjx-container, .math, script') ? prose(n) : ' ').join('');
    const wanted = anchor.replace(/\\$[^$]*\\$/g, ' ').replace(/\\s+/g, ' ').trim();
    const holding = [...document.querySelectorAll('p, li, dd')]
        .filter(b => prose(b).replace(/\\s+/g, ' ').includes(wanted));
    const innermost = holding.filter(b => !holding.some(other => other !== b && b.contains(other)));
    // (an exercise has several variants, one shown: its solution first)
    const block = innermost.find(b => !b.closest('.rotlib-hidden')) || innermost[0];
    if (!block) return null;
    if (solution) {
        const details = block.closest('details');
        if (!details) return null;
        const variant = block.closest('.rotlib-hidden');
        if (variant) variant.classList.remove('rotlib-hidden');
        details.open = true;
        const summary = details.querySelector(':scope > summary');
        if (summary) summary.dataset.rotlibShot = '1';  // ("Show solution" in the shot too)
    }
    block.scrollIntoView({block: 'center'});
    block.dataset.rotlibShot = '1';
    return true;
}"""
BOX_JS = """() => {
    const boxes = [...document.querySelectorAll('[data-rotlib-shot]')].map(e => e.getBoundingClientRect());
    return {top: Math.min(...boxes.map(r => r.top)), bottom: Math.max(...boxes.map(r => r.bottom))};
}"""


def shoot(page, url: str, anchor: str, solution: bool) -> bytes:
    page.goto(url, wait_until="load")
    wait_for_math(page)
    if not page.evaluate(FIND_JS, [anchor, solution]):
        raise LookupError(f"{url}: no paragraph holds {anchor!r}" + (" inside a solution" if solution else ""))
    after_layout(page)
    box = page.evaluate(BOX_JS)
    top, bottom = max(0, box["top"] - MARGIN), min(PHONE["height"], box["bottom"] + MARGIN)
    return page.screenshot(clip={"x": 0, "y": top, "width": PHONE["width"], "height": bottom - top})


def small_png(png: bytes) -> bytes:
    from PIL import Image

    image = Image.open(io.BytesIO(png)).convert("RGB").quantize(colors=PALETTE)
    out = io.BytesIO()
    image.save(out, format="PNG", optimize=True)
    return out.getvalue()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--site", type=Path, default=ROOT / "_build" / "html")
    parser.add_argument("--label", required=True, help="before or after (part of the file name)")
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "screenshots" / "phone-math")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    with browser_on_site(args.site) as (browser, url):
        for mode, (scheme, storage) in MODES.items():
            context = browser.new_context(viewport=PHONE, device_scale_factor=2, is_mobile=True,
                                          has_touch=True, color_scheme=scheme)
            context.add_init_script(storage)
            page = context.new_page()
            for name, (path, anchor, solution) in SHOTS.items():
                target = args.out / f"{name}-{args.label}-{mode}.png"
                target.write_bytes(small_png(shoot(page, f"{url}/{path}", anchor, solution)))
                print(f"{target.relative_to(ROOT) if target.is_relative_to(ROOT) else target}: "
                      f"{target.stat().st_size // 1024} KB")
            context.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
