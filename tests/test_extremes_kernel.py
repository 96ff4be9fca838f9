"""The contact kernels at the extremes of issue 4, item 3 (``docs/stability.md``).

Every extreme of the issue that a kernel sees gets a named test, and one hypothesis
property drives the whole chain ``pair_inputs -> hertz/hooke -> history -> epsd3`` over
all the ranges at once: rmu 0, 1e-8, 1, 10; eta_r 0, 1, 10; the prefactor 1 to 1e4; Fn
exactly 0, tiny, subnormal, tensile; overlaps 1e-12 R to 0.1 R; radius ratios up to 1e3
and mass ratios up to 1e6; relative rotations exactly parallel to the normal, zero and
1e6 rad/s; stored torques exactly at the cap; subnormal numbers anywhere. What the
ordinary ranges need is in ``test_rolling_kernel.py`` and ``test_tangential_kernel.py``.

Tolerances
----------
Oracle (``tests/oracle.py``, the scalar transliteration of LIGGGHTS): ``1e-12`` of the
scale of the terms of each contact, as in ``test_rolling_kernel.py`` (the kernel is
bit-identical with this NumPy build; another build may sum or fuse differently by a few
ulp of the terms), plus ``4 s`` with ``s = 4.9e-324`` the subnormal spacing, because a
result in the subnormal range is rounded to a multiple of ``s`` by every operation.

The cap (:func:`cap_bound`): the stored spring torque of a contact obeys

``|M_stored| <= M_max (1 + 8 eps) + (|M| + 2) s``,

``M = M_hist + k_r dt w_t`` the trial torque and ``M_max = |Fn| R rmu`` computed as the
kernel does. Where ``|M| > M_max`` the kernel stores ``M f`` with ``f = M_max / |M|``:
``|M|`` from ``sqrt(M.M)`` errs by at most 3.5 units of roundoff ``u = eps/2`` (three
products and two sums, then the square root), ``f`` and each ``M_k f`` by one more each,
so ``|M f| = M_max (1 + 5.5 u)``; the test's own norm adds ~2 u: 8 eps is this 7.5 u
with a factor 2 to spare. Where ``f`` itself is subnormal (``M_max < 2.2e-308 |M|``) it
is rounded to a multiple of ``s``, an absolute error of up to ``s/2`` in ``f`` and so of
``|M| s/2`` in the torque, and every component of a subnormal torque is rounded by up to
``s/2``: the ``(|M| + 2) s`` term, twice both. Where ``M.M`` underflows (``|M| <
sqrt(tiny) = 1.49e-154 N m``) the strict test ``|M| > M_max`` is decided on a rounded
``|M|`` (zero when every square underflows), so the torque may be kept as it is: then
the bound is ``|M| (1 + 4 eps) + 2 s`` instead. LIGGGHTS computes the same numbers
(its ``vectorMag3D`` underflows alike); the oracle agrees to the bit on all of it.
"""

from __future__ import annotations

import itertools
import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from epsd3.errors import InputError
from epsd3.laws.normal import hertz, hooke
from epsd3.laws.rolling import ROLLING_INERTIA_FACTOR, epsd3, pair_inputs, wall_inputs
from epsd3.laws.tangential import history
from epsd3.testing.strategies import (
    EXTREME_ETA_R,
    EXTREME_RMU,
    extreme_rolling_contact,
    log_uniform,
)
from oracle import epsd3_scalar, history_scalar

EPS = np.finfo(float).eps
SUB = np.finfo(float).smallest_subnormal  # s = 4.9e-324
TINY = np.finfo(float).tiny  # 2.2e-308
SQRT_TINY = math.sqrt(TINY)  # 1.49e-154: below it |M|^2 underflows
TOL = 1e-12

#: The extremes of the issue.
RMU, ETA_R = EXTREME_RMU, EXTREME_ETA_R
K_FAC = [1.0, 2.25, 1e2, 1e4]
#: A typical contact: Hertz R* = 1 cm, overlap 1e-4 m, Y* = 5.5e6 Pa; I_r = 1.4 m R^2.
KN, R_EFF, I_R, DT = 4.0 / 3.0 * 5.5e6 * math.sqrt(1e-6), 0.01, 1.4e-6, 1e-5
FLAGS = [dict(torsion_torque=t, update_history=u) for t in (False, True) for u in (True, False)]

SCALARS = ("kn", "fn", "r_eff", "i_r", "rmu", "eta_r")


# --- helpers ----------------------------------------------------------------------


def norms(v: np.ndarray) -> np.ndarray:
    """Column-wise 2-norms of (3, m), scaled first so that nothing under- or overflows."""
    scale = np.abs(v).max(axis=0) if v.size else np.zeros(v.shape[1])
    safe = np.where(scale > 0, scale, 1.0)
    return scale * np.sqrt(((v / safe) ** 2).sum(axis=0))


def trial_torque(a: dict[str, np.ndarray], k_fac: float, dt: float, torsion: bool) -> np.ndarray:
    """``M_hist + k_r dt w_t`` with the kernel's order of operations (spec 5.3, steps 1-3)."""
    w, en = a["w"], a["en"]
    wt = w if torsion else w - en * ((w[0] * en[0] + w[1] * en[1]) + w[2] * en[2])
    kr = a["kn"] * k_fac * a["rmu"] * a["rmu"] * a["r_eff"] * a["r_eff"]
    return a["m_hist"] + wt * (kr * dt)


def cap(a: dict[str, np.ndarray]) -> np.ndarray:
    """``M_max = |Fn| R rmu`` in the kernel's order."""
    return np.abs(a["fn"]) * a["r_eff"] * a["rmu"]


