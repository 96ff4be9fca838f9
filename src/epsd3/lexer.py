"""LIGGGHTS input text: lines, comments, words and numbers, as LIGGGHTS 3.8.0 reads them.

The one lexer of epsd3, below every layer (it imports only :mod:`epsd3.errors` and
:mod:`epsd3.cnumber`). It follows
``src/input.cpp`` of LIGGGHTS 3.8.0:

- bytes: a script is read whole, up to :data:`MAX_SCRIPT_BYTES` (:func:`read_script_bytes`),
  as UTF-8 where it is valid UTF-8 and Latin-1 otherwise (:func:`decode_script`);
- lines (:func:`logical_lines`, ``Input::file``): a line whose last non-blank character is
  ``&`` continues on the next one (the ``&`` dropped, nothing inserted, before comments are
  removed); a NUL byte ends what C's ``strlen`` sees of a line and the next physical line is
  read onto it, as ``fgets`` + ``strlen`` do;
- comments (:func:`strip_comment`, ``Input::parse``): ``#`` outside quotes starts one, with
  LIGGGHTS' own quote tracking (any quote character outside the current quote switches to
  it);
- words (:func:`split_words`, ``Input::nextword``): split at blanks; a word that starts with
  a quote runs to the next same quote, which must be followed by a blank;
- numbers (:func:`liggghts_float`, :func:`liggghts_int`): ``force->numeric`` and
  ``force->inumeric``, LIGGGHTS' strict check of the characters, then C's ``atof``/``atoi``
  (:mod:`epsd3.cnumber`).

:func:`scan_script` and :func:`parse_script` turn a whole text into :class:`Command` objects
without running anything (``$`` variables are not expanded but marked; the LIGGGHTS front
end, :class:`epsd3.liggghts.frontend.Frontend`, substitutes them line by line). They also
read current LAMMPS' triple quotes (``\"\"\"...\"\"\"``, possibly over several lines) as one
word and mark the command, so that a runner can say that LIGGGHTS 3.8.0 refuses them.
"""

from __future__ import annotations

import os
import re
import stat
from dataclasses import dataclass

from epsd3.cnumber import atof, atoi
from epsd3.errors import ParseError, ScriptFileError, UnsupportedError

__all__ = [
    "BLANK",
    "MAX_ATOMS",
    "MAX_ATOM_TYPES",
    "MAX_SCRIPT_BYTES",
    "Command",
    "decode_script",
    "is_exact_float",
    "liggghts_float",
    "liggghts_int",
    "logical_lines",
    "parse_script",
    "read_script",
    "read_script_bytes",
    "scan_script",
    "split_words",
    "strip_comment",
    "type_bounds",
]

#: Largest script (or included file) read, in bytes; real decks are a few kB.
MAX_SCRIPT_BYTES = 16 * 1024 * 1024
#: Most atom types epsd3 follows (its per-type-pair tables hold ntypes^2 values each).
MAX_ATOM_TYPES = 10_000
#: Most atoms epsd3 creates in one scene (checked before anything is allocated).
MAX_ATOMS = 20_000_000

#: The blank characters of C's ``isspace``, which separate words and end lines.
BLANK = " \t\n\v\f\r"
_TRIPLE = '"""'


