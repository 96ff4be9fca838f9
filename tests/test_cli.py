"""The console command, run in-process and as ``python -m epsd3``."""

from __future__ import annotations

import io
import re
import subprocess
import sys
from pathlib import Path

import pytest

from epsd3 import __version__, cli
from epsd3.cli import (
    EXIT_ACCEPT,
    EXIT_CANNOT_TELL,
    EXIT_FILE,
    EXIT_INTERNAL,
    EXIT_INTERRUPTED,
    EXIT_REFUSE,
    main,
)
from epsd3.testing.reference_case import CASES as REFERENCE


def _row(out: str, label: str) -> tuple[float, float, float]:
    """Simulated, analytic and ratio of the demo table row ``label  sim  est  formula  ratio``."""
    line = next(x for x in out.splitlines() if x.strip().startswith(label))
    words = line.strip()[len(label):].split()
    return float(words[0]), float(words[1]), float(words[-1])


def test_demo_rolls_a_sphere_against_the_analytic_values(capsys) -> None:
    assert main(["demo", "--no-plot"]) == 0  # roll is the default
    out = capsys.readouterr().out
    assert "epsd3 demo: a sphere rolling to rest on a plane" in out
    x_sim, x_est, x_ratio = _row(out, "stopping distance [m]")
    _, a_est, a_ratio = _row(out, "deceleration [m/s^2]")
    assert x_est == 0.178389 and a_est == 0.700714  # 0.7 v0^2/(rmu g), (5/7) rmu g
    # the uncapped rolling dashpot of the first steps costs ~2.4 % (LIGGGHTS: 2.3 %)
    assert 0.97 < x_ratio < 0.98
    assert x_ratio == pytest.approx(x_sim / x_est, abs=1e-5)  # both printed to 6 digits
    # the cap's rigid-body value with the lever arm R - delta/2 is 5.8e-4 above (5/7) rmu g
    assert a_ratio == 1.000578 and "(ratio 1.000000000)" in out


