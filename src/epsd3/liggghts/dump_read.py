"""Read LIGGGHTS ``dump custom`` and ``dump local`` files into arrays.

The reader of what :mod:`epsd3.liggghts.dump` writes, and of what LIGGGHTS 3.8.0 writes
(``DumpCustom::header_item``, ``DumpLocal::write_header``): frames of ::

    ITEM: TIMESTEP
    2200
    ITEM: NUMBER OF ATOMS                (dump local: NUMBER OF ENTRIES)
    6
    ITEM: BOX BOUNDS ff ff ff            (triclinic: BOX BOUNDS xy xz yz ff ff ff)
    0 0.05                               (triclinic: lo hi tilt)
    0 0.05
    0 0.05
    ITEM: ATOMS id vz omegay             (dump local: ENTRIES c_pl[1] c_pl[2] ...)
    1 -0.0297957 1.91498
    ...

Any column set is read, under the names the header gives (``id``, ``x``, ``c_cn[1]``,
``f_ID[2]``, ``v_name``); ``id type ix iy iz mol proc procp1`` of a ``dump custom`` become
int64 columns, every other column float64. Extra ``ITEM: X`` blocks between the time step
and the count (``ITEM: TIME``, ``ITEM: UNITS`` of newer LAMMPS) are skipped.

Several files make one dump: a name with ``*`` is every file whose name has the time step
in its place (LIGGGHTS' one file per output), read in step order; a sequence of names is
read in the order given, the frames then sorted by step (stable). A name ending in ``.gz``
is gzip-compressed text (LIGGGHTS writes those through ``gzip -6``).

Values are parsed with NumPy's correctly rounded decimal conversion: a value written with
``%.17g`` reads back as the same double (``tests/test_dump_read.py``). Each frame's block of
numbers is converted in one call; the line-by-line walk that names the offending line runs
only when the block does not parse.

A file cut short (the last frame empty or incomplete, as a killed cluster run leaves it)
raises :class:`~epsd3.errors.ParseError` with the file and line, unless
``allow_truncated=True``, which drops that frame with a :class:`DumpTruncatedWarning`.
"""

from __future__ import annotations

import os
import re
import warnings
import zlib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from epsd3.dem.simulation import Trajectory
from epsd3.errors import InputError, ParseError

__all__ = ["DumpFrame", "DumpTruncatedWarning", "dump_files", "dump_trajectory", "read_dump",
           "read_dump_text"]

#: ``dump custom`` columns that LIGGGHTS writes as integers (``%d``).
INT_COLUMNS = frozenset({"id", "type", "ix", "iy", "iz", "mol", "proc", "procp1"})

#: Trajectory field -> the three ``dump custom`` columns it is built from.
TRAJECTORY_COLUMNS = {
    "x": ("x", "y", "z"),
    "v": ("vx", "vy", "vz"),
    "omega": ("omegax", "omegay", "omegaz"),
    "force": ("fx", "fy", "fz"),
    "torque": ("tqx", "tqy", "tqz"),
}

_LABELS = {"ATOMS": "custom", "ENTRIES": "local"}
_STEP = re.compile(rb"-?\d+")

PathLike = str | os.PathLike[str]


class DumpTruncatedWarning(UserWarning):
    """A dump file ends in an incomplete frame, which was dropped (``allow_truncated=True``)."""


@dataclass(frozen=True)
class DumpFrame:
    """One ``ITEM: TIMESTEP`` block of a ``dump custom`` or ``dump local`` file.

    Attributes
    ----------
    step : int
        The time step.
    box : ndarray, shape (3, 2)
        ``lo hi`` of x, y, z in m, as written (``%g`` in LIGGGHTS: 6 significant digits).
    columns : dict of str to ndarray, each shape (rows,)
        The columns under their header names, in header order; int64 for the integer
        columns of a ``dump custom`` (:data:`INT_COLUMNS`), float64 otherwise.
    style : {"custom", "local"}
        ``ITEM: ATOMS`` (``dump custom``) or ``ITEM: ENTRIES`` (``dump local``).
    boundary : str
        The boundary words of the ``BOX BOUNDS`` line, e.g. ``"ff ff pp"``.
    tilt : ndarray of shape (3,) or None
        ``xy xz yz`` of a triclinic box, None for an orthogonal one.
    """

    step: int
    box: np.ndarray
    columns: dict[str, np.ndarray]
    style: str = "custom"
    boundary: str = ""
    tilt: np.ndarray | None = None

    @property
    def rows(self) -> int:
        """Number of atoms (``dump custom``) or entries (``dump local``)."""
        return next(iter(self.columns.values())).shape[0] if self.columns else 0


