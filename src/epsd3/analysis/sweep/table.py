"""The table of a sweep: one row per parameter set, as a NumPy structured array.

:class:`SweepTable` holds the parameter columns (int64, float64 or strings) and then the
observables (float64; NaN where a point has no value, e.g. a sphere that never stops), and,
when a sweep records failures instead of raising, an ``error`` column (the message; empty
for a point that ran). It writes and reads CSV (every float as its shortest exact text,
so a table read back is the same bits) and Parquet (with pyarrow, the ``parquet`` extra).
"""

from __future__ import annotations

import contextlib
import csv
import os
from collections.abc import Iterator, Mapping, Sequence
from typing import Any, TextIO

import numpy as np

from epsd3.analysis.sweep.grid import canonical
from epsd3.errors import InputError

__all__ = ["ERROR", "SweepTable"]

#: The column of a point's failure message (``errors="record"``).
ERROR = "error"
#: The file metadata entry naming the parameter columns (Parquet).
_PARAMETERS_KEY = b"epsd3.sweep.parameters"


class SweepTable:
    """One row per parameter set: the parameters, then the observables.

    Parameters
    ----------
    data : numpy structured array, shape (n,)
        The rows; its field names are the columns.
    parameters : sequence of str
        Which fields are the parameters (the first ones).

    Examples
    --------
    >>> table["rmu"], table["stop"]  # doctest: +SKIP
    >>> table.to_csv("sweep.csv"); SweepTable.read_csv("sweep.csv", ["rmu"])  # doctest: +SKIP
    """

    def __init__(self, data: np.ndarray, parameters: Sequence[str]) -> None:
        if data.dtype.names is None:
            raise InputError("`data` must be a structured array")
        missing = [p for p in parameters if p not in data.dtype.names]
        if missing:
            raise InputError(f"`parameters` {missing} are not columns of `data`")
        self._data = data
        self.parameters = tuple(parameters)

    # ------------------------------------------------------------------ access
    @property
    def columns(self) -> tuple[str, ...]:
        """Every column, parameters first."""
        return tuple(self._data.dtype.names or ())

    @property
    def observables(self) -> tuple[str, ...]:
        """The measured columns (everything but the parameters and ``error``)."""
        return tuple(c for c in self.columns if c not in self.parameters and c != ERROR)

    def __len__(self) -> int:
        return int(self._data.shape[0])

    def __getitem__(self, column: str) -> np.ndarray:
        """A copy of one column."""
        if column not in self.columns:
            raise KeyError(f"{column!r} is not a column (columns: {', '.join(self.columns)})")
        return self._data[column].copy()

    def as_array(self) -> np.ndarray:
        """A copy of the structured array."""
        return self._data.copy()

    def __array__(self, dtype: Any = None, copy: bool | None = None) -> np.ndarray:
        return self._data.astype(dtype) if dtype is not None else self._data.copy()

    def rows(self) -> Iterator[dict[str, Any]]:
        """Each row as ``{column: value}`` (Python numbers and strings)."""
        for row in self._data:
            yield {c: row[c].item() for c in self.columns}

    def identical(self, other: SweepTable) -> bool:
        """Same columns, parameters and bits in every cell (NaN included)."""
        return (self.parameters == other.parameters and self._data.dtype == other._data.dtype
                and self._data.tobytes() == other._data.tobytes())

    def __repr__(self) -> str:
        shown = min(len(self), 10)
        lines = [", ".join(self.columns)]
        for row in self._data[:shown]:
            lines.append(", ".join(_text(row[c].item()) for c in self.columns))
        if shown < len(self):
            lines.append(f"... ({len(self)} rows)")
        return "SweepTable(\n  " + "\n  ".join(lines) + "\n)"

    # ------------------------------------------------------------------ building
    @classmethod
    def from_rows(cls, parameters: Sequence[str], dtypes: Sequence[np.dtype],
                  observables: Sequence[str], rows: Sequence[Mapping[str, Any]], *,
                  with_error: bool = False) -> SweepTable:
        """A table from rows ``{column: value}`` (a missing observable is NaN).

        Parameters
        ----------
        parameters, dtypes : sequence
            The parameter columns and their types.
        observables : sequence of str
            The float columns after them.
        rows : sequence of mapping
        with_error : bool
            Add the ``error`` column (a missing message is ``""``).
        """
        errors = [str(r.get(ERROR, "")) for r in rows]
        fields = [*zip(parameters, dtypes, strict=True),
                  *((o, np.dtype(np.float64)) for o in observables)]
        if with_error:
            fields.append((ERROR, np.dtype(f"U{max([1, *map(len, errors)])}")))
        data = np.zeros(len(rows), dtype=fields)
        for k, row in enumerate(rows):
            for p in parameters:
                data[p][k] = row[p]
            for o in observables:
                data[o][k] = row.get(o, np.nan)
            if with_error:
                data[ERROR][k] = errors[k]
        return cls(data, parameters)

    # ------------------------------------------------------------------ files
    def to_csv(self, path: str | os.PathLike[str] | TextIO) -> None:
        """Write a header of column names, then one line per row (floats exact).

        ``path`` may also be an open text stream (e.g. ``sys.stdout``).
        """
        with contextlib.ExitStack() as stack:
            out = path if hasattr(path, "write") else stack.enter_context(
                open(path, "w", newline=""))  # type: ignore[arg-type]
            writer = csv.writer(out)  # type: ignore[arg-type]
            writer.writerow(self.columns)
            for row in self._data:
                writer.writerow([_text(row[c].item()) for c in self.columns])

    @classmethod
    def read_csv(cls, path: str | os.PathLike[str], parameters: Sequence[str]) -> SweepTable:
        """Read a table written by :meth:`to_csv` (or by a sweep as it runs).

        A column whose every cell is an integer is int64, a numeric one float64, any other
        a string column (the ``error`` column always is).

        Raises
        ------
        InputError
            For a file without a header, rows of the wrong length, or ``parameters`` that
            are not columns.
        """
        with open(path, newline="") as src:
            lines = list(csv.reader(src))
        if not lines:
            raise InputError(f"{os.fspath(path)}: empty file, no header")
        header, body = lines[0], lines[1:]
        for k, line in enumerate(body, start=2):
            if len(line) != len(header):
                raise InputError(f"{os.fspath(path)}:{k}: {len(line)} values for the "
                                 f"{len(header)} columns of the header")
        columns = list(zip(*body, strict=True)) if body else [() for _ in header]
        arrays = {name: _column(name, list(cells), name in parameters)
                  for name, cells in zip(header, columns, strict=True)}
        return cls._from_columns(arrays, parameters)

    def to_parquet(self, path: str | os.PathLike[str]) -> None:
        """Write a Parquet file (needs pyarrow: ``pip install 'epsd3[parquet]'``)."""
        pa, pq = _pyarrow()
        table = pa.table({c: self._data[c] for c in self.columns})
        meta = {_PARAMETERS_KEY: ",".join(self.parameters).encode()}
        pq.write_table(table.replace_schema_metadata(meta), path)

    @classmethod
    def read_parquet(cls, path: str | os.PathLike[str]) -> SweepTable:
        """Read a file written by :meth:`to_parquet`."""
        _, pq = _pyarrow()
        table = pq.read_table(path)
        meta = table.schema.metadata or {}
        if _PARAMETERS_KEY not in meta:
            raise InputError(f"{os.fspath(path)}: not a sweep table (no parameter list in its "
                             "metadata)")
        parameters = meta[_PARAMETERS_KEY].decode().split(",")
        arrays = {}
        for name in table.column_names:
            values = table.column(name).to_numpy(zero_copy_only=False)
            if values.dtype == object:
                values = _strings(list(values))
            arrays[name] = values
        return cls._from_columns(arrays, parameters)

    @classmethod
    def _from_columns(cls, arrays: Mapping[str, np.ndarray],
                      parameters: Sequence[str]) -> SweepTable:
        missing = [p for p in parameters if p not in arrays]
        if missing:
            raise InputError(f"the parameters {missing} are not columns of the table "
                             f"(columns: {', '.join(arrays)})")
        n = len(next(iter(arrays.values()))) if arrays else 0
        data = np.zeros(n, dtype=[(name, a.dtype) for name, a in arrays.items()])
        for name, a in arrays.items():
            data[name] = a
        return cls(data, parameters)


def _text(value: Any) -> str:
    return canonical(value) if isinstance(value, (float, int, str)) else str(value)


def _strings(cells: list[str]) -> np.ndarray:
    return np.array(cells, dtype=f"U{max([1, *map(len, cells)])}")


def _column(name: str, cells: list[str], parameter: bool) -> np.ndarray:
    """A CSV column as int64, float64 or strings (see :meth:`SweepTable.read_csv`)."""
    if name == ERROR:
        return _strings(cells)
    try:
        if parameter and cells and all(c.lstrip("+-").isdigit() for c in cells):
            return np.array([int(c) for c in cells], dtype=np.int64)
        return np.array([float(c) for c in cells], dtype=np.float64)
    except ValueError:
        return _strings(cells)


def _pyarrow() -> tuple[Any, Any]:
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise InputError("Parquet files need pyarrow: pip install 'epsd3[parquet]'") from None
    return pa, pq
