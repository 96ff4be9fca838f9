"""Mesh walls against LIGGGHTS 3.8.0: whole runs of the scenes of ``tests/make_mesh_wall.py``.

Each scene runs through the Python API: the triangles read back from the scene's ASCII STL
with trimesh (``process=False``, doubles as written), a :class:`TriangleMesh` and a
:class:`MeshWall` (or the ``zplane`` primitive), the spheres of ``create_atoms``/``set``.
The trajectory is compared with LIGGGHTS' dump at every dumped step (every 50 of
6000-8000): the stored dump always, a fresh LIGGGHTS run when ``liggghts`` is on PATH.
"""

from __future__ import annotations

import io
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest
import trimesh

import make_mesh_wall as scenes
from epsd3.dem.checkpoint import load_checkpoint, restore_state, save_checkpoint
from epsd3.dem.domain import Domain
from epsd3.dem.fixes import Gravity
from epsd3.dem.mesh import TriangleMesh
from epsd3.dem.mesh_wall import MeshWall
from epsd3.dem.model import ContactModel
from epsd3.dem.neighbors import NeighborSettings
from epsd3.dem.particles import Particles
from epsd3.dem.simulation import Simulation
from epsd3.dem.walls import PlaneWall
from epsd3.errors import CheckpointError, InputError
from epsd3.material.properties import PropertyRegistry
from liggghts_scenes import parse_dump

NAMES = tuple(scenes.SCENES)


def stl_nodes(text: str) -> np.ndarray:
    """The triangles (k, 3, 3) of an ASCII STL, in file order, read with trimesh."""
    mesh = trimesh.load(io.BytesIO(text.encode()), file_type="stl", process=False)
    return np.asarray(mesh.vertices, dtype=np.float64)[np.asarray(mesh.faces)]


def twin(name: str, stl: str | None, stl2: str | None = None) -> Simulation:
    """The Python-API twin of scene ``name`` (``stl``, ``stl2``: the texts of its mesh
    files)."""
    s = scenes.SCENES[name]
    sp = s["spheres"]
    p = Particles.spheres(np.array([q["x"] for q in sp], float).T,
                          [0.5 * q["diameter"] for q in sp],
                          density=[q["density"] for q in sp],
                          v=np.array([q["v"] for q in sp], float).T,
                          omega=np.array([q["omega"] for q in sp], float).T)
    if stl is None:
        wall = PlaneWall("zplane", 0.0, material_type=2)
    else:
        mesh = TriangleMesh(stl_nodes(stl), material_type=2, name="cad")
        if "surface_vel" in s:
            mesh.node_v[...] = surface_velocity(mesh, s["surface_vel"])[:, None, :]
        meshes = [mesh]
        if stl2 is not None:
            meshes.append(TriangleMesh(stl_nodes(stl2), material_type=2, name="cad2"))
        wall = MeshWall(tuple(meshes))
    fixes = [Gravity.liggghts(9.81, (0.0, 0.0, -1.0)), wall]
    if "floor" in s:
        fixes.append(PlaneWall("zplane", s["floor"], material_type=2))
    reg = PropertyRegistry.from_liggghts(scenes.deck(name))
    return Simulation(p, reg, ContactModel("hertz", "history", s["rolling"]), dt=scenes.DT,
                      fixes=fixes, neighbor=NeighborSettings(
                          skin=0.001, contact_distance_factor=s.get("cdf", 1.0)))


def surface_velocity(mesh: TriangleMesh, vel: tuple[float, float, float]) -> np.ndarray:
    """``FixMeshSurface::setVel``: ``vel`` minus its normal part, scaled back to ``|vel|``,
    per element (ntri, 3), in LIGGGHTS' arithmetic (what the deck front end will set)."""
    v = np.asarray(vel, float)
    mag = np.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    n = mesh.surface_normal
    scp = v[0] * n[:, 0] + v[1] * n[:, 1] + v[2] * n[:, 2]
    out = v - n * scp[:, None]
    m = np.sqrt(out[:, 0] * out[:, 0] + out[:, 1] * out[:, 1] + out[:, 2] * out[:, 2])
    out = (1.0 / m)[:, None] * out
    return out * mag


