"""``rolling_friction epsd2`` and ``cdt``: the kernels, their sub-models, and LIGGGHTS 3.8.0.

Spec 5.5 and ``src/rolling_model_epsd2.h``, ``src/rolling_model_cdt.h``. Three kinds of
evidence:

* the kernels against hand-derived values, against a line-by-line transliteration of the
  LIGGGHTS headers in Python floats (identical bits: same IEEE operations in the same order),
  and properties drawn by hypothesis (the caps, the torsion removal, i <-> j symmetry);
* the sub-models everywhere epsd3 runs: the property checks with LIGGGHTS' messages, the
  time-step modes, ``epsd3 check`` and ``epsd3 tradeoff``;
* ``epsd3 run`` on a rolling sphere, a sphere kicked at rest and a two-sphere pair (torsion
  on and off) against LIGGGHTS' trajectory and contact dumps, stored by
  ``tests/make_rolling_models.py`` and, when ``liggghts`` is on PATH, run live; the Python
  stepper (``ContactModel(rolling=...)``) live on the scenes of ``tests/liggghts_scenes.py``.
"""

from __future__ import annotations

import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import epsd3
from epsd3.analysis import deviation
from epsd3.analysis.check import check_text
from epsd3.analysis.tradeoff.runner import tradeoff
from epsd3.dem.model import ContactModel, MaterialTables
from epsd3.dem.stability import advise
from epsd3.errors import InputError, MissingPropertyError
from epsd3.laws.registry import CHECK_ONLY, SUB_MODELS
from epsd3.material.properties import PropertyRegistry
from epsd3.testing.asserts import assert_dumps_close
from epsd3.testing.reference_case import reference
from epsd3.testing.strategies import rolling_model_contact
from liggghts_scenes import (
    kicked_sphere,
    pair_on_plane,
    run_epsd3,
    run_liggghts,
    simulation,
    sphere_on_plane,
)
from make_rolling_models import MODELS, SCENES, deck, dump_names, stored

LIGGGHTS = shutil.which("liggghts")
live = pytest.mark.skipif(LIGGGHTS is None, reason="the liggghts binary is not on PATH "
                          "(apt-get install liggghts)")
EPS = np.finfo(np.float64).eps
#: Rounding allowance of a norm bound: |x| is sqrt of a 3-term sum (<= 2 eps), the factor
#: M_max/|M| one division (eps/2), each scaled component one product (eps/2): 4 eps, doubled.
NORM_TOL = 8 * EPS
#: The differential contract of issue 11: 1e-12 of each column's range. Both sides do the
#: same IEEE operations in the same order, so the runs are identical bits, and the tests ask
#: for that: an order of multiplication changed (cdt's wall order for the pair's) moves a
#: column by ~1e-16 of its range only, far inside the contract.
DIFF_TOL = 1e-12


# ------------------------------------------------------------------------ LIGGGHTS, transliterated
def liggghts_cdt(w, en, kn, delta, reff, rmu, wall, torsion):
    """``RollingModel<ROLLING_CDT>::surfacesIntersect`` (lines 89-158) for one contact."""
    r = [0.0, 0.0, 0.0]
    mag = math.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
    if mag > 0.0:
        if wall:
            fn = delta * kn
            r = [rmu * fn * wk / mag * reff for wk in w]
        else:
            s = rmu * kn * delta * reff / mag
            r = [s * wk for wk in w]
        if not torsion:
            d = r[0] * en[0] + r[1] * en[1] + r[2] * en[2]
            r = [rk - ek * d for rk, ek in zip(r, en, strict=True)]
    return r


def liggghts_epsd2(w, en, hist, kt, fn, reff, rmu, dt, torsion, update):
    """``RollingModel<ROLLING_EPSD2>::calcRollTorque`` (lines 161-228): (torque, history)."""
    if torsion:
        wt = list(w)
    else:
        d = w[0] * en[0] + w[1] * en[1] + w[2] * en[2]
        wt = [wk - ek * d for wk, ek in zip(w, en, strict=True)]
    kr = kt * reff * reff
    r = [hk + (dt * kr) * wk for hk, wk in zip(hist, wt, strict=True)]
    mag = math.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2])
    cap = abs(fn) * reff * rmu
    if mag > cap:
        factor = cap / mag
        r = [rk * factor for rk in r]
    return r, (list(r) if update else list(hist))


