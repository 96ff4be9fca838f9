"""The C math library's functions on arrays, element for element as glibc computes them.

LIGGGHTS calls ``pow``, ``exp``, ``log``, ``sin``, ``acos``... of the C library, one double at
a time. NumPy's ufuncs of the same names are not that library: on a CPU with AVX-512, NumPy
2.x evaluates float64 ``power``, ``exp``, ``log``, ``arccos``, ``arctan2`` and others with
its own SIMD code (Intel's SVML), whose last bit differs from glibc's for a few percent of the
arguments (measured on an AMD EPYC with AVX-512: ``np.power(x, 0.2)`` on 6 % of 200,000
random x, ``np.exp`` on 4 %, ``np.arccos`` on 9 %; ``np.sqrt``, which IEEE 754 rounds
exactly, never). So every formula that must give LIGGGHTS' bits takes its transcendental
functions from here; NumPy's ufuncs remain right wherever only the value matters.

Each function takes floats or float64 arrays (any shape) and returns a float or an array of
that shape, with the C library's bits:

- where NumPy's ufunc *is* the C library on this CPU (it calls ``npy_pow`` and friends unless
  it has a SIMD loop of its own for the CPU), the ufunc itself, at NumPy's speed. Whether it is
  is decided once per function and process (:func:`numpy_is_libm`: NumPy reports its baseline
  loop, and 4,096 arguments of the function's domain agree bit for bit);
- otherwise Python's :mod:`math`, which calls the C library, on every element (about 0.1-0.2 us
  each; one call for an array whose elements are all the same), and where :mod:`math` raises
  instead of returning C's value (a pole, a domain error, an overflow: ``log(0)`` is ``-inf``
  in C, ``pow(-8, 1/3)`` NaN, ``exp(1000)`` ``inf``), the C library itself through
  :mod:`ctypes`.

A foundation module beside :mod:`epsd3.cnumber`: it imports nothing of epsd3.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import math
from collections.abc import Callable
from functools import cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["acos", "asin", "atan", "atan2", "cos", "exp", "fmod", "log", "log10", "pow", "sin",
           "tan"]

FloatOrArray = float | NDArray[np.float64]


@cache
def _c_function(name: str, arity: int) -> Callable[..., float]:
    """The C library's ``double name(double[, double])`` through ctypes."""
    lib = ctypes.CDLL(ctypes.util.find_library("m") or "libm.so.6")
    fn = getattr(lib, name)
    fn.restype = ctypes.c_double
    fn.argtypes = [ctypes.c_double] * arity
    return fn


#: NumPy's ufunc of each C function, and the arguments :func:`numpy_is_libm` compares on.
_Draw = Callable[[np.random.Generator, int], tuple[np.ndarray, ...]]
_UFUNCS: dict[str, tuple[np.ufunc, _Draw]] = {
    "pow": (np.power, lambda g, n: (g.uniform(1e-6, 1e3, n),
                                    g.choice([0.2, 0.4, 1.5, -0.5, g.uniform(-3, 3)], n))),
    "exp": (np.exp, lambda g, n: (g.uniform(-50.0, 50.0, n),)),
    "log": (np.log, lambda g, n: (np.exp(g.uniform(-30.0, 30.0, n)),)),
    "log10": (np.log10, lambda g, n: (np.exp(g.uniform(-30.0, 30.0, n)),)),
    "sin": (np.sin, lambda g, n: (g.uniform(-100.0, 100.0, n),)),
    "cos": (np.cos, lambda g, n: (g.uniform(-100.0, 100.0, n),)),
    "tan": (np.tan, lambda g, n: (g.uniform(-100.0, 100.0, n),)),
    "asin": (np.arcsin, lambda g, n: (g.uniform(-1.0, 1.0, n),)),
    "acos": (np.arccos, lambda g, n: (g.uniform(-1.0, 1.0, n),)),
    "atan": (np.arctan, lambda g, n: (g.uniform(-1e3, 1e3, n),)),
    "atan2": (np.arctan2, lambda g, n: (g.uniform(-10.0, 10.0, n), g.uniform(-10.0, 10.0, n))),
    "fmod": (np.fmod, lambda g, n: (g.uniform(-100.0, 100.0, n), g.uniform(0.1, 10.0, n))),
}


def _dispatched(ufunc: np.ufunc) -> bool | None:
    """Whether NumPy runs a SIMD loop of its own for ``ufunc`` on float64 on this CPU (not its
    baseline loop, which calls the C library); None where NumPy does not say."""
    try:
        from numpy.lib.introspect import opt_func_info
    except ImportError:  # NumPy < 2.1
        return None
    loops = opt_func_info(func_name=f"^{ufunc.__name__}$", signature="float64").get(
        ufunc.__name__)
    if not loops:
        return None
    return any(not loop["current"].startswith("baseline") for loop in loops.values())


