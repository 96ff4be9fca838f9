"""The vectorised ``tangential history`` kernel: oracle, invariants, buffers, LIGGGHTS data.

Tolerances
----------
``TOL = 1e-12`` relative to the *scale of the terms* of each contact, not to the
result: for the force ``kt |s|_1 + gammat |vtr|_1 + |mu Fn|``, for the history
``|s|_1`` (input plus ``dt |vtr|_1``) plus the size of the stored value. The
kernel follows LIGGGHTS' order of operations and is bit-identical to the oracle
with this NumPy build; a build that summed the 3-term dot products in another
order or fused multiply-adds could differ by a few ulp (~1e-16) of those terms,
and the cancellations ``s - (s.en) en`` and ``-kt s - gammat vtr`` make that
relative to the terms, not to the result.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from epsd3.errors import InputError
from epsd3.laws import tangential
from epsd3.laws.normal import hertz
from epsd3.laws.tangential import TangentialResult, history
from epsd3.testing.strategies import tangential_batches
from oracle import history_scalar
from refdata import case, table

TOL = 1e-12
EPS = np.finfo(float).eps
SUB = np.finfo(float).smallest_subnormal
TINY = np.finfo(float).tiny
DT = 1e-5
VEC_KEYS, SCALAR_KEYS = ("shear", "vtr", "en"), ("kt", "gammat", "fn", "mu")

def as_arrays(cs: list[dict]) -> dict[str, np.ndarray]:
    out = {k: np.array([c[k] for c in cs], dtype=float).reshape(-1, 3).T.copy()
           for k in VEC_KEYS}
    out.update({k: np.array([c[k] for c in cs], dtype=float) for k in SCALAR_KEYS})
    return out


def call(a: dict[str, np.ndarray], **kw) -> TangentialResult:
    return history(**a, dt=kw.pop("dt", DT), **kw)


def trial(a: dict[str, np.ndarray], update: bool) -> np.ndarray:
    """The kernel's trial shear, in its arithmetic (checked against the oracle)."""
    if not update:
        return a["shear"].copy()
    s = a["shear"] + a["vtr"] * DT
    d = s[0] * a["en"][0] + s[1] * a["en"][1] + s[2] * a["en"][2]
    return s - a["en"] * d


def hypot(v: np.ndarray) -> np.ndarray:
    """Column norms without underflow (the kernel's own |s| underflows like LIGGGHTS)."""
    return np.array([math.hypot(*col) for col in v.T])


