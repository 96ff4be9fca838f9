"""``epsd3 tradeoff``: the script rewriting, the measurements and the outputs, on cheap ladders.

The ladders here are coarse (dt >= 5e-5 s on short scenes, a few thousand steps in all): the
documented table in ``docs/tradeoff.md`` is the expensive one.
"""

from __future__ import annotations

import csv
import functools
import importlib.util
import io
import json

import numpy as np
import pytest

from epsd3.analysis import analytic, measure, scenes
from epsd3.analysis.tradeoff.analytic import rolling_sphere_analytic
from epsd3.analysis.tradeoff.observable import parse_observables
from epsd3.analysis.tradeoff.runner import ladder, parse_precisions, tradeoff
from epsd3.analysis.tradeoff.script import prepare_commands, script_setup
from epsd3.cli import main
from epsd3.dem.simulation import Simulation
from epsd3.errors import InputError
from epsd3.lexer import parse_script, read_script
from epsd3.liggghts.script import ScriptRunner
from refdata import REFERENCE

ROLL = REFERENCE / "roll_plane_base" / "in.roll_plane_base"
PAIR = REFERENCE / "pair_roll_off" / "in.pair_roll_off"
#: The configuration (k_fac, rolling, precision) of a scene run as it is.
SCENE = (None, None, "float64")


def texts(cmds) -> list[str]:
    return [c.text for c in cmds]


# ----------------------------------------------------------------------------- rewriting
def test_prepare_commands_rewrites_dt_runs_k_fac_and_rolling() -> None:
    script = parse_script("\n".join([
        "units si", "timestep 1e-05", "fix m7 all property/global rollingStiffness scalar 2.25",
        "pair_style gran model hertz tangential history rolling_friction epsd3 torsionTorque on",
        "fix zw all wall/gran model hertz tangential history rolling_friction epsd3 primitive "
        "type 1 zplane 0.0 torsionTorque on",
        "fix ts all check/timestep/gran 1 0.1 0.1", "dump d all custom 1 f id x",
        "dump_modify d sort id", "run 90000", "timestep 2e-05", "run 0", "run 333", "unfix ts",
        "undump d"]), path="in.x")
    out = texts(prepare_commands(script, dt=1e-4, k_fac=5.0, rolling=False))
    assert out == [
        "units si", "timestep 0.0001", "fix m7 all property/global rollingStiffness scalar 5.0",
        "pair_style gran model hertz tangential history",
        "fix zw all wall/gran model hertz tangential history primitive type 1 zplane 0.0",
        "run 9000", "timestep 0.0002", "run 0", "run 33"]
    assert texts(prepare_commands(script, first_run_only=True))[-1] == "run 0"
    assert len(prepare_commands(script, first_run_only=True)) == 6
    # nothing asked: only the output and the check fix go
    assert len(prepare_commands(script)) == len(script) - 5


def test_prepare_commands_refuses_what_it_cannot_rewrite() -> None:
    with pytest.raises(InputError, match=r"\$ variables"):
        prepare_commands(parse_script("variable d equal 1e-5\ntimestep ${d}\nrun 10"), dt=1e-4)
    with pytest.raises(InputError, match="no timestep before"):
        prepare_commands(parse_script("units si\nrun 10"), dt=1e-4)
    with pytest.raises(InputError, match="rollingStiffness"):
        prepare_commands(parse_script("timestep 1e-5\nrun 10"), k_fac=3.0)


def test_observables_and_ladder() -> None:
    obs = parse_observables("stop, omega,vx,thermo:c_rke,bed_height")
    assert [o.key for o in obs] == ["stop", "omega", "vx", "thermo:c_rke", "height"]
    assert obs[0].label == "stop [m]" and obs[2].unit == "m/s"
    for bad in ("speed", "stop,stop", ""):
        with pytest.raises(InputError):
            parse_observables(bad)
    steps = ladder(1e-6, 1e-3, 4)
    assert steps[0] == 1e-6 and steps[-1] == pytest.approx(1e-3)
    assert np.allclose(np.diff(np.log(steps)), np.log(10))
    with pytest.raises(InputError):
        ladder(1e-3, 1e-6, 4)


