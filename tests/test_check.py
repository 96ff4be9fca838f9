"""``epsd3 check``: every problem of a script, and agreement with LIGGGHTS 3.8.0 itself."""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from epsd3.analysis.check import check_script, check_text

DATA = Path(__file__).parent / "data"
REFERENCE = sorted((DATA / "reference_scripts").glob("in.*"))
BASE = (DATA / "reference_scripts" / "in.roll_plane_base").read_text()


def edit(text: str, *changes: tuple[str, str | None]) -> str:
    """Replace (or with None delete) the first line starting with each prefix."""
    lines = text.splitlines()
    for prefix, new in changes:
        k = next(i for i, line in enumerate(lines) if line.startswith(prefix))
        if new is None:
            del lines[k]
        else:
            lines[k] = new
    return "\n".join(lines) + "\n"


def messages(report) -> list[str]:
    return [p.message for p in report.problems]


# ---------------------------------------------------------------------- reference scripts
@pytest.mark.parametrize("path", REFERENCE, ids=lambda p: p.name)
def test_reference_scripts_check_clean(path):
    report = check_script(path)
    assert report.problems == (), report.render()
    # the pile draws its diameters with random(), which the dry run follows (issue 10)
    assert report.verdict == "accept", report.render()
    assert report.tables is not None and report.tables.k_fac == 2.25


def test_reference_tables_per_type_pair():
    report = check_script(DATA / "reference_scripts" / "in.pair_mixed_on")
    t = report.tables
    assert report.ntypes == 2 and report.types_used == (1, 2)
    assert t.rmu.tolist() == [[0.1, 0.15], [0.15, 0.2]]
    assert t.eta_r.tolist() == [[0.3, 0.5], [0.5, 0.7]]
    assert t.mu.tolist() == [[0.5, 0.4], [0.4, 0.3]]
    assert t.e.tolist() == [[0.6, 0.7], [0.7, 0.8]]
    assert t.youngs_eff[0, 1] == 7252946.509519492 and t.shear_eff[0, 1] == 1513431.706394249
    assert np.all(t.beta < 0)
    assert t.k_fac_name == "rollingStiffness"
    text = report.render()
    assert "would accept" in text and "Problems: none" in text
    assert [line.split()[0] for line in text.splitlines() if line[:2] in ("1-", "2-")] == [
        "1-1", "1-2", "2-2"]


# ---------------------------------------------------------------------- fixtures
def test_coeff_rolling_stiffness_is_explained_and_refused():
    path = DATA / "check" / "in.coeff_rolling_stiffness"
    report = check_script(path)
    assert report.refused
    (problem,) = report.problems
    assert problem.line == 19 and problem.severity == "error"
    assert problem.message.startswith(
        "Could not locate a fix/property storing value(s) for rollingStiffness as requested by "
        "rolling_model epsd3.")
    assert "documentation" in problem.message
    assert problem.remedy.endswith("fix m7 all property/global rollingStiffness scalar 2.25")
    assert report.tables.k_fac == 2.25 and report.tables.k_fac_name == "coeffRollingStiffness"
    assert f"{path}:19: error:" in report.render()


def test_asymmetric_table_fails_with_its_line():
    report = check_script(DATA / "check" / "in.asymmetric_rolling_friction")
    assert report.refused
    (problem,) = report.problems
    assert problem.line == 17
    assert problem.message.startswith(
        "Fix property/global (id m5): per-atomtype property matrix must be symmetric")
    assert "1-2 is 0.15 but 2-1 is 0.2" in problem.message
    assert report.tables.rmu is None  # not defined, so not guessed


# ---------------------------------------------------------------------- collecting problems
def test_every_problem_is_collected_with_line_and_remedy():
    text = edit(
        BASE,
        ("fix m1 ", "fix m1 all property/global youngsModulus peratomtype 4e6"),
        ("fix m3 ", "fix m3 all property/global coefficientRestitution peratomtypepair 1 0.05"),
        ("fix m4 ", "fix m4 all property/global coefficientFriction peratomtypepair 2 0.5 0.5 "
                    "0.5 0.5"),
        ("fix m7 ", None),
    )
    report = check_text(text, path="in.many")
    assert report.refused and len(report.errors) == 4
    by_line = {p.line: p for p in report.problems}
    assert by_line[13].message.startswith("youngsModulus >= 5e6 required for SI units")
    assert by_line[15].message.startswith("0.05 < coefficientRestitution <= 1 required")
    assert "length should be equal to 1" in by_line[16].message
    assert by_line[19].message.startswith("Could not locate a fix/property storing value(s) for "
                                          "rollingStiffness")  # line 19: the pair_style
    assert by_line[19].remedy == "add: fix m7 all property/global rollingStiffness scalar <value>"
    rendered = report.render()
    assert "in.many:13: error:" in rendered and "remedy: add: fix m7" in rendered


