"""The region API of LIGGGHTS 3.8.0 (``src/region.cpp``), which every region style shares.

:class:`Region` is ``class Region``: ``match`` (``inside`` XOR ``side``), the cut tests built
on a style's ``surface_interior`` and ``surface_exterior`` (``match_cut``,
``match_shrinkby_cut``, ``match_expandby_cut``), the region's own ``RanPark`` (seed 3012211
or ``seed S``), the random points (``rand_bounds`` and the rejection loops, x then y then z
per candidate) and the Monte Carlo volume the insertion fixes draw from it, and
``bbox_extends_outside_box``. A serial run's subdomain is the box. :class:`RegionWords`
reads a style's words as the style constructors do (``INF``, ``EDGE``, ``units lattice``).
The styles are :mod:`epsd3.liggghts.regions`.

Every test is vectorised over points ``x`` of shape (3, n) and evaluates LIGGGHTS'
expressions in its order, so the verdicts are its verdicts, bit for bit, at the boundaries.
Errors are :class:`~epsd3.errors.LiggghtsRefusal` with LIGGGHTS' text (the runner adds the
command's file and line).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from typing import ClassVar, Protocol

import numpy as np

from epsd3.errors import LiggghtsRefusal
from epsd3.lexer import Command
from epsd3.liggghts.grammar.regions import RegionOptions, region_options
from epsd3.liggghts.grammar.words import numeric, refusal
from epsd3.liggghts.random_numbers import PARK_MILLER_SCALE, ParkMiller

__all__ = ["BIG", "SIDE_IN", "Domain", "Region", "RegionWords"]

#: LIGGGHTS' ``BIG`` (``domain_definitions.h``): the bound of an ``INF`` side.
BIG = 1.0e20
#: ``region.cpp``'s ``SMALL``: how far inside its box a bounding box is tested (m).
SMALL = 1.0e-8
#: ``domain.h``'s ``SMALL_DMBRDR``: the padding of a subdomain that touches the box (m).
SMALL_DMBRDR = 1.0e-8
#: The candidate random points made ahead at once (:class:`_Ahead`).
_AHEAD = 4096
#: The keywords' defaults: ``side in``, ``units box``, seed 3012211.
SIDE_IN = RegionOptions()

_NO_BBOX = "Impossible to generate random points on region with incomputable bounding box"
_VOLUME = ("Unable to calculate region volume. Possible sources of error: \n"
           "   (a) region volume is too small or out of domain (you may want to {} the "
           "'volume_limit' in the input script)\n"
           "   (b) particles for insertion are too large when using all_in yes\n"
           "   (c) region is 2d, but should be 3d")


class Domain(Protocol):
    """What a region reads of the simulation: the box (m) and the screen.

    The script runner is one; ``box_lo`` and ``box_hi`` are None until the box exists.
    """

    box_lo: np.ndarray | None
    box_hi: np.ndarray | None

    def message(self, text: str) -> None:
        """Write one line to the screen/log."""


def _in_box(x: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """``Domain::is_in_domain`` of points (3, n): the closed box."""
    return np.all((x >= lo[:, None]) & (x <= hi[:, None]), axis=0)


def _scaled(draws: np.ndarray, lo: list[float], diff: list[float]) -> np.ndarray:
    """Candidate points (3, n) from ``3 n`` uniform draws: each ``lo + uniform() * diff``, x
    then y then z, as the rejection loops and ``volume_mc`` draw them."""
    return np.array(lo)[:, None] + draws.reshape(-1, 3).T * np.array(diff)[:, None]


class _Ahead:
    """The next draws of a region's generator, made at once, as candidate points.

    ``seed`` is the generator's state after the draws taken so far; each candidate is three
    consecutive draws (x, y, z) scaled into the random bounds (:func:`_scaled`), and each
    ``test`` is evaluated once over all of
    them (per bounds).
    """

    __slots__ = ("_hits", "_points", "_u", "seed", "states", "used")

    def __init__(self, random: ParkMiller, n: int) -> None:
        self.states = random.next_states(3 * n)
        self._u = self.states.astype(np.float64) * PARK_MILLER_SCALE  # uniform()'s numbers
        self.seed, self.used = random.seed, 0  # candidates taken
        self._points: dict[tuple, np.ndarray] = {}
        self._hits: dict[tuple, np.ndarray] = {}

    def take(self, lo: list[float], diff: list[float], test: tuple[str, float],
             accept: Callable[[np.ndarray], np.ndarray]) -> np.ndarray | None:
        """The first candidate from here on that ``accept`` takes, with the draws up to it
        taken (``seed`` after them), or None with all of them taken."""
        bounds = (tuple(lo), tuple(diff))
        points = self._points.get(bounds)
        if points is None:
            points = self._points[bounds] = _scaled(self._u, lo, diff)
        key = (bounds, test)
        hits = self._hits.get(key)
        if hits is None:
            hits = self._hits[key] = np.flatnonzero(accept(points))
        k = int(np.searchsorted(hits, self.used))
        if k == hits.size:
            self.used = points.shape[1]
            self.seed = int(self.states[-1])
            return None
        h = int(hits[k])
        self.used = h + 1
        self.seed = int(self.states[3 * h + 2])
        return points[:, h].copy()


class Region(ABC):
    """One LIGGGHTS region (``class Region``), shape given by the subclass.

    Parameters
    ----------
    name : str
        The region ID.
    options : RegionOptions
        ``side``, ``units``, ``seed`` and ``volume_limit``, as ``Region::options`` read them
        (the shape arguments of the subclass are already scaled).
    domain : Domain, optional
        The box, for ``volume_mc``, the ``subdomain`` point draws and ``reset_random``'s
        message; without one those calls have no box to test against.

    Attributes
    ----------
    interior : bool
        ``side in`` (True) or ``side out``.
    extent : tuple of numpy.ndarray or None
        ``(lo, hi)``, shape (3,) each, the bounding box (m); None where LIGGGHTS has
        ``bboxflag`` 0 (every ``side out`` region).
    random : ParkMiller
        The region's own generator.
    volume_limit : float
        The least volume ``volume_mc`` accepts (m^3).
    """

    #: The style word.
    style: ClassVar[str]
    #: The words of ``region ID style ...`` before the keywords.
    nargs: ClassVar[int]

    def __init__(self, name: str, options: RegionOptions = SIDE_IN,
                 domain: Domain | None = None) -> None:
        self.name = name
        self.interior = options.interior
        self.volume_limit = options.volume_limit
        self.random = ParkMiller(options.seed)
        self._ahead: _Ahead | None = None  # draws made ahead for random points
        self.domain = domain
        self.extent: tuple[np.ndarray, np.ndarray] | None = None

    def _set_extent(self, lo: list[float], hi: list[float]) -> None:
        """The bounding box of a ``side in`` region (``bboxflag`` 1)."""
        if self.interior:
            self.extent = (np.array(lo, dtype=np.float64), np.array(hi, dtype=np.float64))

    @classmethod
    @abstractmethod
    def from_words(cls, words: RegionWords) -> Region:
        """The region of ``region ID style ...`` (the style constructor's checks)."""

    @abstractmethod
    def inside(self, x: np.ndarray) -> np.ndarray:
        """``inside()``: points (3, n) inside or on the surface, bool (n,)."""

    @abstractmethod
    def surface_interior(self, x: np.ndarray, cut: float) -> np.ndarray:
        """Whether ``surface_interior(x, cut)`` finds a contact: inside (or on the surface)
        and nearer than ``cut`` (m) to an inner surface; bool (n,)."""

    @abstractmethod
    def surface_exterior(self, x: np.ndarray, cut: float) -> np.ndarray:
        """Whether ``surface_exterior(x, cut)`` finds a contact: outside (or on the surface)
        and nearer than ``cut`` (m) to the outer surface; bool (n,)."""

    def match(self, x: np.ndarray) -> np.ndarray:
        """``Region::match``: ``inside`` for ``side in``, its negation for ``side out``.

        Parameters
        ----------
        x : numpy.ndarray, shape (3, n)
            Points (m).

        Returns
        -------
        numpy.ndarray of bool, shape (n,)
        """
        inside = self.inside(x)
        return inside if self.interior else ~inside

    def _surface(self, x: np.ndarray, cut: float, own: bool) -> np.ndarray:
        """The side's own surface test (``own``) or the other one."""
        if self.interior == own:
            return self.surface_interior(x, cut)
        return self.surface_exterior(x, cut)

    def match_cut(self, x: np.ndarray, cut: float) -> np.ndarray:
        """``Region::match_cut``: matched and within ``cut`` (m) of the surface."""
        return self._surface(x, cut, True)

    def match_shrinkby_cut(self, x: np.ndarray, cut: float) -> np.ndarray:
        """``Region::match_shrinkby_cut``: matched and not within ``cut`` (m) of the
        surface (the region shrunk by ``cut``)."""
        return self.match(x) & ~self._surface(x, cut, True)

    def match_expandby_cut(self, x: np.ndarray, cut: float) -> np.ndarray:
        """``Region::match_expandby_cut``: matched, or unmatched within ``cut`` (m) of the
        surface (the region grown by ``cut``)."""
        return self.match(x) | self._surface(x, cut, False)

    def reset_random(self, seed: int) -> None:
        """``Region::reset_random``: restart the generator at ``seed`` (serial: no shift),
        with LIGGGHTS' screen line."""
        if self.domain is not None:
            self.domain.message(f"INFO: Resetting random generator for region {self.name}")
        self.random.reset(seed)

    def _box(self) -> tuple[np.ndarray, np.ndarray]:
        """The box of the domain."""
        if self.domain is None or self.domain.box_lo is None or self.domain.box_hi is None:
            raise LiggghtsRefusal(f"region {self.name} is used before the box exists")
        return self.domain.box_lo, self.domain.box_hi

    def rand_bounds(self, subdomain: bool = True) -> tuple[list[float], list[float]]:
        """``Region::rand_bounds``: the box random points are drawn in (m).

        ``subdomain`` intersects the bounding box with this process's subdomain, which in a
        serial run is the simulation box.
        """
        if self.extent is None:
            raise LiggghtsRefusal(_NO_BBOX)
        lo, hi = [float(v) for v in self.extent[0]], [float(v) for v in self.extent[1]]
        if subdomain:
            box_lo, box_hi = self._box()
            lo = [max(e, float(b)) for e, b in zip(lo, box_lo, strict=True)]
            hi = [min(e, float(b)) for e, b in zip(hi, box_hi, strict=True)]
            if any(a >= b for a, b in zip(lo, hi, strict=True)):
                raise LiggghtsRefusal("Impossible to generate random points on wrong "
                                      "sub-domain")
        return lo, hi

    def _candidates(self, lo: list[float], diff: list[float], n: int) -> np.ndarray:
        """The next ``n`` candidate points (3, n), as ``volume_mc`` draws them
        (:func:`_scaled`)."""
        return _scaled(self.random.uniforms(3 * n), lo, diff)

    def _generate(self, subdomain: bool, test: tuple[str, float],
                  accept: Callable[[np.ndarray], np.ndarray], check_size: float | None = None
                  ) -> np.ndarray:
        """Draw points in the random bounds until ``accept`` (of points (3, n)) holds.

        ``test`` names ``accept`` (its kind and cut), which must judge each point alone. The
        generator's next draws are made ahead (:class:`_Ahead`), their candidates tested at
        once, and the generator set just after the first accepted one: its state is the
        one-at-a-time loop's. Draws made ahead serve the next calls, an insertion's many
        attempts, as long as nothing else has drawn from the generator meanwhile.
        """
        lo, hi = self.rand_bounds(subdomain)
        diff = [b - a for a, b in zip(lo, hi, strict=True)]
        if check_size is not None:
            assert self.extent is not None
            elo, ehi = self.extent
            if any(float(ehi[d] - elo[d]) < 2.0 * check_size for d in range(3)):
                raise LiggghtsRefusal(
                    "Impossible to generate random points within region - region too small "
                    "(smaller than twice the particle cutoff)")
        while True:
            ahead = self._ahead
            if ahead is None or ahead.seed != self.random.seed:
                ahead = self._ahead = _Ahead(self.random, _AHEAD)
            point = ahead.take(lo, diff, test, accept)
            self.random.seed = ahead.seed
            if point is not None:
                return point
            self._ahead = None  # none accepted: the next draws from where these end

    def generate_random(self, subdomain: bool = True) -> np.ndarray:
        """``Region::generate_random``: a random point of the region (m), shape (3,).

        Parameters
        ----------
        subdomain : bool, default True
            Draw in the part of the bounding box inside the simulation box (LIGGGHTS'
            ``subdomain_flag``, which its insertion fixes set; False draws in the whole
            bounding box).
        """
        return self._generate(subdomain, ("match", 0.0), self.match)

    def generate_random_shrinkby_cut(self, cut: float, subdomain: bool = True) -> np.ndarray:
        """``Region::generate_random_shrinkby_cut``: a random point of the region farther
        than ``cut`` (m) from its surface, shape (3,)."""
        return self._generate(subdomain, ("shrinkby", cut),
                              lambda p: self.match(p) & ~self.match_cut(p, cut), check_size=cut)

    def generate_random_expandby_cut(self, cut: float, subdomain: bool = True) -> np.ndarray:
        """``Region::generate_random_expandby_cut``: a random point of the region grown by
        ``cut`` (m), shape (3,)."""
        return self._generate(subdomain, ("expandby", cut),
                              lambda p: self.match_expandby_cut(p, cut))

    def volume_mc(self, n_test: int, cut_flag: bool, cut: float) -> tuple[float, float]:
        """``Region::volume_mc``: the region's volume by ``n_test`` random points (m^3).

        The points are drawn in the bounding box (x, y, z each); those outside the simulation
        box are dropped, the others counted if they match. With ``cut_flag`` the local
        volume counts only points farther than ``cut`` (m) from the surface. LIGGGHTS' errors
        when no point matched or the local volume is below ``volume_limit``.

        Returns
        -------
        vol_global, vol_local : float
            LIGGGHTS' two volumes (m^3); in a serial run ``vol_local`` is rescaled to
            ``vol_local * (vol_global / vol_local)``, ``vol_global`` or one ulp off.
        """
        if self.extent is None:
            raise LiggghtsRefusal("Unable to calculate region volume. Region needs to have "
                                  "existing bounding box")
        box_lo, box_hi = self._box()
        lo, hi = [float(v) for v in self.extent[0]], [float(v) for v in self.extent[1]]
        diff = [b - a for a, b in zip(lo, hi, strict=True)]
        pos = self._candidates(lo, diff, n_test)
        in_domain = _in_box(pos, box_lo, box_hi)
        pos = pos[:, in_domain]
        matched = self.match(pos)
        n_global = int(np.count_nonzero(matched))
        sub_lo, sub_hi = box_lo - SMALL_DMBRDR, box_hi + SMALL_DMBRDR
        local = matched & np.all((pos >= sub_lo[:, None]) & (pos < sub_hi[:, None]), axis=0)
        if cut_flag:
            local &= ~self.match_cut(pos, cut)
        n_local = int(np.count_nonzero(local))
        if n_global == 0:
            raise LiggghtsRefusal(_VOLUME.format("increase"))
        vol_bbox = diff[0] * diff[1] * diff[2]
        vol_global = float(n_global) / float(n_test) * vol_bbox
        vol_local = np.float64(float(n_local) / float(n_test) * vol_bbox)
        if vol_local < self.volume_limit:
            raise LiggghtsRefusal(_VOLUME.format("decrease") + "\n")
        with np.errstate(divide="ignore", invalid="ignore"):
            return vol_global, float(vol_local * (vol_global / vol_local))

    def bbox_extends_outside_box(self, box_lo: np.ndarray, box_hi: np.ndarray) -> bool:
        """``Region::bbox_extends_outside_box``: whether the bounding box shrunk by
        :data:`SMALL` has a corner outside the box ``box_lo``-``box_hi`` (m)."""
        if self.extent is None:
            raise LiggghtsRefusal(f"region {self.name} has no bounding box (side out): "
                                  "LIGGGHTS reads undefined extents here")
        lo, hi = self.extent[0] + SMALL, self.extent[1] - SMALL
        corners = np.stack([lo, hi], axis=1)
        return not bool(np.all(_in_box(corners, box_lo, box_hi)))


class RegionWords:
    """The words of ``region ID style ...`` as the style constructors read them.

    Parameters
    ----------
    cmd : Command
        The command.
    domain : Domain
        The box (``INF`` and ``EDGE``) and the region's domain.
    spacing : numpy.ndarray, shape (3,)
        The lattice spacings (``xlattice ylattice zlattice``, m).
    """

    def __init__(self, cmd: Command, domain: Domain, spacing: np.ndarray,
                 nargs: int) -> None:
        self.cmd = cmd
        self.args = cmd.args
        self.name = cmd.args[0]
        self.domain = domain
        self.options = region_options(cmd, nargs)
        if self.options.dynamic:
            raise cmd.unsupported("region move and rotate (a moving region) are outside the "
                                  "subset of LIGGGHTS that epsd3 runs")
        self.scale = spacing if self.options.lattice_units else np.ones(3)

    def error(self, message: str) -> LiggghtsRefusal:
        """LIGGGHTS' ``message`` for this command."""
        return refusal(self.cmd, message)

    def number(self, k: int) -> float:
        """Word ``k`` as ``force->numeric`` reads it (unscaled)."""
        word = self.args[k]
        if word.startswith("v_"):
            raise self.cmd.unsupported("a region with a variable radius (v_name) is outside "
                                       "the subset of LIGGGHTS that epsd3 runs")
        return numeric(self.cmd, word)

    def scaled(self, k: int, dim: int) -> float:
        """Word ``k`` times the scale of dimension ``dim`` (``xscale*numeric(...)``)."""
        return float(self.scale[dim]) * self.number(k)

    def edge(self, dim: int, side: int) -> float:
        """The box's bound of dimension ``dim`` (lower for ``side`` -1), which ``INF`` and
        ``EDGE`` need to exist."""
        if self.domain.box_lo is None or self.domain.box_hi is None:
            raise self.error("Cannot use region INF or EDGE when box does not exist")
        return float((self.domain.box_lo if side < 0 else self.domain.box_hi)[dim])

    def bound(self, k: int, dim: int, side: int) -> float:
        """A bound of dimension ``dim``: a scaled number, ``INF`` (``side`` * BIG) or
        ``EDGE`` (the box's)."""
        word = self.args[k]
        if word not in ("INF", "EDGE"):
            return self.scaled(k, dim)
        edge = self.edge(dim, side)
        return side * BIG if word == "INF" else edge