# ----------------------------------------------------------------------------- analytic
def test_rolling_sphere_analytic_is_the_rigid_body_value() -> None:
    exact = rolling_sphere_analytic(script_setup(ROLL).simulation)
    assert exact is not None
    # the classic 0.7 v0^2 / (rmu g) = 0.178389 m, less the lever arm and the initial slip of
    # roll_plane_base (omega = v0/R, not v0/c_r): 0.14 % smaller
    classic = analytic.stopping_distance_estimate(0.5, 0.1)
    assert exact["stop"] == pytest.approx(classic, rel=2e-3) and exact["stop"] < classic
    assert exact["stop_time"] == pytest.approx(0.5 / analytic.deceleration_estimate(0.1),
                                               rel=2e-3)
    # not a rolling sphere: two particles, or a sliding start, or no rolling resistance
    assert rolling_sphere_analytic(script_setup(PAIR).simulation) is None
    assert rolling_sphere_analytic(scenes.rolling_sphere(omega=0.0)) is None
    assert rolling_sphere_analytic(script_setup(ROLL, rolling=False).simulation) is None


# ----------------------------------------------------------------------------- running
@pytest.mark.filterwarnings("ignore::epsd3.errors.TimestepWarning")  # 8e-4 s on purpose
def test_factory_ladder_measures_the_stop_as_scenes_stopping_does() -> None:
    """rolling_sphere(v0=0.1) from Python: every run's stopping distance equals that of
    scenes.run_until_stopped + measure.stopping on the same scene (the same trajectory, the
    same interpolation), and the table's errors are those values against the analytic."""
    make = functools.partial(scenes.rolling_sphere, v0=0.1)
    dts = [8e-4, 2e-4, 5e-5]
    result = tradeoff(make, dts=dts, duration=0.2, observables="stop,omega")
    assert [r.dt for r in result.runs] == sorted(dts)
    exact = result.analytic[SCENE]["stop"]
    rows = result.rows()
    for run, row in zip(result.runs, rows, strict=True):
        traj = scenes.run_until_stopped(make(dt=run.dt), max_time=0.2)
        stop = measure.stopping(traj)
        assert stop is not None
        assert run.values["stop"][0] == pytest.approx(stop.distance, rel=1e-12)
        assert row["stop_err_analytic"] == pytest.approx((stop.distance - exact) / exact,
                                                         rel=1e-9)
        assert row["speedup"] == pytest.approx(result.runs[0].wall_time / run.wall_time)
        assert run.fraction == pytest.approx(run.dt / result.advice[SCENE].critical_dt)
        assert run.steps == round(0.2 / run.dt)
    # the physics: at 5e-5 s the rolling spring loads over several steps, its uncapped
    # dashpot takes speed (the stop falls short); at 8e-4 s it is capped at once (no loss)
    assert rows[0]["stop_err_analytic"] < -0.05
    assert abs(rows[-1]["stop_err_analytic"]) < abs(rows[0]["stop_err_analytic"])
    conv = result.convergence(SCENE)
    assert conv["stop"][0] == pytest.approx(rows[1]["stop_err_ref"])
    # the analytic rest angular velocity (0) applies only to runs past the analytic stop
    assert result.analytic[SCENE]["omega"] == 0.0
    short = tradeoff(make, dts=[1e-3], duration=0.1, observables="stop,omega")
    assert "omega" not in short.analytic[SCENE]


