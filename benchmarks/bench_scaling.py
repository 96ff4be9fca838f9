"""Cost per particle-step of ``epsd3 run`` against LIGGGHTS 3.8.0 from 1 to 10,000 spheres.

Run from the project root (``liggghts`` on PATH for its rows)::

    python benchmarks/bench_scaling.py                      # every size, each program once
    python benchmarks/bench_scaling.py --repeat 3           # best of 3, alternating
    python benchmarks/bench_scaling.py --sizes 1,100 --steps-scale 0.1
    python benchmarks/bench_scaling.py --make               # settle the piles again (LIGGGHTS)

The decks (Hertz + tangential history + epsd3, gravity, primitive walls):

- 1: ``scaling/in.scale_1``, the rolling sphere on a zplane (the reference run
  ``roll_plane_base`` without its dump);
- 10, 100, 1,000: ``scaling/in.scale_pile``, a settled pile of 2 x 1 x 5, 5 x 4 x 5 or
  10 x 10 x 10 spheres of R = 2 mm in a box of five planes, read from ``scaling/pileN.data``
  (settled by LIGGGHTS from ``scaling/in.make_pile``);
- 10,000: ``bed/in.bench_bed``, the settled bed of 9,513 spheres of ``bench_bed.py``.

Each runs in a scratch copy for the steps of :data:`SIZES` (times ``--steps-scale``); LIGGGHTS
and ``epsd3 run`` alternate ``--repeat`` times and each one's best time of the steps is kept:
by default their CPU time (that of the run less that of the same deck with ``run 0``, the
start-up, reading and setup; a shared machine disturbs it less than the wall clock), with
``--clock loop`` each program's own "Loop time". Prints, per size, ns per particle-step of
both, epsd3 / LIGGGHTS, contacts per second of both (the pair and wall contacts touching at the
end of epsd3's run, times the steps, over each time: the piles are settled, so the count barely
changes) and the goals of issue 12. Never asserts anything.
"""

from __future__ import annotations

import argparse
import io
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from epsd3.liggghts.script import run_script

HERE = Path(__file__).resolve().parent
SCALING = HERE / "scaling"
BED = HERE / "bed"
LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps with (\d+) atoms")


@dataclass(frozen=True)
class Size:
    """One row of the table: the deck, its files, what to set in it, the steps."""

    spheres: int
    deck: Path
    files: tuple[Path, ...]
    variables: tuple[tuple[str, str], ...]
    steps: int


#: The piles of ``in.make_pile``: (spheres, nx, ny, nz); the walls stand at (n + 1) 4.8 mm.
PILES = ((10, 2, 1, 5), (100, 5, 4, 5), (1000, 10, 10, 10))
LATTICE = 0.0048  # the lattice spacing of in.make_pile, m


def _pile(spheres: int, nx: int, ny: int, steps: int) -> Size:
    data = SCALING / f"pile{spheres}.data"
    return Size(spheres, SCALING / "in.scale_pile", (data,),
                (("data", f"string {data.name}"), ("xw", f"equal {(nx + 1) * LATTICE:.4f}"),
                 ("yw", f"equal {(ny + 1) * LATTICE:.4f}")), steps)


#: Every size with its default steps (about the same LIGGGHTS time per size).
SIZES = {size.spheres: size for size in (
    Size(1, SCALING / "in.scale_1", (), (), 20000),
    *(_pile(n, nx, ny, steps) for (n, nx, ny, _), steps in zip(PILES, (10000, 4000, 1000),
                                                               strict=True)),
    Size(10000, BED / "in.bench_bed", (BED / "bed10k.data",), (), 300),
)}

#: The goals of issue 12: most epsd3 / LIGGGHTS per particle-step, by size.
GOALS = {1: 10.0, 100: 3.0, 10000: 2.0}


def scratch(size: Size, steps: int) -> Path:
    """A scratch folder with the deck of ``size`` running ``steps`` steps, and its files."""
    tmp = Path(tempfile.mkdtemp(prefix=f"epsd3-scale{size.spheres}-"))
    for f in size.files:
        shutil.copy(f, tmp)
    text = re.sub(r"^run \d+$", f"run {steps}", size.deck.read_text(), flags=re.M)
    for name, value in size.variables:
        text = re.sub(rf"^variable {name} .*$", f"variable {name} {value}", text, flags=re.M)
    (tmp / size.deck.name).write_text(text)
    return tmp


def loop_time(text: str) -> tuple[float, int, int]:
    """(seconds, steps, atoms) of the last "Loop time" line of a LIGGGHTS-style log."""
    found = LOOP.findall(text)
    if not found:
        raise RuntimeError("no 'Loop time' line in the output")
    seconds, steps, atoms = found[-1]
    return float(seconds), int(steps), int(atoms)


