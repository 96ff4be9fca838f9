"""Decks, runs, stored LIGGGHTS outputs and checks: what every validation case shares.

A case runs one or more LIGGGHTS input decks, ``validation/liggghts/<deck>/in.<deck>``. Each
deck is run from the same file by both programs, each in a scratch copy of its folder:

* by epsd3, with :func:`epsd3.liggghts.script.run_script` (what ``epsd3 run in.<deck>`` does);
* by ``liggghts -in in.<deck>`` when the binary is available. Its dump files and its thermo
  output are then stored next to the deck as CSV (``<dump stem>.csv``, ``thermo.csv``: one
  row per atom and dumped step, the printed digits copied verbatim) and the run is recorded
  in ``validation/liggghts/runs.json`` (LIGGGHTS banner, date, wall time). Without the
  binary, or with ``--no-liggghts``, the stored files are used instead. Files a deck writes
  with ``write_dump`` (a case's ``snapshots``) are stored gzip-compressed (``<stem>.csv.gz``).

Both runs are read back by the same code (:class:`Frames`) and measured by the same
functions; the epsd3 :class:`~epsd3.dem.simulation.Simulation` of the deck supplies the scene
(walls, gravity, property tables) to the measurements of either run.
"""

from __future__ import annotations

import datetime
import gzip
import io
import json
import re
import shutil
import subprocess
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from epsd3.dem.simulation import Simulation, Trajectory
from epsd3.liggghts.script import run_script

ROOT = Path(__file__).resolve().parent.parent
STORE = ROOT / "validation" / "liggghts"
RUNS = STORE / "runs.json"

__all__ = ["ROOT", "STORE", "CaseReport", "Check", "Context", "DeckRun", "Frames", "fmt",
           "run_deck", "shorten", "trajectory"]


# ----------------------------------------------------------------------------- context
@dataclass
class Context:
    """How the report runs.

    Attributes
    ----------
    quick : bool
        Short smoke runs: each deck runs its first ``quick_steps`` only (LIGGGHTS, when it
        runs, always runs the whole deck, whose outputs are stored).
    liggghts : str or None
        The LIGGGHTS binary, or None to use the stored outputs.
    figures : pathlib.Path
        Folder of the PNG figures.
    log : callable
        Progress messages.
    """

    quick: bool
    liggghts: str | None
    figures: Path
    log: Callable[[str], None] = print
    runs: list[DeckRun] = field(default_factory=list)

    def figure(self, fig, name: str) -> str:
        """Save ``fig`` as ``<figures>/<name>.png`` and close it; returns the file name.

        100 dpi, reduced to a 96-colour palette (median cut, no dithering): a third of the
        bytes of matplotlib's true-colour file and no visible difference for line plots.
        """
        import matplotlib.pyplot as plt
        from PIL import Image  # Pillow comes with matplotlib

        self.figures.mkdir(parents=True, exist_ok=True)
        buf = io.BytesIO()
        fig.savefig(buf, dpi=100, format="png")
        plt.close(fig)
        image = Image.open(buf).convert("RGB").quantize(colors=96, method=0, dither=0)
        image.save(self.figures / f"{name}.png", optimize=True)
        return f"{name}.png"


# ----------------------------------------------------------------------------- frames
@dataclass(frozen=True)
class Frames:
    """Dumped (or thermo) rows as numbers.

    Attributes
    ----------
    columns : tuple of str
        Column names (dump keywords, or LIGGGHTS' thermo header).
    step : ndarray of int, shape (k,)
        The steps.
    data : ndarray, shape (k, n, c)
        Values per step, atom (1 for thermo) and column.
    """

    columns: tuple[str, ...]
    step: NDArray[np.int64]
    data: NDArray[np.float64]

    def __getitem__(self, name: str) -> NDArray[np.float64]:
        """One column, shape (k, n)."""
        return self.data[:, :, self.columns.index(name)]

    def has(self, name: str) -> bool:
        return name in self.columns

    def upto(self, step: int) -> Frames:
        """The rows with step <= ``step``."""
        keep = self.step <= step
        return Frames(self.columns, self.step[keep], self.data[keep])

    @classmethod
    def from_tokens(cls, columns: Sequence[str],
                    rows: Sequence[tuple[int, Sequence[Sequence[str]]]]) -> Frames:
        steps = np.array([s for s, _ in rows], dtype=np.int64)
        data = np.array([[[float(v) for v in atom] for atom in atoms] for _, atoms in rows],
                        dtype=np.float64).reshape(len(rows), -1, len(columns))
        return cls(tuple(columns), steps, data)

    @classmethod
    def read_csv(cls, path: Path) -> Frames:
        """A CSV written by :func:`write_csv` (gzip-compressed when ``path`` ends in ``.gz``)."""
        data = path.read_bytes()
        lines = (gzip.decompress(data) if path.suffix == ".gz" else data).decode().splitlines()
        columns = lines[0].split(",")[1:]
        table = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
        steps = table[:, 0].astype(np.int64)
        first = np.flatnonzero(np.r_[True, steps[1:] != steps[:-1]])
        n = int(np.diff(np.r_[first, steps.size]).max()) if steps.size else 0
        return cls(tuple(columns), steps[first], table[:, 1:].reshape(first.size, n, -1))


