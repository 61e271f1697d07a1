"""The strict answer grammar shared by the notebook checker and the browser checker.

Text answers are tokenized and parsed by a small recursive-descent parser over a whitelist; nothing
is ever passed to ``eval``. ``_static/rotlib-checker.js`` implements the same grammar line by line
(tests/fixtures/checker_cases.json keeps the two in step).

Grammar (one expression)::

    expr    := term (('+' | '-') term)*
    term    := unary (('*' | '/') unary)*
    unary   := ('+' | '-') unary | power
    power   := postfix (('^' | '**') unary)?       # right associative, -2^2 = -(2^2)
    postfix := atom ('deg' | '°')?                 # degrees, converted to radians (x pi/180)
    atom    := NUMBER | 'pi' | 'π' | SYMBOL | FUNC '(' expr ')' | '(' expr ')'
    FUNC    := sin cos tan asin acos atan sqrt exp
    NUMBER  := digits ['.' digits] [('e'|'E') ['+'|'-'] digits]  (also '.5'), decimal only

Lists (vectors and matrices)::

    answer  := body
    body    := row (';' row)*          # ';' separates matrix rows
    row     := item (',' item)*        # ',' separates components
    item    := '[' body ']' | expr

so ``1, 2, 3``, ``[1, 2, 3]``, ``[[1,0,0],[0,1,0],[0,0,1]]`` and ``1,0,0; 0,1,0; 0,0,1`` all work.

Choices (documented on every answer box): the Unicode minus '−' (U+2212) is accepted and read as '-';
a trailing ``deg`` or ``°`` means degrees; hexadecimal ('0x1f'), numbers glued to letters ('1abc'),
numbers that overflow a double ('1e400') and implicit products ('2pi') are refused with a message;
a decimal comma ('0,5') is refused with a message suggesting a point when the commas do not give
the expected number of components.
"""
from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping
from fractions import Fraction
from typing import Any

from ._typing import Tree

#: ``(type, value, position)`` with type 'num', 'name', 'op' or 'end'.
Token = tuple[str, Any, int]

MAX_TEXT = 2000
MAX_DEPTH = 40
MAX_NODES = 400
MAX_ITEMS = 64

FUNCTIONS = ("sin", "cos", "tan", "asin", "acos", "atan", "sqrt", "exp")
NUMBER_RE = re.compile(r"([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?")
HEX_RE = re.compile(r"0[xX][0-9a-fA-F]")
NAME_RE = re.compile(r"[A-Za-z_][A-Za-z_0-9]*")
DECIMAL_COMMA_RE = re.compile(r"([0-9]),([0-9])")
SPACE = " \t\n\r\f\v\u00a0"  # ASCII whitespace and the no-break space, as in the JS checker
SINGLE_CHARS = "+-*/^()[],;°π"


SPACE_SEPARATED = ("Missing ',' before {}: separate numbers with commas and rows with ';', e.g. [1, -2, 0] "
                   "(a space or line break does not separate them, and 1 -2 reads as 1 - 2).")


class AnswerError(ValueError):
    """An answer that cannot be read; ``message`` is shown to the student, ``hint`` is a code."""

    def __init__(self, message: str, hint: str = "parse"):
        super().__init__(message)
        self.message = message
        self.hint = hint


def quote(text: str, limit: int = 24) -> str:
    """The student's text, shortened, for quoting in a message (always shown as text, never HTML)."""
    text = str(text)
    text = text if len(text) <= limit else text[: limit - 3] + "..."
    mark = '"' if "'" in text else "'"
    return mark + text + mark


UNICODE_MINUS = "\u2212"  # read as '-'; the checker's feedback says so


def check_length(length: int) -> None:
    if length > MAX_TEXT:
        raise AnswerError(f"The answer is too long ({length} characters; at most {MAX_TEXT}).")


def normalize_text(text: str) -> str:
    check_length(len(text))
    text = text.replace(UNICODE_MINUS, "-").strip(SPACE)
    if not text:
        raise AnswerError("The answer is empty.", "empty")
    return text


