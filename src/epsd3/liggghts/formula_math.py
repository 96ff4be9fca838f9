"""The operators and math functions of LIGGGHTS formulas, with C's results.

Mirrors the operator cases of ``Variable::evaluate()`` / ``collapse_tree()`` / ``eval_tree()``
and ``Variable::math_function()`` of LIGGGHTS 3.8.0 (``src/variable.cpp``): each operator or
function becomes a combiner, ``(context, care, *operands) -> value``, of a
:class:`~epsd3.liggghts.formula_tree.Node`. Operands are floats or float64 arrays (per atom).

Scalar parts are computed with Python's :mod:`math` functions, which call the same C library as
LIGGGHTS, so an equal-style formula gives LIGGGHTS' bits; NumPy's vectorised ``exp``, ``pow``
etc. can differ from it in the last bit. Where :mod:`math` raises and C returns inf or NaN
(``pow``, ``sin``/``cos``/``tan`` of inf, ``fmod`` of inf) the C value is returned, the NaN
with its sign bit set as glibc's on x86-64. LIGGGHTS' own math errors (``Divide by 0 in
variable formula``, ...) are raised only for the atoms of ``care``.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable, Sequence

import numpy as np

from epsd3 import libm
from epsd3.liggghts.formula_tree import (
    Combine,
    EvalError,
    Value,
    VariableContext,
    read_keyword,
    read_run_window,
)

__all__ = ["INVALID_MATH", "MATH_ARGS", "binary_operator", "math_function", "unary_operator"]

#: Arguments of each math function LIGGGHTS 3.8.0 knows.
MATH_ARGS = {"sqrt": 1, "exp": 1, "ln": 1, "log": 1, "abs": 1, "sin": 1, "cos": 1, "tan": 1,
             "asin": 1, "acos": 1, "atan": 1, "atan2": 2, "ceil": 1, "floor": 1, "round": 1,
             "ramp": 2, "stagger": 2, "logfreq": 3, "stride": 3, "vdisplace": 2,
             "swiggle": 3, "cwiggle": 3}
#: LIGGGHTS' message for a math function it cannot evaluate.
INVALID_MATH = "Invalid math function in variable formula"


def _vec(*values: Value) -> bool:
    return any(type(v) is np.ndarray for v in values)


def _check(bad: object, care: np.ndarray | None, reason: str, position: int) -> None:
    """Raise ``reason`` if ``bad`` holds for a scalar, or for an atom that counts."""
    if type(bad) is np.ndarray:
        if care is not None:
            bad = bad & care
        if bad.any():
            raise EvalError(reason, position)
    elif bad:
        raise EvalError(reason, position)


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
        raise EvalError(INVALID_MATH, position, f"{value!r} is not an integer LIGGGHTS can use")
    return int(value)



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
    "sqrt": (math.sqrt, np.sqrt), "exp": (libm.exp, libm.exp), "ln": (libm.log, libm.log),
    "log": (libm.log10, libm.log10), "abs": (math.fabs, np.abs), "sin": (libm.sin, libm.sin),
    "cos": (libm.cos, libm.cos), "tan": (libm.tan, libm.tan),
    "asin": (libm.asin, libm.asin), "acos": (libm.acos, libm.acos),
    "atan": (libm.atan, libm.atan), "ceil": (lambda a: float(np.ceil(a)), np.ceil),
    "floor": (lambda a: float(np.floor(a)), np.floor), "round": (_round, _round),
}


def math_function(name: str, pos: int) -> Combine:
    """The combiner of LIGGGHTS math function ``name`` (its arguments already evaluated).

    Parameters
    ----------
    name : str
        One of :data:`MATH_ARGS`, called with that many arguments.
    pos : int
        Where the call starts in the formula (for messages).

    Returns
    -------
    callable
        ``(context, care, *arguments) -> value``.
    """
    if name in _UNARY:
        scalar, vector = _UNARY[name]
        check = _UNARY_CHECKS.get(name)

        def one_argument(ctx: VariableContext, care: np.ndarray | None, a: Value) -> Value:
            if check is not None:
                _check(check[0](a), care, check[1], pos)
            return vector(a) if type(a) is np.ndarray else scalar(a)

        return one_argument
    if name == "atan2":
        def atan2(ctx: VariableContext, care: np.ndarray | None, y: Value, x: Value) -> Value:
            return libm.atan2(y, x)

        return atan2

    if name in ("stagger", "logfreq", "stride"):
        def step_function(ctx: VariableContext, care: np.ndarray | None, *values: Value) -> Value:
            now = int(read_keyword(ctx, "step", pos))
            return _elementwise(lambda *v: _STEP_FUNCTIONS[name](now, pos, *v), values, care)

        return step_function

    def run_function(ctx: VariableContext, care: np.ndarray | None, *values: Value) -> Value:
        begin, end = read_run_window(ctx, name, pos)
        now = int(read_keyword(ctx, "step", pos))
        dt = read_keyword(ctx, "dt", pos) if name != "ramp" else 0.0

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
                raise EvalError(INVALID_MATH, pos, f"the period of {name}() is 0")
            omega = 2.0 * math.pi / v[2]
            if name == "swiggle":
                return v[0] + v[1] * libm.sin(omega * delta * dt)
            return v[0] + v[1] * (1.0 - libm.cos(omega * delta * dt))

        if name in ("ramp", "vdisplace"):  # no per-atom check: vectorise
            if _vec(*values):
                return np.asarray(one(*values), dtype=np.float64)
            return one(*values)
        return _elementwise(one, values, care)

    return run_function


def _stagger(now: int, pos: int, x: float, y: float) -> float:
    i1, i2 = _cint(x, pos), _cint(y, pos)
    if i1 <= 0 or i2 <= 0 or i1 <= i2:
        raise EvalError(INVALID_MATH, pos, "stagger(x,y) needs x > y > 0")
    lower = now // i1 * i1
    return float(lower + i2 if now - lower < i2 else lower + i1)


def _logfreq(now: int, pos: int, x: float, y: float, z: float) -> float:
    i1, i2, i3 = _cint(x, pos), _cint(y, pos), _cint(z, pos)
    if i1 <= 0 or i2 <= 0 or i3 <= 0 or i2 >= i3:
        raise EvalError(INVALID_MATH, pos, "logfreq(x,y,z) needs x, y, z > 0 and y < z")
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
        raise EvalError(INVALID_MATH, pos, "stride(x,y,z) needs 0 <= x <= y and z > 0")
    if now < i1:
        return float(i1)
    if now < i2:
        value = i1 + (now - i1) // i3 * i3 + i3
        return float(value) if value <= i2 else 9.0e18
    return 9.0e18


_STEP_FUNCTIONS: dict[str, Callable[..., float]] = {
    "stagger": _stagger, "logfreq": _logfreq, "stride": _stride}


def binary_operator(op: str, pos: int) -> Combine:
    """The combiner of binary operator ``op``.

    Parameters
    ----------
    op : str
        ``+ - * / % ^ < <= > >= == != && ||``.
    pos : int
        Where the operator is in the formula (for messages).

    Returns
    -------
    callable
        ``(context, care, left, right) -> value``.
    """
    if op == "+":
        return lambda ctx, care, a, b: a + b
    if op == "-":
        return lambda ctx, care, a, b: a - b
    if op == "*":
        return lambda ctx, care, a, b: a * b
    if op in ("/", "%", "^"):
        reason = {"/": "Divide by 0 in variable formula", "%": "Modulo 0 in variable formula",
                  "^": "Power by 0 in variable formula"}[op]
        vector = {"/": np.divide, "%": libm.fmod, "^": libm.pow}[op]
        scalar = {"/": operator.truediv, "%": libm.fmod, "^": libm.pow}[op]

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


def unary_operator(op: str) -> Combine:
    """The combiner of unary operator ``op``: ``"neg"`` (unary ``-``) or ``"!"``."""
    if op == "neg":
        return lambda ctx, care, a: -a

    def logical_not(ctx: VariableContext, care: np.ndarray | None, a: Value) -> Value:
        if type(a) is np.ndarray:
            return (a == 0.0).astype(np.float64)
        return 1.0 if a == 0.0 else 0.0

    return logical_not
