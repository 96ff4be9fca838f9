"""LIGGGHTS ``variable`` formulas, parsed and evaluated by epsd3's own code.

:class:`Formula` reads the formula of ``variable NAME equal "..."`` or
``variable NAME atom "..."`` the way LIGGGHTS 3.8.0 (``src/variable.cpp``, LAMMPS 2013) does
and evaluates it, as often as needed, against a :class:`VariableContext` that answers for
thermo keywords, atoms, computes, fixes and other variables. :class:`Variables` is the store
behind the ``variable`` command: styles, redefinition rules, ``v_`` references between
variables and circular references.

Semantics, as in LIGGGHTS 3.8.0 (checked against the binary by ``tests/test_variables.py``):

* Precedence, highest first: unary ``-`` and ``!``; ``^``; ``* / %``; ``+ -``;
  ``< <= > >=``; ``== !=``; ``&&``; ``||``. **Every** binary operator, ``^`` included, groups
  from the left: ``2^3^2`` is 64. A unary operator binds to the operand that follows, so
  ``-2^2`` is 4 and ``2^-3^2`` is ``(2^-3)^2``. There is no unary ``+``.
* ``%`` is C's ``fmod`` (sign of the dividend); comparisons and logical operators give 1.0 or
  0.0; ``round(x)`` is ``ceil(x)`` when ``x - floor(x) >= 0.5``, else ``floor(x)``
  (halves go up: ``round(-2.5)`` is -2).
* ``x/0``, ``x%0`` and ``x^0`` (sic: LIGGGHTS 3.8.0 refuses a zero exponent), ``sqrt`` of a
  negative number, ``ln``/``log`` of a non-positive one, ``asin``/``acos`` outside [-1, 1]
  raise :class:`FormulaError` with LIGGGHTS' own message; overflow gives ``inf`` and ``pow`` of
  a negative base gives ``nan``, without error, as in C.
* Numbers are read as C's ``atof`` reads the digits, dots and exponent LIGGGHTS scans, so
  ``1.2.3`` is 1.2. A function name must be followed directly by ``(``, an atom ID or an
  index directly by ``[``.
* ``x[N]`` etc. is the value of the atom with ID N; in an atom-style formula the bare names
  ``id mass type x y z vx vy vz fx fy fz omegax omegay omegaz tqx tqy tqz r density`` are the
  per-atom vectors (LIGGGHTS calls the radius ``r``), and the formula is evaluated once with
  NumPy arrays. As in LIGGGHTS, ``&&`` and ``||`` do not evaluate their right side for an atom
  whose left side decides the result, whereas a part of the formula that does not depend on
  the atoms is always evaluated (so ``0 && 1/0`` is an error, also in an atom-style formula).
* A ``v_name`` reference to an equal-style variable gets its value printed with ``%.15g`` and
  read back, as LIGGGHTS does: with ``a = 1/3``, ``v_a*3`` is 0.999999999999999. An equal-style
  variable evaluated directly (:meth:`Variables.evaluate`) keeps full precision.

Scalar parts are computed with Python's :mod:`math` functions, which call the same C library as
LIGGGHTS, so an equal-style formula gives LIGGGHTS' bits; NumPy's vectorised ``exp``, ``pow``
etc. can differ from it in the last bit.

Refused with a clear message: ``random()`` and ``normal()`` (epsd3 keeps no random state: start
the scene from a data file), group, region and special functions (``count()``, ``xcm()``,
``sum()``, ``gmask()``, ...) and the styles ``world universe uloop getenv file atomfile``.
Accepted with a :class:`~epsd3.errors.LiggghtsCompatibilityWarning` because LIGGGHTS 3.8.0 gets
them wrong: ``!`` in an atom-style formula (LIGGGHTS: "Invalid syntax"), ``swiggle()`` in an
atom-style formula (LIGGGHTS computes ``cwiggle()``), and formulas that need more than 4
pending operands or operators at one parenthesis level (LIGGGHTS' fixed-size stacks overflow:
it reads ``0||0&&1==1<2+1`` as 1; add parentheses).
"""

from __future__ import annotations

import math
import operator
import re
import warnings
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from epsd3.errors import InputError, LiggghtsCompatibilityWarning, ParseError

__all__ = [
    "ATOM_VALUES",
    "ATOM_VECTORS",
    "Formula",
    "FormulaError",
    "VariableContext",
    "Variables",
]

Value = float | np.ndarray
# A compiled node: (context, care) -> value. ``care`` is None (every atom counts) or a boolean
# mask of the atoms whose math errors count (the others are short-circuited by && / ||).
_Node = Callable[["VariableContext", "np.ndarray | None"], Value]

#: Names ``x[N]`` accepts: LIGGGHTS' ``peratom2global`` for a granular (sphere) atom style.
ATOM_VALUES = frozenset({
    "id", "mass", "type", "x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz",
    "omegax", "omegay", "omegaz", "tqx", "tqy", "tqz", "r"})
#: Bare per-atom vectors of an atom-style formula (``is_atom_vector``); ``density`` has no
#: ``density[N]`` form in LIGGGHTS 3.8.0.
ATOM_VECTORS = ATOM_VALUES | {"density"}

_MAXLEVEL = 4  # LIGGGHTS' stack size per parenthesis level (variable.cpp MAXLEVEL)
_SPACE = " \t\n\v\f\r"
_DIGITS = "0123456789"
_ALPHA = frozenset("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz")
_WORD = _ALPHA | frozenset(_DIGITS + "_")
_PRECEDENCE = {"": 0, "||": 1, "&&": 2, "==": 3, "!=": 3, "<": 4, "<=": 4, ">": 4, ">=": 4,
               "+": 5, "-": 5, "*": 6, "/": 6, "%": 6, "^": 7, "neg": 8, "!": 8}
_MATH_ARGS = {"sqrt": 1, "exp": 1, "ln": 1, "log": 1, "abs": 1, "sin": 1, "cos": 1, "tan": 1,
              "asin": 1, "acos": 1, "atan": 1, "atan2": 2, "ceil": 1, "floor": 1, "round": 1,
              "ramp": 2, "stagger": 2, "logfreq": 3, "stride": 3, "vdisplace": 2,
              "swiggle": 3, "cwiggle": 3}
