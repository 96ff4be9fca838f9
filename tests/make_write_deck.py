"""The scenes of ``tests/test_write_deck.py``, and the LIGGGHTS runs of their decks.

Run from the project root with ``liggghts`` (3.8.0) on PATH::

    python tests/make_write_deck.py [NAME ...]

(the scenes named, all by default).
Each scene of :data:`SCENES` is built in Python, written as a deck by
:func:`epsd3.liggghts.write_deck.write_deck` and run by LIGGGHTS, unchanged. Stored in
``tests/data/write_deck/<name>.npz``: the deck's script, data file and mesh files (the test
checks that write_deck still writes them), the dumped steps and frames (``id`` order; the
15 columns of :data:`~epsd3.liggghts.write_deck.DUMP_COLUMNS`), the LIGGGHTS version and the
deviation from the Python run measured here.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
import liggghts_scenes as ls
from epsd3.analysis.scenes import G, box_pile, incline, material, rolling_sphere
from epsd3.dem.domain import Domain
from epsd3.dem.fixes import AddForce, Gravity
from epsd3.dem.mesh import TriangleMesh
from epsd3.dem.mesh_wall import MeshWall
from epsd3.dem.model import ContactModel
from epsd3.dem.neighbors import NeighborSettings
from epsd3.dem.ordering import LocalOrder, SortSettings
from epsd3.dem.particles import Particles
from epsd3.dem.simulation import Simulation, Trajectory
from epsd3.dem.walls import CylinderWall, PlaneWall
from epsd3.liggghts.write_deck import DeckFiles, write_deck
from epsd3.material.properties import PropertyRegistry

OUT = Path(__file__).parent / "data" / "write_deck"


def two_type_registry() -> PropertyRegistry:
    """A two-type material (pairs of types differ in every table)."""
    reg = PropertyRegistry(2)
    reg.set("youngsModulus", "peratomtype", [5e6, 8e6])
    reg.set("poissonsRatio", "peratomtype", [0.3, 0.25])
    reg.set("coefficientRestitution", "peratomtypepair", [[0.5, 0.6], [0.6, 0.7]])
    reg.set("coefficientFriction", "peratomtypepair", [[0.5, 0.4], [0.4, 0.3]])
    reg.set("coefficientRollingFriction", "peratomtypepair", [[0.3, 0.2], [0.2, 0.1]])
    reg.set("coefficientRollingViscousDamping", "peratomtypepair", [[0.3, 0.4], [0.4, 0.2]])
    reg.set("rollingStiffness", "scalar", 2.25)
    return reg


def cylinder() -> Simulation:
    """Two spheres on a floor inside a spinning zcylinder (``shear x 3``: 3 rad/s), one
    pushed by a constant addforce on its own group, torsionTorque on."""
    x = np.array([[0.035, 0.0, 0.0101], [-0.02, 0.015, 0.012]]).T
    p = Particles.spheres(x, [0.01, 0.012], density=[2500.0, 2000.0],
                          v=np.array([[0.0, 0.2, 0.0], [0.1, 0.0, -0.1]]).T)
    return Simulation(p, material(youngs_modulus=2e7, rmu=0.2), ContactModel(torsion_torque=True),
                      dt=1e-5, fixes=[Gravity.liggghts(G, (0.0, 0.0, -1.0)),
                                      PlaneWall("zplane", 0.0),
                                      CylinderWall("zcylinder", 0.045, 0.0, 0.0, shear=(0, 3.0)),
                                      AddForce((0.001, 0.0, 0.0), group=(1,))])


def _cluster() -> tuple[Particles, PropertyRegistry]:
    """27 overlapping spheres of two types on a 3 x 3 x 3 lattice, moving at random."""
    rng = np.random.default_rng(5)
    k = np.arange(3)
    ix, iy, iz = np.meshgrid(k, k, k, indexing="ij")
    x = (np.stack([ix.ravel(), iy.ravel(), iz.ravel()]).astype(float) + 0.5) * 0.0045
    x[:2] += rng.uniform(-3e-4, 3e-4, size=(2, x.shape[1]))
    n = x.shape[1]
    p = Particles.spheres(x, rng.uniform(0.002, 0.0025, n), density=2500.0,
                          type=rng.integers(1, 3, n), v=rng.uniform(-0.05, 0.05, (3, n)))
    return p, two_type_registry()


def small_pile() -> Simulation:
    """The cluster in a box periodic in x and y, fixed at the bottom and shrink-wrapped
    with a minimum at the top (``boundary p p fm``), on a floor of type 2, sorted every 100
    steps, skin 0.5 mm rebuilt every 2 steps unchecked, one sphere held (not integrated)
    and two pushed down by an addforce: many contacts per sphere, so the force sums
    follow LIGGGHTS' bins, sort and neighbor order."""
    p, reg = _cluster()
    domain = Domain.create(np.array([0.0, 0.0, 0.0]), np.array([0.0135, 0.0135, 0.03]),
                           "ppppfm")
    return Simulation(p, reg, ContactModel(), dt=5e-6,
                      fixes=[Gravity.liggghts(G, (0.0, 0.0, -1.0)), PlaneWall("zplane", 0.0, 2),
                             AddForce((0.0, 0.0, -1e-4), group=(0, 4))],
                      neighbor=NeighborSettings(skin=0.0005, every=2, check=False),
                      domain=domain, order=LocalOrder(p.n, SortSettings(every=100)),
                      integrate=np.arange(1, p.n))


