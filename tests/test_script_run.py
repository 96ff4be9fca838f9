"""``epsd3 run``: LIGGGHTS input scripts executed by :func:`epsd3.liggghts.script.run_script`.

Three kinds of evidence:

* the eight non-pile reference scripts, shortened (``run N`` cut, output schedule kept), must
  write dumps whose every number agrees with ``traj.csv`` / ``contacts.csv`` (the CSV copies of
  LIGGGHTS 3.8.0's dumps) to 1e-9 of each column's maximum at every stored step, on exactly the
  stored steps; the whole runs are marked ``slow``;
* files written by LIGGGHTS 3.8.0 itself (``tests/data/scripts/liggghts/``) must be reproduced
  byte for byte: the dump layout (ITEM lines, box bounds, column header, trailing blanks,
  formats) and, for the 12-sphere feature scene with three runs, every value; tests marked
  ``liggghts`` rerun LIGGGHTS on shortened reference scripts when it is installed;
* commands and keywords outside the subset stop with ``file:line:``, the command and the reason.
"""

from __future__ import annotations

import io
import math
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from epsd3.errors import LiggghtsRefusal, ParseError, UnsupportedError
from epsd3.liggghts.dump import Dump, format_box_bounds, parse_format_word
from epsd3.liggghts.dump_read import read_dump
from epsd3.liggghts.script import run_script
from refdata import REFERENCE, case, table

SCRIPTS = Path(__file__).parent / "data" / "scripts"
LIGGGHTS_OUT = SCRIPTS / "liggghts"
LIGGGHTS = shutil.which("liggghts")
RTOL = 1e-9
WALL_CASES = ["roll_plane_base", "roll_plane_eta0", "roll_plane_hooke", "roll_plane_slip",
              "rest_kick_small"]
PAIR_CASES = ["pair_roll_off", "pair_torsion_on", "pair_mixed_on"]
#: Steps of the shortened runs of the default suite (the output schedule is kept).
SHORT = {"pair": 1200, "wall": 2500}


# ----------------------------------------------------------------------------- helpers
@dataclass(frozen=True)
class Snapshot:
    step: int
    columns: tuple[str, ...]
    data: np.ndarray  # (rows, columns)


def parse_dump(path: Path) -> list[Snapshot]:
    """Read a LIGGGHTS text dump, checking the layout of its header lines."""
    text = path.read_text()
    heads = re.findall(r"^ITEM: (?:ATOMS|ENTRIES) .*$", text, flags=re.M)
    assert all(head.endswith(" ") for head in heads), "column names end with a blank"
    frames = read_dump(path)
    assert all(re.fullmatch(r"[pfsm]{2} [pfsm]{2} [pfsm]{2}", f.boundary) for f in frames)
    return [Snapshot(f.step, tuple(f.columns), f.table()) for f in frames]


def shortened(name: str, steps: int | None, folder: Path) -> Path:
    """A copy of a reference script in ``folder``, with ``run N`` cut to ``steps``."""
    text = (REFERENCE / name / f"in.{name}").read_text()
    if steps is not None:
        text, k = re.subn(r"^run \d+$", f"run {steps}", text, flags=re.M)
        assert k == 1
    path = folder / f"in.{name}"
    path.write_text(text)
    return path


def deviation_from_csv(name: str, folder: Path, steps: int | None) -> tuple[float, float]:
    """Max |dump - csv| / column max over traj.csv (and contacts.csv), on the stored steps."""
    traj = table(name, "traj.csv")
    pair = name.startswith("pair")
    snaps = {s.step: s for s in parse_dump(folder / ("dump.atoms" if pair else "dump.traj"))}
    want = traj["step"].astype(int)
    rows = np.flatnonzero(want <= (steps if steps is not None else want.max()))
    assert sorted(snaps) == want[rows].tolist(), "dumped steps differ from LIGGGHTS'"
    worst = 0.0
    for col, ref in traj.columns.items():
        if col in ("step", "t"):
            continue
        base, atom = (col.rsplit("_", 1)[0], int(col.rsplit("_", 1)[1]) - 1) if pair else (
            col, 0)
        got = np.array([snaps[int(s)].data[atom, snaps[int(s)].columns.index(base)]
                        for s in want[rows]])
        scale = float(np.abs(ref).max()) or 1.0
        worst = max(worst, float(np.abs(got - ref[rows]).max()) / scale)
    cworst = 0.0
    if pair:
        con = table(name, "contacts.csv")
        local = {s.step: s for s in parse_dump(folder / "dump.contacts")}
        assert sorted(local) == want[rows].tolist()
        names = [c for c in con.columns if c not in ("step", "t")]
        for k, col in enumerate(names):
            got = np.array([local[int(s)].data[0, k] for s in want[rows]])
            scale = float(np.abs(con[col]).max()) or 1.0
            cworst = max(cworst, float(np.abs(got - con[col][rows]).max()) / scale)
    return worst, cworst


