"""``benchmarks/count_instructions.py``: what each counted process runs, its refusals, and
(when valgrind is there, in the slow suite) a count, without asserting any speed."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
import count_instructions  # noqa: E402  (the benchmarks are not a package)

SCALING = ROOT / "benchmarks" / "scaling"


def test_a_counted_process_steps_the_deck_in_a_scratch_copy(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """The deck's runs become ``run 1`` and the steps are then taken one by one; the
    deck's folder is left as it was."""
    before = sorted(p.name for p in SCALING.iterdir())
    stepped = []
    import epsd3.dem.simulation as simulation

    original = simulation.Simulation.step

    def step(self: simulation.Simulation) -> None:
        stepped.append(self.step_count)
        original(self)

    monkeypatch.setattr(simulation.Simulation, "step", step)
    count_instructions.step_deck(SCALING, "in.scale_1", 3)
    assert stepped == [0, 1, 2, 3]  # the run 1 of the setup, then the three
    assert sorted(p.name for p in SCALING.iterdir()) == before


@pytest.mark.parametrize(("argv", "message"), [
    (["benchmarks/scaling", "in.scale_1", "--steps", "60,20"], "0 <= S1 < S2"),
    (["benchmarks/scaling", "in.scale_1", "--steps", "ten"], "two integers"),
    (["benchmarks/scaling", "in.nothing"], "no deck 'in.nothing'"),
])
def test_bad_arguments_are_usage_errors(argv: list[str], message: str,
                                        capsys: pytest.CaptureFixture[str],
                                        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)
    monkeypatch.setattr(shutil, "which", lambda name: "/usr/bin/" + name)
    with pytest.raises(SystemExit) as stop:
        count_instructions.main(argv)
    assert stop.value.code == 2
    assert message in capsys.readouterr().err


def test_without_valgrind_it_says_how_to_get_it(capsys: pytest.CaptureFixture[str],
                                                monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(shutil, "which", lambda name: None)
    with pytest.raises(SystemExit):
        count_instructions.main([str(SCALING), "in.scale_1"])
    assert "apt-get install valgrind" in capsys.readouterr().err


@pytest.mark.slow  # two processes under callgrind: about a minute
@pytest.mark.skipif(shutil.which("valgrind") is None, reason="valgrind is not on PATH")
def test_a_count(capsys: pytest.CaptureFixture[str]) -> None:
    assert count_instructions.main([str(SCALING), "in.scale_1", "--steps", "1,3", "--calls"]) == 0
    out = capsys.readouterr().out
    assert "instructions per step" in out
    # a step of the rolling sphere makes some hundred ufunc calls (155 with NumPy 2.4)
    row = next(line for line in out.splitlines() if line.startswith("| `ufunc_generic_fastcall`"))
    assert 50 < float(row.split("|")[2]) < 1000


#: A callgrind profile as ``--compress-strings=no --compress-pos=no`` writes it: the ufunc
#: entry point called from two functions, 2 + 3 times, and a slicing call once.
PROFILE = """\
events: Ir
fn=main
0 10
cfn=ufunc_generic_fastcall
calls=2 0
0 900
cfn=array_subscript
calls=1 0
0 50
fn=other
0 7
cfn=ufunc_generic_fastcall
calls=3 0
0 1200
"""


def test_callee_totals_sum_every_caller_s_calls_and_their_inclusive_cost() -> None:
    totals = count_instructions.callee_totals(PROFILE.splitlines(keepends=True))
    assert totals == {"ufunc_generic_fastcall": (5, 2100), "array_subscript": (1, 50)}


def test_a_calls_line_without_its_cost_line_is_an_error() -> None:
    with pytest.raises(ValueError, match="without its callee or cost"):
        count_instructions.callee_totals(["cfn=f\n", "calls=2 0\n", "\n"])


def test_calls_per_step_is_the_difference_of_two_processes_over_their_steps() -> None:
    first = {"ufunc_generic_fastcall": (100, 400_000)}
    second = {"ufunc_generic_fastcall": (500, 2_400_000), "PyArray_TakeFrom": (40, 80_000)}
    per_step = count_instructions.calls_per_step(first, second, 200)
    assert per_step["ufunc_generic_fastcall"] == (2.0, 10_000.0)
    assert per_step["PyArray_TakeFrom"] == (0.2, 400.0)  # absent from the first process
    assert per_step["array_subscript"] == (0.0, 0.0)
    assert set(per_step) == set(count_instructions.ENTRY_POINTS)
