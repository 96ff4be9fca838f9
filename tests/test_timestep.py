"""Time-step advice: LIGGGHTS' check/timestep/gran fractions and the critical time steps.

* The three fractions of ``fix check/timestep/gran`` against what LIGGGHTS 3.8.0 printed on
  the nine reference decks (``tests/data/timestep/``, made by ``tests/make_timestep_golden.py``),
  from LIGGGHTS' dumped state and from the state of ``epsd3 run``; live against a fresh
  LIGGGHTS run when ``liggghts`` is on PATH.
* The critical time steps against the stepper itself: bisection on dt between runs that come
  to rest and runs that do not, for the reference sphere-on-plane scene (the tangential spring
  with rotation, restrained by epsd3), without rolling resistance (the tangential spring alone)
  and without tangential and rolling models (the normal spring-dashpot).
"""

from __future__ import annotations

import io
import json
import math
import shutil
import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import make_timestep_golden as golden
from epsd3.analysis.check import check_script
from epsd3.analysis.scenes import equilibrium_overlap, material, rolling_sphere
from epsd3.dem import stability as timestep
from epsd3.dem.fixes import Gravity
from epsd3.dem.model import ContactModel
from epsd3.dem.particles import Particles
from epsd3.dem.simulation import Simulation
from epsd3.dem.timestep_advice import Mode
from epsd3.dem.timestep_gran import check_timestep_gran
from epsd3.dem.walls import PlaneWall
from epsd3.errors import InputError, TimestepWarning
from epsd3.liggghts.script import run_script
from epsd3.material.properties import PropertyRegistry
from refdata import REFERENCE

GOLDEN = json.loads(golden.GOLDEN.read_text())
CASES = sorted(GOLDEN["cases"])
LIGGGHTS = shutil.which("liggghts")
RTOL = GOLDEN["rtol"]  # 1e-12: same operations in the same order as the C++ (see its note)


def deck(name: str):
    return REFERENCE / name / f"in.{name}"


def printed(name: str, step: int) -> np.ndarray:
    return np.array([float(v) for v in GOLDEN["cases"][name]["printed"][str(step)]])


def golden_particles(name: str) -> tuple[Particles, np.ndarray]:
    s = GOLDEN["cases"][name]["state"]
    n = len(s["id"])
    p = Particles.spheres(np.zeros((3, n)), s["radius"], mass=s["mass"],
                          v=[s["vx"], s["vy"], s["vz"]], type=np.array(s["type"], int),
                          id=np.array(s["id"], int))
    return p, np.array(s["density"])


# ----------------------------------------------------------------------------- LIGGGHTS check
def test_golden_covers_every_reference_deck() -> None:
    assert sorted(p.parent.name for p in golden.decks()) == CASES
    assert len(CASES) == 9


@pytest.mark.parametrize("name", CASES)
def test_fractions_reproduce_liggghts_printed_values(name: str) -> None:
    case = GOLDEN["cases"][name]
    p, density = golden_particles(name)
    reg = PropertyRegistry.from_liggghts(deck(name))
    want = printed(name, case["state_step"])
    got = check_timestep_gran(reg, p, dt=case["dt"], skin=case["skin"],
                              density=density)
    np.testing.assert_allclose(got.vector, want, rtol=RTOL, atol=0)
    # the density from mass and radius (what a Simulation has) is as good: it inverts
    # LIGGGHTS' `set density` to 1e-16
    derived = check_timestep_gran(reg, p, dt=case["dt"], skin=case["skin"])
    np.testing.assert_allclose(derived.vector, want, rtol=RTOL, atol=0)


def test_resting_state_gives_liggghts_hertz_time_of_a_million_seconds() -> None:
    # pair_torsion_on barely moves (v_rel ~ 1e-16 < 1e-13): LIGGGHTS then uses t_H = 1e6 s
    assert printed("pair_torsion_on", 5)[1] == 1e-5 / 1e6
    p, density = golden_particles("pair_torsion_on")
    reg = PropertyRegistry.from_liggghts(deck("pair_torsion_on"))
    got = check_timestep_gran(reg, p, dt=1e-5, skin=0.002, density=density)
    assert got.hertz_time == 1e6 and got.v_rel < 1e-13