# ----------------------------------------------------------------------------- files
def dump_files(path: PathLike | Sequence[PathLike]) -> list[Path]:
    """The files of a dump: ``*`` expanded to the time steps present, in step order.

    Parameters
    ----------
    path : path-like or sequence of path-like
        One file, a LIGGGHTS multi-file name with ``*`` in the file name (``dump.*``,
        ``out/d_*.txt.gz``), or several of these.

    Raises
    ------
    InputError
        When a ``*`` name matches no file, or ``*`` is in a folder name.
    """
    if not isinstance(path, str | os.PathLike):
        return [f for p in path for f in dump_files(p)]
    p = Path(path)
    if "*" in str(p.parent):
        raise InputError(f"`path` {str(p)!r}: LIGGGHTS puts the step only in the file name; "
                         "a '*' in a folder name is not a dump file name")
    if "*" not in p.name:
        return [p]
    head, _, tail = p.name.partition("*")
    if "*" in tail:
        raise InputError(f"`path` {str(p)!r} has more than one '*' (LIGGGHTS replaces the "
                         "first by the step)")
    pattern = re.compile(re.escape(head) + r"(\d+)" + re.escape(tail))
    folder = p.parent
    try:
        names = os.listdir(folder if str(folder) else ".")
    except OSError as exc:
        raise InputError(f"cannot list the folder of dump {str(p)!r}: "
                         f"{exc.strerror or exc}") from None
    found = sorted((int(m[1]), name) for name in names if (m := pattern.fullmatch(name)))
    if not found:
        raise InputError(f"no dump file matches {str(p)!r} (LIGGGHTS writes one file per "
                         f"output step there, '*' replaced by the step)")
    return [folder / name for _, name in found]


def _read_bytes(path: Path, allow_truncated: bool) -> bytes:
    """The text of a dump file, decompressed when its name ends in ``.gz``."""
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise InputError(f"cannot read dump file {str(path)!r}: {exc.strerror or exc}") from None
    if not path.name.endswith(".gz"):
        return raw
    parts, rest = [], raw
    while rest:  # gzip members one after the other (``dump_modify append``) are one file
        dec = zlib.decompressobj(wbits=31)
        try:
            parts.append(dec.decompress(rest))
        except zlib.error as exc:
            raise ParseError(f"{path}: not a gzip file, or a damaged one ({exc}); dump files "
                             f"ending in .gz are read as gzip") from None
        if not dec.eof:
            if not allow_truncated:
                raise ParseError(f"{path}: the gzip stream ends early (a run stopped while "
                                 f"writing it?); allow_truncated=True keeps its complete "
                                 f"frames")
            break
        rest = dec.unused_data
    return b"".join(parts)


def read_dump(path: PathLike | Sequence[PathLike], *, allow_truncated: bool = False
              ) -> list[DumpFrame]:
    """Read a ``dump custom`` or ``dump local`` output: every frame of every file, by step.

    Parameters
    ----------
    path : path-like or sequence of path-like
        A dump file, a multi-file name with ``*`` (see :func:`dump_files`), or several;
        ``.gz`` files are decompressed.
    allow_truncated : bool, default False
        Drop an incomplete last frame of the last file with a :class:`DumpTruncatedWarning`
        instead of raising.

    Returns
    -------
    list of DumpFrame
        In step order (frames of one step keep their file order).

    Raises
    ------
    InputError
        A file that cannot be read, a ``*`` name that matches nothing.
    ParseError
        A malformed frame, naming the file and line: a header line that is not LIGGGHTS',
        a row with the wrong number of values, a value that is not a number, an integer
        column holding a fraction, an incomplete frame (see ``allow_truncated``).
    """
    files = dump_files(path)
    frames: list[DumpFrame] = []
    for k, f in enumerate(files):
        last = k == len(files) - 1
        frames += read_dump_text(_read_bytes(f, allow_truncated and last), name=str(f),
                                 allow_truncated=allow_truncated and last)
    if len(files) > 1:
        frames.sort(key=lambda fr: fr.step)
    return frames