@pytest.mark.parametrize(("changes", "message"), [
    ((("create_atoms", "create_atoms 2 single 0 0 0.00997 units box"),
      ("create_box", "create_box 2 domain"),
      ("fix zwall", "fix zwall all wall/gran model hertz tangential history rolling_friction "
                    "epsd3 primitive type 2 zplane 0.0")),
     "Atom types must start from 1 for granular simulations"),
    ((("fix zwall", "fix zwall all wall/gran model hertz tangential history rolling_friction "
                    "epsd3 primitive type 2 zplane 0.0"),),
     "Fix wall/gran (id zwall): 1 <= type <= max type as defined in create_box'"),
    ((("create_atoms", "create_atoms 2 single 0 0 0.00997 units box"),),
     "Invalid atom type in create_atoms command"),
    ((("set atom", "set atom 1 type 2"),), "Invalid value in set command"),
    ((("pair_coeff", None),), "All pair coeffs are not set"),
    ((("units", "units metal"),), "Cannot use a non-consistent unit system with pair gran"),
    ((("fix m7 ", "fix m7 all property/global rollingStiffness peratomtype 2.25"),),
     "Fix property/global (id m7): scalar style required for fix property/global variable "
     "rollingStiffness for usage with rolling_model epsd3"),
    ((("fix m2 ", "fix m1 all property/global poissonsRatio peratomtype 0.3"),),
     "Could not locate a fix/property storing value(s) for youngsModulus as requested by model "
     "hertz."),
    ((("fix m2 ", "fix m1b all property/global youngsModulus peratomtype 0.3"),),
     "Fix property/global (id m1b): There is already a fix that registers a variable of the "
     "same name"),
    ((("fix integr", "fix m1 all nve/sphere"),), "Replacing a fix, but new style != old style"),
    ((("pair_style", "pair_style gran model hertz tangential history rolling_friction epsd3 "
                     "torsion on"),), "Unknown argument or wrong keyword order: 'torsion'"),
    ((("fix gravi", 'print """hi"""'),), "Input line quote not followed by whitespace"),
    ((("fix m4 ", "fix m4 all property/global coefficientFriction peratomtypepair 1 0.5 # "
                  "'"),), None),
])
def test_refused_scripts(changes, message):
    report = check_text(edit(BASE, *changes), path="in.x")
    if message is None:
        assert not report.refused, report.render()
        return
    assert report.refused, report.render()
    assert any(m.startswith(message) for m in messages(report)), report.render()


def test_mesh_walls_use_the_type_of_their_mesh():
    wall = ("fix zwall", "fix cad all mesh/surface file plane.stl type 2\n"
                         "fix zwall all wall/gran model hertz tangential history "
                         "rolling_friction epsd3 mesh n_meshes 1 meshes cad")
    report = check_text(edit(BASE, ("create_box", "create_box 2 domain"), wall))
    assert report.types_used == (1, 2)
    assert any("length should be equal to 2" in m for m in messages(report))
    report = check_text(edit(BASE, (wall[0], wall[1].split("\n")[1])))
    assert messages(report) == ["Fix wall/gran (id zwall): could not find fix mesh id you "
                                "provided ('cad')"]


def test_no_run_checks_but_does_not_claim_a_refusal():
    report = check_text(edit(BASE, ("run", None), ("fix m7 ", None)))
    assert not report.refused
    assert any(p.severity == "error" and "rollingStiffness" in p.message
               for p in report.problems)
    assert any("no run command" in m for m in messages(report))


def test_variables_are_expanded_as_liggghts_does():
    text = edit(BASE, ("fix m7 ", "variable k equal 2.25\n"
                                  "fix m7 all property/global rollingStiffness scalar ${k}"))
    report = check_text(text)
    assert report.verdict == "accept" and report.problems == (), report.render()
    assert report.tables.k_fac == 2.25
    # the documented-name trap is found behind a $ substitution too (it was skipped before)
    trap = text.replace("rollingStiffness scalar ${k}", "${name} scalar $(1.5*1.5)").replace(
        "variable k equal 2.25", "variable name string coeffRollingStiffness")
    report = check_text(trap)
    assert report.refused, report.render()
    assert any("rollingStiffness" in m for m in messages(report))


