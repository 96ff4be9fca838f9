"""The checks of the rolling-law conformance tests: evaluate, compare, and name what differs.

Each check compares a user's implementation (through an adapter of
:mod:`epsd3.conformance.adapter`) with :func:`epsd3.epsd3`, or with itself on a related batch,
and raises :class:`ConformanceError` naming the property of ``rolling_friction epsd3`` that
failed, the first contact that breaks it, that contact's inputs and both values.

Tolerance
---------
``TOLERANCE = 1e-12`` of the *scale of the terms* of each contact,
``|M_hist|_1 + (k_r dt + C_r) |w|_1 + M_max`` (N m), not of the result. :func:`epsd3.epsd3`
follows LIGGGHTS' order of operations; an implementation in another language or order
(a dot product summed differently, fused multiply-adds, another ``sqrt``) differs from it by
a few float64 roundings (``eps = 2.2e-16``) of those terms, about 1e-15 of the scale after
the ~30 operations of a contact, and the cancellation in ``w - (w.en) en`` makes that
relative to ``|w|``, not ``|w_t|``. 1e-12 leaves a factor of 1000 for that, while every
departure from the model (a radius in place of R*, a dashpot where there is none, a missing
``dt``) moves the torque by a large fraction of the scale.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from epsd3.conformance.adapter import RollingAdapter
from epsd3.laws.rolling import RollingResult, epsd3, rolling_stiffness
from epsd3.testing.strategies import RollingBatch

__all__ = [
    "TOLERANCE",
    "ConformanceError",
    "Outcome",
    "evaluate",
    "expect_close",
    "reference",
    "term_scale",
    "trial_torque",
]

TOLERANCE = 1e-12


class ConformanceError(AssertionError):
    """A property of the model that the implementation breaks (the message names it)."""


@dataclass(frozen=True)
class Outcome:
    """What an implementation returned for a batch, checked for shape.

    Attributes
    ----------
    torque, m_hist : ndarray, shape (3, m)
        The torque ``M`` and the stored spring torque after the call, in N m.
    capped : ndarray of bool, shape (m,), or None
        The full-mobilisation flags, when the implementation returns them.
    """

    torque: NDArray[np.float64]
    m_hist: NDArray[np.float64]
    capped: NDArray[np.bool_] | None


def evaluate(adapter: RollingAdapter, batch: RollingBatch, **flags: bool) -> Outcome:
    """Call ``adapter`` on ``batch`` with the flags (default: LIGGGHTS' defaults).

    Raises
    ------
    ConformanceError
        When the result is not ``(torque, m_hist[, capped])`` of shapes (3, m), (3, m),
        (m,), or holds NaN or inf where epsd3 does not.
    """
    flags = {"torsion_torque": False, "update_history": True, **flags}
    out = adapter(batch, **flags)
    if len(out) not in (2, 3):
        raise ConformanceError(f"the implementation must return (torque, m_hist) or (torque, "
                               f"m_hist, capped); it returned {len(out)} values")
    torque, hist = (np.asarray(a, dtype=float) for a in out[:2])
    for name, a in (("torque", torque), ("m_hist", hist)):
        if a.shape != (3, batch.m):
            raise ConformanceError(f"the implementation returned {name} of shape {a.shape} for "
                                   f"{batch.m} contacts; it must be (3, m): one column per "
                                   "contact (transpose an (m, 3) result)")
        if not np.isfinite(a).all():
            k = int(np.flatnonzero(~np.isfinite(a).all(axis=0))[0])
            raise ConformanceError(f"the implementation returned a non-finite {name} (epsd3's "
                                   f"is finite)\n{describe(batch, k, flags)}")
    capped = None
    if len(out) == 3:
        capped = np.asarray(out[2]).astype(bool)
        if capped.shape != (batch.m,):
            raise ConformanceError(f"the implementation returned capped of shape "
                                   f"{capped.shape}; it must be ({batch.m},)")
    return Outcome(torque, hist, capped)


def reference(batch: RollingBatch, **flags: bool) -> RollingResult:
    """:func:`epsd3.epsd3` on ``batch`` (LIGGGHTS' defaults for the flags not given)."""
    return epsd3(**batch.arguments(), **{"torsion_torque": False, "update_history": True,
                                         **flags})


def _stiffness(batch: RollingBatch) -> NDArray[np.float64]:
    return np.asarray(rolling_stiffness(batch.k_fac, batch.kn, batch.rmu, batch.r_eff))


def term_scale(batch: RollingBatch) -> NDArray[np.float64]:
    """``|M_hist|_1 + (k_r dt + C_r) |w|_1 + M_max`` per contact in N m (1-norms, which
    bound the 2-norms), plus the smallest normal float so that a zero scale still allows
    the round-off of zero."""
    kr = _stiffness(batch)
    cr = batch.eta_r * 2.0 * np.sqrt(batch.i_r * kr)
    return (np.abs(batch.m_hist).sum(axis=0) + (kr * batch.dt + cr) * np.abs(batch.w).sum(axis=0)
            + np.abs(batch.fn) * batch.r_eff * batch.rmu + np.finfo(float).tiny)


def trial_torque(batch: RollingBatch, *, torsion_torque: bool = False) -> NDArray[np.float64]:
    """The spring torque before the cap, ``M_hist + k_r dt w_t`` (N m, (3, m))."""
    w = batch.w
    if not torsion_torque:
        w = w - batch.en * (w * batch.en).sum(axis=0)
    return batch.m_hist + _stiffness(batch) * batch.dt * w


def describe(batch: RollingBatch, k: int, flags: dict[str, bool]) -> str:
    """The inputs of contact ``k`` of ``batch``, one line each."""
    def fmt(v: NDArray[np.float64] | float) -> str:
        return "(" + ", ".join(f"{x:.17g}" for x in v) + ")" if np.ndim(v) else f"{v:.17g}"

    rows = [f"  {name} = {fmt(getattr(batch, name)[..., k])}"
            for name in ("w", "en", "m_hist", "kn", "fn", "r_eff", "i_r", "rmu", "eta_r",
                         "radius_i", "radius_j")]
    rows.append(f"  k_fac = {batch.k_fac:.17g}, dt = {batch.dt:.17g}, "
                + ", ".join(f"{k_}={v}" for k_, v in flags.items()))
    return f"contact {k} of {batch.m}:\n" + "\n".join(rows)


def expect_close(got: NDArray[np.float64], want: NDArray[np.float64], batch: RollingBatch,
                 *, what: str, prop: str, flags: dict[str, bool],
                 where: NDArray[np.bool_] | None = None,
                 scale: NDArray[np.float64] | None = None) -> None:
    """Raise :class:`ConformanceError` unless ``|got - want| <= TOLERANCE scale`` on every
    contact (of ``where``), per component of (3, m) arrays or per value of (m,) ones.

    Parameters
    ----------
    got, want : ndarray, shape (3, m) or (m,)
        The implementation's values and the expected ones, in N m.
    batch : RollingBatch
        The contacts, for the message.
    what : str
        The quantity compared ("the torque M", "the stored history", ...).
    prop : str
        The property of the model this comparison checks, named first in the message.
    flags : dict
        The flags the implementation was called with.
    where : ndarray of bool, shape (m,), optional
        The contacts the property is about (default all).
    scale : ndarray, shape (m,), optional
        Default :func:`term_scale` of the batch.
    """
    scale = term_scale(batch) if scale is None else scale
    err = np.abs(np.asarray(got, float) - want)
    err = err.max(axis=0) if err.ndim == 2 else err
    bad = err > TOLERANCE * scale
    if where is not None:
        bad &= where
    if not bad.any():
        return
    k = int(np.argmax(np.where(bad, err / scale, -1.0)))
    g, w_ = (np.asarray(a, float)[..., k] for a in (got, want))
    def fmt(v: NDArray[np.float64]) -> str:
        return "(" + ", ".join(f"{x:.6e}" for x in v) + ")" if v.ndim else f"{v:.6e}"

    raise ConformanceError(
        f"{prop}\n{what}: got {fmt(g)}, expected {fmt(w_)} (difference {err[k]:.3e} N m, "
        f"{err[k] / scale[k]:.2e} of the contact's scale {scale[k]:.3e} N m; tolerance "
        f"{TOLERANCE:g}); {int(bad.sum())} of {batch.m} contacts differ, the worst is\n"
        + describe(batch, k, flags))
