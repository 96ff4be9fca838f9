"""Ensembles: N independent replicas of a scene stepped as one simulation.

A calibration runs one small scene for many parameter sets. :class:`Ensemble` puts the
replicas (lone :class:`~epsd3.dem.simulation.Simulation` objects) into one simulation
whose every step evaluates all their contacts in one vectorised pass, and gives each
replica the trajectory it has alone, bit for bit:

- the particles are concatenated replica after replica (replica r owns a slice);
- the material tables are stacked (:meth:`MaterialTables.stack
  <epsd3.dem.model.MaterialTables.stack>`): each particle reads the rows of its replica
  (``Simulation.type_rows``), a scalar the replicas do not share is read per contact;
- the neighbor list decides and builds per replica (:mod:`epsd3.dem.replica_pairs`), so
  pairs exist only within a replica, in its lone order, with its lone histories;
- the k-th fix of every replica: equal ones (same class and parameters) are one fix over
  the union of their groups, distinct ones are kept, each over its replica's particles
  (so the cost of a fix grows with the number of its distinct values);
- the guard checks every replica as alone and names the first unstable one.

What must agree is :func:`ensemble_key`; what is refused is listed in ``docs/ensemble.md``.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable, Hashable, Sequence

import numpy as np

from epsd3.dem.fixes import AddForce, Fix
from epsd3.dem.guard import MAX_TURN, Guard
from epsd3.dem.model import MaterialTables
from epsd3.dem.particles import Particles
from epsd3.dem.replica_pairs import ReplicaPairs
from epsd3.dem.simulation import Simulation, Trajectory
from epsd3.dem.stability import warn_if_unsafe_many
from epsd3.errors import InputError, InstabilityError

__all__ = ["Ensemble", "ensemble_key"]

#: What the parts of :func:`ensemble_key` are, in its order (for the refusal messages).
KEY_PARTS = ("the time step", "the contact model", "the dimension", "the precision",
             "the number of atom types", "the neighbor settings", "the domain box",
             "atom_modify sort", "the fix kinds in order", "the step count")


def _refusal(sim: Simulation) -> str | None:
    """Why ``sim`` cannot be a replica, or None."""
    if sim.energy is not None:
        return "it keeps the energy ledger (run the replicas without `energy=True`)"
    if sim.mesh_walls:
        return "it has mesh walls (not supported in an ensemble)"
    if sim.particles.n == 0:
        return "it has no particles"
    for fix in sim.fixes:
        if fix.hook == "pre_exchange":
            return (f"its fix {type(fix).__name__} inserts particles (pre_exchange fixes "
                    f"change the particle count, which an ensemble's slices cannot follow)")
        if fix.hook == "initial_integrate":
            return f"its fix {type(fix).__name__} moves a mesh (not supported in an ensemble)"
        if isinstance(fix, AddForce) and callable(fix.force):
            return ("its AddForce has a callable force (it is called with the whole "
                    "ensemble; give a constant force)")
    dom = sim.domain
    if dom is not None and (dom.periodic.any() or dom.shrink):
        return (f"its domain boundary {dom.boundary!r} is periodic or shrink-wrapped (an "
                f"ensemble needs fixed boundaries, 'ffffff', or no domain)")
    return None


def ensemble_key(sim: Simulation) -> Hashable:
    """What replicas of one :class:`Ensemble` must share, as a hashable tuple.

    The time step, the contact model and its options, the dimension, the precision, the
    number of atom types, the neighbor settings, the domain box (or None) and its sort
    settings, the classes of the fixes in order and the step count (the parts are named
    in :data:`KEY_PARTS`). Everything else may differ: any per-type or per-type-pair
    property, the scalar properties, the particles (count, radii, masses, state), the
    fixes' parameters and groups, the integrated group.
    """
    dom = sim.domain
    box = None if dom is None else (tuple(dom.lo.tolist()), tuple(dom.hi.tolist()),
                                    dom.boundary)
    return (sim.dt, sim.model, sim.dimension, sim.tables.dtype.str, sim.tables.ntypes,
            sim.neighbor, box, sim.order.sort, tuple(type(f).__qualname__ for f in sim.fixes),
            sim.step_count)


class _ReplicaGuard(Guard):
    """The run guard of every replica: the checks of :class:`~epsd3.dem.guard.Guard`, each
    replica against its own smallest moving radius; the first unstable one is named.

    No state is kept (an ensemble's state is not one replica's checkpoint): the error
    names the replica, whose lone run with a guard keeps its last good state.
    """

    def __init__(self, sim: _EnsembleSimulation, **_: object) -> None:
        self.sim = sim
        self.path = None
        self._good_step = None
        self._size()

    def _size(self) -> None:
        sim = self.sim
        p = sim.particles
        moving = np.zeros(p.n, bool)
        moving[sim.group] = True
        r = np.where(moving, p.radius, np.inf)
        self._r_min_of = np.minimum.reduceat(r, sim.offsets[:-1])
        self._r_min = float(self._r_min_of.min())
        self._abs = np.empty_like(p.v)
        self._finite = np.empty(p.x.shape, bool)

    def keep(self) -> None:
        """Nothing: see the class notes."""

    def check(self) -> None:
        sim = self.sim
        p, dt = sim.particles, sim.dt
        v_max = np.max(np.abs(p.v, out=self._abs), initial=0.0)
        w_max = np.max(np.abs(p.omega, out=self._abs), initial=0.0)
        if (v_max * dt <= self._r_min and w_max * dt <= MAX_TURN
                and np.isfinite(p.x, out=self._finite).all()):
            return  # every replica passes
        starts = sim.offsets[:-1]
        v_of = np.maximum.reduceat(np.abs(p.v).max(axis=0), starts)
        w_of = np.maximum.reduceat(np.abs(p.omega).max(axis=0), starts)
        finite = np.logical_and.reduceat(np.isfinite(p.x).all(axis=0), starts)
        ok = (v_of * dt <= self._r_min_of) & (w_of * dt <= MAX_TURN) & finite
        if ok.all():
            return
        r = int(np.flatnonzero(~ok)[0])
        a, b = sim.offsets[r], sim.offsets[r + 1]
        # the particle furthest beyond a bound (NaN or inf anywhere: beyond all)
        beyond = np.maximum(np.abs(p.v[:, a:b]).max(axis=0) * dt / self._r_min_of[r],
                            np.abs(p.omega[:, a:b]).max(axis=0) * dt / MAX_TURN)
        finite = np.isfinite(p.x[:, a:b]).all(axis=0) & ~np.isnan(beyond)
        k = int(np.argmax(np.where(finite, beyond, np.inf)))
        raise InstabilityError(
            f"step {sim.step_count}: replica {r} went unstable (particle {k} of it: x "
            f"{p.x[:, a + k].tolist()}, v {p.v[:, a + k].tolist()}, omega "
            f"{p.omega[:, a + k].tolist()}): a particle moved more than its replica's "
            f"smallest radius, turned more than {MAX_TURN:g} rad in one step or went NaN; "
            f"its time step {dt:g} s is most likely above a contact mode's critical step. "
            f"Run replica {r} alone with a guard to keep its last good state.",
            step=sim.step_count, particle=k, replica=r)


class _EnsembleSimulation(Simulation):
    """The one simulation of an ensemble's replicas (see the module notes)."""

    offsets: np.ndarray
    pairs: ReplicaPairs
    _guard_class = _ReplicaGuard

    #: (first step, steps, record_every, rows) of the run being recorded, or None: the
    #: contacts of each replica at the recorded steps (``n_contacts`` counts them all)
    counting: tuple[int, int, int, list[np.ndarray]] | None = None
    #: Called as ``on_step(sim)`` after every step of a run (:meth:`Ensemble.run`), or None
    on_step: Callable[[Simulation], None] | None = None

    def _rebuild(self, step: int, *, setup: bool = False) -> None:
        """Each due replica's build as alone (:meth:`ReplicaPairs.rebuild
        <epsd3.dem.replica_pairs.ReplicaPairs.rebuild>`)."""
        pairs = self.pairs
        pairs.rebuild(self.particles.x, self.particles.radius, step, setup=setup)
        self._list_walls(None if setup else pairs.due.take(pairs.replica_of).nonzero()[0])

    def _wall_cutoff(self, listed: np.ndarray | None) -> float | np.ndarray:
        """Each listed particle's replica's neighbor cutoff, as alone."""
        reps = self.pairs.replica_of
        return self.pairs.cutoffs.take(reps if listed is None else reps.take(listed))

    def step(self) -> None:
        """:meth:`Simulation.step`, and each replica's contacts at the recorded steps."""
        plan = self.counting
        if plan is not None and not plan[3]:  # the row before the first step
            plan[3].append(self.contacts_per_replica())
        super().step()
        if plan is not None:
            k = self.step_count - plan[0]
            if k % plan[2] == 0 or k == plan[1]:
                plan[3].append(self.contacts_per_replica())
        if self.on_step is not None:
            self.on_step(self)

    def contacts_per_replica(self) -> np.ndarray:
        """Touching pairs and wall contacts of each replica now, as its lone
        ``n_contacts`` counts them at the force evaluation of the step."""
        pairs, reps = self.pairs, self.pairs.replica_of
        r = self.offsets.size - 1
        count = np.zeros(r, np.int64)
        if pairs.i.size:
            d = self._pair_deltas()
            rsq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
            touch = rsq < self._listed_constants().radsum_sq
            count += np.bincount(reps.take(pairs.i[touch]), minlength=r)
        for wall in self.walls:  # who touches it now, as at the step's force evaluation
            touch = self._wall_gaps(wall, clear=False)[0]
            count += np.bincount(reps.take(touch), minlength=r)
        return count


