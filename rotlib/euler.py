"""Euler angles: all 12 axis sequences, intrinsic (uppercase) and extrinsic (lowercase).

Convention (the same as scipy's Rotation.from_euler): "ZYX" (intrinsic, rotating axes) with angles
(a, b, c) is Rz(a) Ry(b) Rx(c); "zyx" (extrinsic, fixed axes) with angles (a, b, c) is
Rx(c) Ry(b) Rz(a), i.e. the angles are applied in the order written, about the fixed axes.
So extrinsic "xyz" equals intrinsic "ZYX" with the angles reversed.

Method: every sequence is reduced to one of two canonical ones, Tait-Bryan "XYZ" or proper "XYX",
by relabelling the axes with a permutation matrix P (R = P M P^T). A cyclic relabelling is a
rotation; an odd one is a reflection and flips the sign of all three angles.
"""

from __future__ import annotations

import warnings

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate


class GimbalLockWarning(UserWarning):
    """matrix_to_euler met an exact singularity, where only a sum or difference of angles is fixed."""


_AXES = {"X": 0, "Y": 1, "Z": 2}


def _parse_seq(seq: str, fn: str) -> tuple[tuple[int, int, int], float, bool, bool]:
    """(permutation p, parity sign s, proper?, extrinsic?) of an Euler sequence string."""
    expected = (
        "three axis letters, all uppercase (intrinsic) like 'ZYX' or all lowercase (extrinsic) "
        "like 'zyx', with no axis repeated twice in a row"
    )
    if not isinstance(seq, str):
        raise TypeError(f"{fn}: seq must be a string of {expected}; got {type(seq).__name__} {seq!r}")
    if len(seq) != 3:
        raise ValueError(f"{fn}: seq must be {expected}; got {seq!r} ({len(seq)} characters)")
    if not (set(seq) <= set("XYZ") or set(seq) <= set("xyz")):
        mixed = set(seq) <= set("XYZxyz")
        reason = "mixes uppercase (intrinsic) and lowercase (extrinsic)" if mixed else "has letters other than x, y, z"
        raise ValueError(f"{fn}: seq must be {expected}; got {seq!r}, which {reason}")
    if seq[0] == seq[1] or seq[1] == seq[2]:
        raise ValueError(f"{fn}: seq must be {expected}; got {seq!r}, which repeats an axis twice in a row")
    extrinsic = seq.islower()
    first, second, third = (_AXES[letter] for letter in (seq.upper()[::-1] if extrinsic else seq))
    proper = first == third
    if proper:
        third = 3 - first - second
    sign = 1.0 if (second - first) % 3 == 1 else -1.0
    return (first, second, third), sign, proper, extrinsic


def _intrinsic_angles(angles: NDArray[np.float64], extrinsic: bool) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    a, b, c = angles[..., 0], angles[..., 1], angles[..., 2]
    return (c, b, a) if extrinsic else (a, b, c)


