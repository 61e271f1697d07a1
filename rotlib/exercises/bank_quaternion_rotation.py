"""Exercises of chapters/quaternion_rotation.md: rotate a vector, quaternion to matrix, compose, derive an entry."""
from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

import rotlib as rl

from . import diagnostics as d
from ._typing import Answer, Mistake, Params
from .bank_axis_angle import random_direction, unit
from .bank_quaternions import random_quat
from .registry import Exercise, register
from .text import deg, mat, quat, row, vec

SLIDES_AXIS = [2.0, -2.0, -1.0]  # the slides' (0.67, -0.67, -0.33), i.e. (2, -2, -1)/3 rounded


def unit_random_quat(rng: np.random.Generator) -> list[float]:
    q = np.asarray(random_quat(rng))
    unit: list[float] = (q / np.linalg.norm(q)).tolist()
    return unit


# -- rotate a vector with q v q* -----------------------------------------------------------------------

def rv_params(rng: np.random.Generator, seed: int) -> Params:
    if seed == 0:
        return {"axis": SLIDES_AXIS, "angle": math.radians(40), "v": [1.0, 1.0, 1.0]}
    return {"axis": random_direction(rng), "angle": math.radians(int(rng.integers(2, 34)) * 5),
            "v": rng.integers(-3, 4, size=3).astype(float).tolist()}


def rv_quat(p: Params, angle: float | None = None) -> NDArray[np.float64]:
    return rl.axis_angle_to_quat(p["axis"], p["angle"] if angle is None else angle)


def rv_statement(p: Params) -> str:
    return (f"Rotate $\\mathbf v = {vec(p['v'])}$ by ${deg(p['angle'])}$ about the axis through ${row(p['axis'])}$ "
            "(right-hand rule) using quaternions: build $q$, then compute $q\\,[0, \\mathbf v]\\,q^*$. "
            "Give the rotated vector.")


def rv_solution(p: Params) -> Answer:
    return rl.quat_rotate(rv_quat(p), p["v"])


def rv_solution_text(p: Params) -> str:
    return (f"$\\hat n = {vec(unit(p['axis']))}$, $q = [\\cos(\\theta/2), \\sin(\\theta/2)\\hat n] = {quat(rv_quat(p))}$. "
            f"Then $q\\,[0, \\mathbf v]\\,q^* = [0, {row(rv_solution(p))}]$; the vector part is the answer.")


def rv_mistakes(p: Params) -> list[Mistake]:
    q = rv_quat(p)
    return [d.conjugate(rl.quat_rotate(rl.quat_conj(q), p["v"]), "You computed q* v q, which rotates by -θ "
                                                               "(the slides' left-handed Theorem 14); use q v q*."),
            d.half_angle(rl.quat_rotate(rv_quat(p, 2 * p["angle"]), p["v"]), "You rotated by 2θ: the quaternion must be "
                                                                             "built from θ/2, not θ."),
            d.degrees_value(rl.quat_rotate(rv_quat(p, math.degrees(p["angle"])), p["v"]))] + raw_axis_mistake(p)


def raw_axis_mistake(p: Params) -> list[Mistake]:
    """q built from the axis direction as given, not normalized: q v q* then also scales by |q|^2."""
    raw = np.asarray(p["axis"], float)
    if abs(np.linalg.norm(raw) - 1) <= 1e-9:
        return []
    q = np.r_[math.cos(p["angle"] / 2), math.sin(p["angle"] / 2) * raw]
    rotated = rl.quat_mul(rl.quat_mul(q, np.r_[0.0, p["v"]]), rl.quat_conj(q))[1:]
    return [d.mistake("unnormalized", "You built q from the axis direction without normalizing it, so q is not a unit "
                                      "quaternion: use the unit axis.", rotated)]


register(Exercise(
    id="qr-rotate-vector", chapter="quaternion_rotation", title="Rotate a vector with a quaternion",
    skill="rotate a vector", kind="vector", shape=(3,), params=rv_params, statement=rv_statement,
    solution=rv_solution, solution_text=rv_solution_text, mistakes=rv_mistakes))


# -- quaternion to matrix ------------------------------------------------------------------------------

def qm_params(rng: np.random.Generator, seed: int) -> Params:
    return {"q": [0.5, 0.5, -0.5, 0.5] if seed == 0 else unit_random_quat(rng)}


def qm_statement(p: Params) -> str:
    return f"Give the rotation matrix of the unit quaternion $q = {quat(p['q'])}$ (scalar first, $v \\mapsto q v q^*$)."


def qm_solution(p: Params) -> Answer:
    return rl.quat_to_matrix(p["q"])


def qm_solution_text(p: Params) -> str:
    return ("$$ R = \\begin{bmatrix} 1 - 2(y^2+z^2) & 2(xy - wz) & 2(xz + wy) \\\\ 2(xy + wz) & 1 - 2(x^2+z^2) & 2(yz - wx) \\\\ "
            "2(xz - wy) & 2(yz + wx) & 1 - 2(x^2+y^2) \\end{bmatrix} = " + mat(qm_solution(p)) + " $$")


