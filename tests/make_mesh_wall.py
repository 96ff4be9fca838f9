"""Regenerate the LIGGGHTS 3.8.0 outputs of ``tests/data/mesh_wall`` (mesh walls).

Run from the project root with ``liggghts`` (3.8.0) on PATH::

    python tests/make_mesh_wall.py

Each scene of :data:`SCENES` (epsd3's own, after the patterns of the LIGGGHTS-PUBLIC
tutorials) is a few spheres created with ``create_atoms single`` and ``set``, gravity, and a
``fix wall/gran ... mesh`` over one ASCII STL written here (``mesh.stl``, every number with
17 significant digits): a flat two-triangle square (and the same scene on a ``zplane``
primitive), a square folded along its diagonal (convex and concave), a pyramid whose apex
and ridges the spheres hit, and a flat jittered Delaunay patch the spheres roll across.
LIGGGHTS runs each in a scratch folder; the deck, the STL and the trajectory dump are stored
gzip-compressed in ``<name>/``. ``tests/test_mesh_wall.py`` runs the same scenes through the
Python API (:class:`~epsd3.dem.mesh.TriangleMesh` from the same STL) and compares.
"""

from __future__ import annotations

import gzip
import math
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from scipy.spatial import Delaunay

ROOT = Path(__file__).parent
OUT = ROOT / "data" / "mesh_wall"

HEAD = """\
atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region box block -0.05 0.05 -0.05 0.05 -0.02 0.06 units box
create_box 2 box
neighbor 0.001 bin
neigh_modify delay 0
fix mY all property/global youngsModulus peratomtype 6.0e6 8.0e6
fix mNu all property/global poissonsRatio peratomtype 0.3 0.25
fix mE all property/global coefficientRestitution peratomtypepair 2 0.6 0.7 0.7 0.5
fix mMu all property/global coefficientFriction peratomtypepair 2 0.4 0.3 0.3 0.5
fix mRf all property/global coefficientRollingFriction peratomtypepair 2 0.15 0.1 0.1 0.2
fix mRd all property/global coefficientRollingViscousDamping peratomtypepair 2 0.2 0.3 0.3 0.1
fix mK all property/global rollingStiffness scalar 2.25
"""
COLUMNS = "x y z vx vy vz omegax omegay omegaz fx fy fz tqx tqy tqz"
DT = 2e-5


def _square(z_corner: float = 0.0) -> np.ndarray:
    """The square [-0.04, 0.04]^2 at z = 0 as two triangles sharing its diagonal; the corner
    (-0.04, 0.04) at height ``z_corner`` (0: flat, else folded along the diagonal)."""
    a, b, c, d = (-0.04, -0.04, 0.0), (0.04, -0.04, 0.0), (0.04, 0.04, 0.0), (-0.04, 0.04,
                                                                                z_corner)
    return np.array([[a, b, c], [a, c, d]])


def _pyramid() -> np.ndarray:
    """Four triangles over the square [-0.03, 0.03]^2, apex a little off the centre."""
    apex = (0.0005, -0.0003, 0.012)
    base = [(-0.03, -0.03, 0.0), (0.03, -0.03, 0.0), (0.03, 0.03, 0.0), (-0.03, 0.03, 0.0)]
    return np.array([[base[k], base[(k + 1) % 4], apex] for k in range(4)])


def _patch() -> np.ndarray:
    """A flat Delaunay patch of a jittered 6 x 6 grid over [-0.035, 0.035]^2 (50 triangles,
    acute and obtuse, in Delaunay's orientation, so some normals point down)."""
    rng = np.random.default_rng(13)
    g = np.linspace(-0.035, 0.035, 6)
    pts = np.stack(np.meshgrid(g, g, indexing="ij"), -1).reshape(-1, 2)
    inner = (np.abs(pts) < 0.03).all(axis=1)
    pts[inner] += rng.uniform(-0.004, 0.004, (int(inner.sum()), 2))
    tri = Delaunay(pts).simplices
    xyz = np.concatenate([pts, np.zeros((pts.shape[0], 1))], axis=1)
    return xyz[tri]


