"""Dumps: ``dump custom``, ``local``, ``custom/vtk`` and ``atom/vtk`` (the VTK files are
:mod:`epsd3.liggghts.dump_vtk`'s), ``dump_modify`` and ``undump``, and their values.

Mirrors LIGGGHTS 3.8.0's ``src/dump_custom.cpp`` (per-atom columns of atom style granular,
``c_ID`` of ``compute contact/atom`` and atom-style ``v_name``) and ``src/dump_local.cpp``
(``index`` and ``c_ID[N]`` of ``compute pair/gran/local``), as ``Output::add_dump`` and
``Output::modify_dump`` (``src/output.cpp``) take them. The files themselves, their layout,
``dump_modify`` keywords and formats are :class:`epsd3.liggghts.dump.Dump`'s; this module
supplies the column values at a step. :mod:`epsd3.liggghts.commands.run` decides the steps.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from epsd3.errors import ParseError
from epsd3.lexer import Command
from epsd3.liggghts.commands import computes, dump_mesh
from epsd3.liggghts.commands.common import REF, SUBSET, Handler, id_group_style
from epsd3.liggghts.dump import CUSTOM_KEYWORDS, Dump, resolve
from epsd3.liggghts.dump_mesh import MESH_DUMP_STYLES, MeshStlDump, MeshVtkDump
from epsd3.liggghts.dump_vtk import ATOM_VTK_COLUMNS, VtkDump, vtk_file_type

if TYPE_CHECKING:
    from epsd3.liggghts.script import ScriptRunner


#: The dump styles epsd3 writes (the mesh dumps: :mod:`.dump_mesh`).
DUMP_STYLES = ("custom", "local", "custom/vtk", "atom/vtk", *MESH_DUMP_STYLES)


def dump(runner: ScriptRunner, cmd: Command) -> None:
    """``dump ID group custom|local|custom/vtk|atom/vtk N FILE columns``."""
    if len(cmd.args) < 5:
        raise cmd.error("Illegal dump command")
    runner.need_box(cmd, "Dump")
    if cmd.args[0] in runner.dumps:
        raise cmd.error("Reuse of dump ID")
    runner.dumps[cmd.args[0]] = _make_dump(runner, cmd)


def write_dump(runner: ScriptRunner, cmd: Command) -> None:
    """``write_dump group style FILE columns [modify keywords]`` (``WriteDump::command``):
    one snapshot now, of a dump that is gone afterwards."""
    args = cmd.args
    if len(args) < 3:
        raise cmd.error("Illegal write_dump command")
    k = args.index("modify") if "modify" in args else len(args)
    words = ("WRITE_DUMP", args[0], args[1], "0", *args[2:k])
    made = _make_dump(runner, Command("dump", words, cmd.line, cmd.text, cmd.path), every=1)
    if k < len(args):
        made.modify(cmd, args[k + 1:])
    if not runner.dry_run:
        made.open()  # the folders of the name are made, as Dump::Dump makes them
    try:
        write(runner, made, runner.step)
    finally:
        made.close()
    runner.files += [f for f in made.written if f not in runner.files]


def _make_dump(runner: ScriptRunner, cmd: Command, every: int | None = None) -> Dump:
    """The dump of ``dump ID group style N FILE columns`` (``every``: instead of N)."""
    args = cmd.args
    did, group, style = id_group_style(runner, cmd, "Dump")
    if style not in DUMP_STYLES:
        raise cmd.unsupported(f"dump style {style} is {SUBSET} (use {', '.join(DUMP_STYLES)})")
    if every is None:
        every = cmd.to_int(args[3])
        if every <= 0:
            raise cmd.error("Illegal dump command: N must be > 0")
    fname = args[4]
    if style in MESH_DUMP_STYLES:
        return dump_mesh.make_mesh_dump(runner, cmd, MESH_DUMP_STYLES[style], every)
    if style.endswith("/vtk"):
        return _vtk_dump(runner, cmd, style, every)
    if "%" in fname or fname.endswith((".gz", ".bin")):
        raise cmd.unsupported(f"dump file {fname!r}: per-processor, gzipped and binary dumps "
                              f"are {SUBSET}")
    columns = args[5:]
    if not columns:
        raise cmd.error(f"No dump {style} arguments specified")
    ints = []
    for w in columns:
        if style == "custom":
            ints.append(_custom_column(runner, cmd, w))
        else:
            ints.append(_local_column(runner, cmd, w))
    return Dump(did, group, style, every, fname, resolve(runner.folder, fname),
                tuple(columns), tuple(ints))


def _vtk_dump(runner: ScriptRunner, cmd: Command, style: str, every: int) -> VtkDump:
    """``dump ID group custom/vtk N FILE columns`` or ``dump ID group atom/vtk N FILE``."""
    fname = cmd.args[4]
    if style == "atom/vtk":
        if len(cmd.args) != 5:
            raise cmd.error("Illegal dump command")
        columns = ATOM_VTK_COLUMNS
    else:
        if len(cmd.args) == 5:
            raise cmd.error("No dump custom/vtk arguments specified")
        words = cmd.args[5:]
        columns = ("x", "y", "z", *(words[1:] if words[0] == "particle_properties" else words))
    try:
        kind = vtk_file_type(style, fname)
    except ValueError as exc:
        raise cmd.error(str(exc)) from None
    if kind.startswith("parallel"):
        raise cmd.unsupported(f"dump {style} {fname}: a file per MPI rank is {SUBSET} (a "
                              "serial run): use .vtp or .vtu")
    ints = tuple(_custom_column(runner, cmd, w) for w in columns)
    return VtkDump(cmd.args[0], cmd.args[1], style, every, fname,
                   resolve(runner.folder, fname), columns, ints, format=kind)


def _custom_column(runner: ScriptRunner, cmd: Command, w: str) -> bool:
    """Check a ``dump custom`` column; whether it is written as an integer."""
    if w in CUSTOM_KEYWORDS:
        return CUSTOM_KEYWORDS[w]
    m = REF.match(w)
    if m is None:
        raise cmd.unsupported(f"dump custom attribute {w!r} is {SUBSET} or invalid")
    kind, ref, idx = m.groups()
    if kind == "c":
        comp = computes.find(runner, ref)
        if comp is None:
            raise cmd.error("Could not find dump custom compute ID")
        if not computes.style_of(comp).per_atom or idx is not None:
            raise cmd.unsupported("Dump custom compute does not compute per-atom info "
                                  "(epsd3: compute contact/atom)")
    elif kind == "v":
        if ref not in runner.variables:
            raise cmd.error("Could not find dump custom variable name")
        if runner.variables.style(ref) != "atom":
            raise cmd.error("Dump custom variable is not atom-style variable")
    else:
        raise cmd.unsupported("dump custom of fix values is " + SUBSET)
    return False


def _local_column(runner: ScriptRunner, cmd: Command, w: str) -> bool:
    """Check a ``dump local`` column; whether it is written as an integer."""
    if w == "index":
        return True
    m = REF.match(w)
    if m is None or m.group(1) != "c":
        raise cmd.unsupported(f"Invalid attribute in dump local command: {w!r} ({SUBSET} "
                              "unless index or c_ID[N] of compute pair/gran/local)")
    comp = runner.computes.get(m.group(2))
    if comp is None:
        raise cmd.error("Could not find dump local compute ID")
    width = computes.style_of(comp).local_width
    if width is None:
        raise cmd.error("Dump local compute does not compute local info")
    if m.group(3) is None:
        raise cmd.error("Dump local compute does not calculate local vector")
    if not 1 <= int(m.group(3)) <= width(runner, comp):
        raise cmd.error("Dump local compute vector is accessed out-of-range")
    return False


def dump_modify(runner: ScriptRunner, cmd: Command) -> None:
    """``dump_modify ID keywords`` (:meth:`epsd3.liggghts.dump.Dump.modify`)."""
    if len(cmd.args) < 2:
        raise cmd.error("Illegal dump_modify command")
    dump = runner.dumps.get(cmd.args[0])
    if dump is None:
        raise cmd.error("Could not find dump_modify ID")
    dump.modify(cmd, cmd.args[1:])
    if dump.every_variable is not None:
        name = dump.every_variable
        if name not in runner.variables or runner.variables.style(name) != "equal":
            raise cmd.error("Variable name for dump every does not exist or is not "
                            "equal-style")


def undump(runner: ScriptRunner, cmd: Command) -> None:
    """``undump ID``: close the file (it stays in the result's files)."""
    if len(cmd.args) != 1 or cmd.args[0] not in runner.dumps:
        raise cmd.error("Could not find undump ID")
    dump = runner.dumps.pop(cmd.args[0])
    dump.close()
    runner.files += [f for f in dump.written if f not in runner.files]


def _dump_values(runner: ScriptRunner, dump: Dump) -> tuple[list[np.ndarray], np.ndarray | None]:
    """The column values of ``dump`` now, and the atom IDs of its rows (None for local)."""
    p = runner.p
    if dump.style == "local":
        rows: dict[str, np.ndarray] = {}
        cols = []
        n_rows = None
        for w in dump.columns:
            if w == "index":
                cols.append(None)
                continue
            m = REF.match(w)
            assert m is not None
            cid = m.group(2)
            if cid not in rows:
                comp = runner.computes.get(cid)
                if comp is None:
                    raise ParseError(f"Could not find dump local compute ID {cid}")
                local = computes.style_of(comp).local
                assert local is not None  # checked at the dump command
                rows[cid] = local(runner, comp)
            table = rows[cid]
            n_rows = table.shape[0]
            cols.append(table[:, int(m.group(3)) - 1])
        n = n_rows or 0
        return [np.arange(1, n + 1) if c is None else c for c in cols], None
    local = runner.order.index  # LIGGGHTS writes its atoms in local order (sort id reorders)
    sel = local[runner.groups[dump.group][local]]
    assert runner.box_lo is not None and runner.box_hi is not None
    prd = runner.box_hi - runner.box_lo
    out = []
    for w in dump.columns:
        if w in ("id", "type", "mass", "density", "radius", "x", "y", "z", "vx", "vy",
                 "vz", "fx", "fy", "fz", "omegax", "omegay", "omegaz", "tqx", "tqy", "tqz"):
            out.append(runner.atom_vector(w)[sel])
        elif w == "diameter":
            out.append(2.0 * p.radius[sel])
        elif w in ("xu", "yu", "zu"):  # unwrapped: x + ix xprd (DumpCustom::pack_xu)
            d = "xyz".index(w[0])
            out.append(runner.atom_vector(w[0])[sel] + p.image[d, sel] * prd[d])
        elif w in ("xs", "ys", "zs", "xsu", "ysu", "zsu"):
            d = "xyz".index(w[0])
            out.append((p.x[d, sel] - runner.box_lo[d]) / prd[d])
        elif w in ("ix", "iy", "iz"):
            out.append(p.image["xyz".index(w[1]), sel])
        else:
            m = REF.match(w)
            assert m is not None
            if m.group(1) == "c":
                out.append(np.asarray(computes.value(runner, runner.computes[m.group(2)], None))[
                    sel])
            else:
                out.append(np.asarray(runner.variables.evaluate(m.group(2), runner))[sel])
    return out, p.id[sel]


def write(runner: ScriptRunner, dump: Dump, step: int) -> None:
    """Write one snapshot of ``dump`` at ``step`` (in a dry run: only compute its values)."""
    if isinstance(dump, (MeshStlDump, MeshVtkDump)):
        dump_mesh.write_mesh_dump(runner, dump, step)
        return
    assert runner.box_lo is not None and runner.box_hi is not None
    values, ids = _dump_values(runner, dump)
    if runner.dry_run:
        return
    dump.write(step, runner.boundary, runner.box_lo, runner.box_hi, values, ids)


def next_step(runner: ScriptRunner, dump: Dump, step: int) -> int:
    """The next output step of a ``dump_modify every v_name`` dump."""
    assert dump.every_variable is not None
    value = runner.variables.evaluate(dump.every_variable, runner)
    nxt = int(value)  # static_cast<bigint>
    if nxt <= step:
        raise ParseError(f"Dump every variable returned a bad timestep ({nxt} at step "
                         f"{step}, dump {dump.dump_id})")
    return nxt


COMMANDS: dict[str, Handler] = {"dump": dump, "dump_modify": dump_modify, "undump": undump,
                                "write_dump": write_dump}