batches = st.lists(rolling_model_contact(), min_size=0, max_size=30)


def arrays(cs: list[dict]) -> dict[str, np.ndarray]:
    out = {k: np.array([c[k] for c in cs], float).reshape(-1, 3).T.copy()
           for k in ("w", "en", "m_hist")}
    out.update({k: np.array([c[k] for c in cs], float)
                for k in ("kn", "kt", "overlap", "fn", "r_eff", "rmu")})
    return out


def call_cdt(a: dict, **kw) -> epsd3.CdtResult:
    return epsd3.cdt(a["w"], a["en"], a["kn"], a["overlap"], a["r_eff"], a["rmu"], **kw)


def call_epsd2(a: dict, **kw) -> epsd3.RollingResult:
    return epsd3.epsd2(a["w"], a["en"], a["m_hist"], a["kt"], a["fn"], a["r_eff"], a["rmu"],
                       dt=kw.pop("dt", 1e-5), **kw)


# ---------------------------------------------------------------------------- kernels: hand values
def test_cdt_hand_values_torsion_removed_from_the_torque_not_from_w() -> None:
    """|M| = rmu kn delta R = 0.25 * 2e4 * 1e-4 * 5e-3 = 2.5e-3 N m along w = (3, 4, 0)/5; the
    normal (x) part of the torque goes unless torsionTorque: (0, 2e-3, 0), not 2.5e-3 along y."""
    args = ([[3.0], [4.0], [0.0]], [[1.0], [0.0], [0.0]], 2e4, 1e-4, 5e-3, 0.25)
    for wall in (False, True):
        off = epsd3.cdt(*args, wall=wall)
        on = epsd3.cdt(*args, wall=wall, torsion_torque=True)
        np.testing.assert_allclose(off.torque[:, 0], [0.0, 2e-3, 0.0], rtol=4 * EPS,
                                   atol=4 * EPS * 2.5e-3)
        np.testing.assert_allclose(on.torque[:, 0], [1.5e-3, 2e-3, 0.0], rtol=4 * EPS)
        assert off.capped.tolist() == on.capped.tolist() == [True]
    # no rotation, no torque (and not at its limit); a stiffer spring or deeper overlap scales it
    still = epsd3.cdt(np.zeros((3, 1)), [[1.0], [0.0], [0.0]], 2e4, 1e-4, 5e-3, 0.25)
    assert still.torque.tolist() == [[0.0], [0.0], [0.0]] and not still.capped[0]


def test_epsd2_hand_values() -> None:
    """k_r = kt R^2 = 1e4 * 1e-4 = 1 N m/rad; an increment k_r dt w = 1e-4 N m below the cap
    M_max = |Fn| R rmu = 1 * 0.01 * 0.1 = 1e-3 N m; from a stored 1e-3 the trial 1.1e-3 caps."""
    w, en = [[0.0], [10.0], [0.0]], [[0.0], [0.0], [1.0]]
    fresh = epsd3.epsd2(w, en, np.zeros((3, 1)), 1e4, 1.0, 0.01, 0.1, dt=1e-5)
    np.testing.assert_allclose(fresh.torque[:, 0], [0.0, 1e-4, 0.0], rtol=4 * EPS)
    np.testing.assert_array_equal(fresh.m_hist, fresh.torque)  # no dashpot
    assert not fresh.capped[0]
    loaded = np.array([[0.0], [1e-3], [0.0]])
    capped = epsd3.epsd2(w, en, loaded, 1e4, -1.0, 0.01, 0.1, dt=1e-5)  # |Fn|: tensile too
    np.testing.assert_allclose(capped.torque[:, 0], [0.0, 1e-3, 0.0], rtol=4 * EPS)
    np.testing.assert_array_equal(capped.m_hist, capped.torque)  # the capped torque is stored
    assert capped.capped[0]
    setup = epsd3.epsd2(w, en, loaded, 1e4, 1.0, 0.01, 0.1, dt=1e-5, update_history=False)
    np.testing.assert_array_equal(setup.m_hist, loaded)  # run setup: history kept ...
    np.testing.assert_array_equal(setup.torque, capped.torque)  # ... torque with the increment
    twist = [[0.0], [0.0], [10.0]]
    for torsion, want in ((False, 0.0), (True, 1e-4)):
        got = epsd3.epsd2(twist, en, np.zeros((3, 1)), 1e4, 1.0, 0.01, 0.1, dt=1e-5,
                          torsion_torque=torsion)
        np.testing.assert_allclose(got.torque[:, 0], [0.0, 0.0, want], rtol=4 * EPS)


