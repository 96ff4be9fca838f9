"""``epsd3 check FILE``: would LIGGGHTS 3.8.0 accept this script, and with which tables?

:func:`check_script` gives one of three verdicts and never a false one:

``"accept"``
    Every command was followed and judged, and LIGGGHTS 3.8.0 runs the script: each
    command's words (:mod:`epsd3.liggghts.grammar`, modelled on LIGGGHTS' parsers), the state it
    needs (IDs, box, groups, regions, variables: the dry run of
    :class:`~epsd3.liggghts.script.ScriptRunner`) and the run-init checks of every ``run``.
``"refuse"``
    LIGGGHTS 3.8.0 stops with ``ERROR`` for certain; the report names the line and gives
    LIGGGHTS' message and a remedy.
``"cannot tell"``
    Some command's effect is not followed by epsd3 (a style or keyword outside what it
    models, a value that needs the run's state, a shell command...); the report names each.

The script is read by the same front end as ``epsd3 run`` (:mod:`epsd3.liggghts.frontend`:
``$`` substitution, ``$(expr)``, loops, ``include``, ``if``). The property side
(``fix ... property/global`` against the contact models in use, ``pair_coeff``, atom types,
walls) is followed by a checker that collects every problem instead of stopping at the
first one as LIGGGHTS does, with the resolved tables per type pair.
"""

from __future__ import annotations

import io
import itertools
import os
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from epsd3.errors import CannotTell, Epsd3Error, LiggghtsRefusal, ParseError, UnsupportedError
from epsd3.lexer import MAX_ATOM_TYPES, Command, decode_script, read_script_bytes, type_bounds
from epsd3.liggghts import grammar
from epsd3.liggghts.deck import ContactModel, WallGran, parse_pair_style, parse_wall_gran
from epsd3.liggghts.frontend import Frontend
from epsd3.liggghts.script import ScriptRunner
from epsd3.material.issue import PropertyIssue
from epsd3.material.liggghts_text import parse_property_fix
from epsd3.material.properties import UNIT_STYLES, PropertyRegistry
from epsd3.material.requirements import model_spec

if TYPE_CHECKING:
    from epsd3.dem.stability import TimestepAdvice

__all__ = ["VERDICTS", "CheckReport", "ContactUse", "PairTables", "Problem", "check_script",
           "check_text"]

#: The three verdicts of :func:`check_script`.
VERDICTS = ("accept", "refuse", "cannot tell")

#: Settings whose effect epsd3 reproduces; any other non-default setting is reported.
_SUPPORTED_SETTINGS = frozenset({"torsionTorque", "limitForce", "tangential_damping",
                                 "ktToKnUser"})


@dataclass(frozen=True)
class Problem:
    """One finding of :func:`check_script`.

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
    """Result of :func:`check_script`.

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
        The time-step advice for the scene at the first ``run`` (:func:`check_script` only).
    timestep_note : str
        Why there is no advice, when there is none.
    verdict : {"accept", "refuse", "cannot tell"}
        Whether LIGGGHTS 3.8.0 would run the script (see the module notes).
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


def check_script(path: str | os.PathLike[str]) -> CheckReport:
    """Check a LIGGGHTS input script against LIGGGHTS 3.8.0's rules.

    Parameters
    ----------
    path : str or path-like
        The input script.

    Returns
    -------
    CheckReport
        ``.refused`` tells whether LIGGGHTS 3.8.0 would stop with an ERROR;
        ``.problems`` lists every finding with line and remedy; ``.timestep`` is the
        time-step advice for the scene at the first run
        (:func:`epsd3.analysis.advice.advise_script`) when ``epsd3 run`` can build it;
        ``.render()`` is the text report.
    """
    text = decode_script(read_script_bytes(path))
    report = check_text(text, path=os.fspath(path), folder=Path(path).parent)
    if report.refused:
        return replace(report, timestep_note="LIGGGHTS would refuse the script")
    from epsd3.analysis.advice import advise_script

    try:
        return replace(report, timestep=advise_script(path))
    except (Epsd3Error, OSError) as err:
        text = _bare(err) if isinstance(err, ParseError) else str(err)
        return replace(report, timestep_note=text.splitlines()[0] if text else type(err).__name__)


