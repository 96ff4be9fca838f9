"""The kernels never return NaN or inf silently (issue 16, item 5; ``docs/stability.md``).

With ``check_finite`` (the default) every kernel either returns finite results or raises
an :class:`~epsd3.errors.InputError` that names the argument (or, for an overflow, the
contact, the quantity and the inputs it is made of), and it never warns: these tests
turn every warning into an error. Three gaps are pinned, each failing on the code
before the fix:

- a negative ``k_fac``, ``kn``, ``r_eff`` or ``i_r`` of ``epsd3``, ``kt`` of ``history``
  and ``g_eff`` of ``hertz`` gave NaN (``sqrt`` of a negative, or ``0 * -inf``);
- finite inputs whose products overflow (``k_r dt w_t``, ``m_hist + ...``, the dashpot,
  ``kt s``, ``y_eff sqrt(r_eff overlap)``...) gave inf or NaN;
- the finite check's one summing pass warned ("overflow encountered in reduce") on
  finite inputs near 1e308, and so did the float32 conversion near 3.4e38.

Zero stays valid where LIGGGHTS produces it: Hertz ``kn`` and ``kt`` are 0 at zero
overlap, and a prefactor 0 passes LIGGGHTS outside SI units.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from epsd3.errors import InputError
from epsd3.laws.normal import hertz, hooke
from epsd3.laws.rolling import epsd3
from epsd3.laws.tangential import history

EN = np.array([[0.0, 0.6], [0.0, 0.0], [1.0, 0.8]])  # two unit normals
ROLL = {"w": np.array([[1.0, -2.0], [0.5, 1.0], [0.0, 3.0]]), "en": EN,
        "m_hist": np.zeros((3, 2)), "kn": 1e4, "fn": 0.1, "r_eff": 0.01, "i_r": 1.4e-7,
        "rmu": 0.1, "eta_r": 0.3, "k_fac": 2.25, "dt": 1e-5}
TANG = {"shear": np.zeros((3, 2)), "vtr": np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]),
        "en": EN, "kt": 1e4, "gammat": 1.0, "fn": 0.1, "mu": 0.5, "dt": 1e-5}
NORMAL = {"overlap": [1e-4, 1e-4], "vn": [0.0, -1.0], "r_eff": [0.01, 0.01],
          "m_eff": [1e-3, 1e-3]}
HERTZ = dict(NORMAL, y_eff=5.5e6, g_eff=2.1e6, beta=-0.2)
HOOKE = dict(NORMAL, y_eff=5.5e6, log_e=-0.7, characteristic_velocity=1.0)


def strict(kernel: Callable[..., Any], **kwargs: Any) -> Any:
    """``kernel(**kwargs)`` with every warning an error and every FP trap armed."""
    with warnings.catch_warnings(), np.errstate(all="raise"):
        warnings.simplefilter("error")
        return kernel(**kwargs)


def unchecked(kernel: Callable[..., Any], **kwargs: Any) -> Any:
    """The same call without the checks (the caller takes responsibility), silenced."""
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        return kernel(**kwargs, check_finite=False)


def all_finite(res: tuple) -> bool:
    return all(np.isfinite(np.asarray(f, dtype=float)).all() for f in res)


def second(value: float, base: float) -> np.ndarray:
    """A per-contact array: ``base`` at contact 0, ``value`` at contact 1."""
    return np.array([base, value])


# --- negative stiffness-like inputs ----------------------------------------------------


@pytest.mark.parametrize("name", ["kn", "r_eff", "i_r"])
def test_epsd3_refuses_a_negative_kn_r_eff_or_i_r_naming_it_the_contact_and_the_fix(
        name: str) -> None:
    """Each gave NaN before: ``sqrt(I_r k_r)`` of a negative, or ``0 * -inf`` in the scale
    factor of a zero trial torque with a negative cap."""
    args = dict(ROLL, **{name: second(-1e-3, float(ROLL[name]))})
    if name == "r_eff":
        args["w"] = np.zeros((3, 2))  # M = 0 with M_max < 0
    assert not all_finite(unchecked(epsd3, **args))  # what the refusal prevents
    with pytest.raises(InputError, match=rf"`{name}` must be >= 0 and finite, got -0\.001; "
                                         rf"check contact\(s\) \[1\]; pass "):
        strict(epsd3, **args)


@pytest.mark.parametrize("check", [True, False])
def test_epsd3_refuses_a_negative_prefactor_with_the_liggghts_rule(check: bool) -> None:
    """It made k_r < 0 and the dashpot NaN. A scalar costs nothing to check, so it is
    refused even without ``check_finite``, like ``dt <= 0``."""
    with pytest.raises(InputError, match=r"`k_fac` must be >= 0 and finite, got -2\.25; "
                                         r"pass the rollingStiffness .*>= 1 in SI units"):
        strict(epsd3, **dict(ROLL, k_fac=-2.25), check_finite=check)


def test_history_refuses_a_negative_kt() -> None:
    args = dict(TANG, kt=second(-1.0, 1e4))
    with pytest.raises(InputError, match=r"`kt` must be >= 0 and finite, got -1\.0; "
                                         r"check contact\(s\) \[1\]; pass the normal model"):
        strict(history, **args)


def test_hertz_refuses_a_negative_shear_modulus() -> None:
    """A negative ``g_eff`` gave a NaN ``gammat`` (with a RuntimeWarning)."""
    with pytest.raises(InputError, match=r"`g_eff` must be >= 0 and finite, got -1\.0; "
                                         r"check contact\(s\) \[1\]"):
        strict(hertz, **dict(HERTZ, g_eff=second(-1.0, 2.1e6)))


def test_zero_stays_valid_where_liggghts_produces_it() -> None:
    """kn, kt = 0 (Hertz at zero overlap), k_fac = 0 (no check outside SI), and I_r = 0,
    r_eff = 0 (products of subnormal radii and masses): finite, no dashpot, no spring."""
    res = strict(epsd3, **dict(ROLL, kn=0.0, k_fac=0.0, i_r=0.0, r_eff=0.0))
    assert all_finite(res) and not res.torque.any()
    assert all_finite(strict(history, **dict(TANG, kt=0.0)))
    normal = strict(hertz, **dict(HERTZ, overlap=0.0, g_eff=0.0))
    assert all_finite(normal) and not np.any(normal.kn) and not np.any(normal.kt)


@given(st.sampled_from(["kn", "r_eff", "i_r", "k_fac"]),
       st.floats(max_value=-5e-324, allow_infinity=False))
def test_any_negative_stiffness_like_input_is_refused_by_name(name: str, value: float) -> None:
    args = dict(ROLL, **{name: value})
    with pytest.raises(InputError, match=rf"`{name}` must be >= 0 and finite"):
        strict(epsd3, **args)


# --- finite inputs whose results overflow ----------------------------------------------

#: (inputs, the quantity the message must name, the inputs it must name).
EPSD3_OVERFLOWS = {
    "w and kn of 1e200": (dict(w=np.full((3, 2), 1e200), kn=1e200), "spring increment",
                          ("`w`",)),
    "kn of 1e308": (dict(kn=second(1e308, 1e4)), "k_r = k_fac kn", ("`kn`", "`k_fac`")),
    "history plus increment": (
        dict(m_hist=np.array([[0.0, 1.7e308], [0.0, 0.0], [0.0, 0.0]]), kn=1e10, k_fac=1.0,
             rmu=1.0, r_eff=1.0, dt=1.0, w=np.array([[1.0, 1e298], [0.0, 0.0], [0.0, 0.0]]),
             en=np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 1.0]])),
        "trial torque", ("`m_hist`",)),
    "dashpot below the cap": (dict(i_r=1e300, kn=1e10, k_fac=1.0, rmu=1.0, r_eff=1.0,
                                   fn=1e300), "dashpot", ("`eta_r`", "`i_r`")),
    "dashpot at full mobilisation (NaN)": (dict(i_r=1e300, kn=1e10, k_fac=1.0, rmu=1.0,
                                                r_eff=1.0), "dashpot", ("`i_r`",)),
    "negative rmu with a cap beyond the range": (
        dict(rmu=-1.0, fn=1e300, r_eff=1e10, kn=1e-30, m_hist=np.full((3, 2), 10.0)),
        "cap M_max", ("`fn`", "`r_eff`", "`rmu`")),
}


@pytest.mark.parametrize("case", EPSD3_OVERFLOWS)
def test_epsd3_names_the_contact_and_the_inputs_that_overflow(case: str) -> None:
    change, quantity, names = EPSD3_OVERFLOWS[case]
    args = dict(ROLL, **change)
    bad = unchecked(epsd3, **args)
    assert not all_finite(bad)  # silent before the fix
    contacts = np.flatnonzero(~np.isfinite(bad.torque).all(axis=0))
    with pytest.raises(InputError) as err:
        strict(epsd3, **args)
    msg = str(err.value)
    assert msg.startswith(f"`epsd3`: contact(s) {', '.join(map(str, contacts))} give NaN or inf "
                          f"from finite inputs; at contact {contacts[0]} ")
    assert quantity in msg and all(n in msg for n in names), msg
    assert "beyond the float64 range" in msg and "check their units" in msg


def test_epsd3_overflow_in_float32_says_to_compute_in_float64() -> None:
    args = dict(ROLL, kn=1e30, w=np.full((3, 2), 1e30), dtype=np.float32)
    with pytest.raises(InputError, match=r"float32 range .* compute in float64"):
        strict(epsd3, **args)
    assert all_finite(strict(epsd3, **dict(args, dtype=np.float64)))


def test_an_overflow_with_an_in_place_history_says_it_was_overwritten() -> None:
    args = dict(ROLL, **EPSD3_OVERFLOWS["kn of 1e308"][0])
    hist = np.zeros((3, 2))
    out = (np.empty((3, 2)), hist, np.empty(2, bool))
    with pytest.raises(InputError, match="`m_hist` was updated in place"):
        strict(epsd3, **dict(args, m_hist=hist, out=out))


TANG_OVERFLOWS = {
    "kt s": (dict(kt=1e300, shear=np.full((3, 2), 1e10)), "spring force kt s", ("`kt`",)),
    "shear plus increment": (dict(shear=np.full((3, 2), 1.7e308), vtr=np.full((3, 2), 1e303),
                                  dt=1e5), "shear s = shear + vtr dt", ("`shear`",)),
    "dashpot": (dict(gammat=1e300, vtr=np.full((3, 2), 1e10), update_history=False),
                "dashpot force gammat vtr", ("`gammat`", "`vtr`")),
    "sliding shear mu |Fn| / kt (mu < 0)": (
        dict(mu=-0.5, kt=5e-324, shear=np.array([[1.0, 1.0], [0.0, 0.0], [0.0, 0.0]])),
        "sliding shear mu |fn| / kt", ("`kt`", "`mu`")),
}


@pytest.mark.parametrize("case", TANG_OVERFLOWS)
def test_history_names_the_contact_and_the_inputs_that_overflow(case: str) -> None:
    change, quantity, names = TANG_OVERFLOWS[case]
    args = dict(TANG, **change)
    assert not all_finite(unchecked(history, **args))
    with pytest.raises(InputError, match=r"^`history`: contact\(s\) 0, 1 give NaN or inf") as err:
        strict(history, **args)
    assert quantity in str(err.value) and all(n in str(err.value) for n in names)


NORMAL_OVERFLOWS = {
    "hertz kn": (hertz, dict(HERTZ, y_eff=second(1e300, 5.5e6), r_eff=second(1e300, 0.01),
                             overlap=second(1.0, 1e-4)), "kn = 4/3 y_eff", ("`y_eff`",)),
    "hertz gamman": (hertz, dict(HERTZ, m_eff=second(1e308, 1e-3), y_eff=second(1e308, 5.5e6)),
                     "gamman", ("`m_eff`", "`beta`")),
    "hertz fn": (hertz, dict(HERTZ, vn=second(1e300, 0.0), beta=-1e10), "fn = kn overlap",
                 ("`vn`",)),
    "hooke kn": (hooke, dict(HOOKE, m_eff=second(1e300, 1.0), characteristic_velocity=1e10),
                 "kn = 16/15", ("`characteristic_velocity`",)),
    "hooke gamman": (hooke, dict(HOOKE, log_e=second(1e200, -0.7)), "gamman", ("`log_e`",)),
}


@pytest.mark.parametrize("case", NORMAL_OVERFLOWS)
def test_normal_laws_name_the_contact_and_the_inputs_that_overflow(case: str) -> None:
    """Before the fix these gave inf or NaN, with a RuntimeWarning (an error here)."""
    law, args, quantity, names = NORMAL_OVERFLOWS[case]
    assert not all_finite(unchecked(law, **args))
    with pytest.raises(InputError, match=rf"^`{law.__name__}`: contact\(s\) 1 give NaN") as err:
        strict(law, **args)
    assert quantity in str(err.value) and all(n in str(err.value) for n in names)


@pytest.mark.parametrize("law", [hertz, hooke])
def test_normal_laws_limit_the_force_of_scalar_inputs(law: Callable[..., Any]) -> None:
    """All-scalar inputs with ``limit_force`` raised a TypeError (``out=`` a NumPy scalar)."""
    args = {k: (v[1] if isinstance(v, list) else v)
            for k, v in (HERTZ if law is hertz else HOOKE).items()}
    res = strict(law, **dict(args, vn=1.0), limit_force=True)  # separating fast: tensile
    assert res.fn == 0.0 and strict(law, **dict(args, vn=1.0)).fn < 0.0


def test_hooke_refuses_a_characteristic_velocity_that_is_not_finite() -> None:
    with pytest.raises(InputError, match="`characteristic_velocity` must be finite"):
        strict(hooke, **dict(HOOKE, characteristic_velocity=float("nan")))


# --- no warning on finite extremes ----------------------------------------------------


def test_finite_1e308_inputs_give_results_without_a_warning() -> None:
    """The finite check summed the inputs and warned on the overflow of the sum. These
    contacts are valid: |M| beyond 1.3e154 squares to inf, so the torque is 0 (as in
    LIGGGHTS); the shear's square overflows too, the force slides to 0."""
    huge = np.full((3, 2), 1e308)
    for change in (dict(m_hist=huge), dict(w=huge), dict(m_hist=huge, w=-huge)):
        res = strict(epsd3, **dict(ROLL, **change))
        assert all_finite(res) and not res.torque.any()
    res = strict(history, **dict(TANG, shear=huge, kt=1e-10))
    assert all_finite(res) and not res.ft.any()
    assert all_finite(strict(hertz, **dict(HERTZ, vn=[1e308, 1e308], beta=0.0)))


