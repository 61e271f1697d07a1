"""The literal SymPy rule of tools/mutate_chapters.py: is a SymPy check true before any assumption is used?

Issue 25: "For SymPy identities, a check that simplifies to True before any assumption is used counts the same"
(as a check that no mutation can fail). tools/mutate_chapters.py calls :func:`judge` on every SymPy check that
passes (an ``assert`` whose test reads a SymPy expression or matrix, or a container of them) and evaluates its
test twice more:

``without assumptions``
    the whole chapter runs once more (tools/mutate_chapters.py's ``run_without_assumptions``, a forked child)
    with every Symbol created without its assumptions (``real=True``, ``positive=True``, ... dropped:
    :func:`create_symbols_without_assumptions`), so that an assumption used anywhere in a check's derivation
    counts. A check that fails or raises there *uses* its assumptions. One that still holds is an identity
    over the complex numbers: its assumptions are not used, which is not a defect by itself (Brahmagupta's
    identity holds for complex ``a, b, c, d`` although the chapter declares them real).

``before any simplification or assumption``
    the check's own test again, at the point where it runs, with every Symbol carrying an assumption replaced,
    everywhere in the chapter's namespace (the check's inputs, the globals of the chapter's helper functions,
    their default arguments), by a plain Symbol of the same name, ``refine`` / ``ask`` deciding nothing, and
    every SymPy simplifier or rewriter the test calls (``simplify``, ``trigsimp``, ``expand``, ``factor``,
    ``rewrite``, ``equals``, ... as functions or methods) returning its argument unchanged. A check that still
    holds is decided by SymPy's automatic evaluation alone, before any mathematics or assumption.

Which of those count the same as a check no mutation fails (the judgement, ``vacuous``)? Holding before any
simplification is not vacuous by itself: SymPy does real mathematics when it builds an expression
(``cos(pi/2 - t)`` becomes ``sin(t)``, ``I**2`` becomes ``-1``), and a derived matrix that comes out equal to
the typed one already at construction is a real check. It is vacuous when, in addition, its truth does not
depend on what it compares: the check also holds before any simplification or assumption when each SymPy input
it reads is replaced, one at a time, by an unrelated value (``x -> x + eps``; a matrix also made rank-deficient,
:func:`degenerate`), *and* its own formula made wrong does not fail it (:func:`alternatives`: each function the
chapter defined that it calls scaled by ``1 + eps``, a product's operands or a call's arguments swapped, a
transpose dropped, a sum made a difference, an exponent moved by one; each sub-expression everywhere it occurs
at once). ``simplify(x - x) == 0`` and an expression compared with itself after a substitution are such checks;
``same_matrix(derived, stated)`` is not, and neither is an identity in general symbols between two different
constructions (``a^T M b = tr(M^T a b^T)``, ``q q* = |q|^2`` with the chapter's product): it holds whatever
its inputs are, as an identity must, but a wrong formula on one side fails it.
The caller (``Recorder``) counts the vacuous ones among the checks that cannot fail (besides its own perturbation
with simplification on), and reports the counts of the other classes.
"""

from __future__ import annotations

import ast
import contextlib
import copy
import types
from typing import Any, Callable, Iterator

#: sympy functions that simplify or rewrite (module attributes; the chapters call them as ``sp.<name>``)
SIMPLIFIERS = ("simplify", "trigsimp", "expand", "factor", "cancel", "together", "nsimplify", "ratsimp",
               "radsimp", "powsimp", "powdenest", "expand_trig", "expand_complex", "expand_log", "expand_mul",
               "expand_power_base", "expand_power_exp", "expand_func", "logcombine", "combsimp", "gammasimp",
               "signsimp", "collect", "apart", "refine", "factor_terms", "exptrigsimp", "trigsimp_groebner")
#: methods of expressions and matrices that simplify or rewrite
METHODS = ("simplify", "trigsimp", "expand", "factor", "cancel", "together", "nsimplify", "ratsimp", "radsimp",
           "powsimp", "rewrite", "refine", "equals", "expand_trig")


def create_symbols_without_assumptions() -> None:
    """From now on (in this process: a forked child), ``Symbol(name, real=True, ...)`` is ``Symbol(name)``."""
    from sympy.core.symbol import Symbol

    original = Symbol.__new__

    def new(cls: type, name: str, **assumptions: Any) -> Any:
        if cls is Symbol:
            assumptions = {k: v for k, v in assumptions.items() if k == "commutative"}
        return original(cls, name, **assumptions)

    Symbol.__new__ = new  # type: ignore[method-assign]