@dataclass(frozen=True)
class Command:
    """One command of an input script.

    Attributes
    ----------
    name : str
        The command word (``"fix"``, ``"pair_style"``, ...).
    args : tuple of str
        The following words, quotes removed.
    line : int
        1-based line on which the command starts.
    text : str
        The command as LIGGGHTS sees it: continuation lines joined, comment kept out.
    path : str or None
        The script's file name.
    substitutes : bool
        The command contains ``$`` variables (outside quotes) that are not expanded yet
        (only :func:`scan_script` marks them; the front end substitutes before splitting).
    triple_quoted : bool
        The command uses triple quotes, which LIGGGHTS 3.8.0 does not support.
    """

    name: str
    args: tuple[str, ...]
    line: int
    text: str
    path: str | None = None
    substitutes: bool = False
    triple_quoted: bool = False

    def error(self, message: str) -> ParseError:
        """A :class:`~epsd3.errors.ParseError` for this command, with path, line and text."""
        return ParseError(message, path=self.path, line=self.line, text=self.text)

    def unsupported(self, message: str) -> UnsupportedError:
        """An :class:`~epsd3.errors.UnsupportedError` for this command: epsd3 does not
        follow it."""
        return UnsupportedError(message, path=self.path, line=self.line, text=self.text)

    def to_float(self, word: str) -> float:
        """:func:`liggghts_float` of a word of this command; ParseError if not a number."""
        try:
            return liggghts_float(word)
        except ValueError as exc:
            raise self.error(f"{exc}: {word!r}") from None

    def to_int(self, word: str) -> int:
        """:func:`liggghts_int` of a word of this command; ParseError if not an integer."""
        try:
            return liggghts_int(word)
        except ValueError as exc:
            raise self.error(f"{exc}: {word!r}") from None


# ---------------------------------------------------------------------- bytes
def read_script_bytes(path: str | os.PathLike[str], *, limit: int = MAX_SCRIPT_BYTES,
                      shown: str | None = None, line: int | None = None,
                      text: str | None = None, kind: str = "input script") -> bytes:
    """The bytes of a script file, refusing what cannot be a script before reading it all.

    Parameters
    ----------
    path : path-like
        The file.
    limit : int
        Largest size in bytes (:data:`MAX_SCRIPT_BYTES`).
    shown, line, text : optional
        File, line and command that asked for the file (``include``, ``jump``), for messages.
    kind : str
        What the file is, for messages (``"input script"``, ``"data file"``).

    Raises
    ------
    ScriptFileError
        Missing, a folder, unreadable, or larger than ``limit`` (also for endless devices such
        as ``/dev/zero``, which are read only up to the limit).
    """
    name = os.fspath(path)

    def fail(reason: str) -> ScriptFileError:
        return ScriptFileError(f"Cannot open {kind} {name}: {reason}", filename=name,
                               path=shown, line=line, text=text)

    try:
        info = os.stat(name)
    except OSError as exc:
        raise fail(exc.strerror or type(exc).__name__) from None
    if stat.S_ISDIR(info.st_mode):
        raise fail("it is a folder")
    if stat.S_ISREG(info.st_mode) and info.st_size > limit:
        raise fail(f"{info.st_size} bytes, more than the {limit}-byte limit of epsd3")
    try:
        with open(name, "rb") as handle:
            data = handle.read(limit + 1)
    except OSError as exc:
        raise fail(exc.strerror or type(exc).__name__) from None
    if len(data) > limit:
        raise fail(f"more than the {limit}-byte limit of epsd3 (is it a script?)")
    return data


def decode_script(data: bytes) -> str:
    """Script bytes as text: UTF-8 if valid, else Latin-1 (one character per byte)."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return data.decode("latin-1")


# ---------------------------------------------------------------------- lines and words
def logical_lines(text: str) -> list[tuple[int, str]]:
    """The lines ``Input::file`` hands to ``parse()``, each with its first physical line.

    ``fgets`` + ``strlen``: a NUL ends the visible part of a physical line and the next
    physical line is read onto it. A line whose last non-blank character is ``&`` is joined
    with the next (the ``&`` dropped, nothing inserted); on the last line the ``&`` stays, as
    the ``fgets`` that should read on finds the end of the file and leaves the buffer as it is
    (LIGGGHTS 3.8.0 refuses ``print "x" &`` there). Trailing blanks are removed, except on a
    last line without newline, which LIGGGHTS hands over as it is.
    """
    physical = text.split("\n")
    ended = [True] * (len(physical) - 1) + [False]
    if physical[-1] == "":
        physical.pop()
        ended.pop()
    out: list[tuple[int, str]] = []
    buf, start, k = "", 0, 0
    while k < len(physical):
        raw, has_newline = physical[k], ended[k]
        if not buf:
            start = k + 1
        k += 1
        nul = raw.find("\0")
        if nul >= 0:  # fgets read the whole line, strlen sees up to the NUL: read on
            buf += raw[:nul]
            if k < len(physical):
                continue
            out.append((start, buf))
            break
        if not has_newline:
            out.append((start, buf + raw))
            break
        line = (buf + raw).rstrip(BLANK)
        if line.endswith("&"):
            if k < len(physical):
                buf = line[:-1]
                continue
            out.append((start, line))  # at the end of the file fgets reads nothing: '&' stays
            break
        out.append((start, line))
        buf = ""
    return out


def strip_comment(line: str) -> str:
    """The line up to a ``#`` outside quotes (``Input::parse``' quote tracking)."""
    return _scan_quotes(line, triple_quotes=False)[0]


