"""A LIGGGHTS input script as a trade-off ladder runs it: rewritten for one time step.

A script's time step is changed by rewriting its commands (nothing is written to its
folder): every ``timestep`` is scaled so that the first one becomes the requested value,
every ``run N`` becomes ``run round(N dt_old / dt_new)`` (the same simulated time),
``rollingStiffness`` gets the requested ``k_fac``, ``rolling off`` removes ``rolling_friction``
(and ``torsionTorque``) from ``pair_style gran`` and every ``fix wall/gran``; ``dump`` commands
and ``fix check/timestep/gran`` are left out (:func:`prepare_commands`).

:func:`execute` runs such commands in a :class:`~epsd3.liggghts.script.ScriptRunner` that
writes no file; :func:`script_setup` executes a script up to its first ``run``, for the scene
before its first step.
"""

from __future__ import annotations

import io
import os
import warnings
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from epsd3.dem.simulation import Simulation
from epsd3.errors import InputError, TimestepWarning
from epsd3.laws.options import OPTIONS
from epsd3.laws.rolling import LIGGGHTS_ROLLING_STIFFNESS
from epsd3.lexer import Command, read_script
from epsd3.liggghts.script import ScriptRunner
from epsd3.material.properties import PropertyRegistry
from epsd3.validate import finite_float

__all__ = ["ScriptSetup", "execute", "no_timestep_warning", "prepare_commands", "script_setup"]

_OUTPUT = ("dump", "dump_modify", "undump")
#: The words ``--rolling off`` removes with their values: the slot and its options' keywords.
_ROLLING_WORDS = frozenset({"rolling_friction",
                            *(o.keyword for o in OPTIONS.values() if o.slot == "rolling")})


def prepare_commands(
    commands: Sequence[Command],
    *,
    dt: float | None = None,
    k_fac: float | None = None,
    rolling: bool | None = None,
    first_run_only: bool = False,
) -> list[Command]:
    """A script's commands rewritten for one run of the ladder (see the module docstring).

    Parameters
    ----------
    commands : sequence of Command
        As :func:`epsd3.lexer.read_script` returns them.
    dt : float, optional
        The new first time step in s (the others are scaled alike, ``run N`` to the same
        simulated time).
    k_fac : float, optional
        The new ``rollingStiffness``.
    rolling : bool, optional
        False removes ``rolling_friction`` and the keywords of the rolling options
        (``torsionTorque``, ``cappedRollingDamping``, ...) from the contact models.
    first_run_only : bool
        Stop at the first ``run``, which becomes ``run 0`` (the run setup only).

    Raises
    ------
    InputError
        If a command to rewrite uses ``$`` variables, the script sets no ``timestep`` before a
        run although ``dt`` is given, or has no ``rollingStiffness`` although ``k_fac`` is.
    """
    if dt is not None:
        finite_float("dt", dt, positive=True)
    out: list[Command] = []
    dropped: set[str] = set()
    scale: float | None = None
    seen_k = False

    def rewrite(cmd: Command, args: Sequence[str]) -> Command:
        if cmd.substitutes:
            raise InputError(f"{cmd.path}:{cmd.line}: `{cmd.name}` uses $ variables, which "
                             "epsd3 tradeoff cannot rewrite; write the value literally")
        return replace(cmd, args=tuple(args), text=" ".join([cmd.name, *args]))

    for cmd in commands:
        name, args = cmd.name, cmd.args
        if name in _OUTPUT:
            continue
        if name == "fix" and len(args) > 2 and args[2] == "check/timestep/gran":
            dropped.add(args[0])
            continue
        if name == "unfix" and args and args[0] in dropped:
            continue
        if name == "timestep" and dt is not None:
            if cmd.substitutes or len(args) != 1:
                cmd = rewrite(cmd, args)  # raises for $ variables
                raise cmd.error("Illegal timestep command")
            old = cmd.to_float(args[0])
            scale = dt / old if scale is None else scale
            cmd = rewrite(cmd, [repr(old * scale)])
        elif name == "run":
            if dt is not None and scale is None:
                raise InputError(f"{cmd.path}:{cmd.line}: the script sets no timestep before "
                                 "this run, so there is none to change")
            if first_run_only:
                out.append(rewrite(cmd, ["0"]))
                break
            if dt is not None and scale is not None:
                if cmd.substitutes or not args:
                    rewrite(cmd, args)  # raises for $ variables
                n = cmd.to_int(args[0])
                cmd = rewrite(cmd, [str(max(1, round(n / scale)) if n > 0 else 0), *args[1:]])
        elif (name == "fix" and k_fac is not None and len(args) > 5
              and args[2] == "property/global" and args[3] == LIGGGHTS_ROLLING_STIFFNESS):
            cmd = rewrite(cmd, [*args[:5], repr(float(k_fac)), *args[6:]])
            seen_k = True
        elif rolling is False and (name == "pair_style" or (
                name == "fix" and len(args) > 2 and args[2].startswith("wall/gran"))):
            words, kept, k = list(args), [], 0
            while k < len(words):
                if words[k] in _ROLLING_WORDS and k + 1 < len(words):
                    k += 2
                    continue
                kept.append(words[k])
                k += 1
            if kept != words:
                cmd = rewrite(cmd, kept)
        out.append(cmd)
    if k_fac is not None and not seen_k:
        raise InputError(f"the script defines no `fix ... property/global "
                         f"{LIGGGHTS_ROLLING_STIFFNESS} scalar K` for `k_fac` to replace")
    return out


