"""The parameter sets of a sweep: a grid (Cartesian product) or a list of points.

:func:`parameter_sets` turns a sweep's ``grid`` into its points, in order, with the type
of each parameter column (:func:`column_dtype`); :func:`point_key` is the key by which a
finished point is found again when an interrupted sweep resumes, and :func:`canonical`
the text of one value in that key and in the table's CSV (so that a value read back from
the CSV has the key it was written with).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from numbers import Integral, Real

import numpy as np

from epsd3.errors import InputError

__all__ = ["ParameterSets", "Value", "canonical", "column_dtype", "parameter_sets", "point_key",
           "typed"]

#: One parameter value: a number or a string (e.g. a deck variable's text).
Value = float | int | str


@dataclass(frozen=True)
class ParameterSets:
    """The points of a sweep.

    Attributes
    ----------
    names : tuple of str
        The parameters, in the order of the grid (of its first point).
    points : tuple of dict
        One per parameter set, in grid order; each value of the column's type (``int``,
        ``float`` or ``str``).
    dtypes : tuple of numpy.dtype
        The table column of each parameter (:func:`column_dtype`).
    """

    names: tuple[str, ...]
    points: tuple[dict[str, Value], ...]
    dtypes: tuple[np.dtype, ...]

    def key(self, k: int) -> tuple[str, ...]:
        """The key of point ``k`` (:func:`point_key`)."""
        return point_key(self.points[k], self.names)


def parameter_sets(grid: Mapping[str, Sequence[Value]] | Sequence[Mapping[str, Value]]
                   ) -> ParameterSets:
    """The parameter names and the points of a sweep's ``grid``.

    Parameters
    ----------
    grid : mapping or sequence of mappings
        ``{name: values}``: the Cartesian product of the values (the last name varies
        fastest, as :func:`itertools.product`); or a sequence of ``{name: value}`` points,
        all with the same names.

    Returns
    -------
    ParameterSets
        A column of ints and floats is a float column.

    Raises
    ------
    InputError
        For an empty grid, a name that is not a string, values that are not a sequence of
        finite numbers or strings, points with different names, or the same point twice.
    """
    if isinstance(grid, Mapping):
        if not grid:
            raise InputError("`grid` names no parameter")
        names = tuple(grid)
        columns = []
        for name in names:
            values = grid[name]
            if isinstance(values, (str, bytes)) or not isinstance(values, (Sequence, np.ndarray)):
                raise InputError(f"`grid[{name!r}]` must be a sequence of values (e.g. a list "
                                 f"or an array), got {type(values).__name__}")
            values = [_value(name, v) for v in np.asarray(values, dtype=object).ravel()]
            if not values:
                raise InputError(f"`grid[{name!r}]` has no values")
            columns.append(values)
        points = [dict(zip(names, combo, strict=True)) for combo in itertools.product(*columns)]
    elif isinstance(grid, Sequence) and not isinstance(grid, (str, bytes)):
        if not grid:
            raise InputError("`grid` has no points")
        if not all(isinstance(p, Mapping) for p in grid):
            raise InputError("`grid` must be a mapping of name -> values or a sequence of "
                             "mappings name -> value (the points)")
        names = tuple(grid[0])
        if not names:
            raise InputError("`grid[0]` names no parameter")
        points = []
        for k, point in enumerate(grid):
            if set(point) != set(names):
                raise InputError(f"`grid[{k}]` has the parameters {sorted(point)}, "
                                 f"`grid[0]` {sorted(names)}: every point needs the same names")
            points.append({n: _value(n, point[n]) for n in names})
    else:
        raise InputError("`grid` must be a mapping of name -> values or a sequence of "
                         f"mappings name -> value, got {type(grid).__name__}")
    dtypes = []
    for name in names:
        if not isinstance(name, str) or not name:
            raise InputError(f"`grid`: parameter names must be non-empty strings, got {name!r}")
        dtypes.append(column_dtype(name, [p[name] for p in points]))
        if dtypes[-1].kind == "f":
            for p in points:
                p[name] = float(p[name])
    seen: dict[tuple[str, ...], int] = {}
    for k, point in enumerate(points):
        key = point_key(point, names)
        if key in seen:
            raise InputError(f"`grid` has the point {point} twice (points {seen[key]} and {k})")
        seen[key] = k
    return ParameterSets(names, tuple(points), tuple(dtypes))


def _value(name: str, value: object) -> Value:
    if isinstance(value, (bool, np.bool_)):
        raise InputError(f"`grid[{name!r}]`: {value!r} is a bool; use 0 and 1")
    if isinstance(value, str):
        return value
    if isinstance(value, Integral):
        return int(value)
    if isinstance(value, Real):
        v = float(value)
        if not math.isfinite(v):
            raise InputError(f"`grid[{name!r}]`: {value!r} is not finite")
        return v
    raise InputError(f"`grid[{name!r}]`: {value!r} is neither a number nor a string")


def column_dtype(name: str, values: Sequence[Value]) -> np.dtype:
    """The table column of one parameter: int64, float64 or a string type.

    Raises
    ------
    InputError
        When the values mix numbers and strings.
    """
    kinds = {str if isinstance(v, str) else int if isinstance(v, int) else float
             for v in values}
    if kinds == {str}:
        return np.dtype(f"U{max(1, max(len(v) for v in values))}")  # type: ignore[arg-type]
    if str in kinds:
        raise InputError(f"`grid[{name!r}]` mixes numbers and strings")
    return np.dtype(np.int64) if kinds == {int} else np.dtype(np.float64)


def canonical(value: Value) -> str:
    """The text of a value in keys and CSV files: ``repr`` of a float (it reads back to the
    same bits), the digits of an int, a string as it is."""
    return repr(float(value)) if isinstance(value, float) else str(value)


def typed(text: str, dtype: np.dtype) -> Value:
    """The value of a parameter column read back from its CSV text.

    Raises
    ------
    ValueError
        When ``text`` is not a number of the column's type.
    """
    if dtype.kind == "U":
        return text
    return int(text) if dtype.kind == "i" else float(text)


def point_key(point: Mapping[str, Value], names: Sequence[str]) -> tuple[str, ...]:
    """The key of a point: the canonical text of each parameter, in ``names`` order."""
    return tuple(canonical(point[n]) for n in names)