def _scales(a: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    with np.errstate(over="ignore"):
        s1 = 3 * (np.abs(a["shear"]).sum(axis=0) + DT * np.abs(a["vtr"]).sum(axis=0))
        f = (a["kt"] * s1 + a["gammat"] * np.abs(a["vtr"]).sum(axis=0)
             + np.abs(a["mu"] * a["fn"]) + TINY)
    return f, s1 + TINY


# --- the oracle ------------------------------------------------------------------


@given(tangential_batches())
def test_matches_scalar_transliteration(b: tuple[list[dict], bool]) -> None:
    cs, update = b
    a = as_arrays(cs)
    res = call(a, update_history=update)
    f_scale, s_scale = _scales(a)
    for k, c in enumerate(cs):
        ft, hist, sliding = history_scalar(
            c["shear"], c["vtr"], c["en"], c["kt"], c["gammat"], c["fn"], c["mu"], DT,
            update_history=update,
        )
        scale_h = s_scale[k] + sum(abs(h) for h in hist)
        assert bool(res.sliding[k]) == sliding, f"contact {k} ({c}): sliding state"
        assert np.abs(res.ft[:, k] - ft).max() <= TOL * f_scale[k], f"contact {k}: force"
        assert np.abs(res.shear[:, k] - hist).max() <= TOL * scale_h, f"contact {k}: history"


def test_zero_contacts() -> None:
    res = call(as_arrays([]))
    assert res.ft.shape == (3, 0) and res.shear.shape == (3, 0) and res.sliding.shape == (0,)


def test_worked_example() -> None:
    """Sticking, then sliding, by hand: en = z, kt = 1e4, gammat = 2, mu = 0.5."""
    base = {"shear": (1e-6, 0.0, 0.0), "vtr": (0.0, 0.1, 0.0), "en": (0.0, 0.0, 1.0),
            "kt": 1e4, "gammat": 2.0, "mu": 0.5}
    stick = call(as_arrays([dict(base, fn=1.0)]))
    s = np.array([1e-6, 0.1 * DT, 0.0])
    np.testing.assert_allclose(stick.shear[:, 0], s, rtol=1e-15)
    np.testing.assert_allclose(stick.ft[:, 0], -1e4 * s - 2.0 * np.array([0, 0.1, 0]),
                               rtol=1e-15)
    slide = call(as_arrays([dict(base, fn=1e-3)]))  # kt|s| = 0.01414 > 5e-4
    assert slide.sliding[0] and not stick.sliding[0]
    np.testing.assert_allclose(slide.ft[:, 0], -5e-4 * s / np.linalg.norm(s), rtol=1e-15)
    np.testing.assert_allclose(slide.shear[:, 0], 5e-8 * s / np.linalg.norm(s), rtol=1e-15)


# --- invariants ------------------------------------------------------------------


@given(tangential_batches())
def test_sliding_force_is_at_the_coulomb_limit(b: tuple[list[dict], bool]) -> None:
    """While sliding |Ft| <= mu|Fn|, and |s| <= mu|Fn|/kt after the update (mu >= 0);
    with mu < 0 every contact slides, against the spring, with |Ft| = |mu Fn|.

    ``|Ft| = mu|Fn| |s|/|s|_computed`` to ~6 roundings. Where ``s.s`` underflows
    (|s| < 1.5e-154) its 5 operations err by up to a subnormal spacing each, so
    |s| errs by ``5 SUB/(4|s|)`` relative to |s|; products ``kt s_k`` that
    underflow err by SUB/2 relative to ``kt |s|``; a subnormal ratio
    ``mu|Fn|/(kt|s|)`` errs by SUB/2 absolute, i.e. ``kt |s| SUB/2`` in the force;
    the force components themselves by SUB/2. LIGGGHTS rounds the same way.
    """
    cs, update = b
    a = as_arrays(cs)
    res = call(a, update_history=update)
    s = trial(a, update)
    mag = hypot(s)
    with np.errstate(divide="ignore", over="ignore", invalid="ignore", under="ignore"):
        cap = a["mu"] * np.abs(a["fn"])
        rel = 8 * EPS + (2 * SUB / mag) / mag + 2 * SUB / (a["kt"] * mag)
        bound = cap * (1 + rel) + a["kt"] * mag * SUB + 2 * SUB
        s_bound = bound / a["kt"] * (1 + 2 * EPS) + 2 * SUB
        along_spring = (res.ft * (-a["kt"] * s)).sum(axis=0)
    check = res.sliding & (a["mu"] >= 0)
    assert np.all(hypot(res.ft)[check] <= bound[check])
    if update:
        assert np.all(hypot(res.shear)[check] <= s_bound[check])
    # mu < 0 (accepted by LIGGGHTS): away from underflow, a reversed force of size |mu Fn|
    assert np.all(res.sliding[cap < 0])
    normal = (cap < -1e-100) & (a["kt"] * mag > 1e-100)
    assert np.all(along_spring[normal] <= 0.0)
    np.testing.assert_allclose(hypot(res.ft)[normal], -cap[normal], rtol=1e-13)


@given(tangential_batches())
def test_stored_shear_is_perpendicular_to_the_normal(b: tuple[list[dict], bool]) -> None:
    """After an update ``|s.en| <= (32 eps (|s0 + vtr dt|_1 + |s|_1) + 8 SUB + u) amp``.

    The projection leaves ``(s.en)(1 - |en|^2)`` (|en|^2 = 1 +- 2 eps) plus the
    rounding of ``s - (s.en) en`` and of the test's own dot product: a few eps of
    the shear *before* the projection (all of it when vtr is along the normal).
    Sliding rescales ``s`` by ``mu|Fn|/(kt|s|)``: at most 1 for mu >= 0, but a
    negative mu may blow the residue up by ``amp`` = that factor. ``u = 4 SUB/kt``
    for sliding contacts: ``-kt s`` and its rescaled value may be subnormal, so
    each component errs by up to SUB/2, SUB/kt once divided by kt again.
    """
    cs, _ = b
    a = as_arrays(cs)
    res = call(a, update_history=True)
    s_trial, s = trial(a, True), res.shear
    along = np.abs(s[0] * a["en"][0] + s[1] * a["en"][1] + s[2] * a["en"][2])
    m_trial, m_new = hypot(s_trial), hypot(s)
    before = np.abs(a["shear"] + a["vtr"] * DT).sum(axis=0)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        amp = np.where(m_trial > 0, np.maximum(1.0, m_new / m_trial), 1.0)
        u = np.where(res.sliding, 4 * SUB / a["kt"], 0.0)
    bound = (32 * EPS * (before + np.abs(s).sum(axis=0)) + 8 * SUB + u) * amp
    assert np.all(along <= bound)


@given(tangential_batches())
def test_swapping_i_and_j_negates_the_force_exactly(b: tuple[list[dict], bool]) -> None:
    """Seen from j, vtr, en and the shear change sign, so must Ft (negation is exact)."""
    cs, update = b
    a = as_arrays(cs)
    swapped = dict(a, vtr=-a["vtr"], en=-a["en"], shear=-a["shear"])
    ra, rb = call(a, update_history=update), call(swapped, update_history=update)
    assert np.array_equal(ra.ft, -rb.ft)
    assert np.array_equal(ra.shear, -rb.shear)
    assert np.array_equal(ra.sliding, rb.sliding)


@given(tangential_batches())
def test_without_update_the_history_is_untouched(b: tuple[list[dict], bool]) -> None:
    cs, _ = b
    a = as_arrays(cs)
    before = a["shear"].copy()
    res = call(a, update_history=False)
    assert np.array_equal(a["shear"], before) and np.array_equal(res.shear, before)
    inplace = call(a, update_history=False,
                   out=(np.empty_like(before), a["shear"], np.empty(len(cs), bool)))
    assert inplace.shear is a["shear"] and np.array_equal(a["shear"], before)
    assert np.array_equal(inplace.ft, res.ft)


def test_setup_omits_the_increment() -> None:
    """LIGGGHTS run setup (spec 10 item 9): no vtr dt in the force, nothing stored."""
    a = as_arrays([{"shear": (1e-6, 0.0, 0.0), "vtr": (0.0, 3.0, 0.0), "en": (0.0, 0.0, 1.0),
                    "kt": 1e4, "gammat": 0.5, "fn": 1.0, "mu": 0.5}])
    setup = call(a, update_history=False)
    assert np.array_equal(setup.shear, a["shear"])
    assert np.array_equal(setup.ft[:, 0], [-1e4 * 1e-6, -0.5 * 3.0, -0.0])
    step = call(a)
    assert step.ft[1, 0] == -1e4 * (3.0 * DT) - 0.5 * 3.0


@given(tangential_batches(), st.data())
def test_batch_split_and_permutation_invariance(b: tuple[list[dict], bool], data) -> None:
    cs, update = b
    a = as_arrays(cs)
    whole = call(a, update_history=update)
    m = len(cs)
    perm = np.array(data.draw(st.permutations(range(m)))) if m else np.zeros(0, int)
    permuted = call({k: v[..., perm] for k, v in a.items()}, update_history=update)
    cut = data.draw(st.integers(0, m))
    parts = [call({k: v[..., s] for k, v in a.items()}, update_history=update)
             for s in (slice(0, cut), slice(cut, m))]
    for f in TangentialResult._fields:
        full = getattr(whole, f)
        assert np.array_equal(getattr(permuted, f), full[..., perm])
        assert np.array_equal(np.concatenate([getattr(q, f) for q in parts], axis=-1), full)


@given(tangential_batches())
def test_layout_blocks_and_sliding_paths_do_not_change_bits(b: tuple[list[dict], bool]) -> None:
    """Fortran-ordered and strided inputs, block boundaries, and gathering vs. dense
    selection of the sliding contacts all give the bits (and signs of zero) of the
    default call."""
    cs, update = b
    a = as_arrays(cs)
    default = call(a, update_history=update)
    variants = [({k: np.asfortranarray(v) for k, v in a.items()}, None),
                ({k: np.repeat(v, 2, axis=-1)[..., ::2] for k, v in a.items()}, None),
                (a, (7, tangential.GATHER_FRACTION)), (a, (tangential.BLOCK, 2.0)),
                (a, (tangential.BLOCK, -1.0)), (a, (3, 2.0))]
    saved = tangential.BLOCK, tangential.GATHER_FRACTION
    try:
        for inputs, knobs in variants:
            tangential.BLOCK, tangential.GATHER_FRACTION = knobs or saved
            other = call(inputs, update_history=update)
            for f in TangentialResult._fields:
                got, want = getattr(other, f), getattr(default, f)
                assert np.array_equal(got, want)
                assert np.array_equal(np.signbit(got), np.signbit(want))
    finally:
        tangential.BLOCK, tangential.GATHER_FRACTION = saved


@given(tangential_batches())
def test_out_buffers_give_identical_bits(b: tuple[list[dict], bool]) -> None:
    cs, update = b
    a = as_arrays(cs)
    m = len(cs)
    fresh = call(a, update_history=update)
    out = (np.full((3, m), np.nan), np.full((3, m), np.nan), np.zeros(m, bool))
    res = call(a, out=out, update_history=update)
    assert all(r is o for r, o in zip(res, out, strict=True))
    for f in TangentialResult._fields:
        assert np.array_equal(getattr(res, f), getattr(fresh, f))
    # in-place history update, with Fortran-ordered output buffers
    shear = np.asfortranarray(a["shear"])
    ft = np.asfortranarray(np.full((3, m), np.nan))
    inplace = history(**dict(a, shear=shear), dt=DT, update_history=update,
                      out=TangentialResult(ft, shear, np.empty(m, bool)))
    assert inplace.shear is shear and inplace.ft is ft
    assert np.array_equal(inplace.ft, fresh.ft)
    assert np.array_equal(shear, fresh.shear)
    assert np.array_equal(inplace.sliding, fresh.sliding)


def test_no_numpy_warnings_or_non_finite_results_on_degenerate_input() -> None:
    cs = [dict(shear=sh, vtr=v, en=(0.0, 0.6, 0.8), kt=kt, gammat=0.5, fn=fn, mu=mu)
          for sh in [(0.0, 0.0, 0.0), (1e-5, 0.0, 0.0), (1e-170, 1e-170, 0.0), (5e-324, 0, 0)]
          for v in [(0.0, 0.0, 0.0), (0.0, 3.0, 4.0), (1.0, 2.0, 0.0)]
          for kt in [0.0, 1e-300, 1e4]
          for fn in [0.0, 1.0, -1.0, 5e-324, 1e6]
          for mu in [0.0, 0.4, -0.4]]
    a = as_arrays(cs)
    with warnings.catch_warnings(), np.errstate(all="raise"):
        warnings.simplefilter("error")
        for update in (False, True):
            res = call(a, update_history=update)
            assert np.isfinite(res.ft).all() and np.isfinite(res.shear).all()


def test_deviations_where_liggghts_gives_nan_or_inf() -> None:
    """The two documented deviations, both only with a negative mu."""
    # kt = 0, |s| != 0: LIGGGHTS scales 0 by -inf and divides by kt = 0 (NaN)
    a = as_arrays([dict(shear=(1e-6, 0.0, 0.0), vtr=(0.0, 1.0, 0.0), en=(0.0, 0.0, 1.0),
                        kt=0.0, gammat=0.3, fn=2.0, mu=-0.5)])
    res = call(a)
    assert res.sliding[0]
    assert np.array_equal(res.ft, np.zeros((3, 1))) and not np.signbit(res.ft).any()
    assert np.array_equal(res.shear[:, 0], [1e-6, DT, 0.0])  # s kept (incremented)
    # subnormal kt |s| (s.s does not underflow): mu|Fn|/(kt|s|) overflows in LIGGGHTS
    a = as_arrays([dict(shear=(1e-150, 0.0, 0.0), vtr=(0.0, 0.0, 0.0), en=(0.0, 0.0, 1.0),
                        kt=1e-160, gammat=0.3, fn=1.0, mu=-0.5)])
    res = call(a)
    assert res.sliding[0] and np.isfinite(res.ft).all() and np.isfinite(res.shear).all()
    assert np.array_equal(res.ft[:, 0], [0.5, 0.0, 0.0])  # reversed, of size |mu Fn|
    assert np.array_equal(res.shear[:, 0], [-0.5 / 1e-160, 0.0, 0.0])


def test_zero_shear_while_sliding_keeps_the_shear_and_gives_no_force() -> None:
    """LIGGGHTS: |s| = 0 in the sliding branch sets Ft = 0 (mu < 0 only); s is kept."""
    a = as_arrays([dict(shear=(1e-170, 0.0, 0.0), vtr=(0.0, 0.0, 0.0), en=(0.0, 0.0, 1.0),
                        kt=1e4, gammat=0.3, fn=1.0, mu=-0.5)])  # s.s underflows to 0
    for update in (False, True):
        res = call(a, update_history=update)
        assert res.sliding[0] and np.array_equal(res.ft, np.zeros((3, 1)))
        assert np.array_equal(res.shear, a["shear"])


def test_scalar_parameters_broadcast() -> None:
    cs = [dict(shear=(1e-6, -2e-6, 3e-6), vtr=(1.0, 2.0, 3.0), en=(0.0, 0.6, 0.8), kt=1e4,
               gammat=0.3, fn=1.0, mu=0.4)] * 3
    a = as_arrays(cs)
    res = call(dict(a, kt=1e4, gammat=0.3, fn=1.0, mu=0.4))
    want = call(a)
    assert np.array_equal(res.ft, want.ft) and np.array_equal(res.shear, want.shear)


# --- boundary validation ---------------------------------------------------------


def _valid(m: int = 4) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(0)
    return {"shear": rng.normal(size=(3, m)) * 1e-6, "vtr": rng.normal(size=(3, m)),
            "en": np.tile([[0.0], [0.0], [1.0]], m), "kt": np.full(m, 1e4),
            "gammat": np.full(m, 0.3), "fn": np.ones(m), "mu": np.full(m, 0.4)}


def test_wrong_layout_names_the_argument_and_the_fix() -> None:
    a = _valid(5)
    with pytest.raises(InputError, match=r"`vtr` must have shape \(3, m\).*\.T"):
        call(dict(a, vtr=a["vtr"].T))
    with pytest.raises(InputError, match=r"`en` has 4 contacts but `shear` has 5"):
        call(dict(a, en=a["en"][:, :4]))
    with pytest.raises(InputError, match=r"`mu` must be a scalar or have shape \(5,\)"):
        call(dict(a, mu=np.ones(3)))


@pytest.mark.parametrize("name", [*VEC_KEYS, *SCALAR_KEYS])
def test_non_finite_input_names_the_argument_and_the_contact(name: str) -> None:
    a = _valid()
    bad = a[name].copy()
    if bad.ndim == 2:
        bad[1, 2] = np.nan
    else:
        bad[2] = np.inf
    with pytest.raises(InputError, match=rf"`{name}` holds NaN or inf at contact\(s\) 2;"):
        call(dict(a, **{name: bad}))
    with np.errstate(invalid="ignore"):
        call(dict(a, **{name: bad}), check_finite=False)  # the caller took responsibility


def test_non_finite_dt_is_refused() -> None:
    with pytest.raises(InputError, match="`dt` must be positive and finite"):
        history(**_valid(), dt=float("inf"))


def test_bad_out_buffers_are_refused() -> None:
    a = _valid()
    good = (np.empty((3, 4)), np.empty((3, 4)), np.empty(4, bool))
    with pytest.raises(InputError, match=r"`out` must be \(ft, shear, sliding\)"):
        call(a, out=good[:2])
    with pytest.raises(InputError, match=r"`out\.sliding` must be a bool ndarray of shape"):
        call(a, out=(good[0], good[1], np.empty(4)))
    with pytest.raises(InputError, match=r"`out\.ft` must be a float64 ndarray of shape"):
        call(a, out=(np.empty((4, 3)), good[1], good[2]))
    ro = np.empty((3, 4))
    ro.flags.writeable = False
    with pytest.raises(InputError, match=r"`out\.ft` is read-only"):
        call(a, out=(ro, good[1], good[2]))
    with pytest.raises(InputError, match=r"`out\.ft` and `out\.sliding` must not share"):
        call(a, out=(a["vtr"], good[1], good[2]))
    with pytest.raises(InputError, match=r"`out\.shear` may only be the input `shear` itself"):
        call(a, out=(good[0], a["shear"][:, ::-1], good[2]))
    with pytest.raises(InputError, match=r"`out\.shear` may only be the input `shear` itself"):
        call(a, out=(good[0], a["en"], good[2]))
    with pytest.raises(InputError, match=r"must not share memory"):
        call(a, out=(good[0], good[0], good[2]))


# --- LIGGGHTS 3.8.0 reference: pair_mixed_on -------------------------------------

CASE = "pair_mixed_on"
RTOL = 1e-10


def _pair_state(name: str, *, half_step: bool) -> dict[str, np.ndarray]:
    """Contact geometry, vtr and Hertz coefficients of the pair at every output step.

    ``half_step``: the velocities at which LIGGGHTS evaluated the step's forces
    (undoing the final half-kick stored in ``traj.csv``, as test_reference_pairs.py
    does); otherwise the end-of-step ones (``compute pair/gran/local``).
    Geometry and vtr in LIGGGHTS' order of operations (spec 2.1, 2.3).
    """
    c = case(name)
    traj = table(name, "traj.csv")
    dtf = 0.5 * c["dt"]
    x, v, om, r, m = {}, {}, {}, {}, {}
    for k in ("1", "2"):
        m[k], r[k] = traj[f"mass_{k}"], traj[f"radius_{k}"]
        x[k], v[k], om[k] = (traj.vec(s, f"_{k}") for s in ("", "v", "omega"))
        if half_step:
            v[k] = v[k] - dtf / m[k] * traj.vec("f", f"_{k}")
            om[k] = om[k] - (dtf / 0.4) / (r[k] * r[k] * m[k]) * traj.vec("tq", f"_{k}")
    delta = x["1"] - x["2"]
    rsq = delta[0] * delta[0] + delta[1] * delta[1] + delta[2] * delta[2]
    dist = np.sqrt(rsq)
    rinv = 1.0 / dist
    en = delta * rinv
    overlap = (r["1"] + r["2"]) - dist
    vr = v["1"] - v["2"]
    vn = vr[0] * en[0] + vr[1] * en[1] + vr[2] * en[2]
    vt = vr - vn * en
    cri, crj = r["1"] - 0.5 * overlap, r["2"] - 0.5 * overlap
    wr = (cri * om["1"] + crj * om["2"]) * rinv
    dx, dy, dz = delta
    vtr = np.stack([vt[0] - (dz * wr[1] - dy * wr[2]),
                    vt[1] - (dx * wr[2] - dz * wr[0]),
                    vt[2] - (dy * wr[0] - dx * wr[1])])
    d = c["derived"]
    log_e = math.log(d["e_pair"])
    beta = log_e / math.sqrt(log_e * log_e + math.pi * math.pi)
    meff = m["1"] * m["2"] / (m["1"] + m["2"])
    reff = r["1"] * r["2"] / (r["1"] + r["2"])
    normal = hertz(overlap, vn, reff, meff, d["Yeff_pair"], d["Geff_pair"], beta)
    return {"step": traj["step"].astype(int), "en": en, "vtr": vtr, "kt": normal.kt,
            "gammat": normal.gammat, "fn": normal.fn}


def test_shear_history_chained_from_zero_matches_liggghts() -> None:
    """The kernel's own shear, carried over steps 1..199, follows LIGGGHTS' ``shear*``.

    Undoing the half-kick loses ~1 ulp of v and omega (~1e-17 m/s in vtr), i.e.
    ~1e-22 m per step against shears of ~1e-6 m: 1e-10 of the column maximum is
    the contract, the measured agreement is printed (``-rA``).
    """
    s = _pair_state(CASE, half_step=True)
    contacts = table(CASE, "contacts.csv")
    expected = contacts.vec("shear")
    assert np.array_equal(contacts["step"], s["step"]) and np.all(expected[:, 0] == 0.0)
    n_max = int(np.flatnonzero(np.diff(s["step"]) != 1)[0])  # last step dumped every step
    assert n_max >= 199
    mu = case(CASE)["derived"]["mu_pair"]
    shear = np.zeros((3, 1))
    ft, sliding = np.empty((3, 1)), np.empty(1, bool)
    err = 0.0
    n_sliding = 0
    scale = np.abs(expected[:, : n_max + 1]).max(axis=1)
    for n in range(1, n_max + 1):
        sl = slice(n, n + 1)
        history(shear, s["vtr"][:, sl], s["en"][:, sl], s["kt"][sl], s["gammat"][sl],
                s["fn"][sl], mu, dt=case(CASE)["dt"], out=(ft, shear, sliding))
        n_sliding += int(sliding[0])
        err = max(err, float((np.abs(shear[:, 0] - expected[:, n]) / scale).max()))
        assert np.all(np.abs(shear[:, 0] - expected[:, n]) <= RTOL * scale), f"step {n}"
    print(f"{CASE}: shear chained over {n_max} steps, max error / column max = {err:.2e}, "
          f"{n_sliding} sliding steps")


def test_force_without_history_update_matches_compute_pair_gran_local() -> None:
    """``contacts.csv`` force = Fn en + Ft re-evaluated at the end of each step with the
    stored shear and ``update_history`` off (no vtr dt increment)."""
    s = _pair_state(CASE, half_step=False)
    contacts = table(CASE, "contacts.csv")
    shear = contacts.vec("shear")
    res = history(shear, s["vtr"], s["en"], s["kt"], s["gammat"], s["fn"],
                  case(CASE)["derived"]["mu_pair"], dt=case(CASE)["dt"], update_history=False)
    assert np.array_equal(res.shear, shear)
    force = s["fn"] * s["en"] + res.ft
    dumped = contacts.vec("f")
    err = np.abs(force - dumped).max() / np.abs(dumped).max()
    print(f"{CASE}: re-evaluated contact force error / max = {err:.2e}")
    assert err <= RTOL
