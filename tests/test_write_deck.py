"""A scene built in Python, written as a LIGGGHTS deck (:mod:`epsd3.liggghts.write_deck`).

For each scene of ``tests/make_write_deck.py`` (a rolling sphere, the same with a dump
schedule that ends off the interval, a kicked sphere at rest, a pair with torsion, two atom
types with limitForce and no tangential damping, Hooke with a characteristic velocity, an
incline, 2D discs, a spinning cylinder wall with an addforce on a group, a periodic small
pile with sorting, neighbor settings and a held sphere, a cluster in open space, masses
given instead of densities, a sphere on a mesh floor, the cluster on a mesh floor in a box;
in the slow suite the 50-sphere box_pile settling):

- ``epsd3 run`` of the deck dumps the Python run's trajectory to the bit;
- LIGGGHTS' dumps of the same deck (stored by the generator, rerun live when ``liggghts`` is
  on PATH) match the Python run to 1e-9 of each column's range (measured: identical bits);
- the data file reads back every bit of random scenes (hypothesis);
- what a deck cannot say is refused, naming the piece.
"""

from __future__ import annotations

import io
import shutil
from functools import cache
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import liggghts_scenes as ls
import make_write_deck as scenes
from epsd3.analysis.check import check_script
from epsd3.analysis.scenes import material, rolling_sphere
from epsd3.dem.domain import Domain
from epsd3.dem.fixes import AddForce, Gravity
from epsd3.dem.mesh import TriangleMesh
from epsd3.dem.mesh_wall import MeshWall
from epsd3.dem.model import ContactModel, MaterialTables
from epsd3.dem.neighbors import NeighborSettings
from epsd3.dem.particles import Particles
from epsd3.dem.simulation import Simulation, Trajectory
from epsd3.dem.walls import PlaneWall
from epsd3.errors import InputError, ParseError
from epsd3.liggghts.script import run_script
from epsd3.liggghts.write_deck import write_deck
from epsd3.material.properties import PropertyRegistry

LIGGGHTS = shutil.which("liggghts")
STORED = Path(__file__).parent / "data" / "write_deck"
#: LIGGGHTS vs the Python run, scaled by each column's range: issue 14's contract for the
#: deterministic scenes. Measured 0.0 (identical bits) for every stored scene; 1e-9 leaves
#: room only for a summation order that is not LIGGGHTS'.
TOLERANCE = 1e-9
FAST = [name for name in scenes.SCENES if name not in scenes.SLOW]
ALL = [pytest.param(name, marks=pytest.mark.slow) if name in scenes.SLOW else name
       for name in scenes.SCENES]


@cache
def python_run(name: str) -> Trajectory:
    return scenes.python_run(name)


def dumped(path: Path) -> tuple[np.ndarray, np.ndarray]:
    return ls.parse_dump(path.read_text())


def assert_same_bits(traj: Trajectory, steps: np.ndarray, frames: np.ndarray) -> None:
    assert np.array_equal(steps, traj.step)
    want = scenes.frames(traj)
    assert frames.shape == want.shape
    assert np.array_equal(frames.view(np.int64), want.view(np.int64)), (
        f"deviation {scenes.deviation(want, frames):.1e}")


@pytest.mark.parametrize("name", ALL)
def test_epsd3_run_of_the_deck_has_the_python_bits(name: str, tmp_path: Path) -> None:
    files = scenes.write(name, tmp_path)
    run_script(files.script, log=io.StringIO())
    assert_same_bits(python_run(name), *dumped(files.dumps["traj"]))


@pytest.mark.parametrize("name", ALL)
def test_stored_liggghts_run_of_the_deck_matches_python(name: str, tmp_path: Path) -> None:
    files = scenes.write(name, tmp_path)
    with np.load(STORED / f"{name}.npz", allow_pickle=False) as data:
        # the stored run is of the deck write_deck writes today (else: make_write_deck.py)
        assert str(data["script"]) == files.script.read_text()
        assert str(data["data"]) == files.data.read_text()
        assert data["meshes"].tolist() == [m.read_text() for m in files.meshes]
        steps, frames = data["steps"], data["frames"]
    traj = python_run(name)
    assert np.array_equal(steps, traj.step)
    assert scenes.deviation(scenes.frames(traj), frames) <= TOLERANCE


def test_every_scene_has_a_stored_liggghts_run() -> None:
    assert sorted(p.stem for p in STORED.glob("*.npz")) == sorted(scenes.SCENES)


@pytest.mark.parametrize("name", ["rolling_sphere_odd", "small_pile", "mesh_floor",
                                  "given_mass"])
def test_epsd3_check_accepts_the_deck(name: str, tmp_path: Path) -> None:
    # the non-live twin of LIGGGHTS accepting it: check never gives a false "accept"
    assert check_script(scenes.write(name, tmp_path).script).verdict == "accept"


