"""Regenerate the LIGGGHTS 3.8.0 runs of the mesh-command decks in ``tests/data/mesh_commands``.

Run from the project root with ``liggghts`` (3.8.0) on PATH::

    python tests/make_mesh_commands.py [NAME ...]

Each ``tests/data/mesh_commands/<name>/`` holds a deck and its STL files (written here, for
epsd3, after reading the public tutorials' patterns) and what LIGGGHTS wrote for it, gzip-
compressed: mesh dumps (``dump mesh/stl`` ASCII and binary, ``dump mesh/vtk``) and, for the
sphere decks, a ``dump custom`` with 17 digits. ``tests/test_mesh_commands.py`` runs the same
decks with ``epsd3 run`` and compares, on any machine.
"""

from __future__ import annotations

import gzip
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import trimesh

ROOT = Path(__file__).parent
OUT = ROOT / "data" / "mesh_commands"

HEAD = """atom_style granular
atom_modify map array sort 0 0
boundary f f f
newton off
communicate single vel yes
units si
region reg block -0.2 0.2 -0.2 0.2 -0.2 0.2 units box
create_box 2 reg
neighbor 0.002 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 5.e6 5.e6
fix m2 all property/global poissonsRatio peratomtype 0.45 0.45
fix m3 all property/global coefficientRestitution peratomtypepair 2 0.3 0.3 0.3 0.3
fix m4 all property/global coefficientFriction peratomtypepair 2 0.5 0.4 0.4 0.5
fix m5 all property/global coefficientRollingFriction peratomtypepair 2 0.1 0.2 0.2 0.1
fix m6 all property/global coefficientRollingViscousDamping peratomtypepair 2 0.3 0.3 0.3 0.3
fix m7 all property/global rollingStiffness scalar 2.25
pair_style gran model hertz tangential history rolling_friction epsd3
pair_coeff * *
timestep 0.00001
"""

