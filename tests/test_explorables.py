"""The explorables on the built site, in Debian's Chromium, offline.

For each explorable (one page load each): it loads only when scrolled near; every range input is moved by
keyboard (arrow keys) and by pointer (a click on the track), every number box typed into, every select
and preset and button used, the figure dragged and turned with the arrow keys; after each step the
numbers the explorable shows are read back from the page and compared with rotlib's for the inputs shown
in its number boxes. The SVG must really change (pixels) between two states; no console error, no request
leaving the site. On the same load: no two text labels of a figure overlap, at its default state and at each
preset, and none sticks out of its figure (at 1280 px; at 375 px on a load of their own); and axe-core finds no
WCAG violation in the mounted explorable. Also: with JavaScript off the static figure is there and the explorable
is not. (At 375 px in dark mode, touch dragging, the drawing's contrast and axe-core: test_explorables_phone.py.)
"""
from __future__ import annotations

import io
import math
import re

import numpy as np
import pytest

import rotlib
from conftest import ROOT, after_layout, wait_until
from explorable_visits import (LABEL_STATES, MOUNTED_AXE, PAGES, axe_mounted, box_selector,
                               check_axe_in_mounted_explorables, LABEL_WIDTHS, label_probes, label_states, open_explorable,
                               overlaps, page_url, screen_context)

pytestmark = [pytest.mark.book, pytest.mark.browser]

NUMBER = re.compile(r"[-−]?\d+(?:\.\d+)?(?:e[-−+]?\d+)?")  # 3.45e−5: gyro's small numbers
rad = np.radians


def read_inputs(box) -> dict:
    return box.evaluate("""b => {
        const out = {};
        b.querySelectorAll('input.rx-number[data-key]').forEach(i => { out[i.dataset.key] = Number(i.value); });
        b.querySelectorAll('select[data-key]').forEach(s => { out[s.dataset.key] = s.value; });
        b.querySelectorAll('input.rx-toggle[data-key]').forEach(c => { out[c.dataset.key] = c.checked; });
        return out;
    }""")


def set_number(box, key: str, value) -> None:
    """Type ``value`` into the explorable's number box ``key`` and press Enter."""
    number = box.locator(f'input.rx-number[data-key="{key}"]')
    number.fill(str(value))
    number.press("Enter")


def read_outputs(box) -> dict[str, list[float]]:
    texts = box.evaluate("""b => {
        const out = {};
        b.querySelectorAll('[data-out]').forEach(e => { (out[e.dataset.out] = out[e.dataset.out] || []).push(e.textContent); });
        return out;
    }""")
    return {key: [float(m.replace("−", "-")) for text in parts for m in NUMBER.findall(text)] for key, parts in texts.items()}


# ---- what rotlib says each explorable must show, from the inputs its number boxes show -------------------
# Each returns {output key: (values, tolerance)}; the tolerance is half a unit of the last digit shown plus
# what the 0.001 rounding of the inputs shown can move it.

def zyx(angles_deg) -> np.ndarray:
    return rotlib.euler_to_matrix(rad(angles_deg), "ZYX")


def expect_frame(s):
    M = zyx([s["alpha"], s["beta"], s["gamma"]])
    bP = np.array([s["p0"], s["p1"], s["p2"]])
    return {"matrix": (M.ravel(), 1e-4), "cosines": (np.degrees(np.arccos(np.clip(M, -1, 1))).ravel(), 0.08),
            "point": (np.concatenate([bP, M @ bP]), 1e-3)}


def first_turns(seq: str, angles_deg, k: int) -> np.ndarray:
    """The first k of the three turns of ``seq``: intrinsic ones multiply on the right (about the moved axes),
    extrinsic ones on the left (about the fixed axes); k = 3 is rotlib's euler_to_matrix."""
    if k == 3:
        return rotlib.euler_to_matrix(rad(angles_deg), seq)
    turn = {"x": rotlib.rot_x, "y": rotlib.rot_y, "z": rotlib.rot_z}
    M = np.eye(3)
    for axis, angle in list(zip(seq.lower(), rad(angles_deg)))[:k]:
        M = M @ turn[axis](angle) if seq.isupper() else turn[axis](angle) @ M
    return M


