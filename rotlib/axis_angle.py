"""Axis-angle: Rodrigues' formula and the conversions to and from quaternions and matrices.

The axis may have any non-zero length (it is normalized); a zero axis raises ValueError.
Conversions *to* axis-angle return a unit axis and an angle in [0, pi]; at angle 0 the axis is
undetermined and rotlib returns [1, 0, 0].
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate
from .quaternion import _canonical_sign, _quat_of_rotation, _rotation_from_components

#: The axis returned by quat_to_axis_angle / matrix_to_axis_angle for the identity rotation.
AXIS_AT_ZERO_ANGLE = np.array([1.0, 0.0, 0.0])


def _half_angle_sin_cos(angle: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(sin(angle / 2), cos(angle / 2)) from t = tan(angle / 4).

    sin(2u) = 2t / (1 + t^2) and cos(2u) = (1 - t)(1 + t) / (1 + t^2) with u = angle / 4 are exact
    identities (finite t for every finite float angle); numpy's vectorized tan is several times
    faster than sin plus cos, and (1 - t)(1 + t) keeps cos accurate near angle = pi.
    """
    t = np.tan(0.25 * angle)
    inv = 1.0 / (1.0 + t * t)
    return 2.0 * t * inv, (1.0 - t) * (1.0 + t) * inv


