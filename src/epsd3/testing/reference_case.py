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
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from functools import cache, cached_property, partial
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from epsd3.dem.simulation import Simulation, Trajectory
from epsd3.errors import InputError
from epsd3.liggghts.dump_read import read_dump
from epsd3.liggghts.script import ScriptResult, run_script
from epsd3.testing import build, scene_spec
from epsd3.testing.columns import STATE_COLUMNS, Table

__all__ = ["ReferenceCase", "cases", "reference"]

#: Where the case folders are (inside the installed package).
CASES = Path(str(resources.files("epsd3.testing") / "cases"))

#: The contracts the project's tests hold the cases to: the largest deviation of a column over
#: its range (:mod:`epsd3.analysis.deviation`) of the Python-API run (:meth:`ReferenceCase.
#: run`) from LIGGGHTS' output. 1e-9 is issue 3's contract for deterministic scenes; where the
#: run is LIGGGHTS' bits (measured over every dumped step of the whole runs), issue 11's 1e-12
#: for the other rolling models. The two-sphere decks (and the other models' pairs, built on
#: them) apply their central force through LIGGGHTS equal-style variables, which print the
#: force's direction with 15 digits: the Python API's force is the unrounded one, and the runs
#: part by round-off (measured: at most 2.0e-11 of a column's range; ``epsd3 run`` of the decks
#: is LIGGGHTS' bits). A golden file stores its own tolerance.
TOLERANCE = 1e-9
BITS_TOLERANCE = 1e-12
#: The LIGGGHTS runs whose Python-API twin is LIGGGHTS' bits at every dumped step.
_BIT_IDENTICAL_RUNS = frozenset({"roll_plane_base", "roll_plane_eta0", "roll_plane_hooke",
                                 "roll_plane_slip", "rest_kick_small", "pair_torsion_on"})
