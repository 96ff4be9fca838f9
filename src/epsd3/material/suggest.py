"""The ``fix ... property/global`` line a check suggests for a missing or wrong table.

A remedy of :class:`~epsd3.material.checks.PropertyIssue` is usually the whole line to write:
the values the table already has where they fit, ``<vA_B>`` placeholders elsewhere, and a
fix id the script does not use yet (``m1``, ``m2``, ...).
"""

from __future__ import annotations

from collections.abc import Collection

from epsd3.material.table import LAYOUT, Property, exact_text

__all__ = ["SUGGEST_MAX_VALUES", "free_fix_id", "suggest_line"]

#: Most values a suggested ``fix`` line spells out; a longer table is described instead.
SUGGEST_MAX_VALUES = 100


def _placeholder_values(style: str, n: int, source: Property | None) -> list[str]:
    """Values for a suggested ``fix`` line of ``style`` for ``n`` atom types.

    Keeps what ``source`` already gives where it fits and writes ``<vA_B>`` placeholders
    (the same placeholder at (A, B) and (B, A)) elsewhere.
    """
    layout = LAYOUT[style]
    if source is not None and source.layout == "scalar":
        count = {"scalar": 1, "vector": n, "matrix": n * n}[layout]
        return [exact_text(source.values[0])] * count
    if layout == "scalar":
        return [exact_text(source.values[0])] if source is not None and len(source.values) else [
            "<value>"
        ]
    if layout == "vector":
        have = source.values if source is not None and source.layout == "vector" else ()
        return [exact_text(have[t]) if t < len(have) else f"<v{t + 1}>" for t in range(n)]
    out = []
    for a in range(n):
        for b in range(n):
            if (
                source is not None
                and source.layout == "matrix"
                and a < (source.n_rows or 0)
                and b < (source.n_cols or 0)
            ):
                out.append(exact_text(source.values[a * source.n_cols + b]))
            else:
                lo, hi = min(a, b) + 1, max(a, b) + 1
                out.append(f"<v{lo}_{hi}>")
    return out


def suggest_line(
    fix_id: str, name: str, style: str, n: int, source: Property | None = None
) -> str:
    """The ``fix`` line that defines ``name`` with ``style`` for ``n`` atom types.

    Parameters
    ----------
    fix_id : str
        Id to write.
    name : str
        LIGGGHTS property name.
    style : str
        Canonical style of the line (``"scalar"``, ``"peratomtype"``, ...).
    n : int
        Number of atom types (``create_box N``).
    source : Property, optional
        The table as it is; its values are kept where they fit.

    Returns
    -------
    str
        One line. Past :data:`SUGGEST_MAX_VALUES` values (a matrix of 11 types or more) the
        values are described, not written, so that the advice costs nothing for thousands of
        types.
    """
    head = f"fix {fix_id} all property/global {name} {style}"
    if LAYOUT[style] == "matrix":
        head += f" {n}"
    count = {"scalar": 1, "vector": n, "matrix": n * n}[LAYOUT[style]]
    if count > SUGGEST_MAX_VALUES:
        shape = f"{n}x{n}, row by row" if LAYOUT[style] == "matrix" else "one per type"
        return f"{head} <{count} values: {shape}>"
    return " ".join([head, *_placeholder_values(style, n, source)])


def free_fix_id(taken: Collection[str]) -> str:
    """The first of ``m1``, ``m2``, ... that is not in ``taken``.

    Parameters
    ----------
    taken : collection of str
        Fix ids already in use.

    Returns
    -------
    str
    """
    k = 1
    while f"m{k}" in taken:
        k += 1
    return f"m{k}"
