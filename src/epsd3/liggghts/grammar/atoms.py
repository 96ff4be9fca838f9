"""Judges of the box, the lattice, atoms and groups.

``create_box``, ``lattice``, ``create_atoms``, ``read_data`` (its words; the file is read by
the runner), ``mass``, ``set``, ``group``, ``velocity``, ``displace_atoms`` and
``delete_atoms``, as ``src/create_box.cpp``, ``lattice.cpp``, ``create_atoms.cpp``,
``set.cpp``, ``group.cpp``, ``velocity.cpp``... of LIGGGHTS 3.8.0 read them. Type upper bounds,
regions and group IDs are state, judged by the dry run.
"""

from __future__ import annotations

from epsd3.lexer import Command
from epsd3.liggghts.grammar.seeds import random_seed
from epsd3.liggghts.grammar.words import (
    STATE,
    YES_NO,
    Judge,
    Word,
    World,
    at_least,
    exact,
    float_or_variable,
    illegal_text,
    inumeric,
    judge_word,
    numeric,
    options,
    refusal,
)

__all__ = ["JUDGES"]


def _create_box(cmd: Command, world: World) -> bool:
    """``create_box N region``: N with inumeric; words after the region are ignored except
    ``bonds``, which moved to ``atom_style bond/gran``."""
    at_least(cmd, 1, "Illegal create_box command")
    inumeric(cmd, cmd.args[0])
    if len(cmd.args) > 2 and cmd.args[2] == "bonds":
        raise refusal(cmd, "Illegal create_box command, 'bonds' keyword moved to atom_style "
                           "bond/gran command")
    return True


_LATTICES_2D = frozenset({"sq", "sq2", "hex"})


_LATTICES_3D = frozenset({"sc", "bcc", "fcc", "hcp", "diamond"})


def _unit_fractions(cmd: Command, words: tuple[str, ...], illegal: str) -> list[float]:
    """Three numeric words in [0, 1)."""
    values = [numeric(cmd, w) for w in words]
    if any(not 0.0 <= v < 1.0 for v in values):
        raise refusal(cmd, illegal)
    return values


def _cross(a: list[float], b: list[float]) -> list[float]:
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _dot(a: list[float], b: list[float]) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _lattice(cmd: Command, world: World) -> bool:
    """``lattice style scale [origin|orient|spacing|a1|a2|a3|basis ...]`` (``Lattice``)."""
    illegal = illegal_text(cmd, 1)
    args = cmd.args
    style = args[0]
    if style not in _LATTICES_2D | _LATTICES_3D | {"none", "custom"}:
        raise refusal(cmd, illegal)
    if style == "none":
        exact(cmd, ("f",), illegal, first=1)
        if numeric(cmd, args[1]) <= 0.0:
            raise refusal(cmd, illegal)
        return True
    if style in (_LATTICES_3D if world.dimension == 2 else _LATTICES_2D):
        raise refusal(cmd, "Lattice style incompatible with simulation dimension")
    at_least(cmd, 2, illegal)
    if numeric(cmd, args[1]) <= 0.0:
        raise refusal(cmd, illegal)
    custom = style == "custom"
    nbasis = 0 if custom else 1
    origin = [0.0, 0.0, 0.0]
    orient = {"x": [1, 0, 0], "y": [0, 1, 0], "z": [0, 0, 1]}
    cell = {"a1": [1.0, 0.0, 0.0], "a2": [0.0, 1.0, 0.0], "a3": [0.0, 0.0, 1.0]}
    spacing: list[float] = []
    i = 2
    while i < len(args):
        key = args[i]
        width = 5 if key == "orient" else 4
        if key not in ("origin", "orient", "spacing", "a1", "a2", "a3", "basis"):
            raise refusal(cmd, illegal)
        at_least(cmd, i + width, illegal)
        words = args[i + 1:i + width]
        if key in ("a1", "a2", "a3", "basis") and not custom:
            raise refusal(cmd, "Invalid option in lattice command for non-custom style")
        if key == "origin":
            origin = _unit_fractions(cmd, words, illegal)
        elif key == "orient":
            judge_word(cmd, frozenset(orient), words[0], illegal)
            orient[words[0]] = [inumeric(cmd, w) for w in words[1:]]
        elif key == "spacing":
            spacing = [numeric(cmd, w) for w in words]
        elif key == "basis":
            _unit_fractions(cmd, words, illegal)
            nbasis += 1
        else:
            cell[key] = [numeric(cmd, w) for w in words]
        i += width
    x, y, z = orient["x"], orient["y"], orient["z"]
    a1, a2, a3 = cell["a1"], cell["a2"], cell["a3"]
    if nbasis == 0:
        raise refusal(cmd, "No basis atoms in lattice")
    if _dot(x, y) or _dot(y, z) or _dot(x, z):
        raise refusal(cmd, "Lattice orient vectors are not orthogonal")
    if _dot(_cross(x, y), z) <= 0:
        raise refusal(cmd, "Lattice orient vectors are not right-handed")
    if any(_dot(v, v) == 0.0 for v in (_cross(a1, a2), _cross(a2, a3), _cross(a1, a3))):
        raise refusal(cmd, "Lattice primitive vectors are collinear")
    if world.dimension == 2 and (origin[2] != 0.0 or x[2] or y[2] or z[0] or z[1]
                           or a1[2] != 0.0 or a2[2] != 0.0 or a3[0] != 0.0 or a3[1] != 0.0):
        raise refusal(cmd, "Lattice settings are not compatible with 2d simulation")
    if spacing and min(spacing) <= 0.0:
        raise refusal(cmd, "Lattice spacings are invalid")
    return True


