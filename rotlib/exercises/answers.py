"""Answer kinds, their equivalences and the judge that both front ends follow.

A *spec* (``web_spec(id, seed)``) is a JSON-able dict: ``kind``, ``shape``, tolerances, ``reference``,
``mistakes`` and kind extras (``seq`` for Euler angles, ``symbols``/``points``/``values`` for
expressions). ``judge(spec, value)`` decides on an already-read value; ``_static/rotlib-checker.js``
has the same judge, so a verdict never depends on where it was computed.

Kinds and equivalence:
- ``scalar``, ``vector``, ``matrix``, ``quaternion`` (a plain product: *not* up to sign): same shape,
  then every entry within ``tol + rtol*|reference entry|``.
- ``angle``: the difference wrapped to (-pi, pi] within ``tol`` (angles modulo 2 pi).
- ``rotation_quat``: norm within ``norm_tol`` of 1 and ``min(|a - r|, |a + r|)`` within ``tol``
  entrywise (q and -q are the same rotation).
- ``rotation_matrix``: the geodesic angle ``2 asin(|A - R|_F / (2 sqrt 2))``, exact for rotations and
  accurate for tiny angles (no arccos of a trace), within ``tol`` radians.
- ``euler``: the matrix the angles produce in the sequence ``seq`` (scipy's convention: uppercase
  intrinsic, lowercase extrinsic), compared with the reference matrix as above; so the alternative
  solution and any gimbal-lock split pass.
- An entrywise answer whose reference entries are all integers or small fractions (``exact`` in the
  spec) is judged to ``tol = rtol = 1e-9``: 12.01 is not 12; its mistakes are still recognised at
  the kind's tolerance (``diagnose``).
- ``symbolic``: the value at the spec's sample points within ``rtol*(1 + |value|)``; the Python checker
  then confirms with sympy (see checker.py).

Mistakes: ``{"hint", "message", "value"}`` (the answer matches a mistaken value under the same
equivalence) or ``{"hint", "message", "transform"}`` with transform ``degrees`` (the answer read as
degrees matches), ``swapcase`` (Euler angles of the other of intrinsic/extrinsic), ``reverse``
(Euler angles listed in reverse order), ``normalize`` (the normalized answer matches).
"""
from __future__ import annotations

import math
from typing import Any, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._typing import Mistake, Spec, Tree
from .parsing import AnswerError, evaluate

DEFAULTS: dict[str, dict[str, float]] = {
    "scalar": {"tol": 2e-3, "rtol": 1e-3},
    "angle": {"tol": 2e-3},
    "vector": {"tol": 2e-3, "rtol": 1e-3},
    "matrix": {"tol": 2e-3, "rtol": 1e-3},
    "quaternion": {"tol": 2e-3, "rtol": 1e-3},
    "rotation_quat": {"tol": 2e-3, "norm_tol": 5e-3},
    "rotation_matrix": {"tol": 3e-3, "orth_tol": 1e-2},
    "euler": {"tol": 3e-3},
    "symbolic": {"rtol": 1e-6},
    "yesno": {},  # yes = 1, no = 0 (see checker.read_yes_no)
}
NUMERIC_KINDS = tuple(k for k in DEFAULTS if k != "symbolic")


def wrap_angle(x: float) -> float:
    """x wrapped to (-pi, pi]."""
    y = math.remainder(x, 2 * math.pi)
    return math.pi if y == -math.pi else y


def rotation_chord_angle(a: ArrayLike, r: ArrayLike) -> float:
    """Geodesic angle 2 asin(|A - R|_F / (2 sqrt 2)) between two 3x3 matrices (accurate near 0)."""
    with np.errstate(all="ignore"):
        chord = float(np.linalg.norm(np.asarray(a, float) - np.asarray(r, float)))
    if not math.isfinite(chord):
        return math.inf
    return 2 * math.asin(min(1.0, chord / (2 * math.sqrt(2))))


def euler_matrix(angles: ArrayLike, seq: str) -> NDArray[np.float64]:
    from rotlib import euler_to_matrix

    return euler_to_matrix(np.asarray(angles, float), seq)