def is_sympy(value: Any) -> bool:
    """A SymPy expression or matrix, or a list / tuple / set / dict holding one (one level deep)."""
    import sympy as sp

    if isinstance(value, (sp.Basic, sp.MatrixBase)):
        return True
    if isinstance(value, dict):
        return any(isinstance(v, (sp.Basic, sp.MatrixBase)) for v in (*value.keys(), *value.values()))
    if isinstance(value, (list, tuple, set, frozenset)):
        return any(isinstance(v, (sp.Basic, sp.MatrixBase)) for v in value)
    return False


def perturbed(value: Any, eps: Any) -> Any:
    """``value + eps`` for a SymPy expression, ``+ eps`` in every entry of a matrix, and every SymPy entry of a
    list / tuple / set / dict perturbed at once (a check reading ``derived[axis]`` sees it, whatever ``axis``
    is); None for anything else."""
    import sympy as sp

    if isinstance(value, sp.MatrixBase):
        return value + eps * sp.ones(*value.shape)
    if isinstance(value, sp.Expr):
        return value + eps
    if isinstance(value, dict) and is_sympy(value):
        return {k: (v if perturbed(v, eps) is None or isinstance(v, (list, tuple, dict)) else perturbed(v, eps))
                for k, v in value.items()}
    if isinstance(value, (list, tuple)) and is_sympy(value):
        items = [v if perturbed(v, eps) is None or isinstance(v, (list, tuple, dict)) else perturbed(v, eps)
                 for v in value]
        return type(value)(items) if isinstance(value, list) else tuple(items)
    if isinstance(value, (set, frozenset)) and is_sympy(value):  # a set of exact values: each moved
        return type(value)(v + eps if isinstance(v, sp.Expr) else v for v in value)
    return None


def degenerate(value: Any) -> Any:
    """A SymPy matrix with two rows or more, its last row replaced by its first (a rank, a determinant, a set of
    eigenvalues changes: ``perturbed`` keeps a full rank full); None for anything else."""
    import sympy as sp

    if isinstance(value, sp.MatrixBase) and value.rows >= 2 and value.row(-1) != value.row(0):
        copied = sp.Matrix(value)
        copied[copied.rows - 1, :] = copied.row(0)
        return copied
    return None


def _assumed_symbols(value: Any) -> set:
    import sympy as sp

    if isinstance(value, (sp.Basic, sp.MatrixBase)):
        return {s for s in value.free_symbols if isinstance(s, sp.Symbol) and _has_assumptions(s)}
    if isinstance(value, dict):
        return set().union(*(_assumed_symbols(v) for v in (*value.keys(), *value.values())))
    if isinstance(value, (list, tuple)):
        return set().union(*(_assumed_symbols(v) for v in value))
    return set()


def _has_assumptions(symbol: Any) -> bool:
    return any(key != "commutative" for key in getattr(symbol, "_assumptions_orig", symbol.assumptions0))


def _replace(value: Any, mapping: dict) -> Any:
    import sympy as sp

    if isinstance(value, (sp.Basic, sp.MatrixBase)):
        return value.xreplace(mapping)
    if isinstance(value, dict):
        return {_replace(k, mapping): _replace(v, mapping) for k, v in value.items()}
    if isinstance(value, list):
        return [_replace(v, mapping) for v in value]
    if isinstance(value, tuple):
        return tuple(_replace(v, mapping) for v in value)
    return value


def under_assumptions(names: list[str], scope: dict[str, Any], source: str) -> bool:
    """Does the check read a symbol with assumptions, or ask SymPy's assumption system (refine, ask, Q)?"""
    if any(word in source for word in ("refine(", "ask(", "Q.", "assuming(")):
        return True
    return any(_assumed_symbols(scope.get(name)) for name in names)


