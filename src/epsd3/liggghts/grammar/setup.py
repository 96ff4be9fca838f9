"""Judges of the settings commands.

``units``, ``dimension``, ``newton``, ``modify_timing``, ``soft_particles`` and its siblings,
``reset_timestep``, ``boundary``, ``communicate``, ``processors`` (a serial run),
``atom_style``, ``atom_modify``, ``neighbor`` and ``neigh_modify``.
"""

from __future__ import annotations

from epsd3.cnumber import atof, atoll
from epsd3.lexer import Command
from epsd3.liggghts.grammar.words import (
    YES_NO,
    Judge,
    World,
    at_least,
    exact,
    illegal_text,
    inumeric,
    judge_word,
    numeric,
    options,
    positive_int,
    refusal,
    styled,
)

__all__ = ["JUDGES"]


_UNITS = frozenset({"lj", "real", "metal", "si", "cgs", "electron", "micro", "nano"})


def _units(cmd: Command, world: World) -> bool:
    """``units style`` (``Update::set_units``)."""
    exact(cmd, (_UNITS,), "Illegal units command")
    return True


def _dimension(cmd: Command, world: World) -> bool:
    """``dimension 2|3`` read with inumeric."""
    exact(cmd, ("i",), "Illegal dimension command")
    if inumeric(cmd, cmd.args[0]) not in (2, 3):
        raise refusal(cmd, "Illegal dimension command")
    return True


_ON_OFF = frozenset({"on", "off"})


def _newton(cmd: Command, world: World) -> bool:
    """``newton on|off [on|off]``."""
    if len(cmd.args) not in (1, 2):
        raise refusal(cmd, "Illegal newton command")
    for word in cmd.args:
        judge_word(cmd, _ON_OFF, word, "Illegal newton command")
    return True


def _modify_timing(cmd: Command, world: World) -> bool:
    """``modify_timing on|off|verbose``."""
    exact(cmd, (frozenset({"on", "off", "verbose"}),), "Illegal modify_timing command")
    return True


def _yes_no(cmd: Command, world: World) -> bool:
    """``soft_particles yes|no`` and its siblings, with their own message."""
    exact(cmd, (YES_NO,), f"{cmd.name} expects 'yes' or 'no'")
    return True


def _reset_timestep(cmd: Command, world: World) -> bool:
    """``reset_timestep N``, N read with atoll and >= 0."""
    exact(cmd, ("s",), "Illegal reset_timestep command")
    if atoll(cmd.args[0]) < 0:
        raise refusal(cmd, "Timestep must be >= 0")
    return True


def _boundary(cmd: Command, world: World) -> bool:
    """``boundary x y z``: one or two of p f s m per dimension, p only with p."""
    if len(cmd.args) != 3:
        raise refusal(cmd, "Illegal boundary command")
    for word in cmd.args:
        sides = (word[:1], word[:1] if len(word) == 1 else word[1:2])
        if any(side not in ("p", "f", "s", "m") for side in sides):
            raise refusal(cmd, "Illegal boundary command")
        if (sides[0] == "p") != (sides[1] == "p"):
            raise refusal(cmd, "Both sides of boundary must be periodic")
    return True


def _communicate(cmd: Command, world: World) -> bool:
    """``communicate single|multi [group g] [cutoff d] [vel yes|no]``."""
    illegal = illegal_text(cmd, 1)
    judge_word(cmd, frozenset({"single", "multi"}), cmd.args[0], illegal)
    options(cmd, 1, {"group": ("s",), "cutoff": (_nonnegative_cutoff,), "vel": (YES_NO,)},
            illegal)
    # the group must exist and be atom_modify's first group: state, the checker's
    return "group" not in cmd.args[1::2]


def _nonnegative_cutoff(cmd: Command, word: str) -> None:
    """``communicate cutoff`` value: numeric and >= 0."""
    if numeric(cmd, word) < 0.0:
        raise refusal(cmd, "Invalid cutoff in communicate command")


_PROC_MAPS = frozenset({"cart", "cart/reorder", "xyz", "xzy", "yxz", "yzx", "zxy", "zyx"})


def _processors(cmd: Command, world: World) -> bool:
    """``processors Px Py Pz [keywords]`` in a serial run (one MPI rank, one partition)."""
    illegal = illegal_text(cmd, 3)
    grid = [0 if w == "*" else inumeric(cmd, w) for w in cmd.args[:3]]
    if min(grid) < 0:
        raise refusal(cmd, illegal)
    if grid[0] * grid[1] * grid[2] not in (0, 1):
        raise refusal(cmd, "Specified processors != physical processors")
    args = cmd.args
    i = 3
    while i < len(args):
        key = args[i]
        if key == "grid":
            at_least(cmd, i + 2, illegal)
            level = args[i + 1]
            if level == "twolevel":
                at_least(cmd, i + 6, illegal)
                cores = inumeric(cmd, args[i + 2])
                grid = [0 if w == "*" else inumeric(cmd, w) for w in args[i + 3:i + 6]]
                if cores <= 0 or min(grid) < 0:
                    raise refusal(cmd, illegal)
                i += 4
            elif level not in ("onelevel", "numa"):
                raise refusal(cmd, illegal)  # grid custom is refused by a typo in 3.8.0
            i += 2
        elif key == "map":
            at_least(cmd, i + 2, illegal)
            judge_word(cmd, _PROC_MAPS, args[i + 1], illegal)
            i += 2
        elif key == "part":
            at_least(cmd, i + 4, illegal)
            raise refusal(cmd, "Cannot use processors part command without using partitions")
        elif key == "file":
            at_least(cmd, i + 2, illegal)
            i += 2
        else:
            raise refusal(cmd, illegal)
    return True


