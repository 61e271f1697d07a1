"""Reading a student's answer (Python value or web text) and the verdict object.

Everything a student can hand in goes through ``read_answer``; it either returns a value the judge
understands (nested lists of floats, or an expression tree for symbolic answers) or raises
``AnswerError`` with a message saying what was expected. ``check_spec`` never raises.
"""
from __future__ import annotations

import numbers
import signal
import threading
from dataclasses import dataclass, field

import numpy as np

from .answers import judge, describe_shape, yes_no_word
from .parsing import (DECIMAL_COMMA_RE, MAX_ITEMS, UNICODE_MINUS, AnswerError, evaluate_structure, parse_expression,
                      parse_structure, shape_of, to_sympy)

SYMPY_SECONDS = 3
SYMPY_MAX_OPS = 300


@dataclass
class CheckResult:
    """Verdict of ``check``: ``correct``, a one-sentence ``feedback``, a diagnostic ``hint`` code or None."""

    correct: bool
    feedback: str
    hint: str | None = None
    exercise: str = ""
    seed: int = 0
    details: dict = field(default_factory=dict)

    def __bool__(self) -> bool:
        return self.correct

    def __repr__(self) -> str:
        mark = "Correct" if self.correct else "Not yet"
        tail = f" [hint: {self.hint}]" if self.hint else ""
        return f"{self.exercise} (variant {self.seed}): {mark}. {self.feedback}{tail}"


def type_name(value) -> str:
    kind = type(value)
    return kind.__name__ if kind.__module__ == "builtins" else f"{kind.__module__}.{kind.__name__}"


def to_numbers(value, depth: int = 0):
    """A Python answer -> nested lists of floats; AnswerError for anything else."""
    if depth > 4:
        raise AnswerError("The answer is nested too deeply; expected numbers, a list or a matrix.", "shape")
    if isinstance(value, (bool, np.bool_)):
        raise AnswerError(f"{value} is a truth value, not a number.", "type")
    if isinstance(value, numbers.Real):
        return float(value)
    if isinstance(value, numbers.Complex):
        raise AnswerError(f"{value} is a complex number; expected real numbers (give real and imaginary parts as a list).", "type")
    if isinstance(value, str):
        raise AnswerError("The list contains text; give numbers, not strings.", "type")
    if isinstance(value, (list, tuple)):
        if len(value) > MAX_ITEMS:
            raise AnswerError(f"Too many components ({len(value)}).", "shape")
        return [to_numbers(item, depth + 1) for item in value]
    if isinstance(value, np.ndarray):
        if value.size > MAX_ITEMS:
            raise AnswerError(f"Too many components ({value.size}).", "shape")
        if value.dtype.kind in "iuf":
            return value.astype(float).tolist()
        if value.dtype.kind == "O":
            return to_numbers(value.tolist(), depth)
        raise AnswerError(f"An array of dtype {value.dtype} cannot be read; expected real numbers.", "type")
    if type(value).__module__.startswith("sympy"):
        if hasattr(value, "tolist"):
            return to_numbers(value.tolist(), depth)
        if getattr(value, "is_number", False) and getattr(value, "is_real", False) is not False:
            try:
                return float(value)
            except (TypeError, ValueError):
                pass
        raise AnswerError("This sympy object is not a plain number; give numbers.", "type")
    hint = ""
    if "Rotation" in type(value).__name__:
        hint = " (for a scipy Rotation give R.as_matrix() or R.as_quat(scalar_first=True))"
    if isinstance(value, (dict, set, frozenset)):
        raise AnswerError(f"A {type_name(value)} cannot be read as an answer; expected numbers{hint}.", "type")
    try:
        array = np.asarray(value)
    except Exception as error:  # objects of other libraries may raise anything from __array__
        raise AnswerError(f"A {type_name(value)} could not be read as numbers ({type(error).__name__}); "
                          f"give a plain list or a numpy array{hint}.", "type") from None
    if array.dtype.kind in "iuf" and array.size <= MAX_ITEMS:
        return array.astype(float).tolist()
    raise AnswerError(f"A {type_name(value)} cannot be read as an answer; expected numbers{hint}.", "type")


