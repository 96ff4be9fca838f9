"""Normal contact laws ``model hertz`` and ``model hooke`` of LIGGGHTS.

They provide what the rolling model reads from the normal model: the signed
normal force ``fn`` (including its damping part) and the stiffness ``kn``, plus
the tangential stiffness and the damping coefficients. Every formula follows
``src/normal_model_hertz.h`` and ``src/normal_model_hooke.h`` of
LIGGGHTS-PUBLIC operation for operation (spec sections 3.2 and 3.3).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import reduce
from typing import ClassVar, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, DTypeLike, NDArray

from epsd3 import libm
from epsd3.laws.base import (
    Contacts,
    MaterialSource,
    NormalLaw,
    Options,
    PerPair,
    Requirement,
    Tables,
    scalar_table,
)
from epsd3.laws.common import float_dtype, overflow_error
from epsd3.validate import finite_float, nonfinite, require_finite, require_positive

__all__ = ["Hertz", "Hooke", "NormalResult", "hertz", "hooke"]

#: The constant LIGGGHTS writes out as ``sqrtFiveOverSix``.
SQRT_FIVE_OVER_SIX = 0.91287092917527685576161630466800355658790782499663875

#: Ratio kt/kn of ``model hooke ktToKnUser on`` (LIGGGHTS' literal for 2/7).
KT_TO_KN = 0.285714286


class NormalResult(NamedTuple):
    """Per-contact output of a normal model, each of shape (m,).

    Attributes
    ----------
    fn : ndarray
        Signed normal force in N, ``kn*delta - gamman*vn`` (positive repulsive,
        negative when the dashpot pulls at the end of a collision).
    kn : ndarray
        Normal stiffness in N/m (Hertz: the secant ``4/3 Y* sqrt(R* delta)``).
    kt : ndarray
        Tangential stiffness in N/m.
    gamman : ndarray
        Normal damping coefficient in kg/s.
    gammat : ndarray
        Tangential damping coefficient in kg/s (0 with ``tangential_damping off``).
    """

    fn: NDArray[np.float64]
    kn: NDArray[np.float64]
    kt: NDArray[np.float64]
    gamman: NDArray[np.float64]
    gammat: NDArray[np.float64]


def hertz(
    overlap: ArrayLike,
    vn: ArrayLike,
    r_eff: ArrayLike,
    m_eff: ArrayLike,
    y_eff: ArrayLike,
    g_eff: ArrayLike,
    beta: ArrayLike,
    *,
    tangential_damping: bool = True,
    limit_force: bool = False,
    dtype: DTypeLike = np.float64,
    check_finite: bool = True,
) -> NormalResult:
    r"""Hertz-Mindlin normal contact (``model hertz``).

    Parameters
    ----------
    overlap : array_like, shape (m,)
        Overlap :math:`\delta \ge 0` in m.
    vn : array_like, shape (m,)
        Normal relative velocity :math:`(v_i - v_j)\cdot e_n` in m/s (negative
        when approaching).
    r_eff : array_like, shape (m,)
        Effective radius :math:`R^*` in m (:math:`R_i` for a wall).
    m_eff : array_like, shape (m,)
        Effective mass :math:`m^*` in kg (the particle mass for a wall).
    y_eff, g_eff : array_like, shape (m,)
        Effective Young's and shear moduli :math:`Y^* > 0, G^* \ge 0` in Pa.
    beta : array_like, shape (m,)
        :math:`\beta = \ln e / \sqrt{\ln^2 e + \pi^2} \le 0`.
    tangential_damping : bool, default True
        LIGGGHTS ``tangential_damping``; off gives ``gammat = 0``.
    limit_force : bool, default False
        LIGGGHTS ``limitForce on``: a tensile ``fn`` is set to 0.
    dtype : {float64, float32}, default float64
        The precision of the arithmetic and the results (float32 is not LIGGGHTS;
        see :func:`epsd3.laws.rolling.epsd3`).
    check_finite : bool, default True
        Refuse non-finite inputs, a negative overlap or ``g_eff`` and non-positive
        ``r_eff``, ``m_eff``, ``y_eff``, naming the argument and the first contacts,
        and results that overflow to NaN or inf from finite inputs (without a NumPy
        warning). A stepper that built the inputs itself passes False (the results
        are then not checked, and an overflow warns as NumPy does).

    Returns
    -------
    NormalResult

    Raises
    ------
    InputError
        With ``check_finite``: if an input is NaN or inf, if ``overlap`` or ``g_eff``
        is negative (a negative ``g_eff`` makes ``gammat`` NaN), if ``r_eff``,
        ``m_eff`` or ``y_eff`` is not positive, or if finite inputs overflow a result (for
        example ``y_eff sqrt(r_eff overlap)`` beyond 1.8e308): the message names the
        contact, the result and the inputs it is made of.

    Notes
    -----
    With :math:`s = \sqrt{R^*\delta}`: :math:`S_n = 2Y^*s`, :math:`S_t = 8G^*s`,
    :math:`k_n = \tfrac43 Y^* s`, :math:`k_t = S_t`,
    :math:`\gamma_n = -2\sqrt{5/6}\,\beta\sqrt{S_n m^*}`,
    :math:`\gamma_t = -2\sqrt{5/6}\,\beta\sqrt{S_t m^*}`,
    :math:`F_n = k_n\delta - \gamma_n v_n` (units si or cgs: ``nktv2p = 1``).
    """
    delta, vn_, r, m, y, g, b = _arrays(dtype, overlap, vn, r_eff, m_eff, y_eff, g_eff, beta)
    if check_finite:
        _validate(delta, positive=dict(r_eff=r, m_eff=m, y_eff=y), g_eff=g, vn=vn_, beta=b)
    return _evaluate("hertz", lambda: _hertz(delta, vn_, r, m, y, g, b, tangential_damping,
                                             limit_force), _HERTZ_FORMULAS, check_finite)


def _hertz(delta: np.ndarray, vn: np.ndarray, r: np.ndarray, m: np.ndarray, y: np.ndarray,
           g: np.ndarray, b: np.ndarray, tangential_damping: bool, limit_force: bool
           ) -> NormalResult:
    """The formulas of :func:`hertz` on arrays of one precision, unchecked: the one
    evaluation behind the public function and the stepper's trusted call (:meth:`Hertz.force`)."""
    s = np.sqrt(r * delta)
    sn = 2.0 * y * s
    st = 8.0 * g * s
    kn = 4.0 / 3.0 * y * s
    c = -2.0 * SQRT_FIVE_OVER_SIX * b
    gamman = c * np.sqrt(sn * m)
    gammat = c * np.sqrt(st * m) if tangential_damping else np.zeros_like(gamman)
    return NormalResult(_force(kn, delta, gamman, vn, limit_force), kn, st, gamman, gammat)