def parse_dump(path: Path) -> tuple[list[str], list[tuple[int, list[list[str]]]]]:
    """The columns and the per-step atom rows (as printed) of a ``dump custom`` file."""
    lines = path.read_text().splitlines()
    rows, columns, k = [], [], 0
    while k < len(lines):
        if lines[k].startswith("ITEM: TIMESTEP"):
            step = int(lines[k + 1])
            n = int(lines[k + 3])
            columns = lines[k + 8].split()[2:]
            rows.append((step, [line.split() for line in lines[k + 9:k + 9 + n]]))
            k += 9 + n
        else:
            k += 1
    return columns, rows


def parse_log_thermo(text: str) -> tuple[list[str], list[tuple[int, list[list[str]]]]]:
    """The thermo header and rows (as printed) of a LIGGGHTS log (all runs, in order)."""
    header: list[str] = []
    rows: list[tuple[int, list[list[str]]]] = []
    inside = False
    for line in text.splitlines():
        words = line.split()
        if words and words[0] == "Step":
            header, inside = words, True
        elif line.startswith("Loop time"):
            inside = False
        elif inside and len(words) == len(header):
            rows.append((int(words[0]), [words]))
    return header, _once_per_step(rows)


def _once_per_step(rows: list[tuple[int, list[list[str]]]]) -> list[tuple[int, list[list[str]]]]:
    """The thermo rows without the first row of each later run (it repeats the last step)."""
    return [row for k, row in enumerate(rows) if k == 0 or row[0] != rows[k - 1][0]]


def write_csv(path: Path, columns: Sequence[str],
              rows: Sequence[tuple[int, Sequence[Sequence[str]]]]) -> None:
    """``step,<columns>`` and one line per atom and step, the values as printed.

    A ``path`` ending in ``.gz`` is written gzip-compressed (no time stamp: the same rows give
    the same bytes).
    """
    out = ["step," + ",".join(columns)]
    out += [f"{step}," + ",".join(atom) for step, atoms in rows for atom in atoms]
    text = "\n".join(out) + "\n"
    if path.suffix == ".gz":
        path.write_bytes(gzip.compress(text.encode(), mtime=0))
    else:
        path.write_text(text)


def trajectory(frames: Frames, dt: float) -> Trajectory:
    """A :class:`~epsd3.dem.simulation.Trajectory` from dumped columns.

    Components a deck does not dump (the motion of its scene has none) are zero;
    ``n_contacts`` is not dumped and is left at zero.
    """
    k, n = frames.data.shape[:2]

    def vec(names: tuple[str, str, str]) -> np.ndarray:
        return np.stack([frames[c] if frames.has(c) else np.zeros((k, n)) for c in names],
                        axis=1)

    return Trajectory(frames.step.copy(), frames.step * dt, vec(("x", "y", "z")),
                      vec(("vx", "vy", "vz")), vec(("omegax", "omegay", "omegaz")),
                      vec(("fx", "fy", "fz")), vec(("tqx", "tqy", "tqz")),
                      np.zeros(k, dtype=np.int64))


def max_relative_difference(a: Frames, b: Frames) -> float:
    """``max |a - b| / max |b|`` over every column (each scaled by its own maximum)."""
    if a.columns != b.columns or not np.array_equal(a.step, b.step) or a.data.shape != b.data.shape:
        raise ValueError("the two runs dumped different columns or steps")
    if a.data.size == 0:
        return 0.0
    scale = np.abs(b.data).max(axis=(0, 1))
    scale[scale == 0.0] = 1.0
    return float((np.abs(a.data - b.data) / scale).max())


