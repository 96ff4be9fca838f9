"""The LIGGGHTS 3.8.0 reference cases shipped with epsd3: decks, scenes and LIGGGHTS' outputs.

Each case is a folder of ``epsd3/testing/cases/`` (package data, in the wheel) with its input
script ``in.<name>``, a description of its scene and the outputs LIGGGHTS wrote when it ran
the script. :func:`reference` loads one by name, :func:`cases` lists them. Three kinds:

``"liggghts"``
    The runs the project's tests compare against (sphere on a plane, kicks at rest, two-sphere
    pairs, the 400-sphere pile): ``case.json`` (scene, properties, model flags, output
    meanings and units, derived constants, results; ``cases/README.md`` has the conventions)
    and gzip-compressed CSV copies of the dumps (``traj``, ``contacts``, the pile's
    ``initial``, ``final`` and ``thermo``).
``"golden"``
    Small scenes of :mod:`epsd3.testing.scene_spec` that cover what the runs above do not
    (2D discs, Hooke with torsion on a wall, two types on a wall, ``limitForce``, bounces):
    ``golden.npz`` holds the scene, every 10th step of LIGGGHTS' dump, its version and the
    tolerance.
``"rolling_model"``
    ``rolling_friction epsd``, ``epsd2`` and ``cdt`` in shortened copies of the decks of
    ``roll_plane_base``, ``rest_kick_small`` and ``pair_mixed_on``: ``case.json`` names the
    base case and what changed, the dumps are stored as LIGGGHTS wrote them (gzip).

Examples
--------
>>> from epsd3.testing import reference, assert_trajectory_close
>>> case = reference("roll_plane_base")
>>> traj = case.run(300)                                      # doctest: +SKIP
>>> assert_trajectory_close(traj, case.outputs["traj"].until(300),
...                         tolerance=case.tolerance)          # doctest: +SKIP
"""

from __future__ import annotations

import copy
import gzip
import io
import json
import os
import re
from dataclasses import dataclass
from functools import cache, cached_property
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from epsd3.dem.simulation import Simulation, Trajectory
from epsd3.errors import InputError
from epsd3.liggghts.script import ScriptResult, run_script
from epsd3.testing import build, scene_spec
from epsd3.testing.columns import STATE_COLUMNS, Table

__all__ = ["ReferenceCase", "cases", "reference"]

#: Where the case folders are (inside the installed package).
CASES = Path(str(resources.files("epsd3.testing") / "cases"))

#: Kind -> (tolerance, bit_identical): the contract the project's tests hold each kind to, as
#: the max deviation of a column over its range (:mod:`epsd3.analysis.deviation`).
#: liggghts: issue 3's contract, 1e-9; the sphere-on-plane runs are identical bits, the pairs
#: differ by round-off because LIGGGHTS' scripts print the central force's direction through
#: 15-digit variables (``tests/test_stepper_reference.py``). golden: the tolerance stored in
#: each file. rolling_model: issue 11's contract, 1e-12; measured identical bits.
_CONTRACT = {"liggghts": (1e-9, False), "golden": (1e-9, True), "rolling_model": (1e-12, True)}
#: The reference runs whose Python-API twin is LIGGGHTS' bits (every dumped step).
_BIT_IDENTICAL_RUNS = frozenset({"roll_plane_base", "roll_plane_eta0", "roll_plane_hooke",
                                 "roll_plane_slip", "rest_kick_small"})


