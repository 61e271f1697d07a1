"""Rigid transforms (rotlib.pose) against hand-derived values, invariants and scipy's RigidTransform.

Accuracy, in eps = 2.2e-16: pose_inv(T) @ T = I within 8 eps (1 + |t|); transform_points agrees with
R p + t within 4 eps (1 + |p| + |t|) and with scipy within the same bound.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import RigidTransform, Rotation

import rotlib

EPS = np.finfo(float).eps
deterministic = settings(derandomize=True, max_examples=150, deadline=None)
coordinates = st.floats(-100.0, 100.0, allow_subnormal=False)


@st.composite
def poses(draw):
    q = np.array(draw(st.lists(st.floats(-1.0, 1.0, allow_subnormal=False), min_size=4, max_size=4)))
    if np.linalg.norm(q) < 1e-3:
        q = np.array([1.0, 0.0, 0.0, 0.0])
    t = np.array(draw(st.lists(coordinates, min_size=3, max_size=3)))
    return rotlib.pose_matrix(rotlib.quat_to_matrix(q), t)


points = st.lists(coordinates, min_size=3, max_size=3).map(np.array)


def scale(*arrays):
    return 1.0 + sum(np.abs(a).max() for a in arrays)


@deterministic
@given(poses())
def test_inverse_times_pose_is_the_identity(T):
    bound = 8 * EPS * scale(T[:3, 3])
    assert np.abs(rotlib.pose_inv(T) @ T - np.eye(4)).max() <= bound
    assert np.abs(T @ rotlib.pose_inv(T) - np.eye(4)).max() <= bound
    np.testing.assert_array_equal(rotlib.pose_inv(T)[3], [0.0, 0.0, 0.0, 1.0])


@deterministic
@given(poses(), points)
def test_transform_points_is_rotation_then_translation(T, p):
    R, t = T[:3, :3], T[:3, 3]
    assert np.abs(rotlib.transform_points(T, p) - (R @ p + t)).max() <= 4 * EPS * scale(p, t)
    # the homogeneous product [p; 1] -> T [p; 1], and directions ([d; 0]) do not translate
    assert np.abs((T @ np.append(p, 1.0))[:3] - rotlib.transform_points(T, p)).max() <= 4 * EPS * scale(p, t)
    assert np.abs((T @ np.append(p, 0.0))[:3] - R @ p).max() <= 4 * EPS * scale(p)


@deterministic
@given(poses(), poses(), poses(), points)
def test_composition_follows_the_subscripts(A_T_B, B_T_C, C_T_D, p_D):
    A_T_D = rotlib.pose_compose(A_T_B, B_T_C, C_T_D)
    nested = rotlib.transform_points(A_T_B, rotlib.transform_points(B_T_C, rotlib.transform_points(C_T_D, p_D)))
    size = scale(p_D, A_T_B[:3, 3], B_T_C[:3, 3], C_T_D[:3, 3])
    assert np.abs(rotlib.transform_points(A_T_D, p_D) - nested).max() <= 32 * EPS * size
    grouped = rotlib.pose_compose(A_T_B, rotlib.pose_compose(B_T_C, C_T_D))
    assert np.abs(A_T_D - grouped).max() <= 32 * EPS * size
    # the block formula [[R1 R2, R1 t2 + t1], [0, 1]]
    R1, t1, R2, t2 = A_T_B[:3, :3], A_T_B[:3, 3], B_T_C[:3, :3], B_T_C[:3, 3]
    A_T_C = rotlib.pose_compose(A_T_B, B_T_C)
    assert np.abs(A_T_C[:3, :3] - R1 @ R2).max() <= 8 * EPS
    assert np.abs(A_T_C[:3, 3] - (R1 @ t2 + t1)).max() <= 8 * EPS * size


def test_inverse_by_hand_and_it_is_not_the_transpose():
    """T = [Rz(90 deg), (1, 2, 3)]: T^-1 = [Rz(-90 deg), -Rz(-90 deg) (1, 2, 3)] = [..., (-2, 1, -3)]."""
    T = rotlib.pose_matrix(rotlib.rot_z(np.pi / 2), [1.0, 2.0, 3.0])
    expected = np.array([[0.0, 1, 0, -2], [-1, 0, 0, 1], [0, 0, 1, -3], [0, 0, 0, 1]])
    np.testing.assert_allclose(rotlib.pose_inv(T), expected, atol=EPS)
    assert np.abs(T.T @ T - np.eye(4)).max() > 1  # T is not orthogonal: T^T is no inverse
    with pytest.raises(ValueError, match="bottom row"):
        rotlib.pose_inv(T.T)  # a student's T^T has the translation in the bottom row


def test_world_robot_camera_chain():
    """world_T_robot: robot at (2, 1, 0) turned 90 deg about z; robot_T_camera: camera 0.5 up, looking
    along the robot's x axis (camera z = robot x). A point 3 m in front of the camera is at (2, 4, 0.5)."""
    world_T_robot = rotlib.pose_matrix(rotlib.rot_z(np.pi / 2), [2.0, 1.0, 0.0])
    camera_axes = np.array([[0.0, 0, 1], [-1, 0, 0], [0, -1, 0]])  # columns: camera x, y, z in robot
    robot_T_camera = rotlib.pose_matrix(camera_axes, [0.0, 0.0, 0.5])
    world_T_camera = rotlib.pose_compose(world_T_robot, robot_T_camera)
    np.testing.assert_allclose(rotlib.transform_points(world_T_camera, [0.0, 0.0, 3.0]), [2.0, 4.0, 0.5], atol=4 * EPS)
    camera_T_world = rotlib.pose_inv(world_T_camera)
    np.testing.assert_allclose(rotlib.transform_points(camera_T_world, [2.0, 4.0, 0.5]), [0.0, 0.0, 3.0], atol=8 * EPS)