def hooke(
    overlap: ArrayLike,
    vn: ArrayLike,
    r_eff: ArrayLike,
    m_eff: ArrayLike,
    y_eff: ArrayLike,
    log_e: ArrayLike,
    *,
    characteristic_velocity: float | ArrayLike,
    tangential_damping: bool = True,
    limit_force: bool = False,
    kt_to_kn: bool = False,
    dtype: DTypeLike = np.float64,
    check_finite: bool = True,
) -> NormalResult:
    r"""Linear spring-dashpot normal contact (``model hooke``).

    Parameters
    ----------
    overlap, vn, r_eff, m_eff, y_eff : array_like, shape (m,)
        As for :func:`hertz`.
    log_e : array_like, shape (m,)
        :math:`\ln e` of the coefficient of restitution of the type pair.
    characteristic_velocity : float or array_like, shape (m,)
        The scalar property ``characteristicVelocity`` V in m/s (per contact in an
        ensemble whose replicas differ in it: the same bits per contact).
    tangential_damping, limit_force : bool
        As for :func:`hertz`.
    kt_to_kn : bool, default False
        LIGGGHTS ``ktToKnUser on``: ``kt = 0.285714286 kn`` instead of ``kt = kn``.
    dtype : {float64, float32}, default float64
        As for :func:`hertz`.
    check_finite : bool, default True
        As for :func:`hertz` (``log_e`` must be finite, there is no ``g_eff``).

    Returns
    -------
    NormalResult

    Raises
    ------
    InputError
        If ``characteristic_velocity`` is not finite (always checked); with
        ``check_finite`` as for :func:`hertz` (for example ``log_e`` of 1e200 makes
        ``gamman`` NaN).

    Notes
    -----
    :math:`k_n = \tfrac{16}{15}\sqrt{R^*}\,Y^*
    \left(\frac{15 m^* V^2}{16\sqrt{R^*}Y^*}\right)^{1/5}` (independent of
    :math:`\delta`), :math:`\gamma_n = \sqrt{4 m^* k_n \ln^2 e/(\ln^2 e + \pi^2)}`,
    :math:`\gamma_t = \gamma_n`, :math:`F_n = k_n\delta - \gamma_n v_n`.
    The ``viscous on`` variant is not implemented.
    """
    delta, vn_, r, m, y, le = _arrays(dtype, overlap, vn, r_eff, m_eff, y_eff, log_e)
    if check_finite:
        _validate(delta, positive=dict(r_eff=r, m_eff=m, y_eff=y), vn=vn_, log_e=le)
    if np.ndim(characteristic_velocity) == 0:
        v = finite_float("characteristic_velocity", characteristic_velocity)
    else:  # one per contact: an ensemble whose replicas differ in it
        (v,) = _arrays(dtype, characteristic_velocity)
        require_finite("characteristic_velocity", v)
    return _evaluate("hooke", lambda: _hooke(delta, vn_, r, m, y, le, v, tangential_damping,
                                             limit_force, kt_to_kn), _HOOKE_FORMULAS,
                     check_finite)


