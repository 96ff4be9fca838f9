"""``epsd3 run DECK -var NAME VALUE`` and ``epsd3 run DECK --sweep POINTS.csv``.

The deck is the rolling sphere of ``tests/data/sweep/in.roll_sweep`` cut to a few hundred
steps at dt = 1e-4 s; it writes no file, so it runs from the test data folder.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from epsd3.analysis.sweep import SweepTable
from epsd3.cli import EXIT_ACCEPT, EXIT_FILE, EXIT_REFUSE, main

DECK = str(Path(__file__).parent / "data" / "sweep" / "in.roll_sweep")
#: LIGGGHTS' thermo sections of the deck under -var command lines (tests/make_sweep_data.py).
STORED = json.loads((Path(DECK).parent / "liggghts_var.json").read_text())


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    status = main(["run", DECK, "--no-progress", *argv])
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    return status, out, err


def _last_thermo(out: str) -> list[str]:
    return [line.split() for line in out.splitlines() if line.strip().startswith("100 ")][-1]


def test_var_sets_index_variables(capsys: pytest.CaptureFixture[str]) -> None:
    status, default, _ = _run(capsys, "-var", "steps", "100")
    assert status == EXIT_ACCEPT
    status, same, _ = _run(capsys, "-var", "steps", "100", "-var", "rmu", "0.3")
    assert _last_thermo(same) == _last_thermo(default)  # the deck's own default is 0.3
    status, other, _ = _run(capsys, "-v", "steps", "100", "-var", "rmu", "0.5")
    assert status == EXIT_ACCEPT and _last_thermo(other) != _last_thermo(default)


@pytest.mark.parametrize("case", STORED, ids=lambda c: " ".join(c["args"]) or "defaults")
def test_var_is_liggghts_var(capsys: pytest.CaptureFixture[str], case: dict) -> None:
    from make_sweep_data import thermo_section

    status, out, _ = _run(capsys, *case["args"])
    assert status == EXIT_ACCEPT
    assert thermo_section(out) == case["thermo"]  # LIGGGHTS' rows, character for character


@pytest.mark.liggghts
@pytest.mark.skipif(shutil.which("liggghts") is None, reason="liggghts is not on PATH")
def test_stored_liggghts_var_output_is_current() -> None:
    from make_sweep_data import liggghts

    for case in STORED:
        assert liggghts(case["args"]) == case["thermo"]


def test_sweep_table_and_a_failed_row(capsys: pytest.CaptureFixture[str],
                                      tmp_path: Path) -> None:
    points = tmp_path / "points.csv"
    points.write_text("rmu,steps\n0.2,100\n0.4,-5\n0.4,100\n")
    status, out, err = _run(capsys, "--sweep", str(points), "--observe", "final_position")
    assert status == EXIT_REFUSE
    assert err.count("epsd3: error:") == 1
    assert f"{points}:3 (rmu=0.4 steps=-5): " in err and "in.roll_sweep" in err
    lines = out.splitlines()
    assert lines[0] == ("rmu,steps,thermo:step,thermo:atoms,thermo:ke,thermo:c_rke,"
                        "final_position,error")
    assert len(lines) == 4 and lines[1].startswith("0.2,100,100.0,1.0,")
    single = _run(capsys, "-var", "rmu", "0.2", "-var", "steps", "100")[1]
    # the table holds the value the deck prints with thermo_modify format float %.12g
    assert f"{float(lines[1].split(',')[4]):.12g}" == _last_thermo(single)[2]


def test_sweep_out_file_resumes_and_jobs_agree(capsys: pytest.CaptureFixture[str],
                                               tmp_path: Path) -> None:
    points = tmp_path / "points.csv"
    points.write_text("rmu\n0.2\n0.3\n0.5\n")
    out = tmp_path / "table.csv"
    status, text, _ = _run(capsys, "--sweep", str(points), "--out", str(out),
                           "-var", "steps", "50")
    assert status == EXIT_ACCEPT and "3 of 3 runs; table written to" in text
    whole = out.read_text()
    out.write_text("\n".join(whole.splitlines()[:2]) + "\n")  # interrupted after one row
    assert _run(capsys, "--sweep", str(points), "--out", str(out), "-var", "steps", "50")[0] \
        == EXIT_ACCEPT
    rows = sorted(out.read_text().splitlines()[1:])
    assert rows == sorted(whole.splitlines()[1:])
    pooled = tmp_path / "pooled.csv"
    _run(capsys, "--sweep", str(points), "--out", str(pooled), "--jobs", "2",
         "-var", "steps", "50")
    first = SweepTable.read_csv(out, ["rmu"])
    second = SweepTable.read_csv(pooled, ["rmu"])
    order = lambda t: t.as_array()[t["rmu"].argsort()]  # noqa: E731 (rows as they finished)
    assert order(first).tobytes() == order(second).tobytes()


@pytest.mark.parametrize(("argv", "message"), [
    (["-var", "rmu"], "give the variable's name and at least one value"),
    (["-var", "rmu", "1", "-var", "rmu", "2"], "given twice"),
    (["--out", "t.csv"], "applies to `epsd3 run --sweep`"),
    (["--jobs", "2"], "applies to `epsd3 run --sweep`"),
    (["--record-every", "10"], "applies to `epsd3 run --sweep`"),
    (["--observe", "final_position"], "applies to `epsd3 run --sweep`"),
    (["--sweep", "/no/such/points.csv"], "points.csv"),
])
def test_usage_errors(capsys: pytest.CaptureFixture[str], argv: list[str],
                      message: str) -> None:
    status, _, err = _run(capsys, *argv)
    assert status == EXIT_FILE and message in err


def test_points_file_errors(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    points = tmp_path / "p.csv"
    for text, message in [("rmu\n", "no points"), ("rmu,steps\n0.1\n", "p.csv:2: 1 values"),
                          ("rmu\n0.1\n", "-var rmu is also a column")]:
        points.write_text(text)
        extra = ["-var", "rmu", "0.2"] if "also" in message else []
        status, _, err = _run(capsys, "--sweep", str(points), *extra)
        assert status == EXIT_FILE and message in err, err
    status, _, err = _run(capsys, "--jobs", "0")
    assert status == EXIT_FILE and ">= 1" in err
