"""Spheres (or discs in 2D) as a struct of arrays."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from epsd3.errors import InputError

__all__ = ["INERTIA_FACTOR", "Particles", "mass_from_density"]

#: Moment of inertia factor c_I of ``I = c_I m R^2`` that ``fix nve/sphere`` uses.
INERTIA_FACTOR = {3: 0.4, 2: 0.5}


def mass_from_density(radius: ArrayLike, density: ArrayLike, dimension: int = 3) -> np.ndarray:
    """Particle mass in kg as LIGGGHTS ``set ... density`` computes it.

    ``4 pi/3 R^3 rho`` for spheres, ``pi R^2 rho`` for discs (``dimension 2``), in
    LIGGGHTS' order of operations (``src/set.cpp``).
    """
    r = np.asarray(radius, dtype=np.float64)
    rho = np.asarray(density, dtype=np.float64)
    if dimension == 2:
        return math.pi * r * r * rho
    return 4.0 * math.pi / 3.0 * r * r * r * rho


@dataclass(eq=False)
class Particles:
    """State of n particles; vectors are component rows of shape (3, n).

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

    def __post_init__(self) -> None:
        n = self.radius.shape[0]
        self.force = np.zeros((3, n))
        self.torque = np.zeros((3, n))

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
            Exactly one of them: density in kg/m^3 (mass as LIGGGHTS ``set density``
            computes it, see :func:`mass_from_density`) or mass in kg.
        v, omega : array_like, shape (3, n), optional
            Velocity (m/s) and angular velocity (rad/s); zero by default.
        type : array_like of int, default 1
            Atom types, from 1.
        id : array_like of int, optional
            Atom ids (default 1..n).
        dimension : {3, 2}
            2 makes particles discs for the mass.

        Raises
        ------
        InputError
            Naming the argument and the first offending particle.
        """
        pos = _rows("x", x)
        n = pos.shape[1]
        rad = _vector("radius", radius, n)
        if (density is None) == (mass is None):
            raise InputError("give exactly one of `density` and `mass`")
        m = (mass_from_density(rad, _vector("density", density, n), dimension)
             if mass is None else _vector("mass", mass, n))
        for name, a in (("radius", rad), ("mass", m)):
            bad = np.flatnonzero(~(np.isfinite(a) & (a > 0)))
            if bad.size:
                raise InputError(f"`{name}` must be positive and finite; particle index {bad[0]}"
                                 f" has {a[bad[0]]!r}")
        vel = np.zeros((3, n)) if v is None else _rows("v", v, n)
        om = np.zeros((3, n)) if omega is None else _rows("omega", omega, n)
        types = np.broadcast_to(np.asarray(type, dtype=np.int64), (n,)).copy()
        if n and types.min() < 1:
            raise InputError(f"`type` must be >= 1 (LIGGGHTS atom types start from 1), got "
                             f"{int(types.min())}")
        ids = np.arange(1, n + 1, dtype=np.int64) if id is None else np.asarray(id, np.int64)
        if ids.shape != (n,) or np.unique(ids).size != n:
            raise InputError("`id` must hold n distinct integers")
        return cls(pos, vel, om, rad, m, types, ids)


def _rows(name: str, a: ArrayLike, n: int | None = None) -> np.ndarray:
    arr = np.array(a, dtype=np.float64, ndmin=2)
    if arr.ndim != 2 or arr.shape[0] != 3 or (n is not None and arr.shape[1] != n):
        want = "(3, n)" if n is None else f"(3, {n})"
        raise InputError(f"`{name}` must have shape {want}, got {arr.shape}")
    if not np.isfinite(arr).all():
        bad = np.flatnonzero(~np.isfinite(arr).all(axis=0))[0]
        raise InputError(f"`{name}` holds NaN or inf at particle index {bad}")
    return np.ascontiguousarray(arr)


def _vector(name: str, a: ArrayLike, n: int) -> np.ndarray:
    arr = np.asarray(a, dtype=np.float64)
    if arr.ndim == 0:
        return np.full(n, float(arr))
    if arr.shape != (n,):
        raise InputError(f"`{name}` must be a scalar or have shape ({n},), got {arr.shape}")
    return arr.copy()
