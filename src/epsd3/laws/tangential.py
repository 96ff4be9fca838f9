"""The ``tangential history`` force of many contacts in one call.

The incremental Coulomb spring-dashpot (Cundall-Strack) tangential model exactly
as LIGGGHTS-PUBLIC 3.8.0 evaluates it (``src/tangential_model_history.h``,
``surfacesIntersect``; spec section 4). Vectors are stored as component rows,
shape ``(3, m)``, one column per contact, as in :mod:`epsd3.laws.rolling`.

Conventions
-----------
``en`` is the unit contact normal pointing from particle *j* to particle *i*
(from the wall to the particle for wall contacts) and ``vtr`` the tangential
velocity of *i*'s contact point relative to *j*'s. The kernel returns the
tangential force ``Ft`` on particle *i*; LIGGGHTS applies ``-Ft`` to *j* and the
torques ``-cri (en x Ft)`` to *i* and ``-crj (en x Ft)`` to *j* (the caller's job).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, DTypeLike, NDArray

from epsd3.errors import InputError
from epsd3.laws.base import (
    Contacts,
    MaterialSource,
    Options,
    PerPair,
    Requirement,
    Tables,
    TangentialLaw,
)
from epsd3.laws.common import (
    Batch,
    batch,
    blocks,
    cap_norm,
    columns,
    dot,
    float_dtype,
    outputs,
    overflow_error,
)
from epsd3.validate import finite_float, nonfinite, require_positive

if TYPE_CHECKING:  # only the type of the normal result the law reads
    from epsd3.laws.normal import NormalResult

__all__ = ["History", "TangentialResult", "history"]

#: Contacts per block: the ~25 passes over a block's temporaries stay in the L2 cache
#: (the same trade-off as :data:`epsd3.laws.rolling.BLOCK`).
BLOCK = 16384

#: Up to this fraction of sliding contacts in a block, they are gathered and
#: fixed up (~50 ns per sliding contact); above it both branches are evaluated
#: for every contact and selected bitwise (~8 ns per contact). Same bits either way.
GATHER_FRACTION = 1 / 16


class TangentialResult(NamedTuple):
    """What :func:`history` returns.

    Attributes
    ----------
    ft : ndarray, shape (3, m)
        Tangential force on particle *i* in N (``-ft`` acts on *j*). Includes the
        tangential dashpot while the contact sticks.
    shear : ndarray, shape (3, m)
        Shear history after this call in m (LIGGGHTS ``shearx..z``). Equal to the
        input history when ``update_history`` is false.
    sliding : ndarray of bool, shape (m,)
        True where the Coulomb limit is exceeded, ``kt |s| > mu |Fn|`` (strict).
    """

    ft: NDArray[np.float64]
    shear: NDArray[np.float64]
    sliding: NDArray[np.bool_]


def history(
    shear: ArrayLike,
    vtr: ArrayLike,
    en: ArrayLike,
    kt: ArrayLike,
    gammat: ArrayLike,
    fn: ArrayLike,
    mu: ArrayLike,
    *,
    dt: float,
    update_history: bool = True,
    out: TangentialResult | tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
    check_finite: bool = True,
    dtype: DTypeLike = np.float64,
    cap_damping: bool = False,
) -> TangentialResult:
    r"""Tangential force, new shear history and sliding state of m contacts.

    Parameters
    ----------
    shear : array_like, shape (3, m)
        Stored shear displacement ``s`` in m (zero for a new contact).
    vtr : array_like, shape (3, m)
        Tangential relative velocity at the contact point in m/s (spec 2.3),
        evaluated by LIGGGHTS at the half step.
    en : array_like, shape (3, m)
        Unit contact normal (from *j* to *i*, or from the wall to the particle).
    kt : array_like, shape (m,) or scalar
        Tangential stiffness in N/m from the normal model (``NormalResult.kt``), ``>= 0``.
    gammat : array_like, shape (m,) or scalar
        Tangential damping coefficient in kg/s (``NormalResult.gammat``).
    fn : array_like, shape (m,) or scalar
        Signed normal force in N, including normal damping (positive repulsive).
    mu : array_like, shape (m,) or scalar
        Coefficient of friction of the type pair (``coefficientFriction``).
    dt : float
        Time step in s.
    update_history : bool, default True
        False reproduces a LIGGGHTS run setup or ``compute pair/gran/local``:
        the stored shear is used as it is, **without** this call's increment
        ``vtr dt`` (unlike the rolling model, spec 10 item 9), and returned
        unchanged.
    out : TangentialResult or tuple of three arrays, optional
        Preallocated ``(ft, shear, sliding)`` of shapes ``(3, m)``, ``(3, m)``,
        ``(m,)`` and dtypes float64, float64, bool. ``out.shear`` may be the
        input ``shear`` itself (in-place history update); no other output may
        share memory with an input. Results are bit-identical to those of a
        call without ``out``.
    check_finite : bool, default True
        Refuse non-finite inputs and a negative ``kt``, naming the argument and the
        first contacts, and results that overflow to NaN or inf from finite inputs.
        Costs one pass over each input and over each result (two over ``kt``); a
        stepper that validated its state may pass False (the results are then not
        checked either).
    dtype : {float64, float32}, default float64
        The precision of the arithmetic, the results and ``out`` (float32 is not
        LIGGGHTS; see :func:`epsd3.laws.rolling.epsd3`).
    cap_damping : bool, default False
        epsd3's ``capped_tangential_damping``: scale the returned force (spring plus
        dashpot) down to ``|Ft| <= |mu Fn|``. False is LIGGGHTS (the damped force of a
        sticking contact is not capped). The stored shear is the same either way.

    Returns
    -------
    TangentialResult
        ``(ft, shear, sliding)``.

    Raises
    ------
    InputError
        If an argument has the wrong shape; if ``dt`` is not positive and finite
        (always checked); with ``check_finite``: if an argument holds NaN or inf, if
        ``kt`` is negative (zero is valid: Hertz ``kt`` is 0 at zero overlap), or if
        finite inputs overflow the force or the stored shear (for example
        ``kt s`` or ``mu |Fn| / kt`` beyond 1.8e308): the message names the contact,
        the quantity that overflowed and the inputs it is made of. A history updated
        in place (``out.shear`` is ``shear``) already holds the results then.

    Notes
    -----
    For each contact, in the order of LIGGGHTS ``surfacesIntersect``:

    .. math::

        s &\leftarrow s + v_{tr}\,\Delta t, \quad
        s \leftarrow s - (s \cdot e_n)\, e_n \quad (\text{only if update\_history})\\
        F_t &= -k_t\, s, \quad F_{t,shear} = k_t |s|, \quad F_{t,max} = \mu |F_n|

    The projection removes the normal part only: the length of ``s`` is not
    restored and ``s`` is not rotated with the contact frame.
    If :math:`F_{t,shear} > F_{t,max}` (sliding) and :math:`|s| \ne 0`:
    :math:`F_t \leftarrow F_t\, F_{t,max}/F_{t,shear}` and, if the history is
    updated, :math:`s \leftarrow -F_t/k_t` (so :math:`|s| = \mu|F_n|/k_t`); no
    dashpot acts. If :math:`|s| = 0` while sliding (possible only with
    :math:`\mu < 0`), :math:`F_t = 0` and ``s`` is kept.
    Otherwise (sticking) :math:`F_t \leftarrow F_t - \gamma_t v_{tr}`; the damped
    total is not re-capped, so :math:`|F_t|` may exceed :math:`\mu|F_n|`.
    ``|s|`` is ``sqrt(s.s)``: for :math:`|s| < 10^{-154}` the squares underflow
    as in LIGGGHTS (``|s|`` may even be 0 for a non-zero ``s``).

    Consequences at the edges, all as in LIGGGHTS: ``kt = 0`` (with ``mu >= 0``)
    never slides, ``Ft = -gammat vtr``; ``mu = 0`` or ``Fn = 0`` makes every
    contact with ``s != 0`` slide with ``Ft = 0`` and, when updated, resets the
    history to 0; a tensile ``Fn`` limits the force by ``mu |Fn|`` like a
    compressive one; the Coulomb test is strict, so ``kt |s| = mu |Fn|`` sticks
    (and gets the dashpot).

    A negative ``mu`` (LIGGGHTS accepts it) makes :math:`F_{t,max} < 0`, so
    every contact slides with a force reversed against the spring, of size
    :math:`|\mu F_n|`. Two deviations from LIGGGHTS, both only where LIGGGHTS
    returns NaN or inf and both only possible with ``mu < 0``:

    - :math:`F_{t,shear} = 0` while :math:`|s| \ne 0` (``kt = 0``, or
      ``kt |s|`` underflowing): LIGGGHTS scales by ``-inf`` and divides by
      ``kt = 0`` (NaN force and history); epsd3 returns ``Ft = 0`` and keeps
      ``s``, as for :math:`|s| = 0`.
    - :math:`F_{t,max}/F_{t,shear}` overflowing (a subnormal
      :math:`F_{t,shear}`): LIGGGHTS gets ``inf`` (or NaN) in force and history;
      epsd3 evaluates :math:`(-k_t s / F_{t,shear})\, F_{t,max}` instead, a
      force of size :math:`|\mu F_n|`, and stores :math:`-F_t/k_t`.

    Values beyond the float range (for example ``kt s`` or ``mu |Fn| / kt``
    above 1.8e308) overflow as in LIGGGHTS, without a NumPy warning, and are refused
    with ``check_finite``.
    """
    dtype = float_dtype(dtype)
    args = batch((("shear", shear), ("vtr", vtr), ("en", en)),
                 (("kt", kt), ("gammat", gammat), ("fn", fn), ("mu", mu)), dtype)
    dt = finite_float("dt", dt, positive=True)
    if check_finite:
        args.require_finite()
        require_positive(at_least=0.0, kt=args.scalars["kt"],
                         fix="pass the normal model's stiffness (NormalResult.kt), which is "
                             "never negative")
    shear_in = args.vectors["shear"]
    res = TangentialResult(*outputs(out, args.m, TangentialResult._fields, shear_in,
                                    args.arrays(), dtype))
    _evaluate(args, res, dt=dt, update_history=update_history, cap_damping=cap_damping,
              negative_mu=bool(np.min(args.scalars["mu"], initial=0.0) < 0.0))
    if args.m and check_finite:
        # a sliding contact may store a shear mu |Fn| / kt beyond the range beside a
        # finite force: both results are checked
        bad = nonfinite(res.ft)
        if update_history:
            bad = np.union1d(bad, nonfinite(res.shear))
        if bad.size:
            raise _overflow_error(bad, args, np.array(dt, dtype), update_history,
                                  update_history and res.shear is shear_in)
    return res


def _evaluate(args: Batch, res: TangentialResult, *, dt: float, update_history: bool,
              cap_damping: bool, negative_mu: bool) -> None:
    """The model of :func:`history` on arguments already checked, into ``res``: the one
    evaluation behind the public function (after its checks) and the stepper's trusted call
    (:meth:`History.force`, whose inputs the stepper built), so both give the same bits.

    ``negative_mu`` is True when some ``mu`` of ``args`` is negative.
    """
    if args.m:
        with np.errstate(all="ignore"):
            _run_blocks(args, np.array(dt, res.ft.dtype), update_history, res, cap_damping,
                        negative_mu)


def _overflow_error(cols: np.ndarray, args: Batch, dt: np.ndarray, update_history: bool,
                    in_place: bool) -> InputError:
    """The error for contacts ``cols`` whose force or shear overflowed from finite inputs.

    Re-evaluates the quantities of the Notes of :func:`history` for the first of them,
    in the kernel's precision, to name the first that is not finite.
    """
    k = int(cols[0])
    sk, vk, ek = (a[:, k] for a in args.vectors.values())
    kt, gammat, fn, mu = (a[k] for a in args.scalars.values())
    with np.errstate(all="ignore"):
        stages = []
        if update_history:
            sk = sk + vk * dt
            stages.append(("the shear increment vtr dt (`vtr`, `dt`)", vk * dt))
            stages.append(("the shear s = shear + vtr dt (`shear` and the increment)", sk))
            sk = sk - ek * ((sk[0] * ek[0] + sk[1] * ek[1]) + sk[2] * ek[2])
            stages.append(("the projected shear s - (s.en) en (`en` and s)", sk))
        stages += [("the spring force kt s (`kt` and the shear)", kt * sk),
                   ("the dashpot force gammat vtr (`gammat`, `vtr`)", gammat * vk),
                   ("the Coulomb limit mu |fn| (`mu`, `fn`)", mu * abs(fn))]
    return overflow_error("history", cols, stages,
                          "the force -kt s - gammat vtr or the sliding shear mu |fn| / kt "
                          "(`kt`, `gammat`, `mu`, `fn`)", vk.dtype, "shear" if in_place else "")


def _run_blocks(args: Batch, dt: np.ndarray, update_history: bool,
                res: TangentialResult, cap_damping: bool, negative_mu: bool) -> None:
    """Evaluate the model block by block into preallocated temporaries; with
    ``cap_damping`` each block's force is then scaled to ``|Ft| <= |mu Fn|``;
    ``negative_mu`` (some ``mu < 0``) sets apart the contacts whose ratio is infinite."""
    shear, vtr, en = args.vectors.values()
    p = args.scalars
    b = min(BLOCK, args.m)
    t = shear.dtype
    vec = np.empty((3, b), t)
    a_buf, c_buf, r_buf, nkt_buf = np.empty(b, t), np.empty(b, t), np.empty(b, t), np.empty(b, t)
    special_buf, scaled_buf = np.empty(b, dtype=bool), np.empty(b, dtype=bool)
    sel_buf = np.empty(b, dtype=np.int64 if t == np.float64 else np.int32)  # bits of a float
    in_place = res.shear is shear

    for cols, n in blocks(args.m, b):
        shear_b, vtr_b, en_b, kt, gammat, fn, mu, ft, hist, sliding = columns(
            cols, args.m, shear, vtr, en, p["kt"], p["gammat"], p["fn"], p["mu"], res.ft,
            res.shear, res.sliding)
        a, c, r, nkt, tmp, special_b, scaled_b, sel = columns(
            slice(0, n), b, a_buf, c_buf, r_buf, nkt_buf, vec, special_buf, scaled_buf, sel_buf)

        # 1. increment and projection onto the tangent plane, written into the output
        if update_history:
            s = hist
            np.multiply(vtr_b, dt, tmp)
            np.add(shear_b, tmp, s)
            dot(s, en_b, out=a, scratch=c)  # rsht = s . en
            np.multiply(en_b, a, tmp)
            np.subtract(s, tmp, s)
        else:
            s = shear_b
            if not in_place:
                hist[...] = shear_b
        # 2. elastic trial force -(kt s) = (-kt) s exactly; Ft_shear = kt |s|; Ft_max = mu |Fn|
        np.negative(kt, nkt)
        np.multiply(s, nkt, ft)
        dot(s, s, out=a, scratch=c)
        np.sqrt(a, a)
        np.multiply(kt, a, a)
        np.abs(fn, c)
        np.multiply(mu, c, c)
        np.greater(a, c, sliding)  # strict, as LIGGGHTS
        # 3. the dashpot gammat vtr, added below where the contact sticks
        np.multiply(vtr_b, gammat, tmp)
        if not np.count_nonzero(sliding):  # one C call (ndarray.any: ~2 us of wrappers)
            np.subtract(ft, tmp, ft)
            if cap_damping:  # Ft_max is in c
                cap_norm(ft, c, norm=a, ratio=r)
            continue  # the history is s
        # 4. sliding: Ft = (-kt s) Ft_max/Ft_shear, no dashpot, and when updated the
        # history -Ft/kt = Ft/(-kt) (exactly). With mu < 0 the ratio may be
        # infinite (LIGGGHTS: NaN or inf); those contacts are set apart.
        scaled = sliding
        special = None
        if negative_mu:
            np.divide(c, a, r)
            np.isfinite(r, special_b)
            np.logical_not(special_b, special_b)
            np.logical_and(special_b, sliding, special_b)
            if special_b.any():
                special = special_b
                np.logical_xor(sliding, special, scaled_b)
                scaled = scaled_b
        # Two ways with identical arithmetic: gather the few sliding contacts, or
        # evaluate both branches for every contact and select.
        if np.count_nonzero(scaled) <= GATHER_FRACTION * n:
            np.subtract(ft, tmp, ft)
            idx = np.flatnonzero(scaled)
            ratio = c[idx]
            np.divide(ratio, a[idx], ratio)
            nkt_s = nkt[idx]
            f_s = s[:, idx]
            np.multiply(f_s, nkt_s, f_s)
            np.multiply(f_s, ratio, f_s)
            ft[:, idx] = f_s
            if update_history:
                np.divide(f_s, nkt_s, f_s)
                hist[:, idx] = f_s
        else:
            if not negative_mu:  # else done above
                np.divide(c, a, r)  # the ratio, meaningless where sticking
            np.subtract(ft, tmp, tmp)  # sticking value
            np.multiply(ft, r, ft)  # sliding value
            _select(sliding, ft, tmp, out=ft, mask=sel)
            if update_history:
                np.divide(ft, nkt, tmp)
                _select(scaled, tmp, hist, out=hist, mask=sel)
        if special is not None:
            _infinite_ratio(special, s, nkt, a, c, ft, hist if update_history else None)
        if cap_damping:
            cap_norm(ft, c, norm=a, ratio=r)


def _infinite_ratio(
    special: np.ndarray,
    s: np.ndarray,
    nkt: np.ndarray,
    ft_shear: np.ndarray,
    ft_max: np.ndarray,
    ft: np.ndarray,
    hist: np.ndarray | None,
) -> None:
    """Sliding contacts whose ratio ``Ft_max/Ft_shear`` is infinite (only mu < 0).

    ``Ft_shear = 0`` (``|s| = 0``, or ``kt = 0``, or ``kt |s|`` underflowing):
    ``Ft = 0`` and the history keeps ``s`` (already in ``hist``). Otherwise
    (subnormal ``Ft_shear``): ``Ft = ((-kt s)/Ft_shear) Ft_max``, of size
    ``|mu Fn|``, and the history ``-Ft/kt``.
    """
    idx = np.flatnonzero(special)
    den = ft_shear[idx]
    f_s = s[:, idx] * nkt[idx]
    np.divide(f_s, den, f_s)
    np.multiply(f_s, ft_max[idx], f_s)
    f_s[:, den == 0.0] = 0.0
    ft[:, idx] = f_s
    if hist is not None:
        live = den != 0.0
        hist[:, idx[live]] = f_s[:, live] / nkt[idx[live]]


def _select(
    cond: np.ndarray, a: np.ndarray, b: np.ndarray, *, out: np.ndarray, mask: np.ndarray
) -> None:
    """``out = where(cond, a, b)`` per column, copying bits; ``a`` is overwritten.

    Branch-free, as ``b ^ ((a ^ b) & m)`` on the integer bit patterns (``mask``'s
    dtype, of the floats' size) with ``m``
    all ones where ``cond``: ``np.where`` and masked ufuncs branch per element
    and cost up to 9 ns per contact for a random pattern, this ~3 ns always.
    ``out`` may be ``a`` or ``b``.
    """
    np.copyto(mask, cond)
    np.negative(mask, mask)  # 0 or -1 (all bits set)
    ai, bi = a.view(mask.dtype), b.view(mask.dtype)
    np.bitwise_xor(ai, bi, ai)
    np.bitwise_and(ai, mask, ai)
    np.bitwise_xor(ai, bi, out=out.view(mask.dtype))


class History(TangentialLaw):
    """``tangential history`` as a sub-model: :func:`history` with its shear history."""

    keyword: ClassVar[str] = "history"
    requires: ClassVar[tuple[Requirement, ...]] = (
        Requirement("coefficientFriction", "peratomtypepair", "tangential_model history"),
    )
    table_names: ClassVar[tuple[str, ...]] = ("mu",)
    history_width: ClassVar[int] = 3  # the shear displacement s (3 doubles)
    honours: ClassVar[frozenset[str]] = frozenset({"capped_tangential_damping"})
    frame_history: ClassVar[bool] = True  # s is a vector in the global frame

    @classmethod
    def tables(cls, source: MaterialSource) -> dict[str, NDArray[np.float64] | float]:
        """The friction coefficient of each type pair."""
        return {"mu": source.pair_table("coefficientFriction")}

    def force(self, c: Contacts, normal: NormalResult, per_pair: PerPair, tables: Tables,
              hist: NDArray[np.float64], *, dt: float, update_history: bool,
              dtype: DTypeLike, options: Options | None = None
              ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """:func:`history` of the contacts ``c``, its new shear written into ``hist``."""
        cap = options is not None and options.capped_tangential_damping
        # the stepper built these arrays in the tables' precision: the kernel without its
        # boundary checks, the shear updated in place (history(..., check_finite=False)
        # gives the same bits)
        mu = per_pair("mu")
        shear = hist.astype(dtype, copy=False)  # a float32 copy of a float64 history
        m = shear.shape[1]
        res = TangentialResult(np.empty((3, m), dtype), shear, np.empty(m, dtype=bool))
        _evaluate(Batch({"shear": shear, "vtr": c.vtr, "en": c.en},
                        {"kt": normal.kt, "gammat": normal.gammat, "fn": normal.fn, "mu": mu}, m),
                  res, dt=dt, update_history=update_history, cap_damping=cap,
                  negative_mu="mu" in tables.negative and bool(np.min(mu) < 0.0))
        if shear is not hist:
            hist[...] = shear
        return res.ft, res.sliding
