"""The progress bar of long runs: on a terminal only, at most every 0.2 s."""

from __future__ import annotations

import io
import itertools
import re
import sys

import pytest

from epsd3 import progress
from epsd3.cli import main
from epsd3.testing.reference_case import CASES as REFERENCE
from scene_bed import bed


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_bar_draws_on_a_terminal_and_ends_the_line(monkeypatch: pytest.MonkeyPatch) -> None:
    clock = iter([0.0, 0.5, 1.0, 1.5])
    monkeypatch.setattr(progress.time, "perf_counter", lambda: next(clock))
    term = _Terminal()
    monkeypatch.setattr(sys, "stderr", term)
    bar = progress.ProgressBar(True, 0, 100)
    bar.update(50)
    bar.update(100, final=True)
    text = term.getvalue()
    assert "50.0% step 50/100" in text and "100.0% step 100/100" in text
    assert text.endswith("\n")


def test_no_bar_when_stderr_is_not_a_terminal(capsys: pytest.CaptureFixture) -> None:
    bed().run(20, progress=True)
    assert capsys.readouterr().err == ""


def _screen(text: str) -> list[str]:
    """The lines a terminal shows for ``text``: ``\\r`` returns to the line's start, later
    characters overwrite earlier ones."""
    lines: list[str] = []
    row: list[str] = []
    col = 0
    for ch in text:
        if ch == "\n":
            lines.append("".join(row).rstrip())
            row, col = [], 0
        elif ch == "\r":
            col = 0
        else:
            row[col:col + 1] = [ch]
            col += 1
    return [*lines, "".join(row).rstrip()]


_BAR = re.compile(r"\[[# ]{30}\] +[\d.]+% step \d+/\d+ ETA +[\d.]+ s")


def test_bar_is_erased_before_thermo_rows_on_the_same_terminal(monkeypatch, tmp_path) -> None:
    """``epsd3 run`` with standard output and error on one terminal: every line shows a bar
    alone or other text alone (thermo rows used to continue the bar's line)."""
    monkeypatch.setattr(progress.time, "perf_counter", itertools.count(0.0, 1.0).__next__)
    term = _Terminal()
    monkeypatch.setattr(sys, "stderr", term)
    monkeypatch.setattr(sys, "stdout", term)
    text = (REFERENCE / "roll_plane_base" / "in.roll_plane_base").read_text()
    script = tmp_path / "in.short"
    script.write_text(text.replace("run 90000", "run 3000").replace("dump_modify", "#"))
    assert main(["run", str(script)]) == 0
    lines = _screen(term.getvalue())
    bars = [line for line in lines if _BAR.fullmatch(line)]
    assert bars and bars[-1].startswith(f"[{'#' * 30}] 100.0% step 3000/3000")
    assert not [line for line in lines if "% step" in line and not _BAR.fullmatch(line)]
    thermo = re.compile(r" *\d+ +1 +[\d.e-]+ +[\d.e-]+")  # step atoms ke c_rke
    rows = [line.split()[0] for line in lines if thermo.fullmatch(line)]
    assert rows == ["0", "1000", "2000", "3000"]  # the thermo rows, each on its own line


def test_clearing_stream_erases_only_for_a_terminal(monkeypatch) -> None:
    monkeypatch.setattr(progress.time, "perf_counter", itertools.count(0.0, 1.0).__next__)
    term = _Terminal()
    monkeypatch.setattr(sys, "stderr", term)
    bar = progress.ProgressBar(True, 0, 10)
    bar.update(5)
    progress.ClearingStream(io.StringIO()).write("to a file\n")  # not this terminal
    assert term.getvalue().endswith("ETA    1.0 s")
    progress.ClearingStream(term).write("row\n")
    assert _screen(term.getvalue()) == ["row", ""]
    bar.update(10, final=True)  # drawn again after the erase, and ended
    assert _screen(term.getvalue())[-2].startswith(f"[{'#' * 30}] 100.0% step 10/10")
