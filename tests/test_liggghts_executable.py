"""Running the real LIGGGHTS from epsd3 (:mod:`epsd3.liggghts.executable`, ``epsd3 liggghts``).

Most tests drive a stand-in executable (a Python script that echoes its input as LIGGGHTS'
``-echo both`` does and stops with LIGGGHTS' error formats), so that finding the executable,
the MPI words, streaming, variables, time-outs and the error's script line are tested
everywhere. The live tests (``-m liggghts``) run the real binary: a broken deck, a pair run
serially and under ``mpirun -np 2``, and ``epsd3.liggghts.run`` of a rolling sphere against
``Simulation.run``.
"""

from __future__ import annotations

import io
import os
import shutil
import stat
import sys
from pathlib import Path

import numpy as np
import pytest

import epsd3.liggghts
from epsd3.analysis.scenes import material, rolling_sphere
from epsd3.cli import main
from epsd3.dem.model import ContactModel
from epsd3.dem.particles import Particles
from epsd3.dem.simulation import Simulation, Trajectory
from epsd3.errors import InputError, LiggghtsError, ScriptFileError
from epsd3.liggghts import executable
from epsd3.liggghts.dump_read import dump_trajectory
from epsd3.liggghts.executable import (
    _executing_line,
    _logical_lines,
    find_liggghts,
    find_mpirun,
    mpi_prefix,
    run_script,
)
from epsd3.testing.reference_case import CASES

LIGGGHTS = shutil.which("liggghts")
MPIRUN = shutil.which("mpirun")
FIELDS = ("x", "v", "omega", "force", "torque")

#: The stand-in: echoes each input line (``&`` lines joined), then acts on a few words.
FAKE = '''#!{python}
import sys, time
argv = sys.argv[1:]
script = argv[argv.index("-in") + 1]
assert argv[argv.index("-echo") + 1] == "both"
var = {{}}
for k, word in enumerate(argv):
    if word == "-var":
        var[argv[k + 1]] = argv[k + 2]
print("LIGGGHTS (fake)", flush=True)
lines, pending = [], ""
for line in open(script).read().split("\\n"):
    line = line.rstrip()
    if line.endswith("&"):
        pending += line[:-1]
        continue
    lines.append(pending + line)
    pending = ""
for line in lines:
    print(line, flush=True)
    words = line.split()
    if words[:1] == ["fail"]:
        print("ERROR: " + " ".join(words[1:]) + " (./src/fake.cpp:12)", flush=True)
        sys.exit(1)
    if words[:1] == ["failone"]:
        print("ERROR on proc " + words[1] + ": " + " ".join(words[2:]) + " (fake.cpp:7)")
        sys.exit(1)
    if words[:1] == ["crash"]:
        sys.exit(139)
    if words[:1] == ["sleep"]:
        time.sleep(float(words[1]))
    if words[:1] == ["show"]:
        print("value " + var[words[1]], flush=True)
'''


def executable_file(path: Path, text: str) -> Path:
    path.write_text(text)
    path.chmod(path.stat().st_mode | stat.S_IXUSR)
    return path


@pytest.fixture
def fake(tmp_path: Path) -> Path:
    return executable_file(tmp_path / "fake-liggghts", FAKE.format(python=sys.executable))


def deck(folder: Path, text: str, name: str = "in.x") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / name).write_text(text)
    return folder / name


# ----------------------------------------------------------------------------- executables
def test_liggghts_is_the_one_given_then_the_variable_then_path(fake: Path, tmp_path: Path,
                                                                monkeypatch) -> None:
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    monkeypatch.delenv(executable.ENV_VARIABLE, raising=False)
    with pytest.raises(InputError, match=r"apt-get install liggghts.*--liggghts PATH"):
        find_liggghts()
    assert find_liggghts(fake) == fake
    monkeypatch.setenv(executable.ENV_VARIABLE, str(fake))
    assert find_liggghts() == fake
    monkeypatch.setenv(executable.ENV_VARIABLE, str(tmp_path / "nope"))
    with pytest.raises(InputError, match=r"\$EPSD3_LIGGGHTS .*nope' is not an executable"):
        find_liggghts()
    (tmp_path / "plain").write_text("")
    with pytest.raises(InputError, match=r"`executable` .*plain' is not an executable"):
        find_liggghts(tmp_path / "plain")
    monkeypatch.setenv("PATH", str(tmp_path))
    assert find_liggghts("fake-liggghts") == fake  # a bare name: looked up on PATH
    with pytest.raises(InputError, match=r"mpirun is not on PATH.*openmpi-bin.*--mpirun PATH"):
        find_mpirun()


