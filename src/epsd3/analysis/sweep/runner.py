"""``sweep``: run a scene at every point of a grid, on any executor, and tabulate it.

The points of a Python scene (a callable building a
:class:`~epsd3.dem.simulation.Simulation` from keyword parameters) are built first, grouped
by :func:`~epsd3.dem.ensemble.ensemble_key` (the same time step and scene shape), and each
group is split into chunks of at most ``chunk_size`` points; a chunk runs as one
:class:`~epsd3.dem.ensemble.Ensemble` (one point alone), whose replicas are each the bits of
their lone run. The points of a deck are split into chunks the same way; within a chunk,
those whose one ``run`` can share an ensemble are stepped as one, the others one by one
(:mod:`epsd3.analysis.sweep.deck_ensemble`, which says why). Without
an executor the chunks run here, one after the other; with one (anything with
``submit(fn, arg)`` returning a future with ``result()``: a
:class:`concurrent.futures.ProcessPoolExecutor`, a ``dask.distributed.Client``) they run
where it sends them, the scene rebuilt there from the point's parameters. The table is in
grid order whatever finished first, and is the same bits on every executor.

A point that fails (its scene, its run or an observable raises) stops the sweep with
:class:`SweepPointError` after the points finished so far are written (``errors="raise"``),
or gets its message in the ``error`` column and NaN observables (``errors="record"``); a
chunk whose ensemble run fails is run again point by point, so that only the failing point
is lost.
"""

from __future__ import annotations

import concurrent.futures as cf
import math
import os
import pickle
import sys
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from epsd3.analysis.sweep.deck_ensemble import run_deck_points
from epsd3.analysis.sweep.grid import ParameterSets, Value, parameter_sets
from epsd3.analysis.sweep.observable import ObservableSpec, measure_point, observable_specs
from epsd3.analysis.sweep.store import RowFile, finished_points
from epsd3.analysis.sweep.table import ERROR, SweepTable
from epsd3.dem.ensemble import Ensemble, ensemble_key
from epsd3.dem.simulation import Simulation
from epsd3.errors import Epsd3Error, InputError
from epsd3.progress import ProgressBar

__all__ = ["MAX_CHUNK", "SweepPointError", "sweep"]

#: Largest ensemble a sweep runs by default (``chunk_size``).
MAX_CHUNK = 1024
#: The prefix of a deck's thermo columns (``thermo:c_rke``).
THERMO = "thermo:"
_NAME = frozenset("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_")


class SweepPointError(Epsd3Error):
    """A point of a sweep failed (``errors="raise"``): its index, parameters and message.

    Attributes
    ----------
    index : int
        The point's place in the grid.
    point : dict
        Its parameters.
    """

    def __init__(self, index: int, point: Mapping[str, Value], message: str) -> None:
        shown = ", ".join(f"{k}={v!r}" for k, v in point.items())
        super().__init__(f"point {index} ({shown}): {message}")
        self.index, self.point = index, dict(point)


@dataclass(frozen=True)
class _Task:
    """One chunk: points that run together (a deck's: in ensembles where they can be)."""

    scene: Callable[..., Simulation] | str
    indices: tuple[int, ...]
    points: tuple[dict[str, Value], ...]
    steps: int | None
    record_every: int
    observables: ObservableSpec
    guard: bool | str
    sims: tuple[Simulation, ...] | None = None  # built already (in-process only)


@dataclass
class _Outcome:
    """What a chunk gives back: rows of finished points, messages of failed ones."""

    rows: list[tuple[int, dict[str, float]]] = field(default_factory=list)
    failures: list[tuple[int, str, BaseException | None]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)  # how a deck's points ran (verbose)

    def fail(self, index: int, exc: Exception) -> None:
        """Record the failure of point ``index`` (its message's first line)."""
        text = str(exc) if isinstance(exc, Epsd3Error) else f"{type(exc).__name__}: {exc}"
        self.failures.append((index, text.splitlines()[0] if text else type(exc).__name__,
                              exc))


def _build(scene: Callable[..., Simulation], point: Mapping[str, Value]) -> Simulation:
    sim = scene(**point)
    if not isinstance(sim, Simulation):
        raise InputError(f"`scene` returned {type(sim).__name__}, not a Simulation")
    return sim


def _run_deck_task(task: _Task, out: _Outcome) -> None:
    assert isinstance(task.scene, str)
    record = task.record_every if task.observables else None
    runs, notes = run_deck_points(task.scene, task.points, record_every=record)
    for members, text in notes:
        out.notes.append(f"{task.scene}: {_points([task.indices[m] for m in members])}: {text}")
    for k, run in zip(task.indices, runs, strict=True):
        if isinstance(run, Exception):
            out.fail(k, run)
            continue
        try:
            row = {THERMO + key: value for key, value in run.thermo.items()}
            if task.observables:
                if run.simulation is None or run.trajectory is None:
                    raise InputError(f"{task.scene}: the deck has no run to measure")
                row |= measure_point(task.observables, run.simulation, run.trajectory)
            out.rows.append((k, row))
        except Exception as exc:  # the point's failure, reported with the point
            out.fail(k, exc)


