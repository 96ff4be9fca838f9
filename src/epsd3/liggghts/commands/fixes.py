"""Fixes: ``fix`` and ``unfix``, one row of :data:`FIX_STYLES` per fix style.

Mirrors LIGGGHTS 3.8.0's ``Modify::add_fix`` / ``Modify::delete_fix`` (``src/modify.cpp``: a
fix ID given again replaces the fix, with the same style) and the constructors of the styles
epsd3 runs: ``property/global`` (``src/fix_property_global.cpp``), ``gravity``
(``src/fix_gravity.cpp``, ``MAG vector X Y Z``), ``wall/gran`` (``src/fix_wall_gran.cpp``,
``primitive type T xplane|yplane|zplane P`` or ``xcylinder|ycylinder|zcylinder R C1 C2``, ``[shear
D V]``, on any group; ``mesh n_meshes N meshes ...`` over the meshes of
:mod:`.fix_mesh`, which also holds ``mesh/surface``), ``addforce``
(``src/fix_addforce.cpp``, constants or equal-/atom-style ``v_name``), ``nve/sphere``,
``enforce2d`` and ``check/timestep/gran`` (``src/fix_check_timestep_gran.cpp``: its
fractions at the end of every N-th step, LIGGGHTS' warnings, ``f_ID[1..3]``).

A style is a :class:`FixStyle`: ``define`` checks the words at ``fix`` and keeps what the run
needs in the record's ``data``; ``build`` makes the record's part of the stepper at each
``run`` (:class:`StepperParts`: an :mod:`epsd3.dem.fixes` fix, a wall of
:mod:`epsd3.dem.walls`, or the integrated atoms). A wall/gran primitive is a row of
:data:`WALL_PRIMITIVES`: a new wall shape is one class in :mod:`epsd3.dem.walls` and one row
there.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from epsd3.cnumber import atof, atoi
from epsd3.dem.fixes import AddForce, Enforce2D, Fix, Gravity
from epsd3.dem.mesh_motion import mesh_speed
from epsd3.dem.timestep_gran import check_timestep_gran
from epsd3.dem.walls import CylinderWall, PlaneWall, Wall
from epsd3.lexer import Command
from epsd3.liggghts.commands import fix_insert, fix_mesh, fix_move_mesh, fix_print
from epsd3.liggghts.commands.common import (
    SUBSET,
    Handler,
    find_style,
    id_group_style,
)
from epsd3.liggghts.commands.contact import contact_model
from epsd3.liggghts.deck import WallGran, parse_wall_gran
from epsd3.material.liggghts_text import parse_property_fix

if TYPE_CHECKING:
    from epsd3.dem.simulation import Simulation
    from epsd3.liggghts.script import ScriptRunner


@dataclass
class FixRecord:
    """A fix as the script defined it: ``fix ID group style words``, and what ``define`` kept."""

    fix_id: str
    group: str
    style: str
    cmd: Command
    data: dict = field(default_factory=dict)


@dataclass
class StepperParts:
    """What the fixes give the stepper of one run.

    Attributes
    ----------
    fixes : list
        The :class:`~epsd3.dem.fixes.Fix` objects (walls included), in the order of the fixes.
    integrate : numpy.ndarray of int
        The atoms ``fix nve/sphere`` integrates.
    walls : dict of str to Wall
        The walls by fix ID (their contact history is kept across runs).
    types : list of int
        The atom types the fixes will add (insertion), for the run's type checks.
    """

    fixes: list[Fix] = field(default_factory=list)
    integrate: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    walls: dict[str, Wall] = field(default_factory=dict)
    types: list[int] = field(default_factory=list)


@dataclass(frozen=True)
class FixStyle:
    """What the runner does with one fix style.

    Attributes
    ----------
    define : callable
        ``define(runner, rec, words)`` at ``fix``: check ``words`` (those after the style)
        and keep in ``rec.data`` what ``build`` needs.
    build : callable or None
        ``build(runner, rec, parts)`` at ``run``: add the fix's part to ``parts``. None
        for a fix whose effect is all at ``fix`` (``property/global``).
    remove : callable or None
        ``remove(runner, rec)`` when the fix is deleted or replaced.
    variables : callable or None
        ``variables(rec)``: the ``v_name`` words the fix evaluates at every step.
    end_of_step : callable or None
        ``end_of_step(runner, rec, sim)`` after every step that is a multiple of
        ``rec.data["every"]``, before the output of that step (``Modify::end_of_step``).
        Such a fix offers its values ``f_ID[i]`` as ``rec.data["vector"]``.
    """

    define: Callable[[ScriptRunner, FixRecord, Sequence[str]], None]
    build: Callable[[ScriptRunner, FixRecord, StepperParts], None] | None = None
    remove: Callable[[ScriptRunner, FixRecord], None] | None = None
    variables: Callable[[FixRecord], list[str]] | None = None
    end_of_step: Callable[[ScriptRunner, FixRecord, Simulation], None] | None = None


def _group_indices(runner: ScriptRunner, rec: FixRecord) -> tuple[np.ndarray, tuple | None]:
    """The atoms of the fix's group: their indices, and the same as a tuple (None for all)."""
    mask = runner.groups[rec.group]
    idx = np.flatnonzero(mask)
    return idx, None if mask.all() else tuple(idx.tolist())


