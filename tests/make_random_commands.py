"""Regenerate the LIGGGHTS 3.8.0 dumps of ``tests/data/random_commands`` (issue 10).

Run from the project root with ``liggghts`` (3.8.0) on PATH::

    python tests/make_random_commands.py

Each case is a deck that draws random numbers at setup and ends with ``run 0`` and one dump
written with ``%.17g``:

- ``atoms``: ``set type/fraction``, ``delete_atoms region`` (compress yes), ``group``
  (compress no) and ``porosity``, ``displace_atoms move`` (lattice units), ``ramp``, ``rotate``
  and ``random``, ``create_atoms random`` into a region, ``delete_atoms overlap`` and an
  atom-style ``random()`` diameter; ``atom_modify sort 0 0.0`` keeps LIGGGHTS' local order
  at the run's setup, and the dump is *not* sorted, so its rows are that order;
- ``velocity``: ``velocity set`` from atom-style ``random()`` / ``normal()`` variables and an
  equal-style ``random()``, ``ramp`` (box and lattice units, ``sum yes``), ``zero linear``,
  ``zero angular``, and a ``||`` whose right side draws only for the atoms its left side does
  not decide;
- ``bed``: the setup of ``benchmarks/bed/in.make_bed`` (``set type/fraction``,
  ``displace_atoms random``; 9,522 atoms), with a dump and ``run 0`` instead of its run.

LIGGGHTS runs each in a scratch folder; the deck and its dump (gzip-compressed) are stored in
``<case>/``. ``tests/test_random_commands.py`` runs the same decks with ``epsd3 run`` and
compares the dumps byte for byte, on any machine.
"""

from __future__ import annotations

import gzip
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).parent
OUT = ROOT / "data" / "random_commands"
BED = ROOT.parent / "benchmarks" / "bed" / "in.make_bed"

_HEAD = """\
atom_style granular
atom_modify map array{sort}
boundary f f f
newton off
communicate single vel yes
units si
region domain block 0.0 0.1 0.0 0.1 0.0 0.1 units box
create_box 3 domain
neighbor 0.002 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 5e6 5e6 5e6
fix m2 all property/global poissonsRatio peratomtype 0.3 0.3 0.3
fix m3 all property/global coefficientRestitution peratomtypepair 3 0.5 0.5 0.5 0.5 0.5 0.5 \
0.5 0.5 0.5
fix m4 all property/global coefficientFriction peratomtypepair 3 0.5 0.5 0.5 0.5 0.5 0.5 0.5 \
0.5 0.5
pair_style gran model hertz tangential history
pair_coeff * *
timestep 1e-5
fix integr all nve/sphere
"""

ATOMS = _HEAD.format(sort=" sort 0 0.0") + """\
lattice sc 0.008 origin 0.5 0.5 0.5
region fill block 0.0 0.1 0.0 0.1 0.0 0.05 units box
create_atoms 1 region fill
set group all diameter 0.004 density 2500
set type 1 type/fraction 2 0.3 32452843
region lower block INF INF INF INF INF 0.012 units box
delete_atoms region lower
region corner block 0.05 0.1 0.05 0.1 INF INF units box
group corner region corner
delete_atoms group corner compress no
region hole block 0.02 0.06 0.02 0.06 0.02 0.04 units box
delete_atoms porosity hole 0.4 49979687
displace_atoms all move 0.1 0.0 -0.05 units lattice
displace_atoms all ramp x 0.0 0.001 z 0.01 0.05
displace_atoms all rotate 0.05 0.05 0.05 0.2 0.3 1.0 7.5
displace_atoms all random 0.0005 0.0004 0.0003 15485863 units box
region top block INF INF INF INF 0.06 0.1 units box
create_atoms 3 random 10007 86028121 top
set type 3 diameter 0.002 density 1000
group small type 3
delete_atoms overlap 0.0015 small all
variable dv atom 0.002+0.001*random(0,1,67867967)
group g2 type 2
set group g2 diameter v_dv
dump d all custom 1 atoms.dump id type radius mass x y z
dump_modify d format "%d %d %.17g %.17g %.17g %.17g %.17g"
run 0
"""

VELOCITY = _HEAD.format(sort="") + """\
lattice sc 0.01 origin 0.5 0.5 0.5
region fill block 0.0 0.1 0.0 0.1 0.0 0.04 units box
create_atoms 1 region fill
set group all diameter 0.004 density 2500
region half block INF 0.05 INF INF INF INF units box
group left region half
group right subtract all left
variable ux atom random(-0.5,0.5,32452867)
variable uy atom normal(0.0,0.2,32452867)
variable uz atom 0.1*z+random(0,1,15485867)*(x>0.03)
velocity left set v_ux v_uy v_uz
variable ve equal random(0.1,0.3,49979693)
velocity right set v_ve NULL -0.25 sum yes
velocity right ramp vy 0.0 0.3 x 0.05 0.1 sum yes units lattice
velocity right ramp vx -0.1 0.1 z 0.0 0.04
velocity right zero linear
velocity left zero angular
velocity all set NULL NULL 0.02 sum yes units lattice
variable sc atom 0.01*((x<0.03)||(random(0,1,32452867)>0.5))
velocity all set NULL v_sc NULL sum yes
dump d all custom 1 velocity.dump id type x y z vx vy vz
dump_modify d sort id format "%d %d %.17g %.17g %.17g %.17g %.17g %.17g"
run 0
"""


def bed_deck() -> str:
    """``benchmarks/bed/in.make_bed`` up to its run, then a dump of the setup and ``run 0``."""
    head = BED.read_text().split("\nrun 30000")[0]
    return head + ("\ndump d all custom 1 bed.dump id type radius mass x y z\n"
                   'dump_modify d sort id format "%d %d %.17g %.17g %.17g %.17g %.17g"\n'
                   "run 0\n")


#: case -> (deck, the dump it writes).
CASES = {"atoms": (ATOMS, "atoms.dump"), "velocity": (VELOCITY, "velocity.dump"),
         "bed": (bed_deck(), "bed.dump")}


def run_liggghts(case: str, folder: Path) -> str:
    """Run ``case`` with LIGGGHTS in ``folder``; the text of its dump."""
    deck, dump = CASES[case]
    (folder / f"in.{case}").write_text(deck)
    subprocess.run(["liggghts", "-in", f"in.{case}", "-log", "none", "-echo", "none"],
                   cwd=folder, check=True, capture_output=True, timeout=600)
    return (folder / dump).read_text()


def main() -> int:
    if shutil.which("liggghts") is None:
        print("liggghts (3.8.0) is not on PATH", file=sys.stderr)
        return 1
    for case, (deck, dump) in CASES.items():
        with tempfile.TemporaryDirectory() as tmp:
            text = run_liggghts(case, Path(tmp))
        out = OUT / case
        out.mkdir(parents=True, exist_ok=True)
        (out / f"in.{case}").write_text(deck)
        with gzip.open(out / f"{dump}.gz", "wt", compresslevel=9) as f:
            f.write(text)
        print(f"{case}: {len(text.splitlines())} lines")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
