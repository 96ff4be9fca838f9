"""Exceptions and warnings raised by epsd3.

Every error names the offending property, type pair, argument or script line
and says how to fix it.
"""

from __future__ import annotations

__all__ = [
    "CannotTell",
    "CheckpointError",
    "Epsd3Error",
    "InputError",
    "InstabilityError",
    "LiggghtsCompatibilityWarning",
    "LiggghtsError",
    "MissingPropertyError",
    "OutputError",
    "ParseError",
    "PropertyError",
    "ScriptFileError",
    "TimestepWarning",
    "UnsupportedError",
]


class Epsd3Error(Exception):
    """Base class of every exception raised on purpose by epsd3."""


class InputError(Epsd3Error, ValueError):
    """An argument of a public function has the wrong shape, dtype or value.

    The message names the argument (in backticks) and the expected form.
    """


class PropertyError(Epsd3Error, ValueError):
    """A ``fix property/global`` table is malformed or fails a LIGGGHTS check.

    Parameters
    ----------
    message : str
        Text close to LIGGGHTS' own, followed by the remedy.
    name : str, optional
        The LIGGGHTS property name (e.g. ``"coefficientFriction"``).
    fix_id : str, optional
        The id of the ``fix property/global`` that defines it.
    line : int, optional
        Line number in the input script, when it came from one.
    """

    def __init__(
        self,
        message: str,
        *,
        name: str | None = None,
        fix_id: str | None = None,
        line: int | None = None,
    ) -> None:
        super().__init__(message)
        self.name = name
        self.fix_id = fix_id
        self.line = line


class MissingPropertyError(PropertyError, KeyError):
    """A model needs a property that no ``fix property/global`` defines.

    The message contains the exact ``fix ... property/global ...`` line to add.
    """

    def __str__(self) -> str:  # KeyError would otherwise quote the message
        return str(self.args[0]) if self.args else ""


class ParseError(Epsd3Error, ValueError):
    """An input-script line cannot be understood.

    Parameters
    ----------
    message : str
        What is wrong and how to fix it.
    path : str, optional
        The script's file name.
    line : int, optional
        1-based line number.
    text : str, optional
        The offending line as written.
    """

    def __init__(
        self,
        message: str,
        *,
        path: str | None = None,
        line: int | None = None,
        text: str | None = None,
    ) -> None:
        where = f"{path or '<string>'}:{line}: " if line is not None else ""
        shown = f"\n    {text.strip()}" if text else ""
        super().__init__(f"{where}{message}{shown}")
        self.path = path
        self.line = line
        self.text = text


class UnsupportedError(ParseError):
    """A LIGGGHTS command or keyword that epsd3 does not follow (LIGGGHTS may well accept it).

    ``epsd3 run`` stops on it with the file, line and reason; ``epsd3 check`` turns it into
    the verdict "cannot tell", never into "LIGGGHTS would refuse".
    """


class CannotTell(Exception):  # noqa: N818 (a verdict, not a failure)
    """epsd3 cannot know what LIGGGHTS would do here (a value that needs the run's state).

    Raised by the dry run behind ``epsd3 check`` where a formula reads the state of a
    simulation it did not step, or a command's effect is not followed. Deliberately not an
    :class:`Epsd3Error`: it must pass through every handler that reports input errors.
    Its message says what could not be known, e.g. ``"x[1] after a run that epsd3 check
    does not step"``.
    """


class ScriptFileError(ParseError, FileNotFoundError):
    """A script or included file cannot be read (missing, a folder, too large, unreadable).

    A :class:`ParseError` located at the command that asked for the file (``include``,
    ``jump``, ``read_data``; no line for the script itself), and a :class:`FileNotFoundError`
    whose ``filename`` is the file, so that file-error handlers catch it too.

    Parameters
    ----------
    message : str
        ``Cannot open input script NAME: reason``.
    filename : str
        The file that cannot be read.
    path, line, text : optional
        As for :class:`ParseError`: where the file was asked for.
    """

    def __init__(self, message: str, *, filename: str, path: str | None = None,
                 line: int | None = None, text: str | None = None) -> None:
        super().__init__(message, path=path, line=line, text=text)
        self.filename = filename

    def __str__(self) -> str:  # OSError's would show "[Errno None] None: filename"
        return str(self.args[0]) if self.args else ""


