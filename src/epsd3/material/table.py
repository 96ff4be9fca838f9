"""One ``fix property/global`` table: its style words, its layout and its exact text.

A :class:`Property` is what one ``fix ID group property/global NAME STYLE [nCols] v1 v2 ...``
line of a LIGGGHTS script defines; :class:`~epsd3.material.properties.PropertyRegistry`
stores them by name. This module imports nothing of epsd3, so that the registry, the checks
and the suggested lines can all build on it.

Notes
-----
The style words and their storage layout follow ``src/fix_property_global.cpp`` of
LIGGGHTS-PUBLIC 3.8.0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["LAYOUT", "STYLES", "Property", "exact_text"]

#: Style words of ``fix property/global`` and the canonical style each one means.
STYLES: dict[str, str] = {
    "scalar": "scalar",
    "vector": "vector",
    "peratomtype": "peratomtype",
    "atomtype": "peratomtype",
    "matrix": "matrix",
    "peratomtypepair": "peratomtypepair",
    "atomtypepair": "peratomtypepair",
}

#: Storage layout of each canonical style (LIGGGHTS' ``data_style``); lookups by a model
#: accept any style of the same layout (a ``vector`` where a peratomtype is requested, a
#: ``matrix`` where a peratomtypepair is requested).
LAYOUT: dict[str, str] = {
    "scalar": "scalar",
    "vector": "vector",
    "peratomtype": "vector",
    "matrix": "matrix",
    "peratomtypepair": "matrix",
}


def exact_text(x: float) -> str:
    """Shortest text that reads back as exactly ``x`` (Python's and glibc's strtod agree).

    Parameters
    ----------
    x : float
        Any finite value, in the units of its property.

    Returns
    -------
    str
        ``repr(float(x))``, e.g. ``"0.4000000000000001"``.
    """
    return repr(float(x))


@dataclass(frozen=True, eq=False)
class Property:
    """One ``fix property/global`` table.

    Attributes
    ----------
    name : str
        LIGGGHTS property name, e.g. ``"coefficientFriction"``.
    style : str
        Canonical style: ``"scalar"``, ``"vector"``, ``"peratomtype"``, ``"matrix"`` or
        ``"peratomtypepair"`` (the aliases ``atomtype``/``atomtypepair`` are normalised).
    values : numpy.ndarray
        All values as given, float64, shape (n,), read-only, row-major for matrices, in the
        units of the property (SI for ``units si``).
    n_cols : int or None
        Number of columns of a ``matrix``/``peratomtypepair``; None otherwise.
    fix_id : str or None
        Id of the defining ``fix`` (None when set from Python without one).
    line : int or None
        Script line of the defining ``fix``, when read from a script.

    Notes
    -----
    Equality is bit-exact on name, style, ``n_cols`` and values; ``fix_id`` and ``line``
    are provenance and do not take part.
    """

    name: str
    style: str
    values: np.ndarray
    n_cols: int | None = None
    fix_id: str | None = None
    line: int | None = None

    @property
    def layout(self) -> str:
        """``"scalar"``, ``"vector"`` or ``"matrix"`` (LIGGGHTS' data style)."""
        return LAYOUT[self.style]

    @property
    def n_rows(self) -> int | None:
        """Number of rows of a matrix style (``len(values) // n_cols``), else None."""
        return None if self.n_cols is None else len(self.values) // self.n_cols

    @property
    def label(self) -> str:
        """How LIGGGHTS names the defining fix in its messages.

        ``"Fix property/global (id m4)"``, or ``"Fix property/global NAME"`` without an id.
        """
        return f"Fix property/global (id {self.fix_id})" if self.fix_id else (
            f"Fix property/global {self.name}"
        )

    @property
    def origin(self) -> str:
        """``" (fix m7, line 17)"``, or as much of it as is known (``""`` for nothing)."""
        parts = [f"fix {self.fix_id}"] * bool(self.fix_id) + [f"line {self.line}"] * bool(
            self.line
        )
        return f" ({', '.join(parts)})" if parts else ""

    def fix_line(self, fix_id: str, name: str | None = None) -> str:
        """The ``fix ... property/global`` command defining this table.

        Parameters
        ----------
        fix_id : str
            Id to write.
        name : str, optional
            Property name to write instead of :attr:`name`.

        Returns
        -------
        str
            One line, numbers written with ``repr`` so that they read back bit-exactly.
        """
        head = [f"fix {fix_id} all property/global {name or self.name} {self.style}"]
        if self.n_cols is not None:
            head.append(str(self.n_cols))
        return " ".join(head + [exact_text(v) for v in self.values])

    def _key(self) -> tuple[str, str, int | None, bytes]:
        return (self.name, self.style, self.n_cols, self.values.tobytes())

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Property):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())