_GROUP_FUNCTIONS = frozenset({"count", "mass", "charge", "xcm", "vcm", "fcm", "bound", "gyration",
                              "ke", "angmom", "torque", "inertia", "omega", "countMS"})
_SPECIAL_FUNCTIONS = frozenset({"sum", "min", "max", "ave", "trap", "gmask", "rmask", "grmask",
                                "next"})
_SYNTAX = "Invalid syntax in variable formula"
_INVALID_MATH = "Invalid math function in variable formula"


class FormulaError(ParseError):
    """A variable formula cannot be parsed or evaluated.

    Parameters
    ----------
    reason : str
        LIGGGHTS' own message (e.g. ``"Divide by 0 in variable formula"``), or epsd3's for
        what epsd3 refuses.
    variable : str, optional
        The variable's name.
    formula : str, optional
        The formula as written; shown with a caret under ``position``.
    position : int, optional
        0-based index in ``formula`` where the problem is.
    hint : str, optional
        What is wrong in more detail and how to fix it.
    path, line : optional
        Passed on to :class:`~epsd3.errors.ParseError`.

    Attributes
    ----------
    reason, variable, formula, position : as above
    """

    def __init__(
        self,
        reason: str,
        *,
        variable: str | None = None,
        formula: str | None = None,
        position: int | None = None,
        hint: str | None = None,
        path: str | None = None,
        line: int | None = None,
    ) -> None:
        where = f"variable {variable}: " if variable else ""
        message = f"{where}{reason}" + (f": {hint}" if hint else "")
        if formula is not None:
            message += f"\n    {formula}"
            if position is not None:
                message += "\n    " + " " * position + "^"
        super().__init__(message, path=path, line=line)
        self.reason = reason
        self.variable = variable
        self.formula = formula
        self.position = position


class _EvalError(Exception):
    """Raised inside an evaluation; :meth:`Formula.evaluate` adds the name and formula."""

    def __init__(self, reason: str, position: int | None, hint: str | None = None) -> None:
        super().__init__(reason)
        self.reason, self.position, self.hint = reason, position, hint


class VariableContext(Protocol):
    """What a formula asks its surroundings (implemented by the stepper).

    Each method raises :class:`KeyError` for a name or atom ID it does not know; the formula
    turns that into a :class:`FormulaError` naming the variable. Values may be Python or NumPy
    numbers; per-atom arrays are 1-D, one entry per atom, in the same order for every method.
    """

    def keyword(self, name: str) -> float:
        """A thermo keyword (``step``, ``dt``, ``time``, ``elapsed``, ``atoms``, ``vol``, ...)."""
        ...

    def variable(self, name: str) -> float | np.ndarray:
        """The value of variable ``name``: a float, or an array for an atom-style variable."""
        ...

    def atom_value(self, attribute: str, atom_id: int) -> float:
        """``attribute`` (one of :data:`ATOM_VALUES`) of the atom with ID ``atom_id``."""
        ...

    def atom_vector(self, attribute: str) -> np.ndarray:
        """``attribute`` (one of :data:`ATOM_VECTORS`) of every atom."""
        ...

    def compute(self, compute_id: str, index: int | tuple[int, int] | None) -> float | np.ndarray:
        """``c_ID`` (index None), ``c_ID[i]`` or ``c_ID[i][j]``; an array for per-atom data."""
        ...

    def fix(self, fix_id: str, index: int | tuple[int, int] | None) -> float | np.ndarray:
        """``f_ID``, ``f_ID[i]`` or ``f_ID[i][j]``, as :meth:`compute`."""
        ...

    def run_window(self) -> tuple[int, int] | None:
        """First and last step of the current run (``run ... start/stop``), None between runs.

        Needed only by ``ramp``, ``vdisplace``, ``swiggle`` and ``cwiggle``.
        """
        ...


# ----------------------------------------------------------------------------- arithmetic
def _vec(*values: Value) -> bool:
    return any(type(v) is np.ndarray for v in values)


def _as_value(value: object) -> Value:
    """A context's answer as a Python float or a float64 array."""
    if isinstance(value, np.ndarray) and value.ndim > 0:
        return np.asarray(value, dtype=np.float64)
    return float(value)  # type: ignore[arg-type]


def _check(bad: object, care: np.ndarray | None, reason: str, position: int) -> None:
    """Raise ``reason`` if ``bad`` holds for a scalar, or for an atom that counts."""
    if type(bad) is np.ndarray:
        if care is not None:
            bad = bad & care
        if bad.any():
            raise _EvalError(reason, position)
    elif bad:
        raise _EvalError(reason, position)


def _odd_integer(y: float) -> bool:
    return math.isfinite(y) and abs(math.fmod(y, 2.0)) == 1.0


def _pow(x: float, y: float) -> float:
    """C's ``pow`` (``math.pow`` raises where C returns inf or nan)."""
    try:
        return math.pow(x, y)
    except OverflowError:
        return -math.inf if x < 0 and _odd_integer(y) else math.inf
    except ValueError:
        if x == 0.0:  # negative exponent
            return math.copysign(math.inf, x) if _odd_integer(y) else math.inf
        return math.nan


def _c(fn: Callable[[float], float]) -> Callable[[float], float]:
    """``fn`` with C's results where :mod:`math` raises (overflow: inf, domain: nan)."""

    def wrapped(x: float) -> float:
        try:
            return fn(x)
        except OverflowError:
            return math.inf
        except ValueError:
            return math.nan

    return wrapped


def _fmod(x: float, y: float) -> float:
    try:
        return math.fmod(x, y)
    except ValueError:  # fmod(inf, y)
        return math.nan


def _round(x: Value) -> Value:
    floor, ceil = np.floor(x), np.ceil(x)
    if type(x) is np.ndarray:
        return np.where(x - floor >= 0.5, ceil, floor)
    return float(ceil) if x - floor >= 0.5 else float(floor)


_COMPARISONS = {"<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge,
                "==": operator.eq, "!=": operator.ne}


def _comparison(op: str) -> Callable[[Value, Value], Value]:
    fn = _COMPARISONS[op]  # on arrays, the NumPy comparison

    def compare(a: Value, b: Value) -> Value:
        if _vec(a, b):
            return np.asarray(fn(a, b), dtype=np.float64)
        return 1.0 if fn(a, b) else 0.0

    return compare


