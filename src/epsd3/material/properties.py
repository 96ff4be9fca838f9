"""Material tables under their LIGGGHTS names: the ``fix property/global`` registry.

A :class:`PropertyRegistry` holds what a LIGGGHTS script declares with
``fix ID group property/global NAME STYLE [nCols] v1 v2 ...`` and applies the checks
LIGGGHTS 3.8.0 applies, with the same texts:

* at construction (:meth:`PropertyRegistry.set`): known style word, number of values a
  multiple of nCols, peratomtypepair square and exactly symmetric, no duplicate NAME;
* at run init (:meth:`PropertyRegistry.require`, :meth:`PropertyRegistry.issues`):
  peratomtype exactly ``ntypes`` values, peratomtypepair exactly ``ntypes**2``, every
  property a contact model needs present with a usable style and length, and the sanity
  ranges of ``src/global_properties.cpp``.

Atom types are 1-based, as in LIGGGHTS. Tables are stored row-major:
``(type a, type b) = values[(a - 1) * nCols + (b - 1)]``.

Notes
-----
The model -> property table :data:`MODEL_PROPERTIES` and the sanity ranges follow
``src/normal_model_hertz.h``, ``src/normal_model_hooke.h``, ``src/tangential_model_history.h``,
``src/tangential_model_no_history.h``, ``src/rolling_model_{epsd3,epsd,epsd2,cdt}.h``,
``src/global_properties.cpp``, ``src/fix_property_global.cpp`` and
``src/modify_liggghts.cpp`` of LIGGGHTS-PUBLIC (identical in 3.8.0 for these features).

The epsd3 stiffness prefactor is the scalar ``rollingStiffness`` in LIGGGHTS 3.8.0, although
its documentation names it ``coeffRollingStiffness`` (which the code uses only as the
peratomtypepair kR2kcMax of ``rolling_friction luding``). From Python a scalar
``coeffRollingStiffness`` is accepted as the epsd3 prefactor with a
:class:`~epsd3.errors.LiggghtsCompatibilityWarning`; a script that relies on it is refused by
LIGGGHTS, which :meth:`PropertyRegistry.issues` reports.
"""

from __future__ import annotations

import math
import os
import re
import warnings
from collections.abc import Collection, Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from epsd3.errors import (
    InputError,
    LiggghtsCompatibilityWarning,
    MissingPropertyError,
    PropertyError,
    ScriptFileError,
)

__all__ = [
    "LIGGGHTS_ROLLING_STIFFNESS",
    "MODEL_PROPERTIES",
    "STYLES",
    "UNIT_STYLES",
    "ModelSpec",
    "Property",
    "PropertyIssue",
    "PropertyRegistry",
    "Requirement",
]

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
_LAYOUT = {
    "scalar": "scalar",
    "vector": "vector",
    "peratomtype": "vector",
    "matrix": "matrix",
    "peratomtypepair": "matrix",
}

#: Unit systems known to the LAMMPS ``units`` command of LIGGGHTS 3.8.0.
UNIT_STYLES = ("lj", "real", "metal", "si", "cgs", "electron", "micro", "nano")

#: The property the epsd3 model of LIGGGHTS 3.8.0 reads its stiffness prefactor from.
LIGGGHTS_ROLLING_STIFFNESS = "rollingStiffness"
_DOC_ROLLING_STIFFNESS = "coeffRollingStiffness"

_UNKNOWN_STYLE = (
    "Unknown style. Valid styles are scalar, vector, atomtype/peratomtype, matrix, "
    "or atomtypepair/peratomtypepair"
)
_NOT_SYMMETRIC = "per-atomtype property matrix must be symmetric"
_NOT_SQUARE = (
    _NOT_SYMMETRIC + ", i.e. N atom types require you to define N columns and N rows with "
    "N*N total values"
)


class Requirement(NamedTuple):
    """One property a contact model reads, as LIGGGHTS looks it up.

    Attributes
    ----------
    name : str
        LIGGGHTS property name.
    style : str
        ``"scalar"``, ``"peratomtype"`` or ``"peratomtypepair"``.
    caller : str
        The requester as LIGGGHTS names it in its messages (``"model hertz"``).
    """

    name: str
    style: str
    caller: str


class ModelSpec(NamedTuple):
    """A contact sub-model and the properties it reads, in LIGGGHTS' lookup order.

    Attributes
    ----------
    slot : str
        The ``pair_style gran`` keyword that selects it: ``"model"``, ``"tangential"`` or
        ``"rolling_friction"``.
    requires : tuple of Requirement
    """

    slot: str
    requires: tuple[Requirement, ...]


def _spec(slot: str, caller: str, *props: tuple[str, str]) -> ModelSpec:
    return ModelSpec(slot, tuple(Requirement(n, s, caller) for n, s in props))


_ELASTIC = (("youngsModulus", "peratomtype"), ("poissonsRatio", "peratomtype"))
_RESTITUTION = ("coefficientRestitution", "peratomtypepair")
_FRICTION = ("coefficientFriction", "peratomtypepair")
_ROLL_FRICTION = ("coefficientRollingFriction", "peratomtypepair")
_ROLL_DAMPING = ("coefficientRollingViscousDamping", "peratomtypepair")
_CHAR_VELOCITY = ("characteristicVelocity", "scalar")

#: Properties read by each supported LIGGGHTS contact sub-model, keyed by its keyword.
#: hooke asks for coefficientRestitution under the caller name "model hooke viscous" even
#: without ``viscous on``; no_history reports itself as "tangential_model history".
MODEL_PROPERTIES: dict[str, ModelSpec] = {
    "hertz": _spec("model", "model hertz", *_ELASTIC, _RESTITUTION),
    "hooke": ModelSpec(
        "model",
        (
            *_spec("model", "model hooke", *_ELASTIC, _CHAR_VELOCITY).requires,
            Requirement(*_RESTITUTION, "model hooke viscous"),
        ),
    ),
    "history": _spec("tangential", "tangential_model history", _FRICTION),
    "no_history": _spec("tangential", "tangential_model history", _FRICTION),
    "epsd3": _spec(
        "rolling_friction",
        "rolling_model epsd3",
        _ROLL_FRICTION,
        _ROLL_DAMPING,
        (LIGGGHTS_ROLLING_STIFFNESS, "scalar"),
    ),
    "epsd": _spec("rolling_friction", "rolling_model epsd", _ROLL_FRICTION, _ROLL_DAMPING),
    "epsd2": _spec("rolling_friction", "rolling_model epsd2", _ROLL_FRICTION),
    "cdt": _spec("rolling_friction", "rolling_model cdt", _ROLL_FRICTION),
}


