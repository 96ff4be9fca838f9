"""Mesh walls against LIGGGHTS 3.8.0: epsd3's own decks of the public tutorials' patterns.

The decks of ``tests/data/mesh_decks`` (``tests/make_mesh_decks.py`` says what each shows and
stores LIGGGHTS' dumps): a sphere rolling on a flat two-triangle mesh and the same sphere on a
primitive plane, spheres crossing an edge and going over the apexes of two pyramids, a conical
hopper discharging 60 spheres, a turning drum of 30 with rolling friction. ``epsd3 run`` of each
deck (in a scratch copy, meshes beside it) is compared with LIGGGHTS' dump at every dumped step:
the contract is 1e-12 of each column's range, and the runs are LIGGGHTS' bits, so the tests ask
for that. The default suite runs the drum for its first 5,000 of 10,000 steps, the ``slow``
test the whole run; the live tests run LIGGGHTS again. Also: the meshes are the
generator's (``tests/mesh_geometry.py``), the decks touch what they claim (faces, edges,
corners), LIGGGHTS gives the mesh plane the primitive plane's bits (and so does epsd3), and
``epsd3 check`` tells the truth about every deck.
"""

from __future__ import annotations

import io
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
import trimesh

import mesh_geometry
from epsd3.analysis.check import check_text
from epsd3.dem.mesh import TriangleMesh
from epsd3.dem.mesh_contact import resolve_tri_sphere
from epsd3.liggghts.script import run_script
from make_mesh_decks import CASES, MESHES, OUT, case_folder, run_liggghts, stored
from make_rolling_models import parse_dump
from test_rolling_models import DIFF_TOL, column_deviation

LIGGGHTS = shutil.which("liggghts")
live = pytest.mark.skipif(LIGGGHTS is None, reason="the liggghts binary is not on PATH "
                          "(apt-get install liggghts)")
#: The columns of every deck's ``dump custom``.
COLUMNS = ("id", "type", "radius", "mass", "x", "y", "z", "vx", "vy", "vz", "omegax",
           "omegay", "omegaz", "fx", "fy", "fz", "tqx", "tqy", "tqz")
#: The decks the default suite runs for their first 5,000 steps only (the drum: about 12 s
#: instead of 25 s, its mesh moves every step); the whole run is the ``slow`` test.
QUICK_STEPS = {"drum": 5000}
#: What ``epsd3 check`` does not follow in these decks (it says "cannot tell" of the decks
#: using ``insert/pack``, as of the insertion decks: its arguments and the types it inserts).
UNFOLLOWED = ("`fix insert/pack`", "fix insert/pack at line")
_RUNS: dict[tuple[str, int | None], dict[int, np.ndarray]] = {}


def _epsd3(case: str, steps: int | None, tmp_path_factory: pytest.TempPathFactory
           ) -> dict[int, np.ndarray]:
    """``epsd3 run`` of deck ``case`` (its ``run`` cut to ``steps`` unless None) in a scratch
    folder, once per session: its dump."""
    if (case, steps) not in _RUNS:
        folder = tmp_path_factory.mktemp(case)
        deck = case_folder(case, folder)
        if steps is not None:
            text = deck.read_text()
            cut = re.sub(r"^run \d+$", f"run {steps}", text, flags=re.M)
            assert cut != text
            deck.write_text(cut)
        run_script(deck, log=io.StringIO())
        _RUNS[case, steps] = parse_dump((folder / "dump.traj").read_text())
    return _RUNS[case, steps]


def _upto(dump: dict[int, np.ndarray], steps: int | None) -> dict[int, np.ndarray]:
    """The frames of ``dump`` up to step ``steps`` (all when None)."""
    return {k: v for k, v in dump.items() if steps is None or k <= steps}


def first_deviation(ref: dict[int, np.ndarray], got: dict[int, np.ndarray]) -> str:
    """Where ``got`` first leaves ``ref`` (step, atom id, column, size), or "none"."""
    assert sorted(got) == sorted(ref), "dumped steps differ from LIGGGHTS'"
    for step in sorted(ref):
        a, b = ref[step], got[step]
        if a.shape != b.shape:
            return f"step {step}: {len(b)} atoms, LIGGGHTS has {len(a)}"
        bad = np.argwhere(a != b)
        if len(bad):
            row, col = bad[0]
            return (f"step {step}, atom {int(a[row, 0])}, column {COLUMNS[col]}: "
                    f"{b[row, col]!r} against {a[row, col]!r} ({b[row, col] - a[row, col]:.3g})")
    return "none"


