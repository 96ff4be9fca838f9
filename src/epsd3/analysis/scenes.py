"""Ready-made scenes and the measurements users ask of them.

:func:`rolling_sphere` puts a sphere (a disc with ``dimension=2``) on a plane wall, rolling
without slip at ``v0`` (or sliding, with ``omega=0``); :func:`incline` tilts gravity by
``theta`` in the x-z plane on the same plane. Both start at the static equilibrium
overlap, so nothing bounces, and return a ready :class:`~epsd3.dem.simulation.Simulation`
with the model of the LIGGGHTS reference runs (``hertz tangential history
rolling_friction epsd3``, or ``hooke``). With the defaults, :func:`rolling_sphere` is the
LIGGGHTS 3.8.0 run ``tests/data/reference/roll_plane_base``, step for step.

:func:`run_until_stopped` steps a scene and records it; :func:`wall_contact`,
:func:`stopping`, :func:`mobilised_phase` and :func:`slip_end` read a recorded run; the
``*_estimate`` functions and :func:`rolling_deceleration` give the analytic values.

Notes
-----
A sphere rolling on a plane with the epsd3 torque at its cap ``M = rmu R |Fn|``
(``|Fn| = m g`` at equilibrium), the tangential force ``F`` acting at the lever arm
``c_r = R - delta/2`` and no slip (``v = c_r omega``) obeys ``m a = -F`` and
``c_I m R^2 (a / c_r) = c_r F - M``, hence

``a = rmu R m g c_r / (c_I m R^2 + m c_r^2)``  (:func:`rolling_deceleration`),

which is ``rmu g / (1 + c_I)`` = ``(5/7) rmu g`` for spheres (``c_I = 0.4``) and
``(2/3) rmu g`` for discs (``c_I = 0.5``) when ``delta << R``. Rolling from ``v0`` then
stops after ``(1 + c_I) v0^2 / (2 rmu g)`` = ``0.7 v0^2 / (rmu g)``. A sliding start
(``omega = 0``) rolls after ``v0 / (g (mu + (mu - rmu) / c_I))`` = ``v0 / (g (3.5 mu -
2.5 rmu))``.

References
----------
J. Ai, J.-F. Chen, J. M. Rotter, J. Y. Ooi, Assessment of rolling resistance models in
discrete element simulations, Powder Technology 206 (2011) 269-282.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from epsd3.dem.fixes import AddForce, Enforce2D, Gravity
from epsd3.dem.guard import Guard
from epsd3.dem.model import ContactModel
from epsd3.dem.particles import INERTIA_FACTOR, Particles
from epsd3.dem.simulation import Simulation, Trajectory
from epsd3.dem.walls import PlaneWall
from epsd3.errors import InputError
from epsd3.laws.normal import hooke
from epsd3.laws.rolling import LIGGGHTS_ROLLING_STIFFNESS
from epsd3.material.properties import PropertyRegistry
from epsd3.validate import finite_float

__all__ = [
    "BedStatistics",
    "G",
    "MobilisedPhase",
    "Stop",
    "WallContact",
    "bed_statistics",
    "deceleration_estimate",
    "equilibrium_overlap",
    "incline",
    "incline_acceleration",
    "material",
    "mobilised_phase",
    "rolling_deceleration",
    "rolling_sphere",
    "rolling_velocity",
    "run_until_stopped",
    "slip_end",
    "slip_end_time_estimate",
    "stopping",
    "stopping_distance_estimate",
    "wall_contact",
]

#: Standard gravity of the scenes and of the LIGGGHTS reference runs, m/s^2.
G = 9.81


# ---------------------------------------------------------------------- building
def material(
    *,
    youngs_modulus: float = 1e7,
    poisson_ratio: float = 0.3,
    restitution: float = 0.5,
    mu: float = 0.5,
    rmu: float = 0.1,
    eta_r: float = 0.3,
    rolling_stiffness: float = 2.25,
    characteristic_velocity: float | None = None,
) -> PropertyRegistry:
    """The ``fix property/global`` tables of a one-type scene (particles and walls).

    Parameters
    ----------
    youngs_modulus : float
        ``youngsModulus`` in Pa.
    poisson_ratio : float
        ``poissonsRatio``.
    restitution, mu, rmu, eta_r : float
        ``coefficientRestitution``, ``coefficientFriction``, ``coefficientRollingFriction``
        and ``coefficientRollingViscousDamping``.
    rolling_stiffness : float
        The epsd3 prefactor ``rollingStiffness``.
    characteristic_velocity : float, optional
        ``characteristicVelocity`` in m/s, needed by ``model hooke``.

    Returns
    -------
    PropertyRegistry
    """
    reg = PropertyRegistry(1)
    reg.set("youngsModulus", "peratomtype", [youngs_modulus])
    reg.set("poissonsRatio", "peratomtype", [poisson_ratio])
    reg.set("coefficientRestitution", "peratomtypepair", [[restitution]])
    reg.set("coefficientFriction", "peratomtypepair", [[mu]])
    reg.set("coefficientRollingFriction", "peratomtypepair", [[rmu]])
    reg.set("coefficientRollingViscousDamping", "peratomtypepair", [[eta_r]])
    reg.set(LIGGGHTS_ROLLING_STIFFNESS, "scalar", rolling_stiffness)
    if characteristic_velocity is not None:
        reg.set("characteristicVelocity", "scalar", characteristic_velocity)
    return reg


def equilibrium_overlap(load: float, radius: float, mass: float, registry: PropertyRegistry,
                        normal: str = "hertz") -> float:
    """Static overlap of a sphere pressed on a plane of the same material by ``load``.

    Solves ``load = 4/3 Y* sqrt(R) delta^1.5`` (Hertz) or ``load = kn delta`` (Hooke,
    ``kn`` from ``characteristicVelocity``, wall values ``R* = R``, ``m* = m``) with the
    registry's ``Y*`` of type pair (1, 1).

    Parameters
    ----------
    load : float
        Normal force in N (> 0).
    radius, mass : float
        Sphere radius (m) and mass (kg).
    registry : PropertyRegistry
    normal : {"hertz", "hooke"}

    Returns
    -------
    float
        The overlap in m.

    Raises
    ------
    InputError
        For a load, radius or mass that is not positive and finite, a material whose ``Y*``
        (or Hooke ``kn``) is not, or an unknown ``normal``.
    """
    for name, value in (("load", load), ("radius", radius), ("mass", mass)):
        finite_float(name, value, positive=True)
    if normal not in ("hertz", "hooke"):
        raise InputError(f"`normal` must be 'hertz' or 'hooke', got {normal!r}")
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        y_eff = float(registry.youngs_effective()[0, 0])
    if not 0 < y_eff < math.inf:  # youngsModulus <= 0 or poissonsRatio far outside [0, 0.5]
        raise InputError(f"`registry`: the effective Young's modulus Y* of type pair 1-1 is "
                         f"{y_eff!r}; youngsModulus and poissonsRatio must make it positive "
                         "and finite")
    if normal == "hertz":
        return float((load / (4.0 / 3.0 * y_eff * math.sqrt(radius))) ** (2.0 / 3.0))
    v_char = registry.scalar("characteristicVelocity")
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        kn = float(hooke(0.0, 0.0, radius, mass, y_eff, 0.0, characteristic_velocity=v_char).kn)
    if not 0 < kn < math.inf:
        raise InputError(f"`registry`: the Hooke stiffness kn is {kn!r} with "
                         f"characteristicVelocity {v_char!r}; it must be positive and finite")
    return load / kn


def rolling_sphere(
    *,
    v0: float = 0.5,
    omega: float | None = None,
    radius: float = 0.01,
    density: float = 2500.0,
    youngs_modulus: float = 1e7,
    poisson_ratio: float = 0.3,
    restitution: float = 0.5,
    mu: float = 0.5,
    rmu: float = 0.1,
    eta_r: float = 0.3,
    rolling_stiffness: float = 2.25,
    dt: float = 1e-5,
    g: float = G,
    theta: float = 0.0,
    normal: str = "hertz",
    characteristic_velocity: float = 1.0,
    dimension: int = 3,
    precision: str = "float64",
) -> Simulation:
    """A sphere rolling on a ``zplane`` wall along +x (a disc on a ``yplane`` in 2D).

    The sphere starts at the static equilibrium overlap under the normal load ``m g cos
    theta`` (no bounce) with ``v = v0`` along x and the angular velocity ``omega`` about the
    rolling axis (y in 3D, -z in 2D, so that positive ``omega`` rolls forward), by default
    ``v0 / R``: rolling without slip. ``omega=0`` is a sliding start.

    Parameters
    ----------
    v0 : float
        Initial speed along +x in m/s.
    omega : float, optional
        Initial rolling angular velocity in rad/s (default ``v0 / radius``).
    radius, density : float
        In m and kg/m^3 (mass ``4/3 pi R^3 rho``, or ``pi R^2 rho`` in 2D, as LIGGGHTS).
    youngs_modulus, poisson_ratio, restitution, mu, rmu, eta_r, rolling_stiffness : float
        The material, as :func:`material` (sphere and wall alike).
    dt : float
        Time step in s.
    g : float
        Gravity in m/s^2, towards the wall.
    theta : float
        Tilt of gravity in rad, in [0, pi/2), towards +x (see :func:`incline`); 0: normal
        to the wall.
    normal : {"hertz", "hooke"}
        The normal contact model.
    characteristic_velocity : float
        ``characteristicVelocity`` in m/s (Hooke only).
    dimension : {3, 2}
        2: a disc on a ``yplane`` with ``fix enforce2d`` after the other fixes.
    precision : {"float64", "float32"}
        Of the contact laws (:class:`~epsd3.dem.simulation.Simulation`); float64 is LIGGGHTS.

    Returns
    -------
    Simulation
        Fixes, in LIGGGHTS script order: gravity, the wall (then enforce2d in 2D).
    """
    if dimension not in (2, 3):
        raise InputError(f"`dimension` must be 2 or 3, got {dimension!r}")
    if not 0.0 <= theta < 0.5 * math.pi:
        raise InputError(f"`theta` must be in [0, pi/2) rad, got {theta!r}")
    up = 2 if dimension == 3 else 1
    gravity = [math.sin(theta), 0.0, 0.0]
    gravity[up] = -math.cos(theta)
    return _scene(Gravity.liggghts(g, gravity), v0, omega, radius, density, dimension, dt,
                  normal, dict(youngs_modulus=youngs_modulus, poisson_ratio=poisson_ratio,
                               restitution=restitution, mu=mu, rmu=rmu, eta_r=eta_r,
                               rolling_stiffness=rolling_stiffness,
                               characteristic_velocity=(characteristic_velocity
                                                        if normal == "hooke" else None)),
                  precision=precision)


def incline(theta: float, *, v0: float = 0.0, **scene: Any) -> Simulation:
    """A sphere on a ``zplane`` wall under gravity tilted by ``theta`` in the x-z plane.

    Gravity is ``g (sin theta, 0, -cos theta)`` (``fix gravity g vector sin 0 -cos``), so
    the plane slopes down towards +x. The sphere starts at rest (``v0 = 0``) at the
    static overlap under the normal load ``m g cos theta``. With ``tan theta`` below
    ``rmu R / c_r`` (about ``rmu``) it stays at rest after an elastic settling; above, it
    rolls down at :func:`rolling_deceleration` with the slope (about
    ``g (sin theta - rmu cos theta) / 1.4``).

    Parameters
    ----------
    theta : float
        Incline angle in rad, in [0, pi/2).
    v0 : float
        Initial speed down the slope (+x) in m/s.
    **scene
        Any other keyword of :func:`rolling_sphere` (``omega``, ``radius``, the material,
        ``dt``, ``g``, ...), with its default.

    Returns
    -------
    Simulation
        :func:`rolling_sphere` with ``theta``.
    """
    return rolling_sphere(v0=v0, theta=theta, **scene)


def _scene(gravity: Gravity, v0: float, omega: float | None, radius: float, density: float,
           dimension: int, dt: float, normal: str, props: dict, *,
           precision: str = "float64") -> Simulation:
    if normal not in ("hertz", "hooke"):
        raise InputError(f"`normal` must be 'hertz' or 'hooke', got {normal!r}")
    for name, value in (("v0", v0), ("omega", 0.0 if omega is None else omega)):
        if not math.isfinite(value):
            raise InputError(f"`{name}` must be finite, got {value!r}")
    reg = material(**props)
    up = 2 if dimension == 3 else 1
    probe = Particles.spheres(np.zeros((3, 1)), radius, density=density, dimension=dimension)
    mass = float(probe.mass[0])
    load = -mass * gravity.acceleration[up]
    delta = equilibrium_overlap(load, radius, mass, reg, normal)
    x = np.zeros((3, 1))
    x[up] = radius - delta
    v = np.zeros((3, 1))
    v[0] = v0
    w = np.zeros((3, 1))
    spin = v0 / radius if omega is None else omega
    if dimension == 3:
        w[1] = spin  # omega_y > 0 rolls along +x on a floor below
    else:
        w[2] = -spin  # omega_z < 0 rolls along +x on a floor below (x-y plane)
    particles = Particles.spheres(x, radius, density=density, v=v, omega=w,
                                  dimension=dimension)
    plane = "zplane" if dimension == 3 else "yplane"
    fixes: list = [gravity, PlaneWall(plane, 0.0, 1)]
    if dimension == 2:
        fixes.append(Enforce2D())
    model = ContactModel(normal=normal, tangential="history", rolling="epsd3")
    return Simulation(particles, reg, model, dt=dt, fixes=fixes, dimension=dimension,
                      precision=precision)


# ---------------------------------------------------------------------- running
def run_until_stopped(
    sim: Simulation,
    *,
    max_time: float,
    record_every: int = 1,
    axis: int = 0,
    progress: Callable[[float], None] | None = None,
    guard: bool | str | os.PathLike[str] = True,
) -> Trajectory:
    """Run ``sim`` (one LIGGGHTS ``run``) until particle 0 stops along ``axis``.

    Stopped means the velocity component along ``axis`` has reached zero or changed sign
    relative to its initial value (the first crossing, as :func:`stopping` reads it).

    Parameters
    ----------
    sim : Simulation
        A fresh scene (its :meth:`~epsd3.dem.simulation.Simulation.setup` is called here).
    max_time : float
        Simulated time limit in s.
    record_every : int
        Record every k-th step; the two steps around the stop and the last step are
        always recorded, so :func:`stopping` interpolates over one step.
    axis : int
        The coordinate of the motion.
    progress : callable, optional
        Called with the simulated time in s about every 1 % of ``max_time``.
    guard : bool or path-like, default True
        Stop at the first step that goes unstable, as :meth:`Simulation.run` does (True:
        the last good state is written into the current folder; a path: there, see
        :class:`~epsd3.dem.guard.Guard`); ``False`` runs unguarded.

    Returns
    -------
    Trajectory
        Setup state first, as :meth:`Simulation.run`.

    Raises
    ------
    InstabilityError
        When the guard sees the run go unstable (:mod:`epsd3.dem.guard`).
    """
    if record_every < 1 or not max_time > 0:
        raise InputError("`record_every` must be >= 1 and `max_time` positive")
    steps = math.ceil(max_time / sim.dt - 1e-9)
    p = sim.particles
    sim.setup()
    check = None
    if guard is not False:
        check = Guard(sim, path="." if guard is True else guard).check
    rows = [sim.snapshot()]
    sign = np.sign(p.v[axis, 0])
    last = rows[0]
    tick = max(1, steps // 100)
    for k in range(1, steps + 1):
        sim.step()
        if check is not None:
            check()
        now = sim.snapshot()
        stopped = sign != 0 and sign * p.v[axis, 0] <= 0.0
        if stopped or k % record_every == 0 or k == steps:
            if stopped and rows[-1][0] != last[0]:
                rows.append(last)
            rows.append(now)
        if progress is not None and k % tick == 0:
            progress(sim.time)
        if stopped:
            break
        last = now
    return Trajectory.stack(rows)


# ---------------------------------------------------------------------- measuring
@dataclass(frozen=True)
class WallContact:
    """The wall contact of a one-sphere scene at every recorded step.

    Reconstructed exactly from the recorded force and torque of each step (those of its
    final half-kick): contact force = force - m g; the tangential torque is
    ``-c_r (n x Ft)``; the rest of the torque is ``-M``, the epsd3 torque.

    Attributes
    ----------
    normal : ndarray, shape (3,)
        Unit wall normal towards the sphere.
    overlap, lever_arm : ndarray, shape (k,)
        ``delta`` and ``c_r = R - delta/2`` in m.
    fn : ndarray, shape (k,)
        Normal force in N (signed, with its dashpot).
    ft : ndarray, shape (k, 3)
        Tangential force in N.
    rolling_torque : ndarray, shape (k, 3)
        epsd3 torque M in N m (the sphere receives -M).
    m_max : ndarray, shape (k,)
        Its cap ``rmu R |Fn|`` in N m.
    capped, sliding : ndarray of bool, shape (k,)
        Full rolling mobilisation (``|M| = M_max``) and Coulomb sliding (``|Ft| = mu
        |Fn|``), each to 1e-9 relative (the capped branches set the magnitude to the
        cap to round-off; an uncapped value lands that close only by coincidence).
    slip_velocity : ndarray, shape (k, 3)
        Velocity of the sphere's material point at the contact, ``v - c_r omega x n``,
        from the end-of-step state, in m/s.
    """

    normal: NDArray[np.float64]
    overlap: NDArray[np.float64]
    lever_arm: NDArray[np.float64]
    fn: NDArray[np.float64]
    ft: NDArray[np.float64]
    rolling_torque: NDArray[np.float64]
    m_max: NDArray[np.float64]
    capped: NDArray[np.bool_]
    sliding: NDArray[np.bool_]
    slip_velocity: NDArray[np.float64]


def wall_contact(sim: Simulation, traj: Trajectory) -> WallContact:
    """The wall contact of a scene with one sphere, one plane wall and gravity.

    Raises
    ------
    InputError
        For scenes with more particles or walls, or with ``AddForce``.
    """
    if sim.particles.n != 1 or len(sim.walls) != 1 or any(
            isinstance(f, AddForce) for f in sim.fixes):
        raise InputError("`wall_contact` reads scenes of one sphere on one plane wall with "
                         "gravity only")
    p, wall = sim.particles, sim.walls[0]
    radius, mass = float(p.radius[0]), float(p.mass[0])
    gvec = np.zeros(3)
    for f in sim.fixes:
        if isinstance(f, Gravity) and (f.group is None or 0 in f.group):
            gvec += np.asarray(f.acceleration)
    x, v, w = traj.x[:, :, 0], traj.v[:, :, 0], traj.omega[:, :, 0]
    # the geometry the wall declares, one row per recorded step: normal towards the centre
    arm = wall.centre_offset(x.T, np.arange(x.shape[0])).T
    n = arm / np.linalg.norm(arm, axis=1)[:, None]
    overlap = -wall.gap(x.T, np.full(x.shape[0], radius))
    c_r = radius - 0.5 * overlap
    fc = traj.force[:, :, 0] - mass * gvec
    fn = np.einsum("ki,ki->k", fc, n)
    ft = fc - fn[:, None] * n
    tq_t = -c_r[:, None] * np.cross(n, ft)
    if sim.dimension == 2:  # enforce2d zeroes torque_x, torque_y after the contact
        tq_t[:, :2] = 0.0
    m_roll = tq_t - traj.torque[:, :, 0]
    t1, t2 = int(p.type[0]), wall.material_type
    tables = sim.tables
    rmu = 0.0 if tables.rmu is None else float(tables.rmu[t1, t2])
    mu = 0.0 if tables.mu is None else float(tables.mu[t1, t2])
    m_max = rmu * radius * np.abs(fn)
    tol = 1e-9
    capped = (np.abs(np.linalg.norm(m_roll, axis=1) - m_max) <= tol * m_max) & (m_max > 0)
    ft_max = mu * np.abs(fn)
    sliding = (np.abs(np.linalg.norm(ft, axis=1) - ft_max) <= tol * ft_max) & (ft_max > 0)
    slip = v - c_r[:, None] * np.cross(w, n)
    return WallContact(n[0], overlap, c_r, fn, ft, m_roll, m_max, capped, sliding, slip)


@dataclass(frozen=True)
class Stop:
    """Where and when the motion along an axis first stopped.

    Attributes
    ----------
    time : float
        In s, linearly interpolated between the two recorded rows around the zero
        crossing of the velocity.
    distance : float
        Travelled distance in m from the first recorded row, interpolated alike.
    index : int
        The first recorded row at or past the stop.
    """

    time: float
    distance: float
    index: int


def stopping(traj: Trajectory, *, axis: int = 0, particle: int = 0) -> Stop | None:
    """The first zero crossing of the velocity along ``axis``; None if it never stops.

    The interpolation is that of ``case.json`` → ``results`` of the LIGGGHTS reference
    runs (``t_first_v0crossing_s``, ``dist_at_first_v0crossing_m``): applied to their
    ``traj.csv`` rows it gives the recorded values.
    """
    u = traj.v[:, axis, particle]
    sign = np.sign(u[0])
    if sign == 0:
        return None
    past = np.flatnonzero(sign * u <= 0.0)
    if past.size == 0:
        return None
    k = int(past[0])
    frac = u[k - 1] / (u[k - 1] - u[k])
    t = traj.t[k - 1] + frac * (traj.t[k] - traj.t[k - 1])
    x = traj.x[:, axis, particle]
    xc = x[k - 1] + frac * (x[k] - x[k - 1])
    return Stop(float(t), float(sign * (xc - x[0])), k)


@dataclass(frozen=True)
class MobilisedPhase:
    """Mean acceleration over the fully mobilised (capped) rolling phase.

    Attributes
    ----------
    acceleration : float
        ``(v(t_end) - v(t_start)) / (t_end - t_start)`` of the centre along the axis,
        m/s^2. It carries the decaying oscillation of the tangential spring that starts
        the phase; skip it with ``settle``.
    rolling_acceleration : float
        The same for the rolling velocity ``u = (m c_r v + I (omega x n)) / (m c_r + I /
        c_r)``, the angular momentum about the contact point over that of rolling. It
        equals v when rolling without slip, and the tangential force has no moment about
        the contact point, so u changes only by the rolling torque (and gravity along
        the plane): exact from the first capped step on, whatever the tangential spring
        does.
    t_start, t_end : float
        The window in s.
    overlap : float
        Mean overlap in m over the window (for :func:`rolling_deceleration`).
    """

    acceleration: float
    rolling_acceleration: float
    t_start: float
    t_end: float
    overlap: float

    @property
    def deceleration(self) -> float:
        """``-acceleration``: positive for a sphere rolling to rest along +axis."""
        return -self.acceleration


def mobilised_phase(sim: Simulation, traj: Trajectory, *, axis: int = 0,
                    settle: float = 0.0) -> MobilisedPhase | None:
    """Mean acceleration over the longest run of capped rows, before any stop.

    Parameters
    ----------
    sim, traj : the scene and its record (see :func:`wall_contact`).
    axis : int
        The coordinate of the motion.
    settle : float
        Seconds to skip at the start of the phase (the tangential spring's transient).

    Returns
    -------
    MobilisedPhase or None
        None when no two capped rows remain.
    """
    contact = wall_contact(sim, traj)
    ok = contact.capped.copy()
    stop = stopping(traj, axis=axis)
    if stop is not None:
        ok[stop.index:] = False
    best, start = (0, 0), None
    for k, flag in enumerate(np.append(ok, False)):
        if flag and start is None:
            start = k
        elif not flag and start is not None:
            if k - start > best[1] - best[0]:
                best = (start, k)
            start = None
    a, b = best
    if b - a >= 2:
        a = int(np.searchsorted(traj.t, traj.t[a] + settle - 1e-12))
    if b - 1 - a < 1:
        return None
    b -= 1
    span = traj.t[b] - traj.t[a]
    u = traj.v[:, axis, 0]
    roll = rolling_velocity(sim, traj, axis=axis)
    return MobilisedPhase(float((u[b] - u[a]) / span), float((roll[b] - roll[a]) / span),
                          float(traj.t[a]), float(traj.t[b]),
                          float(contact.overlap[a:b + 1].mean()))


def rolling_velocity(sim: Simulation, traj: Trajectory, *, axis: int = 0) -> np.ndarray:
    """``(m c_r v + I (omega x n)) / (m c_r + I / c_r)`` along ``axis`` per row, m/s.

    The angular momentum about the contact point (the model's lever arm ``c_r`` below
    the centre) divided by that of rolling at unit speed: v itself when rolling without
    slip; only the rolling torque and forces at the centre (gravity) change it.
    """
    contact = wall_contact(sim, traj)
    p = sim.particles
    mass, radius = float(p.mass[0]), float(p.radius[0])
    inertia = INERTIA_FACTOR[sim.dimension] * mass * radius * radius
    c_r = contact.lever_arm
    spin = np.cross(traj.omega[:, :, 0], contact.normal)[:, axis]
    return (mass * c_r * traj.v[:, axis, 0] + inertia * spin) / (mass * c_r + inertia / c_r)


def slip_end(sim: Simulation, traj: Trajectory, *, axis: int = 0) -> float | None:
    """Time in s at which the contact point first stops slipping along ``axis``.

    The first zero crossing of the slip velocity ``v - c_r omega x n`` (see
    :class:`WallContact`), linearly interpolated between recorded rows; 0.0 when the
    run starts without slip, None when it never stops slipping.
    """
    s = wall_contact(sim, traj).slip_velocity[:, axis]
    sign = np.sign(s[0])
    if sign == 0:
        return 0.0
    past = np.flatnonzero(sign * s <= 0.0)
    if past.size == 0:
        return None
    k = int(past[0])
    frac = s[k - 1] / (s[k - 1] - s[k])
    return float(traj.t[k - 1] + frac * (traj.t[k] - traj.t[k - 1]))


# ---------------------------------------------------------------------- analytic
def rolling_deceleration(rmu: float, radius: float, overlap: float = 0.0, g: float = G, *,
                         dimension: int = 3) -> float:
    """Exact rigid-body deceleration of rolling at full mobilisation, m/s^2.

    ``rmu R g c_r / (c_I R^2 + c_r^2)`` with ``c_r = R - overlap/2`` and ``c_I`` = 0.4
    (sphere) or 0.5 (disc): the cap ``rmu R |Fn|`` with ``|Fn| = m g`` at rest in the
    normal direction, the tangential force at the lever arm ``c_r``, no slip. With
    ``g -> g cos theta`` it is the retarding part on an incline.
    """
    c_i = INERTIA_FACTOR[dimension]
    c_r = radius - 0.5 * overlap
    return rmu * radius * g * c_r / (c_i * radius * radius + c_r * c_r)


def deceleration_estimate(rmu: float, g: float = G, *, dimension: int = 3) -> float:
    """``rmu g / (1 + c_I)``: ``(5/7) rmu g`` for spheres, ``(2/3) rmu g`` for discs."""
    return rmu * g / (1.0 + INERTIA_FACTOR[dimension])


def stopping_distance_estimate(v0: float, rmu: float, g: float = G, *,
                               dimension: int = 3) -> float:
    """``(1 + c_I) v0^2 / (2 rmu g)``: ``0.7 v0^2 / (rmu g)`` for spheres, in m."""
    return 0.5 * (1.0 + INERTIA_FACTOR[dimension]) * v0 * v0 / (rmu * g)


def slip_end_time_estimate(v0: float, mu: float, rmu: float, g: float = G, *,
                           dimension: int = 3) -> float:
    """Time in s a sliding start (``omega = 0``) takes to roll.

    ``v0 / (g (mu + (mu - rmu) / c_I))``: ``v0 / (g (3.5 mu - 2.5 rmu))`` for spheres.
    Sliding friction ``mu m g`` slows the centre and, against the capped rolling torque
    ``rmu R m g``, spins the sphere up until ``v = omega R``.
    """
    c_i = INERTIA_FACTOR[dimension]
    return v0 / (g * (mu + (mu - rmu) / c_i))


def incline_acceleration(theta: float, rmu: float, radius: float, overlap: float = 0.0,
                         g: float = G, *, dimension: int = 3) -> float:
    """Exact rigid-body acceleration down an incline at full rolling mobilisation, m/s^2.

    ``g sin(theta) c_r^2 / (c_I R^2 + c_r^2)`` minus :func:`rolling_deceleration` with the
    normal load ``g cos(theta)``: the angular momentum about the contact point (lever arm
    ``c_r = R - overlap/2``) changes by the moment of gravity along the slope and by the cap
    ``rmu R m g cos(theta)``; no slip. About ``g (sin(theta) - rmu cos(theta)) / (1 + c_I)``
    (``/ 1.4`` for spheres) when ``overlap << R``; negative below ``tan(theta) = rmu R /
    c_r``, where a sphere that rolls decelerates (one at rest stays at rest).

    Parameters
    ----------
    theta : float
        Incline angle in rad.
    rmu, radius, overlap, g, dimension : see :func:`rolling_deceleration`.
    """
    c_i = INERTIA_FACTOR[dimension]
    c_r = radius - 0.5 * overlap
    return (g * math.sin(theta) * c_r * c_r / (c_i * radius * radius + c_r * c_r)
            - rolling_deceleration(rmu, radius, overlap, g * math.cos(theta),
                                   dimension=dimension))


@dataclass(frozen=True)
class BedStatistics:
    """Bulk measures of a settled bed of spheres.

    Attributes
    ----------
    height : float
        Mean of the ``top`` highest sphere tops ``z + R``, in m.
    solid_fraction : float
        Sphere volume over ``area * height``.
    coordination : float
        Touching sphere pairs per sphere, ``2 * pairs / n`` (wall contacts not counted;
        LIGGGHTS ``compute contact/atom`` averaged).
    """

    height: float
    solid_fraction: float
    coordination: float


def bed_statistics(x: np.ndarray, radius: np.ndarray, *, area: float,
                   top: int = 25) -> BedStatistics:
    """Height, solid fraction and coordination of spheres settled on a floor at ``z = 0``.

    Parameters
    ----------
    x : ndarray, shape (3, n)
        Sphere centres in m.
    radius : ndarray, shape (n,)
        Radii in m.
    area : float
        Horizontal cross-section of the container in m^2.
    top : int, default 25
        How many of the highest spheres define the height.

    Returns
    -------
    BedStatistics
    """
    from epsd3.dem.neighbors import find_pairs  # the broad phase (the scenes need it nowhere else)

    x = np.asarray(x, dtype=np.float64)
    radius = np.asarray(radius, dtype=np.float64)
    if x.ndim != 2 or x.shape[0] != 3 or radius.shape != (x.shape[1],):
        raise InputError("`x` must have shape (3, n) and `radius` shape (n,)")
    if not area > 0:
        raise InputError(f"`area` must be positive, got {area!r}")
    if not 1 <= top <= radius.size:
        raise InputError(f"`top` must be in [1, {radius.size}] (the number of spheres), "
                         f"got {top!r}")
    height = float(np.sort(x[2] + radius)[-top:].mean())
    solid = float((4.0 / 3.0 * np.pi * radius**3).sum())
    i, j = find_pairs(x, radius, 0.0)
    d = x[:, i] - x[:, j]
    touching = np.einsum("ij,ij->j", d, d) < (radius[i] + radius[j]) ** 2
    return BedStatistics(height, solid / (area * height),
                         2.0 * int(touching.sum()) / radius.size)
