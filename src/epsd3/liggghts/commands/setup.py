"""Setup commands: the settings a script makes before its box.

``units``, ``dimension``, ``atom_style``, ``boundary``, ``newton``, ``communicate``,
``atom_modify``, ``processors``, ``soft_particles`` and ``hard_particles``, as LIGGGHTS 3.8.0's
``src/input.cpp`` (``Input::units`` ... ``Input::processors``), ``src/domain.cpp``
(``Domain::set_boundary``), ``src/comm.cpp`` (``Comm::set``) and ``src/atom.cpp``
(``Atom::modify_params``) read them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from epsd3.dem.ordering import SortSettings
from epsd3.lexer import Command
from epsd3.liggghts.commands.common import SUBSET, Handler

if TYPE_CHECKING:
    from epsd3.liggghts.script import ScriptRunner

def units(runner: ScriptRunner, cmd: Command) -> None:
    """``units si|cgs`` (epsd3's contact laws use unit factors of 1)."""
    if runner.box_lo is not None:
        raise cmd.error("Units command after simulation box is defined")
    if len(cmd.args) != 1:
        raise cmd.error("Illegal units command")
    if cmd.args[0] not in ("si", "cgs"):
        raise cmd.unsupported(f"units {cmd.args[0]} is {SUBSET}: epsd3's contact laws use "
                              "unit factors of 1 (use si or cgs)")
    runner.units = cmd.args[0]


def dimension(runner: ScriptRunner, cmd: Command) -> None:
    """``dimension 2|3``."""
    if runner.box_lo is not None:
        raise cmd.error("Dimension command after simulation box is defined")
    if cmd.args not in (("2",), ("3",)):
        raise cmd.error("Illegal dimension command")
    runner.dimension = int(cmd.args[0])


def atom_style(runner: ScriptRunner, cmd: Command) -> None:
    """``atom_style granular|sphere`` (both are granular to epsd3)."""
    if runner.box_lo is not None:
        raise cmd.error("Atom_style command after simulation box is defined")
    if cmd.args not in (("granular",), ("sphere",)):
        raise cmd.unsupported(f"atom_style {' '.join(cmd.args)} is {SUBSET} (use granular)")
    runner.atom_style = "granular"


def boundary(runner: ScriptRunner, cmd: Command) -> None:
    """``boundary X Y Z``: ``p``, ``f``, ``s`` or ``m`` per side (``Domain::set_boundary``;
    the stepper's :class:`~epsd3.dem.domain.Domain`)."""
    if runner.box_lo is not None:
        raise cmd.error("Boundary command after simulation box is defined")
    if len(cmd.args) != 3 or any(len(w) not in (1, 2) for w in cmd.args):
        raise cmd.error("Illegal boundary command")
    letters = "".join(w * 2 if len(w) == 1 else w for w in cmd.args)
    if any(c not in "pfsm" for c in letters):
        raise cmd.error("Illegal boundary command")
    for d in range(3):
        pair = letters[2 * d:2 * d + 2]
        if ("p" in pair) and pair != "pp":
            raise cmd.error("Both sides of boundary must be periodic")
    runner.boundary = letters


def newton(runner: ScriptRunner, cmd: Command) -> None:
    """``newton on|off [on|off]``: the pair setting (granular shear history wants off)."""
    if not cmd.args or len(cmd.args) > 2 or any(w not in ("on", "off") for w in cmd.args):
        raise cmd.error("Illegal newton command")
    runner.newton_pair = cmd.args[0] == "on"


def communicate(runner: ScriptRunner, cmd: Command) -> None:
    """``communicate single|multi [vel yes|no] [cutoff X]``."""
    args = cmd.args
    if not args or args[0] not in ("single", "multi"):
        raise cmd.error("Illegal communicate command")
    i = 1
    while i < len(args):
        if i + 1 >= len(args):
            raise cmd.error("Illegal communicate command")
        if args[i] == "vel":
            if args[i + 1] not in ("yes", "no"):
                raise cmd.error("Illegal communicate command")
            runner.comm_vel = args[i + 1] == "yes"
        elif args[i] == "cutoff":
            cmd.to_float(args[i + 1])
        else:
            raise cmd.unsupported(f"communicate keyword {args[i]!r} is {SUBSET}")
        i += 2


def atom_modify(runner: ScriptRunner, cmd: Command) -> None:
    """``atom_modify map array|hash``, ``id yes``, ``sort N BINSIZE``."""
    args, i = cmd.args, 0
    if not args:
        raise cmd.error("Illegal atom_modify command")
    while i < len(args):
        key = args[i]
        if key == "map" and i + 1 < len(args) and args[i + 1] in ("array", "hash"):
            runner.atom_map, i = True, i + 2
        elif key == "id" and i + 1 < len(args) and args[i + 1] in ("yes", "no"):
            if args[i + 1] == "no":
                raise cmd.unsupported("atom_modify id no is " + SUBSET)
            i += 2
        elif key == "sort" and i + 2 < len(args):
            every, binsize = cmd.to_int(args[i + 1]), cmd.to_float(args[i + 2])
            if every < 0 or binsize < 0.0:
                raise cmd.error("Illegal atom_modify command")
            runner.sort = SortSettings(every, binsize)  # the local order (dem.ordering)
            i += 3
        else:
            raise cmd.unsupported(f"atom_modify keyword {key!r} is {SUBSET} or malformed")


def processors(runner: ScriptRunner, cmd: Command) -> None:
    """One process: ``processors * * *`` or a grid of 1 x 1 x 1, ``[grid onelevel]
    [map STYLE]`` (the layout of one process is the same for every map).

    The grammar judges the words; any other grid is LIGGGHTS' "Specified processors !=
    physical processors" at the box, so it is remembered until then.
    """
    grid = [w for w in cmd.args[:3] if w != "*"]
    if any(w.isdigit() and int(w) != 1 for w in grid):
        runner.processors_error = cmd
        return
    words = cmd.args[3:]
    for key, value in zip(words[::2], words[1::2], strict=False):
        if not (key == "map" or (key == "grid" and value == "onelevel")):
            raise cmd.unsupported(f"processors {key} {value} is {SUBSET} (a serial run: "
                                  "grid onelevel and map are followed)")


def soft_particles(runner: ScriptRunner, cmd: Command) -> None:
    """``soft_particles yes|no`` (the registry's Young's-modulus check)."""
    _hardness(runner, cmd, "soft_particles")


def hard_particles(runner: ScriptRunner, cmd: Command) -> None:
    """``hard_particles yes|no`` (the registry's Young's-modulus check)."""
    _hardness(runner, cmd, "hard_particles")


def _hardness(runner: ScriptRunner, cmd: Command, setting: str) -> None:
    if cmd.args not in (("yes",), ("no",)):
        raise cmd.error(f"Illegal {cmd.name} command")
    on = cmd.args[0] == "yes"
    setattr(runner, setting, on)
    if runner.registry is not None:
        setattr(runner.registry, setting, on)


COMMANDS: dict[str, Handler] = {
    "units": units,
    "dimension": dimension,
    "atom_style": atom_style,
    "boundary": boundary,
    "newton": newton,
    "communicate": communicate,
    "atom_modify": atom_modify,
    "processors": processors,
    "soft_particles": soft_particles,
    "hard_particles": hard_particles,
}
