"""Case 8: the angle of repose of a poured heap against rolling friction (Ai et al. 2011).

400 spheres are poured from a small inlet onto a floor made rough by a layer of frozen spheres;
the angle of repose of the heap at rest is fitted to its free surface
(:func:`epsd3.analysis.measure.repose_angle`) for rmu = 0 to 0.5, three insertion seeds each,
with epsd3 and LIGGGHTS on the same decks. ``python validation/heap.py`` rewrites the 18 decks
``validation/liggghts/heap_rmu*_s*/in.heap_rmu*_s*`` from :data:`DECK` (they differ in the two
``variable ... index`` lines only).
"""

from __future__ import annotations

import itertools
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from epsd3.analysis import measure
from validation.common import (
    STORE,
    CaseReport,
    Check,
    Context,
    DeckRun,
    Frames,
    fmt,
    max_relative_difference,
    run_deck,
)

KEY = "heap"
TITLE = "The angle of repose of a poured heap against rolling friction"
RMUS = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5)
#: insertion seeds (primes > 10000, all different from the templates' and the distribution's:
#: LIGGGHTS' own suggestions)
SEEDS = (67867967, 86028121, 86028157)
QUICK = 2000        # steps of --quick: the first spheres fall, no heap yet
FLOOR = 0.004       # m, top of the floor spheres (centres at z = 0, d = 8 mm)
DENSITY = 2500.0    # kg/m^3
REST = 1e-6         # at rest: kinetic energy below REST * (heap mass) g (mean diameter)
G = 9.81
SNAPSHOT = "final.dump"

DECK = """\
# epsd3 validation deck {name}: a heap of 400 spheres poured onto a rough floor,
# rmu = {rmu}, insertion seed {seed} (validation/heap.py writes the 18 decks of the sweep).
# Run in this folder: liggghts -in in.{name}  (epsd3: epsd3 run in.{name})
atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
variable rmu index {rmu}
variable seed index {seed}
region domain block -0.13 0.13 -0.13 0.13 -0.02 0.15 units box
create_box 2 domain
neighbor 0.002 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 5e6 5e6
fix m2 all property/global poissonsRatio peratomtype 0.3 0.3
fix m3 all property/global coefficientRestitution peratomtypepair 2 0.5 0.5 0.5 0.5
fix m4 all property/global coefficientFriction peratomtypepair 2 0.5 0.5 0.5 0.5
fix m5 all property/global coefficientRollingFriction peratomtypepair 2 &
    ${{rmu}} ${{rmu}} ${{rmu}} ${{rmu}}
fix m6 all property/global coefficientRollingViscousDamping peratomtypepair 2 0.3 0.3 0.3 0.3
fix m7 all property/global rollingStiffness scalar 2.25
pair_style gran model hertz tangential history rolling_friction epsd3
pair_coeff * *
timestep 5e-5
# the rough floor: a disc (R = 12 cm) of frozen spheres (d = 8 mm, type 1) on a square
# lattice of 8.8 mm, left out of nve/sphere; a poured sphere cannot pass its 0.8 mm gaps
lattice sc 0.0088
region floordisc cylinder z 0.0 0.0 0.12 -0.001 0.001 units box
create_atoms 1 region floordisc
set type 1 diameter 0.008 density 2500
group floor type 1
# the poured spheres (type 2): R = 4.5 and 5.5 mm in equal numbers, 600 per second from an
# inlet (R = 2.5 cm, 7-11 cm above the floor) at 0.5 m/s downwards, until 400 are in
group flow type 2
fix pts1 all particletemplate/sphere 15485867 atom_type 2 density constant 2500 &
    radius constant 0.0045
fix pts2 all particletemplate/sphere 32452867 atom_type 2 density constant 2500 &
    radius constant 0.0055
fix pdd all particledistribution/discrete 49979693 2 pts1 0.5 pts2 0.5
region inlet cylinder z 0.0 0.0 0.025 0.07 0.11 units box
fix ins flow insert/rate/region seed ${{seed}} distributiontemplate pdd nparticles 400 &
    particlerate 600 insert_every 500 overlapcheck yes all_in yes vel constant 0.0 0.0 -0.5 &
    region inlet ntry_mc 10000
fix gravi all gravity 9.81 vector 0.0 0.0 -1.0
fix integr flow nve/sphere
compute rke all erotate/sphere
compute zmax flow reduce max z
thermo_style custom step atoms ke c_rke c_zmax
thermo_modify lost ignore format float %.9g
thermo 1000
# 0.67 s of pouring, then 1.13 s to come to rest (spheres rolling off the floor are lost)
run 36000
write_dump flow custom {snapshot} id radius x y z modify sort id format "%d %.9g %.9g %.9g %.9g"
"""


