"""Write ``tests/data/timestep/check_timestep_gran.json``: LIGGGHTS' own ``check/timestep/gran``.

For every reference deck ``in.<case>`` of the reference cases (:mod:`epsd3.testing.reference_case`)
a copy is run with LIGGGHTS 3.8.0 in a temporary folder, cut at its first ``run N`` (N > 0),
which becomes ``run 5``, with three additions before it:

* ``fix tscheck all check/timestep/gran 1 1e9 1e9 warn no`` (evaluated every step; the limits
  are never reached, so it prints no warning),
* ``thermo_style custom step f_tscheck[1] f_tscheck[2] f_tscheck[3]`` with ``thermo 1`` and
  ``thermo_modify format float %.17g`` (the fractions exactly as doubles),
* a ``dump custom`` of ``id type radius mass density vx vy vz`` every step (the state the fix
  saw: it runs at the end of the step).

The file stores, per case, the time step and skin of the deck, the printed fractions of each
step and the dumped state of the last step (the state of the earlier steps is in the case's
``traj.csv``), and the tolerance the test applies. Run from the repository root::

    python tests/make_timestep_golden.py          # needs liggghts on PATH

``tests/test_timestep.py`` compares :func:`epsd3.dem.timestep_gran.check_timestep_gran` with it, and
(when liggghts is on PATH) regenerates it in a temporary folder and compares the two.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from epsd3.testing.reference_case import cases, reference

HERE = Path(__file__).parent

GOLDEN = HERE / "data" / "timestep" / "check_timestep_gran.json"
STEPS = 5
FIX = "fix tscheck all check/timestep/gran 1 1e9 1e9 warn no"
COLUMNS = ("id", "type", "radius", "mass", "density", "vx", "vy", "vz")
#: Relative tolerance of the comparison (the fractions are printed as full doubles; epsd3 does
#: the same operations in the same order, so the agreement is to the last bit or two).
RTOL = 1e-12

_RUN = re.compile(r"^\s*run\s+(\d+)\s*$")


def decks() -> list[Path]:
    """The reference decks, sorted by case name."""
    return [reference(name).deck_path for name in cases()
            if reference(name).kind == "liggghts"]


def cut_deck(text: str, steps: int = STEPS, extra: tuple[str, ...] = ()) -> str:
    """The deck up to its first ``run N`` (N > 0), then ``extra`` lines and ``run steps``."""
    kept = []
    for line in text.splitlines():
        m = _RUN.match(line)
        if m and int(m.group(1)) > 0:
            break
        kept.append(line)
    else:
        raise ValueError("the deck has no run N with N > 0")
    return "\n".join([*kept, *extra, f"run {steps}"]) + "\n"


def timestep_deck(text: str, steps: int = STEPS) -> str:
    """:func:`cut_deck` with the check fix, its thermo output and the state dump added."""
    fmt = " ".join(["%d", "%d"] + ["%.17g"] * (len(COLUMNS) - 2))
    return cut_deck(text, steps, (
        FIX,
        "thermo_style custom step f_tscheck[1] f_tscheck[2] f_tscheck[3]",
        "thermo_modify format float %.17g",
        "thermo 1",
        f"dump tsstate all custom 1 ts.dump {' '.join(COLUMNS)}",
        f'dump_modify tsstate sort id format "{fmt}"',
    ))


def parse_fractions(screen: str, steps: int = STEPS) -> dict[int, list[str]]:
    """Step -> the three printed fractions (as text) of the last thermo block of the run."""
    lines = screen.splitlines()
    start = max(k for k, line in enumerate(lines) if line.split()[:2] == ["Step", "tscheck["])
    rows: dict[int, list[str]] = {}
    for line in lines[start + 1:]:
        words = line.split()
        if len(words) != 4 or not words[0].isdigit():
            break
        rows[int(words[0])] = words[1:]
    if sorted(rows) != list(range(steps + 1)):
        raise ValueError(f"unexpected thermo rows {sorted(rows)}")
    return rows


def parse_last_state(dump: str) -> tuple[int, dict[str, list[float]]]:
    """The step and the columns of the last snapshot of a ``dump custom`` file."""
    blocks = dump.split("ITEM: TIMESTEP\n")[1:]
    last = blocks[-1].splitlines()
    step = int(last[0])
    head = next(k for k, line in enumerate(last) if line.startswith("ITEM: ATOMS"))
    names = last[head].split()[2:]
    rows = [[float(w) for w in line.split()] for line in last[head + 1:] if line.strip()]
    return step, {n: [r[k] for r in rows] for k, n in enumerate(names)}


def deck_settings(text: str) -> tuple[float, float]:
    """``timestep`` and ``neighbor`` skin of a deck (the last ones before its first run)."""
    dt = skin = None
    for line in text.splitlines():
        words = line.split()
        if words[:1] == ["timestep"]:
            dt = float(words[1])
        elif words[:1] == ["neighbor"]:
            skin = float(words[1])
        elif _RUN.match(line) and int(words[1]) > 0:
            break
    if dt is None or skin is None:
        raise ValueError("the deck sets no timestep or no neighbor skin")
    return dt, skin


def run_case(deck: Path, liggghts: str, folder: Path) -> dict:
    """Run one generated deck in ``folder``; its golden entry."""
    text = deck.read_text()
    (folder / "in.ts").write_text(timestep_deck(text))
    out = subprocess.run([liggghts, "-in", "in.ts", "-log", "none"], cwd=folder,
                         capture_output=True, text=True, timeout=600, check=True).stdout
    fractions = parse_fractions(out)
    step, state = parse_last_state((folder / "ts.dump").read_text())
    dt, skin = deck_settings(text)
    banner = next((line.strip() for line in out.splitlines() if "LIGGGHTS" in line), "")
    return {"deck": f"epsd3/testing/cases/{deck.parent.name}/{deck.name}", "liggghts": banner,
            "dt": dt, "skin": skin,
            "printed": {str(k): v for k, v in sorted(fractions.items())},
            "state_step": step, "state": state}


def generate(liggghts: str) -> dict:
    """Every case, run in temporary folders."""
    cases = {}
    for deck in decks():
        with tempfile.TemporaryDirectory() as tmp:
            cases[deck.parent.name] = run_case(deck, liggghts, Path(tmp))
    return {
        "description": "LIGGGHTS' printed fix check/timestep/gran fractions [dt/t_rayleigh, "
                       "dt/t_hertz, v_rel dt/skin] per step on the reference decks, and the "
                       "dumped state (id type radius mass density vx vy vz) of the last step",
        "generator": "python tests/make_timestep_golden.py",
        "fix": FIX,
        "steps": STEPS,
        "rtol": RTOL,
        "cases": cases,
    }


def main() -> int:
    liggghts = shutil.which("liggghts")
    if liggghts is None:
        print("liggghts is not on PATH (apt-get install liggghts)", file=sys.stderr)
        return 1
    GOLDEN.parent.mkdir(parents=True, exist_ok=True)
    GOLDEN.write_text(json.dumps(generate(liggghts), indent=1) + "\n")
    print(f"wrote {GOLDEN}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
