"""Regions (:mod:`epsd3.liggghts.regions`) against LIGGGHTS 3.8.0 and against geometry.

* ``create_atoms ... region``, ``group region`` and ``set region`` on lattices whose points
  fall on the regions' bounds: ``epsd3 run`` writes LIGGGHTS' dumps byte for byte (the dumps
  of ``tests/make_regions.py`` in ``tests/data/regions``; live with ``liggghts`` on PATH);
* the points ``fix insert/pack`` inserts without overlap check are the region's own random
  points after ``reset_random`` and ``volume_mc``: the region API draws them bit for bit;
* properties (hypothesis): the cut tests against distances computed independently, the
  inclusions between them, the random points inside what they promise.
"""

from __future__ import annotations

import gzip
import io
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import make_regions
from epsd3.errors import LiggghtsRefusal, ParseError, UnsupportedError
from epsd3.lexer import parse_script
from epsd3.liggghts.grammar import check_syntax
from epsd3.liggghts.grammar.regions import RegionOptions
from epsd3.liggghts.regions import BIG, Block, Cone, Cylinder, Region, Sphere, make_region
from epsd3.liggghts.script import run_script

DATA = Path(__file__).parent / "data" / "regions"
LIGGGHTS = shutil.which("liggghts")
DECKS = make_regions.decks()
CREATE = sorted(name for name in DECKS if name.startswith("create_"))
INSERT = sorted(name for name in DECKS if name.startswith("insert_"))


class Box:
    """A :class:`~epsd3.liggghts.regions.Domain`: the decks' box, messages kept."""

    def __init__(self, lo: float = -0.1, hi: float = 0.1) -> None:
        self.box_lo = np.full(3, lo)
        self.box_hi = np.full(3, hi)
        self.messages: list[str] = []

    def message(self, text: str) -> None:
        self.messages.append(text)


def stored(case: str, name: str) -> bytes:
    return gzip.decompress((DATA / case / f"{name}.gz").read_bytes())


def region_of(text: str, domain: Box | None = None, spacing=(1.0, 1.0, 1.0)) -> Region:
    """The region of a ``region ...`` line."""
    (cmd,) = parse_script(text)
    return make_region(cmd, domain or Box(), np.array(spacing, dtype=np.float64))


def run_epsd3(tmp_path: Path, case: str) -> Path:
    deck = tmp_path / "in.case"
    deck.write_text(DECKS[case])
    run_script(deck, log=io.StringIO())
    return tmp_path


def test_stored_decks_are_the_generators() -> None:
    """The stored deck of each case is the one the generator writes (regenerate if not)."""
    for case, text in DECKS.items():
        assert (DATA / case / "in.case").read_text() == text, case


@pytest.mark.parametrize("case", CREATE)
def test_create_atoms_group_and_set_region_are_liggghts_bytes(tmp_path: Path,
                                                              case: str) -> None:
    """The created atoms (ids, types after ``set region``, x y z in %.17g) and the ids of
    ``group region``: LIGGGHTS' files byte for byte."""
    out = run_epsd3(tmp_path, case)
    for name in ("atoms.dump", "group.dump"):
        assert (out / name).read_bytes() == stored(case, name), name


@pytest.mark.liggghts
@pytest.mark.skipif(LIGGGHTS is None, reason="liggghts not on PATH")
@pytest.mark.parametrize("case", CREATE)
@pytest.mark.slow  # a live rerun of what a stored twin checks in the default suite
def test_create_atoms_live(tmp_path: Path, case: str) -> None:
    """The same decks run by the binary today: its files are epsd3's."""
    ours, theirs = tmp_path / "epsd3", tmp_path / "liggghts"
    ours.mkdir()
    theirs.mkdir()
    run_epsd3(ours, case)
    (theirs / "in.case").write_text(DECKS[case])
    subprocess.run([LIGGGHTS, "-in", "in.case"], cwd=theirs, capture_output=True, check=True)
    for name in ("atoms.dump", "group.dump"):
        assert (ours / name).read_bytes() == (theirs / name).read_bytes(), name


