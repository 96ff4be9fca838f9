"""Closed-form pieces the validation cases compare with.

Everything here is written from the formulas (Ai et al. 2011; LIGGGHTS' Hertz and epsd3
laws as ``docs/model.md`` and the Notes of :func:`epsd3.laws.normal.hertz` state them), not
from epsd3's kernels, so that a case compares the stepper with an independent statement.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import expm
from scipy.optimize import OptimizeWarning, brentq, curve_fit

from epsd3.dem.fixes import Gravity
from epsd3.dem.particles import INERTIA_FACTOR
from epsd3.dem.simulation import Simulation

__all__ = ["Contact", "DampedFit", "SphereOnPlane", "Windup", "fit_damped", "linear_response",
           "sphere_on_plane", "static_contact", "windup", "zero_crossing_frequency"]


@dataclass(frozen=True)
class Contact:
    """The linear constants of a Hertz contact at rest under a normal load.

    Attributes
    ----------
    overlap : float
        Static overlap ``delta`` in m: ``load = 4/3 Y* sqrt(R* delta) delta``.
    kn, kt : float
        Hertz secant normal stiffness ``4/3 Y* sqrt(R* delta)`` and tangential stiffness
        ``8 G* sqrt(R* delta)`` in N/m.
    gamma_t : float
        Tangential dashpot ``-2 sqrt(5/6) beta sqrt(kt m*)`` in N s/m.
    kr : float
        epsd3 rolling stiffness ``k_fac kn rmu^2 R_r^2`` in N m/rad.
    cr : float
        epsd3 rolling dashpot ``2 eta_r sqrt(I_r kr)`` in N m s/rad.
    m_max : float
        Cap of the rolling torque ``rmu R_r |Fn|`` in N m, with ``|Fn| = load``.
    """

    overlap: float
    kn: float
    kt: float
    gamma_t: float
    kr: float
    cr: float
    m_max: float


def static_contact(load: float, *, r_eff: float, m_eff: float, r_roll: float, i_roll: float,
                   y_eff: float, g_eff: float, beta: float, rmu: float, eta_r: float,
                   k_fac: float) -> Contact:
    """Hertz + epsd3 constants of a contact pressed by ``load`` (N) and at rest.

    Parameters
    ----------
    load : float
        Normal force in N.
    r_eff, m_eff : float
        ``R*`` (m) and ``m*`` (kg) of the normal model (wall: the particle's own).
    r_roll, i_roll : float
        Rolling radius ``R_r`` (m) and rolling inertia ``I_r`` (kg m^2) of epsd3.
    y_eff, g_eff, beta : float
        ``Y*``, ``G*`` (Pa) and ``beta = ln e / sqrt(ln^2 e + pi^2)`` of the type pair.
    rmu, eta_r, k_fac : float
        ``coefficientRollingFriction``, ``coefficientRollingViscousDamping``,
        ``rollingStiffness``.
    """
    overlap = (load / (4.0 / 3.0 * y_eff * math.sqrt(r_eff))) ** (2.0 / 3.0)
    s = math.sqrt(r_eff * overlap)
    kn = 4.0 / 3.0 * y_eff * s
    kt = 8.0 * g_eff * s
    gamma_t = -2.0 * math.sqrt(5.0 / 6.0) * beta * math.sqrt(kt * m_eff)
    kr = k_fac * kn * rmu * rmu * r_roll * r_roll
    return Contact(overlap, kn, kt, gamma_t, kr, 2.0 * eta_r * math.sqrt(i_roll * kr),
                   rmu * r_roll * load)


def linear_response(a: NDArray[np.float64], y0: ArrayLike, t: ArrayLike) -> NDArray[np.float64]:
    """States ``y(t) = expm(A t) y0`` of ``y' = A y`` at the times ``t``; shape (len(t), n).

    The exact solution of a linear system with constant coefficients (an affine one with a
    constant 1 appended to the state).
    """
    y0 = np.asarray(y0, dtype=np.float64)
    return np.array([expm(a * tk) @ y0 for tk in np.asarray(t, dtype=np.float64)])


@dataclass(frozen=True)
class Windup:
    """End of the elastic wind-up of a rolling (or twisting) spring.

    Attributes
    ----------
    time : float
        When the spring torque ``k theta`` reaches the cap, in s.
    angle : float
        ``theta`` then, in rad.
    rate : float
        ``theta'`` then, in rad/s.
    impulse : float
        ``integral of (k theta + c theta') dt`` over the wind-up, N m s: the angular impulse
        the spring and its dashpot took.
    """

    time: float
    angle: float
    rate: float
    impulse: float


def windup(k: float, c: float, inertia: float, rate0: float, cap: float,
           drive: float = 0.0) -> Windup:
    """``J theta'' = drive - k theta - c theta'`` from ``theta = 0``, ``theta' = rate0``,
    until ``k theta`` reaches ``cap``.

    This is epsd3's elastic branch (spring ``k_r``, dashpot ``C_r``, both active until the
    trial spring torque exceeds ``M_max``) on one rotational degree of freedom of inertia
    ``J``, solved exactly (``expm``); the end is found by bracketing and Brent's method.

    Raises
    ------
    ValueError
        If the spring never reaches the cap (the motion is elastic throughout).
    """
    a = np.array([[0.0, 1.0, 0.0], [-k / inertia, -c / inertia, drive / inertia],
                  [0.0, 0.0, 0.0]])
    y0 = np.array([0.0, rate0, 1.0])

    def excess(t: float) -> float:
        return k * float((expm(a * t) @ y0)[0]) - cap

    # the first crossing: step out in small increments of the natural period
    dt = 0.01 * 2.0 * math.pi / math.sqrt(k / inertia)
    lo, hi = 0.0, dt
    while excess(hi) < 0.0:
        lo, hi = hi, hi + dt
        if hi > 20.0 * 2.0 * math.pi / math.sqrt(k / inertia):  # twenty natural periods
            raise ValueError("the spring never reaches its cap: elastic throughout")
    t = brentq(excess, lo, hi, xtol=1e-16, rtol=1e-14)
    y = expm(a * t) @ y0
    return Windup(float(t), float(y[0]), float(y[1]),
                  float(inertia * (rate0 - y[1]) + drive * t))


@dataclass(frozen=True)
class DampedFit:
    """``y = A exp(-sigma t) cos(omega_d t + phi) + offset`` fitted by least squares.

    Attributes
    ----------
    omega_d, sigma : float
        Damped angular frequency (rad/s) and decay rate (1/s).
    amplitude, phase, offset : float
    """

    omega_d: float
    sigma: float
    amplitude: float
    phase: float
    offset: float

    @property
    def damping_ratio(self) -> float:
        """``zeta = sigma / sqrt(sigma^2 + omega_d^2)``."""
        return self.sigma / math.hypot(self.sigma, self.omega_d)

    @property
    def log_decrement(self) -> float:
        """Logarithmic decrement per period, ``2 pi sigma / omega_d``."""
        return 2.0 * math.pi * self.sigma / self.omega_d


def fit_damped(t: ArrayLike, y: ArrayLike, *, omega_d: float, sigma: float,
               offset: bool = False) -> DampedFit:
    """Least-squares damped cosine through ``(t, y)``, started from ``omega_d`` and ``sigma``.

    ``offset=False`` fixes the offset at 0 (an angular velocity decays to rest).
    """
    t = np.asarray(t, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    t0 = t[0]
    amp = float(np.abs(y).max())

    def f(tt: np.ndarray, a: float, s: float, w: float, p: float, off: float = 0.0) -> np.ndarray:
        return off + a * np.exp(-s * (tt - t0)) * np.cos(w * (tt - t0) + p)

    p0 = [amp, sigma, omega_d, 0.0]
    if offset:
        p0.append(float(y[-1]))
    best = None
    for phase in np.linspace(-np.pi, np.pi, 8, endpoint=False):  # robust start for the phase
        p0[3] = phase
        try:
            with warnings.catch_warnings():  # the covariance is not used
                warnings.simplefilter("ignore", OptimizeWarning)
                popt, _ = curve_fit(f, t, y, p0=p0, maxfev=20000)
        except RuntimeError:
            continue
        res = float(np.sum((f(t, *popt) - y) ** 2))
        if best is None or res < best[0]:
            best = (res, popt)
    if best is None:
        raise RuntimeError("the damped-cosine fit did not converge")
    a, s, w, p, *off = best[1]
    if a < 0:
        a, p = -a, p + np.pi
    return DampedFit(float(abs(w)), float(s), float(a), float(p), float(off[0]) if off else 0.0)


def zero_crossing_frequency(t: ArrayLike, y: ArrayLike) -> tuple[float, int]:
    """Angular frequency ``pi / mean half-period`` from the zero crossings of ``y``.

    Crossing times are interpolated linearly between samples. Returns the frequency in
    rad/s and the number of crossings used.
    """
    t = np.asarray(t, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    k = np.flatnonzero(np.sign(y[:-1]) * np.sign(y[1:]) < 0)
    if k.size < 2:
        raise ValueError("fewer than two zero crossings")
    tc = t[k] - y[k] * (t[k + 1] - t[k]) / (y[k + 1] - y[k])
    return float(math.pi / np.diff(tc).mean()), int(k.size)


@dataclass(frozen=True)
class SphereOnPlane:
    """One sphere resting on (or rolling on) one plane wall: its constants.

    Attributes
    ----------
    radius, mass, inertia : float
        ``R`` (m), ``m`` (kg), ``I = c_I m R^2`` (kg m^2).
    gravity : ndarray, shape (3,)
        m/s^2.
    g_normal, g_tangent : float
        Gravity into the wall and along it (its magnitude), m/s^2.
    contact : Contact
        At the static overlap under ``m g_normal`` (wall: ``R* = R_r = R``, ``m* = m``,
        ``I_r = (1 + c_I) m R^2``).
    lever : float
        ``c_r = R - delta/2``: where the tangential force acts.
    ratio : float
        ``(R - delta/2)/(R - delta)``: the factor LIGGGHTS applies to the wall rolling rate.
    mu, rmu, eta_r, k_fac : float
        The material of the (particle, wall) type pair.
    """

    radius: float
    mass: float
    inertia: float
    gravity: NDArray[np.float64]
    g_normal: float
    g_tangent: float
    contact: Contact
    lever: float
    ratio: float
    mu: float
    rmu: float
    eta_r: float
    k_fac: float

    @property
    def rolling_inertia(self) -> float:
        """``I + m c_r^2``: about the contact point."""
        return self.inertia + self.mass * self.lever * self.lever


def sphere_on_plane(sim: Simulation) -> SphereOnPlane:
    """The constants of a one-sphere, one-wall scene (Hertz), read from its simulation."""
    p, wall, tab = sim.particles, sim.walls[0], sim.tables
    radius, mass = float(p.radius[0]), float(p.mass[0])
    t1, t2 = int(p.type[0]), wall.material_type
    g = sum((np.asarray(f.acceleration, dtype=np.float64) for f in sim.fixes
             if isinstance(f, Gravity)), np.zeros(3))
    g_normal = float(-g[wall.axis])
    g_tangent = float(math.hypot(*np.delete(g, wall.axis)))
    c_i = INERTIA_FACTOR[sim.dimension]
    contact = static_contact(mass * g_normal, r_eff=radius, m_eff=mass, r_roll=radius,
                             i_roll=(1.0 + c_i) * mass * radius * radius,
                             y_eff=float(tab.y_eff[t1, t2]), g_eff=float(tab.g_eff[t1, t2]),
                             beta=float(tab.beta[t1, t2]), rmu=float(tab.rmu[t1, t2]),
                             eta_r=float(tab.eta_r[t1, t2]), k_fac=float(tab.k_fac))
    lever = radius - 0.5 * contact.overlap
    return SphereOnPlane(radius, mass, c_i * mass * radius * radius, g, g_normal, g_tangent,
                         contact, lever, lever / (radius - contact.overlap),
                         float(tab.mu[t1, t2]), float(tab.rmu[t1, t2]),
                         float(tab.eta_r[t1, t2]), float(tab.k_fac))
