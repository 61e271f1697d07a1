"""tools/sympy_rule.py: the literal SymPy rule of the mutation check (issue 25).

"For SymPy identities, a check that simplifies to True before any assumption is used counts the same" as a check
that no mutation can fail. The rule is judged on small synthetic checks whose classes are known: the fast tests
call ``judge`` directly; the slow one runs the mutation tool (``--no-mutants``) on two synthetic chapters, one
with a check that must be flagged and one whose checks must not be.
"""
from __future__ import annotations

import ast
import contextlib
import json
import subprocess
import sys
from pathlib import Path

import pytest
import sympy as sp

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import sympy_rule  # noqa: E402


@contextlib.contextmanager
def no_limit(seconds):
    yield


def judge(source: str, namespace: dict) -> dict:
    """The rule's classes for one assert's test (the expression after ``assert``), in ``namespace``."""
    test = ast.parse(source, mode="eval")
    names = sorted({n.id for n in ast.walk(test) if isinstance(n, ast.Name)})
    code = compile(test, "<check>", "eval")
    assert eval(code, namespace), "the synthetic check must pass unchanged"
    return sympy_rule.judge(code, names, namespace, namespace, source, no_limit, 10, expression=test.body)


def chapter_namespace() -> dict:
    t = sp.symbols("t", real=True)
    x = sp.symbols("x", positive=True)
    namespace = {"sp": sp, "t": t, "x": x}
    namespace["stated"] = sp.cos(t) ** 2
    namespace["derived"] = 1 - sp.sin(t) ** 2
    namespace["X_B"] = sp.Matrix([sp.cos(t), sp.cos(sp.pi / 2 - t)])  # becomes [cos t, sin t] when built
    namespace["typed"] = sp.Matrix([sp.cos(t), sp.sin(t)])
    return namespace


def test_an_expression_against_itself_is_vacuous():
    namespace = chapter_namespace()
    for source in ("sp.simplify(stated - stated.subs(t, t)) == 0", "sp.simplify(x - x) == 0",
                   "sp.expand(derived - derived) == 0"):
        rule = judge(source, namespace)
        assert rule["structural"] and rule["vacuous"], (source, rule)


def test_a_true_identity_is_not_vacuous_and_needs_its_simplification():
    rule = judge("sp.simplify(derived - stated) == 0", chapter_namespace())
    assert rule["under_assumptions"] and rule["without_assumptions"]   # cos^2 = 1 - sin^2 over C too
    assert rule["structural"] is False and not rule["vacuous"]


def test_a_derivation_done_when_the_expression_is_built_is_not_vacuous():
    # true before any simplification (SymPy turned cos(pi/2 - t) into sin(t)), but it compares two things
    rule = judge("sp.simplify(X_B - typed) == sp.zeros(2, 1)", chapter_namespace())
    assert rule["structural"] and not rule["vacuous"]


def identities_namespace() -> dict:
    """General symbols and two functions a chapter defines (a product of complex numbers as pairs, the
    conjugate), and a simplification wrapper like gimbal_lock's ``simplified``."""
    namespace = chapter_namespace()
    exec("""
a_s, b_s = sp.Matrix(sp.symbols("a_1:4", real=True)), sp.Matrix(sp.symbols("b_1:4", real=True))
general = sp.Matrix(3, 3, lambda i, j: sp.Symbol(f"r_{i}{j}", real=True))
z = sp.Matrix(sp.symbols("z_0:2", real=True))
def conjugate(w):
    return sp.Matrix([w[0], -w[1]])
def multiply(v, w):
    return sp.Matrix([v[0] * w[0] - v[1] * w[1], v[0] * w[1] + v[1] * w[0]])
def simplified(m):
    return m.applyfunc(sp.simplify)
R = sp.Matrix([[sp.cos(t), -sp.sin(t)], [sp.sin(t), sp.cos(t)]])
Q = sp.Matrix([[3, -4], [4, 3]]) / 5  # a rotation with rational entries (rank is quick to decide)
""", namespace)
    return namespace


def test_an_identity_between_two_constructions_in_general_symbols_is_not_vacuous():
    # true before any simplification, and whatever its inputs (an identity holds for every input), but its two
    # sides are different formulas: a dropped transpose, or the chapter's product scaled, fails it
    namespace = identities_namespace()
    for source in ("sp.expand((a_s.T * general * b_s)[0] - (general.T * a_s * b_s.T).trace()) == 0",
                   "multiply(z, conjugate(z)) == sp.Matrix([z.dot(z), 0])",
                   "Q.rank() == 2"):  # a full rank: Q made singular fails it
        rule = judge(source, namespace)
        assert rule["structural"] and not rule["vacuous"], (source, rule)


def test_a_construction_against_itself_stays_vacuous_under_the_formula_mutations():
    namespace = identities_namespace()
    for source in ("sp.expand(multiply(z, z) - multiply(z, z)) == sp.zeros(2, 1)",  # a function on both sides
                   "simplified(R - R.subs(t, t)) == sp.zeros(2)",                   # a simplification wrapper
                   "simplified(R.subs(t, t)) == R",
                   "sp.expand(R * R.T - R * R.T) == sp.zeros(2)",                   # one product twice
                   "Q.rank() == Q.T.rank()"):                                         # singular Q: both
        rule = judge(source, namespace)
        assert rule["structural"] and rule["vacuous"], (source, rule)


