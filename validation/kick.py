"""Case 4: a sphere at rest kicked into rocking, against the linearised model."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from epsd3.analysis import measure
from validation.analytic import (
    SphereOnPlane,
    fit_damped,
    linear_response,
    sphere_on_plane,
    zero_crossing_frequency,
)
from validation.common import CaseReport, Check, Context, DeckRun, Frames, fmt, run_deck, trajectory

KEY = "kick"
TITLE = "A sphere kicked at rest: rocking frequency and decay"
DECKS = ("kick", "kick_light")
QUICK = {"kick": 15000, "kick_light": 20000}
SETTLE = 0.02  # s: the tangential mode (decay rate ~500 1/s) has decayed by e^-10


@dataclass(frozen=True)
class Modes:
    """The linearised sphere on a plane: translation x and rotation theta."""

    state: np.ndarray      # 4x4 matrix of (x, theta, x', theta')' = A (x, theta, x', theta')
    rocking: complex       # eigenvalue -sigma + i omega_d of the slow mode
    tangential: complex    # of the fast mode
    one_dof: tuple[float, float]  # (omega_d, sigma) of k_r on I_r alone

    @property
    def omega_d(self) -> float:
        return self.rocking.imag

    @property
    def sigma(self) -> float:
        return -self.rocking.real


def modes(sp: SphereOnPlane) -> Modes:
    """Eigenvalues of ``M q'' + C q' + K q = 0``, ``q = (x, theta)`` (derivation in the report)."""
    m, i, c, rho, con = sp.mass, sp.inertia, sp.lever, sp.ratio, sp.contact
    mass = np.diag([m, i])
    stiff = np.array([[con.kt, -c * con.kt], [-c * con.kt, c * c * con.kt + rho * con.kr]])
    damp = np.array([[con.gamma_t, -c * con.gamma_t],
                     [-c * con.gamma_t, c * c * con.gamma_t + rho * con.cr]])
    a = np.block([[np.zeros((2, 2)), np.eye(2)],
                  [-np.linalg.solve(mass, stiff), -np.linalg.solve(mass, damp)]])
    lam = np.linalg.eigvals(a)
    up = sorted((v for v in lam if v.imag > 0), key=abs)
    if len(up) != 2:
        raise RuntimeError("the linearised sphere is not underdamped in both modes")
    i_r = i + m * sp.radius**2  # LIGGGHTS' r_inertia for a wall: 1.4 m R^2
    w_n = math.sqrt(con.kr / i_r)
    sigma1 = con.cr / (2.0 * i_r)
    return Modes(a, complex(up[0]), complex(up[1]), (math.sqrt(w_n**2 - sigma1**2), sigma1))


@dataclass(frozen=True)
class Measured:
    t: np.ndarray
    omega: np.ndarray        # omega_y, rad/s
    omega_d: float           # zero crossings after SETTLE
    crossings: int
    sigma: float             # damped-cosine fit after SETTLE
    fit_omega_d: float
    log_decrement: float
    m_ratio: float           # max |M| / M_max


def measure_run(run: DeckRun, frames: Frames, guess: Modes) -> Measured:
    traj = trajectory(frames, run.dt)
    w = traj.omega[:, 1, 0]
    late = traj.t >= SETTLE
    wd, n = zero_crossing_frequency(traj.t[late], w[late])
    fit = fit_damped(traj.t[late], w[late], omega_d=guess.omega_d, sigma=guess.sigma)
    con = measure.wall_contact(run.sim, traj)
    ratio = float((np.linalg.norm(con.rolling_torque, axis=1) / con.m_max).max())
    return Measured(traj.t, w, wd, n, fit.sigma, fit.omega_d, fit.log_decrement, ratio)


