"""``fix insert/stream`` as LIGGGHTS 3.8.0 runs it: insertion through a mesh face, then release.

Three kinds of evidence:

* ``epsd3 run`` on the decks of ``tests/data/insert_stream`` (a square face of two triangles
  over a floor, the square tilted with no walls (spheres lost through the floor), a face of
  ten triangles of different areas, the same as a ``mesh/surface/planar`` with ``all_in
  yes``; stored by ``tests/make_insert_stream.py`` and, when
  ``liggghts`` is on PATH, made again live) against LIGGGHTS' dumps and log lines: the
  inserted positions, radii, velocities (held at ``v_normal``, then released with ``vel``)
  are LIGGGHTS' bits at every insertion step, and the trajectories to the end (6,000 steps);
* LIGGGHTS' errors for the words and the settings of insert/stream, message for message;
* the parts: the face's random points against LIGGGHTS' algorithm written out one draw at a
  time, the triangles chosen in proportion to their areas, the holding and release.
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

from epsd3.analysis.check import check_text
from epsd3.dem.mesh import TriangleMesh
from epsd3.errors import ParseError, UnsupportedError
from epsd3.liggghts.insertion_face import MESH_SEED, InsertionFace
from epsd3.liggghts.random_numbers import ParkMiller
from epsd3.liggghts.script import run_script
from make_insert_stream import DECKS, FACES, OUT, write_stl
from make_insertion import log_lines, parse_dump

LIGGGHTS = shutil.which("liggghts")
live = pytest.mark.skipif(LIGGGHTS is None, reason="the liggghts binary is not on PATH "
                          "(apt-get install liggghts)")


def stored(name: str, file: str) -> str:
    """The text of a stored LIGGGHTS output of deck ``name``."""
    return gzip.decompress((OUT / name / f"{file}.gz").read_bytes()).decode()


def _copy(name: str, folder: Path) -> Path:
    for file in ("in.deck", "face.stl"):
        shutil.copy(OUT / name / file, folder)
    return folder / "in.deck"


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, tuple[str, dict[int, np.ndarray]]]:
    out = {}
    for name in DECKS:
        folder = tmp_path_factory.mktemp(name)
        log = io.StringIO()
        run_script(_copy(name, folder), log=log)
        out[name] = log.getvalue(), parse_dump((folder / "dump.traj").read_text())
    return out


def _insertion_steps(name: str) -> list[int]:
    return [int(s) for s in re.findall(r"at step (\d+)", stored(name, "log.info"))]


@pytest.mark.parametrize("name", list(DECKS))
def test_log_has_liggghts_insertion_lines(name, runs):
    log, _ = runs[name]
    assert log_lines(log) == stored(name, "log.info")


@pytest.mark.parametrize("name", list(DECKS))
def test_every_insertion_step_is_liggghts_bits(name, runs):
    """At each insertion step the new atoms are LIGGGHTS': ids, types, radii, masses,
    positions on the extruded face, ``v_normal`` (or the release velocity of a sphere
    released at once), no spin and no force."""
    _, mine = runs[name]
    ref = parse_dump(stored(name, "dump.traj"))
    steps = _insertion_steps(name)
    assert len(steps) >= 3
    for step in steps:
        assert step in ref, f"{name}: insertion step {step} is not dumped"
        np.testing.assert_array_equal(mine[step], ref[step], err_msg=f"step {step}")


@pytest.mark.parametrize("name", list(DECKS))
def test_trajectory_is_liggghts_bits_to_the_end(name, runs):
    # the held spheres are put on their straight line each step, released at LIGGGHTS' step
    # with its velocity; the pair and wall forces are LIGGGHTS' order (epsd3.dem.ordering),
    # so the contract's 1e-12 of each column's range is met with 0
    _, mine = runs[name]
    ref = parse_dump(stored(name, "dump.traj"))
    assert mine.keys() == ref.keys()
    for step, rows in ref.items():
        np.testing.assert_array_equal(mine[step], rows, err_msg=f"step {step}")
    assert max(ref) - min(_insertion_steps(name)) >= 5000


@pytest.mark.parametrize("name", list(DECKS))
def test_held_spheres_move_at_v_normal_until_released(name, runs):
    """Between insertion and release a sphere moves on a straight line at one velocity, with
    no spin and no force; after its release its velocity changes (gravity acts)."""
    _, mine = runs[name]
    first = _insertion_steps(name)[0]
    a, b = mine[first], mine[first + 50]
    assert np.array_equal(a[:, 0], b[:, 0])  # no insertion in between
    held = ((b[:, 7:10] == a[:, 7:10]).all(axis=1) & (b[:, 10:16] == 0.0).all(axis=1)
            & (a[:, 10:16] == 0.0).all(axis=1))
    assert held.sum() >= 3
    # x = x_ins + v (step - step_ins) dt: the 50 steps' move is v 50 dt within round-off
    np.testing.assert_allclose(b[held, 4:7] - a[held, 4:7], a[held, 7:10] * 50 * 2e-5,
                               rtol=0, atol=1e-15)
    late = mine[max(mine)]
    assert not (late[:len(a), 7:10] == a[:, 7:10]).all(axis=1).any()


@live
@pytest.mark.liggghts
@pytest.mark.parametrize("name", list(DECKS))
def test_live_liggghts_gives_the_stored_runs(name, tmp_path):
    _copy(name, tmp_path)
    done = subprocess.run([LIGGGHTS, "-in", "in.deck", "-log", "log.liggghts"], cwd=tmp_path,
                          capture_output=True, timeout=900)
    assert done.returncode == 0
    assert (tmp_path / "dump.traj").read_text() == stored(name, "dump.traj")
    assert log_lines((tmp_path / "log.liggghts").read_text()) == stored(name, "log.info")


@live
@pytest.mark.liggghts
@pytest.mark.parametrize("runs_text", ["run 1000\nrun 2000\nrun 3500\n",
                                       "run 900\nunfix ins\nrun 2000\n"])
def test_held_spheres_across_runs_and_unfix_are_liggghts_bits_live(runs_text, tmp_path):
    """Spheres held across a run's setup, and set free by ``unfix`` while held (LIGGGHTS
    deletes the release data with the last insert/stream fix): the square deck in both."""
    deck = (OUT / "square" / "in.deck").read_text()
    assert "run 6500\n" in deck
    for who in ("epsd3", "liggghts"):
        folder = tmp_path / who
        folder.mkdir()
        _copy("square", folder)
        (folder / "in.deck").write_text(deck.replace("run 6500\n", runs_text))
    subprocess.run([LIGGGHTS, "-in", "in.deck", "-log", "none"], cwd=tmp_path / "liggghts",
                   capture_output=True, timeout=600, check=True)
    run_script(tmp_path / "epsd3" / "in.deck", log=io.StringIO())
    theirs = (tmp_path / "liggghts" / "dump.traj").read_bytes()
    assert theirs and (tmp_path / "epsd3" / "dump.traj").read_bytes() == theirs


@pytest.mark.parametrize("name", list(DECKS))
def test_check_does_not_refuse_the_decks(name, tmp_path):
    _copy(name, tmp_path)
    assert check_text((tmp_path / "in.deck").read_text(), folder=tmp_path).verdict != "refuse"


# ---------------------------------------------------------------------------- LIGGGHTS' errors
_SQUARE = (OUT / "square" / "in.deck").read_text()
_INS = re.search(r"fix ins all insert/stream.*?extrude_length 0\.012\n", _SQUARE, re.S).group(0)
_OK = "seed 32452867 distributiontemplate mix"
_RATE = "nparticles 20 particlerate 3000"


def _variant(fix: str, face: str = "square") -> tuple[str, str]:
    return _SQUARE.replace(_INS, fix + "\n").replace("run 6500", "run 200"), face


def _stream(words: str, face: str = "square") -> tuple[str, str]:
    return _variant(f"fix ins all insert/stream {_OK} {words}", face)


#: name -> ((deck, face), LIGGGHTS' message without its source tail; "" where it runs).
VARIANTS = {
    "no_face": (_stream(f"{_RATE} vel constant 0 0 -1 extrude_length 0.012"),
                "Fix insert/stream (id ins): must define an insertion face"),
    "no_mesh_fix": (_stream(f"{_RATE} vel constant 0 0 -1 insertion_face nosuch "
                            "extrude_length 0.012"),
                    "Fix insert/stream (id ins): Could not find fix mesh/surface id you "
                    "provided"),
    "not_mesh": (_stream(f"{_RATE} vel constant 0 0 -1 insertion_face grav "
                         "extrude_length 0.012"),
                 "Fix insert/stream (id ins): The fix belonging to the id you provided is "
                 "not of type mesh"),
    "negative_extrusion": (_stream(f"{_RATE} insertion_face face extrude_length -1"),
                           "Fix insert/stream (id ins): invalid extrude_length"),
    "duration_zero": (_stream(f"{_RATE} insertion_face face duration 0"),
                      "Fix insert/stream (id ins): 'duration' can not be < 1"),
    "parallel_word": (_stream(f"{_RATE} insertion_face face parallel maybe"),
                      "Fix insert/stream (id ins): expecting 'yes' or 'no' for 'parallel'"),
    "order": (_stream(f"insertion_face face {_RATE}"),
              "Fix insert/stream (id ins): unknown keyword or wrong keyword order"),
    "ntry": (_stream(f"{_RATE} insertion_face face extrude_length 0.012 ntry_mc 10"),
             "Fix insert/stream (id ins): ntry_mc must be > 1000"),
    "slow_normal": (_stream(f"{_RATE} vel constant 1 0 0 insertion_face face "
                            "extrude_length 0.012"),
                    "Fix insert/stream (id ins): insertion velocity projected on face normal "
                    "is < 1e-3"),
    "no_extrusion": (_stream(f"{_RATE} vel constant 0 0 -1 insertion_face face"),
                     "Fix insert/stream (id ins): must define either 'insert_every' or "
                     "'extrude_length'"),
    "both": (_stream(f"{_RATE} insert_every 100 vel constant 0 0 -1 insertion_face face "
                     "extrude_length 0.012"),
             "Fix insert/stream (id ins): must not provide both 'insert_every' and "
             "'extrude_length'"),
    "duration_and_length": (_stream(f"{_RATE} vel constant 0 0 -1 insertion_face face "
                                    "extrude_length 0.012 duration 10"),
                            "Fix insert/stream (id ins): must not provide both "
                            "'extrude_length' and 'duration'"),
    "short_extrusion": (_stream(f"{_RATE} vel constant 0 0 -1 insertion_face face "
                                "extrude_length 0.007"),
                        "Fix insert/stream (id ins): 'extrude_length' is too small"),
    "fast": (_stream(f"{_RATE} vel constant 0 0 -1000 insertion_face face "
                     "extrude_length 0.012"),
             "Fix insert/stream (id ins): insertion velocity too high or extrude_length too "
             "low"),
    "once": (_stream("nparticles 20 insert_every once vel constant 0 0 -1 insertion_face "
                     "face"),
             "Fix insert/stream (id ins): 'insert_every' must be > 0"),
    "long_duration": (_stream(f"{_RATE} insert_every 100 vel constant 0 0 -10 "
                              "insertion_face face duration 200"),
                      "Fix insert/stream (id ins): 'duration' > 'insert_every' not allowed"),
    "thin": (_stream(f"{_RATE} insert_every 100 vel constant 0 0 -1 insertion_face face"),
             "Fix insert/stream (id ins): 'insert_every' or 'vel' is too small, or (bounding) "
             "radius of inserted particles too large"),
    "no_count": (_stream("nparticles 0 particlerate 3000 vel constant 0 0 -1 insertion_face "
                         "face extrude_length 0.012"),
                 "Fix insert/stream (id ins): must define either 'nparticles' or 'mass'"),
    "no_rate": (_stream("nparticles 20 vel constant 0 0 -1 insertion_face face "
                        "extrude_length 0.012"),
                "Fix insert/stream (id ins): must define either 'massrate' or "
                "'particlerate'"),
    "outside": (_variant(f"fix ins all insert/stream {_OK} {_RATE} vel constant 0 0 -1 "
                         "insertion_face face extrude_length 0.012", "high"),
                "Fix insert/stream (id ins): insertion volume could not be distributed "
                "properly in parallel. Bad decomposition or insertion face extrusion is too "
                "small or outside domain"),
    "bent": (_stream(f"{_RATE} vel constant 0 0 -1 insertion_face face extrude_length 0.012",
                     "bent"),
             "Fix insert/stream (id ins): command requires a planar face for insertion"),
    "all_in_plain": (_stream(f"{_RATE} vel constant 0 0 -1 all_in yes insertion_face face "
                             "extrude_length 0.012"),
                     "Fix insert/stream (id ins): using all_in yes requires you to use a fix "
                     "mesh/surface/planar"),
    "rate_at_once": (_stream(f"{_RATE} insert_every 1000 vel constant 0 0 -1 insertion_face "
                             "face duration 1000"), ""),
}

#: Faces of the variants beyond :data:`FACES`: above the box, and folded along a diagonal.
_FACES = {**FACES, "high": FACES["square"] + np.array([0.0, 0.0, 0.05]),
          "bent": np.array([[[-0.015, -0.015, 0.07], [0.015, -0.015, 0.07],
                             [0.015, 0.015, 0.07]],
                            [[-0.015, -0.015, 0.07], [0.015, 0.015, 0.07],
                             [-0.015, 0.015, 0.075]]])}


def _write(name: str, folder: Path) -> Path:
    (text, face), _ = VARIANTS[name]
    (folder / "in.deck").write_text(text)
    write_stl(folder / "face.stl", _FACES[face])
    return folder / "in.deck"


@pytest.mark.parametrize("name", list(VARIANTS))
def test_epsd3_run_stops_as_liggghts(name, tmp_path):
    deck = _write(name, tmp_path)
    message = VARIANTS[name][1]
    if message == "":
        run_script(deck, log=io.StringIO())
        return
    with pytest.raises(ParseError) as err:
        run_script(deck, log=io.StringIO())
    assert not isinstance(err.value, UnsupportedError)
    assert message in str(err.value)


@pytest.mark.parametrize("name", list(VARIANTS))
def test_check_never_contradicts_liggghts(name, tmp_path):
    deck = _write(name, tmp_path)
    verdict = check_text(deck.read_text(), folder=tmp_path).verdict
    assert verdict != ("refuse" if VARIANTS[name][1] == "" else "accept")


@live
@pytest.mark.liggghts
@pytest.mark.slow  # LIGGGHTS rerun; epsd3 against its stored stops stays in the default suite
@pytest.mark.parametrize("name", list(VARIANTS))
def test_live_liggghts_stops_as_stored(name, tmp_path):
    _write(name, tmp_path)
    message = VARIANTS[name][1]
    done = subprocess.run([LIGGGHTS, "-in", "in.deck", "-log", "log.liggghts"], cwd=tmp_path,
                          capture_output=True, timeout=300)
    assert (done.returncode == 0) == (message == "")
    if message:
        log = (tmp_path / "log.liggghts").read_text(errors="replace")
        assert f"ERROR: {message} (" in log


def test_save_template_is_refused_with_the_reason(tmp_path):
    (text, face) = _stream(f"{_RATE} vel constant 0 0 -1 insertion_face face extrude_length "
                           "0.012 save_template yes")
    (tmp_path / "in.deck").write_text(text)
    write_stl(tmp_path / "face.stl", _FACES[face])
    with pytest.raises(UnsupportedError, match="save_template"):
        run_script(tmp_path / "in.deck", log=io.StringIO())


def test_periodic_boundary_is_refused_with_the_reason(tmp_path):
    (text, face) = _stream(f"{_RATE} vel constant 0 0 -1 overlapcheck no insertion_face face "
                           "extrude_length 0.012")
    text = text.replace("boundary f f f", "boundary p f f")
    text = re.sub(r"fix x(lo|hi) .*?\n.*?\n", "", text)
    (tmp_path / "in.deck").write_text(text)
    write_stl(tmp_path / "face.stl", _FACES[face])
    with pytest.raises(UnsupportedError, match="periodic"):
        run_script(tmp_path / "in.deck", log=io.StringIO())


# ---------------------------------------------------------------------------- the parts
def _liggghts_points(nodes: np.ndarray, n: int) -> tuple[np.ndarray, int]:
    """``TriMesh::generateRandomOwnedGhost`` n times, one draw at a time, with the
    recursive ``searchElementByAreaAcc`` (the areas from the core's mesh)."""
    rng, acc = ParkMiller(MESH_SEED), np.cumsum(TriangleMesh(nodes).area).tolist()

    def search(area: float, lo: int, hi: int) -> int:
        if (lo < 1 or area > acc[lo - 1]) and area <= acc[lo]:
            return lo
        if (hi < 1 or area > acc[hi - 1]) and area <= acc[hi]:
            return hi
        mid = (lo + hi) // 2
        return search(area, mid, hi) if area > acc[mid] else search(area, lo, mid)

    out = []
    for _ in range(n):
        chosen = search(rng.uniform() * acc[-1], 0, len(acc) - 1)
        while True:
            u, v = rng.uniform(), rng.uniform()
            if not u + v > 1:
                break
        node = nodes[chosen].tolist()
        out.append([(1.0 - u - v) * node[0][k] + v * node[1][k] + u * node[2][k]
                    for k in range(3)])
    return np.array(out).T, rng.seed


@pytest.mark.parametrize("face", list(FACES))
def test_face_points_are_liggghts_draw_for_draw(face):
    nodes = FACES[face]
    ref, state = _liggghts_points(nodes, 2012)
    mine = InsertionFace(TriangleMesh(nodes))
    # batches (2000, 9) and one number at a time (1, 2) give the same points
    got = np.hstack([mine.points(2000), mine.points(1), mine.points(2), mine.points(9)])
    np.testing.assert_array_equal(got, ref)
    assert mine.random.seed == state  # the generator is where 2012 single draws leave it


def test_triangles_are_chosen_in_proportion_to_their_areas():
    """Ten triangles of different areas: the counts of 200,000 points per triangle are within
    4.5 standard deviations of the binomial expectation (a fixed seed: deterministic)."""
    mesh = TriangleMesh(FACES["strips"])
    face = InsertionFace(mesh)
    n = 200_000
    x = face.points(n)
    hit = np.zeros(mesh.ntri, np.int64)
    for k in range(mesh.ntri):  # which triangle each point lies on (the strips do not overlap)
        single = InsertionFace(TriangleMesh(mesh.nodes[k:k + 1]))
        hit[k] = np.count_nonzero(single.on_surface(x))
    p = mesh.area / mesh.area.sum()
    # points on a shared edge count for both triangles: at most a handful in 200,000
    assert abs(hit.sum() - n) < 20
    sigma = np.sqrt(n * p * (1 - p))
    assert np.all(np.abs(hit - n * p) < 4.5 * sigma), (hit, n * p)


def test_points_are_uniform_within_a_triangle():
    """The barycentric rejection gives a uniform density: the mean of the points of one
    triangle is its centroid within 4.5 standard errors."""
    nodes = FACES["tilted"][:1]
    face = InsertionFace(TriangleMesh(nodes))
    x = face.points(100_000)
    centre = nodes[0].mean(axis=0)
    err = x.std(axis=1) / np.sqrt(x.shape[1])
    assert np.all(np.abs(x.mean(axis=1) - centre) < 4.5 * err + 1e-15)


def test_planarity_follows_the_curvature():
    assert InsertionFace(TriangleMesh(FACES["strips"])).planar
    assert not InsertionFace(TriangleMesh(_FACES["bent"])).planar


def _outline_distance(x: np.ndarray, nodes: np.ndarray) -> np.ndarray:
    """In-plane distance (m) of points (3, n) to the outline of a horizontal rectangle."""
    lo, hi = nodes.reshape(-1, 3).min(axis=0), nodes.reshape(-1, 3).max(axis=0)
    return np.minimum(x[:2] - lo[:2, None], hi[:2, None] - x[:2]).min(axis=0)


@pytest.mark.parametrize(("face", "most"), [("square", 0.0), ("strips", 0.2)])
def test_all_in_points_keep_off_the_face_edges_as_liggghts_lists_them(face, most):
    """``all_in yes`` (delta 2.5 mm): on the square every point keeps delta off the outline
    (both triangles list all four active edges); on the ten strips LIGGGHTS' six listed edges
    per triangle (its replacement rule) miss some near ones, so a few points come closer,
    but less than a fifth as many as without all_in (the deck ``planar`` is its bits)."""
    nodes, delta = FACES[face], 0.0025
    mesh = TriangleMesh(nodes)
    within = InsertionFace(mesh)
    x = np.array([within.point_within(delta)[0] for _ in range(3000)]).T
    distance = _outline_distance(x, nodes)
    anywhere = np.mean(_outline_distance(InsertionFace(mesh).points(3000), nodes) < delta)
    assert anywhere > 0.25
    assert np.mean(distance < delta) <= most * anywhere
    if most == 0.0:  # and the points come close to delta: the rule is not stricter
        assert delta <= distance.min() < 1.2 * delta
