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

from epsd3.laws.common import dot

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
    t = vec.dtype
    w, scratch = np.empty(m, t), np.empty(m, t)
    dot(en_old, en, out=w, scratch=scratch)
    w += 1.0
    u = np.cross(en_old, en, axis=0)
    norm2 = w * w
    norm2 += u[0] * u[0] + u[1] * u[1] + u[2] * u[2]
    flip = np.flatnonzero(norm2 < np.finfo(t).tiny)
    if flip.size:  # opposite normals: a half-turn about an axis normal to en_old
        a = en_old[:, flip]
        axis = np.zeros_like(a)
        axis[np.argmin(np.abs(a), axis=0), np.arange(flip.size)] = 1.0
        perp = np.cross(a, axis, axis=0)
        u[:, flip] = perp
        w[flip] = 0.0
        norm2[flip] = (perp * perp).sum(axis=0)
    np.sqrt(norm2, out=norm2)
    np.divide(w, norm2, out=w)
    np.divide(u, norm2, out=u)
    tt = np.cross(u, vec, axis=0)
    tt *= 2.0
    vec += w * tt
    vec += np.cross(u, tt, axis=0)
    if project:
        dot(vec, en, out=w, scratch=scratch)
        vec -= en * w
