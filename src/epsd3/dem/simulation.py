"""The explicit DEM stepper: LIGGGHTS' step order with ``fix nve/sphere``.

One step (spec 7): ``initial_integrate`` of the integrated group; the neighbor decision
(spec 6.1); force clear; pair forces with history update; the post-force fixes in their
order (gravity, walls, external forces, as listed); ``final_integrate``. Every
:meth:`Simulation.run` starts, like a LIGGGHTS ``run``, with a setup: a neighbor build
and a force evaluation without history update that drives the first half-kick.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, fields
from types import SimpleNamespace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from epsd3.dem.contacts import (
    PairConstants,
    accumulate_cols,
    add_cols,
    coincident_centres,
    cols,
    pair_geometry,
    put_cols,
    wall_batch_geometry,
    wall_geometry,
)
from epsd3.dem.domain import Domain
from epsd3.dem.energy import EnergyLedger, EnergyRecord
from epsd3.dem.fixes import Fix
from epsd3.dem.guard import Guard
from epsd3.dem.integrate import NveSphere
from epsd3.dem.memory import retain_freed_memory
from epsd3.dem.model import ContactModel, MaterialTables, contact_forces
from epsd3.dem.neighbors import NeighborSettings, PairList
from epsd3.dem.ordering import LocalOrder, NeighborBins
from epsd3.dem.particles import Particles
from epsd3.dem.stability import warn_if_unsafe
from epsd3.dem.walls import Wall, group_mask
from epsd3.errors import InputError
from epsd3.material.properties import PropertyRegistry
from epsd3.progress import ProgressBar
from epsd3.validate import finite_float

__all__ = ["Simulation", "Trajectory"]


@dataclass(frozen=True)
class Trajectory:
    """Recorded states, one row per recorded step.

    Attributes
    ----------
    step : ndarray of int, shape (k,)
    t : ndarray, shape (k,)
        Time in s.
    x, v, omega, force, torque : ndarray, shape (k, 3, n)
        End-of-step state and the force/torque of that step's final half-kick.
    n_contacts : ndarray of int, shape (k,)
        Touching pair and wall contacts.
    energy : EnergyRecord or None
        The energy ledger at the recorded steps (``Simulation(..., energy=True)``), else None.
    """

    step: NDArray[np.int64]
    t: NDArray[np.float64]
    x: NDArray[np.float64]
    v: NDArray[np.float64]
    omega: NDArray[np.float64]
    force: NDArray[np.float64]
    torque: NDArray[np.float64]
    n_contacts: NDArray[np.int64]
    energy: EnergyRecord | None = None

    @classmethod
    def stack(cls, rows: Sequence[tuple], energy: EnergyRecord | None = None) -> Trajectory:
        """A trajectory from rows of :meth:`Simulation.snapshot` (and its energy ledger)."""
        return cls(*(np.array([r[f] for r in rows]) for f in range(len(rows[0]))), energy)

    def save_npz(self, path: str | os.PathLike[str]) -> None:
        """Write every array to an ``.npz`` file (``numpy.load`` reads it, no pickle)."""
        ledger = {} if self.energy is None else self.energy.arrays()
        np.savez(path, **{f.name: getattr(self, f.name) for f in fields(self)
                          if f.name != "energy"}, **ledger)

    @classmethod
    def load_npz(cls, path: str | os.PathLike[str]) -> Trajectory:
        """Read a file written by :meth:`save_npz`."""
        with np.load(path, allow_pickle=False) as data:
            return cls(**{f.name: data[f.name] for f in fields(cls) if f.name != "energy"},
                       energy=EnergyRecord.from_arrays(data))

    def save_csv(self, path: str | os.PathLike[str], ids: ArrayLike | None = None) -> None:
        """Write one row per recorded step and particle.

        Columns: ``step, t, id, x, y, z, vx, vy, vz, omegax, omegay, omegaz, fx, fy, fz,
        tqx, tqy, tqz`` (SI units), numbers with 17 significant digits.
        """
        k, _, n = self.x.shape
        pid = np.arange(1, n + 1) if ids is None else np.asarray(ids)
        cols = [np.repeat(self.step, n), np.repeat(self.t, n), np.tile(pid, k)]
        for a in (self.x, self.v, self.omega, self.force, self.torque):
            cols += [a[:, c, :].ravel() for c in range(3)]
        header = ("step,t,id,x,y,z,vx,vy,vz,omegax,omegay,omegaz,fx,fy,fz,tqx,tqy,tqz")
        fmt = ["%d", "%.17g", "%d"] + ["%.17g"] * 15
        np.savetxt(path, np.column_stack(cols), delimiter=",", header=header, comments="",
                   fmt=fmt)


class Simulation:
    """Spheres, planar walls, gravity and external forces under one contact model.

    Parameters
    ----------
    particles : Particles
    registry : PropertyRegistry or MaterialTables
        Its tables must satisfy the model (checked as LIGGGHTS checks at a run); or the
        tables already built from one (an ensemble's stacked tables,
        :mod:`epsd3.dem.ensemble`), in the given ``precision``.
    model : ContactModel
    dt : float
        Time step in s.
    fixes : sequence of Fix
        Post-force fixes and walls (:class:`~epsd3.dem.fixes.Fix`, e.g. ``Gravity``,
        ``PlaneWall``, ``AddForce``, ``Enforce2D``), applied in this order after the pair
        forces (LIGGGHTS applies ``fix gravity``, ``fix wall/gran``, ``fix addforce``,
        ``fix enforce2d`` in script order).
    integrate : array_like of int, optional
        Indices of the particles ``fix nve/sphere`` moves (default all).
    neighbor : NeighborSettings, optional
        Skin and rebuild rule (default: skin 0.002 m, delay 0, every 1, check yes).
    dimension : {3, 2}
    precision : {"float64", "float32"}, default "float64"
        Precision of the contact laws (normal, tangential, rolling). ``"float32"`` is
        not LIGGGHTS: positions, velocities, geometry, histories and the sums over
        contacts stay float64 and only the laws run in float32, for speed
        (:meth:`MaterialTables.astype <epsd3.dem.model.MaterialTables.astype>`;
        the gain and the error are measured in ``docs/performance.md``).
    energy : bool, default False
        Keep the energy ledger (:mod:`epsd3.dem.energy`, ``docs/energy.md``) in
        :attr:`energy`, and with it :attr:`Trajectory.energy`. Off, it costs nothing;
        either way the trajectory has the same bits.
    order : LocalOrder, optional
        LIGGGHTS' local atom order with ``atom_modify sort`` (:mod:`epsd3.dem.ordering`): it
        orders the pair list and so every sum of forces and torques. By default the
        creation order.
    domain : Domain, optional
        The box and its boundaries (:mod:`epsd3.dem.domain`): with it, the atoms are
        sorted and binned as LIGGGHTS does, periodic dimensions wrap positions and image
        atoms across the boundary, shrink-wrapped sides follow the atoms. Without it the
        space is open and every atom is in one neighbor bin (pairs ``i < j`` by index).
    """

    #: The run guard (an ensemble's checks each replica, :mod:`epsd3.dem.ensemble`).
    _guard_class = Guard

    def __init__(
        self,
        particles: Particles,
        registry: PropertyRegistry | MaterialTables,
        model: ContactModel,
        *,
        dt: float,
        fixes: Sequence[Fix] = (),
        integrate: ArrayLike | None = None,
        neighbor: NeighborSettings | None = None,
        dimension: int = 3,
        precision: str = "float64",
        energy: bool = False,
        order: LocalOrder | None = None,
        domain: Domain | None = None,
    ) -> None:
        finite_float("dt", dt, positive=True)
        if dimension not in (2, 3):
            raise InputError(f"`dimension` must be 2 or 3, got {dimension!r}")
        retain_freed_memory()  # the step's temporaries are reused, not page-faulted again
        particles.validate()  # it may have been changed since it was built
        self.particles = particles
        self.model = model
        if precision not in ("float64", "float32"):
            raise InputError(f"`precision` must be 'float64' or 'float32', got {precision!r}")
        #: each particle's row of the tables (its contacts' itype), None: its atom type;
        #: an ensemble's replica r reads rows r (ntypes + 1) + type (epsd3.dem.ensemble)
        self.type_rows: np.ndarray | None = None
        self.tables = (registry if isinstance(registry, MaterialTables) else
                       MaterialTables.from_registry(registry, model)).astype(precision)
        #: the registry the tables were built from (None when tables were given): what a
        #: deck of this scene writes as its ``fix property/global`` lines
        self.registry = registry if isinstance(registry, PropertyRegistry) else None
        ntypes = self.tables.ntypes
        self.fixes = tuple(fixes)
        self.walls: tuple[Wall, ...] = tuple(f for f in self.fixes if f.hook == "wall")
        self._pre_exchange = tuple(f for f in self.fixes if f.hook == "pre_exchange")
        self._plan_initial()
        self.mesh_walls = tuple(f for f in self.fixes if f.hook == "mesh_wall")
        used = np.unique(particles.type).tolist() + [w.material_type for w in self.walls]
        used += [t for w in self.mesh_walls for t in w.material_types]
        if max(used, default=1) > ntypes:
            raise InputError(f"atom type {max(used)} exceeds the {ntypes} types of the registry")
        self.dt = float(dt)
        n = particles.n
        self.group = np.arange(n) if integrate is None else np.asarray(integrate, np.int64)
        self.integrator = NveSphere(particles, None if integrate is None else self.group,
                                    self.dt, dimension)
        self.dimension = dimension
        self.neighbor = NeighborSettings() if neighbor is None else neighbor
        self.pairs = PairList(self.neighbor, model.history_width)
        self.order = LocalOrder(n) if order is None else order
        if self.order.n != n:
            raise InputError(f"`order` holds {self.order.n} atoms, the particles {n}")
        self.domain = domain
        self._bins: NeighborBins | None = None
        self._ghost_vel: tuple[np.ndarray, np.ndarray] | None = None
        self._setup_bins()
        self.wall_history = {id(w): np.zeros((model.history_width, n)) for w in self.walls}
        #: each primitive wall's neighbor list (n,): the particles it listed at the last
        #: build (LIGGGHTS' ``PrimitiveWall::buildNeighList``); only they can touch it or
        #: have their wall history cleared until the next build (every one before the first)
        self.wall_near = {id(w): np.ones(n, dtype=bool) for w in self.walls}
        self._wall_members = {id(w): group_mask(w, n) for w in self.walls}
        #: per wall: the listed members (indices, or None for every particle) and their radii
        self._wall_listed: dict[int, tuple[np.ndarray | None, np.ndarray]] = {}
        #: per wall (n,): True where the wall history may not be zero (+0.0 in every row)
        self._wall_held: dict[int, np.ndarray] = {}
        self._index_walls()
        self._attach_mesh_walls(energy)
        self._fix_plan = self._plan_fixes()
        self._constants_of: np.ndarray | None = None  # the pairs.i _constants belong to
        self._constants: PairConstants | None = None
        self._timestep_checked = False  # TimestepWarning once, at the first setup
        self.step_count = 0
        self.n_contacts = 0
        if energy and domain is not None and domain.periodic.any():
            raise InputError("the energy ledger does not follow periodic images (each contact "
                             "across a periodic boundary is computed twice); run without it")
        self.energy = EnergyLedger(self) if energy else None

    @property
    def time(self) -> float:
        """Simulated time in s."""
        return self.step_count * self.dt

    # ------------------------------------------------------------------ forces
    def compute_forces(self, *, update_history: bool) -> None:
        """Clear and recompute every force and torque (pairs, then fixes in order)."""
        p = self.particles
        n = p.n
        p.force.fill(0.0)
        p.torque.fill(0.0)
        self.n_contacts = 0
        ledger = self.energy
        if ledger is not None:
            ledger.clear()
        pairs = self.pairs
        if pairs.i.size:
            const = self._listed_constants()
            d = self._pair_deltas()
            rsq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
            touch = np.flatnonzero(rsq < const.radsum_sq)
            cdf = self.neighbor.contact_distance_factor
            if self.neighbor.reset_on_separation:  # the named deviation: forget when apart
                pairs.history[:, np.flatnonzero(rsq >= const.radsum_sq)] = 0.0
            elif cdf > 1.0:  # surfacesClose: forget at the first step in the near shell
                radsum = const.radsum
                close = (rsq >= const.radsum_sq) & (rsq < cdf * cdf * radsum * radsum)
                pairs.history[:, close] = 0.0
                pairs.flag[close] = True  # the normal model's surfacesClose sets it
            if touch.size:
                m = touch.size
                i, j = pairs.i.take(touch), pairs.j.take(touch)
                c = const.take(touch)
                geo = pair_geometry(p, i, j, c, cols(d, touch), rsq.take(touch))
                hist = cols(pairs.history, touch)
                out = contact_forces(self.model, self.tables, geo, c.itype, hist,
                                     dt=self.dt, update_history=update_history,
                                     record=None if ledger is None else ledger.pairs)
                put_cols(pairs.history, touch, hist)
                pairs.flag[touch] = True
                # LIGGGHTS' pair loop adds f[i] then f[j], pair after pair: one bincount per
                # row over the interleaved contributions adds them in that order
                both = np.empty(2 * m, np.int64)
                both[0::2] = i
                both[1::2] = j if pairs.j_sum is pairs.j else pairs.j_sum.take(touch)  # ghost: n
                w = np.empty((6, 2 * m))
                w[0:3, 0::2] = out.force_i
                np.negative(out.force_i, out=w[0:3, 1::2])
                w[3:6, 0::2] = out.torque_i
                w[3:6, 1::2] = out.torque_j
                nb = n + 1 if pairs.ghost.size else n
                for k in range(3):
                    p.force[k] += np.bincount(both, w[k], nb)[:n]
                    p.torque[k] += np.bincount(both, w[3 + k], nb)[:n]
                self.n_contacts += touch.size
        if pairs.ghost.size:  # what the ghost images carry until the next step
            owners = pairs.j.take(pairs.ghost)
            self._ghost_vel = (cols(p.v, owners), cols(p.omega, owners))
        for kind, fix in self._fix_plan:
            if kind == "walls":
                self._wall_forces(fix, update_history)
            elif kind == "mesh":
                self.n_contacts += fix.contact_forces(self, update_history=update_history)
            elif ledger is not None:
                ledger.post_force(fix)
            else:
                fix.post_force(self)

    def _pair_deltas(self) -> np.ndarray:
        """``x_i - x_j`` (3, k) of the listed pairs, ``x_j`` of a ghost pair its periodic
        image ``x_j + shift prd`` (as LIGGGHTS' ghost positions are sent)."""
        p, pairs = self.particles, self.pairs
        d = cols(p.x, pairs.i) - cols(p.x, pairs.j)
        g = pairs.ghost
        if g.size:
            d[:, g] = cols(p.x, pairs.i.take(g)) - (cols(p.x, pairs.j.take(g))
                                                    + pairs.ghost_shift)
        return d

    def _listed_constants(self) -> PairConstants:
        """The :class:`PairConstants` of the listed pairs, recomputed after every build."""
        if self._constants_of is not self.pairs.i:  # a build or a checkpoint load replaced it
            self._constants = PairConstants.of(self.particles, self.pairs.i, self.pairs.j,
                                               dimension=self.dimension)
            if self.type_rows is not None:
                self._constants = self._constants._replace(
                    itype=self.type_rows.take(self.pairs.i))
            self._constants_of = self.pairs.i
        return self._constants

    def _plan_fixes(self) -> tuple[tuple[str, object], ...]:
        """The fixes in order, runs of consecutive distinct walls grouped into one batch."""
        plan: list[tuple[str, object]] = []
        for fix in self.fixes:
            if fix.hook == "wall":
                if plan and plan[-1][0] == "walls" and all(w is not fix for w in plan[-1][1]):
                    plan[-1] = ("walls", (*plan[-1][1], fix))
                else:
                    plan.append(("walls", (fix,)))
            elif fix.hook == "post_force":
                plan.append(("fix", fix))
            elif fix.hook == "mesh_wall":
                plan.append(("mesh", fix))
        return tuple(plan)

    def _plan_initial(self) -> None:
        """The ``"initial_integrate"`` fixes before and after the drift."""
        initial = [f for f in self.fixes if f.hook == "initial_integrate"]
        self._initial_before = tuple(f for f in initial if f.before_integrator)
        self._initial_after = tuple(f for f in initial if not f.before_integrator)

    def _setup_initial(self, *, before_forces: bool) -> None:
        """``Modify::setup`` of the ``"initial_integrate"`` fixes, which zeroes the node
        velocities: before the setup forces those whose mesh no wall before them in the fix
        order reads (its ``meshes``), after the forces the others, as LIGGGHTS' setup walks
        the fixes (an earlier wall/gran's setup forces see the last step's velocities)."""
        walls_before: list[object] = []
        for fix in self.fixes:
            if fix.hook in ("wall", "mesh_wall"):
                walls_before.append(fix)
            elif fix.hook == "initial_integrate":
                read = any(fix.mesh in getattr(w, "meshes", ()) for w in walls_before)
                if read != before_forces:
                    fix.setup(self)
    def _attach_mesh_walls(self, energy: bool) -> None:
        """Give each mesh wall its contact state (refused with the energy ledger or a periodic
        box: LIGGGHTS wraps mesh elements across periodic boundaries, epsd3 does not)."""
        if not self.mesh_walls:
            return
        if energy:
            raise InputError("the energy ledger does not follow mesh walls; run without "
                             "`energy=True`")
        if self.domain is not None and self.domain.periodic.any():
            raise InputError("mesh walls in a periodic box are not supported (LIGGGHTS wraps "
                             "the triangles across the boundary); use boundary f or s there")
        for wall in self.mesh_walls:
            wall.attach(self.particles.n, self.model.history_width)

    def _build_mesh_lists(self, *, setup: bool) -> None:
        """The meshes' part of a neighbor build (:meth:`MeshWall.build
        <epsd3.dem.mesh_wall.MeshWall.build>`), after the pair list's."""
        for wall in self.mesh_walls:
            wall.build(self, setup=setup)

    def _wall_forces(self, walls: tuple[Wall, ...], update_history: bool) -> None:
        """Consecutive walls in one contact batch; each wall's forces added in wall order.

        Every contact is evaluated element-wise, so a batch gives each contact the bits
        it gets alone; the forces of each wall are then added to the particles wall after
        wall, as one fix after the other would.
        """
        p = self.particles
        touches, gaps = [], []
        for wall in walls:
            touch, gap = self._wall_gaps(wall)
            touches.append(touch)
            gaps.append(gap)
        sizes = [t.size for t in touches]
        total = sum(sizes)
        if not total:
            return
        if len(walls) == 1:
            idx, gap_c = touches[0], gaps[0]
            hist = cols(self.wall_history[id(walls[0])], idx)
        else:
            idx, gap_c = np.concatenate(touches), np.concatenate(gaps)
            hist = np.concatenate([cols(self.wall_history[id(w)], t)
                                   for w, t in zip(walls, touches, strict=True)], axis=1)
        geo = wall_batch_geometry(p, walls, touches, idx, gap_c, dimension=self.dimension)
        rows = p.type if self.type_rows is None else self.type_rows
        out = contact_forces(self.model, self.tables, geo, rows.take(idx), hist, dt=self.dt,
                             update_history=update_history,
                             record=None if self.energy is None else self.energy.walls(
                                 walls, touches))
        start = 0
        for wall, touch, m in zip(walls, touches, sizes, strict=True):
            if m:
                put_cols(self.wall_history[id(wall)], touch, hist[:, start:start + m])
                start += m
        if max(sizes) == total:  # one wall touched: its particles are distinct
            add_cols(p.force, idx, out.force_i)
            add_cols(p.torque, idx, out.torque_i)
        else:  # wall after wall, as one fix after the other adds its forces
            accumulate_cols(p.force, idx, out.force_i)
            accumulate_cols(p.torque, idx, out.torque_i)
        self.n_contacts += total

    def _wall_gaps(self, wall: Wall, *, clear: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """The particles touching ``wall`` now and their gaps (m, <= 0), as
        ``FixWallGran::post_force_primitive`` finds them: among the members of its group
        that it listed at the last build. ``clear`` zeroes, as it does, the history of each
        of them that is apart but within the neighbor cutoff (``0 < gap <= cutneighmax``);
        a particle further away or not listed keeps its history.
        """
        key = id(wall)
        listed, radius = self._wall_listed[key]
        p = self.particles
        every = wall.gap(p.x if listed is None else cols(p.x, listed), radius)
        now = every <= 0.0
        touch = now.nonzero()[0]
        gap = every.take(touch)
        if listed is not None:
            touch = listed.take(touch)
        if clear:  # zeroing a zero history changes nothing: look at the others only
            held = self._wall_held[key]
            apart = np.greater(held if listed is None else held.take(listed), now)
            if np.count_nonzero(apart):
                apart &= every <= self._wall_cutoff(listed)
                gone = apart.nonzero()[0]
                if listed is not None:
                    gone = listed.take(gone)
                self.wall_history[key][:, gone] = 0.0
                held[gone] = False
            held[touch] = True
        return touch, gap

    def _wall_cutoff(self, listed: np.ndarray | None) -> float | np.ndarray:
        """LIGGGHTS' ``neighbor->cutneighmax`` in m for the particles ``listed`` (None:
        all): past it a wall leaves a particle's history as it is."""
        return self._cutneighmax

    def _list_walls(self, rows: np.ndarray | None = None) -> None:
        """Each wall's neighbor build (``FixWallGran::pre_force`` after a reneighbor):
        :attr:`wall_near` from the positions now, for the particles ``rows`` (None: all)."""
        p, skin = self.particles, self.neighbor.skin
        for wall in self.walls:
            near = getattr(wall, "near", None)
            if near is None:  # a wall without a list: every particle
                continue
            if rows is None:
                self.wall_near[id(wall)] = near(p.x, p.radius, skin)
            else:
                self.wall_near[id(wall)][rows] = near(cols(p.x, rows), p.radius.take(rows),
                                                      skin)
        self._index_walls()

    def _index_walls(self) -> None:
        """The listed members of each wall, as :meth:`_wall_gaps` reads them, and who may
        hold a wall history (after a build, a change of groups or particles, a checkpoint
        load)."""
        p = self.particles
        for wall in self.walls:
            key = id(wall)
            hist = self.wall_history[key]  # -0.0 counts: LIGGGHTS would write +0.0 over it
            self._wall_held[key] = (np.signbit(hist) | (hist != 0.0)).any(axis=0)
            listed = self.wall_near[key]
            members = self._wall_members[key]
            if members is not None:  # LIGGGHTS skips the atoms outside the group: no
                listed = listed & members  # contact, no reset
            if np.count_nonzero(listed) == p.n:
                self._wall_listed[key] = (None, p.radius)
            else:
                idx = listed.nonzero()[0]
                self._wall_listed[key] = (idx, p.radius.take(idx))

    def pair_contacts(self) -> dict[str, np.ndarray]:
        """Touching pairs re-evaluated now, without history update.

        What LIGGGHTS ``compute pair/gran/local pos vel id force torque history
        contactArea delta`` reports (spec 1 and the reference README): the current
        (end-of-step) state, forces and torques on particle i including the epsd3 torque,
        the stored histories, the geometric contact area and the overlap. Nothing in the
        simulation changes.

        Returns
        -------
        dict of str to ndarray
            ``i``, ``j`` (indices), ``id_i``, ``id_j``, ``x_i``, ``x_j``, ``v_i``, ``v_j``,
            ``force``, ``torque`` (each (3, m)), ``history`` (h, m), ``contact_area`` (m^2),
            ``delta`` (m) and ``periodic`` (j is a periodic image; ``x_j`` is the image's
            position), each column per contact, in neighbor-list order.
        """
        p, pairs = self.particles, self.pairs
        const = self._listed_constants()
        d = self._pair_deltas()
        rsq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
        radsum = const.radsum
        # LIGGGHTS lists a pair across a periodic boundary twice, and reports the copy of
        # the atom with the larger id (ComputePairGranLocal::add_pair)
        seen = np.ones(rsq.size, bool)
        if pairs.ghost.size:
            g = pairs.ghost
            seen[g] = p.id[pairs.i[g]] > p.id[pairs.j[g]]
        touch = np.flatnonzero((rsq < const.radsum_sq) & seen)
        i, j = pairs.i[touch], pairs.j[touch]
        c = const.take(touch)
        src, jg = p, j
        at = np.flatnonzero(np.isin(touch, pairs.ghost)) if pairs.ghost.size else touch[:0]
        if at.size and self._ghost_vel is not None:
            # LIGGGHTS' ghost images keep the v and omega of the last force evaluation (the
            # half step) until the next step's communication: a contact dump sees those
            k = np.searchsorted(pairs.ghost, touch[at])
            src = SimpleNamespace(v=np.concatenate([p.v, self._ghost_vel[0][:, k]], axis=1),
                                  omega=np.concatenate([p.omega, self._ghost_vel[1][:, k]],
                                                       axis=1))
            jg = j.copy()
            jg[at] = p.n + np.arange(at.size)
        geo = pair_geometry(src, i, jg, c, cols(d, touch), rsq[touch])
        hist = cols(pairs.history, touch)
        out = contact_forces(self.model, self.tables, geo, c.itype, hist.copy(), dt=self.dt,
                             update_history=False)
        x_j = p.x[:, j]
        if pairs.ghost.size:  # the periodic image a ghost pair sees
            x_j = x_j + pairs.shift[:, touch] * pairs.prd[:, None]
        r = np.sqrt(rsq[touch])
        ri, rj = p.radius[i], p.radius[j]
        area = -np.pi / 4 * ((r - ri - rj) * (r + ri - rj) * (r - ri + rj) * (r + ri + rj)) / (
            rsq[touch])
        # LIGGGHTS sums each contact into zeroed records (+0.0 + ...), so it never reports -0;
        # adding +0.0 does the same and changes nothing else
        return {"i": i, "j": j, "id_i": p.id[i], "id_j": p.id[j], "x_i": p.x[:, i],
                "x_j": x_j, "v_i": p.v[:, i], "v_j": p.v[:, j],
                "force": out.force_i + 0.0, "torque": out.torque_i + 0.0, "history": hist,
                "contact_area": area, "delta": radsum[touch] - r,
                "periodic": pairs.shift[:, touch].any(axis=0)}

    def wall_contacts(self) -> list[dict[str, np.ndarray]]:
        """Particle-wall contacts re-evaluated now, without history update, per wall.

        The wall counterpart of :meth:`pair_contacts` (LIGGGHTS' ``compute
        wall/gran/local`` exists only for mesh walls): for each wall
        (:class:`~epsd3.dem.walls.Wall`) in fix order, the touching particles ``i`` and
        ``id``, the force and torque on each (3, m), the epsd3 torque ``rolling`` (3, m)
        and its ``capped`` flags, the ``sliding`` flags, the normal force ``fn``, the stored
        ``history`` (h, m) and the overlap ``delta`` in m. Nothing in the simulation changes.
        """
        p = self.particles
        result = []
        for wall in self.walls:
            touch, gap = self._wall_gaps(wall, clear=False)
            geo = wall_geometry(p, wall, touch, gap, dimension=self.dimension)
            hist = cols(self.wall_history[id(wall)], touch)
            rows = p.type if self.type_rows is None else self.type_rows
            out = contact_forces(self.model, self.tables, geo, rows[touch], hist.copy(),
                                 dt=self.dt, update_history=False)
            result.append({"i": touch, "id": p.id[touch], "force": out.force_i + 0.0,
                           "torque": out.torque_i + 0.0, "rolling": out.rolling,
                           "capped": out.capped, "sliding": out.sliding, "fn": out.fn,
                           "history": hist, "delta": -gap})
        return result

    # ------------------------------------------------------------------ stepping
    def setup(self) -> None:
        """LIGGGHTS run setup: neighbor build, then forces without history update.

        Before the first setup of a simulation, :func:`epsd3.dem.stability.warn_if_unsafe`
        warns (:class:`~epsd3.errors.TimestepWarning`) when ``dt`` is above the safe
        fraction of a contact mode's critical time step.

        Raises
        ------
        InputError
            Before anything is computed, naming the particle and the array: a position,
            velocity, spin or history that is NaN or inf, or a radius or mass that is not
            positive (:meth:`Particles.validate <epsd3.dem.particles.Particles.validate>`);
            after the neighbor build, two particles with coincident centres (their
            contact has no normal), naming both ids.
        """
        p = self.particles
        p.validate()  # it may have been changed since the last run
        self._check_histories()
        if not self._timestep_checked:
            self._timestep_checked = True
            warn_if_unsafe(self, stacklevel=3)
        self._constants_of = None  # particles may have been changed between runs
        self._rebuild(self.step_count, setup=True)
        self._build_mesh_lists(setup=True)
        coincident = coincident_centres(p, self.pairs.i, self.pairs.j)
        if coincident is not None:
            raise InputError(coincident[1])
        moving = self._initial_before or self._initial_after
        if moving:
            self._setup_initial(before_forces=True)
        self.compute_forces(update_history=False)
        for fix in self._pre_exchange:  # Modify::setup, after the setup forces
            fix.setup(self)
        if moving:
            self._setup_initial(before_forces=False)
        if self.energy is not None:
            self.energy.begin(setup=True)

    def _setup_bins(self) -> None:
        """LIGGGHTS' neighbor cutoff (``PairGran::init_one``, from the radii at the run's
        start) and the neighbor bins of the box (``Neighbor::setup_bins``; none with
        ``neighbor ... nsq``)."""
        self._cutneighmax = self.neighbor.cutoff(self.particles.radius)
        dom = self.domain
        self._bins = None if dom is None or self.neighbor.style == "nsq" else NeighborBins.of(
            dom.lo, dom.hi, self._cutneighmax, self.dimension)

    def _rebuild(self, step: int, *, setup: bool = False) -> None:
        """A neighbor build at ``step`` as ``Verlet::setup`` / ``Verlet::run`` does it:
        wrap the periodic dimensions, shrink-wrap the box (new bins), sort the atoms (at a
        setup, or when due), make the ghost images, build the list."""
        p, dom = self.particles, self.domain
        if dom is None:
            self.pairs.build(p.x, p.radius, self.order)
            self._list_walls()
            return
        dom.pbc(p.x, p.image)
        if dom.shrink:
            dom.reset_box(p.x)
        if setup or dom.shrink:
            self._setup_bins()
        if setup or self.order.sort_due(step):
            self.order.sort_atoms(p.x, dom.lo, dom.hi, self._cutneighmax, step,
                                  self.dimension)
        ghosts = None
        if dom.periodic.any():
            ghosts = dom.ghosts(p.x, p.radius, self._cutneighmax, self.neighbor.skin)
        self.pairs.build(p.x, p.radius, self.order, self._bins, ghosts, dom.prd)
        self._list_walls()

    def _check_histories(self) -> None:
        """Refuse NaN or inf in the pair and wall histories (the particles validate their own)."""
        pairs, ids = self.pairs, self.particles.id
        bad = np.flatnonzero(~np.isfinite(pairs.history).all(axis=0))
        if bad.size:
            a, b = int(pairs.i[bad[0]]), int(pairs.j[bad[0]])
            raise InputError(f"`pairs.history` holds NaN or inf for the pair of particles {a} "
                             f"(id {int(ids[a])}) and {b} (id {int(ids[b])}); every history "
                             f"must be finite (zero it, or load a good checkpoint)")
        for k, wall in enumerate(self.walls):
            bad = np.flatnonzero(~np.isfinite(self.wall_history[id(wall)]).all(axis=0))
            if bad.size:
                raise InputError(f"`wall_history` of wall {k} holds NaN or inf for particle "
                                 f"{int(bad[0])} (id {int(ids[bad[0]])}); every history must "
                                 f"be finite (zero it, or load a good checkpoint)")

    def add_particles(self, new: Particles) -> None:
        """Append particles, as LIGGGHTS' ``create_atom`` appends them to the local arrays.

        Meant for a ``"pre_exchange"`` fix (an insertion), which runs after the drift of a
        step and before its neighbor build: the new particles take that step's forces and
        final half-kick only, as in LIGGGHTS. Called between steps, they take the whole next
        step. Either way the next step rebuilds the neighbor list (the positions of the last
        build no longer match), as LIGGGHTS' ``next_reneighbor`` forces it. The new
        particles start without wall contact history and are integrated; the fixes stay
        (:meth:`set_fixes` replaces them, e.g. for groups that grew).

        Parameters
        ----------
        new : Particles
            The particles to append (their ``id`` must be new).

        Raises
        ------
        InputError
            If the energy ledger is on (it does not follow particles that appear), or if a
            new particle's type exceeds the registry's or its id is taken (nothing is
            changed then).
        """
        if self.energy is not None:
            raise InputError("the energy ledger cannot follow particles added during a run; "
                             "run without `energy=True`")
        if new.n and int(new.type.max()) > self.tables.ntypes:
            raise InputError(f"atom type {int(new.type.max())} exceeds the "
                             f"{self.tables.ntypes} types of the registry")
        p, k = self.particles, new.n
        taken = np.intersect1d(p.id, new.id)
        if taken.size:
            raise InputError(f"the new particles' `id` {int(taken[0])} is taken")
        n_old = p.n
        for name in ("x", "v", "omega", "force", "torque", "image"):
            setattr(p, name, np.concatenate([getattr(p, name), getattr(new, name)], axis=1))
        for name in ("radius", "mass", "type", "id"):
            setattr(p, name, np.concatenate([getattr(p, name), getattr(new, name)]))
        self.order.append(k)  # LIGGGHTS' create_atom: at the end of the local arrays
        width = self.model.history_width
        for wall in self.walls:
            key = id(wall)
            self.wall_history[key] = np.concatenate([self.wall_history[key],
                                                     np.zeros((width, k))], axis=1)
            # listed at the next build, which the new positions force
            self.wall_near[key] = np.concatenate([self.wall_near[key], np.zeros(k, bool)])
            members = self._wall_members[key]  # a wall's group gains no one by insertion
            if members is not None:
                self._wall_members[key] = np.concatenate([members, np.zeros(k, bool)])
        self._index_walls()
        for mesh_wall in self.mesh_walls:
            mesh_wall.grow(k)
        self._integrate(np.concatenate([self.group, np.arange(n_old, n_old + k)]))
        self._constants_of = None

    def set_fixes(self, fixes: Sequence[Fix], *, integrate: ArrayLike | None = None) -> None:
        """Replace the fixes and the integrated particles, within a run.

        Parameters
        ----------
        fixes : sequence of Fix
            As for the constructor. The walls must be the same walls in the same order
            (e.g. rebuilt from the same script lines): their contact histories carry over.
        integrate : array_like of int, optional
            Indices of the particles ``fix nve/sphere`` moves (default all).

        Raises
        ------
        InputError
            If the number of walls changes.
        """
        fixes = tuple(fixes)
        walls = tuple(f for f in fixes if f.hook == "wall")
        if len(walls) != len(self.walls):
            raise InputError(f"`fixes` must keep the {len(self.walls)} walls (it has "
                             f"{len(walls)}): their contact histories carry over")
        mesh_walls = tuple(f for f in fixes if f.hook == "mesh_wall")
        if len(mesh_walls) != len(self.mesh_walls):
            raise InputError(f"`fixes` must keep the {len(self.mesh_walls)} mesh walls (it has "
                             f"{len(mesh_walls)}): their contact histories carry over")
        for new, old in zip(mesh_walls, self.mesh_walls, strict=True):
            new.adopt(old)
        self.mesh_walls = mesh_walls
        for store in (self.wall_history, self.wall_near):
            kept = [store.pop(id(old)) for old in self.walls]
            store.update({id(w): a for w, a in zip(walls, kept, strict=True)})
        self.fixes, self.walls = fixes, walls
        self._wall_members = {id(w): group_mask(w, self.particles.n) for w in walls}
        self._index_walls()
        self._pre_exchange = tuple(f for f in fixes if f.hook == "pre_exchange")
        self._plan_initial()
        self._fix_plan = self._plan_fixes()
        self._integrate(np.arange(self.particles.n) if integrate is None else integrate)

    def _integrate(self, group: ArrayLike) -> None:
        """``fix nve/sphere`` on the particles ``group`` (indices) from now on."""
        self.group = np.asarray(group, np.int64)
        self.integrator = NveSphere(self.particles, self.group, self.dt, self.dimension)

    def step(self) -> None:
        """One velocity-Verlet step (after :meth:`setup`).

        A ``"pre_exchange"`` fix whose ``next_reneighbor`` is this step forces the neighbor
        build (``Neighbor::decide``); at every build the ``pre_exchange`` fixes run first,
        after the drift, and may add particles (:meth:`add_particles`).
        """
        p = self.particles
        for fix in self._initial_before:  # Modify::initial_integrate, in the fixes' order
            fix.initial_integrate(self)
        self.integrator.initial_integrate()
        for fix in self._initial_after:
            fix.initial_integrate(self)
        step = self.step_count + 1
        forced = self._pre_exchange + self.mesh_walls  # fixes with next_reneighbor
        if any(f.next_reneighbor == step for f in forced) or self.pairs.decide(p.x):
            for fix in self._pre_exchange:  # Modify::pre_exchange, before pbc, sort and build
                fix.pre_exchange(self)
            self._rebuild(step)
            self._build_mesh_lists(setup=False)
        else:  # FixMesh::pre_force: a moving mesh may force the next step's build
            for mesh_wall in self.mesh_walls:
                mesh_wall.decide(step, self.neighbor.skin)
        self.compute_forces(update_history=True)
        self.integrator.final_integrate()
        self.step_count += 1
        if self.energy is not None:
            self.energy.end_step()

    def run(self, steps: int, *, record_every: int = 1, setup: bool = True,
            progress: bool = False, guard: bool | str | os.PathLike[str] = True
            ) -> Trajectory:
        """A LIGGGHTS ``run``: setup, then ``steps`` steps, recording every k-th state.

        Parameters
        ----------
        steps : int
            Number of steps.
        record_every : int, default 1
            Record every k-th step (and the last one). The state before the first
            step is recorded first.
        setup : bool, default True
            Do the LIGGGHTS run setup (neighbor build, forces without history update).
            ``False`` continues exactly where the last step (or a loaded checkpoint)
            left off, so that runs split anywhere give the bits of one long run, which
            LIGGGHTS cannot do (its setup changes the forces of the next step).
        progress : bool, default False
            A progress bar on standard error when it is a terminal.
        guard : bool or path-like, default True
            Stop at the first step where a particle moves more than the smallest radius,
            turns more than a radian or goes NaN, with the last good state (at most 100
            steps old) written to a new file: ``epsd3-last-good-STEP.npz`` in the current
            folder (``True``) or in the folder given, or the file name given (see
            :class:`epsd3.dem.guard.Guard`). ``False`` runs unguarded.

        Raises
        ------
        InstabilityError
            When the guard sees the run go unstable (the message names the step, the
            particle, the likely cause and the saved file).
        InputError
            When the setup finds a state that is not finite or two particles with
            coincident centres (see :meth:`setup`).
        """
        if steps < 0 or record_every < 1:
            raise InputError("`steps` must be >= 0 and `record_every` >= 1")
        if setup:
            self.setup()
        elif self.pairs.builds == 0:
            raise InputError("`setup=False` needs a simulation that was set up or loaded "
                             "from a checkpoint")
        elif self.energy is not None:
            self.energy.begin(setup=False)
        ledger = self.energy
        rows = _Recording(self, 1 + steps // record_every + (steps % record_every != 0))
        rows.add(self)
        if ledger is not None:
            ledger.mark()
        first = self.step_count
        bar = ProgressBar(progress, first, first + steps)
        watch = None
        if guard is not False:
            watch = self._guard_class(self, path="." if guard is True else guard)
        for k in range(1, steps + 1):
            self.step()
            if watch is not None:
                watch.check()
            if k % record_every == 0 or k == steps:
                rows.add(self)
                if ledger is not None:
                    ledger.mark()
            if k % bar.every == 0:
                bar.update(self.step_count)
        bar.update(self.step_count, final=True)
        return rows.trajectory(None if ledger is None else ledger.record())

    def snapshot(self) -> tuple:
        """The current state as one :class:`Trajectory` row (copies); see ``Trajectory.stack``."""
        p = self.particles
        return (self.step_count, self.time, p.x.copy(), p.v.copy(), p.omega.copy(),
                p.force.copy(), p.torque.copy(), self.n_contacts)


class _Recording:
    """The arrays of a :class:`Trajectory` of ``rows`` rows, allocated at once and filled
    row by row with the state of ``sim`` (the rows of :meth:`Simulation.snapshot`, without a
    list of copies to stack at the end)."""

    def __init__(self, sim: Simulation, rows: int) -> None:
        n = sim.particles.n
        self.step = np.empty(rows, np.int64)
        self.t = np.empty(rows)
        self.state = tuple(np.empty((rows, 3, n)) for _ in range(5))  # x, v, omega, f, tq
        self.n_contacts = np.empty(rows, np.int64)
        self.k = 0

    def add(self, sim: Simulation) -> None:
        """Record the current state of ``sim`` as the next row.

        Raises
        ------
        InputError
            If the number of particles changed since the first row (a run that inserts
            particles cannot be recorded as one array per quantity).
        """
        p, k = sim.particles, self.k
        if p.n != self.state[0].shape[2]:
            raise InputError(f"the number of particles changed during the run (from "
                             f"{self.state[0].shape[2]} to {p.n} at step {sim.step_count}): a "
                             f"Trajectory holds one array per quantity; record a run that "
                             f"inserts particles in parts, or with the script runner's dumps")
        self.step[k] = sim.step_count
        self.t[k] = sim.time
        for out, a in zip(self.state, (p.x, p.v, p.omega, p.force, p.torque), strict=True):
            out[k] = a
        self.n_contacts[k] = sim.n_contacts
        self.k = k + 1

    def trajectory(self, energy: EnergyRecord | None) -> Trajectory:
        """The recorded rows as a :class:`Trajectory` (with the energy ledger's record)."""
        return Trajectory(self.step, self.t, *self.state, self.n_contacts, energy)