def test_script_ladder_with_k_fac_and_rolling_on_off() -> None:
    result = tradeoff(ROLL, dts=[1e-3], k_facs=[2.25, 10.0], rolling=[True, False],
                      observables="stop")
    assert result.configs == [(2.25, True, "float64"), (2.25, False, "float64"),
                              (10.0, True, "float64"), (10.0, False, "float64")]
    crit = {c[:2]: a.critical_dt for c, a in result.advice.items()}
    # a stiffer rolling spring restrains the rotation more: a smaller critical step; without
    # rolling resistance k_fac does not matter
    assert crit[(10.0, True)] < crit[(2.25, True)] < crit[(2.25, False)]
    assert crit[(2.25, False)] == crit[(10.0, False)]
    by = {r.config[:2]: r for r in result.runs}
    assert by[(2.25, False)].values["stop"] is None  # nothing stops it
    assert by[(2.25, True)].values["stop"][0] == pytest.approx(
        result.analytic[(2.25, True, "float64")]["stop"], rel=1e-4)
    assert "| rolling | k_fac | dt [s] |" in result.to_markdown()
    assert "| off | 10 | 0.001 |" in result.to_markdown()


def test_per_atom_and_thermo_observables_of_a_script() -> None:
    """pair_roll_off (two spheres) at dt 1e-4 and 2e-4: the dump-column and thermo values are
    those of the rewritten script run directly."""
    result = tradeoff(PAIR, dts=[1e-4, 2e-4], observables="position,vx,thermo:c_rke,height")
    assert result.analytic == {}
    run = result.runs[0]
    runner = ScriptRunner(PAIR.parent, log=io.StringIO())
    for cmd in prepare_commands(read_script(PAIR), dt=1e-4):
        runner.execute(cmd)
    p = runner.p
    order = np.argsort(p.id)
    assert np.array_equal(run.values["vx"], p.v[0][order])
    assert np.array_equal(run.values["position"], p.x.ravel())
    assert run.values["thermo:c_rke"][0] == runner.result(PAIR).thermo[-1].column("c_rke")[-1]
    assert run.values["height"][0] == pytest.approx(float((p.x[2] + p.radius).mean()))
    row = result.rows()[1]
    scale = np.abs(run.values["vx"]).max()
    assert row["vx_err_ref"] == pytest.approx(
        np.abs(result.runs[1].values["vx"] - run.values["vx"]).max() / scale)
    with pytest.raises(InputError, match="thermo_style has no"):
        tradeoff(PAIR, dts=[2e-4], observables="thermo:c_nope")
    with pytest.raises(InputError, match="only for input scripts"):
        tradeoff(functools.partial(scenes.rolling_sphere, v0=0.1), dts=[1e-3], duration=0.01,
                 observables="thermo:ke")


def test_arguments_are_validated() -> None:
    with pytest.raises(InputError, match="exactly one of"):
        tradeoff(ROLL)
    with pytest.raises(InputError, match="`duration`"):
        tradeoff(scenes.rolling_sphere, dts=[1e-4])
    with pytest.raises(InputError, match="`duration` applies"):
        tradeoff(ROLL, dts=[1e-4], duration=1.0)
    with pytest.raises(InputError, match="`dts`"):
        tradeoff(ROLL, dts=[-1e-4])


def test_cli_writes_table_csv_json_and_plot(tmp_path, capsys) -> None:
    out = [tmp_path / n for n in ("t.csv", "t.json", "t.png")]
    status = main(["tradeoff", str(ROLL), "--dt", "5e-4,1e-3", "--observe", "stop,omega",
                   "--csv", str(out[0]), "--json", str(out[1]), "--plot", str(out[2]),
                   "--no-progress"])
    assert status == 0
    text = capsys.readouterr().out
    assert "| dt [s] | dt/dt_c | steps | stop [m] | stop [m] err vs analytic |" in text
    assert "critical time step 0.001064 s (tangential spring with rotation" in text
    assert "| 0.0005 |" in text and "(reference)" in text
    with out[0].open() as fh:
        rows = list(csv.DictReader(fh))
    data = json.loads(out[1].read_text())
    assert [float(r["dt"]) for r in rows] == [run["dt"] for run in data["runs"]] == [5e-4, 1e-3]
    assert float(rows[1]["stop"]) == data["runs"][1]["stop"]
    assert data["configs"][0]["binding_mode"] == "tangential spring with rotation"
    if importlib.util.find_spec("matplotlib") is None:  # the plot extra is not installed
        assert "(no plot: install matplotlib" in text and not out[2].exists()
    else:
        assert out[2].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["tradeoff", str(ROLL), "--dt", "1e-3", "--ladder", "3"]) == 2


