"""Judges of ``compute`` and its styles.

``compute ID group style ...`` (``Modify::add_compute``, the ID checked by
``Compute::Compute``, which also reads ``update_on_run_end``), and the styles epsd3 models:
``ke``, ``erotate/sphere``, ``temp``, ``contact/atom``, ``pair/gran/local``,
``wall/gran/local``, ``property/atom`` and ``reduce``; and ``compute_modify``.
"""

from __future__ import annotations

from epsd3.cnumber import atoi
from epsd3.lexer import Command
from epsd3.liggghts.grammar.words import (
    STATE,
    YES_NO,
    Judge,
    World,
    allocated,
    illegal_text,
    refusal,
    styled,
)

__all__ = ["JUDGES"]


def _compute(cmd: Command, world: World) -> bool:
    """``compute ID group style args`` (``Modify::add_compute``)."""
    if len(cmd.args) < 3:
        raise refusal(cmd, "Illegal compute command")
    return styled(cmd, world, "compute", cmd.args[2], "Invalid compute style", "Compute")


def _compute_words(cmd: Command) -> int:
    """Index of a compute's own words: ``Compute::Compute`` first reads an optional
    ``update_on_run_end yes|no`` after the style."""
    args = cmd.args
    if len(args) >= 4 and args[3] == "update_on_run_end":
        if len(args) < 5:
            raise refusal(cmd, "Not enough arguments for keyword 'update_on_run_end'")
        if args[4] not in YES_NO:
            raise refusal(cmd, "Value for keyword 'update_on_run_end' must be either 'yes' or "
                               "'no'")
        return 5
    return 3


def _compute_energy(cmd: Command, world: World) -> bool:
    """``compute ID group ke|erotate/sphere [halfstep]``."""
    first = _compute_words(cmd)
    words = cmd.args[first:]
    style = cmd.args[2]
    if len(words) > 1:
        raise refusal(cmd, f"Illegal compute {style} command")
    if words and words[0] != "halfstep":
        raise refusal(cmd, f"Illegal compute {style} option")
    return True


def _compute_contact_atom(cmd: Command, world: World) -> bool:
    """``compute ID group contact/atom [skin d]`` (d read with atof; later words ignored)."""
    words = cmd.args[_compute_words(cmd):]
    if words:
        if len(words) < 2:
            raise refusal(cmd, "Illegal compute contact/atom command")
        if words[0] != "skin":
            raise refusal(cmd, "Illegal compute contact/atom command, expecting keyword 'skin'")
    return True


_GRAN_LOCAL = frozenset({
    "pos", "vel", "id", "force", "force_normal", "force_tangential", "torque", "torque_normal",
    "torque_tangential", "history", "contactArea", "delta", "heatFlux", "contactPoint", "ms_id",
    "verbose",
})


def _compute_gran_local(cmd: Command, world: World) -> bool:
    """``compute ID group pair/gran/local|wall/gran/local [columns]``.

    Defining it after the first run is refused (state); wall/gran/local also needs an
    earlier mesh ``fix wall/gran``, so it gives False.
    """
    for word in cmd.args[_compute_words(cmd):]:
        if word == "extraSurfDistance":
            raise refusal(cmd, "this keyword is deprecated; neighbor->contactDistanceFactor is "
                               "now used directly")
        if word not in _GRAN_LOCAL:
            raise refusal(cmd, f"Compute {cmd.args[2]} (id {cmd.args[0]}): "
                               "illegal/unrecognized keyword")
    return cmd.args[2] == "pair/gran/local"


_PROPERTY_ATOM_ALWAYS = frozenset({
    "id", "type", "mass", "x", "y", "z", "xs", "ys", "zs", "xu", "yu", "zu", "ix", "iy", "iz",
    "vx", "vy", "vz", "fx", "fy", "fz",
})


