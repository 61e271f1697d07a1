"""Mutation check of the chapters: can every `assert` and every `verify.against` of the book fail?

For each chapter (a MyST notebook in chapters/) the tool reads the code cells with jupytext, numbers
every check (an ``assert`` statement, a ``verify.against(...)`` call), and runs the code cells:

1. once unchanged (the baseline: every check must pass, and the rotlib functions each statement calls,
   directly or inside rotlib, are recorded);
2. once per mutation of each public rotlib function the chapter calls: the function is replaced,
   everywhere rotlib and the chapter reference it, by a broken version (the output's sign flipped, the
   output scaled by a factor, the first two arguments swapped, the first argument's sign flipped, the
   inverse returned (a matrix transposed, a quaternion conjugated), an Euler sequence's case swapped, a
   constant added to the output, which moves a zero, or the arguments ignored: "constant", each call the
   chapter makes returns the output of its first call of that shape, which makes the two sides of a negative
   control (``not allclose(f(a), f(b))``) or a one-sided fact (random rotations do not commute) agree);
   a reference the chapter keeps (in a dict, a closure) reaches the broken version too;
   every check's outcome is recorded (passed, failed, raised) and a failing check does not stop the run;
3. SymPy checks (an assert whose expression reads a name bound to a SymPy expression or matrix, or to a
   list / tuple / dict of them) are also re-evaluated with each such name perturbed in turn (``x -> x + eps``,
   ``M -> M + eps * ones``, every SymPy entry of a container at once): a
   symbolic check that still holds, whatever one of its inputs is, is true before any mathematics or
   assumption is used, and counts as a check that cannot fail;
4. the literal SymPy rule (tools/sympy_rule.py): the chapter runs once more with every SymPy symbol created
   without its assumptions (does a check use its ``real=True`` / ``positive=True``?), and every passing SymPy
   check is evaluated again where it stands with the assumptions dropped, ``refine`` / ``ask`` deciding
   nothing and SymPy's simplifiers off. Holding there is not a defect by itself (SymPy does mathematics when
   it builds an expression); a check that holds there whatever any one of its inputs is
   (``simplify(x - x) == 0``) counts as a check that cannot fail. The counts of each class are reported;
5. a numeric check that no rotlib function enters (its statement calls none, and no name it reads holds a
   value that one computed: a fact about typed numbers, numpy's or Python's arithmetic) cannot be failed by
   any mutation of rotlib; it is judged by perturbing its float inputs one at a time instead
   (``x -> 1.25 x + 0.1``; a ``sympy.lambdify``-ed expression's values likewise), like a SymPy check, and
   its discrete inputs likewise (a count ``n -> n + 1``, a list or set one element short, a dict's values so
   perturbed: an integer count or a discrete set can fail). Checks that rotlib enters are never judged this
   way (a perturbed input would hide two sides sharing one code path); a SymPy matrix input is also made
   rank-deficient (its last row replaced by its first: a full rank survives ``+ eps``);
6. a check whose statement calls no rotlib function and that no perturbed input fails (an identity in general
   symbols holds whatever its inputs are) has its own formula made wrong (tools/sympy_rule.py's
   ``alternatives``): each function the chapter defined that it calls scaled by ``1 + eps``, a product's
   operands or a call's two arguments swapped, a transpose dropped, a sum made a difference, an exponent moved
   by one, each sub-expression everywhere it occurs at once (so ``f(x) - f(x)`` and ``simplify(x - x)`` stay
   true). A raise is not a failure there.

A check is *killed* by a mutation when it fails or raises under it. A check that no mutation kills (none of
the mutations of the functions the chapter calls, none of the perturbations of its SymPy inputs) cannot
fail: the tool lists it, with the rotlib functions its own statement calls, and exits with status 1.
A ``verify.against`` report that is never ``assert_close``-d is listed too (it checks nothing). With
``--function`` (or ``--sample``) only the checks whose own statement calls one of those functions are judged.

Speed: the unchanged run records, for each top-level statement, the rotlib functions it called and the names
it bound (mutable values copied). A mutant is a forked child that rebuilds the namespace just before the first
statement calling the broken function and from there runs again only what the mutation can change: the
statements that called the function, and those that read (directly or through a function the chapter defined)
a name bound by a statement run again; every other statement's bindings are restored from the unchanged run.
The SymPy derivations that do not depend on rotlib are not repeated. A child running longer than
``--timeout`` seconds is stopped; its unreached checks do not count as killed. A perturbed SymPy check gets
20 s plus three times its own run time; if that runs out, the check is reported as undecided.

    python tools/mutate_chapters.py                      # all chapters, all functions (``make mutate``)
    python tools/mutate_chapters.py --sample             # a fast sample (the test suite's)
    python tools/mutate_chapters.py --chapter conventions --function rot_z --json out.json
    python tools/mutate_chapters.py --no-mutants          # no mutant: perturbed inputs and the SymPy rule

Limitations: a negative control (``assert not same(a, b)``, ``a != b``) whose two sides are typed values, or
computed in other statements without rotlib, is listed: no mutation makes its sides agree (pin each side to a
hand-derived value instead). The mutations are of whole public functions at their boundary; a check whose two sides share a
private kernel is killed by a mutation of either public function, so the kernel sharing itself is not seen.
The SymPy perturbation is of the names the check reads: a check comparing two separately typed copies of one
formula is not seen either. The review of the chapters found those two kinds by reading.
"""

from __future__ import annotations

import argparse
import ast
import contextlib
import copy
import io
import json
import os
import pickle
import signal
import sys
import time
import traceback
import types
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))
import sympy_rule  # noqa: E402  (the literal SymPy rule, a sibling of this tool)

CHAPTERS = ROOT / "chapters"

#: --sample: two chapters and a few of the functions they call (the test suite runs this, < 60 s)
SAMPLE = {"conventions": ["rot_z", "quat_mul", "axis_angle_to_quat"]}

MUTATIONS = ("sign", "factor", "swap", "arg-sign", "inverse", "convention", "offset", "constant")
FACTOR = 1.25
OFFSET = 0.1   # "offset": a zero output (a pure quaternion's scalar part, a distance of 0) is a fixed point of the
               # other kinds, so a check that it is zero could be failed by none of them
REC = "__mutation_recorder__"


# ----------------------------------------------------------------------------------------------------------
# reading a chapter