LIVE = [pytest.param(name, marks=() if name == "rolling_sphere_odd" else pytest.mark.slow)
        for name in scenes.SCENES]


@pytest.mark.liggghts
@pytest.mark.skipif(LIGGGHTS is None, reason="the liggghts binary is not on PATH "
                    "(apt-get install liggghts); the stored runs are compared instead")
@pytest.mark.parametrize("name", LIVE)
def test_liggghts_runs_the_deck_unchanged(name: str, tmp_path: Path) -> None:
    assert LIGGGHTS is not None
    files = scenes.write(name, tmp_path)
    scenes.run_liggghts(files, LIGGGHTS)  # raises on ERROR or an unknown command
    steps, frames = dumped(files.dumps["traj"])
    traj = python_run(name)
    assert np.array_equal(steps, traj.step)
    assert scenes.deviation(scenes.frames(traj), frames) <= TOLERANCE


# ---------------------------------------------------------------------- the data file
def _registry(ntypes: int) -> PropertyRegistry:
    reg = PropertyRegistry(ntypes)
    pair = np.full((ntypes, ntypes), 0.5).tolist()
    reg.set("youngsModulus", "peratomtype", [5e6] * ntypes)
    reg.set("poissonsRatio", "peratomtype", [0.3] * ntypes)
    for name in ("coefficientRestitution", "coefficientFriction",
                 "coefficientRollingFriction", "coefficientRollingViscousDamping"):
        reg.set(name, "peratomtypepair", pair)
    reg.set("rollingStiffness", "scalar", 2.25)
    return reg


finite = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)


@st.composite
def random_scene(draw: st.DrawFn) -> Simulation:
    """1-6 spheres (or discs) at distinct places, with random radii, densities or masses,
    velocities, spins, types and ids."""
    n = draw(st.integers(1, 6))
    dim = draw(st.sampled_from([2, 3]))
    ntypes = draw(st.integers(1, 3))
    x = np.array(draw(st.lists(st.tuples(finite, finite, finite), min_size=n, max_size=n))).T
    if dim == 2:
        x[2] = 0.0
    assume(np.unique(x.T, axis=0).shape[0] == n)
    radius = draw(st.lists(st.floats(1e-4, 0.05), min_size=n, max_size=n))
    v = 10.0 * np.array(draw(st.lists(st.tuples(finite, finite, finite), min_size=n,
                                      max_size=n))).T
    omega = 100.0 * np.array(draw(st.lists(st.tuples(finite, finite, finite), min_size=n,
                                           max_size=n))).T
    types = [1, *draw(st.lists(st.integers(1, ntypes), min_size=n - 1, max_size=n - 1))]
    ids = draw(st.lists(st.integers(1, 10_000), min_size=n, max_size=n, unique=True))
    if draw(st.booleans()):
        mass = {"density": draw(st.lists(st.floats(100.0, 2e4), min_size=n, max_size=n))}
    else:  # masses given: most have no density that gives them (set atom ID mass)
        mass = {"mass": draw(st.lists(st.floats(1e-9, 1.0), min_size=n, max_size=n))}
    p = Particles.spheres(x, radius, v=v, omega=omega, type=types, id=ids, dimension=dim,
                          **mass)
    return Simulation(p, _registry(ntypes), ContactModel(), dt=1e-9, dimension=dim)


# The drawn masses (down to 1e-9 kg) make some scenes stiff past the stability limit at
# dt = 1e-9 s: `run 0` warns (TimestepWarning, an error under -W error), which is beside
# this test's point, the data file's bits. Which scenes are drawn depends on the modules
# loaded (hypothesis seeds its draws with constants found in them), so it must not matter.
@pytest.mark.filterwarnings("ignore::epsd3.errors.TimestepWarning")
@settings(max_examples=25)  # each example runs a deck (about 50 ms)
@given(sim=random_scene())
def test_the_data_file_reads_back_every_bit(sim: Simulation, tmp_path_factory) -> None:
    folder = tmp_path_factory.mktemp("deck")
    files = write_deck(sim, folder, steps=0)
    result = run_script(files.script, log=io.StringIO())
    assert result.simulation is not None
    got, want = result.simulation.particles, sim.particles
    for field in ("x", "v", "omega", "radius", "mass", "type", "id"):
        a, b = getattr(got, field), getattr(want, field)
        assert a.dtype == b.dtype and np.array_equal(a.view(np.int64), b.view(np.int64)), field


def test_density_is_written_when_it_gives_the_mass(tmp_path: Path) -> None:
    files = write_deck(rolling_sphere(), tmp_path, steps=10)
    atoms = files.data.read_text().split("Atoms")[1].split()
    assert float(atoms[3]) == 2500.0  # 4 pi/3 r^3 2500 is the scene's mass: no `set mass`
    assert "mass" not in files.script.read_text()