def commas_as_points_fit(text: str, spec: dict) -> bool:
    """Would reading each digit,digit comma as a decimal point give the expected shape? (Only then say so.)"""
    if not DECIMAL_COMMA_RE.search(text):
        return False
    try:
        value = evaluate_structure(parse_structure(DECIMAL_COMMA_RE.sub(r"\1.\2", text)))
    except AnswerError:
        return False
    return list(shape_of(value)) == list(spec["shape"])


def read_text(text: str, spec: dict):
    if spec["kind"] == "symbolic":
        return parse_expression(text, spec["symbols"])
    value = evaluate_structure(parse_structure(text))
    if list(shape_of(value)) != list(spec["shape"]) and commas_as_points_fit(text, spec):
        raise AnswerError("Use a decimal point, not a comma, inside a number (0.5, not 0,5): "
                          f"a comma separates components, and expected was {spec['expect']}.")
    return value


YES_NO_WORDS = {"yes": 1.0, "no": 0.0, "true": 1.0, "false": 0.0}
YES_NO_HELP = "Answer yes or no (true or false, 1 or 0 work too)."


def read_yes_no(answer) -> tuple[float, str]:
    """A yes/no answer -> (1.0 for yes or 0.0 for no, a note saying how a form other than yes/no was read).

    Accepted: yes/no, true/false (any case), the numbers 1 and 0, Python's True and False. Text other than
    yes/no and Python's True/False get a note (numbers given as Python numbers do not: that form is deliberate)."""
    if isinstance(answer, (bool, np.bool_)):
        value = 1.0 if answer else 0.0
        return value, f" ({bool(answer)} was read as {yes_no_word(value)}.)"
    if isinstance(answer, str):
        word = answer.replace(UNICODE_MINUS, "-").strip().lower()
        if not word:
            raise AnswerError(f"No answer yet: {YES_NO_HELP[0].lower()}{YES_NO_HELP[1:]}", "empty")
        if word in YES_NO_WORDS:
            value = YES_NO_WORDS[word]
            return value, "" if word in ("yes", "no") else f" ('{word}' was read as {yes_no_word(value)}.)"
        try:
            number = evaluate_structure(parse_structure(word))
        except AnswerError:
            raise AnswerError(YES_NO_HELP, "parse") from None
    elif isinstance(answer, numbers.Real):  # a Python number: the notebook's own choice, no note
        if float(answer) not in (0.0, 1.0):
            raise AnswerError(f"{YES_NO_HELP} A number other than 1 or 0 is neither.", "parse")
        return float(answer), ""
    else:
        raise AnswerError(f"A {type_name(answer)} is not yes or no. {YES_NO_HELP}", "type")
    if not isinstance(number, float) or number not in (0.0, 1.0):
        raise AnswerError(f"{YES_NO_HELP} A number other than 1 or 0 is neither.", "parse")
    return number, f" ({int(number)} was read as {yes_no_word(number)}; you can also type yes or no.)"


def read_answer(answer, spec: dict):
    """Any student answer -> judge input; AnswerError with a clear message otherwise."""
    if answer is None or answer is Ellipsis:
        raise AnswerError(f"No answer yet: replace None with {spec['expect']}.", "empty")
    if spec["kind"] == "yesno":
        return read_yes_no(answer)[0]
    if isinstance(answer, bytes):
        raise AnswerError("Bytes are not an answer; give numbers or text.", "type")
    if isinstance(answer, str):
        return read_text(answer, spec)
    if spec["kind"] == "symbolic":
        if type(answer).__module__.startswith("sympy") or isinstance(answer, numbers.Real) and not isinstance(answer, bool):
            text = str(answer)
            if len(text) > 2000:
                raise AnswerError("The expression is too long.")
            return parse_expression(text, spec["symbols"])
        raise AnswerError(f"A {type_name(answer)} is not an expression; expected {spec['expect']}.", "type")
    value = to_numbers(answer)
    shape_of(value)
    return value


UNICODE_MINUS_NOTE = f" (The sign '{UNICODE_MINUS}' was read as a minus, '-'.)"


