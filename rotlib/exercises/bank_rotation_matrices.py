"""Exercises of chapters/rotation_matrices.md: build a matrix, change frames, rotate a vector."""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

import rotlib as rl

from . import diagnostics as d
from ._typing import Answer, Mistake, Params
from .registry import Exercise, register
from .text import AXIS_NAMES, deg, mat, num, vec

ROTATIONS = {"x": "rot_x", "y": "rot_y", "z": "rot_z"}


def elementary(axis: str, angle: float) -> NDArray[np.float64]:
    matrix: NDArray[np.float64] = getattr(rl, ROTATIONS[axis])(angle)
    return matrix


def random_axis_angle(rng: np.random.Generator) -> tuple[str, float]:
    axis = str(rng.choice(list("xyz")))
    degrees = int(rng.choice([-1, 1])) * int(rng.integers(3, 34)) * 5
    return axis, math.radians(degrees)


def random_point(rng: np.random.Generator) -> list[float]:
    point: list[float] = rng.integers(-3, 4, size=3).astype(float).tolist()
    return point


def axis_angle_point(rng: np.random.Generator, seed: int, axis0: str, degrees0: float, key: str, point0: list[float]) -> Params:
    """Seed 0: the slides' example; otherwise a random axis, angle and integer point."""
    if seed == 0:
        return {"axis": axis0, "angle": math.radians(degrees0), key: point0}
    axis, angle = random_axis_angle(rng)
    return {"axis": axis, "angle": angle, key: random_point(rng)}


# -- build a matrix from direction cosines -------------------------------------------------------

def dc_params(rng: np.random.Generator, seed: int) -> Params:
    if seed == 0:
        return {"axis": "z", "angle": math.radians(30)}
    axis, angle = random_axis_angle(rng)
    return {"axis": axis, "angle": angle}


def dc_statement(p: Params) -> str:
    return (f"Frame $\\{{B\\}}$ is frame $\\{{A\\}}$ turned by ${deg(p['angle'])}$ about ${AXIS_NAMES[p['axis']]}$ "
            "(counterclockwise seen from the tip of the axis when the angle is positive). "
            "Using direction cosines, write the matrix ${}^A\\mathbf R_B$ whose columns are the axes "
            "$\\hat X_B, \\hat Y_B, \\hat Z_B$ written in $\\{A\\}$-coordinates.")


def dc_solution(p: Params) -> Answer:
    return elementary(p["axis"], p["angle"])


def dc_solution_text(p: Params) -> str:
    R = dc_solution(p)
    return ("Each column is one axis of $\\{B\\}$ projected on the axes of $\\{A\\}$, e.g. the first column is "
            "$(\\hat X_B\\cdot\\hat X_A, \\hat X_B\\cdot\\hat Y_A, \\hat X_B\\cdot\\hat Z_A)$. "
            f"For a turn by ${deg(p['angle'])}$ about ${AXIS_NAMES[p['axis']]}$ this is the elementary rotation\n\n"
            f"$$ {{}}^A\\mathbf R_B = {mat(R)} $$")


def dc_mistakes(p: Params) -> list[Mistake]:
    R = dc_solution(p)
    return [d.transpose(R, "Your matrix is the transpose of the answer: its rows are B's axes, but the columns "
                           "must be B's axes written in A-coordinates (that transpose is B_R_A)."),
            d.degrees_value(elementary(p["axis"], math.degrees(p["angle"])),
                            "You took cos and sin of the angle in degrees as if it were radians: convert to radians first.")]


register(Exercise(
    id="rm-direction-cosines", chapter="rotation_matrices", title="A rotation matrix from direction cosines",
    skill="build a matrix", kind="rotation_matrix", shape=(3, 3), params=dc_params, statement=dc_statement,
    solution=dc_solution, solution_text=dc_solution_text, mistakes=dc_mistakes))


# -- change of frame: A_P = A_R_B B_P ---------------------------------------------------------------

def cf_params(rng: np.random.Generator, seed: int) -> Params:
    return axis_angle_point(rng, seed, "z", 30, "B_P", [1.732, 1.0, 0.0])


def cf_statement(p: Params) -> str:
    R = elementary(p["axis"], p["angle"])
    return ("Frame $\\{B\\}$ has the orientation\n\n"
            f"$$ {{}}^A\\mathbf R_B = {mat(R)} $$\n\n"
            f"relative to $\\{{A\\}}$ (a turn by ${deg(p['angle'])}$ about ${AXIS_NAMES[p['axis']]}$). "
            f"A point has $\\{{B\\}}$-coordinates ${{}}^B\\mathbf P = {vec(p['B_P'])}$. Find ${{}}^A\\mathbf P$.")


def cf_solution(p: Params) -> Answer:
    return elementary(p["axis"], p["angle"]) @ np.asarray(p["B_P"])


