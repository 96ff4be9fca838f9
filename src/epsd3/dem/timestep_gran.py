"""LIGGGHTS' ``fix check/timestep/gran``: the Rayleigh and Hertz time fractions.

:func:`check_timestep_gran` returns the three fractions LIGGGHTS' ``fix check/timestep/gran``
prints, ``[dt/t_R, dt/t_H, v_rel dt/skin]``, with the Rayleigh and Hertz times computed
operation for operation as ``src/fix_check_timestep_gran.cpp`` (spec section 8). They are
rules of thumb: neither says when the stepper goes unstable; the critical steps of the
contact modes that do are in :mod:`epsd3.dem.stability`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from epsd3 import libm
from epsd3.dem.particles import Particles
from epsd3.errors import InputError
from epsd3.material.properties import PropertyRegistry
from epsd3.validate import finite_float

__all__ = ["GranCheck", "check_timestep_gran", "hertz_time", "rayleigh_time", "time_fraction"]

#: ``fix check/timestep/gran``: the Hertz time when ``v_rel`` is 0, and the start of the minimum.
_HERTZ_TIME_AT_REST = 1000000.0
_BIG = 1.0e20  # LIGGGHTS' BIG (src/domain_definitions.h), the start of the Rayleigh minimum
_COMP_DOUBLE_PREC = 1e-13  # MathExtraLiggghts::compDouble(v_rel, 0.0)


def time_fraction(dt: float, critical: float) -> float:
    """``dt / critical`` in float64, infinite for a critical time step of 0."""
    return dt / critical if critical > 0 else math.inf


def rayleigh_time(radius: ArrayLike, density: ArrayLike, youngs_modulus: ArrayLike,
                  poisson_ratio: ArrayLike) -> NDArray[np.float64]:
    """Rayleigh time of each particle, in s, as ``fix check/timestep/gran`` computes it.

    Parameters
    ----------
    radius, density : array_like, shape (n,)
        In m and kg/m^3 (LIGGGHTS' per-atom ``density``).
    youngs_modulus, poisson_ratio : array_like, shape (n,)
        ``youngsModulus`` (Pa) and ``poissonsRatio`` of each particle's type.

    Returns
    -------
    ndarray, shape (n,)
        ``t_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766)`` with the shear modulus ``G = Y / (2
        (1 + nu))``, in the order of operations of ``src/fix_check_timestep_gran.cpp``.
    """
    r, rho, y, nu = (np.asarray(a, dtype=np.float64) for a in
                     (radius, density, youngs_modulus, poisson_ratio))
    shear = y / (2.0 * (nu + 1.0))
    return math.pi * r * np.sqrt(rho / shear) / (0.1631 * nu + 0.8766)


def hertz_time(radius: ArrayLike, density: ArrayLike, y_eff: ArrayLike,
               v_rel: float) -> NDArray[np.float64]:
    """Hertz time of each particle's collision with itself, in s, as LIGGGHTS estimates it.

    Parameters
    ----------
    radius, density : array_like, shape (n,)
        In m and kg/m^3.
    y_eff : array_like, shape (n,)
        ``Y*`` of each particle's type with itself, ``Y / (2 (1 - nu^2))``, in Pa.
    v_rel : float
        The relative speed in m/s (LIGGGHTS: twice the largest particle speed).

    Returns
    -------
    ndarray, shape (n,)
        ``2.87 (m^2 / (R_h Y*^2 v_rel))^0.2`` with the full particle mass ``m = 4/3 pi R^3 rho``
        and ``R_h = R/2`` (not the pair values the LIGGGHTS doc names, spec 10 item 13); 1e6 s
        when ``v_rel`` is 0 (within 1e-13), as LIGGGHTS.
    """
    r, rho, e = (np.asarray(a, dtype=np.float64) for a in (radius, density, y_eff))
    if -_COMP_DOUBLE_PREC < v_rel < _COMP_DOUBLE_PREC:
        return np.full(r.shape, _HERTZ_TIME_AT_REST)
    meff = 4.0 * r * r * r * math.pi / 3.0 * rho
    reff = r / 2.0
    return 2.87 * libm.pow(meff * meff / (reff * e * e * v_rel), 0.2)  # C's pow, as LIGGGHTS


@dataclass(frozen=True)
class GranCheck:
    """What ``fix check/timestep/gran`` computes at one step.

    Attributes
    ----------
    fraction_rayleigh, fraction_hertz, fraction_skin : float
        The fix's vector ``f_ID[1..3]``: ``dt/t_R``, ``dt/t_H`` and ``v_rel dt / skin``.
    rayleigh_time, hertz_time : float
        The smallest Rayleigh and Hertz times over the group, s.
    v_rel : float
        ``max(2 v_max, v_max + v_mesh)`` in m/s.
    r_min : float
        Smallest radius of the group, m.
    dt, skin : float
        Time step (s) and neighbor skin (m).
    """

    fraction_rayleigh: float
    fraction_hertz: float
    fraction_skin: float
    rayleigh_time: float
    hertz_time: float
    v_rel: float
    r_min: float
    dt: float
    skin: float

    @property
    def vector(self) -> tuple[float, float, float]:
        """``(f_ID[1], f_ID[2], f_ID[3])``."""
        return (self.fraction_rayleigh, self.fraction_hertz, self.fraction_skin)

    def warnings(self, rayleigh_limit: float = 0.2, hertz_limit: float = 0.2) -> list[str]:
        """The WARNING texts the fix prints with ``f_r = rayleigh_limit``, ``f_h = hertz_limit``."""
        out = []
        if self.fraction_rayleigh > rayleigh_limit:
            out.append(f"time-step is {self.fraction_rayleigh * 100.0:f} % of rayleigh time")
        if self.fraction_hertz > hertz_limit:
            out.append(f"time-step is {self.fraction_hertz * 100.0:f} % of hertz time")
        if self.fraction_skin > 1:
            out.append("time step too large or skin too small - particles may relatively "
                       f"travel a distance of {self.v_rel * self.dt:f} per time-step, but skin "
                       f"is {self.skin:f}")
        if self.v_rel * self.dt > self.r_min:
            out.append("time step way too large - particles relativley move further than the "
                       "minimum radius in one step")
        return out

    def render(self) -> str:
        """One line with the three fractions and what they are relative to."""
        return (f"LIGGGHTS fix check/timestep/gran: dt/t_rayleigh = {self.fraction_rayleigh:.6g}"
                f" (t_R = {self.rayleigh_time:.4g} s), dt/t_hertz = {self.fraction_hertz:.6g}"
                f" (t_H = {self.hertz_time:.4g} s at v_rel = {self.v_rel:.4g} m/s), "
                f"v_rel dt/skin = {self.fraction_skin:.6g}")


def check_timestep_gran(
    registry: PropertyRegistry,
    particles: Particles,
    *,
    dt: float,
    skin: float,
    density: ArrayLike | None = None,
    dimension: int = 3,
    group: ArrayLike | None = None,
    vmax: float = 0.0,
    mesh_speed: float = 0.0,
) -> GranCheck:
    """LIGGGHTS' ``fix ID group check/timestep/gran nevery f_r f_h [vmax V]`` on a state.

    Parameters
    ----------
    registry : PropertyRegistry
        Needs ``youngsModulus`` and ``poissonsRatio`` (peratomtype).
    particles : Particles
        The state; LIGGGHTS evaluates the fix at the end of a step, so pass the end-of-step
        velocities of the step whose values you want.
    dt : float
        Time step in s.
    skin : float
        Neighbor skin in m (``neighbor SKIN bin``).
    density : array_like, shape (n,), optional
        Per-particle density in kg/m^3; default ``mass / (4/3 pi R^3)`` (``mass / (pi R^2)``
        with ``dimension=2``), which LIGGGHTS' ``set density`` inverts to 1e-16.
    dimension : {3, 2}
        Only used to derive the density from the mass.
    group : array_like of int, optional
        Particle indices of the fix's group (default all).
    vmax : float
        The fix's ``vmax`` keyword in m/s (a floor for the largest speed).
    mesh_speed : float
        Largest node speed of moving mesh walls in m/s (0: no moving mesh).

    Returns
    -------
    GranCheck
        ``.vector`` agrees with LIGGGHTS' printed ``f_ID[1..3]`` to 1e-12 (every operation in
        the order of ``src/fix_check_timestep_gran.cpp``).

    Raises
    ------
    InputError
        For a non-positive ``dt``, a negative ``skin`` or a malformed ``density``.
    """
    finite_float("dt", dt, positive=True)
    if not (math.isfinite(skin) and skin >= 0):
        raise InputError(f"`skin` must be >= 0 and finite, got {skin!r}")
    if dimension not in (2, 3):
        raise InputError(f"`dimension` must be 2 or 3, got {dimension!r}")
    idx = np.arange(particles.n) if group is None else np.asarray(group, np.int64)
    r = particles.radius[idx]
    if density is None:
        volume = (math.pi * r * r if dimension == 2 else 4.0 * math.pi / 3.0 * r * r * r)
        rho = particles.mass[idx] / volume
    else:
        rho_all = np.asarray(density, dtype=np.float64)
        if rho_all.shape != (particles.n,) or not np.all(np.isfinite(rho_all) & (rho_all > 0)):
            raise InputError(f"`density` must hold {particles.n} positive finite values")
        rho = rho_all[idx]
    types = particles.type[idx]
    y = registry.per_type("youngsModulus")[types - 1]
    nu = registry.per_type("poissonsRatio")[types - 1]
    y_self = np.diagonal(registry.youngs_effective())[types - 1]
    t_r = rayleigh_time(r, rho, y, nu)
    v = particles.v[:, idx]
    with np.errstate(over="ignore"):  # |v| above 1e154 m/s: inf, and so are the fractions
        vmax_sqr = float(np.max(v[0] * v[0] + v[1] * v[1] + v[2] * v[2], initial=0.0))
    if vmax * vmax > vmax_sqr:
        vmax_sqr = vmax * vmax
    mesh_sqr = mesh_speed * mesh_speed
    v_rel = max(2.0 * math.sqrt(vmax_sqr), math.sqrt(vmax_sqr) + math.sqrt(mesh_sqr))
    rayleigh = float(np.min(t_r, initial=_BIG))
    hertz_min = float(np.min(hertz_time(r, rho, y_self, v_rel), initial=_HERTZ_TIME_AT_REST))
    frac_skin = (v_rel * dt) / skin if skin > 0 else math.inf
    return GranCheck(dt / rayleigh, time_fraction(dt, hertz_min), frac_skin, rayleigh, hertz_min,
                     v_rel, float(np.min(r, initial=_BIG)), float(dt), float(skin))
