"""Measurements of a recorded run: the wall contact, the stop, the mobilised phase, a bed, a heap.

:func:`wall_contact` reconstructs the wall contact of a one-sphere scene (from
:mod:`epsd3.analysis.scenes`) at every recorded step; :func:`stopping`,
:func:`mobilised_phase`, :func:`rolling_velocity` and :func:`slip_end` read the motion from
it; :func:`bed_statistics` measures a settled bed of spheres (its contacts:
:func:`touching_pairs`), :func:`heap` the slope of
a collapsed one against a wall and :func:`repose_angle` the angle of a conical heap.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from epsd3.dem.fixes import AddForce, Gravity
from epsd3.dem.particles import INERTIA_FACTOR
from epsd3.dem.simulation import Simulation, Trajectory
from epsd3.errors import InputError

__all__ = [
    "BedStatistics",
    "Heap",
    "MobilisedPhase",
    "Repose",
    "Stop",
    "WallContact",
    "bed_statistics",
    "heap",
    "mobilised_phase",
    "repose_angle",
    "rolling_velocity",
    "slip_end",
    "stopping",
    "touching_pairs",
    "wall_contact",
]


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
        Mean overlap in m over the window (for
        :func:`~epsd3.analysis.analytic.rolling_deceleration`).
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
    return BedStatistics(height, solid / (area * height),
                         2.0 * touching_pairs(x, radius)[0].size / radius.size)


def touching_pairs(x: np.ndarray, radius: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The sphere pairs that overlap, ``|x_i - x_j| < R_i + R_j`` (walls not counted).

    Parameters
    ----------
    x : ndarray, shape (3, n)
        Sphere centres in m.
    radius : ndarray, shape (n,)
        Radii in m.

    Returns
    -------
    i, j : ndarray of int64, shape (m,)
        Indices ``i < j`` of the touching pairs, sorted by (i, j).
    """
    from epsd3.dem.neighbors import find_pairs  # the broad phase (needed nowhere else here)

    i, j = find_pairs(x, radius, 0.0)
    d = x[:, i] - x[:, j]
    touching = np.einsum("ij,ij->j", d, d) < (radius[i] + radius[j]) ** 2
    return i[touching], j[touching]


@dataclass(frozen=True)
class Heap:
    """The free surface of spheres heaped against a wall at ``x = x0`` on a floor ``z = 0``.

    Attributes
    ----------
    height : float
        Top of the surface profile in m (the highest column).
    angle : float
        Slope of the surface in degrees, from a least-squares line through the column
        heights of the sloping part (between 10 % and 90 % of ``height``).
    runout : float
        Distance in m from ``x0`` to the farthest sphere edge.
    columns : int
        Columns the slope was fitted over.
    """

    height: float
    angle: float
    runout: float
    columns: int


def heap(x: np.ndarray, radius: np.ndarray, *, x0: float = 0.0) -> Heap:
    """Height, surface slope and run-out of a heap (e.g. a collapsed column).

    The surface is the profile of the sphere tops ``z + R`` along x, in columns one mean
    diameter wide from ``x0``: each column's height is its highest top. The angle is that
    of the line fitted through the columns whose heights lie between 10 % and 90 % of the
    highest (the wall-side plateau and the toe layer left out); it is the angle of repose of
    a collapse test.

    Parameters
    ----------
    x : ndarray, shape (3, n)
        Sphere centres in m.
    radius : ndarray, shape (n,)
        Radii in m.
    x0 : float
        Position of the wall the heap leans on, in m.

    Returns
    -------
    Heap

    Raises
    ------
    InputError
        For mismatched shapes, or a profile with fewer than two sloping columns (no slope
        to fit: the spheres are still a column, or spread to a single layer).
    """
    x = np.asarray(x, dtype=np.float64)
    radius = np.asarray(radius, dtype=np.float64)
    if x.ndim != 2 or x.shape[0] != 3 or radius.shape != (x.shape[1],) or not radius.size:
        raise InputError("`x` must have shape (3, n) and `radius` shape (n,), n >= 1")
    width = 2.0 * float(radius.mean())
    column = np.floor((x[0] - x0) / width).astype(np.int64).clip(0)
    tops = np.full(int(column.max()) + 1, np.nan)
    np.fmax.at(tops, column, x[2] + radius)
    height = float(np.nanmax(tops))
    centre = x0 + (np.arange(tops.size) + 0.5) * width
    slope = np.flatnonzero((tops > 0.1 * height) & (tops < 0.9 * height))
    if slope.size < 2:
        raise InputError(f"the heap has {slope.size} sloping column(s) of width {width:.3g} m "
                         "(between 10 % and 90 % of its height): no slope to fit; run the "
                         "collapse longer or with more spheres")
    fit = np.polyfit(centre[slope], tops[slope], 1)
    return Heap(height, float(np.degrees(np.arctan(-fit[0]))),
                float((x[0] + radius).max() - x0), int(slope.size))


