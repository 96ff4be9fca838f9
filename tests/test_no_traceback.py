"""No input ends in a traceback (issue 16, item 3): random command lines and files.

:func:`epsd3.cli.main` is called in-process with command lines drawn from the subcommands
and their options (numbers, words, out-of-range and non-finite values) and with small files
of random bytes, mutated reference decks or missing paths. Every call must return one of the
documented exit statuses without writing a traceback, and never 4 (an internal error, a bug).
The decks' runs are cut to a few steps, so an example costs well under a second.
"""

from __future__ import annotations

import math
import re
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from epsd3.analysis.hysteresis import hysteresis_loop
from epsd3.analysis.scenes import rolling_sphere
from epsd3.cli import EXIT_FILE, EXIT_INTERNAL, EXIT_INTERRUPTED, EXIT_STATUSES, main
from epsd3.errors import InputError
from epsd3.testing.reference_case import reference

DECK = reference("roll_plane_base").deck.replace("run 90000", "run 5")
LINES = DECK.splitlines()

#: Option values: valid, out of range, non-finite, not numbers.
NUMBERS = ["0", "-1", "1e-5", "1e-3", "1", "2.25", "1e308", "nan", "inf", "-inf", "x", ""]
OPTIONS = {
    "demo": ["--rmu", "--eta-r", "--k-fac", "--v0", "--mu", "--dt", "--steps-per-cycle"],
    "run": ["--precision", "--jobs", "--record-every", "--observe"],
    "tradeoff": ["--dt", "--ladder", "--dt-min", "--k-fac", "--rolling", "--observe", "--atom",
                 "--precision"],
    "check": [],
}
WORDS = ["roll", "loop", "on", "off", "on,off", "float32", "float64,float32", "stop",
         "thermo:ke", "vx", "1e-5,1e-4", "--no-progress", "--debug", "--no-plot", "-h"]


def _file(kind: str, data: bytes, cut: list[int], tmp: Path) -> str:
    """A path to a small file (or to nothing) of the given kind."""
    path = tmp / "in.case"
    if kind == "missing":
        return str(tmp / "no" / "such" / "in.file")
    if kind == "folder":
        return str(tmp)
    if kind == "bytes":
        path.write_bytes(data)
    else:  # the reference deck with some lines dropped and bytes put into one line
        lines = [line for k, line in enumerate(LINES) if k not in cut]
        k = cut[0] % len(lines) if cut else 0
        lines[k] = lines[k] + data.decode("latin-1")
        path.write_bytes("\n".join(lines).encode("latin-1", "replace") + b"\n")
    return str(path)


@st.composite
def command_lines(draw: st.DrawFn, tmp: Path) -> list[str]:
    sub = draw(st.sampled_from(sorted(OPTIONS)))
    argv = [sub]
    if sub == "demo":
        argv += draw(st.lists(st.sampled_from(["roll", "loop"]), max_size=1))
        argv.append("--no-plot")
    else:
        kind = draw(st.sampled_from(["deck", "deck", "bytes", "missing", "folder"]))
        data = draw(st.binary(max_size=40))
        cut = draw(st.lists(st.integers(0, len(LINES) - 1), max_size=4))
        argv.append(_file(kind, data, cut, tmp))
        if sub in ("run", "tradeoff"):
            argv.append("--no-progress")
    for _ in range(draw(st.integers(0, 3))):
        option = draw(st.sampled_from(OPTIONS[sub] or ["--debug"]))
        value = draw(st.sampled_from(NUMBERS + WORDS))
        argv += [option, value] if option != "--debug" else [option]
    if sub == "demo" and "--dt" not in argv and "loop" not in argv:
        argv += ["--dt", "1e-3"]  # the demo's default run takes seconds, this one a tenth
    if sub == "demo" and "loop" in argv and "--steps-per-cycle" not in argv:
        argv += ["--steps-per-cycle", "20"]
    return argv


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=st.data())
def test_random_command_lines_end_in_a_documented_status(data: st.DataObject, tmp_path: Path,
                                                          capsys: pytest.CaptureFixture,
                                                          monkeypatch: pytest.MonkeyPatch
                                                          ) -> None:
    monkeypatch.chdir(tmp_path)  # run and demo write their files here
    argv = data.draw(command_lines(tmp_path), label="argv")
    status = main(argv)
    err = capsys.readouterr().err
    assert isinstance(status, int) and status in EXIT_STATUSES
    assert "Traceback" not in err
    assert status != EXIT_INTERNAL, err


def test_dev_zero_is_refused_as_too_large() -> None:
    """An endless file: a named error within the reader's size limit, in a child process with
    at most 2 GB of address space (an unlimited read would fill the memory)."""
    if not Path("/dev/zero").exists():
        pytest.skip("no /dev/zero on this system")
    code = textwrap.dedent(f"""
        import resource, sys
        resource.setrlimit(resource.RLIMIT_AS, ({2 << 30}, {2 << 30}))
        from epsd3.cli import main
        sys.exit(main(["check", "/dev/zero"]))
    """)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60)
    assert "Traceback" not in done.stderr
    assert done.returncode == EXIT_FILE, done.stderr
    assert "/dev/zero" in done.stderr and done.stderr.count("\n") == 1


@pytest.mark.parametrize("kwargs, message", [
    ({"eta_r": math.nan}, "`eta_r` must be >= 0"),  # NaN torques before
    ({"eta_r": -1.0}, "`eta_r` must be >= 0"),
    ({"rmu": math.inf}, "`rmu` must be positive and finite"),
    ({"k_fac": 0.0}, "`k_fac` must be positive and finite"),
    ({"period": -1.0}, "`period` must be positive and finite"),
    ({"steps_per_cycle": 10.5}, "must be integers"),  # TypeError before
    ({"steps_per_cycle": 10**8}, "more than the 1e+07 torques a loop records"),  # 12 GB
])
def test_hysteresis_loop_validates_its_arguments(kwargs: dict, message: str) -> None:
    with pytest.raises(InputError, match=re.escape(message)):
        hysteresis_loop([0.1], **kwargs)


@pytest.mark.skipif(sys.platform == "win32", reason="SIGINT to a child is POSIX")
def test_ctrl_c_ends_a_run_with_one_line_and_status_130(tmp_path: Path) -> None:
    """It printed a whole KeyboardInterrupt traceback. The signal is sent once the run has
    printed its thermo row of step 1000 (of 90000), so it arrives mid-run."""
    script = tmp_path / "in.long"
    script.write_text(DECK.replace("run 5", "run 90000"))
    child = subprocess.Popen([sys.executable, "-u", "-m", "epsd3", "run", str(script),
                              "--no-progress"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True)
    assert child.stdout is not None
    for line in child.stdout:
        if line.split()[:1] == ["1000"]:
            break
    child.send_signal(signal.SIGINT)
    _, err = child.communicate(timeout=120)
    assert (child.returncode, err) == (EXIT_INTERRUPTED, "epsd3: interrupted\n")


@pytest.mark.parametrize("kwargs", [
    {"youngs_modulus": 0.0},  # ZeroDivisionError before
    {"youngs_modulus": -1.0},  # TypeError (a complex overlap) before
    {"poisson_ratio": 1e300},  # ZeroDivisionError before
    {"normal": "hooke", "characteristic_velocity": 0.0},  # NaN positions before
])
def test_rolling_sphere_refuses_a_material_without_a_static_overlap(kwargs: dict) -> None:
    with pytest.raises(InputError, match=r"^`registry`: the (effective Young's modulus Y\*|"
                                         r"Hooke stiffness kn)"):
        rolling_sphere(**kwargs)