@pytest.mark.parametrize("name", [c for c in CASES if c != "pile_small_epsd3"])
def test_fractions_from_the_state_of_epsd3_run(name: str, tmp_path) -> None:
    # the pile draws random diameters, which epsd3 run refuses; every other deck runs
    (tmp_path / "in.cut").write_text(golden.cut_deck(deck(name).read_text()))
    result = run_script(tmp_path / "in.cut", log=io.StringIO())
    sim = result.simulation
    assert sim is not None and sim.step_count == golden.STEPS
    reg = PropertyRegistry.from_liggghts(deck(name))
    got = check_timestep_gran(reg, sim.particles, dt=sim.dt, skin=sim.neighbor.skin,
                              dimension=sim.dimension)
    np.testing.assert_allclose(got.vector, printed(name, golden.STEPS), rtol=RTOL, atol=0)


@pytest.mark.liggghts
@pytest.mark.skipif(LIGGGHTS is None, reason="the liggghts binary is not on PATH "
                    "(apt-get install liggghts)")
def test_golden_file_is_what_liggghts_prints_now() -> None:
    fresh = golden.generate(LIGGGHTS)
    for name in CASES:
        assert fresh["cases"][name]["printed"] == GOLDEN["cases"][name]["printed"], name
        assert fresh["cases"][name]["state"] == GOLDEN["cases"][name]["state"], name


def test_liggghts_warning_texts() -> None:
    p, density = golden_particles("roll_plane_base")
    reg = PropertyRegistry.from_liggghts(deck("roll_plane_base"))
    check = check_timestep_gran(reg, p, dt=1e-3, skin=5e-4, density=density)
    texts = check.warnings(0.2, 0.2)
    assert texts[0] == f"time-step is {check.fraction_rayleigh * 100:f} % of rayleigh time"
    assert any(t.startswith("time step too large or skin too small") for t in texts)
    with pytest.raises(InputError, match="`dt`"):
        check_timestep_gran(reg, p, dt=0.0, skin=0.002)
    with pytest.raises(InputError, match="`density`"):
        check_timestep_gran(reg, p, dt=1e-5, skin=0.002, density=[1.0, 2.0])


# ----------------------------------------------------------------------------- one mode
@given(st.floats(1.0, 1e5), st.floats(0.0, 3.0))
def test_critical_dt_is_the_stability_limit_of_the_stepper_update(omega: float,
                                                                   zeta: float) -> None:
    """``u' = -w^2 q - 2 zeta w u`` advanced as the stepper does: the drift with the half-step
    velocity, the force (spring at the new position, dashpot with that half-step velocity),
    the kick. Its one-step map must be stable just below dt_c and grow just above."""
    dt_c = float(timestep.critical_dt(omega, zeta))

    def radius(h: float) -> float:
        # columns: the images of (q, u) = (1, 0) and (0, 1) after one step
        cols = []
        for q, u in ((1.0, 0.0), (0.0, 1.0)):
            q = q + h * u
            u = u - h * (omega * omega * q + 2.0 * zeta * omega * u)
            cols.append((q, u))
        return float(np.abs(np.linalg.eigvals(np.array(cols).T)).max())

    assert radius(0.999 * dt_c) <= 1.0 + 1e-12
    assert radius(1.001 * dt_c) > 1.0
    assert math.isinf(float(timestep.critical_dt(0.0, 0.3)))


# ----------------------------------------------------------------------------- the stepper
def resting_sphere(dt: float, model: ContactModel, *, vx: float = 0.0,
                   vz: float = 0.0) -> Simulation:
    """The reference sphere (R 1 cm, 2500 kg/m^3, material of roll_plane_base) at its static
    overlap on a zplane, with a small kick."""
    reg = material()
    probe = Particles.spheres(np.zeros((3, 1)), 0.01, density=2500.0)
    delta = equilibrium_overlap(float(probe.mass[0]) * 9.81, 0.01, float(probe.mass[0]), reg)
    p = Particles.spheres([[0.0], [0.0], [0.01 - delta]], 0.01, density=2500.0,
                          v=[[vx], [0.0], [vz]])
    return Simulation(p, reg, model, dt=dt, fixes=[Gravity((0.0, 0.0, -9.81)),
                                                   PlaneWall("zplane", 0.0)])


