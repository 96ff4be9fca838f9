"""The moment-rotation loop of epsd3 against its exact and discrete solutions."""

from __future__ import annotations

import numpy as np
import pytest

from epsd3.analysis.hysteresis import dissipation_per_cycle, hysteresis_loop, stiffness_and_cap
from epsd3.errors import InputError

K_R, M_MAX = stiffness_and_cap(rmu=0.1, k_fac=2.25, kn=1e4, fn=1.0, radius=0.01)
THETA_Y = M_MAX / K_R


def test_stiffness_and_cap() -> None:
    assert pytest.approx(2.25 * 1e4 * 0.1**2 * 0.01**2, rel=1e-15) == K_R
    assert pytest.approx(0.1 * 0.01 * 1.0, rel=1e-15) == M_MAX


def test_elastic_loop_dissipates_exactly_the_discrete_spring_energy() -> None:
    """Below the cap the incremental spring is M_n = k_r theta_n with
    theta_n = theta_(n-1) + w_n dt, so sum M w dt over a closed cycle is
    exactly (k_r / 2) sum (w_n dt)^2: the method's own O(dt) dissipation.
    Round-off bound: 2000 terms of size k_r theta0 w dt, cancelling to ~1e-3
    of each, so 1e-9 relative is far above float64 noise and far below any
    modelling error."""
    steps = 2000
    loop = hysteresis_loop([0.5 * THETA_Y], steps_per_cycle=steps)
    rate = loop.amplitude[0] * (2 * np.pi / 0.01) * np.cos(2 * np.pi * loop.t[-steps:] / 0.01)
    discrete = 0.5 * K_R * np.sum((rate * 0.01 / steps) ** 2)
    assert loop.dissipated[0] == pytest.approx(discrete, rel=1e-9)
    assert np.abs(loop.torque).max() < M_MAX  # never mobilised


def test_plastic_loops_converge_to_the_parallelogram_at_first_order() -> None:
    """E/E_exact - 1 is O(dt): positive (the scheme dissipates), below 10 dt/T
    (measured: 2.2 to 7.9 dt/T for these amplitudes), and halving dt halves it
    (ratio 2 +- 5 %)."""
    amps = np.array([1.5, 2.0, 3.0, 5.0]) * THETA_Y
    exact = dissipation_per_cycle(amps, K_R, M_MAX)
    err = {}
    for steps in (1000, 2000):
        loop = hysteresis_loop(amps, steps_per_cycle=steps)
        err[steps] = loop.dissipated / exact - 1
        assert np.all(err[steps] > 0)
        assert np.all(err[steps] < 10.0 / steps)
        assert np.allclose(np.abs(loop.torque).max(axis=0), M_MAX, rtol=1e-12)
    np.testing.assert_allclose(err[1000] / err[2000], 2.0, rtol=0.05)


def test_damping_adds_dissipation_below_the_cap() -> None:
    undamped = hysteresis_loop([2 * THETA_Y], steps_per_cycle=500)
    damped = hysteresis_loop([2 * THETA_Y], eta_r=0.5, steps_per_cycle=500)
    assert damped.dissipated[0] > undamped.dissipated[0]


def test_invalid_arguments() -> None:
    with pytest.raises(InputError, match="`amplitude`"):
        hysteresis_loop([-1.0])
    with pytest.raises(InputError, match="`steps_per_cycle`"):
        hysteresis_loop([1.0], steps_per_cycle=2)