def read_dump_text(text: str | bytes, *, name: str = "<string>", allow_truncated: bool = False
                   ) -> list[DumpFrame]:
    """Parse the text of one dump file (see :func:`read_dump`).

    Parameters
    ----------
    text : str or bytes
        The whole file.
    name : str, default "<string>"
        The file name used in error messages.
    allow_truncated : bool, default False
        As for :func:`read_dump`.
    """
    data = text.encode("utf-8", "surrogateescape") if isinstance(text, str) else bytes(text)
    return _Parser(data, name).frames(allow_truncated)


# ----------------------------------------------------------------------------- parsing
class _Truncated(Exception):  # noqa: N818 (internal signal, never escapes this module)
    """The text ends inside the frame that starts at line ``start`` (1-based)."""

    def __init__(self, start: int, what: str) -> None:
        super().__init__(what)
        self.start = start


@dataclass(frozen=True)
class _Head:
    """What the header of one frame says, and where its rows are: ``n`` lines from line
    ``line`` (1-based), bytes ``lo:hi`` of the text."""

    step: int
    bounds: np.ndarray
    style: str
    boundary: str
    names: list[str]
    line: int
    n: int
    lo: int
    hi: int


class _Parser:
    """One pass over a dump's bytes: header lines one by one, each frame's rows found with
    ``bytes.find``/``bytes.count`` and converted in blocks (no Python work per row)."""

    def __init__(self, data: bytes, name: str) -> None:
        self.data = data
        self.name = name
        self.pos = 0  # byte offset of the next line
        self.lineno = 1  # its 1-based number
        self.start = 1  # first line of the frame being read

    def error(self, line: int, message: str, text: bytes | None = None) -> ParseError:
        shown = None if text is None else text.decode("utf-8", "backslashreplace")
        return ParseError(message, path=self.name, line=line, text=shown)

    def next_line(self, what: str) -> tuple[int, bytes]:
        """The next whole line and its number; :class:`_Truncated` at the end of the text."""
        end = self.data.find(b"\n", self.pos)
        if end < 0:  # nothing left, or a last line without its newline (cut mid-line)
            raise _Truncated(self.start, what)
        line, text = self.lineno, self.data[self.pos:end].rstrip(b"\r")
        self.pos, self.lineno = end + 1, self.lineno + 1
        return line, text

    def frames(self, allow_truncated: bool) -> list[DumpFrame]:
        heads: list[_Head] = []
        while self.pos < len(self.data):
            if self.data[self.pos] in b" \t\r\n":  # blank lines between frames: tolerated
                end = self.data.find(b"\n", self.pos)
                if not self.data[self.pos:end if end >= 0 else None].strip():
                    self.pos = len(self.data) if end < 0 else end + 1
                    self.lineno += 1
                    continue
            self.start = self.lineno
            try:
                heads.append(self.header())
            except _Truncated as cut:
                message = (f"the last frame is incomplete ({cut}): the file ends inside it "
                           f"(a run stopped while writing?)")
                if not allow_truncated:
                    raise ParseError(f"{message}; allow_truncated=True drops it",
                                     path=self.name, line=cut.start) from None
                warnings.warn(f"{self.name}:{cut.start}: {message}; dropped it",
                              DumpTruncatedWarning, stacklevel=4)
                break
        values = self.convert(heads)
        return [DumpFrame(step=h.step, box=h.bounds[:, :2].copy(), columns=self.columns(h, v),
                          style=h.style, boundary=h.boundary,
                          tilt=h.bounds[:, 2].copy() if h.bounds.shape[1] == 3 else None)
                for h, v in zip(heads, values, strict=True)]

    def header(self) -> _Head:
        """The frame starting at the next line: its header checked line by line, its rows
        located."""
        line, text = self.next_line("empty")
        if text.strip() != b"ITEM: TIMESTEP":
            raise self.error(line, "expected 'ITEM: TIMESTEP' (a LIGGGHTS dump custom or dump "
                                   "local file starts every frame with it)", text)
        line, text = self.next_line("no time step")
        if not _STEP.fullmatch(text.strip()):
            raise self.error(line, "the time step is not an integer", text)
        step = int(text)
        while True:  # ITEM: TIME / UNITS / LABEL blocks of other writers, then NUMBER OF
            line, head = self.next_line("no 'ITEM: NUMBER OF' line")
            head = head.strip()
            if head.startswith(b"ITEM: NUMBER OF "):
                break
            if not head.startswith(b"ITEM: ") or head.startswith((b"ITEM: BOX", b"ITEM: ATOMS",
                                                                  b"ITEM: ENTRIES")):
                raise self.error(line, "expected 'ITEM: NUMBER OF ATOMS' or 'ITEM: NUMBER OF "
                                       "ENTRIES'", head)
            self.next_line(f"no value after {head.decode(errors='replace')}")
        label = head[len(b"ITEM: NUMBER OF "):].decode("ascii", "replace")
        if label not in _LABELS:
            raise self.error(line, f"unknown count 'NUMBER OF {label}' (ATOMS: dump custom, "
                                   f"ENTRIES: dump local)", head)
        count_line, text = self.next_line("no count")
        if not text.strip().isdigit():
            raise self.error(count_line, f"the number of {label.lower()} is not an integer "
                                         f">= 0", text)
        n = int(text)
        line, text = self.next_line("no 'ITEM: BOX BOUNDS' line")
        box_head = text.split()
        if box_head[:3] != [b"ITEM:", b"BOX", b"BOUNDS"]:
            raise self.error(line, "expected 'ITEM: BOX BOUNDS' after the count", text)
        triclinic = box_head[3:6] == [b"xy", b"xz", b"yz"]
        bounds = np.empty((3, 3 if triclinic else 2))
        for d in range(3):
            line, text = self.next_line("box bounds missing")
            words = text.split()
            try:
                if len(words) != bounds.shape[1]:
                    raise ValueError
                bounds[d] = [float(w) for w in words]
            except ValueError:
                raise self.error(line, f"expected {bounds.shape[1]} numbers (box "
                                       f"{'lo hi tilt' if triclinic else 'lo hi'})",
                                 text) from None
        line, text = self.next_line(f"no 'ITEM: {label}' header")
        words = text.split()
        if words[:2] != [b"ITEM:", label.encode()]:
            raise self.error(line, f"expected the column header 'ITEM: {label} ...'", text)
        names = [w.decode("utf-8", "surrogateescape") for w in words[2:]]
        if len(set(names)) != len(names):
            raise self.error(line, "a column name appears twice in the header", text)
        lo, first = self.pos, self.lineno
        nxt = self.data.find(b"\nITEM: ", lo - 1)  # rows never hold "ITEM:"
        # the rows end before the next header, or with the last whole line of the text
        hi = nxt + 1 if nxt >= 0 else self.data.rfind(b"\n", lo - 1) + 1
        rows = self.data.count(b"\n", lo, hi)
        if rows < n:
            if nxt < 0:
                raise _Truncated(self.start, f"{n} {label.lower()} announced at line "
                                             f"{count_line}, {rows} written")
            raise self.error(first + rows, f"a frame header where row {rows + 1} of {n} was "
                                           f"expected: the frame has fewer rows than its count")
        if rows > n:  # the next frame is read from the line after the last row (and fails)
            hi = lo
            for _ in range(n):
                hi = self.data.index(b"\n", hi) + 1
        self.pos, self.lineno = hi, first + n
        boundary = b" ".join(box_head[6 if triclinic else 3:]).decode("ascii", "replace")
        return _Head(step, bounds, _LABELS[label], boundary, names, first, n, lo, hi)

    def convert(self, heads: list[_Head]) -> list[np.ndarray]:
        """Each frame's values as a (columns, rows) array."""
        out = []
        for h in heads:
            width = len(h.names)
            values = _numbers(memoryview(self.data)[h.lo:h.hi], h.n, width) if h.n else None
            if values is None and h.n:
                raise self.bad_row(h)
            out.append(np.empty((width, 0)) if values is None else values)
        return out

    def columns(self, head: _Head, values: np.ndarray) -> dict[str, np.ndarray]:
        """The columns of one frame from its (columns, rows) values."""
        columns: dict[str, np.ndarray] = {}
        for k, name in enumerate(head.names):
            col = np.ascontiguousarray(values[k])
            if head.style == "custom" and name in INT_COLUMNS:
                ints = col.astype(np.int64)
                bad = np.flatnonzero(ints != col)
                if bad.size:
                    raise self.error(head.line + int(bad[0]), f"column {name!r} holds "
                                     f"{float(col[bad[0]])!r}, not an integer",
                                     self.row(head, int(bad[0])))
                col = ints
            columns[name] = col
        return columns

    def row(self, head: _Head, k: int) -> bytes:
        """Row ``k`` (0-based) of a frame, as written."""
        return self.data[head.lo:head.hi].split(b"\n")[k].rstrip(b"\r")

    def bad_row(self, head: _Head) -> ParseError:
        """The error for the first row of a frame that does not parse."""
        width = len(head.names)
        for k, text in enumerate(self.data[head.lo:head.hi].split(b"\n")[:head.n]):
            words = text.split()
            if len(words) != width:
                return self.error(head.line + k, f"{len(words)} values in a row of {width} "
                                                 f"columns", text)
            for j, w in enumerate(words):
                if _number(w) is None:
                    return self.error(head.line + k, f"value {j + 1} "
                                      f"({w.decode(errors='replace')!r}) is not a number", text)
        return self.error(head.line, "the rows do not parse as numbers")