def drop_plan(namespaces: list[dict[str, Any]]) -> tuple[list[tuple[dict, str, Any, Any]],
                                                          list[tuple[types.FunctionType, tuple, tuple]]]:
    """What dropping the assumptions changes: (namespace, name, value, plain value) for every SymPy value, and
    (function, defaults, plain defaults) for the chapter's functions with SymPy default arguments."""
    import sympy as sp

    symbols: set = set()
    for namespace in namespaces:
        for value in namespace.values():
            symbols |= _assumed_symbols(value)
            if isinstance(value, types.FunctionType) and value.__defaults__:
                symbols |= _assumed_symbols(tuple(value.__defaults__))
    mapping = {s: sp.Symbol(s.name) for s in symbols}
    values: list[tuple[dict, str, Any, Any]] = []
    defaults: list[tuple[types.FunctionType, tuple, tuple]] = []
    if not mapping:
        return values, defaults
    for namespace in namespaces:
        for name, value in list(namespace.items()):
            if is_sympy(value):
                values.append((namespace, name, value, _replace(value, mapping)))
            elif isinstance(value, types.FunctionType) and value.__defaults__ and \
                    _assumed_symbols(tuple(value.__defaults__)):
                defaults.append((value, value.__defaults__, _replace(tuple(value.__defaults__), mapping)))
    return values, defaults


@contextlib.contextmanager
def assumptions_dropped(plan: tuple[list, list]) -> Iterator[None]:
    """Every assumption-bearing Symbol made plain (``drop_plan``); refine and ask decide nothing."""
    import sympy as sp

    values, defaults = plan
    patched: list[tuple[Any, str, Any]] = []
    try:
        for namespace, name, _, plain in values:
            namespace[name] = plain
        for function, _, plain_defaults in defaults:
            function.__defaults__ = plain_defaults
        # refine and ask decide nothing: an assumption-free refine is the identity
        for owner, name, replacement in ((sp, "refine", lambda expr, *a, **k: expr),
                                         (sp, "ask", lambda *a, **k: None)):
            patched.append((owner, name, getattr(owner, name)))
            setattr(owner, name, replacement)
        yield
    finally:
        for owner, name, original in reversed(patched):
            setattr(owner, name, original)
        for function, original_defaults, _ in defaults:
            function.__defaults__ = original_defaults
        for namespace, name, value, _ in values:
            namespace[name] = value


@contextlib.contextmanager
def simplification_off(namespaces: list[dict[str, Any]]) -> Iterator[None]:
    """SymPy's simplifiers and rewriters return their argument unchanged (functions and methods)."""
    import sympy as sp

    def unchanged(expr: Any = None, *args: Any, **kwargs: Any) -> Any:
        return expr

    def method_unchanged(self: Any, *args: Any, **kwargs: Any) -> Any:
        return self

    def method_equals(self: Any, other: Any, *args: Any, **kwargs: Any) -> bool:
        return self == other

    originals = {name: getattr(sp, name) for name in SIMPLIFIERS if hasattr(sp, name)}
    patched: list[tuple[Any, str, Any]] = []
    try:
        for name, original in originals.items():
            patched.append((sp, name, original))
            setattr(sp, name, unchanged)
        for namespace in namespaces:  # `from sympy import simplify` bound the function in the chapter
            for name, value in list(namespace.items()):
                for original in originals.values():
                    if value is original:
                        patched.append((namespace, name, value))
                        namespace[name] = unchanged
        for example in (sp.Symbol("x"), sp.Matrix([[1]]), sp.Eq(sp.Symbol("x"), 1)):
            for name in METHODS:
                owner = next((cls for cls in type(example).__mro__ if name in cls.__dict__), None)
                if owner is None or any(o is owner and n == name for o, n, _ in patched):
                    continue
                patched.append((owner, name, owner.__dict__[name]))
                if name == "equals":
                    setattr(owner, name, method_equals)
                elif name == "simplify" and issubclass(owner, sp.MatrixBase) and owner is not sp.MatrixBase:
                    setattr(owner, name, lambda self, *a, **k: None)  # in place on mutable matrices
                else:
                    setattr(owner, name, method_unchanged)
        yield
    finally:
        for owner, name, original in reversed(patched):
            if isinstance(owner, dict):
                owner[name] = original
            else:
                setattr(owner, name, original)


class _Rewrite(ast.NodeTransformer):
    """Every sub-expression whose text is ``target`` replaced by ``rewrite(node)``."""

    def __init__(self, target: str, rewrite: Callable[[Any], ast.expr]):
        self.target = target
        self.rewrite = rewrite

    def visit(self, node: ast.AST) -> ast.AST:
        if isinstance(node, ast.expr) and ast.unparse(node) == self.target:
            return self.rewrite(node)
        return self.generic_visit(node)


