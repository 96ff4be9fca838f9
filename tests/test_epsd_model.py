"""``rolling_friction epsd``: LIGGGHTS' epsd3 algorithm with the prefactor fixed at 2.25.

Spec 5.5: ``src/rolling_model_epsd.h`` computes ``k_r = 2.25 k_n rmu^2 R_r^2`` and is otherwise
epsd3, so with ``rollingStiffness 2.25`` the two give identical bits, and epsd ignores a
``rollingStiffness`` that a deck defines. Checked against the epsd3 stepper (always) and the
LIGGGHTS binary (when it is on PATH).
"""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from epsd3.dem.model import ContactModel, MaterialTables
from epsd3.errors import MissingPropertyError
from epsd3.laws.rolling import EPSD_STIFFNESS
from epsd3.material.properties import PropertyRegistry
from liggghts_scenes import deviation, pair_on_plane, run_epsd3, run_liggghts, sphere_on_plane

LIGGGHTS = shutil.which("liggghts")
SCENES = {"sphere": lambda **kw: sphere_on_plane(steps=400, **kw),
          "pair": lambda **kw: pair_on_plane(steps=400, **kw)}


@pytest.mark.parametrize("name", SCENES)
def test_epsd_is_epsd3_at_2_25_to_the_bit(name: str) -> None:
    """Whatever rollingStiffness the registry holds (10 here), epsd runs with 2.25."""
    steps, epsd = run_epsd3(SCENES[name](rolling="epsd", k_fac=10.0, torsion=True))
    _, epsd3 = run_epsd3(SCENES[name](rolling="epsd3", k_fac=2.25, torsion=True))
    _, stiffer = run_epsd3(SCENES[name](rolling="epsd3", k_fac=10.0, torsion=True))
    assert steps.size == 401
    np.testing.assert_array_equal(epsd, epsd3)
    assert not np.array_equal(epsd, stiffer)  # the prefactor matters in these scenes


def test_epsd_needs_no_rolling_stiffness_and_names_itself_when_a_table_is_missing() -> None:
    reg = PropertyRegistry(1)
    for name, style, values in (("youngsModulus", "peratomtype", [1e7]),
                                ("poissonsRatio", "peratomtype", [0.3]),
                                ("coefficientRestitution", "peratomtypepair", [[0.5]]),
                                ("coefficientFriction", "peratomtypepair", [[0.5]]),
                                ("coefficientRollingFriction", "peratomtypepair", [[0.1]])):
        reg.set(name, style, values)
    with pytest.raises(MissingPropertyError, match=r"rolling_model epsd\b"):
        MaterialTables.from_registry(reg, ContactModel(rolling="epsd"))
    reg.set("coefficientRollingViscousDamping", "peratomtypepair", [[0.3]])
    tables = MaterialTables.from_registry(reg, ContactModel(rolling="epsd"))
    assert tables.k_fac == EPSD_STIFFNESS == 2.25


@pytest.mark.liggghts
@pytest.mark.skipif(LIGGGHTS is None, reason="the liggghts binary is not on PATH "
                    "(apt-get install liggghts)")
@pytest.mark.parametrize("name", SCENES)
def test_epsd_matches_liggghts(name: str) -> None:
    """Every step to 1e-9 of each column's maximum, as the epsd3 live tests (measured: 0)."""
    scene = SCENES[name](rolling="epsd", k_fac=10.0, torsion=True)
    steps, ref = run_liggghts(scene, LIGGGHTS)
    got_steps, got = run_epsd3(scene)
    assert (steps == got_steps).all()
    err = deviation(ref, got)
    print(f"epsd {name}: {err:.1e}")
    assert err <= 1e-9
