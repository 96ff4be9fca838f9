"""The mesh commands against LIGGGHTS 3.8.0: ``fix mesh/surface`` (STL reading, its filters
and transforms), ``fix wall/gran ... mesh``, ``dump mesh/stl`` and ``dump mesh/vtk``.

The decks of ``tests/data/mesh_commands`` (made by ``tests/make_mesh_commands.py``, which
also stores what LIGGGHTS wrote) run with ``epsd3 run``; the binary STL and legacy VTK dumps
are LIGGGHTS' bytes (float32 nodes: the bits of the transformed doubles rounded once), the
ASCII STL dumps its six ``%g`` digits, and a sphere whose bounce and roll on a transformed
STL plane depend on every bit of the nodes is LIGGGHTS' trajectory, every bit, 6000 steps.
With ``liggghts`` on PATH the stored files are compared with a fresh LIGGGHTS run as well.
"""

from __future__ import annotations

import gzip
import io
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
import trimesh
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from epsd3.cli import EXIT_INTERNAL, EXIT_STATUSES, main
from epsd3.dem.mesh_transforms import move_nodes, rotate_nodes, scale_nodes
from epsd3.dem.stl import read_stl
from epsd3.errors import ParseError, UnsupportedError
from epsd3.liggghts.script import run_script

DATA = Path(__file__).parent / "data" / "mesh_commands"
LIGGGHTS = shutil.which("liggghts")
DUMPS = [(d.name, f.name[:-3]) for d in sorted(DATA.iterdir())
         for f in sorted(d.glob("*.gz"))]


def _run(name: str, folder: Path) -> Path:
    """``epsd3 run`` of the deck ``name`` in ``folder`` (its STL and list files beside it);
    its screen output goes to ``thermo.txt`` there, from the thermo header to the loop time
    line (as the generator keeps LIGGGHTS')."""
    for f in (DATA / name).iterdir():
        if not f.name.endswith(".gz"):
            shutil.copy(f, folder)
    log = io.StringIO()
    run_script(folder / "in.deck", log=log)
    if "    Step" in log.getvalue():
        rows = log.getvalue().split("    Step")[1].split("Loop time")[0]
        (folder / "thermo.txt").write_text("    Step" + rows)
    return folder


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Each deck run once by epsd3."""
    return {name: _run(name, tmp_path_factory.mktemp(name))
            for name in sorted({n for n, _ in DUMPS})}


def _stored(name: str, file: str) -> bytes:
    return gzip.decompress((DATA / name / (file + ".gz")).read_bytes())


@pytest.mark.parametrize(("name", "file"), [d for d in DUMPS if not d[1].startswith("ascii")
                                           and not d[1].endswith(".vtp")])
def test_dumps_are_liggghts_bytes(runs: dict[str, Path], name: str, file: str) -> None:
    """Binary STL, legacy VTK, the 17-digit trajectories and thermo rows (the box of a
    shrink-wrapped deck widened to the mesh nodes): LIGGGHTS' bytes."""
    ours = (runs[name] / file).read_bytes()
    assert ours == _stored(name, file), f"{name}/{file} differs from LIGGGHTS'"


def _vtp(path: Path) -> dict[str, np.ndarray]:
    """Points and every cell and point array of an XML polydata file."""
    vtk = pytest.importorskip("vtk")
    from vtkmodules.util.numpy_support import vtk_to_numpy

    reader = vtk.vtkXMLPolyDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    data = reader.GetOutput()
    out = {"points": vtk_to_numpy(data.GetPoints().GetData())}
    for kind, fields in (("cell", data.GetCellData()), ("point", data.GetPointData())):
        for k in range(fields.GetNumberOfArrays()):
            out[f"{kind}:{fields.GetArrayName(k)}"] = vtk_to_numpy(fields.GetArray(k))
    return out


@pytest.mark.parametrize(("name", "file"), [d for d in DUMPS if d[1].endswith(".vtp")])
def test_xml_mesh_dumps_hold_liggghts_values(runs: dict[str, Path], name: str, file: str,
                                             tmp_path: Path) -> None:
    """XML ASCII: the Debian VTK of LIGGGHTS prints float32 points with 17 digits, PyPI's VTK
    in their shortest form (docs/fidelity.md); read back, every value and array is the same."""
    theirs = tmp_path / file
    theirs.write_bytes(_stored(name, file))
    a, b = _vtp(runs[name] / file), _vtp(theirs)
    assert sorted(a) == sorted(b) and len(a) > 1
    for key in a:
        assert a[key].dtype == b[key].dtype and np.array_equal(a[key], b[key]), key


