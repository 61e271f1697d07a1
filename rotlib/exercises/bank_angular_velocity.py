"""Exercises of chapters/angular_velocity.md: the rate of a matrix, gyro rates in the world, the quaternion
rate, one exact integration step, the rotation vector of a quaternion."""
from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

import rotlib as rl

from . import diagnostics as d
from ._typing import Answer, Mistake, Params
from .bank_axis_angle import random_direction
from .registry import Exercise, register
from .text import deg, mat, num, quat, vec

GYRO = "(what a gyroscope strapped to the body measures: the angular velocity in body coordinates)"


def random_rate(rng: np.random.Generator) -> list[float]:
    w = rng.integers(-3, 4, size=3).astype(float)
    rate: list[float] = w.tolist() if w.any() else [0.0, 0.0, 1.0]
    return rate


def random_orientation(rng: np.random.Generator) -> dict[str, Any]:
    return {"axis": random_direction(rng), "angle": math.radians(int(rng.integers(1, 12)) * 15)}


def orientation_matrix(p: Params) -> NDArray[np.float64]:
    R: NDArray[np.float64] = rl.axis_angle_to_matrix(p["orientation"]["axis"], p["orientation"]["angle"])
    return R


def orientation_quat(p: Params) -> NDArray[np.float64]:
    q: NDArray[np.float64] = rl.axis_angle_to_quat(p["orientation"]["axis"], p["orientation"]["angle"])
    return q


def pure(w: ArrayLike) -> NDArray[np.float64]:
    quaternion: NDArray[np.float64] = np.r_[0.0, np.asarray(w, float)]
    return quaternion


# -- the rate of a rotation matrix ---------------------------------------------------------------

def wr_params(rng: np.random.Generator, seed: int) -> Params:
    if seed == 0:
        return {"orientation": {"axis": [0.0, 0.0, 1.0], "angle": math.radians(30)}, "omega": [1.0, 0.0, 0.0]}
    return {"orientation": random_orientation(rng), "omega": random_rate(rng)}


def wr_statement(p: Params) -> str:
    return (f"A body has the orientation $$R = {{}}^W\\mathbf R_B = {mat(orientation_matrix(p))}$$ and turns with the angular "
            f"velocity $\\boldsymbol\\omega = {vec(p['omega'])}$ rad/s, written in **world** coordinates. Give $\\dot R$.")


def wr_solution(p: Params) -> Answer:
    return rl.skew(p["omega"]) @ orientation_matrix(p)


def wr_solution_text(p: Params) -> str:
    return (f"For a world-frame rate, $\\dot R = [\\boldsymbol\\omega]_\\times R$ with $[\\boldsymbol\\omega]_\\times = "
            f"{mat(rl.skew(p['omega']))}$: $$ \\dot R = {mat(wr_solution(p))} $$")


def wr_mistakes(p: Params) -> list[Mistake]:
    R, K = orientation_matrix(p), rl.skew(p["omega"])
    return [d.mistake("frame", "You used the body-frame formula R [ω]x: with ω in world coordinates the skew matrix "
                               "goes on the left, [ω]x R.", R @ K),
            d.mistake("sign", "Your rate has the wrong sign: [ω]x u = ω × u, so [ω]x = [[0, -ωz, ωy], [ωz, 0, -ωx], "
                              "[-ωy, ωx, 0]].", -K @ R),
            d.mistake("order", "That is [ω]x alone: the rate of R is [ω]x times R.", K)]


register(Exercise(
    id="av-matrix-rate", chapter="angular_velocity", title="The rate of a rotation matrix", skill="angular velocity",
    kind="matrix", shape=(3, 3), params=wr_params, statement=wr_statement, solution=wr_solution,
    solution_text=wr_solution_text, mistakes=lambda p: d.distinct(wr_mistakes(p), wr_solution(p))))


# -- gyro rates in the world ----------------------------------------------------------------------

def bw_params(rng: np.random.Generator, seed: int) -> Params:
    if seed == 0:
        return {"orientation": {"axis": [0.0, 0.0, 1.0], "angle": math.radians(90)}, "omega": [1.0, 0.0, 0.5]}
    return {"orientation": random_orientation(rng), "omega": random_rate(rng)}


def bw_statement(p: Params) -> str:
    return (f"A body with the orientation $$R = {{}}^W\\mathbf R_B = {mat(orientation_matrix(p))}$$ has the gyroscope "
            f"reading ${{}}^B\\boldsymbol\\omega = {vec(p['omega'])}$ rad/s {GYRO}. Give the angular velocity in "
            "world coordinates.")


def bw_solution(p: Params) -> Answer:
    return orientation_matrix(p) @ np.asarray(p["omega"])


