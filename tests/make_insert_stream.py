"""Write the insert/stream decks and faces of ``tests/data/insert_stream`` and LIGGGHTS' runs.

Run from the project root with ``liggghts`` (3.8.0) on PATH::

    python tests/make_insert_stream.py

Each ``tests/data/insert_stream/<name>/`` gets ``in.deck`` (:data:`DECKS`, written for epsd3
after reading the public insert/stream tutorials, not copied) and ``face.stl``, the insertion
face (:data:`FACES`: a square of two triangles, the same square tilted, a planar face of ten
triangles of different areas), written here in ASCII with 17 digits. LIGGGHTS runs the deck
in a scratch folder; its dump (``dump custom`` sorted by id, 17 digits, every 50 steps, so
at each insertion step) and the insertion lines of its log are stored gzip-compressed beside
the deck, for ``tests/test_insert_stream.py``.
"""

from __future__ import annotations

import gzip
import itertools
import math
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from make_insertion import log_lines

ROOT = Path(__file__).parent
OUT = ROOT / "data" / "insert_stream"


def _square(z: float, half: float) -> np.ndarray:
    """Two triangles of a horizontal square of side ``2 half`` at height ``z`` (m)."""
    a, b, c, d = (-half, -half, z), (half, -half, z), (half, half, z), (-half, half, z)
    return np.array([[a, b, c], [a, c, d]], np.float64)


def _tilted(z: float, half: float, degrees: float) -> np.ndarray:
    """The square of :func:`_square` turned by ``degrees`` about the x axis."""
    t = math.radians(degrees)
    nodes = _square(0.0, half)
    y = nodes[..., 1].copy()
    nodes[..., 1] = y * math.cos(t)
    nodes[..., 2] = z + y * math.sin(t)
    return nodes


def _strips(z: float) -> np.ndarray:
    """A horizontal rectangle cut into five strips of different widths, each in two
    triangles (ten areas; every other strip's triangles listed in the other node order)."""
    xs = [-0.016, -0.011, -0.002, 0.001, 0.009, 0.016]
    lo, hi = -0.012, 0.014
    tris = []
    for k, (x0, x1) in enumerate(itertools.pairwise(xs)):
        a, b, c, d = (x0, lo, z), (x1, lo, z), (x1, hi, z), (x0, hi, z)
        pair = [[a, b, c], [a, c, d]] if k % 2 == 0 else [[a, c, b], [c, a, d]]
        tris += pair
    return np.array(tris, np.float64)


#: face name -> nodes (ntri, 3, 3) in m.
FACES = {"square": _square(0.07, 0.015), "tilted": _tilted(0.065, 0.01, 25.0),
         "strips": _strips(0.07)}

_HEAD = (
    "atom_style granular\n"
    "atom_modify map array\n"
    "boundary f f f\n"
    "newton off\n"
    "communicate single vel yes\n"
    "units si\n"
    "region box block -0.02 0.02 -0.02 0.02 0.0 0.09 units box\n"
    "create_box 2 box\n"
    "neighbor 0.001 bin\n"
    "neigh_modify delay 0\n"
    "fix mY all property/global youngsModulus peratomtype 5.0e6 5.0e6\n"
    "fix mNu all property/global poissonsRatio peratomtype 0.3 0.3\n"
    "fix mE all property/global coefficientRestitution peratomtypepair 2 0.5 0.5 0.5"
    " 0.5\n"
    "fix mMu all property/global coefficientFriction peratomtypepair 2 0.5 0.5 0.5 0.5\n"
    "fix mRf all property/global coefficientRollingFriction peratomtypepair 2 0.1"
    " 0.1 0.1 0.1\n"
    "fix mRd all property/global coefficientRollingViscousDamping peratomtypepair 2"
    " 0.3 0.3 0.3 0.3\n"
    "fix mK all property/global rollingStiffness scalar 2.25\n"
    "pair_style gran model hertz tangential history rolling_friction epsd3\n"
    "pair_coeff * *\n"
    "timestep 2e-05\n"
    "fix grav all gravity 9.81 vector 0.0 0.0 -1.0\n"
)
_WALLS = (
    "fix floor all wall/gran model hertz tangential history rolling_friction epsd3"
    " primitive &\n"
    "    type 1 zplane 0.0\n"
    "fix xlo all wall/gran model hertz tangential history rolling_friction epsd3"
    " primitive type &\n"
    "    1 xplane -0.02\n"
    "fix xhi all wall/gran model hertz tangential history rolling_friction epsd3"
    " primitive type &\n"
    "    1 xplane 0.02\n"
    "fix ylo all wall/gran model hertz tangential history rolling_friction epsd3"
    " primitive type &\n"
    "    1 yplane -0.02\n"
    "fix yhi all wall/gran model hertz tangential history rolling_friction epsd3"
    " primitive type &\n"
    "    1 yplane 0.02\n"
)
_TEMPLATES = (
    "fix small all particletemplate/sphere 15485863 atom_type 1 density constant"
    " 2500 radius &\n"
    "    constant 0.0015\n"
    "fix large all particletemplate/sphere 15485867 atom_type 2 density constant"
    " 1500 radius &\n"
    "    constant 0.0025\n"
    "fix mix all particledistribution/discrete 32452843 2 small 0.4 large 0.6\n"
    "fix face all {mesh} file face.stl type 1\n"
)
_TAIL = (
    "fix integr all nve/sphere\n"
    "dump d all custom 50 dump.traj id type radius mass x y z vx vy vz omegax omegay"
    " omegaz fx &\n"
    "    fy fz\n"
    'dump_modify d sort id format "%d %d %.17g %.17g %.17g %.17g %.17g %.17g %.17g'
    ' %.17g %.17g %.17g %.17g %.17g %.17g %.17g"\n'
    "thermo_style custom step atoms ke\n"
    "{lost}"
    "thermo 1000\n"
    "run {steps}\n"
)

