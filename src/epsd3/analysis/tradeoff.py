"""``epsd3 tradeoff``: what a larger time step costs in accuracy, and what it saves in time.

:func:`tradeoff` runs one scene (a LIGGGHTS input script, executed by :mod:`epsd3.liggghts.script`,
or a Python factory of :class:`~epsd3.dem.simulation.Simulation`) at a ladder of time steps, and
optionally at several epsd3 stiffness prefactors ``rollingStiffness`` and with the rolling
model on and off. For every run it measures the chosen observables, their error against the
analytic value where the scene has one (a sphere rolling to rest on a plane:
:func:`rolling_sphere_analytic`) and against the run of the smallest time step (whose own
convergence, the difference to the second smallest, is reported too), the wall time, the
speed-up over the smallest time step and the fraction of the critical time step of
:func:`epsd3.dem.stability.advise`. :class:`Tradeoff` renders the table as Markdown, writes CSV and
JSON, and plots error against cost (matplotlib).

``precisions=("float64", "float32")`` (CLI ``--precision float64,float32``) runs every time
step and configuration also with the contact laws in float32 (``Simulation(...,
precision="float32")``: positions, velocities, histories and sums stay float64). A float32
run is compared with the float64 run of the same time step and configuration: the error of
each observable against it and the speed-up over it (its wall time over this one's). The two
precisions of one time step run one after the other, so that both see the same machine load.
float32 is never the default, and with float64 alone the outputs are those without the option.

Observables (``observables=``, CLI ``--observe``):

================  ===============================================================
``stop``          stopping distance in m: the travelled distance along the initial
                  velocity of the measured atom at the first zero crossing of that
                  velocity component (linear between the two steps, as
                  :func:`epsd3.analysis.scenes.stopping`); analytic for a rolling sphere
``position``      final position of every atom (m); the error is the largest
                  deviation of any coordinate
``omega``         rest angular velocity: the largest final ``|omega|`` (rad/s);
                  analytic 0 for a rolling sphere run past its stop
``height``        bed height: mean of ``z + R`` of the 25 highest atoms (m), as the
                  pile test measures it
a dump column     e.g. ``vx``, ``omegay``, ``fz``, ``tqy``, ``z``: its final value
                  for every atom
``thermo:KEY``    the last thermo value of a ``thermo_style`` keyword (scripts only),
                  e.g. ``thermo:c_rke``
================  ===============================================================

A script's time step is changed by rewriting its commands (nothing is written to its
folder): every ``timestep`` is scaled so that the first one becomes the requested value,
every ``run N`` becomes ``run round(N dt_old / dt_new)`` (the same simulated time),
``rollingStiffness`` gets the requested ``k_fac``, ``rolling off`` removes ``rolling_friction``
(and ``torsionTorque``) from ``pair_style gran`` and every ``fix wall/gran``; ``dump`` commands
and ``fix check/timestep/gran`` are left out.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import time
import warnings
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from epsd3.analysis.scenes import rolling_deceleration
from epsd3.dem.fixes import Gravity
from epsd3.dem.particles import INERTIA_FACTOR, Particles
from epsd3.dem.simulation import Simulation
from epsd3.dem.stability import DEFAULT_SAFETY, TimestepAdvice, advise
from epsd3.dem.walls import PlaneWall
from epsd3.errors import InputError, TimestepWarning
from epsd3.lexer import Command, read_script
from epsd3.liggghts.script import ScriptRunner
from epsd3.material.properties import PropertyRegistry
from epsd3.laws.rolling import LIGGGHTS_ROLLING_STIFFNESS
from epsd3.progress import ProgressBar

__all__ = [
    "DUMP_COLUMNS",
    "MAX_TRADEOFF_STEPS",
    "PRECISIONS",
    "Config",
    "Observable",
    "ScriptSetup",
    "Tradeoff",
    "TradeoffRun",
    "ladder",
    "parse_observables",
    "parse_precisions",
    "prepare_commands",
    "rolling_sphere_analytic",
    "script_setup",
    "tradeoff",
]

#: Per-atom values a dump-column observable can name (``dump custom`` keywords).
DUMP_COLUMNS = ("x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz", "omegax", "omegay",
                "omegaz", "tqx", "tqy", "tqz", "radius", "mass")
_ALIASES = {"stop": "stop", "stopping_distance": "stop", "position": "position",
            "final_position": "position", "omega": "omega", "rest_omega": "omega",
            "rest_angular_velocity": "omega", "height": "height", "bed_height": "height"}
_UNITS = {"x": "m", "y": "m", "z": "m", "vx": "m/s", "vy": "m/s", "vz": "m/s", "fx": "N",
          "fy": "N", "fz": "N", "omegax": "rad/s", "omegay": "rad/s", "omegaz": "rad/s",
          "tqx": "N m", "tqy": "N m", "tqz": "N m", "radius": "m", "mass": "kg"}
_OUTPUT = ("dump", "dump_modify", "undump")
_TOP = 25  # atoms averaged for the bed height (tests/test_pile.py)
#: The precisions of the contact laws a ladder can run, float64 (LIGGGHTS') first.
PRECISIONS = ("float64", "float32")
#: Most time steps a whole :func:`tradeoff` may take, all runs together (checked before the
#: first run: a tiny time step would otherwise run for years).
MAX_TRADEOFF_STEPS = 10**8
#: One configuration of a ladder: ``(k_fac, rolling, precision)``; None is the scene's own.
Config = tuple[float | None, bool | None, str]


# ----------------------------------------------------------------------------- observables
@dataclass(frozen=True)
class Observable:
    """One measured quantity.

    Attributes
    ----------
    key : str
        ``"stop"``, ``"position"``, ``"omega"``, ``"height"``, a dump column (``"vx"``) or
        ``"thermo:KEY"``.
    unit : str
    """

    key: str
    unit: str

    @property
    def label(self) -> str:
        """Column title, e.g. ``"stop [m]"``."""
        names = {"stop": "stop", "position": "position", "omega": "omega_rest",
                 "height": "height"}
        return f"{names.get(self.key, self.key)} [{self.unit}]" if self.unit else \
            names.get(self.key, self.key)


def parse_observables(spec: str | Sequence[str]) -> tuple[Observable, ...]:
    """Observables from ``"stop,omega,vx,thermo:c_rke"`` (or a sequence of such names).

    Raises
    ------
    InputError
        For an unknown name, with the known ones.
    """
    names = [s.strip() for s in (spec.split(",") if isinstance(spec, str) else spec)]
    out = []
    for name in names:
        if not name:
            continue
        if name in _ALIASES:
            key = _ALIASES[name]
            out.append(Observable(key, "rad/s" if key == "omega" else "m"))
        elif name in DUMP_COLUMNS:
            out.append(Observable(name, _UNITS[name]))
        elif name.startswith("thermo:") and len(name) > 7:
            out.append(Observable(name, ""))
        else:
            raise InputError(f"unknown observable {name!r}: use stop, position, omega, height, "
                             f"a dump column ({', '.join(DUMP_COLUMNS)}) or thermo:KEYWORD")
    if not out:
        raise InputError("`observables` names nothing to measure")
    if len({o.key for o in out}) != len(out):
        raise InputError("`observables` names a quantity twice")
    return tuple(out)


class _Recorder:
    """Measures along a run: the stop of one atom, and the steps for the progress bar."""

    def __init__(self, atom_id: int | None, need_stop: bool, bar: ProgressBar | None,
                 bar_offset: int = 0) -> None:
        self.atom_id = atom_id
        self.need_stop = need_stop
        self.bar = bar
        self.bar_offset = bar_offset
        self.steps = 0
        self.index = -1
        self.particles: Particles | None = None
        self.stop: tuple[float, float] | None = None  # (time, distance)
        self.direction = np.zeros(3)
        self.x0 = np.zeros(3)
        self.prev: tuple[float, float, float] | None = None  # (t, s, u)

    def start(self, p: Particles, t: float) -> None:
        """The state before the first step: the atom, its position and direction of motion."""
        k = self._index(p)
        v = p.v[:, k].copy()
        speed = float(np.sqrt(v @ v))
        if self.need_stop and speed == 0.0:
            raise InputError("the stopping distance needs a moving atom: the measured atom is "
                             "at rest at the first run (choose another with `atom`)")
        self.direction = v / speed if speed > 0 else v
        self.x0 = p.x[:, k].copy()
        self.prev = (t, 0.0, speed)

    def _index(self, p: Particles) -> int:
        if p is not self.particles:
            self.particles = p
            if self.atom_id is None:
                self.index = int(np.argmin(p.id))
            else:
                hit = np.flatnonzero(p.id == self.atom_id)
                if not hit.size:
                    raise InputError(f"`atom` {self.atom_id} does not exist (ids "
                                     f"{int(p.id.min())}..{int(p.id.max())})")
                self.index = int(hit[0])
        return self.index

    def __call__(self, sim: Simulation) -> None:
        self.steps += 1
        if self.bar is not None and self.steps % self.bar.every == 0:
            self.bar.update(self.bar_offset + self.steps)
        if self.stop is not None or not self.need_stop or self.prev is None:
            return
        p = sim.particles
        k = self._index(p)
        e = self.direction
        v, x = p.v, p.x
        u = v[0, k] * e[0] + v[1, k] * e[1] + v[2, k] * e[2]
        s = ((x[0, k] - self.x0[0]) * e[0] + (x[1, k] - self.x0[1]) * e[1]
             + (x[2, k] - self.x0[2]) * e[2])
        t = sim.time
        if u <= 0.0:
            t0, s0, u0 = self.prev
            frac = u0 / (u0 - u)
            self.stop = (t0 + frac * (t - t0), s0 + frac * (s - s0))
        self.prev = (t, float(s), float(u))


def _final_values(observables: Sequence[Observable], p: Particles, rec: _Recorder,
                  thermo: dict[str, float] | None, dimension: int) -> dict[str, np.ndarray | None]:
    """Each observable at the end of the run (None: undefined, e.g. the atom never stopped)."""
    out: dict[str, np.ndarray | None] = {}
    up = 2 if dimension == 3 else 1
    for o in observables:
        if o.key == "stop":
            out[o.key] = None if rec.stop is None else np.array([rec.stop[1]])
        elif o.key == "position":
            out[o.key] = p.x.ravel().copy()
        elif o.key == "omega":
            out[o.key] = np.array([float(np.sqrt((p.omega ** 2).sum(axis=0)).max(initial=0.0))])
        elif o.key == "height":
            top = np.sort(p.x[up] + p.radius)[-_TOP:]
            out[o.key] = np.array([float(top.mean())]) if top.size else None
        elif o.key.startswith("thermo:"):
            word = o.key[7:]
            if thermo is None:
                raise InputError(f"{o.key}: thermo values exist only for input scripts")
            if word not in thermo:
                raise InputError(f"{o.key}: the script's thermo_style has no {word!r} (it has "
                                 f"{', '.join(thermo) or 'none'})")
            out[o.key] = np.array([thermo[word]])
        else:
            views = {"x": p.x[0], "y": p.x[1], "z": p.x[2], "vx": p.v[0], "vy": p.v[1],
                     "vz": p.v[2], "fx": p.force[0], "fy": p.force[1], "fz": p.force[2],
                     "omegax": p.omega[0], "omegay": p.omega[1], "omegaz": p.omega[2],
                     "tqx": p.torque[0], "tqy": p.torque[1], "tqz": p.torque[2],
                     "radius": p.radius, "mass": p.mass}
            out[o.key] = views[o.key][np.argsort(p.id, kind="stable")].copy()
    return out


# ----------------------------------------------------------------------------- analytic
def rolling_sphere_analytic(sim: Simulation) -> dict[str, float] | None:
    """Exact rigid-body values of a sphere rolling to rest on a plane, if ``sim`` is one.

    The scene must be one particle touching one primitive plane wall, with gravity normal to
    the wall and towards it as the only other fix, the epsd3 rolling model, a velocity
    along the wall and an angular velocity about the rolling axis with a slip ``|v - c_r
    omega x n|`` below 1 % of ``|v|``.

    Returns
    -------
    dict or None
        ``{"stop": distance (m), "stop_time": s, "omega": 0.0}``: with the rolling torque at
        its cap ``rmu R m g`` the rolling velocity ``u = (m c_r v + I (omega x n)) / (m c_r +
        I / c_r)`` (the angular momentum about the contact point over that of rolling; the
        tangential force has no moment about it) falls at
        :func:`~epsd3.analysis.scenes.rolling_deceleration` ``a``, so the sphere stops after
        ``u0^2 / (2 a)`` (``0.7 v0^2 / (rmu g)`` for ``delta << R``). None for any other scene.
    """
    p = sim.particles
    walls = [f for f in sim.fixes if isinstance(f, PlaneWall)]
    others = [f for f in sim.fixes if not isinstance(f, PlaneWall | Gravity)]
    gravities = [f for f in sim.fixes if isinstance(f, Gravity)]
    if (p.n != 1 or len(walls) != 1 or others or len(gravities) != 1
            or sim.model.rolling != "epsd3" or walls[0].plane == "plane"
            or walls[0].shear is not None or gravities[0].group not in (None, (0,))
            or 0 not in sim.group):
        return None
    wall = walls[0]
    ax = wall.axis
    g = np.asarray(gravities[0].acceleration, dtype=np.float64)
    side = 1.0 if p.x[ax, 0] > wall.offset else -1.0
    n = np.zeros(3)
    n[ax] = side
    g_n = float(g @ n)
    radius, mass = float(p.radius[0]), float(p.mass[0])
    overlap = radius - abs(float(p.x[ax, 0]) - wall.offset)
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


# ----------------------------------------------------------------------------- scripts
def prepare_commands(
    commands: Sequence[Command],
    *,
    dt: float | None = None,
    k_fac: float | None = None,
    rolling: bool | None = None,
    first_run_only: bool = False,
) -> list[Command]:
    """A script's commands rewritten for one run of the ladder (see the module docstring).

    Parameters
    ----------
    commands : sequence of Command
        As :func:`epsd3.lexer.read_script` returns them.
    dt : float, optional
        The new first time step in s (the others are scaled alike, ``run N`` to the same
        simulated time).
    k_fac : float, optional
        The new ``rollingStiffness``.
    rolling : bool, optional
        False removes ``rolling_friction`` and ``torsionTorque`` from the contact models.
    first_run_only : bool
        Stop at the first ``run``, which becomes ``run 0`` (the run setup only).

    Raises
    ------
    InputError
        If a command to rewrite uses ``$`` variables, the script sets no ``timestep`` before a
        run although ``dt`` is given, or has no ``rollingStiffness`` although ``k_fac`` is.
    """
    if dt is not None and not (math.isfinite(dt) and dt > 0):
        raise InputError(f"`dt` must be positive and finite, got {dt!r}")
    out: list[Command] = []
    dropped: set[str] = set()
    scale: float | None = None
    seen_k = False

    def rewrite(cmd: Command, args: Sequence[str]) -> Command:
        if cmd.substitutes:
            raise InputError(f"{cmd.path}:{cmd.line}: `{cmd.name}` uses $ variables, which "
                             "epsd3 tradeoff cannot rewrite; write the value literally")
        return replace(cmd, args=tuple(args), text=" ".join([cmd.name, *args]))

    for cmd in commands:
        name, args = cmd.name, cmd.args
        if name in _OUTPUT:
            continue
        if name == "fix" and len(args) > 2 and args[2] == "check/timestep/gran":
            dropped.add(args[0])
            continue
        if name == "unfix" and args and args[0] in dropped:
            continue
        if name == "timestep" and dt is not None:
            if cmd.substitutes or len(args) != 1:
                cmd = rewrite(cmd, args)  # raises for $ variables
                raise cmd.error("Illegal timestep command")
            old = cmd.to_float(args[0])
            scale = dt / old if scale is None else scale
            cmd = rewrite(cmd, [repr(old * scale)])
        elif name == "run":
            if dt is not None and scale is None:
                raise InputError(f"{cmd.path}:{cmd.line}: the script sets no timestep before "
                                 "this run, so there is none to change")
            if first_run_only:
                out.append(rewrite(cmd, ["0"]))
                break
            if dt is not None and scale is not None:
                if cmd.substitutes or not args:
                    rewrite(cmd, args)  # raises for $ variables
                n = cmd.to_int(args[0])
                cmd = rewrite(cmd, [str(max(1, round(n / scale)) if n > 0 else 0), *args[1:]])
        elif (name == "fix" and k_fac is not None and len(args) > 5
              and args[2] == "property/global" and args[3] == LIGGGHTS_ROLLING_STIFFNESS):
            cmd = rewrite(cmd, [*args[:5], repr(float(k_fac)), *args[6:]])
            seen_k = True
        elif rolling is False and (name == "pair_style" or (
                name == "fix" and len(args) > 2 and args[2].startswith("wall/gran"))):
            words, kept, k = list(args), [], 0
            while k < len(words):
                if words[k] in ("rolling_friction", "torsionTorque") and k + 1 < len(words):
                    k += 2
                    continue
                kept.append(words[k])
                k += 1
            if kept != words:
                cmd = rewrite(cmd, kept)
        out.append(cmd)
    if k_fac is not None and not seen_k:
        raise InputError(f"the script defines no `fix ... property/global "
                         f"{LIGGGHTS_ROLLING_STIFFNESS} scalar K` for `k_fac` to replace")
    return out


@dataclass(frozen=True)
class ScriptSetup:
    """A script's scene at its first ``run``, after the run setup.

    Attributes
    ----------
    simulation : Simulation
        The stepper (state before the first step).
    registry : PropertyRegistry
    density : ndarray, shape (n,)
        Per-atom density in kg/m^3, as LIGGGHTS keeps it.
    runner : ScriptRunner
    """

    simulation: Simulation
    registry: PropertyRegistry
    density: np.ndarray
    runner: ScriptRunner


def script_setup(path: str | os.PathLike[str], *, dt: float | None = None,
                 k_fac: float | None = None, rolling: bool | None = None,
                 precision: str = "float64") -> ScriptSetup:
    """Execute a script up to its first ``run`` as ``run 0`` (no step, no file written).

    ``dt``, ``k_fac`` and ``rolling`` rewrite the script as :func:`prepare_commands`;
    ``precision`` (``"float64"`` or ``"float32"``) is that of the contact laws
    (:class:`~epsd3.liggghts.script.ScriptRunner`).

    Raises
    ------
    ParseError, InputError
        When :mod:`epsd3.liggghts.script` cannot execute the script so far, or it has no run.
    """
    script = Path(path)
    cmds = prepare_commands(read_script(script), dt=dt, k_fac=k_fac, rolling=rolling,
                            first_run_only=True)
    if not cmds or cmds[-1].name != "run":
        raise InputError(f"{path}: the script has no run command")
    runner = ScriptRunner(script.parent, name=os.fspath(path), log=io.StringIO(),
                          precision=precision)
    try:
        with _quiet():
            for cmd in cmds:
                runner.execute(cmd)
    finally:
        runner.close()
    assert runner.sim is not None and runner.registry is not None
    return ScriptSetup(runner.sim, runner.registry, runner.density.copy(), runner)


# ----------------------------------------------------------------------------- results
@dataclass(frozen=True)
class TradeoffRun:
    """One run of the ladder.

    Attributes
    ----------
    dt : float
        Time step in s.
    k_fac : float or None
        ``rollingStiffness`` (None: the scene's own).
    rolling : bool or None
        Rolling model on/off (None: the scene's own).
    steps : int
        Steps taken.
    wall_time : float
        Seconds spent stepping (run setups included).
    fraction : float
        ``dt`` over the critical time step of the configuration.
    values : dict
        Observable key -> final value (1-D array), None where undefined.
    precision : {"float64", "float32"}
        Of the contact laws.
    """

    dt: float
    k_fac: float | None
    rolling: bool | None
    steps: int
    wall_time: float
    fraction: float
    values: dict[str, np.ndarray | None]
    precision: str = "float64"

    @property
    def config(self) -> Config:
        """``(k_fac, rolling, precision)``."""
        return (self.k_fac, self.rolling, self.precision)


def _error(value: np.ndarray | None, ref: np.ndarray | float | None) -> tuple[float | None, str]:
    """``(error, kind)``: signed relative for scalars, largest deviation over arrays relative
    to the largest reference magnitude; absolute (kind ``"abs"``) where the reference is 0."""
    if value is None or ref is None:
        return None, ""
    r = np.atleast_1d(np.asarray(ref, dtype=np.float64))
    scale = float(np.abs(r).max())
    if value.size == 1 and r.size == 1:
        diff = float(value[0] - r[0])
    else:
        diff = float(np.abs(value - r).max())
    return (diff / scale, "rel") if scale > 0 else (diff, "abs")


@dataclass(frozen=True)
class Tradeoff:
    """Result of :func:`tradeoff`.

    Attributes
    ----------
    source : str
        The script or factory.
    observables : tuple of Observable
    runs : tuple of TradeoffRun
        Per configuration, ascending time steps.
    advice : dict
        :data:`Config` ``(k_fac, rolling, precision)`` -> the
        :class:`~epsd3.dem.stability.TimestepAdvice` of that configuration (its binding mode gives
        the critical time step; both precisions share that of the float64 scene).
    analytic : dict
        :data:`Config` -> the analytic values ({} when the scene has none).
    """

    source: str
    observables: tuple[Observable, ...]
    runs: tuple[TradeoffRun, ...]
    advice: dict[Config, TimestepAdvice]
    analytic: dict[Config, dict[str, float]] = field(default_factory=dict)

    @property
    def configs(self) -> list[Config]:
        """The configurations, in the order of the runs."""
        return list(dict.fromkeys(r.config for r in self.runs))

    @property
    def precisions(self) -> tuple[str, ...]:
        """The precisions of the runs, float64 first."""
        have = {r.precision for r in self.runs}
        return tuple(p for p in PRECISIONS if p in have)

    @property
    def _shows_precision(self) -> bool:
        """Whether the outputs name the precision (not with float64 alone, the default)."""
        return self.precisions != ("float64",)

    @property
    def _compares(self) -> bool:
        """Whether float32 runs have float64 runs to be compared with."""
        return len(self.precisions) > 1

    def reference(self, config: Config) -> TradeoffRun:
        """The run of the smallest time step of a configuration."""
        return min((r for r in self.runs if r.config == config), key=lambda r: r.dt)

    def baseline(self, run: TradeoffRun) -> TradeoffRun | None:
        """The float64 run of the same time step, ``k_fac`` and ``rolling`` as a float32
        ``run`` (None for a float64 run, or when there is no such run)."""
        if run.precision == "float64":
            return None
        return next((r for r in self.runs if r.precision == "float64" and r.dt == run.dt
                     and r.k_fac == run.k_fac and r.rolling == run.rolling), None)

    def convergence(self, config: Config) -> dict[str, tuple[float | None, str, float, float]]:
        """Per observable: the error of the second-smallest time step against the smallest
        (the reference's own convergence), with its kind and the two time steps."""
        runs = sorted((r for r in self.runs if r.config == config), key=lambda r: r.dt)
        if len(runs) < 2:
            return {}
        a, b = runs[0], runs[1]
        return {o.key: (*_error(b.values[o.key], a.values[o.key]), a.dt, b.dt)
                for o in self.observables}

    def rows(self) -> list[dict[str, Any]]:
        """One flat record per run (the CSV rows).

        With float32 runs a ``precision`` field; with both precisions also, per observable,
        ``KEY_err_float64`` (and its kind) against :meth:`baseline`, and
        ``speedup_vs_float64``, the baseline's wall time over the run's (None for float64
        runs).
        """
        show_p, compare = self._shows_precision, self._compares
        out = []
        for run in self.runs:
            ref = self.reference(run.config)
            exact = self.analytic.get(run.config, {})
            row: dict[str, Any] = {"k_fac": run.k_fac, "rolling": run.rolling}
            if show_p:
                row["precision"] = run.precision
            row.update({
                "dt": run.dt, "dt_over_critical": run.fraction,
                "critical_dt": self.advice[run.config].critical_dt, "steps": run.steps,
                "wall_s": run.wall_time, "speedup": ref.wall_time / run.wall_time,
            })
            base = self.baseline(run) if compare else None
            for o in self.observables:
                v = run.values[o.key]
                row[f"{o.key}"] = (float(v[0]) if v is not None and v.size == 1 else None)
                e, kind = _error(v, exact.get(o.key))
                row[f"{o.key}_analytic"] = exact.get(o.key)
                row[f"{o.key}_err_analytic"], row[f"{o.key}_err_analytic_kind"] = e, kind
                e, kind = _error(v, ref.values[o.key])
                row[f"{o.key}_err_ref"], row[f"{o.key}_err_ref_kind"] = e, kind
                if compare:
                    e, kind = (None, "") if base is None else _error(v, base.values[o.key])
                    row[f"{o.key}_err_float64"], row[f"{o.key}_err_float64_kind"] = e, kind
            if compare:
                row["speedup_vs_float64"] = (None if base is None
                                             else base.wall_time / run.wall_time)
            out.append(row)
        return out

    def to_markdown(self) -> str:
        """The table, with a header naming the critical steps, the reference and the analytic
        values, and the reference's own convergence below it."""
        configs = self.configs
        vary_k = len({c[0] for c in configs}) > 1
        vary_r = len({c[1] for c in configs}) > 1
        show_p, compare = self._shows_precision, self._compares
        lines = [f"epsd3 tradeoff: {self.source}", ""]
        for c in configs:
            adv = self.advice[c]
            m = adv.binding
            what = _config_label(c, show_p) or "the scene"
            crit = ("no contact mode" if m is None else
                    f"{m.critical_dt:.4g} s ({m.name}, {m.where})")
            lines.append(f"- {what}: critical time step {crit}; reference = the run at dt = "
                         f"{self.reference(c).dt:.3g} s")
            exact = self.analytic.get(c, {})
            if exact:
                shown = ", ".join(f"{o.label} {exact[o.key]:.6g}" for o in self.observables
                                  if o.key in exact)
                lines.append(f"  analytic (rigid-body sphere rolling to rest): {shown}")
        with_exact = {o.key for o in self.observables
                      if any(o.key in self.analytic.get(c, {}) for c in configs)}
        heads = (["rolling"] if vary_r else []) + (["k_fac"] if vary_k else []) + (
            ["precision"] if compare else []) + ["dt [s]", "dt/dt_c", "steps"]
        for o in self.observables:
            heads += [o.label] if _is_scalar(o) else []
            heads += [f"{o.label} err vs analytic"] if o.key in with_exact else []
            heads.append(f"{o.label} err vs ref")
            heads += [f"{o.label} err vs float64"] if compare else []
        heads += ["wall [s]", "speed-up"] + (["speed-up vs float64"] if compare else [])
        table = ["| " + " | ".join(heads) + " |", "|" + "---|" * len(heads)]
        for run, row in zip(self.runs, self.rows(), strict=True):
            ref = self.reference(run.config)
            cells = []
            if vary_r:
                cells.append("on" if run.rolling in (None, True) else "off")
            if vary_k:
                cells.append("-" if run.k_fac is None else f"{run.k_fac:g}")
            if compare:
                cells.append(run.precision)
            cells += [f"{run.dt:.3g}", f"{run.fraction:.3g}", str(run.steps)]
            for o in self.observables:
                if _is_scalar(o):
                    v = row[o.key]
                    cells.append(f"{v:.6g}" if v is not None else
                                 "never" if o.key == "stop" else "-")
                if o.key in with_exact:
                    cells.append(_fmt_err(row[f"{o.key}_err_analytic"],
                                          row[f"{o.key}_err_analytic_kind"]))
                cells.append("(reference)" if run is ref else
                             _fmt_err(row[f"{o.key}_err_ref"], row[f"{o.key}_err_ref_kind"]))
                if compare:
                    cells.append(_fmt_err(row[f"{o.key}_err_float64"],
                                          row[f"{o.key}_err_float64_kind"]))
            cells += [f"{run.wall_time:.3g}", f"{row['speedup']:.3g}"]
            if compare:
                s = row["speedup_vs_float64"]
                cells.append("-" if s is None else f"{s:.3g}")
            table.append("| " + " | ".join(cells) + " |")
        lines += ["", *table, ""]
        for c in configs:
            conv = self.convergence(c)
            if not conv:
                continue
            parts = [f"{o.label} {_fmt_err(conv[o.key][0], conv[o.key][1])}"
                     for o in self.observables]
            dt0, dt1 = next(iter(conv.values()))[2:]
            what = _config_label(c, show_p)
            lines.append(f"Convergence of the reference{' (' + what + ')' if what else ''}: "
                         f"dt = {dt1:.3g} s against dt = {dt0:.3g} s: " + "; ".join(parts))
        lines.append("Errors: relative (signed for single values, largest deviation for "
                     "per-atom values); absolute where the reference is 0.")
        if "float32" in self.precisions:
            lines.append("float32: the contact laws in float32 (positions, velocities, "
                         "histories and sums in float64); not LIGGGHTS.")
        if compare:
            lines.append("err vs float64: against the float64 run of the same dt and "
                         "configuration; speed-up vs float64: its wall time over this run's.")
        return "\n".join(lines) + "\n"

    def to_csv(self, path: str | os.PathLike[str]) -> None:
        """One row per run (:meth:`rows`)."""
        rows = self.rows()
        with open(path, "w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
            writer.writeheader()
            for row in rows:
                writer.writerow({k: ("" if v is None else repr(v) if isinstance(v, float) else v)
                                 for k, v in row.items()})

    def to_dict(self) -> dict[str, Any]:
        """Everything as JSON-ready data."""
        configs = []
        for c in self.configs:
            adv = self.advice[c]
            m = adv.binding
            entry: dict[str, Any] = {"k_fac": c[0], "rolling": c[1]}
            if self._shows_precision:
                entry["precision"] = c[2]
            entry.update({
                "critical_dt": adv.critical_dt,
                "binding_mode": None if m is None else m.name,
                "binding_type_pair": None if m is None else m.where,
                "analytic": self.analytic.get(c, {}),
                "convergence": {k: {"error": v[0], "kind": v[1], "dt_reference": v[2],
                                    "dt_compared": v[3]} for k, v in self.convergence(c).items()},
            })
            configs.append(entry)
        return {"source": self.source,
                "observables": [{"key": o.key, "unit": o.unit} for o in self.observables],
                "configs": configs, "runs": self.rows()}

    def to_json(self, path: str | os.PathLike[str]) -> None:
        """:meth:`to_dict` as a JSON file."""
        Path(path).write_text(json.dumps(self.to_dict(), indent=1) + "\n")

    def plot(self, path: str | os.PathLike[str]) -> bool:
        """Error against wall time, log-log, Pareto-optimal runs circled; False without
        matplotlib.

        Solid: against the analytic value (where there is one); dashed: against the
        reference run (itself left out: its error is 0 by definition); dotted crosses: a
        float32 run against the float64 run of the same dt. Markers: circles and squares
        float64, triangles and diamonds float32. Labels: dt over the critical time step.
        """
        try:
            import matplotlib

            matplotlib.use("Agg")
            import matplotlib.pyplot as plt
        except ImportError:
            return False
        fig, ax = plt.subplots(figsize=(6.4, 4.8))
        rows = self.rows()
        show_p = self._shows_precision
        for c in self.configs:
            ref = self.reference(c)
            for o in self.observables:
                for against, style in _PLOT_STYLES[c[2]]:
                    key = f"{o.key}_err_{against}"
                    pts = [(run.wall_time, abs(row[key]), run.fraction)
                           for run, row in zip(self.runs, rows, strict=True)
                           if run.config == c and row.get(key) is not None and row[key] != 0
                           and not (against == "ref" and run is ref)]
                    if not pts:
                        continue
                    pts.sort()
                    t, e, f = (np.array(a) for a in zip(*pts, strict=True))
                    what = _config_label(c, show_p)
                    label = (f"{o.label} vs {against}" + (f" ({what})" if what else ""))
                    (line,) = ax.loglog(t, e, style, label=label, alpha=0.8)
                    best = np.minimum.accumulate(e) == e  # not beaten by any cheaper run
                    ax.loglog(t[best], e[best], "o", ms=11, mfc="none", color=line.get_color())
                    for ti, ei, fi in zip(t, e, f, strict=True):
                        ax.annotate(f"{fi:.2g}", (ti, ei), textcoords="offset points",
                                    xytext=(4, 4), fontsize=7)
        ax.set_xlabel("wall time [s]")
        ax.set_ylabel("|error| (relative; absolute where the reference is 0)")
        ax.set_title("epsd3 tradeoff: error against cost (labels: dt / critical dt)",
                     fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
        else:  # one run per configuration and no analytic value: no error to show
            ax.text(0.5, 0.5, "no errors to plot: add time steps or an observable with an "
                    "analytic value", transform=ax.transAxes, ha="center", fontsize=9)
        fig.tight_layout()
        fig.savefig(path, dpi=120)
        plt.close(fig)
        return True


#: Per precision: (error column, matplotlib style) of the plotted curves.
_PLOT_STYLES = {"float64": (("analytic", "o-"), ("ref", "s--")),
                "float32": (("analytic", "^-"), ("ref", "D--"), ("float64", "x:"))}


def _is_scalar(o: Observable) -> bool:
    """Observables with one value per run (shown in the table; the others only as errors)."""
    return o.key in ("stop", "omega", "height") or o.key.startswith("thermo:")


def _config_label(c: Config, show_precision: bool = False) -> str:
    parts = []
    if c[1] is not None:
        parts.append(f"rolling {'on' if c[1] else 'off'}")
    if c[0] is not None:
        parts.append(f"k_fac {c[0]:g}")
    if show_precision:
        parts.append(c[2])
    return ", ".join(parts)


def _fmt_err(e: float | None, kind: str) -> str:
    if e is None:
        return "-"
    return f"{100.0 * e:+.3g} %" if kind == "rel" else f"{e:.3g}"


# ----------------------------------------------------------------------------- running
@contextmanager
def _quiet() -> Iterator[None]:
    """No :class:`~epsd3.errors.TimestepWarning`: a ladder runs above the safe step on
    purpose, and reports the fraction of the critical step of every run itself."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TimestepWarning)
        yield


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
        See the module docstring (default ``"stop"``).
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
        rec = _Recorder(atom, any(o.key == "stop" for o in obs), bar, done)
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
    return sum(c.to_int(c.args[0]) for c in prepare_commands(commands, dt=dt)
               if c.name == "run" and c.args)


def _runs_past(commands: list[Command] | None, sim: Simulation, duration: float | None,
               t_stop: float) -> bool:
    """Whether the scene runs longer than the analytic stopping time."""
    if commands is None:
        return duration is not None and duration > t_stop
    return _steps(commands, sim.dt, None) * sim.dt > t_stop


def _run_script(path: str | os.PathLike[str], commands: list[Command], dt: float,
                c: Config, obs: tuple[Observable, ...], rec: _Recorder) -> TradeoffRun:
    script = Path(path)
    cmds = prepare_commands(commands, dt=dt, k_fac=c[0], rolling=c[1])
    runner = ScriptRunner(script.parent, name=os.fspath(path), log=io.StringIO(),
                          precision=c[2])
    runner.on_step = rec
    runner.last_good = None  # writes no file: an unstable run keeps its state in memory only
    started = False
    try:
        with _quiet():
            for cmd in cmds:
                if cmd.name == "run" and not started:
                    rec.start(runner.p, runner.step * dt)
                    started = True
                runner.execute(cmd)
    finally:
        runner.close()
    result = runner.result(script)
    thermo = {}
    if result.thermo and result.thermo[-1].rows:
        block = result.thermo[-1]
        thermo = {k: float(v) for k, v in zip(block.keywords, block.rows[-1], strict=True)}
    values = _final_values(obs, runner.p, rec, thermo, runner.dimension)
    return TradeoffRun(dt, c[0], c[1], sum(r.steps for r in result.runs),
                       sum(r.seconds for r in result.runs), math.nan, values, c[2])


def _run_factory(build: Callable[[float | None, Config], Simulation], dt: float,
                 c: Config, obs: tuple[Observable, ...], rec: _Recorder,
                 duration: float | None) -> TradeoffRun:
    assert duration is not None
    steps = max(1, round(duration / dt))
    with _quiet():
        sim = build(dt, c)
        rec.start(sim.particles, 0.0)
        start = time.perf_counter()
        sim.setup()
        step = sim.step
        for _ in range(steps):
            step()
            rec(sim)
        seconds = time.perf_counter() - start
    values = _final_values(obs, sim.particles, rec, None, sim.dimension)
    return TradeoffRun(dt, c[0], c[1], steps, seconds, math.nan, values, c[2])

