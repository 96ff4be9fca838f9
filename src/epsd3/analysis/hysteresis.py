"""The epsd3 moment-rotation loop under a prescribed cyclic rolling rotation.

The smallest complete experiment with the model: one contact per amplitude,
all advanced together by one kernel call per time step, with a fixed normal
force and stiffness and a relative rotation ``theta(t) = theta0 sin(2 pi t/T)``
about an axis in the tangent plane. Without damping the spring is
elastic-perfectly plastic, so the loop is a parallelogram whose area, the
energy dissipated per cycle, is known exactly:

.. math::

    E = 4 M_{max} (\\theta_0 - \\theta_y), \\qquad \\theta_y = M_{max}/k_r
    \\qquad (\\theta_0 > \\theta_y; \\text{ else } 0),

with :math:`k_r = k_{fac} k_n \\mu_r^2 R^2` and :math:`M_{max} = \\mu_r R F_n`
(Ai et al. 2011, model C).
"""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from epsd3.errors import InputError
from epsd3.laws.rolling import ROLLING_INERTIA_FACTOR, epsd3, rolling_stiffness
from epsd3.validate import finite_float

__all__ = ["MAX_LOOP_VALUES", "HysteresisLoop", "dissipation_per_cycle", "hysteresis_loop",
           "stiffness_and_cap"]

#: Most steps times amplitudes one :func:`hysteresis_loop` records (its time, rotation and
#: torque arrays hold that many floats each: 240 MB at this limit).
MAX_LOOP_VALUES = 10**7


@dataclass(frozen=True)
class HysteresisLoop:
    """Result of :func:`hysteresis_loop`, one column per amplitude.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Time of each step in s (the half-step time at which ``w`` is taken).
    theta : ndarray, shape (n, k)
        Prescribed relative rotation in rad after each step.
    torque : ndarray, shape (n, k)
        Rolling torque ``M`` along the rotation axis in N m (dashpot included).
    amplitude : ndarray, shape (k,)
        The amplitudes theta0 in rad.
    k_r : float
        Rolling stiffness in N m/rad.
    m_max : float
        Torque at full mobilisation in N m.
    dissipated : ndarray, shape (k,)
        Energy dissipated in the last cycle, ``sum M w dt``, in J.
    """

    t: NDArray[np.float64]
    theta: NDArray[np.float64]
    torque: NDArray[np.float64]
    amplitude: NDArray[np.float64]
    k_r: float
    m_max: float
    dissipated: NDArray[np.float64]

    @property
    def theta_y(self) -> float:
        """Rotation at first full mobilisation, ``M_max / k_r``, in rad."""
        return self.m_max / self.k_r


def stiffness_and_cap(
    *, rmu: float, k_fac: float, kn: float, fn: float, radius: float
) -> tuple[float, float]:
    """Rolling stiffness ``k_r`` (N m/rad) and full-mobilisation torque ``M_max`` (N m).

    ``k_r = k_fac kn rmu^2 R^2`` (:func:`~epsd3.laws.rolling.rolling_stiffness`, the kernel's
    own) and ``M_max = |Fn| R rmu``, in LIGGGHTS' order.
    """
    return float(rolling_stiffness(k_fac, kn, rmu, radius)), abs(fn) * radius * rmu


def dissipation_per_cycle(amplitude: ArrayLike, k_r: float, m_max: float) -> NDArray[np.float64]:
    """Exact loop area of the undamped elastic-perfectly plastic spring, in J.

    Parameters
    ----------
    amplitude : array_like
        Rotation amplitudes theta0 in rad.
    k_r : float
        Rolling stiffness in N m/rad.
    m_max : float
        Torque at full mobilisation in N m.
    """
    theta0 = np.asarray(amplitude, dtype=np.float64)
    return 4.0 * m_max * np.maximum(theta0 - m_max / k_r, 0.0)


