"""Argument checks at the public boundaries: one set for the kernels and the particle state.

A foundation beside :mod:`epsd3.errors` (it imports only NumPy and that module), below every
layer: the contact laws check the arrays of a batch of contacts with it, and
:class:`epsd3.dem.particles.Particles` its per-particle state. Each check raises an
:class:`~epsd3.errors.InputError` that names the argument in backticks and, for a bad
value, the first offending elements; :data:`CONTACTS` and :data:`PARTICLES` say how a
message names them (``contact(s) 3, 5`` or ``particle index 3``), so each caller keeps its
own wording.

The checks never warn: a finite 1e308 is not an error, and the sums they take to find NaN
and inf in one pass may overflow silently.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, DTypeLike

from epsd3.errors import InputError

__all__ = ["CONTACTS", "PARTICLES", "Items", "as_floats", "finite_float", "integers",
           "nonfinite", "per_item", "require_finite", "require_positive", "rows", "shown"]


class Items(NamedTuple):
    """How the messages of one caller name the elements that fail a check.

    Attributes
    ----------
    at : callable
        The first offending elements from their indices (an int array): the place named
        after "at" in the NaN/inf and integer messages.
    out_of_bounds : str
        The message of a value below its bound, a :meth:`str.format` template of
        ``name`` (the argument), ``kind`` (``positive`` or ``>= 0``), ``value`` (the first
        offending value), ``at`` (as above) and ``listed`` (the first five indices as a
        list).
    """

    at: Callable[[np.ndarray], str]
    out_of_bounds: str


def shown(idx: np.ndarray) -> str:
    """The first five indices of ``idx``, comma-separated, with ``, ...`` if there are more."""
    return ", ".join(str(c) for c in idx[:5]) + (", ..." if idx.size > 5 else "")


def _particle_indices(idx: np.ndarray) -> str:
    """``"particle index 3"`` or ``"particle indices 3, 5, 8, 9, 10, ..."``."""
    if idx.size == 1:
        return f"particle index {idx[0]}"
    return f"particle indices {shown(idx)}"


#: Messages of the contact laws: the columns of a batch of contacts.
CONTACTS = Items(
    at=lambda idx: f"contact(s) {shown(idx)}",
    out_of_bounds="`{name}` must be {kind} and finite, got {value!r}; check contact(s) {listed}",
)

#: Messages of the particle state: the particles by index.
PARTICLES = Items(
    at=_particle_indices,
    out_of_bounds="`{name}` must be {kind} and finite; got {value!r} at {at}",
)


def _finite_sum(a: np.ndarray) -> bool:
    """True if ``a`` holds no NaN or inf, decided by one summing pass without a temporary.

    NaN and inf propagate into the sum; a False may also be a sum of finite values that
    overflowed (the caller then searches element-wise). Never warns.
    """
    with np.errstate(over="ignore", invalid="ignore"):
        return bool(np.isfinite(np.add.reduce(a, axis=None)))


def as_floats(name: str, a: ArrayLike, dtype: DTypeLike = np.float64, *,
              copy: bool = False) -> np.ndarray:
    """``a`` as an array of ``dtype`` (float64 or float32).

    Parameters
    ----------
    name : str
        The argument's name, for the messages.
    a : array_like
        The values.
    dtype : {float64, float32}, default float64
        The precision.
    copy : bool, default False
        Always copy, into C order (a state that will be changed in place must not alias
        the caller's array); else ``a`` itself when it already is such an array.

    Raises
    ------
    InputError
        If ``a`` is not numeric, or in float32 if it holds finite values beyond the
        float32 range.
    """
    try:
        if np.dtype(dtype) != np.float32:
            return np.array(a, dtype, order="C") if copy else np.asarray(a, dtype)
        with np.errstate(over="ignore"):
            arr = np.array(a, np.float32, order="C") if copy else np.asarray(a, np.float32)
    except (TypeError, ValueError):
        raise InputError(f"`{name}` must be numeric, got {a!r:.60}") from None
    if arr is not a and not _finite_sum(arr):
        big = np.isinf(arr) & np.isfinite(np.asarray(a, dtype=np.float64))
        if big.any():
            raise InputError(f"`{name}` holds finite values beyond the float32 range "
                             f"(|x| > 3.4e38); compute in float64 (dtype=np.float64)")
    return arr


def rows(name: str, a: ArrayLike, dtype: DTypeLike = np.float64, *, n: int | None = None,
         count: str = "m", copy: bool = False) -> np.ndarray:
    """``a`` as vectors stored as component rows, shape ``(3, n)``.

    Parameters
    ----------
    name, a, dtype, copy
        As for :func:`as_floats`.
    n : int, optional
        The number of columns required; any if None.
    count : str, default "m"
        The letter the message uses for an unspecified count (``m`` contacts, ``n``
        particles).

    Raises
    ------
    InputError
        As :func:`as_floats`, or naming the shape wanted, the shape given and, for an
        ``(n, 3)`` array, the transpose as the fix.
    """
    arr = as_floats(name, a, dtype, copy=copy)
    if arr.ndim != 2 or arr.shape[0] != 3 or (n is not None and arr.shape[1] != n):
        want = f"(3, {count})" if n is None else f"(3, {n})"
        hint = (f" (transpose an ({count}, 3) array with .T)"
                if arr.ndim == 2 and arr.shape[0] != 3 and arr.shape[1] == 3 else "")
        raise InputError(f"`{name}` must have shape {want}, got {arr.shape}{hint}")
    return arr


def _require_length(name: str, arr: np.ndarray, m: int) -> None:
    if arr.shape != (m,):
        raise InputError(f"`{name}` must be a scalar or have shape ({m},), got {arr.shape}")


def per_item(name: str, a: ArrayLike, m: int, dtype: DTypeLike = np.float64, *,
             copy: bool = False) -> np.ndarray:
    """``a`` as one value per item, shape ``(m,)``; a scalar stands for all ``m``.

    A scalar becomes a read-only broadcast view, or with ``copy`` a new array; else
    as for :func:`as_floats`.

    Raises
    ------
    InputError
        As :func:`as_floats`, or if ``a`` is neither a scalar nor of shape ``(m,)``.
    """
    arr = as_floats(name, a, dtype, copy=copy)
    if arr.ndim == 0:
        return np.full(m, arr) if copy else np.broadcast_to(arr, (m,))
    _require_length(name, arr, m)
    return arr


def integers(name: str, a: ArrayLike, n: int, *, items: Items = CONTACTS) -> np.ndarray:
    """``a`` as int64 values, one per item (shape ``(n,)``; a scalar stands for all).

    Integer arrays are taken as they are; anything else must hold integral floats below
    2**62 in magnitude.

    Raises
    ------
    InputError
        If the shape is wrong or a value is not an integer (naming it and where it is).
    """
    raw = np.asarray(a)
    if raw.dtype.kind in "iu":  # already integers: no detour through float64
        if raw.ndim == 0:
            return np.full(n, int(raw), dtype=np.int64)
        _require_length(name, raw, n)
        return raw.astype(np.int64)
    arr = per_item(name, a, n, copy=True)
    bad = np.flatnonzero(~(np.isfinite(arr) & (arr == np.round(arr)) & (np.abs(arr) < 2.0**62)))
    if bad.size:
        raise InputError(f"`{name}` must hold integers; got {float(arr[bad[0]])!r} at "
                         f"{items.at(bad)}")
    return arr.astype(np.int64)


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


def nonfinite(a: np.ndarray) -> np.ndarray:
    """Indices of the items (columns of a (3, m) array, elements of an (m,) one) that hold
    NaN or inf; empty when every value is finite. One pass when all are finite."""
    if _finite_sum(a):
        return np.empty(0, dtype=np.intp)
    ok = np.isfinite(a)
    return np.flatnonzero(~ok.all(axis=0) if ok.ndim == 2 else ~ok)


def require_finite(name: str, a: np.ndarray, *, items: Items = CONTACTS,
                   why: str = "every input must be finite") -> None:
    """``a`` free of NaN and inf, else an InputError naming ``name``, the items and ``why``."""
    idx = nonfinite(a)
    if idx.size:
        raise InputError(f"`{name}` holds NaN or inf at {items.at(idx)}; {why}")


def require_positive(*, at_least: float | None = None, fix: str = "", items: Items = CONTACTS,
                     **arrays: np.ndarray) -> None:
    """Each array finite and ``> 0`` (``>= at_least`` if given), else an InputError.

    The message (``items.out_of_bounds``) names the argument, its first offending value
    and items, and the ``fix`` if given. Two reductions per array when every value is
    valid (NaN makes both comparisons false), no arithmetic on the values.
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
        raise InputError(items.out_of_bounds.format(
            name=name, kind=kind, value=float(flat[bad[0]]), at=items.at(bad),
            listed=[int(k) for k in bad[:5]]) + (f"; {fix}" if fix else ""))
