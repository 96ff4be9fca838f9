"""The console command, run in-process and as ``python -m epsd3``."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from epsd3 import __version__
from epsd3.cli import main

REFERENCE = Path(__file__).parent / "data" / "reference"


def test_demo_prints_the_loop_table_against_the_exact_area(capsys, tmp_path: Path) -> None:
    assert main(["demo", "--steps-per-cycle", "400", "--no-plot"]) == 0
    out = capsys.readouterr().out
    assert "theta_y = M_max/k_r = 0.0444444 rad" in out
    rows = [line.split() for line in out.splitlines() if line.strip().startswith(("1.50", "5.00"))]
    ratios = [float(r[-1]) for r in rows]
    assert len(ratios) == 2 and all(1.0 < q < 1.03 for q in ratios)


def test_demo_writes_a_plot(capsys, tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    png = tmp_path / "loop.png"
    assert main(["demo", "--steps-per-cycle", "100", "--plot", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_demo_refuses_zero_rolling_friction(capsys) -> None:
    assert main(["demo", "--rmu", "0"]) == 2
    assert "`--rmu` and `--k-fac` must be positive" in capsys.readouterr().err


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
