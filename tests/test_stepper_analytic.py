"""The stepper against analytic limits and conservation laws, each bound beside its assert.

Scenes come from :mod:`epsd3.analysis.scenes` (a sphere rolling on a ``zplane``, an incline, a disc
in 2D) or are built here (two free spheres). Rolling at full mobilisation is exact
rigid-body motion (constant forces, which velocity Verlet integrates exactly), so those
tests hold to 1e-9 relative; the rest state their first-order effects. ``c_r = R - delta/2``
is the lever arm of the tangential force and ``c_I`` = 0.4 (sphere) or 0.5 (disc).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from epsd3.analysis import analytic, measure, scenes
from epsd3.dem.fixes import AddForce
from epsd3.dem.model import ContactModel
from epsd3.dem.particles import Particles
from epsd3.dem.simulation import Simulation, Trajectory
from epsd3.material.properties import PropertyRegistry
from refdata import case, table

G, R, RMU, V0 = scenes.G, 0.01, 0.1, 0.5
EXACT = 1e-9  # constant-force rigid-body motion: round-off times the step count, far below


def _trajectory(name: str) -> Trajectory:
    """A reference ``traj.csv`` as a :class:`Trajectory` of one particle."""
    t = table(name, "traj.csv")
    rows = [t.vec(stem).T[:, :, None] for stem in ("", "v", "omega", "f", "tq")]
    return Trajectory(t["step"].astype(np.int64), t["t"], *rows,
                      np.ones(t["t"].size, np.int64))


def _static_overlap(traj: Trajectory) -> float:
    """The start's overlap on the ``zplane`` at 0 (the builders' static equilibrium)."""
    return R - float(traj.x[0, 2, 0])


# --------------------------------------------------------------------- 1. deceleration
def test_rolling_deceleration_at_full_mobilisation_is_the_rigid_body_value() -> None:
    """``a = rmu R m g c_r / (0.4 m R^2 + m c_r^2)``.

    Capped, the epsd3 torque is ``M = rmu R |Fn|`` and has no dashpot; the sphere rests
    in the normal direction (vn = 0), so the normal dashpot is off too and ``|Fn| = m g``.
    ``m a = -F``, ``0.4 m R^2 a / c_r = c_r F - M`` with the tangential force F at the
    lever arm c_r give the formula. The centre's v carries a decaying oscillation of the
    tangential spring (damping rate ~400/s) after the initial dashpot transient: the
    window starts 0.06 s in, where it is below 1e-12 of the deceleration.
    """
    sim = scenes.rolling_sphere()
    traj = sim.run(10000, record_every=10)
    contact = measure.wall_contact(sim, traj)
    phase = measure.mobilised_phase(sim, traj, settle=0.06)
    window = (traj.t >= phase.t_start) & (traj.t <= phase.t_end)
    mass = float(sim.particles.mass[0])
    exact = analytic.rolling_deceleration(RMU, R, phase.overlap)
    err = phase.deceleration / exact - 1.0
    err_roll = -phase.rolling_acceleration / exact - 1.0
    print(f"a = {phase.deceleration:.15f} m/s^2 over {phase.t_start:.4f}-{phase.t_end:.4f} s, "
          f"exact {exact:.15f}: {err:.1e}; rolling velocity: {err_roll:.1e}; "
          f"(5/7) rmu g: {phase.deceleration / analytic.deceleration_estimate(RMU) - 1:.2e}")
    assert phase.t_end - phase.t_start > 0.03  # a real window, all of it capped:
    assert contact.capped[window].all()
    # the sphere stays at its static overlap: Fn = m g up to round-off of the Hertz law
    assert np.abs(contact.fn[window] / (mass * G) - 1.0).max() <= 1e-12
    assert np.abs(contact.overlap[window] / _static_overlap(traj) - 1.0).max() <= 1e-12
    assert abs(err) <= EXACT
    # the rolling velocity (contact-point angular momentum) is exact from the first
    # capped step on, transient or not (the tangential force has no moment about it)
    assert abs(err_roll) <= EXACT


# --------------------------------------------------------------------- 2. stopping
def _stopping_band(sim: Simulation, traj: Trajectory) -> tuple[float, float]:
    """Bounds on the stopping distance of a sphere started rolling at V0 (3D, Hertz).

    The angular momentum about the contact point, ``L = m c_r v + 0.4 m R^2 omega``,
    changes only by the rolling torque; once rolling at the cap it falls at the rate
    ``M_max``, and the sphere stops after ``u^2 / (2 a)`` with ``u = L / (m c_r + I / c_r)``
    and ``a`` of test 1. Compared with a torque at its cap from t = 0, the start loses
    ``dL = int (M - M_max) dt`` over the elastic steps: the uncapped rolling dashpot
    ``C_r w`` adds ``C_r`` times the rotation while the spring loads (between
    ``theta_y - w0 dt`` and ``theta_y = M_max / k_r``, the spring being capped at the step
    it would pass it), and the spring itself is below the cap (between ``-M_max t_c`` and
    0). The tangential spring's slack shifts x by at most ``mu |Fn| / kt``.
    """
    tables, omega0 = sim.tables, float(traj.omega[0, 1, 0])
    mass, delta = float(sim.particles.mass[0]), _static_overlap(traj)
    t_first_capped = float(traj.t[np.argmax(measure.wall_contact(sim, traj).capped)])
    c_r, inertia, i_r = R - 0.5 * delta, 0.4 * mass * R * R, 1.4 * mass * R * R
    rmu, eta_r, mu = float(tables.rmu[1, 1]), float(tables.eta_r[1, 1]), float(tables.mu[1, 1])
    s = math.sqrt(R * delta)
    kn, kt = 4.0 / 3.0 * float(tables.y_eff[1, 1]) * s, 8.0 * float(tables.g_eff[1, 1]) * s
    k_r = tables.k_fac * kn * rmu * rmu * R * R
    m_max = rmu * R * mass * G
    theta_y, c_rot = m_max / k_r, eta_r * 2.0 * math.sqrt(i_r * k_r)
    w0 = omega0 * c_r / (R - delta)
    lost_max = c_rot * theta_y
    lost_min = c_rot * (theta_y - w0 * sim.dt) - m_max * t_first_capped
    l0 = mass * c_r * V0 + inertia * omega0
    a = analytic.rolling_deceleration(rmu, R, delta)
    slack = mu * mass * G / kt

    def x(lost: float) -> float:
        return ((l0 - lost) / (mass * c_r + inertia / c_r)) ** 2 / (2.0 * a)

    return x(lost_max) - slack, x(lost_min) + slack


def test_stopping_distance_within_the_uncapped_dashpot_band() -> None:
    """x_stop / (0.7 v0^2 / (rmu g)): 1-8 % short in LIGGGHTS, here bounded from below and above.

    rmu = 0.5 makes the run five times shorter than rmu = 0.1 and keeps the loss: the
    dashpot impulse ``C_r theta_y = 2 eta_r M_max sqrt(I_r / k_r)`` does not depend on
    rmu (``k_r ~ rmu^2``, ``M_max ~ rmu``), the deceleration does.
    """
    rmu = 0.5
    sim = scenes.rolling_sphere(rmu=rmu)
    traj = scenes.run_until_stopped(sim, max_time=0.3, record_every=10)
    stop = measure.stopping(traj)
    lo, hi = _stopping_band(sim, traj)
    est = analytic.stopping_distance_estimate(V0, rmu)
    ratio = stop.distance / est
    print(f"x_stop = {stop.distance:.6f} m, 0.7 v0^2/(rmu g) = {est:.6f} m, ratio {ratio:.5f}; "
          f"band {lo / est:.5f}-{hi / est:.5f}")
    assert lo <= stop.distance <= hi
    assert 0.92 <= ratio <= 0.99  # spec 10 item 7: the uncapped dashpot costs 1-8 %


@pytest.mark.parametrize("name, kw", [
    ("roll_plane_base", {}), ("roll_plane_eta0", {"eta_r": 0.0}),
    ("roll_plane_hooke", {"normal": "hooke"}), ("roll_plane_slip", {"omega": 0.0, "mu": 0.3})])
def test_scenes_are_the_reference_runs(name: str, kw: dict) -> None:
    """:func:`rolling_sphere` builds the LIGGGHTS runs, and :func:`stopping` reads them.

    The builder's equilibrium overlap and state give the first 200 dumped steps of
    ``traj.csv`` bit for bit; :func:`stopping` on ``traj.csv`` gives the stop that
    ``case.json`` records, exactly (the same interpolation on the same doubles).
    """
    ref = _trajectory(name)
    sim = scenes.rolling_sphere(**kw)
    ours = sim.run(199)
    for field in ("x", "v", "omega", "force", "torque"):
        assert np.array_equal(getattr(ours, field), getattr(ref, field)[:200]), field
    stop, res = measure.stopping(ref), case(name)["results"]
    assert stop.time == res["t_first_v0crossing_s"]
    assert stop.distance == res["dist_at_first_v0crossing_m"]


@pytest.mark.slow
def test_stopping_distance_of_roll_plane_base_is_liggghts() -> None:
    """The default scene run to its stop (70600 steps, ~20 s): LIGGGHTS' distance exactly."""
    sim = scenes.rolling_sphere()
    traj = sim.run(70600, record_every=200)  # the rows traj.csv holds past step 200
    stop = measure.stopping(traj)
    res = case("roll_plane_base")["results"]
    lo, hi = _stopping_band(sim, traj)
    est = analytic.stopping_distance_estimate(V0, RMU)
    print(f"x_stop = {stop.distance!r} m (LIGGGHTS {res['dist_at_first_v0crossing_m']!r}), "
          f"ratio {stop.distance / est:.6f}, band {lo / est:.5f}-{hi / est:.5f}")
    assert stop.distance == res["dist_at_first_v0crossing_m"]  # bit-identical stepper
    assert stop.time == res["t_first_v0crossing_s"]
    assert lo <= stop.distance <= hi


