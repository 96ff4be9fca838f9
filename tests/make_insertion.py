"""Regenerate the LIGGGHTS 3.8.0 runs of the insertion decks in ``tests/data/insertion``.

Run from the project root with ``liggghts`` (3.8.0) on PATH::

    python tests/make_insertion.py

Each ``tests/data/insertion/<name>/in.deck`` inserts spheres as LIGGGHTS' public tutorials do
(written for epsd3 after reading them, not copied): ``fix particletemplate/sphere``, ``fix
particledistribution/discrete`` and ``fix insert/pack`` or ``insert/rate/region``, over plane
walls, then a run of several thousand steps (:data:`DECKS` says what each one shows).
LIGGGHTS runs it in a scratch folder; its dumps (``dump custom`` sorted by id, 17 digits, at
the insertion steps among others) and the insertion lines of its log (``INFO`` and warnings)
are stored gzip-compressed beside the deck. ``tests/test_insertion.py`` runs the same decks with
``epsd3 run`` and compares with them, on any machine.
"""

from __future__ import annotations

import gzip
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from epsd3.liggghts.dump_read import read_dump_text

ROOT = Path(__file__).parent
OUT = ROOT / "data" / "insertion"

#: deck -> what it shows.
DECKS = {
    "box": "insert/pack once into a box region: two templates (radius, density, type), "
           "mass fractions, volumefraction_region, all_in, vel uniform, five plane walls",
    "cylinder": "insert/pack once into a cylinder region: particledistribution/discrete/"
                "numberbased, mass_in_region, vel gaussian, orientation random",
    "heap": "a heap on a floor: insert/pack into a column (particles_in_region, vel "
            "constant, groups: the fix's and an additional_group), run 1, unfix, run N upto",
    "every": "insertion every N steps: insert/rate/region (particlerate, nparticles, "
             "random_distribute uncorrelated) and insert/pack refilling a region (start, "
             "overlapcheck no)",
}


def log_lines(log: str) -> str:
    """The lines of a LIGGGHTS log that epsd3 writes too: the insertion ``INFO`` lines and
    the insertion warnings (without LIGGGHTS' ``(source:line)`` tail)."""
    keep = []
    lines = log.splitlines()
    for k, line in enumerate(lines):
        info = line.startswith(("INFO: Particle insertion", " - a total of"))
        if info or (line.startswith("      ") and k and lines[k - 1].startswith("INFO: P")):
            keep.append(line)
        elif line.startswith("WARNING: ") and "insertion" in line:
            keep.append(re.sub(r" \([^()]*:\d+\)$", "", line))
    return "\n".join(keep) + "\n"


def parse_dump(text: str) -> dict[int, np.ndarray]:
    """Step -> rows (n, columns) of a LIGGGHTS ``dump custom`` text."""
    return {f.step: f.table() for f in read_dump_text(text)}


def stored(name: str, file: str) -> str:
    """The text of a stored LIGGGHTS output of deck ``name`` (``dump.traj``, ``log.info``)."""
    return gzip.decompress((OUT / name / f"{file}.gz").read_bytes()).decode()


def main() -> int:
    liggghts = shutil.which("liggghts")
    if liggghts is None:
        print("liggghts is not on PATH (apt-get install liggghts)", file=sys.stderr)
        return 1
    for name in DECKS:
        folder = OUT / name
        with tempfile.TemporaryDirectory() as tmp:
            shutil.copy(folder / "in.deck", tmp)
            done = subprocess.run([liggghts, "-in", "in.deck", "-log", "log.liggghts"],
                                  cwd=tmp, capture_output=True, text=True, timeout=600)
            if done.returncode != 0 or "ERROR" in done.stdout:
                print(done.stdout[-2000:], file=sys.stderr)
                return 1
            dumps = sorted(p.name for p in Path(tmp).glob("dump.*"))
            for dump in dumps:
                data = (Path(tmp) / dump).read_bytes()
                (folder / f"{dump}.gz").write_bytes(gzip.compress(data, mtime=0))
            info = log_lines((Path(tmp) / "log.liggghts").read_text())
            (folder / "log.info.gz").write_bytes(gzip.compress(info.encode(), mtime=0))
        print(f"{name}: stored {', '.join(dumps)}, log.info")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