# ----------------------------------------------------------------------------- runs
@dataclass
class DeckRun:
    """One deck run by epsd3 and by LIGGGHTS (live or stored).

    Attributes
    ----------
    name : str
        The deck, ``validation/liggghts/<name>/in.<name>``.
    steps, full_steps : int
        Steps epsd3 ran, and the deck's ``run`` length.
    sim : Simulation
        The epsd3 simulation of the deck after its run.
    epsd3, liggghts : dict of str to Frames
        Per stored file stem (``traj``, ``thermo``, ...); LIGGGHTS rows only up to ``steps``.
    seconds_epsd3, seconds_liggghts : float
        Wall times of the two runs (LIGGGHTS: of the stored run, when not live).
    liggghts_live : bool
    liggghts_version : str
        LIGGGHTS' banner line.
    liggghts_date : str
        When the LIGGGHTS outputs were made (ISO date).
    """

    name: str
    steps: int
    full_steps: int
    sim: Simulation
    epsd3: dict[str, Frames]
    liggghts: dict[str, Frames]
    seconds_epsd3: float
    seconds_liggghts: float
    liggghts_live: bool
    liggghts_version: str
    liggghts_date: str

    @property
    def dt(self) -> float:
        return self.sim.dt

    @property
    def command(self) -> str:
        return f"cd validation/liggghts/{self.name} && liggghts -in in.{self.name}"

    def agreement(self, stems: Sequence[str] | None = None) -> float:
        """Max relative difference epsd3 vs LIGGGHTS over the files ``stems`` (all dumps)."""
        stems = [s for s in self.epsd3 if s != "thermo"] if stems is None else stems
        return max(max_relative_difference(self.epsd3[s], self.liggghts[s]) for s in stems)

    def both(self, stem: str) -> list[tuple[str, Frames]]:
        """``[("epsd3", frames), ("LIGGGHTS", frames)]`` of one file."""
        return [("epsd3", self.epsd3[stem]), ("LIGGGHTS", self.liggghts[stem])]


RUN = re.compile(r"^run\s+(\d+)\s*$", flags=re.M)


def deck_files(text: str) -> tuple[list[str], bool, int]:
    """The ``dump custom`` files, whether there is thermo output, and the steps of all runs.

    A validation deck runs straight through: one or more ``run N`` lines (no loops), the
    steps adding up.
    """
    dumps = [w[5] for w in (line.split() for line in text.splitlines())
             if len(w) > 5 and w[0] == "dump" and w[3] == "custom"]
    runs = RUN.findall(text)
    if not runs or re.search(r"^(jump|label)\s", text, flags=re.M):
        raise ValueError("a validation deck has `run N` lines and no loop")
    return dumps, "thermo_style" in text, sum(int(n) for n in runs)


def shorten(text: str, steps: int) -> str:
    """The deck with its ``run N`` lines cut so that they run the first ``steps`` only."""
    left = steps

    def cut(match: re.Match) -> str:
        nonlocal left
        n = min(int(match[1]), left)
        left -= n
        return f"run {n}"

    return RUN.sub(cut, text)


def _scratch(folder: Path, text: str, name: str, into: Path) -> Path:
    into.mkdir(parents=True)
    for f in folder.iterdir():
        if f.suffix == ".data":
            shutil.copy(f, into / f.name)
    (into / f"in.{name}").write_text(text)
    return into / f"in.{name}"


def _record(name: str, entry: dict) -> None:
    runs = json.loads(RUNS.read_text()) if RUNS.exists() else {}
    runs[name] = entry
    RUNS.write_text(json.dumps(dict(sorted(runs.items())), indent=1) + "\n")


def _run_liggghts(binary: str, name: str, text: str, tmp: Path, dumps: list[str],
                  thermo: bool, snapshots: Sequence[str]) -> None:
    """Run the whole deck with LIGGGHTS and store its outputs next to the deck."""
    deck = _scratch(STORE / name, text, name, tmp / "liggghts")
    start = time.perf_counter()
    done = subprocess.run([binary, "-in", deck.name, "-log", "log.liggghts", "-echo", "none"],
                          cwd=deck.parent, capture_output=True, text=True, timeout=3600)
    seconds = time.perf_counter() - start
    if done.returncode != 0 or "ERROR" in done.stdout:
        raise RuntimeError(f"liggghts failed on {name}:\n{done.stdout[-3000:]}")
    banner = next((line.strip() for line in done.stdout.splitlines()
                   if line.startswith("LIGGGHTS (")), "LIGGGHTS (version unknown)")
    for dump in dumps:
        columns, rows = parse_dump(deck.parent / dump)
        write_csv(STORE / name / f"{Path(dump).stem}.csv", columns, rows)
    for snap in snapshots:
        columns, rows = parse_dump(deck.parent / snap)
        write_csv(STORE / name / f"{Path(snap).stem}.csv.gz", columns, rows)
    if thermo:
        header, rows = parse_log_thermo((deck.parent / "log.liggghts").read_text())
        write_csv(STORE / name / "thermo.csv", header, rows)
    _record(name, {"liggghts": banner, "date": datetime.date.today().isoformat(),
                   "seconds": round(seconds, 3), "command": f"liggghts -in in.{name}"})