#: deck name -> (deck text after HEAD, what it shows).
DECKS = {
    "transforms": (
        "fix wedge all mesh/surface file wedge.stl type 2 scale 1.3 move 0.011 -0.02 0.003 "
        "rotate axis 1 0.3 0.2 angle 17.3 move 0.001 0 0 scale 0.9 temperature 300\n"
        "fix plate all mesh/surface file plate_binary.stl type 1 rotate axis 0 0 1 angle -33 "
        "move 0 0 -0.05 curvature 10\n"
        "dump ascii all mesh/stl 1 ascii*.stl\n"
        "dump binary all mesh/stl 1 binary*.stl binary plate wedge\n"
        "dump vtk all mesh/vtk 1 mesh*.vtk id area aedges acorners nneighs index owner\n"
        "dump points all mesh/vtk 1 points*.vtk output interpolate wedge area id\n"
        "dump xml all mesh/vtk 1 plate*.vtp output original plate index stress\n"
        "run 1\n",
        "an ASCII and a binary STL, scale/move/rotate in deck order (twice each), temperature, "
        "curvature; mesh/stl ASCII and binary of two meshes in the listed order, mesh/vtk (face, "
        "interpolate onto the points, original; legacy and XML)"),
    "filters": (
        "region keep block -0.15 0.15 -0.15 0.15 -0.15 0.15 units box\n"
        "fix m all mesh/surface file filters.stl type 1 element_exclusion_list read "
        "exclude.txt heal auto_remove_duplicates region keep precision 1e-6\n"
        "dump binary all mesh/stl 1 binary*.stl binary\n"
        "region half block -0.2 0.01 -0.2 0.2 -0.2 0.2 units box\n"
        "dump part all mesh/stl 1 part*.stl binaryfile m region half all\n"
        "dump vtk all mesh/vtk 1 mesh*.vtk id\n"
        "run 1\n",
        "dump mesh/stl with region (triangle centres) and a word starting with binary; "
        "element_exclusion_list read (with a line that is no facet's), heal "
        "auto_remove_duplicates, region, precision and a degenerate facet"),
    "sphere_plane": (
        "fix plane all mesh/surface file square.stl type 1 scale 0.7 rotate axis 0.2 1 0.1 "
        "angle 9.7 move 0.0013 0.0021 -0.03\n"
        "fix wall all wall/gran model hertz tangential history rolling_friction epsd3 mesh "
        "n_meshes 1 meshes plane\n"
        "fix grav all gravity 9.81 vector 0 0 -1\n"
        "create_atoms 1 single 0.001 0.002 -0.0244 units box\n"
        "set atom 1 diameter 0.01 density 2500\n"
        "velocity all set 0.2 0.05 0 units box\n"
        "fix integr all nve/sphere\n"
        "dump d all custom 50 traj.dump id x y z vx vy vz fx fy fz omegax omegay omegaz\n"
        "dump_modify d sort id format \"%d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g "
        "%.17g %.17g %.17g %.17g\"\n"
        "run 6000\n",
        "a sphere dropped onto a rotated, scaled and moved two-triangle STL square, bouncing "
        "then rolling with rolling friction: its trajectory depends on every bit of the nodes"),
    "conveyor": (
        "fix belt all mesh/surface file square.stl type 1 scale 1.1 move 0.002 -0.001 -0.03 "
        "rotate axis 0.3 -1 0.2 angle 7.1 surface_vel 0.15 -0.05 0.02\n"
        "fix wall all wall/gran model hertz tangential history rolling_friction epsd3 mesh "
        "n_meshes 1 meshes belt\n"
        "fix grav all gravity 9.81 vector 0 0 -1\n"
        "create_atoms 1 single 0.0 0.0 -0.0245 units box\n"
        "set atom 1 diameter 0.01 density 2500\n"
        "fix integr all nve/sphere\n"
        "dump d all custom 50 traj.dump id x y z vx vy vz fx fy fz omegax omegay omegaz\n"
        "dump_modify d sort id format \"%d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g "
        "%.17g %.17g %.17g %.17g\"\n"
        "dump v all mesh/vtk 3000 belt*.vtk vel id\n"
        "run 6000\n",
        "a sphere dropped on a conveyor (surface_vel) of a scaled, moved and rotated STL square: "
        "the node velocities from the normal LIGGGHTS holds at post_create (of the nodes as "
        "read, turned by the rotation)"),
    "spinning": (
        "fix disc all mesh/surface file square.stl type 1 scale 1.2 rotate axis 1 0.2 0 "
        "angle -6.3 move 0 0 -0.03 surface_ang_vel origin 0.01 -0.02 0 axis 0.1 0.2 1 "
        "omega 3.7\n"
        "fix wall all wall/gran model hertz tangential history rolling_friction epsd3 mesh "
        "n_meshes 1 meshes disc\n"
        "fix grav all gravity 9.81 vector 0 0 -1\n"
        "create_atoms 1 single 0.004 0.003 -0.0245 units box\n"
        "set atom 1 diameter 0.01 density 2500\n"
        "fix integr all nve/sphere\n"
        "dump d all custom 50 traj.dump id x y z vx vy vz fx fy fz omegax omegay omegaz\n"
        "dump_modify d sort id format \"%d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g "
        "%.17g %.17g %.17g %.17g\"\n"
        "run 6000\n",
        "a sphere dropped on a spinning surface (surface_ang_vel) of a rotated, scaled and moved "
        "STL square"),
    "shrink": (
        "fix plane all mesh/surface file square.stl type 1 rotate axis 0.2 1 0.1 angle 9.7 "
        "move 0.0013 0.0021 -0.03\n"
        "fix wall all wall/gran model hertz tangential history rolling_friction epsd3 mesh "
        "n_meshes 1 meshes plane\n"
        "fix grav all gravity 9.81 vector 0 0 -1\n"
        "create_atoms 1 single 0.001 0.002 -0.0244 units box\n"
        "set atom 1 diameter 0.01 density 2500\n"
        "fix integr all nve/sphere\n"
        "thermo_style custom step atoms xlo xhi ylo yhi zlo zhi\n"
        "thermo_modify format float %.17g\n"
        "thermo 1000\n"
        "dump d all custom 500 traj.dump id x y z vx vy vz fx fy fz omegax omegay omegaz\n"
        "dump_modify d sort id format \"%d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g "
        "%.17g %.17g %.17g %.17g\"\n"
        "run 3000\n",
        "boundary s s m: the box widens to the mesh nodes (FixMesh::box_extent), its bounds "
        "in the thermo rows to 17 digits"),
}


def _ascii(tris: np.ndarray, name: str = "part") -> str:
    """An ASCII STL of ``tris`` (k, 3, 3) with 17-digit coordinates."""
    out = [f"solid {name}"]
    for t in tris:
        n = np.cross(t[1] - t[0], t[2] - t[0])
        n = n / max(np.linalg.norm(n), 1e-300)
        out += ["  facet normal " + " ".join(f"{v:.9g}" for v in n), "    outer loop"]
        out += ["      vertex " + " ".join(f"{v:.17g}" for v in p) for p in t]
        out += ["    endloop", "  endfacet"]
    return "\n".join([*out, f"endsolid {name}", ""])