# --------------------------------------------------------------------- 3. incline
def test_incline_below_rmu_holds_the_sphere_elastically() -> None:
    """tan(theta) = rmu/2: the rolling spring takes the slope's moment and never caps.

    The static moment ``c_r m g sin(theta)`` needs ``|M| / M_max = c_r tan(theta) /
    (rmu R) = 0.5``; the sudden start overshoots (undamped: to 1.0) but the dashpot holds
    it below. The sphere rocks on the rolling spring (``sqrt(k_r / I_r)`` = 76 rad/s,
    damping ratio eta_r = 0.3): its displacement stays below the elastic limit
    ``R theta_y`` and the velocity envelope decays at ``eta_r sqrt(k_r / I_r)`` = 23/s.
    """
    theta = math.atan(0.5 * RMU)
    sim = scenes.incline(theta)
    traj = sim.run(10000, record_every=10)
    contact = measure.wall_contact(sim, traj)
    mass, delta = float(sim.particles.mass[0]), _static_overlap(traj)
    kn = 4.0 / 3.0 * float(sim.tables.y_eff[1, 1]) * math.sqrt(R * delta)
    k_r = 2.25 * kn * RMU * RMU * R * R
    theta_y = RMU * R * mass * G * math.cos(theta) / k_r
    rate = 0.3 * math.sqrt(k_r / (1.4 * mass * R * R))
    peak = np.linalg.norm(contact.rolling_torque[1:], axis=1) / contact.m_max[1:]
    dx = np.abs(traj.x[:, 0, 0] - traj.x[0, 0, 0])
    speed = np.abs(traj.v[:, 0, 0])
    early, late = speed[traj.t <= 0.02].max(), speed[traj.t >= 0.08].max()
    print(f"max |M|/M_max = {peak.max():.3f}, max |dx| = {dx.max():.2e} m (R theta_y = "
          f"{R * theta_y:.2e}), |v| {early:.2e} -> {late:.2e} m/s (envelope "
          f"x{math.exp(-rate * 0.06):.2f} over 0.06 s)")
    assert not contact.capped.any() and peak.max() < 1.0
    assert dx.max() < R * theta_y
    # the envelope decays at `rate`; peaks sit anywhere in the 0.02 s windows (x2 margin)
    assert late <= 2.0 * early * math.exp(-rate * 0.06)