def _atom_style(cmd: Command, world: World) -> bool:
    """``atom_style style args`` (``Atom::create_avec``); only hybrid takes further words."""
    if not cmd.args:
        raise refusal(cmd, "Illegal atom_style command")
    styled(cmd, world, "atom", cmd.args[0], "Invalid atom style")
    if cmd.args[0] == "hybrid":
        return False
    if len(cmd.args) > 1:
        raise refusal(cmd, "Invalid atom_style command")
    return True


def _atom_modify(cmd: Command, world: World) -> bool:
    """``atom_modify map array|hash | first group | sort N binsize``."""
    illegal = illegal_text(cmd, 1)
    args = cmd.args
    i, first = 0, False
    while i < len(args):
        key = args[i]
        if key in ("map", "first"):
            at_least(cmd, i + 2, illegal)
            if key == "map":
                judge_word(cmd, frozenset({"array", "hash"}), args[i + 1], illegal)
            else:
                first = args[i + 1] != "all"
            i += 2
        elif key == "sort":
            at_least(cmd, i + 3, illegal)
            if inumeric(cmd, args[i + 1]) < 0 or numeric(cmd, args[i + 2]) < 0.0:
                raise refusal(cmd, illegal)
            if first:
                raise refusal(cmd, "Atom_modify sort and first options cannot be used together")
            i += 3
        else:
            raise refusal(cmd, illegal)
    return True


def _neighbor(cmd: Command, world: World) -> bool:
    """``neighbor skin nsq|bin|multi``, skin >= 0."""
    illegal = illegal_text(cmd)
    exact(cmd, ("f", frozenset({"nsq", "bin", "multi"})), illegal)
    if numeric(cmd, cmd.args[0]) < 0.0:
        raise refusal(cmd, illegal)
    return True


def _neigh_modify(cmd: Command, world: World) -> bool:
    """``neigh_modify`` keywords (``Neighbor::modify_params``)."""
    illegal = illegal_text(cmd)
    args = cmd.args
    stateless = True
    i = 0
    while i < len(args):
        key = args[i]
        if key == "cluster":
            raise refusal(cmd, "neigh_modify cluster is deprecated")
        at_least(cmd, i + 2, illegal)
        value = args[i + 1]
        if key == "every":
            positive_int(cmd, value, illegal)
        elif key == "delay":
            positive_int(cmd, value, illegal, 0)
        elif key == "contact_distance_factor" and atof(value) < 1.0:
            raise refusal(cmd, "Illegal neigh_modify command. Please set "
                               "contact_distance_factor value >=1")
        elif key in ("check", "once"):
            judge_word(cmd, YES_NO, value, illegal)
        elif key in ("page", "one"):
            inumeric(cmd, value)
        elif key == "binsize":
            numeric(cmd, value)
        elif key == "include":
            stateless = False  # the group and atom_modify first: state
        elif key == "exclude":
            width = {"type": 4, "group": 4, "molecule": 3, "none": 2}.get(value)
            if width is None:
                raise refusal(cmd, illegal)
            at_least(cmd, i + width, illegal)
            if value == "type":
                inumeric(cmd, args[i + 2])
                inumeric(cmd, args[i + 3])
            stateless &= value in ("type", "none")
            i += width - 2
        elif key != "contact_distance_factor":
            raise refusal(cmd, illegal)
        i += 2
    return stateless


#: The judges of the settings commands.
JUDGES: tuple[Judge, ...] = (
    Judge("", ("units",), _units),
    Judge("", ("dimension",), _dimension),
    Judge("", ("newton",), _newton),
    Judge("", ("modify_timing",), _modify_timing),
    Judge("", ("soft_particles", "hard_particles", "write_restart_on_signal"), _yes_no),
    Judge("", ("reset_timestep",), _reset_timestep),
    Judge("", ("boundary",), _boundary),
    Judge("", ("communicate",), _communicate),
    Judge("", ("processors",), _processors),
    Judge("", ("atom_style",), _atom_style),
    Judge("", ("atom_modify",), _atom_modify),
    Judge("", ("neighbor",), _neighbor),
    Judge("", ("neigh_modify",), _neigh_modify),
)
