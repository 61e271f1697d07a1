"""Rotation vectors and the exponential and logarithm maps of rotations and quaternions.

A rotation vector is v = theta n: the unit axis n scaled by the angle theta = |v| (radians). The
exponential map takes it to the rotation (Rodrigues' formula, or the quaternion exp(v / 2)); the
logarithm goes back, returning |v| <= pi. At theta = pi both v and -v are the same rotation; the
logarithm then follows matrix_to_quat's sign rule (first non-zero of the axis > 0).

quat_exp / quat_log are the exponential and principal logarithm of arbitrary quaternions
[w, x, y, z] (scalar-first); for a rotation, rotvec_to_quat(v) == quat_exp([0, v / 2]) and
quat_to_rotvec(q) == 2 * quat_log(q)[1:] when q is a unit quaternion with w >= 0.
"""

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate
from .axis_angle import AXIS_AT_ZERO_ANGLE, _half_angle_sin_cos
from .quaternion import _canonical_sign_of, _matrix_to_quat_kernel, _rotation_from_components

FloatArray = NDArray[np.float64]

#: rotvec_to_* and quat_exp reject vectors longer than this (radians): beyond it the angle has no
#: correct digit left modulo 2 pi (the spacing of floats near 1e15 is 0.125).
MAX_ANGLE = 1e15
#: the largest w with a finite e^w (about 709.78)
MAX_EXP_ARGUMENT = float(np.log(np.finfo(np.float64).max))


def _norm3(x: FloatArray, y: FloatArray, z: FloatArray) -> FloatArray:
    """|(x, y, z)|, also where the squares underflow (entries below ~1e-154 are rescaled first)."""
    norm: FloatArray = np.sqrt(x * x + y * y + z * z)
    lost = (norm < 1e-150) & ((x != 0) | (y != 0) | (z != 0))
    if lost.any():
        scale = np.maximum(np.maximum(np.abs(x[lost]), np.abs(y[lost])), np.abs(z[lost]))
        xs, ys, zs = x[lost] / scale, y[lost] / scale, z[lost] / scale
        norm[lost] = scale * np.sqrt(xs * xs + ys * ys + zs * zs)
    return norm


