"""Contact geometry and relative motion: the LIGGGHTS surface model, vectorised.

For a batch of touching pairs or particle-wall contacts this builds what the normal,
tangential and rolling models read (spec 2 and 2.3, ``src/pair_gran_base.h``,
``src/fix_wall_gran_base.h``, ``src/surface_model_default.h``), in LIGGGHTS' order of
operations.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from epsd3.dem.particles import Particles
from epsd3.dem.walls import Wall
from epsd3.laws.rolling import ROLLING_INERTIA_FACTOR, pair_constants, wall_inertia

__all__ = ["ROWWISE_COLUMNS", "ContactGeometry", "PairConstants", "accumulate_cols", "add_cols",
           "coincident_centres", "cols", "pair_geometry", "put_cols", "wall_batch_geometry",
           "wall_contact_geometry", "wall_geometry"]


def cols(a: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """Columns ``idx`` of a (k, n) array: ``a[:, idx]``, about 4x faster as ``np.take``."""
    return a.take(idx, axis=1)  # the method: np.take adds a Python wrapper


#: From this many columns on, :func:`put_cols` and :func:`add_cols` go row by row: NumPy's
#: 1-D fancy assignment is about twice as fast as its 2-D one there (0.21 against 0.37 ms for
#: 6 x 21,000 columns, 8 against 18 us for 3 x 1,000), while for a few columns the loop's
#: Python costs more than it saves (2-7 against 2-4 us for one).
ROWWISE_COLUMNS = 64


def put_cols(a: np.ndarray, idx: np.ndarray, values: np.ndarray) -> None:
    """``a[:, idx] = values`` for a (k, n) array and ``values`` (k, m): the same elements."""
    if idx.size >= ROWWISE_COLUMNS:
        for row, v in zip(a, values, strict=True):
            row[idx] = v
    else:
        a[:, idx] = values


def add_cols(a: np.ndarray, idx: np.ndarray, values: np.ndarray) -> None:
    """``a[:, idx] += values`` for distinct ``idx``, as :func:`put_cols` goes about it."""
    if idx.size >= ROWWISE_COLUMNS:
        for row, v in zip(a, values, strict=True):
            row[idx] += v
    else:
        a[:, idx] += values


def accumulate_cols(a: np.ndarray, idx: np.ndarray, values: np.ndarray) -> None:
    """``a[:, idx[q]] += values[:, q]`` for q in order, ``idx`` may repeat: a column that
    appears twice gets ``(a + v_1) + v_2``, as two :func:`add_cols` one after the other
    give it (``ufunc.at`` adds element after element; one call per row).
    """
    for row, v in zip(a, values, strict=True):
        np.add.at(row, idx, v)


@dataclass(slots=True)
class ContactGeometry:
    """Per-contact geometry, struct of arrays (m contacts). Not frozen: a frozen dataclass
    takes 1.7 against 0.3 us to build, and one is built per batch and step.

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

    def astype(self, dtype: np.dtype) -> ContactGeometry:
        """The geometry with its float fields in ``dtype`` (the indices unchanged)."""
        return ContactGeometry(*(a if a.dtype.kind in "iu" else a.astype(dtype)
                                 for a in (getattr(self, f.name) for f in fields(self))))

    @property
    def is_wall(self) -> bool:
        """True for a batch of particle-wall contacts."""
        return bool(self.j.size) and bool(self.j[0] < 0)


def _tangential_velocity(vr: np.ndarray, en: np.ndarray, delta: np.ndarray, wr: np.ndarray
                         ) -> tuple[np.ndarray, np.ndarray]:
    """``vn`` and ``vtr = vt - delta x wr`` exactly as ``surface_model_default.h``.

    ``vr`` is overwritten (it becomes ``vtr``); the callers pass a temporary.
    """
    vn = vr[0] * en[0]
    buf = vr[1] * en[1]
    vn += buf
    np.multiply(vr[2], en[2], buf)
    vn += buf
    tmp = vn * en
    vt = np.subtract(vr, tmp, vr)
    dx, dy, dz = delta
    b1, b2 = buf, tmp[0]
    np.multiply(dz, wr[1], b1)
    np.multiply(dy, wr[2], b2)
    b1 -= b2
    vt[0] -= b1
    np.multiply(dx, wr[2], b1)
    np.multiply(dz, wr[0], b2)
    b1 -= b2
    vt[1] -= b1
    np.multiply(dy, wr[0], b1)
    np.multiply(dx, wr[1], b2)
    b1 -= b2
    vt[2] -= b1
    return vn, vt