def test_incline_above_rmu_rolls_down_at_the_rigid_body_rate() -> None:
    """tan(theta) = 3 rmu: ``a = g (c_r^2 sin - rmu R c_r cos) / (0.4 R^2 + c_r^2)``.

    As test 1 with gravity along the slope: ``m a = m g sin - F`` and
    ``0.4 m R^2 a / c_r = c_r F - rmu R m g cos``. It is
    ``g (sin - rmu (R/c_r) cos) / (1 + 0.4 (R/c_r)^2)``: the textbook
    ``g (sin - rmu cos) / 1.4`` takes c_r = R; with delta/R = 2.6e-3 they differ by 0.14 %.
    """
    theta = math.atan(3.0 * RMU)
    sim = scenes.incline(theta)
    traj = sim.run(8000, record_every=10)
    phase = measure.mobilised_phase(sim, traj, settle=0.05)
    c_r = R - 0.5 * phase.overlap
    exact = G * (c_r * c_r * math.sin(theta) - RMU * R * c_r * math.cos(theta)) / (
        0.4 * R * R + c_r * c_r)
    textbook = G * (math.sin(theta) - RMU * math.cos(theta)) / 1.4
    err, err_roll = phase.acceleration / exact - 1.0, phase.rolling_acceleration / exact - 1.0
    print(f"a = {phase.acceleration:.12f} m/s^2 over {phase.t_start:.3f}-{phase.t_end:.3f} s: "
          f"exact {err:.1e} (rolling velocity {err_roll:.1e}), /1.4 formula "
          f"{phase.acceleration / textbook - 1:.2e}")
    assert phase.t_end - phase.t_start > 0.01
    assert abs(err) <= EXACT and abs(err_roll) <= EXACT
    assert abs(phase.acceleration / textbook - 1.0) <= 5e-3  # the c_r = R simplification