# ------------------------------------------------------------------------- kernels: LIGGGHTS' bits
@given(batches, st.booleans(), st.booleans())
def test_cdt_is_the_liggghts_header_to_the_bit(cs: list[dict], wall: bool, torsion: bool) -> None:
    a = arrays(cs)
    got = call_cdt(a, wall=wall, torsion_torque=torsion)
    want = [liggghts_cdt(c["w"], c["en"], c["kn"], c["overlap"], c["r_eff"], c["rmu"], wall,
                         torsion) for c in cs]
    np.testing.assert_array_equal(got.torque, np.array(want).reshape(-1, 3).T)
    # |w| as LIGGGHTS takes it: a |w| below 1e-154 squares to 0 and gives no torque
    assert got.capped.tolist() == [math.sqrt(sum(x * x for x in c["w"])) > 0 for c in cs]


@given(batches, st.booleans(), st.booleans())
def test_epsd2_is_the_liggghts_header_to_the_bit(cs: list[dict], torsion: bool,
                                                 update: bool) -> None:
    a = arrays(cs)
    got = call_epsd2(a, torsion_torque=torsion, update_history=update)
    want = [liggghts_epsd2(c["w"], c["en"], c["m_hist"], c["kt"], c["fn"], c["r_eff"],
                           c["rmu"], 1e-5, torsion, update) for c in cs]
    np.testing.assert_array_equal(got.torque, np.array([t for t, _ in want]).reshape(-1, 3).T)
    np.testing.assert_array_equal(got.m_hist, np.array([h for _, h in want]).reshape(-1, 3).T)


def test_wall_and_pair_orders_differ_in_the_last_bits() -> None:
    """Why ``cdt`` takes ``wall=``: LIGGGHTS' two products round differently (seeded draw)."""
    rng = np.random.default_rng(11)
    w, en = rng.normal(size=(3, 500)), np.array([[0.0], [0.0], [1.0]]) * np.ones(500)
    args = (w, en, rng.uniform(1e3, 1e5, 500), rng.uniform(1e-6, 1e-4, 500),
            rng.uniform(1e-3, 1e-2, 500), rng.uniform(0.01, 0.5, 500))
    pair, wall = epsd3.cdt(*args).torque, epsd3.cdt(*args, wall=True).torque
    assert not np.array_equal(pair, wall)
    np.testing.assert_allclose(pair, wall, rtol=1e-14, atol=1e-14 * np.abs(pair).max())