def run(ctx: Context) -> CaseReport:
    runs = [run_deck(n, ctx, quick_steps=QUICK[n]) for n in DECKS]
    checks: list[Check] = []
    plots = []
    for r in runs:
        sp = sphere_on_plane(r.sim)
        mo = modes(sp)
        w0 = float(r.epsd3["traj"]["omegay"][0, 0])
        me, ml = (measure_run(r, f, mo) for f in (r.epsd3["traj"], r.liggghts["traj"]))
        model_w = linear_response(mo.state, [0.0, 0.0, 0.0, w0], me.t)[:, 3]
        late = me.t >= SETTLE
        dev = [float(np.abs(m.omega - model_w)[late].max() / abs(w0)) for m in (me, ml)]
        tag = f"η_r = {fmt(sp.eta_r)}"
        checks += [
            Check(f"rocking frequency ω_d (zero crossings), {tag}", "2-DOF model", mo.omega_d,
                  me.omega_d, ml.omega_d, 3e-4, unit="rad/s",
                  why=f"{me.crossings} crossings after {SETTLE * 1e3:g} ms, interpolated "
                      f"between rows {r.epsd3['traj'].step[1] * r.dt * 1e3:g} ms apart; "
                      "neglected by the "
                      "model: the overlap's oscillation (second order) and the explicit time "
                      f"integration ((ω_d dt)² = {(mo.omega_d * r.dt) ** 2:.1g}); the 1-DOF "
                      "model below misses by more"),
            Check(f"decay rate σ (fit), {tag}", "2-DOF model", mo.sigma, me.sigma, ml.sigma,
                  2e-3, unit="1/s",
                  why=f"a damped cosine fitted from {SETTLE * 1e3:g} ms on, when the fast mode "
                      "has died out; the 1-DOF model below misses by more"),
            Check(f"logarithmic decrement, {tag}", "2-DOF model: 2π σ/ω_d",
                  2 * math.pi * mo.sigma / mo.omega_d, me.log_decrement, ml.log_decrement, 2e-3,
                  why="from the same fit"),
            Check(f"ω_y(t) after {SETTLE * 1e3:g} ms, {tag}", "2-DOF response: max |Δω| / ω0",
                  None,
                  dev[0], dev[1], 1e-3, kind="max",
                  why="the whole signal against the model's exact response to the same kick"),
            Check(f"rocking frequency ω_d, {tag}", "1-DOF: k_r on I_r = 1.4 m R² "
                  "(information)", mo.one_dof[0], me.omega_d, ml.omega_d, None, unit="rad/s",
                  why="the rolling spring alone on the rocking inertia, rolling without slip"),
            Check(f"decay rate σ, {tag}", "1-DOF: C_r / (2 I_r) (information)", mo.one_dof[1],
                  me.sigma, ml.sigma, None, unit="1/s", why="as above"),
            Check(f"max |M| / M_max, {tag}", "well below the cap", None, me.m_ratio,
                  ml.m_ratio, 0.05, kind="max",
                  why="a linear model needs the spring far from its cap: the kick is small"),
        ]
        plots.append((sp, mo, w0, me, ml, model_w))
    checks.append(Check("every dumped value", "epsd3 vs LIGGGHTS", None, None, None, 1e-12,
                        kind="agree", difference=max(r.agreement() for r in runs),
                        why="the same deck through the same operations: identical bits "
                            "expected"))
    fig = _figure(ctx, plots)
    return CaseReport(KEY, TITLE, _body(plots), fig, _caption(), checks, "", runs)


