"""The validation report: ``validation/make_report.py`` and the committed ``docs/validation.md``.

The report itself compares epsd3 and LIGGGHTS with analytic solutions (its checks carry their
tolerances); these tests check that it runs and passes from the stored LIGGGHTS outputs (one
case by default, every case in ``--quick`` mode under ``-m slow``), that the committed report is
the script's full output, that the stored outputs belong to the decks, and the closed-form
helpers the cases rely on.
"""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from epsd3.analysis import analytic, measure
from epsd3.errors import InputError

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # the `validation` folder is not installed

from validation import bed, make_report  # noqa: E402
from validation.analytic import fit_damped, windup, zero_crossing_frequency  # noqa: E402
from validation.common import HEADER, STORE, CaseReport, Check, Frames, deck_files  # noqa: E402

REPORT = ROOT / "docs" / "validation.md"
FIGURE = re.compile(r"!\[[^\]]*\]\(([^)\s]+)\)")


def run_report(out: Path, *args: str) -> tuple[subprocess.CompletedProcess, str]:
    """The report command with the stored LIGGGHTS outputs, warnings as errors."""
    pytest.importorskip("matplotlib", reason='the report draws figures: pip install ".[plot]"')
    done = subprocess.run(
        [sys.executable, "-W", "error", str(ROOT / "validation" / "make_report.py"),
         "--no-liggghts", "--out", str(out), *args],
        cwd=ROOT, capture_output=True, text=True, timeout=900)
    page = out / "validation.md"
    return done, page.read_text(encoding="utf-8") if page.exists() else ""


def check_rows(text: str) -> list[str]:
    """The result cells of the rows of every check table (the tables under HEADER)."""
    header = HEADER.splitlines()[0]
    results, inside = [], False
    for line in text.splitlines():
        if line == header:
            inside = True
        elif inside and line.startswith("|---"):
            continue
        elif inside and line.startswith("| "):
            results.append(line.rstrip(" |").rsplit("| ", 1)[-1])
        else:
            inside = False
    return results


def test_committed_report_is_the_full_output_of_the_script() -> None:
    text = REPORT.read_text(encoding="utf-8")
    assert make_report.GENERATED in text
    headings = [line for line in text.splitlines() if line.startswith("#")]
    assert headings == make_report.headings()
    assert f"| command | `{make_report.COMMAND}` |" in text  # the whole report, no options
    assert "| mode | full |" in text
    results = check_rows(text)
    assert len(results) >= 60
    assert set(results) <= {"PASS", "—"}, "a failed or skipped check in the committed report"
    for case in make_report.CASES.values():
        assert f"| {list(make_report.CASES.values()).index(case) + 1}. {case.TITLE} |" in text
    for figure in FIGURE.findall(text):
        path = REPORT.parent / figure
        assert path.is_file(), figure
        assert path.stat().st_size < 150_000, f"{figure} is too large for the repository"


def test_one_case_in_quick_mode_passes(tmp_path: Path) -> None:
    """The cheapest case end to end: decks run by epsd3, stored LIGGGHTS outputs, report."""
    done, text = run_report(tmp_path, "--quick", "--case", "pair")
    assert done.returncode == 0, done.stderr[-3000:]
    assert [h for h in text.splitlines() if h.startswith("## ")] == [
        "## Summary", f"## 1. {make_report.CASES['pair'].TITLE}", "## How the numbers are made"]
    results = check_rows(text)
    assert results.count("PASS") >= 10
    assert set(results) <= {"PASS", "—"}
    assert (tmp_path / "validation" / "pair.png").is_file()


@pytest.mark.slow
def test_quick_report_passes_every_case(tmp_path: Path) -> None:
    done, text = run_report(tmp_path, "--quick")
    assert done.returncode == 0, done.stderr[-3000:]
    assert [line for line in text.splitlines() if line.startswith("#")] == make_report.headings()
    results = check_rows(text)
    assert "**FAIL**" not in results
    assert results.count("PASS") >= 40
    for key in make_report.CASES:
        assert (tmp_path / "validation" / f"{key}.png").is_file(), key


def test_a_check_fails_outside_its_tolerance() -> None:
    bad = Check("q", "ref", 1.0, 1.1, 1.0, 0.05)
    good = Check("q", "ref", 1.0, 1.01, 0.99, 0.05)
    assert bad.passed is False and "**FAIL**" in bad.row()
    assert good.passed is True and good.difference == pytest.approx(0.01)
    assert Check("q", "ref", 2.0, 2.5, None, 0.1, kind="abs").passed is False
    assert Check("q", "ref", None, 0.2, 0.1, 0.3, kind="max").passed is True
    assert Check("q", "ref", None, None, None, 1e-12, kind="agree", difference=1e-9).passed is False
    assert Check("q", "ref", 1.0, 1.5, 1.5, None).passed is None  # information only
    skipped = Check("q", "ref", 1.0, None, None, 0.05)
    assert skipped.passed is None and "not run" in skipped.row()
    assert "\\|M\\|" in Check("max |M|", "ref", 1.0, 1.0, 1.0, 0.1).row()  # table-safe
    case = CaseReport("k", "t", "", "f.png", "", [good, bad])
    assert not case.passed
    assert CaseReport("k", "t", "", "f.png", "", [good, skipped]).passed