def check_text(text: str, *, path: str | None = None,
               folder: str | os.PathLike[str] | None = None) -> CheckReport:
    """Like :func:`check_script`, for script text.

    Parameters
    ----------
    text : str
        The script.
    path : str, optional
        Names the script in messages.
    folder : path-like, optional
        Where LIGGGHTS would run: ``include``, ``jump`` and ``read_data`` files are found
        here (default: the current folder).
    """
    return _Session(path, Path(folder) if folder is not None else Path(".")).check(text)


class _Session:
    """The backend of the front end for ``epsd3 check``: judge every command three ways.

    Each command goes to :func:`epsd3.liggghts.grammar.check_syntax` (its words), to the property
    checker :class:`_Checker` and, while it can follow the script, to a dry-run
    :class:`~epsd3.liggghts.script.ScriptRunner` (the state: IDs, box, groups, run setup).
    """

    def __init__(self, path: str | None, folder: Path) -> None:
        self.path = path
        self.checker = _Checker(path, folder)
        self.runner = ScriptRunner(folder, name=path, log=io.StringIO(), dry_run=True)
        self.runner.last_good = None  # a run it steps keeps its guard's state in memory
        self.variables = self.runner.variables
        self.frontend = Frontend(self, folder=folder)
        self.following = True  # the dry run still knows LIGGGHTS' state exactly
        self.unknown: dict[str, None] = {}  # cannot-tell reasons, in order, once each
        self.refusals: list[Problem] = []  # from the words of a command, or the front end
        self.state_refusal: Problem | None = None  # the dry run's first refusal

    @property
    def context(self) -> ScriptRunner:
        """Formulas see the dry run's state (stale after a run: CannotTell)."""
        return self.runner

    def check(self, text: str) -> CheckReport:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # timestep advice etc.: LIGGGHTS stops on none
            try:
                self.frontend.run_text(text, name=self.path or "<script>")
            except CannotTell as exc:
                self._cannot(str(exc))
            except UnsupportedError as exc:
                self._cannot(_where(exc))
            except ParseError as exc:
                self._refuse(exc)
        report = self.checker.finish()
        for reason in self.checker.unknown:
            self._cannot(reason)
        problems = list(report.problems)
        lines = {p.line for p in problems if p.liggghts_refuses}
        problems += [p for p in self.refusals if p.line not in lines]
        if not any(p.liggghts_refuses for p in problems) and self.state_refusal is not None:
            problems.append(self.state_refusal)  # the checker's own texts come first
        problems.sort(key=lambda p: (p.line or 0, p.severity))
        refused = any(p.liggghts_refuses for p in problems)
        verdict = "refuse" if refused else "cannot tell" if self.unknown else "accept"
        return replace(report, problems=tuple(problems), verdict=verdict,
                       cannot_tell=tuple(self.unknown))

    # ------------------------------------------------------------------ backend
    def command(self, cmd: Command) -> None:
        """Judge one command (the front end's call)."""
        judged: bool | str = True
        try:
            judged = grammar.check_syntax(cmd, self.runner.dimension,
                                          atom_style=self.runner.atom_style)
            if judged is False or (judged == grammar.STATE and not self.following):
                self._cannot(f"{_at(cmd)}: the arguments of `{_head(cmd)}` are not "
                             "modelled by epsd3" + (" without the dry run's state"
                                                    if judged else ""))
        except LiggghtsRefusal as exc:
            self._refuse(exc)  # the checker still follows it: its own message comes first
        self.checker.handle(cmd)
        if not self.following:
            return
        try:
            self.runner.command(cmd)
            if cmd.name == "read_data":
                self.checker.types_read(set(self.runner.p.type.tolist()))
        except CannotTell as exc:
            self.following = False
            self._cannot(f"{_at(cmd)}: {exc}")
        except UnsupportedError as exc:
            self.following = False
            self._cannot(_where(exc))
        except ParseError as exc:
            self.following = False
            if judged:
                self.state_refusal = _problem(exc, self.path)
            else:  # the runner's reading of words the grammar does not model: not certain
                self._cannot(_where(exc))
        except Exception as exc:  # a bug of epsd3 must not become a verdict
            self.following = False
            self._cannot(f"{_at(cmd)}: epsd3 failed to follow `{_head(cmd)}` "
                         f"({type(exc).__name__}: {exc}); please report this")

    def make_folders(self, cmd: Command, names: tuple[str, ...]) -> None:
        """``shell mkdir``: the dry run remembers the folders (nothing is made)."""
        self.runner.make_folders(cmd, names)

    def clear(self, cmd: Command) -> None:
        """``clear``: the checker's state would start again; not followed."""
        raise CannotTell(f"{_at(cmd)}: clear starts a new simulation, which epsd3 check does "
                         "not follow")

    # ------------------------------------------------------------------ verdict parts
    def _refuse(self, exc: ParseError) -> None:
        self.refusals.append(_problem(exc, self.path))
        self.following = False

    def _cannot(self, reason: str) -> None:
        self.unknown.setdefault(reason.splitlines()[0], None)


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


