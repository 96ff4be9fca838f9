"""The LIGGGHTS dump reader (:mod:`epsd3.liggghts.dump_read`).

LIGGGHTS 3.8.0's own dumps (``tests/data``) against the CSV copies made of them and against a
word-by-word ``float`` parse; epsd3's dump writer (:mod:`epsd3.liggghts.dump`) round-tripped
through the reader bit for bit on frames drawn by hypothesis, by both converters (pyarrow's
and NumPy's); broken files refused with the file and line.
"""

from __future__ import annotations

import gzip
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from epsd3.analysis.scenes import rolling_sphere
from epsd3.errors import InputError, ParseError
from epsd3.liggghts import dump_read
from epsd3.liggghts.dump import CUSTOM_KEYWORDS, Dump
from epsd3.liggghts.dump_read import (
    DumpFrame,
    DumpTruncatedWarning,
    dump_files,
    dump_trajectory,
    read_dump,
    read_dump_text,
)
from epsd3.testing.reference_case import CASES
from refdata import table

DATA = Path(__file__).parent / "data"
LIGGGHTS_OUT = DATA / "scripts" / "liggghts"
FEATURES = LIGGGHTS_OUT / "features" / "dump.features"


@pytest.fixture(params=["arrow", "numpy"])
def converter(request, monkeypatch) -> str:
    """Run a test with pyarrow's converter (when installed) and with NumPy's."""
    if request.param == "numpy":
        monkeypatch.setattr(dump_read, "_arrow_numbers", lambda *args: None)
    else:
        pytest.importorskip("pyarrow", reason="pyarrow (epsd3[parquet]) is not installed")
    return request.param


def words_parse(text: str) -> list[tuple[int, list[str], np.ndarray]]:
    """The brute-force twin: (step, names, rows) of each frame, every word through float()."""
    lines, out, i = text.splitlines(), [], 0
    while i < len(lines):
        n = int(lines[i + 3])
        rows = [[float(w) for w in line.split()] for line in lines[i + 9:i + 9 + n]]
        names = lines[i + 8].split()[2:]
        out.append((int(lines[i + 1]), names, np.array(rows).reshape(n, len(names))))
        i += 9 + n
    return out


def same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    """Equal doubles bit for bit (-0.0 is not 0.0), NaN equal to NaN."""
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    nan = np.isnan(a)
    return (a.shape == b.shape and np.array_equal(nan, np.isnan(b))
            and np.array_equal(a[~nan].view(np.uint64), b[~nan].view(np.uint64)))


# ----------------------------------------------------------------------------- LIGGGHTS' files
@pytest.mark.parametrize("path", [
    FEATURES, LIGGGHTS_OUT / "disc2d" / "dump.disc2d", LIGGGHTS_OUT / "lost" / "dump.lost",
    LIGGGHTS_OUT / "pair_mixed_on_run3" / "dump.contacts", DATA / "order" / "pile_local.dump",
    DATA / "order" / "pile_unsorted.dump", CASES / "epsd2_pair" / "dump.contacts.gz",
    CASES / "cdt_kick" / "dump.traj.gz"],
    ids=lambda p: f"{p.parent.name}/{p.name}")
def test_liggghts_dumps_read_as_every_word_through_float(path: Path, converter: str) -> None:
    text = gzip.decompress(path.read_bytes()).decode() if path.suffix == ".gz" else \
        path.read_text()
    frames = read_dump(path)
    twin = words_parse(text)
    assert [f.step for f in frames] == [s for s, _, _ in twin]
    for frame, (_, names, rows) in zip(frames, twin, strict=True):
        assert list(frame.columns) == names and frame.rows == rows.shape[0]
        assert frame.box.shape == (3, 2) and frame.tilt is None
        for k, name in enumerate(names):
            assert same_bits(frame.columns[name], rows[:, k]), name
        assert frame.style == ("local" if "NUMBER OF ENTRIES" in text else "custom")


