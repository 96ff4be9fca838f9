"""The analytic values a trade-off ladder compares with: a sphere rolling to rest on a plane."""

from __future__ import annotations

import numpy as np

from epsd3.analysis.analytic import rolling_deceleration
from epsd3.dem.fixes import Gravity
from epsd3.dem.particles import INERTIA_FACTOR
from epsd3.dem.simulation import Simulation
from epsd3.dem.walls import PlaneWall

__all__ = ["MOBILISED_AT_RMU_FN_R", "rolling_sphere_analytic"]

#: The rolling models whose torque at full mobilisation is ``rmu R_r`` times the normal force,
#: so that a rigid sphere rolls to rest at :func:`~epsd3.analysis.analytic.rolling_deceleration`:
#: epsd3, epsd and epsd2 cap their spring at ``rmu |Fn| R_r``, cdt applies ``rmu kn delta R_r``,
#: the elastic part of ``Fn``, which equals it in steady rolling (``vn = 0``).
MOBILISED_AT_RMU_FN_R = ("epsd3", "epsd", "epsd2", "cdt")


def rolling_sphere_analytic(sim: Simulation) -> dict[str, float] | None:
    """Exact rigid-body values of a sphere rolling to rest on a plane, if ``sim`` is one.

    The scene must be one particle touching one plane wall at rest (a
    :class:`~epsd3.dem.walls.PlaneWall`, primitive or general: the contact normal and the
    overlap are those of its declared geometry, ``centre_offset`` and ``gap``), with gravity
    normal to the wall and towards it as the only other fix, a rolling model of
    :data:`MOBILISED_AT_RMU_FN_R`, a velocity along the wall and an angular velocity about the
    rolling axis with a slip ``|v - c_r omega x n|`` below 1 % of ``|v|``.

    Returns
    -------
    dict or None
        ``{"stop": distance (m), "stop_time": s, "omega": 0.0}``: with the rolling torque at
        its cap ``rmu R m g`` the rolling velocity ``u = (m c_r v + I (omega x n)) / (m c_r +
        I / c_r)`` (the angular momentum about the contact point over that of rolling; the
        tangential force has no moment about it) falls at
        :func:`~epsd3.analysis.analytic.rolling_deceleration` ``a``, so the sphere stops after
        ``u0^2 / (2 a)`` (``0.7 v0^2 / (rmu g)`` for ``delta << R``). None for any other scene.
    """
    p = sim.particles
    gravities = [f for f in sim.fixes if isinstance(f, Gravity)]
    others = [f for f in sim.fixes if f.hook != "wall" and not isinstance(f, Gravity)]
    if (p.n != 1 or len(sim.walls) != 1 or others or len(gravities) != 1
            or sim.model.rolling not in MOBILISED_AT_RMU_FN_R or sim.walls[0].shear is not None
            or gravities[0].group not in (None, (0,)) or 0 not in sim.group):
        return None
    wall = sim.walls[0]
    if not isinstance(wall, PlaneWall):  # the rigid-body solution is one of a flat wall
        return None
    # the contact geometry the wall declares: the normal towards the centre, the overlap
    arm = wall.centre_offset(p.x, np.zeros(1, dtype=np.int64))[:, 0]
    distance = float(np.sqrt(arm @ arm))
    if not distance > 0:  # the centre in the plane: no side to roll on
        return None
    n = arm / distance
    overlap = -float(wall.gap(p.x, p.radius)[0])
    g = np.asarray(gravities[0].acceleration, dtype=np.float64)
    g_n = float(g @ n)
    radius, mass = float(p.radius[0]), float(p.mass[0])
    v, w = p.v[:, 0], p.omega[:, 0]
    speed = float(np.sqrt(v @ v))
    if not (g_n < 0 and np.allclose(g, g_n * n, rtol=0, atol=1e-12 * abs(g_n))
            and overlap > 0 and speed > 0 and abs(float(v @ n)) <= 1e-9 * speed):
        return None
    c_r = radius - 0.5 * overlap
    spin = np.cross(w, n)
    if float(np.sqrt(((v - c_r * spin) ** 2).sum())) > 0.01 * speed:
        return None
    e = v / speed
    if abs(float(w @ n)) > 1e-9 * max(float(np.sqrt(w @ w)), 1.0):
        return None
    inertia = INERTIA_FACTOR[sim.dimension] * mass * radius * radius
    u0 = (mass * c_r * speed + inertia * float(spin @ e)) / (mass * c_r + inertia / c_r)
    ti, tw = int(p.type[0]), wall.material_type
    rmu = float(sim.tables.rmu[ti, tw])
    if not rmu > 0 or not u0 > 0:
        return None
    a = rolling_deceleration(rmu, radius, overlap, -g_n, dimension=sim.dimension)
    return {"stop": u0 * u0 / (2.0 * a), "stop_time": u0 / a, "omega": 0.0}