def _regroupable(fix: Fix) -> bool:
    """True for a fix that can be given other particles: a dataclass with a ``group``."""
    return dataclasses.is_dataclass(fix) and any(f.name == "group"
                                                 for f in dataclasses.fields(fix))


def _by_value(sims: Sequence[Simulation], k: int) -> list[tuple[Fix, list[int]]]:
    """The distinct values of the k-th fix of the replicas (groups aside), each with the
    replicas that have it, in order of first appearance."""
    found: list[tuple[Fix, list[int]]] = []
    index: dict[Hashable, int] = {}
    for r, sim in enumerate(sims):
        fix = sim.fixes[k]
        if _regroupable(fix):
            fix = dataclasses.replace(fix, group=None)
        elif getattr(fix, "group", None) is not None:
            raise InputError(f"replica {r}'s fix {k} ({type(fix).__name__}) has a group but "
                             f"no dataclass `group` field: an ensemble cannot give it the "
                             f"replica's particles")
        try:
            at = index.setdefault(fix, len(found))
        except TypeError:  # unhashable: compared one by one
            at = next((i for i, (f, _) in enumerate(found) if f == fix), len(found))
        if at == len(found):
            found.append((fix, []))
        found[at][1].append(r)
    return found


def _merged_fixes(sims: Sequence[Simulation], offsets: np.ndarray
                  ) -> tuple[list[Fix], list[list[tuple[Fix, list[int]]]]]:
    """The fixes of the ensemble and, per fix position, (ensemble fix, its replicas): one
    fix per distinct value, over the union of its replicas' groups."""
    n = int(offsets[-1])
    fixes: list[Fix] = []
    plan: list[list[tuple[Fix, list[int]]]] = []
    for k in range(len(sims[0].fixes)):
        here = []
        for fix, members in _by_value(sims, k):
            if _regroupable(fix):
                idx = []
                for r in members:
                    group = getattr(sims[r].fixes[k], "group", None)
                    idx.append((np.arange(sims[r].particles.n) if group is None
                                else np.asarray(group, np.int64)) + offsets[r])
                union = np.sort(np.concatenate(idx))
                if union.size != n:
                    fix = dataclasses.replace(fix, group=tuple(union.tolist()))
            elif len(members) != len(sims):
                raise InputError(f"fix {k} ({type(fix).__name__}) differs between replicas "
                                 f"and has no group to tell them apart")
            fixes.append(fix)
            here.append((fix, members))
        plan.append(here)
    return fixes, plan