#: the claim mutations: kind -> (does it apply to this node?, the node rewritten)
REWRITES: dict[str, tuple[Callable[[Any], bool], Callable[[Any], ast.expr]]] = {
    "swap-product": (lambda n: isinstance(n, ast.BinOp) and isinstance(n.op, (ast.Mult, ast.MatMult))
                     and not (_is_number(n.left) or _is_number(n.right)),
                     lambda n: ast.BinOp(left=n.right, op=n.op, right=n.left)),
    "sum-to-difference": (lambda n: isinstance(n, ast.BinOp) and isinstance(n.op, ast.Add),
                          lambda n: ast.BinOp(left=n.left, op=ast.Sub(), right=n.right)),
    "exponent-by-one": (lambda n: isinstance(n, ast.BinOp) and isinstance(n.op, ast.Pow),
                        lambda n: ast.BinOp(left=n.left, op=ast.Pow(),
                                            right=ast.BinOp(left=n.right, op=ast.Add(), right=ast.Constant(1)))),
    # unless both are numbers: zeros(2, 1) -> zeros(1, 2) is a shape
    "swap-arguments": (lambda n: isinstance(n, ast.Call) and len(n.args) >= 2
                       and not any(isinstance(a, ast.Starred) for a in n.args[:2])
                       and not all(_is_number(a) for a in n.args[:2]),
                       lambda n: ast.Call(func=n.func, args=[n.args[1], n.args[0], *n.args[2:]],
                                          keywords=n.keywords)),
    "drop-transpose": (lambda n: isinstance(n, ast.Attribute) and n.attr == "T", lambda n: n.value),
}


def _is_number(node: ast.expr) -> bool:
    return isinstance(node, ast.Constant) or (isinstance(node, ast.UnaryOp) and isinstance(node.operand, ast.Constant))


def claim_mutants(expression: ast.expr, filename: str = "<claim>") -> list[tuple[str, types.CodeType]]:
    """The check's own formula typed wrong in the ways a derivation goes wrong, each sub-expression everywhere
    it occurs at once (so that a formula compared with itself stays true): the operands of a product swapped
    (``A * B`` -> ``B * A``, numbers excepted), a sum turned into a difference (``A + B`` -> ``A - B``; a
    difference is left alone: ``x - x`` would become ``x + x``), an exponent moved by one (``A ** n`` ->
    ``A ** (n + 1)``), the first two arguments of a call swapped (unless both are numbers: a shape), a
    transpose dropped.
    Returns (label, compiled test) for each mutated text that differs from the original."""
    targets = [(kind, _Rewrite(ast.unparse(node), rewrite)) for node in ast.walk(expression)
               for kind, (applies, rewrite) in REWRITES.items() if applies(node)]
    original = ast.unparse(expression)
    mutants: dict[str, tuple[str, types.CodeType]] = {}
    for kind, transformer in targets:
        tree = ast.fix_missing_locations(transformer.visit(copy.deepcopy(expression)))
        text = ast.unparse(tree)
        if text != original and text not in mutants:
            mutants[text] = (f"{kind}:{transformer.target}", compile(ast.Expression(tree), filename, "eval"))
    return list(mutants.values())


def chapter_functions(names: list[str], scope: dict[str, Any], g: dict[str, Any]) -> list[str]:
    """The names a check reads that are functions the chapter defined (``def`` or ``lambda`` in its namespace)."""
    return [name for name in names if isinstance(scope.get(name), types.FunctionType)
            and scope[name].__globals__ is g]


def scaled_function(function: Any, eps: Any, namespaces: list[dict[str, Any]]) -> Any:
    """``function`` with its SymPy output scaled by ``1 + eps`` in every call (a zero stays zero, so that
    ``f(x - x) == 0`` stays true); a call where it is the identity on its one argument with SymPy's simplifiers
    off (a simplification wrapper: ``simplified(M)``) is left unchanged."""
    import sympy as sp

    def scaled(*args: Any, **kwargs: Any) -> Any:
        out = function(*args, **kwargs)
        if len(args) == 1 and not kwargs and isinstance(args[0], (sp.Basic, sp.MatrixBase)):
            with simplification_off(namespaces):
                if function(*args) == args[0]:
                    return out
        if isinstance(out, (sp.Expr, sp.MatrixBase)):
            return out * (1 + eps)
        return out

    return scaled


