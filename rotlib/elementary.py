"""Elementary rotations about the coordinate axes and the cross-product (skew) matrix.

Conventions: right-handed frames, radians, active rotations (``R @ v`` rotates ``v``
counter-clockwise about the axis when the axis points at the viewer).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate


def _axis_rotation(axis: int, theta: ArrayLike, fn: str) -> NDArray[np.float64]:
    theta = _validate.angle(theta, fn, "theta")
    c, s = np.cos(theta), np.sin(theta)
    j, k = (axis + 1) % 3, (axis + 2) % 3
    R = np.zeros(theta.shape + (3, 3))
    R[..., axis, axis] = 1.0
    R[..., j, j] = c
    R[..., j, k] = -s
    R[..., k, j] = s
    R[..., k, k] = c
    return R


def rot_x(theta: ArrayLike) -> NDArray[np.float64]:
    """Rotation by ``theta`` radians about the x axis.

    Formula: Rx(t) = [[1, 0, 0], [0, cos t, -sin t], [0, sin t, cos t]].
    Book: chapters/rotation_matrices.md, eq-rot-x.

    Parameters: theta, array-like of shape (...), radians.
    Returns: array of shape (..., 3, 3).
    Raises: TypeError for non-numbers, ValueError for NaN/inf.

    Example Input/Output:

    >>> import numpy as np
    >>> from rotlib import rot_x
    >>> rot_x(np.pi / 2).round(12) + 0.0
    array([[ 1.,  0.,  0.],
           [ 0.,  0., -1.],
           [ 0.,  1.,  0.]])
    >>> rot_x([0.1, 0.2, 0.3]).shape
    (3, 3, 3)
    """
    return _axis_rotation(0, theta, "rot_x")


def rot_y(theta: ArrayLike) -> NDArray[np.float64]:
    """Rotation by ``theta`` radians about the y axis.

    Formula: Ry(t) = [[cos t, 0, sin t], [0, 1, 0], [-sin t, 0, cos t]].
    Book: chapters/rotation_matrices.md, eq-rot-y.

    Parameters: theta, array-like of shape (...), radians.
    Returns: array of shape (..., 3, 3).
    Raises: TypeError for non-numbers, ValueError for NaN/inf.

    Example Input/Output:

    >>> import numpy as np
    >>> from rotlib import rot_y
    >>> rot_y(np.pi / 2).round(12) + 0.0
    array([[ 0.,  0.,  1.],
           [ 0.,  1.,  0.],
           [-1.,  0.,  0.]])
    """
    return _axis_rotation(1, theta, "rot_y")


def rot_z(theta: ArrayLike) -> NDArray[np.float64]:
    """Rotation by ``theta`` radians about the z axis.

    Formula: Rz(t) = [[cos t, -sin t, 0], [sin t, cos t, 0], [0, 0, 1]].
    Book: chapters/rotation_matrices.md, eq-rot-z.

    Parameters: theta, array-like of shape (...), radians.
    Returns: array of shape (..., 3, 3).
    Raises: TypeError for non-numbers, ValueError for NaN/inf.

    Example Input/Output:

    >>> import numpy as np
    >>> from rotlib import rot_z
    >>> rot_z(np.pi / 2).round(12) + 0.0
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    >>> (rot_z(np.pi / 2) @ [1.0, 0.0, 0.0]).round(12) + 0.0
    array([0., 1., 0.])
    """
    return _axis_rotation(2, theta, "rot_z")


def skew(v: ArrayLike) -> NDArray[np.float64]:
    """The cross-product matrix [v]x with ``skew(v) @ u == np.cross(v, u)``.

    Formula: [v]x = [[0, -v3, v2], [v3, 0, -v1], [-v2, v1, 0]].
    Book: chapters/axis_angle.md, eq-skew.

    Parameters: v, array-like of shape (..., 3).
    Returns: array of shape (..., 3, 3), antisymmetric.
    Raises: TypeError for non-numbers, ValueError for a wrong shape or NaN/inf.

    Example Input/Output:

    >>> from rotlib import skew
    >>> skew([1.0, 2.0, 3.0])
    array([[ 0., -3.,  2.],
           [ 3.,  0., -1.],
           [-2.,  1.,  0.]])
    """
    v = _validate.vector(v, "skew")
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    K = np.zeros(v.shape[:-1] + (3, 3))
    K[..., 0, 1], K[..., 0, 2] = -z, y
    K[..., 1, 0], K[..., 1, 2] = z, -x
    K[..., 2, 0], K[..., 2, 1] = -y, x
    return K