def _cint(value: float, position: int) -> int:
    """C's ``static_cast<int>`` of a finite value in int range; refused otherwise."""
    if not (math.isfinite(value) and -2.0**31 <= value < 2.0**31):
        raise _EvalError(_INVALID_MATH, position, f"{value!r} is not an integer LIGGGHTS can use")
    return int(value)


def _keyword(ctx: VariableContext, name: str, position: int) -> float:
    """Thermo keyword ``name``; a KeyError of the context becomes LIGGGHTS' error."""
    try:
        return float(ctx.keyword(name))
    except KeyError:
        raise _EvalError("Invalid thermo keyword in variable formula", position,
                         f"{name!r} is not a thermo keyword this run provides") from None


def _atom_vector(ctx: VariableContext, attribute: str, position: int) -> np.ndarray:
    try:
        return np.asarray(ctx.atom_vector(attribute), dtype=np.float64)
    except KeyError:
        raise _EvalError("Invalid atom vector in variable formula", position,
                         f"this run has no per-atom {attribute}") from None


def _window(ctx: VariableContext, name: str, position: int) -> tuple[int, int]:
    window = ctx.run_window()
    if window is None:
        raise _EvalError(f"Cannot use {name} in variable formula between runs", position)
    return int(window[0]), int(window[1])


def _elementwise(fn: Callable[..., float], args: Sequence[Value],
                 care: np.ndarray | None) -> Value:
    """Apply a scalar function per atom (for the rarely vectorised step functions)."""
    if not _vec(*args):
        return fn(*args)
    arrays = np.broadcast_arrays(*args)
    out = np.full(arrays[0].shape, np.nan)
    for i in range(out.size):
        if care is None or np.broadcast_to(care, out.shape)[i]:
            out[i] = fn(*(float(a[i]) for a in arrays))
    return out


_UNARY_CHECKS: dict[str, tuple[Callable[[Value], object], str]] = {
    "sqrt": (lambda a: a < 0.0, "Sqrt of negative value in variable formula"),
    "ln": (lambda a: a <= 0.0, "Log of zero/negative value in variable formula"),
    "log": (lambda a: a <= 0.0, "Log of zero/negative value in variable formula"),
    "asin": (lambda a: (a < -1.0) | (a > 1.0), "Arcsin of invalid value in variable formula"),
    "acos": (lambda a: (a < -1.0) | (a > 1.0), "Arccos of invalid value in variable formula"),
}
# one-argument functions: (on a float, with the C library as LIGGGHTS; on an array)
_UNARY: dict[str, tuple[Callable[[float], float], Callable[[np.ndarray], np.ndarray]]] = {
    "sqrt": (math.sqrt, np.sqrt), "exp": (_c(math.exp), np.exp), "ln": (math.log, np.log),
    "log": (math.log10, np.log10), "abs": (math.fabs, np.abs), "sin": (_c(math.sin), np.sin),
    "cos": (_c(math.cos), np.cos), "tan": (_c(math.tan), np.tan),
    "asin": (math.asin, np.arcsin), "acos": (math.acos, np.arccos),
    "atan": (math.atan, np.arctan), "ceil": (lambda a: float(np.ceil(a)), np.ceil),
    "floor": (lambda a: float(np.floor(a)), np.floor), "round": (_round, _round),
}


def _math_function(name: str, pos: int, args: list[_Node]) -> _Node:
    """The compiled call of LIGGGHTS math function ``name``."""
    if name in _UNARY:
        (arg,) = args
        scalar, vector = _UNARY[name]
        check = _UNARY_CHECKS.get(name)

        def unary(ctx: VariableContext, care: np.ndarray | None) -> Value:
            a = arg(ctx, care)
            if check is not None:
                _check(check[0](a), care, check[1], pos)
            return vector(a) if type(a) is np.ndarray else scalar(a)

        return unary
    if name == "atan2":
        y_arg, x_arg = args

        def atan2(ctx: VariableContext, care: np.ndarray | None) -> Value:
            y, x = y_arg(ctx, care), x_arg(ctx, care)
            return np.arctan2(y, x) if _vec(y, x) else math.atan2(y, x)

        return atan2

    def evaluate_args(ctx: VariableContext, care: np.ndarray | None) -> list[Value]:
        return [arg(ctx, care) for arg in args]

    if name in ("stagger", "logfreq", "stride"):
        def step_function(ctx: VariableContext, care: np.ndarray | None) -> Value:
            values, now = evaluate_args(ctx, care), int(_keyword(ctx, "step", pos))
            return _elementwise(lambda *v: _STEP_FUNCTIONS[name](now, pos, *v), values, care)

        return step_function

    def run_function(ctx: VariableContext, care: np.ndarray | None) -> Value:
        values = evaluate_args(ctx, care)
        begin, end = _window(ctx, name, pos)
        now = int(_keyword(ctx, "step", pos))
        dt = _keyword(ctx, "dt", pos) if name != "ramp" else 0.0

        def one(*v: float) -> float:
            delta = float(now - begin)
            if name == "ramp":
                if delta != 0.0:
                    delta = delta / (end - begin) if end != begin else math.copysign(math.inf,
                                                                                     delta)
                return v[0] + delta * (v[1] - v[0])
            if name == "vdisplace":
                return v[0] + v[1] * delta * dt
            if v[2] == 0.0:
                raise _EvalError(_INVALID_MATH, pos, f"the period of {name}() is 0")
            omega = 2.0 * math.pi / v[2]
            if name == "swiggle":
                return v[0] + v[1] * _c(math.sin)(omega * delta * dt)
            return v[0] + v[1] * (1.0 - _c(math.cos)(omega * delta * dt))

        if name in ("ramp", "vdisplace"):  # no per-atom check: vectorise
            if _vec(*values):
                return np.asarray(one(*values), dtype=np.float64)
            return one(*values)
        return _elementwise(one, values, care)

    return run_function


def _stagger(now: int, pos: int, x: float, y: float) -> float:
    i1, i2 = _cint(x, pos), _cint(y, pos)
    if i1 <= 0 or i2 <= 0 or i1 <= i2:
        raise _EvalError(_INVALID_MATH, pos, "stagger(x,y) needs x > y > 0")
    lower = now // i1 * i1
    return float(lower + i2 if now - lower < i2 else lower + i1)