def _body(plots: list) -> str:
    sp, mo, w0 = plots[0][:3]
    con = sp.contact
    rows = "\n".join(
        f"| {fmt(p[0].eta_r)} | {fmt(p[1].omega_d)} | {fmt(p[1].sigma)} | "
        f"{fmt(p[1].sigma / abs(p[1].rocking))} | {fmt(p[1].tangential.imag)} | "
        f"{fmt(-p[1].tangential.real)} | {fmt(p[1].one_dof[0])} | {fmt(p[1].one_dof[1])} |"
        for p in plots)
    return f"""\
The sphere of case 1 rests on the plane at its static overlap and is kicked to
ω_y = {fmt(w0, 'rad/s')} (decks [`kick`](../validation/liggghts/kick/in.kick), η_r = 0.3, and
[`kick_light`](../validation/liggghts/kick_light/in.kick_light), η_r = 0.05). It rocks: the
rolling spring turns it back, the tangential spring holds the contact point. The kick is small:
the largest rotation, about ω0/ω_d = {fmt(w0 / mo.omega_d, 'rad')}, is
{100 * w0 / mo.omega_d / (con.m_max / con.kr):.2g} % of the elastic limit
θ_w = M_max/k_r = {fmt(con.m_max / con.kr, 'rad')}, so the torque stays far below its cap
(checked below) and the contact is linear.

**Linearised model** (derived here; `validation/kick.py`). Take the centre displacement x along
the plane and the rotation θ about y (positive rolls towards +x). The contact point's material
displacement is s = x − c_r θ (LIGGGHTS accumulates v − c_r ω), so the tangential force on the
sphere is F = −k_t s − γ_t s' and its moment about the centre is −c_r F. The rolling spring
and dashpot see the rate ρ θ' (LIGGGHTS' wall factor ρ = (R − δ/2)/(R − δ), case 1) and give
the torque −ρ (k_r θ + C_r θ'). The normal direction does not couple at first order. Hence

    m x'' = −k_t (x − c_r θ) − γ_t (x' − c_r θ')
    I θ'' = c_r k_t (x − c_r θ) + c_r γ_t (x' − c_r θ') − ρ k_r θ − ρ C_r θ'

that is M q'' + C q' + K q = 0 with q = (x, θ), M = diag(m, I),

    K = [[k_t, −c_r k_t], [−c_r k_t, c_r² k_t + ρ k_r]],
    C = [[γ_t, −c_r γ_t], [−c_r γ_t, c_r² γ_t + ρ C_r]],

with the Hertz constants at the static overlap: k_t = 8 G* √(R δ) = {fmt(con.kt, 'N/m')},
γ_t = −2 √(5/6) β √(k_t m) = {fmt(con.gamma_t, 'N s/m')} (the Notes of
`epsd3.laws.normal.hertz`), k_r = k_fac k_n rmu² R² = {fmt(con.kr, 'N m/rad')},
C_r = 2 η_r √(I_r k_r) with I_r = 1.4 m R² ([the model](model.md)). The eigenvalues
λ = −σ ± i ω_d of the state matrix give two modes: a slow rocking mode and a fast tangential
one (the sphere sliding on its tangential spring). With a rigid tangential spring
(k_t → ∞, x = c_r θ) the rocking mode is the rolling spring on the inertia about the contact
point, I + m c_r² ≈ I_r, with damping ratio ≈ η_r: LIGGGHTS' choice of I_r makes η_r the
damping ratio of rocking. That 1-DOF model, ω_n = √(k_r/I_r), σ = C_r/(2 I_r), is the one
of the reference run `rest_kick_small`; the finite k_t lowers the frequency and, more, the
decay:

| η_r | ω_d, 2-DOF | σ, 2-DOF | ζ, 2-DOF | fast ω_d | fast σ | ω_d, 1-DOF | σ, 1-DOF |
|---|---|---|---|---|---|---|---|
{rows}

(rad/s and 1/s.) The measured frequency comes from the zero crossings of ω_y(t) after
{SETTLE * 1e3:g} ms (the fast mode has decayed by exp(−σ_fast · {SETTLE * 1e3:g} ms) ≤
{max(math.exp(p[1].tangential.real * SETTLE) for p in plots):.0e} by then), the decay rate and
the logarithmic decrement Λ = 2π σ/ω_d from a least-squares damped cosine over the same
window, and the whole signal is compared with the model's exact response to the same initial
state (matrix exponential).
"""


def _caption() -> str:
    return ("ω_y(t)/ω0 after the kick, epsd3 (line) and LIGGGHTS (markers), with the response "
            "of the 2-DOF linearised model (dashed) and its envelope ±exp(−σ t).")


def _figure(ctx: Context, plots: list) -> str:
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(plots), figsize=(9.0, 3.2), layout="constrained")
    for ax, (sp, mo, w0, me, ml, model_w) in zip(np.atleast_1d(axes), plots, strict=True):
        ax.plot(me.t, me.omega / w0, color="C0", lw=1.2, label="epsd3")
        ax.plot(ml.t[::3], ml.omega[::3] / w0, "o", ms=2.5, mfc="none", color="C3",
                label="LIGGGHTS")
        ax.plot(me.t, model_w / w0, "k--", lw=0.9, label="2-DOF model")
        env = np.exp(-mo.sigma * me.t)
        ax.plot(me.t, env, color="0.5", lw=0.7, label="±exp(−σ t)")
        ax.plot(me.t, -env, color="0.5", lw=0.7)
        ax.set(xlabel="t (s)", ylabel="ω_y / ω0", title=f"η_r = {fmt(sp.eta_r)}")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    return ctx.figure(fig, KEY)