# --------------------------------------------------------------------- 4. slip to roll
def test_sliding_start_rolls_after_v0_over_g_35mu_minus_25rmu() -> None:
    """omega = 0: sliding friction spins the sphere up until the contact point sticks.

    ``v = v0 - mu g t`` and ``R omega = (mu - rmu) g t / 0.4`` meet at
    ``t = v0 / (g (3.5 mu - 2.5 rmu))``. First-order corrections, both delaying it: the
    lever arm c_r (exact rigid body: ``v0 / (g (mu + c_r (mu c_r - rmu R) / (0.4 R^2)))``,
    +0.2 %) and the uncapped tangential dashpot of the first two steps (``gammat v0`` is
    27 times ``mu m g``), ~+0.3 %: within 1 %.
    """
    mu = 0.5
    sim = scenes.rolling_sphere(omega=0.0, mu=mu)
    est = analytic.slip_end_time_estimate(V0, mu, RMU)
    traj = sim.run(int(1.3 * est / sim.dt))
    t_roll = measure.slip_end(sim, traj)
    c_r = R - 0.5 * _static_overlap(traj)
    rigid = V0 / (G * (mu + c_r * (mu * c_r - RMU * R) / (0.4 * R * R)))
    print(f"slip ends at {t_roll:.6f} s; v0/(g(3.5 mu - 2.5 rmu)) = {est:.6f} s "
          f"({t_roll / est - 1:+.2%}); with c_r {rigid:.6f} s ({t_roll / rigid - 1:+.2%})")
    assert abs(t_roll / est - 1.0) <= 0.01