@dataclass
class Check:
    id: str                      # "<chapter>:<cell>:<line>"
    kind: str                    # "assert" or "verify"
    source: str                  # the statement's first line
    calls: set[str] = field(default_factory=set)   # rotlib functions its statement calls (baseline)
    reached: bool = False
    killed_by: list[str] = field(default_factory=list)


def code_cells(path: Path) -> list[str]:
    import jupytext

    notebook = jupytext.read(path)
    return [cell.source for cell in notebook.cells if cell.cell_type == "code"]


class _Instrument(ast.NodeTransformer):
    """``assert T, M`` -> ``__mutation_recorder__.check(ID, lambda: T, globals(), locals())`` (never raises)."""

    def __init__(self, prefix: str, lines: list[str]):
        self.prefix = prefix
        self.lines = lines
        self.asserts: dict[str, tuple[ast.expr, str]] = {}

    def visit_Assert(self, node: ast.Assert) -> ast.stmt:
        check_id = f"{self.prefix}:{node.lineno}"
        self.asserts[check_id] = (node.test, self.lines[node.lineno - 1].strip())
        call = ast.Call(
            func=ast.Attribute(value=ast.Name(id=REC, ctx=ast.Load()), attr="check", ctx=ast.Load()),
            args=[ast.Constant(check_id),
                  ast.Lambda(args=ast.arguments(posonlyargs=[], args=[], kwonlyargs=[], kw_defaults=[],
                                                defaults=[]), body=node.test),
                  ast.Call(func=ast.Name(id="globals", ctx=ast.Load()), args=[], keywords=[]),
                  ast.Call(func=ast.Name(id="locals", ctx=ast.Load()), args=[], keywords=[])],
            keywords=[])
        return ast.copy_location(ast.Expr(call), node)


@dataclass
class Statement:
    code: types.CodeType
    check_ids: list[str]         # the checks written inside it (asserts and verify.against calls)
    reads: frozenset[str] = frozenset()   # every name it loads, in nested functions and lambdas too
    defines: str = ""            # the name a def statement binds (its reads are the function's)


def compile_chapter(stem: str, cells: list[str]) -> tuple[list[Statement], dict[str, Check],
                                                            dict[str, types.CodeType], dict[str, list[str]],
                                                            dict[str, ast.expr]]:
    """The chapter's top-level statements, instrumented; its checks; each assert's test as code; its names;
    its test as an expression (the claim mutations of tools/sympy_rule.py rewrite it)."""
    statements: list[Statement] = []
    checks: dict[str, Check] = {}
    tests: dict[str, types.CodeType] = {}
    names: dict[str, list[str]] = {}
    expressions: dict[str, ast.expr] = {}
    for index, source in enumerate(cells):
        prefix = f"{stem}:{index}"
        filename = f"<{prefix}>"
        lines = source.splitlines()
        tree = ast.parse(source, filename)
        for node in ast.walk(tree):  # verify.against(...) call sites are checks too
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr == "against"
                    and isinstance(node.func.value, ast.Name) and node.func.value.id == "verify"):
                check_id = f"{prefix}:{node.lineno}"
                checks[check_id] = Check(check_id, "verify", lines[node.lineno - 1].strip())
        instrument = _Instrument(prefix, lines)
        tree = ast.fix_missing_locations(instrument.visit(tree))
        for check_id, (test, line) in instrument.asserts.items():
            checks[check_id] = Check(check_id, "assert", line)
            tests[check_id] = compile(ast.Expression(test), filename, "eval")
            names[check_id] = sorted({n.id for n in ast.walk(test) if isinstance(n, ast.Name)})
            expressions[check_id] = copy.deepcopy(test)
        for node in tree.body:
            first, last = node.lineno, getattr(node, "end_lineno", node.lineno)
            inside = [cid for cid in checks if cid.startswith(prefix + ":")
                      and first <= int(cid.rsplit(":", 1)[1]) <= last]
            code = compile(ast.Module(body=[node], type_ignores=[]), filename, "exec")
            reads = frozenset(n.id for n in ast.walk(node) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load))
            defines = node.name if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) else ""
            if defines:  # a function's own parameters and local variables are not names it reads
                local = {a.arg for a in ast.walk(node) if isinstance(a, ast.arg)} | {
                    n.id for n in ast.walk(node) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store)}
                globals_declared = {g for n in ast.walk(node) if isinstance(n, ast.Global) for g in n.names}
                reads = frozenset(reads - (local - globals_declared))
            statements.append(Statement(code, inside, reads, defines))
    return statements, checks, tests, names, expressions


# ----------------------------------------------------------------------------------------------------------
# the recorder (asserts, verify reports, rotlib calls)