def deck_name(rmu: float, seed_index: int) -> str:
    """The folder (and deck) name of one point of the sweep: ``heap_rmu03_s2``."""
    return f"heap_rmu{f'{rmu:g}'.replace('.', '')}_s{seed_index + 1}"


def write_decks() -> list[Path]:
    """Write the 18 decks of the sweep from :data:`DECK`; returns their paths."""
    paths = []
    for rmu in RMUS:
        for k, seed in enumerate(SEEDS):
            name = deck_name(rmu, k)
            (STORE / name).mkdir(parents=True, exist_ok=True)
            path = STORE / name / f"in.{name}"
            path.write_text(DECK.format(name=name, rmu=f"{rmu:g}", seed=seed, snapshot=SNAPSHOT))
            paths.append(path)
    return paths


@dataclass(frozen=True)
class Measured:
    """One heap at rest (None fields: not reached in ``--quick``)."""

    repose: measure.Repose | None
    final: Frames | None
    kinetic: float      # J, translational kinetic energy at the last thermo row
    rest_scale: float   # J, heap mass x g x mean diameter
    spheres: int        # poured spheres left on the floor


def measure_run(run: DeckRun, which: str) -> Measured:
    files = run.epsd3 if which == "epsd3" else run.liggghts
    thermo = files["thermo"]
    kinetic = float(thermo["KinEng"][-1, 0]) if thermo.step.size else math.nan
    final = files.get("final")
    if final is None or not final.step.size or final.step[-1] != run.full_steps:
        return Measured(None, None, kinetic, math.nan, 0)
    x = np.stack([final[c][-1] for c in ("x", "y", "z")])
    r = final["radius"][-1]
    mass = float((DENSITY * 4.0 / 3.0 * np.pi * r**3).sum())
    return Measured(measure.repose_angle(x, r, floor=FLOOR), final, kinetic,
                    mass * G * 2.0 * float(r.mean()), int(r.size))


@dataclass(frozen=True)
class Point:
    """The three seeds of one rmu, for one program."""

    angles: np.ndarray   # degrees, per seed

    @property
    def mean(self) -> float:
        return float(self.angles.mean())

    @property
    def sem(self) -> float:
        """Standard error of the mean over the seeds, degrees."""
        return float(self.angles.std(ddof=1) / math.sqrt(self.angles.size))


def run(ctx: Context) -> CaseReport:
    runs = {(rmu, k): run_deck(deck_name(rmu, k), ctx, quick_steps=QUICK, snapshots=(SNAPSHOT,))
            for rmu in RMUS for k in range(len(SEEDS))}
    meas = {key: (measure_run(r, "epsd3"), measure_run(r, "liggghts")) for key, r in runs.items()}
    done = all(m.repose is not None for pair in meas.values() for m in pair)
    points = None
    if done:
        points = {rmu: tuple(Point(np.array([meas[rmu, k][w].repose.angle
                                             for k in range(len(SEEDS))])) for w in (0, 1))
                  for rmu in RMUS}
    checks = _checks(runs, meas, points)
    fig = _figure(ctx, meas, points)
    return CaseReport(KEY, TITLE, _body(runs[RMUS[0], 0]), fig, _caption(), checks,
                      _notes(ctx.quick, meas, points), list(runs.values()))


