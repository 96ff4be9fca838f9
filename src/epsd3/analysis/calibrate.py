"""Calibration: the parameters (rmu, eta_r, ...) whose run matches measured targets.

:func:`calibrate` starts from a coarse :func:`~epsd3.analysis.sweep.sweep` over the given
bounds (one ensemble), then:

- **one parameter, one target** (e.g. rmu from a stopping distance): the sweep's points
  bracket the target (exactly one sign change of ``observable - target`` between
  neighbouring points, else the bounds are refused); a monotone cubic interpolant (PCHIP)
  of the sweep gives a first root and the local slope; with ``refine=True`` (default)
  Brent's method on direct runs (:func:`scipy.optimize.brentq`, one lone run per
  evaluation, the sweep's two bracketing points reused) finds the root to ``xtol``.
- **several parameters** (e.g. rmu and eta_r from a stopping distance and a rest
  oscillation): the best grid point starts :func:`scipy.optimize.least_squares` (dogbox,
  a finite-difference Jacobian of relative step :data:`DIFF_STEP`) on direct runs within
  the bounds, on the residuals ``(observable - target) / scale`` (``scale`` the
  target's uncertainty, or its magnitude when it has none).

The uncertainty of each value (:class:`Calibration`) is stated in two parts, added in
quadrature:

- from the target: one parameter, ``sigma_target / |slope|`` with the slope of the
  interpolant at the root (the linearised propagation of the target's uncertainty);
  several, the square root of the diagonal of ``(J^T J)^-1`` of the scaled residuals at the
  solution (zero for targets given without uncertainty);
- numerical: with ``refine``, the root finder's tolerance ``xtol``; without, the
  interpolation error, estimated as the distance between the roots of the PCHIP and of the
  linear interpolant of the same bracket (two interpolants of different order).

``interpolation_error`` also reports, after a refinement, how far the root of the sweep's
interpolant alone was from the direct root: what a calibration from the sweep alone would
have been off by.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.interpolate import PchipInterpolator
from scipy.optimize import brentq, least_squares

from epsd3.analysis.sweep import SweepTable, sweep
from epsd3.analysis.sweep.observable import observable_specs
from epsd3.dem.simulation import Simulation
from epsd3.errors import InputError

__all__ = ["DIFF_STEP", "Calibration", "calibrate"]

#: Relative step of the finite-difference Jacobian of :func:`scipy.optimize.least_squares`:
#: observables read from recorded steps (a stop interpolated between two rows, a maximum
#: over rows) change in steps of the time step's size, far above float64 round-off, so the
#: default step (~1.5e-8) would see that staircase instead of the slope.
DIFF_STEP = 1e-3


@dataclass(frozen=True)
class Calibration:
    """The calibrated parameters, their uncertainties and how they were found.

    Attributes
    ----------
    values : dict
        Parameter -> calibrated value.
    uncertainties : dict
        Parameter -> its uncertainty (``hypot`` of the two parts below).
    from_target, numerical : dict
        Parameter -> the part from the targets' uncertainties and the numerical part (see
        the module docstring).
    interpolation_error : dict
        Parameter -> distance between the sweep interpolant's root and the result (one
        parameter; NaN for several).
    achieved : dict
        Target -> the observable at the result (from its last direct run, or the
        interpolant without refinement).
    sweep : SweepTable
        The coarse sweep.
    runs : int
        Direct runs after the sweep.
    method : str
        ``"pchip"``, ``"pchip+brentq"`` or ``"least_squares"``.
    """

    values: dict[str, float]
    uncertainties: dict[str, float]
    from_target: dict[str, float]
    numerical: dict[str, float]
    interpolation_error: dict[str, float]
    achieved: dict[str, float]
    sweep: SweepTable
    runs: int
    method: str

    @property
    def value(self) -> float:
        """The value of a one-parameter calibration."""
        return self._single(self.values)

    @property
    def uncertainty(self) -> float:
        """The uncertainty of a one-parameter calibration."""
        return self._single(self.uncertainties)

    @staticmethod
    def _single(values: dict[str, float]) -> float:
        if len(values) != 1:
            raise AttributeError(f"the calibration has {len(values)} parameters: read "
                                 "`values` and `uncertainties`")
        return next(iter(values.values()))


def calibrate(
    scene: Callable[..., Simulation] | str | os.PathLike[str],
    targets: Mapping[str, float | tuple[float, float]],
    parameters: Mapping[str, tuple[float, float]],
    *,
    observables: Mapping[str, Callable | str] | None = None,
    steps: int | None = None,
    record_every: int = 1,
    points: int = 9,
    refine: bool = True,
    xtol: float = 1e-6,
    executor: Any = None,
    path: str | os.PathLike[str] | None = None,
) -> Calibration:
    """Find the parameters whose run gives the targets (see the module docstring).

    Parameters
    ----------
    scene : callable or path-like
        As :func:`~epsd3.analysis.sweep.sweep` (a :func:`functools.partial` holds the
        other parameters fixed).
    targets : mapping
        Observable name -> measured value, or ``(value, standard uncertainty)``.
    parameters : mapping
        Parameter -> ``(low, high)`` bounds of the search (and of the sweep).
    observables : mapping, optional
        Name -> callable or built-in of every target that is not itself a built-in name
        (:mod:`epsd3.analysis.sweep.observable`).
    steps, record_every : int
        Of each run, as :func:`~epsd3.analysis.sweep.sweep`.
    points : int, default 9
        Sweep points per parameter, evenly spread over its bounds.
    refine : bool, default True
        Refine on direct runs (for several parameters always).
    xtol : float, default 1e-6
        Tolerance of the refinement, relative to the bounds' magnitude.
    executor, path : optional
        Of the coarse sweep (:func:`~epsd3.analysis.sweep.sweep`).

    Returns
    -------
    Calibration

    Raises
    ------
    InputError
        For bad targets or bounds, fewer targets than parameters, or a target the sweep
        does not bracket exactly once (one parameter), with the sweep's range.
    """
    goal, sigma = _targets(targets)
    specs = dict(observable_specs({n: (observables or {}).get(n, n) for n in goal}))
    if not parameters:
        raise InputError("`parameters` names nothing to calibrate")
    bounds = {}
    for name, pair in parameters.items():
        lo, hi = (float(v) for v in pair)
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise InputError(f"`parameters[{name!r}]` must be finite bounds (low, high) with "
                             f"low < high, got {pair!r}")
        bounds[name] = (lo, hi)
    if len(goal) < len(bounds):
        raise InputError(f"{len(bounds)} parameters need at least as many targets, got "
                         f"{len(goal)}")
    if not (isinstance(points, int) and points >= 3):
        raise InputError(f"`points` must be an int >= 3, got {points!r}")
    if not 0 < xtol < 1:
        raise InputError(f"`xtol` must be in (0, 1), got {xtol!r}")
    grid = {n: np.linspace(lo, hi, points) for n, (lo, hi) in bounds.items()}
    table = sweep(scene, grid, specs, steps=steps, record_every=record_every,
                  executor=executor, path=path)
    runner = _DirectRuns(scene, specs, steps, record_every)
    if len(bounds) == 1 and len(goal) == 1:
        return _one(table, runner, next(iter(bounds)), next(iter(goal.items())),
                    next(iter(sigma.values())), refine, xtol)
    return _several(table, runner, bounds, goal, sigma, xtol)


def _targets(targets: Mapping[str, float | tuple[float, float]]
             ) -> tuple[dict[str, float], dict[str, float]]:
    if not isinstance(targets, Mapping) or not targets:
        raise InputError("`targets` must be a non-empty mapping of observable -> value or "
                         "(value, uncertainty)")
    goal, sigma = {}, {}
    for name, t in targets.items():
        value, err = (t if isinstance(t, tuple) else (t, 0.0))
        value, err = float(value), float(err)
        if not (math.isfinite(value) and math.isfinite(err) and err >= 0):
            raise InputError(f"`targets[{name!r}]` must be a finite value and an uncertainty "
                             f">= 0, got {t!r}")
        goal[name], sigma[name] = value, err
    return goal, sigma


class _DirectRuns:
    """One lone run per evaluation, counted; its observables by name."""

    def __init__(self, scene: Any, specs: dict, steps: int | None, every: int) -> None:
        self.scene, self.specs, self.steps, self.every = scene, specs, steps, every
        self.runs = 0

    def __call__(self, point: Mapping[str, float]) -> dict[str, float]:
        self.runs += 1
        table = sweep(self.scene, [dict(point)], self.specs, steps=self.steps,
                      record_every=self.every)
        return {name: float(table[name][0]) for name in self.specs}


def _one(table: SweepTable, run: _DirectRuns, name: str, target: tuple[str, float],
         sigma: float, refine: bool, xtol: float) -> Calibration:
    key, goal = target
    x, y = table[name], table[key]
    ok = np.isfinite(y)
    s = y - goal
    brackets = [(k, k + 1) for k in range(x.size - 1)
                if ok[k] and ok[k + 1] and s[k] * s[k + 1] <= 0 and not (s[k] == s[k + 1] == 0)]
    if len(brackets) != 1:
        lo_y, hi_y = (np.nanmin(y), np.nanmax(y)) if ok.any() else (math.nan, math.nan)
        where = ("outside the sweep's range" if not brackets else
                 f"bracketed {len(brackets)} times (between {name} = "
                 + ", ".join(f"{x[a]:.6g}..{x[b]:.6g}" for a, b in brackets) + ")")
        raise InputError(f"the target {key} = {goal!r} is {where}: {key} is {lo_y:.6g} .. "
                         f"{hi_y:.6g} over {name} in [{x[0]:.6g}, {x[-1]:.6g}]; choose bounds "
                         "around exactly one crossing")
    a, b = brackets[0]
    curve = PchipInterpolator(x[ok], y[ok])
    x_pchip = float(brentq(lambda v: float(curve(v)) - goal, x[a], x[b]))
    x_linear = float(x[a] + s[a] / (s[a] - s[b]) * (x[b] - x[a]))
    slope = float(curve.derivative()(x_pchip))
    part_target = sigma / abs(slope) if sigma > 0 else 0.0
    if not refine:
        err = abs(x_pchip - x_linear)
        return Calibration({name: x_pchip}, {name: math.hypot(part_target, err)},
                           {name: part_target}, {name: err}, {name: err}, {key: goal}, table,
                           0, "pchip")
    known = {float(x[a]): float(s[a]), float(x[b]): float(s[b])}
    tol = float(xtol * max(abs(x[a]), abs(x[b])))

    def f(v: float) -> float:
        if v not in known:
            known[v] = run({name: v})[key] - goal
        return known[v]

    root = float(brentq(f, x[a], x[b], xtol=tol))
    achieved = goal + known[root] if root in known else math.nan
    return Calibration({name: root}, {name: math.hypot(part_target, tol)},
                       {name: part_target}, {name: tol}, {name: abs(x_pchip - root)},
                       {key: achieved}, table, run.runs, "pchip+brentq")


def _several(table: SweepTable, run: _DirectRuns, bounds: dict[str, tuple[float, float]],
             goal: dict[str, float], sigma: dict[str, float], xtol: float) -> Calibration:
    names = list(bounds)
    scale = np.array([sigma[k] if sigma[k] > 0 else (abs(goal[k]) or 1.0) for k in goal])
    want = np.array(list(goal.values()))
    got = np.column_stack([table[k] for k in goal])
    res = np.linalg.norm((got - want) / scale, axis=1)
    res[~np.isfinite(res)] = np.inf
    best = int(np.argmin(res))
    if not np.isfinite(res[best]):
        raise InputError("no point of the sweep gives every target a finite value: widen or "
                         "move the bounds")
    start = np.array([table[n][best] for n in names])

    def residuals(p: np.ndarray) -> np.ndarray:
        values = run(dict(zip(names, (float(v) for v in p), strict=True)))
        return (np.array([values[k] for k in goal]) - want) / scale

    lo = np.array([bounds[n][0] for n in names])
    hi = np.array([bounds[n][1] for n in names])
    # dogbox: the trust region of the default "trf" stalled short of the answer on the
    # kinks of such observables (a stop interpolated between recorded rows)
    fit = least_squares(residuals, start, bounds=(lo, hi), xtol=xtol, x_scale=hi - lo,
                        diff_step=DIFF_STEP, method="dogbox")
    jac = fit.jac
    with np.errstate(all="ignore"):
        try:
            cov = np.linalg.inv(jac.T @ jac)
        except np.linalg.LinAlgError:
            cov = np.full((len(names), len(names)), np.inf)
    has_sigma = all(sigma[k] > 0 for k in goal)
    part_target = {n: float(np.sqrt(abs(cov[i, i]))) if has_sigma else 0.0
                   for i, n in enumerate(names)}
    numerical = {n: float(xtol * max(abs(lo[i]), abs(hi[i]))) for i, n in enumerate(names)}
    values = {n: float(v) for n, v in zip(names, fit.x, strict=True)}
    achieved = dict(zip(goal, (float(v) for v in fit.fun * scale + want), strict=True))
    return Calibration(values, {n: math.hypot(part_target[n], numerical[n]) for n in names},
                       part_target, numerical, dict.fromkeys(names, math.nan), achieved,
                       table, run.runs, "least_squares")
