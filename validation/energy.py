"""Case 7: the energy ledger closes within its derived bound, at two time steps.

The rolling sphere, the pair and the 400-sphere bed are the decks of cases 1, 5 and 6 run by
``epsd3 run`` with the ledger's thermo keywords; the 400-sphere pile of ``tests/test_pile.py``
is built from its LIGGGHTS initial state (its deck draws random numbers, which ``epsd3 run``
does not). Each runs the same simulated time at dt and dt/2 (``docs/energy.md``).
"""

from __future__ import annotations

import io
import re
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from epsd3.dem.fixes import Gravity
from epsd3.dem.model import ContactModel
from epsd3.dem.neighbors import NeighborSettings
from epsd3.dem.particles import Particles
from epsd3.dem.simulation import Simulation
from epsd3.dem.walls import PlaneWall
from epsd3.liggghts.script import run_script
from epsd3.material.properties import PropertyRegistry
from epsd3.testing.reference_case import reference
from validation.common import STORE, CaseReport, Check, Context, fmt

KEY = "energy"
TITLE = "The energy ledger closes within its bound at two time steps"
PILE = reference("pile_small_epsd3")
ROWS = 40  # ledger rows per run (for the figure)
#: scene -> (label, deck or None for the pile, dt in s, simulated time full / quick in s)
SCENES = {
    "rolling": ("sphere rolling to rest (case 1)", "rolling", 1e-5, (0.05, 0.01)),
    "pair": ("two spheres pressed by F0, rolling and twisting (case 5)", "pair_mixed_off", 1e-5,
             (0.02, 0.005)),
    "bed": ("400-sphere bed falling, rmu 0.3 (case 6)", "bed_rmu03", 1e-5, (0.05, 0.03)),
    "pile": ("400-sphere pile of tests/test_pile.py", None, 1e-5, (0.05, 0.03)),
}
LEDGER = ("ledger_energy", "ledger_dissipated", "ledger_supplied", "ledger_residual",
          "ledger_bound")


@dataclass(frozen=True)
class Books:
    """The ledger of one run at its thermo rows (J), and the run's wall time."""

    dt: float
    t: np.ndarray
    energy: np.ndarray
    dissipated: np.ndarray
    supplied: np.ndarray
    residual: np.ndarray
    bound: np.ndarray
    seconds: float


