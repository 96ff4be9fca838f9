"""Regenerate LIGGGHTS 3.8.0's thermo output of ``tests/data/sweep/in.roll_sweep`` run with
command-line variables (``liggghts -var NAME VALUE ...``).

Run from the project root with ``liggghts`` (3.8.0) on PATH::

    python tests/make_sweep_data.py

Each case of :data:`CASES` runs the deck in its folder and keeps the thermo section of the
screen output (the header line to the line before ``Loop time``) in
``tests/data/sweep/liggghts_var.json``; ``tests/test_sweep_cli.py`` runs the same command
lines with ``epsd3 run`` and compares the sections character for character.
"""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

DECK = Path(__file__).parent / "data" / "sweep" / "in.roll_sweep"
OUT = DECK.parent / "liggghts_var.json"

#: Command-line variables of each case: the deck's defaults (400 steps), two variables and
#: the deck's third left at its default, and index variables of several values (the first
#: one counts).
CASES = [
    [],
    ["-var", "rmu", "0.2", "-var", "v0", "0.04", "-var", "steps", "200"],
    ["-var", "steps", "100", "300", "-var", "rmu", "0.5", "0.1"],
]


def thermo_section(screen: str) -> str:
    """The thermo rows of a run's screen output, from the ``Step`` header on."""
    lines = screen.splitlines()
    start = next(k for k, line in enumerate(lines) if line.split()[:1] == ["Step"])
    end = next(k for k, line in enumerate(lines) if line.startswith("Loop time"))
    return "\n".join(lines[start:end]) + "\n"


def liggghts(args: list[str]) -> str:
    """The thermo section of ``liggghts -in in.roll_sweep ARGS``."""
    done = subprocess.run(["liggghts", "-in", DECK.name, *args, "-log", "none"], cwd=DECK.parent,
                          capture_output=True, text=True, check=True)
    return thermo_section(done.stdout)


def main() -> None:
    OUT.write_text(json.dumps([{"args": args, "thermo": liggghts(args)} for args in CASES],
                              indent=1) + "\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
