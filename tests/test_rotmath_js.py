"""explorables/rotmath.js (the explorables' rotation arithmetic) under node, against rotlib's outputs.

The fixture tests/fixtures/rotmath_cases.json.gz (tools/make_rotmath_fixture.py) holds >= 1000 seeded cases
per function, with rotlib's results; every function must agree to 1e-12 on every case.
"""
from __future__ import annotations

import gzip
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from test_checker_js import node, run_js  # the same node runner as the answer checker's tests

ROOT = Path(__file__).resolve().parents[1]
FIXTURE = ROOT / "tests" / "fixtures" / "rotmath_cases.json.gz"
HARNESS = ROOT / "tests" / "js" / "run_rotmath.js"
MODULE = ROOT / "explorables" / "rotmath.js"
MAX_ERROR = 1e-12


@pytest.fixture(scope="module")
def report() -> dict:
    completed = subprocess.run([node(), str(HARNESS), str(FIXTURE)], capture_output=True, text=True, timeout=120)
    assert completed.returncode == 0, completed.stderr
    return json.loads(completed.stdout)


def fixture_cases() -> dict:
    return json.loads(gzip.decompress(FIXTURE.read_bytes()))["cases"]


def test_every_exported_rotation_function_is_in_the_fixture(report):
    exported = set(json.loads(run_js(f"console.log(JSON.stringify(Object.keys(require({str(MODULE)!r}))))")))
    helpers = {"dot", "cross", "norm", "scale", "add", "sub", "matVec", "matMul", "transpose", "column", "identity",
               "degrees", "radians", "SEQUENCES", "matrixToEulerDetailed", "quatDot", "rodriguesParts"}
    assert exported - helpers <= set(report), sorted(exported - helpers - set(report))


@pytest.mark.parametrize("name", sorted(fixture_cases()))
def test_js_function_agrees_with_rotlib(report, name):
    entry = report[name]
    assert entry["errors"] == [], entry["errors"][:5]
    assert entry["cases"] >= 1000
    assert entry["maxError"] <= MAX_ERROR, entry["worst"]


def test_the_comparison_can_fail():
    """A module with one wrong sign is caught by the harness (the test is not vacuous)."""
    source = MODULE.read_text(encoding="utf-8").replace("R[j][k] = -s; R[k][j] = s;", "R[j][k] = s; R[k][j] = -s;")
    assert source != MODULE.read_text(encoding="utf-8")
    result = run_js(
        "const Module = require('module'); const path = require('path');"
        f"const m = new Module({str(MODULE)!r}); m.paths = Module._nodeModulePaths(path.dirname({str(MODULE)!r}));"
        f"m._compile({json.dumps(source)}, {str(MODULE)!r});"
        f"const c = {json.dumps(fixture_cases()['rotZ'][20])};"
        "console.log(JSON.stringify(m.exports.rotZ(...c.in)), JSON.stringify(c.out));")
    got, expected = (json.loads(part) for part in result.split())
    assert max(abs(a - b) for ga, ea in zip(got, expected) for a, b in zip(ga, ea)) > 1e-3


def test_fixture_is_up_to_date():
    completed = subprocess.run([sys.executable, str(ROOT / "tools" / "make_rotmath_fixture.py"), "--check"],
                               capture_output=True, text=True, timeout=300)
    assert completed.returncode == 0, completed.stderr


def test_fixture_check_forgives_last_bits_only():
    """The up-to-date check allows the ~1e-16 that CPUs' libm differ by, and nothing like a real change."""
    sys.path.insert(0, str(ROOT / "tools"))
    from make_rotmath_fixture import first_difference

    old = {"cases": {"slerp": [{"in": [[1.0, 0.0, 0.0, 0.0], 0.5], "out": [0.47523676479352306, -0.2]}]}}
    last_bits = {"cases": {"slerp": [{"in": [[1.0, 0.0, 0.0, 0.0], 0.5], "out": [0.47523676479352317, -0.2]}]}}
    assert first_difference(old, last_bits) is None
    changed = {"cases": {"slerp": [{"in": [[1.0, 0.0, 0.0, 0.0], 0.5], "out": [0.4752367648, -0.2]}]}}
    assert first_difference(old, changed) == "/cases/slerp[0]/out[0]: 0.47523676479352306 against 0.4752367648"
    assert first_difference(old, {"cases": {}}) == "/cases: keys ['slerp']"
    assert first_difference(old, {"cases": {"slerp": []}}) == "/cases/slerp: 1 against 0 items"


def test_known_values_by_hand():
    """A few values derived by hand (independent of the fixture): the slides' examples."""
    out = json.loads(run_js(
        f"const R = require({str(MODULE)!r});"
        "const d = R.radians;"
        "const a = R.matMul(R.rotX(d(60)), R.rotY(d(30))), b = R.matMul(R.rotY(d(30)), R.rotX(d(60)));"
        "console.log(JSON.stringify({z: R.complexRotate([4, 1], d(30)), ij: R.quatMul([0,1,0,0],[0,0,1,0]),"
        " ji: R.quatMul([0,0,1,0],[0,1,0,0]), lock: R.gimbalSigmaMin(d(90)), free: R.gimbalSigmaMin(0),"
        " same: R.geodesicDistance(R.eulerToMatrix([0.1,0.2,0.3],'ZYX'), R.eulerToMatrix([0.3,0.2,0.1],'xyz')),"
        " order: R.geodesicDistance(a, b)}));"))
    assert out["z"] == pytest.approx([4 * math.cos(math.pi / 6) - math.sin(math.pi / 6),
                                      4 * math.sin(math.pi / 6) + math.cos(math.pi / 6)], abs=1e-15)
    assert out["ij"] == [0, 0, 0, 1] and out["ji"] == [0, 0, 0, -1]
    assert out["lock"] == pytest.approx(0, abs=1e-15) and out["free"] == pytest.approx(1)
    assert out["same"] == pytest.approx(0, abs=1e-15)
    assert 0.1 < out["order"] < math.pi
