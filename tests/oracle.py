"""Scalar, line-by-line transliterations of the LIGGGHTS contact laws.

These are the test oracles: plain Python floats, one contact at a time, in the
exact order of operations of the spec (``liggghts_contact_spec.md``) and of
LIGGGHTS-PUBLIC ``src/rolling_model_epsd3.h`` (``calcRollTorque``). They are
deliberately written without NumPy so that they share no code with the
vectorised kernels they check.
"""

from __future__ import annotations

import math

Vec = tuple[float, float, float]


def epsd3_scalar(
    w: Vec,
    en: Vec,
    m_hist: Vec,
    kn: float,
    fn: float,
    r_eff: float,
    i_r: float,
    rmu: float,
    eta_r: float,
    k_fac: float,
    dt: float,
    torsion_torque: bool = False,
    update_history: bool = True,
) -> tuple[Vec, Vec, bool]:
    """Spec section 5.3, steps 1 to 6, for one contact.

    Returns (torque M, new stored history, capped).
    """
    wr1, wr2, wr3 = w
    enx, eny, enz = en
    # 1. torsion removal
    if torsion_torque:
        wt = (wr1, wr2, wr3)
    else:
        wr_dot = wr1 * enx + wr2 * eny + wr3 * enz
        wt = (wr1 - enx * wr_dot, wr2 - eny * wr_dot, wr3 - enz * wr_dot)
    # 2. stiffness
    kr = k_fac * kn * rmu * rmu * r_eff * r_eff
    # 3. trial torque
    f = dt * kr
    torque = [m_hist[0] + wt[0] * f, m_hist[1] + wt[1] * f, m_hist[2] + wt[2] * f]
    # 4. cap
    mag = math.sqrt(torque[0] * torque[0] + torque[1] * torque[1] + torque[2] * torque[2])
    m_max = abs(fn) * r_eff * rmu
    hist = tuple(m_hist)
    # 5. full mobilisation
    if mag > m_max:
        factor = m_max / mag if mag != 0.0 else 0.0  # LIGGGHTS: 0 * (-inf) = NaN here
        torque = [t * factor for t in torque]
        if update_history:
            hist = tuple(torque)
        return (torque[0], torque[1], torque[2]), hist, True
    # 6. below the cap: store, then add the dashpot
    if update_history:
        hist = tuple(torque)
    r_coef = eta_r * 2 * math.sqrt(i_r * kr)
    torque = [torque[k] + r_coef * wt[k] for k in range(3)]
    return (torque[0], torque[1], torque[2]), hist, False
