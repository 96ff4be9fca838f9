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


def history_scalar(
    shear: Vec,
    vtr: Vec,
    en: Vec,
    kt: float,
    gammat: float,
    fn: float,
    mu: float,
    dt: float,
    update_history: bool = True,
) -> tuple[Vec, Vec, bool]:
    """Spec section 4, steps 1 to 4 (``tangential_model_history.h``), for one contact.

    Returns (tangential force Ft on i, new stored shear, sliding). The two epsd3
    deviations (only with mu < 0, where LIGGGHTS produces NaN or inf) are marked.
    """
    enx, eny, enz = en
    s0, s1, s2 = shear
    # 1. increment and projection (only when the history is updated)
    if update_history:
        s0 += vtr[0] * dt
        s1 += vtr[1] * dt
        s2 += vtr[2] * dt
        rsht = s0 * enx + s1 * eny + s2 * enz
        s0 -= rsht * enx
        s1 -= rsht * eny
        s2 -= rsht * enz
    shrmag = math.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
    # 2. elastic trial force and the two magnitudes
    ft0, ft1, ft2 = -(kt * s0), -(kt * s1), -(kt * s2)
    ft_shear = kt * shrmag
    ft_friction = mu * abs(fn)
    hist = (s0, s1, s2)
    # 3. sliding
    if ft_shear > ft_friction:
        if shrmag != 0.0 and ft_shear != 0.0:  # epsd3: Ft_shear = 0 treated as |s| = 0
            ratio = ft_friction / ft_shear
            if math.isinf(ratio):  # epsd3 (only mu < 0); LIGGGHTS: inf or NaN
                ft0 = ft0 / ft_shear * ft_friction
                ft1 = ft1 / ft_shear * ft_friction
                ft2 = ft2 / ft_shear * ft_friction
            else:
                ft0 *= ratio
                ft1 *= ratio
                ft2 *= ratio
            if update_history:
                hist = (-ft0 / kt, -ft1 / kt, -ft2 / kt)
        else:
            ft0 = ft1 = ft2 = 0.0
        return (ft0, ft1, ft2), hist, True
    # 4. sticking: dashpot
    ft0 -= gammat * vtr[0]
    ft1 -= gammat * vtr[1]
    ft2 -= gammat * vtr[2]
    return (ft0, ft1, ft2), hist, False
