"""Time-step advice: the critical time step of each contact mode of a scene.

:func:`advise` returns, per contact type pair, the critical time step of each mode that can
make the explicit stepper unstable, derived from the stepper's own update (velocity Verlet
with the dashpots fed the half-step velocities, the springs incremented with them):
the **normal** spring-dashpot, the **tangential spring with rotation** (the tangential spring
acts on the translation and on the rotation of both bodies; with epsd3 the rotation is in
turn restrained by the rolling spring and dashpot), the epsd3 **rolling rocking** and, with
``torsionTorque on``, **torsion**. :func:`warn_if_unsafe` emits a
:class:`~epsd3.errors.TimestepWarning` when the time step exceeds a safe fraction of the
smallest of them.

Notes
-----
**One mode.** A contact rate ``q' = u`` (overlap, slip, relative rotation) with stiffness ``k``,
dashpot ``gamma`` and mobility ``A`` (inverse effective mass: ``u' = -A (k q + gamma u)``) is
advanced by the stepper as ``q_{n+1} = q_n + h u_{n+1/2}``, ``u_{n+3/2} = u_{n+1/2} - h A (k
q_{n+1} + gamma u_{n+1/2})`` (the half-kick, drift, force, half-kick of ``fix nve/sphere``: the
dashpot sees the half-step velocity). The one-step map has determinant ``1 - c`` and trace
``2 - W^2 - c`` with ``W = omega h``, ``omega = sqrt(A k)``, ``c = 2 zeta W``, ``zeta = A gamma /
(2 omega)``; it is stable (Jury) iff ``W^2 + 4 zeta W < 4``, i.e.

``h < dt_c = (2 / omega) (sqrt(1 + zeta^2) - zeta)``,

``2/omega`` undamped, less with damping.

**Normal.** ``k = dFn/d(delta)``, the tangent stiffness: ``S_n = 2 Y* sqrt(R* delta) = 1.5 k_n``
for Hertz (the secant ``k_n`` would overestimate dt_c, by 17 % for the reference contact),
``k_n`` for Hooke;
``gamma = gamma_n`` of the normal model; ``A = 1/m_i + 1/m_j`` over the integrated bodies (a
wall or a particle outside ``fix nve/sphere`` does not move). Hertz gives ``zeta_n = -sqrt(5/6)
beta`` whatever the overlap.

**Tangential spring with rotation.** The slip rate is ``vtr = v_i - v_j - (c_ri w_i + c_rj w_j) x
e_n`` and the force ``F_t`` acts at the contact point (torques ``-c_r e_n x F_t``), so ``A_t =
1/m_i + 1/m_j + c_ri^2/I_i + c_rj^2/I_j`` with ``I = c_I m R^2`` (``c_I`` = 0.4, 0.5 in 2D); ``k =
k_t``, ``gamma = gamma_t``. A sphere on a wall has ``1/A_t = m I/(I + m c_r^2)`` (about 2m/7).
With epsd3 below its cap the rotation also feels the rolling spring ``k_r`` and dashpot ``C_r``
on ``w = w_i - w_j`` (wall: ``w_i c_r/r``, spec 2.3): the slip and the rolling rotation form a
two-degree-of-freedom system ``u' = -A (K q + C u)``, ``K = diag(k_t, k_r)``, ``C = diag(gamma_t,
C_r)``, ``A = B M^-1 G^T`` (B maps the body velocities to the two rates, G the two forces to
the bodies). Its one-step map ``[[1, h], [-h A K, 1 - h^2 A K - h A C]]`` is solved numerically
for the largest stable h. For the reference sphere-on-plane run ``roll_plane_base`` this gives
1.064e-3 s (1.114e-3 s without the rolling restraint, i.e. at full mobilisation, where the epsd3
dashpot is off); the test finds the stepper's own limit by bisection between these.

**Rolling rocking.** ``omega_r = sqrt(k_r / I_r)`` with ``k_r = k_fac k_n rmu^2 R_r^2`` and
epsd3's ``I_r`` (``1.4 m R^2`` on a wall: rocking about the contact point), and ``C_r = eta_r 2
sqrt(I_r k_r)``, so ``zeta_r = eta_r``. **Torsion** (``torsionTorque on``): ``k_r`` and ``C_r``
on the spin about the normal, ``A = 1/I_i + 1/I_j`` (spec README quirk 10: ``zeta = eta_r
sqrt(I_r A)``). ``epsd`` is epsd3 with ``k_fac = 2.25``. ``epsd2`` has ``k_r = k_t R_r^2`` (the
normal model's ``k_t``) and no dashpot, so ``zeta_r = 0``: its rocking step is the undamped
``2 sqrt(I_r / k_r)``. ``cdt`` has neither (``k_r = C_r = 0``): it adds no rolling or torsion
mode, and the tangential mode is that of full mobilisation. Its torque has the constant size
``M = rmu k_n delta R_r`` and reverses with ``w``, so it cannot grow from step to step and no
time step makes it unstable; what the time step sets is the chatter of a contact at rest,
whose ``w`` flips sign every step with ``|w|`` up to about ``M dt / I`` (``docs/model.md``).

The overlap of each contact is the actual one where the type pair touches now; otherwise the
stated ``overlap``, or the Hertz overlap of an impact at ``impact_speed`` (default: LIGGGHTS'
``v_rel = 2 v_max``, 1 m/s when everything is at rest), using the smallest particles of the
types. ``omega`` grows only as ``delta^(1/4)`` (Hertz), so the assumption matters little.

References
----------
J. Ai, J.-F. Chen, J. M. Rotter, J. Y. Ooi, Assessment of rolling resistance models in
discrete element simulations, Powder Technology 206 (2011) 269-282.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from epsd3.dem.neighbors import find_pairs
from epsd3.dem.particles import INERTIA_FACTOR
from epsd3.dem.timestep_advice import Mode, TimestepAdvice
from epsd3.dem.timestep_gran import check_timestep_gran
from epsd3.dem.walls import group_mask
from epsd3.errors import InputError, TimestepWarning
from epsd3.laws.rolling import ROLLING_INERTIA_FACTOR, pair_constants
from epsd3.material.properties import PropertyRegistry

if TYPE_CHECKING:
    from epsd3.dem.simulation import Simulation

__all__ = [
    "DEFAULT_IMPACT_SPEED",
    "DEFAULT_SAFETY",
    "advise",
    "advise_many",
    "critical_dt",
    "warn_if_unsafe",
    "warn_if_unsafe_many",
]

#: Default safe fraction of the critical time step. The critical step of a mode is that of one
#: contact; a particle pressed by z similar contacts has modes up to ``sqrt(z)`` times faster
#: (Gershgorin: the row sums of its stiffness matrix are z times those of one contact), so its
#: critical step is up to ``1/sqrt(z)`` of one contact's. Dense random packings have z up to
#: about 6 (3.9 per particle on average in the settled reference pile ``pile_small_epsd3``,
#: walls included); ``1/sqrt(6) = 0.41``, rounded down to 0.4. At 0.4 of the critical step a
#: single contact is also well resolved (``omega dt < 0.8``: about 8 steps per period).
DEFAULT_SAFETY = 0.4

#: Impact speed in m/s assumed for the overlap of type pairs that do not touch yet, when every
#: particle is at rest (LIGGGHTS' ``v_rel = 2 v_max`` is then 0).
DEFAULT_IMPACT_SPEED = 1.0

# Spectral radius above which the one-step map grows. Not 1 + eps: an almost free DOF
# (rmu -> 0) gives a near-double eigenvalue 1 that eigvals resolves only to ~sqrt(eps).
_STABLE = 1.0 + 1e-7


# ----------------------------------------------------------------------------- critical steps
def critical_dt(omega: ArrayLike, zeta: ArrayLike) -> NDArray[np.float64]:
    """Largest stable time step of one damped mode under the stepper, in s.

    Parameters
    ----------
    omega : array_like
        Undamped angular frequency ``sqrt(A k)`` in rad/s (0: no restoring force).
    zeta : array_like
        Damping ratio ``A gamma / (2 omega)``.

    Returns
    -------
    ndarray
        ``(2 / omega) (sqrt(1 + zeta^2) - zeta)``; infinite where ``omega`` is 0, 0 where it
        is infinite (a spring or dashpot beyond float64: no step is stable).

    Notes
    -----
    Above ``zeta = 1`` the difference is evaluated as ``1 / (sqrt(1 + zeta^2) + zeta)``: the
    two terms cancel (to 0 from ``zeta`` about 1e8), a heavily damped mode would get a
    critical step of 0. Up to ``zeta = 1`` the difference loses no digits and is kept.
    """
    w = np.asarray(omega, dtype=np.float64)
    z = np.asarray(zeta, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        low = 2.0 / w * (np.sqrt(1.0 + z * z) - z)
        high = 2.0 / (w * (np.hypot(1.0, z) + z))  # hypot: no overflow of zeta^2
        out = np.where(z <= 1.0, low, high)
    return np.where(w > 0, np.where(np.isinf(w), 0.0, out), np.inf)


# ----------------------------------------------------------------------------- contacts
@dataclass(frozen=True)
class _Contacts:
    """Per-contact inputs of the mode formulas (struct of arrays, m contacts)."""

    ti: NDArray[np.int64]
    tj: NDArray[np.int64]
    wall: NDArray[np.bool_]
    overlap: NDArray[np.float64]
    r_eff: NDArray[np.float64]
    m_eff: NDArray[np.float64]
    cri: NDArray[np.float64]
    crj: NDArray[np.float64]
    roll_factor: NDArray[np.float64]  # w / omega_i of a wall (c_r / r), 1 for pairs
    i_r: NDArray[np.float64]
    inv_mi: NDArray[np.float64]
    inv_mj: NDArray[np.float64]
    inv_ii: NDArray[np.float64]
    inv_ij: NDArray[np.float64]
    source: NDArray[np.int64]  # index into the list of overlap sources

    @staticmethod
    def concat(parts: list[_Contacts]) -> _Contacts:
        names = _Contacts.__dataclass_fields__
        return _Contacts(**{k: np.concatenate([getattr(p, k) for p in parts]) for k in names})

    def take(self, mask: np.ndarray) -> _Contacts:
        """The contacts where ``mask`` is true."""
        return _Contacts(**{k: getattr(self, k)[mask] for k in _Contacts.__dataclass_fields__})


def _inverse_inertia(sim: Simulation) -> tuple[np.ndarray, np.ndarray]:
    """``1/m`` and ``1/I`` of every particle; 0 for those ``fix nve/sphere`` does not move."""
    p = sim.particles
    moving = np.zeros(p.n, bool)
    moving[sim.group] = True
    inv_m = np.where(moving, 1.0 / p.mass, 0.0)
    inv_i = np.where(moving, 1.0 / (INERTIA_FACTOR[sim.dimension] * p.mass * p.radius ** 2), 0.0)
    return inv_m, inv_i


def _contacts(sim: Simulation, i: np.ndarray, j: np.ndarray, tj: np.ndarray,
              wall: np.ndarray, delta: np.ndarray, inv_m: np.ndarray, inv_i: np.ndarray,
              source: int) -> _Contacts:
    """Contacts of particles ``i`` with particles ``j`` (or with walls of type ``tj`` where
    ``wall``) at the overlaps ``delta``.

    LIGGGHTS' effective radius and mass (spec 2, 3.1), the lever arms ``R - delta/2``,
    epsd3's rolling inertia (spec 5.2) and the wall factor ``c_r / (R - delta)`` of the
    rolling rotation (spec 2.3).
    """
    p = sim.particles
    jj = np.where(wall, i, j)  # a valid index where there is no particle j
    ri, mi = p.radius[i], p.mass[i]
    rj, mj = p.radius[jj], p.mass[jj]
    r_pair, i_r_pair = pair_constants(ri, rj, mi, mj, dimension=sim.dimension)
    r_eff = np.where(wall, ri, r_pair)
    m_eff = np.where(wall, mi, mi * mj / (mi + mj))
    i_r = np.where(wall, ROLLING_INERTIA_FACTOR[sim.dimension] * mi * ri * ri, i_r_pair)
    cri = ri - 0.5 * delta
    zero = np.zeros(i.size)
    return _Contacts(p.type[i], tj, wall, delta, r_eff, m_eff, cri,
                     np.where(wall, 0.0, rj - 0.5 * delta), np.where(wall, cri / (ri - delta), 1.0),
                     i_r, inv_m[i], np.where(wall, zero, inv_m[jj]), inv_i[i],
                     np.where(wall, zero, inv_i[jj]), np.full(i.size, source, np.int64))


def _actual_contacts(sim: Simulation, inv_m: np.ndarray, inv_i: np.ndarray) -> _Contacts:
    """Every touching pair and particle-wall contact of the current state (nothing changes)."""
    p = sim.particles
    i, j = find_pairs(p.x, p.radius, 0.0)
    d = p.x[:, i] - p.x[:, j]
    radsum = p.radius[i] + p.radius[j]
    rsq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
    touch = rsq < radsum * radsum  # strict, as LIGGGHTS
    i, j = i[touch], j[touch]
    parts = [_contacts(sim, i, j, p.type[j], np.zeros(i.size, bool),
                       radsum[touch] - np.sqrt(rsq[touch]), inv_m, inv_i, 0)]
    for w in sim.walls:
        gap = w.gap(p.x, p.radius)
        touch = gap <= 0.0  # non-strict, as LIGGGHTS
        members = group_mask(w, p.n)
        idx = np.flatnonzero(touch if members is None else touch & members)
        parts.append(_contacts(sim, idx, idx, np.full(idx.size, w.material_type),
                               np.ones(idx.size, bool), -gap[idx], inv_m, inv_i, 0))
    return _Contacts.concat(parts)


def _prospective_contacts(sim: Simulation, touching: set[tuple[int, int, bool]],
                          inv_m: np.ndarray, inv_i: np.ndarray, overlap: float | None,
                          speed: float) -> _Contacts:
    """One contact per type pair that does not touch now: its two smallest moving particles.

    The overlap is ``overlap`` if given, else the largest overlap of an impact at ``speed``
    (Hertz: ``(15 m* v^2 / (16 Y* sqrt(R*)))^(2/5)``; Hooke: ``v sqrt(m*/k_n)``).
    """
    p = sim.particles
    moving = inv_m > 0
    order = np.lexsort((p.mass, ~moving))  # smallest mass first, moving particles first
    by_type = {t: order[p.type[order] == t][:2] for t in np.unique(p.type).tolist()}
    wall_types = sorted({w.material_type for w in sim.walls})
    rows: list[tuple[int, int, int, bool]] = []  # (i, j, type_j, wall)
    types = sorted(by_type)
    for pos, a in enumerate(types):
        first = int(by_type[a][0])
        for b in types[pos:]:
            if (a, b, False) in touching or (a == b and by_type[a].size < 2):
                continue
            j = int(by_type[b][1 if a == b else 0])
            if moving[first] or moving[j]:
                rows.append((first, j, b, False))
        for wt in wall_types:
            if (a, wt, True) not in touching and moving[first]:
                rows.append((first, first, wt, True))
    i, j, tj = (np.array([r[k] for r in rows], np.int64) for k in range(3))
    wall = np.array([r[3] for r in rows], bool)
    if overlap is not None or not rows:
        delta = np.full(i.size, 0.0 if overlap is None else float(overlap))
        return _contacts(sim, i, j, tj, wall, delta, inv_m, inv_i, 1)
    base = _contacts(sim, i, j, tj, wall, np.zeros(i.size), inv_m, inv_i, 1)
    delta = sim.model.normal_law.impact_overlap(base.m_eff, base.r_eff,
                                                sim.tables.per_pair(base.ti, tj),
                                                sim.tables, speed)
    return _contacts(sim, i, j, tj, wall, delta, inv_m, inv_i, 1)


class _AtRest(NamedTuple):
    """The normal-law inputs of a contact at its overlap and at rest (``vn = 0``)."""

    overlap: np.ndarray
    vn: float
    r_eff: np.ndarray
    m_eff: np.ndarray


# ----------------------------------------------------------------------------- modes
@dataclass(frozen=True)
class _ModeArrays:
    """Per-contact stiffnesses, dampings, mobilities and the 1-DOF results of every mode."""

    kt: np.ndarray
    gt: np.ndarray
    kr: np.ndarray
    c_r: np.ndarray
    a: dict[str, np.ndarray]  # mobility entries a11, a12, a21, a22
    omega: dict[str, np.ndarray]
    zeta: dict[str, np.ndarray]
    dt: dict[str, np.ndarray]


def _mode_arrays(sim: Simulation, c: _Contacts) -> _ModeArrays:
    model, tables = sim.model, sim.tables
    per_pair = tables.per_pair(c.ti, c.tj)
    normal = model.normal_law
    nr = normal.force(_AtRest(c.overlap, 0.0, c.r_eff, c.m_eff), per_pair, tables, model,
                      dtype=np.float64, check_finite=True)
    s_n = normal.slope(nr)
    omega: dict[str, np.ndarray] = {}
    zeta: dict[str, np.ndarray] = {}

    def one_dof(kind: str, mobility: np.ndarray, k: np.ndarray, gamma: np.ndarray) -> None:
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            w = np.sqrt(mobility * k)
            omega[kind] = w
            zeta[kind] = np.where(w > 0, mobility * gamma / (2.0 * w), 0.0)

    one_dof("normal", c.inv_mi + c.inv_mj, s_n, nr.gamman)
    a11 = c.inv_mi + c.inv_mj + c.cri * c.cri * c.inv_ii + c.crj * c.crj * c.inv_ij
    a12 = -c.cri * c.inv_ii + c.crj * c.inv_ij
    a22 = c.roll_factor * (c.inv_ii + c.inv_ij)
    if model.tangential is not None:
        one_dof("tangential", a11, nr.kt, nr.gammat)
    kr = c_r = np.zeros_like(c.overlap)
    if model.rolling_law is not None:
        kr, c_r = model.rolling_law.stiffness(nr, c.r_eff, c.i_r, per_pair, tables)
        with np.errstate(divide="ignore", invalid="ignore"):
            one_dof("rolling", 1.0 / c.i_r, kr, c_r)
        if model.torsion_torque:
            one_dof("torsion", a22, kr, c_r)
    dts = {k: critical_dt(omega[k], zeta[k]) for k in omega}
    return _ModeArrays(nr.kt, nr.gammat, kr, c_r,
                       {"a11": a11, "a12": a12, "a21": c.roll_factor * a12, "a22": a22},
                       omega, zeta, dts)


def _one_step_maps(a: np.ndarray, k: np.ndarray, g: np.ndarray, h: np.ndarray) -> np.ndarray:
    """The stepper's one-step maps ``[[1, h], [-h A K, 1 - h^2 A K - h A C]]``, shape (..., 4, 4).

    ``a`` (m, 2, 2) mobilities, ``k`` and ``g`` (m, 2) diagonal stiffness and damping, ``h``
    (m, s) time steps; the result is (m, s, 4, 4).
    """
    ak = a * k[:, None, :]
    ag = a * g[:, None, :]
    hh = h[:, :, None, None]
    eye = np.eye(2)
    t = np.empty((*h.shape, 4, 4))
    t[..., :2, :2] = eye
    t[..., :2, 2:] = hh * eye
    t[..., 2:, :2] = -hh * ak[:, None]
    t[..., 2:, 2:] = eye - hh * hh * ak[:, None] - hh * ag[:, None]
    return t


def _spectral_radius(a: np.ndarray, k: np.ndarray, g: np.ndarray, h: np.ndarray) -> np.ndarray:
    return np.abs(np.linalg.eigvals(_one_step_maps(a, k, g, h))).max(axis=-1)


def _coupled_tangential(a: np.ndarray, k: np.ndarray, g: np.ndarray, h1: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Largest stable step of the slip + rolling system, and its fastest mode's omega, zeta.

    ``h1`` (m,) is the uncoupled tangential critical step. The scan starts from ``h``, the
    smaller of ``h1`` and the critical step of the rolling rotation alone (the second diagonal
    entry; it is the smaller one for a rolling spring or dashpot far stiffer than the
    tangential spring, e.g. rmu 1e20 or eta_r 1e10): a scan over ``[0.02, 4] h`` finds the
    first unstable step, a bisection refines it to 1e-12 relative. Contacts without a finite
    ``h1`` (zero overlap) give inf; if nothing is unstable up to ``4 h``, ``h``. A stiffness,
    damping or mobility beyond float64 (rmu above about 1e155) gives 0, with omega inf and
    zeta NaN.
    """
    dt = np.full(h1.size, np.inf)
    w = np.zeros(h1.size)
    z = np.zeros(h1.size)
    finite = np.isfinite(a).all(axis=(1, 2)) & np.isfinite(k).all(axis=1) \
        & np.isfinite(g).all(axis=1)
    dt[~finite], w[~finite], z[~finite] = 0.0, np.inf, np.nan
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        w_roll = np.sqrt(a[:, 1, 1] * k[:, 1])
        h_roll = critical_dt(w_roll, np.where(w_roll > 0, a[:, 1, 1] * g[:, 1] / (2 * w_roll), 0))
    h_ref = np.minimum(h1, h_roll)
    ok = np.flatnonzero(finite & np.isfinite(h1) & (h_ref > 0))
    if not ok.size:
        return dt, w, z
    a, k, g, h = a[ok], k[ok], g[ok], h_ref[ok]
    grid = h[:, None] * np.geomspace(0.02, 4.0, 64)[None, :]
    unstable = _spectral_radius(a, k, g, grid) > _STABLE
    found = unstable.any(axis=1)
    first = unstable.argmax(axis=1)
    rows = np.arange(h.size)
    hi = np.where(found, grid[rows, first], h)
    lo = np.where(found & (first > 0), grid[rows, np.maximum(first - 1, 0)], 0.0)
    lo = np.where(found, lo, h)
    todo = found.copy()
    for _ in range(60):
        if not todo.any():
            break
        mid = np.where(todo, 0.5 * (lo + hi), h)
        bad = _spectral_radius(a, k, g, mid[:, None])[:, 0] > _STABLE
        hi = np.where(todo & bad, mid, hi)
        lo = np.where(todo & ~bad, mid, lo)
        todo &= hi - lo > 1e-12 * hi
    dt[ok] = lo
    # the continuous system [[0, 1], [-A K, -A C]]: its fastest eigenvalue s gives omega, zeta
    cont = np.zeros((h.size, 4, 4))
    cont[:, :2, 2:] = np.eye(2)
    cont[:, 2:, :2] = -a * k[:, None, :]
    cont[:, 2:, 2:] = -a * g[:, None, :]
    s = np.linalg.eigvals(cont)
    fastest = s[rows, np.abs(s).argmax(axis=1)]
    w[ok] = np.abs(fastest)
    z[ok] = -fastest.real / np.abs(fastest)
    return dt, w, z


