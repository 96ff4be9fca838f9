"""The LIGGGHTS input front end shared by ``epsd3 check`` and ``epsd3 run``.

:class:`Frontend` reads a script the way LIGGGHTS 3.8.0's ``Input`` class does
(``src/input.cpp``) and hands every command that is not an input-control command to a
*backend* (the script runner, or the dry run behind ``epsd3 check``):

- bytes, lines, comments and words as :mod:`epsd3.lexer` reads them (the one lexer: any
  byte is read, ``&`` continues a line, ``#`` outside quotes starts a comment, a quoted word
  runs to the next same quote);
- ``$x``, ``${name}`` and ``$(expr)`` are substituted outside quotes (``Input::substitute``;
  ``$(expr)`` is printed with ``%.20g``), once, after the comment is removed and before the
  line is split into words;
- the control commands run here: ``variable``, ``next``, ``label``, ``jump`` (``SELF`` or
  another file, with a label), ``if``/``elif``/``else``, ``include``, ``print``, ``echo``,
  ``log``, ``quit``, ``shell mkdir``, ``partition``, ``clear``, with LIGGGHTS' argument rules and
  error texts; ``jump`` after an exhausted ``next`` is skipped.

Limits (named, checked before anything large is read or allocated): a script file of at
most :data:`epsd3.lexer.MAX_SCRIPT_BYTES`, :data:`MAX_COMMANDS` executed commands
(a loop that never ends), :data:`MAX_INCLUDE_DEPTH` nested files.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol, TextIO

from epsd3.cnumber import atof
from epsd3.errors import CannotTell, ParseError, UnsupportedError
from epsd3.lexer import (
    BLANK,
    Command,
    decode_script,
    logical_lines,
    read_script_bytes,
    split_words,
    strip_comment,
)
from epsd3.liggghts.formula import FormulaError
from epsd3.liggghts.formula_tree import VariableContext
from epsd3.liggghts.variables import Variables

__all__ = [
    "CONTROL_COMMANDS",
    "MAX_COMMANDS",
    "MAX_INCLUDE_DEPTH",
    "Backend",
    "Frontend",
    "evaluate_boolean",
    "substitute",
]

#: Most commands one script may execute (loops included) before epsd3 stops following it.
MAX_COMMANDS = 100_000
#: Deepest nesting of ``include`` files.
MAX_INCLUDE_DEPTH = 64
#: Commands that the front end runs itself (``Input::execute_command``' first group).
CONTROL_COMMANDS = frozenset({
    "clear", "echo", "if", "include", "jump", "label", "log", "next", "partition", "print",
    "quit", "shell", "variable",
})


class Backend(Protocol):
    """What the front end needs from the runner or the checker behind it."""

    variables: Variables

    @property
    def context(self) -> VariableContext:
        """The state formulas see (``$(expr)``, equal-style variables, ``if``)."""

    def command(self, cmd: Command) -> None:
        """Run one non-control command (fully substituted)."""

    def clear(self, cmd: Command) -> None:
        """``clear``: forget everything but the variables."""

    def make_folders(self, cmd: Command, names: tuple[str, ...]) -> None:
        """``shell mkdir NAMES``: make each folder (a failure is ignored, as LIGGGHTS does)."""


# ----------------------------------------------------------------------------- $
def substitute(text: str, lookup: Callable[[str], str],
               immediate: Callable[[str], str],
               progress: Callable[[str], None] | None = None) -> str:
    """``$x``, ``${name}`` and ``$(expr)`` outside quotes replaced, as ``Input::substitute``.

    The quote state is two independent toggles (a ``'`` inside ``"..."`` toggles the
    single-quote state too, as in LIGGGHTS). Substituted text is not scanned again.
    ``progress``, if given, is called with the line after each substitution (what
    LIGGGHTS echoes with ``echo screen``: the text so far and the rest).

    Raises
    ------
    ParseError
        ``Invalid variable name`` (``${`` without ``}``), ``Invalid immediate variable``
        (``$(`` without its ``)``); the lookups raise for undefined variables.
    """
    if "$" not in text:
        return text
    out: list[str] = []
    i, n = 0, len(text)
    in_double = in_single = False
    while i < n:
        c = text[i]
        if c == "$" and not in_double and not in_single:
            nxt = text[i + 1] if i + 1 < n else ""
            if nxt == "{":
                end = text.find("}", i + 2)
                if end < 0:
                    raise ParseError("Invalid variable name")
                out.append(lookup(text[i + 2:end]))
                i = end + 1
            elif nxt == "(":
                depth, j = 0, i + 2
                while j < n and not (text[j] == ")" and depth == 0):
                    depth += {"(": 1, ")": -1}.get(text[j], 0)
                    j += 1
                if j == n:
                    raise ParseError("Invalid immediate variable")
                out.append(immediate(text[i + 2:j]))
                i = j + 1
            else:
                out.append(lookup(nxt))
                i += 2
            if progress is not None:
                progress("".join(out) + text[i:])
            continue
        if c == '"':
            in_double = not in_double
        elif c == "'":
            in_single = not in_single
        out.append(c)
        i += 1
    return "".join(out)


# ----------------------------------------------------------------------------- if
_BOOL_PRECEDENCE = {"done": 0, "||": 1, "&&": 2, "==": 3, "!=": 3, "<": 4, "<=": 4, ">": 4,
                    ">=": 4, "!": 8}
_BOOL_MAXLEVEL = 4  # LIGGGHTS' fixed stacks (variable.cpp MAXLEVEL)
_BOOL_SYNTAX = "Invalid Boolean syntax in if command"
_DIGITS = frozenset("0123456789")  # C's isdigit


def evaluate_boolean(text: str) -> float:
    """The value of an ``if`` condition (``Variable::evaluate_boolean``): 1.0 or 0.0.

    Operands are numbers (read as C's ``atof`` reads the digits, ``.``, exponent) and
    parenthesised sub-expressions; operators ``! == != < <= > >= && ||``.

    Raises
    ------
    ParseError
        ``Invalid Boolean syntax in if command`` (and ``Invalid syntax in variable formula``
        for an unclosed parenthesis), LIGGGHTS' texts.
    CannotTell
        Where LIGGGHTS' fixed four-deep stacks would overflow (undefined behaviour there).
    """
    work: list[tuple[str, int, list[float], list[str]]] = []  # explicit stack for parens
    s, i, args, ops, expect = text, 0, [], [], "arg"
    while True:
        c = s[i] if i < len(s) else "\0"
        if c in BLANK and c != "\0":
            i += 1
            continue
        if c == "(":
            if expect == "op":
                raise ParseError(_BOOL_SYNTAX)
            depth, j = 0, i + 1
            while j < len(s) and not (s[j] == ")" and depth == 0):
                depth += {"(": 1, ")": -1}.get(s[j], 0)
                j += 1
            if j >= len(s):
                raise ParseError("Invalid syntax in variable formula")
            work.append((s, j + 1, args, ops))
            s, i, args, ops, expect = s[i + 1:j], 0, [], [], "arg"
            continue
        if c in _DIGITS or c in ".-":
            if expect == "op":
                raise ParseError(_BOOL_SYNTAX)
            expect = "op"
            j = i + 1
            while j < len(s) and (s[j] in _DIGITS or s[j] == "."):
                j += 1
            if j < len(s) and s[j] in "eE":
                j += 1
                if j < len(s) and s[j] in "+-":
                    j += 1
                while j < len(s) and s[j] in _DIGITS:
                    j += 1
            args.append(atof(s[i:j]))
            if len(args) > _BOOL_MAXLEVEL:
                raise CannotTell("an if condition deeper than LIGGGHTS' four-level stack")
            i = j
            continue
        if c not in "<>=!&|\0":
            raise ParseError(_BOOL_SYNTAX)
        two = s[i:i + 2]
        if c == "\0":
            op, width = "done", 1
        elif two in ("==", "!=", "<=", ">=", "&&", "||"):
            op, width = two, 2
        elif c in "<>!":
            op, width = c, 1
        else:
            raise ParseError(_BOOL_SYNTAX)
        i += width
        if op == "!" and expect == "arg":
            ops.append(op)
            if len(ops) > _BOOL_MAXLEVEL:
                raise CannotTell("an if condition deeper than LIGGGHTS' four-level stack")
            continue
        if expect == "arg" or op == "!":
            raise ParseError(_BOOL_SYNTAX)
        expect = "arg"
        while ops and _BOOL_PRECEDENCE[ops[-1]] >= _BOOL_PRECEDENCE[op]:
            _reduce_boolean(ops.pop(), args)
        if op != "done":
            ops.append(op)
            if len(ops) > _BOOL_MAXLEVEL:
                raise CannotTell("an if condition deeper than LIGGGHTS' four-level stack")
            continue
        if ops or len(args) != 1:
            raise ParseError(_BOOL_SYNTAX)
        if not work:
            return args[0]
        value = args[0]
        s, i, args, ops = work.pop()
        args.append(value)
        if len(args) > _BOOL_MAXLEVEL:
            raise CannotTell("an if condition deeper than LIGGGHTS' four-level stack")
        expect = "op"


def _reduce_boolean(op: str, args: list[float]) -> None:
    if not args or (op != "!" and len(args) < 2):
        raise ParseError(_BOOL_SYNTAX)
    b = args.pop()
    if op == "!":
        args.append(1.0 if b == 0.0 else 0.0)
        return
    a = args.pop()
    result = {"==": a == b, "!=": a != b, "<": a < b, "<=": a <= b, ">": a > b, ">=": a >= b,
              "&&": a != 0.0 and b != 0.0, "||": a != 0.0 or b != 0.0}[op]
    args.append(1.0 if result else 0.0)


# ----------------------------------------------------------------------------- front end
@dataclass
class _Source:
    """One open script file: its logical lines and the next one to read."""

    name: str
    folder: Path
    lines: list[tuple[int, str]]
    pos: int = 0


@dataclass
class Frontend:
    """Runs a script through a backend, doing what LIGGGHTS' ``Input`` does itself.

    Parameters
    ----------
    backend : Backend
        Receives every non-control command (``command``) and provides the state formulas
        see (``context``) and the variables (``variables``).
    folder : path-like
        Where LIGGGHTS runs (``include``/``jump`` files and relative paths are found here).
    log : text stream, optional
        Where ``print`` writes (nothing if None).
    writes_files : bool, default False
        ``print ... file|append F`` writes F (in ``folder``); without, such a ``print``
        raises :class:`~epsd3.errors.CannotTell` (``epsd3 check`` writes nothing).
    echo : bool, default False
        ``echo screen|both`` is in force: every line read, and each step of its
        substitution, is written to ``log`` first (``Input::file``, ``Input::one``,
        ``Input::substitute``).

    Attributes
    ----------
    commands : int
        Commands executed so far (loops counted each time).
    quit : bool
        ``quit`` was executed.
    """

    backend: Backend
    folder: Path = field(default_factory=lambda: Path("."))
    log: TextIO | None = None
    writes_files: bool = False
    echo: bool = False
    commands: int = 0
    quit: bool = False
    _stack: list[_Source] = field(default_factory=list)
    _label: str | None = None
    _jump_skip: bool = False
    _in_if: int = 0

    # ------------------------------------------------------------------ entry points
    def run_file(self, path: str | os.PathLike[str], *, name: str | None = None) -> None:
        """Read and run a script file (see :func:`read_script_bytes` for the limits)."""
        shown = name or os.fspath(path)
        text = decode_script(read_script_bytes(path, shown=None))
        self.run_text(text, name=shown)

    def run_text(self, text: str, *, name: str | None = None) -> None:
        """Run script text (``name`` only names it in messages)."""
        self._stack = [_Source(name or "<script>", Path(self.folder), logical_lines(text))]
        self._loop()

    def lines(self) -> Iterator[tuple[str, int]]:
        """Where the front end is: (file, line) of the command being run, innermost last."""
        for src in self._stack:
            if src.pos:
                yield src.name, src.lines[src.pos - 1][0]

    # ------------------------------------------------------------------ the loop
    def _loop(self) -> None:
        while self._stack and not self.quit:
            src = self._stack[-1]
            if src.pos >= len(src.lines):
                if self._label is not None:
                    raise ParseError("Label wasn't found in input script",
                                     path=src.name, line=src.lines[-1][0] if src.lines else 1,
                                     text=f"(looking for label {self._label})")
                self._stack.pop()
                continue
            number, raw = src.lines[src.pos]
            src.pos += 1
            self.one(raw, number, src.name)

    def one(self, raw: str, line: int, path: str) -> None:
        """Parse and run one line (``Input::parse`` then ``execute_command``)."""
        stripped = strip_comment(raw)
        where = {"path": path, "line": line, "text": raw}
        echo = self._echo if self.echo and self._label is None and self.log else None
        if echo is not None:
            echo(raw)
        if self._label is None:
            try:
                stripped = substitute(stripped, self._retrieve, self._immediate, echo)
            except ParseError as exc:
                raise _located(exc, **where) from None
        try:
            words = split_words(stripped)
        except ValueError as exc:
            raise ParseError(str(exc), **where) from None
        if not words:
            return
        if self._label is not None and words[0] != "label":
            return
        self.commands += 1
        if self.commands > MAX_COMMANDS:
            raise CannotTell(f"{path}:{line}: more than {MAX_COMMANDS} commands executed "
                             "(an endless loop?); epsd3 stops following the script here")
        self.execute(Command(words[0], tuple(words[1:]), line, stripped.strip(BLANK), path))

    def execute(self, cmd: Command) -> None:
        """Run one substituted command: a control command here, any other in the backend."""
        try:
            if cmd.name in CONTROL_COMMANDS:
                getattr(self, "_c_" + cmd.name)(cmd)
            else:
                self.backend.command(cmd)
        except FormulaError as exc:
            raise _located(exc, path=cmd.path, line=cmd.line, text=cmd.text) from None

    # ------------------------------------------------------------------ substitution
    def _retrieve(self, name: str) -> str:
        return self.backend.variables.retrieve(name, self.backend.context)

    def _immediate(self, expr: str) -> str:
        return self.backend.variables.immediate(expr, self.backend.context)

    def _substituted(self, cmd: Command, text: str) -> str:
        try:
            return substitute(text, self._retrieve, self._immediate)
        except ParseError as exc:
            raise _located(exc, path=cmd.path, line=cmd.line, text=cmd.text) from None

    # ------------------------------------------------------------------ control commands
    def _c_variable(self, cmd: Command) -> None:
        if len(cmd.args) < 2:
            raise cmd.error("Illegal variable command")
        self.backend.variables.define(cmd.args[0], cmd.args[1], *cmd.args[2:])

    def _c_next(self, cmd: Command) -> None:
        if not cmd.args:
            raise cmd.error("Illegal next command")
        if self.backend.variables.next(list(cmd.args)):
            self._jump_skip = True

    def _c_label(self, cmd: Command) -> None:
        if len(cmd.args) != 1:
            raise cmd.error("Illegal label command")
        if self._label is not None and self._label == cmd.args[0]:
            self._label = None

    def _c_jump(self, cmd: Command) -> None:
        if not 1 <= len(cmd.args) <= 2:
            raise cmd.error("Illegal jump command")
        if self._jump_skip:
            self._jump_skip = False
            return
        if not self._stack:
            raise cmd.unsupported("jump needs the script file: run it with run_script or "
                                  "epsd3 run")
        src = self._stack[-1]
        if cmd.args[0] == "SELF":
            src.pos = 0
        else:
            target = src.folder / cmd.args[0]
            data = read_script_bytes(target, shown=cmd.path, line=cmd.line, text=cmd.text)
            self._stack[-1] = _Source(cmd.args[0], target.parent,
                                      logical_lines(decode_script(data)))
        if len(cmd.args) == 2:
            self._label = cmd.args[1]

    def _c_if(self, cmd: Command) -> None:
        args = cmd.args
        if len(args) < 3:
            raise cmd.error("Illegal if command")
        test = self._condition(cmd, args[0])
        if args[1] != "then":
            raise cmd.error("Illegal if command")
        first = 2
        while True:  # the then block, then each elif/else block until one runs
            last = first
            while last < len(args) and args[last] not in ("elif", "else"):
                last += 1
            if test != 0.0:
                self._run_block(cmd, args[first:last])
                return
            if last == len(args):
                return
            if last + 2 > len(args):
                raise cmd.error("Illegal if command")
            if args[last] == "elif":
                test, first = self._condition(cmd, args[last + 1]), last + 2
            else:
                test, first = 1.0, last + 1

    def _condition(self, cmd: Command, text: str) -> float:
        expr = self._substituted(cmd, text)
        if expr.startswith("property_"):
            raise CannotTell(f"{cmd.path}:{cmd.line}: `if property_...` asks whether a fix "
                             "property/global exists, which epsd3 does not follow")
        try:
            return evaluate_boolean(expr)
        except ParseError as exc:
            raise _located(exc, path=cmd.path, line=cmd.line, text=cmd.text) from None

    def _run_block(self, cmd: Command, block: tuple[str, ...]) -> None:
        if not block or any(not c for c in block):
            raise cmd.error("Illegal if command")
        self._in_if += 1
        try:
            for text in block:
                self.one(text, cmd.line, cmd.path or "<script>")
                if self.quit:
                    break
        finally:
            self._in_if -= 1

    def _c_include(self, cmd: Command) -> None:
        if len(cmd.args) != 1:
            raise cmd.error("Illegal include command")
        if self._in_if:
            raise cmd.error("Cannot use include command within an if command")
        if len(self._stack) >= MAX_INCLUDE_DEPTH:
            raise CannotTell(f"{cmd.path}:{cmd.line}: include files nested deeper than "
                             f"{MAX_INCLUDE_DEPTH}")
        target = (self._stack[-1].folder if self._stack else Path(self.folder)) / cmd.args[0]
        data = read_script_bytes(target, shown=cmd.path, line=cmd.line, text=cmd.text)
        self._stack.append(_Source(cmd.args[0], target.parent,
                                   logical_lines(decode_script(data))))
        if len(self._stack) == 1:  # a single command from execute(), not inside run_text()
            self._loop()

    def _c_print(self, cmd: Command) -> None:
        if not cmd.args:
            raise cmd.error("Illegal print command")
        message = self._substituted(cmd, cmd.args[0])
        screen, end, k = True, "\n", 1
        target: tuple[str, str] | None = None
        while k < len(cmd.args):
            key = cmd.args[k]
            if key not in ("file", "append", "screen", "newline") or k + 2 > len(cmd.args):
                raise cmd.error("Illegal print command")
            value = cmd.args[k + 1]
            if key in ("file", "append"):
                if not self.writes_files:
                    raise CannotTell(f"{cmd.path}:{cmd.line}: print {key} writes a file, "
                                     "which epsd3 check does not do")
                target = (value, "w" if key == "file" else "a")  # the last one counts
                k += 2
                continue
            if value not in ("yes", "no"):
                raise cmd.error("Illegal print command")
            if key == "screen":
                screen = value == "yes"
            else:
                end = "\n" if value == "yes" else ""
            k += 2
        if screen and self.log is not None:
            self.log.write(message + end)
        if target is not None:
            try:
                with open(Path(self.folder) / target[0], target[1]) as out:
                    out.write(message + end)
            except OSError:
                raise cmd.error(f"Cannot open print file {target[0]}") from None

    def _c_echo(self, cmd: Command) -> None:
        if len(cmd.args) != 1 or cmd.args[0] not in ("none", "screen", "log", "both"):
            raise cmd.error("Illegal echo command")
        self.echo = cmd.args[0] in ("screen", "both")  # epsd3's log is LIGGGHTS' screen

    def _echo(self, text: str) -> None:
        assert self.log is not None
        self.log.write(text + "\n")

    def _c_log(self, cmd: Command) -> None:
        if len(cmd.args) > 2 or (len(cmd.args) == 2 and cmd.args[1] != "append"):
            raise cmd.error("Illegal log command")
        if not cmd.args:
            raise CannotTell(f"{cmd.path}:{cmd.line}: `log` without a file name reads past "
                             "the end of LIGGGHTS' arguments (undefined)")
        # epsd3 keeps its own log on standard output; the log file is not written

    def _c_quit(self, cmd: Command) -> None:
        if cmd.args:
            raise cmd.error("Illegal quit command")
        self.quit = True

    def _c_clear(self, cmd: Command) -> None:
        if cmd.args:
            raise cmd.error("Illegal clear command")
        self.backend.clear(cmd)

    def _c_shell(self, cmd: Command) -> None:
        if not cmd.args:
            raise cmd.error("Illegal shell command")
        if cmd.args[0] == "mkdir":  # the one shell command real decks use (shell mkdir post)
            if len(cmd.args) < 2:
                raise cmd.error("Illegal shell mkdir command")
            self.backend.make_folders(cmd, cmd.args[1:])
            return
        raise CannotTell(f"{cmd.path}:{cmd.line}: shell {cmd.args[0]} runs outside LIGGGHTS "
                         "and epsd3 does not run it")

    def _c_partition(self, cmd: Command) -> None:
        if len(cmd.args) < 3 or cmd.args[0] not in ("yes", "no"):
            raise cmd.error("Illegal partition command")
        raise CannotTell(f"{cmd.path}:{cmd.line}: partition needs multi-partition runs, "
                         "which epsd3 does not follow")


def _located(exc: ParseError, *, path: str | None, line: int | None,
             text: str | None) -> ParseError:
    """``exc`` again with the script's file and line, unless it already has a line."""
    if exc.line is not None:
        return exc
    message = str(exc.args[0]) if exc.args else str(exc)
    kind = UnsupportedError if isinstance(exc, UnsupportedError) else ParseError
    return kind(message, path=path, line=line, text=text)
