"""integrate_angular_velocity against closed-form motions, the world/body relation, and scipy.

Truth that does not come from rotlib: a constant rate w about a fixed axis turns by |w| t, so
q(t) = [cos(|w| t / 2), sin(|w| t / 2) w / |w|] q0 (world) or q0 [...] (body), written with numpy's cos/sin;
scipy's Rotation composed step by step; and the first-order convergence of Euler's method.
Accuracy (eps = 2.2e-16): the exponential step reproduces a constant rate within 4 eps per step.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import rotlib

EPS = np.finfo(float).eps
deterministic = settings(derandomize=True, max_examples=60, deadline=None)
rates = st.lists(st.floats(-5.0, 5.0, allow_subnormal=False), min_size=3, max_size=3).map(np.array)


@st.composite
def unit_quaternions(draw):
    q = np.array(draw(st.lists(st.floats(-1.0, 1.0, allow_subnormal=False), min_size=4, max_size=4)))
    return q / np.linalg.norm(q) if np.linalg.norm(q) > 1e-3 else np.array([1.0, 0.0, 0.0, 0.0])


def hamilton(p, q):
    """Hamilton product written out (the textbook formula), independent of rotlib."""
    p0, pv, q0, qv = p[..., 0], p[..., 1:], q[..., 0], q[..., 1:]
    return np.concatenate([(p0 * q0 - np.sum(pv * qv, axis=-1))[..., None],
                           p0[..., None] * qv + q0[..., None] * pv + np.cross(pv, qv)], axis=-1)


def constant_rate_truth(q0, w, times, frame):
    speed = np.linalg.norm(w)
    axis = w / speed if speed > 0 else np.array([1.0, 0.0, 0.0])
    turn = np.concatenate([np.cos(speed * times / 2)[:, None], np.sin(speed * times / 2)[:, None] * axis], axis=1)
    return hamilton(turn, q0) if frame == "world" else hamilton(q0, turn)


def same_up_to_sign(p, q):
    return np.minimum(np.abs(p - q).max(axis=-1), np.abs(p + q).max(axis=-1))


@deterministic
@given(unit_quaternions(), rates, st.sampled_from(["world", "body"]), st.sampled_from([0.001, 0.01, 0.1]))
def test_exact_step_reproduces_a_constant_rate(q0, w, frame, dt):
    n = 50
    q = rotlib.integrate_angular_velocity(q0, np.tile(w, (n, 1)), dt, frame=frame)
    truth = constant_rate_truth(q0, w, dt * np.arange(n + 1), frame)
    assert same_up_to_sign(q, truth).max() <= 4 * EPS * n * (1 + np.linalg.norm(w) * dt)
    # and as matrices
    R = rotlib.integrate_angular_velocity(rotlib.quat_to_matrix(q0), np.tile(w, (n, 1)), dt, frame=frame)
    assert np.abs(R - rotlib.quat_to_matrix(truth)).max() <= 8 * EPS * n * (1 + np.linalg.norm(w) * dt)


@deterministic
@given(unit_quaternions(), st.lists(rates, min_size=20, max_size=20), st.sampled_from(["exp", "euler"]))
def test_body_rates_are_world_rates_seen_from_the_body(q0, body_rates, method):
    """w_world = R(q_k) w_body at the start of each step gives the same trajectory (q [0, w_B] = [0, w_W] q)."""
    body_rates = np.array(body_rates)
    dt = 0.02
    q_body = rotlib.integrate_angular_velocity(q0, body_rates, dt, frame="body", method=method)
    world_rates = rotlib.quat_rotate(q_body[:-1], body_rates)
    q_world = rotlib.integrate_angular_velocity(q0, world_rates, dt, frame="world", method=method)
    assert np.abs(q_world - q_body).max() <= 1e-13
    # swapping the frame is a real mistake: a different trajectory (unless the rates happen to commute)
    swapped = rotlib.integrate_angular_velocity(q0, body_rates, dt, frame="world", method=method)
    spread = np.linalg.norm(np.diff(body_rates, axis=0), axis=1).max()
    if spread > 1.0 and np.abs(q0[1:]).max() > 0.1:
        assert np.abs(swapped - q_body).max() > 1e-6


def test_agrees_with_scipy_composed_step_by_step():
    rng = np.random.default_rng(21)
    omega = rng.normal(scale=2.0, size=(200, 3))
    dt = rng.uniform(0.001, 0.02, 200)
    q0 = rotlib.quat_normalize(rng.normal(size=4))
    world = Rotation.from_quat(q0, scalar_first=True)
    body = world
    for w, h in zip(omega, dt):
        world = Rotation.from_rotvec(w * h) * world
        body = body * Rotation.from_rotvec(w * h)
    for frame, expected in (("world", world), ("body", body)):
        q = rotlib.integrate_angular_velocity(q0, omega, dt, frame=frame)
        assert same_up_to_sign(q[-1], expected.as_quat(scalar_first=True)) <= 1e-13


def test_euler_steps_leave_the_sphere_and_converge():
    """For a constant rate the Euler step (1 + dt/2 [0, w]) is a scaled rotation by 2 atan(|w| dt / 2): its
    norm grows by a factor sqrt(1 + |w|^2 dt^2 / 4) per step (first order in dt over a fixed time), its
    direction lags by O(dt^3) per step (second order over a fixed time)."""
    w = np.array([0.3, -1.2, 2.0])
    q0 = np.array([1.0, 0.0, 0.0, 0.0])
    errors = []
    for n in (100, 200, 400):
        dt = 1.0 / n
        q = rotlib.integrate_angular_velocity(q0, np.tile(w, (n, 1)), dt, frame="body", method="euler")
        norm_growth = np.linalg.norm(q[-1]) - 1
        # each step multiplies |q| by sqrt(1 + |w|^2 dt^2 / 4) exactly
        assert abs(norm_growth - ((1 + np.dot(w, w) * dt * dt / 4) ** (n / 2) - 1)) < 1e-12
        truth = constant_rate_truth(q0, w, np.array([1.0]), "body")[0]
        errors.append(rotlib.quat_distance(q[-1], truth))
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all(np.abs(ratios - 4.0) < 0.1), ratios  # halving dt quarters the orientation error


def test_renormalization_keeps_quaternions_unit_and_matrices_rotations():
    rng = np.random.default_rng(4)
    omega = rng.normal(scale=3.0, size=(500, 3))
    q = rotlib.integrate_angular_velocity([1.0, 0, 0, 0], omega, 0.01, method="euler", renormalize=True)
    assert np.abs(np.linalg.norm(q, axis=-1) - 1).max() <= 4 * EPS
    R = rotlib.integrate_angular_velocity(np.eye(3), omega, 0.01, method="euler", renormalize=True)
    assert np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max() <= 8 * EPS
    assert np.abs(np.linalg.det(R) - 1).max() <= 8 * EPS
    drifting = rotlib.integrate_angular_velocity(np.eye(3), omega, 0.01, method="euler")
    assert np.abs(np.swapaxes(drifting, -1, -2) @ drifting - np.eye(3))[-1].max() > 1e-2
    exact = rotlib.integrate_angular_velocity(np.eye(3), omega, 0.01)
    # the exact step leaves SO(3) by rounding only: well below eps per step
    assert np.abs(np.swapaxes(exact, -1, -2) @ exact - np.eye(3)).max() <= len(omega) * EPS


def test_matrix_and_quaternion_integration_agree():
    rng = np.random.default_rng(9)
    omega = rng.normal(size=(100, 3))
    q0 = rotlib.quat_normalize(rng.normal(size=4))
    for frame in ("world", "body"):
        q = rotlib.integrate_angular_velocity(q0, omega, 0.05, frame=frame)
        R = rotlib.integrate_angular_velocity(rotlib.quat_to_matrix(q0), omega, 0.05, frame=frame)
        assert np.abs(rotlib.quat_to_matrix(q) - R).max() <= 1e-13


def test_batches_of_bodies_and_per_step_dt():
    rng = np.random.default_rng(10)
    q0 = rotlib.quat_normalize(rng.normal(size=(6, 4)))
    omega = rng.normal(size=(6, 30, 3))
    dt = rng.uniform(0.01, 0.02, 30)
    q = rotlib.integrate_angular_velocity(q0, omega, dt)
    assert q.shape == (6, 31, 4)
    for i in range(6):
        np.testing.assert_allclose(q[i], rotlib.integrate_angular_velocity(q0[i], omega[i], dt), atol=1e-15)
    shared = rotlib.integrate_angular_velocity(q0, omega[0], 0.01)  # one rate signal, six starts
    assert shared.shape == (6, 31, 4)
    np.testing.assert_allclose(shared[2], rotlib.integrate_angular_velocity(q0[2], omega[0], 0.01), atol=1e-15)
    # q0 is normalized first
    np.testing.assert_allclose(rotlib.integrate_angular_velocity([2.0, 0, 0, 0], omega[0], 0.01),
                               rotlib.integrate_angular_velocity([1.0, 0, 0, 0], omega[0], 0.01), atol=1e-15)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"frame": "inertial"}, "frame must be 'world' or 'body'; got 'inertial'"),
        ({"frame": None}, "frame must be 'world' or 'body'; got None"),
        ({"method": "rk4"}, "method must be 'exp' or 'euler'; got 'rk4'"),
        ({"renormalize": "yes"}, "renormalize must be True or False; got 'yes'"),
    ],
)
def test_options_are_checked(kwargs, message):
    with pytest.raises((ValueError, TypeError), match=message.replace("(", r"\(")):
        rotlib.integrate_angular_velocity([1.0, 0, 0, 0], [[0.0, 0.0, 1.0]], 0.1, **kwargs)
