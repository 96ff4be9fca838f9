"""The float32 mode of the kernels and of the stepper, measured against float64.

float32 is not LIGGGHTS: each operation rounds to 2^-24 (6e-8) relative instead of
2^-53. The kernels chain at most ~20 roundings from the inputs to a result, so a result
is off by at most ~20 * 6e-8 = 1.2e-6 of the size of its terms; the bounds below (2e-6
of each term's scale for the kernels) leave the inputs' own rounding to float32 room.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from epsd3.analysis.measure import stopping
from epsd3.analysis.scenes import rolling_sphere, run_until_stopped
from epsd3.dem.checkpoint import load_checkpoint, save_checkpoint
from epsd3.errors import InputError
from epsd3.laws.normal import hertz, hooke
from epsd3.laws.rolling import epsd3
from epsd3.laws.tangential import history
from scene_bed import bed

F32_RTOL = 2e-6


def _contacts(m: int, seed: int) -> tuple:
    rng = np.random.default_rng(seed)
    en = rng.normal(size=(3, m))
    en /= np.sqrt((en * en).sum(axis=0))
    w = rng.normal(0, 10, (3, m))
    kn = rng.uniform(1e2, 1e5, m)
    fn = rng.normal(0, 5, m)
    r = rng.uniform(1e-3, 1e-2, m)
    rmu = rng.uniform(0, 0.5, m)
    cap = np.abs(fn) * r * rmu
    hist = rng.normal(size=(3, m)) * cap * rng.uniform(0, 1.2, m)
    return w, en, hist, kn, fn, r, rng.uniform(1e-8, 1e-5, m), rmu, rng.uniform(0, 1, m)


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 300), st.integers(0, 2**31 - 1), st.booleans())
def test_epsd3_float32_against_float64(m: int, seed: int, torsion: bool) -> None:
    args = _contacts(m, seed)
    kw = dict(k_fac=2.25, dt=1e-5, torsion_torque=torsion)
    double = epsd3(*args, **kw)
    single = epsd3(*args, **kw, dtype=np.float32)
    assert all(a.dtype == np.float32 for a in single[:2])
    w, _, hist, kn, _, r, i_r, rmu, eta = args
    k_r = 2.25 * kn * rmu * rmu * r * r
    scale = (np.sqrt((hist * hist).sum(axis=0))
             + (k_r * 1e-5 + eta * 2 * np.sqrt(i_r * k_r)) * np.sqrt((w * w).sum(axis=0)))
    same = single.capped == double.capped  # a flip near the cap switches the dashpot
    assert same.mean() >= 0.95
    for a, b in ((single.torque, double.torque), (single.m_hist, double.m_hist)):
        err = np.abs(a.astype(np.float64) - b).max(axis=0)
        assert np.all(err[same] <= F32_RTOL * scale[same] + 1e-30)


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 300), st.integers(0, 2**31 - 1))
def test_history_and_normal_float32_against_float64(m: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    overlap, vn = rng.uniform(1e-7, 1e-4, m), rng.normal(0, 0.5, m)
    r, mass = rng.uniform(1e-3, 1e-2, m), rng.uniform(1e-4, 1e-1, m)
    y, g, beta = rng.uniform(1e6, 1e9, m), rng.uniform(1e5, 1e8, m), rng.uniform(-1, -0.1, m)
    for law, extra in ((hertz, (g, beta)), (hooke, (np.log(rng.uniform(0.3, 0.9, m)),))):
        kw = {} if law is hertz else {"characteristic_velocity": 1.0}
        double = law(overlap, vn, r, mass, y, *extra, **kw)
        single = law(overlap, vn, r, mass, y, *extra, **kw, dtype=np.float32)
        for a, b in zip(single, double, strict=True):
            assert a.dtype == np.float32
            terms = np.abs(b) + (np.abs(double.kn * overlap) if b is double.fn else 0)
            assert np.all(np.abs(a - b) <= F32_RTOL * terms + 1e-30)
    n = double.fn
    shear = rng.normal(0, 1e-5, (3, m))
    en = rng.normal(size=(3, m))
    en /= np.sqrt((en * en).sum(axis=0))
    vtr = rng.normal(0, 0.1, (3, m))
    mu = rng.uniform(0.1, 0.9, m)
    args = (shear, vtr, en, double.kt, double.gammat, n, mu)
    d, s = history(*args, dt=1e-5), history(*args, dt=1e-5, dtype=np.float32)
    same = d.sliding == s.sliding
    scale = double.kt * (np.abs(shear).max(axis=0) + np.abs(vtr).max(axis=0) * 1e-5) \
        + double.gammat * np.abs(vtr).max(axis=0) + mu * np.abs(n)
    err = np.abs(s.ft.astype(np.float64) - d.ft).max(axis=0)
    assert np.all(err[same] <= F32_RTOL * scale[same] + 1e-30)


def test_dtype_is_checked() -> None:
    args = _contacts(3, 0)
    with pytest.raises(InputError, match="`dtype` must be float64 or float32"):
        epsd3(*args, k_fac=2.25, dt=1e-5, dtype=np.float16)
    out = (np.empty((3, 3)), np.empty((3, 3)), np.empty(3, bool))
    with pytest.raises(InputError, match=r"`out\.torque` must be a float32 ndarray"):
        epsd3(*args, k_fac=2.25, dt=1e-5, dtype=np.float32, out=out)
    with pytest.raises(InputError, match="`precision`"):
        rolling_sphere(precision="float16")


def test_rolling_sphere_float32_stops_where_float64_does() -> None:
    # measured: 2.8e-8 relative (dt = 1e-4); the bound is the float32 kernel bound
    stops = []
    for precision in ("float64", "float32"):
        sim = rolling_sphere(dt=1e-4, precision=precision)
        stops.append(stopping(run_until_stopped(sim, max_time=2.0, record_every=10)))
    assert stops[0].index == stops[1].index
    # float32 did run (the distances differ) and stays within the kernel bound
    assert 0 < abs(stops[1].distance - stops[0].distance) <= F32_RTOL * stops[0].distance


def test_bed_float32_stays_close_and_checkpoints_keep_the_precision(tmp_path) -> None:
    sims = [bed(4, seed=3) for _ in range(2)]
    single = sims[1]
    single.tables = single.tables.astype(np.float32)
    for sim in sims:
        sim.run(200, record_every=200)
    p64, p32 = sims[0].particles, single.particles
    # 200 steps of a dense bed: contacts amplify differences, but stay far below a radius
    assert 0 < np.abs(p32.x - p64.x).max() <= 1e-6 * p64.radius.min()
    assert p32.x.dtype == np.float64 and sims[0].n_contacts == single.n_contacts
    save_checkpoint(single, tmp_path / "f32.npz")
    with pytest.raises(InputError, match="precision"):
        load_checkpoint(bed(4, seed=3), tmp_path / "f32.npz")