def check_spec(spec: dict, answer) -> CheckResult:
    """Verdict for one spec; catches everything, so a hostile answer gets feedback, never an exception."""
    meta = {"exercise": spec.get("id", ""), "seed": spec.get("seed", 0)}
    try:
        value = read_answer(answer, spec)
    except AnswerError as error:
        return CheckResult(False, error.message, error.hint, **meta)
    except Exception as error:  # a defect in reading must still give feedback
        return CheckResult(False, f"The answer could not be read ({type(error).__name__}); expected {spec['expect']}.", "type", **meta)
    try:
        with np.errstate(all="ignore"):
            correct, feedback, hint = judge(spec, value)
        if correct and spec["kind"] == "symbolic":
            correct, feedback = confirm_symbolic(spec, value)
    except Exception as error:
        return CheckResult(False, f"The answer could not be compared ({type(error).__name__}); expected {spec['expect']}.", "type", **meta)
    if spec["kind"] == "yesno":
        feedback += read_yes_no(answer)[1]
    elif isinstance(answer, str) and UNICODE_MINUS in answer:
        feedback += UNICODE_MINUS_NOTE
    return CheckResult(correct, feedback, hint, **meta)


class _Timeout(BaseException):
    """Raised by the alarm; a BaseException so that no ``except Exception`` inside sympy swallows it."""


def confirm_symbolic(spec: dict, tree) -> tuple[bool, str]:
    """After the values agree: sympy simplify(answer - reference) == 0, bounded in size and time.

    Where sympy cannot decide in time the agreement at the sample points stands (and is said so)."""
    try:
        import sympy
    except ImportError:
        return True, "Correct (checked at the test points; install sympy for a symbolic check)."

    symbols = {name: sympy.Symbol(name, real=True) for name in spec["symbols"]}
    answer = to_sympy(tree, symbols)
    reference = to_sympy(parse_expression(spec["reference"], spec["symbols"]), symbols)
    if sympy.count_ops(answer) > SYMPY_MAX_OPS:
        return True, "Correct (checked at the test points; the expression is too large for a symbolic check)."

    def decide():
        difference = sympy.simplify(sympy.expand_trig(answer - reference))
        if difference == 0:
            return True
        rng = np.random.default_rng(1)
        for _ in range(5):
            point = {s: sympy.Float(rng.uniform(0.2, 1.3), 30) for s in symbols.values()}
            if abs(complex(difference.evalf(30, subs=point))) > 1e-20:
                return False
        return True

    if threading.current_thread() is not threading.main_thread():  # no alarm outside the main thread
        return True, "Correct (checked at the test points)."

    def alarm(signum, frame):
        raise _Timeout

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(SYMPY_SECONDS)
    try:
        same = decide()
    except _Timeout:
        return True, "Correct (checked at the test points; the symbolic check ran out of time)."
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    if same:
        return True, "Equal to the answer (confirmed symbolically)."
    return False, "Not correct: your expression agrees at the test points but differs symbolically."


def input_help(shape, kind: str, symbols=()) -> str:
    """One line for the answer box: what to type (the grammar of parsing.py, in examples)."""
    if kind == "yesno":
        return "yes or no (true or false, 1 or 0 are read as yes or no)."
    if kind == "symbolic":
        names = ", ".join(symbols)
        return f"An expression in {names}, e.g. 2*{symbols[0]}^2 - sin({symbols[-1]})/3: + - * / ^, sin cos tan sqrt exp, pi."
    numbers = "Numbers may be written as 0.866, -1e-3, sqrt(3)/2, pi/6 or 30° (degrees are converted)."
    if len(shape) == 2:
        rows = "; ".join(", ".join("1" if i == j else "0" for j in range(shape[1])) for i in range(shape[0]))
        return f"Rows separated by ';' ({rows}) or nested brackets [[...], ...]. {numbers}"
    if len(shape) == 1:
        return f"{shape[0]} numbers separated by commas, with or without brackets: [{', '.join(['0'] * shape[0])}]. {numbers}"
    return f"One number. {numbers}"


def expected_text(shape, kind: str) -> str:
    """The 'expected ...' phrase of a spec."""
    if kind == "symbolic":
        return "an expression"
    words = {"rotation_quat": "a unit quaternion [w, x, y, z]", "quaternion": "a quaternion [w, x, y, z]",
             "euler": "three angles in radians [a, b, c]", "angle": "an angle in radians",
             "rotation_matrix": "a 3x3 rotation matrix", "yesno": "yes or no"}
    return words.get(kind, describe_shape(shape))