def _hooke(delta: np.ndarray, vn: np.ndarray, r: np.ndarray, m: np.ndarray, y: np.ndarray,
           le: np.ndarray, v: float | np.ndarray, tangential_damping: bool, limit_force: bool,
           kt_to_kn: bool) -> NormalResult:
    """The formulas of :func:`hooke` on arrays of one precision, unchecked: the one
    evaluation behind the public function and the stepper's trusted call (:meth:`Hooke.force`)."""
    sq = np.sqrt(r)
    base = 15.0 * m * v * v / (16.0 * sq * y)
    # C's pow, as LIGGGHTS (NumPy's float64 power differs in the last bit on AVX-512 CPUs);
    # float32, an epsd3 option, keeps NumPy's powf
    root = libm.pow(base, 0.2) if base.dtype == np.float64 else np.power(base, 0.2)
    kn = 16.0 / 15.0 * sq * y * root
    kt = kn * KT_TO_KN if kt_to_kn else kn.copy()
    le2 = le * le
    gamman = np.sqrt(4.0 * m * kn * le2 / (le2 + math.pi * math.pi))
    gammat = gamman.copy() if tangential_damping else np.zeros_like(gamman)
    return NormalResult(_force(kn, delta, gamman, vn, limit_force), kn, kt, gamman, gammat)


#: Each result of a law with the inputs it is made of, in the order of evaluation (the
#: overflow message names the first that is not finite).
_HERTZ_FORMULAS = {
    "kn": "kn = 4/3 y_eff sqrt(r_eff overlap) (`y_eff`, `r_eff`, `overlap`)",
    "kt": "kt = 8 g_eff sqrt(r_eff overlap) (`g_eff`, `r_eff`, `overlap`)",
    "gamman": "gamman = -2 sqrt(5/6) beta sqrt(2 y_eff sqrt(r_eff overlap) m_eff) (`beta`, "
              "`m_eff` and those of kn)",
    "gammat": "gammat = -2 sqrt(5/6) beta sqrt(kt m_eff) (`beta`, `m_eff` and those of kt)",
    "fn": "fn = kn overlap - gamman vn (`overlap`, `vn` and those of kn, gamman)",
}
_HOOKE_FORMULAS = {
    "kn": "kn = 16/15 sqrt(r_eff) y_eff (15 m_eff V^2 / (16 sqrt(r_eff) y_eff))^(1/5) "
          "(`r_eff`, `y_eff`, `m_eff`, `characteristic_velocity`)",
    "gamman": "gamman = sqrt(4 m_eff kn ln^2 e / (ln^2 e + pi^2)) (`m_eff`, `log_e` and those "
              "of kn)",
    "fn": "fn = kn overlap - gamman vn (`overlap`, `vn` and those of kn, gamman)",
}


