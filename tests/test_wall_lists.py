"""The primitive walls' neighbor lists (LIGGGHTS' ``PrimitiveWall::buildNeighList``).

At each neighbor build a primitive wall lists the particles within ``R + skin`` of it (a
cylinder: LIGGGHTS' own test, every centre outside and those inside within ``R + skin``); until
the next build ``FixWallGran::post_force_primitive`` looks at those only: an unlisted particle
neither touches the wall nor has its wall history cleared, and a listed one further than the
neighbor cutoff keeps its history too. With ``check yes`` and no delay the lists are never
stale where it matters; with ``check no``, ``every`` or ``delay`` a particle can reach a wall
between two builds and sink into it until the next (``stale_wall_lists`` of
``tests/make_walls.py``, against LIGGGHTS in ``tests/test_cylinder_walls.py``). Here: the
lists' geometry, the stepper's rules, a checkpoint taken while a list is stale, and replicas of
an ensemble that rebuild at different steps, and the warning of ``epsd3 check`` where the
settings let particles travel more than the skin between two builds.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from epsd3.dem.checkpoint import load_checkpoint, save_checkpoint, state_arrays
from epsd3.dem.ensemble import Ensemble
from epsd3.dem.fixes import Gravity
from epsd3.dem.model import ContactModel
from epsd3.dem.neighbors import NeighborSettings
from epsd3.dem.particles import Particles
from epsd3.dem.simulation import Simulation
from epsd3.dem.walls import CylinderWall, PlaneWall
from epsd3.errors import TimestepWarning
from epsd3.material.properties import PropertyRegistry

R, RHO, DT, SKIN = 0.0025, 2500.0, 2e-5, 2e-4
coords = st.floats(-0.05, 0.05, allow_nan=False)


def _registry(rmu: float = 0.1) -> PropertyRegistry:
    return PropertyRegistry.from_liggghts(f"""create_box 1 box
