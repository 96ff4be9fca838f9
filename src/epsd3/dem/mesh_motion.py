"""Moving meshes: LIGGGHTS 3.8.0's ``fix move/mesh`` in its order of operations.

A :class:`MeshMotion` is one ``fix move/mesh`` (``src/fix_move_mesh.cpp``): a fix with
``hook = "initial_integrate"`` that moves one :class:`~epsd3.dem.mesh.TriangleMesh` by one
movement style (a *mover*, one class each, one row of :data:`MOVERS`: ``linear``,
``linear/variable``, ``wiggle``, ``viblin`` of ``src/mesh_mover_linear.cpp``; ``rotate``,
``rotate/variable``, ``riggle``, ``vibrot`` of ``src/mesh_mover_rotation.cpp``). The
variable styles take callables, so this layer never evaluates a LIGGGHTS formula.

Every move is *incremental*, as in 3.8.0 (``MultiNodeMesh::move(dx)``,
``MultiNodeMesh::rotate(dQ, origin)``; the total-from-``node_orig`` versions exist there but no
mover calls them): each step adds ``dx`` to every node, or turns every node by the step's
quaternion ``dQ`` (``cos(phi/2)``, ``a sin(phi/2)``, ``MathExtraLiggghts::vec_quat_rotate``),
so the positions are LIGGGHTS' bits after any number of steps. The geometry the contacts
read follows LIGGGHTS too (:class:`MeshStack`): between two neighbor builds a rotation
turns the surface normals, edge vectors and edge normals by the same quaternion and a
translation leaves them, while the edge lengths and areas stay; at every run setup and
every neighbor build of a moving mesh they are computed afresh from the nodes
(``SurfaceMesh::refreshOwned``, the mesh's ``refresh``).

The order of one step (``FixMoveMesh::initial_integrate``): the fix's time ``+= dt`` (a sum,
not ``step * dt``), the first mover of a mesh zeroes the node velocities, then the mover
moves the mesh and adds its node velocity, so that stacked movers (a ``rotate`` on top of a
``linear``) add up; a move of one mover carries the reference points of itself and of the
movers defined after it on the same mesh (``FixMesh::move``, ``FixMesh::rotate``). At a run
setup (``FixMoveMesh::setup``) the time since setup restarts and the first mover zeroes the
node velocities, so a mesh wall sees a resting wall in the setup forces (spec 2.2, T11).

While a mover is registered the mesh is ``moving`` (``MultiNodeMesh::isMoving``), from the
``fix`` on: the mesh walls (:class:`~epsd3.dem.mesh_wall.MeshWall`) then refresh it at every
neighbor build, list the particles within the whole skin of its triangles, and force a build
at the next step when a node moved more than half the skin since the last one
(``FixMesh::pre_force``, ``MultiNodeMesh::decideRebuild``).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, ClassVar, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from epsd3.dem.fixes import Hook
from epsd3.errors import InputError

if TYPE_CHECKING:  # the same layer
    from epsd3.dem.simulation import Simulation

__all__ = ["MOVERS", "Linear", "LinearVariable", "Mesh", "MeshMotion", "MeshStack", "Mover",
           "Riggle", "Rotate", "RotateVariable", "VibLin", "VibRot", "Wiggle", "mesh_speed",
           "quat_rotate", "rotation_quaternion"]

_SMALL_SHIFT = 1e-20  # MeshMover::rotate: a reference point "on" the centre stays


# ----------------------------------------------------------------------------- arithmetic
def rotation_quaternion(phi: float, axis: NDArray[np.float64], *,
                        normalise: bool = True) -> NDArray[np.float64]:
    """The quaternion of a turn by ``phi`` (rad) about ``axis``.

    ``MultiNodeMesh::rotate(dAngle, axis, p)`` divides the axis by its length first
    (``vectorScalarDiv3D``: times ``1/|a|``); ``phiToQuat`` (``normalise=False``) does not.
    """
    a = np.asarray(axis, np.float64)
    if normalise:
        a = a * (1.0 / math.sqrt(float(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])))
    s = math.sin(phi * 0.5)
    return np.array([math.cos(phi * 0.5), a[0] * s, a[1] * s, a[2] * s])


def quat_rotate(v: NDArray[np.float64], q: NDArray[np.float64]) -> NDArray[np.float64]:
    """``MathExtraLiggghts::vec_quat_rotate``: ``q (0, v) q*`` for vectors ``v`` (..., 3).

    The two quaternion products of ``MathExtra::quatquat``, term by term in its order.
    """
    q0, q1, q2, q3 = (float(c) for c in q)
    v0, v1, v2 = v[..., 0], v[..., 1], v[..., 2]
    # the scalar part of (0, v) is +0.0, whose products LIGGGHTS adds too (signed zeros)
    t0 = q0 * 0.0 - q1 * v0 - q2 * v1 - q3 * v2
    t1 = q0 * v0 + 0.0 * q1 + q2 * v2 - q3 * v1
    t2 = q0 * v1 + 0.0 * q2 + q3 * v0 - q1 * v2
    t3 = q0 * v2 + 0.0 * q3 + q1 * v1 - q2 * v0
    c1, c2, c3 = -q1, -q2, -q3  # the conjugate
    out = np.empty_like(v)
    out[..., 0] = t0 * c1 + q0 * t1 + t2 * c3 - t3 * c2
    out[..., 1] = t0 * c2 + q0 * t2 + t3 * c1 - t1 * c3
    out[..., 2] = t0 * c3 + q0 * t3 + t1 * c2 - t2 * c1
    return out


def _cross(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """``vectorCross3D(a, b)`` for one vector ``a`` (3,) and vectors ``b`` (..., 3)."""
    out = np.empty_like(b)
    out[..., 0] = a[1] * b[..., 2] - a[2] * b[..., 1]
    out[..., 1] = a[2] * b[..., 0] - a[0] * b[..., 2]
    out[..., 2] = a[0] * b[..., 1] - a[1] * b[..., 0]
    return out


def _unit(axis: ArrayLike, name: str) -> NDArray[np.float64]:
    """``vectorNormalize3D``: times ``1/|a|``.

    A zero axis is refused: LIGGGHTS keeps it zero and then divides by its length at every
    turn (``MultiNodeMesh::rotate``), which makes every node NaN.
    """
    a = _vector(axis, name)
    norm = math.sqrt(float(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]))
    if not norm > 0.0:
        raise InputError(f"`{name}` must not be zero (LIGGGHTS turns the mesh into NaN), got "
                         f"{axis!r}")
    return a * (1.0 / norm)


def _vector(value: ArrayLike, name: str) -> NDArray[np.float64]:
    v = np.asarray(value, dtype=np.float64)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise InputError(f"`{name}` must be 3 finite numbers, got {value!r}")
    return v.copy()


def _positive(value: float, name: str) -> float:
    if not (math.isfinite(value) and value != 0.0):
        raise InputError(f"`{name}` must be a finite, non-zero number, got {value!r}")
    return float(value)


# ----------------------------------------------------------------------------- the stack

def _mag_squared(v: NDArray[np.float64]) -> float:
    """``|v|^2`` of a 3-vector in m^2, summed x, y, z as LIGGGHTS' ``vectorMag3DSquared``."""
    x, y, z = (float(c) for c in v)
    return x * x + y * y + z * z