def expect_euler(s):
    seq, angles, k = s["seq"], [s["a0"], s["a1"], s["a2"]], int(round(s["step"]))
    other = seq[::-1] if s["compare"] == "reversed" else (seq[::-1].lower() if seq.isupper() else seq[::-1].upper())
    M, N = first_turns(seq, angles, k), first_turns(other, angles[::-1], k)
    return {"left": (M.ravel(), 1e-4), "right": (N.ravel(), 1e-4),
            "between": ([np.degrees(rotlib.geodesic_distance(M, N))], 6e-3)}


def jacobian_zyx(angles):
    """J_A of chapters/gimbal_lock.md (eq-euler-rates): columns z, y' = Rz y, x'' = Rz Ry x."""
    a, b, _ = angles
    return np.column_stack([[0, 0, 1], rotlib.rot_z(a) @ [0, 1, 0], rotlib.rot_z(a) @ rotlib.rot_y(b) @ [1, 0, 0]])


def expect_gimbal(s):
    angles = rad([s["alpha"], s["beta"], s["gamma"]])
    M, J = rotlib.euler_to_matrix(angles, "ZYX"), jacobian_zyx(angles)
    return {"matrix": (M.ravel(), 1e-4), "jacobian": (J.ravel(), 1e-4),
            "sigma": ([np.linalg.svd(J, compute_uv=False)[-1]], 2e-4),
            "aligned": ([abs(M[:, 0] @ [0, 0, 1])], 1e-4)}


def expect_complex(s):
    z, theta = s["x"] + 1j * s["y"], rad(s["theta"])
    w = complex(rotlib.complex_rotate(z, theta))
    c, si = math.cos(theta), math.sin(theta)
    return {"matrix": ([c, -si, si, c], 1e-4), "numbers": ([z.real, z.imag, c, si, w.real, w.imag], 1e-4),
            "modulus": ([abs(z), abs(w)], 1e-4)}


def quat_of(s, name):
    axis = np.array([s[f"{name}0"], s[f"{name}1"], s[f"{name}2"]])
    return rotlib.axis_angle_to_quat(axis, rad(s[f"{name}angle"])) if np.linalg.norm(axis) > 1e-9 else np.array([1.0, 0, 0, 0])


def expect_product(s):
    p, q = quat_of(s, "p"), quat_of(s, "q")
    pq, qp = rotlib.quat_mul(p, q), rotlib.quat_mul(q, p)
    return {"quats": (np.concatenate([p, q, pq, qp]), 2e-4), "between": ([np.degrees(rotlib.quat_distance(pq, qp))], 0.02)}


def unit_axis(s):
    lon, lat = rad(s["lon"]), rad(s["lat"])
    return np.array([math.cos(lat) * math.cos(lon), math.cos(lat) * math.sin(lon), math.sin(lat)])


def expect_rodrigues(s):
    n, theta, v = unit_axis(s), rad(s["theta"]), np.array([s["v0"], s["v1"], s["v2"]])
    parallel = (n @ v) * n
    rows = [n, v, parallel, v - parallel, np.cross(n, v), rotlib.rodrigues(v, n, theta)]
    return {"vectors": (np.concatenate(rows), 2e-4), "matrix": (rotlib.axis_angle_to_matrix(n, theta).ravel(), 2e-4),
            "quat": (rotlib.axis_angle_to_quat(n, theta), 2e-4)}


def expect_halfangle(s):
    n, theta, v = unit_axis(s), rad(s["theta"]), np.array([s["v0"], s["v1"], s["v2"]])
    q, pure = rotlib.axis_angle_to_quat(n, theta), np.concatenate([[0.0], v])
    qv = rotlib.quat_mul(q, pure)
    qvq = rotlib.quat_mul(qv, rotlib.quat_conj(q))
    assert abs(qvq[0]) < 1e-12 and np.allclose(qvq[1:], rotlib.quat_rotate(q, v))  # the sandwich is a pure quaternion
    return {"quats": (np.concatenate([q, pure, qv, qvq]), 2e-4), "matrix": (rotlib.quat_to_matrix(q).ravel(), 2e-4)}


