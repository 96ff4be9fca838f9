"""Walls: what any wall declares (:class:`Wall`), and LIGGGHTS' primitive walls.

A wall is a fix with ``hook = "wall"`` that declares its geometry: the gap of each particle,
the vector from its contact point to each touching centre, its surface velocity there, its
material type and the particles it acts on (its group). The contact model reads only that,
as LAMMPS' ``fix wall/gran/region`` reads only the contact geometry of its region, so any
wall shape works with any law.

A primitive ``xplane``/``yplane``/``zplane`` at an offset repels particles from both of
its sides (``src/primitive_wall_definitions.h``). Contact is ``d <= 0`` (non-strict)
with ``d = |x_axis - offset| - R``; the wall history of a particle is zeroed at the
first step it is separated (spec 2.2 and 6.2). A primitive ``xcylinder``/``ycylinder``/
``zcylinder`` (:class:`CylinderWall`) repels particles from both sides of its surface,
inside and outside.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from epsd3.dem.fixes import Hook
from epsd3.errors import InputError

__all__ = ["AXES", "CYLINDER_AXES", "CylinderWall", "PlaneWall", "Wall", "group_mask"]

#: LIGGGHTS primitive keyword -> axis index.
AXES = {"xplane": 0, "yplane": 1, "zplane": 2}
#: LIGGGHTS cylinder primitive keyword -> index of its axis.
CYLINDER_AXES = {"xcylinder": 0, "ycylinder": 1, "zcylinder": 2}
_ON_AXIS = 1e-13  # MathExtraLiggghts::compDouble(dist, 0.0): a centre "on" a cylinder's axis


class Wall(Protocol):
    """What the stepper needs of a wall (a fix with ``hook = "wall"``).

    Attributes
    ----------
    hook : "wall"
    material_type : int
        The wall's atom type (from 1), which picks its row of the material tables.
    shear : object or None
        None for a wall at rest: its contacts then skip the surface velocity.
    group : tuple of int or None, optional
        The indices of the particles the wall acts on (LIGGGHTS' group mask test), None for
        all; a wall without this attribute acts on all. The others neither touch it nor
        have their wall history changed.

    A wall also has three methods, each vectorised over particles:

    ``gap(x, radius) -> ndarray (n,)``
        Gap of every particle in m; a contact where it is ``<= 0``.
    ``centre_offset(x, idx) -> ndarray (3, m)``
        Vector from the contact point on the wall to the centres of the particles ``idx``
        (in m); its direction is the contact normal.
    ``surface_velocity(x, idx) -> ndarray (3, m)``
        Velocity of the wall surface at those contacts, in m/s (read only when
        ``shear`` is not None).

    and, optionally, a fourth:

    ``near(x, radius, skin) -> ndarray of bool (n,)``
        The particles the wall lists at a neighbor build (LIGGGHTS'
        ``PrimitiveWall::buildNeighList``): until the next build only they can touch it or
        have their wall history cleared. A wall without ``near`` lists every particle.
    """

    hook: ClassVar[Hook]
    material_type: int
    shear: object | None

    def gap(self, x: np.ndarray, radius: np.ndarray) -> np.ndarray: ...

    def centre_offset(self, x: np.ndarray, idx: np.ndarray) -> np.ndarray: ...

    def surface_velocity(self, x: np.ndarray, idx: np.ndarray) -> np.ndarray: ...


def group_mask(wall: Wall, n: int) -> np.ndarray | None:
    """The mask (n,) of the particles ``wall`` acts on (its ``group``), None for all.

    Raises
    ------
    InputError
        If the group names a particle index >= ``n``.
    """
    group = getattr(wall, "group", None)
    if group is None:
        return None
    idx = np.asarray(group, np.int64)
    if idx.size and idx.max() >= n:
        raise InputError(f"a wall's `group` holds particle index {int(idx.max())}, but there "
                         f"are {n} particles")
    mask = np.zeros(n, bool)
    mask[idx] = True
    return mask


def _check_common(wall: PlaneWall | CylinderWall) -> None:
    """Refuse a bad material type, ``shear`` or ``group`` (what every primitive takes)."""
    if wall.material_type < 1:
        raise InputError("`material_type` must be >= 1 (atom types start from 1)")
    if wall.shear is not None and (wall.shear[0] not in (0, 1, 2)
                                   or not np.isfinite(wall.shear[1])):
        raise InputError("`shear` must be (axis 0, 1 or 2, finite velocity in m/s)")
    if wall.group is not None:
        idx = np.asarray(wall.group)
        if idx.ndim != 1 or (idx.size and (idx.dtype.kind not in "iu" or idx.min() < 0)):
            raise InputError("`group` must be a tuple of particle indices (integers >= 0)")
        object.__setattr__(wall, "group", tuple(int(k) for k in idx))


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
    group : tuple of int, optional
        Indices of the particles the wall acts on (``fix ID group wall/gran``; all by
        default).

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
    group: tuple[int, ...] | None = None

    def __post_init__(self) -> None:
        if self.plane not in (*AXES, "plane"):
            raise InputError(f"`plane` must be one of {sorted(AXES)} or 'plane', got "
                             f"{self.plane!r}")
        if not np.isfinite(self.offset):
            raise InputError("`offset` must be finite")
        _check_common(self)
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
                shear: tuple[int, float] | None = None,
                group: tuple[int, ...] | None = None) -> PlaneWall:
        """A general plane through ``point`` (m) with ``normal`` (any length)."""
        return cls("plane", 0.0, material_type, shear, tuple(np.asarray(point, float)),
                   tuple(np.asarray(normal, float)), group)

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

    def near(self, x: np.ndarray, radius: np.ndarray, skin: float) -> NDArray[np.bool_]:
        """The particles within ``R + skin`` of the plane (``Plane<dim>::resolveNeighlist``:
        ``|x_axis - offset| <= R + skin``; a general plane: ``|(x - p) . n| <= R + skin``)."""
        reach = radius + skin  # LIGGGHTS' dMax = r + treshold
        if self.plane == "plane":
            return np.abs(self._signed(x)) <= reach
        return np.abs(np.subtract(x[self.axis], self.offset)) <= reach

    def centre_offset(self, x: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """Vector (3, m) from the foot point on the plane to the centres of ``idx``, in m."""
        delta = np.zeros((3, idx.size))
        if self.plane == "plane":
            delta[...] = self._signed(np.take(x, idx, axis=1)) * np.asarray(self.normal)[:, None]
        else:
            delta[self.axis] = -(self.offset - x[self.axis].take(idx))
        return delta

    def _signed(self, x: np.ndarray) -> np.ndarray:
        n, p = self.normal, self.point
        return (x[0] - p[0]) * n[0] + (x[1] - p[1]) * n[1] + (x[2] - p[2]) * n[2]


@dataclass(frozen=True)
class CylinderWall:
    """A LIGGGHTS primitive cylinder: ``primitive type T xcylinder|ycylinder|zcylinder R C1 C2``.

    Parameters
    ----------
    cylinder : {"xcylinder", "ycylinder", "zcylinder"}
        The primitive; its axis is parallel to x, y or z.
    radius : float
        Radius of the cylinder surface in m. LIGGGHTS takes any number: 0 is a line that
        repels, a negative radius has no inside (every centre is outside, at ``dist - R``).
    c1, c2 : float
        Where the axis crosses the plane of the other two coordinates, in m, in LIGGGHTS'
        order: for an axis along index a, ``c1`` is on axis ``(a + 1) % 3`` and ``c2`` on
        ``(a + 2) % 3`` (``Dim<dim>`` of ``src/primitive_wall_definitions.h``). So
        ``xcylinder R y z`` and ``zcylinder R x y``, but ``ycylinder R z x``: a ycylinder's
        first centre coordinate is its z, not its x.
    material_type : int, default 1
        The wall's atom type, from 1.
    shear : tuple of (int, float), optional
        ``(dim, vshear)``, LIGGGHTS ``shear x|y|z V``. Along the axis (``zcylinder`` with
        ``shear z V``) the surface moves along the axis at V m/s. Any other dim makes the
        cylinder spin about its axis: LIGGGHTS takes V as an angular velocity (rad/s,
        counter-clockwise about the positive axis for V > 0) and the surface velocity of a
        contact as ``(V e_axis) x r`` with r the radial vector from the axis to the
        particle's centre (not to the contact point), see :meth:`surface_velocity`.
    group : tuple of int, optional
        Indices of the particles the wall acts on (all by default).

    Notes
    -----
    ``Cylinder<dim>::resolveContact``: with ``dy, dz`` the centre's offsets from the axis
    and ``dist = sqrt(dy*dy + dz*dz)``, a centre outside (``dist > R``) has the gap
    ``dist - R - r`` and a centre inside ``R - dist - r``: the surface repels particles
    from both sides. The vector from the contact point to the centre is ``(dy, dz) (dist -
    R)/dist`` outside and ``-(dy, dz) (R - dist)/dist`` inside, with an axial component of
    -0.0 (LIGGGHTS negates its 0.0). A centre within 1e-13 m of the axis
    (``compDouble(dist, 0)``) is a contact with gap 0 and a zero vector, as in LIGGGHTS
    (its forces are 0 or NaN there; no particle gets there in practice).
    """

    hook: ClassVar[Hook] = "wall"
    cylinder: str
    radius: float
    c1: float = 0.0
    c2: float = 0.0
    material_type: int = 1
    shear: tuple[int, float] | None = None
    group: tuple[int, ...] | None = None

    def __post_init__(self) -> None:
        if self.cylinder not in CYLINDER_AXES:
            raise InputError(f"`cylinder` must be one of {sorted(CYLINDER_AXES)}, got "
                             f"{self.cylinder!r}")
        if not (np.isfinite(self.radius) and np.isfinite(self.c1) and np.isfinite(self.c2)):
            raise InputError("`radius`, `c1` and `c2` must be finite")
        _check_common(self)

    @property
    def axis(self) -> int:
        """Index of the coordinate axis the cylinder's axis is parallel to."""
        return CYLINDER_AXES[self.cylinder]

    def _radial(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``dy, dz, dist`` of ``calcRadialDistance`` for the centres ``x`` (3, m)."""
        a = self.axis
        dy = x[(a + 1) % 3] - self.c1
        dz = x[(a + 2) % 3] - self.c2
        dist = dy * dy
        dist += dz * dz
        np.sqrt(dist, out=dist)
        return dy, dz, dist

    def gap(self, x: np.ndarray, radius: np.ndarray) -> np.ndarray:
        """Gap of every particle in m (``dist - R - r`` outside, ``R - dist - r`` inside);
        contact where it is ``<= 0``.

        Parameters
        ----------
        x : ndarray, shape (3, n)
            Positions in m.
        radius : ndarray, shape (n,)
            Radii in m.
        """
        _, _, dist = self._radial(x)
        # dist - R outside, R - dist inside: |dist - R| is either difference exactly
        gap = np.subtract(dist, self.radius)
        np.abs(gap, out=gap)
        gap -= radius
        gap[dist < _ON_AXIS] = 0.0
        return gap

    def near(self, x: np.ndarray, radius: np.ndarray, skin: float) -> NDArray[np.bool_]:
        """The particles LIGGGHTS lists at a build (``Cylinder<dim>::resolveNeighlist``).

        That test is ``dMax < dist || -dMax < dist`` with ``dist = sqrt(dy^2 + dz^2) - R``
        and ``dMax = r + skin``: it lists every centre outside the cylinder and those
        inside that are within ``r + skin`` of its surface (the first condition is in the
        second). Reproduced as LIGGGHTS has it, so the same particles are listed.
        """
        _, _, dist = self._radial(x)
        dist -= self.radius
        reach = radius + skin
        return -reach < dist

    def centre_offset(self, x: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """Vector (3, m) from the contact point on the cylinder to the centres of ``idx``, m."""
        a = self.axis
        dy, dz, dist = self._radial(np.take(x, idx, axis=1))
        outside = dist > self.radius
        on_axis = dist < _ON_AXIS
        with np.errstate(divide="ignore", invalid="ignore"):  # on the axis: set below
            fact = np.abs(dist - self.radius) / dist
            dy *= fact
            dz *= fact
        inside = ~outside  # LIGGGHTS' delta is +dy*fact inside and -dy*fact outside; negated
        dy[inside] = -dy[inside]
        dz[inside] = -dz[inside]
        delta = np.empty((3, idx.size))
        delta[a] = -0.0
        delta[(a + 1) % 3] = dy
        delta[(a + 2) % 3] = dz
        delta[:, on_axis] = -0.0
        return delta

    def surface_velocity(self, x: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """Velocity (3, m) of the wall at the contacts of the particles ``idx``, in m/s.

        ``shear`` along the axis: that velocity. Otherwise ``vectorCross3D(w, r)`` with ``w =
        V e_axis`` and LIGGGHTS' radial vector r of ``chooseCalcRadialDistance``, which puts
        ``(x_c1 - c1, x_c2 - c2)`` (the coordinates on the axes ``(a+1)%3``, ``(a+2)%3``) into
        the two non-axial components in increasing index order: for a ycylinder that is
        ``r = (z - c1, 0, x - c2)``, x and z swapped, so its spin is not about its axis
        in the tangential plane (a LIGGGHTS bug this reproduces; x- and zcylinders get the
        true radial vector).
        """
        if self.shear is None:
            return np.zeros((3, idx.size))
        dim, vshear = self.shear
        a = self.axis
        if dim == a:
            vel = np.zeros((3, idx.size))
            vel[dim] = vshear
            return vel
        xi = np.take(x, idx, axis=1)
        r = np.zeros((3, idx.size))
        slots = [k for k in range(3) if k != a]
        r[slots[0]] = xi[(a + 1) % 3] - self.c1
        r[slots[1]] = xi[(a + 2) % 3] - self.c2
        w = np.zeros(3)
        w[a] = vshear
        return np.stack([w[1] * r[2] - w[2] * r[1], w[2] * r[0] - w[0] * r[2],
                         w[0] * r[1] - w[1] * r[0]])
