"""``epsd3 compare SCRIPT``: epsd3's dumps of a deck against LIGGGHTS' of the same deck.

Every LIGGGHTS reference deck of :mod:`epsd3.testing.reference_case` passes against LIGGGHTS' dumps
stored by ``tests/make_compare_reference.py`` (shortened decks in the default suite, the whole
decks with ``-m slow``) and against a live LIGGGHTS run; a deck with a changed rmu fails with the
column and step named; bad input exits with status 2 and a message, never a traceback.
"""

from __future__ import annotations

import gzip
import re
import shutil
from pathlib import Path

import pytest

from epsd3.cli import main
from make_compare_reference import OUT, REFERENCE, cases

LIGGGHTS = shutil.which("liggghts")
CASES = cases()
#: The decks of one or two spheres, compared column by column; the pile by its statistics.
CHAOTIC = {"pile_small_epsd3"}
live = pytest.mark.skipif(LIGGGHTS is None, reason="liggghts is not on PATH")


def _compare(capsys: pytest.CaptureFixture[str], *args: str | Path) -> tuple[int, str, str]:
    status = main(["compare", *map(str, args), "--no-progress"])
    out = capsys.readouterr()
    return status, out.out, out.err


def _copy_deck(case: str, target: Path, edit: tuple[str, str] | None = None) -> Path:
    """The shortened deck of ``case`` in a folder of its own, optionally with one edit."""
    target.mkdir(parents=True, exist_ok=True)
    text = (OUT / case / f"in.{case}").read_text()
    if edit is not None:
        assert edit[0] in text
        text = text.replace(*edit)
    (target / f"in.{case}").write_text(text)
    return target / f"in.{case}"


def _check_pass(status: int, out: str, err: str, case: str) -> None:
    assert (status, err) == (0, ""), out
    assert out.splitlines()[1].startswith("PASS: ")
    if case in CHAOTIC:
        assert "400 atoms, more than 10: a chaotic scene" in out
        assert "statistics bed_height, solid_fraction, coordination, kinetic_energy" in out
        assert "coordination from c_cat" in out  # final.dump holds compute contact/atom
    else:
        # epsd3 runs these decks with LIGGGHTS' bits: far inside the 1e-9 tolerance
        assert out.count("columns identical at every step") == (
            2 if case.startswith("pair") else 1)


@pytest.mark.parametrize("case", CASES)
def test_each_shortened_deck_matches_the_stored_liggghts_dumps(
        capsys: pytest.CaptureFixture[str], case: str) -> None:
    folder = OUT / case
    before = sorted(p.name for p in folder.iterdir())
    _check_pass(*_compare(capsys, folder / f"in.{case}", "--reference", folder / "short"), case)
    assert sorted(p.name for p in folder.iterdir()) == before  # nothing written beside it


@pytest.mark.slow  # the whole decks: 50,000 to 90,000 steps, the pile 60,000 of 400 spheres
@pytest.mark.parametrize("case", CASES)
def test_each_whole_deck_matches_the_stored_liggghts_dumps(
        capsys: pytest.CaptureFixture[str], case: str) -> None:
    _check_pass(*_compare(capsys, REFERENCE / case / f"in.{case}", "--reference",
                          OUT / case / "full"), case)


@pytest.mark.liggghts
@live
@pytest.mark.parametrize("case", [
    pytest.param(c, marks=[] if c == "roll_plane_base" else pytest.mark.slow)
    for c in CASES])
def test_each_shortened_deck_matches_a_live_liggghts_run(
        capsys: pytest.CaptureFixture[str], tmp_path: Path, case: str) -> None:
    status, out, err = _compare(capsys, OUT / case / f"in.{case}", "--keep", tmp_path / "kept")
    _check_pass(status, out, err, case)
    assert "reference: LIGGGHTS run live (serial)" in out
    kept = tmp_path / "kept"
    for name in ("epsd3", "liggghts"):  # both runs' dumps kept where the user asked
        assert any(p.read_bytes().startswith(b"ITEM: TIMESTEP")
                   for p in (kept / name).iterdir() if p.is_file())


@pytest.mark.liggghts
@pytest.mark.slow
@live
def test_a_live_mpi_run_matches() -> None:
    """LIGGGHTS on two MPI processes writes the same sorted dumps (``sort id``)."""
    if shutil.which("mpirun") is None:
        pytest.skip("mpirun is not on PATH")
    case = "pair_mixed_on"
    status = main(["compare", str(OUT / case / f"in.{case}"), "-np", "2", "--no-progress"])
    assert status == 0


def _rows(out: str) -> dict[str, list[str]]:
    """The rows of the report's column tables, by column name (the last table wins)."""
    return {m.group(1): line.split() for line in out.splitlines()
            if (m := re.match(r"(\S+)\s+(?:[0-9.e+-]+|inf)\s+[0-9.e+-]+\s", line))}