def inserted(dump: bytes) -> np.ndarray:
    """The positions (n, 3) of the last snapshot of an ``id x y z`` dump, by id."""
    last = dump.decode().split("ITEM: ATOMS id x y z \n")[-1]
    rows = [line.split() for line in last.splitlines() if line.strip()]
    return np.array([[float(v) for v in row[1:]] for row in rows])


@pytest.mark.parametrize("case", INSERT)
def test_insertion_points_are_the_regions_random_points(case: str) -> None:
    """``fix insert/pack`` (``overlapcheck no``): ``reset_random(seed + 12)``, ``volume_mc``
    with ``ntry_mc`` points, then one ``generate_random`` (``all_in no``) or
    ``generate_random_shrinkby_cut`` (``all_in yes``) point per sphere, in the subdomain:
    LIGGGHTS' positions bit for bit."""
    region_words, all_in, radius = make_regions.INSERT[case.removeprefix("insert_")]
    box = Box()
    region = region_of(f"region R {region_words}", box)
    region.reset_random(49979687 + 12)
    assert box.messages == ["INFO: Resetting random generator for region R"]
    volume, local = region.volume_mc(5000, all_in == "yes", radius)
    assert volume > 0.0 and local == volume  # serial: the ratio is one (here to the bit)
    draw = ((lambda: region.generate_random_shrinkby_cut(radius, True)) if all_in == "yes"
            else (lambda: region.generate_random(True)))
    ours = np.array([draw() for _ in range(30)])
    assert np.array_equal(ours, inserted(stored(case, "insert.dump")))


# ------------------------------------------------------------------------- the API itself
def test_extent_and_side() -> None:
    block = region_of("region b block -1 2 -3 4 -5 6")
    assert block.extent is not None
    assert block.extent[0].tolist() == [-1, -3, -5] and block.extent[1].tolist() == [2, 4, 6]
    assert region_of("region b block -1 2 -3 4 -5 6 side out").extent is None
    cyl = region_of("region c cylinder y 1 2 0.5 -1 3")
    assert cyl.extent is not None
    assert cyl.extent[0].tolist() == [0.5, -1, 1.5] and cyl.extent[1].tolist() == [1.5, 3, 2.5]
    x = np.array([[0.0, 2.0, 2.0000000000000004], [0.0, 4.0, 0.0], [0.0, -5.0, 0.0]])
    assert block.match(x).tolist() == [True, True, False]  # bounds included
    out = region_of("region b block -1 2 -3 4 -5 6 side out")
    assert out.match(x).tolist() == [False, False, True]


def test_units_lattice_scales_the_radius_by_x_whatever_the_axis() -> None:
    """``RegCylinder`` multiplies the radius by ``xscale`` for every axis (LIGGGHTS' code)."""
    cyl = region_of("region c cylinder z 1 1 2 0 1 units lattice", spacing=(3.0, 5.0, 7.0))
    assert isinstance(cyl, Cylinder)
    assert (cyl.c1, cyl.c2, cyl.radius, cyl.axis_lo, cyl.axis_hi) == (3.0, 5.0, 6.0, 0.0, 7.0)
    plain = region_of("region c cylinder z 1 1 2 0 1", spacing=(3.0, 5.0, 7.0))
    assert isinstance(plain, Cylinder) and plain.radius == 2.0  # units box is the default


def test_inf_and_edge() -> None:
    block = region_of("region b block INF EDGE -1 1 EDGE 0.05", Box(-0.1, 0.1))
    assert isinstance(block, Block)
    assert block.lo.tolist() == [-BIG, -1.0, -0.1] and block.hi.tolist() == [0.1, 1.0, 0.05]
    box = Box()
    box.box_lo = box.box_hi = None
    with pytest.raises(LiggghtsRefusal, match="Cannot use region INF or EDGE when box does "
                                               "not exist"):
        region_of("region b block INF 1 0 1 0 1", box)


@pytest.mark.parametrize(("line", "message"), [
    ("region b block 1 0 0 1 0 1", "Illegal region block command"),
    ("region c cylinder w 0 0 1 0 1", "Illegal region cylinder command"),
    ("region c cylinder z 0 0 0 0 1", "Illegal region cylinder command"),
    ("region c cylinder z 0 0 -1 0 1", "Illegal region cylinder command"),
    ("region b block 0 1 0 1 0 1 side up", "Illegal region command"),
    ("region b block 0 1 0 1 0", "Illegal region command"),
    ("region b block 0 1 0 1 0 1 seed 12", "random seed value is > 10000 and a prime"),
    ("region b block 0 1 0 x 0 1", "Expected floating point parameter"),
])
def test_liggghts_refusals(line: str, message: str) -> None:
    with pytest.raises(LiggghtsRefusal, match=message):
        region_of(line)