def _g_text(values: np.ndarray) -> list[str]:
    return [" ".join(f"{v:g}" for v in row) for row in values.reshape(-1, 3)]


@pytest.mark.parametrize("file", ["ascii0.stl", "ascii1.stl"])
def test_ascii_stl_dump_holds_the_nodes_and_normals(runs: dict[str, Path], file: str) -> None:
    """LIGGGHTS prints ``%g``; epsd3's dump holds every digit: printed with ``%g`` they are
    LIGGGHTS' text, corner for corner and normal for normal (the ``-0``/``0`` of a zero
    normal component included)."""
    theirs = _stored("transforms", file).decode()
    ours = trimesh.load(runs["transforms"] / file, file_type="stl", process=False)
    nodes = np.asarray(ours.triangles)
    vertices = re.findall(r"vertex (.*)", theirs)
    normals = re.findall(r"facet normal (.*)", theirs)
    assert len(vertices) == nodes.size // 3 == 15
    assert _g_text(nodes) == [v.strip() for v in vertices]
    assert _g_text(np.asarray(ours.face_normals)) == [v.strip() for v in normals]


def test_the_sphere_touches_the_mesh(runs: dict[str, Path]) -> None:
    """The bit-for-bit trajectory includes contact: the force differs from gravity in most
    dumped frames (the sphere bounces, then rolls on the plane)."""
    rows = [line.split() for line in _stored("sphere_plane", "traj.dump").decode().splitlines()
            if line.startswith("1 ")]
    fz = np.array([float(r[9]) for r in rows])
    weight = -2500.0 * 4.0 / 3.0 * np.pi * 0.005 ** 3 * 9.81
    assert len(rows) == 121
    assert np.sum(~np.isclose(fz, weight, rtol=1e-9, atol=0.0)) > 60  # not free flight


@pytest.mark.liggghts
@pytest.mark.skipif(LIGGGHTS is None, reason="liggghts is not on PATH")
@pytest.mark.parametrize("name", ["transforms", "filters"])
def test_stored_dumps_are_what_liggghts_writes_today(name: str, tmp_path: Path) -> None:
    for f in (DATA / name).iterdir():
        if not f.name.endswith(".gz"):
            shutil.copy(f, tmp_path)
    subprocess.run([LIGGGHTS, "-in", "in.deck", "-log", "none"], cwd=tmp_path, check=True,
                   capture_output=True)
    for stored in (DATA / name).glob("*.gz"):
        assert (tmp_path / stored.name[:-3]).read_bytes() == gzip.decompress(
            stored.read_bytes()), stored.name


# ----------------------------------------------------------------------------- reading
def test_ascii_reading_gives_trimesh_doubles_and_facet_lines() -> None:
    """On a well-formed ASCII file the LIGGGHTS reader and trimesh read the same doubles;
    the element lines are those of the ``facet`` keywords."""
    path = DATA / "transforms" / "wedge.stl"
    facets = read_stl(path)
    assert np.array_equal(facets.nodes,
                          trimesh.load(path, process=False).triangles)
    lines = [k for k, text in enumerate(path.read_text().splitlines(), start=1)
             if text.strip().startswith("facet")]
    assert facets.lines.tolist() == lines and not facets.binary


def test_binary_reading_widens_float32(tmp_path: Path) -> None:
    path = DATA / "transforms" / "plate_binary.stl"
    facets = read_stl(path)
    assert facets.binary and facets.lines.tolist() == [1, 2]
    raw = np.frombuffer(path.read_bytes()[84:], dtype=trimesh.exchange.stl._stl_dtype)
    assert np.array_equal(facets.nodes, raw["vertices"].astype(np.float64))
    nul = tmp_path / "nul.stl"  # a header of NUL bytes: LIGGGHTS' first line is empty
    nul.write_bytes(b"\0" * 80 + path.read_bytes()[80:])
    assert read_stl(nul).nodes.shape == (0, 3, 3)


FACET = "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n" \
        "endloop\nendfacet\n"


