"""Insertion as LIGGGHTS 3.8.0 does it: ``fix particletemplate/sphere``,
``particledistribution/discrete``, ``insert/pack`` and ``insert/rate/region``.

Three kinds of evidence:

* ``epsd3 run`` on the decks of ``tests/data/insertion`` (a box, a cylinder region, a heap with
  ``run N upto``, insertion every N steps) against LIGGGHTS' dumps and log lines, stored by
  ``tests/make_insertion.py`` (and, when ``liggghts`` is on PATH, made again live), and on
  the insertion decks of ``tests/data/regions`` (every region style, byte for byte): the
  inserted positions, radii, densities, masses, types, ids and velocities are LIGGGHTS' bits
  at every insertion step, and the whole trajectories (5,000 to 6,000 steps after the first
  insertion) are identical bits;
* LIGGGHTS' errors for the words and the settings, message for message, and ``epsd3 check``
  never refusing a deck LIGGGHTS runs nor accepting one it refuses;
* the parts: the distribution's fractions and draws, the overlap list against a brute-force
  check, ``Simulation.add_particles`` between the drift and the forces of a step.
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
from epsd3.cnumber import int_cast
from epsd3.dem.fixes import Gravity
from epsd3.dem.model import ContactModel
from epsd3.dem.particles import Particles
from epsd3.dem.simulation import Simulation
from epsd3.dem.walls import PlaneWall
from epsd3.errors import ParseError, UnsupportedError
from epsd3.lexer import parse_script
from epsd3.liggghts.particle_templates import parse_distribution, parse_template
from epsd3.liggghts.region_neighbor_list import RegionNeighborList
from epsd3.liggghts.script import run_script
from epsd3.material.properties import PropertyRegistry
from make_insertion import DECKS, OUT, log_lines, parse_dump, stored

LIGGGHTS = shutil.which("liggghts")
live = pytest.mark.skipif(LIGGGHTS is None, reason="the liggghts binary is not on PATH "
                          "(apt-get install liggghts)")


def _run(name: str, folder: Path) -> tuple[str, dict[str, dict[int, np.ndarray]]]:
    """``epsd3 run`` of a stored deck in ``folder``: its log and its parsed dumps."""
    shutil.copy(OUT / name / "in.deck", folder)
    log = io.StringIO()
    run_script(folder / "in.deck", log=log)
    dumps = {p.name: parse_dump(p.read_text()) for p in sorted(folder.glob("dump.*"))}
    return log.getvalue(), dumps


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, tuple[str, dict[str, dict[int, np.ndarray]]]]:
    return {name: _run(name, tmp_path_factory.mktemp(name)) for name in DECKS}


def _insertion_steps(name: str) -> list[int]:
    return [int(s) for s in re.findall(r"at step (\d+)", stored(name, "log.info"))]


@pytest.mark.parametrize("name", list(DECKS))
def test_log_has_liggghts_insertion_lines(name, runs):
    log, _ = runs[name]
    assert log_lines(log) == stored(name, "log.info")


@pytest.mark.parametrize("name", list(DECKS))
def test_every_insertion_step_is_liggghts_bits(name, runs):
    """At each insertion step the new atoms are LIGGGHTS': ids, types, radii, masses,
    positions (not moved in that step), velocities (v_ins and the final half-kick)."""
    _, dumps = runs[name]
    steps = _insertion_steps(name)
    assert steps
    for step in steps:
        file = "dump.first" if name == "heap" else "dump.traj"
        ref = parse_dump(stored(name, file))
        assert step in ref, f"{name}: insertion step {step} is not dumped"
        np.testing.assert_array_equal(dumps[file][step], ref[step])


@pytest.mark.parametrize("name", list(DECKS))
def test_trajectory_is_liggghts_bits_to_the_end(name, runs):
    # LIGGGHTS' local order, neighbor order and per-atom sums (epsd3.dem.ordering) keep even
    # the particles with three and more contacts at LIGGGHTS' bits, so the contract's 1e-12
    # of each column's range is met with 0
    _, dumps = runs[name]
    for file, mine in dumps.items():
        ref = parse_dump(stored(name, file))
        assert mine.keys() == ref.keys()
        for step, rows in ref.items():
            np.testing.assert_array_equal(mine[step], rows, err_msg=f"{file} step {step}")
    assert max(ref) - min(_insertion_steps(name)) >= 5000  # the runs are long enough


@live
@pytest.mark.liggghts
@pytest.mark.parametrize("name", list(DECKS))
def test_live_liggghts_gives_the_stored_runs(name, tmp_path):
    shutil.copy(OUT / name / "in.deck", tmp_path)
    done = subprocess.run([LIGGGHTS, "-in", "in.deck", "-log", "log.liggghts"], cwd=tmp_path,
                          capture_output=True, timeout=600)
    assert done.returncode == 0
    for dump in sorted(tmp_path.glob("dump.*")):
        assert dump.read_text() == stored(name, dump.name)
    assert log_lines((tmp_path / "log.liggghts").read_text()) == stored(name, "log.info")


@live
@pytest.mark.liggghts
def test_shrink_wrapped_box_insertions_are_liggghts_bits_live(tmp_path):
    """With ``boundary f f m`` LIGGGHTS measures the region's volume again at every insertion
    (the box changes): the insert-every deck, 16 insertions over 6,000 steps, in both."""
    deck = (OUT / "every" / "in.deck").read_text()
    assert "boundary f f f\n" in deck
    deck = deck.replace("boundary f f f\n", "boundary f f m\n")
    for who in ("epsd3", "liggghts"):
        (tmp_path / who).mkdir()
        (tmp_path / who / "in.deck").write_text(deck)
    subprocess.run([LIGGGHTS, "-in", "in.deck", "-log", "none"], cwd=tmp_path / "liggghts",
                   capture_output=True, timeout=600, check=True)
    run_script(tmp_path / "epsd3" / "in.deck", log=io.StringIO())
    theirs = sorted((tmp_path / "liggghts").glob("dump.*"))
    assert theirs
    for dump in theirs:
        assert (tmp_path / "epsd3" / dump.name).read_bytes() == dump.read_bytes(), dump.name


REGION_DECKS = sorted(p.name for p in (OUT.parent / "regions").glob("insert_*"))


@pytest.mark.parametrize("case", REGION_DECKS)
def test_region_decks_insert_liggghts_file(case, tmp_path):
    """The insertion decks of ``tests/data/regions`` (``overlapcheck no`` into each region
    style, ``all_in`` yes and no; stored by ``tests/make_regions.py``) run end to end: the
    dump is LIGGGHTS' file byte for byte."""
    folder = OUT.parent / "regions" / case
    shutil.copy(folder / "in.case", tmp_path)
    run_script(tmp_path / "in.case", log=io.StringIO())
    expected = gzip.decompress((folder / "insert.dump.gz").read_bytes())
    assert (tmp_path / "insert.dump").read_bytes() == expected


