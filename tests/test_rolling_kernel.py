"""The vectorised epsd3 kernel: oracle agreement, invariants, buffers, validation.

Tolerances
----------
``TOL = 1e-12`` relative to the *scale of the terms* of each contact,
``|M_hist| + k_r dt |w| + C_r |w|``, not to the result: the kernel follows
LIGGGHTS' order of operations and is bit-identical to the oracle with this
NumPy build, but a build that sums a 3-term dot product in another order or
fuses multiply-adds may differ by a few ulp (~1e-16) of those terms; the
cancellation in ``w - (w.en) en`` makes that relative to |w|, not to |w_t|.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from epsd3.errors import InputError
from epsd3.laws import rolling
from epsd3.laws.rolling import ROLLING_INERTIA_FACTOR, epsd3, pair_inputs, wall_inputs
from epsd3.testing.strategies import rolling_contact
from oracle import epsd3_scalar

TOL = 1e-12
EPS = np.finfo(float).eps
K_FAC, DT = 2.25, 1e-5

# --- contacts, including forced edge cases: epsd3.testing.strategies.rolling_contact

batches = st.lists(rolling_contact(), min_size=0, max_size=40)
flags = st.fixed_dictionaries({"torsion_torque": st.booleans(), "update_history": st.booleans()})


def as_arrays(cs: list[dict]) -> dict[str, np.ndarray]:
    out = {}
    for k in ("w", "en", "m_hist"):
        out[k] = np.array([c[k] for c in cs], dtype=float).reshape(-1, 3).T.copy()
    for k in ("kn", "fn", "r_eff", "i_r", "rmu", "eta_r"):
        out[k] = np.array([c[k] for c in cs], dtype=float)
    return out


def call(a: dict[str, np.ndarray], **kw):
    return epsd3(**a, k_fac=kw.pop("k_fac", K_FAC), dt=kw.pop("dt", DT), **kw)


def term_scale(a: dict[str, np.ndarray]) -> np.ndarray:
    """|M_hist| + k_r dt |w| + C_r |w| per contact (the size of what is summed).

    1-norms (upper bounds of the 2-norms) and LIGGGHTS' order of the factors of
    k_r, so that nothing underflows before the kernel's own arithmetic does.
    """
    kr = K_FAC * a["kn"] * a["rmu"] * a["rmu"] * a["r_eff"] * a["r_eff"]
    wmag = np.abs(a["w"]).sum(axis=0)
    cr = a["eta_r"] * 2 * np.sqrt(a["i_r"] * kr)
    return np.abs(a["m_hist"]).sum(axis=0) + (kr * DT + cr) * wmag + np.finfo(float).tiny


# --- the oracle ------------------------------------------------------------------


@given(batches, flags)
def test_matches_scalar_transliteration(cs: list[dict], fl: dict) -> None:
    a = as_arrays(cs)
    res = call(a, **fl)
    scale = term_scale(a)
    for k, c in enumerate(cs):
        torque, hist, capped = epsd3_scalar(
            c["w"], c["en"], c["m_hist"], c["kn"], c["fn"], c["r_eff"], c["i_r"], c["rmu"],
            c["eta_r"], K_FAC, DT, **fl,
        )
        assert bool(res.capped[k]) == capped, f"contact {k}: mobilisation state"
        assert np.abs(res.torque[:, k] - torque).max() <= TOL * scale[k], f"contact {k}"
        assert np.abs(res.m_hist[:, k] - hist).max() <= TOL * scale[k], f"contact {k}"


def test_zero_contacts() -> None:
    a = as_arrays([])
    res = call(a)
    assert res.torque.shape == (3, 0) and res.m_hist.shape == (3, 0) and res.capped.shape == (0,)


# --- invariants ------------------------------------------------------------------


@given(batches, flags)
def test_stored_torque_never_exceeds_the_cap(cs: list[dict], fl: dict) -> None:
    a = as_arrays(cs)
    res = call(a, **fl)
    cap = np.abs(a["fn"]) * a["r_eff"] * a["rmu"]
    # |M| = sqrt(M.M) is exact to ~4 roundings unless M.M underflows (|M| < 1.5e-154):
    # then each of its 5 operations errs by up to one subnormal spacing s, so |M|, and
    # with it the scaled norm, errs by 5 s / (2 |M|) absolute. LIGGGHTS' vectorMag3D
    # underflows the same way; the kernel stays faithful to it.
    s = np.finfo(float).smallest_subnormal
    bound = cap * (1 + 8 * EPS) + 2.5 * s / np.maximum(cap, np.finfo(float).tiny)
    if fl["update_history"]:
        assert np.all(np.linalg.norm(res.m_hist, axis=0) <= bound)
    spring = res.torque[:, res.capped]
    assert np.all(np.linalg.norm(spring, axis=0) <= bound[res.capped])


@given(batches, flags)
def test_swapping_i_and_j_reverses_the_torque_exactly(cs: list[dict], fl: dict) -> None:
    """Seen from j: w, en and the history change sign, so must M (negation is exact)."""
    a = as_arrays(cs)
    b = dict(a, w=-a["w"], en=-a["en"], m_hist=-a["m_hist"])
    ra, rb = call(a, **fl), call(b, **fl)
    assert np.array_equal(ra.torque, -rb.torque)
    assert np.array_equal(ra.m_hist, -rb.m_hist)
    assert np.array_equal(ra.capped, rb.capped)


@given(batches)
def test_torsion_off_gives_a_torque_perpendicular_to_the_normal(cs: list[dict]) -> None:
    a = as_arrays(cs)
    a["m_hist"][:] = 0.0
    res = call(a, torsion_torque=False)
    along = np.abs(np.einsum("ij,ij->j", res.torque, a["en"]))
    # w_t . en is (w.en)(1 - |en|^2) plus rounding: a few ulp of |w|, times the coefficients
    assert np.all(along <= 16 * EPS * term_scale(a))


@given(batches, st.booleans())
def test_damping_only_below_the_cap(cs: list[dict], torsion: bool) -> None:
    a = as_arrays(cs)
    res = call(a, torsion_torque=torsion)
    # at full mobilisation the torque is the stored spring torque itself
    assert np.array_equal(res.torque[:, res.capped], res.m_hist[:, res.capped])
    # without damping coefficient the torque is always the spring torque
    undamped = call(dict(a, eta_r=np.zeros_like(a["eta_r"])), torsion_torque=torsion)
    assert np.array_equal(undamped.torque, undamped.m_hist)


@given(batches, flags, st.data())
def test_batch_split_and_permutation_invariance(cs: list[dict], fl: dict, data) -> None:
    a = as_arrays(cs)
    whole = call(a, **fl)
    m = len(cs)
    perm = np.array(data.draw(st.permutations(range(m)))) if m else np.zeros(0, int)
    p = {k: (v[:, perm] if v.ndim == 2 else v[perm]) for k, v in a.items()}
    permuted = call(p, **fl)
    cut = data.draw(st.integers(0, m))
    parts = [call({k: (v[:, s] if v.ndim == 2 else v[s]) for k, v in a.items()}, **fl)
             for s in (slice(0, cut), slice(cut, m))]
    for f in ("torque", "m_hist", "capped"):
        full = getattr(whole, f)
        assert np.array_equal(getattr(permuted, f), full[..., perm])
        assert np.array_equal(np.concatenate([getattr(q, f) for q in parts], axis=-1), full)


@given(batches, flags)
def test_block_boundaries_do_not_change_bits(cs: list[dict], fl: dict) -> None:
    a = as_arrays(cs)
    default = call(a, **fl)
    saved = rolling.BLOCK
    try:
        rolling.BLOCK = 7
        small = call(a, **fl)
    finally:
        rolling.BLOCK = saved
    for f in ("torque", "m_hist", "capped"):
        assert np.array_equal(getattr(small, f), getattr(default, f))


@given(batches, flags)
def test_memory_layout_does_not_change_bits(cs: list[dict], fl: dict) -> None:
    """Fortran-ordered and strided inputs give the bits of C-ordered ones."""
    a = as_arrays(cs)
    default = call(a, **fl)
    fortran = {k: np.asfortranarray(v) for k, v in a.items()}
    strided = {k: np.repeat(v, 2, axis=-1)[..., ::2] for k, v in a.items()}
    for other in (fortran, strided):
        res = call(other, **fl)
        for f in ("torque", "m_hist", "capped"):
            assert np.array_equal(getattr(res, f), getattr(default, f))


@given(batches, flags)
def test_out_buffers_give_identical_bits(cs: list[dict], fl: dict) -> None:
    a = as_arrays(cs)
    m = len(cs)
    fresh = call(a, **fl)
    out = (np.full((3, m), np.nan), np.full((3, m), np.nan), np.zeros(m, bool))
    res = call(a, out=out, **fl)
    assert all(r is o for r, o in zip(res, out, strict=True))
    for f in ("torque", "m_hist", "capped"):
        assert np.array_equal(getattr(res, f), getattr(fresh, f))
    # in-place history update: out.m_hist is the input history
    hist = a["m_hist"].copy()
    inplace = epsd3(**dict(a, m_hist=hist), k_fac=K_FAC, dt=DT, **fl,
                    out=(np.empty((3, m)), hist, np.empty(m, bool)))
    assert inplace.m_hist is hist
    assert np.array_equal(inplace.torque, fresh.torque)
    assert np.array_equal(hist, fresh.m_hist)


def test_without_history_update_the_increment_still_acts() -> None:
    """Run setup: the torque contains k_r dt w_t, the history stays as it was."""
    a = as_arrays([{"w": (0.0, 3.0, 0.0), "en": (0.0, 0.0, 1.0), "m_hist": (1e-6, 0.0, 0.0),
                    "kn": 1e4, "fn": 1.0, "r_eff": 0.01, "i_r": 1e-6, "rmu": 0.1,
                    "eta_r": 0.0}])
    res = call(a, update_history=False)
    kr = K_FAC * 1e4 * 0.1 * 0.1 * 0.01 * 0.01
    assert np.array_equal(res.m_hist, a["m_hist"])
    np.testing.assert_allclose(res.torque[:, 0], [1e-6, kr * DT * 3.0, 0.0], rtol=1e-15)


def test_no_numpy_warnings_or_non_finite_results_on_degenerate_input() -> None:
    cs = [dict(w=w, en=(0.0, 0.0, 1.0), m_hist=h, kn=kn, fn=fn, r_eff=0.01, i_r=1e-6,
               rmu=rmu, eta_r=0.3)
          for w in [(0.0, 0.0, 0.0), (0.0, 0.0, 5.0), (1.0, 2.0, 0.0)]
          for h in [(0.0, 0.0, 0.0), (1e-5, 0.0, 0.0)]
          for fn in [0.0, 1.0, -1.0, 5e-324]
          for rmu in [0.0, 0.1, -0.1]
          for kn in [0.0, 1e4]]
    a = as_arrays(cs)
    with warnings.catch_warnings(), np.errstate(all="raise"):
        warnings.simplefilter("error")
        for tor in (False, True):
            res = call(a, torsion_torque=tor)
            assert np.isfinite(res.torque).all() and np.isfinite(res.m_hist).all()


def test_negative_rmu_with_zero_trial_torque_gives_zero_not_nan() -> None:
    """The one documented deviation: LIGGGHTS scales 0 by -inf (NaN) here."""
    a = as_arrays([dict(w=(0.0, 0.0, 0.0), en=(0.0, 0.0, 1.0), m_hist=(0.0, 0.0, 0.0),
                        kn=1e4, fn=1.0, r_eff=0.01, i_r=1e-6, rmu=-0.1, eta_r=0.3)])
    res = call(a)
    assert res.capped[0]
    assert np.array_equal(res.torque, np.zeros((3, 1)))


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_rolling_stiffness_is_the_kernels_k_r_bit_for_bit(dtype: type) -> None:
    """With ``w = e_x``, ``dt = 1``, no history, no dashpot and a cap far above the
    trial torque, every step after k_r is exact, so the torque's x row *is* the k_r of
    the kernel's buffered products."""
    rng = np.random.default_rng(9)
    m = 2000
    kn = 10.0 ** rng.uniform(-3, 9, m)
    rmu = np.where(rng.random(m) < 0.05, 0.0, 10.0 ** rng.uniform(-3, 0, m))
    r_eff = 10.0 ** rng.uniform(-5, -1, m)
    w = np.zeros((3, m))
    w[0] = 1.0
    en = rng.normal(size=(3, m))
    for k_fac in (1.0, 2.25, float(10.0 ** rng.uniform(0, 2))):
        res = epsd3(w, en / np.linalg.norm(en, axis=0), np.zeros((3, m)), kn, 1e30, r_eff,
                    np.ones(m), rmu, None, k_fac=k_fac, dt=1.0, torsion_torque=True,
                    dtype=dtype)
        assert not res.capped.any()
        expected = rolling.rolling_stiffness(k_fac, kn.astype(dtype), rmu.astype(dtype),
                                             r_eff.astype(dtype))
        assert expected.dtype == dtype
        np.testing.assert_array_equal(res.torque[0], expected, strict=True)