class Recorder:
    def __init__(self, tests: dict[str, types.CodeType], names: dict[str, list[str]], symbolic: bool,
                 expressions: dict[str, ast.expr] | None = None):
        self.tests = tests
        self.names = names
        self.expressions = expressions or {}
        self.symbolic = symbolic
        self.outcome: dict[str, str] = {}          # check id -> "pass" | "fail" | "raise"
        self.symbolic_kills: dict[str, list[str]] = {}
        self.calls: set[str] = set()               # rotlib functions called in the current statement
        self.reports: dict[int, tuple[Any, str]] = {}  # id(Report) -> (the report, its verify check id)
        self.closed: set[str] = set()              # verify checks whose report was assert_close-d
        self.kinds: dict[str, set[str]] = {}       # rotlib function -> the mutation kinds that change it
        self.verify_sites: set[str] = set()        # verify.against call sites that ran
        self.undecided: set[str] = set()           # symbolic checks whose perturbation ran out of time
        self.sources: dict[str, str] = {}          # check id -> its line (the SymPy rule reads it)
        self.derived: set[str] = set()             # names whose value a rotlib function entered (baseline)
        self.numeric_judged: set[str] = set()      # rotlib-free numeric checks, judged by perturbing inputs
        self.formula_judged: set[str] = set()      # rotlib-free checks whose own formula was made wrong
        self.sympy_rule: dict[str, dict[str, Any]] = {}  # SymPy check id -> tools/sympy_rule.judge's classes
        self.replacements: dict[str, Callable[..., Any]] = {}  # in a mutant: rotlib function -> its broken version

    def record(self, check_id: str, ok: bool | str) -> None:
        state = "pass" if ok is True else ("raise" if ok == "raise" else "fail")
        if self.outcome.get(check_id, "pass") == "pass":  # a check in a loop fails if any pass of it fails
            self.outcome[check_id] = state

    def check(self, check_id: str, test: Callable[[], Any], g: dict[str, Any], l: dict[str, Any]) -> None:
        started = time.monotonic()
        try:
            ok = bool(test())
        except Exception:
            self.record(check_id, "raise")
            return
        self.record(check_id, ok)
        if ok and self.symbolic:
            # a perturbed check may take as long as the check itself (a simplification), and a little more
            limit = int(20 + 3 * (time.monotonic() - started))
            self._perturb(check_id, g, l, limit=limit)
            self._sympy_rule(check_id, g, l, limit=limit)
            self._perturb_numeric(check_id, g, l, limit=limit)
            self._mutate_formula(check_id, g, l, limit=limit)

    def _mutate_formula(self, check_id: str, g: dict[str, Any], l: dict[str, Any], limit: int) -> None:
        """A check that no rotlib function enters (its statement calls none; a name it reads that one computed
        is a SymPy value, which rotlib does not make) and that no perturbed input failed: its own formula made
        wrong (tools/sympy_rule.py's ``alternatives``: the chapter's functions it calls scaled, a product's
        operands or a call's arguments swapped, a transpose dropped, a sum turned into a difference, an
        exponent moved by one; each sub-expression everywhere it occurs at once). A check that one of them
        fails compares two different constructions; ``simplify(x - x) == 0`` survives them all."""
        import sympy as sp

        if self.symbolic_kills.get(check_id) or check_id in self.formula_judged:
            return
        names = self.names.get(check_id, [])
        scope = dict(g)
        if l is not g:
            scope.update(l)
        chapter_functions = set(sympy_rule.chapter_functions(names, scope, g))
        if self.calls or any(not sympy_rule.is_sympy(scope.get(name)) and name not in chapter_functions
                             for name in set(names) & self.derived):
            return
        self.formula_judged.add(check_id)
        namespaces = [g] if l is g else [g, l]
        try:
            with _time_limit(limit):
                for label, test, env in sympy_rule.alternatives(self.tests[check_id], names, g, scope,
                                                                 self.expressions.get(check_id),
                                                                 sp.Symbol("mutation_epsilon"), namespaces):
                    if sympy_rule.fails(test, env):
                        self.symbolic_kills.setdefault(check_id, []).append(f"formula:{label}")
                        self.undecided.discard(check_id)
                        return
        except _Timeout:
            self.undecided.add(check_id)

    def _perturb_numeric(self, check_id: str, g: dict[str, Any], l: dict[str, Any], limit: int) -> None:
        """A check that no rotlib function enters (its statement calls none, no name it reads holds a value one
        computed) can be failed by no mutation of rotlib: it is judged instead by perturbing its numeric inputs,
        one at a time (a float or complex array or number x -> 1.25 x + 0.1). One that still holds, whatever
        one of its inputs is, cannot fail. Checks that a rotlib function enters are never judged this way (a
        perturbed input would hide two sides that share one code path). Discrete inputs (a count, a list, a
        set, a dict of them: :func:`_discrete_perturbed`) are perturbed after the floats; a check that raises
        there is not failed by it (a list one short raises an IndexError for reasons of its own)."""
        import numpy as np

        names = self.names.get(check_id, [])
        if self.calls or set(names) & self.derived or check_id in self.numeric_judged:
            return
        scope = dict(g)
        if l is not g:
            scope.update(l)
        inputs = [name for name in names if _perturbable(scope.get(name))]
        discrete = [name for name in names if name not in inputs and not sympy_rule.is_sympy(scope.get(name))
                    and _discrete_perturbed(scope.get(name)) is not None]
        if not inputs and not discrete:
            return
        self.numeric_judged.add(check_id)
        for name in discrete:
            env = dict(scope)
            env[name] = _discrete_perturbed(scope[name])
            try:
                with _time_limit(limit), warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    if sympy_rule.fails(self.tests[check_id], env):
                        self.symbolic_kills.setdefault(check_id, []).append(f"discrete:{name}")
                        return
            except _Timeout:
                continue
        for name in inputs:
            env = dict(scope)
            value = scope[name]
            if callable(value):  # a lambdified SymPy expression: its values perturbed
                env[name] = lambda *a, _f=value, **k: FACTOR * np.asarray(_f(*a, **k)) + 0.1
            elif isinstance(value, np.ndarray):
                env[name] = FACTOR * np.asarray(value) + 0.1
            else:
                env[name] = FACTOR * value + 0.1
            try:
                with _time_limit(limit), warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    holds = bool(eval(self.tests[check_id], env))
            except _Timeout:
                continue
            except Exception:
                holds = False
            if not holds:
                self.symbolic_kills.setdefault(check_id, []).append(f"numeric:{name}")
                return

    def _sympy_rule(self, check_id: str, g: dict[str, Any], l: dict[str, Any], limit: int) -> None:
        """The literal SymPy rule (tools/sympy_rule.py): is the check true before any assumption is used?"""
        if check_id in self.sympy_rule:  # a check in a loop is judged on its first pass
            return
        scope = dict(g)
        if l is not g:
            scope.update(l)
        if not any(sympy_rule.is_sympy(scope.get(name)) for name in self.names.get(check_id, [])):
            return
        self.sympy_rule[check_id] = sympy_rule.judge(self.tests[check_id], self.names.get(check_id, []), g, l,
                                                     self.sources.get(check_id, ""), _time_limit, limit,
                                                     at_the_check=False,  # the whole chapter's run decides
                                                     expression=self.expressions.get(check_id))

    def _perturb(self, check_id: str, g: dict[str, Any], l: dict[str, Any], limit: int) -> None:
        import sympy as sp

        eps = sp.Symbol("mutation_epsilon")
        scope = dict(g)
        if l is not g:
            scope.update(l)
        names = self.names.get(check_id, [])
        # x -> x + eps (a container: every SymPy entry at once); then a matrix made rank-deficient (a full rank
        # survives + eps)
        changes = [(f"symbolic:{name}", name, sympy_rule.perturbed(scope.get(name), eps)) for name in names] + \
            [(f"degenerate:{name}", name, sympy_rule.degenerate(scope.get(name))) for name in names]
        for label, name, changed in changes:
            if changed is None:
                continue
            env = dict(scope)
            env[name] = changed
            try:
                with _time_limit(limit):
                    holds = bool(eval(self.tests[check_id], env))
            except _Timeout:
                self.undecided.add(check_id)
                continue
            except Exception:
                holds = label.startswith("degenerate:")  # a singular matrix that raises shows nothing
            if not holds:
                self.symbolic_kills.setdefault(check_id, []).append(label)
                self.undecided.discard(check_id)
                return  # one perturbation that fails the check is enough