def _children_cpu() -> float:
    """CPU seconds (user + system) of the finished child processes so far."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _liggghts_once(exe: str, size: Size, steps: int) -> tuple[float, float, int, int]:
    """One LIGGGHTS run: (loop time, CPU seconds of the process, steps, atoms)."""
    folder = scratch(size, steps)
    try:
        start = _children_cpu()
        done = subprocess.run([exe, "-in", size.deck.name, "-log", "none"], cwd=folder,
                              capture_output=True, text=True, check=True)
        cpu = _children_cpu() - start
        seconds, _, atoms = loop_time(done.stdout)
        return seconds, cpu, steps, atoms
    finally:
        shutil.rmtree(folder)


def _epsd3_once(size: Size, steps: int) -> tuple[float, float, int, int, int]:
    """One ``epsd3 run``: (loop time, CPU seconds of the call, steps, atoms, contacts at the
    end)."""
    folder = scratch(size, steps)
    try:
        log = io.StringIO()
        start = time.process_time()
        result = run_script(folder / size.deck.name, log=log)
        cpu = time.process_time() - start
        assert result.simulation is not None
        seconds, _, atoms = loop_time(log.getvalue())
        return seconds, cpu, steps, atoms, result.simulation.n_contacts
    finally:
        shutil.rmtree(folder)


def time_liggghts(size: Size, steps: int, clock: str = "cpu"
                  ) -> tuple[float, int, int] | None:
    """LIGGGHTS' (seconds of the steps, steps, atoms), or None without the binary.

    ``clock="loop"``: its "Loop time"; ``"cpu"``: the CPU time of the process less that of
    the same deck with ``run 0`` (start-up, reading and setup), which the other work of a
    shared machine disturbs less.
    """
    exe = shutil.which("liggghts")
    if exe is None:
        return None
    seconds, cpu, _, atoms = _liggghts_once(exe, size, steps)
    if clock == "loop":
        return seconds, steps, atoms
    return cpu - _liggghts_once(exe, size, 0)[1], steps, atoms


def time_epsd3(size: Size, steps: int, clock: str = "cpu"
               ) -> tuple[tuple[float, int, int], int]:
    """epsd3's (seconds of the steps, steps, atoms) and the contacts touching at the end,
    by the clock of :func:`time_liggghts`."""
    seconds, cpu, _, atoms, contacts = _epsd3_once(size, steps)
    if clock == "cpu":
        seconds = cpu - _epsd3_once(size, 0)[1]
    return (seconds, steps, atoms), contacts


def _cell(x: float | None, spec: str) -> str:
    """``x`` formatted, or ``-`` when not measured."""
    return "-" if x is None else format(x, spec)


def make_piles() -> None:
    """Settle the piles again with LIGGGHTS (``in.make_pile``) into ``scaling/pileN.data``."""
    exe = shutil.which("liggghts")
    if exe is None:
        raise SystemExit("liggghts: not on PATH, the piles are made by LIGGGHTS")
    for spheres, nx, ny, nz in PILES:
        subprocess.run([exe, "-in", "in.make_pile", "-log", "none", "-var", "nx", str(nx),
                        "-var", "ny", str(ny), "-var", "nz", str(nz), "-var", "name",
                        f"pile{spheres}"], cwd=SCALING, check=True, capture_output=True)
        print(f"wrote {SCALING / f'pile{spheres}.data'}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default=",".join(str(s) for s in SIZES),
                        help="comma-separated sphere counts (default: all)")
    parser.add_argument("--steps-scale", type=float, default=1.0,
                        help="multiply every size's steps by this (default 1)")
    parser.add_argument("--repeat", type=int, default=1,
                        help="runs per program and size, alternating; the best is kept")
    parser.add_argument("--no-liggghts", action="store_true", help="epsd3's rows only")
    parser.add_argument("--clock", choices=("cpu", "loop"), default="cpu",
                        help="cpu: CPU time of the steps (default); loop: the 'Loop time'")
    parser.add_argument("--make", action="store_true", help="settle the piles again, then stop")
    args = parser.parse_args(argv)
    if args.make:
        make_piles()
        return 0
    names = [s.strip() for s in args.sizes.split(",")]
    unknown = [s for s in names if not s.isdigit() or int(s) not in SIZES]
    if unknown:
        parser.error(f"--sizes: {', '.join(unknown)} is not one of the sizes "
                     f"{', '.join(str(k) for k in SIZES)} (10000 is the 9,513-sphere bed)")
    sizes = [SIZES[int(s)] for s in names]
    time_epsd3(SIZES[1], 2)  # the first run in a process imports and warms up: not timed
    print("| spheres | steps | contacts | LIGGGHTS ns/particle-step | epsd3 ns/particle-step | "
          "epsd3 / LIGGGHTS | LIGGGHTS contacts/s | epsd3 contacts/s | goal |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---|")
    for size in sizes:
        steps = max(1, round(size.steps * args.steps_scale))
        lig: tuple[float, int, int] | None = None
        eps: tuple[float, int, int] | None = None
        contacts = 0
        for _ in range(args.repeat):  # alternate, so that both see the same machine load
            if not args.no_liggghts:
                run = time_liggghts(size, steps, args.clock)
                if run is not None and (lig is None or run[0] < lig[0]):
                    lig = run
            run, contacts = time_epsd3(size, steps, args.clock)
            if eps is None or run[0] < eps[0]:
                eps = run
        assert eps is not None
        seconds, done, atoms = eps
        ns_eps = seconds / done / atoms * 1e9
        rate_eps = contacts * done / seconds
        ns_lig = ratio = rate_lig = None
        if lig is not None and lig[0] > 0.0:  # (a CPU difference within the noise is not)
            ns_lig = lig[0] / lig[1] / lig[2] * 1e9
            ratio = ns_eps / ns_lig
            rate_lig = contacts * lig[1] / lig[0]
        goal = GOALS.get(size.spheres)
        verdict = "" if goal is None else f"within {goal:g}x: " + (
            "not measured" if ratio is None else "met" if ratio <= goal else "missed")
        print(f"| {atoms} | {done} | {contacts} | {_cell(ns_lig, '.0f')} | {ns_eps:.0f} | "
              f"{_cell(ratio, '.2f')} | {_cell(rate_lig, '.3g')} | {rate_eps:.3g} | {verdict} |")
    if not args.no_liggghts and shutil.which("liggghts") is None:
        print("liggghts: not on PATH, its columns are empty (apt-get install liggghts)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
