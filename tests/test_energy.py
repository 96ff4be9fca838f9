"""The energy ledger (``epsd3.dem.energy``, ``docs/energy.md``): closure within the derived
bound on the rolling, pair, pile and bed scenes, the bound's order in dt, the signs of the
dissipations, a hand-checked bounce, the stiffening of the incremental springs, and no bit
of any trajectory changed by the ledger."""

from __future__ import annotations

import io
import math
from dataclasses import fields
from pathlib import Path
from typing import ClassVar

import numpy as np
import pytest

import liggghts_scenes as ls
from epsd3.analysis.check import check_script
from epsd3.analysis.scenes import equilibrium_overlap, material, rolling_sphere
from epsd3.dem.energy import (
    DISSIPATION_TERMS,
    FLOW_TERMS,
    STATE_TERMS,
    EnergyLedger,
    EnergyRecord,
)
from epsd3.dem.fixes import AddForce, Gravity
from epsd3.dem.integrate import NveSphere
from epsd3.dem.model import ContactModel
from epsd3.dem.particles import Particles
from epsd3.dem.simulation import Simulation, Trajectory
from epsd3.dem.walls import PlaneWall
from epsd3.errors import InputError
from epsd3.laws import registry
from epsd3.laws.base import Requirement, RollingLaw
from epsd3.liggghts.script import run_script
from epsd3.testing.reference_case import CASES as DECKS
from scene_bed import bed
from test_pile import pile_simulation


def _with_dt(sim: Simulation, dt: float) -> Simulation:
    """The scene ``sim`` at another time step (a fresh scene, nothing run yet)."""
    sim.dt = dt
    sim.integrator = NveSphere(sim.particles, None, dt, sim.dimension)
    return sim


def _ledgered(sim: Simulation) -> Simulation:
    sim.energy = EnergyLedger(sim)
    return sim


def _pair(dt: float) -> Simulation:
    return ls.simulation(ls.pair_on_plane(dt=dt))


def _rolling(dt: float) -> Simulation:
    return rolling_sphere(v0=0.5, rmu=0.1, dt=dt)


def _bed(dt: float) -> Simulation:
    return _with_dt(bed(), dt)


def _pile(dt: float) -> Simulation:
    return _with_dt(pile_simulation(), dt)


#: scene, dt (s), simulated time (s): short runs with the scene's typical events (the pair
#: separates and lands again, the bed and the pile take their first impacts)
SCENES = {"rolling": (_rolling, 1e-5, 0.02), "pair": (_pair, 1e-5, 0.006),
          "bed": (_bed, 2e-5, 0.02), "pile": (_pile, 1e-5, 0.03)}


def _run(make, dt: float, time: float, every: int = 1) -> EnergyRecord:
    sim = _ledgered(make(dt))
    steps = round(time / dt)
    return sim.run(steps, record_every=every, guard=False).energy


@pytest.mark.parametrize("scene", list(SCENES))
def test_closure_within_the_derived_bound(scene: str) -> None:
    make, dt, time = SCENES[scene]
    e = _run(make, dt, time, every=10)
    assert np.all(np.abs(e.residual) <= e.bound), (e.residual, e.bound)
    # the books are not empty: something was dissipated, and the residual is far below it
    assert e.dissipated[-1] > 1e3 * abs(e.residual[-1])
    # the closure as the user states it: change of energy = supplied - dissipated (+ residual)
    np.testing.assert_allclose(e.energy - e.energy[0] + e.dissipated - e.supplied, e.residual,
                               rtol=0, atol=1e-12 * e.energy[0])


@pytest.mark.parametrize("scene", ["rolling", "pair",
                                   pytest.param("pile", marks=pytest.mark.slow)])