class InstabilityError(Epsd3Error, FloatingPointError):
    """A run went unstable: a particle moved or turned too far in one step, or went NaN.

    Raised by a guarded :meth:`epsd3.dem.simulation.Simulation.run` (and ``epsd3 run``)
    at the first step where it happens, before NaNs spread; the message names the
    step, the particle, the likely cause and where the last good state was saved.

    Attributes
    ----------
    step : int
        The step at whose end the instability was seen.
    particle : int
        Index of the particle (``id`` is in the message).
    last_good_step : int or None
        Step of the last state that passed the checks.
    path : str or None
        The checkpoint file holding that state (:func:`epsd3.dem.checkpoint.load_checkpoint`),
        None when it was kept in memory only or could not be written.
    state : dict of str to ndarray or None
        That state itself (:func:`epsd3.dem.checkpoint.restore_state` puts it back into the
        simulation, :func:`epsd3.dem.checkpoint.write_state` writes it).
    replica : int or None
        In an ensemble (:mod:`epsd3.dem.ensemble`), the unstable replica (``particle`` is
        then its index in that replica); None for a lone run.
    """

    def __init__(self, message: str, *, step: int, particle: int,
                 last_good_step: int | None = None, path: str | None = None,
                 state: dict | None = None, replica: int | None = None) -> None:
        super().__init__(message)
        self.replica = replica
        self.step = step
        self.particle = particle
        self.last_good_step = last_good_step
        self.path = path
        self.state = state


class LiggghtsError(Epsd3Error):
    """The real LIGGGHTS, run by :func:`epsd3.liggghts.executable.run_script`, stopped.

    The message is LIGGGHTS' own ``ERROR`` text, located at the script line LIGGGHTS was
    executing (found from its echo of the input), with the script line itself.

    Parameters
    ----------
    message : str
        LIGGGHTS' text, e.g. ``Invalid fix style: "nve/spherex"`` (without the ``ERROR:``
        prefix and the source location), or what happened when there is none (a crash, a
        time-out).
    script : str, optional
        The input script that was run.
    line : int, optional
        1-based line of the command LIGGGHTS was executing (None when it is not known).
    text : str, optional
        That line as written.
    source : str, optional
        LIGGGHTS' C++ source location of the error, e.g. ``"modify.cpp:850"``.
    proc : int, optional
        The MPI rank that stopped (``ERROR on proc N``), None for ``ERROR:`` of all ranks.
    log_tail : str, default ""
        The last lines LIGGGHTS printed.
    returncode : int, optional
        The exit status of LIGGGHTS (or of ``mpirun``).
    """

    def __init__(self, message: str, *, script: str | None = None, line: int | None = None,
                 text: str | None = None, source: str | None = None, proc: int | None = None,
                 log_tail: str = "", returncode: int | None = None) -> None:
        where = f"{script}:{line}: " if line is not None else (f"{script}: " if script else "")
        rank = "" if proc is None else f" on proc {proc}"
        shown = f"\n    {text.strip()}" if text else ""
        super().__init__(f"{where}LIGGGHTS stopped{rank}: {message}{shown}")
        self.message = message
        self.script = script
        self.line = line
        self.text = text
        self.source = source
        self.proc = proc
        self.log_tail = log_tail
        self.returncode = returncode


class LiggghtsCompatibilityWarning(UserWarning):
    """epsd3 accepts something that LIGGGHTS 3.8.0 would refuse or read differently."""


class TimestepWarning(UserWarning):
    """The time step exceeds the safe fraction of a contact mode's critical time step.

    The message names the mode, the type pair, the largest safe time step and the fix
    (:func:`epsd3.dem.stability.warn_if_unsafe`).
    """


class LiggghtsRefusal(ParseError):  # noqa: N818 (the name the lead codes against)
    """LIGGGHTS 3.8.0 itself stops with ``ERROR:`` on this command (its own message)."""


class CheckpointError(InputError):
    """A checkpoint file cannot be read or does not hold a valid state for the simulation.

    Raised by :func:`epsd3.dem.checkpoint.load_checkpoint` for a missing, truncated or tampered
    file and for contents that are not a physical state (wrong names, shapes or dtypes, NaN
    or inf, masses or radii that are not positive, ...). The message names the file and
    the array.
    """


class OutputError(Epsd3Error, OSError):
    """A file epsd3 writes (a dump, a checkpoint) could not be written.

    The message names the file, the operating system's reason and what the file still
    holds (a dump keeps its complete frames only).
    """
