"""Explorables visited once for several tests that ask the same screen (the page, the context's options) of them.

A chapter page with its explorable mounted is the costly part of such a test, in the browser's work: a fresh
context, a page of a megabyte, a bundle. Where tests ask the same screen, the first one's load measures for the
others too, as its later steps, and leaves the result in a dict of this worker (xdist's --dist loadfile keeps a
file's tests on one worker): the 1280 px label probes and axe-core on the keyboard-and-pointer test's load
(test_explorables.py), the phone's axe-core and dark touch on the phone test's load (test_explorables_phone.py).
A test whose result is missing (that load failed before it, or did not run: -k) loads the page for itself.
"""
from __future__ import annotations

from page_survey import AXE_RUN, AXE_TAGS, assert_axe_clean

PAGES = {"frame": "rotation_matrices", "euler": "euler_angles", "gimbal": "gimbal_lock", "complex": "complex_numbers",
         "product": "quaternions", "rodrigues": "axis_angle", "halfangle": "quaternion_rotation", "slerp": "interpolation",
         "poses": "poses", "gyro": "angular_velocity", "averaging": "averaging"}


def page_url(site_url: str, name: str) -> str:
    return f"{site_url}/chapters/{PAGES[name]}.html"


def box_selector(name: str) -> str:
    return f'.rotlib-explorable[data-explorable="{name}"]'


def open_explorable(context, site_url: str, name: str, requests: list | None = None):
    page = context.new_page()
    if requests is not None:
        page.on("request", lambda r: requests.append(r.url))
    page.goto(page_url(site_url, name), wait_until="load")
    box = page.locator(box_selector(name))
    assert box.count() == 1, f"{name}: {box.count()} explorables on {PAGES[name]}"
    box.scroll_into_view_if_needed()
    page.wait_for_selector(f"{box_selector(name)}[data-ready]")
    return page, box


TEXT_BOXES_JS = """b => [...b.querySelectorAll('svg text')].map(t => {
    const r = t.getBoundingClientRect();
    return {text: t.textContent, svg: [...b.querySelectorAll('svg')].indexOf(t.ownerSVGElement),
            x0: r.left, y0: r.top, x1: r.right, y1: r.bottom};
}).filter(r => r.x1 - r.x0 > 0 && getComputedStyle(b).display !== 'none')"""


def overlaps(boxes: list[dict], slack: float = 1.0) -> list[tuple[str, str]]:
    """Pairs of labels of the same figure whose boxes overlap by more than ``slack`` px both ways."""
    out = []
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            if a["svg"] != b["svg"]:
                continue
            wide = min(a["x1"], b["x1"]) - max(a["x0"], b["x0"])
            high = min(a["y1"], b["y1"]) - max(a["y0"], b["y0"])
            if wide > slack and high > slack:
                out.append((a["text"], b["text"]))
    return out


LABELS_OUTSIDE_JS = """b => [...b.querySelectorAll('svg text')].map(t => {
    const r = t.getBoundingClientRect(), s = t.ownerSVGElement.getBoundingClientRect();
    return {text: t.textContent, by: Math.max(s.left - r.left, r.right - s.right, s.top - r.top, r.bottom - s.bottom)};
}).filter(t => t.by > 0.5)"""

NUMBER_BOX_LEFTS_JS = ("b => [...b.querySelectorAll('.rx-slider .rx-number')].filter(n => n.getClientRects().length)"
                       ".map(n => n.getBoundingClientRect().left)")

# The two screens on which axe-core checks every mounted explorable: the browser context's options and the theme
# the reader chose. The loads of other tests on the same screen (test_explorables.py's keyboard-and-pointer test at
# 1280 px, test_explorables_phone.py's phone test) run it as their last step and leave the result in MOUNTED_AXE.
AXE_SCREENS = {
    "phone-dark": ({"viewport": {"width": 375, "height": 800}, "device_scale_factor": 2, "is_mobile": True,
                    "has_touch": True, "color_scheme": "dark"}, "dark"),
    "desk-light": ({"viewport": {"width": 1280, "height": 900}, "color_scheme": "light"}, "light"),
}
MOUNTED_AXE: dict[tuple[str, str], dict] = {}  # (screen, name) -> what axe_mounted() found, for this worker's tests


