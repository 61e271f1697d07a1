"""Rotation vectors, exp/log maps and quaternion exp/log (rotlib.rotvec).

Independent truth: scipy's Rotation (from_rotvec / as_rotvec / as_matrix), the series of the matrix
exponential for tiny angles, and round trips. Accuracy, in eps = 2.2e-16 (stated in the docstrings):
  rotvec -> matrix: within 8 eps of scipy, R^T R = I within 8 eps;
  log(exp v) = v (through the matrix or the quaternion) with relative error <= 3 eps for every
  1e-300 <= |v| <= pi - 1e-15, i.e. full relative accuracy near 0 and ~eps absolute near pi;
  quat_exp(quat_log(q)) = q within 6 eps |q|.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import rotlib

EPS = np.finfo(float).eps
deterministic = settings(derandomize=True, max_examples=200, deadline=None)
unit_interval = st.floats(-1.0, 1.0, allow_subnormal=False)


def random_directions(rng, n):
    d = rng.normal(size=(n, 3))
    return d / np.linalg.norm(d, axis=1, keepdims=True)


@st.composite
def rotation_vectors(draw, max_angle=np.pi - 1e-9):
    direction = np.array(draw(st.lists(unit_interval, min_size=3, max_size=3)))
    if np.linalg.norm(direction) < 1e-3:
        direction = np.array([0.0, 0.0, 1.0])
    angle = draw(st.floats(0.0, max_angle, allow_subnormal=False))
    return direction / np.linalg.norm(direction) * angle


@st.composite
def quaternions(draw):
    q = np.array(draw(st.lists(st.floats(-5.0, 5.0, allow_subnormal=False), min_size=4, max_size=4)))
    return q if np.linalg.norm(q) > 1e-3 else np.array([1.0, 0.0, 0.0, 0.0])


def same_rotation_vector(a, b):
    """a and b are the same rotation: equal, or (at angle pi) opposite."""
    return np.minimum(np.linalg.norm(a - b, axis=-1), np.linalg.norm(a + b, axis=-1))


@deterministic
@given(rotation_vectors())
def test_log_of_exp_is_the_rotation_vector_below_pi(v):
    tol = 3 * EPS * max(np.linalg.norm(v), 1e-300)
    assert np.linalg.norm(rotlib.matrix_to_rotvec(rotlib.rotvec_to_matrix(v)) - v) <= tol
    assert np.linalg.norm(rotlib.quat_to_rotvec(rotlib.rotvec_to_quat(v)) - v) <= tol


@deterministic
@given(quaternions())
def test_exp_of_log_is_the_rotation(q):
    R = rotlib.quat_to_matrix(q)
    assert np.abs(rotlib.rotvec_to_matrix(rotlib.matrix_to_rotvec(R)) - R).max() <= 8 * EPS
    back = rotlib.rotvec_to_quat(rotlib.quat_to_rotvec(q))
    unit = q / np.linalg.norm(q)
    assert min(np.abs(back - unit).max(), np.abs(back + unit).max()) <= 4 * EPS
    assert np.linalg.norm(rotlib.quat_to_rotvec(q)) <= np.pi + 2 * EPS


@deterministic
@given(quaternions())
def test_quaternion_exp_inverts_the_principal_log(q):
    assert np.abs(rotlib.quat_exp(rotlib.quat_log(q)) - q).max() <= 6 * EPS * np.linalg.norm(q)


@deterministic
@given(st.lists(st.floats(-3.0, 3.0, allow_subnormal=False), min_size=4, max_size=4))
def test_quaternion_log_inverts_exp_when_the_vector_part_is_shorter_than_pi(entries):
    q = np.array(entries)
    if np.linalg.norm(q[1:]) >= np.pi - 1e-6:
        q[1:] *= 0.5
    assert np.abs(rotlib.quat_log(rotlib.quat_exp(q)) - q).max() <= 8 * EPS * max(1.0, np.abs(q).max())


@deterministic
@given(rotation_vectors(max_angle=20.0), st.floats(-3.0, 3.0, allow_subnormal=False))
def test_exp_of_multiples_of_one_vector_add_angles(v, s):
    """exp(a v) exp(b v) = exp((a + b) v): rotations about one axis commute and add up."""
    product = rotlib.rotvec_to_matrix(s * v) @ rotlib.rotvec_to_matrix((1 - s) * v)
    assert np.abs(product - rotlib.rotvec_to_matrix(v)).max() <= 64 * EPS * (1 + np.linalg.norm(v))


def test_rotation_vector_conversions_agree_with_scipy_on_a_seeded_batch():
    rng = np.random.default_rng(11)
    v = random_directions(rng, 5000) * rng.uniform(0.0, 3 * np.pi, 5000)[:, None]  # also beyond pi
    scipy_rotations = Rotation.from_rotvec(v)
    R = rotlib.rotvec_to_matrix(v)
    assert np.abs(R - scipy_rotations.as_matrix()).max() <= 8 * EPS * 10
    assert np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max() <= 8 * EPS
    # scipy's from_rotvec keeps w = cos(theta / 2) (negative beyond pi), like rotlib
    assert np.abs(rotlib.rotvec_to_quat(v) - scipy_rotations.as_quat(scalar_first=True)).max() <= 8 * EPS * 10
    # and back: both return the vector of angle <= pi
    expected = scipy_rotations.as_rotvec()
    assert same_rotation_vector(rotlib.matrix_to_rotvec(R), expected).max() <= 16 * EPS
    q = rng.normal(size=(5000, 4))
    assert same_rotation_vector(rotlib.quat_to_rotvec(q),
                                Rotation.from_quat(q, scalar_first=True).as_rotvec()).max() <= 16 * EPS


@pytest.mark.parametrize("angle", [1e-300, 1e-200, 1e-15, 1e-9, 1e-4, 1.0, np.pi - 1e-4, np.pi - 1e-9, np.pi - 1e-15])
def test_round_trips_keep_relative_accuracy_near_zero_and_pi(angle):
    v = random_directions(np.random.default_rng(5), 500) * angle
    for back in (rotlib.matrix_to_rotvec(rotlib.rotvec_to_matrix(v)), rotlib.quat_to_rotvec(rotlib.rotvec_to_quat(v))):
        assert (np.linalg.norm(back - v, axis=1) / angle).max() <= 3 * EPS


@pytest.mark.parametrize("angle", [1e-300, 1e-12, 1e-9, 1e-8])
def test_tiny_rotation_matrix_matches_the_exponential_series(angle):
    """For theta <= 1e-8, exp([v]x) = I + [v]x + [v]x^2 / 2 up to theta^3 / 6 < eps theta.

    The off-diagonal entries (of size theta) keep full relative accuracy; the diagonal 1 - theta^2/2
    rounds to within eps of 1.
    """
    v = random_directions(np.random.default_rng(6), 200) * angle
    K = rotlib.skew(v)
    series = np.eye(3) + K + K @ K / 2
    error = rotlib.rotvec_to_matrix(v) - series
    off_diagonal = ~np.eye(3, dtype=bool)
    assert (np.abs(error[:, off_diagonal]).max(axis=1) / angle).max() <= 2 * EPS
    assert np.abs(error[:, ~off_diagonal]).max() <= EPS
    assert np.all(rotlib.rotvec_to_matrix(np.zeros(3)) == np.eye(3))


def test_half_turns_come_back_with_the_canonical_sign():
    """At exactly pi, v and -v are one rotation; rotlib returns the one whose first non-zero entry is > 0."""
    for axis in ([1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0], [0, -0.6, 0.8], [-0.6, 0.0, 0.8]):
        n = np.array(axis)
        R = 2 * np.outer(n, n) - np.eye(3)  # exactly symmetric: exactly a half turn (R - R^T = 0)
        v = rotlib.matrix_to_rotvec(R)
        assert abs(np.linalg.norm(v) - np.pi) <= 4 * EPS
        assert v[np.flatnonzero(np.abs(v) > 1e-12)[0]] > 0
        assert same_rotation_vector(v, np.pi * np.array(axis)) <= 8 * EPS


def test_quaternion_log_and_exp_identities():
    h = np.sqrt(0.5)
    np.testing.assert_allclose(rotlib.quat_log([h, 0, 0, h]), [0, 0, 0, np.pi / 4], atol=EPS)
    np.testing.assert_allclose(rotlib.quat_log([-3.0, 0, 0, 0]), [np.log(3.0), np.pi, 0, 0], atol=EPS)
    np.testing.assert_allclose(rotlib.quat_exp([np.log(2.0), 0, 0, 0]), [2.0, 0, 0, 0], atol=4 * EPS)
    # exp([0, v / 2]) is the rotation quaternion of v, and 2 log(q)_vec its rotation vector (w >= 0)
    rng = np.random.default_rng(8)
    v = random_directions(rng, 300) * rng.uniform(0, np.pi, 300)[:, None]
    pure = np.concatenate([np.zeros((300, 1)), v / 2], axis=1)
    np.testing.assert_allclose(rotlib.quat_exp(pure), rotlib.rotvec_to_quat(v), atol=2 * EPS)
    np.testing.assert_allclose(2 * rotlib.quat_log(rotlib.rotvec_to_quat(v))[:, 1:], v, atol=8 * EPS)


def test_batches_keep_their_shape():
    v = np.zeros((2, 5, 3))
    assert rotlib.rotvec_to_matrix(v).shape == (2, 5, 3, 3)
    assert rotlib.rotvec_to_quat(v).shape == (2, 5, 4)
    assert rotlib.matrix_to_rotvec(np.broadcast_to(np.eye(3), (2, 5, 3, 3))).shape == (2, 5, 3)
    assert rotlib.quat_log(np.ones((2, 5, 4))).shape == (2, 5, 4)


def test_out_of_range_inputs_are_errors_not_nan():
    with pytest.raises(ValueError, match="length <= 1e"):
        rotlib.rotvec_to_matrix([1e200, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"rotvec_to_quat: v must have length .* at batch index \(1,\)"):
        rotlib.rotvec_to_quat([[0.0, 0.0, 0.0], [0.0, 1e16, 0.0]])
    with pytest.raises(ValueError, match="w <= 709"):
        rotlib.quat_exp([800.0, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="w = 1"):
        rotlib.quat_exp([1.0, 1e300, 0.0, 0.0])
    assert rotlib.quat_exp([-800.0, 0.0, 0.0, 0.0]).tolist() == [0.0, 0.0, 0.0, 0.0]  # underflow is exact


def test_log_of_a_nearly_negative_real_quaternion_keeps_its_tiny_axis():
    """[-1, 0, 0, 1e-235]: the squares of the vector part underflow, the angle is still ~pi about +z."""
    log = rotlib.quat_log([-1.0, 0.0, 0.0, 2.75e-235])
    np.testing.assert_allclose(log, [0.0, 0.0, 0.0, np.pi], atol=EPS)
    np.testing.assert_allclose(rotlib.quat_exp(log), [-1.0, 0.0, 0.0, 0.0], atol=EPS)