def _logfreq(now: int, pos: int, x: float, y: float, z: float) -> float:
    i1, i2, i3 = _cint(x, pos), _cint(y, pos), _cint(z, pos)
    if i1 <= 0 or i2 <= 0 or i3 <= 0 or i2 >= i3:
        raise _EvalError(_INVALID_MATH, pos, "logfreq(x,y,z) needs x, y, z > 0 and y < z")
    if now < i1:
        return float(i1)
    lower = i1
    while now >= i3 * lower:
        lower *= i3
    multiple = now // lower
    return float((multiple + 1) * lower if multiple < i2 else lower * i3)


def _stride(now: int, pos: int, x: float, y: float, z: float) -> float:
    i1, i2, i3 = _cint(x, pos), _cint(y, pos), _cint(z, pos)
    if i1 < 0 or i2 < 0 or i3 <= 0 or i1 > i2:
        raise _EvalError(_INVALID_MATH, pos, "stride(x,y,z) needs 0 <= x <= y and z > 0")
    if now < i1:
        return float(i1)
    if now < i2:
        value = i1 + (now - i1) // i3 * i3 + i3
        return float(value) if value <= i2 else 9.0e18
    return 9.0e18


_STEP_FUNCTIONS: dict[str, Callable[..., float]] = {
    "stagger": _stagger, "logfreq": _logfreq, "stride": _stride}


def _binary(op: str, pos: int, left: _Node, right: _Node) -> _Node:
    """The compiled binary operator ``op`` at ``pos``."""
    if op == "+":
        return lambda ctx, care: left(ctx, care) + right(ctx, care)
    if op == "-":
        return lambda ctx, care: left(ctx, care) - right(ctx, care)
    if op == "*":
        return lambda ctx, care: left(ctx, care) * right(ctx, care)
    if op in ("/", "%", "^"):
        reason = {"/": "Divide by 0 in variable formula", "%": "Modulo 0 in variable formula",
                  "^": "Power by 0 in variable formula"}[op]
        vector = {"/": np.divide, "%": np.fmod, "^": np.power}[op]
        scalar = {"/": operator.truediv, "%": _fmod, "^": _pow}[op]

        def arithmetic(ctx: VariableContext, care: np.ndarray | None) -> Value:
            a, b = left(ctx, care), right(ctx, care)
            _check(b == 0.0, care, reason, pos)
            return vector(a, b) if _vec(a, b) else scalar(a, b)

        return arithmetic
    if op in ("&&", "||"):
        def logical(ctx: VariableContext, care: np.ndarray | None) -> Value:
            a = left(ctx, care)
            a_true = a != 0.0
            # the atoms whose result the right side still decides (LIGGGHTS' C short cut)
            open_ = a_true if op == "&&" else np.logical_not(a_true)
            b = right(ctx, open_ if care is None else care & open_)
            b_true = b != 0.0
            if _vec(a, b):
                both = (a_true & b_true) if op == "&&" else (a_true | b_true)
                return np.asarray(both, dtype=np.float64)
            result = (a_true and b_true) if op == "&&" else (a_true or b_true)
            return 1.0 if result else 0.0

        return logical
    compare = _comparison(op)
    return lambda ctx, care: compare(left(ctx, care), right(ctx, care))


def _unary(op: str, operand: _Node) -> _Node:
    if op == "neg":
        return lambda ctx, care: -operand(ctx, care)

    def logical_not(ctx: VariableContext, care: np.ndarray | None) -> Value:
        a = operand(ctx, care)
        if type(a) is np.ndarray:
            return (a == 0.0).astype(np.float64)
        return 1.0 if a == 0.0 else 0.0

    return logical_not


# ----------------------------------------------------------------------------- C atof
_ATOF = re.compile(
    r"[ \t\n\v\f\r]*([+-]?(?:0[xX](?:[0-9a-fA-F]+\.?[0-9a-fA-F]*|\.[0-9a-fA-F]+)(?:[pP][+-]?\d+)?"
    r"|(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|inf(?:inity)?|nan))", re.IGNORECASE)


def _atof(text: str) -> float:
    """C's ``atof``: the longest leading number of ``text``, 0.0 if there is none."""
    match = _ATOF.match(text)
    if not match:
        return 0.0
    number = match.group(1)
    if "x" in number.lower():
        sign = -1.0 if number.startswith("-") else 1.0
        body = number.lstrip("+-")
        return sign * float.fromhex(body if "p" in body.lower() else body + "p0")
    return float(number)


# ----------------------------------------------------------------------------- the parser
@dataclass
class _Level:
    """Stack depths of one parenthesis level, as LIGGGHTS' evaluate() would have them."""

    args: int = 0
    ops: int = 0
    deepest: int = 0

    def push(self, kind: str) -> None:
        if kind == "arg":
            self.args += 1
        else:
            self.ops += 1
        self.deepest = max(self.deepest, self.args, self.ops)


