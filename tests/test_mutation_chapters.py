"""tools/mutate_chapters.py: the mutation check of the chapters' asserts and verify calls.

On a fixture chapter whose checks are known to be able to fail or not (marked LIVE / DEAD on their line), the
tool must list exactly the DEAD ones; on a sample of a real chapter (``--sample``, as `make test` runs it) it
must find no check that the sample's mutations cannot fail. The full run is `make mutate`.
Select these tests with ``-m mutation``.
"""
from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import jupytext
import pytest

ROOT = Path(__file__).resolve().parents[1]
TOOL = ROOT / "tools" / "mutate_chapters.py"
FIXTURE = ROOT / "tests" / "fixtures" / "mutation_chapter.md"

pytestmark = [pytest.mark.mutation, pytest.mark.slow]  # the chapters run (make check leaves it out)


def run_tool(tmp_path: Path, *args: str) -> tuple[subprocess.CompletedProcess, dict]:
    out = tmp_path / "mutations.json"
    result = subprocess.run([sys.executable, str(TOOL), *args, "--json", str(out)], cwd=ROOT,
                            capture_output=True, text=True, timeout=600)
    assert out.exists(), f"the tool wrote no JSON:\n{result.stdout}\n{result.stderr}"
    return result, json.loads(out.read_text())


def marked_checks(marker: str) -> set[str]:
    """The ids (<stem>:<code cell>:<line>) of the fixture's checks whose line carries ``# <marker>``."""
    cells = [cell.source for cell in jupytext.read(FIXTURE).cells if cell.cell_type == "code"]
    return {f"fixture:{index}:{number}" for index, source in enumerate(cells)
            for number, line in enumerate(source.splitlines(), 1) if re.search(rf"#\s*{marker}\b", line)}


@pytest.fixture(scope="module")
def fixture_run(tmp_path_factory):
    return run_tool(tmp_path_factory.mktemp("mutation"), "--chapter", "fixture", "--path", str(FIXTURE))


def test_fixture_lists_exactly_the_checks_that_cannot_fail(fixture_run):
    result, data = fixture_run
    chapter = data["chapters"]["fixture"]
    dead = marked_checks("DEAD")
    live = marked_checks("LIVE")
    assert len(dead) == 7 and len(live) == 9, (dead, live)
    listed = set(chapter["cannot_fail"]) | set(chapter["unclosed"])
    assert listed == dead, result.stdout
    for check_id in live:
        assert chapter["checks"][check_id]["killed_by"], f"{check_id} was not failed by any mutation"
    assert result.returncode == 1  # checks that cannot fail are a defect
    assert "CANNOT FAIL fixture:1:2" in result.stdout and "NEVER ASSERTED fixture:3:4" in result.stdout


def test_fixture_mutations_and_attribution(fixture_run):
    _, data = fixture_run
    chapter = data["chapters"]["fixture"]
    functions = {m["function"] for m in chapter["mutations"] if m["applied"]}
    assert {"rot_z", "matrix_to_quat", "quat_to_matrix"} <= functions
    kinds = {m["kind"] for m in chapter["mutations"] if m["function"] == "rot_z" and m["applied"]}
    assert {"sign", "factor", "arg-sign", "inverse"} <= kinds
    # the live typed-truth check is failed by breaking the function its statement calls
    typed = chapter["checks"]["fixture:1:1"]
    assert typed["calls"] == ["rot_z"] and any(k.startswith("rot_z/") for k in typed["killed_by"])
    # the sympy identity is failed by perturbing one of its inputs, not by any rotlib mutation
    identity = chapter["checks"]["fixture:2:4"]
    assert identity["killed_by"] and all(k.startswith("symbolic:") for k in identity["killed_by"])
    assert data["checks"] == 16 and data["cannot_fail"] == 7
    # a fact no rotlib function enters is judged by perturbing its numeric inputs, never by a mutation
    fact = chapter["checks"]["fixture:4:2"]
    assert fact["calls"] == [] and fact["killed_by"] == ["numeric:axis"]
    assert set(chapter["numeric_judged"]) == {"fixture:4:2", "fixture:4:3", "fixture:7:2", "fixture:7:3"}
    # the literal SymPy rule: the expression against itself holds before any simplification or assumption
    rule = chapter["sympy_rule"]["checks"]
    assert rule["fixture:2:5"]["vacuous"] and not rule["fixture:2:4"]["vacuous"]


def test_fixture_new_kinds_of_checks_each_fail_under_their_mutation(fixture_run):
    _, data = fixture_run
    checks = data["chapters"]["fixture"]["checks"]
    # a rotlib function kept in a dict is broken in a mutant too (it was never reached before)
    assert any(k.startswith("rot_z/") for k in checks["fixture:5:2"]["killed_by"])
    # a negative control: the 'constant' mutation (every call returns the first output) makes its sides agree
    assert "quat_mul/constant" in checks["fixture:5:4"]["killed_by"]
    # an identity in general symbols holds whatever its inputs; the chapter's own product scaled fails it
    assert "formula:chapter-function:multiply" in checks["fixture:6:5"]["killed_by"]
    rule = data["chapters"]["fixture"]["sympy_rule"]["checks"]
    assert not rule["fixture:6:5"]["vacuous"] and rule["fixture:6:6"]["vacuous"]
    # a count: its list one element short fails it
    assert checks["fixture:7:2"]["killed_by"] == ["discrete:sequences"]


def test_sample_of_the_chapters_finds_no_check_that_cannot_fail(tmp_path):
    result, data = run_tool(tmp_path, "--sample")
    assert result.returncode == 0, result.stdout + result.stderr
    assert data["cannot_fail"] == 0 and data["mutations"] >= 10 and data["checks"] >= 20
    for stem, chapter in data["chapters"].items():
        judged = [c for c in chapter["checks"].values() if set(c["calls"]) & set(chapter["functions"])]
        assert judged, f"{stem}: the sample judges no check"
        assert all(c["killed_by"] for c in judged)
