"""How far two runs' dumps part, column by column: the numbers behind ``epsd3 compare``.

:func:`column_deviation` takes the values of each dumped column at each step, ``(k, n)``
arrays of a run ``a`` and a reference ``b`` aligned row by row, and measures per column the
largest difference scaled by the reference column's range, the step where it is largest and
the first step where it exceeds the tolerance. :func:`frames_deviation` does the same for two
lists of :class:`~epsd3.liggghts.dump_read.DumpFrame` (two dump files of the same script):
it aligns the steps and, where there is an ``id`` column, the atoms, and refuses two dumps
that do not hold the same steps, atoms or columns. :meth:`Deviation.report` is the table a
reader reads first: the first failing column and step at the top.

Scaling by the range (max - min over every step and row of the reference) makes one
tolerance fit every column: a position that travels 0.18 m and a torque of 1e-5 N m are both
judged by their own span, and a column that starts at zero (a force before the first contact)
does not divide by zero. A column that never changes (``type``, a radius) falls back to its
largest magnitude, and a column of zeros to 1 (its absolute difference).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from epsd3.errors import InputError

if TYPE_CHECKING:
    from epsd3.liggghts.dump_read import DumpFrame

__all__ = ["ColumnDeviation", "Deviation", "column_deviation", "format_table", "frames_deviation"]


@dataclass(frozen=True)
class ColumnDeviation:
    """The deviation of one dumped column.

    Attributes
    ----------
    column : str
        The column's name as the dump header writes it (``x``, ``c_pgl[13]``).
    max_scaled : float
        ``max |a - b| / scale`` over every step and row (``inf`` where one value is NaN or
        infinite and the other is not).
    scale : float
        The reference column's range, in the column's unit (see :func:`column_deviation`).
    worst_step : int
        The step of ``max_scaled`` (the first such step).
    first_step_over : int or None
        The first step where the scaled difference exceeds ``tolerance``; None if none does.
    tolerance : float
        The largest scaled difference that passes.
    """

    column: str
    max_scaled: float
    scale: float
    worst_step: int
    first_step_over: int | None
    tolerance: float

    @property
    def passed(self) -> bool:
        """Whether the column stays within its tolerance at every step."""
        return self.first_step_over is None


@dataclass(frozen=True)
class Deviation:
    """The deviation of every compared column of two runs.

    Attributes
    ----------
    columns : tuple of ColumnDeviation
        In the order compared (the dump's column order).
    passed : bool
        Every column stays within its tolerance at every step.
    """

    columns: tuple[ColumnDeviation, ...]
    passed: bool

    def first_failure(self) -> ColumnDeviation | None:
        """The column that exceeds its tolerance first (earliest step, then column order)."""
        failing = [c for c in self.columns if c.first_step_over is not None]
        return min(failing, key=lambda c: c.first_step_over) if failing else None

    def report(self) -> str:
        """A plain-text table, one row per column, under a line that names the verdict.

        The first line says ``PASS`` or names the first failing column, the step where it
        first exceeds its tolerance and by how much at the worst step; then one row per
        column: the largest difference scaled by the range, the range, the largest
        absolute difference, the worst step and the first step over the tolerance.
        """
        first = self.first_failure()
        if not self.columns:
            head = "PASS: no columns compared"
        elif first is None and all(c.max_scaled == 0.0 for c in self.columns):
            head = f"PASS: {len(self.columns)} columns identical at every step"
        elif first is None:
            worst = max(self.columns, key=lambda c: c.max_scaled)
            head = (f"PASS: {len(self.columns)} columns within the tolerance at every step "
                    f"(largest: {worst.column}, {worst.max_scaled:.3g} of its range at step "
                    f"{worst.worst_step})")
        else:
            failed = sum(not c.passed for c in self.columns)
            head = (f"FAIL: column {first.column} first exceeds the tolerance "
                    f"{first.tolerance:.3g} at step {first.first_step_over}; worst "
                    f"{first.max_scaled:.3g} of its range at step {first.worst_step} "
                    f"({failed} of {len(self.columns)} columns fail)")
        header = ("column", "max |a-b|/range", "range", "max |a-b|", "worst step",
                  "first step over")
        rows = [header] + [
            (c.column, f"{c.max_scaled:.3g}", f"{c.scale:.6g}",
             f"{c.max_scaled * c.scale:.3g}", str(c.worst_step),
             "-" if c.first_step_over is None else str(c.first_step_over))
            for c in self.columns]
        return f"{head}\n\n{format_table(rows)}"


def format_table(rows: Sequence[Sequence[str]]) -> str:
    """Rows of cells as aligned plain text: the first column left, the others right.

    Parameters
    ----------
    rows : sequence of sequence of str
        The header first; every row as long as the header.

    Returns
    -------
    str
        One line per row, cells two blanks apart, each line ending in a newline.
    """
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    return "".join(
        "  ".join(cell.ljust(w) if i == 0 else cell.rjust(w)
                  for i, (cell, w) in enumerate(zip(row, widths, strict=True))).rstrip() + "\n"
        for row in rows)


def _scale(b: np.ndarray) -> float:
    """The range of the finite values of ``b``; else its largest magnitude; else 1."""
    finite = b[np.isfinite(b)]
    if finite.size == 0:
        return 1.0
    span = float(finite.max() - finite.min())
    if span > 0.0:
        return span
    top = float(np.abs(finite).max())
    return top if top > 0.0 else 1.0


def _difference(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``|a - b|`` where equal values (infinities and NaN pairs included) differ by 0 and a
    NaN or infinity against anything else by ``inf``."""
    with np.errstate(invalid="ignore"):
        diff = np.abs(a - b)
    diff[a == b] = 0.0
    nan = np.isnan(diff)
    if nan.any():
        both = np.isnan(a) & np.isnan(b)
        diff[nan & both] = 0.0
        diff[nan & ~both] = np.inf
    return diff


def _check_tolerance(tolerance: float) -> float:
    tolerance = float(tolerance)
    if not (tolerance >= 0.0 and np.isfinite(tolerance)):
        raise InputError(f"`tolerance` must be a finite number >= 0, got {tolerance!r}")
    return tolerance


def column_deviation(steps: Sequence[int] | np.ndarray, a: Mapping[str, np.ndarray],
                     b: Mapping[str, np.ndarray], *, tolerance: float = 1e-9,
                     columns: Sequence[str] | None = None) -> Deviation:
    """Per column, the largest difference of ``a`` from the reference ``b`` scaled by its range.

    Parameters
    ----------
    steps : sequence of int, length k
        The timestep of each row of the arrays.
    a, b : mapping of str to ndarray, shape (k, n)
        The run and the reference: each column's value at each step (rows) and atom or
        entry (columns), aligned (row ``i`` of both is the same step, column ``j`` the same
        atom). NaN in both at the same place counts as equal (it pads steps with fewer
        entries, see :func:`frames_deviation`).
    tolerance : float, default 1e-9
        The largest ``|a - b| / scale`` that passes (1e-9: the issue's contract for the
        deterministic scenes, about 1e7 float64 round-offs of the column's span).
    columns : sequence of str, optional
        The columns to compare, in this order; by default every column of ``b``.

    Returns
    -------
    Deviation

    Raises
    ------
    InputError
        If a column is missing from ``a`` or ``b``, or the shapes do not match ``steps``.

    Notes
    -----
    ``scale`` is ``max(b) - min(b)`` over every step and row of the finite values of the
    reference; a zero range falls back to ``max |b|``, then to 1 (an absolute difference).
    """
    tolerance = _check_tolerance(tolerance)
    steps = np.asarray(steps, dtype=np.int64).reshape(-1)
    names = list(b) if columns is None else list(columns)
    missing = [(side, n) for side, d in (("a", a), ("b", b)) for n in names if n not in d]
    if missing:
        raise InputError("column(s) missing: " + ", ".join(f"{n} in `{s}`" for s, n in missing))
    result = []
    for name in names:
        va = np.asarray(a[name], dtype=np.float64)
        vb = np.asarray(b[name], dtype=np.float64)
        if va.ndim != 2 or va.shape != vb.shape or va.shape[0] != steps.size:
            raise InputError(f"column {name}: `a` has shape {va.shape} and `b` {vb.shape}; "
                             f"both must be (k, n) with k = {steps.size}, the number of steps")
        scale = _scale(vb)
        per_step = _difference(va, vb).max(axis=1, initial=0.0) / scale
        worst = int(np.argmax(per_step)) if per_step.size else 0
        over = np.flatnonzero(per_step > tolerance)
        result.append(ColumnDeviation(
            column=name, max_scaled=float(per_step[worst]) if per_step.size else 0.0,
            scale=scale, worst_step=int(steps[worst]) if steps.size else 0,
            first_step_over=int(steps[over[0]]) if over.size else None, tolerance=tolerance))
    return Deviation(tuple(result), all(c.passed for c in result))


def _aligned_rows(a: DumpFrame, b: DumpFrame, index: int) -> tuple[np.ndarray, np.ndarray]:
    """Row orders that put the same atom (``id``) or entry (row order) side by side."""
    na = len(next(iter(a.columns.values()), ()))
    nb = len(next(iter(b.columns.values()), ()))
    if "id" not in a.columns or "id" not in b.columns:
        if na != nb:
            raise InputError(f"step {a.step} (frame {index + 1}): {na} entries in the run, "
                             f"{nb} in the reference")
        return np.arange(na), np.arange(nb)
    ia, ib = np.asarray(a.columns["id"]), np.asarray(b.columns["id"])
    oa, ob = np.argsort(ia, kind="stable"), np.argsort(ib, kind="stable")
    if ia.size != ib.size or not np.array_equal(ia[oa], ib[ob]):
        only_a = np.setdiff1d(ia, ib)[:5].tolist()
        only_b = np.setdiff1d(ib, ia)[:5].tolist()
        raise InputError(f"step {a.step}: the atoms differ ({ia.size} in the run, {ib.size} "
                         f"in the reference; ids only in the run: {only_a or 'none'}, only in "
                         f"the reference: {only_b or 'none'})")
    return oa, ob


def frames_deviation(a: Sequence[DumpFrame], b: Sequence[DumpFrame], *,
                     tolerance: float = 1e-9,
                     columns: Sequence[str] | None = None) -> Deviation:
    """:func:`column_deviation` of two dumps of the same script, aligned.

    Parameters
    ----------
    a, b : sequence of DumpFrame
        The run's frames and the reference's (:func:`~epsd3.liggghts.dump_read.read_dump`),
        in step order.
    tolerance : float, default 1e-9
        As :func:`column_deviation`.
    columns : sequence of str, optional
        The columns to compare; by default every column (both dumps must have the same).

    Returns
    -------
    Deviation

    Raises
    ------
    InputError
        If the dumps hold different steps, a step holds different atoms (by ``id``) or a
        different number of entries (``dump local``, no ``id``), or the columns differ; the
        message names the steps, ids or columns.

    Notes
    -----
    Rows are matched by ``id`` when both dumps have that column (sorted), else by their
    order (``dump local`` entries, written in the same order by the same script). Steps with
    fewer entries are padded with NaN on both sides, which :func:`column_deviation` counts as
    equal.
    """
    steps_a, steps_b = [f.step for f in a], [f.step for f in b]
    if steps_a != steps_b:
        only_a = sorted(set(steps_a) - set(steps_b))[:5]
        only_b = sorted(set(steps_b) - set(steps_a))[:5]
        raise InputError(f"the dumps hold different steps ({len(steps_a)} frames in the run, "
                         f"{len(steps_b)} in the reference; steps only in the run: "
                         f"{only_a or 'none'}, only in the reference: {only_b or 'none'})")
    names_a = list(a[0].columns) if a else []
    names_b = list(b[0].columns) if b else []
    for frames in (a, b):
        for f in frames:
            if list(f.columns) != list(frames[0].columns):
                raise InputError(f"step {f.step}: the columns change within one dump")
    if columns is None:
        if set(names_a) != set(names_b):
            raise InputError(
                "the dumps have different columns (only in the run: "
                f"{[n for n in names_a if n not in names_b] or 'none'}, only in the reference: "
                f"{[n for n in names_b if n not in names_a] or 'none'})")
        names = names_b
    else:
        names = list(columns)
        missing = [n for n in names if n not in names_a or n not in names_b]
        if missing:
            raise InputError(f"column(s) {missing} not in both dumps (the run has {names_a}, "
                             f"the reference {names_b})")
    orders = [_aligned_rows(fa, fb, i) for i, (fa, fb) in enumerate(zip(a, b, strict=True))]
    width = max((o[0].size for o in orders), default=0)
    stacked_a, stacked_b = {}, {}
    for name in names:
        va = np.full((len(orders), width), np.nan)
        vb = np.full((len(orders), width), np.nan)
        for i, ((oa, ob), fa, fb) in enumerate(zip(orders, a, b, strict=True)):
            va[i, :oa.size] = np.asarray(fa.columns[name], dtype=np.float64)[oa]
            vb[i, :ob.size] = np.asarray(fb.columns[name], dtype=np.float64)[ob]
        stacked_a[name], stacked_b[name] = va, vb
    return column_deviation(steps_b, stacked_a, stacked_b, tolerance=tolerance, columns=names)