def test_a_mass_no_density_gives_is_set(tmp_path: Path) -> None:
    r, mass = 0.003566833595425813, 0.007242734567921409  # found by a search
    k = 4.0 * np.pi / 3.0 * r * r * r  # data_atom's product before the density
    assert all(k * d != mass for d in _near(mass / k))  # no density near m / K gives m
    p = Particles.spheres(np.zeros((3, 1)), r, mass=mass, id=7)
    sim = Simulation(p, material(), ContactModel(), dt=1e-5)
    files = write_deck(sim, tmp_path, steps=0)
    assert f"set atom 7 mass {mass!r}" in files.script.read_text()
    result = run_script(files.script, log=io.StringIO())
    assert result.simulation is not None
    assert result.simulation.particles.mass[0] == mass


def _near(d: float) -> list[float]:
    out, up, down = [d], d, d
    for _ in range(4):
        up, down = float(np.nextafter(up, np.inf)), float(np.nextafter(down, -np.inf))
        out += [up, down]
    return out


# ---------------------------------------------------------------------- refusals
def _sphere(**kw) -> Simulation:
    p = Particles.spheres(np.array([[0.0], [0.0], [0.01]]), 0.01, density=2500.0)
    kw.setdefault("fixes", [Gravity.liggghts(9.81, (0.0, 0.0, -1.0)), PlaneWall("zplane", 0.0)])
    registry = kw.pop("registry", material())
    return Simulation(p, registry, kw.pop("model", ContactModel()), dt=1e-5, **kw)


def _run_first() -> Simulation:
    sim = rolling_sphere()
    sim.run(2)
    return sim


def _changed_registry() -> Simulation:
    reg = material()
    sim = _sphere(registry=reg)
    reg.remove("coefficientRollingFriction")
    reg.set("coefficientRollingFriction", "peratomtypepair", [[0.2]])
    return sim


class _Spring:
    hook = "post_force"

    def post_force(self, sim: Simulation) -> None:
        sim.particles.force[2] -= 1.0


def _taken_fix_id() -> Simulation:
    reg = material()
    reg.remove("poissonsRatio")
    reg.set("poissonsRatio", "peratomtype", [0.3], fix_id="gravity1")
    return _sphere(registry=reg)


def _mesh_scene(*, velocity: bool = False, group: tuple[int, ...] | None = None,
                boundary: str | None = None, inside: bool = False, n: int = 1,
                nsq: bool = False) -> Simulation:
    """A sphere (or n) over one triangle; in a box (``boundary``) of +-5 cm that cuts the
    triangle unless ``inside``."""
    a = 0.04 if inside else 0.1
    mesh = TriangleMesh([[[-a, -a, 0.0], [a, -a, 0.0], [a, a, 0.0]]])
    if velocity:
        mesh.node_v[..., 0] = 0.1
    x = np.array([[0.02 * k, 0.0, 0.01] for k in range(n)]).T
    p = Particles.spheres(x, 0.01, density=2500.0)
    kw: dict = {"neighbor": NeighborSettings(style="nsq" if nsq else "bin")}
    if boundary is not None:
        kw["domain"] = Domain.create(np.full(3, -0.05), np.full(3, 0.05), boundary)
    return Simulation(p, material(), ContactModel(), dt=1e-5,
                      fixes=[MeshWall((mesh,), group=group)], **kw)