def cap_bound(a: dict[str, np.ndarray], k_fac: float, dt: float, torsion: bool) -> np.ndarray:
    """Largest stored spring torque the kernel may return (module notes)."""
    mt = norms(trial_torque(a, k_fac, dt, torsion))
    bound = cap(a) * (1 + 8 * EPS) + (mt + 2) * SUB
    return np.where(mt < SQRT_TINY, np.maximum(bound, mt * (1 + 4 * EPS) + 2 * SUB), bound)


def coefficients(a: dict[str, np.ndarray], k_fac: float, dt: float) -> np.ndarray:
    """``k_r dt + C_r`` (N m s/rad): what multiplies ``w_t`` in the torque."""
    kr = a["kn"] * k_fac * a["rmu"] * a["rmu"] * a["r_eff"] * a["r_eff"]
    return kr * dt + a["eta_r"] * 2 * np.sqrt(a["i_r"] * kr)


def term_scale(a: dict[str, np.ndarray], k_fac: float, dt: float) -> np.ndarray:
    """``|M_hist|_1 + (k_r dt + C_r) |w|_1``: the size of what a contact sums."""
    return (np.abs(a["m_hist"]).sum(axis=0)
            + coefficients(a, k_fac, dt) * np.abs(a["w"]).sum(axis=0))


def batch(rows: list[dict]) -> dict[str, np.ndarray]:
    """Struct of arrays from a list of per-contact dicts."""
    out = {k: np.array([r[k] for r in rows], dtype=float).reshape(-1, 3).T.copy()
           for k in ("w", "en", "m_hist")}
    out.update({k: np.array([r[k] for r in rows], dtype=float) for k in SCALARS})
    return out


def run(a: dict[str, np.ndarray], *, k_fac: float, dt: float = DT, **flags):
    """The kernel with every floating-point trap armed and every warning an error."""
    with warnings.catch_warnings(), np.errstate(all="raise"):
        warnings.simplefilter("error")
        return epsd3(**a, k_fac=k_fac, dt=dt, **flags)


