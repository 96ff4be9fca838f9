"""Run the real LIGGGHTS from Python: find it, run a script (serially or under ``mpirun``),
stream its output, turn its errors into :class:`~epsd3.errors.LiggghtsError`, and load a
scene's run into the arrays :meth:`Simulation.run <epsd3.dem.simulation.Simulation.run>`
returns.

LIGGGHTS runs in the script's folder as ``liggghts -in SCRIPT -echo both`` (``-var NAME
VALUE ...`` for each variable), under ``mpirun -np N`` when ``np > 1``. ``-echo both`` makes
LIGGGHTS print each input line before it executes it (``Input::file``, ``input.cpp``; the
log file keeps its default echo), so the line it was executing when it stopped is the last
echoed one. Its errors are ``ERROR: TEXT (file.cpp:N)`` of all ranks (``Error::all``) and
``ERROR on proc K: TEXT (file.cpp:N)`` of one rank (``Error::one``, which aborts the MPI job);
both become a :class:`~epsd3.errors.LiggghtsError` with LIGGGHTS' text and the script line.

Open MPI's ``mpirun`` refuses to start as root without ``--allow-run-as-root`` and more ranks
than cores without ``--oversubscribe``: both are added when they apply (to Open MPI only;
another MPI's ``mpirun`` gets ``-np N`` alone).
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import signal
import subprocess
import tempfile
import threading
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import TextIO

from epsd3.dem.simulation import Simulation, Trajectory
from epsd3.errors import InputError, LiggghtsError, ScriptFileError
from epsd3.liggghts.dump_read import dump_trajectory
from epsd3.liggghts.write_deck import write_deck

__all__ = ["LiggghtsRun", "find_liggghts", "find_mpirun", "run", "run_script"]

#: The environment variable naming the LIGGGHTS executable (before PATH is searched).
ENV_VARIABLE = "EPSD3_LIGGGHTS"
#: Lines of LIGGGHTS' output kept in :attr:`LiggghtsError.log_tail`.
TAIL_LINES = 30

_ERROR = re.compile(r"ERROR(?: on proc (?P<proc>\d+))?: (?P<text>.*?)"
                    r"(?: \((?P<source>[^()\s]+:\d+)\))?\s*$")
_DUMP = re.compile(r"\s*dump\s+(?P<id>\S+)\s+\S+\s+(?P<style>\S+)\s+\S+\s+(?P<file>\S+)")
_TIMESTEP = re.compile(r"\s*timestep\s+(?P<dt>\S+)\s*$")

Log = Callable[[str], object] | TextIO | None


@dataclass(frozen=True)
class LiggghtsRun:
    """A finished LIGGGHTS run.

    Attributes
    ----------
    returncode : int
        LIGGGHTS' exit status (0).
    log_text : str
        Everything LIGGGHTS printed (standard output and error), echoed input lines included.
    folder : pathlib.Path
        The folder it ran in (the script's).
    dumps : dict of str to pathlib.Path
        Dump ID -> the file it writes (``*`` kept for one file per step: :func:`read_dump
        <epsd3.liggghts.dump_read.read_dump>` reads both), from the ``dump`` commands
        LIGGGHTS echoed (after ``$`` substitution).
    styles : dict of str to str
        Dump ID -> its style (``custom``, ``local``, ``mesh/stl``, ...).
    command : tuple of str
        The command line that was run.
    timestep : float or None
        The ``timestep`` the script set, in s (None when it set none, or several values:
        then a dump's steps have no single time).
    """

    returncode: int
    log_text: str
    folder: Path
    dumps: dict[str, Path]
    styles: dict[str, str]
    command: tuple[str, ...]
    timestep: float | None = None


# ----------------------------------------------------------------------------- executables
def _executable(value: str | os.PathLike[str], what: str) -> Path:
    """``value`` as an executable file: a path, or a bare name looked up on PATH."""
    text = os.fspath(value)
    found = shutil.which(text) if os.sep not in text else None
    path = Path(found) if found else Path(text)
    if path.is_file() and os.access(path, os.X_OK):
        return path.absolute()
    raise InputError(f"{what} {text!r} is not an executable file")


def find_liggghts(executable: str | os.PathLike[str] | None = None) -> Path:
    """The LIGGGHTS executable: ``executable``, else ``$EPSD3_LIGGGHTS``, else ``liggghts``
    on PATH.

    Parameters
    ----------
    executable : str or path-like, optional
        A path, or a name to look up on PATH (e.g. ``"lmp_auto"``).

    Raises
    ------
    InputError
        When the one given is not an executable file, or none is found (the message says
        how to install it or give its path).
    """
    if executable is not None:
        return _executable(executable, "`executable`")
    env = os.environ.get(ENV_VARIABLE)
    if env:
        return _executable(env, f"${ENV_VARIABLE}")
    found = shutil.which("liggghts")
    if found is None:
        raise InputError("liggghts is not on PATH: install it (`apt-get install liggghts` on "
                         "Debian/Ubuntu) or give its path (`--liggghts PATH`, `executable=`, "
                         f"or ${ENV_VARIABLE})")
    return Path(found).absolute()


def find_mpirun(mpirun: str | os.PathLike[str] | None = None) -> Path:
    """The ``mpirun`` to start ``np > 1`` ranks with: ``mpirun``, else ``mpirun`` or
    ``mpiexec`` on PATH.

    Raises
    ------
    InputError
        When the one given is not an executable file, or none is found.
    """
    if mpirun is not None:
        return _executable(mpirun, "`mpirun`")
    for name in ("mpirun", "mpiexec"):
        found = shutil.which(name)
        if found is not None:
            return Path(found).absolute()
    raise InputError("mpirun is not on PATH, needed for np > 1: install an MPI (`apt-get "
                     "install openmpi-bin`) or give its path (`--mpirun PATH`, `mpirun=`)")


@cache
def _is_open_mpi(mpirun: Path) -> bool:
    """Whether ``mpirun`` is Open MPI's (which takes ``--allow-run-as-root`` and
    ``--oversubscribe``)."""
    try:
        done = subprocess.run([str(mpirun), "--version"], capture_output=True, text=True,
                              timeout=30, stdin=subprocess.DEVNULL, check=False)
    except (OSError, subprocess.SubprocessError):
        return False
    return "Open MPI" in done.stdout + done.stderr or "OpenRTE" in done.stdout + done.stderr


def mpi_prefix(mpirun: Path, np: int) -> list[str]:
    """``mpirun [--allow-run-as-root] [--oversubscribe] -np N``."""
    words = [str(mpirun)]
    if _is_open_mpi(mpirun):
        if hasattr(os, "geteuid") and os.geteuid() == 0:
            words.append("--allow-run-as-root")
        cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (
            os.cpu_count() or 1)
        if np > cores:
            words.append("--oversubscribe")
    return [*words, "-np", str(np)]


# ----------------------------------------------------------------------------- running
def run_script(script: str | os.PathLike[str], *, np: int = 1,
               executable: str | os.PathLike[str] | None = None,
               mpirun: str | os.PathLike[str] | None = None, log: Log = None,
               timeout: float | None = None,
               variables: Mapping[str, str | Sequence[str]] | None = None) -> LiggghtsRun:
    """Run a LIGGGHTS input script with the real LIGGGHTS, in the script's folder.

    Parameters
    ----------
    script : str or path-like
        The input script. Its dumps, log file (``log.liggghts``) and other outputs are
        written where the script says, relative to its folder, as when LIGGGHTS is started
        there.
    np : int, default 1
        MPI ranks: ``np > 1`` runs under ``mpirun -np N``.
    executable : str or path-like, optional
        LIGGGHTS (see :func:`find_liggghts`).
    mpirun : str or path-like, optional
        For ``np > 1`` (see :func:`find_mpirun`).
    log : callable or text file, optional
        Receives each line LIGGGHTS prints as it prints it (a function of the line, or a
        file's ``write``, e.g. ``sys.stdout``). None: nothing is shown.
    timeout : float, optional
        Seconds after which LIGGGHTS (and its ranks) is stopped.
    variables : mapping of str to str or sequence of str, optional
        ``-var NAME VALUE ...`` on LIGGGHTS' command line (index-style variables).

    Returns
    -------
    LiggghtsRun

    Raises
    ------
    LiggghtsError
        When LIGGGHTS prints an ``ERROR``, exits with a non-zero status or runs past
        ``timeout``: LIGGGHTS' message, the script line it was executing, the log's tail.
    InputError
        For a bad argument, LIGGGHTS or mpirun not found.
    ScriptFileError
        When the script cannot be read.
    """
    path = Path(script)
    try:
        script_text = path.read_bytes().decode("utf-8", "surrogateescape")
    except OSError as exc:
        raise ScriptFileError(f"Cannot open input script {path}: {exc.strerror or exc}",
                              filename=str(path)) from None
    if isinstance(np, bool) or not isinstance(np, int) or np < 1:
        raise InputError(f"`np` must be an int >= 1 (MPI ranks), got {np!r}")
    if timeout is not None and not timeout > 0:
        raise InputError(f"`timeout` must be > 0 s, got {timeout!r}")
    command = [str(find_liggghts(executable)), "-in", path.name, "-echo", "both"]
    for name, value in (variables or {}).items():
        values = [value] if isinstance(value, str) else list(value)
        if not name or not values:
            raise InputError(f"`variables`: {name!r} needs a name and at least one value")
        command += ["-var", name, *map(str, values)]
    if np > 1:
        command = mpi_prefix(find_mpirun(mpirun), np) + command
    folder = path.parent.absolute()
    lines, returncode, timed_out = _execute(command, folder, log, timeout)
    text = "".join(lines)
    failure = _failure(lines, script_text, str(path), returncode, timed_out, timeout)
    if failure is not None:
        raise failure
    dumps, styles, timestep = _outputs(lines, folder)
    return LiggghtsRun(returncode, text, folder, dumps, styles, tuple(command), timestep)


def _execute(command: list[str], folder: Path, log: Log, timeout: float | None
             ) -> tuple[list[str], int, bool]:
    """Run ``command`` in ``folder``; its output lines (to ``log`` as they come), its exit
    status and whether it was stopped at ``timeout``."""
    write = None if log is None else (log.write if hasattr(log, "write") else log)
    try:
        proc = subprocess.Popen(command, cwd=folder, stdin=subprocess.DEVNULL,
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                start_new_session=True)
    except OSError as exc:
        raise InputError(f"cannot start {command[0]}: {exc.strerror or exc}") from None
    expired = threading.Event()

    def stop() -> None:
        expired.set()
        _kill(proc)

    timer = threading.Timer(timeout, stop) if timeout is not None else None
    lines: list[str] = []
    try:
        if timer is not None:
            timer.start()
        assert proc.stdout is not None
        for raw in proc.stdout:
            line = raw.decode("utf-8", "replace")
            lines.append(line)
            if write is not None:
                write(line)  # type: ignore[operator]
        returncode = proc.wait()
    except BaseException:  # Ctrl-C or a failing log: take LIGGGHTS and its ranks down too
        _kill(proc)
        raise
    finally:
        if timer is not None:
            timer.cancel()
        proc.stdout.close()  # type: ignore[union-attr]
    return lines, returncode, expired.is_set()


def _kill(proc: subprocess.Popen) -> None:
    """Stop a process started in its own session, with everything it started."""
    with contextlib.suppress(ProcessLookupError, PermissionError):  # it ended already
        os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()


def _logical_lines(text: str) -> list[tuple[int, str]]:
    """(first line number, text) of each input line as LIGGGHTS reads it: trailing blanks
    cut, a line ending in ``&`` joined with the next (``Input::file``)."""
    out: list[tuple[int, str]] = []
    pending, first = "", 0
    for k, line in enumerate(text.split("\n"), start=1):
        body = line.rstrip()
        if not pending:
            first = k
        if body.endswith("&"):
            pending += body[:-1]
            continue
        out.append((first, pending + body))
        pending = ""
    return out


def _executing_line(lines: Sequence[str], script_text: str) -> tuple[int, str] | None:
    """The script line LIGGGHTS executed last: the last output line that echoes a command
    line of the script.

    LIGGGHTS echoes every line it reads, in order, so an echo equal to several script lines
    is the one after the previous echo; else (a ``jump`` back) one just after a ``label``;
    else the first after the previous echo, or the first of all.
    """
    commands = [(k, t) for k, t in _logical_lines(script_text)
                if t.strip() and not t.lstrip().startswith("#")]
    where: dict[str, list[int]] = {}
    for j, (_, t) in enumerate(commands):
        where.setdefault(t, []).append(j)
    after_label = {j for j in range(1, len(commands))
                   if commands[j - 1][1].split()[:1] == ["label"]}
    pos = -1
    for line in lines:
        hits = where.get(line.rstrip("\r\n"))
        if not hits:
            continue
        if pos + 1 in hits:
            pos += 1
        else:
            pos = next((j for j in hits if j in after_label),
                       next((j for j in hits if j > pos), hits[0]))
    if pos < 0:
        return None
    k, t = commands[pos]
    words = t.split()
    if words[:1] == ["echo"] and words[1:2] in (["none"], ["log"]):
        return None  # the script stopped the echo: the lines after it are not known
    return k, t


def _failure(lines: list[str], script_text: str, script: str, returncode: int,
             timed_out: bool, timeout: float | None) -> LiggghtsError | None:
    """The error of a run that failed (None when it did not)."""
    tail = "".join(lines[-TAIL_LINES:])
    stop = next((k for k, line in enumerate(lines) if line.startswith("ERROR")
                 and _ERROR.match(line.rstrip("\r\n"))), None)
    if stop is None and returncode == 0 and not timed_out:
        return None
    found = _executing_line(lines if stop is None else lines[:stop], script_text)
    line, text = found if found is not None else (None, None)
    if timed_out:
        message = f"did not finish within {timeout} s, and was stopped"
        return LiggghtsError(message, script=script, line=line, text=text, log_tail=tail,
                             returncode=returncode)
    if stop is None:
        last = next((x.strip() for x in reversed(lines) if x.strip()), "no output")
        return LiggghtsError(f"exited with status {returncode} without an ERROR message "
                             f"(its last output: {last})", script=script, line=line,
                             text=text, log_tail=tail, returncode=returncode)
    m = _ERROR.match(lines[stop].rstrip("\r\n"))
    assert m is not None
    source = m["source"].rsplit("/", 1)[-1] if m["source"] else None
    return LiggghtsError(m["text"], script=script, line=line, text=text, source=source,
                         proc=None if m["proc"] is None else int(m["proc"]), log_tail=tail,
                         returncode=returncode)


def _outputs(lines: Sequence[str], folder: Path
             ) -> tuple[dict[str, Path], dict[str, str], float | None]:
    """From the commands LIGGGHTS echoed: dump ID -> file (in ``folder``), dump ID -> style,
    and the one time step set (None: none or several)."""
    dumps: dict[str, Path] = {}
    styles: dict[str, str] = {}
    steps: set[str] = set()
    for line in lines:
        if "$" in line:  # a line with variables is echoed again, substituted
            continue
        if (m := _DUMP.match(line)) is not None:
            dumps[m["id"]] = folder / m["file"]
            styles[m["id"]] = m["style"]
        elif (m := _TIMESTEP.match(line)) is not None:
            steps.add(m["dt"])
    try:
        timestep = float(steps.pop()) if len(steps) == 1 else None
    except ValueError:  # a formula: not a number epsd3 knows
        timestep = None
    return dumps, styles, timestep


# ----------------------------------------------------------------------------- a scene
def run(sim: Simulation, steps: int, *, record_every: int = 1, np: int = 1,
        folder: str | os.PathLike[str] | None = None,
        executable: str | os.PathLike[str] | None = None) -> Trajectory:
    """Run a scene built in Python with LIGGGHTS: the arrays of ``sim.run(steps, ...)``.

    The scene is written as a deck (:func:`~epsd3.liggghts.write_deck.write_deck`), run by
    :func:`run_script`, and its trajectory dump read by
    :func:`~epsd3.liggghts.dump_read.dump_trajectory` (``t = step * sim.dt``;
    ``n_contacts`` is -1: the dump does not count contacts). ``sim`` itself is not stepped.

    Parameters
    ----------
    sim : Simulation
        A fresh scene (not set up, not run).
    steps : int
        Steps to run.
    record_every : int, default 1
        Dump every k-th step, and the first and last, as ``sim.run`` records them.
    np : int, default 1
        MPI ranks (``mpirun -np N`` when > 1).
    folder : str or path-like, optional
        Where the deck, LIGGGHTS' log and the dump are written and kept. None: a temporary
        folder, removed afterwards.
    executable : str or path-like, optional
        LIGGGHTS (see :func:`find_liggghts`).

    Raises
    ------
    InputError
        What :func:`write_deck` cannot write, or LIGGGHTS not found.
    LiggghtsError
        When LIGGGHTS stops with an error.
    """
    if folder is None:
        with tempfile.TemporaryDirectory(prefix="epsd3-liggghts-") as tmp:
            return run(sim, steps, record_every=record_every, np=np, folder=tmp,
                       executable=executable)
    files = write_deck(sim, folder, steps=steps, record_every=record_every)
    run_script(files.script, np=np, executable=executable)
    return dump_trajectory(files.dumps["traj"], dt=sim.dt)
