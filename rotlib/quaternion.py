"""Quaternions, scalar-first ``[w, x, y, z]`` (the slides' q0..q3), Hamilton product.

Functions that produce or use a *rotation* (quat_to_matrix, quat_rotate, slerp, quat_distance)
accept any non-zero quaternion and use the rotation of q / |q| (so q and c q, c != 0, mean the same
rotation, and q ~ -q). The algebra functions (quat_mul, quat_conj, quat_inv, quat_norm, the 4x4
matrices) work on arbitrary quaternions. A zero quaternion raises ValueError wherever a division
by |q| is needed.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate


def _components(q):
    return q[..., 0], q[..., 1], q[..., 2], q[..., 3]


def quat_mul(p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
    """Hamilton product p q.

    Formula (eq-quat-product): with p = [p0, p_vec], q = [q0, q_vec],
    p q = [p0 q0 - p_vec . q_vec, p0 q_vec + q0 p_vec + p_vec x q_vec].
    Book: chapters/quaternions.md, eq-quat-product.

    Parameters: p, q, array-likes of shape (..., 4) whose batch shapes broadcast.
    Returns: array of shape (broadcast batch, 4).
    Raises: TypeError / ValueError for bad input or batch shapes that do not broadcast.

    Example Input/Output (i j = k, j i = -k):

    >>> from rotlib import quat_mul
    >>> quat_mul([0, 1, 0, 0], [0, 0, 1, 0])
    array([0., 0., 0., 1.])
    >>> quat_mul([0, 0, 1, 0], [0, 1, 0, 0])
    array([ 0.,  0.,  0., -1.])
    """
    p = _validate.quaternion(p, "quat_mul", "p")
    q = _validate.quaternion(q, "quat_mul", "q")
    _validate.batch_shape("quat_mul", ("p", p, 1), ("q", q, 1))
    return _validate.blockwise(_quat_mul_kernel, [(p, 1), (q, 1)], [(4,)])[0]


def _quat_mul_kernel(p, q, out):
    pw, px, py, pz = p[:, 0], p[:, 1], p[:, 2], p[:, 3]
    qw, qx, qy, qz = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    out[:, 0] = pw * qw - px * qx - py * qy - pz * qz
    out[:, 1] = pw * qx + px * qw + py * qz - pz * qy
    out[:, 2] = pw * qy - px * qz + py * qw + pz * qx
    out[:, 3] = pw * qz + px * qy - py * qx + pz * qw


def quat_conj(q):
    """Conjugate q* = [w, -x, -y, -z].

    Book: chapters/quaternions.md, eq-quat-conjugate.

    Parameters: q, array-like of shape (..., 4). Returns: array of shape (..., 4).
    Raises: TypeError / ValueError for bad input.

    Example Input/Output:

    >>> from rotlib import quat_conj
    >>> quat_conj([1.0, 2.0, 3.0, 4.0])
    array([ 1., -2., -3., -4.])
    """
    q = _validate.quaternion(q, "quat_conj")
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def quat_norm(q):
    """Norm |q| = sqrt(w^2 + x^2 + y^2 + z^2).

    Book: chapters/quaternions.md, eq-quat-norm.

    Parameters: q, array-like of shape (..., 4). Returns: array of shape (...).
    Raises: TypeError / ValueError for bad input.

    Example Input/Output:

    >>> from rotlib import quat_norm
    >>> float(quat_norm([1.0, 2.0, 2.0, 4.0]))
    5.0
    """
    q = _validate.quaternion(q, "quat_norm")
    return np.linalg.norm(q, axis=-1)


def quat_normalize(q):
    """Unit quaternion q / |q|.

    Book: chapters/quaternions.md, eq-quat-norm.

    Parameters: q, array-like of shape (..., 4), non-zero. Returns: array of shape (..., 4).
    Raises: TypeError / ValueError for bad input; ValueError for a zero quaternion.

    Example Input/Output:

    >>> from rotlib import quat_normalize
    >>> quat_normalize([0.0, 3.0, 0.0, 4.0])
    array([0. , 0.6, 0. , 0.8])
    """
    q, sq_norm = _validate.nonzero_quaternion(q, "quat_normalize")
    return q / np.sqrt(sq_norm)[..., None]


def quat_inv(q):
    """Inverse q^-1 = q* / |q|^2 (equal to q* for a unit quaternion).

    Book: chapters/quaternions.md, eq-quat-inverse.

    Parameters: q, array-like of shape (..., 4), non-zero. Returns: array of shape (..., 4).
    Raises: TypeError / ValueError for bad input; ValueError for a zero quaternion.

    Example Input/Output:

    >>> from rotlib import quat_inv, quat_mul
    >>> quat_inv([0.0, 0.0, 2.0, 0.0])
    array([ 0. , -0. , -0.5, -0. ])
    >>> quat_mul([1.0, 2.0, 3.0, 4.0], quat_inv([1.0, 2.0, 3.0, 4.0])).round(15) + 0.0
    array([1., 0., 0., 0.])
    """
    q, sq_norm = _validate.nonzero_quaternion(q, "quat_inv")
    return q * np.array([1.0, -1.0, -1.0, -1.0]) / sq_norm[..., None]


def quat_left_matrix(p):
    """The 4x4 matrix L(p) of left multiplication: L(p) @ q == quat_mul(p, q).

    Formula: L(p) = [[p0, -p1, -p2, -p3], [p1, p0, -p3, p2], [p2, p3, p0, -p1], [p3, -p2, p1, p0]].
    Book: chapters/quaternions.md, eq-quat-left-matrix.

    Parameters: p, array-like of shape (..., 4). Returns: array of shape (..., 4, 4).
    Raises: TypeError / ValueError for bad input.

    Example Input/Output:

    >>> from rotlib import quat_left_matrix
    >>> quat_left_matrix([1.0, 2.0, 3.0, 4.0])
    array([[ 1., -2., -3., -4.],
           [ 2.,  1., -4.,  3.],
           [ 3.,  4.,  1., -2.],
           [ 4., -3.,  2.,  1.]])
    """
    p = _validate.quaternion(p, "quat_left_matrix", "p")
    w, x, y, z = _components(p)
    return _matrix_from_rows([[w, -x, -y, -z], [x, w, -z, y], [y, z, w, -x], [z, -y, x, w]])


def quat_right_matrix(q):
    """The 4x4 matrix R(q) of right multiplication: R(q) @ p == quat_mul(p, q).

    Formula: R(q) = [[q0, -q1, -q2, -q3], [q1, q0, q3, -q2], [q2, -q3, q0, q1], [q3, q2, -q1, q0]].
    Book: chapters/quaternions.md, eq-quat-right-matrix.

    Parameters: q, array-like of shape (..., 4). Returns: array of shape (..., 4, 4).
    Raises: TypeError / ValueError for bad input.

    Example Input/Output:

    >>> from rotlib import quat_right_matrix
    >>> quat_right_matrix([1.0, 2.0, 3.0, 4.0])
    array([[ 1., -2., -3., -4.],
           [ 2.,  1.,  4., -3.],
           [ 3., -4.,  1.,  2.],
           [ 4.,  3., -2.,  1.]])
    """
    q = _validate.quaternion(q, "quat_right_matrix", "q")
    w, x, y, z = _components(q)
    return _matrix_from_rows([[w, -x, -y, -z], [x, w, z, -y], [y, -z, w, x], [z, y, -x, w]])


def _matrix_from_rows(rows):
    """A (..., 4, 4) array from a 4x4 nested list of (...) arrays."""
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)


def quat_to_matrix(q):
    """Rotation matrix of the (normalized) quaternion q.

    Formula (a quadratic form in q, divided by |q|^2 so that any non-zero q is accepted):
    R = (1 / |q|^2) [[w^2+x^2-y^2-z^2, 2(xy - wz), 2(xz + wy)],
                     [2(xy + wz), w^2-x^2+y^2-z^2, 2(yz - wx)],
                     [2(xz - wy), 2(yz + wx), w^2-x^2-y^2+z^2]]
    (the diagonal as differences of squares rather than 1 - 2(y^2 + z^2): smaller round-off).
    Book: chapters/quaternion_rotation.md, eq-quat-to-matrix.

    Parameters: q, array-like of shape (..., 4), non-zero. Returns: array of shape (..., 3, 3).
    Raises: TypeError / ValueError for bad input; ValueError for a zero quaternion.

    Example Input/Output (90 degrees about z):

    >>> import numpy as np
    >>> from rotlib import quat_to_matrix
    >>> h = np.sqrt(0.5)
    >>> quat_to_matrix([h, 0.0, 0.0, h]).round(12) + 0.0
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    """
    q = _validate.quaternion(q, "quat_to_matrix")
    R, sq_norm = _validate.blockwise(_quat_to_matrix_kernel, [(q, 1)], [(3, 3), ()])
    _validate.check_nonzero(sq_norm, "quat_to_matrix", "q", "quaternion")
    return R


def _quat_to_matrix_kernel(q, R, sq_norm):
    _rotation_from_components(q[:, 0], q[:, 1], q[:, 2], q[:, 3], R, sq_norm)


def _rotation_from_components(w: NDArray[np.float64], x: NDArray[np.float64], y: NDArray[np.float64],
                              z: NDArray[np.float64], R: NDArray[np.float64], sq_norm: NDArray[np.float64]) -> None:
    """R[:] = the rotation of the quaternion (w, x, y, z), given as arrays; sq_norm[:] = |q|^2."""
    ww, xx, yy, zz = w * w, x * x, y * y, z * z
    np.add(ww + xx, yy + zz, out=sq_norm)
    inv = 1.0 / sq_norm
    s = 2.0 * inv
    sx, sy, sz = s * x, s * y, s * z
    wx, wy, wz = w * sx, w * sy, w * sz
    xy, xz, yz = x * sy, x * sz, y * sz
    R[:, 0, 0] = (ww + xx - yy - zz) * inv
    R[:, 0, 1] = xy - wz
    R[:, 0, 2] = xz + wy
    R[:, 1, 0] = xy + wz
    R[:, 1, 1] = (ww - xx + yy - zz) * inv
    R[:, 1, 2] = yz - wx
    R[:, 2, 0] = xz - wy
    R[:, 2, 1] = yz + wx
    R[:, 2, 2] = (ww - xx - yy + zz) * inv


def matrix_to_quat(R):
    """Unit quaternion of the rotation matrix R, with w >= 0.

    Method (Shepperd 1978 / Markley 2008): the symmetric matrix
    K = [[1 + tr, R21 - R12, R02 - R20, R10 - R01],
         [R21 - R12, 1 + 2 R00 - tr, R01 + R10, R02 + R20],
         [R02 - R20, R01 + R10, 1 + 2 R11 - tr, R12 + R21],
         [R10 - R01, R02 + R20, R12 + R21, 1 + 2 R22 - tr]]
    equals 4 q q^T, so its column with the largest diagonal entry (>= 1) is q times 4 q_k;
    normalizing that column is accurate everywhere, including 180-degree rotations.
    Sign rule: w >= 0; when w == 0 exactly, the first non-zero of (x, y, z) is made positive.
    Book: chapters/quaternion_rotation.md, eq-matrix-to-quat.

    Parameters: R, array-like of shape (..., 3, 3), a rotation within rotlib.ROTATION_TOL (1e-6).
    Returns: array of shape (..., 4).
    Raises: TypeError / ValueError for bad input, a reflection or a non-orthogonal matrix.

    Example Input/Output (180 degrees about x):

    >>> import numpy as np
    >>> from rotlib import matrix_to_quat
    >>> matrix_to_quat(np.diag([1.0, -1.0, -1.0]))
    array([0., 1., 0., 0.])
    """
    return _quat_of_rotation(_validate.rotation_matrix(R, "matrix_to_quat"))


def _quat_of_rotation(R):
    """matrix_to_quat of an already validated float array."""
    return _validate.blockwise(_matrix_to_quat_kernel, [(R, 2)], [(4,)])[0]


def _matrix_to_quat_kernel(R, q):
    r00, r01, r02 = R[:, 0, 0], R[:, 0, 1], R[:, 0, 2]
    r10, r11, r12 = R[:, 1, 0], R[:, 1, 1], R[:, 1, 2]
    r20, r21, r22 = R[:, 2, 0], R[:, 2, 1], R[:, 2, 2]
    trace = r00 + r11 + r22
    diagonal = [1.0 + trace, 1.0 + 2.0 * r00 - trace, 1.0 + 2.0 * r11 - trace, 1.0 + 2.0 * r22 - trace]
    k01, k02, k03 = r21 - r12, r02 - r20, r10 - r01
    k12, k13, k23 = r01 + r10, r02 + r20, r12 + r21
    best = np.argmax(np.stack(diagonal), axis=0)
    # Column `best` of K: [K0b, K1b, K2b, K3b].
    w = np.choose(best, [diagonal[0], k01, k02, k03])
    x = np.choose(best, [k01, diagonal[1], k12, k13])
    y = np.choose(best, [k02, k12, diagonal[2], k23])
    z = np.choose(best, [k03, k13, k23, diagonal[3]])
    scale = _canonical_sign_of(w, x, y, z) / np.sqrt(w * w + x * x + y * y + z * z)
    q[:, 0], q[:, 1], q[:, 2], q[:, 3] = w * scale + 0.0, x * scale, y * scale, z * scale  # +0.0: no -0.0


def _canonical_sign_of(w, x, y, z):
    """+1 or -1: the sign that makes w > 0, or, when w == 0, the first non-zero of x, y, z > 0."""
    leading = np.where(w != 0, w, np.where(x != 0, x, np.where(y != 0, y, z)))
    return np.copysign(1.0, leading)


def _canonical_sign(q: NDArray[np.float64]) -> NDArray[np.float64]:
    """q or -q, whichever satisfies matrix_to_quat's sign rule."""
    return q * _canonical_sign_of(*_components(q))[..., None]


