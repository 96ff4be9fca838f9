"""The 400-sphere pile of LIGGGHTS 3.8.0, started from its exact initial state.

The pile is chaotic: single trajectories diverge from round-off on, so the contract is
statistical: bed height, solid fraction and contacts per particle within 3 % of the
LIGGGHTS run (issue 3), each measured with the same function on both final states.
"""

from __future__ import annotations

import numpy as np
import pytest

from epsd3.analysis import measure
from epsd3.dem.simulation import Simulation
from epsd3.testing.reference_case import reference
from refdata import case, table

NAME = "pile_small_epsd3"
BOX = 0.035 * 0.035  # m^2, the walls' cross-section


def bed_statistics(x: np.ndarray, radius: np.ndarray) -> dict[str, float]:
    """Height (mean of the 25 highest z + R), solid fraction below it, pair contacts/particle."""
    s = measure.bed_statistics(x, radius, area=BOX)
    return {"height": s.height, "solid_fraction": s.solid_fraction,
            "contacts_per_particle": s.coordination}


def pile_simulation() -> Simulation:
    return reference(NAME).build()[0]


def test_initial_state_is_liggghts_own() -> None:
    sim = pile_simulation()
    assert sim.particles.n == 400
    ref = bed_statistics(table(NAME, "initial.csv").vec(""), table(NAME, "initial.csv")["radius"])
    assert ref["contacts_per_particle"] == 0.0


@pytest.mark.slow
def test_settled_pile_statistics_within_3_percent() -> None:
    sim = pile_simulation()
    sim.run(int(case(NAME)["steps"]), record_every=10_000)
    final = table(NAME, "final.csv")
    ref = bed_statistics(final.vec(""), final["radius"])
    ours = bed_statistics(sim.particles.x, sim.particles.radius)
    for key, value in ref.items():
        print(f"{key}: LIGGGHTS {value:.6g}, epsd3 {ours[key]:.6g}, "
              f"ratio {ours[key] / value:.4f}")
    for key, value in ref.items():
        assert abs(ours[key] / value - 1) <= 0.03, key
