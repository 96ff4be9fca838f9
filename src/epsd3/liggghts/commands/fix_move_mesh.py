"""``fix ID group move/mesh mesh MESH STYLE args``: a moving mesh.

Mirrors LIGGGHTS 3.8.0's ``FixMoveMesh`` (``src/fix_move_mesh.cpp``) and the constructors of
its movers (``src/mesh_mover_linear.cpp``, ``src/mesh_mover_rotation.cpp``), message for
message: the words are read when the fix is defined, and the mover is registered on the mesh
then (``register_move``: stacked movers on one mesh keep that order, a fix given again with
its ID goes last). The mover, its time and its reference point live in the fix's record
(``rec.data["motion"]``, an :class:`epsd3.dem.mesh_motion.MeshMotion`), so they carry over
from one ``run`` to the next as LIGGGHTS' fix does. ``linear/variable`` and
``rotate/variable`` evaluate their equal-style variables through the runner
(``Variable::compute_equal``): ``rotate/variable`` once when defined, both at every step
(``linear/variable`` also at each setup). ``unfix`` zeroes the node velocities and refuses
to remove the first mover of a mesh while others remain, as ``FixMoveMesh::pre_delete``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

from epsd3.dem.mesh_motion import (
    Linear,
    LinearVariable,
    MeshMotion,
    MeshStack,
    Mover,
    Riggle,
    Rotate,
    RotateVariable,
    VibLin,
    VibRot,
    Wiggle,
)
from epsd3.errors import InputError

if TYPE_CHECKING:
    from epsd3.lexer import Command
    from epsd3.liggghts.commands.fixes import FixRecord, StepperParts
    from epsd3.liggghts.script import ScriptRunner

__all__ = ["build", "define", "remove", "variables"]

#: ``fix mesh/surface`` styles whose mesh a mover can move (``dynamic_cast<FixMesh*>``).
_MESH_STYLES = ("mesh/surface", "mesh/surface/planar")


def _warn(runner: ScriptRunner, text: str, source: str) -> None:
    runner.message(f"WARNING: {text} (./src/{source})")


class _Words:
    """The words of a mover from its style (``arg[0]``), read as its constructor does."""

    def __init__(self, runner: ScriptRunner, cmd: Command, words: Sequence[str],
                 source: str) -> None:
        self.runner, self.cmd, self.words, self.source = runner, cmd, words, source

    def count(self, need: int, style: str, line: int, *, exact: bool = True,
              warning: str | None = None) -> None:
        """``narg < need``: LIGGGHTS' error; ``narg > need``: its warning (line + 2)."""
        if len(self.words) < need:
            raise self.cmd.error(f"Not enough arguments for movement type {style}")
        if exact and len(self.words) > need:
            text = warning or (f"Movement type {style} requires only {need} arguments, "
                               "excess arguments will be ignored")
            _warn(self.runner, text, f"{self.source}:{line + 2}")

    def keyword(self, k: int, key: str) -> None:
        if self.words[k] != key:
            raise self.cmd.error(f"Expected keyword '{key}'")

    def vector(self, k: int) -> tuple[float, float, float]:
        return (self.number(k), self.number(k + 1), self.number(k + 2))

    def number(self, k: int) -> float:
        return self.cmd.to_float(self.words[k])

    def variable(self, k: int, which: int, style: str) -> str:
        """``&arg[k][2]`` looked up (``Variable::find``): the name after its two first
        characters, whatever they are."""
        word = self.words[k]
        if len(word) < 2:
            raise self.cmd.unsupported(f"fix move/mesh {style}: the word {word!r} is shorter "
                                       "than 'v_' (LIGGGHTS 3.8.0 reads past its end)")
        name = word[2:]
        if name not in self.runner.variables:
            raise self.cmd.error(f"Variable name {which} for fix move/mesh {style} does not "
                                 "exist")
        return name