def test_a_changed_rmu_fails_with_the_column_and_step_named(
        capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    case = "roll_plane_base"
    deck = _copy_deck(case, tmp_path, ("coefficientRollingFriction peratomtypepair 1 0.1\n",
                                       "coefficientRollingFriction peratomtypepair 1 0.12\n"))
    status, out, err = _compare(capsys, deck, "--reference", OUT / case / "short")
    assert (status, err) == (1, "")
    # the setup torque is the rolling torque, rmu R |Fn| at full mobilisation: 20 % larger
    # from step 0; the position parts from step 1 on, the height never (the sphere rolls)
    assert out.splitlines()[1].startswith(
        "FAIL: dump.traj: column tqy first exceeds the tolerance 1e-09 at step 0; worst ")
    rows = _rows(out)
    assert rows["tqy"][-1] == "0" and rows["x"][-1] != "-" and rows["z"][-1] == "-"
    assert rows["id"][1] == "0"


def test_a_changed_rmu_of_a_pair_fails(capsys: pytest.CaptureFixture[str], tmp_path: Path
                                       ) -> None:
    case = "pair_torsion_on"
    line = "coefficientRollingFriction peratomtypepair 2 0.1 0.15 0.15 0.2\n"
    deck = _copy_deck(case, tmp_path, (line, line.replace(" 0.15 0.15 ", " 0.17 0.17 ")))
    status, out, err = _compare(capsys, deck, "--reference", OUT / case / "short")
    assert (status, err) == (1, "")
    assert re.match(r"FAIL: dump\.(atoms|contacts): column \S+ first exceeds the tolerance "
                    r"1e-09 at step \d+", out.splitlines()[1])
    assert "== dump.contacts" in out and "== dump.atoms" in out
    assert out.count("FAIL: column ") == 2  # both dumps part


def test_a_pile_with_other_gravity_fails_in_its_statistics(
        capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    case = "pile_small_epsd3"
    deck = _copy_deck(case, tmp_path, ("gravity 9.81", "gravity 11.0"))
    status, out, err = _compare(capsys, deck, "--reference", OUT / case / "short",
                                "--statistics", "kinetic_energy,max_z")
    assert (status, err) == (1, "")
    # free fall: the kinetic energy grows as g^2 t^2 (+26 %; at step 500 that is 1.6 % of
    # the largest, at step 2000), max z falls by g t^2 / 2 (within 2 %)
    assert out.splitlines()[1].startswith("FAIL: final.dump: kinetic_energy first exceeds "
                                          "the relative tolerance 0.02 at step 1000")


@pytest.mark.slow  # two runs of the pile
def test_trajectories_forces_the_column_comparison_of_a_chaotic_scene(
        capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    case = "pile_small_epsd3"
    deck = _copy_deck(case, tmp_path, ("gravity 9.81", "gravity 11.0"))
    status, out, _ = _compare(capsys, deck, "--reference", OUT / case / "short",
                              "--trajectories")
    assert status == 1 and "chaotic" not in out
    assert out.count("PASS: ") == 1  # initial.dump: step 0, before gravity acts
    assert out.splitlines()[1].startswith("FAIL: final.dump: column ")


def _tiny(tmp_path: Path, steps: int = 10) -> Path:
    return _copy_deck("roll_plane_base", tmp_path / "deck", ("\nrun 500\n",
                                                             f"\nrun {steps}\n"))


@pytest.mark.parametrize(("make", "message"), [
    (lambda tmp, deck: ["--reference", tmp / "missing"], r"--reference \S+missing: no such "
     "folder"),
    (lambda tmp, deck: ["--reference", tmp], r"dump\.traj: the script writes this dump, but "
     r"\S+ has neither dump\.traj nor dump\.traj\.gz"),
    (lambda tmp, deck: ["--reference", OUT / "roll_plane_base" / "short"],
     r"dump\.traj: the dumps hold different steps \(11 frames in the run, 202 in the "
     r"reference; steps only in the run: none, only in the reference: \[11, 12, 13, 14, 15\]"),
    (lambda tmp, deck: ["--reference", OUT / "roll_plane_base" / "short", "--statistics",
                        "height"], "unknown statistic 'height'"),
    (lambda tmp, deck: ["--reference", tmp, "--keep", deck.parent],
     r"--keep \S+: give a new or empty folder"),
])
def test_bad_input_exits_2_with_a_message(capsys: pytest.CaptureFixture[str], tmp_path: Path,
                                          make, message: str) -> None:
    deck = _tiny(tmp_path)
    status, out, err = _compare(capsys, deck, *make(tmp_path, deck))
    assert (status, out) == (2, "")
    assert re.search(message, err), err
    assert "Traceback" not in err


def test_dumps_of_other_atoms_exit_2(capsys: pytest.CaptureFixture[str], tmp_path: Path
                                     ) -> None:
    ref = tmp_path / "ref"
    ref.mkdir()
    text = gzip.decompress((OUT / "roll_plane_base/short/dump.traj.gz").read_bytes()).decode()
    lines = text.splitlines(keepends=True)[:11 * 10]  # steps 0 to 10: ten lines each
    lines[9] = "7" + lines[9][1:]  # atom 1 of step 0 becomes atom 7
    (ref / "dump.traj").write_text("".join(lines))
    status, out, err = _compare(capsys, _tiny(tmp_path), "--reference", ref)
    assert (status, out) == (2, "")
    assert "dump.traj: step 0: the atoms differ (1 in the run, 1 in the reference; ids only " \
           "in the run: [1], only in the reference: [7])" in err


def test_a_script_without_dumps_or_that_epsd3_cannot_run_exits_2(
        capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    deck = _tiny(tmp_path)
    text = deck.read_text()
    deck.write_text(re.sub(r"^dump.*\n", "", text, flags=re.M))
    status, out, err = _compare(capsys, deck, "--reference", tmp_path)
    assert (status, out) == (2, "")
    assert "the script writes no dump custom or dump local file" in err
    deck.write_text(text.replace("fix integr all nve/sphere", "fix integr all nve/sphere\n"
                                 "fix frz all freeze"))
    status, out, err = _compare(capsys, deck, "--reference", tmp_path)
    assert (status, out) == (2, "")
    assert re.search(r"in\.roll_plane_base:\d+: .*freeze", err), err
    status, _, err = _compare(capsys, tmp_path / "in.none", "--reference", tmp_path)
    assert status == 2 and "in.none: no such script" in err