@pytest.mark.parametrize(("version", "root", "cores", "words"), [
    ("mpirun (Open MPI) 4.1.4", True, 2, ["--allow-run-as-root", "-np", "2"]),
    ("mpirun (Open MPI) 4.1.4", False, 2, ["-np", "2"]),
    ("mpirun (Open MPI) 4.1.4", True, 1, ["--allow-run-as-root", "--oversubscribe", "-np", "2"]),
    ("HYDRA build details: (MPICH)", True, 1, ["-np", "2"]),
])
def test_open_mpi_gets_its_root_and_oversubscribe_words(tmp_path: Path, monkeypatch, version,
                                                        root, cores, words) -> None:
    mpirun = executable_file(tmp_path / f"mpirun-{root}-{cores}-{len(version)}",
                             f"#!/bin/sh\necho '{version}'\n")
    monkeypatch.setattr(os, "geteuid", lambda: 0 if root else 1000)
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: set(range(cores)))
    assert mpi_prefix(find_mpirun(mpirun), 2) == [str(mpirun), *words]


# ----------------------------------------------------------------------------- the script line
def test_input_lines_are_read_as_liggghts_reads_them() -> None:
    text = "units si  \nfix a all &\n  gravity 9.81 &\nvector 0 0 -1\n\n# c\nrun 1"
    assert _logical_lines(text) == [(1, "units si"), (2, "fix a all   gravity 9.81 vector 0 0 "
                                                       "-1"), (5, ""), (6, "# c"), (7, "run 1")]


def test_the_executing_line_is_the_last_echo_in_script_order() -> None:
    script = "label loop\nrun 10\nnext i\njump SELF loop\nprint done\nrun 10\n"
    # twice through the loop, out of it, then the last `run 10` (line 6) was executing
    out = ["label loop\n", "run 10\n", "Loop time ...\n", "next i\n", "jump SELF loop\n",
           "run 10\n", "next i\n", "jump SELF loop\n", "print done\n", "done\n", "run 10\n"]
    assert _executing_line(out, script) == (6, "run 10")
    assert _executing_line(out[:6], script) == (2, "run 10")  # jumped back after the label
    assert _executing_line(out[:9], script) == (5, "print done")
    assert _executing_line(["run 10\n"] * 2, "run 10\n# c\n\nrun 10\n") == (4, "run 10")
    assert _executing_line(["nothing echoed\n"], script) is None
    assert _executing_line(["echo none\n"], "echo none\nrun 5\n") is None  # echo switched off


# ----------------------------------------------------------------------------- running
def test_a_run_streams_its_output_and_names_its_dumps(fake: Path, tmp_path: Path) -> None:
    script = deck(tmp_path / "case", "units si\ntimestep 1e-05\nshow rmu\n"
                                     "dump d all custom 10 out/dump.* id x\ndump l all local 5 "
                                     "pairs.txt c_p[1]\n")
    seen: list[str] = []
    done = run_script(script, executable=fake, log=seen.append, variables={"rmu": "0.3"})
    assert seen[0] == "LIGGGHTS (fake)\n" and "value 0.3\n" in seen
    assert done.log_text == "".join(seen) and done.returncode == 0
    assert done.folder == script.parent.absolute() and done.timestep == 1e-05
    assert done.dumps == {"d": done.folder / "out" / "dump.*", "l": done.folder / "pairs.txt"}
    assert done.styles == {"d": "custom", "l": "local"}
    assert done.command[1:] == ("-in", "in.x", "-echo", "both", "-var", "rmu", "0.3")
    stream = io.StringIO()
    run_script(script, executable=fake, log=stream, variables={"rmu": ["1", "2"]})
    assert "value 1\n" in stream.getvalue()