# ----------------------------------------------------------------------------- property/global
def _define_property(runner: ScriptRunner, rec: FixRecord, words: Sequence[str]) -> None:
    assert runner.registry is not None
    pf = parse_property_fix(rec.cmd)
    old = runner.fixes.get(rec.fix_id)
    if old is not None:
        _remove_property(runner, old)
    runner.registry.set(pf.name, pf.style, pf.values, n_cols=pf.n_cols, fix_id=rec.fix_id,
                        line=rec.cmd.line)
    rec.data["name"] = pf.name


def _remove_property(runner: ScriptRunner, rec: FixRecord) -> None:
    if runner.registry is not None and rec.data["name"] in runner.registry:
        runner.registry.remove(rec.data["name"])


# ----------------------------------------------------------------------------- gravity
def _define_gravity(runner: ScriptRunner, rec: FixRecord, words: Sequence[str]) -> None:
    cmd = rec.cmd
    if len(words) != 5 or words[1] != "vector":
        raise cmd.unsupported("fix gravity is supported as 'fix ID group gravity MAG "
                              "vector X Y Z' (other styles and variables are " + SUBSET + ")")
    if words[0].startswith("v_"):
        raise cmd.unsupported("fix gravity with a variable magnitude is " + SUBSET)
    rec.data["mag"] = cmd.to_float(words[0])
    rec.data["dir"] = tuple(cmd.to_float(w) for w in words[2:5])


def _build_gravity(runner: ScriptRunner, rec: FixRecord, parts: StepperParts) -> None:
    _, group = _group_indices(runner, rec)
    parts.fixes.append(Gravity.liggghts(rec.data["mag"], rec.data["dir"], group))


# ----------------------------------------------------------------------------- wall/gran
def _shear(wall: WallGran) -> tuple[int, float] | None:
    """``shear D V`` as ``(axis index, V)``."""
    return None if wall.shear is None else ("xyz".index(wall.shear[0]), wall.shear[1])


def plane_wall(wall: WallGran, group: tuple[int, ...] | None) -> Wall:
    """``primitive type T xplane|yplane|zplane OFFSET [shear D V]``: a
    :class:`~epsd3.dem.walls.PlaneWall` acting on ``group`` (indices, None for all)."""
    assert wall.primitive is not None and wall.wall_type is not None
    return PlaneWall(wall.primitive, wall.primitive_args[0], wall.wall_type, _shear(wall),
                     group=group)


def cylinder_wall(wall: WallGran, group: tuple[int, ...] | None) -> Wall:
    """``primitive type T xcylinder|ycylinder|zcylinder R C1 C2 [shear D V]``: a
    :class:`~epsd3.dem.walls.CylinderWall` acting on ``group`` (indices, None for all)."""
    assert wall.primitive is not None and wall.wall_type is not None
    return CylinderWall(wall.primitive, *wall.primitive_args, wall.wall_type, _shear(wall),
                        group)


