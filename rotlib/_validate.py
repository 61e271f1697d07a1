"""Shared input checking for rotlib: every public function converts its inputs here.

Each check raises ``TypeError`` (not numbers at all) or ``ValueError`` (numbers of the wrong shape,
NaN/inf, a zero quaternion or axis, a matrix that is not a rotation) with a message that names the
function, the argument, what was given and what was expected.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

#: Matrices passed to the matrix -> X conversions must be rotations within this tolerance:
#: columns c0, c1, c2 with | |c0|^2 - 1 |, | |c1|^2 - 1 |, |c0 . c1| and |c0 x c1 - c2| all <= tol.
ROTATION_TOL = 1e-6

_TINY = np.finfo(float).tiny


def _shape_text(tail):
    return "(" + ", ".join(["..."] + [str(n) for n in tail]) + ")" if tail else "(...) (a scalar or any array)"


def _short(value, limit=60):
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _describe(value):
    return "None" if value is None else f"the string {_short(value)}"


def _all_finite(arr):
    with np.errstate(all="ignore"):
        total = np.add.reduce(arr, axis=None)
    # A finite sum proves every entry finite; an overflowing sum falls back to the exact check.
    return bool(np.isfinite(total)) or bool(np.isfinite(arr).all())


def _first_bad_index(mask):
    return tuple(int(i) for i in np.argwhere(mask)[0])


def real_array(value: object, fn: str, name: str, tail: tuple[int, ...] = (), what: str = "") -> NDArray[np.float64]:
    """``value`` as a float64 array whose trailing dimensions are ``tail``, all entries finite."""
    expected = f"an array of real numbers with shape {_shape_text(tail)}{what}"
    if value is None or isinstance(value, (str, bytes)):
        raise TypeError(f"{fn}: {name} must be {expected}; got {_describe(value)}")
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError) as exc:  # ragged nested lists
        raise ValueError(f"{fn}: {name} must be {expected}; got {_short(value)} ({exc})") from None
    if arr.dtype.kind not in "iuf":
        if arr.dtype.kind == "c":
            raise TypeError(f"{fn}: {name} must be {expected}; got complex numbers {_short(value)}")
        if arr.dtype.kind == "b":
            raise TypeError(f"{fn}: {name} must be {expected}; got booleans {_short(value)}")
        try:
            if arr.dtype == object and any(item is None for item in arr.flat):
                raise TypeError  # float(None) would silently become NaN
            arr = arr.astype(float)
        except (TypeError, ValueError):
            raise TypeError(
                f"{fn}: {name} must be {expected}; got {type(value).__name__} {_short(value)}"
            ) from None
    arr = np.asarray(arr, dtype=float)
    if tail and (arr.ndim < len(tail) or arr.shape[arr.ndim - len(tail):] != tuple(tail)):
        raise ValueError(f"{fn}: {name} must be {expected}; got shape {arr.shape}")
    if not _all_finite(arr):
        _raise_not_finite(arr, fn, name)
    return arr


def _raise_not_finite(arr, fn, name):
    index = _first_bad_index(~np.isfinite(arr)) if arr.ndim else ()
    where = f" at index {index} of an array of shape {arr.shape}" if arr.ndim else ""
    raise ValueError(f"{fn}: {name} must be finite (no NaN or inf); got {arr[index]}{where}")


def complex_array(value, fn, name):
    """``value`` as a complex128 array (real input allowed), all entries finite."""
    expected = "an array of complex (or real) numbers"
    if value is None or isinstance(value, (str, bytes)):
        raise TypeError(f"{fn}: {name} must be {expected}; got {_describe(value)}")
    try:
        arr = np.asarray(value)
        if arr.dtype.kind not in "iufc":
            arr = arr.astype(complex)
    except (TypeError, ValueError):
        raise TypeError(f"{fn}: {name} must be {expected}; got {type(value).__name__} {_short(value)}") from None
    arr = np.asarray(arr, dtype=complex)
    if not np.isfinite(arr).all():
        _raise_not_finite(arr, fn, name)
    return arr


def batch_shape(fn: str, *named: tuple[str, NDArray[Any], int]) -> tuple[int, ...]:
    """Broadcast batch shape of ``(name, array, n_core_dims)`` triples, or a ValueError naming them."""
    shapes = [arr.shape[: arr.ndim - core] for _, arr, core in named]
    try:
        return np.broadcast_shapes(*shapes)
    except ValueError:
        given = ", ".join(f"{name} with shape {arr.shape}" for name, arr, _ in named)
        batches = ", ".join(str(s) for s in shapes)
        raise ValueError(
            f"{fn}: the batch dimensions must broadcast; got {given} (batch shapes {batches})"
        ) from None


def vector(value, fn, name="v"):
    return real_array(value, fn, name, (3,), " (3-vectors)")


def angle(value, fn, name="angle"):
    return real_array(value, fn, name, (), " in radians")


def quaternion(value, fn, name="q"):
    return real_array(value, fn, name, (4,), ", scalar-first quaternions [w, x, y, z]")


def _at(index, ndim):
    return f" at batch index {index}" if ndim else ""


def check_nonzero(sq_norm, fn, name, what):
    """Raise if any squared norm is zero (or under/overflows, so that dividing by it is meaningless)."""
    bad = ~((sq_norm > _TINY) & (sq_norm < np.inf))
    if bad.any():
        index = _first_bad_index(bad) if bad.ndim else ()
        raise ValueError(
            f"{fn}: {name} must be a non-zero {what} of moderate size; got squared norm "
            f"{sq_norm[index]:.3g}{_at(index, bad.ndim)}"
        )


def nonzero_quaternion(value: object, fn: str, name: str = "q") -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(q, |q|^2) for a finite, non-zero quaternion array."""
    q = quaternion(value, fn, name)
    sq_norm = sq_norms(q)
    check_nonzero(sq_norm, fn, name, "quaternion")
    return q, sq_norm


