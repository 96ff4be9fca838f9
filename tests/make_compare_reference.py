"""Regenerate LIGGGHTS 3.8.0's dumps of the reference decks for ``tests/test_compare_cli.py``.

Run from the project root with ``liggghts`` (3.8.0) on PATH::

    python tests/make_compare_reference.py

For each deck ``in.<case>`` of ``tests/data/reference`` it stores in
``tests/data/compare_reference/<case>/``:

- ``in.<case>``: the deck shortened for the default suite (:func:`short_deck`: its ``run``
  cut to :data:`SHORT` steps, the pile's dump interval to :data:`PILE_EVERY`);
- ``short/``: LIGGGHTS' dump files of that deck, gzip-compressed, under their own names;
- ``full/``: LIGGGHTS' dump files of the whole deck (the slow tests).

LIGGGHTS runs each deck in a scratch folder holding only the deck; ``epsd3 compare DECK
--reference DIR`` then compares epsd3's run of the deck with these files on any machine.
"""

from __future__ import annotations

import gzip
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from epsd3.testing.reference_case import CASES as REFERENCE
from epsd3.testing.reference_case import reference

ROOT = Path(__file__).parent
OUT = ROOT / "data" / "compare_reference"

#: Steps of a shortened deck, short enough for the default suite (epsd3 steps a sphere in
#: about 0.5 ms, a pair with its addforce variables in about 3 ms) and long enough to hold
#: what matters: a single sphere's first 500 steps hold the spin-up from its initial slip
#: (roll_plane_*) or its first rocking (rest_kick_small), the pairs' contact twists and rolls
#: from the first step, the pile falls onto the floor and its first contacts form (1,000 to
#: 1,700 steps after the start).
SHORT = {"pile_small_epsd3": 2000, "pair_mixed_on": 300, "pair_roll_off": 300,
         "pair_torsion_on": 300}
SHORT_DEFAULT = 500
#: The pile's ``final.dump`` is written every 60000 steps, once per run: every 500 steps
#: in the short deck, so that its statistics are compared at five steps.
PILE_EVERY = 500


def cases() -> list[str]:
    """The LIGGGHTS reference runs' decks, by case name (:mod:`epsd3.testing.reference_case`)."""
    return sorted(p.name for p in REFERENCE.iterdir()
                  if (p / f"in.{p.name}").is_file() and reference(p.name).kind == "liggghts")


def short_deck(case: str) -> str:
    """The deck of ``case`` with its last ``run`` cut to :data:`SHORT` steps."""
    text = (REFERENCE / case / f"in.{case}").read_text()
    steps = SHORT.get(case, SHORT_DEFAULT)
    runs = [m for m in re.finditer(r"^run (\d+)$", text, flags=re.M) if int(m.group(1)) > 0]
    assert len(runs) == 1, case
    run = runs[0]
    text = f"{text[:run.start()]}run {steps}{text[run.end():]}"
    if case == "pile_small_epsd3":
        text, n = re.subn(r"^(dump d1 all custom) 60000 ", rf"\1 {PILE_EVERY} ", text,
                          flags=re.M)
        assert n == 1
    return (f"# {case} shortened to {steps} steps by tests/make_compare_reference.py\n"
            + text)


def run_liggghts(liggghts: str, script: str, name: str, target: Path) -> list[str]:
    """Run ``script`` in a scratch folder and store its dump files, gzipped, in ``target``."""
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / name).write_text(script)
        done = subprocess.run([liggghts, "-in", name, "-log", "none", "-echo", "none"],
                              cwd=tmp, capture_output=True, text=True, timeout=3600)
        if done.returncode != 0 or "ERROR" in done.stdout:
            raise RuntimeError(f"{name}: liggghts failed:\n{done.stdout[-2000:]}")
        target.mkdir(parents=True, exist_ok=True)
        stored = []
        for path in sorted(Path(tmp).iterdir()):
            if path.name != name and path.read_bytes().startswith(b"ITEM: TIMESTEP"):
                (target / f"{path.name}.gz").write_bytes(
                    gzip.compress(path.read_bytes(), compresslevel=9, mtime=0))
                stored.append(path.name)
    return stored


def main() -> int:
    liggghts = shutil.which("liggghts")
    if liggghts is None:
        print("liggghts is not on PATH (apt-get install liggghts)", file=sys.stderr)
        return 1
    for case in cases():
        folder = OUT / case
        folder.mkdir(parents=True, exist_ok=True)
        name = f"in.{case}"
        short = short_deck(case)
        (folder / name).write_text(short)
        files = run_liggghts(liggghts, short, name, folder / "short")
        full = run_liggghts(liggghts, (REFERENCE / case / name).read_text(), name,
                            folder / "full")
        print(f"{case}: short {', '.join(files)}; full {', '.join(full)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
