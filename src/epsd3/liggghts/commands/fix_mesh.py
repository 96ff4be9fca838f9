"""Meshes: ``fix ID group mesh/surface file F type T ...`` and ``mesh/surface/planar``.

Mirrors the constructors of LIGGGHTS 3.8.0's ``FixMesh`` and ``FixMeshSurface``
(``src/fix_mesh.cpp``, ``src/fix_mesh_surface.cpp``), which read the words in three rounds,
each a loop that stops at the first word it does not know:

1. ``type T``, ``verbose yes|no``, ``region ID``, ``heal auto_remove_duplicates|no``,
   ``precision P`` (0 to 0.001 m), ``element_exclusion_list read FILE``;
2. the file is read (:func:`epsd3.dem.stl.read_stl`), then ``move DX DY DZ``, ``rotate axis
   AX AY AZ angle PHI`` and ``scale F`` act on the nodes as they come, in the command's order
   (:mod:`epsd3.dem.mesh_transforms`), and ``temperature T``;
3. ``surface_vel VX VY VZ`` and ``surface_ang_vel origin X Y Z axis AX AY AZ omega W``
   (constants: the node velocities of a conveyor or a spinning surface at rest),
   ``curvature DEG`` (0 to 60 degrees), ``curvature_tolerant yes|no``; a word left over is
   "unknown keyword or wrong keyword order".

The file name is resolved against the deck's folder, as ``read_data``'s. The mesh is a
:class:`epsd3.dem.mesh.TriangleMesh` in ``rec.data["mesh"]`` (the same object for every run,
so that a mover's changes stay), which ``fix wall/gran ... mesh`` and the mesh dumps read.

Refused, each with its reason (:data:`REFUSED`): the mesh modules (``mesh/surface/stress``,
``.../stress/servo``, ``.../liquidtransfer``: wall stresses, servo walls and liquid transfer
are outside the subset), meshes made by another fix (``file`` replaced by ``fix``),
``extrude_planar``, ``surface_vel`` and ``surface_ang_vel`` from variables,
``mass_temperature`` (heat transfer), ``min_feature_length`` and
``element_exclusion_list write`` (the list LIGGGHTS writes comes from its mesh repair
heuristics), and the VTK mesh files LIGGGHTS would read (:mod:`epsd3.dem.stl`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from epsd3.cnumber import atof
from epsd3.dem.mesh import TriangleMesh
from epsd3.dem.mesh_transforms import (
    MIN_AXIS,
    move_nodes,
    rotation_quaternion,
    scale_nodes,
    turn,
)
from epsd3.dem.mesh_wall import MeshWall
from epsd3.dem.stl import EPSILON_PRECISION, read_stl
from epsd3.errors import InputError, ScriptFileError
from epsd3.lexer import Command, liggghts_int, read_script_bytes
from epsd3.liggghts.commands.common import SUBSET
from epsd3.liggghts.dump import resolve

if TYPE_CHECKING:
    from epsd3.liggghts.commands.fixes import FixRecord, StepperParts
    from epsd3.liggghts.deck import WallGran
    from epsd3.liggghts.script import ScriptRunner

__all__ = ["MESH_STYLES", "REFUSED", "box_extents", "carry_mesh_histories", "check_wall_meshes",
           "define_mesh", "mesh_fixes", "mesh_of", "mesh_wall", "remove_mesh"]

#: The fix styles of a mesh epsd3 builds.
MESH_STYLES = ("mesh/surface", "mesh/surface/planar")
#: The mesh modules of a ``mesh/surface/MODULE`` style (``MeshModuleStyle``), refused.
_MODULES = {
    "stress": "the wall stresses of mesh/surface/stress (its forces, torques and wear per "
              "element)",
    "servo": "the servo-controlled wall of mesh/surface/stress/servo",
    "liquidtransfer": "the liquid transfer of mesh/surface/liquidtransfer",
}
#: Keywords LIGGGHTS accepts that epsd3 does not follow, with the reason.
REFUSED = {
    "extrude_planar": "the extrusion of a planar mesh into another mesh",
    "mass_temperature": "the wall temperature that heat transfer integrates",
    "min_feature_length": "LIGGGHTS' mesh repair (it needs element_exclusion_list write)",
}


def _fix_error(rec: FixRecord, text: str):
    """LIGGGHTS' ``error->fix_error``: ``Fix STYLE (id ID): text``."""
    return rec.cmd.error(f"Fix {rec.style} (id {rec.fix_id}): {text}")


