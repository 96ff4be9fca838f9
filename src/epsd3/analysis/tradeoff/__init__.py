"""``epsd3 tradeoff``: what a larger time step costs in accuracy, and what it saves in time.

:func:`tradeoff` runs one scene (a LIGGGHTS input script, executed by :mod:`epsd3.liggghts.script`,
or a Python factory of :class:`~epsd3.dem.simulation.Simulation`) at a ladder of time steps, and
optionally at several epsd3 stiffness prefactors ``rollingStiffness`` and with the rolling
model on and off. For every run it measures the chosen observables, their error against the
analytic value where the scene has one (a sphere rolling to rest on a plane:
:func:`~epsd3.analysis.tradeoff.analytic.rolling_sphere_analytic`) and against the run of the
smallest time step (whose own convergence, the difference to the second smallest, is reported
too), the wall time, the speed-up over the smallest time step and the fraction of the critical
time step of :func:`epsd3.dem.stability.advise`. :class:`Tradeoff` renders the table as
Markdown, writes CSV and JSON, and plots error against cost (matplotlib).

``precisions=("float64", "float32")`` (CLI ``--precision float64,float32``) runs every time
step and configuration also with the contact laws in float32 (``Simulation(...,
precision="float32")``: positions, velocities, histories and sums stay float64). A float32
run is compared with the float64 run of the same time step and configuration: the error of
each observable against it and the speed-up over it (its wall time over this one's). The two
precisions of one time step run one after the other, so that both see the same machine load.
float32 is never the default, and with float64 alone the outputs are those without the option.

One concept per module:

- :mod:`epsd3.analysis.tradeoff.observable`: what a run measures (``stop``, ``position``,
  ``omega``, ``height``, dump columns, ``thermo:KEY``) and how it is read at its end;
- :mod:`epsd3.analysis.tradeoff.analytic`: the exact values of a sphere rolling to rest;
- :mod:`epsd3.analysis.tradeoff.script`: a script's commands rewritten for one time step
  (``timestep``, ``run N``, ``rollingStiffness``, ``rolling off``; no dump, no file written);
- :mod:`epsd3.analysis.tradeoff.runner`: :func:`tradeoff`, the ladder and its runs;
- :mod:`epsd3.analysis.tradeoff.report`: :class:`Tradeoff`, the runs with their errors as a
  table, CSV, JSON and a plot.
"""

from epsd3.analysis.tradeoff.report import Tradeoff
from epsd3.analysis.tradeoff.runner import tradeoff

__all__ = ["Tradeoff", "tradeoff"]
