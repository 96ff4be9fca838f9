"""What a sweep measures at each point: callables of the run, or named built-ins.

An observable is called as ``f(sim, traj)`` with the point's
:class:`~epsd3.dem.simulation.Simulation` at the end of its run and its recorded
:class:`~epsd3.dem.simulation.Trajectory`, and returns one number. The built-ins, by name
(all of particle 0 along x, the rolling direction of :func:`epsd3.analysis.scenes.rolling_sphere`):

=====================  =============================================================
``stopping_distance``  travelled distance in m at the first zero crossing of ``vx``,
                       linear between the two recorded rows around it
                       (:func:`epsd3.analysis.measure.stopping`); NaN if it never stops
``stopping_time``      the time of that crossing in s; NaN if it never stops
``final_position``     ``x`` at the last recorded row, m
``final_velocity``     ``vx`` at the last recorded row, m/s
``rest_oscillation``   the largest ``|vx|`` after the stop, m/s: the rocking of the
                       sphere on its rolling spring once it has stopped (0 for a
                       sphere that stays at rest); NaN if it never stops
=====================  =============================================================

They read the recorded rows, so their resolution is the sweep's ``record_every``: the
stop is interpolated linearly between rows ``record_every`` steps apart, exact for a
constant deceleration (``vx`` linear in time) and to ``a (k dt)^2 / 8`` in the distance.
"""

from __future__ import annotations

import math
import reprlib
from collections.abc import Callable, Mapping, Sequence
from numbers import Real

import numpy as np

from epsd3.analysis.measure import stopping
from epsd3.dem.simulation import Simulation, Trajectory
from epsd3.errors import InputError

__all__ = ["BUILTINS", "ObservableSpec", "measure_point", "observable_specs"]

#: ``(name, callable or built-in name)`` pairs, as a sweep sends them to its workers.
ObservableSpec = tuple[tuple[str, "Callable[[Simulation, Trajectory], float] | str"], ...]


def _stopping_distance(sim: Simulation, traj: Trajectory) -> float:
    stop = stopping(traj)
    return math.nan if stop is None else stop.distance


def _stopping_time(sim: Simulation, traj: Trajectory) -> float:
    stop = stopping(traj)
    return math.nan if stop is None else stop.time


def _final_position(sim: Simulation, traj: Trajectory) -> float:
    return float(traj.x[-1, 0, 0])


def _final_velocity(sim: Simulation, traj: Trajectory) -> float:
    return float(traj.v[-1, 0, 0])


def _rest_oscillation(sim: Simulation, traj: Trajectory) -> float:
    stop = stopping(traj)
    if stop is None:
        return math.nan
    return float(np.abs(traj.v[stop.index:, 0, 0]).max())


#: The built-in observables by name (see the module docstring).
BUILTINS: dict[str, Callable[[Simulation, Trajectory], float]] = {
    "stopping_distance": _stopping_distance,
    "stopping_time": _stopping_time,
    "final_position": _final_position,
    "final_velocity": _final_velocity,
    "rest_oscillation": _rest_oscillation,
}


def observable_specs(observables: Mapping[str, Callable | str] | Sequence[str] | str
                     ) -> ObservableSpec:
    """The observables of a sweep, checked: ``(column name, callable or built-in name)``.

    Parameters
    ----------
    observables : mapping, sequence of str or str
        ``{column: callable(sim, traj) -> float or built-in name}``; or built-in names
        (each its own column), as a sequence or comma-separated.

    Raises
    ------
    InputError
        For an unknown built-in name, a value that is neither callable nor a name, or an
        empty or non-string column name.
    """
    if isinstance(observables, str):
        observables = [w.strip() for w in observables.split(",") if w.strip()]
    if isinstance(observables, Mapping):
        pairs = list(observables.items())
    elif isinstance(observables, Sequence):
        pairs = [(name, name) for name in observables]
    else:
        raise InputError("`observables` must be a mapping of name -> callable(sim, traj) or "
                         f"built-in name, or a list of built-in names; got "
                         f"{type(observables).__name__}")
    out = []
    for name, f in pairs:
        if not isinstance(name, str) or not name:
            raise InputError(f"`observables`: names must be non-empty strings, got {name!r}")
        if isinstance(f, str):
            if f not in BUILTINS:
                raise InputError(f"`observables[{name!r}]`: unknown built-in {f!r} (the "
                                 f"built-ins: {', '.join(BUILTINS)}; or give a callable "
                                 "f(sim, traj) -> float)")
        elif not callable(f):
            raise InputError(f"`observables[{name!r}]` must be callable as f(sim, traj) or a "
                             f"built-in name, got {type(f).__name__}")
        out.append((name, f))
    return tuple(out)


def measure_point(specs: ObservableSpec, sim: Simulation, traj: Trajectory
                  ) -> dict[str, float]:
    """Every observable of one finished point.

    Raises
    ------
    InputError
        When an observable returns something other than one real number.
    Exception
        Whatever an observable raises.
    """
    out = {}
    for name, f in specs:
        value = (BUILTINS[f] if isinstance(f, str) else f)(sim, traj)
        if isinstance(value, np.ndarray) and value.size == 1:
            value = value.reshape(()).item()
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, Real):
            shown = (f"an array of shape {value.shape}" if isinstance(value, np.ndarray)
                     else reprlib.repr(value))
            raise InputError(f"observable {name!r} returned {shown}; it must return one "
                             "real number")
        out[name] = float(value)
    return out