# ---------------------------------------------------------------------------- LIGGGHTS' errors
_BOX = (OUT / "box" / "in.deck").read_text()
_INS = re.search(r"fix ins all insert/pack.*?volumefraction_region 0\.1\n", _BOX, re.S).group(0)
_OK = "seed 32452867 distributiontemplate mix"


def _variant(fix: str) -> str:
    return _BOX.replace(_INS, fix + "\n").replace("run 5250", "run 300")


#: deck variant -> LIGGGHTS' message (its ERROR line without the source tail), None where it
#: stops without printing one (error->one in the constructor), "" where it runs.
VARIANTS = {
    "order": (_variant(f"fix ins all insert/pack {_OK} region fill volumefraction_region 0.1 "
                       "insert_every once"), "Fix insert/pack (id ins): unknown keyword"),
    "seeds": (_variant("fix ins all insert/pack seed 15485863 distributiontemplate mix "
                       "insert_every once region fill volumefraction_region 0.1"), None),
    "nodist": (_variant("fix ins all insert/pack seed 32452867 insert_every once region fill "
                        "volumefraction_region 0.1"),
               "Fix insert/pack (id ins): have to define a 'distributiontemplate'"),
    "nparticles": (_variant(f"fix ins all insert/pack {_OK} nparticles 10 insert_every once "
                            "region fill volumefraction_region 0.1"),
                   "Fix insert/pack (id ins): specifying 'nparticles' or 'mass' not allowed"),
    "targets": (_variant(f"fix ins all insert/pack {_OK} insert_every once region fill "
                         "volumefraction_region 0.1 particles_in_region 10"),
                "Fix insert/pack (id ins): must define exactly one keyword out of "
                "'volumefraction_region', 'particles_in_region', and 'mass_in_region'"),
    "rate_once": (_variant(f"fix ins all insert/rate/region {_OK} nparticles 10 particlerate "
                           "100 insert_every once region fill"),
                  "Fix insert/rate/region (id ins): must not define 'particlerate' or "
                  "'massrate' for 'insert_every' = 0"),
    "vel_words": (_variant(f"fix ins all insert/pack {_OK} vel uniform 0 0 0 insert_every once "
                           "region fill volumefraction_region 0.1"),
                  "Fix insert/pack (id ins): unknown keyword"),
    "start": (_variant(f"fix ins all insert/pack {_OK} start 0 insert_every once region fill "
                       "volumefraction_region 0.1"),
              "Fix insert/pack (id ins): 'start' step can not be before current step"),
    "every": (_variant(f"fix ins all insert/pack {_OK} insert_every -5 region fill "
                       "volumefraction_region 0.1"),
              "Fix insert/pack (id ins): insert_every must be >= 0"),
    "fraction": (_variant(f"fix ins all insert/pack {_OK} insert_every once region fill "
                          "volumefraction_region 1.5"),
                 "Fix insert/pack (id ins): Invalid volumefraction"),
    "no_region": (_variant(f"fix ins all insert/pack {_OK} insert_every once "
                           "volumefraction_region 0.1"),
                  "Fix insert/pack (id ins): must define an insertion region"),
    "type3": (_BOX.replace("atom_type 2 density", "atom_type 3 density"),
              "Please increase the number of atom types in the 'create_box' command to match "
              "the number of atom types you use in the simulation"),
    "not_template": (_BOX.replace("small 0.3 large 0.7", "small 0.3 grav 0.7"),
                     "Fix particledistribution/discrete (id mix): fix is not of type "
                     "particletemplate"),
    "rate_no_rate": (_variant(f"fix ins all insert/rate/region {_OK} nparticles 10 "
                              "insert_every 100 region fill"),
                     "Fix insert/rate/region (id ins): must define either 'massrate' or "
                     "'particlerate'"),
    "rate_some_arg": (_variant(f"fix ins all insert/rate/region {_OK} nparticles 10 "
                               "particlerate 100 insert_every 100 region fill some_arg 3"), ""),
    "rate_unknown": (_variant(f"fix ins all insert/rate/region {_OK} nparticles 10 "
                              "particlerate 100 insert_every 100 region fill foo 3"),
                     "Fix insert/rate/region (id ins): unknown keyword or wrong keyword order"),
    "flag": (_variant(f"fix ins all insert/pack {_OK} overlapcheck maybe insert_every once "
                      "region fill volumefraction_region 0.1"),
             "Illegal fix insert/pack (id ins) command"),
    "quaternion": (_variant(f"fix ins all insert/pack {_OK} orientation constant 1 1 0 0 "
                            "insert_every once region fill volumefraction_region 0.1"),
                   "Fix insert/pack (id ins): quaternion not valid"),
    "outside": (_variant("region big block -0.03 0.03 -0.02 0.02 0.01 0.05 units box\n"
                         f"fix ins all insert/pack {_OK} insert_every once region big "
                         "volumefraction_region 0.1"),
                "Fix insert/pack (id ins): Insertion region extends outside simulation box "
                "and a fixed boundary is used.Please use non-fixed boundaries in this case "
                "only"),
    "ntry": (_variant(f"fix ins all insert/pack {_OK} insert_every once region fill "
                      "volumefraction_region 0.1 ntry_mc 10"),
             "Fix insert/pack (id ins): ntry_mc must be > 1000"),
    "huge": (_variant(f"fix ins all insert/rate/region {_OK} nparticles 1e400 particlerate "
                      "1e300 insert_every 100 region fill"),
             "Fix insert/rate/region (id ins): Particle insertion: Overflow - too many "
             "particles for particle insertion. Please decrease # particles to insert."),
}