def _holds(test: types.CodeType, g: dict[str, Any], l: dict[str, Any]) -> bool:
    try:
        return bool(eval(test, g, l))
    except Exception:
        return False


def fails(test: types.CodeType, env: dict[str, Any]) -> bool:
    """Does the test come out false? (One that raises shows nothing about the mathematics: not a failure.)"""
    try:
        return not bool(eval(test, env))
    except Exception:
        return False


def alternatives(test: types.CodeType, names: list[str], g: dict[str, Any], scope: dict[str, Any],
                 expression: ast.expr | None, eps: Any,
                 namespaces: list[dict[str, Any]]) -> list[tuple[str, types.CodeType, dict[str, Any]]]:
    """The check made wrong where it is written, each as (label, test, namespace): each function the chapter
    defined that it calls, scaled (:func:`scaled_function`), and each of its :func:`claim_mutants`. A real
    identity between two different constructions fails under one of them; ``simplify(x - x) == 0`` and an
    expression against itself after a substitution do not."""
    out: list[tuple[str, types.CodeType, dict[str, Any]]] = []
    for name in chapter_functions(names, scope, g):
        env = dict(scope)
        env[name] = scaled_function(scope[name], eps, namespaces)
        out.append((f"chapter-function:{name}", test, env))
    if expression is not None:
        out.extend((label, code, scope) for label, code in claim_mutants(expression))
    return out


def judge(test: types.CodeType, names: list[str], g: dict[str, Any], l: dict[str, Any], source: str,
          time_limit: Any, limit: int, at_the_check: bool = True,
          expression: ast.expr | None = None) -> dict[str, Any]:
    """The classes of one passing SymPy check (see the module's docstring).

    ``time_limit(limit)`` is a context manager that raises on time out (tools/mutate_chapters.py's);
    a regime that runs out of time is recorded as None (undecided). ``without_assumptions`` is judged at the
    check (its inputs made plain where it stands) when ``at_the_check``; tools/mutate_chapters.py passes False
    and judges it by running the whole chapter without assumptions instead."""
    import sympy as sp

    namespaces = [g] if l is g else [g, l]
    scope = dict(g)
    if l is not g:
        scope.update(l)
    result: dict[str, Any] = {"under_assumptions": under_assumptions(names, scope, source),
                              "without_assumptions": None, "structural": None, "vacuous": False}

    plan = drop_plan(namespaces)

    def run(simplify: bool, perturb: str | None = None, change: Any = None) -> bool | None:
        try:
            with time_limit(limit), assumptions_dropped(plan), \
                    (contextlib.nullcontext() if simplify else simplification_off(namespaces)):
                if perturb is None:
                    return _holds(test, g, l)
                env = dict(g)
                if l is not g:
                    env.update(l)
                env[perturb] = change(env[perturb]) if change else perturbed(env[perturb],
                                                                              sp.Symbol("mutation_epsilon"))
                return _holds(test, env, env)
        except Exception as error:  # the time limit, or a regime the test cannot run in
            return None if type(error).__name__ == "_Timeout" else False

    def survives_alternatives() -> bool:
        """No alternative (:func:`alternatives`) fails the check without its assumptions. SymPy's simplifiers
        stay on here: with them off, a negated check (``not derives(...)``, a derivation that needs them) holds
        for every alternative, the right formula too."""
        try:
            with time_limit(limit), assumptions_dropped(plan):
                env_scope = dict(g)
                if l is not g:
                    env_scope.update(l)
                return not any(fails(code, env) for _, code, env in
                               alternatives(test, names, g, env_scope, expression, sp.Symbol("mutation_epsilon"),
                                            namespaces))
        except Exception:  # the time limit: undecided, counted as not vacuous
            return False

    if at_the_check:
        result["without_assumptions"] = run(simplify=True)
    result["structural"] = run(simplify=False)
    if result["structural"]:
        inputs = [name for name in names if perturbed(scope.get(name), sp.Symbol("eps")) is not None]
        # vacuous: it holds, before any simplification or assumption, whatever any one of its inputs is
        matrices = [name for name in names if degenerate(scope.get(name)) is not None]
        result["vacuous"] = bool(inputs) and all(run(simplify=False, perturb=name) for name in inputs) \
            and all(run(simplify=False, perturb=name, change=degenerate) for name in matrices) \
            and survives_alternatives()
    return result
