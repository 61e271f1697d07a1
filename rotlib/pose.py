"""Poses: rigid transforms as 4x4 homogeneous matrices A_T_B = [[A_R_B, A_t_B], [0 0 0 1]].

A_T_B maps B-coordinates of a point to A-coordinates, p_A = A_R_B p_B + A_t_B, where A_t_B is the
origin of {B} written in {A}. Composition follows the subscripts: A_T_C = A_T_B B_T_C.
Every function checks that its input is a rigid transform: the bottom row is [0, 0, 0, 1] and the
block T[:3, :3] is a rotation, both within rotlib.ROTATION_TOL (1e-6).
"""

from functools import reduce

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate
from ._validate import ROTATION_TOL

FloatArray = NDArray[np.float64]

_BOTTOM_ROW = np.array([0.0, 0.0, 0.0, 1.0])


def _pose(value: ArrayLike, fn: str, name: str = "T") -> FloatArray:
    """``value`` as a float array of rigid transforms (..., 4, 4), or a ValueError saying what is wrong."""
    T: FloatArray = _validate.real_array(value, fn, name, (4, 4), " (4x4 homogeneous rigid transforms)")
    off = np.abs(T[..., 3, :] - _BOTTOM_ROW).max(axis=-1)
    if np.any(off > ROTATION_TOL):
        index = tuple(int(i) for i in np.argwhere(off > ROTATION_TOL)[0]) if off.ndim else ()
        where = f" at batch index {index}" if off.ndim else ""
        raise ValueError(
            f"{fn}: {name} must be a rigid transform with bottom row [0, 0, 0, 1] (within {ROTATION_TOL:g}); "
            f"got bottom row {T[index][3].tolist()}{where}"
        )
    _validate.rotation_matrix(T[..., :3, :3], fn, f"{name}[:3, :3] (the rotation block of {name})")
    return T


def _assemble(R: FloatArray, t: FloatArray) -> FloatArray:
    T = np.zeros(R.shape[:-2] + (4, 4))
    T[..., :3, :3] = R
    T[..., :3, 3] = t
    T[..., 3, 3] = 1.0
    return T


def pose_matrix(R: ArrayLike, t: ArrayLike) -> FloatArray:
    """The 4x4 rigid transform A_T_B = [[A_R_B, A_t_B], [0, 0, 0, 1]] of a rotation and a translation.

    Formula: T = [[R, t], [0^T, 1]], so that T [p; 1] = [R p + t; 1] (eq-pose-matrix).
    Book: chapters/poses.md, eq-pose-matrix.

    Parameters: R, array-like (..., 3, 3), a rotation within rotlib.ROTATION_TOL; t, array-like (..., 3);
    batch shapes broadcast. Returns: array of shape (broadcast batch, 4, 4).
    Raises: TypeError / ValueError for bad input, a non-rotation R, or shapes that do not broadcast.

    Example Input/Output (a quarter turn about z, then a shift by 1 along x):

    >>> import numpy as np
    >>> from rotlib import pose_matrix, rot_z
    >>> pose_matrix(rot_z(np.pi / 2), [1.0, 0.0, 0.0]).round(12) + 0.0
    array([[ 0., -1.,  0.,  1.],
           [ 1.,  0.,  0.,  0.],
           [ 0.,  0.,  1.,  0.],
           [ 0.,  0.,  0.,  1.]])
    """
    rotations: FloatArray = _validate.rotation_matrix(R, "pose_matrix", "R")
    translations: FloatArray = _validate.vector(t, "pose_matrix", "t")
    batch = _validate.batch_shape("pose_matrix", ("R", rotations, 2), ("t", translations, 1))
    return _assemble(np.broadcast_to(rotations, batch + (3, 3)), translations)


def pose_inv(T: ArrayLike) -> FloatArray:
    """Inverse B_T_A of the rigid transform A_T_B.

    Formula: [[R, t], [0, 1]]^-1 = [[R^T, -R^T t], [0, 1]] (eq-pose-inverse): no matrix inversion, and
    not the transpose of T (T is not orthogonal unless t = 0).
    Book: chapters/poses.md, eq-pose-inverse.

    Parameters: T, array-like (..., 4, 4), rigid transforms (bottom row [0, 0, 0, 1], rotation block).
    Returns: array of shape (..., 4, 4).
    Raises: TypeError / ValueError for bad input, a wrong bottom row or a non-rotation block.

    Example Input/Output:

    >>> import numpy as np
    >>> from rotlib import pose_inv, pose_matrix, rot_z
    >>> T = pose_matrix(rot_z(np.pi / 2), [1.0, 2.0, 3.0])
    >>> pose_inv(T).round(12) + 0.0
    array([[ 0.,  1.,  0., -2.],
           [-1.,  0.,  0.,  1.],
           [ 0.,  0.,  1., -3.],
           [ 0.,  0.,  0.,  1.]])
    >>> np.allclose(pose_inv(T) @ T, np.eye(4))
    True
    """
    poses = _pose(T, "pose_inv")
    R_transposed = np.swapaxes(poses[..., :3, :3], -1, -2)
    return _assemble(R_transposed, -np.einsum("...ij,...j->...i", R_transposed, poses[..., :3, 3]))


