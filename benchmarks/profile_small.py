"""Where the microseconds of a one-sphere step go: the Python API and ``epsd3 run``.

Run from the project root::

    python benchmarks/profile_small.py                    # 20,000 steps per measurement
    python benchmarks/profile_small.py --steps 5000 --repeat 3 --cprofile

The scene is the rolling sphere (:func:`epsd3.analysis.scenes.rolling_sphere`: one sphere on a
``zplane`` wall, Hertz + tangential history + epsd3 + gravity) and, for ``epsd3 run``, its
LIGGGHTS deck ``src/epsd3/testing/cases/roll_plane_base/in.roll_plane_base`` (with its dump every
200 steps and thermo every 1000) run for ``--steps`` steps in a scratch folder.

Prints, best of ``--repeat`` (the variants alternate, so that all see the same load), in CPU
time of the process (``time.process_time``):

1. the whole step without timers: the Python API with ``guard=False``, with the guard, and with
   the guard recording every step; ``epsd3 run`` ("Loop time" per step);
2. the step split into its parts, measured by wall-clock timers wrapped around the functions of
   each part (each part's own time, without the parts called inside it; the timers add about
   0.5 us per timed call, counted in the part that makes the call), with each part's share of
   the timed step, for the Python API (guard, recording every step) and ``epsd3 run``;
3. with ``--cprofile``, the top functions of a cProfile of the Python API run.

Never asserts anything; only the ratios within one run of the script mean something on a
shared machine.
"""

from __future__ import annotations

import argparse
import cProfile
import functools
import importlib
import io
import pstats
import re
import shutil
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

from epsd3.analysis.scenes import rolling_sphere
from epsd3.liggghts.script import run_script
from epsd3.testing.reference_case import reference

ROOT = Path(__file__).resolve().parents[1]
DECK = reference("roll_plane_base").deck_path
#: The clock of every measurement: the CPU time of this process, so that the other work of a
#: shared machine counts less than in wall-clock time (it still slows the caches).
CLOCK = time.process_time

#: The parts of a step: (label, module, attribute path) of the functions timed for each. A
#: function that does not exist (in another version of the code) is skipped.
PARTS: tuple[tuple[str, str, str], ...] = (
    ("step: fix hooks, neighbor bookkeeping", "epsd3.dem.simulation", "Simulation.step"),
    ("integration (both half-steps)", "epsd3.dem.integrate", "NveSphere.initial_integrate"),
    ("integration (both half-steps)", "epsd3.dem.integrate", "NveSphere.final_integrate"),
    ("neighbor decision", "epsd3.dem.neighbors", "PairList.decide"),
    ("force clear, pair check, fix dispatch", "epsd3.dem.simulation",
     "Simulation.compute_forces"),
    ("gravity", "epsd3.dem.fixes", "Gravity.post_force"),
    ("wall bookkeeping (gaps, touch, history, force sums)", "epsd3.dem.simulation",
     "Simulation._wall_forces"),
    ("wall geometry", "epsd3.dem.simulation", "wall_batch_geometry"),
    ("contact composition (contact_forces less its laws)", "epsd3.dem.simulation",
     "contact_forces"),
    ("kernel hertz", "epsd3.laws.normal", "Hertz.force"),
    ("kernel history", "epsd3.laws.tangential", "History.force"),
    ("kernel epsd3", "epsd3.laws.rolling", "Epsd3.torque"),
    ("kernels' boundary validation", "epsd3.laws.rolling", "batch"),
    ("kernels' boundary validation", "epsd3.laws.rolling", "finite_float"),
    ("kernels' boundary validation", "epsd3.laws.rolling", "outputs"),
    ("kernels' boundary validation", "epsd3.laws.tangential", "batch"),
    ("kernels' boundary validation", "epsd3.laws.tangential", "finite_float"),
    ("kernels' boundary validation", "epsd3.laws.tangential", "outputs"),
    ("kernels' boundary validation", "epsd3.laws.normal", "_arrays"),
    ("guard", "epsd3.dem.guard", "Guard.check"),
    ("recording", "epsd3.dem.simulation", "Simulation.snapshot"),
    ("recording", "epsd3.dem.simulation", "_Recording.add"),
    ("recording", "epsd3.dem.simulation", "Trajectory.stack"),
    ("script runner: dumps", "epsd3.liggghts.commands.dumps", "write"),
    ("script runner: thermo", "epsd3.liggghts.commands.thermo", "write_row"),
)


def _owner(module: str, path: str) -> tuple[object, str] | None:
    """The object holding the function ``path`` of ``module`` and its name, or None."""
    obj: object = importlib.import_module(module)
    *outer, name = path.split(".")
    for part in outer:
        obj = getattr(obj, part, None)
        if obj is None:
            return None
    return (obj, name) if hasattr(obj, name) else None