def _refuse(rec: FixRecord, key: str, why: str):
    return rec.cmd.unsupported(f"fix {rec.style} {key}: {why} is {SUBSET}")


def _check_style(rec: FixRecord) -> None:
    """``FixMeshSurface``'s reading of the style name: ``mesh``, ``surface``, ``planar`` (on
    its own) and the mesh modules."""
    parts = rec.style.split("/")
    for part in parts:
        if part in ("mesh", "surface", "planar"):
            continue
        if part in _MODULES:
            raise _refuse(rec, f"style {rec.style}", _MODULES[part])
        raise _fix_error(rec, f"unknown keyword in style definition: {rec.style} ({part})")


def _exclusions(runner: ScriptRunner, rec: FixRecord, name: str) -> list[int]:
    """The numbers of an ``element_exclusion_list read FILE`` (``handle_exclusion_list``: one
    integer per line, read with ``force->inumeric``; LIGGGHTS sorts them)."""
    path = resolve(runner.folder, name)
    try:
        data = read_script_bytes(path, shown=rec.cmd.path, line=rec.cmd.line,
                                 text=rec.cmd.text, kind="element exclusion list")
    except ScriptFileError:
        raise rec.cmd.error("Fix mesh: can not open file for 'element_exclusion_list' for "
                            "reading") from None
    out = []
    for number, raw in enumerate(data.decode("latin-1").splitlines(), start=1):
        try:
            out.append(liggghts_int(raw.strip()))
        except ValueError as exc:
            raise rec.cmd.error(f"{exc} (line {number} of the element_exclusion_list "
                                f"{path}: {raw!r})") from None
    return sorted(out)


class _Words:
    """The words after the style, with LIGGGHTS' cursor ``iarg_``."""

    def __init__(self, rec: FixRecord, words: Sequence[str]) -> None:
        self.rec, self.words, self.i = rec, list(words), 0

    def more(self) -> bool:
        return self.i < len(self.words)

    def key(self) -> str:
        return self.words[self.i]

    def need(self, k: int, what: str = "") -> None:
        """``narg < iarg_ + k``: LIGGGHTS' "not enough arguments" (``what`` after it)."""
        if self.i + k > len(self.words):
            raise _fix_error(self.rec, "not enough arguments" + what)

    def value_of(self, key: str) -> str:
        """The word after ``key``, which LIGGGHTS reads without counting (past the end)."""
        if self.i + 2 > len(self.words):
            raise self.rec.cmd.unsupported(f"fix {self.rec.style} '{key}' needs a value "
                                           "(LIGGGHTS 3.8.0 reads past the command's end)")
        return self.words[self.i + 1]

    def value(self, k: int) -> str:
        return self.words[self.i + k]

    def number(self, k: int) -> float:
        return self.rec.cmd.to_float(self.words[self.i + k])


