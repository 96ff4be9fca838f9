"""``fix insert/stream`` as LIGGGHTS 3.8.0 runs it: insertion through a mesh face, then release.

Mirrors ``src/fix_insert_stream.cpp`` over :class:`~epsd3.liggghts.insertion.Insertion`
(``FixInsert``, which it derives from), in a serial run:

- at the first run's setup (``calc_insertion_properties``): the face's normal (the first
  triangle's, flipped to point along ``vel``), ``v_normal`` (the velocity's part along it),
  ``insert_every`` from ``extrude_length`` (``(L + 1e-14) / (dt |v_normal|)``) or the
  extrusion from ``insert_every`` and ``duration``, the counts and rates, and LIGGGHTS' errors
  for each of them;
- at an insertion (``FixInsert::pre_exchange``): a warning if the extruded face leaves the box;
  the count (``ninsert_per`` plus a draw); at the first insertion (and at every one while the
  box changes) the fraction of ``ntry_mc`` random points of the extruded face that lie in the
  box (``calc_ins_fraction``: a point of the face, then a draw for the depth); the atoms near
  the extrusion for the overlap check (``load_xnear`` with ``is_nearby``); for each sphere,
  largest first, points of the face (the mesh's generator; with ``all_in yes`` a radius off
  the face's listed edges, :meth:`~epsd3.liggghts.insertion_face.InsertionFace.point_within`)
  pushed back along the normal by a random depth (the fix's generator) until one is in the
  box, away from its faces by a radius, and overlaps nothing; every sphere starts with
  ``v_normal`` and no spin, and gets its release step (when it would cross the face at
  ``v_normal``) and its release velocity (``vel`` drawn per sphere, in creation order:
  ``finalize_insertion``);
- at the end of every step (``end_of_step``, the first insert/stream fix for all): a sphere
  before its release step is put where ``v_normal`` has carried it since its insertion,
  with ``v_normal``, no spin and no force or torque; at its release step it gets its
  release velocity and ``omega`` (force and torque zeroed once more) and moves freely after.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from epsd3.cnumber import int_cast
from epsd3.dem.domain import Domain
from epsd3.liggghts.insertion import Box, Inserted, Insertion, box_limits
from epsd3.liggghts.insertion_face import InsertionFace
from epsd3.liggghts.particle_templates import SphereTemplate
from epsd3.liggghts.region_core import SMALL_DMBRDR
from epsd3.liggghts.region_neighbor_list import RegionNeighborList

__all__ = ["Release", "StreamInsertion"]

#: ``FIX_INSERT_STREAM_TINY``: the round-off margin of the step counts.
TINY = 1e-14
_OUTSIDE = ("WARNING: Fix insert/stream: Extruded insertion face extends outside domain, may "
            "not insert all particles correctly")


def _dot(a: np.ndarray, b: np.ndarray) -> float:
    """``vectorDot3D`` of two 3-vectors."""
    return float(a[0] * b[0] + a[1] * b[1] + a[2] * b[2])


def _mag(a: np.ndarray) -> float:
    """``vectorMag3D``."""
    return math.sqrt(_dot(a, a))


def _in_subdomain(x: np.ndarray, box: Box) -> np.ndarray:
    """``Domain::is_in_subdomain`` of points (3, n): the serial box, padded at its faces."""
    lo, hi = box.lo - SMALL_DMBRDR, box.hi + SMALL_DMBRDR
    return np.all((x >= lo[:, None]) & (x < hi[:, None]), axis=0)


@dataclass
class Release:
    """The spheres of one insert/stream fix not yet released (``release_fix_insert_stream``).

    Attributes
    ----------
    ids : numpy.ndarray of int, shape (k,)
        Atom IDs.
    x : numpy.ndarray, shape (3, k)
        Position at insertion, m.
    inserted, released : numpy.ndarray of int, shape (k,)
        Insertion step and release step.
    v : numpy.ndarray, shape (3, k)
        Release velocity, m/s.
    """

    ids: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    x: np.ndarray = field(default_factory=lambda: np.zeros((3, 0)))
    inserted: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    released: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    v: np.ndarray = field(default_factory=lambda: np.zeros((3, 0)))

    def add(self, ids: np.ndarray, x: np.ndarray, inserted: int, released: np.ndarray,
            v: np.ndarray) -> None:
        """Append spheres just created."""
        self.ids = np.concatenate([self.ids, ids])
        self.x = np.concatenate([self.x, x], axis=1)
        self.inserted = np.concatenate([self.inserted, np.full(ids.size, inserted)])
        self.released = np.concatenate([self.released, released])
        self.v = np.concatenate([self.v, v], axis=1)

    def keep(self, mask: np.ndarray) -> None:
        """Drop the spheres not in ``mask`` (released or lost)."""
        for name in ("ids", "inserted", "released"):
            setattr(self, name, getattr(self, name)[mask])
        self.x, self.v = self.x[:, mask], self.v[:, mask]


@dataclass
class StreamInsertion(Insertion):
    """One ``fix insert/stream``; ``face`` is set at each run (its mesh may be defined later).

    Attributes
    ----------
    face : InsertionFace or None
        The insertion face.
    planar_style : bool
        Whether its fix is a ``mesh/surface/planar`` (``TriMeshPlanar``, which all_in needs).
    normal, v_normal, p_ref : numpy.ndarray, shape (3,)
        ``normalvec`` (out of the extruded volume), the velocity along it (m/s), the first
        node of the face (m).
    release : Release
        The spheres held until their release step.
    """

    face: InsertionFace | None = None
    planar_style: bool = False
    normal: np.ndarray = field(default_factory=lambda: np.zeros(3))
    v_normal: np.ndarray = field(default_factory=lambda: np.zeros(3))
    p_ref: np.ndarray = field(default_factory=lambda: np.zeros(3))
    extrude_min: float = 0.0
    extrude_max: float = 0.0
    fraction: float = 0.0
    fraction_stale: bool = True
    vol_lo: np.ndarray = field(default_factory=lambda: np.zeros(3))
    vol_hi: np.ndarray = field(default_factory=lambda: np.zeros(3))
    release: Release = field(default_factory=Release)
    _pending: tuple | None = None

    @property
    def pack(self) -> bool:
        """insert/stream is no insert/pack."""
        return False

    # ------------------------------------------------------------------ setup
    def _properties(self, dt: float) -> None:
        """``FixInsertStream::calc_insertion_properties``, with its errors in its order."""
        s, d, face = self.settings, self.settings.distribution, self.face
        if face is None:
            raise self._error("must define an insertion face")
        if not face.planar:
            raise self._error("command requires a planar face for insertion")
        if s.all_in and not self.planar_style:
            raise self._error("using all_in yes requires you to use a fix mesh/surface/planar")
        v = np.array(s.v_insert, np.float64)
        normal = face.normal.copy()
        if _dot(v, normal) < 0.0:
            normal = normal * -1.0
        self.normal = normal
        self.v_normal = normal * _dot(v, normal)
        speed = _mag(self.v_normal)
        if speed < 1.0e-3:
            raise self._error("insertion velocity projected on face normal is < 1e-3")
        self.p_ref = face.nodes[0, 0].copy()
        if _mag(v) < 1e-5:
            raise self._error("insertion velocity too low")
        if s.insert_every == -1 and s.extrude_length == 0.0:
            raise self._error("must define either 'insert_every' or 'extrude_length'")
        if s.insert_every > -1 and s.extrude_length > 0.0:
            raise self._error("must not provide both 'insert_every' and 'extrude_length'")
        if s.extrude_length > 0.0 and s.duration > 0:
            raise self._error("must not provide both 'extrude_length' and 'duration'")
        if s.insert_every == -1:
            if s.extrude_length < 3.0 * d.max_radius and (s.all_in or s.overlapcheck):
                raise self._error("'extrude_length' is too small")
            s.insert_every = int_cast((s.extrude_length + TINY) / (dt * speed))
            if s.insert_every == 0:
                raise self._error("insertion velocity too high or extrude_length too low")
        else:
            if s.insert_every < 1:
                raise self._error("'insert_every' must be > 0")
            if s.duration == 0:
                s.duration = s.insert_every
            elif s.duration > s.insert_every:
                raise self._error("'duration' > 'insert_every' not allowed")
            s.extrude_length = float(s.duration) * dt * speed
            if s.extrude_length < 2.0 * d.max_radius:
                raise self._error("'insert_every' or 'vel' is too small, or (bounding) radius "
                                  "of inserted particles too large")
        if s.ninsert == 0 and s.ninsert_exists:
            if s.massinsert / d.mass > 2.0e9:
                raise self._error("you are attempting to insert more than 2e9 particles. "
                                  "Reduce the mass to be inserted or increase the particle "
                                  "diameter")
            if s.massinsert <= 0.0:
                raise self._error("must define either 'nparticles' or 'mass'")
            s.ninsert = int_cast((s.massinsert + TINY) / d.mass)
        self._rates(d.mass, dt)
        shift = normal * -s.extrude_length
        self.vol_lo = np.minimum(face.lo, face.lo + shift)
        self.vol_hi = np.maximum(face.hi, face.hi + shift)
        self.extrude_min, self.extrude_max = 0.0, s.extrude_length

    # ------------------------------------------------------------------ epsd3 check
    def check_unstepped(self, last: int, domain: Domain) -> None:
        """What LIGGGHTS checks at the insertion steps of a run up to ``last`` that ``epsd3
        check`` does not step (see :meth:`Insertion.check_unstepped
        <epsd3.liggghts.insertion.Insertion.check_unstepped>`): ``ninsert_per == 0.``, then
        the part of the extruded face in the box (:meth:`_measure`, at the first insertion
        and at each one while the box changes), which must be 0.9 to 1.1. When the
        extrusion's bounding box lies in the smallest box the faces can reach
        (:func:`~epsd3.liggghts.insertion.box_limits`), every point is in the box and the
        part is 1; otherwise it needs the draws: :class:`~epsd3.errors.CannotTell`.
        """
        if not self._inserts_unstepped(last):
            return
        self._check_rate()
        if not self.fraction_stale and not any(c in "sm" for c in domain.boundary):
            return  # measured at an earlier insertion, in a box that stays
        _, _, lo, hi = box_limits(domain)
        if lo is not None and hi is not None and bool(  # _in_subdomain of every point
                np.all(self.vol_lo >= lo - SMALL_DMBRDR)
                and np.all(self.vol_hi < hi + SMALL_DMBRDR)):
            return
        raise self.unstepped_unknown("the part of the extruded insertion face inside the box "
                                "there, measured with random points (LIGGGHTS stops below "
                                "0.9)")

    # ------------------------------------------------------------------ insertion
    def _pre_insert(self, box: Box) -> None:
        """``pre_insert``: the warning for an extrusion outside the box."""
        inside = [bool(np.all((c >= box.lo) & (c <= box.hi))) for c in (self.vol_lo,
                                                                          self.vol_hi)]
        if not all(inside):
            self.messages.append(_OUTSIDE)

    def _count(self, x: np.ndarray, radius: np.ndarray, mass: np.ndarray, box: Box) -> int:
        """``FixInsert::calc_ninsert_this``."""
        return self._rate_count()

    def _fraction(self, box: Box) -> float:
        """``insertion_fraction``: measured at the first insertion and while the box changes."""
        if box.changes or self.fraction_stale:
            self._measure(box)
        return self.fraction

    def _measure(self, box: Box) -> None:
        """``calc_ins_fraction``: the part of ``ntry_mc`` points of the extrusion in the box."""
        s, n = self.settings, self.settings.ntry_mc
        self.fraction_stale = False
        pos = self.face.points(n)
        depth = -1.0 * (self.random.uniforms(n) * s.extrude_length)
        pos = pos + self.normal[:, None] * depth
        self.fraction = float(np.count_nonzero(_in_subdomain(pos, box))) / float(n)
        if s.parallel:  # the extrusion's depths inside the box, from its corners
            lo, hi = s.extrude_length, 0.0
            for corner in ([a, b, c] for a in (box.lo[0], box.hi[0])
                           for b in (box.lo[1], box.hi[1]) for c in (box.lo[2], box.hi[2])):
                dot = -_dot(np.array(corner) - self.p_ref, self.normal)
                if 0.0 < dot < s.extrude_length:
                    hi, lo = max(hi, dot), min(lo, dot)
                elif dot < 0.0:
                    lo = 0.0
                elif dot >= s.extrude_length:
                    hi = s.extrude_length
            if lo == s.extrude_length:
                lo = 0.0
            if hi == 0.0:
                hi = s.extrude_length
            self.extrude_min, self.extrude_max = lo, hi
        if self.fraction < 0.9 or self.fraction > 1.1:
            raise self._error("insertion volume could not be distributed properly in parallel. "
                              "Bad decomposition or insertion face extrusion is too small or "
                              "outside domain")

    def _near(self, x: np.ndarray, radius: np.ndarray, box: Box) -> RegionNeighborList:
        """``load_xnear`` with insert/stream's ``getBoundingBox`` and ``is_nearby``."""
        face, n, maxrad = self.face, self.normal, self.maxrad
        cut = 3 * maxrad
        delta = -(self.settings.extrude_length + 2 * cut)
        lo = np.minimum(face.lo, face.lo + delta * n)  # BoundingBox::extrude
        hi = np.maximum(face.hi, face.hi + delta * n)
        lo, hi = np.maximum(lo, box.lo), np.minimum(hi, box.hi)  # shrinkToSubbox
        extend = 3 * maxrad + 2.0 * self.settings.distribution.max_radius
        near = RegionNeighborList(lo - extend, hi + extend, maxrad)
        if x.shape[1]:
            rel = x - self.p_ref[:, None]
            dist = rel[0] * n[0] + rel[1] * n[1] + rel[2] * n[2]
            band = ~(dist > maxrad) & ~(dist < -(self.settings.extrude_length + 3. * maxrad))
            keep = np.flatnonzero(band)
            on = self.face.on_surface(x[:, keep] + n[:, None] * dist[keep])
            keep = keep[on]
            keep = keep[near.contains(x[:, keep])]
            near.insert(x[:, keep], radius[keep])
        return near

    def _point(self, radius: float) -> np.ndarray:
        """``generate_random``: a point of the face pushed back by a random depth, m."""
        if self.settings.all_in:  # points away from the face's edges (mesh/surface/planar)
            pos, done = self.face.point_within(radius)
            if not done:
                self.messages.append("WARNING: 'All_in yes' did not succeed")
        else:
            pos = self.face.points(1)[:, 0]
        u = self.random.uniform()
        if self.settings.overlapcheck:
            r = -1.0 * (u * self.extrude_max + radius + self.extrude_min)
        else:
            r = -1.0 * (u * (self.extrude_max - 2.0 * radius) + radius + self.extrude_min)
        return pos + self.normal * r

    def _place(self, todo: list[SphereTemplate], near: RegionNeighborList | None,
               box: Box) -> Inserted:
        """``FixInsertStream::x_v_omega``: positions; each sphere starts with ``v_normal``."""
        xs: list[np.ndarray] = []
        ntry, maxtry = 0, len(todo) * self.settings.maxattempt
        if near is None:
            for _ in todo:
                r = todo[len(xs)].radius
                while True:
                    pos = self._point(r)
                    ntry += 1
                    if not (ntry < maxtry and not _in_subdomain(pos[:, None], box)[0]):
                        break
                if ntry < maxtry:
                    self._quaternion()
                    xs.append(pos)
        else:
            while ntry < maxtry and len(xs) < len(todo):
                r = todo[len(xs)].radius
                placed = False
                while not placed and ntry < maxtry:
                    while True:
                        pos = self._point(r)
                        ntry += 1
                        if not (ntry < maxtry and (not _in_subdomain(pos[:, None], box)[0]
                                                   or box.border_distance(pos) < r)):
                            break
                    if ntry < maxtry:
                        self._quaternion()
                        if not near.has_overlap(pos, r):
                            near.insert(pos, r)
                            placed = True
                if placed:
                    xs.append(pos)
        k = len(xs)
        x = np.array(xs).T.reshape(3, k)
        v = np.repeat(self.v_normal[:, None], k, axis=1)
        return Inserted(x, v, np.zeros((3, k)), todo[:k])

    def _finalize(self, placed: Inserted, step: int) -> None:
        """``finalize_insertion``: each sphere's release step and release velocity."""
        dt = self.dt
        rel = self.p_ref[:, None] - placed.x
        n = self.normal
        dist = rel[0] * n[0] + rel[1] * n[1] + rel[2] * n[2]
        steps = [int_cast(d) for d in ((dist + TINY) / (_mag(self.v_normal) * dt)).tolist()]
        v = np.array([self._random_velocity() for _ in placed.templates]).T
        self._pending = (placed.x.copy(), step, step + np.array(steps, np.int64),
                         v.reshape(3, len(steps)))

    def created(self, ids: np.ndarray) -> None:
        """Bind the last insertion's release data to its atoms' IDs."""
        if self._pending is not None:
            x, step, released, v = self._pending
            self.release.add(np.asarray(ids, np.int64), x, step, released, v)
            self._pending = None

    # ------------------------------------------------------------------ end of step
    def hold(self, step: int, atom_ids: np.ndarray, member: np.ndarray, x: np.ndarray,
             v: np.ndarray, omega: np.ndarray, force: np.ndarray, torque: np.ndarray) -> None:
        """``end_of_step``: move the held spheres on, release those due (arrays in place).

        Parameters
        ----------
        step : int
            The step just done.
        atom_ids : numpy.ndarray of int, shape (n,)
            The IDs of the atoms, in array order.
        member : numpy.ndarray of bool, shape (n,)
            The atoms of the integrating fix's group.
        x, v, omega, force, torque : numpy.ndarray, shape (3, n)
            The atoms' state (m, m/s, rad/s, N, N m), changed in place.
        """
        rel = self.release
        if not rel.ids.size or not atom_ids.size:
            rel.keep(np.zeros(rel.ids.size, bool))
            return
        order = np.argsort(atom_ids, kind="stable")
        at = order[np.minimum(np.searchsorted(atom_ids[order], rel.ids), order.size - 1)]
        mine = (atom_ids[at] == rel.ids) & (rel.released >= step)  # lost atoms are dropped
        rel.keep(mine)
        idx = at[mine]
        act = member[idx]
        idx, sel = idx[act], np.flatnonzero(act)
        elapsed = (step - rel.inserted[sel]).astype(np.float64) * self.dt
        x[:, idx] = rel.x[:, sel] + self.v_normal[:, None] * elapsed
        force[:, idx] = 0.0
        torque[:, idx] = 0.0
        due = rel.released[sel] == step
        held, free = idx[~due], idx[due]
        v[:, held] = self.v_normal[:, None]
        omega[:, held] = 0.0
        v[:, free] = rel.v[:, sel[due]]
        omega[:, free] = np.asarray(self.settings.omega, np.float64)[:, None]
        rel.keep(rel.released > step)