def _points(indices: Sequence[int]) -> str:
    """``point 3``, ``points 0-199``, ``points 0-3, 7``: grid indices, runs joined."""
    spans: list[list[int]] = []
    for k in sorted(indices):
        if spans and k == spans[-1][1] + 1:
            spans[-1][1] = k
        else:
            spans.append([k, k])
    text = ", ".join(f"{a}" if a == b else f"{a}-{b}" for a, b in spans)
    return ("point " if len(indices) == 1 else "points ") + text


def run_task(task: _Task) -> _Outcome:
    """Run one chunk here; failures of its points are caught and returned, never raised."""
    out = _Outcome()
    if isinstance(task.scene, str):
        _run_deck_task(task, out)
        return out
    sims = list(task.sims) if task.sims is not None else []
    if not sims:
        for k, point in zip(task.indices, task.points, strict=True):
            try:
                sims.append(_build(task.scene, point))
            except Exception as exc:
                out.fail(k, exc)
                return _alone(task, out)
    assert task.steps is not None  # checked by sweep for a Python scene
    run = dict(record_every=task.record_every, setup=True, guard=task.guard)
    try:
        if len(sims) == 1:
            trajs = [sims[0].run(task.steps, **run)]
        else:
            trajs = Ensemble(sims).run(task.steps, progress=False, **run)
    except Exception as exc:
        if len(sims) > 1:  # find the replica that failed: each point alone
            return _alone(task, _Outcome())
        out.fail(task.indices[0], exc)
        return out
    for k, sim, traj in zip(task.indices, sims, trajs, strict=True):
        try:
            out.rows.append((k, measure_point(task.observables, sim, traj)))
        except Exception as exc:
            out.fail(k, exc)
    return out


def _alone(task: _Task, out: _Outcome) -> _Outcome:
    """Each point of ``task`` not yet failed in ``out``, run as a chunk of its own."""
    failed = {f[0] for f in out.failures}
    for k, point in zip(task.indices, task.points, strict=True):
        if k not in failed:
            one = run_task(replace(task, indices=(k,), points=(point,), sims=None))
            out.rows += one.rows
            out.failures += one.failures
    return out


def run_remote(task: _Task) -> _Outcome:
    """:func:`run_task` in a worker: failures as messages only (exceptions need not pickle)."""
    out = run_task(task)
    out.failures = [(k, text, None) for k, text, _ in out.failures]
    return out