#: ``fix wall/gran`` primitive keyword -> the wall it makes from the parsed fix and the
#: indices of the fix's group (None for all).
WALL_PRIMITIVES: dict[str, Callable[[WallGran, tuple[int, ...] | None], Wall]] = {
    "xplane": plane_wall,
    "yplane": plane_wall,
    "zplane": plane_wall,
    "xcylinder": cylinder_wall,
    "ycylinder": cylinder_wall,
    "zcylinder": cylinder_wall,
}


def _define_wall(runner: ScriptRunner, rec: FixRecord, words: Sequence[str]) -> None:
    cmd = rec.cmd
    wall = parse_wall_gran(cmd, runner.ntypes, epsd3=True)
    if wall.meshes:
        fix_mesh.check_wall_meshes(runner, rec, wall)
    elif wall.primitive not in WALL_PRIMITIVES:
        what = wall.primitive or "mesh"
        *first, last = WALL_PRIMITIVES
        raise cmd.unsupported(f"fix wall/gran {what} walls are {SUBSET} (use primitive "
                              f"{', '.join(first)} or {last})")
    extra = [w for w in words if w in ("store_force", "store_force_contact",
                                       "track_energy", "temperature", "contact_area")]
    if extra:
        raise cmd.unsupported(f"fix wall/gran keyword {extra[0]!r} is {SUBSET}")
    rec.data["wall"] = wall
    rec.data["model"] = contact_model(cmd, wall.model)


def _build_wall(runner: ScriptRunner, rec: FixRecord, parts: StepperParts) -> None:
    wall = rec.data["wall"]
    if rec.data["model"] != runner.pair_model:
        raise rec.cmd.unsupported(f"fix {rec.fix_id}: the wall's contact model differs from "
                                  "pair_style gran's; epsd3's stepper uses one model for "
                                  "pairs and walls (torsionTorque etc. must match)")
    if wall.meshes:  # FixWallGran::min_type: 1 until post_force sets its last mesh's type
        stepped = rec.data.get("mesh_wall") is not None  # a run's setup evaluated its forces
        parts.types.append(runner.fixes[wall.meshes[-1]].data["type"] if stepped else 1)
        parts.fixes.append(fix_mesh.mesh_wall(runner, rec))
        return
    _, group = _group_indices(runner, rec)
    made = WALL_PRIMITIVES[wall.primitive](wall, group)
    parts.walls[rec.fix_id] = made
    parts.fixes.append(made)


# ----------------------------------------------------------------------------- addforce
class VariableForce:
    """``fix addforce`` with variables: a callable for :class:`~epsd3.dem.fixes.AddForce`.

    Atoms outside the group get ``-0.0`` added, IEEE's exact additive identity, so their
    forces keep every bit (also the sign of a zero) as in LIGGGHTS, which does not touch them.

    Parameters
    ----------
    runner : ScriptRunner
        Whose variables are evaluated.
    index : numpy.ndarray of int
        The atoms of the fix's group.
    n : int
        Number of atoms.
    parts : sequence of (kind, value)
        Per component: ``("const", F)`` in N, ``("equal", name)`` or ``("atom", name)``.
    """

    def __init__(self, runner: ScriptRunner, index: np.ndarray, n: int,
                 parts: Sequence[tuple[str, float | str]]) -> None:
        self.runner, self.index, self.parts = runner, index, tuple(parts)
        self.buf = np.full((3, n), -0.0)
        for k, (kind, value) in enumerate(self.parts):
            if kind == "const":
                self.buf[k, index] = value

    def __call__(self, sim: Simulation) -> np.ndarray:
        """The force (3, n) in N at the current state."""
        runner, buf, index = self.runner, self.buf, self.index
        with runner.variables.memoized():  # the state is fixed during post_force
            for k, (kind, name) in enumerate(self.parts):
                if kind == "equal":
                    buf[k, index] = runner.variables.evaluate(str(name), runner)
                elif kind == "atom":
                    buf[k, index] = np.asarray(runner.variables.evaluate(str(name), runner))[
                        index]
        return buf