def test_float32_mode_takes_finite_values_within_its_range_without_a_warning() -> None:
    """The float32 conversion summed the converted input and warned when the sum of
    finite float32 values overflowed."""
    res = strict(epsd3, **dict(ROLL, m_hist=np.full((3, 2), 3e38), dtype=np.float32))
    assert all_finite(res) and res.torque.dtype == np.float32


# --- properties: finite in, finite out or a named error --------------------------------

ANY = st.floats(allow_nan=False, allow_infinity=False)  # every finite float, subnormals too
NONNEG = st.floats(min_value=0.0, allow_infinity=False)
VEC = st.lists(ANY, min_size=6, max_size=6).map(lambda v: np.array(v).reshape(3, 2))


@given(VEC, VEC, st.lists(NONNEG, min_size=3, max_size=3), st.lists(ANY, min_size=3, max_size=3),
       NONNEG, st.floats(min_value=5e-324, allow_infinity=False), st.booleans(), st.booleans())
def test_epsd3_gives_finite_results_or_a_named_error(
        w: np.ndarray, m_hist: np.ndarray, nonneg: list[float], signed: list[float],
        k_fac: float, dt: float, torsion: bool, update: bool) -> None:
    """Any finite inputs within the model's ranges (kn, r_eff, i_r, k_fac >= 0, dt > 0; the
    others of any sign and size): finite results, or the overflow error exactly where
    the unchecked kernel returns NaN or inf. Never a warning."""
    kn, r_eff, i_r = nonneg
    fn, rmu, eta_r = signed
    args = dict(w=w, en=EN, m_hist=m_hist, kn=kn, fn=fn, r_eff=r_eff, i_r=i_r, rmu=rmu,
                eta_r=eta_r, k_fac=k_fac, dt=dt, torsion_torque=torsion, update_history=update)
    finite = all_finite(unchecked(epsd3, **args))
    try:
        res = strict(epsd3, **args)
    except InputError as err:
        assert not finite and "give NaN or inf from finite inputs" in str(err)
    else:
        assert finite and all_finite(res)