def test_the_reference_dumps_are_their_csv_copies(converter: str) -> None:
    """LIGGGHTS' first 3 steps of roll_plane_base and pair_mixed_on: the traj.csv and
    contacts.csv rows of those steps, to the bit."""
    traj = dump_trajectory(LIGGGHTS_OUT / "roll_plane_base_run3" / "dump.traj", dt=1e-5)
    csv = table("roll_plane_base", "traj.csv")
    rows = np.flatnonzero(csv["step"] <= 3)
    assert traj.step.tolist() == csv["step"][rows].tolist() == [0, 1, 2, 3]
    for field, stem in (("x", ""), ("v", "v"), ("omega", "omega"), ("force", "f"),
                        ("torque", "tq")):
        assert same_bits(getattr(traj, field)[:, :, 0], csv.vec(stem)[:, rows].T), field
    pair = dump_trajectory(LIGGGHTS_OUT / "pair_mixed_on_run3" / "dump.atoms")
    csv = table("pair_mixed_on", "traj.csv")
    for atom in (1, 2):
        assert same_bits(pair.omega[:, :, atom - 1], csv.vec("omega", f"_{atom}")[:, :4].T)
        assert same_bits(pair.torque[:, :, atom - 1], csv.vec("tq", f"_{atom}")[:, :4].T)
    local = read_dump(LIGGGHTS_OUT / "pair_mixed_on_run3" / "dump.contacts")
    csv = table("pair_mixed_on", "contacts.csv")
    names = list(csv.columns)[2:]
    for k, frame in enumerate(local):
        assert frame.style == "local" and frame.rows == 1
        got = np.array([frame.columns[f"c_pgl[{c + 1}]"][0] for c in range(len(names))])
        assert same_bits(got, np.array([csv[name][k] for name in names]))


def test_an_unsorted_liggghts_dump_sorts_into_the_sorted_runs_arrays() -> None:
    """``pile_unsorted.dump`` (local atom order) at steps 0 and 4000 is, sorted by id, the
    id-sorted ``pile_order.npz`` of the same LIGGGHTS run at those steps."""
    traj = dump_trajectory(DATA / "order" / "pile_unsorted.dump")
    raw = read_dump(DATA / "order" / "pile_unsorted.dump")
    assert not np.all(np.diff(raw[-1].columns["id"]) > 0)  # really out of order
    ref = np.load(DATA / "order" / "pile_order.npz")
    for k, step in enumerate(traj.step):
        frame = ref["frames"][int(np.flatnonzero(ref["step"] == step)[0])]
        assert same_bits(traj.x[k], frame[:, 1:4].T)
        assert same_bits(traj.force[k, 0], frame[:, 10])
        assert np.isnan(traj.force[k, 1:]).all() and np.isnan(traj.v[k]).all()  # not dumped
    assert traj.n_contacts.tolist() == [-1, -1] and np.isnan(traj.t).all()


def test_per_step_files_merge_in_step_order(tmp_path: Path) -> None:
    """``dump.lower.*`` of the features scene, files 2200, 2250 and 2400, also gzipped, also
    named in any order."""
    frames = read_dump(LIGGGHTS_OUT / "features" / "dump.lower.*")
    assert [f.step for f in frames] == [2200, 2250, 2400]
    assert [p.name for p in dump_files(LIGGGHTS_OUT / "features" / "dump.lower.*")] == [
        "dump.lower.2200", "dump.lower.2250", "dump.lower.2400"]
    for step in (2400, 2200, 2250):  # 2400 before 2250 as text, after it as a number
        src = LIGGGHTS_OUT / "features" / f"dump.lower.{step}"
        (tmp_path / f"d.{step}0.gz").write_bytes(gzip.compress(src.read_bytes()))
    (tmp_path / "d.x0.gz").write_bytes(b"not a step")  # not matched by the pattern
    got = read_dump(tmp_path / "d.*0.gz")
    assert [f.step for f in got] == [2200, 2250, 2400]
    for a, b in zip(got, frames, strict=True):
        assert all(same_bits(a.columns[c], b.columns[c]) for c in ("vz", "omegay"))
    listed = read_dump([LIGGGHTS_OUT / "features" / f"dump.lower.{s}" for s in (2400, 2200)])
    assert [f.step for f in listed] == [2200, 2400]
    with pytest.raises(InputError, match="no dump file matches"):
        read_dump(tmp_path / "none.*")


