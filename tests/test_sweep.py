"""epsd3.analysis.sweep: the same table on every executor, resuming, files, refusals.

The scene is the rolling sphere at dt = 1e-4 s (a short run: a few hundred steps), so that a
sweep of six points takes well under a second in one ensemble. Every comparison of two
tables is of their bits (:meth:`SweepTable.identical`): each point of an ensemble is the bits
of its lone run, whatever the chunking and wherever it runs, so no tolerance is needed.
"""

from __future__ import annotations

import functools
import math
import signal
import subprocess
import sys
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from epsd3.analysis import measure
from epsd3.analysis.scenes import rolling_sphere
from epsd3.analysis.sweep import SweepPointError, SweepTable, sweep
from epsd3.analysis.sweep.grid import parameter_sets
from epsd3.errors import InputError

DECK = Path(__file__).parent / "data" / "sweep" / "in.roll_sweep"
SCENE = functools.partial(rolling_sphere, v0=0.05, dt=1e-4)
GRID = {"rmu": [0.2, 0.3, 0.5], "eta_r": [0.0, 0.3]}
OBSERVE = ["stopping_distance", "stopping_time", "rest_oscillation", "final_position",
           "final_velocity"]
STEPS, EVERY = 400, 10


def _sweep(**kwargs) -> SweepTable:
    return sweep(SCENE, GRID, OBSERVE, steps=STEPS, record_every=EVERY, **kwargs)


@pytest.fixture(scope="module")
def reference() -> SweepTable:
    return _sweep()


@pytest.fixture(scope="module")
def client() -> Iterator[object]:
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as c:
        yield c


# ---------------------------------------------------------------------- the same table
def test_table_has_one_row_per_point_in_grid_order(reference: SweepTable) -> None:
    assert reference.parameters == ("rmu", "eta_r")
    assert reference.observables == tuple(OBSERVE)
    assert list(reference["rmu"]) == [0.2, 0.2, 0.3, 0.3, 0.5, 0.5]
    assert list(reference["eta_r"]) == [0.0, 0.3] * 3
    stop = reference["stopping_distance"]
    assert np.all(np.isfinite(stop)) and np.all(np.diff(stop[::2]) < 0)  # more rmu: shorter


def test_each_row_is_the_lone_run_of_its_point(reference: SweepTable) -> None:
    sim = SCENE(rmu=0.3, eta_r=0.3)
    traj = sim.run(STEPS, record_every=EVERY)
    row = next(r for r in reference.rows() if r["rmu"] == 0.3 and r["eta_r"] == 0.3)
    stop = measure.stopping(traj)
    assert stop is not None
    assert row["stopping_distance"] == stop.distance  # the same bits: no tolerance
    assert row["stopping_time"] == stop.time
    assert row["final_position"] == traj.x[-1, 0, 0]
    assert row["rest_oscillation"] == np.abs(traj.v[stop.index:, 0, 0]).max()


def test_chunks_of_one_give_the_same_table(reference: SweepTable) -> None:
    assert _sweep(chunk_size=1).identical(reference)
    assert _sweep(chunk_size=4).identical(reference)


def test_process_pool_gives_the_same_table(reference: SweepTable) -> None:
    with ProcessPoolExecutor(2) as pool:
        assert _sweep(executor=pool).identical(reference)


def test_dask_gives_the_same_table(reference: SweepTable, client: object) -> None:
    assert _sweep(executor=client).identical(reference)


def test_a_list_of_points_is_the_grid(reference: SweepTable) -> None:
    points = [{"rmu": r, "eta_r": e} for r in GRID["rmu"] for e in GRID["eta_r"]]
    table = sweep(SCENE, points, OBSERVE, steps=STEPS, record_every=EVERY)
    assert table.identical(reference)


# ---------------------------------------------------------------------- resuming
class _FailsAfter:
    """An observable counting its calls, raising from call ``k`` on (a sweep killed there)."""

    def __init__(self, k: int | None) -> None:
        self.k, self.calls = k, 0

    def __call__(self, sim: object, traj: object) -> float:
        self.calls += 1
        if self.k is not None and self.calls > self.k:
            raise RuntimeError("interrupted")
        return float(traj.x[-1, 0, 0])  # type: ignore[attr-defined]


def test_interrupted_sweep_resumes_without_recomputing(tmp_path: Path) -> None:
    path = tmp_path / "sweep.csv"
    first = _FailsAfter(2)
    with pytest.raises(SweepPointError, match=r"point 2 \(rmu=0.3, eta_r=0.0\): RuntimeError"):
        sweep(SCENE, GRID, {"x": first}, steps=STEPS, path=path)
    assert len(path.read_text().splitlines()) == 1 + 2  # header and the two finished points
    again = _FailsAfter(None)
    table = sweep(SCENE, GRID, {"x": again}, steps=STEPS, path=path)
    assert again.calls == 4  # the four points not in the file, and nothing else
    fresh = sweep(SCENE, GRID, {"x": _FailsAfter(None)}, steps=STEPS)
    assert table.identical(fresh)  # the rows read back are the bits written
    done = _FailsAfter(None)
    assert sweep(SCENE, GRID, {"x": done}, steps=STEPS, path=path).identical(fresh)
    assert done.calls == 0