def _define_addforce(runner: ScriptRunner, rec: FixRecord, words: Sequence[str]) -> None:
    cmd = rec.cmd
    if len(words) < 3:
        raise cmd.error("Illegal fix addforce command")
    if len(words) > 3:
        raise cmd.unsupported(f"fix addforce keyword {words[3]!r} is {SUBSET}")
    parts: list[tuple[str, float | str]] = []
    for w in words[:3]:
        if w.startswith("v_"):
            parts.append(("var", w[2:]))
        else:
            parts.append(("const", cmd.to_float(w)))
    rec.data["parts"] = parts


def _addforce_variables(rec: FixRecord) -> list[str]:
    return [f"v_{v}" for kind, v in rec.data["parts"] if kind == "var"]


def _build_addforce(runner: ScriptRunner, rec: FixRecord, parts: StepperParts) -> None:
    components = []
    for kind, value in rec.data["parts"]:
        if kind == "var":
            name = str(value)
            if name not in runner.variables:
                raise rec.cmd.error(f"Variable name {name} for fix addforce does not exist")
            style = runner.variables.style(name)
            if style not in ("equal", "atom"):
                raise rec.cmd.error(f"Variable {name} for fix addforce is invalid style")
            components.append((style, name))
        else:
            components.append((kind, value))
    idx, group = _group_indices(runner, rec)
    if all(k == "const" for k, _ in components):
        parts.fixes.append(AddForce(tuple(float(v) for _, v in components), group))
    else:
        parts.fixes.append(AddForce(VariableForce(runner, idx, runner.p.n, components)))


# ------------------------------------------------------------------ nve/sphere, enforce2d
def _define_nve_sphere(runner: ScriptRunner, rec: FixRecord, words: Sequence[str]) -> None:
    if words:
        raise rec.cmd.unsupported(f"fix nve/sphere keyword {words[0]!r} is {SUBSET}")
    others = [f.fix_id for f in runner.fixes.values()
              if f.style == "nve/sphere" and f.fix_id != rec.fix_id]
    if others:
        raise rec.cmd.unsupported(f"a second integrator (besides fix {others[0]}) is " + SUBSET)


def _build_nve_sphere(runner: ScriptRunner, rec: FixRecord, parts: StepperParts) -> None:
    parts.integrate, _ = _group_indices(runner, rec)


def _define_enforce2d(runner: ScriptRunner, rec: FixRecord, words: Sequence[str]) -> None:
    cmd = rec.cmd
    if words:
        raise cmd.error("Illegal fix enforce2d command")
    if runner.dimension != 2:
        raise cmd.error("Cannot use fix enforce2d with 3d simulation")


def _build_enforce2d(runner: ScriptRunner, rec: FixRecord, parts: StepperParts) -> None:
    parts.fixes.append(Enforce2D())


# ----------------------------------------------------------------------- check/timestep/gran
#: ``src/fix_check_timestep_gran.cpp``: the line of its ``error->fix_error`` (the warning is
#: on the line two below) for each check, keyed by a part of the message.
_CHECK_LINES = {"rayleigh time": 198, "hertz time": 206, "but skin is": 215,
                "minimum radius": 224}


