"""Averaging, fitting and sampling rotations (rotlib.fitting, rotlib.sampling, rotlib.spline):
hypothesis properties, agreement with scipy on seeded batches, a statistical test of uniformity, the
accuracy near 0 and pi in units of eps, and bad input."""

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy import stats
from scipy.spatial.transform import Rotation

import rotlib
from rotlib.spline import squad_controls

EPS = np.finfo(float).eps
deterministic = settings(derandomize=True, max_examples=60, deadline=None)
seeds = st.integers(0, 2**32 - 1)


def rotations_near(rng, n, spread):
    """n unit quaternions within ``spread`` radians (rotation angle) of a random centre."""
    centre = rotlib.random_rotations(1, rng)[0]
    axes = rng.normal(size=(n, 3))
    offsets = rotlib.axis_angle_to_quat(axes, rng.uniform(0, spread, n))
    return rotlib.quat_mul(centre, offsets)


def svd_nearest(M):
    """The textbook formula U diag(1, 1, det(U V^T)) V^T, computed independently of rotlib."""
    U, _, Vt = np.linalg.svd(M)
    D = np.ones(M.shape[:-1])
    D[..., 2] = np.linalg.det(U @ Vt)
    return (U * D[..., None, :]) @ Vt


def assert_in_so3(R, tol=16 * EPS):
    assert np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max() <= tol
    assert np.abs(np.linalg.det(R) - 1.0).max() <= tol


# -- nearest_rotation ---------------------------------------------------------------------------------

@deterministic
@given(seeds, st.floats(1e-3, 10.0))
def test_nearest_rotation_is_in_so3_for_any_matrix_and_agrees_with_the_svd(seed, scale):
    rng = np.random.default_rng(seed)
    M = scale * rng.normal(size=(64, 3, 3))
    R = rotlib.nearest_rotation(M)
    assert_in_so3(R)
    assert np.any(np.linalg.det(M) < 0)  # the det = -1 case is in every batch of 64
    gaps = np.linalg.svd(M, compute_uv=False)
    generic = np.min(np.abs(np.diff(gaps, axis=-1)), axis=-1) > 1e-3 * scale  # a unique nearest rotation
    assert np.allclose(R[generic], svd_nearest(M[generic]), atol=1e-9)


@deterministic
@given(seeds)
def test_nearest_rotation_is_nearer_than_any_other_rotation(seed):
    rng = np.random.default_rng(seed)
    M = rng.normal(size=(3, 3))
    best = np.linalg.norm(rotlib.nearest_rotation(M) - M)
    others = rotlib.quat_to_matrix(rotlib.random_rotations(2000, rng))
    assert best <= np.linalg.norm(others - M, axis=(-2, -1)).min() + 1e-12


def test_nearest_rotation_of_a_reflection_flips_the_smallest_singular_direction():
    M = np.diag([3.0, 2.0, -1.0])  # det < 0: U V^T would be the reflection diag(1, 1, -1)
    assert np.allclose(rotlib.nearest_rotation(M), np.eye(3), atol=1e-15)
    M = np.diag([-3.0, 2.0, 1.0])
    assert np.allclose(rotlib.nearest_rotation(M), np.diag([-1.0, 1.0, -1.0]), atol=1e-15)


@deterministic
@given(seeds, st.floats(1e-6, 1e6))
def test_nearest_rotation_of_a_rotation_is_itself_and_ignores_scale(seed, scale):
    rng = np.random.default_rng(seed)
    R = rotlib.quat_to_matrix(rotlib.random_rotations(32, rng))
    assert np.abs(rotlib.nearest_rotation(R) - R).max() <= 8 * EPS
    assert np.abs(rotlib.nearest_rotation(scale * R) - R).max() <= 8 * EPS


