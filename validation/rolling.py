"""Case 1: a sphere rolling to rest on a plane (Ai et al. 2011, rolling on a flat surface)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from epsd3.analysis import analytic, measure
from validation.analytic import SphereOnPlane, Windup, sphere_on_plane, windup
from validation.common import CaseReport, Check, Context, DeckRun, Frames, fmt, run_deck, trajectory

KEY = "rolling"
TITLE = "A sphere rolling to rest on a plane"
BASE = "rolling"
VARIANTS = ("rolling_eta0", "rolling_dt2", "rolling_dt4")
QUICK = 20000  # steps of the --quick run: 0.2 s of the 0.71 s to rest


@dataclass(frozen=True)
class Measured:
    """What one run (epsd3 or LIGGGHTS) shows."""

    t: np.ndarray
    v: np.ndarray
    omega_r: np.ndarray
    deceleration: float  # capped phase, of the rolling velocity, m/s^2
    overlap: float       # mean over the capped phase, m
    u0: float            # rolling velocity of the initial state, m/s
    intercept: float     # the capped phase's straight line u(t) at t = 0, m/s
    stop: measure.Stop | None


@dataclass(frozen=True)
class Model:
    """The rigid-body solution with the elastic wind-up of the rolling spring first."""

    deceleration: float  # exact c_r form at the measured overlap
    windup: Windup
    u_end: float         # rolling velocity when the spring reaches the cap
    distance: float      # stopping distance
    time: float          # stopping time
    loss: float          # u0 minus the capped line's intercept


def measure_run(run: DeckRun, frames: Frames) -> Measured:
    sim = run.sim
    traj = trajectory(frames, run.dt)
    u = measure.rolling_velocity(sim, traj)
    phase = measure.mobilised_phase(sim, traj, settle=0.01)
    if phase is None:
        raise RuntimeError(f"{run.name}: no capped rolling phase")
    window = (traj.t >= phase.t_start) & (traj.t <= phase.t_end)
    _, intercept = np.polyfit(traj.t[window], u[window], 1)
    return Measured(traj.t, traj.v[:, 0, 0], traj.omega[:, 1, 0] * float(sim.particles.radius[0]),
                    -phase.rolling_acceleration, phase.overlap, float(u[0]), float(intercept),
                    measure.stopping(traj))


def model(sp: SphereOnPlane, u0: float, overlap: float) -> Model:
    """Rolling without slip from ``u0``: wind-up (spring and dashpot), then the cap.

    During the wind-up ``J theta'' = -(rho k_r theta + rho C_r theta')`` about the contact
    point (``J = I + m c_r^2``; ``rho = c_r/(R - delta)`` is LIGGGHTS' wall factor on the
    rolling rate) until ``rho k_r theta = M_max``; then ``u`` falls at the exact rate.
    """
    a = analytic.rolling_deceleration(sp.rmu, sp.radius, overlap, sp.g_normal)
    c, con = sp.lever, sp.contact
    w = windup(sp.ratio * con.kr, sp.ratio * con.cr, sp.rolling_inertia, u0 / c, con.m_max)
    u_end = c * w.rate
    return Model(a, w, u_end, c * w.angle + u_end * u_end / (2.0 * a), w.time + u_end / a,
                 u0 - (u_end + a * w.time))


LABELS = {"rolling_eta0": "η_r = 0", "rolling_dt2": "dt = 2e-5 s", "rolling_dt4": "dt = 4e-5 s"}


def run(ctx: Context) -> CaseReport:
    names = (BASE,) if ctx.quick else (BASE, *VARIANTS)
    runs = {n: run_deck(n, ctx, quick_steps=QUICK) for n in names}
    measured = {n: (measure_run(r, r.epsd3["traj"]), measure_run(r, r.liggghts["traj"]))
                for n, r in runs.items()}
    base = runs[BASE]
    sp = sphere_on_plane(base.sim)
    me, ml = measured[BASE]
    v0 = float(base.epsd3["traj"]["vx"][0, 0])
    mod = model(sp, me.u0, me.overlap)
    rigid_a = analytic.deceleration_estimate(sp.rmu, sp.g_normal)
    rigid_x = analytic.stopping_distance_estimate(v0, sp.rmu, sp.g_normal)
    exact_x = v0 * v0 / (2.0 * mod.deceleration)

    def stop(m: Measured, what: str = "distance") -> float | None:
        return None if m.stop is None else getattr(m.stop, what)

    checks = [
        Check("deceleration, capped phase", "exact: rmu R g c_r / (c_I R² + c_r²)",
              mod.deceleration, me.deceleration, ml.deceleration, 1e-9, unit="m/s²",
              why="at full mobilisation the contact obeys the rigid-body law exactly; only the "
                  "overlap enters c_r, and it is the run's own: round-off only (1e-9 leaves "
                  "room for the mean overlap)"),
        Check("deceleration, capped phase", "(5/7) rmu g", rigid_a, me.deceleration,
              ml.deceleration, 1e-3, unit="m/s²",
              why=f"c_r = R − δ/2 with δ/R = {sp.contact.overlap / sp.radius:.2g} shifts the "
                  f"exact value by {mod.deceleration / rigid_a - 1:.2g}"),
        Check("stopping distance", "0.7 v0²/(rmu g)", rigid_x, stop(me), stop(ml), 0.03,
              unit="m",
              why="the rolling dashpot acts while the spring winds up to the cap (it is "
                  "switched off only at full mobilisation): the wind-up model predicts "
                  f"2Δu/u0 = {2 * mod.loss / me.u0:.2g} less distance"),
        Check("stopping distance", "v0²/(2a), a exact", exact_x, stop(me), stop(ml), 0.03,
              unit="m", why="as the line above"),
        Check("stopping distance", "wind-up model", mod.distance, stop(me), stop(ml), 1e-3,
              unit="m",
              why="neglected: the tangential spring's start-up transient and the time "
                  f"discretisation of the {mod.windup.time / base.dt:.0f}-step wind-up (see the "
                  "time-step decks)"),
        Check("stopping time", "wind-up model", mod.time, stop(me, "time"), stop(ml, "time"),
              1e-3, unit="s", why="as the stopping distance"),
        Check("velocity lost in the wind-up", "wind-up model", mod.loss, me.u0 - me.intercept,
              ml.u0 - ml.intercept, 0.02, unit="m/s",
              why=f"the wind-up takes {mod.windup.time / base.dt:.0f} steps: the discrete "
                  "dashpot impulse is a sum over them, not the integral"),
    ]
    variants = []
    for name in names[1:]:
        ve, vl = measured[name]
        vmod = model(sphere_on_plane(runs[name].sim), ve.u0, ve.overlap)
        label = LABELS[name]
        variants.append((label, name, ve, vl, vmod))
        if name == "rolling_eta0":
            checks.append(Check(f"stopping distance, {label}", "0.7 v0²/(rmu g)", rigid_x,
                                stop(ve), stop(vl), 3e-3, unit="m",
                                why="without the rolling dashpot the wind-up costs almost "
                                    "nothing; c_r and the initial slip remain (the wind-up "
                                    "model: "
                                    f"{abs(vmod.distance / rigid_x - 1):.1e})"))
        checks.append(Check(f"stopping distance, {label}", "wind-up model", vmod.distance,
                            stop(ve), stop(vl), 3e-3, unit="m",
                            why="the model is time-step free; the wind-up takes "
                                f"{vmod.windup.time / runs[name].dt:.0f} steps here, so its "
                                "discrete dashpot impulse is coarser"))
    for name in names[1:]:
        if name.startswith("rolling_dt"):
            ve, vl = measured[name]
            checks.append(Check(f"stopping distance, {LABELS[name]}", "LIGGGHTS at dt = 1e-5 s",
                                stop(ml), stop(ve), stop(vl), None, unit="m",
                                why="information: the time-step dependence"))
    checks.append(Check("every dumped value", "epsd3 vs LIGGGHTS", None, None, None, 1e-12,
                        kind="agree", difference=max(r.agreement() for r in runs.values()),
                        why="the same deck through the same operations: identical bits are "
                            "expected; 1e-12 of each column's maximum would still be "
                            "round-off"))
    figure = _figure(ctx, me, ml, mod, v0, rigid_a, rigid_x, variants)
    return CaseReport(KEY, TITLE, _body(sp, v0, me.u0, mod, base), figure, _caption(), checks,
                      _notes(variants, ctx.quick), list(runs.values()))


def _body(sp: SphereOnPlane, v0: float, me_u0: float, mod: Model, base: DeckRun) -> str:
    con = sp.contact
    return f"""\
A sphere (R = {fmt(sp.radius * 1e3)} mm, ρ = 2500 kg/m³, Hertz with Y = 1e7 Pa, ν = 0.3,
e = 0.5, μ = {fmt(sp.mu)}) starts on a plane at the static overlap δ = {fmt(con.overlap, 'm')},
rolling without slip at v0 = {fmt(v0, 'm/s')} (ω_y = v0/R), with rmu = {fmt(sp.rmu)},
η_r = {fmt(sp.eta_r)}, `rollingStiffness` {fmt(sp.k_fac)}, dt = {fmt(base.dt, 's')}.
Deck: [`validation/liggghts/rolling/in.rolling`](../validation/liggghts/rolling/in.rolling).

**Analytic solution** (Ai et al. 2011; the derivation is in the docstring of
[`epsd3.analysis.analytic`](../src/epsd3/analysis/analytic.py)). At full mobilisation the
epsd3 torque is the cap M_max = rmu R |F_n| = rmu R m g. Rolling without slip, with the
tangential force acting at the lever arm c_r = R − δ/2, the centre decelerates at

    a = rmu R g c_r / (c_I R² + c_r²)  ≈  rmu g / (1 + c_I) = (5/7) rmu g  (c_I = 0.4),

(`analytic.rolling_deceleration`, `analytic.deceleration_estimate`) and stops after
x = v0² / (2a) ≈ 0.7 v0² / (rmu g) (`analytic.stopping_distance_estimate`).

**Wind-up model** (derived here). The rigid solution assumes M = M_max from the first step.
The spring starts at zero and needs θ_w = M_max/(ρ k_r) of rotation to reach the cap, with
k_r = k_fac k_n rmu² R² = {fmt(con.kr, 'N m/rad')} and ρ = (R − δ/2)/(R − δ) (LIGGGHTS feeds
the wall rolling model ω ρ: [wall contacts](model.md#wall-contacts)). While it winds up,
epsd3's dashpot C_r = 2 η_r √(I_r k_r) = {fmt(con.cr, 'N m s')} (I_r = 1.4 m R²) acts too: it
is switched off only at full mobilisation and is not capped ([fidelity](fidelity.md) items 7
and 8; quirk 9 of the [reference runs](../src/epsd3/testing/cases/README.md)).
About the contact point the tangential force has no moment, so with J = I + m c_r²

    J θ'' = −ρ (k_r θ + C_r θ'),   θ(0) = 0,  θ'(0) = u0/c_r,

solved exactly (matrix exponential) until ρ k_r θ = M_max; from then on the rigid law holds.
Here u0 = (m c_r v + I ω)/(m c_r + I/c_r) is the rolling velocity of the initial state (the
angular momentum about the contact point over that of rolling; `measure.rolling_velocity`):
{mod.windup.time * 1e3:.3g} ms of wind-up ({mod.windup.time / base.dt:.0f} steps) cost the
rolling velocity Δu = {fmt(mod.loss, 'm/s')}, that is 2Δu/u0 = {200 * mod.loss / me_u0:.3g} % of
the stopping distance. For small damping Δu ≈ c_r C_r θ_w / J = 2 η_r g √(m / (1.4 k_fac k_n))
= {fmt(2 * sp.eta_r * sp.g_normal * math.sqrt(sp.mass / (1.4 * sp.k_fac * con.kn)), 'm/s')}:
independent of v0, rmu and the time step.
"""


def _caption() -> str:
    return ("Left: centre velocity v and ω_y R (epsd3 lines, LIGGGHTS markers) against the rigid "
            "solution v0 − (5/7) rmu g t and the wind-up model. Right: stopping distance over "
            "0.7 v0²/(rmu g) for the four decks, measured and from the wind-up model.")


def _notes(variants: list, quick: bool) -> str:
    if quick:
        return ("`--quick` runs the first 0.2 s only: the deceleration and the wind-up loss are "
                "measured, the stop is not.")
    rows = "\n".join(
        f"| {label} | `{name}` | {fmt(e.stop.distance, 'm')} | {fmt(l_.stop.distance, 'm')} | "
        f"{fmt(m.distance, 'm')} | {100 * (l_.stop.distance / m.distance - 1):.3g} % |"
        for label, name, e, l_, m in variants)
    return f"""\
**Time step and damping.** The deficit of the stopping distance against 0.7 v0²/(rmu g) is the
wind-up loss, not a time-step effect: with η_r = 0 it almost vanishes, and doubling or
quadrupling dt moves the distance by a fraction of it (the wind-up is then resolved by fewer
steps):

| variant | deck | epsd3 | LIGGGHTS | wind-up model | LIGGGHTS vs model |
|---|---|---|---|---|---|
{rows}
"""


def _figure(ctx: Context, me: Measured, ml: Measured, mod: Model, v0: float, rigid_a: float,
            rigid_x: float, variants: list) -> str:
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(9.0, 3.4), width_ratios=(1.6, 1.0),
                                 layout="constrained")
    end = me.t[-1] if me.stop is None else me.stop.time * 1.02
    t = np.linspace(0.0, end, 200)
    keep = me.t <= end
    ax.plot(me.t[keep], me.v[keep], color="C0", lw=1.2, label="epsd3: v")
    ax.plot(me.t[keep], me.omega_r[keep], color="C1", lw=1.2, label="epsd3: ω_y R")
    step = max(1, int(keep.sum() // 25))
    mark = np.flatnonzero(ml.t <= end)[::step]
    ax.plot(ml.t[mark], ml.v[mark], "o", ms=4, mfc="none", color="C0", label="LIGGGHTS: v")
    ax.plot(ml.t[mark], ml.omega_r[mark], "x", ms=4, color="C1", label="LIGGGHTS: ω_y R")
    ax.plot(t, np.maximum(v0 - rigid_a * t, 0.0), "k--", lw=0.9,
            label="rigid: v0 − (5/7) rmu g t")
    ax.plot(t, np.maximum(me.u0 - mod.loss - mod.deceleration * t, 0.0), "k:", lw=1.2,
            label="wind-up model")
    ax.set(xlabel="t (s)", ylabel="m/s", xlim=(0, end), ylim=(0, None))
    ax.legend(fontsize=7, loc="upper right")
    ax.grid(alpha=0.3)
    if variants or me.stop is not None:
        labels = ["base"] + [v[0] for v in variants]
        meas_e = [me.stop.distance] + [v[2].stop.distance for v in variants]
        meas_l = [ml.stop.distance] + [v[3].stop.distance for v in variants]
        models = [mod.distance] + [v[4].distance for v in variants]
        k = np.arange(len(labels))
        bx.plot(k, np.array(models) / rigid_x, "k_", ms=18, mew=1.5, label="wind-up model")
        bx.plot(k, np.array(meas_e) / rigid_x, "o", color="C0", label="epsd3")
        bx.plot(k, np.array(meas_l) / rigid_x, "x", ms=8, color="C3", label="LIGGGHTS")
        bx.axhline(1.0, color="k", ls="--", lw=0.9)
        bx.set_xticks(k, labels, fontsize=8)
        bx.set(ylabel="x_stop / (0.7 v0²/(rmu g))", xlim=(-0.5, len(labels) - 0.5))
        bx.legend(fontsize=7)
        bx.grid(alpha=0.3)
    else:
        bx.text(0.5, 0.5, "stop not reached\nin --quick", ha="center", va="center")
        bx.set_axis_off()
    return ctx.figure(fig, KEY)