@pytest.mark.parametrize(("text", "message", "line"), [
    ("solid a\nsolid b\n", "New solid object begins without closing prior solid object.", 2),
    ("\nendsolid\n", "End of solid object found, but no begin.", 2),
    ("solid a\nfacet normal 0 0 1\nfacet normal 0 0 1\n",
     "New facet begins without closing prior facet.", 3),
    ("\nfacet normal 0 0 1\n", "New facet begins outside solid object.", 2),
    ("solid a\nfacet 0 0 1\n", "Facet normal not defined.", 2),
    ("solid a\nendfacet\n", "End of facet found, but no begin.", 2),
    ("solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nendloop\nendfacet\n",
     "Number of vertices not equal to three (no triangle).", 6),
    ("solid a\nfacet normal 0 0 1\nouter loop\nouter loop\n",
     "New outer loop begins without closing prior outer loop.", 4),
    ("solid a\nouter loop\n", "New outer loop begins outside facet.", 2),
    ("solid a\nendloop\n", "End of outer loop found, but no begin.", 2),
    ("solid a\nvertex 0 0 0\n", "Vertex found outside a loop.", 2),
    ("solid a\nfacet normal 0 0 1\nouter loop\n" + "vertex 0 0 0\n" * 4,
     "Can not have more than 3 vertices in a facet", 7),
])
def test_corrupt_ascii_files_name_the_line(tmp_path: Path, text: str, message: str,
                                           line: int) -> None:
    """LIGGGHTS' messages (a first line without ``solid`` would make the file binary: an
    empty first line keeps it ASCII)."""
    path = tmp_path / "bad.stl"
    path.write_text(text)
    with pytest.raises(ParseError) as info:
        read_stl(path)
    assert "Corrupt or unknown STL file: " + message in str(info.value)
    assert info.value.path == str(path) and info.value.line == line


def test_binary_files_shorter_than_their_count_are_corrupt(tmp_path: Path) -> None:
    blob = (DATA / "transforms" / "plate_binary.stl").read_bytes()
    for cut, count in ((blob[:-10], 2), (blob[:80] + bytes(4), 0)):
        path = tmp_path / "cut.stl"
        path.write_bytes(cut)
        with pytest.raises(ParseError, match=f"Error in reading binary STL file. .the header "
                                             f"counts {count} facets"):
            read_stl(path)


def test_ascii_quirks(tmp_path: Path) -> None:
    """``#`` comments, unknown words and lenient numbers as LIGGGHTS reads them; a vertex
    with two numbers (LIGGGHTS reads past the line) is refused as unfollowed."""
    path = tmp_path / "q.stl"
    path.write_text("solid a # name\ncolor red\n" + FACET.replace("vertex 1 0 0",
                                                                 "vertex 1.5.3 0x10 1e") +
                    "endsolid\n")
    assert read_stl(path).nodes[0, 1].tolist() == [1.5, 16.0, 1.0]
    path.write_text("solid a\n" + FACET.replace("vertex 1 0 0", "vertex 1 0"))
    with pytest.raises(UnsupportedError, match="fewer than three coordinates"):
        read_stl(path)


def _tiles(k: int) -> str:
    return "solid t\n" + "".join(FACET.replace("vertex 0 0 0", f"vertex {i} 0 5")
                                 for i in range(k)) + "endsolid\n"


def test_exclusion_list_walks_as_liggghts(tmp_path: Path) -> None:
    """ASCII: facet lines, the cursor skipping repeats; binary: facet numbers, no skipping
    (``meshtrifile_stl_binary``); an entry that matches no facet stops the walk."""
    path = tmp_path / "t.stl"
    path.write_text(_tiles(5))
    lines = read_stl(path).lines.tolist()
    kept = read_stl(path, exclusions=[lines[1], lines[1], lines[3]]).lines.tolist()
    assert kept == [lines[0], lines[2], lines[4]]
    stuck = read_stl(path, exclusions=[lines[1], lines[1] + 1, lines[3]]).lines.tolist()
    assert stuck == [lines[0], lines[2], lines[3], lines[4]]
    solid = trimesh.Trimesh(read_stl(path).nodes.reshape(-1, 3),
                            np.arange(15).reshape(5, 3), process=False)
    binary = tmp_path / "b.stl"
    binary.write_bytes(b"b".ljust(80) + trimesh.exchange.stl.export_stl(solid)[80:])
    assert read_stl(binary, exclusions=[2, 2, 4]).lines.tolist() == [1, 3, 4, 5]


