"""A small deterministic bed for stepper tests: spheres falling onto a plane."""

from __future__ import annotations

import numpy as np

from epsd3.dem.fixes import Gravity
from epsd3.dem.model import ContactModel
from epsd3.dem.neighbors import NeighborSettings
from epsd3.dem.particles import Particles
from epsd3.dem.simulation import Simulation
from epsd3.dem.walls import PlaneWall
from epsd3.material.properties import PropertyRegistry

DECK = """
create_box 2 domain
fix m1 all property/global youngsModulus peratomtype 1e7 2e7
fix m2 all property/global poissonsRatio peratomtype 0.3 0.25
fix m3 all property/global coefficientRestitution peratomtypepair 2 0.5 0.6 0.6 0.7
fix m4 all property/global coefficientFriction peratomtypepair 2 0.5 0.4 0.4 0.3
fix m5 all property/global coefficientRollingFriction peratomtypepair 2 0.1 0.2 0.2 0.3
fix m6 all property/global coefficientRollingViscousDamping peratomtypepair 2 0.3 0.5 0.5 0.2
fix m7 all property/global rollingStiffness scalar 2.25
"""


def bed(n_side: int = 3, *, seed: int = 7, model: ContactModel | None = None,
        skin: float = 0.001) -> Simulation:
    """n_side^3 spheres (R 4-5 mm, two types) on a loose lattice above z = 0."""
    rng = np.random.default_rng(seed)
    g = np.arange(n_side) * 0.0101
    x = np.stack(np.meshgrid(g, g, g + 0.0051, indexing="ij")).reshape(3, -1)
    x = x + rng.uniform(-5e-4, 5e-4, x.shape)
    n = x.shape[1]
    v = rng.normal(0.0, 0.05, (3, n))
    v[2] -= 0.5
    p = Particles.spheres(x, rng.uniform(0.004, 0.005, n), density=2500.0,
                          v=v, omega=rng.normal(0.0, 5.0, (3, n)),
                          type=1 + (np.arange(n) % 2))
    reg = PropertyRegistry.from_liggghts(DECK)
    return Simulation(p, reg, model or ContactModel(), dt=2e-5,
                      fixes=[Gravity((0.0, 0.0, -9.81)), PlaneWall("zplane", 0.0)],
                      neighbor=NeighborSettings(skin=skin))
