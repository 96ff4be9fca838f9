"""Regenerate LIGGGHTS 3.8.0's outputs of ``tests/data/regions`` (regions, by their users).

Run from the project root with ``liggghts`` (3.8.0) on PATH::

    python tests/make_regions.py

Two kinds of deck, written by :func:`decks` (epsd3's own; only the region line changes):

* ``create_*``: ``create_atoms 1 region R`` (``create_all_in_*``: with ``all_in D``) on a
  lattice whose points fall on the region's bounds (LIGGGHTS includes them), then ``group g
  region R2`` and ``set region R2 type 2`` with a second region of the same style; LIGGGHTS'
  dumps ``atoms.dump`` (id type x y z,
  ``%.17g``) and ``group.dump`` (the ids of g) are stored. ``tests/test_regions.py`` runs the
  deck with ``epsd3 run`` and compares the files byte for byte.
* ``insert_*``: ``fix insert/pack`` into region R with ``overlapcheck no`` (every candidate
  point is inserted), so the inserted positions are the region's own ``generate_random`` or
  ``generate_random_shrinkby_cut`` (``all_in yes``) points, drawn after
  ``reset_random(seed + 12)`` and ``volume_mc(ntry_mc, ...)``; ``insert.dump`` is stored and
  the test draws the same points from :mod:`epsd3.liggghts.regions`.

Each case folder holds the deck (``in.case``) and LIGGGHTS' dumps, gzip-compressed.
"""

from __future__ import annotations

import gzip
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

OUT = Path(__file__).parent / "data" / "regions"

HEAD = """atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region domain block -0.1 0.1 -0.1 0.1 -0.1 0.1 units box
create_box 2 domain
neighbor 0.002 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 1e7 1e7
fix m2 all property/global poissonsRatio peratomtype 0.3 0.3
fix m3 all property/global coefficientRestitution peratomtypepair 2 0.5 0.5 0.5 0.5
fix m4 all property/global coefficientFriction peratomtypepair 2 0.5 0.5 0.5 0.5
pair_style gran model hertz tangential history
pair_coeff * *
timestep 1e-5
"""

#: case -> (lattice line, region R, region R2): R takes the atoms, R2 groups and retypes them.
CREATE = {
    "block_in": ("lattice sc 0.01", "block -0.035 0.05 -0.02 0.03 -0.05 0.0",
                 "block -0.01 0.02 -0.1 0.0 0.0 0.1"),
    "block_out": ("lattice sc 0.01", "block -0.05 0.05 -0.05 0.06 -0.07 0.07 side out",
                  "block -0.1 0.0 -0.1 0.1 -0.1 0.1 side out"),
    "block_inf_edge": ("lattice sc 0.01", "block INF 0.0 EDGE 0.03 -0.05 INF",
                       "block EDGE EDGE -0.02 0.02 INF 0.04"),
    "block_lattice": ("lattice fcc 0.02 origin 0.1 0.2 0.3",
                      "block -2 1.5 -1 2 -3 0 units lattice",
                      "block -1 1 -1 1 -1 1 units lattice side out"),
    "cylinder_z_in": ("lattice sc 0.01", "cylinder z 0.0 0.0 0.05 -0.03 0.04",
                      "cylinder z 0.01 -0.02 0.03 -0.1 0.0"),
    "cylinder_z_out": ("lattice sc 0.01", "cylinder z 0.0 0.01 0.05 -0.05 0.05 side out",
                       "cylinder z 0.05 0.0 0.07 -0.08 0.08 side out"),
    "cylinder_x_lattice": ("lattice sc 0.01 spacing 1.0 1.5 2.0",
                           "cylinder x 0 0 4 -5 5 units lattice",
                           "cylinder x 1 1 2 INF EDGE units lattice"),
    "cylinder_y_inf": ("lattice bcc 0.02", "cylinder y 0.01 -0.01 0.04 INF 0.02",
                       "cylinder y 0.0 0.0 0.03 EDGE INF side out"),
    "sphere_in": ("lattice sc 0.01", "sphere 0.01 0 0 0.03", "sphere 0 0 0 0.025 side out"),
    "sphere_out_lattice": ("lattice sc 0.01 spacing 2.0 1.0 1.0",
                           "sphere 0 0 0 2 units lattice side out",
                           "sphere 1 1 1 1.5 units lattice"),
    "sphere_zero": ("lattice sc 0.01", "sphere 0 0 0 0", "sphere 0.01 0 0 0.01 side out"),
    "cone_z_in": ("lattice sc 0.01", "cone z 0 0 0.05 0.01 -0.05 0.05",
                  "cone z 0.01 0 0 0.04 -0.04 0.04"),
    "cone_x_out": ("lattice sc 0.01", "cone x 0 0 0.02 0.06 -0.06 0.04 side out",
                   "cone x 0 0.01 0.05 0.0 -0.05 0.05"),
    "cone_y_inf": ("lattice sc 0.01", "cone y 0 0 0.05 0.02 -0.05 INF",
                   "cone y 0.01 0.01 0.01 0.05 INF 0.0"),
    "cone_edge_lattice": ("lattice sc 0.01 spacing 1.0 2.0 3.0",
                          "cone z 0 0 5 1 EDGE 2 units lattice",
                          "cone x 0 0 2 4 EDGE INF units lattice side out"),
}
#: case -> (region R, all_in distance): ``create_atoms 1 region R all_in D`` on ``lattice sc
#: 0.01`` (``match_shrinkby_cut``: the surface tests of every style, distances equal to D
#: included), with R2 the half x <= 0 of the box.
ALL_IN = {
    "block": ("block -0.035 0.05 -0.02 0.03 -0.05 0.0", 0.01),
    "block_out": ("block -0.05 0.05 -0.05 0.06 -0.07 0.07 side out", 0.015),
    "cylinder": ("cylinder z 0.0 0.0 0.05 -0.03 0.04", 0.01),
    "cylinder_out": ("cylinder y 0.01 0.0 0.04 -0.06 0.05 side out", 0.02),
    "sphere": ("sphere 0.01 0 0 0.05", 0.02),
    "sphere_out": ("sphere 0 0.01 0 0.06 side out", 0.01),
    "cone": ("cone z 0 0 0.05 0.01 -0.05 0.05", 0.01),
    "cone_out": ("cone x 0 0 0.02 0.06 -0.06 0.04 side out", 0.015),
    # a radius 0 at one end: LIGGGHTS' surface_exterior meets 0/0 and finds no contact
    "cone_zero_out": ("cone z 0 0 0.06 0.0 -0.05 0.05 side out", 0.02),
}