# ----------------------------------------------------------------------------- kernels: properties
@given(batches, st.booleans())
def test_cdt_caps_removes_torsion_and_is_antisymmetric(cs: list[dict], wall: bool) -> None:
    a = arrays(cs)
    res = call_cdt(a, wall=wall)
    size = a["rmu"] * a["kn"] * a["overlap"] * a["r_eff"]
    mag = np.sqrt((res.torque ** 2).sum(axis=0))
    normal = size > 1e-140  # below ~1e-154 squares underflow, and the norms with them
    assert np.all(mag[normal] <= size[normal] * (1 + NORM_TOL))
    assert np.all(np.abs((res.torque * a["en"]).sum(axis=0))[normal] <= NORM_TOL * size[normal])
    assert np.all(np.abs(res.torque[:, size == 0.0]) < 1e-150)  # (products in another order)
    full = call_cdt(a, wall=wall, torsion_torque=True)
    fmag = np.sqrt((full.torque ** 2).sum(axis=0))
    moving = np.sqrt((a["w"] ** 2).sum(axis=0)) > 0
    normal &= np.abs(a["w"]).max(axis=0) > 1e-150  # |w| itself exact to rounding
    np.testing.assert_allclose(fmag[moving & normal], size[moving & normal], rtol=NORM_TOL)
    assert np.all(res.torque[:, ~moving] == 0.0) and np.all(full.torque[:, ~moving] == 0.0)
    # i <-> j: w -> -w, en -> -en gives exactly -M (the torque on j is +M)
    swapped = epsd3.cdt(-a["w"], -a["en"], a["kn"], a["overlap"], a["r_eff"], a["rmu"],
                        wall=wall)
    np.testing.assert_array_equal(swapped.torque, -res.torque)


@given(batches, st.booleans())
def test_epsd2_caps_and_is_antisymmetric(cs: list[dict], torsion: bool) -> None:
    a = arrays(cs)
    res = call_epsd2(a, torsion_torque=torsion)
    cap = np.abs(a["fn"]) * a["r_eff"] * a["rmu"]
    mag = np.sqrt((res.torque ** 2).sum(axis=0))
    normal = cap > 1e-140  # below ~1e-154 squares underflow, and the norms with them
    assert np.all(mag[normal] <= cap[normal] * (1 + NORM_TOL))
    # no torque at a zero cap, unless |M| squares below the range (LIGGGHTS then sees
    # |M| = 0, not above the cap, and keeps M)
    assert np.all(np.abs(res.torque[:, cap == 0.0]) < 1e-150)
    np.testing.assert_allclose(mag[res.capped & normal], cap[res.capped & normal], rtol=NORM_TOL)
    # i <-> j: the pair stored from j's side has -M_hist (newton flag 1), -w, -en: exactly -M
    swapped = epsd3.epsd2(-a["w"], -a["en"], -a["m_hist"], a["kt"], a["fn"], a["r_eff"],
                          a["rmu"], dt=1e-5, torsion_torque=torsion)
    np.testing.assert_array_equal(swapped.torque, -res.torque)
    np.testing.assert_array_equal(swapped.m_hist, -res.m_hist)
    # torsion off: the increment from a zero history has no normal part
    if not torsion:
        inc = call_epsd2({**a, "m_hist": np.zeros_like(a["m_hist"])})
        scale = a["kt"] * a["r_eff"] ** 2 * 1e-5 * np.abs(a["w"]).sum(axis=0)
        ok = scale > 1e-140  # subnormal products lose their relative precision
        assert np.all(np.abs((inc.torque * a["en"]).sum(axis=0))[ok] <= NORM_TOL * scale[ok])


def test_out_buffers_and_float32_and_refusals() -> None:
    rng = np.random.default_rng(3)
    w, en = rng.normal(size=(3, 40)), np.tile([[0.0], [0.0], [1.0]], 40)
    hist = rng.normal(scale=1e-4, size=(3, 40))
    ref = epsd3.epsd2(w, en, hist, 1e4, 1.0, 0.01, 0.1, dt=1e-5)
    buf = hist.copy()
    got = epsd3.epsd2(w, en, buf, 1e4, 1.0, 0.01, 0.1, dt=1e-5,
                      out=(np.empty((3, 40)), buf, np.empty(40, bool)))
    np.testing.assert_array_equal(got.torque, ref.torque)
    np.testing.assert_array_equal(buf, ref.m_hist)  # updated in place
    low = epsd3.epsd2(w, en, hist, 1e4, 1.0, 0.01, 0.1, dt=1e-5, dtype=np.float32)
    assert low.torque.dtype == np.float32
    np.testing.assert_allclose(low.torque, ref.torque, rtol=1e-5, atol=1e-5 * 1e-3)
    c32 = epsd3.cdt(w, en, 1e4, 1e-4, 0.01, 0.1, dtype=np.float32)
    np.testing.assert_allclose(c32.torque, epsd3.cdt(w, en, 1e4, 1e-4, 0.01, 0.1).torque,
                               rtol=1e-6, atol=1e-6 * 1e-4)
    with pytest.raises(InputError, match="`kn`"):
        epsd3.cdt(w, en, -1.0, 1e-4, 0.01, 0.1)
    with pytest.raises(InputError, match="`overlap`"):
        epsd3.cdt(w, en, 1.0, -1e-4, 0.01, 0.1)
    bad = w.copy()
    bad[1, 7] = np.nan
    with pytest.raises(InputError, match="`w`"):
        epsd3.epsd2(bad, en, hist, 1e4, 1.0, 0.01, 0.1, dt=1e-5)
    with pytest.raises(InputError, match="`kt`"):
        epsd3.epsd2(w, en, hist, -1e4, 1.0, 0.01, 0.1, dt=1e-5)
    with pytest.raises(InputError, match="`dt`"):
        epsd3.epsd2(w, en, hist, 1e4, 1.0, 0.01, 0.1, dt=0.0)
    with pytest.raises(InputError, match=r"`cdt`: .* beyond the float64 range"):
        epsd3.cdt(w, en, 1e300, 1e-4, 0.01, 1e300)