class PairConstants(NamedTuple):
    """What a listed pair keeps from one neighbor build to the next, per pair (k pairs).

    Radii, masses and types do not change during a run, so these are computed once
    per build (:meth:`of`) and gathered per step (:meth:`take`) instead of being
    gathered from the particles and recomputed every step; the arithmetic is the
    same, element for element, so the bits are too.

    Attributes
    ----------
    radsum : ndarray, shape (k,)
        ``R_i + R_j`` in m.
    radsum_sq : ndarray, shape (k,)
        ``radsum * radsum`` in m^2, the contact test ``r^2 < radsum^2``.
    ri, rj : ndarray, shape (k,)
        Radii in m.
    m_eff, r_eff, i_r : ndarray, shape (k,)
        Effective mass (kg) of the normal model, rolling radius (m) and rolling
        inertia (kg m^2) of epsd3 (:func:`epsd3.laws.rolling.pair_constants`).
    itype, jtype : ndarray of int, shape (k,)
        Atom types.
    """

    radsum: NDArray[np.float64]
    radsum_sq: NDArray[np.float64]
    ri: NDArray[np.float64]
    rj: NDArray[np.float64]
    m_eff: NDArray[np.float64]
    r_eff: NDArray[np.float64]
    i_r: NDArray[np.float64]
    itype: NDArray[np.int64]
    jtype: NDArray[np.int64]

    @classmethod
    def of(cls, p: Particles, i: np.ndarray, j: np.ndarray, *, dimension: int = 3
           ) -> PairConstants:
        """The constants of the pairs ``(i, j)`` of ``p``."""
        ri, rj = p.radius.take(i), p.radius.take(j)
        mi, mj = p.mass.take(i), p.mass.take(j)
        radsum = ri + rj
        m_eff = mi * mj
        m_eff /= mi + mj
        r_eff, i_r = pair_constants(ri, rj, mi, mj, dimension=dimension)
        return cls(radsum, radsum * radsum, ri, rj, m_eff, r_eff, i_r, p.type.take(i),
                   p.type.take(j))

    def take(self, idx: np.ndarray) -> PairConstants:
        """The constants of the pairs ``idx``."""
        return PairConstants(*(a.take(idx) for a in self))


def pair_geometry(p: Particles, i: np.ndarray, j: np.ndarray, const: PairConstants,
                  delta: np.ndarray, rsq: np.ndarray) -> ContactGeometry:
    """Geometry of touching pairs ``(i, j)`` with ``delta = x_i - x_j`` and ``rsq = |delta|^2``.

    ``const`` holds the pairs' :class:`PairConstants`, in the order of ``i`` and ``j``.
    """
    r = np.sqrt(rsq)
    rinv = 1.0 / r
    en = delta * rinv
    overlap = const.radsum - r
    cri = const.ri - 0.5 * overlap
    crj = const.rj - 0.5 * overlap
    om_i, om_j = cols(p.omega, i), cols(p.omega, j)
    wr = cri * om_i
    tmp = crj * om_j
    wr += tmp
    wr *= rinv
    vr = cols(p.v, i)
    vr -= cols(p.v, j)
    vn, vtr = _tangential_velocity(vr, en, delta, wr)
    np.subtract(om_i, om_j, om_i)  # the relative rotation of epsd3
    return ContactGeometry(i, j, const.jtype, en, delta, overlap, vn, vtr, cri, crj,
                           const.r_eff, const.m_eff, om_i, const.i_r)


