"""The ``rolling_friction epsd3`` torque of many contacts in one call.

The elastic-plastic spring-dashpot model of Ai et al. (2011), exactly as
LIGGGHTS-PUBLIC 3.8.0 evaluates it (``src/rolling_model_epsd3.h``,
``calcRollTorque``). Vectors are stored as component rows, shape ``(3, m)``,
one column per contact: that layout lets every NumPy call stream contiguous
memory.

Conventions
-----------
``en`` is the unit contact normal pointing from particle *j* to particle *i*
(from the wall to the particle for wall contacts). The kernel returns the
torque ``M``; LIGGGHTS applies ``-M`` to particle *i* and ``+M`` to *j* (a wall
receives nothing).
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
    scalar_table,
)
from epsd3.laws.common import (
    Batch,
    batch,
    blocks,
    cap_norm,
    columns,
    float_dtype,
    mobilisation,
    outputs,
    overflow_error,
    tangential_part,
)
from epsd3.validate import finite_float, nonfinite, require_finite, require_positive

if TYPE_CHECKING:  # only the type of the normal result the law reads
    from epsd3.laws.normal import NormalResult

__all__ = [
    "EPSD_STIFFNESS",
    "LIGGGHTS_ROLLING_STIFFNESS",
    "ROLLING_INERTIA_FACTOR",
    "Epsd",
    "Epsd3",
    "RollingInputs",
    "RollingResult",
    "epsd3",
    "pair_constants",
    "pair_inputs",
    "rolling_stiffness",
    "wall_inertia",
    "wall_inputs",
]

#: The property LIGGGHTS 3.8.0 reads the epsd3 stiffness prefactor k_fac from (its
#: documentation names it ``coeffRollingStiffness``, which the code does not read).
LIGGGHTS_ROLLING_STIFFNESS = "rollingStiffness"

#: Factor c of the rolling inertia ``I_r = c m R^2`` by dimension: 0.4 (sphere)
#: or 0.5 (disc) about the centre plus 1 for the parallel axis through the contact.
ROLLING_INERTIA_FACTOR = {3: 1.4, 2: 1.5}

#: Contacts per block. The temporaries of a block stay in the core's L2 cache
#: while the ~45 passes of the algorithm run over them; larger blocks would spill,
#: smaller ones pay the ~0.3 us call overhead of each NumPy call too often.
BLOCK = 16384

# Constants as 0-d arrays of each precision: a NumPy call converts a Python float every
# time (~0.15 us). (largest negative, 1, 2)
_CONSTANTS = {np.dtype(t): (np.array(-np.finfo(t).max, t), np.array(1.0, t), np.array(2.0, t))
              for t in (np.float64, np.float32)}


def rolling_stiffness(k_fac: ArrayLike, kn: ArrayLike, rmu: ArrayLike,
                      r_eff: ArrayLike) -> np.ndarray | float:
    r"""The rolling spring stiffness :math:`k_r = k_{fac} k_n \mu_r^2 R_r^2` in N m/rad.

    Multiplied left to right in the order of LIGGGHTS ``calcRollTorque`` (and of
    :func:`epsd3`), so the result is bit for bit the stiffness the kernel uses for the
    same inputs and precision: a caller that needs ``k_r`` itself (a time-step bound, an
    analytic hysteresis loop) gets the kernel's value, not a rounding neighbour of it.

    Parameters
    ----------
    k_fac : array_like
        Stiffness prefactor (the scalar property ``rollingStiffness``), dimensionless.
    kn : array_like
        Normal stiffness in N/m.
    rmu : array_like
        Coefficient of rolling friction, dimensionless.
    r_eff : array_like
        Effective rolling radius ``R_r`` in m.

    Returns
    -------
    ndarray or scalar
        ``k_fac * kn * rmu * rmu * r_eff * r_eff``, broadcast over the arguments, in
        N m/rad. No validation: the arguments are used as given.
    """
    return k_fac * kn * rmu * rmu * r_eff * r_eff


class RollingResult(NamedTuple):
    """What :func:`epsd3` returns.

    Attributes
    ----------
    torque : ndarray, shape (3, m)
        The rolling torque ``M`` in N m: ``-M`` acts on particle *i*, ``+M`` on *j*.
        It includes the dashpot below full mobilisation.
    m_hist : ndarray, shape (3, m)
        The stored spring torque after this call, in N m (LIGGGHTS
        ``r_torquex_old..z``): capped, without the dashpot. Equal to the input
        history when ``update_history`` is false.
    capped : ndarray of bool, shape (m,)
        True where the contact is at full mobilisation (``|M| > M_max``, strict).
    """

    torque: NDArray[np.float64]
    m_hist: NDArray[np.float64]
    capped: NDArray[np.bool_]


class RollingInputs(NamedTuple):
    """Per-contact geometry that :func:`epsd3` needs, built by :func:`pair_inputs`
    or :func:`wall_inputs`.

    Attributes
    ----------
    w : ndarray, shape (3, m)
        Relative angular velocity in rad/s.
    r_eff : ndarray, shape (m,)
        Effective rolling radius ``R_r`` in m.
    i_r : ndarray, shape (m,)
        Rolling inertia ``I_r`` in kg m^2.
    """

    w: NDArray[np.float64]
    r_eff: NDArray[np.float64]
    i_r: NDArray[np.float64]


def epsd3(
    w: ArrayLike,
    en: ArrayLike,
    m_hist: ArrayLike,
    kn: ArrayLike,
    fn: ArrayLike,
    r_eff: ArrayLike,
    i_r: ArrayLike,
    rmu: ArrayLike,
    eta_r: ArrayLike | None,
    *,
    k_fac: float | ArrayLike,
    dt: float,
    torsion_torque: bool = False,
    update_history: bool = True,
    out: RollingResult | tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
    check_finite: bool = True,
    dtype: DTypeLike = np.float64,
    cap_damping: bool = False,
    damping_factor: float = 0.0,
) -> RollingResult:
    r"""Rolling torque, new spring history and mobilisation state of m contacts.

    Parameters
    ----------
    w : array_like, shape (3, m)
        Relative angular velocity in rad/s: ``omega_i - omega_j`` for a pair,
        ``omega_i (R - delta/2)/(R - delta)`` for a wall (see :func:`wall_inputs`).
        LIGGGHTS evaluates it at the half step.
    en : array_like, shape (3, m)
        Unit contact normal (from *j* to *i*, or from the wall to the particle).
    m_hist : array_like, shape (3, m)
        Stored spring torque in N m (zero for a new contact).
    kn : array_like, shape (m,) or scalar
        Normal stiffness in N/m from the normal model (Hertz: the secant
        ``4/3 Y* sqrt(R* delta)``, 0 at zero overlap), ``>= 0``.
    fn : array_like, shape (m,) or scalar
        Signed normal force in N, including normal damping (positive repulsive).
    r_eff : array_like, shape (m,) or scalar
        Effective rolling radius ``R_r`` in m, ``>= 0``.
    i_r : array_like, shape (m,) or scalar
        Rolling inertia ``I_r`` in kg m^2, ``>= 0``.
    rmu : array_like, shape (m,) or scalar
        Coefficient of rolling friction (``coefficientRollingFriction``), dimensionless.
    eta_r : array_like, shape (m,) or scalar, or None
        Rolling viscous damping ratio (``coefficientRollingViscousDamping``).
        None is a model without the dashpot: no damping arithmetic at all, the
        values of ``eta_r = 0`` (up to the sign of a zero torque component).
    k_fac : float or array_like, shape (m,)
        Stiffness prefactor (the scalar property ``rollingStiffness``), ``>= 0``; per
        contact in an ensemble whose replicas differ in it (the same bits per contact).
    dt : float
        Time step in s.
    torsion_torque : bool, default False
        LIGGGHTS ``torsionTorque on``: keep the normal (torsion) part of ``w``.
    update_history : bool, default True
        False reproduces a LIGGGHTS run setup or ``compute pair/gran/local``:
        the history is left unchanged, but the torque still includes this
        call's spring increment.
    out : RollingResult or tuple of three arrays, optional
        Preallocated ``(torque, m_hist, capped)`` of shapes ``(3, m)``,
        ``(3, m)``, ``(m,)`` and dtypes float64, float64, bool. ``out.m_hist``
        may be the input ``m_hist`` itself (in-place history update); no other
        output may share memory with an input. Results are bit-identical to
        those of a call without ``out``.
    check_finite : bool, default True
        Refuse non-finite inputs and negative ``kn``, ``r_eff``, ``i_r``, naming the
        argument and the first contacts, and results that overflow to NaN or inf
        from finite inputs. Costs one pass over each input and over the torque
        (two over ``kn``, ``r_eff``, ``i_r``); a stepper that validated its state
        may pass False (the results are then not checked either).
    dtype : {float64, float32}, default float64
        The precision of the arithmetic and of the results (and of ``out``).
        float32 is not LIGGGHTS (which computes in double): the same operations
        rounded to about 6e-8 relative each, for speed (``docs/performance.md``).
    cap_damping : bool, default False
        epsd3's ``capped_rolling_damping``: scale the returned torque (spring plus dashpot)
        down to ``|M| <= |M_max|``. False is LIGGGHTS (the damped total is not capped).
        The stored spring torque is the same either way.
    damping_factor : float, default 0.0
        epsd3's ``rolling_damping_factor``: Ai et al.'s f, in [0, 1], the dashpot at full
        mobilisation is ``f C_r w_t``. 0 is LIGGGHTS (no dashpot there).

    Returns
    -------
    RollingResult
        ``(torque, m_hist, capped)``.

    Raises
    ------
    InputError
        If an argument has the wrong shape; if ``dt <= 0``, or ``k_fac < 0``, or
        either is not finite (always checked); with ``check_finite``: if an argument
        holds NaN or inf, if ``kn``, ``r_eff`` or ``i_r`` is negative (each makes
        ``sqrt(I_r k_r)`` or the scale factor NaN; zero is valid, as in LIGGGHTS, whose
        Hertz ``kn`` is 0 at zero overlap), or if finite inputs overflow the result
        (for example ``k_r dt w_t`` beyond 1.8e308): the message names the contact,
        the quantity that overflowed and the inputs it is made of. A history updated
        in place (``out.m_hist`` is ``m_hist``) already holds the results then.

    Notes
    -----
    For each contact, in the order of LIGGGHTS ``calcRollTorque``:

    .. math::

        w_t &= w - (w \cdot e_n) e_n \quad (\text{unless torsionTorque on})\\
        k_r &= k_{fac}\, k_n\, \mu_r^2 R_r^2\\
        M &= M_{hist} + k_r\, \Delta t\, w_t\\
        M_{max} &= |F_n| R_r \mu_r

    If :math:`|M| > M_{max}` (full mobilisation) :math:`M \leftarrow M\,M_{max}/|M|`
    and no dashpot acts. The history stores this spring torque (when updated).
    Otherwise the dashpot :math:`C_r w_t`, :math:`C_r = \eta_r\, 2\sqrt{I_r k_r}`,
    is added to the returned torque after the history was stored; the damped
    total is not re-capped.

    With ``damping_factor`` f the dashpot at full mobilisation is :math:`f C_r w_t`
    (Ai et al.'s model type C: :math:`M_d = -C_r \dot\theta_r` below the limit,
    :math:`-f C_r \dot\theta_r` at it); with ``cap_damping`` the returned total is scaled to
    :math:`|M| \le |M_{max}|` (after the dashpot, so with both options the dashpot at full
    mobilisation is capped away wherever it loads the spring further).

    One deviation from LIGGGHTS, only where LIGGGHTS returns NaN: with a
    negative ``rmu`` (which LIGGGHTS accepts) and a trial torque of exactly
    zero, LIGGGHTS scales ``0`` by ``-inf``; epsd3 returns a zero torque.

    References
    ----------
    J. Ai, J.-F. Chen, J. M. Rotter, J. Y. Ooi, "Assessment of rolling
    resistance models in discrete element simulations", Powder Technology 206
    (2011) 269-282, model type C (EPSD).
    """
    dtype = float_dtype(dtype)
    args = batch((("w", w), ("en", en), ("m_hist", m_hist)),
                 (("kn", kn), ("fn", fn), ("r_eff", r_eff), ("i_r", i_r), ("rmu", rmu),
                  *((("eta_r", eta_r),) if eta_r is not None else ())), dtype)
    k_fac = _prefactor(k_fac, args.m)
    dt = finite_float("dt", dt, positive=True)
    damping_factor = finite_float("damping_factor", damping_factor, at_least=0.0)
    if damping_factor > 1.0:
        raise InputError(f"`damping_factor` must be in [0, 1], got {damping_factor!r}")
    if check_finite:
        args.require_finite()
        for name, fix in _NONNEGATIVE.items():
            require_positive(at_least=0.0, fix=fix, **{name: args.scalars[name]})
    hist_in = args.vectors["m_hist"]
    res = RollingResult(*outputs(out, args.m, RollingResult._fields, hist_in, args.arrays(),
                                 dtype))
    _evaluate(args, res, k_fac=k_fac, dt=dt, torsion_torque=torsion_torque,
              update_history=update_history, cap_damping=cap_damping,
              damping_factor=damping_factor, clamp_negative=bool(np.min(args.scalars["rmu"],
                                                                        initial=0.0) < 0.0))
    # The torque is not finite wherever the stored spring torque is not (it is the spring
    # plus the dashpot), so this one pass covers both results.
    if check_finite and (bad := nonfinite(res.torque)).size:
        in_place = update_history and res.m_hist is hist_in
        raise _overflow_error(bad, args, np.array(k_fac, dtype), np.array(dt, dtype),
                              torsion_torque, in_place)
    return res


def _evaluate(args: Batch, res: RollingResult, *, k_fac: float | np.ndarray, dt: float,
              torsion_torque: bool, update_history: bool, cap_damping: bool,
              damping_factor: float, clamp_negative: bool) -> None:
    """The algorithm of :func:`epsd3` on arguments already checked, into ``res``: the one
    evaluation behind the public function (after its checks) and the stepper's trusted call
    (:meth:`Epsd3.torque`, whose inputs the stepper built), so both give the same bits.

    ``clamp_negative`` is True when some ``rmu`` of ``args`` is negative; ``k_fac`` is a
    float or one per contact (an ensemble whose replicas differ in it).
    """
    if args.m:
        t = res.torque.dtype
        with np.errstate(all="ignore"):
            _run_blocks(args, np.array(k_fac, t), np.array(dt, t), torsion_torque,
                        update_history, res, cap_damping, np.array(damping_factor, t),
                        clamp_negative)


def _prefactor(k_fac: float | ArrayLike, m: int) -> float | np.ndarray:
    """``k_fac`` checked: a float, or an array (m,) per contact, each finite and ``>= 0``."""
    if np.ndim(k_fac) == 0:
        return finite_float("k_fac", k_fac, at_least=0.0, fix=_K_FAC_FIX)
    values = np.asarray(k_fac, np.float64)
    if values.shape != (m,):
        raise InputError(f"`k_fac` must be a number or one per contact, shape ({m},), got "
                         f"shape {values.shape}")
    require_positive(at_least=0.0, fix=_K_FAC_FIX, k_fac=values)
    return values


#: The fixes named when ``k_fac``, ``kn``, ``r_eff`` or ``i_r`` is negative.
_K_FAC_FIX = ("pass the rollingStiffness property (LIGGGHTS requires >= 1 in SI units); a "
              "negative prefactor makes k_r < 0 and the dashpot sqrt(I_r k_r) NaN")
_NONNEGATIVE = {
    "kn": "pass the normal model's stiffness (NormalResult.kn), which is never negative",
    "r_eff": "pass the rolling radius R_i R_j/(R_i + R_j) of positive radii (pair_inputs, "
             "wall_inputs)",
    "i_r": "pass the rolling inertia c m R^2 of positive masses and radii (pair_inputs, "
           "wall_inputs)",
}


def _overflow_error(cols: np.ndarray, args: Batch, k_fac: np.ndarray, dt: np.ndarray,
                    torsion_torque: bool, in_place: bool) -> InputError:
    """The error for contacts ``cols`` whose torque overflowed from finite inputs.

    Re-evaluates the quantities of the Notes of :func:`epsd3` for the first of them,
    in the kernel's precision, to name the first that is not finite.
    """
    k = int(cols[0])
    wk, ek, hk = (a[:, k] for a in args.vectors.values())
    x = {name: a[k] for name, a in args.scalars.items()}
    k_fac = k_fac[k] if k_fac.ndim else k_fac
    with np.errstate(all="ignore"):
        wt = wk if torsion_torque else wk - ek * ((wk[0] * ek[0] + wk[1] * ek[1]) + wk[2] * ek[2])
        kr = rolling_stiffness(k_fac, x["kn"], x["rmu"], x["r_eff"])
        increment = wt * (kr * dt)
        stages = [
            ("w_t = w - (w.en) en (`w`, `en`)", wt),
            ("k_r = k_fac kn rmu^2 r_eff^2 (`k_fac`, `kn`, `rmu`, `r_eff`)", kr),
            ("the spring increment k_r dt w_t (`dt`, `w` and k_r)", increment),
            ("the trial torque M = m_hist + k_r dt w_t (`m_hist` and the increment)",
             hk + increment),
        ]
        if "eta_r" in x:
            stages.append(("the dashpot C_r = eta_r 2 sqrt(i_r k_r) (`eta_r`, `i_r` and k_r)",
                           x["eta_r"] * np.sqrt(x["i_r"] * kr) * 2))
        # last: an infinite cap is harmless unless rmu < 0 (then it scales M by -1.8e308)
        stages.append(("the cap M_max = |fn| r_eff rmu (`fn`, `r_eff`, `rmu`)",
                       abs(x["fn"]) * x["r_eff"] * x["rmu"]))
    return overflow_error("epsd3", cols, stages,
                          "the damped torque M + C_r w_t (`eta_r`, `i_r`, `w`)", wk.dtype,
                          "m_hist" if in_place else "")


def _run_blocks(args: Batch, k_fac: np.ndarray, dt: np.ndarray, torsion_torque: bool,
                update_history: bool, res: RollingResult, cap_damping: bool,
                damping_factor: np.ndarray, clamp_negative: bool) -> None:
    """Evaluate the algorithm block by block into preallocated temporaries.

    ``cap_damping`` and a non-zero ``damping_factor`` (0-d, the kernel's dtype) are the
    options of :func:`epsd3`; off, the loop is LIGGGHTS' operation for operation.
    ``clamp_negative`` (some ``rmu < 0``) keeps a zero trial torque from ``0 * -inf``.
    """
    w, en, m_hist = args.vectors.values()
    s = args.scalars
    b = min(BLOCK, args.m)
    t = w.dtype
    largest_neg, one, two = _CONSTANTS[t]
    wt_buf = np.empty((3, b), t)
    vec = np.empty((3, b), t)  # trial torque M, then scratch
    kr_buf, a_buf, f_buf = np.empty(b, t), np.empty(b, t), np.empty(b, t)
    damped_cap = cap_damping and "eta_r" in s  # without a dashpot the spring is capped
    limit_buf = np.empty(b, t) if damped_cap else None
    factor = damping_factor if damping_factor != 0 else None
    in_place = res.m_hist is m_hist

    for cols, n in blocks(args.m, b):
        w_b, en_b, hist_b, kn, fn, r, ir, rmu, torque, hist, capped = columns(
            cols, args.m, w, en, m_hist, s["kn"], s["fn"], s["r_eff"], s["i_r"], s["rmu"],
            res.torque, res.m_hist, res.capped)
        kf = columns(cols, args.m, k_fac)[0] if k_fac.ndim else k_fac  # per contact, or 0-d
        kr, a, f, v, wt_b = columns(slice(0, n), b, kr_buf, a_buf, f_buf, vec, wt_buf)

        # 1. torsion removal: w_t = w - (w . en) en
        wt = tangential_part(w_b, en_b, keep_normal=torsion_torque, out=wt_b, a=a, scratch=f)
        # 2. k_r = k_fac kn rmu^2 R^2, multiplied in LIGGGHTS' order: rolling_stiffness
        #    in place (its first product commuted, which IEEE multiplication leaves exact)
        np.multiply(kn, kf, kr)
        np.multiply(kr, rmu, kr)
        np.multiply(kr, rmu, kr)
        np.multiply(kr, r, kr)
        np.multiply(kr, r, kr)
        # 3. trial torque M = M_hist + (dt k_r) w_t
        np.multiply(kr, dt, a)
        np.multiply(wt, a, v)
        np.add(hist_b, v, v)
        # 4. cap M_max = |Fn| R rmu; 5. scale factor f = min(M_max/|M|, 1), < 1 exactly at
        #    full mobilisation
        mobilisation(v, fn, r, rmu, out=f, norm=a, one=one,
                     largest_neg=largest_neg if clamp_negative else None)
        if limit_buf is not None:  # M_max again, the same operations
            limit = limit_buf[:n]
            np.abs(fn, limit)
            np.multiply(limit, r, limit)
            np.multiply(limit, rmu, limit)
        np.less(f, one, capped)
        # 6. the spring torque, stored as history (before the dashpot) when updated
        spring = hist if update_history else v
        np.multiply(v, f, spring)
        if not update_history and not in_place:
            hist[...] = hist_b
        if "eta_r" not in s:  # no dashpot in the model
            np.copyto(torque, spring)
            continue
        # dashpot C_r w_t with C_r = eta_r 2 sqrt(I_r k_r), only below the cap
        (eta,) = columns(cols, args.m, s["eta_r"])
        np.multiply(ir, kr, a)
        np.sqrt(a, a)
        np.multiply(eta, a, a)
        np.multiply(a, two, a)
        np.equal(f, one, f)  # 1.0 below the cap, 0.0 at full mobilisation
        if factor is not None:  # Ai et al.'s f at full mobilisation (f <= 1)
            np.maximum(f, factor, out=f)  # (maximum warns on a positional out)
        np.multiply(a, f, a)
        np.multiply(wt, a, torque)
        np.add(spring, torque, torque)
        if limit_buf is not None:  # spring plus dashpot within M_max
            cap_norm(torque, limit, norm=a, ratio=f)




def pair_inputs(
    omega_i: ArrayLike,
    omega_j: ArrayLike,
    radius_i: ArrayLike,
    radius_j: ArrayLike,
    mass_i: ArrayLike,
    mass_j: ArrayLike,
    *,
    dimension: int = 3,
    validate: bool = True,
) -> RollingInputs:
    r"""Relative rotation, rolling radius and inertia of particle-particle contacts.

    Parameters
    ----------
    omega_i, omega_j : array_like, shape (3, m)
        Angular velocities of the two particles in rad/s.
    radius_i, radius_j : array_like, shape (m,)
        Radii in m.
    mass_i, mass_j : array_like, shape (m,)
        Masses in kg.
    dimension : {3, 2}, default 3
        LIGGGHTS ``dimension``; sets the inertia factor c (1.4 or 1.5).
    validate : bool, default True
        Check shapes and positivity. A stepper whose particles were validated passes
        False: the inputs are then used as given (float64 arrays of matching shapes).

    Returns
    -------
    RollingInputs
        ``w = omega_i - omega_j``, ``r_eff = R_i R_j/(R_i + R_j)`` and
        ``i_r = c (m_i R_i^2)(m_j R_j^2)/(m_i R_i^2 + m_j R_j^2)``.

    Notes
    -----
    Mirrors ``RollingModel<ROLLING_EPSD3>::surfacesIntersect`` of LIGGGHTS,
    operation for operation. For spheres ``i_r`` equals the documented
    :math:`(1/(I_i + m_i R_i^2) + 1/(I_j + m_j R_j^2))^{-1}`.
    """
    om_i, om_j, ri, rj, mi, mj = omega_i, omega_j, radius_i, radius_j, mass_i, mass_j
    if validate:
        args = batch((("omega_i", omega_i), ("omega_j", omega_j)),
                     (("radius_i", radius_i), ("radius_j", radius_j),
                      ("mass_i", mass_i), ("mass_j", mass_j)))
        require_positive(**args.scalars)
        (om_i, om_j), (ri, rj, mi, mj) = args.vectors.values(), args.scalars.values()
        require_finite("omega_i", om_i)
        require_finite("omega_j", om_j)
    return RollingInputs(om_i - om_j, *pair_constants(ri, rj, mi, mj, dimension=dimension))


def pair_constants(radius_i: np.ndarray, radius_j: np.ndarray, mass_i: np.ndarray,
                   mass_j: np.ndarray, *, dimension: int = 3
                   ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``r_eff`` (m) and ``i_r`` (kg m^2) of :func:`pair_inputs`, without validation.

    They depend on the two particles only, so a stepper computes them once per
    neighbor-list build and gathers them per step.
    """
    ri, rj, mi, mj = radius_i, radius_j, mass_i, mass_j
    a = mi * ri * ri
    b = mj * rj * rj
    return ri * rj / (ri + rj), _inertia_factor(dimension) * a * b / (a + b)


def wall_inputs(
    omega: ArrayLike,
    radius: ArrayLike,
    mass: ArrayLike,
    overlap: ArrayLike,
    *,
    dimension: int = 3,
    validate: bool = True,
) -> RollingInputs:
    r"""Relative rotation, rolling radius and inertia of particle-wall contacts.

    Parameters
    ----------
    omega : array_like, shape (3, m)
        Angular velocity of the particle in rad/s.
    radius : array_like, shape (m,)
        Particle radius R in m.
    mass : array_like, shape (m,)
        Particle mass in kg.
    overlap : array_like, shape (m,)
        Overlap with the wall, :math:`\delta_0 = R - d` in m (``d`` the distance
        from the centre to the plane), ``0 <= overlap < R``.
    dimension : {3, 2}, default 3
        LIGGGHTS ``dimension``; sets the inertia factor c (1.4 or 1.5).
    validate : bool, default True
        As for :func:`pair_inputs`.

    Returns
    -------
    RollingInputs
        ``w = omega (R - overlap/2)/(R - overlap)``, ``r_eff = R``, ``i_r = c m R^2``.

    Notes
    -----
    LIGGGHTS hands the wall rolling model the tangential model's lever-arm
    vector ``wr = (R - delta/2) omega / r`` with ``r = R - delta`` (spec 2.3),
    not ``omega``; the wall's own rotation never enters. Kept here because
    LIGGGHTS results depend on it (a relative effect of order ``delta/2R``).
    """
    c = _inertia_factor(dimension)
    om, rad, mass_, delta = omega, radius, mass, overlap
    if validate:
        args = batch((("omega", omega),),
                     (("radius", radius), ("mass", mass), ("overlap", overlap)))
        (om,), (rad, mass_, delta) = args.vectors.values(), args.scalars.values()
        require_positive(radius=rad, mass=mass_)
        require_finite("omega", om)
        if not np.all((delta >= 0) & (delta < rad)):  # False for NaN too
            raise InputError("`overlap` must satisfy 0 <= overlap < radius for every contact")
    cr = rad - 0.5 * delta
    rinv = 1.0 / (rad - delta)
    return RollingInputs(cr * om * rinv, rad, wall_inertia(mass_, rad, c))


def wall_inertia(mass: np.ndarray, radius: np.ndarray, factor: float) -> NDArray[np.float64]:
    """The rolling inertia ``I_r = c m R^2`` (kg m^2) of particle-wall contacts, in
    LIGGGHTS' order of operations, without validation (``factor`` is c,
    :data:`ROLLING_INERTIA_FACTOR` of the dimension); :func:`wall_inputs` returns it."""
    return factor * mass * radius * radius


# --- validation at the boundary -------------------------------------------------


def _inertia_factor(dimension: int) -> float:
    try:
        return ROLLING_INERTIA_FACTOR[dimension]
    except KeyError:
        raise InputError(f"`dimension` must be 2 or 3, got {dimension!r}") from None


class Epsd3(RollingLaw):
    """``rolling_friction epsd3`` as a sub-model: :func:`epsd3` with its tables and history.

    Only contacts of type pairs with ``rmu != 0`` reach the kernel (the others have a zero
    torque and history), and without any ``eta_r != 0`` the kernel runs without its dashpot.
    """

    keyword: ClassVar[str] = "epsd3"
    requires: ClassVar[tuple[Requirement, ...]] = (
        Requirement("coefficientRollingFriction", "peratomtypepair", "rolling_model epsd3"),
        Requirement("coefficientRollingViscousDamping", "peratomtypepair",
                    "rolling_model epsd3"),
        Requirement(LIGGGHTS_ROLLING_STIFFNESS, "scalar", "rolling_model epsd3"),
    )
    table_names: ClassVar[tuple[str, ...]] = ("rmu", "eta_r", "k_fac")
    history_width: ClassVar[int] = 3  # the spring torque M_k (3 doubles)
    honours: ClassVar[frozenset[str]] = frozenset(
        {"torsion_torque", "capped_rolling_damping", "rolling_damping_factor"})
    frame_history: ClassVar[bool] = True  # M_k is a vector in the global frame

    @classmethod
    def tables(cls, source: MaterialSource) -> dict[str, NDArray[np.float64] | float]:
        """rmu and eta_r of each type pair and the stiffness prefactor."""
        return {"rmu": source.pair_table("coefficientRollingFriction"),
                "eta_r": source.pair_table("coefficientRollingViscousDamping"),
                "k_fac": source.rolling_stiffness()}

    def torque(self, c: Contacts, normal: NormalResult, per_pair: PerPair, tables: Tables,
               options: Options, hist: NDArray[np.float64], *, dt: float,
               update_history: bool) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """:func:`epsd3` of the contacts ``c`` whose type pair has rolling friction."""
        m = c.w.shape[1]
        which = tables.rolling_pairs
        idx = dead = None
        rmu = per_pair("rmu")
        if which == "some":
            live = rmu != 0.0
            idx = np.flatnonzero(live)
            if idx.size == m:
                idx = None
            elif idx.size == 0:
                which = "none"
            elif 2 * idx.size > m:  # mostly live (an ensemble with few rmu = 0 replicas):
                dead, idx = np.flatnonzero(~live), None  # all through the kernel, then zeroed
        dtype = tables.dtype
        if which == "none":
            if update_history:
                hist[...] = 0.0  # what the kernel leaves with rmu = 0
            return np.zeros((3, m), dtype), np.zeros(m, dtype=bool)
        eta_r = per_pair("eta_r") if tables.damped else None
        k_fac = scalar_table(tables, "k_fac", per_pair)  # per contact in some ensembles
        kn, fn, r_eff, i_r, w, en = normal.kn, normal.fn, c.r_eff, c.i_r, c.w, c.en
        if idx is not None:
            kn, fn, r_eff, i_r, rmu = (a.take(idx) for a in (kn, fn, r_eff, i_r, rmu))
            eta_r = None if eta_r is None else eta_r.take(idx)
            k_fac = k_fac if np.ndim(k_fac) == 0 else k_fac.take(idx)
            w, en, sub = (np.take(a, idx, axis=1) for a in (w, en, hist))
        else:
            sub = hist
        sub = sub.astype(dtype, copy=False)  # a float32 copy of a float64 history
        # the stepper built these arrays in the tables' precision: the kernel without its
        # boundary checks (epsd3(..., check_finite=False) gives the same bits)
        scalars = {"kn": kn, "fn": fn, "r_eff": r_eff, "i_r": i_r, "rmu": rmu}
        if eta_r is not None:
            scalars["eta_r"] = eta_r
        n = w.shape[1]
        res = RollingResult(np.empty((3, n), dtype), sub, np.empty(n, dtype=bool))
        _evaluate(Batch({"w": w, "en": en, "m_hist": sub}, scalars, n), res,
                  k_fac=k_fac, dt=dt, torsion_torque=options.torsion_torque,
                  update_history=update_history, cap_damping=options.capped_rolling_damping,
                  damping_factor=options.rolling_damping_factor,
                  clamp_negative="rmu" in tables.negative and bool(np.min(rmu) < 0.0))
        if idx is None:
            if sub is not hist:
                hist[...] = sub
            if dead is not None:  # the values of the gathered evaluation, to the bit
                res.torque[:, dead] = 0.0
                res.capped[dead] = False
                if update_history:
                    hist[:, dead] = 0.0
            return res.torque, res.capped
        hist[:, idx] = sub
        if update_history:
            hist[:, np.flatnonzero(~live)] = 0.0
        torque, capped = np.zeros((3, m), dtype), np.zeros(m, dtype=bool)
        torque[:, idx] = res.torque
        capped[idx] = res.capped
        return torque, capped

    def stiffness(self, normal: NormalResult, r_eff: NDArray[np.float64],
                  i_r: NDArray[np.float64], per_pair: PerPair, tables: Tables
                  ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``k_r`` (:func:`rolling_stiffness`) and ``C_r = eta_r 2 sqrt(I_r k_r)``."""
        with np.errstate(over="ignore", invalid="ignore"):  # rmu > 1e155: kr is inf
            kr = rolling_stiffness(scalar_table(tables, "k_fac", per_pair), normal.kn,
                                   per_pair("rmu"), r_eff)
            c_r = per_pair("eta_r") * 2.0 * np.sqrt(i_r * kr)
        return kr, c_r


#: The stiffness prefactor ``rolling_friction epsd`` hard-codes (``src/rolling_model_epsd.h``:
#: ``kr = 2.25*kn*rmu*rmu*reff*reff``); it reads no ``rollingStiffness``.
EPSD_STIFFNESS = 2.25


class Epsd(Epsd3):
    """``rolling_friction epsd``: :class:`Epsd3` with the prefactor fixed at 2.25.

    LIGGGHTS 3.8.0's ``src/rolling_model_epsd.h`` is epsd3's algorithm (history, cap,
    dashpot switched off at full mobilisation, ``torsionTorque``) with ``k_r = 2.25 k_n rmu^2
    R_r^2``: with ``rollingStiffness 2.25`` the two give identical bits (spec 5.5).
    """

    keyword: ClassVar[str] = "epsd"
    requires: ClassVar[tuple[Requirement, ...]] = (
        Requirement("coefficientRollingFriction", "peratomtypepair", "rolling_model epsd"),
        Requirement("coefficientRollingViscousDamping", "peratomtypepair", "rolling_model epsd"),
    )

    @classmethod
    def tables(cls, source: MaterialSource) -> dict[str, NDArray[np.float64] | float]:
        """rmu and eta_r of each type pair, and the fixed prefactor :data:`EPSD_STIFFNESS`."""
        return {"rmu": source.pair_table("coefficientRollingFriction"),
                "eta_r": source.pair_table("coefficientRollingViscousDamping"),
                "k_fac": EPSD_STIFFNESS}
