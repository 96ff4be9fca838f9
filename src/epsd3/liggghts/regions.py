"""Regions: LIGGGHTS 3.8.0's ``region`` styles, with the region API its commands call.

:class:`~epsd3.liggghts.region_core.Region` (``src/region.cpp``, re-exported here) holds the
API the commands call (``match``, the cut tests, the region's random points and volume); each
style is one class, with its ``inside``, ``surface_interior`` and ``surface_exterior``, and
one row of :data:`REGION_STYLES`:

=============  ==========================================================  ==================
style          words (after ``region ID``)                                 LIGGGHTS source
=============  ==========================================================  ==================
``block``      ``block xlo xhi ylo yhi zlo zhi``                           ``region_block``
``cylinder``   ``cylinder x|y|z c1 c2 radius lo hi``                       ``region_cylinder``
``sphere``     ``sphere x y z radius``                                     ``region_sphere``
``cone``       ``cone x|y|z c1 c2 radlo radhi lo hi``                      ``region_cone``
=============  ==========================================================  ==================

Bounds may be ``INF`` (:data:`BIG`) or ``EDGE`` (the box's) where LIGGGHTS allows them;
``units lattice`` scales them by the lattice spacings (the radii as LIGGGHTS does: by the x
spacing, a cone along x by the y one); ``side out`` inverts ``match`` and drops the bounding
box. The moving and rotating regions (``move``, ``rotate``) and variable radii (``v_name``)
are refused.
"""

from __future__ import annotations

import numpy as np

from epsd3.lexer import Command
from epsd3.liggghts.grammar.regions import RegionOptions
from epsd3.liggghts.region_core import BIG, SIDE_IN, Domain, Region, RegionWords

__all__ = ["BIG", "REGION_STYLES", "Block", "Cone", "Cylinder", "Domain", "Region", "Sphere",
           "make_region"]


#: The axis word of a cylinder or cone: (axis, first and second other dimension).
_AXES = {"x": (0, 1, 2), "y": (1, 0, 2), "z": (2, 0, 1)}


def _squared(d: np.ndarray) -> np.ndarray:
    """|d|^2 of vectors (3, n), summed x, y, z (NaN and inf as C has them)."""
    with np.errstate(all="ignore"):
        return d[0] * d[0] + d[1] * d[1] + d[2] * d[2]


