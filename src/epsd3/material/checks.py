"""LIGGGHTS' checks of the ``fix property/global`` tables, with LIGGGHTS' texts.

Two moments, as in LIGGGHTS 3.8.0:

* when a table is defined (:func:`definition_issues`): known style word, number of values a
  multiple of nCols, peratomtypepair square and exactly symmetric, no duplicate NAME;
* at run init (:func:`model_issues`, :func:`count_issues`): peratomtype exactly ``ntypes``
  values, peratomtypepair exactly ``ntypes**2``, every property a contact model needs
  (:func:`~epsd3.material.requirements.model_spec`) present with a usable style and
  length, and the sanity ranges of ``src/global_properties.cpp``.

Every problem is a :class:`~epsd3.material.issue.PropertyIssue`: LIGGGHTS' sentence first,
then what epsd3 found, and a remedy (usually the corrected line, :mod:`epsd3.material.suggest`).

Notes
-----
The texts and ranges follow ``src/global_properties.cpp``, ``src/fix_property_global.cpp``
and ``src/modify_liggghts.cpp`` of LIGGGHTS-PUBLIC (identical in 3.8.0 for these features).

A scalar ``coeffRollingStiffness`` is accepted as the epsd3 prefactor with a
:class:`~epsd3.errors.LiggghtsCompatibilityWarning`; a script that relies on it is refused by
LIGGGHTS, which :func:`prefactor_issues` reports.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Iterable, Mapping
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from epsd3.errors import InputError
from epsd3.laws.base import Requirement
from epsd3.laws.rolling import LIGGGHTS_ROLLING_STIFFNESS
from epsd3.material.issue import PropertyIssue
from epsd3.material.mixing import rolling_stiffness_name
from epsd3.material.requirements import DOCUMENTED_ROLLING_STIFFNESS, known_models, model_spec
from epsd3.material.suggest import free_fix_id, suggest_line
from epsd3.material.table import LAYOUT, STYLES, Property, exact_text

__all__ = [
    "count_issues",
    "definition_issues",
    "lookup_issue",
    "model_issues",
    "prefactor_issues",
]

_UNKNOWN_STYLE = (
    "Unknown style. Valid styles are scalar, vector, atomtype/peratomtype, matrix, "
    "or atomtypepair/peratomtypepair"
)
_NOT_SYMMETRIC = "per-atomtype property matrix must be symmetric"
_NOT_SQUARE = (
    _NOT_SYMMETRIC + ", i.e. N atom types require you to define N columns and N rows with "
    "N*N total values"
)


class _Range(NamedTuple):
    """A sanity range of ``src/global_properties.cpp``: ``bad(values)`` flags violations."""

    units: str | None  # None: all unit systems
    bad: Callable[[np.ndarray], np.ndarray]
    message: str
    remedy: str
    waiver: str | None = None  # the LIGGGHTS command (registry flag) that switches it off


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


def _pair_label(a: int, b: int) -> str:
    return f"{a + 1}-{b + 1}"


# ---------------------------------------------------------------------- definition
def definition_issues(
    name: str, style: str, values: ArrayLike, n_cols: int | None, fix_id: str | None,
    line: int | None, *, tables: Mapping[str, Property], ntypes: int,
) -> tuple[Property | None, list[PropertyIssue]]:
    """Check one ``fix property/global`` definition, as LIGGGHTS' constructor does.

    Parameters
    ----------
    name, style, values, n_cols, fix_id, line
        As for :meth:`~epsd3.material.properties.PropertyRegistry.set`.
    tables : mapping of str to Property
        The tables defined so far, by name (a second NAME is refused).
    ntypes : int
        Number of atom types, for the suggested lines.

    Returns
    -------
    Property or None
        The table to store, None if an issue has ``epsd3_refuses``.
    list of PropertyIssue
        Empty when LIGGGHTS would accept the fix silently.
    """
    prefix = f"Fix property/global (id {fix_id}): " if fix_id else f"Fix property/global {name}: "

    def issue(msg: str, remedy: str, **kw: Any) -> list[PropertyIssue]:
        return [PropertyIssue(prefix + msg, remedy, name=name, fix_id=fix_id, line=line, **kw)]

    if not isinstance(name, str) or not name or any(c.isspace() for c in name):
        return None, issue("the property name must be one word", "write the LIGGGHTS name")
    canonical = STYLES.get(style)
    if canonical is None:
        return None, issue(
            _UNKNOWN_STYLE,
            f"write one of {', '.join(STYLES)} instead of {style!r}",
        )
    try:
        arr = np.array(values, dtype=np.float64)
    except (TypeError, ValueError):
        return None, issue(f"the values of {name} must be numbers (in a regular table)",
                           "write numbers only")
    if not np.all(np.isfinite(arr)):
        return None, issue(f"the values of {name} must be finite, got {arr.ravel().tolist()}",
                           "write finite numbers", liggghts_refuses=False)
    layout = LAYOUT[canonical]
    if layout == "matrix":
        shaped = _matrix_shape(arr, n_cols)
        if isinstance(shaped[0], str):
            return None, issue(shaped[0], "give a nested (rows, cols) table, or a flat row-major "
                               "list whose length is a multiple of n_cols >= 1",
                               liggghts_refuses=shaped[1])
        flat, cols = shaped
    else:
        if n_cols is not None:
            return None, issue(f"nCols is only used by matrix styles, not {canonical}",
                               "drop n_cols", liggghts_refuses=False)
        if arr.ndim > 1:
            return None, issue(f"{canonical} values must be a flat list, got shape {arr.shape}",
                               "give a 1-D list", liggghts_refuses=False)
        flat, cols = arr.reshape(-1), None
        if flat.size == 0:
            return None, issue("Illegal fix property/global command, not enough arguments",
                               f"give at least one value for {name}")
    other = tables.get(name)
    if other is not None and (fix_id is None or other.fix_id != fix_id):
        return None, issue(
            "There is already a fix that registers a variable of the same name"
            + other.origin,
            f"keep one definition of {name}"
            + ("" if fix_id else "; call remove() first to redefine it from Python"),
        )
    flat.setflags(write=False)
    prop = Property(name, canonical, flat, cols, fix_id, line)
    if canonical == "peratomtypepair":
        found = _symmetry_issue(prop, ntypes)
        if found:
            return None, issue(*found)
    if layout == "scalar" and flat.size > 1:
        return prop, issue(
            f"scalar {name} has {flat.size} values; LIGGGHTS uses the first "
            f"({exact_text(flat[0])})",
            Property(name, canonical, flat[:1]).fix_line(fix_id or "ID"),
            liggghts_refuses=False, epsd3_refuses=False,
        )
    return prop, []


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


def _symmetry_issue(prop: Property, ntypes: int) -> tuple[str, str] | None:
    """Construction-time square/symmetry check of a peratomtypepair (message, remedy)."""
    rows, cols = prop.n_rows or 0, prop.n_cols or 0
    fix_id = prop.fix_id or "ID"
    if rows != cols:
        return (
            f"{_NOT_SQUARE} ({prop.name} has {rows} row(s) of {cols} column(s)).",
            "give nCols = N followed by N*N values, e.g. "
            + suggest_line(fix_id, prop.name, prop.style, ntypes, prop),
        )
    table = prop.values.reshape(rows, cols)
    bad = np.argwhere(table != table.T)
    if not bad.size:
        return None
    a, b = (int(v) for v in bad[0])
    fixed = np.triu(table) + np.triu(table, 1).T
    sym = Property(prop.name, prop.style, fixed.reshape(-1), cols)
    return (
        f"{_NOT_SYMMETRIC} ({prop.name}: type pair {_pair_label(a, b)} is "
        f"{exact_text(table[a, b])} but {_pair_label(b, a)} is {exact_text(table[b, a])}).",
        "make the table symmetric, e.g. (upper triangle mirrored) " + sym.fix_line(fix_id),
    )


# ---------------------------------------------------------------------- run init
def count_issues(tables: Iterable[Property], ntypes: int) -> list[PropertyIssue]:
    """Run-init length checks of every table (``FixPropertyGlobal::init``).

    Parameters
    ----------
    tables : iterable of Property
    ntypes : int
        Number of atom types (``create_box N``).

    Returns
    -------
    list of PropertyIssue
        One per peratomtype without exactly ``ntypes`` values and per peratomtypepair
        without exactly ``ntypes**2``, whether or not a model uses it; ``vector``/``matrix``
        are not checked.
    """
    out = []
    n = ntypes
    for prop in tables:
        if prop.style == "peratomtype" and len(prop.values) != n:
            want, what = n, "= number of atom types"
        elif prop.style == "peratomtypepair" and len(prop.values) != n * n:
            want, what = n * n, " = number of atom types * number of atom types"
        else:
            continue
        out.append(PropertyIssue(
            f"{prop.label}: Fix property/global: Length not correct for variable "
            f"{prop.name}, length should be equal to {want} ({what}); it has "
            f"{len(prop.values)} value(s) and create_box defines {n} atom type(s).",
            suggest_line(prop.fix_id or "ID", prop.name, prop.style, n, prop),
            name=prop.name, fix_id=prop.fix_id, line=prop.line,
        ))
    return out


def model_issues(
    tables: Mapping[str, Property], models: Iterable[str], *, n: int, ntypes: int,
    units: str, waived: Collection[str], taken: set[str],
) -> list[PropertyIssue]:
    """Run-init problems of the tables the contact ``models`` read.

    Parameters
    ----------
    tables : mapping of str to Property
        The tables by name.
    models : iterable of str
        Model keywords of :func:`~epsd3.material.requirements.model_spec`, in
        LIGGGHTS' lookup order; a property shared by several models is checked once, for its
        first requester.
    n : int
        Highest atom type in use; the tables are read and checked for types 1..n.
    ntypes : int
        Number of atom types (``create_box N``), for the suggested lines.
    units : str
        The LAMMPS unit system, which selects the sanity ranges.
    waived : collection of str
        The commands in force that waive a range (``"soft_particles"``, ``"hard_particles"``).
    taken : set of str
        Fix ids in use; the ids of suggested ``fix mN`` lines are added to it.

    Returns
    -------
    list of PropertyIssue
        Lookups (missing, style, length), matrix symmetry notes and sanity ranges.

    Raises
    ------
    InputError
        For a model keyword without properties in the registry of sub-models.
    """
    out: list[PropertyIssue] = []
    seen: set[str] = set()
    for model in models:
        spec = model_spec(model)
        if spec is None:
            raise InputError(f"`models` has {model!r}; known: {', '.join(known_models())}")
        for req in spec.requires:
            if req.name in seen:
                continue
            seen.add(req.name)
            out.extend(_requirement_issues(tables, req, model, n, ntypes, units, waived, taken))
    return out


def _requirement_issues(
    tables: Mapping[str, Property], req: Requirement, model: str, n: int, ntypes: int,
    units: str, waived: Collection[str], taken: set[str],
) -> list[PropertyIssue]:
    if req.name == LIGGGHTS_ROLLING_STIFFNESS:
        found = prefactor_issues(tables, taken, ntypes)
        name = rolling_stiffness_name(tables)
        if any(i.epsd3_refuses for i in found) or name is None:
            return found
        return found + _sanity(tables[name], req, n, model, units, waived)
    failed = lookup_issue(req, tables, taken, ntypes, model)
    if failed is not None:
        return [failed]
    prop = tables[req.name]
    short = _length_issue(prop, req, n, ntypes, model)
    if short:
        return [short]
    found = []
    if prop.style == "matrix":
        table = prop.values.reshape(-1, prop.n_cols)[:n, :n]
        asym = np.argwhere(table != table.T)
        if asym.size:
            a, b = (int(v) for v in asym[0])
            found.append(PropertyIssue(
                f"{prop.label}: {req.name} has style matrix, which LIGGGHTS does not check "
                f"for symmetry: type pair {_pair_label(a, b)} is {exact_text(table[a, b])} but "
                f"{_pair_label(b, a)} is {exact_text(table[b, a])}, so the result depends on "
                f"which particle is i.",
                "use style peratomtypepair with a symmetric table",
                name=req.name, fix_id=prop.fix_id, line=prop.line,
                liggghts_refuses=False, epsd3_refuses=False, model=model,
            ))
    return found + _sanity(prop, req, n, model, units, waived)


def prefactor_issues(
    tables: Mapping[str, Property], taken: set[str], ntypes: int
) -> list[PropertyIssue]:
    """Issues of the epsd3 prefactor: name confusion, or a missing or wrong-style one.

    Parameters
    ----------
    tables, taken, ntypes
        As for :func:`model_issues`.

    Returns
    -------
    list of PropertyIssue
        Empty when ``rollingStiffness`` is a scalar and no different scalar
        ``coeffRollingStiffness`` exists.
    """
    k = tables.get(LIGGGHTS_ROLLING_STIFFNESS)
    doc = tables.get(DOCUMENTED_ROLLING_STIFFNESS)
    doc = doc if doc is not None and doc.layout == "scalar" else None
    req = next(r for r in model_spec("epsd3").requires
               if r.name == LIGGGHTS_ROLLING_STIFFNESS)
    if k is None and doc is not None:
        return [PropertyIssue(
            f"Could not locate a fix/property storing value(s) for "
            f"{LIGGGHTS_ROLLING_STIFFNESS} as requested by rolling_model epsd3. "
            f"The scalar coeffRollingStiffness{doc.origin} is "
            f"the name given in the LIGGGHTS epsd3 documentation, but "
            f"LIGGGHTS 3.8.0 reads the prefactor from rollingStiffness (coeffRollingStiffness "
            f"is the peratomtypepair kR2kcMax of rolling_friction luding). epsd3 uses "
            f"{exact_text(doc.values[0])} as the prefactor.",
            "rename the property: "
            + doc.fix_line(doc.fix_id or free_fix_id(taken), LIGGGHTS_ROLLING_STIFFNESS),
            name=DOCUMENTED_ROLLING_STIFFNESS, fix_id=doc.fix_id, line=doc.line,
            liggghts_refuses=True, epsd3_refuses=False, model="epsd3",
        )]
    failed = lookup_issue(req, tables, taken, ntypes, "epsd3")
    if failed is not None:
        return [failed]
    assert k is not None
    if doc is not None and doc.values[0] != k.values[0]:
        return [PropertyIssue(
            f"{k.label} rollingStiffness = {exact_text(k.values[0])} and {doc.label} "
            f"coeffRollingStiffness = {exact_text(doc.values[0])} differ: LIGGGHTS 3.8.0 epsd3 "
            f"uses rollingStiffness and ignores coeffRollingStiffness.",
            "delete the coeffRollingStiffness line (or make both equal)",
            name=DOCUMENTED_ROLLING_STIFFNESS, fix_id=doc.fix_id, line=doc.line,
            liggghts_refuses=False, epsd3_refuses=True, model="epsd3",
        )]
    return []


def lookup_issue(
    req: Requirement, tables: Mapping[str, Property], taken: set[str], ntypes: int,
    model: str | None = None,
) -> PropertyIssue | None:
    """What LIGGGHTS' lookup of ``req`` stops on: no such table, or one of another layout.

    Parameters
    ----------
    req : Requirement
        What is looked up, and by whom.
    tables : mapping of str to Property
        The tables by name (a ``coeffRollingStiffness`` among them is named when
        ``rollingStiffness`` is missing).
    taken : set of str
        Fix ids in use; the id of a suggested ``fix mN`` line is added to it.
    ntypes : int
        Number of atom types, for the suggested line.
    model : str, optional
        Keyword of the requesting contact model.

    Returns
    -------
    PropertyIssue or None
        A missing table (``missing`` set, with the ``fix`` line to add) or a wrong style
        (with the corrected line); None when the lookup succeeds.
    """
    prop = tables.get(req.name)
    if prop is None:
        return _missing(req, tables, taken, ntypes, model)
    if prop.layout != LAYOUT[req.style]:
        return _wrong_style(prop, req, ntypes, model)
    return None


def _missing(
    req: Requirement, tables: Mapping[str, Property], taken: set[str], ntypes: int,
    model: str | None,
) -> PropertyIssue:
    """A missing property; the suggested ``fix mN`` id is added to ``taken``."""
    note = ""
    doc = tables.get(DOCUMENTED_ROLLING_STIFFNESS)
    if req.name == LIGGGHTS_ROLLING_STIFFNESS and doc is not None:
        note = (f" ({doc.label} defines coeffRollingStiffness {doc.style}, the kR2kcMax "
                f"of rolling_friction luding, which epsd3 does not read.)")
    fix_id = free_fix_id(taken)
    taken.add(fix_id)
    return PropertyIssue(
        f"Could not locate a fix/property storing value(s) for {req.name} as requested by "
        f"{req.caller}.{note}",
        "add: " + suggest_line(fix_id, req.name, req.style, ntypes),
        name=req.name, missing=True, model=model,
    )


def _wrong_style(
    prop: Property, req: Requirement, ntypes: int, model: str | None
) -> PropertyIssue:
    return PropertyIssue(
        f"{prop.label}: {req.style} style required for fix property/global variable "
        f"{req.name} for usage with {req.caller} (it has style {prop.style}).",
        suggest_line(prop.fix_id or "ID", req.name, req.style, ntypes, prop),
        name=req.name, fix_id=prop.fix_id, line=prop.line, model=model,
    )


def _length_issue(
    prop: Property, req: Requirement, n: int, ntypes: int, model: str
) -> PropertyIssue | None:
    """``check_fix`` length test, then the first out-of-bounds access (spec 9.1).

    peratomtype/peratomtypepair are left to :func:`count_issues` (exactly ``ntypes``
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
        f"{prop.label}: {msg} ({req.name} has {have}; atom types 1..{n} are used).",
        suggest_line(prop.fix_id or "ID", req.name, prop.style, ntypes, prop),
        name=req.name, fix_id=prop.fix_id, line=prop.line, model=model,
    )


def _sanity(
    prop: Property, req: Requirement, n: int, model: str, units: str, waived: Collection[str]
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
        if rule.units not in (None, units) or rule.waiver in waived:
            continue
        bad = np.argwhere(rule.bad(table))
        if not bad.size:
            continue
        if table.ndim == 2:
            if prop.style == "peratomtypepair":  # symmetric: name each pair once
                bad = bad[bad[:, 0] <= bad[:, 1]]
            where = "of type pair " + ", ".join(
                f"{_pair_label(a, b)} = {exact_text(table[a, b])}" for a, b in bad
            )
        elif prop.layout == "vector":
            where = "of type " + ", ".join(f"{t + 1} = {exact_text(table[t])}" for (t,) in bad)
        else:
            where = f"= {exact_text(table[0])}"
        out.append(PropertyIssue(
            f"{rule.message}: {prop.name} {where}{prop.origin}.",
            rule.remedy,
            name=prop.name, fix_id=prop.fix_id, line=prop.line, model=model,
        ))
    return out
