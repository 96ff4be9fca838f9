"""The store of material tables under their LIGGGHTS names: :class:`PropertyRegistry`.

A :class:`PropertyRegistry` holds what a LIGGGHTS script declares with
``fix ID group property/global NAME STYLE [nCols] v1 v2 ...`` (one
:class:`~epsd3.material.table.Property` per NAME), reads it as LIGGGHTS' models do
(:meth:`~PropertyRegistry.scalar`, :meth:`~PropertyRegistry.per_type`,
:meth:`~PropertyRegistry.pair_table`, :meth:`~PropertyRegistry.gather`) and applies the checks
LIGGGHTS 3.8.0 applies, with the same texts:

* at construction (:meth:`PropertyRegistry.set`): known style word, number of values a
  multiple of nCols, peratomtypepair square and exactly symmetric, no duplicate NAME;
* at run init (:meth:`PropertyRegistry.require`, :meth:`PropertyRegistry.issues`):
  peratomtype exactly ``ntypes`` values, peratomtypepair exactly ``ntypes**2``, every
  property a contact model needs present with a usable style and length, and the sanity
  ranges of ``src/global_properties.cpp``.

Atom types are 1-based, as in LIGGGHTS. Tables are stored row-major:
``(type a, type b) = values[(a - 1) * nCols + (b - 1)]``.

The registry keeps the tables; the concepts it calls live beside it in :mod:`epsd3.material`:
which tables each contact model reads (:mod:`~epsd3.material.requirements`), the mixing rules
of the effective quantities (:mod:`~epsd3.material.mixing`), the checks and their messages
(:mod:`~epsd3.material.checks`, :mod:`~epsd3.material.issue`) and the suggested ``fix`` lines
(:mod:`~epsd3.material.suggest`).

Notes
-----
The epsd3 stiffness prefactor is the scalar ``rollingStiffness`` in LIGGGHTS 3.8.0, although
its documentation names it ``coeffRollingStiffness`` (which the code uses only as the
peratomtypepair kR2kcMax of ``rolling_friction luding``). From Python a scalar
``coeffRollingStiffness`` is accepted as the epsd3 prefactor with a
:class:`~epsd3.errors.LiggghtsCompatibilityWarning`; a script that relies on it is refused by
LIGGGHTS, which :meth:`PropertyRegistry.issues` reports.
"""

from __future__ import annotations

import os
import re
from collections.abc import Collection, Iterable, Iterator

import numpy as np
from numpy.typing import ArrayLike

from epsd3.errors import (
    InputError,
    MissingPropertyError,
    PropertyError,
    ScriptFileError,
)
from epsd3.laws.base import Requirement
from epsd3.laws.rolling import LIGGGHTS_ROLLING_STIFFNESS
from epsd3.material import checks, mixing
from epsd3.material.issue import PropertyIssue, raise_or_warn
from epsd3.material.table import Property

__all__ = ["UNIT_STYLES", "PropertyRegistry"]

#: Unit systems known to the LAMMPS ``units`` command of LIGGGHTS 3.8.0.
UNIT_STYLES = ("lj", "real", "metal", "si", "cgs", "electron", "micro", "nano")