def _scan_quotes(line: str, *, triple_quotes: bool) -> tuple[str, bool, bool]:
    """Quote tracking of ``Input::parse``: the line before a ``#`` comment, and more.

    Returns the text before the comment, whether a triple quote is left open (only with
    ``triple_quotes``, where ``\"\"\"`` outside other quotes opens and closes one), and
    whether a ``$`` occurs outside quotes.
    """
    quote = ""
    dollar = False
    i = 0
    while i < len(line):
        if triple_quotes and line.startswith(_TRIPLE, i) and quote in ("", _TRIPLE):
            quote = "" if quote else _TRIPLE
            i += 3
            continue
        c = line[i]
        if quote == _TRIPLE:
            pass
        elif c == "#" and not quote:
            return line[:i], False, dollar
        elif c == quote:
            quote = ""
        elif c in "\"'":
            quote = c
        elif c == "$" and not quote:
            dollar = True
        i += 1
    return line, quote == _TRIPLE, dollar


def split_words(line: str, *, triple_quotes: bool = False) -> list[str]:
    """Words as ``Input::nextword`` finds them, quotes removed.

    Parameters
    ----------
    line : str
        A line without its comment.
    triple_quotes : bool, default False
        Also read ``\"\"\"...\"\"\"`` as one word, as current LAMMPS does (LIGGGHTS 3.8.0
        does not: there the second quote closes an empty word that is not followed by a
        blank).

    Raises
    ------
    ValueError
        ``Unbalanced quotes in input line`` or ``Input line quote not followed by
        whitespace`` (LIGGGHTS' texts).
    """
    words: list[str] = []
    i, n = 0, len(line)
    while True:
        while i < n and line[i] in BLANK:
            i += 1
        if i == n:
            return words
        if triple_quotes and line.startswith(_TRIPLE, i):
            close, width = line.find(_TRIPLE, i + 3), 3
        elif line[i] in "\"'":
            close, width = line.find(line[i], i + 1), 1
        else:
            j = i
            while j < n and line[j] not in BLANK:
                j += 1
            words.append(line[i:j])
            i = j
            continue
        if close < 0:
            raise ValueError("Unbalanced quotes in input line")
        end = close + width
        if end < n and line[end] not in BLANK:
            raise ValueError("Input line quote not followed by whitespace")
        words.append(line[i + width:close])
        i = end


# ---------------------------------------------------------------------- whole scripts
def read_script(path: str | os.PathLike[str]) -> list[Command]:
    """Read the commands of a script file (:func:`parse_script` of its text).

    Raises
    ------
    ScriptFileError
        The file cannot be read (see :func:`read_script_bytes`).
    ParseError
        At the first malformed line (unbalanced quotes, quote not followed by a blank).
    """
    return parse_script(decode_script(read_script_bytes(path)), path=os.fspath(path))


def parse_script(text: str, *, path: str | None = None) -> list[Command]:
    """Split script text into commands; raise the first :class:`~epsd3.errors.ParseError`."""
    commands, errors = scan_script(text, path=path)
    if errors:
        raise errors[0]
    return commands