def _define_check_timestep(runner: ScriptRunner, rec: FixRecord, words: Sequence[str]) -> None:
    """``fix ID group check/timestep/gran [check_every_time] N fR fH [warn|error yes|no]
    [vmax V]``, read as ``FixCheckTimestepGran::FixCheckTimestepGran`` (atoi, atof)."""
    cmd = rec.cmd
    if len(words) < 3:
        raise cmd.error("Illegal fix check/timestep/gran command, not enough arguments")
    first = 1 if words[0] == "check_every_time" else 0
    if first + 3 > len(words):
        raise cmd.unsupported("fix check/timestep/gran check_every_time needs N fR fH after "
                              "it (LIGGGHTS 3.8.0 reads past its arguments)")
    every = atoi(words[first])
    if every <= 0:
        raise cmd.unsupported(f"fix check/timestep/gran every {every}: LIGGGHTS 3.8.0 "
                              "crashes (division by zero at the first step); use N >= 1")
    prefix = f"Fix check/timestep/gran (id {rec.fix_id}): "
    flags = {"warn": True, "error": False}
    vmax, i = 0.0, first + 3
    while i < len(words):
        key = words[i]
        if key not in ("warn", "error", "vmax"):
            raise cmd.unsupported(f"fix check/timestep/gran keyword {key!r}: LIGGGHTS 3.8.0 "
                                  "loops forever on an unknown keyword (use warn, error, vmax)")
        if i + 2 > len(words):
            raise cmd.error(f"{prefix}not enough arguments for '{key}'")
        if key == "vmax":
            vmax = cmd.to_float(words[i + 1])
        elif words[i + 1] in ("yes", "no"):
            flags[key] = words[i + 1] == "yes"
        else:
            raise cmd.error(f"{prefix}expecting 'yes' or 'no' after '{key}'")
        i += 2
    rec.data.update(every=every, limits=(atof(words[first + 1]), atof(words[first + 2])),
                    vmax=vmax, vector=(0.0, 0.0, 0.0), **flags)


def _check_timestep_end_of_step(runner: ScriptRunner, rec: FixRecord, sim: Simulation) -> None:
    """``FixCheckTimestepGran::end_of_step``: the fractions, and LIGGGHTS' warnings or error."""
    assert runner.registry is not None
    idx, group = _group_indices(runner, rec)
    gran = check_timestep_gran(runner.registry, sim.particles, dt=sim.dt,
                               skin=sim.neighbor.skin, density=runner.density,
                               group=None if group is None else idx, vmax=rec.data["vmax"],
                               mesh_speed=mesh_speed(sim.fixes))
    rec.data["vector"] = gran.vector
    if not (rec.data["warn"] or rec.data["error"]):
        return
    for text in gran.warnings(*rec.data["limits"]):
        line = next(n for part, n in _CHECK_LINES.items() if part in text)
        if rec.data["error"]:
            raise rec.cmd.error(f"Fix check/timestep/gran (id {rec.fix_id}): {text} "
                                f"(./src/fix_check_timestep_gran.cpp:{line})")
        runner.message(f"WARNING: {text} (./src/fix_check_timestep_gran.cpp:{line + 2})")


def end_of_step_fixes(runner: ScriptRunner) -> list[tuple[int, Callable[[Simulation], None]]]:
    """``(every, call(sim))`` of each fix with an end-of-step action, in the order of the
    fixes."""
    out = []
    for rec in runner.fixes.values():
        action = FIX_STYLES[rec.style].end_of_step
        if action is not None:
            out.append((rec.data["every"],
                        lambda sim, a=action, r=rec: a(runner, r, sim)))
    return out


def fix_vector(runner: ScriptRunner, fix_id: str, index: int | None) -> float:
    """``f_ID[i]`` (1-based) of a fix that offers a global vector; KeyError without one."""
    rec = runner.fixes.get(fix_id)
    if rec is None or "vector" not in rec.data:
        raise KeyError(fix_id)
    vector = rec.data["vector"]
    if index is None or not 1 <= index <= len(vector):
        raise KeyError(fix_id)
    return float(vector[index - 1])


#: Fix style -> what the runner does with it (the insertion styles: :mod:`.fix_insert`).
FIX_STYLES: dict[str, FixStyle] = {
    "property/global": FixStyle(_define_property, remove=_remove_property),
    "gravity": FixStyle(_define_gravity, _build_gravity),
    "wall/gran": FixStyle(_define_wall, _build_wall),
    "addforce": FixStyle(_define_addforce, _build_addforce, variables=_addforce_variables),
    "nve/sphere": FixStyle(_define_nve_sphere, _build_nve_sphere),
    "enforce2d": FixStyle(_define_enforce2d, _build_enforce2d),
    "check/timestep/gran": FixStyle(_define_check_timestep,
                                    end_of_step=_check_timestep_end_of_step),
    "particletemplate/sphere": FixStyle(fix_insert.define_template),
    **{style: FixStyle(fix_insert.define_distribution) for style in (
        "particledistribution/discrete", "particledistribution/discrete/massbased",
        "particledistribution/discrete/numberbased")},
    "insert/pack": FixStyle(fix_insert.define_insert, fix_insert.build_insert),
    "insert/rate/region": FixStyle(fix_insert.define_insert, fix_insert.build_insert),
    "insert/stream": FixStyle(fix_insert.define_stream, fix_insert.build_stream,
                              end_of_step=fix_insert.stream_end_of_step),
    "print": FixStyle(fix_print.define, remove=fix_print.close, variables=fix_print.variables,
                      end_of_step=fix_print.end_of_step),
    "move/mesh": FixStyle(fix_move_mesh.define, fix_move_mesh.build, fix_move_mesh.remove,
                          fix_move_mesh.variables),
    **{style: FixStyle(fix_mesh.define_mesh, fix_mesh.build_mesh, remove=fix_mesh.remove_mesh)
       for style in fix_mesh.MESH_STYLES},
}


