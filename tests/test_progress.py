"""The progress bar of long runs: on a terminal only, at most every 0.2 s."""

from __future__ import annotations

import io
import sys

import pytest

from epsd3 import progress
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