def tokenize(text: str, symbols: Iterable[str] = ()) -> list[Token]:
    """Tokens ``(type, value, position)``; type is 'num', 'name', 'op' or 'end'."""
    tokens: list[Token] = []
    i, n = 0, len(text)
    while i < n:
        ch = text[i]
        if ch in SPACE:
            i += 1
            continue
        if HEX_RE.match(text, i):
            raise AnswerError(f"Hexadecimal numbers such as {quote(text[i:i + 6])} are not accepted: write decimal numbers.")
        match = NUMBER_RE.match(text, i)
        if match:
            literal = match.group(0)
            end = match.end()
            if end < n and (text[end].isascii() and text[end].isalnum() or text[end] in "._"):
                tail = NAME_RE.match(text, end)
                glued = tail.group(0) if tail else ""
                if glued and (glued in symbols or glued in FUNCTIONS or glued in ("pi", "deg")):
                    if glued != "deg":
                        raise AnswerError(f"Write a '*' for a product: {quote(literal + '*' + glued)}, not {quote(literal + glued)}.")
                else:
                    bad = re.match(r"[0-9A-Za-z_.]+", text[i:]).group(0)  # type: ignore[union-attr]  # a number starts at i
                    raise AnswerError(f"{quote(bad)} is not a number: use digits, one decimal point and an exponent such as 1e-3.")
            value = float(literal)
            if math.isinf(value):
                raise AnswerError(f"The number {quote(literal)} is too large (it overflows a double).", "nonfinite")
            tokens.append(("num", literal, i))
            i = end
            continue
        match = NAME_RE.match(text, i)
        if match:
            tokens.append(("name", match.group(0), i))
            i = match.end()
            continue
        if text.startswith("**", i):
            tokens.append(("op", "^", i))
            i += 2
            continue
        if ch in SINGLE_CHARS:
            tokens.append(("name", "pi", i) if ch == "π" else ("op", ch, i))
            i += 1
            continue
        raise AnswerError(f"Unexpected character {quote(ch)}: use numbers, + - * / ^, parentheses and brackets.")
    tokens.append(("end", None, n))
    return tokens


class Parser:
    """Recursive descent over the tokens; builds tuples ``('num', x) ('sym', s) ('neg', a) ('add', a, b)``
    ``('sub', a, b) ('mul', a, b) ('div', a, b) ('pow', a, b) ('fn', name, a) ('deg', a)``."""

    def __init__(self, text: str, symbols: Iterable[str] = (), numbers_only: bool = False) -> None:
        self.symbols = tuple(symbols)
        self.numbers_only = numbers_only  # a numeric answer: a space between numbers is a missing comma
        self.tokens = tokenize(text, self.symbols)
        self.pos = 0
        self.depth = 0
        self.nodes = 0

    def peek(self) -> Token:
        return self.tokens[self.pos]

    def take(self) -> Token:
        token = self.tokens[self.pos]
        self.pos += 1
        return token

    def is_op(self, *ops: str) -> bool:
        kind, value, _ = self.peek()
        return kind == "op" and value in ops

    def expect(self, op: str) -> None:
        if not self.is_op(op):
            raise AnswerError(f"Expected {quote(op)} but found {self.describe(self.peek())}.")
        self.take()

    @staticmethod
    def describe(token: Token) -> str:
        kind, value, _ = token
        return "the end of the answer" if kind == "end" else quote(value)

    def node(self, *parts: Any) -> Tree:
        self.nodes += 1
        if self.nodes > MAX_NODES:
            raise AnswerError(f"The expression is too long (more than {MAX_NODES} parts).")
        return parts

    def enter(self) -> None:
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise AnswerError(f"The expression is nested too deeply (more than {MAX_DEPTH} levels).")

    def expr(self) -> Tree:
        self.enter()
        left = self.term()
        while self.is_op("+", "-"):
            op = self.take()[1]
            left = self.node("add" if op == "+" else "sub", left, self.term())
        self.depth -= 1
        return left

    def term(self) -> Tree:
        left = self.unary()
        while self.is_op("*", "/"):
            op = self.take()[1]
            left = self.node("mul" if op == "*" else "div", left, self.unary())
        return left

    def unary(self) -> Tree:
        if self.is_op("+", "-"):
            op = self.take()[1]
            self.enter()
            operand = self.unary()
            self.depth -= 1
            return operand if op == "+" else self.node("neg", operand)
        return self.power()

    def power(self) -> Tree:
        base = self.postfix()
        if self.is_op("^"):
            self.take()
            self.enter()
            exponent = self.unary()
            self.depth -= 1
            return self.node("pow", base, exponent)
        return base

    def postfix(self) -> Tree:
        value = self.atom()
        kind, text, _ = self.peek()
        if (kind == "op" and text == "°") or (kind == "name" and text == "deg"):
            self.take()
            value = self.node("deg", value)
        kind, text, _ = self.peek()
        if kind == "num" and self.numbers_only:
            raise AnswerError(SPACE_SEPARATED.format(quote(text)))
        if kind in ("num", "name") or (kind == "op" and text in "(["):
            raise AnswerError(f"Missing operator before {quote(text)}: write '*' for a product.")
        return value

    def atom(self) -> Tree:
        kind, text, _ = self.take()
        if kind == "num":
            return self.node("num", text)
        if kind == "name":
            if text == "pi":
                return self.node("num", "pi")
            if text in FUNCTIONS:
                self.expect("(")
                argument = self.expr()
                self.expect(")")
                return self.node("fn", text, argument)
            if text in self.symbols:
                return self.node("sym", text)
            allowed = ", ".join(self.symbols + FUNCTIONS + ("pi",))
            raise AnswerError(f"Unknown name {quote(text)}: allowed are {allowed}.")
        if kind == "op" and text == "(":
            argument = self.expr()
            self.expect(")")
            return argument
        raise AnswerError(f"Expected a number but found {self.describe((kind, text, 0))}.")

    def list_body(self) -> Any:
        rows = [self.row()]
        while self.is_op(";"):
            self.take()
            rows.append(self.row())
        return rows[0] if len(rows) == 1 else rows

    def row(self) -> list[Any]:
        items = [self.item()]
        while self.is_op(","):
            self.take()
            items.append(self.item())
            if len(items) > MAX_ITEMS:
                raise AnswerError(f"Too many components (more than {MAX_ITEMS}).", "shape")
        return items

    def item(self) -> Any:
        if self.is_op("["):
            self.take()
            self.enter()
            body = self.list_body()
            self.depth -= 1
            self.expect("]")
            return body
        return self.expr()

    def finish(self) -> None:
        if self.peek()[0] != "end":
            raise AnswerError(f"Unexpected {self.describe(self.peek())} after the answer.")