def _create_atoms(cmd: Command, world: World) -> bool:
    """``create_atoms type box|region ID|single x y z|random N seed region [keywords]``.

    The type's upper bound, the region, the lattice and the basis count are state.
    """
    illegal = illegal_text(cmd, 2)
    args = cmd.args
    if inumeric(cmd, args[0]) <= 0:
        raise refusal(cmd, "Invalid atom type in create_atoms command")
    style = args[1]
    first = {"box": 2, "region": 3, "single": 5, "random": 5}.get(style)
    if first is None:
        raise refusal(cmd, illegal)
    at_least(cmd, first, illegal)
    if style == "single":
        for word in args[2:5]:
            numeric(cmd, word)
    random_count = inumeric(cmd, args[2]) if style == "random" else 0
    all_in = False
    i = first
    while i < len(args):
        key = args[i]
        if key == "basis":
            at_least(cmd, i + 3, illegal)
            if inumeric(cmd, args[i + 1]) <= 0 or inumeric(cmd, args[i + 2]) <= 0:
                raise refusal(cmd, "Invalid basis setting in create_atoms command")
            i += 3
            continue
        if key not in ("remap", "all_in", "units"):
            raise refusal(cmd, illegal)
        at_least(cmd, i + 2, illegal)
        if key == "remap":
            judge_word(cmd, YES_NO, args[i + 1], illegal)
        elif key == "units":
            judge_word(cmd, frozenset({"box", "lattice"}), args[i + 1], illegal)
        else:
            all_in = True
            if numeric(cmd, args[i + 1]) <= 0.0:
                raise refusal(cmd, "Illegal create_atoms command, 'all_in' > 0 required")
        i += 2
    if random_count < 0:
        raise refusal(cmd, illegal)
    if all_in and style != "region":
        raise refusal(cmd, "Illegal create_atoms command, 'all_in' can only be used together "
                           "with region")
    if style == "random":
        random_seed(cmd, args[2])  # the 3.8.0 release seeds with the count word, not the seed word
    return True


def _read_data(cmd: Command, world: World) -> bool:
    """``read_data file [add] [fix ID header section]...``; the file is read elsewhere."""
    illegal = illegal_text(cmd, 1)
    args = cmd.args
    i = 1
    while i < len(args):
        if args[i] == "fix":
            at_least(cmd, i + 4, illegal)
            i += 4
        elif args[i] == "add":
            i += 1
        else:
            raise refusal(cmd, illegal)
    return True


def _mass(cmd: Command, world: World) -> bool:
    """``mass I value``: per-type masses, which granular and sphere atoms do not have."""
    exact(cmd, ("s", "s"), "Illegal mass command")
    if world.atom_style in ("granular", "sphere"):
        raise refusal(cmd, "Cannot set mass for this atom style")
    return False  # the type range and the value are judged against the atom style's types


#: ``set`` keywords judged here (one numeric value each), and the others LIGGGHTS knows.
_SET_REAL = frozenset({"x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz", "mass",
                       "diameter", "density"})