def quat_rotate(q, v):
    """Rotate the vectors v by the rotation of q: the vector part of q v q^-1.

    Formula: with u = q_vec / |q| and w = q0 / |q|, t = 2 u x v, v' = v + w t + u x t
    (equal to q v q* for a unit quaternion, and to quat_to_matrix(q) @ v).
    Book: chapters/quaternion_rotation.md, eq-quat-rotate.

    Parameters: q, array-like (..., 4), non-zero; v, array-like (..., 3); batch shapes broadcast.
    Returns: array of shape (broadcast batch, 3).
    Raises: TypeError / ValueError for bad input, a zero quaternion, or shapes that do not broadcast.

    Example Input/Output (90 degrees about z takes x to y):

    >>> import numpy as np
    >>> from rotlib import quat_rotate
    >>> h = np.sqrt(0.5)
    >>> quat_rotate([h, 0.0, 0.0, h], [1.0, 0.0, 0.0]).round(12) + 0.0
    array([0., 1., 0.])
    """
    q = _validate.quaternion(q, "quat_rotate")
    v = _validate.vector(v, "quat_rotate", "v")
    _validate.batch_shape("quat_rotate", ("q", q, 1), ("v", v, 1))
    out, sq_norm = _validate.blockwise(_quat_rotate_kernel, [(q, 1), (v, 1)], [(3,), ()])
    _validate.check_nonzero(sq_norm, "quat_rotate", "q", "quaternion")
    return out