def slerp_textbook(q0, q1, t):
    omega = 2 * math.atan2(np.linalg.norm(q0 - q1), np.linalg.norm(q0 + q1))
    return (math.sin((1 - t) * omega) * q0 + math.sin(t * omega) * q1) / math.sin(omega)


def expect_slerp(s):
    start, end, t = [s["s0"], s["s1"], s["s2"]], [s["e0"], s["e1"], s["e2"]], s["t"]
    q0, q1 = rotlib.matrix_to_quat(zyx(start)), rotlib.matrix_to_quat(zyx(end))
    short = q1 if q0 @ q1 >= 0 else -q1
    long = s["way"] == "long" and rotlib.quat_distance(q0, q1) > 1e-9  # equal keys: no long way, the short one
    used = -short if long else short
    # the short way is rotlib.slerp; the long way (not in rotlib) is the textbook formula along the other arc
    qs = slerp_textbook(q0, used, t) if long else rotlib.slerp(q0, q1, t)
    m = (1 - t) * q0 + t * used
    distance = np.degrees(rotlib.quat_distance(q0, q1))
    return {"quats": (np.concatenate([q0, used, qs, m / np.linalg.norm(m)]), 2e-4),
            "euler": (zyx([a + t * (b - a) for a, b in zip(start, end)]).ravel(), 2e-4),
            "dot": ([q0 @ used], 2e-4), "turned": ([360 - distance if long else distance], 0.02)}


# the chapter's camera mount (chapters/poses.md): columns x_C = -y_R, y_C = -z_R, z_C = x_R
ROBOT_R_CAMERA = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


def expect_poses(s):
    W_T_R = rotlib.pose_matrix(rotlib.rot_z(rad(s["yaw"])), [s["rx"], s["ry"], 0.0])
    mount = rotlib.rot_z(rad(s["pan"])) @ rotlib.rot_y(rad(s["tilt"])) @ ROBOT_R_CAMERA
    R_T_C = rotlib.pose_matrix(mount, [s["ahead"], 0.0, s["up"]])
    W_T_C = rotlib.pose_compose(W_T_R, R_T_C)
    C_p = np.array([s["l0"], s["l1"], s["l2"]])
    W_p = rotlib.transform_points(W_T_C, C_p)
    points = [C_p, rotlib.transform_points(R_T_C, C_p), W_p, rotlib.transform_points(rotlib.pose_inv(W_T_C), W_p)]
    return {"wtr": (W_T_R.ravel(), 6e-4), "rtc": (R_T_C.ravel(), 6e-4), "wtc": (W_T_C.ravel(), 6e-4),
            "ctw": (rotlib.pose_inv(W_T_C).ravel(), 6e-4), "point": (np.concatenate(points), 6e-4)}


def expect_gyro(s):
    from test_explorables_motion import gyro_expected

    return gyro_expected(s)


def expect_averaging(s):
    from test_explorables_motion import averaging_expected

    return averaging_expected(s)


EXPECT = {"gyro": expect_gyro, "averaging": expect_averaging, "poses": expect_poses, "frame": expect_frame, "euler": expect_euler, "gimbal": expect_gimbal, "complex": expect_complex,
          "product": expect_product, "rodrigues": expect_rodrigues, "halfangle": expect_halfangle, "slerp": expect_slerp}


def assert_agrees(name: str, box, what: str) -> dict:
    inputs, shown = read_inputs(box), read_outputs(box)
    for key, (values, tol) in EXPECT[name](inputs).items():
        values = np.asarray(values, float).ravel()
        got = np.asarray(shown.get(key, []), float)
        assert got.shape == values.shape, f"{name} after {what}: {key} shows {got.tolist()}, expected {values.tolist()}"
        error = np.max(np.abs(got - values))
        assert error <= tol, f"{name} after {what}: {key} shows {got.tolist()}, rotlib {values.round(5).tolist()} (inputs {inputs})"
    return inputs