def test_second_run_sees_later_changes():
    text = BASE.replace("run 90000", "run 1\nunfix m7\nrun 1")
    report = check_text(text)
    assert report.refused
    (problem,) = report.problems
    assert problem.line == 20  # the pair_style that requests it
    assert "rollingStiffness" in problem.message


def test_warnings_for_what_epsd3_does_not_reproduce():
    text = edit(BASE, ("pair_style", "pair_style gran model hertz tangential history cohesion "
                                     "sjkr rolling_friction epsd3 computeElasticPotential on"))
    report = check_text(text)
    assert not report.refused
    assert {p.severity for p in report.problems} == {"warning"}
    assert any("cohesion sjkr is not implemented by epsd3" in m for m in messages(report))
    assert any("computeElasticPotential on is not reproduced" in m for m in messages(report))


def test_inexact_numbers_are_flagged():
    report = check_text(edit(BASE, ("fix m4 ", "fix m4 all property/global coefficientFriction "
                                               "peratomtypepair 1 0.5.3")))
    assert not report.refused
    assert report.tables.mu[0, 0] == 0.5
    assert "'0.5.3'" in report.problems[0].message


# ---------------------------------------------------------------------- against LIGGGHTS 3.8.0
LIGGGHTS = shutil.which("liggghts")
P = "fix {} all property/global "
WALL = ("fix zwall", "fix zwall all wall/gran model hertz tangential history rolling_friction "
        "epsd3 primitive type {} zplane 0.0")
# One good base (sphere on a plane, run 1) and single-change variants: the boundary values
# of the sanity ranges, the documented-name trap, style/count/symmetry errors, keyword order.
DIFFERENTIAL = {
    "base": (),
    "Y 5e6": (("fix m1 ", P.format("m1") + "youngsModulus peratomtype 5e6"),),
    "Y 4e6": (("fix m1 ", P.format("m1") + "youngsModulus peratomtype 4e6"),),
    "Y 2e9": (("fix m1 ", P.format("m1") + "youngsModulus peratomtype 2e9"),),
    "Y 2e9 hard": (("fix m1 ", "hard_particles yes\n" + P.format("m1") +
                    "youngsModulus peratomtype 2e9"),),
    "nu 0.5": (("fix m2 ", P.format("m2") + "poissonsRatio peratomtype 0.5"),),
    "nu 0.6": (("fix m2 ", P.format("m2") + "poissonsRatio peratomtype 0.6"),),
    "e 0.051": (("fix m3 ", P.format("m3") + "coefficientRestitution peratomtypepair 1 0.051"),),
    "e 0.05": (("fix m3 ", P.format("m3") + "coefficientRestitution peratomtypepair 1 0.05"),),
    "e 1.1": (("fix m3 ", P.format("m3") + "coefficientRestitution peratomtypepair 1 1.1"),),
    "mu -0.5": (("fix m4 ", P.format("m4") + "coefficientFriction peratomtypepair 1 -0.5"),),
    "k 1.0": (("fix m7 ", P.format("m7") + "rollingStiffness scalar 1.0"),),
    "k 0.9": (("fix m7 ", P.format("m7") + "rollingStiffness scalar 0.9"),),
    "coeffRollingStiffness": (("fix m7 ", P.format("m7") + "coeffRollingStiffness scalar 2.25"),),
    "k peratomtype": (("fix m7 ", P.format("m7") + "rollingStiffness peratomtype 2.25"),),
    "Y vector": (("fix m1 ", P.format("m1") + "youngsModulus vector 1e7 2e7"),),
    "Y two values": (("fix m1 ", P.format("m1") + "youngsModulus peratomtype 1e7 2e7"),),
    "mu not square": (("fix m4 ", P.format("m4") + "coefficientFriction peratomtypepair 1 0.5 "
                                                   "0.4"),),
    "2 types asymmetric": (("create_box", "create_box 2 domain"),
                           ("fix m4 ", P.format("m4") + "coefficientFriction peratomtypepair 2 "
                                                        "0.5 0.4 0.3 0.3")),
    "2 types, type 2 only": (("create_box", "create_box 2 domain"),
                             ("create_atoms", "create_atoms 2 single 0 0 0.00997 units box"),
                             (WALL[0], WALL[1].format(2))),
    "wall type 2 of 1": ((WALL[0], WALL[1].format(2)),),
    "torsionTorque before primitive": (
        (WALL[0], WALL[1].format(1).replace("primitive", "torsionTorque on primitive")),),
    "torsionTorque after primitive": ((WALL[0], WALL[1].format(1) + " torsionTorque on"),),
    "hooke without characteristicVelocity": (
        ("pair_style", "pair_style gran model hooke tangential history rolling_friction epsd3"),),
    "continued line": (("fix m7 ", "fix m7 all property/global &\n rollingStiffness scalar "
                                   "2.25 # comment &\n ignored"),),
}