def _quat_rotate_kernel(q, v, out, sq_norm):
    w, ux, uy, uz = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    np.add(w * w + ux * ux, uy * uy + uz * uz, out=sq_norm)
    inv_norm = 1.0 / np.sqrt(sq_norm)
    w, ux, uy, uz = w * inv_norm, ux * inv_norm, uy * inv_norm, uz * inv_norm
    vx, vy, vz = v[:, 0], v[:, 1], v[:, 2]
    tx = 2.0 * (uy * vz - uz * vy)
    ty = 2.0 * (uz * vx - ux * vz)
    tz = 2.0 * (ux * vy - uy * vx)
    out[:, 0] = vx + w * tx + (uy * tz - uz * ty)
    out[:, 1] = vy + w * ty + (uz * tx - ux * tz)
    out[:, 2] = vz + w * tz + (ux * ty - uy * tx)


def _unit_and_aligned(q0, q1):
    """q0, q1 normalized, with q1 flipped to -q1 where q0 . q1 < 0 (the shorter arc)."""
    q0 = q0 / np.linalg.norm(q0, axis=-1, keepdims=True)
    q1 = q1 / np.linalg.norm(q1, axis=-1, keepdims=True)
    dot = np.sum(q0 * q1, axis=-1, keepdims=True)
    return q0, np.where(dot < 0, -q1, q1)