fix m1 all property/global youngsModulus peratomtype 6.0e6
fix m2 all property/global poissonsRatio peratomtype 0.3
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.6
fix m4 all property/global coefficientFriction peratomtypepair 1 0.4
fix m5 all property/global coefficientRollingFriction peratomtypepair 1 {rmu}
fix m6 all property/global coefficientRollingViscousDamping peratomtypepair 1 0.2
fix m7 all property/global rollingStiffness scalar 2.25
""")


def _fall(z0: float = 0.0034, vz: float = -0.5, rmu: float = 0.1, *, every: int = 50,
          check: bool = False, delay: int = 0, g: float = 9.81, vx: float = 0.1
          ) -> Simulation:
    """A sphere thrown at a floor (spinning, sliding) under gravity ``g``, with the lists
    built every ``every`` steps (and the displacement test when ``check``)."""
    p = Particles.spheres([[0.0], [0.0], [z0]], R, density=RHO, v=[[vx], [0.0], [vz]],
                          omega=[[0.0], [20.0], [0.0]])
    return Simulation(p, _registry(rmu), ContactModel(), dt=DT,
                      fixes=[Gravity((0.0, 0.0, -g)), PlaneWall("zplane", 0.0)],
                      neighbor=NeighborSettings(skin=SKIN, every=every, check=check,
                                                delay=delay))


@given(coords, st.floats(0.0005, 0.005), st.sampled_from(["xplane", "yplane", "zplane"]),
       coords)
def test_a_plane_lists_the_centres_within_radius_plus_skin(c: float, r: float, plane: str,
                                                           offset: float) -> None:
    """``Plane<dim>::resolveNeighlist``: ``|x_axis - offset| <= r + skin``."""
    x = np.zeros((3, 1))
    wall = PlaneWall(plane, offset)
    x[wall.axis, 0] = c
    got = bool(wall.near(x, np.array([r]), SKIN)[0])
    assert got == (abs(c - offset) <= r + SKIN)


@given(coords, coords, st.floats(0.0005, 0.005), st.floats(0.001, 0.03))
def test_a_cylinder_lists_outside_and_near_inside(a: float, b: float, r: float,
                                                  big: float) -> None:
    """``Cylinder<dim>::resolveNeighlist`` returns ``dMax < dist || -dMax < dist``: every
    centre outside and the centres inside within ``r + skin`` of the surface."""
    wall = CylinderWall("zcylinder", big, 0.001, -0.002)
    x = np.array([[a], [b], [0.0]])
    dist = float(np.hypot(a - 0.001, b + 0.002)) - big
    got = bool(wall.near(x, np.array([r]), SKIN)[0])
    if abs(dist + r + SKIN) > 1e-12:  # away from the border, where rounding decides
        assert got == (dist > -(r + SKIN))


def test_an_unlisted_sphere_sinks_into_the_floor_until_the_next_build() -> None:
    """Listed every 50 steps: at the build of step 50 the sphere is 0.4 mm (twice the skin)
    above the floor, so it is not listed, reaches the floor at step 90 and feels nothing
    of it until the build of step 100 lists it."""
    sim = _fall()
    traj = sim.run(120)
    z, fz = traj.x[:, 2, 0], traj.force[:, 2, 0]
    weight = -sim.particles.mass[0] * 9.81
    touching = np.flatnonzero(z[:101] < R)
    assert touching.size and 85 <= touching[0] < 100  # overlapping, unlisted, before 100
    assert np.all(fz[:100] == weight)  # gravity alone
    assert fz[100] > 10 * abs(weight)  # listed: pushed out of the floor
    assert traj.n_contacts[100] == 1 and traj.n_contacts[99] == 0
    listed = _fall(every=1, check=True)  # a list that is never stale
    assert not np.array_equal(listed.run(120).x, traj.x)


def test_history_is_cleared_within_the_cutoff_and_kept_beyond_it() -> None:
    """``if(deltan > cutneighmax_) continue;``: a sphere that leaves the floor by more than
    the neighbor cutoff in one step keeps its wall history; one that leaves it by less
    has it zeroed, as every listed particle apart from the wall within the cutoff."""
    kept = []
    for lift in (0.5 * R, 3.0 * R):  # the cutoff is 2 R + skin
        sim = _fall(z0=R - 1e-5, vz=0.0)
        sim.particles.v[0, 0] = 0.3  # sliding: a tangential spring
        sim.run(20)
        hist = sim.wall_history[id(sim.walls[0])][:, 0].copy()
        assert np.any(hist != 0.0)
        sim.particles.x[2, 0] += lift
        sim.run(1, setup=False)  # the list (every 50) still holds it
        kept.append(np.array_equal(sim.wall_history[id(sim.walls[0])][:, 0], hist))
        assert sim.wall_contacts()[0]["i"].size == 0
    assert kept == [False, True]


def test_a_checkpoint_keeps_a_stale_list(tmp_path: Path) -> None:
    """Saved at step 70, between the builds of steps 50 and 100 and while the sphere is not
    listed: the resume reads the list and lets the sphere sink as the uninterrupted run does
    (a list rebuilt from the positions at step 70 would hold it)."""
    whole = _fall()
    traj = whole.run(200)
    first = _fall()
    first.run(70)
    assert not first.wall_near[id(first.walls[0])][0]
    assert first.walls[0].near(first.particles.x, first.particles.radius, SKIN)[0]
    save_checkpoint(first, tmp_path / "state.npz")
    resumed = _fall()
    load_checkpoint(resumed, tmp_path / "state.npz")
    rest = resumed.run(130, setup=False)
    for name in ("x", "v", "omega", "force", "torque", "n_contacts"):
        assert np.array_equal(getattr(rest, name), getattr(traj, name)[70:]), name
    end, expected = state_arrays(resumed), state_arrays(whole)
    for key, value in expected.items():
        assert np.array_equal(end[key], value), key


def test_replicas_that_rebuild_at_other_steps_list_as_alone() -> None:
    """``delay 10``: each replica's build waits ten steps after its last, so the faster
    spheres reach the floor unlisted. The thrown ones rebuild every ten steps from the
    setup, and the one sliding fast along the floor goes on rebuilding every ten steps; the
    one dropped at rest under a stronger gravity starts rebuilding later, at other steps, and
    reaches the floor unlisted: a build of its list at the others' steps would list it
    early. Each replica has the bits of its lone run, lists included."""
    params = [dict(vz=-0.5, rmu=0.1), dict(vz=-1.5, rmu=0.2), dict(z0=0.005, vz=-3.0, rmu=0.0),
              dict(z0=0.0082, vz=0.0, rmu=0.3, g=400.0), dict(z0=R, vz=0.0, vx=2.0)]

    def build(**kw: float) -> Simulation:
        return _fall(**kw, every=1, check=True, delay=10)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TimestepWarning)
        lone = [build(**k) for k in params]
        expected = [s.run(500) for s in lone]
        sims = [build(**k) for k in params]
        got = Ensemble(sims).run(500)
    builds = {s.pairs.builds for s in lone}
    assert len(builds) > 1  # the replicas rebuild at other steps
    dropped = build(**params[3])  # it touches the floor unlisted at steps 267-269
    dropped.run(1)
    unlisted = []
    for _ in range(300):
        dropped.run(1, setup=False)
        if dropped.particles.x[2, 0] < R and not dropped.wall_near[id(dropped.walls[0])][0]:
            unlisted.append(dropped.step_count)
    assert unlisted
    for e, g in zip(expected, got, strict=True):
        for name in ("x", "v", "omega", "force", "torque", "n_contacts"):
            assert np.array_equal(getattr(e, name), getattr(g, name)), name
    for a, b in zip(lone, sims, strict=True):
        wa, wb = a.walls[0], b.walls[0]
        assert np.array_equal(a.wall_near[id(wa)], b.wall_near[id(wb)])
        assert np.array_equal(a.wall_history[id(wa)], b.wall_history[id(wb)])


@pytest.mark.parametrize("wall", [PlaneWall("zplane", 0.0), CylinderWall("zcylinder", 0.02)])
def test_walls_list_only_what_is_near_on_a_bed(wall) -> None:
    """The lists are short where the walls are far from most particles (what they save)."""
    rng = np.random.default_rng(3)
    x = rng.uniform([-0.016, -0.016, 0.0], [0.016, 0.016, 0.03], (200, 3)).T
    near = wall.near(x, np.full(200, R), SKIN)
    assert 0 < np.count_nonzero(near) < 100


def test_a_replica_continues_alone_with_its_list_and_history() -> None:
    """Written back at step 70, while the sphere is unlisted and before it touches: its lone
    continuation (``setup=False``) keeps the list, so the sphere sinks into the floor, and
    clears the wall history when it leaves the floor, as the lone run of 200 steps does."""
    params = [dict(rmu=0.1), dict(rmu=0.3, vz=-0.6)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TimestepWarning)
        lone = [_fall(**k) for k in params]
        expected = [s.run(200) for s in lone]
        sims = [_fall(**k) for k in params]
        Ensemble(sims).run(70)
        rest = [s.run(130, setup=False) for s in sims]
    for e, g, a, b in zip(expected, rest, lone, sims, strict=True):
        for name in ("x", "v", "omega", "force", "torque", "n_contacts"):
            assert np.array_equal(getattr(e, name)[70:], getattr(g, name)), name
        wa, wb = a.walls[0], b.walls[0]
        assert np.array_equal(a.wall_history[id(wa)], b.wall_history[id(wb)])
    assert not np.any(lone[0].wall_history[id(lone[0].walls[0])])  # cleared after the bounce
    assert np.any(e.n_contacts)


@pytest.mark.parametrize("value", [1e-7, -0.0])
def test_a_given_history_of_a_listed_separated_sphere_is_cleared(value: float) -> None:
    """A history given to a sphere 0.1 mm above the floor (listed, within the cutoff) is
    zeroed by the setup's evaluation, as LIGGGHTS writes 0.0 over it; -0.0 becomes +0.0."""
    sim = _fall(z0=R + 1e-4, vz=0.0)
    hist = sim.wall_history[id(sim.walls[0])]
    hist[:, 0] = value
    sim.run(1)
    assert np.array_equal(hist[:, 0].view(np.int64), np.zeros(hist.shape[0], np.int64))


