"""Regenerate LIGGGHTS 3.8.0's output of the decks in ``tests/data/output``.

Run from the project root with ``liggghts`` (3.8.0) on PATH::

    python tests/make_output.py

Each deck ``in.NAME`` of :data:`DECKS` (written for epsd3's tests: script control, print and
fix print, thermo, run keywords, VTK dumps, write_data) is run by LIGGGHTS in a scratch
folder, and what it writes is stored in ``NAME/``: every file of :func:`outputs` (the
``%.17g`` trajectory dump, the fix print file, the data files, the VTK files) and
``screen.txt``, the lines the deck prints itself (``print``, ``run every``'s commands) and
the thermo rows, without LIGGGHTS' timings. ``in.echo``'s screen (``echo screen``: the
lines and their substitutions) is stored as ``echo.txt``, without the banner line.
``tests/test_output.py`` runs the same decks with ``epsd3 run`` and compares with these
files, on any machine.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).parent
OUT = ROOT / "data" / "output"
#: The decks, by name (``in.NAME`` in :data:`OUT`).
DECKS = ("roll_sweep", "vtk_columns")
#: Screen lines of LIGGGHTS' or epsd3's own bookkeeping (not the deck's output) start so.
_OWN = ("Loop time", "WARNING", "LIGGGHTS", "Created", "Setting atom", "System init",
        "Reading", "Setting up", "Memory", "Neighbor list", "Dangerous", "Total #", "Ave ",
        "Histogram", "Nlocal", "Nghost", "Neighs", "Pair ", "Neigh ", "Comm ", "Outpt ",
        "Other ", "Modify ", "Output ", "Fix ", "Changing", "Resetting", "INFO", "Run ")


def outputs(folder: Path) -> list[Path]:
    """The files a run of a deck wrote in ``folder`` (relative), but the deck and the
    ``.vtr`` box files (VTK names their arrays by memory address, ``Array 0x...``, which
    differs between two runs of LIGGGHTS itself)."""
    return sorted(p.relative_to(folder) for p in folder.rglob("*")
                  if p.is_file() and not p.name.startswith("in.") and p.suffix != ".vtr"
                  and p.name != "screen.txt")


def screen_lines(text: str) -> list[str]:
    """The deck's own lines of a screen output: the thermo header and rows, and what it
    prints; not the lines of :data:`_OWN` and the indented messages of either program."""
    keep = []
    for line in text.splitlines():
        words = line.split()
        if not words or line.startswith(_OWN):
            continue
        thermo = words[0] == "Step" or all(_number(w) for w in words)
        if line.startswith((" ", "\t")) and not thermo:
            continue  # "  1 settings made for ...", "  create_atoms ..." and the like
        keep.append(line)
    return keep


def _number(word: str) -> bool:
    try:
        float(word)
    except ValueError:
        return False
    return True


def main() -> int:
    liggghts = shutil.which("liggghts")
    if liggghts is None:
        print("liggghts is not on PATH", file=sys.stderr)
        return 1
    for name in DECKS:
        deck = OUT / f"in.{name}"
        with tempfile.TemporaryDirectory() as tmp:
            work = Path(tmp)
            shutil.copy(deck, work / deck.name)
            (work / "post").mkdir()
            done = subprocess.run([liggghts, "-in", deck.name, "-log", "none"], cwd=work,
                                  check=True, capture_output=True, text=True, timeout=600)
            target = OUT / name
            shutil.rmtree(target, ignore_errors=True)
            for rel in outputs(work):
                (target / rel).parent.mkdir(parents=True, exist_ok=True)
                shutil.copy(work / rel, target / rel)
            (target / "screen.txt").write_text("\n".join(screen_lines(done.stdout)) + "\n")
        print(f"{name}: {len(outputs(target))} files")
    with tempfile.TemporaryDirectory() as tmp:  # echo: the screen without the banner line
        shutil.copy(OUT / "in.echo", Path(tmp) / "in.echo")
        done = subprocess.run([liggghts, "-in", "in.echo", "-log", "none"], cwd=tmp,
                              check=True, capture_output=True, text=True, timeout=60)
        (OUT / "echo.txt").write_text(done.stdout.split("\n", 1)[1])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
