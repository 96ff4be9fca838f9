"""Cost per replica-step of an ensemble of rolling spheres (or piles) against the same runs alone.

Run from the project root::

    python benchmarks/bench_ensemble.py                       # R = 1, 10, 100, 1000
    python benchmarks/bench_ensemble.py --replicas 1,10 --steps 500 --lone 3
    python benchmarks/bench_ensemble.py --scene pile --replicas 1,10,40,100 --steps 400

``--scene pile``: the settled pile of 100 spheres in a box of five planes of
``bench_scaling.py`` (``scaling/in.scale_pile``, read by ``epsd3 run``'s script runner up to its
setup), rmu evenly from 0.05 to 0.5, the rows to set beside LIGGGHTS' own step of that pile
(``bench_scaling.py --sizes 100``).

Each row is an rmu sweep of the rolling sphere (``epsd3.analysis.scenes.rolling_sphere``,
rmu evenly from 0 to 0.5, 2,000 steps): one :class:`~epsd3.dem.ensemble.Ensemble` of R
replicas, and the same scenes run one after the other with ``Simulation.run`` (the Python
API). Every lone run of the row costs the same per step, so ``--lone`` of them (at most
R) are timed and their mean stands for all R. Both columns include the run setup and skip
the time-step check (:func:`~epsd3.dem.stability.warn_if_unsafe`, about 20 ms a scene,
paid once per scene either way); building the ensemble is timed apart. Best of
``--repeat`` rounds (a slow spell of a shared machine then costs nothing). Prints us per
replica-step and the speed-up. Never asserts anything: the tests check the bits.
"""

from __future__ import annotations

import argparse
import io
import re
import shutil
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

from epsd3.analysis.scenes import rolling_sphere
from epsd3.dem.ensemble import Ensemble
from epsd3.dem.simulation import Simulation
from epsd3.errors import TimestepWarning
from epsd3.liggghts.script import run_script

PILE = Path(__file__).resolve().parent / "scaling"


def _pile(rmu: float, folder: Path) -> Simulation:
    """The 100-sphere pile with ``rmu``, set up by the script runner (``run 0``)."""
    text = (PILE / "in.scale_pile").read_text()
    text = re.sub(r"(coefficientRollingFriction peratomtypepair 1) \S+", rf"\1 {rmu!r}", text)
    text = re.sub(r"^run \d+.*$", "run 0", text, flags=re.M)
    deck = folder / "in.scale_pile"
    deck.write_text(text)
    return run_script(deck, log=io.StringIO()).simulation


def scenes(r: int, scene: str = "sphere") -> list[Simulation]:
    """R rolling spheres (rmu from 0 to 0.5) or piles (0.05 to 0.5), their time-step check
    taken as done."""
    if scene == "pile":
        folder = Path(tempfile.mkdtemp(prefix="epsd3-ens-"))
        shutil.copy(PILE / "pile100.data", folder)
        sims = [_pile(float(rmu), folder) for rmu in np.linspace(0.05, 0.5, r)]
    else:
        sims = [rolling_sphere(rmu=float(rmu)) for rmu in np.linspace(0.0, 0.5, r)]
    for sim in sims:
        sim._timestep_checked = True
    return sims


def time_row(r: int, steps: int, lone: int, scene: str = "sphere"
             ) -> tuple[float, float, float]:
    """(build s, ensemble us per replica-step, lone us per replica-step) of one round."""
    sims = scenes(r, scene)
    t0 = time.perf_counter()
    ens = Ensemble(sims)
    t1 = time.perf_counter()
    ens.run(steps, record_every=steps, guard=True)
    t2 = time.perf_counter()
    alone = scenes(r, scene)[:: max(1, r // lone)][:lone]
    t3 = time.perf_counter()
    for sim in alone:
        sim.run(steps, record_every=steps, guard=True)
    t4 = time.perf_counter()
    return (t1 - t0, (t2 - t1) / (steps * r) * 1e6, (t4 - t3) / (steps * len(alone)) * 1e6)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--replicas", default="1,10,100,1000",
                        help="comma-separated ensemble sizes (default 1,10,100,1000)")
    parser.add_argument("--steps", type=int, default=2000, help="steps per run")
    parser.add_argument("--lone", type=int, default=5, help="lone runs timed per row")
    parser.add_argument("--repeat", type=int, default=2, help="rounds, best kept")
    parser.add_argument("--scene", choices=("sphere", "pile"), default="sphere",
                        help="the rolling sphere (default) or the 100-sphere pile")
    args = parser.parse_args(argv)
    sizes = [int(s) for s in args.replicas.split(",")]
    warnings.simplefilter("ignore", TimestepWarning)
    what = "rolling sphere" if args.scene == "sphere" else "100-sphere pile in five planes"
    print(f"{what}, {args.steps} steps, best of {args.repeat}; NumPy {np.__version__}")
    print("| replicas | build (s) | ensemble (us/replica-step) | alone (us/replica-step) "
          "| speed-up |")
    print("|---:|---:|---:|---:|---:|")
    for r in sizes:
        rounds = [time_row(r, args.steps, args.lone, args.scene) for _ in range(args.repeat)]
        build, ens, alone = (min(x) for x in zip(*rounds, strict=True))
        print(f"| {r:,} | {build:.3f} | {ens:.2f} | {alone:.1f} | {alone / ens:.1f}x |",
              flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