def hysteresis_loop(
    amplitude: ArrayLike,
    *,
    rmu: float = 0.1,
    eta_r: float = 0.0,
    k_fac: float = 2.25,
    kn: float = 1e4,
    fn: float = 1.0,
    radius: float = 0.01,
    mass: float = 0.0105,
    period: float = 0.01,
    steps_per_cycle: int = 2000,
    cycles: int = 2,
) -> HysteresisLoop:
    """Drive one contact per amplitude through ``cycles`` rotation cycles.

    Parameters
    ----------
    amplitude : array_like, shape (k,)
        Rotation amplitudes theta0 in rad (positive).
    rmu : float, default 0.1
        Coefficient of rolling friction.
    eta_r : float, default 0.0
        Rolling viscous damping ratio (0 gives the exact parallelogram).
    k_fac : float, default 2.25
        Stiffness prefactor ``rollingStiffness``.
    kn : float, default 1e4
        Normal stiffness in N/m, held constant.
    fn : float, default 1.0
        Normal force in N, held constant.
    radius : float, default 0.01
        Rolling radius (a sphere on a wall) in m.
    mass : float, default 0.0105
        Sphere mass in kg (enters only the dashpot, through ``I_r = 1.4 m R^2``).
    period : float, default 0.01
        Period T of the rotation in s.
    steps_per_cycle : int, default 2000
        Time steps per cycle; ``dt = period / steps_per_cycle``.
    cycles : int, default 2
        Number of cycles; the dissipation is measured over the last one.

    Returns
    -------
    HysteresisLoop

    Raises
    ------
    InputError
        For a non-positive or non-finite amplitude, ``rmu``, ``k_fac``, ``kn``, ``radius``,
        ``mass`` or ``period``, a negative or non-finite ``eta_r`` or ``fn``, fewer than 4
        steps per cycle or no cycle, or more than :data:`MAX_LOOP_VALUES` steps times
        amplitudes.
    """
    theta0 = np.atleast_1d(np.asarray(amplitude, dtype=np.float64))
    if theta0.ndim != 1 or not np.all(np.isfinite(theta0) & (theta0 > 0)):
        raise InputError("`amplitude` must be a 1-D array of positive finite rotations in rad")
    for name, value in (("rmu", rmu), ("k_fac", k_fac), ("kn", kn), ("radius", radius),
                        ("mass", mass), ("period", period)):
        finite_float(name, value, positive=True)
    if not (0 <= eta_r < math.inf and math.isfinite(fn)):
        raise InputError(f"`eta_r` must be >= 0 and `fn` finite, got {eta_r!r} and {fn!r}")
    try:
        steps_per_cycle, cycles = operator.index(steps_per_cycle), operator.index(cycles)
    except TypeError:
        raise InputError("`steps_per_cycle` and `cycles` must be integers") from None
    if steps_per_cycle < 4 or cycles < 1:
        raise InputError("`steps_per_cycle` must be >= 4 and `cycles` >= 1")
    if steps_per_cycle * cycles * theta0.size > MAX_LOOP_VALUES:
        raise InputError(f"{steps_per_cycle} steps per cycle x {cycles} cycles x "
                         f"{theta0.size} amplitudes are more than the {MAX_LOOP_VALUES:g} "
                         "torques a loop records (3 arrays of that many floats)")
    k = theta0.size
    dt = period / steps_per_cycle
    n = steps_per_cycle * cycles
    omega = 2.0 * math.pi / period

    en = np.zeros((3, k))
    en[2] = 1.0  # normal along z, rotation about y: pure rolling
    hist = np.zeros((3, k))
    out = (np.empty((3, k)), hist, np.empty(k, dtype=bool))
    i_r = ROLLING_INERTIA_FACTOR[3] * mass * radius * radius
    w = np.zeros((3, k))

    t_half = (np.arange(n) + 0.5) * dt
    torque = np.empty((n, k))
    for step in range(n):
        w[1] = theta0 * omega * math.cos(omega * t_half[step])
        res = epsd3(w, en, hist, kn, fn, radius, i_r, rmu, eta_r, k_fac=k_fac, dt=dt, out=out,
                    check_finite=False)
        torque[step] = res.torque[1]
    theta = theta0 * np.sin(omega * (np.arange(1, n + 1) * dt))[:, None]
    rate = theta0 * omega * np.cos(omega * t_half)[:, None]
    last = slice(n - steps_per_cycle, n)
    dissipated = np.sum(torque[last] * rate[last], axis=0) * dt
    k_r, m_max = stiffness_and_cap(rmu=rmu, k_fac=k_fac, kn=kn, fn=fn, radius=radius)
    return HysteresisLoop(t_half, theta, torque, theta0, k_r, m_max, dissipated)
