"""A 1,000-point rmu sweep of the rolling sphere: one epsd3 ensemble against 1,000 LIGGGHTS runs.

Run from the project root (``liggghts`` on PATH for its row)::

    python benchmarks/bench_sweep.py                 # 1000 points (about 10 min of CPU)
    python benchmarks/bench_sweep.py --points 40     # quicker

The scene is :func:`epsd3.analysis.scenes.rolling_sphere` at ``v0 = 0.1`` m/s (rolling without
slip, dt = 1e-5 s) for ``rmu`` spread evenly over [0.05, 0.5], every point run for the same
number of steps: 1.1 times the analytic stopping time of the smallest rmu, ``v0 / (5/7 rmu
g)``, so that every sphere stops. Three timings, in the same run, one after the other:

1. :func:`epsd3.analysis.sweep.sweep` in this process (one core): all points as one
   ensemble (``chunk_size`` = the number of points), the stopping distance and the final
   position of each;
2. ``liggghts`` running the same deck once per point, one run after the other, each a new
   process (``liggghts -in in.bench_sweep -var rmu R``: the start-up is paid, as a user
   running the decks pays it); the wall time of each process summed;
3. the sweep of 1 on a :class:`concurrent.futures.ProcessPoolExecutor` of 2 workers (two
   chunks of an ensemble each, both cores).

The final x of every point of epsd3 and LIGGGHTS is compared (printed with 17 digits by the
deck: they are the same bits when the stepper is LIGGGHTS'). Prints the wall times, the
ratios and a Markdown row for ``docs/performance.md``. Never asserts anything.
"""

from __future__ import annotations

import argparse
import functools
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from epsd3.analysis.scenes import G, rolling_sphere
from epsd3.analysis.sweep import SweepTable, sweep

V0, DT, RADIUS = 0.1, 1e-5, 0.01
RMU_RANGE = (0.05, 0.5)

DECK = """atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region domain block -1.0 1.0 -1.0 1.0 -0.1 0.5 units box
create_box 1 domain
neighbor 0.002 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 10000000.0
fix m2 all property/global poissonsRatio peratomtype 0.3
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix m4 all property/global coefficientFriction peratomtypepair 1 0.5
fix m5 all property/global coefficientRollingFriction peratomtypepair 1 ${{rmu}}
fix m6 all property/global coefficientRollingViscousDamping peratomtypepair 1 0.3
fix m7 all property/global rollingStiffness scalar 2.25
pair_style gran model hertz tangential history rolling_friction epsd3
pair_coeff * *
timestep {dt!r}
fix gravi all gravity 9.81 vector 0.0 0.0 -1.0
fix zwall all wall/gran model hertz tangential history rolling_friction epsd3 &
    primitive type 1 zplane 0.0
create_atoms 1 single 0.0 0.0 {z!r} units box
set atom 1 diameter {d!r} density 2500.0 vx {v0!r} vy 0.0 vz 0.0 &
    omegax 0.0 omegay {w!r} omegaz 0.0
fix integr all nve/sphere
variable x equal x[1]
thermo_style custom step v_x
thermo_modify format float %.17g
thermo {steps}
run {steps}
"""


def steps_to_stop(rmu_min: float) -> int:
    """1.1 times the analytic stopping time ``v0 / (5/7 rmu g)`` of the smallest rmu, in steps."""
    return math.ceil(1.1 * V0 / (5.0 / 7.0 * rmu_min * G) / DT)


def final_x(sim, traj) -> float:  # an observable: (Simulation, Trajectory) -> float
    """x of the sphere at the end of the run, m."""
    return float(traj.x[-1, 0, 0])


def epsd3_sweep(rmus: np.ndarray, steps: int, executor: object = None,
                chunk: int | None = None) -> tuple[float, SweepTable]:
    scene = functools.partial(rolling_sphere, v0=V0, dt=DT)
    start = time.perf_counter()
    table = sweep(scene, {"rmu": rmus}, {"stop": "stopping_distance", "x": final_x},
                  steps=steps, record_every=100, executor=executor, chunk_size=chunk)
    return time.perf_counter() - start, table


def liggghts_runs(rmus: np.ndarray, steps: int) -> tuple[float, np.ndarray]:
    """Wall time of one ``liggghts`` process per point, one after the other, and final x."""
    z = float(rolling_sphere(v0=V0, dt=DT).particles.x[2, 0])
    folder = Path(tempfile.mkdtemp(prefix="epsd3-bench-sweep-"))
    try:
        deck = folder / "in.bench_sweep"
        deck.write_text(DECK.format(dt=DT, z=z, d=2 * RADIUS, v0=V0, w=V0 / RADIUS,
                                    steps=steps))
        xs, total = [], 0.0
        for rmu in rmus:
            start = time.perf_counter()
            out = subprocess.run(["liggghts", "-in", deck.name, "-var", "rmu", repr(float(rmu)),
                                  "-log", "none"], cwd=folder, capture_output=True, text=True,
                                 check=True).stdout
            total += time.perf_counter() - start
            rows = [line.split() for line in out.splitlines()]
            xs.append(next(float(r[1]) for r in reversed(rows)
                           if len(r) == 2 and r[0] == str(steps)))
        return total, np.array(xs)
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=1000)
    args = parser.parse_args()
    rmus = np.linspace(*RMU_RANGE, args.points)
    steps = steps_to_stop(RMU_RANGE[0])
    print(f"{args.points} points, rmu in {RMU_RANGE}, v0 = {V0} m/s, dt = {DT} s, {steps} steps "
          f"each ({args.points * steps:.3g} replica-steps)")
    t_ens, table = epsd3_sweep(rmus, steps, chunk=args.points)
    print(f"epsd3 sweep, one ensemble, one core: {t_ens:.1f} s "
          f"({t_ens / (args.points * steps) * 1e6:.2f} us per replica-step)")
    t_lig = math.nan
    if shutil.which("liggghts"):
        t_lig, x_lig = liggghts_runs(rmus, steps)
        diff = np.abs(x_lig - table["x"]).max()
        print(f"LIGGGHTS, {args.points} runs one after another: {t_lig:.1f} s "
              f"({t_lig / args.points * 1e3:.1f} ms per run, start-up included); "
              f"max |x_epsd3 - x_LIGGGHTS| = {diff:.3g} m")
    else:
        print("LIGGGHTS: not on PATH, not run")
    with ProcessPoolExecutor(2) as pool:
        t_pool, pooled = epsd3_sweep(rmus, steps, executor=pool)
    print(f"epsd3 sweep, process pool of 2 (two ensembles): {t_pool:.1f} s; same table as "
          f"in-process: {pooled.identical(table)}")
    print(f"stopping distance: {table['stop'].min():.6g} .. {table['stop'].max():.6g} m "
          f"({int(np.isnan(table['stop']).sum())} never stopped)")
    print()
    print("| points x steps | LIGGGHTS, runs one after another | epsd3 ensemble, 1 core | "
          "ratio | epsd3, 2 cores (process pool) | ratio |")
    print("|---|---|---|---|---|---|")
    print(f"| {args.points} x {steps} | {t_lig:.1f} s | {t_ens:.1f} s | {t_lig / t_ens:.1f}x | "
          f"{t_pool:.1f} s | {t_lig / t_pool:.1f}x |")


if __name__ == "__main__":
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    sys.exit(main())
