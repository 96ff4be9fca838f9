"""Judges of the input-control commands.

``variable``, ``clear``, ``quit``, ``echo``, ``include``, ``label``, ``jump``, ``log``,
``next``, ``if``, ``partition``, ``print``, ``shell`` and the one-word commands
(``timestep``, ``unfix``, ...), as ``Input::execute_command`` of LIGGGHTS 3.8.0 reads them.
What they evaluate (variables, if conditions) is the front end's.
"""

from __future__ import annotations

from epsd3.cnumber import atoi
from epsd3.lexer import Command
from epsd3.liggghts.grammar.words import (
    YES_NO,
    Judge,
    World,
    at_least,
    exact,
    illegal_text,
    judge_word,
    options,
    refusal,
)

__all__ = ["JUDGES"]


def _variable(cmd: Command, world: World) -> bool:
    """``variable`` is judged by the script front end, which evaluates it."""
    return True


def _no_args(cmd: Command, world: World) -> bool:
    """``clear`` and ``quit`` take no words (``narg > 0`` is refused)."""
    exact(cmd, (), f"Illegal {cmd.name} command")
    return True


def _echo(cmd: Command, world: World) -> bool:
    """``echo none|screen|log|both``."""
    exact(cmd, (frozenset({"none", "screen", "log", "both"}),), "Illegal echo command")
    return True


def _one_word(cmd: Command, world: World) -> bool:
    """Commands of exactly one word; ``timestep`` and ``dielectric`` read it with numeric."""
    rule = "f" if cmd.name in ("timestep", "dielectric") else "s"
    exact(cmd, (rule,), f"Illegal {cmd.name} command")
    return True


def _jump(cmd: Command, world: World) -> bool:
    """``jump file|SELF [label]``."""
    if not 1 <= len(cmd.args) <= 2:
        raise refusal(cmd, "Illegal jump command")
    return True


def _log(cmd: Command, world: World) -> bool:
    """``log file [append]`` (``thermo_log`` alike)."""
    illegal = illegal_text(cmd)
    if len(cmd.args) > 2 or (len(cmd.args) == 2 and cmd.args[1] != "append"):
        raise refusal(cmd, illegal)
    return bool(cmd.args)  # a bare ``log`` reads a missing word: not modelled


def _next(cmd: Command, world: World) -> bool:
    """``next var ...``: at least one name; whether they exist is the front end's."""
    at_least(cmd, 1, "Illegal next command")
    return True


def _if(cmd: Command, world: World) -> bool:
    """``if test then ...``: only the count is judged here, the front end evaluates it."""
    at_least(cmd, 3, "Illegal if command")
    return False


def _partition(cmd: Command, world: World) -> bool:
    """``partition yes|no I cmd ...`` in a run of one partition: I must cover partition 1."""
    at_least(cmd, 3, "Illegal partition command")
    judge_word(cmd, YES_NO, cmd.args[0], "Illegal partition command")
    _bounds(cmd, cmd.args[1], 1)
    return False  # the command it runs is not judged here


def _print(cmd: Command, world: World) -> bool:
    """``print text [file|append f] [screen yes|no] [newline yes|no]``."""
    at_least(cmd, 1, "Illegal print command")
    options(cmd, 1, {"file": ("s",), "append": ("s",), "screen": (YES_NO,),
                     "newline": (YES_NO,)}, "Illegal print command")
    return True


_SHELL_COUNTS = {"cd": (2, 2), "mv": (3, 3), "mkdir": (2, None), "rm": (2, None),
                 "rmdir": (2, None), "putenv": (2, None)}


def _shell(cmd: Command, world: World) -> bool:
    """``shell cd|mkdir|mv|rm|rmdir|putenv ...`` or any command line."""
    at_least(cmd, 1, "Illegal shell command")
    low, high = _SHELL_COUNTS.get(cmd.args[0], (1, None))
    if len(cmd.args) < low or (high is not None and len(cmd.args) > high):
        raise refusal(cmd, f"Illegal shell {cmd.args[0]} command")
    return True


def _bounds(cmd: Command, word: str, nmax: int, nmin: int = 1) -> tuple[int, int]:
    """``Force::bounds``: ``*``, ``i``, ``i*``, ``*j``, ``i*j`` read with atoi, within range."""
    head, star, tail = word.partition("*")
    if not star:
        low = high = atoi(word)
    else:
        low = atoi(head) if head else nmin
        high = atoi(tail) if tail else nmax
    if low < nmin or high > nmax:
        raise refusal(cmd, "Numeric index is out of bounds")
    return low, high


#: The judges of the input-control commands.
JUDGES: tuple[Judge, ...] = (
    Judge("", ("variable",), _variable),
    Judge("", ("clear", "quit"), _no_args),
    Judge("", ("echo",), _echo),
    Judge("", ("include", "label", "timestep", "uncompute", "undump", "unfix", "dielectric",
               "suffix"),
          _one_word),
    Judge("", ("jump",), _jump),
    Judge("", ("log", "thermo_log"), _log),
    Judge("", ("next",), _next),
    Judge("", ("if",), _if),
    Judge("", ("partition",), _partition),
    Judge("", ("print",), _print),
    Judge("", ("shell",), _shell),
)