def settles(sim: Simulation, duration: float, tail: float, measure, threshold: float,
            blow_up: float = math.inf) -> float:
    """Run ``duration`` s; the largest ``measure(particles)`` over the last ``tail`` s, or inf
    when that exceeds ``threshold`` or the measure exceeded ``blow_up`` at any step (a
    perturbation that grows has shown the instability, whatever happens after)."""
    with warnings.catch_warnings():  # these runs are above the safe step on purpose
        warnings.simplefilter("ignore", TimestepWarning)
        sim.setup()
        steps = math.ceil(duration / sim.dt)
        worst = 0.0
        for k in range(steps):
            sim.step()
            now = measure(sim.particles)
            if now > blow_up:
                return math.inf
            if (k + 1) * sim.dt > duration - tail:
                worst = max(worst, now)
                if worst > threshold:
                    return math.inf
    return worst


def bisect_limit(at_rest, lo: float, hi: float, halvings: int) -> tuple[float, float]:
    assert at_rest(lo), "the lower bracket must come to rest"
    assert not at_rest(hi), "the upper bracket must not come to rest"
    for _ in range(halvings):
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if at_rest(mid) else (lo, mid)
    return lo, hi


def test_reference_rolling_case_limit_is_the_tangential_mode_with_rotation() -> None:
    """roll_plane_base (rolling_sphere with the reference parameters) rolls to rest at 0.71 s.

    Came to rest: speed and R |omega| stay below 1e-6 m/s over the last 0.2 s of 1.5 s (a
    stable run is at 1e-8 there, once the rocking on the rolling spring has died out); above
    the limit the slip and rolling oscillation grows until the spring slides and the cap
    holds it at ~3e-3 m/s, for ever.
    """
    pred = timestep.advise(rolling_sphere())
    mode = pred.binding
    assert mode is not None and mode.kind == "tangential" and mode.wall
    assert 1.0e-3 < mode.critical_dt < 1.1e-3  # the "near 1.05e-3 s"

    def speed(p: Particles) -> float:
        return max(float(np.abs(p.v[:, 0]).max()), 0.01 * float(np.abs(p.omega[:, 0]).max()))

    def at_rest(dt: float) -> bool:
        return settles(rolling_sphere(dt=dt), 1.5, 0.2, speed, 1e-6) < 1e-6

    assert settles(rolling_sphere(dt=1.5 * mode.critical_dt), 1.5, 0.2, speed, 1e-4) > 1e-4
    lo, hi = bisect_limit(at_rest, 0.5 * mode.critical_dt, 1.5 * mode.critical_dt, 6)
    empirical = math.sqrt(lo * hi)  # bracket 3.5 % wide
    print(f"predicted {mode.critical_dt:.5g} s, empirical limit in [{lo:.5g}, {hi:.5g}] s")
    assert abs(empirical / mode.critical_dt - 1.0) < 0.10


def test_limit_without_rolling_resistance_is_the_one_degree_of_freedom_formula() -> None:
    """rolling=None: the tangential spring alone with ``1/A = m I/(I + m c_r^2)``. A kick of
    1e-6 m/s keeps the contact linear (it sticks); its slip velocity decays below a thousandth
    of the kick within 0.4 s (stable) or grows beyond ten times the kick (unstable)."""
    model = ContactModel("hertz", "history", None)
    mode = next(m for m in timestep.advise(resting_sphere(1e-5, model)).modes
                if m.kind == "tangential")
    assert mode.note == ""

    def slip(p: Particles) -> float:
        return abs(float(p.v[0, 0] - (0.01 - 0.5 * (0.01 - p.x[2, 0])) * p.omega[1, 0]))

    def at_rest(dt: float) -> bool:
        return settles(resting_sphere(dt, model, vx=1e-6), 0.4, 0.1, slip, 1e-9, 1e-5) < 1e-9

    lo, hi = bisect_limit(at_rest, 0.5 * mode.critical_dt, 1.5 * mode.critical_dt, 6)
    print(f"predicted {mode.critical_dt:.5g} s, empirical limit in [{lo:.5g}, {hi:.5g}] s")
    assert abs(math.sqrt(lo * hi) / mode.critical_dt - 1.0) < 0.10
    # the effective mass matters: with the mass m alone (rotation ignored) the prediction
    # would be 2.2x larger (omega 1/sqrt(3.5), zeta alike) and far outside the bracket
    assert hi < 1.5 * mode.critical_dt


