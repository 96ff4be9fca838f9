"""Named columns of a recorded run: the names of LIGGGHTS' ``dump custom`` and their tables.

A trajectory, a LIGGGHTS dump and a reference case's CSV are compared column by column under
one set of names, those of the ``dump custom`` keywords (``x y z vx vy vz omegax omegay omegaz
fx fy fz tqx tqy tqz``). :func:`trajectory_columns` gives them for an epsd3
:class:`~epsd3.dem.simulation.Trajectory`, :meth:`Table.state` for a reference CSV (whose
per-atom columns of a pair carry the suffix ``_<id>``), each as an array of shape (k, n): k
recorded steps, n particles in id order.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from epsd3.dem.simulation import Trajectory
from epsd3.errors import InputError

__all__ = ["STATE_COLUMNS", "Table", "trajectory_columns"]

#: Trajectory field -> the ``dump custom`` keywords of its three components.
_FIELDS = {"x": ("x", "y", "z"), "v": ("vx", "vy", "vz"),
           "omega": ("omegax", "omegay", "omegaz"), "force": ("fx", "fy", "fz"),
           "torque": ("tqx", "tqy", "tqz")}
#: The per-atom state columns, in ``dump custom`` order.
STATE_COLUMNS: tuple[str, ...] = tuple(name for names in _FIELDS.values() for name in names)


def trajectory_columns(trajectory: Trajectory) -> dict[str, NDArray[np.float64]]:
    """The state of a trajectory as :data:`STATE_COLUMNS`, each of shape (k, n).

    Parameters
    ----------
    trajectory : Trajectory
        A recorded run (``Simulation.run``); its particles in their stored order.

    Returns
    -------
    dict of str to ndarray, shape (k, n)
        ``x`` ... ``tqz`` in SI units (m, m/s, rad/s, N, N m), one row per recorded step.
    """
    return {name: np.asarray(getattr(trajectory, field)[:, axis, :], dtype=np.float64)
            for field, names in _FIELDS.items() for axis, name in enumerate(names)}


@dataclass(frozen=True)
class Table:
    """A CSV file (or a dump) as named float64 columns of equal length.

    Attributes
    ----------
    columns : dict of str to ndarray, shape (k,)
        The columns under their header names, in file order.
    """

    columns: dict[str, NDArray[np.float64]]

    def __getitem__(self, name: str) -> NDArray[np.float64]:
        try:
            return self.columns[name]
        except KeyError:
            raise KeyError(f"no column {name!r}; the table has {', '.join(self.columns)}"
                           ) from None

    def vec(self, stem: str, suffix: str = "") -> NDArray[np.float64]:
        """Columns ``<stem>x<suffix>``, ``..y..``, ``..z..`` stacked as shape (3, k)."""
        return np.stack([self[f"{stem}{c}{suffix}"] for c in "xyz"])

    def until(self, step: int) -> Table:
        """The rows whose ``step`` column is at most ``step`` (a prefix of a run)."""
        keep = self["step"] <= step
        return Table({name: col[keep] for name, col in self.columns.items()})

    @property
    def steps(self) -> NDArray[np.int64]:
        """The ``step`` column as integers."""
        return self["step"].astype(np.int64)

    def state(self) -> dict[str, NDArray[np.float64]]:
        """The :data:`STATE_COLUMNS` of the table, each of shape (k, n).

        A table of one particle names them plainly (``x``), one of several with the suffix of
        each atom id (``x_1``, ``x_2``, the reference CSVs of two-sphere runs).

        Raises
        ------
        InputError
            When the table holds neither form of a state column.
        """
        out = {}
        for name in STATE_COLUMNS:
            if name in self.columns:
                out[name] = self.columns[name][:, None]
                continue
            atoms = sorted(int(key.rsplit("_", 1)[1]) for key in self.columns
                           if key.rsplit("_", 1)[0] == name and key.rsplit("_", 1)[1].isdigit())
            if not atoms:
                raise InputError(f"the table has no column {name!r} (nor {name}_1, {name}_2, "
                                 f"...): its columns are {', '.join(self.columns)}")
            out[name] = np.stack([self.columns[f"{name}_{a}"] for a in atoms], axis=1)
        return out
