"""Case 3: a sliding start turning into rolling."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from epsd3.analysis import analytic, measure
from validation.analytic import SphereOnPlane, Windup, sphere_on_plane, windup
from validation.common import CaseReport, Check, Context, DeckRun, Frames, fmt, run_deck, trajectory

KEY = "slip"
TITLE = "A sliding start turning into rolling"
DECK = "slip"
QUICK = 10000
SKIP = 1e-3  # s: the first rows of the sliding phase (tangential start-up) are not fitted


@dataclass(frozen=True)
class Measured:
    t: np.ndarray
    v: np.ndarray
    omega_r: np.ndarray
    slip_end: float          # s
    v_end: float             # centre velocity then, m/s
    dv: float                # centre acceleration while sliding with the rolling torque capped
    dw: float                # angular acceleration then, rad/s^2
    v_intercept: float       # the sliding line v(t) at t = 0, m/s
    window: tuple[float, float]


def measure_run(run: DeckRun, frames: Frames) -> Measured:
    sim = run.sim
    traj = trajectory(frames, run.dt)
    con = measure.wall_contact(sim, traj)
    t_end = measure.slip_end(sim, traj)
    if t_end is None:
        raise RuntimeError(f"{run.name}: the sphere never stops slipping")
    both = con.sliding & con.capped & (traj.t >= SKIP) & (traj.t < t_end)
    k = np.flatnonzero(both)
    if k.size < 3:
        raise RuntimeError(f"{run.name}: no sliding, capped phase")
    sel = slice(int(k[0]), int(k[-1]) + 1)
    t, v, w = traj.t[sel], traj.v[sel, 0, 0], traj.omega[sel, 1, 0]
    (dv, v0), (dw, _) = np.polyfit(t, v, 1), np.polyfit(t, w, 1)
    radius = float(sim.particles.radius[0])
    return Measured(traj.t, traj.v[:, 0, 0], traj.omega[:, 1, 0] * radius, t_end,
                    float(np.interp(t_end, traj.t, traj.v[:, 0, 0])), float(dv), float(dw),
                    float(v0), (float(t[0]), float(t[-1])))


@dataclass(frozen=True)
class Model:
    rigid: float       # slip end, rigid: v0 / (g (3.5 mu - 2.5 rmu))
    exact: float       # slip end with c_r
    v_rigid: float     # centre velocity at the rigid slip end
    dv: float          # -mu g
    dw: float          # (c_r mu m g - M_max) / I
    wind: Windup       # the rolling spring winding up while the sphere slides
    with_windup: float  # slip end with that wind-up


def model(sp: SphereOnPlane, v0: float) -> Model:
    g, c, con = sp.g_normal, sp.lever, sp.contact
    rigid = analytic.slip_end_time_estimate(v0, sp.mu, sp.rmu, g)
    dv = -sp.mu * g
    drive = c * sp.mu * sp.mass * g  # the sliding friction's moment about the centre
    dw = (drive - con.m_max) / sp.inertia
    exact = v0 / (-dv + c * dw)
    wind = windup(sp.ratio * con.kr, sp.ratio * con.cr, sp.inertia, 0.0, con.m_max, drive)
    # after the wind-up: v = v0 + dv t, c omega = c (rate + dw (t - t_w)); slip ends when equal
    with_windup = (v0 - c * wind.rate + c * dw * wind.time) / (-dv + c * dw)
    return Model(rigid, exact, v0 + dv * rigid, dv, dw, wind, with_windup)


def run(ctx: Context) -> CaseReport:
    r = run_deck(DECK, ctx, quick_steps=QUICK)
    sp = sphere_on_plane(r.sim)
    v0 = float(r.epsd3["traj"]["vx"][0, 0])
    me, ml = measure_run(r, r.epsd3["traj"]), measure_run(r, r.liggghts["traj"])
    mod = model(sp, v0)
    checks = [
        Check("centre acceleration while sliding", "−μ g (Coulomb: μ |F_n|, |F_n| = m g)",
              mod.dv, me.dv, ml.dv, 1e-9, unit="m/s²",
              why="the tangential force sits exactly at its cap and the normal force at m g; "
                  "round-off only"),
        Check("angular acceleration while sliding", "(c_r μ m g − rmu R m g) / I", mod.dw,
              me.dw, ml.dw, 1e-9, unit="rad/s²",
              why="both the friction and the rolling torque at their caps: round-off only"),
        Check("end of slip", "v0 / (g (3.5 μ − 2.5 rmu))", mod.rigid, me.slip_end, ml.slip_end,
              0.02, unit="s",
              why="two start-up transients shift it by about 1 % each way: the rolling spring "
                  "winds up while the sphere spins up (its dashpot resists the spin: "
                  f"{100 * (mod.with_windup / mod.exact - 1):+.3g} %, model below), and the "
                  "tangential dashpot's impulse in the first steps (the tangential spring "
                  "reaches the Coulomb cap within one or two steps, its dashpot is not capped) "
                  "slows and spins the sphere at once"),
        Check("end of slip", "v0 / (μ g + c_r (c_r μ m g − M_max)/I), exact c_r", mod.exact,
              me.slip_end, ml.slip_end, 0.02, unit="s", why="as the line above"),
        Check("end of slip", "rolling wind-up included (information)", mod.with_windup,
              me.slip_end, ml.slip_end, None, unit="s",
              why="the rolling spring's wind-up solved exactly, the tangential dashpot impulse "
                  "not modelled"),
        Check("velocity lost to the tangential start-up", "0 in the rigid model (information)",
              None, v0 - me.v_intercept, v0 - ml.v_intercept, None, kind="max", unit="m/s",
              why="v0 minus the sliding line's intercept: the impulse of the uncapped "
                  "tangential dashpot in the first steps"),
        Check("centre velocity at the end of slip", "v0 − μ g t_slip (rigid)", mod.v_rigid,
              me.v_end, ml.v_end, 0.02, unit="m/s", why="as the end of slip"),
        Check("every dumped value", "epsd3 vs LIGGGHTS", None, None, None, 1e-12, kind="agree",
              difference=r.agreement(),
              why="the same deck through the same operations: identical bits expected"),
    ]
    fig = _figure(ctx, me, ml, mod, v0)
    return CaseReport(KEY, TITLE, _body(sp, v0, mod, r), fig, _caption(), checks, "", [r])


def _body(sp: SphereOnPlane, v0: float, mod: Model, r: DeckRun) -> str:
    return f"""\
