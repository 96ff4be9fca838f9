"""LIGGGHTS ``variable`` formulas, parsed and evaluated by epsd3's own code.

:class:`Formula` reads the formula of ``variable NAME equal "..."`` or
``variable NAME atom "..."`` the way LIGGGHTS 3.8.0 (``src/variable.cpp``, LAMMPS 2013) does
and evaluates it, as often as needed, against a :class:`VariableContext` that answers for
thermo keywords, atoms, computes, fixes and other variables. :class:`Variables` is the store
behind the ``variable`` and ``next`` commands: styles, redefinition rules, ``v_`` references
between variables and circular references, and the texts ``${name}``, ``$x``
(:meth:`Variables.retrieve`) and ``$(expr)`` (:meth:`Variables.immediate`) become.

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
  a negative base gives ``nan``, without error, as in C. Where :mod:`math` raises and C
  returns NaN (``pow``, ``sin``/``cos``/``tan`` of inf, ``fmod`` of inf) the NaN has its sign
  bit set, as glibc's on x86-64, so ``$((-1)^0.5)`` is ``-nan`` as LIGGGHTS prints it.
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

Refused with :class:`FormulaUnsupported` (an :class:`~epsd3.errors.UnsupportedError`:
LIGGGHTS accepts them): ``random()`` and ``normal()`` (epsd3 keeps no random state: start the
scene from a data file), group, region and special functions (``count()``, ``xcm()``,
``sum()``, ``gmask()``, ...) and ``atomfile`` variables.
Accepted with a :class:`~epsd3.errors.LiggghtsCompatibilityWarning` because LIGGGHTS 3.8.0 gets
them wrong: ``!`` in an atom-style formula (LIGGGHTS: "Invalid syntax"), ``swiggle()`` in an
atom-style formula (LIGGGHTS computes ``cwiggle()``), and formulas that need more than 4
pending operands or operators at one parenthesis level (LIGGGHTS' fixed-size stacks overflow:
it reads ``0||0&&1==1<2+1`` as 1; add parentheses).

Limits
------
Parsing and evaluation use explicit stacks, not Python recursion, so the depth of a formula
costs no stack: 10000 nested parentheses and sums of 100000 terms evaluate (LIGGGHTS 3.8.0
evaluates the first and crashes at 50000). Checked before anything is built, each refusal a
:class:`FormulaUnsupported` naming the limit (LIGGGHTS may well evaluate what is beyond it):

* :data:`MAX_FORMULA_LENGTH` (200000 characters, 1-2 s of CPU at most): "Formula too long".
* :data:`MAX_FORMULA_DEPTH` (10000 parentheses open at once): "Formula nested too deeply".
* :data:`MAX_REFERENCE_DEPTH` (32 variables in a chain of ``v_`` references): "Variable
  references nested too deeply" (each link still costs Python stack frames).
* :data:`MAX_VARIABLE_FILE_BYTES` (64 MiB) for a ``file``-style variable.

A message shows a window of 120 characters of a long formula around the caret.
"""

from __future__ import annotations

import math
import operator
import os
import re
import warnings
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

import numpy as np

from epsd3.errors import InputError, LiggghtsCompatibilityWarning, ParseError, UnsupportedError

__all__ = [
    "ATOM_VALUES",
    "ATOM_VECTORS",
    "MAX_FORMULA_DEPTH",
    "MAX_FORMULA_LENGTH",
    "MAX_REFERENCE_DEPTH",
    "MAX_VARIABLE_FILE_BYTES",
    "Formula",
    "FormulaError",
    "FormulaUnsupported",
    "SubstitutionError",
    "VariableContext",
    "Variables",
]

Value = float | np.ndarray
# A compiled node: (context, care) -> value. ``care`` is None (every atom counts) or a boolean
# mask of the atoms whose math errors count (the others are short-circuited by && / ||).
_Leaf = Callable[["VariableContext", "np.ndarray | None"], Value]

#: Names ``x[N]`` accepts: LIGGGHTS' ``peratom2global`` for a granular (sphere) atom style.
ATOM_VALUES = frozenset({
    "id", "mass", "type", "x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz",
    "omegax", "omegay", "omegaz", "tqx", "tqy", "tqz", "r"})
#: Bare per-atom vectors of an atom-style formula (``is_atom_vector``); ``density`` has no
#: ``density[N]`` form in LIGGGHTS 3.8.0.
ATOM_VECTORS = ATOM_VALUES | {"density"}

#: Longest formula epsd3 reads, in characters (checked before it is parsed): 1-2 s of CPU
#: for parsing and evaluating the worst case, 100000 terms.
MAX_FORMULA_LENGTH = 200_000
#: Most parentheses (groups and function calls) open at once in a formula. LIGGGHTS 3.8.0
#: evaluates 10000 and crashes (stack overflow) at 50000.
MAX_FORMULA_DEPTH = 10_000
#: Longest chain of equal-/atom-style variables whose formulas refer to each other (``v_``).
MAX_REFERENCE_DEPTH = 32
#: Largest file a ``file``-style variable reads, in bytes.
MAX_VARIABLE_FILE_BYTES = 64 * 2**20
# Subtrees at most this high are compiled into nested closures (Python recursion bounded by
# it, with MAX_REFERENCE_DEPTH in the default recursion limit); higher ones use the stack.
_INLINE_HEIGHT = 12
_MAXLEVEL = 4  # LIGGGHTS' stack size per parenthesis level (variable.cpp MAXLEVEL)
# The NaN glibc returns for an invalid operation on x86-64 (printed "-nan"), where math raises.
_C_NAN = -math.nan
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
            shown, caret = _excerpt(formula, position)
            message += f"\n    {shown}"
            if caret is not None:
                message += "\n    " + " " * caret + "^"
        super().__init__(message, path=path, line=line)
        self.reason = reason
        self.variable = variable
        self.formula = formula
        self.position = position