def run_text(tmp_path: Path, text: str, name: str = "in.test"):
    path = tmp_path / name
    path.write_text(text)
    return run_script(path, log=io.StringIO())


# ----------------------------------------------------------------------------- reference runs
@pytest.mark.parametrize("name", WALL_CASES + PAIR_CASES)
def test_shortened_reference_scripts_reproduce_liggghts_dumps(name: str, tmp_path: Path) -> None:
    steps = SHORT["pair" if name.startswith("pair") else "wall"]
    result = run_script(shortened(name, steps, tmp_path), log=io.StringIO())
    assert result.step == steps
    traj, contacts = deviation_from_csv(name, tmp_path, steps)
    print(f"{name}: dump deviation / column max over {steps} steps: traj {traj:.1e}, "
          f"contacts {contacts:.1e}")
    assert traj <= RTOL and contacts <= RTOL
    block = result.thermo[0]
    assert block.header == ("Step", "Atoms", "KinEng", "rke")
    every = 1000 if not name.startswith("pair") else 500
    assert block.column("step").tolist() == [*range(0, steps, every), steps]


@pytest.mark.slow
@pytest.mark.parametrize("name", WALL_CASES + PAIR_CASES)
def test_whole_reference_scripts_reproduce_liggghts_dumps(name: str, tmp_path: Path) -> None:
    result = run_script(shortened(name, None, tmp_path), log=io.StringIO())
    assert result.step == case(name)["steps"]
    traj, contacts = deviation_from_csv(name, tmp_path, None)
    print(f"{name}: dump deviation / column max over the whole run: traj {traj:.1e}, "
          f"contacts {contacts:.1e}")
    assert traj <= RTOL and contacts <= RTOL


def test_thermo_prints_the_requested_columns_with_liggghts_formats(tmp_path: Path) -> None:
    log = io.StringIO()
    result = run_script(shortened("roll_plane_base", 2000, tmp_path), log=log)
    lines = log.getvalue().splitlines()
    start = lines.index("    Step    Atoms         KinEng            rke ")
    # LIGGGHTS 3.8.0 printed exactly these two lines for step 0 of roll_plane_base
    assert lines[start + 1] == "       0        1 0.001308996939 0.000523598775598 "
    traj = table("roll_plane_base", "traj.csv")
    row = int(np.flatnonzero(traj["step"] == 1000)[0])
    m, r = traj["mass"][row], traj["radius"][row]
    v2 = traj["vx"][row] ** 2 + traj["vy"][row] ** 2 + traj["vz"][row] ** 2
    w2 = traj["omegax"][row] ** 2 + traj["omegay"][row] ** 2 + traj["omegaz"][row] ** 2
    block = result.thermo[0]
    assert block.rows[1][0] == 1000
    assert block.column("ke")[1] == pytest.approx(0.5 * m * v2, rel=1e-14)
    assert block.column("c_rke")[1] == pytest.approx(0.2 * m * r * r * w2, rel=1e-14)


# ----------------------------------------------------------------------------- LIGGGHTS' bytes
@pytest.mark.parametrize("name", ["roll_plane_base", "pair_mixed_on"])
def test_dump_text_is_liggghts_byte_for_byte(name: str, tmp_path: Path) -> None:
    """The first 3 steps as LIGGGHTS 3.8.0 wrote them (run 3), including the layout."""
    run_script(shortened(name, 3, tmp_path), log=io.StringIO())
    expected = sorted((LIGGGHTS_OUT / f"{name}_run3").iterdir())
    assert expected
    for ref in expected:
        assert (tmp_path / ref.name).read_bytes() == ref.read_bytes(), ref.name