def test_residual_and_bound_shrink_as_dt_squared(scene: str) -> None:
    """Velocity Verlet is second order: at a fixed simulated time, halving dt divides the
    residual and the bound by 4. Scenes whose contacts persist (the rolling sphere, the
    resting pair) and the pile's many impacts; a single Hooke impact is not one of them (its
    error depends on where the contact starts between two steps)."""
    make, dt, time = SCENES[scene]
    coarse, fine = _run(make, dt, time, every=10**6), _run(make, dt / 2, time, every=10**6)
    for name in ("residual", "bound"):
        ratio = abs(getattr(coarse, name)[-1]) / abs(getattr(fine, name)[-1])
        # 4 for the dt^2 terms; the bound's terms for the steps a contact starts in go as
        # dt^(p+1) = dt^2.5 (Hertz): ratios from 3.5 to 6 are second order
        assert 3.5 < ratio < 6.0, (name, ratio)


@pytest.mark.parametrize("scene", ["pair", "bed"])
def test_dissipations_are_not_negative_beyond_the_bound(scene: str) -> None:
    make, dt, time = SCENES[scene]
    e = _run(make, dt, time)
    for name in DISSIPATION_TERMS:
        assert np.all(e.total[name] >= -e.bound), name
    # the dashpots take energy step by step (their force opposes the velocity they see):
    # negative only at round-off of the step's own energy
    for name in ("normal_dashpot", "tangential_dashpot", "rolling_dashpot"):
        assert e.per_step[name].min() >= -1e-14 * e.energy[0], name
    assert e.total["normal_dashpot"][-1] > 0.0


def _bounce(g: float) -> tuple[Trajectory, float, float]:
    """A Hooke sphere (R 5 mm) 20 um above a plane falling at 0.5 m/s, no friction, for 2.5
    ms (the contact lasts 1.5 ms); its mass and impact speed."""
    v0, r = 0.5, 0.005
    reg = material(restitution=0.5, characteristic_velocity=v0)
    p = Particles.spheres(np.array([[0.0], [0.0], [r + 2e-5]]), r, density=2500.0,
                          v=np.array([[0.0], [0.0], [-v0]]))
    sim = Simulation(p, reg, ContactModel("hooke", None, None), dt=1e-6, energy=True,
                     fixes=[Gravity((0.0, 0.0, -g)), PlaneWall("zplane", 0.0)])
    traj = sim.run(2500, record_every=2500, guard=False)
    assert traj.n_contacts[-1] == 0 and traj.v[-1, 2, 0] > 0  # it has bounced off
    return traj, float(p.mass[0]), math.sqrt(v0 * v0 + 2 * g * 2e-5)


def test_free_fall_bounce_dissipated_normal_energy_is_the_mechanical_loss() -> None:
    """The normal dashpot is the only sink of a frictionless bounce: it takes the mechanical
    energy (kinetic + gravity) lost, to the bound; nothing else moves."""
    traj, _, _ = _bounce(9.81)
    e = traj.energy
    mechanical = sum(e.state[k] for k in ("kinetic_translational", "kinetic_rotational",
                                          "potential_gravity"))
    lost = mechanical[0] - mechanical[-1]
    assert e.state["elastic_normal"][-1] == 0.0
    assert lost > 0.0
    assert abs(e.total["normal_dashpot"][-1] - lost) <= e.bound[-1]
    assert e.bound[-1] < 1e-4 * lost
    for name in set(FLOW_TERMS) - {"normal_spring", "normal_dashpot"}:
        assert e.total[name][-1] == 0.0, name


def test_bounce_dissipates_one_minus_e_squared_of_the_impact_energy() -> None:
    """Hand value without gravity: Hooke's damping makes the rebound speed e v, so the
    dashpot takes (1 - e^2) m v^2 / 2. Tolerance 1e-4: the discrete contact (1470 steps)
    starts and ends between steps, which moves the measured loss by 1.6e-5 of it at this dt
    (gravity's impulse over the 1.5 ms contact would move it by 1 %, hence g = 0)."""
    traj, m, v = _bounce(0.0)
    assert traj.energy.total["normal_dashpot"][-1] == pytest.approx(
        (1 - 0.5**2) * 0.5 * m * v * v, rel=1e-4)


