"""The explorables on a phone: 375 x 800 CSS px, touch, dark mode (issue 22).

For every control of every explorable (sliders, number boxes, selects, buttons): brought into view from
below and from above, as a reader scrolling down or back up meets it, the control is wholly on the screen
and not covered, and so is every figure it changes (they stay on the screen above the controls); a touch
tap on every slider moves it, with the figures on the screen. Every control is a target of at least 24 x 24
CSS px (WCAG 2.2, 2.5.8), a slider's thumb too (measured in the pixels of a screenshot). No two labels of a
figure overlap at this size either. Then, on the same load: no sideways scrolling, a touch drag changes the
drawing, its lines and text keep their contrast in dark mode; and last, axe-core checks the mounted explorable.
"""
from __future__ import annotations

import io

import numpy as np
import pytest

from conftest import after_layout
from test_explorables import PAGES, changed_fraction, open_explorable, read_inputs, screenshot
from explorable_visits import (AXE_SCREENS, MOUNTED_AXE, TEXT_BOXES_JS, axe_mounted, check_axe_in_mounted_explorables,
                               overlaps, screen_context)

pytestmark = [pytest.mark.book, pytest.mark.browser]
PHONE = AXE_SCREENS["phone-dark"][0]["viewport"]  # 375 x 800
TARGET = 24

CONTROLS_JS = """b => [...b.querySelectorAll('.rx-controls input, .rx-controls select, .rx-controls button')]
    .map((e, i) => { e.dataset.rxTest = String(i); const r = e.getBoundingClientRect();
        return {i, what: e.dataset.key || e.textContent.trim() || e.tagName, tag: e.tagName, type: e.type || '',
                width: r.width, height: r.height}; })"""

# Bring control i into view as the browser does for a reader (scrollIntoView, nearest edge), coming from
# below (the page scrolled so that the control is under the screen) or from above; then where everything is.
SEEN_JS = """([b, i, from]) => {
    const c = b.querySelector(`[data-rx-test="${i}"]`);
    const top = c.getBoundingClientRect().top + scrollY;
    window.scrollTo(0, from === 'below' ? top - 2 * innerHeight : top + 2 * innerHeight);
    c.scrollIntoView({block: 'nearest', inline: 'nearest'});
    const r = c.getBoundingClientRect(), cx = r.left + r.width / 2, cy = r.top + r.height / 2;
    const hit = document.elementFromPoint(cx, cy);
    // a figure is seen when the points just inside its top and bottom edges show the figure itself (not the
    // page's sticky header or anything else over it)
    const seen = (s, x, y) => { const e = document.elementFromPoint(x, y); return !!e && (e === s || s.contains(e)); };
    const figures = [...b.querySelectorAll('.rx-figures svg')].map(s => { const q = s.getBoundingClientRect();
        const x = (q.left + q.right) / 2, ok = seen(s, x, q.top + 2) && seen(s, x, q.bottom - 2);
        return ok ? [q.top, q.bottom, q.left, q.right] : [-1e6, -1e6, -1e6, -1e6]; });
    return {control: [r.top, r.bottom, r.left, r.right], covered: !(hit && (hit === c || c.contains(hit) || hit.closest('label') && hit.closest('label').htmlFor === c.id)),
            hit: hit ? hit.className || hit.tagName : null, figures, height: innerHeight, width: innerWidth};
}"""


# A select shows its chosen option's text in its box, sized to its widest option unless the column stops it:
# each option is measured in a copy of the select holding that option alone, at its natural width (the
# browser's own sizing: text, padding and the menu arrow); an option wider than the real box is cut off.
SELECTS_CUT_OFF_JS = """b => [...b.querySelectorAll('.rx-controls select')].flatMap(s => {
    const have = s.getBoundingClientRect().width;
    return [...s.options].flatMap(o => {
        const alone = s.cloneNode(false);
        alone.removeAttribute('id');
        alone.append(o.cloneNode(true));
        alone.style.cssText = 'position: absolute; visibility: hidden; width: auto; min-width: 0; max-width: none';
        s.parentElement.append(alone);
        const need = alone.getBoundingClientRect().width;
        alone.remove();
        return need > have + 1 ? [`${s.dataset.key}: "${o.text}" needs ${Math.round(need)} px, the box is ${Math.round(have)} px`] : [];
    });
})"""


def on_screen(rect, height, width, slack=1.0) -> bool:
    top, bottom, left, right = rect
    return top >= -slack and bottom <= height + slack and left >= -slack and right <= width + slack