class Mesh(Protocol):
    """What a mover needs of a mesh (:class:`epsd3.dem.mesh.TriangleMesh` has it).

    ``moved()`` after the nodes changed (it recomputes :attr:`center` from them, as a
    rotation does in LIGGGHTS), ``moving`` while a mover is registered (``isMoving``).
    """

    nodes: NDArray[np.float64]
    node_v: NDArray[np.float64]
    center: NDArray[np.float64]
    surface_normal: NDArray[np.float64]
    edge_vec: NDArray[np.float64]
    edge_norm: NDArray[np.float64]
    moving: bool

    def moved(self) -> None: ...


@dataclass(eq=False)
class MeshStack:
    """The movers of one mesh in the order they were defined (``FixMesh::fixMoveMeshes_``).

    Attributes
    ----------
    mesh : TriangleMesh
    motions : list of MeshMotion
        The movers registered on the mesh; the first zeroes the node velocities. While
        there is one, ``mesh.moving`` is true (``MultiNodeMesh::isMoving``), so that the
        mesh walls refresh the mesh at every build and watch its nodes
        (:class:`~epsd3.dem.mesh_wall.MeshWall`).
    """

    mesh: Mesh
    motions: list[MeshMotion] = field(default_factory=list)

    def translate(self, dx: NDArray[np.float64], caller: MeshMotion) -> None:
        """``FixMesh::move``: every node and centre ``+= dx``; then the reference points of
        ``caller`` and of the movers after it."""
        mesh = self.mesh
        mesh.nodes += dx
        centre = mesh.center + dx  # LIGGGHTS moves the centres, it does not recompute them
        mesh.moved()
        mesh.center = centre
        for motion in self.motions[self.motions.index(caller):]:
            motion.mover.carry_translation(dx)

    def rotate(self, phi: float, axis: NDArray[np.float64], origin: NDArray[np.float64],
               caller: MeshMotion) -> None:
        """``FixMesh::rotate``: every node turned by ``phi`` (rad) about ``axis`` through
        ``origin`` (``TrackingMesh::rotate(dQ, origin)``), the triangle vectors turned, the
        centres recomputed; then the reference points of ``caller`` and the movers after it."""
        mesh = self.mesh
        dq = rotation_quaternion(phi, axis)
        nodes = mesh.nodes
        shifted = float(origin[0] * origin[0] + origin[1] * origin[1]
                        + origin[2] * origin[2]) > 0.0
        if shifted:
            nodes -= origin
        nodes[...] = quat_rotate(nodes, dq)
        if shifted:
            nodes += origin
        mesh.moved()  # the centres from the turned nodes, as MultiNodeMesh::rotate
        # the element properties of frame_scale_trans_invariant (TrackingMesh::rotate)
        mesh.surface_normal = quat_rotate(mesh.surface_normal, dq)
        mesh.edge_vec = quat_rotate(mesh.edge_vec, dq)
        mesh.edge_norm = quat_rotate(mesh.edge_norm, dq)
        for motion in self.motions[self.motions.index(caller):]:
            motion.mover.carry_rotation(phi, axis, origin)


