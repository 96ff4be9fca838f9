"""Case 2: a sphere on an incline below and above tan(theta) = rmu."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from epsd3.analysis import analytic, measure
from validation.analytic import SphereOnPlane, fit_damped, sphere_on_plane
from validation.common import CaseReport, Check, Context, DeckRun, Frames, fmt, run_deck, trajectory

KEY = "incline"
TITLE = "A sphere on an incline below and above tan θ = rmu"
BELOW, ABOVE = "incline_below", "incline_above"
QUICK = {BELOW: 15000, ABOVE: 10000}
SETTLE = 0.01  # s: the fast tangential mode has died out (decay rate ~500 1/s)


def rest_displacement(sp: SphereOnPlane) -> float:
    """Static displacement along the slope of a sphere released at rest below the threshold.

    Force balance along the slope: ``F_t = m g_t``; torque balance about the centre: the
    rolling spring carries ``M = c_r F_t``. The tangential spring stretches ``F_t / k_t``,
    the rolling spring turns ``theta = M / (rho k_r)`` (LIGGGHTS' wall factor ``rho``), and
    the centre moves ``s + c_r theta``.
    """
    c, con = sp.lever, sp.contact
    f_t = sp.mass * sp.g_tangent
    return f_t / con.kt + c * c * f_t / (sp.ratio * con.kr)


@dataclass(frozen=True)
class Below:
    t: np.ndarray
    x: np.ndarray            # displacement along the slope, m
    rest: float              # fitted rest displacement, m
    capped: int              # rows at full mobilisation
    m_ratio: float           # max |M| / M_max
    speed_end: float         # |v| at the last row, m/s


@dataclass(frozen=True)
class Above:
    t: np.ndarray
    u: np.ndarray            # rolling velocity down the slope, m/s
    acceleration: float      # capped phase, of the rolling velocity
    overlap: float
    sliding: int
    t_start: float


def measure_below(run: DeckRun, frames: Frames, guess: tuple[float, float]) -> Below:
    sim = run.sim
    traj = trajectory(frames, run.dt)
    x = traj.x[:, 0, 0] - traj.x[0, 0, 0]
    late = traj.t >= SETTLE
    fit = fit_damped(traj.t[late], x[late], omega_d=guess[0], sigma=guess[1], offset=True)
    con = measure.wall_contact(sim, traj)
    ratio = np.linalg.norm(con.rolling_torque, axis=1) / con.m_max
    return Below(traj.t, x, fit.offset, int(con.capped.sum()), float(ratio.max()),
                 float(abs(traj.v[-1, 0, 0])))


def measure_above(run: DeckRun, frames: Frames) -> Above:
    sim = run.sim
    traj = trajectory(frames, run.dt)
    phase = measure.mobilised_phase(sim, traj, settle=SETTLE)
    if phase is None:
        raise RuntimeError(f"{run.name}: no capped phase")
    con = measure.wall_contact(sim, traj)
    return Above(traj.t, measure.rolling_velocity(sim, traj), phase.rolling_acceleration,
                 phase.overlap, int(con.sliding.sum()), phase.t_start)


def run(ctx: Context) -> CaseReport:
    below, above = (run_deck(n, ctx, quick_steps=QUICK[n]) for n in (BELOW, ABOVE))
    sb, sa = sphere_on_plane(below.sim), sphere_on_plane(above.sim)
    tan_b, tan_a = sb.g_tangent / sb.g_normal, sa.g_tangent / sa.g_normal
    x_s = rest_displacement(sb)
    # a start for the fit: the undamped rocking about the contact point (case 4 refines it)
    w_n = math.sqrt(sb.ratio * sb.contact.kr / sb.rolling_inertia)
    guess = (w_n * math.sqrt(1 - sb.eta_r**2), sb.eta_r * w_n)
    be, bl = (measure_below(below, f, guess) for f in (below.epsd3["traj"], below.liggghts["traj"]))
    ae, al = (measure_above(above, f) for f in (above.epsd3["traj"], above.liggghts["traj"]))
    theta = math.atan(tan_a)
    exact = analytic.incline_acceleration(theta, sa.rmu, sa.radius, ae.overlap, math.hypot(
        sa.g_normal, sa.g_tangent))
    approx = math.hypot(sa.g_normal, sa.g_tangent) * (
        math.sin(theta) - sa.rmu * math.cos(theta)) / 1.4
    checks = [
        Check(f"rest displacement, tan θ = {fmt(tan_b)}", "static springs: m g sinθ (1/k_t + "
              "c_r²/(ρ k_r))", x_s, be.rest, bl.rest, 1e-4, unit="m",
              why="a statics result, independent of the dynamics (and of the time step); the "
                  "measured value is the offset of a damped cosine fitted from 10 ms on, so "
                  "the residual oscillation of a --quick run hardly enters; neglected by the "
                  "model: the overlap's change (second order)"),
        Check(f"rows at full mobilisation, tan θ = {fmt(tan_b)}", "none: the sphere does not "
              "roll", None, float(be.capped), float(bl.capped), 0.0, kind="max",
              why="below the threshold the spring stays below the cap; the dynamic overshoot "
                  "of the release is damped by η_r"),
        Check(f"max |M| / M_max, tan θ = {fmt(tan_b)}", "below 1 (information)", None,
              be.m_ratio, bl.m_ratio, None, kind="max",
              why="the largest rolling torque of the release over its cap (spring and "
                  "dashpot)"),
        Check(f"acceleration, capped phase, tan θ = {fmt(tan_a)}",
              "exact: g sinθ c_r²/(c_I R² + c_r²) − rmu R g cosθ c_r/(c_I R² + c_r²)",
              exact, ae.acceleration, al.acceleration, 1e-9, unit="m/s²",
              why="the rigid-body law holds exactly at full mobilisation (of the rolling "
                  "velocity, which the tangential spring cannot change); round-off only"),
        Check(f"acceleration, capped phase, tan θ = {fmt(tan_a)}", "g (sinθ − rmu cosθ) / 1.4",
              approx, ae.acceleration, al.acceleration, 5e-3, unit="m/s²",
              why=f"δ/R = {sa.contact.overlap / sa.radius:.2g} enters both terms through c_r, "
                  "and the difference of the two terms amplifies it"),
        Check(f"sliding rows, tan θ = {fmt(tan_a)}", "none: rolls without slip", None,
              float(ae.sliding), float(al.sliding), 0.0, kind="max",
              why=f"the friction needed, about {fmt(_needed_mu(sa, theta))} of |F_n|, is below "
                  f"μ = {fmt(sa.mu)}"),
        Check("every dumped value", "epsd3 vs LIGGGHTS", None, None, None, 1e-12, kind="agree",
              difference=max(below.agreement(), above.agreement()),
              why="the same deck through the same operations: identical bits expected"),
    ]
    fig = _figure(ctx, be, bl, x_s, ae, al, exact)
    return CaseReport(KEY, TITLE, _body(sb, sa, tan_b, tan_a, x_s, exact), fig, _caption(),
                      checks, "", [below, above])


def _needed_mu(sp: SphereOnPlane, theta: float) -> float:
    """Friction over normal force when rolling down at the capped rate (no slip)."""
    g = math.hypot(sp.g_normal, sp.g_tangent)
    a = analytic.incline_acceleration(theta, sp.rmu, sp.radius, sp.contact.overlap, g)
    return (g * math.sin(theta) - a) / (g * math.cos(theta))


def _body(sb: SphereOnPlane, sa: SphereOnPlane, tan_b: float, tan_a: float, x_s: float,
          exact: float) -> str:
    share = 1.0 - sb.mass * sb.g_tangent / sb.contact.kt / x_s
    return f"""\
The sphere of case 1 (rmu = {fmt(sb.rmu)}, η_r = {fmt(sb.eta_r)}) is released at rest on a plane
inclined at tan θ = {fmt(tan_b)} (below rmu) and at tan θ = {fmt(tan_a)} (above), at the static
overlap under m g cos θ. Gravity is tilted (`fix gravity 9.81 vector tanθ 0 -1`). Decks:
[`incline_below`](../validation/liggghts/incline_below/in.incline_below),
[`incline_above`](../validation/liggghts/incline_above/in.incline_above).

**Below the threshold** (Ai et al. 2011: the rolling resistance holds a sphere on a slope with
tan θ < rmu). Nothing can roll as long as the spring torque stays below its cap M_max =
rmu R m g cos θ; the sphere settles where the springs balance gravity: the tangential force
F_t = m g sin θ stretches the tangential spring by F_t/k_t, and the rolling spring carries the
moment c_r F_t, that is, it turns θ_r = c_r F_t/(ρ k_r) (ρ: LIGGGHTS' wall factor, case 1).
The centre moves

    x_rest = m g sin θ (1/k_t + c_r²/(ρ k_r)) = {fmt(x_s, 'm')}

with k_t = 8 G* √(R δ) = {fmt(sb.contact.kt, 'N/m')} and k_r = {fmt(sb.contact.kr, 'N m/rad')}
(derived here; `validation/incline.py`). The rolling spring supplies {100 * share:.3g} % of it.

**Above the threshold** the sphere rolls down at full mobilisation; the angular momentum about
the contact point changes by the moment of gravity along the slope and by −M_max, so

    a = g sin θ c_r²/(c_I R² + c_r²) − rmu R g cos θ c_r/(c_I R² + c_r²)
      ≈ g (sin θ − rmu cos θ)/1.4 = {fmt(exact, 'm/s²')}

(`analytic.incline_acceleration`, which adds the slope to `analytic.rolling_deceleration`).
"""


def _caption() -> str:
    return ("Left: displacement along the slope below the threshold, epsd3 (line) and LIGGGHTS "
            "(markers), with the static-spring rest position. Right: rolling velocity above "
            "the threshold with the analytic slope from the first capped row.")


def _figure(ctx: Context, be: Below, bl: Below, x_s: float, ae: Above, al: Above,
            exact: float) -> str:
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(9.0, 3.3), layout="constrained")
    ax.plot(be.t, be.x * 1e6, color="C0", lw=1.2, label="epsd3")
    ax.plot(bl.t[::3], bl.x[::3] * 1e6, "o", ms=3, mfc="none", color="C3", label="LIGGGHTS")
    ax.axhline(x_s * 1e6, color="k", ls="--", lw=0.9, label="static springs")
    ax.set(xlabel="t (s)", ylabel="x along the slope (µm)", title="tan θ below rmu")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    bx.plot(ae.t, ae.u, color="C0", lw=1.2, label="epsd3")
    bx.plot(al.t[::4], al.u[::4], "o", ms=3, mfc="none", color="C3", label="LIGGGHTS")
    k = int(np.searchsorted(ae.t, ae.t_start))
    bx.plot(ae.t[k:], ae.u[k] + exact * (ae.t[k:] - ae.t[k]), "k--", lw=0.9,
            label="a (exact)")
    bx.set(xlabel="t (s)", ylabel="rolling velocity (m/s)", title="tan θ above rmu")
    bx.legend(fontsize=7)
    bx.grid(alpha=0.3)
    return ctx.figure(fig, KEY)
