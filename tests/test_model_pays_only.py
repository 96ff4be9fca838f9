"""A scene pays only for what it uses, and the shortcuts change no result.

``epsd3.dem.model`` skips the epsd3 kernel for contacts of type pairs with ``rmu = 0`` and
runs it without its dashpot when every ``eta_r`` is 0. Each shortcut is compared here
with the full evaluation forced on the same scene (every contact through the kernel,
with the dashpot), step by step, by value (``assert_array_equal``: the skipped
arithmetic can only change the sign of a zero).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.scene_bed import DECK, bed

from epsd3.dem.model import MaterialTables
from epsd3.laws.rolling import epsd3
from epsd3.material.properties import PropertyRegistry


def _deck(rmu: str, eta: str) -> str:
    lines = DECK.splitlines()
    return "\n".join(
        f"fix m5 all property/global coefficientRollingFriction peratomtypepair 2 {rmu}"
        if "RollingFriction" in line else
        f"fix m6 all property/global coefficientRollingViscousDamping peratomtypepair 2 {eta}"
        if "RollingViscous" in line else line for line in lines)


def _run(rmu: str, eta: str, steps: int = 150, *, full: bool,
         monkeypatch: pytest.MonkeyPatch) -> np.ndarray:
    with monkeypatch.context() as mp:
        if full:  # the evaluation without shortcuts
            mp.setattr(MaterialTables, "rolling_pairs", property(lambda self: "all"))
            mp.setattr(MaterialTables, "damped", property(lambda self: True))
        sim = bed(4, seed=11)
        reg = PropertyRegistry.from_liggghts(_deck(rmu, eta))
        sim.tables = MaterialTables.from_registry(reg, sim.model)
        sim.run(steps, record_every=steps)
        p = sim.particles
        state = np.concatenate([p.x, p.v, p.omega, p.force, p.torque], axis=1)
        assert sim.pairs.i.size  # the scene has pair contacts to compare
        return np.concatenate([state.ravel(), sim.pairs.history.ravel(),
                               *(h.ravel() for h in sim.wall_history.values())])


@pytest.mark.parametrize(("rmu", "eta", "which", "damped"), [
    ("0.1 0.0 0.0 0.3", "0.3 0.5 0.5 0.2", "some", True),   # type pair 1-2 has no rolling
    ("0.0 0.0 0.0 0.0", "0.3 0.5 0.5 0.2", "none", True),   # rolling model, rmu 0 everywhere
    ("0.1 0.2 0.2 0.3", "0.0 0.0 0.0 0.0", "all", False),   # no dashpot anywhere
])
def test_shortcuts_change_nothing(rmu: str, eta: str, which: str, damped: bool,
                                  monkeypatch: pytest.MonkeyPatch) -> None:
    reg = PropertyRegistry.from_liggghts(_deck(rmu, eta))
    tables = MaterialTables.from_registry(reg, bed(2).model)
    assert (tables.rolling_pairs, tables.damped) == (which, damped)
    fast = _run(rmu, eta, full=False, monkeypatch=monkeypatch)
    slow = _run(rmu, eta, full=True, monkeypatch=monkeypatch)
    np.testing.assert_array_equal(fast, slow)




@settings(max_examples=60, deadline=None)
@given(st.integers(1, 40), st.integers(0, 2**31 - 1), st.booleans(), st.booleans())
def test_kernel_without_dashpot_equals_eta_zero(m: int, seed: int, torsion: bool,
                                                update: bool) -> None:
    rng = np.random.default_rng(seed)
    en = rng.normal(size=(3, m))
    en /= np.sqrt((en * en).sum(axis=0))
    args = (rng.normal(0, 10, (3, m)), en, rng.normal(0, 1e-3, (3, m)),
            rng.uniform(1e2, 1e5, m), rng.normal(0, 5, m), rng.uniform(1e-3, 1e-2, m),
            rng.uniform(1e-8, 1e-5, m), rng.uniform(0, 0.5, m))
    kw = dict(k_fac=2.25, dt=1e-5, torsion_torque=torsion, update_history=update)
    with_zero = epsd3(*args, np.zeros(m), **kw)
    without = epsd3(*args, None, **kw)
    for a, b in zip(with_zero, without, strict=True):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("rmu", ["0.0 0.0 0.0 0.0", "0.1 0.0 0.0 0.3"])
def test_history_carried_into_rmu_zero(rmu: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """A run with rolling friction, then one where (some) rmu became 0 (a script may
    redefine the table between runs): the stored torques of those pairs go to zero
    exactly as the kernel would take them there."""

    def two_runs(full: bool) -> np.ndarray:
        with monkeypatch.context() as mp:
            if full:
                mp.setattr(MaterialTables, "rolling_pairs", property(lambda self: "all"))
            sim = bed(4, seed=5)  # 4 per row: pairs of types 1-1, 1-2 and 2-2
            sim.run(120, record_every=120)
            rows = sim.model.rolling_slice
            assert np.abs(sim.pairs.history[rows]).max() > 0  # something to carry over
            reg = PropertyRegistry.from_liggghts(_deck(rmu, "0.3 0.5 0.5 0.2"))
            sim.tables = MaterialTables.from_registry(reg, sim.model)
            sim.run(30, record_every=30, setup=False)
            return np.concatenate([sim.particles.torque.ravel(), sim.pairs.history.ravel(),
                                   *(h.ravel() for h in sim.wall_history.values())])

    np.testing.assert_array_equal(two_runs(False), two_runs(True))
