"""Judges of ``dump``, its styles and ``dump_modify``.

``dump ID group style N file ...`` (``Output::add_dump``), the columns of ``custom``,
``local``, ``custom/vtk`` (and the file names of ``custom/vtk`` and ``atom/vtk``) and
``mesh/stl``, and the ``dump_modify`` keywords every dump style
reads (``src/dump.cpp``). Columns that name computes, fixes or per-style atom properties are
state (:data:`~epsd3.liggghts.grammar.words.STATE`) or not modelled.
"""

from __future__ import annotations

from epsd3.lexer import Command
from epsd3.liggghts.dump_vtk import vtk_file_type
from epsd3.liggghts.grammar.words import (
    STATE,
    YES_NO,
    Judge,
    Word,
    World,
    allocated,
    at_least,
    illegal_text,
    inumeric,
    judge_word,
    positive_int,
    refusal,
    styled,
)

__all__ = ["JUDGES"]


def _dump(cmd: Command, world: World) -> bool:
    """``dump ID group style N file args`` (``Output::add_dump``)."""
    if len(cmd.args) < 5:
        raise refusal(cmd, "Illegal dump command")
    if inumeric(cmd, cmd.args[3]) <= 0:
        raise refusal(cmd, "Invalid dump frequency")
    return styled(cmd, world, "dump", cmd.args[2], "Invalid dump style")


#: ``dump custom`` columns any atom style has.
_DUMP_ALWAYS = frozenset({
    "id", "type", "element", "mass", "x", "y", "z", "xs", "ys", "zs", "xu", "yu", "zu", "xsu",
    "ysu", "zsu", "ix", "iy", "iz", "vx", "vy", "vz", "fx", "fy", "fz",
})


#: Columns that need an atom property (refused as "Dumping an atom property/quantity that
#: isn't allocated" by atom styles without it): which style is in force is state.
_DUMP_ALLOCATED = frozenset({
    "mol", "id_multisphere", "q", "density", "p", "rho", "mu", "mux", "muy", "muz", "radius",
    "diameter", "omegax", "omegay", "omegaz", "angmomx", "angmomy", "angmomz", "tqx", "tqy",
    "tqz", "spin", "eradius", "ervel", "erforce", "shapex", "shapey", "shapez", "roundness1",
    "roundness2", "blockiness1", "blockiness2", "inertiax", "inertiay", "inertiaz", "quat1",
    "quat2", "quat3", "quat4",
})


def _dump_custom(cmd: Command, world: World) -> bool:
    """``dump ID group custom N file columns``: every column a known attribute.

    ``c_``/``f_``/``v_`` columns depend on what they name, per-style properties on the atom
    style (judged for granular and sphere): False where not known.
    """
    columns = cmd.args[5:]
    if not columns:
        raise refusal(cmd, "No dump custom arguments specified")
    known = _DUMP_ALWAYS | _DUMP_ALLOCATED
    if any(c not in known and not c.startswith(("c_", "f_", "v_")) for c in columns):
        raise refusal(cmd, "Invalid attribute in dump custom command")
    plain = [c for c in columns if not c.startswith(("c_", "v_"))]
    if not all(c in _DUMP_ALWAYS | allocated(world) for c in plain):
        return False
    return STATE if len(plain) < len(columns) else True


def _dump_local(cmd: Command, world: World) -> bool:
    """``dump ID group local N file index|c_ID|f_ID ...``; the computes are state (STATE)."""
    columns = cmd.args[5:]
    if not columns:
        raise refusal(cmd, "No dump local arguments specified")
    if any(c != "index" and not c.startswith(("c_", "f_")) for c in columns):
        raise refusal(cmd, "Invalid attribute in dump local command")
    if all(c == "index" for c in columns):
        raise refusal(cmd, "Dump local attributes contain no compute or fix")
    return False if any(c.startswith("f_") for c in columns) else STATE


def _vtk_file(cmd: Command) -> None:
    """The file name of a VTK dump, as ``DumpVTK::identify_file_type`` judges it."""
    try:
        vtk_file_type(cmd.args[2], cmd.args[4])
    except ValueError as exc:
        raise refusal(cmd, str(exc)) from None


def _dump_custom_vtk(cmd: Command, world: World) -> bool | str:
    """``dump ID group custom/vtk N file [particle_properties] columns``
    (``DumpCustomVTK``, ``DumpParticle::parse_parameters``): the file extension, then the
    columns as ``dump custom``'s where known; others are not modelled (False)."""
    if len(cmd.args) == 5:
        raise refusal(cmd, "No dump custom/vtk arguments specified")
    _vtk_file(cmd)
    columns = cmd.args[5:]
    if columns[0] == "particle_properties":
        columns = columns[1:]
    plain = [c for c in columns if not c.startswith(("c_", "v_"))]
    if not all(c in _DUMP_ALWAYS | allocated(world) for c in plain):
        return False
    return STATE if len(plain) < len(columns) else True


