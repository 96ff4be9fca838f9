"""Pair search and the LIGGGHTS pair-history lifetime (spec 6.1)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from epsd3.dem.domain import Domain
from epsd3.dem.model import ContactModel
from epsd3.dem.neighbors import NeighborSettings, PairList, brute_force_pairs, find_pairs
from epsd3.dem.ordering import LocalOrder, SortSettings
from epsd3.dem.particles import Particles
from epsd3.dem.simulation import Simulation
from epsd3.errors import InputError
from epsd3.material.properties import PropertyRegistry
from scene_bed import DECK


@given(arrays(np.float64, (3, 40), elements=st.floats(0, 0.1)),
       arrays(np.float64, 40, elements=st.floats(0.001, 0.01)), st.floats(0, 0.01))
def test_kdtree_search_equals_brute_force(x: np.ndarray, r: np.ndarray, skin: float) -> None:
    i, j = find_pairs(x, r, skin)
    bi, bj = brute_force_pairs(x, r, skin)
    assert np.array_equal(i, bi) and np.array_equal(j, bj)


def _two(gap: float) -> tuple[np.ndarray, np.ndarray]:
    return np.array([[0.0, 0.02 + gap], [0.0, 0.0], [0.0, 0.0]]), np.array([0.01, 0.01])


def test_history_survives_separation_until_a_rebuild_finds_the_pair_apart() -> None:
    pl = PairList(NeighborSettings(skin=0.005), history_width=6)
    x, r = _two(-1e-4)  # touching
    pl.build(x, r)
    pl.history[:] = 1.0
    x_apart, _ = _two(1e-3)  # apart but still listed (within the skin)
    pl.build(x, r)  # a rebuild while touching keeps the history
    assert np.all(pl.history == 1.0)
    pl.build(x_apart, r)  # a rebuild while apart drops it
    assert pl.i.size == 1 and np.all(pl.history == 0.0)


def test_contact_distance_factor_keeps_history_of_near_pairs() -> None:
    pl = PairList(NeighborSettings(skin=0.005, contact_distance_factor=1.1), history_width=3)
    x, r = _two(-1e-4)
    pl.build(x, r)
    pl.history[:] = 2.0
    near, _ = _two(1e-3)  # r = 0.021 < 1.1 * 0.02
    pl.build(near, r)
    assert np.all(pl.history == 2.0)


def test_rebuild_decision_follows_delay_every_and_half_skin() -> None:
    s = NeighborSettings(skin=0.002, delay=2, every=2)
    pl = PairList(s, history_width=0)
    x, r = _two(0.0)
    pl.build(x, r)
    moved = x + np.array([[0.0011], [0.0], [0.0]])  # more than skin/2 = 0.001
    assert [pl.decide(moved) for _ in range(4)] == [False, True, False, True]
    pl2 = PairList(NeighborSettings(skin=0.002), history_width=0)
    pl2.build(x, r)
    assert not pl2.decide(x + 0.0009 / np.sqrt(3))  # moved less than half the skin


def test_reset_on_separation_is_the_named_deviation() -> None:
    """Two spheres touch, separate within the skin, and touch again: LIGGGHTS keeps
    their shear and rolling history across the gap, ``reset_on_separation`` does not."""
    def history_after_separation(reset: bool) -> np.ndarray:
        p = Particles.spheres([[0.0, 0.0199], [0.0, 0.0], [0.0, 0.0]], 0.01, density=2500.0,
                              v=[[0.0, 0.02], [0.0, 0.01], [0.0, 0.0]],
                              omega=[[0.0, 0.0], [0.0, 0.0], [3.0, 0.0]])
        sim = Simulation(p, PropertyRegistry.from_liggghts(DECK), ContactModel(), dt=1e-5,
                         neighbor=NeighborSettings(skin=0.01, reset_on_separation=reset))
        sim.run(0)
        for _ in range(3000):
            sim.step()
        d = sim.particles.x[:, 1] - sim.particles.x[:, 0]
        assert np.sqrt(d @ d) > 0.02 and sim.pairs.i.size == 1  # apart, still listed
        return sim.pairs.history

    assert np.abs(history_after_separation(False)).max() > 0.0
    assert np.array_equal(history_after_separation(True), np.zeros((6, 1)))


def test_nsq_lists_the_pairs_as_one_bin_in_a_box() -> None:
    # granular_nsq_no_newton: every atom after i in the local order, whatever the bins;
    # a simulation without a domain (one bin, never sorted) lists them the same way, bin
    # style does not (the box's atoms not sorted either: atom_modify sort 0 0)
    rng = np.random.default_rng(3)
    x = rng.uniform(0.0, 0.02, (3, 60))
    reg = PropertyRegistry.from_liggghts(DECK)

    def pairs(style: str | None) -> np.ndarray:
        p = Particles.spheres(x, 0.002, density=2500.0)
        domain = None if style is None else Domain.create(np.zeros(3), np.full(3, 0.02))
        sim = Simulation(p, reg, ContactModel(), dt=1e-6, domain=domain,
                         neighbor=NeighborSettings(skin=0.001, style=style or "bin"),
                         order=LocalOrder(60, SortSettings(every=0)))
        sim.setup()
        return np.stack([sim.pairs.i, sim.pairs.j])

    open_space = pairs(None)
    assert open_space.shape[1] > 50
    assert np.array_equal(pairs("nsq"), open_space)
    assert not np.array_equal(pairs("bin"), open_space)
    with pytest.raises(InputError, match="`style` must be 'bin' or 'nsq'"):
        NeighborSettings(style="multi")