def run_liggghts(text: str) -> bool:
    """True if LIGGGHTS refuses the script (ERROR printed or non-zero exit)."""
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "in.case").write_text(text)
        # a script that makes LIGGGHTS hang is killed (SIGKILL) and counts as refused
        try:
            done = subprocess.run([LIGGGHTS, "-in", "in.case", "-log", "none", "-echo", "none"],
                                  cwd=tmp, capture_output=True, timeout=30)
        except subprocess.TimeoutExpired:
            return True
    out = (done.stdout + done.stderr).decode("utf-8", "replace")
    return done.returncode != 0 or "ERROR" in out


@pytest.fixture(scope="module")
def liggghts_verdicts() -> dict[str, bool]:
    with ThreadPoolExecutor(4) as pool:
        texts = {name: differential_script(name) for name in DIFFERENTIAL}
        return dict(zip(texts, pool.map(run_liggghts, texts.values()), strict=True))


def differential_script(name: str) -> str:
    text = BASE.replace("run 90000", "run 1")
    text = "\n".join(line for line in text.splitlines() if not line.startswith("dump"))
    return edit(text, *DIFFERENTIAL[name])


@pytest.mark.liggghts
@pytest.mark.skipif(LIGGGHTS is None, reason="the liggghts 3.8.0 binary is not on PATH")
@pytest.mark.parametrize("name", list(DIFFERENTIAL))
def test_refused_agrees_with_liggghts(name, liggghts_verdicts):
    report = check_text(differential_script(name), path=name)
    assert report.refused == liggghts_verdicts[name], report.render()


def test_differential_cases_cover_both_outcomes():
    refused = {name: check_text(differential_script(name)).refused for name in DIFFERENTIAL}
    assert 8 <= sum(refused.values()) <= len(refused) - 8


# ---------------------------------------------------------------------- issue 16 defects
def test_old_pair_style_is_refused_at_its_own_line():
    text = edit(BASE, ("pair_style", "pair_style gran/hertz/history rolling_friction epsd3"))
    report = check_text(text, path="in.old")
    assert report.refused
    first = min((p for p in report.problems if p.liggghts_refuses), key=lambda p: p.line)
    assert first.line == 20 and first.message.startswith("Invalid pair style")  # where it stops


def test_thousands_of_types_answer_with_short_tables_and_remedies():
    report = check_text(edit(BASE, ("create_box", "create_box 3000 domain")), path="in.big")
    assert report.refused
    text = report.render()
    assert "<9000000 values: 3000x3000, row by row>" in text  # not 9e6 placeholders
    assert "more type pairs" in text and len(text) < 20_000
    huge = check_text(edit(BASE, ("create_box", "create_box 100000000 domain")))
    assert huge.verdict == "cannot tell" and "atom types" in huge.cannot_tell[0]


def test_cannot_tell_names_each_command_and_never_claims_a_refusal():
    text = edit(BASE, ("fix gravi", "fix ht all heat/gran initial_temperature 300"))
    report = check_text(text, path="in.heat")
    assert report.verdict == "cannot tell", report.render()
    line = next(k for k, t in enumerate(text.splitlines(), 1) if t.startswith("fix ht "))
    assert any(f"in.heat:{line}:" in c and "heat/gran" in c for c in report.cannot_tell)
    assert "CANNOT TELL" in report.render()


def test_insertion_words_are_judged_by_the_dry_run():
    """insert/pack's keywords are read as FixInsert's constructor reads them: without a
    distribution LIGGGHTS stops at the fix (they were "cannot tell" before 2026-12-21)."""
    text = edit(BASE, ("fix gravi", "fix ins all insert/pack seed 15485863 maxattempt 100 "
                                    "insert_every once overlapcheck yes all_in yes "
                                    "vel constant 0 0 0 region domain particles_in_region 10"))
    report = check_text(text, path="in.ins")
    assert report.refused, report.render()
    assert "have to define a 'distributiontemplate'" in report.render()


