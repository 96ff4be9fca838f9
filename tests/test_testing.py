"""``epsd3.testing``: the shipped reference cases and the assert helpers.

* Every shipped case is rebuilt (``ReferenceCase.build``), run and matched with LIGGGHTS'
  outputs by ``assert_trajectory_close`` at the case's own tolerance, and to the bit where the
  case says so: the first :data:`PREFIX` steps in the default suite, the whole runs with
  ``-m slow`` (the 400-sphere pile, chaotic, is the exception: its first steps here, its
  statistics after the whole run in ``tests/test_pile.py``).
* The helpers fail on altered data (a changed value, a missing step, NaN, one bit) with the
  message that names the column and the step.
* The cases are package data: every file of a case folder is matched by the package-data
  globs of ``pyproject.toml``, and (slow) the built wheel holds them all.
"""

from __future__ import annotations

import fnmatch
import gzip
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import numpy as np
import pytest

import epsd3.testing
from epsd3.errors import InputError
from epsd3.liggghts.dump_read import read_dump
from epsd3.testing import (
    Table,
    assert_bits_equal,
    assert_columns_close,
    assert_dumps_close,
    assert_trajectory_close,
    cases,
    reference,
)
from epsd3.testing.reference_case import CASES
from epsd3.testing.scene_spec import liggghts_script

ROOT = Path(__file__).parents[1]
#: Steps run in the default suite: the whole of the 600-step golden scenes; of the others a
#: prefix that holds the first contact transients (the rolling sphere's spin-up from its slip,
#: the bouncing sphere's first take-off at step ~380, the pairs' twist and roll).
PREFIX = 600
DETERMINISTIC = [n for n in cases() if not reference(n).chaotic]


def _check(name: str, steps: int | None) -> None:
    case = reference(name)
    traj = case.run(steps)
    desired = case.outputs["traj"].until(traj.step[-1])
    dev = assert_trajectory_close(traj, desired, tolerance=case.tolerance)
    worst = max(c.max_scaled for c in dev.columns)
    print(f"{name}: {worst:.1e} of a column's range over {traj.step[-1]} steps "
          f"(tolerance {case.tolerance:g})")
    if case.bit_identical:
        assert worst == 0.0, dev.report()  # the same IEEE operations in the same order


# ------------------------------------------------------------------------------ the cases
def test_cases_lists_every_shipped_kind() -> None:
    names = cases()
    kinds = {k: [n for n in names if reference(n).kind == k]
             for k in ("liggghts", "golden", "rolling_model")}
    assert len(kinds["liggghts"]) == 9 and "roll_plane_base" in kinds["liggghts"]
    assert len(kinds["golden"]) == 7 and "disc_plane_2d" in kinds["golden"]
    assert len(kinds["rolling_model"]) == 15 and "cdt_pair_torsion" in kinds["rolling_model"]
    assert sum(map(len, kinds.values())) == len(names)
    assert set(epsd3.testing.__all__) >= {"reference", "cases", "assert_trajectory_close"}


def test_unknown_case_names_the_known_ones() -> None:
    with pytest.raises(InputError, match=r"no reference case 'roll_plane'.*roll_plane_base, "):
        reference("roll_plane")


def test_a_case_holds_its_deck_case_json_and_outputs() -> None:
    case = reference("roll_plane_base")
    assert case.deck_path.name == "in.roll_plane_base" and case.deck.startswith("#")
    assert case.case["dt"] == 1e-5 and case.steps == 90000
    traj = case.outputs["traj"]
    assert traj["step"].dtype == np.float64 and traj.steps[:3].tolist() == [0, 1, 2]
    assert traj.steps[-1] == 90000 and traj.state()["vx"].shape == (traj.steps.size, 1)
    pair = reference("pair_mixed_on").outputs
    assert pair["traj"].state()["x"].shape[1] == 2 and "r_torquex_old" in pair["contacts"].columns
    assert set(reference("pile_small_epsd3").outputs) == {"initial", "final", "thermo"}
    model = reference("epsd2_pair")
    assert set(model.dumps) == {"traj", "contacts"}
    assert model.outputs["contacts"]["c_pgl[25]"].shape == model.outputs["traj"]["step"].shape


def test_golden_decks_are_the_scenes_rendered() -> None:
    """One source of truth: the stored deck of a golden case is its scene rendered again."""
    for name in cases():
        case = reference(name)
        if case.kind == "golden":
            assert case.deck == liggghts_script(case.case["scene"]), name


@pytest.mark.parametrize("name", DETERMINISTIC)
def test_case_prefix_matches_liggghts(name: str) -> None:
    _check(name, min(PREFIX, reference(name).steps))


