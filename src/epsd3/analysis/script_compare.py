"""``epsd3 compare``: run a LIGGGHTS input script with epsd3 and compare its dumps with LIGGGHTS'.

:func:`compare_script` copies the script's folder into a scratch folder (or the ``keep``
folder the user chose), runs the script there with epsd3's runner
(:class:`~epsd3.liggghts.script.ScriptRunner`), and compares every ``dump custom`` and
``dump local`` file the script wrote, matched by file name, with LIGGGHTS' dumps of the same
script: those already on disk in a reference folder (a cluster run's output, under the same
names, plain or ``.gz``), or those of a live LIGGGHTS run in a second copy of the folder
(:func:`epsd3.liggghts.executable.run_script`). Nothing is written next to the user's files.

A scene of a few spheres is deterministic and every dumped column is compared
(:func:`~epsd3.analysis.deviation.frames_deviation`, tolerance scaled by each column's
range); a scene of more than :data:`CHAOTIC_ATOMS` spheres is chaotic (round-off grows until
single trajectories part), and the statistics of each dumped step are compared instead
(:mod:`epsd3.analysis.dump_statistics`, a relative tolerance), unless
``trajectories=True``.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Sequence
from contextlib import nullcontext
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

from epsd3.analysis.deviation import Deviation, frames_deviation
from epsd3.analysis.dump_statistics import (
    DEFAULT_STATISTICS,
    STATISTICS,
    Box,
    StatisticsDeviation,
    missing_columns,
    statistic_series,
    statistics_deviation,
)
from epsd3.errors import InputError, ParseError
from epsd3.liggghts.dump_read import DumpFrame, read_dump
from epsd3.liggghts.script import ScriptRunner

__all__ = ["CHAOTIC_ATOMS", "DumpComparison", "ScriptComparison", "compare_script"]

#: Scenes of more than this many atoms are compared by their statistics. The deterministic
#: scenes (a sphere on a wall, two spheres, the golden scenes of up to six spheres) agree
#: with LIGGGHTS to the bit; in a bed, chains of contacts amplify any round-off difference
#: (a force summed in another order) until single trajectories part (docs/fidelity.md).
CHAOTIC_ATOMS = 10


@dataclass(frozen=True)
class DumpComparison:
    """One dump file of the script, epsd3's against the reference's.

    Attributes
    ----------
    name : str
        The file's name relative to the script's folder (as the script writes it).
    frames : int
        Frames (dumped steps) compared.
    deviation : Deviation or StatisticsDeviation or None
        Columns (:func:`~epsd3.analysis.deviation.frames_deviation`) or statistics
        (:func:`~epsd3.analysis.dump_statistics.statistics_deviation`); None when the file
        was not compared (``note`` says why).
    note : str
        What was compared, or why nothing was.
    """

    name: str
    frames: int
    deviation: Deviation | StatisticsDeviation | None
    note: str

    @property
    def passed(self) -> bool:
        """Within the tolerance (a file not compared passes)."""
        return self.deviation is None or self.deviation.passed


@dataclass(frozen=True)
class ScriptComparison:
    """What :func:`compare_script` found.

    Attributes
    ----------
    script : pathlib.Path
        The script as given.
    reference : str
        Where LIGGGHTS' dumps came from (the folder, or the live run).
    atoms : int
        The most atoms in any dumped step.
    chaotic : bool
        Compared by statistics (more than :data:`CHAOTIC_ATOMS` atoms, not forced).
    dumps : tuple of DumpComparison
        One per dump file the script wrote, in the order written.
    folder : pathlib.Path or None
        The kept folder (``epsd3/`` and ``liggghts/`` inside), None for a scratch one.
    """

    script: Path
    reference: str
    atoms: int
    chaotic: bool
    dumps: tuple[DumpComparison, ...]
    folder: Path | None

    @property
    def passed(self) -> bool:
        """Every compared dump within its tolerance."""
        return all(d.passed for d in self.dumps)

    def report(self) -> str:
        """The verdict, the first failing dump, column or statistic and step, then one table
        per dump file."""
        failed = [d for d in self.dumps if not d.passed]
        if failed:
            first = failed[0]
            head = first.deviation.report().splitlines()[0]  # type: ignore[union-attr]
            verdict = f"FAIL: {first.name}: {head.removeprefix('FAIL: ')}"
        else:
            verdict = f"PASS: {sum(d.deviation is not None for d in self.dumps)} dump files agree"
        if self.chaotic:
            mode = (f"{self.atoms} atoms, more than {CHAOTIC_ATOMS}: a chaotic scene, so the "
                    "statistics of each dumped step are compared, not trajectories "
                    "(--trajectories compares every column)")
        else:
            mode = (f"{self.atoms} atom{'s' if self.atoms != 1 else ''}: every dumped column "
                    "is compared, its difference scaled by the reference column's range")
        lines = [f"epsd3 compare {self.script}", verdict, "",
                 f"reference: {self.reference}", f"scene: {mode}"]
        if self.folder is not None:
            lines.append(f"kept: {self.folder}/epsd3 and {self.folder}/liggghts")
        for d in self.dumps:
            lines += ["", f"== {d.name}: {d.note}"]
            if d.deviation is not None:
                lines += ["", d.deviation.report().rstrip("\n")]
        return "\n".join(lines) + "\n"


def _copy_folder(source: Path, target: Path, skip: Sequence[Path]) -> None:
    """Copy ``source`` to the new folder ``target``, leaving out the folders ``skip``."""
    skip_resolved = {p.resolve() for p in skip}

    def ignore(folder: str, names: list[str]) -> list[str]:
        return [n for n in names if (Path(folder) / n).resolve() in skip_resolved]

    shutil.copytree(source, target, symlinks=True, ignore=ignore)


def _is_dump(path: Path) -> bool:
    """Whether a written file is a dump custom or dump local file (not VTK, STL, print)."""
    try:
        with open(path, "rb") as fh:
            return fh.readline().strip() == b"ITEM: TIMESTEP"
    except OSError:
        return False


def _reference_file(folder: Path, name: str) -> Path:
    for candidate in (folder / name, folder / f"{name}.gz"):
        if candidate.is_file():
            return candidate
    raise InputError(f"{name}: the script writes this dump, but {folder} has neither {name} "
                     f"nor {name}.gz (give --reference the folder of LIGGGHTS' run of the same "
                     "script)")


def _read(path: Path, label: str) -> list[DumpFrame]:
    try:
        frames = read_dump(path)
    except ParseError as err:
        raise InputError(f"{label}: {err}") from None
    if not frames:
        raise InputError(f"{label}: {path} holds no frames")
    return frames


def _run_liggghts(folder: Path, script: str, np: int, executable: str | None,
                  log: Path) -> None:
    from epsd3.liggghts.executable import run_script  # only for a live comparison

    with open(log, "w") as fh:
        run_script(folder / script, np=np, executable=executable, log=fh)


def compare_script(script: str | os.PathLike[str], *, reference: str | os.PathLike[str] | None
                   = None, tolerance: float = 1e-9, statistics: Sequence[str] | None = None,
                   statistics_tolerance: float = 0.02, trajectories: bool = False,
                   np: int = 1, liggghts: str | None = None,
                   keep: str | os.PathLike[str] | None = None, box: Box | None = None,
                   progress: bool = False, log: TextIO | None = None) -> ScriptComparison:
    """Run ``script`` with epsd3 and compare its dumps with LIGGGHTS'.

    Parameters
    ----------
    script : str or path-like
        A LIGGGHTS input script (of the subset ``epsd3 run`` runs).
    reference : str or path-like, optional
        A folder holding LIGGGHTS' dumps of the same script under the names the script
        gives them (plain or ``.gz``). Without it LIGGGHTS is run live on a copy.
    tolerance : float, default 1e-9
        Of each column, scaled by the reference column's range
        (:func:`~epsd3.analysis.deviation.column_deviation`).
    statistics : sequence of str, optional
        For a chaotic scene: keys of :data:`~epsd3.analysis.dump_statistics.STATISTICS`;
        by default those of ``DEFAULT_STATISTICS`` that the dumped columns allow.
    statistics_tolerance : float, default 0.02
        Relative (:func:`~epsd3.analysis.dump_statistics.statistics_deviation`).
    trajectories : bool, default False
        Compare every column also for a chaotic scene.
    np : int, default 1
        MPI processes of the live LIGGGHTS run (``mpirun -np``).
    liggghts : str, optional
        The LIGGGHTS executable of the live run (default: ``liggghts`` on PATH).
    keep : str or path-like, optional
        A new or empty folder that keeps both runs (``epsd3/``, ``liggghts/``: the copies of
        the script's folder with the dumps and logs); by default a scratch folder, removed.
    box : (xlo, xhi, ylo, yhi, zlo, zhi), optional
        The box of ``solid_fraction`` in m (default: the bed's bounding box).
    progress : bool, default False
        A progress bar of the epsd3 run on standard error, if it is a terminal.
    log : text stream, optional
        Where the epsd3 run's thermo output goes (default: ``log.epsd3`` in its folder).

    Returns
    -------
    ScriptComparison

    Raises
    ------
    InputError
        A missing script or reference folder, a script that writes no dump custom or dump
        local file, a dump missing from the reference, dumps with different steps, atoms or
        columns, or statistics the dumps cannot give.
    ParseError, LiggghtsError
        epsd3 or LIGGGHTS cannot run the script (its file, line and message).
    """
    script = Path(script)
    if not script.is_file():
        raise InputError(f"{script}: no such script")
    for name in statistics or ():
        if name not in STATISTICS:
            raise InputError(f"unknown statistic {name!r}; the statistics are "
                             + ", ".join(STATISTICS))
    ref_dir = None if reference is None else Path(reference)
    if ref_dir is not None and not ref_dir.is_dir():
        raise InputError(f"--reference {ref_dir}: no such folder")
    if keep is not None:
        kept = Path(keep)
        if kept.exists() and (not kept.is_dir() or any(kept.iterdir())):
            raise InputError(f"--keep {kept}: give a new or empty folder (it holds files)")
        kept.mkdir(parents=True, exist_ok=True)
        return _compare_in(script, kept, kept, ref_dir, tolerance, statistics,
                           statistics_tolerance, trajectories, np, liggghts, box, progress, log)
    with tempfile.TemporaryDirectory(prefix="epsd3-compare-") as scratch:
        return _compare_in(script, Path(scratch), None, ref_dir, tolerance, statistics,
                           statistics_tolerance, trajectories, np, liggghts, box, progress, log)


def _compare_in(script: Path, work: Path, kept: Path | None, ref_dir: Path | None,
                tolerance: float, statistics: Sequence[str] | None,
                statistics_tolerance: float, trajectories: bool, np: int,
                liggghts: str | None, box: Box | None, progress: bool,
                log: TextIO | None) -> ScriptComparison:
    skip = [work] + ([ref_dir] if ref_dir is not None else [])
    mine = work / "epsd3"
    _copy_folder(script.parent, mine, skip)
    with open(mine / "log.epsd3", "w") if log is None else nullcontext(log) as out:
        runner = ScriptRunner(mine, name=os.fspath(script), progress=progress, log=out)
        result = runner.run_file(mine / script.name)
    names = [os.path.relpath(f, mine) for f in result.files if _is_dump(Path(f))]
    if not names:
        raise InputError(f"{script}: the script writes no dump custom or dump local file, so "
                         "there is nothing to compare (add a dump custom line)")
    if ref_dir is None:
        theirs = work / "liggghts"
        _copy_folder(script.parent, theirs, skip)
        _run_liggghts(theirs, script.name, np, liggghts, theirs / "log.run")
        ref_dir, where = theirs, f"LIGGGHTS run live ({'serial' if np == 1 else f'np {np}'})"
    else:
        where = f"the dumps in {ref_dir}"
    pairs = {}
    for name in names:
        ref_path = _reference_file(ref_dir, name)
        pairs[name] = (_read(mine / name, f"{name} (epsd3)"), _read(ref_path, f"{ref_path}"))
    atoms = max((f.rows for a, _ in pairs.values() for f in a if f.style == "custom"),
                default=0)
    chaotic = atoms > CHAOTIC_ATOMS and not trajectories
    styles = {c.compute_id: c.style for c in runner.computes.values()}
    contacts = [f"c_{cid}" for cid, s in styles.items() if s == "contact/atom"]
    pair_ids = [cid for cid, s in styles.items() if s == "pair/gran/local"]
    dumps = []
    if not chaotic:
        for name, (a, b) in pairs.items():
            try:
                dev = frames_deviation(a, b, tolerance=tolerance)
            except InputError as err:
                raise InputError(f"{name}: {err}") from None
            dumps.append(DumpComparison(name, len(b), dev, _span(b, "columns")))
        return ScriptComparison(script, where, atoms, False, tuple(dumps), kept)
    pair_entries = _pair_entries(pairs, pair_ids)
    for name, (a, b) in pairs.items():
        if a[0].style == "local":
            dumps.append(DumpComparison(name, len(b), None, "dump local, not compared in a "
                                        "chaotic scene (its entries count contacts for "
                                        "coordination)" if name in pair_entries else
                                        "dump local, not compared in a chaotic scene"))
            continue
        dumps.append(_compare_statistics(name, a, b, statistics, statistics_tolerance,
                                         contacts, pair_entries, box))
    return ScriptComparison(script, where, atoms, True, tuple(dumps), kept)


def _span(frames: Sequence[DumpFrame], what: str) -> str:
    steps = f"step {frames[0].step}" if len(frames) == 1 else (
        f"{len(frames)} steps, {frames[0].step} to {frames[-1].step}")
    return f"dump {frames[0].style}, {steps}, {what}"


def _pair_entries(pairs: dict[str, tuple[list[DumpFrame], list[DumpFrame]]],
                  pair_ids: Sequence[str]) -> dict[str, tuple[dict[int, int], dict[int, int]]]:
    """Per dump local of a ``compute pair/gran/local``: its entries per step, both runs."""
    found = {}
    for name, (a, b) in pairs.items():
        cols = a[0].columns
        if a[0].style == "local" and any(c == f"c_{p}" or c.startswith(f"c_{p}[")
                                         for p in pair_ids for c in cols):
            found[name] = ({f.step: f.rows for f in a}, {f.step: f.rows for f in b})
    return found


def _compare_statistics(name: str, a: list[DumpFrame], b: list[DumpFrame],
                        statistics: Sequence[str] | None, tolerance: float,
                        contact_columns: Sequence[str],
                        pair_entries: dict[str, tuple[dict[int, int], dict[int, int]]],
                        box: Box | None) -> DumpComparison:
    steps_a, steps_b = [f.step for f in a], [f.step for f in b]
    if steps_a != steps_b:
        raise InputError(f"{name}: the dumps hold different steps ({len(a)} frames in the "
                         f"run, {len(b)} in the reference)")
    cols = list(b[0].columns)
    contact = next((c for c in contact_columns if c in cols and c in a[0].columns), None)
    pairs = next((e for e in pair_entries.values() if set(steps_b) <= set(e[1])), None)
    has_contacts = contact is not None or pairs is not None
    if statistics is not None:
        names = list(statistics)
        for s in names:
            lacking = missing_columns(s, cols, contacts=has_contacts)
            if lacking:
                raise InputError(f"{name}: {s} needs the column(s) {', '.join(lacking)}")
        skipped = []
    else:
        names = [s for s in DEFAULT_STATISTICS
                 if not missing_columns(s, cols, contacts=has_contacts)]
        skipped = [s for s in DEFAULT_STATISTICS if s not in names]
    if not names:
        return DumpComparison(name, len(b), None, "not compared: no statistic can be measured "
                              "from its columns (x y z radius, v, omega, mass)")
    try:
        sa = statistic_series(a, names, contacts=contact, box=box,
                              pair_entries=None if pairs is None or contact else pairs[0])
        sb = statistic_series(b, names, contacts=contact, box=box,
                              pair_entries=None if pairs is None or contact else pairs[1])
    except InputError as err:
        raise InputError(f"{name}: {err}") from None
    source = (f"coordination from {contact}" if contact else
              "coordination from the pair dump's entries" if pairs else
              "coordination from touching spheres")
    note = _span(b, f"statistics {', '.join(names)}; {source}"
                 if "coordination" in names else f"statistics {', '.join(names)}")
    if skipped:
        note += f" (not dumped for {', '.join(skipped)})"
    return DumpComparison(name, len(b), statistics_deviation(steps_b, sa, sb,
                                                             tolerance=tolerance), note)

