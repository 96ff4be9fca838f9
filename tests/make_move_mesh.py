"""Regenerate the LIGGGHTS 3.8.0 runs of the moving-mesh decks in ``tests/data/move_mesh``.

Run from the project root with ``liggghts`` (3.8.0) on PATH::

    python tests/make_move_mesh.py

Each deck (:data:`DECKS`: its ``fix move/mesh`` lines and what it shows) is written for epsd3
after reading LIGGGHTS' ``movingMeshGran`` tutorial (not copied): the material of spec T1
(Hertz, history, rolling friction epsd3), a square plane mesh (``plane.stl``, two triangles,
written by :mod:`mesh_stl`) as ``fix mesh/surface`` under ``fix wall/gran ... mesh``, moved by
the deck's movers, and two spheres on it: sphere 1 integrated (it rolls, slides and is carried),
sphere 2 held in place (not integrated), so that its force at every step reads the mesh's
position and velocity under it. Two runs of 2,500 steps, so the second run's setup is LIGGGHTS'
too. The deck, the STL file and LIGGGHTS' dump (``dump custom`` every 10 steps, sorted by id,
17 digits; two decks also dump the mesh, ``dump mesh/vtk``) are stored beside each other;
``tests/test_move_mesh.py`` runs the decks with ``epsd3 run`` and compares. A last deck
(:data:`CHECK`) prints ``fix check/timestep/gran``'s fractions with the turning mesh.
"""

from __future__ import annotations

import gzip
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from mesh_stl import plane, write_stl

ROOT = Path(__file__).parent
OUT = ROOT / "data" / "move_mesh"

#: deck -> (its fix move/mesh lines, what it shows).
DECKS: dict[str, tuple[str, str]] = {
    "rotate": ("fix mv all move/mesh mesh cad rotate origin 0. 0. 0. axis 0. 0. 1. period 0.5",
               "spec T11: the plane turning about z, wall velocity Omega x r from step 1"),
    "linear": ("fix mv all move/mesh mesh cad linear 0.05 0.02 0.",
               "the plane sliding in its own plane under both spheres"),
    "elevator": ("fix mv all move/mesh mesh cad linear 0. 0. 0.02",
                 "the plane rising into the held sphere, lifting the other: the mesh "
                 "triggers neighbor builds (half the skin 0.00025 m every 12.5 ms)"),
    "wiggle": ("fix mv all move/mesh mesh cad wiggle amplitude 0.0005 0.001 0.0002 "
               "period 0.01", "the plane shaking in x, y and z (the sphere bounces)"),
    "riggle": ("fix mv all move/mesh mesh cad riggle origin 0. 0. 0. axis 1. 0.5 0. "
               "period 0.02 amplitude 2.", "the plane tilting to and fro about an axis "
               "that is not a unit vector"),
    "variable": ("variable vx equal 0.02*sin(step*0.003)\nvariable vy equal 0.01\n"
                 "variable vz equal 0.0\nvariable w equal 4.0*cos(step*0.002)\n"
                 "fix mv1 all move/mesh mesh cad linear/variable v_vx v_vy v_vz\n"
                 "fix mv2 all move/mesh mesh cad rotate/variable origin 0.01 0. 0. "
                 "axis 0. 0. 1. omega v_w",
                 "linear/variable and rotate/variable stacked (the rotation's origin "
                 "carried by the translation)"),
    "stack": ("fix mv1 all move/mesh mesh cad linear 0.02 0.01 0.\n"
              "fix mv2 all move/mesh mesh cad rotate origin 0. 0. 0. axis 0. 0. 1. period 1.",
              "two movers on one mesh (movingMeshGran's pattern): the rotation about the "
              "moving origin, the node velocities added"),
    "replace": ("fix mv1 all move/mesh mesh cad linear 0.02 0.01 0.\n"
                "fix mv2 all move/mesh mesh cad rotate origin 0. 0. 0. axis 0. 0. 1. period 1.",
                "the last mover given again with its ID between the runs, as a wiggle: the old "
                "one is deleted, the new one registered last with its own time from 0"),
}

#: Commands between the two runs of a deck.
BETWEEN = {"replace": "fix mv2 all move/mesh mesh cad wiggle amplitude 0.0005 0.001 0. "
                      "period 0.01\n"}

#: Decks that also dump the mesh (``dump mesh/vtk`` every 500 steps with the node velocities;
#: LIGGGHTS writes the points as floats, the velocities with 11 digits).
MESH_DUMP = ("rotate", "stack")