def advise(
    sim: Simulation,
    *,
    safety: float = DEFAULT_SAFETY,
    registry: PropertyRegistry | None = None,
    density: ArrayLike | None = None,
    overlap: float | None = None,
    impact_speed: float | None = None,
) -> TimestepAdvice:
    """The critical time step of every contact mode and type pair of a scene.

    Reads the scene's current state and changes nothing (no neighbor build, no force).

    Parameters
    ----------
    sim : Simulation
    safety : float, default :data:`DEFAULT_SAFETY`
        Safe fraction of the critical time step, in (0, 1].
    registry : PropertyRegistry, optional
        The scene's properties; when given, LIGGGHTS' ``fix check/timestep/gran`` fractions
        on the same state are added (``.gran``).
    density : array_like, shape (n,), optional
        Per-particle density (kg/m^3) for those fractions (default: from mass and radius).
    overlap : float, optional
        Overlap in m for the type pairs that do not touch now (default: an impact).
    impact_speed : float, optional
        Impact speed in m/s for those overlaps (default ``2 v_max``, or
        :data:`DEFAULT_IMPACT_SPEED` when everything is at rest).

    Returns
    -------
    TimestepAdvice
        ``.binding`` is the limiting mode, ``.safe_dt`` the largest safe time step.

    Raises
    ------
    InputError
        For ``safety`` outside (0, 1], a negative ``overlap`` / ``impact_speed``, or (without
        ``overlap``) a particle speed whose square overflows float64.

    Notes
    -----
    See the module docstring for the equations. For each type pair the worst contact is
    reported: the most critical of the touching contacts if the type pair touches now,
    else a prospective contact of the two smallest moving particles of the two types.
    """
    prepared = _prepare(sim, safety, registry, density, overlap, impact_speed)
    if isinstance(prepared, TimestepAdvice):
        return prepared
    coupled = (_coupled_tangential(*prepared.coupled) if prepared.coupled is not None
               else None)
    return _finish(prepared, coupled)


