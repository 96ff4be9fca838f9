"""Array helpers shared by the kernels: argument checks and LIGGGHTS-order dot products.

Kernels validate at their public boundary with these (the argument named in backticks)
and compute 3-vector dot products with :func:`dot`, whose summation order is LIGGGHTS'
for any memory layout. The checks never warn: a finite 1e308 is not an error, and the
sums they take to find NaN and inf in one pass may overflow silently.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np
from numpy.typing import ArrayLike, DTypeLike

from epsd3.errors import InputError

__all__ = ["dot", "finite_float", "float_dtype", "nonfinite_contacts", "outputs",
           "overflow_error", "per_contact", "require_finite", "require_positive", "rows"]


def float_dtype(dtype: DTypeLike) -> np.dtype:
    """``dtype`` as float64 or float32, the two precisions the kernels compute in."""
    dt = np.dtype(dtype)
    if dt not in (np.float64, np.float32):
        raise InputError(f"`dtype` must be float64 or float32, got {dt}")
    return dt


def dot(a: np.ndarray, b: np.ndarray, *, out: np.ndarray, scratch: np.ndarray) -> None:
    """Row-wise ``(a0 b0 + a1 b1) + a2 b2`` of two (3, n) arrays, in this order.

    Written out because ``np.einsum("ij,ij->j")``, although faster, rounds
    differently depending on the layout and the length of its operands (312
    of 1000 random dot products of Fortran-ordered operands differ in the last
    bit; a one-contact slice differed from the same contact in a batch), which
    would make a contact's result depend on its neighbours in memory.
    """
    np.multiply(a[0], b[0], out=out)
    np.multiply(a[1], b[1], out=scratch)
    np.add(out, scratch, out=out)
    np.multiply(a[2], b[2], out=scratch)
    np.add(out, scratch, out=out)


def _convert(name: str, a: ArrayLike, dtype: DTypeLike) -> np.ndarray:
    """``a`` as an array of ``dtype``; refuses finite values that float32 cannot hold."""
    if np.dtype(dtype) != np.float32:
        return np.asarray(a, dtype=dtype)
    with np.errstate(over="ignore"):
        arr = np.asarray(a, dtype=np.float32)
    if arr is not a and not _finite_sum(arr):
        big = np.isinf(arr) & np.isfinite(np.asarray(a, dtype=np.float64))
        if big.any():
            raise InputError(f"`{name}` holds finite values beyond the float32 range "
                             f"(|x| > 3.4e38); compute in float64 (dtype=np.float64)")
    return arr


def rows(name: str, a: ArrayLike, dtype: DTypeLike = np.float64) -> np.ndarray:
    arr = _convert(name, a, dtype)
    if arr.ndim != 2 or arr.shape[0] != 3:
        hint = " (transpose an (m, 3) array with .T)" if arr.ndim == 2 and arr.shape[1] == 3 else ""
        raise InputError(f"`{name}` must have shape (3, m), got {arr.shape}{hint}")
    return arr


def per_contact(name: str, a: ArrayLike, m: int, dtype: DTypeLike = np.float64) -> np.ndarray:
    arr = _convert(name, a, dtype)
    if arr.ndim == 0:
        return np.broadcast_to(arr, (m,))
    if arr.shape != (m,):
        raise InputError(f"`{name}` must be a scalar or have shape ({m},), got {arr.shape}")
    return arr


def finite_float(name: str, x: float, *, positive: bool = False, at_least: float | None = None,
                 fix: str = "") -> float:
    """``x`` as a float, finite and ``> 0`` if ``positive`` (``>= at_least`` if given).

    Else an InputError naming ``name``, the value and, if given, the ``fix``.
    """
    value = float(x)
    low_ok = (value > 0 if positive else True) and (at_least is None or value >= at_least)
    if not (np.isfinite(value) and low_ok):
        kind = ("positive and finite" if positive else
                f">= {at_least:g} and finite" if at_least is not None else "finite")
        raise InputError(f"`{name}` must be {kind}, got {x!r}" + (f"; {fix}" if fix else ""))
    return value


def _finite_sum(a: np.ndarray) -> bool:
    """True if ``a`` holds no NaN or inf, decided by one summing pass without a temporary.

    NaN and inf propagate into the sum; a False may also be a sum of finite values that
    overflowed (the caller then searches element-wise). Never warns.
    """
    with np.errstate(over="ignore", invalid="ignore"):
        return bool(np.isfinite(np.add.reduce(a, axis=None)))


def nonfinite_contacts(a: np.ndarray) -> np.ndarray:
    """Indices of the contacts (columns of a (3, m) array, elements of an (m,) one) that
    hold NaN or inf; empty when every value is finite. One pass when all are finite."""
    if _finite_sum(a):
        return np.empty(0, dtype=np.intp)
    ok = np.isfinite(a)
    return np.flatnonzero(~ok.all(axis=0) if ok.ndim == 2 else ~ok)


def _shown(cols: np.ndarray) -> str:
    """The first five contact indices, comma-separated."""
    return ", ".join(str(c) for c in cols[:5]) + (", ..." if cols.size > 5 else "")


def require_finite(name: str, a: np.ndarray) -> None:
    """``a`` free of NaN and inf, else an InputError naming ``name`` and the contacts."""
    cols = nonfinite_contacts(a)
    if cols.size:
        raise InputError(
            f"`{name}` holds NaN or inf at contact(s) {_shown(cols)}; every input must be finite"
        )


def require_positive(*, at_least: float | None = None, fix: str = "",
                     **arrays: np.ndarray) -> None:
    """Each array finite and ``> 0`` (``>= at_least`` if given), else an InputError.

    The message names the argument, its first offending value and contacts, and the
    ``fix`` if given. Two reductions per array when every value is valid (NaN makes
    both comparisons false), no arithmetic on the values.
    """
    for name, a in arrays.items():
        if np.size(a) == 0:
            continue
        lo, hi = np.min(a), np.max(a)
        if (lo >= at_least if at_least is not None else lo > 0) and hi < np.inf:
            continue
        ok = np.isfinite(a) & ((a >= at_least) if at_least is not None else (a > 0))
        flat = np.broadcast_to(a, np.shape(ok)).ravel()
        bad = np.flatnonzero(~ok.ravel())
        kind = "positive" if at_least is None else f">= {at_least:g}"
        raise InputError(f"`{name}` must be {kind} and finite, got {float(flat[bad[0]])!r}; "
                         f"check contact(s) {[int(k) for k in bad[:5]]}"
                         + (f"; {fix}" if fix else ""))


def overflow_error(kernel: str, cols: np.ndarray, stages: Iterable[tuple[str, ArrayLike]],
                   fallback: str, dtype: DTypeLike, note: str = "") -> InputError:
    """The error for results that are NaN or inf although every input was finite.

    Parameters
    ----------
    kernel : str
        The kernel's name, as the message's subject.
    cols : ndarray of int
        The offending contacts; ``cols[0]`` is the one diagnosed.
    stages : iterable of (str, array_like)
        The intermediate quantities of contact ``cols[0]`` in the order of evaluation,
        each described with the inputs it is made of (in backticks), and its value(s)
        in the kernel's precision. The message names the first that is not finite:
        the cause, the later ones being its consequences.
    fallback : str
        What to name when every stage is finite (the last sum overflowed).
    dtype : float64 or float32
        The precision, for the range given in the message.
    note : str, optional
        Appended to the message.
    """
    first = next((what for what, value in stages if not np.all(np.isfinite(value))), fallback)
    t = np.dtype(dtype)
    return InputError(
        f"`{kernel}`: contact(s) {_shown(cols)} give NaN or inf from finite inputs; at contact "
        f"{int(cols[0])} {first} is the first quantity beyond the {t.name} range "
        f"(|x| <= {float(np.finfo(t).max):.3g}): these inputs are too large together; check "
        f"their units and magnitudes"
        + (" or compute in float64 (dtype=np.float64)" if t == np.float32 else "") + note)


def outputs(
    out: Sequence[np.ndarray] | None,
    m: int,
    names: tuple[str, str, str],
    history_in: np.ndarray,
    inputs: Sequence[np.ndarray],
    dtype: DTypeLike = np.float64,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Check or allocate a kernel's ``out=(vector, history, flags)`` buffers.

    ``vector`` and ``history`` are ``dtype`` (3, m), ``flags`` bool (m,); ``history`` may
    be the history input itself (in-place update), nothing else may share memory with
    an input or with another output. ``names`` are the result's field names, used in
    the messages (``out.<name>``).
    """
    if out is None:
        return np.empty((3, m), dtype), np.empty((3, m), dtype), np.empty(m, dtype=bool)
    vec_name, hist_name, flag_name = names
    if len(out) != 3:
        raise InputError(f"`out` must be ({vec_name}, {hist_name}, {flag_name})")
    vec, hist, flags = out
    for name, a, shape, want in ((vec_name, vec, (3, m), dtype),
                                 (hist_name, hist, (3, m), dtype),
                                 (flag_name, flags, (m,), np.bool_)):
        if not isinstance(a, np.ndarray) or a.shape != shape or a.dtype != want:
            raise InputError(f"`out.{name}` must be a {np.dtype(want).name} ndarray of shape "
                             f"{shape}")
        if not a.flags.writeable:
            raise InputError(f"`out.{name}` is read-only")
    if (np.may_share_memory(vec, hist) or np.may_share_memory(vec, flags)
            or np.may_share_memory(hist, flags)):
        raise InputError(f"`out.{vec_name}`, `out.{hist_name}` and `out.{flag_name}` must not "
                         f"share memory")
    for x in inputs:
        if np.may_share_memory(vec, x) or np.may_share_memory(flags, x):
            raise InputError(f"`out.{vec_name}` and `out.{flag_name}` must not share memory "
                             f"with an input")
        if (x is not history_in or hist is not history_in) and np.may_share_memory(hist, x):
            raise InputError(f"`out.{hist_name}` may only be the input `{hist_name}` itself")
    return vec, hist, flags