class _Range(NamedTuple):
    """A sanity range of ``src/global_properties.cpp``: ``bad(values)`` flags violations."""

    units: str | None  # None: all unit systems
    bad: Any  # Callable[[np.ndarray], np.ndarray]
    message: str
    remedy: str
    waiver: str | None = None  # registry flag that switches the check off


_SANITY: dict[str, tuple[_Range, ...]] = {
    "youngsModulus": (
        _Range(
            "si",
            lambda v: v < 5e6,
            "youngsModulus >= 5e6 required for SI units "
            "(use command 'soft_particles yes' to override)",
            "use youngsModulus >= 5e6 Pa, or add the command `soft_particles yes`",
            "soft_particles",
        ),
        _Range(
            "cgs",
            lambda v: v < 5e7,
            "youngsModulus >= 5e7 required for CGS units "
            "(use command 'soft_particles yes' to override)",
            "use youngsModulus >= 5e7 Ba, or add the command `soft_particles yes`",
            "soft_particles",
        ),
        _Range(
            "si",
            lambda v: v > 1e9,
            "youngsModulus <= 1e9 required for SI units "
            "(use command 'hard_particles yes' to override)",
            "use youngsModulus <= 1e9 Pa, or add the command `hard_particles yes`",
            "hard_particles",
        ),
        _Range(
            "cgs",
            lambda v: v > 1e10,
            "youngsModulus <= 1e10 required for CGS units "
            "(use command 'hard_particles yes' to override)",
            "use youngsModulus <= 1e10 Ba, or add the command `hard_particles yes`",
            "hard_particles",
        ),
    ),
    "poissonsRatio": (
        _Range(
            None,
            lambda v: (v < 0.0) | (v > 0.5),
            "0 <= poissonsRatio <= 0.5 required",
            "use values in [0, 0.5]",
        ),
    ),
    "coefficientRestitution": (
        _Range(
            None,
            lambda v: (v <= 0.05) | (v > 1.0),
            "0.05 < coefficientRestitution <= 1 required",
            "use values in (0.05, 1]",
        ),
    ),
    LIGGGHTS_ROLLING_STIFFNESS: (
        _Range("si", lambda v: v < 1.0, "rollingStiffness >= 1 required for SI units",
               "use rollingStiffness >= 1 (2.25 reproduces rolling_friction epsd)"),
    ),
    "characteristicVelocity": (
        _Range("si", lambda v: v < 1e-2, "characteristicVelocity >= 1e-2 required for SI units",
               "use characteristicVelocity >= 0.01 m/s"),
    ),
}


@dataclass(frozen=True)
class PropertyIssue:
    """One problem (or notice) about the properties, as found by a non-raising check.

    Attributes
    ----------
    message : str
        LIGGGHTS' own text first where it has one, then what epsd3 found.
    remedy : str
        How to fix it, usually the corrected ``fix ... property/global`` line.
    name : str or None
        The property concerned.
    fix_id : str or None
        The id of its ``fix property/global``, when it exists.
    line : int or None
        The script line of that fix, when known.
    liggghts_refuses : bool
        LIGGGHTS 3.8.0 stops with an ERROR for this.
    epsd3_refuses : bool
        epsd3 cannot use the registry as it is (:meth:`PropertyRegistry.set` and
        :meth:`PropertyRegistry.require` raise); otherwise they emit a
        :class:`~epsd3.errors.LiggghtsCompatibilityWarning`.
    missing : bool
        The property does not exist at all.
    model : str or None
        Keyword of the contact model that requested the property.
    """

    message: str
    remedy: str
    name: str | None = None
    fix_id: str | None = None
    line: int | None = None
    liggghts_refuses: bool = True
    epsd3_refuses: bool = True
    missing: bool = False
    model: str | None = None

    @property
    def severity(self) -> str:
        """``"error"`` if LIGGGHTS 3.8.0 or epsd3 refuses, else ``"warning"``."""
        return "error" if (self.liggghts_refuses or self.epsd3_refuses) else "warning"

    def error(self) -> PropertyError:
        """The exception that reports this issue (message and remedy)."""
        cls = MissingPropertyError if self.missing else PropertyError
        text = f"{self.message}\n  Fix: {self.remedy}" if self.remedy else self.message
        return cls(text, name=self.name, fix_id=self.fix_id, line=self.line)


def _fmt(x: float) -> str:
    """Shortest text that reads back as exactly ``x`` (Python's and glibc's strtod agree)."""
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
        All values as given, float64, shape (n,), read-only, row-major for matrices.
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
        return _LAYOUT[self.style]

    @property
    def n_rows(self) -> int | None:
        """Number of rows of a matrix style (``len(values) // n_cols``), else None."""
        return None if self.n_cols is None else len(self.values) // self.n_cols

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
        return " ".join(head + [_fmt(v) for v in self.values])

    def _key(self) -> tuple[str, str, int | None, bytes]:
        return (self.name, self.style, self.n_cols, self.values.tobytes())

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Property):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())

    def _where(self) -> str:
        """How LIGGGHTS names the defining fix in its messages."""
        return f"Fix property/global (id {self.fix_id})" if self.fix_id else (
            f"Fix property/global {self.name}"
        )

    def _origin(self) -> str:
        """`` (fix m7, line 17)``, or as much of it as is known."""
        parts = [f"fix {self.fix_id}"] * bool(self.fix_id) + [f"line {self.line}"] * bool(
            self.line
        )
        return f" ({', '.join(parts)})" if parts else ""


def _prefix(name: str, fix_id: str | None) -> str:
    return f"Fix property/global (id {fix_id}): " if fix_id else f"Fix property/global {name}: "