def _pressed_sphere(normal: str, dt: float = 1e-5) -> Simulation:
    """A sphere resting on a plane under gravity, pushed sideways by 0.03 m g (below both
    the Coulomb limit 0.5 m g and the rolling limit 0.1 m g) and pressed by 0.3 m g sin(2 pi
    50 t): the contact sticks while its overlap, and so the Hertz stiffnesses, oscillate."""
    r, rho = 0.01, 2500.0
    reg = material(characteristic_velocity=0.5)
    m = 4.0 / 3.0 * math.pi * r**3 * rho
    delta = equilibrium_overlap(m * 9.81, r, m, reg, normal)
    p = Particles.spheres(np.array([[0.0], [0.0], [r - delta]]), r, density=rho)
    g = 9.81

    def push(sim: Simulation) -> np.ndarray:
        f = np.zeros((3, 1))
        f[0] = 0.03 * m * g
        f[2] = -0.3 * m * g * math.sin(2 * math.pi * 50.0 * sim.time)
        return f

    return Simulation(p, reg, ContactModel(normal), dt=dt, energy=True,
                      fixes=[Gravity((0.0, 0.0, -g)), PlaneWall("zplane", 0.0), AddForce(push)])


def test_stiffening_is_booked_apart_from_slip() -> None:
    """Hertz's kt and k_r follow the overlap while the stored shear and torque are not
    rescaled, so the stored energy changes without work: the ledger books that as
    stiffening (a source), and slip stays at the integrator's error while the contact
    sticks. With Hooke the stiffnesses are constant and stiffening is exactly 0."""
    traj = _pressed_sphere("hertz").run(4000, record_every=1, guard=False)
    e = traj.energy
    for law in ("tangential", "rolling"):
        stiff, slip = e.total[f"{law}_stiffening"], e.total[f"{law}_slip"]
        swing = stiff.max() - stiff.min()
        assert swing > 1e-3 * e.state[f"elastic_{law}"].max()
        # slip without the stiffening term would be slip - stiffening: that swings, slip not
        assert np.abs(slip).max() < 1e-3 * swing, law
        assert np.all(np.abs(slip) <= e.bound + 1e-3 * swing)
    assert e.total["external_work"][-1] != 0.0
    assert np.all(np.abs(e.residual) <= e.bound)
    hooke = _pressed_sphere("hooke").run(2000, record_every=100, guard=False).energy
    for law in ("tangential", "rolling"):
        assert np.all(hooke.total[f"{law}_stiffening"] == 0.0)
        assert np.all(np.abs(hooke.total[f"{law}_slip"]) <= hooke.bound)


def test_rolling_scene_books_the_rolling_friction() -> None:
    """The sphere rolling to rest: its rolling resistance takes the kinetic energy, almost
    all as rolling slip (full mobilisation) and some in the rolling dashpot while the spring
    winds up; the spring holds what it stored."""
    e = _run(_rolling, 1e-5, 0.02, every=100)
    kinetic = e.state["kinetic_translational"] + e.state["kinetic_rotational"]
    loss = kinetic[0] - kinetic[-1]
    rolling = e.total["rolling_slip"][-1] + e.total["rolling_dashpot"][-1]
    assert 0.98 * loss < rolling < loss
    assert e.total["rolling_slip"][-1] > e.total["rolling_dashpot"][-1] > 0.0
    np.testing.assert_allclose(e.total["rolling_spring"][-1],
                               e.total["rolling_spring_stored"][-1]
                               + e.total["rolling_spring_released"][-1], rtol=1e-12)


