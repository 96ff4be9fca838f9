"""The LIGGGHTS ``variable`` and ``next`` commands: variable styles, storage and substitution.

:class:`Variables` is the store behind ``variable NAME STYLE ...`` and ``next NAMES...`` as
LIGGGHTS 3.8.0 runs them (``src/variable.cpp``: ``Variable::set``, ``next``, ``retrieve``,
``compute_equal``, ``evaluate`` of ``v_`` references; ``VarReader::read_scalar``): the styles
``delete index loop world universe uloop string getenv file equal atom``, LIGGGHTS' rules and
messages for redefinition, ``v_`` references between variables and circular references, and
the texts ``${name}``, ``$x`` (:meth:`Variables.retrieve`) and ``$(expr)``
(:meth:`Variables.immediate`) become. The formulas of ``equal`` and ``atom`` variables are
:class:`~epsd3.liggghts.formula.Formula` objects, evaluated against a
:class:`~epsd3.liggghts.formula_tree.VariableContext` whose ``v_`` references this store
answers. The store keeps LIGGGHTS' two generators of ``random()`` and ``normal()``
(:class:`~epsd3.liggghts.formula_random.FormulaRandom`, :attr:`Variables.random`), so every
formula of the script draws from them as in LIGGGHTS.

Limits (each refusal a :class:`~epsd3.liggghts.formula.FormulaUnsupported` naming it):

* :data:`MAX_REFERENCE_DEPTH` (32 variables in a chain of ``v_`` references): "Variable
  references nested too deeply" (each link still costs Python stack frames).
* :data:`MAX_VARIABLE_FILE_BYTES` (64 MiB) for a ``file``-style variable: "File of file-style
  variable too large".
"""

from __future__ import annotations

import os
import re
import string
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from epsd3.cnumber import atof, atoi, printf_g
from epsd3.liggghts.formula import Formula, FormulaError, FormulaUnsupported
from epsd3.liggghts.formula_random import FormulaRandom
from epsd3.liggghts.formula_tree import InlineScope, Value, VariableContext

__all__ = ["MAX_REFERENCE_DEPTH", "MAX_VARIABLE_FILE_BYTES", "SubstitutionError", "Variables"]

#: Longest chain of equal-/atom-style variables whose formulas refer to each other (``v_``).
MAX_REFERENCE_DEPTH = 32
#: Largest file a ``file``-style variable reads, in bytes.
MAX_VARIABLE_FILE_BYTES = 64 * 2**20
_NAME = frozenset(string.ascii_letters + string.digits + "_")  # what a variable name may hold


class SubstitutionError(FormulaError):
    """``${name}`` or ``$x`` names no variable with a text (``Substitution for illegal variable``).

    Raised by :meth:`Variables.retrieve` where LIGGGHTS' ``Variable::retrieve`` returns NULL:
    an undefined, atom-style or atomfile-style variable.
    """



@dataclass
class _Entry:
    """One variable, as LIGGGHTS' arrays ``style``, ``num``, ``which``, ``pad``, ``data``."""

    style: str
    strings: list[str]  # index/world/universe: the values; file: the current one; the others:
    #                     their arguments (the text of string/getenv/equal/atom)
    num: int = 1  # how many values (loop/uloop: the last one)
    which: int = 0  # the current value (loop/uloop: its number minus 1)
    pad: int = 0  # loop/uloop: zero-padded width
    formula: Formula | None = None
    error: FormulaError | None = None  # a formula that failed to parse: raised when used
    reader: _FileReader | None = None

    @property
    def value(self) -> str:
        """The defining text (the formula of an equal- or atom-style variable)."""
        return self.strings[0]