def screenshot(box):
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(box.locator("svg.rx-view").first.screenshot())).convert("L"), dtype=float)


def changed_fraction(a, b) -> float:
    if a.shape != b.shape:
        return 1.0
    return float(np.mean(np.abs(a - b) > 24))


def drag(page, locator, dx: float, dy: float, steps: int = 8):
    bounds = locator.bounding_box()
    x, y = bounds["x"] + bounds["width"] * 0.55, bounds["y"] + bounds["height"] * 0.45
    page.mouse.move(x, y)
    page.mouse.down()
    page.mouse.move(x + dx, y + dy, steps=steps)
    page.mouse.up()


@pytest.mark.parametrize("name", sorted(PAGES))
def test_explorable_agrees_with_rotlib_under_keyboard_and_pointer(browser_context, site_url, axe_source, name):
    """(Its load, the desk-light screen with reduced motion, also serves the label tests and the desktop's axe-core
    test below: explorable_visits.py.)"""
    context, record = screen_context(browser_context, "desk-light", reduced_motion="reduce")
    requests: list[str] = []
    page = context.new_page()
    page.on("request", lambda r: requests.append(r.url))
    page.goto(page_url(site_url, name), wait_until="load")
    page.wait_for_timeout(200)
    assert not any("/explorables/bundle-" in u for u in requests), f"{name}: the explorable loaded before it came near the screen"
    assert any("/explorables/loader.js" in u for u in requests)
    box = page.locator(box_selector(name))
    box.scroll_into_view_if_needed()
    page.wait_for_selector(f"{box_selector(name)}[data-ready]")
    assert [u.rsplit("/", 1)[1] for u in requests if "/explorables/" in u and "loader" not in u] == [f"bundle-{name}.js"]
    before = screenshot(box)
    assert_agrees(name, box, "loading")
    live = box.locator(".rx-live")
    assert live.get_attribute("aria-live") == "polite" and live.text_content().strip(), f"{name}: no aria-live sentence"
    LABEL_STATES[name, 1280] = label_probes(page, box, record)  # (it leaves the explorable at its last preset)

    ranges = box.locator("input.rx-range")
    assert ranges.count() >= 1
    for i in range(ranges.count()):  # keyboard: arrow keys on every slider
        slider = ranges.nth(i)
        key = slider.get_attribute("data-key")
        value = read_inputs(box)[key]
        slider.focus()
        direction = "ArrowLeft" if float(slider.get_attribute("max")) - value < 1e-9 else "ArrowRight"
        for _ in range(3):
            slider.press(direction)
        assert read_inputs(box)[key] != value, f"{name}: the arrow keys did not move {key}"
        assert_agrees(name, box, f"arrow keys on {key}")
    for i in range(ranges.count()):  # pointer: a click on the track
        slider = ranges.nth(i)
        key = slider.get_attribute("data-key")
        value = read_inputs(box)[key]
        slider.scroll_into_view_if_needed()  # (a long list of controls: the keyboard loop left the page further down)
        bounds = slider.bounding_box()
        fraction = 0.2 if value > (float(slider.get_attribute("min")) + float(slider.get_attribute("max"))) / 2 else 0.8
        page.mouse.click(bounds["x"] + fraction * bounds["width"], bounds["y"] + bounds["height"] / 2)
        assert read_inputs(box)[key] != value, f"{name}: a click on the track did not move {key}"
        assert_agrees(name, box, f"a click on {key}")
    first_number = box.locator("input.rx-number").first  # typing into a number box
    low, high = float(first_number.get_attribute("data-min")), float(first_number.get_attribute("data-max"))
    typed = round(low + 0.37 * (high - low), 2)
    first_number.fill(str(typed))
    first_number.press("Tab")
    assert read_inputs(box)[first_number.get_attribute("data-key")] == typed
    assert_agrees(name, box, f"typing {typed}")
    selects = box.locator("select.rx-select")
    for i in range(selects.count()):
        select = selects.nth(i)
        options = select.locator("option")
        current = select.input_value()
        choice = next(options.nth(k).get_attribute("value") for k in range(options.count())
                      if options.nth(k).get_attribute("value") != current)
        select.focus()
        select.select_option(choice)
        assert_agrees(name, box, f"choosing {choice}")
    for toggle in box.locator("input.rx-toggle").all():  # check boxes: the space bar
        key, checked = toggle.get_attribute("data-key"), toggle.is_checked()
        toggle.focus()
        toggle.press("Space")
        assert read_inputs(box)[key] != checked, f"{name}: the space bar did not toggle {key}"
        assert_agrees(name, box, f"the space bar on {key}")
    for preset in box.locator(".rx-preset").all():
        preset.focus()
        preset.press("Enter")
        assert_agrees(name, box, f"preset {preset.text_content()}")
    for button in box.locator(".rx-controls button:not(.rx-preset)").all():  # nudge, play (reduced motion: no animation)
        button.click()
        after_layout(page)  # (a redraw waits for the next animation frame)
        assert_agrees(name, box, f"button {button.text_content()}")

    view = box.locator("svg.rx-view").first
    shown = read_inputs(box)
    drag(page, view, 60, 25)
    assert_agrees(name, box, "dragging the figure")
    view.focus()
    view.press("ArrowLeft")
    view.press("ArrowUp")
    assert_agrees(name, box, "arrow keys on the figure")
    if name == "frame":  # dragging turns {B}: the angles change
        assert read_inputs(box) != shown
    after = screenshot(box)
    assert changed_fraction(before, after) > 0.01, f"{name}: the drawing did not change"
    assert record.problems() == [], f"{name}: " + "\n".join(record.problems())
    MOUNTED_AXE["desk-light", name] = axe_mounted(page, box, axe_source, record)