REFUSED = {
    "run": (_run_first, "already set up or run (step 2)"),
    "energy": (lambda: rolling_sphere(energy=True), "energy ledger"),
    "float32": (lambda: rolling_sphere(precision="float32"), "float32 contact laws"),
    "tables": (lambda: _sphere(registry=MaterialTables.from_registry(material(),
                                                                     ContactModel())),
               "built from MaterialTables"),
    "changed registry": (_changed_registry, "was changed after the simulation was built"),
    "reset on separation": (lambda: _sphere(neighbor=NeighborSettings(
        reset_on_separation=True)), "reset_on_separation=True"),
    "insert radius": (lambda: _sphere(neighbor=NeighborSettings(insert_radius=0.02)),
                      "insert_radius"),
    "epsd3 option": (lambda: _sphere(model=ContactModel(capped_rolling_damping=True)),
                     "`capped_rolling_damping` (cappedRollingDamping) is epsd3's own"),
    "callable force": (lambda: _sphere(fixes=[AddForce(lambda sim: sim.particles.force * 0)]),
                       "AddForce with a callable force"),
    "general plane": (lambda: _sphere(fixes=[PlaneWall.through((0, 0, 0), (0, 1, 1))]),
                      "general plane wall"),
    "gravity": (lambda: _sphere(fixes=[Gravity((0.3, 0.4, -9.81))]),
                "is not LIGGGHTS' `fix gravity MAG vector X Y Z`"),
    "other fix": (lambda: _sphere(fixes=[_Spring()]), "fix 1 (_Spring, hook 'post_force')"),
    "types from 2": (lambda: Simulation(Particles.spheres(np.zeros((3, 1)), 0.01, density=1.0,
                                                          type=2), _registry(2),
                                        ContactModel(), dt=1e-5),
                     "the scene's atom types start from 2"),
    "moving mesh": (lambda: _mesh_scene(velocity=True), "moves or has node velocities"),
    "mesh on a group": (lambda: _mesh_scene(group=(0,)), "acts on a group"),
    "mesh outside the box": (lambda: _mesh_scene(boundary="ffffff"),
                             "has nodes outside the box"),
    "mesh without a domain": (lambda: _mesh_scene(n=3), "give the Simulation a Domain"),
    "mesh with nsq": (lambda: _mesh_scene(boundary="ffffff", inside=True, nsq=True),
                      "Please use style 'bin'"),
    "outside the box": (lambda: _sphere(domain=Domain.create(np.full(3, -0.005),
                                                             np.full(3, 0.005))),
                        "lies outside the domain's box"),
    "shrink-wrapped mesh": (lambda: _mesh_scene(boundary="ssssss", inside=True),
                            "add the meshes' nodes to `domain.extents`"),
    "2D, z not periodic": (lambda: _sphere(domain=Domain.create(np.full(3, -0.05),
                                                                np.full(3, 0.05)),
                                           dimension=2),
                           "Cannot run 2d simulation with nonperiodic Z dimension"),
    "fix id taken": (_taken_fix_id, "fix property/global id 'gravity1' is also the id"),
    "too many groups": (lambda: _sphere(fixes=[AddForce((1.0, 0.0, 0.0), group=(0,) * k)
                                               for k in range(2, 34)]),
                        "LIGGGHTS has at most 32 groups"),
    "empty group": (lambda: _sphere(fixes=[AddForce((1.0, 0.0, 0.0), group=())]),
                    "empty group"),
}


@pytest.mark.parametrize("case", REFUSED)
def test_refused_with_the_reason(case: str, tmp_path: Path) -> None:
    make, message = REFUSED[case]
    sim = make()
    with pytest.raises(InputError, match=None) as info:
        write_deck(sim, tmp_path / "deck", steps=10)
    assert message in str(info.value)
    assert not (tmp_path / "deck").exists()  # nothing written


@pytest.mark.parametrize(("kw", "message"), [
    ({"steps": -1}, "`steps` must be an int >= 0"),
    ({"steps": 1.5}, "`steps` must be an int >= 0"),
    ({"steps": 10, "record_every": 0}, "`record_every` must be an int >= 1"),
    ({"steps": 10, "name": "a b"}, "`name` must be a file name"),
    ({"steps": 10, "name": "../x"}, "`name` must be a file name"),
])
def test_bad_arguments(kw: dict, message: str, tmp_path: Path) -> None:
    with pytest.raises(InputError) as info:
        write_deck(rolling_sphere(), tmp_path, **kw)
    assert message in str(info.value)


def test_the_deck_goes_to_the_folder_given(tmp_path: Path) -> None:
    files = write_deck(rolling_sphere(), tmp_path / "new" / "deck", steps=5, name="roll")
    assert files.script == tmp_path / "new" / "deck" / "in.roll"
    assert files.data == tmp_path / "new" / "deck" / "data.roll"
    assert files.dumps == {"traj": tmp_path / "new" / "deck" / "dump.roll"}
    assert sorted(p.name for p in files.script.parent.iterdir()) == ["data.roll", "in.roll"]


def test_a_mesh_is_written_next_to_the_deck(tmp_path: Path) -> None:
    files = scenes.write("mesh_floor", tmp_path)
    assert files.meshes == (tmp_path / "mesh_floor.mesh2_1.stl",)
    script = files.script.read_text()
    assert "fix mesh2_1 all mesh/surface file mesh_floor.mesh2_1.stl type 1" in script
    assert "mesh n_meshes 1 meshes mesh2_1" in script


def test_epsd3_run_refuses_nsq_with_a_mesh_wall_as_liggghts(tmp_path: Path) -> None:
    # LIGGGHTS 3.8.0 (src/fix_neighlist_mesh.cpp:247) stops there, at the run's setup
    files = scenes.write("mesh_floor", tmp_path)
    files.script.write_text(files.script.read_text().replace(" bin\n", " nsq\n"))
    with pytest.raises(ParseError) as info:
        run_script(files.script, log=io.StringIO())
    assert "Please use style 'bin' in the 'neighbor' command together with triangular " \
           "walls" in str(info.value)
