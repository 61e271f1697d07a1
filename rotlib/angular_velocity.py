"""Angular velocity: integrating a rate signal (a gyroscope) into an orientation.

A body turning at the angular velocity omega has R' = [omega]x R when omega is written in the world
frame, and R' = R [omega_B]x when omega_B is written in the body frame (what a gyroscope strapped to
the body measures); omega = R omega_B. For quaternions, q' = 1/2 [0, omega] q = 1/2 q [0, omega_B].
The orientation is A_R_B with A = world, B = body (it maps body coordinates to world coordinates).
"""

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate
from .elementary import skew
from .quaternion import _quat_mul_kernel
from .rotvec import rotvec_to_matrix, rotvec_to_quat

FloatArray = NDArray[np.float64]

FRAMES = ("world", "body")
METHODS = ("exp", "euler")


def _choice(value: object, allowed: tuple[str, ...], fn: str, name: str) -> str:
    if not isinstance(value, str) or value not in allowed:
        options = " or ".join(repr(a) for a in allowed)
        raise ValueError(f"{fn}: {name} must be {options}; got {value!r}")
    return value


def _orientation(value: ArrayLike, fn: str) -> tuple[FloatArray, bool]:
    """(orientation array, is_matrix): a non-zero quaternion (..., 4) or a rotation matrix (..., 3, 3)."""
    what = " (a quaternion [w, x, y, z] of shape (..., 4) or a rotation matrix of shape (..., 3, 3))"
    arr: FloatArray = _validate.real_array(value, fn, "q0", (), what)
    if arr.ndim >= 2 and arr.shape[-2:] == (3, 3):
        rotations: FloatArray = _validate.rotation_matrix(arr, fn, "q0")
        return rotations, True
    if arr.ndim == 0 or arr.shape[-1] != 4:
        raise ValueError(f"{fn}: q0 must be a quaternion of shape (..., 4) or a rotation matrix of shape "
                         f"(..., 3, 3); got shape {arr.shape}")
    q, sq_norm = _validate.nonzero_quaternion(arr, fn, "q0")
    unit: FloatArray = q / np.sqrt(sq_norm)[..., None]
    return unit, False


def _steps(omega: ArrayLike, dt: ArrayLike, fn: str) -> tuple[FloatArray, FloatArray]:
    """omega (..., n, 3) and dt broadcast to (..., n), dt > 0."""
    omega_arr = _validate.real_array(omega, fn, "omega", (3,), " (angular velocities in rad/s, one per step)")
    if omega_arr.ndim < 2:
        raise ValueError(
            f"{fn}: omega must be an array of shape (..., n, 3), one angular velocity per time step; got shape "
            f"{omega_arr.shape} (for a single step pass [[wx, wy, wz]])"
        )
    dt_arr = _validate.real_array(dt, fn, "dt", (), " (time steps in seconds)")
    if np.any(dt_arr <= 0):
        raise ValueError(f"{fn}: dt must be > 0 (seconds per step); got {dt_arr[dt_arr <= 0].flat[0]!r}")
    _validate.batch_shape(fn, ("omega", omega_arr, 1), ("dt", dt_arr, 0))
    return omega_arr, dt_arr


def _gram_schmidt(R: FloatArray) -> FloatArray:
    """The rotation whose first column is R's first column normalized, the second in the plane of the first two."""
    c0 = R[..., :, 0] / np.linalg.norm(R[..., :, 0], axis=-1, keepdims=True)
    c1 = R[..., :, 1] - np.sum(c0 * R[..., :, 1], axis=-1, keepdims=True) * c0
    c1 = c1 / np.linalg.norm(c1, axis=-1, keepdims=True)
    return np.stack([c0, c1, np.cross(c0, c1)], axis=-1)


