"""Insertion into a region as LIGGGHTS 3.8.0 does it: ``fix insert/pack``, ``insert/rate/region``.

Mirrors ``FixInsert::setup`` and ``FixInsert::pre_exchange`` (``src/fix_insert.cpp``) with
the region parts of ``FixInsertPack`` (``src/fix_insert_pack.cpp``) and
``FixInsertRateRegion`` (``src/fix_insert_rate_region.cpp``), in a serial run:

- at the first run's setup (``setup``): the region's generator is reset to the fix's seed
  + 12 and the region's volume is measured by Monte Carlo (``volume_mc``, ``ntry_mc``
  points), the schedule is computed and LIGGGHTS' ``INFO`` line is written;
- at each insertion step (``pre_exchange``, after the drift of that step): the number to
  insert (what the region lacks for insert/pack, ``particlerate * insert_every * dt`` plus
  a draw for insert/rate/region), the spheres of each template
  (:meth:`~epsd3.liggghts.particle_templates.Distribution.randomize_list`), then for each
  sphere, largest first, random points of the region (the region's generator; away from
  its surface with ``all_in yes``; not within a radius of the box) until one overlaps
  nothing (:class:`~epsd3.liggghts.region_neighbor_list.RegionNeighborList`, against the
  atoms near the region and the spheres placed so far), with the velocity drawn per attempt
  (the fix's generator). The spheres placed become atoms at the end of the arrays, with
  the next free IDs, and LIGGGHTS' two ``INFO`` lines are written.

``fix insert/stream`` derives from :class:`Insertion` (:mod:`epsd3.liggghts.insert_stream`):
it overrides the style's steps (``_properties``, ``_pre_insert``, ``_count``, ``_fraction``,
``_near``, ``_place``, ``_finalize``) and keeps the shared path.

Three generators are drawn from, each as LIGGGHTS draws it: the fix's
(:attr:`Insertion.random`: rounding of the counts, ``vel uniform|gaussian``, ``orientation
random``), the distribution's and the region's. A run on one process is reproduced:
``distribute_ninsert_this`` then gives every sphere to the one process and draws nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from epsd3.cnumber import int_cast
from epsd3.dem.domain import Domain
from epsd3.errors import CannotTell
from epsd3.lexer import Command
from epsd3.liggghts.commands.common import csum
from epsd3.liggghts.grammar.words import fix_error, refusal
from epsd3.liggghts.insert_settings import InsertSettings
from epsd3.liggghts.particle_templates import SphereTemplate
from epsd3.liggghts.random_numbers import ParkMiller
from epsd3.liggghts.region_neighbor_list import RegionNeighborList
from epsd3.liggghts.regions import Region

__all__ = ["OVERFLOW", "Box", "Inserted", "Insertion", "box_limits"]

#: ``SEED_OFFSET`` of the region's generator.
SEED_OFFSET = 12
_EXCEEDED = ("WARNING: INFO: Particle insertion: Number of particles to insert was slightly "
             "exceeded by random process")
_OUTSIDE = ("Insertion region extends outside simulation box and a fixed boundary is used."
            "Please use non-fixed boundaries in this case only")
#: insert/pack's count below which LIGGGHTS stops with "overflow in particle number
#: calculation" (``FixInsertPack::calc_ninsert_this``: ``ninsert_this < -200000``).
OVERFLOW = -200000


def box_limits(domain: Domain) -> tuple[np.ndarray, np.ndarray, np.ndarray | None,
                                        np.ndarray | None]:
    """Where the box's faces can go from now on, as ``Domain::reset_box`` moves them.

    Returns the largest box (``f`` and ``p`` faces stay, ``m`` and ``s`` faces may go out
    without bound: +-inf) and the smallest (``m`` faces never move in past the initial box,
    :attr:`~epsd3.dem.domain.Domain.minimum_lo`), both as (lo, hi) in m; the smallest is
    (None, None) when an ``s`` face may move in without bound.
    """
    lo_max, hi_max = domain.lo.copy(), domain.hi.copy()
    lo_min, hi_min = domain.lo.copy(), domain.hi.copy()
    lo_sides = np.array(list(domain.boundary[0::2]))
    hi_sides = np.array(list(domain.boundary[1::2]))
    lo_max[np.isin(lo_sides, ("m", "s"))] = -np.inf
    hi_max[np.isin(hi_sides, ("m", "s"))] = np.inf
    lo_min[lo_sides == "m"] = domain.minimum_lo[lo_sides == "m"]
    hi_min[hi_sides == "m"] = domain.minimum_hi[hi_sides == "m"]
    shrinks = "s" in domain.boundary
    return lo_max, hi_max, (None if shrinks else lo_min), (None if shrinks else hi_min)


@dataclass(frozen=True)
class Box:
    """The simulation box at an insertion.

    Attributes
    ----------
    lo, hi : numpy.ndarray, shape (3,)
        Its corners in m (the sub-domain of the one process).
    boundary : str
        Six letters, ``"ffffff"`` etc. (lower and upper face per dimension).
    """

    lo: np.ndarray
    hi: np.ndarray
    boundary: str

    @property
    def changes(self) -> bool:
        """``domain->box_change``: a shrink-wrapped face (``s`` or ``m``)."""
        return any(c in "sm" for c in self.boundary)

    def border_distance(self, x: np.ndarray) -> float:
        """``Domain::dist_subbox_borders``: the distance to the nearest face, in m."""
        c = x.tolist()
        return min(abs(b - p) for face in (self.lo, self.hi)
                   for b, p in zip(face.tolist(), c, strict=True))


@dataclass(frozen=True)
class Inserted:
    """The spheres one insertion created, in creation order.

    Attributes
    ----------
    x, v, omega : numpy.ndarray, shape (3, k)
        Position (m), velocity (m/s), angular velocity (rad/s).
    templates : list of SphereTemplate
        The template of each (type, radius, density, mass, groups).
    """

    x: np.ndarray
    v: np.ndarray
    omega: np.ndarray
    templates: list[SphereTemplate]


@dataclass
class Insertion:
    """One insertion fix and its state across runs.

    Parameters
    ----------
    cmd : Command
        The ``fix`` command (its errors name it).
    settings : InsertSettings
    region : Region or None
        The insertion region (set at each run: LIGGGHTS finds it again at ``init``).
    ntypes : int
        Atom types of the box (``maxrad`` is over the templates of types 1..ntypes).
    dt : float
        The time step of the run, s (set by the caller before each insertion).

    Attributes
    ----------
    random : ParkMiller
        The fix's generator.
    next_reneighbor : int
        The next insertion step (0 or -1 when there is none).
    maxrad : float
        The largest insertion radius of the types of the box, m (``FixInsert::maxrad``: the
        overlap list's bins and cuts).
    messages : list of str
        Lines for the log, taken by the caller after each call.
    """

    cmd: Command
    settings: InsertSettings
    region: Region | None
    ntypes: int
    random: ParkMiller = field(init=False)
    next_reneighbor: int = field(init=False)
    messages: list[str] = field(default_factory=list)
    ninserted: int = 0
    massinserted: float = 0.0
    most_recent: int = -1
    final_ins_step: int = -1
    ninsert_per: float = 0.0
    region_volume: float = 0.0
    region_volume_local: float = 0.0
    insertion_ratio: float = 0.0
    is_set_up: bool = False
    dt: float = 0.0

    def __post_init__(self) -> None:
        self.random = ParkMiller(self.settings.seed)
        self.next_reneighbor = self.settings.first_ins_step
        self.maxrad = self.settings.distribution.max_radius_of_types(self.ntypes)

    @property
    def pack(self) -> bool:
        """insert/pack (the region's content is the target), else insert/rate/region."""
        return self.cmd.args[2] == "insert/pack"

    def _error(self, message: str) -> Exception:
        return fix_error(self.cmd, message)

    # ------------------------------------------------------------------ setup
    def setup(self, dt: float) -> None:
        """``FixInsert::setup`` at a run's setup (the first one only); ``dt`` in s."""
        if self.is_set_up:
            return
        self.is_set_up = True
        self._properties(dt)
        self._schedule()

    def _properties(self, dt: float) -> None:
        """``calc_insertion_properties`` of insert/pack and insert/rate/region."""
        s, d = self.settings, self.settings.distribution
        if self.region is None:
            raise self._error("must define an insertion region")
        self._volume(reset=True)
        bad = self.region_volume <= 0.0 or self.region_volume_local < 0.0
        if self.pack:
            bad = bad or (self.region_volume_local - self.region_volume) / self.region_volume > 1e-3
        else:
            bad = bad or self.region_volume_local > self.region_volume + 2.0 ** -52
        if bad:
            raise refusal(self.cmd, "Fix insert: Region volume calculation with MC failed")
        if s.insert_every < 0:
            raise self._error("must define 'insert_every'")
        if self.pack:
            if s.ninsert > 0 or s.massinsert > 0.0:
                raise self._error("specifying 'nparticles' or 'mass' not allowed")
            if s.nflowrate > 0.0 or s.massflowrate > 0.0:
                raise self._error("specifying 'nflowrate' or 'massflowrate' not allowed")
            if (s.volumefraction > 0.0) + (s.ntotal_region > 0) + (s.masstotal_region > 0.0) != 1:
                raise self._error("must define exactly one keyword out of "
                                  "'volumefraction_region', 'particles_in_region', and "
                                  "'mass_in_region'")
        else:
            if s.insert_every == 0:
                raise self._error("'insert_every' = once not allowed")
            if s.nflowrate > 0.0 and s.massflowrate > 0.0:
                raise self._error("both 'nflowrate' and 'massflowrate' not allowed")
            if s.ninsert == 0 and s.ninsert_exists:
                if s.massinsert <= 0.0:
                    raise self._error("must define either 'nparticles' or 'mass'")
                s.ninsert = int_cast(s.massinsert / d.mass)
            self._rates(d.mass, dt)

    def _rates(self, mass: float, dt: float) -> None:
        """``FixInsert::init_defaults``' rates: the particle rate from the mass rate (or
        back), the particles per insertion and the mass of ``ninsert`` (``mass``: the
        distribution's mean particle mass in kg; ``dt`` in s)."""
        s = self.settings
        if s.nflowrate == 0.0:
            if s.massflowrate == 0.0:
                raise self._error("must define either 'massrate' or 'particlerate'")
            s.nflowrate = s.massflowrate / mass
        else:
            s.massflowrate = s.nflowrate * mass
        self.ninsert_per = s.nflowrate * (float(s.insert_every) * dt)
        if s.ninsert_exists:
            s.massinsert = float(s.ninsert) * mass

    def _volume(self, *, reset: bool) -> None:
        """``calc_region_volume_local``: the region's volume by Monte Carlo (m^3)."""
        if reset:
            self.region.reset_random(self.settings.seed + SEED_OFFSET)
        self.region_volume, self.region_volume_local = self.region.volume_mc(
            self.settings.ntry_mc, self.settings.all_in, self.settings.distribution.max_radius)

    def _schedule(self) -> None:
        """The last insertion step and LIGGGHTS' first INFO line (``print_stats_start``)."""
        s, fix_id = self.settings, self.cmd.args[0]
        if s.ninsert_exists:
            if s.ninsert <= self.ninsert_per:
                self.final_ins_step = s.first_ins_step
            else:
                self.final_ins_step = int_cast(
                    s.first_ins_step + int_cast(float(s.ninsert) / self.ninsert_per)
                    * float(s.insert_every))
            if self.final_ins_step < 0:
                raise self._error("Particle insertion: Overflow - need too long for particle "
                                  "insertion. Please decrease # particles to insert or "
                                  "increase insertion rate")
            if s.ninsert < 0:
                raise self._error("Particle insertion: Overflow - too many particles for "
                                  "particle insertion. Please decrease # particles to insert.")
            self.messages += [
                f"INFO: Particle insertion {fix_id}: {self.ninsert_per:f} particles every "
                f"{s.insert_every} steps - particle rate {s.nflowrate:f}, (mass rate "
                f"{s.massflowrate:e})",
                f"      {s.ninsert} particles (mass {s.massinsert:e}) within "
                f"{self.final_ins_step - s.first_ins_step} steps"]
        elif s.massflowrate > 0.0:
            self.messages.append(
                f"INFO: Particle insertion {fix_id}: {self.ninsert_per:f} particles every "
                f"{s.insert_every} steps - particle rate {s.nflowrate:f}, (mass rate "
                f"{s.massflowrate:e})")
        else:
            self.messages.append(f"INFO: Particle insertion {fix_id}: inserting every "
                                 f"{s.insert_every} steps")

    # ------------------------------------------------------------------ insertion
    def pre_exchange(self, step: int, x: np.ndarray, radius: np.ndarray, mass: np.ndarray,
                     box: Box) -> Inserted | None:
        """``FixInsert::pre_exchange`` at ``step``: the spheres inserted, or None.

        Parameters
        ----------
        step : int
            The current step (``update->ntimestep``).
        x : numpy.ndarray, shape (3, n)
            Positions of the atoms after this step's drift, in m.
        radius, mass : numpy.ndarray, shape (n,)
            In m and kg.
        box : Box
        """
        if self.next_reneighbor != step or self.most_recent == step:
            return None
        self.most_recent = step
        s, d = self.settings, self.settings.distribution
        self._pre_insert(box)
        n = self._count(x, radius, mass, box)
        if s.ninsert_exists and self.ninserted + n >= s.ninsert:
            n = max(s.ninsert - self.ninserted, 0)
            s.exact = True
        n = self._share(n, box)
        todo = d.randomize_list(n, s.exact)
        n = len(todo)
        if n == 0:
            if s.nflowrate > 0.0 or s.massflowrate > 0.0:
                self.messages.append("WARNING: Particle insertion: Inserting no particle - "
                                     "check particle insertion settings")
            if s.insert_every and (not s.ninsert_exists or self.ninserted < s.ninsert):
                self.next_reneighbor += s.insert_every
            elif s.insert_every == 0:
                self.next_reneighbor = -1
            return None
        extent = float(np.min(box.hi - box.lo))
        if extent < 2.2 * d.max_radius:
            dim = "xyz"[int(np.argmin(box.hi - box.lo))]
            self.messages.append(
                "WARNING: Particle insertion on proc 0: sub-domain is smaller than the "
                "bounding radius of insert particles to insert: ")
            self.messages.append(f"Max. bounding sphere diameter is {2.0 * d.max_radius:f}, "
                                 f"sub-domain extent in {dim} direction is only {extent:f} ")
        exceeded = s.ninsert_exists and self.ninserted + n > s.ninsert
        if exceeded:
            self.messages.append(_EXCEEDED)
        near = self._near(x, radius, box) if s.overlapcheck else None
        placed = self._place(todo, near, box)
        self._finalize(placed, step)
        if exceeded:  # LIGGGHTS warns again after the insertion
            self.messages.append(_EXCEEDED)
        mass_this = 0.0
        for template in placed.templates:
            mass_this += template.mass
        self.ninserted += len(placed.templates)
        self.massinserted += mass_this
        if s.verbose:
            self.messages += [
                f"INFO: Particle insertion {self.cmd.args[0]}: inserted "
                f"{len(placed.templates)} particle templates (mass {mass_this:e}) at step "
                f"{step}",
                f" - a total of {self.ninserted} particle templates (mass "
                f"{self.massinserted:e}) inserted so far."]
        if len(placed.templates) < n:
            self.messages.append("WARNING: Particle insertion: Less insertions than requested")
        if s.insert_every and (not s.ninsert_exists or self.ninserted < s.ninsert):
            self.next_reneighbor += s.insert_every
        else:
            self.next_reneighbor = 0
        return placed

    def pass_unstepped(self, last: int) -> None:
        """The schedule after a run up to step ``last`` that is not stepped (``epsd3 check``).

        LIGGGHTS runs :meth:`pre_exchange` at every insertion step on the way, which leaves
        ``next_reneighbor`` either after ``last`` (more to insert) or at 0 or -1 (done):
        never in the past, so the next run's ``'start' step can not be before current step``
        check passes either way. Which of the two it is depends on the insertions; the step
        after ``last`` on the schedule is kept (``insert_every once``: 0).
        """
        step, every = self.next_reneighbor, self.settings.insert_every
        if 0 < step <= last:
            self.next_reneighbor = step + ((last - step) // every + 1) * every if every else 0

    # ------------------------------------------------------------------ epsd3 check
    def steps_until(self, last: int) -> int:
        """At most how many insertion steps a run up to step ``last`` holds (the count may
        end the insertions sooner)."""
        step, every = self.next_reneighbor, self.settings.insert_every
        if not 0 < step <= last:
            return 0
        return 1 if every <= 0 else (last - step) // every + 1

    def most_per_step(self) -> int:
        """More spheres than one insertion step can create (after its setup).

        insert/pack makes up what the region lacks: at most its whole target; a rate its
        ``ninsert_per`` plus the draw. ``random_distribute uncorrelated`` rounds each
        template's share up by a draw, one more sphere per template at most.
        """
        s, d = self.settings, self.settings.distribution
        if not self.pack:
            n = self.ninsert_per + 1.0
        elif s.volumefraction > 0.0:
            n = s.volumefraction * self.region_volume / d.volume + 1.0
        elif s.ntotal_region > 0:
            n = float(s.ntotal_region)
        else:
            n = s.masstotal_region / d.mass + 1.0
        return math.floor(n) + len(d.templates) + 1

    def check_unstepped(self, last: int, domain: Domain) -> None:
        """What LIGGGHTS checks at the insertion steps of a run up to ``last`` that the dry
        run of ``epsd3 check`` does not step, from the box alone (after :meth:`setup`).

        insert/rate/region, and insert/pack with ``warn_region yes``, stop with "Insertion
        region extends outside simulation box and a fixed boundary is used" when a face is
        ``f`` and the region's bounding box is outside the box at the step; a rate stops on
        ``ninsert_per == 0.``. Raises the refusal when it is certain: outside a face that
        cannot move (``f`` or ``p``) or a zero rate; returns when no box the faces can reach
        (:func:`box_limits`) gives it; else raises :class:`~epsd3.errors.CannotTell`.
        (insert/pack's "overflow" needs the atoms: ``fix_insert.check_unstepped`` bounds
        them.)
        """
        if not self._inserts_unstepped(last):
            return
        if (not self.pack or self.settings.warn_region) and "f" in domain.boundary:
            lo_max, hi_max, lo_min, hi_min = box_limits(domain)
            if self.region.bbox_extends_outside_box(lo_max, hi_max):
                raise self._error(_OUTSIDE)
            if lo_min is None or self.region.bbox_extends_outside_box(lo_min, hi_min):
                raise self.unstepped_unknown("the region's bounding box and the box there "
                                             "(shrink-wrapped faces), as LIGGGHTS stops when "
                                             "a fixed boundary is used and the region extends "
                                             "outside the box")
        if not self.pack:
            self._check_rate()

    def _inserts_unstepped(self, last: int) -> bool:
        """Whether a run up to ``last`` holds an insertion step of this fix, after the checks
        every style shares: a setup done, and a distribution of numbers to draw from."""
        if not self.steps_until(last):
            return False
        if not self.is_set_up:  # run ... pre no before any setup
            raise self.unstepped_unknown("a setup that LIGGGHTS does and check does not")
        d = self.settings.distribution
        if not all(math.isfinite(w) for w in (*d.weights, d.volume, d.mass)):
            raise self.unstepped_unknown("a distribution whose weights are not numbers "
                                         "(all zero?), which LIGGGHTS draws from")
        return True

    def _check_rate(self) -> None:
        """A rate's count at an insertion step, ``static_cast<int>(ninsert_per + u)`` with
        ``u`` in (0, 1): zero stops LIGGGHTS (``ninsert_per == 0.``), and so does a count
        past ``INT_MAX``, which wraps to a negative one ("Particle insertion: Internal
        error"); a count that does so for some draws only is "cannot tell"."""
        per = self.ninsert_per
        if per == 0.0:
            raise self._error("ninsert_per == 0.")
        if per < 2.0 ** 31 - 1.0:
            return
        if per >= 2.0 ** 31 or math.isnan(per):
            raise self._error("Particle insertion: Internal error")
        raise self.unstepped_unknown("the draw that rounds its count, just below INT_MAX")

    def unstepped_unknown(self, what: str) -> CannotTell:
        """The "cannot tell" of :meth:`check_unstepped`: LIGGGHTS' verdict depends on
        ``what`` at the fix's next insertion step."""
        cmd = self.cmd  # the run's line comes first in the report
        return CannotTell(f"fix {cmd.args[2]} {cmd.args[0]} (line {cmd.line}): whether "
                          f"LIGGGHTS stops at its insertion step "
                          f"{self.next_reneighbor} depends on {what}; check does not step "
                          "the run (epsd3 run does)")

    def _pre_insert(self, box: Box) -> None:
        """``pre_insert``: what a style does before an insertion (insert/pack: nothing)."""

    def _finalize(self, placed: Inserted, step: int) -> None:
        """``finalize_insertion``: a style's wrap-up after placing (insert/pack: nothing)."""

    def created(self, ids: np.ndarray) -> None:
        """The IDs the spheres of the last insertion got as atoms (insert/pack: unused)."""

    def _outside(self, box: Box) -> None:
        """LIGGGHTS' error for a region that extends outside the box at a fixed face."""
        lo, hi = box.lo, box.hi
        if "f" in box.boundary and self.region.bbox_extends_outside_box(lo, hi):
            raise self._error(_OUTSIDE)

    def _count(self, x: np.ndarray, radius: np.ndarray, mass: np.ndarray, box: Box) -> int:
        """``calc_ninsert_this``: how many spheres this insertion is for."""
        s, d = self.settings, self.settings.distribution
        if not self.pack:  # FixInsertRateRegion, then FixInsert's
            self._outside(box)
            return self._rate_count()
        if s.warn_region:
            self._outside(box)
        inside = np.flatnonzero(self.region.match(x))
        r = radius[inside]
        vol_region = csum(4.0 * math.pi / 3.0 * r * r * r)
        mass_region = csum(mass[inside])
        if s.volumefraction > 0.0:
            n = int_cast((s.volumefraction * self.region_volume - vol_region) / d.volume
                         + self.random.uniform())
            ratio = vol_region / (s.volumefraction * self.region_volume)
        elif s.ntotal_region > 0:
            n = s.ntotal_region - inside.size
            ratio = float(inside.size) / float(s.ntotal_region)
        else:
            n = int_cast((s.masstotal_region - mass_region) / d.mass + self.random.uniform())
            ratio = mass_region / s.masstotal_region
        if n < -200000:
            raise self._error("overflow in particle number calculation: inserting too many "
                              "particles in one step")
        self.insertion_ratio = min(max(ratio, 0.0), 1.0)
        return max(n, 0)

    def _rate_count(self) -> int:
        """``FixInsert::calc_ninsert_this``: the rate's count, rounded by a draw."""
        s = self.settings
        if self.ninsert_per == 0.0:
            raise self._error("ninsert_per == 0.")
        n = int_cast(self.ninsert_per + self.random.uniform())
        if s.ninsert_exists and self.ninserted + n > s.ninsert:
            n = s.ninsert - self.ninserted
        return n

    def _fraction(self, box: Box) -> float:
        """``insertion_fraction``: this process's part of the region's volume."""
        if box.changes:
            self._volume(reset=False)
        return self.region_volume_local / self.region_volume

    def _share(self, n: int, box: Box) -> int:
        """``distribute_ninsert_this`` on one process: its ``insertion_fraction`` of ``n``."""
        fraction = self._fraction(box)
        if not self.settings.exact:
            return int_cast(fraction * float(n) + self.random.uniform())
        if fraction < 0.02:  # the fractions below 2 % / nprocs are cancelled
            raise refusal(self.cmd, "Internal error distributing particles to processes")
        return n  # fraction / fraction is 1: all of them, and no draw

    def _near(self, x: np.ndarray, radius: np.ndarray, box: Box) -> RegionNeighborList:
        """``load_xnear``: the atoms near the region, in a list over its bounding box."""
        lo, hi = (np.asarray(c, np.float64) for c in self.region.extent)
        lo, hi = np.maximum(lo, box.lo), np.minimum(hi, box.hi)  # shrinkToSubbox
        extend = 2 * self.maxrad
        near = RegionNeighborList(lo - extend, hi + extend, self.maxrad)
        if x.shape[1]:
            cut = self.maxrad if self.settings.all_in else radius + self.maxrad
            keep = np.flatnonzero(self.region.match_expandby_cut(x, cut) & near.contains(x))
            near.insert(x[:, keep], radius[keep])
        return near

    def _maxtry(self, n: int) -> int:
        """``calc_maxtry``: attempts for ``n`` spheres, more when the region is fuller."""
        attempts = n * self.settings.maxattempt
        if not self.pack or self.insertion_ratio >= 1.0:
            return attempts
        return int_cast(float(attempts) / (1.0 - self.insertion_ratio))

    def _velocity(self) -> np.ndarray:
        """``generate_random_velocity`` (and the draws of ``orientation random``)."""
        v = self._random_velocity()
        self._quaternion()
        return v

    def _random_velocity(self) -> np.ndarray:
        """``generate_random_velocity``: ``v_insert`` and its fluctuation, m/s."""
        s, rng = self.settings, self.random
        v = np.array(s.v_insert, np.float64)
        if s.velocity == "uniform":
            for k in range(3):
                v[k] = s.v_insert[k] + s.v_fluct[k] * 2.0 * (rng.uniform() - 0.50)
        elif s.velocity == "gaussian":
            for k in range(3):
                v[k] = s.v_insert[k] + s.v_fluct[k] * rng.gaussian()
        return v

    def _quaternion(self) -> None:
        """The draws of ``orientation random`` (``random_unit_quat``: a sphere needs none)."""
        if self.settings.quat_random:
            self.random.uniform(), self.random.uniform(), self.random.uniform()

    def _point(self, radius: float) -> np.ndarray:
        """A random point of the region (away from its surface by ``radius`` with all_in)."""
        if self.settings.all_in:
            return self.region.generate_random_shrinkby_cut(radius, subdomain=True)
        return self.region.generate_random(subdomain=True)

    def _place(self, todo: list[SphereTemplate], near: RegionNeighborList | None,
               box: Box) -> Inserted:
        """``x_v_omega``: a position and velocity for each sphere, largest first."""
        s = self.settings
        xs: list[np.ndarray] = []
        vs: list[np.ndarray] = []
        if near is None:  # no overlap check: every sphere at its first point
            for template in todo:
                pos = self._point(template.radius)
                vs.append(self._velocity())
                if not pos.any():
                    raise refusal(self.cmd, "FixInsertPack::x_v_omega() illegal position")
                xs.append(pos)
        else:
            ntry, maxtry = 0, self._maxtry(len(todo))
            while ntry < maxtry and len(xs) < len(todo):
                r = todo[len(xs)].radius
                while ntry < maxtry:
                    while True:
                        pos = self._point(r)
                        ntry += 1
                        if not (s.check_border and ntry < maxtry
                                and box.border_distance(pos) < r):
                            break
                    if ntry == maxtry:
                        break
                    v = self._velocity()
                    if not near.has_overlap(pos, r):
                        near.insert(pos, r)
                        xs.append(pos)
                        vs.append(v)
                        break
        k = len(xs)
        omega = np.repeat(np.asarray(s.omega, np.float64)[:, None], k, axis=1)
        return Inserted(np.array(xs).T.reshape(3, k), np.array(vs).T.reshape(3, k), omega,
                        todo[:k])