def test_demo_roll_writes_a_plot_and_shows_progress_on_a_terminal(capsys, monkeypatch,
                                                                  tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    png = tmp_path / "roll.png"
    assert main(["demo", "roll", "--rmu", "0.5", "--plot", str(png)]) == 0
    captured = capsys.readouterr()
    assert f"plot written to {png}" in captured.out
    assert "100.0% step" in captured.err and captured.err.endswith("\n")
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR"
    width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    assert (width, height) == (720, 540)  # 6 x 4.5 in at 120 dpi
    assert len(data) > 10_000  # axes, three curves and the legend, not an empty canvas


def test_demo_loop_prints_the_loop_table_against_the_exact_area(capsys) -> None:
    assert main(["demo", "loop", "--steps-per-cycle", "400", "--no-plot"]) == 0
    out = capsys.readouterr().out
    assert "theta_y = M_max/k_r = 0.0444444 rad" in out
    rows = [line.split() for line in out.splitlines() if line.strip().startswith(("1.50", "5.00"))]
    ratios = [float(r[-1]) for r in rows]
    assert len(ratios) == 2 and all(1.0 < q < 1.03 for q in ratios)


def test_demo_loop_writes_a_plot(capsys, tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    png = tmp_path / "loop.png"
    assert main(["demo", "loop", "--steps-per-cycle", "100", "--plot", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("which", ["roll", "loop"])
def test_demo_refuses_zero_rolling_friction(capsys, which: str) -> None:
    assert main(["demo", which, "--rmu", "0"]) == 2
    assert "`--rmu` and `--k-fac` must be positive" in capsys.readouterr().err


@pytest.mark.parametrize("argv, message", [
    (["demo", "--steps-per-cycle", "10"], "`--steps-per-cycle` applies to `epsd3 demo loop`"),
    (["demo", "loop", "--v0", "1"], "`--v0` applies to `epsd3 demo roll`"),
    (["demo", "roll", "--dt", "0"], "`--v0` and `--dt` must be positive")])
def test_demo_options_of_the_other_demo_are_refused(capsys, argv: list[str],
                                                    message: str) -> None:
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def test_check_exit_status(capsys) -> None:
    assert main(["check", str(REFERENCE / "pair_mixed_on" / "in.pair_mixed_on")]) == 0
    assert "Problems: none" in capsys.readouterr().out


def test_check_missing_file(capsys) -> None:
    assert main(["check", "no/such/file.in"]) == 2
    assert "epsd3: error:" in capsys.readouterr().err


def test_python_dash_m_and_version() -> None:
    done = subprocess.run([sys.executable, "-m", "epsd3", "--version"], capture_output=True,
                          text=True, check=True)
    assert done.stdout.strip() == f"epsd3 {__version__}"


def test_run_executes_a_script_and_writes_its_dump(tmp_path: Path, capsys) -> None:
    script = (REFERENCE / "roll_plane_base" / "in.roll_plane_base").read_text()
    (tmp_path / "in.short").write_text(script.replace("run 90000", "run 50"))
    assert main(["run", str(tmp_path / "in.short"), "--no-progress"]) == 0
    dump = (tmp_path / "dump.traj").read_text().splitlines()
    assert dump[0] == "ITEM: TIMESTEP" and "Loop time of" in capsys.readouterr().out


def test_run_reports_an_unsupported_command_with_its_line(tmp_path: Path, capsys) -> None:
    (tmp_path / "in.bad").write_text("units si\nfrobnicate all\n")
    # a script that fails is status 1 (issue 16: 2 is for usage and file errors)
    assert main(["run", str(tmp_path / "in.bad")]) == EXIT_REFUSE
    assert "in.bad:2:" in capsys.readouterr().err


def test_run_says_at_once_which_lines_it_will_refuse(tmp_path: Path, capsys) -> None:
    """A deck that ends in write_restart is refused there, after its runs: the note comes
    before them (the LIGGGHTS-PUBLIC insert_stream tutorial ran 2000 steps, then failed)."""
    script = (REFERENCE / "roll_plane_base" / "in.roll_plane_base").read_text()
    text = script.replace("run 90000", "run 20") + (
        "if \"1 > 2\" then \"fix ht all heat/gran initial_temperature 300\"\n"
        "write_restart final.restart\nfix ht all ${style} initial_temperature 300\n")
    (tmp_path / "in.restart").write_text(text)
    assert main(["run", str(tmp_path / "in.restart"), "--no-progress"]) == EXIT_REFUSE
    out = capsys.readouterr()
    notes = [line for line in out.err.splitlines() if line.startswith("epsd3 run: note:")]
    n = len(script.replace("run 90000", "run 20").splitlines())
    assert [re.search(r"in\.restart:(\d+)", line).group(1) for line in notes] == [str(n + 2)]
    assert "write_restart" in notes[0] and "if it gets there" in notes[0]
    assert "Loop time of" in out.out  # the run before it was done
    assert "epsd3: error:" in out.err.split(notes[-1], 1)[1]  # and the refusal came after
    from epsd3.liggghts.script import outside_subset  # the quoted fix in the if is not a line
    assert len(outside_subset(tmp_path / "in.restart")) == 1


def test_run_of_a_clean_deck_has_no_note(tmp_path: Path, capsys) -> None:
    script = (REFERENCE / "roll_plane_base" / "in.roll_plane_base").read_text()
    (tmp_path / "in.short").write_text(script.replace("run 90000", "run 5"))
    assert main(["run", str(tmp_path / "in.short"), "--no-progress"]) == 0
    assert "note:" not in capsys.readouterr().err


# ----------------------------------------------------------------------------- exit statuses
def test_exit_statuses_are_distinct_and_in_the_help(capsys) -> None:
    codes = (EXIT_ACCEPT, EXIT_REFUSE, EXIT_FILE, EXIT_CANNOT_TELL, EXIT_INTERNAL,
             EXIT_INTERRUPTED)
    assert codes == (0, 1, 2, 3, 4, 130) and set(codes) == cli.EXIT_STATUSES
    for argv in (["--help"], ["check", "--help"], ["run", "--help"]):
        assert main(argv) == EXIT_ACCEPT  # --help returns, it does not raise SystemExit
        out = capsys.readouterr().out
        assert "exit status:" in out
        assert all(f"\n  {c} " in out for c in codes)
    readme = (Path(__file__).parents[1] / "README.md").read_text()
    assert all(f"| {c} |" in readme for c in codes)


def test_usage_error_returns_two_without_raising(capsys) -> None:
    assert main(["check"]) == EXIT_FILE
    assert main(["frobnicate"]) == EXIT_FILE
    assert "Traceback" not in capsys.readouterr().err


def _boom(exc: BaseException):
    def run(args) -> int:
        raise exc
    return run


@pytest.mark.parametrize("exc, status, text", [
    (KeyboardInterrupt(), EXIT_INTERRUPTED, "epsd3: interrupted\n"),
    (MemoryError(), EXIT_FILE, "epsd3: error: too large: not enough memory (MemoryError); "),
    (MemoryError("Unable to allocate 12.0 GiB"), EXIT_FILE,
     "epsd3: error: too large: not enough memory (Unable to allocate 12.0 GiB); make the "),
    (ZeroDivisionError("float division by zero"), EXIT_INTERNAL,
     "epsd3: internal error: ZeroDivisionError: float division by zero. This is a bug"),
    (PermissionError(13, "Permission denied", "in.locked"), EXIT_FILE,
     "epsd3: error: in.locked: Permission denied\n"),
])
def test_every_exception_ends_in_one_line_and_its_status(capsys, monkeypatch, exc, status,
                                                         text) -> None:
    monkeypatch.setattr(cli, "_check", _boom(exc))
    assert main(["check", "in.any"]) == status
    err = capsys.readouterr().err
    assert err.startswith(text) and err.count("\n") == 1 and "Traceback" not in err


def test_debug_shows_the_traceback_of_an_internal_error(capsys, monkeypatch) -> None:
    monkeypatch.setattr(cli, "_check", _boom(ZeroDivisionError("x")))
    assert main(["check", "--debug", "in.any"]) == EXIT_INTERNAL
    err = capsys.readouterr().err
    assert err.startswith("Traceback") and "ZeroDivisionError: x" in err
    assert err.rstrip().splitlines()[-1].startswith("epsd3: internal error: ZeroDivisionError")


def _deck(tmp_path: Path, old: str, new: str) -> Path:
    text = (REFERENCE / "roll_plane_base" / "in.roll_plane_base").read_text()
    assert old in text
    path = tmp_path / "in.deck"
    path.write_text(text.replace(old, new))
    return path


@pytest.mark.parametrize("e", ["0", "-0.5"])
def test_check_refuses_a_restitution_of_zero_or_less_without_a_traceback(capsys, tmp_path,
                                                                           e: str) -> None:
    """LIGGGHTS 3.8.0 stops with ``ERROR: 0.05 < coefficientRestitution <= 1 required`` for
    both (run live); check used to end in ``math domain error`` (the log of beta)."""
    deck = _deck(tmp_path, "coefficientRestitution peratomtypepair 1 0.5",
                 f"coefficientRestitution peratomtypepair 1 {e}")
    assert main(["check", str(deck)]) == EXIT_REFUSE
    out = capsys.readouterr().out
    assert "0.05 < coefficientRestitution <= 1 required" in out
    row = next(line for line in out.splitlines() if line.startswith("1-1 "))
    assert row.split()[4] == f"{float(e):g}" and row.split()[-1] == "-"  # e shown, beta "-"


def test_check_refuses_units_real_with_pair_gran(capsys, tmp_path) -> None:
    """The mutant "check no longer refusing units real with pair gran" (issue 16). LIGGGHTS
    3.8.0 on this deck (run live, at its first run): ``ERROR: Cannot use a non-consistent
    unit system with pair gran. Please use si,cgs or lj. (./src/pair_gran.cpp:240)``."""
    deck = _deck(tmp_path, "units si", "units real")
    assert main(["check", str(deck)]) == EXIT_REFUSE
    out = capsys.readouterr().out
    assert "would REFUSE" in out
    assert re.search(rf"^{re.escape(str(deck))}:\d+: error: Cannot use a non-consistent unit "
                     r"system with pair gran\. Please use si,cgs or lj\. \[LIGGGHTS 3\.8\.0 "
                     r"stops with ERROR\]$", out, re.M)


@pytest.mark.parametrize("rmu, eta_r", [("1e21", "0.3"), ("1e160", "0.3"), ("0.1", "1e11")])
def test_check_gives_timestep_advice_for_huge_rolling_parameters(capsys, tmp_path, rmu: str,
                                                                 eta_r: str) -> None:
    """LIGGGHTS accepts these; the advice ended in ZeroDivisionError or LinAlgError."""
    deck = _deck(tmp_path, "RollingFriction peratomtypepair 1 0.1\nfix m6 all property/global "
                 "coefficientRollingViscousDamping peratomtypepair 1 0.3",
                 f"RollingFriction peratomtypepair 1 {rmu}\nfix m6 all property/global "
                 f"coefficientRollingViscousDamping peratomtypepair 1 {eta_r}")
    assert main(["check", str(deck)]) in (EXIT_ACCEPT, EXIT_CANNOT_TELL)
    captured = capsys.readouterr()
    assert captured.err == ""  # no internal error
    if "Timestep advice (" in captured.out:
        assert "WARNING: dt = 1e-05 s" in captured.out


def test_demo_refuses_a_time_step_past_the_critical_one(capsys) -> None:
    """``--dt 1`` ran unguarded and printed plausible numbers (a 0.45 stopping ratio)."""
    assert main(["demo", "--dt", "1", "--no-plot"]) == EXIT_FILE
    captured = capsys.readouterr()
    assert "stopping distance" not in captured.out
    assert captured.err.startswith("epsd3: error: `--dt`: dt = 1 s is 940 of the critical time "
                                   "step 0.001064 s")
    assert "Reduce the time step to at most 0.0004254 s" in captured.err


def test_demo_runs_guarded(monkeypatch) -> None:
    """The demo's run (run_until_stopped) is watched by the guard after every step."""
    from epsd3.analysis import scenes
    from epsd3.dem import guard

    checked = []
    real = guard.Guard.check
    monkeypatch.setattr(guard.Guard, "check", lambda self: checked.append(1) or real(self))
    scenes.run_until_stopped(scenes.rolling_sphere(dt=4e-4), max_time=0.004)
    assert len(checked) == 10
    scenes.run_until_stopped(scenes.rolling_sphere(dt=4e-4), max_time=0.004, guard=False)
    assert len(checked) == 10


def test_tradeoff_refuses_a_ladder_of_fewer_than_two_steps(capsys, tmp_path) -> None:
    """``--ladder 0`` silently meant the default 6."""
    deck = _deck(tmp_path, "run 90000", "run 10")
    for n in ("0", "-3", "1"):
        assert main(["tradeoff", str(deck), "--ladder", n]) == EXIT_FILE
        assert (f"argument --ladder: a ladder needs at least 2 time steps (its two ends), got "
                f"{n}") in capsys.readouterr().err


def test_warnings_are_one_line(capsys, monkeypatch) -> None:
    import warnings

    def warn(args) -> int:
        warnings.warn("a thing to know", UserWarning, stacklevel=1)
        return EXIT_ACCEPT

    monkeypatch.setattr(cli, "_check", warn)
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        assert main(["check", "in.any"]) == EXIT_ACCEPT
    assert capsys.readouterr().err == "epsd3: warning: a thing to know\n"


@pytest.mark.parametrize("argv, message", [
    (["demo", "loop", "--eta-r", "inf"], "`--eta-r` must be >= 0 and finite"),  # ran before
    (["demo", "loop", "--eta-r", "nan"], "`--eta-r` must be >= 0 and finite"),  # ran before
    (["demo", "loop", "--rmu", "1e308"], "the loop's yield rotation M_max/k_r = 1e+306 / inf "
                                         "is not a positive finite angle"),
    (["demo", "loop", "--rmu", "1e-300"], "the loop's yield rotation"),  # ZeroDivisionError
    (["demo", "loop", "--steps-per-cycle", "100000000"], "more than the 1e+07 torques"),
    (["demo", "--rmu", "1e-300"], "more than the demo's 1e+07"),  # ran for ever
    (["demo", "--dt", "1e-300"], "more than the demo's 1e+07"),  # ran for ever
    (["demo", "--v0", "1e-300"], "within 1.43e-296 steps, too few to measure a stop"),  # 4
    (["demo", "--v0", "0.001"], "use --dt 1.4e-05 or less, or a larger --v0"),
])
def test_demo_refuses_what_it_cannot_show(capsys, argv: list[str], message: str) -> None:
    assert main([*argv, "--no-plot"]) == EXIT_FILE
    captured = capsys.readouterr()
    assert message in captured.err and captured.err.count("\n") == 1
    assert "simulated" not in captured.out


def test_output_on_an_ascii_terminal_escapes_what_it_cannot_encode(tmp_path, monkeypatch) -> None:
    """A Latin-1 byte of the script echoed in a message: UnicodeEncodeError (status 4) before."""
    out = io.TextIOWrapper(io.BytesIO(), encoding="ascii")
    err = io.TextIOWrapper(io.BytesIO(), encoding="ascii")
    monkeypatch.setattr(sys, "stdout", out)
    monkeypatch.setattr(sys, "stderr", err)
    (tmp_path / "in.bad").write_bytes(b"units si\nfrobnicate caf\xe9\n")
    assert main(["run", str(tmp_path / "in.bad")]) == EXIT_REFUSE
    err.flush()
    text = err.buffer.getvalue().decode("ascii")
    assert "in.bad:2: Unknown command: frobnicate" in text and "caf\\xe9" in text


def test_a_closed_pipe_ends_quietly(capsys, monkeypatch) -> None:
    """`epsd3 run in.x | head -2`: the runner reports the write error at its line; it is
    the reader going away, not a script failure ("in.x:26: [Errno 32] Broken pipe")."""
    from epsd3.errors import ParseError

    def closed(args) -> int:
        try:
            raise BrokenPipeError(32, "Broken pipe")
        except BrokenPipeError as exc:
            raise ParseError("[Errno 32] Broken pipe", path="in.x", line=26) from exc

    monkeypatch.setattr(cli, "_check", closed)
    assert main(["check", "in.x"]) == EXIT_ACCEPT
    monkeypatch.setattr(cli, "_check", _boom(BrokenPipeError(32, "Broken pipe")))
    assert main(["check", "in.x"]) == EXIT_ACCEPT
    assert capsys.readouterr().err == ""