def test_degenerate_duplicate_and_region_filters(tmp_path: Path) -> None:
    """Two corners equal to ``precision`` drop a facet silently; ``heal`` drops a facet all
    of whose corners an earlier one shares; ``region`` keeps facets with all corners in."""
    path = tmp_path / "f.stl"
    text = _tiles(3).replace("vertex 1 0 5", "vertex 1 0 0.0", 1)  # facet 1: degenerate
    close = text.replace("solid t", "solid u").replace("vertex 1 0 0\n",
                                                        "vertex 1.0000000001 0 0\n")
    path.write_text(text + close)  # facets 0 and 2 again, within the precision
    assert len(read_stl(path).nodes) == 4
    assert read_stl(path, heal=True).lines.tolist() == [2, 16]
    flat = tmp_path / "d.stl"
    flat.write_text(_tiles(2).replace("vertex 1 0 0", "vertex 0.000000001 0 5", 1))
    assert read_stl(flat).lines.tolist() == [9]  # the first facet's corners 0 and 1 agree
    assert len(read_stl(flat, precision=1e-10).nodes) == 2
    assert read_stl(path, keep=lambda x: x[0] < 1.5).nodes.shape == (2, 3, 3)


def test_transforms_act_in_deck_order() -> None:
    """``move`` then ``scale`` scales the move; ``rotate`` uses LIGGGHTS' pi (3.14159265)."""
    nodes = np.array([[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]])
    a = scale_nodes(move_nodes(nodes.copy(), (1.0, 0.0, 0.0)), 2.0)
    b = move_nodes(scale_nodes(nodes.copy(), 2.0), (1.0, 0.0, 0.0))
    assert a[0, 0, 0] == 4.0 and b[0, 0, 0] == 3.0
    turned = rotate_nodes(nodes.copy(), (0.0, 0.0, 2.0), 90.0)
    # one ulp of 1 (the quaternion products round); x is cos(3.14159265/2) = 1.8e-9, not 0
    assert abs(turned[0, 0, 1] - 1.0) <= 2.3e-16
    assert turned[0, 0, 0] == pytest.approx(np.cos(3.14159265 / 2.0), rel=1e-6)


# ----------------------------------------------------------------------------- the deck
HEAD = (DATA / "transforms" / "in.deck").read_text().split("fix wedge")[0]


@pytest.mark.parametrize(("words", "message"), [
    ("file plate.stl type 1 move 0 0", "Fix mesh/surface (id m): not enough arguments"),
    ("file plate.stl type 1 rotate axis 0 0 0 angle 3",
     "illegal magnitude of rotation axis"),
    ("file plate.stl scale 2", "Fix mesh/surface (id m): expecting keyword 'type'"),
    ("file plate.stl type 1 curvature 5 scale 2",
     "unknown keyword or wrong keyword order: scale"),
    ("file plate.stl type 1 precision 0.01", "0 < precision < 0.001 required"),
    ("file nosuch.stl type 1", "Cannot open mesh file"),
    ("file a.st type 1", "Illegal command, file name too short"),
    ("file plate.txt type 1", "Illegal command, need either an STL file or a VTK file"),
])
def test_fix_mesh_surface_errors(tmp_path: Path, words: str, message: str) -> None:
    shutil.copy(DATA / "filters" / "filters.stl", tmp_path / "plate.stl")
    shutil.copy(DATA / "filters" / "filters.stl", tmp_path / "plate.txt")
    (tmp_path / "in.deck").write_text(HEAD + f"fix m all mesh/surface {words}\n")
    with pytest.raises(ParseError) as info:
        run_script(tmp_path / "in.deck", log=io.StringIO())
    assert message in str(info.value)
    assert info.value.line == HEAD.count("\n") + 1


@pytest.mark.parametrize(("words", "reason"), [
    ("mesh/surface/stress file plate.stl type 1", "wall stresses"),
    ("mesh/surface file plate.stl type 1 surface_vel v_a 0 0", "variables"),
    ("mesh/surface file plate.stl type 1 element_exclusion_list write x.txt", "repair"),
    ("mesh/surface fix other type 1", "another fix"),
])
def test_refused_mesh_options_name_the_reason(tmp_path: Path, words: str, reason: str) -> None:
    shutil.copy(DATA / "filters" / "filters.stl", tmp_path / "plate.stl")
    (tmp_path / "in.deck").write_text(HEAD + f"fix m all {words}\n")
    with pytest.raises(UnsupportedError, match=reason):
        run_script(tmp_path / "in.deck", log=io.StringIO())


