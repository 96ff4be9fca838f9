"""The angle of repose: the surface fit on synthetic heaps, and the heap deck against LIGGGHTS.

:func:`epsd3.analysis.measure.repose_angle` is checked on cones of known angle built sphere by
sphere (exact surfaces, a flat top and a toe layer, an off-axis heap, a rough surface) and on
bad input. The validation deck of the heap (``validation/heap.py``), made small by
``tests/make_heap.py``, runs with ``epsd3 run`` for 600 steps (40 spheres poured onto the rough
floor, the first contacts included) and its dump is compared with LIGGGHTS' stored one; the
whole sweep is ``python validation/make_report.py --case heap`` (not a test).
"""

from __future__ import annotations

import gzip
import io
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import make_heap
from epsd3.analysis import measure
from epsd3.errors import InputError
from epsd3.liggghts.dump_read import read_dump_text
from epsd3.liggghts.script import run_script

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # the `validation` folder is not installed

from validation import heap  # noqa: E402

DATA = Path(__file__).parent / "data" / "heap"
LIGGGHTS = shutil.which("liggghts")
R = 0.005  # m, the synthetic spheres' radius


def cone(angle: float, *, rng: np.random.Generator, n: int = 3000, height: float = 0.05,
         top: float | None = None, toe: float = 0.0, centre=(0.0, 0.0),
         noise: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Spheres whose tops lie on the cone ``h = height - r tan(angle)`` (degrees; one at the
    apex), plus spheres under it.

    ``top`` cuts the cone flat at that height (a plateau), ``toe`` extends it by a layer of tops
    at that height out to twice the cone's foot; ``noise`` lowers each surface top by a uniform
    draw in [0, noise) (a rough surface).
    """
    slope = math.tan(math.radians(angle))
    foot = height / slope
    r = np.r_[0.0, foot * np.sqrt(rng.random(n))]     # the apex, then uniform over the disc
    if toe:
        r = np.r_[r, foot * (1.0 + np.sqrt(rng.random(n // 2)))]
    theta = 2.0 * np.pi * rng.random(r.size)
    h = np.maximum(height - r * slope, toe)
    if top is not None:
        h = np.minimum(h, top)
    h = h - noise * rng.random(r.size)
    under = rng.random(r.size) * h                    # a sphere under each surface one
    x = np.stack([np.r_[r, r] * np.cos(np.r_[theta, theta]) + centre[0],
                  np.r_[r, r] * np.sin(np.r_[theta, theta]) + centre[1],
                  np.r_[h, under] - R])
    return x, np.full(x.shape[1], R)


@pytest.mark.parametrize("angle", [5.0, 15.0, 25.0, 40.0])
def test_the_fit_recovers_the_angle_of_an_exact_cone(angle: float) -> None:
    """Each column's highest sphere lies on the cone and the fit uses its own distance from
    the axis, so the line is the cone's: the angle to float64 round-off (1e-9 degrees is a
    thousand times the round-off of a slope from ~100 columns)."""
    x, r = cone(angle, rng=np.random.default_rng(1))
    rep = measure.repose_angle(x, r)
    assert rep.angle == pytest.approx(angle, abs=1e-9)
    assert rep.stderr < 1e-9
    assert rep.height == pytest.approx(0.05, rel=1e-12)
    assert rep.columns >= 50
    assert np.all((rep.surface >= 0.2 * rep.height) & (rep.surface <= 0.8 * rep.height))


def test_the_band_leaves_out_a_flat_top_and_a_toe_layer() -> None:
    """A plateau at 90 % of the cone's height and a layer of tops at 10 % out to twice its
    foot: both lie outside the band (20-80 % of the heap height), the slope is exact."""
    x, r = cone(20.0, rng=np.random.default_rng(2), top=0.045, toe=0.0045)
    rep = measure.repose_angle(x, r)
    assert rep.height == pytest.approx(0.045, rel=1e-12)
    assert rep.angle == pytest.approx(20.0, abs=1e-9)
    # with the band reaching down to the toe, the toe's flat cells pull the line flatter
    assert measure.repose_angle(x, r, band=(0.05, 0.8)).angle < 19.9


def test_the_axis_and_the_floor_are_the_callers() -> None:
    x, r = cone(30.0, rng=np.random.default_rng(3), centre=(0.02, -0.01))
    x[2] += 0.004                                     # on a floor whose top is at z = 4 mm
    rep = measure.repose_angle(x, r, centre=(0.02, -0.01), floor=0.004)
    assert rep.angle == pytest.approx(30.0, abs=1e-9)
    assert rep.height == pytest.approx(0.05, rel=1e-12)
    # about the wrong axis the surface is no cone: the columns scatter about a worse line
    off = measure.repose_angle(x, r, floor=0.004)
    assert off.stderr > 0.1 and abs(off.angle - 30.0) > 1.0


@pytest.mark.parametrize("seed", range(5))
def test_a_rough_surface_gives_the_angle_within_its_standard_error(seed: int) -> None:
    """Surface tops lowered by up to one diameter at random (the roughness of a real heap of
    spheres): a uniform lowering shifts the line without tilting it on average, and its
    scatter is what the standard error measures; 3 standard errors is a two-sided 99.7 %
    bound for these five fixed seeds."""
    x, r = cone(20.0, rng=np.random.default_rng(10 + seed), n=1500, noise=2 * R)
    rep = measure.repose_angle(x, r)
    assert 0.05 < rep.stderr < 2.0
    assert abs(rep.angle - 20.0) <= 3.0 * rep.stderr


def test_the_column_width_is_the_callers() -> None:
    x, r = cone(25.0, rng=np.random.default_rng(4))
    wide, narrow = (measure.repose_angle(x, r, width=w) for w in (0.02, 0.005))
    assert wide.angle == pytest.approx(25.0, abs=1e-9)
    assert narrow.angle == pytest.approx(25.0, abs=1e-9)
    assert wide.columns < measure.repose_angle(x, r).columns < narrow.columns


def test_bad_input_is_refused() -> None:
    x, r = cone(20.0, rng=np.random.default_rng(5), n=200)
    with pytest.raises(InputError, match="shape"):
        measure.repose_angle(x[:2], r)
    with pytest.raises(InputError, match="shape"):
        measure.repose_angle(x, r[:-1])
    with pytest.raises(InputError, match="positive"):
        measure.repose_angle(x, -r)
    bad = x.copy()
    bad[0, 0] = np.nan
    with pytest.raises(InputError, match="finite"):
        measure.repose_angle(bad, r)
    for width in (0.0, -0.01, float("nan")):
        with pytest.raises(InputError, match="`width`"):
            measure.repose_angle(x, r, width=width)
    for band in ((0.8, 0.2), (-0.1, 0.5), (0.2, 1.5), (0.5, 0.5)):
        with pytest.raises(InputError, match="`band`"):
            measure.repose_angle(x, r, band=band)
    layer = np.stack([np.linspace(0.0, 0.1, 11), np.zeros(11), np.full(11, R)])
    with pytest.raises(InputError, match="no slope to fit"):   # one flat layer
        measure.repose_angle(layer, np.full(11, R))


# --------------------------------------------------------------------- the deck itself
def read_dump(data: bytes) -> dict[int, np.ndarray]:
    """Step -> rows (n, 12) of a ``dump custom`` of id type radius x y z v omega."""
    return {f.step: f.table() for f in read_dump_text(data)}


def run_small(folder: Path) -> bytes:
    deck = folder / "in.heap_small"
    deck.write_text(make_heap.small_deck())
    run_script(deck, log=io.StringIO())
    return (folder / make_heap.DUMP).read_bytes()


def test_the_stored_small_deck_is_the_generators() -> None:
    assert (DATA / "in.heap_small").read_text() == make_heap.small_deck()


def test_the_validation_decks_are_the_generators(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.setattr(heap, "STORE", tmp_path)
    for path in heap.write_decks():
        stored = ROOT / "validation" / "liggghts" / path.parent.name / path.name
        assert stored.read_text() == path.read_text(), path.name
    assert len(list(tmp_path.iterdir())) == len(heap.RMUS) * len(heap.SEEDS)


def test_the_small_heap_is_liggghts_bits(tmp_path: Path) -> None:
    """600 steps: the floor, the two insertions and the first impacts on the floor, every
    dumped number (``%.17g``) LIGGGHTS' own; the run is still deterministic here."""
    ours = read_dump(run_small(tmp_path))
    theirs = read_dump(gzip.decompress((DATA / f"{make_heap.DUMP}.gz").read_bytes()))
    assert sorted(ours) == sorted(theirs) == list(range(0, make_heap.STEPS + 1, 100))
    for step, rows in theirs.items():
        assert np.array_equal(ours[step], rows), step
    end = theirs[make_heap.STEPS]
    poured = end[:, 1] == 2
    assert poured.sum() == 40
    assert np.abs(end[poured, 9:12]).max() > 0.0  # spinning: there were contacts


