"""Instructions per step of a deck, counted by valgrind: an A/B measure a noisy machine keeps.

Run from the project root (valgrind from apt: ``apt-get install valgrind``)::

    python benchmarks/count_instructions.py benchmarks/scaling in.scale_pile
    python benchmarks/count_instructions.py benchmarks/scaling in.scale_1 --steps 50,250 \\
        --src /tmp/other-checkout/src      # the same deck with another version of epsd3

On a shared VM the time of a step moves by 2x between identical runs (the pile of 100 took
431 to 907 us per step within an hour on 2026-12-21), which hides a change of 5 %. The
number of instructions the process executes does not move: valgrind's callgrind counts them
(about 50x slower than a normal run). The deck's folder is copied to a scratch folder, its
``run N`` lines become ``run 1`` (the setup), and then ``Simulation.step`` runs ``S1`` and
``S2`` steps in two processes under callgrind; the difference of the two counts over ``S2 -
S1`` is the cost of a step without the start-up, the reading and the setup. The start-up
itself is not quite the same from one process to the next (about 10 M instructions either
way), so ``S2 - S1`` must be some hundreds of steps: for the pile of 100 (3 M a step), 20
and 60 steps gave 2.97 and 3.31 M for the same code, 20 and 420 steps repeat within 1 %
(the default). With ``--src
the processes import epsd3 from that folder instead (``PYTHONPATH``), so that two versions
can be compared step for step.

Prints the instructions per step (and the two totals). Counts are of the CPU's work, not of
memory stalls, so they rank changes of the number of NumPy calls and of Python bookkeeping
(the fixed cost of small scenes) well, and changes of memory traffic (large scenes) not at all.
With ``--calls`` the two processes keep their callgrind files (in a scratch folder) and it
also prints, per step, how often NumPy's entry points of :data:`ENTRY_POINTS` were called and
the instructions spent inside them: how much of a step is NumPy's own per-call work (ufunc
dispatch, iterator set-up, array objects), the floor any implementation with the same NumPy
calls pays. Never asserts anything.
"""

from __future__ import annotations

import argparse
import io
import os
import re
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Iterable
from pathlib import Path

#: callgrind's summary line: "==PID== Collected : 123456789"
_COLLECTED = re.compile(r"Collected\s*:\s*([\d,]+)")
#: NumPy's C entry points counted by ``--calls`` (NumPy 2.x names), with what each stands for.
#: A ufunc call is one whether written ``a * b``, ``np.multiply(a, b, out=c)`` or in place;
#: every array object made (a result, a temporary, a view) passes ``PyArray_NewFromDescr_int``.
ENTRY_POINTS = {
    "ufunc_generic_fastcall": "ufunc calls (arithmetic, comparisons, operators)",
    "PyUFunc_GenericReduction": "reductions (sum, max, any, ...)",
    "PyArray_TakeFrom": "take",
    "array_subscript": "indexing and slicing (a[...])",
    "array_assign_subscript": "assignment through an index (a[...] = b)",
    "PyArray_NewFromDescr_int": "array objects made",
}


def step_deck(folder: Path, deck: str, steps: int) -> None:
    """Set up ``deck`` of ``folder`` (in a scratch copy, its runs made ``run 1``) and step it
    ``steps`` times: what each counted process does."""
    from epsd3.liggghts.script import run_script

    with tempfile.TemporaryDirectory(prefix="epsd3-count-") as tmp:
        scratch = Path(tmp)
        for f in folder.iterdir():
            if f.is_file():
                shutil.copy(f, scratch)
        text = (scratch / deck).read_text()
        (scratch / deck).write_text(re.sub(r"^run \d+.*$", "run 1", text, flags=re.M))
        sim = run_script(scratch / deck, log=io.StringIO()).simulation
        for _ in range(steps):
            sim.step()


def count(folder: Path, deck: str, steps: int, src: Path | None,
          out_file: Path | None = None) -> int:
    """Instructions of one process that sets up ``deck`` and steps it ``steps`` times;
    callgrind's profile goes to ``out_file`` (uncompressed names) when one is given."""
    env = dict(os.environ)
    if src is not None:
        env["PYTHONPATH"] = str(src)
    profile = ["--callgrind-out-file=/dev/null"] if out_file is None else [
        f"--callgrind-out-file={out_file}", "--compress-strings=no", "--compress-pos=no"]
    done = subprocess.run(
        ["valgrind", "--tool=callgrind", *profile, sys.executable,
         __file__, "--inner", str(folder), deck, str(steps)],
        capture_output=True, text=True, env=env, check=False)
    found = _COLLECTED.search(done.stderr)
    if done.returncode != 0 or found is None:
        raise RuntimeError(f"valgrind failed (exit {done.returncode}): {done.stderr[-1500:]}")
    return int(found.group(1).replace(",", ""))