#: The LIGGGHTS commands that waive a sanity range, as registry flags.
_WAIVERS = ("soft_particles", "hard_particles")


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
    # set and try_set take the same arguments: set is try_set that raises or warns.
    def set(
        self, name: str, style: str, values: ArrayLike, *, n_cols: int | None = None,
        fix_id: str | None = None, line: int | None = None,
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
        raise_or_warn(self.try_set(name, style, values, n_cols=n_cols, fix_id=fix_id, line=line))
        return self._props[name]

    def try_set(
        self, name: str, style: str, values: ArrayLike, *, n_cols: int | None = None,
        fix_id: str | None = None, line: int | None = None,
    ) -> list[PropertyIssue]:
        """Like :meth:`set`, but return the issues instead of raising or warning.

        The property is stored unless an issue has ``epsd3_refuses``.

        Returns
        -------
        list of PropertyIssue
            Empty when LIGGGHTS would accept the fix silently.
        """
        prop, found = checks.definition_issues(
            name, style, values, n_cols, fix_id, line, tables=self._props, ntypes=self.ntypes
        )
        if prop is None:
            return found
        if fix_id is not None:
            for old in self._props.values():
                if old.fix_id == fix_id:
                    del self._props[old.name]
                    break
        self._props[name] = prop
        return found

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
                f"{prop.label}: Length not sufficient for variable {name}: {n} values "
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
                f"{prop.label}: Trying to access matrix, but "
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
        failed = checks.lookup_issue(req, self._props, self._fix_ids(), self.ntypes)
        if failed is not None:
            raise failed.error()
        return self._props[name]

    # ------------------------------------------------------------------ derived tables
    def youngs_effective(self, *, max_type: int | None = None) -> np.ndarray:
        """Effective Young's modulus Y* per type pair, in Pa (SI).

        Returns
        -------
        numpy.ndarray
            Shape (n, n): :func:`epsd3.material.mixing.youngs_effective` of youngsModulus
            and poissonsRatio of types 1..max_type (default ``ntypes``).
        """
        return mixing.youngs_effective(*self._elastic(max_type))

    def shear_effective(self, *, max_type: int | None = None) -> np.ndarray:
        """Effective shear modulus G* per type pair, in Pa (SI).

        Returns
        -------
        numpy.ndarray
            Shape (n, n): :func:`epsd3.material.mixing.shear_effective` of youngsModulus
            and poissonsRatio of types 1..max_type (default ``ntypes``).
        """
        return mixing.shear_effective(*self._elastic(max_type))

    def _elastic(self, max_type: int | None) -> tuple[np.ndarray, np.ndarray]:
        """youngsModulus (Pa) and poissonsRatio of types 1..max_type."""
        return (self.per_type("youngsModulus", max_type=max_type),
                self.per_type("poissonsRatio", max_type=max_type))

    def beta(self, *, max_type: int | None = None) -> np.ndarray:
        """Damping factor beta per type pair (dimensionless, <= 0).

        Returns
        -------
        numpy.ndarray
            Shape (n, n): :func:`epsd3.material.mixing.beta` of coefficientRestitution of
            types 1..max_type (default ``ntypes``).

        Raises
        ------
        PropertyError
            For a coefficientRestitution <= 0, which has no logarithm.
        """
        e = self.pair_table("coefficientRestitution", max_type=max_type)
        return mixing.beta(e, fix_id=self._props["coefficientRestitution"].fix_id)

    # ------------------------------------------------------------------ epsd3 prefactor
    @property
    def rolling_stiffness_name(self) -> str | None:
        """Name the epsd3 stiffness prefactor is stored under here.

        ``"rollingStiffness"`` (what LIGGGHTS 3.8.0 needs) when that scalar exists, else
        ``"coeffRollingStiffness"`` when a scalar of that (documented but unread) name
        exists, else None (:func:`epsd3.material.mixing.rolling_stiffness_name`).
        """
        return mixing.rolling_stiffness_name(self._props)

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
        raise_or_warn(checks.prefactor_issues(self._props, self._fix_ids(), self.ntypes))
        return self.scalar(self.rolling_stiffness_name or LIGGGHTS_ROLLING_STIFFNESS)

    # ------------------------------------------------------------------ checks
    def count_issues(self) -> list[PropertyIssue]:
        """Run-init length checks of every property (``FixPropertyGlobal::init``).

        A peratomtype needs exactly ``ntypes`` values and a peratomtypepair exactly
        ``ntypes**2``, whether or not a model uses it; ``vector``/``matrix`` are not checked.
        """
        return checks.count_issues(self._props.values(), self.ntypes)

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
            Model keywords of :func:`~epsd3.material.requirements.model_spec`
            (``"hertz"``, ``"history"``, ``"epsd3"``, ...), in LIGGGHTS' lookup order (pair
            style first, then walls). A property shared by several models is checked once,
            for its first requester.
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
            For a model keyword without properties in the registry of sub-models.
        """
        n = self._max_type(max_type)
        return checks.model_issues(
            self._props, models, n=n, ntypes=self.ntypes, units=self.units,
            waived={flag for flag in _WAIVERS if getattr(self, flag)},
            taken=set(fix_ids_in_use) | self._fix_ids(),
        ) + self.count_issues()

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
        raise_or_warn(self.issues(models, max_type=max_type))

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