@pytest.mark.slow
@pytest.mark.parametrize("name", [n for n in DETERMINISTIC if reference(n).steps > PREFIX])
def test_case_whole_run_matches_liggghts(name: str) -> None:
    _check(name, None)


def test_pile_first_steps_match_liggghts_thermo() -> None:
    """The pile's first 2500 steps (falling, its first contacts at ~2000): kinetic energies
    and the highest centre against LIGGGHTS' thermo output."""
    case = reference("pile_small_epsd3")
    assert case.chaotic and case.tolerance == 0.03
    sim, _ = case.build()
    traj = sim.run(2500, record_every=500)
    m, r = sim.particles.mass, sim.particles.radius
    ours = {"ke_trans": 0.5 * (m * (traj.v ** 2).sum(axis=1)).sum(axis=1),
            "ke_rot": 0.5 * (0.4 * m * r * r * (traj.omega ** 2).sum(axis=1)).sum(axis=1),
            "zmax": traj.x[:, 2, :].max(axis=1)}
    thermo = case.outputs["thermo"].until(2500)
    assert thermo.steps.tolist() == traj.step.tolist()
    for name, value in ours.items():
        ref = thermo[name]
        # thermo_modify format float %.10g: each printed value is within half a unit of its
        # 10th digit, 5e-10 of itself; over the column's range, doubled for the sums' order
        tol = 2 * 5e-10 * np.abs(ref).max() / (ref.max() - ref.min())
        assert_columns_close({name: value}, {name: ref}, tolerance=tol, steps=thermo.steps)


# ------------------------------------------------------------------------------ the helpers
@pytest.fixture(scope="module")
def short_run():
    case = reference("roll_plane_base")
    return case.run(300), case.outputs["traj"].until(300)


def _altered(table: Table, column: str, row: int, value: float) -> Table:
    cols = {k: v.copy() for k, v in table.columns.items()}
    cols[column][row] = value
    return Table(cols)


def test_trajectory_close_passes_and_reports_identical_bits(short_run) -> None:
    traj, ref = short_run
    dev = assert_trajectory_close(traj, ref, tolerance=1e-12)
    assert dev.passed and dev.report().startswith("PASS: 15 columns identical")
    assert assert_trajectory_close(traj, traj, tolerance=0.0).passed  # two trajectories


def test_a_changed_value_fails_naming_its_column_and_step(short_run) -> None:
    traj, ref = short_run
    row = int(np.flatnonzero(ref.steps == 150)[0])
    bad = _altered(ref, "omegay", row, ref["omegay"][row] * (1 + 1e-6))
    with pytest.raises(AssertionError, match=r"FAIL: column omegay first exceeds the tolerance "
                       r"1e-09 at step 150.*\(1 of 15 columns fail\)") as info:
        assert_trajectory_close(traj, bad, tolerance=1e-9)
    assert "omegay" in str(info.value).splitlines()[0]
    assert_trajectory_close(traj, bad, tolerance=3e-5)  # 1e-6 of 50 rad/s over its 1.8 range


def test_a_missing_step_fails_naming_it(short_run) -> None:
    traj, ref = short_run
    shifted = _altered(ref, "step", 5, 301.0)
    with pytest.raises(AssertionError, match=r"no record of 1 of the \d+ steps of desired, "
                       r"the first 301"):
        assert_trajectory_close(traj, shifted, tolerance=1e-9)


def test_nan_fails(short_run) -> None:
    traj, ref = short_run
    with pytest.raises(AssertionError, match=r"column fz first exceeds the tolerance .* at "
                       r"step 7; worst inf"):
        assert_trajectory_close(traj, _altered(ref, "fz", 7, np.nan), tolerance=1e-9)


def test_columns_close_on_arrays_and_dicts() -> None:
    a = np.linspace(0.0, 1.0, 11)
    assert assert_columns_close(a, a + 1e-12, tolerance=1e-11).passed
    with pytest.raises(AssertionError, match=r"column value first exceeds .* at step 40"):
        assert_columns_close(a + np.where(np.arange(11) == 4, 1e-3, 0.0), a, tolerance=1e-6,
                             steps=np.arange(11) * 10)
    with pytest.raises(AssertionError, match=r"actual has no column 'b'"):
        assert_columns_close({"a": a}, {"a": a, "b": a}, tolerance=1e-9)
    with pytest.raises(AssertionError, match=r"column 'a': actual has shape \(10, 1\)"):
        assert_columns_close({"a": a[:10]}, {"a": a}, tolerance=1e-9)