def open_cluster() -> Simulation:
    """The cluster in open space (no domain: one neighbor bin, never sorted), between a
    floor and two side walls: its deck is ``neighbor ... nsq`` in a shrink-wrapped box."""
    p, reg = _cluster()
    return Simulation(p, reg, ContactModel(), dt=5e-6,
                      fixes=[Gravity.liggghts(G, (0.0, 0.0, -1.0)), PlaneWall("zplane", 0.0, 2),
                             PlaneWall("xplane", 0.0), PlaneWall("xplane", 0.0135)],
                      neighbor=NeighborSettings(skin=0.0005))


def mesh_floor() -> Simulation:
    """A sphere rolling and spinning across a floor of two triangles (``fix mesh/surface``
    and ``wall/gran ... mesh``), no domain."""
    a = 0.1
    nodes = np.array([[[-a, -a, 0.0], [a, -a, 0.0], [a, a, 0.0]],
                      [[-a, -a, 0.0], [a, a, 0.0], [-a, a, 0.0]]])
    p = Particles.spheres(np.array([[-0.03], [0.01], [ls.REST_HEIGHT]]), 0.01, density=2500.0,
                          v=np.array([[0.3], [0.05], [0.0]]),
                          omega=np.array([[-5.0], [30.0], [1.0]]))
    return Simulation(p, material(), ContactModel(), dt=1e-5,
                      fixes=[Gravity.liggghts(G, (0.0, 0.0, -1.0)),
                             MeshWall((TriangleMesh(nodes, name="floor"),))])


def mesh_pile() -> Simulation:
    """The cluster on a mesh floor of type 2 in a fixed box, sorted every 100 steps."""
    p, reg = _cluster()
    lo, hi = np.array([-0.004, -0.004, -0.002]), np.array([0.0175, 0.0175, 0.03])
    nodes = np.array([[[-0.003, -0.003, 0.0], [0.017, -0.003, 0.0], [0.017, 0.017, 0.0]],
                      [[-0.003, -0.003, 0.0], [0.017, 0.017, 0.0], [-0.003, 0.017, 0.0]]])
    return Simulation(p, reg, ContactModel(), dt=5e-6,
                      fixes=[Gravity.liggghts(G, (0.0, 0.0, -1.0)),
                             MeshWall((TriangleMesh(nodes, material_type=2, name="floor"),))],
                      neighbor=NeighborSettings(skin=0.0005), domain=Domain.create(lo, hi),
                      order=LocalOrder(p.n, SortSettings(every=100)))


def given_mass() -> Simulation:
    """Two spheres on a plane built with masses, not densities: the first has a mass that
    no density gives through ``data_atom``'s product (``set atom 1 mass M`` in the deck),
    the second one that ``m / K`` gives."""
    r = np.array([0.003566833595425813, 0.004])
    x = np.array([[0.0, 0.0, 0.99 * r[0]], [0.0075, 0.0, 0.99 * r[1]]]).T
    p = Particles.spheres(x, r, mass=[0.007242734567921409, 6e-4],
                          v=np.array([[0.1, 0.0, 0.0], [-0.05, 0.02, 0.0]]).T,
                          omega=np.array([[0.0, 20.0, 0.0], [3.0, 0.0, 1.0]]).T)
    return Simulation(p, material(), ContactModel(), dt=2e-6,
                      fixes=[Gravity.liggghts(G, (0.0, 0.0, -1.0)), PlaneWall("zplane", 0.0)])