def oracle(a: dict[str, np.ndarray], k_fac: float, dt: float, **flags
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(torque, m_hist, capped)`` of the scalar oracle, contact by contact."""
    rows = [epsd3_scalar(*args, k_fac, dt, **flags)
            for args in zip(*(a[n].T.tolist() for n in ("w", "en", "m_hist")),
                            *(a[n].tolist() for n in SCALARS), strict=True)]
    m = len(rows)
    return (np.array([r[0] for r in rows]).reshape(m, 3).T,
            np.array([r[1] for r in rows]).reshape(m, 3).T, np.array([r[2] for r in rows], bool))


def check(a: dict[str, np.ndarray], *, k_fac: float, dt: float = DT,
          torsion_torque: bool = False, update_history: bool = True, against_oracle: bool = True):
    """Run the kernel and assert every invariant the extremes must keep; return the result.

    Finite outputs; the oracle's values; the cap bound on the stored (updated) history and
    on the torque of capped contacts; no dashpot at full mobilisation; an untouched
    history without update; torsion removed (torque perpendicular to en to rounding).
    ``against_oracle=False`` skips the (slow, scalar) oracle for batches another test
    already compared.
    """
    fl = dict(torsion_torque=torsion_torque, update_history=update_history)
    res = run(a, k_fac=k_fac, dt=dt, **fl)
    assert np.isfinite(res.torque).all() and np.isfinite(res.m_hist).all()
    scale = term_scale(a, k_fac, dt)
    if against_oracle:
        torque, hist, capped = oracle(a, k_fac, dt, **fl)
        tol = TOL * scale + 4 * SUB
        assert np.array_equal(res.capped, capped), "mobilisation state"
        assert np.all(np.abs(res.torque - torque) <= tol), "torque"
        assert np.all(np.abs(res.m_hist - hist) <= tol), "history"
    bound = cap_bound(a, k_fac, dt, torsion_torque)
    assert np.all(norms(res.torque[:, res.capped]) <= bound[res.capped])
    if update_history:
        assert np.all(norms(res.m_hist) <= bound)
        assert np.array_equal(res.torque[:, res.capped], res.m_hist[:, res.capped])
    else:
        assert np.array_equal(res.m_hist, a["m_hist"])
    if not torsion_torque:  # without a history, nothing along en survives but rounding
        fresh = run(dict(a, m_hist=np.zeros_like(a["m_hist"])), k_fac=k_fac, dt=dt, **fl)
        along = np.abs((fresh.torque * a["en"]).sum(axis=0))
        # w_t . en is (w.en)(1 - |en|^2) plus rounding: a few ulp of |w|, times the
        # coefficients k_r dt and C_r (as in test_rolling_kernel.py); a subnormal w_t is
        # rounded by up to s/2 per operation, an absolute error times the same coefficients
        assert np.all(along <= 16 * EPS * scale + 8 * SUB * (1 + coefficients(a, k_fac, dt)))
    return res


# --- the edge batch: every extreme of w, history, Fn and kn in one batch -----------

EN = {"axis": (0.0, 0.0, 1.0), "oblique": (0.36, 0.48, 0.8)}


def edge_batch(rmu: float, eta_r: float) -> dict[str, np.ndarray]:
    """The product of the extremes of w, the stored torque, Fn, kn and the normal.

    w: zero, generic, parallel to en, 1e6 rad/s across and along en, subnormal. Stored
    torque: zero, half the cap, exactly the cap (one component equal to ``M_max`` as the
    kernel computes it), beyond the cap (a history from a step with a larger Fn),
    subnormal. Fn: 0, subnormal, tiny, tensile tiny and unit, unit, large. kn: 0 (a contact
    at zero overlap) and a typical Hertz value.
    """
    rows = []
    for (en_name, en), w_kind, h_kind, fn, kn in itertools.product(
            EN.items(), ["zero", "generic", "parallel", "huge", "huge_parallel", "subnormal"],
            ["zero", "half", "at_cap", "beyond", "subnormal"],
            [0.0, 5e-324, 1e-310, 1e-300, 1e-30, -1e-300, -1.0, 1.0, 1e3], [0.0, KN]):
        if kn == 0.0 and fn not in (0.0, 1e-30):  # zero overlap: Fn is 0 or a dashpot's
            continue
        e = np.array(en)
        across = np.cross(e, [1.0, 0.0, 0.0]) if en_name == "axis" else np.cross(e, [0, 0, 1.0])
        across /= np.linalg.norm(across)
        w = {"zero": np.zeros(3), "generic": np.array([3.0, -2.0, 1.0]), "parallel": -7.0 * e,
             "huge": 1e6 * across, "huge_parallel": 1e6 * e,
             "subnormal": np.array([5e-324, -2e-323, 1e-320])}[w_kind]
        m_max = float(np.abs(fn) * R_EFF * rmu)
        h = {"zero": np.zeros(3), "half": 0.5 * m_max * across, "at_cap": [m_max, 0.0, 0.0],
             "beyond": [0.0, 3.0 * m_max, 0.0], "subnormal": [1e-315, 0.0, -5e-324]}[h_kind]
        rows.append(dict(w=tuple(w), en=en, m_hist=tuple(h), kn=kn, fn=fn, r_eff=R_EFF,
                         i_r=I_R, rmu=rmu, eta_r=eta_r))
    return batch(rows)


@pytest.mark.parametrize("k_fac", K_FAC)
@pytest.mark.parametrize("eta_r", ETA_R)
@pytest.mark.parametrize("rmu", RMU)
def test_every_extreme_keeps_the_invariants(rmu: float, eta_r: float, k_fac: float) -> None:
    """rmu x eta_r x prefactor over the edge batch, torsion on/off, with/without update."""
    a = edge_batch(rmu, eta_r)
    for fl in FLAGS:
        check(a, k_fac=k_fac, **fl)


# --- rmu and the prefactor -----------------------------------------------------------


@pytest.mark.parametrize("eta_r", ETA_R)
@pytest.mark.parametrize("k_fac", K_FAC)
def test_rmu_zero_gives_exactly_zero_torque_and_history(k_fac: float, eta_r: float) -> None:
    """rmu = 0: k_r = 0 and M_max = 0, so every torque and history is exactly zero, except a
    history below 1.49e-154 N m, whose square underflows: kept as it is (as LIGGGHTS)."""
    a = edge_batch(0.0, eta_r)
    a["m_hist"][:, ::3] = [[1e-3], [-2e-3], [0.0]]  # histories of a type pair with rmu > 0
    kept = norms(a["m_hist"]) < SQRT_TINY
    assert kept.any() and (~kept).any()
    for fl in FLAGS:
        res = check(a, k_fac=k_fac, **fl)
        assert np.array_equal(res.torque[:, ~kept], np.zeros((3, int((~kept).sum()))))
        assert np.array_equal(res.torque[:, kept], a["m_hist"][:, kept])


@pytest.mark.parametrize("k_fac", K_FAC)
@pytest.mark.parametrize("rmu", RMU[1:])
def test_the_cap_is_reached_at_the_mobilisation_angle(rmu: float, k_fac: float) -> None:
    """A fresh contact turned by theta in one step: elastic (M = k_r theta) below
    theta_cap = M_max / k_r = |Fn| / (k_fac kn rmu R), capped (|M| = M_max) above it, for
    every rmu and prefactor; theta_cap spans 1.4e9 rad (rmu 1e-8, k_fac 1) to 1.4e-7 rad
    (rmu 10, k_fac 1e4)."""
    fn = 1.0
    kr = KN * k_fac * rmu * rmu * R_EFF * R_EFF
    theta_cap = fn * R_EFF * rmu / kr
    rows = [dict(w=(0.0, f * theta_cap / DT, 0.0), en=(0.0, 0.0, 1.0), m_hist=(0.0, 0.0, 0.0),
                 kn=KN, fn=fn, r_eff=R_EFF, i_r=I_R, rmu=rmu, eta_r=0.0) for f in (0.5, 2.0)]
    res = check(batch(rows), k_fac=k_fac)
    assert res.capped.tolist() == [False, True]
    m_max = fn * R_EFF * rmu
    assert math.isclose(res.torque[1, 0], 0.5 * m_max, rel_tol=4 * EPS)
    assert math.isclose(res.torque[1, 1], m_max, rel_tol=4 * EPS)


@pytest.mark.parametrize("eta_r", ETA_R)
def test_rolling_dashpot_acts_below_the_cap_only(eta_r: float) -> None:
    """eta_r 0, 1, 10: below the cap the torque is the spring plus C_r w_t with C_r = eta_r
    2 sqrt(I_r k_r); at the cap it is the spring alone. The damped total is not re-capped
    (LIGGGHTS): with eta_r = 10 it exceeds M_max while the stored spring does not."""
    rmu, k_fac, fn = 0.1, 2.25, 1.0
    m_max = fn * R_EFF * rmu
    kr = KN * k_fac * rmu * rmu * R_EFF * R_EFF
    w_small = 0.05 * m_max / (kr * DT)  # the spring grows by 5 % of the cap this step
    rows = [dict(w=(w_small, 0.0, 0.0), en=(0.0, 0.0, 1.0), m_hist=(0.9 * m_max, 0.0, 0.0),
                 kn=KN, fn=fn, r_eff=R_EFF, i_r=I_R, rmu=rmu, eta_r=eta_r),
            dict(w=(1e3 * w_small, 0.0, 0.0), en=(0.0, 0.0, 1.0), m_hist=(0.9 * m_max, 0, 0),
                 kn=KN, fn=fn, r_eff=R_EFF, i_r=I_R, rmu=rmu, eta_r=eta_r)]
    res = check(batch(rows), k_fac=k_fac)
    assert res.capped.tolist() == [False, True]
    c_r = eta_r * 2 * math.sqrt(I_R * kr)
    assert math.isclose(res.torque[0, 0] - res.m_hist[0, 0], c_r * w_small, rel_tol=1e-12,
                        abs_tol=1e-12 * m_max)
    assert res.torque[0, 1] == res.m_hist[0, 1]  # no dashpot at full mobilisation
    if eta_r == 10.0:
        assert abs(res.torque[0, 0]) > m_max >= abs(res.m_hist[0, 0])


# --- the normal force: exactly 0, tiny, subnormal, tensile -----------------------------


def test_fn_exactly_zero_gives_a_zero_cap_and_a_zero_torque() -> None:
    """Fn = 0: M_max = 0, so every trial torque that is not zero is capped to zero, torque
    and history alike, with or without torsion and dashpot (below 1.49e-154 N m the
    trial torque is kept: its square underflows, see the module notes)."""
    for rmu, eta_r, k_fac in itertools.product(RMU[1:], ETA_R, K_FAC):
        a = edge_batch(rmu, eta_r)
        zero = a["fn"] == 0.0
        for fl in FLAGS:
            res = check(a, k_fac=k_fac, against_oracle=False, **fl)
            mt = norms(trial_torque(a, k_fac, DT, fl["torsion_torque"]))
            big = zero & (mt >= SQRT_TINY)
            assert big.sum() >= 10
            assert res.capped[big].all()
            assert np.array_equal(res.torque[:, big], np.zeros((3, int(big.sum()))))


def test_fn_zero_with_an_exactly_zero_trial_torque_keeps_the_dashpot() -> None:
    """The one way to a torque at Fn = 0: the history exactly cancels this step's spring
    increment, M = 0, and 0 > 0 is false, so the contact is not capped and the dashpot
    C_r w_t acts (LIGGGHTS does the same)."""
    rows = [dict(w=(2.0, 0.0, 0.0), en=(0.0, 0.0, 1.0), m_hist=(-1.0, 0.0, 0.0), kn=1.0,
                 fn=0.0, r_eff=1.0, i_r=4.0, rmu=1.0, eta_r=0.5)]
    res = check(batch(rows), k_fac=1.0, dt=0.5)  # k_r dt w_t = (1, 0, 0) exactly
    assert not res.capped[0]
    assert res.m_hist[:, 0].tolist() == [0.0, 0.0, 0.0]
    assert res.torque[:, 0].tolist() == [0.5 * 2 * math.sqrt(4.0) * 2.0, 0.0, 0.0]


@pytest.mark.parametrize("fn", [1e-30, 1e-300, 1e-310, 5e-324, 1.0, 1e3])
def test_tensile_fn_is_capped_by_its_magnitude(fn: float) -> None:
    """M_max = |Fn| R rmu: a tensile Fn gives the bits of the compressive one, down to
    subnormal magnitudes (the cap is then rounded to the subnormal spacing or to 0)."""
    for rmu, eta_r in itertools.product(RMU, ETA_R):
        a = edge_batch(rmu, eta_r)
        a["fn"][:] = fn
        b = dict(a, fn=-a["fn"])
        for fl in FLAGS:
            pos = check(a, k_fac=2.25, against_oracle=fl == FLAGS[0], **fl)
            neg = check(b, k_fac=2.25, against_oracle=False, **fl)
            for f in ("torque", "m_hist", "capped"):
                assert np.array_equal(getattr(pos, f), getattr(neg, f))


# --- the stored torque exactly at the cap -----------------------------------------------


@pytest.mark.parametrize("rmu", RMU[1:])
def test_stored_torque_exactly_at_the_cap(rmu: float) -> None:
    """|M_hist| = M_max exactly (``sqrt(x*x) == x`` in IEEE arithmetic): without rotation
    it is not capped (the test is strict) and comes back bit for bit; turned one ulp-sized
    step outward it is capped back onto the cap, turned inward it stays elastic."""
    fn = 0.7
    m_max = fn * R_EFF * rmu
    kr = KN * 2.25 * rmu * rmu * R_EFF * R_EFF
    nudge = 1e-6 * m_max / (kr * DT)
    rows = [dict(w=(s * nudge, 0.0, 0.0), en=(0.0, 0.0, 1.0), m_hist=(m_max, 0.0, 0.0),
                 kn=KN, fn=fn, r_eff=R_EFF, i_r=I_R, rmu=rmu, eta_r=eta)
            for s in (0.0, 1.0, -1.0) for eta in (0.0, 10.0)]
    a = batch(rows)
    assert float(norms(a["m_hist"])[0]) == m_max == float(cap(a)[0])
    res = check(a, k_fac=2.25)
    assert res.capped.tolist() == [False, False, True, True, False, False]
    assert np.array_equal(res.torque[:, :2], a["m_hist"][:, :2])  # w = 0: no dashpot either
    assert np.array_equal(res.m_hist[:, :2], a["m_hist"][:, :2])
    assert np.all(np.abs(norms(res.m_hist[:, 2:4]) / m_max - 1) <= 8 * EPS)
    assert np.all(norms(res.m_hist[:, 4:]) < m_max)


# --- the relative rotation: parallel to the normal, zero, 1e6 rad/s ---------------------


@pytest.mark.parametrize("magnitude", [1e-300, 1.0, 1e6])
def test_rotation_parallel_to_the_normal(magnitude: float) -> None:
    """Torsion off: w = s en is removed, exactly for an axis normal (w.en = s) and to a
    few ulp of k_r dt |w| for an oblique one. Torsion on: a twisting torque along en,
    the spring k_r dt w below the cap, capped at once at 1e6 rad/s."""
    rows = [dict(w=tuple(magnitude * np.array(en)), en=en, m_hist=(0.0, 0.0, 0.0), kn=KN,
                 fn=1.0, r_eff=R_EFF, i_r=I_R, rmu=0.1, eta_r=eta)
            for en in EN.values() for eta in (0.0, 1.0)]
    a = batch(rows)
    off = check(a, k_fac=2.25, torsion_torque=False)
    assert np.array_equal(off.torque[:, :2], np.zeros((3, 2)))  # the axis normal: exact
    assert np.array_equal(off.m_hist[:, :2], np.zeros((3, 2)))
    assert np.all(norms(off.torque) <= 16 * EPS * term_scale(a, 2.25, DT) + 8 * SUB)
    on = check(a, k_fac=2.25, torsion_torque=True)
    assert on.capped.all() == (magnitude == 1e6)  # k_r dt |w| = 1.65e-7 |w| N m, cap 1e-3
    # w = s en rounded per component: the torque is along en to a few ulp
    assert np.all(norms(np.cross(on.torque.T, a["en"].T).T) <= 8 * EPS * norms(on.torque))
    assert np.all((on.torque * a["en"]).sum(axis=0) > 0)  # along +w


def test_zero_rotation_returns_the_history() -> None:
    """w = 0: M = M_hist. Below the cap the torque and the history are the stored torque
    bit for bit (no increment, no dashpot); beyond it (Fn fell since the last step) both
    are scaled onto the new cap."""
    for rmu, eta_r in itertools.product(RMU, ETA_R):
        a = edge_batch(rmu, eta_r)
        still = np.all(a["w"] == 0.0, axis=0)
        res = check(a, k_fac=2.25, against_oracle=False)
        inside = still & ~res.capped
        assert inside.any()
        assert np.array_equal(res.torque[:, inside], a["m_hist"][:, inside])
        assert np.array_equal(res.m_hist[:, inside], a["m_hist"][:, inside])
        beyond = still & res.capped & (norms(a["m_hist"]) >= SQRT_TINY) & (cap(a) >= TINY)
        assert np.all(np.abs(norms(res.m_hist[:, beyond]) / cap(a)[beyond] - 1) <= 8 * EPS)


@pytest.mark.parametrize("torsion", [False, True])
@pytest.mark.parametrize("eta_r", ETA_R)
def test_1e6_rad_per_s_is_capped_at_once(eta_r: float, torsion: bool) -> None:
    """A fresh contact of a typical sphere on a plane (R 1 cm, Fn = m g = 0.1 N) turned at
    1e6 rad/s in any direction: k_r dt |w| = 1650 M_max, so capped in the first call, |M|
    equal to the cap to 8 eps, no dashpot, finite."""
    rng = np.random.default_rng(3)
    dirs = rng.normal(size=(3, 64))
    dirs /= np.linalg.norm(dirs, axis=0)
    m = dirs.shape[1]
    a = {"w": 1e6 * dirs, "en": np.tile([[0.0], [0.0], [1.0]], m), "m_hist": np.zeros((3, m)),
         "kn": np.full(m, KN), "fn": np.full(m, 0.1), "r_eff": np.full(m, R_EFF),
         "i_r": np.full(m, I_R), "rmu": np.full(m, 0.1), "eta_r": np.full(m, eta_r)}
    res = check(a, k_fac=2.25, torsion_torque=torsion)
    tangential = norms(dirs[:2]) > 1e-3  # torsion off: a spin about en is removed
    capped = tangential | torsion
    assert res.capped[capped].all()
    assert np.all(np.abs(norms(res.torque[:, capped]) / (0.1 * R_EFF * 0.1) - 1) <= 8 * EPS)


def test_trial_torque_beyond_the_float_range_of_its_square() -> None:
    """|M| > 1.3e154 N m: M.M overflows to inf, so M_max/|M| = 0 and the torque is 0
    (finite, within the cap), as in LIGGGHTS; no realistic contact comes near it."""
    a = batch([dict(w=(0.0, 0.0, 0.0), en=(0.0, 0.0, 1.0), m_hist=(1e160, 0.0, 0.0), kn=KN,
                    fn=1.0, r_eff=R_EFF, i_r=I_R, rmu=0.1, eta_r=0.3)])
    res = check(a, k_fac=2.25)
    assert res.capped[0] and res.torque[:, 0].tolist() == [0.0, 0.0, 0.0]


# --- subnormal numbers -----------------------------------------------------------------


SUBNORMALS = [0.0, 5e-324, 1e-323, 3e-320, 1e-315, 2.2e-308, 1e-300]


def test_subnormal_inputs_give_the_oracle_bits() -> None:
    """Every input of epsd3 subnormal or tiny at once (w, history, kn, Fn, R, I_r, rmu,
    eta_r, k_fac, dt): finite, no floating-point exception, the oracle's value to the
    subnormal spacing, the cap bound."""
    rng = np.random.default_rng(11)
    m = 300
    pick = lambda *shape: rng.choice(SUBNORMALS, size=shape) * rng.choice([-1.0, 1.0], shape)  # noqa: E731
    en = rng.normal(size=(3, m))
    en /= np.linalg.norm(en, axis=0)
    a = {"w": pick(3, m), "en": en, "m_hist": pick(3, m), "kn": np.abs(pick(m)),
         "fn": pick(m), "r_eff": np.abs(pick(m)) + 5e-324, "i_r": np.abs(pick(m)),
         "rmu": np.abs(pick(m)), "eta_r": np.abs(pick(m))}
    for k_fac, dt in ((2.25, 1e-5), (5e-324, 1e-300), (1e4, 1e-3)):
        for fl in FLAGS:
            check(a, k_fac=k_fac, dt=dt, **fl)
    # subnormal w and history against ordinary parameters
    b = dict(a, kn=np.full(m, KN), fn=np.full(m, 0.1), r_eff=np.full(m, R_EFF),
             i_r=np.full(m, I_R), rmu=np.full(m, 0.1), eta_r=np.full(m, 0.3))
    for fl in FLAGS:
        check(b, k_fac=2.25, **fl)


def test_subnormal_inputs_of_the_tangential_and_normal_kernels() -> None:
    """history: subnormal shear, velocity, kt, gammat, Fn and mu give the oracle's bits
    (to the subnormal spacing) and finite values; hertz and hooke: subnormal overlap,
    velocity, radius and mass give finite values without a floating-point exception."""
    rng = np.random.default_rng(12)
    m = 300
    pick = lambda *shape: rng.choice(SUBNORMALS, size=shape) * rng.choice([-1.0, 1.0], shape)  # noqa: E731
    en = rng.normal(size=(3, m))
    en /= np.linalg.norm(en, axis=0)
    c = {"shear": pick(3, m), "vtr": pick(3, m), "en": en, "kt": np.abs(pick(m)),
         "gammat": np.abs(pick(m)), "fn": pick(m), "mu": np.abs(pick(m))}
    for update in (True, False):
        with warnings.catch_warnings(), np.errstate(all="raise"):
            warnings.simplefilter("error")
            res = history(**c, dt=1e-5, update_history=update)
        assert np.isfinite(res.ft).all() and np.isfinite(res.shear).all()
        for k in range(m):
            ft, shear, sliding = history_scalar(
                *(tuple(c[n][:, k].tolist()) for n in ("shear", "vtr", "en")),
                *(float(c[n][k]) for n in ("kt", "gammat", "fn", "mu")), 1e-5, update)
            s1 = np.abs(c["shear"][:, k]).sum() + 1e-5 * np.abs(c["vtr"][:, k]).sum()
            f1 = c["kt"][k] * s1 + c["gammat"][k] * np.abs(c["vtr"][:, k]).sum() + abs(
                c["mu"][k] * c["fn"][k])
            assert bool(res.sliding[k]) == sliding
            assert np.abs(res.ft[:, k] - ft).max() <= TOL * f1 + 4 * SUB
            assert np.abs(res.shear[:, k] - shear).max() <= TOL * s1 + 4 * SUB
    with warnings.catch_warnings(), np.errstate(over="raise", invalid="raise", divide="raise"):
        warnings.simplefilter("error")
        overlap, vn = np.abs(pick(m)), pick(m)
        r, mass = np.abs(pick(m)) + 5e-324, np.abs(pick(m)) + 5e-324
        for res in (hertz(overlap, vn, r, mass, 5.5e6, 2.1e6, -0.2),
                    hooke(overlap, vn, r, mass, 5.5e6, -0.7, characteristic_velocity=1.0)):
            assert all(np.isfinite(f).all() for f in res)
            assert np.all(res.kn >= 0) and np.all(res.gamman >= 0)


# --- overlaps from 1e-12 R to 0.1 R --------------------------------------------------------


OVERLAP_FRACTIONS = [1e-12, 1e-9, 1e-6, 1e-3, 1e-2, 0.1]


@pytest.mark.parametrize("radius", [1e-4, 0.01, 1.0])
def test_normal_laws_over_the_overlap_range(radius: float) -> None:
    """delta = 1e-12 R ... 0.1 R: Hertz kn = 4/3 Y* sqrt(R delta), kt = 8 G* sqrt(R delta),
    Fn = kn delta at rest, increasing with delta; Hooke kn independent of delta and Fn = kn
    delta; every value finite and positive, and the rolling and tangential kernels fed
    with them keep their invariants."""
    y, g, beta, mass = 5.5e6, 2.1e6, -0.2, 1e-3
    delta = radius * np.array(OVERLAP_FRACTIONS)
    m = delta.size
    with warnings.catch_warnings(), np.errstate(all="raise"):
        warnings.simplefilter("error")
        hz = hertz(delta, np.zeros(m), radius, mass, y, g, beta)
        hk = hooke(delta, np.zeros(m), radius, mass, y, -0.7, characteristic_velocity=1.0)
    s = np.sqrt(radius * delta)
    np.testing.assert_allclose(hz.kn, 4.0 / 3.0 * y * s, rtol=4 * EPS)
    np.testing.assert_allclose(hz.kt, 8.0 * g * s, rtol=4 * EPS)
    np.testing.assert_allclose(hz.fn, hz.kn * delta, rtol=4 * EPS)
    assert np.all(np.diff(hz.fn) > 0) and np.all(np.diff(hz.kn) > 0)
    assert np.ndim(hk.kn) == 0 and np.all(np.diff(hk.fn) > 0)  # kn does not see delta
    np.testing.assert_allclose(hk.fn, hk.kn * delta, rtol=4 * EPS)
    for normal in (hz, hk):
        assert all(np.all(np.isfinite(f)) and np.all(f >= 0) for f in normal)
        rng = np.random.default_rng(5)
        a = {"w": rng.normal(0, 100, (3, m)), "en": np.tile([[0.0], [0.0], [1.0]], m),
             "m_hist": np.zeros((3, m)), "kn": np.broadcast_to(normal.kn, (m,)),
             "fn": normal.fn,
             "r_eff": np.full(m, radius), "i_r": np.full(m, 1.4 * mass * radius**2),
             "rmu": np.full(m, 0.1), "eta_r": np.full(m, 0.3)}
        for fl in FLAGS:
            check(a, k_fac=2.25, **fl)
        res = history(np.zeros((3, m)), rng.normal(0, 1, (3, m)), a["en"],
                      np.broadcast_to(normal.kt, (m,)), np.broadcast_to(normal.gammat, (m,)),
                      normal.fn, 0.5, dt=DT)
        assert np.isfinite(res.ft).all()
        sliding = res.sliding
        assert np.all(norms(res.ft[:, sliding]) <= 0.5 * normal.fn[sliding] * (1 + 8 * EPS))


# --- radius ratios up to 1e3, mass ratios up to 1e6 -----------------------------------


@pytest.mark.parametrize("dimension", [3, 2])
def test_radius_and_mass_ratios(dimension: int) -> None:
    """R_j/R_i up to 1e3 and m_j/m_i up to 1e6, each way round: R* between min(R)/2 and
    min(R), I_r between c min(m R^2)/2 and c min(m R^2), R* symmetric to the bit and I_r
    to 4 eps (``c a b/(a + b)`` rounds ``(c a) b`` and ``(c b) a`` differently), the
    documented 1/(1/(I_i + m_i R_i^2) + 1/(I_j + m_j R_j^2)) to 1e-13; Hertz and epsd3 on
    these contacts keep their invariants."""
    ratios = [(rr, mr) for rr in (1.0, 10.0, 1e3, 1e-3) for mr in (1.0, 1e3, 1e6, 1e-6)]
    ri = np.full(len(ratios), 1e-3)
    mi = np.full(len(ratios), 1e-5)
    rj = ri * np.array([r for r, _ in ratios])
    mj = mi * np.array([m for _, m in ratios])
    m = ri.size
    rng = np.random.default_rng(8)
    om_i, om_j = rng.normal(0, 50, (3, m)), rng.normal(0, 50, (3, m))
    geo = pair_inputs(om_i, om_j, ri, rj, mi, mj, dimension=dimension)
    swapped = pair_inputs(om_j, om_i, rj, ri, mj, mi, dimension=dimension)
    assert np.array_equal(swapped.r_eff, geo.r_eff)
    np.testing.assert_allclose(swapped.i_r, geo.i_r, rtol=4 * EPS, atol=0)
    assert np.array_equal(swapped.w, -geo.w)
    small_r = np.minimum(ri, rj)
    assert np.all((geo.r_eff <= small_r) & (geo.r_eff >= small_r / 2))
    c = ROLLING_INERTIA_FACTOR[dimension]
    small_a = np.minimum(mi * ri**2, mj * rj**2)
    assert np.all((geo.i_r <= c * small_a * (1 + 4 * EPS))
                  & (geo.i_r >= c * small_a / 2 * (1 - 4 * EPS)))
    ci = c - 1.0  # I = (c - 1) m R^2 about the centre
    documented = 1.0 / (1.0 / (ci * mi * ri**2 + mi * ri**2) + 1.0 / (ci * mj * rj**2 + mj * rj**2))
    np.testing.assert_allclose(geo.i_r, documented, rtol=1e-13)
    m_eff = mi * mj / (mi + mj)
    for frac in (1e-12, 1e-3, 0.1):
        normal = hertz(frac * geo.r_eff, rng.normal(0, 0.5, m), geo.r_eff, m_eff, 5.5e6, 2.1e6,
                       -0.2)
        en = rng.normal(size=(3, m))
        en /= np.linalg.norm(en, axis=0)
        a = {"w": geo.w, "en": en, "m_hist": np.zeros((3, m)), "kn": normal.kn,
             "fn": normal.fn, "r_eff": geo.r_eff, "i_r": geo.i_r, "rmu": np.full(m, 0.1),
             "eta_r": np.full(m, 0.3)}
        for fl in FLAGS:
            check(a, k_fac=2.25, **fl)


# --- one property over all the ranges at once -------------------------------------------


@settings(max_examples=60)
@given(st.lists(extreme_rolling_contact(), min_size=1, max_size=12),
       log_uniform(1.0, 1e4), log_uniform(1e-8, 1e-3), st.booleans(), st.booleans())
def test_property_over_all_the_ranges(cs: list[dict], k_fac: float, dt: float, torsion: bool,
                                      update: bool) -> None:
    """The chain of kernels on contacts drawn over every range of the issue: epsd3 keeps
    all of :func:`check` (oracle, finite, cap, torsion, no dashpot at the cap) and the
    tangential force is finite, the oracle's, and at most mu |Fn| when sliding."""
    a = batch(cs)
    check(a, k_fac=k_fac, dt=dt, torsion_torque=torsion, update_history=update)
    shear, vtr = (np.array([c[k] for c in cs]).T.copy() for k in ("shear", "vtr"))
    kt, gt, fn, mu = (np.array([c[k] for c in cs]) for k in ("kt", "gammat", "fn", "mu"))
    with warnings.catch_warnings(), np.errstate(all="raise"):
        warnings.simplefilter("error")
        res = history(shear, vtr, a["en"], kt, gt, fn, mu, dt=dt, update_history=update)
    assert np.isfinite(res.ft).all() and np.isfinite(res.shear).all()
    for k in range(len(cs)):
        ft, _, sliding = history_scalar(tuple(shear[:, k]), tuple(vtr[:, k]),
                                        tuple(a["en"][:, k]), kt[k], gt[k], fn[k], mu[k], dt,
                                        update)
        s1 = np.abs(shear[:, k]).sum() + dt * np.abs(vtr[:, k]).sum()
        scale = kt[k] * s1 + gt[k] * np.abs(vtr[:, k]).sum() + mu[k] * abs(fn[k])
        assert np.abs(res.ft[:, k] - ft).max() <= TOL * scale + 4 * SUB
        assert bool(res.sliding[k]) == sliding
    # sliding: |Ft| = mu |Fn| to the roundings of the ratio mu |Fn| / (kt |s|) and of the
    # scaling (8 eps, as the cap), plus, where the ratio is subnormal, its absolute error s/2
    # times kt |s| (twice both, as for epsd3's scale factor in the module notes)
    slide = res.sliding
    kts = kt * (norms(shear) + dt * norms(vtr))
    assert np.all(norms(res.ft[:, slide]) <= mu[slide] * np.abs(fn[slide]) * (1 + 8 * EPS)
                  + (kts[slide] + 2) * SUB)


# --- validation at the kernels' boundary --------------------------------------------------


OM = np.zeros((3, 2))


@pytest.mark.parametrize(("name", "bad"), [("omega_i", np.nan), ("omega_j", np.inf),
                                         ("radius_i", np.inf), ("radius_j", np.inf),
                                         ("mass_i", np.inf), ("mass_j", np.inf)])
def test_pair_inputs_refuse_non_finite_values_naming_them(name: str, bad: float) -> None:
    args = {"omega_i": OM, "omega_j": OM, "radius_i": [0.01, 0.01], "radius_j": [0.01, 0.01],
            "mass_i": [1.0, 1.0], "mass_j": [1.0, 1.0]}
    value = np.array(args[name], dtype=float)
    value[(0, 1) if value.ndim == 2 else 1] = bad
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InputError, match=rf"`{name}`"):
            pair_inputs(**dict(args, **{name: value}))