@pytest.mark.parametrize("angle", [0.0, 1e-12, 1e-6, np.pi - 1e-6, np.pi - 1e-12, np.pi])
def test_accuracy_near_zero_and_pi_in_eps(angle):
    """A rotation comes back within 8 eps (entrywise) near theta = 0 and theta = pi; so does the mean
    of copies of one rotation with mixed signs (within 16 eps of rotation angle)."""
    axes = np.random.default_rng(5).normal(size=(200, 3))
    R = rotlib.axis_angle_to_matrix(axes, np.full(200, angle))
    q = rotlib.axis_angle_to_quat(axes, np.full(200, angle))
    assert np.abs(rotlib.nearest_rotation(R) - R).max() <= 8 * EPS
    assert np.abs(rotlib.rotation_mean(np.stack([R, R, R], axis=1)) - R).max() <= 8 * EPS
    mean = rotlib.rotation_mean(np.stack([q, -q, q], axis=1))
    assert rotlib.quat_distance(mean, q).max() <= 16 * EPS


# -- rotation_mean ------------------------------------------------------------------------------------

@deterministic
@given(seeds, st.integers(1, 9))
def test_mean_of_identical_rotations_is_that_rotation(seed, n):
    rng = np.random.default_rng(seed)
    q = rotlib.random_rotations(1, rng)[0]
    weights = rng.uniform(0.1, 2.0, n)
    copies = np.tile(q, (n, 1)) * rng.uniform(0.5, 2.0, (n, 1))  # any non-zero scale
    assert rotlib.quat_distance(rotlib.rotation_mean(copies, weights), q) <= 16 * EPS
    R = rotlib.quat_to_matrix(q)
    assert np.abs(rotlib.rotation_mean(np.tile(R, (n, 1, 1)), weights) - R).max() <= 16 * EPS


@deterministic
@given(seeds, st.integers(1, 12))
def test_mean_is_invariant_under_q_to_minus_q_of_any_input(seed, n):
    rng = np.random.default_rng(seed)
    q = rotlib.random_rotations(n, rng)
    weights = rng.uniform(0.0, 1.0, n) + 1e-3
    flipped = q * rng.choice([-1.0, 1.0], size=(n, 1))
    assert np.array_equal(rotlib.rotation_mean(q, weights), rotlib.rotation_mean(flipped, weights))


@deterministic
@given(seeds, st.integers(2, 30), st.floats(0.1, 1.5))
def test_quaternion_mean_equals_the_chordal_mean_of_the_matrices(seed, n, spread):
    rng = np.random.default_rng(seed)
    q = rotations_near(rng, n, spread)
    weights = rng.uniform(0.1, 1.0, n)
    from_quaternions = rotlib.quat_to_matrix(rotlib.rotation_mean(q, weights))
    from_matrices = rotlib.rotation_mean(rotlib.quat_to_matrix(q), weights)
    assert np.allclose(from_quaternions, from_matrices, atol=1e-10)


@deterministic
@given(seeds)
def test_mean_minimizes_the_chordal_cost(seed):
    rng = np.random.default_rng(seed)
    R = rotlib.quat_to_matrix(rotlib.random_rotations(7, rng))
    weights = rng.uniform(0.1, 1.0, 7)

    def cost(candidate):
        return np.sum(weights * np.linalg.norm(R - candidate, axis=(-2, -1)) ** 2)

    best = cost(rotlib.rotation_mean(R, weights))
    for other in rotlib.quat_to_matrix(rotlib.random_rotations(500, rng)):
        assert best <= cost(other) + 1e-12


def test_mean_agrees_with_scipy_on_seeded_batches():
    rng = np.random.default_rng(2024)
    for n, spread in ((5, 0.3), (100, 1.0), (1000, 3.0)):
        q = rotations_near(rng, n, spread)
        weights = rng.uniform(0.0, 2.0, n)
        ours = rotlib.rotation_mean(q, weights)
        theirs = Rotation.from_quat(q, scalar_first=True).mean(weights).as_quat(scalar_first=True)
        assert rotlib.quat_distance(ours, theirs) < 1e-10