def mesh_speed(walls: Sequence[object]) -> float:
    """The largest node speed (m/s) ``fix check/timestep/gran`` counts: over the moving
    meshes of the last mesh wall (``FixCheckTimestepGran::init`` keeps the last ``fix
    wall/gran`` with meshes; its ``meshes``), 0 without one."""
    mesh_walls = [w for w in walls if getattr(w, "meshes", ())]
    if not mesh_walls:
        return 0.0
    sqr = [float(np.max(_norm_sqr(m.node_v), initial=0.0)) for m in mesh_walls[-1].meshes
           if m.moving]
    return math.sqrt(max(sqr, default=0.0))


def _norm_sqr(v: NDArray[np.float64]) -> NDArray[np.float64]:
    """``vectorMag3DSquared`` of vectors (..., 3)."""
    return v[..., 0] * v[..., 0] + v[..., 1] * v[..., 1] + v[..., 2] * v[..., 2]


# ----------------------------------------------------------------------------- movers
class Mover(ABC):
    """One movement style (``MeshMover``): its arguments and its reference point.

    Attributes
    ----------
    keyword : str
        The style's name in ``fix move/mesh``.
    reference : ndarray (3,) or None
        The reference point (``add_reference_point``: ``rotate``, ``rotate/variable``), m;
        moved with the mesh by this mover and the ones before it.
    """

    keyword: ClassVar[str]
    reference: NDArray[np.float64] | None = None

    def setup(self) -> None:  # noqa: B027 (a hook most styles leave empty, as LIGGGHTS')
        """``MeshMover::setup`` at each run setup (nothing unless the style says)."""

    @abstractmethod
    def step(self, stack: MeshStack, motion: MeshMotion, t_abs: float, t_setup: float,
             dt: float) -> None:
        """``MeshMover::initial_integrate``: move the mesh, add the node velocity.

        Parameters
        ----------
        stack : MeshStack
            The mesh and its movers.
        motion : MeshMotion
            The fix of this mover (whose stacked successors a move carries along).
        t_abs, t_setup : float
            The fix's time and its time since the run setup, s.
        dt : float
            The time step, s.
        """

    def carry_translation(self, dx: NDArray[np.float64]) -> None:
        """``MeshMover::move``: the reference point ``+= dx``."""
        if self.reference is not None:
            self.reference = self.reference + dx

    def carry_rotation(self, phi: float, axis: NDArray[np.float64],
                       centre: NDArray[np.float64]) -> None:
        """``MeshMover::rotate``: the reference point turned about ``centre`` (unless on it)."""
        ref = self.reference
        if ref is None:
            return
        tmp = ref - centre
        # |v|^2 as vectorMag3DSquared sums it, x then y then z (a BLAS dot need not)
        if _mag_squared(tmp) > _SMALL_SHIFT * _mag_squared(ref):
            q = rotation_quaternion(phi, axis, normalise=False)  # phiToQuat
            self.reference = quat_rotate(tmp, q) + centre

    def state(self) -> NDArray[np.float64]:
        """What a checkpoint keeps of the mover: the reference point (empty without one)."""
        return np.zeros(0) if self.reference is None else self.reference.copy()

    def restore(self, state: NDArray[np.float64]) -> None:
        """Put :meth:`state` back."""
        if self.reference is not None:
            self.reference = np.asarray(state, np.float64).copy()