@pytest.mark.parametrize("name", sorted(PAGES))
def test_no_two_labels_overlap_at_the_default_state_and_the_presets(browser_context, site_url, name):
    seen = label_states(browser_context, site_url, name, 1280)
    found = {what: overlaps(boxes) for what, boxes, _ in seen["states"]}
    assert all(len(boxes) >= 3 for _, boxes, _ in seen["states"]), f"{name}: labels not found: {seen['states']}"
    assert not any(found.values()), f"{name}: overlapping labels: { {k: v for k, v in found.items() if v} }"
    assert seen["problems"] == []


@pytest.mark.parametrize("width", LABEL_WIDTHS)
@pytest.mark.parametrize("name", sorted(PAGES))
def test_every_label_stays_inside_its_figure_and_the_number_boxes_line_up(browser_context, site_url, name, width):
    """No text of a figure is cut off at its edge (at 375 px the plots' axis labels, larger there, once stuck
    out on the left: slerp's top speed and gyro's 1e−16), at the default state and at each preset. And the
    number boxes of the sliders stand in one column whatever their unit (poses' ° boxes sat 8 px right of its
    m boxes at 1280 px, their sliders longer: each row sized its last column by its own unit)."""
    seen = label_states(browser_context, site_url, name, width)
    lefts = seen["lefts"]
    assert lefts and max(lefts) - min(lefts) <= 1, f"{name} at {width} px: number boxes not in one column: {lefts}"
    found = {what: outside for what, _, outside in seen["states"]}
    assert not any(found.values()), f"{name} at {width} px: labels cut off at the figure's edge (px outside): " \
        f"{ {k: v for k, v in found.items() if v} }"
    assert seen["problems"] == []


def test_axe_finds_no_wcag_violation_in_the_mounted_explorables_on_a_desktop(browser_context, site_url, axe_source):
    """At 1280 px in light mode, on the loads of the keyboard-and-pointer test (their last step)."""
    check_axe_in_mounted_explorables(browser_context, site_url, axe_source, "desk-light")


