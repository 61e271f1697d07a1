"""The usual mistakes, as mutated reference answers with a hint code and a one-sentence message.

Each helper returns one mistake dict for a spec's ``mistakes`` list (see answers.py). Exercises pass
the mutated value (computed with rotlib from the same parameters) and, where it helps, a message
naming what was most likely done.
"""
from __future__ import annotations

import numpy as np

HINTS = ("transpose", "order", "intrinsic-extrinsic", "degrees", "xyzw", "half-angle", "conjugate",
         "unnormalized", "sign", "combination", "shortest-path", "squared", "norm", "lock-condition")


def as_list(value):
    return np.asarray(value, float).tolist()


def mistake(hint: str, message: str, value) -> dict:
    if hint not in HINTS:
        raise ValueError(f"unknown hint code {hint!r}; expected one of {HINTS}")
    return {"hint": hint, "message": message, "value": value if isinstance(value, str) else as_list(value)}


def transpose(value, message: str | None = None) -> dict:
    return mistake("transpose", message or "Your matrix is the transpose (the inverse) of the answer.", np.swapaxes(np.asarray(value, float), -1, -2))


def order(value, message: str | None = None) -> dict:
    return mistake("order", message or "You multiplied in the wrong order: matrix and quaternion products do not commute.", value)


def degrees_value(value, message: str | None = None) -> dict:
    return mistake("degrees", message or "You used degrees where the formula needs radians (cos(30) is not cos(30°)).", value)


def xyzw(q) -> dict:
    q = np.asarray(q, float)
    return mistake("xyzw", "You wrote the quaternion scalar-last [x, y, z, w]; this book is scalar-first [w, x, y, z].", np.roll(q, -1))


def xyzw_if_distinct(q, up_to_sign: bool) -> list:
    """[xyzw(q)], or [] where q written scalar-last is (up to sign, for rotations) q itself, e.g. [0.5, 0.5, 0.5, 0.5]."""
    q = np.asarray(q, float)
    rolled = np.roll(q, -1)
    same = np.allclose(rolled, q, atol=1e-2) or (up_to_sign and np.allclose(rolled, -q, atol=1e-2))
    return [] if same else [xyzw(q)]


def half_angle(value, message: str | None = None) -> dict:
    return mistake("half-angle", message or "You used the angle θ where the quaternion needs θ/2.", value)


def conjugate(value, message: str | None = None) -> dict:
    return mistake("conjugate", message or "You have the conjugate: it rotates by -θ instead of θ.", value)


def transform(hint: str, message: str, name: str) -> dict:
    return {"hint": hint, "message": message, "transform": name}


def degrees_answer() -> dict:
    return transform("degrees", "Your angles are in degrees; give radians (or type the degree sign, e.g. 30°).", "degrees")


def unnormalized() -> dict:
    return transform("unnormalized", "Right direction, but a rotation quaternion has norm 1: divide by its norm.", "normalize")


def extrinsic_euler() -> dict:
    return transform("intrinsic-extrinsic", "These are the angles of the other convention: uppercase sequences "
                     "rotate about the moving (intrinsic) axes, lowercase about the fixed (extrinsic) ones "
                     "(for a symmetric sequence such as ZYZ: the angles in reverse order).", "swapcase")


def reversed_euler() -> dict:
    return transform("order", "You listed the angles in reverse order: give them in the order of the sequence's letters.", "reverse")


DEFAULT_MISTAKES = {
    "angle": [degrees_answer],
    "euler": [degrees_answer, extrinsic_euler, reversed_euler],
    "rotation_quat": [unnormalized],
}


def with_defaults(kind: str, mistakes: list) -> list:
    """The exercise's own mistakes first (the first match wins), then the kind's standard ones."""
    return list(mistakes) + [make() for make in DEFAULT_MISTAKES.get(kind, ())]