def define_mesh(runner: ScriptRunner, rec: FixRecord, words: Sequence[str]) -> None:
    """``fix ID group mesh/surface[/planar] file F type T [keywords]``: read, transform and
    build the mesh (see the module docstring)."""
    cmd = rec.cmd
    if len(words) < 2:
        raise _fix_error(rec, "not enough arguments - at least keyword 'file' and a filename "
                              "are required.")
    _check_style(rec)
    if words[0] == "fix":
        raise _refuse(rec, "fix", "a mesh made by another fix (extrude_planar)")
    if words[0] != "file":
        raise _fix_error(rec, "expecting keyword 'file' or 'fix'")
    w = _Words(rec, words)
    w.i = 2
    mesh_type, precision, heal = -1, 0.0, False
    exclusions: list[int] = []
    keep = None
    while w.more():  # FixMesh, round 1
        key = w.key()
        if key == "type":
            mesh_type = cmd.to_int(w.value_of(key))
            if mesh_type < 1:
                raise _fix_error(rec, "'type' > 0 required")
            w.i += 2
        elif key in ("verbose", "heal"):
            w.need(2, f" for '{key}'")
            accepted = ("yes", "no") if key == "verbose" else ("auto_remove_duplicates", "no")
            if w.value(1) not in accepted:
                raise _fix_error(rec, f"expecing '{accepted[0]}' or 'no' for '{key}'")
            heal = heal or w.value(1) == "auto_remove_duplicates"
            w.i += 2
        elif key == "region":
            w.need(2, " for 'region'")
            region = runner.regions.get(w.value(1))
            if region is None:
                raise _fix_error(rec, "Region ID does not exist")
            keep = region.match
            w.i += 2
        elif key == "precision":
            w.need(2)
            precision = w.number(1)
            if precision < 0.0 or precision > 0.001:
                raise _fix_error(rec, "0 < precision < 0.001 required")
            w.i += 2
        elif key == "element_exclusion_list":
            w.need(3)
            mode = w.value(1)
            if mode not in ("read", "write"):
                raise _fix_error(rec, "expecing 'read' or 'write' after "
                                      "'element_exclusion_list'")
            if mode == "write":
                raise _refuse(rec, "element_exclusion_list write",
                              "the list of LIGGGHTS' mesh repair heuristics")
            exclusions = _exclusions(runner, rec, w.value(2))
            w.i += 3
        elif key == "min_feature_length":
            raise _refuse(rec, key, REFUSED[key])
        else:
            break
    path = _mesh_path(runner, rec, words[1])
    try:
        facets = read_stl(path, precision=precision or EPSILON_PRECISION,
                          exclusions=exclusions, heal=heal, keep=keep, shown=cmd.path,
                          line=cmd.line, text=cmd.text)
    except ScriptFileError as exc:  # LIGGGHTS names the file as the deck does
        reason = str(exc).rsplit(": ", 1)[-1]
        raise ScriptFileError(f"Cannot open mesh file {words[1]} ({path}: {reason})",
                              filename=str(path), path=cmd.path, line=cmd.line,
                              text=cmd.text) from None
    nodes = facets.nodes.copy()
    temperature = None
    rotations: list[np.ndarray] = []
    while w.more():  # FixMesh, round 2
        key = w.key()
        if key == "move":
            w.need(4)
            move_nodes(nodes, (w.number(1), w.number(2), w.number(3)))
            w.i += 4
        elif key == "rotate":
            w.need(7)
            if w.value(1) != "axis":
                raise _fix_error(rec, "expecting keyword 'axis' after keyword 'rotate'")
            if w.value(5) != "angle":
                raise _fix_error(rec, "expecting keyword 'angle' after axis definition")
            axis = (w.number(2), w.number(3), w.number(4))
            if float(np.sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2])) \
                    < MIN_AXIS:
                raise _fix_error(rec, "illegal magnitude of rotation axis")
            rotations.append(rotation_quaternion(axis, w.number(6)))
            turn(nodes, rotations[-1])
            w.i += 7
        elif key == "scale":
            w.need(2)
            scale_nodes(nodes, w.number(1))
            w.i += 2
        elif key == "temperature":  # atof; only heat transfer (and dump mesh/vtk) reads it
            temperature = atof(w.value_of(key))
            w.i += 2
        elif key == "mass_temperature":
            raise _refuse(rec, key, REFUSED[key])
        else:
            break
    if mesh_type == -1:
        raise _fix_error(rec, "expecting keyword 'type'")
    curvature: float | None = None
    tolerant = False
    surface_vel: tuple[float, float, float] | None = None
    surface_ang_vel: tuple[np.ndarray, np.ndarray, float] | None = None
    while w.more():  # FixMeshSurface
        key = w.key()
        if key == "surface_vel":
            w.need(4)
            if any(v.startswith("v_") for v in w.words[w.i + 1:w.i + 4]):
                raise _refuse(rec, key + " v_name", "a surface velocity from variables")
            surface_vel = (w.number(1), w.number(2), w.number(3))
            w.i += 4
        elif key == "surface_ang_vel":
            surface_ang_vel = _angular_words(w)
        elif key == "curvature":
            w.need(2, " for 'curvature'")
            curvature = w.number(1)
            if curvature <= 0.0 or curvature > 60.0:
                raise _fix_error(rec, "0° < curvature < 60° required")
            w.i += 2
        elif key == "curvature_tolerant":
            w.need(2, " for 'curvature_tolerant'")
            if w.value(1) not in ("yes", "no"):
                raise _fix_error(rec, "expecting 'yes' or 'no' after 'curvature_tolerant'")
            tolerant = w.value(1) == "yes"
            w.i += 2
        elif key in REFUSED:
            raise _refuse(rec, key, REFUSED[key])
        else:
            break
    if w.more():
        raise _fix_error(rec, f"unknown keyword or wrong keyword order: {w.key()}")
    if surface_vel is not None and surface_ang_vel is not None:  # FixMeshSurface::post_create
        raise _fix_error(rec, "cannot use 'surface_vel' and 'surface_ang_vel' together")
    assert runner.box_lo is not None and runner.box_hi is not None
    mesh, setup_error = None, None
    try:  # what TriangleMesh refuses, LIGGGHTS refuses at the setup of the first run
        mesh = TriangleMesh(nodes, material_type=mesh_type, curvature=curvature,
                            curvature_tolerant=tolerant,
                            precision=precision or EPSILON_PRECISION,
                            line_numbers=facets.lines, name=rec.fix_id,
                            box=(runner.box_lo, runner.box_hi))
        if rec.style != "mesh/surface/planar":  # a planar mesh is not parallelised
            setup_error = _lost_elements(runner, rec, mesh)
        if surface_vel is not None or surface_ang_vel is not None:
            kept = np.isin(facets.lines, mesh.line_numbers)
            normal = _post_create_normals(mesh, facets.nodes[kept], rotations)
            if surface_vel is not None:
                mesh.node_v[...] = _conveyor(normal, surface_vel)[:, None, :]
            else:
                assert surface_ang_vel is not None
                mesh.node_v[...] = _spinning(mesh.nodes, normal, *surface_ang_vel)
    except InputError as exc:
        setup_error = str(exc)
    rec.data.update(mesh=mesh, type=mesh_type, temperature=temperature, setup_error=setup_error,
                    surface_vel=surface_vel or surface_ang_vel)