@pytest.mark.parametrize("name", list(VARIANTS))
def test_epsd3_run_stops_as_liggghts(name, tmp_path):
    text, message = VARIANTS[name]
    (tmp_path / "in.deck").write_text(text)
    if message == "":
        run_script(tmp_path / "in.deck", log=io.StringIO())
        return
    with pytest.raises(ParseError) as err:
        run_script(tmp_path / "in.deck", log=io.StringIO())
    assert not isinstance(err.value, UnsupportedError)
    expected = message or "Random number generation: It is required that all the random seeds"
    assert expected in str(err.value)


@pytest.mark.parametrize("name", list(VARIANTS))
def test_check_never_contradicts_liggghts(name, tmp_path):
    text, message = VARIANTS[name]
    verdict = check_text(text, folder=tmp_path).verdict
    assert verdict != ("refuse" if message == "" else "accept")


@pytest.mark.parametrize("name", list(DECKS))
def test_check_does_not_refuse_the_decks(name, tmp_path):
    assert check_text((OUT / name / "in.deck").read_text(), folder=tmp_path).verdict != "refuse"


@live
@pytest.mark.liggghts
@pytest.mark.parametrize("name", list(VARIANTS))
@pytest.mark.slow  # a live rerun of what a stored twin checks in the default suite
def test_live_liggghts_stops_as_stored(name, tmp_path):
    text, message = VARIANTS[name]
    (tmp_path / "in.deck").write_text(text)
    done = subprocess.run([LIGGGHTS, "-in", "in.deck", "-log", "log.liggghts"], cwd=tmp_path,
                          capture_output=True, timeout=300)
    assert (done.returncode == 0) == (message == "")
    if message:
        log = (tmp_path / "log.liggghts").read_text(errors="replace")
        assert f"ERROR: {message} (" in log


