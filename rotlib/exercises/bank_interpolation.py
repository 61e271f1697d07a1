"""Exercises of chapters/interpolation.md: slerp, the angle between orientations, derive slerp's scalar part."""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

import rotlib as rl

from . import diagnostics as d
from ._typing import Answer, Mistake, Params
from .bank_axis_angle import random_direction
from .registry import Exercise, register
from .text import deg, num, quat


def pair(rng: np.random.Generator, seed: int) -> Params:
    if seed == 0:
        return {"q0": [1.0, 0.0, 0.0, 0.0], "q1": rl.axis_angle_to_quat([0, 0, 1], math.radians(120)).tolist(), "t": 0.25}
    while True:  # orientations far enough apart that slerp, lerp and the long way differ visibly
        q0 = rl.axis_angle_to_quat(random_direction(rng), math.radians(int(rng.integers(1, 20)) * 5))
        q1 = rl.axis_angle_to_quat(random_direction(rng), math.radians(int(rng.integers(10, 34)) * 5))
        if rl.quat_distance(q0, q1) > math.radians(60):
            break
    if rng.random() < 0.5:
        q1 = -q1  # the same orientation from the other hemisphere: the shortest path must flip it
    return {"q0": q0.tolist(), "q1": q1.tolist(), "t": float(rng.choice([0.2, 0.25, 0.3, 0.7, 0.75, 0.8]))}


def naive_slerp(q0: ArrayLike, q1: ArrayLike, t: float) -> NDArray[np.float64]:
    """The slerp formula without the shortest-path sign flip."""
    q0, q1 = np.asarray(q0), np.asarray(q1)
    omega = math.acos(max(-1.0, min(1.0, float(q0 @ q1))))
    return (math.sin((1 - t) * omega) * q0 + math.sin(t * omega) * q1) / math.sin(omega)


# -- slerp ------------------------------------------------------------------------------------------------

def sl_statement(p: Params) -> str:
    return (f"Interpolate between the orientations $q_0 = {quat(p['q0'])}$ and $q_1 = {quat(p['q1'])}$ with slerp "
            f"along the shortest path. Give $\\operatorname{{slerp}}(q_0, q_1, t)$ for $t = {num(p['t'])}$.")


def sl_solution(p: Params) -> Answer:
    return rl.slerp(p["q0"], p["q1"], p["t"])


def sl_solution_text(p: Params) -> str:
    dot = float(np.dot(p["q0"], p["q1"]))
    flip = (" It is negative, so replace $q_1$ by $-q_1$ (the same orientation) to take the short way."
            if dot < 0 else "")
    omega = math.acos(min(1.0, abs(dot)))
    return (f"$\\cos\\Omega = q_0\\cdot q_1 = {num(dot)}$.{flip} With $\\Omega = {num(omega)}$: "
            "$\\operatorname{slerp} = \\frac{\\sin((1-t)\\Omega)}{\\sin\\Omega} q_0 + \\frac{\\sin(t\\Omega)}{\\sin\\Omega} q_1 = "
            f"{quat(sl_solution(p))}$.")


def sl_mistakes(p: Params) -> list[Mistake]:
    q0, q1, t = np.asarray(p["q0"]), np.asarray(p["q1"]), p["t"]
    far = q1 if q0 @ q1 < 0 else -q1
    why = ("here q0·q1 < 0, so use -q1 (the same orientation)" if q0 @ q1 < 0
           else "here q0·q1 > 0 already, so interpolate to q1 itself, not -q1")
    return [d.mistake("shortest-path", f"You took the long way round: {why}, so that slerp turns by less than 180°.",
                      naive_slerp(q0, far, t)),
            d.order(rl.slerp(p["q0"], p["q1"], 1 - t), "You swapped t and 1 - t: at t = 0 slerp gives q0."),
            d.mistake("unnormalized", "You interpolated linearly, (1 - t) q0 + t q1: that is not on the unit sphere.",
                      (1 - t) * q0 + t * (q1 if q0 @ q1 >= 0 else -q1)),
            *d.xyzw_if_distinct(sl_solution(p), up_to_sign=True)]


register(Exercise(
    id="in-slerp", chapter="interpolation", title="Slerp between two orientations", skill="slerp",
    kind="rotation_quat", shape=(4,), params=pair, statement=sl_statement, solution=sl_solution,
    solution_text=sl_solution_text, mistakes=sl_mistakes))


# -- the angle between two orientations ---------------------------------------------------------------

def an_statement(p: Params) -> str:
    return (f"By how much (in radians) must one turn to get from orientation $q_0 = {quat(p['q0'])}$ to "
            f"$q_1 = {quat(p['q1'])}$ along the shortest path? (This is the total angle slerp sweeps.)")


def an_solution(p: Params) -> Answer:
    return float(rl.quat_distance(p["q0"], p["q1"]))


def an_solution_text(p: Params) -> str:
    dot = float(np.dot(p["q0"], p["q1"]))
    return (f"The relative rotation is $q_0^* q_1$, whose scalar part is $q_0\\cdot q_1 = {num(dot)}$. Its angle is "
            f"$2\\arccos|q_0\\cdot q_1| = {num(an_solution(p))}$ ($= {deg(an_solution(p))}$).")


