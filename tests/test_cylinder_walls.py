"""Primitive cylinder walls, walls on a group and ``fix check/timestep/gran`` in ``epsd3 run``.

Three kinds of evidence:

* ``epsd3 run`` on the decks of ``tests/make_walls.py`` (spheres inside a zcylinder, at rest
  and spinning, on the outside of an xcylinder and of a spinning ycylinder, walls on a group,
  ``check/timestep/gran`` in the thermo output) against LIGGGHTS 3.8.0's dumps and screen
  output stored by that script, and live when ``liggghts`` is on PATH;
* the geometry of :class:`~epsd3.dem.walls.CylinderWall` drawn by hypothesis: the sign of the
  gap inside and outside, the contact normal's length, the symmetry about the axis, the three
  axes as one formula with the coordinates permuted;
* the stepper against closed forms: the rest position of a sphere at the bottom of a
  horizontal tube, and the period of a sphere rolling to and fro inside it.
"""

from __future__ import annotations

import io
import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from epsd3.dem.fixes import Gravity
from epsd3.dem.model import ContactModel
from epsd3.dem.particles import Particles
from epsd3.dem.simulation import Simulation
from epsd3.dem.stability import advise
from epsd3.dem.walls import CylinderWall, PlaneWall
from epsd3.errors import InputError, ParseError, UnsupportedError
from epsd3.liggghts.script import run_script
from epsd3.material.properties import PropertyRegistry
from make_rolling_models import parse_dump
from make_walls import DECKS, SCREEN, deck, stored, thermo_section
from test_rolling_models import DIFF_TOL, column_deviation

LIGGGHTS = shutil.which("liggghts")
live = pytest.mark.skipif(LIGGGHTS is None, reason="the liggghts binary is not on PATH "
                          "(apt-get install liggghts)")
EPS = np.finfo(np.float64).eps


def _run(name: str, folder: Path) -> tuple[dict[int, np.ndarray], str]:
    """``epsd3 run`` of deck ``name`` in ``folder``: its dump and the thermo section."""
    (folder / "in.deck").write_text(deck(name))
    log = io.StringIO()
    run_script(folder / "in.deck", log=log)
    return parse_dump((folder / "dump.traj").read_text()), thermo_section(log.getvalue())


def _thermo_rows(section: str) -> tuple[list[str], np.ndarray]:
    """The lines that are not thermo rows (header, warnings) and the rows as numbers."""
    text, rows = [], []
    for line in section.splitlines():
        words = line.split()
        if words and words[0].isdigit():
            rows.append([float(w) for w in words])
        else:
            text.append(line)
    return text, np.array(rows)


def _assert_same_screen(ref: str, got: str) -> None:
    """The warnings and the header to the character; the thermo values to 1e-12 of each
    column's range (the kinetic energy sums nine terms, in LIGGGHTS' atom order there and in
    creation order here: one ulp apart at one row of 11; the fix's fractions are bits)."""
    ref_text, ref_rows = _thermo_rows(ref)
    got_text, got_rows = _thermo_rows(got)
    assert got_text == ref_text
    assert got_rows.shape == ref_rows.shape
    span = np.ptp(ref_rows, axis=0)
    span[span == 0] = 1.0
    assert (np.abs(got_rows - ref_rows) / span).max() <= DIFF_TOL
    assert np.array_equal(got_rows[:, 3:], ref_rows[:, 3:])  # f_ts[1..3]


@pytest.mark.parametrize("name", DECKS)
def test_epsd3_run_reproduces_the_stored_liggghts_runs(name: str, tmp_path: Path) -> None:
    """At most two pair contacts per particle at a time in these scenes, so the force sums
    are LIGGGHTS' order too: the dumps are identical bits (the contract is 1e-12 of each
    column's range)."""
    dump, screen = _run(name, tmp_path)
    err = column_deviation(parse_dump(stored(name, "dump.traj")), dump)
    print(f"{name}: {err:.1e} of each column's range")
    assert err <= DIFF_TOL
    assert err == 0.0
    if name in SCREEN:
        _assert_same_screen(stored(name, "screen"), screen)


