"""The stepper against whole LIGGGHTS 3.8.0 runs, from the Python API.

Each reference run is rebuilt from its ``case.json`` and input script (properties via
the registry) by :meth:`epsd3.testing.reference_case.ReferenceCase.build` and stepped; every
dumped step must agree with ``traj.csv`` to 1e-9 of each column's maximum (issue 3's
contract). The motion is deterministic and LIGGGHTS' order of operations is followed, so the
measured agreement is near round-off; the first 3000 steps run here, the whole runs in
``tests/test_testing.py`` (``-m slow``, with :mod:`epsd3.testing`'s helpers, to the bit where
the case is bit-identical).
"""

from __future__ import annotations

import numpy as np
import pytest

from epsd3.dem.simulation import Simulation
from epsd3.testing.reference_case import reference
from refdata import table

RTOL = 1e-9
WALL_CASES = ["roll_plane_base", "roll_plane_eta0", "roll_plane_hooke", "roll_plane_slip",
              "rest_kick_small"]
PAIR_CASES = ["pair_roll_off", "pair_torsion_on", "pair_mixed_on"]


def _simulation(name: str) -> Simulation:
    return reference(name).build()[0]


def _compare(name: str, steps: int) -> float:
    traj = table(name, "traj.csv")
    sim = _simulation(name)
    rec = sim.run(steps)
    rows = np.flatnonzero(traj["step"] <= steps)
    ours = {int(s): k for k, s in enumerate(rec.step)}
    worst = 0.0
    n = sim.particles.n
    for stem, field in (("", "x"), ("v", "v"), ("omega", "omega"), ("f", "force"),
                        ("tq", "torque")):
        for a in range(n):
            suffix = f"_{a + 1}" if n > 1 else ""
            ref = traj.vec(stem, suffix)[:, rows]
            got = getattr(rec, field)[[ours[int(s)] for s in traj["step"][rows]], :, a].T
            scale = np.abs(traj.vec(stem, suffix)).max(axis=1, keepdims=True)
            scale[scale == 0] = 1.0
            worst = max(worst, float((np.abs(got - ref) / scale).max()))
    return worst


@pytest.mark.parametrize("name", WALL_CASES + PAIR_CASES)
def test_first_3000_steps_match_liggghts(name: str) -> None:
    err = _compare(name, 3000)
    print(f"{name}: max deviation / column max over 3000 steps = {err:.1e}")
    assert err <= RTOL


@pytest.mark.parametrize("name", PAIR_CASES)
def test_pair_contacts_match_compute_pair_gran_local(name: str) -> None:
    """``contacts.csv`` is ``compute pair/gran/local`` at every dumped step."""
    contacts = table(name, "contacts.csv")
    sim = _simulation(name)
    sim.setup()
    worst = 0.0
    columns = {"x_i": contacts.vec("", "_i"), "x_j": contacts.vec("", "_j"),
               "v_i": contacts.vec("v", "_i"), "v_j": contacts.vec("v", "_j"),
               "force": contacts.vec("f"), "torque": contacts.vec("tq"),
               "history": np.concatenate([contacts.vec("shear"), contacts.vec("r_torque", "_old")]),
               "contact_area": contacts["contactArea"][None], "delta": contacts["delta"][None]}
    steps = contacts["step"].astype(int)
    for row, step in enumerate(steps[steps <= 400]):
        while sim.step_count < step:
            sim.step()
        got = sim.pair_contacts()
        assert got["id_i"].tolist() == [1] and got["id_j"].tolist() == [2]
        for key, ref in columns.items():
            value = np.asarray(got[key]).reshape(ref.shape[0], -1)[:, 0]
            scale = np.abs(ref).max(axis=1)
            scale[scale == 0] = 1.0
            worst = max(worst, float((np.abs(value - ref[:, row]) / scale).max()))
    print(f"{name}: contact dump deviation / column max over 400 steps = {worst:.1e}")
    assert worst <= RTOL
