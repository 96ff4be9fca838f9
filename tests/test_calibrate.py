"""epsd3.analysis.calibrate: a known rmu recovered from a synthetic target, and refusals.

The target is the stopping distance of a run at a known rmu (the rolling sphere at dt =
1e-4 s, a few hundred steps); the calibration must find that rmu again from a sweep that
does not contain it.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from epsd3.analysis.calibrate import Calibration, calibrate
from epsd3.analysis.scenes import rolling_sphere
from epsd3.analysis.sweep import sweep
from epsd3.errors import InputError

SCENE = functools.partial(rolling_sphere, v0=0.05, dt=1e-4)
STEPS = 600  # the sphere stops after at most 476 steps for rmu >= 0.15
BOUNDS = {"rmu": (0.15, 0.5)}
TRUE = 0.237  # not a point of the 9-point sweep over BOUNDS


def _observe(point: dict, names: list[str]) -> dict[str, float]:
    table = sweep(SCENE, [point], names, steps=STEPS)
    return {n: float(table[n][0]) for n in names}


@pytest.fixture(scope="module")
def target() -> float:
    return _observe({"rmu": TRUE}, ["stopping_distance"])["stopping_distance"]


@pytest.fixture(scope="module")
def refined(target: float) -> Calibration:
    return calibrate(SCENE, {"stopping_distance": (target, 0.01 * target)}, BOUNDS,
                     steps=STEPS)


def test_recovers_a_known_rmu(refined: Calibration, target: float) -> None:
    # the goal is 1 %; Brent's method on direct runs reaches its tolerance xtol
    # (1e-6 of the bounds), far inside it
    assert abs(refined.value - TRUE) <= 0.01 * TRUE
    assert abs(refined.value - TRUE) <= refined.numerical["rmu"] + 1e-12
    assert refined.method == "pchip+brentq" and 1 <= refined.runs <= 12
    assert len(refined.sweep) == 9
    assert refined.achieved["stopping_distance"] == pytest.approx(target, rel=1e-5)


def test_uncertainty_is_the_target_over_the_slope(refined: Calibration,
                                                  target: float) -> None:
    # the slope of the sweep's interpolant against a central difference of direct runs;
    # the 1/rmu-like curve on a 9-point PCHIP has a slope error of about 1 % here, so 3 %
    h = 0.01
    up, down = (_observe({"rmu": TRUE + s}, ["stopping_distance"])["stopping_distance"]
                for s in (h, -h))
    slope = (up - down) / (2 * h)
    assert refined.from_target["rmu"] == pytest.approx(0.01 * target / abs(slope), rel=0.03)
    assert refined.uncertainty == pytest.approx(np.hypot(refined.from_target["rmu"],
                                                         refined.numerical["rmu"]))


def test_the_sweep_alone_is_within_its_interpolation_error(target: float,
                                                           refined: Calibration) -> None:
    coarse = calibrate(SCENE, {"stopping_distance": target}, BOUNDS, steps=STEPS,
                       refine=False)
    assert coarse.runs == 0 and coarse.method == "pchip"
    assert abs(coarse.value - TRUE) <= 0.01 * TRUE
    # the estimate (PCHIP root against the linear one) bounds the actual error here
    assert abs(coarse.value - TRUE) <= coarse.numerical["rmu"]
    assert coarse.from_target["rmu"] == 0.0
    assert refined.interpolation_error["rmu"] == pytest.approx(abs(coarse.value
                                                                   - refined.value))


@pytest.mark.slow
def test_two_parameters_by_least_squares() -> None:
    # rmu and v0 from a stopping distance (~ v0^2 / rmu) and time (~ v0 / rmu): one answer
    scene = functools.partial(rolling_sphere, dt=1e-4)
    names = ["stopping_distance", "stopping_time"]
    truth = {"rmu": 0.3, "v0": 0.045}
    t = sweep(scene, [truth], names, steps=STEPS)
    fit = calibrate(scene, {n: float(t[n][0]) for n in names},
                    {"rmu": (0.2, 0.45), "v0": (0.03, 0.06)}, steps=STEPS, points=3)
    assert fit.method == "least_squares"
    for name, value in truth.items():
        assert fit.values[name] == pytest.approx(value, rel=0.01)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"targets": {"stopping_distance": 1.0}}, "outside the sweep's range"),
    ({"targets": {}}, "non-empty mapping"),
    ({"targets": {"stopping_distance": (1e-3, -1.0)}}, "uncertainty >= 0"),
    ({"parameters": {"rmu": (0.5, 0.15)}}, "low < high"),
    ({"parameters": {}}, "names nothing"),
    ({"parameters": {"rmu": (0.15, 0.5), "eta_r": (0.1, 0.5)}}, "at least as many targets"),
    ({"points": 2}, "`points`"),
    ({"xtol": 0.0}, "`xtol`"),
    ({"targets": {"stop": 1e-3}}, "unknown built-in 'stop'"),
])
def test_refusals(kwargs: dict, message: str) -> None:
    args = {"targets": {"stopping_distance": 5e-4}, "parameters": BOUNDS, **kwargs}
    with pytest.raises(InputError, match=message):
        calibrate(SCENE, args["targets"], args["parameters"], steps=STEPS,
                  points=kwargs.get("points", 3), xtol=kwargs.get("xtol", 1e-6))


def test_one_parameter_reads_value_several_do_not(refined: Calibration) -> None:
    many = Calibration({"a": 1.0, "b": 2.0}, {}, {}, {}, {}, {}, refined.sweep, 0,
                       "least_squares")
    with pytest.raises(AttributeError, match="2 parameters"):
        many.value  # noqa: B018