@pytest.mark.liggghts
@live
@pytest.mark.parametrize("name", DECKS)
@pytest.mark.slow  # a live rerun of what a stored twin checks in the default suite
def test_epsd3_run_reproduces_liggghts_live(name: str, tmp_path: Path) -> None:
    ours, theirs = tmp_path / "epsd3", tmp_path / "liggghts"
    ours.mkdir()
    theirs.mkdir()
    dump, screen = _run(name, ours)
    (theirs / "in.deck").write_text(deck(name))
    done = subprocess.run([LIGGGHTS, "-in", "in.deck", "-log", "none"], cwd=theirs,
                          capture_output=True, text=True, timeout=300, check=True)
    assert column_deviation(parse_dump((theirs / "dump.traj").read_text()), dump) == 0.0
    if name in SCREEN:
        _assert_same_screen(thermo_section(done.stdout), screen)


def _frames(name: str) -> np.ndarray:
    """The stored LIGGGHTS dump of ``name`` as (frames, atoms, columns)."""
    dump = parse_dump(stored(name, "dump.traj"))
    return np.stack([dump[k] for k in sorted(dump)])


def test_the_stored_runs_exercise_the_walls() -> None:
    """What the decks are for happens in LIGGGHTS' runs: spheres press on the inside of the
    tubes and on the outside of the rods, and the group's walls hold only the group, also
    after an atom created before the group's atoms is lost."""
    f = _frames("zcylinder_inside")  # columns: id type x y z vx vy vz ...
    r = 0.0025
    reach = np.hypot(f[:, :, 2] - 0.001, f[:, :, 3] + 0.002) + r - 0.02
    assert reach.max() > 0  # an overlap with the inside of the tube
    f = _frames("cylinders_outside")
    rod = np.hypot(f[:, :, 3] + 0.012, f[:, :, 4] - 0.01) - 0.004 - 0.002
    roller = np.hypot(f[:, :, 4] - 0.012, f[:, :, 2] - 0.015) - 0.005 - 0.002  # z is c1
    assert (rod <= 0).any() and (roller <= 0).any()
    for name, n in (("group_walls", 9), ("group_walls_lost", 8)):
        dump = parse_dump(stored(name, "dump.traj"))
        last = dump[max(dump)]
        heavy = last[:, 1] == 2
        assert last.shape[0] == n and heavy.sum() == 3
        assert np.all(last[heavy, 4] > 0.01)  # on the shelf
        assert np.all(last[~heavy, 4] < 0.01)  # fell through it to the floor
    assert 1 not in last[:, 0]  # atom 1 left the box, before the group's atoms 2, 7, 9


def test_wiggle_is_refused_as_liggghts_3_8_0_refuses_it(tmp_path: Path) -> None:
    """LIGGGHTS 3.8.0 has no ``wiggle`` for primitive walls (its doc names it; the code reads
    only ``shear``): the keyword reaches the contact model's settings, which refuse it."""
    text = deck("zcylinder_inside").replace("zcylinder 0.02 0.001 -0.002",
                                            "zcylinder 0.02 0.001 -0.002 wiggle x 0.01 0.1")
    (tmp_path / "in.deck").write_text(text)
    with pytest.raises(ParseError, match="Unknown argument or wrong keyword order: 'wiggle'"):
        run_script(tmp_path / "in.deck", log=io.StringIO())


@pytest.mark.parametrize(("words", "error", "match"), [
    ("0 0.2 0.2", UnsupportedError, "crashes"),
    ("10 0.2 0.2 often yes", UnsupportedError, "loops forever"),
    ("10 0.2 0.2 warn maybe", ParseError, "expecting 'yes' or 'no' after 'warn'"),
    ("10 0.2", ParseError, "not enough arguments"),
])
def test_check_timestep_refusals(words: str, error: type, match: str, tmp_path: Path) -> None:
    text = deck("check_timestep").replace("check/timestep/gran 250 0.2 0.02",
                                          f"check/timestep/gran {words}")
    (tmp_path / "in.deck").write_text(text)
    with pytest.raises(error, match=match):
        run_script(tmp_path / "in.deck", log=io.StringIO())