class _Parser:
    """Operator-precedence parser with LIGGGHTS' algorithm, emitting compiled nodes."""

    def __init__(self, text: str, atom: bool) -> None:
        self.text = text
        self.atom = atom
        self.references: set[str] = set()
        self.deepest = 0
        self.not_at: int | None = None
        self.swiggle_at: int | None = None

    def fail(self, reason: str, position: int, hint: str | None = None) -> _EvalError:
        return _EvalError(reason, position, hint)

    # one parenthesis level: text[start:end]
    def level(self, start: int, end: int) -> _Node:
        text = self.text
        args: list[_Node] = []
        ops: list[tuple[str, int]] = []
        depth = _Level()
        expect_arg = True
        i = start
        while True:
            c = text[i] if i < end else ""
            if c and c in _SPACE:
                i += 1
                continue
            if c == "(":
                if not expect_arg:
                    raise self.fail(_SYNTAX, i, "'(' follows a value; an operator is missing")
                close = self.matching(i, end)
                args.append(self.level(i + 1, close))
                depth.push("arg")
                i, expect_arg = close + 1, False
            elif c and (c in _DIGITS or c == "."):
                if not expect_arg:
                    raise self.fail(_SYNTAX, i, "a number follows a value; an operator is "
                                                "missing")
                j = i
                while j < end and (text[j] in _DIGITS or text[j] == "."):
                    j += 1
                if j < end and text[j] in "eE":
                    j += 1
                    if j < end and text[j] in "+-":
                        j += 1
                    while j < end and text[j] in _DIGITS:
                        j += 1
                value = _atof(text[i:j])
                args.append(lambda ctx, care, v=value: v)
                depth.push("arg")
                i, expect_arg = j, False
            elif c in _ALPHA:
                if not expect_arg:
                    raise self.fail(_SYNTAX, i, "a name follows a value; an operator is missing")
                node, i = self.word(i, end)
                args.append(node)
                depth.push("arg")
                expect_arg = False
            elif c == "" or c in "+-*/^<>=!&|%":
                op, at = self.operator(i, end)
                i = at + len(op)
                if op == "-" and expect_arg:
                    op = "neg"
                if op in ("neg", "!") and expect_arg:
                    ops.append((op, at))
                    depth.push("op")
                    if op == "!" and self.atom and self.not_at is None:
                        self.not_at = at
                    continue
                if expect_arg:
                    what = "the formula is empty" if not args and not ops and c == "" \
                        else "an operand is missing" if c == "" \
                        else f"{op!r} has no left operand"
                    raise self.fail(_SYNTAX, at, what)
                if op == "!":
                    raise self.fail(_SYNTAX, at, "'!' follows a value (only '!=' can)")
                expect_arg = True
                while ops and _PRECEDENCE[ops[-1][0]] >= _PRECEDENCE[op]:
                    top, top_at = ops.pop()
                    depth.ops -= 1
                    if top in ("neg", "!"):
                        args.append(_unary(top, args.pop()))
                    else:
                        right = args.pop()
                        args.append(_binary(top, top_at, args.pop(), right))
                        depth.args -= 1
                if op == "":
                    break
                ops.append((op, at))
                depth.push("op")
            else:
                raise self.fail(_SYNTAX, i, f"unexpected {c!r}")
        self.deepest = max(self.deepest, depth.deepest)
        if len(args) != 1:  # cannot happen: every binary operator follows an operand
            raise self.fail(_SYNTAX, start)
        return args[0]

    def operator(self, i: int, end: int) -> tuple[str, int]:
        """The operator at ``i`` ("" at the end of the level)."""
        if i >= end:
            return "", i
        text = self.text
        c, nxt = text[i], text[i + 1] if i + 1 < end else ""
        if c in "=&|":
            if nxt != c:
                raise self.fail(_SYNTAX, i, f"{c!r} must be doubled ({c * 2!r})")
            return c * 2, i
        if c in "!<>" and nxt == "=":
            return c + "=", i
        return c, i

    def matching(self, i: int, end: int) -> int:
        """Index of the ')' that closes the '(' at ``i``."""
        level = 0
        for j in range(i + 1, end):
            if self.text[j] == "(":
                level += 1
            elif self.text[j] == ")":
                if level == 0:
                    return j
                level -= 1
        raise self.fail(_SYNTAX, i, "this '(' is never closed")

    def brackets(self, i: int, end: int) -> tuple[int, int]:
        """The index in ``[...]`` at ``i`` and the position after it (int_between_brackets)."""
        j = i + 1
        while j < end and self.text[j] != "]":
            if self.text[j] not in _DIGITS:
                raise self.fail("Non digit character between brackets in variable", j)
            j += 1
        if j >= end:
            raise self.fail("Mismatched brackets in variable", i)
        if j == i + 1:
            raise self.fail("Empty brackets in variable", i)
        index = int(self.text[i + 1:j])
        if index == 0:
            raise self.fail("Index between variable brackets must be positive", i)
        return index, j + 1

    def word(self, i: int, end: int) -> tuple[_Node, int]:
        text = self.text
        j = i
        while j < end and text[j] in _WORD:
            j += 1
        word = text[i:j]
        after = text[j] if j < end else ""
        if word[:2] in ("c_", "f_", "v_"):
            return self.reference(word, i, j, end)
        if after == "(":
            return self.function(word, i, j, end)
        if after == "[":
            atom_id, after_index = self.brackets(j, end)
            if word not in ATOM_VALUES:
                hint = ("LIGGGHTS 3.8.0 has no density[N]" if word == "density" else
                        f"{word}[N] is not an atom value; use one of " + " ".join(
                            sorted(ATOM_VALUES)))
                raise self.fail("Invalid atom vector in variable formula", i, hint)
            return self.atom_value(word, atom_id, i), after_index
        if word in ATOM_VECTORS:
            if not self.atom:
                hint = ("with a granular atom style LIGGGHTS reads density as the per-atom "
                        "vector, not the thermo keyword" if word == "density" else
                        f"{word!r} is a per-atom vector; use {word}[ID] for one atom or an "
                        "atom-style variable")
                raise self.fail("Atom vector in equal-style variable formula", i, hint)
            return self.atom_vector(word, i), j
        if word == "PI":
            return (lambda ctx, care: math.pi), j
        if word == "radius":
            raise self.fail("Invalid thermo keyword in variable formula", i,
                            "LIGGGHTS calls the radius r (r, r[ID])")
        if word in _MATH_ARGS or word in ("random", "normal"):
            raise self.fail("Invalid thermo keyword in variable formula", i,
                            f"write {word}(...) with nothing between the name and '('")
        return self.keyword(word, i), j

    def reference(self, word: str, i: int, j: int, end: int) -> tuple[_Node, int]:
        kind, name = word[0], word[2:]
        if not name:
            raise self.fail({"c": "Invalid compute ID in variable formula",
                             "f": "Invalid fix ID in variable formula",
                             "v": "Invalid variable name in variable formula"}[kind], i)
        index: tuple[int, ...] = ()
        limit = 1 if kind == "v" else 2
        while len(index) < limit and j < end and self.text[j] == "[":
            value, j = self.brackets(j, end)
            index += (value,)
        if kind == "v":
            self.references.add(name)
            return self.variable(name, index[0] if index else None, i), j
        key = None if not index else index[0] if len(index) == 1 else index
        return self.producer(kind, name, key, i), j

    def function(self, word: str, i: int, j: int, end: int) -> tuple[_Node, int]:
        close = self.matching(j, end)
        if word in ("random", "normal"):
            raise self.fail(f"{word}() is not supported by epsd3", i,
                            "epsd3 keeps no random-number state, so a scene cannot be built "
                            "from random values; start it from a data file (read_data) written "
                            "by the LIGGGHTS run that drew them")
        if word not in _MATH_ARGS:
            if word in _GROUP_FUNCTIONS or word in _SPECIAL_FUNCTIONS:
                kind = "group/region" if word in _GROUP_FUNCTIONS else "special"
                raise self.fail(f"{word}() is not supported by epsd3", i,
                                f"epsd3 evaluates no {kind} functions; compute the value "
                                "with a compute and use c_ID")
            raise self.fail("Invalid math/group/special function in variable formula", i,
                            f"unknown function {word}()")
        # up to 3 arguments split at top-level commas, the rest going to the third (as LIGGGHTS)
        bounds, level, begin = [], 0, j + 1
        for k in range(j + 1, close):
            ch = self.text[k]
            level += ch == "("
            level -= ch == ")"
            if ch == "," and level == 0 and len(bounds) < 2:
                bounds.append((begin, k))
                begin = k + 1
        bounds.append((begin, close))
        args = [self.level(a, b) for a, b in bounds]
        if len(args) != _MATH_ARGS[word]:
            raise self.fail(_INVALID_MATH, i, f"{word}() takes {_MATH_ARGS[word]} argument(s), "
                                              f"not {len(args)}")
        if word == "swiggle" and self.atom and self.swiggle_at is None:
            self.swiggle_at = i
        return _math_function(word, i, args), close + 1

    # leaves ------------------------------------------------------------------------------
    def keyword(self, word: str, pos: int) -> _Node:
        return lambda ctx, care: _keyword(ctx, word, pos)

    def atom_value(self, attribute: str, atom_id: int, pos: int) -> _Node:
        def atom_value(ctx: VariableContext, care: np.ndarray | None) -> Value:
            try:
                return float(ctx.atom_value(attribute, atom_id))
            except KeyError:
                raise _EvalError("Invalid atom ID in variable formula", pos,
                                 f"there is no atom with ID {atom_id} (LIGGGHTS 3.8.0 would read "
                                 "an undefined value)") from None

        return atom_value

    def atom_vector(self, attribute: str, pos: int) -> _Node:
        return lambda ctx, care: _atom_vector(ctx, attribute, pos)

    def producer(self, kind: str, name: str, index: int | tuple[int, int] | None,
                 pos: int) -> _Node:
        what = "compute" if kind == "c" else "fix"
        atom = self.atom

        def producer(ctx: VariableContext, care: np.ndarray | None) -> Value:
            method = ctx.compute if kind == "c" else ctx.fix
            try:
                value = _as_value(method(name, index))
            except KeyError:
                raise _EvalError(f"Invalid {what} ID in variable formula", pos,
                                 f"no {what} {name!r} provides this value") from None
            if type(value) is np.ndarray and not atom:
                raise _EvalError(f"Per-atom {what} in equal-style variable formula", pos)
            return value

        return producer

    def variable(self, name: str, index: int | None, pos: int) -> _Node:
        atom = self.atom

        def variable(ctx: VariableContext, care: np.ndarray | None) -> Value:
            try:
                if atom and index is None and isinstance(ctx, _Scope):
                    return ctx.inline(name, care)  # the atom-style && / || short cut reaches in
                value = _as_value(ctx.variable(name))
            except KeyError:
                raise _EvalError("Invalid variable name in variable formula", pos,
                                 f"variable {name!r} is not defined") from None
            if index is None:
                if type(value) is np.ndarray and not atom:
                    raise _EvalError("Atom-style variable in equal-style variable formula", pos,
                                     f"use v_{name}[ID] for the value of one atom")
                return value
            if type(value) is not np.ndarray:
                raise _EvalError("Mismatched variable in variable formula", pos,
                                 f"v_{name}[{index}] needs an atom-style variable")
            ids = _atom_vector(ctx, "id", pos)
            where = np.flatnonzero(ids == index)
            if where.size == 0:
                raise _EvalError("Invalid atom ID in variable formula", pos,
                                 f"there is no atom with ID {index}")
            return float(value[where[0]])

        return variable