# ----------------------------------------------------------------------------- round trips
NAMES = ["type", "radius", "mass", "x", "y", "z", "vx", "vy", "vz", "omegax", "omegay",
         "omegaz", "fx", "fy", "fz", "tqx", "tqy", "tqz", "c_cn[1]", "f_X[2]", "v_name"]
doubles = st.floats(allow_nan=False, width=64) | st.sampled_from([0.0, -0.0, 5e-324, 1e308])


@st.composite
def dumps(draw) -> tuple[list[str], list[tuple[int, list[np.ndarray]]], bool, bool]:
    """Column names, frames (step, one array per column) and the style and format flags."""
    local = draw(st.booleans())
    exact = draw(st.booleans())
    names = draw(st.lists(st.sampled_from(NAMES), min_size=1, max_size=6, unique=True))
    names = names if local else ["id", *names]
    steps = draw(st.lists(st.integers(0, 10**9), min_size=1, max_size=4, unique=True))
    frames = []
    for step in sorted(steps):
        n = draw(st.integers(0, 12))
        cols = []
        for name in names:
            if name == "id":
                cols.append(np.array(draw(st.permutations(range(1, n + 1))), dtype=np.int64))
            elif CUSTOM_KEYWORDS.get(name, False) and not local:
                cols.append(np.array(draw(st.lists(st.integers(1, 9), min_size=n, max_size=n))))
            else:
                cols.append(np.array(draw(st.lists(doubles, min_size=n, max_size=n)), float))
        frames.append((step, cols))
    return names, frames, local, exact


def write(folder: Path, filename: str, names, frames, local: bool, exact: bool) -> Dump:
    ints = tuple(not local and CUSTOM_KEYWORDS.get(c, False) for c in names)
    dump = Dump("d", "all", "local" if local else "custom", 1, filename, folder / filename,
                tuple(names), ints)
    if exact:
        dump.set_format(" ".join("%d" if i else "%.17g" for i in ints))
    for step, cols in frames:
        dump.write(step, "ffffpp", (-1.5, 0.0, -2.0), (1.5, 0.25, 1e-3), cols)
    dump.close()
    return dump


@given(dumps())
def test_epsd3_dumps_read_back_bit_for_bit(tmp_path_factory, drawn) -> None:
    """``%.17g`` gives back every double (both converters); ``%g`` gives float() of its text."""
    names, frames, local, exact = drawn
    folder = tmp_path_factory.mktemp("rt")
    write(folder, "one.dump", names, frames, local, exact)
    write(folder, "many.*", names, frames, local, exact)
    for arrow in (True, False):
        convert = dump_read._arrow_numbers
        if not arrow:
            dump_read._arrow_numbers = lambda *args: None
        try:
            for got in (read_dump(folder / "one.dump"), read_dump(folder / "many.*")):
                assert [f.step for f in got] == [s for s, _ in frames]
                for frame, (_, cols) in zip(got, frames, strict=True):
                    assert frame.style == ("local" if local else "custom")
                    assert frame.boundary == "ff ff pp" and frame.box.tolist() == [
                        [-1.5, 1.5], [0.0, 0.25], [-2.0, 1e-3]]
                    for name, col in zip(names, cols, strict=True):
                        got_col = frame.columns[name]
                        if got_col.dtype == np.int64:
                            assert np.array_equal(got_col, col)
                        else:
                            want = col if exact else np.array([float(f"{v:g}") for v in col])
                            assert same_bits(got_col, want), name
        finally:
            dump_read._arrow_numbers = convert