def test_check_timestep_error_yes_stops_with_liggghts_message(tmp_path: Path) -> None:
    text = deck("check_timestep").replace("check/timestep/gran 250 0.2 0.02",
                                          "check/timestep/gran 250 0.2 0.02 error yes")
    (tmp_path / "in.deck").write_text(text)
    with pytest.raises(ParseError, match=r"Fix check/timestep/gran \(id ts\): time-step is "
                       r"2\.828587 % of hertz time \(\./src/fix_check_timestep_gran.cpp:206\)"):
        run_script(tmp_path / "in.deck", log=io.StringIO())


# ------------------------------------------------------------------------------- geometry
AXES = ("xcylinder", "ycylinder", "zcylinder")
coord = st.floats(-0.1, 0.1, allow_nan=False)
radius = st.floats(0.005, 0.05)


def _point(wall: CylinderWall, rho: float, phi: float, along: float) -> np.ndarray:
    """A centre at distance ``rho`` from the axis of ``wall``, at angle ``phi``."""
    a = wall.axis
    x = np.empty((3, 1))
    x[a] = along
    x[(a + 1) % 3] = wall.c1 + rho * math.cos(phi)
    x[(a + 2) % 3] = wall.c2 + rho * math.sin(phi)
    return x


@settings(max_examples=200, deadline=None)
@given(st.sampled_from(AXES), radius, coord, coord, st.floats(0.0, 2.0),
       st.floats(0.0, 2 * math.pi), coord, st.floats(0.0005, 0.004))
def test_gap_and_normal_inside_and_outside(kind: str, big: float, c1: float, c2: float,
                                           frac: float, phi: float, along: float,
                                           r: float) -> None:
    """The gap is the distance to the surface minus r from both sides (so a centre inside
    touches when ``R - dist <= r``), and the contact point to centre vector has that length,
    points away from the surface towards the centre, and has no axial component."""
    wall = CylinderWall(kind, big, c1, c2)
    rho = frac * big
    if rho < 1e-9 * big:
        return  # the on-axis case is its own test
    x = _point(wall, rho, phi, along)
    gap = wall.gap(x, np.array([r]))[0]
    dist = float(np.hypot(*(x[k, 0] - c for k, c in ((((wall.axis + 1) % 3), c1),
                                                     (((wall.axis + 2) % 3), c2)))))
    assert gap == pytest.approx(abs(big - dist) - r, abs=8 * EPS * big)
    off = wall.centre_offset(x, np.array([0]))[:, 0]
    assert off[wall.axis] == 0.0 and math.copysign(1.0, off[wall.axis]) < 0  # -0.0
    assert math.sqrt(off @ off) == pytest.approx(abs(big - dist), abs=8 * EPS * big)
    foot = x[:, 0] - off  # the contact point lies on the surface
    axis_foot = np.array([foot[k] for k in range(3) if k != wall.axis])
    centre = np.array([c1, c2]) if wall.axis != 1 else np.array([c2, c1])
    assert np.hypot(*(axis_foot - centre)) == pytest.approx(big, abs=16 * EPS * big)
    if gap <= 0:  # the contact normal en = offset / (r + gap) is a unit vector
        en = off / (r + gap)
        assert np.sqrt(en @ en) == pytest.approx(1.0, abs=1e-9)


@settings(max_examples=100, deadline=None)
@given(st.sampled_from(AXES), radius, coord, coord, st.floats(0.05, 1.9),
       st.floats(0.0, 2 * math.pi), st.floats(0.0, 2 * math.pi), coord)