def coincident_centres(p: Particles, i: np.ndarray, j: np.ndarray) -> tuple[int, str] | None:
    """The first particle and what is wrong when listed pairs ``(i, j)`` have coincident
    centres, else None.

    At distance 0 the contact normal ``delta / r`` of :func:`pair_geometry` is 0/0 and every
    force of the pair is NaN. The check is one pass over the pairs; it runs at the run
    setup and when a guarded run fails, never in the step itself.
    """
    same = np.flatnonzero((cols(p.x, i) == cols(p.x, j)).all(axis=0))
    if not same.size:
        return None
    a, b = int(i[same[0]]), int(j[same[0]])
    more = f" (and {same.size - 1} more pairs)" if same.size > 1 else ""
    return a, (f"particles {a} (id {int(p.id[a])}) and {b} (id {int(p.id[b])}) have coincident "
               f"centres at {p.x[:, a].tolist()}{more}: at distance 0 their contact has no "
               f"normal direction and its forces are NaN. Move one of them (two atoms "
               f"created or inserted at the same place)")


def wall_geometry(p: Particles, wall: Wall, idx: np.ndarray, gap: np.ndarray, *,
                  dimension: int = 3) -> ContactGeometry:
    """Geometry of the particles ``idx`` touching ``wall`` (``gap`` their gaps, <= 0)."""
    return wall_batch_geometry(p, (wall,), [idx], idx, gap, dimension=dimension)


def wall_batch_geometry(p: Particles, walls: tuple[Wall, ...], touches: list[np.ndarray],
                        idx: np.ndarray, gap: np.ndarray, *, dimension: int = 3
                        ) -> ContactGeometry:
    """:func:`wall_geometry` of several walls in one batch, contact for contact the same bits.

    ``touches`` are the touching particles of each wall, ``idx`` and ``gap`` their
    concatenation and gaps in wall order.
    """
    m = idx.size
    delta = np.empty((3, m))
    jtype = np.repeat(np.array([w.material_type for w in walls], np.int64),
                      [t.size for t in touches])
    v_wall = None  # the surface velocities, once a moving wall has contacts
    start = 0
    for wall, touch in zip(walls, touches, strict=True):
        sl = slice(start, start + touch.size)
        start += touch.size
        if touch.size:
            delta[:, sl] = wall.centre_offset(p.x, touch)
            if wall.shear is not None:
                if v_wall is None:
                    v_wall = np.zeros((3, m))
                v_wall[:, sl] = wall.surface_velocity(p.x, touch)
    return wall_contact_geometry(p, idx, gap, delta, jtype, v_wall, dimension=dimension)


def wall_contact_geometry(p: Particles, idx: np.ndarray, gap: np.ndarray, delta: np.ndarray,
                          jtype: np.ndarray, v_wall: np.ndarray | None, *, dimension: int = 3
                          ) -> ContactGeometry:
    """Geometry of particle-wall contacts from what the wall resolved (``fix_wall_gran_base.h``).

    ``idx`` are the touching particles, ``gap`` their gaps (m, <= 0), ``delta`` (3, m) the
    vectors from the contact points to the centres (m), ``jtype`` the walls' material types
    and ``v_wall`` (3, m) the wall velocities at the contacts in m/s (None: at rest).
    """
    rad, mass = p.radius.take(idx), p.mass.take(idx)
    overlap0 = -gap  # LIGGGHTS passes the sign-corrected gap as sidata.deltan
    r = rad - overlap0
    rinv = 1.0 / r
    en = delta * rinv
    cr = rad - 0.5 * overlap0
    om = cols(p.omega, idx)
    wr = cr * om
    wr *= rinv
    vr = cols(p.v, idx)
    if v_wall is not None:  # v - 0 is v to the bit, so only moving walls need the subtraction
        vr -= v_wall
    vn, vtr = _tangential_velocity(vr, en, delta, wr)
    i_r = wall_inertia(mass, rad, ROLLING_INERTIA_FACTOR[dimension])  # wall_inputs' I_r
    return ContactGeometry(idx, np.full(idx.size, -1, np.int64), jtype, en, delta, rad - r, vn,
                           vtr, cr, cr, rad, mass, wr, i_r)