# --------------------------------------------------------------------- 5. energy
def _head_on(dt: float) -> tuple[float, float, float]:
    """Two equal spheres meeting head-on at +-0.5 m/s: Hertz, e = 1, nothing else."""
    reg = PropertyRegistry(1)
    reg.set("youngsModulus", "peratomtype", [1e7])
    reg.set("poissonsRatio", "peratomtype", [0.3])
    reg.set("coefficientRestitution", "peratomtypepair", [[1.0]])  # beta = 0: no dashpot
    gap = 1e-4
    p = Particles.spheres([[-R - gap, R + gap], [0.0, 0.0], [0.0, 0.0]], R, density=2500.0,
                          v=[[V0, -V0], [0.0, 0.0], [0.0, 0.0]])
    sim = Simulation(p, reg, ContactModel(tangential=None, rolling=None), dt=dt)
    traj = sim.run(round(8e-3 / dt))  # contact from 0.2 ms for ~2 ms
    assert traj.n_contacts[-1] == 0 and traj.n_contacts.max() == 1
    ke = 0.5 * (p.mass * (traj.v ** 2).sum(axis=1)).sum(axis=1)
    delta = np.maximum(2 * R - (traj.x[:, 0, 1] - traj.x[:, 0, 0]), 0.0)
    y_eff, r_eff, m_eff = float(reg.youngs_effective()[0, 0]), R / 2, float(p.mass[0]) / 2
    energy = ke + 8.0 / 15.0 * y_eff * math.sqrt(r_eff) * delta ** 2.5  # Hertz potential
    # the stiffest moment: dFn/d(delta) = 2 Y* sqrt(R* delta) at the largest overlap
    omega_max = math.sqrt(2.0 * y_eff * math.sqrt(r_eff * delta.max()) / m_eff)
    return (float(np.abs(energy - energy[0]).max() / ke[0]),
            float(abs(ke[-1] - ke[0]) / ke[0]), (omega_max * dt) ** 2)


def test_elastic_head_on_collision_conserves_energy_to_second_order() -> None:
    """e = 1, no friction, no rolling model: velocity Verlet keeps ``KE + U`` to O(dt^2).

    For a linear spring its energy error is at most ``(omega dt)^2 / 4`` of the energy
    (it conserves a shadow energy with that factor on the kinetic part); the Hertz
    contact is softer than its stiffest moment, so that bound with ``omega`` at the
    largest overlap holds during the contact, and the KE left after it is smaller still.
    """
    err1, ke1, bound1 = _head_on(1e-5)
    err2, ke2, bound2 = _head_on(5e-6)
    print(f"dt 1e-5: max |E - E0|/E0 = {err1:.2e} (bound {bound1 / 4:.2e}), KE after "
          f"{ke1:.2e}; dt 5e-6: {err2:.2e}, KE after {ke2:.2e}; order "
          f"{math.log2(err1 / err2):.3f}")
    assert err1 <= bound1 / 4 and err2 <= bound2 / 4
    assert ke1 <= err1 and ke2 <= err2
    assert 1.9 <= math.log2(err1 / err2) <= 2.1  # second order, measured 1.98


