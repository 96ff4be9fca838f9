"""``epsd3.libm``: the C library's bits on arrays, where NumPy's SIMD ufuncs may differ."""

from __future__ import annotations

import ctypes
import ctypes.util
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from epsd3 import libm

LIBC = ctypes.CDLL(ctypes.util.find_library("m") or "libm.so.6")
UNARY = ("exp", "log", "log10", "sin", "cos", "tan", "asin", "acos", "atan")
BINARY = ("pow", "atan2", "fmod")


def c_value(name: str, *args: float) -> float:
    """The C library's own result, called through ctypes (what LIGGGHTS gets)."""
    fn = getattr(LIBC, name)
    fn.restype = ctypes.c_double
    fn.argtypes = [ctypes.c_double] * len(args)
    return float(fn(*args))


def same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return np.array_equal(np.asarray(a).view(np.int64), np.asarray(b).view(np.int64))


@pytest.fixture(params=["as this CPU allows", "element by element"])
def path(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> str:
    """Each test with NumPy's ufunc where libm trusts it on this CPU, and with the
    element-by-element C calls forced (the path of an AVX-512 machine) on every machine."""
    if request.param == "element by element":
        monkeypatch.setattr(libm, "numpy_is_libm", lambda name: False)
    return request.param


def test_pow_of_an_array_is_the_c_librarys_element_for_element(path: str) -> None:
    """200,000 arguments of the Hooke stiffness' ``pow(x, 0.2)``: on an AVX-512 CPU
    ``np.power`` differs from glibc on about 6 % of them; libm.pow on none."""
    x = np.random.default_rng(7).uniform(1e-12, 1e3, 200_000)
    expected = np.array([math.pow(v, 0.2) for v in x.tolist()])
    assert same_bits(libm.pow(x, 0.2), expected)


def test_numpy_is_trusted_only_where_it_gives_the_c_librarys_bits() -> None:
    """Where libm uses NumPy's ufunc, 100,000 fresh arguments agree bit for bit (the probe
    used 4,096 others); a ufunc NumPy dispatches to a SIMD loop of its own, or whose loop
    NumPy does not report, is never used."""
    rng = np.random.default_rng(3)
    for name, (ufunc, draw) in libm._UFUNCS.items():
        if libm._dispatched(ufunc) is not False:
            assert not libm.numpy_is_libm(name)
        if libm.numpy_is_libm(name):
            args = draw(rng, 100_000)
            want = [getattr(math, name)(*v) for v in zip(*(a.tolist() for a in args), strict=True)]
            assert same_bits(ufunc(*args), np.array(want)), name


@pytest.mark.parametrize("name", UNARY)
def test_each_unary_function_is_the_c_librarys(name: str, path: str) -> None:
    rng = np.random.default_rng(11)
    x = rng.uniform(-1.0, 1.0, 5000) if name in ("asin", "acos") else rng.uniform(1e-6, 50, 5000)
    got = getattr(libm, name)(x)
    assert same_bits(got, np.array([c_value(name, v) for v in x.tolist()]))


@pytest.mark.parametrize("forced", [False, True])
@given(x=st.floats(allow_nan=False), y=st.floats(allow_nan=False))
def test_binary_functions_give_cs_value_where_math_raises(forced: bool, x: float, y: float
                                                          ) -> None:
    """Poles, domain errors and overflow (``pow(0, -1)``, ``pow(-8, 1/3)``, ``pow(10, 400)``,
    ``fmod(inf, 1)``) are C's inf and NaN with C's signs, in arrays and for floats."""
    real = libm.numpy_is_libm
    libm.numpy_is_libm = (lambda name: False) if forced else real
    try:
        _compare_binary(x, y)
    finally:
        libm.numpy_is_libm = real


def _compare_binary(x: float, y: float) -> None:
    for name in BINARY:
        want = c_value(name, x, y)
        assert same_bits(np.float64(getattr(libm, name)(x, y)), np.float64(want))
        got = getattr(libm, name)(np.array([x, 1.5]), np.array([y, 0.5]))
        assert same_bits(got[0], np.float64(want))


@pytest.mark.parametrize(("name", "arg"), [("log", 0.0), ("log", -1.0), ("exp", 1000.0),
                                           ("sin", math.inf), ("acos", 2.0), ("log10", -0.0)])
def test_unary_special_values_are_cs(name: str, arg: float, path: str) -> None:
    want = np.float64(c_value(name, arg))
    assert same_bits(np.float64(getattr(libm, name)(arg)), want)
    assert same_bits(getattr(libm, name)(np.array([arg, 0.5]))[0], want)


def test_shapes_broadcast_and_signed_zeros_are_kept(path: str) -> None:
    out = libm.pow(np.full((2, 3), 2.0), np.array([1.0, 2.0, 0.5]))
    assert out.shape == (2, 3)
    assert same_bits(out[1], np.array([2.0, 4.0, math.sqrt(2.0)]))
    assert same_bits(libm.pow(np.array([-0.0, 0.0]), -1.0), np.array([-math.inf, math.inf]))
    assert isinstance(libm.cos(1.0), float)
