"""Cost per replica-step of an ensemble of rolling spheres against the same runs alone.

Run from the project root::

    python benchmarks/bench_ensemble.py                       # R = 1, 10, 100, 1000
    python benchmarks/bench_ensemble.py --replicas 1,10 --steps 500 --lone 3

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
import sys
import time
import warnings

import numpy as np

from epsd3.analysis.scenes import rolling_sphere
from epsd3.dem.ensemble import Ensemble
from epsd3.dem.simulation import Simulation
from epsd3.errors import TimestepWarning


def scenes(r: int) -> list[Simulation]:
    """R rolling spheres, rmu from 0 to 0.5, their time-step check taken as done."""
    sims = [rolling_sphere(rmu=float(rmu)) for rmu in np.linspace(0.0, 0.5, r)]
    for sim in sims:
        sim._timestep_checked = True
    return sims


def time_row(r: int, steps: int, lone: int) -> tuple[float, float, float]:
    """(build s, ensemble us per replica-step, lone us per replica-step) of one round."""
    sims = scenes(r)
    t0 = time.perf_counter()
    ens = Ensemble(sims)
    t1 = time.perf_counter()
    ens.run(steps, record_every=steps, guard=True)
    t2 = time.perf_counter()
    alone = scenes(r)[:: max(1, r // lone)][:lone]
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
    args = parser.parse_args(argv)
    sizes = [int(s) for s in args.replicas.split(",")]
    warnings.simplefilter("ignore", TimestepWarning)
    print(f"rolling sphere, {args.steps} steps, best of {args.repeat}; NumPy {np.__version__}")
    print("| replicas | build (s) | ensemble (us/replica-step) | alone (us/replica-step) "
          "| speed-up |")
    print("|---:|---:|---:|---:|---:|")
    for r in sizes:
        rounds = [time_row(r, args.steps, args.lone) for _ in range(args.repeat)]
        build, ens, alone = (min(x) for x in zip(*rounds, strict=True))
        print(f"| {r:,} | {build:.3f} | {ens:.2f} | {alone:.1f} | {alone / ens:.1f}x |",
              flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