def test_gap_is_symmetric_about_the_axis(kind: str, big: float, c1: float, c2: float,
                                         frac: float, phi: float, turn: float,
                                         along: float) -> None:
    """Turning a centre about the axis, or moving it along the axis, keeps its gap (to the
    round-off of placing the point)."""
    wall = CylinderWall(kind, big, c1, c2)
    r = np.array([0.001])
    a = wall.gap(_point(wall, frac * big, phi, along), r)[0]
    b = wall.gap(_point(wall, frac * big, phi + turn, -along), r)[0]
    assert a == pytest.approx(b, abs=16 * EPS * (big + abs(c1) + abs(c2)))


@given(st.lists(st.tuples(coord, coord, coord), min_size=1, max_size=8), radius, coord, coord)
def test_the_three_axes_are_one_formula(points: list, big: float, c1: float, c2: float) -> None:
    """``Cylinder<dim>`` reads the coordinates (dim+1)%3 and (dim+2)%3: permuting the
    coordinates cyclically turns one cylinder into the next, bit for bit."""
    x = np.array(points, float).T
    r = np.full(x.shape[1], 0.002)
    idx = np.arange(x.shape[1])
    z = CylinderWall("zcylinder", big, c1, c2)
    for kind, shift in (("xcylinder", 1), ("ycylinder", 2)):
        other = CylinderWall(kind, big, c1, c2)
        xp = np.roll(x, shift, axis=0)  # coordinate k of x is coordinate k + shift of xp
        assert np.array_equal(other.gap(xp, r), z.gap(x, r))
        assert np.array_equal(other.centre_offset(xp, idx), np.roll(z.centre_offset(x, idx),
                                                                    shift, axis=0))


def test_a_centre_on_the_axis_is_liggghts_zero_contact() -> None:
    """``compDouble(dist, 0)``: within 1e-13 m of the axis LIGGGHTS returns the gap 0 and
    a zero vector (a contact whatever the radius), to avoid its division by zero."""
    wall = CylinderWall("zcylinder", 0.02, 0.001, 0.002)
    x = np.array([[0.001, 0.001 + 5e-14], [0.002, 0.002], [0.3, -1.0]])
    assert np.array_equal(wall.gap(x, np.array([0.001, 0.001])), [0.0, 0.0])
    off = wall.centre_offset(x, np.array([0, 1]))
    assert np.all(off == 0.0) and np.all(np.signbit(off))


def test_surface_velocity_of_a_spinning_and_a_sliding_cylinder() -> None:
    """``shear`` along the axis slides the surface; any other dim spins it with V in rad/s
    about the axis, at the particle centre's radial vector (LIGGGHTS' ``shearAxisVec_ x
    rdist``), with the ycylinder's x and z swapped as ``chooseCalcRadialDistance`` has it."""
    x = np.array([[0.01], [0.02], [0.03]])
    idx = np.array([0])
    slide = CylinderWall("zcylinder", 0.05, shear=(2, 0.3))
    assert np.array_equal(slide.surface_velocity(x, idx)[:, 0], [0.0, 0.0, 0.3])
    spin = CylinderWall("zcylinder", 0.05, 0.001, 0.002, shear=(0, 4.0))
    assert np.allclose(spin.surface_velocity(x, idx)[:, 0], [-4.0 * 0.018, 4.0 * 0.009, 0.0],
                       rtol=1e-15, atol=0)
    xcyl = CylinderWall("xcylinder", 0.05, 0.001, 0.002, shear=(2, 4.0))  # r = (0, y-c1, z-c2)
    assert np.allclose(xcyl.surface_velocity(x, idx)[:, 0], [0.0, -4.0 * 0.028, 4.0 * 0.019],
                       rtol=1e-15, atol=0)
    ycyl = CylinderWall("ycylinder", 0.05, 0.001, 0.002, shear=(0, 4.0))  # r = (z-c1, 0, x-c2)
    assert np.allclose(ycyl.surface_velocity(x, idx)[:, 0], [4.0 * 0.008, 0.0, -4.0 * 0.029],
                       rtol=1e-15, atol=0)
    assert CylinderWall("zcylinder", 0.05).surface_velocity(x, idx).tolist() == [[0.0]] * 3


