"""Write the LIGGGHTS 3.8.0 references of ``tests/test_order.py`` (run from the project root).

``python tests/make_order_data.py`` needs ``liggghts`` on PATH. It writes, in
``tests/data/order/``:

- ``pile.data``: the exact initial state of the 400-sphere reference pile (``initial.csv`` of
  ``epsd3.testing.reference("pile_small_epsd3")``) as a ``read_data`` file, atoms in id order
  as ``create_atoms`` made them (so LIGGGHTS' local order starts as it did);
- ``in.pile_order``: the pile's deck started from that file, dumping every
  :data:`EVERY` steps up to :data:`STEPS`, sorted by id, with ``%.17g``;
- ``pile_order.npz``: LIGGGHTS' dumps of that deck as float64 arrays (``step``, and
  ``frames`` of shape (k, n, 16): id, x, y, z, vx, vy, vz, omegax.., fx.., tqx..);
- ``pile_local.dump`` and ``pile_unsorted.dump``: LIGGGHTS' ``dump local`` of ``compute
  pair/gran/local`` and a ``dump custom`` without ``sort``, of :func:`local_deck`: rows in
  LIGGGHTS' pair order and local atom order;
- ``bed_order.npz``: the same of the 9,513-sphere bed of ``benchmarks/bed`` after its 1000
  steps (:func:`bed_deck`: its deck with one dump at the last step).

The 338-sphere packing of issue 10 parted from LIGGGHTS at step 4134, at the first particle
with three contacts summed in another order; :data:`STEPS` is well past that.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from epsd3.testing.reference_case import reference

HERE = Path(__file__).parent
OUT = HERE / "data" / "order"
PILE = reference("pile_small_epsd3")
STEPS = 6000
EVERY = 1000
COLUMNS = ["id", "x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz", "fx", "fy",
           "fz", "tqx", "tqy", "tqz"]


def write_data(path: Path) -> None:
    """``pile.data`` from the pile's ``initial.csv`` (17 significant digits, id order)."""
    col = PILE.outputs["initial"].columns
    ini = np.stack(list(col.values()), axis=1)
    order = np.argsort(col["id"], kind="stable")
    lines = ["LIGGGHTS data file: the initial state of the 400-sphere reference pile", "",
             f"{ini.shape[0]} atoms", "1 atom types", "",
             "-0.005 0.04 xlo xhi", "-0.005 0.04 ylo yhi", "-0.005 0.2 zlo zhi", "",
             "Atoms", ""]
    for k in order:
        rho = col["mass"][k] / (4.0 * np.pi / 3.0 * col["radius"][k] ** 3)
        lines.append(f"{int(col['id'][k])} {int(col['type'][k])} "
                     f"{2.0 * col['radius'][k]:.17g} {round(rho, 6):.17g} "
                     f"{col['x'][k]:.17g} {col['y'][k]:.17g} {col['z'][k]:.17g}")
    path.write_text("\n".join(lines) + "\n")


#: The contact model of every wall of the decks.
WALL = "wall/gran model hertz tangential history rolling_friction epsd3 primitive type 1"

DECK = """# the 400-sphere reference pile from its exact initial state (tests/make_order_data.py)
atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
read_data pile.data
neighbor 0.001 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 5000000.0
fix m2 all property/global poissonsRatio peratomtype 0.3
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix m4 all property/global coefficientFriction peratomtypepair 1 0.5
fix m5 all property/global coefficientRollingFriction peratomtypepair 1 0.3
fix m6 all property/global coefficientRollingViscousDamping peratomtypepair 1 0.3
fix m7 all property/global rollingStiffness scalar 2.25
pair_style gran model hertz tangential history rolling_friction epsd3
pair_coeff * *
timestep 1e-05
fix gravi all gravity 9.81 vector 0.0 0.0 -1.0
fix wx0 all {wall} xplane 0.0
fix wx1 all {wall} xplane 0.035
fix wy0 all {wall} yplane 0.0
fix wy1 all {wall} yplane 0.035
fix wz0 all {wall} zplane 0.0
fix integr all nve/sphere
thermo 1000
dump d all custom {every} pile.dump {columns}
dump_modify d sort id format "%d{formats}"
run {steps}
"""