def theme_script(theme: str) -> str:
    return f"try {{ localStorage.setItem('theme', '{theme}'); localStorage.setItem('mode', '{theme}'); }} catch (e) {{}}"


def screen_context(browser_context, screen: str, **extra):
    """(context, record) of AXE_SCREENS[screen], with the reader's theme set before the page's scripts run."""
    options, theme = AXE_SCREENS[screen]
    context, record = browser_context(**options, **extra)
    context.add_init_script(theme_script(theme))
    return context, record


def axe_mounted(page, box, axe_source: str, record) -> dict:
    """axe-core over the mounted explorable ``box`` (its number boxes, messages, tables, figures), with a message
    showing in its first number box; and what the browser reported over the whole load."""
    number = box.locator("input.rx-number").first
    number.fill("abc")
    number.press("Enter")
    page.add_script_tag(content=axe_source)
    violations = page.evaluate(AXE_RUN.replace("axe.run(document", "axe.run(document.querySelector('.rotlib-explorable')"),
                               AXE_TAGS)
    return {"violations": violations, "problems": record.problems()}


def check_axe_in_mounted_explorables(browser_context, site_url: str, axe_source: str, screen: str) -> None:
    """The page-wide axe test runs before the explorables load (they wait until scrolled near): here each one is
    mounted first, then axe checks it. An explorable whose visit on ``screen`` did not reach its end in this worker
    (it failed earlier, or was not selected) is loaded here for it, on a context of that screen."""
    for name in sorted(PAGES):
        if (screen, name) not in MOUNTED_AXE:
            context, record = screen_context(browser_context, screen)
            page, box = open_explorable(context, site_url, name)
            MOUNTED_AXE[screen, name] = axe_mounted(page, box, axe_source, record)
            page.close()
    assert_axe_clean({name: MOUNTED_AXE[screen, name] for name in sorted(PAGES)}, "violations")


LABEL_STATES: dict[tuple[str, int], dict] = {}  # (name, width) -> label_probes(), for this worker's tests
LABEL_WIDTHS = (375, 1280)


def label_probes(page, box, record) -> dict:
    """What both label tests ask of a mounted explorable: the number boxes' left edges; at the state it is in and
    after each preset, the box of every label (TEXT_BOXES_JS) and the labels sticking out of their figure
    (LABELS_OUTSIDE_JS); and what the browser reported so far. (It clicks every preset: the explorable is left
    at the last one.)"""
    lefts = box.evaluate(NUMBER_BOX_LEFTS_JS)
    states = [("the default state", box.evaluate(TEXT_BOXES_JS), box.evaluate(LABELS_OUTSIDE_JS))]
    for preset in box.locator(".rx-preset").all():
        preset.click()
        states.append((f"preset {preset.text_content()!r}", box.evaluate(TEXT_BOXES_JS), box.evaluate(LABELS_OUTSIDE_JS)))
    return {"lefts": lefts, "states": states, "problems": record.problems()}


def label_states(browser_context, site_url: str, name: str, width: int) -> dict:
    """label_probes() of explorable ``name`` at ``width`` px with reduced motion, right after it is mounted. At
    1280 px the keyboard-and-pointer test's load (the desk-light screen) leaves them here; otherwise, and if that
    test did not reach them in this worker, a load of their own."""
    if (name, width) not in LABEL_STATES:
        if width == 1280:
            context, record = screen_context(browser_context, "desk-light", reduced_motion="reduce")
        else:
            context, record = browser_context(viewport={"width": width, "height": 812}, reduced_motion="reduce")
        page, box = open_explorable(context, site_url, name)
        LABEL_STATES[name, width] = label_probes(page, box, record)
        page.close()
    return LABEL_STATES[name, width]