# -------------------------------------------------------------------------------------- sub-models
def registry(*extra: str) -> PropertyRegistry:
    reg = PropertyRegistry(1)
    for name, style, values in (("youngsModulus", "peratomtype", [1e7]),
                                ("poissonsRatio", "peratomtype", [0.3]),
                                ("coefficientRestitution", "peratomtypepair", [[0.5]]),
                                ("coefficientFriction", "peratomtypepair", [[0.5]])):
        reg.set(name, style, values)
    if "rmu" in extra:
        reg.set("coefficientRollingFriction", "peratomtypepair", [[0.1]])
    return reg


@pytest.mark.parametrize(("keyword", "width"), [("epsd2", 3), ("cdt", 0)])
def test_rows_history_and_the_tables_liggghts_reads(keyword: str, width: int) -> None:
    assert ("rolling", keyword) in SUB_MODELS and keyword not in CHECK_ONLY
    model = ContactModel(rolling=keyword)
    assert model.rolling_law.history_width == width
    assert model.history_width == 3 + width  # after the tangential shear
    with pytest.raises(MissingPropertyError, match=f"rolling_model {keyword}\\b"):
        MaterialTables.from_registry(registry(), model)
    tables = MaterialTables.from_registry(registry("rmu"), model)  # no eta_r, no k_fac needed
    assert tables.rmu[1, 1] == 0.1 and tables.eta_r is None and "k_fac" not in tables.scalars


def test_check_accepts_and_refuses_with_liggghts_messages() -> None:
    for model in MODELS:
        text = deck(model, "roll")
        report = check_text(text, path=f"in.{model}")
        assert report.verdict == "accept", report.render()
        missing = "\n".join(line for line in text.splitlines()
                            if "coefficientRollingFriction" not in line)
        report = check_text(missing, path=f"in.{model}")
        assert report.refused
        # the text LIGGGHTS 3.8.0 printed for this deck (run below when it is installed)
        assert [p.message for p in report.problems] == [
            "Could not locate a fix/property storing value(s) for coefficientRollingFriction "
            f"as requested by rolling_model {model}."]


@pytest.mark.liggghts
@live
@pytest.mark.parametrize("model", MODELS)
def test_check_message_is_the_binarys(model: str, tmp_path: Path) -> None:
    text = "\n".join(line for line in deck(model, "roll").splitlines()
                     if "coefficientRollingFriction" not in line)
    (tmp_path / "in.deck").write_text(text)
    done = subprocess.run([LIGGGHTS, "-in", "in.deck", "-log", "none"], cwd=tmp_path,
                          capture_output=True, timeout=60)
    # LIGGGHTS' output may hold stray non-UTF-8 bytes (seen once after the ERROR line)
    out = done.stdout.decode("utf-8", "replace")
    error = next(line for line in out.splitlines() if line.startswith("ERROR"))
    message = check_text(text, path="in.deck").problems[0].message
    assert error.startswith(f"ERROR: {message} (")