@pytest.mark.liggghts
@pytest.mark.skipif(LIGGGHTS is None, reason="liggghts not on PATH")
def test_the_small_heap_live(tmp_path: Path) -> None:
    """The same deck run by the binary today: its dump is epsd3's, byte for byte."""
    ours_dir, theirs_dir = tmp_path / "epsd3", tmp_path / "liggghts"
    ours_dir.mkdir()
    theirs_dir.mkdir()
    ours = run_small(ours_dir)
    (theirs_dir / "in.heap_small").write_text(make_heap.small_deck())
    subprocess.run([LIGGGHTS, "-in", "in.heap_small"], cwd=theirs_dir, capture_output=True,
                   check=True)
    assert ours == (theirs_dir / make_heap.DUMP).read_bytes()


# --------------------------------------------------------------------- the report's splice
def test_one_case_replaces_only_its_section_of_the_full_report() -> None:
    """``make_report.py --case heap`` into docs/: that case's section and summary row change,
    numbered in the report's order; every other line of the full report is kept."""
    from validation import make_report

    full = (ROOT / "docs" / "validation.md").read_text()
    title = make_report.CASES["pair"].TITLE
    partial = "\n".join(["# Validation report", "", make_report.GENERATED, "", "## Summary", "",
                         "| case | decks |", "|---|---|", f"| 1. {title} | NEW ROW |", "",
                         f"## 1. {title}", "", "NEW BODY", "", make_report.headings()[-1],
                         "", "- new end"]) + "\n"
    done = make_report.splice(full, partial)
    number = list(make_report.CASES).index("pair") + 1
    assert [h for h in done.splitlines() if h.startswith("#")] == make_report.headings()
    assert f"| {number}. {title} | NEW ROW |" in done.splitlines()
    section = done.split(f"## {number}. {title}\n")[1].split("\n## ")[0]
    assert section == "\nNEW BODY\n"
    kept = [line for line in full.splitlines() if title not in line]
    ours = [line for line in done.splitlines() if title not in line]
    assert ours[:ours.index("NEW BODY") - 1] == kept[:len(ours[:ours.index("NEW BODY") - 1])]
    assert done.endswith(full[full.index(make_report.headings()[-1]):])  # the old end kept
    lost = full.replace(f"## {number}. {title}", "## 99. elsewhere")
    other = partial.replace(title, make_report.CASES["slip"].TITLE)
    with pytest.raises(ValueError, match="pair"):
        make_report.splice(lost, other)