def run_deck(name: str, ctx: Context, *, quick_steps: int | None = None,
             snapshots: Sequence[str] = ()) -> DeckRun:
    """Run deck ``name`` with epsd3 (in quick mode its first ``quick_steps``) and LIGGGHTS.

    Parameters
    ----------
    name : str
        The deck folder under ``validation/liggghts``.
    ctx : Context
    quick_steps : int, optional
        The prefix epsd3 runs with ``--quick`` (default: the whole deck).
    snapshots : sequence of str
        Files the deck writes with ``write_dump ... custom`` at its end: read like dumps
        (under their stem), LIGGGHTS' stored as ``<stem>.csv.gz``; in a shortened run epsd3's
        are empty.
    """
    text = (STORE / name / f"in.{name}").read_text()
    dumps, thermo, full = deck_files(text)
    steps = quick_steps if ctx.quick and quick_steps is not None else full
    short = shorten(text, steps)
    with tempfile.TemporaryDirectory(prefix=f"epsd3-{name}-") as tmp:
        deck = _scratch(STORE / name, short, name, Path(tmp) / "epsd3")
        ctx.log(f"  {name}: epsd3 run ({steps} steps)")
        start = time.perf_counter()
        result = run_script(deck, log=io.StringIO())
        seconds = time.perf_counter() - start
        ours = {}
        for dump in [*dumps, *snapshots]:
            if (deck.parent / dump).exists():
                columns, rows = parse_dump(deck.parent / dump)
                if rows:  # a file opened by a dump whose first output step was not reached
                    ours[Path(dump).stem] = Frames.from_tokens(columns, rows)
        if thermo:
            rows = _once_per_step([(int(r[0]), [[repr(float(v)) for v in r]])
                                   for block in result.thermo for r in block.rows])
            ours["thermo"] = Frames.from_tokens(result.thermo[0].header, rows)
        if ctx.liggghts is not None:
            ctx.log(f"  {name}: liggghts -in in.{name}")
            _run_liggghts(ctx.liggghts, name, text, Path(tmp), dumps, thermo, snapshots)
    theirs = {}
    stored = {Path(d).stem: ".csv" for d in dumps}
    stored |= {Path(s).stem: ".csv.gz" for s in snapshots}
    if thermo:
        stored["thermo"] = ".csv"
    for stem, suffix in stored.items():
        theirs[stem] = Frames.read_csv(STORE / name / f"{stem}{suffix}").upto(steps)
        if stem not in ours:  # a dump epsd3's shortened run never reached
            ours[stem] = Frames(theirs[stem].columns, theirs[stem].step[:0],
                                theirs[stem].data[:0])
    entry = json.loads(RUNS.read_text())[name]
    if result.simulation is None:
        raise RuntimeError(f"deck {name} has no run")
    run = DeckRun(name, steps, full, result.simulation, ours, theirs, seconds,
                  float(entry["seconds"]), ctx.liggghts is not None, entry["liggghts"],
                  entry["date"])
    ctx.runs.append(run)
    return run


# ----------------------------------------------------------------------------- checks
def fmt(x: float | None, unit: str = "") -> str:
    """A number with 6 significant digits (and its unit), or a dash; exponents as ``e-5``."""
    if x is None:
        return "—"
    text = f"{x:.6g}"
    if "e" in text:
        mant, exp = text.split("e")
        text = f"{mant}e{int(exp)}"
    return f"{text} {unit}".strip()


def _relative(x: float, percent: bool) -> str:
    """A relative difference or tolerance: in % (3 digits) or as a number (2 digits)."""
    if x == 0.0:
        return "0"
    if percent:
        return f"{100 * x:.3g} %"
    mant, exp = f"{x:.1e}".split("e")
    return f"{mant.rstrip('0').rstrip('.')}e{int(exp)}"


