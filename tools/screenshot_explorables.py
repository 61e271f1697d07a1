"""Screenshots of the eleven explorables of a built site, each mounted explorable element alone (not the page):
at 375 x 812 px as a phone (touch, dark colour scheme) and at 1280 x 900 px (light).

Usage: python tools/screenshot_explorables.py [BUILT_HTML_DIR] [OUT_DIR]
(defaults: _build/html and docs/screenshots/explorables). Writes <name>-375-dark.png and <name>-1280-light.png,
offline (every request leaving the site is aborted), with reduced motion. Uses Debian's Chromium through
tools/site_browser.py (never a browser playwright downloads).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "tools"), str(ROOT / "bench")]
from bench_explorables import PAGES  # noqa: E402  (explorable -> its chapter)
from site_browser import after_layout, browser_on_site, wait_until  # noqa: E402

SCREENS = {  # file suffix: browser context options, the book's theme
    "375-dark": ({"viewport": {"width": 375, "height": 812}, "is_mobile": True,
                  "has_touch": True, "color_scheme": "dark"}, "dark"),
    "1280-light": ({"viewport": {"width": 1280, "height": 900}, "color_scheme": "light"}, "light"),
}
THEME_JS = "theme => { try { localStorage.setItem('theme', theme); localStorage.setItem('mode', theme); } catch (e) {} }"


def shoot(browser, base: str, name: str, screen: str, out: Path) -> Path:
    options, theme = SCREENS[screen]
    context = browser.new_context(reduced_motion="reduce", **options)
    context.route("**/*", lambda route, request: route.continue_() if request.url.startswith(base) else route.abort())
    context.add_init_script(f"({THEME_JS})({theme!r})")
    page = context.new_page()
    page.goto(f"{base}/chapters/{PAGES[name]}.html", wait_until="load")
    if page.evaluate("() => document.documentElement.dataset.theme") != theme:
        raise RuntimeError(f"{name}: the page did not take the {theme} theme")
    box = page.locator(f'.rotlib-explorable[data-explorable="{name}"]')
    box.scroll_into_view_if_needed()
    wait_until(page, "s => document.querySelector(s).dataset.ready", f"the {name} explorable to be ready",
               arg=f'.rotlib-explorable[data-explorable="{name}"]')
    # A window as tall as the explorable: a taller element is captured beyond the viewport, with the page's
    # sticky header and skip link painted over it.
    height = page.evaluate("s => Math.ceil(document.querySelector(s).getBoundingClientRect().height)",
                           f'.rotlib-explorable[data-explorable="{name}"]')
    page.set_viewport_size({"width": options["viewport"]["width"], "height": max(options["viewport"]["height"], height + 120)})
    box.scroll_into_view_if_needed()
    after_layout(page)
    path = out / f"{name}-{screen}.png"
    box.screenshot(path=str(path), animations="disabled")
    context.close()
    return path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("site", nargs="?", type=Path, default=ROOT / "_build" / "html")
    parser.add_argument("out", nargs="?", type=Path, default=ROOT / "docs" / "screenshots" / "explorables")
    parser.add_argument("--only", nargs="+", choices=sorted(PAGES), default=None)
    args = parser.parse_args(argv)
    if not (args.site / "chapters").is_dir():
        parser.error(f"{args.site} is not a built site (no chapters/ in it); build it with tools/build_book.py")
    args.out.mkdir(parents=True, exist_ok=True)
    with browser_on_site(args.site) as (browser, base):
        for name in args.only or PAGES:
            for screen in SCREENS:
                path = shoot(browser, base, name, screen, args.out)
                print(f"{path.relative_to(args.out.parent) if path.is_relative_to(args.out.parent) else path}: "
                      f"{path.stat().st_size / 1000:.0f} KB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