@pytest.mark.parametrize(("settings", "interval"), [
    (dict(), 1), (dict(every=50, check=False), 50), (dict(delay=10), 10),
    (dict(delay=10, every=4), 12), (dict(every=3, delay=2), 3)])
def test_the_build_interval_is_liggghts_decision(settings: dict, interval: int) -> None:
    """``ago >= delay`` and ``ago % every == 0``: the first such ``ago`` from 1 on."""
    s = NeighborSettings(**settings)
    assert s.build_interval == interval
    ago = next(k for k in range(1, 1000) if k >= s.delay and k % s.every == 0)
    assert ago == interval


def test_epsd3_check_warns_of_lists_that_let_contacts_be_missed() -> None:
    """The thrown sphere (v_rel 1 m/s) and lists built every 50 steps of 2e-5 s: 1 mm of
    travel between builds against a skin of 0.2 mm. Built every step, or every 20 steps with
    a slower sphere (0.09 mm), nothing is said."""
    from epsd3.dem.stability import advise

    def lists(**kw: object) -> str | None:
        sim = _fall(**kw)
        return advise(sim, registry=_registry()).lists

    text = lists()
    assert text is not None and "lets 50 steps pass" in text and "0.00102 m" in text
    assert "sink into them" in text and "neigh_modify delay 0 every 1 check yes" in text
    assert lists(every=1, check=True) is None
    assert lists(vz=-0.05, every=20) is None
    assert lists(every=20) is not None
    assert "WARNING: neighbor lists" in advise(_fall(), registry=_registry()).render()