@pytest.mark.parametrize(("line", "message"), [
    ("region b block 0 1 0 1 0 1 move v_a NULL NULL", "moving region"),
    ("region c cylinder z 0 0 v_r 0 1", "variable radius"),
    ("region p plane 0 0 0 0 0 1", "region style plane"),
])
def test_refused_as_outside_the_subset(line: str, message: str) -> None:
    with pytest.raises(UnsupportedError, match=message):
        region_of(line)


def test_seed_keyword_and_reset() -> None:
    default = region_of("region b block 0 1 0 1 0 1")
    assert default.random.seed == 3012211
    seeded = region_of("region b block 0 1 0 1 0 1 seed 15485863")
    assert seeded.random.seed == 15485863
    first = seeded.generate_random(False)
    seeded.reset_random(15485863)
    assert np.array_equal(seeded.generate_random(False), first)


def test_random_points_need_a_bounding_box_and_room() -> None:
    out = region_of("region b block 0 1 0 1 0 1 side out")
    with pytest.raises(LiggghtsRefusal, match="incomputable bounding box"):
        out.generate_random(False)
    with pytest.raises(LiggghtsRefusal, match="Region needs to have existing bounding box"):
        out.volume_mc(1000, False, 0.0)
    small = region_of("region b block 0 0.01 0 1 0 1")
    with pytest.raises(LiggghtsRefusal, match="smaller than twice the particle cutoff"):
        small.generate_random_shrinkby_cut(0.006, False)
    beside = region_of("region b block 0.2 0.3 0 0.05 0 0.05", Box())
    with pytest.raises(LiggghtsRefusal, match="wrong sub-domain"):
        beside.generate_random(True)
    with pytest.raises(LiggghtsRefusal, match="increase the 'volume_limit'"):
        beside.volume_mc(1000, False, 0.0)  # no point in the box
    tiny = region_of("region b block 0 1e-4 0 1e-4 0 1e-4", Box())
    with pytest.raises(LiggghtsRefusal, match="decrease the 'volume_limit'"):
        tiny.volume_mc(1000, False, 0.0)
    assert region_of("region b block 0 1e-4 0 1e-4 0 1e-4 volume_limit 1e-13",
                     Box()).volume_mc(1000, False, 0.0)[0] == pytest.approx(1e-12)


def test_subdomain_draws_stay_in_the_box() -> None:
    """With ``subdomain`` the draw box is the bounding box cut by the simulation box."""
    region = region_of("region b block -1 0.05 -0.05 0.05 -0.05 0.05", Box())
    points = np.array([region.generate_random(True) for _ in range(200)]).T
    assert points[0].min() >= -0.1 and points[0].max() <= 0.05
    assert points[0].min() < -0.09  # the whole of the cut box is drawn from


def test_bbox_extends_outside_box() -> None:
    lo, hi = np.full(3, -0.1), np.full(3, 0.1)
    assert not region_of("region b block -0.1 0.1 -0.1 0.1 -0.1 0.1").bbox_extends_outside_box(
        lo, hi)
    # within SMALL (1e-8) of the box: still inside
    assert not region_of("region b block -0.1 0.100000005 -0.1 0.1 -0.1 0.1"
                         ).bbox_extends_outside_box(lo, hi)
    assert region_of("region b block -0.1 0.10000002 -0.1 0.1 -0.1 0.1"
                     ).bbox_extends_outside_box(lo, hi)
    assert region_of("region c cylinder z 0 0 0.11 -0.1 0.1").bbox_extends_outside_box(lo, hi)


