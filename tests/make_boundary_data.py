"""Write the LIGGGHTS 3.8.0 references of ``tests/test_boundaries.py`` (run from the root).

``python tests/make_boundary_data.py`` needs ``liggghts`` on PATH. It writes, in
``tests/data/boundaries/``, LIGGGHTS' dumps as float64 arrays (``step``, ``frames`` of shape
(k, n, columns)) and, for the shrink-wrapped piles, the box of each frame (``boxes``, (k, 3, 2),
from the ``BOX BOUNDS`` lines):

- ``shear_cell.npz``: :data:`SHEAR_DECK`, 64 spheres on a lattice in a box periodic in x
  and y, on a floor, under a lid moving in x (``shear``), :data:`SHEAR_STEPS` steps; the
  dump has the image flags and the unwrapped positions;
- ``shear_local.dump`` and ``shear_unsorted.dump``: :func:`shear_local_deck`'s ``dump local``
  of ``compute pair/gran/local`` (contacts across the boundary reported once, positions
  remapped into the box, the images' velocities of the half step) and an unsorted
  ``dump custom``, as LIGGGHTS writes them;
- ``pile_sss.npz`` and ``pile_mmm.npz``: the 400-sphere pile of ``tests/make_order_data.py``
  with ``boundary s s s`` and ``m m m`` (the box shrink-wrapped at every neighbor build,
  which moves the neighbor and sort bins), :data:`PILE_STEPS` steps.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from epsd3.liggghts import dump_read
from make_order_data import COLUMNS, WALL, deck_text, read_dump
from make_order_data import OUT as ORDER

OUT = Path(__file__).parent / "data" / "boundaries"
SHEAR_STEPS = 6000
SHEAR_EVERY = 500
PILE_STEPS = 6000
PILE_EVERY = 3000
SHEAR_COLUMNS = [*COLUMNS, "ix", "iy", "iz", "xu", "yu"]
SHEAR_FORMAT = " ".join("%d" if c in ("id", "ix", "iy", "iz") else "%.17g"
                        for c in SHEAR_COLUMNS)
SHEAR_TITLE = "# a periodic shear cell: x and y periodic, a floor and a lid moving in x (shear)"

SHEAR_DECK = f"""{SHEAR_TITLE}
atom_style granular
atom_modify map array
boundary p p f
newton off
communicate single vel yes
units si
region box block 0.0 0.0196 0.0 0.0196 0.0 0.03 units box
create_box 1 box
neighbor 0.0005 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 5.0e6
fix m2 all property/global poissonsRatio peratomtype 0.3
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix m4 all property/global coefficientFriction peratomtypepair 1 0.5
fix m5 all property/global coefficientRollingFriction peratomtypepair 1 0.2
fix m6 all property/global coefficientRollingViscousDamping peratomtypepair 1 0.3
fix m7 all property/global rollingStiffness scalar 2.25
pair_style gran model hertz tangential history rolling_friction epsd3
pair_coeff * *
timestep 1e-05
fix grav all gravity 9.81 vector 0.0 0.0 -1.0
fix floor all {WALL} zplane 0.0
fix lid all {WALL} zplane 0.0201 shear x 0.1
lattice sc 0.0049 origin 0.5 0.5 0.6
region fill block 0.0 0.0196 0.0 0.0196 0.0 0.018 units box
create_atoms 1 region fill
region small block 0.0 0.0098 0.0 0.0196 0.0 0.03 units box
set group all diameter 0.005 density 2500
set region small diameter 0.0048
fix move all nve/sphere
thermo 1000
dump d all custom {SHEAR_EVERY} shear.dump {" ".join(SHEAR_COLUMNS)}
dump_modify d sort id format "{SHEAR_FORMAT}"
run {SHEAR_STEPS}
"""


LOCAL_STEPS = 3000


def shear_local_deck() -> str:
    """The shear cell for :data:`LOCAL_STEPS` steps with the contact and unsorted dumps."""
    cols = " ".join(f"c_pl[{k}]" for k in range(1, 19))
    form = " ".join(["%.17g"] * 6 + ["%g"] * 3 + ["%.17g"] * 9)
    extra = (f"compute pl all pair/gran/local pos id force history\n"
             f"dump dl all local 1500 shear_local.dump {cols}\n"
             f"dump_modify dl format \"{form}\"\n"
             f"dump du all custom 1500 shear_unsorted.dump id x y z ix iy iz\n")
    return SHEAR_DECK.replace(f"run {SHEAR_STEPS}", extra + f"run {LOCAL_STEPS}")


def pile_deck(boundary: str) -> str:
    """The pile deck with ``boundary`` (e.g. ``"s s s"``) for :data:`PILE_STEPS` steps."""
    text = deck_text(steps=PILE_STEPS, every=PILE_EVERY)
    return text.replace("boundary f f f", f"boundary {boundary}")


def read_boxes(path: Path) -> np.ndarray:
    """The box (k, 3, 2) of each frame of a dump file, from its ``BOX BOUNDS`` lines."""
    return np.array([f.box for f in dump_read.read_dump(path)])


def run_liggghts(exe: str, deck: str, files: tuple[Path, ...], dump: str,
                 keep: tuple[str, ...] = ()) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """LIGGGHTS' dump ``dump`` of ``deck`` run in a scratch folder with ``files``: steps,
    frames and boxes; the files ``keep`` are copied to :data:`OUT`."""
    with tempfile.TemporaryDirectory() as tmp:
        for f in files:
            shutil.copy(f, tmp)
        (Path(tmp) / "in.deck").write_text(deck)
        subprocess.run([exe, "-in", "in.deck", "-log", "none"], cwd=tmp, check=True,
                       capture_output=True)
        for k in keep:
            shutil.copy(Path(tmp) / k, OUT / k)
        return (*read_dump(Path(tmp) / dump), read_boxes(Path(tmp) / dump))


def main() -> int:
    exe = shutil.which("liggghts")
    if exe is None:
        print("liggghts is not on PATH", file=sys.stderr)
        return 1
    OUT.mkdir(parents=True, exist_ok=True)
    step, frames, _ = run_liggghts(exe, SHEAR_DECK, (), "shear.dump")
    np.savez_compressed(OUT / "shear_cell.npz", step=step, frames=frames)
    run_liggghts(exe, shear_local_deck(), (), "shear.dump",
                 ("shear_local.dump", "shear_unsorted.dump"))
    for letters in ("s s s", "m m m"):
        step, frames, boxes = run_liggghts(exe, pile_deck(letters), (ORDER / "pile.data",),
                                           "pile.dump")
        name = f"pile_{letters.replace(' ', '')}.npz"
        np.savez_compressed(OUT / name, step=step, frames=frames, boxes=boxes)
    print(f"wrote {sorted(p.name for p in OUT.iterdir())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
