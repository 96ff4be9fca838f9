"""LIGGGHTS' local atom order and its neighbor bins, which fix the order of every sum.

Floating-point addition is not associative, so the force on a particle with three or more
contacts has LIGGGHTS' bits only if its contributions are added in LIGGGHTS' order. That
order comes from two things this module reproduces (LIGGGHTS-PUBLIC 3.8.0, serial):

- the **local order** of the atoms (the order of LIGGGHTS' per-atom arrays): atoms are
  appended as they are created (``create_atoms``, ``read_data``, insertion); a deleted or
  lost atom's slot is filled by the last local atom (``Comm::exchange``, one pass per
  dimension, and ``delete_atoms``); ``atom_modify sort Nfreq binsize`` (default 1000 and
  half the neighbor cutoff, ``src/atom.cpp``) reorders the atoms by spatial bin, stable
  within a bin, at every run setup and at the first neighbor build at or after the next
  multiple of Nfreq (``Atom::sort``, ``Verlet::setup`` and ``Verlet::run``);
- the **neighbor bins** (``Neighbor::setup_bins``, ``coord2bin``, the half/bin/newtoff
  stencil of ``src/neigh_stencil.cpp``): the neighbors of atom i are listed bin by bin in
  stencil order, lexicographic in the bin offset (dz, dy, dx), and within a bin in local
  order (``granular_bin_no_newton``, ``src/neigh_gran.cpp``).

The stepper keeps its arrays in creation order; :class:`LocalOrder` holds the permutation.
Sorting and binning need the box (:class:`~epsd3.dem.domain.Domain`); without one, the
stepper never sorts and puts every atom in one bin.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from epsd3.errors import InputError

__all__ = ["LocalOrder", "NeighborBins", "SortSettings", "neighbor_cutoff"]


@dataclass(frozen=True)
class SortSettings:
    """``atom_modify sort Nfreq binsize``.

    Parameters
    ----------
    every : int, default 1000
        Sort every ``every`` steps (at the first neighbor build at or after each multiple);
        0 never sorts (``atom_modify sort 0 0``).
    binsize : float, default 0.0
        Sort bin size in m; 0 takes half the neighbor cutoff, as LIGGGHTS.
    """

    every: int = 1000
    binsize: float = 0.0

    def __post_init__(self) -> None:
        if self.every < 0 or not (self.binsize >= 0 and np.isfinite(self.binsize)):
            raise InputError("`every` must be >= 0 and `binsize` >= 0 and finite "
                             "(atom_modify sort Nfreq binsize)")


def neighbor_cutoff(radius_max: float, skin: float, cdf: float = 1.0) -> float:
    """``Neighbor::cutneighmax`` of a granular pair style, in m.

    ``PairGran::init_one`` gives the type pairs the cutoff ``(R_max + R_max) cdf`` (the
    largest radius present at the run's start, and of any particle an insertion fix will
    add); the neighbor cutoff adds the skin to its square root, in that order.
    """
    cut = (radius_max + radius_max) * cdf
    if cut <= 0.0:
        return 0.0
    return float(np.sqrt(cut * cut)) + skin


@dataclass(frozen=True)
class NeighborBins:
    """LIGGGHTS' neighbor bins of an orthogonal box (``Neighbor::setup_bins``).

    Attributes
    ----------
    lo, hi : ndarray, shape (3,)
        The box in m.
    nbin : ndarray of int, shape (3,)
        Bins per dimension (1 in z in 2D).
    bininv : ndarray, shape (3,)
        Inverse bin widths in 1/m.
    """

    lo: NDArray[np.float64]
    hi: NDArray[np.float64]
    nbin: NDArray[np.int64]
    bininv: NDArray[np.float64]

    @classmethod
    def of(cls, lo: np.ndarray, hi: np.ndarray, cutneighmax: float, dimension: int = 3
           ) -> NeighborBins:
        """The bins for a box and a neighbor cutoff (bin size about half the cutoff)."""
        lo, hi = np.asarray(lo, np.float64), np.asarray(hi, np.float64)
        bbox = hi - lo
        size = 0.5 * cutneighmax
        if size == 0.0:
            size = float(bbox[0])
        inv = 1.0 / size
        nbin = np.maximum((bbox * inv).astype(np.int64), 1)
        if dimension == 2:
            nbin[2] = 1
        binsize = bbox / nbin
        return cls(lo, hi, nbin, 1.0 / binsize)

    def coord2bin(self, x: np.ndarray) -> NDArray[np.int64]:
        """Global bin coordinates (3, m) of positions ``x`` (3, m), as ``coord2bin``.

        Inside the box ``int((x - lo) / size)``, at most ``nbin - 1``; at or above ``hi``
        ``int((x - hi) / size) + nbin``; below ``lo`` ``int((x - lo) / size) - 1`` (C's
        truncation toward zero).
        """
        lo, hi, inv = self.lo[:, None], self.hi[:, None], self.bininv[:, None]
        nbin = self.nbin[:, None]
        inside = np.minimum(np.trunc((x - lo) * inv).astype(np.int64), nbin - 1)
        above = np.trunc((x - hi) * inv).astype(np.int64) + nbin
        below = np.trunc((x - lo) * inv).astype(np.int64) - 1
        return np.where(x >= hi, above, np.where(x >= lo, inside, below))


def stencil_rank(offset: np.ndarray) -> NDArray[np.int64]:
    """The rank of bin offsets (3, m) (dx, dy, dz) in LIGGGHTS' stencil order.

    ``stencil_half_bin_3d_no_newton`` lists the bins with z outermost and x innermost, so
    the rank is lexicographic in (dz, dy, dx); only the order of the ranks matters.
    """
    if offset.shape[1] == 0:
        return np.zeros(0, np.int64)
    k = int(np.abs(offset).max())
    w = 2 * k + 1
    return ((offset[2] + k) * w + (offset[1] + k)) * w + (offset[0] + k)


@dataclass(eq=False)
class LocalOrder:
    """LIGGGHTS' local order of n atoms, as a permutation of the stepper's creation order.

    Parameters
    ----------
    n : int
        Number of atoms (local order = creation order at first).
    sort : SortSettings, optional
        ``atom_modify sort`` (LIGGGHTS' default: every 1000 steps, half the cutoff).

    Attributes
    ----------
    index : ndarray of int, shape (n,)
        ``index[k]`` is the creation index of the k-th local atom.
    next_sort : int
        The step at or after which the next neighbor build sorts (``Atom::nextsort``).
    """

    n: int
    sort: SortSettings = field(default_factory=SortSettings)
    index: NDArray[np.int64] = field(init=False)
    next_sort: int = 0

    def __post_init__(self) -> None:
        self.index = np.arange(self.n, dtype=np.int64)

    def position(self) -> NDArray[np.int64]:
        """``position[a]``: the local position of the atom of creation index ``a``."""
        pos = np.empty_like(self.index)
        pos[self.index] = np.arange(self.index.size)
        return pos

    def sort_due(self, step: int) -> bool:
        """True when a neighbor build at ``step`` sorts (``ntimestep >= nextsort``)."""
        return self.sort.every > 0 and step >= self.next_sort

    def sort_atoms(self, x: np.ndarray, lo: np.ndarray, hi: np.ndarray, cutneighmax: float,
                   step: int, dimension: int = 3) -> None:
        """``Atom::sort`` at ``step``: order the atoms by sort bin, stable within a bin.

        Sort bins of ``binsize`` (or half ``cutneighmax``) fill the box ``lo``, ``hi``;
        ``x`` (3, n) is in creation order. Nothing moves with one bin; ``next_sort``
        advances either way.
        """
        every = self.sort.every
        if every <= 0:
            return
        self.next_sort = (step // every) * every + every
        size = self.sort.binsize if self.sort.binsize > 0.0 else 0.5 * cutneighmax
        if size == 0.0:
            raise InputError("Atom sorting has bin size = 0.0")
        span = hi - lo
        nbin = np.maximum((span * (1.0 / size)).astype(np.int64), 1)
        if dimension == 2:
            nbin[2] = 1
        if int(nbin.prod()) == 1:
            return
        inv = nbin / span
        xl = x[:, self.index]
        c = np.trunc((xl - lo[:, None]) * inv[:, None]).astype(np.int64)
        c = np.clip(c, 0, (nbin - 1)[:, None])
        ibin = (c[2] * nbin[1] + c[1]) * nbin[0] + c[0]
        self.index = self.index[np.argsort(ibin, kind="stable")]

    def delete(self, *passes: np.ndarray) -> NDArray[np.int64]:
        """Delete atoms as LIGGGHTS does: the last local atom fills each hole.

        Each pass is a boolean mask over creation indices; a pass walks the local order
        and, at each flagged atom, copies the last local atom into its slot and looks at
        that slot again (``Comm::exchange`` makes one pass per dimension, ``delete_atoms``
        one). Afterwards the creation indices of the kept atoms are renumbered 0..k-1 in
        creation order.

        Returns
        -------
        ndarray of int, shape (n,)
            The new creation index of each old one, -1 for a deleted atom.
        """
        order = self.index.tolist()
        for flagged in passes:
            gone = np.asarray(flagged, bool)
            if not gone.any():
                continue
            k, m = 0, len(order)
            while k < m:
                if gone[order[k]]:
                    order[k] = order[m - 1]
                    m -= 1
                else:
                    k += 1
            del order[m:]
        keep = np.zeros(self.n, bool)
        keep[order] = True
        new = np.where(keep, np.cumsum(keep) - 1, -1)
        self.index = new[np.asarray(order, np.int64)]
        self.n = int(keep.sum())
        return new

    def append(self, k: int) -> None:
        """``k`` new atoms (creation indices n..n+k-1) at the end of the local order."""
        self.index = np.concatenate([self.index, np.arange(self.n, self.n + k)])
        self.n += k
