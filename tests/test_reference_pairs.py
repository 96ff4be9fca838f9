"""The epsd3 kernel against LIGGGHTS 3.8.0 on the two-sphere reference runs.

LIGGGHTS evaluates a contact at x(n+1), v(n+1/2), omega(n+1/2) (spec section 7).
``traj.csv`` holds end-of-step values and the force and torque of that step's
final half-kick, so the half-step velocities are recovered by undoing that
half-kick: ``v_h = v - (dt/2) f/m``, ``omega_h = omega - (dt/2)/(0.4 R^2 m) tq``.
Fed these states, the kernel must reproduce the stored spring torque
``r_torque*_old`` of ``contacts.csv`` at every consecutive output step.

Tolerance 1e-10 of the column maximum: undoing the half-kick in float64 loses
about one ulp of omega (~4e-15 rad/s here), which moves each increment
``k_r dt w_t`` by ~1e-22 N m against histories of ~1e-4 N m. Chained over 200
steps this stays below 1e-15 relative; 1e-10 (the issue's bound) is kept as the
contract, and the measured agreement is printed by ``-rA``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from epsd3.laws.normal import hertz
from epsd3.laws.rolling import epsd3, pair_inputs
from refdata import case, table

PAIR_CASES = ["pair_roll_off", "pair_torsion_on", "pair_mixed_on"]
RTOL = 1e-10


def _contact_states(name: str) -> dict[str, np.ndarray]:
    """Per output step: the states at which LIGGGHTS evaluated the contact."""
    c = case(name)
    traj, contacts = table(name, "traj.csv"), table(name, "contacts.csv")
    assert np.array_equal(traj["step"], contacts["step"])
    assert np.all(contacts["id_i"] == 1) and np.all(contacts["id_j"] == 2)
    dtf = 0.5 * c["dt"]
    state = {"step": traj["step"].astype(int)}
    for k in ("1", "2"):
        m, r = traj[f"mass_{k}"], traj[f"radius_{k}"]
        state[f"x{k}"] = traj.vec("", f"_{k}")
        state[f"v{k}"] = traj.vec("v", f"_{k}") - dtf / m * traj.vec("f", f"_{k}")
        state[f"om{k}"] = traj.vec("omega", f"_{k}") - (dtf / 0.4) / (r * r * m) * traj.vec(
            "tq", f"_{k}"
        )
        state[f"om_end{k}"] = traj.vec("omega", f"_{k}")
        state[f"m{k}"], state[f"r{k}"] = m, r
    state["hist"] = contacts.vec("r_torque", "_old")
    return state


def _normal(name: str, s: dict[str, np.ndarray], v1: np.ndarray, v2: np.ndarray):
    """Hertz normal force and stiffness of the pair, and the unit normal."""
    d = case(name)["derived"]
    delta = s["x1"] - s["x2"]
    r = np.sqrt(np.einsum("ij,ij->j", delta, delta))
    en = delta / r
    overlap = (s["r1"] + s["r2"]) - r
    vn = np.einsum("ij,ij->j", v1 - v2, en)
    log_e = math.log(d["e_pair"])
    beta = log_e / math.sqrt(log_e * log_e + math.pi * math.pi)
    meff = s["m1"] * s["m2"] / (s["m1"] + s["m2"])
    reff = s["r1"] * s["r2"] / (s["r1"] + s["r2"])
    normal = hertz(overlap, vn, reff, meff, d["Yeff_pair"], d["Geff_pair"], beta)
    return en, normal


def _params(name: str) -> dict:
    c = case(name)
    d = c["derived"]
    return {
        "rmu": d["rmu_pair"],
        "eta_r": d["eta_r_pair"],
        "k_fac": c["property_global"]["rollingStiffness"]["value"],
        "dt": c["dt"],
        "torsion_torque": c["model"]["torsionTorque"],
    }


def _consecutive(steps: np.ndarray) -> np.ndarray:
    """Indices n (n >= 1) whose previous output row is the previous step."""
    return np.flatnonzero(np.diff(steps) == 1) + 1


@pytest.mark.parametrize("name", PAIR_CASES)
def test_history_sequence_step_by_step(name: str) -> None:
    """Each stored history from the previous one, for every consecutive step."""
    s = _contact_states(name)
    n = _consecutive(s["step"])
    assert n.size >= 150  # every step below 200 is dumped
    en, normal = _normal(name, s, s["v1"], s["v2"])
    inp = pair_inputs(s["om1"], s["om2"], s["r1"], s["r2"], s["m1"], s["m2"])
    res = epsd3(
        inp.w[:, n], en[:, n], s["hist"][:, n - 1], normal.kn[n], normal.fn[n],
        inp.r_eff[n], inp.i_r[n], **_params(name),
    )
    expected = s["hist"][:, n]
    scale = np.abs(s["hist"]).max()
    err = np.abs(res.m_hist - expected).max() / scale
    print(f"{name}: max |history error| / max |history| = {err:.2e} over {n.size} steps")
    assert err <= RTOL


@pytest.mark.parametrize("name", PAIR_CASES)
def test_history_chained_from_zero(name: str) -> None:
    """The kernel's own history, carried from step 0, follows LIGGGHTS'."""
    s = _contact_states(name)
    n_max = int(np.flatnonzero(np.diff(s["step"]) != 1)[0])  # last step dumped every step
    en, normal = _normal(name, s, s["v1"], s["v2"])
    inp = pair_inputs(s["om1"], s["om2"], s["r1"], s["r2"], s["m1"], s["m2"])
    hist = np.zeros((3, 1))
    assert np.all(s["hist"][:, 0] == 0.0)  # the setup does not store history
    scale = np.abs(s["hist"]).max()
    capped = 0
    for n in range(1, n_max + 1):
        sl = slice(n, n + 1)
        res = epsd3(inp.w[:, sl], en[:, sl], hist, normal.kn[sl], normal.fn[sl],
                    inp.r_eff[sl], inp.i_r[sl], **_params(name))
        hist = res.m_hist
        capped += int(res.capped[0])
        assert np.abs(hist[:, 0] - s["hist"][:, n]).max() <= RTOL * scale, f"step {n}"
    print(f"{name}: chained {n_max} steps, {capped} at full mobilisation")


def test_compute_pair_gran_local_torque_without_history_update() -> None:
    """``compute pair/gran/local`` re-evaluates with ``update_history`` off.

    In ``pair_torsion_on`` the spin is about the line of centres, so the
    tangential force vanishes and the dumped torque on atom 1 is ``-M`` of the
    rolling model alone: end-of-step state, the stored history of that step,
    and the spring increment included although nothing is stored.
    """
    name = "pair_torsion_on"
    s = _contact_states(name)
    contacts = table(name, "contacts.csv")
    v1, v2 = contacts.vec("v", "_i"), contacts.vec("v", "_j")
    en, normal = _normal(name, s, v1, v2)
    inp = pair_inputs(s["om_end1"], s["om_end2"], s["r1"], s["r2"], s["m1"], s["m2"])
    res = epsd3(inp.w, en, s["hist"], normal.kn, normal.fn, inp.r_eff, inp.i_r,
                update_history=False, **_params(name))
    assert np.array_equal(res.m_hist, s["hist"])
    dumped = contacts.vec("tq")
    err = np.abs(-res.torque - dumped).max() / np.abs(dumped).max()
    print(f"{name}: re-evaluated torque error / max = {err:.2e}")
    assert err <= RTOL