class _Timeout(Exception):
    pass


def _perturbable(value: Any) -> bool:
    """A float or complex number or array (ints and bools are counts, indices and flags: not perturbed), or a
    SymPy expression made numeric by ``sympy.lambdify`` (a value under test, not the check's machinery)."""
    import numpy as np

    if isinstance(value, types.FunctionType) and value.__name__ == "_lambdifygenerated":
        return True
    if isinstance(value, (bool, np.bool_)):
        return False
    if isinstance(value, (float, complex, np.floating, np.complexfloating)):
        return True
    return isinstance(value, np.ndarray) and value.dtype.kind in "fc" and value.size > 0


def _discrete_perturbed(value: Any) -> Any:
    """A discrete input of a rotlib-free check made different: a count n -> n + 1, a list or tuple without its
    last element, a set without one element, a dict with each value so perturbed (or, if none can be, without
    its last item); None for anything else (a flag, a string, an empty container)."""
    import numpy as np

    if isinstance(value, (bool, np.bool_)):
        return None
    if isinstance(value, (int, np.integer)):
        return value + 1
    if isinstance(value, (list, tuple)) and value:
        return type(value)(value[:-1]) if isinstance(value, list) else tuple(value[:-1])
    if isinstance(value, (set, frozenset)) and value:
        return type(value)(list(value)[:-1])
    if isinstance(value, dict) and value:
        changed = {key: _discrete_perturbed(item) for key, item in value.items()}
        if all(item is None for item in changed.values()):
            return dict(list(value.items())[:-1])
        return {key: value[key] if changed[key] is None else changed[key] for key in value}
    return None


@contextlib.contextmanager
def _time_limit(seconds: int):
    def handler(signum, frame):
        raise _Timeout()

    previous = signal.signal(signal.SIGALRM, handler)
    remaining = signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
        if remaining:
            signal.alarm(remaining)


# ----------------------------------------------------------------------------------------------------------
# mutations of rotlib functions


def _is_numeric(value: Any) -> bool:
    import numpy as np

    if isinstance(value, (bool, np.bool_, str)):
        return False
    try:
        array = np.asarray(value)
    except Exception:
        return False
    return array.dtype.kind in "fiuc" and array.size > 0


def _negate(value: Any) -> tuple[Any, bool]:
    import numpy as np

    if isinstance(value, (bool, np.bool_)):
        return (not value), True
    if isinstance(value, np.ndarray) and value.dtype == bool:
        return ~value, True
    if isinstance(value, tuple) and value:
        first, changed = _negate(value[0])
        return (first, *value[1:]), changed
    if _is_numeric(value) and np.any(np.asarray(value) != 0):
        return -np.asarray(value, dtype=float), True
    return value, False


def _scale(value: Any) -> tuple[Any, bool]:
    import numpy as np

    if isinstance(value, tuple) and value:
        first, changed = _scale(value[0])
        return (first, *value[1:]), changed
    if _is_numeric(value) and np.asarray(value).dtype.kind == "f" and np.any(np.asarray(value) != 0):
        return FACTOR * np.asarray(value), True
    return value, False


def _offset(value: Any) -> tuple[Any, bool]:
    """A constant added to the output; to every numeric part of a tuple (an axis and its angle alike: the other
    kinds change a tuple's first part only)."""
    import numpy as np

    if isinstance(value, tuple) and value:
        parts = [_offset(part) for part in value]
        return tuple(part for part, _ in parts), any(changed for _, changed in parts)
    if _is_numeric(value) and np.asarray(value).dtype.kind == "f":
        return np.asarray(value) + OFFSET, True
    return value, False


def _inverse(value: Any) -> tuple[Any, bool]:
    import numpy as np

    if isinstance(value, tuple) and value:
        first, changed = _inverse(value[0])
        return (first, *value[1:]), changed
    if isinstance(value, np.ndarray) and value.dtype.kind == "f":
        if value.ndim >= 2 and value.shape[-1] == value.shape[-2] and value.shape[-1] in (3, 4):
            if not np.allclose(value, np.swapaxes(value, -1, -2)):
                return np.swapaxes(value, -1, -2).copy(), True
        elif value.ndim >= 1 and value.shape[-1] == 4 and np.any(value[..., 1:] != 0):
            return value * np.array([1.0, -1.0, -1.0, -1.0]), True
    return value, False


def _swapcase_sequence(args: tuple, kwargs: dict) -> tuple[tuple, dict, bool]:
    def flip(value: Any) -> tuple[Any, bool]:
        if isinstance(value, str) and len(value) == 3 and set(value.lower()) <= set("xyz"):
            return value.swapcase(), True
        return value, False

    changed = False
    new_args = []
    for value in args:
        value, c = flip(value)
        changed |= c
        new_args.append(value)
    new_kwargs = {}
    for key, value in kwargs.items():
        value, c = flip(value)
        changed |= c
        new_kwargs[key] = value
    return tuple(new_args), new_kwargs, changed


def _constant_key(value: Any) -> Any:
    """What a "constant" mutant keys its remembered outputs by: a float output's shape (a tuple's, part by
    part); None for an output it leaves alone."""
    import numpy as np

    if isinstance(value, tuple) and value:
        keys = tuple(_constant_key(part) for part in value)
        return None if all(key is None for key in keys) else ("tuple", keys)
    if _is_numeric(value) and np.asarray(value).dtype.kind in "fc":
        return ("float", np.shape(value))
    return None


def _same_value(a: Any, b: Any) -> bool:
    import numpy as np

    if isinstance(a, tuple) and isinstance(b, tuple):
        return len(a) == len(b) and all(_same_value(x, y) for x, y in zip(a, b))
    try:
        return bool(np.array_equal(np.asarray(a), np.asarray(b)))
    except Exception:
        return a is b


def _called_by_chapter() -> bool:
    """Is the caller (this tool's wrappers skipped) the chapter's code (compiled as ``<stem:cell>``)?"""
    frame = sys._getframe(2)
    while frame is not None and frame.f_code.co_filename == __file__:
        frame = frame.f_back
    return frame is not None and frame.f_code.co_filename.startswith("<")