def test_dump_trajectory_is_the_simulations_trajectory(tmp_path: Path) -> None:
    """A rolling sphere's ``Simulation.run``, dumped by epsd3's writer in shuffled row
    order (two copies of the sphere, ids 2 and 1), loads into the same arrays."""
    traj = rolling_sphere(v0=0.5, rmu=0.1).run(300, record_every=50)
    names = ["id", "x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz",
             "fx", "fy", "fz", "tqx", "tqy", "tqz"]
    frames = []
    for k, step in enumerate(traj.step):
        cols = [np.array([2, 1])]
        for field in ("x", "v", "omega", "force", "torque"):
            a = getattr(traj, field)[k]
            cols += [np.array([a[c, 0] + 1.0, a[c, 0]]) for c in range(3)]
        frames.append((int(step), cols))
    write(tmp_path, "dump.traj", names, frames, local=False, exact=True)
    got = dump_trajectory(tmp_path / "dump.traj", dt=1e-5)
    assert np.array_equal(got.step, traj.step) and np.array_equal(got.t, traj.t)
    for field in ("x", "v", "omega", "force", "torque"):
        assert same_bits(getattr(got, field)[:, :, :1], getattr(traj, field)), field
        assert same_bits(getattr(got, field)[:, :, 1], getattr(traj, field)[:, :, 0] + 1.0)
    kept = dump_trajectory(tmp_path / "dump.traj", sort=False)
    assert same_bits(kept.x[:, :, 1:], traj.x)


def test_dump_trajectory_refuses_what_is_not_one_set_of_atoms(tmp_path: Path) -> None:
    frames = read_dump(FEATURES)
    with pytest.raises(InputError, match="dump local"):
        dump_trajectory(DATA / "order" / "pile_local.dump")
    with pytest.raises(InputError, match="no frames"):
        dump_trajectory([])
    cut = DumpFrame(step=9, box=frames[0].box, columns={k: v[:5] for k, v in
                                                        frames[0].columns.items()})
    with pytest.raises(InputError, match="step 9 has other columns or 5 atoms instead of 12"):
        dump_trajectory([frames[0], cut])
    moved = dict(frames[1].columns, id=frames[1].columns["id"] + 100)
    with pytest.raises(InputError, match="atoms of step 100 are not those of step 0"):
        dump_trajectory([frames[0], DumpFrame(step=100, box=frames[1].box, columns=moved)])
    twice = dict(frames[0].columns, id=np.ones(12, np.int64))
    with pytest.raises(InputError, match="atom id 1 appears twice"):
        dump_trajectory([DumpFrame(step=0, box=frames[0].box, columns=twice)])
    part = {k: v for k, v in frames[0].columns.items() if k != "id"}
    with pytest.raises(InputError, match="no id column"):
        dump_trajectory([DumpFrame(step=0, box=frames[0].box, columns=part)])
    with pytest.raises(InputError, match="none of the columns"):
        dump_trajectory([DumpFrame(step=0, box=frames[0].box, columns={"id": np.arange(3)})])
    with pytest.raises(InputError, match="`dt`"):
        dump_trajectory(FEATURES, dt=0.0)


# ----------------------------------------------------------------------------- broken files
TEXT = FEATURES.read_text()