def callee_totals(lines: Iterable[str]) -> dict[str, tuple[int, int]]:
    """(calls, inclusive instructions) of every function called in a callgrind profile
    written with ``--compress-strings=no --compress-pos=no``, summed over its callers.

    A call is recorded as ``cfn=NAME``, then ``calls=COUNT TARGET``, then one cost line
    ``POSITION INSTRUCTIONS`` holding the instructions of those calls, callees included.
    """
    calls: dict[str, int] = {}
    inclusive: dict[str, int] = {}
    callee = None
    pending = None
    for line in lines:
        if line.startswith("cfn="):
            callee = line[4:].strip()
        elif line.startswith("calls="):
            pending = int(line[6:].split()[0])
        elif pending is not None:
            fields = line.split()
            if callee is None or len(fields) < 2:
                raise ValueError(f"a calls= line without its callee or cost: {line!r}")
            calls[callee] = calls.get(callee, 0) + pending
            inclusive[callee] = inclusive.get(callee, 0) + int(fields[1])
            pending = None
    return {name: (calls[name], inclusive[name]) for name in calls}


def calls_per_step(first: dict[str, tuple[int, int]], second: dict[str, tuple[int, int]],
                   steps: int) -> dict[str, tuple[float, float]]:
    """(calls, inclusive instructions) per step of each entry point of :data:`ENTRY_POINTS`,
    from the totals of two processes ``steps`` steps apart."""
    out = {}
    for name in ENTRY_POINTS:
        c1, i1 = first.get(name, (0, 0))
        c2, i2 = second.get(name, (0, 0))
        out[name] = ((c2 - c1) / steps, (i2 - i1) / steps)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path, help="the folder of the deck and its files")
    parser.add_argument("deck", help="the deck's file name in that folder")
    parser.add_argument("--steps", default="20,420",
                        help="the two step counts S1,S2 (default 20,420)")
    parser.add_argument("--src", type=Path, help="import epsd3 from this folder instead")
    parser.add_argument("--calls", action="store_true",
                        help="also count NumPy's entry points per step (ENTRY_POINTS)")
    parser.add_argument("--inner", action="store_true", help=argparse.SUPPRESS)
    args, rest = parser.parse_known_args(argv)
    if args.inner:  # one counted process: folder deck steps
        step_deck(args.folder, args.deck, int(rest[0]))
        return 0
    if rest:
        parser.error(f"unrecognised arguments: {' '.join(rest)}")
    if shutil.which("valgrind") is None:
        parser.error("valgrind is not on PATH (apt-get install valgrind)")
    if not (args.folder / args.deck).is_file():
        parser.error(f"no deck {args.deck!r} in {args.folder}")
    try:
        s1, s2 = (int(s) for s in args.steps.split(","))
    except ValueError:
        parser.error(f"--steps must be two integers S1,S2, got {args.steps!r}")
    if not 0 <= s1 < s2:
        parser.error(f"--steps needs 0 <= S1 < S2, got {s1},{s2}")
    with tempfile.TemporaryDirectory(prefix="epsd3-callgrind-") as tmp:
        files = [Path(tmp) / f"steps-{s}.out" if args.calls else None for s in (s1, s2)]
        first, second = (count(args.folder, args.deck, s, args.src, f)
                         for s, f in zip((s1, s2), files, strict=True))
        per_step = (second - first) / (s2 - s1)
        print(f"{args.deck}: {per_step:,.0f} instructions per step "
              f"({first:,} for {s1} steps, {second:,} for {s2})")
        if args.calls:
            totals = []
            for f in files:
                with open(f, encoding="utf-8", errors="replace") as lines:
                    totals.append(callee_totals(lines))
            print("| NumPy entry point | calls per step | instructions per step, inside | "
                  "per call | share of the step |")
            print("|---|---:|---:|---:|---:|")
            for name, (n, ins) in calls_per_step(*totals, s2 - s1).items():
                print(f"| `{name}`: {ENTRY_POINTS[name]} | {n:.1f} | {ins:,.0f} | "
                      f"{ins / n if n else 0:,.0f} | {ins / per_step:.1%} |")
            print("(the rows overlap: an array a ufunc or take makes is also counted as made)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
