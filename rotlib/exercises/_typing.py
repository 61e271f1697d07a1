"""Type aliases shared by the exercise modules (annotations only)."""
from __future__ import annotations

from typing import Any

#: The parameters of one variant: what ``params(rng, seed)`` returns and every other function of an exercise takes.
Params = dict[str, Any]
#: One diagnosed mistake of a spec's ``mistakes`` list (see diagnostics.py).
Mistake = dict[str, Any]
#: A reference answer: a number, a nested list or array of numbers, or an expression string.
Answer = Any
#: The JSON answer spec of one variant that every checker reads (see registry.spec_of and answers.py).
Spec = dict[str, Any]
#: An expression tree of parsing.py: nested tuples such as ``('add', ('num', '1'), ('sym', 'x'))``.
Tree = tuple[Any, ...]
