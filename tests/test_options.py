"""The named options of a contact model (``epsd3.laws.options``): registry, kernels, frame, stop.

Every option is off by default and then LIGGGHTS' behaviour bit for bit (the golden, reference
and kernel tests run with them off); here each option is shown to do what its row says.
"""

from __future__ import annotations

import math
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from epsd3.analysis import check, scenes
from epsd3.dem.contacts import ContactGeometry
from epsd3.dem.model import ContactModel, MaterialTables, contact_forces
from epsd3.errors import InputError
from epsd3.laws.frame import carry_with_frame
from epsd3.laws.options import OPTIONS
from epsd3.laws.rolling import epsd3, pair_constants
from epsd3.laws.tangential import history
from epsd3.liggghts.deck import SUBMODEL_SETTINGS
from epsd3.liggghts.script import run_script
from epsd3.testing.reference_case import reference

ROOT = Path(__file__).resolve().parent.parent
EPS = np.finfo(np.float64).eps
#: A capped length is |limit| times two roundings (the ratio and the product) and the
#: rounding of the norm itself: within 4 eps relative.
CAP_RTOL = 4 * EPS


# ----------------------------------------------------------------------------- registry
def test_every_option_is_off_by_default_and_liggghts_knows_only_its_own() -> None:
    model = ContactModel()
    liggghts_settings = {k for table in SUBMODEL_SETTINGS.values() for k in table}
    for name, opt in OPTIONS.items():
        assert getattr(model, name) == opt.default
        assert (opt.keyword in liggghts_settings) == opt.liggghts, name
        assert opt.reason
    assert model.history_width == 6 and model.frame_rows is None


def test_every_option_is_documented_in_the_model_and_check_pages() -> None:
    model_md = (ROOT / "docs" / "model.md").read_text()
    check_md = (ROOT / "docs" / "check.md").read_text()
    for name, opt in OPTIONS.items():
        assert f"`{name}`" in model_md and f"`{opt.keyword}" in model_md, name  # `kw on`
        if not opt.liggghts:
            assert f"`{opt.keyword}`" in check_md, name
    assert "reset_on_separation" in model_md


def test_options_are_validated_and_need_a_law_that_honours_them() -> None:
    with pytest.raises(InputError, match="must be in \\[0, 1\\]"):
        ContactModel(rolling_damping_factor=1.5)
    with pytest.raises(InputError, match="True or False"):
        ContactModel(capped_rolling_damping=1)
    with pytest.raises(InputError, match="unknown contact-model option"):
        ContactModel(objective_history=True)
    with pytest.raises(InputError, match="needs a rolling model"):
        ContactModel(rolling=None, capped_rolling_damping=True)
    with pytest.raises(InputError, match="needs a tangential model"):
        ContactModel(tangential=None, objective_tangential_history=True)
    on = ContactModel(objective_rolling_history=True, objective_tangential_history=True)
    assert on.history_width == 9 and on.frame_rows == slice(6, 9)
    assert on.carried == ((slice(0, 3), False), (slice(3, 6), True))
    assert "objective_rolling_history=True" in repr(on)


# ----------------------------------------------------------------------------- kernels
_finite = st.floats(-10.0, 10.0, allow_nan=False)
_vec = st.tuples(_finite, _finite, _finite)


def _unit(v: tuple[float, float, float]) -> np.ndarray:
    a = np.array(v, dtype=float)
    n = np.linalg.norm(a)
    return a / n if n > 1e-3 else np.array([0.0, 0.0, 1.0])


def _rolling(w, en, hist, fn, eta, **kw):  # one contact, typical magnitudes
    return epsd3(np.array(w)[:, None] * 10.0, _unit(en)[:, None], np.array(hist)[:, None] * 1e-5,
                 2e3, fn, 0.005, 1e-6, 0.1, eta, k_fac=2.25, dt=1e-4, **kw)


@settings(max_examples=300, deadline=None)
@given(_vec, _vec, _vec, st.floats(0.0, 5.0), st.floats(0.0, 2.0))
def test_capped_rolling_damping_keeps_the_torque_within_m_max(w, en, hist, fn, eta) -> None:
    free = _rolling(w, en, hist, fn, eta)
    capped = _rolling(w, en, hist, fn, eta, cap_damping=True)
    m_max = fn * 0.005 * 0.1
    assert np.linalg.norm(capped.torque) <= m_max * (1 + CAP_RTOL)
    assert np.array_equal(capped.m_hist, free.m_hist)  # the spring is the same
    assert np.array_equal(capped.capped, free.capped)
    if np.linalg.norm(free.torque) <= m_max:  # nothing to cap: LIGGGHTS' bits
        assert np.array_equal(capped.torque, free.torque)