@contextmanager
def part_timers() -> Iterator[dict[str, list[float]]]:
    """Time the functions of :data:`PARTS` in place: label -> [own seconds, calls].

    Each wrapper counts the time of its call less that of the timed calls inside it, so the
    parts add up to the timed whole.
    """
    totals: dict[str, list[float]] = {label: [0.0, 0] for label, _, _ in PARTS}
    stack: list[float] = []
    saved = []

    def wrap(label: str, fn: Callable) -> Callable:
        @functools.wraps(fn)
        def timed(*args, **kwargs):
            stack.append(0.0)
            start = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                spent = time.perf_counter() - start
                inner = stack.pop()
                totals[label][0] += spent - inner
                totals[label][1] += 1
                if stack:
                    stack[-1] += spent
        return timed

    for label, module, path in PARTS:
        found = _owner(module, path)
        if found is None:
            continue
        owner, name = found
        raw = vars(owner).get(name) if isinstance(owner, type) else getattr(owner, name)
        if raw is None:
            continue
        saved.append((owner, name, raw))
        fn = raw.__func__ if isinstance(raw, (classmethod, staticmethod)) else raw
        timed = wrap(label, fn)
        setattr(owner, name, type(raw)(timed) if isinstance(raw, (classmethod, staticmethod))
                else timed)
    try:
        yield totals
    finally:
        for owner, name, raw in reversed(saved):
            setattr(owner, name, raw)


def api_run(steps: int, *, guard: bool, record_every: int, folder: Path) -> float:
    """CPU seconds of ``steps`` steps of the rolling sphere through ``Simulation.run``."""
    sim = rolling_sphere()
    start = CLOCK()
    sim.run(steps, record_every=record_every, guard=folder if guard else False)
    return CLOCK() - start


def deck_folder(steps: int) -> Path:
    """A scratch copy of the rolling-sphere deck running ``steps`` steps."""
    tmp = Path(tempfile.mkdtemp(prefix="epsd3-small-"))
    text = re.sub(r"^run \d+$", f"run {steps}", DECK.read_text(), flags=re.M)
    (tmp / DECK.name).write_text(text)
    return tmp


def script_run(steps: int) -> float:
    """CPU seconds of ``epsd3 run`` of the rolling-sphere deck for ``steps`` steps (reading
    the deck and the run setup included: a few ms)."""
    folder = deck_folder(steps)
    try:
        start = CLOCK()
        run_script(folder / DECK.name, log=io.StringIO())
        return CLOCK() - start
    finally:
        shutil.rmtree(folder)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--repeat", type=int, default=5,
                        help="measurements per variant, alternating; the best is kept")
    parser.add_argument("--cprofile", action="store_true", help="add a cProfile of the API run")
    args = parser.parse_args(argv)
    steps = args.steps
    never = steps + 1  # record the first and the last state only
    scratch = Path(tempfile.mkdtemp(prefix="epsd3-guard-"))
    variants: dict[str, Callable[[], float]] = {
        "Python API, guard=False": lambda: api_run(steps, guard=False, record_every=never,
                                                   folder=scratch),
        "Python API, guard on": lambda: api_run(steps, guard=True, record_every=never,
                                                folder=scratch),
        "Python API, guard on, recording every step": lambda: api_run(
            steps, guard=True, record_every=1, folder=scratch),
        "epsd3 run (in.roll_plane_base)": lambda: script_run(steps),
    }
    best = {name: float("inf") for name in variants}
    for _ in range(args.repeat):
        for name, fn in variants.items():
            best[name] = min(best[name], fn())
    print(f"one sphere on a zplane, {steps} steps, best of {args.repeat}\n")
    print("| variant | us/step |\n|---|---:|")
    for name, seconds in best.items():
        print(f"| {name} | {seconds / steps * 1e6:.1f} |")

    for title, fn in (("Python API, guard on, recording every step", variants[
            "Python API, guard on, recording every step"]),
            ("epsd3 run", variants["epsd3 run (in.roll_plane_base)"])):
        runs = []
        for _ in range(max(1, args.repeat // 2)):
            with part_timers() as totals:
                whole = fn()
            runs.append((whole, {k: v[:] for k, v in totals.items()}))
        whole, totals = min(runs, key=lambda r: r[0])
        timed = sum(seconds for seconds, _ in totals.values())
        print(f"\n{title}: {whole / steps * 1e6:.1f} us/step (CPU) with the timers, of which "
              f"{timed / steps * 1e6:.1f} in the timed parts (wall clock)\n")
        print("| part | us/step | share of the timed step | calls/step |\n|---|---:|---:|---:|")
        for label, (seconds, calls) in totals.items():
            if calls:
                print(f"| {label} | {seconds / steps * 1e6:.1f} | {100 * seconds / timed:.1f} % | "
                      f"{calls / steps:.2f} |")
    if args.cprofile:
        sim = rolling_sphere()
        prof = cProfile.Profile()
        prof.enable()
        sim.run(steps, record_every=1, guard=scratch)
        prof.disable()
        text = io.StringIO()
        pstats.Stats(prof, stream=text).sort_stats("tottime").print_stats(30)
        print("\ncProfile of the API run (tottime):\n" + text.getvalue())
    shutil.rmtree(scratch)
    return 0


if __name__ == "__main__":
    sys.exit(main())