def _equal(runner: ScriptRunner, cmd: Command, name: str) -> Callable[[], float]:
    """``Variable::compute_equal`` of variable ``name`` now, as a callable."""
    def value() -> float:
        if name not in runner.variables:  # deleted since: the setup's check
            raise cmd.error(f"Variable {name} for fix move/mesh does not exist")
        if runner.variables.style(name) != "equal":
            raise cmd.unsupported(f"fix move/mesh with the {runner.variables.style(name)}-"
                                  f"style variable {name} is not followed (use equal-style)")
        return float(runner.variables.evaluate(name, runner))
    return value


def _linear(w: _Words) -> Mover:
    w.count(4, "linear", 71)
    return Linear(w.vector(1))


def _linear_variable(w: _Words) -> Mover:
    w.count(4, "linear/variable", 123)
    names = [w.variable(k, k, "linear/variable") for k in (1, 2, 3)]
    parts = [_equal(w.runner, w.cmd, n) for n in names]
    return LinearVariable(lambda: tuple(f() for f in parts))


def _wiggle(w: _Words) -> Mover:
    w.count(7, "wiggle", 234)
    w.keyword(1, "amplitude")
    amplitude = w.vector(2)
    w.keyword(5, "period")
    return Wiggle(amplitude, w.number(6))


def _origin_axis(w: _Words) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    w.keyword(1, "origin")
    origin = w.vector(2)
    w.keyword(5, "axis")
    return origin, w.vector(6)


def _rotate(w: _Words) -> Mover:
    w.count(11, "rotate", 71)
    origin, axis = _origin_axis(w)
    w.keyword(9, "period")
    return Rotate(origin, axis, w.number(10))


def _rotate_variable(w: _Words) -> Mover:
    w.count(11, "rotate/variable", 149)
    origin, axis = _origin_axis(w)
    w.keyword(9, "omega")
    name = w.variable(10, 1, "rotate/variable")
    return RotateVariable(origin, axis, _equal(w.runner, w.cmd, name))


def _riggle(w: _Words) -> Mover:
    w.count(13, "riggle", 257)
    origin, axis = _origin_axis(w)
    w.keyword(9, "period")
    period = w.number(10)
    w.keyword(11, "amplitude")
    return Riggle(origin, axis, period, w.number(12))


def _harmonics(w: _Words, first: int, order: int, style: str
               ) -> tuple[list[float], list[float], list[float]]:
    """The ``order`` amplitudes, phases and periods from word ``first`` (the amplitudes)."""
    if len(w.words) < first + 2 + 3 * order:
        raise w.cmd.unsupported(f"fix move/mesh {style} needs {order} periods after 'period' "
                                "(LIGGGHTS 3.8.0 reads past its arguments)")
    w.keyword(first + order, "phase")
    w.keyword(first + 1 + 2 * order, "period")
    return ([w.number(first + j) for j in range(order)],
            [w.number(first + 1 + order + j) for j in range(order)],
            [w.number(first + 2 + 2 * order + j) for j in range(order)])


def _order_range(w: _Words, order: int) -> None:
    if order > 30 or order < 1:
        raise w.cmd.error("order can be at most 30 and must be greater 0")


def _viblin(w: _Words) -> Mover:
    if len(w.words) < 7:
        raise w.cmd.error("Not enough arguments for movement type viblin")
    w.keyword(5, "order")
    order = w.cmd.to_int(w.words[6])
    w.count(10 + 2 * order, "viblin", 301, warning="Movement type wiggle requires only (10 + "
            "2*$order) arguments, excess arguments will be ignored")
    _order_range(w, order)
    w.keyword(1, "axis")
    axis = w.vector(2)
    w.keyword(7, "amplitude")
    return VibLin(axis, *_harmonics(w, 8, order, "viblin"))


def _vibrot(w: _Words) -> Mover:
    if len(w.words) < 11:
        raise w.cmd.error("Not enough arguments for movement type vibrot")
    w.keyword(9, "order")
    order = w.cmd.to_int(w.words[10])
    _order_range(w, order)
    w.count(14 + 2 * order, "vibrot", 345, warning="Movement type vibrot requires only (14 + "
            "2*$order) arguments, excess arguments will be ignored")
    origin, axis = _origin_axis(w)
    w.keyword(11, "amplitude")
    return VibRot(origin, axis, *_harmonics(w, 12, order, "vibrot"))