def sweep(
    scene: Callable[..., Simulation] | str | os.PathLike[str],
    grid: Mapping[str, Sequence[Value]] | Sequence[Mapping[str, Value]],
    observables: Mapping[str, Callable | str] | Sequence[str] | str = (),
    *,
    steps: int | None = None,
    record_every: int = 1,
    executor: Any = None,
    path: str | os.PathLike[str] | None = None,
    progress: bool = False,
    chunk_size: int | None = None,
    errors: str = "raise",
    guard: bool | str = True,
    verbose: bool = False,
) -> SweepTable:
    """Run ``scene`` at every point of ``grid`` and measure ``observables``; one row each.

    Parameters
    ----------
    scene : callable or path-like
        A callable building a fresh :class:`~epsd3.dem.simulation.Simulation` from the
        point's parameters as keywords (e.g. :func:`epsd3.analysis.scenes.rolling_sphere`,
        or a :func:`functools.partial` of it), or a LIGGGHTS deck whose ``${NAME}``
        variables are the parameters (:mod:`epsd3.analysis.sweep.deck`).
    grid : mapping or sequence of mappings
        ``{name: values}`` (their Cartesian product) or a list of ``{name: value}`` points
        (:func:`~epsd3.analysis.sweep.grid.parameter_sets`).
    observables : mapping, sequence of str or str
        ``{column: f(sim, traj) -> float or built-in name}`` or built-in names
        (:mod:`epsd3.analysis.sweep.observable`). A deck's table also has its last thermo
        row, as columns ``thermo:KEYWORD``.
    steps : int
        Steps of each run of a Python scene (one ``run``, with its setup); not for decks,
        which run their own ``run`` commands.
    record_every : int, default 1
        Record every k-th step for the observables (and the last one).
    executor : optional
        None: run here. Anything with ``submit(fn, arg)`` returning a future with
        ``result()``: a :class:`concurrent.futures.ProcessPoolExecutor` (``scene`` and the
        observables must then be picklable: module-level functions or partials of them), a
        ``dask.distributed.Client`` (``pip install 'epsd3[dask]'``).
    path : path-like, optional
        A CSV file to which each finished point is appended as it comes (flushed); a sweep
        run again with the same file runs only the points not in it
        (:mod:`epsd3.analysis.sweep.store`).
    progress : bool, default False
        A progress bar of points done and time left on standard error (on a terminal).
    chunk_size : int, optional
        Most points in one ensemble (default :data:`MAX_CHUNK`; with an executor, also at
        most a group's share of its workers, so that every worker gets a chunk).
    errors : {"raise", "record"}
        What a failed point does: stop the sweep with :class:`SweepPointError`, or put its
        message in an ``error`` column of the table (its observables NaN).
    guard : bool or path-like, default True
        The run guard of :meth:`Simulation.run` (a Python scene's runs).
    verbose : bool, default False
        How a deck's points ran, one line per ensemble and per reason to run points one by
        one (:mod:`epsd3.analysis.sweep.deck_ensemble`), on standard error.

    Returns
    -------
    SweepTable
        In grid order: the parameters, then the observables (a deck's thermo columns
        first), then ``error`` with ``errors="record"``.

    Raises
    ------
    InputError
        For a bad grid, observable, deck, ``steps`` or option, or a ``path`` holding another
        sweep's table.
    SweepPointError
        With ``errors="raise"``, for the first point that fails (the points finished
        before it are in ``path``).
    """
    specs = observable_specs(observables)
    params = parameter_sets(grid)
    if errors not in ("raise", "record"):
        raise InputError(f"`errors` must be 'raise' or 'record', got {errors!r}")
    if not (isinstance(record_every, int) and record_every >= 1):
        raise InputError(f"`record_every` must be an int >= 1, got {record_every!r}")
    if chunk_size is not None and not (isinstance(chunk_size, int) and chunk_size >= 1):
        raise InputError(f"`chunk_size` must be an int >= 1, got {chunk_size!r}")
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise InputError("`executor` must have a submit(fn, arg) method (a concurrent.futures "
                         f"executor or a dask.distributed Client), got {type(executor).__name__}")
    deck = not callable(scene)
    if deck:
        scene = _deck_path(scene, params, steps)
    elif not (isinstance(steps, int) and steps >= 1):
        raise InputError(f"`steps` must be an int >= 1 for a Python scene, got {steps!r}")
    if isinstance(executor, cf.ProcessPoolExecutor):
        try:
            pickle.dumps((scene, specs))
        except Exception as exc:
            raise InputError("a process pool needs a picklable `scene` and `observables` "
                             "(module-level functions or functools.partial of them, not "
                             f"lambdas or local functions): {exc}") from None
    names = [n for n, _ in specs]
    header, done = finished_points(path, params, names) if path is not None else (None, {})
    columns = header if header is not None else (
        None if deck else [*params.names, *names, *([ERROR] if errors == "record" else [])])
    book = _Book(params, errors, RowFile(path, header, columns) if path is not None else None,
                 done, ProgressBar(progress, 0, len(params.points), unit="points"), verbose)
    try:
        todo = [k for k in range(len(params.points)) if k not in book.results]
        book.bar.first = len(params.points) - len(todo)
        base = _Task(scene, (), (), steps, record_every, specs, guard)
        if deck:  # grouped into ensembles within each chunk, where it runs
            tasks = _split(base, params, [[(k, None) for k in todo]], chunk_size, executor)
        else:
            tasks = _chunks(base, params, todo, book, chunk_size, executor)
        if executor is None:
            for task in tasks:
                book.take(run_task(task))
        else:
            _submit_all(executor, tasks, book)
    finally:
        book.close()
    book.bar.update(len(params.points), final=True)
    observed = book.observed(names)
    rows = [book.results[k] for k in range(len(params.points))]
    return SweepTable.from_rows(params.names, params.dtypes, observed, rows,
                                with_error=errors == "record")


def _deck_path(scene: str | os.PathLike[str], params: ParameterSets,
               steps: int | None) -> str:
    if not isinstance(scene, (str, os.PathLike)):
        raise InputError("`scene` must be a callable building a Simulation or the path of a "
                         f"LIGGGHTS deck, got {type(scene).__name__}")
    if steps is not None:
        raise InputError("`steps` applies to Python scenes; a deck runs its own run commands")
    if not Path(scene).is_file():
        raise InputError(f"`scene`: {os.fspath(scene)}: no such deck (file)")
    for name in params.names:
        if any(c not in _NAME for c in name):
            raise InputError(f"`grid`: {name!r} cannot be a LIGGGHTS variable (letters, digits "
                             "and underscores only)")
    return os.fspath(scene)