def _add_translation(stack: MeshStack, motion: MeshMotion, vel: NDArray[np.float64],
                     dt: float) -> None:
    """Move by ``vel dt`` and add ``vel`` to every node velocity (the linear movers)."""
    stack.translate(vel * dt, motion)
    stack.mesh.node_v += vel


def _add_rotation(stack: MeshStack, motion: MeshMotion, omega: float,
                  axis: NDArray[np.float64], origin: NDArray[np.float64], dt: float) -> None:
    """Turn by ``omega dt`` about ``axis`` through ``origin`` and add ``(omega a) x (node -
    origin)`` with the turned nodes to the node velocities (the rotating movers)."""
    stack.rotate(omega * dt, axis, origin, motion)
    mesh = stack.mesh
    mesh.node_v += _cross(axis * omega, mesh.nodes - origin)


@dataclass(eq=False)
class Linear(Mover):
    """``linear VX VY VZ``: a constant velocity (m/s)."""

    keyword: ClassVar[str] = "linear"
    velocity: ArrayLike

    def __post_init__(self) -> None:
        self.velocity = _vector(self.velocity, "velocity")

    def step(self, stack: MeshStack, motion: MeshMotion, t_abs: float, t_setup: float,
             dt: float) -> None:
        _add_translation(stack, motion, np.asarray(self.velocity), dt)


@dataclass(eq=False)
class LinearVariable(Mover):
    """``linear/variable v_X v_Y v_Z``: the velocity (m/s) from ``velocity()``, called at each
    setup and each step (``Variable::compute_equal`` of the three variables, in order)."""

    keyword: ClassVar[str] = "linear/variable"
    velocity: Callable[[], Sequence[float]]
    current: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))

    def setup(self) -> None:
        self.current = _vector(self.velocity(), "velocity")

    def step(self, stack: MeshStack, motion: MeshMotion, t_abs: float, t_setup: float,
             dt: float) -> None:
        self.current = _vector(self.velocity(), "velocity")
        _add_translation(stack, motion, self.current, dt)


@dataclass(eq=False)
class Wiggle(Mover):
    """``wiggle amplitude AX AY AZ period T``: ``v = A (omega cos(omega t))`` (m, s)."""

    keyword: ClassVar[str] = "wiggle"
    amplitude: ArrayLike
    period: float

    def __post_init__(self) -> None:
        self.amplitude = _vector(self.amplitude, "amplitude")
        self.omega = 2.0 * math.pi / _positive(self.period, "period")

    def step(self, stack: MeshStack, motion: MeshMotion, t_abs: float, t_setup: float,
             dt: float) -> None:
        vel = np.asarray(self.amplitude) * (self.omega * math.cos(self.omega * t_abs))
        _add_translation(stack, motion, vel, dt)