def test_naive_component_average_fails_and_the_mean_does_not():
    """Averaging components of q and -q (the same rotation) cancels; the eigenvector mean is unaffected."""
    q = rotlib.axis_angle_to_quat([1.0, 2.0, 3.0], 0.8)
    assert np.allclose(np.mean([q, -q], axis=0), 0.0)
    assert rotlib.quat_distance(rotlib.rotation_mean([q, -q]), q) <= 8 * EPS


def test_mean_batches_over_leading_dimensions():
    rng = np.random.default_rng(9)
    q = np.stack([rotations_near(rng, 6, 0.5) for _ in range(4)])  # (4, 6, 4)
    batched = rotlib.rotation_mean(q)
    assert batched.shape == (4, 4)
    for k in range(4):
        assert np.allclose(batched[k], rotlib.rotation_mean(q[k]))
    R = rotlib.quat_to_matrix(q)  # (4, 6, 3, 3)
    assert rotlib.rotation_mean(R).shape == (4, 3, 3)


# -- align_vectors ------------------------------------------------------------------------------------

@deterministic
@given(seeds, st.integers(2, 40))
def test_align_vectors_recovers_a_known_rotation_from_noise_free_data(seed, n):
    rng = np.random.default_rng(seed)
    R_true = rotlib.quat_to_matrix(rotlib.random_rotations(1, rng)[0])
    b = rng.normal(size=(n, 3))
    assume(np.linalg.norm(np.cross(b[0], b[1])) > 1e-2 * np.linalg.norm(b[0]) * np.linalg.norm(b[1]))
    a = b @ R_true.T  # a_i = R b_i
    R, rms = rotlib.align_vectors(a, b, rng.uniform(0.1, 1.0, n))
    assert np.abs(R - R_true).max() < 1e-10
    assert rms < 1e-12 * (1 + np.abs(b).max())


def test_align_vectors_agrees_with_scipy_on_seeded_batches():
    rng = np.random.default_rng(77)
    for n in (2, 10, 1000):
        R_true = rotlib.quat_to_matrix(rotlib.random_rotations(1, rng)[0])
        b = rng.normal(size=(n, 3))
        a = b @ R_true.T + 0.1 * rng.normal(size=(n, 3))
        weights = rng.uniform(0.1, 3.0, n)
        R, rms = rotlib.align_vectors(a, b, weights)
        theirs, rssd = Rotation.align_vectors(a, b, weights)
        assert np.allclose(R, theirs.as_matrix(), atol=1e-10)
        assert np.isclose(rms, rssd / np.sqrt(weights.sum()), rtol=1e-10)  # scipy: sqrt of the weighted sum


def test_align_vectors_rms_is_the_weighted_root_mean_square_of_the_residuals():
    rng = np.random.default_rng(4)
    a, b = rng.normal(size=(50, 3)), rng.normal(size=(50, 3))
    weights = rng.uniform(0.0, 1.0, 50)
    R, rms = rotlib.align_vectors(a, b, weights)
    residuals = np.linalg.norm(a - b @ R.T, axis=1)
    assert np.isclose(rms, np.sqrt(np.sum(weights * residuals**2) / weights.sum()))
    # and no other rotation does better
    for other in rotlib.quat_to_matrix(rotlib.random_rotations(300, rng)):
        assert np.sum(weights * np.linalg.norm(a - b @ other.T, axis=1) ** 2) >= np.sum(weights * residuals**2) - 1e-9


def test_align_vectors_ignores_zero_weight_outliers_and_batches():
    rng = np.random.default_rng(8)
    R_true = rotlib.quat_to_matrix(rotlib.random_rotations(1, rng)[0])
    b = rng.normal(size=(10, 3))
    a = b @ R_true.T
    a[3] = [100.0, -50.0, 7.0]  # an outlier, weighted 0
    weights = np.ones(10)
    weights[3] = 0.0
    R, rms = rotlib.align_vectors(a, b, weights)
    assert np.allclose(R, R_true, atol=1e-12) and rms < 1e-12
    R_batch, rms_batch = rotlib.align_vectors(np.stack([a, a]), b, weights)
    assert R_batch.shape == (2, 3, 3) and rms_batch.shape == (2,)