def _number(word: bytes) -> float | None:
    """One word as C's ``strtod`` reads a whole word (None when it is not a number)."""
    if b"_" in word:  # Python's float() takes digit separators, C does not
        return None
    try:
        return float(word)
    except ValueError:
        return None


def _numbers(block: memoryview, rows: int, width: int) -> np.ndarray | None:
    """The (width, rows) values of ``rows`` lines of ``width`` numbers (None: they are not).

    With pyarrow installed (``pip install epsd3[parquet]``), its multithreaded CSV reader
    converts the block; else, or when it refuses the block (several blanks between values,
    e.g. ``dump_modify format "%12g ..."``), ``numpy.fromstring`` does. Both convert a word
    to the nearest double (as :func:`float` does), so the two give the same bits
    (``tests/test_dump_read.py`` checks it).
    """
    values = _arrow_numbers(block, rows, width)
    if values is not None:
        return values
    with warnings.catch_warnings():  # NumPy < 2.4 warns where a word is not a number
        warnings.simplefilter("error", DeprecationWarning)
        try:
            flat = np.fromstring(bytes(block), dtype=np.float64, sep=" ")
        except (ValueError, DeprecationWarning):
            return None
    if flat.size != rows * width:
        return None
    return flat.reshape(rows, width).T


def _arrow_numbers(block: memoryview, rows: int, width: int) -> np.ndarray | None:
    """:func:`_numbers` by pyarrow's CSV reader (None: not installed, or it refused)."""
    try:
        import pyarrow as pa
        import pyarrow.csv as pcsv
    except ImportError:
        return None
    try:
        table = pcsv.read_csv(
            pa.py_buffer(block),
            read_options=pcsv.ReadOptions(autogenerate_column_names=True),
            parse_options=pcsv.ParseOptions(delimiter=" ", quote_char=False, double_quote=False,
                                            escape_char=False, ignore_empty_lines=False),
            convert_options=pcsv.ConvertOptions(
                column_types={f"f{k}": pa.float64() for k in range(width)}, null_values=[],
                strings_can_be_null=False, quoted_strings_can_be_null=False))
    except (pa.ArrowInvalid, pa.ArrowTypeError):
        return None
    extra = table.num_columns - width  # LIGGGHTS ends each row with a blank: an empty field
    if table.num_rows != rows or extra not in (0, 1):
        return None
    if extra and not all(v == "" for v in table.column(width).unique().to_pylist()):
        return None
    out = np.empty((width, rows))
    for k in range(width):
        out[k] = table.column(k).to_numpy()
    return out