def test_moving_wall_supplies_work() -> None:
    """A sphere resting on a plane that shears at 0.2 m/s along x: the wall's work is what
    the friction takes and the sphere gains."""
    sim = rolling_sphere(v0=0.0, dt=1e-5)
    p = sim.particles
    wall = PlaneWall("zplane", 0.0, 1, shear=(0, 0.2))
    sim = Simulation(p, material(), sim.model, dt=1e-5, energy=True,
                     fixes=[Gravity((0.0, 0.0, -9.81)), wall])
    e = sim.run(2000, record_every=100, guard=False).energy
    assert e.total["wall_work"][-1] > 0.0
    assert np.all(np.abs(e.residual) <= e.bound)
    assert e.total["tangential_slip"][-1] > 0.0


def test_ledger_changes_no_bit_of_any_trajectory() -> None:
    for make, steps in ((lambda: _rolling(1e-5), 300), (lambda: _pair(1e-5), 300),
                        (lambda: _bed(2e-5), 300)):
        off = make().run(steps, record_every=7, guard=False)
        on = _ledgered(make()).run(steps, record_every=7, guard=False)
        assert off.energy is None and on.energy is not None
        for f in fields(Trajectory):
            if f.name != "energy":
                assert np.array_equal(getattr(off, f.name), getattr(on, f.name)), f.name


def test_off_by_default_and_no_ledger_calls() -> None:
    sim = _rolling(1e-5)
    assert sim.energy is None
    assert sim.run(5, guard=False).energy is None


def test_record_rows_and_npz_round_trip(tmp_path) -> None:
    sim = _ledgered(_pair(1e-5))
    traj = sim.run(50, record_every=10, guard=False)
    e = traj.energy
    assert e.step.tolist() == traj.step.tolist() == [0, 10, 20, 30, 40, 50]
    assert set(e.state) == set(STATE_TERMS) and set(e.total) == set(FLOW_TERMS)
    assert all(v[0] == 0.0 for v in e.total.values())
    path = tmp_path / "t.npz"
    traj.save_npz(path)
    back = Trajectory.load_npz(path)
    for name in FLOW_TERMS:
        assert np.array_equal(back.energy.total[name], e.total[name])
    assert np.array_equal(back.energy.bound, e.bound)
    # a trajectory without a ledger still round-trips
    plain = _pair(1e-5).run(5, guard=False)
    plain.save_npz(path)
    assert Trajectory.load_npz(path).energy is None


def test_split_runs_continue_the_books() -> None:
    """``run(setup=False)`` continues where the last step left off: two halves book the
    increments of one run."""
    whole = _ledgered(_pair(1e-5)).run(200, record_every=200, guard=False).energy
    sim = _ledgered(_pair(1e-5))
    first = sim.run(100, record_every=100, guard=False).energy
    second = sim.run(100, record_every=100, setup=False, guard=False).energy
    for name in FLOW_TERMS:
        assert first.total[name][-1] + second.total[name][-1] == pytest.approx(
            whole.total[name][-1], rel=1e-12, abs=1e-25), name


def test_books_need_a_setup() -> None:
    sim = _ledgered(_pair(1e-5))
    with pytest.raises(InputError, match="setup"):
        sim.step()


def _ledger_deck(tmp_path, ledger: bool = True) -> Path:
    """The reference deck roll_plane_base, 3000 steps, with ledger keywords in its thermo."""
    text = (DECKS / "roll_plane_base" / "in.roll_plane_base").read_text()
    if ledger:
        text = text.replace("thermo_style custom step atoms ke c_rke",
                            "thermo_style custom step ke ledger_energy ledger_rolling_slip "
                            "ledger_rolling_dashpot ledger_residual ledger_bound")
        assert "ledger_energy" in text
    text = text.replace("run 90000", "run 3000")
    assert "run 3000" in text
    path = tmp_path / f"in.ledger{int(ledger)}"
    path.write_text(text)
    return path