# --------------------------------------------------------------------- what the case needed
def test_decks_of_several_runs_are_shortened_run_by_run(tmp_path: Path) -> None:
    from validation.common import Check, Frames, deck_files, parse_log_thermo, shorten, write_csv

    text = "thermo_style custom step ke\nrun 300\nunfix w\nrun 500\nwrite_dump all custom f id\n"
    assert deck_files(text) == ([], True, 800)
    assert shorten(text, 400) == text.replace("run 500", "run 100")
    assert shorten(text, 200) == text.replace("run 300", "run 200").replace("run 500", "run 0")
    assert shorten(text, 800) == text
    with pytest.raises(ValueError, match="no loop"):
        deck_files("label a\nrun 10\njump SELF a\n")
    log = ("Step KinEng\n0 0\n300 1.5\nLoop time of 1\nStep KinEng\n300 1.5\n800 2\n"
           "Loop time of 1\n")
    header, rows = parse_log_thermo(log)
    assert [s for s, _ in rows] == [0, 300, 800]  # the later run's first row repeats 300
    write_csv(tmp_path / "t.csv.gz", header, rows)
    assert gzip.decompress((tmp_path / "t.csv.gz").read_bytes()).startswith(b"step,Step,")
    frames = Frames.read_csv(tmp_path / "t.csv.gz")
    assert frames.step.tolist() == [0, 300, 800] and frames["KinEng"][:, 0].tolist() == [0, 1.5, 2]
    low = Check("rise", "at least", None, 6.0, 5.0, 4.0, kind="min", unit="°")
    assert low.passed is True and low.difference == 5.0 and "≥ 4 °" in low.row()
    assert Check("rise", "at least", None, 6.0, 3.9, 4.0, kind="min").passed is False