def test_stability_modes() -> None:
    """epsd2: an undamped rocking mode of k_r = kt R^2 on I_r; cdt: no rolling mode at all,
    and the tangential mode of full mobilisation (epsd3's value without the rolling restraint)."""
    rest = {"v": (0.0, 0.0, 0.0), "omega": (0.0, 0.0, 0.0), "height": 0.009973008924843728}
    advice = {m: advise(simulation(sphere_on_plane(rolling=m, **rest)))
              for m in ("epsd3", "epsd2", "cdt")}
    kinds = {m: {mode.kind for mode in a.modes} for m, a in advice.items()}
    assert kinds["cdt"] == {"normal", "tangential"}
    assert any("adds no rolling or torsion mode" in s for s in advice["cdt"].assumptions)
    assert "rolling" in kinds["epsd2"] and "rolling" in kinds["epsd3"]
    roll = next(m for m in advice["epsd2"].modes if m.kind == "rolling")
    sim = simulation(sphere_on_plane(rolling="epsd2", **rest))
    delta, r, mass = roll.overlap, 0.01, float(sim.particles.mass[0])
    g_eff = float(sim.tables.g_eff[1, 1])
    kt = 8.0 * g_eff * math.sqrt(r * delta)  # Hertz kt, R* = R on a wall
    assert roll.damping_ratio == 0.0
    assert roll.omega == pytest.approx(math.sqrt(kt * r * r / (1.4 * mass * r * r)), rel=1e-12)
    tan = {m: next(x for x in advice[m].modes if x.kind == "tangential") for m in advice}
    assert "no rolling spring or dashpot" in tan["cdt"].note
    assert "restrained by the rolling spring (below the cap)" in tan["epsd2"].note  # no dashpot
    full = float(tan["epsd3"].note.split(" s without them")[0].rsplit(" ", 1)[1])
    assert tan["cdt"].critical_dt == pytest.approx(full, rel=1e-3)  # the note rounds to 4 digits


def test_tradeoff_stop_is_the_rigid_body_one_and_k_fac_is_refused(tmp_path: Path) -> None:
    """cdt applies rmu kn delta R from the first step (no spring to wind up, no dashpot), so
    its stop is the rigid-body value to the overlap's oscillation: measured 2.5e-6."""
    path = tmp_path / "in.deck"
    path.write_text(deck("cdt", "roll").replace("run 3000", "run 90000"))
    result = tradeoff(path, dts=[2e-4, 4e-4])
    for row in result.rows():
        assert abs(row["stop_err_analytic"]) < 1e-5, row
    text = deck("cdt", "roll").replace("run 3000", "run 90000").replace(
        "pair_style", "fix m7 all property/global rollingStiffness scalar 2.25\npair_style", 1)
    path.write_text(text)
    with pytest.raises(InputError, match="rolling_friction cdt reads no rollingStiffness"):
        tradeoff(path, dts=[4e-4], k_facs=[2.25, 5.0])


# --------------------------------------------------------------------------------- LIGGGHTS' dumps
def column_deviation(ref: dict[int, np.ndarray], got: dict[int, np.ndarray]) -> float:
    """The largest scaled difference of any column (:func:`epsd3.analysis.deviation.
    column_deviation`, the project's one metric) of two dumps given as step -> rows (n, m)."""
    assert sorted(got) == sorted(ref), "dumped steps differ from LIGGGHTS'"
    steps = sorted(ref)  # every row of every step as one row of atoms (their counts vary)
    a = np.concatenate([got[k] for k in steps])[None]
    b = np.concatenate([ref[k] for k in steps])[None]
    assert a.shape == b.shape
    dev = deviation.column_deviation([0], {str(c): a[..., c] for c in range(a.shape[2])},
                                     {str(c): b[..., c] for c in range(b.shape[2])},
                                     tolerance=DIFF_TOL)
    return max(c.max_scaled for c in dev.columns)


CASES = [(m, s) for m in MODELS for s in SCENES]