def test_bits_equal_names_the_first_difference() -> None:
    a = np.arange(6, dtype=np.float64).reshape(2, 3)
    assert_bits_equal(a, a.copy())
    b = a.copy()
    b[1, 2] = np.nextafter(b[1, 2], np.inf)
    with pytest.raises(AssertionError, match=r"1 of 6 elements differ; the first at index "
                       r"\(1, 2\): actual 5.0 \(0x1.4000000000000p\+2\), desired "
                       r"5.000000000000001 \(0x1.4000000000001p\+2\)"):
        assert_bits_equal(a, b)
    with pytest.raises(AssertionError, match=r"column 'z': 1 of 2 elements differ; the first "
                       r"at index 1: actual 0.0"):
        assert_bits_equal({"z": np.array([1.0, 0.0])}, {"z": np.array([1.0, -0.0])})
    assert_bits_equal(np.array([np.nan]), np.array([np.nan]))
    with pytest.raises(AssertionError, match=r"actual is float32 of shape \(2, 3\)"):
        assert_bits_equal(a.astype(np.float32), a)


def _dump_text(path: Path) -> str:
    return gzip.decompress(path.read_bytes()).decode()


def test_dumps_close_on_stored_dumps(tmp_path: Path) -> None:
    """A LIGGGHTS dump against itself passes; one changed number, or a dropped frame, fails
    with the column and step (or the steps) named."""
    stored = reference("cdt_pair").dumps["contacts"]
    assert assert_dumps_close(stored, read_dump(stored), tolerance=0.0).passed
    lines = _dump_text(stored).splitlines(keepends=True)
    at = next(k for k, line in enumerate(lines)  # the frame of step 25
              if line == "ITEM: TIMESTEP\n" and lines[k + 1] == "25\n") + 1
    row = lines[at + 8].split()
    row[15] = repr(float(row[15]) * 1.001)  # c_pgl[16], fx
    changed = tmp_path / "dump.changed"
    changed.write_text("".join([*lines[:at + 8], " ".join(row) + " \n", *lines[at + 9:]]))
    with pytest.raises(AssertionError, match=r"FAIL: column c_pgl\[16\] first exceeds the "
                       r"tolerance 1e-12 at step 25"):
        assert_dumps_close(changed, stored, tolerance=1e-12)
    short = tmp_path / "dump.short"
    short.write_text("".join(lines[:at - 1]))
    with pytest.raises(AssertionError, match=r"the dumps hold different steps .* only in the "
                       r"reference: \[25, "):
        assert_dumps_close(short, stored, tolerance=1e-12)


def test_run_deck_writes_into_the_folder_given(tmp_path: Path) -> None:
    case = reference("epsd_kick")
    result = case.run_deck(tmp_path, steps=40)
    assert result.step == 40 and {p.name for p in result.files} == {"dump.traj"}
    assert all(p.parent == tmp_path for p in result.files)
    frames = read_dump(case.dumps["traj"])
    got = read_dump(tmp_path / "dump.traj")
    assert_dumps_close(got, [f for f in frames if f.step <= 40], tolerance=0.0)
    with pytest.raises(InputError, match="is not an existing folder"):
        case.run_deck(tmp_path / "absent")
    with pytest.raises(InputError, match="has 2 run commands"):
        reference("pile_small_epsd3").run_deck(tmp_path, steps=10)


# ------------------------------------------------------------------------------ the wheel
def _package_data_globs() -> list[str]:
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    return config["tool"]["setuptools"]["package-data"]["epsd3.testing"]


def test_every_case_file_is_package_data() -> None:
    """The package-data globs match every file of the cases (a new kind of file would be
    left out of the wheel), and the cases stay small."""
    package = CASES.parent
    files = [p for p in CASES.rglob("*") if p.is_file() and "__pycache__" not in p.parts]
    left_out = [p for p in files if not any(fnmatch.fnmatch(
        p.relative_to(package).as_posix(), g) for g in _package_data_globs())]
    assert not left_out, f"not in [tool.setuptools.package-data]: {left_out}"
    assert sum(p.stat().st_size for p in files) < 3_000_000  # bytes: "a few MB at most"


@pytest.mark.slow
def test_the_built_wheel_holds_every_case(tmp_path: Path) -> None:
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", str(ROOT), "-w",
                    str(tmp_path)], check=True, timeout=600)
    (wheel,) = tmp_path.glob("epsd3-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    package = CASES.parent
    want = {"epsd3/testing/" + p.relative_to(package).as_posix()
            for p in CASES.rglob("*") if p.is_file() and "__pycache__" not in p.parts}
    assert want <= names, sorted(want - names)[:5]
    print(f"wheel {wheel.name}: {wheel.stat().st_size / 1e6:.2f} MB")