def integrate_angular_velocity(
    q0: ArrayLike,
    omega: ArrayLike,
    dt: ArrayLike,
    frame: str = "world",
    method: str = "exp",
    renormalize: bool = False,
) -> FloatArray:
    """Orientations after each step of a piecewise-constant angular velocity (a sampled gyroscope).

    Steps, with omega_k held constant for dt_k (eq-exp-step, eq-euler-step):

    ==========  =====================================  =====================================
    frame       method="exp" (exact for constant w)    method="euler" (first order)
    ==========  =====================================  =====================================
    "world"     q+ = exp([0, w dt / 2]) q              q+ = q + dt/2 [0, w] q
                R+ = exp([w dt]x) R                    R+ = R + dt [w]x R
    "body"      q+ = q exp([0, w dt / 2])              q+ = q + dt/2 q [0, w]
                R+ = R exp([w dt]x)                    R+ = R + dt R [w]x
    ==========  =====================================  =====================================

    The exponential step stays a rotation (to rounding) and is exact when omega really is constant over
    the step; Euler steps leave the unit sphere / SO(3) by O(dt^2) per step. renormalize=True corrects
    after every step: q / |q| for quaternions, Gram-Schmidt re-orthonormalization of the columns of R.
    Book: chapters/angular_velocity.md, eq-exp-step.

    Parameters: q0, the orientation world_R_body at time 0, either a non-zero quaternion (..., 4) (it is
    normalized) or a rotation matrix (..., 3, 3); omega, array-like (..., n, 3), rad/s, in the frame
    named by ``frame``; dt, seconds, > 0, a scalar or an array broadcasting to (..., n); frame, "world"
    or "body"; method, "exp" or "euler"; renormalize, bool. Batch shapes of q0 and omega broadcast.
    Returns: the n + 1 orientations q0, q1, ..., qn, shape (batch, n + 1, 4) for quaternions or
    (batch, n + 1, 3, 3) for matrices (the same representation as q0).
    Raises: TypeError / ValueError for bad input, dt <= 0, an unknown frame or method, or shapes that do
    not broadcast.

    Example Input/Output (a quarter turn about z in 10 exact steps of 0.1 s at pi/2 rad/s):

    >>> import numpy as np
    >>> from rotlib import integrate_angular_velocity
    >>> omega = np.tile([0.0, 0.0, np.pi / 2], (10, 1))
    >>> q = integrate_angular_velocity([1.0, 0.0, 0.0, 0.0], omega, 0.1)
    >>> q.shape, q[-1].round(12)
    ((11, 4), array([0.70710678, 0.        , 0.        , 0.70710678]))
    >>> R = integrate_angular_velocity(np.eye(3), omega, 0.1, method="euler")
    >>> round(float(np.abs(R[-1].T @ R[-1] - np.eye(3)).max()), 3)  # (1 + (pi/20)^2)^10 - 1: off SO(3)
    0.276
    """
    fn = "integrate_angular_velocity"
    frame = _choice(frame, FRAMES, fn, "frame")
    method = _choice(method, METHODS, fn, "method")
    if not isinstance(renormalize, (bool, np.bool_)):
        raise TypeError(f"{fn}: renormalize must be True or False; got {renormalize!r}")
    start, is_matrix = _orientation(q0, fn)
    omega_arr, dt_arr = _steps(omega, dt, fn)
    core = 2 if is_matrix else 1
    batch = _validate.batch_shape(fn, ("q0", start, core), ("omega", omega_arr, 2))
    n = omega_arr.shape[-2]
    dt_full = np.broadcast_to(dt_arr, batch + (n,))
    increments = omega_arr * dt_full[..., None]  # rotation vectors of the steps, (..., n, 3)
    if method == "exp":
        exact = rotvec_to_matrix(increments) if is_matrix else rotvec_to_quat(increments)
        steps = np.broadcast_to(exact, batch + exact.shape[-core - 1:])
    tail = start.shape[-core:]
    out = np.empty(batch + (n + 1,) + tail)
    flat_out = out.reshape((-1, n + 1) + tail)  # a view: writing it fills out
    flat_out[:, 0] = np.broadcast_to(start, batch + tail).reshape((-1,) + tail)
    current = flat_out[:, 0]
    flat_increments = np.broadcast_to(increments, batch + (n, 3)).reshape(-1, n, 3)
    flat_steps = steps.reshape((-1, n) + tail) if method == "exp" else None
    for k in range(n):
        if flat_steps is not None:
            step = flat_steps[:, k]
            if is_matrix:
                current = step @ current if frame == "world" else current @ step
            else:
                current = _product(step, current) if frame == "world" else _product(current, step)
        elif is_matrix:
            rate = skew(flat_increments[:, k])  # dt [w]x
            current = current + (rate @ current if frame == "world" else current @ rate)
        else:
            half = np.concatenate([np.zeros((len(current), 1)), 0.5 * flat_increments[:, k]], axis=-1)
            current = current + (_product(half, current) if frame == "world" else _product(current, half))
        if renormalize:
            current = _gram_schmidt(current) if is_matrix else current / np.linalg.norm(current, axis=-1, keepdims=True)
        flat_out[:, k + 1] = current
    return out


def _product(p: FloatArray, q: FloatArray) -> FloatArray:
    out = np.empty(np.broadcast_shapes(p.shape, q.shape))
    _quat_mul_kernel(p, q, out)
    return out