def test_cli_writes_no_file_next_to_the_script_when_a_run_goes_unstable(tmp_path,
                                                                        capsys) -> None:
    """The help says tradeoff writes no files; an unstable run used to leave the guard's
    last good state (epsd3-last-good*.npz) beside the script."""
    deck = tmp_path / "in.deck"
    deck.write_text(ROLL.read_text())
    assert main(["tradeoff", str(deck), "--dt", "0.01", "--no-progress"]) == 1  # 9.4 dt_c
    err = capsys.readouterr().err
    assert err.startswith(f"epsd3: error: {deck}:35: at step ")  # the run line
    assert "The explicit integration is unstable" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.deck"]


def test_ladder_cannot_end_at_a_critical_step_of_zero() -> None:
    """rmu 1e160 (LIGGGHTS accepts it) makes k_r inf: a ZeroDivisionError before."""
    with pytest.raises(InputError, match=r"beyond float64 \(critical time step 0\)"):
        tradeoff(functools.partial(scenes.rolling_sphere, rmu=1e160), n_ladder=3,
                 duration=1e-3)


@pytest.mark.parametrize("argv", [["--dt", "1e-300"], ["--ladder", "3", "--dt-min", "1e-300"]])
def test_cli_refuses_a_ladder_that_would_run_for_years(capsys, argv: list[str]) -> None:
    """A tiny time step used to start 1e296 steps."""
    assert main(["tradeoff", str(ROLL), "--no-progress", *argv]) == 2
    err = capsys.readouterr().err
    assert "the runs would take 9e+299 time steps in all (the smallest dt, 1e-300 s, needs " \
           "9e+299), more than 1e+08: give larger time steps" in err


