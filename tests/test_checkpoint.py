"""Checkpoint and resume: a split run gives the bits of the uninterrupted one."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from epsd3.checkpoint import load_checkpoint, save_checkpoint
from epsd3.errors import InputError
from epsd3.model import ContactModel
from epsd3.simulation import Trajectory
from scene_bed import bed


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
