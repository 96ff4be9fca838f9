"""Checkpoint and resume: a split run gives the bits of the uninterrupted one."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from epsd3.dem.checkpoint import load_checkpoint, save_checkpoint, state_arrays
from epsd3.dem.fixes import Gravity
from epsd3.dem.model import ContactModel
from epsd3.dem.neighbors import NeighborSettings
from epsd3.dem.particles import Particles
from epsd3.dem.simulation import Simulation, Trajectory
from epsd3.dem.walls import PlaneWall
from epsd3.errors import InputError
from epsd3.material.properties import PropertyRegistry
from scene_bed import DECK, bed


def _state(sim) -> dict[str, np.ndarray]:
    p = sim.particles
    walls = [sim.wall_history[id(w)] for w in sim.walls]
    return {"x": p.x, "v": p.v, "omega": p.omega, "force": p.force, "torque": p.torque,
            "pairs": sim.pairs.history, "i": sim.pairs.i, "walls": np.stack(walls)}


def test_resume_is_bit_identical(tmp_path: Path) -> None:
    whole = bed()
    traj = whole.run(1500)
    assert whole.pairs.builds > 2 and traj.n_contacts.max() > 10  # contacts, rebuilds happen

    first = bed()
    first.run(600)
    save_checkpoint(first, tmp_path / "state.npz")
    resumed = bed()  # a fresh simulation, built the same way
    load_checkpoint(resumed, tmp_path / "state.npz")
    resumed.run(900, setup=False)
    assert resumed.step_count == whole.step_count == 1500
    for key, value in _state(whole).items():
        assert np.array_equal(_state(resumed)[key], value), key


def _bed_every_3() -> Simulation:
    """The bed of :func:`scene_bed.bed` with ``neigh_modify every 3``: the neighbor decision
    looks at the displacement since the last build only every third step since it."""
    rng = np.random.default_rng(7)
    g = np.arange(3) * 0.0101
    x = np.stack(np.meshgrid(g, g, g + 0.0051, indexing="ij")).reshape(3, -1)
    x = x + rng.uniform(-5e-4, 5e-4, x.shape)
    n = x.shape[1]
    v = rng.normal(0.0, 0.05, (3, n))
    v[2] -= 0.5
    p = Particles.spheres(x, rng.uniform(0.004, 0.005, n), density=2500.0, v=v,
                          omega=rng.normal(0.0, 5.0, (3, n)), type=1 + (np.arange(n) % 2))
    return Simulation(p, PropertyRegistry.from_liggghts(DECK), ContactModel(), dt=2e-5,
                      fixes=[Gravity((0.0, 0.0, -9.81)), PlaneWall("zplane", 0.0)],
                      neighbor=NeighborSettings(skin=0.001, every=3))


def test_resume_keeps_the_rebuild_decision(tmp_path: Path) -> None:
    """A checkpoint at step 200, 23 steps after the last build: the next decision is at 24
    steps (``ago``: 23 mod 3 = 2) and measures the displacement from the build positions
    (``x_build``). A resume that lost either decides at other steps, its rebuilds zero the
    histories of other separated pairs, and the trajectory moves (measured: from step 363
    without ``x_build``, from step 305 without ``ago``). The resumed run must give the
    bits of the uninterrupted one at every step, and the same final state."""
    whole = _bed_every_3()
    traj = whole.run(400)
    first = _bed_every_3()
    first.run(200)
    assert first.pairs.ago % 3 != 0  # the next decision depends on ago
    save_checkpoint(first, tmp_path / "state.npz")
    resumed = _bed_every_3()
    load_checkpoint(resumed, tmp_path / "state.npz")
    builds = resumed.pairs.builds
    rest = resumed.run(200, setup=False)
    assert resumed.pairs.builds > builds  # the resumed part rebuilds the list
    for name in ("x", "v", "omega", "force", "torque", "n_contacts"):
        assert np.array_equal(getattr(rest, name), getattr(traj, name)[200:]), name
    end, expected = state_arrays(resumed), state_arrays(whole)
    for key, value in expected.items():
        assert np.array_equal(end[key], value), key


def test_a_liggghts_style_second_run_differs() -> None:
    """What LIGGGHTS does on a second ``run``: a setup, which changes the trajectory."""
    whole, split = bed(), bed()
    whole.run(1000)
    split.run(500)
    split.run(500)
    assert not np.array_equal(split.particles.v, whole.particles.v)


def test_checkpoint_of_another_set_up_is_refused(tmp_path: Path) -> None:
    sim = bed()
    sim.run(10)
    save_checkpoint(sim, tmp_path / "s.npz")
    other = bed(model=ContactModel(rolling=None))
    with pytest.raises(InputError, match=r"different set-up .*model"):
        load_checkpoint(other, tmp_path / "s.npz")
    np.savez(tmp_path / "junk.npz", a=np.zeros(3))
    with pytest.raises(InputError, match="is not an epsd3 checkpoint"):
        load_checkpoint(sim, tmp_path / "junk.npz")


def test_resume_without_setup_needs_a_state() -> None:
    with pytest.raises(InputError, match="`setup=False` needs"):
        bed().run(5, setup=False)


def test_trajectory_files_round_trip(tmp_path: Path) -> None:
    traj = bed().run(50, record_every=10)
    assert traj.step.tolist() == [0, 10, 20, 30, 40, 50]
    traj.save_npz(tmp_path / "t.npz")
    back = Trajectory.load_npz(tmp_path / "t.npz")
    for name in ("step", "t", "x", "v", "omega", "force", "torque", "n_contacts"):
        assert np.array_equal(getattr(back, name), getattr(traj, name))
    traj.save_csv(tmp_path / "t.csv")
    table = np.loadtxt(tmp_path / "t.csv", delimiter=",", skiprows=1)
    n = traj.x.shape[2]
    assert table.shape == (6 * n, 18)
    assert np.array_equal(table[:, 3:6], traj.x.transpose(0, 2, 1).reshape(-1, 3))


def test_wall_contacts_report_without_changing_anything() -> None:
    a, b = bed(), bed()
    a.run(300)
    b.run(300)
    reports = a.wall_contacts()
    assert len(reports) == 1 and reports[0]["i"].size > 0
    r = reports[0]
    cap = np.abs(r["fn"]) * a.particles.radius[r["i"]] * 0.1  # rmu of type 1 on the wall
    capped = r["capped"] & (a.particles.type[r["i"]] == 1)
    assert np.all(np.linalg.norm(r["rolling"][:, capped], axis=0) <= cap[capped] * (1 + 1e-12))
    a.run(200, setup=False)
    b.run(200, setup=False)
    assert np.array_equal(a.particles.x, b.particles.x)
