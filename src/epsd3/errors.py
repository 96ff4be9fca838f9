"""Exceptions and warnings raised by epsd3.

Every error names the offending property, type pair, argument or script line
and says how to fix it.
"""

from __future__ import annotations

__all__ = [
    "Epsd3Error",
    "InputError",
    "LiggghtsCompatibilityWarning",
    "MissingPropertyError",
    "ParseError",
    "PropertyError",
]


class Epsd3Error(Exception):
    """Base class of every exception raised on purpose by epsd3."""


class InputError(Epsd3Error, ValueError):
    """An argument of a public function has the wrong shape, dtype or value.

    The message names the argument (in backticks) and the expected form.
    """


class PropertyError(Epsd3Error, ValueError):
    """A ``fix property/global`` table is malformed or fails a LIGGGHTS check.

    Parameters
    ----------
    message : str
        Text close to LIGGGHTS' own, followed by the remedy.
    name : str, optional
        The LIGGGHTS property name (e.g. ``"coefficientFriction"``).
    fix_id : str, optional
        The id of the ``fix property/global`` that defines it.
    line : int, optional
        Line number in the input script, when it came from one.
    """

    def __init__(
        self,
        message: str,
        *,
        name: str | None = None,
        fix_id: str | None = None,
        line: int | None = None,
    ) -> None:
        super().__init__(message)
        self.name = name
        self.fix_id = fix_id
        self.line = line


class MissingPropertyError(PropertyError, KeyError):
    """A model needs a property that no ``fix property/global`` defines.

    The message contains the exact ``fix ... property/global ...`` line to add.
    """

    def __str__(self) -> str:  # KeyError would otherwise quote the message
        return str(self.args[0]) if self.args else ""


class ParseError(Epsd3Error, ValueError):
    """An input-script line cannot be understood.

    Parameters
    ----------
    message : str
        What is wrong and how to fix it.
    path : str, optional
        The script's file name.
    line : int, optional
        1-based line number.
    text : str, optional
        The offending line as written.
    """

    def __init__(
        self,
        message: str,
        *,
        path: str | None = None,
        line: int | None = None,
        text: str | None = None,
    ) -> None:
        where = f"{path or '<string>'}:{line}: " if line is not None else ""
        shown = f"\n    {text.strip()}" if text else ""
        super().__init__(f"{where}{message}{shown}")
        self.path = path
        self.line = line
        self.text = text


class LiggghtsCompatibilityWarning(UserWarning):
    """epsd3 accepts something that LIGGGHTS 3.8.0 would refuse or read differently."""
