"""The numbers behind ``epsd3 compare``: :mod:`epsd3.analysis.deviation` (columns scaled by
their range) and :mod:`epsd3.analysis.dump_statistics` (bulk statistics of a dumped step)."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from epsd3.analysis import dump_statistics as ds
from epsd3.analysis.deviation import column_deviation, frames_deviation
from epsd3.errors import InputError
from epsd3.liggghts.dump_read import DumpFrame, read_dump

DATA = Path(__file__).parent / "data"
BOX = np.zeros((3, 2))


def _frames(steps: list[int], ids: list[list[int]], x: list[list[float]]) -> list[DumpFrame]:
    return [DumpFrame(s, BOX, {"id": np.array(i, np.int64), "x": np.array(v, np.float64)})
            for s, i, v in zip(steps, ids, x, strict=True)]


def test_the_difference_is_scaled_by_the_reference_range() -> None:
    steps = [0, 10, 20]
    b = {"x": np.array([[0.0, 1.0], [2.0, 3.0], [4.0, 5.0]])}  # range 5
    a = {"x": b["x"] + np.array([[0.0, 0.0], [0.0, 1e-9], [0.0, 5e-8]])}
    dev = column_deviation(steps, a, b, tolerance=1e-9)
    (col,) = dev.columns
    assert col.scale == 5.0
    assert col.max_scaled == pytest.approx(1e-8, rel=1e-6)  # 5e-8 / 5
    assert col.worst_step == 20
    assert col.first_step_over == 20  # 1e-9 / 5 = 2e-10 at step 10 is within 1e-9
    assert not dev.passed
    assert column_deviation(steps, a, b, tolerance=1e-8 * (1 + 1e-6)).passed


@pytest.mark.parametrize(("values", "scale"), [
    ([[3.0, 3.0], [3.0, 3.0]], 3.0),      # no range: the largest magnitude
    ([[-2.0, -2.0], [-2.0, -2.0]], 2.0),
    ([[0.0, 0.0], [0.0, 0.0]], 1.0),      # zeros: an absolute difference
    ([[np.nan, 1.0], [2.0, np.inf]], 1.0),  # only finite values count
])
def test_a_zero_range_falls_back_to_the_magnitude_then_to_one(values: list, scale: float
                                                               ) -> None:
    b = {"c": np.array(values)}
    assert column_deviation([0, 1], b, b).columns[0].scale == scale


def test_nan_and_infinity_match_themselves_and_nothing_else() -> None:
    b = {"c": np.array([[np.nan, np.inf, 1.0]])}
    assert column_deviation([0], b, {"c": b["c"].copy()}).passed
    dev = column_deviation([0], {"c": np.array([[np.nan, np.inf, np.nan]])}, b)
    assert dev.columns[0].max_scaled == math.inf
    assert dev.columns[0].first_step_over == 0


def test_frames_are_aligned_by_id_and_the_report_names_the_first_failure() -> None:
    b = _frames([0, 5, 9], [[1, 2], [1, 2], [1, 2]], [[0.0, 1.0], [0.0, 1.0], [0.0, 2.0]])
    a = _frames([0, 5, 9], [[2, 1], [2, 1], [1, 2]], [[1.0, 0.0], [1.0 + 2e-3, 0.0],
                                                      [0.0, 2.0]])
    dev = frames_deviation(a, b)
    x = dev.columns[1]
    assert (x.column, x.worst_step, x.first_step_over) == ("x", 5, 5)
    assert x.max_scaled == pytest.approx(1e-3, rel=1e-9)  # 2e-3 over the range 2
    assert dev.columns[0].max_scaled == 0.0  # ids sorted: identical
    head = dev.report().splitlines()[0]
    assert head.startswith("FAIL: column x first exceeds the tolerance 1e-09 at step 5")
    assert frames_deviation(b, b).report().startswith("PASS: 2 columns identical")


def test_dump_local_entries_pad_with_nan_that_counts_as_equal() -> None:
    b = [DumpFrame(0, BOX, {"f": np.array([1.0, 2.0])}, style="local"),
         DumpFrame(1, BOX, {"f": np.array([3.0])}, style="local")]
    assert frames_deviation(b, b).passed
    a = [b[0], DumpFrame(1, BOX, {"f": np.array([4.0])}, style="local")]
    assert frames_deviation(a, b).columns[0].max_scaled == 0.5  # 1 over the range 2


@pytest.mark.parametrize(("a", "b", "message"), [
    (_frames([0, 1], [[1], [1]], [[0.0], [0.0]]), _frames([0, 2], [[1], [1]], [[0.0], [0.0]]),
     "different steps"),
    (_frames([0], [[1, 2]], [[0.0, 1.0]]), _frames([0], [[1, 3]], [[0.0, 1.0]]),
     "ids only in the run: [2], only in the reference: [3]"),
    ([DumpFrame(0, BOX, {"id": np.array([1]), "y": np.array([0.0])})],
     _frames([0], [[1]], [[0.0]]), "only in the run: ['y'], only in the reference: ['x']"),
    ([DumpFrame(0, BOX, {"f": np.array([1.0])}, style="local")],
     [DumpFrame(0, BOX, {"f": np.array([1.0, 2.0])}, style="local")],
     "1 entries in the run, 2 in the reference"),
])
def test_misaligned_dumps_are_refused_by_name(a: list, b: list, message: str) -> None:
    with pytest.raises(InputError, match=message.replace("[", r"\[").replace("]", r"\]")):
        frames_deviation(a, b)


def _lattice() -> dict[str, np.ndarray]:
    """Eight spheres of R = 1 on a 2 x 2 x 2 cubic lattice of spacing 2 (touching at 2R:
    not overlapping) above the floor, one of them moving and spinning."""
    g = np.arange(2) * 2.0 + 1.0
    x, y, z = (c.ravel() for c in np.meshgrid(g, g, g, indexing="ij"))
    n = x.size
    cols = {"id": np.arange(1, n + 1), "x": x, "y": y, "z": z, "radius": np.ones(n),
            "mass": np.full(n, 2.0)}
    for c in ("vx", "vy", "vz", "omegax", "omegay", "omegaz"):
        cols[c] = np.zeros(n)
    cols["vx"][0], cols["omegaz"][0] = 3.0, 5.0
    return cols


def test_bed_statistics_of_a_lattice_by_hand() -> None:
    cols = _lattice()
    assert ds.max_z(cols) == 3.0
    assert ds.bed_height(cols) == 4.0  # every top at z + R = 2 or 4: the 95th percentile
    # the bounding box 4 x 4 x 4 holds the eight spheres: 8 (4/3 pi) / 64
    assert ds.solid_fraction(cols) == pytest.approx(8 * 4 / 3 * math.pi / 64, rel=1e-15)
    assert ds.solid_fraction(cols, box=(0, 4, 0, 4, 0, 2)) == pytest.approx(
        4 * 4 / 3 * math.pi / 32, rel=1e-15)  # the bottom four
    assert ds.coordination(cols) == 0.0  # |d| = 2R exactly: touching is not overlapping
    cols["x"] = cols["x"] * 0.999
    assert ds.coordination(cols) == 1.0  # 2 x 4 pairs along x over 8 spheres
    assert ds.coordination(cols, pair_entries=12) == 3.0
    cols["c_n"] = np.arange(8.0)
    assert ds.coordination(cols, contacts="c_n") == 3.5
    # 1/2 m v^2 + 1/2 (2/5 m R^2) w^2 = 9 + 10
    assert ds.kinetic_energy(cols) == pytest.approx(19.0, rel=1e-15)
    cols.pop("mass")
    cols["density"] = np.full(8, 2.0 / (4 / 3 * math.pi))
    assert ds.kinetic_energy(cols) == pytest.approx(19.0, rel=1e-14)


def test_missing_columns_are_named() -> None:
    names = ["id", "x", "y", "z", "vx", "vy", "vz"]
    assert ds.missing_columns("max_z", names) == []
    assert ds.missing_columns("bed_height", names) == ["radius (or diameter)"]
    assert ds.missing_columns("coordination", names, contacts=True) == []
    assert ds.missing_columns("kinetic_energy", [*names, "diameter"]) == [
        "omegax", "omegay", "omegaz", "mass (or density)"]
    with pytest.raises(InputError, match="unknown statistic 'height'"):
        ds.missing_columns("height", names)
    with pytest.raises(InputError, match="column z is not dumped"):
        ds.max_z({"x": np.zeros(1)})


def test_statistics_scale_by_the_step_or_by_the_run() -> None:
    steps = [0, 1, 2]
    b = {"bed_height": np.array([2.0, 1.0, 1.0]), "kinetic_energy": np.array([0.0, 4.0, 0.1])}
    a = {"bed_height": np.array([2.0, 1.01, 1.03]), "kinetic_energy": np.array([0.0, 4.0, 0.2])}
    dev = ds.statistics_deviation(steps, a, b, tolerance=0.02)
    height, energy = dev.statistics
    assert height.max_relative == pytest.approx(0.03, rel=1e-12)  # 0.03 over 1.0 at step 2
    assert (height.worst_step, height.first_step_over) == (2, 2)
    assert energy.max_relative == pytest.approx(0.025, rel=1e-12)  # 0.1 over the run's 4
    assert not dev.passed
    assert dev.report().startswith("FAIL: bed_height first exceeds the relative tolerance "
                                   "0.02 at step 2")


def test_pile_statistics_agree_with_liggghts_own_thermo() -> None:
    """The statistics of LIGGGHTS' dump of the 400-sphere pile at its last step against the
    thermo LIGGGHTS printed there (``%.10g``): ``c_zmax``, ``c_csum`` (the sum of
    ``contact/atom``) and ``ke + c_rke``."""
    frames = read_dump(DATA / "compare_reference/pile_small_epsd3/full/final.dump.gz")
    with open(DATA / "reference/pile_small_epsd3/thermo.csv") as fh:
        thermo = {int(r["step"]): r for r in csv.DictReader(fh)}
    for frame in frames:
        row = thermo[frame.step]
        n = frame.rows
        assert ds.max_z(frame.columns) == pytest.approx(float(row["zmax"]), rel=1e-9)
        assert ds.coordination(frame.columns, contacts="c_cat") * n == float(
            row["sum_contact_atom"])
        ke = float(row["ke_trans"]) + float(row["ke_rot"])
        # 10 printed digits of each part (relative 5e-10 each) plus the dump's round trip
        assert ds.kinetic_energy(frame.columns) == pytest.approx(ke, rel=1e-9, abs=1e-300)
    # the pair contacts from the positions: contact/atom counts the same overlaps
    last = frames[-1].columns
    assert ds.coordination(last) == ds.coordination(last, contacts="c_cat")