@pytest.mark.parametrize(("text", "line", "message", "proc", "source"), [
    ("units si\nfix a all &\n  nve\nfail Invalid fix style: \"nve/x\"\nrun 1\n", 4,
     "Invalid fix style: \"nve/x\"", None, "fake.cpp:12"),
    ("units si\nfailone 1 Lost atoms: original 2 current 1\n", 2,
     "Lost atoms: original 2 current 1", 1, "fake.cpp:7"),
])
def test_liggghts_errors_carry_the_message_and_the_script_line(fake: Path, tmp_path: Path,
                                                               text, line, message, proc,
                                                               source) -> None:
    script = deck(tmp_path, text)
    with pytest.raises(LiggghtsError) as err:
        run_script(script, executable=fake)
    e = err.value
    assert (e.message, e.line, e.proc, e.source, e.returncode) == (message, line, proc, source, 1)
    assert e.script == str(script) and e.text == text.split("\n")[line - 1]
    assert str(e).startswith(f"{script}:{line}: LIGGGHTS stopped") and message in str(e)
    assert e.log_tail.rstrip().endswith(f"({'./src/' if proc is None else ''}{source})")


def test_a_crash_and_a_time_out_are_errors_too(fake: Path, tmp_path: Path) -> None:
    with pytest.raises(LiggghtsError, match=r"in.x:2: LIGGGHTS stopped: exited with status 139 "
                                            r"without an ERROR message \(its last output: "
                                            r"crash\)"):
        run_script(deck(tmp_path / "a", "units si\ncrash\n"), executable=fake)
    with pytest.raises(LiggghtsError, match=r"in\.x:2: .*did not finish within 0\.5 s") as err:
        run_script(deck(tmp_path / "b", "units si\nsleep 60\nrun 1\n"), executable=fake,
                   timeout=0.5)
    assert err.value.returncode != 0


def test_bad_arguments_are_refused(fake: Path, tmp_path: Path) -> None:
    with pytest.raises(ScriptFileError, match="Cannot open input script"):
        run_script(tmp_path / "missing", executable=fake)
    script = deck(tmp_path, "units si\n")
    for bad in (0, 1.5, True):
        with pytest.raises(InputError, match="`np`"):
            run_script(script, executable=fake, np=bad)
    with pytest.raises(InputError, match="`timeout`"):
        run_script(script, executable=fake, timeout=0)
    with pytest.raises(InputError, match="`variables`"):
        run_script(script, executable=fake, variables={"a": []})


def test_the_command_line(fake: Path, tmp_path: Path, capsys) -> None:
    bad = deck(tmp_path, "units si\nfail Unknown command: runx 5\n", "in.bad")
    assert main(["liggghts", str(bad), "--liggghts", str(fake)]) == 1
    out, err = capsys.readouterr()
    assert "fail Unknown command" in out  # streamed
    assert err == (f"epsd3: error: {bad}:2: LIGGGHTS stopped: Unknown command: runx 5\n"
                   f"    fail Unknown command: runx 5\n")
    assert main(["liggghts", str(tmp_path / "none"), "--liggghts", str(fake)]) == 2
    good = deck(tmp_path, "show a\ndump d all custom 1 d.txt id\n", "in.good")
    assert main(["liggghts", str(good), "--liggghts", str(fake), "-var", "a", "7"]) == 0
    assert "value 7" in capsys.readouterr().out
    assert main(["liggghts", str(good), "--liggghts", str(fake), "-var", "a", "7", "--npz",
                 str(tmp_path / "t.npz"), "--dump", "e"]) == 2
    assert "one of d" in capsys.readouterr().err
    assert main(["liggghts", str(good), "--liggghts", str(fake), "--dump", "d"]) == 2


# ----------------------------------------------------------------------------- live
REFERENCE = CASES


