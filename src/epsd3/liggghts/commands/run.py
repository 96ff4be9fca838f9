"""``run N``: the run-init checks, the stepper, the run loop and its output schedule.

Mirrors LIGGGHTS 3.8.0's ``src/run.cpp`` (``run N`` and its keywords, read by
:mod:`epsd3.liggghts.commands.run_options`: ``pre no`` skips the setup, ``every M`` runs chunks
and commands, ``start``/``stop`` bound ``ramp()``), ``Verlet::setup`` / ``Verlet::run``
(``src/verlet.cpp``: atoms leave a non-periodic box at a neighbor build, ``Comm::exchange``;
``thermo_modify lost ignore|warn|error``), ``PairGran::init_style`` and
``FixWallGran::init`` (the checks at the start of a run) and ``Output::setup`` /
``Output::write`` (``src/output.cpp``: dumps at setup only on a multiple of their interval or
with ``first yes``, thermo at setup, every N steps and on the last step of each run). The
physics is :class:`~epsd3.dem.simulation.Simulation`, built from the runner's state and the
fixes' parts (:func:`epsd3.liggghts.commands.fixes.stepper_parts`); the pair and wall
contact histories carry over from one run to the next.

In a dry run (``epsd3 check``) a run only sets up, unless it evaluates variables at its
steps and is small (:data:`DRY_RUN_PARTICLE_STEPS`): then it is stepped for real.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from epsd3.dem.guard import Guard
from epsd3.dem.neighbors import NeighborSettings
from epsd3.dem.simulation import Simulation
from epsd3.errors import CannotTell, Epsd3Error, InputError, ParseError, UnsupportedError
from epsd3.lexer import Command
from epsd3.liggghts.commands import computes, dumps, fix_insert, fix_mesh, thermo
from epsd3.liggghts.commands.common import SUBSET, Handler
from epsd3.liggghts.commands.fixes import (
    FIX_STYLES,
    end_of_step_fixes,
    step_variables,
    stepper_parts,
)
from epsd3.liggghts.commands.run_options import RunOptions, parse_run
from epsd3.liggghts.commands.run_settings import skin, step_size
from epsd3.liggghts.grammar.output import LEDGER_KEYWORDS
from epsd3.progress import ProgressBar

if TYPE_CHECKING:
    from epsd3.liggghts.script import ScriptRunner

#: Most particle-steps (steps x atoms) that the dry run of ``epsd3 check`` steps for real,
#: when a run evaluates variables at its steps; a larger such run is "cannot tell".
DRY_RUN_PARTICLE_STEPS = 20_000
#: Most outputs of an ``every v_name`` schedule that the dry run evaluates in one run.
DRY_RUN_OUTPUTS = 100_000



@dataclass(frozen=True)
class ThermoBlock:
    """The thermo output of one ``run``.

    Attributes
    ----------
    keywords : tuple of str
        The ``thermo_style`` words (``"step"``, ``"c_rke"``, ...).
    header : tuple of str
        LIGGGHTS' column names (``"Step"``, ``"rke"``, ...).
    rows : tuple of tuple
        One row per thermo output: ints for ``step``, ``atoms``, ``elapsed``, floats else,
        in SI units.
    """

    keywords: tuple[str, ...]
    header: tuple[str, ...]
    rows: tuple[tuple[float, ...], ...]

    def column(self, keyword: str) -> np.ndarray:
        """All values of one keyword (as written in ``thermo_style``)."""
        k = self.keywords.index(keyword)
        return np.array([row[k] for row in self.rows])


@dataclass(frozen=True)
class RunSummary:
    """One ``run N``: first step, number of steps, wall time (s), neighbor builds."""

    first_step: int
    steps: int
    seconds: float
    neighbor_builds: int



class RunPaused(Exception):  # noqa: N818 (control flow, not an error)
    """The first ``run`` of a runner with ``pause_at_run`` set, stopped before its setup.

    Raised through the front end, so that the script stops there; the run is then stepped
    elsewhere (an :class:`~epsd3.dem.ensemble.Ensemble` of such runs) and finished by
    :func:`finish_paused`.

    Attributes
    ----------
    command : Command
        The ``run`` line.
    simulation : Simulation
        The stepper the run would step, built and not set up.
    steps : int
        The run's steps.
    first : int
        Its first step.
    """

    def __init__(self, command: Command, simulation: Simulation, steps: int) -> None:
        super().__init__(f"{command.path}:{command.line}: paused at run {steps}")
        self.command, self.simulation, self.steps = command, simulation, steps
        self.first = simulation.step_count


def _pause_refusal(runner: ScriptRunner, opts: RunOptions) -> str | None:
    """Why this run needs its own steps (the per-step work of the run loop) and cannot be
    paused for an ensemble, or None: what the loop does besides stepping must be nothing
    but thermo values of the end state, which :func:`finish_paused` writes."""
    if runner.dry_run:
        return "a dry run does not step"
    if opts.every:
        return f"run ... every {opts.every} runs commands between its chunks"
    if runner.dumps:
        return f"dump {next(iter(runner.dumps))} writes during the run"
    for fid, rec in runner.fixes.items():
        if FIX_STYLES[rec.style].end_of_step is not None:
            return f"fix {fid} {rec.style} acts at the end of steps"
    names = step_variables(runner)
    if names:
        return f"{names[0]} is evaluated at every step"
    if runner.thermo.every_variable is not None:
        return f"thermo v_{runner.thermo.every_variable} evaluates a variable for its rows"
    for word in runner.thermo.keywords:
        if word.startswith(("v_", "f_")) or word in LEDGER_KEYWORDS:
            return (f"thermo keyword {word} is evaluated at every row (a variable may draw "
                    f"random numbers, a fix or the ledger needs the steps)")
    for cid, comp in runner.computes.items():
        if any(w.startswith("v_") for w in comp.cmd.args):
            return f"compute {cid} evaluates a variable"
    try:  # an error of the columns themselves: the lone run stops at its setup row
        thermo.column_formats(runner, thermo.columns(runner))
    except Epsd3Error as exc:
        return f"its thermo columns fail ({exc})"
    return None


def finish_paused(runner: ScriptRunner, paused: RunPaused, seconds: float) -> None:
    """End a paused run whose :class:`Simulation` was stepped elsewhere to its last step
    (and written back): the run's bookkeeping of :func:`_run`, with the thermo row of the
    last step, which is the row its lone run writes last (the rows before are not
    written; ``cpu`` is ``seconds``, the time of the steps elsewhere)."""
    sim = paused.simulation
    first, last = paused.first, paused.first + paused.steps
    assert sim.step_count == last, (sim.step_count, last)
    runner.sim, runner.window, runner.offset = sim, (first, last), 0
    runner.run_start = time.perf_counter() - seconds
    try:
        fields = thermo.columns(runner)
        rows: list[tuple] = []
        thermo.write_row(runner, fields, thermo.column_formats(runner, fields), rows)
    except (Epsd3Error, OSError) as exc:
        if isinstance(exc, ParseError) and exc.line is not None:
            raise
        raise _failed(paused.command, exc, last, isinstance(exc, UnsupportedError)) from exc
    finally:
        runner.step = sim.step_count
        runner.window = runner.bounds = None
        _keep_history(runner, sim)
    runner.message(f"Loop time of {seconds:g} on 1 procs for {paused.steps} steps with "
                   f"{runner.p.n} atoms")
    runner.runs.append(RunSummary(first, paused.steps, seconds, sim.pairs.builds))
    runner.thermo_blocks.append(ThermoBlock(runner.thermo.keywords,
                                            tuple(f[0] for f in fields), tuple(rows)))


def run(runner: ScriptRunner, cmd: Command) -> None:
    """``run N [upto] [start N] [stop N] [pre no|yes] [post no|yes] [every M cmds]``:
    check the setup, build the stepper, step with the outputs, as ``Run::command``
    (``src/run.cpp``); ``every M`` runs chunks of M steps, each a run of its own, and the
    commands after each (through the front end, so ``$`` is substituted then)."""
    opts = parse_run(runner, cmd)
    if runner.pause_at_run:  # the first run only; refused: run on here, the reason kept
        runner.pause_at_run = False
        runner.pause_refusal = _pause_refusal(runner, opts)
        if runner.pause_refusal is None:
            raise RunPaused(cmd, _prepare(runner, cmd, opts.steps,
                                          bounds=(opts.start, opts.stop)), opts.steps)
    if not opts.every:
        _run(runner, cmd, opts.steps, pre=opts.pre or not runner.first_update,
             bounds=(opts.start, opts.stop))
        return
    left, chunk = opts.steps, 0
    while left > 0 or chunk == 0:
        n = min(left, opts.every)
        _run(runner, cmd, n, pre=opts.pre or chunk == 0 or not runner.first_update,
             bounds=(opts.start, opts.stop))
        for text in opts.commands:
            runner.frontend.one(text, cmd.line, cmd.path or "<script>")
            if runner.frontend.quit:
                break
        left -= n
        chunk += 1
        if runner.frontend.quit:
            break


def init_system(runner: ScriptRunner, cmd: Command) -> None:
    """``lmp->init()`` and ``Comm::exchange`` outside a run (``write_data``): the checks of
    a run's setup where a pair style is defined, and atoms outside a non-periodic box are
    lost."""
    if runner.pair_model is not None:
        _build(runner, cmd)
    if not runner.stale:
        _lose_atoms(runner, _outside(runner, runner.p.x), cmd)


def _build(runner: ScriptRunner, cmd: Command, *, mid_run: bool = False) -> Simulation:
    """Check the setup as LIGGGHTS does at a run, and build the stepper.

    ``mid_run``: a rebuild after atoms were lost during the run, where LIGGGHTS checks
    nothing again (the atom types left may no longer start from 1).
    """
    if runner.pair_model is None:
        raise cmd.unsupported("pair_style gran is required for a run (epsd3 runs granular "
                              "scenes only)")
    if not runner.pair_coeff:
        raise cmd.error("All pair coeffs are not set")
    model = runner.pair_model
    if model.tangential is not None and runner.newton_pair:
        raise cmd.error("Pair granular with shear history requires newton pair off")
    if not runner.comm_vel:
        raise cmd.error("Pair granular requires ghost atoms store velocity: add "
                        "`communicate single vel yes`")
    p, n = runner.p, runner.p.n
    bad = np.flatnonzero(~((p.radius > 0.0) & (p.mass > 0.0)))
    if bad.size:
        raise cmd.error(f"atom {int(p.id[bad[0]])} has radius {p.radius[bad[0]]!r} and "
                        f"mass {p.mass[bad[0]]!r}: both must be > 0")
    parts = stepper_parts(runner)
    fix_mesh.box_extents(runner)
    if runner.domain is not None and not mid_run:  # Verlet::setup's reset_box, on a copy
        probe = replace(runner.domain, lo=runner.domain.lo.copy(), hi=runner.domain.hi.copy())
        try:  # an s face around no atom at all: "Illegal simulation box"
            probe.reset_box(p.x)
        except InputError as exc:
            raise cmd.error(str(exc)) from None
    # Properties::min_type: the atoms' and what every fix reports (walls, meshes, the
    # distributions' templates, inserted or not)
    used = (p.type.tolist() + [w.material_type for w in parts.walls.values()] + parts.types
            + [t.atom_type for rec in runner.fixes.values()
               if rec.data.get("distribution") is not None
               for t in rec.data["distribution"].templates])
    if used and min(used) != 1 and not mid_run:  # LIGGGHTS checks at the run's init only
        raise cmd.error("Atom types must start from 1 for granular simulations")
    assert runner.registry is not None
    neighbor = NeighborSettings(skin=skin(runner), delay=runner.neigh["delay"],
                                every=runner.neigh["every"], check=runner.neigh["check"],
                                contact_distance_factor=runner.neigh["cdf"],
                                insert_radius=_future_radius(runner),
                                style="nsq" if runner.neigh["style"] == "nsq" else "bin")
    if runner.neigh["style"] != "bin" and any(f.hook == "mesh_wall" for f in parts.fixes):
        raise cmd.error("Please use style 'bin' in the 'neighbor' command together with "
                        "triangular walls")  # FixNeighlistMesh::pre_neighbor
    runner.order.sort = runner.sort
    sim = Simulation(p, runner.registry, model, dt=step_size(runner), fixes=parts.fixes,
                     integrate=parts.integrate, neighbor=neighbor, dimension=runner.dimension,
                     precision=runner.precision, energy=thermo.uses_ledger(runner),
                     order=runner.order, domain=runner.domain)
    old = runner.pairs
    if old is not None and runner.pairs_generation == runner.pair_generation:
        sim.pairs.take_over(old)
        if old.x_build.shape == p.x.shape:
            sim.pairs.x_build = old.x_build
    for fid, wall in parts.walls.items():
        saved = runner.wall_history.get(fid)
        if saved is not None and saved.shape[0] == model.history_width:
            hist = sim.wall_history[id(wall)]
            k = min(saved.shape[1], n)
            hist[:, :k] = saved[:, :k]
    fix_mesh.carry_mesh_histories(runner, cmd)
    sim.step_count = runner.step
    runner.walls = parts.walls
    return sim


def _future_radius(runner: ScriptRunner) -> float:
    """The largest radius the distribution fixes may insert (m), which LIGGGHTS' pair gran
    counts in its neighbor cutoff (``PairGran::init_style``: every fix's ``max_rad``)."""
    return max((rec.data["distribution"].max_radius_of_types(runner.ntypes)
                for rec in runner.fixes.values() if "distribution" in rec.data), default=0.0)


def _prepare(runner: ScriptRunner, cmd: Command, nsteps: int, *, pre: bool = True,
             bounds: tuple[int | None, int | None] = (None, None)) -> Simulation:
    """The start of a run, before its setup: atoms outside the box lost, the checks, the
    stepper built, the run's bounds, the computes' setup (see :func:`_run`)."""
    if pre and not runner.stale:
        _lose_atoms(runner, _outside(runner, runner.p.x), cmd)  # Verlet::setup exchanges first
    try:
        sim = _build(runner, cmd)
    except ParseError as exc:
        if pre:
            raise
        # LIGGGHTS checks nothing without the setup: what it then does is not followed
        raise cmd.unsupported(f"run ... pre no after a change that LIGGGHTS' run setup "
                              f"would check ({exc}) is {SUBSET}") from exc
    first = runner.step
    runner.bounds = (first if bounds[0] is None else bounds[0],
                     first + nsteps if bounds[1] is None else bounds[1])
    if pre:
        computes.setup(runner)
    runner.first_update = True
    return sim


def _run(runner: ScriptRunner, cmd: Command, nsteps: int, *, pre: bool = True,
         bounds: tuple[int | None, int | None] = (None, None)) -> None:
    """Step ``nsteps`` (or set up only, in a dry run), writing thermo rows and dumps.

    ``pre`` False (``run ... pre no`` after the first run): no setup, as ``Run::command``
    then calls only ``Output::setup``; the forces of the last step are kept. ``bounds``:
    ``start`` and ``stop`` of the run (the run's own first and last step when None).
    """
    sim = _prepare(runner, cmd, nsteps, pre=pre, bounds=bounds)
    if runner.dry_run:
        names = _variables_in_run(runner) if nsteps > 0 else []
        if not names:
            _dry_run(runner, cmd, sim, nsteps, pre=pre)
            return
        work = nsteps * max(runner.p.n, 1)
        if runner.stale or work > DRY_RUN_PARTICLE_STEPS:
            raise CannotTell(
                f"{cmd.path}:{cmd.line}: run {nsteps} evaluates {names[0]} at its steps, "
                "and whether LIGGGHTS stops on a value there needs the run "
                f"({work} particle-steps; check steps at most {DRY_RUN_PARTICLE_STEPS})")
        # small enough: step it for real (no file is written in a dry run)
    first, last = runner.step, runner.step + nsteps
    runner.sim, runner.window, runner.offset = sim, (first, last), 0
    runner.run_start = time.perf_counter()
    if runner.neigh["delay"] != 0:
        runner.message("WARNING: neigh_modify delay is not 0 (LIGGGHTS' pair gran wants "
                       "delay 0)")
    try:
        if pre:
            sim.setup()
        fields = thermo.columns(runner)
        formats = thermo.column_formats(runner, fields)
        rows: list[tuple] = []
        nxt = _output_setup(runner, first, last, fields, formats, rows)
        pairs, step = sim.pairs, sim.step
        builds = pairs.builds
        watch = runner.on_step
        ends = end_of_step_fixes(runner)
        check = _guard(runner, sim)
        bar = ProgressBar(runner.progress, first, last)
        tick = first + bar.every
        while sim.step_count < last:
            stop = min(nxt, last, tick)
            runner.offset = 1
            while sim.step_count < stop:
                step()
                check()
                if pairs.builds != builds:
                    builds = pairs.builds
                    out = _outside(runner, sim.particles.x)
                    if out.any():
                        sim = _after_loss(runner, sim, out, cmd)
                        pairs, step = sim.pairs, sim.step
                        check = _guard(runner, sim)
                for every, action in ends:  # Modify::end_of_step, before the output
                    if sim.step_count % every == 0:
                        action(sim)
                if watch is not None:
                    watch(sim)
            runner.offset = 0
            now = sim.step_count
            if now == nxt:
                nxt = _output_write(runner, now, last, fields, formats, rows)
            if now >= tick:
                bar.update(now)
                tick = now + bar.every
        bar.update(last, final=True)
    except (Epsd3Error, OSError) as exc:
        if isinstance(exc, ParseError) and exc.line is not None:
            raise
        # in a dry run only LIGGGHTS' own errors (formulas, lost atoms) are its verdict
        unsupported = isinstance(exc, UnsupportedError) or (
            runner.dry_run and not isinstance(exc, ParseError))
        raise _failed(cmd, exc, sim.step_count, unsupported) from exc
    finally:
        runner.offset = 0
        runner.step = sim.step_count
        runner.window = runner.bounds = None
        _keep_history(runner, sim)
    seconds = time.perf_counter() - runner.run_start
    runner.message(f"Loop time of {seconds:g} on 1 procs for {nsteps} steps with "
                   f"{runner.p.n} atoms")
    runner.runs.append(RunSummary(first, nsteps, seconds, sim.pairs.builds))
    runner.thermo_blocks.append(ThermoBlock(runner.thermo.keywords,
                                            tuple(f[0] for f in fields), tuple(rows)))


def _keep_history(runner: ScriptRunner, sim: Simulation) -> None:
    """Keep the pair list and the wall histories of ``sim`` for the stepper built next."""
    runner.pairs, runner.pairs_generation = sim.pairs, runner.pair_generation
    for fid, wall in runner.walls.items():
        runner.wall_history[fid] = sim.wall_history[id(wall)]


def _failed(cmd: Command, exc: Exception, step: int, unsupported: bool) -> ParseError:
    """The error of the ``run`` line for ``exc`` at ``step``: unsupported or LIGGGHTS'."""
    kind = cmd.unsupported if unsupported else cmd.error
    return kind(f"at step {step}: {exc}")


def _guard(runner: ScriptRunner, sim: Simulation) -> Callable[[], None]:
    """The check after each step: the guard, except in a dry run (LIGGGHTS has none,
    and check must see what LIGGGHTS does with an unstable run)."""
    return (lambda: None) if runner.dry_run else Guard(sim, path=runner.last_good).check


def _variables_in_run(runner: ScriptRunner) -> list[str]:
    """The ``v_`` names a run evaluates while it steps (each may fail at some step)."""
    names = step_variables(runner)
    names += [w for w in runner.thermo.keywords if w.startswith("v_")]
    names += [c for dump in runner.dumps.values() for c in dump.columns if c.startswith("v_")]
    names += [w for comp in runner.computes.values() for w in comp.cmd.args
              if w.startswith("v_")]
    return names  # output schedules (every v_name) are checked by _dry_schedule


def _dry_schedule(runner: ScriptRunner, cmd: Command, last: int) -> None:
    """Evaluate ``every v_name`` output schedules at each output step up to ``last``.

    Without the state: a schedule that reads positions or computes raises CannotTell;
    one of the step alone is followed to the end of the run, LIGGGHTS' errors included.
    """
    saved = runner.step, runner.stale, runner.sim
    runner.stale, runner.sim = True, None
    try:
        schedules = [(d.next_step, lambda s, d=d: dumps.next_step(runner, d, s))
                     for d in runner.dumps.values() if d.every_variable is not None]
        if runner.thermo.every_variable is not None:
            schedules.append((runner.next_thermo, lambda s: thermo.next_step(runner, s)))
        for step, nxt in schedules:
            for _ in range(DRY_RUN_OUTPUTS):
                if step > last:
                    break
                runner.step = step
                step = nxt(step)
            else:
                raise CannotTell(f"{cmd.path}:{cmd.line}: more than {DRY_RUN_OUTPUTS} "
                                 "outputs of an every-variable schedule in this run")
    finally:
        runner.step, runner.stale, runner.sim = saved


def _dry_run(runner: ScriptRunner, cmd: Command, sim: Simulation, nsteps: int, *,
             pre: bool = True) -> None:
    """``run N`` of a dry run: the setup step's checks and output values, no steps."""
    first, last = runner.step, runner.step + nsteps
    runner.sim, runner.window, runner.offset = sim, (first, last), 0
    try:
        try:
            if pre:  # the scene's physics: an epsd3 error here is not LIGGGHTS' verdict
                sim.setup()
        except Epsd3Error as exc:
            raise cmd.unsupported(f"at step {first}: {exc}") from exc
        fields = thermo.columns(runner)
        _output_setup(runner, first, last, fields, thermo.column_formats(runner, fields), [])
        _dry_schedule(runner, cmd, last)
    except (Epsd3Error, OSError) as exc:
        if isinstance(exc, ParseError) and exc.line is not None:
            raise
        raise _failed(cmd, exc, first, isinstance(exc, UnsupportedError)) from exc
    finally:
        runner.window = runner.bounds = None
    if nsteps > 0 and runner.thermo.lost == "error":
        raise CannotTell(f"{cmd.path}:{cmd.line}: with thermo_modify lost error, whether "
                         "LIGGGHTS stops depends on the run, which check does not step")
    insertions = [fix for fix in sim.fixes if fix.hook == "pre_exchange"]
    if nsteps > 0 and insertions:  # what LIGGGHTS may stop on at their steps
        fix_insert.check_unstepped(insertions, runner.p, last)
    runner.stale = runner.stale or nsteps > 0
    runner.step = last
    for fix in sim.fixes:  # the insertion steps this run would have passed
        if fix.hook == "pre_exchange":
            fix.pass_unstepped(last)
    runner.pairs, runner.pairs_generation = sim.pairs, runner.pair_generation


def _outside(runner: ScriptRunner, x: np.ndarray) -> np.ndarray:
    """Atoms outside a fixed side of the box, per dimension (3, n) (``Comm::exchange``:
    < lo, >= hi, one row per dimension, x first; :meth:`Domain.lost`)."""
    assert runner.domain is not None
    return runner.domain.lost(x)


def _lose_atoms(runner: ScriptRunner, out: np.ndarray, cmd: Command) -> np.ndarray | None:
    """Delete the atoms ``out`` as LIGGGHTS does at a neighbor build (``lost ignore``).

    Returns the new index of every kept atom (old index order is kept), or None when
    nothing is lost. ``thermo_modify lost error`` stops, ``warn`` warns once.
    """
    lost = out.any(axis=0)
    if not lost.any():
        return None
    n_old = runner.p.n
    if runner.thermo.lost == "error":
        k = int(np.flatnonzero(lost)[0])
        raise ParseError(f"Lost atoms: original {n_old} current {n_old - int(lost.sum())} "
                         f"(atom {int(runner.p.id[k])} left the box at step {runner.now()})")
    if runner.thermo.lost == "warn" and not runner.warned_lost:
        runner.message(f"WARNING: Lost atoms: original {n_old} current "
                       f"{n_old - int(lost.sum())}")
        runner.warned_lost = True
    return runner.delete_atoms(~lost, tuple(out))  # Comm::exchange: one pass per dimension


def _after_loss(runner: ScriptRunner, sim: Simulation, out: np.ndarray,
                cmd: Command) -> Simulation:
    """Atoms left the box at this step's neighbor build: delete them, go on stepping.

    LIGGGHTS deletes them before that step's forces; here the step is complete, so the
    forces of the other atoms differ only if a lost atom was touching one of them.
    """
    _keep_history(runner, sim)
    _lose_atoms(runner, out, cmd)
    step_count = sim.step_count
    new = _build(runner, cmd, mid_run=True)
    new.step_count = step_count
    runner.sim = new
    return new


def _output_setup(runner: ScriptRunner, step: int, last: int, fields: list[thermo.Column],
                  formats: list[str], rows: list[tuple]) -> int:
    """``Output::setup``: dumps (interval multiple or ``first yes``), thermo header."""
    nexts = []
    for dump in runner.dumps.values():
        if not runner.dry_run:  # the folders of the name are made, as Dump::Dump does
            dump.open()
        write = (dump.every_variable is None and step % dump.every == 0
                 and dump.last_step != step) or (dump.last_step < 0 and dump.first)
        if write:
            dumps.write(runner, dump, step)
        if dump.every_variable is None:
            dump.next_step = (step // dump.every) * dump.every + dump.every
        else:
            dump.next_step = dumps.next_step(runner, dump, step)
        nexts.append(dump.next_step)
    runner.next_dump = min(nexts) if nexts else last + 1
    head = "".join(("%14s " if kind == "float" else "%8s ") % h for h, kind, _, _ in fields)
    runner.message(head)
    thermo.write_row(runner, fields, formats, rows)
    th = runner.thermo
    if th.every_variable is not None:
        runner.next_thermo = thermo.next_step(runner, step)
    elif th.every:
        runner.next_thermo = min((step // th.every) * th.every + th.every, last)
    else:
        runner.next_thermo = last
    return min(runner.next_dump, runner.next_thermo)


def _output_write(runner: ScriptRunner, step: int, last: int, fields: list[thermo.Column],
                  formats: list[str], rows: list[tuple]) -> int:
    """``Output::write`` at a step where some output is due."""
    if runner.next_dump == step:
        nexts = []
        for dump in runner.dumps.values():
            if dump.next_step == step:
                if dump.last_step != step:
                    dumps.write(runner, dump, step)
                if dump.every_variable is None:
                    dump.next_step += dump.every
                else:
                    dump.next_step = dumps.next_step(runner, dump, step)
            nexts.append(dump.next_step)
        runner.next_dump = min(nexts)
    if runner.next_thermo == step:
        thermo.write_row(runner, fields, formats, rows)
        th = runner.thermo
        if th.every_variable is not None:
            nxt = thermo.next_step(runner, step)
        elif th.every:
            nxt = step + th.every
        else:
            nxt = last
        runner.next_thermo = min(nxt, last)
    return min(runner.next_dump, runner.next_thermo)


COMMANDS: dict[str, Handler] = {"run": run}