class _FileReader:
    """``VarReader::read_scalar``: the next value of a file-style variable.

    The file is read once, whole (at most :data:`MAX_VARIABLE_FILE_BYTES`), and cut into lines
    as C's ``fgets`` with LIGGGHTS' 256-byte buffer does: a longer line is several lines, and
    the last character of each is dropped (the newline, or a real character of a cut or
    unterminated line; a line read from a NUL byte on ends there, and at its start is the end
    of the file). ``#`` starts a comment; blank lines are skipped; the value is the text up to
    the end of the first word, leading blanks included.
    """

    def __init__(self, data: bytes) -> None:
        self.data, self.offset = data, 0

    def read(self) -> str | None:
        """The next value, None at the end of the file."""
        data = self.data
        while self.offset < len(data):
            stop = data.find(b"\n", self.offset, self.offset + _MAXLINE - 1)
            stop = min(len(data), self.offset + _MAXLINE - 1) if stop < 0 else stop + 1
            chunk, self.offset = data[self.offset:stop].split(b"\0", 1)[0], stop  # strlen
            if not chunk:  # C sees the end of the file
                return None
            line = chunk[:-1].split(b"#", 1)[0]
            word = re.match(rb"[ \t\n\r\f]*([^ \t\n\r\f]*)", line)
            if word is not None and word.group(1):
                return line[:word.end()].decode("utf-8", "surrogateescape")
        return None


_REDEFINABLE = ("string", "getenv", "equal", "atom")  # replaced by a definition of the style
_KEPT = ("index", "loop", "world", "universe", "uloop", "file", "atomfile")  # first one kept
_FIXED_TEXT = ("index", "world", "universe", "string", "file")
_NO_NEXT = ("string", "equal", "world", "getenv", "atom")
_ILLEGAL = "Illegal variable command"
_ILLEGAL_SUBSTITUTION = "Substitution for illegal variable"
_MAXLINE = 256  # LIGGGHTS' VarReader line buffer (variable.cpp MAXLINE)


def _inumeric(word: str, refuse: Callable[..., FormulaError]) -> int:
    """``Force::inumeric``: digits and signs only (a final ``\\r`` allowed), then C's atoi."""
    body = word[:-1] if word.endswith("\r") else word
    if any(c not in "0123456789+-" for c in body):
        raise refuse("Expected integer parameter in input script or data file",
                     f"{word!r} is not an integer")
    return atoi(body)