KILLED = """
import functools, os, signal, sys
from epsd3.analysis.scenes import rolling_sphere
from epsd3.analysis.sweep import sweep

calls = 0


def x(sim, traj):
    global calls
    calls += 1
    if calls == 3:  # killed while the third point is measured: no clean-up of any kind
        os.kill(os.getpid(), signal.SIGKILL)
    return float(traj.x[-1, 0, 0])


sweep(functools.partial(rolling_sphere, v0=0.05, dt=1e-4), {GRID}, {{"x": x}}, steps={STEPS},
      path=sys.argv[1], chunk_size=1)
"""


def test_a_killed_sweep_resumes_without_recomputing(tmp_path: Path) -> None:
    path = tmp_path / "sweep.csv"
    script = tmp_path / "killed.py"
    script.write_text(KILLED.format(GRID=GRID, STEPS=100))
    done = subprocess.run([sys.executable, str(script), str(path)], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == -signal.SIGKILL, done.stderr
    assert len(path.read_text().splitlines()) == 1 + 2  # header and the two finished points
    again = _FailsAfter(None)
    table = sweep(SCENE, GRID, {"x": again}, steps=100, path=path)
    assert again.calls == 4
    assert table.identical(sweep(SCENE, GRID, {"x": _FailsAfter(None)}, steps=100))


def test_a_line_cut_short_is_dropped_and_run_again(tmp_path: Path) -> None:
    path = tmp_path / "sweep.csv"
    full = sweep(SCENE, GRID, {"x": _FailsAfter(None)}, steps=STEPS, path=path)
    text = path.read_text()
    path.write_text(text[:-7])  # killed while writing the last row
    count = _FailsAfter(None)
    assert sweep(SCENE, GRID, {"x": count}, steps=STEPS, path=path).identical(full)
    assert count.calls == 1
    assert path.read_text() == text


def test_recorded_failures_are_rows_and_run_again_on_resume(tmp_path: Path) -> None:
    path = tmp_path / "sweep.csv"
    table = sweep(SCENE, GRID, {"x": _FailsAfter(4)}, steps=STEPS, path=path, errors="record")
    assert list(table["error"][:4]) == [""] * 4
    assert all("RuntimeError: interrupted" in e for e in table["error"][4:])
    assert np.isnan(table["x"][4:]).all() and np.isfinite(table["x"][:4]).all()
    count = _FailsAfter(None)
    again = sweep(SCENE, GRID, {"x": count}, steps=STEPS, path=path, errors="record")
    assert count.calls == 2 and not any(again["error"])


def test_a_failed_replica_is_found_by_running_its_chunk_point_by_point(tmp_path: Path) -> None:
    # v0 = 500 m/s moves the sphere 5 cm in a step of 1e-4 s, five radii: the guard stops
    # that replica and the ensemble, whose points then run alone; the others keep their values
    scene = functools.partial(rolling_sphere, dt=1e-4)
    table = sweep(scene, {"v0": [0.05, 500.0, 0.04]}, ["final_position"], steps=100,
                  errors="record", guard=str(tmp_path))
    alone = sweep(scene, {"v0": [0.05, 0.04]}, ["final_position"], steps=100)
    assert table["error"][0] == "" and table["error"][2] == ""
    assert "unstable" in table["error"][1], table["error"][1]
    assert math.isnan(table["final_position"][1])
    assert np.array_equal(table["final_position"][[0, 2]], alone["final_position"])


def test_a_scene_that_cannot_be_built_is_its_point_failure() -> None:
    table = sweep(SCENE, {"radius": [0.01, -0.01]}, ["final_position"], steps=20,
                  errors="record")
    assert table["error"][0] == "" and "radius" in table["error"][1]
    with pytest.raises(SweepPointError, match=r"point 1 \(radius=-0.01\)"):
        sweep(SCENE, {"radius": [0.01, -0.01]}, ["final_position"], steps=20)


# ---------------------------------------------------------------------- decks
def test_deck_points_are_the_python_scene_and_carry_thermo() -> None:
    points = {"rmu": [0.2, 0.4], "v0": [0.05], "steps": [STEPS]}
    table = sweep(DECK, points, ["stopping_distance", "final_position"], record_every=EVERY)
    assert table.observables[:4] == ("thermo:step", "thermo:atoms", "thermo:ke",
                                     "thermo:c_rke")
    assert list(table["thermo:step"]) == [STEPS, STEPS]
    python = sweep(SCENE, {"rmu": [0.2, 0.4]}, ["stopping_distance", "final_position"],
                   steps=STEPS, record_every=EVERY)
    # the deck is the scene of rolling_sphere (same start, model, dt): the same bits
    assert np.array_equal(table["stopping_distance"], python["stopping_distance"])
    assert np.array_equal(table["final_position"], python["final_position"])


# ---------------------------------------------------------------------- files
def _mixed_table() -> SweepTable:
    """Every kind of column: ints, floats, strings with a comma, NaN, an error message."""
    params = parameter_sets([{"n": 3, "rmu": 0.1, "tag": "a,b"},
                             {"n": -2, "rmu": 1 / 3, "tag": "c"}])
    rows = [{**params.points[0], "x": 1e-300, "y": math.nan, "error": ""},
            {**params.points[1], "x": -0.0, "y": math.pi, "error": 'ValueError: "bad"\nline'}]
    return SweepTable.from_rows(params.names, params.dtypes, ["x", "y"], rows, with_error=True)


@pytest.mark.parametrize("kind", ["csv", "parquet"])
def test_tables_round_trip(tmp_path: Path, reference: SweepTable, kind: str) -> None:
    for k, table in enumerate([reference, _mixed_table()]):
        path = tmp_path / f"t{k}.{kind}"
        if kind == "csv":
            table.to_csv(path)
            back = SweepTable.read_csv(path, table.parameters)
        else:
            pytest.importorskip("pyarrow")
            table.to_parquet(path)
            back = SweepTable.read_parquet(path)
        assert back.identical(table), (back, table)


def test_table_access(reference: SweepTable) -> None:
    array = reference.as_array()
    assert array.dtype.names == reference.columns and len(reference) == 6
    array["rmu"][0] = 9.0  # a copy
    assert reference["rmu"][0] == 0.2
    assert np.asarray(reference).shape == (6,)
    with pytest.raises(KeyError, match="not a column"):
        reference["nope"]


# ---------------------------------------------------------------------- refusals
@pytest.mark.parametrize(("grid", "message"), [
    ({}, "names no parameter"),
    ([], "has no points"),
    ({"rmu": 0.1}, "must be a sequence"),
    ({"rmu": "0.1"}, "must be a sequence"),
    ({"rmu": []}, "has no values"),
    ({"rmu": [0.1, math.nan]}, "not finite"),
    ({"rmu": [0.1, "a"]}, "mixes numbers and strings"),
    ({"rmu": [True]}, "is a bool"),
    ({"rmu": [0.1, 0.1]}, "twice"),
    ([{"rmu": 0.1}, {"eta_r": 0.1}], "same names"),
    ("rmu", "must be a mapping"),
])
def test_bad_grids(grid: object, message: str) -> None:
    with pytest.raises(InputError, match=message):
        sweep(SCENE, grid, OBSERVE, steps=10)  # type: ignore[arg-type]


@pytest.mark.parametrize(("observables", "message"), [
    (["stopping"], "unknown built-in 'stopping'"),
    ({"x": 3}, "must be callable"),
    ({"": "final_position"}, "non-empty strings"),
    (3, "must be a mapping"),
])
def test_bad_observables(observables: object, message: str) -> None:
    with pytest.raises(InputError, match=message):
        sweep(SCENE, GRID, observables, steps=10)  # type: ignore[arg-type]


def test_an_observable_must_return_a_number() -> None:
    with pytest.raises(SweepPointError, match="must return one real number"):
        sweep(SCENE, {"rmu": [0.2]}, {"x": lambda sim, traj: traj.x[-1]}, steps=5)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"steps": None}, "`steps` must be an int >= 1"),
    ({"steps": 10, "record_every": 0}, "`record_every`"),
    ({"steps": 10, "chunk_size": 0}, "`chunk_size`"),
    ({"steps": 10, "errors": "ignore"}, "`errors`"),
    ({"steps": 10, "executor": object()}, "submit"),
])
def test_bad_options(kwargs: dict, message: str) -> None:
    with pytest.raises(InputError, match=message):
        sweep(SCENE, GRID, OBSERVE, **kwargs)