# ----------------------------------------------------------------------------- commands
def fix(runner: ScriptRunner, cmd: Command) -> None:
    """``fix ID group style words``: define or replace a fix of :data:`FIX_STYLES`."""
    if len(cmd.args) < 3:
        raise cmd.error("Illegal fix command")
    fix_id, group, style = id_group_style(runner, cmd, "Fix")
    old = runner.fixes.get(fix_id)
    if old is not None and old.style.startswith("insert/"):  # Modify::add_fix, before the style
        raise cmd.error("Using a fix insert/* ID twice, which is not possible. Please use "
                        "different ID")
    if old is not None and old.style != style:
        raise cmd.error("Replacing a fix, but new style != old style")
    if old is not None and style == "wall/gran":  # seen with 3.8.0, with or without atoms
        raise cmd.error("LIGGGHTS 3.8.0 crashes (segmentation fault) when a fix wall/gran is "
                        "given again with the same ID: unfix it first or use a new ID")
    if style.startswith("mesh/surface") and style not in FIX_STYLES:
        kind = FIX_STYLES["mesh/surface"]  # Modify::add_fix: mesh/surface/MODULE (refused)
    else:
        kind = find_style(FIX_STYLES, cmd, style)
    rec = FixRecord(fix_id, group, style, cmd)
    kind.define(runner, rec, cmd.args[3:])
    runner.fixes[fix_id] = rec


def unfix(runner: ScriptRunner, cmd: Command) -> None:
    """``unfix ID``."""
    if len(cmd.args) != 1:
        raise cmd.error("Illegal unfix command")
    rec = runner.fixes.get(cmd.args[0])
    if rec is None:
        raise cmd.error("Could not find fix ID to delete")
    users = [other.fix_id for other in runner.fixes.values()
             if other.data.get("distribution") is not None
             and any(t.fix_id == rec.fix_id for t in other.data["distribution"].templates)]
    if users:  # the distribution keeps its pointer to the deleted template
        raise cmd.unsupported(f"unfix {rec.fix_id}: the particle template of distribution "
                              f"{users[0]}, which goes on using it (LIGGGHTS 3.8.0 crashes "
                              "with a segmentation fault), is not followed by epsd3; unfix "
                              "the distribution (and its insertions) first")
    del runner.fixes[rec.fix_id]
    remove = FIX_STYLES[rec.style].remove
    if remove is not None:
        remove(runner, rec)
    runner.wall_history.pop(rec.fix_id, None)


def stepper_parts(runner: ScriptRunner) -> StepperParts:
    """The stepper's parts from every fix, in the order of the fixes (at ``run``)."""
    parts = StepperParts()
    for rec in runner.fixes.values():
        build = FIX_STYLES[rec.style].build
        if build is not None:
            build(runner, rec, parts)
    return parts



def step_variables(runner: ScriptRunner) -> list[str]:
    """The ``v_name`` words the fixes evaluate at every step, in the order of the fixes."""
    return [name for rec in runner.fixes.values()
            if (variables := FIX_STYLES[rec.style].variables) is not None
            for name in variables(rec)]


COMMANDS: dict[str, Handler] = {"fix": fix, "unfix": unfix}