class Variables:
    """The variables of a script, with LIGGGHTS 3.8.0's ``variable`` and ``next`` commands.

    Styles: ``delete index loop world universe uloop string getenv file equal atom``
    (``atomfile`` is refused as unsupported). A ``string``, ``getenv``, ``equal`` or ``atom``
    variable is replaced by a new definition of the same style (another style: error); a new
    definition of an existing ``index``, ``loop``, ``world``, ``universe``, ``uloop`` or
    ``file`` variable is ignored, as in LIGGGHTS. The run has one partition: a ``world``
    variable takes exactly one value, ``universe`` and ``uloop`` step through their values as
    LIGGGHTS' shared counter file would (without writing ``tmp.lammps.variable``).

    Parameters
    ----------
    directory : str or Path, optional
        Where relative ``file`` variable paths are read from (LIGGGHTS' working directory);
        default the current directory.
    environ : mapping, optional
        The environment ``getenv`` variables read; default ``os.environ``.

    Attributes
    ----------
    random : FormulaRandom
        ``randomequal`` and ``randomatom`` of LIGGGHTS' ``Variable`` class.
    """

    def __init__(self, directory: str | os.PathLike[str] | None = None,
                 environ: Mapping[str, str] | None = None) -> None:
        self._entries: dict[str, _Entry] = {}
        self._memo: dict[tuple[str, str], Value | str] | None = None  # see memoized()
        self._directory = Path(directory) if directory is not None else None
        self._environ = os.environ if environ is None else environ
        self._next_universe = 1  # the counter in LIGGGHTS' tmp.lammps.variable file
        self.random = FormulaRandom()

    def __contains__(self, name: object) -> bool:
        return name in self._entries

    def __len__(self) -> int:
        return len(self._entries)

    def names(self) -> list[str]:
        """Defined names, in definition order."""
        return list(self._entries)

    def style(self, name: str) -> str:
        """The style of variable ``name`` (KeyError if it is not defined)."""
        return self._entries[name].style

    def formula(self, name: str) -> Formula:
        """The parsed formula of equal- or atom-style variable ``name``.

        Raises
        ------
        FormulaError
            If the formula did not parse (LIGGGHTS reports that only when it is used).
        KeyError
            If ``name`` is not an equal- or atom-style variable.
        """
        entry = self._entries[name]
        if entry.error is not None:
            raise entry.error
        if entry.formula is None:
            raise KeyError(name)
        return entry.formula

    def define(self, name: str, style: str, *args: str) -> None:
        """Run ``variable NAME STYLE ARGS...`` (``Variable::set``).

        Parameters
        ----------
        name : str
            Letters, digits and underscores.
        style : str
            ``delete``, ``index``, ``loop``, ``world``, ``universe``, ``uloop``, ``string``,
            ``getenv``, ``file``, ``equal`` or ``atom``.
        *args : str
            The command's remaining words, quotes removed (one formula for equal/atom).

        Raises
        ------
        FormulaError
            LIGGGHTS' message for a malformed command (``Illegal variable command``, ``Cannot
            redefine variable as a different style``, ...), checked in LIGGGHTS' order: the
            name is checked last, only for a new variable. A formula that does not parse is
            not reported here but when the variable is used, as LIGGGHTS does.
        FormulaUnsupported
            For ``atomfile``.
        """
        def refuse(reason: str, hint: str | None = None,
                   error: type[FormulaError] = FormulaError) -> FormulaError:
            return error(reason, variable=name, hint=hint)

        narg = 2 + len(args)
        existing = self._entries.get(name)
        if style == "delete":
            if args:
                raise refuse(_ILLEGAL, "delete takes no arguments")
            self._entries.pop(name, None)
            return
        if style in ("index", "world", "universe") and not args:
            raise refuse(_ILLEGAL, f"{style} needs at least one string")
        if style == "uloop" and not (narg == 3 or (narg == 4 and args[1] == "pad")):
            raise refuse(_ILLEGAL, "uloop takes N, then maybe pad")
        if style in ("string", "getenv", "file", "atomfile", "equal", "atom") and narg != 3:
            raise refuse(_ILLEGAL, f"{style} takes one argument"
                         + (" (quote a formula with spaces)" if style in ("equal", "atom")
                            else ""))
        if style in _KEPT:
            if existing is not None:
                return
            entry = self._new_kept(name, style, args, refuse)
        elif style in _REDEFINABLE:
            if existing is not None and existing.style != style:
                raise refuse("Cannot redefine variable as a different style",
                             f"{name} is {existing.style}-style")
            entry = _Entry(style, [args[0]])
            if style in ("equal", "atom"):
                try:
                    entry.formula = Formula.parse(args[0], name=name, style=style)
                except FormulaError as error:
                    entry.error = error
        else:
            raise refuse(_ILLEGAL, f"unknown variable style {style!r}; LIGGGHTS 3.8.0 has "
                         "delete index loop world universe uloop string getenv file atomfile "
                         "equal atom")
        if any(c not in _NAME for c in name):
            raise refuse("Variable name must be alphanumeric or underscore characters")
        self._entries.pop(name, None)
        self._entries[name] = entry

    def _new_kept(self, name: str, style: str, args: Sequence[str],
                  refuse: Callable[..., FormulaError]) -> _Entry:
        """A new index, loop, world, universe, uloop or file variable."""
        if style == "index":
            return _Entry("index", list(args), num=len(args))
        if style == "loop":
            return self._loop(args, refuse)
        if style == "world":
            if len(args) != 1:
                raise refuse("World variable count doesn't match # of partitions",
                             f"{len(args)} values for the 1 partition of this run")
            return _Entry("world", list(args), num=1)
        if style == "file":
            reader = _FileReader(self._read_file(args[0], refuse))
            value = reader.read()
            if value is None:
                raise refuse("File variable could not read value", f"{args[0]} holds no value")
            return _Entry("file", [value], reader=reader)
        if style == "atomfile":
            raise refuse("atomfile-style variables are not supported by epsd3", "per-atom "
                         "values read from a file need an atom map; set them with read_data or "
                         "an atom-style formula", FormulaUnsupported)
        if style == "universe":
            entry = _Entry("universe", list(args), num=len(args))
        else:
            num = _inumeric(args[0], refuse)
            entry = _Entry("uloop", list(args), num=num,
                           pad=len(str(num)) if len(args) == 2 else 0)
            if num < 1:
                raise refuse("Universe/uloop variable count < # of partitions",
                             f"uloop {num} with the 1 partition of this run")
        self._next_universe = 1  # LIGGGHTS rewrites its counter file
        for other in self._entries.values():
            if other.style in ("universe", "uloop") and other.num and other.num != entry.num:
                raise refuse("All universe/uloop variables must have same # of values",
                             f"{entry.num} here, {other.num} before")
        return entry

    @staticmethod
    def _loop(args: Sequence[str], refuse: Callable[..., FormulaError]) -> _Entry:
        """``loop N [pad]`` or ``loop N1 N2 [pad]``."""
        narg = 2 + len(args)
        if narg == 3 or (narg == 4 and args[1] == "pad"):
            first, last = 1, _inumeric(args[0], refuse)
            if last <= 0:
                raise refuse(_ILLEGAL, f"loop N needs N > 0, not {last}")
        elif narg == 4 or (narg == 5 and args[2] == "pad"):
            first, last = _inumeric(args[0], refuse), _inumeric(args[1], refuse)
            if first > last or last < 0:
                raise refuse(_ILLEGAL, f"loop N1 N2 needs N1 <= N2 and N2 >= 0, not {first} "
                             f"{last}")
        else:
            raise refuse(_ILLEGAL, "loop takes N (> 0) or N1 N2 (N1 <= N2), then maybe pad")
        pad = len(str(last)) if args[-1] == "pad" and narg in (4, 5) else 0
        return _Entry("loop", list(args), num=last, which=first - 1, pad=pad)

    def _read_file(self, path: str, refuse: Callable[..., FormulaError]) -> bytes:
        file = Path(path) if self._directory is None else self._directory / path
        try:
            with open(file, "rb") as stream:
                size = os.fstat(stream.fileno()).st_size  # 0 for a pipe or a device
                data = b"" if size > MAX_VARIABLE_FILE_BYTES else stream.read(
                    MAX_VARIABLE_FILE_BYTES + 1)
        except OSError as error:
            raise refuse(f"Cannot open file variable file {path}",
                         error.strerror or str(error)) from None
        if max(size, len(data)) > MAX_VARIABLE_FILE_BYTES:
            raise refuse("File of file-style variable too large", f"{path} holds more than "
                         f"MAX_VARIABLE_FILE_BYTES = {MAX_VARIABLE_FILE_BYTES} bytes (epsd3's "
                         "limit)", FormulaUnsupported)
        return data

    def next(self, names: Sequence[str], echo: Callable[[str], None] | None = None) -> bool:
        """Run ``next NAMES...`` (``Variable::next``): advance each variable to its next value.

        Parameters
        ----------
        names : sequence of str
            The command's arguments: variables of one style (``universe`` and ``uloop`` may
            be mixed); ``index``, ``loop``, ``universe``, ``uloop`` or ``file``.
        echo : callable, optional
            Gets the line LIGGGHTS prints for ``universe``/``uloop`` variables
            (``Increment via next: value N on partition 0``).

        Returns
        -------
        bool
            True when any of them ran out of values: those are deleted (so they can be
            defined anew) and the caller skips the next ``jump`` (LIGGGHTS' ``jump_skip``).

        Raises
        ------
        FormulaError
            ``Illegal next command`` (no names), ``Invalid variable in next command``, ``All
            variables in next command must be same style``, ``Invalid variable style with
            next command``.
        """
        if not names:
            raise FormulaError("Illegal next command", hint="next needs variable names")
        for name in names:
            if name not in self._entries:
                raise FormulaError("Invalid variable in next command", variable=name,
                                   hint="not defined")
        first = self._entries[names[0]].style
        for name in names:
            style = self._entries[name].style
            if style != first and {style, first} != {"universe", "uloop"}:
                raise FormulaError("All variables in next command must be same style",
                                   variable=name, hint=f"{name} is {style}-style, {names[0]} "
                                   f"is {first}-style")
        if first in _NO_NEXT:
            raise FormulaError("Invalid variable style with next command", variable=names[0],
                               hint=f"{first}-style variables have one value")
        if first in ("universe", "uloop"):
            index = self._next_universe
            self._next_universe += 1
            if echo is not None:
                echo(f"Increment via next: value {index + 1} on partition 0")
        exhausted = False
        for name in names:
            entry = self._entries.get(name)
            if entry is None:  # a name given twice and deleted the first time
                raise FormulaError("Invalid variable in next command", variable=name,
                                   hint="it ran out of values earlier in this command")
            if first in ("universe", "uloop"):
                entry.which = index
                done = entry.which >= entry.num
            elif first == "file":
                assert entry.reader is not None
                value = entry.reader.read()
                done = value is None
                entry.strings = [value or ""]
            else:
                entry.which += 1
                done = entry.which >= entry.num
            if done:
                exhausted = True
                del self._entries[name]
        return exhausted

    def evaluate(self, name: str, ctx: VariableContext, *,
                 group: np.ndarray | None = None) -> Value:
        """The full-precision value of equal- or atom-style variable ``name``.

        This is what LIGGGHTS' thermo output, ``fix print`` and the fixes that take ``v_name``
        see. ``v_`` references inside the formula are resolved by this store (``ctx.variable``
        is not called), with the ``%.15g`` rounding of equal-style values.

        Raises
        ------
        FormulaError
            For an undefined name, a variable of another style, a circular reference
            (``Variable has circular dependency``) or any error of the formulas involved.
        """
        entry = self._get(name, None)
        if entry.style not in ("equal", "atom"):
            raise FormulaError("Variable is not equal-style or atom-style", variable=name,
                               hint=f"{name} is {entry.style}-style")
        key = (name, "full")
        if self._memo is not None and entry.style == "equal" and key in self._memo:
            return self._memo[key]
        if entry.style == "atom":
            self.random.begin_atom_pass()
        value = self._formula(entry).evaluate(_Scope(ctx, self, (name,)), group=group)
        if self._memo is not None and entry.style == "equal":
            self._memo[key] = value
        return value

    def compute_equal(self, expr: str, ctx: VariableContext) -> float:
        """The value of formula ``expr`` now (``Variable::compute_equal(char *)``).

        Raises
        ------
        FormulaError
            With LIGGGHTS' message, the formula and a caret under the position.
        """
        return float(Formula.parse(expr).evaluate(_Scope(ctx, self, ())))

    def immediate(self, expr: str, ctx: VariableContext) -> str:
        """The text ``$(expr)`` becomes: ``%.20g`` of the value, as ``Input::substitute``.

        ``inf``, ``-inf``, ``nan`` and ``-nan`` are written as glibc's ``printf`` writes them.

        Raises
        ------
        FormulaError
            As :meth:`compute_equal` (``Divide by 0 in variable formula``, ...).
        """
        return printf_g(self.compute_equal(expr, ctx), 20)

    @contextmanager
    def memoized(self) -> Iterator[None]:
        """Evaluate each equal-style variable at most once inside this block.

        For callers that know the state cannot change meanwhile (one post-force call of
        ``fix addforce``, whose six components share ``v_dx``, ``v_rr``...). The values
        are the bits of the unmemoized evaluation; nothing is kept after the block.
        A script with a formula that draws random numbers is not memoized: LIGGGHTS draws
        again at every evaluation.
        """
        if any(e.formula is not None and e.formula.draws for e in self._entries.values()):
            yield
            return
        self._memo = {}
        try:
            yield
        finally:
            self._memo = None

    def retrieve(self, name: str, ctx: VariableContext) -> str:
        """The text that ``${name}`` or ``$x`` becomes (``Variable::retrieve``).

        The current string of an index, world, universe, string or file variable; the number
        of a loop or uloop variable (zero-padded with ``pad``); ``%.15g`` of an equal-style
        variable's value; the environment variable of a getenv one (empty if unset).

        Raises
        ------
        SubstitutionError
            ``Substitution for illegal variable``: for an undefined, atom-style (or
            atomfile-style) variable, where LIGGGHTS' ``retrieve()`` returns NULL.
        FormulaError
            For the errors of an equal-style variable's formula.
        """
        entry = self._entries.get(name)
        text = None if entry is None else self._text(entry, ctx, (name,))
        if text is None:
            raise SubstitutionError(_ILLEGAL_SUBSTITUTION, variable=name,
                                    hint="not defined" if entry is None else "atom-style "
                                    "variables cannot be substituted; use v_name[ID]")
        return text

    def _text(self, entry: _Entry, ctx: VariableContext, chain: tuple[str, ...]) -> str | None:
        """``Variable::retrieve`` of ``entry``: its text, None for an atom-style variable."""
        if entry.which >= entry.num:
            return None
        style = entry.style
        if style in _FIXED_TEXT:
            return entry.strings[entry.which]
        if style in ("loop", "uloop"):
            return f"{entry.which + 1:0{entry.pad}d}" if entry.pad else str(entry.which + 1)
        if style == "getenv":
            return self._environ.get(entry.value, "")
        if style == "equal":
            key = (chain[-1], "text")
            if self._memo is not None and key in self._memo:
                return self._memo[key]  # type: ignore[return-value]
            text = printf_g(self._formula(entry).evaluate(_Scope(ctx, self, chain)), 15)
            if self._memo is not None:
                self._memo[key] = text
            return text
        return None

    # -- used through _Scope -----------------------------------------------------------------
    def _get(self, name: str, chain: tuple[str, ...] | None) -> _Entry:
        entry = self._entries.get(name)
        if entry is None:
            if chain is not None:
                raise KeyError(name)
            raise FormulaError("Invalid variable name", variable=name, hint="not defined")
        if chain and name in chain:
            cycle = " -> ".join(f"v_{n}" for n in (*chain[chain.index(name):], name))
            raise FormulaError("Variable has circular dependency", variable=chain[-1],
                               formula=self._entries[chain[-1]].value, hint=cycle)
        if chain is not None and len(chain) >= MAX_REFERENCE_DEPTH:
            raise FormulaUnsupported("Variable references nested too deeply",
                                     variable=chain[-1], hint=f"more than MAX_REFERENCE_DEPTH = "
                                     f"{MAX_REFERENCE_DEPTH} variables refer to each other in a "
                                     "chain (epsd3's limit)")
        return entry

    @staticmethod
    def _formula(entry: _Entry) -> Formula:
        if entry.error is not None:
            raise entry.error
        assert entry.formula is not None
        return entry.formula

    def _reference(self, name: str, ctx: VariableContext, chain: tuple[str, ...],
                   care: np.ndarray | None, inline: bool) -> Value:
        entry = self._get(name, chain)
        if entry.style != "atom":
            text = self._text(entry, ctx, (*chain, name))
            if text is None:
                raise FormulaError("Invalid variable evaluation in variable formula",
                                   variable=chain[-1] if chain else None,
                                   hint=f"v_{name} has no value")
            return atof(text)  # LIGGGHTS' retrieve() + atof()
        formula = self._formula(entry)
        scope = _Scope(ctx, self, (*chain, name))
        if inline:
            return formula.raw_value(scope, care)
        return formula.evaluate(scope)


