"""LIGGGHTS' commands that draw random numbers at setup, as ``epsd3 run`` runs them (issue 10).

Differential against LIGGGHTS 3.8.0, byte for byte (``%.17g`` round-trips a double, so an equal
file is equal bits):

- the setup of the 400-sphere reference pile (``epsd3.testing.reference("pile_small_epsd3")``: an
  atom-style ``random()`` diameter, ``displace_atoms random``) against its ``initial.csv``;
- the decks of ``tests/make_random_commands.py`` (``set type/fraction``, ``delete_atoms`` in
  all four styles, ``displace_atoms`` in all four, ``create_atoms random``, ``velocity set``
  from random variables, ``ramp``, ``zero``; the setup of ``benchmarks/bed``) against the
  dumps stored in ``tests/data/random_commands``, and live when ``liggghts`` is on PATH.

Then what epsd3 refuses rather than guess, the order ``delete_atoms`` leaves, and ``epsd3
check`` on these decks and on the hand-written decks that use them.
"""

from __future__ import annotations

import gzip
import io
import shutil
from pathlib import Path

import numpy as np
import pytest

import make_random_commands as mrc
from epsd3.analysis.check import check_script
from epsd3.dem.ordering import LocalOrder
from epsd3.errors import UnsupportedError
from epsd3.liggghts.formula import FormulaError
from epsd3.liggghts.script import run_script
from epsd3.liggghts.variables import Variables
from epsd3.testing.reference_case import reference

DATA = Path(__file__).parent / "data"
PILE = reference("pile_small_epsd3")
LIGGGHTS = shutil.which("liggghts")


def run_deck(tmp_path: Path, text: str, name: str = "in.deck") -> Path:
    (tmp_path / name).write_text(text)
    run_script(tmp_path / name, log=io.StringIO())
    return tmp_path


def pile_setup() -> str:
    """The reference pile's deck up to its ``run 0`` (the initial dump)."""
    return PILE.deck.split("\nrun 0\n")[0] + "\nrun 0\n"


def test_pile_setup_is_initial_csv_bit_for_bit(tmp_path: Path) -> None:
    run_deck(tmp_path, pile_setup())
    rows = (tmp_path / "initial.dump").read_text().split("ITEM: ATOMS")[1].splitlines()[1:]
    got = np.array([[float(w) for w in row.split()] for row in rows])
    want = np.stack(list(PILE.outputs["initial"].columns.values()), axis=1)
    assert got.shape == want.shape == (400, 13)
    assert np.array_equal(got, want)  # ids, types, radii, masses, positions, zero velocities


@pytest.mark.parametrize("case", sorted(mrc.CASES))
def test_dump_is_liggghts_byte_for_byte(case: str, tmp_path: Path) -> None:
    deck, dump = mrc.CASES[case]
    assert (DATA / "random_commands" / case / f"in.{case}").read_text() == deck
    run_deck(tmp_path, deck, f"in.{case}")
    with gzip.open(DATA / "random_commands" / case / f"{dump}.gz", "rt") as f:
        want = f.read()
    assert (tmp_path / dump).read_text() == want


@pytest.mark.liggghts
@pytest.mark.skipif(LIGGGHTS is None, reason="the liggghts 3.8.0 binary is not on PATH")
@pytest.mark.parametrize("case", sorted(mrc.CASES))
def test_dump_is_liggghts_byte_for_byte_live(case: str, tmp_path: Path) -> None:
    live = tmp_path / "liggghts"
    live.mkdir()
    want = mrc.run_liggghts(case, live)
    deck, dump = mrc.CASES[case]
    assert (run_deck(tmp_path, deck, f"in.{case}") / dump).read_text() == want


def test_atoms_deck_rows_are_liggghts_local_order() -> None:
    """With ``atom_modify sort 0`` and no ``dump_modify sort`` the rows are LIGGGHTS' local
    order, which the last ``delete_atoms`` (compress yes) numbered 1, 2, ...; the atoms
    created last (type 3, on top) are not all at the end: deletions moved them forward."""
    with gzip.open(DATA / "random_commands" / "atoms" / "atoms.dump.gz", "rt") as f:
        rows = [row.split() for row in f.read().split("ITEM: ATOMS")[1].splitlines()[1:]]
    assert [int(r[0]) for r in rows] == list(range(1, 8854))
    types = [int(r[1]) for r in rows]
    assert 3 in types[:200]  # a created atom filled an early slot


def test_fill_from_last_is_liggghts_deletion_order() -> None:
    # atoms 0..6, delete 1, 2 and 6: slot 1 gets 6 (deleted, so looked at again), then 5;
    # slot 2 gets 4 -> kept in the order 0 5 4 3
    doomed = np.array([False, True, True, False, False, False, True])

    def kept(flags: np.ndarray) -> list[int]:  # old creation indices, in the new local order
        order = LocalOrder(flags.size)
        order.delete(flags)
        return np.flatnonzero(~flags)[order.index].tolist()

    assert kept(doomed) == [0, 5, 4, 3]
    assert kept(np.zeros(3, bool)) == [0, 1, 2]
    assert kept(np.ones(3, bool)) == []


BOX = mrc._HEAD.format(sort="") + """\
lattice sc 0.01 origin 0.5 0.5 0.5
region fill block 0.0 0.1 0.0 0.1 0.0 0.02 units box
create_atoms 1 region fill
set group all diameter 0.004 density 2500
"""


