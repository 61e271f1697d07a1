"""Smooth interpolation through several key orientations: squad (Shoemake 1987).

Piecewise slerp through keys q_0, ..., q_{n-1} turns at constant angular velocity inside each segment,
and the velocity jumps at every key where the direction or speed changes. Squad replaces each segment
by a spherical version of a cubic Bezier curve whose inner control points s_k are chosen so that the
angular velocity is continuous at the keys.
"""
from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate
from .quaternion import quat_mul
from .rotvec import quat_exp, quat_log


def _pure_log(q: NDArray[np.float64]) -> NDArray[np.float64]:
    """quat_log of unit quaternions with the scalar part (ln |q| = round-off) set to 0."""
    log = quat_log(q)
    log[..., 0] = 0.0
    return log


def squad_controls(keys: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The keys, normalized and sign-aligned, and squad's inner control points s_k.

    Formula: each key is flipped to -q_k where q_{k-1} . q_k < 0 (the same orientation, the short
    way), then s_k = q_k exp(-(log(q_k^* q_{k+1}) + log(q_k^* q_{k-1})) / 4) for 0 < k < n - 1 and
    s_0 = q_0, s_{n-1} = q_{n-1}. Book: chapters/averaging.md, eq-squad-controls.

    Parameters: keys, array-like of shape (n, 4), non-zero quaternions [w, x, y, z], n >= 2.
    Returns: (aligned keys, controls), both of shape (n, 4), unit quaternions.
    Raises: TypeError / ValueError for bad input, fewer than two keys, or zero quaternions.

    Example Input/Output (keys about one axis at equal steps: the controls are the keys):

    >>> import numpy as np
    >>> from rotlib import axis_angle_to_quat
    >>> from rotlib.spline import squad_controls
    >>> keys = axis_angle_to_quat([0, 0, 1], [0.0, 0.5, 1.0])
    >>> aligned, controls = squad_controls(keys)
    >>> bool(np.allclose(controls, keys))
    True
    """
    fn = "squad"
    q, sq_norm = _validate.nonzero_quaternion(keys, fn, "keys")
    if q.ndim != 2 or q.shape[0] < 2:
        raise ValueError(f"{fn}: keys must be a list of at least two quaternions, shape (n, 4) with n >= 2; "
                         f"got shape {q.shape}")
    q = q / np.sqrt(sq_norm)[:, None]
    signs = np.ones(len(q))
    dots = np.einsum("ij,ij->i", q[:-1], q[1:])
    signs[1:] = np.cumprod(np.where(dots < 0, -1.0, 1.0))
    q = q * signs[:, None]
    controls = q.copy()
    if len(q) > 2:
        inner, conj = q[1:-1], q[1:-1] * np.array([1.0, -1.0, -1.0, -1.0])
        tangent = _pure_log(quat_mul(conj, q[2:])) + _pure_log(quat_mul(conj, q[:-2]))
        controls[1:-1] = quat_mul(inner, quat_exp(-0.25 * tangent))
    return q, controls


def squad(keys: ArrayLike, t: ArrayLike) -> NDArray[np.float64]:
    """Squad through the key orientations ``keys[k]``, reached at t = k: a smooth path for t in [0, n - 1].

    Formula: on segment i (i <= t <= i + 1, u = t - i),
    squad(t) = slerp(slerp(q_i, q_{i+1}, u), slerp(s_i, s_{i+1}, u), 2 u (1 - u)) with the aligned
    keys q_k and controls s_k of ``squad_controls``. It passes through every key, and its angular
    velocity is continuous at the interior keys (both one-sided derivatives equal q_k (L+ - L-) / 2
    with L+ = log(q_k^* q_{k+1}), L- = log(q_k^* q_{k-1})). At the two end keys, s = q.
    Book: chapters/averaging.md, eq-squad.

    Parameters: keys, array-like (n, 4), non-zero quaternions, n >= 2; t, array-like (...) of
    parameters in [0, n - 1] (key k at t = k).
    Returns: unit quaternions of shape (..., 4).
    Raises: TypeError / ValueError for bad input, fewer than two keys, zero quaternions, or t outside
    [0, n - 1].

    Example Input/Output (the keys are reached; about one axis squad blends the angles: at t = 1.5
    it is 0.5 * 0.7 (halfway 0.4 -> 1.0) + 0.5 * 0.675 (halfway between the controls 0.35 and 1.0)):

    >>> import numpy as np
    >>> from rotlib import squad, axis_angle_to_quat, quat_to_axis_angle
    >>> keys = axis_angle_to_quat([0, 0, 1], [0.0, 0.4, 1.0])
    >>> bool(np.allclose(squad(keys, [0.0, 1.0, 2.0]), keys))
    True
    >>> axis, angle = quat_to_axis_angle(squad(keys, 1.5))
    >>> axis.round(12) + 0.0, round(float(angle), 4)
    (array([0., 0., 1.]), 0.6875)
    """
    q, controls = squad_controls(keys)
    t = _validate.real_array(t, "squad", "t", (), " (parameters in [0, n - 1])")
    last = len(q) - 1
    if np.any((t < 0) | (t > last)):
        bad = t[(t < 0) | (t > last)].flat[0]
        raise ValueError(f"squad: t must lie in [0, {last}] (key k is reached at t = k); got {bad}")
    segment = np.minimum(np.floor(t).astype(np.intp), last - 1)
    starts, ends, arcs = _segments(q, controls)
    return _validate.blockwise(_squad_kernel(starts, ends, arcs), [(segment.astype(float), 0), (t - segment, 0)],
                               [(4,)])[0]


def _arc(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """The angle between unit 4-vectors, 2 atan2(|a - b|, |a + b|) (accurate when they are close)."""
    arc: NDArray[np.float64] = 2.0 * np.arctan2(np.linalg.norm(a - b, axis=-1), np.linalg.norm(a + b, axis=-1))
    return arc


def _segments(q: NDArray[np.float64],
              controls: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Per segment i: starts (q_i, s_i), ends (q_{i+1}, s_{i+1}) (the control flipped if s_i . s_{i+1} < 0)
    and the arcs between them, shapes (n-1, 2, 4), (n-1, 2, 4), (n-1, 2)."""
    starts = np.stack([q[:-1], controls[:-1]], axis=1)
    ends = np.stack([q[1:], controls[1:]], axis=1)
    flip = np.einsum("ij,ij->i", controls[:-1], controls[1:]) < 0
    ends[flip, 1] *= -1.0
    return starts, ends, _arc(starts, ends)


def _slerp_weights(t: NDArray[np.float64], arc: NDArray[np.float64]) -> NDArray[np.float64]:
    """sin(t arc) / sin(arc), with its Taylor series t (1 + (1 - t^2) arc^2 / 6) for tiny arcs."""
    tiny = arc < 1e-4
    safe = np.where(tiny, 1.0, arc)
    return np.where(tiny, t * (1.0 + (1.0 - t * t) * arc * arc / 6.0), np.sin(t * safe) / np.sin(safe))


def _squad_kernel(starts: NDArray[np.float64], ends: NDArray[np.float64],
                  arcs: NDArray[np.float64]) -> Callable[[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]], None]:
    """The blockwise kernel of squad for fixed segments: out[:] = squad at (segment, u).

    The two inner slerps use the per-segment arcs (computed once); the outer slerp between their
    results is the weighted sum of eq-slerp with the Taylor series for tiny arcs.
    """

    def kernel(segment_float: NDArray[np.float64], u: NDArray[np.float64], out: NDArray[np.float64]) -> None:
        segment = segment_float.astype(np.intp)
        arc = arcs[segment]
        u_col, v_col = u[:, None], (1.0 - u)[:, None]
        both = (_slerp_weights(v_col, arc)[:, :, None] * starts[segment]
                + _slerp_weights(u_col, arc)[:, :, None] * ends[segment])
        a, b = both[:, 0], both[:, 1]  # slerp(q_i, q_i+1, u) and slerp(s_i, s_i+1, u)
        b = np.where(np.einsum("ij,ij->i", a, b)[:, None] < 0, -b, b)
        outer_arc = _arc(a, b)
        h = 2.0 * u * (1.0 - u)
        mixed = _slerp_weights(1.0 - h, outer_arc)[:, None] * a + _slerp_weights(h, outer_arc)[:, None] * b
        out[:] = mixed / np.linalg.norm(mixed, axis=1, keepdims=True)

    return kernel