def test_invalid_cylinders_are_refused() -> None:
    with pytest.raises(InputError, match="`cylinder` must be one of"):
        CylinderWall("wcylinder", 0.01)
    with pytest.raises(InputError, match="finite"):
        CylinderWall("zcylinder", math.nan)
    with pytest.raises(InputError, match="`group`"):
        CylinderWall("zcylinder", 0.01, group=(-1,))


# ------------------------------------------------------------------------------- analytic
def _registry() -> PropertyRegistry:
    reg = PropertyRegistry(1)
    reg.set("youngsModulus", "peratomtype", [1e7])
    reg.set("poissonsRatio", "peratomtype", [0.3])
    reg.set("coefficientRestitution", "peratomtypepair", [[0.3]])
    reg.set("coefficientFriction", "peratomtypepair", [[0.8]])
    return reg


TUBE, R, RHO, G = 0.05, 0.01, 2500.0, 9.81


def _in_tube(y0: float, z0: float, model: ContactModel, dt: float) -> Simulation:
    """A sphere in a horizontal xcylinder (axis at y = 0, z = 0.1) under gravity."""
    p = Particles.spheres([[0.0], [y0], [z0]], R, density=RHO)
    return Simulation(p, _registry(), model, dt=dt,
                      fixes=[Gravity((0.0, 0.0, -G)), CylinderWall("xcylinder", TUBE, 0.0, 0.1)])


def test_rest_position_at_the_bottom_of_a_tube() -> None:
    """At rest at the bottom, Hertz's force on the wall (R* = R for a wall) carries the
    weight: ``m g = 4/3 Y* sqrt(R d) d``, ``Y* = Y / (2 (1 - nu^2))``. The damped bounce has
    died out after 0.06 s (e = 0.3: each period of about 1.5 ms at the rest overlap keeps
    e^2 of the energy); the assertion allows 1e-6 of the overlap."""
    mass = 4.0 / 3.0 * math.pi * R**3 * RHO
    y_eff = 1e7 / (2.0 * (1.0 - 0.3**2))
    d = (mass * G / (4.0 / 3.0 * y_eff * math.sqrt(R))) ** (2.0 / 3.0)
    sim = _in_tube(0.0, 0.1 - TUBE + R, ContactModel("hertz", None, None), dt=2e-5)
    sim.run(3000)
    overlap = sim.particles.x[2, 0] - (0.1 - TUBE + R)
    assert -overlap == pytest.approx(d, rel=1e-6)
    assert abs(sim.particles.x[1, 0]) < 1e-12


def test_a_sphere_rolls_to_and_fro_inside_a_tube_with_the_pendulum_period() -> None:
    """Released off the bottom, a sphere rolling without slipping inside a tube is a
    pendulum of length L = R_tube - r with the rolling inertia factor 7/5: ``T = 2 pi
    sqrt(7 L / (5 g))`` for small swings (0.4748 s here). At 0.05 rad the amplitude correction
    is 1.6e-4 and the lever arm (R - d/2)/(R - d) and the overlap shift it by 1e-4; the
    period, twice the time between crossings of the bottom, is asserted to 2e-3 (the step
    of 0.1 ms is 1/15 of the contact's period at rest, 1/4700 of the swing's)."""
    length = TUBE - R
    angle = 0.05
    y0, z0 = length * math.sin(angle), 0.1 - length * math.cos(angle) + 2e-6
    sim = _in_tube(y0, z0, ContactModel("hertz", "history", None), dt=1e-4)
    traj = sim.run(4000, record_every=5)
    y = traj.x[:, 1, 0]
    cross = np.flatnonzero(np.signbit(y[:-1]) != np.signbit(y[1:]))  # through the bottom
    t = traj.t[cross] + (traj.t[cross + 1] - traj.t[cross]) * y[cross] / (y[cross]
                                                                       - y[cross + 1])
    period = 2.0 * float(np.diff(t).mean())
    assert len(t) >= 2
    assert period == pytest.approx(2 * math.pi * math.sqrt(7 * length / (5 * G)), rel=2e-3)