def euler_to_matrix(angles: ArrayLike, seq: str) -> NDArray[np.float64]:
    """Rotation matrix of Euler angles ``angles`` = (a, b, c) for the axis sequence ``seq``.

    Formula: intrinsic "ABC": R = R_A(a) R_B(b) R_C(c); extrinsic "abc": R = R_C(c) R_B(b) R_A(a).
    For example "ZYX" gives Rz(a) Ry(b) Rx(c) (yaw-pitch-roll) and "ZYZ" gives Rz(a) Ry(b) Rz(c).
    Evaluated in closed form (no matrix products): the canonical Rx(a) Ry(b) Rz(c) or
    Rx(a) Ry(b) Rx(c) with the axes relabelled.
    Book: chapters/euler_angles.md, eq-euler-zyx and eq-euler-zyz.

    Parameters: angles, array-like of shape (..., 3), radians; seq, one of the 12 sequences
    (XYZ, XZY, YXZ, YZX, ZXY, ZYX, XYX, XZX, YXY, YZY, ZXZ, ZYZ) in upper or lower case.
    Returns: array of shape (..., 3, 3).
    Raises: TypeError / ValueError for bad angles or a malformed sequence ("XXY", "ZyX", "XY").

    Example Input/Output (yaw 90 degrees, then pitch 90 degrees about the new y axis):

    >>> import numpy as np
    >>> from rotlib import euler_to_matrix, rot_y, rot_z
    >>> R = euler_to_matrix([np.pi / 2, np.pi / 2, 0.0], "ZYX")
    >>> R.round(12) + 0.0
    array([[ 0., -1.,  0.],
           [ 0.,  0.,  1.],
           [-1.,  0.,  0.]])
    >>> bool(np.allclose(R, rot_z(np.pi / 2) @ rot_y(np.pi / 2)))
    True
    >>> bool(np.allclose(euler_to_matrix([0.1, 0.2, 0.3], "xyz"), euler_to_matrix([0.3, 0.2, 0.1], "ZYX")))
    True
    """
    perm, sign, proper, extrinsic = _parse_seq(seq, "euler_to_matrix")
    angles = _validate.real_array(angles, "euler_to_matrix", "angles", (3,), " of Euler angles in radians")

    def kernel(angles: NDArray[np.float64], R: NDArray[np.float64]) -> None:
        a, b, c = _intrinsic_angles(angles, extrinsic)
        sa, ca = sign * np.sin(a), np.cos(a)
        sb, cb = sign * np.sin(b), np.cos(b)
        sc, cc = sign * np.sin(c), np.cos(c)
        if proper:  # Rx(a) Ry(b) Rx(c)
            cb_sc, cb_cc = cb * sc, cb * cc
            M = [
                [cb, sb * sc, sb * cc],
                [sa * sb, ca * cc - sa * cb_sc, -ca * sc - sa * cb_cc],
                [-ca * sb, sa * cc + ca * cb_sc, ca * cb_cc - sa * sc],
            ]
        else:  # Rx(a) Ry(b) Rz(c)
            sb_cc, sb_sc = sb * cc, sb * sc
            M = [
                [cb * cc, -cb * sc, sb],
                [sa * sb_cc + ca * sc, ca * cc - sa * sb_sc, -sa * cb],
                [sa * sc - ca * sb_cc, ca * sb_sc + sa * cc, ca * cb],
            ]
        for m in range(3):
            for n in range(3):
                R[:, perm[m], perm[n]] = M[m][n]

    return _validate.blockwise(kernel, [(angles, 1)], [(3, 3)])[0]


def _wrap(angle: NDArray[np.float64]) -> NDArray[np.float64]:
    """Map an angle in (-3 pi, 3 pi] to (-pi, pi]."""
    angle = np.where(angle > np.pi, angle - 2.0 * np.pi, angle)
    return np.where(angle <= -np.pi, angle + 2.0 * np.pi, angle)