#: name -> (the scene, steps, record_every). Every one is deterministic (no chaos over its
#: steps): the Python run, epsd3 run of its deck and LIGGGHTS' run of it agree to the bit.
SCENES: dict[str, tuple[Callable[[], Simulation], int, int]] = {
    "rolling_sphere": (rolling_sphere, 600, 50),
    # steps not a multiple of record_every: the dump's v_name schedule adds the last step
    "rolling_sphere_odd": (rolling_sphere, 530, 50),
    "kicked_sphere": (lambda: ls.simulation(ls.kicked_sphere()), 600, 30),
    "pair_torsion": (lambda: ls.simulation(ls.pair_on_plane(torsion=True)), 400, 20),
    "pair_limitforce": (lambda: ls.simulation(ls.pair_on_plane(limit_force=True,
                                                               tangential_damping=False)),
                        400, 20),
    "hooke": (lambda: rolling_sphere(normal="hooke", characteristic_velocity=0.5), 500, 50),
    "incline": (lambda: incline(0.3), 500, 50),
    "disc_2d": (lambda: rolling_sphere(dimension=2), 500, 50),
    "pair_2d": (lambda: ls.simulation(ls.pair_on_plane(dimension=2)), 400, 20),
    "cylinder": (cylinder, 800, 50),
    "small_pile": (small_pile, 500, 50),
    "open_cluster": (open_cluster, 500, 50),
    "given_mass": (given_mass, 600, 30),
    "mesh_floor": (mesh_floor, 500, 50),
    "mesh_pile": (mesh_pile, 300, 30),
    # 50 spheres falling into the box of walls and settling (open space, nsq)
    "box_pile": (lambda: box_pile(layers=2), 20000, 1000),
}
#: The scenes of the slow suite (``-m slow``).
SLOW = frozenset({"box_pile"})


def frames(traj: Trajectory) -> np.ndarray:
    """The trajectory as dump frames (k, n, 15), columns of ``DUMP_COLUMNS``."""
    f = np.concatenate([traj.x, traj.v, traj.omega, traj.force, traj.torque], axis=1)
    return f.transpose(0, 2, 1)


def deviation(ref: np.ndarray, got: np.ndarray) -> float:
    """Max ``|got - ref|`` over steps and particles, scaled by each column's range in
    ``ref`` (max - min over all steps and particles; a zero range falls back to max |ref|,
    then to 1)."""
    scale = ref.max(axis=(0, 1)) - ref.min(axis=(0, 1))
    scale = np.where(scale > 0, scale, np.abs(ref).max(axis=(0, 1)))
    scale[scale == 0] = 1.0
    return float((np.abs(got - ref) / scale).max())


def write(name: str, folder: Path) -> DeckFiles:
    """The deck of scene ``name`` in ``folder``."""
    make, steps, every = SCENES[name]
    return write_deck(make(), folder, steps=steps, record_every=every, name=name)


def python_run(name: str) -> Trajectory:
    """The Python run of scene ``name``."""
    make, steps, every = SCENES[name]
    return make().run(steps, record_every=every)


def run_liggghts(files: DeckFiles, liggghts: str, *, timeout: float = 600) -> str:
    """Run the deck with LIGGGHTS in its folder; its screen output.

    Raises
    ------
    RuntimeError
        When LIGGGHTS fails, prints an ERROR or does not know a command.
    """
    done = subprocess.run([liggghts, "-in", files.script.name, "-log", "none"],
                          cwd=files.script.parent, capture_output=True, text=True, errors="replace",
                          timeout=timeout)
    text = done.stdout + done.stderr
    if done.returncode or "ERROR" in text or "Unknown command" in text:
        raise RuntimeError(f"liggghts failed on {files.script}:\n{text[-3000:]}")
    return text


def main(names: list[str]) -> int:
    liggghts = shutil.which("liggghts")
    if liggghts is None:
        print("liggghts is not on PATH (apt-get install liggghts)", file=sys.stderr)
        return 1
    version = ls.liggghts_version(liggghts)
    OUT.mkdir(parents=True, exist_ok=True)
    unknown = sorted(set(names) - set(SCENES))
    if unknown:
        print(f"unknown scenes {unknown}; the scenes are {list(SCENES)}", file=sys.stderr)
        return 2
    for name in names or SCENES:
        with tempfile.TemporaryDirectory() as tmp:
            files = write(name, Path(tmp))
            run_liggghts(files, liggghts)
            steps, got = ls.parse_dump(files.dumps["traj"].read_text())
            traj = python_run(name)
            dev = deviation(frames(traj), got)
            np.savez_compressed(OUT / f"{name}.npz", steps=steps, frames=got,
                                script=np.array(files.script.read_text()),
                                data=np.array(files.data.read_text()),
                                meshes=np.array([m.read_text() for m in files.meshes], str),
                                liggghts=np.array(version.strip()), deviation=dev)
            print(f"{name}: {steps.size} dumped steps, deviation from the Python run {dev:.1e}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
