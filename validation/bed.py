"""Case 6: a small bed of spheres settled with and without rolling friction.

``python validation/bed.py`` rewrites the initial state ``bed.data`` of the two bed decks
(it is deterministic: no random numbers, a quasi-random sequence).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from epsd3.analysis import measure
from validation.common import STORE, CaseReport, Check, Context, DeckRun, Frames, fmt, run_deck

KEY = "bed"
TITLE = "A bed of 400 spheres with and without rolling friction"
DECKS = ("bed_rmu0", "bed_rmu03")
QUICK = 5000         # steps: the fall and the first impacts (0.05 s)
SIDE = 0.035         # m, the box's walls at 0 and SIDE in x and y
TOLERANCE = 0.03     # the statistical contract of the bed (issue 3)

# The initial state: a simple cubic lattice (7 mm, 5 x 5 x 16) with lateral offsets of up to
# 0.3 mm and radii in [2, 3] mm, from the additive recurrences k * alpha mod 1 with the
# golden ratio and the R2 sequence's constants: reproducible anywhere, nothing touching.
LATTICE, SPACING, FIRST = (5, 5, 16), 0.007, 0.0035
ALPHA = (0.6180339887498949, 0.7548776662466927, 0.5698402909980532)


def write_data(path: Path) -> None:
    """Write the LIGGGHTS data file of the initial state (atom style granular)."""
    def frac(x: float) -> float:
        return x - math.floor(x)

    atoms = []
    k = 0
    for iz in range(LATTICE[2]):
        for iy in range(LATTICE[1]):
            for ix in range(LATTICE[0]):
                k += 1
                r = 0.002 + 0.001 * frac(k * ALPHA[0])
                x = FIRST + SPACING * ix + 0.0003 * (2.0 * frac(k * ALPHA[1]) - 1.0)
                y = FIRST + SPACING * iy + 0.0003 * (2.0 * frac(k * ALPHA[2]) - 1.0)
                z = FIRST + SPACING * iz
                atoms.append(f"{k} 1 {2.0 * r!r} 2500.0 {x!r} {y!r} {z!r}")
    lines = [f"LIGGGHTS data file: {k} spheres on a loose simple cubic lattice "
             "(validation/bed.py)", "", f"{k} atoms", "1 atom types",
             "-0.005 0.04 xlo xhi", "-0.005 0.04 ylo yhi", "-0.005 0.2 zlo zhi", "",
             "Atoms", "", *atoms, "", "Velocities", "",
             *(f"{i} 0 0 0 0 0 0" for i in range(1, k + 1))]
    path.write_text("\n".join(lines) + "\n")


@dataclass(frozen=True)
class Measured:
    stats: measure.BedStatistics | None  # the settled state (None: not reached in --quick)
    final: Frames | None
    t: np.ndarray                        # thermo times, s
    thermo: Frames
    atoms_end: float


def measure_run(run: DeckRun, which: str) -> Measured:
    files = run.epsd3 if which == "epsd3" else run.liggghts
    thermo = files["thermo"]
    final = files["final"] if files["final"].step.size else None
    stats = None
    if final is not None:
        x = np.stack([final[c][-1] for c in ("x", "y", "z")])
        stats = measure.bed_statistics(x, final["radius"][-1], area=SIDE * SIDE)
    return Measured(stats, final, thermo.step * run.dt, thermo, float(thermo["Atoms"][-1, 0]))


def _at(m: Measured, step: int, column: str) -> float | None:
    k = np.flatnonzero(m.thermo.step == step)
    return float(m.thermo[column][k[0], 0]) if k.size else None


def run(ctx: Context) -> CaseReport:
    runs = [run_deck(n, ctx, quick_steps=QUICK) for n in DECKS]
    rmus = [float(r.sim.tables.rmu[1, 1]) for r in runs]
    meas = [(measure_run(r, "epsd3"), measure_run(r, "liggghts")) for r in runs]
    n = runs[0].sim.particles.n
    checks: list[Check] = []
    why_stat = ("the settling is chaotic (round-off differences grow), so single trajectories "
                "part and only statistics compare; 3 % is the contract of issue 3 (the "
                "400-sphere pile of `tests/test_pile.py` agrees to 1 %)")
    for rmu, (me, ml) in zip(rmus, meas, strict=True):
        tag = f"rmu = {fmt(rmu)}"

        def stat(m: Measured, name: str) -> float | None:
            return None if m.stats is None else getattr(m.stats, name)

        ref = ml.stats  # LIGGGHTS' whole run is always there
        for name, label, unit in (("height", "bed height", "m"),
                                  ("solid_fraction", "solid fraction", ""),
                                  ("coordination", "contacts per sphere", "")):
            checks.append(Check(f"{label}, {tag}", "LIGGGHTS (statistical)",
                                getattr(ref, name) if ref else None, stat(me, name),
                                stat(ml, name), TOLERANCE, unit=unit, why=why_stat))
        for column, label, unit in (("KinEng", "kinetic energy", "J"), ("zmax", "max z", "m")):
            checks.append(Check(f"{label} at t = {fmt(QUICK * runs[0].dt, 's')}, {tag}",
                                "LIGGGHTS", _at(ml, QUICK, column), _at(me, QUICK, column),
                                _at(ml, QUICK, column), TOLERANCE, unit=unit,
                                why="the first impacts, before the collisions have mixed the "
                                    "spheres: the two runs have barely parted"))
        checks.append(Check(f"spheres in the box at the end, {tag}", "all", float(n),
                            me.atoms_end, ml.atoms_end, 0.0, kind="abs",
                            why="none may be lost through the walls"))
    (e0, l0), (e1, l1) = meas
    for name, label, limit in (("solid_fraction", "solid fraction", -2.0),
                               ("coordination", "contacts per sphere", -5.0)):
        def change(a: Measured, b: Measured, name: str = name) -> float | None:
            if a.stats is None or b.stats is None:
                return None
            return 100.0 * (getattr(b.stats, name) / getattr(a.stats, name) - 1.0)

        checks.append(Check(f"change of the {label}, rmu {fmt(rmus[0])} → {fmt(rmus[1])}",
                            "rolling resistance loosens the bed", None, change(e0, e1),
                            change(l0, l1), limit, kind="max", unit="%",
                            why="a clear effect, several times the 3 % statistical spread, "
                                "in both programs"))
    fig = _figure(ctx, rmus, meas, n)
    return CaseReport(KEY, TITLE, _body(rmus, runs[0], n), fig, _caption(), checks,
                      _notes(ctx.quick), runs)


def _body(rmus: list[float], r: DeckRun, n: int) -> str:
    return f"""\
{n} spheres (R uniform in [2, 3] mm, ρ 2500, Y = 5e6 Pa, e = 0.5, μ = 0.5, η_r = 0.3) fall from a
loose simple cubic lattice into a {fmt(SIDE * 1e3)} mm × {fmt(SIDE * 1e3)} mm box of five
primitive walls and settle for {fmt(r.full_steps * r.dt, 's')}, with rmu = {fmt(rmus[0])} and
rmu = {fmt(rmus[1])} (the setup of the reference run `pile_small_epsd3`, started from a data file
so that epsd3 runs the same deck). Decks:
[`bed_rmu0`](../validation/liggghts/bed_rmu0/in.bed_rmu0),
[`bed_rmu03`](../validation/liggghts/bed_rmu03/in.bed_rmu03); the initial state `bed.data` is
written by [`validation/bed.py`](../validation/bed.py).

