"""A moving (shear) primitive wall: a sphere put at rest on a belt running at V.

``fix wall/gran ... primitive type 1 zplane 0.0 shear x V``: the wall does not move, its
velocity V enters the tangential law only. A sphere (R = 10 mm, rho = 2500 kg/m^3,
mu = 0.5) set on it at rest first slides: Coulomb friction ``mu N`` drags it along and spins
it up backwards, until its contact point moves with the belt. Without rolling friction the
angular momentum about the line of action of the friction force is conserved (the friction
passes through it, gravity and the normal force balance on it), which gives the rigid-body
result ``v = (2/7) V`` (I = 2/5 m R^2). With rolling friction rmu the sphere then rolls
backwards relative to the (inertial) belt frame and is braked at ``(5/7) rmu g``: its speed
rises towards V on that line.

Each run is compared with a golden file of LIGGGHTS 3.8.0 (``tests/data/variants``, made by
``python tests/test_shear_wall.py --regenerate``), with LIGGGHTS live when it is on PATH, and
with these analytic results.
"""

from __future__ import annotations

import json
import math
import sys
from functools import cache

import numpy as np
import pytest

import liggghts_scenes as scenes
import scene_variants as sv

#: Belt velocity (m/s), gravity (m/s^2), the sphere's radius (m), friction and rolling friction.
V, G, R, MU, RMU = 0.1, 9.81, 0.01, 0.5, 0.1
#: Max deviation from LIGGGHTS relative to each column's maximum; measured 0.0 (identical
#: bits) for both runs when generated; 1e-9 is the contract of the other golden files.
TOLERANCE = 1e-9
EVERY = 10


def belt(rmu: float, steps: int) -> dict:
    """The sphere resting (centre at 9.99 mm, overlap 10 um) on the belt, at rest."""
    return scenes.sphere_on_plane(steps=steps, v=(0.0, 0.0, 0.0), omega=(0.0, 0.0, 0.0),
                                  rmu=rmu, mu=MU, shear=("x", V))


#: No rolling friction: settled by 30 ms; with it, braked at the analytic rate from 20 ms on.
VARIANTS = {"belt_shear_x": belt(0.0, 3000), "belt_shear_x_rolling": belt(RMU, 4000)}


@cache
def epsd3_run(name: str) -> tuple[np.ndarray, np.ndarray]:
    """Steps and rows (k, 1, 15) of epsd3's run of variant ``name`` (every step)."""
    return sv.run_epsd3(VARIANTS[name])


def contact_radius(frames: np.ndarray) -> float:
    """LIGGGHTS' lever arm of the wall contact at the end of a run, ``R - overlap / 2`` in m."""
    return R - 0.5 * (R - frames[-1, 0, 2])


@pytest.mark.parametrize("name", sorted(VARIANTS))
def test_matches_liggghts_golden_file(name: str) -> None:
    scene, steps, frames, tol = sv.load_golden(name)
    assert scene == json.loads(json.dumps(VARIANTS[name])), (
        "the scene changed: python tests/test_shear_wall.py --regenerate")
    err = sv.compare(epsd3_run(name), steps, frames)
    print(f"{name}: deviation {err:.1e} (tolerance {tol:g})")
    assert err <= tol


@pytest.mark.liggghts
@pytest.mark.skipif(sv.LIGGGHTS is None, reason="liggghts is not on PATH")
@pytest.mark.parametrize("name", sorted(VARIANTS))
def test_matches_liggghts_live(name: str) -> None:
    steps, frames = sv.run_liggghts(VARIANTS[name], sv.LIGGGHTS)
    err = sv.compare(epsd3_run(name), steps, frames)
    print(f"{name}: deviation {err:.1e} from a live LIGGGHTS run")
    assert err <= TOLERANCE