def test_bad_decks(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="no such deck"):
        sweep(tmp_path / "in.none", {"rmu": [0.1]})
    with pytest.raises(InputError, match="`steps` applies to Python scenes"):
        sweep(DECK, {"rmu": [0.1]}, steps=10)
    with pytest.raises(InputError, match="cannot be a LIGGGHTS variable"):
        sweep(DECK, {"r-mu": [0.1]})
    with pytest.raises(InputError, match="must be a callable"):
        sweep(3, {"rmu": [0.1]})  # type: ignore[arg-type]
    broken = tmp_path / "in.broken"
    broken.write_text(DECK.read_text().replace("pair_coeff * *", "pair_coeff 1 7"))
    with pytest.raises(SweepPointError, match=r"point 0 \(rmu=0.1\): .*in.broken:\d+"):
        sweep(broken, {"rmu": [0.1]})


def test_a_process_pool_needs_picklable_observables() -> None:
    with ProcessPoolExecutor(1) as pool, pytest.raises(InputError, match="picklable"):
        sweep(SCENE, GRID, {"x": lambda sim, traj: 0.0}, steps=10, executor=pool)


def test_a_file_of_another_sweep_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "other.csv"
    path.write_text("mu,stop\n0.1,0.2\n")
    with pytest.raises(InputError, match="another sweep's table"):
        sweep(SCENE, GRID, OBSERVE, steps=10, path=path)
    path.write_text("rmu,eta_r,x\nabc,0.1,0.2\n")
    with pytest.raises(InputError, match=r"other\.csv:2"):
        sweep(SCENE, GRID, {"x": "final_position"}, steps=10, path=path)