def test_scalar_parameters_broadcast() -> None:
    cs = [dict(w=(1.0, 2.0, 3.0), en=(0.0, 0.6, 0.8), m_hist=(0.0, 0.0, 0.0), kn=1e4, fn=1.0,
               r_eff=0.01, i_r=1e-6, rmu=0.1, eta_r=0.3)] * 3
    a = as_arrays(cs)
    res = call(dict(a, kn=1e4, fn=1.0, r_eff=0.01, i_r=1e-6, rmu=0.1, eta_r=0.3))
    assert np.array_equal(res.torque, call(a).torque)


# --- boundary validation ---------------------------------------------------------


def _valid(m: int = 4) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(0)
    return {"w": rng.normal(size=(3, m)), "en": np.tile([[0.0], [0.0], [1.0]], m),
            "m_hist": np.zeros((3, m)), "kn": np.full(m, 1e4), "fn": np.ones(m),
            "r_eff": np.full(m, 0.01), "i_r": np.full(m, 1e-6), "rmu": np.full(m, 0.1),
            "eta_r": np.full(m, 0.3)}


def test_wrong_layout_names_the_argument_and_the_fix() -> None:
    a = _valid(5)
    with pytest.raises(InputError, match=r"`w` must have shape \(3, m\).*\.T"):
        call(dict(a, w=a["w"].T))
    with pytest.raises(InputError, match=r"`en` has 4 contacts but `w` has 5"):
        call(dict(a, en=a["en"][:, :4]))
    with pytest.raises(InputError, match=r"`rmu` must be a scalar or have shape \(5,\)"):
        call(dict(a, rmu=np.ones(3)))