def test_a_run_that_fails_at_a_step_is_not_accepted():
    """Found by the live fuzz: a huge force throws atom 2 out of the box, and LIGGGHTS stops
    with "Divide by 0 in variable formula" at a later step (was "accept"). check steps such a
    small run for real (it evaluates v_f1x... at every step); a large one is "cannot tell"."""
    deck = (DATA / "reference_scripts" / "in.pair_mixed_on").read_text()
    deck = "\n".join(line for line in deck.splitlines() if not line.startswith("dump"))
    bad = deck.replace("variable f1z equal v_F0*v_dz/v_rr", "variable f1z equal 1e5")
    report = check_text(bad.replace("run 5000", "run 20"))
    # LIGGGHTS then reads x[2] of a lost atom (undefined) and stops on a division by zero
    assert report.verdict == "cannot tell", report.render()
    assert any("no atom with ID 2" in c for c in report.cannot_tell)
    big = check_text(bad.replace("run 5000", "run 100000"))
    assert big.verdict == "cannot tell", big.render()
    assert any("evaluates v_f1x" in c for c in big.cannot_tell)
    assert check_text(deck.replace("run 5000", "run 20")).verdict == "accept"


@pytest.mark.parametrize("factor", ["0x2", "1.5abc"])
def test_contact_distance_factor_is_read_with_atof_as_liggghts_reads_it(factor: str) -> None:
    """src/neighbor.cpp reads it with atof: a hex number or trailing letters are accepted
    (refusing them was a false refusal); below 1 it is refused, as LIGGGHTS does."""
    accepted = check_text(edit(BASE, ("neigh_modify delay 0",
                                      f"neigh_modify delay 0 contact_distance_factor {factor}")))
    assert accepted.verdict == "accept", accepted.render()
    refused = check_text(edit(BASE, ("neigh_modify delay 0",
                                     "neigh_modify delay 0 contact_distance_factor 0x0.8")))
    assert refused.verdict == "refuse", refused.render()


# ---------------------------------------------------------------------- read_restart
RESTART_DECK = """\
atom_style granular
units si
read_restart {name}
fix m1 all property/global youngsModulus peratomtype 5e6
pair_style gran model hertz tangential history
pair_coeff * *
run 1
"""


def test_read_restart_makes_a_box_check_cannot_see_into(tmp_path):
    """The box, types and styles come from the binary file: nothing after it is judged, and
    above all no "before simulation box is defined" refusal follows (the tutorial deck
    insert_stream_reset_timestep, which LIGGGHTS runs, was refused that way)."""
    (tmp_path / "scene.restart").write_bytes(b"\x00binary")
    report = check_text(RESTART_DECK.format(name="scene.restart"), path="in.r", folder=tmp_path)
    assert report.verdict == "cannot tell"
    assert not report.refused and not report.problems
    assert any("in.r:3: read_restart scene.restart" in r for r in report.cannot_tell)


def test_read_restart_of_a_missing_file_is_one_certain_refusal(tmp_path):
    report = check_text(RESTART_DECK.format(name="gone.restart"), path="in.r", folder=tmp_path)
    assert report.refused
    assert [(p.line, p.message) for p in report.problems] == [
        (3, "Cannot open restart file gone.restart")]  # not the box errors that would follow


@pytest.mark.parametrize("name", ["scene.*", "scene.%"])
def test_read_restart_of_a_pattern_is_not_opened(tmp_path, name):
    """``*`` is the latest of a series and ``%`` a base file: check does not look for them."""
    report = check_text(RESTART_DECK.format(name=name), folder=tmp_path)
    assert report.verdict == "cannot tell"