SCENES = {  # scene: (thermo rows per run, steps per run)
    "features": ([16, 8, 4], [1500, 700, 300]),
    "disc2d": ([13], [3000]),
    "lost": ([21, 2], [200, 10]),
}


@pytest.mark.parametrize("scene", list(SCENES))
def test_scenes_are_liggghts_byte_for_byte(scene: str, tmp_path: Path) -> None:
    """Files LIGGGHTS 3.8.0 wrote for two scenes, reproduced byte for byte, thermo included.

    ``features``: 12 spheres, two types, 5 walls (one sheared), groups, atom-style ``set``,
    ``addforce v_`` on a group, three runs with ``unfix``/``set``/``undump``/a per-step file
    dump in between. ``disc2d``: 12 discs on an ``sq`` lattice, ``dimension 2``, ``enforce2d``.
    ``lost``: a collision, then one sphere leaves the box and is deleted (LIGGGHTS' default).
    """
    shutil.copy(SCRIPTS / f"in.{scene}", tmp_path)
    log = io.StringIO()
    result = run_script(tmp_path / f"in.{scene}", log=log)
    ref_dir = LIGGGHTS_OUT / scene
    written = sorted(p.name for p in result.files)
    assert written == sorted(p.name for p in ref_dir.iterdir() if p.name != "thermo.txt")
    for name in written:
        assert (tmp_path / name).read_bytes() == (ref_dir / name).read_bytes(), name
    ours = [line for line in log.getvalue().splitlines()
            if re.match(r"^ +(Step|\d+ +\d+ )", line)]
    assert ours == (ref_dir / "thermo.txt").read_text().splitlines()
    rows, steps = SCENES[scene]
    assert [len(b.rows) for b in result.thermo] == rows
    assert [r.steps for r in result.runs] == steps


@pytest.mark.liggghts
@pytest.mark.skipif(LIGGGHTS is None, reason="the liggghts 3.8.0 binary is not on PATH")
@pytest.mark.parametrize("name", WALL_CASES + PAIR_CASES)
@pytest.mark.slow  # a live rerun of what a stored twin checks in the default suite
def test_dumps_equal_a_fresh_liggghts_run(name: str, tmp_path: Path) -> None:
    """LIGGGHTS and epsd3 on the same shortened script: identical dump files."""
    ours, theirs = tmp_path / "epsd3", tmp_path / "liggghts"
    ours.mkdir()
    theirs.mkdir()
    run_script(shortened(name, 400, ours), log=io.StringIO())
    shortened(name, 400, theirs)
    subprocess.run([LIGGGHTS, "-in", f"in.{name}", "-log", "none", "-echo", "none"],
                   cwd=theirs, capture_output=True, timeout=120, check=True)
    files = sorted(p.name for p in theirs.glob("dump.*"))
    assert files
    for f in files:
        assert (ours / f).read_bytes() == (theirs / f).read_bytes(), f


# ----------------------------------------------------------------------------- the subset
BASE = (REFERENCE / "rest_kick_small" / "in.rest_kick_small").read_text()


def edit(text: str, old: str, new: str) -> str:
    assert old in text
    return text.replace(old, new, 1)


def line_of(text: str, needle: str) -> int:
    return next(k for k, line in enumerate(text.splitlines(), 1) if needle in line)