def test_a_wall_acts_on_its_group_only_and_leaves_the_others_history() -> None:
    """``fix ID group wall/gran``: ``if(!(mask[iPart] & groupbit)) continue`` comes before
    the contact test, so a particle outside the group passes through the wall and its wall
    history (kept, e.g., from a run when it was in the group) is left as it is."""
    p = Particles.spheres([[0.0, 0.05], [0.0, 0.0], [0.0099, 0.0099]], R, density=RHO)
    tube = CylinderWall("zcylinder", 0.2, group=(0,))
    floor = PlaneWall("zplane", 0.0, group=(0,))
    sim = Simulation(p, _registry(), ContactModel("hertz", "history", None), dt=2e-5,
                     fixes=[Gravity((0.0, 0.0, -G)), floor, tube])
    kept = np.array([1e-7, -2e-7, 3e-7])
    sim.wall_history[id(floor)][:, 1] = kept
    sim.run(500)
    assert sim.particles.x[2, 0] == pytest.approx(R, abs=1e-4)  # on the floor (overlap 4e-5)
    t = 500 * 2e-5  # fell through it freely (velocity Verlet is exact under constant g)
    assert sim.particles.x[2, 1] == pytest.approx(0.0099 - 0.5 * G * t * t, rel=1e-12)
    assert np.array_equal(sim.wall_history[id(floor)][:, 1], kept)
    with pytest.raises(InputError, match="group"):
        Simulation(p, _registry(), ContactModel("hertz", "history", None), dt=2e-5,
                   fixes=[PlaneWall("zplane", 0.0, group=(5,))])


def test_the_cylinder_wall_deck_of_the_survey_gets_past_its_walls(tmp_path: Path) -> None:
    """``tests/data/decks/in.cylinder_wall`` (a zcylinder filled by ``insert/pack``): its
    walls are accepted; it runs, or stops at a later command (the insertion) with the reason."""
    source = Path(__file__).parent / "data" / "decks" / "in.cylinder_wall"
    text = source.read_text()
    (tmp_path / "in.cylinder_wall").write_text(text)
    walls = [k for k, line in enumerate(text.splitlines(), 1) if "wall/gran" in line]
    assert any("zcylinder" in text.splitlines()[k - 1] for k in walls)
    try:
        run_script(tmp_path / "in.cylinder_wall", log=io.StringIO())
    except (ParseError, UnsupportedError) as exc:
        assert exc.line is not None and exc.line > max(walls), str(exc)


def test_time_step_advice_counts_a_walls_contacts_in_its_group_only() -> None:
    """``advise`` reads the contacts of the current state: a sphere pressed 1 mm into a
    wall that does not act on it has no contact there, so the advice falls back to an
    assumed impact (and says so)."""
    def advice(group: tuple[int, ...] | None) -> tuple[str, ...]:
        p = Particles.spheres([[0.0], [0.0], [0.009]], R, density=RHO)
        sim = Simulation(p, _registry(), ContactModel("hertz", "history", None), dt=1e-5,
                         fixes=[PlaneWall("zplane", 0.0, group=group)])
        return advise(sim).assumptions

    assert advice(None) == () and advice((0,)) == ()
    assert "not in contact now" in advice(())[0]


def test_thermo_of_an_unfixed_check_stops_as_liggghts(tmp_path: Path) -> None:
    """``unfix`` of the fix a ``thermo_style`` reads: LIGGGHTS stops at the next run's init
    with "Could not find thermo fix ID"."""
    text = deck("check_timestep").replace("run 5000", "run 500\nunfix ts\nrun 500")
    (tmp_path / "in.deck").write_text(text)
    with pytest.raises(ParseError, match="Could not find thermo fix ID ts"):
        run_script(tmp_path / "in.deck", log=io.StringIO())
