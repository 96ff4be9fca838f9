"""Live differential tests: the same scene run by LIGGGHTS 3.8.0 and by epsd3.

Scenes are drawn by hypothesis (initial motion, coefficients, stiffness prefactor,
normal model, torsion, 2D) and written as LIGGGHTS input scripts by
``tests/liggghts_scenes.py``; every step of the two runs must agree to 1e-9 of each
column's maximum (measured: identical bits). Skipped when ``liggghts`` is not on PATH
(``apt-get install liggghts``); CI installs it.
"""

from __future__ import annotations

import shutil

import pytest
from hypothesis import HealthCheck, given, settings

from epsd3.testing.strategies import sphere_on_plane_parameters
from liggghts_scenes import deviation, pair_on_plane, run_epsd3, run_liggghts, sphere_on_plane

LIGGGHTS = shutil.which("liggghts")
pytestmark = [pytest.mark.liggghts,
              pytest.mark.skipif(LIGGGHTS is None, reason="the liggghts binary is not on PATH "
                                 "(apt-get install liggghts)")]
RTOL = 1e-9

sphere_scenes = sphere_on_plane_parameters().map(lambda p: sphere_on_plane(**p, steps=300))


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(sphere_scenes)
def test_random_sphere_on_plane_matches_liggghts(scene: dict) -> None:
    steps, ref = run_liggghts(scene, LIGGGHTS)
    got_steps, got = run_epsd3(scene)
    assert (steps == got_steps).all()
    assert deviation(ref, got) <= RTOL


@pytest.mark.parametrize("extra", [{}, {"torsion": True}, {"normal": "hooke"},
                                   {"dimension": 2}, {"limit_force": True}],
                         ids=["hertz", "torsion", "hooke", "2d", "limitForce"])
def test_pair_on_plane_matches_liggghts(extra: dict) -> None:
    scene = pair_on_plane(steps=800, **extra)
    steps, ref = run_liggghts(scene, LIGGGHTS)
    got_steps, got = run_epsd3(scene)
    assert (steps == got_steps).all()
    err = deviation(ref, got)
    print(f"pair {extra}: {err:.1e}")
    assert err <= RTOL