def thumb_size(page, slider) -> tuple[float, float]:
    """The slider's thumb in CSS px: the bounding box of the pixels of the thumb's colour, with the slider
    at its minimum (the thumb at the left end of the track)."""
    from PIL import Image

    colour = slider.evaluate("""s => { s.value = s.min; s.dispatchEvent(new Event('input', {bubbles: true}));
        const c = getComputedStyle(s.closest('.rotlib-explorable')).getPropertyValue('--rx-focus').trim();
        const probe = document.createElement('span'); probe.style.color = c; document.body.append(probe);
        const rgb = getComputedStyle(probe).color.match(/\\d+/g).slice(0, 3).map(Number); probe.remove(); return rgb; }""")
    scale = page.evaluate("() => devicePixelRatio")
    image = np.asarray(Image.open(io.BytesIO(slider.screenshot())).convert("RGB"), dtype=float)
    close = np.sqrt(((image - np.array(colour)) ** 2).sum(axis=2)) < 40
    rows, cols = np.nonzero(close)
    if not len(rows):
        return 0.0, 0.0
    return (cols.max() - cols.min() + 1) / scale, (rows.max() - rows.min() + 1) / scale


@pytest.mark.parametrize("name", sorted(PAGES))
def test_phone_figures_stay_with_their_controls_and_targets_are_big_enough(browser_context, site_url, axe_source,
                                                                         name):
    """(Its load then ends with the phone's axe test, below: the same screen, AXE_SCREENS["phone-dark"].)"""
    context, record = screen_context(browser_context, "phone-dark", reduced_motion="reduce")
    page, box = open_explorable(context, site_url, name)
    handle = box.element_handle()
    controls = box.evaluate(CONTROLS_JS)
    assert controls, f"{name}: no controls"
    small = [(c["what"], round(c["width"], 1), round(c["height"], 1)) for c in controls
             if c["width"] < TARGET or c["height"] < TARGET]
    assert small == [], f"{name}: targets under {TARGET} x {TARGET} CSS px: {small}"
    cut_off = box.evaluate(SELECTS_CUT_OFF_JS)
    assert cut_off == [], f"{name}: options cut off in their select at 375 px: {cut_off}"
    problems = []
    for c in controls:
        for side in ("below", "above"):
            seen = page.evaluate(SEEN_JS, [handle, c["i"], side])
            if not on_screen(seen["control"], seen["height"], seen["width"]) or seen["covered"]:
                problems.append(f"{c['what']} (from {side}): not wholly visible {seen['control']}, covered by {seen['hit']}")
            off = [f for f in seen["figures"] if not on_screen(f, seen["height"], seen["width"])]
            if off:
                problems.append(f"{c['what']} (from {side}): a figure is off the screen {off} (control at {seen['control']})")
    assert problems == [], f"{name} at 375 x 800:\n" + "\n".join(problems)

    ranges = box.locator("input.rx-range")
    for k in range(ranges.count()):
        slider = ranges.nth(k)
        width, height = thumb_size(page, slider)
        assert width >= TARGET - 0.5 and height >= TARGET - 0.5, f"{name}: the thumb of {slider.get_attribute('data-key')} is {width} x {height} CSS px"
        key = slider.get_attribute("data-key")
        slider.evaluate("s => s.scrollIntoView({block: 'nearest'})")
        before = read_inputs(box)[key]
        r = slider.bounding_box()
        page.touchscreen.tap(r["x"] + 0.8 * r["width"], r["y"] + r["height"] / 2)
        assert read_inputs(box)[key] != before, f"{name}: a tap on the slider {key} did not move it"
        seen = page.evaluate(SEEN_JS, [handle, slider.get_attribute("data-rx-test"), "below"])
        assert all(on_screen(f, seen["height"], seen["width"]) for f in seen["figures"]), f"{name}: {key}: {seen}"

    box.scroll_into_view_if_needed()
    found = overlaps(box.evaluate(TEXT_BOXES_JS))
    assert found == [], f"{name}: labels overlap at 375 px: {found}"
    assert page.evaluate("() => document.documentElement.scrollWidth") <= PHONE["width"] + 1
    assert record.problems() == [], f"{name}: " + "\n".join(record.problems())
    DARK_TOUCH[name] = dark_touch_seen(context, page, box, record)
    MOUNTED_AXE["phone-dark", name] = axe_mounted(page, box, axe_source, record)


def test_axe_finds_no_wcag_violation_in_the_mounted_explorables_on_a_phone(browser_context, site_url, axe_source):
    """At 375 px in dark mode, on the loads of the test above (its last step)."""
    check_axe_in_mounted_explorables(browser_context, site_url, axe_source, "phone-dark")