class FormulaUnsupported(FormulaError, UnsupportedError):  # noqa: N818 (an UnsupportedError)
    """A formula or variable style LIGGGHTS accepts but epsd3 does not evaluate.

    ``random()``, group and special functions, ``atomfile`` variables: ``epsd3 check`` makes
    "cannot tell" of it, never "LIGGGHTS would refuse".
    """


class SubstitutionError(FormulaError):
    """``${name}`` or ``$x`` names no variable with a text (``Substitution for illegal variable``).

    Raised by :meth:`Variables.retrieve` where LIGGGHTS' ``Variable::retrieve`` returns NULL:
    an undefined, atom-style or atomfile-style variable.
    """


_EXCERPT = 60  # characters shown on each side of the position in a long formula


def _excerpt(formula: str, position: int | None) -> tuple[str, int | None]:
    """The formula as shown in a message and the caret's column: a window if it is long."""
    if len(formula) <= 3 * _EXCERPT:
        return formula, position
    at = 0 if position is None else min(max(position, 0), len(formula))
    start, stop = max(0, at - _EXCERPT), min(len(formula), at + _EXCERPT)
    head, tail = ("..." if start else ""), ("..." if stop < len(formula) else "")
    shown = head + formula[start:stop] + tail
    return shown, None if position is None else len(head) + at - start


class _EvalError(Exception):
    """Raised inside an evaluation; :meth:`Formula.evaluate` adds the name and formula."""

    def __init__(self, reason: str, position: int | None, hint: str | None = None) -> None:
        super().__init__(reason)
        self.reason, self.position, self.hint = reason, position, hint


class _UnsupportedError(_EvalError):
    """What epsd3 refuses although LIGGGHTS evaluates it (becomes :class:`FormulaUnsupported`)."""


def _c_format(value: float, digits: int) -> str:
    """C's ``printf("%.<digits>g", value)`` as glibc writes it (``-nan`` for a negative NaN)."""
    if math.isnan(value):
        return "-nan" if math.copysign(1.0, value) < 0.0 else "nan"
    return f"{value:.{digits}g}"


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
        return _C_NAN


def _c(fn: Callable[[float], float]) -> Callable[[float], float]:
    """``fn`` with C's results where :mod:`math` raises (overflow: inf, domain: nan)."""

    def wrapped(x: float) -> float:
        try:
            return fn(x)
        except OverflowError:
            return math.inf
        except ValueError:
            return _C_NAN

    return wrapped


def _fmod(x: float, y: float) -> float:
    try:
        return math.fmod(x, y)
    except ValueError:  # fmod(inf, y)
        return _C_NAN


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


# A combiner computes one tree node from its operands: (context, care, *operands) -> value.
_Combine = Callable[..., Value]


def _math_function(name: str, pos: int) -> _Combine:
    """The combiner of LIGGGHTS math function ``name`` (its arguments already evaluated)."""
    if name in _UNARY:
        scalar, vector = _UNARY[name]
        check = _UNARY_CHECKS.get(name)

        def unary(ctx: VariableContext, care: np.ndarray | None, a: Value) -> Value:
            if check is not None:
                _check(check[0](a), care, check[1], pos)
            return vector(a) if type(a) is np.ndarray else scalar(a)

        return unary
    if name == "atan2":
        def atan2(ctx: VariableContext, care: np.ndarray | None, y: Value, x: Value) -> Value:
            return np.arctan2(y, x) if _vec(y, x) else math.atan2(y, x)

        return atan2

    if name in ("stagger", "logfreq", "stride"):
        def step_function(ctx: VariableContext, care: np.ndarray | None, *values: Value) -> Value:
            now = int(_keyword(ctx, "step", pos))
            return _elementwise(lambda *v: _STEP_FUNCTIONS[name](now, pos, *v), values, care)

        return step_function

    def run_function(ctx: VariableContext, care: np.ndarray | None, *values: Value) -> Value:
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


def _binary(op: str, pos: int) -> _Combine:
    """The combiner of binary operator ``op`` at ``pos``."""
    if op == "+":
        return lambda ctx, care, a, b: a + b
    if op == "-":
        return lambda ctx, care, a, b: a - b
    if op == "*":
        return lambda ctx, care, a, b: a * b
    if op in ("/", "%", "^"):
        reason = {"/": "Divide by 0 in variable formula", "%": "Modulo 0 in variable formula",
                  "^": "Power by 0 in variable formula"}[op]
        vector = {"/": np.divide, "%": np.fmod, "^": np.power}[op]
        scalar = {"/": operator.truediv, "%": _fmod, "^": _pow}[op]

        def arithmetic(ctx: VariableContext, care: np.ndarray | None, a: Value,
                       b: Value) -> Value:
            _check(b == 0.0, care, reason, pos)
            return vector(a, b) if _vec(a, b) else scalar(a, b)

        return arithmetic
    if op in ("&&", "||"):
        def logical(ctx: VariableContext, care: np.ndarray | None, a: Value, b: Value) -> Value:
            a_true, b_true = a != 0.0, b != 0.0
            if _vec(a, b):
                both = (a_true & b_true) if op == "&&" else (a_true | b_true)
                return np.asarray(both, dtype=np.float64)
            result = (a_true and b_true) if op == "&&" else (a_true or b_true)
            return 1.0 if result else 0.0

        return logical
    compare = _comparison(op)
    return lambda ctx, care, a, b: compare(a, b)


