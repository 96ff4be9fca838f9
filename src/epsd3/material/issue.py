"""What a property check found, and how it is reported: :class:`PropertyIssue`.

The checks of :mod:`epsd3.material.checks` return lists of issues without raising;
:class:`~epsd3.material.properties.PropertyRegistry` and ``epsd3 check`` decide what to do
with them. :func:`raise_or_warn` is what the raising methods
(:meth:`~epsd3.material.properties.PropertyRegistry.set`,
:meth:`~epsd3.material.properties.PropertyRegistry.require`) do: raise the first issue epsd3
refuses, or warn about each of the others.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass

from epsd3.errors import LiggghtsCompatibilityWarning, MissingPropertyError, PropertyError

__all__ = ["PropertyIssue", "raise_or_warn"]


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
        epsd3 cannot use the registry as it is
        (:meth:`~epsd3.material.properties.PropertyRegistry.set` and
        :meth:`~epsd3.material.properties.PropertyRegistry.require` raise); otherwise they
        emit a :class:`~epsd3.errors.LiggghtsCompatibilityWarning`.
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


def raise_or_warn(issues: Sequence[PropertyIssue]) -> None:
    """Raise the first issue epsd3 refuses; warn about the others.

    Call it directly from the public method that reports the issues: the warnings name that
    method's caller (``stacklevel=3``).

    Raises
    ------
    PropertyError
        The first issue with ``epsd3_refuses`` (:class:`~epsd3.errors.MissingPropertyError`
        for a missing property), saying how many more there are.

    Warns
    -----
    LiggghtsCompatibilityWarning
        For each issue when none is refused.
    """
    fatal = [i for i in issues if i.epsd3_refuses]
    if fatal:
        err = fatal[0].error()
        if len(fatal) > 1:
            err.args = (f"{err.args[0]}\n  ({len(fatal) - 1} more problem(s); see issues())",)
        raise err
    for i in issues:
        warnings.warn(f"{i.message} Fix: {i.remedy}", LiggghtsCompatibilityWarning, stacklevel=3)
