"""The settings of the stepper: ``timestep``, ``neighbor`` and ``neigh_modify``.

Mirrors LIGGGHTS 3.8.0's ``Input::timestep`` (``src/input.cpp``; the elapsed time is kept
across a change of the step, ``Update::atime``) and ``src/neighbor.cpp`` (``Neighbor::set``,
``Neighbor::modify_params``: skin, ``delay``, ``every``, ``check``,
``contact_distance_factor``). :func:`step_size` and :func:`skin` give LIGGGHTS' defaults of
the units when a script sets none.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from epsd3.cnumber import atof
from epsd3.lexer import Command
from epsd3.liggghts.commands.common import SUBSET, Handler

if TYPE_CHECKING:
    from epsd3.liggghts.script import ScriptRunner

_DEFAULT_DT = {"si": 1.0e-8, "cgs": 1.0e-8}
_DEFAULT_SKIN = {"si": 0.001, "cgs": 0.1}


def step_size(runner: ScriptRunner) -> float:
    """The time step in force (s in si units): ``timestep``'s or the default of the units."""
    return runner.dt if runner.dt is not None else _DEFAULT_DT.get(runner.units, 0.005)


def skin(runner: ScriptRunner) -> float:
    """The neighbor skin in force (m in si units): ``neighbor``'s or the default of the units."""
    return runner.skin if runner.skin is not None else _DEFAULT_SKIN.get(runner.units, 0.001)


def timestep(runner: ScriptRunner, cmd: Command) -> None:
    """``timestep DT`` (s in si units; the elapsed time is kept)."""
    if len(cmd.args) != 1:
        raise cmd.error("Illegal timestep command")
    dt = cmd.to_float(cmd.args[0])
    if not 0.0 < dt < math.inf:  # LIGGGHTS takes any number here, even 1e400 (inf)
        raise cmd.unsupported(f"timestep {cmd.args[0]}: epsd3 steps only with a finite "
                              "time step > 0 (LIGGGHTS accepts the command but its run "
                              "would not be meaningful)")
    runner.atime += (runner.step - runner.atimestep) * step_size(runner)
    runner.atimestep = runner.step
    runner.dt = dt


def neighbor(runner: ScriptRunner, cmd: Command) -> None:
    """``neighbor SKIN bin|nsq|multi`` (the skin in m in si units; ``nsq`` lists the pairs in
    local order without bins, ``bin`` and ``multi`` by bins: the ``style`` of
    :class:`~epsd3.dem.neighbors.NeighborSettings`)."""
    if len(cmd.args) != 2:
        raise cmd.error("Illegal neighbor command")
    value = cmd.to_float(cmd.args[0])
    if value < 0.0:
        raise cmd.error("Illegal neighbor command")
    if cmd.args[1] not in ("bin", "nsq", "multi"):
        raise cmd.error("Illegal neighbor command")
    runner.skin = value
    runner.neigh["style"] = cmd.args[1]


def neigh_modify(runner: ScriptRunner, cmd: Command) -> None:
    """``neigh_modify delay N every N check yes|no contact_distance_factor F ...``."""
    args, i = cmd.args, 0
    if not args:
        raise cmd.error("Illegal neigh_modify command")
    while i < len(args):
        key = args[i]
        if i + 1 >= len(args):
            raise cmd.error("Illegal neigh_modify command")
        value = args[i + 1]
        if key in ("delay", "every"):
            runner.neigh[key] = cmd.to_int(value)
            if runner.neigh["every"] <= 0 or runner.neigh["delay"] < 0:
                raise cmd.error("Illegal neigh_modify command")
        elif key == "check" and value in ("yes", "no"):
            runner.neigh["check"] = value == "yes"
        elif key == "contact_distance_factor":
            cdf = atof(value)  # src/neighbor.cpp: atof, so 0x2 is 2 and 1.5x is 1.5
            if cdf < 1.0:
                raise cmd.error("Illegal neigh_modify command: contact_distance_factor "
                                "must be >= 1")
            runner.neigh["cdf"] = cdf
        elif key == "one":  # the most neighbors of one atom, or "Neighbor list overflow"
            runner.neigh["one"] = cmd.to_float(value)
        elif key in ("page", "binsize"):
            cmd.to_float(value)  # memory and binning only: no effect on results
        else:
            raise cmd.unsupported(f"neigh_modify keyword {key!r} is {SUBSET} or malformed")
        i += 2


COMMANDS: dict[str, Handler] = {
    "timestep": timestep,
    "neighbor": neighbor,
    "neigh_modify": neigh_modify,
}