@dataclass(frozen=True)
class Check:
    """One row of a case's table: measured values against a reference, with a tolerance.

    Attributes
    ----------
    quantity : str
    reference : str
        What the values are compared with (an analytic expression, a bound, the other code).
    expected : float or None
        The reference value (None when epsd3 and LIGGGHTS are compared with each other).
    epsd3, liggghts : float or None
        The measured values (None: not measured in this mode).
    tolerance : float or None
        None: information only, no pass/fail.
    kind : {"rel", "abs", "max", "min", "agree"}
        ``rel``: ``|x / expected - 1| <= tolerance``; ``abs``: ``|x - expected| <=
        tolerance``; ``max``: ``x <= tolerance`` (an upper bound); ``min``: ``x >=
        tolerance`` (a lower bound); ``agree``: ``difference`` is the measured
        epsd3-vs-LIGGGHTS difference.
    unit : str
    why : str
        Why the tolerance is what it is (markdown).
    difference : float or None
        Measured; derived from the values unless given (``agree``).
    """

    quantity: str
    reference: str
    expected: float | None
    epsd3: float | None
    liggghts: float | None
    tolerance: float | None
    kind: str = "rel"
    unit: str = ""
    why: str = ""
    difference: float | None = None

    def __post_init__(self) -> None:
        if self.kind not in ("rel", "abs", "max", "min", "agree"):
            raise ValueError(f"unknown check kind {self.kind!r}")
        if self.difference is not None or self.kind == "agree":
            return
        values = [v for v in (self.epsd3, self.liggghts) if v is not None]
        if not values:
            return
        if self.kind == "max":
            diff = max(values)
        elif self.kind == "min":
            diff = min(values)
        elif self.kind == "abs":
            diff = max(abs(v - self.expected) for v in values)
        else:
            diff = max(abs(v / self.expected - 1.0) for v in values)
        object.__setattr__(self, "difference", float(diff))

    @property
    def passed(self) -> bool | None:
        """True/False, or None (information only, or not measured in this mode)."""
        if self.tolerance is None or self.difference is None:
            return None
        if self.kind == "min":
            return bool(self.difference >= self.tolerance)
        return bool(self.difference <= self.tolerance)

    def row(self) -> str:
        """The Markdown table row."""
        tol_txt = diff_txt = "—"
        if self.kind == "rel":
            percent = self.tolerance is None or self.tolerance >= 1e-3
            if self.tolerance is not None:
                tol_txt = _relative(self.tolerance, percent)
            if self.difference is not None:
                diff_txt = _relative(self.difference, percent)
        elif self.kind == "agree":
            tol_txt = f"{fmt(self.tolerance)} of each column's max"
            diff_txt = fmt(self.difference)
        else:
            if self.tolerance is not None:
                bound = {"max": "≤ ", "min": "≥ "}.get(self.kind, "")
                tol_txt = bound + fmt(self.tolerance, self.unit)
            diff_txt = fmt(self.difference, self.unit)
        result = {True: "PASS", False: "**FAIL**", None: "—"}[self.passed]
        if self.tolerance is not None and self.difference is None:
            result = "not run (`--quick`)"
        expected = fmt(self.expected, self.unit) if self.kind not in ("max", "min") else "—"
        cells = [self.quantity, self.reference, expected, fmt(self.epsd3, self.unit),
                 fmt(self.liggghts, self.unit), tol_txt, diff_txt, result]
        return "| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |"


HEADER = ("| quantity | reference | expected | epsd3 | LIGGGHTS | tolerance | difference | "
          "result |\n|---|---|---|---|---|---|---|---|")


@dataclass
class CaseReport:
    """What a case hands to the report.

    Attributes
    ----------
    key, title : str
        Anchor/CLI name and section title.
    body : str
        Markdown before the figure: the setup, the analytic solution and its source.
    figure, caption : str
        PNG file name (in the figure folder) and its caption.
    checks : list of Check
    notes : str
        Markdown after the table (tolerance reasons are added from the checks).
    decks : list of DeckRun
    seconds : float
        Wall time of the whole case (set by the report).
    """

    key: str
    title: str
    body: str
    figure: str
    caption: str
    checks: list[Check]
    notes: str = ""
    decks: list[DeckRun] = field(default_factory=list)
    seconds: float = 0.0

    @property
    def passed(self) -> bool:
        return all(c.passed is not False for c in self.checks) and any(
            c.passed for c in self.checks)