def test_volume_mc_converges_to_the_volume() -> None:
    """A cylinder of radius 0.05 and length 0.1: pi r^2 l within 5 binomial sigmas (the
    seed is fixed: this checks the estimator, not luck)."""
    n = 20000
    region = region_of("region c cylinder z 0 0 0.05 -0.05 0.05", Box())
    exact = np.pi * 0.05**2 * 0.1
    box = 0.1**3
    p = exact / box
    volume, local = region.volume_mc(n, False, 0.0)
    assert abs(volume - exact) < 5 * box * np.sqrt(p * (1 - p) / n) and local == volume
    # with a cut, the local volume counts only the points farther than it from the surface
    # but LIGGGHTS rescales it to the global one in a serial run: x * (y / x) is y within
    # two roundings (2 ulp)
    volume, local = region.volume_mc(n, True, 0.01)
    assert local == pytest.approx(volume, rel=2 * 2.0**-52, abs=0)


# ------------------------------------------------------------------------- properties
def _block_distance_inside(x: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    return np.minimum(x - lo[:, None], hi[:, None] - x).min(axis=0)


def _block_distance_outside(x: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    gap = np.maximum(np.maximum(lo[:, None] - x, x - hi[:, None]), 0.0)
    return np.sqrt((gap * gap).sum(axis=0))


def _cylinder_distances(x: np.ndarray, r: float, lo: float, hi: float
                        ) -> tuple[np.ndarray, np.ndarray]:
    """Distance to the surface of a z cylinder on the axis 0, 0: (inside, outside)."""
    rho = np.hypot(x[0], x[1])
    inside = np.minimum(np.minimum(r - rho, x[2] - lo), hi - x[2])
    radial = np.maximum(rho - r, 0.0)
    axial = np.maximum(np.maximum(lo - x[2], x[2] - hi), 0.0)
    return inside, np.hypot(radial, axial)


coordinates = st.lists(st.floats(-0.2, 0.2), min_size=3, max_size=3)
points = st.lists(coordinates, min_size=1, max_size=30).map(lambda p: np.array(p).T)
cuts = st.floats(0.001, 0.08)

#: Away from a tie between a distance and the cut: the independent distances differ from
#: LIGGGHTS' expressions by round-off (float64, a few ulp of 0.1 m).
TIE = 1e-12


@settings(max_examples=200, deadline=None)
@given(points, cuts, st.booleans())
def test_block_cut_tests_are_distances(x: np.ndarray, cut: float, interior: bool) -> None:
    lo, hi = np.array([-0.1, -0.05, -0.12]), np.array([0.08, 0.1, 0.03])
    block = Block("b", lo, hi, RegionOptions(interior=interior))
    inside = block.inside(x)
    d_in = _block_distance_inside(x, lo, hi)
    d_out = _block_distance_outside(x, lo, hi)
    sure = np.where(inside, np.abs(d_in - cut), np.abs(d_out - cut)) > TIE
    near_in = inside & (d_in < cut)
    near_out = ~inside & (d_out < cut)
    assert np.array_equal(block.surface_interior(x, cut)[sure], near_in[sure])
    assert np.array_equal((block.surface_exterior(x, cut) & ~inside)[sure], near_out[sure])
    shrunk, grown, matched = (block.match_shrinkby_cut(x, cut), block.match_expandby_cut(x, cut),
                              block.match(x))
    assert np.all(matched[shrunk]) and np.all(grown[matched])  # shrunk <= region <= grown
    if interior:
        assert np.array_equal(shrunk[sure], (inside & (d_in >= cut))[sure])
        assert np.array_equal(grown[sure], (inside | near_out)[sure])


@settings(max_examples=200, deadline=None)
@given(points, cuts, st.booleans())
def test_cylinder_cut_tests_are_distances(x: np.ndarray, cut: float, interior: bool) -> None:
    r, lo, hi = 0.07, -0.1, 0.05
    cyl = Cylinder("c", "z", 0.0, 0.0, r, lo, hi, RegionOptions(interior=interior))
    inside = cyl.inside(x)
    d_in, d_out = _cylinder_distances(x, r, lo, hi)
    sure = np.where(inside, np.abs(d_in - cut), np.abs(d_out - cut)) > TIE
    on_axis = np.hypot(x[0], x[1]) == 0.0  # LIGGGHTS: no contact with the curved surface
    sure &= ~on_axis
    assert np.array_equal(cyl.surface_interior(x, cut)[sure], (inside & (d_in < cut))[sure])
    assert np.array_equal((cyl.surface_exterior(x, cut) & ~inside)[sure],
                          (~inside & (d_out < cut))[sure])
    shrunk, grown, matched = cyl.match_shrinkby_cut(x, cut), cyl.match_expandby_cut(x, cut), \
        cyl.match(x)
    assert np.all(matched[shrunk]) and np.all(grown[matched])


@settings(max_examples=200, deadline=None)
@given(points, cuts, st.booleans())
def test_sphere_cut_tests_are_distances(x: np.ndarray, cut: float, interior: bool) -> None:
    centre, r = np.array([0.01, -0.02, 0.03]), 0.09
    sphere = Sphere("s", centre, r, RegionOptions(interior=interior))
    rho = np.sqrt(((x - centre[:, None]) ** 2).sum(axis=0))
    inside = sphere.inside(x)
    sure = (np.abs(np.abs(rho - r) - cut) > TIE) & (rho > 0.0)
    assert np.array_equal(sphere.surface_interior(x, cut)[sure],
                          (inside & (r - rho < cut))[sure])
    assert np.array_equal((sphere.surface_exterior(x, cut) & ~inside)[sure],
                          (~inside & (rho - r < cut))[sure])
    shrunk, grown = sphere.match_shrinkby_cut(x, cut), sphere.match_expandby_cut(x, cut)
    assert np.all(sphere.match(x)[shrunk]) and np.all(grown[sphere.match(x)])


def _segment_distance(p: np.ndarray, a: tuple[float, float], b: tuple[float, float]
                      ) -> np.ndarray:
    """Distance of 2-d points p (2, n) to the segment a-b."""
    a_, b_ = np.array(a)[:, None], np.array(b)[:, None]
    length2 = ((b_ - a_) ** 2).sum()
    t = np.clip(((p - a_) * (b_ - a_)).sum(axis=0) / length2, 0.0, 1.0) if length2 else 0.0
    return np.sqrt(((p - (a_ + t * (b_ - a_))) ** 2).sum(axis=0))


@settings(max_examples=200, deadline=None)
@given(points, cuts, st.sampled_from([(0.02, 0.08), (0.09, 0.0), (0.0, 0.07), (0.05, 0.05)]))
def test_cone_cut_tests_are_distances(x: np.ndarray, cut: float,
                                      radii: tuple[float, float]) -> None:
    """In the meridian half plane through each point (rho, z) the cone is a trapezoid: its
    slanted side and the two ends are the surface the distances are measured to.

    Where an end has radius 0, LIGGGHTS' ``surface_exterior`` projects onto a segment of
    length 0 (t = 0/0, NaN) and ``closest`` keeps the NaN point: the nearest point is then
    the last segment's (the upper end's, radius 0 below) or NaN (radius 0 above: no contact
    ever). ``create_all_in_cone_zero_out`` shows the binary doing so."""
    (rlo, rhi), lo, hi = radii, -0.1, 0.06
    cone = Cone("c", "z", 0.0, 0.0, rlo, rhi, lo, hi)
    rho = np.hypot(x[0], x[1])
    half = np.stack([rho, x[2]])
    slant = _segment_distance(half, (rlo, lo), (rhi, hi))
    ends = np.minimum(_segment_distance(half, (0.0, lo), (rlo, lo)),
                      _segment_distance(half, (0.0, hi), (rhi, hi)))
    inside = cone.inside(x)
    d_in = np.minimum(slant, np.minimum(x[2] - lo, hi - x[2]))
    d_out = np.minimum(slant, ends)
    if rhi == 0.0:
        d_out = np.full_like(d_out, np.inf)
    elif rlo == 0.0:
        d_out = _segment_distance(half, (0.0, hi), (rhi, hi))
    sure = np.where(inside, np.abs(d_in - cut), np.abs(d_out - cut)) > TIE
    # on the axis LIGGGHTS skips the slanted surface (and divides by 0); next to it (rho
    # below 1e-150) del * radius underflows and its rim points are off by more than TIE
    sure &= rho > 1e-150
    assert np.array_equal(cone.surface_interior(x, cut)[sure], (inside & (d_in < cut))[sure])
    assert np.array_equal((cone.surface_exterior(x, cut) & ~inside)[sure],
                          (~inside & (d_out < cut))[sure])
    shrunk, grown = cone.match_shrinkby_cut(x, cut), cone.match_expandby_cut(x, cut)
    assert np.all(cone.match(x)[shrunk]) and np.all(grown[cone.match(x)])


@settings(max_examples=30, deadline=None)
@given(st.sampled_from(["block -0.05 0.04 -0.03 0.03 -0.02 0.06",
                        "cylinder y 0.01 -0.01 0.04 -0.05 0.02",
                        "cylinder x 0 0 0.09 -0.3 0.3",
                        "sphere 0.02 0 0 0.05",
                        "cone x 0.0 0.01 0.01 0.07 -0.06 0.06"]),
       st.floats(0.001, 0.01), st.booleans())
def test_random_points_keep_their_promise(words: str, cut: float, subdomain: bool) -> None:
    region = region_of(f"region r {words}", Box())
    for _ in range(20):
        p = region.generate_random(subdomain)[:, None]
        assert region.match(p)[0]
        p = region.generate_random_shrinkby_cut(cut, subdomain)[:, None]
        assert region.match_shrinkby_cut(p, cut)[0]
        p = region.generate_random_expandby_cut(cut, subdomain)[:, None]
        assert region.match_expandby_cut(p, cut)[0]
        if subdomain:
            assert np.all(np.abs(p) <= 0.1)


def test_region_delete_and_reuse(tmp_path: Path) -> None:
    head = DECKS["create_block_in"].split("lattice")[0]
    deck = tmp_path / "in.t"
    deck.write_text(head + "region r block 0 1 0 1 0 1\nregion r delete\n"
                    "region r cylinder z 0 0 1 0 1\nregion r delete\nregion r delete\n")
    with pytest.raises(ParseError, match=r"in.t:\d+: Delete region ID does not exist"):
        run_script(deck, log=io.StringIO())


def test_lattice_none_scales_units_lattice(tmp_path: Path) -> None:
    """``lattice none S`` has no atoms but spacings S: ``create_atoms single ... units
    lattice`` and regions in lattice units use them (1.0 before any lattice). LIGGGHTS 3.8.0
    wrote ``1 1 0.01 0 0`` and ``2 1 0.02 0.040000000000000001 0`` for this deck, with
    "2 atoms in group g"."""
    head = DECKS["create_block_in"].split("lattice")[0]
    deck = tmp_path / "in.t"
    deck.write_text(head + "create_atoms 1 single 0.01 0 0 units lattice\nlattice none 2.0\n"
                    "create_atoms 1 single 0.01 0.02 0 units lattice\n"
                    "region R block 0 0.015 -1 1 -1 1 units lattice\ngroup g region R\n"
                    "set group all diameter 0.001 density 2500\n"
                    "dump d all custom 1 none.dump id type x y z\n"
                    'dump_modify d sort id format "%d %d %.17g %.17g %.17g"\nrun 0\n')
    log = io.StringIO()
    run_script(deck, log=log)
    rows = (tmp_path / "none.dump").read_text().splitlines()[-2:]
    assert rows == ["1 1 0.01 0 0 ", "2 1 0.02 0.040000000000000001 0 "]
    assert "2 atoms in group g" in log.getvalue()
    deck.write_text(head + "lattice none 2.0\ncreate_atoms 1 box\n")
    with pytest.raises(ParseError, match="Cannot create atoms with undefined lattice"):
        run_script(deck, log=io.StringIO())


@pytest.mark.parametrize(("line", "verdict"), [
    ("region c cone z 0 0 0.05 0.01 -0.05 0.05", True),
    ("region c cone x 0 0 0.05 0.01 -0.05 0.05 side out seed 15485863", True),
    ("region c cone z 0 0 0.05 0.01 -0.05 0.05 units lattice", False),  # scaled: dry run
    ("region c cone z 0 0 0.05 0.01 -0.05 INF", False),  # INF, EDGE: the box decides
    ("region c cone z 0 0 0.05 0.01 EDGE 0.05", False),
])
def test_check_judges_cone_words(line: str, verdict: bool) -> None:
    (cmd,) = parse_script(line)
    assert check_syntax(cmd) is verdict


@pytest.mark.parametrize(("line", "message"), [
    ("region c cone w 0 0 0.05 0.01 -0.05 0.05", "Illegal region cylinder command"),
    ("region c cone z 0 0 -0.05 0.01 -0.05 0.05", "Illegal radius in region cone command"),
    ("region c cone z 0 0 0 0 -0.05 0.05", "Illegal radius in region cone command"),
    ("region c cone z 0 0 0.05 0.01 0.05 0.05", "Illegal cone length in region cone command"),
    ("region c cone z 0 0 0.05 0.01 0 EDGE", "Expected floating point parameter"),
    ("region c cone z 0 0 0.05 0.01 0 1 side", "Illegal region command"),
])
def test_check_and_run_refuse_cone_words_alike(line: str, message: str) -> None:
    """The grammar (``epsd3 check``) and the region constructor give LIGGGHTS' message."""
    (cmd,) = parse_script(line)
    with pytest.raises(LiggghtsRefusal, match=message):
        check_syntax(cmd)
    with pytest.raises(LiggghtsRefusal, match=message):
        region_of(line)


def test_create_box_takes_the_regions_bounding_box(tmp_path: Path) -> None:
    """``create_box`` on a cylinder: LIGGGHTS 3.8.0 printed "Created orthogonal box =
    (-0.04 -0.07 -0.03) to (0.06 0.03 0.04)" for this deck (its extent)."""
    head = DECKS["create_block_in"].split("region domain")[0]
    deck = tmp_path / "in.t"
    deck.write_text(head + "region domain cylinder z 0.01 -0.02 0.05 -0.03 0.04 units box\n"
                    "create_box 1 domain\n")
    log = io.StringIO()
    run_script(deck, log=log)
    assert "Created orthogonal box = (-0.04 -0.07 -0.03) to (0.06 0.03 0.04)" in log.getvalue()


def _one_at_a_time(region: Region, accept) -> np.ndarray:
    """``Region::generate_random`` as LIGGGHTS loops: three ``uniform()`` a candidate."""
    lo, hi = region.rand_bounds(True)
    while True:
        x = np.array([lo[d] + region.random.uniform() * (hi[d] - lo[d]) for d in range(3)])
        if accept(x[:, None])[0]:
            return x


@settings(max_examples=60, deadline=None)
@given(ops=st.lists(st.one_of(
    st.tuples(st.just("point"), st.just(0.0)),
    st.tuples(st.just("shrinkby"), st.floats(0.0, 0.009)),  # leaves every shape points
    st.tuples(st.just("expandby"), st.floats(0.0, 0.02)),
    st.tuples(st.just("draw"), st.just(0.0)),
    st.tuples(st.just("reset"), st.just(0.0))), min_size=1, max_size=40),
    style=st.sampled_from(["sphere 0 0 0 0.05 units box",
                           "cylinder z 0 0 0.04 -0.05 0.05 units box",
                           "block -0.05 0.05 -0.02 0.02 -0.05 0.05 units box",
                           "cone z 0 0 0.01 0.04 -0.05 0.05 units box"]))
def test_random_points_made_ahead_are_the_one_at_a_time_loop_s(ops, style):
    """The candidates drawn ahead (``_Ahead``) give each point and leave the generator as
    drawing one candidate at a time does, whatever else draws from the generator between
    (a uniform() of another use, a reset) and whatever the test (cut) of each call."""
    fast, slow = (region_of(f"region r {style}") for _ in range(2))
    for op, cut in ops:
        if op == "draw":
            assert fast.random.uniform() == slow.random.uniform()
            continue
        if op == "reset":
            fast.reset_random(123457)
            slow.reset_random(123457)
            continue
        if op == "point":
            got, want = fast.generate_random(), _one_at_a_time(slow, slow.match)
        elif op == "shrinkby":
            got = fast.generate_random_shrinkby_cut(cut)
            want = _one_at_a_time(slow, lambda p, c=cut: slow.match(p) & ~slow.match_cut(p, c))
        else:
            got = fast.generate_random_expandby_cut(cut)
            want = _one_at_a_time(slow, lambda p, c=cut: slow.match_expandby_cut(p, c))
        assert got.tolist() == want.tolist()
        assert fast.random.seed == slow.random.seed