class _Scope(InlineScope):
    """The context a store-driven evaluation sees: ``v_`` answered by the store."""

    __slots__ = ("chain", "ctx", "store")

    def __init__(self, ctx: VariableContext, store: Variables, chain: tuple[str, ...]) -> None:
        self.ctx, self.store, self.chain = ctx, store, chain

    def keyword(self, name: str) -> float:
        return self.ctx.keyword(name)

    def variable(self, name: str) -> Value:
        return self.store._reference(name, self.ctx, self.chain, None, inline=False)

    def inline(self, name: str, care: np.ndarray | None) -> Value:
        """An atom-style reference inside an atom-style formula, as LIGGGHTS inlines it."""
        return self.store._reference(name, self.ctx, self.chain, care, inline=True)

    def atom_value(self, attribute: str, atom_id: int) -> float:
        return self.ctx.atom_value(attribute, atom_id)

    def atom_vector(self, attribute: str) -> np.ndarray:
        return self.ctx.atom_vector(attribute)

    def compute(self, compute_id: str, index: int | tuple[int, int] | None) -> Value:
        return self.ctx.compute(compute_id, index)

    def fix(self, fix_id: str, index: int | tuple[int, int] | None) -> Value:
        return self.ctx.fix(fix_id, index)

    def run_window(self) -> tuple[int, int] | None:
        return self.ctx.run_window()

    def random_state(self) -> FormulaRandom:
        """The store's generators, which ``random()`` and ``normal()`` draw from."""
        return self.store.random
