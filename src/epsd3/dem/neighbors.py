"""Pair neighbor list with a skin, rebuilt by the LIGGGHTS rule, carrying contact histories.

LIGGGHTS keeps pair histories in the neighbor list (spec 6.1): a pair that separates
keeps its history until the next rebuild; a rebuild keeps the history of a pair only if
it was in contact since the last build (its contact flag) and touches at that moment
(``rsq < (cdf radsum)^2``), otherwise it starts from zero.

Pairs are stored once each, in LIGGGHTS' order (``granular_bin_no_newton``,
``src/neigh_gran.cpp``, with :mod:`epsd3.dem.ordering`): ``i`` is the atom that comes first
in the local order, the pairs are grouped by ``i`` in local order, and the neighbors of an
``i`` follow the stencil order of their bins, then the local order. When a new local order
turns a pair round, its history is negated, as ``FixContactHistory::pre_exchange`` stores
it for the partner (every history value of epsd3's laws has LIGGGHTS' newton flag 1).
Without a :class:`~epsd3.dem.ordering.LocalOrder`, pairs are ``i < j`` (particle indices),
sorted by ``i * n + j``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from epsd3.dem.domain import Ghosts
from epsd3.dem.ordering import LocalOrder, NeighborBins, neighbor_cutoff, stencil_rank
from epsd3.errors import InputError

__all__ = ["NeighborSettings", "PairList", "brute_force_pairs", "find_pairs", "liggghts_order"]


@dataclass(frozen=True)
class NeighborSettings:
    """LIGGGHTS ``neighbor SKIN bin|nsq`` and ``neigh_modify`` settings.

    Parameters
    ----------
    skin : float, default 0.002
        Skin distance in m.
    delay, every : int, default 0 and 1
        Rebuild at most every ``every`` steps and not before ``delay`` steps after the
        last build (LIGGGHTS' default delay 10 makes pair gran warn; 0 is what it wants).
    check : bool, default True
        Rebuild only when some particle moved more than half the skin.
    contact_distance_factor : float, default 1.0
        A listed pair keeps its history at a rebuild only if ``r < cdf (R_i + R_j)``; with
        ``cdf > 1`` pair histories are also zeroed at the first step with
        ``R_i + R_j <= r < cdf (R_i + R_j)`` (LIGGGHTS ``surfacesClose``).
    reset_on_separation : bool, default False
        Not LIGGGHTS: zero a pair's history at the first step it does not touch, as
        walls do, so that results do not depend on the skin (spec 10 item 5).
    insert_radius : float, default 0.0
        The largest radius in m of the particles an insertion will add during the run:
        LIGGGHTS counts it in the neighbor cutoff (``PairGran::init_style``), and with it
        the bin sizes that fix the summation order (:mod:`epsd3.dem.ordering`).
    style : {"bin", "nsq"}, default "bin"
        How LIGGGHTS lists the pairs: ``bin`` bin by bin in stencil order; ``nsq``
        (``granular_nsq_no_newton``) every atom after i in the local order, as if all atoms
        were in one bin, which is also what a simulation without a domain does.
    """

    skin: float = 0.002
    delay: int = 0
    every: int = 1
    check: bool = True
    contact_distance_factor: float = 1.0
    reset_on_separation: bool = False
    insert_radius: float = 0.0
    style: str = "bin"

    def __post_init__(self) -> None:
        if self.style not in ("bin", "nsq"):
            raise InputError(f"`style` must be 'bin' or 'nsq', got {self.style!r}")
        if not (self.skin >= 0 and np.isfinite(self.skin)):
            raise InputError(f"`skin` must be >= 0 and finite, got {self.skin!r}")
        if self.delay < 0 or self.every < 1:
            raise InputError("`delay` must be >= 0 and `every` >= 1")
        if not self.contact_distance_factor >= 1.0:
            raise InputError("`contact_distance_factor` must be >= 1")
        if not (self.insert_radius >= 0 and np.isfinite(self.insert_radius)):
            raise InputError(f"`insert_radius` must be >= 0 and finite, got "
                             f"{self.insert_radius!r}")

    def cutoff(self, radius: np.ndarray) -> float:
        """LIGGGHTS' neighbor cutoff in m for particles of radii ``radius`` (m)."""
        rmax = max(float(radius.max()) if radius.size else 0.0, self.insert_radius)
        return neighbor_cutoff(rmax, self.skin, self.contact_distance_factor)

    @property
    def build_interval(self) -> int:
        """The most steps from one build to a build that is due (``src/neighbor.cpp``): the
        first ``k >= max(delay, 1)`` with ``k % every == 0``; the whole interval with ``check
        no``, the wait after a particle moved half the skin with ``check yes``."""
        k = max(self.delay, 1)
        return -(-k // self.every) * self.every

    def stale_lists(self, v_rel: float, dt: float) -> str | None:
        """Why these settings may miss contacts, or None: when ``v_rel`` (m/s; LIGGGHTS'
        ``check/timestep/gran`` takes twice the fastest particle's speed) carries particles
        more than the skin towards each other within :attr:`build_interval` steps of ``dt``
        (s). LIGGGHTS, and epsd3 with it, then misses the pair contacts that form between two
        builds, and particles reach primitive walls unlisted and sink into them until the
        next build. A one-step interval is ``check/timestep/gran``'s own skin test."""
        n = self.build_interval
        travel = v_rel * n * dt
        if n == 1 or not travel > self.skin:
            return None
        how = (f"every {self.every} delay {self.delay} check "
               f"{'yes' if self.check else 'no'}")
        return (f"neighbor lists: `neigh_modify {how}` lets {n} steps pass between two builds, "
                f"in which particles may relatively travel {travel:.3g} m (v_rel "
                f"{v_rel:.3g} m/s), more than the skin {self.skin:.3g} m: LIGGGHTS (and epsd3 "
                "run, which follows it) then misses the pair contacts that form between two "
                "builds, and particles reach primitive walls unlisted and sink into them until "
                "the next build. Use `neigh_modify delay 0 every 1 check yes`, or a skin of at "
                f"least {travel:.3g} m")


@dataclass(eq=False)
class PairList:
    """Candidate pairs within ``R_i + R_j + skin`` and their history columns.

    Attributes
    ----------
    i, j : ndarray of int, shape (k,)
        Particle indices (creation order), in LIGGGHTS' pair order.
    history : ndarray, shape (h, k)
        The model's history columns per pair (h = 0 without history).
    flag : ndarray of bool, shape (k,)
        LIGGGHTS' contact flag: the pair touched (or, with a contact distance factor above
        1, came near) at a force evaluation since the build, or kept its history there.
    shift : ndarray of int, shape (3, k)
        For a pair with a periodic image of ``j`` (a ghost), the box lengths added to
        ``x_j`` per dimension; zero for the others. Such a pair acts on ``i`` only (its
        mirror, listed with ``j``'s own ghost pair, acts on ``j``).
    ghost : ndarray of int
        The pairs with a ghost ``j`` (where ``shift`` is not zero).
    ghost_shift : ndarray, shape (3, len(ghost))
        Their ``shift`` times the box lengths, in m.
    j_sum : ndarray of int, shape (k,)
        Where the force on ``j`` goes in the sums: ``j``, or n (dropped) for a ghost.
    prd : ndarray, shape (3,)
        The box lengths at the last build with ghosts, in m.
    x_build : ndarray, shape (3, n)
        Positions at the last build (for the displacement test).
    builds : int
        Number of builds so far.
    ago : int
        Steps since the last build.
    """

    settings: NeighborSettings
    history_width: int
    i: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, np.int64))
    j: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, np.int64))
    history: NDArray[np.float64] = field(init=False)
    flag: NDArray[np.bool_] = field(default_factory=lambda: np.zeros(0, bool))
    shift: NDArray[np.int64] = field(default_factory=lambda: np.zeros((3, 0), np.int64))
    ghost: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, np.int64))
    ghost_shift: NDArray[np.float64] = field(default_factory=lambda: np.zeros((3, 0)))
    j_sum: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, np.int64))
    prd: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    x_build: NDArray[np.float64] = field(default_factory=lambda: np.zeros((3, 0)))
    builds: int = 0
    ago: int = 0

    def __post_init__(self) -> None:
        self.history = np.zeros((self.history_width, 0))

    def decide(self, x: np.ndarray) -> bool:
        """The per-step neighbor decision of LIGGGHTS (``src/neighbor.cpp``), after the drift.

        ``ago`` counts up; a rebuild is due when ``ago >= delay``, ``ago % every == 0`` and
        (with ``check``) some particle moved more than half the skin since the last build.
        """
        s = self.settings
        self.ago += 1
        if self.ago < s.delay or self.ago % s.every:
            return False
        if not s.check or self.x_build.shape != x.shape:
            return True
        d = np.subtract(x, self.x_build)
        np.multiply(d, d, d)
        dsq = np.add(d[0], d[1], d[0])  # (dx^2 + dy^2) + dz^2, LIGGGHTS' order
        dsq += d[2]
        return np.count_nonzero(dsq > 0.25 * s.skin * s.skin) > 0

    def build(self, x: np.ndarray, radius: np.ndarray, order: LocalOrder | None = None,
              bins: NeighborBins | None = None, ghosts: Ghosts | None = None,
              prd: np.ndarray | None = None) -> None:
        """Find the pairs within ``cdf (R_i + R_j) + skin`` and carry the histories over.

        With ``order`` (and ``bins``), the pairs are oriented and listed in LIGGGHTS' order
        (:func:`liggghts_order`). ``ghosts`` (with the box lengths ``prd``) are the periodic
        images, after the atoms in the local order; a pair of an atom with a ghost is
        listed by the atom. The history of a new pair (i, j) is what
        ``FixContactHistory::pre_exchange`` stored for i about j: the old pair's, negated
        if it was listed as (j, i), if it had its contact flag and touches now.
        """
        n = radius.shape[0]
        cdf = self.settings.contact_distance_factor
        g = 0 if ghosts is None else ghosts.size
        if g:
            assert ghosts is not None and prd is not None
            xa = np.concatenate([x, ghosts.positions(x, prd)], axis=1)
            ra = np.concatenate([radius, radius.take(ghosts.owner)])
        else:
            xa, ra = x, radius
        i, j = find_pairs(xa, ra, self.settings.skin, cdf)
        if g:
            local = i < n  # i < j: ghost-ghost pairs are nobody's
            i, j = i[local], j[local]
        if order is not None:
            i, j = liggghts_order(i, j, xa, order, bins, g)
        is_ghost = j >= n
        shift = np.zeros((3, i.size), np.int64)
        jo = j
        if g:
            assert ghosts is not None and prd is not None
            jo = np.where(is_ghost, ghosts.owner[np.where(is_ghost, j - n, 0)], j)
            shift[:, is_ghost] = ghosts.shift[:, j[is_ghost] - n]
        new_hist = np.zeros((self.history_width, i.size))
        flag = np.zeros(i.size, bool)
        had = self.flag | (self.history != 0.0).any(axis=0)  # non-zero history: flag set
        old = np.flatnonzero(had)
        if old.size and i.size:
            mirror = old[~self.shift[:, old].any(axis=0)]  # the partner's copy, if local
            keys = np.concatenate([self.i[old] * n + self.j[old],
                                   self.j[mirror] * n + self.i[mirror]])
            seq = np.concatenate([2 * old, 2 * mirror + 1])  # pre_exchange's loop order
            sorter = np.lexsort((seq, keys))  # the first entry of a key is found first
            keys = keys[sorter]
            key_new = i * n + jo
            pos = np.minimum(np.searchsorted(keys, key_new), keys.size - 1)
            d = xa[:, i] - xa[:, j]
            rsq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
            radsum = (ra[i] + ra[j]) * cdf
            flag = (keys[pos] == key_new) & (rsq < radsum * radsum)
            if self.history_width and flag.any():
                entry = sorter[pos[flag]]
                h = self.history[:, np.concatenate([old, mirror])[entry]]
                turned = entry >= old.size
                h[:, turned] = -h[:, turned]  # newton flag 1: stored negated for the partner
                new_hist[:, flag] = h
        self.i, self.j, self.history, self.flag, self.shift = i, jo, new_hist, flag, shift
        if prd is not None:
            self.prd = np.asarray(prd, np.float64).copy()
        self.index_ghosts(n)
        self.x_build = x.copy()
        self.builds += 1
        self.ago = 0

    def index_ghosts(self, n: int) -> None:
        """``ghost``, ``ghost_shift`` and ``j_sum`` from ``shift`` (n particles)."""
        self.ghost = np.flatnonzero(self.shift.any(axis=0))
        if self.ghost.size:
            self.ghost_shift = self.shift[:, self.ghost] * self.prd[:, None]
            self.j_sum = self.j.copy()
            self.j_sum[self.ghost] = n
        else:
            self.ghost_shift = np.zeros((3, 0))
            self.j_sum = self.j

    def take_over(self, other: PairList) -> None:
        """Continue ``other``'s list (pairs, histories, flags, images, counters), as a new
        run continues the last one's."""
        for name in ("i", "j", "history", "flag", "shift", "ghost", "ghost_shift", "j_sum",
                     "prd", "builds", "ago"):
            setattr(self, name, getattr(other, name))

    def remap(self, new: np.ndarray) -> None:
        """Renumber the particles after a deletion: ``new[a]`` is the new index of ``a``,
        -1 for a deleted particle, whose pairs go (the others keep their order)."""
        if self.i.size:
            both = (new[self.i] >= 0) & (new[self.j] >= 0)
            self.i, self.j = new[self.i[both]], new[self.j[both]]
            self.history, self.flag = self.history[:, both], self.flag[both]
            self.shift = self.shift[:, both]
            self.index_ghosts(int((new >= 0).sum()))
        if self.x_build.shape[1] == new.size:
            self.x_build = self.x_build[:, new >= 0]


