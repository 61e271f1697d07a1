"""The usual mistakes, as mutated reference answers with a hint code and a one-sentence message.

Each helper returns one mistake dict for a spec's ``mistakes`` list (see answers.py). Exercises pass
the mutated value (computed with rotlib from the same parameters) and, where it helps, a message
naming what was most likely done.
"""
from __future__ import annotations

from typing import Any, Callable

import numpy as np
from numpy.typing import ArrayLike

from ._typing import Mistake

HINTS: tuple[str, ...] = ("transpose", "order", "intrinsic-extrinsic", "degrees", "xyzw", "half-angle", "conjugate",
                          "unnormalized", "sign", "combination", "shortest-path", "squared", "norm", "translation",
                          "frame", "lock-condition")
HINTS += ("reflection", "approximation", "weights")  # chapters/averaging.md


def as_list(value: ArrayLike) -> Any:
    return np.asarray(value, float).tolist()


def mistake(hint: str, message: str, value: ArrayLike | str) -> Mistake:
    if hint not in HINTS:
        raise ValueError(f"unknown hint code {hint!r}; expected one of {HINTS}")
    return {"hint": hint, "message": message, "value": value if isinstance(value, str) else as_list(value)}


def transpose(value: ArrayLike, message: str | None = None) -> Mistake:
    return mistake("transpose", message or "Your matrix is the transpose (the inverse) of the answer.", np.swapaxes(np.asarray(value, float), -1, -2))


def order(value: ArrayLike, message: str | None = None) -> Mistake:
    return mistake("order", message or "You multiplied in the wrong order: matrix and quaternion products do not commute.", value)


def degrees_value(value: ArrayLike, message: str | None = None) -> Mistake:
    return mistake("degrees", message or "You used degrees where the formula needs radians (cos(30) is not cos(30°)).", value)


def xyzw(q: ArrayLike) -> Mistake:
    q = np.asarray(q, float)
    return mistake("xyzw", "You wrote the quaternion scalar-last [x, y, z, w]; this book is scalar-first [w, x, y, z].", np.roll(q, -1))


def xyzw_if_distinct(q: ArrayLike, up_to_sign: bool) -> list[Mistake]:
    """[xyzw(q)], or [] where q written scalar-last is (up to sign, for rotations) q itself, e.g. [0.5, 0.5, 0.5, 0.5]."""
    q = np.asarray(q, float)
    rolled = np.roll(q, -1)
    same = np.allclose(rolled, q, atol=1e-2) or (up_to_sign and np.allclose(rolled, -q, atol=1e-2))
    return [] if same else [xyzw(q)]


def half_angle(value: ArrayLike, message: str | None = None) -> Mistake:
    return mistake("half-angle", message or "You used the angle θ where the quaternion needs θ/2.", value)


def conjugate(value: ArrayLike, message: str | None = None) -> Mistake:
    return mistake("conjugate", message or "You have the conjugate: it rotates by -θ instead of θ.", value)


def distinct(mistakes: list[Mistake], answer: ArrayLike, tol: float = 1e-2) -> list[Mistake]:
    """The value mistakes that differ from the answer and from every earlier mistake by more than ``tol``.

    With round numbers a slip can give the right answer (R^T = R for a half turn, a point on the rotation
    axis is not moved); such a "mistake" must not be diagnosed, and of two that coincide the first wins.
    """
    kept: list[Mistake] = []
    seen = [np.ravel(np.asarray(answer, float))]
    for m in mistakes:
        if "value" in m and not isinstance(m["value"], str):
            value = np.ravel(np.asarray(m["value"], float))
            if any(v.shape == value.shape and np.abs(v - value).max() <= tol for v in seen):
                continue
            seen.append(value)
        kept.append(m)
    return kept


def transform(hint: str, message: str, name: str) -> Mistake:
    return {"hint": hint, "message": message, "transform": name}


def degrees_answer() -> Mistake:
    return transform("degrees", "Your angles are in degrees; give radians (or type the degree sign, e.g. 30°).", "degrees")


def unnormalized() -> Mistake:
    return transform("unnormalized", "Right direction, but a rotation quaternion has norm 1: divide by its norm.", "normalize")


def extrinsic_euler() -> Mistake:
    return transform("intrinsic-extrinsic", "These are the angles of the other convention: uppercase sequences "
                     "rotate about the moving (intrinsic) axes, lowercase about the fixed (extrinsic) ones "
                     "(for a symmetric sequence such as ZYZ: the angles in reverse order).", "swapcase")


def reversed_euler() -> Mistake:
    return transform("order", "You listed the angles in reverse order: give them in the order of the sequence's letters.", "reverse")


DEFAULT_MISTAKES: dict[str, list[Callable[[], Mistake]]] = {
    "angle": [degrees_answer],
    "euler": [degrees_answer, extrinsic_euler, reversed_euler],
    "rotation_quat": [unnormalized],
}


def with_defaults(kind: str, mistakes: list[Mistake]) -> list[Mistake]:
    """The exercise's own mistakes first (the first match wins), then the kind's standard ones."""
    return list(mistakes) + [make() for make in DEFAULT_MISTAKES.get(kind, ())]
