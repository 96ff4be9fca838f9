"""The console command, run in-process and as ``python -m epsd3``."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from epsd3 import __version__
from epsd3.cli import main

REFERENCE = Path(__file__).parent / "data" / "reference"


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
    assert main(["run", str(tmp_path / "in.bad")]) == 2
    assert "in.bad:2:" in capsys.readouterr().err
