"""Check a sympy expression against a rotlib function on many seeded random samples.

The chapters derive a formula with sympy and then confirm that rotlib computes the same thing:

>>> import numpy as np
>>> import sympy as sp
>>> from rotlib import verify, rot_z
>>> t = sp.symbols("t")
>>> Rz = sp.Matrix([[sp.cos(t), -sp.sin(t), 0], [sp.sin(t), sp.cos(t), 0], [0, 0, 1]])
>>> report = verify.against(Rz, (t,), rot_z)
>>> report.n, report.worst_error < 1e-15
(200, True)
>>> report.assert_close(tol=1e-12) is report
True

sympy is imported only when ``against`` is called, so ``import rotlib`` needs numpy only.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

#: ``sampler(rng, n)``: one array-like of n values per symbol.
Sampler = Callable[[np.random.Generator, int], Sequence[ArrayLike]]


@dataclass(frozen=True)
class Report:
    """Result of ``against``: the worst absolute error over the samples and where it happened."""

    worst_error: float
    worst_sample: dict[str, float]
    expected: object
    got: object
    n: int
    label: str

    def assert_close(self, tol: float = 1e-12) -> Report:
        """Return self if worst_error <= tol, else raise AssertionError naming the worst sample."""
        if not self.worst_error <= tol:
            sample = ", ".join(f"{name} = {value!r}" for name, value in self.worst_sample.items())
            raise AssertionError(
                f"verify.against({self.label}): worst absolute error {self.worst_error:.3g} > tol {tol:g} "
                f"over {self.n} samples, at {sample}:\n  sympy: {self.expected}\n  rotlib: {self.got}"
            )
        return self

    def __str__(self) -> str:
        return f"{self.label}: worst absolute error {self.worst_error:.3g} over {self.n} samples"


def _uniform_sampler(rng: np.random.Generator, n: int, count: int) -> list[NDArray[np.float64]]:
    return [rng.uniform(-np.pi, np.pi, n) for _ in range(count)]


def _evaluate(expr: Any, symbols: tuple[Any, ...], samples: list[NDArray[np.float64]], n: int) -> NDArray[Any]:
    """The expression at every sample, as an array (n,) for a scalar or (n, rows, cols) for a matrix."""
    import sympy as sp

    if isinstance(expr, sp.MatrixBase):
        entries = [[_evaluate(entry, symbols, samples, n) for entry in row] for row in expr.tolist()]
        return np.stack([np.stack(row, axis=-1) for row in entries], axis=-2)
    value = sp.lambdify(symbols, sp.sympify(expr), "numpy")(*samples)
    return np.broadcast_to(np.asarray(value), (n,))


def against(expr: Any, symbols: Any, fn: Callable[..., ArrayLike], sampler: Sampler | None = None, n: int = 200,
            seed: int = 0) -> Report:
    """Compare ``expr`` (a sympy scalar, Matrix, or list of scalars = column) with ``fn(*samples)``.

    ``sampler(rng, n)`` returns one array of n values per symbol (default: uniform in [-pi, pi]
    for each symbol, from ``numpy.random.default_rng(seed)``). ``fn`` gets one array of shape (n,)
    per symbol and must return shape (n,) for a scalar expression or (n, rows, cols) for a matrix
    (a vector expression is a Matrix column, shape (n, rows, 1); a flat (n, rows) result is accepted).
    Returns a Report with worst_error, worst_sample, expected, got, n and assert_close(tol).
    Raises: ValueError if the shapes of sympy's and fn's values differ or samples are malformed.

    Example Input/Output (a scalar identity; the vector and matrix case work the same way):

    >>> import sympy as sp
    >>> from rotlib import verify
    >>> a, b = sp.symbols("a b")
    >>> print(verify.against(sp.sin(a + b), (a, b), lambda a, b: np.sin(a) * np.cos(b) + np.cos(a) * np.sin(b)).n)
    200
    >>> verify.against(sp.sin(a), (a,), np.cos).assert_close()
    Traceback (most recent call last):
    ...
    AssertionError: verify.against(sin(a)): worst absolute error ...
    """
    import sympy as sp

    if isinstance(expr, (list, tuple)):
        expr = sp.Matrix(expr)  # a list of scalars is a column vector
    symbols = tuple(symbols) if isinstance(symbols, (tuple, list)) else (symbols,)
    rng = np.random.default_rng(seed)
    raw = sampler(rng, n) if sampler is not None else _uniform_sampler(rng, n, len(symbols))
    samples = [np.broadcast_to(np.asarray(column, dtype=float), (n,)) for column in raw]
    if len(samples) != len(symbols):
        raise ValueError(f"verify.against: sampler gave {len(samples)} arrays for {len(symbols)} symbols {symbols}")
    expected = _evaluate(expr, symbols, samples, n).astype(float)
    got = np.asarray(fn(*samples), dtype=float)
    if got.shape != expected.shape and got.shape == expected.shape[:-1] and expected.shape[-1] == 1:
        got = got[..., None]
    if got.shape != expected.shape:
        raise ValueError(
            f"verify.against: the rotlib function returned shape {got.shape}, but the sympy expression "
            f"gives shape {expected.shape} for {n} samples"
        )
    errors = np.abs(got - expected).reshape(n, -1).max(axis=1)
    errors = np.where(np.isnan(errors), np.inf, errors)
    worst = int(np.argmax(errors))
    return Report(
        worst_error=float(errors[worst]),
        worst_sample={str(s): float(column[worst]) for s, column in zip(symbols, samples)},
        expected=expected[worst],
        got=got[worst],
        n=n,
        label=str(sp.sympify(expr)) if not isinstance(expr, sp.MatrixBase) else f"Matrix{expr.shape}",
    )
