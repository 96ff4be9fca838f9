"""What a trade-off ladder measures: the observables, and their values at the end of a run.

Observables (``observables=`` of :func:`~epsd3.analysis.tradeoff.runner.tradeoff`, CLI
``--observe``):

================  ===============================================================
``stop``          stopping distance in m: the travelled distance along the initial
                  velocity of the measured atom at the first zero crossing of that
                  velocity component (linear between the two steps, as
                  :func:`epsd3.analysis.measure.stopping`); analytic for a rolling sphere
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

:class:`Recorder` follows a run step by step (the stop, the progress bar);
:func:`final_values` reads every observable from the state at its end.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from epsd3.dem.particles import Particles
from epsd3.dem.simulation import Simulation
from epsd3.errors import InputError
from epsd3.progress import ProgressBar

__all__ = ["DUMP_COLUMNS", "Observable", "Recorder", "final_values", "parse_observables"]

#: Per-atom values a dump-column observable can name (``dump custom`` keywords).
DUMP_COLUMNS = ("x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz", "omegax", "omegay",
                "omegaz", "tqx", "tqy", "tqz", "radius", "mass")
_ALIASES = {"stop": "stop", "stopping_distance": "stop", "position": "position",
            "final_position": "position", "omega": "omega", "rest_omega": "omega",
            "rest_angular_velocity": "omega", "height": "height", "bed_height": "height"}
_UNITS = {"x": "m", "y": "m", "z": "m", "vx": "m/s", "vy": "m/s", "vz": "m/s", "fx": "N",
          "fy": "N", "fz": "N", "omegax": "rad/s", "omegay": "rad/s", "omegaz": "rad/s",
          "tqx": "N m", "tqy": "N m", "tqz": "N m", "radius": "m", "mass": "kg"}
_TOP = 25  # atoms averaged for the bed height (tests/test_pile.py)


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


class Recorder:
    """Measures along a run: the stop of one atom, and the steps for the progress bar.

    Called as ``recorder(sim)`` after every step (the ``on_step`` of a
    :class:`~epsd3.liggghts.script.ScriptRunner`), after :meth:`start` has seen the state
    before the first one.

    Parameters
    ----------
    atom_id : int or None
        Atom id whose stop is measured (None: the smallest id).
    need_stop : bool
        Whether to measure the stop (the observable ``stop`` is asked for).
    bar : ProgressBar or None
        Updated every ``bar.every`` steps.
    bar_offset : int
        Steps of the earlier runs of the ladder, added to this run's on the bar.

    Attributes
    ----------
    steps : int
        Steps seen so far.
    stop : tuple of (float, float) or None
        ``(time in s, distance in m)`` of the first zero crossing of the atom's velocity
        along its initial direction, linear between the two steps; None before it.
    """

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


def final_values(observables: Sequence[Observable], p: Particles, rec: Recorder,
                 thermo: dict[str, float] | None, dimension: int
                 ) -> dict[str, np.ndarray | None]:
    """Each observable at the end of the run.

    Parameters
    ----------
    observables : sequence of Observable
    p : Particles
        The state at the end of the run.
    rec : Recorder
        The run's recorder (for ``stop``).
    thermo : dict or None
        The last thermo row of a script, keyword -> value (None for a factory's scene).
    dimension : {2, 3}
        Of the scene (the bed height is along z in 3D, y in 2D).

    Returns
    -------
    dict
        Observable key -> 1-D array (one value, or one per atom in id order); None where
        undefined (the atom never stopped, no atom for the height).

    Raises
    ------
    InputError
        For a ``thermo:`` observable without thermo values or with a keyword the script's
        ``thermo_style`` lacks.
    """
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