CREATE_BODY = """region R {region}
create_atoms 1 region R{keywords}
region R2 {region2}
group g region R2
set region R2 type 2
set group all diameter 0.001 density 2500
dump d all custom 1 atoms.dump id type x y z
dump_modify d sort id format "%d %d %.17g %.17g %.17g"
dump d2 g custom 1 group.dump id
dump_modify d2 sort id
run 0
"""

#: case -> (region R, all_in, particle radius): 30 spheres inserted without overlap check.
INSERT = {
    "block": ("block -0.05 0.04 -0.03 0.03 -0.02 0.06", "no", 0.004),
    "block_all_in": ("block -0.05 0.04 -0.03 0.03 -0.02 0.06", "yes", 0.004),
    "block_seed": ("block -0.05 0.04 -0.03 0.03 -0.02 0.09 seed 67867967", "yes", 0.004),
    "cylinder": ("cylinder z 0.0 0.0 0.05 -0.03 0.04", "no", 0.004),
    "cylinder_all_in": ("cylinder x 0.01 0.0 0.03 -0.09 0.1", "yes", 0.006),
    "sphere": ("sphere 0.01 -0.02 0.0 0.05", "no", 0.004),
    "sphere_all_in": ("sphere 0.01 -0.02 0.0 0.05 seed 86028121", "yes", 0.01),
    "cone": ("cone z 0.0 0.0 0.06 0.01 -0.05 0.08", "no", 0.004),
    "cone_all_in": ("cone y 0.0 0.01 0.01 0.07 -0.06 0.06", "yes", 0.005),
}

INSERT_BODY = """region R {region}
{template}
fix pdd all particledistribution/discrete 32452843 1 pts 1.0
{insert}
fix integr all nve/sphere
dump d all custom 1 insert.dump id x y z
dump_modify d sort id format "%d %.17g %.17g %.17g"
run 1
"""


TEMPLATE = ("fix pts all particletemplate/sphere 15485863 atom_type 1 density constant 2500 "
            "radius constant {radius}")
INSERTION = ("fix ins all insert/pack seed 49979687 distributiontemplate pdd insert_every once "
             "overlapcheck no all_in {all_in} particles_in_region 30 region R ntry_mc 5000")


def decks() -> dict[str, str]:
    """Every case's input script."""
    out = {}
    for name, (lattice, region, region2) in CREATE.items():
        out[f"create_{name}"] = HEAD + lattice + "\n" + CREATE_BODY.format(
            region=region, region2=region2, keywords="")
    for name, (region, distance) in ALL_IN.items():
        out[f"create_all_in_{name}"] = HEAD + "lattice sc 0.01\n" + CREATE_BODY.format(
            region=region, region2="block -0.1 0.0 -0.1 0.1 -0.1 0.1",
            keywords=f" all_in {distance}")
    for name, (region, all_in, radius) in INSERT.items():
        out[f"insert_{name}"] = HEAD + INSERT_BODY.format(
            region=region, template=TEMPLATE.format(radius=radius),
            insert=INSERTION.format(all_in=all_in))
    return {name: f"# {name}: written by tests/make_regions.py\n" + text
            for name, text in out.items()}


def main() -> None:
    """Run every deck with LIGGGHTS and store the deck and its dumps."""
    if shutil.which("liggghts") is None:
        raise SystemExit("needs liggghts (3.8.0) on PATH")
    for name, text in decks().items():
        with tempfile.TemporaryDirectory() as tmp:
            work = Path(tmp)
            (work / "in.case").write_text(text)
            run = subprocess.run(["liggghts", "-in", "in.case"], cwd=work, capture_output=True,
                                 text=True, check=False)
            if run.returncode != 0 or "ERROR" in run.stdout:
                raise SystemExit(f"{name}: LIGGGHTS failed:\n{run.stdout[-2000:]}")
            folder = OUT / name
            if folder.exists():
                shutil.rmtree(folder)
            folder.mkdir(parents=True)
            (folder / "in.case").write_text(text)
            for dump in sorted(work.glob("*.dump")):
                (folder / f"{dump.name}.gz").write_bytes(
                    gzip.compress(dump.read_bytes(), mtime=0))
        print(f"{name}: stored", file=sys.stderr)


if __name__ == "__main__":
    main()
