"""The settled bed of 9,513 spheres, 1000 steps, run by LIGGGHTS and by ``epsd3 run``.

Run from the project root (``liggghts`` on PATH for its row)::

    python benchmarks/bench_bed.py                 # 1000 steps each
    python benchmarks/bench_bed.py --steps 200     # quicker
    python benchmarks/bench_bed.py --profile       # also where epsd3's time goes

Both run ``benchmarks/bed/in.bench_bed`` (read_data of ``bed10k.data``, made by
``benchmarks/bed/in.make_bed``) in a scratch copy of ``benchmarks/bed``; the time is each
program's own "Loop time" (the steps, without start-up). Prints ns per particle-step
for both and their ratio. Never asserts anything.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from epsd3.io.script import run_script

BED = Path(__file__).resolve().parent / "bed"
LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps with (\d+) atoms")


def _scratch(steps: int) -> Path:
    tmp = Path(tempfile.mkdtemp(prefix="epsd3-bed-"))
    shutil.copy(BED / "bed10k.data", tmp)
    text = (BED / "in.bench_bed").read_text()
    (tmp / "in.bench_bed").write_text(re.sub(r"^run \d+$", f"run {steps}", text, flags=re.M))
    return tmp


def _loop(text: str) -> tuple[float, int, int]:
    found = LOOP.findall(text)
    if not found:
        raise RuntimeError("no 'Loop time' line in the output")
    seconds, steps, atoms = found[-1]
    return float(seconds), int(steps), int(atoms)


def time_liggghts(steps: int) -> tuple[float, int, int] | None:
    """LIGGGHTS' loop time, or None without the binary."""
    exe = shutil.which("liggghts")
    if exe is None:
        return None
    tmp = _scratch(steps)
    done = subprocess.run([exe, "-in", "in.bench_bed", "-log", "none"], cwd=tmp,
                          capture_output=True, text=True, check=True)
    return _loop(done.stdout)


def time_epsd3(steps: int, *, profile: bool) -> tuple[tuple[float, int, int], str]:
    """epsd3's loop time and, with ``profile``, its cProfile top functions."""
    tmp = _scratch(steps)
    out = io.StringIO()
    prof = cProfile.Profile() if profile else None
    if prof:
        prof.enable()
    run_script(tmp / "in.bench_bed", log=out)
    report = ""
    if prof:
        prof.disable()
        text = io.StringIO()
        pstats.Stats(prof, stream=text).sort_stats("tottime").print_stats(15)
        report = text.getvalue()
    return _loop(out.getvalue()), report


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--profile", action="store_true", help="profile the epsd3 run")
    args = parser.parse_args(argv)

    rows = []
    lig = time_liggghts(args.steps)
    if lig is None:
        print("liggghts: not on PATH, row skipped (apt-get install liggghts)")
    else:
        rows.append(("LIGGGHTS 3.8.0 (serial)", *lig))
    (eps, report) = time_epsd3(args.steps, profile=False)
    rows.append(("epsd3 run", *eps))
    print(f"bed: {rows[-1][3]} spheres, {args.steps} steps")
    print("| program | loop time [s] | ns per particle-step |")
    print("|---|---:|---:|")
    ns = {}
    for name, seconds, steps, atoms in rows:
        ns[name] = seconds / steps / atoms * 1e9
        print(f"| {name} | {seconds:.3f} | {ns[name]:.0f} |")
    if lig is not None:
        ratio = ns["epsd3 run"] / ns["LIGGGHTS 3.8.0 (serial)"]
        goal = "PASS" if ratio <= 3.0 else "MISS"
        print(f"\nepsd3 / LIGGGHTS = {ratio:.2f}  ({goal}: goal within 3x)")
    if args.profile:
        _, report = time_epsd3(min(args.steps, 200), profile=True)
        print("\nwhere epsd3's time goes (cProfile, tottime):\n" + report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