def test_epsd3_run_prints_the_ledger_in_thermo(tmp_path) -> None:
    """The thermo columns are the ledger of the Python API's same scene, to the bit."""
    result = run_script(_ledger_deck(tmp_path), log=io.StringIO())
    block = result.thermo[-1]
    assert block.keywords[2:] == ("ledger_energy", "ledger_rolling_slip",
                                  "ledger_rolling_dashpot", "ledger_residual", "ledger_bound")
    residual, bound = block.column("ledger_residual"), block.column("ledger_bound")
    assert np.all(np.abs(residual) <= bound)
    assert block.column("ledger_rolling_slip")[-1] > 0.0
    sim = result.simulation
    assert sim.energy is not None
    assert block.column("ledger_rolling_slip")[-1] == sim.energy.value("rolling_slip")
    # without ledger keywords the run keeps no ledger
    plain = run_script(_ledger_deck(tmp_path, ledger=False), log=io.StringIO())
    assert plain.simulation.energy is None


def test_epsd3_check_says_liggghts_refuses_ledger_keywords(tmp_path) -> None:
    path = _ledger_deck(tmp_path)
    report = check_script(path)
    assert report.refused
    [problem] = report.errors
    assert problem.liggghts_refuses and problem.line == 29 and problem.path == str(path)
    # LIGGGHTS' own text first (thermo.cpp:819, checked with the live binary), then why
    assert problem.message.startswith("Invalid keyword in thermo_style custom command")
    assert "ledger_energy is a keyword of epsd3's energy ledger" in problem.message


class _PlasticRolling(RollingLaw):
    """A toy rolling law without history, as ``cdt``: ``M = rmu kn delta R w/|w|``."""

    keyword: ClassVar[str] = "test_plastic"
    requires: ClassVar[tuple[Requirement, ...]] = (
        Requirement("coefficientRollingFriction", "peratomtypepair", "rolling_model test"),)
    table_names: ClassVar[tuple[str, ...]] = ("rmu",)
    honours: ClassVar[frozenset[str]] = frozenset({"torsion_torque"})

    @classmethod
    def tables(cls, source):
        return {"rmu": source.pair_table("coefficientRollingFriction")}

    def torque(self, c, normal, per_pair, tables, options, hist, *, dt, update_history):
        size = np.sqrt((c.w * c.w).sum(axis=0))
        unit = np.divide(c.w, size, out=np.zeros_like(c.w), where=size > 0)
        return per_pair("rmu") * normal.kn * c.overlap * c.r_eff * unit, size > 0

    def stiffness(self, normal, r_eff, i_r, per_pair, tables):
        return np.zeros_like(normal.kn), np.zeros_like(normal.kn)


def test_a_rolling_law_without_history_books_all_its_work_as_slip(monkeypatch) -> None:
    """The split is generic: a law with no history (``cdt``) has no spring and no dashpot,
    so everything its torque takes is rolling slip; the books still close."""
    monkeypatch.setitem(registry.SUB_MODELS, ("rolling", "test_plastic"), _PlasticRolling)
    scene = rolling_sphere(v0=0.0, omega=0.0, dt=1e-5)
    p = scene.particles
    p.omega[2] = 30.0  # spinning about the vertical, sitting on the plane
    p.omega[0] = 20.0
    sim = Simulation(p, material(), ContactModel("hertz", None, "test_plastic",
                                                 torsion_torque=True), dt=1e-5, energy=True,
                     fixes=[Gravity((0.0, 0.0, -9.81)), PlaneWall("zplane", 0.0)])
    e = sim.run(3000, record_every=100, guard=False).energy
    assert np.all(e.total["rolling_spring"] == 0.0) and np.all(e.total["rolling_dashpot"] == 0)
    assert np.all(e.state["elastic_rolling"] == 0.0)
    spin_loss = e.state["kinetic_rotational"][0] - e.state["kinetic_rotational"][-1]
    assert spin_loss > 0.0
    assert np.all(np.abs(e.residual) <= e.bound)
    # the law books its slip with its own w_r = omega cr/r; less the wall lever, it is the
    # spin's loss (nothing else acts on the spin), to the closure: |residual| <= bound, 3e-13
    # of the loss here
    slip = e.total["rolling_slip"][-1] - e.total["rolling_wall_lever"][-1]
    assert abs(slip - spin_loss) <= e.bound[-1]
