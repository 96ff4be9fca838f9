"""Script control and output of ``epsd3 run`` against LIGGGHTS 3.8.0 (issue 10, item 4).

The deck ``tests/data/output/in.roll_sweep`` loops over three rolling-friction values with
``label``/``jump``/``next``/``if`` (two spheres rolling on a plane, 5,400 steps in all), with
``print``, ``fix print``, ``compute_modify thermo_temp dynamic yes``, ``thermo_modify``,
``run N every M "cmd"``, ``run N pre no post no``, ``run N upto``, ``dump custom`` (``%.17g``),
``dump custom/vtk`` to ``.vtk``, ``.vtu`` and ``.vtp``, ``dump atom/vtk`` and ``write_data``.
LIGGGHTS' output of it is stored in ``tests/data/output/roll_sweep/`` by
``tests/make_output.py``; ``epsd3 run`` must write the same:

- the trajectory dump, the fix print file, the data files (but their first line, which
  names the program) and the legacy VTK files: the same bytes (so every column agrees to 0
  of its range, bit for bit);
- the XML VTK files: the same values, read back with meshio (``.vtu``) or the standard
  library's XML parser (``.vtp``; meshio reads no polydata), independent of the VTK library
  that wrote them (LIGGGHTS' VTK prints single-precision points with more digits than the
  VTK on PyPI, the same float32 values); VTK's own readers, which ParaView uses, read every
  file;
- the screen: the thermo rows and every printed line.

The live tests (marker ``liggghts``) run the binary on the deck and on the ``run`` refusals.
"""

from __future__ import annotations

import io
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from epsd3.analysis.check import check_text
from epsd3.errors import ParseError, UnsupportedError
from epsd3.lexer import Command
from epsd3.liggghts.dump_vtk import custom_arrays, vtk_file_type
from epsd3.liggghts.script import ScriptRunner, run_script
from make_output import OUT, outputs, screen_lines
from make_rolling_models import parse_dump

meshio = pytest.importorskip("meshio")
vtk = pytest.importorskip("vtk")

LIGGGHTS = shutil.which("liggghts")
live = pytest.mark.skipif(LIGGGHTS is None, reason="the liggghts binary is not on PATH "
                          "(apt-get install liggghts)")
DECK = OUT / "in.roll_sweep"
STORED = OUT / "roll_sweep"


def run_deck(folder: Path, text: str) -> str:
    """Run deck ``text`` with ``epsd3 run`` in ``folder`` (with its ``post/``); the screen."""
    (folder / "post").mkdir(parents=True, exist_ok=True)
    (folder / "in.deck").write_text(text)
    log = io.StringIO()
    run_script(folder / "in.deck", log=log)
    return log.getvalue()


