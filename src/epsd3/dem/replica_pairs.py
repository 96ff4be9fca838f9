"""The neighbor list of an ensemble: each replica's pairs, decided and built as alone.

An ensemble (:mod:`epsd3.dem.ensemble`) holds its replicas' particles one contiguous slice
after the other. :class:`ReplicaPairs` is the :class:`~epsd3.dem.neighbors.PairList` the
stepper reads (pairs, histories and flags of every replica, replica after replica, each
replica's pairs in its lone LIGGGHTS order), but it decides and builds per replica:

- the decision (``Neighbor::decide``) of every replica at every step, vectorised: each has
  its own steps since its last build and its own largest displacement since then;
- a build touches only the replicas that are due: each with its own lone list
  (:meth:`PairList.build <epsd3.dem.neighbors.PairList.build>` on its slice, with its own
  local order, sort and neighbor bins from its own radii), so its pairs, their order and
  their histories are exactly those of the replica run alone, and it never meets another
  replica. That is one Python call per due replica that has two particles or more; the
  replicas of one particle (a rolling sphere) have no pairs and are built vectorised.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence

import numpy as np

from epsd3.dem.domain import Domain
from epsd3.dem.neighbors import NeighborSettings, PairList
from epsd3.dem.ordering import LocalOrder, NeighborBins

__all__ = ["ReplicaPairs"]


class ReplicaPairs(PairList):
    """The pair list of replicas held one slice after the other.

    Parameters
    ----------
    settings : NeighborSettings
        Every replica's (they agree).
    history_width : int
    lone : sequence of PairList
        Each replica's own list: its state (pairs, histories, counters) is where the
        ensemble starts, and each build of the replica continues (a copy of) it.
    orders : sequence of LocalOrder
        Each replica's local order, (a copy) sorted when due as alone.
    offsets : ndarray of int, shape (R + 1,)
        Replica r holds the particles ``offsets[r]:offsets[r + 1]``.
    domain : Domain or None
        The box all replicas share (fixed boundaries), None without one.
    dimension : {3, 2}
    cutoffs : sequence of float
        Each replica's neighbor cutoff in m (``Simulation._cutneighmax``, from its radii at
        its last setup), recomputed at each setup.
    bins : sequence of NeighborBins or None
        Each replica's neighbor bins of that cutoff (None without a domain).

    Attributes
    ----------
    agos, builds_of : ndarray of int, shape (R,)
        Steps since each replica's last build, and its builds so far.
    due : ndarray of bool, shape (R,)
        The replicas the last decision found due.
    """

    def __init__(self, settings: NeighborSettings, history_width: int, lone: Sequence[PairList],
                 orders: Sequence[LocalOrder], offsets: np.ndarray, domain: Domain | None,
                 dimension: int, cutoffs: Sequence[float],
                 bins: Sequence[NeighborBins | None]) -> None:
        super().__init__(settings, history_width)
        # copies (a build replaces their arrays, never changes them): the replicas' own
        # lists and orders stay as they were until lone_state hands the new ones back
        self.lone, self.orders = [copy.copy(pl) for pl in lone], [copy.copy(o) for o in orders]
        self.offsets = np.asarray(offsets, np.int64)
        n = int(self.offsets[-1])
        sizes = np.diff(self.offsets)
        self.replica_of = np.repeat(np.arange(sizes.size), sizes)  # of each particle
        self._busy = np.flatnonzero(sizes >= 2)  # the replicas that can have pairs
        self.domain, self.dimension = domain, dimension
        self.bins = list(bins)
        self.cutoffs = np.array(cutoffs, np.float64)
        self.agos = np.array([pl.ago for pl in lone], np.int64)
        self.builds_of = np.array([pl.builds for pl in lone], np.int64)
        self.next_sort = np.array([o.next_sort for o in orders], np.int64)
        self.due = np.zeros(sizes.size, bool)
        self._d, self._dsq, self._tmp = np.empty((3, n)), np.empty(n), np.empty(n)
        self.builds = int(self.builds_of.min()) if sizes.size else 0
        built = all(pl.x_build.shape == (3, int(k)) for pl, k in zip(lone, sizes, strict=True))
        self.x_build = (np.concatenate([pl.x_build for pl in lone], axis=1) if built
                        else np.zeros((3, n)))
        self._splice([self._segment(r, pl) for r, pl in enumerate(lone)], n)

    def _bins_of(self, dom: Domain, cutoff: float) -> NeighborBins | None:
        """A replica's neighbor bins (``Simulation._setup_bins``: none with ``nsq``)."""
        if self.settings.style == "nsq":
            return None
        return NeighborBins.of(dom.lo, dom.hi, cutoff, self.dimension)

    def _segment(self, r: int, pl: PairList) -> tuple[np.ndarray, ...]:
        """Replica ``r``'s lone list in ensemble indices: i, j, history, flag, shift."""
        a = self.offsets[r]
        return pl.i + a, pl.j + a, pl.history, pl.flag, pl.shift

    def _splice(self, segments: Sequence[tuple[np.ndarray, ...]], n: int) -> None:
        """Set the list to ``segments`` (replica-major), and the pair range of each replica."""
        if segments:
            i, j, hist, flag, shift = (np.concatenate(parts, axis=-1)
                                       for parts in zip(*segments, strict=True))
        else:
            i = j = np.zeros(0, np.int64)
            hist, flag, shift = (np.zeros((self.history_width, 0)), np.zeros(0, bool),
                                 np.zeros((3, 0), np.int64))
        self.i, self.j, self.history, self.flag, self.shift = i, j, hist, flag, shift
        self.index_ghosts(n)
        self.pair_offsets = np.searchsorted(self.replica_of.take(i),
                                            np.arange(self.offsets.size))

    def decide(self, x: np.ndarray) -> bool:
        """Every replica's ``Neighbor::decide`` (:meth:`PairList.decide
        <epsd3.dem.neighbors.PairList.decide>`): True when some replica is due (``due``)."""
        s = self.settings
        self.agos += 1
        if s.delay == 0 and s.every == 1:  # LIGGGHTS' granular default: every step may build
            due = np.ones(self.agos.size, bool)
        else:
            due = (self.agos >= s.delay) & (self.agos % s.every == 0)
        if s.check and due.any():
            d = np.subtract(x, self.x_build, out=self._d)
            dsq = np.multiply(d[0], d[0], out=self._dsq)
            for k in (1, 2):  # (dx dx + dy dy) + dz dz, as PairList.decide
                np.multiply(d[k], d[k], out=self._tmp)
                dsq += self._tmp
            due &= np.logical_or.reduceat(dsq > 0.25 * s.skin * s.skin, self.offsets[:-1])
        self.due = due
        return bool(due.any())

    def rebuild(self, x: np.ndarray, radius: np.ndarray, step: int, *, setup: bool) -> None:
        """Build the due replicas (all at a run setup) at ``step``, as each alone
        (``Simulation._rebuild``): sort when due, bins and cutoff from its radii at setup."""
        due = np.ones(self.agos.size, bool) if setup else self.due
        dom = self.domain
        kept = ~due
        segments: dict[int, tuple[np.ndarray, ...]] = {}
        for r in self._busy[due[self._busy]]:  # one lone build per due replica with pairs
            a, b = self.offsets[r], self.offsets[r + 1]
            pl, order = self.lone[r], self.orders[r]
            pa, pb = self.pair_offsets[r], self.pair_offsets[r + 1]
            pl.history, pl.flag = self.history[:, pa:pb], self.flag[pa:pb]
            xr, rr = x[:, a:b], radius[a:b]
            if dom is None:
                pl.build(xr, rr, order)
            else:
                if setup:  # Simulation._setup_bins
                    self.cutoffs[r] = self.settings.cutoff(rr)
                    self.bins[r] = self._bins_of(dom, float(self.cutoffs[r]))
                order.next_sort = int(self.next_sort[r])
                if setup or order.sort_due(step):
                    order.sort_atoms(xr, dom.lo, dom.hi, float(self.cutoffs[r]), step,
                                     self.dimension)
                self.next_sort[r] = order.next_sort
                pl.build(xr, rr, order, self.bins[r], None, dom.prd)
            segments[int(r)] = self._segment(int(r), pl)
        if dom is not None:  # the replicas of one particle: Atom::sort moves nothing
            every = self.orders[0].sort.every if self.orders else 0
            lone = due.copy()
            lone[self._busy] = False
            sort = lone & (setup | (every > 0) & (step >= self.next_sort))
            if every > 0:
                self.next_sort[sort] = (step // every) * every + every
        moved = due.take(self.replica_of)
        self.x_build[:, moved] = x[:, moved]
        self.agos[due] = 0
        self.builds_of[due] += 1
        self.builds += 1
        self.ago = 0
        if setup:  # Simulation._setup_bins of the replicas of one particle, for their sims
            for r in np.flatnonzero(np.diff(self.offsets) < 2):
                self.cutoffs[r] = self.settings.cutoff(radius[self.offsets[r]:
                                                              self.offsets[r + 1]])
                if dom is not None:
                    self.bins[r] = self._bins_of(dom, float(self.cutoffs[r]))
        if segments:
            old = [(self.i[pa:pb], self.j[pa:pb], self.history[:, pa:pb], self.flag[pa:pb],
                    self.shift[:, pa:pb]) for pa, pb in self._kept_ranges(kept)]
            merged = old + list(segments.values())
            first = [int(self.replica_of[s[0][0]]) if s[0].size else -1 for s in merged]
            self._splice([merged[k] for k in np.argsort(first, kind="stable")],
                         int(self.offsets[-1]))
        if dom is not None:
            self.prd = np.asarray(dom.prd, np.float64).copy()

    def _kept_ranges(self, kept: np.ndarray) -> list[tuple[int, int]]:
        """Runs of consecutive kept replicas as pair ranges (few, between the built ones)."""
        po = self.pair_offsets
        edges = np.flatnonzero(np.diff(np.concatenate([[False], kept, [False]]).astype(int)))
        return [(int(po[s]), int(po[e])) for s, e in zip(edges[0::2], edges[1::2], strict=True)
                if po[e] > po[s]]

    def lone_state(self, r: int) -> tuple[PairList, LocalOrder]:
        """Replica ``r``'s lone list brought up to date (pairs, histories, counters), and its
        local order."""
        pl, a = self.lone[r], self.offsets[r]
        pa, pb = self.pair_offsets[r], self.pair_offsets[r + 1]
        pl.i, pl.j = self.i[pa:pb] - a, self.j[pa:pb] - a
        pl.history = self.history[:, pa:pb].copy()
        pl.flag, pl.shift = self.flag[pa:pb].copy(), self.shift[:, pa:pb].copy()
        pl.index_ghosts(int(self.offsets[r + 1] - a))
        pl.x_build = self.x_build[:, a:self.offsets[r + 1]].copy()
        pl.builds, pl.ago = int(self.builds_of[r]), int(self.agos[r])
        pl.prd = self.prd.copy()
        self.orders[r].next_sort = int(self.next_sort[r])
        return pl, self.orders[r]