@dataclass(frozen=True)
class Repose:
    """The free surface of a conical heap and its angle of repose.

    Attributes
    ----------
    angle : float
        Angle of repose in degrees: ``atan(-b)`` of the least-squares line ``h = a + b r``
        through the surface columns of the sloping part.
    stderr : float
        Standard error of ``angle`` in degrees, from the residuals of that line (the scatter
        of the column heights about a cone; the surface's own roughness, not a seed-to-seed
        spread).
    height : float
        Top of the heap above the floor in m (the highest sphere top).
    columns : int
        Surface columns the line was fitted through.
    radius : ndarray, shape (columns,)
        Horizontal distance of those columns' highest spheres from the axis, in m.
    surface : ndarray, shape (columns,)
        Their tops above the floor, in m.
    """

    angle: float
    stderr: float
    height: float
    columns: int
    radius: NDArray[np.float64]
    surface: NDArray[np.float64]


def repose_angle(x: np.ndarray, radius: np.ndarray, *, centre: tuple[float, float] = (0.0, 0.0),
                 floor: float = 0.0, width: float | None = None,
                 band: tuple[float, float] = (0.2, 0.8)) -> Repose:
    """Angle of repose of a conical heap of spheres from a fit of its free surface.

    The plan is cut into square columns ``width`` wide (default: one mean sphere diameter),
    a grid aligned with the axes through ``centre``; the surface height of a column is the
    highest sphere top ``z + R`` in it, above ``floor``. The angle is that of the
    least-squares line of surface height against the distance of the column's highest sphere
    from the vertical axis through ``centre``, through the columns of the sloping part: those
    at the distances where a first line, fitted through the columns whose own heights lie
    between ``band[0]`` and ``band[1]`` of the heap height, lies in that band. The apex
    (rounded, or a flat top) and the toe (the ragged single layer of spheres spread over the
    floor) are left out. Selecting the final columns by distance, not by their heights,
    keeps the line untilted (a cut on the heights keeps the columns that roughness lowered
    into the band at its top and drops those it lowered out of it at its bottom: a flatter
    line); columns of equal area hold equally many surface spheres near and far from the
    axis, so their highest is equally far above the mean surface everywhere (rings or
    sectors would tilt the line).

    Parameters
    ----------
    x : ndarray, shape (3, n)
        Sphere centres in m.
    radius : ndarray, shape (n,)
        Radii in m, positive.
    centre : (float, float)
        The heap's axis (x, y) in m.
    floor : float
        Height in m that surface heights are measured from (the top of a rough floor).
    width : float, optional
        Column width in m, positive (default: the mean sphere diameter).
    band : (float, float), default (0.2, 0.8)
        Fractions of the heap height bounding the sloping part, ``0 <= band[0] < band[1] <= 1``.

    Returns
    -------
    Repose

    Raises
    ------
    InputError
        For mismatched shapes, radii that are not positive, a bad ``width`` or ``band``, or
        fewer than three surface columns in the band (no line to fit with a scatter).
    """
    x = np.asarray(x, dtype=np.float64)
    radius = np.asarray(radius, dtype=np.float64)
    if x.ndim != 2 or x.shape[0] != 3 or radius.shape != (x.shape[1],) or not radius.size:
        raise InputError("`x` must have shape (3, n) and `radius` shape (n,), n >= 1")
    if not np.all(radius > 0.0) or not np.all(np.isfinite(x)):
        raise InputError("the radii must be positive and the positions finite")
    width = 2.0 * float(radius.mean()) if width is None else width
    if not width > 0.0:
        raise InputError(f"`width` must be positive, got {width!r}")
    lo, hi = band
    if not 0.0 <= lo < hi <= 1.0:
        raise InputError(f"`band` must satisfy 0 <= band[0] < band[1] <= 1, got {band!r}")
    dx, dy = x[0] - centre[0], x[1] - centre[1]
    r = np.hypot(dx, dy)
    top = x[2] + radius - floor
    ix, iy = np.floor(dx / width).astype(np.int64), np.floor(dy / width).astype(np.int64)
    cell = (ix - ix.min()) * (int(iy.max() - iy.min()) + 1) + (iy - iy.min())
    order = np.lexsort((-top, cell))           # by column, highest first within each
    first = order[np.r_[True, cell[order][1:] != cell[order][:-1]]]  # each column's highest
    height = float(top.max())
    keep = first[(top[first] >= lo * height) & (top[first] <= hi * height)]
    slope, intercept, _ = _line(r[keep], top[keep], lo, hi)
    near, far = (hi * height - intercept) / slope, (lo * height - intercept) / slope
    keep = first[(r[first] >= near) & (r[first] <= far)]  # the band as distances
    slope, _, se = _line(r[keep], top[keep], lo, hi)
    return Repose(float(np.degrees(np.arctan(-slope))),
                  float(np.degrees(se / (1.0 + slope * slope))), height, int(keep.size),
                  r[keep], top[keep])


def _line(r: np.ndarray, h: np.ndarray, lo: float, hi: float) -> tuple[float, float, float]:
    """Least-squares ``h = a + b r`` of the surface columns: ``(b, a, standard error of b)``."""
    if r.size < 3:
        raise InputError(f"the heap has {r.size} surface column(s) between {lo:g} and {hi:g} "
                         "of its height: no slope to fit (the spheres are still a column, or "
                         "spread to one layer)")
    dr, dh = r - r.mean(), h - h.mean()
    spread = float(dr @ dr)
    slope = float(dr @ dh) / spread if spread else 0.0
    if not slope < 0.0:
        raise InputError("the surface does not fall away from the axis: no slope to fit")
    res = dh - slope * dr
    return slope, float(h.mean() - slope * r.mean()), float(np.sqrt(res @ res / (r.size - 2)
                                                                      / spread))