def pose_compose(*poses: ArrayLike) -> FloatArray:
    """The product of rigid transforms, left to right: pose_compose(A_T_B, B_T_C) == A_T_C.

    Formula: [[R1, t1], [0, 1]] [[R2, t2], [0, 1]] = [[R1 R2, R1 t2 + t1], [0, 1]] (eq-pose-compose);
    with more arguments, ((T1 T2) T3) ... The inner subscripts cancel: A_T_B B_T_C C_T_D = A_T_D.
    Book: chapters/poses.md, eq-pose-compose.

    Parameters: one or more array-likes (..., 4, 4), rigid transforms whose batch shapes broadcast.
    Returns: array of shape (broadcast batch, 4, 4).
    Raises: TypeError without arguments; TypeError / ValueError for bad input (the message names the
    argument by its position), a wrong bottom row, a non-rotation block or shapes that do not broadcast.

    Example Input/Output (two quarter turns about z are a half turn; the shifts add up rotated):

    >>> import numpy as np
    >>> from rotlib import pose_compose, pose_matrix, rot_z
    >>> A_T_B = pose_matrix(rot_z(np.pi / 2), [1.0, 0.0, 0.0])
    >>> B_T_C = pose_matrix(rot_z(np.pi / 2), [1.0, 0.0, 0.0])
    >>> pose_compose(A_T_B, B_T_C).round(12) + 0.0
    array([[-1.,  0.,  0.,  1.],
           [ 0., -1.,  0.,  1.],
           [ 0.,  0.,  1.,  0.],
           [ 0.,  0.,  0.,  1.]])
    """
    if not poses:
        raise TypeError("pose_compose: needs at least one rigid transform (4x4 array); got none")
    names = [f"T{i + 1}" for i in range(len(poses))]
    checked = [_pose(T, "pose_compose", name) for T, name in zip(poses, names)]
    _validate.batch_shape("pose_compose", *((name, T, 2) for name, T in zip(names, checked)))
    # the 4x4 product is exactly the block formula: the bottom row [0 0 0 1] contributes exact 0s and 1s
    return reduce(np.matmul, checked[1:], checked[0] + 0.0)


def _transform_points_kernel(T: FloatArray, p: FloatArray, out: FloatArray) -> None:
    x, y, z = p[:, 0], p[:, 1], p[:, 2]
    for i in range(3):
        out[:, i] = T[:, i, 0] * x + T[:, i, 1] * y + T[:, i, 2] * z + T[:, i, 3]


def transform_points(T: ArrayLike, p: ArrayLike) -> FloatArray:
    """The points p (B-coordinates) in A-coordinates: A_p = A_R_B B_p + A_t_B.

    Formula: [A_p; 1] = A_T_B [B_p; 1] (eq-pose-matrix). For a direction (a difference of two points, a
    velocity, an axis) use the rotation block alone, T[:3, :3] @ d: directions do not translate.
    Book: chapters/poses.md, eq-transform-points.

    Parameters: T, array-like (..., 4, 4), rigid transforms; p, array-like (..., 3); batch shapes broadcast.
    Returns: array of shape (broadcast batch, 3).
    Raises: TypeError / ValueError for bad input, a wrong bottom row, a non-rotation block or shapes that
    do not broadcast.

    Example Input/Output:

    >>> import numpy as np
    >>> from rotlib import pose_matrix, rot_z, transform_points
    >>> T = pose_matrix(rot_z(np.pi / 2), [1.0, 0.0, 0.0])
    >>> transform_points(T, [[1.0, 0.0, 0.0], [0.0, 0.0, 2.0]]).round(12) + 0.0
    array([[1., 1., 0.],
           [1., 0., 2.]])
    """
    poses = _pose(T, "transform_points")
    points: FloatArray = _validate.vector(p, "transform_points", "p")
    _validate.batch_shape("transform_points", ("T", poses, 2), ("p", points, 1))
    moved: FloatArray = _validate.blockwise(_transform_points_kernel, [(poses, 2), (points, 1)], [(3,)])[0]
    return moved
