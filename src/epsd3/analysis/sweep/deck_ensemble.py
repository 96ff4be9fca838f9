"""Points of a deck stepped together: the deck's one ``run`` of many points as ensembles.

Each point's deck is run with its variables (:func:`~epsd3.analysis.sweep.deck.deck_runner`)
up to its ``run``, which stops before its setup (``ScriptRunner.pause_at_run``) with the
:class:`~epsd3.dem.simulation.Simulation` it would step. The points whose simulations share
:func:`~epsd3.dem.ensemble.ensemble_key` and run the same number of steps are stepped as one
:class:`~epsd3.dem.ensemble.Ensemble`; each replica is written back into its point's
simulation, whose runner then writes the run's last thermo row
(:func:`~epsd3.liggghts.commands.run.finish_paused`). So each point gives the
:class:`~epsd3.analysis.sweep.deck.DeckRun` of its lone run, the same bits.

A point runs alone (:func:`~epsd3.analysis.sweep.deck.run_deck`) where an ensemble cannot
give it that, and the reason is returned with it:

- the deck's shape (:func:`shape_refusal`): not exactly one ``run``, a command after it, or
  commands that change the order of the others (``jump``, ``label``, ``next``, ``if``,
  ``include``, ``quit``, ``clear``);
- its run needs per-step work (a dump, an end-of-step fix such as ``fix print``, variables
  evaluated at steps or in thermo rows: the reasons of ``pause_at_run``);
- no other point shares its ensemble key and steps, or the ensemble refuses the points
  (mesh walls, insertion, a periodic box...);
- the ensemble's run fails (a replica goes unstable), or an atom leaves the box (which the
  lone run deletes at a neighbor build; the ensemble keeps its particles): then every point
  of that ensemble is run alone, each with its own outcome.
"""

from __future__ import annotations

import os
import time
from collections.abc import Hashable, Mapping, Sequence
from pathlib import Path

import numpy as np

from epsd3.analysis.sweep.deck import DeckRun, PointRunner, deck_result, deck_runner, run_deck
from epsd3.analysis.sweep.grid import Value
from epsd3.dem.ensemble import Ensemble, ensemble_key
from epsd3.dem.simulation import Simulation, Trajectory
from epsd3.errors import Epsd3Error
from epsd3.lexer import parse_script
from epsd3.liggghts.commands.run import RunPaused, finish_paused

__all__ = ["run_deck_points", "shape_refusal"]

#: Commands that change which commands run next: a deck with one is run point by point.
CONTROL = ("jump", "label", "next", "if", "include", "quit", "clear")

#: What :func:`run_deck_points` gives per point: its run or the exception it raised.
Outcome = DeckRun | Exception
#: Notes: (the positions of the points concerned, what was done with them and why).
Note = tuple[tuple[int, ...], str]


class _LeftBox(Exception):  # noqa: N818 (control flow, not an error)
    """An atom of an ensemble is outside the box after a step."""


def shape_refusal(path: str | os.PathLike[str]) -> str | None:
    """Why the deck's shape rules out ensembles (see the module notes), or None.

    A deck that cannot be read or parsed gives its reason too (its points then fail alone,
    with the error of their lone run).
    """
    try:
        commands = parse_script(Path(path).read_text(), path=os.fspath(path))
    except (OSError, Epsd3Error) as exc:
        return f"the deck cannot be read ({exc})"
    for cmd in commands:
        if cmd.name in CONTROL:
            return f"line {cmd.line}: {cmd.name} changes which commands run"
    runs = [k for k, cmd in enumerate(commands) if cmd.name == "run"]
    if len(runs) != 1:
        return f"the deck has {len(runs)} run commands (an ensemble steps exactly one)"
    if runs[0] != len(commands) - 1:
        after = commands[runs[0] + 1]
        return f"line {after.line}: {after.name} comes after the run"
    return None


