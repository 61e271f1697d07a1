"""Exercises of chapters/poses.md: move a point, invert a pose, chain frames, see a point from the camera,
turn a direction."""
from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

import rotlib as rl

from . import diagnostics as d
from ._typing import Answer, Mistake, Params
from .registry import Exercise, register
from .text import deg, mat, vec

AXIS_ROTATIONS = {"x": rl.rot_x, "y": rl.rot_y, "z": rl.rot_z}
# The chapter's robot: at (2, 1, 0) in the world, turned 90 degrees about z; its camera on a mast 1 m up and
# 0.5 m forward, looking along the robot's x axis (camera z = robot x, camera x = -robot y, camera y = -robot z).
ROBOT = {"axis": "z", "angle": math.pi / 2, "t": [2.0, 1.0, 0.0]}
CAMERA_AXES = [[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]
CAMERA_T = [0.5, 0.0, 1.0]


def random_pose(rng: np.random.Generator) -> dict[str, Any]:
    """A rotation about a coordinate axis by a multiple of 30 or 45 degrees, and a small integer shift."""
    step = int(rng.choice([30, 45]))
    angle = math.radians(int(rng.choice([k for k in range(1, 360 // step) if k * step != 180])) * step)
    t = rng.integers(-3, 4, size=3).astype(float)
    if not t.any():
        t[0] = 1.0
    return {"axis": str(rng.choice(list(AXIS_ROTATIONS))), "angle": angle, "t": t.tolist()}


def rotation(pose: dict[str, Any]) -> NDArray[np.float64]:
    R: NDArray[np.float64] = AXIS_ROTATIONS[pose["axis"]](pose["angle"])
    return R


def matrix(pose: dict[str, Any]) -> NDArray[np.float64]:
    return rl.pose_matrix(rotation(pose), pose["t"])


def random_point(rng: np.random.Generator) -> list[float]:
    p = rng.integers(-3, 4, size=3).astype(float)
    point: list[float] = p.tolist() if p.any() else [1.0, 0.0, 0.0]
    return point


def pose_words(pose: dict[str, Any], name: str = "{}^A\\mathbf{T}_B") -> str:
    return (f"$${name} = {mat(matrix(pose))}$$ (a rotation by ${deg(pose['angle'])}$ about the "
            f"${pose['axis']}$ axis, then the shift ${vec(pose['t'])}$)")


# -- move a point with a pose ---------------------------------------------------------------------

def tp_params(rng: np.random.Generator, seed: int) -> Params:
    if seed == 0:
        return {"pose": dict(ROBOT), "p": [1.0, 0.0, 0.0]}
    return {"pose": random_pose(rng), "p": random_point(rng)}


def tp_statement(p: Params) -> str:
    return (f"The pose of frame {{B}} in frame {{A}} is {pose_words(p['pose'])}. A point has the coordinates "
            f"${{}}^B\\mathbf p = {vec(p['p'])}$ in {{B}}. Give its coordinates ${{}}^A\\mathbf p$ in {{A}}.")


def tp_solution(p: Params) -> Answer:
    return rl.transform_points(matrix(p["pose"]), p["p"])


def tp_solution_text(p: Params) -> str:
    R, t = rotation(p["pose"]), np.asarray(p["pose"]["t"])
    return (f"${{}}^A\\mathbf p = {{}}^A\\mathbf R_B\\,{{}}^B\\mathbf p + {{}}^A\\mathbf t_B = {vec(R @ p['p'])} + {vec(t)} = "
            f"{vec(tp_solution(p))}$ (rotate first, then shift: the last column of $T$ acts on $[\\mathbf p; 1]$).")


def tp_mistakes(p: Params) -> list[Mistake]:
    R, t, x = rotation(p["pose"]), np.asarray(p["pose"]["t"]), np.asarray(p["p"])
    return [d.mistake("translation", "You rotated the point but did not add the translation: a point moves by "
                                     "R p + t (the 1 in [p; 1] picks up the last column of T).", R @ x),
            d.mistake("transpose", "You used R^T: that is the rotation of the inverse pose. A_T_B maps "
                                   "B-coordinates to A-coordinates with A_R_B itself.", R.T @ x + t),
            d.order(R @ (x + t), "You shifted first and rotated afterwards, R (p + t): the pose rotates the point, "
                                 "then adds t."),
            d.mistake("transpose", "You applied the inverse pose, R^T (p - t): that maps A-coordinates to "
                                   "B-coordinates, the other way round.", R.T @ (x - t))]


register(Exercise(
    id="po-transform-point", chapter="poses", title="Move a point with a pose", skill="transform a point",
    kind="vector", shape=(3,), params=tp_params, statement=tp_statement, solution=tp_solution,
    solution_text=tp_solution_text, mistakes=lambda p: d.distinct(tp_mistakes(p), tp_solution(p))))


# -- invert a pose --------------------------------------------------------------------------------

def inv_params(rng: np.random.Generator, seed: int) -> Params:
    return {"pose": dict(ROBOT)} if seed == 0 else {"pose": random_pose(rng)}


def inv_statement(p: Params) -> str:
    return (f"The pose of {{B}} in {{A}} is {pose_words(p['pose'])}. Give the pose ${{}}^B\\mathbf T_A$ of {{A}} in {{B}} "
            "as a 4x4 matrix.")


def inv_solution(p: Params) -> Answer:
    return rl.pose_inv(matrix(p["pose"]))


def inv_solution_text(p: Params) -> str:
    R, t = rotation(p["pose"]), np.asarray(p["pose"]["t"])
    return ("$T^{-1} = \\begin{bmatrix} R^{\\mathsf T} & -R^{\\mathsf T}\\mathbf t \\\\ \\mathbf 0^{\\mathsf T} & 1"
            f"\\end{{bmatrix}}$ with $-R^{{\\mathsf T}}\\mathbf t = {vec(-R.T @ t)}$: $$ {{}}^B\\mathbf T_A = "
            f"{mat(inv_solution(p))} $$ (not $T^{{\\mathsf T}}$: $T$ is not an orthogonal matrix).")


def inv_mistakes(p: Params) -> list[Mistake]:
    T, R, t = matrix(p["pose"]), rotation(p["pose"]), np.asarray(p["pose"]["t"])
    return [d.transpose(T, "You transposed the whole 4x4 matrix: T^-1 is not T^T (T is not orthogonal; its bottom "
                           "row must stay [0, 0, 0, 1]). Transpose only the rotation block and use -R^T t."),
            d.mistake("translation", "You negated t but did not rotate it: the new translation is -R^T t, the old "
                                     "origin seen from the new frame.", rl.pose_matrix(R.T, -t)),
            d.mistake("sign", "The translation of the inverse is -R^T t: you have its sign wrong.",
                      rl.pose_matrix(R.T, R.T @ t)),
            d.mistake("transpose", "You kept R in the rotation block: the inverse rotation is R^T.",
                      rl.pose_matrix(R, -R.T @ t))]


register(Exercise(
    id="po-inverse", chapter="poses", title="Invert a pose", skill="invert a pose", kind="matrix", shape=(4, 4),
    params=inv_params, statement=inv_statement, solution=inv_solution, solution_text=inv_solution_text,
    mistakes=lambda p: d.distinct(inv_mistakes(p), inv_solution(p)), answer_help="a 4x4 matrix, rows in brackets: [[r11, r12, r13, t1], ..., [0, 0, 0, 1]]"))


# -- chain two poses ------------------------------------------------------------------------------

def ch_params(rng: np.random.Generator, seed: int) -> Params:
    if seed == 0:
        return {"first": dict(ROBOT), "second": {"axes": CAMERA_AXES, "t": CAMERA_T}}
    second = random_pose(rng)
    return {"first": random_pose(rng), "second": {"axes": rotation(second).tolist(), "t": second["t"]}}


def ch_matrices(p: Params) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    return matrix(p["first"]), rl.pose_matrix(p["second"]["axes"], p["second"]["t"])


def ch_statement(p: Params) -> str:
    world_T_robot, robot_T_camera = ch_matrices(p)
    return ("A robot stands in the world with the pose $${}^W\\mathbf T_R = " + mat(world_T_robot) + "$$ and its camera "
            "is mounted on it with the pose $${}^R\\mathbf T_C = " + mat(robot_T_camera) + "$$ Give the pose "
            "${}^W\\mathbf T_C$ of the camera in the world.")


def ch_solution(p: Params) -> Answer:
    return rl.pose_compose(*ch_matrices(p))


def ch_solution_text(p: Params) -> str:
    first, second = ch_matrices(p)
    return ("The subscripts cancel: ${}^W\\mathbf T_C = {}^W\\mathbf T_R\\,{}^R\\mathbf T_C$, i.e. rotation "
            "$R_1 R_2$ and translation $R_1\\mathbf t_2 + \\mathbf t_1 = "
            f"{vec(first[:3, :3] @ second[:3, 3] + first[:3, 3])}$: $$ {{}}^W\\mathbf T_C = {mat(ch_solution(p))} $$")


def ch_mistakes(p: Params) -> list[Mistake]:
    first, second = ch_matrices(p)
    added = rl.pose_matrix(first[:3, :3] @ second[:3, :3], first[:3, 3] + second[:3, 3])
    return [d.order(second @ first, "You multiplied in the wrong order: the subscripts must cancel, W_T_R R_T_C "
                                    "(the camera's pose in the robot goes on the right)."),
            d.mistake("translation", "You added the two translations: the camera's offset t2 is given in the robot "
                                     "frame, so it must be rotated first, R1 t2 + t1.", added)]


register(Exercise(
    id="po-chain", chapter="poses", title="World, robot, camera", skill="compose in order", kind="matrix",
    shape=(4, 4), params=ch_params, statement=ch_statement, solution=ch_solution, solution_text=ch_solution_text,
    mistakes=lambda p: d.distinct(ch_mistakes(p), ch_solution(p)), answer_help="a 4x4 matrix, rows in brackets: [[r11, r12, r13, t1], ..., [0, 0, 0, 1]]"))


# -- a world point seen from the camera -----------------------------------------------------------

def cp_params(rng: np.random.Generator, seed: int) -> Params:
    if seed == 0:  # the chapter's camera (world_T_camera of the chain) and the landmark 1.5 m ahead of it
        return {"pose": None, "p": [2.0, 3.0, 1.0]}
    return {"pose": random_pose(rng), "p": random_point(rng)}


def cp_matrix(p: Params) -> NDArray[np.float64]:
    if p["pose"] is None:
        return rl.pose_compose(matrix(ROBOT), rl.pose_matrix(CAMERA_AXES, CAMERA_T))
    return matrix(p["pose"])


def cp_statement(p: Params) -> str:
    return (f"The camera's pose in the world is $${{}}^W\\mathbf T_C = {mat(cp_matrix(p))}$$ A landmark is at "
            f"${{}}^W\\mathbf p = {vec(p['p'])}$ in world coordinates. Give its coordinates ${{}}^C\\mathbf p$ in the "
            "camera frame.")


def cp_solution(p: Params) -> Answer:
    return rl.transform_points(rl.pose_inv(cp_matrix(p)), p["p"])


def cp_solution_text(p: Params) -> str:
    return ("${}^C\\mathbf p = {}^C\\mathbf T_W\\,{}^W\\mathbf p$ with ${}^C\\mathbf T_W = ({}^W\\mathbf T_C)^{-1}$: "
            f"${{}}^C\\mathbf p = R^{{\\mathsf T}}({{}}^W\\mathbf p - \\mathbf t) = {vec(cp_solution(p))}$.")


def cp_mistakes(p: Params) -> list[Mistake]:
    T, x = cp_matrix(p), np.asarray(p["p"])
    R, t = T[:3, :3], T[:3, 3]
    return [d.mistake("transpose", "You applied W_T_C itself, which maps camera coordinates to world coordinates. "
                                   "For the other direction use its inverse, R^T (p - t).", R @ x + t),
            d.mistake("translation", "You subtracted t after rotating, R^T p - t: subtract the camera's position "
                                     "first (it is given in world coordinates), R^T (p - t).", R.T @ x - t),
            d.mistake("sign", "You added the camera's position: the landmark relative to the camera is p - t, "
                              "then rotate with R^T.", R.T @ (x + t))]


register(Exercise(
    id="po-camera-point", chapter="poses", title="A landmark seen from the camera", skill="invert a pose",
    kind="vector", shape=(3,), params=cp_params, statement=cp_statement, solution=cp_solution,
    solution_text=cp_solution_text, mistakes=lambda p: d.distinct(cp_mistakes(p), cp_solution(p))))


# -- directions do not translate ------------------------------------------------------------------

def dir_params(rng: np.random.Generator, seed: int) -> Params:
    if seed == 0:
        return {"pose": dict(ROBOT), "d": [1.0, 0.0, 0.0]}
    return {"pose": random_pose(rng), "d": random_point(rng)}


def dir_statement(p: Params) -> str:
    return (f"The pose of {{B}} in {{A}} is {pose_words(p['pose'])}. A velocity measured in {{B}} is "
            f"${{}}^B\\mathbf v = {vec(p['d'])}$ (m/s). Give the same velocity in {{A}} coordinates.")


def dir_solution(p: Params) -> Answer:
    return rotation(p["pose"]) @ np.asarray(p["d"])


def dir_solution_text(p: Params) -> str:
    return ("A velocity is a direction, not a position: in homogeneous form $[\\mathbf v; 0]$, so the "
            "translation drops out and only the rotation acts: "
            f"${{}}^A\\mathbf v = {{}}^A\\mathbf R_B\\,{{}}^B\\mathbf v = {vec(dir_solution(p))}$.")


def dir_mistakes(p: Params) -> list[Mistake]:
    R, t, v = rotation(p["pose"]), np.asarray(p["pose"]["t"]), np.asarray(p["d"])
    return [d.mistake("translation", "You transformed the velocity like a point: directions do not translate "
                                     "(their homogeneous coordinate is 0), so do not add t.", R @ v + t),
            d.mistake("transpose", "You used R^T, the rotation of the inverse pose: A_R_B maps B-coordinates to "
                                   "A-coordinates.", R.T @ v)]


register(Exercise(
    id="po-direction", chapter="poses", title="A velocity in another frame", skill="transform a direction",
    kind="vector", shape=(3,), params=dir_params, statement=dir_statement, solution=dir_solution,
    solution_text=dir_solution_text, mistakes=lambda p: d.distinct(dir_mistakes(p), dir_solution(p))))