def _right_care(op: str, a: Value, care: np.ndarray | None) -> np.ndarray | None:
    """The atoms whose ``a && b`` / ``a || b`` the right side still decides (C's short cut)."""
    a_true = a != 0.0
    open_ = a_true if op == "&&" else np.logical_not(a_true)
    return open_ if care is None else care & open_


def _unary(op: str) -> _Combine:
    if op == "neg":
        return lambda ctx, care, a: -a

    def logical_not(ctx: VariableContext, care: np.ndarray | None, a: Value) -> Value:
        if type(a) is np.ndarray:
            return (a == 0.0).astype(np.float64)
        return 1.0 if a == 0.0 else 0.0

    return logical_not


# ----------------------------------------------------------------------------- the tree
class _Node:
    """One node of a parsed formula.

    ``kids`` are the operands, ``combine`` computes the node from their values, ``logical``
    is ``"&&"`` or ``"||"`` for the operators whose right side sees only the atoms it still
    decides. A node at most :data:`_INLINE_HEIGHT` high also gets ``fn``, the whole subtree
    compiled into nested closures (fast, with a Python recursion depth bounded by that
    height); higher nodes are evaluated by :func:`_evaluate` with an explicit stack.
    """

    __slots__ = ("combine", "fn", "height", "kids", "logical")

    def __init__(self, fn: _Leaf | None = None, combine: _Combine | None = None,
                 kids: tuple[_Node, ...] = (), logical: str | None = None) -> None:
        self.kids, self.combine, self.logical = kids, combine, logical
        height = 0
        for kid in kids:
            height = kid.height if kid.height > height else height
        self.height = height + 1
        if fn is None and self.height <= _INLINE_HEIGHT:
            fn = _compiled(combine, tuple(kid.fn for kid in kids), logical)  # type: ignore[arg-type]
        self.fn = fn


def _compiled(combine: _Combine, fns: tuple[_Leaf, ...], logical: str | None) -> _Leaf:
    """``combine`` applied to the values of ``fns``, as one closure."""
    if logical is not None:
        left, right = fns

        def logical_node(ctx: VariableContext, care: np.ndarray | None) -> Value:
            a = left(ctx, care)
            return combine(ctx, care, a, right(ctx, _right_care(logical, a, care)))

        return logical_node
    if len(fns) == 1:
        (only,) = fns
        return lambda ctx, care: combine(ctx, care, only(ctx, care))
    if len(fns) == 2:
        left, right = fns
        return lambda ctx, care: combine(ctx, care, left(ctx, care), right(ctx, care))
    return lambda ctx, care: combine(ctx, care, *[fn(ctx, care) for fn in fns])


def _evaluate(root: _Node, ctx: VariableContext, care: np.ndarray | None) -> Value:
    """The value of ``root``: a post-order walk with an explicit stack (no recursion).

    Operands are evaluated left to right, as the compiled closures do, so both give the same
    values and raise the same first error.
    """
    if root.fn is not None:
        return root.fn(ctx, care)
    values: list[Value] = []
    stack: list[tuple[_Node, np.ndarray | None, int]] = [(root, care, 0)]
    while stack:
        node, node_care, k = stack.pop()
        if k < len(node.kids):
            stack.append((node, node_care, k + 1))
            kid, kid_care = node.kids[k], node_care
            if k == 1 and node.logical is not None:
                kid_care = _right_care(node.logical, values[-1], node_care)
            if kid.fn is not None:
                values.append(kid.fn(ctx, kid_care))
            else:
                stack.append((kid, kid_care, 0))
            continue
        n = len(node.kids)
        operands = values[len(values) - n:]
        del values[len(values) - n:]
        values.append(node.combine(ctx, node_care, *operands))  # type: ignore[misc]
    return values[0]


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


@dataclass
class _Call:
    """A math function whose arguments are being parsed."""

    word: str
    at: int  # where the name starts
    close: int  # its ')'
    bounds: list[tuple[int, int]]
    args: list[_Node]


@dataclass
class _Frame:
    """One parenthesis level (or function argument) ``text[start:end]`` being parsed."""

    start: int
    end: int
    then: _Call | int | None  # what gets the result: a call, the ')' of a group, the caller
    i: int = -1
    expect_arg: bool = True
    args: list[_Node] = field(default_factory=list)
    ops: list[tuple[str, int]] = field(default_factory=list)
    depth: _Level = field(default_factory=_Level)

    def __post_init__(self) -> None:
        self.i = self.start

    def push_arg(self, node: _Node, after: int) -> None:
        self.args.append(node)
        self.depth.push("arg")
        self.i, self.expect_arg = after, False


def _atoi(digits: str) -> int:
    """C's ``atoi`` (glibc: ``(int) strtol``) of ``[+-]digits``, saturating and wrapping."""
    match = re.match(r"[ \t\n\v\f\r]*([+-]?)([0-9]*)", digits)
    sign, body = match.groups() if match else ("", "")
    body = body.lstrip("0") or "0"
    value = int(body) if len(body) <= 19 else 1 << 63  # beyond strtol's range either way
    value = min(value, (1 << 63) - 1) if sign != "-" else -min(value, 1 << 63)
    return (value + (1 << 31)) % (1 << 32) - (1 << 31)