#: Keywords that need an atom property (or a custom vector) of the atom style: state.
_PROPERTY_ATOM_ALLOCATED = frozenset({
    "mol", "volume", "eqradius", "q", "mux", "muy", "muz", "mu", "radius", "diameter",
    "omegax", "omegay", "omegaz", "angmomx", "angmomy", "angmomz", "shapex", "shapey", "shapez",
    "quatw", "quati", "quatj", "quatk", "tqx", "tqy", "tqz", "end1x", "end1y", "end1z", "end2x",
    "end2y", "end2z",
})


def _compute_property_atom(cmd: Command, world: World) -> bool:
    """``compute ID group property/atom keywords`` (per-style ones as in ``dump custom``)."""
    words = cmd.args[_compute_words(cmd):]
    if not words:
        raise refusal(cmd, "Illegal compute property/atom command")
    judged = True
    for word in words:
        if word in allocated(world):
            continue
        if word in _PROPERTY_ATOM_ALLOCATED or word.startswith(("i_", "d_")):
            judged = False
        elif word not in _PROPERTY_ATOM_ALWAYS:
            raise refusal(cmd, "Invalid keyword in compute property/atom command")
    return judged


_REDUCE_ATTRIBUTES = frozenset({"x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz"})


def _compute_reduce(cmd: Command, world: World) -> bool:
    """``compute ID group reduce sum|min|max|ave inputs [replace i j]...``.

    Inputs are atom attributes (rho and p need an SPH atom style) or ``c_``/``f_``/``v_``
    names, whose kind is state: False.
    """
    illegal = illegal_text(cmd)
    args = cmd.args
    first = _compute_words(cmd)
    if len(args) < first + 2:
        raise refusal(cmd, illegal)
    mode = args[first]
    if mode not in ("sum", "min", "max", "ave"):
        raise refusal(cmd, illegal)
    i = first + 1
    judged = True
    while i < len(args) and (args[i] in _REDUCE_ATTRIBUTES | {"rho", "p"}
                             or args[i].startswith(("c_", "f_", "v_"))):
        if args[i] not in _REDUCE_ATTRIBUTES:
            judged = judged and (STATE if args[i].startswith(("c_", "v_")) else False)
        i += 1
    count = i - first - 1
    replaced: set[int] = set()
    while i < len(args):
        if args[i] != "replace" or i + 3 > len(args):
            raise refusal(cmd, illegal)
        if mode not in ("min", "max"):
            raise refusal(cmd, "Compute reduce replace requires min or max mode")
        col1, col2 = atoi(args[i + 1]) - 1, atoi(args[i + 2]) - 1
        if not (0 <= col1 < count and 0 <= col2 < count) or col1 == col2:
            raise refusal(cmd, illegal)
        if col1 in replaced or col2 in replaced:
            raise refusal(cmd, "Invalid replace values in compute reduce")
        replaced.add(col1)
        i += 3
    return judged


def _compute_temp(cmd: Command, world: World) -> bool:
    """``compute ID group temp``: no words of its own (``ComputeTemp``)."""
    if cmd.args[_compute_words(cmd):]:
        raise refusal(cmd, "Illegal compute temp command")
    return True


def _compute_modify(cmd: Command, world: World) -> bool | str:
    """``compute_modify ID keyword value ...`` (``Modify::modify_compute``): the ID and then
    the keywords (``Compute::modify_params``) are judged by the dry run, which knows the IDs
    (:func:`epsd3.liggghts.commands.computes.compute_modify`)."""
    if len(cmd.args) < 2:
        raise refusal(cmd, "Illegal compute_modify command")
    return STATE


#: The judges of ``compute`` and its styles.
JUDGES: tuple[Judge, ...] = (
    Judge("", ("compute",), _compute),
    Judge("compute", ("ke", "erotate/sphere"), _compute_energy),
    Judge("compute", ("temp",), _compute_temp),
    Judge("", ("compute_modify",), _compute_modify),
    Judge("compute", ("contact/atom",), _compute_contact_atom),
    Judge("compute", ("pair/gran/local", "wall/gran/local"), _compute_gran_local),
    Judge("compute", ("property/atom",), _compute_property_atom),
    Judge("compute", ("reduce",), _compute_reduce),
)