#: ``EPSILON_V`` of ``src/fix_mesh_surface.cpp``: the shortest ``surface_ang_vel`` axis.
_EPSILON_V = 0.00001


def _angular_words(w: _Words) -> tuple[np.ndarray, np.ndarray, float]:
    """``surface_ang_vel origin X Y Z axis AX AY AZ omega W`` (constants), as
    ``FixMeshSurface::FixMeshSurface`` reads it: origin, axis and omega (rad/s)."""
    rec = w.rec
    w.need(11)
    if w.value(1) != "origin":
        raise _fix_error(rec, "expecting keyword 'origin' after 'rotation'")
    origin = np.array([w.number(2), w.number(3), w.number(4)])
    if w.value(5) != "axis":
        raise _fix_error(rec, "expecting keyword 'axis' after definition of 'origin'")
    axis = np.array([w.number(6), w.number(7), w.number(8)])
    if np.sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]) < _EPSILON_V:
        raise _fix_error(rec, "'axis' vector must me non-zero")
    if w.value(9) != "omega":
        raise _fix_error(rec, "expecting keyword 'omega' after definition of 'axis'")
    if w.value(10).startswith("v_"):
        raise _refuse(rec, "surface_ang_vel omega v_name", "an angular velocity from a variable")
    omega = w.number(10)
    w.i += 11
    return origin, axis, omega


