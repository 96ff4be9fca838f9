"""The epsd3 kernel against LIGGGHTS 3.8.0 on the sphere-on-plane reference runs.

A primitive ``zplane`` wall has no contact dump, but the per-atom arrays give
the rolling torque exactly: the wall force is ``F_w = f - m g``, its tangential
part ``F_t`` acts at the lever arm ``cr = R - delta/2``, and
``tq = -cr (e_n x F_t) - M``, so ``M = -cr (e_n x F_t) - tq``. The kernel,
chained from the run setup (history not updated, spec 1 and 7), must give the
same ``M`` at every consecutive step; most steps of these runs are at full
mobilisation (the cap and the wall geometry are exercised here, the pair
references never reach the cap).

Tolerance 1e-10 of max |M|: recovering M subtracts the tangential torque
(~10-60x larger than M here), costing ~60 ulp ~ 1e-14 relative.
Step 0 holds the initial state and the setup forces: no half-kick to undo.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from epsd3.laws.normal import hertz, hooke
from epsd3.laws.rolling import epsd3, wall_inputs
from refdata import case, table

WALL_CASES = ["roll_plane_base", "roll_plane_eta0", "roll_plane_hooke", "roll_plane_slip",
              "rest_kick_small"]
RTOL = 1e-10


def _pair_value(c: dict, name: str) -> float:
    return c["property_global"][name]["matrix"][0][0]


@pytest.mark.parametrize("name", WALL_CASES)
def test_wall_rolling_torque_sequence(name: str) -> None:
    c, traj = case(name), table(name, "traj.csv")
    steps = traj["step"].astype(int)
    n_max = int(np.flatnonzero(np.diff(steps) != 1)[0])  # steps 0..n_max are consecutive
    sl = slice(0, n_max + 1)
    dtf = 0.5 * c["dt"]
    R, m = traj["radius"][sl], traj["mass"][sl]
    z = traj["z"][sl]
    g = np.array(c["gravity"])[:, None]
    f, tq = traj.vec("f")[:, sl], traj.vec("tq")[:, sl]
    v_h = traj.vec("v")[:, sl] - dtf / m * f
    om_h = traj.vec("omega")[:, sl] - (dtf / 0.4) / (R * R * m) * tq
    v_h[:, 0], om_h[:, 0] = traj.vec("v")[:, 0], traj.vec("omega")[:, 0]  # setup: initial state

    # geometry of the primitive plane at z = 0 (spec 2.2)
    delta0 = R - z
    r = R - delta0
    en = np.array([[0.0], [0.0], [1.0]]) * (z / r)
    overlap = R - r
    vn = np.einsum("ij,ij->j", v_h, en)

    Y = c["property_global"]["youngsModulus"]["values"][0]
    nu = c["property_global"]["poissonsRatio"]["values"][0]
    log_e = math.log(_pair_value(c, "coefficientRestitution"))
    y_eff = 1.0 / ((1 - nu * nu) / Y + (1 - nu * nu) / Y)
    if c["model"]["normal"] == "hooke":
        v_char = c["property_global"]["characteristicVelocity"]["value"]
        normal = hooke(overlap, vn, R, m, y_eff, log_e, characteristic_velocity=v_char)
    else:
        g_eff = 1.0 / (2 * (2 - nu) * (1 + nu) / Y + 2 * (2 - nu) * (1 + nu) / Y)
        beta = log_e / math.sqrt(log_e * log_e + math.pi * math.pi)
        normal = hertz(overlap, vn, R, m, y_eff, g_eff, beta)

    # what LIGGGHTS applied: wall force, its normal and tangential parts, M
    f_wall = f - m * g
    fn_lig = np.einsum("ij,ij->j", f_wall, en)
    ft = f_wall - fn_lig * en
    m_lig = -(R - 0.5 * delta0) * np.cross(en, ft, axis=0) - tq
    assert np.abs(normal.fn - fn_lig).max() <= 1e-12 * np.abs(fn_lig).max()

    inp = wall_inputs(om_h, R, m, delta0)
    params = {
        "rmu": _pair_value(c, "coefficientRollingFriction"),
        "eta_r": _pair_value(c, "coefficientRollingViscousDamping"),
        "k_fac": c["property_global"]["rollingStiffness"]["value"],
        "dt": c["dt"],
    }
    hist = np.zeros((3, 1))
    torque = np.empty((3, n_max + 1))
    n_capped = 0
    for n in range(n_max + 1):
        k = slice(n, n + 1)
        res = epsd3(inp.w[:, k], en[:, k], hist, normal.kn[k], normal.fn[k], inp.r_eff[k],
                    inp.i_r[k], update_history=n > 0, **params)  # step 0 is the setup
        hist, torque[:, k] = res.m_hist, res.torque
        n_capped += int(res.capped[0])
    errs = np.abs(torque - m_lig).max(axis=0) / np.abs(m_lig).max()
    err = errs.max()
    print(f"{name}: {n_max + 1} steps, {n_capped} capped, max |M error| / max |M| = {err:.1e}")
    assert err <= RTOL