def bw_solution_text(p: Params) -> str:
    return ("An angular velocity is a vector like any other: ${}^W\\boldsymbol\\omega = {}^W\\mathbf R_B\\,"
            f"{{}}^B\\boldsymbol\\omega = {vec(bw_solution(p))}$ rad/s.")


def bw_mistakes(p: Params) -> list[Mistake]:
    return [d.mistake("frame", "You used R^T, which maps world coordinates to body coordinates: the gyro's body "
                               "rate goes to the world with W_R_B itself.", orientation_matrix(p).T @ np.asarray(p["omega"]))]


register(Exercise(
    id="av-body-to-world", chapter="angular_velocity", title="Gyro rates in the world", skill="angular velocity",
    kind="vector", shape=(3,), params=bw_params, statement=bw_statement, solution=bw_solution,
    solution_text=bw_solution_text, mistakes=lambda p: d.distinct(bw_mistakes(p), bw_solution(p)),
    answer_help="a vector [wx, wy, wz] (rad/s)"))


# -- the quaternion rate --------------------------------------------------------------------------

def qr_params(rng: np.random.Generator, seed: int) -> Params:
    if seed == 0:
        return {"orientation": {"axis": [0.0, 0.0, 1.0], "angle": math.radians(90)}, "omega": [2.0, 0.0, 0.0]}
    return {"orientation": random_orientation(rng), "omega": random_rate(rng)}


def qr_statement(p: Params) -> str:
    return (f"A body has the orientation quaternion $q = {quat(orientation_quat(p))}$ (scalar first) and the gyroscope "
            f"reading ${{}}^B\\boldsymbol\\omega = {vec(p['omega'])}$ rad/s {GYRO}. Give $\\dot q$ as "
            "$[\\dot q_0, \\dot q_1, \\dot q_2, \\dot q_3]$.")


def qr_solution(p: Params) -> Answer:
    return 0.5 * rl.quat_mul(orientation_quat(p), pure(p["omega"]))


def qr_solution_text(p: Params) -> str:
    return ("For a body-frame rate, $\\dot q = \\tfrac12\\, q \\otimes [0, {}^B\\boldsymbol\\omega]$ (the rate multiplies "
            f"on the right): $\\dot q = {quat(qr_solution(p))}$.")


def qr_mistakes(p: Params) -> list[Mistake]:
    q, w = orientation_quat(p), pure(p["omega"])
    return [d.mistake("frame", "You multiplied on the left, 1/2 [0, ω] q: that is the formula for a world-frame ω. "
                               "A gyro's body rate multiplies on the right, 1/2 q [0, ω].", 0.5 * rl.quat_mul(w, q)),
            d.half_angle(rl.quat_mul(q, w), "You forgot the factor 1/2: q turns at half the angle, so "
                                            "q' = 1/2 q [0, ω]."),
            *d.xyzw_if_distinct(qr_solution(p), up_to_sign=False)]


register(Exercise(
    id="av-quat-rate", chapter="angular_velocity", title="The quaternion rate of a gyro reading",
    skill="angular velocity", kind="quaternion", shape=(4,), params=qr_params, statement=qr_statement,
    solution=qr_solution, solution_text=qr_solution_text,
    mistakes=lambda p: d.distinct(qr_mistakes(p), qr_solution(p))))


# -- one exact integration step -------------------------------------------------------------------

def es_params(rng: np.random.Generator, seed: int) -> Params:
    if seed == 0:
        return {"orientation": {"axis": [0.0, 0.0, 1.0], "angle": math.radians(90)}, "omega": [0.0, 6.0, 0.0],
                "dt": 0.1}
    return {"orientation": random_orientation(rng), "omega": random_rate(rng), "dt": float(rng.choice([0.2, 0.25, 0.3]))}


def es_step(p: Params, half: bool = True) -> NDArray[np.float64]:
    return rl.rotvec_to_quat(np.asarray(p["omega"]) * p["dt"] * (1.0 if half else 2.0))


def es_statement(p: Params) -> str:
    return (f"A body has the orientation $q = {quat(orientation_quat(p))}$. Its gyroscope reads the constant rate "
            f"${{}}^B\\boldsymbol\\omega = {vec(p['omega'])}$ rad/s {GYRO} for $\\Delta t = {num(p['dt'])}$ s. Give the "
            "orientation quaternion at the end of the step (exactly, with the exponential map).")


def es_solution(p: Params) -> Answer:
    return rl.quat_mul(orientation_quat(p), es_step(p))


