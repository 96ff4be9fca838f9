"""One point of a sweep over a LIGGGHTS deck: the deck run with the point's variables.

:func:`run_deck` runs a deck as ``epsd3 run DECK -var NAME VALUE ...`` does (as ``liggghts
-in DECK -var NAME VALUE ...`` would): the point's parameters are index-style variables
defined before the deck is read, so that its ``${NAME}`` are the point's values and its own
``variable NAME index ...`` lines are ignored. It runs in the deck's folder and writes what
the deck writes (dumps, ``print`` files), as LIGGGHTS does; thermo output is kept, not
printed. It returns the last thermo row and, when asked, the trajectory: the state before
the first ``run`` (its force and torque those before the run setup) and after every
``record_every``-th step of all runs together, and after the last one.
"""

from __future__ import annotations

import io
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from epsd3.analysis.sweep.grid import Value, canonical
from epsd3.dem.simulation import Simulation, Trajectory
from epsd3.errors import InputError
from epsd3.lexer import Command
from epsd3.liggghts.script import ScriptRunner

__all__ = ["DeckRun", "PointRunner", "deck_result", "deck_runner", "run_deck"]


@dataclass(frozen=True)
class DeckRun:
    """What one run of a deck gives a sweep.

    Attributes
    ----------
    simulation : Simulation or None
        The stepper of the last run (None for a deck without ``run``).
    trajectory : Trajectory or None
        The recorded states (None when not asked for).
    thermo : dict
        The last thermo row of the last run, keyword -> value (empty without thermo output).
    """

    simulation: Simulation | None
    trajectory: Trajectory | None
    thermo: dict[str, float]


class PointRunner(ScriptRunner):
    """A script runner that records the state at its first ``run`` and every k-th step."""

    def __init__(self, folder: Path, name: str, record_every: int | None) -> None:
        super().__init__(folder, name=name, log=io.StringIO())
        self.rows: list[tuple] = []
        self.every = record_every
        self.seen = 0
        if record_every is not None:
            self.on_step = self._record

    def command(self, cmd: Command) -> None:
        if self.every is not None and cmd.name == "run" and not self.rows:
            p = self.p
            time = self.atime + (self.step - self.atimestep) * (self.dt or 0.0)
            self.rows.append((self.step, time, p.x.copy(), p.v.copy(), p.omega.copy(),
                              p.force.copy(), p.torque.copy(), 0))
        super().command(cmd)

    def _record(self, sim: Simulation) -> None:
        self.seen += 1
        if self.seen % self.every == 0:  # type: ignore[operator]
            self.rows.append(sim.snapshot())


def run_deck(path: str | os.PathLike[str], variables: Mapping[str, Value], *,
             record_every: int | None = None) -> DeckRun:
    """Run a deck with index-style variables (see the module docstring).

    Parameters
    ----------
    path : path-like
        The LIGGGHTS input script.
    variables : mapping
        Variable name -> value (numbers as their exact text: ``repr`` of a float).
    record_every : int, optional
        Record the trajectory, every k-th step; None records nothing.

    Returns
    -------
    DeckRun

    Raises
    ------
    ParseError
        Whatever ``epsd3 run`` stops on, with the deck's file and line.
    InputError
        When a trajectory is asked for and the number of atoms changes during the runs.
    """
    runner = deck_runner(path, variables, record_every)
    runner.run_file(path)
    return deck_result(runner)


def deck_runner(path: str | os.PathLike[str], variables: Mapping[str, Value],
                record_every: int | None) -> PointRunner:
    """The runner of one point (its variables defined), before its script is run."""
    runner = PointRunner(Path(path).parent, os.fspath(path), record_every)
    runner.define_variables({name: [canonical(v)] for name, v in variables.items()})
    return runner


def deck_result(runner: PointRunner) -> DeckRun:
    """What a point's runner gives once its script has run (its runs, however stepped).

    Raises
    ------
    InputError
        When a trajectory is recorded and the number of atoms changed during the runs.
    """
    sim = runner.sim
    thermo: dict[str, float] = {}
    if runner.thermo_blocks and runner.thermo_blocks[-1].rows:
        block = runner.thermo_blocks[-1]
        thermo = {k: float(v) for k, v in zip(block.keywords, block.rows[-1], strict=True)}
    traj = None
    if runner.every is not None and runner.rows:
        if sim is not None and runner.rows[-1][0] != sim.step_count:
            runner.rows.append(sim.snapshot())
        if len({row[2].shape for row in runner.rows}) > 1:
            raise InputError(f"{runner.name}: the number of atoms changes during the runs, "
                             "so the deck has no trajectory to measure; measure such decks by "
                             "their thermo values")
        traj = Trajectory.stack(runner.rows)
    return DeckRun(sim, traj, thermo)