def test_limit_of_the_normal_mode_uses_the_tangent_stiffness() -> None:
    """tangential=None, rolling=None: only the normal spring-dashpot. A vertical kick of 1e-6
    m/s (linear: the overlap changes by 0.01 %) decays below a thousandth of itself within
    0.4 s (stable) or grows beyond ten times the kick (unstable; left to itself it grows until
    the sphere leaves the wall, and the bouncing can end at rest by chance)."""
    model = ContactModel("hertz", None, None)
    mode = timestep.advise(resting_sphere(1e-5, model)).binding
    assert mode is not None and mode.kind == "normal"

    def vz(p: Particles) -> float:
        return abs(float(p.v[2, 0]))

    def at_rest(dt: float) -> bool:
        return settles(resting_sphere(dt, model, vz=1e-6), 0.4, 0.1, vz, 1e-9, 1e-5) < 1e-9

    lo, hi = bisect_limit(at_rest, 0.5 * mode.critical_dt, 1.5 * mode.critical_dt, 6)
    print(f"predicted {mode.critical_dt:.5g} s, empirical limit in [{lo:.5g}, {hi:.5g}] s")
    assert abs(math.sqrt(lo * hi) / mode.critical_dt - 1.0) < 0.10
    # the secant k_n instead of dFn/d(delta) = 1.5 k_n would predict 1.17x more (omega
    # 1/sqrt(1.5), zeta sqrt(1.5) times larger), outside the bracket
    assert hi < 1.15 * mode.critical_dt


# ----------------------------------------------------------------------------- advice
def test_modes_of_a_wall_contact_follow_their_formulas() -> None:
    sim = rolling_sphere()
    advice = timestep.advise(sim)
    modes = {m.kind: m for m in advice.modes}
    assert set(modes) == {"normal", "tangential", "rolling"}
    p = sim.particles
    m, r = float(p.mass[0]), 0.01
    delta = r - float(p.x[2, 0])
    y, g, beta = (float(t[1, 1]) for t in (sim.tables.y_eff, sim.tables.g_eff, sim.tables.beta))
    s_n = 2.0 * y * math.sqrt(r * delta)
    assert modes["normal"].omega == pytest.approx(math.sqrt(s_n / m), rel=1e-12)
    assert modes["normal"].damping_ratio == pytest.approx(-math.sqrt(5 / 6) * beta, rel=1e-12)
    k_r = 2.25 * (4 / 3 * y * math.sqrt(r * delta)) * 0.1**2 * r**2
    assert modes["rolling"].omega == pytest.approx(math.sqrt(k_r / (1.4 * m * r * r)), rel=1e-12)
    assert modes["rolling"].damping_ratio == pytest.approx(0.3, rel=1e-12)
    assert modes["tangential"].source == "1 contact"
    # without rolling resistance the tangential mode is the one-degree-of-freedom formula
    free = {m.kind: m for m in timestep.advise(resting_sphere(1e-5, ContactModel(
        "hertz", "history", None))).modes}["tangential"]
    c_r, inertia = r - 0.5 * delta, 0.4 * m * r * r
    k_t = 8.0 * g * math.sqrt(r * delta)
    assert free.omega == pytest.approx(math.sqrt(k_t * (1 / m + c_r**2 / inertia)), rel=1e-9)
    assert f"{free.critical_dt:.4g} s without them" in modes["tangential"].note
    assert advice.binding is modes["tangential"] and advice.ok
    assert advice.safe_dt == pytest.approx(timestep.DEFAULT_SAFETY * advice.critical_dt)


