"""The ``rolling_friction epsd2`` torque of many contacts in one call.

LIGGGHTS-PUBLIC 3.8.0's ``src/rolling_model_epsd2.h`` (``calcRollTorque``, lines 161-228):
the elastic-plastic spring of epsd3 without its dashpot, with the stiffness taken from the
tangential stiffness of the normal model, ``k_r = k_t R_r^2`` (spec 5.5). It reads only
``coefficientRollingFriction``. Vectors are (3, m) component rows as in
:mod:`epsd3.laws.rolling`, whose conventions (``en`` from *j* to *i*, ``-M`` on *i* and
``+M`` on *j*) and result type it shares.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar

import numpy as np
from numpy.typing import ArrayLike, DTypeLike, NDArray

from epsd3.errors import InputError
from epsd3.laws.base import (
    Contacts,
    MaterialSource,
    Options,
    PerPair,
    Requirement,
    RollingLaw,
    Tables,
)
from epsd3.laws.common import (
    Batch,
    batch,
    blocks,
    float_dtype,
    mobilisation,
    outputs,
    overflow_error,
    tangential_part,
)
from epsd3.laws.rolling import BLOCK, RollingResult
from epsd3.validate import finite_float, nonfinite, require_positive

if TYPE_CHECKING:  # only the type of the normal result the law reads
    from epsd3.laws.normal import NormalResult

__all__ = ["Epsd2", "epsd2"]


def epsd2(
    w: ArrayLike,
    en: ArrayLike,
    m_hist: ArrayLike,
    kt: ArrayLike,
    fn: ArrayLike,
    r_eff: ArrayLike,
    rmu: ArrayLike,
    *,
    dt: float,
    torsion_torque: bool = False,
    update_history: bool = True,
    out: RollingResult | tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
    check_finite: bool = True,
    dtype: DTypeLike = np.float64,
) -> RollingResult:
    r"""Rolling torque, new spring history and mobilisation state of m epsd2 contacts.

    Parameters
    ----------
    w : array_like, shape (3, m)
        Relative angular velocity in rad/s: ``omega_i - omega_j`` for a pair, the wall
        lever-arm rotation ``omega_i (R - delta/2)/(R - delta)`` for a wall (LIGGGHTS'
        ``sidata.wr``, :func:`epsd3.laws.rolling.wall_inputs`), as for epsd3 (lines 114-133).
    en : array_like, shape (3, m)
        Unit contact normal (from *j* to *i*, or from the wall to the particle).
    m_hist : array_like, shape (3, m)
        Stored torque in N m (LIGGGHTS ``r_torquex_old..z``; zero for a new contact).
    kt : array_like, shape (m,) or scalar
        Tangential stiffness of the normal model in N/m (``NormalResult.kt``: Hertz
        ``8 G* sqrt(R* delta)``, Hooke ``kn``), ``>= 0``.
    fn : array_like, shape (m,) or scalar
        Signed normal force in N, including normal damping (``sidata.Fn``).
    r_eff : array_like, shape (m,) or scalar
        Rolling radius ``R_r`` in m (``R_i R_j/(R_i + R_j)``, a wall: ``R_i``), ``>= 0``.
    rmu : array_like, shape (m,) or scalar
        Coefficient of rolling friction (``coefficientRollingFriction``), dimensionless.
    dt : float
        Time step in s.
    torsion_torque : bool, default False
        LIGGGHTS ``torsionTorque on``: keep the normal (torsion) part of ``w``.
    update_history : bool, default True
        False reproduces a LIGGGHTS run setup or ``compute pair/gran/local``
        (``computeflag && shearupdate`` false, line 217): the history is left unchanged, but
        the torque still includes this call's spring increment.
    out : RollingResult or tuple of three arrays, optional
        Preallocated ``(torque, m_hist, capped)``, as for :func:`epsd3.laws.rolling.epsd3`
        (``out.m_hist`` may be the input ``m_hist``); bit-identical results.
    check_finite : bool, default True
        Refuse non-finite inputs and negative ``kt`` or ``r_eff``, naming the argument and
        the first contacts, and torques that overflow to NaN or inf from finite inputs.
    dtype : {float64, float32}, default float64
        The precision of the arithmetic and of the results (float32 is not LIGGGHTS).

    Returns
    -------
    RollingResult
        ``(torque, m_hist, capped)``; the torque equals the new history when it is updated
        (there is no dashpot).

    Raises
    ------
    InputError
        If an argument has the wrong shape or ``dt`` is not positive and finite (always
        checked); with ``check_finite``: if an argument holds NaN or inf, if ``kt`` or
        ``r_eff`` is negative, or if finite inputs overflow the torque (the message names the
        contact and the quantity).

    Notes
    -----
    For each contact, in the order of LIGGGHTS ``calcRollTorque``:

    .. math::

        w_t &= w - (w \cdot e_n) e_n \quad (\text{unless torsionTorque on; lines 174-190})\\
        k_r &= k_t R_r^2 \quad (193)\\
        M &= M_{hist} + \Delta t\, k_r\, w_t \quad (195-199)\\
        M_{max} &= |F_n| R_r \mu_r \quad (202-203)

    If :math:`|M| > M_{max}` (strict), :math:`M \leftarrow M\,M_{max}/|M|` (204-212). The
    history stores this torque whether it was capped or not (217-224), and it is the
    returned torque: epsd2 has no dashpot (226) and ignores
    ``coefficientRollingViscousDamping``. Unlike epsd3 the stiffness does not scale with
    :math:`\mu_r^2`, so a smaller ``rmu`` mobilises at a smaller rotation
    :math:`M_{max}/k_r`. A negative ``rmu`` with :math:`M = 0` gives a zero torque where
    LIGGGHTS computes NaN, as :func:`epsd3.laws.rolling.epsd3` does.
    """
    dtype = float_dtype(dtype)
    args = batch((("w", w), ("en", en), ("m_hist", m_hist)),
                 (("kt", kt), ("fn", fn), ("r_eff", r_eff), ("rmu", rmu)), dtype)
    dt = finite_float("dt", dt, positive=True)
    if check_finite:
        args.require_finite()
        for name, fix in _NONNEGATIVE.items():
            require_positive(at_least=0.0, fix=fix, **{name: args.scalars[name]})
    hist_in = args.vectors["m_hist"]
    res = RollingResult(*outputs(out, args.m, RollingResult._fields, hist_in, args.arrays(),
                                 dtype))
    if args.m:
        dt_t = np.array(dt, dtype)
        with np.errstate(all="ignore"):
            _run_blocks(args, dt_t, torsion_torque, update_history, res)
        if check_finite and (bad := nonfinite(res.torque)).size:
            in_place = update_history and res.m_hist is hist_in
            raise _overflow_error(bad, args, dt_t, torsion_torque, in_place)
    return res


#: The fixes named when ``kt`` or ``r_eff`` is negative.
_NONNEGATIVE = {
    "kt": "pass the normal model's tangential stiffness (NormalResult.kt), which is never "
          "negative",
    "r_eff": "pass the rolling radius R_i R_j/(R_i + R_j) of positive radii (pair_inputs, "
             "wall_inputs)",
}


def _run_blocks(args: Batch, dt: np.ndarray, torsion_torque: bool, update_history: bool,
                res: RollingResult) -> None:
    """Evaluate the algorithm block by block into preallocated temporaries."""
    w, en, m_hist = args.vectors.values()
    s = args.scalars
    b = min(BLOCK, args.m)
    t = w.dtype
    one, largest_neg = np.array(1.0, t), np.array(-np.finfo(t).max, t)
    wt_buf, vec = np.empty((3, b), t), np.empty((3, b), t)
    kr_buf, a_buf, f_buf = np.empty(b, t), np.empty(b, t), np.empty(b, t)
    clamp_negative = bool(np.min(s["rmu"]) < 0.0)  # only rmu < 0 can give 0 * -inf
    in_place = res.m_hist is m_hist

    for cols, n in blocks(args.m, b):
        w_b, en_b, hist_b = w[:, cols], en[:, cols], m_hist[:, cols]
        kt, fn, r, rmu = (s[k][cols] for k in ("kt", "fn", "r_eff", "rmu"))
        kr, a, f, v = kr_buf[:n], a_buf[:n], f_buf[:n], vec[:, :n]
        torque, hist, capped = res.torque[:, cols], res.m_hist[:, cols], res.capped[cols]
        # 1. w_t = w - (w . en) en (lines 174-190)
        wt = tangential_part(w_b, en_b, keep_normal=torsion_torque, out=wt_buf[:, :n], a=a,
                             scratch=f)
        # 2. k_r = kt reff reff (193); 3. M = M_hist + w_t (dt k_r) (195-199)
        np.multiply(kt, r, out=kr)
        np.multiply(kr, r, out=kr)
        np.multiply(kr, dt, out=a)
        np.multiply(wt, a, out=v)
        np.add(hist_b, v, out=v)
        # 4. M_max = |Fn| reff rmu; the factor min(M_max/|M|, 1) is < 1 exactly when
        # |M| > M_max (202-212), as in epsd3's kernel
        mobilisation(v, fn, r, rmu, out=f, norm=a, one=one,
                     largest_neg=largest_neg if clamp_negative else None)
        np.less(f, one, out=capped)
        np.multiply(v, f, out=torque)
        # 5. the history: the capped-or-not torque, when updated (217-224)
        if update_history:
            np.copyto(hist, torque)
        elif not in_place:
            np.copyto(hist, hist_b)


def _overflow_error(cols: np.ndarray, args: Batch, dt: np.ndarray, torsion_torque: bool,
                    in_place: bool) -> InputError:
    """The error for contacts ``cols`` whose torque overflowed from finite inputs, naming the
    first quantity of the Notes of :func:`epsd2` that is not finite."""
    k = int(cols[0])
    wk, ek, hk = (a[:, k] for a in args.vectors.values())
    x = {name: a[k] for name, a in args.scalars.items()}
    with np.errstate(all="ignore"):
        wt = wk if torsion_torque else wk - ek * ((wk[0] * ek[0] + wk[1] * ek[1]) + wk[2] * ek[2])
        kr = x["kt"] * x["r_eff"] * x["r_eff"]
        increment = wt * (kr * dt)
        stages = [("w_t = w - (w.en) en (`w`, `en`)", wt),
                  ("k_r = kt r_eff^2 (`kt`, `r_eff`)", kr),
                  ("the spring increment k_r dt w_t (`dt`, `w` and k_r)", increment),
                  ("the trial torque M = m_hist + k_r dt w_t (`m_hist` and the increment)",
                   hk + increment),
                  ("the cap M_max = |fn| r_eff rmu (`fn`, `r_eff`, `rmu`)",
                   abs(x["fn"]) * x["r_eff"] * x["rmu"])]
    return overflow_error("epsd2", cols, stages, "the capped torque M M_max/|M|", wk.dtype,
                          "m_hist" if in_place else "")


class Epsd2(RollingLaw):
    """``rolling_friction epsd2`` as a sub-model: :func:`epsd2` with its table and history.

    LIGGGHTS looks up only ``coefficientRollingFriction`` (``connectToProperties``, lines
    89-96, as ``coeffRollFrict`` for ``rolling_model epsd2``); the stiffness comes from the
    normal model's ``kt`` of each contact. Pairs and walls run the same arithmetic: the
    rolling radius and the relative rotation are the contact geometry's (lines 105-134).
    """

    keyword: ClassVar[str] = "epsd2"
    requires: ClassVar[tuple[Requirement, ...]] = (
        Requirement("coefficientRollingFriction", "peratomtypepair", "rolling_model epsd2"),
    )
    table_names: ClassVar[tuple[str, ...]] = ("rmu",)
    history_width: ClassVar[int] = 3  # r_torquex_old..z (lines 75-77)
    honours: ClassVar[frozenset[str]] = frozenset({"torsion_torque"})
    frame_history: ClassVar[bool] = True  # M is a vector in the global frame, as epsd3's

    @classmethod
    def tables(cls, source: MaterialSource) -> dict[str, NDArray[np.float64] | float]:
        """rmu of each type pair."""
        return {"rmu": source.pair_table("coefficientRollingFriction")}

    def torque(self, c: Contacts, normal: NormalResult, per_pair: PerPair, tables: Tables,
               options: Options, hist: NDArray[np.float64], *, dt: float,
               update_history: bool) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """:func:`epsd2` of the contacts ``c``, its new history written into ``hist``."""
        dtype = tables.dtype
        sub = hist.astype(dtype, copy=False)  # a float32 copy of a float64 history
        res = epsd2(c.w, c.en, sub, normal.kt, normal.fn, c.r_eff, per_pair("rmu"), dt=dt,
                    torsion_torque=options.torsion_torque, update_history=update_history,
                    out=(np.empty_like(c.w), sub, np.empty(c.w.shape[1], dtype=bool)),
                    check_finite=False, dtype=dtype)
        if sub is not hist:
            hist[...] = sub
        return res.torque, res.capped

    def stiffness(self, normal: NormalResult, r_eff: NDArray[np.float64],
                  i_r: NDArray[np.float64], per_pair: PerPair, tables: Tables
                  ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``k_r = kt R_r^2`` of the kernel and ``C_r = 0``: epsd2 has no dashpot, so its
        rocking mode is undamped (critical step ``2 sqrt(I_r / k_r)``)."""
        with np.errstate(over="ignore"):
            kr = normal.kt * r_eff * r_eff
        return kr, np.zeros_like(kr)