def test_gimbal_lock_sentence_and_the_jump(browser_context, site_url):
    """At beta = 90 the live sentence says gimbal lock; a 2 degree turn about the lost direction then moves
    the Euler angles by far more than 2 degrees, and the angles shown are rotlib's for the turned matrix."""
    context, record = browser_context(reduced_motion="reduce")
    page, box = open_explorable(context, site_url, "gimbal")
    box.locator(".rx-preset", has_text="β = 85°").click()
    before = read_inputs(box)
    box.locator("button", has_text="lost direction").click()
    after = read_inputs(box)
    a, b = rad([before["alpha"], before["beta"]])
    lost = np.cross([0, 0, 1], rotlib.rot_z(a) @ [0, 1, 0])
    turned = rotlib.axis_angle_to_matrix(lost, rad(2.0)) @ zyx([before["alpha"], before["beta"], before["gamma"]])
    assert np.allclose(zyx([after["alpha"], after["beta"], after["gamma"]]), turned, atol=1e-4)
    jump = max(abs((after[k] - before[k] + 180) % 360 - 180) for k in ("alpha", "gamma"))
    assert jump > 10, (before, after)  # near the lock a small turn needs large changes of alpha and gamma
    box.locator(".rx-preset", has_text="β = 90°").click()
    wait_until(page, "(live) => live.textContent.includes('gimbal lock')", "the live sentence to say 'gimbal lock'",
               arg=box.locator(".rx-live").element_handle())
    assert read_outputs(box)["sigma"] == [0.0]
    assert record.problems() == []


def test_euler_twin_is_the_same_frame_and_the_slides_orders_differ(browser_context, site_url):
    context, _ = browser_context()
    page, box = open_explorable(context, site_url, "euler")
    box.locator(".rx-preset", has_text="both orders").click()
    shown = read_outputs(box)
    hand = rotlib.rot_x(rad(60)) @ rotlib.rot_y(rad(30))  # the slides: 60 about X, then 30 about the new Y
    assert np.allclose(shown["left"], hand.ravel(), atol=1e-4)
    assert np.allclose(shown["right"], (rotlib.rot_y(rad(30)) @ rotlib.rot_x(rad(60))).ravel(), atol=1e-4)
    assert shown["between"][0] > 20
    box.locator(".rx-preset", has_text="extrinsic").click()
    assert read_outputs(box)["between"] == [0.0] and "the same frame" in box.locator(".rx-live").get_attribute("data-sentence")


def test_without_javascript_the_static_figure_stays(browser_context, site_url):
    context, _ = browser_context(java_script_enabled=False)
    page = context.new_page()
    for name, stem in PAGES.items():
        page.goto(page_url(site_url, name), wait_until="load")
        box = page.locator(box_selector(name))
        assert box.count() == 1 and not box.is_visible(), f"{name}: the placeholder shows without JavaScript"
        figure = box.locator("xpath=ancestor::div[contains(@class,'rotlib-interactive')]/preceding-sibling::div[1]//img")
        assert figure.count() >= 1 and figure.first.is_visible(), f"{stem}: no static figure before the explorable"
        assert figure.first.get_attribute("alt").strip()


def test_only_pages_with_an_explorable_load_the_loader(built_book):
    pages = {path.stem: path.read_text(encoding="utf-8") for path in (built_book.site / "chapters").glob("*.html")}
    with_loader = {stem for stem, text in pages.items() if "explorables/loader.js" in text}
    assert with_loader == set(PAGES.values())
    for file in ("loader.js", "core.js", "rotmath.js", "explorables.css", *(f"{name}.js" for name in PAGES)):
        assert (built_book.site / "_static" / "explorables" / file).is_file(), file
    assert not list((ROOT / "_static").glob("**/explorable*")), "explorables must stay out of _static/ (every page loads it)"


def test_complex_drag_turns_theta_from_the_tip_and_moves_z_elsewhere(browser_context, site_url):
    context, record = browser_context()
    page, box = open_explorable(context, site_url, "complex")
    box.locator(".rx-preset", has_text="Slides").click()
    view = box.locator("svg.rx-view")
    bounds = view.bounding_box()
    per_unit = bounds["width"] / 11.0  # the view spans -5.5 .. 5.5

    def at(x, y):
        return bounds["x"] + bounds["width"] / 2 + x * per_unit, bounds["y"] + bounds["height"] / 2 - y * per_unit

    page.mouse.move(*at(math.cos(rad(30)), math.sin(rad(30))))
    page.mouse.down()
    page.mouse.move(*at(-0.5, 0.866), steps=6)
    page.mouse.up()
    shown = read_inputs(box)
    assert abs(shown["theta"] - 120) < 3 and (shown["x"], shown["y"]) == (4, 1), shown
    assert_agrees("complex", box, "dragging the tip of e^(i theta)")
    page.mouse.move(*at(4, 1))
    page.mouse.down()
    page.mouse.move(*at(-2, 3), steps=6)
    page.mouse.up()
    shown = read_inputs(box)
    assert abs(shown["x"] + 2) < 0.1 and abs(shown["y"] - 3) < 0.1 and abs(shown["theta"] - 120) < 3, shown
    assert_agrees("complex", box, "dragging z")
    assert record.problems() == []