@dataclass(eq=False)
class VibLin(Mover):
    """``viblin axis AX AY AZ order N amplitude A1.. phase P1.. period T1..``: the velocity
    ``-sum A_j omega_j sin(omega_j t + P_j)`` along the unit axis (m, rad, s)."""

    keyword: ClassVar[str] = "viblin"
    axis: ArrayLike
    amplitude: Sequence[float]
    phase: Sequence[float]
    period: Sequence[float]

    def __post_init__(self) -> None:
        self.axis = _unit(self.axis, "axis")
        self.harmonics = _harmonics(self.amplitude, self.phase, self.period)

    def step(self, stack: MeshStack, motion: MeshMotion, t_abs: float, t_setup: float,
             dt: float) -> None:
        _add_translation(stack, motion, np.asarray(self.axis) * _vib_speed(self.harmonics,
                                                                           t_abs), dt)


def _harmonics(amplitude: Sequence[float], phase: Sequence[float],
               period: Sequence[float]) -> tuple[tuple[float, float, float], ...]:
    """``(A_j, phi_j, omega_j = 2 pi / T_j)`` of ``viblin``/``vibrot`` (1 to 30 of them)."""
    if not 1 <= len(amplitude) <= 30 or not len(amplitude) == len(phase) == len(period):
        raise InputError("`amplitude`, `phase` and `period` must hold the same number (1 to "
                         f"30) of harmonics, got {len(amplitude)}, {len(phase)}, "
                         f"{len(period)}")
    return tuple((float(a), float(p), 2.0 * math.pi / _positive(t, "period"))
                 for a, p, t in zip(amplitude, phase, period, strict=True))


def _vib_speed(harmonics: tuple[tuple[float, float, float], ...], t: float) -> float:
    """``vA = vA - A_j omega_j sin(omega_j t + phi_j)``, harmonic after harmonic."""
    v = 0.0
    for a, phi, omega in harmonics:
        v = v - a * omega * math.sin(omega * t + phi)
    return v


@dataclass(eq=False)
class Rotate(Mover):
    """``rotate origin PX PY PZ axis AX AY AZ period T``: a constant angular velocity
    ``2 pi / T`` (rad/s) about the unit axis through the reference point (m)."""

    keyword: ClassVar[str] = "rotate"
    origin: ArrayLike
    axis: ArrayLike
    period: float

    def __post_init__(self) -> None:
        self.origin = _vector(self.origin, "origin")
        self.axis = _unit(self.axis, "axis")
        self.omega = 2.0 * math.pi / _positive(self.period, "period")
        self.reference = self.origin.copy()

    def step(self, stack: MeshStack, motion: MeshMotion, t_abs: float, t_setup: float,
             dt: float) -> None:
        assert self.reference is not None
        _add_rotation(stack, motion, self.omega, np.asarray(self.axis), self.reference.copy(),
                      dt)


@dataclass(eq=False)
class RotateVariable(Mover):
    """``rotate/variable origin ... axis ... omega v_W``: the angular velocity (rad/s) from
    ``omega()``, called at construction and each step, about the unit axis through the
    reference point (m)."""

    keyword: ClassVar[str] = "rotate/variable"
    origin: ArrayLike
    axis: ArrayLike
    omega: Callable[[], float]

    def __post_init__(self) -> None:
        self.origin = _vector(self.origin, "origin")
        self.axis = _unit(self.axis, "axis")
        self.reference = self.origin.copy()
        self.current = float(self.omega())  # the constructor evaluates it once

    def step(self, stack: MeshStack, motion: MeshMotion, t_abs: float, t_setup: float,
             dt: float) -> None:
        assert self.reference is not None
        self.current = float(self.omega())
        _add_rotation(stack, motion, self.current, np.asarray(self.axis),
                      self.reference.copy(), dt)


