"""The exercises of the poses and angular-velocity chapters against independent truth (scipy, finite
differences), and the usual slips each gets its diagnosis: T^-1 typed as T^T, the order of a chain, a
direction moved like a point, body and world frames swapped in a rate, the Euler step for the exact one."""
import numpy as np
import pytest
from scipy.spatial.transform import RigidTransform, Rotation

import rotlib.exercises as ex

SEEDS = range(5)


def rigid(T):
    return RigidTransform.from_matrix(np.asarray(T, float))


def scalar_first(rotation):
    return rotation.as_quat(scalar_first=True)


@pytest.mark.parametrize("seed", SEEDS)
def test_inverse_pose_and_the_transposed_slip(seed):
    T = _pose_matrix("po-inverse", seed)
    assert ex.check("po-inverse", np.linalg.inv(T).round(3).tolist(), seed).correct
    assert ex.check("po-inverse", rigid(T).inv().as_matrix().tolist(), seed).correct
    slip = ex.check("po-inverse", T.T.round(3).tolist(), seed)
    assert not slip.correct and slip.hint == "transpose" and "not T^T" in slip.feedback


def _pose_matrix(exercise_id, seed):
    """The statement's 4x4 matrix, rebuilt from the statement's numbers with scipy."""
    pose = ex.params(exercise_id, seed)["pose"]
    rotation = Rotation.from_euler(pose["axis"], pose["angle"])
    return RigidTransform.from_components(pose["t"], rotation).as_matrix()


@pytest.mark.parametrize("seed", SEEDS)
def test_point_and_direction_with_scipy(seed):
    T = _pose_matrix("po-transform-point", seed)
    p = ex.params("po-transform-point", seed)["p"]
    assert ex.check("po-transform-point", rigid(T).apply(p).round(3).tolist(), seed).correct
    T = _pose_matrix("po-direction", seed)
    v = ex.params("po-direction", seed)["d"]
    assert ex.check("po-direction", rigid(T).rotation.apply(v).round(3).tolist(), seed).correct
    as_point = ex.check("po-direction", rigid(T).apply(v).round(3).tolist(), seed)
    assert not as_point.correct and as_point.hint == "translation"


@pytest.mark.parametrize("seed", SEEDS)
def test_chain_and_camera_point_with_scipy(seed):
    p = ex.params("po-chain", seed)
    first = RigidTransform.from_components(p["first"]["t"], Rotation.from_euler(p["first"]["axis"], p["first"]["angle"]))
    second = RigidTransform.from_components(p["second"]["t"], Rotation.from_matrix(p["second"]["axes"]))
    assert ex.check("po-chain", (first * second).as_matrix().round(3).tolist(), seed).correct
    reversed_order = ex.check("po-chain", (second * first).as_matrix().round(3).tolist(), seed)
    assert not reversed_order.correct and reversed_order.hint == "order"
    spec = ex.web_spec("po-camera-point", seed)
    # variant 0 is the camera of the chain's variant 0 (the chapter's robot); the others have their own pose
    world_T_camera = first * second if seed == 0 else rigid(_pose_matrix("po-camera-point", seed))
    landmark = ex.params("po-camera-point", seed)["p"]
    assert ex.check("po-camera-point", world_T_camera.inv().apply(landmark).round(3).tolist(), seed).correct
    wrong_way = ex.check("po-camera-point", world_T_camera.apply(landmark).round(3).tolist(), seed)
    assert not wrong_way.correct and wrong_way.hint in {m["hint"] for m in spec["mistakes"]}


def orientation(exercise_id, seed):
    o = ex.params(exercise_id, seed)["orientation"]
    return Rotation.from_rotvec(np.asarray(o["axis"]) / np.linalg.norm(o["axis"]) * o["angle"])


@pytest.mark.parametrize("seed", SEEDS)
def test_rates_by_finite_differences(seed):
    h = 1e-6
    # world-frame rate: R(t) = exp(t [w]x) R
    R, w = orientation("av-matrix-rate", seed), np.asarray(ex.params("av-matrix-rate", seed)["omega"])
    R_dot = ((Rotation.from_rotvec(w * h) * R).as_matrix() - (Rotation.from_rotvec(-w * h) * R).as_matrix()) / (2 * h)
    assert ex.check("av-matrix-rate", R_dot.round(3).tolist(), seed).correct
    body_formula = ((R * Rotation.from_rotvec(w * h)).as_matrix() - (R * Rotation.from_rotvec(-w * h)).as_matrix()) / (2 * h)
    if not np.allclose(body_formula, R_dot, atol=1e-2):
        swapped = ex.check("av-matrix-rate", body_formula.round(3).tolist(), seed)
        assert not swapped.correct and swapped.hint == "frame"
    # body-frame quaternion rate: q(t) = q exp(t w / 2)
    q, w = orientation("av-quat-rate", seed), np.asarray(ex.params("av-quat-rate", seed)["omega"])
    q_dot = (scalar_first(q * Rotation.from_rotvec(w * h)) - scalar_first(q * Rotation.from_rotvec(-w * h))) / (2 * h)
    assert ex.check("av-quat-rate", q_dot.round(4).tolist(), seed).correct
    world_formula = (scalar_first(Rotation.from_rotvec(w * h) * q) - scalar_first(Rotation.from_rotvec(-w * h) * q)) / (2 * h)
    if not np.allclose(world_formula, q_dot, atol=1e-2):
        swapped = ex.check("av-quat-rate", world_formula.round(4).tolist(), seed)
        assert not swapped.correct and swapped.hint == "frame"


@pytest.mark.parametrize("seed", SEEDS)
def test_body_rate_in_the_world_and_the_exact_step_with_scipy(seed):
    R, w = orientation("av-body-to-world", seed), ex.params("av-body-to-world", seed)["omega"]
    assert ex.check("av-body-to-world", R.apply(w).round(3).tolist(), seed).correct
    p = ex.params("av-exact-step", seed)
    q, step = orientation("av-exact-step", seed), Rotation.from_rotvec(np.asarray(p["omega"]) * p["dt"])
    assert ex.check("av-exact-step", scalar_first(q * step).round(3).tolist(), seed).correct
    world = ex.check("av-exact-step", scalar_first(step * q).round(3).tolist(), seed)
    assert not world.correct and world.hint == "frame"
    q0 = scalar_first(q)
    euler = q0 + 0.5 * p["dt"] * _hamilton(q0, np.r_[0.0, p["omega"]])
    euler_result = ex.check("av-exact-step", euler.round(3).tolist(), seed)
    assert not euler_result.correct and euler_result.hint == "unnormalized"


def _hamilton(p, q):
    p0, pv, q0, qv = p[0], np.asarray(p[1:]), q[0], np.asarray(q[1:])
    return np.r_[p0 * q0 - pv @ qv, p0 * qv + q0 * pv + np.cross(pv, qv)]


@pytest.mark.parametrize("seed", SEEDS)
def test_rotation_vector_of_a_quaternion_with_scipy(seed):
    q = ex.params("av-rotvec-of-quat", seed)["q"]
    expected = Rotation.from_quat(q, scalar_first=True).as_rotvec()
    assert ex.check("av-rotvec-of-quat", expected.round(3).tolist(), seed).correct
    half = ex.check("av-rotvec-of-quat", (expected / 2).round(3).tolist(), seed)
    assert not half.correct and half.hint == "half-angle"