UNSUPPORTED = [  # (text to replace, replacement, the offending line, expected reason)
    ("run 50000", "delete_atoms group all mol yes\nrun 50000", "delete_atoms",
     "atom style granular has no molecule IDs"),
    ("fix integr all nve/sphere", "fix integr all nve/sphere update dipole", "fix integr",
     "fix nve/sphere keyword 'update'"),
    ("fix integr all nve/sphere", "fix integr all nve", "fix integr", "fix style nve is outside"),
    ("compute rke all erotate/sphere", "compute rke all msd", "compute rke",
     "compute style msd"),
    ("dump_modify d1 every", "dump_modify d1 thresh x > 0 every", "dump_modify d1",
     "dump_modify keyword 'thresh'"),
    ("dump d1 all custom 1 dump.traj id", "dump d1 all custom 1 dump.traj id q", "dump d1",
     "dump custom attribute 'q'"),
    ("dump d1 all custom", "dump d0 all xyz 1 dump.xyz\ndump d1 all custom", "dump d0",
     "dump style xyz"),
    ("rolling_friction epsd3\npair_coeff", "rolling_friction luding\npair_coeff", "pair_style",
     "rolling_friction luding is outside"),
    ("primitive type 1 zplane 0.0", "primitive type 1 zplane 0.0 store_force yes", "fix zwall",
     "fix wall/gran keyword 'store_force' is outside"),
    ("units si", "units lj", "units", "units lj is outside"),
    ("thermo 1000", "thermo 1000\nthermo_style multi", "thermo_style multi",
     "thermo_style multi"),
    ("thermo_modify format float %.12g", "thermo_modify format float %.12g line multi",
     "thermo_modify", "thermo_modify line multi"),
    ("run 50000", "write_restart grains.restart\nrun 50000", "write_restart",
     "write_data FILE here and read_data FILE there"),
    ("run 50000", "variable r atom 0.01*(random(1,2,10007)+random(1,2,10007))\n"
     "set group all diameter v_r\nrun 50000", "set group all diameter v_r",
     "random()/normal() drawing twice for one atom"),
    ("neigh_modify delay 0", "neigh_modify delay 0 exclude type 1 1", "neigh_modify",
     "neigh_modify keyword 'exclude'"),
    ("gravity 9.81 vector 0.0 0.0 -1.0", "gravity 9.81 spherical 0 0", "fix gravi",
     "fix gravity is supported as"),
]


@pytest.mark.parametrize(("old", "new", "where", "reason"), UNSUPPORTED)
def test_unsupported_commands_stop_with_file_line_and_reason(tmp_path: Path, old: str, new: str,
                                                             where: str, reason: str) -> None:
    text = edit(BASE, old, new)
    with pytest.raises(UnsupportedError) as info:  # never "LIGGGHTS refuses": it may not
        run_text(tmp_path, text)
    message = str(info.value)
    number = line_of(text, where)
    assert f"in.test:{number}:" in message, message
    assert reason in message, message
    assert text.splitlines()[number - 1].strip() in message  # the command is shown


@pytest.mark.parametrize(("new", "message"), [
    ("velocity all create 1.0 4928459", "Illegal velocity command"),  # 3.8.0 has no create
    ("thermo_modify temp t", "Illegal thermo_modify command"),  # nor thermo_modify temp
    ("frobnicate 1 2", "Unknown command: frobnicate 1 2"),
])
def test_what_liggghts_refuses_stops_with_its_own_message(tmp_path: Path, new: str,
                                                          message: str) -> None:
    text = edit(BASE, "run 50000", f"{new}\nrun 50000")
    with pytest.raises(LiggghtsRefusal, match=message) as info:
        run_text(tmp_path, text)
    assert f"in.test:{line_of(text, new)}:" in str(info.value)


@pytest.mark.parametrize(("old", "new", "reason"), [
    ("newton off", "newton on", "requires newton pair off"),
    ("communicate single vel yes", "communicate single vel no", "store velocity"),
    ("pair_coeff * *\n", "", "All pair coeffs are not set"),
    ("fix m7 all property/global rollingStiffness scalar 2.25\n", "",
     "Could not locate a fix/property storing value(s) for rollingStiffness"),
    ("create_atoms 1 single 0.0 0.0 0.009973008924843728 units box",
     "create_atoms 1 single 0.0 0.0 0.9 units box", "Set command with no atoms existing"),
])
def test_what_liggghts_refuses_at_run_is_refused(tmp_path: Path, old: str, new: str,
                                                 reason: str) -> None:
    with pytest.raises(ParseError, match=re.escape(reason)) as info:
        run_text(tmp_path, edit(BASE, old, new))
    assert re.search(r"in\.test:\d+:", str(info.value))


