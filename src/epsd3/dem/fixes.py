"""Post-force fixes: ``fix gravity``, ``fix addforce``, ``fix enforce2d``, and what a fix is.

A fix is anything with a :attr:`~Fix.hook` and the method that hook names, as a LIGGGHTS
fix has a mask of the integration stages it joins (``src/fix.h``). Five hooks exist:

``"post_force"``
    ``fix.post_force(sim)`` runs after the pair forces, in the order the fixes were given.
``"wall"``
    A wall (:class:`~epsd3.dem.walls.Wall`): :class:`~epsd3.dem.simulation.Simulation`
    evaluates its contacts with the scene's contact model at that place in the order.
``"pre_exchange"``
    LIGGGHTS' ``pre_exchange`` (an insertion): ``fix.setup(sim)`` at the end of each run
    setup; at a step that equals ``fix.next_reneighbor`` (an int) the neighbor list is
    rebuilt, and before every rebuild, after the drift, ``fix.pre_exchange(sim)`` runs and
    may add particles (:meth:`~epsd3.dem.simulation.Simulation.add_particles`).
``"initial_integrate"``
    LIGGGHTS' ``initial_integrate`` beside ``fix nve/sphere`` (a moving mesh,
    :class:`~epsd3.dem.mesh_motion.MeshMotion`): ``fix.setup(sim)`` at each run setup,
    ``fix.initial_integrate(sim)`` at the start of every step, before the drift when
    ``fix.before_integrator`` is true and after it otherwise, in the order of the fixes.
``"mesh_wall"``
    A wall of triangle meshes (:class:`~epsd3.dem.mesh_wall.MeshWall`): its contacts are
    evaluated at its place in the order, its lists rebuilt at every neighbor build.

A new fix is one class here (or anywhere: :class:`Fix` is a protocol) and one row in the
script runner's table of fix styles.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING, ClassVar, Literal, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from epsd3.errors import InputError

if TYPE_CHECKING:  # the same layer: a fix reads the simulation it is applied to
    from epsd3.dem.simulation import Simulation

__all__ = ["AddForce", "Enforce2D", "Fix", "Gravity", "Hook"]

#: The integration stages a fix can join.
Hook = Literal["post_force", "wall", "pre_exchange", "mesh_wall", "initial_integrate"]


class Fix(Protocol):
    """What :class:`~epsd3.dem.simulation.Simulation` needs of a fix.

    Attributes
    ----------
    hook : {"post_force", "wall", "pre_exchange", "mesh_wall", "initial_integrate"}
        Where in the step the fix acts. A ``"post_force"`` fix also has
        ``post_force(sim) -> None``, which changes ``sim.particles`` in place; a
        ``"wall"`` fix is a :class:`~epsd3.dem.walls.Wall`; a ``"pre_exchange"`` fix has
        ``next_reneighbor``, ``setup(sim)`` and ``pre_exchange(sim)`` (module notes).
    """

    hook: ClassVar[Hook]


def _finite_vector(name: str, value: ArrayLike) -> None:
    v = np.asarray(value, dtype=np.float64)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise InputError(f"`{name}` must be 3 finite numbers, got {value!r}")


@dataclass(frozen=True)
class Gravity:
    """``fix gravity``: ``f += m g`` for the particles of ``group`` (all by default).

    Parameters
    ----------
    acceleration : tuple of 3 floats
        ``g`` in m/s^2 (LIGGGHTS: magnitude times the normalised direction).
    group : tuple of int, optional
        Particle indices.
    """

    hook: ClassVar[Hook] = "post_force"
    acceleration: tuple[float, float, float]
    group: tuple[int, ...] | None = None

    def __post_init__(self) -> None:
        _finite_vector("acceleration", self.acceleration)

    @classmethod
    def liggghts(cls, magnitude: float, direction: ArrayLike,
                 group: tuple[int, ...] | None = None) -> Gravity:
        """``fix ID group gravity MAG vector X Y Z``, with LIGGGHTS' arithmetic."""
        d = np.asarray(direction, dtype=np.float64)
        length = float(np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]))
        if not (length > 0 and math.isfinite(length) and math.isfinite(magnitude)):
            raise InputError(f"`acceleration` must be 3 finite numbers: the direction "
                             f"{tuple(d.tolist())} must be finite and non-zero and the "
                             f"magnitude {magnitude!r} finite")
        return cls(tuple(float(magnitude * (c / length)) for c in d), group)

    @cached_property
    def _column(self) -> NDArray[np.float64]:
        """``g`` as a (3, 1) column in m/s^2, made once."""
        return np.asarray(self.acceleration, dtype=np.float64)[:, None]

    def post_force(self, sim: Simulation) -> None:
        """Add ``m g`` to the force of each particle of the group, in N."""
        p = sim.particles
        g = self._column
        if self.group is None:  # all particles: the same sums without fancy indexing
            p.force += p.mass * g
        else:
            idx = np.asarray(self.group, np.int64)
            p.force[:, idx] += p.mass[idx] * g


@dataclass(frozen=True)
class AddForce:
    """``fix addforce``: a constant force, or one computed from the state every step.

    Parameters
    ----------
    force : tuple of 3 floats, or callable
        A constant force in N added to each particle of ``group``, or a function
        ``force(sim) -> ndarray (3, n)`` in N for all particles (called in post_force).
    group : tuple of int, optional
        Particle indices (constant force only; all by default).
    """

    hook: ClassVar[Hook] = "post_force"
    force: tuple[float, float, float] | Callable[[Simulation], NDArray[np.float64]]
    group: tuple[int, ...] | None = None

    def __post_init__(self) -> None:
        if not callable(self.force):
            _finite_vector("force", self.force)

    def post_force(self, sim: Simulation) -> None:
        """Add the force (N) to the particles of the group."""
        p = sim.particles
        if callable(self.force):
            p.force += self.force(sim)
        else:
            idx = np.arange(p.n) if self.group is None else np.asarray(self.group, np.int64)
            p.force[:, idx] += np.asarray(self.force, dtype=np.float64)[:, None]


@dataclass(frozen=True)
class Enforce2D:
    """``fix enforce2d``: zero v_z, f_z, omega_x, omega_y, torque_x, torque_y.

    LIGGGHTS applies it in post_force; define it after the other fixes, as there.
    """

    hook: ClassVar[Hook] = "post_force"

    def post_force(self, sim: Simulation) -> None:
        """Zero the out-of-plane components of every particle."""
        p = sim.particles
        p.v[2] = 0.0
        p.force[2] = 0.0
        p.omega[:2] = 0.0
        p.torque[:2] = 0.0
