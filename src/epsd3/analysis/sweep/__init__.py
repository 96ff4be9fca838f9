"""Sweeps: a scene run at every point of a parameter grid, on any executor, as a table.

:func:`sweep` runs a Python scene (grouped into :class:`~epsd3.dem.ensemble.Ensemble`
chunks) or a LIGGGHTS deck at every point, here, on a process pool or on a Dask cluster,
writes each finished point to a CSV file as it comes (so that an interrupted sweep resumes
where it stopped) and returns a :class:`SweepTable`. See ``docs/sweep.md``.

One concept per module:

- :mod:`epsd3.analysis.sweep.grid`: the points of a grid, their keys and column types;
- :mod:`epsd3.analysis.sweep.observable`: what a point measures (callables, built-ins);
- :mod:`epsd3.analysis.sweep.deck`: one point of a deck, run with its variables;
- :mod:`epsd3.analysis.sweep.deck_ensemble`: a deck's points, their runs as ensembles;
- :mod:`epsd3.analysis.sweep.table`: :class:`SweepTable`, CSV and Parquet;
- :mod:`epsd3.analysis.sweep.store`: the file written as the sweep runs, and resuming;
- :mod:`epsd3.analysis.sweep.runner`: :func:`sweep`, its chunks and executors.
"""

from epsd3.analysis.sweep.observable import BUILTINS
from epsd3.analysis.sweep.runner import SweepPointError, sweep
from epsd3.analysis.sweep.table import SweepTable

__all__ = ["BUILTINS", "SweepPointError", "SweepTable", "sweep"]
