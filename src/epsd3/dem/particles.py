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
        pos = _rows("x", x)
        n = pos.shape[1]
        rad = _vector("radius", radius, n)
        if (density is None) == (mass is None):
            raise InputError("give exactly one of `density` and `mass`")
        if mass is None:
            rho = _vector("density", density, n)
            _require_positive("density", rho)
            _require_positive("radius", rad)
            with np.errstate(over="ignore", under="ignore"):
                m = mass_from_density(rad, rho, dimension)
            bad = ~(np.isfinite(m) & (m > 0))
            if bad.any():
                raise InputError(
                    f"the mass from `radius` and `density` over- or underflows at "
                    f"{_where(bad)} (radius {float(rad[bad][0])!r} m, density "
                    f"{float(rho[bad][0])!r} kg/m^3, mass {float(m[bad][0])!r} kg); give `mass` "
                    f"instead, or use units closer to 1")
        else:
            m = _vector("mass", mass, n)
        vel = np.zeros((3, n)) if v is None else _rows("v", v, n)
        om = np.zeros((3, n)) if omega is None else _rows("omega", omega, n)
        types = _integers("type", type, n)
        ids = np.arange(1, n + 1, dtype=np.int64) if id is None else _integers("id", id, n)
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
            bad = ~np.isfinite(a).all(axis=0)
            if bad.any():
                raise InputError(f"`{name}` holds NaN or inf at {_where(bad)}; every "
                                 f"position, velocity and angular velocity must be finite")
        for name in ("radius", "mass", "type", "id"):
            if np.shape(getattr(self, name)) != (n,):
                raise InputError(f"`{name}` must have shape ({n},), got "
                                 f"{np.shape(getattr(self, name))}")
        _require_positive("radius", self.radius)
        _require_positive("mass", self.mass)
        for name, why in (("type", "LIGGGHTS atom types start from 1"),
                          ("id", "LIGGGHTS atom ids start from 1")):
            a = getattr(self, name)
            bad = a < 1
            if bad.any():
                raise InputError(f"`{name}` must be >= 1 ({why}); got {int(a[bad][0])} at "
                                 f"{_where(bad)}")
        values, counts = np.unique(self.id, return_counts=True)
        if values.size != n:
            twice = values[counts > 1][0]
            raise InputError(f"`id` must hold {n} distinct integers; {int(twice)} is repeated "
                             f"at {_where(self.id == twice)}")


def _where(bad: np.ndarray) -> str:
    """``"particle index 3"`` or ``"particle indices 3, 5, 8, 9, 10, ..."`` of a mask."""
    idx = np.flatnonzero(bad)
    if idx.size == 1:
        return f"particle index {idx[0]}"
    shown = ", ".join(str(k) for k in idx[:5]) + (", ..." if idx.size > 5 else "")
    return f"particle indices {shown}"


def _require_positive(name: str, a: np.ndarray) -> None:
    bad = ~(np.isfinite(a) & (a > 0))
    if bad.any():
        raise InputError(f"`{name}` must be positive and finite; got {float(a[bad][0])!r} at "
                         f"{_where(bad)}")


def _as_float(name: str, a: ArrayLike) -> np.ndarray:
    try:
        return np.array(a, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"`{name}` must be numeric, got {a!r:.60}") from None


def _rows(name: str, a: ArrayLike, n: int | None = None) -> np.ndarray:
    arr = _as_float(name, a)
    if arr.ndim != 2 or arr.shape[0] != 3 or (n is not None and arr.shape[1] != n):
        want = "(3, n)" if n is None else f"(3, {n})"
        hint = (" (transpose an (n, 3) array with .T)"
                if arr.ndim == 2 and arr.shape[0] != 3 and arr.shape[1] == 3 else "")
        raise InputError(f"`{name}` must have shape {want}, got {arr.shape}{hint}")
    return np.ascontiguousarray(arr)


def _vector(name: str, a: ArrayLike, n: int) -> np.ndarray:
    arr = _as_float(name, a)
    if arr.ndim == 0:
        return np.full(n, float(arr))
    if arr.shape != (n,):
        raise InputError(f"`{name}` must be a scalar or have shape ({n},), got {arr.shape}")
    return arr


def _integers(name: str, a: ArrayLike, n: int) -> np.ndarray:
    raw = np.asarray(a)
    if raw.dtype.kind in "iu":  # already integers: no detour through float64
        if raw.ndim == 0:
            return np.full(n, int(raw), dtype=np.int64)
        if raw.shape != (n,):
            raise InputError(f"`{name}` must be a scalar or have shape ({n},), got {raw.shape}")
        return raw.astype(np.int64)
    arr = _vector(name, a, n)
    bad = ~(np.isfinite(arr) & (arr == np.round(arr)) & (np.abs(arr) < 2.0**62))
    if bad.any():
        raise InputError(f"`{name}` must hold integers; got {float(arr[bad][0])!r} at "
                         f"{_where(bad)}")
    return arr.astype(np.int64)