@pytest.mark.parametrize(("extra", "reason"), [
    ("variable d atom 0.002+0.001*(random(0,1,10007)+random(0,1,10007))\n"
     "set group all diameter v_d\n", "drawing twice for one atom"),
    ("variable u atom normal(0,1,10007)\ndump d all custom 1 u.dump id v_u\nrun 1\n",
     "epsd3 follows that order between runs"),
    ("delete_atoms overlap 0.01 all all\n", "depends on its per-type cutoffs"),
])
def test_what_epsd3_refuses_rather_than_guess(tmp_path: Path, extra: str, reason: str) -> None:
    with pytest.raises(UnsupportedError, match=reason):
        run_deck(tmp_path, BOX + extra)


def test_delete_after_a_run_keeps_ids_with_compress_no(tmp_path: Path) -> None:
    text = BOX + ("run 0\nregion low block INF INF INF INF INF 0.01 units box\n"
                  "delete_atoms region low compress no\n"
                  "dump d all custom 1 d.dump id z\ndump_modify d sort id\nrun 0\n")
    ids = np.loadtxt(run_deck(tmp_path, text) / "d.dump", skiprows=9)[:, 0]
    assert ids.tolist() == list(range(101, 201))  # the upper layer, IDs unchanged


def test_equal_style_random_draws_at_every_evaluation_from_one_generator() -> None:
    store = Variables()
    store.define("a", "equal", "random(0,1,32452843)")
    store.define("b", "equal", "normal(0,1,49979687)")  # the shared generator: seed ignored
    ctx = type("Ctx", (), {"keyword": lambda self, n: 0.0})()
    values = [store.evaluate("a", ctx) for _ in range(4)]
    # LIGGGHTS' own print of these four draws (tests/test_random_numbers.py, %.15g)
    assert " ".join(f"{v:.15g}" for v in values) == (
        "0.106417179107666 0.962785542011261 0.726776421070099 0.00769221782684326")
    with store.memoized():  # no memo where a formula draws: LIGGGHTS draws again
        assert store.evaluate("b", ctx) != store.evaluate("b", ctx)
    with pytest.raises(FormulaError, match="Invalid seed for Marsaglia"):
        Variables().compute_equal("random(0,1,900000011)", ctx)


@pytest.mark.parametrize("case", sorted(mrc.CASES))
def test_check_follows_the_decks(case: str, tmp_path: Path) -> None:
    deck, _ = mrc.CASES[case]
    (tmp_path / f"in.{case}").write_text(deck)
    report = check_script(tmp_path / f"in.{case}")
    if case == "atoms":  # whether LIGGGHTS' init at delete_atoms overlap stops is not modelled
        assert report.verdict == "cannot tell" and len(report.cannot_tell) == 1
        assert "delete_atoms" in report.cannot_tell[0]
    else:
        assert report.verdict == "accept", report.render()


@pytest.mark.parametrize("deck", ["two_types_fraction", "tilted_gravity", "read_data_pair"])
def test_hand_written_decks_run_and_check_accepts(deck: str, tmp_path: Path) -> None:
    for path in (DATA / "decks").iterdir():
        shutil.copy(path, tmp_path / path.name)
    result = run_script(tmp_path / f"in.{deck}", log=io.StringIO())
    assert result.runs and result.simulation is not None
    assert check_script(tmp_path / f"in.{deck}").verdict == "accept"  # LIGGGHTS runs them


def test_draws_after_skipped_steps_are_cannot_tell_for_check(tmp_path: Path) -> None:
    """The equal-style generator goes on across a run: ``epsd3 run`` prints LIGGGHTS' value,
    while ``epsd3 check``, which does not step the run, cannot tell what it would draw."""
    deck, _ = mrc.CASES["velocity"]
    text = deck.replace("\nrun 0\n", '\nrun 100\nvariable q equal random(0,1,10007)\n'
                        'print "Q ${q}"\n')
    (tmp_path / "in.q").write_text(text)
    log = io.StringIO()
    run_script(tmp_path / "in.q", log=log)
    assert "Q 0.711863160133362\n" in log.getvalue()  # LIGGGHTS 3.8.0 printed this line
    report = check_script(tmp_path / "in.q")
    assert report.verdict == "cannot tell" and "random()" in report.cannot_tell[0]


def test_displace_remaps_into_a_periodic_box(tmp_path: Path) -> None:
    """A 2D box, periodic in z: z = 0.015 beyond hi = 0.01 comes back one period down, with
    LIGGGHTS' bits (its dump of this deck: -0.005000000000000001)."""
    text = (mrc._HEAD.format(sort="").replace("units si\n", "units si\ndimension 2\n")
            .replace("boundary f f f", "boundary f f p").replace("0.0 0.1 units box\ncreate",
                                                                 "-0.01 0.01 units box\ncreate")
            + "create_atoms 1 single 0.05 0.05 0 units box\nset group all diameter 0.004\n"
            "fix e2 all enforce2d\ndisplace_atoms all move 0 0 0.015\n"
            'dump d all custom 1 p.dump id z\ndump_modify d format "%d %.17g"\nrun 0\n')
    rows = (run_deck(tmp_path, text) / "p.dump").read_text().splitlines()
    assert rows[-1].split() == ["1", "-0.005000000000000001"]
    with pytest.raises(UnsupportedError, match="million box lengths"):
        run_deck(tmp_path, text.replace("0 0 0.015", "0 0 1e400"))
