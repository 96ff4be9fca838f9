"""Non-finite or physically invalid inputs are refused at the boundary, the argument named.

Issue 4, item 3 (``docs/stability.md``): particles (radius, mass, density, position,
velocity, angular velocity, type, id), the simulation (time step, dimension, precision,
run arguments), walls and neighbor settings. Each refusal is an
:class:`~epsd3.errors.InputError` (a ``ValueError``) whose message names the argument in
backticks and, for per-particle values, the first offending particles. The kernels'
own checks are tested beside them (``test_rolling_kernel.py``, ``test_tangential_kernel.py``,
``test_extremes_kernel.py``).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from epsd3.analysis.scenes import material, rolling_sphere
from epsd3.dem.fixes import AddForce, Gravity
from epsd3.dem.model import ContactModel
from epsd3.dem.neighbors import NeighborSettings
from epsd3.dem.particles import Particles, mass_from_density
from epsd3.dem.simulation import Simulation
from epsd3.dem.walls import PlaneWall
from epsd3.errors import InputError

X = np.array([[0.0, 0.03, 0.06], [0.0, 0.0, 0.0], [0.02, 0.02, 0.02]])
BASE = {"x": X, "radius": 0.01, "density": 2500.0}


def _with(row: int, col: int, value: float, shape: tuple[int, ...] = (3, 3)) -> np.ndarray:
    a = np.zeros(shape) if shape != X.shape else X.copy()
    a[row, col] = value
    return a


#: (case, arguments replacing BASE's, the argument the message names, where)
PARTICLE_CASES = [
    ("negative radius", {"radius": [0.01, -0.01, 0.01]}, "radius", "particle index 1"),
    ("zero radius", {"radius": 0.0}, "radius", "particle indices 0, 1, 2"),
    ("NaN radius", {"radius": [0.01, 0.01, np.nan]}, "radius", "particle index 2"),
    ("infinite radius", {"radius": [np.inf, 0.01, 0.01]}, "radius", "particle index 0"),
    ("zero mass", {"density": None, "mass": [1.0, 0.0, 1.0]}, "mass", "particle index 1"),
    ("negative mass", {"density": None, "mass": [-1.0, 1.0, 1.0]}, "mass", "particle index 0"),
    ("NaN mass", {"density": None, "mass": [1.0, 1.0, np.nan]}, "mass", "particle index 2"),
    ("zero density", {"density": 0.0}, "density", "particle indices 0, 1, 2"),
    ("negative density", {"density": [2500.0, -1.0, 2500.0]}, "density", "particle index 1"),
    ("infinite density", {"density": [2500.0, 2500.0, np.inf]}, "density", "particle index 2"),
    ("NaN density", {"density": [np.nan, 2500.0, 2500.0]}, "density", "particle index 0"),
    ("mass overflows", {"radius": [0.01, 1e200, 0.01]}, "density", "particle index 1"),
    ("mass underflows", {"radius": [1e-200, 0.01, 0.01]}, "density", "particle index 0"),
    ("NaN position", {"x": _with(2, 1, np.nan)}, "x", "particle index 1"),
    ("infinite position", {"x": _with(0, 2, -np.inf)}, "x", "particle index 2"),
    ("NaN velocity", {"v": _with(1, 0, np.nan)}, "v", "particle index 0"),
    ("infinite velocity", {"v": _with(2, 2, np.inf)}, "v", "particle index 2"),
    ("NaN angular velocity", {"omega": _with(0, 1, np.nan)}, "omega", "particle index 1"),
    ("infinite angular velocity", {"omega": _with(1, 2, np.inf)}, "omega",
     "particle index 2"),
    ("type 0", {"type": [1, 0, 1]}, "type", "particle index 1"),
    ("negative type", {"type": -2}, "type", "particle indices 0, 1, 2"),
    ("fractional type", {"type": [1, 1.5, 2]}, "type", "particle index 1"),
    ("NaN type", {"type": [1.0, 1.0, np.nan]}, "type", "particle index 2"),
    ("id 0", {"id": [0, 1, 2]}, "id", "particle index 0"),
    ("repeated id", {"id": [3, 1, 3]}, "id", "particle indices 0, 2"),
    ("positions as rows", {"x": np.zeros((4, 3))}, "x", ".T"),
    ("velocity of another n", {"v": np.zeros((3, 4))}, "v", "(3, 3)"),
    ("radius of another n", {"radius": [0.01, 0.01]}, "radius", "(3,)"),
    ("text position", {"x": "origin"}, "x", "numeric"),
    ("dimension 4", {"dimension": 4}, "dimension", "2 or 3"),
]


@pytest.mark.parametrize(("args", "name", "where"), [c[1:] for c in PARTICLE_CASES],
                         ids=[c[0] for c in PARTICLE_CASES])
def test_particles_refuse_invalid_values_naming_the_argument(args: dict, name: str,
                                                             where: str) -> None:
    kwargs = {**BASE, **args}
    if kwargs.get("density") is None:
        kwargs.pop("density", None)
    with np.errstate(all="raise"), pytest.raises(InputError) as info:  # no FP warning first
        Particles.spheres(**kwargs)
    text = str(info.value)
    assert f"`{name}`" in text and where in text, text
    assert isinstance(info.value, ValueError)


def test_particles_accept_the_valid_extremes() -> None:
    """What is valid stays accepted: radius ratios of 1e3, mass ratios of 1e6, subnormal
    velocities, integral float types, ids in any order."""
    p = Particles.spheres(X, [1e-3, 1.0, 0.01], mass=[1e-6, 1.0, 1e-3],
                          v=_with(0, 0, 5e-324), omega=_with(2, 1, 1e6), type=[1.0, 2.0, 1.0],
                          id=[7, 3, 5])
    assert p.type.tolist() == [1, 2, 1] and p.id.tolist() == [7, 3, 5]
    p.validate()


@pytest.mark.parametrize(("field", "index", "value", "name"), [
    ("v", (1, 2), np.nan, "v"), ("x", (0, 0), np.inf, "x"), ("omega", (2, 1), np.nan, "omega"),
    ("radius", (0,), -1.0, "radius"), ("mass", (1,), 0.0, "mass"), ("type", (2,), 0, "type"),
])
def test_validate_catches_a_state_changed_after_construction(field: str, index: tuple,
                                                             value: float, name: str) -> None:
    p = Particles.spheres(X, 0.01, density=2500.0)
    getattr(p, field)[index] = value
    with pytest.raises(InputError, match=rf"`{name}`.* at particle index {index[-1]}"):
        p.validate()
    q = Particles.spheres(X, 0.01, density=2500.0)
    q.id[2] = q.id[0]
    with pytest.raises(InputError, match=r"`id` must hold 3 distinct integers; 1 is repeated"):
        q.validate()


def test_mass_from_density_refuses_an_unknown_dimension() -> None:
    with pytest.raises(InputError, match="`dimension` must be 2 or 3"):
        mass_from_density(0.01, 2500.0, dimension=1)


def test_scenes_name_the_argument_of_the_particles() -> None:
    """The scenes build their particles through the same checks."""
    with pytest.raises(InputError, match=r"`radius` must be positive"):
        rolling_sphere(radius=-0.01)
    with pytest.raises(InputError, match=r"`density` must be positive"):
        rolling_sphere(density=0.0)
    with pytest.raises(InputError, match=r"`v0` must be finite"):
        rolling_sphere(v0=np.nan)


# --- the simulation ---------------------------------------------------------------------


def _particles() -> Particles:
    return Particles.spheres(X, 0.01, density=2500.0)


@pytest.mark.parametrize("dt", [0.0, -1e-5, np.nan, np.inf])
def test_simulation_refuses_a_time_step_that_is_not_positive_and_finite(dt: float) -> None:
    with pytest.raises(InputError, match=r"`dt` must be positive and finite"):
        Simulation(_particles(), material(), ContactModel(), dt=dt)


def test_simulation_refuses_invalid_settings_naming_them() -> None:
    with pytest.raises(InputError, match=r"`dimension` must be 2 or 3"):
        Simulation(_particles(), material(), ContactModel(), dt=1e-5, dimension=1)
    with pytest.raises(InputError, match=r"`precision` must be 'float64' or 'float32'"):
        Simulation(_particles(), material(), ContactModel(), dt=1e-5, precision="float16")
    p = Particles.spheres(X, 0.01, density=2500.0, type=[1, 2, 1])
    with pytest.raises(InputError, match=r"atom type 2 exceeds the 1 types"):
        Simulation(p, material(), ContactModel(), dt=1e-5)
    sim = Simulation(_particles(), material(), ContactModel(), dt=1e-5)
    with pytest.raises(InputError, match=r"`steps` must be >= 0"):
        sim.run(-1)
    with pytest.raises(InputError, match=r"`record_every` >= 1"):
        sim.run(10, record_every=0)


def test_simulation_refuses_particles_made_invalid_after_construction() -> None:
    p = _particles()
    p.v[0, 1] = np.nan
    with pytest.raises(InputError, match=r"`v` holds NaN or inf at particle index 1"):
        Simulation(p, material(), ContactModel(), dt=1e-5)


@pytest.mark.parametrize(("make", "name"), [
    (lambda: Gravity((0.0, np.nan, -9.81)), "acceleration"),
    (lambda: Gravity.liggghts(9.81, (0.0, 0.0, 0.0)), "acceleration"),  # no direction
    (lambda: AddForce((np.inf, 0.0, 0.0)), "force"),
    (lambda: AddForce((1.0, 2.0)), "force"),
], ids=["gravity-nan", "gravity-zero-direction", "addforce-inf", "addforce-short"])
def test_fixes_refuse_non_finite_vectors(make, name: str) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InputError, match=rf"`{name}` must be 3 finite numbers"):
            make()


# --- walls and neighbor settings --------------------------------------------------------


@pytest.mark.parametrize(("make", "name"), [
    (lambda: PlaneWall("wplane"), "plane"),
    (lambda: PlaneWall("zplane", np.nan), "offset"),
    (lambda: PlaneWall("zplane", np.inf), "offset"),
    (lambda: PlaneWall("zplane", 0.0, 0), "material_type"),
    (lambda: PlaneWall("zplane", 0.0, 1, shear=(3, 0.1)), "shear"),
    (lambda: PlaneWall("zplane", 0.0, 1, shear=(0, np.nan)), "shear"),
    (lambda: PlaneWall.through((0.0, 0.0, 0.0), (0.0, 0.0, 0.0)), "normal"),
    (lambda: PlaneWall.through((0.0, 0.0, 0.0), (0.0, np.nan, 1.0)), "normal"),
    (lambda: PlaneWall.through((0.0, np.inf, 0.0), (0.0, 0.0, 1.0)), "point"),
    (lambda: NeighborSettings(skin=-1e-3), "skin"),
    (lambda: NeighborSettings(skin=np.nan), "skin"),
    (lambda: NeighborSettings(every=0), "every"),
    (lambda: NeighborSettings(contact_distance_factor=0.5), "contact_distance_factor"),
], ids=["plane", "offset NaN", "offset inf", "material type 0", "shear axis", "shear NaN",
        "normal zero", "normal NaN", "point inf", "skin negative", "skin NaN", "every 0",
        "contact distance factor"])
def test_walls_and_neighbor_settings_refuse_invalid_values(make, name: str) -> None:
    with pytest.raises(InputError, match=rf"`{name}`"):
        make()