class _Prepared(NamedTuple):
    """What :func:`advise` has found before the coupled slip + rolling solve."""

    sim: Simulation
    safety: float
    assumptions: list[str]
    gran: object
    contacts: _Contacts
    sources: list[str]
    arrays: _ModeArrays
    a_key: np.ndarray
    b_key: np.ndarray
    groups: list[np.ndarray]
    reps: np.ndarray | None
    #: the arguments of :func:`_coupled_tangential` (None without a tangential and a rolling
    #: model), one row per type pair
    coupled: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None


def _prepare(sim: Simulation, safety: float, registry: PropertyRegistry | None,
             density: ArrayLike | None, overlap: float | None, impact_speed: float | None
             ) -> _Prepared | TimestepAdvice:
    """:func:`advise` up to the coupled solve (its arguments checked here), or its advice
    when there is nothing to solve."""
    if not (math.isfinite(safety) and 0 < safety <= 1):
        raise InputError(f"`safety` must be in (0, 1], got {safety!r}")
    if overlap is not None and not (math.isfinite(overlap) and overlap >= 0):
        raise InputError(f"`overlap` must be >= 0 and finite (m), got {overlap!r}")
    if impact_speed is not None and not (math.isfinite(impact_speed) and impact_speed >= 0):
        raise InputError(f"`impact_speed` must be >= 0 and finite (m/s), got {impact_speed!r}")
    p = sim.particles
    inv_m, inv_i = _inverse_inertia(sim)
    actual = _actual_contacts(sim, inv_m, inv_i)
    actual = actual.take(actual.overlap > 0)  # at zero overlap a contact has no stiffness yet
    touching = {(int(a), int(b), bool(w)) for a, b, w in
                zip(actual.ti.tolist(), actual.tj.tolist(), actual.wall.tolist(), strict=True)}
    touching |= {(b, a, w) for a, b, w in touching if not w}
    assumptions = []
    if overlap is not None:
        speed, how = 0.0, f"at the stated overlap {overlap:.3g} m"
        source = f"stated {overlap:.3g} m"
    else:
        with np.errstate(over="ignore"):
            vmax = float(np.sqrt((p.v * p.v).sum(axis=0)).max(initial=0.0))
        if impact_speed is None and not math.isfinite(vmax):
            raise InputError("a particle speed squares beyond float64 (|v| above about 1e154 "
                             "m/s): no impact overlap, no advice for this state")
        if impact_speed is not None:
            speed, why = impact_speed, "stated"
        elif vmax > 0:
            speed, why = 2.0 * vmax, "twice the largest particle speed, LIGGGHTS' v_rel"
        else:
            speed, why = DEFAULT_IMPACT_SPEED, "assumed: every particle is at rest"
        how = f"at the largest overlap of an impact at {speed:.3g} m/s ({why})"
        source = f"impact {speed:.3g} m/s"
    prospective = _prospective_contacts(sim, touching, inv_m, inv_i, overlap, speed)
    if prospective.ti.size:
        assumptions.append(f"type pairs not in contact now are evaluated {how}, with their two "
                           "smallest moving particles")
    contacts = _Contacts.concat([actual, prospective])
    sources = ["contact", source]
    gran = lists = None
    if registry is not None:
        gran = check_timestep_gran(registry, p, dt=sim.dt, skin=sim.neighbor.skin,
                                   density=density, dimension=sim.dimension)
        lists = sim.neighbor.stale_lists(gran.v_rel, sim.dt)
    contacts = contacts.take((contacts.inv_mi + contacts.inv_mj) > 0)  # a body moves
    if not contacts.ti.size:
        return TimestepAdvice(sim.dt, safety, (), tuple(assumptions), gran, lists)
    arrays = _mode_arrays(sim, contacts)
    law = sim.model.rolling_law
    if law is not None and not (np.any(arrays.kr) or np.any(arrays.c_r)):
        assumptions.append(f"rolling_friction {law.keyword} gives k_r = C_r = 0 for every "
                           "contact, so it adds no rolling or torsion mode")
    lo, hi = np.minimum(contacts.ti, contacts.tj), np.maximum(contacts.ti, contacts.tj)
    a_key = np.where(contacts.wall, contacts.ti, lo)
    b_key = np.where(contacts.wall, contacts.tj, hi)
    key = (a_key * (int(b_key.max()) + 1) + b_key) * 2 + contacts.wall
    groups = [np.flatnonzero(key == k) for k in np.unique(key)]
    coupled = reps = None
    if sim.model.tangential is not None and sim.model.rolling is not None:
        # the slip + rolling system, for the worst contact of each type pair
        reps = np.array([g[np.argmin(arrays.dt["tangential"][g])] for g in groups])
        am = arrays.a
        a = np.stack([np.stack([am["a11"][reps], am["a12"][reps]], axis=-1),
                      np.stack([am["a21"][reps], am["a22"][reps]], axis=-1)], axis=-2)
        k = np.stack([arrays.kt[reps], arrays.kr[reps]], axis=-1)
        g = np.stack([arrays.gt[reps], arrays.c_r[reps]], axis=-1)
        coupled = (a, k, g, arrays.dt["tangential"][reps])
    return _Prepared(sim, safety, assumptions, gran, contacts, sources, arrays, a_key, b_key,
                     groups, reps, coupled)