# ----------------------------------------------------------------------------- Formula
class Formula:
    """A parsed ``equal``- or ``atom``-style formula, evaluated as often as needed.

    Build it with :meth:`parse`. Attributes: ``text`` (the formula), ``name`` (the variable,
    for messages), ``style`` (``"equal"`` or ``"atom"``) and ``references``, the names of the
    variables it refers to with ``v_``.
    """

    __slots__ = ("_root", "name", "references", "style", "text")

    def __init__(self) -> None:  # use Formula.parse
        self.text = ""
        self.name: str | None = None
        self.style = "equal"
        self.references: frozenset[str] = frozenset()
        self._root: _Node = lambda ctx, care: 0.0

    @classmethod
    def parse(cls, text: str, *, name: str | None = None, style: str = "equal") -> Formula:
        """Parse ``text`` as LIGGGHTS 3.8.0 does.

        Parameters
        ----------
        text : str
            The formula, quotes removed (``"x[1] + 0.5*vol"``).
        name : str, optional
            The variable's name, used in messages.
        style : {"equal", "atom"}
            ``"atom"`` allows the bare per-atom vectors and gives an array.

        Returns
        -------
        Formula

        Raises
        ------
        FormulaError
            With LIGGGHTS' message (``"Invalid syntax in variable formula"``, ...), the
            variable's name and a caret under the position; also for what epsd3 refuses
            (``random()``, group functions).

        Warns
        -----
        LiggghtsCompatibilityWarning
            For formulas LIGGGHTS 3.8.0 refuses or computes wrongly while epsd3 evaluates them
            as documented (see the module docstring).
        """
        if style not in ("equal", "atom"):
            raise InputError(f"`style` must be 'equal' or 'atom', not {style!r}")
        parser = _Parser(text, style == "atom")
        try:
            root = parser.level(0, len(text))
        except _EvalError as failure:
            raise FormulaError(failure.reason, variable=name, formula=text,
                               position=failure.position, hint=failure.hint) from None
        formula = cls()
        formula.text, formula.name, formula.style = text, name, style
        formula.references = frozenset(parser.references)
        formula._root = root
        who = f"variable {name}" if name else "formula"
        if parser.deepest > _MAXLEVEL:
            warnings.warn(f"{who} {text!r}: LIGGGHTS 3.8.0 keeps at most {_MAXLEVEL} pending "
                          "operands and operators per parenthesis level and overflows its "
                          "stack here, which can change the result; add parentheses",
                          LiggghtsCompatibilityWarning, stacklevel=2)
        if parser.not_at is not None:
            warnings.warn(f"{who} {text!r}: LIGGGHTS 3.8.0 stops with 'Invalid syntax in "
                          "variable formula' on '!' in an atom-style formula; epsd3 evaluates "
                          "it as documented", LiggghtsCompatibilityWarning, stacklevel=2)
        if parser.swiggle_at is not None:
            warnings.warn(f"{who} {text!r}: LIGGGHTS 3.8.0 computes cwiggle() for swiggle() "
                          "in an atom-style formula; epsd3 computes swiggle()",
                          LiggghtsCompatibilityWarning, stacklevel=2)
        return formula

    def __repr__(self) -> str:
        return f"Formula({self.text!r}, name={self.name!r}, style={self.style!r})"

    def evaluate(self, ctx: VariableContext, *, group: np.ndarray | None = None) -> Value:
        """The formula's value now.

        Parameters
        ----------
        ctx : VariableContext
            Answers for keywords, atoms, computes, fixes and variables.
        group : ndarray of bool, optional
            Atom-style only: the atoms the variable is evaluated for (LIGGGHTS' group); the
            others get 0.0 and cannot raise math errors.

        Returns
        -------
        float or ndarray
            A float for an equal-style formula; a new float64 array, one value per atom of
            ``ctx.atom_vector("id")``, for an atom-style one.

        Raises
        ------
        FormulaError
            With LIGGGHTS' message (``"Divide by 0 in variable formula"``, ...).
        """
        care = None if group is None else np.asarray(group, dtype=bool)
        value = self._run(ctx, care)
        if self.style == "equal":
            return float(value)
        if type(value) is not np.ndarray:
            value = np.full(np.shape(ctx.atom_vector("id")), value, dtype=np.float64)
        else:
            value = np.array(value, dtype=np.float64)
        if care is not None:
            value[~care] = 0.0
        return value

    def _run(self, ctx: VariableContext, care: np.ndarray | None) -> Value:
        """The raw value (a scalar stays a scalar), errors named after this formula."""
        try:
            with np.errstate(all="ignore"):
                return self._root(ctx, care)
        except _EvalError as failure:
            raise FormulaError(failure.reason, variable=self.name, formula=self.text,
                               position=failure.position, hint=failure.hint) from None


