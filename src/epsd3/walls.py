"""Planar walls: the LIGGGHTS ``fix wall/gran ... primitive`` planes.

A primitive ``xplane``/``yplane``/``zplane`` at an offset repels particles from both of
its sides (``src/primitive_wall_definitions.h``). Contact is ``d <= 0`` (non-strict)
with ``d = |x_axis - offset| - R``; the wall history of a particle is zeroed at the
first step it is separated (spec 2.2 and 6.2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from epsd3.errors import InputError

__all__ = ["AXES", "PlaneWall"]

#: LIGGGHTS primitive keyword -> axis index.
AXES = {"xplane": 0, "yplane": 1, "zplane": 2}


@dataclass(frozen=True)
class PlaneWall:
    """A primitive plane wall perpendicular to a coordinate axis.

    Parameters
    ----------
    plane : {"xplane", "yplane", "zplane"}
        The LIGGGHTS primitive.
    offset : float
        Position of the plane on its axis in m.
    material_type : int, default 1
        The wall's atom type (``fix wall/gran ... primitive type T``), from 1.
    shear : tuple of (int, float), optional
        ``(axis, velocity)``: LIGGGHTS ``shear x 0.2``, a translational wall velocity
        in m/s that enters the tangential model only.
    """

    plane: str
    offset: float
    material_type: int = 1
    shear: tuple[int, float] | None = None

    def __post_init__(self) -> None:
        if self.plane not in AXES:
            raise InputError(f"`plane` must be one of {sorted(AXES)}, got {self.plane!r}")
        if not np.isfinite(self.offset):
            raise InputError("`offset` must be finite")
        if self.material_type < 1:
            raise InputError("`material_type` must be >= 1 (atom types start from 1)")
        if self.shear is not None and (self.shear[0] not in (0, 1, 2)
                                       or not np.isfinite(self.shear[1])):
            raise InputError("`shear` must be (axis 0, 1 or 2, finite velocity in m/s)")

    @property
    def axis(self) -> int:
        """Index of the coordinate axis the plane is perpendicular to."""
        return AXES[self.plane]

    @property
    def velocity(self) -> NDArray[np.float64]:
        """Translational wall velocity (3,) in m/s."""
        vel = np.zeros(3)
        if self.shear is not None:
            vel[self.shear[0]] = self.shear[1]
        return vel

    def distance(self, x: np.ndarray, radius: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Gap and centre offset of every particle, as ``resolveContact`` computes them.

        Parameters
        ----------
        x : ndarray, shape (3, n)
            Positions in m.
        radius : ndarray, shape (n,)
            Radii in m.

        Returns
        -------
        gap : ndarray, shape (n,)
            ``|x_axis - offset| - R`` in m; contact where ``gap <= 0``.
        offset_axis : ndarray, shape (n,)
            ``x_axis - offset`` in m: the axis component of the vector from the foot
            point on the plane to the centre (the other components are zero).
        """
        pos = x[self.axis]
        above = pos > self.offset
        gap = np.where(above, pos - self.offset - radius, self.offset - pos - radius)
        return gap, -(self.offset - pos)
