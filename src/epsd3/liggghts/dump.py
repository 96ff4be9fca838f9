"""LIGGGHTS 3.8.0 dump files: ``dump custom`` and ``dump local``, written as LIGGGHTS writes them.

The text layout is LIGGGHTS' own (``src/dump_custom.cpp``, ``src/dump_local.cpp``; checked
against files written by the Debian ``liggghts`` 3.8.0 binary)::

    ITEM: TIMESTEP
    0
    ITEM: NUMBER OF ATOMS            (dump local: NUMBER OF ENTRIES)
    1
    ITEM: BOX BOUNDS ff ff ff        (two boundary letters per dimension)
    -1 1                             ("%g %g" of lo and hi)
    -1 1
    -0.1 0.5
    ITEM: ATOMS id type x ...        (dump local: ENTRIES; every column name followed by a blank)
    1 1 0 ...                        (every value followed by a blank)

Values are printed with one C format per column: ``%d`` for integer columns and ``%g`` for
the others unless ``dump_modify format "..."`` gives one word per column (LIGGGHTS splits
the string at blanks and adds a blank after each). Python's ``%`` operator prints the C
conversions ``d i u o x X e E f F g G`` exactly as C's ``printf`` for int and double
arguments, so the text is LIGGGHTS' byte for byte. A conversion that does not fit the column
(``%d`` for a floating-point column, which C would print as garbage) is refused.

This module knows the layout, the formats, ``sort``, ``first``, ``every`` and the files; the
interpreter (:mod:`epsd3.liggghts.script`) supplies the column values.
"""

from __future__ import annotations

import os
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import BinaryIO

import numpy as np

from epsd3.errors import OutputError
from epsd3.lexer import Command

__all__ = ["CUSTOM_KEYWORDS", "Dump", "format_box_bounds", "parse_format_word", "resolve"]

#: ``dump custom`` attributes epsd3 provides, with True for LIGGGHTS' integer columns.
#: ``c_ID``, ``c_ID[N]`` (per-atom computes) and ``v_name`` (atom-style variables) are
#: floating-point columns as well.
CUSTOM_KEYWORDS: dict[str, bool] = {
    "id": True, "type": True, "mass": False, "x": False, "y": False, "z": False,
    "xs": False, "ys": False, "zs": False, "xu": False, "yu": False, "zu": False,
    "xsu": False, "ysu": False, "zsu": False, "ix": True, "iy": True, "iz": True,
    "vx": False, "vy": False, "vz": False, "fx": False, "fy": False, "fz": False,
    "density": False, "radius": False, "diameter": False,
    "omegax": False, "omegay": False, "omegaz": False,
    "tqx": False, "tqy": False, "tqz": False,
}

_CONVERSION = re.compile(r"%(?P<flags>[-+ #0]*)(?P<width>\d*)(?:\.(?P<prec>\d*))?"
                         r"(?P<length>hh|h|ll|l|L|q|j|z|t)?(?P<conv>[diouxXeEfFgG])")
_INT_CONV = frozenset("diouxX")


def parse_format_word(word: str, is_int: bool) -> str:
    """Check one C format word and return it as a Python ``%`` format.

    Parameters
    ----------
    word : str
        One word of a ``dump_modify format`` or ``thermo_modify format`` string, e.g.
        ``"%.17g"``, ``"%8d"``, ``"x=%g"``.
    is_int : bool
        The column holds integers (LIGGGHTS passes an ``int``) rather than doubles.

    Returns
    -------
    str
        The word with C length modifiers (``l``, ``ll``, ...) removed and literal text kept.

    Raises
    ------
    ValueError
        When the word has no or several conversions, or a conversion C cannot print the
        column's type with (the message says which).
    """
    parts = [m for m in re.finditer(r"%(?:%|[-+ #0]*\d*(?:\.\d*)?(?:hh|h|ll|l|L|q|j|z|t)?"
                                    r"[a-zA-Z]?)", word) if m.group() != "%%"]
    if len(parts) != 1:
        raise ValueError(f"format {word!r} must hold exactly one % conversion")
    m = _CONVERSION.fullmatch(parts[0].group())
    if m is None:
        raise ValueError(f"format {word!r}: {parts[0].group()!r} is not a C conversion epsd3 "
                         f"prints (d i u o x X e E f F g G)")
    if (m["conv"] in _INT_CONV) != is_int:
        kind = "an integer" if is_int else "a floating-point"
        raise ValueError(f"format {word!r} does not fit {kind} column (LIGGGHTS would print "
                         f"undefined values); use {'%d' if is_int else '%g or %.17g'}")
    prec = "" if m["prec"] is None else f".{m['prec']}"
    spec = f"%{m['flags']}{m['width']}{prec}{m['conv']}"
    return word[:parts[0].start()] + spec + word[parts[0].end():]


