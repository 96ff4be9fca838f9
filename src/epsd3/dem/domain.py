"""The simulation box and its boundaries as LIGGGHTS 3.8.0 keeps them (serial, orthogonal).

``boundary`` takes one letter per side (``src/domain.cpp``): ``f`` fixed (atoms that leave
are lost, ``Comm::exchange``), ``s`` shrink-wrapped and ``m`` shrink-wrapped with the initial
box as minimum (``Domain::set_initial_box`` and ``Domain::reset_box``, at every run setup and
neighbor build), ``p`` periodic: positions wrapped with image flags at every run setup and
neighbor build (``Domain::pbc``), and ghost images of the atoms near a periodic boundary
(``Comm::setup``, ``Comm::borders`` with LIGGGHTS' granular slab), whose positions follow
their owners every step. With ``newton off`` a contact across a periodic boundary is
computed from both sides, each side with its own history, each applying the force to its
own atom only (:mod:`epsd3.dem.neighbors`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from epsd3.errors import InputError

__all__ = ["Domain", "Ghosts"]

#: ``SMALL`` of ``src/domain.cpp``: a shrink-wrapped side sits this fraction of the initial
#: box length beyond the outermost atom.
SMALL = 1.0e-4
#: ``Domain::reset_box``' ``BIG``: the extent of no atoms is (+BIG, -BIG), in m.
_BIG = 1.0e20


@dataclass(frozen=True)
class Ghosts:
    """Periodic images of atoms, in LIGGGHTS' ghost order (``Comm::borders``).

    Attributes
    ----------
    owner : ndarray of int, shape (g,)
        The particle (creation index) each ghost images.
    shift : ndarray of int, shape (3, g)
        The box lengths added per dimension (-1, 0 or 1).
    """

    owner: NDArray[np.int64]
    shift: NDArray[np.int64]

    @property
    def size(self) -> int:
        """Number of ghosts."""
        return int(self.owner.size)

    def positions(self, x: np.ndarray, prd: np.ndarray) -> NDArray[np.float64]:
        """Ghost positions (3, g) from the owners' ``x``: ``x + shift prd``, per component
        (what ``pack_border`` and ``pack_comm`` send)."""
        return x[:, self.owner] + self.shift * prd[:, None]


@dataclass(eq=False)
class Domain:
    """An orthogonal box with LIGGGHTS' boundary styles; ``lo`` and ``hi`` change in place.

    Build it with :meth:`create` (``Domain::set_initial_box``).

    Attributes
    ----------
    lo, hi : ndarray, shape (3,)
        The box in m.
    boundary : str
        Six letters, lo and hi side per dimension, each of ``p f s m``.
    dimension : {3, 2}
    small : ndarray, shape (3,)
        ``SMALL`` times the initial box lengths, in m.
    minimum_lo, minimum_hi : ndarray, shape (3,)
        The initial box, the limits of ``m`` sides.
    extents : list of callable
        Each returns points (3, m) that shrink-wrapped sides also wrap, as LIGGGHTS' fixes
        extend the box (``Modify::box_extent``; a mesh fix: its nodes, ``FixMesh::box_extent``).
    """

    lo: NDArray[np.float64]
    hi: NDArray[np.float64]
    boundary: str
    dimension: int = 3
    small: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    minimum_lo: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    minimum_hi: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    extents: list[Callable[[], np.ndarray]] = field(default_factory=list)

    @classmethod
    def create(cls, lo: np.ndarray, hi: np.ndarray, boundary: str = "ffffff",
               dimension: int = 3) -> Domain:
        """``Domain::set_initial_box``: ``s`` sides move out by ``small``, ``m`` sides
        remember the box as their minimum. ``lo`` and ``hi`` are used (and changed) in place."""
        if len(boundary) != 6 or any(c not in "pfsm" for c in boundary) or any(
                ("p" in boundary[2 * d:2 * d + 2]) and boundary[2 * d:2 * d + 2] != "pp"
                for d in range(3)):
            raise InputError(f"`boundary` must be six letters of p f s m, p on both sides "
                             f"of a dimension, got {boundary!r}")
        lo, hi = np.asarray(lo, np.float64), np.asarray(hi, np.float64)
        if not (lo < hi).all():
            raise InputError("Box bounds are invalid")
        small = SMALL * (hi - lo)
        dom = cls(lo, hi, boundary, dimension, small, lo.copy(), hi.copy())
        for d in range(3):
            if boundary[2 * d] == "s":
                lo[d] -= small[d]
            if boundary[2 * d + 1] == "s":
                hi[d] += small[d]
        return dom

    @property
    def periodic(self) -> NDArray[np.bool_]:
        """Periodic dimensions, shape (3,)."""
        return np.array([self.boundary[2 * d] == "p" for d in range(3)])

    @property
    def shrink(self) -> bool:
        """True when some side is shrink-wrapped (``s`` or ``m``): the box changes."""
        return "s" in self.boundary or "m" in self.boundary

    @property
    def prd(self) -> NDArray[np.float64]:
        """Box lengths in m (``Domain::set_global_box``)."""
        return self.hi - self.lo

    def reset_box(self, x: np.ndarray) -> None:
        """``Domain::reset_box``: shrink-wrapped sides around the atoms ``x`` (3, n) and the
        points of :attr:`extents`."""
        if self.extents:
            x = np.concatenate([x, *(extent() for extent in self.extents)], axis=1)
        if not self.shrink:
            return
        if x.shape[1]:
            xmin, xmax = x.min(axis=1), x.max(axis=1)
        else:  # LIGGGHTS' extents of nothing: an s face then leaves an illegal box
            xmin, xmax = np.full(3, _BIG), np.full(3, -_BIG)
        for d in range(3):
            lo_side, hi_side = self.boundary[2 * d], self.boundary[2 * d + 1]
            if lo_side == "s":
                self.lo[d] = xmin[d] - self.small[d]
            elif lo_side == "m":
                self.lo[d] = min(xmin[d] - self.small[d], self.minimum_lo[d])
            if hi_side == "s":
                self.hi[d] = xmax[d] + self.small[d]
            elif hi_side == "m":
                self.hi[d] = max(xmax[d] + self.small[d], self.minimum_hi[d])
            if self.lo[d] > self.hi[d]:
                raise InputError("Illegal simulation box")

    def pbc(self, x: np.ndarray, image: np.ndarray) -> None:
        """``Domain::pbc``: wrap ``x`` (3, n) into ``lo <= x < hi`` in the periodic
        dimensions, counting the crossings in ``image`` (3, n), both in place."""
        for d in np.flatnonzero(self.periodic):
            lo, hi, prd = self.lo[d], self.hi[d], self.hi[d] - self.lo[d]
            below = x[d] < lo
            xd = np.where(below, x[d] + prd, x[d])
            above = xd >= hi
            x[d] = np.where(above, np.maximum(xd - prd, lo), xd)
            image[d] += above.astype(np.int64) - below

    def remap(self, x: np.ndarray) -> NDArray[np.float64]:
        """``Domain::remap`` of positions ``x`` (3, m): a copy moved by whole box lengths
        into ``lo <= x < hi`` in the periodic dimensions (what contact dumps report)."""
        x = np.array(x, np.float64)
        for d in np.flatnonzero(self.periodic):
            lo, hi, prd = self.lo[d], self.hi[d], self.hi[d] - self.lo[d]
            while (low := x[d] < lo).any():
                x[d, low] += prd
            while (high := x[d] >= hi).any():
                x[d, high] -= prd
            np.maximum(x[d], lo, out=x[d])
        return x

    def lost(self, x: np.ndarray) -> NDArray[np.bool_]:
        """Atoms outside a fixed side, per dimension (3, n) (``Comm::exchange``: < lo,
        >= hi); shrink-wrapped and periodic sides lose nothing."""
        out = np.zeros(x.shape, bool)
        for d in range(3):
            if self.boundary[2 * d] == "f":
                out[d] |= x[d] < self.lo[d]
            if self.boundary[2 * d + 1] == "f":
                out[d] |= x[d] >= self.hi[d]
        return out

    def ghosts(self, x: np.ndarray, radius: np.ndarray, cutghost: float, skin: float
               ) -> Ghosts:
        """The ghost images of ``Comm::borders`` for atoms at ``x`` (3, n), radii ``radius``.

        Per periodic dimension (x, y, then z in 3D), over the atoms and the ghosts made so
        far: those with ``x_d <= lo + w + R`` are imaged at ``+prd``, then those with
        ``x_d >= hi - w - R`` at ``-prd``, with LIGGGHTS' granular slab
        ``w = cutghost/2 + skin/2``.

        Raises
        ------
        InputError
            When a periodic length is not above ``cutghost`` (LIGGGHTS would image atoms
            more than once; epsd3 does not).
        """
        owner = np.arange(x.shape[1], dtype=np.int64)
        shift = np.zeros((3, owner.size), np.int64)
        if not self.periodic.any():
            return Ghosts(owner[:0], shift[:, :0])
        prd = self.prd
        w = cutghost / 2.0 + skin / 2.0
        for d in range(3 if self.dimension == 3 else 2):
            if not self.periodic[d]:
                continue
            if cutghost >= prd[d]:
                raise InputError(f"the periodic box length {prd[d]!r} m in {'xyz'[d]} is not "
                                 f"above the ghost cutoff {cutghost!r} m: epsd3 images each "
                                 f"atom once per side (make the box longer)")
            pos = x[d, owner] + shift[d] * prd[d]
            r = radius[owner]
            low = np.flatnonzero(pos <= (self.lo[d] + w) + r)
            high = np.flatnonzero(pos >= (self.hi[d] - w) - r)
            add = []
            for sel, sign in ((low, 1), (high, -1)):
                s = shift[:, sel].copy()
                s[d] += sign
                add.append((owner[sel], s))
            owner = np.concatenate([owner] + [a for a, _ in add])
            shift = np.concatenate([shift] + [s for _, s in add], axis=1)
        n = x.shape[1]
        return Ghosts(owner[n:], shift[:, n:])
