"""Rotation matrices: the rotation test, the rotation angle and the geodesic distance."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate
from ._validate import ROTATION_TOL


def is_rotation_matrix(R: ArrayLike, tol: float = 1e-9) -> NDArray[np.bool_]:
    """True where ``R`` is a rotation matrix within ``tol``.

    Test: with the columns c0, c1, c2 of R, the defect
    max(| |c0|^2 - 1 |, | |c1|^2 - 1 |, |c0 . c1|, max|c0 x c1 - c2|) is <= tol. This is
    R^T R = I together with det R = +1 (a reflection has c2 = -(c0 x c1), defect about 2).
    Book: chapters/rotation_matrices.md, eq-orthonormal.

    Parameters: R, array-like of shape (..., 3, 3); tol, float >= 0 (default 1e-9).
    Returns: bool (a numpy bool for one matrix, a bool array of shape (...) for a batch).
    Raises: TypeError for non-numbers, ValueError for a wrong shape, NaN/inf or a negative tol.

    Example Input/Output:

    >>> import numpy as np
    >>> from rotlib import is_rotation_matrix, rot_z
    >>> bool(is_rotation_matrix(rot_z(0.3)))
    True
    >>> bool(is_rotation_matrix(np.diag([1.0, 1.0, -1.0])))  # a reflection
    False
    >>> is_rotation_matrix(np.stack([np.eye(3), 2 * np.eye(3)])).tolist()
    [True, False]
    """
    R = _validate.matrix3(R, "is_rotation_matrix")
    tol = float(_validate.angle(tol, "is_rotation_matrix", "tol"))
    if tol < 0:
        raise ValueError(f"is_rotation_matrix: tol must be >= 0; got {tol}")
    return _validate.rotation_defect(R) <= tol


def _angle_from_matrix(R: NDArray[np.float64]) -> NDArray[np.float64]:
    axial = np.stack(
        [R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]], axis=-1
    )
    sin_angle = 0.5 * np.linalg.norm(axial, axis=-1)
    cos_angle = 0.5 * (R[..., 0, 0] + R[..., 1, 1] + R[..., 2, 2] - 1.0)
    angle: NDArray[np.float64] = np.arctan2(sin_angle, cos_angle)
    return angle


def rotation_angle(R: ArrayLike, tol: float = ROTATION_TOL) -> NDArray[np.float64]:
    """The rotation angle of ``R`` in [0, pi], accurate for tiny angles and near pi.

    Formula: theta = atan2(|vee(R - R^T)| / 2, (tr R - 1) / 2), since R - R^T = 2 sin(theta) [n]x
    and tr R = 1 + 2 cos(theta). Unlike acos((tr R - 1)/2) this keeps full relative accuracy for
    theta ~ 1e-12 and absolute accuracy ~eps near pi.
    Book: chapters/axis_angle.md, eq-angle-from-trace.

    Parameters: R, array-like of shape (..., 3, 3), a rotation within ``tol`` (see is_rotation_matrix).
    Returns: array of shape (...).
    Raises: TypeError / ValueError for bad input or a matrix that is not a rotation within tol.

    Example Input/Output:

    >>> from rotlib import rotation_angle, rot_x
    >>> float(rotation_angle(rot_x(1e-12)))
    1e-12
    >>> float(rotation_angle(rot_x(-2.0)))
    2.0
    """
    R = _validate.rotation_matrix(R, "rotation_angle", tol=tol)
    return _angle_from_matrix(R)


def geodesic_distance(R1: ArrayLike, R2: ArrayLike, tol: float = ROTATION_TOL) -> NDArray[np.float64]:
    """The angle in [0, pi] of the rotation R1^T R2 that takes R1 to R2.

    Formula: ||R1 - R2||_F = 2 sqrt(2) sin(theta / 2), used for theta < pi/2 because the difference
    of two close matrices is computed almost exactly (full relative accuracy for tiny angles);
    for larger angles theta = rotation_angle(R1^T R2). Book: chapters/interpolation.md, eq-geodesic.

    Parameters: R1, R2, array-likes of shape (..., 3, 3) that broadcast, rotations within ``tol``
    (pass a larger tol, e.g. 1e-2, to compare matrices typed to 3 decimals).
    Returns: array of shape (...).
    Raises: TypeError / ValueError for bad input, shapes that do not broadcast, or non-rotations.

    Example Input/Output:

    >>> from rotlib import geodesic_distance, rot_z
    >>> import numpy as np
    >>> round(float(geodesic_distance(rot_z(0.25), rot_z(0.75))), 12)
    0.5
    >>> print(f"{float(geodesic_distance(np.eye(3), rot_z(1e-13))):.12g}")  # acos: 0 or ~1e-8
    1e-13
    """
    R1 = _validate.rotation_matrix(R1, "geodesic_distance", "R1", tol=tol)
    R2 = _validate.rotation_matrix(R2, "geodesic_distance", "R2", tol=tol)
    _validate.batch_shape("geodesic_distance", ("R1", R1, 2), ("R2", R2, 2))
    chord = np.linalg.norm(R1 - R2, axis=(-2, -1)) / (2.0 * np.sqrt(2.0))
    small = 2.0 * np.arcsin(np.minimum(chord, 1.0))
    large = _angle_from_matrix(np.swapaxes(R1, -1, -2) @ R2)
    return np.where(chord < np.sqrt(0.5), small, large)