def run_deck_points(path: str | os.PathLike[str], points: Sequence[Mapping[str, Value]], *,
                    record_every: int | None = None) -> tuple[list[Outcome], list[Note]]:
    """Run the deck at every point, in ensembles where they can be (see the module notes).

    Parameters
    ----------
    path : path-like
        The LIGGGHTS deck.
    points : sequence of mappings
        Each point's variables (as :func:`~epsd3.analysis.sweep.deck.run_deck`).
    record_every : int, optional
        Record each point's trajectory every k-th step; None records nothing.

    Returns
    -------
    outcomes : list
        Per point, in order: its :class:`~epsd3.analysis.sweep.deck.DeckRun`, the bits of
        its lone run, or the exception its lone run raises.
    notes : list of (positions, str)
        How the points ran: each ensemble, and the points run alone with the reason.
    """
    outcomes: list[Outcome | None] = [None] * len(points)
    notes: list[Note] = []

    def alone(members: Sequence[int], why: str) -> None:
        if members:
            notes.append((tuple(members), f"one by one: {why}"))
        for k in members:
            try:
                outcomes[k] = run_deck(path, points[k], record_every=record_every)
            except Exception as exc:  # the point's failure, as its lone run gives it
                outcomes[k] = exc

    why = shape_refusal(path)
    if why is not None:
        alone(range(len(points)), why)
        return _all(outcomes), notes
    groups: dict[Hashable, list[tuple[int, RunPaused]]] = {}
    runners: dict[int, PointRunner] = {}
    refused: dict[str, list[int]] = {}
    for k, point in enumerate(points):
        runner = deck_runner(path, point, record_every)
        runner.pause_at_run = True
        try:
            runner.run_file(path)  # without a pause: run alone to its end, here
            outcomes[k] = deck_result(runner)
        except RunPaused as paused:
            runners[k] = runner
            key = (ensemble_key(paused.simulation), paused.steps)
            groups.setdefault(key, []).append((k, paused))
            continue
        except Exception as exc:  # before its run, or in its lone run after a refusal
            outcomes[k] = exc
            if runner.pause_refusal is None:
                continue
        refused.setdefault(runner.pause_refusal or "the deck reached no run", []).append(k)
    for reason, members in refused.items():
        notes.append((tuple(members), f"one by one: {reason}"))
    for members in groups.values():
        if len(members) == 1:
            alone([members[0][0]], "no other point of its chunk shares its ensemble key and steps")
            continue
        done = _ensemble(runners, members, record_every)
        if isinstance(done, str):
            alone([k for k, _ in members], done)
            continue
        notes.append((tuple(k for k, _ in members),
                      f"one ensemble of {len(members)} (run {members[0][1].steps})"))
        for k, outcome in done.items():
            outcomes[k] = outcome
    return _all(outcomes), notes


def _all(outcomes: list[Outcome | None]) -> list[Outcome]:
    """The outcomes, every point's found."""
    done = [o for o in outcomes if o is not None]
    assert len(done) == len(outcomes)
    return done


def _ensemble(runners: Mapping[int, PointRunner], members: Sequence[tuple[int, RunPaused]],
              record_every: int | None) -> dict[int, Outcome] | str:
    """Step ``members`` as one ensemble and finish each point's run; the reason to run them
    alone instead when the ensemble refuses them or its run fails."""
    sims = [paused.simulation for _, paused in members]
    steps = members[0][1].steps
    try:
        ens = Ensemble(sims)
    except Epsd3Error as exc:
        return f"the ensemble refuses them ({exc})"
    domain = sims[0].domain

    def inside(sim: Simulation) -> None:
        if domain is not None and domain.lost(sim.particles.x).any():
            raise _LeftBox

    start = time.perf_counter()
    try:
        trajs = ens.run(steps, record_every=record_every or max(steps, 1), setup=True,
                        guard=True, on_step=inside)
    except _LeftBox:
        return "an atom left the box (its lone run deletes it at a neighbor build)"
    except Exception as exc:
        return f"their ensemble's run failed ({str(exc).splitlines()[0]})"
    seconds = time.perf_counter() - start
    out: dict[int, Outcome] = {}
    for (k, paused), traj in zip(members, trajs, strict=True):
        runner = runners[k]
        try:
            finish_paused(runner, paused, seconds)
            if record_every is not None:
                runner.rows += _rows(traj)[1:]  # the first: the lone run's, before setup
            out[k] = deck_result(runner)
        except Exception as exc:
            out[k] = exc
    return out


def _rows(traj: Trajectory) -> list[tuple]:
    """The rows of ``traj`` as :meth:`Simulation.snapshot` gives them."""
    return [(int(traj.step[i]), float(traj.t[i]), traj.x[i], traj.v[i], traj.omega[i],
             traj.force[i], traj.torque[i], int(traj.n_contacts[i]))
            for i in range(np.size(traj.step))]