def an_mistakes(p: Params) -> list[Mistake]:
    dot = float(np.dot(p["q0"], p["q1"]))
    mistakes = [d.half_angle(math.acos(min(1.0, abs(dot))), "That is half the angle: a quaternion holds θ/2, so the "
                                                          "angle between orientations is 2 arccos|q0·q1|.")]
    if dot < 0:
        mistakes.append(d.mistake("shortest-path", "That is the long way round (more than 180°): use |q0·q1|, since -q1 "
                                                   "is the same orientation.", 2 * math.acos(max(-1.0, dot))))
    return mistakes


register(Exercise(
    id="in-angle-between", chapter="interpolation", title="How far apart are two orientations?", skill="slerp",
    kind="angle", params=pair, statement=an_statement, solution=an_solution, solution_text=an_solution_text,
    mistakes=an_mistakes))


# -- derive the scalar part of slerp from the identity ---------------------------------------------

def sy_params(rng: np.random.Generator, seed: int) -> Params:
    return {"axis": [0.0, 0.0, 1.0] if seed == 0 else random_direction(rng)}


def sy_statement(p: Params) -> str:
    return ("Let $q_0 = 1$ and $q_1 = [\\cos(\\varphi/2), \\sin(\\varphi/2)\\,\\hat n]$, a rotation by $\\varphi$ about a unit "
            "axis $\\hat n$. Simplify the **scalar part** of $\\operatorname{slerp}(q_0, q_1, t)$ as an expression in `t` and "
            "`phi` ($0 < \\varphi < \\pi$).")


def sy_solution(p: Params) -> Answer:
    return "cos(t*phi/2)"


def sy_solution_text(p: Params) -> str:
    return ("Here $\\Omega = \\varphi/2$, and the scalar part is "
            "$\\frac{\\sin((1-t)\\Omega) + \\sin(t\\Omega)\\cos\\Omega}{\\sin\\Omega} = \\cos(t\\Omega) = \\cos(t\\varphi/2)$: "
            "slerp rotates by $t\\varphi$ at constant speed.")


register(Exercise(
    id="in-derive-slerp", chapter="interpolation", title="Derive slerp's scalar part", skill="derive a formula symbolically",
    kind="symbolic", params=sy_params, statement=sy_statement, solution=sy_solution, solution_text=sy_solution_text,
    randomized=False, extra=lambda p: {"symbols": ["t", "phi"], "domain": [0.1, 1.0]},
    answer_help="an expression in t and phi",
    mistakes=lambda p: [d.half_angle("cos(t*phi)", "That rotates by 2tφ: the quaternion's angle is half the rotation "
                                                   "angle, Ω = φ/2."),
                        d.order("cos((1-t)*phi/2)", "You swapped t and 1 - t: at t = 0 slerp gives q0 = 1.")]))


# -- Euler-angle interpolation is not slerp ------------------------------------------------------------

def ev_params(rng: np.random.Generator, seed: int) -> Params:
    if seed == 0:
        return {"angles": [math.radians(90), math.radians(60), math.radians(90)]}
    while True:  # a total turn below 150 degrees, so that "halfway" along the short way is clear
        angles = [math.radians(int(rng.integers(3, 10)) * 10 * int(rng.choice([-1, 1]))) for _ in range(3)]
        if rl.rotation_angle(rl.euler_to_matrix(angles, "ZYX")) < math.radians(150):
            return {"angles": angles}


def ev_midpoints(p: Params) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    halfway_euler = rl.euler_to_matrix(np.asarray(p["angles"]) / 2, "ZYX")
    target = rl.euler_to_matrix(p["angles"], "ZYX")
    halfway_slerp = rl.quat_to_matrix(rl.slerp([1.0, 0.0, 0.0, 0.0], rl.matrix_to_quat(target), 0.5))
    return halfway_euler, halfway_slerp


def ev_statement(p: Params) -> str:
    a, b, c = p["angles"]
    return ("A body turns from the identity to the Z-Y-X Euler angles "
            f"$(\\alpha, \\beta, \\gamma) = ({deg(a)}, {deg(b)}, {deg(c)})$ (intrinsic: "
            "$R = R_z(\\alpha) R_y(\\beta) R_x(\\gamma)$). Halfway, Euler-angle interpolation gives "
            "the angles $(\\alpha/2, \\beta/2, \\gamma/2)$, slerp gives $\\operatorname{slerp}(1, q, 1/2)$ with $q$ the "
            "quaternion of $R$. By what angle "
            "(radians) do the two halfway orientations differ?")


def ev_solution(p: Params) -> Answer:
    return float(rl.geodesic_distance(*ev_midpoints(p)))


def ev_solution_text(p: Params) -> str:
    return ("Build both halfway matrices (rotlib: `euler_to_matrix(angles / 2, \"ZYX\")` and "
            "`quat_to_matrix(slerp([1, 0, 0, 0], matrix_to_quat(R), 0.5))`) and take the angle of $R_1^{\\mathsf T} R_2$: "
            f"${num(ev_solution(p))}$ rad ($= {deg(ev_solution(p))}$). The Euler path is not the shortest one.")


register(Exercise(
    id="in-euler-vs-slerp", chapter="interpolation", title="Euler-angle interpolation versus slerp", skill="slerp",
    kind="angle", params=ev_params, statement=ev_statement, solution=ev_solution, solution_text=ev_solution_text))