def test_plot_of_a_single_run_has_no_empty_legend(tmp_path) -> None:
    """matplotlib warned "No artists with labels found" (a traceback under -W error)."""
    pytest.importorskip("matplotlib")
    result = tradeoff(functools.partial(scenes.rolling_sphere, rmu=0.1), dts=[1e-4],
                      duration=1e-3, observables="vx")
    assert result.plot(tmp_path / "one.png")
    assert (tmp_path / "one.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# ----------------------------------------------------------------------------- precision
#: The keys of a default (float64) row, as they were before the precision option: the
#: default outputs must not change.
DEFAULT_ROW_KEYS = ["k_fac", "rolling", "dt", "dt_over_critical", "critical_dt", "steps",
                    "wall_s", "speedup", "stop", "stop_analytic", "stop_err_analytic",
                    "stop_err_analytic_kind", "stop_err_ref", "stop_err_ref_kind"]


def _direct(make, dt: float, duration: float, precision: str):
    """A run made without epsd3.analysis.tradeoff: the stop and the final state."""
    sim = make(dt=dt, precision=precision)
    traj = sim.run(round(duration / dt), guard=False)
    return measure.stopping(traj), sim.particles


def _err(a: float, b: float) -> float:
    return (a - b) / b


@pytest.mark.filterwarnings("ignore::epsd3.errors.TimestepWarning")  # 8e-4 s on purpose
def test_float32_error_against_float64_is_that_of_two_direct_runs() -> None:
    """rolling_sphere(v0=0.1) from Python in both precisions: each float32 run's error
    against float64 is that of two runs made directly with Simulation(precision=...)."""
    make = functools.partial(scenes.rolling_sphere, v0=0.1)
    dts = [2e-4, 8e-4]
    result = tradeoff(make, dts=dts, duration=0.2, observables="stop,omega,vx",
                      precisions=("float32", "float64"))  # any order: float64 first
    assert result.precisions == ("float64", "float32")
    assert result.configs == [SCENE, (None, None, "float32")]
    assert [(r.precision, r.dt) for r in result.runs] == [
        ("float64", 2e-4), ("float64", 8e-4), ("float32", 2e-4), ("float32", 8e-4)]
    crit = {c: a.critical_dt for c, a in result.advice.items()}
    assert crit[(None, None, "float32")] == crit[SCENE]
    rows = result.rows()
    for run, row in zip(result.runs, rows, strict=True):
        assert row["precision"] == run.precision
        if run.precision == "float64":
            assert row["stop_err_float64"] is None and row["speedup_vs_float64"] is None
            continue
        base = result.baseline(run)
        assert base is not None and (base.dt, base.precision) == (run.dt, "float64")
        (s64, p64), (s32, p32) = (_direct(make, run.dt, 0.2, p)
                                  for p in ("float64", "float32"))
        # the runs are those made directly, bit for bit
        assert np.array_equal(run.values["vx"], p32.v[0])
        assert np.array_equal(base.values["vx"], p64.v[0])
        assert row["vx_err_float64"] == _err(float(p32.v[0, 0]), float(p64.v[0, 0]))
        w64, w32 = (float(np.sqrt((p.omega ** 2).sum())) for p in (p64, p32))
        assert row["omega_err_float64"] == _err(w32, w64)
        # the stop: the tradeoff's interpolation and measure.stopping's differ in operation
        # order, a few ulps (2e-16) of the distance each, so the error by < 1e-14
        assert row["stop_err_float64"] == pytest.approx(_err(s32.distance, s64.distance),
                                                        rel=0, abs=1e-14)
        # float32 does differ (the column is not 0), within the kernels' float32 bound
        # (tests/test_precision.py: 2e-6 of the terms)
        assert 0 < abs(row["stop_err_float64"]) < 2e-6
        assert row["speedup_vs_float64"] == base.wall_time / run.wall_time
    text = result.to_markdown()
    assert ("| precision | dt [s] | dt/dt_c | steps | stop [m] | stop [m] err vs analytic | "
            "stop [m] err vs ref | stop [m] err vs float64 |") in text
    assert text.count("| float64 |") == 2 and text.count("| float32 |") == 2
    assert "| wall [s] | speed-up | speed-up vs float64 |" in text
    assert "Convergence of the reference (float32): dt = 0.0008 s" in text


@pytest.mark.filterwarnings("ignore::epsd3.errors.TimestepWarning")  # 1e-3 s on purpose
def test_float32_from_the_cli_script_path(tmp_path, capsys) -> None:
    """`epsd3 tradeoff --precision float64,float32` on roll_plane_base at dt = 1e-3: the
    float32 runs are ScriptRunner(precision="float32") runs, and CSV, JSON and the plot
    carry the precision."""
    out = [tmp_path / n for n in ("t.csv", "t.json", "t.png")]
    status = main(["tradeoff", str(ROLL), "--dt", "1e-3", "--observe", "omega,position",
                   "--precision", "float64,float32", "--csv", str(out[0]), "--json",
                   str(out[1]), "--plot", str(out[2]), "--no-progress"])
    assert status == 0
    text = capsys.readouterr().out
    assert "| precision | dt [s] |" in text and "position [m] err vs float64" in text
    finals = {}
    for precision in ("float64", "float32"):
        runner = ScriptRunner(ROLL.parent, log=io.StringIO(), precision=precision)
        for cmd in prepare_commands(read_script(ROLL), dt=1e-3):
            runner.execute(cmd)
        finals[precision] = runner.p
    p64, p32 = finals["float64"], finals["float32"]
    w64, w32 = (float(np.sqrt((p.omega ** 2).sum())) for p in (p64, p32))
    with out[0].open() as fh:
        rows = list(csv.DictReader(fh))
    data = json.loads(out[1].read_text())
    assert [r["precision"] for r in rows] == ["float64", "float32"]
    assert [c["precision"] for c in data["configs"]] == ["float64", "float32"]
    single = data["runs"][1]
    assert single["omega"] == w32 and data["runs"][0]["omega"] == w64
    assert single["omega_err_float64"] == _err(w32, w64) == float(rows[1]["omega_err_float64"])
    scale = np.abs(p64.x).max()
    assert single["position_err_float64"] == np.abs(p32.x - p64.x).max() / scale
    assert single["position_err_float64"] > 0 and rows[0]["omega_err_float64"] == ""
    if importlib.util.find_spec("matplotlib") is not None:
        assert out[2].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["tradeoff", str(ROLL), "--dt", "1e-3", "--precision", "float16"]) == 2
    assert "unknown precision 'float16'" in capsys.readouterr().err