def _obtuse() -> np.ndarray:
    """Two separate triangles of the same shape, obtuse (152 degrees): one with the obtuse
    angle at node 0, one at node 2 (LIGGGHTS' ``obtuseAngleIndex`` marks only the latter)."""
    a, b = np.array([-0.025, 0.0, 0.0]), np.array([0.025, 0.0, 0.0])
    one, two = np.array([0.02, -0.005, 0.0]), np.array([-0.02, -0.005, 0.0])
    return np.array([[a, a + one, a + two], [b + one, b + two, b]])


def _halves() -> tuple[np.ndarray, np.ndarray]:
    """The flat square as two meshes of two triangles each, meeting at x = 0."""
    def rect(x0: float, x1: float) -> np.ndarray:
        a, b, c, d = (x0, -0.04, 0.0), (x1, -0.04, 0.0), (x1, 0.04, 0.0), (x0, 0.04, 0.0)
        return np.array([[a, b, c], [a, c, d]])
    return rect(-0.04, 0.0), rect(0.0, 0.04)


def _sphere(x, v=(0.0, 0.0, 0.0), omega=(0.0, 0.0, 0.0), diameter=0.01, density=2500.0):
    return {"x": x, "v": v, "omega": omega, "diameter": diameter, "density": density}


#: name -> scene: the mesh nodes (None: a zplane primitive), the model, the spheres, steps.
SCENES: dict[str, dict] = {
    # (a) a sphere rolling across the diagonal of a flat square (two triangles), and one
    # rolling along an outer edge's neighbourhood
    "flat": {"mesh": _square(), "rolling": "epsd3", "steps": 6000,
             "spheres": [_sphere((-0.02, -0.01, 0.0052), (0.4, 0.25, 0.0), (0.0, 0.0, 3.0)),
                         _sphere((0.03, -0.035, 0.0051), (-0.1, 0.35, 0.0), (8.0, 2.0, 0.0))]},
    # (a) the same spheres on a primitive zplane
    "flat_plane": {"mesh": None, "rolling": "epsd3", "steps": 6000,
                   "spheres": [_sphere((-0.02, -0.01, 0.0052), (0.4, 0.25, 0.0),
                                       (0.0, 0.0, 3.0)),
                               _sphere((0.03, -0.035, 0.0051), (-0.1, 0.35, 0.0),
                                       (8.0, 2.0, 0.0))]},
    # (b) over the convex fold: from the flat triangle across the diagonal edge and down
    "fold_convex": {"mesh": _square(-0.012), "rolling": "epsd3", "steps": 6000,
                    "spheres": [_sphere((0.012, -0.018, 0.0051), (-0.25, 0.3, 0.0)),
                                _sphere((0.03, 0.01, 0.0053), (-0.3, 0.05, 0.0),
                                        (0.0, -20.0, 0.0))]},
    # (b) into the concave fold: touching both triangles near the edge
    "fold_valley": {"mesh": _square(0.015), "rolling": "epsd", "steps": 6000,
                    "spheres": [_sphere((0.015, -0.01, 0.0051), (-0.35, 0.3, 0.0)),
                                _sphere((-0.025, 0.01, 0.014), (0.05, -0.1, 0.0))]},
    # (b) dropped on the apex (corner contacts) and on a ridge (edge contacts) of a pyramid
    "pyramid": {"mesh": _pyramid(), "rolling": "epsd3", "steps": 6000,
                "spheres": [_sphere((0.0012, 0.0009, 0.0185), (0.0, 0.0, -0.1)),
                            _sphere((0.015, 0.0155, 0.0142), (0.0, 0.0, 0.0), (0.0, 0.0, 5.0),
                                    diameter=0.008),
                            _sphere((-0.022, -0.0215, 0.0065), (0.2, 0.05, -0.2),
                                    diameter=0.006)]},
    # (b) beside the obtuse corners, over an edge: LIGGGHTS finds the edge only where the
    # obtuse node is node 2; at node 0 it measures to the node and the sphere falls past
    "obtuse": {"mesh": _obtuse(), "rolling": "epsd3", "steps": 6000, "floor": -0.015,
               "spheres": [_sphere((-0.017, 0.003, 0.0075), (0.0, 0.0, -0.05)),
                           _sphere((0.033, 0.003, 0.0075), (0.0, 0.0, -0.05))]},
    # a conveyor: fix mesh/surface surface_vel on the convex fold (the velocity projected on
    # each face, at its magnitude), the wall velocity interpolated from the node velocities
    "conveyor": {"mesh": _square(-0.012), "rolling": "epsd3", "steps": 6000,
                 "surface_vel": (0.15, -0.05, 0.02),
                 "spheres": [_sphere((0.012, -0.018, 0.0051), (-0.25, 0.3, 0.0)),
                             _sphere((-0.03, 0.01, 0.002), (0.1, 0.0, 0.0))]},
    # the pyramid with neigh_modify contact_distance_factor 1.2: a near contact keeps its slot
    # with a zeroed history (surfacesClose) instead of being deleted
    "pyramid_cdf": {"mesh": _pyramid(), "rolling": "epsd3", "steps": 6000, "cdf": 1.2,
                    "spheres": [_sphere((0.0012, 0.0009, 0.0185), (0.0, 0.0, -0.1)),
                                _sphere((0.015, 0.0155, 0.0142), (0.0, 0.0, 0.0),
                                        (0.0, 0.0, 5.0), diameter=0.008)]},
    # the flat scene with the mesh wall on a group of sphere 1 only: LIGGGHTS still lists
    # sphere 2 for the mesh (the wall's group index is OR-ed into the mesh's group bitmask)
    "flat_group": {"mesh": _square(), "rolling": "epsd3", "steps": 3000, "wall_group": "1",
                   "spheres": [_sphere((-0.02, -0.01, 0.0052), (0.4, 0.25, 0.0),
                                       (0.0, 0.0, 3.0)),
                               _sphere((0.03, -0.035, 0.0051), (-0.1, 0.35, 0.0),
                                       (8.0, 2.0, 0.0))]},
    # two meshes in one wall (n_meshes 2) meeting at a seam: each mesh's edge there is active,
    # so a sphere on the seam touches both (two edge contacts, mesh after mesh)
    "two_meshes": {"mesh": _halves()[0], "mesh2": _halves()[1], "rolling": "epsd3",
                   "steps": 6000,
                   "spheres": [_sphere((-0.02, -0.01, 0.0051), (0.35, 0.05, 0.0)),
                               _sphere((0.0, 0.02, 0.0051), (0.0, -0.2, 0.0))]},
    # (c) four spheres rolling across the coplanar edges and nodes of a flat patch
    "patch": {"mesh": _patch(), "rolling": "cdt", "steps": 8000,
              "spheres": [_sphere((-0.025, -0.025, 0.0051), (0.35, 0.2, 0.0)),
                          _sphere((0.025, -0.02, 0.0051), (-0.1, 0.4, 0.0), (5.0, 0.0, 0.0)),
                          _sphere((0.02, 0.025, 0.0052), (-0.4, -0.1, 0.0)),
                          _sphere((-0.025, 0.02, 0.0051), (0.25, -0.3, 0.0), (0.0, 0.0, 9.0),
                                  diameter=0.008)]},
}
DUMP_EVERY = 50