@pytest.mark.parametrize(("text", "line", "message"), [
    (TEXT.replace(" 0.0050000000000000001 ", " 0.005x ", 1), 10, r"value 5 \('0.005x'\)"),
    (TEXT.replace("0 0 0 0 \n", "0 0 0 \n", 1), 10, "19 values in a row of 20 columns"),
    (TEXT.replace("\n1 1 0.0049", "\n1.5 1 0.0049", 1), 10, "column 'id' holds 1.5"),
    (TEXT.replace("NUMBER OF ATOMS\n12", "NUMBER OF ATOMS\n13", 1), 22, "fewer rows than"),
    (TEXT.replace("NUMBER OF ATOMS\n12", "NUMBER OF ATOMS\n11", 1), 21, "expected 'ITEM: TIM"),
    (TEXT.replace("ITEM: TIMESTEP\n100\n", "ITEM: TIMESTEP\n1e2\n", 1), 23, "not an integer"),
    (TEXT.replace("BOX BOUNDS ff ff ff\n0 0.05", "BOX BOUNDS ff ff ff\n0", 1), 6, "2 numbers"),
    (TEXT.replace("ITEM: NUMBER OF ATOMS", "ITEM: NUMBER OF BONDS", 1), 3, "NUMBER OF BONDS"),
    (TEXT.replace("ITEM: ATOMS id type", "ITEM: ENTRIES id type", 1), 9, "'ITEM: ATOMS ...'"),
    (TEXT.replace("ITEM: ATOMS id type", "ITEM: ATOMS id id", 1), 9, "appears twice"),
    (TEXT[:-40], 526, "12 atoms announced at line 529, 11 written"),
    (TEXT[:-1], 526, "incomplete"),
    (TEXT + "ITEM: TIMESTEP\n", 547, r"incomplete \(no time step\)"),
])
def test_broken_files_name_the_file_and_line(text: str, line: int, message: str,
                                             converter: str, tmp_path: Path) -> None:
    path = tmp_path / "dump.broken"
    path.write_text(text)
    with pytest.raises(ParseError, match=message) as err:
        read_dump(path)
    assert err.value.line == line and str(err.value).startswith(f"{path}:{line}: ")


def test_a_cut_last_frame_is_dropped_with_a_warning_when_allowed(tmp_path: Path) -> None:
    whole = read_dump(FEATURES)
    path = tmp_path / "dump.cut.gz"
    data = gzip.compress(TEXT.encode())
    path.write_bytes(data[:len(data) // 2])  # gzip stream stopped half way
    with pytest.raises(ParseError, match="gzip stream ends early"):
        read_dump(path)
    with pytest.warns(DumpTruncatedWarning, match=r"dump.cut.gz:\d+: the last frame is "):
        kept = read_dump(path, allow_truncated=True)
    assert 0 < len(kept) < len(whole) and [f.step for f in kept] == [
        f.step for f in whole[:len(kept)]]
    with pytest.warns(DumpTruncatedWarning):
        assert len(read_dump_text(TEXT[:-40], allow_truncated=True)) == len(whole) - 1
    (tmp_path / "p.1").write_text(TEXT[:-40])  # only the last file of several may be cut
    (tmp_path / "p.2").write_text(TEXT)
    with pytest.raises(ParseError, match=r"p\.1:526: the last frame is incomplete"):
        read_dump(tmp_path / "p.*", allow_truncated=True)
    (tmp_path / "bad.gz").write_bytes(b"plain text")
    with pytest.raises(ParseError, match="not a gzip file"):
        read_dump(tmp_path / "bad.gz")
    with pytest.raises(InputError, match="cannot read dump file"):
        read_dump(tmp_path / "missing.dump")


def test_triclinic_boxes_and_other_items_are_read() -> None:
    text = ("ITEM: TIMESTEP\n5\nITEM: TIME\n0.5\nITEM: NUMBER OF ATOMS\n1\n"
            "ITEM: BOX BOUNDS xy xz yz pp pp ff\n0 1 0.1\n0 2 0.2\n0 3 0.3\n"
            "ITEM: ATOMS id x\n7 0.25\n\n")
    (frame,) = read_dump_text(text)
    assert frame.step == 5 and frame.boundary == "pp pp ff"
    assert frame.box.tolist() == [[0, 1], [0, 2], [0, 3]] and frame.tilt.tolist() == [
        0.1, 0.2, 0.3]
    assert frame.columns["id"].tolist() == [7] and frame.columns["x"].tolist() == [0.25]