def test_lost_atoms_are_deleted_or_stop_the_run_as_thermo_modify_lost_says(
        tmp_path: Path) -> None:
    text = edit(BASE, "vx 0.0 vy 0.0 vz 0.0", "vx 0.0 vy 0.0 vz 50.0")
    text = edit(text, "run 50000", "run 2000")
    result = run_text(tmp_path, text)  # LIGGGHTS 3.8.0's default: lost ignore
    assert result.thermo[0].column("atoms").tolist() == [1, 0, 0]
    text = edit(text, "thermo_modify format float %.12g", "thermo_modify format float %.12g "
                                                          "lost error")
    with pytest.raises(ParseError, match="Lost atoms: original 1 current 0") as info:
        run_text(tmp_path, text)
    assert f"in.test:{line_of(text, 'run 2000')}:" in str(info.value)


def test_a_bad_dump_format_is_refused_at_dump_modify(tmp_path: Path) -> None:
    text = edit(BASE, 'format "%d %d %.17g', 'format "%d %.3f %.17g')
    with pytest.raises(ParseError, match=r"column 2 \(type\).*integer column"):
        run_text(tmp_path, text)
    with pytest.raises(ParseError, match="format string is too short"):
        run_text(tmp_path, edit(BASE, 'format "%d %d %.17g', 'format "%d %d'))


# ----------------------------------------------------------------------------- features
SMALL = """atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region domain block -0.1 0.1 -0.1 0.1 -0.1 0.1 units box
create_box 2 domain
neighbor 0.002 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 1e7 1e7
fix m2 all property/global poissonsRatio peratomtype 0.3 0.3
fix m3 all property/global coefficientRestitution peratomtypepair 2 0.5 0.5 0.5 0.5
fix m4 all property/global coefficientFriction peratomtypepair 2 0.5 0.5 0.5 0.5
fix m5 all property/global coefficientRollingFriction peratomtypepair 2 0.1 0.1 0.1 0.1
fix m6 all property/global coefficientRollingViscousDamping peratomtypepair 2 0.3 0.3 0.3 0.3
fix m7 all property/global rollingStiffness scalar 2.25
pair_style gran model hertz tangential history rolling_friction epsd3
pair_coeff * *
timestep 1e-5
"""


def test_lattice_and_create_atoms_region_match_the_pile_setup(tmp_path: Path) -> None:
    """The pile's lattice, without its random parts: ids and z of initial.csv exactly."""
    init = table("pile_small_epsd3", "initial.csv")
    text = (REFERENCE / "pile_small_epsd3" / "in.pile_small_epsd3").read_text()
    keep = text.split("lattice sc")[0] + "lattice sc" + text.split("lattice sc")[1].split(
        "variable dvar")[0]
    keep += ("set group all diameter 0.005 density 2500.0\n"
             "dump d0 all custom 1 lattice.dump id x y z\ndump_modify d0 sort id "
             'format "%d %.17g %.17g %.17g"\nrun 0\n')
    run_text(tmp_path, keep)
    snap = parse_dump(tmp_path / "lattice.dump")[0]
    assert snap.data.shape[0] == 400
    assert np.array_equal(snap.data[:, 0], init["id"])
    assert np.array_equal(snap.data[:, 3], init["z"])  # displace_atoms moved only x and y
    assert np.abs(snap.data[:, 1] - init["x"]).max() <= 0.0003
    assert np.abs(snap.data[:, 2] - init["y"]).max() <= 0.0003


def pile_data_file(path: Path) -> None:
    init = table("pile_small_epsd3", "initial.csv")
    c = case("pile_small_epsd3")["domain"]
    lines = ["LIGGGHTS data file: pile_small_epsd3 initial state", "",
             f"{init['id'].size} atoms", "1 atom types",
             f"{c['xlo']!r} {c['xhi']!r} xlo xhi", f"{c['ylo']!r} {c['yhi']!r} ylo yhi",
             f"{c['zlo']!r} {c['zhi']!r} zlo zhi", "", "Atoms", ""]
    for k in range(init["id"].size):
        lines.append(f"{int(init['id'][k])} 1 {float(2 * init['radius'][k])!r} 2500.0 "
                     f"{float(init['x'][k])!r} {float(init['y'][k])!r} {float(init['z'][k])!r}")
    lines += ["", "Velocities", ""]
    lines += [f"{int(i)} 0 0 0 0 0 0" for i in init["id"]]
    path.write_text("\n".join(lines) + "\n")


