"""The LIGGGHTS 3.8.0 reference runs, read through :mod:`epsd3.testing.reference_case`.

The cases are shipped with the package (``src/epsd3/testing/cases``); the tests read them
through the same loader as users do: ``REFERENCE / name / f"in.{name}"`` is a case's deck,
:func:`case` its ``case.json`` and :func:`table` one of its outputs.
"""

from __future__ import annotations

from epsd3.testing.columns import Table
from epsd3.testing.reference_case import CASES, reference

REFERENCE = CASES

__all__ = ["REFERENCE", "Table", "case", "table"]


def case(name: str) -> dict:
    """The parsed ``case.json`` of a reference case."""
    return reference(name).case


def table(name: str, file: str) -> Table:
    """One output of a reference case by its CSV name (``traj.csv``, ``contacts.csv``)."""
    return reference(name).outputs[file.removesuffix(".csv")]