# ------------------------------------------------------------------------- the decks' inputs
def test_stored_meshes_are_the_generators() -> None:
    """``meshes/`` holds exactly what ``tests/mesh_geometry.py`` writes (regenerate with
    ``tests/make_mesh_decks.py``)."""
    for name, triangles in mesh_geometry.meshes().items():
        text = mesh_geometry.stl_text(triangles, name.removesuffix(".stl"))
        assert (MESHES / name).read_text() == text, name


@pytest.mark.parametrize("name", sorted(mesh_geometry.meshes()))
def test_stl_reads_back_every_digit(name: str) -> None:
    """17 significant digits give back the generator's doubles (trimesh, no merging)."""
    mesh = trimesh.load(MESHES / name, process=False)
    np.testing.assert_array_equal(mesh.triangles, mesh_geometry.meshes()[name])


def test_benchmark_hopper_has_5000_triangles() -> None:
    tri = mesh_geometry.benchmark_hopper()
    assert tri.shape == (5000, 3, 3)
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    centre = tri.mean(axis=1)
    assert np.all(normal[:, 0] * centre[:, 0] + normal[:, 1] * centre[:, 1] < 0)  # inwards


@pytest.mark.parametrize("case", list(CASES))
def test_stored_runs_are_long_enough(case: str) -> None:
    ref = parse_dump(stored(case))
    assert max(ref) - min(ref) >= 5000
    assert len(ref[max(ref)]) >= 1


def test_hopper_discharges_and_the_drum_carries() -> None:
    """The stored scenes do what they are for: every sphere of the hopper leaves through the
    outlet (z < 0); the drum's spheres are carried to -x (its wall at the bottom moves at
    -omega R x) and up."""
    hopper = parse_dump(stored("hopper"))
    assert len(hopper[max(hopper)]) == 60 and np.all(hopper[max(hopper)][:, 6] < 0.0)
    assert np.all(hopper[2000][:, 6] > 0.0)
    drum = parse_dump(stored("drum"))
    end = drum[max(drum)]
    assert len(end) == 30 and end[:, 4].mean() < -0.01


def test_liggghts_gives_the_mesh_plane_the_bits_of_the_primitive_plane() -> None:
    """On the flat two-triangle mesh LIGGGHTS' sphere is the sphere on its zplane, byte for
    byte, also across the diagonal of the two triangles (the contact point crosses y = x
    between the first and the last dump)."""
    mesh, plane = stored("plane_mesh"), stored("plane_primitive")
    assert mesh == plane
    ref = parse_dump(mesh)
    first, last = ref[min(ref)][0], ref[max(ref)][0]
    assert first[5] - first[4] > 0.0 > last[5] - last[4]


def _contact_kinds(case: str, stl: str) -> dict[int, set[str]]:
    """Atom id -> the kinds of triangle contact (face, edge, corner: how many barycentric
    coordinates of the closest point are not zero) at the dumped steps of LIGGGHTS' run."""
    mesh = TriangleMesh(np.asarray(trimesh.load(MESHES / stl, process=False).triangles))
    kinds: dict[int, set[str]] = {}
    for rows in parse_dump(stored(case)).values():
        tri = np.repeat(np.arange(len(mesh.nodes)), len(rows))
        atom = np.tile(np.arange(len(rows)), len(mesh.nodes))
        res = resolve_tri_sphere(mesh, tri, rows[atom, 4:7].T.copy(), rows[atom, 2].copy())
        touch = res.gap <= 0.0
        nonzero = (res.bary[:, touch] > 1e-12).sum(axis=0)
        for a, k in zip(rows[atom[touch], 0].astype(int), nonzero, strict=True):
            kinds.setdefault(int(a), set()).add({3: "face", 2: "edge", 1: "corner"}[int(k)])
    return kinds


def test_the_decks_touch_faces_edges_and_corners() -> None:
    """What the decks are for, from LIGGGHTS' positions and epsd3's contact resolution:
    both spheres of ``edge`` go from a face over the edge, the first sphere of ``corner``
    stays on the apex, the second passes over an edge and the other apex; the rolling sphere
    of ``plane_mesh`` touches the two faces only (its centre projects inside them)."""
    assert _contact_kinds("edge", "edge.stl") == {1: {"face", "edge"}, 2: {"face", "edge"}}
    assert _contact_kinds("corner", "corner.stl") == {1: {"corner"}, 2: {"corner", "edge"}}
    assert _contact_kinds("plane_mesh", "plane.stl") == {1: {"face"}}