The sphere of case 1 is thrown on the plane sliding at v0 = {fmt(v0, 'm/s')} without spin, with
μ = {fmt(sp.mu)}, rmu = {fmt(sp.rmu)}, η_r = {fmt(sp.eta_r)}. Deck:
[`validation/liggghts/slip/in.slip`](../validation/liggghts/slip/in.slip).

**Analytic solution** (`analytic.slip_end_time_estimate`, docstring of
[`epsd3.analysis.analytic`](../src/epsd3/analysis/analytic.py)). While it slides, the Coulomb force
μ m g slows the centre, v' = −μ g, and its moment about the centre, against the capped rolling
torque, spins the sphere up, I ω' = c_r μ m g − rmu R m g. Slip ends when v = c_r ω:

    t_slip = v0 / (μ g + c_r (c_r μ m g − M_max)/I)
           ≈ v0 / (g (3.5 μ − 2.5 rmu)) = {fmt(mod.rigid, 's')},

and the sphere then rolls on at v0 − μ g t_slip = {fmt(mod.v_rigid, 'm/s')} and decelerates as in
case 1.

**Start-up.** Both springs start at zero. The rolling spring winds up while the spin grows from
zero (I θ'' = c_r μ m g − ρ (k_r θ + C_r θ') until ρ k_r θ = M_max, solved exactly as in
case 1: {mod.wind.time * 1e3:.3g} ms, {mod.wind.time / r.dt:.0f} steps); its dashpot
delays the spin-up and the end of slip to {fmt(mod.with_windup, 's')}. The tangential spring
reaches the Coulomb cap within one or two steps at this speed, and in those steps its
uncapped dashpot (γ_t v0 = {fmt(sp.contact.gamma_t * v0, 'N')}, against μ m g =
{fmt(sp.mu * sp.mass * sp.g_normal, 'N')}; [fidelity](fidelity.md) item 8, quirk 9 of the
[reference runs](../src/epsd3/testing/cases/README.md)) gives an impulse that slows the centre
and spins the sphere up at once, which shortens the slip again.
"""


def _caption() -> str:
    return ("Centre velocity v and ω_y R (epsd3 lines, LIGGGHTS markers) against the rigid "
            "solution; vertical lines: analytic (dashed) and measured (dotted) end of slip.")


def _figure(ctx: Context, me: Measured, ml: Measured, mod: Model, v0: float) -> str:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 3.4), layout="constrained")
    ax.plot(me.t, me.v, color="C0", lw=1.2, label="epsd3: v")
    ax.plot(me.t, me.omega_r, color="C1", lw=1.2, label="epsd3: ω_y R")
    ax.plot(ml.t[::4], ml.v[::4], "o", ms=3, mfc="none", color="C0", label="LIGGGHTS: v")
    ax.plot(ml.t[::4], ml.omega_r[::4], "x", ms=3, color="C1", label="LIGGGHTS: ω_y R")
    t = np.linspace(0.0, mod.rigid, 50)
    ax.plot(t, v0 + mod.dv * t, "k--", lw=0.9, label="rigid solution")
    ax.plot(t, mod.v_rigid * t / mod.rigid, "k--", lw=0.9)  # c_r omega meets v at the end
    ax.axvline(mod.rigid, color="k", ls="--", lw=0.6)
    ax.axvline(me.slip_end, color="C0", ls=":", lw=1.0)
    ax.set(xlabel="t (s)", ylabel="m/s", xlim=(0, me.t[-1]), ylim=(0, None))
    ax.legend(fontsize=7, loc="upper right")
    ax.grid(alpha=0.3)
    return ctx.figure(fig, KEY)
