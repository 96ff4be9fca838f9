"""The ``rolling_friction cdt`` torque of many contacts in one call.

LIGGGHTS-PUBLIC 3.8.0's ``src/rolling_model_cdt.h`` (``surfacesIntersect``, lines 89-167):
the constant directional torque model (Ai et al. 2011, model type A): a torque of size
``rmu kn delta R_r`` against the relative rotation, with no spring, no dashpot and no
history (spec 5.5). It reads only ``coefficientRollingFriction``. Vectors are (3, m)
component rows as in :mod:`epsd3.laws.rolling`, whose conventions (``en`` from *j* to *i*,
``-M`` on *i* and ``+M`` on *j*) it shares.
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
    RollingLaw,
    Tables,
)
from epsd3.laws.common import Batch, batch, blocks, dot, float_dtype, normal_part, overflow_error
from epsd3.laws.rolling import BLOCK
from epsd3.validate import nonfinite, require_positive

if TYPE_CHECKING:  # only the type of the normal result the law reads
    from epsd3.laws.normal import NormalResult

__all__ = ["Cdt", "CdtResult", "cdt"]


class CdtResult(NamedTuple):
    """What :func:`cdt` returns.

    Attributes
    ----------
    torque : ndarray, shape (3, m)
        The rolling torque ``M`` in N m: ``-M`` acts on particle *i*, ``+M`` on *j*.
    capped : ndarray of bool, shape (m,)
        True where the contact rotates (``|w| > 0``): the torque is then at its limit
        ``rmu kn delta R_r`` (less its torsion part), the model having no elastic range.
    """

    torque: NDArray[np.float64]
    capped: NDArray[np.bool_]


def cdt(
    w: ArrayLike,
    en: ArrayLike,
    kn: ArrayLike,
    overlap: ArrayLike,
    r_eff: ArrayLike,
    rmu: ArrayLike,
    *,
    wall: bool = False,
    torsion_torque: bool = False,
    check_finite: bool = True,
    dtype: DTypeLike = np.float64,
) -> CdtResult:
    r"""Rolling torque of m cdt contacts.

    Parameters
    ----------
    w : array_like, shape (3, m)
        Relative angular velocity in rad/s: ``omega_i - omega_j`` for a pair (line 135), the
        wall lever-arm rotation ``omega_i (R - delta/2)/(R - delta)`` for a wall (LIGGGHTS'
        ``sidata.wr``, lines 105-109; :func:`epsd3.laws.rolling.wall_inputs`).
    en : array_like, shape (3, m)
        Unit contact normal (from *j* to *i*, or from the wall to the particle).
    kn : array_like, shape (m,) or scalar
        Normal stiffness of the normal model in N/m (``sidata.kn``, ``NormalResult.kn``:
        Hertz the secant ``4/3 Y* sqrt(R* delta)``, so ``kn delta`` is the elastic Hertz
        force; Hooke the constant spring), ``>= 0``.
    overlap : array_like, shape (m,) or scalar
        Overlap ``delta`` in m (``sidata.deltan``), ``>= 0``.
    r_eff : array_like, shape (m,) or scalar
        Rolling radius ``R_r`` in m (``R_i R_j/(R_i + R_j)``, a wall: ``R_i``; line 98), ``>= 0``.
    rmu : array_like, shape (m,) or scalar
        Coefficient of rolling friction (``coefficientRollingFriction``), dimensionless.
    wall : bool, default False
        The contacts are particle-wall contacts: LIGGGHTS multiplies in another order there
        (lines 117-120 against 145), which changes the last bits.
    torsion_torque : bool, default False
        LIGGGHTS ``torsionTorque on``: keep the normal (torsion) part of the torque.
    check_finite : bool, default True
        Refuse non-finite inputs and negative ``kn``, ``overlap`` or ``r_eff``, naming the
        argument and the first contacts, and torques that overflow to NaN or inf from finite
        inputs.
    dtype : {float64, float32}, default float64
        The precision of the arithmetic and of the results (float32 is not LIGGGHTS).

    Returns
    -------
    CdtResult
        ``(torque, capped)``.

    Raises
    ------
    InputError
        If an argument has the wrong shape; with ``check_finite``: if an argument holds NaN
        or inf, if ``kn``, ``overlap`` or ``r_eff`` is negative, or if finite inputs overflow
        the torque.

    Notes
    -----
    For each contact with :math:`|w| > 0`:

    .. math::

        M &= \mu_r\, k_n \delta\, R_r\, w / |w|\\
        M &\leftarrow M - (M \cdot e_n) e_n \quad (\text{unless torsionTorque on})

    and :math:`M = 0` where :math:`|w| = 0`. The direction is that of the **full** relative
    rotation, torsion included; the normal part is removed from the torque afterwards
    (lines 122-131, 147-156), so a contact that also twists gets :math:`|M| < \mu_r k_n
    \delta R_r`. The size uses the elastic :math:`k_n \delta`, not the damped :math:`F_n`:
    it stays positive while the normal dashpot pulls at the end of an impact. There is no
    history, so a run setup (``update_history`` false) computes the same torque. A pair
    multiplies :math:`w\,(((\mu_r k_n)\delta) R_r / |w|)`, a wall
    :math:`(((\mu_r (\delta k_n)) w) / |w|) R_r`, both as LIGGGHTS does.

    Being a constant torque against the sign of :math:`w`, the model has no rest state: a
    contact at rest reverses its torque every step, the rotation chattering with an
    amplitude :math:`|w| \lesssim M \Delta t / I` (``docs/model.md``).

    References
    ----------
    J. Ai, J.-F. Chen, J. M. Rotter, J. Y. Ooi, "Assessment of rolling resistance models in
    discrete element simulations", Powder Technology 206 (2011) 269-282, model type A.
    """
    dtype = float_dtype(dtype)
    args = batch((("w", w), ("en", en)),
                 (("kn", kn), ("overlap", overlap), ("r_eff", r_eff), ("rmu", rmu)), dtype)
    if check_finite:
        args.require_finite()
        for name, fix in _NONNEGATIVE.items():
            require_positive(at_least=0.0, fix=fix, **{name: args.scalars[name]})
    res = CdtResult(np.empty((3, args.m), dtype), np.empty(args.m, dtype=bool))
    if args.m:
        with np.errstate(all="ignore"):
            _run_blocks(args, wall, torsion_torque, res)
        if check_finite and (bad := nonfinite(res.torque)).size:
            raise _overflow_error(bad, args, wall)
    return res


#: The fixes named when ``kn``, ``overlap`` or ``r_eff`` is negative.
_NONNEGATIVE = {
    "kn": "pass the normal model's stiffness (NormalResult.kn), which is never negative",
    "overlap": "pass the overlap of touching contacts (radsum - r >= 0)",
    "r_eff": "pass the rolling radius R_i R_j/(R_i + R_j) of positive radii (pair_inputs, "
             "wall_inputs)",
}


def _run_blocks(args: Batch, wall: bool, torsion_torque: bool, res: CdtResult) -> None:
    """Evaluate the model block by block into preallocated temporaries."""
    w, en = args.vectors.values()
    s = args.scalars
    b = min(BLOCK, args.m)
    t = w.dtype
    vec = np.empty((3, b), t)
    mag_buf, f_buf, a_buf = np.empty(b, t), np.empty(b, t), np.empty(b, t)
    still_buf = np.empty(b, dtype=bool)

    for cols, n in blocks(args.m, b):
        w_b, en_b = w[:, cols], en[:, cols]
        kn, delta, r, rmu = (s[k][cols] for k in ("kn", "overlap", "r_eff", "rmu"))
        mag, f, a, v, still = mag_buf[:n], f_buf[:n], a_buf[:n], vec[:, :n], still_buf[:n]
        torque, capped = res.torque[:, cols], res.capped[cols]
        # |w| (lines 109, 136), and M = 0 where it is 0 (the zeroised r_torque, 94)
        dot(w_b, w_b, out=mag, scratch=f)
        np.sqrt(mag, out=mag)
        np.greater(mag, 0.0, out=capped)
        if wall:  # rmu*Fn*wr/wrmag*reff with Fn = deltan*kn (117-120)
            np.multiply(delta, kn, out=f)
            np.multiply(rmu, f, out=f)
            np.multiply(w_b, f, out=torque)
            np.divide(torque, mag, out=torque)
            np.multiply(torque, r, out=torque)
        else:  # wr_roll * (rmu*kn*deltan*reff/wr_rollmag) (145)
            np.multiply(rmu, kn, out=f)
            np.multiply(f, delta, out=f)
            np.multiply(f, r, out=f)
            np.divide(f, mag, out=f)
            np.multiply(w_b, f, out=torque)
        # remove the normal (torsion) part of the torque (122-131, 147-156)
        if not torsion_torque:
            normal_part(torque, en_b, out=v, a=a, scratch=f)
            np.subtract(torque, v, out=torque)
        np.logical_not(capped, out=still)
        if still.any():
            torque[:, still] = 0.0


def _overflow_error(cols: np.ndarray, args: Batch, wall: bool) -> InputError:
    """The error for contacts ``cols`` whose torque overflowed from finite inputs, naming the
    first quantity of the Notes of :func:`cdt` that is not finite."""
    k = int(cols[0])
    wk = args.vectors["w"][:, k]
    x = {name: a[k] for name, a in args.scalars.items()}
    with np.errstate(all="ignore"):
        elastic = x["overlap"] * x["kn"] if wall else x["rmu"] * x["kn"]
        stages = [("|w| (`w`)", np.sqrt((wk[0] * wk[0] + wk[1] * wk[1]) + wk[2] * wk[2])),
                  ("kn overlap" if wall else "rmu kn", elastic),
                  ("the torque size rmu kn overlap r_eff (`rmu`, `kn`, `overlap`, `r_eff`)",
                   x["rmu"] * x["kn"] * x["overlap"] * x["r_eff"])]
    return overflow_error("cdt", cols, stages, "the torque M w/|w| (`w`)", wk.dtype)


class Cdt(RollingLaw):
    """``rolling_friction cdt`` as a sub-model: :func:`cdt` with its table, no history.

    LIGGGHTS looks up only ``coefficientRollingFriction`` (``connectToProperties``, lines
    79-87, as ``coeffRollFrict`` for ``rolling_model cdt``) and declares no history values.
    """

    keyword: ClassVar[str] = "cdt"
    requires: ClassVar[tuple[Requirement, ...]] = (
        Requirement("coefficientRollingFriction", "peratomtypepair", "rolling_model cdt"),
    )
    table_names: ClassVar[tuple[str, ...]] = ("rmu",)
    history_width: ClassVar[int] = 0
    honours: ClassVar[frozenset[str]] = frozenset({"torsion_torque"})

    @classmethod
    def tables(cls, source: MaterialSource) -> dict[str, NDArray[np.float64] | float]:
        """rmu of each type pair."""
        return {"rmu": source.pair_table("coefficientRollingFriction")}

    def torque(self, c: Contacts, normal: NormalResult, per_pair: PerPair, tables: Tables,
               options: Options, hist: NDArray[np.float64], *, dt: float,
               update_history: bool) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """:func:`cdt` of the contacts ``c`` (``hist`` has no rows; the setup computes the
        same torque as a step)."""
        res = cdt(c.w, c.en, normal.kn, c.overlap, c.r_eff, per_pair("rmu"),
                  wall=c.is_wall, torsion_torque=options.torsion_torque, check_finite=False,
                  dtype=tables.dtype)
        return res.torque, res.capped

    def stiffness(self, normal: NormalResult, r_eff: NDArray[np.float64],
                  i_r: NDArray[np.float64], per_pair: PerPair, tables: Tables
                  ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``k_r = 0`` and ``C_r = 0``: cdt has no spring and no dashpot, so it adds no
        rolling or torsion mode, and the tangential mode is that of full mobilisation.

        Its torque of constant size reverses with ``w`` and cannot grow from one step to the
        next: no time step makes it unstable. What the time step sets is the chatter of a
        contact at rest, ``|w|`` up to about ``rmu kn delta R_r dt / I_r`` per reversal.
        """
        zero = np.zeros_like(r_eff)
        return zero, zero.copy()
