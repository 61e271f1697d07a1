"""A student's answer as plain JSON data: what ``check`` records and what the grader re-reads.

``plain_answer(answer)`` turns any Python value (number, ``fractions.Fraction``, sympy number, matrix
or expression, numpy array, nested list, text, or anything else) into a small tree of dicts, lists,
strings and floats that keeps exactly what ``checker.read_plain`` needs to read it. ``check`` itself
judges ``read_plain(plain_answer(answer))``, so the grader, which only ever sees the JSON, reads an
answer the same way as the notebook did, and never has to import or evaluate anything it is sent.

>>> from fractions import Fraction
>>> plain_answer([Fraction(1, 2), 3])["items"][0]["v"]
0.5
>>> plain_answer("sqrt(3)/2")
{'t': 'str', 'type': 'str', 'v': 'sqrt(3)/2', 'n': 9}

This module runs inside the grader's sandbox too: it must not import the exercise bank.
"""
from __future__ import annotations

import numbers
from typing import Any

import numpy as np

from .parsing import MAX_ITEMS, MAX_TEXT

MAX_DEPTH = 4  # a 3x3 matrix is depth 2
MAX_NODES = 4096
TEXT_LIMIT = MAX_TEXT + 1  # longer text is refused as "too long" either way
Plain = dict[str, Any]


def type_name(value: object) -> str:
    kind = type(value)
    name = kind.__name__ if kind.__module__ == "builtins" else f"{kind.__module__}.{kind.__name__}"
    return name[:80]


def _float(value: Any) -> tuple[float | None, str | None]:
    try:
        return float(value), None
    except Exception as error:  # OverflowError for 10**400, anything from foreign __float__
        return None, type(error).__name__


def _text(value: object) -> str:
    try:
        return str(value)[:TEXT_LIMIT]
    except Exception:
        return ""


def plain_answer(answer: object) -> Plain:
    """Any answer -> JSON-able tree (see the module docstring); never raises."""
    budget = [MAX_NODES]
    try:
        return _plain(answer, 0, budget)
    except Exception as error:  # a hostile object may raise anything from its methods
        return {"t": "other", "type": type_name(answer), "error": type(error).__name__}


def _plain(value: Any, depth: int, budget: list[int]) -> Plain:
    budget[0] -= 1
    name = type_name(value)
    if budget[0] < 0 or depth > MAX_DEPTH:
        return {"t": "deep", "type": name}
    if value is None or value is Ellipsis:
        return {"t": "none", "type": name}
    if isinstance(value, bytes):
        return {"t": "bytes", "type": name}
    if isinstance(value, str):
        return {"t": "str", "type": name, "v": value[:TEXT_LIMIT], "n": len(value)}
    if isinstance(value, (bool, np.bool_)):
        return {"t": "bool", "type": name, "v": bool(value)}
    sympy_object = type(value).__module__.startswith("sympy")
    if isinstance(value, numbers.Real):
        number, error = _float(value)
        return {"t": "real", "type": name, "v": number, "error": error, "text": _text(value), "sympy": sympy_object}
    if isinstance(value, numbers.Complex):
        text = _text(value) if sympy_object else _text(value)[:100]
        return {"t": "complex", "type": name, "text": text, "sympy": sympy_object}
    if isinstance(value, (list, tuple)):
        if len(value) > MAX_ITEMS:
            return {"t": "list", "type": name, "n": len(value), "items": []}
        return {"t": "list", "type": name, "n": len(value), "items": [_plain(v, depth + 1, budget) for v in value]}
    if isinstance(value, np.ndarray):
        node: Plain = {"t": "array", "type": name, "dtype": str(value.dtype)[:40], "size": int(value.size)}
        if value.size <= MAX_ITEMS:
            if value.dtype.kind in "iuf":
                node["v"] = value.astype(float).tolist()
            elif value.dtype.kind == "O":
                node["items"] = _plain(value.tolist(), depth, budget)
        return node
    if sympy_object:
        node = {"t": "sympy", "type": name, "text": _text(value)}
        if hasattr(value, "tolist"):
            node["items"] = _plain(value.tolist(), depth, budget)
        elif getattr(value, "is_number", False) and getattr(value, "is_real", False) is not False:
            node["v"], node["error"] = _float(value)
        return node
    if isinstance(value, (dict, set, frozenset)):
        return {"t": "other", "type": name}
    try:
        array = np.asarray(value)
    except Exception as error:  # objects of other libraries may raise anything from __array__
        return {"t": "other", "type": name, "error": type(error).__name__}
    if array.dtype.kind in "iuf" and array.size <= MAX_ITEMS:
        return {"t": "array", "type": name, "dtype": str(array.dtype)[:40], "size": int(array.size),
                "v": array.astype(float).tolist()}
    return {"t": "other", "type": name}
