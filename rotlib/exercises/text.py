"""Formatting numbers, vectors and matrices for statements and solutions (Markdown with $-math)."""
from __future__ import annotations

import math
import re
from collections.abc import Sequence
from typing import SupportsFloat

import numpy as np
from numpy.typing import ArrayLike, NDArray

AXIS_NAMES = {"x": r"\hat X_A", "y": r"\hat Y_A", "z": r"\hat Z_A"}


def num(x: SupportsFloat, digits: int = 4) -> str:
    """Short decimal: 0.866, -0.5, 2 (never '-0')."""
    text = f"{float(x):.{digits}f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def deg(angle_rad: SupportsFloat) -> str:
    """An angle in radians shown in degrees, e.g. '30^\\circ'."""
    return num(math.degrees(angle_rad), 2) + r"^\circ"


def vec(v: ArrayLike, digits: int = 4) -> str:
    """A column vector in LaTeX."""
    return r"\begin{bmatrix}" + r" \\ ".join(num(x, digits) for x in np.ravel(v)) + r"\end{bmatrix}"


def row(v: ArrayLike, digits: int = 4) -> str:
    """A list in plain text, e.g. [1, 0.5, 0] (also valid answer text)."""
    return "[" + ", ".join(num(x, digits) for x in np.ravel(v)) + "]"


def mat(m: ArrayLike, digits: int = 4) -> str:
    """A matrix in LaTeX."""
    rows = np.asarray(m, float)
    body = r" \\ ".join(" & ".join(num(x, digits) for x in r) for r in rows)
    return r"\begin{bmatrix}" + body + r"\end{bmatrix}"


def cplx(re: float, im: float, digits: int = 4) -> str:
    """A complex number a + bi in LaTeX, e.g. '4 - 3i' (never '4 + -3i')."""
    return f"{num(re, digits)} {'-' if im < 0 else '+'} {num(abs(im), digits)}i"


def quat(q: Sequence[SupportsFloat] | NDArray[np.float64], digits: int = 4) -> str:
    """A quaternion w + xi + yj + zk in LaTeX."""
    w, x, y, z = (float(c) for c in q)
    text = num(w, digits)
    for value, unit in ((x, "i"), (y, "j"), (z, "k")):
        text += (" - " if value < 0 else " + ") + num(abs(value), digits) + unit
    return text


DISPLAY_MATH = re.compile(r"\s*\$\$(.+?)\$\$\s*", re.DOTALL)


def tidy_markdown(text: str) -> str:
    """Every $$ display $$ in a paragraph of its own (the form both MyST and Jupyter read as display math)."""
    return DISPLAY_MATH.sub(lambda m: "\n\n$$ " + m.group(1).strip() + " $$\n\n", text).strip()