def matrix_to_euler(R: ArrayLike, seq: str) -> NDArray[np.float64]:
    """Euler angles (a, b, c) with euler_to_matrix((a, b, c), seq) == R.

    Ranges: a and c in (-pi, pi]; b in [-pi/2, pi/2] for Tait-Bryan sequences (all axes
    different) and in [0, pi] for proper Euler sequences (first axis = last axis).

    Method, accurate at and near gimbal lock: in the canonical frame (see the module docstring)
    the middle angle is b = atan2(sin b, cos b) with both parts read off well-conditioned entries
    (the smaller one as a hypot), never acos/asin. The last angle of ``seq`` (as written) is read
    off the two entries proportional to cos b (Tait-Bryan) or sin b (proper); the other outer
    angle follows from the sum or difference of the outer angles, read off the 2x2 block where it
    is multiplied by (1 + |sin b|) or (1 + |cos b|) >= 1. Close to the singularity the last angle
    is then poorly determined, but its error cancels in R, which is rebuilt to ~machine precision.
    No angle is snapped to 0 inside a tolerance window.

    Exact singularity (the entries that fix the last angle are exactly 0): only a + c (or a - c)
    is determined; rotlib sets the last angle of ``seq`` to 0 and warns with GimbalLockWarning
    (once per call).
    Book: chapters/euler_angles.md, eq-euler-from-matrix; chapters/gimbal_lock.md.

    Parameters: R, array-like (..., 3, 3), a rotation within rotlib.ROTATION_TOL (1e-6);
    seq, as in euler_to_matrix.
    Returns: array of shape (..., 3).
    Raises: TypeError / ValueError for bad input, a non-rotation or a malformed sequence.

    Example Input/Output:

    >>> import numpy as np
    >>> from rotlib import euler_to_matrix, matrix_to_euler
    >>> matrix_to_euler(euler_to_matrix([0.1, -0.2, 0.3], "ZYX"), "ZYX").round(12)
    array([ 0.1, -0.2,  0.3])
    >>> matrix_to_euler(euler_to_matrix([0.1, 0.2, 0.3], "zxz"), "zxz").round(12)
    array([0.1, 0.2, 0.3])
    >>> import warnings
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     angles = matrix_to_euler([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]], "XYZ")
    >>> angles.round(12) + 0.0, caught[0].category.__name__
    (array([0.        , 1.57079633, 0.        ]), 'GimbalLockWarning')
    """
    perm, sign, proper, extrinsic = _parse_seq(seq, "matrix_to_euler")
    R = _validate.rotation_matrix(R, "matrix_to_euler")

    def kernel(R: NDArray[np.float64], out: NDArray[np.float64], singular: NDArray[np.float64]) -> None:
        def M(m: int, n: int) -> NDArray[np.float64]:
            return R[:, perm[m], perm[n]]

        # The "direct" outer angle is the last one as written: c (intrinsic) or a (extrinsic).
        if proper:
            if extrinsic:
                direct_y, direct_x = M(1, 0), -sign * M(2, 0)
            else:
                direct_y, direct_x = M(0, 1), sign * M(0, 2)
            middle = np.arctan2(np.hypot(direct_y, direct_x), M(0, 0))
            use_sum = M(0, 0) >= 0
            angle_sum = np.arctan2(sign * (M(2, 1) - M(1, 2)), M(1, 1) + M(2, 2))
            angle_diff = np.arctan2(sign * (M(2, 1) + M(1, 2)), M(1, 1) - M(2, 2))
        else:
            if extrinsic:
                direct_y, direct_x = -sign * M(1, 2), M(2, 2)
            else:
                direct_y, direct_x = -sign * M(0, 1), M(0, 0)
            middle = np.arctan2(sign * M(0, 2), np.hypot(direct_y, direct_x))
            use_sum = M(0, 2) >= 0
            angle_sum = np.arctan2(sign * (M(1, 0) + M(2, 1)), M(1, 1) - M(2, 0))
            angle_diff = np.arctan2(sign * (M(2, 1) - M(1, 0)), M(1, 1) + M(2, 0))
        is_singular = (direct_y == 0) & (direct_x == 0)
        direct = np.where(is_singular, 0.0, _wrap(np.arctan2(direct_y, direct_x)))  # atan2(-0.0, -1) = -pi
        if extrinsic:  # direct = a; c from a + c or a - c
            other = _wrap(np.where(use_sum, angle_sum - direct, direct - angle_diff))
            a, c = direct, other
        else:  # direct = c; a from a + c or a - c
            other = _wrap(np.where(use_sum, angle_sum - direct, angle_diff + direct))
            a, c = other, direct
        # Extrinsic angles are returned in the order written, i.e. the intrinsic order reversed.
        out[:, 0], out[:, 1], out[:, 2] = (c, middle, a) if extrinsic else (a, middle, c)
        singular[:] = is_singular

    angles, singular = _validate.blockwise(kernel, [(R, 2)], [(3,), ()])
    count = int(np.count_nonzero(singular))
    if count:
        warnings.warn(
            f"matrix_to_euler: {count} matrix(es) at exact gimbal lock for seq {seq!r}: only the sum "
            "or difference of the outer angles is determined; the last angle of the sequence was set "
            "to 0 (an arbitrary split)",
            GimbalLockWarning,
            stacklevel=2,
        )
    return angles