def test_a_set_of_exact_values_is_an_input_like_a_list():
    # gimbal_lock: the angles where a sequence locks, against a typed set (not judged before: a Python set)
    eps = sp.Symbol("eps")
    assert sympy_rule.is_sympy({sp.pi, -sp.pi}) and sympy_rule.perturbed({sp.pi}, eps) == {sp.pi + eps}
    namespace = chapter_namespace()
    namespace["expected"] = {-sp.pi / 2, sp.pi / 2}
    rule = judge("set(sp.solveset(sp.cos(t), t, sp.Interval.Ropen(-sp.pi, sp.pi))) == expected", namespace)
    assert rule["structural"] and not rule["vacuous"]
    assert judge("set(expected) == expected", namespace)["vacuous"]


def test_claim_mutants_rewrite_each_sub_expression_everywhere_at_once():
    expression = ast.parse("f(a * b, c.T) + a * b == c ** 2", mode="eval").body
    labels = sorted(label for label, _ in sympy_rule.claim_mutants(expression))
    assert labels == ["drop-transpose:c.T", "exponent-by-one:c ** 2", "sum-to-difference:f(a * b, c.T) + a * b",
                      "swap-arguments:f(a * b, c.T)", "swap-product:a * b"]
    swapped = dict(sympy_rule.claim_mutants(expression))["swap-product:a * b"]
    assert eval(swapped, {"f": lambda x, y: x, "a": sp.Matrix([[1, 1], [0, 1]]), "b": sp.Matrix([[1, 0], [1, 1]]),
                          "c": sp.eye(2)}) is False  # both occurrences of a * b became b * a
    assert sympy_rule.claim_mutants(ast.parse("sp.simplify(x - x) == 0", mode="eval").body) == []


def test_a_check_that_uses_its_assumption():
    rule = judge("sp.simplify(sp.sqrt(x**2) - x) == 0", chapter_namespace())  # x > 0
    assert rule["under_assumptions"] and rule["without_assumptions"] is False and not rule["vacuous"]
    rule = judge("sp.refine(sp.Abs(t), sp.Q.positive(t)) == t", chapter_namespace())
    assert rule["under_assumptions"] and rule["without_assumptions"] is False


def test_assumptions_and_simplifiers_are_restored():
    namespace = chapter_namespace()
    t, simplify, expand = namespace["t"], sp.simplify, sp.Matrix.expand
    judge("sp.simplify(stated - stated.subs(t, t)) == 0", namespace)
    assert namespace["t"] is t and t.is_real and namespace["stated"].free_symbols == {t}
    assert sp.simplify is simplify and sp.Matrix.expand is expand and sp.trigsimp(sp.cos(t) ** 2
                                                                                  + sp.sin(t) ** 2) == 1


def synthetic_chapter(title: str, checks: str) -> str:
    """A MyST notebook with one code cell: a rotation matrix R(theta) of the plane, then ``checks``."""
    return f"""---
jupytext:
  text_representation: {{extension: .md, format_name: myst, format_version: 0.13}}
kernelspec: {{display_name: Python 3, language: python, name: python3}}
---

# {title}

```{{code-cell}} python
import sympy as sp

theta = sp.symbols("theta", real=True)
x = sp.symbols("x", positive=True)
R = sp.Matrix([[sp.cos(theta), -sp.sin(theta)], [sp.sin(theta), sp.cos(theta)]])
{checks}
```
"""


FLAGGED = synthetic_chapter("A chapter with a SymPy check true before any assumption is used", """\
assert sp.simplify(R.T * R - sp.eye(2)) == sp.zeros(2)                # a real identity
assert sp.simplify(R - R.subs(theta, theta)) == sp.zeros(2)            # R against itself""")

NOT_FLAGGED = synthetic_chapter("A chapter whose SymPy checks can all fail", """\
stated = sp.Matrix([[sp.cos(theta), sp.cos(theta + sp.pi / 2)], [sp.sin(theta), sp.cos(theta)]])
assert sp.simplify(R.T * R - sp.eye(2)) == sp.zeros(2)
assert sp.simplify(R - stated) == sp.zeros(2)
assert sp.simplify(sp.sqrt(x**2) - x) == 0""")


@pytest.mark.slow
@pytest.mark.mutation
def test_the_tool_flags_exactly_the_vacuous_sympy_check(tmp_path):
    counts = {}
    for stem, text in (("flagged", FLAGGED), ("clean", NOT_FLAGGED)):
        path = tmp_path / f"{stem}.md"
        path.write_text(text)
        out = tmp_path / f"{stem}.json"
        result = subprocess.run([sys.executable, str(ROOT / "tools" / "mutate_chapters.py"), "--no-mutants",
                                 "--chapter", stem, "--path", str(path), "--json", str(out)],
                                cwd=ROOT, capture_output=True, text=True, timeout=300)
        data = json.loads(out.read_text())
        chapter = data["chapters"][stem]
        counts[stem] = (result.returncode, chapter["cannot_fail"], chapter["sympy_rule"]["counts"])
    returncode, flagged, rule = counts["flagged"]
    assert returncode == 1 and flagged == ["flagged:0:7"], counts
    assert rule["sympy_checks"] == 2 and rule["vacuous"] == 1
    returncode, flagged, rule = counts["clean"]
    assert returncode == 0 and flagged == [], counts
    assert rule["sympy_checks"] == 3 and rule["vacuous"] == 0 and rule["assumptions_used"] == 1
    assert rule["before_any_simplification"] == 1  # R - stated: cos(theta + pi/2) is -sin(theta) when built
