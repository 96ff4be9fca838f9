"""Velocity Verlet exactly as LIGGGHTS ``fix nve/sphere`` (spec 7).

``initial_integrate``: half-kick of v, drift of x with the new v, half-kick of omega;
``final_integrate``: half-kicks of v and omega with the new forces and torques.
``dtf = dt/2``, ``dtfm = dtf/m``, ``dtirotate = (dtf / c_I) / (R^2 m)`` with ``c_I`` = 0.4
(spheres) or 0.5 (discs, ``dimension 2``), in LIGGGHTS' order of operations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from epsd3.dem.particles import INERTIA_FACTOR, Particles

__all__ = ["NveSphere"]


@dataclass(eq=False)
class NveSphere:
    """``fix nve/sphere`` on a group of particles, with its per-particle factors cached.

    Parameters
    ----------
    particles : Particles
    group : ndarray of int or None
        Indices of the integrated particles; None integrates all of them (no gathers).
    dt : float
        Time step in s.
    dimension : {3, 2}
    """

    particles: Particles
    group: np.ndarray | None
    dt: float
    dimension: int = 3

    def __post_init__(self) -> None:
        p = self.particles
        if self.group is not None and np.array_equal(self.group, np.arange(p.n)):
            self.group = None  # everybody: whole-array updates, no gathers
        sel = slice(None) if self.group is None else self.group
        dtf = 0.5 * self.dt
        m, r = p.mass[sel], p.radius[sel]
        self._dtfm = dtf / m
        self._dtirotate = (dtf / INERTIA_FACTOR[self.dimension]) / (r * r * m)

    def initial_integrate(self) -> None:
        """First half of the step, in place."""
        p = self.particles
        if self.group is None:
            p.v += self._dtfm * p.force
            p.x += self.dt * p.v
            p.omega += self._dtirotate * p.torque
            return
        g = self.group
        v = p.v[:, g] + self._dtfm * p.force[:, g]
        p.v[:, g] = v
        p.x[:, g] += self.dt * v
        p.omega[:, g] += self._dtirotate * p.torque[:, g]

    def final_integrate(self) -> None:
        """Second half of the step, in place."""
        p = self.particles
        if self.group is None:
            p.v += self._dtfm * p.force
            p.omega += self._dtirotate * p.torque
            return
        g = self.group
        p.v[:, g] += self._dtfm * p.force[:, g]
        p.omega[:, g] += self._dtirotate * p.torque[:, g]
