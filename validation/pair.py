"""Case 5: two spheres in contact, with and without ``torsionTorque``."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from validation.analytic import Contact, linear_response, static_contact, windup
from validation.common import STORE, CaseReport, Check, Context, DeckRun, Frames, fmt, run_deck

KEY = "pair"
TITLE = "Two spheres in contact with and without torsion"
TWIST_OFF, TWIST_ON, MIXED_OFF, MIXED_ON = ("pair_twist_off", "pair_twist_on", "pair_mixed_off",
                                            "pair_mixed_on")
DECKS = (TWIST_OFF, TWIST_ON, MIXED_OFF, MIXED_ON)
QUICK = 2000  # steps: the twist's wind-up and capped phase (about 1500 steps) and more


@dataclass(frozen=True)
class Pair:
    """The two spheres (atom 1 and 2) and their contact pressed by the central force F0."""

    radius: tuple[float, float]
    mass: tuple[float, float]
    inertia: tuple[float, float]   # 0.4 m R^2 each
    load: float                    # F0, N
    rmu: float
    eta_r: float
    contact: Contact

    @property
    def reduced_inertia(self) -> float:
        i1, i2 = self.inertia
        return i1 * i2 / (i1 + i2)


def pair_constants(run: DeckRun) -> Pair:
    p, tab = run.sim.particles, run.sim.tables
    (r1, r2), (m1, m2) = p.radius.tolist(), p.mass.tolist()
    t1, t2 = int(p.type[0]), int(p.type[1])
    text = (STORE / run.name / f"in.{run.name}").read_text()
    load = float(re.search(r"^variable F0 equal (\S+)", text, flags=re.M).group(1))
    a1, a2 = m1 * r1 * r1, m2 * r2 * r2
    con = static_contact(load, r_eff=r1 * r2 / (r1 + r2), m_eff=m1 * m2 / (m1 + m2),
                         r_roll=r1 * r2 / (r1 + r2), i_roll=1.4 * a1 * a2 / (a1 + a2),
                         y_eff=float(tab.y_eff[t1, t2]), g_eff=float(tab.g_eff[t1, t2]),
                         beta=float(tab.beta[t1, t2]), rmu=float(tab.rmu[t1, t2]),
                         eta_r=float(tab.eta_r[t1, t2]), k_fac=float(tab.k_fac))
    gap = float(run.epsd3["traj"]["x"][0, 1] - run.epsd3["traj"]["x"][0, 0])
    if abs((r1 + r2 - gap) / con.overlap - 1.0) > 1e-9:
        raise RuntimeError(f"{run.name}: the pair does not start at the static overlap under F0")
    return Pair((r1, r2), (m1, m2), (0.4 * a1, 0.4 * a2), load, float(tab.rmu[t1, t2]),
                float(tab.eta_r[t1, t2]), con)


@dataclass(frozen=True)
class Twist:
    """Exact solution of the torsional spring-dashpot with a cap, from a relative spin w0."""

    w0: float
    k: float
    c: float
    inertia: float   # reduced
    cap: float
    t_cap: float     # spring reaches the cap
    t_stop: float    # relative spin reaches zero: back to elastic
    w_cap: float

    def rate(self, t: np.ndarray) -> np.ndarray:
        """Relative spin omega_1 - omega_2 along the initial spin, rad/s."""
        out = np.empty_like(t)
        a = np.array([[0.0, 1.0], [-self.k / self.inertia, -self.c / self.inertia]])
        one = t <= self.t_cap
        out[one] = linear_response(a, [0.0, self.w0], t[one])[:, 1]
        two = (t > self.t_cap) & (t <= self.t_stop)
        out[two] = self.w_cap - self.cap / self.inertia * (t[two] - self.t_cap)
        three = t > self.t_stop
        # elastic again from the capped spring: I phi'' = -(cap + k phi + c phi')
        a3 = np.array([[0.0, 1.0, 0.0], [-self.k / self.inertia, -self.c / self.inertia,
                                         -self.cap / self.inertia], [0.0, 0.0, 0.0]])
        out[three] = linear_response(a3, [0.0, 0.0, 1.0], t[three] - self.t_stop)[:, 1]
        return out


def twist(pc: Pair, w0: float) -> Twist:
    con, i_red = pc.contact, pc.reduced_inertia
    w = windup(con.kr, con.cr, i_red, w0, con.m_max)
    return Twist(w0, con.kr, con.cr, i_red, con.m_max, w.time,
                 w.time + w.rate * i_red / con.m_max, w.rate)


def _torsion(frames: Frames) -> np.ndarray:
    """tau_1 . e_n per row (e_n from atom 2 to atom 1), N m."""
    if frames.has("y"):
        x = np.stack([frames[c] for c in ("x", "y", "z")], axis=2)
        tq1 = np.stack([frames[c][:, 0] for c in ("tqx", "tqy", "tqz")], axis=1)
    else:  # a twist along x: the deck dumps x only
        x = np.stack([frames["x"], 0 * frames["x"], 0 * frames["x"]], axis=2)
        tq1 = np.stack([frames["tqx"][:, 0], 0 * frames["tqx"][:, 0], 0 * frames["tqx"][:, 0]],
                       axis=1)
    en = x[:, 0] - x[:, 1]
    en /= np.linalg.norm(en, axis=1, keepdims=True)
    return np.einsum("ki,ki->k", tq1, en)


def _momenta(frames: Frames, pc: Pair) -> tuple[np.ndarray, np.ndarray]:
    """Total angular momentum (spin + orbital about the origin) and momentum per row."""
    m = np.array(pc.mass)
    inertia = np.array(pc.inertia)
    x = np.stack([frames[c] for c in ("x", "y", "z")], axis=2)
    v = np.stack([frames[c] for c in ("vx", "vy", "vz")], axis=2)
    w = np.stack([frames[c] for c in ("omegax", "omegay", "omegaz")], axis=2)
    ang = (inertia[None, :, None] * w + m[None, :, None] * np.cross(x, v)).sum(axis=1)
    lin = (m[None, :, None] * v).sum(axis=1)
    return ang, lin


def run(ctx: Context) -> CaseReport:
    runs = {n: run_deck(n, ctx, quick_steps=QUICK) for n in DECKS}
    pc = pair_constants(runs[TWIST_ON])
    cap = pc.contact.m_max
    fr_on = runs[TWIST_ON].both("traj")
    w0 = float(fr_on[0][1]["omegax"][0, 0] - fr_on[0][1]["omegax"][0, 1])
    tw = twist(pc, w0)
    checks: list[Check] = []
    rel_dev, capped, slopes, l_drift = [], [], [], []
    curves = {}
    for label, f in fr_on:
        t = f.step * runs[TWIST_ON].dt
        rel = f["omegax"][:, 0] - f["omegax"][:, 1]
        rel_dev.append(float(np.abs(rel - tw.rate(t)).max() / abs(w0)))
        inside = (t > tw.t_cap + 2e-4) & (t < tw.t_stop - 2e-4)
        tors = _torsion(f)
        held = np.abs(tors[inside])
        capped.append(float(held[np.argmax(np.abs(held / cap - 1.0))]))  # the farthest row
        slopes.append(float(np.polyfit(t[inside], rel[inside], 1)[0]))
        lx = pc.inertia[0] * f["omegax"][:, 0] + pc.inertia[1] * f["omegax"][:, 1]
        l_drift.append(float(np.abs(lx / lx[0] - 1.0).max()))
        curves[("on", label)] = (t, rel, tors)
    bound = pc.contact.cr * tw.w_cap * runs[TWIST_ON].dt / pc.reduced_inertia / abs(w0)
    checks += [
        Check("relative spin ω1 − ω2, torsion on", "exact: spring-dashpot, cap, spring-dashpot",
              None, rel_dev[0], rel_dev[1], 5e-3, kind="max",
              why="max |Δ| / ω0; the dashpot switches off at the cap and on at the reversal, so "
                  "a one-step shift of a switch moves the spin by C_r ω dt / I_red = "
                  f"{bound:.2g} ω0"),
        Check("|torsion torque| while capped, torsion on", "M_max = rmu R* F0", cap,
              capped[0], capped[1], 1e-9, unit="N m",
              why="full mobilisation: the torque is the cap, with |F_n| = F0 at rest"),
        Check("deceleration of the relative spin while capped", "M_max / I_red, I_red = "
              "I1 I2/(I1 + I2)", -cap / pc.reduced_inertia, slopes[0], slopes[1], 1e-9,
              unit="rad/s²", why="a constant torque on two free rotors: round-off only"),
        Check("angular momentum I1 ω1 + I2 ω2, torsion on", "conserved: max |L/L0 − 1|", None,
              l_drift[0], l_drift[1], 1e-12, kind="max",
              why="the torque acts as −M on 1 and +M on 2; velocity Verlet keeps the sum to "
                  "round-off"),
    ]
    tors_off, spin_off = [], []
    for label, f in runs[TWIST_OFF].both("traj"):
        t = f.step * runs[TWIST_OFF].dt
        tors = _torsion(f)
        tors_off.append(float(np.abs(tors).max() / cap))
        spin_off.append(float(np.abs(f["omegax"] - f["omegax"][0]).max() / abs(w0)))
        curves[("off", label)] = (t, f["omegax"][:, 0] - f["omegax"][:, 1], tors)
    checks += [
        Check("torsion torque, torsion off", "zero: max |τ1 · e_n| / M_max", None, tors_off[0],
              tors_off[1], 1e-12, kind="max",
              why="the twist is removed from the rolling rate (w − (w · e_n) e_n = 0) and the "
                  "normal never turns, so nothing resists it"),
        Check("spins, torsion off", "unchanged: max |ω − ω(0)| / ω0", None, spin_off[0],
              spin_off[1], 1e-12, kind="max", why="as above"),
    ]
    for name in (MIXED_OFF, MIXED_ON):
        flag = "on" if name == MIXED_ON else "off"
        drifts, pdrifts, leak = [], [], []
        for label, f in runs[name].both("traj"):
            ang, lin = _momenta(f, pc)
            drifts.append(float(np.linalg.norm(ang - ang[0], axis=1).max()
                                / np.linalg.norm(ang[0])))
            pdrifts.append(float(np.linalg.norm(lin - lin[0], axis=1).max()
                                 / (pc.mass[0] * np.linalg.norm(
                                     [f[c][0, 0] for c in ("vx", "vy", "vz")]))))
            tors = _torsion(f)
            leak.append(float(np.abs(tors).max() / cap))
            curves[(f"mixed {flag}", label)] = (f.step * runs[name].dt, None, tors)
        checks += [
            Check(f"angular momentum (spins + orbits), mixed, torsion {flag}",
                  "conserved: max |L − L0| / |L0|", None, drifts[0], drifts[1], 1e-12,
                  kind="max",
                  why="central force, torques that cancel pairwise with the moment of the "
                      "tangential force: exact in velocity Verlet up to round-off"),
            Check(f"momentum, mixed, torsion {flag}", "conserved: max |P − P0| / (m1 |v1(0)|)",
                  None, pdrifts[0], pdrifts[1], 1e-12, kind="max", why="as above"),
            Check(f"torsion torque, mixed, torsion {flag}", "max |τ1 · e_n| / M_max "
                  "(information)", None, leak[0], leak[1], None, kind="max",
                  why="with torsion off the increments are torsion-free, but the stored torque "
                      "is never projected: when the normal turns it acquires a normal part "
                      "(fidelity item 4)" if flag == "off" else
                      "the twist spring adds to the rolling torque"),
        ]
    checks.append(Check("every dumped value", "epsd3 vs LIGGGHTS", None, None, None, 1e-12,
                        kind="agree", difference=max(r.agreement() for r in runs.values()),
                        why="the same deck, `fix addforce` variables included: identical bits "
                            "expected"))
    fig = _figure(ctx, curves, tw, cap)
    return CaseReport(KEY, TITLE, _body(pc, tw), fig, _caption(), checks, "",
                      list(runs.values()))


def _body(pc: Pair, tw: Twist) -> str:
    con = pc.contact
    zeta = tw.c / (2.0 * math.sqrt(tw.k * tw.inertia))
    return f"""\