_SET_OTHER = frozenset({
    "type/fraction", "mol", "inertiax", "inertiay", "inertiaz", "charge", "shape", "blockiness",
    "roundness", "aspect_ratio", "length", "dipole", "dipole/random", "quat", "quat_direct",
    "quat/random", "theta", "angmom", "volume", "image", "bond", "angle", "dihedral", "improper",
    "meso_e", "meso_cv", "meso_rho", "smd/mass/density", "smd/contact/radius", "add", "until",
    "sphkernel",
})


def _set(cmd: Command, world: World) -> bool | str:
    """``set atom|mol|type|group|region ID keyword value ...``.

    ``type``, positions, velocities, spins, ``mass``, ``diameter`` (>= 0), ``density``
    (> 0) and ``type/fraction`` are judged; a ``v_`` value (its variable and values) and the
    new type's bound are state (:data:`STATE`); any other keyword gives False.
    """
    illegal = illegal_text(cmd, 3)
    args = cmd.args
    judge_word(cmd, frozenset({"atom", "mol", "type", "group", "region"}), args[0], illegal)
    judged = True
    i = 2
    while i < len(args):
        key = args[i]
        if key == "type/fraction":
            at_least(cmd, i + 4, illegal)
            newtype, fraction = inumeric(cmd, args[i + 1]), numeric(cmd, args[i + 2])
            inumeric(cmd, args[i + 3])
            if newtype <= 0 or not 0.0 <= fraction <= 1.0:
                raise refusal(cmd, "Invalid value in set command")
            judged = STATE  # the type's bound, then the seed (> 0), are checked by the runner
            i += 4
            continue
        if key in _SET_OTHER or key.startswith(("i_", "d_", "property/atom")):
            return False
        if key != "type" and key not in _SET_REAL:
            raise refusal(cmd, illegal)
        at_least(cmd, i + 2, illegal)
        value = args[i + 1]
        if value.startswith("v_"):
            judged = STATE
        elif key == "type":
            inumeric(cmd, value)
        else:
            number = numeric(cmd, value)
            if key == "diameter" and number < 0.0:
                raise refusal(cmd, "Invalid diameter in set command")
            if key == "density" and number <= 0.0:
                raise refusal(cmd, "Invalid density in set command")
        i += 2
    return judged


_GROUP_CONDITIONS = frozenset({"<", ">", "<=", ">=", "<>"})


def _group(cmd: Command, world: World) -> bool:
    """``group ID region|type|molecule|id|variable|subtract|union|intersect|delete|
    initialize ...`` (``Group::assign``); the IDs it names are state."""
    illegal = illegal_text(cmd, 2)
    args = cmd.args
    style = args[1]
    if style == "delete":
        return True
    if style == "region":
        exact(cmd, ("s",), illegal, first=2)
    elif style in ("type", "molecule", "id"):
        at_least(cmd, 3, illegal)
        if len(args) > 3 and args[2] in _GROUP_CONDITIONS:
            inumeric(cmd, args[3])
            if len(args) != (5 if args[2] == "<>" else 4):
                raise refusal(cmd, illegal)
            if args[2] == "<>":
                inumeric(cmd, args[4])
        # otherwise a list of values and ranges a:b[:c], read with atoi: anything goes
    elif style in ("subtract", "intersect"):
        at_least(cmd, 4, illegal)
    elif style == "union":
        at_least(cmd, 3, illegal)
    elif style == "initialize":
        exact(cmd, (), illegal, first=2)
    elif style != "variable":
        raise refusal(cmd, illegal)
    return True


_VELOCITY_OPTIONS: dict[str, tuple[Word, ...]] = {
    "dist": (frozenset({"uniform", "gaussian"}),), "sum": (YES_NO,), "mom": (YES_NO,),
    "rot": (YES_NO,), "loop": (frozenset({"all", "local", "geom"}),), "rigid": ("s",),
    "units": (frozenset({"box", "lattice"}),),
}