def _finish(prep: _Prepared, coupled: tuple[np.ndarray, np.ndarray, np.ndarray] | None
            ) -> TimestepAdvice:
    """The advice from :func:`_prepare`'s state and the coupled solve's (dt, omega, zeta)."""
    sim, safety, assumptions, gran, contacts, sources, arrays, a_key, b_key, groups, reps, _ = \
        prep
    if coupled is not None:
        cdt, cw, cz = coupled
    modes = []
    for n_group, g in enumerate(groups):
        pair = (int(a_key[g[0]]), int(b_key[g[0]]))
        wall = bool(contacts.wall[g[0]])
        for kind in arrays.dt:
            best = g[np.argmin(arrays.dt[kind][g])]
            dt_c, w, z = (float(arrays.dt[kind][best]), float(arrays.omega[kind][best]),
                          float(arrays.zeta[kind][best]))
            note = ""
            if kind == "tangential" and coupled is not None:
                best = reps[n_group]
                what = ("spring and dashpot", "them") if arrays.c_r[best] else ("spring", "it")
                note = (f"rotation restrained by the rolling {what[0]} (below the cap);"
                        f" {arrays.dt[kind][best]:.4g} s without {what[1]} (full mobilisation, "
                        f"zeta {arrays.zeta[kind][best]:.3g})")
                if arrays.kr[best] == 0 and arrays.c_r[best] == 0:
                    note = ("no rolling spring or dashpot restrains the rotation (k_r = C_r = 0, "
                            "as at full mobilisation)")
                dt_c, w, z = float(cdt[n_group]), float(cw[n_group]), float(cz[n_group])
            if not math.isfinite(dt_c):
                continue
            count = int(np.count_nonzero(contacts.source[g] == 0))
            src = (f"{count} contact{'s' if count != 1 else ''}" if contacts.source[best] == 0
                   else sources[int(contacts.source[best])])
            modes.append(Mode(kind, pair, wall, w, z, dt_c, safety * dt_c,
                              float(contacts.overlap[best]), src, note))
    modes.sort(key=lambda m: m.critical_dt)
    lists = None if gran is None else sim.neighbor.stale_lists(gran.v_rel, sim.dt)
    return TimestepAdvice(sim.dt, safety, tuple(modes), tuple(assumptions), gran, lists)


