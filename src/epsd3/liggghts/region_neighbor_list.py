"""The overlap check of an insertion: LIGGGHTS' ``RegionNeighborList``, its bins included.

Mirrors ``src/region_neighbor_list_I.h`` of LIGGGHTS 3.8.0 (``RegionNeighborList<false>``, as
``FixInsert`` uses it): the spheres near the insertion volume and those inserted so far sit in
bins of about four largest insertion radii over a bounding box; a candidate sphere overlaps if
one of them in its own bin or the 26 around it has ``|x - x_j|^2 <= (r + r_j)^2``. The bins
are reproduced exactly (their size, the failsafe for too many, the index of a point), so that
a sphere LIGGGHTS does not see because it lies beyond the neighbouring bins (one larger than
three insertion radii) is not seen here either.
"""

from __future__ import annotations

import numpy as np

__all__ = ["RegionNeighborList"]

#: ``SMALL_REGION_NEIGHBOR_LIST``: the round-off margin of the ghost bins.
_SMALL = 1.0e-6
#: Most bins before the failsafe bin size (``max_bins``).
_MAX_BINS = 8_000_000
#: The 27 bins a candidate is checked against, its own first and the corners last (the
#: verdict is the same in any order; a near overlap is found sooner).
_STENCIL = sorted(((i, j, k) for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1)),
                  key=lambda d: d[0] * d[0] + d[1] * d[1] + d[2] * d[2])


class RegionNeighborList:
    """Spheres in bins, asked whether a new one would overlap (``hasOverlap``).

    Parameters
    ----------
    lo, hi : array_like, shape (3,)
        The bounding box in m (``setBoundingBox(bb, maxrad, true, true)``).
    maxrad : float
        Largest insertion radius in m; the bins are about ``4 maxrad`` wide.
    """

    def __init__(self, lo: np.ndarray, hi: np.ndarray, maxrad: float) -> None:
        self.lo = np.array(lo, dtype=np.float64)
        self.hi = np.array(hi, dtype=np.float64)
        self._lo, self._hi = self.lo.tolist(), self.hi.tolist()
        extent = [float(h - low) for low, h in zip(self.lo, self.hi, strict=True)]
        optimal = 4 * maxrad
        inverse = 1.0 / optimal
        for _failsafe in (False, True):
            self.nbin = [max(int((e + optimal * 1e-10) * inverse), 1) for e in extent]
            size = [e / n for e, n in zip(extent, self.nbin, strict=True)]
            self.bininv = [1.0 / s for s in size]
            count = 1
            for d in range(3):  # the bins of the box and of its ghosts, as setBoundingBox
                low = self.lo[d] - _SMALL * extent[d]
                first = int((low - self.lo[d]) * self.bininv[d]) - (low < self.lo[d])
                last = int((self.hi[d] + _SMALL * extent[d] - self.lo[d]) * self.bininv[d])
                count *= last - first + 3
            if count <= _MAX_BINS:
                break
            inverse = 1.0 / (max(extent) / 100.0)
        self.bins: dict[tuple[int, int, int], list[tuple[float, float, float, float]]] = {}
        self.count = 0

    def __len__(self) -> int:
        """Spheres in the list (``count()``)."""
        return self.count

    def contains(self, x: np.ndarray) -> np.ndarray:
        """Points (3, n) in the bounding box, faces included (``isInBoundingBox``)."""
        return np.all((x >= self.lo[:, None]) & (x <= self.hi[:, None]), axis=0)

    def _bin(self, x: np.ndarray) -> np.ndarray:
        """Bin coordinates (3, n) of points (3, n) (``coord2bin``)."""
        out = np.empty(x.shape, np.int64)
        for d in range(3):
            lo, hi, inv, n = self.lo[d], self.hi[d], self.bininv[d], self.nbin[d]
            c = x[d]
            above = ((c - hi) * inv).astype(np.int64) + n
            inside = np.minimum(((c - lo) * inv).astype(np.int64), n - 1)
            below = ((c - lo) * inv).astype(np.int64) - 1
            out[d] = np.where(c >= hi, above, np.where(c >= lo, inside, below))
        return out

    def _bin_of(self, x: tuple[float, float, float]) -> tuple[int, int, int]:
        """``coord2bin`` of one point, in Python floats (the same operations as :meth:`_bin`)."""
        out = []
        for c, lo, hi, inv, n in zip(x, self._lo, self._hi, self.bininv, self.nbin,
                                     strict=True):
            if c >= hi:
                out.append(int((c - hi) * inv) + n)
            elif c >= lo:
                out.append(min(int((c - lo) * inv), n - 1))
            else:
                out.append(int((c - lo) * inv) - 1)
        return out[0], out[1], out[2]

    def insert(self, x: np.ndarray, radius: np.ndarray) -> None:
        """Add spheres: centres (3, k) in m and radii (k,) in m."""
        x = np.asarray(x, np.float64).reshape(3, -1)
        radius = np.asarray(radius, np.float64).ravel()
        for (i, j, k), (x0, x1, x2), r in zip(self._bin(x).T.tolist(), x.T.tolist(),
                                              radius.tolist(), strict=True):
            self.bins.setdefault((i, j, k), []).append((x0, x1, x2, r))
        self.count += radius.size

    def has_overlap(self, x: np.ndarray, radius: float) -> bool:
        """Whether a sphere at ``x`` (3,) of ``radius`` (m) touches one in the stencil."""
        x0, x1, x2 = (float(c) for c in x)
        i, j, k = self._bin_of((x0, x1, x2))
        bins = self.bins
        for di, dj, dk in _STENCIL:
            for y0, y1, y2, r in bins.get((i + di, j + dj, k + dk), ()):
                d0, d1, d2 = x0 - y0, x1 - y1, x2 - y2
                radsum = radius + r
                if d0 * d0 + d1 * d1 + d2 * d2 <= radsum * radsum:
                    return True
        return False