@pytest.mark.parametrize(("fix", "reason"), [
    (f"fix ins all insert/pack {_OK} set_property p 1 insert_every once region fill "
     "volumefraction_region 0.1", "set_property"),
    (f"fix ins all insert/pack {_OK} compress_tags yes insert_every once region fill "
     "volumefraction_region 0.1", "local"),
])
def test_what_epsd3_does_not_follow_is_refused_with_the_reason(fix, reason, tmp_path):
    (tmp_path / "in.deck").write_text(_variant(fix))
    with pytest.raises(UnsupportedError, match=reason):
        run_script(tmp_path / "in.deck", log=io.StringIO())


# ---------------------------------------------------------------------------- the parts
def _commands(text: str):
    return {c.args[0]: c for c in parse_script(text)}


def test_mass_fractions_become_liggghts_number_fractions():
    """LIGGGHTS prints ``number%=78.048780%`` and ``21.951220%`` for the corpus deck's mix."""
    deck = Path(__file__).parent / "data" / "decks" / "in.insert_pack_bin"
    cmds = _commands(deck.read_text())
    templates = {name: parse_template(cmds[name], "all", regions=(), groups=("all",), fixes=())
                 for name in ("small", "large")}
    dist = parse_distribution(cmds["mix"], "all", templates)
    assert [f"{100.0 * w:f}" for w in dist.weights] == ["78.048780", "21.951220"]
    assert dist.order == (1, 0)  # the larger template first


def test_exact_counts_sum_and_uncorrelated_counts_follow_the_weights():
    cmds = _commands("fix a all particletemplate/sphere 15485863 density constant 1000 radius "
                     "constant 0.001\nfix b all particletemplate/sphere 15485867 density "
                     "constant 1000 radius constant 0.002\nfix d all particledistribution/"
                     "discrete/numberbased 32452843 2 a 0.3 b 0.7\n")
    templates = {n: parse_template(cmds[n], "all", regions=(), groups=("all",), fixes=())
                 for n in "ab"}
    dist = parse_distribution(cmds["d"], "all", templates)
    for n in (0, 1, 7, 10, 33):
        spheres = dist.randomize_list(n, exact=True)
        assert len(spheres) == n
        count_b = sum(t.fix_id == "b" for t in spheres)
        assert abs(count_b - 0.7 * n) < 1.0  # the truncated count or one more
        assert spheres == sorted(spheres, key=lambda t: -t.radius)  # largest first
    # uncorrelated: each count rounded by a uniform draw, so its mean is n w exactly; over
    # 4000 insertions of 10 the mean count of b has a standard error below 0.46 / sqrt(4000)
    # = 0.0073 (a rounding draw has variance <= 1/4), and 5 standard errors bound it
    counts = [sum(t.fix_id == "b" for t in dist.randomize_list(10, exact=False))
              for _ in range(4000)]
    assert abs(np.mean(counts) - 7.0) < 5 * 0.5 / np.sqrt(4000)


