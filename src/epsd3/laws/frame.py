"""Carry a contact's stored spring vector with its contact frame (the objective options).

LIGGGHTS keeps the tangential shear and the epsd3 rolling torque in the global frame and
never turns them with the contact (``liggghts_contact_spec.md`` 5.4 and 10 item 4). The
options ``objective_tangential_history`` and ``objective_rolling_history`` of
:mod:`epsd3.laws.options` turn them, before the law runs, by the rotation that takes the
contact's previous normal to its current one: :func:`carry_with_frame`. The model composition
(:func:`epsd3.dem.model.contact_forces`) calls it on the history rows of every law that
declares :attr:`~epsd3.laws.base.SubModel.frame_history`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from epsd3.laws.common import blocks, dot

#: Contacts per block, as the kernels' (:data:`epsd3.laws.rolling.BLOCK`): the temporaries
#: of a block stay in the L2 cache.
BLOCK = 16384

__all__ = ["carry_with_frame"]


def carry_with_frame(vec: NDArray[np.floating], en_old: NDArray[np.floating],
                     en: NDArray[np.floating], *, project: bool = False) -> None:
    r"""Rotate the vectors ``vec`` (3, m) in place by the rotation taking ``en_old`` to ``en``.

    Parameters
    ----------
    vec : ndarray, shape (3, m)
        The stored vectors (a spring displacement in m or torque in N m), rotated in place.
    en_old : ndarray, shape (3, m)
        Each contact's unit normal when ``vec`` was stored; a zero column (a new contact, whose
        history is zero) is the identity.
    en : ndarray, shape (3, m)
        The current unit normals.
    project : bool, default False
        Then remove the normal part, ``vec -= (vec . en) en`` (the rolling history with
        torsion off).

    Notes
    -----
    The rotation is the smallest one (about ``en_old x en``), as the unit quaternion
    :math:`q = (1 + c, v)/|(1 + c, v)|` with :math:`c = e_{old} \cdot e_n`,
    :math:`v = e_{old} \times e_n`, applied as :math:`h' = h + w t + u \times t`,
    :math:`t = 2 u \times h` (:math:`q = (w, u)`). Every step is well conditioned: for a
    tiny turn :math:`q` is close to (1, 0) and ``h' - h`` carries relative round-off only; for
    a turn near 180 degrees the normalisation divides by :math:`|q| = \sqrt{2(1 + c)}`, not by
    :math:`1 + c` (Rodrigues' form), so the result is a rotation to round-off, ``|h'| = |h|``,
    however close the turn; where the normals are exactly opposite (``|q| = 0``, the axis
    undetermined) the half-turn is about an axis normal to ``en_old``.
    """
    m = vec.shape[1]
    if m == 0:
        return
    b = min(BLOCK, m)
    t = vec.dtype
    bufs = (np.empty(b, t), np.empty(b, t), np.empty(b, t),
            np.empty((3, b), t), np.empty((3, b), t), np.empty((3, b), t))
    for cols, n in blocks(m, b):
        _rotate(vec[:, cols], en_old[:, cols], en[:, cols], project,
                *(x[..., :n] for x in bufs))


def _rotate(vec: np.ndarray, en_old: np.ndarray, en: np.ndarray, project: bool, w: np.ndarray,
            norm: np.ndarray, scratch: np.ndarray, u: np.ndarray, tt: np.ndarray,
            uxt: np.ndarray) -> None:
    """One block of :func:`carry_with_frame`, into the given temporaries."""
    dot(en_old, en, out=w, scratch=scratch)
    w += 1.0
    _cross(en_old, en, out=u, scratch=scratch)
    dot(u, u, out=norm, scratch=scratch)
    np.multiply(w, w, out=scratch)
    norm += scratch  # |q|^2 = (1 + c)^2 + |v|^2 = 2 (1 + c)
    flip = np.flatnonzero(norm < np.finfo(vec.dtype).tiny)
    if flip.size:  # opposite normals: a half-turn about an axis normal to en_old
        a = en_old[:, flip]
        axis = np.zeros_like(a)
        axis[np.argmin(np.abs(a), axis=0), np.arange(flip.size)] = 1.0
        perp = np.cross(a, axis, axis=0)
        u[:, flip] = perp
        w[flip] = 0.0
        norm[flip] = (perp * perp).sum(axis=0)
    np.sqrt(norm, out=norm)
    np.divide(w, norm, out=w)
    np.divide(u, norm, out=u)
    _cross(u, vec, out=tt, scratch=scratch)
    tt *= 2.0  # t = 2 u x h
    _cross(u, tt, out=uxt, scratch=scratch)
    vec += uxt
    np.multiply(tt, w, out=tt)
    vec += tt  # h' = h + w t + u x t
    if project:
        dot(vec, en, out=w, scratch=scratch)
        np.multiply(en, w, out=tt)
        vec -= tt


def _cross(a: np.ndarray, b: np.ndarray, *, out: np.ndarray, scratch: np.ndarray) -> None:
    """Column-wise ``out = a x b`` of (3, m) arrays (``np.cross`` with ``axis=0`` copies its
    operands and is about 5x slower)."""
    for k, (i, j) in enumerate(((1, 2), (2, 0), (0, 1))):
        np.multiply(a[i], b[j], out=out[k])
        np.multiply(a[j], b[i], out=scratch)
        np.subtract(out[k], scratch, out=out[k])
