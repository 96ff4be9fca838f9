"""The backend of ``epsd3 check``: each command of the front end judged three ways.

:func:`check_text` reads a script with the front end of ``epsd3 run``
(:mod:`epsd3.liggghts.frontend`) and hands every command, substituted and expanded, to a
session that judges it by its words (:func:`epsd3.liggghts.grammar.check_syntax`), by the
property checker (:class:`~epsd3.analysis.check.properties.PropertyChecker`) and, while the
dry run knows LIGGGHTS' state exactly, by a dry-run
:class:`~epsd3.liggghts.script.ScriptRunner`. The verdict follows from the three: a refusal
only where it is certain, "cannot tell" for every command whose effect is not followed.
"""

from __future__ import annotations

import io
import os
import warnings
from dataclasses import replace
from pathlib import Path

from epsd3.analysis.check.properties import PropertyChecker
from epsd3.analysis.check.report import CheckReport, Problem, bare_message, refusal
from epsd3.errors import CannotTell, LiggghtsRefusal, ParseError, UnsupportedError
from epsd3.lexer import Command
from epsd3.liggghts import grammar
from epsd3.liggghts.frontend import Frontend
from epsd3.liggghts.script import ScriptRunner

__all__ = ["check_text"]


def check_text(text: str, *, path: str | None = None,
               folder: str | os.PathLike[str] | None = None) -> CheckReport:
    """Like :func:`~epsd3.analysis.check.check_script`, for script text.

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
    checker :class:`~epsd3.analysis.check.properties.PropertyChecker` and, while it can follow
    the script, to a dry-run :class:`~epsd3.liggghts.script.ScriptRunner` (the state: IDs, box,
    groups, run setup).
    """

    def __init__(self, path: str | None, folder: Path) -> None:
        self.path = path
        self.checker = PropertyChecker(path, folder)
        self.runner = ScriptRunner(folder, name=path, log=io.StringIO(), dry_run=True)
        self.runner.last_good = None  # a run it steps keeps its guard's state in memory
        self.variables = self.runner.variables
        self.frontend = Frontend(self, folder=folder)
        self.runner.frontend = self.frontend  # run ... every M: its commands are judged too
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
        first = min((p.line or 0 for p in problems if p.liggghts_refuses), default=None)
        state = self.state_refusal
        if state is not None and (first is None or (state.line or 0) < first):
            problems.append(state)  # the checker's own texts come first, at the same line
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
            self._stop_following(cmd)
            self._cannot(f"{_at(cmd)}: {exc}")
        except UnsupportedError as exc:
            self._stop_following(cmd)
            self._cannot(_where(exc))
        except ParseError as exc:
            self._stop_following(cmd)
            if judged:
                self.state_refusal = refusal(exc, self.path)
            else:  # the runner's reading of words the grammar does not model: not certain
                self._cannot(_where(exc))
        except Exception as exc:  # a bug of epsd3 must not become a verdict
            self._stop_following(cmd)
            self._cannot(f"{_at(cmd)}: epsd3 failed to follow `{_head(cmd)}` "
                         f"({type(exc).__name__}: {exc}); please report this")

    def _stop_following(self, cmd: Command) -> None:
        """The dry run no longer knows LIGGGHTS' state: formulas that read it (computes,
        fixes, atoms, thermo keywords) are "cannot tell" from here on, not refusals."""
        self.following = False
        self.runner.unfollowed = f"`{_head(cmd)}` ({_at(cmd)})"

    def make_folders(self, cmd: Command, names: tuple[str, ...]) -> None:
        """``shell mkdir``: the dry run remembers the folders (nothing is made)."""
        self.runner.make_folders(cmd, names)

    def clear(self, cmd: Command) -> None:
        """``clear``: the checker's state would start again; not followed."""
        raise CannotTell(f"{_at(cmd)}: clear starts a new simulation, which epsd3 check does "
                         "not follow")

    # ------------------------------------------------------------------ verdict parts
    def _refuse(self, exc: ParseError) -> None:
        self.refusals.append(refusal(exc, self.path))
        self.following = False
        self.runner.unfollowed = self.runner.unfollowed or "a command LIGGGHTS stops at"

    def _cannot(self, reason: str) -> None:
        self.unknown.setdefault(reason.splitlines()[0], None)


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
    return where + (bare_message(exc) if exc.line is not None else str(exc)).splitlines()[0]