@pytest.mark.parametrize(("edit", "line", "message", "np_"), [
    (("rollingStiffness scalar", "coeffRollingStiffness scalar"), 35,  # at `run`
     "Could not locate a fix/property storing value(s) for rollingStiffness as requested by "
     "rolling_model epsd3.", 1),
    (("fix integr all nve/sphere", "fix integr all nve/spherex"), 27,
     'Invalid fix style: "nve/spherex"', 1),
    (("fix integr all nve/sphere", "fix integr all nve/spherex"), 27,
     'Invalid fix style: "nve/spherex"', 2),
])
@pytest.mark.liggghts
@pytest.mark.skipif(LIGGGHTS is None, reason="liggghts is not on PATH")
def test_live_a_broken_deck_raises_liggghts_message_and_line(tmp_path: Path, edit, line,
                                                             message, np_) -> None:
    if np_ > 1 and MPIRUN is None:
        pytest.skip("mpirun is not on PATH (apt-get install openmpi-bin)")
    text = (REFERENCE / "roll_plane_base" / "in.roll_plane_base").read_text()
    script = deck(tmp_path, text.replace("run 90000", "run 10").replace(*edit), "in.broken")
    with pytest.raises(LiggghtsError) as err:
        run_script(script, np=np_, timeout=120)
    assert err.value.message == message and err.value.line == line
    assert err.value.text == script.read_text().split("\n")[line - 1]


def pair() -> Simulation:
    """Two spheres meeting off-centre, spinning, in open space: one contact for 300 steps."""
    p = Particles.spheres([[0.0, 0.0199], [0.0, 0.001], [0.0, -0.002]], [0.01, 0.01],
                          density=2500.0, v=[[0.05, -0.05], [0.0, 0.01], [0.0, 0.0]],
                          omega=[[0.0, 3.0], [10.0, 0.0], [0.0, -5.0]])
    return Simulation(p, material(), ContactModel(), dt=1e-5)


@pytest.mark.liggghts
@pytest.mark.skipif(LIGGGHTS is None, reason="liggghts is not on PATH")
def test_live_serial_and_mpirun_runs_load_into_the_same_arrays(tmp_path: Path) -> None:
    """The pair's deck run by LIGGGHTS serially and with ``mpirun -np 2``: identical bits,
    and those of ``Simulation.run`` (LIGGGHTS' arithmetic, reproduced)."""
    if MPIRUN is None:
        pytest.skip("mpirun is not on PATH (apt-get install openmpi-bin)")
    serial = epsd3.liggghts.run(pair(), 1500, record_every=100, folder=tmp_path / "np1")
    files = sorted(p.name for p in (tmp_path / "np1").iterdir())
    assert files == ["data.scene", "dump.scene", "in.scene", "log.liggghts"]
    parallel = epsd3.liggghts.run(pair(), 1500, record_every=100, np=2, folder=tmp_path / "np2")
    assert "on 2 procs" in (tmp_path / "np2" / "log.liggghts").read_text()
    python = pair().run(1500, record_every=100)
    assert python.n_contacts.max() == 1  # the contact is made
    for field in FIELDS:
        assert np.array_equal(getattr(serial, field), getattr(parallel, field)), field
        assert np.array_equal(getattr(serial, field), getattr(python, field)), field
    assert np.array_equal(serial.step, python.step) and np.array_equal(serial.t, python.t)


@pytest.mark.liggghts
@pytest.mark.skipif(LIGGGHTS is None, reason="liggghts is not on PATH")
def test_live_run_of_a_rolling_sphere_matches_the_simulation(tmp_path: Path) -> None:
    """``epsd3.liggghts.run`` against ``sim.run``: 1e-9 of each quantity's largest magnitude
    is the issue's bar (measured: 0, the same bits); the CLI saves the same arrays."""
    steps, every = 1000, 250
    got = epsd3.liggghts.run(rolling_sphere(v0=0.5, rmu=0.1), steps, record_every=every)
    want = rolling_sphere(v0=0.5, rmu=0.1).run(steps, record_every=every)
    assert np.array_equal(got.step, want.step)
    for field in FIELDS:
        a, b = getattr(got, field), getattr(want, field)
        assert np.max(np.abs(a - b)) <= 1e-9 * np.max(np.abs(b)), field
    epsd3.liggghts.executable.write_deck(rolling_sphere(v0=0.5, rmu=0.1), tmp_path,
                                         steps=steps, record_every=every)
    assert main(["liggghts", str(tmp_path / "in.scene"), "--npz", str(tmp_path / "t.npz")]) == 0
    saved = Trajectory.load_npz(tmp_path / "t.npz")
    assert np.array_equal(saved.t, want.t) and np.array_equal(saved.x, got.x)
    assert np.array_equal(dump_trajectory(tmp_path / "dump.scene").omega, got.omega)