def format_box_bounds(boundary: str, lo: Sequence[float], hi: Sequence[float]) -> str:
    """The ``ITEM: BOX BOUNDS`` block of an orthogonal box.

    Parameters
    ----------
    boundary : str
        Six letters, lo and hi per dimension (``"ffffff"``), as ``Domain::boundary_string``.
    lo, hi : sequence of 3 floats
        Box bounds in m.
    """
    words = " ".join(boundary[2 * d:2 * d + 2] for d in range(3))
    return (f"ITEM: BOX BOUNDS {words}\n"
            + "".join(f"{float(lo[d]):g} {float(hi[d]):g}\n" for d in range(3)))


@dataclass(eq=False)
class Dump:
    """One ``dump ID group custom|local N file columns...`` with its ``dump_modify`` state.

    Parameters
    ----------
    dump_id, group, style : str
        ``style`` is ``"custom"`` or ``"local"``.
    every : int
        The ``N`` of the dump command (steps between outputs).
    filename : str
        As written; ``*`` is replaced by the step (one file per output).
    path : pathlib.Path
        ``filename`` resolved against the script's folder.
    columns : tuple of str
        The column words as written.
    int_columns : tuple of bool
        Which columns LIGGGHTS prints as integers.

    Attributes
    ----------
    every_variable : str or None
        ``dump_modify every v_name``: the equal-style variable giving the next output step.
    first : bool
        ``dump_modify first yes``.
    sort : None, "id" or int
        ``dump_modify sort``: off, by atom ID, or by column k (negative: descending).
    last_step : int
        Step of the last output (-1: none yet), as LIGGGHTS' ``last_dump``.
    next_step : int
        Step of the next output, as LIGGGHTS' ``next_dump`` (kept by the interpreter).
    written : list of pathlib.Path
        Files written so far.
    """

    dump_id: str
    group: str
    style: str
    every: int
    filename: str
    path: Path
    columns: tuple[str, ...]
    int_columns: tuple[bool, ...]
    every_variable: str | None = None
    first: bool = False
    sort: str | int | None = None
    append: bool = False
    pad: int = 0
    last_step: int = -1
    next_step: int = 0
    written: list[Path] = field(default_factory=list)
    _formats: tuple[str, ...] = ()
    _line: str = ""
    _file: BinaryIO | None = None

    def __post_init__(self) -> None:
        self.set_format(None)

    # ------------------------------------------------------------------ settings
    @property
    def multifile(self) -> bool:
        """One file per output step (``*`` in the file name)."""
        return "*" in self.filename

    def set_format(self, text: str | None) -> None:
        """``dump_modify format "..."`` (None or ``"none"``: LIGGGHTS' defaults).

        Raises
        ------
        ValueError
            "Dump_modify format string is too short", or a word that does not fit its
            column (see :func:`parse_format_word`).
        """
        if text is None or text == "none":
            words = ["%d" if is_int else "%g" for is_int in self.int_columns]
        else:
            words = [w for w in text.split(" ") if w]  # strtok(format, " ")
            if len(words) < len(self.columns):
                raise ValueError(f"Dump_modify format string is too short: {len(words)} "
                                 f"words for {len(self.columns)} columns")
        formats = []
        for k, (word, is_int) in enumerate(zip(words, self.int_columns, strict=False)):
            try:
                formats.append(parse_format_word(word, is_int))
            except ValueError as exc:
                raise ValueError(f"column {k + 1} ({self.columns[k]}): {exc}") from None
        self._formats = tuple(formats)
        self._line = "".join(f + " " for f in formats) + "\n"

    def modify(self, cmd: Command, words: Sequence[str]) -> None:
        """Apply the keywords of a ``dump_modify ID ...`` command.

        Supported: ``every N|v_name``, ``first yes|no``, ``format "..."|none``,
        ``sort off|id|N|-N``, ``append yes|no``, ``flush yes|no`` (epsd3 always writes
        whole files), ``pad N``.

        Raises
        ------
        ParseError
            For other keywords and malformed values, with the script line.
        """
        i = 0
        while i < len(words):
            key = words[i]
            if i + 1 >= len(words):
                raise cmd.error(f"Illegal dump_modify command: '{key}' needs a value")
            value = words[i + 1]
            if key == "every":
                if value.startswith("v_"):
                    self.every, self.every_variable = 0, value[2:]
                else:
                    n = cmd.to_int(value)
                    if n <= 0:
                        raise cmd.error("Illegal dump_modify command: every must be > 0")
                    self.every, self.every_variable = n, None
            elif key in ("first", "append", "flush"):
                if value not in ("yes", "no"):
                    raise cmd.error(f"Illegal dump_modify command: {key} takes yes or no")
                if key != "flush":
                    setattr(self, key, value == "yes")
            elif key == "format":
                try:
                    self.set_format(value)
                except ValueError as exc:  # LIGGGHTS prints whatever C makes of it
                    raise cmd.unsupported(f"dump_modify {self.dump_id} format: {exc}") from None
            elif key == "sort":
                if value == "off":
                    self.sort = None
                elif value == "id":
                    if self.style == "local":
                        raise cmd.error("Cannot use dump_modify sort id with dump local: it "
                                        "has no atom IDs; sort by a column number")
                    self.sort = "id"
                else:
                    k = cmd.to_int(value)
                    if k == 0 or abs(k) > len(self.columns):
                        raise cmd.error("Illegal dump_modify command: sort column out of range")
                    self.sort = k
            elif key == "pad":
                self.pad = cmd.to_int(value)
                if self.pad < 0:
                    raise cmd.error("Illegal dump_modify command: pad must be >= 0")
            else:
                raise cmd.unsupported(f"dump_modify keyword '{key}' is not supported by epsd3 "
                                f"(supported: every, first, format, sort, append, flush, pad)")
            i += 2

    # ------------------------------------------------------------------ files
    def open(self) -> None:
        """Open the single file at the first run (``DumpCustom::init_style``), once.

        The file is unbuffered: each frame goes to the operating system in one write
        (see :meth:`write`), so that nothing is left to fail when the file is closed.
        """
        if self.multifile or self._file is not None:
            return
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(self.path, "ab" if self.append else "wb", buffering=0)  # noqa: SIM115
        self.written.append(self.path)

    def close(self) -> None:
        """Close the file (``undump`` or the end of the script)."""
        if self._file is not None:
            self._file.close()
            self._file = None

    def write(self, step: int, boundary: str, lo: Sequence[float], hi: Sequence[float],
              values: Sequence[np.ndarray], ids: np.ndarray | None = None) -> None:
        """Write one snapshot.

        Parameters
        ----------
        step : int
            The timestep.
        boundary, lo, hi
            See :func:`format_box_bounds`.
        values : sequence of ndarray
            One array per column, all of the same length (atoms or entries), in output
            order before sorting.
        ids : ndarray of int, optional
            Atom IDs of the rows, for ``sort id``.
        """
        n = int(values[0].shape[0]) if values else 0
        order = None
        if self.sort == "id" and ids is not None:
            order = np.argsort(ids, kind="stable")
        elif isinstance(self.sort, int):
            col = values[abs(self.sort) - 1]
            order = np.argsort(col if self.sort > 0 else -col, kind="stable")
        cols: list[list] = []
        for arr, is_int in zip(values, self.int_columns, strict=True):
            a = arr if order is None else arr[order]
            cols.append(a.astype(np.int64).tolist() if is_int else a.astype(np.float64).tolist())
        count = "ENTRIES" if self.style == "local" else "ATOMS"
        header = (f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF {count}\n{n}\n"
                  + format_box_bounds(boundary, lo, hi)
                  + f"ITEM: {count} " + "".join(c + " " for c in self.columns) + "\n")
        line = self._line
        body = "".join(line % row for row in zip(*cols, strict=True))
        frame = (header + body).encode("utf-8", "surrogateescape")
        if self.multifile:
            stamp = f"{step:0{self.pad}d}" if self.pad else str(step)
            path = self.path.with_name(self.path.name.replace("*", stamp))
            path.parent.mkdir(parents=True, exist_ok=True)
            with open(path, "ab" if self.append else "wb", buffering=0) as fh:
                _write_frame(fh, frame, path, step)
            self.written.append(path)
        else:
            if self._file is None:
                self.open()
            assert self._file is not None
            _write_frame(self._file, frame, self.path, step)
        self.last_step = step


def _write_frame(fh: BinaryIO, frame: bytes, path: Path, step: int) -> None:
    """Write one whole frame to an unbuffered file, or none of it.

    A write that fails (a full disk, a quota) or is interrupted (Ctrl-C between two
    partial writes) is cut back to the end of the last complete frame; a failure is
    raised as :class:`~epsd3.errors.OutputError` naming the file, an interruption as it
    came.
    """
    start = fh.tell()
    try:
        view = memoryview(frame)
        while view:  # a raw write may take less than it was given
            view = view[fh.write(view):]
    except BaseException as exc:
        try:
            fh.truncate(start)
            fh.seek(start)
            kept = "it keeps its complete frames only"
        except OSError:
            kept = "it may end in a partial frame"
        if isinstance(exc, OSError):
            raise OutputError(f"cannot write dump file {path} at step {step} "
                              f"({exc.strerror or exc}); {kept}") from exc
        raise


def resolve(folder: str | os.PathLike[str], filename: str) -> Path:
    """A dump file name relative to the script's folder (absolute names are kept)."""
    p = Path(filename)
    return p if p.is_absolute() else Path(folder) / p