@dataclass(frozen=True, eq=False)
class ReferenceCase:
    """One shipped LIGGGHTS 3.8.0 reference case.

    Attributes
    ----------
    name : str
        The case's name (its folder).
    kind : {"liggghts", "golden", "rolling_model"}
        See the module docstring.
    folder : pathlib.Path
        The case's folder inside the installed package (read it, do not write into it).
    case : dict
        The parsed ``case.json``; for a golden case ``{"scene": ..., "steps": ...,
        "tolerance": ..., "liggghts": ...}`` from its file.
    tolerance : float
        The max deviation of a column over its range at which the project's tests call
        epsd3's run of the case LIGGGHTS' (``bit_identical`` says when they ask for more).
    bit_identical : bool
        Whether epsd3 reproduces LIGGGHTS' outputs of this case to the bit.
    """

    name: str
    kind: str
    folder: Path
    case: dict[str, Any]
    tolerance: float
    bit_identical: bool

    @property
    def deck_path(self) -> Path:
        """The LIGGGHTS input script ``in.<name>`` (run a copy of it in a folder of yours)."""
        return self.folder / f"in.{self.name}"

    @cached_property
    def deck(self) -> str:
        """The text of the input script."""
        return self.deck_path.read_text()

    @property
    def steps(self) -> int:
        """The number of steps LIGGGHTS ran (the last ``run``)."""
        return int(self.case["steps"])

    @property
    def description(self) -> str:
        """One line about the scene."""
        return str(self.case.get("description", ""))

    @cached_property
    def outputs(self) -> dict[str, Table]:
        """LIGGGHTS' outputs as named float64 columns.

        ``traj`` for every case with a trajectory (``step`` then the per-atom columns
        ``x`` ... ``tqz``, suffixed ``_<id>`` when there are several atoms); ``contacts`` for
        the pairs (``compute pair/gran/local``); ``initial``, ``final`` and ``thermo`` for
        the pile. The meaning and units of each column are in ``case["outputs"]``.
        """
        if self.kind == "golden":
            return {"traj": _golden_table(self.folder / "golden.npz")}
        return {path.name.removesuffix(".csv.gz"): _csv_table(path)
                for path in sorted(self.folder.glob("*.csv.gz"))}

    def build(self) -> tuple[Simulation, int]:
        """The scene as epsd3 builds it, and the number of steps LIGGGHTS ran it.

        Returns
        -------
        simulation : Simulation
            A fresh simulation at the case's initial state.
        steps : int
            ``simulation.run(steps)`` is LIGGGHTS' run (its last ``run`` for the pile, whose
            ``run 0`` only dumps the initial state).
        """
        if self.kind == "golden":
            return scene_spec.simulation(self.case["scene"]), self.steps
        if self.kind == "rolling_model":
            base = reference(self.case["base"])
            c = copy.deepcopy(base.case)
            c["model"] = {**c["model"], **self.case["model"]}
            for particle, omega in zip(c["particles"], self.case.get("omega", ()), strict=False):
                particle["omega"] = omega
            return build.case_simulation(c, self.deck_path), self.steps
        initial = self.outputs.get("initial")
        return build.case_simulation(self.case, self.deck_path, initial), self.steps

    def run(self, steps: int | None = None, *, record_every: int = 1) -> Trajectory:
        """Build the scene and run it: all of LIGGGHTS' steps, or the first ``steps``.

        Parameters
        ----------
        steps : int, optional
            Fewer steps than LIGGGHTS ran (a prefix of the run), e.g. for a quick test.
        record_every : int, default 1
            Record every k-th step (and the last one); 1 records every step LIGGGHTS dumped.
        """
        sim, total = self.build()
        return sim.run(total if steps is None else steps, record_every=record_every)

    def run_deck(self, folder: str | os.PathLike[str], *, steps: int | None = None,
                 log: io.TextIOBase | None = None) -> ScriptResult:
        """Run the input script with ``epsd3 run`` in ``folder``, where its dumps go.

        Parameters
        ----------
        folder : path-like
            An existing folder of yours: the deck is copied there and run there.
        steps : int, optional
            Cut the script's ``run N`` to ``run steps`` (a script with a single ``run``).
        log : text stream, optional
            Where the thermo output goes (default: discarded).

        Raises
        ------
        InputError
            If ``folder`` is not a folder, or ``steps`` is given for a script with several
            ``run`` commands.
        """
        target = Path(folder)
        if not target.is_dir():
            raise InputError(f"`folder` {os.fspath(folder)!r} is not an existing folder: "
                             "create it first (the deck's dumps are written there)")
        text = self.deck
        if steps is not None:
            text, count = re.subn(r"^run \d+$", f"run {int(steps)}", text, flags=re.M)
            if count != 1:
                raise InputError(f"`steps`: the deck of {self.name} has {count} run commands;"
                                 " it can be shortened only with one")
        path = target / self.deck_path.name
        path.write_text(text)
        return run_script(path, log=io.StringIO() if log is None else log)


def _csv_table(path: Path) -> Table:
    """A gzip-compressed CSV with a header line as float64 columns."""
    with gzip.open(path, "rt") as f:
        header = f.readline().strip().split(",")
        data = np.loadtxt(f, delimiter=",", ndmin=2)
    return Table({h: data[:, k] for k, h in enumerate(header)})


def _golden_table(path: Path) -> Table:
    """The dumped steps of a golden file as a table: ``step`` and :data:`STATE_COLUMNS`."""
    with np.load(path, allow_pickle=False) as data:
        steps, frames = data["steps"], data["frames"]
    n = frames.shape[1]
    columns = {"step": steps.astype(np.float64)}
    for atom in range(n):
        suffix = f"_{atom + 1}" if n > 1 else ""
        for k, name in enumerate(STATE_COLUMNS):
            columns[name + suffix] = frames[:, atom, k]
    return Table(columns)


def _golden_case(path: Path) -> dict[str, Any]:
    with np.load(path, allow_pickle=False) as data:
        scene = json.loads(str(data["scene"]))
        return {"scene": scene, "steps": scene["steps"], "tolerance": float(data["tolerance"]),
                "liggghts": str(data["liggghts"]),
                "description": "golden scene of epsd3.testing.scene_spec"}


def cases() -> tuple[str, ...]:
    """The names of the shipped reference cases, sorted."""
    return tuple(sorted(p.name for p in CASES.iterdir()
                        if p.is_dir() and (p / f"in.{p.name}").is_file()))


@cache
def reference(name: str) -> ReferenceCase:
    """The shipped reference case ``name`` (see :func:`cases`).

    Parameters
    ----------
    name : str
        E.g. ``"roll_plane_base"``.

    Returns
    -------
    ReferenceCase

    Raises
    ------
    InputError
        For an unknown name; the message lists the known ones.
    """
    known = cases()
    if name not in known:
        raise InputError(f"no reference case {name!r}: the shipped cases are "
                         f"{', '.join(known)}")
    folder = CASES / name
    if (folder / "golden.npz").is_file():
        kind, case = "golden", _golden_case(folder / "golden.npz")
    else:
        case = json.loads((folder / "case.json").read_text())
        kind = case.get("kind", "liggghts")
    tolerance, bits = _CONTRACT[kind]
    if kind == "liggghts":
        bits = name in _BIT_IDENTICAL_RUNS
    return ReferenceCase(name, kind, folder, case, float(case.get("tolerance", tolerance)), bits)