# -- random_rotations ---------------------------------------------------------------------------------

def uniform_angle_cdf(theta):
    return (theta - np.sin(theta)) / np.pi


def test_random_rotations_are_uniform_by_a_ks_test_with_a_fixed_seed():
    q = rotlib.random_rotations(20000, np.random.default_rng(12345))
    angles = rotlib.quat_distance(q, [1.0, 0.0, 0.0, 0.0])
    assert stats.kstest(angles, uniform_angle_cdf).pvalue > 0.01
    R = rotlib.quat_to_matrix(q)
    for column in range(3):  # every body axis lands uniformly on the sphere: each coordinate ~ U(-1, 1)
        for row in range(3):
            assert stats.kstest(R[:, row, column], stats.uniform(-1, 2).cdf).pvalue > 0.001
    assert np.abs(R.mean(axis=0)).max() < 0.02  # E[R] = 0 for the uniform distribution


def test_the_ks_test_rejects_uniform_euler_angles():
    """The test above has power: rotations from uniformly drawn Euler angles fail it."""
    rng = np.random.default_rng(12345)
    angles = rng.uniform([-np.pi, -np.pi / 2, -np.pi], [np.pi, np.pi / 2, np.pi], size=(20000, 3))
    R = rotlib.euler_to_matrix(angles, "ZYX")
    assert stats.kstest(rotlib.rotation_angle(R), uniform_angle_cdf).pvalue < 1e-6
    assert stats.kstest(R[:, 2, 0], stats.uniform(-1, 2).cdf).pvalue < 1e-6  # body x axis crowds the poles


def test_random_rotations_match_scipy_statistically_and_are_reproducible():
    ours = rotlib.random_rotations(20000, 1)
    theirs = Rotation.random(20000, rng=np.random.default_rng(2)).as_quat(scalar_first=True)
    identity = [1.0, 0.0, 0.0, 0.0]
    assert stats.ks_2samp(rotlib.quat_distance(ours, identity), rotlib.quat_distance(theirs, identity)).pvalue > 0.01
    assert np.array_equal(ours, rotlib.random_rotations(20000, np.random.default_rng(1)))
    assert not np.array_equal(ours[:10], rotlib.random_rotations(10, 2))
    assert np.all(ours[:, 0] >= 0) and np.allclose(np.linalg.norm(ours, axis=1), 1.0)
    assert rotlib.random_rotations(0, 1).shape == (0, 4)


# -- squad --------------------------------------------------------------------------------------------

def body_rate(path, t, h):
    """Angular velocity in the body frame by a one-sided difference: rotvec(q(t)^* q(t + h)) / h."""
    a, b = path(t), path(t + h)
    return rotlib.quat_to_rotvec(rotlib.quat_mul(rotlib.quat_conj(a), b)) / h


def piecewise_slerp(keys, t):
    segment = np.minimum(np.floor(t).astype(int), len(keys) - 2)
    return rotlib.slerp(keys[segment], keys[segment + 1], t - segment)


@deterministic
@given(seeds, st.integers(2, 8))
def test_squad_interpolates_the_keys_with_unit_quaternions(seed, n):
    rng = np.random.default_rng(seed)
    keys = rotlib.random_rotations(n, rng) * rng.choice([-1.0, 1.0], size=(n, 1))
    at_keys = rotlib.squad(keys, np.arange(n, dtype=float))
    assert rotlib.quat_distance(at_keys, keys).max() < 1e-7
    t = rng.uniform(0, n - 1, 200)
    assert np.allclose(np.linalg.norm(rotlib.squad(keys, t), axis=-1), 1.0)