# ----------------------------------------------------------------------------- trajectory
def dump_trajectory(path_or_frames: PathLike | Sequence[PathLike] | Sequence[DumpFrame], *,
                    sort: bool = True, dt: float | None = None,
                    allow_truncated: bool = False) -> Trajectory:
    """A :class:`~epsd3.dem.simulation.Trajectory` from ``dump custom`` frames.

    The arrays are those :meth:`Simulation.run <epsd3.dem.simulation.Simulation.run>`
    returns, so a LIGGGHTS run and an epsd3 run of one scene compare element by element.

    Parameters
    ----------
    path_or_frames : path-like, sequence of path-like, or sequence of DumpFrame
        A dump (as for :func:`read_dump`) or frames already read.
    sort : bool, default True
        Order each frame's rows by atom ``id`` (needs the ``id`` column), which is the
        particle order of a :class:`~epsd3.dem.simulation.Simulation` whose ids are 1..n in
        creation order. False keeps the rows as written.
    dt : float, optional
        Time step in s: ``t = step * dt``. Without it ``t`` is NaN (a dump has no time).
    allow_truncated : bool, default False
        As for :func:`read_dump`.

    Returns
    -------
    Trajectory
        ``step`` (k,); ``t`` (k,) in s; ``x, v, omega, force, torque`` (k, 3, n) from the
        columns ``x y z``, ``vx vy vz``, ``omegax omegay omegaz``, ``fx fy fz``,
        ``tqx tqy tqz`` (NaN where the dump lacks a column); ``n_contacts`` (k,)
        is -1 (a ``dump custom`` does not count contacts).

    Raises
    ------
    InputError
        No frames, a ``dump local`` frame, none of the columns above, different atoms or
        columns in two frames
        (a run that inserts or loses particles), ``sort=True`` without an ``id`` column,
        an atom id twice in one frame, a negative ``dt``.
    """
    if isinstance(path_or_frames, str | os.PathLike) or not all(
            isinstance(f, DumpFrame) for f in path_or_frames):
        frames = read_dump(path_or_frames, allow_truncated=allow_truncated)  # type: ignore[arg-type]
    else:
        frames = list(path_or_frames)  # type: ignore[arg-type]
    if not frames:
        raise InputError("`path_or_frames` holds no frames: nothing to make a trajectory of")
    if dt is not None and not (np.isfinite(dt) and dt > 0):
        raise InputError(f"`dt` must be a finite time step > 0 in s, got {dt!r}")
    first = frames[0]
    if first.style != "custom":
        raise InputError("`path_or_frames` is a dump local (ITEM: ENTRIES): it has no atoms; "
                         "a trajectory is read from a dump custom")
    present = [(f, c, name) for f, cols in TRAJECTORY_COLUMNS.items()
               for c, name in enumerate(cols) if name in first.columns]
    if not present:
        raise InputError(f"the dump has none of the columns x y z, vx vy vz, omegax omegay "
                         f"omegaz, fx fy fz, tqx tqy tqz (it has: {' '.join(first.columns)})")
    if sort and "id" not in first.columns:
        raise InputError("`sort=True` orders rows by atom id, and the dump has no id column; "
                         "add id to the dump or pass sort=False")
    k, n = len(frames), first.rows
    arrays = {f: np.full((k, 3, n), np.nan) for f in TRAJECTORY_COLUMNS}
    ids0: np.ndarray | None = None
    for r, fr in enumerate(frames):
        if fr.style != "custom" or list(fr.columns) != list(first.columns) or fr.rows != n:
            raise InputError(f"the frame of step {fr.step} has other columns or "
                             f"{fr.rows} atoms instead of {n}: a trajectory needs the same "
                             f"atoms and columns in every frame")
        order = None
        if "id" in fr.columns:
            ids = fr.columns["id"]
            if sort:
                order = np.argsort(ids, kind="stable")
                ids = ids[order]
                if n > 1 and np.any(ids[1:] == ids[:-1]):
                    dup = int(ids[1:][ids[1:] == ids[:-1]][0])
                    raise InputError(f"atom id {dup} appears twice in the frame of step "
                                     f"{fr.step}")
            if ids0 is None:
                ids0 = ids
            elif not np.array_equal(ids, ids0):
                raise InputError(f"the atoms of step {fr.step} are not those of step "
                                 f"{first.step}: a trajectory needs the same atoms in every "
                                 f"frame (a run that inserts or loses particles)")
        for field_name, c, name in present:
            col = fr.columns[name]
            arrays[field_name][r, c] = col if order is None else col[order]
    steps = np.array([fr.step for fr in frames], dtype=np.int64)
    t = steps * float(dt) if dt is not None else np.full(k, np.nan)
    return Trajectory(step=steps, t=t, n_contacts=np.full(k, -1, dtype=np.int64), **arrays)
