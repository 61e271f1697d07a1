"""The explorables' drawings and number boxes, checked where they once went wrong (issue 22). (The labels'
overlap and fit, also of issue 22, are checked in test_explorables.py, on its loads.)

- complex: the arc that marks theta runs from arg z to arg z + theta, at the radius it is drawn at; the
  e^(i theta) label crosses no arrow.
- euler: "turns applied" typed out of its range is clamped (no error, the last frame stays drawn); the
  matrices, the captions and the angle between follow the number of turns (rotlib's products of the first
  k elementary turns).
- gimbal: the dots of the rates over the Jacobian's column headers are centred over their letters; the
  change of the angles after the 2 degree turn is wrapped into (-180, 180] (at beta = -90 the gamma change
  is -90, not +270).
- number boxes: bad input keeps the last good value and the box says why; a value out of range is clamped
  and the box names the range; the message reaches the aria-live sentence; the figure, the slider and the
  box agree after every keystroke, before Enter.
"""
from __future__ import annotations

import math
import re

import numpy as np
import pytest

import rotlib
from test_explorables import assert_agrees, open_explorable, rad, read_inputs, read_outputs, set_number, zyx

pytestmark = [pytest.mark.book, pytest.mark.browser]
WAIT_MS = 60000

ARC_JS = """b => {
    const v = b.explorable.v, path = b.querySelector('svg.rx-view path.rx-c-o');
    const pts = path.getAttribute('d').match(/[-\\d.]+/g).map(Number);
    const out = [];
    for (let i = 0; i < pts.length; i += 2) { out.push([(pts[i] - v.size / 2) / v.scale, (v.size / 2 - pts[i + 1]) / v.scale]); }
    return out;
}"""


def segment_hits_box(x1, y1, x2, y2, box) -> bool:
    """Does the segment cross the box (left, top, right, bottom)? Sampled finely: the boxes are > 5 px."""
    return any(box[0] <= x1 + t * (x2 - x1) <= box[2] and box[1] <= y1 + t * (y2 - y1) <= box[3]
               for t in np.linspace(0, 1, 400))


SHAFTS_AND_LABEL_JS = """(b, label) => {
    const svg = b.querySelector('svg.rx-view');
    const t = [...svg.querySelectorAll('text')].find(e => e.textContent === label), r = t.getBBox();
    const shafts = [...svg.querySelectorAll('line.rx-shaft')].map(l => ({cls: l.getAttribute('class'),
        xy: ['x1', 'y1', 'x2', 'y2'].map(k => Number(l.getAttribute(k)))}));
    return {box: [r.x, r.y, r.x + r.width, r.y + r.height], shafts};
}"""


@pytest.mark.parametrize("z, theta", [((4, 1), 30), ((-2, 3), -60), ((1, 0), 90), ((0.5, -3), 150)])
def test_complex_arc_runs_from_z_to_z_turned_and_the_label_is_off_the_arrows(browser_context, site_url, z, theta):
    context, record = browser_context(viewport={"width": 1280, "height": 900})
    page, box = open_explorable(context, site_url, "complex")
    for key, value in (("x", z[0]), ("y", z[1]), ("theta", theta)):
        set_number(box, key, value)
    assert_agrees("complex", box, f"z = {z}, theta = {theta}")
    points = np.array(box.evaluate(ARC_JS))
    start, r = math.atan2(z[1], z[0]), math.hypot(*z)
    angles = np.unwrap(np.arctan2(points[:, 1], points[:, 0]))
    assert abs(math.remainder(angles[0] - start, 2 * math.pi)) < 0.02, (np.degrees(angles[0]), math.degrees(start))
    assert abs((angles[-1] - angles[0]) - rad(theta)) < 0.02, np.degrees(angles[-1] - angles[0])
    assert np.allclose(np.hypot(points[:, 0], points[:, 1]), 0.45 * r, atol=0.02)
    found = box.evaluate(SHAFTS_AND_LABEL_JS, "e^iθ")
    crossed = [s["cls"] for s in found["shafts"] if "rx-c-ink" not in s["cls"] and segment_hits_box(*s["xy"], found["box"])]
    assert crossed == [], f"the e^iθ label lies on the arrows {crossed}"
    assert record.problems() == []


def type_into(page, number, text: str, check=None):
    """Select the box's text and type ``text`` key by key (each key an input event); ``check()`` after each."""
    number.focus()
    number.press("Control+a")
    number.press("Backspace")
    if check:
        check()
    for ch in text:
        page.keyboard.type(ch)
        if check:
            check()


