"""Hypothesis strategies for the inputs of epsd3's laws, registries and small scenes.

Property-test your own rolling-resistance code against :func:`epsd3.epsd3` and the stepper
with the inputs this project tests itself with (its test suite imports them from here):

- :func:`rolling_batches`: whole contact batches of ``rolling_friction epsd3`` built from
  particles (radii, masses, spins, normals, overlaps, Hertz or Hooke normal forces) with
  stored histories below, at and beyond the cap, as a :class:`RollingBatch`; the
  conformance suite (:mod:`epsd3.conformance`) draws from it;
- per-contact dictionaries of the kernels' arguments with their edge cases forced now and
  then: :func:`rolling_contact` (ordinary ranges), :func:`extreme_rolling_contact` (every
  extreme of the kernels' range), :func:`rolling_model_contact` (``epsd2`` and ``cdt``),
  :func:`tangential_contact` and :func:`tangential_batches` (``tangential history``);
- :func:`material_registries`: a :class:`~epsd3.PropertyRegistry` of n types whose tables
  LIGGGHTS 3.8.0 accepts for ``hertz``/``hooke``, ``history`` and ``epsd3`` (SI checks of
  ``liggghts_contact_spec.md`` 9.3, their bounds included); :func:`property_registries`:
  any ``fix property/global`` tables (of any style, not only valid materials);
- :func:`scenes`: a :class:`~epsd3.Simulation` of one or a few spheres on a plane or a
  pair; :func:`sphere_on_plane_parameters`: the initial motion and coefficients of one
  sphere on a plane, as keyword arguments.

Vectors of a per-contact dictionary are 3-tuples of floats, scalars floats; the arrays of a
:class:`RollingBatch` are laid out as the kernels take them, ``(3, m)`` and ``(m,)``.
Importing this module imports hypothesis (``import epsd3`` does not).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from hypothesis import strategies as st
from numpy.typing import NDArray

from epsd3.dem.fixes import Gravity
from epsd3.dem.model import ContactModel
from epsd3.dem.particles import Particles
from epsd3.dem.simulation import Simulation
from epsd3.dem.walls import PlaneWall
from epsd3.laws.normal import hertz, hooke
from epsd3.laws.rolling import LIGGGHTS_ROLLING_STIFFNESS, pair_inputs
from epsd3.material.mixing import beta, shear_effective, youngs_effective
from epsd3.material.properties import PropertyRegistry

__all__ = [
    "EXTREME_ETA_R",
    "EXTREME_RMU",
    "HISTORIES",
    "ROLLING_KINDS",
    "ROTATIONS",
    "TANGENTIAL_KINDS",
    "RollingBatch",
    "extreme_rolling_contact",
    "log_uniform",
    "material_registries",
    "property_registries",
    "rolling_batches",
    "rolling_contact",
    "rolling_model_contact",
    "scenes",
    "sphere_on_plane_parameters",
    "tangential_batches",
    "tangential_contact",
    "unit_vectors",
]

#: The extremes of the rolling coefficients the kernels are tested at (issue 4).
EXTREME_RMU = (0.0, 1e-8, 1.0, 10.0)
EXTREME_ETA_R = (0.0, 1.0, 10.0)

_G = 9.81  # m/s^2, the gravity of the scenes (LIGGGHTS reference runs)


def log_uniform(lo: float, hi: float) -> st.SearchStrategy[float]:
    """Floats ``10**u`` with ``u`` uniform in ``[log10 lo, log10 hi]`` (``0 < lo < hi``),
    within ``[lo, hi]`` (``10**log10(lo)`` may round an ulp below ``lo``: a LIGGGHTS bound)."""
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda e: min(max(10.0**e, lo), hi))


def unit_vectors() -> st.SearchStrategy[tuple[float, float, float]]:
    """Unit 3-vectors (contact normals): a direction of norm above 1e-3, normalised."""
    return st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda v: math.hypot(*v) > 1e-3).map(
        lambda v: tuple(c / math.hypot(*v) for c in v))


def _vec(lo: float, hi: float) -> st.SearchStrategy[tuple[float, float, float]]:
    return st.tuples(*[st.floats(lo, hi)] * 3)


# ------------------------------------------------------------------ per-contact dictionaries
#: The edge cases :func:`rolling_contact` forces.
ROLLING_KINDS = ("generic", "zero_w", "parallel_w", "fn_zero", "rmu_zero", "at_cap", "tensile",
                 "eta_zero", "huge_w", "zero_all")


@st.composite
def rolling_contact(draw: st.DrawFn) -> dict:
    """One contact's arguments of :func:`epsd3.epsd3` in ordinary ranges, with an edge case
    of ``liggghts_contact_spec.md`` 5.3 forced now and then (one of :data:`ROLLING_KINDS`).

    Returns
    -------
    dict
        ``w`` (rad/s), ``en``, ``m_hist`` (N m) as 3-tuples; ``kn`` (N/m), ``fn`` (N),
        ``r_eff`` (m), ``i_r`` (kg m^2), ``rmu``, ``eta_r`` as floats.
    """
    unit, vec = unit_vectors(), _vec(-1e3, 1e3)
    kind = draw(st.sampled_from(ROLLING_KINDS))
    en = draw(unit)
    c = {
        "w": draw(vec), "en": en, "m_hist": draw(_vec(-1e-3, 1e-3)),
        "kn": draw(st.floats(1.0, 1e6)), "fn": draw(st.floats(-10, 100)),
        "r_eff": draw(st.floats(1e-4, 0.1)), "i_r": draw(st.floats(1e-12, 1e-3)),
        "rmu": draw(st.floats(0, 1)), "eta_r": draw(st.floats(0, 2)),
    }
    if kind == "zero_w":
        c["w"] = (0.0, 0.0, 0.0)
    elif kind == "parallel_w":
        s = draw(st.floats(-1e3, 1e3))
        c["w"] = tuple(s * e for e in en)
    elif kind == "fn_zero":
        c["fn"] = 0.0
    elif kind == "rmu_zero":
        c["rmu"] = 0.0
    elif kind == "at_cap":  # stored torque exactly at the cap, no rotation
        c["w"] = (0.0, 0.0, 0.0)
        cap = abs(c["fn"]) * c["r_eff"] * c["rmu"]
        n = math.hypot(*c["m_hist"]) or 1.0
        c["m_hist"] = tuple(h / n * cap for h in c["m_hist"])
    elif kind == "tensile":
        c["fn"] = -abs(c["fn"])
    elif kind == "eta_zero":
        c["eta_r"] = 0.0
    elif kind == "huge_w":
        c["w"] = tuple(1e6 * x for x in draw(unit))
    elif kind == "zero_all":
        c.update(w=(0.0, 0.0, 0.0), m_hist=(0.0, 0.0, 0.0), fn=0.0, rmu=0.0)
    return c


@st.composite
def extreme_rolling_contact(draw: st.DrawFn) -> dict:
    """A pair contact with every quantity drawn from the extremes of the kernels' range,
    built by the kernels themselves (:func:`~epsd3.pair_inputs`, ``hertz`` or ``hooke``),
    then forced to an edge case.

    Radius ratios up to 1e3, mass ratios up to 1e6, overlaps 1e-12 R* to 0.1 R*, rotations
    parallel to the normal, zero, 1e6 rad/s or subnormal, ``fn`` zero, subnormal, tiny or
    tensile, ``rmu`` of :data:`EXTREME_RMU` or 1e-8 to 10, ``eta_r`` of
    :data:`EXTREME_ETA_R` or 0 to 10, stored torques zero, below, at and beyond the cap.

    Returns
    -------
    dict
        The keys of :func:`rolling_contact`, and for the tangential law ``kt`` (N/m),
        ``gammat`` (kg/s), ``vtr`` (m/s, 3-tuple), ``shear`` (m, 3-tuple), ``mu``.
    """
    ri = draw(log_uniform(1e-4, 1e-1))
    rj = ri * draw(st.sampled_from([1.0, 1e3, 1e-3]) | log_uniform(1e-3, 1e3))
    mi = draw(log_uniform(1e-9, 1.0))
    mj = mi * draw(st.sampled_from([1.0, 1e6, 1e-6]) | log_uniform(1e-6, 1e6))
    vec = _vec(-1e3, 1e3)
    om_i, om_j = draw(vec), draw(vec)
    geo = pair_inputs(np.array(om_i)[:, None], np.array(om_j)[:, None], ri, rj, mi, mj)
    r_eff, i_r = float(geo.r_eff[0]), float(geo.i_r[0])
    m_eff = mi * mj / (mi + mj)
    delta = r_eff * draw(st.sampled_from([1e-12, 0.1]) | log_uniform(1e-12, 0.1))
    vn = draw(st.floats(-10, 10))
    if draw(st.booleans()):
        normal = hertz(delta, vn, r_eff, m_eff, 5.5e6, 2.1e6, -draw(st.floats(0, 0.7)))
    else:
        normal = hooke(delta, vn, r_eff, m_eff, 5.5e6, -draw(st.floats(0, 3)),
                       characteristic_velocity=1.0)
    en = np.array(draw(st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda v: math.hypot(*v) > .1)))
    en /= np.linalg.norm(en)
    w = geo.w[:, 0]
    kind = draw(st.sampled_from(["as_is", "parallel", "zero", "huge", "subnormal"]))
    w = {"as_is": w, "parallel": draw(st.floats(-1e6, 1e6)) * en, "zero": np.zeros(3),
         "huge": 1e6 * w / max(np.linalg.norm(w), 1e-300),
         "subnormal": np.array([5e-324, -1e-320, 2e-310])}[kind]
    fn = float(normal.fn)
    fn = draw(st.sampled_from([fn, fn, 0.0, 5e-324, 1e-300, -abs(fn), -1e-300]))
    rmu = draw(st.sampled_from(EXTREME_RMU) | log_uniform(1e-8, 10))
    m_max = abs(fn) * r_eff * rmu
    hist_kind = draw(st.sampled_from(["zero", "below", "at_cap", "beyond"]))
    h_dir = np.cross(en, [0.6, 0.0, 0.8])
    h_dir = h_dir / max(np.linalg.norm(h_dir), 1e-300)
    hist = {"zero": np.zeros(3), "below": 0.5 * m_max * h_dir, "beyond": 4.0 * m_max * h_dir,
            "at_cap": np.array([m_max, 0.0, 0.0])}[hist_kind]
    return dict(w=tuple(w), en=tuple(en), m_hist=tuple(hist), kn=float(normal.kn), fn=fn,
                r_eff=r_eff, i_r=i_r, rmu=rmu,
                eta_r=draw(st.sampled_from(EXTREME_ETA_R) | st.floats(0, 10)),
                kt=float(normal.kt), gammat=float(normal.gammat), vtr=draw(vec),
                shear=draw(_vec(-1e-4, 1e-4)), mu=draw(st.floats(0, 1)))


@st.composite
def rolling_model_contact(draw: st.DrawFn) -> dict:
    """One contact's arguments of :func:`epsd3.epsd2` and :func:`epsd3.cdt`, with the edge
    cases their LIGGGHTS headers branch on (no rotation, pure torsion, ``rmu = 0``, a stored
    torque exactly at the cap) forced now and then.

    Returns
    -------
    dict
        ``w``, ``en``, ``m_hist`` (3-tuples); ``kn``, ``kt`` (N/m), ``overlap`` (m), ``fn``,
        ``r_eff``, ``rmu`` (floats).
    """
    en = draw(unit_vectors())
    c = {"w": draw(_vec(-1e3, 1e3)), "en": en, "m_hist": draw(_vec(-1e-3, 1e-3)),
         "kn": draw(st.floats(0.0, 1e6)), "kt": draw(st.floats(0.0, 1e6)),
         "overlap": draw(st.floats(0.0, 1e-3)), "fn": draw(st.floats(-10, 100)),
         "r_eff": draw(st.floats(1e-4, 0.1)), "rmu": draw(st.floats(0, 1))}
    kind = draw(st.sampled_from(["generic", "zero_w", "twist", "rmu_zero", "at_rest_cap"]))
    if kind == "zero_w":
        c["w"] = (0.0, 0.0, 0.0)
    elif kind == "twist":  # pure torsion: w along the normal
        s = draw(st.floats(-1e3, 1e3))
        c["w"] = tuple(s * e for e in en)
    elif kind == "rmu_zero":
        c["rmu"] = 0.0
    elif kind == "at_rest_cap":  # a stored torque exactly at the cap, no rotation
        c["w"] = (0.0, 0.0, 0.0)
        cap = abs(c["fn"]) * c["r_eff"] * c["rmu"]
        n = math.hypot(*c["m_hist"]) or 1.0
        c["m_hist"] = tuple(h / n * cap for h in c["m_hist"])
    return c


#: The edge cases :func:`tangential_contact` forces.
TANGENTIAL_KINDS = ("generic", "zero_shear", "zero_vtr", "vtr_normal", "fn_zero", "mu_zero",
                    "at_limit", "tensile", "kt_zero", "large", "mu_negative",
                    "kt_zero_mu_negative", "tiny_shear", "gammat_zero", "new_contact")


def _trial_shear(c: dict, update: bool, dt: float) -> tuple[float, float, float]:
    """The shear LIGGGHTS uses in this call (increment and projection when updated)."""
    s0, s1, s2 = c["shear"]
    if not update:
        return s0, s1, s2
    (v0, v1, v2), (e0, e1, e2) = c["vtr"], c["en"]
    s0, s1, s2 = s0 + v0 * dt, s1 + v1 * dt, s2 + v2 * dt
    d = s0 * e0 + s1 * e1 + s2 * e2
    return s0 - d * e0, s1 - d * e1, s2 - d * e2


@st.composite
def tangential_contact(draw: st.DrawFn, update: bool, dt: float = 1e-5) -> dict:
    """One contact's arguments of ``epsd3.laws.tangential.history``, with an edge case of
    ``liggghts_contact_spec.md`` 4 forced now and then (one of :data:`TANGENTIAL_KINDS`).

    Parameters
    ----------
    update : bool
        The ``update_history`` flag the contact will be evaluated with (the case "at the
        limit" puts ``kt |s|`` exactly at ``mu |Fn|`` for the shear of that call).
    dt : float, default 1e-5
        The time step in s the contact will be evaluated with.

    Returns
    -------
    dict
        ``shear`` (m), ``vtr`` (m/s), ``en`` as 3-tuples; ``kt`` (N/m), ``gammat`` (kg/s),
        ``fn`` (N), ``mu`` as floats.
    """
    unit = unit_vectors()
    axis = st.sampled_from([(1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, 1.0)])
    neg_mu = st.floats(-1, -1e-3)
    kind = draw(st.sampled_from(TANGENTIAL_KINDS))
    c = draw(st.fixed_dictionaries({
        "shear": _vec(-1e-4, 1e-4), "vtr": _vec(-10, 10), "en": st.one_of(unit, axis),
        "kt": st.floats(0, 1e7),
        "gammat": st.floats(0, 10), "fn": st.floats(-10, 100), "mu": st.floats(0, 1),
    }))
    en = c["en"]
    if kind == "zero_shear":
        c["shear"] = (0.0, 0.0, 0.0)
    elif kind == "zero_vtr":
        c["vtr"] = (0.0, 0.0, 0.0)
    elif kind == "vtr_normal":  # approach along the line of centres, no stored shear
        a = c["vtr"][0]
        c.update(vtr=tuple(a * e for e in en), shear=(0.0, 0.0, 0.0))
    elif kind == "fn_zero":
        c["fn"] = 0.0
    elif kind == "mu_zero":
        c["mu"] = 0.0
    elif kind == "at_limit":  # kt |s| exactly at mu |Fn| (sticks) or one ulp above it
        s = _trial_shear(c, update, dt)
        ft_shear = c["kt"] * math.sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2])
        below = draw(st.booleans())
        c.update(mu=1.0, fn=math.nextafter(ft_shear, 0.0) if below else ft_shear)
    elif kind == "tensile":
        c["fn"] = -abs(c["fn"])
    elif kind == "kt_zero":
        c["kt"] = 0.0
    elif kind == "large":
        c.update(draw(st.fixed_dictionaries({
            "kt": st.floats(1e7, 1e10), "gammat": st.floats(10, 1e4),
            "fn": st.floats(-1e6, 1e6), "vtr": _vec(-1e4, 1e4), "shear": _vec(-1.0, 1.0),
        })))
    elif kind == "mu_negative":  # LIGGGHTS accepts it: always sliding, reversed force
        # kt >= 1e-3 keeps the stored |s| = |mu Fn|/kt representable
        c.update(mu=draw(neg_mu), kt=1e-3 + c["kt"])
    elif kind == "kt_zero_mu_negative":  # LIGGGHTS: NaN; epsd3: Ft = 0, s kept
        c.update(kt=0.0, mu=draw(neg_mu), fn=0.1 + abs(c["fn"]))
    elif kind == "tiny_shear":  # squares underflow: |s| may be 0 for s != 0
        c.update(shear=tuple(1e-170 * x for x in en), vtr=(0.0, 0.0, 0.0),
                 mu=draw(st.sampled_from([-0.5, 0.0, 0.5])))
    elif kind == "gammat_zero":
        c["gammat"] = 0.0
    elif kind == "new_contact":
        c.update(shear=(0.0, 0.0, 0.0), vtr=(0.0, 0.0, 0.0))
    return c


_TANGENTIAL_LISTS = {u: st.lists(tangential_contact(u), min_size=0, max_size=40)
                     for u in (False, True)}


@st.composite
def tangential_batches(draw: st.DrawFn) -> tuple[list[dict], bool]:
    """Up to 40 :func:`tangential_contact` dictionaries and the ``update_history`` flag they
    are evaluated with (``dt = 1e-5`` s)."""
    update = draw(st.booleans())
    return draw(_TANGENTIAL_LISTS[update]), update


# ------------------------------------------------------------------ contact batches
#: The relative rotations :func:`rolling_batches` draws: ``omega_i - omega_j`` as drawn, its
#: tangential part only, a pure twist about the normal, none, and one so large (1e4 to 1e6
#: rad/s) that the contact is at full mobilisation at once.
ROTATIONS = ("spin", "tangential", "twist", "zero", "huge")
#: The stored histories :func:`rolling_batches` draws, against the cap ``M_max = |Fn| R* rmu``:
#: none (a new contact), half the cap, exactly the cap, four times the cap (a contact whose
#: normal force fell since the last step), and half the cap with a component along the
#: current normal (stored while the normal pointed elsewhere: LIGGGHTS never turns it).
HISTORIES = ("zero", "below", "at_cap", "beyond", "tilted")


@dataclass(frozen=True, repr=False)
class RollingBatch:
    """A batch of m particle-particle contacts of ``rolling_friction epsd3``.

    The first nine arrays are the arguments of :func:`epsd3.epsd3` in its order; the
    particles they were made from follow, for implementations that take other inputs.

    Attributes
    ----------
    w : ndarray, shape (3, m)
        Relative angular velocity ``omega_i - omega_j`` (or the drawn variant of
        :data:`ROTATIONS`) in rad/s.
    en : ndarray, shape (3, m)
        Unit contact normal, from j to i.
    m_hist : ndarray, shape (3, m)
        Stored spring torque in N m.
    kn, fn : ndarray, shape (m,)
        Normal stiffness (N/m) and signed normal force (N, damping included) of the normal
        law (``hertz`` or ``hooke``) at the overlap.
    r_eff, i_r : ndarray, shape (m,)
        Rolling radius ``R* = R_i R_j/(R_i + R_j)`` (m) and inertia ``I_r`` (kg m^2).
    rmu, eta_r : ndarray, shape (m,)
        ``coefficientRollingFriction`` and ``coefficientRollingViscousDamping``.
    k_fac : float
        ``rollingStiffness`` (>= 1, the SI bound of LIGGGHTS).
    dt : float
        Time step in s.
    omega_i, omega_j : ndarray, shape (3, m)
        The particles' angular velocities in rad/s (``w`` is their difference for the
        ``spin`` rotations).
    radius_i, radius_j, mass_i, mass_j : ndarray, shape (m,)
        Radii (m) and masses (kg).
    overlap : ndarray, shape (m,)
        Overlap in m.
    """

    w: NDArray[np.float64]
    en: NDArray[np.float64]
    m_hist: NDArray[np.float64]
    kn: NDArray[np.float64]
    fn: NDArray[np.float64]
    r_eff: NDArray[np.float64]
    i_r: NDArray[np.float64]
    rmu: NDArray[np.float64]
    eta_r: NDArray[np.float64]
    k_fac: float
    dt: float
    omega_i: NDArray[np.float64]
    omega_j: NDArray[np.float64]
    radius_i: NDArray[np.float64]
    radius_j: NDArray[np.float64]
    mass_i: NDArray[np.float64]
    mass_j: NDArray[np.float64]
    overlap: NDArray[np.float64]

    @property
    def m(self) -> int:
        """The number of contacts."""
        return self.w.shape[1]

    def __repr__(self) -> str:
        """One line (a failing test names the contact it is about with all its inputs)."""
        return f"RollingBatch(m={self.m}, k_fac={self.k_fac!r}, dt={self.dt!r})"

    def arguments(self) -> dict[str, NDArray[np.float64] | float]:
        """The keyword arguments of :func:`epsd3.epsd3` (without the flags), as copies."""
        names = ("w", "en", "m_hist", "kn", "fn", "r_eff", "i_r", "rmu", "eta_r")
        return {**{k: getattr(self, k).copy() for k in names}, "k_fac": self.k_fac,
                "dt": self.dt}

    def take(self, idx: NDArray[np.intp]) -> RollingBatch:
        """The contacts ``idx`` (an index array), in that order."""
        fields = {k: (v[..., idx] if isinstance(v, np.ndarray) else v)
                  for k, v in self.__dict__.items()}
        return RollingBatch(**fields)

    def replace(self, **arrays: NDArray[np.float64] | float) -> RollingBatch:
        """A copy with the given fields replaced (arrays of the same shapes)."""
        return RollingBatch(**{**self.__dict__, **arrays})


def _law_strategies() -> dict[str, st.SearchStrategy]:
    """What :func:`rolling_batches` draws per contact (plain numbers, the laws run per batch)."""
    bounded_y = st.sampled_from([5e6, 1e9]) | log_uniform(5e6, 1e9)
    return {
        "radius_i": log_uniform(1e-4, 1e-1),
        "ratio": st.sampled_from([1.0, 10.0, 0.1]) | log_uniform(1e-2, 1e2),
        "rho_i": log_uniform(500.0, 2e4), "rho_j": log_uniform(500.0, 2e4),
        "omega_i": _vec(-100, 100), "omega_j": _vec(-100, 100),
        "y_i": bounded_y, "y_j": bounded_y,
        "nu_i": st.floats(0.0, 0.5), "nu_j": st.floats(0.0, 0.5),
        "e": st.sampled_from([math.nextafter(0.05, 1.0), 1.0])
        | st.floats(0.05, 1.0, exclude_min=True),
        "overlap": log_uniform(1e-8, 1e-2), "vn": st.floats(-1.0, 1.0),
        "hertz": st.booleans(), "v_char": log_uniform(1e-2, 10.0),
        "en": unit_vectors(), "twist": st.floats(-100, 100), "huge": log_uniform(1e4, 1e6),
        "rmu": st.sampled_from(EXTREME_RMU) | st.floats(0.0, 1.0),
        "h_dir": unit_vectors(),
        "eta_r": st.sampled_from(EXTREME_ETA_R) | st.floats(0.0, 2.0),
    }


@st.composite
def rolling_batches(draw: st.DrawFn, *, min_size: int = 1, max_size: int = 20,
                    rotations: tuple[str, ...] = ROTATIONS,
                    histories: tuple[str, ...] = HISTORIES) -> RollingBatch:
    """Batches of particle-particle contacts of ``rolling_friction epsd3`` that LIGGGHTS
    3.8.0 could meet, built by epsd3's own laws from the particles.

    Per contact: radii 0.1 mm to 10 cm (ratios 1e-2 to 1e2), densities 500 to 2e4 kg/m^3,
    spins up to 100 rad/s per component, Young's moduli 5e6 to 1e9 Pa and Poisson ratios 0
    to 0.5 (the SI range of LIGGGHTS, bounds included), restitution in (0.05, 1] (its
    extremes included), overlaps 1e-8 to 1e-2 R*, normal velocities up to 1 m/s (so ``fn``
    may be tensile), ``hertz`` or ``hooke`` (``characteristicVelocity`` 1e-2 to 10 m/s),
    ``rmu`` of :data:`EXTREME_RMU` or 0 to 1, ``eta_r`` of :data:`EXTREME_ETA_R` or 0 to 2,
    a rotation of ``rotations`` and a history of ``histories``. Per batch: ``rollingStiffness``
    1 (the SI bound), 2.25 or 1 to 1e4, ``dt`` 1e-7 to 1e-4 s.

    Parameters
    ----------
    min_size, max_size : int
        The number of contacts.
    rotations : tuple of str, default :data:`ROTATIONS`
        The relative rotations to draw from.
    histories : tuple of str, default :data:`HISTORIES`
        The stored histories to draw from.

    Returns
    -------
    SearchStrategy[RollingBatch]
    """
    fields = {**_law_strategies(), "rotation": st.sampled_from(rotations),
              "history": st.sampled_from(histories)}
    contact = st.fixed_dictionaries(fields)
    cs = draw(st.lists(contact, min_size=min_size, max_size=max_size))
    k_fac = draw(st.sampled_from([1.0, 2.25]) | log_uniform(1.0, 1e4))
    dt = draw(log_uniform(1e-7, 1e-4))
    m = len(cs)
    d = {k: (np.array([c[k] for c in cs], float).reshape(m, 3).T if k in _VECTORS
             else np.array([c[k] for c in cs], dtype=object if k in _KINDS else float))
         for k in fields}  # (3, m) vectors, (m,) scalars
    ri, rj = d["radius_i"], d["radius_i"] * d["ratio"]
    mi, mj = (4.0 / 3.0 * math.pi * r**3 * rho for r, rho in ((ri, d["rho_i"]),
                                                              (rj, d["rho_j"])))
    geo = pair_inputs(d["omega_i"], d["omega_j"], ri, rj, mi, mj)
    m_eff = mi * mj / (mi + mj)
    overlap = geo.r_eff * d["overlap"]
    # the materials of i and j as types 1..m and m+1..2m: Y*, G*, beta of the pair (k, m + k)
    y, nu, pair = (np.concatenate([d["y_i"], d["y_j"]]), np.concatenate([d["nu_i"], d["nu_j"]]),
                   (np.arange(m), m + np.arange(m)))
    y_eff, g_eff = youngs_effective(y, nu)[pair], shear_effective(y, nu)[pair]
    by_hertz = hertz(overlap, d["vn"], geo.r_eff, m_eff, y_eff, g_eff, beta(d["e"][None, :])[0])
    by_hooke = hooke(overlap, d["vn"], geo.r_eff, m_eff, y_eff,
                     np.array([math.log(e) for e in d["e"]]), characteristic_velocity=d["v_char"])
    is_hertz = d["hertz"] > 0
    kn = np.where(is_hertz, by_hertz.kn, by_hooke.kn)
    fn = np.where(is_hertz, by_hertz.fn, by_hooke.fn)
    en = d["en"]
    tangential = geo.w - en * (geo.w * en).sum(axis=0)
    t_norm = np.maximum(np.linalg.norm(tangential, axis=0), 1e-300)
    w = np.choose(_codes(d["rotation"], ROTATIONS),
                  [geo.w, tangential, d["twist"] * en, np.zeros_like(en),
                   d["huge"] * tangential / t_norm])
    m_max = np.abs(fn) * geo.r_eff * d["rmu"]
    h_dir = np.cross(en, d["h_dir"], axis=0)  # a tangent direction; where the drawn one is
    axis = np.zeros_like(en)                   # along en, across en's smallest component
    axis[np.argmin(np.abs(en), axis=0), np.arange(m)] = 1.0
    flat = np.linalg.norm(h_dir, axis=0) < 1e-3
    h_dir[:, flat] = np.cross(en[:, flat], axis[:, flat], axis=0)
    h_dir /= np.maximum(np.linalg.norm(h_dir, axis=0), 1e-300)
    hist = np.choose(_codes(d["history"], HISTORIES),
                     [np.zeros_like(en), 0.5 * m_max * h_dir, m_max * h_dir, 4.0 * m_max * h_dir,
                      0.5 * m_max * (0.6 * h_dir + 0.8 * en)])
    return RollingBatch(w=w, en=en, m_hist=hist, kn=kn, fn=fn, r_eff=geo.r_eff, i_r=geo.i_r,
                        rmu=d["rmu"], eta_r=d["eta_r"], k_fac=k_fac, dt=dt,
                        omega_i=d["omega_i"], omega_j=d["omega_j"], radius_i=ri, radius_j=rj,
                        mass_i=mi, mass_j=mj, overlap=overlap)


_VECTORS = frozenset({"omega_i", "omega_j", "en", "h_dir"})
_KINDS = frozenset({"rotation", "history"})


def _codes(kinds: np.ndarray, names: tuple[str, ...]) -> np.ndarray:
    """The index in ``names`` of each kind, broadcast to (3, m) for ``np.choose``."""
    return np.broadcast_to(np.array([names.index(k) for k in kinds], np.intp), (3, len(kinds)))


# ------------------------------------------------------------------ registries
@st.composite
def property_registries(draw: st.DrawFn) -> PropertyRegistry:
    """A :class:`~epsd3.PropertyRegistry` of 1 to 4 types (units ``si``, ``cgs`` or ``lj``,
    either particle flag) holding up to six tables of any style with any finite values,
    under the names ``prop0``, ``prop1``, ... (storage, not a valid material: see
    :func:`material_registries`)."""
    finite = st.floats(allow_nan=False, allow_infinity=False)
    n = draw(st.integers(1, 4))
    reg = PropertyRegistry(n, draw(st.sampled_from(["si", "cgs", "lj"])),
                           draw(st.booleans()), draw(st.booleans()))
    for k in range(draw(st.integers(0, 6))):
        style = draw(st.sampled_from(["scalar", "vector", "peratomtype", "matrix",
                                      "peratomtypepair"]))
        fix_id = draw(st.sampled_from([None, f"p{k}", f"m{k + 1}"]))
        if style == "peratomtypepair":
            t = np.array(draw(st.lists(finite, min_size=n * n, max_size=n * n))).reshape(n, n)
            values = np.triu(t) + np.triu(t, 1).T
        elif style == "matrix":
            cols = draw(st.integers(1, 4))
            values = np.array(draw(st.lists(finite, min_size=cols, max_size=3 * cols)))
            values = values[: len(values) // cols * cols].reshape(-1, cols)
        elif style == "peratomtype":
            values = draw(st.lists(finite, min_size=n, max_size=n))
        else:
            values = draw(st.lists(finite, min_size=1, max_size=5 if style == "vector" else 1))
        if fix_id not in {p.fix_id for p in reg}:
            reg.set(f"prop{k}", style, values, fix_id=fix_id)
    return reg


def _bounded(lo: float, hi: float, *, log: bool = False) -> st.SearchStrategy[float]:
    """Floats in [lo, hi], the bounds themselves drawn now and then."""
    return st.sampled_from([lo, hi]) | (log_uniform(lo, hi) if log else st.floats(lo, hi))


@st.composite
def _pair_table(draw: st.DrawFn, n: int, values: st.SearchStrategy[float]) -> np.ndarray:
    """A symmetric (n, n) table of ``values``."""
    t = np.array([[draw(values) for _ in range(n)] for _ in range(n)])
    return np.triu(t) + np.triu(t, 1).T


@st.composite
def material_registries(draw: st.DrawFn, ntypes: int | st.SearchStrategy[int] = 2, *,
                        hooke: bool = False,
                        youngs_modulus: tuple[float, float] = (5e6, 1e9),
                        characteristic_velocity: tuple[float, float] = (1e-2, 10.0),
                        rolling_stiffness: tuple[float, float] = (1.0, 1e4)
                        ) -> PropertyRegistry:
    """A :class:`~epsd3.PropertyRegistry` (SI) whose tables LIGGGHTS 3.8.0 accepts for
    ``model hertz`` (or ``hooke``), ``tangential history`` and ``rolling_friction epsd3``.

    ``youngsModulus`` 5e6 to 1e9 Pa, ``poissonsRatio`` 0 to 0.5, ``coefficientRestitution``
    in (0.05, 1], ``coefficientFriction``, ``coefficientRollingFriction`` and
    ``coefficientRollingViscousDamping`` 0 to 1, ``rollingStiffness`` 1 to 1e4, with
    ``hooke`` ``characteristicVelocity`` 1e-2 to 10 m/s: the SI checks of
    ``liggghts_contact_spec.md`` 9.3, each bound drawn now and then.

    Parameters
    ----------
    ntypes : int or SearchStrategy[int], default 2
        The number of atom types (tables have ``ntypes`` or ``ntypes**2`` values).
    hooke : bool, default False
        Add ``characteristicVelocity``, which ``model hooke`` reads.
    youngs_modulus, characteristic_velocity, rolling_stiffness : tuple of float
        Narrower ranges (Pa, m/s, -) inside LIGGGHTS' (a scene's time step bounds the
        stiffnesses).

    Returns
    -------
    SearchStrategy[PropertyRegistry]
        ``registry.require(["hertz" or "hooke", "history", "epsd3"])`` passes.
    """
    n = ntypes if isinstance(ntypes, int) else draw(ntypes)
    reg = PropertyRegistry(n)
    reg.set("youngsModulus", "peratomtype", [draw(_bounded(*youngs_modulus, log=True))
                                             for _ in range(n)])
    reg.set("poissonsRatio", "peratomtype", [draw(_bounded(0.0, 0.5)) for _ in range(n)])
    restitution = st.sampled_from([math.nextafter(0.05, 1.0), 1.0]) | st.floats(
        0.05, 1.0, exclude_min=True)
    reg.set("coefficientRestitution", "peratomtypepair", draw(_pair_table(n, restitution)))
    for name in ("coefficientFriction", "coefficientRollingFriction",
                 "coefficientRollingViscousDamping"):
        reg.set(name, "peratomtypepair", draw(_pair_table(n, _bounded(0.0, 1.0))))
    reg.set(LIGGGHTS_ROLLING_STIFFNESS, "scalar", draw(_bounded(*rolling_stiffness, log=True)))
    if hooke:
        reg.set("characteristicVelocity", "scalar",
                draw(_bounded(*characteristic_velocity, log=True)))
    return reg


# ------------------------------------------------------------------ scenes
@st.composite
def sphere_on_plane_parameters(draw: st.DrawFn) -> dict:
    """The initial motion and coefficients of one sphere on a plane, as keyword arguments.

    Returns
    -------
    dict
        ``v`` (m/s, 3-tuple, up to 0.5 along x and y), ``omega`` (rad/s, 3-tuple, up to 60),
        ``rmu`` (0 to 0.5), ``eta_r``, ``mu``, ``e`` (0.1 to 1), ``k_fac`` (1 to 10),
        ``normal`` ("hertz" or "hooke"), ``torsion`` (bool), ``dimension`` (3 or 2).
    """
    speed, spin = st.floats(-0.5, 0.5), st.floats(-60.0, 60.0)
    return dict(
        v=(draw(speed), draw(speed), 0.0), omega=(draw(spin), draw(spin), draw(spin)),
        rmu=draw(st.sampled_from([0.0, 0.05, 0.1, 0.5])),
        eta_r=draw(st.sampled_from([0.0, 0.3, 1.0])), mu=draw(st.sampled_from([0.0, 0.3, 1.0])),
        e=draw(st.sampled_from([0.1, 0.5, 0.9, 1.0])),
        k_fac=draw(st.sampled_from([1.0, 2.25, 10.0])),
        normal=draw(st.sampled_from(["hertz", "hooke"])), torsion=draw(st.booleans()),
        dimension=draw(st.sampled_from([3, 3, 2])))


@st.composite
def scenes(draw: st.DrawFn, *, kinds: tuple[str, ...] = ("spheres_on_plane", "pair"),
           max_spheres: int = 4) -> Simulation:
    """A small :class:`~epsd3.Simulation` of spheres (radius 1 cm, 2500 kg/m^3) under gravity.

    ``"spheres_on_plane"``: 1 to ``max_spheres`` spheres resting on a ``zplane`` at z = 0,
    2.5 radii apart, each with its own initial velocity (up to 0.5 m/s along the plane) and
    spin (up to 60 rad/s); ``"pair"``: a second sphere (a smaller one of a second type)
    resting on the first, off-centre. The material is drawn by :func:`material_registries`
    (one type, or two for the pair; ``youngsModulus`` up to 1e7 Pa, ``characteristicVelocity``
    up to 1 m/s and ``rollingStiffness`` up to 10, which the time step resolves: with 1e4 the
    rolling spring made a tangential mode of the pair's small sphere unstable at 1e-5 s), the
    contact model is ``hertz`` or ``hooke``,
    ``history``, ``epsd3`` with ``torsionTorque`` on or off; ``dt = 1e-5`` s.

    Parameters
    ----------
    kinds : tuple of str
        The scene kinds to draw from.
    max_spheres : int, default 4
        The largest number of spheres on the plane.

    Returns
    -------
    SearchStrategy[Simulation]
    """
    kind = draw(st.sampled_from(kinds))
    normal = draw(st.sampled_from(["hertz", "hooke"]))
    r = 0.01
    speed, spin = st.floats(-0.5, 0.5), st.floats(-60.0, 60.0)
    if kind == "pair":
        x = np.array([[0.0, 0.0, 0.99 * r], [0.002, 0.001, 0.99 * r + 1.78 * r]]).T
        radius, types = [r, 0.8 * r], [1, 2]
    else:
        n = draw(st.integers(1, max_spheres))
        x = np.array([[2.5 * r * k, 0.0, 0.99 * r] for k in range(n)]).T
        radius, types = [r] * n, [1] * n
    n = x.shape[1]
    v = np.array([(draw(speed), draw(speed), 0.0) for _ in range(n)]).T
    omega = np.array([(draw(spin), draw(spin), draw(spin)) for _ in range(n)]).T
    reg = draw(material_registries(max(types), hooke=normal == "hooke",  # stable at dt = 1e-5 s
                                   youngs_modulus=(5e6, 1e7), characteristic_velocity=(1e-2, 1.0),
                                   rolling_stiffness=(1.0, 10.0)))
    particles = Particles.spheres(x, radius, density=2500.0, v=v, omega=omega, type=types)
    model = ContactModel(normal, "history", "epsd3", torsion_torque=draw(st.booleans()))
    return Simulation(particles, reg, model, dt=1e-5,
                      fixes=[Gravity.liggghts(_G, (0.0, 0.0, -1.0)), PlaneWall("zplane", 0.0)])
