"""Closed-form results of the rolling benchmarks of Ai et al. (2011).

:func:`rolling_deceleration` and :func:`incline_acceleration` are exact for a rigid sphere
(or disc) at full rolling mobilisation; the ``*_estimate`` functions are their limits for
``delta << R``. They are what the scenes of :mod:`epsd3.analysis.scenes` are compared with.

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

from epsd3.analysis.scenes import G
from epsd3.dem.particles import INERTIA_FACTOR

__all__ = [
    "deceleration_estimate",
    "incline_acceleration",
    "rolling_deceleration",
    "slip_end_time_estimate",
    "stopping_distance_estimate",
]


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
