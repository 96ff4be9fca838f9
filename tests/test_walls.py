"""Plane walls: primitives, general planes, validation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from epsd3.dem.fixes import Gravity
from epsd3.dem.model import ContactModel
from epsd3.dem.particles import Particles
from epsd3.dem.simulation import Simulation
from epsd3.dem.walls import PlaneWall
from epsd3.errors import InputError
from epsd3.material.properties import PropertyRegistry
from scene_bed import DECK


def _sphere_on(wall: PlaneWall, g: tuple[float, float, float], x, v, omega) -> Simulation:
    p = Particles.spheres(np.array(x, float)[:, None], 0.01, density=2500.0,
                          v=np.array(v, float)[:, None], omega=np.array(omega, float)[:, None])
    return Simulation(p, PropertyRegistry.from_liggghts(DECK), ContactModel(), dt=1e-5,
                      fixes=[Gravity(g), wall])


def test_general_plane_along_z_is_the_zplane_bit_for_bit() -> None:
    args = ((0.0, 0.0, -9.81), (0.0, 0.0, 0.00999), (0.3, 0.1, 0.0), (1.0, 25.0, 3.0))
    a = _sphere_on(PlaneWall("zplane", 0.0), *args).run(2000)
    b = _sphere_on(PlaneWall.through((0.0, 0.0, 0.0), (0.0, 0.0, 2.0)), *args).run(2000)
    for f in ("x", "v", "omega", "force", "torque"):
        assert np.array_equal(getattr(a, f), getattr(b, f)), f


def test_tilted_plane_gives_the_rotated_motion() -> None:
    """A sphere rolling on a plane tilted by 30 degrees about y, under vertical gravity,
    is the zplane run rotated: the physics is frame-invariant. Both runs round
    differently, so they agree to round-off amplified over 2000 steps; 1e-9 of the
    column maximum is far above that (measured 1e-12 for the force, 1e-14 for the rest)
    and far below any modelling
    difference (the rolling torque alone changes v by 1e-3 here)."""
    t = math.radians(30.0)
    rot = np.array([[math.cos(t), 0.0, math.sin(t)], [0.0, 1.0, 0.0],
                    [-math.sin(t), 0.0, math.cos(t)]])
    g = np.array([0.0, 0.0, -9.81])
    x0, v0, w0 = np.array([0.0, 0.0, 0.00999]), np.array([0.3, 0.0, 0.0]), np.array(
        [0.0, 30.0, 0.0])
    flat = _sphere_on(PlaneWall("zplane", 0.0), tuple(rot.T @ g), x0, v0, w0).run(2000)
    tilted = _sphere_on(PlaneWall.through((0.0, 0.0, 0.0), rot @ [0.0, 0.0, 1.0]), tuple(g),
                        rot @ x0, rot @ v0, rot @ w0).run(2000)
    for f in ("x", "v", "omega", "force", "torque"):
        ref = np.einsum("ij,kjn->kin", rot, getattr(flat, f))
        scale = np.abs(ref).max(axis=(0, 2), keepdims=True).max()
        err = np.abs(getattr(tilted, f) - ref).max() / scale
        print(f"{f}: {err:.1e}")
        assert err <= 1e-9, f


def test_invalid_walls_are_refused() -> None:
    with pytest.raises(InputError, match="`plane` must be one of"):
        PlaneWall("wplane", 0.0)
    with pytest.raises(InputError, match="needs `point` and `normal`"):
        PlaneWall("plane")
    with pytest.raises(InputError, match="non-zero vector"):
        PlaneWall.through((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    with pytest.raises(InputError, match="`material_type` must be >= 1"):
        PlaneWall("zplane", 0.0, 0)