class Block(Region):
    """``region ID block xlo xhi ylo yhi zlo zhi`` (``RegBlock``), bounds included.

    Parameters
    ----------
    name : str
    lo, hi : array_like, shape (3,)
        The corners (m; ``INF`` is -BIG / BIG).
    options, domain
        As :class:`Region`.
    """

    style = "block"
    nargs = 8

    def __init__(self, name: str, lo, hi, options: RegionOptions = SIDE_IN,
                 domain: Domain | None = None) -> None:
        super().__init__(name, options, domain)
        self.lo = np.array(lo, dtype=np.float64)
        self.hi = np.array(hi, dtype=np.float64)
        self._set_extent(list(self.lo), list(self.hi))

    @classmethod
    def from_words(cls, words: RegionWords) -> Block:
        """``RegBlock::RegBlock``: the six bounds, then ``lo <= hi``."""
        bounds = [words.bound(2 + k, k // 2, -1 if k % 2 == 0 else 1) for k in range(6)]
        lo, hi = bounds[0::2], bounds[1::2]
        if any(a > b for a, b in zip(lo, hi, strict=True)):
            raise words.error("Illegal region block command")
        return cls(words.name, lo, hi, words.options, words.domain)

    def inside(self, x: np.ndarray) -> np.ndarray:
        """``RegBlock::inside``: lo <= x <= hi in each dimension."""
        return np.all((x >= self.lo[:, None]) & (x <= self.hi[:, None]), axis=0)

    def surface_interior(self, x: np.ndarray, cut: float) -> np.ndarray:
        """``RegBlock::surface_interior``: inside and nearer than ``cut`` to a face."""
        lo, hi = self.lo[:, None], self.hi[:, None]
        near = np.any((x - lo < cut) | (hi - x < cut), axis=0)
        return self.inside(x) & near

    def surface_exterior(self, x: np.ndarray, cut: float) -> np.ndarray:
        """``RegBlock::surface_exterior``: outside or on the surface, the nearest point of
        the block (face, edge or corner) nearer than ``cut``."""
        lo, hi = self.lo[:, None], self.hi[:, None]
        far = np.any((x <= lo - cut) | (x >= hi + cut), axis=0)
        strictly_in = np.all((x > lo) & (x < hi), axis=0)
        nearest = np.where(x < lo, lo, np.where(x > hi, hi, x))
        return ~far & ~strictly_in & (np.sqrt(_squared(x - nearest)) < cut)


class _Axial(Region):
    """What a cylinder and a cone share: an axis along x, y or z through (c1, c2) in the other
    two dimensions (xyz order), from ``axis_lo`` to ``axis_hi`` (m; ``INF`` is -BIG / BIG),
    and a bounding box reaching ``reach`` (m) from the axis."""

    def __init__(self, name: str, axis: str, c1: float, c2: float, lo: float, hi: float,
                 reach: float, options: RegionOptions, domain: Domain | None) -> None:
        super().__init__(name, options, domain)
        self.axis = axis
        self.c1, self.c2, self.axis_lo, self.axis_hi = c1, c2, lo, hi
        a, d1, d2 = _AXES[axis]
        elo, ehi = [0.0] * 3, [0.0] * 3
        elo[a], ehi[a] = lo, hi
        elo[d1], ehi[d1] = c1 - reach, c1 + reach
        elo[d2], ehi[d2] = c2 - reach, c2 + reach
        self._set_extent(elo, ehi)

    @staticmethod
    def _axis_words(words: RegionWords) -> tuple[str, float, float]:
        """The axis word (LIGGGHTS' cylinder message for both styles) and c1, c2 scaled."""
        axis = words.args[2]
        if axis not in _AXES:
            raise words.error("Illegal region cylinder command")
        _, d1, d2 = _AXES[axis]
        return axis, words.scaled(3, d1), words.scaled(4, d2)

    def _radial(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(coordinate along the axis, del1, del2, distance from the axis)."""
        a, d1, d2 = _AXES[self.axis]
        del1 = x[d1] - self.c1
        del2 = x[d2] - self.c2
        return x[a], del1, del2, np.sqrt(del1 * del1 + del2 * del2)

    def _between(self, xa: np.ndarray, strict: bool = False) -> np.ndarray:
        """lo <= axial <= hi (``strict``: lo < axial < hi)."""
        if strict:
            return (xa > self.axis_lo) & (xa < self.axis_hi)
        return (xa >= self.axis_lo) & (xa <= self.axis_hi)

    def _near_ends(self, xa: np.ndarray, cut: float) -> np.ndarray:
        """Nearer than ``cut`` to an end plane, from inside."""
        return (xa - self.axis_lo < cut) | (self.axis_hi - xa < cut)

    def _far(self, xa: np.ndarray, r: np.ndarray, reach: float, cut: float) -> np.ndarray:
        """The early ``return 0`` of ``surface_exterior``: farther than ``cut`` outside."""
        return (r >= reach + cut) | (xa <= self.axis_lo - cut) | (xa >= self.axis_hi + cut)

    def _rim(self, del1: np.ndarray, del2: np.ndarray, r: np.ndarray, radius: float,
             end: np.ndarray | float) -> np.ndarray:
        """The points at distance ``radius`` from the axis in the direction of x, at axial
        position ``end``, (3, n)."""
        a, d1, d2 = _AXES[self.axis]
        p = np.empty((3, r.size))
        p[a] = end
        with np.errstate(all="ignore"):  # r = 0 or subnormal: C's inf and NaN
            p[d1] = self.c1 + del1 * radius / r
            p[d2] = self.c2 + del2 * radius / r
        return p


class Cylinder(_Axial):
    """``region ID cylinder x|y|z c1 c2 radius lo hi`` (``RegCylinder``).

    Parameters
    ----------
    name : str
    axis : str
        ``"x"``, ``"y"`` or ``"z"``.
    c1, c2 : float
        The axis position in the other two dimensions, in xyz order (m).
    radius : float
        The radius (m), > 0.
    lo, hi : float
        The ends along the axis (m), kept as ``axis_lo`` and ``axis_hi``.
    options, domain
        As :class:`Region`.
    """

    style = "cylinder"
    nargs = 8

    def __init__(self, name: str, axis: str, c1: float, c2: float, radius: float, lo: float,
                 hi: float, options: RegionOptions = SIDE_IN,
                 domain: Domain | None = None) -> None:
        super().__init__(name, axis, c1, c2, lo, hi, radius, options, domain)
        self.radius = radius

    @classmethod
    def from_words(cls, words: RegionWords) -> Cylinder:
        """``RegCylinder::RegCylinder``: axis, centre, radius (scaled by the x spacing
        whatever the axis, as LIGGGHTS does), the ends, then ``radius > 0``."""
        axis, c1, c2 = cls._axis_words(words)
        a = _AXES[axis][0]
        radius = words.scaled(5, 0)
        lo, hi = words.bound(6, a, -1), words.bound(7, a, 1)
        if radius <= 0.0:
            raise words.error("Illegal region cylinder command")
        return cls(words.name, axis, c1, c2, radius, lo, hi, words.options, words.domain)

    def inside(self, x: np.ndarray) -> np.ndarray:
        """``RegCylinder::inside``: dist <= radius and lo <= axial <= hi."""
        xa, _, _, dist = self._radial(x)
        return (dist <= self.radius) & self._between(xa)

    def surface_interior(self, x: np.ndarray, cut: float) -> np.ndarray:
        """``RegCylinder::surface_interior``: inside and near the curved surface (not on the
        axis) or an end."""
        xa, _, _, r = self._radial(x)
        inside = (r <= self.radius) & self._between(xa)
        curved = ((self.radius - r) < cut) & (r > 0.0)
        return inside & (curved | self._near_ends(xa, cut))

    def surface_exterior(self, x: np.ndarray, cut: float) -> np.ndarray:
        """``RegCylinder::surface_exterior``: outside or on the surface, the nearest point
        of the cylinder (curved surface, end or rim) nearer than ``cut``."""
        a = _AXES[self.axis][0]
        xa, del1, del2, r = self._radial(x)
        far = self._far(xa, r, self.radius, cut)
        strictly_in = (r < self.radius) & self._between(xa, strict=True)
        lo, hi = self.axis_lo, self.axis_hi
        nearest = np.where(r > self.radius, self._rim(del1, del2, r, self.radius, 0.0), x)
        nearest[a] = np.where(xa < lo, lo, np.where(xa > hi, hi, xa))
        return ~far & ~strictly_in & (np.sqrt(_squared(x - nearest)) < cut)


class Sphere(Region):
    """``region ID sphere x y z radius`` (``RegSphere``).

    Parameters
    ----------
    name : str
    centre : array_like, shape (3,)
        The centre (m).
    radius : float
        The radius (m), >= 0.
    options, domain
        As :class:`Region`.
    """

    style = "sphere"
    nargs = 6

    def __init__(self, name: str, centre, radius: float, options: RegionOptions = SIDE_IN,
                 domain: Domain | None = None) -> None:
        super().__init__(name, options, domain)
        self.centre = np.array(centre, dtype=np.float64)
        self.radius = radius
        self._set_extent([c - radius for c in self.centre], [c + radius for c in self.centre])

    @classmethod
    def from_words(cls, words: RegionWords) -> Sphere:
        """``RegSphere::RegSphere``: the centre, the radius (x-scaled), then ``radius >= 0``."""
        centre = [words.scaled(2 + d, d) for d in range(3)]
        radius = words.scaled(5, 0)
        if radius < 0.0:
            raise words.error("Illegal region sphere command")
        return cls(words.name, centre, radius, words.options, words.domain)

    def _distance(self, x: np.ndarray) -> np.ndarray:
        """Distance from the centre."""
        return np.sqrt(_squared(x - self.centre[:, None]))

    def inside(self, x: np.ndarray) -> np.ndarray:
        """``RegSphere::inside``: r <= radius."""
        return self._distance(x) <= self.radius

    def surface_interior(self, x: np.ndarray, cut: float) -> np.ndarray:
        """``RegSphere::surface_interior``: inside, not the centre, radius - r < cut."""
        r = self._distance(x)
        return (r <= self.radius) & (r != 0.0) & (self.radius - r < cut)

    def surface_exterior(self, x: np.ndarray, cut: float) -> np.ndarray:
        """``RegSphere::surface_exterior``: r >= radius and r - radius < cut."""
        r = self._distance(x)
        return (r >= self.radius) & (r - self.radius < cut)


def _point_on_segment(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """``RegCone::point_on_line_segment``: the point of segment a-b nearest to c, (3, n)."""
    with np.errstate(all="ignore"):  # rims at infinity (x on or next to the axis): C's NaN
        ba = b - a
        ca = c - a
        t = (ca[0] * ba[0] + ca[1] * ba[1] + ca[2] * ba[2]) \
            / (ba[0] * ba[0] + ba[1] * ba[1] + ba[2] * ba[2])
        return np.where(t <= 0.0, a, np.where(t >= 1.0, b, a + t * ba))


class Cone(_Axial):
    """``region ID cone x|y|z c1 c2 radlo radhi lo hi`` (``RegCone``): a truncated cone.

    Parameters
    ----------
    name, axis, c1, c2
        As :class:`Cylinder`.
    radiuslo, radiushi : float
        The radii at ``lo`` and ``hi`` (m), >= 0, not both 0.
    lo, hi : float
        The ends along the axis (m), lo != hi, kept as ``axis_lo`` and ``axis_hi``.
    options, domain
        As :class:`Region`.
    """

    style = "cone"
    nargs = 9

    def __init__(self, name: str, axis: str, c1: float, c2: float, radiuslo: float,
                 radiushi: float, lo: float, hi: float, options: RegionOptions = SIDE_IN,
                 domain: Domain | None = None) -> None:
        maxradius = radiuslo if radiuslo > radiushi else radiushi
        super().__init__(name, axis, c1, c2, lo, hi, maxradius, options, domain)
        self.radiuslo, self.radiushi, self.maxradius = radiuslo, radiushi, maxradius

    @classmethod
    def from_words(cls, words: RegionWords) -> Cone:
        """``RegCone::RegCone``, its quirks included: the radii are scaled by the y spacing
        for an x axis and by the x spacing otherwise; the upper end is read as INF or EDGE
        whenever the *lower* one is EDGE, and then (for a y axis even when it says INF) it
        is the box's upper bound."""
        axis, c1, c2 = cls._axis_words(words)
        a = _AXES[axis][0]
        rdim = 1 if axis == "x" else 0
        radiuslo, radiushi = words.scaled(5, rdim), words.scaled(6, rdim)
        lo = words.bound(7, a, -1)
        if words.args[8] == "INF" or words.args[7] == "EDGE":
            edge = words.edge(a, 1)
            hi = BIG if words.args[8] == "INF" and axis != "y" else edge
        else:
            hi = words.scaled(8, a)
        if radiuslo < 0.0 or radiushi < 0.0 or (radiuslo == 0.0 and radiushi == 0.0):
            raise words.error("Illegal radius in region cone command")
        if hi == lo:
            raise words.error("Illegal cone length in region cone command")
        return cls(words.name, axis, c1, c2, radiuslo, radiushi, lo, hi, words.options,
                   words.domain)

    def _current(self, xa: np.ndarray) -> np.ndarray:
        """The radius at axial position ``xa`` (``currentradius``)."""
        return self.radiuslo + (xa - self.axis_lo) * (self.radiushi - self.radiuslo) \
            / (self.axis_hi - self.axis_lo)

    def _on_axis(self, end: float, n: int) -> np.ndarray:
        """The axis point at ``end``, (3, n)."""
        a, d1, d2 = _AXES[self.axis]
        p = np.empty((3, n))
        p[a], p[d1], p[d2] = end, self.c1, self.c2
        return p

    def inside(self, x: np.ndarray) -> np.ndarray:
        """``RegCone::inside``: dist <= the radius at the axial position, lo <= it <= hi."""
        xa, _, _, dist = self._radial(x)
        return (dist <= self._current(xa)) & self._between(xa)

    def surface_interior(self, x: np.ndarray, cut: float) -> np.ndarray:
        """``RegCone::surface_interior``: inside and near the slanted surface (measured to
        the generatrix through x; not on the axis) or an end."""
        xa, del1, del2, r = self._radial(x)
        inside = (r <= self._current(xa)) & self._between(xa)
        xs = _point_on_segment(self._rim(del1, del2, r, self.radiuslo, self.axis_lo),
                               self._rim(del1, del2, r, self.radiushi, self.axis_hi), x)
        slant = (r > 0.0) & (np.sqrt(_squared(x - xs)) < cut)
        return inside & (slant | self._near_ends(xa, cut))

    def surface_exterior(self, x: np.ndarray, cut: float) -> np.ndarray:
        """``RegCone::surface_exterior``: outside or on the surface, the nearest of the three
        outer segments of the half trapezoid through x (slant, lower end, upper end) nearer
        than ``cut``."""
        xa, del1, del2, r = self._radial(x)
        far = self._far(xa, r, self.maxradius, cut)
        strictly_in = (r < self._current(xa)) & self._between(xa, strict=True)
        n = r.size
        corner1 = self._rim(del1, del2, r, self.radiuslo, self.axis_lo)
        corner2 = self._rim(del1, del2, r, self.radiushi, self.axis_hi)
        nearest = np.zeros((3, n))
        distsq = np.full(n, BIG)
        for a, b in ((corner1, corner2), (corner1, self._on_axis(self.axis_lo, n)),
                     (corner2, self._on_axis(self.axis_hi, n))):
            xp = _point_on_segment(a, b, x)
            rsq = _squared(x - xp)
            closer = ~(rsq >= distsq)  # RegCone::closest, NaN included
            nearest = np.where(closer, xp, nearest)
            distsq = np.where(closer, rsq, distsq)
        return ~far & ~strictly_in & (np.sqrt(_squared(x - nearest)) < cut)


#: The region styles epsd3 runs: one class each.
REGION_STYLES: dict[str, type[Region]] = {
    "block": Block,
    "cylinder": Cylinder,
    "sphere": Sphere,
    "cone": Cone,
}


def make_region(cmd: Command, domain: Domain, spacing: np.ndarray) -> Region:
    """The region of ``region ID style ...`` (``Domain::add_region`` after the ID check).

    Parameters
    ----------
    cmd : Command
        ``region ID style args [keywords]``.
    domain : Domain
        The box and the screen (the script runner).
    spacing : numpy.ndarray, shape (3,)
        The lattice spacings (m) that ``units lattice`` scales by.

    Raises
    ------
    LiggghtsRefusal
        With LIGGGHTS' message where it stops on these words.
    UnsupportedError
        For a style or keyword epsd3 does not run.
    """
    cls = REGION_STYLES.get(cmd.args[1])
    if cls is None:
        raise cmd.unsupported(f"region style {cmd.args[1]} is outside the subset of LIGGGHTS "
                              f"that epsd3 runs (use {', '.join(REGION_STYLES)})")
    return cls.from_words(RegionWords(cmd, domain, spacing, cls.nargs))