def _half_arc(q0, q1):
    """Angle between unit 4-vectors, 2 atan2(|q0 - q1|, |q0 + q1|): accurate when they are close."""
    return 2.0 * np.arctan2(np.linalg.norm(q0 - q1, axis=-1), np.linalg.norm(q0 + q1, axis=-1))


def slerp(q0, q1, t):
    """Spherical linear interpolation from q0 (t = 0) to q1 (t = 1) along the shorter arc.

    Formula: with Omega the angle between q0 and q1 (after replacing q1 by -q1 if q0 . q1 < 0),
    slerp = [sin((1 - t) Omega) q0 + sin(t Omega) q1] / sin(Omega), evaluated as
    (1 - t) sinc((1 - t) Omega) / sinc(Omega) q0 + t sinc(t Omega) / sinc(Omega) q1 so that it stays
    exact when q0 ~ q1 (Omega -> 0 gives linear interpolation). Omega = 2 atan2(|q0-q1|, |q0+q1|).
    The rotation angle changes at the constant rate 2 Omega per unit t. t outside [0, 1] extrapolates.
    Book: chapters/interpolation.md, eq-slerp.

    Parameters: q0, q1, array-likes (..., 4), non-zero (normalized first); t, array-like (...).
    All batch shapes broadcast. Returns: unit quaternions of shape (broadcast batch, 4).
    Raises: TypeError / ValueError for bad input, zero quaternions, or shapes that do not broadcast.

    Example Input/Output (halfway from identity to 90 degrees about z is 45 degrees about z):

    >>> import numpy as np
    >>> from rotlib import slerp
    >>> h = np.sqrt(0.5)
    >>> slerp([1.0, 0.0, 0.0, 0.0], [h, 0.0, 0.0, h], 0.5).round(12) + 0.0
    array([0.92387953, 0.        , 0.        , 0.38268343])
    >>> slerp([1.0, 0, 0, 0], [h, 0, 0, h], [0.0, 1.0]).round(12) + 0.0
    array([[1.        , 0.        , 0.        , 0.        ],
           [0.70710678, 0.        , 0.        , 0.70710678]])
    """
    q0, _ = _validate.nonzero_quaternion(q0, "slerp", "q0")
    q1, _ = _validate.nonzero_quaternion(q1, "slerp", "q1")
    t = _validate.real_array(t, "slerp", "t", (), " (interpolation parameters)")
    _validate.batch_shape("slerp", ("q0", q0, 1), ("q1", q1, 1), ("t", t, 0))
    q0, q1 = _unit_and_aligned(q0, q1)
    omega = _half_arc(q0, q1)[..., None]
    t = t[..., None]
    scale = 1.0 / np.sinc(omega / np.pi)
    out = ((1.0 - t) * np.sinc((1.0 - t) * omega / np.pi) * scale) * q0 + (
        t * np.sinc(t * omega / np.pi) * scale
    ) * q1
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