def liggghts_order(i: np.ndarray, j: np.ndarray, x: np.ndarray, order: LocalOrder,
                   bins: NeighborBins | None, ghosts: int = 0
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Pairs ``(i, j)`` oriented and ordered as ``granular_bin_no_newton`` lists them.

    For each atom i in local order, the bins of its stencil in stencil order, in each bin
    the atoms in local order, those after i only: so a pair's ``i`` is the atom earlier in
    the local order, and the pairs sort by (local position of i, stencil rank of the bin
    offset from i to j, local position of j). Indices from n on are ``ghosts`` periodic
    images, after the atoms in the local order. Without ``bins`` every atom is in one bin.
    """
    pos = order.position()
    if ghosts:
        pos = np.concatenate([pos, np.arange(pos.size, pos.size + ghosts)])
    pi, pj = pos[i], pos[j]
    turn = pi > pj
    a, b = np.where(turn, j, i), np.where(turn, i, j)
    pa, pb = np.where(turn, pj, pi), np.where(turn, pi, pj)
    n = max(pos.size, 1)
    if bins is None or a.size == 0:
        key = pa * n + pb
    else:
        cell = bins.coord2bin(x)
        rank = stencil_rank(cell[:, b] - cell[:, a])
        key = (pa * (int(rank.max()) + 1) + rank) * n + pb
    idx = np.argsort(key, kind="stable")
    return a[idx], b[idx]


def find_pairs(x: np.ndarray, radius: np.ndarray, skin: float, cdf: float = 1.0
               ) -> tuple[np.ndarray, np.ndarray]:
    """Pairs ``i < j`` with ``|x_i - x_j| <= cdf (R_i + R_j) + skin``, sorted by (i, j).

    The test is LIGGGHTS': ``rsq <= (radsum + skin)^2`` with ``radsum = (R_i + R_j) cdf``.
    """
    n = radius.shape[0]
    if n < 2:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    from scipy.spatial import cKDTree  # on first use: 0.3 s of start-up a lone sphere skips

    tree = cKDTree(x.T)
    reach = (2.0 * float(radius.max()) * cdf + skin) * (1.0 + 1e-12)  # the tree's round-off
    pairs = tree.query_pairs(reach, output_type="ndarray")
    if pairs.size == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    i, j = np.minimum(pairs[:, 0], pairs[:, 1]), np.maximum(pairs[:, 0], pairs[:, 1])
    d = x[:, i] - x[:, j]
    rsq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
    cut = (radius[i] + radius[j]) * cdf + skin
    keep = rsq <= cut * cut
    order = np.argsort(i[keep] * n + j[keep], kind="stable")
    return i[keep][order].astype(np.int64), j[keep][order].astype(np.int64)


def brute_force_pairs(x: np.ndarray, radius: np.ndarray, skin: float
                      ) -> tuple[np.ndarray, np.ndarray]:
    """The O(n^2) twin of :func:`find_pairs`, for tests."""
    n = radius.shape[0]
    i, j = np.triu_indices(n, k=1)
    d = x[:, i] - x[:, j]
    rsq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
    cut = radius[i] + radius[j] + skin
    keep = rsq <= cut * cut
    return i[keep].astype(np.int64), j[keep].astype(np.int64)