def test_pair_and_non_integrated_particles() -> None:
    """Two touching spheres of two types: one pair mode set; if j is outside fix nve/sphere
    the normal mobility is 1/m_i alone (the LIGGGHTS meff still sets the dashpot)."""
    reg = PropertyRegistry(2)
    reg.set("youngsModulus", "peratomtype", [1e7, 2e7])
    reg.set("poissonsRatio", "peratomtype", [0.3, 0.25])
    for name, v in (("coefficientRestitution", 0.5), ("coefficientFriction", 0.5),
                    ("coefficientRollingFriction", 0.1),
                    ("coefficientRollingViscousDamping", 0.3)):
        reg.set(name, "peratomtypepair", [[v, v], [v, v]])
    reg.set("rollingStiffness", "scalar", 2.25)
    p = Particles.spheres([[0.0, 0.0], [0.0, 0.0], [0.0, 0.0179]], [0.01, 0.008],
                          density=2500.0, type=[1, 2])
    both = timestep.advise(Simulation(p, reg, ContactModel(), dt=1e-5))
    one = timestep.advise(Simulation(p, reg, ContactModel(), dt=1e-5, integrate=[1]))
    nb = next(m for m in both.modes if m.kind == "normal")
    n1 = next(m for m in one.modes if m.kind == "normal")
    assert nb.pair == (1, 2) and not nb.wall and n1.pair == (1, 2)
    ratio = (1 / p.mass[0] + 1 / p.mass[1]) / (1 / p.mass[1])
    assert (nb.omega / n1.omega) ** 2 == pytest.approx(ratio, rel=1e-12)
    # both touch nothing else: only the type pair 1-2 is reported
    assert {m.label for m in both.modes} == {"1-2"}


def test_type_pairs_that_do_not_touch_yet_use_an_impact_overlap() -> None:
    """A sphere 1 cm above a wall falling at 1 m/s (no gravity, e = 1): the prospective
    normal mode is evaluated at the largest overlap of the impact, which the stepper reaches
    (to 0.5 %, the step's resolution at dt = 1e-6 s)."""
    reg = material(restitution=1.0)
    p = Particles.spheres([[0.0], [0.0], [0.02]], 0.01, density=2500.0, v=[[0.0], [0.0], [-0.5]])
    model = ContactModel("hertz", None, None)
    sim = Simulation(p, reg, model, dt=1e-6, fixes=[PlaneWall("zplane", 0.0)])
    advice = timestep.advise(sim)
    mode = advice.binding
    assert mode is not None and mode.source.startswith("impact 1 m/s")
    assert "twice the largest particle speed" in advice.assumptions[0]
    # the impact happens at 2 v_max = 1 m/s: run it with that speed
    p2 = Particles.spheres([[0.0], [0.0], [0.0101]], 0.01, density=2500.0,
                           v=[[0.0], [0.0], [-1.0]])
    sim2 = Simulation(p2, reg, model, dt=1e-6, fixes=[PlaneWall("zplane", 0.0)])
    sim2.setup()
    deepest = 0.0
    for _ in range(4000):
        sim2.step()
        deepest = max(deepest, 0.01 - float(sim2.particles.x[2, 0]))
    assert deepest == pytest.approx(mode.overlap, rel=5e-3)
    stated = timestep.advise(sim, overlap=1e-5).binding
    assert stated is not None and stated.overlap == 1e-5 and stated.source == "stated 1e-05 m"