def test_overlap_list_is_brute_force_within_the_stencil():
    rng = np.random.default_rng(7)
    maxrad = 0.002
    near = RegionNeighborList(np.zeros(3), np.full(3, 0.05), maxrad)
    x = rng.uniform(0.0, 0.05, (3, 300))
    r = rng.uniform(0.0005, maxrad, 300)
    near.insert(x, r)
    for _ in range(500):
        c, rc = rng.uniform(0.0, 0.05, 3), float(rng.uniform(0.0005, maxrad))
        d = x - c[:, None]
        brute = bool(np.any(d[0] * d[0] + d[1] * d[1] + d[2] * d[2] <= (rc + r) ** 2))
        assert near.has_overlap(c, rc) == brute


def test_overlap_list_misses_what_liggghts_misses():
    """A sphere beyond the 27 bins of the candidate is not seen, even if it overlaps: bins
    are ~4 insertion radii wide, so only spheres larger than ~3 of them can be missed."""
    near = RegionNeighborList(np.zeros(3), np.full(3, 0.1), 0.001)
    near.insert(np.array([[0.05], [0.05], [0.05]]), np.array([0.02]))
    assert not near.has_overlap(np.array([0.05, 0.05, 0.035]), 0.001)  # 15 mm: 4 bins away
    assert near.has_overlap(np.array([0.05, 0.05, 0.0475]), 0.001)  # the next bin


class _AddAt:
    """A pre_exchange fix that adds one particle at ``step``."""

    hook = "pre_exchange"

    def __init__(self, step: int, new: Particles) -> None:
        self.next_reneighbor, self.new, self.calls = step, new, 0

    def setup(self, sim: Simulation) -> None:
        self.calls += 1

    def pre_exchange(self, sim: Simulation) -> None:
        if sim.step_count + 1 == self.next_reneighbor:
            sim.add_particles(self.new)
            self.next_reneighbor = 0


def _registry() -> PropertyRegistry:
    reg = PropertyRegistry(ntypes=1)
    reg.set("youngsModulus", "peratomtype", [5e6])
    reg.set("poissonsRatio", "peratomtype", [0.3])
    reg.set("coefficientRestitution", "peratomtypepair", [0.5], n_cols=1)
    reg.set("coefficientFriction", "peratomtypepair", [0.5], n_cols=1)
    return reg


def test_added_particles_take_only_the_forces_and_final_half_kick_of_their_step():
    old = Particles.spheres(np.array([[0.0], [0.0], [0.002]]), 0.002, density=2500.0)
    new = Particles.spheres(np.array([[0.03], [0.0], [0.02]]), 0.001, density=2500.0,
                            v=np.array([[0.0], [0.0], [-0.1]]), id=[2])
    add = _AddAt(3, new)
    wall = PlaneWall("zplane", 0.0, 1)
    sim = Simulation(old, _registry(), ContactModel("hertz", "history", None), dt=1e-5,
                     fixes=[Gravity((0.0, 0.0, -9.81)), wall, add])
    sim.setup()
    assert add.calls == 1
    sim.step()
    hist = sim.wall_history[id(wall)].copy()
    builds = sim.pairs.builds
    sim.step()
    sim.step()  # step 3: the particle appears after the drift
    p = sim.particles
    assert p.n == 2 and p.id.tolist() == [1, 2] and sim.pairs.builds == builds + 1
    np.testing.assert_array_equal(p.x[:, 1], [0.03, 0.0, 0.02])  # not drifted in its step
    dtfm = 0.5 * 1e-5 / p.mass[1]
    assert p.v[2, 1] == -0.1 + dtfm * (p.mass[1] * -9.81)  # v_ins and the final half-kick
    assert sim.wall_history[id(wall)].shape == (hist.shape[0], 2)
    rebuilt = PlaneWall("zplane", 0.0, 1)
    sim.set_fixes([Gravity((0.0, 0.0, -9.81)), rebuilt], integrate=[0, 1])
    assert id(rebuilt) in sim.wall_history
    sim.step()
    assert p.x[2, 1] < 0.02  # integrated from now on
    with pytest.raises(Exception, match="keep the 1 walls"):
        sim.set_fixes([Gravity((0.0, 0.0, -9.81))])


def test_int_cast_is_x86_truncation():
    assert [int_cast(v) for v in (2.9, -2.9, 2147483647.5, -2147483648.5)] == \
        [2, -2, 2147483647, -2147483648]
    assert {int_cast(v) for v in (2147483648.0, -2147483649.0, float("inf"),
                                  float("nan"))} == {-2147483648}
