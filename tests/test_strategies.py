"""epsd3.testing.strategies draws what its docstrings promise.

The moved strategies of the kernel and model tests are exercised by those tests; these check
the new ones: contact batches (geometry, normal laws, the rotation and history kinds against
the cap), valid material registries (LIGGGHTS' run-init checks pass, SI bounds held) and
small scenes (they run). Exact equalities are asserted where the strategy computes the same
expression; 1e-12 relative where a norm is recomputed here (float64 round-off of a 3-term
sum and a square root, a few 1e-16).
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings

from epsd3.testing.strategies import (
    HISTORIES,
    ROTATIONS,
    RollingBatch,
    material_registries,
    rolling_batches,
    scenes,
)

REL = 1e-12


def _norm(v: np.ndarray) -> np.ndarray:
    """Column norms without underflow (a tiny cap makes tiny histories)."""
    big = np.maximum(np.abs(v).max(axis=0), np.finfo(float).tiny)
    return np.linalg.norm(v / big, axis=0) * big


@settings(max_examples=10)
@given(rolling_batches(min_size=0))
def test_rolling_batches_are_pair_contacts_of_the_drawn_particles(batch: RollingBatch) -> None:
    m = batch.m
    assert batch.w.shape == batch.en.shape == batch.m_hist.shape == (3, m)
    assert np.allclose(_norm(batch.en), 1.0, rtol=REL, atol=0)
    ri, rj = batch.radius_i, batch.radius_j
    assert np.array_equal(batch.r_eff, ri * rj / (ri + rj))
    assert np.all((batch.overlap > 0) & (batch.overlap <= 1e-2 * batch.r_eff * (1 + REL)))
    assert np.all(batch.kn > 0) and np.isfinite(batch.fn).all()
    assert np.all((batch.rmu >= 0) & (batch.rmu <= 10) & (batch.eta_r >= 0))
    assert 1.0 <= batch.k_fac <= 1e4 and 1e-7 <= batch.dt <= 1e-4 * (1 + REL)
    assert batch.take(np.arange(m)[::-1]).replace(dt=1.0).w.tolist() == batch.w[:, ::-1].tolist()


@settings(max_examples=10)
@given(rolling_batches(rotations=("twist",), histories=("at_cap",)),
       rolling_batches(rotations=("zero",), histories=("beyond",)),
       rolling_batches(rotations=("tangential",), histories=("tilted",)))
def test_rotations_and_histories_against_the_cap(at_cap: RollingBatch, beyond: RollingBatch,
                                                 tilted: RollingBatch) -> None:
    for b, factor in ((at_cap, 1.0), (beyond, 4.0), (tilted, 0.5)):
        m_max = np.abs(b.fn) * b.r_eff * b.rmu
        assert np.allclose(_norm(b.m_hist), factor * m_max, rtol=REL, atol=0)
    # a twist is along the normal, a tangential rotation across it, zero is zero
    assert np.allclose(np.abs((at_cap.w * at_cap.en).sum(axis=0)), _norm(at_cap.w), rtol=REL)
    assert not beyond.w.any()
    scale = _norm(tilted.w) + 1e-300
    assert np.all(np.abs((tilted.w * tilted.en).sum(axis=0)) <= 1e-12 * scale)
    # tilted: 0.8 of the stored torque along the normal (stored while it pointed elsewhere)
    along = (tilted.m_hist * tilted.en).sum(axis=0)
    assert np.allclose(along, 0.8 * _norm(tilted.m_hist), rtol=1e-9, atol=1e-300)


def test_the_kinds_are_the_documented_ones() -> None:
    assert ROTATIONS == ("spin", "tangential", "twist", "zero", "huge")
    assert HISTORIES == ("zero", "below", "at_cap", "beyond", "tilted")


@settings(max_examples=10)
@given(material_registries(ntypes=3), material_registries(ntypes=1, hooke=True))
def test_material_registries_pass_liggghts_run_init_checks(reg, hooke_reg) -> None:
    reg.require(["hertz", "history", "epsd3"])
    hooke_reg.require(["hooke", "history", "epsd3"])
    y = reg["youngsModulus"].values
    assert np.all((y >= 5e6) & (y <= 1e9))
    e = reg["coefficientRestitution"].values
    assert np.all((e > 0.05) & (e <= 1.0)) and np.array_equal(e, e.T)
    assert reg.rolling_stiffness() >= 1.0


@settings(max_examples=4)
@given(scenes())
def test_scenes_run(sim) -> None:
    traj = sim.run(20)
    assert np.isfinite(traj.x).all() and np.isfinite(traj.torque).all()
    assert traj.x.shape[2] in (1, 2, 3, 4)