def mutant(original: Callable[..., Any], kind: str, applied: list[bool]) -> Callable[..., Any]:
    """``original`` broken in one way; ``applied[0]`` becomes True once the break changed a call."""
    depth = [0]
    remembered: dict[Any, Any] = {}   # "constant": the first output of each shape

    def broken(*args: Any, **kwargs: Any) -> Any:
        if depth[0]:  # only the outermost call is broken (a function that calls itself on a batch)
            return original(*args, **kwargs)
        depth[0] += 1
        try:
            if kind == "swap" and len(args) >= 2 and _is_numeric(args[0]) and _is_numeric(args[1]):
                applied[0] = True
                return original(args[1], args[0], *args[2:], **kwargs)
            if kind == "arg-sign" and args and _is_numeric(args[0]):
                applied[0] = True
                import numpy as np
                return original(-np.asarray(args[0], dtype=float), *args[1:], **kwargs)
            if kind == "convention":
                new_args, new_kwargs, changed = _swapcase_sequence(args, kwargs)
                if changed:
                    applied[0] = True
                    return original(*new_args, **new_kwargs)
                return original(*args, **kwargs)
            out = original(*args, **kwargs)
            if kind == "constant":  # the function ignores its arguments: a second call returns the first's output
                key = _constant_key(out)
                if key is None or not _called_by_chapter():
                    return out  # only the chapter's own calls (rotlib's iterations would not end)
                if key not in remembered:
                    remembered[key] = copy.deepcopy(out)
                    return out
                if not _same_value(remembered[key], out):
                    applied[0] = True
                return copy.deepcopy(remembered[key])
            transform = {"sign": _negate, "factor": _scale, "inverse": _inverse, "offset": _offset}.get(kind)
            if transform is None:
                return out
            new, changed = transform(out)
            if changed:
                applied[0] = True
            return new
        finally:
            depth[0] -= 1

    broken.__wrapped__ = original  # type: ignore[attr-defined]
    broken.__name__ = getattr(original, "__name__", "broken")
    return broken


def rotlib_targets() -> dict[str, Callable[..., Any]]:
    """The public functions of rotlib (rotlib.__all__), by name."""
    import rotlib

    return {name: getattr(rotlib, name) for name in rotlib.__all__
            if isinstance(getattr(rotlib, name), types.FunctionType)}


def rotlib_modules() -> list[types.ModuleType]:
    import importlib
    import pkgutil

    import rotlib

    for info in pkgutil.walk_packages(rotlib.__path__, "rotlib."):
        if info.name.split(".")[-1] in {"grade", "sandbox", "notebook_runner"}:
            continue
        with contextlib.suppress(Exception):
            importlib.import_module(info.name)
    return [module for name, module in sys.modules.items()
            if module is not None and (name == "rotlib" or name.startswith("rotlib."))]


def patch_everywhere(replacements: dict[Callable[..., Any], Callable[..., Any]]) -> None:
    """Every rotlib module global bound to a key of ``replacements`` is rebound to its value."""
    for module in rotlib_modules():
        namespace = vars(module)
        for name, value in list(namespace.items()):
            if isinstance(value, types.FunctionType) and value in replacements:
                namespace[name] = replacements[value]


def applicable(args: tuple, kwargs: dict, out: Any) -> set[str]:
    """The mutation kinds that would change this call (so the others are not run for nothing)."""
    kinds = {kind for kind, transform in (("sign", _negate), ("factor", _scale), ("inverse", _inverse),
                                          ("offset", _offset))
             if transform(out)[1]}
    if len(args) >= 2 and _is_numeric(args[0]) and _is_numeric(args[1]):
        kinds.add("swap")
    if args and _is_numeric(args[0]):
        kinds.add("arg-sign")
    if _swapcase_sequence(args, kwargs)[2]:
        kinds.add("convention")
    if _constant_key(out) is not None:
        kinds.add("constant")
    return kinds


def tracer(name: str, original: Callable[..., Any], recorder: Recorder) -> Callable[..., Any]:
    def traced(*args: Any, **kwargs: Any) -> Any:
        replacement = recorder.replacements.get(name)
        if replacement is not None:  # a mutant: a reference the chapter kept (in a dict, a closure) is broken too
            return replacement(*args, **kwargs)
        recorder.calls.add(name)
        out = original(*args, **kwargs)
        if len(recorder.kinds.get(name, ())) < len(MUTATIONS):
            with contextlib.suppress(Exception):
                recorder.kinds.setdefault(name, set()).update(applicable(args, kwargs, out))
        return out

    traced.__wrapped__ = original  # type: ignore[attr-defined]
    traced.__name__ = getattr(original, "__name__", name)
    return traced


def patch_verify(recorder: Recorder) -> Callable[[], None]:
    """verify.against remembers its call site; Report.assert_close records instead of raising.

    Returns the function that puts the originals back."""
    from rotlib import verify

    original_against = verify.against
    original_close = verify.Report.assert_close

    def against(*args: Any, **kwargs: Any) -> Any:
        frame = sys._getframe(1)
        check_id = frame.f_code.co_filename.strip("<>") + f":{frame.f_lineno}"
        try:
            report = original_against(*args, **kwargs)
        except Exception:
            recorder.record(check_id, "raise")
            raise
        recorder.verify_sites.add(check_id)
        recorder.reports[id(report)] = (report, check_id)  # the report is kept alive: its id stays unique
        return report

    def assert_close(self: Any, tol: float = 1e-12) -> Any:
        known = recorder.reports.get(id(self))
        if known is None:
            return original_close(self, tol)
        check_id = known[1]
        recorder.closed.add(check_id)
        try:
            original_close(self, tol)
            recorder.record(check_id, True)
        except AssertionError:
            recorder.record(check_id, False)
        return self

    verify.against = against  # type: ignore[assignment]
    verify.Report.assert_close = assert_close  # type: ignore[method-assign]

    def restore() -> None:
        verify.against = original_against  # type: ignore[assignment]
        verify.Report.assert_close = original_close  # type: ignore[method-assign]

    return restore


# ----------------------------------------------------------------------------------------------------------
# running a chapter


def _quiet_plots() -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import rotlib.plot

    def finish(fig: Any) -> Any:
        plt.close(fig)
        return fig

    rotlib.plot.finish = finish  # type: ignore[assignment]
    plt.show = lambda *a, **k: None  # type: ignore[assignment]


def _snapshot(value: Any) -> Any:
    """A copy of a value a later statement could change in place (arrays, containers, random generators)."""
    import numpy as np

    if isinstance(value, np.ndarray):
        return value.copy()
    if isinstance(value, (list, dict, set)):
        return copy.copy(value)
    if isinstance(value, np.random.Generator):
        return copy.deepcopy(value)
    if type(value).__name__ == "MutableDenseMatrix":
        return value.copy()
    return value