def nonzero_axis(value, fn, name="axis"):
    """(axis, |axis|^2) for a finite, non-zero (not necessarily unit) axis array."""
    axis = vector(value, fn, name)
    sq_norm = sq_norms(axis)
    check_nonzero(sq_norm, fn, name, "axis vector")
    return axis, sq_norm


def unit_axis(value, fn, name="axis"):
    """The axis array divided by its length (zero axis -> ValueError)."""
    axis, sq_norm = nonzero_axis(value, fn, name)
    return axis / np.sqrt(sq_norm)[..., None]


#: Rows per block in ``blockwise``: small enough that a block's temporaries stay in the CPU cache.
BLOCK_ROWS = 8192


def blockwise(kernel: Callable[..., None], inputs: Sequence[tuple[NDArray[np.float64], int]],
              out_tails: Sequence[tuple[int, ...]]) -> tuple[NDArray[np.float64], ...]:
    """Run ``kernel(*input_blocks, *output_blocks)`` over blocks of BLOCK_ROWS batch entries.

    ``inputs``: a sequence of (array, number of core dimensions); their batch shapes must broadcast
    (check with ``batch_shape`` first for a readable error). ``out_tails``: the core shape of each
    output. Returns the outputs, each of shape (broadcast batch + tail). A kernel may also output
    a squared norm that the caller checks afterwards (``check_nonzero``); floating-point warnings
    of the rows it will reject are silenced.

    The rotation formulas are a few dozen elementwise operations on components that live at a
    stride inside (..., 3, 3) or (..., 4) arrays; over a whole 1e6 batch every such operation and
    every strided store streams the arrays through main memory. Working block by block (a loop over
    ~N / 8192 blocks, not over entries) keeps each block's temporaries in the cache, which makes
    these memory-bound kernels 3x faster than whole-array numpy.
    """
    batch = np.broadcast_shapes(*(arr.shape[: arr.ndim - core] for arr, core in inputs))
    rows = math.prod(batch)
    flat = []
    for arr, core in inputs:
        tail = arr.shape[arr.ndim - core:]
        flat.append(np.broadcast_to(arr, batch + tail).reshape((rows,) + tail))
    outs = [np.empty((rows,) + tuple(tail)) for tail in out_tails]
    # Rows that the caller rejects afterwards (a zero quaternion, say) may divide by zero here.
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for start in range(0, rows, BLOCK_ROWS):
            block = slice(start, start + BLOCK_ROWS)
            kernel(*(arr[block] for arr in flat), *(out[block] for out in outs))
    return tuple(out.reshape(batch + tuple(tail)) for out, tail in zip(outs, out_tails))


def _sq_norm_kernel(arr, out):
    np.einsum("ij,ij->i", arr, arr, out=out)


def sq_norms(arr):
    """|a|^2 over the last axis, blockwise."""
    return blockwise(_sq_norm_kernel, [(arr, 1)], [()])[0]


def _defect_kernel(R, out):
    c0x, c0y, c0z = R[:, 0, 0], R[:, 1, 0], R[:, 2, 0]
    c1x, c1y, c1z = R[:, 0, 1], R[:, 1, 1], R[:, 2, 1]
    np.abs(c0x * c0x + c0y * c0y + c0z * c0z - 1.0, out=out)
    np.maximum(out, np.abs(c1x * c1x + c1y * c1y + c1z * c1z - 1.0), out=out)
    np.maximum(out, np.abs(c0x * c1x + c0y * c1y + c0z * c1z), out=out)
    np.maximum(out, np.abs(c0y * c1z - c0z * c1y - R[:, 0, 2]), out=out)
    np.maximum(out, np.abs(c0z * c1x - c0x * c1z - R[:, 1, 2]), out=out)
    np.maximum(out, np.abs(c0x * c1y - c0y * c1x - R[:, 2, 2]), out=out)


def rotation_defect(R):
    """max(| |c0|^2-1 |, | |c1|^2-1 |, |c0.c1|, |c0 x c1 - c2|) over the columns c0, c1, c2 of R.

    Zero exactly for rotations; about 2 for a reflection (det -1), since then c2 = -(c0 x c1).
    """
    return blockwise(_defect_kernel, [(R, 2)], [()])[0]


def matrix3(value: object, fn: str, name: str = "R") -> NDArray[np.float64]:
    return real_array(value, fn, name, (3, 3), " (3x3 matrices)")


def rotation_matrix(value: object, fn: str, name: str = "R", tol: float = ROTATION_TOL) -> NDArray[np.float64]:
    """``value`` as a float array of rotation matrices; reflections and non-orthogonal input raise."""
    R = matrix3(value, fn, name)
    defect = rotation_defect(R)
    if np.any(defect > tol):
        index = _first_bad_index(defect > tol) if defect.ndim else ()
        bad = R[index]
        det = float(np.linalg.det(bad))
        gram = float(np.abs(bad.T @ bad - np.eye(3)).max())
        raise ValueError(
            f"{fn}: {name} must be a rotation matrix (R^T R = I and det R = +1 within {tol:g}); "
            f"got a matrix{_at(index, defect.ndim)} with det {det:.6g} and max|R^T R - I| = {gram:.3g}"
            + (" (a reflection, det -1)" if det < 0 else "")
        )
    return R
