"""Walls: what any wall declares (:class:`Wall`), and the planar walls of LIGGGHTS.

A wall is a fix with ``hook = "wall"`` that declares its geometry: the gap of each particle,
the vector from its contact point to each touching centre, its surface velocity there and
its material type. The contact model reads only that, as LAMMPS' ``fix wall/gran/region``
reads only the contact geometry of its region, so any wall shape works with any law.

A primitive ``xplane``/``yplane``/``zplane`` at an offset repels particles from both of
its sides (``src/primitive_wall_definitions.h``). Contact is ``d <= 0`` (non-strict)
with ``d = |x_axis - offset| - R``; the wall history of a particle is zeroed at the
first step it is separated (spec 2.2 and 6.2).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from epsd3.dem.fixes import Hook
from epsd3.errors import InputError

__all__ = ["AXES", "PlaneWall", "Wall"]

#: LIGGGHTS primitive keyword -> axis index.
AXES = {"xplane": 0, "yplane": 1, "zplane": 2}


class Wall(Protocol):
    """What the stepper needs of a wall (a fix with ``hook = "wall"``).

    Attributes
    ----------
    hook : "wall"
    material_type : int
        The wall's atom type (from 1), which picks its row of the material tables.
    shear : object or None
        None for a wall at rest: its contacts then skip the surface velocity.

    A wall also has three methods, each vectorised over particles:

    ``gap(x, radius) -> ndarray (n,)``
        Gap of every particle in m; a contact where it is ``<= 0``.
    ``centre_offset(x, idx) -> ndarray (3, m)``
        Vector from the contact point on the wall to the centres of the particles ``idx``
        (in m); its direction is the contact normal.
    ``surface_velocity(x, idx) -> ndarray (3, m)``
        Velocity of the wall surface at those contacts, in m/s (read only when
        ``shear`` is not None).
    """

    hook: ClassVar[Hook]
    material_type: int
    shear: object | None

    def gap(self, x: np.ndarray, radius: np.ndarray) -> np.ndarray: ...

    def centre_offset(self, x: np.ndarray, idx: np.ndarray) -> np.ndarray: ...

    def surface_velocity(self, x: np.ndarray, idx: np.ndarray) -> np.ndarray: ...


@dataclass(frozen=True)
class PlaneWall:
    """A plane wall: a LIGGGHTS primitive plane, or a general plane through a point.

    Parameters
    ----------
    plane : {"xplane", "yplane", "zplane", "plane"}
        The LIGGGHTS primitive, or ``"plane"`` for a general plane (see :meth:`through`).
    offset : float
        Position of a primitive plane on its axis in m (unused for ``"plane"``).
    material_type : int, default 1
        The wall's atom type (``fix wall/gran ... primitive type T``), from 1.
    shear : tuple of (int, float), optional
        ``(axis, velocity)``: LIGGGHTS ``shear x 0.2``, a translational wall velocity
        in m/s that enters the tangential model only.
    point, normal : tuple of 3 floats, optional
        A point of a general plane (m) and its normal (normalised here).

    Notes
    -----
    Both kinds repel particles from both of their sides, as LIGGGHTS' primitive planes
    do. For a general plane with unit normal n through p, the signed distance of a centre
    is ``s = (x - p) . n``, the gap ``|s| - R`` and the vector from the foot point to the
    centre ``s n``; a primitive plane is the special case computed with LIGGGHTS' exact
    arithmetic.
    """

    hook: ClassVar[Hook] = "wall"
    plane: str
    offset: float = 0.0
    material_type: int = 1
    shear: tuple[int, float] | None = None
    point: tuple[float, float, float] | None = None
    normal: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        if self.plane not in (*AXES, "plane"):
            raise InputError(f"`plane` must be one of {sorted(AXES)} or 'plane', got "
                             f"{self.plane!r}")
        if not np.isfinite(self.offset):
            raise InputError("`offset` must be finite")
        if self.material_type < 1:
            raise InputError("`material_type` must be >= 1 (atom types start from 1)")
        if self.shear is not None and (self.shear[0] not in (0, 1, 2)
                                       or not np.isfinite(self.shear[1])):
            raise InputError("`shear` must be (axis 0, 1 or 2, finite velocity in m/s)")
        if self.plane == "plane":
            if self.point is None or self.normal is None:
                raise InputError("a general plane needs `point` and `normal` "
                                 "(use PlaneWall.through)")
            n = np.asarray(self.normal, dtype=np.float64)
            length = float(np.sqrt(n @ n))
            if not (np.all(np.isfinite(n)) and length > 0) or not np.all(
                    np.isfinite(self.point)):
                raise InputError("`normal` must be a finite non-zero vector and `point` finite")
            object.__setattr__(self, "normal", tuple(float(c) for c in n / length))
            object.__setattr__(self, "point", tuple(float(c) for c in self.point))

    @classmethod
    def through(cls, point: ArrayLike, normal: ArrayLike, *, material_type: int = 1,
                shear: tuple[int, float] | None = None) -> PlaneWall:
        """A general plane through ``point`` (m) with ``normal`` (any length)."""
        return cls("plane", 0.0, material_type, shear, tuple(np.asarray(point, float)),
                   tuple(np.asarray(normal, float)))

    @property
    def axis(self) -> int:
        """Index of the coordinate axis a primitive plane is perpendicular to."""
        return AXES[self.plane]

    @property
    def velocity(self) -> NDArray[np.float64]:
        """Translational wall velocity (3,) in m/s."""
        vel = np.zeros(3)
        if self.shear is not None:
            vel[self.shear[0]] = self.shear[1]
        return vel

    def surface_velocity(self, x: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """:attr:`velocity` at the contacts of the particles ``idx``, shape (3, m), in m/s."""
        return np.repeat(self.velocity[:, None], idx.size, axis=1)

    def gap(self, x: np.ndarray, radius: np.ndarray) -> np.ndarray:
        """Gap of every particle in m, ``|distance| - R``; contact where it is ``<= 0``.

        Parameters
        ----------
        x : ndarray, shape (3, n)
            Positions in m.
        radius : ndarray, shape (n,)
            Radii in m.
        """
        if self.plane == "plane":
            return np.abs(self._signed(x)) - radius
        # resolveContact of src/primitive_wall_definitions.h: pos - offset - R above the
        # plane, offset - pos - R below; |pos - offset| is either difference exactly
        gap = np.subtract(x[self.axis], self.offset)
        np.abs(gap, out=gap)
        gap -= radius
        return gap

    def centre_offset(self, x: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """Vector (3, m) from the foot point on the plane to the centres of ``idx``, in m."""
        delta = np.zeros((3, idx.size))
        if self.plane == "plane":
            delta[...] = self._signed(np.take(x, idx, axis=1)) * np.asarray(self.normal)[:, None]
        else:
            delta[self.axis] = -(self.offset - x[self.axis, idx])
        return delta

    def _signed(self, x: np.ndarray) -> np.ndarray:
        n, p = self.normal, self.point
        return (x[0] - p[0]) * n[0] + (x[1] - p[1]) * n[1] + (x[2] - p[2]) * n[2]