def _difference(run: DeckRun, stem: str, steps: int | None = None) -> float | None:
    """Largest epsd3-vs-LIGGGHTS difference of one file (up to ``steps``), each column scaled
    by its maximum; None when the two runs kept different spheres (or the file is empty)."""
    ours, theirs = run.epsd3[stem], run.liggghts[stem]
    if steps is not None:
        ours, theirs = ours.upto(steps), theirs.upto(steps)
    if not theirs.step.size or ours.data.shape != theirs.data.shape:
        return None
    return max_relative_difference(ours, theirs)


def _checks(runs: dict, meas: dict, points: dict | None) -> list[Check]:
    early = [_difference(r, "thermo", QUICK) for r in runs.values()]
    checks: list[Check] = [Check(
        f"thermo output of the first {QUICK} steps (spheres, kinetic energies, highest "
        "centre), largest of 18", "LIGGGHTS", None, None, None, 1e-8, kind="agree",
        difference=None if None in early else max(early),
        why="the pour's first 0.1 s (the floor, four insertions, the first impacts) is "
            "deterministic: LIGGGHTS' thermo digits (%.9g: half a unit of the 9th digit, "
            "5e-10 of a value) with a margin")]
    if points is not None:
        final = [_difference(r, "final") for r in runs.values()]
        same = [d for d in final if d is not None]
        checks.append(Check(
            f"final positions and radii, largest of the {len(same)} of 18 runs that kept the "
            "same spheres", "LIGGGHTS (information)", None, None, None, None, kind="agree",
            difference=max(same) if same else None,
            why="information: a heap is chaotic and the runs may part; the criterion is the "
                "agreement of the angles within their scatter"))
    why_agree = ("the criterion of the issue: the two programs' means agree within their "
                 "seed-to-seed scatter, two combined standard errors 2 √(s_e² + s_L²) (s: the "
                 "standard error of the mean of three seeds; the usual two-sided 95 % "
                 "criterion); the runs need not be identical (a heap is chaotic)")
    for rmu in RMUS:
        e, lg = points[rmu] if points else (None, None)
        checks.append(Check(
            f"mean angle of repose, rmu = {fmt(rmu)}", "LIGGGHTS (statistical)",
            lg.mean if lg else None, e.mean if e else None, lg.mean if lg else None,
            2.0 * math.hypot(e.sem, lg.sem) if points else None, kind="abs", unit="°",
            why=why_agree))
    rise = fall = None
    if points:
        rise = [points[RMUS[-1]][w].mean - points[RMUS[0]][w].mean for w in (0, 1)]
        noise = max(math.hypot(points[RMUS[-1]][w].sem, points[RMUS[0]][w].sem) for w in (0, 1))
        fall = [max(points[a][w].mean - points[b][w].mean for a, b in itertools.pairwise(RMUS))
                for w in (0, 1)]
        step_noise = max(math.hypot(points[a][w].sem, points[b][w].sem)
                         for a, b in itertools.pairwise(RMUS) for w in (0, 1))
    checks.append(Check(
        f"rise of the angle, rmu {fmt(RMUS[0])} → {fmt(RMUS[-1])}",
        "steeper with rolling friction (Ai et al. 2011)", None,
        rise[0] if rise else None, rise[1] if rise else None,
        3.0 * noise if rise else None, kind="min", unit="°",
        why="at least three standard errors of the difference of the two means (the larger "
            "of the two programs'): a rise the seed scatter cannot make"))
    checks.append(Check(
        "largest fall of the mean angle from one rmu to the next", "non-decreasing within "
        "the scatter", None, fall[0] if fall else None, fall[1] if fall else None,
        2.0 * step_noise if fall else None, kind="max", unit="°",
        why="the trend of Ai et al. (2011) is monotonic; a fall of up to two standard errors "
            "of a difference (the largest over the neighbouring pairs and programs) is scatter"))
    ratios = [[m.kinetic / m.rest_scale for pair in meas.values() if (m := pair[w]).repose]
              for w in (0, 1)]
    checks.append(Check(
        "kinetic energy at the end / (heap mass × g × mean diameter), largest of 18",
        "the heaps are at rest", None, max(ratios[0]) if ratios[0] else None,
        max(ratios[1]) if ratios[1] else None, REST, kind="max",
        why="the criterion of rest: a millionth of the energy of lifting the heap by one "
            "diameter"))
    return checks