class _Parser:
    """Operator-precedence parser with LIGGGHTS' algorithm, emitting tree nodes.

    LIGGGHTS recurses into every parenthesis level; here each level is a :class:`_Frame` on an
    explicit stack, so the nesting depth costs no Python recursion.
    """

    def __init__(self, text: str, atom: bool) -> None:
        self.text = text
        self.atom = atom
        self.references: set[str] = set()
        self.deepest = 0
        self.not_at: int | None = None
        self.swiggle_at: int | None = None
        self.match: dict[int, int] = {}  # '(' -> its ')'
        self.commas: dict[int, list[int]] = {}  # '(' -> the first two commas at its level
        self.scan()

    def fail(self, reason: str, position: int, hint: str | None = None) -> _EvalError:
        return _EvalError(reason, position, hint)

    def scan(self) -> None:
        """Check the limits, then pair the parentheses once (LIGGGHTS rescans per level)."""
        text = self.text
        if len(text) > MAX_FORMULA_LENGTH:
            raise _UnsupportedError("Formula too long", 0, f"{len(text)} characters; epsd3 "
                                    f"reads at most MAX_FORMULA_LENGTH = {MAX_FORMULA_LENGTH}")
        open_: list[int] = []
        for found in re.finditer(r"[(),]", text):
            c, k = found.group(), found.start()
            if c == "(":
                open_.append(k)
                if len(open_) > MAX_FORMULA_DEPTH:
                    raise _UnsupportedError("Formula nested too deeply", k, "more than "
                                            f"MAX_FORMULA_DEPTH = {MAX_FORMULA_DEPTH} open "
                                            "parentheses")
            elif c == ")":
                if open_:
                    self.match[open_.pop()] = k
            elif open_:
                commas = self.commas.setdefault(open_[-1], [])
                if len(commas) < 2:
                    commas.append(k)

    def parse(self) -> _Node:
        frames = [_Frame(0, len(self.text), None)]
        while True:
            frame = frames[-1]
            child = self.run(frame)
            if child is not None:
                frames.append(child)
                continue
            frames.pop()
            node = self.finish(frame)
            then = frame.then
            if then is None:
                return node
            parent = frames[-1]
            if isinstance(then, int):  # a parenthesised group
                parent.push_arg(node, then + 1)
                continue
            then.args.append(node)
            if len(then.args) < len(then.bounds):
                start, end = then.bounds[len(then.args)]
                frames.append(_Frame(start, end, then))
                continue
            parent.push_arg(self.call(then), then.close + 1)

    def finish(self, frame: _Frame) -> _Node:
        self.deepest = max(self.deepest, frame.depth.deepest)
        if len(frame.args) != 1:  # cannot happen: every binary operator follows an operand
            raise self.fail(_SYNTAX, frame.start)
        return frame.args[0]

    def run(self, frame: _Frame) -> _Frame | None:
        """Parse on in ``frame``; a new frame for a level to parse first, or None when done."""
        text, end = self.text, frame.end
        args, ops, depth = frame.args, frame.ops, frame.depth
        i = frame.i
        while True:
            c = text[i] if i < end else ""
            if c and c in _SPACE:
                i += 1
                continue
            if c == "(":
                if not frame.expect_arg:
                    raise self.fail(_SYNTAX, i, "'(' follows a value; an operator is missing")
                close = self.matching(i, end)
                return _Frame(i + 1, close, close)
            if c and (c in _DIGITS or c == "."):
                if not frame.expect_arg:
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
                try:  # a well-formed number: what atof reads is the whole of it
                    value = float(text[i:j])
                except ValueError:  # 1.2.3, 1e, .
                    value = _atof(text[i:j])
                frame.push_arg(_Node(lambda ctx, care, v=value: v), j)
                i = j
            elif c in _ALPHA:
                if not frame.expect_arg:
                    raise self.fail(_SYNTAX, i, "a name follows a value; an operator is missing")
                node, after = self.word(i, end)
                if isinstance(node, _Call):
                    start, stop = node.bounds[0]
                    return _Frame(start, stop, node)
                frame.push_arg(node, after)
                i = after
            elif c == "" or c in "+-*/^<>=!&|%":
                op, at = self.operator(i, end)
                i = at + len(op)
                if op == "-" and frame.expect_arg:
                    op = "neg"
                if op in ("neg", "!") and frame.expect_arg:
                    ops.append((op, at))
                    depth.push("op")
                    if op == "!" and self.atom and self.not_at is None:
                        self.not_at = at
                    continue
                if frame.expect_arg:
                    what = "the formula is empty" if not args and not ops and c == "" \
                        else "an operand is missing" if c == "" \
                        else f"{op!r} has no left operand"
                    raise self.fail(_SYNTAX, at, what)
                if op == "!":
                    raise self.fail(_SYNTAX, at, "'!' follows a value (only '!=' can)")
                frame.expect_arg = True
                while ops and _PRECEDENCE[ops[-1][0]] >= _PRECEDENCE[op]:
                    top, top_at = ops.pop()
                    depth.ops -= 1
                    if top in ("neg", "!"):
                        args.append(_Node(combine=_unary(top), kids=(args.pop(),)))
                    else:
                        right = args.pop()
                        args.append(_Node(combine=_binary(top, top_at), kids=(args.pop(), right),
                                          logical=top if top in ("&&", "||") else None))
                        depth.args -= 1
                if op == "":
                    return None
                ops.append((op, at))
                depth.push("op")
            else:
                raise self.fail(_SYNTAX, i, f"unexpected {c!r}")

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
        """Index of the ')' that closes the '(' at ``i`` inside the level ending at ``end``."""
        close = self.match.get(i)
        if close is None or close >= end:
            raise self.fail(_SYNTAX, i, "this '(' is never closed")
        return close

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
        index = _atoi(self.text[i + 1:j])
        if index == 0:
            raise self.fail("Index between variable brackets must be positive", i)
        return index, j + 1

    def word(self, i: int, end: int) -> tuple[_Node | _Call, int]:
        """The name at ``i``: a leaf and the position after it, or a function call to parse."""
        text = self.text
        j = i
        while j < end and text[j] in _WORD:
            j += 1
        word = text[i:j]
        after = text[j] if j < end else ""
        if word[:2] in ("c_", "f_", "v_"):
            return self.reference(word, i, j, end)
        if after == "(":
            return self.function(word, i, j, end), -1
        if after == "[":
            atom_id, after_index = self.brackets(j, end)
            if word not in ATOM_VALUES:
                hint = ("LIGGGHTS 3.8.0 has no density[N]" if word == "density" else
                        f"{word}[N] is not an atom value; use one of " + " ".join(
                            sorted(ATOM_VALUES)))
                raise self.fail("Invalid atom vector in variable formula", i, hint)
            return _Node(self.atom_value(word, atom_id, i)), after_index
        if word in ATOM_VECTORS:
            if not self.atom:
                hint = ("with a granular atom style LIGGGHTS reads density as the per-atom "
                        "vector, not the thermo keyword" if word == "density" else
                        f"{word!r} is a per-atom vector; use {word}[ID] for one atom or an "
                        "atom-style variable")
                raise self.fail("Atom vector in equal-style variable formula", i, hint)
            return _Node(self.atom_vector(word, i)), j
        if word == "PI":
            return _Node(lambda ctx, care: math.pi), j
        if word == "radius":
            raise self.fail("Invalid thermo keyword in variable formula", i,
                            "LIGGGHTS calls the radius r (r, r[ID])")
        if word in _MATH_ARGS or word in ("random", "normal"):
            raise self.fail("Invalid thermo keyword in variable formula", i,
                            f"write {word}(...) with nothing between the name and '('")
        return _Node(self.keyword(word, i)), j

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
            return _Node(self.variable(name, index[0] if index else None, i)), j
        key = None if not index else index[0] if len(index) == 1 else index
        return _Node(self.producer(kind, name, key, i)), j

    def function(self, word: str, i: int, j: int, end: int) -> _Call:
        """Math function ``word`` at ``i`` (its '(' at ``j``), its arguments still to parse."""
        close = self.matching(j, end)
        if word in ("random", "normal"):
            raise _UnsupportedError(f"{word}() is not supported by epsd3", i,
                               "epsd3 keeps no random-number state, so a scene cannot be built "
                               "from random values; start it from a data file (read_data) "
                               "written by the LIGGGHTS run that drew them")
        if word not in _MATH_ARGS:
            if word in _GROUP_FUNCTIONS or word in _SPECIAL_FUNCTIONS:
                kind = "group/region" if word in _GROUP_FUNCTIONS else "special"
                raise _UnsupportedError(f"{word}() is not supported by epsd3", i,
                                   f"epsd3 evaluates no {kind} functions; compute the value "
                                   "with a compute and use c_ID")
            raise self.fail("Invalid math/group/special function in variable formula", i,
                            f"unknown function {word}()")
        # up to 3 arguments split at top-level commas, the rest going to the third (as LIGGGHTS)
        begin, bounds = j + 1, []
        for comma in self.commas.get(j, ()):
            bounds.append((begin, comma))
            begin = comma + 1
        bounds.append((begin, close))
        return _Call(word, i, close, bounds, [])

    def call(self, call: _Call) -> _Node:
        """The node of a math function whose arguments are parsed."""
        word, args = call.word, call.args
        if len(args) != _MATH_ARGS[word]:
            raise self.fail(_INVALID_MATH, call.at, f"{word}() takes {_MATH_ARGS[word]} "
                                                    f"argument(s), not {len(args)}")
        if word == "swiggle" and self.atom and self.swiggle_at is None:
            self.swiggle_at = call.at
        return _Node(combine=_math_function(word, call.at), kids=tuple(args))

    # leaves ------------------------------------------------------------------------------
    def keyword(self, word: str, pos: int) -> _Node:
        return lambda ctx, care: _keyword(ctx, word, pos)

    def atom_value(self, attribute: str, atom_id: int, pos: int) -> _Node:
        def atom_value(ctx: VariableContext, care: np.ndarray | None) -> Value:
            try:
                return float(ctx.atom_value(attribute, atom_id))
            except KeyError:
                raise _UnsupportedError(  # not LIGGGHTS' error: it reads what is there
                    "Invalid atom ID in variable formula", pos,
                    f"there is no atom with ID {atom_id} (LIGGGHTS 3.8.0 would read an "
                    "undefined value)") from None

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
        self._root = _Node(lambda ctx, care: 0.0)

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
        try:
            parser = _Parser(text, style == "atom")
            root = parser.parse()
        except _EvalError as failure:
            error = FormulaUnsupported if isinstance(failure, _UnsupportedError) else FormulaError
            raise error(failure.reason, variable=name, formula=text, position=failure.position,
                        hint=failure.hint) from None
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
                return _evaluate(self._root, ctx, care)
        except _EvalError as failure:
            error = FormulaUnsupported if isinstance(failure, _UnsupportedError) else FormulaError
            raise error(failure.reason, variable=self.name, formula=self.text,
                        position=failure.position, hint=failure.hint) from None