#: deck -> (what it shows, face, floor and side walls (without: ``thermo_modify lost
#: ignore``), the insertion, steps);
#: the face is a ``fix mesh/surface`` but in :data:`PLANAR`.
DECKS = {
    "square": ("a square face of two triangles over a floor: nparticles, particlerate, vel "
               "constant straight down, extrude_length (insert_every 750), overlapcheck yes",
               "square", True,
               "fix ins all insert/stream seed 32452867 distributiontemplate mix nparticles "
               "120 particlerate 3000 start 100 vel constant 0.0 0.0 -0.8 overlapcheck yes "
               "insertion_face face extrude_length 0.012", 6500),
    "tilted": ("a tilted square, no walls (the spheres leave through the floor: lost "
               "ignore): vel uniform with a tangential part (v_normal is its projection), "
               "mass and massrate, insert_every and duration, omega, random_distribute "
               "uncorrelated",
               "tilted", False,
               "fix ins all insert/stream seed 32452867 distributiontemplate mix mass 0.004 "
               "massrate 0.05 insert_every 800 start 50 vel uniform 0.05 0.0 -0.7 0.02 0.02 "
               "0.05 omega constant 0.0 3.0 0.0 random_distribute uncorrelated "
               "insertion_face face duration 600", 6000),
    "strips": ("a planar face of ten triangles of different areas over a floor: vel "
               "gaussian, overlapcheck no, parallel yes, orientation random, ntry_mc",
               "strips", True,
               "fix ins all insert/stream seed 32452867 distributiontemplate mix nparticles "
               "60 particlerate 800 start 100 vel gaussian 0.0 0.0 -1.0 0.05 0.05 0.1 "
               "overlapcheck no orientation random insertion_face face extrude_length 0.02 "
               "parallel yes ntry_mc 20000", 6000),
    "planar": ("all_in yes through a fix mesh/surface/planar (points kept a radius off the "
               "face's edges) of ten triangles over a floor, vel constant with a tangential "
               "part, maxattempt",
               "strips", True,
               "fix ins all insert/stream seed 32452867 distributiontemplate mix nparticles "
               "100 particlerate 2000 start 100 maxattempt 80 vel constant 0.1 0.05 -0.9 "
               "all_in yes insertion_face face extrude_length 0.018", 6000),
}
#: The decks whose face is a ``fix mesh/surface/planar``.
PLANAR = ("planar",)


def write_stl(path: Path, nodes: np.ndarray) -> None:
    """An ASCII STL of triangles (ntri, 3, 3), 17 significant digits (normals left 0)."""
    lines = ["solid face"]
    for tri in nodes:
        lines += ["  facet normal 0 0 0", "    outer loop"]
        lines += [f"      vertex {x!r} {y!r} {z!r}" for x, y, z in tri.tolist()]
        lines += ["    endloop", "  endfacet"]
    path.write_text("\n".join([*lines, "endsolid face"]) + "\n")


def deck(name: str) -> str:
    """The deck text of ``name``."""
    what, _, walls, insert, steps = DECKS[name]
    mesh = "mesh/surface/planar" if name in PLANAR else "mesh/surface"
    words = insert.split()
    body = ""
    line = "fix"
    for w in words[1:]:  # wrap the insertion command as the other lines are wrapped
        if len(line) + len(w) + 3 > 90:
            body += line + " &\n"
            line = "   "
        line += " " + w
    body += line + "\n"
    lost = "" if walls else "thermo_modify lost ignore\n"
    return (f"# {what}\n" + _HEAD + (_WALLS if walls else "")
            + _TEMPLATES.format(mesh=mesh) + body + _TAIL.format(steps=steps, lost=lost))


def write_inputs() -> None:
    """Write every deck and face (they are stored; this keeps them reproducible)."""
    for name, (_, face, *_rest) in DECKS.items():
        folder = OUT / name
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "in.deck").write_text(deck(name))
        write_stl(folder / "face.stl", FACES[face])


def main() -> int:
    liggghts = shutil.which("liggghts")
    if liggghts is None:
        print("liggghts is not on PATH (apt-get install liggghts)", file=sys.stderr)
        return 1
    write_inputs()
    for name in DECKS:
        folder = OUT / name
        with tempfile.TemporaryDirectory() as tmp:
            for file in ("in.deck", "face.stl"):
                shutil.copy(folder / file, tmp)
            done = subprocess.run([liggghts, "-in", "in.deck", "-log", "log.liggghts"],
                                  cwd=tmp, capture_output=True, text=True, timeout=900)
            if done.returncode != 0 or "ERROR" in done.stdout:
                print(done.stdout[-2000:], file=sys.stderr)
                return 1
            data = (Path(tmp) / "dump.traj").read_bytes()
            (folder / "dump.traj.gz").write_bytes(gzip.compress(data, mtime=0))
            info = log_lines((Path(tmp) / "log.liggghts").read_text())
            (folder / "log.info.gz").write_bytes(gzip.compress(info.encode(), mtime=0))
        print(f"{name}: stored dump.traj, log.info")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