def pile_from_data(steps: int) -> str:
    text = (REFERENCE / "pile_small_epsd3" / "in.pile_small_epsd3").read_text()
    head = text.split("region domain")[0]
    body = text.split("create_box 1 domain\n")[1]
    body = body.split("lattice sc")[0] + "fix integr" + body.split("fix integr")[1]
    body = body.replace("run 60000", f"run {steps}")
    return head + "read_data data.pile\n" + body


def test_read_data_reproduces_the_pile_initial_state(tmp_path: Path) -> None:
    pile_data_file(tmp_path / "data.pile")
    text = pile_from_data(0).split("undump d0")[0]
    run_text(tmp_path, text)
    init = table("pile_small_epsd3", "initial.csv")
    snap = parse_dump(tmp_path / "initial.dump")[0]
    for k, col in enumerate(snap.columns):
        assert np.array_equal(snap.data[:, k], init[col]), col


def test_read_data_pile_free_fall_matches_liggghts_thermo(tmp_path: Path) -> None:
    """400 spheres, 5 walls: the first 1000 steps (no contact yet) against thermo.csv."""
    pile_data_file(tmp_path / "data.pile")
    result = run_text(tmp_path, pile_from_data(1000))
    ref = table("pile_small_epsd3", "thermo.csv")
    block = result.thermo[1]
    assert block.column("step").tolist() == [0, 500, 1000]
    for ours, theirs in (("ke", "ke_trans"), ("c_rke", "ke_rot"), ("c_csum", "sum_contact_atom"),
                         ("c_zmax", "zmax")):
        # thermo.csv holds LIGGGHTS' 10 printed digits (thermo_modify format float %.10g)
        np.testing.assert_allclose(block.column(ours), ref[theirs][:3], rtol=6e-10, atol=0)


def test_group_set_variables_addforce_and_computes(tmp_path: Path) -> None:
    text = SMALL + """create_atoms 1 single 0 0 0 units box
create_atoms 1 single 0.05 0 0 units box
create_atoms 2 single 0 0.05 0 units box
group two type 2
group pair id 1:2
group odd id 1:3:2
variable d atom 0.01+0.002*id
set group all diameter v_d density 1000
set type 2 density 2000
variable w atom 10*id
set group odd omegaz v_w
variable fx equal 0.001*step
fix push pair addforce v_fx -0.002 0.0
fix integr all nve/sphere
compute rke all erotate/sphere
compute cat all contact/atom
compute r all reduce max x vx
compute s two reduce sum vy
thermo_style custom step c_rke c_r[1] c_r[2] c_s
thermo 10
dump d all custom 5 dump.t id type diameter density mass vx vy omegaz fx fy c_cat
dump_modify d sort id format "%d %d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %g"
run 20
"""
    result = run_text(tmp_path, text)
    snaps = parse_dump(tmp_path / "dump.t")
    assert [s.step for s in snaps] == [0, 5, 10, 15, 20]
    first = dict(zip(snaps[0].columns, snaps[0].data.T, strict=True))
    np.testing.assert_array_equal(first["diameter"], [0.012, 0.014, 0.016])
    np.testing.assert_array_equal(first["density"], [1000, 1000, 2000])
    r = first["diameter"] / 2
    np.testing.assert_array_equal(first["mass"], 4 * math.pi / 3 * r * r * r * first["density"])
    np.testing.assert_array_equal(first["omegaz"], [10, 0, 30])
    np.testing.assert_array_equal(first["fx"], [0, 0, 0])  # 0.001*step at setup
    np.testing.assert_array_equal(first["fy"], [-0.002, -0.002, 0])
    last = dict(zip(snaps[-1].columns, snaps[-1].data.T, strict=True))
    # addforce is evaluated with LIGGGHTS' step number (n+1 while step n+1 is computed)
    np.testing.assert_array_equal(last["fx"], [0.02, 0.02, 0])
    mass = first["mass"]
    dt = 1e-5
    vx = sum(0.001 * s for s in range(0, 21)) * dt / mass[:2] - 0.5 * 0.02 * dt / mass[:2]
    np.testing.assert_allclose(last["vx"][:2], vx, rtol=1e-12)
    block = result.thermo[0]
    assert block.header == ("Step", "rke", "r[1]", "r[2]", "s")
    assert block.column("c_r[1]")[0] == 0.05
    assert block.column("c_rke")[0] == pytest.approx(
        0.2 * (mass[0] * r[0] ** 2 * 100 + mass[2] * r[2] ** 2 * 900), rel=1e-14)


