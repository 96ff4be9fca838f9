"""Deliberately wrong: the twist about the normal is not removed.

The whole relative rotation ``w`` loads the rolling spring and dashpot even with
``torsionTorque off`` (LIGGGHTS' default), as if ``w_t = w - (w . en) en`` had been
forgotten. The conformance suite names it in
``test_torsion_removed_without_torsion_torque``.
"""

from __future__ import annotations

from calc_roll_torque import Vec
from calc_roll_torque import calc_roll_torque as correct


def calc_roll_torque(w: Vec, en: Vec, m_hist: Vec, kn: float, fn: float, r_eff: float,
                     i_r: float, rmu: float, eta_r: float, k_fac: float, dt: float,
                     torsion_torque: bool = False, update_history: bool = True
                     ) -> tuple[list[float], Vec, bool]:
    """As :func:`calc_roll_torque.calc_roll_torque` with torsion always kept."""
    return correct(w, en, m_hist, kn, fn, r_eff, i_r, rmu, eta_r, k_fac, dt,
                   torsion_torque=True, update_history=update_history)  # BUG: ignores the flag
