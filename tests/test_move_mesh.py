"""``fix move/mesh`` as LIGGGHTS 3.8.0 moves meshes (:mod:`epsd3.dem.mesh_motion`).

Three kinds of evidence:

* the eight decks of ``tests/data/move_mesh`` (a sphere rolling and a sphere held on a plane
  mesh that turns, slides, rises, shakes, tilts, follows variables, carries two stacked
  movers, or has one replaced between the runs; two runs of 2,500 steps each): ``epsd3 run``
  writes LIGGGHTS' dump byte for byte, positions, velocities, spins, forces and torques of
  both spheres every 10th step (the held sphere's force reads the mesh under it, so the
  mesh's nodes and velocities are LIGGGHTS' too), and three of them built through the
  Python API are the same bits; a ninth deck prints ``fix check/timestep/gran``'s fractions
  with the turning mesh, LIGGGHTS' digits; ``tests/make_move_mesh.py`` stored LIGGGHTS'
  output, and with ``liggghts`` on PATH the binary is run again and must write the same
  files;
* the arithmetic: the quaternion turn, the fix's time as a sum, the setup's zeroed
  velocities, the reference point carried by the movers before it, the rebuild that a
  moving mesh forces, a checkpoint that resumes the movers bit for bit;
* the cost: a scene without a moving mesh never calls the movers.
"""

from __future__ import annotations

import gzip
import io
import math
import re
import shutil
import subprocess
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from epsd3.cnumber import printf_g
from epsd3.dem.checkpoint import load_checkpoint, save_checkpoint
from epsd3.dem.fixes import Gravity
from epsd3.dem.mesh import TriangleMesh
from epsd3.dem.mesh_motion import (
    Linear,
    LinearVariable,
    MeshMotion,
    Mover,
    Riggle,
    Rotate,
    RotateVariable,
    Wiggle,
    mesh_speed,
    quat_rotate,
    rotation_quaternion,
)
from epsd3.dem.mesh_wall import MeshWall
from epsd3.dem.model import ContactModel
from epsd3.dem.neighbors import NeighborSettings
from epsd3.dem.particles import Particles
from epsd3.dem.simulation import Simulation
from epsd3.dem.timestep_gran import check_timestep_gran
from epsd3.errors import Epsd3Error, InputError
from epsd3.liggghts.script import run_script
from epsd3.material.properties import PropertyRegistry
from make_insertion import parse_dump
from make_move_mesh import CHECK, DECKS, MESH_DUMP, SKIN, deck_text, stored, write_inputs
from mesh_stl import plane

LIGGGHTS = shutil.which("liggghts")
DATA = Path(__file__).parent / "data" / "move_mesh"


class Clock:
    """LIGGGHTS' ``step`` for the variables of the ``variable`` deck: the step being made
    during a step (``ntimestep`` is incremented first), the current one at a setup."""

    def __init__(self) -> None:
        self.sim: Simulation | None = None
        self.setup = True

    def step(self) -> int:
        if self.sim is None:
            return 0
        return self.sim.step_count + (0 if self.setup else 1)