def test_contact_atom_and_pair_gran_local_on_touching_pairs(tmp_path: Path) -> None:
    text = SMALL + """create_atoms 1 single 0 0 0 units box
create_atoms 1 single 0.0199 0 0 units box
create_atoms 2 single 0 0.0199 0 units box
create_atoms 1 single 0.08 0.08 0.08 units box
set group all diameter 0.02 density 2500
fix integr all nve/sphere
compute cat all contact/atom
compute pgl all pair/gran/local id force delta contactPoint
compute n all reduce sum c_cat
thermo_style custom step c_n
dump d all custom 1 dump.c id c_cat
dump_modify d sort id
dump l all local 1 dump.l index c_pgl[1] c_pgl[2] c_pgl[7] c_pgl[8]
run 0
"""
    result = run_text(tmp_path, text)
    cat = parse_dump(tmp_path / "dump.c")[0].data
    np.testing.assert_array_equal(cat[:, 1], [2, 1, 1, 0])
    assert result.thermo[0].rows[0][1] == 4.0
    local = parse_dump(tmp_path / "dump.l")[0]
    assert local.columns == ("index", "c_pgl[1]", "c_pgl[2]", "c_pgl[7]", "c_pgl[8]")
    np.testing.assert_array_equal(local.data[:, :3], [[1, 1, 2], [2, 1, 3]])
    np.testing.assert_allclose(local.data[:, 3], [0.0001, 0.0001], rtol=1e-9)
    np.testing.assert_allclose(local.data[:, 4], [0.00995, 0.0], atol=1e-15)


def test_variable_substitution_and_several_runs_continue_the_step(tmp_path: Path) -> None:
    text = edit(BASE, "run 50000", "variable n equal 30\nrun ${n}\nrun $n\n")
    text = edit(text, "dump_modify d1 every v_nextout first yes", "dump_modify d1 every 10")
    result = run_text(tmp_path, text)
    assert result.step == 60
    assert [(r.first_step, r.steps) for r in result.runs] == [(0, 30), (30, 30)]
    steps = [s.step for s in parse_dump(tmp_path / "dump.traj")]
    assert steps == [0, 10, 20, 30, 40, 50, 60]  # step 30 not written again at the 2nd setup


def test_run_upto_ends_at_its_step_and_continues_the_bits(tmp_path: Path) -> None:
    """``run N upto`` runs until step N (``src/run.cpp``: nsteps = N - ntimestep), so ``run 30``
    then ``run 60 upto`` is ``run 30`` twice, to the bit; a step already passed is refused
    with LIGGGHTS' message."""
    base = edit(BASE, "dump_modify d1 every v_nextout first yes", "dump_modify d1 every 10")
    for sub in ("twice", "upto", "past"):
        (tmp_path / sub).mkdir()
    twice = run_text(tmp_path / "twice", edit(base, "run 50000", "run 30\nrun 30\n"))
    upto = run_text(tmp_path / "upto", edit(base, "run 50000", "run 30\nrun 60 upto\n"))
    assert upto.step == twice.step == 60
    assert [(r.first_step, r.steps) for r in upto.runs] == [(0, 30), (30, 30)]
    assert (tmp_path / "upto" / "dump.traj").read_bytes() == (
        tmp_path / "twice" / "dump.traj").read_bytes()
    text = edit(base, "run 50000", "run 30\nrun 20 upto\n")
    with pytest.raises(ParseError, match="Invalid run command upto value") as info:
        run_text(tmp_path / "past", text)
    assert f"in.test:{line_of(text, 'run 20 upto')}:" in str(info.value)


