"""A deck's sweep points stepped as ensembles (epsd3.analysis.sweep.deck_ensemble).

The deck is the rolling sphere of ``tests/data/sweep/in.roll_sweep`` (dt = 1e-4 s) cut to a
few hundred steps. Every comparison is of bits: a point stepped in an ensemble must give
the table row, the trajectory and the end state of its lone run exactly (each replica of
an ensemble is the bits of its lone run), so no tolerance is needed. The decks that must
fall back are variants of it, written into ``tmp_path`` (a dump or a guard's last good
state lands in the deck's folder).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from epsd3.analysis.sweep import SweepTable, sweep
from epsd3.analysis.sweep.deck import run_deck
from epsd3.analysis.sweep.deck_ensemble import run_deck_points, shape_refusal
from epsd3.cli import EXIT_ACCEPT, main

DECK = Path(__file__).parent / "data" / "sweep" / "in.roll_sweep"
TEXT = DECK.read_text()
#: rmu = 0 takes the kernels' no-rolling shortcut beside live replicas; 0.5 stops early
RMU = [0.0, 0.05, 0.2, 0.35, 0.5]
OBSERVE = ["stopping_distance", "stopping_time", "rest_oscillation", "final_position",
           "final_velocity"]
STEPS, EVERY = 250, 7  # 250 is not a multiple of 7: the last row is recorded apart


def _points(**fixed: object) -> list[dict]:
    return [{"rmu": r, "steps": STEPS, **fixed} for r in RMU]


def _deck(tmp_path: Path, old: str, new: str) -> Path:
    assert old in TEXT
    path = tmp_path / "in.variant"
    path.write_text(TEXT.replace(old, new))
    return path


def _same(a: SweepTable, b: SweepTable) -> None:
    """Same columns, same bits (NaN included)."""
    assert a.as_array().dtype == b.as_array().dtype
    assert a.as_array().tobytes() == b.as_array().tobytes()


# ---------------------------------------------------------------------- ensembles
def test_ensembled_points_are_their_lone_runs_bit_for_bit() -> None:
    points = _points(v0=0.05)
    runs, notes = run_deck_points(DECK, points, record_every=EVERY)
    assert notes == [(tuple(range(len(RMU))), f"one ensemble of {len(RMU)} (run {STEPS})")]
    for point, run in zip(points, runs, strict=True):
        alone = run_deck(DECK, point, record_every=EVERY)
        assert run.thermo == alone.thermo and list(run.thermo) == list(alone.thermo)
        for field in ("step", "t", "x", "v", "omega", "force", "torque", "n_contacts"):
            got, want = getattr(run.trajectory, field), getattr(alone.trajectory, field)
            assert got.dtype == want.dtype and got.tobytes() == want.tobytes(), field
        p, q = run.simulation.particles, alone.simulation.particles
        for field in ("x", "v", "omega", "force", "torque"):
            assert getattr(p, field).tobytes() == getattr(q, field).tobytes(), field
        assert run.simulation.step_count == alone.simulation.step_count == STEPS
        assert run.simulation.pairs.builds == alone.simulation.pairs.builds


def test_deck_sweep_table_is_the_one_by_one_table() -> None:
    grid = {"rmu": RMU, "v0": [0.03, 0.05], "steps": [STEPS]}
    ensembled = sweep(DECK, grid, OBSERVE, record_every=EVERY)
    one_by_one = sweep(DECK, grid, OBSERVE, record_every=EVERY, chunk_size=1)
    assert ensembled.observables[:4] == ("thermo:step", "thermo:atoms", "thermo:ke",
                                         "thermo:c_rke")
    assert np.isfinite(ensembled["stopping_distance"][-2:]).all()  # rmu 0.5 stopped
    _same(ensembled, one_by_one)


def test_points_are_grouped_by_their_runs_steps(capsys: pytest.CaptureFixture[str]) -> None:
    points = [{"rmu": 0.2, "steps": 100}, {"rmu": 0.3, "steps": 120},
              {"rmu": 0.4, "steps": 100}, {"rmu": 0.5, "steps": 80}]
    table = sweep(DECK, points, ["final_position"], verbose=True)
    err = capsys.readouterr().err
    assert f"epsd3 sweep: {DECK}: points 0, 2: one ensemble of 2 (run 100)" in err
    assert "point 1: one by one: no other point of its chunk shares" in err
    assert list(table["thermo:step"]) == [100, 120, 100, 80]
    _same(table, sweep(DECK, points, ["final_position"], chunk_size=1))


# ---------------------------------------------------------------------- fallbacks
@pytest.mark.parametrize(("old", "new", "reason"), [
    ("thermo 100\n", "thermo 100\ndump d1 all custom 50 dump.roll id x vx\n",
     "dump d1 writes during the run"),
    ("thermo 100\n", "thermo 100\nfix p all print 50 \"$(step)\" screen no\n",
     "fix p print acts at the end of steps"),
    ("thermo_style custom step atoms ke c_rke",
     "variable x equal 2*ke\nthermo_style custom step atoms ke c_rke v_x",
     "thermo keyword v_x is evaluated at every row"),
    ("run ${steps}", "run 50\nrun ${steps}", "the deck has 2 run commands"),
    ("run ${steps}", "run ${steps}\nprint done", "print comes after the run"),
    ("thermo 100\n", "thermo 100\nlabel here\n", "label changes which commands run"),
    ("boundary f f f", "boundary p p f", "the ensemble refuses them (replica 0 cannot be in "
     "an ensemble: its domain boundary 'ppppff' is periodic"),
])
def test_decks_that_fall_back_give_their_lone_tables(tmp_path: Path, old: str, new: str,
                                                     reason: str) -> None:
    deck = _deck(tmp_path, old, new)
    points = [{"rmu": r, "steps": 100, "v0": 0.05} for r in (0.0, 0.3)]
    runs, notes = run_deck_points(deck, points, record_every=EVERY)
    assert len(notes) == 1 and notes[0][0] == (0, 1) and reason in notes[0][1], notes
    assert notes[0][1].startswith("one by one: ")
    for point, run in zip(points, runs, strict=True):
        alone = run_deck(deck, point, record_every=EVERY)
        assert run.thermo == alone.thermo
        assert run.trajectory.x.tobytes() == alone.trajectory.x.tobytes()
    _same(sweep(deck, points, ["final_position"], record_every=EVERY),
          sweep(deck, points, ["final_position"], record_every=EVERY, chunk_size=1))


def test_a_thermo_column_that_fails_fails_as_in_the_lone_run(tmp_path: Path) -> None:
    deck = _deck(tmp_path, "thermo 100\n", "thermo 100\nuncompute rke\n")  # c_rke is gone
    points = [{"rmu": r, "steps": 20} for r in (0.2, 0.3)]
    notes = run_deck_points(deck, points)[1]
    assert notes[0][0] == (0, 1) and "one by one: its thermo columns fail" in notes[0][1]
    table = sweep(deck, points, errors="record")
    assert all("at step 0: Could not find thermo compute ID rke" in e
               for e in table["error"]), table["error"]
    _same(table, sweep(deck, points, errors="record", chunk_size=1))


def test_shape_refusal_of_a_plain_deck_is_none() -> None:
    assert shape_refusal(DECK) is None


def test_an_atom_leaving_the_box_runs_the_points_alone(tmp_path: Path) -> None:
    # the sphere rolls out of a box 1 mm wide in x: its lone run deletes it at a build
    deck = _deck(tmp_path, "region domain block -1.0 1.0", "region domain block -1.0 0.001")
    points = _points(v0=0.05)[:2]
    runs, notes = run_deck_points(deck, points)
    assert notes == [((0, 1), "one by one: an atom left the box (its lone run deletes it at "
                               "a neighbor build)")]
    assert [run.thermo["atoms"] for run in runs] == [0.0, 0.0]
    for point, run in zip(points, runs, strict=True):
        assert run.thermo == run_deck(deck, point).thermo


def test_an_unstable_point_fails_alone_and_its_chunk_runs_point_by_point(
        tmp_path: Path) -> None:
    deck = _deck(tmp_path, "", "")  # in tmp_path: the lone guard writes its last good state
    points = [{"rmu": 0.2, "v0": 0.05, "steps": 60}, {"rmu": 0.2, "v0": 1e4, "steps": 60}]
    runs, notes = run_deck_points(deck, points)
    assert notes[0][0] == (0, 1) and "their ensemble's run failed" in notes[0][1]
    assert "replica 1 went unstable" in notes[0][1]
    assert runs[0].thermo == run_deck(deck, points[0]).thermo
    assert isinstance(runs[1], Exception) and "unstable" in str(runs[1])
    table = sweep(deck, points, errors="record")
    assert table["error"][0] == "" and "unstable" in table["error"][1]


# ---------------------------------------------------------------------- the CLI
def test_cli_verbose_names_the_ensemble(capsys: pytest.CaptureFixture[str],
                                        tmp_path: Path) -> None:
    points = tmp_path / "points.csv"
    points.write_text("rmu\n0.2\n0.3\n0.5\n")
    argv = ["run", str(DECK), "--no-progress", "--sweep", str(points), "-var", "steps", "60"]
    assert main([*argv, "--verbose"]) == EXIT_ACCEPT
    out, err = capsys.readouterr()
    assert "points 0-2: one ensemble of 3 (run 60)" in err and "Traceback" not in out + err
    assert main(argv) == EXIT_ACCEPT
    quiet = capsys.readouterr()
    assert quiet.out == out and quiet.err == ""
