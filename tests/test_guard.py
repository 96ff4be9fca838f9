"""The guard of a run: an unstable run stops at its first bad step, nothing is lost."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from epsd3.analysis.scenes import rolling_sphere
from epsd3.dem.checkpoint import load_checkpoint, restore_state
from epsd3.dem.guard import Guard
from epsd3.dem.model import ContactModel
from epsd3.dem.particles import Particles
from epsd3.dem.simulation import Simulation
from epsd3.errors import InputError, InstabilityError, ParseError
from epsd3.liggghts.script import run_script
from epsd3.material.properties import PropertyRegistry
from epsd3.testing.reference_case import reference
from scene_bed import DECK

DATA = reference("roll_plane_base").folder

# dt = 1e-2 s on purpose: the TimestepWarning before the first step is expected
pytestmark = pytest.mark.filterwarnings("ignore::epsd3.errors.TimestepWarning")


def test_unstable_time_step_is_stopped_with_the_last_good_state(tmp_path: Path) -> None:
    # dt = 1e-2 s is ten times the critical time step of the sphere-on-plane contact
    # (about 1e-3 s): the sphere is thrown off within a few steps
    path = tmp_path / "last.npz"
    sim = rolling_sphere(dt=1e-2)
    with pytest.raises(InstabilityError) as info:
        sim.run(300, record_every=300, guard=path)
    err = info.value
    assert err.step < 50 and err.particle == 0
    assert err.last_good_step is not None and 0 <= err.step - err.last_good_step <= 100
    text = str(err)
    for part in (f"step {err.step}", "particle 0 (id 1)", "more than the smallest radius",
                 "time step 0.01 s", "reduce the time step", str(path)):
        assert part in text
    again = rolling_sphere(dt=1e-2)
    load_checkpoint(again, err.path)  # the saved state is a checkpoint of the same scene
    assert again.step_count == err.last_good_step
    p = again.particles
    assert np.all(np.isfinite(np.concatenate([p.x, p.v, p.omega])))
    assert np.abs(p.v).max() * again.dt <= p.radius.min()


def test_unguarded_run_goes_on() -> None:
    sim = rolling_sphere(dt=1e-2)
    sim.run(50, record_every=50, guard=False)
    assert np.abs(sim.particles.v).max() * sim.dt > sim.particles.radius.min()


def test_nan_is_reported_as_non_finite(tmp_path: Path) -> None:
    sim = rolling_sphere(dt=1e-5)
    sim.run(30, record_every=30)
    sim.particles.omega[1, 0] = np.nan  # what an overflow upstream would leave
    with pytest.raises(InstabilityError, match=r"particle 0 \(id 1\) has a non-finite state"
                       ) as info:
        sim.run(100, record_every=100, setup=False, guard=tmp_path / "nan.npz")
    assert info.value.step == 31 and info.value.last_good_step == 30


def test_script_run_is_stopped_with_the_script_line(tmp_path: Path) -> None:
    shutil.copy(DATA / "in.roll_plane_base", tmp_path)
    script = tmp_path / "in.roll_plane_base"
    text = script.read_text()
    text = re.sub(r"^timestep .*$", "timestep 1e-2", text, flags=re.M)
    text = re.sub(r"^run \d+$", "run 300", text, flags=re.M)
    text = re.sub(r"^dump.*$", "", text, flags=re.M)
    script.write_text(text)
    with (open(tmp_path / "log", "w") as log,
          pytest.raises(ParseError, match=r"The explicit integration is unstable") as info):
        run_script(script, log=log)
    assert info.value.line is not None  # the `run` line
    err = info.value.__cause__
    assert isinstance(err, InstabilityError)
    saved = tmp_path / f"epsd3-last-good-{err.last_good_step}.npz"  # next to the script
    assert err.path == str(saved) and str(saved) in str(info.value) and saved.is_file()


def _free_spheres(radii: tuple[float, ...], speed: float, dt: float) -> Simulation:
    """Spheres far apart without gravity or walls, each moving at ``speed`` along x."""
    n = len(radii)
    x = np.zeros((3, n))
    x[1] = np.arange(n) * 1.0
    v = np.zeros((3, n))
    v[0] = speed
    p = Particles.spheres(x, radii, density=2500.0, v=v)
    return Simulation(p, PropertyRegistry.from_liggghts(DECK), ContactModel(), dt=dt)


def test_the_displacement_bound_is_the_smallest_radius(tmp_path: Path) -> None:
    """Radii 1 and 10 mm, 2 mm per step: more than the small radius, less than the large
    one; the guard stops at the first step (a bound from the largest radius would not)."""
    sim = _free_spheres((0.001, 0.01), speed=2.0, dt=1e-3)
    with pytest.raises(InstabilityError, match=r"step 1: particle 0 \(id 1\) moved 0\.002 m "
                       r"in one step .* more than the smallest radius 0\.001 m"):
        sim.run(5, guard=tmp_path)
    _free_spheres((0.001, 0.01), speed=0.9, dt=1e-3).run(5, guard=tmp_path)  # 0.9 mm: fine


def test_nan_or_inf_positions_are_stopped(tmp_path: Path) -> None:
    """A NaN position has no contact, so its force and velocity stay finite: only a check
    of the positions sees it."""
    for bad in (np.nan, np.inf):
        sim = rolling_sphere(dt=1e-5)
        sim.run(30, record_every=30)
        sim.particles.x[0, 0] = bad
        with pytest.raises(InstabilityError, match=r"step 31: particle 0 \(id 1\) has a "
                           r"non-finite state \(x \[(nan|inf)"):
            sim.run(100, record_every=100, setup=False, guard=tmp_path)


def test_the_state_kept_in_memory_only_is_in_the_error(tmp_path: Path,
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    sim = rolling_sphere(dt=1e-2)
    sim.setup()
    guard = Guard(sim, path=None)
    with pytest.raises(InstabilityError, match=r"is kept in memory only, as `state` of this "
                       r"error \(epsd3.dem.checkpoint.restore_state\)\.$") as info:
        for _ in range(300):
            sim.step()
            guard.check()
    err = info.value
    assert err.path is None and list(tmp_path.iterdir()) == []  # nothing written
    again = rolling_sphere(dt=1e-2)
    restore_state(again, err.state)
    assert again.step_count == err.last_good_step


def test_coincident_centres_are_named_at_setup() -> None:
    sim = _free_spheres((0.005, 0.005), speed=0.0, dt=1e-5)
    sim.particles.x[:, 1] = sim.particles.x[:, 0]
    with pytest.raises(InputError, match=r"particles 0 \(id 1\) and 1 \(id 2\) have "
                       r"coincident centres .* Move one of them"):
        sim.run(1)


def test_coincident_centres_are_not_blamed_on_the_time_step(tmp_path: Path) -> None:
    """Two equal spheres brought onto one centre between runs: the guard names them, and
    does not tell to reduce the time step."""
    sim = _free_spheres((0.005, 0.005), speed=0.0, dt=1e-5)
    sim.run(1)
    p = sim.particles
    for a in (p.x, p.v, p.omega, p.force, p.torque):
        a[:, 1] = a[:, 0]
    with (np.errstate(divide="ignore", invalid="ignore"),  # 0/0 in the contact normal
          pytest.raises(InstabilityError, match=r"step 2: particles 0 \(id 1\) and 1 \(id 2\) "
                        r"have coincident centres") as info):
        sim.run(5, setup=False, guard=tmp_path)
    assert "time step" not in str(info.value)