@cache
def numpy_is_libm(name: str) -> bool:
    """Whether NumPy's float64 ufunc of the C function ``name`` gives the C library's bits on
    this CPU: NumPy's own report of the loop it dispatches to must be its baseline loop (a
    SIMD loop of its own, or no report, as from NumPy < 2.1 or for ``fmod``, is never trusted,
    since SVML's rarely differing log would pass a finite comparison), and 4,096 arguments of
    its domain (seeded) must agree bit for bit with :mod:`math`."""
    ufunc, draw = _UFUNCS[name]
    if _dispatched(ufunc) is not False:  # a SIMD loop of NumPy's own, or NumPy does not say
        return False
    args = draw(np.random.default_rng(20261221), 4096)
    fast = getattr(math, name)
    want = np.fromiter(map(fast, *(a.tolist() for a in args)), np.float64, args[0].size)
    with np.errstate(all="ignore"):
        got = ufunc(*args)
    return bool(np.array_equal(got.view(np.int64), want.view(np.int64)))


def _constant(a: NDArray[np.float64]) -> bool:
    """True when every element of ``a`` has the bits of the first (a broadcast scalar, or
    the one particle size of a monodisperse scene)."""
    bits = a.view(np.int64)
    return bool(np.all(bits == bits.flat[0]))


def _apply(fast: Callable[..., float], c_name: str, *args: ArrayLike) -> FloatOrArray:
    """``fast`` (a :mod:`math` function) on every element of the broadcast ``args``; the C
    library's ``c_name`` for the whole call when ``fast`` raises on an element."""
    if all(isinstance(a, float | int) for a in args):
        try:
            return fast(*map(float, args))
        except (ValueError, OverflowError):
            return float(_c_function(c_name, len(args))(*map(float, args)))
    if numpy_is_libm(c_name):  # NumPy calls the C library here: its ufunc, at its speed
        with np.errstate(all="ignore"):
            return _UFUNCS[c_name][0](*(np.asarray(a, dtype=np.float64) for a in args))
    arrays = np.broadcast_arrays(*(np.asarray(a, dtype=np.float64) for a in args))
    shape = arrays[0].shape
    if arrays[0].size > 1 and all(_constant(a) for a in arrays):  # one value: one call
        return np.full(shape, _apply(fast, c_name, *(float(a.flat[0]) for a in arrays)))
    flat = [a.ravel().tolist() for a in arrays]
    count = len(flat[0])
    try:
        out = np.fromiter(map(fast, *flat), np.float64, count)
    except (ValueError, OverflowError):  # C's value where math refuses (rare: NaN or inf)
        out = np.fromiter(map(_c_function(c_name, len(args)), *flat), np.float64, count)
    return out.reshape(shape)


def pow(x: ArrayLike, y: ArrayLike) -> FloatOrArray:
    """C's ``pow(x, y)``, element-wise (broadcast)."""
    return _apply(math.pow, "pow", x, y)


def fmod(x: ArrayLike, y: ArrayLike) -> FloatOrArray:
    """C's ``fmod(x, y)``, element-wise (broadcast)."""
    return _apply(math.fmod, "fmod", x, y)


def exp(x: ArrayLike) -> FloatOrArray:
    """C's ``exp(x)``, element-wise."""
    return _apply(math.exp, "exp", x)


def log(x: ArrayLike) -> FloatOrArray:
    """C's ``log(x)`` (natural), element-wise."""
    return _apply(math.log, "log", x)


def log10(x: ArrayLike) -> FloatOrArray:
    """C's ``log10(x)``, element-wise."""
    return _apply(math.log10, "log10", x)


def sin(x: ArrayLike) -> FloatOrArray:
    """C's ``sin(x)``, element-wise."""
    return _apply(math.sin, "sin", x)


def cos(x: ArrayLike) -> FloatOrArray:
    """C's ``cos(x)``, element-wise."""
    return _apply(math.cos, "cos", x)


def tan(x: ArrayLike) -> FloatOrArray:
    """C's ``tan(x)``, element-wise."""
    return _apply(math.tan, "tan", x)


def asin(x: ArrayLike) -> FloatOrArray:
    """C's ``asin(x)``, element-wise."""
    return _apply(math.asin, "asin", x)


def acos(x: ArrayLike) -> FloatOrArray:
    """C's ``acos(x)``, element-wise."""
    return _apply(math.acos, "acos", x)


def atan(x: ArrayLike) -> FloatOrArray:
    """C's ``atan(x)``, element-wise."""
    return _apply(math.atan, "atan", x)


def atan2(y: ArrayLike, x: ArrayLike) -> FloatOrArray:
    """C's ``atan2(y, x)``, element-wise (broadcast)."""
    return _apply(math.atan2, "atan2", y, x)
