"""The checks of the stepper conformance tests: run a shipped deck with a user's code, compare.

A user's DEM code runs the input script of a shipped LIGGGHTS reference case
(:func:`epsd3.testing.reference`) through a command template; the ``dump custom`` file the
script names is read back (:func:`epsd3.liggghts.dump_read.read_dump`) and compared with
LIGGGHTS' output of the case column by column (:func:`epsd3.testing.asserts.assert_columns_close`:
the largest difference of each column scaled by its range in LIGGGHTS' run), at the
tolerance the project holds epsd3 to for that case (``ReferenceCase.tolerance``).
"""

from __future__ import annotations

import re
import shlex
import subprocess
from pathlib import Path

import numpy as np

from epsd3.analysis.deviation import Deviation
from epsd3.conformance.rolling import ConformanceError
from epsd3.errors import InputError
from epsd3.liggghts.dump_read import read_dump
from epsd3.testing.asserts import assert_columns_close
from epsd3.testing.columns import STATE_COLUMNS
from epsd3.testing.reference_case import ReferenceCase

__all__ = ["compare_trajectory", "run_stepper", "trajectory_dump"]

#: ``dump ID group custom N file ...``: the per-atom dump of a deck and its file.
_DUMP_CUSTOM = re.compile(r"^dump\s+\S+\s+\S+\s+custom\s+\S+\s+(?P<file>\S+)", re.M)


def trajectory_dump(deck: str) -> str:
    """The file name of the deck's ``dump custom`` (the per-atom trajectory).

    Raises
    ------
    ConformanceError
        When the deck has no ``dump custom`` line, or several.
    """
    files = _DUMP_CUSTOM.findall(deck)
    if len(files) != 1:
        raise ConformanceError(f"the deck has {len(files)} dump custom lines; the stepper test "
                               "needs exactly one (the trajectory)")
    return files[0]


def run_stepper(command: str, case: ReferenceCase, folder: Path,
                steps: int | None = None) -> Path:
    """Run ``case``'s deck with ``command`` in ``folder``; the path of its trajectory dump.

    Parameters
    ----------
    command : str
        The ``--epsd3-stepper`` template: ``{script}`` becomes the (shell-quoted) path of the
        copy of the deck in ``folder``, ``{folder}`` that folder. It runs through the shell,
        in ``folder``, and must write the deck's dump files there.
    case : ReferenceCase
        The shipped case.
    folder : pathlib.Path
        An empty folder (the test's temporary one).
    steps : int, optional
        Cut the deck's single ``run N`` to ``run steps``.

    Raises
    ------
    ConformanceError
        When the command fails or writes no trajectory dump (its output's tail is quoted).
    """
    try:
        text = case.deck_for(steps)
    except InputError as exc:
        raise ConformanceError(f"--epsd3-steps: {exc}") from None
    script = folder / case.deck_path.name
    script.write_text(text)
    line = command.format(script=shlex.quote(str(script)), folder=shlex.quote(str(folder)))
    done = subprocess.run(line, shell=True, cwd=folder, capture_output=True, text=True,
                          check=False)
    tail = "\n".join((done.stdout + done.stderr).strip().splitlines()[-15:])
    if done.returncode != 0:
        raise ConformanceError(f"the stepper command {line!r} exited with status "
                               f"{done.returncode}; the end of its output:\n{tail}")
    dump = folder / trajectory_dump(text)
    if not dump.is_file():
        raise ConformanceError(f"the stepper command {line!r} wrote no {dump.name} (the deck's "
                               f"dump custom file) in {folder}; the end of its output:\n{tail}")
    return dump


def compare_trajectory(dump: Path, case: ReferenceCase, steps: int | None = None
                       ) -> Deviation:
    """The deviation of the dump's state columns from LIGGGHTS' ``traj`` output of ``case``.

    Raises
    ------
    ConformanceError
        When the dump's steps or atoms are not LIGGGHTS' (named), or a state column is
        missing from it.
    AssertionError
        When a column deviates more than the case's tolerance: the deviation report (each
        column's largest scaled difference, its worst step, the first step over).
    """
    reference = case.outputs["traj"]
    if steps is not None:
        reference = reference.until(steps)
    frames = read_dump(dump)
    got_steps = np.array([f.step for f in frames])
    if not np.array_equal(got_steps, reference.steps):
        missing = sorted(set(reference.steps.tolist()) - set(got_steps.tolist()))[:5]
        extra = sorted(set(got_steps.tolist()) - set(reference.steps.tolist()))[:5]
        raise ConformanceError(f"{dump.name} has {len(frames)} frames, LIGGGHTS' run "
                               f"{len(reference.steps)}: steps missing {missing}, steps not in "
                               f"LIGGGHTS' dump {extra} (the deck's dump_modify every)")
    want = reference.state()
    got = {}
    for name in STATE_COLUMNS:
        if any(name not in f.columns for f in frames):
            raise ConformanceError(f"{dump.name} has no column {name!r} at some step")
        rows = []
        for f in frames:
            order = np.argsort(f.columns["id"]) if "id" in f.columns else slice(None)
            rows.append(f.columns[name][order])
        if {len(r) for r in rows} != {want[name].shape[1]}:
            raise ConformanceError(f"{dump.name}: {sorted({len(r) for r in rows})} atoms per "
                                   f"frame, LIGGGHTS' run has {want[name].shape[1]}")
        got[name] = np.array(rows)
    return assert_columns_close(got, want, tolerance=case.tolerance, steps=got_steps,
                                columns=STATE_COLUMNS)