@pytest.mark.parametrize(("model", "scene"), CASES)
def test_epsd3_run_reproduces_the_stored_liggghts_dumps(model: str, scene: str,
                                                        tmp_path: Path) -> None:
    """The shipped case's deck (the generator's, below) run by ``epsd3 run``, every dump."""
    case = reference(f"{model}_{scene}")
    case.run_deck(tmp_path)
    for name, path in case.dumps.items():
        dev = assert_dumps_close(tmp_path / path.stem, path, tolerance=DIFF_TOL)
        err = max(c.max_scaled for c in dev.columns)
        print(f"{model} {scene} {name}: {err:.1e} of each column's range")
        assert err == 0.0  # identical bits, see DIFF_TOL


def test_the_shipped_decks_are_the_generators() -> None:
    for model, scene in CASES:
        case = reference(f"{model}_{scene}")
        assert case.deck == deck(model, scene)
        assert {p.stem for p in case.dumps.values()} == set(dump_names(scene))


def test_the_stored_runs_exercise_the_models() -> None:
    """The scenes are not trivial: the two models' torques differ, cdt's torque reverses at
    rest (chatter of the kicked sphere), and epsd2 stores a torque in the pair's history."""
    tq = {m: reference(f"{m}_kick").outputs["traj"]["tqy"] for m in MODELS}
    assert not np.allclose(tq["cdt"], tq["epsd2"], rtol=0.1)
    kick = reference("cdt_kick").outputs["traj"]
    window = (kick.steps >= 300) & (kick.steps < 500)
    assert np.array_equal(kick.steps[window], np.arange(300, 500))  # dumped every step there
    assert np.count_nonzero(np.diff(np.sign(kick["tqy"][window]))) == 199  # reverses each step
    con = reference("epsd2_pair").outputs["contacts"]
    assert max(np.abs(con[f"c_pgl[{k}]"]).max() for k in (25, 26, 27)) > 0  # r_torque*_old


@pytest.mark.liggghts
@live
@pytest.mark.parametrize(("model", "scene"), CASES)
@pytest.mark.slow  # a live rerun of what a stored twin checks in the default suite
def test_liggghts_live_reproduces_the_stored_dumps(model: str, scene: str,
                                                  tmp_path: Path) -> None:
    """The binary rewrites the stored dumps byte for byte, so epsd3 run, which reproduces the
    stored dumps to the bit (above), reproduces the live binary too."""
    (tmp_path / "in.deck").write_text(deck(model, scene))
    subprocess.run([LIGGGHTS, "-in", "in.deck", "-log", "none"], cwd=tmp_path, check=True,
                   capture_output=True, timeout=300)
    for name in dump_names(scene):
        assert (tmp_path / name).read_text() == stored(model, scene, name)

STEPPER_SCENES = {
    "rolling": lambda **kw: sphere_on_plane(steps=400, v=(0.5, 0.0, 0.0),
                                            omega=(0.0, 50.0, 0.0), **kw),
    "spinning": lambda **kw: sphere_on_plane(steps=400, **kw),  # w about all three axes
    "kicked": lambda **kw: kicked_sphere(steps=400, **kw),
    "pair": lambda **kw: pair_on_plane(steps=400, **kw),
}


@pytest.mark.liggghts
@live
@pytest.mark.parametrize("torsion", [False, True])
@pytest.mark.parametrize("name", STEPPER_SCENES)
@pytest.mark.parametrize("model", MODELS)
def test_python_stepper_matches_liggghts(model: str, name: str, torsion: bool) -> None:
    """``Simulation`` with ``ContactModel(rolling=model)``, every step (measured: 0)."""
    scene = STEPPER_SCENES[name](rolling=model, torsion=torsion)
    steps, ref = run_liggghts(scene, LIGGGHTS)
    got_steps, got = run_epsd3(scene)
    assert (steps == got_steps).all()
    err = column_deviation(dict(enumerate(ref)), dict(enumerate(got)))
    print(f"{model} {name} torsion={torsion}: {err:.1e}")
    assert err <= DIFF_TOL
    assert err == 0.0  # identical bits, see DIFF_TOL