def _rodrigues_coefficients(angle: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(sin(angle), 1 - cos(angle)), the latter as 2 sin^2(angle / 2): no cancellation near 0."""
    sin_half, cos_half = _half_angle_sin_cos(angle)
    return 2.0 * sin_half * cos_half, 2.0 * sin_half * sin_half


def _axis_and_angle(axis: ArrayLike, angle: ArrayLike, fn: str) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    axis = _validate.unit_axis(axis, fn)
    angle = _validate.angle(angle, fn)
    _validate.batch_shape(fn, ("axis", axis, 1), ("angle", angle, 0))
    return axis, angle


def axis_angle_to_quat(axis: ArrayLike, angle: ArrayLike) -> NDArray[np.float64]:
    """Unit quaternion of the rotation by ``angle`` about ``axis``.

    Formula: q = [cos(angle / 2), sin(angle / 2) n] with n = axis / |axis|.
    (An angle in (pi, 2 pi) gives w < 0; -q is the same rotation.)
    Book: chapters/axis_angle.md, eq-axis-angle-to-quat.

    Parameters: axis, array-like (..., 3), non-zero; angle, array-like (...), radians; batch
    shapes broadcast. Returns: array of shape (broadcast batch, 4).
    Raises: TypeError / ValueError for bad input, a zero axis, or shapes that do not broadcast.

    Example Input/Output:

    >>> import numpy as np
    >>> from rotlib import axis_angle_to_quat
    >>> axis_angle_to_quat([0.0, 0.0, 2.0], np.pi / 2).round(12)
    array([0.70710678, 0.        , 0.        , 0.70710678])
    """
    axis, angle = _axis_and_angle(axis, angle, "axis_angle_to_quat")
    sin_half, cos_half = _half_angle_sin_cos(angle)
    vector = sin_half[..., None] * axis
    w = np.broadcast_to(cos_half[..., None], vector.shape[:-1] + (1,))
    return np.concatenate([w, vector], axis=-1)


def quat_to_axis_angle(q: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(axis, angle) of the rotation of the quaternion q; angle in [0, pi], unit axis.

    Formula: after normalizing and flipping to w >= 0, angle = 2 atan2(|q_vec|, w) (accurate at 0
    and at pi, unlike 2 acos(w)) and axis = q_vec / |q_vec|; at angle 0, axis = [1, 0, 0].
    At angle pi (w = 0) the sign of the axis follows matrix_to_quat's rule (first non-zero > 0).
    Book: chapters/axis_angle.md, eq-quat-to-axis-angle.

    Parameters: q, array-like of shape (..., 4), non-zero.
    Returns: (axis of shape (..., 3), angle of shape (...)).
    Raises: TypeError / ValueError for bad input; ValueError for a zero quaternion.

    Example Input/Output:

    >>> import numpy as np
    >>> from rotlib import quat_to_axis_angle
    >>> axis, angle = quat_to_axis_angle([np.cos(0.5), 0.0, np.sin(0.5), 0.0])
    >>> axis, float(angle)
    (array([0., 1., 0.]), 1.0)
    >>> axis, angle = quat_to_axis_angle([1.0, 0.0, 0.0, 0.0])
    >>> axis, float(angle)
    (array([1., 0., 0.]), 0.0)
    """
    q, sq_norm = _validate.nonzero_quaternion(q, "quat_to_axis_angle")
    q = _canonical_sign(q / np.sqrt(sq_norm)[..., None])
    vector = q[..., 1:]
    sin_half = np.linalg.norm(vector, axis=-1)
    angle = 2.0 * np.arctan2(sin_half, q[..., 0])
    zero = sin_half == 0
    axis = np.where(zero[..., None], AXIS_AT_ZERO_ANGLE, vector / np.where(zero, 1.0, sin_half)[..., None])
    return axis, angle


def axis_angle_to_matrix(axis: ArrayLike, angle: ArrayLike) -> NDArray[np.float64]:
    """Rotation matrix of the rotation by ``angle`` about ``axis`` (Rodrigues' formula).

    Formula: R = I + sin(t) [n]x + (1 - cos t) [n]x^2 = cos(t) I + sin(t) [n]x + (1 - cos t) n n^T.
    Evaluated as the quaternion quadratic form of [cos(t/2), sin(t/2) n] (see quat_to_matrix), the
    same matrix with about half the round-off of the direct sum, and no cancellation for tiny t.
    Book: chapters/axis_angle.md, eq-rodrigues-matrix.

    Parameters: axis, array-like (..., 3), non-zero; angle, array-like (...), radians; batch
    shapes broadcast. Returns: array of shape (broadcast batch, 3, 3).
    Raises: TypeError / ValueError for bad input, a zero axis, or shapes that do not broadcast.

    Example Input/Output:

    >>> import numpy as np
    >>> from rotlib import axis_angle_to_matrix
    >>> axis_angle_to_matrix([0.0, 0.0, 1.0], np.pi / 2).round(12) + 0.0
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    """
    axis = _validate.vector(axis, "axis_angle_to_matrix", "axis")
    angle = _validate.angle(angle, "axis_angle_to_matrix")
    _validate.batch_shape("axis_angle_to_matrix", ("axis", axis, 1), ("angle", angle, 0))
    R, sq_norm = _validate.blockwise(_axis_angle_to_matrix_kernel, [(axis, 1), (angle, 0)], [(3, 3), ()])
    _validate.check_nonzero(sq_norm, "axis_angle_to_matrix", "axis", "axis vector")
    return R


def _axis_angle_to_matrix_kernel(axis: NDArray[np.float64], angle: NDArray[np.float64], R: NDArray[np.float64], sq_norm: NDArray[np.float64]) -> None:
    x, y, z = axis[:, 0], axis[:, 1], axis[:, 2]
    np.add(x * x + y * y, z * z, out=sq_norm)
    sin_half, cos_half = _half_angle_sin_cos(angle)
    scale = sin_half / np.sqrt(sq_norm)
    # the quaternion [cos(t/2), sin(t/2) n]: w = 1 exactly at t = 0, so that R = I exactly
    _rotation_from_components(cos_half, scale * x, scale * y, scale * z, R, np.empty(len(angle)))


def matrix_to_axis_angle(R: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(axis, angle) of the rotation matrix R; angle in [0, pi], unit axis, [1, 0, 0] at angle 0.

    Method: matrix_to_quat (Shepperd/Markley branch selection, robust at and near pi), then
    quat_to_axis_angle. Book: chapters/axis_angle.md, eq-axis-from-matrix.

    Parameters: R, array-like (..., 3, 3), a rotation within rotlib.ROTATION_TOL (1e-6).
    Returns: (axis of shape (..., 3), angle of shape (...)).
    Raises: TypeError / ValueError for bad input, a reflection or a non-orthogonal matrix.

    Example Input/Output:

    >>> import numpy as np
    >>> from rotlib import matrix_to_axis_angle, rot_y
    >>> axis, angle = matrix_to_axis_angle(rot_y(-0.5))
    >>> axis.round(12) + 0.0, float(angle.round(12))
    (array([ 0., -1.,  0.]), 0.5)
    """
    return quat_to_axis_angle(_quat_of_rotation(_validate.rotation_matrix(R, "matrix_to_axis_angle")))


def rodrigues(v: ArrayLike, axis: ArrayLike, angle: ArrayLike) -> NDArray[np.float64]:
    """Rotate the vectors v by ``angle`` about ``axis`` (Rodrigues' rotation formula).

    Formula: v' = cos(t) v + sin(t) (n x v) + (1 - cos t) (n . v) n, with n = axis / |axis|.
    Book: chapters/axis_angle.md, eq-rodrigues.

    Parameters: v, array-like (..., 3); axis, array-like (..., 3), non-zero; angle, array-like
    (...), radians; all batch shapes broadcast. Returns: array of shape (broadcast batch, 3).
    Raises: TypeError / ValueError for bad input, a zero axis, or shapes that do not broadcast.

    Example Input/Output:

    >>> import numpy as np
    >>> from rotlib import rodrigues
    >>> rodrigues([1.0, 0.0, 0.0], [0.0, 0.0, 1.0], np.pi / 2).round(12) + 0.0
    array([0., 1., 0.])
    """
    v = _validate.vector(v, "rodrigues", "v")
    axis, angle = _axis_and_angle(axis, angle, "rodrigues")
    _validate.batch_shape("rodrigues", ("v", v, 1), ("axis", axis, 1), ("angle", angle, 0))
    s, c1 = _rodrigues_coefficients(angle[..., None])
    along = np.sum(axis * v, axis=-1, keepdims=True)
    rotated: NDArray[np.float64] = v - c1 * v + s * np.cross(axis, v) + c1 * along * axis
    return rotated