# ---------------------------------------------------------------------- insertion runs
INSERT_DECK = """\
atom_style granular
atom_modify map array
boundary {boundary}
newton off
communicate single vel yes
units si
region box block -0.5 0.5 -0.5 0.5 0.0 1.0 units box
create_box 1 box
neighbor 0.0005 bin
neigh_modify delay 0
fix mY all property/global youngsModulus peratomtype 6.0e6
fix mNu all property/global poissonsRatio peratomtype 0.3
fix mE all property/global coefficientRestitution peratomtypepair 1 0.6
fix mMu all property/global coefficientFriction peratomtypepair 1 0.4
pair_style gran model hertz tangential history
pair_coeff * *
timestep 1e-05
fix grain all particletemplate/sphere 15485863 atom_type 1 density constant 2500 &
    radius constant {radius}
fix feed all particledistribution/discrete 15485867 1 grain 1.0
region fill block -0.4 0.4 -0.4 0.4 {zlo} {zhi} units box
fix ins all insert/pack seed 32452843 distributiontemplate feed insert_every once &
    overlapcheck no {target} region fill
fix move all nve/sphere
run {steps}
"""


def insert_deck(*, boundary="f f f", radius=0.01, zlo=0.1, zhi=0.9, steps=10,
                target="particles_in_region 100"):
    return INSERT_DECK.format(boundary=boundary, radius=radius, zlo=zlo, zhi=zhi, steps=steps,
                              target=target)


OUTSIDE = "Insertion region extends outside simulation box"


@pytest.mark.parametrize(("boundary", "zhi", "verdict", "message"), [
    ("f f f", 0.9, "accept", ""),
    ("f f f", 1.1, "refuse", OUTSIDE),  # out of the box at a fixed face: certain at step 1
    ("m m m", 1.1, "accept", ""),  # no fixed face: LIGGGHTS never checks
    ("f f m", 0.9, "accept", ""),  # inside the box the m face never moves in past
    ("f f m", 1.1, "cannot tell", ""),  # out at the m face: the atoms then decide
    # an s face and no atom at the setup: (+BIG, -BIG) is an illegal box (Domain::reset_box)
    ("f f s", 0.9, "refuse", "Illegal simulation box"),
    ("p p f", 1.1, "refuse", OUTSIDE),
])
def test_insertion_region_against_the_box_the_faces_can_reach(boundary, zhi, verdict,
                                                              message):
    report = check_text(insert_deck(boundary=boundary, zhi=zhi), path="in.ins")
    assert report.verdict == verdict, report.render()
    assert message in report.render()


def test_an_insertion_after_the_run_is_not_judged():
    """``run 0``: the insertion step (1) is after the run, so nothing is checked."""
    assert check_text(insert_deck(zhi=1.1, steps=0)).verdict == "accept"


def test_insert_pack_overflow_is_ruled_out_only_when_the_atoms_cannot_reach_it():
    """LIGGGHTS stops when the region holds 200,000 spheres' worth beyond its target: a region
    a million small spheres could fill is "cannot tell", a hundred spheres cannot."""
    small = check_text(insert_deck(target="volumefraction_region 0.3"), path="in.ins")
    assert small.verdict == "accept", small.render()
    many = check_text(insert_deck(radius=0.002, target="volumefraction_region 0.3"),
                      path="in.ins")
    assert many.verdict == "cannot tell"
    assert any("mean sphere volumes" in c for c in many.cannot_tell)


def test_box_limits_follow_each_face_style():
    from epsd3.dem.domain import Domain
    from epsd3.liggghts.insertion import box_limits

    dom = Domain.create(np.zeros(3), np.ones(3), "ffmmpp")
    dom.lo[1], dom.hi[1] = -2.0, 3.0  # the m faces went out with the atoms
    lo_max, hi_max, lo_min, hi_min = box_limits(dom)
    assert lo_max.tolist() == [0.0, -np.inf, 0.0] and hi_max.tolist() == [1.0, np.inf, 1.0]
    assert lo_min.tolist() == [0.0, 0.0, 0.0] and hi_min.tolist() == [1.0, 1.0, 1.0]
    assert box_limits(Domain.create(np.zeros(3), np.ones(3), "ffffsf"))[2] is None


@pytest.mark.liggghts
@pytest.mark.skipif(LIGGGHTS is None, reason="the liggghts 3.8.0 binary is not on PATH")
@pytest.mark.parametrize("deck", [
    insert_deck(), insert_deck(zhi=1.1), insert_deck(boundary="m m m", zhi=1.1),
    insert_deck(boundary="f f m"), insert_deck(boundary="f f m", zhi=1.1),
    insert_deck(boundary="p p f", zhi=1.1), insert_deck(zhi=1.1, steps=0),
    insert_deck(target="volumefraction_region 0.3"), insert_deck(boundary="f f s"),
    insert_deck(boundary="m m s", steps=0),
], ids=["inside", "outside", "outside-mmm", "inside-ffm", "outside-ffm", "outside-ppf",
        "run-0", "volumefraction", "empty-s-face", "empty-s-face-run-0"])