@deterministic
@given(seeds, st.integers(3, 7))
def test_squad_has_continuous_angular_velocity_and_piecewise_slerp_jumps(seed, n):
    rng = np.random.default_rng(seed)
    keys = rotations_near(rng, n, 2.0)
    aligned, _ = squad_controls(keys)
    h = 1e-6
    for k in range(1, n - 1):
        before = body_rate(lambda t: rotlib.squad(keys, t), k - h, h)
        after = body_rate(lambda t: rotlib.squad(keys, t), float(k), h)
        assert np.linalg.norm(before - after) < 1e-4  # O(h): continuous
        jump = np.linalg.norm(body_rate(lambda t: piecewise_slerp(aligned, t), k - h, h)
                              - body_rate(lambda t: piecewise_slerp(aligned, t), float(k), h))
        expected = np.linalg.norm(rotlib.quat_to_rotvec(rotlib.quat_mul(rotlib.quat_conj(aligned[k - 1]), aligned[k]))
                                  - rotlib.quat_to_rotvec(rotlib.quat_mul(rotlib.quat_conj(aligned[k]), aligned[k + 1])))
        assert abs(jump - expected) < 1e-4  # the jump of the constant per-segment velocities (body frame at q_k)


@deterministic
@given(seeds)
def test_squad_with_two_keys_is_slerp(seed):
    rng = np.random.default_rng(seed)
    keys = rotlib.random_rotations(2, rng)
    t = rng.uniform(0, 1, 50)
    assert np.allclose(rotlib.squad(keys, t), rotlib.slerp(keys[0], keys[1], t), atol=1e-12)


def test_squad_about_one_axis_blends_the_angles():
    """About one fixed axis quaternions commute: squad is (1 - h) lerp(angles) + h lerp(control angles)."""
    angles = np.array([0.0, 0.4, 1.0, 0.7])
    keys = rotlib.axis_angle_to_quat([0, 0, 1], angles)
    controls = angles.copy()
    controls[1:-1] = angles[1:-1] - (angles[2:] - 2 * angles[1:-1] + angles[:-2]) / 4
    t = np.linspace(0, 3, 61)
    seg = np.minimum(np.floor(t).astype(int), 2)
    u = t - seg
    h = 2 * u * (1 - u)
    expected = ((1 - h) * ((1 - u) * angles[seg] + u * angles[seg + 1])
                + h * ((1 - u) * controls[seg] + u * controls[seg + 1]))
    axis, got = rotlib.quat_to_axis_angle(rotlib.squad(keys, t))
    assert np.allclose(got, expected, atol=1e-12)


# -- bad input ----------------------------------------------------------------------------------------

