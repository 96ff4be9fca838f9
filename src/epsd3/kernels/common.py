"""Array helpers shared by the kernels: argument checks and LIGGGHTS-order dot products.

Kernels validate at their public boundary with these (the argument named in backticks)
and compute 3-vector dot products with :func:`dot`, whose summation order is LIGGGHTS'
for any memory layout.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from epsd3.errors import InputError

__all__ = ["dot", "finite_float", "per_contact", "require_finite", "rows"]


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


def rows(name: str, a: ArrayLike) -> np.ndarray:
    arr = np.asarray(a, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[0] != 3:
        hint = " (transpose an (m, 3) array with .T)" if arr.ndim == 2 and arr.shape[1] == 3 else ""
        raise InputError(f"`{name}` must have shape (3, m), got {arr.shape}{hint}")
    return arr


def per_contact(name: str, a: ArrayLike, m: int) -> np.ndarray:
    arr = np.asarray(a, dtype=np.float64)
    if arr.ndim == 0:
        return np.broadcast_to(arr, (m,))
    if arr.shape != (m,):
        raise InputError(f"`{name}` must be a scalar or have shape ({m},), got {arr.shape}")
    return arr


def finite_float(name: str, x: float) -> float:
    value = float(x)
    if not np.isfinite(value):
        raise InputError(f"`{name}` must be finite, got {x!r}")
    return value


def require_finite(name: str, a: np.ndarray) -> None:
    # One summing pass without a temporary: NaN and inf propagate into the sum. Only
    # a non-finite sum (or one that overflowed) pays for the element-wise search.
    if np.isfinite(np.add.reduce(a, axis=None)):
        return
    ok = np.isfinite(a)
    if not ok.all():
        cols = np.flatnonzero(~ok.all(axis=0) if ok.ndim == 2 else ~ok)
        shown = ", ".join(str(c) for c in cols[:5]) + (", ..." if cols.size > 5 else "")
        raise InputError(
            f"`{name}` holds NaN or inf at contact(s) {shown}; every input must be finite"
        )