def stl_text(nodes: np.ndarray, name: str = "epsd3") -> str:
    """An ASCII STL of the triangles ``nodes`` (k, 3, 3), numbers with 17 digits."""
    out = [f"solid {name}"]
    for tri in nodes:
        # the unit normal in Python floats: the same bits on every CPU (np.linalg.norm
        # takes BLAS's, whose kernels differ); neither program reads it
        nrm = np.cross(tri[1] - tri[0], tri[2] - tri[0]).tolist()
        length = math.sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2])
        nrm = [c / length for c in nrm]
        out.append("facet normal " + " ".join(f"{c:.17g}" for c in nrm))
        out.append(" outer loop")
        out += ["  vertex " + " ".join(f"{c:.17g}" for c in node) for node in tri]
        out.append(" endloop")
        out.append("endfacet")
    out.append(f"endsolid {name}")
    return "\n".join(out) + "\n"


def model_words(scene: dict) -> str:
    """The contact model of the scene."""
    return f"model hertz tangential history rolling_friction {scene['rolling']}"


def deck(name: str) -> str:
    """The input script of scene ``name``."""
    s = SCENES[name]
    words = model_words(s)
    head = HEAD if "cdf" not in s else HEAD.replace(
        "neigh_modify delay 0", f"neigh_modify delay 0 contact_distance_factor {s['cdf']!r}")
    out = [f"# {name}: written by tests/make_mesh_wall.py", head.rstrip("\n"),
           f"pair_style gran {words}", "pair_coeff * *", f"timestep {DT}",
           "fix grav all gravity 9.81 vector 0.0 0.0 -1.0"]
    if s["mesh"] is None:
        out.append(f"fix floor all wall/gran {words} primitive type 2 zplane 0.0")
    else:
        vel = ("" if "surface_vel" not in s
               else " surface_vel " + " ".join(f"{c!r}" for c in s["surface_vel"]))
        out.append(f"fix cad all mesh/surface file mesh.stl type 2{vel}")
        if "mesh2" in s:
            out.append("fix cad2 all mesh/surface file mesh2.stl type 2")
        meshes = "n_meshes 2 meshes cad cad2" if "mesh2" in s else "n_meshes 1 meshes cad"
        if "wall_group" not in s:
            out.append(f"fix walls all wall/gran {words} mesh {meshes}")
    if "floor" in s:
        out.append(f"fix floor all wall/gran {words} primitive type 2 zplane {s['floor']!r}")
    for sp in s["spheres"]:
        out.append("create_atoms 1 single " + " ".join(f"{c!r}" for c in sp["x"]) + " units box")
    for k, sp in enumerate(s["spheres"], start=1):
        vel = " ".join(f"{w} {c!r}" for w, c in zip(("vx", "vy", "vz"), sp["v"], strict=True))
        spin = " ".join(f"{w} {c!r}" for w, c in zip(("omegax", "omegay", "omegaz"),
                                                      sp["omega"], strict=True))
        out.append(f"set atom {k} diameter {sp['diameter']!r} density {sp['density']!r} "
                   f"{vel} {spin}")
    if "wall_group" in s:  # the group needs the atoms
        out += [f"group heavy id {s['wall_group']}",
                f"fix walls heavy wall/gran {words} mesh n_meshes 1 meshes cad"]
    out += ["fix move all nve/sphere",
            f"dump d all custom {DUMP_EVERY} dump.traj id type {COLUMNS}",
            'dump_modify d sort id format "%d %d' + " %.17g" * 15 + '"',
            f"run {s['steps']}"]
    return "\n".join(out) + "\n"


