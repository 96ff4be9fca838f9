"""Regenerate LIGGGHTS 3.8.0's dump of ``tests/data/heap`` (the heap deck at a small size).

Run from the project root with ``liggghts`` (3.8.0) on PATH::

    python tests/make_heap.py

The deck is the validation deck of the angle of repose (``validation/heap.py``, :data:`DECK`,
rmu = 0.3, the first seed) made small by :func:`small_deck`: 40 spheres poured from an inlet
just above a floor disc of 3 cm, for 600 steps, with a dump of every sphere every 100 steps
(``%.17g``). ``tests/test_heap.py`` runs the same deck with ``epsd3 run`` and compares the dump
with the stored one (``heap.dump.gz``).
"""

from __future__ import annotations

import gzip
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = Path(__file__).parent / "data" / "heap"
DUMP = "heap.dump"
STEPS = 600

sys.path.insert(0, str(ROOT))  # the `validation` folder is not installed

from validation import heap  # noqa: E402

#: line of the validation deck -> its small version
SMALL = {
    "region floordisc cylinder z 0.0 0.0 0.12 -0.001 0.001 units box":
        "region floordisc cylinder z 0.0 0.0 0.03 -0.001 0.001 units box",
    "region inlet cylinder z 0.0 0.0 0.025 0.07 0.11 units box":
        "region inlet cylinder z 0.0 0.0 0.025 0.012 0.05 units box",
    "fix ins flow insert/rate/region seed ${seed} distributiontemplate pdd nparticles 400 &":
        "fix ins flow insert/rate/region seed ${seed} distributiontemplate pdd nparticles 40 &",
    "    particlerate 600 insert_every 500 overlapcheck yes all_in yes vel constant 0.0 0.0 -0.5 &":
        "    particlerate 6000 insert_every 100 overlapcheck yes all_in yes vel constant 0.0 0.0 "
        "-0.5 &",
    "run 36000": f"dump d all custom 100 {DUMP} id type radius x y z vx vy vz omegax omegay "
                 f"omegaz\ndump_modify d sort id format \"%d %d{' %.17g' * 10}\"\nrun {STEPS}",
}


def small_deck() -> str:
    """The validation deck at rmu = 0.3 (first seed) with the lines of :data:`SMALL` replaced."""
    text = heap.DECK.format(name="heap_small", rmu="0.3", seed=heap.SEEDS[0],
                            snapshot=heap.SNAPSHOT)
    lines = text.splitlines()
    for old, new in SMALL.items():
        if lines.count(old) != 1:
            raise ValueError(f"the heap deck no longer has the line {old!r}")
        lines[lines.index(old)] = new
    return "\n".join(lines) + "\n"


def main() -> None:
    binary = shutil.which("liggghts")
    if binary is None:
        sys.exit("liggghts is not on PATH")
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "in.heap_small").write_text(small_deck())
    with tempfile.TemporaryDirectory() as tmp:
        shutil.copy(OUT / "in.heap_small", tmp)
        done = subprocess.run([binary, "-in", "in.heap_small", "-echo", "none"], cwd=tmp,
                              capture_output=True, text=True, timeout=600)
        if done.returncode != 0 or "ERROR" in done.stdout:
            sys.exit(done.stdout[-3000:])
        data = (Path(tmp) / DUMP).read_bytes()
    (OUT / f"{DUMP}.gz").write_bytes(gzip.compress(data, mtime=0))
    print(f"wrote {OUT / 'in.heap_small'} and {OUT / DUMP}.gz")


if __name__ == "__main__":
    main()