def _velocity(cmd: Command, world: World) -> bool:
    """``velocity group set vx vy vz [options]`` or ``velocity group zero linear|angular``.

    3.8.0 has no ``create``; ``setAngular`` is not modelled (False).
    """
    illegal = illegal_text(cmd, 2)
    args = cmd.args
    style = args[1]
    first = {"set": 5, "setAngular": 5, "ramp": 8, "zero": 3}.get(style)
    if first is None:
        raise refusal(cmd, illegal)
    if first > len(args):
        raise refusal(cmd, illegal)  # options() is called with a negative count
    options(cmd, first, _VELOCITY_OPTIONS, illegal)
    if style == "zero":
        if args[2] not in ("linear", "angular", "angularIndividual"):
            raise refusal(cmd, illegal)
        return True
    if style == "ramp":
        if args[2] not in ("vx", "vy", "vz"):
            raise refusal(cmd, illegal)
        if args[2] == "vz" and world.dimension == 2:
            raise refusal(cmd, "Velocity ramp in z for a 2d problem")
        for word in args[3:5]:
            numeric(cmd, word)
        if args[5] not in ("x", "y", "z"):
            raise refusal(cmd, illegal)
        for word in args[6:8]:
            numeric(cmd, word)
        return True
    if style != "set":
        return False
    for word in args[2:5]:
        if word != "NULL":
            float_or_variable(cmd, word)
    if world.dimension == 2 and args[4].startswith("v_"):
        raise refusal(cmd, "Cannot set variable z velocity for 2d simulation")
    if world.dimension == 2 and args[4] != "NULL" and numeric(cmd, args[4]) != 0.0:
        raise refusal(cmd, "Cannot set non-zero z velocity for 2d simulation")
    return True


def _displace_atoms(cmd: Command, world: World) -> bool:
    """``displace_atoms group move dx dy dz | ramp D lo hi C clo chi | random dx dy dz seed |
    rotate Px Py Pz Rx Ry Rz theta [units box|lattice]``."""
    illegal = illegal_text(cmd, 2)
    args = cmd.args
    first = {"move": 5, "ramp": 8, "random": 6, "rotate": 9}.get(args[1])
    if first is None or first > len(args):
        raise refusal(cmd, illegal)
    options(cmd, first, {"units": (frozenset({"box", "lattice"}),)}, illegal)
    if args[1] == "ramp":
        for k, word in ((2, args[2]), (5, args[5])):
            if word not in ("x", "y", "z"):
                raise refusal(cmd, "Illegal displace_atoms ramp command")
            for value in args[k + 1:k + 3]:
                numeric(cmd, value)
        return True
    for word in args[2:first]:
        numeric(cmd, word)
    if args[1] == "random":
        random_seed(cmd, args[5])
    if args[1] == "rotate":
        axis = [numeric(cmd, w) for w in args[5:8]]
        if world.dimension == 2 and (axis[0] != 0.0 or axis[1] != 0.0):
            raise refusal(cmd, "Invalid displace_atoms rotate axis for 2d")
        if axis == [0.0, 0.0, 0.0]:
            raise refusal(cmd, "Zero length rotation vector with displace_atoms")
    return True


def _delete_atoms(cmd: Command, world: World) -> bool:
    """``delete_atoms group|region ID | porosity ID F SEED [compress yes|no] [mol yes|no]``;
    overlap (its cutoff against the neighbor cutoff) gives False."""
    illegal = illegal_text(cmd, 1)
    args = cmd.args
    if args[0] == "overlap":
        return False
    if args[0] == "porosity":
        at_least(cmd, 4, illegal)
        numeric(cmd, args[2])
        random_seed(cmd, args[3])
        options(cmd, 4, {"compress": (YES_NO,), "mol": (YES_NO,)}, illegal)
        return True
    if args[0] not in ("group", "region"):
        raise refusal(cmd, illegal)
    at_least(cmd, 2, illegal)
    options(cmd, 2, {"compress": (YES_NO,), "mol": (YES_NO,)}, illegal)
    return True


#: The judges of the box, lattice, atom and group commands.
JUDGES: tuple[Judge, ...] = (
    Judge("", ("create_box",), _create_box),
    Judge("", ("lattice",), _lattice),
    Judge("", ("create_atoms",), _create_atoms),
    Judge("", ("read_data",), _read_data),
    Judge("", ("mass",), _mass),
    Judge("", ("set",), _set),
    Judge("", ("group",), _group),
    Judge("", ("velocity",), _velocity),
    Judge("", ("displace_atoms",), _displace_atoms),
    Judge("", ("delete_atoms",), _delete_atoms),
)