def _exp_of_pure(x: FloatArray, y: FloatArray, z: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(cos(phi), sin(phi) / phi) for phi = |(x, y, z)|, the latter equal to 1 at phi = 0.

    exp([0, u]) = [cos|u|, sin|u| u / |u|] (eq-quat-exp). sin(phi) / phi is computed as a quotient
    only where phi > 0: both factors have full relative accuracy for tiny phi, so nothing cancels.
    """
    phi = np.sqrt(x * x + y * y + z * z)
    sin_phi, cos_phi = _half_angle_sin_cos(2.0 * phi)
    positive = phi > 0
    return cos_phi, np.where(positive, sin_phi / np.where(positive, phi, 1.0), 1.0)


def _log_of_vector_part(w: FloatArray, x: FloatArray, y: FloatArray, z: FloatArray) -> FloatArray:
    """atan2(|q_vec|, w) / |q_vec|, the factor of q_vec in log(q / |q|) (eq-quat-log); 1 / w at q_vec = 0.

    atan2 of a tiny |q_vec| is |q_vec| / w to full relative accuracy, so the quotient stays exact.
    (Where q_vec = 0 and w < 0 the caller supplies the axis: the factor there is unused.)
    """
    sin_part = _norm3(x, y, z)
    positive = sin_part > 0
    return np.where(positive, np.arctan2(sin_part, w) / np.where(positive, sin_part, 1.0), 1.0 / w)


def _check_angle(sq_norm: FloatArray, fn: str, name: str) -> None:
    bad = ~(sq_norm <= MAX_ANGLE * MAX_ANGLE)
    if bad.any():
        index = tuple(int(i) for i in np.argwhere(bad)[0]) if bad.ndim else ()
        where = f" at batch index {index}" if bad.ndim else ""
        raise ValueError(
            f"{fn}: {name} must have length <= {MAX_ANGLE:g} (an angle in radians); "
            f"got length {np.sqrt(sq_norm[index]):.3g}{where}"
        )


def _rotvec_to_quat_kernel(v: FloatArray, q: FloatArray, sq_norm: FloatArray) -> None:
    x, y, z = 0.5 * v[:, 0], 0.5 * v[:, 1], 0.5 * v[:, 2]
    cos_half, scale = _exp_of_pure(x, y, z)
    np.add(v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1], v[:, 2] * v[:, 2], out=sq_norm)
    q[:, 0], q[:, 1], q[:, 2], q[:, 3] = cos_half, scale * x, scale * y, scale * z


def rotvec_to_quat(v: ArrayLike) -> FloatArray:
    """Unit quaternion of the rotation vector v = theta n.

    Formula: q = exp([0, v / 2]) = [cos(theta / 2), sin(theta / 2) v / theta], theta = |v|, with
    sin(theta / 2) / theta -> 1/2 at theta = 0 (no division there). For |v| > pi the result has
    w < 0 (-q is the same rotation), as for axis_angle_to_quat.
    Book: chapters/angular_velocity.md, eq-rotvec-to-quat.

    Parameters: v, array-like of shape (..., 3), radians, |v| <= 1e15.
    Returns: array of shape (..., 4).
    Raises: TypeError / ValueError for bad input or a vector longer than 1e15.

    Example Input/Output (a quarter turn about z):

    >>> import numpy as np
    >>> from rotlib import rotvec_to_quat
    >>> rotvec_to_quat([0.0, 0.0, np.pi / 2]).round(12)
    array([0.70710678, 0.        , 0.        , 0.70710678])
    >>> rotvec_to_quat([0.0, 0.0, 0.0])
    array([1., 0., 0., 0.])
    """
    vectors: FloatArray = _validate.vector(v, "rotvec_to_quat", "v")
    quat: FloatArray
    quat, sq_norm = _validate.blockwise(_rotvec_to_quat_kernel, [(vectors, 1)], [(4,), ()])
    _check_angle(sq_norm, "rotvec_to_quat", "v")
    return quat


def _rotvec_to_matrix_kernel(v: FloatArray, R: FloatArray, sq_norm: FloatArray) -> None:
    x, y, z = 0.5 * v[:, 0], 0.5 * v[:, 1], 0.5 * v[:, 2]
    cos_half, scale = _exp_of_pure(x, y, z)
    # the matrix of the unit quaternion [cos(theta/2), sin(theta/2) n]; the norm it returns is ~1
    _rotation_from_components(cos_half, scale * x, scale * y, scale * z, R, np.empty(len(cos_half)))
    np.add(v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1], v[:, 2] * v[:, 2], out=sq_norm)


def rotvec_to_matrix(v: ArrayLike) -> FloatArray:
    """Rotation matrix exp([v]x) of the rotation vector v = theta n (Rodrigues' formula).

    Formula: exp([v]x) = I + (sin(theta) / theta) [v]x + ((1 - cos theta) / theta^2) [v]x^2, theta = |v|,
    evaluated as the matrix of the quaternion rotvec_to_quat(v) (the same matrix with less round-off,
    and exactly I at v = 0; relative accuracy ~eps in R - I for tiny v).
    Book: chapters/angular_velocity.md, eq-exp-map.

    Parameters: v, array-like of shape (..., 3), radians, |v| <= 1e15.
    Returns: array of shape (..., 3, 3).
    Raises: TypeError / ValueError for bad input or a vector longer than 1e15.

    Example Input/Output (a quarter turn about z):

    >>> import numpy as np
    >>> from rotlib import rotvec_to_matrix
    >>> rotvec_to_matrix([0.0, 0.0, np.pi / 2]).round(12) + 0.0
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    """
    vectors: FloatArray = _validate.vector(v, "rotvec_to_matrix", "v")
    R: FloatArray
    R, sq_norm = _validate.blockwise(_rotvec_to_matrix_kernel, [(vectors, 1)], [(3, 3), ()])
    _check_angle(sq_norm, "rotvec_to_matrix", "v")
    return R


def _quat_to_rotvec_kernel(q: FloatArray, v: FloatArray, sq_norm: FloatArray) -> None:
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    np.add(w * w + x * x, y * y + z * z, out=sq_norm)
    sign = _canonical_sign_of(w, x, y, z)  # q and -q: the one with w >= 0 gives theta <= pi
    scale = 2.0 * sign * _log_of_vector_part(np.abs(w), x, y, z)
    v[:, 0], v[:, 1], v[:, 2] = scale * x + 0.0, scale * y + 0.0, scale * z + 0.0  # +0.0: no -0.0


def quat_to_rotvec(q: ArrayLike) -> FloatArray:
    """Rotation vector theta n of the rotation of q (any non-zero q; q and -q give the same), |v| <= pi.

    Formula: with q replaced by -q where w < 0, theta = 2 atan2(|q_vec|, w) and v = theta q_vec / |q_vec|,
    i.e. v = 2 log(q / |q|)_vec; accurate at theta = 0 (v -> 2 q_vec / w) and at pi (atan2, no acos).
    At theta = pi exactly (w = 0) the sign follows matrix_to_quat's rule (first non-zero of q_vec > 0).
    Book: chapters/angular_velocity.md, eq-log-map.

    Parameters: q, array-like of shape (..., 4), non-zero (scalar-first [w, x, y, z]).
    Returns: array of shape (..., 3).
    Raises: TypeError / ValueError for bad input; ValueError for a zero quaternion.

    Example Input/Output:

    >>> import numpy as np
    >>> from rotlib import quat_to_rotvec
    >>> h = np.sqrt(0.5)
    >>> quat_to_rotvec([h, 0.0, 0.0, h]).round(12)  # a quarter turn about z
    array([0.        , 0.        , 1.57079633])
    >>> quat_to_rotvec([-h, 0.0, 0.0, -h]).round(12)  # -q: the same rotation
    array([0.        , 0.        , 1.57079633])
    """
    quats: FloatArray = _validate.quaternion(q, "quat_to_rotvec")
    v: FloatArray
    v, sq_norm = _validate.blockwise(_quat_to_rotvec_kernel, [(quats, 1)], [(3,), ()])
    _validate.check_nonzero(sq_norm, "quat_to_rotvec", "q", "quaternion")
    return v


def _matrix_to_rotvec_kernel(R: FloatArray, v: FloatArray) -> None:
    q = np.empty((len(R), 4))
    _matrix_to_quat_kernel(R, q)
    _quat_to_rotvec_kernel(q, v, np.empty(len(R)))


def matrix_to_rotvec(R: ArrayLike) -> FloatArray:
    """Rotation vector theta n = log(R) of the rotation matrix R, with theta = |v| in [0, pi].

    Formula: [v]x = log(R), theta = atan2(|vee(R - R^T)| / 2, (tr R - 1) / 2) (eq-angle-from-trace);
    computed through matrix_to_quat (its branch choice is robust at and near pi), then quat_to_rotvec.
    Accuracy: absolute error of a few eps for every angle (R itself carries round-off ~eps, so a tiny
    rotation vector cannot be recovered to better relative accuracy than eps / theta).
    Book: chapters/angular_velocity.md, eq-log-map.

    Parameters: R, array-like of shape (..., 3, 3), a rotation within rotlib.ROTATION_TOL (1e-6).
    Returns: array of shape (..., 3).
    Raises: TypeError / ValueError for bad input, a reflection or a non-orthogonal matrix.

    Example Input/Output:

    >>> import numpy as np
    >>> from rotlib import matrix_to_rotvec, rot_x
    >>> matrix_to_rotvec(rot_x(0.5)).round(12) + 0.0
    array([0.5, 0. , 0. ])
    >>> matrix_to_rotvec(np.diag([-1.0, 1.0, -1.0])).round(12) + 0.0  # half a turn about y
    array([0.        , 3.14159265, 0.        ])
    """
    matrices: FloatArray = _validate.rotation_matrix(R, "matrix_to_rotvec")
    rotvecs: FloatArray = _validate.blockwise(_matrix_to_rotvec_kernel, [(matrices, 2)], [(3,)])[0]
    return rotvecs


def _quat_exp_kernel(q: FloatArray, out: FloatArray, in_range: FloatArray) -> None:
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    cos_phi, sinc_phi = _exp_of_pure(x, y, z)
    scale_w = np.exp(w)
    scale = scale_w * sinc_phi
    out[:, 0], out[:, 1], out[:, 2], out[:, 3] = scale_w * cos_phi, scale * x, scale * y, scale * z
    in_range[:] = (w <= MAX_EXP_ARGUMENT) & (x * x + y * y + z * z <= MAX_ANGLE * MAX_ANGLE)


def quat_exp(q: ArrayLike) -> FloatArray:
    """Quaternion exponential exp(q) = sum q^k / k! of q = [w, u] (any quaternion, scalar-first).

    Formula: exp([w, u]) = e^w [cos|u|, sin|u| u / |u|], with sin|u| / |u| -> 1 at u = 0
    (eq-quat-exp). For a pure quaternion [0, v / 2] this is the rotation quaternion rotvec_to_quat(v).
    Book: chapters/angular_velocity.md, eq-quat-exp.

    Parameters: q, array-like of shape (..., 4); w <= 709 (so that e^w is finite), |u| <= 1e15.
    Returns: array of shape (..., 4).
    Raises: TypeError / ValueError for bad input, a scalar part whose exponential overflows, or a vector
    part longer than 1e15.

    Example Input/Output (exp of [0, pi/4 k] is a quarter turn about z; e^1 for the real quaternion 1):

    >>> import numpy as np
    >>> from rotlib import quat_exp
    >>> quat_exp([0.0, 0.0, 0.0, np.pi / 4]).round(12)
    array([0.70710678, 0.        , 0.        , 0.70710678])
    >>> quat_exp([1.0, 0.0, 0.0, 0.0]).round(12)
    array([2.71828183, 0.        , 0.        , 0.        ])
    """
    quats: FloatArray = _validate.quaternion(q, "quat_exp")
    out: FloatArray
    out, in_range = _validate.blockwise(_quat_exp_kernel, [(quats, 1)], [(4,), ()])
    bad = in_range == 0
    if bad.any():
        index = tuple(int(i) for i in np.argwhere(bad)[0]) if bad.ndim else ()
        where = f" at batch index {index}" if bad.ndim else ""
        w, vector = quats[index][0], quats[index][1:]
        raise ValueError(
            f"quat_exp: q = [w, x, y, z] must have w <= 709 (e^w finite) and |(x, y, z)| <= {MAX_ANGLE:g}; "
            f"got w = {w:.6g}, |(x, y, z)| = {np.hypot.reduce(vector):.3g}{where}"
        )
    return out


def _quat_log_kernel(q: FloatArray, out: FloatArray, sq_norm: FloatArray) -> None:
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    np.add(w * w + x * x, y * y + z * z, out=sq_norm)
    scale = _log_of_vector_part(w, x, y, z)
    out[:, 0] = 0.5 * np.log(sq_norm)
    out[:, 1], out[:, 2], out[:, 3] = scale * x, scale * y, scale * z
    # log of a negative real number -r: [ln r, pi n] for any unit n; rotlib's choice is n = [1, 0, 0]
    negative_real = (x == 0) & (y == 0) & (z == 0) & (w < 0)
    if negative_real.any():
        out[negative_real, 1:] = np.pi * AXIS_AT_ZERO_ANGLE


def quat_log(q: ArrayLike) -> FloatArray:
    """Principal logarithm of a non-zero quaternion q = [w, u] (scalar-first): quat_exp(quat_log(q)) == q.

    Formula: log([w, u]) = [ln|q|, atan2(|u|, w) u / |u|] (eq-quat-log), the vector part of length
    in [0, pi]; at u = 0 it is [ln w, 0, 0, 0] for w > 0 and [ln|w|, pi, 0, 0] for w < 0 (any unit
    axis would do; rotlib takes [1, 0, 0]). For a unit quaternion with w >= 0, 2 * log(q)_vec is the
    rotation vector (quat_to_rotvec); q and -q have different logarithms.
    Book: chapters/angular_velocity.md, eq-quat-log.

    Parameters: q, array-like of shape (..., 4), non-zero.
    Returns: array of shape (..., 4).
    Raises: TypeError / ValueError for bad input; ValueError for a zero quaternion.

    Example Input/Output:

    >>> import numpy as np
    >>> from rotlib import quat_log
    >>> h = np.sqrt(0.5)
    >>> quat_log([h, 0.0, 0.0, h]).round(12) + 0.0  # [0, pi/4 k]
    array([0.        , 0.        , 0.        , 0.78539816])
    >>> quat_log([-2.0, 0.0, 0.0, 0.0]).round(12)  # [ln 2, pi i]
    array([0.69314718, 3.14159265, 0.        , 0.        ])
    """
    quats: FloatArray = _validate.quaternion(q, "quat_log")
    out: FloatArray
    out, sq_norm = _validate.blockwise(_quat_log_kernel, [(quats, 1)], [(4,), ()])
    _validate.check_nonzero(sq_norm, "quat_log", "q", "quaternion")
    return out
