"""Uniformly distributed random rotations (the Haar measure on SO(3)), reproducibly seeded."""
from __future__ import annotations

import numbers

import numpy as np
from numpy.typing import NDArray

from .quaternion import _canonical_sign


def _generator(rng: object, fn: str) -> np.random.Generator:
    if isinstance(rng, np.random.Generator):
        return rng
    if isinstance(rng, numbers.Integral) and not isinstance(rng, bool) and int(rng) >= 0:
        return np.random.default_rng(int(rng))
    raise TypeError(f"{fn}: rng must be a numpy Generator (np.random.default_rng(seed)) or a non-negative "
                    f"integer seed, so that the sample can be reproduced; got {rng!r}")


def random_rotations(n: int, rng: np.random.Generator | int) -> NDArray[np.float64]:
    """``n`` unit quaternions [w, x, y, z] of rotations drawn uniformly (from the Haar measure).

    Method: a 4-vector of independent standard normal components has a rotation-invariant
    distribution, so g / |g| is uniform on the unit sphere S^3, and the rotation it stands for is
    uniform on SO(3) (the sphere's area element is invariant under q -> p q and q -> q p). The
    rotation angle theta of a uniform rotation then has the density (1 - cos theta) / pi on [0, pi],
    the cumulative distribution (theta - sin theta) / pi. Book: chapters/averaging.md,
    eq-uniform-angle. (Shoemake's method, with three uniform numbers, gives the same distribution.)
    Each row is returned with w >= 0 (q and -q are the same rotation).

    Parameters: n, a non-negative integer; rng, a numpy Generator (np.random.default_rng(seed)) or an
    integer seed. The same seed gives the same rotations.
    Returns: array of shape (n, 4) (use quat_to_matrix for matrices).
    Raises: TypeError for a non-integer n or an rng that is neither a Generator nor a seed;
    ValueError for a negative n.

    Example Input/Output:

    >>> import numpy as np
    >>> from rotlib import random_rotations
    >>> q = random_rotations(3, np.random.default_rng(7))
    >>> q.shape, bool(np.allclose(np.linalg.norm(q, axis=1), 1.0)), bool(np.all(q[:, 0] >= 0))
    ((3, 4), True, True)
    >>> bool(np.array_equal(q, random_rotations(3, 7)))
    True
    """
    fn = "random_rotations"
    if isinstance(n, bool) or not isinstance(n, numbers.Integral):
        raise TypeError(f"{fn}: n must be a non-negative integer (how many rotations); got {n!r}")
    if n < 0:
        raise ValueError(f"{fn}: n must be >= 0; got {n}")
    generator = _generator(rng, fn)
    g = generator.standard_normal((int(n), 4))
    sq_norm = np.einsum("ij,ij->i", g, g)
    tiny = sq_norm < 1e-200  # probability ~1e-400 per row; redraw rather than divide by zero
    while np.any(tiny):
        g[tiny] = generator.standard_normal((int(tiny.sum()), 4))
        sq_norm = np.einsum("ij,ij->i", g, g)
        tiny = sq_norm < 1e-200
    q: NDArray[np.float64] = _canonical_sign(g / np.sqrt(sq_norm)[:, None])
    return q