def test_euler_turns_applied_out_of_range_is_clamped_and_everything_follows_the_turns(browser_context, site_url):
    context, record = browser_context(viewport={"width": 1280, "height": 900})
    page, box = open_explorable(context, site_url, "euler")
    step = box.locator('input.rx-number[data-key="step"]')
    for typed, used in (("4", 3), ("-1", 0), ("7", 3)):
        type_into(page, step, typed)
        assert record.problems() == [], f"typing {typed}: {record.problems()}"
        assert box.locator('input.rx-range[data-key="step"]').input_value() == str(used)
        message = box.locator('[data-msg="step"]').text_content()
        assert "0 to 3" in message and str(used) in message, message
        labels = box.evaluate("b => [...b.querySelectorAll('svg.rx-view')].map(s => [...s.querySelectorAll('text')].map(t => t.textContent))")
        final = "B" if used == 3 else None
        assert all(any(t == f"x_{final}" for t in texts) for texts in labels) if final else all(texts for texts in labels)
        step.press("Enter")
        assert step.input_value() == str(used)
        assert_agrees("euler", box, f"typing {typed} into turns applied")
    slider = box.locator('input.rx-range[data-key="step"]')
    box.locator('input.rx-number[data-key="a2"]').fill("20")
    box.locator('input.rx-number[data-key="a2"]').press("Enter")
    for k in (3, 2, 1, 0):
        slider.evaluate("(s, k) => { s.value = String(k); s.dispatchEvent(new Event('input', {bubbles: true})); }", k)
        shown = assert_agrees("euler", box, f"{k} turns applied")
        assert shown["step"] == k
        captions = box.locator("figcaption").all_text_contents()
        if k < 3:
            assert all(f"first {k} of 3 turns" in c for c in captions), captions
        assert all(c.count(" about ") == k for c in captions), captions
    assert record.problems() == []


DOTS_JS = """b => [...b.querySelectorAll('[data-table="jacobian"] thead th')].filter(th => th.textContent.trim()).map(th => {
    // the letter and its dot: drawn as elements, or (before) a letter followed by the combining dot U+0307
    const dot = th.querySelector('.rx-dot'), base = th.querySelector('.rx-dot-base');
    let d, l;
    if (dot && base) { d = dot.getBoundingClientRect(); l = base.getBoundingClientRect(); } else {
        const node = [...th.childNodes].find(n => n.nodeType === 3 && n.textContent.includes('\\u0307'));
        const i = node.textContent.indexOf('\\u0307'), range = document.createRange();
        range.setStart(node, i - 1); range.setEnd(node, i); l = range.getBoundingClientRect();
        range.setStart(node, i); range.setEnd(node, i + 1); d = range.getBoundingClientRect();
    }
    return {header: th.textContent, dot: [d.left, d.top, d.right, d.bottom], letter: [l.left, l.top, l.right, l.bottom]};
})"""


def test_gimbal_rate_dots_sit_over_their_letters(browser_context, site_url):
    context, record = browser_context(viewport={"width": 1280, "height": 900})
    page, box = open_explorable(context, site_url, "gimbal")
    headers = box.evaluate(DOTS_JS)
    assert len(headers) == 3, headers
    for h in headers:
        (dx0, dy0, dx1, dy1), (lx0, ly0, lx1, ly1) = h["dot"], h["letter"]
        assert dx1 - dx0 > 0.5 and dy1 - dy0 > 0.5, f"{h['header']}: no dot drawn {h}"
        assert abs((dx0 + dx1) / 2 - (lx0 + lx1) / 2) <= 0.15 * (lx1 - lx0) + 0.5, f"{h['header']}: the dot is not over its letter {h}"
        assert dy1 <= ly0 + 0.3 * (ly1 - ly0), f"{h['header']}: the dot is not above its letter {h}"
    assert record.problems() == []


def wrapped(x: float) -> float:
    y = math.fmod(math.fmod(x, 360) + 360, 360)
    return y - 360 if y > 180 else y


@pytest.mark.parametrize("angles", [(20, -90, -150), (170, -90, 40), (100, -90, -170), (20, 90, 40), (20, -89, 40), (20, 30, 40)])
def test_gimbal_change_after_the_nudge_is_wrapped(browser_context, site_url, angles):
    """At beta = -90 (20, -90, -150) the gamma change was once reported as +270 degrees instead of -90."""
    context, record = browser_context(viewport={"width": 1280, "height": 900}, reduced_motion="reduce")
    page, box = open_explorable(context, site_url, "gimbal")
    for key, value in zip(("alpha", "beta", "gamma"), angles):
        set_number(box, key, value)
    before = read_inputs(box)
    box.locator("button", has_text="lost direction").click()
    after = read_inputs(box)
    lost = np.cross([0, 0, 1], rotlib.rot_z(rad(before["alpha"])) @ [0, 1, 0])
    turned = rotlib.axis_angle_to_matrix(lost, rad(2.0)) @ zyx([before["alpha"], before["beta"], before["gamma"]])
    assert np.allclose(zyx([after["alpha"], after["beta"], after["gamma"]]), turned, atol=1e-4)
    shown = read_outputs(box)["jump"]
    expected = [wrapped(after[k] - before[k]) for k in ("alpha", "beta", "gamma")]
    assert all(-180 < x <= 180 for x in shown), shown
    assert np.allclose(shown, expected, atol=0.006), (shown, expected, before, after)
    page.wait_for_function("b => b.querySelector('.rx-live').textContent.includes('changed the angles')",
                           arg=box.element_handle(), timeout=WAIT_MS)
    said = [float(x.replace("−", "-")) for x in re.findall(r"changed the angles by ([^d]*) degrees",
                                                           box.locator(".rx-live").text_content())[0].split(",")]
    assert np.allclose(said, expected, atol=0.06), said
    assert record.problems() == []