VTK_HEAD = "# vtk DataFile Version 2.0\nmesh\nASCII\nDATASET UNSTRUCTURED_GRID\n"


@pytest.mark.parametrize(("text", "error"), [
    (VTK_HEAD, "Expecting ASCII VTK mesh file, cannot continue"),  # '#': a comment
    (VTK_HEAD[2:], "Expecting ASCII VTK unstructured grid mesh file, cannot continue"),
    (VTK_HEAD[2:].replace("DATASET UNSTRUCTURED_GRID", '"DATASET UNSTRUCTURED_GRID"'), None),
    ("vtk\nmesh\n", "Mesh error - root causes: (a) mesh empty"),  # at the run
])
def test_vtk_mesh_files_as_liggghts_reads_them(tmp_path: Path, text: str,
                                               error: str | None) -> None:
    """LIGGGHTS 3.8.0's VTK reader counts only lines with a word and wants the fourth's
    first word to be ``DATASET UNSTRUCTURED_GRID``: standard files are its errors, a quoted
    line passes (and epsd3 refuses to follow it), a file of two lines is an empty mesh."""
    (tmp_path / "m.vtk").write_text(text)
    (tmp_path / "in.deck").write_text(HEAD + "fix m all mesh/surface file m.vtk type 1\nrun 1\n")
    with pytest.raises(ParseError) as info:
        run_script(tmp_path / "in.deck", log=io.StringIO())
    if error is None:
        assert isinstance(info.value, UnsupportedError) and "quoted" in str(info.value)
    else:
        assert error in str(info.value) and not isinstance(info.value, UnsupportedError)


def test_the_mesh_type_counts_at_the_run_without_a_wall(tmp_path: Path) -> None:
    """``FixMesh::max_type``: a mesh of type 3 in a box of two types stops the run, wall or
    not (LIGGGHTS' ``Properties::max_type``)."""
    shutil.copy(DATA / "filters" / "filters.stl", tmp_path / "plate.stl")
    deck = HEAD + "fix m all mesh/surface file plate.stl type 3\n"
    (tmp_path / "in.deck").write_text(deck)
    run_script(tmp_path / "in.deck", log=io.StringIO())
    (tmp_path / "in.deck").write_text(deck + "run 1\n")
    with pytest.raises(ParseError, match="Please increase the number of atom types"):
        run_script(tmp_path / "in.deck", log=io.StringIO())


def test_mesh_errors_of_the_setup_wait_for_the_run(tmp_path: Path) -> None:
    """A mesh outside the box is refused at ``run`` (LIGGGHTS' initialSetup), not before."""
    shutil.copy(DATA / "filters" / "filters.stl", tmp_path / "plate.stl")
    deck = HEAD + "fix m all mesh/surface file plate.stl type 1 move 1 0 0\n"
    (tmp_path / "in.deck").write_text(deck)
    run_script(tmp_path / "in.deck", log=io.StringIO())
    (tmp_path / "in.deck").write_text(deck + "run 1\n")
    with pytest.raises(ParseError, match=r"Mesh \(id m\): All 13 mesh elements have been "
                                         r"lost / left the domain\."):
        run_script(tmp_path / "in.deck", log=io.StringIO())


@settings(max_examples=30, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.binary(max_size=300), ascii_head=st.booleans())
def test_broken_stl_files_end_in_a_documented_status(tmp_path: Path, data: bytes,
                                                     ascii_head: bool,
                                                     capsys: pytest.CaptureFixture) -> None:
    """Random bytes (after ``solid`` or not) as the mesh file of a deck that runs: never a
    traceback, never an internal error."""
    (tmp_path / "m.stl").write_bytes((b"solid x\n" if ascii_head else b"") + data)
    (tmp_path / "in.deck").write_text(
        HEAD + "fix m all mesh/surface file m.stl type 1\n"
        "fix w all wall/gran model hertz tangential history rolling_friction epsd3 mesh "
        "n_meshes 1 meshes m\ndump d all mesh/stl 1 m*.stl\nrun 2\n")
    status = main(["run", str(tmp_path / "in.deck"), "--no-progress"])
    err = capsys.readouterr().err
    assert status in EXIT_STATUSES and status != EXIT_INTERNAL, err
    assert "Traceback" not in err