There is no analytic solution; Ai et al. (2011) form a sandpile whose angle of repose grows
with rolling resistance, and in a box the same mechanism shows as a looser bed: fewer contacts
per sphere, lower solid fraction, higher bed. The measures (`measure.bed_statistics`, applied to
both final states): the height is the mean of the 25 highest sphere tops z + R, the solid
fraction the spheres' volume over the box cross-section times that height, the coordination
twice the touching sphere pairs over the number of spheres (walls not counted).
"""


def _caption() -> str:
    return ("Left and middle: highest centre and sphere contacts per sphere during the settling "
            "(thermo output every 1000 steps), epsd3 (lines) and LIGGGHTS (markers). Right: the "
            f"settled beds of epsd3 cut by the vertical mid-plane y = {SIDE / 2 * 1e3:g} mm "
            "(sphere sections).")


def _notes(quick: bool) -> str:
    if quick:
        return ("`--quick` runs the first 0.05 s of the fall only: the settled bed is not "
                "reached.")
    return ""


def _figure(ctx: Context, rmus: list[float], meas: list, n: int) -> str:
    import matplotlib.pyplot as plt
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle

    fig, axes = plt.subplots(1, 3, figsize=(10.0, 3.3), layout="constrained",
                             width_ratios=(1.0, 1.0, 1.1))
    for k, (rmu, (me, ml)) in enumerate(zip(rmus, meas, strict=True)):
        c = f"C{k}"
        for ax, column, scale in ((axes[0], "zmax", 1e3), (axes[1], "csum", 1.0 / n)):
            ax.plot(me.t, me.thermo[column][:, 0] * scale, color=c, lw=1.2,
                    label=f"epsd3, rmu = {fmt(rmu)}")
            ax.plot(ml.t, ml.thermo[column][:, 0] * scale, "o", ms=3, mfc="none", color=c,
                    label=f"LIGGGHTS, rmu = {fmt(rmu)}")
        if me.final is not None:  # the spheres' sections by the vertical plane y = SIDE/2
            x, y, z, r = (me.final[c][-1] for c in ("x", "y", "z", "radius"))
            cut = np.abs(y - SIDE / 2) < r
            section = np.sqrt(r[cut] ** 2 - (y[cut] - SIDE / 2) ** 2)
            shift = k * (SIDE + 0.005)
            axes[2].add_collection(PatchCollection(
                [Circle((xi + shift, zi), ri) for xi, zi, ri in
                 zip(x[cut], z[cut], section, strict=True)], facecolor=c, edgecolor="none"))
            axes[2].add_patch(plt.Rectangle((shift, 0.0), SIDE, 0.06, fill=False, lw=0.6))
            axes[2].text(shift + SIDE / 2, -0.004, f"rmu = {fmt(rmu)}", ha="center", fontsize=8)
    axes[0].set(xlabel="t (s)", ylabel="highest centre (mm)")
    axes[1].set(xlabel="t (s)", ylabel="contacts per sphere")
    axes[0].legend(fontsize=6)
    for ax in axes[:2]:
        ax.grid(alpha=0.3)
    if meas[0][0].final is not None:
        axes[2].set(xlim=(-0.002, 2 * SIDE + 0.007), ylim=(-0.006, 0.062), aspect="equal")
        axes[2].set_xticks([])
        axes[2].set_ylabel("z (m)")
    else:
        axes[2].text(0.5, 0.5, "settled bed not reached\nin --quick", ha="center",
                     va="center", transform=axes[2].transAxes)
        axes[2].set_axis_off()
    return ctx.figure(fig, KEY)


if __name__ == "__main__":
    for deck in DECKS:
        write_data(STORE / deck / "bed.data")
        print(f"wrote {STORE / deck / 'bed.data'}")
