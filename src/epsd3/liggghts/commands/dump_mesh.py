"""The mesh dumps: ``dump ID group mesh/stl|stl N FILE ...`` and ``dump ID group
mesh/vtk|mesh/gran/VTK N FILE ...`` (the files: :mod:`epsd3.liggghts.dump_mesh`).

Reads the words as ``DumpMeshSTL::DumpMeshSTL`` and ``DumpMeshVTK::DumpMeshVTK`` with
``DumpMesh::parse_parameters`` do (``src/dump_mesh_stl.cpp``, ``src/dump_mesh_vtk.cpp``,
``src/dump_mesh.cpp``): the mesh IDs, the STL keywords ``binary`` (any word starting with
it), ``region ID`` (only the triangles whose centre is in the region) and ``local``/``all``/
``ghost`` (a serial run in a box without periodic boundaries has no ghost triangles), the
VTK keyword ``output face|interpolate|original`` and fields. The meshes are resolved when
the dump is defined, all ``fix mesh/surface`` meshes of that moment where none is named, as
LIGGGHTS resolves them.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from epsd3.errors import ParseError
from epsd3.lexer import Command
from epsd3.liggghts.commands.common import SUBSET
from epsd3.liggghts.commands.fix_mesh import mesh_fixes
from epsd3.liggghts.dump import resolve
from epsd3.liggghts.dump_mesh import VTK_FIELDS, MeshStlDump, MeshVtkDump
from epsd3.liggghts.dump_vtk import vtk_file_type

if TYPE_CHECKING:
    from epsd3.liggghts.script import ScriptRunner

__all__ = ["make_mesh_dump", "write_mesh_dump"]

#: Mesh property containers dumped by name (``DumpMesh``'s ``container_args_``): refused.
_CONTAINERS = ("mesh property containers by name (LIGGGHTS' per-element arrays such as "
               "edgeLen or surfaceNorm)")


def _all_meshes(runner: ScriptRunner, cmd: Command, style: str) -> tuple[str, ...]:
    """Every mesh fix, with LIGGGHTS' warning when there is none."""
    ids = tuple(rec.fix_id for rec in mesh_fixes(runner))
    if not ids:
        what = "Dump mesh/stl" if style == "mesh/stl" else "Dump mesh"
        runner.message(f"WARNING: {what} cannot find any fix of type 'mesh/surface' to dump")
    return ids


def _mesh_word(runner: ScriptRunner, cmd: Command, word: str) -> bool:
    """Whether ``word`` names a mesh fix (another fix is refused: LIGGGHTS casts it)."""
    rec = runner.fixes.get(word)
    if rec is None:
        return False
    if not rec.style.startswith("mesh/surface"):
        raise cmd.unsupported(f"dump mesh of fix {word} ({rec.style}): LIGGGHTS 3.8.0 reads "
                              "any fix as a mesh here; name a fix mesh/surface")
    return True


def _ghosts(runner: ScriptRunner, cmd: Command, word: str) -> None:
    """``all``/``ghost``: the same as ``local`` without periodic boundaries (no ghost
    triangles in a serial run)."""
    if "p" in runner.boundary:
        raise cmd.unsupported(f"dump mesh/stl {word}: the periodic ghost triangles LIGGGHTS "
                              f"makes are {SUBSET}")