@dataclass(eq=False)
class Riggle(Mover):
    """``riggle origin ... axis ... period T amplitude DEG``: the angular velocity
    ``omega A cos(omega t)`` about the unit axis through ``origin`` (fixed: riggle has no
    reference point); ``omega = 2 pi / T``, ``A = pi DEG / 180``."""

    keyword: ClassVar[str] = "riggle"
    origin: ArrayLike
    axis: ArrayLike
    period: float
    amplitude: float

    def __post_init__(self) -> None:
        self.origin = _vector(self.origin, "origin")
        self.axis = _unit(self.axis, "axis")
        self.omega = 2.0 * math.pi / _positive(self.period, "period")
        self.angle = math.pi * float(self.amplitude) / 180.0

    def step(self, stack: MeshStack, motion: MeshMotion, t_abs: float, t_setup: float,
             dt: float) -> None:
        rate = self.omega * self.angle * math.cos(self.omega * t_abs)
        _add_rotation(stack, motion, rate, np.asarray(self.axis), np.asarray(self.origin), dt)


@dataclass(eq=False)
class VibRot(Mover):
    """``vibrot origin ... axis ... order N amplitude A1.. phase P1.. period T1..``: the
    angular velocity ``-sum A_j omega_j sin(omega_j t + P_j)`` about the unit axis through
    ``origin`` (fixed)."""

    keyword: ClassVar[str] = "vibrot"
    origin: ArrayLike
    axis: ArrayLike
    amplitude: Sequence[float]
    phase: Sequence[float]
    period: Sequence[float]

    def __post_init__(self) -> None:
        self.origin = _vector(self.origin, "origin")
        self.axis = _unit(self.axis, "axis")
        self.harmonics = _harmonics(self.amplitude, self.phase, self.period)

    def step(self, stack: MeshStack, motion: MeshMotion, t_abs: float, t_setup: float,
             dt: float) -> None:
        _add_rotation(stack, motion, _vib_speed(self.harmonics, t_abs), np.asarray(self.axis),
                      np.asarray(self.origin), dt)


#: ``fix move/mesh`` style -> its mover (``MeshMoverStyle`` of 3.8.0, every one).
MOVERS: dict[str, type[Mover]] = {cls.keyword: cls for cls in (
    Linear, LinearVariable, Wiggle, VibLin, Rotate, RotateVariable, Riggle, VibRot)}


# ----------------------------------------------------------------------------- the fix
class MeshMotion:
    """One ``fix move/mesh``: ``mover`` moving the mesh of ``stack`` at each step.

    Parameters
    ----------
    stack : MeshStack
        The mesh and its movers; this one is registered at its end (``register_move``).
        One mesh has one stack: a new stack on a mesh that moves is refused.
    mover : Mover
    before_integrator : bool, default False
        The fix comes before ``fix nve/sphere`` in the fix order: it moves the mesh before
        the particles drift (it matters only for a variable that reads the particles).

    Attributes
    ----------
    time : float
        ``time_``: the sum of the time steps since the fix was made, s.
    time_since_setup : float
        ``time_since_setup_``, s.
    """

    hook: ClassVar[Hook] = "initial_integrate"

    def __init__(self, stack: MeshStack, mover: Mover, *, before_integrator: bool = False
                 ) -> None:
        if not stack.motions and stack.mesh.moving:
            raise InputError("the mesh is already moved by the movers of another MeshStack; "
                             "stack this mover on theirs (MeshMotion(their_stack, mover)), "
                             "as LIGGGHTS superposes the fix move/mesh of one mesh")
        self.stack, self.mover = stack, mover
        self.before_integrator = before_integrator
        self.time = 0.0
        self.time_since_setup = 0.0
        self.first = not stack.motions  # MultiNodeMesh::registerMove: the first mover
        stack.motions.append(self)
        stack.mesh.moving = True

    @classmethod
    def on(cls, mesh: Mesh, *movers: Mover) -> tuple[MeshMotion, ...]:
        """The fixes of ``movers`` stacked on ``mesh``, in that order."""
        stack = MeshStack(mesh)
        return tuple(cls(stack, m) for m in movers)

    @property
    def mesh(self) -> Mesh:
        """The moved mesh."""
        return self.stack.mesh

    def remove(self) -> None:
        """``unfix``: the node velocities zeroed, the mover unregistered.

        Raises
        ------
        InputError
            For the first mover while others are stacked on the mesh (LIGGGHTS' message).
        """
        motions = self.stack.motions
        if self.first and len(motions) > 1:
            raise InputError("Illegal deletion of a fix move/mesh. There is another fix "
                             "move/mesh command active on the same mesh. Superposed fix "
                             "move/mesh commands must be unfixed in reverse order of creation")
        self.mesh.node_v[...] = 0.0
        motions.remove(self)
        self.mesh.moving = bool(motions)

    def setup(self, sim: Simulation) -> None:
        """``FixMoveMesh::setup``: the time since setup restarts, the mover's setup, and the
        first mover zeroes the node velocities."""
        self.time_since_setup = 0.0
        self.mover.setup()
        if self.first:
            self.mesh.node_v[...] = 0.0

    def initial_integrate(self, sim: Simulation) -> None:
        """``FixMoveMesh::initial_integrate``: the times ``+= dt``, the first mover zeroes
        the node velocities, the mover moves the mesh."""
        dt = sim.dt
        self.time += dt
        self.time_since_setup += dt
        if self.first:
            self.mesh.node_v[...] = 0.0
        self.mover.step(self.stack, self, self.time, self.time_since_setup, dt)

    def state(self) -> NDArray[np.float64]:
        """What a checkpoint keeps: the two times and the mover's reference point."""
        return np.concatenate([[self.time, self.time_since_setup], self.mover.state()])

    def restore(self, state: NDArray[np.float64]) -> None:
        """Put :meth:`state` back."""
        self.time, self.time_since_setup = float(state[0]), float(state[1])
        self.mover.restore(state[2:])

    def __repr__(self) -> str:
        return f"MeshMotion({self.mover.keyword})"


