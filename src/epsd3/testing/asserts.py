"""Assert helpers in the style of :mod:`numpy.testing`, for runs compared with LIGGGHTS.

Each helper raises :class:`AssertionError` when the comparison fails, and its message is the
deviation report of :mod:`epsd3.analysis.deviation`: per column the largest difference over
the column's range in the desired (reference) data, the step where it is largest and the first
step over the tolerance, the first failing column named. On success it returns the
:class:`~epsd3.analysis.deviation.Deviation`, so a test can print what it measured.

- :func:`assert_columns_close`: dicts of named columns, or two arrays;
- :func:`assert_trajectory_close`: an epsd3 :class:`~epsd3.dem.simulation.Trajectory` against
  another one or against a reference case's output table;
- :func:`assert_dumps_close`: LIGGGHTS dump files (or frames read from them);
- :func:`assert_bits_equal`: IEEE bit equality, naming the first element that differs.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from epsd3.analysis.deviation import Deviation, column_deviation, frames_deviation
from epsd3.dem.simulation import Trajectory
from epsd3.errors import InputError
from epsd3.liggghts.dump_read import DumpFrame, read_dump
from epsd3.testing.columns import STATE_COLUMNS, Table, trajectory_columns

__all__ = ["assert_bits_equal", "assert_columns_close", "assert_dumps_close",
           "assert_trajectory_close"]

Columns = Mapping[str, ArrayLike]


def _as_columns(data: Columns | ArrayLike, what: str) -> dict[str, NDArray[np.float64]]:
    """Named float64 arrays of shape (k, n) from a dict of columns or one array."""
    items = data.items() if isinstance(data, Mapping) else [("value", data)]
    out = {}
    for name, values in items:
        arr = np.asarray(values, dtype=np.float64)
        if arr.ndim not in (1, 2):
            raise InputError(f"`{what}`: column {name!r} has shape {arr.shape}; give arrays "
                             "of shape (k,) or (k, n): k steps, n rows")
        out[name] = arr.reshape(arr.shape[0], -1)
    return out


def _check(dev: Deviation) -> Deviation:
    if not dev.passed:
        raise AssertionError(dev.report())
    return dev


def assert_columns_close(actual: Columns | ArrayLike, desired: Columns | ArrayLike, *,
                         tolerance: float, steps: ArrayLike | None = None,
                         columns: Sequence[str] | None = None) -> Deviation:
    """Assert that named columns agree to ``tolerance`` of each desired column's range.

    Parameters
    ----------
    actual, desired : dict of str to array_like, or array_like
        Columns of shape (k,) or (k, n) (k steps, n rows: particles or contacts), the same
        names and shapes on both sides; a bare array is one column, ``"value"``. ``desired``
        is the reference: its range (max - min over all steps and rows) scales each column.
    tolerance : float
        The largest allowed ``|actual - desired| / range(desired)`` of any element.
    steps : array_like of int, shape (k,), optional
        The step of each row, named in the report (default ``0 .. k-1``).
    columns : sequence of str, optional
        Compare only these columns (default: all of ``desired``).

    Returns
    -------
    Deviation
        The measured deviation of every column.

    Raises
    ------
    AssertionError
        When a column deviates more than ``tolerance`` (or is NaN where the other is not), or
        the two sides do not have the same columns and shapes; the message is the report.
    """
    a, b = _as_columns(actual, "actual"), _as_columns(desired, "desired")
    names = list(b) if columns is None else list(columns)
    missing = [n for n in names if n not in a]
    if missing:
        raise AssertionError(f"actual has no column {', '.join(map(repr, missing))}; it has "
                             f"{', '.join(map(repr, a))}")
    for name in names:
        if name not in b:
            raise InputError(f"`columns`: desired has no column {name!r}; it has "
                             f"{', '.join(map(repr, b))}")
        if a[name].shape != b[name].shape:
            raise AssertionError(f"column {name!r}: actual has shape {a[name].shape} (steps, "
                                 f"rows), desired {b[name].shape}")
    k = b[names[0]].shape[0] if names else 0
    step = np.arange(k) if steps is None else np.asarray(steps, dtype=np.int64)
    return _check(column_deviation(step, {n: a[n] for n in names}, {n: b[n] for n in names},
                                   tolerance=tolerance))


def _state(data: Trajectory | Table, what: str
           ) -> tuple[NDArray[np.int64], dict[str, NDArray[np.float64]]]:
    if isinstance(data, Trajectory):
        return np.asarray(data.step, dtype=np.int64), trajectory_columns(data)
    if isinstance(data, Table):
        return data.steps, data.state()
    raise InputError(f"`{what}` must be a Trajectory or a Table (a reference case's output, "
                     f"e.g. reference(name).outputs['traj']), not {type(data).__name__}")


def assert_trajectory_close(actual: Trajectory | Table, desired: Trajectory | Table, *,
                            tolerance: float, columns: Sequence[str] = STATE_COLUMNS
                            ) -> Deviation:
    """Assert that a run agrees with a reference run at every step the reference recorded.

    Parameters
    ----------
    actual : Trajectory or Table
        The run under test; it must have recorded every step ``desired`` has (it may hold
        more: an epsd3 run recorded every step against LIGGGHTS' dumped steps).
    desired : Trajectory or Table
        The reference: another trajectory, or a reference case's output table
        (``reference(name).outputs["traj"]``, ``.until(step)`` for a prefix of the run).
    tolerance : float
        The largest allowed deviation over each column's range in ``desired``.
    columns : sequence of str, default :data:`~epsd3.testing.columns.STATE_COLUMNS`
        The ``dump custom`` names compared: ``x`` .. ``z`` (m), ``vx`` .. (m/s), ``omegax``
        .. (rad/s), ``fx`` .. (N), ``tqx`` .. (N m), each over all particles in id order.

    Returns
    -------
    Deviation

    Raises
    ------
    AssertionError
        When ``actual`` misses a step of ``desired`` or has another number of particles, or a
        column deviates more than ``tolerance``; the message is the deviation report.
    """
    a_steps, a = _state(actual, "actual")
    b_steps, b = _state(desired, "desired")
    where = {int(s): k for k, s in enumerate(a_steps)}
    absent = [int(s) for s in b_steps if int(s) not in where]
    if absent:
        raise AssertionError(f"actual has no record of {len(absent)} of the {len(b_steps)} "
                             f"steps of desired, the first {absent[0]} (actual recorded "
                             f"steps {int(a_steps[0])} to {int(a_steps[-1])}): run it longer, "
                             "record every step, or compare a prefix of a reference table "
                             f"(desired.until({int(a_steps[-1])}))")
    rows = [where[int(s)] for s in b_steps]
    return assert_columns_close({n: a[n][rows] for n in columns}, {n: b[n] for n in columns},
                                tolerance=tolerance, steps=b_steps)


def _frames(data: str | os.PathLike[str] | Sequence[DumpFrame]) -> list[DumpFrame]:
    if isinstance(data, (str, os.PathLike)):
        return read_dump(data)
    return list(data)


def assert_dumps_close(actual: str | os.PathLike[str] | Sequence[DumpFrame],
                       reference: str | os.PathLike[str] | Sequence[DumpFrame], *,
                       tolerance: float, columns: Sequence[str] | None = None) -> Deviation:
    """Assert that two LIGGGHTS dumps (``dump custom`` or ``dump local``) agree.

    Parameters
    ----------
    actual, reference : path-like or sequence of DumpFrame
        A dump file (several with a ``*`` in the name, gzip ``.gz`` too) or the frames
        :func:`~epsd3.liggghts.dump_read.read_dump` read from it. Rows are matched by atom id
        (``dump custom``) or by position (``dump local``); the steps must be the same.
    tolerance : float
        The largest allowed deviation over each column's range in ``reference``.
    columns : sequence of str, optional
        The header names compared (default: every column of ``reference``).

    Returns
    -------
    Deviation

    Raises
    ------
    AssertionError
        When the dumps hold other steps, ids or columns, or a column deviates more than
        ``tolerance``; the message names them or is the deviation report.
    ParseError
        When a file is not a LIGGGHTS dump (the message names the file and line).
    """
    a, b = _frames(actual), _frames(reference)
    try:
        dev = frames_deviation(a, b, tolerance=tolerance, columns=columns)
    except InputError as exc:
        raise AssertionError(str(exc)) from exc
    return _check(dev)


def _first_bits_difference(a: NDArray, b: NDArray) -> str | None:
    """Where two arrays of the same shape and dtype differ bit for bit, or None."""
    if a.dtype.kind == "f":
        width = {2: np.uint16, 4: np.uint32, 8: np.uint64}[a.dtype.itemsize]
        ia, ib = np.ascontiguousarray(a).view(width), np.ascontiguousarray(b).view(width)
        differ = ia != ib
    else:
        differ = a != b
    if not differ.any():
        return None
    at = tuple(int(i) for i in np.argwhere(differ)[0])
    index = at if len(at) != 1 else at[0]
    x, y = a[at].item(), b[at].item()
    shown = ((f"{x!r} ({x.hex()})", f"{y!r} ({y.hex()})") if a.dtype.kind == "f"
             else (repr(x), repr(y)))
    return (f"{int(differ.sum())} of {differ.size} elements differ; the first at index "
            f"{index}: actual {shown[0]}, desired {shown[1]}")


def assert_bits_equal(actual: ArrayLike | Mapping[str, ArrayLike],
                      desired: ArrayLike | Mapping[str, ArrayLike]) -> None:
    """Assert IEEE bit equality: same shape, dtype and bits (``-0.0 != 0.0``, a NaN equals
    a NaN of the same payload).

    Parameters
    ----------
    actual, desired : array_like, or dict of str to array_like
        Arrays, or columns under the same names (each compared on its own).

    Raises
    ------
    AssertionError
        Naming the column, the number of differing elements and the first one (index, both
        values and their bits), or the shapes or dtypes that differ.
    """
    if isinstance(desired, Mapping) != isinstance(actual, Mapping):
        raise InputError("`actual` and `desired` must both be arrays or both dicts of columns")
    if isinstance(actual, Mapping) and isinstance(desired, Mapping):
        if set(actual) != set(desired):
            raise AssertionError(
                f"the columns differ: only in actual {sorted(set(actual) - set(desired))}, "
                f"only in desired {sorted(set(desired) - set(actual))}")
        pairs = [(f"column {n!r}: ", actual[n], desired[n]) for n in desired]
    else:
        pairs = [("", actual, desired)]
    for label, x, y in pairs:
        a, b = np.asarray(x), np.asarray(y)
        if a.shape != b.shape or a.dtype != b.dtype:
            raise AssertionError(f"{label}actual is {a.dtype} of shape {a.shape}, desired "
                                 f"{b.dtype} of shape {b.shape}")
        difference = _first_bits_difference(a, b)
        if difference is not None:
            raise AssertionError(label + difference)