def advise_many(sims: Sequence[Simulation], *, safety: float = DEFAULT_SAFETY
                ) -> list[TimestepAdvice]:
    """:func:`advise` of each scene, with one coupled slip + rolling solve for all of them.

    The same advice as ``[advise(s, safety=safety) for s in sims]``, to the bit (the solve
    treats each type pair on its own); the solve, a bisection over the eigenvalues of every
    type pair's one-step map, is most of a small scene's advice, so an ensemble or a sweep of
    R scenes pays it about once instead of R times.
    """
    prepared = [_prepare(sim, safety, None, None, None, None) for sim in sims]
    solve = [p for p in prepared if isinstance(p, _Prepared) and p.coupled is not None]
    results: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
    if solve:
        args = [np.concatenate(parts) for parts in zip(*(p.coupled for p in solve),
                                                        strict=True)]
        cdt, cw, cz = _coupled_tangential(*args)
        start = 0
        for p in solve:
            rows = slice(start, start + p.coupled[3].size)
            start = rows.stop
            results[id(p)] = (cdt[rows], cw[rows], cz[rows])
    return [p if isinstance(p, TimestepAdvice) else _finish(p, results.get(id(p)))
            for p in prepared]


def warn_if_unsafe(sim: Simulation, *, safety: float = DEFAULT_SAFETY,
                   stacklevel: int = 2) -> TimestepAdvice:
    """Warn with :class:`~epsd3.errors.TimestepWarning` if ``sim.dt`` is above the safe step.

    Cheap and side-effect free (it reads the state, see :func:`advise`); meant to be called
    before the first step.

    Parameters
    ----------
    sim : Simulation
    safety : float, default :data:`DEFAULT_SAFETY`
        Safe fraction of the critical time step.
    stacklevel : int
        Passed to :func:`warnings.warn` (2: the caller's line).

    Returns
    -------
    TimestepAdvice
        The advice the decision was made on.
    """
    advice = advise(sim, safety=safety)
    if not advice.ok:
        warnings.warn(advice.message(), TimestepWarning, stacklevel=stacklevel)
    return advice


def warn_if_unsafe_many(sims: Sequence[Simulation], *, safety: float = DEFAULT_SAFETY,
                        stacklevel: int = 2) -> list[TimestepAdvice]:
    """:func:`warn_if_unsafe` of each scene in order, from :func:`advise_many` (one warning
    per unsafe scene, each the one its own check gives)."""
    advices = advise_many(sims, safety=safety)
    for advice in advices:
        if not advice.ok:
            warnings.warn(advice.message(), TimestepWarning, stacklevel=stacklevel)
    return advices
