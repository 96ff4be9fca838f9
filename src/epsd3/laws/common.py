"""What the kernels share: precision, LIGGGHTS-order dot products, batches and their errors.

The kernels take their arguments through :func:`batch` (the checks of
:mod:`epsd3.validate`, the argument named in backticks), evaluate them in :func:`blocks`
into the buffers of :func:`outputs`, compute 3-vector dot products with :func:`dot`, whose
summation order is LIGGGHTS' for any memory layout, and explain results that overflowed
with :func:`overflow_error`.

The kernels pass the output array of a ufunc positionally (``np.multiply(a, b, out)``): the
``out=`` keyword costs about 0.5 us more per call, which a step of a few contacts pays on
each of its ~150 calls; the results are the same.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, DTypeLike

from epsd3.errors import InputError
from epsd3.validate import per_item, require_finite, rows, shown

__all__ = [
    "Batch",
    "batch",
    "blocks",
    "cap_norm",
    "columns",
    "dot",
    "float_dtype",
    "mobilisation",
    "normal_part",
    "outputs",
    "overflow_error",
    "tangential_part",
]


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
    np.multiply(a[0], b[0], out)
    np.multiply(a[1], b[1], scratch)
    np.add(out, scratch, out)
    np.multiply(a[2], b[2], scratch)
    np.add(out, scratch, out)


def tangential_part(x: np.ndarray, en: np.ndarray, *, keep_normal: bool, out: np.ndarray,
                    a: np.ndarray, scratch: np.ndarray) -> np.ndarray:
    """``x - en (x . en)`` of two (3, n) arrays into ``out`` (LIGGGHTS' torsion removal of the
    rolling rate), or ``x`` itself when ``keep_normal`` (``torsionTorque on``); ``a`` and
    ``scratch`` are (n,) buffers, as for :func:`normal_part`."""
    if keep_normal:
        return x
    normal_part(x, en, out=out, a=a, scratch=scratch)
    np.subtract(x, out, out)
    return out


def mobilisation(v: np.ndarray, fn: np.ndarray, r_eff: np.ndarray, rmu: np.ndarray, *,
                 out: np.ndarray, norm: np.ndarray, one: np.ndarray,
                 largest_neg: np.ndarray | None = None) -> None:
    """``out = min(M_max / |v|, 1)`` with ``M_max = |fn| r_eff rmu``: the scale factor of the
    rolling cap of LIGGGHTS' spring models (epsd, epsd2, epsd3), in their order of operations.

    IEEE division is monotonic, so ``out < 1`` exactly where ``|v| > M_max`` (strict): the
    factor doubles as the full-mobilisation test; ``fmin`` maps 0/0 (``v = 0``, ``M_max =
    0``) to 1. ``largest_neg`` (the dtype's most negative number), given when some ``rmu`` is
    negative, keeps a zero ``v`` from being scaled by ``-inf``. ``v`` is (3, n), the others
    (n,); ``out`` and ``norm`` are (n,) buffers and ``norm`` holds ``|v|`` afterwards.
    """
    dot(v, v, out=norm, scratch=out)
    np.sqrt(norm, norm)
    np.abs(fn, out)
    np.multiply(out, r_eff, out)
    np.multiply(out, rmu, out)
    np.divide(out, norm, out)
    np.fmin(out, one, out)
    if largest_neg is not None:
        np.fmax(out, largest_neg, out)


def cap_norm(v: np.ndarray, limit: np.ndarray, *, norm: np.ndarray, ratio: np.ndarray) -> None:
    """Scale the columns of ``v`` (3, n) in place to ``|v| <= |limit|`` (``limit`` (n,)).

    The factor is ``min(|limit| / |v|, 1)`` (1 for a zero column); ``norm`` and ``ratio`` are
    (n,) scratch buffers. The capped length is ``|limit|`` to about two roundings. Used by the
    capped-damping options of the tangential and rolling kernels.
    """
    dot(v, v, out=norm, scratch=ratio)
    np.sqrt(norm, norm)
    np.abs(limit, ratio)
    np.divide(ratio, norm, ratio)
    np.fmin(ratio, 1.0, ratio)  # fmin also maps 0/0 (v = 0, limit = 0) to 1
    np.multiply(v, ratio, v)


def normal_part(x: np.ndarray, en: np.ndarray, *, out: np.ndarray, a: np.ndarray,
                scratch: np.ndarray) -> None:
    """``out = en (x . en)`` of two (3, n) arrays, the part of ``x`` along the unit normal.

    LIGGGHTS removes it as ``x - en (x . en)`` (``wr_n``, ``r_torque_n`` of the rolling
    models): the caller subtracts ``out`` from ``x``. ``a`` and ``scratch`` are (n,) buffers
    (``a`` holds the dot product afterwards); ``out`` must not share memory with ``x``.
    """
    dot(x, en, out=a, scratch=scratch)
    np.multiply(en, a, out)


class Batch(NamedTuple):
    """A kernel's array arguments after the shape checks, in the kernel's precision.

    Attributes
    ----------
    vectors : dict of str to ndarray, shape (3, m)
        The vector arguments by name, in the order of the signature.
    scalars : dict of str to ndarray, shape (m,)
        The per-contact arguments by name (a scalar broadcast to m), in that order.
    m : int
        The number of contacts.
    """

    vectors: dict[str, np.ndarray]
    scalars: dict[str, np.ndarray]
    m: int

    def arrays(self) -> tuple[np.ndarray, ...]:
        """Every argument array, vectors first."""
        return (*self.vectors.values(), *self.scalars.values())

    def require_finite(self) -> None:
        """Refuse NaN and inf in any argument, naming the first that holds one."""
        for name, a in (*self.vectors.items(), *self.scalars.items()):
            require_finite(name, a)


def batch(vectors: Sequence[tuple[str, ArrayLike]], scalars: Sequence[tuple[str, ArrayLike]],
          dtype: DTypeLike = np.float64) -> Batch:
    """Convert and shape-check a kernel's ``(name, value)`` arguments.

    Every vector must have shape (3, m), m being the first one's number of columns; every
    scalar must be a scalar or of shape (m,). The messages name the argument.
    """
    vecs = {name: rows(name, a, dtype) for name, a in vectors}
    (first, ref), *others = vecs.items()
    m = ref.shape[1]
    for name, a in others:
        if a.shape[1] != m:
            raise InputError(f"`{name}` has {a.shape[1]} contacts but `{first}` has {m}")
    return Batch(vecs, {name: per_item(name, a, m, dtype) for name, a in scalars}, m)


def blocks(m: int, size: int) -> Iterator[tuple[slice, int]]:
    """The contacts ``0..m-1`` in consecutive blocks of at most ``size``: (columns, count).

    The vector kernels evaluate one block at a time into temporaries of ``size`` that stay
    in the L2 cache.
    """
    for lo in range(0, m, size):
        hi = min(lo + size, m)
        yield slice(lo, hi), hi - lo


def columns(cols: slice, m: int, *arrays: np.ndarray) -> tuple[np.ndarray, ...]:
    """The columns ``cols`` (of the last axis) of each of ``arrays``, whose last axis is
    ``m`` long; the arrays themselves when ``cols`` spans all of it (a single block needs no
    views, which cost about 0.4 us each)."""
    if cols.start == 0 and cols.stop == m:
        return arrays
    return tuple(a[..., cols] for a in arrays)


def overflow_error(kernel: str, cols: np.ndarray, stages: Iterable[tuple[str, ArrayLike]],
                   fallback: str, dtype: DTypeLike, in_place: str = "") -> InputError:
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
    in_place : str, optional
        The name of the history argument that was updated in place (and so already holds
        the results), if any; the message says so.
    """
    first = next((what for what, value in stages if not np.all(np.isfinite(value))), fallback)
    t = np.dtype(dtype)
    return InputError(
        f"`{kernel}`: contact(s) {shown(cols)} give NaN or inf from finite inputs; at contact "
        f"{int(cols[0])} {first} is the first quantity beyond the {t.name} range "
        f"(|x| <= {float(np.finfo(t).max):.3g}): these inputs are too large together; check "
        f"their units and magnitudes"
        + (" or compute in float64 (dtype=np.float64)" if t == np.float32 else "")
        + (f"; `{in_place}` was updated in place and holds these results" if in_place else ""))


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