def es_solution_text(p: Params) -> str:
    v = np.asarray(p["omega"]) * p["dt"]
    return (f"The step turns by the rotation vector $\\boldsymbol\\omega\\Delta t = {vec(v)}$ (angle "
            f"${num(np.linalg.norm(v))}$ rad) about the **body** axes, so it multiplies on the right: "
            f"$q_+ = q \\otimes \\exp([0, \\boldsymbol\\omega\\Delta t/2]) = q \\otimes {quat(es_step(p))} = "
            f"{quat(es_solution(p))}$.")


def es_mistakes(p: Params) -> list[Mistake]:
    q = orientation_quat(p)
    euler = q + 0.5 * p["dt"] * rl.quat_mul(q, pure(p["omega"]))
    return [d.mistake("frame", "You applied the step on the left (a world-frame rotation): a gyro measures in the "
                               "body frame, so q+ = q exp([0, ω Δt / 2]).", rl.quat_mul(es_step(p), q)),
            d.half_angle(rl.quat_mul(q, es_step(p, half=False)), "You turned by twice the angle: the step "
                                                                  "quaternion is [cos(θ/2), sin(θ/2) n] with θ = |ω| Δt."),
            d.mistake("unnormalized", "That is one Euler step, q + Δt/2 q [0, ω]: it is not a unit quaternion and "
                                      "lags the rotation. The exponential step is exact for a constant rate.", euler)]


register(Exercise(
    id="av-exact-step", chapter="angular_velocity", title="One exact integration step", skill="integrate a rate",
    kind="rotation_quat", shape=(4,), params=es_params, statement=es_statement, solution=es_solution,
    solution_text=es_solution_text, mistakes=lambda p: d.distinct(es_mistakes(p), es_solution(p))))


# -- the rotation vector of a quaternion ----------------------------------------------------------

def lv_params(rng: np.random.Generator, seed: int) -> Params:
    if seed == 0:  # w < 0: the long way round unless q is flipped first
        return {"q": (-rl.axis_angle_to_quat([0.0, 0.0, 1.0], math.radians(60))).tolist()}
    q = rl.axis_angle_to_quat(random_direction(rng), math.radians(int(rng.integers(2, 12)) * 15))
    return {"q": (q * float(rng.choice([-1.0, 1.0]))).tolist()}


def lv_statement(p: Params) -> str:
    return (f"Give the rotation vector $\\boldsymbol\\theta = \\theta\\,\\hat{{\\mathbf n}}$ (radians, "
            f"$0 \\le \\theta \\le \\pi$) of the rotation quaternion $q = {quat(p['q'])}$.")


def lv_solution(p: Params) -> Answer:
    return rl.quat_to_rotvec(p["q"])


def lv_solution_text(p: Params) -> str:
    q = np.asarray(p["q"])
    flip = " Since $q_0 < 0$, use $-q$ (the same rotation) first." if q[0] < 0 else ""
    v = lv_solution(p)
    return (f"$\\boldsymbol\\theta = 2\\log(q)_{{\\mathrm{{vec}}}}$, i.e. $\\theta = 2\\operatorname{{atan2}}(|\\mathbf q_{{\\mathrm{{vec}}}}|, "
            f"q_0)$ and $\\hat{{\\mathbf n}} = \\mathbf q_{{\\mathrm{{vec}}}}/|\\mathbf q_{{\\mathrm{{vec}}}}|$.{flip} "
            f"$\\theta = {num(np.linalg.norm(v))}$ ($= {deg(np.linalg.norm(v))}$), so $\\boldsymbol\\theta = {vec(v)}$.")


def lv_mistakes(p: Params) -> list[Mistake]:
    q = np.asarray(p["q"])
    v = lv_solution(p)
    long_way = 2 * math.atan2(np.linalg.norm(q[1:]), q[0]) * q[1:] / np.linalg.norm(q[1:])
    return [d.half_angle(v / 2, "That is half the rotation vector (the vector part of log q): the quaternion holds "
                                "θ/2, so the rotation vector is 2 log(q)."),
            d.mistake("shortest-path", "Your angle is more than π: q0 < 0 here, so flip q to -q (the same rotation) "
                                       "before taking 2 atan2(|q_vec|, q0).", long_way),
            d.mistake("degrees", "Your rotation vector is in degrees; it needs radians.", np.degrees(v))]


register(Exercise(
    id="av-rotvec-of-quat", chapter="angular_velocity", title="The rotation vector of a quaternion",
    skill="exp and log maps", kind="vector", shape=(3,), params=lv_params, statement=lv_statement,
    solution=lv_solution, solution_text=lv_solution_text,
    mistakes=lambda p: d.distinct(lv_mistakes(p), lv_solution(p)),
    answer_help="a rotation vector [x, y, z] (radians)"))