@settings(max_examples=300, deadline=None)
@given(_vec, _vec, _vec, st.floats(0.0, 5.0), st.floats(0.0, 2.0), st.floats(0.0, 1.0))
def test_damping_factor_zero_is_liggghts_and_f_interpolates(w, en, hist, fn, eta, f) -> None:
    base = _rolling(w, en, hist, fn, eta)
    zero = _rolling(w, en, hist, fn, eta, damping_factor=0.0)
    one = _rolling(w, en, hist, fn, eta, damping_factor=1.0)
    mid = _rolling(w, en, hist, fn, eta, damping_factor=f)
    assert np.array_equal(zero.torque, base.torque)
    assert np.array_equal(mid.m_hist, base.m_hist)
    if not base.capped[0]:  # below the cap the dashpot is whole whatever f
        assert np.array_equal(mid.torque, base.torque)
    # the dashpot f C_r w_t is linear in f; each torque carries one rounding of its sum
    scale = np.abs(one.torque).max() + np.abs(base.torque).max()
    expect = base.torque + f * (one.torque - base.torque)
    np.testing.assert_allclose(mid.torque, expect, rtol=0, atol=4 * EPS * scale)


@settings(max_examples=300, deadline=None)
@given(_vec, _vec, _vec, st.floats(0.0, 5.0), st.floats(0.0, 1.0), st.floats(0.0, 50.0))
def test_capped_tangential_damping_keeps_the_force_within_mu_fn(shear, vtr, en, fn, mu,
                                                                gammat) -> None:
    args = (np.array(shear)[:, None] * 1e-6, np.array(vtr)[:, None], _unit(en)[:, None],
            1e5, gammat, fn, mu)
    free = history(*args, dt=1e-5)
    capped = history(*args, dt=1e-5, cap_damping=True)
    assert np.linalg.norm(capped.ft) <= mu * fn * (1 + CAP_RTOL)
    assert np.array_equal(capped.shear, free.shear)
    if np.linalg.norm(free.ft) <= mu * fn and not free.sliding[0]:
        assert np.array_equal(capped.ft, free.ft)


# ----------------------------------------------------------------------------- the frame
def _rotz(theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@pytest.mark.parametrize("angle", [1e-12, 1e-6, 0.3, math.pi / 2, 3.0, math.pi - 1e-7])
def test_carry_with_frame_is_the_rotation_taking_the_old_normal_to_the_new(angle) -> None:
    rng = np.random.default_rng(7)
    axis = np.cross([1.0, 0.2, -0.3], rng.normal(size=3))
    axis /= np.linalg.norm(axis)
    old = np.cross(axis, [0.3, -1.0, 0.5])
    old /= np.linalg.norm(old)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    rot = np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k  # exact Rodrigues
    new = rot @ old
    vec = rng.normal(size=(3, 4))
    got = vec.copy()
    carry_with_frame(got, np.repeat(old[:, None], 4, 1), np.repeat(new[:, None], 4, 1))
    # every entry is a sum of a few products of unit-size values: round-off of a few eps;
    # near 180 degrees the axis carries eps / sin(angle) (1.1e-9 at pi - 1e-7)
    tol = 16 * EPS / min(1.0, math.sin(angle)) if angle > 3 else 16 * EPS
    np.testing.assert_allclose(got, rot @ vec, rtol=0, atol=tol * 4)
    np.testing.assert_allclose(np.linalg.norm(got, axis=0), np.linalg.norm(vec, axis=0),
                               rtol=16 * EPS)


def test_carry_with_frame_opposite_normals_and_new_contacts() -> None:
    vec = np.array([[0.0, 1.0], [2.0, 0.0], [0.5, -1.0]])
    old = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 0.0]])  # contact 1: new (zero normal)
    new = np.array([[-1.0, 0.6], [0.0, 0.8], [0.0, 0.0]])
    got = vec.copy()
    carry_with_frame(got, old, new)
    assert np.array_equal(got[:, 1], vec[:, 1])  # identity for a new contact
    assert got[0, 0] == pytest.approx(0.0, abs=1e-15)  # a half-turn about an axis normal to x
    assert np.linalg.norm(got[:, 0]) == pytest.approx(np.linalg.norm(vec[:, 0]), rel=1e-15)