def test_default_output_has_no_precision_and_float32_alone_is_named() -> None:
    """float64 alone (the default, or asked) writes what it wrote before the option; float32
    alone names its precision but has nothing to compare with."""
    make = functools.partial(scenes.rolling_sphere, v0=0.1)
    kw = dict(dts=[1e-3], duration=0.05, observables="stop")
    default = tradeoff(make, **kw)
    asked = tradeoff(make, **kw, precisions="float64")
    for result in (default, asked):
        assert list(result.rows()[0]) == DEFAULT_ROW_KEYS
        assert list(result.to_dict()["configs"][0]) == [
            "k_fac", "rolling", "critical_dt", "binding_mode", "binding_type_pair", "analytic",
            "convergence"]
        assert "float" not in result.to_markdown() and "precision" not in result.to_markdown()
    assert default.runs[0].values["stop"] == asked.runs[0].values["stop"]
    assert default.to_markdown().splitlines()[2] == asked.to_markdown().splitlines()[2] == (
        "- the scene: critical time step 0.001064 s (tangential spring with rotation, particle "
        "type 1 on wall type 1); reference = the run at dt = 0.001 s")

    # a factory without a precision argument still works for the default
    def plain(dt: float = 1e-5) -> Simulation:
        return scenes.rolling_sphere(v0=0.1, dt=dt)

    assert tradeoff(plain, **kw).runs[0].values["stop"] == default.runs[0].values["stop"]
    alone = tradeoff(make, **kw, precisions=["float32"])
    row = alone.rows()[0]
    assert row["precision"] == "float32" and "stop_err_float64" not in row
    assert alone.baseline(alone.runs[0]) is None
    text = alone.to_markdown()
    assert "- float32: critical time step" in text and "err vs float64" not in text
    assert "| precision |" not in text
    for bad, match in (("float16", "unknown precision"), ("float64,float64", "twice"),
                       ("", "names no precision")):
        with pytest.raises(InputError, match=match):
            parse_precisions(bad)
        with pytest.raises(InputError, match="`precisions`"):
            tradeoff(make, **kw, precisions=bad)


def test_a_general_plane_has_the_analytic_stop_of_the_primitive_plane_it_equals() -> None:
    """The analytic solution reads the wall's declared geometry, so ``PlaneWall.through`` the
    plane of the primitive ``zplane`` gives the same stop, to the bit: the signed distance
    ``(x - p) . n`` of the general plane is the primitive's ``x_z - offset`` for n = e_z."""
    from epsd3.dem.walls import PlaneWall

    sim = scenes.rolling_sphere(v0=0.1)
    want = rolling_sphere_analytic(sim)
    (plane,) = sim.walls
    assert want is not None and plane.plane == "zplane"
    through = PlaneWall.through((0.0, 0.0, plane.offset), (0.0, 0.0, 1.0),
                                material_type=plane.material_type)
    general = Simulation(sim.particles, scenes.material(), sim.model, dt=sim.dt,
                         fixes=[through if f is plane else f for f in sim.fixes])
    assert rolling_sphere_analytic(general) == want
    tilted = PlaneWall.through((0.0, 0.0, plane.offset), (0.0, 1e-3, 1.0),
                               material_type=plane.material_type)
    off_axis = Simulation(sim.particles, scenes.material(), sim.model, dt=sim.dt,
                          fixes=[tilted if f is plane else f for f in sim.fixes])
    assert rolling_sphere_analytic(off_axis) is None  # gravity is no longer normal to it