BAD_CALLS = [
    (lambda: rotlib.nearest_rotation(None), TypeError, "nearest_rotation: M"),
    (lambda: rotlib.nearest_rotation("eye"), TypeError, "nearest_rotation: M"),
    (lambda: rotlib.nearest_rotation(np.eye(2)), ValueError, r"shape \(\.\.\., 3, 3\)"),
    (lambda: rotlib.nearest_rotation([[np.nan, 0, 0], [0, 1, 0], [0, 0, 1]]), ValueError, "finite"),
    (lambda: rotlib.rotation_mean(None), TypeError, "rotation_mean: rotations"),
    (lambda: rotlib.rotation_mean([1.0, 0.0, 0.0, 0.0]), ValueError, "a single rotation"),
    (lambda: rotlib.rotation_mean(np.eye(3)), ValueError, "a single rotation"),
    (lambda: rotlib.rotation_mean(np.zeros((0, 4))), ValueError, "at least one"),
    (lambda: rotlib.rotation_mean(np.zeros((2, 3))), ValueError, r"\(\.\.\., n, 4\)"),
    (lambda: rotlib.rotation_mean([[1, 0, 0, 0], [0, 0, 0, 0]]), ValueError, "non-zero quaternion"),
    (lambda: rotlib.rotation_mean([np.eye(3), np.diag([1.0, 1.0, -1.0])]), ValueError, "reflection"),
    (lambda: rotlib.rotation_mean([[1, 0, 0, 0]] * 2, weights=[1, -1]), ValueError, ">= 0"),
    (lambda: rotlib.rotation_mean([[1, 0, 0, 0]] * 2, weights=[0, 0]), ValueError, "not all be zero"),
    (lambda: rotlib.rotation_mean([[1, 0, 0, 0]] * 2, weights=[1, 1, 1]), ValueError, r"shape \(2,\)"),
    (lambda: rotlib.rotation_mean([[1, 0, 0, 0]] * 2, weights="ab"), TypeError, "weights"),
    (lambda: rotlib.rotation_mean([[1, 0, 0, 0]] * 2, weights=[1, np.inf]), ValueError, "finite"),
    (lambda: rotlib.align_vectors([1.0, 0, 0], [1.0, 0, 0]), ValueError, "stack of n vectors"),
    (lambda: rotlib.align_vectors([[1.0, 0, 0]], [[1.0, 0, 0], [0, 1, 0]]), ValueError, "same number"),
    (lambda: rotlib.align_vectors([[1.0, 0]], [[1.0, 0]]), ValueError, r"shape \(\.\.\., 3\)"),
    (lambda: rotlib.align_vectors(None, [[1.0, 0, 0]]), TypeError, "align_vectors: a"),
    (lambda: rotlib.align_vectors(np.zeros((0, 3)), np.zeros((0, 3))), ValueError, "at least one"),
    (lambda: rotlib.align_vectors(np.ones((2, 2, 3)), np.ones((3, 2, 3))), ValueError, "broadcast"),
    (lambda: rotlib.align_vectors([[1.0, 0, 0]], [[1.0, 0, 0]], weights=[-1]), ValueError, ">= 0"),
    (lambda: rotlib.random_rotations(3, None), TypeError, "Generator"),
    (lambda: rotlib.random_rotations(3, "seed"), TypeError, "Generator"),
    (lambda: rotlib.random_rotations(3, -1), TypeError, "non-negative integer seed"),
    (lambda: rotlib.random_rotations(2.5, 1), TypeError, "n must be a non-negative integer"),
    (lambda: rotlib.random_rotations(True, 1), TypeError, "n must be"),
    (lambda: rotlib.random_rotations(-1, 1), ValueError, ">= 0"),
    (lambda: rotlib.squad([[1.0, 0, 0, 0]], 0.0), ValueError, "at least two"),
    (lambda: rotlib.squad([[1.0, 0, 0, 0], [0, 0, 0, 0]], 0.5), ValueError, "non-zero quaternion"),
    (lambda: rotlib.squad([[1.0, 0, 0, 0], [0, 1.0, 0, 0]], 1.5), ValueError, r"\[0, 1\]"),
    (lambda: rotlib.squad([[1.0, 0, 0, 0], [0, 1.0, 0, 0]], -0.1), ValueError, r"\[0, 1\]"),
    (lambda: rotlib.squad([[1.0, 0, 0, 0], [0, 1.0, 0, 0]], np.nan), ValueError, "finite"),
    (lambda: rotlib.squad([[1.0, 0, 0, 0], [0, 1.0, 0, 0]], "half"), TypeError, "squad: t"),
    (lambda: rotlib.squad(np.ones((2, 2, 4)), 0.5), ValueError, r"shape \(n, 4\)"),
]


@pytest.mark.parametrize("call, error, fragment", BAD_CALLS, ids=[str(i) for i in range(len(BAD_CALLS))])
def test_bad_input_raises_a_clear_error(call, error, fragment):
    with pytest.raises(error, match=fragment):
        call()


def test_degenerate_but_valid_input_gives_a_rotation_not_nan():
    for M in (np.zeros((3, 3)), np.ones((3, 3)), np.diag([1.0, 1.0, -1.0]), np.diag([1e-300, 0, 0])):
        assert_in_so3(rotlib.nearest_rotation(M))
    R, rms = rotlib.align_vectors([[0.0, 0.0, 1.0]], [[1.0, 0.0, 0.0]])  # one pair: not unique, still exact
    assert_in_so3(R)
    assert np.allclose(R @ [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]) and rms < 1e-15
    half_turn = rotlib.axis_angle_to_quat([0, 0, 1], np.pi)
    assert_in_so3(rotlib.quat_to_matrix(rotlib.rotation_mean([[1.0, 0, 0, 0], half_turn])))