def test_agrees_with_scipy_rigid_transform_on_a_seeded_batch():
    rng = np.random.default_rng(3)
    n = 2000
    R = Rotation.random(n, rng=rng)
    t = rng.normal(scale=10.0, size=(n, 3))
    p = rng.normal(scale=10.0, size=(n, 3))
    scipy_T = RigidTransform.from_components(t, R)
    T = rotlib.pose_matrix(R.as_matrix(), t)
    bound = 64 * EPS * 10
    assert np.abs(T - scipy_T.as_matrix()).max() <= bound
    assert np.abs(rotlib.pose_inv(T) - scipy_T.inv().as_matrix()).max() <= bound
    other = RigidTransform.from_components(rng.normal(size=(n, 3)), Rotation.random(n, rng=rng))
    assert np.abs(rotlib.pose_compose(T, other.as_matrix()) - (scipy_T * other).as_matrix()).max() <= bound
    assert np.abs(rotlib.transform_points(T, p) - scipy_T.apply(p)).max() <= bound


def test_batches_broadcast():
    T = rotlib.pose_matrix(rotlib.rot_z(np.linspace(0, 1, 5)), [1.0, 0.0, 0.0])
    assert T.shape == (5, 4, 4)
    assert rotlib.transform_points(T, np.zeros((2, 1, 3))).shape == (2, 5, 3)
    assert rotlib.pose_compose(T, np.eye(4), T[:, None]).shape == (5, 5, 4, 4)
    assert rotlib.pose_compose(T).shape == (5, 4, 4)


def test_pose_compose_needs_an_argument_and_names_the_bad_one():
    with pytest.raises(TypeError, match="at least one"):
        rotlib.pose_compose()
    with pytest.raises(ValueError, match=r"pose_compose: T3\[:3, :3\]"):
        rotlib.pose_compose(np.eye(4), np.eye(4), np.diag([1.0, 2.0, 1.0, 1.0]))
    with pytest.raises(ValueError, match=r"batch index \(1,\)"):
        rotlib.transform_points(np.stack([np.eye(4), np.eye(4) + np.eye(4, k=-3) * 1e-3]), [0.0, 0.0, 0.0])
    # a rotation block typed to 9 digits is accepted (tolerance 1e-6)
    T = np.round(rotlib.pose_matrix(rotlib.rot_x(0.3), [1.0, 2.0, 3.0]), 9)
    assert np.abs(rotlib.pose_inv(T) @ T - np.eye(4)).max() < 1e-8