def quat_distance(q1, q2):
    """Angle in [0, pi] of the rotation between the rotations of q1 and q2 (q ~ -q).

    Formula: theta = 2 Omega = 4 atan2(|q1 - q2|, |q1 + q2|) after normalizing and choosing the sign
    of q2 with q1 . q2 >= 0; accurate for tiny angles (no acos).
    Book: chapters/interpolation.md, eq-quat-distance.

    Parameters: q1, q2, array-likes (..., 4), non-zero; batch shapes broadcast.
    Returns: array of shape (broadcast batch).
    Raises: TypeError / ValueError for bad input, zero quaternions, or shapes that do not broadcast.

    Example Input/Output (identity vs 90 degrees about z, and q vs -q):

    >>> import numpy as np
    >>> from rotlib import quat_distance
    >>> h = np.sqrt(0.5)
    >>> round(float(quat_distance([1.0, 0, 0, 0], [h, 0, 0, h])), 12) == round(np.pi / 2, 12)
    True
    >>> float(quat_distance([h, 0, 0, h], [-h, 0, 0, -h]))
    0.0
    """
    q1, _ = _validate.nonzero_quaternion(q1, "quat_distance", "q1")
    q2, _ = _validate.nonzero_quaternion(q2, "quat_distance", "q2")
    _validate.batch_shape("quat_distance", ("q1", q1, 1), ("q2", q2, 1))
    q1, q2 = _unit_and_aligned(q1, q2)
    return 2.0 * _half_arc(q1, q2)
