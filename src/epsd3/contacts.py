"""Contact geometry and relative motion: the LIGGGHTS surface model, vectorised.

For a batch of touching pairs or particle-wall contacts this builds what the normal,
tangential and rolling models read (spec 2 and 2.3, ``src/pair_gran_base.h``,
``src/fix_wall_gran_base.h``, ``src/surface_model_default.h``), in LIGGGHTS' order of
operations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from epsd3.kernels.rolling import pair_inputs, wall_inputs
from epsd3.particles import Particles
from epsd3.walls import PlaneWall

__all__ = ["ContactGeometry", "cols", "pair_geometry", "wall_geometry"]


def cols(a: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """Columns ``idx`` of a (k, n) array: ``a[:, idx]``, about 4x faster as ``np.take``."""
    return np.take(a, idx, axis=1)


@dataclass(frozen=True)
class ContactGeometry:
    """Per-contact geometry, struct of arrays (m contacts).

    Attributes
    ----------
    i : ndarray of int, shape (m,)
        Particle index of side i.
    j : ndarray of int, shape (m,)
        Particle index of side j, -1 for a wall.
    jtype : ndarray of int, shape (m,)
        Atom type of j (the wall's material type for a wall).
    en : ndarray, shape (3, m)
        Unit normal from j (or the wall) to i.
    delta : ndarray, shape (3, m)
        ``x_i - x_j`` (pair) or centre minus foot point on the plane (wall), m.
    overlap : ndarray, shape (m,)
        Overlap ``radsum - r`` in m, as the normal model reads it.
    vn : ndarray, shape (m,)
        Normal relative velocity in m/s.
    vtr : ndarray, shape (3, m)
        Tangential relative velocity of the contact points in m/s.
    cri, crj : ndarray, shape (m,)
        Lever arms from the centres to the contact point in m (crj unused for walls).
    r_eff, m_eff : ndarray, shape (m,)
        Effective radius (m) and mass (kg) of the normal model.
    w, i_r : ndarray
        Relative rotation (3, m) in rad/s and rolling inertia (m,) in kg m^2 of epsd3.
    """

    i: NDArray[np.int64]
    j: NDArray[np.int64]
    jtype: NDArray[np.int64]
    en: NDArray[np.float64]
    delta: NDArray[np.float64]
    overlap: NDArray[np.float64]
    vn: NDArray[np.float64]
    vtr: NDArray[np.float64]
    cri: NDArray[np.float64]
    crj: NDArray[np.float64]
    r_eff: NDArray[np.float64]
    m_eff: NDArray[np.float64]
    w: NDArray[np.float64]
    i_r: NDArray[np.float64]

    @property
    def is_wall(self) -> bool:
        """True for a batch of particle-wall contacts."""
        return bool(self.j.size) and bool(self.j[0] < 0)


def _tangential_velocity(vr: np.ndarray, en: np.ndarray, delta: np.ndarray, wr: np.ndarray
                         ) -> tuple[np.ndarray, np.ndarray]:
    """``vn`` and ``vtr = vt - delta x wr`` exactly as ``surface_model_default.h``."""
    vn = vr[0] * en[0] + vr[1] * en[1] + vr[2] * en[2]
    vt = vr - vn * en
    dx, dy, dz = delta
    vtr = np.empty_like(vt)
    vtr[0] = vt[0] - (dz * wr[1] - dy * wr[2])
    vtr[1] = vt[1] - (dx * wr[2] - dz * wr[0])
    vtr[2] = vt[2] - (dy * wr[0] - dx * wr[1])
    return vn, vtr


def pair_geometry(p: Particles, i: np.ndarray, j: np.ndarray, delta: np.ndarray,
                  rsq: np.ndarray, *, dimension: int = 3) -> ContactGeometry:
    """Geometry of touching pairs ``(i, j)`` with ``delta = x_i - x_j`` and ``rsq = |delta|^2``."""
    r = np.sqrt(rsq)
    rinv = 1.0 / r
    en = delta * rinv
    ri, rj = p.radius[i], p.radius[j]
    mi, mj = p.mass[i], p.mass[j]
    overlap = (ri + rj) - r
    cri = ri - 0.5 * overlap
    crj = rj - 0.5 * overlap
    om_i, om_j = cols(p.omega, i), cols(p.omega, j)
    wr = (cri * om_i + crj * om_j) * rinv
    vn, vtr = _tangential_velocity(cols(p.v, i) - cols(p.v, j), en, delta, wr)
    roll = pair_inputs(om_i, om_j, ri, rj, mi, mj, dimension=dimension, validate=False)
    return ContactGeometry(i, j, p.type[j], en, delta, overlap, vn, vtr, cri, crj,
                           roll.r_eff, mi * mj / (mi + mj), roll.w, roll.i_r)


def wall_geometry(p: Particles, wall: PlaneWall, idx: np.ndarray, gap: np.ndarray, *,
                  dimension: int = 3) -> ContactGeometry:
    """Geometry of the particles ``idx`` touching ``wall`` (``gap`` their gaps, <= 0)."""
    m = idx.size
    rad, mass = p.radius[idx], p.mass[idx]
    overlap0 = -gap  # LIGGGHTS passes the sign-corrected gap as sidata.deltan
    delta = wall.centre_offset(p.x, idx)
    r = rad - overlap0
    rinv = 1.0 / r
    en = delta * rinv
    cr = rad - 0.5 * overlap0
    om = cols(p.omega, idx)
    wr = cr * om * rinv
    vn, vtr = _tangential_velocity(cols(p.v, idx) - wall.velocity[:, None], en, delta, wr)
    i_r = wall_inputs(om, rad, mass, overlap0, dimension=dimension,
                      validate=False).i_r
    return ContactGeometry(idx, np.full(m, -1, np.int64), np.full(m, wall.material_type),
                           en, delta, rad - r, vn, vtr, cr, cr, rad, mass, wr, i_r)