def test_warn_if_unsafe_names_mode_pair_and_safe_dt_and_changes_nothing() -> None:
    sim = rolling_sphere(dt=5e-4)
    before = [a.copy() for a in (sim.particles.x, sim.particles.v, sim.particles.omega)]
    with pytest.warns(TimestepWarning) as record:
        advice = timestep.warn_if_unsafe(sim)
    text = str(record[0].message)
    assert "tangential spring with rotation" in text
    assert "particle type 1 on wall type 1" in text
    assert f"largest safe time step is {advice.safe_dt:.4g} s" in text
    assert "Reduce the time step" in text
    assert not advice.ok and issubclass(TimestepWarning, UserWarning)
    for a, b in zip(before, (sim.particles.x, sim.particles.v, sim.particles.omega),
                    strict=True):
        assert np.array_equal(a, b)
    assert sim.step_count == 0 and sim.pairs.builds == 0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert timestep.warn_if_unsafe(rolling_sphere(dt=1e-5)).ok
        assert timestep.warn_if_unsafe(rolling_sphere(dt=5e-4), safety=0.6).ok


def _mixed_scenes() -> list[Simulation]:
    """Scenes whose advice differs: rolling spheres of several rmu and time steps (one unsafe),
    one without rolling friction (no coupled solve), two types and a pair, and one at rest on
    nothing (no contact at all)."""
    lone = Simulation(Particles.spheres([[0.0], [0.0], [1.0]], 0.01, density=2500.0),
                      material(), ContactModel(), dt=1e-5)
    pair = Simulation(Particles.spheres([[0.0, 0.0199], [0.0, 0.0], [0.0, 0.0]], 0.01,
                                        density=2500.0, v=[[0.1, -0.1], [0, 0], [0, 0]]),
                      material(), ContactModel(), dt=1e-5)
    return [rolling_sphere(rmu=0.05), rolling_sphere(rmu=0.4, dt=5e-4),
            rolling_sphere(rmu=0.2, eta_r=0.0), lone, pair,
            rolling_sphere(model=ContactModel(rolling=None)), rolling_sphere(rmu=0.1)]


def test_advise_many_is_each_scenes_advice_to_the_bit() -> None:
    """One coupled solve for all the scenes gives every scene the advice it gets alone."""
    sims = _mixed_scenes()
    assert timestep.advise_many(sims) == [timestep.advise(s) for s in sims]
    assert timestep.advise_many([]) == []


def test_warn_if_unsafe_many_warns_as_each_scene_alone() -> None:
    sims = _mixed_scenes()
    with pytest.warns(TimestepWarning) as many:
        timestep.warn_if_unsafe_many(sims)
    alone = []
    for sim in sims:
        with warnings.catch_warnings(record=True) as got:
            warnings.simplefilter("always")
            timestep.warn_if_unsafe(sim)
        alone += [str(w.message) for w in got]
    assert [str(w.message) for w in many] == alone and len(alone) == 1


def test_advice_arguments_are_validated() -> None:
    sim = rolling_sphere()
    for bad in (0.0, 1.5, math.nan):
        with pytest.raises(InputError, match="`safety`"):
            timestep.advise(sim, safety=bad)
    with pytest.raises(InputError, match="`overlap`"):
        timestep.advise(sim, overlap=-1.0)
    with pytest.raises(InputError, match="`impact_speed`"):
        timestep.advise(sim, impact_speed=math.inf)


def test_epsd3_check_prints_the_advice() -> None:
    report = check_script(deck("roll_plane_base"))
    assert report.timestep is not None and report.timestep.binding.kind == "tangential"
    text = report.render()
    assert "Timestep advice (dt = 1e-05 s" in text
    assert "LIGGGHTS fix check/timestep/gran: dt/t_rayleigh = 0.0115554" in text
    # the pile's radii come from random(): check draws LIGGGHTS' numbers, so its advice is for
    # the smallest sphere LIGGGHTS made (initial.csv's), to the bit
    pile = check_script(deck("pile_small_epsd3"))
    radii = np.loadtxt(deck("pile_small_epsd3").parent / "initial.csv", delimiter=",",
                       skiprows=1, usecols=2)
    assert pile.timestep is not None and pile.timestep.gran.r_min == radii.min()
    assert "Timestep advice (dt = 1e-05 s" in pile.render()