def entries_close(a: ArrayLike, r: ArrayLike, tol: float, rtol: float) -> bool:
    with np.errstate(all="ignore"):
        return bool(np.all(np.abs(np.asarray(a, float) - np.asarray(r, float)) <= tol + rtol * np.abs(np.asarray(r, float))))


def max_error(a: ArrayLike, r: ArrayLike) -> float:
    with np.errstate(all="ignore"):
        return float(np.max(np.abs(np.asarray(a, float) - np.asarray(r, float))))


def symbolic_values(spec: Spec, tree: Tree) -> list[float | None]:
    """Values of an expression tree at the spec's sample points (None where it is undefined)."""
    values: list[float | None] = []
    for point in spec["points"]:
        try:
            values.append(evaluate(tree, dict(zip(spec["symbols"], point))))
        except AnswerError:
            values.append(None)
    return values


def same_values(values: list[float | None], target: list[float], rtol: float) -> bool:
    return all(v is not None and abs(v - t) <= rtol * (1 + abs(t)) for v, t in zip(values, target))


def matches(spec: Spec, value: Any, target: Any) -> bool:
    """Is ``value`` (read answer; for 'symbolic' its values at the points) equivalent to ``target``?"""
    kind: str = spec["kind"]
    tol = cast(float, spec.get("tol"))  # None only for the symbolic kind, which does not use it
    if kind == "symbolic":
        return same_values(value, target, spec["rtol"])
    if kind == "angle":
        return abs(wrap_angle(value - target)) <= tol
    if kind in ("scalar", "vector", "matrix", "quaternion"):
        return entries_close(value, target, tol, spec["rtol"])
    if kind == "rotation_quat":
        norm = math.sqrt(sum(v * v for v in value))
        if abs(norm - 1) > spec["norm_tol"]:
            return False
        return entries_close(value, target, tol, 0) or entries_close(value, [-t for t in target], tol, 0)
    if kind == "rotation_matrix":
        return rotation_chord_angle(value, target) <= tol
    if kind == "euler":
        return rotation_chord_angle(euler_matrix(value, spec["seq"]), target) <= tol
    if kind == "yesno":
        return float(value) == float(target)
    raise ValueError(f"unknown answer kind {kind!r}")


def transformed(spec: Spec, value: Any, transform: str) -> Any:
    """The answer under a mistake's transform, or None where the transform does not apply."""
    if transform == "degrees":
        return np.multiply(value, math.pi / 180).tolist() if isinstance(value, list) else value * math.pi / 180
    if transform == "normalize":
        norm = math.sqrt(sum(v * v for v in value))
        if norm == 0 or abs(norm - 1) <= spec["norm_tol"]:
            return None
        return [v / norm for v in value]
    if transform == "swapcase":
        return ("swapcase", value)
    if transform == "reverse":
        return list(reversed(value))
    raise ValueError(f"unknown mistake transform {transform!r}")


def mistake_matches(spec: Spec, value: Any, mistake: Mistake) -> bool:
    if "value" in mistake:
        target = mistake["value"]
        if spec["kind"] == "rotation_quat":  # a mistaken quaternion need not have norm 1
            return entries_close(value, target, spec["tol"], 0) or entries_close(value, [-t for t in target], spec["tol"], 0)
        return matches(spec, value, target)
    candidate = transformed(spec, value, mistake["transform"])
    if candidate is None:
        return False
    if isinstance(candidate, tuple):  # Euler angles in the other of intrinsic / extrinsic
        other = spec["seq"].swapcase()
        tol: float = spec["tol"]
        return rotation_chord_angle(euler_matrix(candidate[1], other), spec["reference"]) <= tol
    return matches(spec, candidate, spec["reference"])


def yes_no_word(value: float) -> str:
    return "yes" if float(value) == 1 else "no"


def describe_shape(shape: Any) -> str:
    shape = tuple(shape)
    if shape == ():
        return "a single number"
    if len(shape) == 1:
        return f"a list of {shape[0]} number{'s' if shape[0] != 1 else ''}"
    return "a " + "x".join(str(n) for n in shape) + " array"