# ----------------------------------------------------------------------------- checkpoints
#: The mesh arrays a moving mesh changes (its nodes and velocities, and the geometry it
#: turns between builds or computed at the last build): a checkpoint keeps them for a
#: moved mesh that no mesh wall holds (a mesh wall keeps its meshes' own).
MESH_STATE = ("nodes", "node_v", "center", "edge_vec", "edge_len", "surface_normal",
              "edge_norm", "area", "obtuse_index")


def _motions(sim: Simulation) -> list[MeshMotion]:
    return [f for f in sim.fixes if f.hook == "initial_integrate"]


def _stacks(sim: Simulation) -> list[MeshStack]:
    """The stacks of the moved meshes that no mesh wall of ``sim`` holds."""
    held = {id(m) for w in sim.fixes for m in getattr(w, "meshes", ())}
    return [s for s in {id(f.stack): f.stack for f in _motions(sim)}.values()
            if id(s.mesh) not in held]


def motion_arrays(sim: Simulation) -> dict[str, np.ndarray]:
    """The state of the moving meshes of ``sim`` as named arrays (for a checkpoint): per
    fix its times and reference point, per moved mesh outside the mesh walls
    :data:`MESH_STATE`."""
    arrays: dict[str, np.ndarray] = {}
    for k, motion in enumerate(_motions(sim)):
        arrays[f"motion.{k}"] = motion.state()
    for k, stack in enumerate(_stacks(sim)):
        for name in MESH_STATE:
            arrays[f"mesh.{k}.{name}"] = getattr(stack.mesh, name)
    return arrays


def motion_layout(sim: Simulation) -> dict[str, tuple[tuple[tuple[int, ...], ...], np.dtype]]:
    """Shapes and dtypes of :func:`motion_arrays` (for the checkpoint's checks)."""
    spec: dict[str, tuple[tuple[tuple[int, ...], ...], np.dtype]] = {}
    for k, motion in enumerate(_motions(sim)):
        spec[f"motion.{k}"] = ((motion.state().shape,), np.dtype(np.float64))
    for k, stack in enumerate(_stacks(sim)):
        for name in MESH_STATE:
            a = np.asarray(getattr(stack.mesh, name))
            spec[f"mesh.{k}.{name}"] = ((a.shape,), a.dtype)
    return spec


def restore_motion(sim: Simulation, state: dict[str, np.ndarray]) -> None:
    """Put the arrays of :func:`motion_arrays` back into the moving meshes of ``sim``."""
    for k, motion in enumerate(_motions(sim)):
        motion.restore(state[f"motion.{k}"])
    for k, stack in enumerate(_stacks(sim)):
        for name in MESH_STATE:
            setattr(stack.mesh, name, state[f"mesh.{k}.{name}"].copy())