def test_insertion_verdicts_agree_with_liggghts(deck):
    report = check_text(deck)
    if report.verdict != "cannot tell":
        assert report.refused == run_liggghts(deck), report.render()


def test_timestep_advice_counts_the_spheres_an_insertion_will_bring(tmp_path):
    """The scene at the first run is empty, but not the run: the advice evaluates two
    spheres of each template at the insertion velocity (it said "no contact can form")."""
    from epsd3.analysis.advice import advise_script

    deck = tmp_path / "in.ins"
    deck.write_text(insert_deck(boundary="m m m").replace(
        "overlapcheck no", "overlapcheck no vel constant 0.0 0.0 -2.0"))
    advice = advise_script(deck)
    kinds = {(m.kind, m.pair, m.wall) for m in advice.modes}
    assert ("normal", (1, 1), False) in kinds
    assert any("fix ins are inserted during the run" in a for a in advice.assumptions)
    assert {m.source for m in advice.modes} == {"impact 4 m/s"}  # twice the 2 m/s
    assert advice.gran is not None and advice.gran.v_rel == pytest.approx(4.0)
    assert advice.gran.r_min == pytest.approx(0.01)  # the template's radius
    empty = tmp_path / "in.empty"  # the same deck without its insertion: nothing to advise
    empty.write_text("\n".join(line for line in deck.read_text().splitlines()
                               if not line.startswith(("fix ins", "    overlapcheck"))))
    assert advise_script(empty).modes == ()


def test_the_first_refusal_is_liggghts_first_also_when_a_later_line_is_refused_by_its_words():
    """An insertion with a repeated seed (the dry run's refusal) and, later, an unknown fix
    style (the grammar's): LIGGGHTS stops at the seeds, and the report says so first (it
    named only the later line; found in LIGGGHTS-PFM's speedControl example)."""
    deck = (DATA / "decks" / "in.insert_seed_repeated").read_text()
    text = deck.replace("\nrun ", "\nfix sc all speedcontrol 1.0\nrun ", 1)
    report = check_text(text, path="in.seeds")
    refusals = sorted((p.line, p.message) for p in report.problems if p.liggghts_refuses)
    seed_line = next(k for k, t in enumerate(text.splitlines(), 1) if "insert/" in t)
    assert refusals[0][0] == seed_line and "Random number generation" in refusals[0][1]
    assert any("Invalid fix style" in m for _, m in refusals[1:])


def test_a_neighbor_list_that_could_overflow_is_not_accepted():
    """Spheres of 0.1 mm in a 1 mm skin: more than 2,000 could be neighbors of one, and
    LIGGGHTS may stop with "Neighbor list overflow" while inserting (found by the fuzz)."""
    text = insert_deck(radius=0.0001).replace(
        "radius constant 0.0001", "radius constant 0.0001 volume_limit 1e-20").replace(
        "neighbor 0.0005 bin", "neighbor 0.001 bin")
    report = check_text(text, path="in.ins")
    assert report.verdict == "cannot tell", report.render()
    assert any("Neighbor list overflow" in c for c in report.cannot_tell)
    roomy = check_text(text.replace("neigh_modify delay 0", "neigh_modify delay 0 one 2000000"))
    assert roomy.verdict == "accept", roomy.render()


def test_unfix_of_a_template_a_distribution_uses_is_not_followed():
    deck = insert_deck().replace("fix move all nve/sphere", "unfix grain\nfix move all nve/sphere")
    report = check_text(deck, path="in.ins")
    assert report.verdict == "cannot tell"
    assert any("unfix grain" in c and "segmentation fault" in c for c in report.cannot_tell)


def test_an_s_face_with_nothing_to_wrap_is_an_illegal_box():
    from epsd3.dem.domain import Domain
    from epsd3.errors import InputError

    dom = Domain.create(np.zeros(3), np.ones(3), "ffffsm")
    with pytest.raises(InputError, match="Illegal simulation box"):
        dom.reset_box(np.zeros((3, 0)))
    dom = Domain.create(np.zeros(3), np.ones(3), "ffffmm")  # m faces keep the initial box
    dom.reset_box(np.zeros((3, 0)))
    assert dom.lo.tolist() == [0.0, 0.0, 0.0] and dom.hi.tolist() == [1.0, 1.0, 1.0]
