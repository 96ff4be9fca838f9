"""What the command groups of the script runner share.

The handler signature, the words of the "outside the subset" messages, the reference
pattern of ``c_ID[N]`` / ``v_name`` / ``f_ID`` words, LIGGGHTS' serial sum and the head of the
commands that define a fix, a compute or a dump (``ID group style ...``, as the
constructors of LIGGGHTS' ``Fix``, ``Compute`` and ``Dump`` in ``src/fix.cpp``,
``src/compute.cpp`` and ``src/dump.cpp`` read it).
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, TypeVar

import numpy as np

from epsd3.lexer import Command

if TYPE_CHECKING:
    from epsd3.liggghts.script import ScriptRunner

_Style = TypeVar("_Style")

#: A script command: ``handler(runner, cmd)`` checks the words and changes the runner's state.
Handler = Callable[["ScriptRunner", Command], None]

#: The reason given for a command or keyword epsd3 does not run.
SUBSET = "outside the subset of LIGGGHTS that epsd3 runs"
#: LIGGGHTS' ``BIG``: the bound of an ``INF`` region and the empty min/max of a reduction.
BIG = 1.0e20
#: ``c_ID``, ``f_ID``, ``v_name`` with an optional ``[N]``: (kind, name, index).
REF = re.compile(r"^([cfv])_([A-Za-z0-9_]+)(?:\[(\d+)\])?$")


def csum(a: np.ndarray) -> float:
    """Sum in index order, as LIGGGHTS' serial loops add (NumPy's sum is pairwise)."""
    if a.size == 0:
        return 0.0
    return float(np.cumsum(a)[-1])


def id_group_style(runner: ScriptRunner, cmd: Command, what: str) -> tuple[str, str, str]:
    """The ``ID group style`` head of ``fix``, ``compute`` and ``dump``.

    The caller has checked that the words are there; this checks that the box exists
    (``what`` names the command in LIGGGHTS' message) and that the group does.
    """
    runner.need_box(cmd, what)
    fix_id, group, style = cmd.args[0], cmd.args[1], cmd.args[2]
    runner.group_mask(cmd, group)
    return fix_id, group, style


def find_style(styles: Mapping[str, _Style], cmd: Command, style: str) -> _Style:
    """The row of ``style`` in a table of styles; stop if epsd3 has none."""
    row = styles.get(style)
    if row is None:
        raise cmd.unsupported(f"{cmd.name} style {style} is {SUBSET}")
    return row