def make_mesh_dump(runner: ScriptRunner, cmd: Command, style: str,
                   every: int) -> MeshStlDump | MeshVtkDump:
    """The dump of ``dump ID group STYLE N FILE words`` (``style``: ``mesh/stl`` or
    ``mesh/vtk``, the aliases resolved)."""
    did, group, fname = cmd.args[0], cmd.args[1], cmd.args[4]
    words: Sequence[str] = cmd.args[5:]
    if "%" in fname:
        raise cmd.unsupported(f"dump {style} {fname}: a file per MPI rank is {SUBSET}")
    meshes: list[str] = []
    if style == "mesh/stl":
        binary, region, ghost, i = False, None, False, 0
        while i < len(words):
            word = words[i]
            if word.startswith("binary"):
                binary = True
            elif word == "region":
                if i + 2 > len(words):
                    raise cmd.error("Illegal dump mesh/stl command, not enough arguments")
                region = runner.regions.get(words[i + 1])
                if region is None:
                    raise cmd.error("Illegal dump mesh/stl command, region ID does not exist")
                i += 1
            elif word in ("all", "ghost", "local"):
                if word != "local":
                    _ghosts(runner, cmd, word)
                ghost = word == "ghost"
            elif _mesh_word(runner, cmd, word):
                meshes.append(word)
            elif word in runner.regions:
                raise cmd.error("Illegal dump mesh/stl command, region found, but not of "
                                "style 'mesh/tet'")
            else:
                raise cmd.error("Illegal dump mesh/stl command, unknown keyword or mesh")
            i += 1
        return MeshStlDump(did, group, style, every, fname, resolve(runner.folder, fname),
                           (), (), meshes=tuple(meshes) or _all_meshes(runner, cmd, style),
                           binary=binary, region=region, ghost=ghost)
    mode, fields, i = "face", [], 0
    while i < len(words):
        word = words[i]
        if word == "output":
            if i + 2 > len(words):
                raise cmd.error("Dump mesh/vtk: not enough arguments for 'interpolate'")
            mode = words[i + 1]
            if mode not in ("face", "interpolate", "original"):
                raise cmd.error("Dump mesh/vtk: wrong argument for 'output'")
            i += 1
        elif _mesh_word(runner, cmd, word):
            meshes.append(word)
        else:
            fields.append(word)
        i += 1
    if not fields:
        raise cmd.error("Dump mesh/vtk: No dump quantity selected")
    try:
        kind = vtk_file_type("mesh/vtk", fname)
    except ValueError as exc:
        raise cmd.error(str(exc)) from None
    if kind.startswith("parallel"):
        raise cmd.unsupported(f"dump mesh/vtk {fname}: a file per MPI rank is {SUBSET}: use "
                              ".vtk or .vtp")
    for word in fields:
        if word not in VTK_FIELDS:
            raise cmd.unsupported(f"dump mesh/vtk field {word!r}: {_CONTAINERS} are {SUBSET} "
                                  f"(fields: {', '.join(VTK_FIELDS)})")
    meshes = meshes or list(_all_meshes(runner, cmd, "mesh/vtk"))
    if "distaa" in fields and any(runner.fixes[m].style == "mesh/surface/planar"
                                  for m in meshes):
        raise cmd.unsupported("dump mesh/vtk distaa: the nearest active edges of a "
                              f"mesh/surface/planar mesh are {SUBSET}")
    if "temp" in fields and any(runner.fixes[m].data["temperature"] is not None
                                for m in meshes):
        raise cmd.unsupported("dump mesh/vtk temp of a mesh with a temperature: LIGGGHTS "
                              "3.8.0 reads its one temperature past the end for every element "
                              "but the first (DumpMesh::getGeneralRefs)")
    return MeshVtkDump(did, group, style, every, fname, resolve(runner.folder, fname),
                       (), (), format=kind, meshes=tuple(meshes), fields=tuple(fields),
                       mode=mode)


def write_mesh_dump(runner: ScriptRunner, dump: MeshStlDump | MeshVtkDump, step: int) -> None:
    """Write one output of a mesh dump (nothing in a dry run).

    A ``mesh/stl`` file name without ``*`` is refused here, at the first output of a run,
    as LIGGGHTS refuses it at the run's setup (``DumpMeshSTL::init_style``).
    """
    if isinstance(dump, MeshStlDump) and not dump.multifile:
        raise ParseError("You should use a filename like 'dump*.stl' for the 'mesh/stl' "
                         f"command to produce one file per time-step (dump {dump.dump_id})")
    if runner.dry_run:
        return
    recs = [runner.fixes[m] for m in dump.meshes]
    moving = {rec.cmd.args[4] for rec in runner.fixes.values()
              if rec.style == "move/mesh" and len(rec.cmd.args) > 4}
    extra = [{"moving": rec.fix_id in moving or rec.data["surface_vel"] is not None}
             for rec in recs]
    dump.write_meshes(step, [rec.data["mesh"] for rec in recs], extra)