def test_every_deck_has_its_stored_liggghts_outputs() -> None:
    runs = json.loads((STORE / "runs.json").read_text())
    decks = sorted(d.name for d in STORE.iterdir() if d.is_dir())
    assert decks == sorted(runs)
    total = 0
    for name in decks:
        text = (STORE / name / f"in.{name}").read_text()
        dumps, thermo, steps = deck_files(text)
        assert runs[name]["liggghts"].startswith("LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0")
        for stem in [Path(d).stem for d in dumps] + (["thermo"] if thermo else []):
            path = STORE / name / f"{stem}.csv"
            frames = Frames.read_csv(path)
            assert frames.step[-1] == steps, f"{path} does not reach the deck's last step"
            total += path.stat().st_size
    assert total < 500_000, "the stored LIGGGHTS outputs should stay small"


def test_bed_data_files_are_the_generator_output(tmp_path: Path) -> None:
    bed.write_data(tmp_path / "bed.data")
    for deck in bed.DECKS:
        assert (STORE / deck / "bed.data").read_bytes() == (tmp_path / "bed.data").read_bytes()


# --------------------------------------------------------------------- closed-form helpers
def test_windup_matches_the_undamped_closed_form() -> None:
    # J theta'' = -k theta from theta' = w0: theta = (w0/wn) sin(wn t), k theta = cap at
    # wn t = asin(cap wn / (k w0))
    k, inertia, w0, cap = 0.0086, 1.5e-6, 50.0, 1e-4
    wn = math.sqrt(k / inertia)
    w = windup(k, 0.0, inertia, w0, cap)
    t = math.asin(cap * wn / (k * w0)) / wn
    assert w.time == pytest.approx(t, rel=1e-12)
    assert w.rate == pytest.approx(w0 * math.cos(wn * t), rel=1e-12)
    assert w.impulse == pytest.approx(inertia * (w0 - w.rate), rel=1e-12)
    # driven from rest: theta = (drive/k)(1 - cos(wn t))
    drive = 3e-4
    w = windup(k, 0.0, inertia, 0.0, cap, drive)
    assert w.time == pytest.approx(math.acos(1.0 - cap / drive) / wn, rel=1e-12)
    with pytest.raises(ValueError, match="never reaches"):
        windup(k, 0.0, inertia, 1e-3, cap)


def test_damped_fit_and_zero_crossings_recover_a_damped_cosine() -> None:
    t = np.linspace(0.0, 0.4, 800)
    y = 0.02 * np.exp(-3.7 * t) * np.cos(76.1 * t + 0.4)
    fit = fit_damped(t, y, omega_d=75.0, sigma=3.0)
    assert fit.omega_d == pytest.approx(76.1, rel=1e-9)
    assert fit.sigma == pytest.approx(3.7, rel=1e-9)
    assert fit.log_decrement == pytest.approx(2 * math.pi * 3.7 / 76.1, rel=1e-9)
    w, n = zero_crossing_frequency(t, y)
    assert n >= 9
    assert w == pytest.approx(76.1, rel=1e-4)  # linear interpolation between samples


def test_incline_acceleration_limits() -> None:
    theta, rmu, radius, g = math.atan(0.2), 0.1, 0.01, 9.81
    assert analytic.incline_acceleration(theta, rmu, radius) == pytest.approx(
        g * (math.sin(theta) - rmu * math.cos(theta)) / 1.4, rel=1e-12)
    assert analytic.incline_acceleration(0.0, rmu, radius, 2.7e-5) == pytest.approx(
        -analytic.rolling_deceleration(rmu, radius, 2.7e-5), rel=1e-12)
    # discs: 1 + c_I = 1.5
    assert analytic.incline_acceleration(theta, 0.0, radius, dimension=2) == pytest.approx(
        g * math.sin(theta) / 1.5, rel=1e-12)


def test_bed_statistics_of_a_small_arrangement() -> None:
    r = np.array([0.002, 0.002, 0.003])
    x = np.array([[0.0, 0.0039, 0.02], [0.0, 0.0, 0.0], [0.002, 0.002, 0.003]])
    s = measure.bed_statistics(x, r, area=1e-3, top=2)
    assert s.coordination == pytest.approx(2.0 / 3.0)  # one touching pair among three
    assert s.height == pytest.approx((0.006 + 0.004) / 2)
    assert s.solid_fraction == pytest.approx(4.0 / 3.0 * np.pi * (r**3).sum() / (1e-3 * 0.005))
    x[0, 1] = 0.004  # exactly touching is not a contact (LIGGGHTS: r < R_i + R_j)
    assert measure.bed_statistics(x, r, area=1e-3, top=1).coordination == 0.0
    with pytest.raises(InputError, match="`area`"):
        measure.bed_statistics(x, r, area=0.0, top=1)
    with pytest.raises(InputError, match="`top`"):
        measure.bed_statistics(x, r, area=1e-3)  # 25 of 3 spheres
    with pytest.raises(InputError, match="shape"):
        measure.bed_statistics(x[:, :2], r, area=1e-3, top=1)
