"""Groups and per-atom values: ``group`` and ``set``.

Mirrors LIGGGHTS 3.8.0's ``src/group.cpp`` (``group ID region|id|type|variable|union|
subtract|intersect|delete``, at most 32 groups) and ``src/set.cpp`` (``set atom|type|group|
region ID`` with ``type x y z vx vy vz omegax omegay omegaz mass diameter density``,
constants or atom-style ``v_name``; a new diameter or density sets the mass as
``AtomVecSphere`` does; ``type/fraction``, whose draw for each atom depends only on the seed
and the atom's position, ``Set::setrandom``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from epsd3.cnumber import atoi
from epsd3.dem.particles import mass_from_density
from epsd3.lexer import Command, type_bounds
from epsd3.liggghts.commands.common import SUBSET, Handler
from epsd3.liggghts.random_numbers import ParkMiller

if TYPE_CHECKING:
    from epsd3.liggghts.script import ScriptRunner


def group(runner: ScriptRunner, cmd: Command) -> None:
    """``group ID style args``: add atoms to a group (made if new), or ``delete`` it."""
    runner.need_box(cmd, "Group")
    args = cmd.args
    if len(args) < 2:
        raise cmd.error("Illegal group command")
    name, style = args[0], args[1]
    p = runner.p
    if style == "delete":
        if name not in runner.groups:
            raise cmd.error("Could not find group delete group ID")
        if name == "all":
            raise cmd.error("Cannot delete group all")
        users = [f.fix_id for f in runner.fixes.values() if f.group == name] + [
            c.compute_id for c in runner.computes.values() if c.group == name] + [
            d.dump_id for d in runner.dumps.values() if d.group == name]
        if users:
            raise cmd.error(f"Cannot delete group currently used by {users[0]}")
        del runner.groups[name]
        return
    if name not in runner.groups and len(runner.groups) >= 32:
        raise cmd.error("Too many groups")
    mask = runner.groups.get(name, np.zeros(p.n, bool)).copy()
    if style == "region":
        if len(args) != 3:
            raise cmd.error("Illegal group command")
        if args[2] not in runner.regions:
            raise cmd.error("Group region ID does not exist")
        runner.need_state(f"group region {args[2]}")
        mask |= runner.regions[args[2]].match(p.x)
    elif style in ("id", "type"):
        if len(args) < 3:
            raise cmd.error("Illegal group command")
        attr = p.id if style == "id" else p.type
        ops = {"<": np.less, "<=": np.less_equal, ">": np.greater,
               ">=": np.greater_equal, "==": np.equal, "!=": np.not_equal}
        if len(args) > 3 and args[2] in (*ops, "<>"):
            b1 = cmd.to_int(args[3])
            if args[2] == "<>":
                if len(args) != 5:
                    raise cmd.error("Illegal group command")
                b2 = cmd.to_int(args[4])
                mask |= (attr >= b1) & (attr <= b2)
            else:
                if len(args) != 4:
                    raise cmd.error("Illegal group command")
                mask |= ops[args[2]](attr, b1)
        else:
            for word in args[2:]:
                # src/group.cpp: atoi of each field; strtok(":") skips empty fields
                fields = [f for f in word.split(":") if f]
                if ":" in word and len(fields) < 2:
                    raise cmd.unsupported(f"the range {word!r} has no end: LIGGGHTS reads it "
                                          "from a null pointer (atoi(NULL)) and crashes")
                nums = [atoi(f) for f in fields] if ":" in word else [atoi(word)]
                start, stop = nums[0], nums[1] if len(nums) > 1 else nums[0]
                delta = nums[2] if len(nums) > 2 else 1
                if delta == 0:
                    raise cmd.error("Illegal group command: zero stride")
                mask |= (attr >= start) & (attr <= stop) & ((attr - start) % delta == 0)
    elif style == "variable":
        if len(args) != 3 or args[2] not in runner.variables:
            raise cmd.error("Variable name for group does not exist")
        if runner.variables.style(args[2]) != "atom":
            raise cmd.error("Variable for group is invalid style")
        mask |= np.asarray(runner.variables.evaluate(args[2], runner)) != 0.0
    elif style in ("union", "subtract", "intersect"):
        others = [runner.group_mask(cmd, g) for g in args[2:]]
        if not others or (style != "union" and len(others) < 2):
            raise cmd.error("Illegal group command")
        if style == "union":
            for o in others:
                mask |= o
        elif style == "subtract":
            mask |= others[0]
            for o in others[1:]:
                mask &= ~o
        else:
            both = np.logical_and.reduce(others)
            mask |= both
    else:
        raise cmd.unsupported(f"group style {style!r} is {SUBSET}")
    runner.groups[name] = mask
    runner.message(f"{int(mask.sum())} atoms in group {name}")


def set_values(runner: ScriptRunner, cmd: Command) -> None:
    """``set atom|type|group|region ID keyword value ...`` (the ``set`` command)."""
    runner.need_box(cmd, "Set")
    if runner.p.n == 0:
        raise cmd.error("Set command with no atoms existing")
    args = cmd.args
    if len(args) < 3:
        raise cmd.error("Illegal set command")
    sel = np.flatnonzero(_selection(runner, cmd, args[0], args[1]))
    p = runner.p
    runner.message("Setting atom values ...")
    i = 2
    vectors = {"x": (p.x, 0), "y": (p.x, 1), "z": (p.x, 2), "vx": (p.v, 0), "vy": (p.v, 1),
               "vz": (p.v, 2), "omegax": (p.omega, 0), "omegay": (p.omega, 1),
               "omegaz": (p.omega, 2)}
    while i < len(args):
        key = args[i]
        if key in ("dipole/random", "quat/random"):  # granular atoms have neither
            words = 2 if key == "dipole/random" else 1
            if i + words >= len(args):
                raise cmd.error("Illegal set command")
            cmd.to_int(args[i + 1])
            if words == 2:
                cmd.to_float(args[i + 2])
            raise cmd.error("Cannot set this attribute for this atom style")
        if key == "type/fraction":
            _type_fraction(runner, cmd, sel, args[i + 1:i + 4])
            i += 4
            continue
        if key not in (*vectors, "type", "mass", "diameter", "density"):
            raise cmd.unsupported(f"set keyword {key!r} is {SUBSET}")
        if i + 1 >= len(args):
            raise cmd.error("Illegal set command")
        word = args[i + 1]
        if word.startswith("v_"):
            name = word[2:]
            if name not in runner.variables:
                raise cmd.error("Variable name for set command does not exist")
            if runner.variables.style(name) != "atom":
                raise cmd.error("Variable for set command is invalid style")
            value = np.asarray(runner.variables.evaluate(name, runner), dtype=np.float64)[sel]
        else:
            if key == "type":
                value = np.full(sel.size, float(cmd.to_int(word)))
            else:
                value = np.full(sel.size, cmd.to_float(word))
            if key == "diameter" and value.size and value[0] < 0.0:
                raise cmd.error("Invalid diameter in set command")
            if key == "density" and value.size and value[0] <= 0.0:
                raise cmd.error("Invalid density in set command")
        if key in vectors:
            arr, row = vectors[key]
            arr[row, sel] = value
        elif key == "type":
            ivalue = value.astype(np.int64)  # static_cast<int>
            if np.any((ivalue <= 0) | (ivalue > runner.ntypes)):
                raise cmd.error("Invalid value in set command")
            p.type[sel] = ivalue
        elif key == "mass":
            if np.any(value <= 0.0):
                raise cmd.error("Invalid mass in set command")
            p.mass[sel] = value
        elif key == "diameter":
            if np.any(value < 0.0):
                raise cmd.error("Invalid diameter in set command")
            r = 0.5 * value
            p.radius[sel] = r
            rho = runner.density[sel]
            upd = rho > 0.0
            p.mass[sel[upd]] = mass_from_density(r, rho, runner.dimension)[upd]
        else:  # density
            if np.any(value <= 0.0):
                raise cmd.error("Invalid density in set command")
            runner.density[sel] = value
            r = p.radius[sel]
            rho = runner.density[sel]
            upd = r > 0.0
            p.mass[sel[upd]] = mass_from_density(r, rho, runner.dimension)[upd]
        runner.message(f"  {sel.size} settings made for {key}")
        i += 2
    runner.index_of = None


def _type_fraction(runner: ScriptRunner, cmd: Command, sel: np.ndarray,
                   words: tuple[str, ...]) -> None:
    """``type/fraction T F SEED``: each selected atom becomes type T if its own draw, from the
    Park-Miller generator re-seeded by SEED and the atom's position, is at most F
    (``Set::setrandom``)."""
    if len(words) < 3:
        raise cmd.error("Illegal set command")
    newtype, fraction, seed = cmd.to_int(words[0]), cmd.to_float(words[1]), cmd.to_int(words[2])
    if not 0 < newtype <= runner.ntypes or not 0.0 <= fraction <= 1.0:
        raise cmd.error("Invalid value in set command")
    if seed <= 0:
        raise cmd.error("Invalid random number seed in set command")
    runner.need_state("set type/fraction")
    park = ParkMiller(12345787)  # LIGGGHTS' placeholder seed, reset for every atom
    x, count = runner.p.x, 0
    for i in sel.tolist():
        park.reset_from(seed, (float(x[0, i]), float(x[1, i]), float(x[2, i])))
        if park.uniform() <= fraction:
            runner.p.type[i] = newtype
            count += 1
    runner.message(f"  {count} settings made for type/fraction")


def _selection(runner: ScriptRunner, cmd: Command, style: str, ident: str) -> np.ndarray:
    """The atoms (boolean mask) that ``set STYLE ID`` selects."""
    p = runner.p
    if style == "atom":
        lo, hi = type_bounds(ident, 2**31 - 1)
        return (p.id >= lo) & (p.id <= hi)
    if style == "type":
        lo, hi = type_bounds(ident, runner.ntypes)
        return (p.type >= lo) & (p.type <= hi)
    if style == "group":
        if ident not in runner.groups:
            raise cmd.error("Could not find set group ID")
        return runner.groups[ident].copy()
    if style == "region":
        if ident not in runner.regions:
            raise cmd.error("Set region ID does not exist")
        runner.need_state(f"set region {ident}")
        return runner.regions[ident].match(p.x)
    raise cmd.error("Illegal set command")


COMMANDS: dict[str, Handler] = {"group": group, "set": set_values}