#: Deck -> its movers through the Python API (the same words as the deck's fix move/mesh).
MOVERS: dict[str, Callable[[Clock], list[Mover]]] = {
    "rotate": lambda c: [Rotate((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.5)],
    "linear": lambda c: [Linear((0.05, 0.02, 0.0))],
    "elevator": lambda c: [Linear((0.0, 0.0, 0.02))],
    "wiggle": lambda c: [Wiggle((0.0005, 0.001, 0.0002), 0.01)],
    "riggle": lambda c: [Riggle((0.0, 0.0, 0.0), (1.0, 0.5, 0.0), 0.02, 2.0)],
    "variable": lambda c: [
        LinearVariable(lambda: (0.02 * math.sin(c.step() * 0.003), 0.01, 0.0)),
        RotateVariable((0.01, 0.0, 0.0), (0.0, 0.0, 1.0),
                       lambda: 4.0 * math.cos(c.step() * 0.002))],
    "stack": lambda c: [Linear((0.02, 0.01, 0.0)), Rotate((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 1.0)],
}


def _scene(name: str, *, moving: bool = True) -> tuple[Simulation, Clock, TriangleMesh]:
    """The deck ``name`` through the Python API: the two spheres, gravity, the mesh wall and
    the deck's movers (none unless ``moving``; sphere 1 integrated, sphere 2 held)."""
    clock = Clock()
    registry = PropertyRegistry.from_liggghts(deck_text(name))
    mesh = TriangleMesh(np.array(plane(0.2)))
    motions = MeshMotion.on(mesh, *MOVERS[name](clock)) if moving else ()
    p = Particles.spheres(np.array([[0.05, 0.02, 0.00999], [-0.08, -0.06, 0.00998]]).T, 0.01,
                          density=2500, v=np.array([[0.05, 0.01, 0.0], [0.0, 0.0, 0.0]]).T,
                          omega=np.array([[1.0, 2.0, 3.0], [0.0, 0.0, 0.0]]).T)
    fixes = [Gravity.liggghts(9.81, (0.0, 0.0, -1.0)), MeshWall((mesh,)), *motions]
    sim = Simulation(p, registry, ContactModel("hertz", "history", "epsd3"), dt=1e-5,
                     fixes=fixes, integrate=[0],
                     neighbor=NeighborSettings(skin=SKIN.get(name, 0.002)))
    clock.sim = sim
    return sim, clock, mesh


def _rows(sim: Simulation) -> np.ndarray:
    """A dump's rows: id x v omega f tq per sphere."""
    p = sim.particles
    return np.column_stack([p.id, p.x.T, p.v.T, p.omega.T, p.force.T, p.torque.T])


def _api_dump(name: str) -> dict[int, np.ndarray]:
    """The deck's two runs of 2,500 steps through the Python API, every 10th step (a step
    dumped at the end of a run is not dumped again at the next setup, as LIGGGHTS' output)."""
    sim, clock, _ = _scene(name)
    rows: dict[int, np.ndarray] = {}
    for _ in range(2):
        clock.setup = True
        sim.setup()
        rows.setdefault(sim.step_count, _rows(sim))
        clock.setup = False
        for _ in range(2500):
            sim.step()
            if sim.step_count % 10 == 0:
                rows.setdefault(sim.step_count, _rows(sim))
    return rows


def _deck_run(name: str, folder: Path) -> str:
    """``epsd3 run`` of the stored deck ``name`` in ``folder``: its log."""
    for f in ("in.deck", "plane.stl"):
        shutil.copy(DATA / name / f, folder)
    log = io.StringIO()
    run_script(folder / "in.deck", log=log)
    return log.getvalue()


@pytest.mark.parametrize("name", [*DECKS, CHECK])
def test_epsd3_run_writes_liggghts_dump(name: str, tmp_path: Path) -> None:
    """``epsd3 run`` of each deck writes LIGGGHTS' dump, byte for byte (every column of
    both spheres to the last bit, every 10th step of 5,000), and ``fix check/timestep/gran``
    prints LIGGGHTS' digits with the turning mesh."""
    _deck_run(name, tmp_path)
    assert (tmp_path / "dump.traj").read_text() == stored(name)
    if name == CHECK:
        assert (tmp_path / "ts.txt").read_text() == (DATA / CHECK / "ts.txt").read_text()
    _same_mesh_dumps(DATA / name, tmp_path, name)


def _same_mesh_dumps(stored_in: Path, written_in: Path, name: str) -> None:
    """The ``dump mesh/vtk`` files of a deck of :data:`MESH_DUMP` (nodes and velocities of
    the moved mesh every 500 steps) are the stored ones, byte for byte."""
    ref = sorted(p.name for p in stored_in.glob("mesh*.vtk"))
    assert len(ref) == (11 if name in MESH_DUMP else 0)
    assert sorted(p.name for p in written_in.glob("mesh*.vtk")) == ref
    for f in ref:
        assert (written_in / f).read_bytes() == (stored_in / f).read_bytes(), f


@pytest.mark.slow  # the same decks' epsd3 run is LIGGGHTS' bytes in the default suite
@pytest.mark.parametrize("name", ["riggle", "variable", "stack"])
def test_python_api_is_liggghts_bits(name: str) -> None:
    """The same scenes built from the Python API (the movers' classes, callables for the
    variables): every dumped step of both spheres, every column, is LIGGGHTS' double."""
    ref = parse_dump(stored(name))
    got = _api_dump(name)
    assert sorted(got) == sorted(ref) and len(ref) == 501
    for step in sorted(ref):
        np.testing.assert_array_equal(got[step], ref[step], err_msg=f"{name}, step {step}")
    assert not np.array_equal(ref[5000][1, 10:13], ref[10][1, 10:13])  # the held sphere felt it


@pytest.mark.liggghts
@pytest.mark.skipif(LIGGGHTS is None, reason="the liggghts binary is not on PATH")
@pytest.mark.parametrize("name", [*DECKS, CHECK])
@pytest.mark.slow  # a live rerun of what a stored twin checks in the default suite
def test_liggghts_writes_the_stored_dumps(name: str, tmp_path: Path) -> None:
    """The binary today writes the dumps (and prints) the comparisons read, bit for bit."""
    write_inputs(tmp_path, name)
    assert (tmp_path / "in.deck").read_text() == (DATA / name / "in.deck").read_text()
    subprocess.run([str(LIGGGHTS), "-in", "in.deck"], cwd=tmp_path, check=True,
                   capture_output=True)
    here = DATA / name
    assert (tmp_path / "dump.traj").read_bytes() == gzip.decompress(
        (here / "dump.traj.gz").read_bytes())
    if name == CHECK:
        assert (tmp_path / "ts.txt").read_text() == (here / "ts.txt").read_text()
    _same_mesh_dumps(here, tmp_path, name)


# ----------------------------------------------------------------------------- arithmetic
def test_quaternion_turn_is_the_rotation() -> None:
    """``vec_quat_rotate`` turns by the angle about the unit axis (to float64 round-off of
    a few operations: 1e-15 of the length), and back."""
    rng = np.random.default_rng(5)
    v = rng.normal(size=(50, 3))
    axis = np.array([1.0, 2.0, -0.5])
    phi = 0.7
    q = rotation_quaternion(phi, axis)
    a = axis / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    r = np.eye(3) + math.sin(phi) * k + (1 - math.cos(phi)) * k @ k
    turned = quat_rotate(v, q)
    np.testing.assert_allclose(turned, v @ r.T, rtol=0, atol=1e-15 * np.abs(v).max() * 4)
    np.testing.assert_allclose(quat_rotate(turned, rotation_quaternion(-phi, axis)), v,
                               rtol=0, atol=1e-15 * np.abs(v).max() * 8)


def _fake_sim(dt: float = 1e-5) -> Simulation:
    """The one thing a mover reads of the simulation: its time step."""
    return type("S", (), {"dt": dt})()  # type: ignore[return-value]


def test_fix_time_is_a_sum_and_setup_zeroes_velocities() -> None:
    """``time_ += dt`` every step (not ``step * dt``), kept over setups; the first mover
    zeroes the node velocities at a setup and at each step before moving."""
    mesh = TriangleMesh(np.array(plane(0.2)))
    (motion,) = MeshMotion.on(mesh, Rotate((0.01, 0.0, 0.0), (0.0, 0.0, 2.0), 0.5))
    sim = _fake_sim(3e-5)
    motion.setup(sim)
    total = 0.0
    for _ in range(700):
        motion.initial_integrate(sim)
        total += 3e-5
    assert motion.time == total and motion.time_since_setup == total
    omega = 2.0 * math.pi / 0.5
    expected = np.cross(np.array([0.0, 0.0, omega]), mesh.nodes - np.array([0.01, 0.0, 0.0]))
    np.testing.assert_allclose(mesh.node_v, expected, rtol=0, atol=1e-15)  # one step's v
    motion.setup(sim)
    assert motion.time == total and motion.time_since_setup == 0.0
    assert not mesh.node_v.any()


def test_positions_after_many_steps_are_the_turned_mesh() -> None:
    """After 20,000 incremental turns the nodes are the mesh turned by the total angle, and
    the turned normals are the turned normal. Tolerance: the angle is 20,000 rounded
    increments (each within 1.1e-16 of the total 4.2 rad, 9e-12 in all), the positions
    below 1 m."""
    mesh = TriangleMesh(np.array(plane(0.2)))
    start = mesh.nodes.copy()
    (motion,) = MeshMotion.on(mesh, Rotate((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), 0.3))
    sim = _fake_sim()
    for _ in range(20_000):
        motion.initial_integrate(sim)
    phi = 2.0 * math.pi / 0.3 * motion.time
    r = np.array([[1, 0, 0], [0, math.cos(phi), -math.sin(phi)],
                  [0, math.sin(phi), math.cos(phi)]])
    np.testing.assert_allclose(mesh.nodes, start @ r.T, rtol=0, atol=1e-11)
    np.testing.assert_allclose(mesh.surface_normal, np.tile([0, -math.sin(phi), math.cos(phi)],
                                                            (2, 1)), rtol=0, atol=1e-11)


def test_stacked_movers_carry_the_reference_point() -> None:
    """A move carries the reference points of its own mover and of the ones defined after
    it (``FixMesh::move``), not of those before it; the velocities add up."""
    mesh = TriangleMesh(np.array(plane(0.2)))
    lin, rot = MeshMotion.on(mesh, Linear((0.1, 0.0, 0.0)), Rotate((0.0, 0.0, 0.0),
                                                                   (0.0, 0.0, 1.0), 1.0))
    sim = _fake_sim()
    ref = np.zeros(3)
    for _ in range(100):
        lin.initial_integrate(sim)
        rot.initial_integrate(sim)
        ref = ref + np.array([0.1, 0.0, 0.0]) * 1e-5
    np.testing.assert_array_equal(rot.mover.reference, ref)
    omega = np.array([0.0, 0.0, 2.0 * math.pi])
    expected = np.cross(omega, mesh.nodes - ref) + np.array([0.1, 0.0, 0.0])
    np.testing.assert_allclose(mesh.node_v, expected, rtol=0, atol=1e-15)
    mesh2 = TriangleMesh(np.array(plane(0.2)))
    rot2, lin2 = MeshMotion.on(mesh2, Rotate((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 1.0),
                               Linear((0.1, 0.0, 0.0)))
    rot2.initial_integrate(sim)
    lin2.initial_integrate(sim)
    assert not rot2.mover.reference.any()  # the later linear does not carry it


def test_unfix_order_and_velocities() -> None:
    """The first mover cannot go while another is stacked (LIGGGHTS' text); a removed mover
    zeroes the velocities; the mesh stops moving with its last mover."""
    mesh = TriangleMesh(np.array(plane(0.2)))
    first, second = MeshMotion.on(mesh, Linear((0.1, 0.0, 0.0)), Linear((0.0, 0.1, 0.0)))
    first.initial_integrate(_fake_sim())
    second.initial_integrate(_fake_sim())
    with pytest.raises(InputError, match="must be unfixed in reverse order of creation"):
        first.remove()
    second.remove()
    assert mesh.moving and not mesh.node_v.any()
    first.remove()
    assert not mesh.moving
    MeshMotion.on(mesh, Linear((0.0, 0.0, 0.1)))
    with pytest.raises(InputError, match="another MeshStack"):  # one stack per mesh
        MeshMotion.on(mesh, Linear((0.1, 0.0, 0.0)))


def test_moving_mesh_forces_the_neighbor_builds() -> None:
    """A rising mesh under a sphere at rest far away: the builds come at the steps after a
    node moved more than half the skin since the last build (``FixMesh::pre_force``), and
    a mesh at rest forces none."""
    skin, v, dt = 0.0005, 0.02, 1e-5

    def build_steps(moving: bool) -> list[int]:
        mesh = TriangleMesh(np.array(plane(0.2)))
        movers = MeshMotion.on(mesh, Linear((0.0, 0.0, v))) if moving else ()
        p = Particles.spheres(np.array([[0.0], [0.0], [0.3]]), 0.01, density=2500)
        sim = Simulation(p, PropertyRegistry.from_liggghts(deck_text("elevator")),
                         ContactModel("hertz", "history", "epsd3"), dt=dt,
                         fixes=[MeshWall((mesh,)), *movers], integrate=[],
                         neighbor=NeighborSettings(skin=skin))
        sim.setup()
        steps, builds = [], sim.pairs.builds
        for _ in range(4000):
            sim.step()
            if sim.pairs.builds != builds:
                steps.append(sim.step_count)
                builds = sim.pairs.builds
        return steps

    expected, z, z_build = [], 0.0, 0.0
    for step in range(1, 4001):
        z += v * dt  # the nodes' increments, summed as the mover adds them
        if expected and expected[-1] == step:
            z_build = z
        elif (z - z_build) ** 2 > 0.25 * skin * skin:
            expected.append(step + 1)
    assert build_steps(True) == [s for s in expected if s <= 4000] and len(expected) == 3
    assert build_steps(False) == []


def test_scene_without_moving_mesh_pays_nothing(monkeypatch: pytest.MonkeyPatch) -> None:
    """A scene without ``fix move/mesh`` never calls the movers' setup or steps."""
    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("called")

    monkeypatch.setattr(Simulation, "_setup_initial", refuse)
    monkeypatch.setattr(MeshMotion, "initial_integrate", refuse)
    sim, _, mesh = _scene("linear", moving=False)
    sim.run(20)
    assert not mesh.moving and sim.n_contacts == 2


def test_checkpoint_resumes_the_movers(tmp_path: Path) -> None:
    """A checkpoint keeps the movers' times, reference points and the moved mesh (nodes,
    velocities, turned normals): a split run is the uninterrupted one, bit for bit."""
    def scene() -> tuple[Simulation, TriangleMesh]:
        mesh = TriangleMesh(np.array(plane(0.2)))
        movers = MeshMotion.on(mesh, Wiggle((0.001, 0.0, 0.0005), 0.01),
                               Rotate((0.0, 0.0, 0.0), (0.0, 1.0, 1.0), 0.2))
        p = Particles.spheres(np.array([[0.0], [0.0], [0.3]]), 0.01, density=2500)
        sim = Simulation(p, PropertyRegistry.from_liggghts(deck_text("linear")),
                         ContactModel("hertz", "history", "epsd3"), dt=1e-5,
                         fixes=[Gravity.liggghts(9.81, (0.0, 0.0, -1.0)), *movers])
        return sim, mesh

    whole, mesh_whole = scene()
    whole.run(600)
    first, _ = scene()
    first.run(250)
    save_checkpoint(first, tmp_path / "state.npz")
    resumed, mesh_resumed = scene()
    load_checkpoint(resumed, tmp_path / "state.npz")
    resumed.run(350, setup=False)
    for name in ("nodes", "node_v", "center", "surface_normal", "edge_vec", "edge_norm"):
        np.testing.assert_array_equal(getattr(mesh_resumed, name), getattr(mesh_whole, name))
    np.testing.assert_array_equal(resumed.particles.x, whole.particles.x)
    assert [m.time for m in resumed.fixes[1:]] == [m.time for m in whole.fixes[1:]]


@pytest.mark.parametrize("name", ["stack", "variable"])
def test_checkpoint_resumes_a_moving_mesh_wall(name: str, tmp_path: Path) -> None:
    """With the mesh wall (its contacts, its rebuild trigger) and stacked movers: a split
    run is the uninterrupted one, bit for bit."""
    whole, _, mesh_whole = _scene(name)
    whole.run(1500)
    assert whole.pairs.builds > 5  # the moving mesh forced builds in between
    first, _, _ = _scene(name)
    first.run(700)
    save_checkpoint(first, tmp_path / "state.npz")
    resumed, _, mesh_resumed = _scene(name)
    load_checkpoint(resumed, tmp_path / "state.npz")
    resumed.run(800, setup=False)
    for a, b in ((resumed.particles.x, whole.particles.x),
                 (resumed.particles.omega, whole.particles.omega),
                 (resumed.particles.force, whole.particles.force),
                 (mesh_resumed.nodes, mesh_whole.nodes),
                 (mesh_resumed.node_v, mesh_whole.node_v)):
        np.testing.assert_array_equal(a, b)


def test_mesh_speed_is_the_fastest_node_of_the_last_mesh_wall() -> None:
    """``fix check/timestep/gran``'s mesh speed: the largest node speed of the moving meshes
    of the last mesh wall; a mesh at rest or another wall's mesh does not count."""
    moving, resting = TriangleMesh(np.array(plane(0.2))), TriangleMesh(np.array(plane(0.1)))
    (motion,) = MeshMotion.on(moving, Rotate((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.5))
    motion.initial_integrate(_fake_sim())
    fastest = float(np.sqrt((moving.node_v ** 2).sum(axis=2).max()))
    assert fastest == pytest.approx(2 * math.pi / 0.5 * 0.2 * math.sqrt(2), rel=1e-6)
    assert mesh_speed([MeshWall((resting, moving))]) == fastest
    assert mesh_speed([MeshWall((moving,)), MeshWall((resting,))]) == 0.0
    assert mesh_speed([]) == 0.0


def test_check_timestep_gran_reads_the_turning_mesh() -> None:
    """``fix check/timestep/gran`` with the turning plane: its three fractions are the 15
    digits LIGGGHTS printed (``fix print`` of ``f_ts[1..3]``, every 50 steps), the relative
    velocity being the mesh's node speed plus the sphere's."""
    sim, clock, _ = _scene("rotate")
    registry = PropertyRegistry.from_liggghts(deck_text(CHECK))
    lines = []
    clock.setup = True
    sim.setup()
    clock.setup = False
    for _ in range(4):
        for _ in range(50):
            sim.step()
        gran = check_timestep_gran(registry, sim.particles, dt=sim.dt, skin=sim.neighbor.skin,
                                   mesh_speed=mesh_speed(sim.fixes))
        assert gran.v_rel > 2 * float(np.abs(sim.particles.v).max()) * math.sqrt(3)
        lines.append(" ".join(printf_g(f, 15) for f in gran.vector))
    assert "\n".join(lines) + "\n" == (DATA / CHECK / "ts.txt").read_text()


@pytest.mark.parametrize(("line", "why"), [
    ("rotate origin 0 0 0 axis 0 0 0 period 1", "must not be zero"),
    ("wiggle amplitude 0 0 1 period 0", "finite, non-zero"),
    ("viblin axis 0 0 1 order 2 amplitude 1 1 phase 0 0 period 1", "reads past its arguments"),
    ("linear/variable v_a v_b x", "shorter than 'v_'"),
    ("linear a 0 0", "a"),
])
def test_deck_refusals_name_the_line(line: str, why: str, tmp_path: Path) -> None:
    """What LIGGGHTS would turn into NaN or read past its words is refused with the reason,
    never a traceback."""
    shutil.copy(DATA / "linear" / "plane.stl", tmp_path)
    deck = (DATA / "linear" / "in.deck").read_text().replace(
        "fix mv all move/mesh mesh cad linear 0.05 0.02 0.",
        "variable a equal 1\nvariable b equal 1\nfix mv all move/mesh mesh cad " + line)
    (tmp_path / "in.deck").write_text(deck)
    with pytest.raises(Epsd3Error, match=re.escape(why)) as info:
        run_script(tmp_path / "in.deck", log=io.StringIO())
    assert "move/mesh" in str(info.value) and ":" in str(info.value)
