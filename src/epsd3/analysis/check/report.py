"""The result of ``epsd3 check``: its problems, the tables per type pair, the verdict as text.

:class:`CheckReport` is what :func:`epsd3.analysis.check.check_script` returns: every
:class:`Problem` with its line and remedy, the contact models in use (:class:`ContactUse`), the
resolved tables per type pair (:class:`PairTables`), one of the :data:`VERDICTS` and, for a
script LIGGGHTS would run, the time-step advice. :meth:`CheckReport.render` is the text report
of the command line.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from epsd3.errors import Epsd3Error, ParseError
from epsd3.liggghts.deck import ContactModel, WallGran
from epsd3.material.properties import PropertyRegistry

if TYPE_CHECKING:
    from epsd3.dem.timestep_advice import TimestepAdvice

__all__ = ["VERDICTS", "CheckReport", "ContactUse", "PairTables", "Problem", "bare_message",
           "refusal"]

#: The three verdicts of :func:`~epsd3.analysis.check.check_script`.
VERDICTS = ("accept", "refuse", "cannot tell")


@dataclass(frozen=True)
class Problem:
    """One finding of :func:`~epsd3.analysis.check.check_script`.

    Attributes
    ----------
    severity : str
        ``"error"``: LIGGGHTS 3.8.0 or epsd3 refuses the script; ``"warning"``: both accept
        it, but something deserves attention or could not be checked.
    line : int or None
        1-based script line.
    message : str
        LIGGGHTS' own text first where it has one.
    remedy : str
        What to change, often the exact line to write.
    path : str or None
        The script.
    liggghts_refuses : bool
        LIGGGHTS 3.8.0 stops with ``ERROR:`` for this.
    """

    severity: str
    line: int | None
    message: str
    remedy: str = ""
    path: str | None = None
    liggghts_refuses: bool = False

    def render(self) -> str:
        """``file:line: severity: message`` and the remedy on an indented line."""
        where = f"{self.path or '<script>'}:" + (f"{self.line}:" if self.line else "")
        tag = " [LIGGGHTS 3.8.0 stops with ERROR]" if self.liggghts_refuses else ""
        out = f"{where} {self.severity}: {self.message}{tag}"
        return out + (f"\n    remedy: {self.remedy}" if self.remedy else "")


class ContactUse(NamedTuple):
    """Where a contact model is used: ``pair_style gran`` or a ``fix wall/gran``."""

    source: str
    line: int
    model: ContactModel
    wall: WallGran | None = None


@dataclass(frozen=True)
class PairTables:
    """Per-type-pair values for types 1..ntypes (None where a table cannot be built).

    Attributes
    ----------
    ntypes : int
    rmu, eta_r, mu, e : numpy.ndarray or None
        coefficientRollingFriction, coefficientRollingViscousDamping, coefficientFriction,
        coefficientRestitution, shape (ntypes, ntypes), ``[a - 1, b - 1]`` for pair (a, b).
    youngs_eff, shear_eff : numpy.ndarray or None
        Y* and G* (Pa in SI units).
    beta : numpy.ndarray or None
        ``ln e / sqrt(ln^2 e + pi^2)``.
    k_fac : float or None
        The epsd3 stiffness prefactor.
    k_fac_name : str or None
        The property it was read from (``rollingStiffness`` for LIGGGHTS 3.8.0).
    """

    ntypes: int
    rmu: np.ndarray | None = None
    eta_r: np.ndarray | None = None
    mu: np.ndarray | None = None
    e: np.ndarray | None = None
    youngs_eff: np.ndarray | None = None
    shear_eff: np.ndarray | None = None
    beta: np.ndarray | None = None
    k_fac: float | None = None
    k_fac_name: str | None = None

    _COLUMNS = ("rmu", "eta_r", "mu", "e", "youngs_eff", "shear_eff", "beta")

    #: Most type-pair rows :meth:`render` prints.
    MAX_ROWS = 100

    @classmethod
    def from_registry(cls, reg: PropertyRegistry) -> PairTables:
        """Every table that can be built for types 1..ntypes of ``reg`` (None for the others)."""

        def get(fn: Callable[..., np.ndarray], *args: str) -> np.ndarray | None:
            try:
                return fn(*args)
            except Epsd3Error:
                return None

        k_name = reg.rolling_stiffness_name
        return cls(
            reg.ntypes,
            rmu=get(reg.pair_table, "coefficientRollingFriction"),
            eta_r=get(reg.pair_table, "coefficientRollingViscousDamping"),
            mu=get(reg.pair_table, "coefficientFriction"),
            e=get(reg.pair_table, "coefficientRestitution"),
            youngs_eff=get(reg.youngs_effective),
            shear_eff=get(reg.shear_effective),
            beta=get(reg.beta),
            k_fac=reg.scalar(k_name) if k_name else None,
            k_fac_name=k_name,
        )

    def pairs(self, limit: int | None = None) -> list[tuple[int, int]]:
        """Type pairs (a, b), a <= b, plus (b, a) where some table is not symmetric.

        ``limit`` keeps the first ``limit`` of them (the count is :meth:`n_pairs`).
        """
        n = self.ntypes
        stop = n * (n + 1) // 2 if limit is None else limit
        out = list(itertools.islice(
            ((a, b) for a in range(1, n + 1) for b in range(a, n + 1)), stop))
        if limit is None or len(out) < limit:
            a, b = np.nonzero(self._asymmetric())
            out += list(zip((b + 1).tolist(), (a + 1).tolist(), strict=True))
        return out[:limit]

    def n_pairs(self) -> int:
        """How many rows :meth:`pairs` has."""
        return self.ntypes * (self.ntypes + 1) // 2 + int(self._asymmetric().sum())

    def _asymmetric(self) -> np.ndarray:
        asym = np.zeros((self.ntypes, self.ntypes), bool)
        for t in self._tables():
            if t is not None:
                asym |= np.triu(t != t.T, 1)
        return asym

    def _tables(self) -> list[np.ndarray | None]:
        return [getattr(self, c) for c in self._COLUMNS]

    def render(self, units: str) -> str:
        """The tables as aligned text, one row per type pair (at most :attr:`MAX_ROWS`)."""
        modulus = {"si": " [Pa]", "cgs": " [Ba]"}.get(units, "")
        heads = ["pair", "rmu", "eta_r", "mu", "e", f"Y*{modulus}", f"G*{modulus}", "beta"]
        rows = [heads]
        total = self.n_pairs()
        for a, b in self.pairs(self.MAX_ROWS):
            rows.append([f"{a}-{b}"] + [
                "-" if t is None else f"{t[a - 1, b - 1]:.6g}" for t in self._tables()
            ])
        widths = [max(len(r[k]) for r in rows) for k in range(len(heads))]
        lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip()
                 for r in rows]
        if total > self.MAX_ROWS:
            lines.append(f"... and {total - self.MAX_ROWS} more type pairs (use the "
                         "Python API, CheckReport.tables, for all of them)")
        k = "-" if self.k_fac is None else f"{self.k_fac:.6g} (from {self.k_fac_name})"
        return "\n".join([f"epsd3 stiffness prefactor k_fac: {k}", *lines])


@dataclass(frozen=True)
class CheckReport:
    """Result of :func:`~epsd3.analysis.check.check_script`.

    Attributes
    ----------
    path : str or None
    problems : tuple of Problem
        All findings, in line order.
    units : str
    ntypes : int or None
        The ``create_box`` count.
    types_used : tuple of int
        Atom types of atoms and walls at the last run (empty if unknown).
    contacts : tuple of ContactUse
        ``pair_style gran`` and the ``fix wall/gran`` at the end of the script.
    tables : PairTables or None
        The resolved tables (at the end of the script).
    registry : PropertyRegistry or None
        The ``fix property/global`` tables at the end of the script.
    timestep : TimestepAdvice or None
        The time-step advice for the scene at the first ``run``
        (:func:`~epsd3.analysis.check.check_script` only).
    timestep_note : str
        Why there is no advice, when there is none.
    verdict : {"accept", "refuse", "cannot tell"}
        Whether LIGGGHTS 3.8.0 would run the script (see :mod:`epsd3.analysis.check`).
    cannot_tell : tuple of str
        ``file:line: what`` for each command whose effect epsd3 does not follow (empty
        unless the verdict is "cannot tell" or a refusal came first).
    """

    path: str | None
    problems: tuple[Problem, ...]
    units: str = "lj"
    ntypes: int | None = None
    types_used: tuple[int, ...] = ()
    contacts: tuple[ContactUse, ...] = ()
    tables: PairTables | None = None
    registry: PropertyRegistry | None = field(default=None, compare=False)
    timestep: TimestepAdvice | None = field(default=None, compare=False)
    timestep_note: str = ""
    verdict: str = "accept"
    cannot_tell: tuple[str, ...] = ()

    @property
    def refused(self) -> bool:
        """True when LIGGGHTS 3.8.0 would stop with an ERROR on this script (for certain)."""
        return self.verdict == "refuse"

    @property
    def errors(self) -> tuple[Problem, ...]:
        """The problems of severity ``"error"``."""
        return tuple(p for p in self.problems if p.severity == "error")

    @property
    def warnings(self) -> tuple[Problem, ...]:
        """The problems of severity ``"warning"``."""
        return tuple(p for p in self.problems if p.severity == "warning")

    def render(self) -> str:
        """A readable report: verdict, setup, tables per type pair, problems."""
        name = self.path or "<script>"
        if self.verdict == "refuse":
            verdict = "LIGGGHTS 3.8.0 would REFUSE this script."
        elif self.verdict == "cannot tell":
            verdict = ("CANNOT TELL whether LIGGGHTS 3.8.0 would accept this script: epsd3 "
                       "does not follow " + ("this command:" if len(self.cannot_tell) == 1
                                             else f"these {len(self.cannot_tell)} commands:"))
            verdict = "\n".join([verdict, *_grouped(self.cannot_tell)])
        elif self.errors:
            verdict = "LIGGGHTS 3.8.0 would accept this script, but epsd3 cannot use it as is."
        else:
            verdict = "LIGGGHTS 3.8.0 would accept this script."
        used = ", ".join(map(str, self.types_used)) or "unknown"
        out = [f"epsd3 check: {name}", verdict,
               f"units {self.units}; create_box {self.ntypes or '?'}; atom types used: {used}"]
        out += [f"{c.source} {c.model.describe()} (line {c.line})" for c in self.contacts]
        if self.tables is not None:
            out += ["", self.tables.render(self.units)]
        counts = f"{len(self.errors)} error(s), {len(self.warnings)} warning(s)"
        out += ["", f"Problems: {counts}" if self.problems else "Problems: none"]
        out += [p.render() for p in self.problems]
        if self.timestep is not None:
            out += ["", "Timestep: the scene at its first run as `epsd3 run` builds it (velocities "
                    "and overlaps as the script sets them before that run)",
                    self.timestep.render().rstrip("\n")]
        elif self.timestep_note:
            out += ["", f"Timestep advice: not available ({self.timestep_note})"]
        return "\n".join(out) + "\n"


def _grouped(reasons: tuple[str, ...]) -> list[str]:
    """``file:line: what`` reasons, one line per ``what`` with its lines (``file:3,7,9``)."""
    groups: dict[tuple[str, str], list[str]] = {}
    for reason in reasons:
        head, sep, what = reason.partition(": ")
        file, _, line = head.rpartition(":")
        if not sep or not line.isdigit():
            file, line, what = "", "", reason
        groups.setdefault((file, what), []).append(line)
    out = []
    for (file, what), lines in groups.items():
        where = f"{file}:{','.join(lines)}: " if file else ""
        out.append(f"  {where}{what}")
    return out


def refusal(exc: ParseError, path: str | None) -> Problem:
    """A certain refusal as a :class:`Problem` (LIGGGHTS' message, the script line).

    Parameters
    ----------
    exc : ParseError
        What LIGGGHTS stops with, raised by the grammar or the dry run.
    path : str or None
        The script, where ``exc`` names none.
    """
    text = str(exc.args[0]) if exc.args else str(exc)
    message = bare_message(exc) if exc.line is not None else text
    return Problem("error", exc.line, message, "", exc.path or path, True)


def bare_message(err: ParseError) -> str:
    """The message of a ParseError without the ``path:line:`` and echoed text around it.

    Parameters
    ----------
    err : ParseError
        An error that may carry the script's path, line and text.
    """
    text = str(err.args[0]).removeprefix(f"{err.path or '<string>'}:{err.line}: ")
    return text.removesuffix(f"\n    {err.text.strip()}") if err.text else text