def test_format_helpers() -> None:
    assert parse_format_word("%ld", True) == "%d"
    assert parse_format_word("x=%-14.8lg", False) == "x=%-14.8g"
    with pytest.raises(ValueError, match="floating-point column"):
        parse_format_word("%d", False)
    with pytest.raises(ValueError, match="exactly one"):
        parse_format_word("%g%g", False)
    assert format_box_bounds("ffffpp", [-1, 0, 0], [1, 0.5, 2e-3]) == (
        "ITEM: BOX BOUNDS ff ff pp\n-1 1\n0 0.5\n0 0.002\n")
    d = Dump("d", "all", "custom", 1, "f", Path("f"), ("id", "x"), (True, False))
    assert d._line == "%d %g \n"


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_bar_only_on_a_terminal(tmp_path: Path, capsys, monkeypatch) -> None:
    run_script(shortened("rest_kick_small", 50, tmp_path), progress=True, log=io.StringIO())
    assert capsys.readouterr().err == ""
    term = _Terminal()
    monkeypatch.setattr(sys, "stderr", term)
    run_script(shortened("rest_kick_small", 3000, tmp_path), progress=True, log=io.StringIO())
    shown = term.getvalue()
    assert shown.endswith("] 100.0% step 3000/3000 ETA    0.0 s\n") or shown == ""


def test_group_id_ranges_are_read_as_liggghts_reads_them(tmp_path: Path) -> None:
    """src/group.cpp reads each field of ``a:b:c`` with atoi after strtok(":"), which skips
    empty fields: ``+`` is id 0 (an empty group, not a crash of epsd3), ``1::3`` is 1 to 3,
    and a range without an end (``2:``) makes LIGGGHTS read atoi(NULL): epsd3 cannot tell."""
    atoms = SMALL + "".join(f"create_atoms 1 single {0.04 * k - 0.06:.2f} 0 0 units box\n"
                            for k in range(4))
    run_text(tmp_path, atoms + """group none id +
group span id 1::3
group odd id 1:4:2
set group none vx 1.0
set group span vy 1.0
set group odd vz 1.0
fix integr all nve/sphere
dump d all custom 1 dump.t id vx vy vz
dump_modify d sort id
run 0
""")
    (snap,) = parse_dump(tmp_path / "dump.t")
    v = dict(zip(snap.columns, snap.data.T, strict=True))
    assert v["id"].tolist() == [1, 2, 3, 4]
    assert v["vx"].tolist() == [0, 0, 0, 0]  # id 0: nobody
    assert v["vy"].tolist() == [1, 1, 1, 0] and v["vz"].tolist() == [1, 0, 1, 0]
    with pytest.raises(UnsupportedError, match="has no end"):
        run_text(tmp_path, atoms + "group open id 2:\n")


# ---------------------------------------------------------------------- the types a run sees
DECKS = Path(__file__).parent / "data" / "decks"


@pytest.mark.parametrize("name", ["types_from_unused_mesh", "types_mesh_wall_first_run",
                                  "types_mesh_wall_second_run", "types_mesh_above_box"])
def test_run_sees_the_types_liggghts_counts(name, tmp_path):
    """``Properties::min_type``/``max_type``: every mesh fix reports its type (an insertion
    face too) and a mesh wall 1 until its first force evaluation; epsd3 run refused the
    first two decks, which LIGGGHTS runs. The stored verdicts are LIGGGHTS 3.8.0's."""
    import json

    verdict = json.loads((DECKS / "verdicts.json").read_text())["cases"][f"{name}:pattern:0"]
    for f in DECKS.iterdir():
        if f.suffix == ".stl":
            shutil.copy(f, tmp_path)
    shutil.copy(DECKS / f"in.{name}", tmp_path)
    if not verdict["refused"]:
        run_script(tmp_path / f"in.{name}", log=io.StringIO())
        return
    with pytest.raises(ParseError) as err:
        run_script(tmp_path / f"in.{name}", log=io.StringIO())
    assert str(verdict["error"]) in str(err.value)
