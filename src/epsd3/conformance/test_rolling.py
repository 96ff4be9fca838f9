"""Conformance of a rolling law with ``rolling_friction epsd3`` (LIGGGHTS 3.8.0).

``pytest --pyargs epsd3.conformance --epsd3-impl package.module:function``. The first test
compares the torque and the stored history with :func:`epsd3.epsd3` on whole hypothesis
batches (:func:`epsd3.testing.strategies.rolling_batches`); each of the others checks one
property of the model (``liggghts_contact_spec.md`` 5.3 and 5.4) on the batches where it
decides the result, so the name of a failing test says what is wrong. Tolerance:
:data:`epsd3.conformance.rolling.TOLERANCE` of each contact's scale (the module notes of
:mod:`epsd3.conformance.rolling` justify it).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from epsd3.conformance.adapter import RollingAdapter
from epsd3.conformance.plugin import conformance_settings
from epsd3.conformance.rolling import (
    TOLERANCE,
    ConformanceError,
    evaluate,
    expect_close,
    reference,
    term_scale,
    trial_torque,
)
from epsd3.laws.rolling import rolling_stiffness
from epsd3.testing.strategies import RollingBatch, rolling_batches

CONFORMANCE = conformance_settings()
#: Rotations without a twist about the normal: the tests of one property other than torsion
#: draw these, so that a torsion error is named by the torsion tests only.
TANGENTIAL = ("tangential", "zero", "huge")
FLAG_VALUES = st.fixed_dictionaries({"torsion_torque": st.booleans(),
                                     "update_history": st.booleans()})


def _honoured(adapter: RollingAdapter, flags: dict[str, bool]) -> dict[str, bool]:
    """``flags`` with the ones the adapter does not honour at LIGGGHTS' defaults."""
    default = {"torsion_torque": False, "update_history": True}
    return {k: (v if k in adapter.flags else default[k]) for k, v in flags.items()}


def _needs(adapter: RollingAdapter, flag: str) -> None:
    if flag not in adapter.flags:
        pytest.skip(f"the implementation does not take {flag}")


def _below_cap(batch: RollingBatch, **flags: bool) -> np.ndarray:
    """Contacts clearly below the cap (not within round-off of it), where the dashpot acts."""
    trial = np.linalg.norm(trial_torque(batch, **flags), axis=0)
    m_max = np.abs(batch.fn) * batch.r_eff * batch.rmu
    return trial < m_max - TOLERANCE * term_scale(batch)


# ------------------------------------------------------------------ the whole model
@CONFORMANCE
@given(rolling_batches(), FLAG_VALUES)
def test_torque_and_history_match_epsd3(epsd3_rolling: RollingAdapter, batch: RollingBatch,
                                        flags: dict[str, bool]) -> None:
    """Torque, stored history and (when returned) the mobilisation state on whole batches."""
    flags = _honoured(epsd3_rolling, flags)
    got, want = evaluate(epsd3_rolling, batch, **flags), reference(batch, **flags)
    prop = "the torque and history of rolling_friction epsd3 (spec 5.3)"
    expect_close(got.torque, want.torque, batch, what="the torque M", prop=prop, flags=flags)
    expect_close(got.m_hist, want.m_hist, batch, what="the stored history", prop=prop,
                 flags=flags)
    if got.capped is not None:  # the state, where it is not decided by round-off
        trial = np.linalg.norm(trial_torque(batch, torsion_torque=flags["torsion_torque"]),
                               axis=0)
        clear = np.abs(trial - np.abs(batch.fn) * batch.r_eff * batch.rmu) > (
            TOLERANCE * term_scale(batch))
        bad = clear & (got.capped != want.capped)
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            raise ConformanceError(f"{prop}\nthe full-mobilisation flag of contact {k} is "
                                   f"{bool(got.capped[k])}, epsd3's {bool(want.capped[k])} "
                                   "(capped means |M_hist + k_r dt w_t| > |Fn| R* rmu)")