def cf_solution_text(p: Params) -> str:
    return ("Change of coordinates is one multiplication, ${}^A\\mathbf P = {}^A\\mathbf R_B\\,{}^B\\mathbf P$:\n\n"
            f"$$ {{}}^A\\mathbf P = {mat(elementary(p['axis'], p['angle']))} {vec(p['B_P'])} = {vec(cf_solution(p))} $$")


def transposed_and_degrees(p: Params, key: str, transpose_message: str) -> list[Mistake]:
    """The two usual slips of R @ P: multiplying by R^T instead, and cos/sin of the angle in degrees."""
    R, P = elementary(p["axis"], p["angle"]), np.asarray(p[key])
    return [d.mistake("transpose", transpose_message, R.T @ P),
            d.degrees_value(elementary(p["axis"], math.degrees(p["angle"])) @ P)]


def cf_mistakes(p: Params) -> list[Mistake]:
    return transposed_and_degrees(p, "B_P", "You multiplied by the transpose B_R_A = (A_R_B)^T, which maps A- to "
                                            "B-coordinates; use A_P = A_R_B B_P.")


register(Exercise(
    id="rm-change-frame", chapter="rotation_matrices", title="Change of frame", skill="change frames",
    kind="vector", shape=(3,), params=cf_params, statement=cf_statement, solution=cf_solution,
    solution_text=cf_solution_text, mistakes=cf_mistakes))


# -- the inverse change of frame: B_P = A_R_B^T A_P -------------------------------------------------

def inv_params(rng: np.random.Generator, seed: int) -> Params:
    return axis_angle_point(rng, seed, "z", 30, "A_P", [1.0, 1.732, 0.0])


def inv_statement(p: Params) -> str:
    R = elementary(p["axis"], p["angle"])
    return (f"With ${{}}^A\\mathbf R_B = {mat(R)}$ and a point with $\\{{A\\}}$-coordinates "
            f"${{}}^A\\mathbf P = {vec(p['A_P'])}$, find its $\\{{B\\}}$-coordinates ${{}}^B\\mathbf P$.")


def inv_solution(p: Params) -> Answer:
    return elementary(p["axis"], p["angle"]).T @ np.asarray(p["A_P"])


def inv_solution_text(p: Params) -> str:
    return ("The inverse of a rotation matrix is its transpose, ${}^B\\mathbf R_A = {}^A\\mathbf R_B^{\\mathsf T}$, so "
            f"$$ {{}}^B\\mathbf P = {{}}^A\\mathbf R_B^{{\\mathsf T}}\\,{{}}^A\\mathbf P = {vec(inv_solution(p))} $$")


def inv_mistakes(p: Params) -> list[Mistake]:
    R, P = elementary(p["axis"], p["angle"]), np.asarray(p["A_P"])
    return [d.mistake("transpose", "You multiplied by A_R_B itself; going from A- to B-coordinates needs its "
                                   "transpose B_R_A = (A_R_B)^T.", R @ P)]


register(Exercise(
    id="rm-inverse-frame", chapter="rotation_matrices", title="Back from A to B coordinates",
    skill="change frames", kind="vector", shape=(3,), params=inv_params, statement=inv_statement,
    solution=inv_solution, solution_text=inv_solution_text, mistakes=inv_mistakes))


# -- rotate a vector ---------------------------------------------------------------------------------

def rv_params(rng: np.random.Generator, seed: int) -> Params:
    return axis_angle_point(rng, seed, "x", 30, "P", [0.0, 1.0, 1.732])


def rv_statement(p: Params) -> str:
    return (f"Rotate the vector ${{}}^A\\mathbf P = {vec(p['P'])}$ by ${deg(p['angle'])}$ about "
            f"${AXIS_NAMES[p['axis']]}$ (an active rotation, right-hand rule). Find ${{}}^A\\mathbf P'$.")


def rv_solution(p: Params) -> Answer:
    return elementary(p["axis"], p["angle"]) @ np.asarray(p["P"])


def rv_solution_text(p: Params) -> str:
    R = elementary(p["axis"], p["angle"])
    return (f"$$ {{}}^A\\mathbf P' = R_{{{p['axis']}}}({deg(p['angle'])})\\,{{}}^A\\mathbf P = {mat(R)} {vec(p['P'])} "
            f"= {vec(rv_solution(p))} $$\n\nThe length is unchanged: ${num(np.linalg.norm(p['P']))}$.")


def rv_mistakes(p: Params) -> list[Mistake]:
    return transposed_and_degrees(p, "P", "You rotated the other way (clockwise): that is the transposed matrix, "
                                          "a rotation by minus the angle.")


register(Exercise(
    id="rm-rotate-vector", chapter="rotation_matrices", title="Rotate a vector about a coordinate axis",
    skill="rotate a vector", kind="vector", shape=(3,), params=rv_params, statement=rv_statement,
    solution=rv_solution, solution_text=rv_solution_text, mistakes=rv_mistakes))
