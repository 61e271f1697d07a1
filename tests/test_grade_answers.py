"""Whatever check() accepts in a notebook, the grader scores the same way, from the logged JSON alone.

For every exercise and many variants, the reference answer and wrong answers are given as Python floats,
lists, tuples, numpy arrays, fractions.Fraction, sympy numbers, sympy matrices and sympy expressions; the
verdict of ``check_spec`` on the object must equal the verdict of ``check_plain`` on the plain form after
a JSON round trip (what the sandboxed notebook logs and the grader reads), and honest answers must pass.
"""
from __future__ import annotations

import json
from fractions import Fraction

import numpy as np
import pytest
import sympy

import rotlib.exercises as ex
from rotlib.exercises.answer_data import plain_answer
from rotlib.exercises.checker import check_plain, check_spec
from rotlib.exercises.registry import spec_of

SEEDS = range(0, 31, 3)


def logged(answer):
    return json.loads(json.dumps(plain_answer(answer)))


def nested(value, convert):
    return [nested(v, convert) for v in value] if isinstance(value, list) else convert(value)


def numeric_forms(solution):
    """The same answer in every type a student may use (name, value)."""
    forms = [("list", solution), ("numpy", np.asarray(solution)), ("fraction", nested(solution, Fraction)),
             ("sympy-rational", nested(solution, sympy.Rational)), ("sympy-float", nested(solution, sympy.Float))]
    if isinstance(solution, list):
        forms += [("tuple", tuple(solution)), ("numpy-object", np.asarray(nested(solution, Fraction), dtype=object)),
                  ("sympy-matrix", sympy.Matrix(solution) if isinstance(solution[0], list) else
                   sympy.Matrix([solution]).reshape(1, len(solution)).tolist()[0])]
        if isinstance(solution[0], list):
            forms.append(("sympy-immutable", sympy.ImmutableMatrix(solution)))
    else:
        forms += [("numpy-scalar", np.float64(solution)), ("sympy-nsimplify", sympy.nsimplify(solution))]
    return forms


def wrong_forms(solution):
    shifted = (np.asarray(solution, float) + 0.37).tolist()
    return [("shifted", shifted), ("shifted-fraction", nested(shifted, Fraction)), ("bool", True), ("none", None),
            ("complex", 1 + 2j), ("dict", {"a": 1}), ("huge-int", 10 ** 400), ("text", "[1, 2"), ("bytes", b"1"),
            ("deep", [[[[[[1.0]]]]]]), ("long-list", list(range(100))), ("symbol", sympy.Symbol("x")),
            ("nan", float("nan")), ("strings-array", np.array(["a", "b"])), ("object", object())]


def cases():
    for exercise_id in ex.ids():
        for seed in SEEDS if ex.get(exercise_id).randomized else [0]:
            yield exercise_id, seed


def same_verdict(spec, answer):
    direct, regraded = check_spec(spec, answer), check_plain(spec, logged(answer))
    assert (direct.correct, direct.feedback, direct.hint) == (regraded.correct, regraded.feedback, regraded.hint)
    return direct


@pytest.mark.parametrize("exercise_id, seed", list(cases()))
def test_every_answer_type_is_regraded_identically(exercise_id, seed):
    spec = spec_of(exercise_id, seed)
    solution = ex.solution(exercise_id, seed)
    if spec["kind"] == "symbolic":
        symbols = {name: sympy.Symbol(name) for name in spec["symbols"]}
        expression = sympy.sympify(solution.replace("^", "**"), locals=symbols)  # the test's own trusted text
        honest = [("text", solution), ("sympy-expression", expression), ("sympy-expanded", sympy.expand(expression))]
        wrong = [("sympy-wrong", expression + 1), ("list", [1.0]), ("none", None), ("number", 2.0)]
    elif spec["kind"] == "yesno":  # 1 = yes, 0 = no; True/False and the words are answers here
        word, opposite = ("yes", "no") if solution == 1 else ("no", "yes")
        honest = numeric_forms(solution) + [("word", word), ("bool", bool(solution)), ("true-false", str(bool(solution)))]
        wrong = [("opposite-word", opposite), ("opposite-bool", not solution), ("opposite-number", 1 - solution),
                 ("two", 2), ("none", None), ("text", "maybe"), ("list", [solution]), ("object", object())]
    else:
        honest, wrong = numeric_forms(solution), wrong_forms(solution)
    for name, answer in honest:
        assert same_verdict(spec, answer).correct, (exercise_id, seed, name)
    for name, answer in wrong:
        assert not same_verdict(spec, answer).correct, (exercise_id, seed, name)


def test_every_exercise_is_covered():
    assert len({exercise_id for exercise_id, _ in cases()}) == len(ex.ids()) >= 32


def test_an_exact_answer_is_judged_exactly():
    reference = ex.solution("q-multiply", 0)
    assert reference == [0.0, 6.0, 0.0, 12.0]
    assert not ex.check("q-multiply", [0, 6, 0, 12.01], 0).correct
    assert ex.check("q-multiply", [0, 6, 0, 12 + 1e-12], 0).correct
    assert ex.check("q-multiply", [Fraction(0), Fraction(6), 0, sympy.Integer(12)], 0).correct
    assert spec_of("q-multiply", 0)["exact"] and not spec_of("cx-rotate-point", 1).get("exact")
    q = spec_of("q-multiply", 0)
    assert ex.check("q-multiply", [0, -6, 0, 12], 0).correct is False  # and mistakes are still recognised:
    assert ex.check("q-multiply", np.negative(reference).round(2).tolist(), 0).hint == "sign", q["mistakes"]


def test_a_decimal_answer_keeps_the_kinds_tolerance():
    spec = spec_of("cx-rotate-point", 1)
    rounded = np.round(ex.solution("cx-rotate-point", 1), 3).tolist()
    assert ex.check("cx-rotate-point", rounded, 1).correct and not spec.get("exact")


def test_a_forged_plain_answer_is_read_defensively():
    spec = spec_of("q-multiply", 0)
    for node in [{}, {"t": "list"}, {"t": "list", "type": "list", "n": 2, "items": "xx"}, {"t": "real", "type": "f"},
                 {"t": "array", "type": "a", "size": 4, "v": "abcd"}, {"t": "array", "type": "a", "size": 4,
                                                                       "v": [0, 6, 0, "12"]},
                 {"t": "sympy", "type": "s", "text": 5}, {"t": "str", "type": "str", "v": 12, "n": -1}]:
        result = check_plain(spec, node)
        assert not result.correct and result.feedback


def test_the_plain_form_docstring_examples():
    import doctest

    from rotlib.exercises import answer_data

    assert doctest.testmod(answer_data).failed == 0