#: The neighbor skin of each deck (m).
SKIN = {"elevator": 0.0005}

_DECK = """\
# {what}
atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region domain block -0.5 0.5 -0.5 0.5 -0.1 0.5 units box
create_box 1 domain
neighbor {skin} bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 1.e7
fix m2 all property/global poissonsRatio peratomtype 0.3
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix m4 all property/global coefficientFriction peratomtypepair 1 0.5
fix m5 all property/global coefficientRollingFriction peratomtypepair 1 0.1
fix m6 all property/global coefficientRollingViscousDamping peratomtypepair 1 0.3
fix m7 all property/global rollingStiffness scalar 2.25
pair_style gran model hertz tangential history rolling_friction epsd3
pair_coeff * *
timestep 1e-5
fix gravi all gravity 9.81 vector 0.0 0.0 -1.0
fix cad all mesh/surface file plane.stl type 1
fix zwall all wall/gran model hertz tangential history rolling_friction epsd3 &
    mesh n_meshes 1 meshes cad
{moves}
create_atoms 1 single 0.05 0.02 0.00999 units box
create_atoms 1 single -0.08 -0.06 0.00998 units box
set atom 1 diameter 0.02 density 2500 vx 0.05 vy 0.01 omegax 1.0 omegay 2.0 omegaz 3.0
set atom 2 diameter 0.02 density 2500
group mobile id 1
fix integr mobile nve/sphere
{mesh_dump}dump d all custom 10 dump.traj id x y z vx vy vz omegax omegay omegaz fx fy fz &
    tqx tqy tqz
dump_modify d sort id format "%d{fmt}"
run 2500
{between}run 2500
"""


#: The ``rotate`` deck's first 200 steps with ``fix check/timestep/gran`` printing its three
#: fractions every 50 steps (``%.15g``, as ``fix print`` substitutes them) to ``ts.txt``.
CHECK = "check"
_CHECK_LINES = """fix ts all check/timestep/gran 1 0.01 0.01 warn no
variable f1 equal f_ts[1]
variable f2 equal f_ts[2]
variable f3 equal f_ts[3]
fix pr all print 50 "${f1} ${f2} ${f3}" file ts.txt screen no title none
"""


def deck_text(name: str) -> str:
    """The deck ``name`` of :data:`DECKS`."""
    if name == CHECK:
        text = deck_text("rotate").replace("# spec T11", "# fix check/timestep/gran reads the "
                                           "mesh speed; spec T11", 1)
        text = text.replace("dump dm all mesh/vtk 500 mesh*.vtk vel id\n", "")
        return text.replace("run 2500\nrun 2500\n", _CHECK_LINES + "run 200\n")
    moves, what = DECKS[name]
    return _DECK.format(what=what, moves=moves, skin=SKIN.get(name, 0.002),
                        fmt=" %.17g" * 15, between=BETWEEN.get(name, ""),
                        mesh_dump="dump dm all mesh/vtk 500 mesh*.vtk vel id\n"
                        if name in MESH_DUMP else "")


def write_inputs(folder: Path, name: str) -> None:
    """The deck and its ``plane.stl`` in ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "in.deck").write_text(deck_text(name))
    write_stl(folder / "plane.stl", plane(0.2))


def stored(name: str) -> str:
    """LIGGGHTS' dump of deck ``name``, as text."""
    return gzip.decompress((OUT / name / "dump.traj.gz").read_bytes()).decode()


def main() -> int:
    liggghts = shutil.which("liggghts")
    if liggghts is None:
        print("liggghts (3.8.0) is not on PATH", file=sys.stderr)
        return 1
    for name in [*DECKS, CHECK]:
        write_inputs(OUT / name, name)
        with tempfile.TemporaryDirectory() as tmp:
            work = Path(tmp)
            write_inputs(work, name)
            subprocess.run([liggghts, "-in", "in.deck"], cwd=work, check=True,
                           capture_output=True)
            (OUT / name / "dump.traj.gz").write_bytes(
                gzip.compress((work / "dump.traj").read_bytes(), mtime=0))
            if name == CHECK:
                shutil.copy(work / "ts.txt", OUT / name / "ts.txt")
            for vtk in work.glob("mesh*.vtk"):
                shutil.copy(vtk, OUT / name / vtk.name)
        print(f"{name}: written")
    return 0


if __name__ == "__main__":
    sys.exit(main())