def _body(first: DeckRun) -> str:
    return f"""\
Ai et al. (2011) form a sandpile whose angle of repose grows with the rolling friction
coefficient and levels off. Here 400 spheres (R = 4.5 and 5.5 mm in equal numbers, ρ 2500,
Y = 5e6 Pa, ν = 0.3, e = 0.5, μ = 0.5, η_r = 0.3, epsd3 with `rollingStiffness 2.25`) are poured
by `fix insert/rate/region` from an inlet (R = 2.5 cm, 7-11 cm above the floor, 600 spheres/s
at 0.5 m/s downwards) onto a rough floor: a disc (R = 12 cm) of {first.sim.particles.n - 400}
frozen spheres (d = 8 mm on a square lattice of 8.8 mm, a group left out of `nve/sphere`).
Pouring takes 0.67 s; the deck runs {fmt(first.full_steps * first.dt, 's')}
({first.full_steps} steps of {fmt(first.dt, 's')}, 0.1 of the floor spheres' Rayleigh time as
`epsd3 check` reports) and writes the positions of the poured spheres with `write_dump`. The
sweep: rmu = {", ".join(fmt(r) for r in RMUS)} (all type pairs), three insertion seeds each,
18 decks written by [`validation/heap.py`](../validation/heap.py) (e.g.
[`heap_rmu03_s1`](../validation/liggghts/heap_rmu03_s1/in.heap_rmu03_s1)), each run by both
programs.

**The fit** (`epsd3.analysis.measure.repose_angle`, the same for both programs): the plan is
cut into square columns one mean diameter (1 cm) wide; a column's surface height is its highest
sphere top z + R above the floor's top (z = 4 mm). A first least-squares line of surface height
against the distance of that sphere from the inlet's axis, through the columns whose heights lie
between 20 % and 80 % of the heap height, gives the distances where the slope is; the angle is
atan of the slope of the line refitted through all the columns at those distances (selecting by
distance, not by height, keeps the roughness of the surface from flattening the line; the unit
tests in `tests/test_heap.py` recover cones of known angle exactly, and rough ones within three
standard errors). The rounded apex under the inlet and the ragged toe of single spheres spread
on the floor are left out. The fit's own standard error (from the line's residuals, about 1°)
is the roughness of a heap 4-5 diameters high.
"""


def _caption() -> str:
    return ("Left: the angle of repose against rmu, mean of three seeds with its standard error "
            "(bars), epsd3 and LIGGGHTS (offset sideways for legibility), single seeds as "
            "small dots. Middle: the surface columns fitted (points) and the fitted lines of "
            "epsd3's first seed at each rmu. Right: epsd3's heaps at rmu = 0 and 0.5 (first "
            "seed) cut by the vertical plane y = 0 (sphere sections; the floor grey).")