# ------------------------------------------------------------------ one property each
@CONFORMANCE
@given(rolling_batches(histories=("beyond",), rotations=TANGENTIAL))
def test_cap_at_full_mobilisation(epsd3_rolling: RollingAdapter, batch: RollingBatch) -> None:
    """At full mobilisation the torque is the trial torque scaled to ``|Fn| R* rmu``, R* the
    effective radius ``R_i R_j/(R_i + R_j)`` (no dashpot here: ``eta_r = 0``)."""
    batch = batch.replace(eta_r=np.zeros(batch.m))
    got, want = evaluate(epsd3_rolling, batch), reference(batch)
    m_max = np.abs(batch.fn) * batch.r_eff * batch.rmu
    got_norm = np.linalg.norm(got.torque, axis=0)
    flags = {"torsion_torque": False, "update_history": True}
    prop = ("the cap at full mobilisation: |M| = |Fn| R* rmu with R* = R_i R_j/(R_i + R_j) "
            "(spec 5.3, step 5)")
    ratio = np.where(want.capped & (m_max > 0), got_norm / np.where(m_max > 0, m_max, 1.0), 1.0)
    k = int(np.argmax(np.abs(ratio - 1.0)))
    if abs(ratio[k] - 1.0) > 1e-9:  # the hint only; the comparison below decides
        hint = (f"; at contact {k} |M| / (|Fn| R* rmu) = {ratio[k]:.6g}, and "
                f"R_i / R* = {batch.radius_i[k] / batch.r_eff[k]:.6g}, "
                f"R_j / R* = {batch.radius_j[k] / batch.r_eff[k]:.6g}")
        prop += hint
    expect_close(got_norm, m_max, batch, what="|M| at the cap", prop=prop, flags=flags,
                 where=want.capped, scale=m_max + np.finfo(float).tiny)
    expect_close(got.torque, want.torque, batch, what="the capped torque (along the trial "
                 "torque M_hist + k_r dt w_t)", prop=prop, flags=flags, where=want.capped)
    expect_close(got.m_hist, want.m_hist, batch, what="the stored history (the capped "
                 "torque)", prop=prop, flags=flags, where=want.capped)


@CONFORMANCE
@given(rolling_batches(histories=("beyond",), rotations=TANGENTIAL))
def test_dashpot_switched_off_at_the_cap(epsd3_rolling: RollingAdapter,
                                         batch: RollingBatch) -> None:
    """At full mobilisation no dashpot acts: the torque does not depend on ``eta_r``.

    Checked where epsd3 and the implementation both cap (its undamped torque is not the
    trial torque), so that a wrong cap is named by its own test, not by this one.
    """
    want = reference(batch)
    got = evaluate(epsd3_rolling, batch)
    undamped = evaluate(epsd3_rolling, batch.replace(eta_r=np.zeros(batch.m)))
    scaled = np.abs(undamped.torque - trial_torque(batch)).max(axis=0) > (
        TOLERANCE * term_scale(batch))
    expect_close(got.torque, undamped.torque, batch,
                 what="the torque with eta_r (expected: the same torque with eta_r = 0)",
                 prop="the dashpot is switched off at full mobilisation (spec 5.3, step 5: "
                      "no C_r w_t term when |M| > |Fn| R* rmu)",
                 flags={"torsion_torque": False, "update_history": True},
                 where=want.capped & scaled)


@CONFORMANCE
@given(rolling_batches(rotations=("twist",), histories=("zero",)))
def test_torsion_removed_without_torsion_torque(epsd3_rolling: RollingAdapter,
                                                batch: RollingBatch) -> None:
    """With ``torsionTorque off`` a twist about the normal, ``w = (w.en) en``, loads neither
    the spring nor the dashpot: the torque and the history stay zero."""
    got = evaluate(epsd3_rolling, batch)
    zero = np.zeros((3, batch.m))
    prop = ("torsion is removed unless torsionTorque on: w_t = w - (w.en) en (spec 5.3, "
            "step 1)")
    flags = {"torsion_torque": False, "update_history": True}
    expect_close(got.torque, zero, batch, what="the torque of a pure twist", prop=prop,
                 flags=flags)
    expect_close(got.m_hist, zero, batch, what="the history after a pure twist", prop=prop,
                 flags=flags)