def write_stls(folder: Path) -> None:
    """The STL files of the decks."""
    rng = np.random.default_rng(20261221)
    wedge = np.array([[[-0.05, -0.04, 0.0], [0.05, -0.04, 0.0], [0.0, 0.04, 0.03]],
                      [[0.05, -0.04, 0.0], [0.05, 0.04, 0.0], [0.0, 0.04, 0.03]],
                      [[-0.05, -0.04, 0.0], [0.0, 0.04, 0.03], [-0.05, 0.04, 0.0]]])
    wedge += rng.uniform(-1e-3, 1e-3, wedge.shape)  # digits that round
    (folder / "wedge.stl").write_text(_ascii(wedge, "wedge"))
    plate = np.array([[[-0.06, -0.06, 0.0], [0.06, -0.06, 0.0], [0.06, 0.06, 0.0]],
                      [[-0.06, -0.06, 0.0], [0.06, 0.06, 0.0], [-0.06, 0.06, 0.0]]])
    solid = trimesh.Trimesh(plate.reshape(-1, 3), np.arange(6).reshape(2, 3), process=False)
    blob = trimesh.exchange.stl.export_stl(solid)  # a header of NUL bytes reads as ASCII
    (folder / "plate_binary.stl").write_bytes(b"binary plate".ljust(80) + blob[80:])
    square = np.array([[[-0.05, -0.05, 0.0], [0.05, -0.05, 0.0], [0.05, 0.05, 0.0]],
                       [[-0.05, -0.05, 0.0], [0.05, 0.05, 0.0], [-0.05, 0.05, 0.0]]])
    (folder / "square.stl").write_text(_ascii(square, "square"))
    tiles = [np.array([[x, y, 0.0], [x + 0.02, y, 0.0], [x, y + 0.02, 0.0]])
             for x in (-0.1, -0.06, 0.0, 0.06) for y in (-0.1, 0.0, 0.12)]
    tiles.insert(3, tiles[1] + 2e-7)  # a duplicate of facet 2 within the precision
    tiles.insert(5, np.array([[0.0, 0.0, 0.1], [0.0, 0.0, 0.1], [0.01, 0.0, 0.1]]))
    text = _ascii(np.array(tiles), "filters")
    (folder / "filters.stl").write_text(text)
    lines = [k for k, line in enumerate(text.splitlines(), start=1)
             if line.strip().startswith("facet")]
    (folder / "exclude.txt").write_text(f"{lines[7]}\n{lines[0]}\n{lines[9] + 1}\n{lines[11]}\n")


def main() -> None:
    if shutil.which("liggghts") is None:
        sys.exit("liggghts (3.8.0) must be on PATH")
    for name, (body, _) in DECKS.items():
        if sys.argv[1:] and name not in sys.argv[1:]:
            continue
        folder = OUT / name
        if folder.exists():
            shutil.rmtree(folder)
        folder.mkdir(parents=True)
        write_stls(folder)
        head = HEAD.replace("boundary f f f", "boundary s s m") if name == "shrink" else HEAD
        (folder / "in.deck").write_text(head + body)
        needed = {p.name for p in folder.iterdir()}
        keep = {f for f in needed if f.endswith((".stl", ".txt")) and f in body}
        for f in needed - keep - {"in.deck"}:
            (folder / f).unlink()
        with tempfile.TemporaryDirectory() as tmp:
            for f in folder.iterdir():
                shutil.copy(f, tmp)
            done = subprocess.run(["liggghts", "-in", "in.deck", "-log", "none"], cwd=tmp,
                                  capture_output=True, text=True)
            if done.returncode != 0 or "ERROR" in done.stdout:
                sys.exit(f"{name}: LIGGGHTS failed:\n{done.stdout[-2000:]}")
            if "thermo_style" in body:  # the thermo rows of the screen output
                rows = done.stdout.split("    Step")[1].split("Loop time")[0]
                (folder / "thermo.txt.gz").write_bytes(gzip.compress(
                    ("    Step" + rows).encode(), mtime=0))
            for f in sorted(Path(tmp).iterdir()):
                if f.name not in needed and f.name != "in.deck":
                    (folder / (f.name + ".gz")).write_bytes(gzip.compress(f.read_bytes(),
                                                                          mtime=0))
        print(name, sorted(p.name for p in folder.iterdir()))


if __name__ == "__main__":
    main()