def _post_create_normals(mesh: TriangleMesh, read: np.ndarray,
                         rotations: Sequence[np.ndarray]) -> np.ndarray:
    """The normals LIGGGHTS holds at ``FixMeshSurface::post_create``: those of the nodes as
    read (``calcSurfPropertiesOfNewElement``, computed by :meth:`TriangleMesh.refresh` from
    them), turned by each ``rotate`` (``move`` and ``scale`` leave them)."""
    nodes = mesh.nodes
    mesh.nodes = read
    mesh.refresh()
    normal = mesh.surface_normal.copy()
    mesh.nodes = nodes
    mesh.refresh()
    for q in rotations:
        turn(normal, q)
    return normal


def _mag(v: np.ndarray) -> np.ndarray:
    """``vectorMag3D`` over the last axis."""
    return np.sqrt(v[..., 0] * v[..., 0] + v[..., 1] * v[..., 1] + v[..., 2] * v[..., 2])


def _tangential(u: np.ndarray, normal: np.ndarray, speed: np.ndarray) -> np.ndarray:
    """``u`` less its part along ``normal``, scaled to ``speed`` where it is not zero
    (``setVel``/``setAngVel``: ``vectorScalarDiv3D`` then ``vectorScalarMult3D``)."""
    scp = u[..., 0] * normal[..., 0] + u[..., 1] * normal[..., 1] + u[..., 2] * normal[..., 2]
    out = u - normal * scp[..., None]
    mag = _mag(out)
    moving = mag > 0.0
    out[moving] = (1.0 / mag[moving])[:, None] * out[moving]
    out[moving] *= np.broadcast_to(speed, mag.shape)[moving][:, None]
    return out


def _conveyor(normal: np.ndarray, vel: tuple[float, float, float]) -> np.ndarray:
    """``surface_vel``: the node velocity of each element (``FixMeshSurface::setVel``):
    ``vel`` less its part along the element's normal, scaled back to ``|vel|``."""
    v = np.asarray(vel, np.float64)
    return _tangential(np.broadcast_to(v, normal.shape).copy(), normal, _mag(v))


def _spinning(nodes: np.ndarray, normal: np.ndarray, origin: np.ndarray, axis: np.ndarray,
              omega: float) -> np.ndarray:
    """``surface_ang_vel``: the velocity of each node (``FixMeshSurface::setAngVel``):
    ``-omega ((x - origin) x axis/|axis|)`` less its part along the element's normal, scaled
    back to its length."""
    unit = (1.0 / _mag(axis)) * axis
    arm = nodes - origin
    tang = np.empty_like(arm)
    tang[..., 0] = arm[..., 1] * unit[2] - arm[..., 2] * unit[1]
    tang[..., 1] = arm[..., 2] * unit[0] - arm[..., 0] * unit[2]
    tang[..., 2] = arm[..., 0] * unit[1] - arm[..., 1] * unit[0]
    u = tang * -omega
    return _tangential(u, np.broadcast_to(normal[:, None, :], u.shape), _mag(u))


def build_mesh(runner: ScriptRunner, rec: FixRecord, parts: StepperParts) -> None:
    """At ``run``: the mesh's type counts among the atom types (``FixMesh::max_type`` in
    ``Properties::max_type``), and LIGGGHTS' ``FixMesh::initialSetup`` refuses the mesh now,
    if at all."""
    if rec.data["type"] > runner.ntypes:
        raise rec.cmd.error("Please increase the number of atom types in the 'create_box' "
                            "command to match the number of atom types you use in the "
                            "simulation")
    parts.types.append(rec.data["type"])  # a wall's mesh or not (an insertion face)
    if rec.data["setup_error"] is not None:
        raise rec.cmd.error(rec.data["setup_error"])


#: ``SMALL_DMBRDR`` of ``src/domain.h``: the padding of the box in ``is_in_subdomain`` (m).
_SMALL_DMBRDR = 1.0e-8