@CONFORMANCE
@given(rolling_batches(rotations=("twist", "spin"), histories=("zero", "below")))
def test_torsion_kept_with_torsion_torque(epsd3_rolling: RollingAdapter,
                                          batch: RollingBatch) -> None:
    """With ``torsionTorque on`` the whole relative rotation acts, the twist included (below
    the cap, which has its own test)."""
    _needs(epsd3_rolling, "torsion_torque")
    got, want = (evaluate(epsd3_rolling, batch, torsion_torque=True),
                 reference(batch, torsion_torque=True))
    prop = "torsionTorque on keeps the twist: w_t = w (spec 5.3, step 1)"
    flags = {"torsion_torque": True, "update_history": True}
    below = _below_cap(batch, torsion_torque=True)
    expect_close(got.torque, want.torque, batch, what="the torque", prop=prop, flags=flags,
                 where=below)
    expect_close(got.m_hist, want.m_hist, batch, what="the stored history", prop=prop,
                 flags=flags, where=below)


@CONFORMANCE
@given(rolling_batches(rotations=("tangential",), histories=("zero",)))
def test_sign_convention_on_i_and_j(epsd3_rolling: RollingAdapter, batch: RollingBatch) -> None:
    """``M`` points along ``w = omega_i - omega_j`` (from a zero history): LIGGGHTS applies
    ``-M`` to particle i and ``+M`` to j, so the torque opposes the relative rotation."""
    got, want = evaluate(epsd3_rolling, batch), reference(batch)
    along_got = (got.torque * batch.w).sum(axis=0)
    along_want = (want.torque * batch.w).sum(axis=0)
    clear = np.abs(along_want) > TOLERANCE * term_scale(batch) * np.abs(batch.w).sum(axis=0)
    bad = clear & (np.sign(along_got) != np.sign(along_want))
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise ConformanceError(
            "the sign convention on i and j: M = M_hist + k_r dt w_t with w = omega_i - "
            "omega_j, applied as -M on i and +M on j (spec 5.3, step 7)\n"
            f"contact {k}: M . w = {along_got[k]:.6e}, expected {along_want[k]:.6e}: the "
            "torque has the opposite sign (a torque on particle i returned instead of M, or "
            "w taken as omega_j - omega_i)")


@CONFORMANCE
@given(rolling_batches(), FLAG_VALUES)
def test_symmetry_under_exchange_of_i_and_j(epsd3_rolling: RollingAdapter, batch: RollingBatch,
                                            flags: dict[str, bool]) -> None:
    """The same contact seen from j: ``w``, ``en`` and the stored torque change sign (the
    history is kept from i's side, LIGGGHTS' newton flag), so ``M`` and the new history do."""
    flags = _honoured(epsd3_rolling, flags)
    swapped = batch.replace(w=-batch.w, en=-batch.en, m_hist=-batch.m_hist,
                            omega_i=batch.omega_j, omega_j=batch.omega_i,
                            radius_i=batch.radius_j, radius_j=batch.radius_i,
                            mass_i=batch.mass_j, mass_j=batch.mass_i)
    got, mirror = evaluate(epsd3_rolling, batch, **flags), evaluate(epsd3_rolling, swapped,
                                                                     **flags)
    prop = ("symmetry under the exchange of i and j: the contact from j's side gives -M and "
            "-M_hist (R*, I_r and the cap are symmetric in i and j)")
    expect_close(-mirror.torque, got.torque, batch, what="-M of the exchanged contact",
                 prop=prop, flags=flags)
    expect_close(-mirror.m_hist, got.m_hist, batch, what="-M_hist of the exchanged contact",
                 prop=prop, flags=flags)


