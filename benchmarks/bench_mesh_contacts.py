"""Cost per contact of mesh-wall contacts against pair contacts, in one scene.

A layer of spheres (R = 2 mm, spaced 3.9 mm: four pair contacts each) rests on a gently
wavy sheet of 5,000 triangles (each sphere touching one to three of them). The script times
the pair part of a force evaluation (``Simulation.compute_forces`` without the mesh) and the
mesh wall's (``MeshWall.contact_forces``: contact resolution, ``handleContact``, forces),
each the best of several repeats, and prints the time per contact of each and their ratio.
It also times the mesh set-up (geometry and topology) and a neighbor build of the mesh.

    python benchmarks/bench_mesh_contacts.py [--side 44] [--repeat 7]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from epsd3.dem.mesh import TriangleMesh
from epsd3.dem.mesh_wall import MeshWall
from epsd3.dem.model import ContactModel
from epsd3.dem.neighbors import NeighborSettings
from epsd3.dem.particles import Particles
from epsd3.dem.simulation import Simulation
from epsd3.material.properties import PropertyRegistry

DECK = """
create_box 2 domain
fix m1 all property/global youngsModulus peratomtype 1e7 2e7
fix m2 all property/global poissonsRatio peratomtype 0.3 0.25
fix m3 all property/global coefficientRestitution peratomtypepair 2 0.5 0.6 0.6 0.7
fix m4 all property/global coefficientFriction peratomtypepair 2 0.5 0.4 0.4 0.3
fix m5 all property/global coefficientRollingFriction peratomtypepair 2 0.1 0.2 0.2 0.3
fix m6 all property/global coefficientRollingViscousDamping peratomtypepair 2 0.3 0.5 0.5 0.2
fix m7 all property/global rollingStiffness scalar 2.25
"""
R = 0.002


def sheet(n: int, size: float) -> np.ndarray:
    """2 n^2 triangles over [0, size]^2, a wave of 0.2 mm amplitude."""
    g = np.linspace(-0.5 * R, size + 0.5 * R, n + 1)
    xx, yy = np.meshgrid(g, g, indexing="ij")
    zz = 2e-4 * np.sin(40 * xx) * np.cos(30 * yy)
    pts = np.stack([xx, yy, zz], -1)
    a, b = pts[:-1, :-1], pts[1:, :-1]
    c, d = pts[1:, 1:], pts[:-1, 1:]
    return np.concatenate([np.stack([a, b, c], 2).reshape(-1, 3, 3),
                           np.stack([a, c, d], 2).reshape(-1, 3, 3)])


def best(f, repeat: int) -> float:
    """Best wall time of ``repeat`` calls of ``f``, in s."""
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return min(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--side", type=int, default=44, help="spheres per side of the layer")
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--cells", type=int, default=50, help="squares per side of the sheet")
    args = ap.parse_args()
    side = args.side
    spacing = 3.9e-3
    size = spacing * (side - 1)
    t = time.perf_counter()
    mesh = TriangleMesh(sheet(args.cells, size), material_type=2)
    t_mesh = time.perf_counter() - t
    g = np.arange(side) * spacing
    xx, yy = np.meshgrid(g, g, indexing="ij")
    x = np.stack([xx.ravel(), yy.ravel(), np.full(side * side, 0.0)])
    x[2] = 2e-4 * np.sin(40 * x[0]) * np.cos(30 * x[1]) + R - 5e-5
    rng = np.random.default_rng(1)
    p = Particles.spheres(x, R, density=2500.0, v=rng.normal(0, 0.01, x.shape),
                          omega=rng.normal(0, 1.0, x.shape))
    wall = MeshWall((mesh,))
    reg = PropertyRegistry.from_liggghts(DECK)
    sim = Simulation(p, reg, ContactModel(), dt=1e-6, fixes=[wall],
                     neighbor=NeighborSettings(skin=0.5e-3))
    sim.setup()
    t_build = best(lambda: wall.build(sim, setup=False), args.repeat)
    pairs_only = Simulation(Particles.spheres(x.copy(), R, density=2500.0, v=p.v.copy(),
                                              omega=p.omega.copy()), reg, ContactModel(),
                            dt=1e-6, neighbor=NeighborSettings(skin=0.5e-3))
    pairs_only.setup()
    t_pairs = best(lambda: pairs_only.compute_forces(update_history=True), args.repeat)
    n_pairs = pairs_only.n_contacts
    n_mesh = wall.contact_forces(sim, update_history=True)
    t_wall = best(lambda: wall.contact_forces(sim, update_history=True), args.repeat)
    print(f"mesh: {mesh.ntri} triangles, set up in {t_mesh * 1e3:.1f} ms; mesh neighbor build "
          f"{t_build * 1e3:.1f} ms ({wall.states[0].tri.size} candidates)")
    print(f"pairs: {n_pairs} contacts, {t_pairs * 1e3:.2f} ms, "
          f"{t_pairs / n_pairs * 1e6:.3f} us per contact")
    print(f"mesh:  {n_mesh} contacts, {t_wall * 1e3:.2f} ms, "
          f"{t_wall / n_mesh * 1e6:.3f} us per contact")
    print(f"ratio mesh/pair per contact: {(t_wall / n_mesh) / (t_pairs / n_pairs):.2f}")


if __name__ == "__main__":
    main()