def _notes(quick: bool, meas: dict, points: dict | None) -> str:
    if quick or points is None:
        return ("`--quick` runs the first 0.1 s of the pour only: no heap yet, the checks are "
                "not run.")
    rows = ["| rmu | epsd3: seeds (°) | mean ± s.e. | LIGGGHTS: seeds (°) | mean ± s.e. | "
            "spheres on the floor (epsd3 / LIGGGHTS, of 400) |", "|---|---|---|---|---|---|"]
    for rmu in RMUS:
        e, lg = points[rmu]
        left = [f"{meas[rmu, k][0].spheres} / {meas[rmu, k][1].spheres}" for k in range(3)]
        rows.append(f"| {fmt(rmu)} | {', '.join(f'{a:.1f}' for a in e.angles)} | "
                    f"{e.mean:.2f} ± {e.sem:.2f} | {', '.join(f'{a:.1f}' for a in lg.angles)} | "
                    f"{lg.mean:.2f} ± {lg.sem:.2f} | {'; '.join(left)} |")
    return "The angles per seed:\n\n" + "\n".join(rows) + "\n"


def _figure(ctx: Context, meas: dict, points: dict | None) -> str:
    import matplotlib.pyplot as plt
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle

    fig, axes = plt.subplots(1, 3, figsize=(11.0, 3.4), layout="constrained",
                             width_ratios=(1.0, 1.0, 1.4))
    if points is None:
        for ax in axes:
            ax.set_axis_off()
        axes[1].text(0.5, 0.5, "no heap yet in --quick", ha="center", va="center",
                     transform=axes[1].transAxes)
        return ctx.figure(fig, KEY)
    rmu = np.array(RMUS)
    for w, (label, marker, shift) in enumerate((("epsd3", "o", -0.006),
                                                ("LIGGGHTS", "s", 0.006))):
        mean = [points[r][w].mean for r in RMUS]
        sem = [points[r][w].sem for r in RMUS]
        axes[0].errorbar(rmu + shift, mean, yerr=sem, fmt=marker + "-", ms=4, capsize=3,
                         color=f"C{w}", label=label)
        for r in RMUS:
            axes[0].plot(np.full(len(SEEDS), r + 2 * shift), points[r][w].angles, ".",
                         ms=3, color=f"C{w}", alpha=0.5)
    axes[0].set(xlabel="rmu", ylabel="angle of repose (°)")
    axes[0].legend(fontsize=7)
    for k, r in enumerate(RMUS):
        rep = meas[r, 0][0].repose
        axes[1].plot(rep.radius * 1e3, rep.surface * 1e3, ".", ms=2, color=f"C{k}")
        line = np.array([rep.radius.min(), rep.radius.max()])
        mid = rep.surface.mean() - math.tan(math.radians(rep.angle)) * (line - rep.radius.mean())
        axes[1].plot(line * 1e3, mid * 1e3, color=f"C{k}", lw=1.2,
                     label=f"rmu {fmt(r)}: {rep.angle:.1f}°")
    axes[1].set(xlabel="distance from the axis (mm)", ylabel="surface height (mm)")
    axes[1].legend(fontsize=6)
    for ax in axes[:2]:
        ax.grid(alpha=0.3)
    for k, r in enumerate((RMUS[0], RMUS[-1])):
        final = meas[r, 0][0].final
        x, y, z, rad = (final[c][-1] for c in ("x", "y", "z", "radius"))
        cut = np.abs(y) < rad
        section = np.sqrt(rad[cut] ** 2 - y[cut] ** 2)
        base = 0.07 * k  # the second heap drawn above the first
        axes[2].add_collection(PatchCollection(
            [Circle((xi, zi + base), si) for xi, zi, si in
             zip(x[cut], z[cut], section, strict=True)], facecolor=f"C{k}", edgecolor="none"))
        axes[2].add_collection(PatchCollection(
            [Circle((xi, base), 0.004) for xi in np.arange(-0.1144, 0.1145, 0.0088)],
            facecolor="0.6", edgecolor="none"))
        axes[2].text(-0.125, base + 0.03, f"rmu = {fmt(r)}", fontsize=8)
    axes[2].set(xlim=(-0.13, 0.13), ylim=(-0.01, 0.13), aspect="equal", xlabel="x (m)")
    axes[2].set_yticks([])
    return ctx.figure(fig, KEY)


if __name__ == "__main__":
    for deck in write_decks():
        print(f"wrote {deck}")