def test_sliding_phase_is_coulomb_friction() -> None:
    """While the contact slips, the friction on the sphere is +mu N exactly (N = f_z + m g).

    The first 5 steps are not: LIGGGHTS adds the tangential dashpot to a spring that is still
    below the Coulomb limit (spec: the damping is not capped), which is what epsd3 does too.
    The slip ends about 5.4 ms in (the rigid-body 2V/(7 mu g) = 5.8 ms, shortened by that
    first kick); the ratio f_x / (mu N) is 1 to rounding (1e-12) from step 5 to 540.
    """
    steps, frames = epsd3_run("belt_shear_x")
    mass = 2500.0 * (4.0 / 3.0) * math.pi * R**3
    fx, fz = frames[:, 0, 9], frames[:, 0, 11]
    ratio = fx / (MU * (fz + mass * G))
    sliding = np.flatnonzero(np.abs(ratio - 1.0) <= 1e-12)
    assert sliding[0] == 5 and np.array_equal(sliding, np.arange(5, sliding[-1] + 1))
    t_rigid = 2.0 * V / (7.0 * MU * G)
    assert 0.85 * t_rigid < steps[sliding[-1]] * VARIANTS["belt_shear_x"]["dt"] < t_rigid


def test_final_speed_is_two_sevenths_of_the_belt() -> None:
    """After the slip the sphere rolls with the belt at v = V I / (I + m c^2) -> (2/7) V.

    ``c = R - overlap/2`` is LIGGGHTS' lever arm of the wall contact (the friction acts
    ``overlap/2`` above the plane), 0.13 % below R here (equilibrium overlap 27 um), which
    puts v 0.19 % above the rigid (2/7) V: bound 0.5 %. Against the formula with c the
    measured gap is 8e-5 of v (the vertical oscillation of the first 10 ms exchanges a little
    angular momentum through the horizontal arm of N - m g): bound 5e-4. The speed has
    settled: it changes by 3e-7 m/s over the last 2 ms (bound 1e-6, 3.5e-5 of v).
    """
    _, frames = epsd3_run("belt_shear_x")
    v = frames[-200:, 0, 3]
    assert np.ptp(v) <= 1e-6
    c = contact_radius(frames)
    inertia = 0.4 * R * R  # I / m in m^2
    assert abs(v[-1] / (V * inertia / (inertia + c * c)) - 1.0) <= 5e-4
    assert abs(v[-1] / (2.0 / 7.0 * V) - 1.0) <= 5e-3
    assert v[-1] > 2.0 / 7.0 * V  # the arm is shorter than R


def test_rolling_friction_brakes_towards_the_belt_speed() -> None:
    """With rmu = 0.1 the speed rises at a = rmu g R c / (c^2 + 2/5 R^2) = (5/7) rmu g.

    Rolling without slip at full mobilisation (M = rmu R N, as LIGGGHTS' epsd3 caps it) on
    the lever arm c. A line fitted over 20-40 ms gives a slope 2e-6 from that formula;
    other windows after 15 ms move it by up to 1e-3 (the epsd3 spring's oscillation left
    from the end of the slip): bound 2e-3. The rigid (5/7) rmu g is 0.06 % lower.
    """
    steps, frames = epsd3_run("belt_shear_x_rolling")
    dt = VARIANTS["belt_shear_x_rolling"]["dt"]
    window = slice(2000, 4001)
    slope = np.polyfit(steps[window] * dt, frames[window, 0, 3], 1)[0]
    c = contact_radius(frames)
    a = RMU * G * R * c / (c * c + 0.4 * R * R)
    assert abs(slope / a - 1.0) <= 2e-3
    assert abs(slope / (5.0 / 7.0 * RMU * G) - 1.0) <= 3e-3
    assert frames[window, 0, 3].max() < V  # still below the belt speed


if __name__ == "__main__":
    if sys.argv[1:] != ["--regenerate"]:
        raise SystemExit("usage: python tests/test_shear_wall.py --regenerate  (needs liggghts)")
    sv.regenerate(VARIANTS, every=EVERY, tolerance=TOLERANCE)