def _lost_elements(runner: ScriptRunner, rec: FixRecord, mesh: TriangleMesh) -> str | None:
    """``MultiNodeMeshParallel::initialSetup``: elements whose centre is outside the box
    (``Domain::is_in_subdomain``, padded by :data:`_SMALL_DMBRDR`) are lost, an error (its
    message, None when none is lost)."""
    assert runner.box_lo is not None and runner.box_hi is not None
    lo, hi = runner.box_lo - _SMALL_DMBRDR, runner.box_hi + _SMALL_DMBRDR
    for d in range(3):  # a shrink-wrapped side wraps the nodes first (FixMesh::box_extent)
        if runner.boundary[2 * d] in "sm":
            lo[d] = -np.inf
        if runner.boundary[2 * d + 1] in "sm":
            hi[d] = np.inf
    inside = ((mesh.center >= lo) & (mesh.center < hi)).all(axis=1)
    lost = int((~inside).sum())
    if not lost:
        return None
    com = mesh.center.sum(axis=0) / mesh.ntri
    box = " ".join(f"{a} from {runner.box_lo[d]:f} to {runner.box_hi[d]:f}"
                   for d, a in enumerate("xyz"))
    what = f"All {lost}" if lost == mesh.ntri else f"{lost}"
    return (
        f"Mesh (id {rec.fix_id}): {what} mesh elements have been lost / left the domain. "
        f"Please use 'boundary m m m' or scale/translate/rotate the mesh or change its "
        f"dynamics. FYI: center of mass of mesh including scale/tranlate/rotate is "
        f"{com[0]:f} / {com[1]:f} / {com[2]:f}, simulation box {box}")


def _mesh_path(runner: ScriptRunner, rec: FixRecord, name: str):
    """The mesh file (``InputMeshTri::meshtrifile`` first checks the name's length)."""
    if len(name) < 5:
        raise rec.cmd.error("Illegal command, file name too short for input of triangular "
                            "mesh")
    return resolve(runner.folder, name)


def box_extents(runner: ScriptRunner) -> None:
    """At ``run``: the nodes of every mesh widen the shrink-wrapped sides of the box
    (``FixMesh::box_extent``), read when the box is reset (they may move)."""
    if runner.domain is None:
        return
    meshes = [rec.data["mesh"] for rec in mesh_fixes(runner) if rec.data["mesh"] is not None]
    runner.domain.extents[:] = [lambda m=m: m.nodes.reshape(-1, 3).T for m in meshes]


def mesh_fixes(runner: ScriptRunner) -> list[FixRecord]:
    """The mesh fixes of the script, in the order of the fixes."""
    return [rec for rec in runner.fixes.values() if rec.style in MESH_STYLES]


def mesh_of(runner: ScriptRunner, cmd: Command, fix_id: str, prefix: str,
            *, built: bool = True) -> TriangleMesh | None:
    """The mesh of ``fix_id`` for another command (``fix wall/gran``, ``fix move/mesh``, a
    mesh dump), with ``FixWallGran``'s errors (``prefix`` starts them) when there is none.

    A mesh that LIGGGHTS' setup will refuse (empty, elements outside the box, ...) has no
    :class:`~epsd3.dem.mesh.TriangleMesh`: with ``built`` its error is raised here (a
    command that needs the mesh now), without it None is returned (the check of an ID).
    """
    rec = runner.fixes.get(fix_id)
    if rec is None:
        raise cmd.error(prefix + "could not find fix mesh id you provided")
    if not rec.style.startswith("mesh/surface"):
        raise cmd.error(prefix + "the fix belonging to the id you provided is not of type mesh")
    if rec.data["mesh"] is None and built:
        raise cmd.error(f"fix {fix_id}: {rec.data['setup_error']}")
    return rec.data["mesh"]


