"""epsd3: a reference implementation of the LIGGGHTS ``rolling_friction epsd3`` model.

The elastic-plastic spring-dashpot rolling resistance of Ai, Chen, Rotter & Ooi,
Powder Technology 206 (2011) 269-282, exactly as LIGGGHTS-PUBLIC 3.8.0 computes it.

Main entry points
-----------------
epsd3, epsd2, cdt
    The vectorised per-contact rolling-torque kernels of the LIGGGHTS rolling models.
pair_inputs, wall_inputs
    Relative rotation, rolling radius and inertia of pair and wall contacts.
PropertyRegistry
    ``fix property/global`` tables under their LIGGGHTS names, with LIGGGHTS' checks.
check_script
    What ``epsd3 check`` reports on a LIGGGHTS input script.
Simulation, Particles, ContactModel, PlaneWall, CylinderWall, Gravity, AddForce, Enforce2D,
NeighborSettings
    The DEM stepper and the pieces of a scene (see ``docs/stepper.md``).
Ensemble
    Replicas of a scene stepped as one simulation, each bit-identical alone
    (see ``docs/ensemble.md``).
TriangleMesh, MeshWall
    A LIGGGHTS ``fix mesh/surface`` mesh (geometry and topology) and ``fix wall/gran ... mesh``
    (see ``docs/mesh.md``).
advise, warn_if_unsafe, check_timestep_gran, tradeoff
    Time-step advice and the accuracy-cost trade-off (see ``docs/tradeoff.md``).
sweep, SweepTable, calibrate, Calibration
    Parameter sweeps on any executor and calibration against measured targets (see
    ``docs/sweep.md``).

The names are loaded on first use (PEP 562): ``import epsd3`` or ``import epsd3.laws.rolling``
loads no script machinery, and each layer of ``docs/architecture.md`` only what it imports.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

#: Public name -> the module that defines it.
_HOME = {
    "AddForce": "epsd3.dem.fixes",
    "Calibration": "epsd3.analysis.calibrate",
    "CdtResult": "epsd3.laws.rolling_cdt",
    "CheckReport": "epsd3.analysis.check.report",
    "ContactModel": "epsd3.dem.model",
    "CylinderWall": "epsd3.dem.walls",
    "Ensemble": "epsd3.dem.ensemble",
    "Enforce2D": "epsd3.dem.fixes",
    "Epsd3Error": "epsd3.errors",
    "Gravity": "epsd3.dem.fixes",
    "InputError": "epsd3.errors",
    "LiggghtsCompatibilityWarning": "epsd3.errors",
    "MeshWall": "epsd3.dem.mesh_wall",
    "MissingPropertyError": "epsd3.errors",
    "NeighborSettings": "epsd3.dem.neighbors",
    "ParseError": "epsd3.errors",
    "Particles": "epsd3.dem.particles",
    "PlaneWall": "epsd3.dem.walls",
    "PropertyError": "epsd3.errors",
    "PropertyRegistry": "epsd3.material.properties",
    "RollingInputs": "epsd3.laws.rolling",
    "RollingResult": "epsd3.laws.rolling",
    "Simulation": "epsd3.dem.simulation",
    "SweepTable": "epsd3.analysis.sweep",
    "TimestepAdvice": "epsd3.dem.timestep_advice",
    "TimestepWarning": "epsd3.errors",
    "Tradeoff": "epsd3.analysis.tradeoff",
    "Trajectory": "epsd3.dem.simulation",
    "TriangleMesh": "epsd3.dem.mesh",
    "advise": "epsd3.dem.stability",
    "calibrate": "epsd3.analysis.calibrate",
    "cdt": "epsd3.laws.rolling_cdt",
    "check_script": "epsd3.analysis.check",
    "check_timestep_gran": "epsd3.dem.timestep_gran",
    "epsd2": "epsd3.laws.rolling_epsd2",
    "epsd3": "epsd3.laws.rolling",
    "pair_inputs": "epsd3.laws.rolling",
    "sweep": "epsd3.analysis.sweep",
    "tradeoff": "epsd3.analysis.tradeoff",
    "wall_inputs": "epsd3.laws.rolling",
    "warn_if_unsafe": "epsd3.dem.stability",
}

__all__ = [
    "AddForce",
    "Calibration",
    "CdtResult",
    "CheckReport",
    "ContactModel",
    "CylinderWall",
    "Enforce2D",
    "Ensemble",
    "Epsd3Error",
    "Gravity",
    "InputError",
    "LiggghtsCompatibilityWarning",
    "MeshWall",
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
    "SweepTable",
    "TimestepAdvice",
    "TimestepWarning",
    "Tradeoff",
    "Trajectory",
    "TriangleMesh",
    "__version__",
    "advise",
    "calibrate",
    "cdt",
    "check_script",
    "check_timestep_gran",
    "epsd2",
    "epsd3",
    "pair_inputs",
    "sweep",
    "tradeoff",
    "wall_inputs",
    "warn_if_unsafe",
]


def __getattr__(name: str) -> Any:
    """Import the module that defines ``name`` on first use (PEP 562)."""
    home = _HOME.get(name)
    if home is None:
        raise AttributeError(f"module 'epsd3' has no attribute {name!r}")
    value = getattr(importlib.import_module(home), name)
    globals()[name] = value  # later lookups skip this function
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *_HOME])


if TYPE_CHECKING:  # what static checkers and IDEs see
    from epsd3.analysis.calibrate import Calibration, calibrate
    from epsd3.analysis.check import check_script
    from epsd3.analysis.check.report import CheckReport
    from epsd3.analysis.sweep import SweepTable, sweep
    from epsd3.analysis.tradeoff import Tradeoff, tradeoff
    from epsd3.dem.ensemble import Ensemble
    from epsd3.dem.fixes import AddForce, Enforce2D, Gravity
    from epsd3.dem.mesh import TriangleMesh
    from epsd3.dem.mesh_wall import MeshWall
    from epsd3.dem.model import ContactModel
    from epsd3.dem.neighbors import NeighborSettings
    from epsd3.dem.particles import Particles
    from epsd3.dem.simulation import Simulation, Trajectory
    from epsd3.dem.stability import advise, warn_if_unsafe
    from epsd3.dem.timestep_advice import TimestepAdvice
    from epsd3.dem.timestep_gran import check_timestep_gran
    from epsd3.dem.walls import CylinderWall, PlaneWall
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
    from epsd3.laws.rolling_cdt import CdtResult, cdt
    from epsd3.laws.rolling_epsd2 import epsd2
    from epsd3.material.properties import PropertyRegistry
