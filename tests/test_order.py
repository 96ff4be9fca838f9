"""LIGGGHTS' local atom order, neighbor order and summation order (issue 10, item 5).

A particle with three or more contacts has LIGGGHTS' force bits only if its contributions
are added in LIGGGHTS' order. The 400-sphere reference pile and the 9,513-sphere bed are
compared bit for bit with LIGGGHTS' dumps (``tests/make_order_data.py`` wrote them); the
order itself is checked against a line-by-line transliteration of LIGGGHTS' binning and
neighbor loop (``Neighbor::bin_atoms``, ``granular_bin_no_newton``), its sort
(``Atom::sort``) and its deletion rule (``Comm::exchange``).
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from epsd3.dem.neighbors import NeighborSettings, PairList, find_pairs, liggghts_order
from epsd3.dem.ordering import LocalOrder, NeighborBins, SortSettings, neighbor_cutoff
from epsd3.liggghts.script import run_script
from epsd3.testing.reference_case import reference
from make_order_data import (
    BED,
    BED_STEPS,
    COLUMNS,
    OUT,
    bed_deck,
    deck_text,
    local_deck,
    read_dump,
)

LIGGGHTS = shutil.which("liggghts")
#: The shipped reference case (a copy of ``../shared/reference/pile_small_epsd3``).
PILE_CASE = reference("pile_small_epsd3")


def _run(tmp_path: Path, deck: str, name: str, files: list[Path], dump: str
         ) -> tuple[np.ndarray, np.ndarray]:
    for f in files:
        shutil.copy(f, tmp_path)
    (tmp_path / name).write_text(deck)
    with open(tmp_path / "log.txt", "w") as log:
        run_script(tmp_path / name, log=log)
    return read_dump(tmp_path / dump)


def test_pile_is_liggghts_bits_well_past_the_first_three_contact_particle(
        tmp_path: Path) -> None:
    """6000 steps of the pile from its exact initial state: every dumped number equal."""
    with np.load(OUT / "pile_order.npz") as ref:
        step, frames = ref["step"], ref["frames"]
    got_step, got = _run(tmp_path, deck_text(), "in.pile_order", [OUT / "pile.data"],
                         "pile.dump")
    assert np.array_equal(got_step, step)
    for k, s in enumerate(step):  # bit for bit: the sums are LIGGGHTS' own
        assert np.array_equal(got[k], frames[k]), f"step {s}"


def test_unsorted_dumps_list_rows_in_liggghts_order(tmp_path: Path) -> None:
    """``dump local`` of ``compute pair/gran/local`` (pair order, i first in the local order)
    and ``dump custom`` without ``sort`` (local order): LIGGGHTS' files, byte for byte."""
    _run(tmp_path, local_deck(), "in.pile_local", [OUT / "pile.data"], "pile.dump")
    for name in ("pile_local.dump", "pile_unsorted.dump"):
        assert (tmp_path / name).read_text() == (OUT / name).read_text(), name


@pytest.mark.slow
def test_pile_whole_run_is_liggghts_bits(tmp_path: Path) -> None:
    """All 60,000 steps of the reference pile: the final state of LIGGGHTS' own run."""
    text = deck_text(steps=60_000, every=60_000)
    _, got = _run(tmp_path, text, "in.pile_order", [OUT / "pile.data"], "pile.dump")
    final = PILE_CASE.outputs["final"]
    order = np.argsort(final["id"])
    want = np.stack([final[c][order] for c in COLUMNS], axis=1)
    assert np.array_equal(got[-1], want)


@pytest.mark.slow
def test_pile_from_its_own_deck_is_liggghts_bits(tmp_path: Path) -> None:
    """The reference deck itself: ``create_atoms`` on a lattice, ``random()`` diameters,
    ``displace_atoms random``, ``run 0`` and ``run 60000``; LIGGGHTS' final.csv, every bit."""
    deck = PILE_CASE.deck_path
    shutil.copy(deck, tmp_path)
    with open(tmp_path / "log.txt", "w") as log:
        run_script(tmp_path / deck.name, log=log)
    text = (tmp_path / "final.dump").read_text()  # steps 0 and 60000: the last frame
    got = np.loadtxt(text[text.rindex("ITEM: ATOMS"):].splitlines()[1:], ndmin=2)
    final = PILE_CASE.outputs["final"].columns
    assert list(final) == ["id", "type", "radius", "mass", "x", "y", "z", "vx", "vy", "vz",
                           "omegax", "omegay", "omegaz", "fx", "fy", "fz", "tqx", "tqy", "tqz",
                           "c_cat"]
    assert np.array_equal(got, np.stack(list(final.values()), axis=1)[np.argsort(final["id"])])