def _pair(model: ContactModel):
    """One loaded pair of 1 cm spheres (overlap 2e-5 m) with normal e_x, at rest."""
    reg = scenes.material()
    tables = MaterialTables.from_registry(reg, model)
    r, m = np.array([0.01]), np.array([4 / 3 * math.pi * 1e-6 * 2500.0])
    r_eff, i_r = pair_constants(r, r, m, m)
    one = np.ones(1, dtype=np.int64)

    def geometry(en: np.ndarray) -> ContactGeometry:
        z = np.zeros((3, 1))
        return ContactGeometry(np.zeros(1, np.int64), one, one, en[:, None].copy(),
                               en[:, None] * 0.01998, np.array([2e-5]), np.zeros(1), z,
                               r - 1e-5, r - 1e-5, r_eff, m / 2, z.copy(), i_r)
    return tables, geometry, one


@pytest.mark.parametrize("steps", [1, 90])
def test_a_rigidly_rotated_loaded_pair_turns_its_histories_only_with_objective_history(
        steps: int) -> None:
    """The frame flaw (spec 5.4): turn a loaded pair rigidly by 90 degrees about z, in
    ``steps`` steps (w = 0, v_tr = 0: nothing loads or unloads either spring)."""
    results = {}
    for objective in (False, True):
        model = ContactModel(objective_rolling_history=objective,
                             objective_tangential_history=objective)
        tables, geometry, itype = _pair(model)
        ex = np.array([1.0, 0.0, 0.0])
        probe = contact_forces(model, tables, geometry(ex), itype,
                               np.zeros((model.history_width, 1)), dt=1e-5, update_history=False)
        fn = float(probe.fn[0])
        hist = np.zeros((model.history_width, 1))
        hist[1, 0] = 2e-7  # shear along y: kt s well below mu Fn
        hist[4, 0] = 0.3 * 0.1 * fn * 0.005  # rolling torque along y, 0.3 M_max
        if objective:
            hist[model.frame_rows, 0] = ex
        start = hist.copy()
        ft0 = contact_forces(model, tables, geometry(ex), itype, hist.copy(), dt=1e-5,
                             update_history=False).ft[:, 0]
        for k in range(1, steps + 1):
            en = _rotz(0.5 * math.pi * k / steps) @ ex
            out = contact_forces(model, tables, geometry(en), itype, hist, dt=1e-5,
                                 update_history=True)
            assert not out.sliding[0] and not out.capped[0]
        results[objective] = (start, hist, out, en, ft0)
    start, hist, out, ey, _ = results[False]  # LIGGGHTS: the torque stays fixed in space
    assert np.array_equal(hist[3:6], start[3:6])
    assert abs(float(hist[3:6, 0] @ ey)) == np.linalg.norm(start[3:6])  # a pure twist now
    np.testing.assert_array_equal(out.rolling, hist[3:6])
    if steps == 1:  # the shear is projected away (to the round-off of cos(pi/2)), not turned
        assert np.linalg.norm(hist[0:3]) <= 1e-15 * np.linalg.norm(start[0:3])
    start, hist, out, ey, ft0 = results[True]  # objective: both turn with the pair
    turned = _rotz(0.5 * math.pi)
    # 90 compositions of a rotation, each exact to a few eps: 1e-12 relative is generous
    np.testing.assert_allclose(hist[3:6, 0], turned @ start[3:6, 0], rtol=0,
                               atol=1e-12 * np.linalg.norm(start[3:6]))
    np.testing.assert_allclose(hist[0:3, 0], turned @ start[0:3, 0], rtol=0,
                               atol=1e-12 * np.linalg.norm(start[0:3]))
    np.testing.assert_allclose(out.rolling[:, 0], hist[3:6, 0], rtol=0,
                               atol=1e-12 * np.linalg.norm(start[3:6]))
    np.testing.assert_allclose(out.ft[:, 0], turned @ ft0, rtol=0,
                               atol=1e-12 * np.linalg.norm(ft0))
    assert np.array_equal(hist[6:9, 0], ey)