#: Mover style -> its reader and its source file (every style of :data:`MOVERS`).
_READERS: dict[str, tuple[Callable[[_Words], Mover], str]] = {
    "linear": (_linear, "mesh_mover_linear.cpp"),
    "linear/variable": (_linear_variable, "mesh_mover_linear.cpp"),
    "wiggle": (_wiggle, "mesh_mover_linear.cpp"),
    "viblin": (_viblin, "mesh_mover_linear.cpp"),
    "rotate": (_rotate, "mesh_mover_rotation.cpp"),
    "rotate/variable": (_rotate_variable, "mesh_mover_rotation.cpp"),
    "riggle": (_riggle, "mesh_mover_rotation.cpp"),
    "vibrot": (_vibrot, "mesh_mover_rotation.cpp"),
}


def define(runner: ScriptRunner, rec: FixRecord, words: Sequence[str]) -> None:
    """``FixMoveMesh::FixMoveMesh``: the mesh, the mover's words, the registration."""
    cmd = rec.cmd
    if len(cmd.args) < 6:
        raise cmd.error("Illegal fix move/mesh command, you need to specify a mesh")
    if words[0] != "mesh":
        raise cmd.error("Illegal fix move/mesh command, expecting keyword 'mesh'")
    mesh_rec = runner.fixes.get(words[1])
    if mesh_rec is None or mesh_rec.style not in _MESH_STYLES:
        raise cmd.error("Illegal fix move/mesh command, illegal mesh ID provided")
    reader = _READERS.get(words[2])
    if reader is None:
        raise cmd.error("Mesh movement type not available")
    try:
        mover = reader[0](_Words(runner, cmd, words[2:], reader[1]))
    except InputError as exc:  # a value the mover refuses (a zero period: LIGGGHTS divides)
        raise cmd.unsupported(f"fix move/mesh {words[2]}: {exc}") from None
    if mesh_rec.data.get("surface_vel") is not None:  # the velocity is set once, at rest
        raise cmd.error("Illegal fix move/mesh command, cannot apply move to a mesh using "
                        "keywords 'velocity' or 'angular_velocity'")
    old = runner.fixes.get(rec.fix_id)
    if old is not None:  # Modify::add_fix: the old fix's pre_delete, then the new one
        remove(runner, old)
    mesh = mesh_rec.data["mesh"]
    stack = next((r.data["motion"].stack for r in runner.fixes.values()
                  if r.style == "move/mesh" and r is not old
                  and r.data["motion"].mesh is mesh), None)
    rec.data["motion"] = MeshMotion(MeshStack(mesh) if stack is None else stack, mover)


def remove(runner: ScriptRunner, rec: FixRecord) -> None:
    """``FixMoveMesh::pre_delete`` (``unfix`` or a fix given again)."""
    try:
        rec.data["motion"].remove()
    except InputError as exc:
        raise rec.cmd.error(str(exc)) from None


def build(runner: ScriptRunner, rec: FixRecord, parts: StepperParts) -> None:
    """The fix for the stepper, before or after ``fix nve/sphere`` as in the fix order."""
    motion: MeshMotion = rec.data["motion"]
    order = list(runner.fixes)
    nve = [k for k, r in enumerate(runner.fixes.values()) if r.style == "nve/sphere"]
    motion.before_integrator = bool(nve) and order.index(rec.fix_id) < nve[0]
    parts.fixes.append(motion)


def variables(rec: FixRecord) -> list[str]:
    """The ``v_name`` words the mover evaluates at every step."""
    mover = rec.data["motion"].mover
    if isinstance(mover, (LinearVariable, RotateVariable)):
        return [w for w in rec.cmd.args[6:] if w.startswith("v_")]
    return []