@dataclass(frozen=True)
class ScriptSetup:
    """A script's scene at its first ``run``, after the run setup.

    Attributes
    ----------
    simulation : Simulation
        The stepper (state before the first step).
    registry : PropertyRegistry
    density : ndarray, shape (n,)
        Per-atom density in kg/m^3, as LIGGGHTS keeps it.
    runner : ScriptRunner
    """

    simulation: Simulation
    registry: PropertyRegistry
    density: np.ndarray
    runner: ScriptRunner


def script_setup(path: str | os.PathLike[str], *, dt: float | None = None,
                 k_fac: float | None = None, rolling: bool | None = None,
                 precision: str = "float64") -> ScriptSetup:
    """Execute a script up to its first ``run`` as ``run 0`` (no step, no file written).

    ``dt``, ``k_fac`` and ``rolling`` rewrite the script as :func:`prepare_commands`;
    ``precision`` (``"float64"`` or ``"float32"``) is that of the contact laws
    (:class:`~epsd3.liggghts.script.ScriptRunner`).

    Raises
    ------
    ParseError, InputError
        When :mod:`epsd3.liggghts.script` cannot execute the script so far, or it has no run.
    """
    script = Path(path)
    cmds = prepare_commands(read_script(script), dt=dt, k_fac=k_fac, rolling=rolling,
                            first_run_only=True)
    if not cmds or cmds[-1].name != "run":
        raise InputError(f"{path}: the script has no run command")
    runner = execute(path, cmds, precision=precision)
    assert runner.sim is not None and runner.registry is not None
    return ScriptSetup(runner.sim, runner.registry, runner.density.copy(), runner)


@contextmanager
def no_timestep_warning() -> Iterator[None]:
    """No :class:`~epsd3.errors.TimestepWarning`: a ladder runs above the safe step on
    purpose, and reports the fraction of the critical step of every run itself."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TimestepWarning)
        yield


def execute(path: str | os.PathLike[str], commands: Sequence[Command], *,
            precision: str = "float64", on_step: Callable[[Simulation], None] | None = None,
            at_first_run: Callable[[ScriptRunner], None] | None = None) -> ScriptRunner:
    """Execute a script's (rewritten) commands, writing no file and warning of no time step.

    Parameters
    ----------
    path : path-like
        The script, whose folder is the runner's (for the files it reads) and whose name
        its messages carry.
    commands : sequence of Command
        As :func:`prepare_commands` returns them.
    precision : {"float64", "float32"}
        Of the contact laws (:class:`~epsd3.liggghts.script.ScriptRunner`).
    on_step : callable, optional
        Called as ``on_step(sim)`` after every step of every run.
    at_first_run : callable, optional
        Called as ``at_first_run(runner)`` just before the first ``run`` command, with the
        state before the first step.

    Returns
    -------
    ScriptRunner
        Closed; its state is that after the last command. An unstable run keeps its last
        good state in memory only.
    """
    script = Path(path)
    runner = ScriptRunner(script.parent, name=os.fspath(path), log=io.StringIO(),
                          precision=precision)
    runner.on_step = on_step
    runner.last_good = None  # writes no file
    started = False
    try:
        with no_timestep_warning():
            for cmd in commands:
                if cmd.name == "run" and not started:
                    if at_first_run is not None:
                        at_first_run(runner)
                    started = True
                runner.execute(cmd)
    finally:
        runner.close()
    return runner