# ------------------------------------------------------------------------- epsd3 vs LIGGGHTS
def _assert_liggghts_bits(case: str, ref: dict[int, np.ndarray],
                          got: dict[int, np.ndarray]) -> None:
    """The contract is 1e-12 of each column's range; these scenes are LIGGGHTS' bits (the
    same IEEE operations in the same order, pair and triangle contacts summed in its loop
    order), so the tests ask for that and name the first number that differs."""
    err = column_deviation(ref, got)
    where = first_deviation(ref, got)
    print(f"{case}: {err:.1e} of each column's range; first deviation: {where}")
    assert err <= DIFF_TOL, where
    assert where == "none"


@pytest.mark.parametrize("case", list(CASES))
def test_epsd3_run_reproduces_the_stored_liggghts_dumps(case: str, tmp_path_factory) -> None:
    steps = QUICK_STEPS.get(case)
    got = _epsd3(case, steps, tmp_path_factory)
    _assert_liggghts_bits(case, _upto(parse_dump(stored(case)), steps), got)
    assert max(got) - min(got) >= 5000


@pytest.mark.slow
@pytest.mark.parametrize("case", list(QUICK_STEPS))
def test_epsd3_run_reproduces_the_whole_stored_run(case: str, tmp_path_factory) -> None:
    _assert_liggghts_bits(case, parse_dump(stored(case)), _epsd3(case, None, tmp_path_factory))


def test_epsd3_gives_the_mesh_plane_the_bits_of_the_primitive_plane(tmp_path_factory) -> None:
    mesh = _epsd3("plane_mesh", None, tmp_path_factory)
    plane = _epsd3("plane_primitive", None, tmp_path_factory)
    assert first_deviation(plane, mesh) == "none"


@pytest.mark.liggghts
@live
@pytest.mark.slow  # LIGGGHTS rerun; the stored dumps' comparison stays in the default suite
@pytest.mark.parametrize("case", list(CASES))
def test_live_liggghts_gives_the_stored_runs(case: str, tmp_path: Path) -> None:
    assert LIGGGHTS is not None
    done = run_liggghts(LIGGGHTS, case, tmp_path)
    assert done.returncode == 0, done.stdout[-2000:]
    assert (tmp_path / "dump.traj").read_text() == stored(case)


@pytest.mark.liggghts
@live
@pytest.mark.slow  # LIGGGHTS rerun; the stored dumps' comparison stays in the default suite
@pytest.mark.parametrize("case", list(CASES))
def test_epsd3_run_reproduces_liggghts_live(case: str, tmp_path: Path,
                                            tmp_path_factory) -> None:
    assert LIGGGHTS is not None
    done = run_liggghts(LIGGGHTS, case, tmp_path)
    assert done.returncode == 0, done.stdout[-2000:]
    steps = QUICK_STEPS.get(case)
    ref = _upto(parse_dump((tmp_path / "dump.traj").read_text()), steps)
    _assert_liggghts_bits(case, ref, _epsd3(case, steps, tmp_path_factory))


@pytest.mark.parametrize("case", list(CASES))
def test_check_is_true_on_the_decks(case: str, tmp_path: Path) -> None:
    """LIGGGHTS runs every deck (its stored dumps are the proof): ``epsd3 check`` accepts
    the decks whose commands it follows (the meshes, the mesh walls, ``move/mesh``); of the
    two with ``insert/pack`` it says "cannot tell", naming only that (or accepts them)."""
    deck = case_folder(case, tmp_path)
    report = check_text(deck.read_text(), path=deck.name, folder=tmp_path)
    if report.verdict == "accept":
        return
    assert "insert/pack" in deck.read_text(), report.cannot_tell
    assert report.verdict == "cannot tell", report.verdict
    assert all(any(u in reason for u in UNFOLLOWED) for reason in report.cannot_tell), \
        report.cannot_tell


def test_the_decks_folder_has_no_stray_files() -> None:
    """Every deck has its stored run, every stored run its deck."""
    decks = {p.name.removeprefix("in.") for p in OUT.glob("in.*")}
    runs = {p.parent.name for p in OUT.glob("*/dump.traj.gz")}
    assert decks == runs == set(CASES)
