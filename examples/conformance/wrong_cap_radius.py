"""Deliberately wrong: the cap uses the particle radius R_i instead of the effective radius.

``M_max = |Fn| R_i rmu`` in place of ``|Fn| R* rmu`` with ``R* = R_i R_j/(R_i + R_j)``
(what the model's papers call R, read as the radius of particle i); the spring stiffness
keeps R*. The function takes ``radius_i`` as well, which the ``PerContact`` adapter passes
by name. The conformance suite names it in ``test_cap_at_full_mobilisation`` (and the cap
breaks ``test_symmetry_under_exchange_of_i_and_j``: R_i is not symmetric in i and j).
"""

from __future__ import annotations

from calc_roll_torque import Vec, add_dashpot, magnitude, spring, tangential


def calc_roll_torque(w: Vec, en: Vec, m_hist: Vec, kn: float, fn: float, r_eff: float,
                     radius_i: float, i_r: float, rmu: float, eta_r: float, k_fac: float,
                     dt: float, torsion_torque: bool = False, update_history: bool = True
                     ) -> tuple[list[float], Vec, bool]:
    """As :func:`calc_roll_torque.calc_roll_torque` with the cap ``|Fn| R_i rmu``."""
    wr_tot = tuple(w) if torsion_torque else tangential(w, en)
    kr = k_fac * kn * rmu * rmu * r_eff * r_eff
    r_torque = spring(m_hist, wr_tot, kr, dt)
    r_torque_mag = magnitude(r_torque)
    r_torque_max = abs(fn) * radius_i * rmu  # BUG: R_i, not R*
    if r_torque_mag > r_torque_max:
        r_torque = [t * (r_torque_max / r_torque_mag) for t in r_torque]
        return r_torque, (tuple(r_torque) if update_history else tuple(m_hist)), True
    stored = tuple(r_torque) if update_history else tuple(m_hist)
    return add_dashpot(r_torque, wr_tot, eta_r, i_r, kr), stored, False
