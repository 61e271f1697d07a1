"""Exercises of chapters/complex_numbers.md: magnitude, the product matrix, 2D rotation, e^{iθ}."""
from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

import rotlib as rl

from . import diagnostics as d
from ._typing import Answer, Mistake, Params
from .registry import Exercise, register
from .text import cplx, deg, mat, num, vec


def random_complex(rng: np.random.Generator) -> list[float]:
    values = rng.integers(-5, 6, size=2)
    while not values.all():  # both parts non-zero, so no mistake coincides with the answer
        values = rng.integers(-5, 6, size=2)
    parts: list[float] = values.astype(float).tolist()
    return parts


# -- rotate a point of the plane --------------------------------------------------------------------

def rot_params(rng: np.random.Generator, seed: int) -> Params:
    if seed == 0:  # the slides' example: (4, 1) by 30 degrees counterclockwise
        return {"point": [4.0, 1.0], "angle": math.radians(30)}
    return {"point": random_complex(rng), "angle": math.radians(int(rng.integers(1, 36)) * 10 * int(rng.choice([-1, 1])))}


def rotate(point: Sequence[float], angle: float) -> list[float]:
    z = rl.complex_rotate(complex(*point), angle)
    return [float(np.real(z)), float(np.imag(z))]


def rot_statement(p: Params) -> str:
    x, y = p["point"]
    direction = "counterclockwise" if p["angle"] > 0 else "clockwise"
    return (f"Rotate the point $({num(x)}, {num(y)})$ of the plane {direction} by ${deg(abs(p['angle']))}$ "
            "about the origin, using complex multiplication. Give the new point as $[x, y]$.")


def rot_solution(p: Params) -> Answer:
    return rotate(p["point"], p["angle"])


def rot_solution_text(p: Params) -> str:
    x, y = p["point"]
    t = p["angle"]
    return (f"Write the point as $z = {cplx(x, y)}$ and multiply by $e^{{i\\theta}} = \\cos\\theta + i\\sin\\theta$ with "
            f"$\\theta = {deg(t)}$: $$ (x\\cos\\theta - y\\sin\\theta) + (x\\sin\\theta + y\\cos\\theta)\\,i = "
            f"{cplx(*rot_solution(p))} $$")


def rot_mistakes(p: Params) -> list[Mistake]:
    return [d.conjugate(rotate(p["point"], -p["angle"]), "You rotated the wrong way: multiplying by the conjugate "
                                                          "cos θ - i sin θ turns by -θ."),
            d.degrees_value(rotate(p["point"], math.degrees(p["angle"])))]


register(Exercise(
    id="cx-rotate-point", chapter="complex_numbers", title="Rotating a point with a complex number",
    skill="rotate a vector", kind="vector", shape=(2,), params=rot_params, statement=rot_statement,
    solution=rot_solution, solution_text=rot_solution_text, mistakes=rot_mistakes,
    answer_help="a point [x, y]"))


# -- magnitude -----------------------------------------------------------------------------------------

def mag_params(rng: np.random.Generator, seed: int) -> Params:
    return {"z": [3.0, 4.0] if seed == 0 else random_complex(rng)}


def mag_statement(p: Params) -> str:
    a, b = p["z"]
    return f"Find the magnitude $\\lVert z \\rVert$ of $z = {cplx(a, b)}$."


def mag_solution(p: Params) -> Answer:
    return math.hypot(*p["z"])


def mag_solution_text(p: Params) -> str:
    a, b = p["z"]
    return f"For $z = a + bi$: $\\lVert z\\rVert = \\sqrt{{a^2 + b^2}} = \\sqrt{{{num(a * a + b * b)}}} = {num(mag_solution(p))}$."


register(Exercise(
    id="cx-magnitude", chapter="complex_numbers", title="Magnitude of a complex number", skill="complex numbers",
    kind="scalar", params=mag_params, statement=mag_statement, solution=mag_solution, solution_text=mag_solution_text,
    mistakes=lambda p: [d.mistake("squared", "That is the squared magnitude a² + b²; take its square root.",
                                  p["z"][0] ** 2 + p["z"][1] ** 2)]))