def mesh_files(name: str) -> dict[str, np.ndarray]:
    """The STL files of scene ``name`` and their triangles, in the order of its meshes."""
    s = SCENES[name]
    files = {} if s["mesh"] is None else {"mesh.stl": s["mesh"]}
    if "mesh2" in s:
        files["mesh2.stl"] = s["mesh2"]
    return files


def stored(name: str, file: str) -> str:
    """The text of a stored file of scene ``name`` (``in.deck``, ``mesh.stl``, ``dump.traj``)."""
    return gzip.decompress((OUT / name / f"{file}.gz").read_bytes()).decode()


def run_liggghts(name: str, liggghts: str, folder: Path) -> str:
    """Run scene ``name`` in ``folder``; returns the text of its trajectory dump."""
    (folder / "in.deck").write_text(deck(name))
    for file, nodes in mesh_files(name).items():
        (folder / file).write_text(stl_text(nodes))
    done = subprocess.run([liggghts, "-in", "in.deck", "-log", "none"], cwd=folder,
                          capture_output=True, text=True, timeout=600)
    if done.returncode != 0 or "ERROR" in done.stdout:
        raise RuntimeError(f"liggghts failed on {name}:\n{done.stdout[-3000:]}")
    return (folder / "dump.traj").read_text()


def main() -> int:
    liggghts = shutil.which("liggghts")
    if liggghts is None:
        print("liggghts is not on PATH (apt-get install liggghts)", file=sys.stderr)
        return 1
    for name in SCENES:
        folder = OUT / name
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory() as tmp:
            dump = run_liggghts(name, liggghts, Path(tmp))
            files = {"in.deck": deck(name), "dump.traj": dump}
            files.update({file: stl_text(nodes) for file, nodes in mesh_files(name).items()})
            for file, text in files.items():
                (folder / f"{file}.gz").write_bytes(gzip.compress(text.encode(), mtime=0))
        print(f"{name}: stored {', '.join(files)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