def scan_script(text: str, *, path: str | None = None) -> tuple[list[Command], list[ParseError]]:
    """Split script text into commands, collecting malformed lines instead of raising.

    Lines, comments and words as LIGGGHTS reads them (:func:`logical_lines`,
    :func:`strip_comment`, :func:`split_words`), plus triple quotes: a command with
    ``\"\"\"`` is read as current LAMMPS reads it (the quoted text may span lines) and marked
    :attr:`Command.triple_quoted`. ``$`` variables are not expanded; commands that use them
    are marked :attr:`Command.substitutes`.

    Parameters
    ----------
    text : str
        The script.
    path : str, optional
        File name for messages.

    Returns
    -------
    commands : list of Command
        Every well-formed, non-empty command in order.
    errors : list of ParseError
        One per malformed command (LIGGGHTS would stop at the first).
    """
    commands: list[Command] = []
    errors: list[ParseError] = []
    pending: tuple[int, str] | None = None  # an open triple quote waiting for more lines
    for start, logical in logical_lines(text):
        if pending is not None:
            start, logical = pending[0], pending[1] + "\n" + logical
        stripped, open_triple, substitutes = _scan_quotes(logical, triple_quotes=True)
        if open_triple:
            pending = (start, logical)
            continue
        pending = None
        try:
            words = split_words(stripped, triple_quotes=True)
        except ValueError as exc:
            errors.append(ParseError(str(exc), path=path, line=start, text=logical))
            continue
        if words:
            commands.append(Command(
                words[0], tuple(words[1:]), start, stripped.strip(BLANK), path,
                substitutes, _TRIPLE in stripped,
            ))
    if pending is not None:
        errors.append(ParseError("Unbalanced quotes in input line", path=path, line=pending[0],
                                 text=pending[1]))
    return commands, errors


# ---------------------------------------------------------------------- numbers
_DECIMAL = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?", re.ASCII)  # C's digits


def is_exact_float(word: str) -> bool:
    """True if ``word`` is a whole decimal number token (C's ``atof`` reads all of it)."""
    return _DECIMAL.fullmatch(word) is not None


def _only(word: str, allowed: str, message: str) -> str:
    """``word`` if each of its characters is in ``allowed``, else ValueError(message)."""
    if any(c not in allowed for c in word):
        raise ValueError(message)
    return word


def liggghts_float(word: str) -> float:
    """Read a number as LIGGGHTS' ``force->numeric`` does.

    Only digits, ``+ - . e E`` are allowed; the value is what C's ``atof`` reads, i.e. the
    longest leading number (``"0.5.3"`` is 0.5; ``"e"`` and ``""`` are 0.0).

    Raises
    ------
    ValueError
        With LIGGGHTS' message, for any other character.

    Examples
    --------
    >>> liggghts_float("0.5.3"), liggghts_float("1e")
    (0.5, 1.0)
    """
    return atof(_only(word, "0123456789+-.eE",
                        "Expected floating point parameter in input script or data file"))


def liggghts_int(word: str) -> int:
    """Read an integer as LIGGGHTS' ``force->inumeric`` (``atoi`` of digits and signs).

    The value wraps to 32 bits as glibc's ``atoi`` does (``"4294967297"`` is 1).

    Raises
    ------
    ValueError
        With LIGGGHTS' message, for any other character.
    """
    return atoi(_only(word, "0123456789+-",
                        "Expected integer parameter in input script or data file"))


def type_bounds(word: str, ntypes: int) -> tuple[int, int]:
    """Type range ``(lo, hi)`` of ``*``, ``i``, ``i*``, ``*j`` or ``i*j`` (``Force::bounds``).

    Each end is read with C's ``atoi`` (wrapped to 32 bits). Not range-checked; LIGGGHTS
    requires ``1 <= lo`` and ``hi <= ntypes``.
    """
    if "*" not in word:
        return atoi(word), atoi(word)
    head, tail = word.split("*", 1)
    return (atoi(head) if head else 1), (atoi(tail) if tail else ntypes)
