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
from collections.abc import Callable
from pathlib import Path

from epsd3.liggghts.script import run_script

BED = Path(__file__).resolve().parent / "bed"
LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps with (\d+) atoms")


def _scratch(steps: int, edit: Callable[[str], str] | None = None) -> Path:
    """A scratch copy of the bed whose script runs ``steps`` steps (and is ``edit``-ed)."""
    tmp = Path(tempfile.mkdtemp(prefix="epsd3-bed-"))
    shutil.copy(BED / "bed10k.data", tmp)
    text = (BED / "in.bench_bed").read_text()
    text = re.sub(r"^run \d+$", f"run {steps}", text, flags=re.M)
    (tmp / "in.bench_bed").write_text(edit(text) if edit else text)
    return tmp


def _loop(text: str) -> tuple[float, int, int]:
    found = LOOP.findall(text)
    if not found:
        raise RuntimeError("no 'Loop time' line in the output")
    seconds, steps, atoms = found[-1]
    return float(seconds), int(steps), int(atoms)


def time_liggghts(steps: int, edit: Callable[[str], str] | None = None
                  ) -> tuple[float, int, int] | None:
    """LIGGGHTS' (loop time, steps, atoms), or None without the binary."""
    exe = shutil.which("liggghts")
    if exe is None:
        return None
    tmp = _scratch(steps, edit)
    done = subprocess.run([exe, "-in", "in.bench_bed", "-log", "none"], cwd=tmp,
                          capture_output=True, text=True, check=True)
    return _loop(done.stdout)


def time_epsd3(steps: int, *, profile: bool = False, edit: Callable[[str], str] | None = None,
               precision: str = "float64") -> tuple[tuple[float, int, int], str]:
    """epsd3's (loop time, steps, atoms) and, with ``profile``, its cProfile top functions."""
    tmp = _scratch(steps, edit)
    out = io.StringIO()
    prof = cProfile.Profile() if profile else None
    if prof:
        prof.enable()
    run_script(tmp / "in.bench_bed", log=out, precision=precision)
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
    parser.add_argument("--repeat", type=int, default=1,
                        help="runs per program, alternating; the best is kept (default 1)")
    parser.add_argument("--profile", action="store_true", help="profile the epsd3 run")
    args = parser.parse_args(argv)

    lig_name, eps_name, single = ("LIGGGHTS 3.8.0 (serial)", "epsd3 run",
                                  "epsd3 run --precision float32")
    best: dict[str, tuple[float, int, int]] = {}
    for _ in range(args.repeat):  # alternate, so that both see the same machine load
        lig = time_liggghts(args.steps)
        runs = [(eps_name, time_epsd3(args.steps)[0]),
                (single, time_epsd3(args.steps, precision="float32")[0])]
        if lig is not None:
            runs.insert(0, (lig_name, lig))
        for name, result in runs:
            if name not in best or result[0] < best[name][0]:
                best[name] = result
    if lig_name not in best:
        print("liggghts: not on PATH, row skipped (apt-get install liggghts)")
    print(f"bed: {best[eps_name][2]} spheres, {args.steps} steps, best of {args.repeat}")
    print("| program | loop time [s] | ns per particle-step |")
    print("|---|---:|---:|")
    ns = {}
    for name, (seconds, steps, atoms) in best.items():
        ns[name] = seconds / steps / atoms * 1e9
        print(f"| {name} | {seconds:.3f} | {ns[name]:.0f} |")
    if lig_name in ns:
        ratio = ns[eps_name] / ns[lig_name]
        goal = "PASS" if ratio <= 3.0 else "MISS"
        print(f"\nepsd3 / LIGGGHTS = {ratio:.2f}  ({goal}: goal within 3x); float32: "
              f"{ns[single] / ns[lig_name]:.2f} (not LIGGGHTS' arithmetic)")
    if args.profile:
        _, report = time_epsd3(min(args.steps, 200), profile=True)
        print("\nwhere epsd3's time goes (cProfile, tottime):\n" + report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
