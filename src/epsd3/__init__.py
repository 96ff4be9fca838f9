"""epsd3: a reference implementation of the LIGGGHTS ``rolling_friction epsd3`` model.

The elastic-plastic spring-dashpot rolling resistance of Ai, Chen, Rotter & Ooi,
Powder Technology 206 (2011) 269-282, exactly as LIGGGHTS-PUBLIC 3.8.0 computes it.

Main entry points
-----------------
epsd3
    The vectorised per-contact rolling-torque kernel.
pair_inputs, wall_inputs
    Relative rotation, rolling radius and inertia of pair and wall contacts.
PropertyRegistry
    ``fix property/global`` tables under their LIGGGHTS names, with LIGGGHTS' checks.
check_script
    What ``epsd3 check`` reports on a LIGGGHTS input script.
Simulation, Particles, ContactModel, PlaneWall, Gravity, AddForce, Enforce2D, NeighborSettings
    The DEM stepper and the pieces of a scene (see ``docs/stepper.md``).
advise, warn_if_unsafe, check_timestep_gran, tradeoff
    Time-step advice and the accuracy-cost trade-off (see ``docs/tradeoff.md``).
"""

from epsd3.analysis.check import CheckReport, check_script
from epsd3.analysis.tradeoff import Tradeoff, tradeoff
from epsd3.dem.fixes import AddForce, Enforce2D, Gravity
from epsd3.dem.model import ContactModel
from epsd3.dem.neighbors import NeighborSettings
from epsd3.dem.particles import Particles
from epsd3.dem.simulation import Simulation, Trajectory
from epsd3.dem.stability import TimestepAdvice, advise, check_timestep_gran, warn_if_unsafe
from epsd3.dem.walls import PlaneWall
from epsd3.errors import (
    Epsd3Error,
    InputError,
    LiggghtsCompatibilityWarning,
    MissingPropertyError,
    ParseError,
    PropertyError,
    TimestepWarning,
)
from epsd3.laws.rolling import RollingInputs, RollingResult, epsd3, pair_inputs, wall_inputs
from epsd3.material.properties import PropertyRegistry

__version__ = "0.1.0"

__all__ = [
    "AddForce",
    "CheckReport",
    "ContactModel",
    "Enforce2D",
    "Epsd3Error",
    "Gravity",
    "InputError",
    "LiggghtsCompatibilityWarning",
    "MissingPropertyError",
    "NeighborSettings",
    "ParseError",
    "Particles",
    "PlaneWall",
    "PropertyError",
    "PropertyRegistry",
    "RollingInputs",
    "RollingResult",
    "Simulation",
    "TimestepAdvice",
    "TimestepWarning",
    "Tradeoff",
    "Trajectory",
    "__version__",
    "advise",
    "check_script",
    "check_timestep_gran",
    "epsd3",
    "pair_inputs",
    "tradeoff",
    "wall_inputs",
    "warn_if_unsafe",
]
