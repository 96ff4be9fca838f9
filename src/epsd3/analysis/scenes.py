"""Ready-made scenes and the run that records them.

:func:`rolling_sphere` puts a sphere (a disc with ``dimension=2``) on a plane wall, rolling
without slip at ``v0`` (or sliding, with ``omega=0``); :func:`incline` tilts gravity by
``theta`` in the x-z plane on the same plane. Both start at the static equilibrium
overlap, so nothing bounces, and return a ready :class:`~epsd3.dem.simulation.Simulation`
with the model of the LIGGGHTS reference runs (``hertz tangential history
rolling_friction epsd3``, or ``hooke``). With the defaults, :func:`rolling_sphere` is the
LIGGGHTS 3.8.0 run ``epsd3.testing.reference("roll_plane_base")``, step for step.

:func:`run_until_stopped` steps a scene and records it; :mod:`epsd3.analysis.measure` reads
a recorded run and :mod:`epsd3.analysis.analytic` gives the closed-form values.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from typing import Any

import numpy as np

from epsd3.dem.fixes import Enforce2D, Gravity
from epsd3.dem.guard import Guard
from epsd3.dem.model import ContactModel
from epsd3.dem.neighbors import NeighborSettings
from epsd3.dem.particles import Particles
from epsd3.dem.simulation import Simulation, Trajectory
from epsd3.dem.walls import PlaneWall
from epsd3.errors import InputError
from epsd3.laws.normal import hooke
from epsd3.laws.rolling import LIGGGHTS_ROLLING_STIFFNESS
from epsd3.material.properties import PropertyRegistry
from epsd3.validate import finite_float

__all__ = [
    "G",
    "box_pile",
    "equilibrium_overlap",
    "incline",
    "material",
    "rolling_sphere",
    "run_until_stopped",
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
    model: ContactModel | None = None,
    energy: bool = False,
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
    model : ContactModel, optional
        The contact model of the sphere and the wall (default ``normal tangential history
        rolling_friction epsd3``); its ``normal`` replaces the ``normal`` argument. The
        material holds every table the registered models read, so any rolling model runs.
    energy : bool, default False
        Keep the energy ledger (:mod:`epsd3.dem.energy`) in ``Simulation.energy``.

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
    if model is None:
        model = ContactModel(normal=normal, tangential="history", rolling="epsd3")
    normal = model.normal
    return _scene(Gravity.liggghts(g, gravity), v0, omega, radius, density, dimension, dt,
                  model, dict(youngs_modulus=youngs_modulus, poisson_ratio=poisson_ratio,
                               restitution=restitution, mu=mu, rmu=rmu, eta_r=eta_r,
                               rolling_stiffness=rolling_stiffness,
                               characteristic_velocity=(characteristic_velocity
                                                        if normal == "hooke" else None)),
                  precision=precision, energy=energy)


def incline(theta: float, *, v0: float = 0.0, **scene: Any) -> Simulation:
    """A sphere on a ``zplane`` wall under gravity tilted by ``theta`` in the x-z plane.

    Gravity is ``g (sin theta, 0, -cos theta)`` (``fix gravity g vector sin 0 -cos``), so
    the plane slopes down towards +x. The sphere starts at rest (``v0 = 0``) at the
    static overlap under the normal load ``m g cos theta``. With ``tan theta`` below
    ``rmu R / c_r`` (about ``rmu``) it stays at rest after an elastic settling; above, it
    rolls down at :func:`~epsd3.analysis.analytic.rolling_deceleration` with the slope (about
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
           dimension: int, dt: float, model: ContactModel, props: dict, *,
           precision: str = "float64", energy: bool = False) -> Simulation:
    normal = model.normal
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
    return Simulation(particles, reg, model, dt=dt, fixes=fixes, dimension=dimension,
                      precision=precision, energy=energy)


#: The container of :func:`box_pile`: side of the square floor in m and lattice spacing.
PILE_BOX = 0.035
PILE_SPACING = 0.007


def box_pile(
    *,
    model: ContactModel | None = None,
    registry: PropertyRegistry | None = None,
    layers: int = 16,
    seed: int = 10007,
    dt: float = 1e-5,
    open_side: bool = False,
    state: Particles | None = None,
    energy: bool = False,
) -> Simulation:
    """Spheres dropped into a 35 x 35 mm box, as the LIGGGHTS reference pile.

    The construction of the reference run ``epsd3.testing.reference("pile_small_epsd3")``:
    radii uniform in [2, 3] mm, a simple cubic lattice of spacing 7 mm, 5 x 5 per layer with
    the lattice origin at half a spacing, each sphere displaced by up to 0.3 mm in x and y,
    density 2500 kg/m^3, five plane walls (floor ``z = 0`` and the four sides), gravity 9.81
    m/s^2, neighbor skin 1 mm. The random numbers are NumPy's (``default_rng(seed)``), not
    LIGGGHTS', so the packing is statistically, not bitwise, the reference one.

    Parameters
    ----------
    model : ContactModel, optional
        Default ``hertz tangential history rolling_friction epsd3``.
    registry : PropertyRegistry, optional
        Default the reference material: :func:`material` with ``youngs_modulus=5e6`` and
        ``rmu=0.3``.
    layers : int, default 16
        Lattice layers of 25 spheres (16: the 400 spheres of the reference).
    seed : int
        Seed of the radii and the displacements.
    dt : float
        Time step in s.
    open_side : bool, default False
        Leave out the wall at ``x = 35 mm``: the packing then collapses into a heap.
    state : Particles, optional
        Start from these particles (e.g. a settled pile, to collapse it) instead of the
        lattice; ``layers`` and ``seed`` are then unused.
    energy : bool, default False
        Keep the energy ledger (:mod:`epsd3.dem.energy`) in ``Simulation.energy``.

    Returns
    -------
    Simulation
    """
    if model is None:
        model = ContactModel()
    if registry is None:
        registry = material(youngs_modulus=5e6, rmu=0.3)
    if state is None:
        if not (isinstance(layers, int) and layers >= 1):
            raise InputError(f"`layers` must be an int >= 1, got {layers!r}")
        rng = np.random.default_rng(seed)
        k = np.arange(5)
        ix, iy, iz = np.meshgrid(k, k, np.arange(layers), indexing="ij")
        x = (np.stack([ix.ravel(), iy.ravel(), iz.ravel()]).astype(float) + 0.5) * PILE_SPACING
        x[:2] += rng.uniform(-3e-4, 3e-4, size=(2, x.shape[1]))
        state = Particles.spheres(x, rng.uniform(0.002, 0.003, size=x.shape[1]),
                                  density=2500.0)
    walls = [PlaneWall("xplane", 0.0, 1), PlaneWall("xplane", PILE_BOX, 1),
             PlaneWall("yplane", 0.0, 1), PlaneWall("yplane", PILE_BOX, 1),
             PlaneWall("zplane", 0.0, 1)]
    if open_side:
        del walls[1]
    return Simulation(state, registry, model, dt=dt,
                      fixes=[Gravity.liggghts(G, (0.0, 0.0, -1.0)), *walls],
                      neighbor=NeighborSettings(skin=0.001), energy=energy)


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
    relative to its initial value (the first crossing, as
    :func:`~epsd3.analysis.measure.stopping` reads it).

    Parameters
    ----------
    sim : Simulation
        A fresh scene (its :meth:`~epsd3.dem.simulation.Simulation.setup` is called here).
    max_time : float
        Simulated time limit in s.
    record_every : int
        Record every k-th step; the two steps around the stop and the last step are
        always recorded, so :func:`~epsd3.analysis.measure.stopping` interpolates over one step.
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