@given(VEC, VEC, NONNEG, ANY, ANY, ANY, st.floats(min_value=5e-324, allow_infinity=False),
       st.booleans())
def test_history_gives_finite_results_or_a_named_error(
        shear: np.ndarray, vtr: np.ndarray, kt: float, gammat: float, fn: float, mu: float,
        dt: float, update: bool) -> None:
    args = dict(shear=shear, vtr=vtr, en=EN, kt=kt, gammat=gammat, fn=fn, mu=mu, dt=dt,
                update_history=update)
    finite = all_finite(unchecked(history, **args))
    try:
        res = strict(history, **args)
    except InputError as err:
        assert not finite and "give NaN or inf from finite inputs" in str(err)
    else:
        assert finite and all_finite(res)


POS = st.floats(min_value=5e-324, allow_infinity=False)


@given(NONNEG, ANY, POS, POS, POS, NONNEG, ANY, st.booleans())
def test_normal_laws_give_finite_results_or_a_named_error(
        overlap: float, vn: float, r_eff: float, m_eff: float, y_eff: float, g_eff: float,
        shape: float, limit: bool) -> None:
    """``shape`` is beta (Hertz) and ln e (Hooke); V = 1 m/s."""
    common = dict(overlap=[overlap], vn=[vn], r_eff=[r_eff], m_eff=[m_eff], y_eff=[y_eff],
                  limit_force=limit)
    for law, args in ((hertz, dict(common, g_eff=[g_eff], beta=[shape])),
                      (hooke, dict(common, log_e=[shape], characteristic_velocity=1.0))):
        finite = all_finite(unchecked(law, **args))
        try:
            res = strict(law, **args)
        except InputError as err:
            assert not finite and "give NaN or inf from finite inputs" in str(err)
        else:
            assert finite and all_finite(res)