def _deck_books(deck: str, dt: float, steps: int) -> Books:
    """Run ``deck`` by ``epsd3 run`` at ``dt`` for ``steps`` steps with the ledger's thermo."""
    folder = STORE / deck
    text = (folder / f"in.{deck}").read_text()
    text = re.sub(r"^timestep .*$", f"timestep {dt!r}", text, flags=re.M)
    text = re.sub(r"^thermo(_style|_modify)? .*$\n", "", text, flags=re.M)
    *head, last = re.split(r"^run \d+\s*$", text, flags=re.M)
    every = max(steps // ROWS, 1)
    text = "run 0\n".join(head[:-1]) + head[-1] + (
        f"thermo_style custom step {' '.join(LEDGER)}\nthermo_modify format float %.17g\n"
        f"thermo {every}\nrun {steps}\n") + last
    with tempfile.TemporaryDirectory() as tmp:
        for f in folder.iterdir():
            if f.suffix == ".data":
                (Path(tmp) / f.name).write_bytes(f.read_bytes())
        path = Path(tmp) / f"in.{deck}"
        path.write_text(text)
        t0 = time.perf_counter()
        block = run_script(path, log=io.StringIO()).thermo[-1]
        seconds = time.perf_counter() - t0
    step = block.column("step")
    return Books(dt, (step - step[0]) * dt, *(block.column(k) for k in LEDGER), seconds)


def _pile_books(dt: float, steps: int) -> Books:
    """The pile from its LIGGGHTS initial state (``initial.csv``) at ``dt``."""
    ini, case = PILE.outputs["initial"], PILE.case
    p = Particles.spheres(np.stack([ini["x"], ini["y"], ini["z"]]), ini["radius"],
                          mass=ini["mass"], v=np.stack([ini["vx"], ini["vy"], ini["vz"]]),
                          omega=np.stack([ini["omegax"], ini["omegay"], ini["omegaz"]]),
                          type=ini["type"].astype(int), id=ini["id"].astype(int))
    walls = [PlaneWall(w["plane"], w["offset"], w["material_type"]) for w in case["walls"]]
    sim = Simulation(p, PropertyRegistry.from_liggghts(PILE.deck_path),
                     ContactModel(), dt=dt, neighbor=NeighborSettings(skin=0.001), energy=True,
                     fixes=[Gravity.liggghts(9.81, (0.0, 0.0, -1.0)), *walls])
    t0 = time.perf_counter()
    e = sim.run(steps, record_every=max(steps // ROWS, 1), guard=False).energy
    seconds = time.perf_counter() - t0
    return Books(dt, (e.step - e.step[0]) * dt, e.energy, e.dissipated, e.supplied,
                 e.residual, e.bound, seconds)


def books(scene: str, dt: float, quick: bool) -> Books:
    """The ledger of ``scene`` at ``dt`` over its simulated time."""
    _, deck, _, times = SCENES[scene]
    steps = round(times[quick] / dt)
    return _pile_books(dt, steps) if deck is None else _deck_books(deck, dt, steps)


def run(ctx: Context) -> CaseReport:
    results = {}
    for scene, (_, _, dt, _) in SCENES.items():
        results[scene] = (books(scene, dt, ctx.quick), books(scene, dt / 2, ctx.quick))
        ctx.log(f"[energy] {scene}: {sum(b.seconds for b in results[scene]):.1f} s")
    checks = []
    for scene, (coarse, fine) in results.items():
        label = SCENES[scene][0]
        for b in (coarse, fine):
            checks.append(Check(
                f"{label}: max |residual| / bound, dt = {fmt(b.dt, 's')}",
                "≤ 1 (the derived bound)", None, float(np.max(np.abs(b.residual) / b.bound)),
                None, 1.0, kind="max",
                why="the residual is the integrator's own error, which the bound (end terms "
                    "of the Verlet identity + trapezoid error of the normal springs + "
                    "round-off) contains by construction"))
        checks.append(Check(
            f"{label}: residual(dt) / residual(dt/2)", "4 (velocity Verlet: second order)",
            4.0, abs(coarse.residual[-1] / fine.residual[-1]), None, 0.25,
            why="second order in dt: the residual is a sum of dt^2 terms (end terms, "
                "trapezoid errors); in the beds each impact starts at its own phase between "
                "two steps, which scatters the ratio (measured 3.96 to 4.07): [3, 5]"))
        checks.append(Check(
            f"{label}: |residual| / dissipated, dt/2 (information)", "the books' precision",
            None, abs(fine.residual[-1]) / fine.dissipated[-1] if fine.dissipated[-1] else None,
            None, None, kind="max"))
    return CaseReport(KEY, TITLE, _body(results), _figure(ctx, results), _caption(), checks,
                      _notes(results))


def _body(results: dict[str, tuple[Books, Books]]) -> str:
    rows = "\n".join(
        f"| {SCENES[s][0]} | {fmt(c.t[-1], 's')} | {fmt(c.energy[0], 'J')} | "
        f"{fmt(c.dissipated[-1], 'J')} | {fmt(c.supplied[-1], 'J')} | "
        f"{c.residual[-1]:.3e} / {f.residual[-1]:.3e} | {c.bound[-1]:.3e} / {f.bound[-1]:.3e} |"
        for s, (c, f) in results.items())
    return f"""\
The energy ledger (`Simulation(..., energy=True)`, or the `ledger_*` thermo keywords of
`epsd3 run`; [the derivation](energy.md)) books every step the kinetic, gravitational and
stored elastic energy and the work of each mechanism: the normal, tangential and rolling
springs, dashpots and slips, the stiffening of the incremental springs, walls and external
forces. The closure `residual = E − E0 + dissipated − supplied` is the integrator's error,
and the ledger states a bound on it. Four scenes at dt and dt/2 over the same simulated time
(the rolling sphere, the pair and the bed are the decks of cases 1, 5 and 6 run by `epsd3 run`
with `thermo_style custom step {' '.join(LEDGER)}`; the pile is built from its LIGGGHTS
initial state):

| scene | time | E0 | dissipated | supplied | residual dt / dt/2 (J) | bound dt / dt/2 (J) |
|---|---|---|---|---|---|---|
{rows}

`supplied` is the work of the pair's central forces (`fix addforce`), and the stiffening of
the Hertz springs and the wall lever of the rolling law ([energy.md](energy.md)): energy no
force supplies.
"""


def _caption() -> str:
    return ("|residual| (lines) and its bound (dashed) over time, at dt (dark) and dt/2 "
            "(light), for each scene.")


def _notes(results: dict[str, tuple[Books, Books]]) -> str:
    seconds = sum(b.seconds for pair in results.values() for b in pair)
    return (f"The eight runs took {seconds:.0f} s with the ledger on. LIGGGHTS has no "
            "ledger to compare with (its `computeDissipatedEnergy` and "
            "`computeElasticPotential` store per-contact forces for a fix that 3.8.0 does "
            "not contain; [energy.md](energy.md)), so this case has no LIGGGHTS column.")


def _figure(ctx: Context, results: dict[str, tuple[Books, Books]]) -> str:
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 4, figsize=(10.0, 2.8), layout="constrained")
    for ax, (scene, pair) in zip(axes, results.items(), strict=True):
        for b, color in zip(pair, ("tab:blue", "tab:cyan"), strict=True):
            ax.semilogy(b.t[1:], np.abs(b.residual[1:]) + 1e-300, color=color,
                        label=f"dt = {b.dt:g} s")
            ax.semilogy(b.t[1:], b.bound[1:], color=color, ls="--")
        ax.set_title(scene, fontsize=9)
        ax.set_xlabel("t [s]")
    axes[0].set_ylabel("|residual|, bound [J]")
    axes[0].legend(fontsize=7)
    return ctx.figure(fig, "energy")
