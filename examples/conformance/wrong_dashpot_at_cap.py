"""Deliberately wrong: the dashpot is kept at full mobilisation.

Ai et al.'s model with f = 1 instead of LIGGGHTS' epsd3 (which switches the dashpot off when
``|M| > |Fn| R* rmu``): a plausible slip when writing the model from the paper. The
conformance suite names it in ``test_dashpot_switched_off_at_the_cap``.
"""

from __future__ import annotations

from calc_roll_torque import Vec, add_dashpot, magnitude, spring, tangential


def calc_roll_torque(w: Vec, en: Vec, m_hist: Vec, kn: float, fn: float, r_eff: float,
                     i_r: float, rmu: float, eta_r: float, k_fac: float, dt: float,
                     torsion_torque: bool = False, update_history: bool = True
                     ) -> tuple[list[float], Vec, bool]:
    """As :func:`calc_roll_torque.calc_roll_torque`, with ``C_r w_t`` added in both branches."""
    wr_tot = tuple(w) if torsion_torque else tangential(w, en)
    kr = k_fac * kn * rmu * rmu * r_eff * r_eff
    r_torque = spring(m_hist, wr_tot, kr, dt)
    r_torque_mag = magnitude(r_torque)
    r_torque_max = abs(fn) * r_eff * rmu
    capped = r_torque_mag > r_torque_max
    if capped:
        r_torque = [t * (r_torque_max / r_torque_mag) for t in r_torque]
    stored = tuple(r_torque) if update_history else tuple(m_hist)
    return add_dashpot(r_torque, wr_tot, eta_r, i_r, kr), stored, capped  # BUG: also capped
