"""``epsd3 tradeoff``: a scene run at a ladder of time steps, measured against its cost.

:func:`tradeoff` builds every configuration of the scene (a script through
:mod:`epsd3.analysis.tradeoff.script`, or a factory), takes its critical time step from
:func:`epsd3.dem.stability.advise` and its analytic values from
:mod:`epsd3.analysis.tradeoff.analytic`, runs every time step with a
:class:`~epsd3.analysis.tradeoff.observable.Recorder` and returns the
:class:`~epsd3.analysis.tradeoff.report.Tradeoff`.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from epsd3.analysis.tradeoff.analytic import rolling_sphere_analytic
from epsd3.analysis.tradeoff.observable import (
    Observable,
    Recorder,
    final_values,
    parse_observables,
)
from epsd3.analysis.tradeoff.report import PRECISIONS, Config, Tradeoff, TradeoffRun
from epsd3.analysis.tradeoff.script import (
    execute,
    no_timestep_warning,
    prepare_commands,
    script_setup,
)
from epsd3.dem.simulation import Simulation
from epsd3.dem.stability import DEFAULT_SAFETY, advise
from epsd3.errors import InputError
from epsd3.laws.rolling import LIGGGHTS_ROLLING_STIFFNESS
from epsd3.lexer import Command, read_script
from epsd3.progress import ProgressBar

__all__ = ["MAX_TRADEOFF_STEPS", "ladder", "parse_precisions", "tradeoff"]

#: Most time steps a whole :func:`tradeoff` may take, all runs together (checked before the
#: first run: a tiny time step would otherwise run for years).
MAX_TRADEOFF_STEPS = 10**8


def ladder(dt_min: float, dt_max: float, n: int) -> list[float]:
    """``n`` time steps spread geometrically from ``dt_min`` to ``dt_max`` (both included)."""
    if n < 2 or not (0 < dt_min < dt_max and math.isfinite(dt_max)):
        raise InputError("a ladder needs n >= 2 and 0 < dt_min < dt_max (finite)")
    return [float(v) for v in np.geomspace(dt_min, dt_max, n)]


def parse_precisions(spec: str | Sequence[str]) -> tuple[str, ...]:
    """Precisions from ``"float64,float32"`` (or a sequence of such names), float64 first.

    Raises
    ------
    InputError
        For an empty list, an unknown name or a name given twice.
    """
    names = [s.strip() for s in (spec.split(",") if isinstance(spec, str) else spec)]
    names = [n for n in names if n]
    if not names:
        raise InputError("`precisions` names no precision (use float64, float32 or both)")
    for n in names:
        if n not in PRECISIONS:
            raise InputError(f"`precisions`: unknown precision {n!r} (use float64, float32 "
                             "or float64,float32)")
    if len(set(names)) != len(names):
        raise InputError("`precisions` names a precision twice")
    return tuple(p for p in PRECISIONS if p in names)


def tradeoff(
    source: str | os.PathLike[str] | Callable[..., Simulation],
    *,
    dts: Sequence[float] | None = None,
    n_ladder: int | None = None,
    dt_min: float | None = None,
    k_facs: Sequence[float] | None = None,
    rolling: Sequence[bool] | None = None,
    observables: str | Sequence[str] = "stop",
    atom: int | None = None,
    duration: float | None = None,
    safety: float = DEFAULT_SAFETY,
    progress: bool = False,
    precisions: str | Sequence[str] = ("float64",),
) -> Tradeoff:
    """Run a scene at a ladder of time steps and measure accuracy against cost.

    Parameters
    ----------
    source : path or callable
        A LIGGGHTS input script (run as ``epsd3 run`` would, without writing files), or a
        factory called as ``source(dt=dt)`` (plus ``rolling_stiffness=k`` when ``k_facs``
        is given, ``rolling=flag`` when ``rolling`` is and ``precision=p`` when
        ``precisions`` is not float64 alone) returning a fresh
        :class:`~epsd3.dem.simulation.Simulation`, e.g.
        :func:`epsd3.analysis.scenes.rolling_sphere`.
    dts : sequence of float, optional
        The time steps in s.
    n_ladder : int, optional
        Instead of ``dts``: this many steps from ``dt_min`` to the critical time step
        (:func:`epsd3.dem.stability.advise`, smallest over the configurations), geometrically.
    dt_min : float, optional
        Smallest step of the ladder (default: a tenth of the scene's own time step).
    k_facs : sequence of float, optional
        ``rollingStiffness`` values to run (default: the scene's own).
    rolling : sequence of bool, optional
        Rolling model on/off (default: the scene's own).
    observables : str or sequence of str
        See :mod:`epsd3.analysis.tradeoff.observable` (default ``"stop"``).
    atom : int, optional
        Atom id whose stop is measured (default the smallest id).
    duration : float, optional
        Simulated time in s of a factory's scene (required then; scripts run their own
        ``run`` commands).
    safety : float
        For the reported critical time steps' advice.
    progress : bool
        A progress bar on standard error (when it is a terminal).
    precisions : str or sequence of str
        Of the contact laws: ``"float64"`` (default, LIGGGHTS'), ``"float32"`` or both
        (``"float64,float32"``): every time step and configuration runs in each, the two of a
        time step one after the other. A float32 run's errors and speed-up against the
        float64 run of the same time step are in :meth:`Tradeoff.rows` and the table. The
        critical time steps and analytic values are those of the float64 scene.

    Returns
    -------
    Tradeoff

    Raises
    ------
    InputError
        For contradictory or invalid arguments, or an observable the scene cannot give.
    """
    obs = parse_observables(observables)
    precs = parse_precisions(precisions)
    pass_precision = precs != ("float64",)
    if (dts is None) == (n_ladder is None):
        raise InputError("give exactly one of `dts` and `n_ladder`")
    if dts is not None:
        dts = sorted({float(d) for d in dts})
        if not dts or not all(math.isfinite(d) and d > 0 for d in dts):
            raise InputError("`dts` must be positive finite time steps")
    is_script = not callable(source)
    if not is_script and not (duration is not None and duration > 0):
        raise InputError("a factory needs `duration`, the simulated time in s")
    if is_script and duration is not None:
        raise InputError("`duration` applies to factories; a script runs its own run commands")
    pairs = [(k, r) for k in (list(k_facs) if k_facs else [None])
             for r in (list(rolling) if rolling else [None])]
    for k, _ in pairs:
        if k is not None and not (math.isfinite(k) and k > 0):
            raise InputError(f"`k_facs` must be positive, got {k!r}")
    configs: list[Config] = [(k, r, p) for k, r in pairs for p in precs]
    name = os.fspath(source) if is_script else getattr(source, "__qualname__", repr(source))
    commands = read_script(source) if is_script else None

    def build(dt: float | None, c: Config) -> Simulation:
        if is_script:
            return script_setup(source, dt=dt, k_fac=c[0], rolling=c[1],
                                precision=c[2]).simulation
        kwargs: dict[str, Any] = {}
        if c[0] is not None:
            kwargs["rolling_stiffness"] = c[0]
        if c[1] is not None:
            kwargs["rolling"] = c[1]
        if pass_precision:
            kwargs["precision"] = c[2]
        return source(dt=dt, **kwargs) if dt is not None else source(**kwargs)

    # the critical step and the analytic values are the scene's: those of float64
    base = {(k, r): build(None, (k, r, "float64")) for k, r in pairs}
    for (k, _), sim in base.items():
        law = sim.model.rolling_law
        if k is not None and law is not None and LIGGGHTS_ROLLING_STIFFNESS not in {
                req.name for req in law.requires}:
            raise InputError(f"`k_facs`: rolling_friction {law.keyword} reads no "
                             f"{LIGGGHTS_ROLLING_STIFFNESS} (only epsd3 does), so every "
                             "k_fac would run the same model; leave k_facs out")
    advice = {c: advise(base[c[:2]], safety=safety) for c in configs}
    analytic = {}
    for c in configs:
        sim = base[c[:2]]
        exact = rolling_sphere_analytic(sim)
        if exact is None:
            continue
        keep = {o.key: exact[o.key] for o in obs if o.key in exact}
        if "omega" in keep and not _runs_past(commands, sim, duration, exact["stop_time"]):
            del keep["omega"]
        analytic[c] = keep
    if dts is None:
        assert n_ladder is not None
        crit = min(a.critical_dt for a in advice.values())
        if not math.isfinite(crit):
            raise InputError("the scene has no contact mode, so no critical time step to "
                             "end the ladder at: give `dts`")
        if crit == 0:
            raise InputError("a contact mode of the scene has a stiffness or damping beyond "
                             "float64 (critical time step 0), so no ladder can end at it: "
                             "give `dts` (see epsd3 check for the mode)")
        lo = dt_min if dt_min is not None else 0.1 * next(iter(base.values())).dt
        dts = ladder(lo, crit, n_ladder)
    # the precisions of one time step back to back (the same machine load for both)
    plans = [((k, r, p), dt) for k, r in pairs for dt in dts for p in precs]
    total = sum(_steps(commands, dt, duration) for _, dt in plans)
    if total > MAX_TRADEOFF_STEPS:
        raise InputError(f"the runs would take {total:.3g} time steps in all (the smallest dt, "
                         f"{min(dts):g} s, needs {_steps(commands, min(dts), duration):.3g}), "
                         f"more than {MAX_TRADEOFF_STEPS:g}: give larger time steps")
    bar = ProgressBar(progress, 0, total) if progress else None
    runs = []
    done = 0
    for c, dt in plans:
        rec = Recorder(atom, any(o.key == "stop" for o in obs), bar, done)
        if is_script:
            run = _run_script(source, commands, dt, c, obs, rec)
        else:
            run = _run_factory(build, dt, c, obs, rec, duration)
        done += run.steps
        runs.append(replace(run, fraction=replace(advice[c], dt=dt).fraction))
    if bar is not None:
        bar.update(total, final=True)
    order = {c: i for i, c in enumerate(configs)}
    runs.sort(key=lambda r: (order[r.config], r.dt))  # per configuration, ascending dt
    return Tradeoff(name, obs, tuple(runs), advice, analytic)


def _steps(commands: list[Command] | None, dt: float, duration: float | None) -> int:
    if commands is None:
        assert duration is not None
        return max(1, round(duration / dt))
    # counted exactly (a rewritten N can exceed 64 bits; the runner then refuses it as
    # LIGGGHTS does, but the ladder must be refused first, by its size)
    return sum(int(w) if w.isascii() and w.isdigit() else c.to_int(w)
               for c in prepare_commands(commands, dt=dt) if c.name == "run" and c.args
               for w in c.args[:1])


def _runs_past(commands: list[Command] | None, sim: Simulation, duration: float | None,
               t_stop: float) -> bool:
    """Whether the scene runs longer than the analytic stopping time."""
    if commands is None:
        return duration is not None and duration > t_stop
    return _steps(commands, sim.dt, None) * sim.dt > t_stop


def _run_script(path: str | os.PathLike[str], commands: list[Command], dt: float,
                c: Config, obs: tuple[Observable, ...], rec: Recorder) -> TradeoffRun:
    cmds = prepare_commands(commands, dt=dt, k_fac=c[0], rolling=c[1])
    runner = execute(path, cmds, precision=c[2], on_step=rec,
                     at_first_run=lambda r: rec.start(r.p, r.step * dt))
    result = runner.result(Path(path))
    thermo = {}
    if result.thermo and result.thermo[-1].rows:
        block = result.thermo[-1]
        thermo = {k: float(v) for k, v in zip(block.keywords, block.rows[-1], strict=True)}
    values = final_values(obs, runner.p, rec, thermo, runner.dimension)
    return TradeoffRun(dt, c[0], c[1], sum(r.steps for r in result.runs),
                       sum(r.seconds for r in result.runs), math.nan, values, c[2])


def _run_factory(build: Callable[[float | None, Config], Simulation], dt: float,
                 c: Config, obs: tuple[Observable, ...], rec: Recorder,
                 duration: float | None) -> TradeoffRun:
    assert duration is not None
    steps = max(1, round(duration / dt))
    with no_timestep_warning():
        sim = build(dt, c)
        rec.start(sim.particles, 0.0)
        start = time.perf_counter()
        sim.setup()
        step = sim.step
        for _ in range(steps):
            step()
            rec(sim)
        seconds = time.perf_counter() - start
    values = final_values(obs, sim.particles, rec, None, sim.dimension)
    return TradeoffRun(dt, c[0], c[1], steps, seconds, math.nan, values, c[2])