def _check(sims: list[Simulation]) -> None:
    """Refuse replicas that cannot share an ensemble, naming the replica and why."""
    if not sims:
        raise InputError("an ensemble needs at least one replica")
    for r, sim in enumerate(sims):
        if not isinstance(sim, Simulation):
            raise InputError(f"replica {r} is a {type(sim).__name__}, not a Simulation")
        why = _refusal(sim)
        if why is not None:
            raise InputError(f"replica {r} cannot be in an ensemble: {why}")
    first = ensemble_key(sims[0])
    for r, sim in enumerate(sims[1:], 1):
        key = ensemble_key(sim)
        if key != first:
            part = next(k for k, (a, b) in enumerate(zip(key, first, strict=True))
                        if a != b)
            raise InputError(f"replica {r} differs from replica 0 in {KEY_PARTS[part]} "
                             f"({key[part]!r} against {first[part]!r}); replicas of one "
                             f"ensemble must share it (ensemble_key)")
    if len({id(s) for s in sims}) != len(sims) or len(
            {id(s.particles) for s in sims}) != len(sims):
        raise InputError("the replicas must be distinct simulations with their own "
                         "particles (build one per replica)")


class Ensemble:
    """Replicas of a scene stepped together, each bit-identical to its lone run.

    Parameters
    ----------
    sims : sequence of Simulation
        The replicas: lone simulations, built (and possibly run before, or loaded from a
        checkpoint), with equal :func:`ensemble_key`. They are not changed until
        :meth:`run` writes each one's end state back.

    Raises
    ------
    InputError
        Naming the replica and the reason: a feature an ensemble does not support
        (``docs/ensemble.md``), or a part of :func:`ensemble_key` that differs from
        replica 0's.

    Examples
    --------
    >>> from epsd3.analysis.scenes import rolling_sphere
    >>> sims = [rolling_sphere(rmu=rmu) for rmu in (0.05, 0.1, 0.2)]
    >>> trajs = Ensemble(sims).run(1000, record_every=100)
    >>> [float(t.v[-1, 0, 0]) < 0.5 for t in trajs]
    [True, True, True]
    """

    def __init__(self, sims: Sequence[Simulation]) -> None:
        sims = list(sims)
        _check(sims)
        self.sims = sims
        sizes = [s.particles.n for s in sims]
        self.offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
        self.sim = self._combine()
        self._ran = False

    @property
    def replicas(self) -> int:
        """Number of replicas."""
        return len(self.sims)

    def _combine(self) -> _EnsembleSimulation:
        """The one simulation of all replicas, in the replicas' current state."""
        sims, off = self.sims, self.offsets
        s0 = sims[0]
        parts = [s.particles for s in sims]
        cat = {name: np.concatenate([getattr(p, name) for p in parts], axis=-1)
               for name in ("x", "v", "omega", "radius", "mass", "type")}
        ids, base = [], 0
        for p in parts:  # ids stay distinct: each replica's shifted past the last
            ids.append(p.id + base)
            base += int(p.id.max())
        particles = Particles(**cat, id=np.concatenate(ids))
        for name in ("force", "torque", "image"):
            setattr(particles, name, np.concatenate([getattr(p, name) for p in parts], axis=1))
        tables = MaterialTables.stack([s.tables for s in sims])
        fixes, self._fix_plan = _merged_fixes(sims, off)
        group = np.concatenate([s.group + o for s, o in zip(sims, off, strict=False)])
        every = group.size == particles.n and np.array_equal(group, np.arange(particles.n))
        sim = _EnsembleSimulation(
            particles, tables, s0.model, dt=s0.dt, fixes=fixes,
            integrate=None if every else group, neighbor=s0.neighbor,
            dimension=s0.dimension, precision=np.dtype(tables.dtype).name,
            domain=s0.domain)
        sim.offsets = off
        sizes = np.diff(off)
        sim.type_rows = (np.repeat(np.arange(len(sims)), sizes) * (tables.ntypes + 1)
                         + particles.type)
        sim.pairs = ReplicaPairs(s0.neighbor, s0.model.history_width,
                                 [s.pairs for s in sims], [s.order for s in sims], off,
                                 s0.domain, s0.dimension, [s._cutneighmax for s in sims],
                                 [s._bins for s in sims])
        sim.step_count = s0.step_count
        sim._timestep_checked = True  # each replica is checked itself (run)
        for k, here in enumerate(self._fix_plan):
            for fix, members in here:
                if fix.hook != "wall":
                    continue
                for store in ("wall_history", "wall_near"):
                    target = getattr(sim, store)[id(fix)]
                    for r in members:
                        lone = getattr(sims[r], store)[id(sims[r].fixes[k])]
                        target[..., off[r]:off[r + 1]] = lone
        sim._index_walls()
        return sim

    def run(self, steps: int, *, record_every: int = 1, setup: bool = True,
            progress: bool = False, guard: bool | str | os.PathLike[str] = True,
            check_timestep: bool = True,
            on_step: Callable[[Simulation], None] | None = None) -> list[Trajectory]:
        """:meth:`Simulation.run <epsd3.dem.simulation.Simulation.run>` of every replica.

        The run starts from the replicas' current state (a replica run alone since the
        last ensemble run continues from where it is).

        Parameters
        ----------
        steps, record_every, setup, progress
            As ``Simulation.run``.
        guard : bool or path-like, default True
            On or off (``False``). A path is accepted and unused: the ensemble keeps no last
            good state (the error names the replica to rerun alone with a guard).
        check_timestep : bool, default True
            Before a replica's first setup, :func:`~epsd3.dem.stability.warn_if_unsafe` as
            its lone setup does, for all replicas in one coupled solve
            (:func:`~epsd3.dem.stability.warn_if_unsafe_many`: about 1 ms a rolling-sphere
            replica, 3.5 ms alone); False skips it, for sweeps whose time step was checked
            once.
        on_step : callable, optional
            Called as ``on_step(sim)`` after every step (before the guard's check), with the
            ensemble's simulation (``sim.offsets`` slices its particles by replica); it may
            stop the run by raising (nothing is written back then).

        Returns
        -------
        list of Trajectory
            One per replica, each bit-identical to ``sims[r].run(...)`` alone; its
            ``n_contacts`` the replica's own. Afterwards ``sims[r]`` holds its replica's
            end state (particles, step count, pair and wall histories, counters), so that
            measurements on it and a later lone run (``setup=False`` included) continue
            from there.

        Raises
        ------
        InstabilityError
            At the first step where some replica goes unstable, naming the first such
            replica (nothing is written back then).
        InputError
            As ``Simulation.run`` (the message of a setup error names the particle of the
            ensemble; ``sims[r]`` alone names it in its replica).
        """
        if self._ran:  # the replicas may have moved on alone
            _check(self.sims)
            self.sim = self._combine()
        self._ran = True
        if setup and check_timestep:  # what each replica's first setup warns, in one solve
            unchecked = [sim for sim in self.sims if not sim._timestep_checked]
            for sim in unchecked:
                sim._timestep_checked = True
            warn_if_unsafe_many(unchecked, stacklevel=3)
        counts: list[np.ndarray] = []
        self.sim.counting = (self.sim.step_count, steps, record_every, counts)
        self.sim.on_step = on_step
        try:
            traj = self.sim.run(steps, record_every=record_every, setup=setup,
                                progress=progress, guard=guard is not False)
        finally:
            self.sim.counting = self.sim.on_step = None
        if not counts:  # no step: the one row is the state now
            counts.append(self.sim.contacts_per_replica())
        self._write_back()
        per_replica = np.array(counts)
        return [self._split(traj, per_replica[:, r].copy(), r) for r in range(self.replicas)]

    def _split(self, traj: Trajectory, n_contacts: np.ndarray, r: int) -> Trajectory:
        """Replica ``r``'s part of the ensemble's trajectory, with its contact counts."""
        a, b = self.offsets[r], self.offsets[r + 1]
        return Trajectory(traj.step.copy(), traj.t.copy(),
                          *(getattr(traj, f)[:, :, a:b].copy()
                            for f in ("x", "v", "omega", "force", "torque")),
                          n_contacts)

    def _write_back(self) -> None:
        """Each replica's end state into its simulation."""
        sim, off = self.sim, self.offsets
        p = sim.particles
        counts = sim.contacts_per_replica()
        for r, lone in enumerate(self.sims):
            a, b = off[r], off[r + 1]
            q = lone.particles
            for name in ("x", "v", "omega", "force", "torque", "image"):
                getattr(q, name)[...] = getattr(p, name)[:, a:b]
            lone.pairs, lone.order = sim.pairs.lone_state(r)
            lone._cutneighmax, lone._bins = float(sim.pairs.cutoffs[r]), sim.pairs.bins[r]
            lone._constants_of = None
            lone.step_count = sim.step_count
            lone.n_contacts = int(counts[r])
        for k, here in enumerate(self._fix_plan):
            for fix, members in here:
                if fix.hook != "wall":
                    continue
                for store in ("wall_history", "wall_near"):
                    source = getattr(sim, store)[id(fix)]
                    for r in members:
                        wall = self.sims[r].fixes[k]
                        getattr(self.sims[r], store)[id(wall)] = source[..., off[r]:off[r + 1]
                                                                         ].copy()
        for lone in self.sims:  # their walls' lists and histories changed
            lone._index_walls()