# --------------------------------------------------------------------- 6. angular momentum
def test_free_pair_in_contact_conserves_angular_momentum() -> None:
    """Spinning spheres held in contact by a central attraction: L about the origin exact.

    ``sum m x x v + 0.4 m R^2 omega``: velocity Verlet changes it by
    ``dt/2 (T_n + T_(n+1))`` with ``T = sum x x f + tau``; the contact force acts along
    the line of centres plus ``Ft`` with the torques ``-c_ri en x Ft``, ``-c_rj en x Ft``
    (``c_ri + c_rj = r``), the epsd3 torques are equal and opposite, the attraction is
    central: ``T = 0`` up to round-off. LIGGGHTS' pair_mixed_on records 9.4e-15.
    """
    f0, r2 = 0.5, 0.006
    def attraction(sim: Simulation) -> np.ndarray:
        x = sim.particles.x
        d = x[:, 1] - x[:, 0]
        f1 = f0 * d / math.sqrt(float(d @ d))
        return np.stack([f1, -f1], axis=1)

    n = np.array([0.8, 0.36, 0.48]) / np.linalg.norm([0.8, 0.36, 0.48])
    x1 = np.array([0.03, -0.02, 0.05])  # off the origin: x x v matters
    x = np.stack([x1, x1 + (R + r2 - 5e-5) * n], axis=1)
    p = Particles.spheres(x, [R, r2], density=[2500.0, 7800.0],
                          v=[[0.0, 0.02], [0.01, -0.03], [-0.02, 0.01]],
                          omega=[[15.0, -5.0], [-10.0, 12.0], [8.0, 3.0]])
    sim = Simulation(p, scenes.material(), ContactModel(torsion_torque=True), dt=1e-5,
                     fixes=[AddForce(attraction)])
    traj = sim.run(5000, record_every=10)
    inertia = 0.4 * p.mass * p.radius ** 2
    ang = (p.mass * np.cross(traj.x, traj.v, axis=1) + inertia * traj.omega).sum(axis=2)
    mom = (p.mass * traj.v).sum(axis=2)
    drift = float(np.abs(ang - ang[0]).max() / np.linalg.norm(ang[0]))
    mom_drift = float(np.abs(mom - mom[0]).max() / np.abs(p.mass * traj.v[0]).sum())
    print(f"max |L - L0| / |L0| = {drift:.1e}, momentum {mom_drift:.1e} over 5000 steps")
    assert traj.n_contacts.min() == 1  # in contact all along
    assert drift <= 1e-12
    assert mom_drift <= 1e-12  # equal and opposite forces


# --------------------------------------------------------------------- 7. 2D
def test_disc_rolling_deceleration_with_inertia_factors_half_and_one_and_a_half() -> None:
    """dimension 2: ``a = rmu R g c_r / (0.5 R^2 + c_r^2)`` (about ``(2/3) rmu g``).

    Discs: ``I = 0.5 m R^2`` in the integrator, ``I_r = 1.5 m R^2`` in the epsd3 dashpot.
    The deceleration at the cap tests the first (the rolling velocity, exact from the
    first capped step); the setup torque ``(k_r dt + 2 eta_r sqrt(I_r k_r)) w`` the second.
    The disc is heavy (``m = pi R^2 rho``) on the 3D Hertz law, delta/R = 4.8 %.
    """
    sim = scenes.rolling_sphere(dimension=2)
    traj = sim.run(3000, record_every=10)
    contact = measure.wall_contact(sim, traj)
    phase = measure.mobilised_phase(sim, traj)
    exact = analytic.rolling_deceleration(RMU, R, phase.overlap, dimension=2)
    estimate = analytic.deceleration_estimate(RMU, dimension=2)
    err = -phase.rolling_acceleration / exact - 1.0
    mass, delta = float(sim.particles.mass[0]), R - float(traj.x[0, 1, 0])
    kn = 4.0 / 3.0 * float(sim.tables.y_eff[1, 1]) * math.sqrt(R * delta)
    k_r = 2.25 * kn * RMU * RMU * R * R
    w0 = V0 / R * (R - 0.5 * delta) / (R - delta)
    setup = (k_r * sim.dt + 0.3 * 2.0 * math.sqrt(1.5 * mass * R * R * k_r)) * w0
    setup_err = abs(np.linalg.norm(contact.rolling_torque[0]) / setup - 1.0)
    print(f"a = {-phase.rolling_acceleration:.12f} m/s^2: exact {err:.1e}, (2/3) rmu g "
          f"{exact / estimate - 1:.2e} (delta/R {delta / R:.3f}); setup torque {setup_err:.1e}")
    assert mass == math.pi * R * R * 2500.0
    assert abs(err) <= EXACT
    assert abs(exact / estimate - 1.0) <= delta / R  # first order in delta/R
    assert setup_err <= 1e-12  # a 1.4 would be 3.5 % off
    assert not traj.v[:, 2].any() and not traj.omega[:, :2].any()  # enforce2d
