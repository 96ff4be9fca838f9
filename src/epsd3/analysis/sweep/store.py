"""The file a sweep writes as it runs, and what an interrupted sweep finds in it.

A sweep given ``path`` appends one CSV line per finished point and flushes it
(:class:`RowFile`), so that the file holds every point finished before an interruption
(a kill, a power cut, Ctrl-C). Run again with the same ``path``, the sweep reads the file
(:func:`finished_points`), takes each point found there with its values and runs only the
others. A point is found by its key (:func:`~epsd3.analysis.sweep.grid.point_key`: the exact
text of its parameter values), so a resumed sweep may have a grid with more or fewer points;
a line cut short by the interruption is dropped (and cut off the file); a point recorded
with an error is run again.
"""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from epsd3.analysis.sweep.grid import ParameterSets, canonical, point_key, typed
from epsd3.analysis.sweep.table import ERROR
from epsd3.errors import InputError

__all__ = ["RowFile", "finished_points"]


def finished_points(path: str | os.PathLike[str], params: ParameterSets,
                    required: Sequence[str]) -> tuple[list[str] | None, dict[tuple, dict]]:
    """The header and the finished rows (by point key) of a sweep's file, if it exists.

    Parameters
    ----------
    path : path-like
        The sweep's CSV file (absent or empty: nothing is finished).
    params : ParameterSets
        The sweep's points (their names and column types).
    required : sequence of str
        Observable columns the file must have (those the sweep asks for).

    Returns
    -------
    header : list of str or None
        The columns of the file (None when there is no file yet).
    rows : dict
        Point key -> ``{column: value}`` of each point finished without error (the last
        line of a point that is there twice).

    Raises
    ------
    InputError
        When the file is not a table of this sweep: columns missing, or a parameter value
        that is not of its column's type.
    """
    file = Path(path)
    if not file.exists() or file.stat().st_size == 0:
        return None, {}
    raw = file.read_bytes()
    if not raw.endswith(b"\n"):  # the last line was being written when the sweep stopped
        raw = raw[:raw.rfind(b"\n") + 1]
        with open(file, "r+b") as out:
            out.truncate(len(raw))
    lines = list(csv.reader(io.StringIO(raw.decode("utf-8"), newline="")))
    if not lines:
        return None, {}
    header = lines[0]
    missing = [c for c in (*params.names, *required) if c not in header]
    if missing:
        raise InputError(f"{file}: the file holds another sweep's table (no column "
                         f"{', '.join(missing)}); give another `path` or remove it")
    where = {c: header.index(c) for c in header}
    rows: dict[tuple, dict] = {}
    for number, line in enumerate(lines[1:], start=2):
        if len(line) != len(header):
            raise InputError(f"{file}:{number}: {len(line)} values for the {len(header)} "
                             "columns of the header")
        if ERROR in where and line[where[ERROR]]:
            continue
        row: dict[str, Any] = {}
        try:
            for name, dtype in zip(params.names, params.dtypes, strict=True):
                row[name] = typed(line[where[name]], dtype)
            for name in header:
                if name not in params.names and name != ERROR:
                    row[name] = float(line[where[name]])
        except ValueError as exc:
            raise InputError(f"{file}:{number}: {exc} (not a value of this sweep's "
                             "parameters)") from None
        rows[point_key(row, params.names)] = row
    return header, rows


class RowFile:
    """Appends finished points to a sweep's CSV file, one flushed line each.

    Parameters
    ----------
    path : path-like
    header : list of str or None
        The columns already in the file (None: the header is written with the first row,
        whose columns it takes when ``columns`` is not given).
    columns : sequence of str, optional
        The columns, when known before the first row.
    """

    def __init__(self, path: str | os.PathLike[str], header: list[str] | None,
                 columns: Sequence[str] | None = None) -> None:
        self.path = Path(path)
        self.header = header
        self.columns = header if header is not None else (
            list(columns) if columns is not None else None)
        self._out = open(self.path, "a", newline="")  # noqa: SIM115 (closed by close())
        self._csv = csv.writer(self._out)

    def write(self, row: Mapping[str, Any]) -> None:
        """Append one row (a column it lacks is written as ``nan``, or empty for ``error``)."""
        if self.columns is None:
            self.columns = list(row)
        if self.header is None:
            self._csv.writerow(self.columns)
            self.header = self.columns
        self._csv.writerow([canonical(row[c]) if c in row else ("" if c == ERROR else "nan")
                            for c in self.columns])
        self._out.flush()

    def close(self) -> None:
        """Close the file."""
        self._out.close()