def _placeholder_values(style: str, n: int, source: Property | None) -> list[str]:
    """Values for a suggested ``fix`` line of ``style`` for ``n`` atom types.

    Keeps what ``source`` already gives where it fits and writes ``<vA_B>`` placeholders
    (the same placeholder at (A, B) and (B, A)) elsewhere.
    """
    layout = _LAYOUT[style]
    if source is not None and source.layout == "scalar":
        count = {"scalar": 1, "vector": n, "matrix": n * n}[layout]
        return [_fmt(source.values[0])] * count
    if layout == "scalar":
        return [_fmt(source.values[0])] if source is not None and len(source.values) else [
            "<value>"
        ]
    if layout == "vector":
        have = source.values if source is not None and source.layout == "vector" else ()
        return [_fmt(have[t]) if t < len(have) else f"<v{t + 1}>" for t in range(n)]
    out = []
    for a in range(n):
        for b in range(n):
            if (
                source is not None
                and source.layout == "matrix"
                and a < (source.n_rows or 0)
                and b < (source.n_cols or 0)
            ):
                out.append(_fmt(source.values[a * source.n_cols + b]))
            else:
                lo, hi = min(a, b) + 1, max(a, b) + 1
                out.append(f"<v{lo}_{hi}>")
    return out


#: Most values a suggested ``fix`` line spells out; a longer table is described instead.
_SUGGEST_MAX_VALUES = 100


def _suggest_line(
    fix_id: str, name: str, style: str, n: int, source: Property | None = None
) -> str:
    """The ``fix`` line that defines ``name`` with ``style`` for ``n`` atom types.

    Past :data:`_SUGGEST_MAX_VALUES` values (a matrix of 11 types or more) the values are
    described, not written, so that the advice costs nothing for thousands of types.
    """
    head = f"fix {fix_id} all property/global {name} {style}"
    if _LAYOUT[style] == "matrix":
        head += f" {n}"
    count = {"scalar": 1, "vector": n, "matrix": n * n}[_LAYOUT[style]]
    if count > _SUGGEST_MAX_VALUES:
        shape = f"{n}x{n}, row by row" if _LAYOUT[style] == "matrix" else "one per type"
        return f"{head} <{count} values: {shape}>"
    return " ".join([head, *_placeholder_values(style, n, source)])


def _free_fix_id(taken: Collection[str]) -> str:
    k = 1
    while f"m{k}" in taken:
        k += 1
    return f"m{k}"


def _pair_label(a: int, b: int) -> str:
    return f"{a + 1}-{b + 1}"