def test_objective_history_is_left_alone_without_history_update() -> None:
    model = ContactModel(objective_rolling_history=True)
    tables, geometry, itype = _pair(model)
    hist = np.zeros((model.history_width, 1))
    hist[4, 0], hist[6, 0] = 1e-7, 1.0
    before = hist.copy()
    out = contact_forces(model, tables, geometry(np.array([0.0, 1.0, 0.0])), itype, hist,
                         dt=1e-5, update_history=False)
    assert np.array_equal(hist, before)
    np.testing.assert_allclose(out.rolling[:, 0], [-1e-7, 0.0, 0.0], atol=1e-19)


# ----------------------------------------------------------------------------- scripts
DECK = reference("roll_plane_base").deck_path


def _deck(tmp_path: Path, pair_words: str, wall_words: str, steps: int = 200) -> Path:
    text = DECK.read_text()
    text = text.replace("rolling_friction epsd3\n", f"rolling_friction epsd3 {pair_words}\n")
    text = text.replace("zplane 0.0\n", f"zplane 0.0 {wall_words}\n")
    text = "\n".join(line for line in text.splitlines() if not line.startswith("dump"))
    path = tmp_path / "in.options"
    path.write_text(text.replace("run 90000", f"run {steps}") + "\n")
    return path


def test_epsd3_run_honours_the_keywords(tmp_path: Path) -> None:
    words = "cappedRollingDamping on rollingDampingFactor 0.5 objectiveRollingHistory on"
    result = run_script(_deck(tmp_path, words, words), log=None)
    model = result.simulation.model
    assert model.capped_rolling_damping and model.objective_rolling_history
    assert model.rolling_damping_factor == 0.5 and not model.capped_tangential_damping


#: (pair_style words, wall words, refused line, LIGGGHTS 3.8.0's message as the live binary
#: printed it; ``test_liggghts_says_so_today`` reruns it when ``liggghts`` is on PATH).
REFUSED = [
    ("torsionTorque off objectiveRollingHistory on", "", 20,
     "Unknown argument or wrong keyword order: 'objectiveRollingHistory'"),
    ("", "rollingDampingFactor 0.5", 24,
     "Fix wall/gran (id zwall): Unknown argument or wrong keyword order: "
     "'rollingDampingFactor'"),
    ("cappedTangentialDamping on limitForce on", "cappedRollingDamping on", 20,
     "Unknown argument or wrong keyword order: 'cappedTangentialDamping'"),
]


@pytest.mark.parametrize(("pair", "wall", "line", "message"), REFUSED)
def test_check_says_liggghts_refuses_an_epsd3_option(tmp_path, pair, wall, line,
                                                     message) -> None:
    path = _deck(tmp_path, pair, wall)
    report = check.check_script(path)
    assert report.verdict == "refuse"
    first = next(p for p in report.problems if p.liggghts_refuses)
    assert (first.line, first.message) == (line, message)
    assert "is an epsd3 option" in first.remedy and first.path == str(path)


@pytest.mark.liggghts
@pytest.mark.skipif(shutil.which("liggghts") is None, reason="liggghts is not on PATH")
@pytest.mark.parametrize(("pair", "wall", "line", "message"), REFUSED)
def test_liggghts_says_so_today(tmp_path, pair, wall, line, message) -> None:
    from test_liggghts_messages import run_liggghts

    assert run_liggghts(_deck(tmp_path, pair, wall).read_text()) == message


# ----------------------------------------------------------------------------- the stop
def _stops(dts: list[float]) -> dict[str, list[float]]:
    sys.path.insert(0, str(ROOT))
    from validation.capped_damping import MODES, stop_distance  # the docs' own measurement

    return {mode: [stop_distance(dt, **options) for dt in dts] for mode, options in MODES.items()}


#: 0.7 v0^2 / (rmu g) of the rolling scene (v0 = 0.5 m/s, rmu = 0.1).
RIGID = 0.7 * 0.25 / (0.1 * 9.81)