@pytest.mark.slow
def test_bed_1000_steps_is_liggghts_bits(tmp_path: Path) -> None:
    """The 9,513-sphere bed of ``benchmarks/bed``, 1000 steps: LIGGGHTS' final dump."""
    with np.load(OUT / "bed_order.npz") as ref:
        want = ref["frames"][-1]
    step, got = _run(tmp_path, bed_deck(), "in.bench_bed", [BED / "bed10k.data"],
                     "bed.dump")
    assert step[-1] == BED_STEPS
    assert np.array_equal(got[-1], want)


@pytest.mark.liggghts
@pytest.mark.skipif(LIGGGHTS is None, reason="liggghts is not on PATH")
@pytest.mark.parametrize("sort", ["atom_modify sort 100 0.003", "atom_modify sort 0 0"])
def test_atom_modify_sort_live(tmp_path: Path, sort: str) -> None:
    """``atom_modify sort N binsize`` (and off): the pile's first 600 steps, both programs."""
    deck = deck_text(steps=600, every=300).replace("units si\n", f"units si\n{sort}\n")
    ours = tmp_path / "epsd3"
    ours.mkdir()
    got_step, got = _run(ours, deck, "in.pile_order", [OUT / "pile.data"], "pile.dump")
    theirs = tmp_path / "liggghts"
    theirs.mkdir()
    shutil.copy(OUT / "pile.data", theirs)
    (theirs / "in.pile_order").write_text(deck)
    subprocess.run([LIGGGHTS, "-in", "in.pile_order", "-log", "none"], cwd=theirs,
                   check=True, capture_output=True)
    step, want = read_dump(theirs / "pile.dump")
    assert np.array_equal(got_step, step)
    assert np.array_equal(got, want)


