"""How long epsd3 takes to refuse oversized input (issue 16: "within a second").

Each case is a deck (or file) that used to allocate, recurse or loop before it failed. The
script times ``epsd3 check`` and ``epsd3 run`` on it in a subprocess-free loop (best of
``--repeat``), prints the seconds and the first line of the answer, and exits non-zero if any
case takes a second or more or ends in a Python exception. Run it on a quiet machine::

    python benchmarks/bench_limits.py

The numbers are reported in ``docs/check.md``; tests never assert wall-clock times.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import sys
import tempfile
import time
from pathlib import Path

from epsd3.cli import main

ROOT = Path(__file__).resolve().parents[1]
BASE = (ROOT / "tests" / "data" / "reference_scripts" / "in.roll_plane_base").read_text()
BASE = "\n".join(line for line in BASE.splitlines() if not line.startswith("dump")) + "\n"


def cases(folder: Path) -> dict[str, tuple[str, Path]]:
    """Name -> (subcommand, file) of each oversized case, written into ``folder``."""
    decks = {
        "create_box 3000, one-type tables": BASE.replace("create_box 1 domain",
                                                         "create_box 3000 domain"),
        "create_box 100000000": BASE.replace("create_box 1 domain", "create_box 100000000 domain"),
        "lattice of 1.27e8 atoms": BASE.replace(
            "create_atoms 1 single 0.0 0.0 0.009973008924843728 units box",
            "lattice sc 0.0005\ncreate_atoms 1 box"),
        "run 3000000000 steps": BASE.replace("run 90000", "run 3000000000"),
        "1000 nested parentheses": BASE.replace(
            "run 90000", "variable d equal " + "(" * 1000 + "0" + ")" * 1000 + "\nrun ${d}"),
        "a 10000-term formula": BASE.replace(
            "run 90000", "variable d equal " + "+".join(["0"] * 10000) + "\nrun ${d}"),
        "an endless jump loop": "label a\nprint x\njump SELF a\n",
    }
    out: dict[str, tuple[str, Path]] = {}
    for k, (name, text) in enumerate(decks.items()):
        path = folder / f"in.case{k}"
        path.write_text(text)
        out[f"check: {name}"] = ("check", path)
        out[f"run: {name}"] = ("run", path)
    (folder / "atoms.data").write_text("x\n\n1e400 atoms\n1 atom types\n-1 1 xlo xhi\n"
                                       "-1 1 ylo yhi\n-1 1 zlo zhi\n\nAtoms\n\n"
                                       "1 1 0.02 2500 0 0 0\n")
    data = folder / "in.data"
    data.write_text(BASE.replace("region domain block -1.0 1.0 -1.0 1.0 -0.1 0.5 units box\n"
                                 "create_box 1 domain\n", "read_data atoms.data\n"))
    out["run: read_data with 1e400 atoms"] = ("run", data)
    if Path("/dev/zero").exists():
        out["check: /dev/zero as the script"] = ("check", Path("/dev/zero"))
    return out


def measure(command: str, path: Path, repeat: int) -> tuple[float, int, str]:
    """Best wall time in s, exit status and first line of the output."""
    best, status, first = float("inf"), 0, ""
    for _ in range(repeat):
        out, err = io.StringIO(), io.StringIO()
        start = time.perf_counter()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            status = main([command, str(path)])
        best = min(best, time.perf_counter() - start)
        lines = (err.getvalue() + out.getvalue()).splitlines()
        first = next((line for line in lines if "error" in line.lower() or "CANNOT" in line
                      or "REFUSE" in line), lines[0] if lines else "")
    return best, status, first


def run(repeat: int) -> int:
    slow = 0
    with tempfile.TemporaryDirectory() as tmp:
        print(f"{'case':48s} {'seconds':>8s} status  first line of the answer")
        for name, (command, path) in cases(Path(tmp)).items():
            seconds, status, first = measure(command, path, repeat)
            slow += seconds >= 1.0 or "Traceback" in first
            print(f"{name:48s} {seconds:8.3f} {status:6d}  {first[:90]}")
    return 1 if slow else 0


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    sys.exit(run(parser.parse_args().repeat))