def deck_text(steps: int = STEPS, every: int = EVERY) -> str:
    """The deck, dumping every ``every`` steps for ``steps`` steps."""
    return DECK.format(every=every, steps=steps, columns=" ".join(COLUMNS), wall=WALL,
                       formats=" %.17g" * (len(COLUMNS) - 1))


def read_dump(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Steps and frames (k, n, columns) of a ``dump custom`` file of :data:`COLUMNS`."""
    steps, frames = [], []
    lines = path.read_text().splitlines()
    k = 0
    while k < len(lines):
        steps.append(int(lines[k + 1]))
        n = int(lines[k + 3])
        rows = [[float(w) for w in line.split()] for line in lines[k + 9:k + 9 + n]]
        frames.append(rows)
        k += 9 + n
    return np.array(steps, np.int64), np.array(frames)


LOCAL_STEPS = 4000


def local_deck() -> str:
    """The pile deck for :data:`LOCAL_STEPS` steps with the unsorted dumps, at its ends."""
    extra = (f"compute pl all pair/gran/local id force history\n"
             f"dump dl all local {LOCAL_STEPS} pile_local.dump c_pl[1] c_pl[2] c_pl[4] "
             f"c_pl[5] c_pl[6] c_pl[7] c_pl[8] c_pl[9]\n"
             f"dump_modify dl format \"%g %g{' %.17g' * 6}\"\n"
             f"dump dc all custom {LOCAL_STEPS} pile_unsorted.dump id x y z fx\n"
             f"dump_modify dc format \"%d{' %.17g' * 4}\"\n")
    text = deck_text(steps=LOCAL_STEPS, every=LOCAL_STEPS)
    return text.replace(f"run {LOCAL_STEPS}", extra + f"run {LOCAL_STEPS}")


BED = HERE.parent / "benchmarks" / "bed"
BED_STEPS = 1000


def bed_deck() -> str:
    """``benchmarks/bed/in.bench_bed`` with a dump of :data:`COLUMNS` at its last step."""
    text = (BED / "in.bench_bed").read_text()
    dump = (f"dump d all custom {BED_STEPS} bed.dump {' '.join(COLUMNS)}\n"
            f"dump_modify d sort id format \"%d{' %.17g' * (len(COLUMNS) - 1)}\"\n")
    return text.replace(f"run {BED_STEPS}", dump + f"run {BED_STEPS}")


def _liggghts(exe: str, deck: str, name: str, files: list[Path], dump: str,
              keep: tuple[str, ...] = ()) -> tuple[np.ndarray, np.ndarray]:
    """Run ``deck`` in a scratch folder; read ``dump``, copy the files ``keep`` to OUT."""
    with tempfile.TemporaryDirectory() as tmp:
        for f in files:
            shutil.copy(f, tmp)
        (Path(tmp) / name).write_text(deck)
        subprocess.run([exe, "-in", name, "-log", "none"], cwd=tmp, check=True,
                       capture_output=True)
        for k in keep:
            shutil.copy(Path(tmp) / k, OUT / k)
        return read_dump(Path(tmp) / dump)


def main() -> int:
    exe = shutil.which("liggghts")
    if exe is None:
        print("liggghts is not on PATH", file=sys.stderr)
        return 1
    OUT.mkdir(parents=True, exist_ok=True)
    write_data(OUT / "pile.data")
    (OUT / "in.pile_order").write_text(deck_text())
    step, frames = _liggghts(exe, deck_text(), "in.pile_order", [OUT / "pile.data"],
                             "pile.dump")
    np.savez_compressed(OUT / "pile_order.npz", step=step, frames=frames)
    print(f"wrote {OUT / 'pile_order.npz'}: steps {step.tolist()}")
    _liggghts(exe, local_deck(), "in.pile_local", [OUT / "pile.data"], "pile.dump",
              ("pile_local.dump", "pile_unsorted.dump"))
    print(f"wrote {OUT / 'pile_local.dump'} and {OUT / 'pile_unsorted.dump'}")
    step, frames = _liggghts(exe, bed_deck(), "in.bench_bed", [BED / "bed10k.data"],
                             "bed.dump")
    keep = step == BED_STEPS
    np.savez_compressed(OUT / "bed_order.npz", step=step[keep], frames=frames[keep])
    print(f"wrote {OUT / 'bed_order.npz'}: step {BED_STEPS}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