class PropertyRegistry:
    """The ``fix property/global`` tables of one simulation, with LIGGGHTS' checks.

    Parameters
    ----------
    ntypes : int
        Number of atom types (the ``create_box`` count), >= 1.
    units : str, default "si"
        The LAMMPS unit system; SI and CGS have sanity ranges (spec 9.3), the others none.
    soft_particles, hard_particles : bool, default False
        The LIGGGHTS commands ``soft_particles yes`` / ``hard_particles yes``, which waive
        the lower / upper youngsModulus limit. They are plain attributes and may be changed.

    Examples
    --------
    >>> reg = PropertyRegistry(2)
    >>> _ = reg.set("coefficientFriction", "peratomtypepair", [[0.5, 0.4], [0.4, 0.3]])
    >>> reg.gather("coefficientFriction", np.array([1, 2]), np.array([2, 2]))
    array([0.4, 0.3])
    """

    def __init__(
        self,
        ntypes: int,
        units: str = "si",
        soft_particles: bool = False,
        hard_particles: bool = False,
    ) -> None:
        if isinstance(ntypes, bool) or not isinstance(ntypes, int | np.integer) or ntypes < 1:
            raise InputError(f"`ntypes` must be an integer >= 1 (create_box N), got {ntypes!r}")
        if units not in UNIT_STYLES:
            raise InputError(f"`units` must be one of {', '.join(UNIT_STYLES)}; got {units!r}")
        self.ntypes = int(ntypes)
        self.units = units
        self.soft_particles = bool(soft_particles)
        self.hard_particles = bool(hard_particles)
        self._props: dict[str, Property] = {}

    # ------------------------------------------------------------------ container
    def __iter__(self) -> Iterator[Property]:
        return iter(list(self._props.values()))

    def __len__(self) -> int:
        return len(self._props)

    def __contains__(self, name: object) -> bool:
        return name in self._props

    def __getitem__(self, name: str) -> Property:
        try:
            return self._props[name]
        except KeyError:
            raise MissingPropertyError(
                f"Could not locate a fix/property storing value(s) for {name}.", name=name
            ) from None

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, PropertyRegistry):
            return NotImplemented
        return (
            self.ntypes == other.ntypes
            and self.units == other.units
            and self.soft_particles == other.soft_particles
            and self.hard_particles == other.hard_particles
            and self._props == other._props
        )

    __hash__ = None  # type: ignore[assignment]  # mutable

    def __repr__(self) -> str:
        names = ", ".join(f"{p.name} ({p.style})" for p in self._props.values())
        return f"PropertyRegistry(ntypes={self.ntypes}, units={self.units!r}: {names or 'empty'})"

    # ------------------------------------------------------------------ defining
    def set(
        self,
        name: str,
        style: str,
        values: ArrayLike,
        *,
        n_cols: int | None = None,
        fix_id: str | None = None,
        line: int | None = None,
    ) -> Property:
        """Define a property, as ``fix fix_id all property/global name style ...`` does.

        Parameters
        ----------
        name : str
            LIGGGHTS property name.
        style : str
            ``scalar``, ``vector``, ``peratomtype`` (``atomtype``), ``matrix`` or
            ``peratomtypepair`` (``atomtypepair``).
        values : array_like
            A number or list for ``scalar`` (the first value is used); a 1-D list for
            ``vector``/``peratomtype`` (type t is element t-1); for ``matrix`` and
            ``peratomtypepair`` either a nested (rows, cols) list/array or a flat row-major
            list together with ``n_cols``. A peratomtypepair must be given in full and be
            exactly symmetric.
        n_cols : int, optional
            Number of columns of a flat matrix list.
        fix_id : str, optional
            The fix id. A fix id already in the registry replaces that property (LIGGGHTS
            deletes the old fix first).
        line : int, optional
            Script line, for messages.

        Returns
        -------
        Property

        Raises
        ------
        PropertyError
            For the construction errors of LIGGGHTS (unknown style, count not a multiple of
            nCols, non-square or asymmetric peratomtypepair, duplicate name) and for values
            epsd3 cannot use (not numbers, not finite, nCols < 0).

        Warns
        -----
        LiggghtsCompatibilityWarning
            For a scalar given several values (LIGGGHTS uses the first).
        """
        issues = self.try_set(name, style, values, n_cols=n_cols, fix_id=fix_id, line=line)
        _raise_or_warn(issues)
        return self._props[name]

    def try_set(
        self,
        name: str,
        style: str,
        values: ArrayLike,
        *,
        n_cols: int | None = None,
        fix_id: str | None = None,
        line: int | None = None,
    ) -> list[PropertyIssue]:
        """Like :meth:`set`, but return the issues instead of raising or warning.

        The property is stored unless an issue has ``epsd3_refuses``.

        Returns
        -------
        list of PropertyIssue
            Empty when LIGGGHTS would accept the fix silently.
        """
        prefix = _prefix(name, fix_id)

        def issue(msg: str, remedy: str, **kw: Any) -> list[PropertyIssue]:
            return [PropertyIssue(prefix + msg, remedy, name=name, fix_id=fix_id, line=line, **kw)]

        if not isinstance(name, str) or not name or any(c.isspace() for c in name):
            return issue("the property name must be one word", "write the LIGGGHTS name")
        canonical = STYLES.get(style)
        if canonical is None:
            return issue(
                _UNKNOWN_STYLE,
                f"write one of {', '.join(STYLES)} instead of {style!r}",
            )
        try:
            arr = np.array(values, dtype=np.float64)
        except (TypeError, ValueError):
            return issue(f"the values of {name} must be numbers (in a regular table)",
                         "write numbers only")
        if not np.all(np.isfinite(arr)):
            return issue(f"the values of {name} must be finite, got {arr.ravel().tolist()}",
                         "write finite numbers", liggghts_refuses=False)
        layout = _LAYOUT[canonical]
        if layout == "matrix":
            shaped = self._matrix_shape(arr, n_cols)
            if isinstance(shaped[0], str):
                return issue(shaped[0], "give a nested (rows, cols) table, or a flat row-major "
                             "list whose length is a multiple of n_cols >= 1",
                             liggghts_refuses=shaped[1])
            flat, cols = shaped
        else:
            if n_cols is not None:
                return issue(f"nCols is only used by matrix styles, not {canonical}",
                             "drop n_cols", liggghts_refuses=False)
            if arr.ndim > 1:
                return issue(f"{canonical} values must be a flat list, got shape {arr.shape}",
                             "give a 1-D list", liggghts_refuses=False)
            flat, cols = arr.reshape(-1), None
            if flat.size == 0:
                return issue("Illegal fix property/global command, not enough arguments",
                             f"give at least one value for {name}")
        other = self._props.get(name)
        if other is not None and (fix_id is None or other.fix_id != fix_id):
            return issue(
                "There is already a fix that registers a variable of the same name"
                + other._origin(),
                f"keep one definition of {name}"
                + ("" if fix_id else "; call remove() first to redefine it from Python"),
            )
        flat.setflags(write=False)
        prop = Property(name, canonical, flat, cols, fix_id, line)
        if canonical == "peratomtypepair":
            found = self._symmetry_issue(prop)
            if found:
                return issue(*found)
        if fix_id is not None:
            for old in self._props.values():
                if old.fix_id == fix_id:
                    del self._props[old.name]
                    break
        self._props[name] = prop
        if layout == "scalar" and flat.size > 1:
            return issue(
                f"scalar {name} has {flat.size} values; LIGGGHTS uses the first ({_fmt(flat[0])})",
                Property(name, canonical, flat[:1]).fix_line(fix_id or "ID"),
                liggghts_refuses=False, epsd3_refuses=False,
            )
        return []

    @staticmethod
    def _matrix_shape(
        arr: np.ndarray, n_cols: int | None
    ) -> tuple[np.ndarray, int] | tuple[str, bool]:
        """Flat row-major values and nCols of a matrix input, or (what is wrong with it,
        whether LIGGGHTS refuses it too)."""
        if arr.ndim == 2:
            if n_cols is not None and n_cols != arr.shape[1]:
                return f"n_cols={n_cols} but the table has {arr.shape[1]} columns", False
            return arr.reshape(-1), int(arr.shape[1])
        if arr.ndim > 2:
            return f"a matrix needs a 2-D table, got shape {arr.shape}", False
        if n_cols is None:
            return "a flat matrix list needs n_cols", True
        if isinstance(n_cols, bool) or not isinstance(n_cols, int | np.integer):
            return f"n_cols must be an integer, got {n_cols!r}", True
        if n_cols == 0 or arr.size % abs(n_cols):  # LIGGGHTS: fmod(nvalues, nCols) != 0
            return "the number of default values must be a multiple of nCols.", True
        if n_cols < 0:
            return (f"nCols must be >= 1, got {n_cols} (LIGGGHTS 3.8.0 does not check this and "
                    f"crashes)"), True
        return arr.reshape(-1), int(n_cols)

    def _symmetry_issue(self, prop: Property) -> tuple[str, str] | None:
        """Construction-time square/symmetry check of a peratomtypepair (message, remedy)."""
        rows, cols = prop.n_rows or 0, prop.n_cols or 0
        fix_id = prop.fix_id or "ID"
        if rows != cols:
            return (
                f"{_NOT_SQUARE} ({prop.name} has {rows} row(s) of {cols} column(s)).",
                "give nCols = N followed by N*N values, e.g. "
                + _suggest_line(fix_id, prop.name, prop.style, self.ntypes, prop),
            )
        table = prop.values.reshape(rows, cols)
        bad = np.argwhere(table != table.T)
        if not bad.size:
            return None
        a, b = (int(v) for v in bad[0])
        fixed = np.triu(table) + np.triu(table, 1).T
        sym = Property(prop.name, prop.style, fixed.reshape(-1), cols)
        return (
            f"{_NOT_SYMMETRIC} ({prop.name}: type pair {_pair_label(a, b)} is {_fmt(table[a, b])} "
            f"but {_pair_label(b, a)} is {_fmt(table[b, a])}).",
            "make the table symmetric, e.g. (upper triangle mirrored) " + sym.fix_line(fix_id),
        )

    def remove(self, name: str) -> Property:
        """Delete a property (``unfix`` of its fix) and return it.

        Raises
        ------
        MissingPropertyError
            If there is no such property.
        """
        prop = self[name]
        del self._props[name]
        return prop

    # ------------------------------------------------------------------ reading
    def scalar(self, name: str) -> float:
        """The value of a scalar property (its first value, as LIGGGHTS' compute_scalar).

        Raises
        ------
        MissingPropertyError
            If absent.
        PropertyError
            If it is not of scalar style.
        """
        prop = self._lookup(name, "scalar")
        return float(prop.values[0])

    def per_type(self, name: str, *, max_type: int | None = None) -> np.ndarray:
        """Per-type values of a ``peratomtype`` (or ``vector``) property.

        Parameters
        ----------
        name : str
        max_type : int, optional
            Number of types to read (LIGGGHTS reads types 1..max used type); default
            ``ntypes``.

        Returns
        -------
        numpy.ndarray
            Shape (max_type,), element ``t - 1`` for type t; read-only view.
        """
        n = self._max_type(max_type)
        prop = self._lookup(name, "peratomtype")
        if len(prop.values) < n:
            raise PropertyError(
                f"{prop._where()}: Length not sufficient for variable {name}: {n} values "
                f"needed (types 1..{n}), {len(prop.values)} given",
                name=name, fix_id=prop.fix_id, line=prop.line,
            )
        return prop.values[:n]

    def pair_table(self, name: str, *, max_type: int | None = None) -> np.ndarray:
        """Per-type-pair table of a ``peratomtypepair`` (or ``matrix``) property.

        Parameters
        ----------
        name : str
        max_type : int, optional
            Number of types to read; default ``ntypes``.

        Returns
        -------
        numpy.ndarray
            Shape (max_type, max_type), element ``[a - 1, b - 1]`` for the type pair (a, b);
            read-only view. A ``matrix`` style is used as given (not necessarily symmetric).
        """
        n = self._max_type(max_type)
        prop = self._lookup(name, "peratomtypepair")
        rows, cols = prop.n_rows or 0, prop.n_cols or 0
        if rows < n or cols < n:
            raise PropertyError(
                f"{prop._where()}: Trying to access matrix, but "
                f"{'column' if cols < n else 'row'} index out of bounds: {name} is "
                f"{rows} x {cols}, types 1..{n} need {n} x {n}",
                name=name, fix_id=prop.fix_id, line=prop.line,
            )
        return prop.values.reshape(rows, cols)[:n, :n]

    def gather(
        self, name: str, itype: ArrayLike, jtype: ArrayLike | None = None
    ) -> np.ndarray:
        """Per-contact values of a per-type or per-type-pair property.

        Parameters
        ----------
        name : str
            A ``peratomtype``/``vector`` property when ``jtype`` is None, else a
            ``peratomtypepair``/``matrix`` property.
        itype, jtype : array_like of int, shape (m,)
            1-based atom types of the two partners of each contact.

        Returns
        -------
        numpy.ndarray
            Shape (m,): ``table[itype - 1]`` or ``table[itype - 1, jtype - 1]``.

        Raises
        ------
        InputError
            If a type is not an integer in 1..ntypes, or the shapes differ.
        """
        it = self._types("itype", itype)
        if jtype is None:
            return self.per_type(name)[it - 1]
        jt = self._types("jtype", jtype)
        if jt.shape != it.shape:
            raise InputError(
                f"`itype` and `jtype` must have the same shape, got {it.shape} and {jt.shape}"
            )
        return self.pair_table(name)[it - 1, jt - 1]

    def _types(self, arg: str, types: ArrayLike) -> np.ndarray:
        t = np.asarray(types)
        if t.ndim != 1 or not np.issubdtype(t.dtype, np.integer):
            raise InputError(
                f"`{arg}` must be a 1-D array of integer atom types, got dtype {t.dtype} "
                f"and shape {t.shape}"
            )
        bad = np.flatnonzero((t < 1) | (t > self.ntypes))
        if bad.size:
            k = int(bad[0])
            raise InputError(
                f"`{arg}` has atom type {int(t[k])} at index {k}; atom types run from 1 to "
                f"ntypes = {self.ntypes} (create_box {self.ntypes})"
            )
        return t

    def _max_type(self, max_type: int | None) -> int:
        if max_type is None:
            return self.ntypes
        if isinstance(max_type, bool) or not isinstance(max_type, int | np.integer) or not (
            1 <= max_type <= self.ntypes
        ):
            raise InputError(f"`max_type` must be an integer in 1..{self.ntypes}, got {max_type!r}")
        return int(max_type)

    def _lookup(self, name: str, style: str) -> Property:
        req = Requirement(name, style, "epsd3")
        prop = self._props.get(name)
        if prop is None:
            raise self._missing(req, self._fix_ids()).error()
        if prop.layout != _LAYOUT[style]:
            raise self._style_issue(prop, req).error()
        return prop

    # ------------------------------------------------------------------ derived tables
    def youngs_effective(self, *, max_type: int | None = None) -> np.ndarray:
        """Effective Young's modulus Y* per type pair, in Pa (SI).

        Returns
        -------
        numpy.ndarray
            Shape (n, n): ``Y*_ab = 1 / ((1 - nu_a^2)/Y_a + (1 - nu_b^2)/Y_b)``.

        Notes
        -----
        Same floating-point operations in the same order as ``createYeff`` in
        ``src/global_properties.cpp`` (spec 3.1), so the values are bit-identical.
        """
        y = self.per_type("youngsModulus", max_type=max_type)
        nu = self.per_type("poissonsRatio", max_type=max_type)
        a = (1.0 - nu**2) / y
        return 1.0 / (a[:, None] + a[None, :])

    def shear_effective(self, *, max_type: int | None = None) -> np.ndarray:
        """Effective shear modulus G* per type pair, in Pa (SI).

        Returns
        -------
        numpy.ndarray
            Shape (n, n):
            ``G*_ab = 1 / (2(2 - nu_a)(1 + nu_a)/Y_a + 2(2 - nu_b)(1 + nu_b)/Y_b)``.

        Notes
        -----
        Floating-point order of ``createGeff`` in ``src/global_properties.cpp``.
        """
        y = self.per_type("youngsModulus", max_type=max_type)
        nu = self.per_type("poissonsRatio", max_type=max_type)
        b = 2.0 * (2.0 - nu) * (1.0 + nu) / y
        return 1.0 / (b[:, None] + b[None, :])

    def beta(self, *, max_type: int | None = None) -> np.ndarray:
        """Damping factor beta per type pair (dimensionless, <= 0).

        Returns
        -------
        numpy.ndarray
            Shape (n, n): ``beta = ln e / sqrt(ln^2 e + pi^2)`` of coefficientRestitution.

        Raises
        ------
        PropertyError
            For a coefficientRestitution <= 0, which has no logarithm: LIGGGHTS stops on it
            before (``0.05 < coefficientRestitution <= 1 required``). Values in (0, 0.05],
            which LIGGGHTS refuses as well, still give their beta.

        Notes
        -----
        ``createBetaEff`` in ``src/global_properties.cpp``. The logarithm is the C
        library's (``math.log``), as in LIGGGHTS; NumPy's SIMD ``log`` may differ by an ulp.
        """
        e = self.pair_table("coefficientRestitution", max_type=max_type)
        if not (e > 0).all():
            a, b = (int(k) + 1 for k in np.argwhere(~(e > 0))[0])
            raise PropertyError(
                f"0.05 < coefficientRestitution <= 1 required: types {a}-{b} have "
                f"{e[a - 1, b - 1]!r}, which has no damping factor beta (ln e); use values "
                "in (0.05, 1]", name="coefficientRestitution",
                fix_id=self._props["coefficientRestitution"].fix_id)
        log_e = np.array([math.log(v) for v in e.ravel()]).reshape(e.shape)
        return log_e / np.sqrt(log_e**2 + math.pi**2)

    # ------------------------------------------------------------------ epsd3 prefactor
    @property
    def rolling_stiffness_name(self) -> str | None:
        """Name the epsd3 stiffness prefactor is stored under here.

        ``"rollingStiffness"`` (what LIGGGHTS 3.8.0 needs) when that scalar exists, else
        ``"coeffRollingStiffness"`` when a scalar of that (documented but unread) name
        exists, else None.
        """
        for name in (LIGGGHTS_ROLLING_STIFFNESS, _DOC_ROLLING_STIFFNESS):
            prop = self._props.get(name)
            if prop is not None and prop.layout == "scalar":
                return name
        return None

    def rolling_stiffness(self) -> float:
        """The epsd3 stiffness prefactor k_fac (dimensionless).

        Returns
        -------
        float
            ``rollingStiffness``; or a scalar ``coeffRollingStiffness`` when that is all there
            is (with a warning).

        Raises
        ------
        MissingPropertyError
            Neither exists.
        PropertyError
            ``rollingStiffness`` is not a scalar, or both exist with different values.

        Warns
        -----
        LiggghtsCompatibilityWarning
            When read from ``coeffRollingStiffness``.
        """
        _raise_or_warn(self._prefactor_issues(self._fix_ids()))
        return self.scalar(self.rolling_stiffness_name or LIGGGHTS_ROLLING_STIFFNESS)

    def _prefactor_issues(self, taken: set[str]) -> list[PropertyIssue]:
        """Issues of the epsd3 prefactor (name confusion), or a missing/wrong-style one."""
        k = self._props.get(LIGGGHTS_ROLLING_STIFFNESS)
        doc = self._props.get(_DOC_ROLLING_STIFFNESS)
        doc = doc if doc is not None and doc.layout == "scalar" else None
        req = MODEL_PROPERTIES["epsd3"].requires[2]
        if k is None and doc is None:
            return [self._missing(req, taken, "epsd3")]
        if k is None:
            assert doc is not None
            return [PropertyIssue(
                f"Could not locate a fix/property storing value(s) for "
                f"{LIGGGHTS_ROLLING_STIFFNESS} as requested by rolling_model epsd3. "
                f"The scalar coeffRollingStiffness{doc._origin()} is "
                f"the name given in the LIGGGHTS epsd3 documentation, but "
                f"LIGGGHTS 3.8.0 reads the prefactor from rollingStiffness (coeffRollingStiffness "
                f"is the peratomtypepair kR2kcMax of rolling_friction luding). epsd3 uses "
                f"{_fmt(doc.values[0])} as the prefactor.",
                "rename the property: "
                + doc.fix_line(doc.fix_id or _free_fix_id(taken), LIGGGHTS_ROLLING_STIFFNESS),
                name=_DOC_ROLLING_STIFFNESS, fix_id=doc.fix_id, line=doc.line,
                liggghts_refuses=True, epsd3_refuses=False, model="epsd3",
            )]
        if k.layout != "scalar":
            return [self._style_issue(k, req, "epsd3")]
        if doc is not None and doc.values[0] != k.values[0]:
            return [PropertyIssue(
                f"{k._where()} rollingStiffness = {_fmt(k.values[0])} and {doc._where()} "
                f"coeffRollingStiffness = {_fmt(doc.values[0])} differ: LIGGGHTS 3.8.0 epsd3 "
                f"uses rollingStiffness and ignores coeffRollingStiffness.",
                "delete the coeffRollingStiffness line (or make both equal)",
                name=_DOC_ROLLING_STIFFNESS, fix_id=doc.fix_id, line=doc.line,
                liggghts_refuses=False, epsd3_refuses=True, model="epsd3",
            )]
        return []

    # ------------------------------------------------------------------ checks
    def count_issues(self) -> list[PropertyIssue]:
        """Run-init length checks of every property (``FixPropertyGlobal::init``).

        A peratomtype needs exactly ``ntypes`` values and a peratomtypepair exactly
        ``ntypes**2``, whether or not a model uses it; ``vector``/``matrix`` are not checked.
        """
        out = []
        n = self.ntypes
        for prop in self._props.values():
            if prop.style == "peratomtype" and len(prop.values) != n:
                want, what = n, "= number of atom types"
            elif prop.style == "peratomtypepair" and len(prop.values) != n * n:
                want, what = n * n, " = number of atom types * number of atom types"
            else:
                continue
            out.append(PropertyIssue(
                f"{prop._where()}: Fix property/global: Length not correct for variable "
                f"{prop.name}, length should be equal to {want} ({what}); it has "
                f"{len(prop.values)} value(s) and create_box defines {n} atom type(s).",
                _suggest_line(prop.fix_id or "ID", prop.name, prop.style, n, prop),
                name=prop.name, fix_id=prop.fix_id, line=prop.line,
            ))
        return out

    def issues(
        self,
        models: Iterable[str],
        *,
        max_type: int | None = None,
        fix_ids_in_use: Collection[str] = (),
    ) -> list[PropertyIssue]:
        """All run-init problems for a run with the given contact models, without raising.

        Parameters
        ----------
        models : iterable of str
            Model keywords of :data:`MODEL_PROPERTIES` (``"hertz"``, ``"history"``,
            ``"epsd3"``, ...), in LIGGGHTS' lookup order (pair style first, then walls).
            A property shared by several models is checked once, for its first requester.
        max_type : int, optional
            Highest atom type in use (atoms and walls); LIGGGHTS reads and checks the tables
            for types 1..max_type. Default ``ntypes``.
        fix_ids_in_use : collection of str
            Other fix ids of the script, avoided in suggested ``fix mN`` lines.

        Returns
        -------
        list of PropertyIssue
            Model lookups and sanity ranges first, then :meth:`count_issues`.

        Raises
        ------
        InputError
            For a model keyword not in :data:`MODEL_PROPERTIES`.
        """
        n = self._max_type(max_type)
        taken = set(fix_ids_in_use) | self._fix_ids()
        out: list[PropertyIssue] = []
        seen: set[str] = set()
        for model in models:
            spec = MODEL_PROPERTIES.get(model)
            if spec is None:
                raise InputError(
                    f"`models` has {model!r}; known: {', '.join(MODEL_PROPERTIES)}"
                )
            for req in spec.requires:
                if req.name in seen:
                    continue
                seen.add(req.name)
                out.extend(self._requirement_issues(req, model, n, taken))
        return out + self.count_issues()

    def require(self, models: Iterable[str], *, max_type: int | None = None) -> None:
        """Check the registry for a run with ``models``, as LIGGGHTS does at run init.

        Parameters
        ----------
        models : iterable of str
            Model keywords, see :meth:`issues`.
        max_type : int, optional
            Highest atom type in use; default ``ntypes``.

        Raises
        ------
        MissingPropertyError
            A property is missing; the message holds the ``fix`` line to add.
        PropertyError
            Wrong style, length or value range (the first problem; the message says how many
            more :meth:`issues` lists).

        Warns
        -----
        LiggghtsCompatibilityWarning
            For what epsd3 accepts but LIGGGHTS 3.8.0 refuses or reads differently.
        """
        _raise_or_warn(self.issues(models, max_type=max_type))

    def _requirement_issues(
        self, req: Requirement, model: str, n: int, taken: set[str]
    ) -> list[PropertyIssue]:
        if req.name == LIGGGHTS_ROLLING_STIFFNESS:
            found = self._prefactor_issues(taken)
            name = self.rolling_stiffness_name
            if any(i.epsd3_refuses for i in found) or name is None:
                return found
            return found + self._sanity(self._props[name], req, n, model)
        prop = self._props.get(req.name)
        if prop is None:
            return [self._missing(req, taken, model)]
        if prop.layout != _LAYOUT[req.style]:
            return [self._style_issue(prop, req, model)]
        short = self._length_issue(prop, req, n, model)
        if short:
            return [short]
        found = []
        if prop.style == "matrix":
            table = prop.values.reshape(-1, prop.n_cols)[:n, :n]
            asym = np.argwhere(table != table.T)
            if asym.size:
                a, b = (int(v) for v in asym[0])
                found.append(PropertyIssue(
                    f"{prop._where()}: {req.name} has style matrix, which LIGGGHTS does not check "
                    f"for symmetry: type pair {_pair_label(a, b)} is {_fmt(table[a, b])} but "
                    f"{_pair_label(b, a)} is {_fmt(table[b, a])}, so the result depends on which "
                    f"particle is i.",
                    "use style peratomtypepair with a symmetric table",
                    name=req.name, fix_id=prop.fix_id, line=prop.line,
                    liggghts_refuses=False, epsd3_refuses=False, model=model,
                ))
        return found + self._sanity(prop, req, n, model)

    def _missing(
        self, req: Requirement, taken: set[str], model: str | None = None
    ) -> PropertyIssue:
        """A missing property; the suggested ``fix mN`` id is added to ``taken``."""
        note = ""
        doc = self._props.get(_DOC_ROLLING_STIFFNESS)
        if req.name == LIGGGHTS_ROLLING_STIFFNESS and doc is not None:
            note = (f" ({doc._where()} defines coeffRollingStiffness {doc.style}, the kR2kcMax "
                    f"of rolling_friction luding, which epsd3 does not read.)")
        fix_id = _free_fix_id(taken)
        taken.add(fix_id)
        return PropertyIssue(
            f"Could not locate a fix/property storing value(s) for {req.name} as requested by "
            f"{req.caller}.{note}",
            "add: " + _suggest_line(fix_id, req.name, req.style, self.ntypes),
            name=req.name, missing=True, model=model,
        )

    def _style_issue(
        self, prop: Property, req: Requirement, model: str | None = None
    ) -> PropertyIssue:
        return PropertyIssue(
            f"{prop._where()}: {req.style} style required for fix property/global variable "
            f"{req.name} for usage with {req.caller} (it has style {prop.style}).",
            _suggest_line(prop.fix_id or "ID", req.name, req.style, self.ntypes, prop),
            name=req.name, fix_id=prop.fix_id, line=prop.line, model=model,
        )

    def _length_issue(
        self, prop: Property, req: Requirement, n: int, model: str
    ) -> PropertyIssue | None:
        """``check_fix`` length test, then the first out-of-bounds access (spec 9.1).

        peratomtype/peratomtypepair are left to :meth:`count_issues` (exactly ``ntypes``
        entries always cover the types in use).
        """
        if prop.style in ("scalar", "peratomtype", "peratomtypepair"):
            return None
        cols = prop.n_cols or 0
        rows = prop.n_rows or 0
        if len(prop.values) < n and (prop.layout == "vector" or cols < n):
            msg = f"Length not sufficient for variable {req.name} for usage with {req.caller}"
        elif prop.layout == "matrix" and cols < n:
            msg = "Trying to access matrix, but column index out of bounds"
        elif prop.layout == "matrix" and rows < n:
            msg = "Trying to access matrix, but row index out of bounds"
        else:
            return None
        have = f"{rows} x {cols}" if prop.layout == "matrix" else f"{len(prop.values)} value(s)"
        return PropertyIssue(
            f"{prop._where()}: {msg} ({req.name} has {have}; atom types 1..{n} are used).",
            _suggest_line(prop.fix_id or "ID", req.name, prop.style, self.ntypes, prop),
            name=req.name, fix_id=prop.fix_id, line=prop.line, model=model,
        )

    def _sanity(
        self, prop: Property, req: Requirement, n: int, model: str
    ) -> list[PropertyIssue]:
        """Sanity ranges of ``src/global_properties.cpp`` on types / pairs 1..n."""
        if prop.layout == "scalar":
            table = prop.values[:1]
        elif prop.layout == "vector":
            table = prop.values[:n]
        else:
            table = prop.values.reshape(-1, prop.n_cols)[:n, :n]
        out = []
        for rule in _SANITY.get(req.name, ()):
            if rule.units not in (None, self.units) or (
                rule.waiver and getattr(self, rule.waiver)
            ):
                continue
            bad = np.argwhere(rule.bad(table))
            if not bad.size:
                continue
            if table.ndim == 2:
                if prop.style == "peratomtypepair":  # symmetric: name each pair once
                    bad = bad[bad[:, 0] <= bad[:, 1]]
                where = "of type pair " + ", ".join(
                    f"{_pair_label(a, b)} = {_fmt(table[a, b])}" for a, b in bad
                )
            elif prop.layout == "vector":
                where = "of type " + ", ".join(f"{t + 1} = {_fmt(table[t])}" for (t,) in bad)
            else:
                where = f"= {_fmt(table[0])}"
            out.append(PropertyIssue(
                f"{rule.message}: {prop.name} {where}{prop._origin()}.",
                rule.remedy,
                name=prop.name, fix_id=prop.fix_id, line=prop.line, model=model,
            ))
        return out

    def _fix_ids(self) -> set[str]:
        return {p.fix_id for p in self._props.values() if p.fix_id}

    # ------------------------------------------------------------------ text
    def to_liggghts(self, *, liggghts_names: bool = False) -> str:
        """The registry as LIGGGHTS script text.

        Parameters
        ----------
        liggghts_names : bool, default False
            Write a scalar ``coeffRollingStiffness`` under the name LIGGGHTS 3.8.0 reads,
            ``rollingStiffness`` (dropping it when an equal ``rollingStiffness`` exists). By
            default the names are written as stored, so that the text reads back unchanged.

        Returns
        -------
        str
            A comment header with ``create_box`` count and units (read back by
            :meth:`from_liggghts` when the text has no such commands), ``soft_particles yes``
            / ``hard_particles yes`` when set, and one ``fix ... property/global`` line per
            property with its original fix id (else ``mN``), numbers written so that they
            read back bit-exactly.

        Raises
        ------
        PropertyError
            With ``liggghts_names``, if rollingStiffness and coeffRollingStiffness differ.
        """
        from epsd3.material.liggghts_text import registry_to_text

        return registry_to_text(self, liggghts_names=liggghts_names)

    @classmethod
    def from_liggghts(cls, source: str | os.PathLike[str]) -> PropertyRegistry:
        """Read a registry from LIGGGHTS script text or a script file.

        Parameters
        ----------
        source : str or path-like
            Script text, or a path. A ``str`` is taken as a path if it has no newline and
            names an existing file, or if it has no newline and looks like a path (one word;
            starting with ``in.``; or ending in a file name such as ``in.scene``,
            ``decks/scene`` or ``scene.lmp``) although no such file exists: then it is a
            mistyped path, not one line of script. Script text with a newline (a trailing
            one will do) is always text.

        Returns
        -------
        PropertyRegistry
            Built from ``units``, ``create_box``, ``soft_particles``, ``hard_particles``,
            ``fix ... property/global`` and ``unfix`` commands; every other command is
            ignored. Without ``create_box`` the header written by :meth:`to_liggghts` gives
            the number of types.

        Raises
        ------
        ScriptFileError
            For a path (or a ``str`` that looks like one, see ``source``) naming no file.
        ParseError
            Malformed lines, or no way to know the number of atom types.
        PropertyError
            A property LIGGGHTS (or epsd3) refuses at construction.
        """
        from epsd3.material.liggghts_text import registry_from_script

        if (isinstance(source, os.PathLike) or _looks_like_path(source)) \
                and not os.path.exists(source):
            name = os.fspath(source)
            raise ScriptFileError(
                f"Cannot open input script {name}: no such file (PropertyRegistry.from_liggghts "
                "reads a str without a newline that looks like a path as a path; give script "
                "text with a newline)", filename=name)
        return registry_from_script(source)


#: The last word of a one-line ``str`` that makes it a path: it has a ``/`` or ``\``, or a
#: file name extension after a letter (``scene.lmp``, not the number ``2.25``).
_FILE_NAME = re.compile(r".*[/\\].*|.*[A-Za-z_].*\.[A-Za-z]\w*")


def _looks_like_path(text: str) -> bool:
    """Whether a ``str`` without a newline reads as a path rather than a line of script."""
    if "\n" in text or "\r" in text or not text.strip():
        return False
    words = text.split()
    return len(words) == 1 or words[0].startswith("in.") or bool(_FILE_NAME.fullmatch(words[-1]))


def _raise_or_warn(issues: Sequence[PropertyIssue]) -> None:
    """Raise the first issue epsd3 refuses; warn about the others."""
    fatal = [i for i in issues if i.epsd3_refuses]
    if fatal:
        err = fatal[0].error()
        if len(fatal) > 1:
            err.args = (f"{err.args[0]}\n  ({len(fatal) - 1} more problem(s); see issues())",)
        raise err
    for i in issues:
        warnings.warn(f"{i.message} Fix: {i.remedy}", LiggghtsCompatibilityWarning, stacklevel=3)