@pytest.mark.parametrize("name", ["omega", "radius", "mass", "overlap"])
def test_wall_inputs_refuse_non_finite_values_naming_them(name: str) -> None:
    args = {"omega": OM, "radius": [0.01, 0.01], "mass": [1.0, 1.0], "overlap": [0.0, 1e-4]}
    value = np.array(args[name], dtype=float)
    value[(0, 1) if value.ndim == 2 else 1] = np.nan if name in ("omega", "overlap") else np.inf
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InputError, match=rf"`{name}`"):
            wall_inputs(**dict(args, **{name: value}))


def test_wall_and_pair_inputs_refuse_invalid_values_naming_them() -> None:
    """What the helpers do refuse today, each naming the argument."""
    with pytest.raises(InputError, match=r"`mass_i` must be positive"):
        pair_inputs(OM, OM, 0.01, 0.01, [1.0, 0.0], 1.0)
    with pytest.raises(InputError, match=r"`radius_i` must be positive"):
        pair_inputs(OM, OM, [np.nan, 0.01], 0.01, 1.0, 1.0)
    with pytest.raises(InputError, match=r"`radius` must be positive"):
        wall_inputs(OM, [0.01, -0.01], 1.0, 0.0)
    with pytest.raises(InputError, match=r"`overlap` must satisfy"):
        wall_inputs(OM, 0.01, 1.0, [0.0, -1e-9])