# ----------------------------------------------------------------------------- the store
@dataclass
class _Entry:
    """One variable, as LIGGGHTS' arrays ``style``, ``num``, ``which``, ``pad``, ``data``."""

    style: str
    strings: list[str]  # index/world/universe: the values; file: the current one; the others:
    #                     their arguments (the text of string/getenv/equal/atom)
    num: int = 1  # how many values (loop/uloop: the last one)
    which: int = 0  # the current value (loop/uloop: its number minus 1)
    pad: int = 0  # loop/uloop: zero-padded width
    formula: Formula | None = None
    error: FormulaError | None = None  # a formula that failed to parse: raised when used
    reader: _FileReader | None = None

    @property
    def value(self) -> str:
        """The defining text (the formula of an equal- or atom-style variable)."""
        return self.strings[0]


class _FileReader:
    """``VarReader::read_scalar``: the next value of a file-style variable.

    The file is read once, whole (at most :data:`MAX_VARIABLE_FILE_BYTES`), and cut into lines
    as C's ``fgets`` with LIGGGHTS' 256-byte buffer does: a longer line is several lines, and
    the last character of each is dropped (the newline, or a real character of a cut or
    unterminated line; a line read from a NUL byte on ends there, and at its start is the end
    of the file). ``#`` starts a comment; blank lines are skipped; the value is the text up to
    the end of the first word, leading blanks included.
    """

    def __init__(self, data: bytes) -> None:
        self.data, self.offset = data, 0

    def read(self) -> str | None:
        """The next value, None at the end of the file."""
        data = self.data
        while self.offset < len(data):
            stop = data.find(b"\n", self.offset, self.offset + _MAXLINE - 1)
            stop = min(len(data), self.offset + _MAXLINE - 1) if stop < 0 else stop + 1
            chunk, self.offset = data[self.offset:stop].split(b"\0", 1)[0], stop  # strlen
            if not chunk:  # C sees the end of the file
                return None
            line = chunk[:-1].split(b"#", 1)[0]
            word = re.match(rb"[ \t\n\r\f]*([^ \t\n\r\f]*)", line)
            if word is not None and word.group(1):
                return line[:word.end()].decode("utf-8", "surrogateescape")
        return None


