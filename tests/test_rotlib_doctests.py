"""Every "Example Input/Output" block in rotlib's docstrings is a real doctest and must pass."""

import doctest
import importlib

import pytest

MODULES = [
    "rotlib",
    "rotlib.elementary",
    "rotlib.matrix",
    "rotlib.euler",
    "rotlib.quaternion",
    "rotlib.axis_angle",
    "rotlib.complex2d",
    "rotlib.rotvec",
    "rotlib.pose",
    "rotlib.angular_velocity",
    "rotlib.verify",
    "rotlib.fitting",
    "rotlib.sampling",
    "rotlib.spline",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0, f"{result.failed} doctest failure(s) in {name} (details printed above)"


@pytest.mark.parametrize("name", MODULES[1:])
def test_every_public_function_has_an_example(name):
    module = importlib.import_module(name)
    for attr in dir(module):
        obj = getattr(module, attr)
        if attr.startswith("_") or not callable(obj) or getattr(obj, "__module__", None) != name:
            continue
        if isinstance(obj, type):
            continue
        assert obj.__doc__ and ">>>" in obj.__doc__, f"{name}.{attr} has no doctest example"
        assert "Book: chapters/" in obj.__doc__ or name == "rotlib.verify", f"{name}.{attr} names no chapter"