@pytest.mark.parametrize("name", ["overlap", "vn", "r_eff", "m_eff"])
@pytest.mark.parametrize("law", ["hertz", "hooke"])
def test_normal_laws_refuse_invalid_values_naming_them(law: str, name: str) -> None:
    args = {"overlap": [1e-4, 1e-4], "vn": [0.0, 0.0], "r_eff": [0.01, 0.01],
            "m_eff": [1.0, 1.0]}
    for bad in (np.nan, -1.0):
        if name == "vn" and bad == -1.0:
            continue  # any finite vn is valid
        value = np.array(args[name])
        value[1] = bad
        call = dict(args, **{name: value})
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            with pytest.raises(InputError, match=rf"`{name}`"):
                if law == "hertz":
                    hertz(**call, y_eff=5.5e6, g_eff=2.1e6, beta=-0.2)
                else:
                    hooke(**call, y_eff=5.5e6, log_e=-0.7, characteristic_velocity=1.0)


@pytest.mark.parametrize("dt", [0.0, -1e-5])
@pytest.mark.parametrize("kernel", ["epsd3", "history"])
def test_kernels_refuse_a_time_step_that_is_not_positive(kernel: str, dt: float) -> None:
    """Found by this suite (dt was checked for finiteness only), fixed in the kernels."""
    z = np.zeros((3, 1))
    en = np.array([[0.0], [0.0], [1.0]])
    with pytest.raises(InputError, match="`dt`"):
        if kernel == "epsd3":
            epsd3(z, en, z, KN, 1.0, R_EFF, I_R, 0.1, 0.3, k_fac=2.25, dt=dt)
        else:
            history(z, z, en, 1e4, 1.0, 1.0, 0.5, dt=dt)


@pytest.mark.parametrize("name", ["kn", "fn", "w"])
def test_float32_mode_refuses_inputs_beyond_its_range(name: str) -> None:
    """dtype=float32: a finite float64 input beyond 3.4e38 would become inf; refused, named
    (found by this suite, fixed in the kernels)."""
    args = {"w": np.zeros((3, 1)), "en": np.array([[0.0], [0.0], [1.0]]),
            "m_hist": np.zeros((3, 1)), "kn": KN, "fn": 1.0, "r_eff": R_EFF, "i_r": I_R,
            "rmu": 0.1, "eta_r": 0.3}
    args[name] = np.full((3, 1), 1e39) if name == "w" else 1e39
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InputError, match=rf"`{name}`"):
            epsd3(**args, k_fac=2.25, dt=DT, dtype=np.float32)