def _mutable(value: Any) -> bool:
    import numpy as np

    return isinstance(value, (np.ndarray, list, dict, set, np.random.Generator)) or \
        type(value).__name__ == "MutableDenseMatrix"


def _from_rotlib(value: Any) -> bool:
    """rotlib itself, one of its modules or functions (traced or not)."""
    if isinstance(value, types.ModuleType):
        return value.__name__ == "rotlib" or value.__name__.startswith("rotlib.")
    module = getattr(getattr(value, "__wrapped__", value), "__module__", None) or ""
    return module == "rotlib" or module.startswith("rotlib.")


@dataclass
class Baseline:
    """What each statement did in the unchanged run: the rotlib functions it called and the names it bound."""
    calls: list[set[str]]
    written: list[dict[str, Any]]      # name -> value right after the statement (copied if mutable)


def run_baseline(statements: list[Statement], namespace: dict[str, Any], recorder: Recorder) -> Baseline:
    import numpy as np

    calls: list[set[str]] = []
    written: list[dict[str, Any]] = []
    for index, statement in enumerate(statements):
        before = dict(namespace)
        recorder.calls = set()
        try:
            with contextlib.redirect_stdout(io.StringIO()), warnings.catch_warnings():
                warnings.simplefilter("ignore")
                exec(statement.code, namespace)
        except BaseException as error:
            raise RuntimeError(f"the chapter's code does not run unchanged (statement {index}):\n"
                               f"{traceback.format_exc()}") from error
        calls.append(recorder.calls)
        changed = {name for name, value in namespace.items() if name not in before or before[name] is not value}
        if recorder.calls or statement.reads & recorder.derived:  # a rotlib function entered these values
            recorder.derived |= changed | {n for n in statement.reads if n in namespace and _mutable(namespace[n])
                                           and not isinstance(namespace[n], np.random.Generator)
                                           and not sympy_rule.is_sympy(namespace[n])}  # rotlib never edits SymPy
        recorder.derived |= {name for name in changed if _from_rotlib(namespace[name])}
        changed |= {name for name in statement.reads if name in namespace and _mutable(namespace[name])}
        written.append({name: _snapshot(namespace[name]) for name in changed})
    return Baseline(calls, written)


def replay_mutant(statements: list[Statement], baseline: Baseline, start: int, namespace: dict[str, Any],
                  recorder: Recorder, name: str, broken: Callable[..., Any],
                  bound: set[int]) -> None:
    """From statements[start] on, run what the mutation can change and restore the rest from the baseline.

    The namespace before ``start`` is rebuilt from the baseline's bindings. A statement runs again if it
    called the broken function in the baseline, or reads (itself or through a function the chapter defined)
    a name that a statement run again has bound; every other statement's bindings are restored as they were.
    """
    keep = {REC: recorder, "__name__": "__main__", "__builtins__": namespace.get("__builtins__")}
    namespace.clear()  # the same dict: the chapter's functions keep it as their globals
    namespace.update(keep)

    def restore(values: dict[str, Any]) -> None:
        for key, value in values.items():
            namespace[key] = broken if id(value) in bound else _snapshot(value)

    for index in range(start):
        restore(baseline.written[index])
    function_reads: dict[str, set[str]] = {}
    for index in range(start):
        if statements[index].defines:
            function_reads[statements[index].defines] = statements[index].reads
    tainted: set[str] = set()
    for index in range(start, len(statements)):
        statement = statements[index]
        reads = set(statement.reads)
        pending = list(reads & set(function_reads))
        while pending:  # the globals read by the chapter's functions this statement may call
            extra = function_reads.pop(pending.pop(), set()) - reads
            reads |= extra
            pending.extend(extra & set(function_reads))
        if statement.defines:
            function_reads[statement.defines] = statement.reads
        if name in baseline.calls[index] or reads & tainted:
            try:
                with contextlib.redirect_stdout(io.StringIO()), warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    exec(statement.code, namespace)
            except Exception:
                for check_id in statement.check_ids:  # a statement that raises fails the checks it holds
                    recorder.record(check_id, "raise")
            tainted |= set(baseline.written[index])
        else:
            restore(baseline.written[index])


def _read_all(read_fd: int, pid: int, timeout: float | None) -> bytes | None:
    """Everything the child writes until it exits; None if it runs past the timeout (it is killed)."""
    chunks: list[bytes] = []
    if timeout is None:  # wait as long as it takes, blocked in read (no polling)
        with os.fdopen(read_fd, "rb") as pipe:
            data = pipe.read()
        os.waitpid(pid, 0)
        return data
    deadline = time.monotonic() + timeout
    os.set_blocking(read_fd, False)
    try:
        while True:
            try:
                chunk = os.read(read_fd, 1 << 16)
            except BlockingIOError:
                chunk = None
            if chunk:
                chunks.append(chunk)
                continue
            if chunk == b"":  # the child closed its end: it has finished
                os.waitpid(pid, 0)
                return b"".join(chunks)
            if time.monotonic() > deadline:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
                return None
            time.sleep(0.005)
    finally:
        os.close(read_fd)


def in_child(work: Callable[[], Any], timeout: float) -> Any:
    """``work()`` in a forked child (what it changes stays there); its picklable result, or None if the child
    failed or ran past ``timeout`` (then it is killed)."""
    read_fd, write_fd = os.pipe()
    sys.stdout.flush()
    sys.stderr.flush()
    pid = os.fork()
    if pid == 0:  # the child
        os.close(read_fd)
        code = 0
        try:
            result = work()
            with os.fdopen(write_fd, "wb") as pipe:
                pickle.dump(result, pipe)
        except BaseException:
            traceback.print_exc()
            code = 1
        os._exit(code)
    os.close(write_fd)
    data = _read_all(read_fd, pid, timeout)
    return pickle.loads(data) if data else None


def run_without_assumptions(statements: list[Statement], recorder: Recorder, timeout: float) -> dict[str, str] | None:
    """The whole chapter once more, from its first statement, in a forked child where every SymPy Symbol is
    created without its assumptions (``real=True``, ``positive=True``, ... are dropped). Returns each check's
    outcome there (None if the child ran past ``timeout``): a SymPy check that fails or raises uses its
    assumptions somewhere in its derivation; one that passes holds before any assumption is used."""
    def work() -> dict[str, str]:
        sympy_rule.create_symbols_without_assumptions()
        recorder.outcome = {}
        recorder.symbolic = False
        namespace: dict[str, Any] = {REC: recorder, "__name__": "__main__"}
        for statement in statements:
            try:
                with contextlib.redirect_stdout(io.StringIO()), warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    exec(statement.code, namespace)
            except Exception:
                for check_id in statement.check_ids:
                    recorder.record(check_id, "raise")
        return recorder.outcome

    return in_child(work, timeout)


