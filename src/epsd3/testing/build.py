"""Scenes of the reference cases as epsd3 builds them, from their ``case.json`` and deck.

A LIGGGHTS reference run is described by its ``case.json`` (particles, walls, gravity, the
contact model and its switches, the neighbor settings, the time step; the layout of
``epsd3/testing/cases/README.md``), its property tables by the ``fix property/global``
lines of its input script. :func:`case_simulation` builds the :class:`~epsd3.dem.simulation.
Simulation` of such a run: the project's tests and :meth:`epsd3.testing.reference_case.
ReferenceCase.build` share it.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from typing import Any

import numpy as np

from epsd3.dem.fixes import AddForce, Gravity
from epsd3.dem.model import ContactModel
from epsd3.dem.neighbors import NeighborSettings
from epsd3.dem.particles import Particles
from epsd3.dem.simulation import Simulation
from epsd3.dem.walls import PlaneWall
from epsd3.material.properties import PropertyRegistry
from epsd3.testing.columns import Table

__all__ = ["case_model", "case_particles", "case_simulation", "central_attraction"]


def case_model(case: dict[str, Any]) -> ContactModel:
    """The contact model of ``case["model"]`` (pair style and walls share it)."""
    m = case["model"]
    return ContactModel(normal=m["normal"], tangential=m["tangential"],
                        rolling=m["rolling_friction"], torsion_torque=m["torsionTorque"],
                        tangential_damping=m.get("tangential_damping", True),
                        limit_force=m.get("limitForce", False))


def case_particles(case: dict[str, Any], initial: Table | None = None) -> Particles:
    """The particles of a case: its ``particles`` list, or the exact state of ``initial``.

    Parameters
    ----------
    case : dict
        The parsed ``case.json``: ``particles`` is a list of spheres (``x`` in m, ``radius``
        in m, ``density`` in kg/m^3, ``v`` in m/s, ``omega`` in rad/s, ``type``) unless
        ``initial`` is given.
    initial : Table, optional
        A state table (``initial.csv`` of the pile: ``id, type, radius, mass, x..omegaz``),
        used as written, masses included.
    """
    if initial is not None:
        return Particles.spheres(initial.vec(""), initial["radius"], mass=initial["mass"],
                                 v=initial.vec("v"), omega=initial.vec("omega"),
                                 type=initial["type"].astype(int), id=initial["id"].astype(int))
    ps = case["particles"]
    return Particles.spheres(
        np.array([q["x"] for q in ps], dtype=float).T,
        [q["radius"] for q in ps], density=[q["density"] for q in ps],
        v=np.array([q["v"] for q in ps], dtype=float).T,
        omega=np.array([q["omega"] for q in ps], dtype=float).T,
        type=[q.get("type", 1) for q in ps])


def central_attraction(f0: float) -> Callable[[Simulation], np.ndarray]:
    """``fix addforce`` of the pair scripts: ``F0`` (N) along the line from atom 1 to atom 2.

    The scripts' equal-style variables evaluate ``f_1 = F0 (x_2 - x_1) / |x_2 - x_1|`` at the
    current positions every step, ``f_2 = -f_1``; the same operations in the same order here.
    """
    def force(sim: Simulation) -> np.ndarray:
        x = sim.particles.x
        dx, dy, dz = x[0, 1] - x[0, 0], x[1, 1] - x[1, 0], x[2, 1] - x[2, 0]
        rr = math.sqrt(dx * dx + dy * dy + dz * dz)
        f1 = np.array([f0 * dx / rr, f0 * dy / rr, f0 * dz / rr])
        return np.stack([f1, -f1], axis=1)
    return force


def case_simulation(case: dict[str, Any], deck: str | os.PathLike[str],
                    initial: Table | None = None) -> Simulation:
    """The epsd3 scene of a LIGGGHTS reference run.

    Parameters
    ----------
    case : dict
        The parsed ``case.json`` (``gravity`` in m/s^2, ``walls``, ``external_forces``,
        ``neighbor``, ``dt`` in s, ``model``, ``particles``).
    deck : path-like
        The run's input script: its ``fix property/global`` tables make the registry.
    initial : Table, optional
        The exact initial state (:func:`case_particles`).

    Returns
    -------
    Simulation
        Fixes in the scripts' order: gravity (defined before the walls), the primitive walls,
        the central attraction of the pair scripts.
    """
    reg = PropertyRegistry.from_liggghts(deck)
    fixes: list = []
    g = case["gravity"]
    if any(g):
        fixes.append(Gravity.liggghts(math.sqrt(sum(a * a for a in g)), g))
    fixes += [PlaneWall(w["plane"], w["offset"], w["material_type"]) for w in case["walls"]]
    if case.get("external_forces"):
        fixes.append(AddForce(central_attraction(case["external_forces"]["F0_N"])))
    neighbor = NeighborSettings(skin=case["neighbor"]["skin"], delay=case["neighbor"]["delay"])
    return Simulation(case_particles(case, initial), reg, case_model(case), dt=case["dt"],
                      neighbor=neighbor, fixes=fixes)