_REDEFINABLE = ("string", "getenv", "equal", "atom")  # replaced by a definition of the style
_KEPT = ("index", "loop", "world", "universe", "uloop", "file", "atomfile")  # first one kept
_FIXED_TEXT = ("index", "world", "universe", "string", "file")
_NO_NEXT = ("string", "equal", "world", "getenv", "atom")
_ILLEGAL = "Illegal variable command"
_ILLEGAL_SUBSTITUTION = "Substitution for illegal variable"
_MAXLINE = 256  # LIGGGHTS' VarReader line buffer (variable.cpp MAXLINE)


def _inumeric(word: str, refuse: Callable[..., FormulaError]) -> int:
    """``Force::inumeric``: digits and signs only (a final ``\\r`` allowed), then C's atoi."""
    body = word[:-1] if word.endswith("\r") else word
    if any(c not in "0123456789+-" for c in body):
        raise refuse("Expected integer parameter in input script or data file",
                     f"{word!r} is not an integer")
    return _atoi(body)


class Variables:
    """The variables of a script, with LIGGGHTS 3.8.0's ``variable`` and ``next`` commands.

    Styles: ``delete index loop world universe uloop string getenv file equal atom``
    (``atomfile`` is refused as unsupported). A ``string``, ``getenv``, ``equal`` or ``atom``
    variable is replaced by a new definition of the same style (another style: error); a new
    definition of an existing ``index``, ``loop``, ``world``, ``universe``, ``uloop`` or
    ``file`` variable is ignored, as in LIGGGHTS. The run has one partition: a ``world``
    variable takes exactly one value, ``universe`` and ``uloop`` step through their values as
    LIGGGHTS' shared counter file would (without writing ``tmp.lammps.variable``).

    Parameters
    ----------
    directory : str or Path, optional
        Where relative ``file`` variable paths are read from (LIGGGHTS' working directory);
        default the current directory.
    environ : mapping, optional
        The environment ``getenv`` variables read; default ``os.environ``.
    """

    def __init__(self, directory: str | os.PathLike[str] | None = None,
                 environ: Mapping[str, str] | None = None) -> None:
        self._entries: dict[str, _Entry] = {}
        self._memo: dict[tuple[str, str], Value | str] | None = None  # see memoized()
        self._directory = Path(directory) if directory is not None else None
        self._environ = os.environ if environ is None else environ
        self._next_universe = 1  # the counter in LIGGGHTS' tmp.lammps.variable file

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
        """Run ``variable NAME STYLE ARGS...`` (``Variable::set``).

        Parameters
        ----------
        name : str
            Letters, digits and underscores.
        style : str
            ``delete``, ``index``, ``loop``, ``world``, ``universe``, ``uloop``, ``string``,
            ``getenv``, ``file``, ``equal`` or ``atom``.
        *args : str
            The command's remaining words, quotes removed (one formula for equal/atom).

        Raises
        ------
        FormulaError
            LIGGGHTS' message for a malformed command (``Illegal variable command``, ``Cannot
            redefine variable as a different style``, ...), checked in LIGGGHTS' order: the
            name is checked last, only for a new variable. A formula that does not parse is
            not reported here but when the variable is used, as LIGGGHTS does.
        FormulaUnsupported
            For ``atomfile``.
        """
        def refuse(reason: str, hint: str | None = None,
                   error: type[FormulaError] = FormulaError) -> FormulaError:
            return error(reason, variable=name, hint=hint)

        narg = 2 + len(args)
        existing = self._entries.get(name)
        if style == "delete":
            if args:
                raise refuse(_ILLEGAL, "delete takes no arguments")
            self._entries.pop(name, None)
            return
        if style in ("index", "world", "universe") and not args:
            raise refuse(_ILLEGAL, f"{style} needs at least one string")
        if style == "uloop" and not (narg == 3 or (narg == 4 and args[1] == "pad")):
            raise refuse(_ILLEGAL, "uloop takes N, then maybe pad")
        if style in ("string", "getenv", "file", "atomfile", "equal", "atom") and narg != 3:
            raise refuse(_ILLEGAL, f"{style} takes one argument"
                         + (" (quote a formula with spaces)" if style in ("equal", "atom")
                            else ""))
        if style in _KEPT:
            if existing is not None:
                return
            entry = self._new_kept(name, style, args, refuse)
        elif style in _REDEFINABLE:
            if existing is not None and existing.style != style:
                raise refuse("Cannot redefine variable as a different style",
                             f"{name} is {existing.style}-style")
            entry = _Entry(style, [args[0]])
            if style in ("equal", "atom"):
                try:
                    entry.formula = Formula.parse(args[0], name=name, style=style)
                except FormulaError as error:
                    entry.error = error
        else:
            raise refuse(_ILLEGAL, f"unknown variable style {style!r}; LIGGGHTS 3.8.0 has "
                         "delete index loop world universe uloop string getenv file atomfile "
                         "equal atom")
        if any(c not in _WORD for c in name):
            raise refuse("Variable name must be alphanumeric or underscore characters")
        self._entries.pop(name, None)
        self._entries[name] = entry

    def _new_kept(self, name: str, style: str, args: Sequence[str],
                  refuse: Callable[..., FormulaError]) -> _Entry:
        """A new index, loop, world, universe, uloop or file variable."""
        if style == "index":
            return _Entry("index", list(args), num=len(args))
        if style == "loop":
            return self._loop(args, refuse)
        if style == "world":
            if len(args) != 1:
                raise refuse("World variable count doesn't match # of partitions",
                             f"{len(args)} values for the 1 partition of this run")
            return _Entry("world", list(args), num=1)
        if style == "file":
            reader = _FileReader(self._read_file(args[0], refuse))
            value = reader.read()
            if value is None:
                raise refuse("File variable could not read value", f"{args[0]} holds no value")
            return _Entry("file", [value], reader=reader)
        if style == "atomfile":
            raise refuse("atomfile-style variables are not supported by epsd3", "per-atom "
                         "values read from a file need an atom map; set them with read_data or "
                         "an atom-style formula", FormulaUnsupported)
        if style == "universe":
            entry = _Entry("universe", list(args), num=len(args))
        else:
            num = _inumeric(args[0], refuse)
            entry = _Entry("uloop", list(args), num=num,
                           pad=len(str(num)) if len(args) == 2 else 0)
            if num < 1:
                raise refuse("Universe/uloop variable count < # of partitions",
                             f"uloop {num} with the 1 partition of this run")
        self._next_universe = 1  # LIGGGHTS rewrites its counter file
        for other in self._entries.values():
            if other.style in ("universe", "uloop") and other.num and other.num != entry.num:
                raise refuse("All universe/uloop variables must have same # of values",
                             f"{entry.num} here, {other.num} before")
        return entry

    @staticmethod
    def _loop(args: Sequence[str], refuse: Callable[..., FormulaError]) -> _Entry:
        """``loop N [pad]`` or ``loop N1 N2 [pad]``."""
        narg = 2 + len(args)
        if narg == 3 or (narg == 4 and args[1] == "pad"):
            first, last = 1, _inumeric(args[0], refuse)
            if last <= 0:
                raise refuse(_ILLEGAL, f"loop N needs N > 0, not {last}")
        elif narg == 4 or (narg == 5 and args[2] == "pad"):
            first, last = _inumeric(args[0], refuse), _inumeric(args[1], refuse)
            if first > last or last < 0:
                raise refuse(_ILLEGAL, f"loop N1 N2 needs N1 <= N2 and N2 >= 0, not {first} "
                             f"{last}")
        else:
            raise refuse(_ILLEGAL, "loop takes N (> 0) or N1 N2 (N1 <= N2), then maybe pad")
        pad = len(str(last)) if args[-1] == "pad" and narg in (4, 5) else 0
        return _Entry("loop", list(args), num=last, which=first - 1, pad=pad)

    def _read_file(self, path: str, refuse: Callable[..., FormulaError]) -> bytes:
        file = Path(path) if self._directory is None else self._directory / path
        try:
            with open(file, "rb") as stream:
                size = os.fstat(stream.fileno()).st_size  # 0 for a pipe or a device
                data = b"" if size > MAX_VARIABLE_FILE_BYTES else stream.read(
                    MAX_VARIABLE_FILE_BYTES + 1)
        except OSError as error:
            raise refuse(f"Cannot open file variable file {path}",
                         error.strerror or str(error)) from None
        if max(size, len(data)) > MAX_VARIABLE_FILE_BYTES:
            raise refuse("File of file-style variable too large", f"{path} holds more than "
                         f"MAX_VARIABLE_FILE_BYTES = {MAX_VARIABLE_FILE_BYTES} bytes (epsd3's "
                         "limit)", FormulaUnsupported)
        return data

    def next(self, names: Sequence[str], echo: Callable[[str], None] | None = None) -> bool:
        """Run ``next NAMES...`` (``Variable::next``): advance each variable to its next value.

        Parameters
        ----------
        names : sequence of str
            The command's arguments: variables of one style (``universe`` and ``uloop`` may
            be mixed); ``index``, ``loop``, ``universe``, ``uloop`` or ``file``.
        echo : callable, optional
            Gets the line LIGGGHTS prints for ``universe``/``uloop`` variables
            (``Increment via next: value N on partition 0``).

        Returns
        -------
        bool
            True when any of them ran out of values: those are deleted (so they can be
            defined anew) and the caller skips the next ``jump`` (LIGGGHTS' ``jump_skip``).

        Raises
        ------
        FormulaError
            ``Illegal next command`` (no names), ``Invalid variable in next command``, ``All
            variables in next command must be same style``, ``Invalid variable style with
            next command``.
        """
        if not names:
            raise FormulaError("Illegal next command", hint="next needs variable names")
        for name in names:
            if name not in self._entries:
                raise FormulaError("Invalid variable in next command", variable=name,
                                   hint="not defined")
        first = self._entries[names[0]].style
        for name in names:
            style = self._entries[name].style
            if style != first and {style, first} != {"universe", "uloop"}:
                raise FormulaError("All variables in next command must be same style",
                                   variable=name, hint=f"{name} is {style}-style, {names[0]} "
                                   f"is {first}-style")
        if first in _NO_NEXT:
            raise FormulaError("Invalid variable style with next command", variable=names[0],
                               hint=f"{first}-style variables have one value")
        if first in ("universe", "uloop"):
            index = self._next_universe
            self._next_universe += 1
            if echo is not None:
                echo(f"Increment via next: value {index + 1} on partition 0")
        exhausted = False
        for name in names:
            entry = self._entries.get(name)
            if entry is None:  # a name given twice and deleted the first time
                raise FormulaError("Invalid variable in next command", variable=name,
                                   hint="it ran out of values earlier in this command")
            if first in ("universe", "uloop"):
                entry.which = index
                done = entry.which >= entry.num
            elif first == "file":
                assert entry.reader is not None
                value = entry.reader.read()
                done = value is None
                entry.strings = [value or ""]
            else:
                entry.which += 1
                done = entry.which >= entry.num
            if done:
                exhausted = True
                del self._entries[name]
        return exhausted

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

    def compute_equal(self, expr: str, ctx: VariableContext) -> float:
        """The value of formula ``expr`` now (``Variable::compute_equal(char *)``).

        Raises
        ------
        FormulaError
            With LIGGGHTS' message, the formula and a caret under the position.
        """
        return float(Formula.parse(expr).evaluate(_Scope(ctx, self, ())))

    def immediate(self, expr: str, ctx: VariableContext) -> str:
        """The text ``$(expr)`` becomes: ``%.20g`` of the value, as ``Input::substitute``.

        ``inf``, ``-inf``, ``nan`` and ``-nan`` are written as glibc's ``printf`` writes them.

        Raises
        ------
        FormulaError
            As :meth:`compute_equal` (``Divide by 0 in variable formula``, ...).
        """
        return _c_format(self.compute_equal(expr, ctx), 20)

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
        """The text that ``${name}`` or ``$x`` becomes (``Variable::retrieve``).

        The current string of an index, world, universe, string or file variable; the number
        of a loop or uloop variable (zero-padded with ``pad``); ``%.15g`` of an equal-style
        variable's value; the environment variable of a getenv one (empty if unset).

        Raises
        ------
        SubstitutionError
            ``Substitution for illegal variable``: for an undefined, atom-style (or
            atomfile-style) variable, where LIGGGHTS' ``retrieve()`` returns NULL.
        FormulaError
            For the errors of an equal-style variable's formula.
        """
        entry = self._entries.get(name)
        text = None if entry is None else self._text(entry, ctx, (name,))
        if text is None:
            raise SubstitutionError(_ILLEGAL_SUBSTITUTION, variable=name,
                                    hint="not defined" if entry is None else "atom-style "
                                    "variables cannot be substituted; use v_name[ID]")
        return text

    def _text(self, entry: _Entry, ctx: VariableContext, chain: tuple[str, ...]) -> str | None:
        """``Variable::retrieve`` of ``entry``: its text, None for an atom-style variable."""
        if entry.which >= entry.num:
            return None
        style = entry.style
        if style in _FIXED_TEXT:
            return entry.strings[entry.which]
        if style in ("loop", "uloop"):
            return f"{entry.which + 1:0{entry.pad}d}" if entry.pad else str(entry.which + 1)
        if style == "getenv":
            return self._environ.get(entry.value, "")
        if style == "equal":
            key = (chain[-1], "text")
            if self._memo is not None and key in self._memo:
                return self._memo[key]  # type: ignore[return-value]
            text = _c_format(self._formula(entry).evaluate(_Scope(ctx, self, chain)), 15)
            if self._memo is not None:
                self._memo[key] = text
            return text
        return None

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
        if chain is not None and len(chain) >= MAX_REFERENCE_DEPTH:
            raise FormulaUnsupported("Variable references nested too deeply",
                                     variable=chain[-1], hint=f"more than MAX_REFERENCE_DEPTH = "
                                     f"{MAX_REFERENCE_DEPTH} variables refer to each other in a "
                                     "chain (epsd3's limit)")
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
        if entry.style != "atom":
            text = self._text(entry, ctx, (*chain, name))
            if text is None:
                raise FormulaError("Invalid variable evaluation in variable formula",
                                   variable=chain[-1] if chain else None,
                                   hint=f"v_{name} has no value")
            return _atof(text)  # LIGGGHTS' retrieve() + atof()
        formula = self._formula(entry)
        scope = _Scope(ctx, self, (*chain, name))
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