def _arrays(dtype: DTypeLike, *inputs: ArrayLike) -> tuple[np.ndarray, ...]:
    """The inputs of a law as arrays of its precision ``dtype`` (float64 or float32)."""
    t = float_dtype(dtype)
    return tuple(np.asarray(a, dtype=t) for a in inputs)


def _force(kn: np.ndarray, delta: np.ndarray, gamman: np.ndarray, vn: np.ndarray,
           limit_force: bool) -> np.ndarray:
    """The signed normal force ``kn delta - gamman vn`` in N, in LIGGGHTS' order of
    operations; with ``limit_force`` a tensile force is set to 0."""
    fn = -gamman * vn + kn * delta
    if limit_force:  # in place, unless every input was a scalar (fn a NumPy scalar)
        fn = np.maximum(fn, 0.0, out=fn if isinstance(fn, np.ndarray) else None)
    return fn


def _evaluate(law: str, evaluate: Callable[[], NormalResult], formulas: dict[str, str],
              check_finite: bool) -> NormalResult:
    """``evaluate()``; with ``check_finite`` without floating-point warnings, refusing
    results that are not finite (all inputs were checked finite before)."""
    if not check_finite:
        return evaluate()
    with np.errstate(all="ignore"):
        res = evaluate()
    fields = np.broadcast_arrays(*res)
    bad = reduce(np.union1d, (nonfinite(f.ravel()) for f in fields))
    if bad.size:
        k = int(bad[0])
        flat = dict(zip(NormalResult._fields, (f.ravel()[k] for f in fields), strict=True))
        raise overflow_error(law, bad, [(text, flat[name]) for name, text in formulas.items()],
                             formulas["fn"], fields[0].dtype)
    return res


def _validate(overlap: np.ndarray, *, positive: dict[str, np.ndarray],
              g_eff: np.ndarray | None = None, **finite: np.ndarray) -> None:
    """Finite inputs; ``overlap >= 0`` and ``g_eff >= 0``; the ``positive`` ones positive."""
    fix = ("pass positive effective radii and masses, and the moduli of "
           "reg.youngs_effective() and reg.shear_effective()")
    require_positive(overlap=overlap, at_least=0.0)
    require_positive(**positive, fix=fix)
    if g_eff is not None:
        require_positive(g_eff=g_eff, at_least=0.0, fix=fix)
    for name, a in finite.items():
        require_finite(name, a)


def _elastic(caller: str) -> tuple[Requirement, Requirement]:
    """Young's modulus and Poisson's ratio per atom type, looked up first by both laws."""
    return (Requirement("youngsModulus", "peratomtype", caller),
            Requirement("poissonsRatio", "peratomtype", caller))


