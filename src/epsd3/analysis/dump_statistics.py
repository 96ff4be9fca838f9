"""Bulk statistics of a granular scene from its dumped columns, and how far two runs' part.

A scene of many spheres is chaotic: round-off differences between two programs (a force
summed in another order) grow until single trajectories part, so ``epsd3 compare`` compares
what a user measures on such a scene instead, at each dumped step of a ``dump custom`` file
(:class:`~epsd3.liggghts.dump_read.DumpFrame` columns):

=================  ==============================================================  ========
name               definition                                                      scaled by
=================  ==============================================================  ========
``bed_height``     95th percentile of the sphere tops ``z + R`` (m): the bed's      the step
                   surface, not moved by a few spheres bouncing above it
``max_z``          the highest centre ``z`` (m), LIGGGHTS' ``compute reduce max z``  the step
``solid_fraction`` sphere volume over box volume, counting the spheres whose        the step
                   centre is in the box: a box given, or the bed's bounding box
                   (``x, y``: the spheres' extent; ``z``: their lowest bottom to
                   ``bed_height``)
``coordination``   contacts per sphere: the mean of a dumped contact count           the run
                   (``compute contact/atom``), else ``2 entries / n`` of a dump
                   local of the pairs (``compute pair/gran/local``) at that step,
                   else ``2 pairs / n`` of the touching pairs of the positions
                   (:func:`~epsd3.analysis.measure.touching_pairs`)
``kinetic_energy`` ``sum m v^2 / 2 + I omega^2 / 2`` with ``I = 2/5 m R^2`` (J), the    the run
                   mass from ``mass`` or from ``radius`` and ``density``
=================  ==============================================================  ========

:func:`statistics_deviation` compares two runs' series with a relative tolerance: the
difference at each step over the reference's value at that step (the height and the solid
fraction of a bed are never near zero), or over the reference's largest value over the run
for the two that start or end at zero (no contacts before the first impact; a settled bed at
rest).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from epsd3.analysis.deviation import format_table
from epsd3.analysis.measure import touching_pairs
from epsd3.dem.particles import INERTIA_FACTOR
from epsd3.errors import InputError

if TYPE_CHECKING:
    from epsd3.liggghts.dump_read import DumpFrame

__all__ = [
    "DEFAULT_STATISTICS",
    "STATISTICS",
    "Statistic",
    "StatisticDeviation",
    "StatisticsDeviation",
    "bed_height",
    "coordination",
    "kinetic_energy",
    "max_z",
    "missing_columns",
    "solid_fraction",
    "statistic_series",
    "statistics_deviation",
]

Columns = Mapping[str, np.ndarray]
#: A box ``(xlo, xhi, ylo, yhi, zlo, zhi)`` in m.
Box = tuple[float, float, float, float, float, float]


@dataclass(frozen=True)
class Statistic:
    """One bulk measure of a dumped step.

    Attributes
    ----------
    name : str
        As ``--statistics`` names it.
    unit : str
        SI unit ("" for a ratio).
    per_step : bool
        Its difference is scaled by the reference's value at each step (True) or by the
        reference's largest value over the run (False: it starts or ends at zero).
    """

    name: str
    unit: str
    per_step: bool


#: Every statistic, by name.
STATISTICS: dict[str, Statistic] = {s.name: s for s in (
    Statistic("bed_height", "m", True),
    Statistic("max_z", "m", True),
    Statistic("solid_fraction", "", True),
    Statistic("coordination", "", False),
    Statistic("kinetic_energy", "J", False),
)}
#: What ``epsd3 compare`` measures on a chaotic scene unless told otherwise: the four
#: measures of the issue (those the dumped columns allow).
DEFAULT_STATISTICS = ("bed_height", "solid_fraction", "coordination", "kinetic_energy")


def _column(columns: Columns, name: str) -> np.ndarray:
    if name not in columns:
        raise InputError(f"column {name} is not dumped (dump it: add {name} to the dump "
                         "custom line)")
    return np.asarray(columns[name], dtype=np.float64)


def _radius(columns: Columns) -> np.ndarray:
    if "radius" in columns:
        return np.asarray(columns["radius"], dtype=np.float64)
    if "diameter" in columns:
        return 0.5 * np.asarray(columns["diameter"], dtype=np.float64)
    raise InputError("neither radius nor diameter is dumped (add radius to the dump custom "
                     "line)")


def missing_columns(name: str, names: Sequence[str], *, contacts: bool = False) -> list[str]:
    """The dump columns a statistic needs that ``names`` lacks (empty: it can be measured).

    Parameters
    ----------
    name : str
        A key of :data:`STATISTICS`.
    names : sequence of str
        The dump's column names.
    contacts : bool, default False
        ``coordination`` has a contact count or a pair dump (it then needs no column).
    """
    have = set(names)
    radius = [] if have & {"radius", "diameter"} else ["radius (or diameter)"]
    need = {
        "bed_height": [c for c in ("z",) if c not in have] + radius,
        "max_z": [c for c in ("z",) if c not in have],
        "solid_fraction": [c for c in ("x", "y", "z") if c not in have] + radius,
        "coordination": [] if contacts else [c for c in ("x", "y", "z") if c not in have]
        + radius,
        "kinetic_energy": [c for c in ("vx", "vy", "vz", "omegax", "omegay", "omegaz")
                           if c not in have] + radius
        + ([] if have & {"mass", "density"} else ["mass (or density)"]),
    }
    if name not in need:
        raise InputError(f"unknown statistic {name!r}; the statistics are "
                         + ", ".join(STATISTICS))
    return need[name]


def bed_height(columns: Columns) -> float:
    """The 95th percentile of the sphere tops ``z + R``, in m (columns ``z``, ``radius``)."""
    return float(np.percentile(_column(columns, "z") + _radius(columns), 95.0))


def max_z(columns: Columns) -> float:
    """The highest sphere centre ``z``, in m."""
    return float(_column(columns, "z").max())


def solid_fraction(columns: Columns, *, box: Box | None = None) -> float:
    """Volume of the spheres whose centre is in ``box`` over the box's volume.

    Parameters
    ----------
    columns : mapping of str to ndarray, shape (n,)
        ``x``, ``y``, ``z`` and ``radius`` (or ``diameter``) of one step, in m.
    box : (xlo, xhi, ylo, yhi, zlo, zhi), optional
        In m; by default the bed's bounding box: the spheres' extent in x and y, from their
        lowest bottom to :func:`bed_height` in z.
    """
    x = np.stack([_column(columns, c) for c in ("x", "y", "z")])
    r = _radius(columns)
    if box is None:
        box = (float((x[0] - r).min()), float((x[0] + r).max()),
               float((x[1] - r).min()), float((x[1] + r).max()),
               float((x[2] - r).min()), bed_height(columns))
    lo, hi = np.asarray(box[0::2], dtype=np.float64), np.asarray(box[1::2], dtype=np.float64)
    volume = float(np.prod(hi - lo))
    if not volume > 0.0:
        raise InputError(f"the box {tuple(box)} has no volume (give xlo < xhi, ylo < yhi, "
                         "zlo < zhi)")
    inside = np.all((x >= lo[:, None]) & (x <= hi[:, None]), axis=0)
    return float((4.0 / 3.0 * np.pi * r[inside] ** 3).sum() / volume)


def coordination(columns: Columns, *, contacts: str | None = None,
                 pair_entries: int | None = None) -> float:
    """Contacts per sphere (sphere-sphere contacts; walls not counted).

    Parameters
    ----------
    columns : mapping of str to ndarray, shape (n,)
        One step of a dump custom file.
    contacts : str, optional
        A column of per-atom contact counts (``c_ID`` of ``compute contact/atom``): its mean.
    pair_entries : int, optional
        Otherwise the entries of a dump local of the pairs (``compute pair/gran/local``)
        at that step: ``2 pair_entries / n``.

    Notes
    -----
    Without either, ``2 m / n`` of the ``m`` touching pairs of the positions and radii.
    """
    if contacts is not None:
        return float(_column(columns, contacts).mean())
    if pair_entries is not None:
        n = len(next(iter(columns.values()), ()))
        return 2.0 * pair_entries / n if n else 0.0
    x = np.stack([_column(columns, c) for c in ("x", "y", "z")])
    r = _radius(columns)
    return 2.0 * touching_pairs(x, r)[0].size / r.size if r.size else 0.0


def kinetic_energy(columns: Columns) -> float:
    """Translational and rotational kinetic energy of the dumped spheres, in J.

    The mass is the ``mass`` column, else ``4/3 pi R^3 density``; the moment of inertia
    ``2/5 m R^2`` (a solid sphere, as LIGGGHTS' ``compute erotate/sphere``).
    """
    v = np.stack([_column(columns, c) for c in ("vx", "vy", "vz")])
    w = np.stack([_column(columns, c) for c in ("omegax", "omegay", "omegaz")])
    r = _radius(columns)
    if "mass" in columns:
        m = _column(columns, "mass")
    elif "density" in columns:
        m = 4.0 / 3.0 * np.pi * r**3 * _column(columns, "density")
    else:
        raise InputError("neither mass nor density is dumped (add mass to the dump custom "
                         "line)")
    inertia = INERTIA_FACTOR[3] * m * r**2
    return float(0.5 * (m * np.einsum("ij,ij->j", v, v)).sum()
                 + 0.5 * (inertia * np.einsum("ij,ij->j", w, w)).sum())


def statistic_series(frames: Sequence[DumpFrame], names: Sequence[str], *,
                     contacts: str | None = None,
                     pair_entries: Mapping[int, int] | None = None,
                     box: Box | None = None) -> dict[str, np.ndarray]:
    """Each statistic at each frame of a dump custom file.

    Parameters
    ----------
    frames : sequence of DumpFrame
        In step order.
    names : sequence of str
        Keys of :data:`STATISTICS`.
    contacts : str, optional
        The column of per-atom contact counts, for ``coordination``.
    pair_entries : mapping of int to int, optional
        Step to the entries of a dump local of the pairs at that step, for
        ``coordination`` (used at the steps it holds).
    box : (xlo, xhi, ylo, yhi, zlo, zhi), optional
        For ``solid_fraction``, in m.

    Returns
    -------
    dict of str to ndarray, shape (k,)
    """
    for name in names:
        if name not in STATISTICS:
            raise InputError(f"unknown statistic {name!r}; the statistics are "
                             + ", ".join(STATISTICS))
    entries = pair_entries or {}
    measure: dict[str, Callable[[DumpFrame], float]] = {
        "bed_height": lambda f: bed_height(f.columns),
        "max_z": lambda f: max_z(f.columns),
        "solid_fraction": lambda f: solid_fraction(f.columns, box=box),
        "coordination": lambda f: coordination(f.columns, contacts=contacts,
                                               pair_entries=entries.get(f.step)),
        "kinetic_energy": lambda f: kinetic_energy(f.columns),
    }
    return {name: np.array([measure[name](f) for f in frames], dtype=np.float64)
            for name in names}


@dataclass(frozen=True)
class StatisticDeviation:
    """How far one statistic of a run parts from the reference's.

    Attributes
    ----------
    name : str
        A key of :data:`STATISTICS`.
    max_relative : float
        The largest scaled difference over the steps (see :func:`statistics_deviation`).
    worst_step : int
        Its step.
    run_value, reference_value : float
        The two values at ``worst_step``, in the statistic's unit.
    first_step_over : int or None
        The first step over ``tolerance``; None if there is none.
    tolerance : float
        The relative tolerance.
    """

    name: str
    max_relative: float
    worst_step: int
    run_value: float
    reference_value: float
    first_step_over: int | None
    tolerance: float

    @property
    def passed(self) -> bool:
        """Whether the statistic stays within its tolerance at every step."""
        return self.first_step_over is None


@dataclass(frozen=True)
class StatisticsDeviation:
    """Every compared statistic of two runs.

    Attributes
    ----------
    statistics : tuple of StatisticDeviation
    passed : bool
        Every statistic is within its tolerance at every step.
    """

    statistics: tuple[StatisticDeviation, ...]
    passed: bool

    def report(self) -> str:
        """A table, one row per statistic, under a line naming the first failing one."""
        failing = [s for s in self.statistics if not s.passed]
        if not self.statistics:
            head = "PASS: no statistics compared"
        elif not failing:
            head = f"PASS: {len(self.statistics)} statistics within the tolerance at every step"
        else:
            first = min(failing, key=lambda s: s.first_step_over)
            head = (f"FAIL: {first.name} first exceeds the relative tolerance "
                    f"{first.tolerance:.3g} at step {first.first_step_over}; worst "
                    f"{first.max_relative:.3g} at step {first.worst_step} ({first.run_value:.6g}"
                    f" against {first.reference_value:.6g} {STATISTICS[first.name].unit})")
        rows = [("statistic", "max relative", "worst step", "run", "reference", "unit",
                 "relative to", "first step over")] + [
            (s.name, f"{s.max_relative:.3g}", str(s.worst_step), f"{s.run_value:.6g}",
             f"{s.reference_value:.6g}", STATISTICS[s.name].unit or "-",
             "the step" if STATISTICS[s.name].per_step else "the run's max",
             "-" if s.first_step_over is None else str(s.first_step_over))
            for s in self.statistics]
        return f"{head}\n\n{format_table(rows)}"


def statistics_deviation(steps: Sequence[int] | np.ndarray, a: Mapping[str, np.ndarray],
                         b: Mapping[str, np.ndarray], *,
                         tolerance: float = 0.02) -> StatisticsDeviation:
    """Compare two runs' statistic series (:func:`statistic_series`) step by step.

    Parameters
    ----------
    steps : sequence of int, length k
    a, b : mapping of str to ndarray, shape (k,)
        The run's series and the reference's, by statistic name (those of ``b`` compared).
    tolerance : float, default 0.02
        The largest relative difference that passes. 2 %: the 400-sphere beds of
        ``docs/validation.md`` (section "bed") differ from LIGGGHTS' by 0.1 % (height,
        solid fraction) to 0.8 % (contacts per sphere) at rest; 2 % is 2.4 times the
        largest of that scatter.

    Returns
    -------
    StatisticsDeviation

    Notes
    -----
    The scale of a step's difference ``|a_k - b_k|`` is ``|b_k|`` for a statistic with
    ``per_step`` (the largest ``|b|`` of the run where ``b_k`` is 0) and the largest
    ``|b|`` of the run for the others; 1 when that is 0 too.
    """
    tolerance = float(tolerance)
    if not (tolerance >= 0.0 and np.isfinite(tolerance)):
        raise InputError(f"`tolerance` must be a finite number >= 0, got {tolerance!r}")
    steps = np.asarray(steps, dtype=np.int64).reshape(-1)
    out = []
    for name, vb in b.items():
        vb = np.asarray(vb, dtype=np.float64)
        va = np.asarray(a[name], dtype=np.float64)
        if va.shape != vb.shape or vb.shape != steps.shape:
            raise InputError(f"statistic {name}: {va.shape} run values and {vb.shape} "
                             f"reference values for {steps.size} steps")
        peak = float(np.abs(vb).max(initial=0.0)) or 1.0
        scale = np.where(vb != 0.0, np.abs(vb), peak) if STATISTICS[name].per_step else peak
        with np.errstate(invalid="ignore"):
            rel = np.where(va == vb, 0.0, np.abs(va - vb) / scale)
        rel = np.where(np.isnan(rel), np.inf, rel)
        worst = int(np.argmax(rel)) if rel.size else 0
        over = np.flatnonzero(rel > tolerance)
        out.append(StatisticDeviation(
            name, float(rel[worst]) if rel.size else 0.0,
            int(steps[worst]) if steps.size else 0,
            float(va[worst]) if va.size else float("nan"),
            float(vb[worst]) if vb.size else float("nan"),
            int(steps[over[0]]) if over.size else None, tolerance))
    return StatisticsDeviation(tuple(out), all(s.passed for s in out))