Two spheres (R1 = {fmt(pc.radius[0] * 1e3)} mm, ρ 2500; R2 = {fmt(pc.radius[1] * 1e3)} mm,
ρ 7800; two types, rmu = {fmt(pc.rmu)} and η_r = {fmt(pc.eta_r)} for the pair) are pressed together
by a central force F0 = {fmt(pc.load, 'N')} (`fix addforce` with equal-style variables) at their
static overlap δ = {fmt(con.overlap, 'm')}, without gravity; the setup of the reference runs
`pair_torsion_on`, `pair_roll_off` and `pair_mixed_on`. Decks:
[`pair_twist_off`](../validation/liggghts/pair_twist_off/in.pair_twist_off) and
[`pair_twist_on`](../validation/liggghts/pair_twist_on/in.pair_twist_on) (sphere 1 spins at
{fmt(tw.w0, 'rad/s')} about the line of centres: a pure twist),
[`pair_mixed_off`](../validation/liggghts/pair_mixed_off/in.pair_mixed_off) and
[`pair_mixed_on`](../validation/liggghts/pair_mixed_on/in.pair_mixed_on) (both spheres moving
and spinning about all axes), each pair without and with `torsionTorque on`.

**Analytic statements.** *Torsion off*: epsd3 removes the normal part of the relative rotation
rate, w_t = w − (w · e_n) e_n, and a pure twist has no tangential velocity at the contact, so
nothing resists it: no torque along e_n, spins unchanged. *Torsion on* ([the model](model.md),
step 1; solved here for the twist): the relative rotation θ = ∫(ω1 − ω2) dt drives the
epsd3 spring and dashpot, I_red θ'' = −(k_r θ + C_r θ') with I_red = I1 I2/(I1 + I2),
k_r = k_fac k_n rmu² R*² = {fmt(con.kr, 'N m/rad')} and
C_r = 2 η_r √(I_r k_r) = {fmt(con.cr, 'N m s')}. LIGGGHTS' I_r is the rocking inertia
1.4 (m1 R1²)(m2 R2²)/(m1 R1² + m2 R2²) = 3.5 I_red whatever the axis, so the twist's damping
ratio is η_r √3.5 = {fmt(zeta)} (quirk 10 of the
[reference runs](../src/epsd3/testing/cases/README.md)). The spring reaches its cap
M_max = rmu R* F0 = {fmt(con.m_max, 'N m')} at t = {fmt(tw.t_cap * 1e3)} ms; capped, the
torque is M_max without dashpot and the relative spin falls linearly at M_max/I_red until it
vanishes at t = {fmt(tw.t_stop * 1e3)} ms; then the spring-dashpot acts again from the capped
spring and relaxes it. Each piece is solved exactly (matrix exponential). Only the spring is
compared with the cap: at the start the dashpot alone gives C_r ω0 =
{tw.c * tw.w0 / tw.cap:.3g} M_max ([fidelity](fidelity.md) item 8). In every deck the total
angular momentum (spins and orbits) and momentum are conserved.
"""


def _caption() -> str:
    return ("Left: relative spin ω1 − ω2 of the twist with torsion on and off, epsd3 (lines), "
            "LIGGGHTS (markers), exact solution (dashed). Right: torque on sphere 1 along the "
            "normal over M_max, for all four decks.")


def _figure(ctx: Context, curves: dict, tw: Twist, cap: float) -> str:
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(9.0, 3.3), layout="constrained")
    colors = {"on": "C0", "off": "C2", "mixed on": "C1", "mixed off": "C4"}
    for (flag, label), (t, rel, tors) in curves.items():
        if label == "epsd3":
            if rel is not None:
                ax.plot(t * 1e3, rel, color=colors[flag], lw=1.2, label=f"torsion {flag}")
            bx.plot(t * 1e3, tors / cap, color=colors[flag], lw=1.0,
                    label=flag if flag.startswith("mixed") else f"twist, {flag}")
        else:
            if rel is not None:
                ax.plot(t[::4] * 1e3, rel[::4], "o", ms=3, mfc="none", color=colors[flag])
            bx.plot(t[::4] * 1e3, tors[::4] / cap, "o", ms=2.5, mfc="none", color=colors[flag])
    t = np.linspace(0.0, curves[("on", "epsd3")][0][-1], 400)
    ax.plot(t * 1e3, tw.rate(t), "k--", lw=0.9, label="exact")
    ax.set(xlabel="t (ms)", ylabel="ω1 − ω2 (rad/s)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    bx.axhline(1.0, color="k", lw=0.6, ls=":")
    bx.set(xlabel="t (ms)", ylabel="τ1 · e_n / M_max")
    bx.legend(fontsize=7)
    bx.grid(alpha=0.3)
    return ctx.figure(fig, KEY)