def _dump_atom_vtk(cmd: Command, world: World) -> bool:
    """``dump ID group atom/vtk N file`` (``DumpATOMVTK``): no other words."""
    if len(cmd.args) != 5:
        raise refusal(cmd, "Illegal dump command")
    _vtk_file(cmd)
    return True


def _dump_mesh_stl(cmd: Command, world: World) -> bool | str:
    """``dump ID group mesh/stl N file [binary*] [region ID] [all|local|ghost] [mesh IDs]``.

    Any other word must name a ``fix mesh/surface`` or a ``region mesh/tet``: state.
    """
    args = cmd.args
    i = 5
    while i < len(args):
        if args[i] == "region":
            if len(args) < i + 2:
                raise refusal(cmd, "Illegal dump mesh/stl command, not enough arguments")
            i += 2
        else:
            i += 1
    return STATE


def _dump_mesh_vtk(cmd: Command, world: World) -> bool | str:
    """``dump ID group mesh/vtk N file [output face|interpolate|original] [mesh IDs] fields``
    (``DumpMeshVTK``): which words are meshes is state, which the dry run follows."""
    return STATE


def _positive_or_variable(cmd: Command, word: str) -> None:
    """``dump_modify every``: ``v_name`` or an inumeric > 0."""
    if not word.startswith("v_"):
        positive_int(cmd, word, "Illegal dump_modify command")


def _non_negative(cmd: Command, word: str) -> None:
    """``dump_modify pad``: an inumeric >= 0."""
    positive_int(cmd, word, "Illegal dump_modify command", 0)


_DUMP_MODIFY: dict[str, tuple[Word, ...]] = {
    "append": (YES_NO,), "first": (YES_NO,), "flush": (YES_NO,),
    "every": (_positive_or_variable,), "pad": (_non_negative,),
}


def _dump_modify(cmd: Command, world: World) -> bool:
    """``dump_modify ID keyword value ...``: the keywords every dump style reads, and sort.

    Other keywords go to the dump style's own parser (which style the ID has is state):
    False from the first of them on, as for ``format`` (its fields must match the columns).
    """
    illegal = illegal_text(cmd, 1)
    args = cmd.args
    if len(args) == 1:
        raise refusal(cmd, illegal)
    judged = True
    i = 1
    while i < len(args):
        key = args[i]
        if key == "sort":  # read by the sort buffer after the dump style declines it
            if i + 2 > len(args):
                raise refusal(cmd, "Illegal sort buffer command")
            if args[i + 1] not in ("off", "id") and inumeric(cmd, args[i + 1]) == 0:
                raise refusal(cmd, illegal)
        elif key == "format":
            at_least(cmd, i + 2, illegal)
            judged = judged and STATE  # one field per dump column: the dump's columns
        elif key in _DUMP_MODIFY:
            at_least(cmd, i + 2, illegal)
            judge_word(cmd, _DUMP_MODIFY[key][0], args[i + 1], illegal)
        else:
            return False
        i += 2
    return judged


def _write_dump(cmd: Command, world: World) -> bool | str:
    """``write_dump group style file args [modify keywords]`` (``WriteDump::command``): the
    dump ``WRITE_DUMP group style 0 file args`` judged by its style, then the keywords after
    ``modify`` as ``dump_modify``'s."""
    if len(cmd.args) < 3:
        raise refusal(cmd, "Illegal write_dump command")
    args = cmd.args
    k = args.index("modify") if "modify" in args else len(args)
    dump = Command("dump", ("WRITE_DUMP", args[0], args[1], "0", *args[2:k]), cmd.line,
                   cmd.text, cmd.path)
    judged = styled(dump, world, "dump", args[1], "Invalid dump style")
    if k < len(args) and judged:
        judged = _dump_modify(Command("dump_modify", ("WRITE_DUMP", *args[k + 1:]), cmd.line,
                                      cmd.text, cmd.path), world) and judged
    return judged


#: The judges of ``dump``, its styles and ``dump_modify``.
JUDGES: tuple[Judge, ...] = (
    Judge("", ("dump",), _dump),
    Judge("dump", ("custom",), _dump_custom),
    Judge("dump", ("local",), _dump_local),
    Judge("dump", ("custom/vtk",), _dump_custom_vtk),
    Judge("dump", ("atom/vtk",), _dump_atom_vtk),
    Judge("dump", ("mesh/stl", "stl"), _dump_mesh_stl),
    Judge("dump", ("mesh/vtk", "mesh/gran/VTK"), _dump_mesh_vtk),
    Judge("", ("dump_modify",), _dump_modify),
    Judge("", ("write_dump",), _write_dump),
)