def test_capped_damping_stops_the_rolling_sphere_at_the_rigid_body_distance() -> None:
    """One fast step of the ladder (dt = 1e-4 s): LIGGGHTS' dashpot costs 2.6 %, capped 0.13 %
    (the lever arm c_r = R - delta/2, not a time-step effect)."""
    stops = _stops([1e-4])
    assert abs(stops["cappedRollingDamping on"][0] / RIGID - 1) < 0.005
    assert stops["LIGGGHTS"][0] / RIGID - 1 < -0.02


@pytest.mark.slow
def test_capped_damping_stop_does_not_depend_on_dt() -> None:
    """Every dt from 2e-6 s to 0.3 of the critical step (the ladder of docs/tradeoff.md)."""
    sys.path.insert(0, str(ROOT))
    from validation.capped_damping import ladder

    stops = _stops(ladder())
    assert all(abs(x / RIGID - 1) < 0.005 for x in stops["cappedRollingDamping on"])
    liggghts = stops["LIGGGHTS"]
    assert (max(liggghts) - min(liggghts)) / min(liggghts) > 0.02  # LIGGGHTS mode moves


def test_every_option_on_runs_pairs_and_walls_and_keeps_the_previous_normal(tmp_path) -> None:
    """Two spinning spheres pressed together on a plane, every epsd3 option on: the history
    has 3 rows more, which hold each contact's normal of the last step; a checkpoint of that
    state loads back and continues bit for bit."""
    from epsd3.dem.checkpoint import load_checkpoint, save_checkpoint
    from epsd3.dem.fixes import Gravity
    from epsd3.dem.particles import Particles
    from epsd3.dem.simulation import Simulation
    from epsd3.dem.walls import PlaneWall

    def scene() -> Simulation:
        model = ContactModel(objective_rolling_history=True, objective_tangential_history=True,
                             capped_rolling_damping=True, rolling_damping_factor=0.5,
                             capped_tangential_damping=True)
        p = Particles.spheres([[0.0, 0.01999], [0.0, 0.0005], [0.00999, 0.00999]], 0.01,
                              density=2500.0, omega=[[0.0, 3.0], [20.0, -20.0], [0.0, 5.0]])
        return Simulation(p, scenes.material(), model, dt=1e-5,
                          fixes=[Gravity((0.0, 0.0, -9.81)), PlaneWall("zplane", 0.0, 1)])

    sim = scene()
    assert sim.model.history_width == 9
    sim.setup()
    for _ in range(20):
        sim.step()
        pair = sim.pair_contacts()
        x = sim.particles.x
        en = (x[:, 0] - x[:, 1]) / np.linalg.norm(x[:, 0] - x[:, 1])
        # the forces of a step are evaluated at its end positions: the normal is that of x
        np.testing.assert_allclose(pair["history"][6:9, 0], en, rtol=0, atol=4 * EPS)
        (walls,) = sim.wall_contacts()
        np.testing.assert_allclose(walls["history"][6:9], [[0, 0], [0, 0], [1, 1]], rtol=0,
                                   atol=4 * EPS)
    assert np.isfinite(sim.particles.omega).all()
    save_checkpoint(sim, tmp_path / "state.npz")
    again = scene()
    load_checkpoint(again, tmp_path / "state.npz")
    sim.run(50, guard=False, setup=False)
    again.run(50, guard=False, setup=False)
    assert np.array_equal(sim.particles.x, again.particles.x)


def test_carry_with_frame_in_blocks_is_the_same_per_contact() -> None:
    """Each contact's result is independent of its neighbours and of the block it falls in
    (BLOCK + 3 contacts: two blocks), and an empty batch is left alone."""
    from epsd3.laws.frame import BLOCK

    rng = np.random.default_rng(3)
    m = BLOCK + 3
    old, new = rng.normal(size=(3, m)), rng.normal(size=(3, m))
    old /= np.linalg.norm(old, axis=0)
    new /= np.linalg.norm(new, axis=0)
    vec = rng.normal(size=(3, m))
    whole = vec.copy()
    carry_with_frame(whole, old, new, project=True)
    for k in (0, BLOCK - 1, BLOCK, m - 1):
        one = vec[:, k:k + 1].copy()
        carry_with_frame(one, old[:, k:k + 1], new[:, k:k + 1], project=True)
        assert np.array_equal(one, whole[:, k:k + 1])
    carry_with_frame(np.empty((3, 0)), np.empty((3, 0)), np.empty((3, 0)))