@pytest.mark.parametrize("name", ["w", "en", "m_hist", "kn", "fn", "r_eff", "i_r", "rmu",
                                  "eta_r"])
def test_non_finite_input_names_the_argument_and_the_contact(name: str) -> None:
    a = _valid()
    bad = a[name].copy()
    if bad.ndim == 2:
        bad[1, 2] = np.nan
    else:
        bad[2] = np.inf
    with pytest.raises(InputError, match=rf"`{name}` holds NaN or inf at contact\(s\) 2;"):
        call(dict(a, **{name: bad}))
    call(dict(a, **{name: bad}), check_finite=False)  # the caller took responsibility


def test_non_finite_scalars_are_refused() -> None:
    with pytest.raises(InputError, match="`dt` must be positive and finite"):
        epsd3(**_valid(), k_fac=K_FAC, dt=float("nan"))


def test_bad_out_buffers_are_refused() -> None:
    a = _valid()
    good = (np.empty((3, 4)), np.empty((3, 4)), np.empty(4, bool))
    with pytest.raises(InputError, match=r"`out\.capped` must be a bool ndarray of shape"):
        call(a, out=(good[0], good[1], np.empty(4)))
    with pytest.raises(InputError, match=r"`out\.torque` and `out\.capped` must not share"):
        call(a, out=(a["w"], good[1], good[2]))
    with pytest.raises(InputError, match=r"`out\.m_hist` may only be the input `m_hist` itself"):
        call(a, out=(good[0], a["m_hist"][:, ::-1], good[2]))


