"""The words of ``run``: ``N [upto] [start N] [stop N] [pre yes|no] [post yes|no] [every M
cmds]``, read and checked as LIGGGHTS 3.8.0's ``Run::command`` (``src/run.cpp``) does, with
its messages in its order, against the current step (so ``epsd3 check`` decides ``upto``,
``start`` and ``stop`` for certain). :mod:`epsd3.liggghts.commands.run` runs what they say.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from epsd3.cnumber import atoll
from epsd3.lexer import Command

if TYPE_CHECKING:
    from epsd3.liggghts.script import ScriptRunner

__all__ = ["RunOptions", "parse_run"]


@dataclass(frozen=True)
class RunOptions:
    """The keywords of one ``run`` command, as ``Run::command`` reads them.

    Attributes
    ----------
    steps : int
        The steps of the whole run (``upto`` resolved against the current step).
    start, stop : int or None
        ``start N`` / ``stop N``: the steps that ``ramp()`` and the other run-relative
        formulas count from and to (the run's own first and last step when None).
    pre, post : bool
        ``pre no`` skips the setup (force recompute, neighbor build, run-init checks) of
        every run after the script's first and of every chunk after the first; ``post``
        only changes LIGGGHTS' timing summary, which epsd3 does not print.
    every : int
        ``every M``: the run is split into chunks of M steps (0: one run).
    commands : tuple of str
        The commands run after each chunk (none for ``NULL``).
    """

    steps: int
    start: int | None = None
    stop: int | None = None
    pre: bool = True
    post: bool = True
    every: int = 0
    commands: tuple[str, ...] = ()


def parse_run(runner: ScriptRunner, cmd: Command) -> RunOptions:
    """The words of ``run N [upto] [start N] [stop N] [pre yes|no] [post yes|no] [every M
    cmds]`` checked as ``Run::command`` (``src/run.cpp``) checks them, against the current
    step: its messages, in its order."""
    args = cmd.args
    if not args:
        raise cmd.error("Illegal run command")
    runner.need_box(cmd, "Run")
    n = atoll(args[0])  # ATOBIGINT: "foo" is 0, "1e5" is 1
    upto, start, stop, pre, post, every, commands = False, None, None, True, True, 0, ()
    i = 1
    while i < len(args):
        key = args[i]
        if key == "upto":
            upto, i = True, i + 1
            continue
        if key not in ("start", "stop", "pre", "post", "every") or i + 2 > len(args) or (
                key == "every" and i + 3 > len(args)):
            raise cmd.error("Illegal run command")
        value = args[i + 1]
        if key in ("pre", "post"):
            if value not in ("yes", "no"):
                raise cmd.error("Illegal run command")
            pre, post = (value == "yes", post) if key == "pre" else (pre, value == "yes")
        elif key == "start":
            start = atoll(value)
        elif key == "stop":
            stop = atoll(value)
        else:  # every M: all the remaining words are commands
            every = cmd.to_int(value)  # force->inumeric
            if every <= 0:
                raise cmd.error("Illegal run command")
            commands = args[i + 2:]
            if commands == ("NULL",):
                commands = ()
            break
        i += 2
    if upto:  # N is the last step: the run is N minus the current step long
        n -= runner.step
    if not 0 <= n <= 2**31 - 1:  # MAXSMALLINT
        raise cmd.error(f"Invalid run command {'upto' if upto else 'N'} value")
    if start is not None:
        if start < 0:
            raise cmd.error("Invalid run command start/stop value")
        if start > runner.step:
            raise cmd.error("Run command start value is after start of run")
    if stop is not None:
        if stop < 0:
            raise cmd.error("Invalid run command start/stop value")
        if stop < runner.step + n:
            raise cmd.error("Run command stop value is before end of run")
    return RunOptions(n, start, stop, pre, post, every, tuple(commands))
