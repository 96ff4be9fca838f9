"""Judge of ``run``.

``run N [upto] [start N] [stop N] [pre yes|no] [post yes|no] [every M cmds]``
(``src/run.cpp``); N and the bounds are read with ``atoll``.
"""

from __future__ import annotations

from epsd3.cnumber import atoll
from epsd3.lexer import Command
from epsd3.liggghts.grammar.words import (
    STATE,
    YES_NO,
    Judge,
    World,
    at_least,
    illegal_text,
    judge_word,
    positive_int,
    refusal,
)

__all__ = ["JUDGES"]


_MAX_STEPS = 2**31 - 1  # MAXSMALLINT


def _run(cmd: Command, world: World) -> bool | str:
    """``run N [upto] [start N] [stop N] [pre yes|no] [post yes|no] [every M cmds]``.

    N, start and stop are read with atoll (any word; ``1e5`` is 1). ``upto``, ``start`` and
    ``stop`` are judged against the current step, which the dry run follows
    (:func:`epsd3.liggghts.commands.run_options.parse_run`): :data:`STATE` when present. The
    commands of ``every`` are judged one by one when the dry run executes them.
    """
    illegal = illegal_text(cmd, 1)
    args = cmd.args
    upto = False
    bounds: list[int] = []
    i = 1
    while i < len(args):
        key = args[i]
        if key == "upto":
            upto, i = True, i + 1
        elif key in ("start", "stop", "pre", "post"):
            at_least(cmd, i + 2, illegal)
            if key in ("pre", "post"):
                judge_word(cmd, YES_NO, args[i + 1], illegal)
            else:
                bounds.append(atoll(args[i + 1]))
            i += 2
        elif key == "every":
            at_least(cmd, i + 3, illegal)
            positive_int(cmd, args[i + 1], illegal)
            break  # the remaining words are commands
        else:
            raise refusal(cmd, illegal)
    if not upto and not 0 <= atoll(args[0]) <= _MAX_STEPS:
        raise refusal(cmd, "Invalid run command N value")
    if any(b < 0 for b in bounds):
        raise refusal(cmd, "Invalid run command start/stop value")
    return STATE if upto or bounds else True


#: The judges of ``run``.
JUDGES: tuple[Judge, ...] = (
    Judge("", ("run",), _run),
)
