"""Time-step advice for a LIGGGHTS input script: :func:`advise` at the deck's first ``run``."""

from __future__ import annotations

import os
from dataclasses import replace

import numpy as np

from epsd3.analysis.tradeoff.script import script_setup
from epsd3.dem.stability import DEFAULT_SAFETY, advise
from epsd3.dem.timestep_advice import TimestepAdvice
from epsd3.liggghts.commands.fix_insert import spheres_to_come

__all__ = ["advise_script"]


def advise_script(path: str | os.PathLike[str], *, safety: float = DEFAULT_SAFETY
                  ) -> TimestepAdvice:
    """:func:`advise` for the scene of a LIGGGHTS input script at its first ``run``.

    The script is executed by :mod:`epsd3.liggghts.script` up to its first ``run``, which does only
    the run setup (``run 0``): no step is taken and no dump file is written. LIGGGHTS'
    ``fix check/timestep/gran`` fractions are computed on that state (LIGGGHTS evaluates them
    at the end of each step, so its first printed values differ by one step of motion).

    Raises
    ------
    ParseError
        When the script cannot be executed by ``epsd3 run`` up to its first run.
    """
    setup = script_setup(path)
    sim, density = setup.simulation, setup.density
    to_come = spheres_to_come(sim)
    if to_come is None:
        return advise(sim, safety=safety, registry=setup.registry, density=density)
    spheres, rho, note = to_come  # a scene that insertion fills: its templates count too
    sim.add_particles(spheres)
    advice = advise(sim, safety=safety, registry=setup.registry,
                    density=np.concatenate([density, rho]))
    return replace(advice, assumptions=(*advice.assumptions, note))