def run_mutant(statements: list[Statement], baseline: Baseline, start: int, namespace: dict[str, Any],
               recorder: Recorder, name: str, kind: str, original: Callable[..., Any],
               traced: Callable[..., Any], timeout: float) -> dict[str, Any] | None:
    """Replay the chapter from statements[start] in a forked child with ``original`` broken by ``kind``."""
    def work() -> dict[str, Any]:
        applied = [False]
        broken = mutant(original, kind, applied)
        patch_everywhere({traced: broken})
        recorder.replacements = {name: broken}
        recorder.outcome = {}
        recorder.symbolic = False
        replay_mutant(statements, baseline, start, namespace, recorder, name, broken, {id(traced), id(original)})
        return {"applied": applied[0], "outcome": recorder.outcome}

    return in_child(work, timeout)


@dataclass
class ChapterResult:
    stem: str
    checks: dict[str, Check]
    mutations: list[dict[str, Any]]
    unclosed: list[str]
    seconds: float
    only: list[str] | None = None   # the functions mutated, when not all of the chapter's
    undecided: list[str] = field(default_factory=list)  # symbolic checks whose perturbations ran out of time
    sympy_rule: dict[str, dict[str, Any]] = field(default_factory=dict)  # SymPy check -> sympy_rule.judge
    numeric_judged: set[str] = field(default_factory=set)  # rotlib-free checks judged by perturbed inputs
    formula_judged: set[str] = field(default_factory=set)  # rotlib-free checks whose formula was made wrong

    def vacuous(self) -> list[str]:
        """The SymPy checks that the literal rule counts as checks that cannot fail (tools/sympy_rule.py)."""
        return sorted(cid for cid, rule in self.sympy_rule.items() if rule["vacuous"])

    def dead(self) -> list[Check]:
        """The checks that no mutation fails, and the SymPy checks true before any assumption is used whatever
        their inputs (``vacuous``). With only some functions mutated (``only``), a check is judged only if its
        own statement calls one of them: it cannot fail if no mutation of those fails it. With no function
        mutated (``only == []``, ``--no-mutants``), the checks judged by perturbing their inputs are judged."""
        vacuous = set(self.vacuous())

        def judged(c: Check) -> bool:
            if self.only is None:
                return True
            perturbed = c.id in self.sympy_rule or c.id in self.numeric_judged or c.id in self.formula_judged
            return bool(c.calls & set(self.only)) or (not self.only and perturbed)

        return [c for c in self.checks.values() if c.reached and c.id not in self.unclosed
                and c.id not in self.undecided and (c.id in vacuous or (not c.killed_by and judged(c)))]

    def rule_counts(self) -> dict[str, int]:
        """How many SymPy checks fall in each class of the literal rule (tools/sympy_rule.py)."""
        rules = self.sympy_rule.values()
        under = [r for r in rules if r["under_assumptions"]]
        return {"sympy_checks": len(self.sympy_rule), "under_assumptions": len(under),
                "assumptions_used": sum(r["without_assumptions"] is False for r in under),
                "assumptions_unused": sum(bool(r["without_assumptions"]) for r in under),
                "before_any_simplification": sum(bool(r["structural"]) for r in rules),
                "vacuous": sum(bool(r["vacuous"]) for r in rules),
                "undecided": sum(r["without_assumptions"] is None or r["structural"] is None for r in rules)}


def mutate_chapter(stem: str, only: list[str] | None = None, timeout: float = 300.0,
                   path: Path | None = None, log: Callable[[str], None] = print) -> ChapterResult:
    """Run one chapter unchanged, then every mutation of every rotlib function it calls (see replay_mutant)."""
    start_time = time.monotonic()
    path = path or CHAPTERS / f"{stem}.md"
    statements, checks, tests, names, expressions = compile_chapter(stem, code_cells(path))
    _quiet_plots()
    targets = rotlib_targets()
    recorder = Recorder(tests, names, symbolic=True, expressions=expressions)
    recorder.sources = {cid: check.source for cid, check in checks.items()}
    restore_verify = patch_verify(recorder)
    traced = {original: tracer(name, original, recorder) for name, original in targets.items()}
    patch_everywhere(traced)
    namespace: dict[str, Any] = {REC: recorder, "__name__": "__main__"}
    mutations: list[dict[str, Any]] = []
    try:
        try:
            baseline = run_baseline(statements, namespace, recorder)
        except RuntimeError as error:
            raise RuntimeError(f"{stem}: {error}") from None
        failing = [cid for cid, state in recorder.outcome.items() if state != "pass"]
        if failing:
            raise RuntimeError(f"{stem}: checks fail without any mutation: {failing}")
        for check_id in set(recorder.outcome) | recorder.verify_sites:
            if check_id in checks:
                checks[check_id].reached = True
        first_call: dict[str, int] = {}
        for index, (statement, called) in enumerate(zip(statements, baseline.calls)):
            for name in called:
                first_call.setdefault(name, index)
            for check_id in statement.check_ids:
                checks[check_id].calls.update(called)
        baseline_outcome = dict(recorder.outcome)
        if recorder.sympy_rule:  # the literal SymPy rule: the chapter again, its symbols without assumptions
            plain = run_without_assumptions(statements, recorder, timeout)
            for check_id, rule in recorder.sympy_rule.items():
                rule["without_assumptions"] = None if plain is None or check_id not in plain \
                    else plain[check_id] == "pass"
        wanted = sorted(first_call) if only is None else [n for n in only if n in first_call]
        if only is not None and set(only) - set(first_call):
            log(f"  {stem}: not called by the chapter, skipped: {sorted(set(only) - set(first_call))}")
        for name in wanted:
            original = targets[name]
            for kind in [k for k in MUTATIONS if k in recorder.kinds.get(name, ())]:
                result = run_mutant(statements, baseline, first_call[name], namespace, recorder, name, kind,
                                    original, traced[original], timeout)
                entry = {"function": name, "kind": kind, "applied": bool(result and result["applied"]),
                         "timeout": result is None, "killed": []}
                if result is not None and result["applied"]:
                    for check_id, state in result["outcome"].items():
                        if state != "pass" and check_id in checks:
                            checks[check_id].killed_by.append(f"{name}/{kind}")
                            entry["killed"].append(check_id)
                if entry["applied"] or entry["timeout"]:
                    mutations.append(entry)
    finally:
        patch_everywhere({wrapper: original for original, wrapper in traced.items()})
        restore_verify()
    for check_id, kills in recorder.symbolic_kills.items():
        checks[check_id].killed_by.extend(kills)
    unclosed = sorted(cid for cid, c in checks.items() if c.kind == "verify" and c.reached
                      and cid not in recorder.closed)
    del baseline_outcome
    undecided = sorted(cid for cid in recorder.undecided if not checks[cid].killed_by)
    return ChapterResult(stem, checks, mutations, unclosed, time.monotonic() - start_time, only, undecided,
                         dict(recorder.sympy_rule), set(recorder.numeric_judged), set(recorder.formula_judged))


