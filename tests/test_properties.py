"""PropertyRegistry: LIGGGHTS 3.8.0 construction and run-init checks, tables, text round trip.

The quoted error texts are those LIGGGHTS 3.8.0 prints (spec section 9.2); the ranges are
those of spec section 9.3, with the boundary values confirmed by runs of 3.8.0.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from epsd3.errors import (
    InputError,
    LiggghtsCompatibilityWarning,
    MissingPropertyError,
    ParseError,
    PropertyError,
)
from epsd3.errors import ScriptFileError as ScriptNotFoundError
from epsd3.material.properties import PropertyRegistry
from epsd3.material.requirements import MODEL_PROPERTIES
from epsd3.testing.strategies import property_registries

REFERENCE = Path(__file__).parent / "data" / "reference_scripts"
HERTZ_EPSD3 = ("hertz", "history", "epsd3")


def full(ntypes: int = 1, units: str = "si", **flags: bool) -> PropertyRegistry:
    """A registry with every property hertz/history/epsd3 needs (valid values)."""
    reg = PropertyRegistry(ntypes, units, **flags)
    n = ntypes
    reg.set("youngsModulus", "peratomtype", [1e7] * n, fix_id="m1", line=11)
    reg.set("poissonsRatio", "peratomtype", [0.3] * n, fix_id="m2", line=12)
    for k, name in enumerate(("coefficientRestitution", "coefficientFriction",
                              "coefficientRollingFriction", "coefficientRollingViscousDamping")):
        reg.set(name, "peratomtypepair", np.full((n, n), 0.5), fix_id=f"m{k + 3}", line=13 + k)
    reg.set("rollingStiffness", "scalar", 2.25, fix_id="m7", line=17)
    return reg


def only_error(reg: PropertyRegistry, models=HERTZ_EPSD3, **kw) -> str:
    issues = reg.issues(models, **kw)
    assert len(issues) == 1, [i.message for i in issues]
    return issues[0].message


# ---------------------------------------------------------------------- construction (9.1/9.2)
def test_styles_and_row_major_storage():
    reg = PropertyRegistry(2)
    reg.set("k", "scalar", 2.5)
    reg.set("y", "atomtype", [1.0, 2.0])
    reg.set("m", "matrix", [1, 2, 3, 4, 5, 6], n_cols=3)
    reg.set("e", "atomtypepair", [[0.5, 0.6], [0.6, 0.7]])
    assert reg["y"].style == "peratomtype" and reg["e"].style == "peratomtypepair"
    assert reg.scalar("k") == 2.5
    assert reg.per_type("y").tolist() == [1.0, 2.0]
    assert reg["m"].n_rows == 2 and reg.pair_table("m").tolist() == [[1.0, 2.0], [4.0, 5.0]]
    assert reg.pair_table("e")[0, 1] == 0.6


def test_scalar_uses_first_value_and_warns_about_the_rest():
    reg = PropertyRegistry(1)
    with pytest.warns(LiggghtsCompatibilityWarning, match="LIGGGHTS uses the first"):
        reg.set("rollingStiffness", "scalar", [2.25, 0.5])
    assert reg.scalar("rollingStiffness") == 2.25


def test_unknown_style():
    with pytest.raises(PropertyError) as exc:
        PropertyRegistry(1).set("youngsModulus", "pertype", [1e7], fix_id="m1", line=11)
    assert str(exc.value).startswith(
        "Fix property/global (id m1): Unknown style. Valid styles are scalar, vector, "
        "atomtype/peratomtype, matrix, or atomtypepair/peratomtypepair")
    assert (exc.value.name, exc.value.fix_id, exc.value.line) == ("youngsModulus", "m1", 11)


def test_values_not_a_multiple_of_ncols():
    with pytest.raises(PropertyError, match=r"^Fix property/global \(id m4\): the number of "
                       r"default values must be a multiple of nCols\."):
        PropertyRegistry(2).set("coefficientFriction", "matrix", [0.5, 0.4, 0.3], n_cols=2,
                                fix_id="m4")
    with pytest.raises(PropertyError, match="multiple of nCols"):
        PropertyRegistry(1).set("coefficientFriction", "matrix", [0.5], n_cols=0)


def test_negative_ncols_is_refused():
    with pytest.raises(PropertyError, match="nCols must be >= 1"):
        PropertyRegistry(1).set("coefficientFriction", "peratomtypepair", [0.5], n_cols=-1)


def test_peratomtypepair_must_be_square():
    with pytest.raises(PropertyError) as exc:
        PropertyRegistry(2).set("coefficientFriction", "peratomtypepair", [0.5, 0.4],
                                n_cols=1, fix_id="m4")
    assert str(exc.value).startswith(
        "Fix property/global (id m4): per-atomtype property matrix must be symmetric, i.e. N "
        "atom types require you to define N columns and N rows with N*N total values")


def test_peratomtypepair_must_be_exactly_symmetric():
    with pytest.raises(PropertyError) as exc:
        PropertyRegistry(2).set("coefficientFriction", "peratomtypepair",
                                [0.5, 0.4, 0.4 + 1e-17 + 5e-17, 0.3], n_cols=2, fix_id="m4",
                                line=14)
    text = str(exc.value)
    assert text.startswith("Fix property/global (id m4): per-atomtype property matrix must be "
                           "symmetric (coefficientFriction: type pair 1-2 is 0.4 but 2-1 is "
                           "0.4000000000000001)")
    assert "fix m4 all property/global coefficientFriction peratomtypepair 2 0.5 0.4 0.4 0.3" \
        in text
    assert exc.value.line == 14


def test_matrix_style_is_not_checked_for_symmetry_but_use_is_noted():
    reg = full(2)
    reg.remove("coefficientFriction")
    reg.set("coefficientFriction", "matrix", [[0.5, 0.1], [0.5, 0.5]], fix_id="m4")
    (issue,) = reg.issues(["history"])
    assert issue.severity == "warning" and not issue.liggghts_refuses
    assert "type pair 1-2 is 0.1 but 2-1 is 0.5" in issue.message
    assert reg.gather("coefficientFriction", np.array([1, 2]), np.array([2, 1])).tolist() == [
        0.1, 0.5]


def test_duplicate_name():
    reg = PropertyRegistry(1)
    reg.set("youngsModulus", "peratomtype", [1e7], fix_id="m1", line=11)
    with pytest.raises(PropertyError) as exc:
        reg.set("youngsModulus", "peratomtype", [2e7], fix_id="m1b", line=12)
    assert str(exc.value).startswith("Fix property/global (id m1b): There is already a fix that "
                                     "registers a variable of the same name (fix m1, line 11)")
    assert reg.per_type("youngsModulus").tolist() == [1e7]


def test_same_fix_id_replaces_like_liggghts():
    reg = PropertyRegistry(1)
    reg.set("youngsModulus", "peratomtype", [1e7], fix_id="m1")
    reg.set("youngsModulus", "peratomtype", [2e7], fix_id="m1")
    assert reg.per_type("youngsModulus").tolist() == [2e7]
    reg.set("poissonsRatio", "peratomtype", [0.3], fix_id="m1")  # other name, same id
    assert "youngsModulus" not in reg and len(reg) == 1


@pytest.mark.parametrize("values", [[float("inf")], [float("nan")], ["a"]])
def test_values_must_be_finite_numbers(values):
    with pytest.raises(PropertyError, match="youngsModulus"):
        PropertyRegistry(1).set("youngsModulus", "peratomtype", values)


def test_nested_table_and_flat_list_give_the_same_property():
    a, b = PropertyRegistry(2), PropertyRegistry(2)
    a.set("e", "peratomtypepair", [[0.5, 0.6], [0.6, 0.7]])
    b.set("e", "peratomtypepair", [0.5, 0.6, 0.6, 0.7], n_cols=2)
    assert a == b
    with pytest.raises(PropertyError, match="n_cols=3 but the table has 2 columns"):
        PropertyRegistry(2).set("e", "peratomtypepair", [[0.5, 0.6], [0.6, 0.7]], n_cols=3)


# ---------------------------------------------------------------------- run-init lengths (9.1)
def test_peratomtype_needs_exactly_ntypes_values():
    reg = full(1)
    reg.set("youngsModulus", "peratomtype", [1e7, 2e7], fix_id="m1", line=11)
    msg = only_error(reg)
    assert msg.startswith("Fix property/global (id m1): Fix property/global: Length not correct "
                          "for variable youngsModulus, length should be equal to 1 (= number of "
                          "atom types)")
    with pytest.raises(PropertyError, match="length should be equal to 1"):
        reg.require(HERTZ_EPSD3)


@pytest.mark.parametrize("values", [[0.5], [0.5] * 9])
def test_peratomtypepair_needs_exactly_ntypes_squared_values(values):
    reg = full(2)
    reg.remove("coefficientFriction")
    n = math.isqrt(len(values))
    reg.set("coefficientFriction", "peratomtypepair", values, n_cols=n, fix_id="m4")
    msg = only_error(reg)
    assert msg.startswith("Fix property/global (id m4): Fix property/global: Length not correct "
                          "for variable coefficientFriction, length should be equal to 4 ( = "
                          "number of atom types * number of atom types)")


def test_counts_are_checked_for_unused_properties_too():
    reg = full(1)
    reg.set("thermalConductivity", "peratomtype", [1.0, 2.0])
    assert "thermalConductivity" in only_error(reg)


def test_vector_and_matrix_need_only_the_types_in_use():
    reg = full(2)
    reg.set("youngsModulus", "vector", [1e7], fix_id="m1")
    reg.remove("coefficientFriction")
    reg.set("coefficientFriction", "matrix", [0.5], n_cols=1, fix_id="m4")
    assert reg.issues(HERTZ_EPSD3, max_type=1) == []
    messages = [i.message for i in reg.issues(HERTZ_EPSD3, max_type=2)]
    assert any(m.startswith("Fix property/global (id m1): Length not sufficient for variable "
                            "youngsModulus for usage with model hertz") for m in messages)
    assert any(m.startswith("Fix property/global (id m4): Length not sufficient for variable "
                            "coefficientFriction for usage with tangential_model history")
               for m in messages)


@pytest.mark.parametrize(("values", "n_cols", "which"), [
    ([0.5, 0.5], 1, "column"), ([0.5] * 4, 4, "row"),
])
def test_matrix_too_small_in_one_direction(values, n_cols, which):
    reg = full(2)
    reg.remove("coefficientFriction")
    reg.set("coefficientFriction", "matrix", values, n_cols=n_cols, fix_id="m4")
    assert only_error(reg).startswith(
        f"Fix property/global (id m4): Trying to access matrix, but {which} index out of bounds")


# ---------------------------------------------------------------------- lookups by models
@pytest.mark.parametrize(("model", "name", "caller"), [
    (m, r.name, r.caller) for m, spec in MODEL_PROPERTIES.items() for r in spec.requires
])
def test_missing_property_names_its_caller_and_the_line_to_add(model, name, caller):
    reg = full(2)
    reg.set("characteristicVelocity", "scalar", 1.0, fix_id="m8")
    reg.remove(name)
    issues = reg.issues([model])
    assert len(issues) == 1
    issue = issues[0]
    assert issue.missing and issue.liggghts_refuses
    assert issue.message == (f"Could not locate a fix/property storing value(s) for {name} as "
                             f"requested by {caller}.")
    style = next(r.style for r in MODEL_PROPERTIES[model].requires if r.name == name)
    assert re.match(rf"add: fix m\d+ all property/global {name} {style} ", issue.remedy)
    with pytest.raises(MissingPropertyError, match=f"all property/global {name} {style}"):
        reg.require([model])


def test_model_table():
    needs = {m: [r.name for r in spec.requires] for m, spec in MODEL_PROPERTIES.items()}
    assert needs["epsd3"] == ["coefficientRollingFriction", "coefficientRollingViscousDamping",
                              "rollingStiffness"]
    assert needs["epsd2"] == needs["cdt"] == ["coefficientRollingFriction"]
    assert needs["hooke"] == ["youngsModulus", "poissonsRatio", "characteristicVelocity",
                              "coefficientRestitution"]


def test_wrong_style_scalar_required():
    reg = full(1)
    reg.remove("rollingStiffness")
    reg.set("rollingStiffness", "peratomtype", [2.25], fix_id="m7")
    issue = reg.issues(["epsd3"])[0]
    assert issue.message.startswith(
        "Fix property/global (id m7): scalar style required for fix property/global variable "
        "rollingStiffness for usage with rolling_model epsd3")
    assert issue.remedy == "fix m7 all property/global rollingStiffness scalar 2.25"


def test_wrong_style_peratomtype_required():
    reg = full(2)
    reg.remove("youngsModulus")
    reg.set("youngsModulus", "scalar", 1e7, fix_id="m1")
    issue = reg.issues(["hertz"])[0]
    assert issue.message.startswith(
        "Fix property/global (id m1): peratomtype style required for fix property/global "
        "variable youngsModulus for usage with model hertz")
    assert issue.remedy == "fix m1 all property/global youngsModulus peratomtype 10000000.0 " \
                           "10000000.0"


def test_shared_property_is_checked_once_for_its_first_requester():
    reg = full(1)
    reg.remove("youngsModulus")
    issues = reg.issues(["hertz", "hooke"])
    assert [i.name for i in issues].count("youngsModulus") == 1
    assert "requested by model hertz" in issues[0].message


def test_unknown_model_keyword():
    with pytest.raises(InputError, match="'luding'"):
        full().issues(["luding"])


# ---------------------------------------------------------------------- sanity ranges (9.3)
def with_value(name: str, value: float, units: str = "si", **flags: bool) -> PropertyRegistry:
    reg = full(1, units, **flags)
    reg.set("characteristicVelocity", "scalar", 1.0, fix_id="m8")
    prop = reg.remove(name)
    reg.set(name, prop.style, [value] if prop.style != "peratomtypepair" else [[value]],
            fix_id=prop.fix_id, line=prop.line)
    return reg


@pytest.mark.parametrize(("name", "value", "units", "flags"), [
    ("youngsModulus", 5e6, "si", {}), ("youngsModulus", 1e9, "si", {}),
    ("youngsModulus", 4e6, "si", {"soft_particles": True}),
    ("youngsModulus", 2e9, "si", {"hard_particles": True}),
    ("youngsModulus", 5e7, "cgs", {}), ("youngsModulus", 1e10, "cgs", {}),
    ("youngsModulus", 1.0, "lj", {}), ("youngsModulus", 1e12, "lj", {}),
    ("poissonsRatio", 0.5, "si", {}), ("poissonsRatio", 0.0, "si", {}),
    ("coefficientRestitution", 0.051, "si", {}), ("coefficientRestitution", 1.0, "si", {}),
    ("rollingStiffness", 1.0, "si", {}), ("rollingStiffness", 0.5, "cgs", {}),
    ("rollingStiffness", 0.5, "lj", {}),
    ("characteristicVelocity", 1e-2, "si", {}), ("characteristicVelocity", 1e-3, "cgs", {}),
    ("coefficientFriction", -0.5, "si", {}), ("coefficientRollingFriction", -0.1, "si", {}),
    ("coefficientRollingViscousDamping", -0.3, "si", {}),
])
def test_sanity_accepts(name, value, units, flags):
    reg = with_value(name, value, units, **flags)
    if units != "si":  # the fixture's 1e7 is outside the CGS range
        reg.set("youngsModulus", "peratomtype", [value if name == "youngsModulus" else 1e8],
                fix_id="m1")
    assert reg.issues((*HERTZ_EPSD3, "hooke")) == []


@pytest.mark.parametrize(("name", "value", "units", "message"), [
    ("youngsModulus", 4e6, "si", "youngsModulus >= 5e6 required for SI units (use command "
                                 "'soft_particles yes' to override)"),
    ("youngsModulus", 2e9, "si", "youngsModulus <= 1e9 required for SI units (use command "
                                 "'hard_particles yes' to override)"),
    ("youngsModulus", 4e7, "cgs", "youngsModulus >= 5e7 required for CGS units (use command "
                                  "'soft_particles yes' to override)"),
    ("youngsModulus", 2e10, "cgs", "youngsModulus <= 1e10 required for CGS units (use command "
                                   "'hard_particles yes' to override)"),
    ("poissonsRatio", 0.6, "si", "0 <= poissonsRatio <= 0.5 required"),
    ("poissonsRatio", -0.1, "lj", "0 <= poissonsRatio <= 0.5 required"),
    ("coefficientRestitution", 0.05, "si", "0.05 < coefficientRestitution <= 1 required"),
    ("coefficientRestitution", 1.1, "cgs", "0.05 < coefficientRestitution <= 1 required"),
    ("rollingStiffness", 0.9, "si", "rollingStiffness >= 1 required for SI units"),
    ("characteristicVelocity", 0.009, "si", "characteristicVelocity >= 1e-2 required for SI "
                                            "units"),
])
def test_sanity_rejects(name, value, units, message):
    reg = with_value(name, value, units)
    if units == "cgs" and name != "youngsModulus":
        reg.set("youngsModulus", "peratomtype", [1e8], fix_id="m1")
    issues = reg.issues((*HERTZ_EPSD3, "hooke"))
    assert [i.message.split(":")[0] for i in issues] == [message]
    assert issues[0].name == name and issues[0].liggghts_refuses
    with pytest.raises(PropertyError, match="required"):
        reg.require((*HERTZ_EPSD3, "hooke"))


def test_sanity_names_every_bad_type_and_only_types_in_use():
    reg = full(3)
    reg.set("youngsModulus", "peratomtype", [1e7, 4e6, 3e6], fix_id="m1", line=11)
    msg = only_error(reg)
    assert msg.endswith("youngsModulus of type 2 = 4000000.0, 3 = 3000000.0 (fix m1, line 11).")
    assert reg.issues(HERTZ_EPSD3, max_type=1) == []


def test_properties_no_model_uses_are_not_range_checked():
    reg = full(1)
    reg.set("poissonsRatio", "peratomtype", [0.9], fix_id="m2")
    assert reg.issues(["epsd3"]) == []


# ---------------------------------------------------------------------- epsd3 prefactor name
def doc_named(value: float = 2.25) -> PropertyRegistry:
    reg = full(1)
    reg.remove("rollingStiffness")
    reg.set("coeffRollingStiffness", "scalar", value, fix_id="m7", line=17)
    return reg


def test_coeff_rolling_stiffness_accepted_from_python_with_a_warning():
    reg = doc_named()
    assert reg.rolling_stiffness_name == "coeffRollingStiffness"
    with pytest.warns(LiggghtsCompatibilityWarning,
                      match=r"Could not locate a fix/property storing value\(s\) for "
                            r"rollingStiffness as requested by rolling_model epsd3\..*renamed?"):
        reg.require(HERTZ_EPSD3)
    with pytest.warns(LiggghtsCompatibilityWarning, match="rollingStiffness"):
        assert reg.rolling_stiffness() == 2.25


def test_coeff_rolling_stiffness_is_refused_by_liggghts():
    (issue,) = doc_named().issues(HERTZ_EPSD3)
    assert issue.liggghts_refuses and not issue.epsd3_refuses
    assert issue.line == 17
    assert issue.remedy == ("rename the property: fix m7 all property/global rollingStiffness "
                            "scalar 2.25")


def test_coeff_rolling_stiffness_still_gets_the_si_check():
    issues = doc_named(0.5).issues(["epsd3"])
    assert [i.message.split(":")[0] for i in issues][1] == ("rollingStiffness >= 1 required for "
                                                           "SI units")


def test_both_prefactor_names_differing_is_an_error():
    reg = full(1)
    reg.set("coeffRollingStiffness", "scalar", 3.0, fix_id="m8")
    with pytest.raises(PropertyError, match="differ"):
        reg.rolling_stiffness()
    assert only_error(reg).startswith("Fix property/global (id m7) rollingStiffness = 2.25")
    reg.remove("coeffRollingStiffness")
    reg.set("coeffRollingStiffness", "scalar", 2.25, fix_id="m8")
    assert reg.rolling_stiffness() == 2.25
    assert reg.rolling_stiffness_name == "rollingStiffness"


def test_luding_coeff_rolling_stiffness_is_not_the_prefactor():
    reg = full(1)
    reg.remove("rollingStiffness")
    reg.set("coeffRollingStiffness", "peratomtypepair", [[0.5]], fix_id="m7")
    assert reg.rolling_stiffness_name is None
    with pytest.raises(MissingPropertyError, match="kR2kcMax of rolling_friction luding"):
        reg.rolling_stiffness()


def test_to_liggghts_renames_only_on_request():
    reg = doc_named()
    assert "coeffRollingStiffness scalar 2.25" in reg.to_liggghts()
    text = reg.to_liggghts(liggghts_names=True)
    assert "fix m7 all property/global rollingStiffness scalar 2.25" in text
    assert "coeffRollingStiffness" not in text.split("\n", 1)[1]
    renamed = PropertyRegistry.from_liggghts(text)
    assert renamed.issues(HERTZ_EPSD3) == []


# ---------------------------------------------------------------------- tables
def test_effective_moduli_and_beta_match_the_liggghts_formulas_bit_for_bit():
    reg = PropertyRegistry.from_liggghts(REFERENCE / "in.pair_mixed_on")
    y, nu = [1e7, 2e7], [0.3, 0.25]
    e = [[0.6, 0.7], [0.7, 0.8]]
    for a in range(2):
        for b in range(2):
            ystar = 1.0 / ((1.0 - pow(nu[a], 2.0)) / y[a] + (1.0 - pow(nu[b], 2.0)) / y[b])
            gstar = 1.0 / (2.0 * (2.0 - nu[a]) * (1.0 + nu[a]) / y[a]
                           + 2.0 * (2.0 - nu[b]) * (1.0 + nu[b]) / y[b])
            log_e = math.log(e[a][b])
            beta = log_e / math.sqrt(pow(log_e, 2.0) + pow(math.pi, 2.0))
            assert reg.youngs_effective()[a, b] == ystar
            assert reg.shear_effective()[a, b] == gstar
            assert reg.beta()[a, b] == beta
    # the derived values stored with the reference run (case.json of pair_mixed_on)
    assert reg.youngs_effective()[0, 1] == 7252946.509519492
    assert reg.shear_effective()[0, 1] == 1513431.706394249


def test_tables_read_types_up_to_max_type():
    reg = full(2)
    assert reg.per_type("youngsModulus", max_type=1).shape == (1,)
    assert reg.pair_table("coefficientFriction", max_type=1).shape == (1, 1)
    with pytest.raises(InputError, match="max_type"):
        reg.per_type("youngsModulus", max_type=3)


def test_accessors_report_missing_and_wrong_style():
    reg = full(1)
    with pytest.raises(MissingPropertyError, match="characteristicVelocity"):
        reg.scalar("characteristicVelocity")
    with pytest.raises(PropertyError, match="scalar style required"):
        reg.scalar("youngsModulus")
    with pytest.raises(PropertyError, match="peratomtypepair style required"):
        reg.pair_table("youngsModulus")


symmetric_tables = st.integers(1, 4).flatmap(lambda n: st.tuples(
    st.just(n),
    st.lists(st.floats(-1e3, 1e3), min_size=n * (n + 1) // 2, max_size=n * (n + 1) // 2),
    st.lists(st.integers(1, n), min_size=1, max_size=30),
    st.lists(st.integers(1, n), min_size=1, max_size=30),
))


@settings(derandomize=True, max_examples=60, deadline=None)
@given(symmetric_tables)
def test_gather_is_symmetric_and_matches_brute_force(case):
    n, upper, it, jt = case
    table = np.zeros((n, n))
    table[np.triu_indices(n)] = upper
    table = table + np.triu(table, 1).T
    reg = PropertyRegistry(n)
    reg.set("coefficientFriction", "peratomtypepair", table)
    m = min(len(it), len(jt))
    i, j = np.array(it[:m]), np.array(jt[:m])
    ab = reg.gather("coefficientFriction", i, j)
    assert np.array_equal(ab, reg.gather("coefficientFriction", j, i))
    assert ab.tolist() == [table[a - 1][b - 1] for a, b in zip(i, j, strict=True)]


def test_gather_per_type():
    reg = full(2)
    reg.set("youngsModulus", "peratomtype", [1e7, 2e7], fix_id="m1")
    assert reg.gather("youngsModulus", np.array([2, 1, 2])).tolist() == [2e7, 1e7, 2e7]


@pytest.mark.parametrize(("itype", "message"), [
    (np.array([1, 3]), "`itype` has atom type 3 at index 1; atom types run from 1 to ntypes = 2"),
    (np.array([0]), "`itype` has atom type 0 at index 0"),
    (np.array([1.0]), "`itype` must be a 1-D array of integer atom types"),
    (np.array([[1]]), "`itype` must be a 1-D array"),
])
def test_gather_validates_types(itype, message):
    with pytest.raises(InputError, match=message.replace("(", r"\(").replace(")", r"\)")):
        full(2).gather("coefficientFriction", itype, np.ones(itype.shape, dtype=int))


def test_gather_shapes_must_match():
    with pytest.raises(InputError, match="same shape"):
        full(2).gather("coefficientFriction", np.array([1, 2]), np.array([1]))


# ---------------------------------------------------------------------- text round trip
@settings(derandomize=True, max_examples=80, deadline=None)
@given(property_registries())
def test_to_liggghts_from_liggghts_round_trips_bit_exactly(reg):
    back = PropertyRegistry.from_liggghts(reg.to_liggghts())
    assert back == reg
    for p, q in zip(reg, back, strict=True):
        assert p.values.tobytes() == q.values.tobytes()
        assert q.fix_id == (p.fix_id or q.fix_id)


def test_from_liggghts_reads_a_script_file_and_ignores_other_commands():
    reg = PropertyRegistry.from_liggghts(REFERENCE / "in.roll_plane_hooke")
    assert (reg.ntypes, reg.units, len(reg)) == (1, "si", 8)
    assert reg.scalar("characteristicVelocity") == 1.0
    assert reg["rollingStiffness"].line == 19 and reg["rollingStiffness"].fix_id == "m7"
    assert PropertyRegistry.from_liggghts(str(REFERENCE / "in.roll_plane_hooke")) == reg


def test_from_liggghts_applies_unfix_and_flags():
    reg = PropertyRegistry.from_liggghts(
        "units cgs\ncreate_box 1 domain\nsoft_particles yes\n"
        "fix m1 all property/global youngsModulus peratomtype 1e3\nunfix m1\n")
    assert (reg.units, reg.soft_particles, len(reg)) == ("cgs", True, 0)


def test_from_liggghts_needs_the_number_of_types():
    with pytest.raises(ParseError, match="create_box"):
        PropertyRegistry.from_liggghts("fix m7 all property/global rollingStiffness scalar 2.25\n")


@pytest.mark.parametrize("path", ["in.mistyped", "decks/in.scene", "my decks/scene.lmp",
                                  "C:\\decks\\in.x", "scene"])
def test_from_liggghts_names_a_mistyped_path(tmp_path, monkeypatch, path: str):
    """It used to be read as script text: "no create_box command"."""
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ScriptNotFoundError) as exc:
        PropertyRegistry.from_liggghts(path)
    assert isinstance(exc.value, FileNotFoundError) and exc.value.filename == path
    assert "no such file (PropertyRegistry.from_liggghts reads a str" in str(exc.value)
    with pytest.raises(ScriptNotFoundError):
        PropertyRegistry.from_liggghts(tmp_path / path)


@pytest.mark.parametrize("text", ["units si", "pair_style gran model hertz",
                                  "fix m7 all property/global rollingStiffness scalar 2.25"])
def test_from_liggghts_reads_one_line_of_script_as_text(text: str):
    with pytest.raises(ParseError, match="create_box"):  # text: it names no atom types
        PropertyRegistry.from_liggghts(text)


@pytest.mark.parametrize("e", [0.0, -0.5])
def test_beta_refuses_a_restitution_without_a_logarithm(e: float):
    """``math domain error`` before; LIGGGHTS 3.8.0 stops on both with this text."""
    reg = full(2)
    reg.set("coefficientRestitution", "peratomtypepair", [[0.5, e], [e, 0.5]], fix_id="m3")
    with pytest.raises(PropertyError, match=r"^0\.05 < coefficientRestitution <= 1 required: "
                       r"types 1-2 have") as exc:
        reg.beta()
    assert (exc.value.name, exc.value.fix_id) == ("coefficientRestitution", "m3")
    reg.set("coefficientRestitution", "peratomtypepair", np.full((2, 2), 0.03), fix_id="m3")
    assert reg.beta()[0, 0] == pytest.approx(-0.7448, abs=1e-4)  # (0, 0.05] still has a beta


def test_from_liggghts_raises_construction_errors_with_the_line():
    with pytest.raises(PropertyError) as exc:
        PropertyRegistry.from_liggghts("create_box 2 d\nfix m4 all property/global "
                                       "coefficientFriction peratomtypepair 2 0.5 0.4 0.3 0.3\n")
    assert exc.value.line == 2 and exc.value.fix_id == "m4"


def test_registry_constructor_validates():
    with pytest.raises(InputError, match="ntypes"):
        PropertyRegistry(0)
    with pytest.raises(InputError, match="units"):
        PropertyRegistry(1, "SI")