# ----------------------------------------------------------------------------- extremes
@given(st.floats(1.0, 1e5), st.floats(1e2, 1e200))
def test_critical_dt_of_a_heavily_damped_mode_does_not_cancel(omega: float, zeta: float) -> None:
    """``sqrt(1 + zeta^2) - zeta`` is 0 in float64 from zeta ~ 1e8 (eta_r 1e10 gave a critical
    step of 0 and a ZeroDivisionError in check); the limit is ``1 / (omega zeta)``."""
    dt_c = float(timestep.critical_dt(omega, zeta))
    assert dt_c > 0
    assert dt_c == pytest.approx(2.0 / (omega * (math.sqrt(1.0 + zeta * zeta) + zeta)),
                                 rel=1e-15)
    assert float(timestep.critical_dt(math.inf, 0.3)) == 0.0  # an infinitely stiff spring


def _coupled_limit(sim: Simulation, rolling: Mode) -> float:
    """The slip + rolling critical step when the rolling spring dwarfs the tangential one: the
    rotation alone, mobility ``a22 = (c_r / (R - delta)) / I`` instead of epsd3's ``1 / I_r``."""
    r = float(sim.particles.radius[0])
    ratio = math.sqrt(3.5 * (r - 0.5 * rolling.overlap) / (r - rolling.overlap))  # a22 I_r
    return float(timestep.critical_dt(rolling.omega * ratio, rolling.damping_ratio * ratio))


@pytest.mark.parametrize("rmu, eta_r", [(1e20, 0.3), (1e21, 0.3), (1e21, 1e11), (0.1, 1e11)])
def test_advice_for_rolling_parameters_liggghts_accepts(rmu: float, eta_r: float) -> None:
    """rmu above ~1e20 or eta_r above ~1e10 gave a coupled critical step of 0 (the scan began
    at the tangential step, 1e20 times too long) and a ZeroDivisionError."""
    sim = rolling_sphere(rmu=rmu, eta_r=eta_r)
    advice = timestep.advise(sim)
    modes = {m.kind: m for m in advice.modes}
    rolling = modes["rolling"]
    assert rolling.critical_dt == pytest.approx(
        2.0 / (rolling.omega * (math.sqrt(1 + eta_r**2) + eta_r)), rel=1e-14)
    assert modes["tangential"].critical_dt == pytest.approx(_coupled_limit(sim, rolling),
                                                            rel=1e-6)
    assert advice.binding is modes["tangential"] and not advice.ok
    assert advice.critical_dt > 0 and math.isfinite(advice.fraction)
    assert f"is {advice.fraction:.3g} of the critical time step" in advice.message()


def test_advice_for_a_rolling_stiffness_beyond_float64() -> None:
    """rmu 1e160 makes k_r inf: LinAlgError before; now a critical step of 0, said as such."""
    advice = timestep.advise(rolling_sphere(rmu=1e160))
    modes = {m.kind: m for m in advice.modes}
    for kind in ("rolling", "tangential"):
        assert (modes[kind].critical_dt, modes[kind].omega) == (0.0, math.inf)
    assert math.isfinite(modes["normal"].critical_dt)  # the other modes are unchanged
    assert advice.fraction == math.inf and not advice.ok
    text = advice.render()
    assert "modes have a stiffness or damping beyond the float64 range, so no time step is " \
           "stable: lower the rolling stiffness" in text
    row = next(line for line in text.splitlines() if line.strip().startswith("rolling rocking"))
    assert row.split()[3:7] == ["inf", "-", "0", "0"]  # omega, zeta, critical, safe


def test_advice_for_a_speed_beyond_float64_squared() -> None:
    """|v| 1e200 m/s: a RuntimeWarning (fatal under -W error) and an advice of "OK"."""
    sim = rolling_sphere(v0=1e200)
    with pytest.raises(InputError, match="a particle speed squares beyond float64"):
        timestep.advise(sim)
    assert timestep.advise(sim, impact_speed=1.0).modes  # a stated speed needs no |v|^2
    reg = material()
    gran = check_timestep_gran(reg, sim.particles, dt=1e-5, skin=0.002)
    assert (gran.v_rel, gran.fraction_skin, gran.fraction_hertz) == (math.inf,) * 3  # no
    # ZeroDivisionError: the Hertz time of an infinite impact speed is 0
