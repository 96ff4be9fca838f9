"""Spheres (or discs in 2D) as a struct of arrays."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from epsd3.errors import InputError
from epsd3.validate import PARTICLES, integers, per_item, require_finite, require_positive, rows

__all__ = ["INERTIA_FACTOR", "Particles", "mass_from_density"]

#: Moment of inertia factor c_I of ``I = c_I m R^2`` that ``fix nve/sphere`` uses.
INERTIA_FACTOR = {3: 0.4, 2: 0.5}


def mass_from_density(radius: ArrayLike, density: ArrayLike, dimension: int = 3) -> np.ndarray:
    """Particle mass in kg as LIGGGHTS ``set ... density`` computes it.

    ``4 pi/3 R^3 rho`` for spheres, ``pi R^2 rho`` for discs (``dimension 2``), in
    LIGGGHTS' order of operations (``src/set.cpp``). Radius in m, density in kg/m^3
    (kg/m^2 for discs, as LIGGGHTS).
    """
    if dimension not in INERTIA_FACTOR:
        raise InputError(f"`dimension` must be 2 or 3, got {dimension!r}")
    r = np.asarray(radius, dtype=np.float64)
    rho = np.asarray(density, dtype=np.float64)
    if dimension == 2:
        return math.pi * r * r * rho
    return 4.0 * math.pi / 3.0 * r * r * r * rho


@dataclass(eq=False)
class Particles:
    """State of n particles; vectors are component rows of shape (3, n).

    Build it with :meth:`spheres`, which validates every argument; :meth:`validate`
    checks a state built or changed otherwise.

    Attributes
    ----------
    x, v, omega : ndarray, shape (3, n)
        Position (m), velocity (m/s), angular velocity (rad/s).
    radius, mass : ndarray, shape (n,)
        Radius (m) and mass (kg).
    type : ndarray of int, shape (n,)
        LIGGGHTS atom type, from 1.
    id : ndarray of int, shape (n,)
        LIGGGHTS atom id (1..n by default).
    force, torque : ndarray, shape (3, n)
        Force (N) and torque (N m) of the last force evaluation.
    image : ndarray of int, shape (3, n)
        Periodic image flags: the box lengths each particle was wrapped by
        (:meth:`Domain.pbc <epsd3.dem.domain.Domain.pbc>`; LIGGGHTS' ``ix iy iz``).
    """

    x: NDArray[np.float64]
    v: NDArray[np.float64]
    omega: NDArray[np.float64]
    radius: NDArray[np.float64]
    mass: NDArray[np.float64]
    type: NDArray[np.int64]
    id: NDArray[np.int64]
    force: NDArray[np.float64] = field(init=False)
    torque: NDArray[np.float64] = field(init=False)
    image: NDArray[np.int64] = field(init=False)

    def __post_init__(self) -> None:
        n = self.radius.shape[0]
        self.force = np.zeros((3, n))
        self.torque = np.zeros((3, n))
        self.image = np.zeros((3, n), np.int64)

    @property
    def n(self) -> int:
        """Number of particles."""
        return int(self.radius.shape[0])

    @classmethod
    def spheres(
        cls,
        x: ArrayLike,
        radius: ArrayLike,
        *,
        density: ArrayLike | None = None,
        mass: ArrayLike | None = None,
        v: ArrayLike | None = None,
        omega: ArrayLike | None = None,
        type: ArrayLike = 1,
        id: ArrayLike | None = None,
        dimension: int = 3,
    ) -> Particles:
        """Build and validate a particle set.

        Parameters
        ----------
        x : array_like, shape (3, n)
            Positions in m.
        radius : array_like, shape (n,) or scalar
            Radii in m (> 0).
        density, mass : array_like, optional
            Exactly one of them: density in kg/m^3 (> 0; mass as LIGGGHTS ``set density``
            computes it, see :func:`mass_from_density`) or mass in kg (> 0).
        v, omega : array_like, shape (3, n), optional
            Velocity (m/s) and angular velocity (rad/s); zero by default.
        type : array_like of int, default 1
            Atom types, from 1.
        id : array_like of int, optional
            Atom ids, distinct and from 1 (default 1..n).
        dimension : {3, 2}
            2 makes particles discs for the mass.

        Raises
        ------
        InputError
            Naming the argument, the first offending particles and the expected value:
            a wrong shape; NaN or inf anywhere; a radius, mass or density that is not
            positive; a mass from ``density`` that over- or underflows; types below 1,
            ids below 1 or repeated, non-integral types or ids.
        """
        if dimension not in INERTIA_FACTOR:
            raise InputError(f"`dimension` must be 2 or 3, got {dimension!r}")
        pos = rows("x", x, count="n", copy=True)
        n = pos.shape[1]
        rad = per_item("radius", radius, n, copy=True)
        if (density is None) == (mass is None):
            raise InputError("give exactly one of `density` and `mass`")
        if mass is None:
            rho = per_item("density", density, n, copy=True)
            require_positive(density=rho, radius=rad, items=PARTICLES)
            with np.errstate(over="ignore", under="ignore"):
                m = mass_from_density(rad, rho, dimension)
            bad = np.flatnonzero(~(np.isfinite(m) & (m > 0)))
            if bad.size:
                k = bad[0]
                raise InputError(
                    f"the mass from `radius` and `density` over- or underflows at "
                    f"{PARTICLES.at(bad)} (radius {float(rad[k])!r} m, density "
                    f"{float(rho[k])!r} kg/m^3, mass {float(m[k])!r} kg); give `mass` "
                    f"instead, or use units closer to 1")
        else:
            m = per_item("mass", mass, n, copy=True)
        vel = np.zeros((3, n)) if v is None else rows("v", v, n=n, count="n", copy=True)
        om = np.zeros((3, n)) if omega is None else rows("omega", omega, n=n, count="n", copy=True)
        types = integers("type", type, n, items=PARTICLES)
        ids = (np.arange(1, n + 1, dtype=np.int64) if id is None
               else integers("id", id, n, items=PARTICLES))
        p = cls(pos, vel, om, rad, m, types, ids)
        p.validate()
        return p

    def validate(self) -> None:
        """Check that the state describes n physical particles.

        Shapes as in the class docstring; ``x``, ``v``, ``omega`` finite; ``radius`` and
        ``mass`` positive and finite; ``type`` and ``id`` from 1, ``id`` distinct.

        Raises
        ------
        InputError
            Naming the attribute and the first offending particles.
        """
        n = self.radius.shape[0] if np.ndim(self.radius) == 1 else -1
        if n < 0:
            raise InputError(f"`radius` must have shape (n,), got {np.shape(self.radius)}")
        for name in ("x", "v", "omega"):
            a = getattr(self, name)
            if np.shape(a) != (3, n):
                raise InputError(f"`{name}` must have shape (3, {n}), got {np.shape(a)}")
            require_finite(name, a, items=PARTICLES,
                           why="every position, velocity and angular velocity must be finite")
        for name in ("radius", "mass", "type", "id"):
            if np.shape(getattr(self, name)) != (n,):
                raise InputError(f"`{name}` must have shape ({n},), got "
                                 f"{np.shape(getattr(self, name))}")
        require_positive(radius=self.radius, mass=self.mass, items=PARTICLES)
        for name, why in (("type", "LIGGGHTS atom types start from 1"),
                          ("id", "LIGGGHTS atom ids start from 1")):
            a = getattr(self, name)
            bad = np.flatnonzero(a < 1)
            if bad.size:
                raise InputError(f"`{name}` must be >= 1 ({why}); got {int(a[bad[0]])} at "
                                 f"{PARTICLES.at(bad)}")
        values, counts = np.unique(self.id, return_counts=True)
        if values.size != n:
            twice = values[counts > 1][0]
            raise InputError(f"`id` must hold {n} distinct integers; {int(twice)} is repeated "
                             f"at {PARTICLES.at(np.flatnonzero(self.id == twice))}")