def qm_mistakes(p: Params) -> list[Mistake]:
    q = np.asarray(p["q"])
    return [d.transpose(qm_solution(p), "Your matrix is the transpose: that is the matrix of q* (the rotation by -θ)."),
            d.mistake("xyzw", "You read q as scalar-last [x, y, z, w] (as scipy's Rotation.from_quat does by default); "
                              "this book writes [w, x, y, z].",
                      rl.quat_to_matrix(np.roll(q, 1)))]  # [q0, q1, q2, q3] read as x, y, z, w: w = q3


register(Exercise(
    id="qr-quat-to-matrix", chapter="quaternion_rotation", title="Quaternion to rotation matrix",
    skill="convert representations", kind="rotation_matrix", shape=(3, 3), params=qm_params, statement=qm_statement,
    solution=qm_solution, solution_text=qm_solution_text, mistakes=qm_mistakes))


# -- compose two rotations -----------------------------------------------------------------------------

def co_params(rng: np.random.Generator, seed: int) -> Params:
    if seed == 0:
        return {"axes": [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]], "angles": [math.radians(90), math.radians(90)]}
    return {"axes": [random_direction(rng), random_direction(rng)],
            "angles": [math.radians(int(rng.integers(2, 34)) * 5) for _ in range(2)]}


def co_quats(p: Params) -> list[NDArray[np.float64]]:
    return [rl.axis_angle_to_quat(a, t) for a, t in zip(p["axes"], p["angles"])]


def co_statement(p: Params) -> str:
    q1, q2 = co_quats(p)
    return (f"First rotate by $q_1 = {quat(q1)}$, then rotate the result by $q_2 = {quat(q2)}$ (active rotations, "
            "$v \\mapsto q v q^*$). Give the single unit quaternion of the combined rotation.")


def co_solution(p: Params) -> Answer:
    q1, q2 = co_quats(p)
    return rl.quat_mul(q2, q1)


def co_solution_text(p: Params) -> str:
    return ("$q_2 (q_1 v q_1^*) q_2^* = (q_2 q_1)\\, v\\, (q_2 q_1)^*$, so the combined rotation is $q_2 q_1$ "
            f"(the first rotation on the right): $q_2 q_1 = {quat(co_solution(p))}$, up to sign.")


def co_mistakes(p: Params) -> list[Mistake]:
    q1, q2 = co_quats(p)
    return [d.order(rl.quat_mul(q1, q2), "Wrong order: applying q1 first and q2 second is q2 q1 (the first rotation "
                                          "stands on the right, as with matrices)."),
            *d.xyzw_if_distinct(co_solution(p), up_to_sign=True)]


register(Exercise(
    id="qr-compose", chapter="quaternion_rotation", title="Compose two quaternion rotations", skill="compose in order",
    kind="rotation_quat", shape=(4,), params=co_params, statement=co_statement, solution=co_solution,
    solution_text=co_solution_text, mistakes=co_mistakes))


# -- derive an entry of the matrix ---------------------------------------------------------------------

ENTRIES = [(0, 1), (0, 2), (1, 0), (1, 2), (2, 0), (2, 1)]


def en_params(rng: np.random.Generator, seed: int) -> Params:
    return {"entry": list(ENTRIES[0 if seed == 0 else int(rng.integers(len(ENTRIES)))])}


def entry_expression(i: int, j: int) -> str:
    import sympy

    w, x, y, z, a, b, c = sympy.symbols("w x y z a b c", real=True)
    def mul(p: list[Any], q: list[Any]) -> list[Any]:  # sympy expressions
        return [p[0] * q[0] - p[1] * q[1] - p[2] * q[2] - p[3] * q[3],
                p[0] * q[1] + p[1] * q[0] + p[2] * q[3] - p[3] * q[2],
                p[0] * q[2] - p[1] * q[3] + p[2] * q[0] + p[3] * q[1],
                p[0] * q[3] + p[1] * q[2] - p[2] * q[1] + p[3] * q[0]]
    q, v = [w, x, y, z], [0, a, b, c]
    rotated = mul(mul(q, v), [w, -x, -y, -z])[1 + i]
    return str(sympy.factor(sympy.expand(rotated).coeff([a, b, c][j])))


def en_statement(p: Params) -> str:
    i, j = p["entry"]
    return ("Expand $q\\,[0, \\mathbf v]\\,q^*$ for $q = w + xi + yj + zk$ and read off the rotation matrix. Give "
            f"the entry $r_{{{i + 1}{j + 1}}}$ as an expression in `w`, `x`, `y`, `z`.")


def en_solution(p: Params) -> Answer:
    return entry_expression(*p["entry"])


def en_solution_text(p: Params) -> str:
    i, j = p["entry"]
    return f"Collecting the coefficient of $v_{j + 1}$ in component {i + 1} of $q v q^*$: $r_{{{i + 1}{j + 1}}}$ = `{en_solution(p)}`."


def en_mistakes(p: Params) -> list[Mistake]:
    i, j = p["entry"]
    return [d.mistake("transpose", "That is the entry of the transpose (the matrix of q*): the sign of the w-term flips.",
                      entry_expression(j, i))]


register(Exercise(
    id="qr-derive-entry", chapter="quaternion_rotation", title="Derive the quaternion-to-matrix formula",
    skill="derive a formula symbolically", kind="symbolic", params=en_params, statement=en_statement,
    solution=en_solution, solution_text=en_solution_text, mistakes=en_mistakes,
    extra=lambda p: {"symbols": ["w", "x", "y", "z"], "domain": [-1, 1]}, answer_help="an expression in w, x, y, z"))
