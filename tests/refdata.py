"""Loading the LIGGGHTS 3.8.0 reference runs kept under ``tests/data/reference``.

Each case folder holds the input script, ``case.json`` and CSV copies of the
dumps (see ``tests/data/reference/README.md`` for the conventions).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np

REFERENCE = Path(__file__).parent / "data" / "reference"


@dataclass(frozen=True)
class Table:
    """A CSV file as named float64 columns."""

    columns: dict[str, np.ndarray]

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def vec(self, stem: str, suffix: str = "") -> np.ndarray:
        """Columns ``<stem>x<suffix>``, ``..y..``, ``..z..`` stacked as shape (3, n)."""
        return np.stack([self.columns[f"{stem}{c}{suffix}"] for c in "xyz"])


@cache
def case(name: str) -> dict:
    """The parsed ``case.json`` of a reference case."""
    return json.loads((REFERENCE / name / "case.json").read_text())


@cache
def table(name: str, file: str) -> Table:
    """One CSV of a reference case (e.g. ``traj.csv``, ``contacts.csv``)."""
    path = REFERENCE / name / file
    header = path.read_text().splitlines()[0].split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return Table({h: data[:, k] for k, h in enumerate(header)})
