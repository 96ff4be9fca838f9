"""The energy ledger: where the energy of a run goes, per step and accumulated, per mechanism.

Off by default (``Simulation(..., energy=True)`` turns it on); a run without it pays nothing
and its trajectory has the same bits. With it, every step books

- the energies of the state (J): kinetic (translational, rotational), gravity's potential
  and the elastic energy the contacts store (normal, tangential spring, rolling spring);
- the work of each mechanism over the step (J): taken in by the normal spring and dashpot,
  by the tangential spring (and of that, stored and released), dashpot and Coulomb slip, by
  the rolling spring, dashpot and slip (plastic); the energy the incremental springs gain
  when their stiffness changes (*stiffening*); the work of moving walls and of external
  forces (``fix addforce``);

and accumulates them over the run. Each law's work is split generically, from what its
class declares (:mod:`epsd3.laws.base`): spring from the history after the step (rolling:
the stored torque; tangential: ``-kt s``), dashpot = total minus spring, slip = spring work
plus stiffening minus the change of stored energy (a law without history, ``cdt``, is all
slip).

Work is the trapezoid of each mechanism's power at the ends of the step, with the
full-step velocities ``v_k``, ``omega_k`` of ``fix nve/sphere``: for velocity Verlet this
makes the kinetic energy balance exact but for two terms that telescope (``docs/energy.md``
derives it), so the closure

``residual = (E_now - E_0) + dissipated - supplied``

is the integrator's own error: ``dt^2/8 (A_0 - A_now) + dt^2/4 (Q_now - Q_0)`` (``A = sum
|F|^2/m + |tau|^2/I``, ``Q = sum F.a`` of gravity and the springs; the tangential and
rolling springs' part is added to their slip), plus the trapezoid error of the normal
springs along the path, bounded per contact and step by ``p(p-1)/12 Fe/delta^2 |d
delta|^3`` (``p`` the
stress-strain exponent) and, for the steps a contact starts or ends in, by ``Fe(delta +
|d delta|) |d delta|``. :attr:`EnergyRecord.bound` is that sum plus round-off; it shrinks
as ``dt^2`` at a fixed simulated time.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numpy.typing import NDArray

from epsd3.dem.contacts import ContactGeometry, cols
from epsd3.dem.fixes import Gravity
from epsd3.dem.model import ContactForces
from epsd3.dem.particles import INERTIA_FACTOR
from epsd3.errors import InputError
from epsd3.laws.base import PerPair

if TYPE_CHECKING:  # the same layer: the ledger reads the simulation it books
    from epsd3.dem.simulation import Simulation
    from epsd3.dem.walls import Wall
    from epsd3.laws.normal import NormalResult

__all__ = ["DISSIPATION_TERMS", "FLOW_TERMS", "SOURCE_TERMS", "STATE_TERMS", "EnergyLedger",
           "EnergyRecord"]

#: The energies of the state, J.
STATE_TERMS = ("kinetic_translational", "kinetic_rotational", "potential_gravity",
               "elastic_normal", "elastic_tangential", "elastic_rolling")
#: The work of each mechanism over a step, J: what it took from the particles (spring,
#: dashpot, slip), what the springs gained by stiffening, what walls and forces supplied.
FLOW_TERMS = ("normal_spring", "normal_dashpot",
              "tangential_spring", "tangential_spring_stored", "tangential_spring_released",
              "tangential_dashpot", "tangential_slip", "tangential_stiffening",
              "rolling_spring", "rolling_spring_stored", "rolling_spring_released",
              "rolling_dashpot", "rolling_slip", "rolling_stiffening", "rolling_wall_lever",
              "wall_work", "external_work")
#: The flows that leave the system as heat (each >= 0 up to :attr:`EnergyRecord.bound`).
DISSIPATION_TERMS = ("normal_dashpot", "tangential_dashpot", "tangential_slip",
                     "rolling_dashpot", "rolling_slip")
#: The flows that enter it: walls, external forces, and two that no force supplies: the
#: stiffening of the incremental springs (0 for Hooke) and the wall lever of the rolling laws
#: (their spring is wound by ``wr = omega (R - delta/2)/(R - delta)`` at a wall, spec 2.3,
#: but their torque acts on ``omega``).
SOURCE_TERMS = ("wall_work", "external_work", "tangential_stiffening", "rolling_stiffening",
                "rolling_wall_lever")

#: The rates booked by the trapezoid (powers in W); the slips follow from them.
_RATES = ("normal_spring", "normal_dashpot",
          "tangential_spring", "tangential_spring_stored", "tangential_spring_released",
          "tangential_dashpot", "tangential_rest", "tangential_stiffening",
          "rolling_spring", "rolling_spring_stored", "rolling_spring_released",
          "rolling_dashpot", "rolling_rest", "rolling_stiffening", "rolling_wall_lever",
          "wall_work", "external_work", "error", "scale")


@dataclass(frozen=True)
class EnergyRecord:
    """The ledger at the recorded steps of a run (:attr:`Trajectory.energy
    <epsd3.dem.simulation.Trajectory.energy>`), each array of shape (k,), in J.

    Attributes
    ----------
    step : ndarray of int
        The step of each row.
    state : mapping of str to ndarray
        Each of :data:`STATE_TERMS` at that step.
    per_step : mapping of str to ndarray
        Each of :data:`FLOW_TERMS` over the step that ended at the row (0 in the first row).
    total : mapping of str to ndarray
        Each of :data:`FLOW_TERMS` accumulated since the start of the run.
    residual : ndarray
        ``energy - energy[0] + dissipated - supplied``: 0 but for the integrator's error.
    bound : ndarray
        The derived bound on ``|residual|`` (module docstring, ``docs/energy.md``).
    """

    step: NDArray[np.int64]
    state: Mapping[str, NDArray[np.float64]]
    per_step: Mapping[str, NDArray[np.float64]]
    total: Mapping[str, NDArray[np.float64]]
    residual: NDArray[np.float64]
    bound: NDArray[np.float64]

    @property
    def energy(self) -> NDArray[np.float64]:
        """Total energy: kinetic + potential + stored elastic, J."""
        return sum(self.state[name] for name in STATE_TERMS)

    @property
    def dissipated(self) -> NDArray[np.float64]:
        """Energy dissipated since the start of the run (:data:`DISSIPATION_TERMS`), J."""
        return sum(self.total[name] for name in DISSIPATION_TERMS)

    @property
    def supplied(self) -> NDArray[np.float64]:
        """Energy supplied since the start of the run (:data:`SOURCE_TERMS`), J."""
        return sum(self.total[name] for name in SOURCE_TERMS)

    def arrays(self, prefix: str = "energy_") -> dict[str, NDArray]:
        """The record as flat named arrays (``energy_state_kinetic_rotational``, ...)."""
        out = {f"{prefix}step": self.step, f"{prefix}residual": self.residual,
               f"{prefix}bound": self.bound}
        for part in ("state", "per_step", "total"):
            out.update({f"{prefix}{part}_{k}": v for k, v in getattr(self, part).items()})
        return out

    @classmethod
    def from_arrays(cls, data: Mapping[str, NDArray], prefix: str = "energy_"
                    ) -> EnergyRecord | None:
        """The record of :meth:`arrays`, or None when ``data`` holds none."""
        if f"{prefix}step" not in data:
            return None
        parts = {part: {k: np.asarray(data[f"{prefix}{part}_{k}"]) for k in names}
                 for part, names in (("state", STATE_TERMS), ("per_step", FLOW_TERMS),
                                     ("total", FLOW_TERMS))}
        return cls(np.asarray(data[f"{prefix}step"]), parts["state"], parts["per_step"],
                   parts["total"], np.asarray(data[f"{prefix}residual"]),
                   np.asarray(data[f"{prefix}bound"]))


class _Batch(NamedTuple):
    """What the ledger keeps of a contact batch until the end of the step."""

    i: NDArray[np.int64]
    j: NDArray[np.int64] | None  # None for walls
    en: NDArray[np.float64]
    cri: NDArray[np.float64]
    crj: NDArray[np.float64]
    v_wall: NDArray[np.float64] | None
    overlap: NDArray[np.float64]
    f_el: NDArray[np.float64]
    fn: NDArray[np.float64]
    ft: NDArray[np.float64] | None
    ft_spring: NDArray[np.float64] | None
    ft_dashpot: NDArray[np.float64] | None
    torque: NDArray[np.float64] | None
    m_spring: NDArray[np.float64] | None
    m_dashpot: NDArray[np.float64] | None
    stiffening_t: NDArray[np.float64] | None  # d(stored U)/d(delta) at fixed history, J/m
    stiffening_r: NDArray[np.float64] | None
    stored: tuple[float, float, float]  # normal, tangential, rolling, J
    size: float  # sum |Fe| r, J: the round-off of the stored normal energy is eps times this


def _dot(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Column-wise dot product of two (3, m) arrays."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _cross(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Column-wise cross product of two (3, m) arrays."""
    return np.stack([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


class EnergyLedger:
    """The ledger of one :class:`~epsd3.dem.simulation.Simulation` (``sim.energy``).

    The simulation calls :meth:`clear` before each force evaluation, hands each contact
    batch to :meth:`pairs` or to the recorder of :meth:`walls`, runs its post-force fixes
    through :meth:`post_force`, calls :meth:`begin` after a run setup, :meth:`end_step` after
    each ``final_integrate`` and :meth:`mark` at each recorded step; :meth:`record` makes the
    :class:`EnergyRecord` of the run.
    """

    def __init__(self, sim: Simulation) -> None:
        self.sim = sim
        p = sim.particles
        self._inertia = INERTIA_FACTOR[sim.dimension] * p.mass * p.radius * p.radius
        integrated = np.zeros(p.n, dtype=bool)
        integrated[sim.group] = True
        self._frozen = np.flatnonzero(~integrated)
        self._gravity = [(np.asarray(f.acceleration, float),
                          np.arange(p.n) if f.group is None else np.asarray(f.group, np.int64))
                         for f in sim.fixes if isinstance(f, Gravity)]
        self._batches: list[_Batch] = []
        self._external: list[tuple[NDArray[np.float64], NDArray[np.float64]]] = []
        self._rates: dict[str, float] | None = None
        self._state: dict[str, float] = dict.fromkeys(STATE_TERMS, 0.0)
        self._zero_books()

    def _zero_books(self) -> None:
        """Zero totals, rows and error (the state is kept)."""
        self._total = dict.fromkeys(FLOW_TERMS, 0.0)
        self._last = dict.fromkeys(FLOW_TERMS, 0.0)
        self._error = self._scale = self._residual = 0.0
        self._state0 = dict(self._state)
        self._ends0 = self._size0 = 0.0
        self._rows = []

    def _size(self) -> float:
        """What the round-off of the stored normal energy scales with now, J."""
        return sum(b.size for b in self._batches)

    # ------------------------------------------------------------- during the forces
    def clear(self) -> None:
        """Forget the contacts and fixes of the last force evaluation."""
        self._batches.clear()
        self._external.clear()

    def pairs(self, geo: ContactGeometry, normal: NormalResult, per_pair: PerPair,
              hist: NDArray[np.float64], out: ContactForces) -> None:
        """Keep a batch of pair contacts (the ``record`` of
        :func:`~epsd3.dem.model.contact_forces`)."""
        self._keep(geo, normal, per_pair, hist, out, None)

    def walls(self, walls: tuple[Wall, ...], touches: list[NDArray[np.int64]]
              ) -> Callable[..., None]:
        """The ``record`` of a wall batch: its contacts with their walls' surface velocity."""
        v_wall = None
        if any(w.shear is not None and t.size for w, t in zip(walls, touches, strict=True)):
            x = self.sim.particles.x
            v_wall = np.concatenate([w.surface_velocity(x, t) if w.shear is not None
                                     else np.zeros((3, t.size))
                                     for w, t in zip(walls, touches, strict=True)], axis=1)

        def record(geo: ContactGeometry, normal: NormalResult, per_pair: PerPair,
                   hist: NDArray[np.float64], out: ContactForces) -> None:
            self._keep(geo, normal, per_pair, hist, out, v_wall)
        return record

    def post_force(self, fix: object) -> None:
        """Apply a post-force fix, keeping the force and torque it adds unless it is gravity
        (whose work is the change of :data:`potential_gravity <STATE_TERMS>`)."""
        p = self.sim.particles
        if isinstance(fix, Gravity):
            fix.post_force(self.sim)
            return
        force, torque = p.force.copy(), p.torque.copy()
        fix.post_force(self.sim)
        self._external.append((p.force - force, p.torque - torque))

    def _keep(self, geo: ContactGeometry, normal: NormalResult, per_pair: PerPair,
              hist: NDArray[np.float64], out: ContactForces,
              v_wall: NDArray[np.float64] | None) -> None:
        model, tables = self.sim.model, self.sim.tables
        law = model.normal_law
        f_el = law.elastic_force(geo, normal)
        stored = [float(law.elastic_energy(geo, normal).sum()), 0.0, 0.0]
        ft = ft_s = ft_d = torque = m_s = m_d = None
        dlnk = 0.0  # d ln k / d delta at fixed history
        if law.stress_strain_exponent != 1.0:
            with np.errstate(divide="ignore"):
                dlnk = np.where(geo.overlap > 0.0,
                                (law.stress_strain_exponent - 1.0) / geo.overlap, 0.0)
        stiff_t = stiff_r = None
        tang, roll = model.tangential_law, model.rolling_law
        if tang is not None:
            h = hist[model.history_rows(tang)]
            ft = out.ft
            ft_s, ft_d = tang.energy_split(ft, h, normal)
            u = tang.stored_energy(h, normal)
            stored[1] = float(u.sum())
            stiff_t = tang.energy_stiffness_exponent * u * dlnk
        if roll is not None:
            h = hist[model.history_rows(roll)]
            torque = out.rolling
            m_s, m_d = roll.energy_split(torque, h)
            u = roll.stored_energy(geo, normal, per_pair, tables, h)
            stored[2] = float(u.sum())
            stiff_r = roll.energy_stiffness_exponent * u * dlnk
        self._batches.append(_Batch(
            geo.i, None if geo.is_wall else geo.j, geo.en, geo.cri, geo.crj, v_wall,
            geo.overlap, f_el, out.fn, ft, ft_s, ft_d, torque, m_s, m_d, stiff_t, stiff_r,
            (stored[0], stored[1], stored[2]), float((np.abs(f_el) * (geo.cri + geo.crj)).sum())))

    # ------------------------------------------------------------- after the step
    def _rates_now(self) -> dict[str, float]:
        """The powers of every mechanism now (full-step velocities), in W."""
        sim = self.sim
        p, dt = sim.particles, sim.dt
        r = dict.fromkeys(_RATES, 0.0)
        p_exp = sim.model.normal_law.stress_strain_exponent
        for b in self._batches:
            vi, om_i = cols(p.v, b.i), cols(p.omega, b.i)
            if b.j is None:
                vr = vi if b.v_wall is None else vi - b.v_wall
                lever = b.cri * om_i
                w = om_i * (b.cri / (b.cri - 0.5 * b.overlap))  # the rolling laws' wr
            else:
                om_j = cols(p.omega, b.j)
                vr = vi - cols(p.v, b.j)
                lever, w = b.cri * om_i + b.crj * om_j, om_i - om_j
            vn = _dot(vr, b.en)
            u = vr - _cross(lever, b.en)  # relative velocity of the contact points
            # what the powers' round-off scales with: |force| times the velocities subtracted
            speed = np.abs(vi).sum(axis=0) + b.cri * np.abs(om_i).sum(axis=0)
            spin = np.abs(om_i).sum(axis=0)
            if b.j is not None:
                speed += np.abs(cols(p.v, b.j)).sum(axis=0) + b.crj * np.abs(om_j).sum(axis=0)
                spin += np.abs(om_j).sum(axis=0)
            r["normal_spring"] -= float((b.f_el * vn).sum())
            r["normal_dashpot"] -= float(((b.fn - b.f_el) * vn).sum())
            scale = (np.abs(b.fn) + np.abs(b.f_el)) * speed
            force = b.fn * b.en
            if b.ft is not None:
                spring = -_dot(b.ft_spring, u)
                _split(r, "tangential_spring", spring)
                r["tangential_dashpot"] -= float(_dot(b.ft_dashpot, u).sum())
                rest = b.ft - b.ft_spring - b.ft_dashpot
                r["tangential_rest"] -= float(_dot(rest, u).sum())
                scale = scale + (np.abs(b.ft).sum(axis=0) + np.abs(b.ft_spring).sum(axis=0)
                                 ) * speed
                force = force + b.ft
            if b.torque is not None:
                spring = _dot(b.m_spring, w)
                _split(r, "rolling_spring", spring)
                r["rolling_dashpot"] += float(_dot(b.m_dashpot, w).sum())
                rest = b.torque - b.m_spring - b.m_dashpot
                r["rolling_rest"] += float(_dot(rest, w).sum())
                if b.j is None:  # the law takes M.wr, the sphere gives M.omega
                    r["rolling_wall_lever"] += float(_dot(b.torque, w - om_i).sum())
                scale = scale + (np.abs(b.torque).sum(axis=0)
                                 + np.abs(b.m_spring).sum(axis=0)) * spin
            if b.stiffening_t is not None:  # d delta/dt = -vn
                r["tangential_stiffening"] -= float((b.stiffening_t * vn).sum())
            if b.stiffening_r is not None:
                r["rolling_stiffening"] -= float((b.stiffening_r * vn).sum())
            if b.v_wall is not None:
                r["wall_work"] += float(_dot(force, b.v_wall).sum())
            # an energy per step, booked as a rate so that the trapezoid averages it
            r["error"] += float(_trapezoid_error(b, vr, vn, p_exp, dt).sum()) / dt
            r["scale"] += float(scale.sum())
        for df, dtau in self._external:
            power = _dot(df, p.v) + _dot(dtau, p.omega)
            r["external_work"] += float(power.sum())
            r["scale"] += float(np.abs(power).sum())
        if self._frozen.size:  # particles fix nve/sphere does not move are driven, as walls
            f = self._frozen
            power = _dot(cols(p.force, f), cols(p.v, f)) + _dot(cols(p.torque, f),
                                                                 cols(p.omega, f))
            r["wall_work"] -= float(power.sum())
        return r

    def _state_now(self) -> dict[str, float]:
        """The energies of the state now (after ``final_integrate``), in J."""
        p = self.sim.particles
        v, om = p.v, p.omega
        state = {
            "kinetic_translational": 0.5 * float((p.mass * _dot(v, v)).sum()),
            "kinetic_rotational": 0.5 * float((self._inertia * _dot(om, om)).sum()),
            "potential_gravity": -sum(float((p.mass[g] * (a @ p.x[:, g])).sum())
                                      for a, g in self._gravity),
            "elastic_normal": sum(b.stored[0] for b in self._batches),
            "elastic_tangential": sum(b.stored[1] for b in self._batches),
            "elastic_rolling": sum(b.stored[2] for b in self._batches),
        }
        return state

    def _force_acceleration(self) -> dict[str, float]:
        """``F . a`` now of each force whose energy the ledger stores, W/s.

        ``a`` is the acceleration the force's power is taken with (``F/m``, ``tau/I`` of the
        integrated particles; relative at a contact): gravity and the normal springs
        (``"state"``), the tangential and the rolling springs. For each, the trapezoid of
        the power at the step ends exceeds the trapezoid along the path by ``dt^2/4 (F.a)``
        at the run's end minus at its start (a telescoping term of velocity Verlet).
        """
        p = self.sim.particles
        acc, ang = p.force / p.mass, p.torque / self._inertia
        acc[:, self._frozen] = 0.0
        ang[:, self._frozen] = 0.0
        fa = {"state": 0.0, "tangential": 0.0, "rolling": 0.0}
        for grav, grp in self._gravity:
            fa["state"] += float((p.mass[grp] * (grav @ acc[:, grp])).sum())
        for b in self._batches:
            a_i, al_i = cols(acc, b.i), cols(ang, b.i)
            if b.j is None:
                rel, lever, spin = a_i, b.cri * al_i, al_i * (b.cri / (b.cri - 0.5 * b.overlap))
            else:
                al_j = cols(ang, b.j)
                rel = a_i - cols(acc, b.j)
                lever, spin = b.cri * al_i + b.crj * al_j, al_i - al_j
            fa["state"] += float((b.f_el * _dot(b.en, rel)).sum())
            if b.ft_spring is not None:
                fa["tangential"] += float(_dot(b.ft_spring, rel - _cross(lever, b.en)).sum())
            if b.m_spring is not None:
                fa["rolling"] -= float(_dot(b.m_spring, spin).sum())
        return fa

    def _ends(self, fa: dict[str, float] | None = None) -> float:
        """``dt^2/8 A - dt^2/4 sum F.a`` now: the end terms of the Verlet energy identity, J.

        ``A = sum |F|^2/m + |tau|^2/I`` (kinetic energy) and ``F.a`` of
        :meth:`_force_acceleration`.
        """
        p, sim = self.sim.particles, self.sim
        g = sim.group
        f, tau = cols(p.force, g), cols(p.torque, g)
        a = float((_dot(f, f) / p.mass[g]).sum() + (_dot(tau, tau) / self._inertia[g]).sum())
        fa = self._force_acceleration() if fa is None else fa
        dt = sim.dt
        return dt * dt / 8.0 * a - dt * dt / 4.0 * sum(fa.values())

    def begin(self, *, setup: bool) -> None:
        """Open the books of a run: after a run setup (``setup=True``) from its forces and
        state; otherwise where the last step left them.

        Raises
        ------
        InputError
            With ``setup=False`` when this ledger has booked no step or setup yet.
        """
        if setup:
            self._rates, self._state = self._rates_now(), self._state_now()
            self._fa = self._force_acceleration()
        elif self._rates is None:
            raise InputError("the energy ledger continues the books of an earlier run or "
                             "setup of this simulation: run with `setup=True` first")
        self._zero_books()
        self._ends0 = self._ends()
        self._size0 = self._size()

    def end_step(self) -> None:
        """Book the step that just ended (after ``final_integrate``)."""
        if self._rates is None:
            raise InputError("the energy ledger books steps after a setup: call "
                             "`setup()` (or `run`) before `step()`")
        rates, state, fa = self._rates_now(), self._state_now(), self._force_acceleration()
        dt = self.sim.dt
        prev, half = self._rates, 0.5 * dt
        inc = {k: half * (prev[k] + rates[k]) for k in _RATES}
        for law in ("tangential", "rolling"):
            key = f"elastic_{law}"
            along = 0.25 * dt * dt * (fa[law] - self._fa[law])  # trapezoid along the path
            inc[f"{law}_slip"] = (inc[f"{law}_spring"] + inc[f"{law}_rest"] + along
                                  + inc[f"{law}_stiffening"] - (state[key] - self._state[key]))
        step = {k: inc[k] for k in FLOW_TERMS}
        denergy = sum(state[k] - self._state[k] for k in STATE_TERMS)
        self._residual += (denergy + sum(step[k] for k in DISSIPATION_TERMS)
                           - sum(step[k] for k in SOURCE_TERMS))
        self._error += inc["error"]
        self._scale += inc["scale"] + sum(abs(v) for v in step.values())
        for k in FLOW_TERMS:
            self._total[k] += step[k]
        self._last, self._rates, self._state, self._fa = step, rates, state, fa

    def bound(self) -> float:
        """The bound on ``|residual|`` now, J (module docstring)."""
        size = sum(abs(v) for v in self._state.values()) + sum(
            abs(v) for v in self._state0.values()) + self._size0 + self._size()
        roundoff = 16.0 * np.finfo(float).eps * (self._scale + size)
        return abs(self._ends() - self._ends0) + self._error + float(roundoff)

    def value(self, name: str) -> float:
        """A ledger value now by name: a state term, an accumulated flow, or ``energy``,
        ``dissipated``, ``supplied``, ``residual``, ``bound`` (J)."""
        if name in STATE_TERMS:
            return self._state[name]
        if name in FLOW_TERMS:
            return self._total[name]
        derived = {
            "energy": lambda: sum(self._state[k] for k in STATE_TERMS),
            "dissipated": lambda: sum(self._total[k] for k in DISSIPATION_TERMS),
            "supplied": lambda: sum(self._total[k] for k in SOURCE_TERMS),
            "residual": lambda: self._residual,
            "bound": self.bound,
        }
        return derived[name]()

    def mark(self) -> None:
        """Record a row of the run now (step, state, last step, totals, residual, bound)."""
        self._rows.append((self.sim.step_count, dict(self._state), dict(self._last),
                           dict(self._total), self._residual, self.bound()))

    def record(self) -> EnergyRecord:
        """The :class:`EnergyRecord` of the rows marked since :meth:`begin`."""
        rows = self._rows
        return EnergyRecord(
            np.array([r[0] for r in rows], np.int64),
            {k: np.array([r[1][k] for r in rows]) for k in STATE_TERMS},
            {k: np.array([r[2][k] for r in rows]) for k in FLOW_TERMS},
            {k: np.array([r[3][k] for r in rows]) for k in FLOW_TERMS},
            np.array([r[4] for r in rows]), np.array([r[5] for r in rows]))


#: Names a ledger value has (:meth:`EnergyLedger.value`).
VALUE_NAMES = (*STATE_TERMS, *FLOW_TERMS, "energy", "dissipated", "supplied", "residual",
               "bound")


def _split(rates: dict[str, float], name: str, power: NDArray[np.float64]) -> None:
    """Book a spring's power: net, and its positive (stored) and negative (released) parts."""
    rates[name] += float(power.sum())
    rates[f"{name}_stored"] += float(np.maximum(power, 0.0).sum())
    rates[f"{name}_released"] += float(np.minimum(power, 0.0).sum())


def _trapezoid_error(b: _Batch, vr: NDArray[np.float64], vn: NDArray[np.float64], p: float,
                     dt: float) -> NDArray[np.float64]:
    """Bound on the trapezoid error of each normal spring over one step, J.

    With ``Fe = K delta^p`` and ``h = |vn| dt``: inside a contact (``delta > 2h``) the
    remainder ``f''(xi) h^3 / 12`` with ``f''`` at the smaller overlap ``delta - h``, and
    for pairs the transverse term ``p Fe / (4 delta r) h t^2`` (``t`` the tangential
    displacement, ``r`` the distance); in the steps a contact starts or ends in, where
    ``f`` is not smooth, ``Fe(delta + h) h``.
    """
    h = np.abs(vn) * dt
    d = b.overlap
    fe = np.abs(b.f_el)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(d > 0.0, (d + h) / d, 0.0)
        edge = fe * ratio ** p * h
        inner = p * abs(p - 1.0) / 12.0 * fe / d ** p * np.maximum(d - h, 0.0) ** (p - 2.0) * h ** 3
        if b.j is not None:
            vt = vr - vn * b.en
            t2 = _dot(vt, vt) * dt * dt
            inner = inner + 0.25 * p * fe / (d * (b.cri + b.crj)) * h * t2
        out = np.where(d > 2.0 * h, inner, edge)
    return np.where(np.isfinite(out), out, 0.0)
