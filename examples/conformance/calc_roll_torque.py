"""A plain-Python ``rolling_friction epsd3`` for one contact: LIGGGHTS' ``calcRollTorque``.

A transliteration of ``RollingModel<ROLLING_EPSD3>::calcRollTorque`` of LIGGGHTS-PUBLIC
3.8.0 (``src/rolling_model_epsd3.h``), written for this example from the algorithm as
``docs/model.md`` states it: no NumPy, no epsd3, one contact per call, in LIGGGHTS' order of
operations. It stands for "your implementation" in ``README.md``; the conformance suite
calls it through ``epsd3.conformance.adapter:PerContact``, which passes the arguments by
name. The step functions are reused by the three deliberately wrong variants beside it.
"""

from __future__ import annotations

import math

Vec = tuple[float, float, float]


def tangential(w: Vec, en: Vec) -> Vec:
    """``w - (w . en) en``: the relative rotation without its twist about the normal."""
    wr_dot_delta = w[0] * en[0] + w[1] * en[1] + w[2] * en[2]
    return (w[0] - en[0] * wr_dot_delta, w[1] - en[1] * wr_dot_delta,
            w[2] - en[2] * wr_dot_delta)


def spring(m_hist: Vec, wr_tot: Vec, kr: float, dt: float) -> list[float]:
    """The trial spring torque ``M_hist + (dt k_r) w_t`` in N m."""
    f = dt * kr
    return [m_hist[0] + wr_tot[0] * f, m_hist[1] + wr_tot[1] * f, m_hist[2] + wr_tot[2] * f]


def magnitude(v: list[float]) -> float:
    """The Euclidean norm, as LIGGGHTS' ``vectorMag3D``."""
    return math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])


def add_dashpot(r_torque: list[float], wr_tot: Vec, eta_r: float, i_r: float,
                kr: float) -> list[float]:
    """``M + C_r w_t`` with ``C_r = eta_r 2 sqrt(I_r k_r)``."""
    r_coef = eta_r * 2 * math.sqrt(i_r * kr)
    return [r_torque[k] + r_coef * wr_tot[k] for k in range(3)]


def calc_roll_torque(w: Vec, en: Vec, m_hist: Vec, kn: float, fn: float, r_eff: float,
                     i_r: float, rmu: float, eta_r: float, k_fac: float, dt: float,
                     torsion_torque: bool = False, update_history: bool = True
                     ) -> tuple[list[float], Vec, bool]:
    """Rolling torque ``M`` (N m; ``-M`` on i, ``+M`` on j), stored history and capped flag.

    ``w`` is ``omega_i - omega_j`` (rad/s), ``en`` the unit normal from j to i, ``m_hist``
    the stored spring torque (N m), ``kn`` (N/m) and ``fn`` (N) the normal model's stiffness
    and signed force, ``r_eff`` = R* (m), ``i_r`` the rolling inertia (kg m^2), ``dt`` (s).
    """
    wr_tot = tuple(w) if torsion_torque else tangential(w, en)
    kr = k_fac * kn * rmu * rmu * r_eff * r_eff
    r_torque = spring(m_hist, wr_tot, kr, dt)
    r_torque_mag = magnitude(r_torque)
    r_torque_max = abs(fn) * r_eff * rmu
    if r_torque_mag > r_torque_max:  # full mobilisation: scaled to the cap, no dashpot
        factor = r_torque_max / r_torque_mag
        r_torque = [t * factor for t in r_torque]
        return r_torque, (tuple(r_torque) if update_history else tuple(m_hist)), True
    stored = tuple(r_torque) if update_history else tuple(m_hist)  # before the dashpot
    return add_dashpot(r_torque, wr_tot, eta_r, i_r, kr), stored, False