def python_frames(name: str, stl: str | None, stl2: str | None = None
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Steps and (k, n, 15) rows of the twin, at the dumped steps."""
    traj = twin(name, stl, stl2).run(scenes.SCENES[name]["steps"],
                                     record_every=scenes.DUMP_EVERY)
    frames = np.concatenate([traj.x, traj.v, traj.omega, traj.force, traj.torque], axis=1)
    return traj.step, frames.transpose(0, 2, 1)


def compare(ref_steps: np.ndarray, ref: np.ndarray, steps: np.ndarray, got: np.ndarray
            ) -> float:
    """Largest deviation, in units of each column's range over the run (per sphere)."""
    assert np.array_equal(ref_steps, steps)
    ref = ref[:, :, 1:]  # the dump's type column
    span = ref.max(axis=0) - ref.min(axis=0)
    span[span == 0] = 1.0
    return float((np.abs(got - ref) / span).max())


@pytest.mark.parametrize("name", NAMES)
def test_stored_liggghts_run(name: str) -> None:
    """Every dumped number of the twin equals LIGGGHTS' (stored dump): identical bits.

    The tolerance is 0: the scenes have no pair contacts, so each sphere's forces are its
    wall contacts and gravity summed in LIGGGHTS' order."""
    files = [scenes.stored(name, f) for f in scenes.mesh_files(name)] + [None, None]
    ref_steps, ref = parse_dump(scenes.stored(name, "dump.traj"))
    steps, got = python_frames(name, files[0], files[1])
    assert compare(ref_steps, ref, steps, got) == 0.0


def test_flat_mesh_is_the_plane() -> None:
    """The flat square gives LIGGGHTS the bits of the zplane (stored dumps), and the twin
    too: LIGGGHTS' face contact of a horizontal triangle is the plane's arithmetic."""
    flat = parse_dump(scenes.stored("flat", "dump.traj"))[1]
    plane = parse_dump(scenes.stored("flat_plane", "dump.traj"))[1]
    assert np.array_equal(flat, plane)


#: The scene whose live run is in the default suite (faces, edges and a corner); the rest
#: run live with ``-m slow`` (their stored runs are in the default).
LIVE_DEFAULT = {"pyramid"}


@pytest.mark.liggghts
@pytest.mark.parametrize("name", [
    n if n in LIVE_DEFAULT else pytest.param(n, marks=pytest.mark.slow) for n in NAMES
])
def test_live_liggghts_run(name: str) -> None:
    """The same comparison against a fresh run of the ``liggghts`` on PATH."""
    liggghts = shutil.which("liggghts")
    if liggghts is None:
        pytest.skip("liggghts is not on PATH")
    with tempfile.TemporaryDirectory() as tmp:
        dump = scenes.run_liggghts(name, liggghts, Path(tmp))
        files = [(Path(tmp) / f).read_text() for f in scenes.mesh_files(name)] + [None, None]
    ref_steps, ref = parse_dump(dump)
    steps, got = python_frames(name, files[0], files[1])
    assert compare(ref_steps, ref, steps, got) == 0.0


def test_stored_files_are_the_generator_s() -> None:
    """The stored decks and meshes are what the generator writes now (no stale data)."""
    for name in NAMES:
        assert scenes.stored(name, "in.deck") == scenes.deck(name)
        for file, nodes in scenes.mesh_files(name).items():
            assert scenes.stored(name, file) == scenes.stl_text(nodes)


def test_checkpoint_resumes_bit_for_bit(tmp_path: Path) -> None:
    """A checkpoint of the patch scene at step 1500 (contacts handed over between coplanar
    triangles before and after it, the lists rebuilt on both sides) resumes to the bits of
    the uninterrupted run, and a damaged mesh state is refused."""
    stl = scenes.stored("patch", "mesh.stl")
    whole = twin("patch", stl)
    ref = whole.run(3000, record_every=100)
    first = twin("patch", stl)
    first.run(1500)
    save_checkpoint(first, tmp_path / "state.npz")
    resumed = twin("patch", stl)
    load_checkpoint(resumed, tmp_path / "state.npz")
    builds = resumed.pairs.builds
    rest = resumed.run(1500, setup=False, record_every=100)
    assert resumed.pairs.builds > builds
    for name in ("x", "v", "omega", "force", "torque"):
        assert np.array_equal(getattr(rest, name), getattr(ref, name)[15:]), name
    with np.load(tmp_path / "state.npz") as data:
        arrays = dict(data)
    arrays["mesh_wall.0.0.partner"][0, 0] = 99
    with pytest.raises(CheckpointError, match=r"mesh wall 0: `0\.partner` names a triangle"):
        restore_state(twin("patch", stl), arrays)


def test_wall_group_does_not_restrict_the_mesh() -> None:
    """``fix walls heavy wall/gran ... mesh`` with sphere 1 alone in ``heavy``: LIGGGHTS still
    holds sphere 2 on the mesh (its mesh neighbor list ORs the wall's group index into the
    mesh fix's group bitmask), so the twin lists every sphere (``MeshWall(group=None)``) and
    matches (``test_stored_liggghts_run[flat_group]``); sphere 2 never sinks below the mesh."""
    frames = parse_dump(scenes.stored("flat_group", "dump.traj"))[1]
    z2 = frames[:, 1, 3]  # sphere 2: columns type, x, y, z
    assert z2.min() > 0.0049 and np.array_equal(
        frames, parse_dump(scenes.stored("flat", "dump.traj"))[1][:frames.shape[0]])


def _flat_twin() -> tuple[Simulation, MeshWall]:
    """The flat scene's twin and its mesh wall."""
    sim = twin("flat", scenes.stored("flat", "mesh.stl"))
    return sim, sim.mesh_walls[0]


def test_moving_mesh_rebuilds_and_carries() -> None:
    """A mover's protocol (nodes changed in place, ``node_v`` set, ``moved()``) before each
    step: the mesh rising at 5 cm/s lifts the two spheres with it (resting on it again after
    the first bounce, moving at its speed), and a node motion of more than half the skin
    since the last build forces a build at the next step (``FixMesh::pre_force``)."""
    sim, wall = _flat_twin()
    mesh = wall.meshes[0]
    sim.setup()
    v = np.array([0.0, 0.0, 0.05])
    mesh.node_v[...] = v
    for _ in range(3000):  # the mover: nodes moved as LIGGGHTS' move() adds the increment
        mesh.nodes += v * sim.dt
        mesh.moved()
        sim.step()
    lifted = sim.particles.x[2] - mesh.nodes[0, 0, 2]
    assert np.all(np.abs(lifted - 0.005) < 2e-5)  # resting on it: overlap ~10 um
    assert np.allclose(sim.particles.v[2], 0.05, atol=2e-3)
    step = sim.step_count
    wall.decide(step, sim.neighbor.skin)
    assert wall.next_reneighbor == -1  # nodes within half the skin of the last build
    mesh.nodes[...] = wall.states[0].nodes_build + np.array([0.0, 0.0, 0.51 * sim.neighbor.skin])
    mesh.moved()
    wall.decide(step, sim.neighbor.skin)
    assert wall.next_reneighbor == step + 1
    builds = sim.pairs.builds
    sim.step()
    assert sim.pairs.builds == builds + 1 and wall.next_reneighbor == -1


def test_inserted_particle_meets_the_mesh() -> None:
    """A particle added during a run (``Simulation.add_particles``) gets contact slots and is
    listed at the build its insertion forces: it falls 2 mm, bounces off the mesh and never
    sinks into it by more than the overlap of its landing."""
    sim, wall = _flat_twin()
    sim.run(200)
    new = Particles.spheres([[0.0], [0.02], [0.006]], [0.004], density=2500.0, id=[3])
    sim.add_particles(new)
    traj = sim.run(2000, setup=False)
    assert wall.states[0].partner.shape[0] == 3
    z, vz = traj.x[:, 2, 2], traj.v[:, 2, 2]
    assert z.min() > 0.0039 and vz.max() > 0.05  # landed on the mesh and bounced up


def test_refused_set_ups() -> None:
    """The energy ledger and a periodic box are refused with mesh walls, naming why."""
    sim = twin("flat", scenes.stored("flat", "mesh.stl"))
    with pytest.raises(InputError, match="energy ledger does not follow mesh walls"):
        Simulation(sim.particles, PropertyRegistry.from_liggghts(scenes.deck("flat")),
                   sim.model, dt=scenes.DT, fixes=sim.fixes, energy=True)
    box = Domain.create(np.array([-0.05, -0.05, -0.02]), np.array([0.05, 0.05, 0.06]),
                        "ppppff")
    with pytest.raises(InputError, match="mesh walls in a periodic box are not supported"):
        Simulation(sim.particles, PropertyRegistry.from_liggghts(scenes.deck("flat")),
                   sim.model, dt=scenes.DT, fixes=sim.fixes, domain=box)
    with pytest.raises(InputError, match="meshes` must be a non-empty tuple"):
        MeshWall(())


def test_preselection_changes_nothing(monkeypatch: pytest.MonkeyPatch) -> None:
    """Resolving only the candidates that can have come near (``MeshWall._live``) gives the
    bits of resolving every candidate: the flat scene's mesh rising at 0.2 m/s under the
    spheres let go at rest (the mesh reaches them before they move: its node displacement
    since the build enters the bound) and the patch scene with its spheres rolling across
    coplanar triangles."""
    def run(name: str, v: np.ndarray, steps: int) -> np.ndarray:
        sim = twin(name, scenes.stored(name, "mesh.stl"))
        if name == "flat":
            sim.particles.v[...] = 0.0
        mesh = sim.mesh_walls[0].meshes[0]
        mesh.moving = True
        mesh.node_v[...] = v
        sim.setup()
        for _ in range(steps):
            mesh.nodes += v * sim.dt
            mesh.moved()
            sim.step()
        return np.concatenate([sim.particles.x, sim.particles.v, sim.particles.omega])

    cases = [("flat", np.array([0.0, 0.0, 0.2]), 600), ("patch", np.array([0.05, 0, 0]), 1500)]
    selected = [run(*case) for case in cases]
    monkeypatch.setattr(MeshWall, "_live", lambda self, mesh, st, x: np.arange(st.tri.size))
    for case, got in zip(cases, selected, strict=True):
        assert np.array_equal(run(*case), got), case[0]