@CONFORMANCE
@given(rolling_batches(rotations=("tangential",), histories=("zero", "below", "tilted")))
def test_increment_is_the_step_rotation_times_dt(epsd3_rolling: RollingAdapter,
                                                 batch: RollingBatch) -> None:
    """Below the cap the spring grows by ``k_r dt w_t``: this step's relative rotation times
    the time step, with ``k_r = k_fac kn rmu^2 R*^2`` of this step (an incremental spring)."""
    got = evaluate(epsd3_rolling, batch)
    kr = rolling_stiffness(batch.k_fac, batch.kn, batch.rmu, batch.r_eff)
    expect_close(got.m_hist - batch.m_hist, kr * batch.dt * batch.w, batch,
                 what="the spring increment M_hist(new) - M_hist",
                 prop="the increment uses the relative rotation of the step: k_r dt w_t "
                      "(spec 5.3, step 3)",
                 flags={"torsion_torque": False, "update_history": True},
                 where=_below_cap(batch))


@CONFORMANCE
@given(rolling_batches(rotations=("zero", "tangential"), histories=("tilted",)))
def test_history_kept_in_the_global_frame(epsd3_rolling: RollingAdapter,
                                          batch: RollingBatch) -> None:
    """LIGGGHTS' frame quirk: the stored torque is neither projected on the current tangent
    plane nor turned with the contact, so a component along the normal (stored while the
    normal pointed elsewhere) stays as it is below the cap."""
    got = evaluate(epsd3_rolling, batch)
    normal_part = (batch.m_hist * batch.en).sum(axis=0)
    expect_close((got.m_hist * batch.en).sum(axis=0), normal_part, batch,
                 what="the component of the stored history along the normal",
                 prop="the LIGGGHTS frame quirk: M_hist stays in the global frame, not "
                      "projected on the tangent plane nor rotated with the contact (spec 5.4)",
                 flags={"torsion_torque": False, "update_history": True},
                 where=_below_cap(batch))


@CONFORMANCE
@given(rolling_batches(rotations=("tangential",), histories=("zero", "below")))
def test_history_stored_without_the_dashpot(epsd3_rolling: RollingAdapter,
                                            batch: RollingBatch) -> None:
    """Below the cap the history stores the spring torque, and the dashpot ``C_r w_t``,
    ``C_r = eta_r 2 sqrt(I_r k_r)``, is only added to the returned torque."""
    got, want = evaluate(epsd3_rolling, batch), reference(batch)
    flags = {"torsion_torque": False, "update_history": True}
    prop = ("the history is stored without the dashpot: M_hist(new) = M_hist + k_r dt w_t, "
            "M = M_hist(new) + C_r w_t (spec 5.3, step 6)")
    below = _below_cap(batch)
    expect_close(got.m_hist, want.m_hist, batch, what="the stored history", prop=prop,
                 flags=flags, where=below)
    expect_close(got.torque - got.m_hist, want.torque - want.m_hist, batch,
                 what="the dashpot M - M_hist(new)", prop=prop, flags=flags, where=below)


@CONFORMANCE
@given(rolling_batches(rotations=TANGENTIAL))
def test_run_setup_keeps_the_history_and_adds_the_increment(epsd3_rolling: RollingAdapter,
                                                            batch: RollingBatch) -> None:
    """``update_history=False`` (a LIGGGHTS run setup, ``compute pair/gran/local``): the
    history is left as it is, but the torque includes this call's spring increment."""
    _needs(epsd3_rolling, "update_history")
    got, want = (evaluate(epsd3_rolling, batch, update_history=False),
                 reference(batch, update_history=False))
    flags = {"torsion_torque": False, "update_history": False}
    prop = ("the run setup: without a history update M_hist is kept and M still includes "
            "k_r dt w_t (spec 1 and 5.3, step 3)")
    expect_close(got.m_hist, batch.m_hist, batch, what="the history", prop=prop, flags=flags)
    expect_close(got.torque, want.torque, batch, what="the torque", prop=prop, flags=flags,
                 where=_below_cap(batch))