# ----------------------------------------------------------------------------- the store
@dataclass
class _Entry:
    style: str
    value: str = ""  # index/string/loop: the current string
    formula: Formula | None = None
    error: FormulaError | None = None  # a formula that failed to parse: raised when used


_SUPPORTED = ("delete", "index", "loop", "string", "equal", "atom")
_UNSUPPORTED = ("world", "universe", "uloop", "getenv", "file", "atomfile")
_ILLEGAL = "Illegal variable command"


class Variables:
    """The variables of a script, with LIGGGHTS 3.8.0's ``variable`` command rules.

    ``index``, ``loop`` and ``string`` variables hold their (first) string; ``next`` is not
    supported. Redefinition: a ``string``, ``equal`` or ``atom`` variable is replaced by a new
    definition of the same style (another style: error); a new ``index`` or ``loop`` definition
    of an existing name is ignored, as in LIGGGHTS.
    """

    def __init__(self) -> None:
        self._entries: dict[str, _Entry] = {}
        self._memo: dict[tuple[str, str], Value] | None = None  # see memoized()

    def __contains__(self, name: object) -> bool:
        return name in self._entries

    def __len__(self) -> int:
        return len(self._entries)

    def names(self) -> list[str]:
        """Defined names, in definition order."""
        return list(self._entries)

    def style(self, name: str) -> str:
        """The style of variable ``name`` (KeyError if it is not defined)."""
        return self._entries[name].style

    def formula(self, name: str) -> Formula:
        """The parsed formula of equal- or atom-style variable ``name``.

        Raises
        ------
        FormulaError
            If the formula did not parse (LIGGGHTS reports that only when it is used).
        KeyError
            If ``name`` is not an equal- or atom-style variable.
        """
        entry = self._entries[name]
        if entry.error is not None:
            raise entry.error
        if entry.formula is None:
            raise KeyError(name)
        return entry.formula

    def define(self, name: str, style: str, *args: str) -> None:
        """Run ``variable NAME STYLE ARGS...``.

        Parameters
        ----------
        name : str
            Letters, digits and underscores.
        style : str
            ``delete``, ``index``, ``loop``, ``string``, ``equal`` or ``atom``.
        *args : str
            The command's remaining words, quotes removed (one formula for equal/atom).

        Raises
        ------
        ParseError
            LIGGGHTS' message for a malformed command or a change of style, epsd3's for the
            styles it does not support. A formula that does not parse is not reported here but
            when the variable is used, as LIGGGHTS does.
        """
        def refuse(reason: str, hint: str | None = None) -> ParseError:
            return FormulaError(reason, variable=name, hint=hint)

        if any(c not in _WORD for c in name) or not name:
            raise refuse("Variable name must be alphanumeric or underscore characters")
        if style in _UNSUPPORTED:
            raise refuse(f"{style}-style variables are not supported by epsd3",
                         "use equal, atom, string, index or loop")
        if style not in _SUPPORTED:
            raise refuse(_ILLEGAL, f"unknown variable style {style!r}")
        existing = self._entries.get(name)
        if style == "delete":
            if args:
                raise refuse(_ILLEGAL, "delete takes no arguments")
            self._entries.pop(name, None)
            return
        if style == "index":
            if not args:
                raise refuse(_ILLEGAL, "index needs at least one string")
            if existing is None:
                self._entries[name] = _Entry("index", value=args[0])
            return
        if style == "loop":
            if existing is None:
                self._entries[name] = _Entry("loop", value=self._loop_value(args, refuse))
            return
        if len(args) != 1:
            raise refuse(_ILLEGAL, f"{style} takes one argument (quote a formula with spaces)")
        if existing is not None and existing.style != style:
            raise refuse("Cannot redefine variable as a different style",
                         f"{name} is {existing.style}-style")
        entry = _Entry(style, value=args[0])
        if style in ("equal", "atom"):
            try:
                entry.formula = Formula.parse(args[0], name=name, style=style)
            except FormulaError as error:
                entry.error = error
        self._entries.pop(name, None)
        self._entries[name] = entry

    @staticmethod
    def _loop_value(args: Sequence[str], refuse: Callable[..., ParseError]) -> str:
        """The first string of ``loop N [pad]`` or ``loop N1 N2 [pad]``."""
        pad = bool(args) and args[-1] == "pad" and len(args) in (2, 3)
        numbers = list(args[:-1] if pad else args)
        if any(c not in "0123456789+-" for word in numbers for c in word):
            raise refuse("Expected integer parameter in input script or data file")
        values = [int(m.group()) if (m := re.match(r"[+-]?\d+", word)) else 0
                  for word in numbers]  # C's atoi
        if len(values) == 1 and values[0] > 0:
            first, last = 1, values[0]
        elif len(values) == 2 and values[0] <= values[1] and values[1] >= 0:
            first, last = values
        else:
            raise refuse(_ILLEGAL, "loop takes N (> 0) or N1 N2 (N1 <= N2), then maybe pad")
        return f"{first:0{len(str(last))}d}" if pad else str(first)

    def evaluate(self, name: str, ctx: VariableContext, *,
                 group: np.ndarray | None = None) -> Value:
        """The full-precision value of equal- or atom-style variable ``name``.

        This is what LIGGGHTS' thermo output, ``fix print`` and the fixes that take ``v_name``
        see. ``v_`` references inside the formula are resolved by this store (``ctx.variable``
        is not called), with the ``%.15g`` rounding of equal-style values.

        Raises
        ------
        FormulaError
            For an undefined name, a variable of another style, a circular reference
            (``Variable has circular dependency``) or any error of the formulas involved.
        """
        entry = self._get(name, None)
        if entry.style not in ("equal", "atom"):
            raise FormulaError("Variable is not equal-style or atom-style", variable=name,
                               hint=f"{name} is {entry.style}-style")
        key = (name, "full")
        if self._memo is not None and entry.style == "equal" and key in self._memo:
            return self._memo[key]
        value = self._formula(entry).evaluate(_Scope(ctx, self, (name,)), group=group)
        if self._memo is not None and entry.style == "equal":
            self._memo[key] = value
        return value

    @contextmanager
    def memoized(self) -> Iterator[None]:
        """Evaluate each equal-style variable at most once inside this block.

        For callers that know the state cannot change meanwhile (one post-force call of
        ``fix addforce``, whose six components share ``v_dx``, ``v_rr``...). The values
        are the bits of the unmemoized evaluation; nothing is kept after the block.
        """
        self._memo = {}
        try:
            yield
        finally:
            self._memo = None

    def retrieve(self, name: str, ctx: VariableContext) -> str:
        """The text that ``${name}`` becomes (``%.15g`` for an equal-style variable).

        Raises
        ------
        FormulaError
            For an undefined or atom-style variable (``Substitution for illegal variable``)
            and for the errors of :meth:`evaluate`.
        """
        entry = self._entries.get(name)
        if entry is None or entry.style == "atom":
            raise FormulaError("Substitution for illegal variable", variable=name,
                               hint="not defined" if entry is None else "atom-style variables "
                               "cannot be substituted; use v_name[ID]")
        if entry.style != "equal":
            return entry.value
        value = self._formula(entry).evaluate(_Scope(ctx, self, (name,)))
        return f"{value:.15g}"

    # -- used through _Scope -----------------------------------------------------------------
    def _get(self, name: str, chain: tuple[str, ...] | None) -> _Entry:
        entry = self._entries.get(name)
        if entry is None:
            if chain is not None:
                raise KeyError(name)
            raise FormulaError("Invalid variable name", variable=name, hint="not defined")
        if chain and name in chain:
            cycle = " -> ".join(f"v_{n}" for n in (*chain[chain.index(name):], name))
            raise FormulaError("Variable has circular dependency", variable=chain[-1],
                               formula=self._entries[chain[-1]].value, hint=cycle)
        return entry

    @staticmethod
    def _formula(entry: _Entry) -> Formula:
        if entry.error is not None:
            raise entry.error
        assert entry.formula is not None
        return entry.formula

    def _reference(self, name: str, ctx: VariableContext, chain: tuple[str, ...],
                   care: np.ndarray | None, inline: bool) -> Value:
        entry = self._get(name, chain)
        if entry.style in ("index", "string", "loop"):
            return _atof(entry.value)
        formula = self._formula(entry)
        scope = _Scope(ctx, self, (*chain, name))
        if entry.style == "equal":
            key = (name, "ref")
            if self._memo is not None and key in self._memo:
                return self._memo[key]
            value = _atof(f"{formula.evaluate(scope):.15g}")  # LIGGGHTS' retrieve() + atof()
            if self._memo is not None:
                self._memo[key] = value
            return value
        if inline:
            return formula._run(scope, care)
        return formula.evaluate(scope)


