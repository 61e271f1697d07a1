"""Rotations estimated from data: the nearest rotation to a matrix, the mean of rotations, and the
rotation that best aligns two sets of vectors (Wahba's problem).

All three are one maximization: the rotation R that maximizes tr(R^T B) for a 3x3 matrix B (B = M,
the weighted sum of the rotations, or the weighted sum of a_i b_i^T). With R = R(q) for a unit
quaternion q, tr(R(q)^T B) = q^T K(B) q for the symmetric 4x4 matrix

    K(B) = [[B00 + B11 + B22, B21 - B12,        B02 - B20,        B10 - B01      ],
            [B21 - B12,       B00 - B11 - B22,  B01 + B10,        B02 + B20      ],
            [B02 - B20,       B01 + B10,       -B00 + B11 - B22,  B12 + B21      ],
            [B10 - B01,       B02 + B20,        B12 + B21,       -B00 - B11 + B22]]

(Davenport's matrix; Bar-Itzhack 2000), so the maximizer is the eigenvector of K(B) with the largest
eigenvalue. It is always a proper rotation, so the det = -1 case of the SVD solution
R = U diag(1, 1, det(U V^T)) V^T needs no special treatment, and it costs one symmetric 4x4
eigenproblem instead of a 3x3 SVD. Book: chapters/averaging.md, eq-davenport.

Where the maximizer is not unique (B = 0, a rank-one B such as a single pair of vectors, or a
reflection with two equal smallest singular values) one of the maximizers is returned.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate
from .quaternion import _canonical_sign, _rotation_from_components


def _davenport_kernel(B: NDArray[np.float64], q: NDArray[np.float64]) -> None:
    """q[:] = the top eigenvector of K(B) for a block of 3x3 matrices B, with w >= 0."""
    scale = np.abs(B).max(axis=(1, 2))
    B = B / np.where(scale > 0, scale, 1.0)[:, None, None]  # K's eigenvectors do not depend on the scale
    b00, b01, b02 = B[:, 0, 0], B[:, 0, 1], B[:, 0, 2]
    b10, b11, b12 = B[:, 1, 0], B[:, 1, 1], B[:, 1, 2]
    b20, b21, b22 = B[:, 2, 0], B[:, 2, 1], B[:, 2, 2]
    K = np.empty((B.shape[0], 4, 4))
    K[:, 0, 0] = b00 + b11 + b22
    K[:, 1, 1] = b00 - b11 - b22
    K[:, 2, 2] = b11 - b00 - b22
    K[:, 3, 3] = b22 - b00 - b11
    K[:, 0, 1] = K[:, 1, 0] = b21 - b12
    K[:, 0, 2] = K[:, 2, 0] = b02 - b20
    K[:, 0, 3] = K[:, 3, 0] = b10 - b01
    K[:, 1, 2] = K[:, 2, 1] = b01 + b10
    K[:, 1, 3] = K[:, 3, 1] = b02 + b20
    K[:, 2, 3] = K[:, 3, 2] = b12 + b21
    q[:] = _canonical_sign(np.linalg.eigh(K)[1][:, :, -1])


def _best_quat(B: NDArray[np.float64]) -> NDArray[np.float64]:
    """The unit quaternion (w >= 0) of the rotation maximizing tr(R^T B), for (..., 3, 3) arrays."""
    return _validate.blockwise(_davenport_kernel, [(B, 2)], [(4,)])[0]


def _rotation_kernel(q: NDArray[np.float64], R: NDArray[np.float64], sq_norm: NDArray[np.float64]) -> None:
    _rotation_from_components(q[:, 0], q[:, 1], q[:, 2], q[:, 3], R, sq_norm)


def _best_rotation(B: NDArray[np.float64]) -> NDArray[np.float64]:
    """The rotation matrix maximizing tr(R^T B), for (..., 3, 3) arrays."""
    return _validate.blockwise(_rotation_kernel, [(_best_quat(B), 1)], [(3, 3), ()])[0]


def nearest_rotation(M: ArrayLike) -> NDArray[np.float64]:
    """The rotation matrix nearest to ``M`` in the Frobenius norm (orthonormalize a noisy matrix).

    Formula: with the SVD M = U S V^T, R = U diag(1, 1, d) V^T where d = det(U V^T) = sign(det M):
    the orthogonal polar factor U V^T when det M > 0, and for det M < 0 (which U V^T would turn into
    a reflection) the column of the smallest singular value flipped. Computed as the rotation of the
    top eigenvector of Davenport's 4x4 matrix K(M) (module docstring), which maximizes
    tr(R^T M) over rotations and so minimizes ||R - M||_F^2 = ||M||_F^2 + 3 - 2 tr(R^T M).
    Book: chapters/averaging.md, eq-nearest-rotation.

    Parameters: M, array-like of shape (..., 3, 3), any finite real matrices (scale does not matter).
    Returns: rotation matrices of shape (..., 3, 3) (R^T R = I and det R = 1 within 16 eps). For M = 0,
    or another M whose nearest rotation is not unique, one of the nearest rotations.
    Accuracy: a rotation comes back within 8 eps entrywise, at every angle including 0 and pi.
    Raises: TypeError for non-numbers, ValueError for a wrong shape or NaN/inf.

    Example Input/Output (a noisy rotation about z, and a reflection):

    >>> import numpy as np
    >>> from rotlib import nearest_rotation, rot_z
    >>> noisy = rot_z(0.5) + [[0.01, -0.02, 0.0], [0.0, 0.01, 0.02], [-0.01, 0.0, 0.0]]
    >>> R = nearest_rotation(noisy)
    >>> bool(np.allclose(R.T @ R, np.eye(3))), round(float(np.linalg.det(R)), 12)
    (True, 1.0)
    >>> nearest_rotation(np.diag([2.0, 1.0, -0.5])).round(12) + 0.0
    array([[1., 0., 0.],
           [0., 1., 0.],
           [0., 0., 1.]])
    """
    M = _validate.matrix3(M, "nearest_rotation", "M")
    return _best_rotation(M)


def _weights(weights: ArrayLike | None, shape: tuple[int, ...], fn: str) -> NDArray[np.float64]:
    """Non-negative finite weights broadcast to ``shape`` (batch + (n,)), with a positive sum per batch."""
    if weights is None:
        return np.ones(shape)
    w = _validate.real_array(weights, fn, "weights", (), " (non-negative numbers, one per rotation or vector)")
    try:
        w = np.broadcast_to(w, shape)
    except ValueError:
        raise ValueError(f"{fn}: weights must have shape {shape} (one per input) or broadcast to it; "
                         f"got shape {w.shape}") from None
    if np.any(w < 0):
        raise ValueError(f"{fn}: weights must be >= 0; got {float(w[w < 0].flat[0])}")
    if np.any(w.sum(axis=-1) <= 0):
        raise ValueError(f"{fn}: the weights of each set must not all be zero")
    return w


def _count(n: int, fn: str, name: str, shape: tuple[int, ...]) -> None:
    if n == 0:
        raise ValueError(f"{fn}: {name} must hold at least one entry; got shape {shape}")


def rotation_mean(rotations: ArrayLike, weights: ArrayLike | None = None) -> NDArray[np.float64]:
    """The (weighted) mean rotation: quaternions in, a quaternion out; matrices in, a matrix out.

    Quaternions, shape (..., n, 4) (Markley, Cheng, Crassidis, Oshman 2007): the unit eigenvector of
    the largest eigenvalue of M = sum_i w_i q_i q_i^T (each q_i normalized first), returned with w >= 0.
    M does not change when any q_i is replaced by -q_i, so neither does the mean.
    Book: chapters/averaging.md, eq-quat-mean.
    Matrices, shape (..., n, 3, 3): the chordal L2 mean, argmin over rotations R of
    sum_i w_i ||R - R_i||_F^2 = nearest_rotation(sum_i w_i R_i). Book: chapters/averaging.md,
    eq-chordal-mean. The two agree: ||R(p) - R(q)||_F^2 = 8 (1 - (p . q)^2), so both maximize
    sum_i w_i (q . q_i)^2.

    Parameters: rotations, array-like (..., n, 4) non-zero quaternions [w, x, y, z] or (..., n, 3, 3)
    rotation matrices (within rotlib.ROTATION_TOL); n >= 1. weights, array-like (..., n) of
    non-negative numbers, not all zero in a set (default: equal weights).
    Returns: shape (..., 4) or (..., 3, 3). Where the mean is not unique (e.g. two rotations 180
    degrees apart with equal weights) one of the minimizers. Accuracy: copies of one rotation (any
    signs, any angle including 0 and pi) average to it within 16 eps.
    Raises: TypeError for non-numbers; ValueError for another shape, n = 0, NaN/inf, a zero
    quaternion, a matrix that is not a rotation, or bad weights.

    Example Input/Output (30 and 50 degrees about z average to 40 degrees, whatever the signs):

    >>> import numpy as np
    >>> from rotlib import rotation_mean, axis_angle_to_quat, quat_to_axis_angle
    >>> q30 = axis_angle_to_quat([0, 0, 1], np.radians(30))
    >>> q50 = axis_angle_to_quat([0, 0, 1], np.radians(50))
    >>> axis, angle = quat_to_axis_angle(rotation_mean([q30, -q50]))
    >>> axis.round(12) + 0.0, round(float(np.degrees(angle)), 9)
    (array([0., 0., 1.]), 40.0)
    >>> axis, angle = quat_to_axis_angle(rotation_mean([q30, q50], weights=[3, 1]))
    >>> round(float(np.degrees(angle)), 3)
    34.962
    """
    fn = "rotation_mean"
    arr = _validate.real_array(rotations, fn, "rotations", (),
                               " (..., n, 4) quaternions or (..., n, 3, 3) rotation matrices")
    if arr.ndim >= 3 and arr.shape[-2:] == (3, 3):
        R = _validate.rotation_matrix(arr, fn, "rotations")
        _count(R.shape[-3], fn, "rotations", R.shape)
        w = _weights(weights, R.shape[:-2], fn)
        return _best_rotation(np.tensordot(w, R, axes=(-1, -3)) if w.ndim == 1 else np.einsum("...n,...nij->...ij", w, R))
    if arr.ndim >= 2 and arr.shape[-1] == 4:
        q, sq_norm = _validate.nonzero_quaternion(arr, fn, "rotations")
        _count(q.shape[-2], fn, "rotations", q.shape)
        w = _weights(weights, q.shape[:-1], fn) / sq_norm
        M = np.swapaxes(q * w[..., None], -1, -2) @ q
        return _canonical_sign(np.linalg.eigh(M)[1][..., -1])
    hint = " (a single rotation: pass a stack of them, shape (n, 4) or (n, 3, 3))" if arr.shape in ((4,), (3, 3)) else ""
    raise ValueError(f"{fn}: rotations must have shape (..., n, 4) (quaternions) or (..., n, 3, 3) "
                     f"(rotation matrices); got shape {arr.shape}{hint}")


def align_vectors(a: ArrayLike, b: ArrayLike,
                  weights: ArrayLike | None = None) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The rotation R that best maps the vectors b_i onto a_i (Wahba's problem, Kabsch), and the residual.

    Minimizes J(R) = sum_i w_i |a_i - R b_i|^2 over rotations; J = sum_i w_i (|a_i|^2 + |b_i|^2)
    - 2 tr(R^T B) with the attitude profile matrix B = sum_i w_i a_i b_i^T, so R = nearest_rotation(B)
    = U diag(1, 1, det(U V^T)) V^T from the SVD of B. Convention as scipy's
    Rotation.align_vectors(a, b): a_i ~ R b_i. If b_i are directions measured in a body frame {B}
    and a_i the same directions in {A}, R is A_R_B. Returns the RMS residual
    sqrt(J(R) / sum_i w_i) (scipy returns sqrt(J(R)), its "rssd").
    Book: chapters/averaging.md, eq-wahba.

    Parameters: a, b, array-likes of shape (..., n, 3) (n >= 1 vector pairs) whose batch shapes
    broadcast; weights, array-like (..., n) of non-negative numbers, not all zero (default equal).
    Returns: (R, rms): R of shape (..., 3, 3), rms of shape (...). With fewer than two non-parallel
    vectors the rotation is not unique; then one of the best rotations.
    Raises: TypeError for non-numbers; ValueError for wrong or non-broadcasting shapes, n = 0,
    NaN/inf or bad weights.

    Example Input/Output (b turned by 90 degrees about z gives a):

    >>> import numpy as np
    >>> from rotlib import align_vectors
    >>> b = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
    >>> a = [[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]
    >>> R, rms = align_vectors(a, b)
    >>> R.round(12) + 0.0
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    >>> print(f"{float(rms):.1e}")
    0.0e+00
    """
    fn = "align_vectors"
    a = _validate.real_array(a, fn, "a", (3,), " (n 3-vectors)")
    b = _validate.real_array(b, fn, "b", (3,), " (n 3-vectors)")
    for name, arr in (("a", a), ("b", b)):
        if arr.ndim < 2:
            raise ValueError(f"{fn}: {name} must be a stack of n vectors, shape (..., n, 3); got shape {arr.shape}")
    _validate.batch_shape(fn, ("a", a, 2), ("b", b, 2))
    if a.shape[-2] != b.shape[-2]:
        raise ValueError(f"{fn}: a and b must hold the same number of vectors; got {a.shape[-2]} and {b.shape[-2]}")
    _count(a.shape[-2], fn, "a and b", a.shape)
    batch = np.broadcast_shapes(a.shape[:-2], b.shape[:-2])
    w = _weights(weights, batch + (a.shape[-2],), fn)
    R = _best_rotation(np.einsum("...n,...ni,...nj->...ij", w, a, b, optimize=True))
    residual = a - b @ np.ascontiguousarray(np.swapaxes(R, -1, -2))  # (a contiguous R^T: numpy's fast matmul)
    rms = np.sqrt(np.einsum("...n,...n->...", w, np.einsum("...ni,...ni->...n", residual, residual)) / w.sum(axis=-1))
    return R, rms