def parse_expression(text: str, symbols: Iterable[str] = ()) -> Tree:
    """Text -> expression tree (see the grammar above); raises AnswerError."""
    parser = Parser(normalize_text(text), symbols)
    tree = parser.expr()
    parser.finish()
    return tree


def parse_structure(text: str) -> Any:
    """Text -> nested lists of numeric expression trees (a bare tree for a single number)."""
    parser = Parser(normalize_text(text), numbers_only=True)
    body = parser.list_body()
    parser.finish()
    if len(body) == 1 and isinstance(body[0], list):
        return body[0]
    return body[0] if len(body) == 1 else body


def evaluate(tree: Tree, env: Mapping[str, float] | None = None) -> float:
    """Value of an expression tree with plain floats; raises AnswerError for a domain error or overflow."""
    kind = tree[0]
    if kind == "num":
        return math.pi if tree[1] == "pi" else float(tree[1])
    if kind == "sym":
        return float(env[tree[1]])  # type: ignore[index]  # 'sym' nodes come only with symbolic answers, and an env
    if kind == "neg":
        return -evaluate(tree[1], env)
    if kind == "deg":
        return checked(evaluate(tree[1], env) * math.pi / 180.0)
    if kind == "fn":
        return apply_function(tree[1], evaluate(tree[2], env))
    a, b = evaluate(tree[1], env), evaluate(tree[2], env)
    if kind == "add":
        return checked(a + b)
    if kind == "sub":
        return checked(a - b)
    if kind == "mul":
        return checked(a * b)
    if kind == "div":
        if b == 0:
            raise AnswerError("Division by zero in the answer.")
        return checked(a / b)
    if a < 0 and b != int(b):
        raise AnswerError("A negative number raised to a fractional power is not a real number.")
    if a == 0 and b < 0:
        raise AnswerError("Division by zero in the answer (0 to a negative power).")
    try:
        return checked(math.pow(a, b))
    except OverflowError:
        raise AnswerError("A number in the answer is too large (overflow).", "nonfinite") from None


def checked(value: float) -> float:
    if not math.isfinite(value):
        raise AnswerError("A number in the answer is too large (overflow).", "nonfinite")
    return value


def apply_function(name: str, x: float) -> float:
    if name == "sqrt" and x < 0:
        raise AnswerError("The square root of a negative number is not real.")
    if name in ("asin", "acos") and abs(x) > 1:
        raise AnswerError(f"{name} needs an argument between -1 and 1.")
    if name == "exp" and x > 709:
        raise AnswerError("exp of a number that large overflows.", "nonfinite")
    return checked(getattr(math, name)(x))


def to_sympy(tree: Tree, symbols: Mapping[str, Any]) -> Any:
    """Expression tree -> sympy expression, built node by node (exact rationals for decimals)."""
    import sympy

    kind = tree[0]
    if kind == "num":
        if tree[1] == "pi":
            return sympy.pi
        fraction = Fraction(tree[1])
        return sympy.Rational(fraction.numerator, fraction.denominator)
    if kind == "sym":
        return symbols[tree[1]]
    if kind == "neg":
        return -to_sympy(tree[1], symbols)
    if kind == "deg":
        return to_sympy(tree[1], symbols) * sympy.pi / 180
    if kind == "fn":
        return getattr(sympy, tree[1])(to_sympy(tree[2], symbols))
    a, b = to_sympy(tree[1], symbols), to_sympy(tree[2], symbols)
    return {"add": lambda: a + b, "sub": lambda: a - b, "mul": lambda: a * b,
            "div": lambda: a / b, "pow": lambda: a ** b}[kind]()


def shape_of(value: Any) -> tuple[int, ...]:
    """Shape of nested lists; raises AnswerError for ragged rows."""
    if not isinstance(value, list):
        return ()
    if not value:
        raise AnswerError("An empty list has no components.", "shape")
    shapes = [shape_of(item) for item in value]
    if any(s != shapes[0] for s in shapes):
        raise AnswerError("The rows have different lengths: every row needs the same number of entries.", "shape")
    return (len(value),) + shapes[0]


def evaluate_structure(value: Any) -> Any:
    if isinstance(value, list):
        return [evaluate_structure(item) for item in value]
    return evaluate(value)