# --- per-contact input helpers -----------------------------------------------------


@given(st.integers(2, 3), st.floats(1e-4, 1), st.floats(1e-4, 1), st.floats(1e-6, 10),
       st.floats(1e-6, 10))
def test_pair_inputs(dim: int, ri: float, rj: float, mi: float, mj: float) -> None:
    om_i, om_j = np.array([[1.0], [2.0], [3.0]]), np.array([[-1.0], [0.5], [4.0]])
    inp = pair_inputs(om_i, om_j, ri, rj, mi, mj, dimension=dim)
    c = ROLLING_INERTIA_FACTOR[dim]
    ii, ij = (0.4 if dim == 3 else 0.5) * mi * ri**2, (0.4 if dim == 3 else 0.5) * mj * rj**2
    documented = 1.0 / (1.0 / (ii + mi * ri**2) + 1.0 / (ij + mj * rj**2))  # LIGGGHTS doc
    assert np.array_equal(inp.w, om_i - om_j)
    assert math.isclose(inp.r_eff[0], ri * rj / (ri + rj), rel_tol=1e-15)
    assert math.isclose(inp.i_r[0], documented, rel_tol=1e-14)
    assert math.isclose(inp.i_r[0], c * mi * ri**2 * mj * rj**2 / (mi * ri**2 + mj * rj**2),
                        rel_tol=1e-15)
    swapped = pair_inputs(om_j, om_i, rj, ri, mj, mi, dimension=dim)
    assert np.array_equal(swapped.w, -inp.w)
    assert math.isclose(swapped.i_r[0], inp.i_r[0], rel_tol=4 * EPS)


