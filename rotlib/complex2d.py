"""The 2D warm-up: unit complex numbers as rotations of the plane."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate


def complex_rotate(z: ArrayLike, theta: ArrayLike) -> NDArray[np.complex128]:
    """Rotate the points z of the complex plane by ``theta`` radians counter-clockwise.

    Formula: z' = e^{i theta} z = (cos theta + i sin theta)(x + i y)
    = (x cos theta - y sin theta) + i (x sin theta + y cos theta),
    the same as the 2x2 matrix [[cos, -sin], [sin, cos]] acting on (x, y).
    Book: chapters/complex_numbers.md, eq-complex-rotation.

    Parameters: z, array-like of complex (or real) numbers, shape (...); theta, array-like (...),
    radians; the shapes broadcast.
    Returns: complex array of the broadcast shape.
    Raises: TypeError / ValueError for bad input (strings, NaN/inf) or shapes that do not broadcast.

    Example Input/Output:

    >>> import numpy as np
    >>> from rotlib import complex_rotate
    >>> complex(np.round(complex_rotate(1 + 0j, np.pi / 2), 12))
    1j
    >>> np.round(complex_rotate([1.0, 1j], np.pi), 12) + 0.0
    array([-1.+0.j,  0.-1.j])
    """
    z = _validate.complex_array(z, "complex_rotate", "z")
    theta = _validate.angle(theta, "complex_rotate", "theta")
    _validate.batch_shape("complex_rotate", ("z", z, 0), ("theta", theta, 0))
    return z * (np.cos(theta) + 1j * np.sin(theta))