CONTRAST_JS = """b => {
    const parse = css => (css.match(/[\\d.]+/g) || ['0', '0', '0']).slice(0, 3).map(Number);
    const lum = ([r, g, bl]) => {
        const f = c => { c /= 255; return c <= 0.03928 ? c / 12.92 : Math.pow((c + 0.055) / 1.055, 2.4); };
        return 0.2126 * f(r) + 0.7152 * f(g) + 0.0722 * f(bl);
    };
    const ratio = (a, c) => { const [x, y] = [lum(a), lum(c)].sort((p, q) => q - p); return (x + 0.05) / (y + 0.05); };
    const svg = b.querySelector('svg.rx-view');
    const back = parse(getComputedStyle(svg).backgroundColor);
    const lines = [...svg.querySelectorAll('line.rx-shaft, path:not(.rx-grid):not(.rx-behind)')]
        .filter(e => getComputedStyle(e).opacity === '1')
        .map(e => ratio(parse(getComputedStyle(e).stroke), back));
    const panel = parse(getComputedStyle(b).backgroundColor);
    const text = [...b.querySelectorAll('td, label, .rx-live, legend')].map(e => ratio(parse(getComputedStyle(e).color), panel));
    return {lines, text};
}"""

DARK_TOUCH: dict[str, dict] = {}  # name -> dark_touch_seen() on the phone test's load, for this worker's tests
CROWDED_TABLES_JS = ("b => [...b.querySelectorAll('.rx-table-wrap')].filter(w => w.scrollWidth > w.clientWidth + 1)"
                     ".map(w => w.dataset.table)")


def dark_touch_seen(context, page, box, record) -> dict:
    """On a phone in dark mode: the theme, the page's width, the tables too wide for it, how much of the drawing
    a touch drag on the figure changes (the fraction of its pixels), the page's width after, the contrast of the
    drawing's lines and of the text; and what the browser reported."""
    seen = {"theme": page.evaluate("() => document.documentElement.dataset.theme"),
            "width": page.evaluate("() => document.documentElement.scrollWidth"),
            "crowded": box.evaluate(CROWDED_TABLES_JS)}
    view = box.locator("svg.rx-view").first
    view.scroll_into_view_if_needed()
    before = screenshot(box)
    bounds = view.bounding_box()
    x, y = bounds["x"] + bounds["width"] * 0.6, bounds["y"] + bounds["height"] * 0.4
    cdp = context.new_cdp_session(page)
    cdp.send("Input.dispatchTouchEvent", {"type": "touchStart", "touchPoints": [{"x": x, "y": y}]})
    for k in range(1, 9):
        cdp.send("Input.dispatchTouchEvent", {"type": "touchMove", "touchPoints": [{"x": x + 6 * k, "y": y + 3 * k}]})
    cdp.send("Input.dispatchTouchEvent", {"type": "touchEnd", "touchPoints": []})
    after_layout(page)
    seen["changed"] = changed_fraction(before, screenshot(box))
    seen["width_after"] = page.evaluate("() => document.documentElement.scrollWidth")
    seen["contrast"] = box.evaluate(CONTRAST_JS)
    seen["problems"] = record.problems()
    return seen


@pytest.mark.parametrize("name", sorted(PAGES))
def test_phone_dark_touch(browser_context, site_url, name):
    """375 px, dark mode, touch: no sideways scrolling, a touch drag changes the drawing, lines and text keep
    their contrast against the figure's background. Measured on the load of the phone test above (after its
    taps); an explorable whose phone test did not reach its end in this worker is loaded for it."""
    if name not in DARK_TOUCH:
        context, record = screen_context(browser_context, "phone-dark", reduced_motion="reduce")
        page, box = open_explorable(context, site_url, name)
        DARK_TOUCH[name] = dark_touch_seen(context, page, box, record)
    seen = DARK_TOUCH[name]
    assert seen["theme"] == "dark"
    assert seen["width"] <= PHONE["width"] + 1, f"{name}: page is {seen['width']}px wide at {PHONE['width']}px"
    assert seen["crowded"] == [], f"{name}: tables wider than the phone (they would scroll): {seen['crowded']}"
    assert seen["changed"] > 0.005, f"{name}: a touch drag did not change the drawing"
    assert seen["width_after"] <= PHONE["width"] + 1
    contrast = seen["contrast"]
    assert contrast["lines"] and min(contrast["lines"]) >= 3, f"{name}: a line is hard to see in dark mode: {contrast}"
    assert min(contrast["text"]) >= 4.5, f"{name}: text is hard to read in dark mode: {contrast}"
    assert seen["problems"] == [], f"{name}: " + "\n".join(seen["problems"])