@pytest.fixture(scope="module")
def ours(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    folder = tmp_path_factory.mktemp("roll_sweep")
    return folder, run_deck(folder, DECK.read_text())


def test_the_same_files_as_liggghts(ours: tuple[Path, str]) -> None:
    assert outputs(ours[0]) == outputs(STORED)
    assert len(outputs(STORED)) == 31  # 1 dump, 1 print file, 3 data files, 26 VTK files


def test_trajectory_is_liggghts_to_the_bit_over_5400_steps(ours: tuple[Path, str]) -> None:
    text = (STORED / "dump.traj").read_text()
    frames = parse_dump(text)
    assert max(frames) == 5400 and len(frames) == 3 * 18 + 1  # each pass from its own step
    assert (ours[0] / "dump.traj").read_text() == text  # %.17g: 0 of each column's range
    speeds = np.array([np.abs(f[:, 4]).max() for f in frames.values()])
    assert speeds.min() > 0.01  # the spheres roll throughout: a moving scene, not a rest


def test_each_pass_rolls_differently(ours: tuple[Path, str]) -> None:
    """The loop really changes the rolling friction: the spin of sphere 1 (omegay) at the
    end of each pass differs."""
    frames = parse_dump((STORED / "dump.traj").read_text())
    ends = [frames[s][0, 11] for s in (1800, 3600, 5400)]
    assert len(set(ends)) == 3, ends


def test_prints_fix_print_and_thermo_are_liggghts(ours: tuple[Path, str]) -> None:
    assert (ours[0] / "track.txt").read_text() == (STORED / "track.txt").read_text()
    assert screen_lines(ours[1]) == (STORED / "screen.txt").read_text().splitlines()
    lines = (STORED / "screen.txt").read_text()
    assert "the largest rolling friction" in lines and "rmu 0.2" in lines
    assert lines.count("x1 = ") == 9  # run 1500 every 500: three chunks a pass


def test_write_data_is_liggghts_but_the_program_line(ours: tuple[Path, str]) -> None:
    for name in ("state_1800.data", "state_3600.data", "state_5400.data"):
        theirs = (STORED / name).read_text().splitlines()
        mine = (ours[0] / name).read_text().splitlines()
        assert theirs[0].startswith("LAMMPS data file via write_data")
        assert mine[1:] == theirs[1:]


def test_read_data_of_write_data_is_the_state_to_the_bit(tmp_path: Path) -> None:
    """Positions, velocities and spins read back bit for bit (the dump of the same step,
    %.17g, is the state); the mass is LIGGGHTS' 4 pi/3 r^3 rho of the written density; and
    write_data of what read_data read is the same file."""
    shutil.copy(STORED / "state_1800.data", tmp_path / "state.data")
    header = DECK.read_text().split("region box")[0].replace("processors * * *\n", "")
    text = header + "read_data state.data\nwrite_data again.data\n"
    run_deck(tmp_path, text)
    runner = ScriptRunner(tmp_path, log=io.StringIO())
    runner.frontend.run_text(header + "read_data state.data\n")
    runner.close()
    frame = parse_dump((STORED / "dump.traj").read_text())[1800]
    p = runner.p
    for k, arr in enumerate((p.x, p.v, p.omega)):
        cols = {0: (1, 4), 1: (4, 7), 2: (10, 13)}[k]
        assert np.array_equal(arr.T, frame[:, cols[0]:cols[1]])
    density = np.array([2500.0, 2000.0])
    r = np.array([0.005, 0.004])
    assert np.array_equal(p.radius, r)
    written = np.array([float(line.split()[3]) for line in
                        (tmp_path / "state.data").read_text().splitlines()[11:13]])
    assert np.allclose(written, density, rtol=4e-16, atol=0)  # m / (4 pi/3 r^3): round-off
    assert np.array_equal(p.mass, 4.0 * np.pi / 3.0 * r * r * r * written)
    assert (tmp_path / "again.data").read_text().splitlines()[1:] == (
        tmp_path / "state.data").read_text().splitlines()[1:]


def test_legacy_vtk_files_are_liggghts_bytes(ours: tuple[Path, str]) -> None:
    names = [p for p in outputs(STORED) if p.suffix == ".vtk" and "atoms" not in p.name]
    assert len(names) == 12  # six particle files and their boxes
    for rel in names:
        assert (ours[0] / rel).read_bytes() == (STORED / rel).read_bytes(), rel


def _vtp_arrays(path: Path) -> dict[str, np.ndarray]:
    """Points and point data of an ASCII ``.vtp`` file, read with the standard library."""
    root = ET.parse(path).getroot()
    out = {}
    for arr in root.iter("DataArray"):
        values = np.array(arr.text.split(), dtype=np.float64)
        width = int(arr.get("NumberOfComponents", "1"))
        out[arr.get("Name")] = values.reshape(-1, width) if width > 1 else values
    return out


def test_xml_vtk_files_read_back_as_liggghts(ours: tuple[Path, str]) -> None:
    """meshio (.vtu, and atom/vtk's XML in a .vtk name) and ElementTree (.vtp): the points
    and every array equal LIGGGHTS' files and the trajectory dump of the same step."""
    traj = parse_dump((STORED / "dump.traj").read_text())
    checked = 0
    for rel in outputs(STORED):
        if rel.suffix == ".vtp":
            a, b = _vtp_arrays(STORED / rel), _vtp_arrays(ours[0] / rel)
            assert a.keys() == b.keys() == {"id", "tq", "diameter", "Points", "connectivity",
                                            "offsets"}
            for key in a:  # LIGGGHTS' VTK prints float32 points with more digits
                same = a[key].astype(np.float32) if key == "Points" else a[key]
                assert np.array_equal(same, b[key].astype(same.dtype)), (rel, key)
            step = int(re.findall(r"\d+", rel.name)[0])
            assert np.array_equal(b["tq"], traj[step][:, 13:16])
        elif rel.suffix == ".vtu" or rel.name.startswith("atoms"):
            a = meshio.read(STORED / rel, file_format="vtu")
            b = meshio.read(ours[0] / rel, file_format="vtu")
            assert b.points.dtype == np.float32
            assert np.array_equal(a.points, b.points)
            assert list(a.point_data) == list(b.point_data)
            for key in a.point_data:
                assert np.array_equal(a.point_data[key], b.point_data[key]), (rel, key)
            step = int(re.findall(r"\d+", rel.name)[0])
            assert np.array_equal(b.points, traj[step][:, 1:4].astype(np.float32))
            velocity = "velocity_lin" if rel.name.startswith("atoms") else "v"
            assert np.array_equal(b.point_data[velocity], traj[step][:, 4:7])
        else:
            continue
        checked += 1
    assert checked == 6 + 4 + 4  # .vtu, .vtp, atom/vtk


def test_paraviews_reader_reads_every_file(ours: tuple[Path, str]) -> None:
    """VTK's readers (ParaView's) open each file: two points and the arrays named."""
    for rel in outputs(STORED):
        if rel.suffix not in (".vtk", ".vtu", ".vtp") or "boundingBox" in rel.name:
            continue
        path = str(ours[0] / rel)
        if rel.suffix == ".vtk" and not rel.name.startswith("atoms"):
            reader = vtk.vtkPolyDataReader()
        else:
            reader = {".vtp": vtk.vtkXMLPolyDataReader}.get(
                rel.suffix, vtk.vtkXMLUnstructuredGridReader)()
        reader.SetFileName(path)
        reader.Update()
        data = reader.GetOutput()
        assert data.GetNumberOfPoints() == 2, rel
        names = {data.GetPointData().GetArrayName(k)
                 for k in range(data.GetPointData().GetNumberOfArrays())}
        assert "id" in names, rel


def test_check_follows_the_deck() -> None:
    """epsd3 check refuses nothing of it; where it cannot tell, it is the loop's ``if`` on
    a state it does not step, not a command it does not model."""
    report = check_text(DECK.read_text(), path="in.roll_sweep", folder=OUT)
    assert report.verdict in ("accept", "cannot tell")
    assert not [r for r in report.cannot_tell if "not modelled" in r], report.cannot_tell


@pytest.mark.liggghts
@live
def test_liggghts_live_writes_the_stored_files(tmp_path: Path) -> None:
    shutil.copy(DECK, tmp_path / "in.deck")
    (tmp_path / "post").mkdir()
    done = subprocess.run([LIGGGHTS, "-in", "in.deck", "-log", "none"], cwd=tmp_path,
                          check=True, capture_output=True, text=True, timeout=300)
    assert outputs(tmp_path) == outputs(STORED)
    for rel in outputs(STORED):
        if rel.suffix in (".vtu", ".vtp") or rel.name.startswith("atoms"):
            continue  # XML: VTK writes data ranges with the text; compared by value above
        assert (tmp_path / rel).read_bytes() == (STORED / rel).read_bytes(), rel
    assert screen_lines(done.stdout) == (STORED / "screen.txt").read_text().splitlines()


# ----------------------------------------------------------------------------- run's words
BASE = DECK.read_text().split("variable rmu index")[0]

#: (lines after the deck's setup, LIGGGHTS' message). Each is refused by LIGGGHTS 3.8.0 at
#: the last line (recorded from the binary; the live test below runs it again).
RUN_REFUSALS = [
    ("run 20\nrun 10 upto", "Invalid run command upto value"),
    ("run 10 start 5", "Run command start value is after start of run"),
    ("run 10 stop 5", "Run command stop value is before end of run"),
    ("run 10 start -1", "Invalid run command start/stop value"),
    ("run 10 pre maybe", "Illegal run command"),
    ("run 10 every 0 NULL", "Illegal run command"),
    ("run 10 every 5", "Illegal run command"),
    ("run 10 frobnicate 1", "Illegal run command"),
    ("compute_modify nothing dynamic yes", "Could not find compute_modify ID"),
    ("compute_modify thermo_temp dynamic maybe", "Illegal compute_modify command"),
    ("compute_modify thermo_temp wobble 1", "Illegal compute_modify command"),
    ("fix p all print 10 x file nowhere/x.txt", "Cannot open fix print file nowhere/x.txt"),
    ("write_data nowhere/x.data", "Cannot open data file nowhere/x.data"),
    ("dump v all custom/vtk 10 post/v.vtx id", "dump custom/vtk: Could not find allowed "
     "filetype for serial writing"),
]


@pytest.mark.parametrize(("lines", "message"), RUN_REFUSALS)
def test_refusals_are_liggghts_messages_in_run_and_check(tmp_path: Path, lines: str,
                                                         message: str) -> None:
    text = BASE + lines + "\n"
    with pytest.raises(ParseError) as info:
        run_deck(tmp_path, text)
    assert not isinstance(info.value, UnsupportedError)
    assert message in str(info.value)
    assert f":{len(text.splitlines())}:" in str(info.value)  # the last line
    report = check_text(text, path="in.deck", folder=tmp_path)
    assert report.verdict == "refuse", report.cannot_tell
    assert any(message in p.message for p in report.problems)


@pytest.mark.parametrize("lines", ["run 20\nrun 30 upto", "run 10 start 0 stop 100",
                                   "run 10 every 5 NULL", "run 0 pre no post no",
                                   "compute_modify thermo_temp dynamic no extra 2"])
def test_check_accepts_run_keywords_for_certain(lines: str) -> None:
    report = check_text(BASE + lines + "\n", path="in.deck", folder=OUT)
    assert report.verdict == "accept", report.cannot_tell


@pytest.mark.liggghts
@live
@pytest.mark.parametrize(("lines", "message"), RUN_REFUSALS)
def test_refusal_messages_are_the_binarys(tmp_path: Path, lines: str, message: str) -> None:
    (tmp_path / "in.deck").write_text(BASE + lines + "\n")
    (tmp_path / "post").mkdir()
    unbuffered = ["stdbuf", "-o0", "-e0"] if shutil.which("stdbuf") else []  # error->one
    done = subprocess.run([*unbuffered, LIGGGHTS, "-in", "in.deck", "-log", "none"],
                          cwd=tmp_path, capture_output=True, timeout=60)
    assert done.returncode != 0
    screen = (done.stdout + done.stderr).decode(errors="replace")
    assert f"ERROR: {message}" in screen or f"ERROR on proc 0: {message}" in screen


def test_run_every_runs_the_commands_between_chunks(tmp_path: Path) -> None:
    """``every 4`` of 10 steps: chunks of 4, 4, 2, the commands after each, ``NULL`` none;
    ``run 0 every`` runs one empty chunk and its commands once."""
    screen = run_deck(tmp_path, BASE + 'run 10 every 4 "print A$(step)" "print B"\n'
                      'run 0 every 3 "print C$(step)"\nrun 5 every 2 NULL\n')
    assert re.findall(r"^[ABC]\d*$", screen, flags=re.M) == [
        "A4", "B", "A8", "B", "A10", "B", "C10"]
    assert screen.count("Loop time") == 3 + 1 + 3


def test_pre_no_keeps_the_forces_and_differs_from_a_setup(tmp_path: Path) -> None:
    """LIGGGHTS' setup recomputes the forces without a history update; ``pre no`` skips it,
    so the two continuations part in the last bits (the stored deck pins which is LIGGGHTS')."""
    def end(pre: str, folder: Path) -> str:
        run_deck(folder, BASE.replace("set atom 2 diameter", "set atom 1 vx 0.4\n"
                                      "set atom 2 diameter") + f"run 300\nrun 300 {pre}\n")
        return (folder / "dump.traj").read_text().split("ITEM: TIMESTEP\n600\n")[1]
    assert end("pre no", tmp_path / "no") != end("pre yes", tmp_path / "yes")


def test_vtk_arrays_are_in_liggghts_order() -> None:
    """``DumpParticle``'s enumeration orders the arrays; a full triple is one vector."""
    arrays = custom_arrays(("radius", "vz", "vx", "vy", "omegax", "id", "type", "type",
                            "c_n", "v_e", "fx", "ix", "iy", "iz", "x"))
    assert [(a.name, a.integer) for a in arrays] == [
        ("id", True), ("type", True), ("i", True), ("v", False), ("fx", False),
        ("radius", False), ("omegax", False), ("c_n", False), ("e", False)]
    assert arrays[3].columns == (5, 6, 4)  # vx vy vz, where they are among the columns


@pytest.mark.parametrize(("style", "name", "kind"), [
    ("custom/vtk", "a_*.vtk", "legacy"), ("custom/vtk", "a.vtp", "polydata"),
    ("custom/vtk", "post/a.vtu", "unstructured"), ("custom/vtk", "a.pvtu",
                                                   "parallel unstructured"),
    ("atom/vtk", "a.vtk", "unstructured"), ("atom/vtk", "a.txt", "unstructured"),
])
def test_vtk_file_types(style: str, name: str, kind: str) -> None:
    assert vtk_file_type(style, name) == kind


def test_parallel_vtk_files_are_refused_with_the_alternative(tmp_path: Path) -> None:
    with pytest.raises(UnsupportedError, match=r"use \.vtp or \.vtu"):
        run_deck(tmp_path, BASE + "dump v all custom/vtk 10 v.pvtu id\n")


def test_print_writes_and_appends_files(tmp_path: Path) -> None:
    run_deck(tmp_path, BASE + 'print "one" file p.txt\nprint "two" append p.txt screen no\n'
             'print "three" append p.txt newline no\n')
    assert (tmp_path / "p.txt").read_text() == "one\ntwo\nthree"


def test_fix_print_title_and_default_title(tmp_path: Path) -> None:
    run_deck(tmp_path, BASE + 'fix a all print 5 "s $(step)" file a.txt screen no\n'
             'fix b all print 4 "t" append b.txt title none screen no\nrun 10\n'
             "unfix a\nrun 5\n")
    assert (tmp_path / "a.txt").read_text() == "# Fix print output for fix a\ns 5\ns 10\n"
    assert (tmp_path / "b.txt").read_text() == "t\n" * 3  # steps 4, 8, 12


def test_thermo_temp_follows_dof_as_liggghts(tmp_path: Path) -> None:
    """c_thermo_temp: sum m v^2 / (dof k_B); dof = 3 N - extra, fixed at the run's setup
    unless dynamic: after one of two atoms leaves the box, only dynamic yes counts 3."""
    text = BASE.replace("set atom 2 diameter 0.008 density 2000",
                        "set atom 2 diameter 0.008 density 2000 vz 30.0")
    for dynamic, dof in (("no", 3.0), ("yes", 0.0)):
        folder = tmp_path / dynamic
        screen = run_deck(folder, text + f"compute_modify thermo_temp dynamic {dynamic}\n"
                          "thermo 1000\nrun 1000\n")
        rows = [line.split() for line in screen.splitlines() if line.startswith("    1000")]
        atoms, ke, temp = int(rows[0][1]), float(rows[0][2]), float(rows[0][4])
        assert atoms == 1
        want = 2.0 * ke / (dof * 1.3806504e-23) if dof > 0 else 0.0
        assert temp == pytest.approx(want, rel=1e-14)  # %.15g in the thermo row


def test_command_line_of_run_every_is_the_run_line(tmp_path: Path) -> None:
    """An error in a command of ``every`` names the ``run`` line, as LIGGGHTS' input->one."""
    text = BASE + 'run 10 every 5 "print ${nothing}"\n'
    with pytest.raises(ParseError) as info:
        run_deck(tmp_path, text)
    assert f":{len(text.splitlines())}:" in str(info.value)


def test_runner_without_vtk_names_the_extra(monkeypatch: pytest.MonkeyPatch,
                                            tmp_path: Path) -> None:
    import epsd3.liggghts.dump_vtk as dump_vtk

    def missing(name: str):
        raise ImportError(name)

    monkeypatch.setattr(dump_vtk.importlib, "import_module", missing)
    with pytest.raises(UnsupportedError, match=r"pip install 'epsd3\[vtk\]'"):
        run_deck(tmp_path, BASE + "dump v all custom/vtk 10 v.vtk id\nrun 0\n")


def test_command_record_of_builtin_computes(tmp_path: Path) -> None:
    """thermo_temp and thermo_kin_eng exist before any compute; defining one is reuse."""
    (tmp_path / "post").mkdir()
    runner = ScriptRunner(tmp_path, log=io.StringIO())
    try:
        runner.frontend.run_text(BASE)
        with pytest.raises(ParseError, match="Reuse of compute ID"):
            runner.command(Command("compute", ("thermo_temp", "all", "temp"), 1,
                                   "compute thermo_temp all temp"))
    finally:
        runner.close()  # the fix print file of BASE


def test_write_dump_makes_its_folders_as_liggghts(tmp_path: Path) -> None:
    """``Dump::Dump`` makes the folders of the file name (LIGGGHTS 3.8.0 writes
    ``new/x.dump`` where there was no ``new``), and epsd3 check accepts it."""
    text = BASE + "write_dump all custom new/x.dump id x\n"
    run_deck(tmp_path / "run", text)
    assert (tmp_path / "run" / "new" / "x.dump").read_text().startswith("ITEM: TIMESTEP\n0\n")
    (tmp_path / "check" / "post").mkdir(parents=True)
    assert check_text(text, path="in.deck", folder=tmp_path / "check").verdict == "accept"


def test_write_dump_is_one_frame_of_the_same_dump(tmp_path: Path) -> None:
    """``write_dump`` writes what a ``dump`` of the same columns writes at that step."""
    fmt = '"%d %.17g %.17g %.17g"'
    run_deck(tmp_path, BASE + f"dump d all custom 20 d.dump id x vx omegay\n"
             f"dump_modify d sort id format {fmt}\nrun 20\n"
             f"write_dump all custom w_*.dump id x vx omegay modify sort id format {fmt}\n")
    frames = (tmp_path / "d.dump").read_text().split("ITEM: TIMESTEP\n")
    assert (tmp_path / "w_20.dump").read_text() == "ITEM: TIMESTEP\n" + frames[2]


DECKS = Path(__file__).parent / "data" / "decks"


@pytest.mark.parametrize(("deck", "last_line"), [("in.ke_loop", "done"),
                                                 ("in.processors_serial", None)])
def test_pattern_decks_run(tmp_path: Path, deck: str, last_line: str | None) -> None:
    """The hand-written decks of these patterns run to their end."""
    shutil.copy(DECKS / deck, tmp_path / deck)
    log = io.StringIO()
    result = run_script(tmp_path / deck, log=log)
    assert result.runs
    if last_line is not None:
        assert log.getvalue().splitlines()[-1] == last_line


def test_restart_commands_name_the_alternatives(tmp_path: Path) -> None:
    shutil.copy(DECKS / "in.write_restart", tmp_path / "in.write_restart")
    with pytest.raises(UnsupportedError) as info:
        run_script(tmp_path / "in.write_restart", log=io.StringIO())
    message = str(info.value)
    assert "in.write_restart:27: restart:" in message
    assert "write_data FILE" in message and "save_checkpoint" in message


THERMO_DECK = BASE + """compute t2 all temp
compute_modify t2 extra 1
thermo_style custom step atoms ke c_thermo_temp c_t2 c_thermo_kin_eng
thermo_modify norm yes format float %.17g
thermo 25
run 50
"""


def _thermo_rows(screen: str) -> list[str]:
    return [line for line in screen.splitlines() if line.startswith("    ")]


def test_temperatures_are_intensive_and_count_extra(tmp_path: Path) -> None:
    """``norm yes`` divides ke and thermo_kin_eng by the atoms, not the temperatures; each
    temperature is 2 ke N / (dof k_B), dof = 3 N - extra (3 by default)."""
    rows = [line.split() for line in _thermo_rows(run_deck(tmp_path, THERMO_DECK))[1:]]
    assert len(rows) == 3
    for row in rows:  # rel 1e-15: a few ulps, LIGGGHTS multiplies by 1/(dof k_B) instead
        ke, t, t2, kin = (float(w) for w in row[2:6])
        assert kin == ke
        assert t == pytest.approx(2.0 * ke * 2 / (3.0 * 1.3806504e-23), rel=1e-15)
        assert t2 == pytest.approx(2.0 * ke * 2 / (5.0 * 1.3806504e-23), rel=1e-15)


@pytest.mark.liggghts
@live
def test_temperatures_are_the_binarys(tmp_path: Path) -> None:
    ours = _thermo_rows(run_deck(tmp_path / "ours", THERMO_DECK))
    (tmp_path / "theirs" / "post").mkdir(parents=True)
    (tmp_path / "theirs" / "in.deck").write_text(THERMO_DECK)
    done = subprocess.run([LIGGGHTS, "-in", "in.deck", "-log", "none"],
                          cwd=tmp_path / "theirs", capture_output=True, text=True, timeout=60,
                          check=True)
    assert _thermo_rows(done.stdout)[-3:] == ours[-3:]


def test_echo_writes_lines_and_substitutions_as_liggghts(tmp_path: Path) -> None:
    """``echo screen``: each line as read, then after each substitution, if blocks and
    continued lines included; ``echo none`` stops it (``echo.txt``: the binary's screen,
    its banner line removed)."""
    shutil.copy(OUT / "in.echo", tmp_path / "in.echo")
    log = io.StringIO()
    run_script(tmp_path / "in.echo", log=log)
    assert log.getvalue() == (OUT / "echo.txt").read_text()


@pytest.mark.liggghts
@live
def test_echo_is_the_binarys(tmp_path: Path) -> None:
    shutil.copy(OUT / "in.echo", tmp_path / "in.echo")
    done = subprocess.run([LIGGGHTS, "-in", "in.echo", "-log", "none"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=60, check=True)
    assert done.stdout.split("\n", 1)[1] == (OUT / "echo.txt").read_text()


@pytest.mark.parametrize(("words", "runs"), [
    ("* * *", True), ("1 * 1 map xyz", True), ("1 1 1 grid onelevel map cart", True),
    ("* * * file procs.txt", False), ("1 1 1 grid numa", False)])
def test_processors_of_a_serial_run(tmp_path: Path, words: str, runs: bool) -> None:
    text = BASE.replace("processors * * *", f"processors {words}") + "run 1\n"
    if runs:
        run_deck(tmp_path, text)
    else:
        with pytest.raises(UnsupportedError, match="a serial run"):
            run_deck(tmp_path, text)


def test_vtk_columns_binary_and_compressed_files_are_liggghts_bytes(tmp_path: Path) -> None:
    """Repeated words, image flags (``i``), scaled positions (a vector named ``""``, which
    VTK writes as ``unknown``), ``c_`` and ``v_`` arrays, ``binary yes`` with a ``label``,
    and a zlib-compressed ``.vtu`` (binary, so its bytes are VTK-version-proof): every
    stored file of LIGGGHTS, byte for byte; meshio reads the compressed one."""
    stored = OUT / "vtk_columns"
    run_deck(tmp_path, (OUT / "in.vtk_columns").read_text())
    assert outputs(tmp_path) == outputs(stored)
    for rel in outputs(stored):
        assert (tmp_path / rel).read_bytes() == (stored / rel).read_bytes(), rel
    legacy = (stored / "post" / "packing_10.vtk").read_text()
    assert "\nunknown 3 2 double\n" in legacy and "\ne 1 2 double\n" in legacy
    assert (stored / "post" / "b_10.vtk").read_bytes().split(b"\n")[1] == b"hello"
    grid = meshio.read(tmp_path / "post" / "c_10.vtu")
    assert grid.point_data["v"].shape == (2, 3)
    traj = np.array(grid.point_data["v"])
    assert traj[1, 0] == pytest.approx(-0.1, abs=1e-3)  # the second sphere, set vx -0.1


@pytest.mark.liggghts
@live
def test_liggghts_live_writes_the_stored_vtk_columns(tmp_path: Path) -> None:
    shutil.copy(OUT / "in.vtk_columns", tmp_path / "in.deck")
    (tmp_path / "post").mkdir()
    subprocess.run([LIGGGHTS, "-in", "in.deck", "-log", "none"], cwd=tmp_path, check=True,
                   capture_output=True, timeout=300)
    for rel in outputs(OUT / "vtk_columns"):
        assert (tmp_path / rel).read_bytes() == (OUT / "vtk_columns" / rel).read_bytes(), rel


@pytest.mark.liggghts
@live
def test_the_binary_makes_the_folders_of_dumps(tmp_path: Path) -> None:
    """What the two tests above rely on: Dump::Dump makes every folder of the file name."""
    (tmp_path / "post").mkdir()
    (tmp_path / "in.deck").write_text(BASE + "dump n all custom 5 new/sub/d.dump id\n"
                                      "write_dump all custom other/w.dump id\nrun 5\n")
    subprocess.run([LIGGGHTS, "-in", "in.deck", "-log", "none"], cwd=tmp_path, check=True,
                   capture_output=True, timeout=60)
    assert (tmp_path / "new" / "sub" / "d.dump").exists()
    assert (tmp_path / "other" / "w.dump").exists()