def judge(spec: Spec, value: Any) -> tuple[bool, str, str | None]:
    """(correct, feedback, hint) for a read answer: nested lists of floats, or an expression tree."""
    kind = spec["kind"]
    if kind == "symbolic":
        values = symbolic_values(spec, value)
        if matches(spec, values, spec["values"]):
            return True, correct_feedback(spec), None
        for mistake in spec["mistakes"]:
            if same_values(values, mistake["value"], spec["rtol"]):
                return False, mistake["message"], mistake["hint"]
        if any(v is None for v in values):
            return False, "Not correct: your expression is undefined at some of the test points.", None
        return False, "Not correct: your expression differs from the answer at the test points.", None

    shape = list(np.shape(value))
    if shape != list(spec["shape"]):
        return (False, f"Expected {spec['expect']}; you gave {describe_shape(shape)}.", "shape")
    flat = np.ravel(np.asarray(value, float))
    if not np.all(np.isfinite(flat)):
        return False, "The answer contains NaN or infinity; expected finite numbers.", "nonfinite"
    if np.any(np.abs(flat) > 1e12):
        return False, "The answer contains numbers larger than 1e12; that cannot be right here.", "nonfinite"
    reference = spec["reference"]
    if matches(spec, value, reference):
        return True, correct_feedback(spec), None
    diagnose = {**spec, **spec.get("diagnose", {})}  # exact answers: mistakes still at the kind's tolerance
    for mistake in spec["mistakes"]:
        if mistake_matches(diagnose, value, mistake):
            return False, mistake["message"], mistake["hint"]
    if kind == "yesno":
        return False, f"Not correct: the answer is not {yes_no_word(value)}.", None
    return False, generic_feedback(spec, value), None


def correct_feedback(spec: Spec) -> str:
    """What 'correct' meant for this kind (the tolerance), in one sentence."""
    kind, tol = spec["kind"], spec.get("tol", 0)
    if kind in ("rotation_matrix", "euler"):
        return f"Within {tol:.6g} rad of the expected rotation."
    if kind == "rotation_quat":
        return "The same rotation as the answer (q and -q both count)."
    if kind == "angle":
        return f"Within {tol:.6g} rad of the answer (modulo 2π)."
    if kind == "symbolic":
        return "Equal to the answer at every test point."
    if kind == "yesno":
        return f"Right: {yes_no_word(spec['reference'])}."
    return "Every entry matches the answer within the tolerance."


def generic_feedback(spec: Spec, value: Any) -> str:
    kind, reference = spec["kind"], spec["reference"]
    if kind == "rotation_quat":
        norm = math.sqrt(sum(v * v for v in value))
        if abs(norm - 1) > spec["norm_tol"]:
            return f"Not a rotation quaternion: its norm is {norm:.4g}, a rotation quaternion has norm 1."
        return "Not correct: this unit quaternion is a different rotation."
    if kind == "rotation_matrix":
        a = np.asarray(value, float)
        orth = float(np.linalg.norm(a.T @ a - np.eye(3)))
        if orth > spec["orth_tol"]:
            return f"Not a rotation matrix: its columns are not orthonormal (|R^T R - I| = {orth:.3g})."
        if np.linalg.det(a) < 0:
            return "Not a rotation matrix: its determinant is -1 (a reflection)."
        angle = rotation_chord_angle(a, reference)
        return f"Not correct: your rotation is {angle:.3g} rad ({math.degrees(angle):.3g}°) away from the answer."
    if kind == "euler":
        angle = rotation_chord_angle(euler_matrix(value, spec["seq"]), reference)
        return (f"Not correct: in the sequence {spec['seq']} your angles give a rotation {angle:.3g} rad "
                f"({math.degrees(angle):.3g}°) away from the given one.")
    if kind == "angle":
        return f"Not correct: your angle is {abs(wrap_angle(value - reference)):.3g} rad away from the answer (radians expected)."
    return f"Not correct: the largest difference from the answer is {max_error(value, reference):.3g}."