# -- the product as a matrix ---------------------------------------------------------------------------

def pm_params(rng: np.random.Generator, seed: int) -> Params:
    return {"z1": [2.0, 3.0] if seed == 0 else random_complex(rng)}


def pm_statement(p: Params) -> str:
    a, b = p["z1"]
    return (f"Multiplying by $z_1 = {cplx(a, b)}$ is a linear map of the plane: "
            "$z_1 z_2 = M \\begin{bmatrix} c \\\\ d \\end{bmatrix}$ for $z_2 = c + di$. Give the $2\\times 2$ matrix $M$.")


def pm_solution(p: Params) -> Answer:
    a, b = p["z1"]
    return [[a, -b], [b, a]]


def pm_solution_text(p: Params) -> str:
    return ("With $z_1 = a + bi$: $z_1 z_2 = (ac - bd) + (ad + bc)i$, so $$ M = \\begin{bmatrix} a & -b \\\\ b & a \\end{bmatrix} = "
            f"{mat(pm_solution(p))} $$")


register(Exercise(
    id="cx-product-matrix", chapter="complex_numbers", title="The product as a matrix", skill="multiply complex numbers",
    kind="matrix", shape=(2, 2), params=pm_params, statement=pm_statement, solution=pm_solution,
    solution_text=pm_solution_text,
    mistakes=lambda p: [d.transpose(pm_solution(p), "That is the transpose, the matrix of the conjugate a - bi: "
                                                    "the real part is ac - bd, so the first row is [a, -b].")]))


# -- derive the rotated coordinates symbolically -------------------------------------------------------

def sym_params(rng: np.random.Generator, seed: int) -> Params:
    return {"part": "real" if seed == 0 else str(rng.choice(["real", "imaginary"]))}


def sym_statement(p: Params) -> str:
    return (f"Expand $e^{{i\\theta}}(x + iy)$ with Euler's formula and give its **{p['part']}** part as an expression "
            "in `x`, `y` and `theta` (e.g. `x*cos(theta)`).")


def sym_solution(p: Params) -> Answer:
    return "x*cos(theta) - y*sin(theta)" if p["part"] == "real" else "x*sin(theta) + y*cos(theta)"


def sym_solution_text(p: Params) -> str:
    part: str = p["part"]
    return ("$e^{i\\theta}(x+iy) = (\\cos\\theta + i\\sin\\theta)(x + iy) = (x\\cos\\theta - y\\sin\\theta) + "
            "i\\,(x\\sin\\theta + y\\cos\\theta)$, so the " + part + f" part is `{sym_solution(p)}`.")


def sym_mistakes(p: Params) -> list[Mistake]:
    # e^{-iθ}(x + iy) = (x cos θ + y sin θ) + i (y cos θ - x sin θ)
    wrong = "x*cos(theta) + y*sin(theta)" if p["part"] == "real" else "y*cos(theta) - x*sin(theta)"
    other = "x*sin(theta) + y*cos(theta)" if p["part"] == "real" else "x*cos(theta) - y*sin(theta)"
    return [d.mistake("conjugate", "That is the part of the conjugate rotation e^{-iθ}: mind i² = -1 and the sign of sin.", wrong),
            d.mistake("order", f"That is the {'imaginary' if p['part'] == 'real' else 'real'} part, not the {p['part']} part.", other)]


register(Exercise(
    id="cx-derive-rotation", chapter="complex_numbers", title="Derive the 2D rotation from e^{iθ}",
    skill="derive a formula symbolically", kind="symbolic", params=sym_params, statement=sym_statement,
    solution=sym_solution, solution_text=sym_solution_text, mistakes=sym_mistakes,
    extra=lambda p: {"symbols": ["x", "y", "theta"], "domain": [-2, 2]}, answer_help="an expression in x, y and theta"))