# ----------------------------------------------------------------------------- the rules
def _liggghts_neighbor_loop(x: np.ndarray, radius: np.ndarray, skin: float,
                            local: np.ndarray, bins: NeighborBins, cut: float
                            ) -> list[tuple[int, int]]:
    """``bin_atoms`` + ``stencil_half_bin_3d_no_newton`` + ``granular_bin_no_newton``,
    line by line, on atoms stored in the local order ``local`` (creation indices)."""
    n = local.size
    xl = x[:, local]
    cell = bins.coord2bin(xl)
    lo_cell = cell.min(axis=1) - 3
    span = cell.max(axis=1) + 4 - lo_cell
    flat = lambda c: ((c[2] - lo_cell[2]) * span[1] + (c[1] - lo_cell[1])) * span[0] + (  # noqa: E731
        c[0] - lo_cell[0])
    binhead = {}
    nxt = [-1] * n
    for i in range(n - 1, -1, -1):  # reverse, so that each bin lists atoms in order
        b = int(flat(cell[:, i]))
        nxt[i] = binhead.get(b, -1)
        binhead[b] = i
    size = 1.0 / bins.bininv
    s = [int(cut * bins.bininv[d]) + (int(cut * bins.bininv[d]) * size[d] < cut)
         for d in range(3)]

    def dist(i: int, j: int, k: int) -> float:
        d = [(v - 1) * size[a] if v > 0 else 0.0 if v == 0 else (v + 1) * size[a]
             for a, v in enumerate((i, j, k))]
        return d[0] * d[0] + d[1] * d[1] + d[2] * d[2]

    stencil = [(i, j, k) for k in range(-s[2], s[2] + 1) for j in range(-s[1], s[1] + 1)
               for i in range(-s[0], s[0] + 1) if dist(i, j, k) < cut * cut]
    out = []
    for i in range(n):
        for off in stencil:
            j = binhead.get(int(flat(cell[:, i] + np.array(off))), -1)
            while j >= 0:
                if j > i:
                    d = xl[:, i] - xl[:, j]
                    rsq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
                    c = radius[local[i]] + radius[local[j]] + skin
                    if rsq <= c * c:
                        out.append((int(local[i]), int(local[j])))
                j = nxt[j]
    return out


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_pair_order_is_liggghts_neighbor_loop(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n, skin = 300, 0.0005
    lo, hi = np.zeros(3), np.array([0.03, 0.02, 0.025])
    x = rng.uniform(lo[:, None] + 0.001, hi[:, None] - 0.001, (3, n))
    radius = rng.uniform(0.0008, 0.0015, n)
    order = LocalOrder(n, SortSettings(1000, 0.0))
    cut = neighbor_cutoff(float(radius.max()), skin)
    order.sort_atoms(x, lo, hi, cut, 0)
    order.index = order.index[rng.permutation(n)]  # any local order, e.g. after deletions
    bins = NeighborBins.of(lo, hi, cut)
    i, j = liggghts_order(*find_pairs(x, radius, skin), x, order, bins)
    want = _liggghts_neighbor_loop(x, radius, skin, order.index, bins, cut)
    assert len(want) > n  # a dense scene: the order matters
    assert list(zip(i.tolist(), j.tolist(), strict=True)) == want


def test_sort_is_stable_by_bin_and_waits_for_the_next_multiple() -> None:
    x = np.array([[0.9, 0.1, 0.15, 0.6], [0.1] * 4, [0.1] * 4])
    order = LocalOrder(4, SortSettings(1000, 0.5))
    order.sort_atoms(x, np.zeros(3), np.ones(3), 1.0, 2500)
    assert order.index.tolist() == [1, 2, 0, 3]  # bins 1 | 0 | 0 | 1, stable in each bin
    assert order.next_sort == 3000 and not order.sort_due(2999) and order.sort_due(3000)
    off = LocalOrder(4, SortSettings(0, 0.0))
    off.sort_atoms(x, np.zeros(3), np.ones(3), 1.0, 0)
    assert off.index.tolist() == [0, 1, 2, 3] and not off.sort_due(10**9)


def test_deleted_atoms_are_replaced_by_the_last_local_atom() -> None:
    order = LocalOrder(6)
    order.index = np.array([5, 0, 3, 1, 4, 2])
    gone_x = np.array([False, False, False, True, False, True])  # atoms 3 and 5
    gone_y = np.array([True, False, False, False, False, False])  # atom 0
    new = order.delete(gone_x, gone_y)
    # pass x: [5,0,3,1,4,2] -> slot 0 <- 2: [2,0,3,1,4] -> slot 2 <- 4: [2,0,4,1]
    # pass y: slot 1 <- 1: [2,1,4]; renumbered in creation order 1,2,4 -> 0,1,2
    assert new.tolist() == [-1, 0, 1, -1, 2, -1]
    assert order.index.tolist() == [1, 0, 2] and order.n == 3
    order.append(2)
    assert order.index.tolist() == [1, 0, 2, 3, 4]


def test_a_pair_turned_round_by_a_sort_gets_its_history_negated() -> None:
    x = np.array([[0.0, 0.0199], [0.0] * 2, [0.0] * 2])
    r = np.full(2, 0.01)
    order = LocalOrder(2)
    pl = PairList(NeighborSettings(skin=0.005), history_width=6)
    pl.build(x, r, order)
    pl.history[:] = np.arange(1.0, 7.0)[:, None]
    pl.flag[:] = True
    order.index = np.array([1, 0])  # a sort put atom 1 first
    pl.build(x, r, order)
    assert (pl.i[0], pl.j[0]) == (1, 0)
    assert np.array_equal(pl.history[:, 0], -np.arange(1.0, 7.0))
    pl.flag[:] = False
    pl.history[:] = 0.0
    order.index = np.array([0, 1])
    pl.build(x, r, order)  # a pair without contact since the build starts afresh: +0.0
    assert not np.signbit(pl.history).any()