def report_chapter(result: ChapterResult) -> None:
    reached = [c for c in result.checks.values() if c.reached]
    applied = [m for m in result.mutations if m["applied"]]
    print(f"{result.stem}: {len(reached)} checks, {len(applied)} mutations of "
          f"{len({m['function'] for m in applied})} functions, {len(result.dead())} checks no mutation "
          f"fails, {len(result.unclosed)} unchecked verify reports ({result.seconds:.0f} s)", flush=True)
    vacuous = set(result.vacuous())
    for check in result.dead():
        why = ("true before any simplification or assumption, whatever its inputs" if check.id in vacuous
               else f"its statement calls: {', '.join(sorted(check.calls)) or 'no rotlib function'}")
        print(f"  CANNOT FAIL {check.id}: {check.source}  ({why})")
    counts = result.rule_counts()
    print(f"  sympy rule: {counts['sympy_checks']} SymPy checks, {counts['under_assumptions']} under assumptions "
          f"({counts['assumptions_used']} use them, {counts['assumptions_unused']} hold without them), "
          f"{counts['before_any_simplification']} hold before any simplification or assumption, "
          f"{counts['vacuous']} of them whatever their inputs, {counts['undecided']} undecided")
    for check_id in result.unclosed:
        print(f"  NEVER ASSERTED {check_id}: {result.checks[check_id].source}")
    for check_id in result.undecided:
        print(f"  UNDECIDED (perturbed sympy check ran out of time) {check_id}: {result.checks[check_id].source}")
    for m in result.mutations:
        if m["timeout"]:
            print(f"  timeout: {m['function']}/{m['kind']}")
    sys.stdout.flush()


def totals(results: list[ChapterResult]) -> tuple[int, int, int]:
    """(checks reached, mutations applied, checks that no mutation fails + verify reports never asserted)"""
    return (sum(sum(c.reached for c in r.checks.values()) for r in results),
            sum(sum(m["applied"] for m in r.mutations) for r in results),
            sum(len(r.dead()) + len(r.unclosed) for r in results))


def rule_totals(results: list[ChapterResult]) -> dict[str, int]:
    """The literal SymPy rule's counts over all chapters (ChapterResult.rule_counts)."""
    counts: dict[str, int] = {}
    for r in results:
        for key, value in r.rule_counts().items():
            counts[key] = counts.get(key, 0) + value
    return counts


def write_json(path: Path, results: list[ChapterResult]) -> None:
    checks, mutations, dead = totals(results)
    path.write_text(json.dumps({
        "checks": checks, "mutations": mutations, "cannot_fail": dead, "sympy_rule": rule_totals(results),
        "chapters": {r.stem: {
            "seconds": round(r.seconds, 1),
            "functions": r.only,
            "mutations": r.mutations,
            "cannot_fail": [c.id for c in r.dead()],
            "checks": {cid: {"kind": c.kind, "source": c.source, "calls": sorted(c.calls),
                             "reached": c.reached, "killed_by": c.killed_by} for cid, c in r.checks.items()},
            "unclosed": r.unclosed, "undecided": r.undecided, "numeric_judged": sorted(r.numeric_judged),
            "formula_judged": sorted(r.formula_judged),
            "sympy_rule": {"counts": r.rule_counts(), "checks": r.sympy_rule}} for r in results}}, indent=1))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sample", action="store_true", help=f"the fast sample: {SAMPLE}")
    parser.add_argument("--chapter", action="append", help="a chapter's stem (repeatable); default: all")
    parser.add_argument("--function", action="append", help="only these rotlib functions (repeatable)")
    parser.add_argument("--path", type=Path, help="a MyST notebook outside chapters/ (with one --chapter name)")
    parser.add_argument("--timeout", type=float, default=300.0, help="seconds per mutant (default 300)")
    parser.add_argument("--json", type=Path, help="write the results as JSON here")
    parser.add_argument("--no-mutants", action="store_true",
                        help="no mutant: the unchanged run, the perturbed inputs and the literal SymPy rule")
    args = parser.parse_args(argv)

    sys.path.insert(0, str(ROOT))
    if args.sample:
        plan: dict[str, list[str] | None] = dict(SAMPLE)
    elif args.chapter:
        plan = {stem: args.function for stem in args.chapter}
    else:
        plan = {path.stem: args.function for path in sorted(CHAPTERS.glob("*.md"))}
    if args.no_mutants:
        plan = {stem: [] for stem in plan}
    results: list[ChapterResult] = []
    broken: list[str] = []
    for stem, only in plan.items():
        try:
            result = mutate_chapter(stem, only, args.timeout, path=args.path)
        except RuntimeError as error:  # the chapter does not run, or fails, unchanged: say so, go on
            print(f"{stem}: ERROR {error}", flush=True)
            broken.append(stem)
            continue
        results.append(result)
        report_chapter(result)
        if args.json:  # after each chapter, so that a long run's partial results can be read
            write_json(args.json, results)
    total_checks, total_mutations, total_dead = totals(results)
    print(f"total: {total_checks} checks, {total_mutations} mutations, {total_dead} checks no mutation fails")
    rule = rule_totals(results)
    print(f"sympy rule: {rule['sympy_checks']} SymPy checks, {rule['under_assumptions']} under assumptions "
          f"({rule['assumptions_used']} use them, {rule['assumptions_unused']} hold without them), "
          f"{rule['before_any_simplification']} hold before any simplification or assumption, "
          f"{rule['vacuous']} of them whatever their inputs (counted above)")
    if broken:
        print(f"chapters that do not run unchanged: {broken}")
    return 1 if total_dead or broken else 0


if __name__ == "__main__":
    sys.exit(main())
