"""Triangle meshes for the mesh-wall decks, written as ASCII STL with every digit.

The shapes of ``tests/data/mesh_decks`` and ``benchmarks/hopper``: a conical hopper (a cone
frustum with an outlet and a cylindrical bin above it), a closed drum (a cylinder with two end
caps), a flat square of two triangles (``mesh_stl.plane``), an edge (two triangles folded along
a shared side) and a corner (triangles meeting at the apex of a low pyramid). Each builder
returns the triangles as an array (ntri, 3, 3) [triangle, corner, xyz] in metres, wound so that
the right-hand normal points to the side the particles are on; ``mesh_stl.stl_text`` (the
writer the test generators share) writes them with ``%.17g`` so that LIGGGHTS (``atof``) and
trimesh read back exactly these doubles.

Run as a script to print each shape's triangle count::

    python tests/mesh_geometry.py
"""

from __future__ import annotations

import itertools

import numpy as np

from epsd3 import libm
from mesh_stl import plane, stl_text

__all__ = ["benchmark_hopper", "corner", "drum", "edge", "hopper", "meshes", "plane",
           "stl_text"]


def _ring(radius: float, z: float, n: int) -> np.ndarray:
    """``n`` points (n, 3) on a horizontal circle of ``radius`` (m) at height ``z`` (m)."""
    phi = 2.0 * np.pi * np.arange(n) / n
    return np.stack([radius * libm.cos(phi), radius * libm.sin(phi), np.full(n, z)], axis=1)


def _band(lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """The 2n triangles between two rings of n points, normals pointing to the axis."""
    up = np.roll(upper, -1, axis=0)
    lo = np.roll(lower, -1, axis=0)
    first = np.stack([lower, upper, lo], axis=1)
    second = np.stack([lo, upper, up], axis=1)
    return np.concatenate([first, second])


def hopper(*, outlet: float, top: float, cone_height: float, bin_height: float,
           n_around: int, cone_rows: int, bin_rows: int) -> np.ndarray:
    """A conical hopper around the z axis: a cone frustum from the outlet (radius ``outlet``
    at z = 0) to radius ``top`` at z = ``cone_height``, and a cylinder of radius ``top`` up to
    ``cone_height + bin_height`` (m). ``2 n_around (cone_rows + bin_rows)`` triangles, their
    normals pointing inwards; open at the outlet and at the top."""
    radius = np.concatenate([np.linspace(outlet, top, cone_rows + 1),
                             np.full(bin_rows, top)])
    height = np.concatenate([np.linspace(0.0, cone_height, cone_rows + 1),
                             cone_height + bin_height * np.arange(1, bin_rows + 1) / bin_rows])
    rings = [_ring(r, z, n_around) for r, z in zip(radius, height, strict=True)]
    return np.concatenate([_band(a, b) for a, b in itertools.pairwise(rings)])


def drum(*, radius: float, length: float, n_around: int, rows: int) -> np.ndarray:
    """A closed drum around the y axis, centred on the origin: a cylinder of ``radius`` and
    ``length`` (m) in ``rows`` bands of ``n_around`` sides, and two end caps fanned from their
    centres. ``2 n_around rows + 2 n_around`` triangles, normals pointing inwards."""
    rings = [_ring(radius, z, n_around)
             for z in np.linspace(-0.5 * length, 0.5 * length, rows + 1)]
    side = np.concatenate([_band(a, b) for a, b in itertools.pairwise(rings)])
    lo, hi = rings[0], rings[-1]
    centre_lo = np.zeros_like(lo)
    centre_lo[:, 2] = -0.5 * length
    centre_hi = np.zeros_like(hi)
    centre_hi[:, 2] = 0.5 * length
    cap_lo = np.stack([centre_lo, lo, np.roll(lo, -1, axis=0)], axis=1)      # normal +z
    cap_hi = np.stack([centre_hi, np.roll(hi, -1, axis=0), hi], axis=1)      # normal -z
    tri = np.concatenate([side, cap_lo, cap_hi])
    return tri[..., [0, 2, 1]] * [1.0, -1.0, 1.0]   # z axis -> y axis, keeping the winding


def edge(*, size: float, angle_deg: float) -> np.ndarray:
    """Two triangles sharing the side x = 0, |y| <= ``size`` (m): a flat one over x < 0 and one
    falling away by ``angle_deg`` over x > 0 (a convex edge), normals upwards."""
    t = np.radians(angle_deg)
    lo, hi = [0.0, -size, 0.0], [0.0, size, 0.0]
    flat = [lo, hi, [-size, 0.0, 0.0]]
    down = [hi, lo, [size * libm.cos(t), 0.0, -size * libm.sin(t)]]
    return np.array([flat, down], dtype=np.float64)


def corner(*, apex: tuple[float, float, float], base_radius: float, height: float,
           sides: int, twist_deg: float = 0.0) -> np.ndarray:
    """A pyramid of ``sides`` triangles meeting at the apex (its base, of circumradius
    ``base_radius``, ``height`` (m) below the apex, left open), turned by ``twist_deg`` about
    the vertical; normals upwards and outwards."""
    phi = np.radians(twist_deg) + 2.0 * np.pi * np.arange(sides) / sides
    top = np.asarray(apex, dtype=np.float64)
    base = top + np.stack([base_radius * libm.cos(phi), base_radius * libm.sin(phi),
                           np.full(sides, -height)], axis=1)
    return np.stack([np.broadcast_to(top, base.shape), base, np.roll(base, -1, axis=0)], axis=1)


def meshes() -> dict[str, np.ndarray]:
    """Every mesh the decks read, by STL file name."""
    return {
        "hopper.stl": hopper(outlet=0.009, top=0.02, cone_height=0.02, bin_height=0.025,
                             n_around=24, cone_rows=4, bin_rows=2),
        "drum.stl": drum(radius=0.02, length=0.02, n_around=32, rows=2),
        "plane.stl": np.asarray(plane(0.1)),
        "edge.stl": edge(size=0.05, angle_deg=20.0),
        "corner.stl": np.concatenate([
            corner(apex=(-0.04, 0.0, 0.01), base_radius=0.035, height=0.008, sides=3),
            corner(apex=(0.04, 0.0, 0.01), base_radius=0.035, height=0.008, sides=4,
                   twist_deg=10.0)]),
    }


def benchmark_hopper() -> np.ndarray:
    """The hopper of ``benchmarks/hopper``: 5,000 triangles (100 around, 15 cone rows and 10
    bin rows), outlet radius 2 cm, radius 8 cm, cone 7 cm and bin 9 cm high."""
    return hopper(outlet=0.02, top=0.08, cone_height=0.07, bin_height=0.09,
                  n_around=100, cone_rows=15, bin_rows=10)


if __name__ == "__main__":
    for file, tri in (meshes() | {"benchmark hopper": benchmark_hopper()}).items():
        print(f"{file}: {len(tri)} triangles")
