"""The stepper at the extremes of issue 4, item 3 (``docs/stability.md``).

Scenes: a sphere rolling on a plane (``rolling_sphere``, the reference run
``roll_plane_base``), a sphere dropped on the plane obliquely with spin (one impact that
excites the normal, tangential and rolling modes at once), a pair of spheres colliding
with radius ratios up to 1e3 and mass ratios up to 1e6, and the small bed of
``tests/scene_bed.py`` settling. Critical time steps come from :func:`epsd3.dem.stability.advise`.

Energy
------
``E = T + V + U_n + U_t + U_r``: translational and rotational kinetic energy, the
gravitational potential ``-m g . x``, and the elastic energies stored in the contacts,
computed from the end-of-step state and the stored histories: Hertz ``U_n = (2/5) k_n
delta^2`` (``k_n`` the secant ``4/3 Y* sqrt(R* delta)``, so that ``dU_n/d delta`` is the
elastic normal force), the tangential spring ``U_t = k_t |s|^2 / 2`` and the rolling spring
``U_r = |M_hist|^2 / (2 k_r)``. In the model every dashpot and every slip dissipates, so
``E`` of a passive scene (fixed walls, gravity only) can grow only through two effects,
which give the bound ``B`` that no rise ``E(t2) - E(t1)``, ``t1 < t2``, may exceed below
the critical time step:

``B = (W^2 / 4 + P) U_el,max``, ``U_el,max`` the largest ``U_n + U_t + U_r`` of the run.

* Velocity Verlet does not conserve ``E`` of a spring exactly but a shadow energy: for an
  undamped mode of frequency ``omega`` and ``W = omega dt < 2`` the end-of-step energy
  oscillates by ``W^2/4`` of the mode's largest potential energy (``E`` of the exact
  invariant ``p^2/2 + omega^2 q^2 (1 - W^2/4) / 2``). The tests take ``W = 2 dt / dt_c``
  with ``dt_c`` the critical time step of :func:`~epsd3.dem.stability.advise` at the largest
  overlap of the scene: damping only lowers a critical step (``dt_c = (2/omega)(sqrt(1 +
  zeta^2) - zeta) <= 2/omega``), so this is at least ``omega dt`` of every mode.
* The tangential and rolling springs are incremental: their stiffnesses follow the
  overlap (``k_t ~ k_r ~ sqrt(delta)``) while the stored ``s`` and ``M_hist`` do not, so
  a stored spring gains ``|s|^2 dk_t/2`` while the contact is loaded (and ``U_r`` gains
  ``|M|^2 |dk_r| / (2 k_r^2)`` while it is unloaded) without work. With ``k_t |s| <= mu
  |Fn|`` and ``|M| <= rmu R |Fn|`` and the elastic Hertz force, one loading and unloading
  of a contact adds at most ``mu^2 (Y*/G*) / 24`` and ``1 / (4 k_fac)`` of its largest
  ``U_n``: ``P`` is their sum (0.16 for the scenes here: mu 0.5, ``Y*/G* = 4.86``,
  ``k_fac = 2.25``). The normal dashpot makes ``|Fn|`` exceed the elastic force near
  separation, where ``k_r`` goes to 0 with ``M`` still held by that cap: ``U_r`` then
  jumps for a step without the bodies gaining anything (the largest rise measured, 0.55 %
  of ``B`` at the second bounce of the dropped sphere at 0.05 ``dt_c``, is one such step,
  in which ``T + V`` fell).

Measured (``python tests/test_extremes_stepper.py`` prints them): below the critical time
step ``E`` rises by at most 0.55 % of ``B`` (that step), everywhere else by rounding
only (< 1e-17 J); the counted energy without the three contact terms, ``T + V``, rises by
up to 0.54 of ``U_el,max`` (the stored energy given back), which the tests bound by
``U_el,max + B``. Above the critical time step the outcome depends on the mode (see the
tests below).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

import epsd3.dem.simulation as simulation_module
from epsd3.analysis.scenes import G, material, rolling_sphere
from epsd3.dem import stability as timestep
from epsd3.dem.checkpoint import load_checkpoint
from epsd3.dem.model import ContactModel
from epsd3.dem.neighbors import NeighborSettings
from epsd3.dem.particles import INERTIA_FACTOR, Particles
from epsd3.dem.simulation import Simulation
from epsd3.errors import InstabilityError, TimestepWarning
from epsd3.laws.normal import hertz
from epsd3.material.properties import PropertyRegistry
from scene_bed import DECK, bed

EPS = np.finfo(float).eps
SUB = np.finfo(float).smallest_subnormal
GRAVITY = np.array([0.0, 0.0, -G])


# --- scenes ---------------------------------------------------------------------------


def drop(dt: float, **props) -> Simulation:
    """A sphere (R 1 cm) 5 um above the plane, falling at 0.5 m/s, sliding at 0.3 m/s and
    spinning at (20, -40, 30) rad/s: one oblique impact, then rolling."""
    sim = rolling_sphere(v0=0.3, dt=dt, **props)
    p = sim.particles
    p.x[2] = p.radius * (1 + 5e-4)
    p.v[2] = -0.5
    p.omega[:, 0] = (20.0, -40.0, 30.0)
    return sim


DROP_SPEED = 0.5  # the impact speed along the normal, for timestep.advise


def on_plane(dt: float, *, torsion: bool = False, v0: float = 0.0, **props) -> Simulation:
    """``rolling_sphere`` (at rest by default) with ``torsionTorque`` on or off."""
    base = rolling_sphere(v0=v0, dt=dt, **props)
    return Simulation(base.particles, material(**props), ContactModel(torsion_torque=torsion),
                      dt=dt, fixes=base.fixes)


def pair(dt: float, radius_ratio: float, mass_ratio: float, *, torsion: bool = False,
         speed: float = 0.5, **props) -> Simulation:
    """A small sphere (1 mm, 1e-5 kg) hitting a big one obliquely, with spin, no gravity."""
    r, m = 1e-3, 1e-5
    big_r, big_m = r * radius_ratio, m * mass_ratio
    n = np.array([0.3, 0.0, 1.0]) / math.hypot(0.3, 1.0)
    x = np.zeros((3, 2))
    x[:, 1] = (big_r + r * 1.001) * n
    v = np.zeros((3, 2))
    v[:, 1] = -speed * n + np.array([0.1, 0.05, 0.0])
    w = np.zeros((3, 2))
    w[:, 1] = (30.0, -50.0, 20.0)
    p = Particles.spheres(x, [big_r, r], mass=[big_m, m], v=v, omega=w)
    return Simulation(p, material(**props), ContactModel(torsion_torque=torsion), dt=dt,
                      neighbor=NeighborSettings(skin=r))


def bed_at(dt: float) -> Simulation:
    """The 27-sphere bed of ``scene_bed.bed`` with another time step."""
    b = bed(3)
    return Simulation(b.particles, PropertyRegistry.from_liggghts(DECK), b.model, dt=dt,
                      fixes=b.fixes, neighbor=b.neighbor)


# --- energy -------------------------------------------------------------------------


def energy(sim: Simulation, g: np.ndarray = GRAVITY) -> np.ndarray:
    """``(T, V, U_n, U_t, U_r)`` in J of the current state (module notes)."""
    p = sim.particles
    inertia = INERTIA_FACTOR[sim.dimension] * p.mass * p.radius**2
    kinetic = 0.5 * (p.mass * (p.v * p.v).sum(axis=0)).sum() + 0.5 * (
        inertia * (p.omega * p.omega).sum(axis=0)).sum()
    potential = -(p.mass * (g @ p.x)).sum()
    contacts = []
    pc = sim.pair_contacts()
    if pc["i"].size:
        ri, rj = p.radius[pc["i"]], p.radius[pc["j"]]
        contacts.append((p.type[pc["i"]], p.type[pc["j"]], ri * rj / (ri + rj), pc["delta"],
                         pc["history"]))
    for wall, wc in zip(sim.walls, sim.wall_contacts(), strict=True):
        contacts.append((p.type[wc["i"]], np.full(wc["i"].size, wall.material_type),
                         p.radius[wc["i"]], wc["delta"], wc["history"]))
    un = ut = ur = 0.0
    t, model = sim.tables, sim.model
    for ti, tj, r_eff, delta, hist in contacts:
        nr = hertz(delta, 0.0, r_eff, 1.0, t.y_eff[ti, tj], t.g_eff[ti, tj], t.beta[ti, tj])
        un += (0.4 * nr.kn * delta * delta).sum()
        if model.tangential is not None:
            ut += (0.5 * nr.kt * (hist[0:3] ** 2).sum(axis=0)).sum()
        if model.rolling is not None:
            rmu = t.rmu[ti, tj]
            kr = t.k_fac * nr.kn * rmu * rmu * r_eff * r_eff
            m2 = (hist[model.rolling_slice] ** 2).sum(axis=0)
            ur += (np.divide(m2, 2 * kr, out=np.zeros_like(m2), where=kr > 0)).sum()
    return np.array([kinetic, potential, un, ut, ur])


def max_rise(e: np.ndarray) -> float:
    """``max over t1 <= t2 of e(t2) - e(t1)``."""
    return float(np.max(e - np.minimum.accumulate(e))) if e.size else 0.0


def pumping(sim: Simulation) -> float:
    """``P = max mu^2 (Y*/G*) / 24 + 1 / (4 k_fac)`` over the type pairs (module notes)."""
    t = sim.tables
    mu = t.mu[1:, 1:] if t.mu is not None else np.zeros((1, 1))
    tang = float(np.max(mu * mu * t.y_eff[1:, 1:] / t.g_eff[1:, 1:])) / 24.0
    roll = 1.0 / (4.0 * t.k_fac) if t.rolling_pairs != "none" else 0.0
    return tang + roll


def run_energy(sim: Simulation, steps: int, path: Path, every: int = 1
               ) -> tuple[np.ndarray, bool]:
    """Guarded run of ``steps`` steps: the energies (k, 5) at the start and every ``every``
    steps, and whether the run warned (TimestepWarning) before its first step."""
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always", TimestepWarning)  # any other warning stays an error
        sim.run(0, guard=path)  # the run setup
    warned = any(issubclass(w.category, TimestepWarning) for w in seen)
    assert warned == (not timestep.advise(sim).ok)  # exactly when the advice says unsafe
    rows = [energy(sim)]
    done = 0
    while done < steps:
        k = min(every, steps - done)
        sim.run(k, record_every=k, setup=False, guard=path)
        done += k
        rows.append(energy(sim))
    e = np.array(rows)
    assert np.isfinite(e).all()
    return e, warned


def assert_energy_bounded(sim: Simulation, e: np.ndarray, critical_dt: float) -> dict:
    """The bound of the module notes on the full and on the counted energy; the numbers."""
    full = e.sum(axis=1)
    elastic = e[:, 2:].sum(axis=1)
    w = 2.0 * sim.dt / critical_dt  # >= omega dt of every mode (module notes)
    assert w < 2.0, "the bound holds below the critical time step only"
    bound = (w * w / 4 + pumping(sim)) * elastic.max()
    rise = max_rise(full)
    # 1e-15 E: the rounding of summing the energies (a few ulp of the largest term)
    slack = 1e-15 * np.abs(e).sum(axis=1).max()
    assert rise <= bound + slack, f"E rose by {rise:.3g} J, more than B = {bound:.3g} J"
    counted = max_rise(e[:, 0] + e[:, 1])
    assert counted <= elastic.max() + bound + slack
    return {"rise": rise, "bound": bound, "counted_rise": counted, "e0": full[0],
            "elastic_max": elastic.max()}


# --- below the critical time step: energy never grows beyond B --------------------------


@pytest.mark.parametrize("dt", [1e-3, 5e-4, 1e-4])
def test_rolling_sphere_energy_below_the_critical_dt(dt: float, tmp_path: Path) -> None:
    """roll_plane_base (critical dt 1.064e-3 s) from dt = 1e-3 s down: the rolling sphere
    loses its energy to the rolling torque and the energy never rises beyond B."""
    advice = timestep.advise(rolling_sphere(dt=dt))
    assert advice.critical_dt > 1e-3  # the whole ladder is below it
    sim = rolling_sphere(dt=dt)
    steps = min(round(0.8 / dt), 1000)
    e, _ = run_energy(sim, steps, tmp_path / "g.npz")
    assert_energy_bounded(sim, e, advice.critical_dt)
    assert e[-1].sum() < e[0].sum()  # it does lose energy: the test can tell


@pytest.mark.slow
def test_rolling_sphere_energy_at_the_reference_dt(tmp_path: Path) -> None:
    """The bottom of the ladder, dt = 1e-5 s (the reference runs), over the whole 0.8 s."""
    sim = rolling_sphere(dt=1e-5)
    e, _ = run_energy(sim, 80000, tmp_path / "g.npz", every=20)
    assert_energy_bounded(sim, e, timestep.advise(rolling_sphere()).critical_dt)


@pytest.mark.parametrize("fraction", [pytest.param(0.05, marks=pytest.mark.slow), 0.1, 0.5,
                                      0.9])
def test_dropped_sphere_energy_below_the_critical_dt(fraction: float, tmp_path: Path) -> None:
    """An oblique impact with spin at 0.05 to 0.9 of the critical time step (5.3e-4 s, the
    tangential spring with rotation at the impact overlap), then a second, smaller bounce
    (0.056 s) and rolling: finite, the guard silent, the rise within B; the impacts
    dissipate (restitution 0.5)."""
    advice = timestep.advise(drop(1e-5), impact_speed=DROP_SPEED)
    dt = fraction * advice.critical_dt
    sim = drop(dt)
    e, _ = run_energy(sim, round(0.1 / dt), tmp_path / "g.npz")
    assert e[:, 2].max() > 0.1 * e[0].sum()  # the impact stored energy in the springs
    assert_energy_bounded(sim, e, advice.critical_dt)
    assert e[-1].sum() < 0.8 * e[0].sum()


@pytest.mark.parametrize(("radius_ratio", "mass_ratio"), [(1.0, 1.0), (1e3, 1.0), (1.0, 1e6),
                                                          (1e3, 1e6)])
@pytest.mark.parametrize("fraction", [0.4, 0.9])
def test_pair_energy_and_momentum_at_extreme_ratios(radius_ratio: float, mass_ratio: float,
                                                    fraction: float, tmp_path: Path) -> None:
    """A collision of spheres with radius ratios up to 1e3 and mass ratios up to 1e6: the
    energy stays within B, the linear momentum is conserved to rounding (each half-kick
    changes m v by the same force on both sides, rounded: 8 eps of the largest |m v| per
    step is a safe bound) and the contact separates again."""
    advice = timestep.advise(pair(1e-6, radius_ratio, mass_ratio), impact_speed=0.6)
    dt = fraction * advice.critical_dt
    sim = pair(dt, radius_ratio, mass_ratio)
    p = sim.particles
    momentum0 = (p.mass * p.v).sum(axis=1)
    steps = round(30 * advice.critical_dt / dt)
    e, _ = run_energy(sim, steps, tmp_path / "g.npz")
    assert e[:, 2].max() > 0  # they did touch
    assert_energy_bounded(sim, e, advice.critical_dt)
    scale = np.abs(p.mass * p.v).sum() + np.abs(momentum0).sum()
    assert np.abs((p.mass * p.v).sum(axis=1) - momentum0).max() <= 8 * EPS * steps * scale
    assert sim.n_contacts == 0 and e[-1, 2:].sum() == 0.0


@pytest.mark.parametrize("fraction", [0.9])
def test_bed_energy_below_the_critical_dt(fraction: float, tmp_path: Path) -> None:
    """27 spheres of two types falling onto a plane and onto each other at 0.9 of the
    critical time step (1.5e-4 s): energy within B, guard silent, everything finite."""
    advice = timestep.advise(bed(3))
    dt = fraction * advice.critical_dt
    sim = bed_at(dt)
    e, _ = run_energy(sim, round(0.1 / dt), tmp_path / "g.npz", every=4)
    assert e[:, 2].max() > 0
    assert_energy_bounded(sim, e, advice.critical_dt)


@pytest.mark.slow
@pytest.mark.parametrize("dt", [2e-5, 6e-5])
def test_bed_energy_small_dt(dt: float, tmp_path: Path) -> None:
    """The bed at its own dt (2e-5 s, 0.13 of critical) and at 0.4 of critical."""
    sim = bed_at(dt)
    e, _ = run_energy(sim, round(0.12 / dt), tmp_path / "g.npz", every=5)
    assert_energy_bounded(sim, e, timestep.advise(bed(3)).critical_dt)


# --- above the critical time step ---------------------------------------------------


@pytest.mark.parametrize("factor", [1.2, 2.0, 5.0])
def test_rolling_sphere_above_the_critical_dt_stays_bounded(factor: float,
                                                            tmp_path: Path) -> None:
    """roll_plane_base at 1.2 to 5 times its critical dt: the unstable mode (the tangential
    spring with rotation) grows only until the spring slides, where the Coulomb limit mu |Fn|
    holds the tangential force and the epsd3 cap rmu R |Fn| the rolling torque; the normal
    mode is not excited (the sphere starts at rest at its equilibrium overlap). So the run
    is bounded and the guard stays silent: the energy
    never exceeds its initial value (measured: max E / E0 = 1 exactly; 1e-12 allows the
    rounding of the sum). ``test_timestep.py`` measures the residual oscillation (~3e-3 m/s
    once at rest). The run warns (TimestepWarning) before its first step."""
    dc = timestep.advise(rolling_sphere()).critical_dt
    sim = rolling_sphere(dt=factor * dc)
    e, warned = run_energy(sim, round(0.3 / sim.dt), tmp_path / "g.npz")
    full = e.sum(axis=1)
    assert warned and full.max() <= full[0] * (1 + 1e-12)


@pytest.mark.parametrize("factor", [2.0, 5.0])
def test_stiff_rolling_spring_above_the_critical_dt_is_bounded_by_the_cap(
        factor: float, tmp_path: Path) -> None:
    """rollingStiffness 1e4: the binding mode is the tangential spring restrained by the stiff
    rolling spring (critical dt 5.8e-5 s, against 5.6e-4 s without the restraint). The
    rolling spring reaches its cap within a step (theta_cap = M_max / k_r is tiny), and at
    full mobilisation it neither restrains nor damps: the epsd3 cap bounds the rolling mode
    and the impact at 2 and 5 times the critical dt gains no energy (measured: max E = E0 to
    the last bit). The run warns before its first step."""
    advice = timestep.advise(drop(1e-5, rolling_stiffness=1e4), impact_speed=DROP_SPEED)
    binding = advice.binding
    assert binding.kind == "tangential" and binding.critical_dt < 1e-4
    sim = drop(factor * advice.critical_dt, rolling_stiffness=1e4)
    e, warned = run_energy(sim, round(0.03 / sim.dt), tmp_path / "g.npz")
    full = e.sum(axis=1)
    assert warned and full.max() <= full[0] * (1 + 1e-12)


@pytest.mark.parametrize(("scene", "factor"), [("drop", 5.0), ("drop", 10.0), ("bed", 3.0),
                                               ("bed", 5.0), ("pair", 20.0)])
def test_guard_stops_a_runaway_with_the_last_good_state(scene: str, factor: float,
                                                        tmp_path: Path) -> None:
    """Well above the critical dt the first contact throws a particle further than its
    radius (or turns it more than a radian) in one step. The run warns before its first
    step (TimestepWarning, naming the mode and the safe dt), then the guard stops it at
    that step, before anything is NaN, naming the step, the particle and the likely cause,
    and the last good state it saved loads into the same scene and is finite."""
    build: Callable[[float], Simulation] = {
        "drop": drop, "bed": bed_at, "pair": lambda dt: pair(dt, 1e3, 1e6)}[scene]
    advice = timestep.advise(build(1e-6), **({"impact_speed": DROP_SPEED}
                                             if scene == "drop" else {}))
    dt = factor * advice.critical_dt
    sim = build(dt)
    path = tmp_path / "last.npz"
    with (pytest.warns(TimestepWarning, match="Reduce the time step"),
          pytest.raises(InstabilityError) as info):
        sim.run(round(0.2 / dt), record_every=10**9, guard=path)
    err = info.value
    p = sim.particles
    assert np.isfinite(np.concatenate([p.x, p.v, p.omega])).all()  # stopped before NaN
    text = str(err)
    k = err.particle
    for part in (f"step {err.step}:", f"particle {k} (id {int(p.id[k])})",
                 "critical time step", "reduce the time step", str(path)):
        assert part in text
    assert ("more than the smallest radius" in text) or ("more than 1 rad" in text)
    again = build(dt)
    load_checkpoint(again, err.path)
    assert again.step_count == err.last_good_step < err.step
    q = again.particles
    assert np.isfinite(np.concatenate([q.x, q.v, q.omega])).all()
    assert np.abs(q.v).max() * dt <= q.radius.min() and np.abs(q.omega).max() * dt <= 1.0


#: Above the critical dt, short contacts that gain energy without tripping the guard:
#: (scene, dt / critical dt, material); measured max E / E0: 2.4, 69 and 1.4.
SILENT_GAINS = [("drop", 2.0, {}), ("drop", 2.0, {"eta_r": 10.0}), ("pair", 3.0, {})]


def _silent_gain_scene(scene: str, factor: float, props: dict) -> Simulation:
    if scene == "drop":
        dc = timestep.advise(drop(1e-5, **props), impact_speed=DROP_SPEED).critical_dt
        return drop(factor * dc, **props)
    dc = timestep.advise(pair(1e-6, 1e3, 1e6), impact_speed=0.6).critical_dt
    return pair(factor * dc, 1e3, 1e6)


@pytest.mark.parametrize(("scene", "factor", "props"), SILENT_GAINS)
def test_energy_gain_above_the_critical_dt_is_reported_before_the_run(
        scene: str, factor: float, props: dict, tmp_path: Path) -> None:
    """What happens above the critical dt when a contact lasts only a few steps: the impact
    creates energy (measured max E / E0: 2.4, 69 and 1.4) but no particle moves a radius
    or turns a radian in one step, so the guard does not stop the run: the report is the
    TimestepWarning of the first setup, which names the mode and the largest safe time
    step."""
    sim = _silent_gain_scene(scene, factor, props)
    with pytest.warns(TimestepWarning, match=r"critical time step .* Reduce the time step"):
        timestep.warn_if_unsafe(sim)  # the message of the run's own warning
    e, warned = run_energy(sim, round(0.05 / sim.dt), tmp_path / "g.npz")  # guard silent
    full = e.sum(axis=1)
    assert warned and full.max() > 1.15 * full[0]


# --- every evaluation of a run: the cap, tensile and zero Fn ---------------------------


def record_rolling(monkeypatch: pytest.MonkeyPatch) -> list[tuple[np.ndarray, ...]]:
    """Record ``(fn, stored rolling torque (3, m), capped, rmu, R_r)`` of every updating
    contact evaluation of the stepper (pairs and walls), exactly as computed."""
    calls: list[tuple[np.ndarray, ...]] = []
    original = simulation_module.contact_forces

    def recording(model, tables, geo, itype, hist, *, dt, update_history, record=None):
        out = original(model, tables, geo, itype, hist, dt=dt, update_history=update_history,
                       record=record)
        if update_history and model.rolling is not None:
            calls.append((out.fn.copy(), hist[model.rolling_slice].copy(), out.capped.copy(),
                          tables.rmu[itype, geo.jtype], geo.r_eff.copy()))
        return out

    monkeypatch.setattr(simulation_module, "contact_forces", recording)
    return calls


def cap_violations(calls: list[tuple[np.ndarray, ...]]) -> tuple[int, int, int, float]:
    """(evaluations, tensile ones, capped ones, worst |M| / M_max - 1 of the capped)."""
    fn = np.concatenate([c[0] for c in calls])
    hist = np.concatenate([c[1] for c in calls], axis=1)
    capped = np.concatenate([c[2] for c in calls])
    rmu = np.concatenate([c[3] for c in calls])
    r = np.concatenate([c[4] for c in calls])
    m_max = np.abs(fn) * r * rmu
    mag = np.sqrt((hist * hist).sum(axis=0))
    # the kernel's bound (test_extremes_kernel.py): 8 eps of the cap, plus the subnormal
    # spacing where everything is at 0
    assert np.all(mag <= m_max * (1 + 8 * EPS) + 2 * SUB)
    worst = float(np.max(np.abs(mag[capped] / m_max[capped] - 1), initial=0.0))
    return fn.size, int((fn < 0).sum()), int(capped.sum()), worst


@pytest.mark.parametrize(("rmu", "eta_r", "k_fac"),
                         [(r, e, 2.25) for r in (0.0, 1e-8, 1.0, 10.0) for e in (0.0, 1.0, 10.0)]
                         + [(0.1, 0.3, 1.0), (0.1, 0.3, 1e4)])
def test_impact_keeps_the_cap_at_every_step(rmu: float, eta_r: float, k_fac: float,
                                            monkeypatch: pytest.MonkeyPatch,
                                            tmp_path: Path) -> None:
    """rmu 0, 1e-8, 1, 10 x eta_r 0, 1, 10, and the prefactor 1 and 1e4, on the oblique
    impact at dt 2e-5 s: every evaluation of the run, tensile ones included (the dashpot
    pulls at the end of the impact), stores a rolling torque within 8 eps of M_max = rmu R
    |Fn|, capped ones on the cap, and everything is finite, whatever the dt. Where 2e-5 s
    is below the critical dt the energy stays within B; where it is above (rmu 1 with
    eta_r 10: 1.1 times; rmu 10 with eta_r 1 and 10: 1.2 and 11 times, the rolling
    restraint being stiff and heavily damped), the run warns before its first step."""
    calls = record_rolling(monkeypatch)
    props = dict(rmu=rmu, eta_r=eta_r, rolling_stiffness=k_fac)
    sim = drop(2e-5, **props)
    e, warned = run_energy(sim, 200, tmp_path / "g.npz", every=10)
    n, tensile, capped, worst = cap_violations(calls)
    assert n >= 100 and tensile >= 1  # the end of the impact is tensile
    if rmu > 1e-8:
        assert capped >= 1 and worst <= 8 * EPS
    critical = timestep.advise(drop(1e-5, **props), impact_speed=DROP_SPEED).critical_dt
    above = (rmu, eta_r) in ((1.0, 10.0), (10.0, 1.0), (10.0, 10.0))
    assert (sim.dt > critical) == above
    if above:
        assert warned
    else:
        assert_energy_bounded(sim, e, critical)


def test_advise_is_continuous_as_rmu_goes_to_zero() -> None:
    tiny = timestep.advise(drop(1e-5, rmu=1e-8), impact_speed=DROP_SPEED)
    none = timestep.advise(drop(1e-5, rmu=0.0), impact_speed=DROP_SPEED)
    assert math.isclose(tiny.critical_dt, none.critical_dt, rel_tol=0.01)


def test_rmu_1e_8_is_stable_far_above_the_advised_dt(tmp_path: Path) -> None:
    """What the stepper does at rmu = 1e-8: 5e-4 s (38 times advise's 1.33e-5 s, 0.9 of
    the rmu = 0 value) gives the impact within B, so the advice is what is wrong."""
    advice = timestep.advise(drop(1e-5, rmu=0.0), impact_speed=DROP_SPEED)
    sim = drop(0.9 * advice.critical_dt, rmu=1e-8)
    e, _ = run_energy(sim, round(0.03 / sim.dt), tmp_path / "g.npz")
    assert_energy_bounded(sim, e, advice.critical_dt)


def test_rolling_at_full_mobilisation_stores_exactly_the_cap(
        monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    """roll_plane_base rolls at full mobilisation (from its third step on): every capped
    evaluation stores a torque on the cap to 8 eps (the kernel's scaling, see
    test_extremes_kernel.py), and the next step starts from that torque at the cap."""
    calls = record_rolling(monkeypatch)
    sim = rolling_sphere(dt=1e-4)
    sim.run(400, record_every=400, guard=tmp_path / "g.npz")
    _, _, capped, worst = cap_violations(calls)
    assert capped >= 300 and worst <= 8 * EPS


@pytest.mark.parametrize("torsion", [False, True])
def test_fn_exactly_zero_in_the_stepper(torsion: bool, tmp_path: Path) -> None:
    """A spinning sphere exactly touching the plane (gap 0 is a contact in LIGGGHTS): at the
    run setup the overlap, kn, Fn, the cap and the rolling torque are all exactly zero;
    the run from there is finite and keeps the cap."""
    sim = on_plane(1e-5, torsion=torsion)
    p = sim.particles
    p.x[2] = p.radius
    p.omega[:, 0] = (30.0, -20.0, 10.0)
    sim.setup()
    (wc,) = sim.wall_contacts()
    assert wc["i"].tolist() == [0] and wc["delta"].tolist() == [0.0]
    assert wc["fn"].tolist() == [0.0]
    assert np.array_equal(wc["rolling"], np.zeros((3, 1)))
    assert np.array_equal(p.torque, np.zeros((3, 1)))
    e, _ = run_energy(sim, 300, tmp_path / "g.npz", every=10)
    assert np.isfinite(e).all()


@pytest.mark.parametrize("fraction", [1e-12, 1e-6, 1e-3, 0.1])
def test_overlap_from_1e_12_to_a_tenth_of_the_radius(fraction: float, tmp_path: Path) -> None:
    """A sphere released from an overlap of 1e-12 R to 0.1 R (a stored Hertz energy of
    3e-30 J to 9 times m g R, which launches it at about 1.3 m/s): finite, the guard silent
    at 0.4 of the critical dt of that overlap, the energy within B."""
    def released(dt: float) -> Simulation:
        sim = rolling_sphere(v0=0.1, dt=dt)
        p = sim.particles
        p.x[2] = p.radius * (1 - fraction)
        p.omega[:, 0] = (5.0, 10.0, 2.0)
        return sim

    # the overlap goes from the released one to the equilibrium one (2.7e-3 R): both count
    advice = [timestep.advise(released(1e-5)), timestep.advise(rolling_sphere())]
    sim = released(0.4 * min(a.critical_dt for a in advice))
    e, _ = run_energy(sim, 300, tmp_path / "g.npz")
    assert e[0, 2] > 0
    assert_energy_bounded(sim, e, min(a.critical_dt for a in advice))


# --- relative rotation: parallel to the normal, zero, 1e6 rad/s -------------------------


def spinning_pair(torsion: bool, dt: float = 1e-6) -> Simulation:
    """Two spheres (R 8 mm) pressed together along z, spinning about z at 1e3 and -2e3
    rad/s. Their distance 2^-6 m makes 1/r and so the normal (0, 0, -1) exact."""
    p = Particles.spheres([[0.0, 0.0], [0.0, 0.0], [0.0, 2.0**-6]], [0.008, 0.008],
                          density=2500.0, omega=[[0.0, 0.0], [0.0, 0.0], [1e3, -2e3]])
    return Simulation(p, material(), ContactModel(torsion_torque=torsion), dt=dt)


def test_rotation_parallel_to_the_normal_without_torsion_exerts_nothing(tmp_path) -> None:
    """Torsion off: a relative rotation exactly along an exact normal is removed exactly,
    and the tangential velocity ``delta x w`` of parallel vectors is exactly 0, so the
    spins are kept bit for bit and no torque ever acts. (For a normal that is unit only to
    rounding, what is left is a few ulp of k_r dt |w|: test_extremes_kernel.py.)"""
    sim = spinning_pair(torsion=False)
    spins = sim.particles.omega.copy()
    traj = sim.run(200, record_every=1, guard=tmp_path / "g.npz")
    assert np.array_equal(traj.torque, np.zeros_like(traj.torque))
    assert np.all(traj.omega == spins)


def test_rotation_parallel_to_the_normal_with_torsion_twists(tmp_path: Path) -> None:
    """Torsion on: the relative spin about the normal (3e3 rad/s) winds up the twisting
    spring by k_r dt |w| = 1/140 of the cap per step; meanwhile the dashpot C_r w acts,
    37 times the cap (the damped total is not re-capped, as in LIGGGHTS), and the spin
    decays fast. From the step the spring reaches the cap on, no dashpot: the spin decays
    at 2 M_max / I (equal spheres) to rounding. The total spin angular momentum is
    conserved to rounding throughout (the torques are equal and opposite)."""
    sim = spinning_pair(torsion=True)
    p = sim.particles
    inertia = 0.4 * p.mass * p.radius**2
    l0 = (inertia * p.omega[2]).sum()
    traj = sim.run(400, record_every=1, guard=tmp_path / "g.npz")
    rel = traj.omega[:, 2, 0] - traj.omega[:, 2, 1]  # 3e3 rad/s at the start
    assert np.all(np.diff(rel) < 0) and rel[-1] > 0  # decaying, not reversed
    spin = inertia * traj.omega[:, 2, :]
    # each half-kick rounds I omega by ~1 ulp per sphere: 4 eps per step of |I omega|
    assert np.all(np.abs(spin.sum(axis=1) - l0) <= 4 * EPS * 400 * np.abs(spin).sum(axis=1))
    # velocity Verlet: omega changes by (M_{k-1} + M_k) dt / (2 I) per step, on each sphere
    fn = np.abs(traj.force[:, 2, 0])  # the only force: the normal one (no slip at all)
    m_max = 0.1 * 0.004 * fn  # rmu R* |Fn|
    rate = np.diff(rel) / sim.dt
    at_cap = -(m_max[:-1] + m_max[1:]) / inertia[0]
    assert np.all(rate[:100] < 10 * at_cap[:100])  # the dashpot, before the cap
    np.testing.assert_allclose(rate[-100:], at_cap[-100:], rtol=1e-9)


@pytest.mark.parametrize("torsion", [False, True])
def test_spin_of_1e6_rad_per_s_about_the_wall_normal(torsion: bool, tmp_path: Path) -> None:
    """A sphere resting on the plane spinning at 1e6 rad/s about the normal (dt 1e-7 s, so
    that it turns 0.1 rad per step): torsion off, nothing acts on the spin (kept bit for
    bit); torsion on, the twisting torque is capped at once and the spin decays by exactly
    M_max dt / I per step, M_max = rmu R |Fn| (to 1e-6: Fn is m g to its equilibrium
    rounding)."""
    sim = on_plane(1e-7, torsion=torsion)
    sim.particles.omega[:, 0] = (0.0, 0.0, 1e6)
    traj = sim.run(100, record_every=1, guard=tmp_path / "g.npz")
    spin = traj.omega[:, 2, 0]
    assert np.isfinite(traj.omega).all()
    if not torsion:
        assert np.all(spin == 1e6)
        return
    p = sim.particles
    inertia = 0.4 * p.mass[0] * p.radius[0] ** 2
    m_max = 0.1 * p.radius[0] * p.mass[0] * G
    np.testing.assert_allclose(np.diff(spin)[1:], -m_max * sim.dt / inertia, rtol=1e-6)


def test_1e6_rad_per_s_at_the_reference_dt_is_stopped_by_the_guard(tmp_path: Path) -> None:
    """At dt 1e-5 s a sphere spinning at 1e6 rad/s turns 10 rad per step: velocity Verlet
    cannot integrate that, and the guard says so at the first step."""
    sim = rolling_sphere(v0=0.0, dt=1e-5)
    sim.particles.omega[:, 0] = (1e6, 0.0, 0.0)
    with pytest.raises(InstabilityError,
                       match=r"step 1: particle 0 \(id 1\) turned 9\.\d+ rad in one step"):
        sim.run(10, guard=tmp_path / "g.npz")


def test_zero_rotation_stays_exactly_zero(tmp_path: Path) -> None:
    """A sphere at rest at its equilibrium overlap: no relative rotation, no slip: the
    rolling and tangential histories stay exactly zero, omega and the horizontal velocity
    exactly 0 (only v_z carries the rounding of m g against Fn)."""
    sim = rolling_sphere(v0=0.0, dt=1e-4)
    traj = sim.run(1000, record_every=10, guard=tmp_path / "g.npz")
    assert np.all(traj.omega == 0.0) and np.all(traj.v[:, :2] == 0.0)
    (wc,) = sim.wall_contacts()
    assert np.all(wc["history"] == 0.0)


# --- subnormal numbers ---------------------------------------------------------------


@pytest.mark.parametrize("scene", ["sphere", "pair"])
def test_subnormal_state_runs_without_floating_point_exceptions(scene: str,
                                                                tmp_path: Path) -> None:
    """Subnormal velocities and angular velocities (5e-324 to 1e-310) on a resting sphere
    and on a pair in contact: no overflow, invalid operation or division by zero anywhere
    in the step (all trapped), every warning an error, the state finite."""
    if scene == "sphere":
        sim = rolling_sphere(v0=0.0, dt=1e-5)
        p = sim.particles
        p.v[:, 0] = (5e-324, -1e-320, 3e-310)
        p.omega[:, 0] = (1e-310, 5e-324, -2.5e-320)
    else:
        sim = spinning_pair(torsion=True)
        p = sim.particles
        p.v[:] = [[5e-324, -5e-324], [1e-315, 0.0], [0.0, -1e-310]]
        p.omega[:] = [[1e-320, 0.0], [0.0, -5e-324], [2e-310, 0.0]]
    with warnings.catch_warnings(), np.errstate(over="raise", invalid="raise",
                                                divide="raise"):
        warnings.simplefilter("error")
        traj = sim.run(200, record_every=1, guard=tmp_path / "g.npz")
    assert all(np.isfinite(a).all() for a in (traj.x, traj.v, traj.omega, traj.force,
                                              traj.torque))


# --- the numbers of docs/stability.md ------------------------------------------------------


def _report(path: Path) -> None:
    """Print the measured energy rises, bounds and gains that docs/stability.md quotes."""
    print("below the critical dt: max rise of E, the bound B, T + V rise / U_el,max")
    below: list[tuple[str, Callable[[float], Simulation], float, float, float, int]] = []
    roll_dc = timestep.advise(rolling_sphere()).critical_dt
    for dt in (1e-3, 5e-4, 1e-4):
        below.append((f"rolling sphere dt {dt:g} s", lambda d: rolling_sphere(dt=d), dt,
                      roll_dc, min(round(0.8 / dt), 1000) * dt, 1))
    drop_dc = timestep.advise(drop(1e-5), impact_speed=DROP_SPEED).critical_dt
    for f in (0.05, 0.1, 0.5, 0.9):
        below.append((f"dropped sphere {f:g} dt_c", drop, f * drop_dc, drop_dc, 0.1, 1))
    for rr, mr in ((1.0, 1.0), (1e3, 1.0), (1.0, 1e6), (1e3, 1e6)):
        dc = timestep.advise(pair(1e-6, rr, mr), impact_speed=0.6).critical_dt
        for f in (0.4, 0.9):
            below.append((f"pair R ratio {rr:g}, m ratio {mr:g}, {f:g} dt_c",
                          lambda d, rr=rr, mr=mr: pair(d, rr, mr), f * dc, dc, 30 * dc, 1))
    bed_dc = timestep.advise(bed(3)).critical_dt
    below.append(("bed 0.9 dt_c", bed_at, 0.9 * bed_dc, bed_dc, 0.1, 4))
    for label, build, dt, dc, duration, every in below:
        sim = build(dt)
        e, _ = run_energy(sim, round(duration / dt), path, every=every)
        got = assert_energy_bounded(sim, e, dc)
        print(f"  {label:45s} dt/dt_c {dt / dc:5.3f}  rise {got['rise']:9.3g} J  "
              f"B {got['bound']:9.3g} J  rise/B {got['rise'] / got['bound']:9.2g}  "
              f"(T+V) rise/U_el,max {got['counted_rise'] / got['elastic_max']:5.3f}")
    print("above the critical dt: max E / E0 over the run (the guard silent)")
    above = [(f"rolling sphere {f:g} dt_c", rolling_sphere(dt=f * roll_dc), 0.3)
             for f in (1.2, 2.0, 5.0)]
    stiff = timestep.advise(drop(1e-5, rolling_stiffness=1e4), impact_speed=DROP_SPEED)
    above += [(f"rollingStiffness 1e4, {f:g} dt_c",
               drop(f * stiff.critical_dt, rolling_stiffness=1e4), 0.03) for f in (2.0, 5.0)]
    above += [(f"{scene} {factor:g} dt_c {props or ''}",
               _silent_gain_scene(scene, factor, props), 0.05)
              for scene, factor, props in SILENT_GAINS]
    for label, sim, duration in above:
        e, warned = run_energy(sim, round(duration / sim.dt), path)
        full = e.sum(axis=1)
        print(f"  {label:45s} max E / E0 - 1 = {full.max() / full[0] - 1:9.3g}  "
              f"(warned: {warned})")
    print("far above: the guard")
    for scene, factor in (("drop", 5.0), ("drop", 10.0), ("bed", 3.0), ("bed", 5.0),
                          ("pair", 20.0)):
        build = {"drop": drop, "bed": bed_at, "pair": lambda dt: pair(dt, 1e3, 1e6)}[scene]
        dc = timestep.advise(build(1e-6), **({"impact_speed": DROP_SPEED}
                                             if scene == "drop" else {})).critical_dt
        sim = build(factor * dc)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", TimestepWarning)
                sim.run(round(0.2 / sim.dt), record_every=10**9, guard=path)
        except InstabilityError as err:
            print(f"  {scene} {factor:g} dt_c: stopped at step {err.step}: "
                  f"{str(err).split(': ', 1)[1].split('. The')[0]}")
    print("the cap: worst | |M_hist| / (rmu R |Fn|) - 1 | of the capped evaluations")
    with pytest.MonkeyPatch.context() as mp:
        calls = record_rolling(mp)
        rolling_sphere(dt=1e-4).run(400, record_every=400, guard=path)
        n, _, capped, worst = cap_violations(calls)
    print(f"  rolling sphere dt 1e-4 s: {capped} of {n} capped, worst {worst:.3g} "
          f"({worst / EPS:.2f} eps)")


if __name__ == "__main__":  # python tests/test_extremes_stepper.py
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        _report(Path(folder) / "last.npz")