def remove_mesh(runner: ScriptRunner, rec: FixRecord) -> None:
    """``unfix`` of a mesh (``FixMeshSurface::pre_delete``): refused while a wall or a dump
    uses it."""
    if any(rec.fix_id in getattr(d, "meshes", ()) for d in runner.dumps.values()):
        raise _fix_error(rec, "can not unfix while dump command is active on mesh")
    for other in runner.fixes.values():
        wall = other.data.get("wall") if other.style == "wall/gran" else None
        if wall is not None and rec.fix_id in wall.meshes:
            raise _fix_error(rec, "can not unfix while fix wall/gran command is active on "
                                  "mesh; need to unfix fix wall/gran first, then mesh")


# ----------------------------------------------------------------------------- wall/gran mesh
def check_wall_meshes(runner: ScriptRunner, rec: FixRecord, wall: WallGran) -> None:
    """``fix wall/gran ... mesh n_meshes N meshes ID...``: each ID a mesh fix
    (``FixWallGran::FixWallGran``), no mesh twice, no primitive beside them."""
    cmd = rec.cmd
    prefix = f"Fix wall/gran (id {rec.fix_id}): "
    for fix_id in wall.meshes:
        mesh_of(runner, cmd, fix_id, prefix, built=False)
    if wall.primitive is not None:
        raise cmd.unsupported("fix wall/gran with both 'mesh' and 'primitive' (LIGGGHTS 3.8.0 "
                              "then builds a primitive wall with the mesh's lists): use one")
    if len(set(wall.meshes)) != len(wall.meshes):
        raise cmd.unsupported("fix wall/gran listing one mesh twice (LIGGGHTS 3.8.0 then "
                              "shares one neighbor list between the two): list it once")


def _group_index(runner: ScriptRunner, name: str) -> int:
    """The LIGGGHTS group index of ``name`` (``all`` is 0; the groups in the order made)."""
    return list(runner.groups).index(name)


def mesh_wall(runner: ScriptRunner, rec: FixRecord) -> MeshWall:
    """The :class:`~epsd3.dem.mesh_wall.MeshWall` of a ``fix wall/gran ... mesh`` for a run.

    Its particles are those LIGGGHTS' ``FixNeighlistMesh`` lists: those whose group mask
    meets the mesh fix's group bit OR-ed with the wall fix's group *index*
    (``FixMeshSurface::createWallNeighList``); epsd3 refuses meshes of different groups in
    one wall.
    """
    wall = rec.data["wall"]
    recs = [runner.fixes[m] for m in wall.meshes]
    if len({r.group for r in recs}) > 1:
        raise rec.cmd.unsupported("fix wall/gran over meshes of different groups (each "
                                  "lists other particles) is " + SUBSET)
    meshes = tuple(r.data["mesh"] for r in recs)  # their types were checked by build_mesh
    bits = (1 << _group_index(runner, recs[0].group)) | _group_index(runner, rec.group)
    listed = np.zeros(runner.p.n, bool)
    for k, name in enumerate(runner.groups):
        if bits >> k & 1:
            listed |= runner.groups[name]
    group = None if listed.all() else tuple(np.flatnonzero(listed).tolist())
    made = MeshWall(meshes, group=group)
    rec.data["previous"], rec.data["mesh_wall"] = rec.data.get("mesh_wall"), made
    return made


def carry_mesh_histories(runner: ScriptRunner, cmd: Command) -> None:
    """Hand the contact histories of the mesh walls of the last run to this run's (after
    the :class:`~epsd3.dem.simulation.Simulation` attached them)."""
    for rec in runner.fixes.values():
        old, new = rec.data.get("previous"), rec.data.get("mesh_wall")
        if old is None or new is None or not old.states:
            continue
        grown = new.states[0].history.shape[1] - old.states[0].history.shape[1]
        if grown < 0:
            raise cmd.unsupported(f"fix {rec.fix_id}: atoms deleted between runs while a mesh "
                                  "wall keeps their contact histories is " + SUBSET)
        if new.states[0].history.shape[0] != old.states[0].history.shape[0]:
            continue  # another contact model: LIGGGHTS' histories start anew
        old.grow(grown)
        new.adopt(old)
        rec.data["previous"] = None