class _Scope:
    """The context a store-driven evaluation sees: ``v_`` answered by the store."""

    __slots__ = ("chain", "ctx", "store")

    def __init__(self, ctx: VariableContext, store: Variables, chain: tuple[str, ...]) -> None:
        self.ctx, self.store, self.chain = ctx, store, chain

    def keyword(self, name: str) -> float:
        return self.ctx.keyword(name)

    def variable(self, name: str) -> Value:
        return self.store._reference(name, self.ctx, self.chain, None, inline=False)

    def inline(self, name: str, care: np.ndarray | None) -> Value:
        """An atom-style reference inside an atom-style formula, as LIGGGHTS inlines it."""
        return self.store._reference(name, self.ctx, self.chain, care, inline=True)

    def atom_value(self, attribute: str, atom_id: int) -> float:
        return self.ctx.atom_value(attribute, atom_id)

    def atom_vector(self, attribute: str) -> np.ndarray:
        return self.ctx.atom_vector(attribute)

    def compute(self, compute_id: str, index: int | tuple[int, int] | None) -> Value:
        return self.ctx.compute(compute_id, index)

    def fix(self, fix_id: str, index: int | tuple[int, int] | None) -> Value:
        return self.ctx.fix(fix_id, index)

    def run_window(self) -> tuple[int, int] | None:
        return self.ctx.run_window()