def _problem(exc: ParseError, path: str | None) -> Problem:
    """A certain refusal as a :class:`Problem` (LIGGGHTS' message, the script line)."""
    text = str(exc.args[0]) if exc.args else str(exc)
    message = _bare(exc) if exc.line is not None else text
    return Problem("error", exc.line, message, "", exc.path or path, True)


def _at(cmd: Command) -> str:
    return f"{cmd.path or '<script>'}:{cmd.line}"


def _head(cmd: Command) -> str:
    """The command and its style word, e.g. ``fix insert/pack``."""
    if cmd.name in ("fix", "compute", "dump") and len(cmd.args) >= 3:
        return f"{cmd.name} {cmd.args[2]}"
    if cmd.name in ("region", "pair_style", "atom_style") and cmd.args:
        k = 1 if cmd.name == "region" and len(cmd.args) > 1 else 0
        return f"{cmd.name} {cmd.args[k]}"
    return cmd.name


def _where(exc: ParseError) -> str:
    """``file:line: message`` of an error, on one line."""
    where = f"{exc.path or '<script>'}:{exc.line}: " if exc.line is not None else ""
    return where + (_bare(exc) if exc.line is not None else str(exc)).splitlines()[0]


class _Checker:
    """Follows the relevant commands of one script, collecting problems."""

    def __init__(self, path: str | None, folder: Path | None = None) -> None:
        self.path = path
        self.folder = folder if folder is not None else Path(".")
        self.problems: dict[tuple[int | None, str], Problem] = {}
        self.units = "lj"
        self.units_given = False
        self.registry: PropertyRegistry | None = None
        self.soft = self.hard = False
        self.fixes: dict[str, str] = {}  # fix id -> style
        self.pair: ContactUse | None = None
        self.coeffs = np.zeros((0, 0), bool)  # [i-1, j-1]: pair_coeff set for i <= j
        self.walls: dict[str, ContactUse] = {}
        self.mesh_types: dict[str, int] = {}
        self.atom_types: set[int] = set()
        self.types_unknown: str | None = None
        self.unknown: dict[str, None] = {}  # what this checker could not follow, in order
        self.unchecked: set[str] = set()  # properties with $ variables or a refused fix
        self.ran = False
        self.sort_binning = True  # atom_modify sort: bins sized from the neighbor cutoff
        self.handlers: dict[str, Callable[[Command], None]] = {
            "units": self._units, "create_box": self._create_box,
            "soft_particles": self._particles_flag, "hard_particles": self._particles_flag,
            "fix": self._fix, "unfix": self._unfix, "pair_style": self._pair_style,
            "pair_coeff": self._pair_coeff, "create_atoms": self._create_atoms,
            "set": self._set, "run": self._run, "atom_modify": self._atom_modify,
            "read_data": self._read_data, "processors": self._processors,
        }

    # ------------------------------------------------------------------ reporting
    def report(self, severity: str, line: int | None, message: str, remedy: str = "",
               liggghts_refuses: bool = False) -> None:
        key = (line, message)
        if key not in self.problems:
            self.problems[key] = Problem(severity, line, message, remedy, self.path,
                                         liggghts_refuses)

    def refuse(self, cmd: Command, message: str, remedy: str = "") -> None:
        """An error LIGGGHTS 3.8.0 stops on."""
        self.report("error", cmd.line, message, remedy, True)

    def warn(self, line: int | None, message: str, remedy: str = "") -> None:
        self.report("warning", line, message, remedy)

    def issue(self, issue: PropertyIssue, line: int | None, at_run: bool = True) -> None:
        self.report(issue.severity, issue.line or line, issue.message, issue.remedy,
                    issue.liggghts_refuses and at_run)

    # ------------------------------------------------------------------ main loop
    def handle(self, cmd: Command) -> None:
        """Follow one substituted command (those without a handler change nothing here)."""
        handler = self.handlers.get(cmd.name)
        if handler is None:
            return
        try:
            handler(cmd)
        except ParseError as err:
            self.report("error", cmd.line, _bare(err), "", True)

    def finish(self) -> CheckReport:
        """The report after the last command."""
        if not self.ran and self.registry is not None:
            self.warn(None, "the script has no run command, so LIGGGHTS would not check the "
                      "properties; they were checked as if a run followed the last line")
            self._run_init(None, at_run=False)
        return self._result()

    # ------------------------------------------------------------------ commands
    def _units(self, cmd: Command) -> None:
        if self.registry is not None:
            self.refuse(cmd, "Units command after simulation box is defined",
                        "move `units` before create_box")
        elif not cmd.args or cmd.args[0] not in UNIT_STYLES:
            self.refuse(cmd, "Illegal units command", f"use one of {', '.join(UNIT_STYLES)}")
        else:
            self.units, self.units_given = cmd.args[0], True

    def _create_box(self, cmd: Command) -> None:
        if self.registry is not None:
            self.refuse(cmd, "Cannot create_box after simulation box is defined")
            return
        n = cmd.to_int(cmd.args[0]) if cmd.args else 0
        if n < 1:
            self.refuse(cmd, "Illegal create_box command", "create_box N region-ID, N >= 1")
            return
        if n > MAX_ATOM_TYPES:
            raise CannotTell(f"{cmd.path or '<script>'}:{cmd.line}: {n} atom types: epsd3 "
                             f"follows at most {MAX_ATOM_TYPES}")
        self.registry = PropertyRegistry(n, self.units, self.soft, self.hard)
        if not self.units_given:
            self.warn(cmd.line, "no units command before create_box: LAMMPS uses units lj, so "
                      "the SI sanity checks of LIGGGHTS do not apply",
                      "add `units si` at the top if the values are SI")

    def _read_data(self, cmd: Command) -> None:
        if self.registry is not None:
            self.refuse(cmd, "Cannot read_data after simulation box is defined")
            return
        if not cmd.args:
            return  # the grammar refuses it
        path = Path(self.folder) / cmd.args[0]
        ntypes = _data_atom_types(path)
        if ntypes is None:
            return  # the dry run says why (missing file, unknown header)
        self.registry = PropertyRegistry(max(ntypes, 1), self.units, self.soft, self.hard)
        self.types_unknown = f"read_data at line {cmd.line}"

    def types_read(self, types: set[int]) -> None:
        """The atom types of the data file, once the dry run has read it."""
        self.atom_types |= types
        self.types_unknown = None

    def _processors(self, cmd: Command) -> None:
        counts = [w for w in cmd.args[:3]]
        if len(counts) == 3 and all(w.isdigit() for w in counts):
            total = int(counts[0]) * int(counts[1]) * int(counts[2])
            if total != 1:
                self.refuse(cmd, "Specified processors != physical processors (LIGGGHTS "
                            f"runs serially here: {' x '.join(counts)} = {total})",
                            "processors * * * (or 1 1 1) for a serial run")

    def _particles_flag(self, cmd: Command) -> None:
        if not cmd.args or cmd.args[0] not in ("yes", "no"):
            self.refuse(cmd, f"{cmd.name} expects 'yes' or 'no'")
            return
        on = cmd.args[0] == "yes"
        if cmd.name == "soft_particles":
            self.soft = on
        else:
            self.hard = on
        if self.registry is not None:
            self.registry.soft_particles, self.registry.hard_particles = self.soft, self.hard

    def _fix(self, cmd: Command) -> None:
        if len(cmd.args) < 3:
            self.refuse(cmd, "Illegal fix command")
            return
        if self.registry is None:
            self.refuse(cmd, "Fix command before simulation box is defined",
                        "move the fix after create_box")
            return
        fix_id, style = cmd.args[0], cmd.args[2]
        old = self.fixes.get(fix_id)
        if old is not None and old != style:
            self.refuse(cmd, f"Replacing a fix, but new style != old style (fix {fix_id} is "
                        f"{old}, now {style})", "use a new fix id, or unfix the old one first")
            return
        self.walls.pop(fix_id, None)
        if style == "property/global":
            self._property(cmd)
        elif style.startswith("wall/gran"):
            self._wall(cmd)
        elif style.startswith("mesh/surface"):
            self._mesh(cmd)
        elif style.startswith(("insert/", "pour")):
            self.types_unknown = f"fix {style} at line {cmd.line}"
        self.fixes[fix_id] = style

    def _property(self, cmd: Command) -> None:
        assert self.registry is not None
        pf = parse_property_fix(cmd)
        if pf.inexact:
            self.warn(cmd.line, f"LIGGGHTS reads only the leading number of "
                      f"{', '.join(map(repr, pf.inexact))} (like C's atof)",
                      "write plain numbers")
        for found in self.registry.try_set(pf.name, pf.style, pf.values, n_cols=pf.n_cols,
                                           fix_id=pf.fix_id, line=cmd.line):
            self.issue(found, cmd.line)
            if found.epsd3_refuses and pf.name not in self.registry:
                self.unchecked.add(pf.name)  # reported here; "missing" at run would be noise

    def _wall(self, cmd: Command) -> None:
        assert self.registry is not None
        if cmd.args[2] != "wall/gran":
            self.warn(cmd.line, f"fix {cmd.args[2]} is not checked by epsd3 (only wall/gran)")
            return
        wall = parse_wall_gran(cmd, self.registry.ntypes)
        for mesh in wall.meshes:
            style = self.fixes.get(mesh)
            if style is None or not style.startswith("mesh/surface"):
                what = ("could not find fix mesh id you provided" if style is None else
                        "the fix belonging to the id you provided is not of type mesh")
                self.refuse(cmd, f"Fix wall/gran (id {wall.fix_id}): {what} ({mesh!r})",
                            "define it first with fix ID all mesh/surface file FILE type T")
                return
        use = ContactUse(f"fix {wall.fix_id} wall/gran", cmd.line, wall.model, wall)
        self._model_notes(use)
        self.walls[wall.fix_id] = use

    def _mesh(self, cmd: Command) -> None:
        args = cmd.args
        if "type" in args[3:-1]:
            self.mesh_types[args[0]] = cmd.to_int(args[args.index("type", 3) + 1])

    def _unfix(self, cmd: Command) -> None:
        fix_id = cmd.args[0] if cmd.args else ""
        if fix_id not in self.fixes:
            self.refuse(cmd, f"Could not find fix ID to delete ({fix_id!r})")
            return
        del self.fixes[fix_id]
        self.walls.pop(fix_id, None)
        self.mesh_types.pop(fix_id, None)
        assert self.registry is not None
        for prop in self.registry:
            if prop.fix_id == fix_id:
                self.registry.remove(prop.name)

    def _pair_style(self, cmd: Command) -> None:
        if not cmd.args or cmd.args[0] != "gran":
            self.pair = None
            self.warn(cmd.line, f"pair_style {' '.join(cmd.args[:1])} is not checked by epsd3 "
                      f"(only pair_style gran)")
            return
        self.pair = ContactUse("pair_style gran", cmd.line, parse_pair_style(cmd))
        self._model_notes(self.pair)

    def _model_notes(self, use: ContactUse) -> None:
        """Warnings for what epsd3 does not reproduce of a contact model."""
        model = use.model
        for slot, keyword in model.submodels:
            if model_spec(keyword) is None and (slot, keyword) != ("surface", "default"):
                self.warn(use.line, f"{slot} {keyword} is not implemented by epsd3; the "
                          f"properties it needs are not checked")
        if model.normal is None:
            self.warn(use.line, f"{use.source} has no normal model (`model` missing or off): "
                      "contacts get no normal force, so no friction or rolling resistance")
        if model.normal == "hooke" and model.setting("viscous"):
            self.warn(use.line, "model hooke viscous on is not implemented by epsd3; the "
                      "properties of model hooke are not checked")
        for key, value in model.settings:
            if key not in _SUPPORTED_SETTINGS | {"viscous"} and value:
                self.warn(use.line, f"{key} on is not reproduced by epsd3")

    def _pair_coeff(self, cmd: Command) -> None:
        if self.pair is None:
            self.refuse(cmd, "Pair_coeff command before pair_style is defined")
            return
        if len(cmd.args) > 2:
            self.refuse(cmd, "Incorrect args for pair coefficients", "pair_coeff * *")
            return
        if self.registry is None or len(cmd.args) < 2:
            self.refuse(cmd, "Incorrect args for pair_coeff command", "pair_coeff * *")
            return
        n = self.registry.ntypes
        (ilo, ihi), (jlo, jhi) = (type_bounds(w, n) for w in cmd.args)
        if min(ilo, jlo) < 1 or max(ihi, jhi) > n:
            self.refuse(cmd, f"Numeric index is out of bounds (atom types are 1..{n})",
                        "pair_coeff * *")
            return
        rows = np.arange(1, n + 1)
        new = (((rows >= ilo) & (rows <= ihi))[:, None] & ((rows >= jlo) & (rows <= jhi))[None, :]
               & (rows[:, None] <= rows[None, :]))
        if not new.any():
            self.refuse(cmd, "Incorrect args for pair coefficients (no pair i <= j)",
                        "write the smaller type first, or pair_coeff * *")
        if self.coeffs.shape != new.shape:
            self.coeffs = np.zeros_like(new)
        self.coeffs |= new

    def _create_atoms(self, cmd: Command) -> None:
        if self.registry is None:
            self.refuse(cmd, "Create_atoms command before simulation box is defined")
            return
        t = cmd.to_int(cmd.args[0]) if cmd.args else 0
        if not 1 <= t <= self.registry.ntypes:
            self.refuse(cmd, f"Invalid atom type in create_atoms command (type {t}, "
                        f"create_box {self.registry.ntypes})")
            return
        self.atom_types.add(t)

    def _set(self, cmd: Command) -> None:
        args = cmd.args
        keys = [k for k in range(2, len(args) - 1) if args[k] in ("type", "type/fraction")]
        if not keys or self.registry is None:
            return
        value = args[keys[0] + 1]
        if value.startswith("v_"):
            self.types_unknown = f"set ... type {value} at line {cmd.line}"
            return
        t = cmd.to_int(value)
        if not 1 <= t <= self.registry.ntypes:
            self.refuse(cmd, f"Invalid value in set command (type {t}, create_box "
                        f"{self.registry.ntypes})")
            return
        if args[keys[0]] == "type" and args[:2] == ("group", "all"):
            self.atom_types = {t}
        elif args[keys[0]] == "type" and args[0] == "type":
            lo, hi = type_bounds(args[1], self.registry.ntypes)
            self.atom_types = {u for u in self.atom_types if not lo <= u <= hi} | {t}
        else:
            self.atom_types.add(t)

    def _atom_modify(self, cmd: Command) -> None:
        args = cmd.args
        if "sort" in args[:-2]:
            k = args.index("sort")
            self.sort_binning = cmd.to_int(args[k + 1]) != 0 and cmd.to_float(args[k + 2]) <= 0

    def _run(self, cmd: Command) -> None:
        if self.registry is None:
            self.refuse(cmd, "Run command before simulation box is defined")
            return
        self.ran = True
        self._run_init(cmd.line, at_run=True)

    # ------------------------------------------------------------------ run init
    def _uses(self) -> list[ContactUse]:
        return ([self.pair] if self.pair else []) + list(self.walls.values())

    def _types_used(self) -> set[int]:
        walls = set()
        for use in self.walls.values():
            assert use.wall is not None
            if use.wall.wall_type is not None:
                walls.add(use.wall.wall_type)
            walls |= {self.mesh_types[m] for m in use.wall.meshes if m in self.mesh_types}
        return self.atom_types | walls

    def _run_init(self, line: int | None, *, at_run: bool) -> None:
        reg = self.registry
        assert reg is not None
        uses = self._uses()

        def fail(message: str, remedy: str) -> None:
            self.report("error", line, message, remedy, at_run)

        if self.sort_binning and (self.pair is None or not (self.atom_types or self.types_unknown)):
            fail("Atom sorting has bin size = 0.0 (without pair_style gran or atoms there is no "
                 "neighbor cutoff to size the sort bins)",
                 "define pair_style gran and atoms, or add `atom_modify sort 0 0.0`")
        if not uses:
            self.warn(line, "no pair_style gran and no fix wall/gran: no contact model to check")
            return

        if self.pair is not None:
            if self.units in ("metal", "real"):
                fail("Cannot use a non-consistent unit system with pair gran. Please use si,cgs "
                     "or lj.", "units si")
            n = reg.ntypes
            done = self.coeffs if self.coeffs.shape == (n, n) else np.zeros((n, n), bool)
            i, j = np.nonzero(np.triu(~done))
            unset = [f"{a}-{b}" for a, b in zip(i[:20] + 1, j[:20] + 1, strict=True)]
            if unset:
                more = f" and {i.size - 20} more" if i.size > 20 else ""
                fail(f"All pair coeffs are not set (type pairs {', '.join(unset)}{more})",
                     "add `pair_coeff * *` after pair_style")
        used = self._types_used()
        if self.types_unknown:
            self.unknown.setdefault(f"{self.path or '<script>'}:{line or '?'}: the atom types "
                                    f"of {self.types_unknown} are not followed by epsd3", None)
            max_type = reg.ntypes
        else:
            if not self.atom_types:
                self.warn(line, "no atoms are created before this run")
            if not used or min(used) != 1:
                fail("Atom types must start from 1 for granular simulations (types in use: "
                     f"{', '.join(map(str, sorted(used))) or 'none'})",
                     "give some atoms or a wall type 1")
            max_type = max(used, default=reg.ntypes)
        models: list[str] = []
        first_line: dict[str, int] = {}
        for use in uses:
            for _slot, keyword in use.model.submodels:
                if model_spec(keyword) is not None and not (
                    keyword == "hooke" and use.model.setting("viscous")
                ):
                    models.append(keyword)
                    first_line.setdefault(keyword, use.line)
        found = reg.issues(models, max_type=max_type, fix_ids_in_use=self.fixes)
        certain = None
        if self.types_unknown:  # refusals that hold for any largest type in use, 1..ntypes
            low = reg.issues(models, max_type=1, fix_ids_in_use=self.fixes)
            certain = {(i.name, i.missing) for i in low if i.liggghts_refuses}
        for issue in found:
            if issue.name in self.unchecked:
                continue
            if certain is not None and (issue.name, issue.missing) not in certain:
                issue = replace(issue, liggghts_refuses=False)
            self.issue(issue, first_line.get(issue.model or "", line), at_run)

    # ------------------------------------------------------------------ result
    def _result(self) -> CheckReport:
        reg = self.registry
        problems = sorted(self.problems.values(), key=lambda p: (p.line or 0, p.severity))
        return CheckReport(
            self.path, tuple(problems), self.units, reg.ntypes if reg else None,
            tuple(sorted(self._types_used())), tuple(self._uses()),
            _tables(reg) if reg else None, reg,
        )


def _tables(reg: PropertyRegistry) -> PairTables:
    """Every table that can be built for types 1..ntypes (None for the others)."""

    def get(fn: Callable[..., np.ndarray], *args: str) -> np.ndarray | None:
        try:
            return fn(*args)
        except Epsd3Error:
            return None

    k_name = reg.rolling_stiffness_name
    return PairTables(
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


def _data_atom_types(path: Path) -> int | None:
    """``N atom types`` from a data file's header (C's ``sscanf`` of the count), or None."""
    try:
        with open(path, "rb") as handle:
            head = handle.read(1 << 16).decode("latin-1").split("\n")[1:]
    except OSError:
        return None
    for raw in head:
        words = raw.split("#", 1)[0].split()
        if words[1:] == ["atom", "types"]:
            digits = len(words[0]) - len(words[0].lstrip("+-0123456789"))
            try:
                return int(words[0][:digits])
            except ValueError:
                return None
    return None


def _bare(err: ParseError) -> str:
    """The message of a ParseError without the ``path:line:`` and echoed text around it."""
    text = str(err.args[0]).removeprefix(f"{err.path or '<string>'}:{err.line}: ")
    return text.removesuffix(f"\n    {err.text.strip()}") if err.text else text