# ---- number boxes ----------------------------------------------------------------------------------------

BAD = [("abc", "not a number"), ("", "Empty"), ("1e309", "too large"), ("--5", "not a number"),
       ("1,5", "point"), ("0x10", "decimal")]


def agreement(box, key: str, step: float) -> dict:
    """The slider, the box and the figure's numbers at this moment: the figure agrees with the value in use
    (rotlib from the other boxes and this value), the slider shows it (to half a step), and the box shows it
    or its message says what was used instead."""
    state = box.evaluate("""(b, key) => ({range: Number(b.querySelector(`input.rx-range[data-key="${key}"]`).value),
        text: b.querySelector(`input.rx-number[data-key="${key}"]`).value,
        message: b.querySelector(`[data-msg="${key}"]`).textContent,
        used: b.explorable.controls[key].get()})""", key)
    inputs = read_inputs(box)
    inputs[key] = state["used"]
    M = zyx([inputs["alpha"], inputs["beta"], inputs["gamma"]])
    shown = np.array(read_outputs(box)["matrix"])
    assert np.max(np.abs(shown - M.ravel())) <= 1e-4, f"the figure does not use the value {state}"
    assert abs(state["range"] - state["used"]) <= step / 2 + 1e-9, f"the slider disagrees {state}"
    try:
        typed = float(state["text"].replace("−", "-"))
    except ValueError:
        typed = None
    if typed is None or not math.isfinite(typed) or abs(typed - state["used"]) > 1e-9:
        assert state["message"], f"the box shows {state['text']!r} but {state['used']} is used, and says nothing"
    return state


def test_number_boxes_keep_the_last_good_value_clamp_and_say_so(browser_context, site_url):
    context, record = browser_context(viewport={"width": 1280, "height": 900})
    page, box = open_explorable(context, site_url, "gimbal")
    alpha = box.locator('input.rx-number[data-key="alpha"]')
    type_into(page, alpha, "12.5", lambda: agreement(box, "alpha", 1))
    alpha.press("Enter")
    assert agreement(box, "alpha", 1)["used"] == 12.5
    for text, reason in BAD:
        type_into(page, alpha, text, lambda: agreement(box, "alpha", 1))
        alpha.press("Enter")
        state = agreement(box, "alpha", 1)
        assert state["used"] == 12.5 and state["text"] == "12.5", f"{text!r}: {state}"
        assert reason in state["message"] and "kept 12.5" in state["message"], f"{text!r}: {state}"
        assert alpha.get_attribute("aria-invalid") == "true"
        page.wait_for_function("([b, m]) => b.querySelector('.rx-live').textContent.includes(m)",
                               arg=[box.element_handle(), state["message"]], timeout=WAIT_MS)
        assert_agrees("gimbal", box, f"typing {text!r}")
    for text, used, named in (("99999", 180, "−180 to 180°"), ("-200", -180, "−180 to 180°")):
        type_into(page, alpha, text, lambda: agreement(box, "alpha", 1))
        alpha.press("Enter")
        state = agreement(box, "alpha", 1)
        assert state["used"] == used and state["text"] == str(used), state
        assert named in state["message"] and f"using {str(used).replace('-', '−')}" in state["message"], state
        page.wait_for_function("([b, m]) => b.querySelector('.rx-live').textContent.includes(m)",
                               arg=[box.element_handle(), state["message"]], timeout=WAIT_MS)
        assert_agrees("gimbal", box, f"typing {text!r}")
    beta = box.locator('input.rx-number[data-key="beta"]')
    type_into(page, beta, "120", lambda: agreement(box, "beta", 1))
    beta.press("Enter")
    state = agreement(box, "beta", 1)
    assert state["used"] == 90 and "−90 to 90°" in state["message"], state
    type_into(page, beta, "−45", lambda: agreement(box, "beta", 1))  # the real minus sign is a minus
    beta.press("Enter")
    assert agreement(box, "beta", 1) == {"text": "-45", "used": -45, "range": -45, "message": ""}
    assert beta.get_attribute("aria-invalid") is None
    beta.press("ArrowUp")  # the arrow keys step the box as they step the slider
    assert agreement(box, "beta", 1)["used"] == -44
    assert record.problems() == []