@given(st.integers(2, 3), st.floats(1e-4, 1), st.floats(1e-6, 10), st.floats(0, 0.5))
def test_wall_inputs_use_the_lever_arm_factor(dim: int, r: float, m: float, frac: float) -> None:
    delta = frac * r
    om = np.array([[1.0], [-2.0], [3.0]])
    inp = wall_inputs(om, r, m, delta, dimension=dim)
    factor = (r - delta / 2) / (r - delta)
    np.testing.assert_allclose(inp.w, om * factor, rtol=4 * EPS)
    assert inp.r_eff[0] == r
    assert math.isclose(inp.i_r[0], ROLLING_INERTIA_FACTOR[dim] * m * r * r, rel_tol=4 * EPS)


def test_input_helpers_refuse_invalid_particles() -> None:
    om = np.zeros((3, 2))
    with pytest.raises(InputError, match=r"`radius_j` must be positive.*\[1\]"):
        pair_inputs(om, om, [0.1, 0.1], [0.1, -0.1], [1.0, 1.0], [1.0, 1.0])
    with pytest.raises(InputError, match="`overlap` must satisfy 0 <= overlap < radius"):
        wall_inputs(om, [0.1, 0.1], [1.0, 1.0], [0.0, 0.1])
    with pytest.raises(InputError, match="`dimension` must be 2 or 3"):
        wall_inputs(om, [0.1, 0.1], [1.0, 1.0], [0.0, 0.0], dimension=1)