#: The 400-sphere pile is chaotic (single trajectories part from round-off on): its contract
#: is its bed statistics (height, solid fraction, contacts per particle) within 3 % of
#: LIGGGHTS' after the whole run (issue 3; measured 0.1-1.0 %).
_CHAOTIC_RUNS = {"pile_small_epsd3": 0.03}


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
        The largest deviation of a column over its range at which the project's tests call
        the Python-API run of the case (:meth:`run`) LIGGGHTS'; for a chaotic case, the
        relative tolerance of its bed statistics instead.
    bit_identical : bool
        Whether :meth:`run` reproduces LIGGGHTS' outputs of this case to the bit. (The
        decks of the LIGGGHTS runs, the pile's included, and of the other rolling models give
        LIGGGHTS' dumps to the bit through :meth:`run_deck`.)
    chaotic : bool
        Whether single trajectories part from round-off on (the pile): compare statistics.
    """

    name: str
    kind: str
    folder: Path
    case: dict[str, Any]
    tolerance: float
    bit_identical: bool
    chaotic: bool = False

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
    def outputs(self) -> Mapping[str, Table]:
        """LIGGGHTS' outputs as named float64 columns.

        ``traj`` for every case with a trajectory (``step`` then the per-atom columns
        ``x`` ... ``tqz``, suffixed ``_<id>`` when there are several atoms); ``contacts`` for
        the pairs (``compute pair/gran/local``); ``initial``, ``final`` and ``thermo`` for
        the pile. The meaning and units of each column are in ``case["outputs"]``.
        """
        if self.kind == "golden":
            return _Outputs({"traj": partial(_golden_table, self.folder / "golden.npz")})
        if self.kind == "rolling_model":
            return _Outputs({name: partial(_dump_table, path)
                             for name, path in self.dumps.items()})
        return _Outputs({path.name.removesuffix(".csv.gz"): partial(_csv_table, path)
                         for path in sorted(self.folder.glob("*.csv.gz"))})

    @property
    def dumps(self) -> dict[str, Path]:
        """LIGGGHTS' dump files as it wrote them (gzip), by output name; for the cases of
        other rolling models (``traj``, and ``contacts`` for the pairs), else empty.

        :func:`~epsd3.testing.asserts.assert_dumps_close` compares them with the dumps of
        :meth:`run_deck`.
        """
        return {name: self.folder / file for name, file in self.case.get("dumps", {}).items()}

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

    def deck_for(self, steps: int | None = None) -> str:
        """The input script, its single ``run N`` cut to ``run steps`` when ``steps`` is given.

        Raises
        ------
        InputError
            If ``steps`` is given and the script has not exactly one ``run`` command.
        """
        if steps is None:
            return self.deck
        text, count = re.subn(r"^run \d+$", f"run {int(steps)}", self.deck, flags=re.M)
        if count != 1:
            raise InputError(f"`steps`: the deck of {self.name} has {count} run commands;"
                             " it can be shortened only with one")
        return text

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
        path = target / self.deck_path.name
        path.write_text(self.deck_for(steps))
        return run_script(path, log=io.StringIO() if log is None else log)


class _Outputs(Mapping[str, Table]):
    """Output tables by name, each read from its file when first asked for."""

    def __init__(self, loaders: dict[str, Callable[[], Table]]) -> None:
        self._loaders = loaders
        self._tables: dict[str, Table] = {}

    def __getitem__(self, name: str) -> Table:
        if name not in self._tables:
            if name not in self._loaders:
                raise KeyError(f"no output {name!r}; this case has {', '.join(self._loaders)}")
            self._tables[name] = self._loaders[name]()
        return self._tables[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._loaders)

    def __len__(self) -> int:
        return len(self._loaders)


def _csv_table(path: Path) -> Table:
    """A gzip-compressed CSV with a header line as float64 columns."""
    with gzip.open(path, "rt") as f:
        header = f.readline().strip().split(",")
        data = np.loadtxt(f, delimiter=",", ndmin=2)
    return Table({h: data[:, k] for k, h in enumerate(header)})


def _dump_table(path: Path) -> Table:
    """A dump as a table: ``step``, then each column as written but ``id``, suffixed ``_<id>``
    (``dump custom``) or ``_<entry>`` (``dump local``) when a frame has several rows.
    """
    frames = read_dump(path)
    rows = {len(next(iter(f.columns.values()))) for f in frames}
    if len(rows) != 1:
        raise InputError(f"the dump's frames hold {sorted(rows)} rows: a table needs the "
                         "same number at every step")
    n = rows.pop()
    columns = {"step": np.array([f.step for f in frames], dtype=np.float64)}
    labels = (frames[0].columns["id"].tolist() if "id" in frames[0].columns
              else list(range(1, n + 1)))
    for name in frames[0].columns:
        if name == "id":
            continue
        values = np.stack([np.asarray(f.columns[name], dtype=np.float64)[
            np.argsort(f.columns["id"]) if "id" in f.columns else slice(None)] for f in frames])
        for k, label in enumerate(sorted(labels)):
            columns[name if n == 1 else f"{name}_{label}"] = values[:, k]
    return Table(columns)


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
        case = _golden_case(folder / "golden.npz")
        return ReferenceCase(name, "golden", folder, case, case["tolerance"], True)
    case = json.loads((folder / "case.json").read_text())
    kind = case.get("kind", "liggghts")
    if kind == "rolling_model":
        base = reference(case["base"])
        bits = base.bit_identical
        return ReferenceCase(name, kind, folder, case, BITS_TOLERANCE if bits else TOLERANCE,
                             bits)
    if name in _CHAOTIC_RUNS:
        return ReferenceCase(name, kind, folder, case, _CHAOTIC_RUNS[name], False, chaotic=True)
    bits = name in _BIT_IDENTICAL_RUNS
    return ReferenceCase(name, kind, folder, case, BITS_TOLERANCE if bits else TOLERANCE, bits)