VISIBLE_AT_JS = """s => new IntersectionObserver((entries, observer) => {
    if (entries.some(e => e.isIntersecting)) { window.__visibleAt = performance.now(); observer.disconnect(); }
}).observe(document.querySelector(s))"""


def test_far_explorables_wait_and_a_link_jump_starts_them_before_they_show(browser_context, site_url):
    """Nothing loads for an explorable far from the viewport; clicking its section in the Contents sidebar
    starts its loader (it lies within a screen of the section's heading) before it comes into view."""
    context, record = browser_context()
    requests: list[str] = []
    page = context.new_page()
    page.on("request", lambda r: requests.append(r.url))
    page.goto(page_url(site_url, "gimbal"), wait_until="load")
    page.wait_for_timeout(300)
    selector = box_selector("gimbal")
    assert page.evaluate("s => document.querySelector(s).getBoundingClientRect().top", selector) > 3000
    assert not [url for url in requests if "bundle-" in url], "a far explorable's bundle loaded with the page"
    section = page.evaluate("s => document.querySelector(s).closest('section').id", selector)
    link = page.locator(f'.bd-toc a[href="#{section}"]')
    page.evaluate(VISIBLE_AT_JS, selector)
    page.evaluate("() => addEventListener('scroll', () => { window.__scrolledAt = performance.now(); }, {once: true})")
    link.click()
    page.wait_for_function("() => window.__scrolledAt !== undefined")
    jumped = page.evaluate("""s => performance.getEntriesByName('explorable-start:' + document.querySelector(s).id)
        .map(e => e.startTime < window.__scrolledAt)""", selector)
    assert jumped == [True], "the loader did not start before the page scrolled to the link's target"
    page.mouse.move(640, 400)
    for _ in range(40):  # the reader reads on to it (it starts below the section's first screen or just in it)
        if page.evaluate("() => window.__visibleAt !== undefined"):
            break
        page.mouse.wheel(0, 100)
        page.wait_for_timeout(30)
    page.wait_for_selector(f"{selector}[data-ready]")
    page.wait_for_function("() => window.__visibleAt !== undefined")
    start, visible = page.evaluate("""s => [performance.getEntriesByName('explorable-start:' +
        document.querySelector(s).id)[0].startTime, window.__visibleAt]""", selector)
    assert start <= visible, f"the loader started {start - visible:.0f} ms after the explorable came into view"
    assert [url for url in requests if "bundle-gimbal.js" in url]
    assert record.problems() == [], "\n".join(record.problems())


def test_an_address_with_a_fragment_starts_the_explorable_there_and_a_bad_one_is_harmless(browser_context, site_url):
    context, record = browser_context()
    page = context.new_page()
    page.goto(page_url(site_url, "slerp"), wait_until="load")
    section = page.evaluate("s => document.querySelector(s).closest('section').id", box_selector("slerp"))
    page.goto(page_url(site_url, "slerp") + "#" + section, wait_until="load")
    page.wait_for_selector(f"{box_selector('slerp')}[data-ready]")
    fresh = context.new_page()
    fresh.goto(page_url(site_url, "slerp") + "#%E0%A4%A", wait_until="load")  # a malformed escape
    fresh.wait_for_timeout(300)
    assert fresh.evaluate("s => document.querySelector(s).dataset.ready", box_selector("slerp")) is None
    assert record.problems() == [], "\n".join(record.problems())
