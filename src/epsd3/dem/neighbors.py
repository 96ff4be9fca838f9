"""Pair neighbor list with a skin, rebuilt by the LIGGGHTS rule, carrying contact histories.

LIGGGHTS keeps pair histories in the neighbor list (spec 6.1): a pair that separates
keeps its history until the next rebuild; a rebuild keeps the history of a listed pair
only if it touches at that moment (``rsq < (cdf radsum)^2``), otherwise it starts from
zero. Pairs are stored once, ``i < j`` (particle indices), sorted by ``i * n + j``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from epsd3.errors import InputError

__all__ = ["NeighborSettings", "PairList", "brute_force_pairs", "find_pairs"]


@dataclass(frozen=True)
class NeighborSettings:
    """LIGGGHTS ``neighbor SKIN bin`` and ``neigh_modify`` settings.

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
    """

    skin: float = 0.002
    delay: int = 0
    every: int = 1
    check: bool = True
    contact_distance_factor: float = 1.0
    reset_on_separation: bool = False

    def __post_init__(self) -> None:
        if not (self.skin >= 0 and np.isfinite(self.skin)):
            raise InputError(f"`skin` must be >= 0 and finite, got {self.skin!r}")
        if self.delay < 0 or self.every < 1:
            raise InputError("`delay` must be >= 0 and `every` >= 1")
        if not self.contact_distance_factor >= 1.0:
            raise InputError("`contact_distance_factor` must be >= 1")


@dataclass(eq=False)
class PairList:
    """Candidate pairs within ``R_i + R_j + skin`` and their history columns.

    Attributes
    ----------
    i, j : ndarray of int, shape (k,)
        Particle indices, ``i < j``.
    history : ndarray, shape (h, k)
        The model's history columns per pair (h = 0 without history).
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
        d = x - self.x_build
        dsq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
        return bool(np.any(dsq > 0.25 * s.skin * s.skin))

    def build(self, x: np.ndarray, radius: np.ndarray) -> None:
        """Find the pairs within ``R_i + R_j + skin`` and carry the histories over."""
        n = radius.shape[0]
        cdf = self.settings.contact_distance_factor
        i, j = find_pairs(x, radius, self.settings.skin)
        key_new = i * n + j
        old_key = self.i * n + self.j
        new_hist = np.zeros((self.history_width, key_new.size))
        if self.history_width and old_key.size and key_new.size:
            pos = np.searchsorted(old_key, key_new)
            pos_c = np.minimum(pos, old_key.size - 1)
            listed = old_key[pos_c] == key_new
            d = x[:, i] - x[:, j]
            rsq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
            radsum = radius[i] + radius[j]
            touching = rsq < (cdf * radsum) ** 2
            keep = listed & touching
            new_hist[:, keep] = self.history[:, pos_c[keep]]
        self.i, self.j, self.history = i, j, new_hist
        self.x_build = x.copy()
        self.builds += 1
        self.ago = 0


def find_pairs(x: np.ndarray, radius: np.ndarray, skin: float) -> tuple[np.ndarray, np.ndarray]:
    """Pairs ``i < j`` with ``|x_i - x_j| <= R_i + R_j + skin``, sorted by (i, j)."""
    n = radius.shape[0]
    if n < 2:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    tree = cKDTree(x.T)
    pairs = tree.query_pairs(2.0 * float(radius.max()) + skin, output_type="ndarray")
    if pairs.size == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    i, j = np.minimum(pairs[:, 0], pairs[:, 1]), np.maximum(pairs[:, 0], pairs[:, 1])
    d = x[:, i] - x[:, j]
    rsq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
    cut = radius[i] + radius[j] + skin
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