def _chunks(base: _Task, params: ParameterSets, todo: list[int], book: _Book,
            chunk_size: int | None, executor: Any) -> list[_Task]:
    """The chunks of a Python scene: built here, grouped by ensemble key, split."""
    assert callable(base.scene)
    groups: dict[Any, list[tuple[int, Simulation]]] = {}
    for k in todo:
        try:
            sim = _build(base.scene, params.points[k])
        except Exception as exc:
            out = _Outcome()
            out.fail(k, exc)
            book.take(out)
            continue
        groups.setdefault(ensemble_key(sim), []).append((k, sim))
    return _split(base, params, list(groups.values()), chunk_size, executor)


def _split(base: _Task, params: ParameterSets,
           groups: Sequence[Sequence[tuple[int, Simulation | None]]], chunk_size: int | None,
           executor: Any) -> list[_Task]:
    """Each group's chunks: at most ``chunk_size`` points, with an executor also at most a
    worker's share of the group; the built simulations go along in-process only."""
    tasks = []
    for members in groups:
        size = chunk_size or MAX_CHUNK
        if executor is not None and chunk_size is None:
            size = min(size, math.ceil(len(members) / _workers(executor)))
        for a in range(0, len(members), size):
            part = members[a:a + size]
            built = executor is None and all(s is not None for _, s in part)
            tasks.append(replace(base, indices=tuple(k for k, _ in part),
                                 points=tuple(params.points[k] for k, _ in part),
                                 sims=tuple(s for _, s in part) if built else None))
    return tasks


def _workers(executor: Any) -> int:
    """How many chunks ``executor`` runs at once (1 when it does not say)."""
    n = getattr(executor, "_max_workers", None)  # concurrent.futures executors
    if n is None and callable(getattr(executor, "nthreads", None)):  # dask.distributed.Client
        n = sum(executor.nthreads().values())
    return max(1, int(n or 1))


def _submit_all(executor: Any, tasks: list[_Task], book: _Book) -> None:
    futures = [executor.submit(run_remote, task) for task in tasks]
    try:
        for fut in _completed(executor, futures):
            book.take(fut.result())
    finally:
        for fut in futures:
            fut.cancel()


def _completed(executor: Any, futures: list[Any]) -> Iterator[Any]:
    """The futures as they finish (in submission order for an unknown kind of future)."""
    if all(isinstance(f, cf.Future) for f in futures):
        return cf.as_completed(futures)
    if type(executor).__module__.split(".")[0] == "distributed":
        from distributed import as_completed

        return iter(as_completed(futures))
    return iter(futures)


class _Book:
    """The results so far: rows by point, the file, the bar and the failure policy."""

    def __init__(self, params: ParameterSets, errors: str, file: RowFile | None,
                 done: Mapping[tuple, dict], bar: ProgressBar, verbose: bool = False) -> None:
        self.params, self.errors, self.file, self.bar = params, errors, file, bar
        self.verbose = verbose
        self.results: dict[int, dict[str, Any]] = {}
        self.waiting: list[dict[str, Any]] = []  # a deck's failures before its first row
        for k in range(len(params.points)):
            row = done.get(params.key(k))
            if row is not None:
                self.results[k] = row

    def take(self, out: _Outcome) -> None:
        """Record a chunk's rows (written to the file), then act on its failures."""
        if self.verbose:
            for note in out.notes:
                print(f"epsd3 sweep: {note}", file=sys.stderr)
        for k, values in out.rows:
            self._keep(k, {**self.params.points[k], **values})
        for k, text, exc in out.failures:
            if self.errors == "raise":
                raise SweepPointError(k, self.params.points[k], text) from exc
            self._keep(k, {**self.params.points[k], ERROR: text})
        self.bar.update(len(self.results))

    def _keep(self, k: int, row: dict[str, Any]) -> None:
        self.results[k] = row
        if self.file is None:
            return
        if self.file.columns is None and ERROR in row:  # a deck's columns come with a row
            self.waiting.append(row)
            return
        if self.file.columns is None and self.errors == "record":
            row = {**row, ERROR: ""}
        self.file.write(row)
        for early in self.waiting:
            self.file.write(early)
        self.waiting.clear()

    def observed(self, names: Sequence[str]) -> list[str]:
        """The observable columns: a deck's thermo columns (first seen first), then ``names``."""
        seen = dict.fromkeys(c for k in sorted(self.results) for c in self.results[k]
                             if c.startswith(THERMO) and c not in self.params.names)
        return [*seen, *names]

    def close(self) -> None:
        if self.file is not None:
            for early in self.waiting:  # no point of the deck ran: its failures alone
                if self.file.columns is None:
                    self.file.columns = list(early)
                self.file.write(early)
            self.file.close()