class Hertz(NormalLaw):
    """``model hertz`` as a sub-model: :func:`hertz` with the tables it reads."""

    keyword: ClassVar[str] = "hertz"
    requires: ClassVar[tuple[Requirement, ...]] = (
        *_elastic("model hertz"),
        Requirement("coefficientRestitution", "peratomtypepair", "model hertz"),
    )
    table_names: ClassVar[tuple[str, ...]] = ("y_eff", "g_eff", "beta")
    honours: ClassVar[frozenset[str]] = frozenset({"tangential_damping", "limit_force"})
    stress_strain_exponent: ClassVar[float] = 1.5  # Fn ~ delta^1.5 (stressStrainExponent)

    @classmethod
    def tables(cls, source: MaterialSource) -> dict[str, NDArray[np.float64] | float]:
        """Y*, G* and beta of each type pair (``src/normal_model_hertz.h``)."""
        return {"y_eff": source.youngs_effective(), "g_eff": source.shear_effective(),
                "beta": source.beta()}

    def force(self, c: Contacts, per_pair: PerPair, tables: Tables, options: Options, *,
              dtype: DTypeLike, check_finite: bool = False) -> NormalResult:
        """:func:`hertz` of the contacts ``c``; unchecked (the stepper's arrays, in the
        tables' precision ``dtype``) unless ``check_finite``."""
        y, g, b = per_pair("y_eff"), per_pair("g_eff"), per_pair("beta")
        if not check_finite:
            return _hertz(c.overlap, c.vn, c.r_eff, c.m_eff, y, g, b,
                          options.tangential_damping, options.limit_force)
        return hertz(c.overlap, c.vn, c.r_eff, c.m_eff, y, g, b,
                     tangential_damping=options.tangential_damping,
                     limit_force=options.limit_force, dtype=dtype, check_finite=True)

    def slope(self, result: NormalResult) -> NDArray[np.float64]:
        """``dFn/d(delta) = 2 Y* sqrt(R* delta) = 1.5 k_n``, LIGGGHTS' ``Sn``."""
        return 1.5 * result.kn

    def impact_overlap(self, m_eff: NDArray[np.float64], r_eff: NDArray[np.float64],
                       per_pair: PerPair, tables: Tables, speed: float) -> NDArray[np.float64]:
        """``(15 m* v^2 / (16 Y* sqrt(R*)))^(2/5)``, the elastic Hertz impact."""
        y = per_pair("y_eff")
        return (15.0 * m_eff * speed * speed / (16.0 * y * np.sqrt(r_eff))) ** 0.4


class Hooke(NormalLaw):
    """``model hooke`` as a sub-model: :func:`hooke` with the tables it reads.

    LIGGGHTS asks for coefficientRestitution under the caller name ``model hooke viscous``
    even without ``viscous on``.
    """

    keyword: ClassVar[str] = "hooke"
    requires: ClassVar[tuple[Requirement, ...]] = (
        *_elastic("model hooke"),
        Requirement("characteristicVelocity", "scalar", "model hooke"),
        Requirement("coefficientRestitution", "peratomtypepair", "model hooke viscous"),
    )
    table_names: ClassVar[tuple[str, ...]] = ("y_eff", "log_e", "characteristic_velocity")
    honours: ClassVar[frozenset[str]] = frozenset({"tangential_damping", "limit_force"})

    @classmethod
    def tables(cls, source: MaterialSource) -> dict[str, NDArray[np.float64] | float]:
        """Y*, ln e of each type pair and the characteristic velocity
        (``src/normal_model_hooke.h``)."""
        e = source.pair_table("coefficientRestitution")
        log_e = np.array([math.log(v) for v in e.ravel()]).reshape(e.shape)
        return {"y_eff": source.youngs_effective(), "log_e": log_e,
                "characteristic_velocity": source.scalar("characteristicVelocity")}

    def force(self, c: Contacts, per_pair: PerPair, tables: Tables, options: Options, *,
              dtype: DTypeLike, check_finite: bool = False) -> NormalResult:
        """:func:`hooke` of the contacts ``c``; unchecked (the stepper's arrays, in the
        tables' precision ``dtype``) unless ``check_finite``."""
        y, le = per_pair("y_eff"), per_pair("log_e")
        v = scalar_table(tables, "characteristic_velocity", per_pair)
        if not check_finite:
            return _hooke(c.overlap, c.vn, c.r_eff, c.m_eff, y, le, v,
                          options.tangential_damping, options.limit_force, False)
        return hooke(c.overlap, c.vn, c.r_eff, c.m_eff, y, le, characteristic_velocity=v,
                     tangential_damping=options.tangential_damping,
                     limit_force=options.limit_force, dtype=dtype, check_finite=True)

    def impact_overlap(self, m_eff: NDArray[np.float64], r_eff: NDArray[np.float64],
                       per_pair: PerPair, tables: Tables, speed: float) -> NDArray[np.float64]:
        """``v sqrt(m* / k_n)``, the linear spring's impact."""
        kn = hooke(0.0, 0.0, r_eff, m_eff, per_pair("y_eff"), per_pair("log_e"),
                   characteristic_velocity=scalar_table(tables, "characteristic_velocity",
                                                        per_pair)).kn
        return speed * np.sqrt(m_eff / kn)
