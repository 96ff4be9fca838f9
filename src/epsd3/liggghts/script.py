"""Running LIGGGHTS input scripts: ``epsd3 run SCRIPT``.

:func:`run_script` executes a LIGGGHTS 3.8.0 input script of the subset the reference scenes
use, in the script's folder, and writes the files its ``dump`` commands ask for with
LIGGGHTS' layout, columns, formats and steps, so that they can be compared line by line with
LIGGGHTS' own (:mod:`epsd3.liggghts.dump`). The physics is
:class:`~epsd3.dem.simulation.Simulation`;
this module turns commands into one, runs it and does LIGGGHTS' output bookkeeping
(``src/output.cpp``: dumps at setup only on a multiple of their interval or with
``first yes``, thermo at setup, every N steps and on the last step of each run).

Supported commands (anything else stops with the file name, line, command and reason):

=====================  ============================================================
setup                  ``units si|cgs``, ``dimension 2|3``, ``atom_style granular|sphere``,
                       ``boundary`` (``f``; ``p`` only for z in 2D), ``newton off|on``,
                       ``communicate single|multi [vel yes|no] [cutoff X]``,
                       ``atom_modify map|sort|id``, ``soft_particles``, ``hard_particles``
box and atoms          ``region ID block ... [units box|lattice] [side in|out]``,
                       ``create_box N region``, ``lattice STYLE SCALE [origin|orient|
                       spacing]``, ``create_atoms T single|box|region ... [units] [basis]``,
                       ``read_data FILE`` (Atoms and Velocities sections of atom style
                       granular), ``set atom|type|group|region`` (``type x y z vx vy vz
                       omegax omegay omegaz mass diameter density``, constants or atom-style
                       ``v_name``), ``group`` (``id type region variable union subtract
                       intersect delete``)
contact law            ``fix property/global``, ``pair_style gran``, ``pair_coeff * *``
fixes                  ``fix wall/gran ... primitive type T x|y|zplane P [shear D V]``,
                       ``fix gravity MAG vector X Y Z``, ``fix addforce FX FY FZ``
                       (constants, equal- or atom-style ``v_name``), ``fix nve/sphere``,
                       ``fix enforce2d``, ``unfix``
run control            ``timestep``, ``neighbor SKIN bin|nsq``, ``neigh_modify delay every
                       check contact_distance_factor``, ``variable``, ``run N``
output                 ``compute erotate/sphere|ke|contact/atom|reduce|pair/gran/local``,
                       ``uncompute``, ``thermo``, ``thermo_style custom|one``,
                       ``thermo_modify format|norm|lost|flush|line one``, ``dump custom``,
                       ``dump local``, ``dump_modify``, ``undump``
=====================  ============================================================

``$x`` / ``${name}`` are substituted as LIGGGHTS does. LIGGGHTS' random-number commands
(``random()``, ``displace_atoms random``, ``create_atoms random``, ``velocity``) are outside
the subset: start such scenes from ``read_data``.

Atoms that leave a non-periodic box are deleted at the next neighbor build, as LIGGGHTS does
(``thermo_modify lost ignore`` is LIGGGHTS 3.8.0's default; ``lost error`` stops, ``lost warn``
warns once); LIGGGHTS deletes them before that step's forces, epsd3 after, which differs only
if the leaving atom still touched another one.

What differs from LIGGGHTS, and cannot show in the reference scenes: dumps without
``dump_modify sort`` list atoms in creation order (LIGGGHTS reorders its atoms spatially at
every run setup and every 1000 steps), and ``dump local`` lists contacts by particle index,
with ``i`` the atom created first (LIGGGHTS follows its neighbor bins and the spatial order).
Use ``sort id`` (custom) or ``sort N`` (local) for files that compare line by line.
"""

from __future__ import annotations

import contextlib
import math
import os
import re
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TextIO

import numpy as np

from epsd3.dem.fixes import AddForce, Enforce2D, Gravity
from epsd3.dem.guard import Guard
from epsd3.dem.model import ContactModel
from epsd3.dem.neighbors import NeighborSettings, PairList
from epsd3.dem.particles import Particles, mass_from_density
from epsd3.dem.simulation import Simulation
from epsd3.dem.walls import PlaneWall
from epsd3.errors import CannotTell, Epsd3Error, InputError, ParseError, UnsupportedError
from epsd3.lexer import (
    MAX_ATOM_TYPES,
    MAX_ATOMS,
    Command,
    c_atoi,
    decode_script,
    parse_script,
    read_script_bytes,
    type_bounds,
)
from epsd3.liggghts import grammar
from epsd3.liggghts.deck import ContactModel as ParsedModel
from epsd3.liggghts.deck import parse_pair_style, parse_wall_gran
from epsd3.liggghts.dump import CUSTOM_KEYWORDS, Dump, parse_format_word, resolve
from epsd3.liggghts.frontend import Frontend
from epsd3.liggghts.variables import Variables
from epsd3.material.liggghts_text import parse_property_fix
from epsd3.material.properties import PropertyRegistry
from epsd3.progress import ProgressBar

__all__ = ["RunSummary", "ScriptResult", "ScriptRunner", "ThermoBlock", "run_script"]

_BIG = 1.0e20
#: Most particle-steps (steps x atoms) that the dry run of ``epsd3 check`` steps for real,
#: when a run evaluates variables at its steps; a larger such run is "cannot tell".
DRY_RUN_PARTICLE_STEPS = 20_000
#: Most outputs of an ``every v_name`` schedule that the dry run evaluates in one run.
DRY_RUN_OUTPUTS = 100_000
#: Largest data file ``read_data`` reads, in bytes.
MAX_DATA_BYTES = 1 << 30
_SUBSET = "outside the subset of LIGGGHTS that epsd3 runs"
_DEFAULT_DT = {"si": 1.0e-8, "cgs": 1.0e-8}
_DEFAULT_SKIN = {"si": 0.001, "cgs": 0.1}
_RANDOM = ("LIGGGHTS' random-number commands are outside the subset of epsd3 (it keeps no "
           "random state): generate the initial state elsewhere and start from read_data")

#: Reasons for LIGGGHTS commands epsd3 knows but does not run.
_UNSUPPORTED = {
    "velocity": "velocity create draws random numbers and the other styles are outside the "
                "subset of epsd3: use set ... vx vy vz or the Velocities section of read_data",
    "displace_atoms": "outside the subset of epsd3: use set ... x y z",
    "delete_atoms": "outside the subset of epsd3",
    **{c: "restart and data-file output are outside the subset of epsd3 (read_data is supported)"
       for c in ("write_restart", "read_restart", "write_data", "write_dump", "restart")},
    "reset_timestep": "outside the subset of epsd3: the timestep runs on across runs",
}

# ----------------------------------------------------------------------------- results
@dataclass(frozen=True)
class ThermoBlock:
    """The thermo output of one ``run``.

    Attributes
    ----------
    keywords : tuple of str
        The ``thermo_style`` words (``"step"``, ``"c_rke"``, ...).
    header : tuple of str
        LIGGGHTS' column names (``"Step"``, ``"rke"``, ...).
    rows : tuple of tuple
        One row per thermo output: ints for ``step``, ``atoms``, ``elapsed``, floats else,
        in SI units.
    """

    keywords: tuple[str, ...]
    header: tuple[str, ...]
    rows: tuple[tuple[float, ...], ...]

    def column(self, keyword: str) -> np.ndarray:
        """All values of one keyword (as written in ``thermo_style``)."""
        k = self.keywords.index(keyword)
        return np.array([row[k] for row in self.rows])


@dataclass(frozen=True)
class RunSummary:
    """One ``run N``: first step, number of steps, wall time (s), neighbor builds."""

    first_step: int
    steps: int
    seconds: float
    neighbor_builds: int


@dataclass(frozen=True)
class ScriptResult:
    """What :func:`run_script` did.

    Attributes
    ----------
    path : pathlib.Path
        The script.
    step : int
        The timestep at the end.
    runs : tuple of RunSummary
    thermo : tuple of ThermoBlock
        One per run, in order.
    files : tuple of pathlib.Path
        Every dump file written, in the order they were first written.
    simulation : Simulation or None
        The stepper of the last run (its particles hold the final state).
    """

    path: Path
    step: int
    runs: tuple[RunSummary, ...]
    thermo: tuple[ThermoBlock, ...]
    files: tuple[Path, ...]
    simulation: Simulation | None


def run_script(path: str | os.PathLike[str], *, progress: bool = False,
               log: TextIO | None = None, precision: str = "float64") -> ScriptResult:
    """Execute a LIGGGHTS input script and write its dump files.

    Parameters
    ----------
    path : str or path-like
        The input script. Relative file names in it (dumps, ``read_data``) are relative to
        the script's folder, as when LIGGGHTS is run there with ``liggghts -in SCRIPT``.
    progress : bool, default False
        Show a progress bar on standard error during runs, if it is a terminal.
    log : text stream, optional
        Where the thermo output and the short LIGGGHTS-like messages go (standard output by
        default).
    precision : {"float64", "float32"}, default "float64"
        Of the contact laws (:class:`~epsd3.dem.simulation.Simulation`); float32 is not
        LIGGGHTS and its dumps then differ from LIGGGHTS' in the 7th digit or so.

    Returns
    -------
    ScriptResult

    Raises
    ------
    ParseError
        For a malformed line, a command or keyword outside the supported subset (see the
        module docstring), anything LIGGGHTS would refuse, or a data or dump file that cannot
        be read or written; the message starts with ``file:line:`` and shows the command.
        Errors during a run name the ``run`` line and the step.
    OSError
        If the script itself cannot be read.

    Examples
    --------
    >>> result = run_script("tests/data/reference/roll_plane_base/in.roll_plane_base")
    ... # doctest: +SKIP
    >>> result.files, result.thermo[0].column("c_rke")  # doctest: +SKIP
    """
    script = Path(path)
    runner = ScriptRunner(script.parent, name=os.fspath(path), progress=progress, log=log,
                          precision=precision)
    try:
        runner.frontend.run_file(script, name=os.fspath(path))
    except CannotTell as exc:  # what check calls "cannot tell" is outside what run does
        raise UnsupportedError(str(exc)) from None
    finally:
        runner.close()
    return runner.result(script)


# ----------------------------------------------------------------------------- helpers
@dataclass
class _Region:
    """``region ID block xlo xhi ylo yhi zlo zhi``, in box units."""

    lo: np.ndarray
    hi: np.ndarray
    interior: bool = True

    def match(self, x: np.ndarray) -> np.ndarray:
        """Points (3, n) inside (``RegBlock::inside``, bounds included) or outside."""
        inside = np.all((x >= self.lo[:, None]) & (x <= self.hi[:, None]), axis=0)
        return inside if self.interior else ~inside


@dataclass
class _Lattice:
    """LIGGGHTS ``lattice`` (``src/lattice.cpp``), orthogonal orient vectors."""

    style: str
    scale: float
    basis: np.ndarray  # (nbasis, 3)
    primitive: np.ndarray  # (3, 3), columns a1 a2 a3
    rotaterow: np.ndarray  # (3, 3)
    origin: np.ndarray
    spacing: np.ndarray  # xlattice, ylattice, zlattice

    def lattice2box(self, x: np.ndarray, y: np.ndarray, z: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``Lattice::lattice2box``, elementwise, in its order of operations."""
        p, r, s = self.primitive, self.rotaterow, self.scale
        x1 = p[0, 0] * x + p[0, 1] * y + p[0, 2] * z
        y1 = p[1, 0] * x + p[1, 1] * y + p[1, 2] * z
        z1 = p[2, 0] * x + p[2, 1] * y + p[2, 2] * z
        x1, y1, z1 = x1 * s, y1 * s, z1 * s
        xn = r[0, 0] * x1 + r[0, 1] * y1 + r[0, 2] * z1
        yn = r[1, 0] * x1 + r[1, 1] * y1 + r[1, 2] * z1
        zn = r[2, 0] * x1 + r[2, 1] * y1 + r[2, 2] * z1
        o, sp = self.origin, self.spacing
        return xn + sp[0] * o[0], yn + sp[1] * o[1], zn + sp[2] * o[2]

    def box2lattice(self, x: float, y: float, z: float) -> tuple[float, float, float]:
        """``Lattice::box2lattice`` of one point."""
        o, sp = self.origin, self.spacing
        x, y, z = x - sp[0] * o[0], y - sp[1] * o[1], z - sp[2] * o[2]
        c = self.rotaterow.T
        x1 = c[0, 0] * x + c[0, 1] * y + c[0, 2] * z
        y1 = c[1, 0] * x + c[1, 1] * y + c[1, 2] * z
        z1 = c[2, 0] * x + c[2, 1] * y + c[2, 2] * z
        x1, y1, z1 = x1 / self.scale, y1 / self.scale, z1 / self.scale
        q = self._priminv()
        return (q[0, 0] * x1 + q[0, 1] * y1 + q[0, 2] * z1,
                q[1, 0] * x1 + q[1, 1] * y1 + q[1, 2] * z1,
                q[2, 0] * x1 + q[2, 1] * y1 + q[2, 2] * z1)

    def _priminv(self) -> np.ndarray:
        p = self.primitive
        det = (p[0, 0] * p[1, 1] * p[2, 2] + p[0, 1] * p[1, 2] * p[2, 0]
               + p[0, 2] * p[1, 0] * p[2, 1] - p[0, 0] * p[1, 2] * p[2, 1]
               - p[0, 1] * p[1, 0] * p[2, 2] - p[0, 2] * p[1, 1] * p[2, 0])
        q = np.empty((3, 3))
        q[0, 0] = (p[1, 1] * p[2, 2] - p[1, 2] * p[2, 1]) / det
        q[1, 0] = (p[1, 2] * p[2, 0] - p[1, 0] * p[2, 2]) / det
        q[2, 0] = (p[1, 0] * p[2, 1] - p[1, 1] * p[2, 0]) / det
        q[0, 1] = (p[0, 2] * p[2, 1] - p[0, 1] * p[2, 2]) / det
        q[1, 1] = (p[0, 0] * p[2, 2] - p[0, 2] * p[2, 0]) / det
        q[2, 1] = (p[0, 1] * p[2, 0] - p[0, 0] * p[2, 1]) / det
        q[0, 2] = (p[0, 1] * p[1, 2] - p[0, 2] * p[1, 1]) / det
        q[1, 2] = (p[0, 2] * p[1, 0] - p[0, 0] * p[1, 2]) / det
        q[2, 2] = (p[0, 0] * p[1, 1] - p[0, 1] * p[1, 0]) / det
        return q


_LATTICE_BASIS = {
    "sc": [(0.0, 0.0, 0.0)],
    "bcc": [(0.0, 0.0, 0.0), (0.5, 0.5, 0.5)],
    "fcc": [(0.0, 0.0, 0.0), (0.5, 0.5, 0.0), (0.5, 0.0, 0.5), (0.0, 0.5, 0.5)],
    "hcp": [(0.0, 0.0, 0.0), (0.5, 0.5, 0.0), (0.5, 5.0 / 6.0, 0.5), (0.0, 1.0 / 3.0, 0.5)],
    "diamond": [(0.0, 0.0, 0.0), (0.0, 0.5, 0.5), (0.5, 0.0, 0.5), (0.5, 0.5, 0.0),
                (0.25, 0.25, 0.25), (0.25, 0.75, 0.75), (0.75, 0.25, 0.75),
                (0.75, 0.75, 0.25)],
    "sq": [(0.0, 0.0, 0.0)],
    "sq2": [(0.0, 0.0, 0.0), (0.5, 0.5, 0.0)],
    "hex": [(0.0, 0.0, 0.0), (0.5, 0.5, 0.0)],
}


@dataclass
class _Fix:
    fix_id: str
    group: str
    style: str
    cmd: Command
    data: dict = field(default_factory=dict)


@dataclass
class _Compute:
    compute_id: str
    group: str
    style: str
    cmd: Command
    data: dict = field(default_factory=dict)


class _VariableForce:
    """``fix addforce`` with variables: a callable for :class:`~epsd3.dem.fixes.AddForce`.

    Atoms outside the group get ``-0.0`` added, IEEE's exact additive identity, so their
    forces keep every bit (also the sign of a zero) as in LIGGGHTS, which does not touch them.
    """

    def __init__(self, runner: ScriptRunner, index: np.ndarray, n: int,
                 parts: Sequence[tuple[str, float | str]]) -> None:
        self.runner, self.index, self.parts = runner, index, tuple(parts)
        self.buf = np.full((3, n), -0.0)
        for k, (kind, value) in enumerate(self.parts):
            if kind == "const":
                self.buf[k, index] = value

    def __call__(self, sim: Simulation) -> np.ndarray:
        runner, buf, index = self.runner, self.buf, self.index
        with runner.variables.memoized():  # the state is fixed during post_force
            for k, (kind, name) in enumerate(self.parts):
                if kind == "equal":
                    buf[k, index] = runner.variables.evaluate(str(name), runner)
                elif kind == "atom":
                    buf[k, index] = np.asarray(runner.variables.evaluate(str(name), runner))[
                        index]
        return buf


# ----------------------------------------------------------------------------- thermo
_THERMO_NAMES = {
    "step": ("Step", "bigint"), "elapsed": ("Elapsed", "bigint"),
    "elaplong": ("Elaplong", "bigint"), "dt": ("Dt", "float"), "time": ("Time", "float"),
    "cpu": ("CPU", "float"), "atoms": ("Atoms", "bigint"), "ke": ("KinEng", "float"),
    "vol": ("Volume", "float"), "lx": ("Lx", "float"), "ly": ("Ly", "float"),
    "lz": ("Lz", "float"), "xlo": ("Xlo", "float"), "xhi": ("Xhi", "float"),
    "ylo": ("Ylo", "float"), "yhi": ("Yhi", "float"), "zlo": ("Zlo", "float"),
    "zhi": ("Zhi", "float"),
}
_REF = re.compile(r"^([cfv])_([A-Za-z0-9_]+)(?:\[(\d+)\])?$")


@dataclass
class _Thermo:
    keywords: tuple[str, ...] = ("step", "atoms", "ke", "cpu")
    every: int = 0
    every_variable: str | None = None
    format_int: str | None = None
    format_float: str | None = None
    format_column: dict[int, str] = field(default_factory=dict)
    norm: bool | None = None
    lost: str = "ignore"


# ----------------------------------------------------------------------------- runner
class ScriptRunner:
    """The interpreter behind :func:`run_script`; one command at a time.

    It implements the :class:`~epsd3.liggghts.formula_tree.VariableContext` protocol, so
    formulas see the current state.

    Parameters
    ----------
    folder : path-like
        Folder that relative file names are resolved against.
    name : str, optional
        Script name for messages.
    progress : bool
        Progress bar on standard error during runs (if it is a terminal).
    log : text stream, optional
        Thermo output and messages (standard output by default).
    precision : {"float64", "float32"}
        Of the contact laws, as :func:`run_script`.
    dry_run : bool, default False
        The mode behind ``epsd3 check``: every command is judged as in a real run, but a
        ``run N`` only sets up (run-init checks, forces, thermo and dump values at the setup
        step) and steps nothing, and no file is written. Afterwards the state is *stale*:
        whatever reads positions, velocities, computes or thermo values other than ``step``,
        ``dt`` and ``time`` raises :class:`~epsd3.errors.CannotTell`.

    Attributes
    ----------
    on_step : callable or None
        If set, called as ``on_step(sim)`` after every step of every run, with the
        :class:`~epsd3.dem.simulation.Simulation` at the end of that step (used by
        :mod:`epsd3.analysis.tradeoff` to measure along a run; None costs nothing).
    last_good : pathlib.Path or None
        Where the guard of a run writes the last good state when the run goes unstable
        (:class:`~epsd3.dem.guard.Guard`; the script's folder by default); None writes nothing.

    Examples
    --------
    >>> from epsd3.lexer import parse_script
    >>> runner = ScriptRunner(".", log=io.StringIO())  # doctest: +SKIP
    >>> for cmd in parse_script(text): runner.execute(cmd)  # doctest: +SKIP
    """

    def __init__(self, folder: str | os.PathLike[str] = ".", *, name: str | None = None,
                 progress: bool = False, log: TextIO | None = None,
                 precision: str = "float64", dry_run: bool = False) -> None:
        self.folder = Path(folder)
        self.dry_run = dry_run
        self._processors_error: Command | None = None
        self._folders: set[str] = set()  # made by shell mkdir in a dry run (normalised)
        self.stale = False  # a dry run skipped steps: the state is not LIGGGHTS' any more
        self.precision = precision
        self.name = name
        self.progress = progress
        self.log = log if log is not None else sys.stdout
        self.units: str = "lj"
        self.dimension = 3
        self.boundary = "pppppp"
        self.atom_style: str | None = None
        self.newton_pair = True
        self.comm_vel = False
        self.atom_map = False
        self.box_lo: np.ndarray | None = None
        self.box_hi: np.ndarray | None = None
        self.ntypes = 0
        self.regions: dict[str, _Region] = {}
        self.lattice: _Lattice | None = None
        self.registry: PropertyRegistry | None = None
        self.soft_particles = False
        self.hard_particles = False
        self.p = Particles(np.zeros((3, 0)), np.zeros((3, 0)), np.zeros((3, 0)), np.zeros(0),
                           np.zeros(0), np.zeros(0, np.int64), np.zeros(0, np.int64))
        self.density = np.zeros(0)
        self.groups: dict[str, np.ndarray] = {"all": np.zeros(0, bool)}
        self._index_of: dict[int, int] | None = None
        self._views: dict[str, np.ndarray] | None = None
        self.pair_model: ContactModel | None = None
        self.pair_parsed: ParsedModel | None = None
        self.pair_generation = 0
        self.pair_coeff = False
        self.fixes: dict[str, _Fix] = {}
        self.computes: dict[str, _Compute] = {}
        self.variables = Variables(self.folder)
        self.dt: float | None = None
        self.atime = 0.0
        self.atimestep = 0
        self.skin: float | None = None
        self.neigh = {"delay": 10, "every": 1, "check": True, "cdf": 1.0}
        self.thermo = _Thermo()
        self.dumps: dict[str, Dump] = {}
        self.step = 0
        self.sim: Simulation | None = None
        self._offset = 0  # +1 while forces of the next step are computed (LIGGGHTS' ntimestep)
        self._window: tuple[int, int] | None = None
        self._run_start = 0.0
        self._pairs: PairList | None = None
        self._pairs_generation = -1
        self._wall_hist: dict[str, np.ndarray] = {}
        self._runs: list[RunSummary] = []
        self._thermo_blocks: list[ThermoBlock] = []
        self._files: list[Path] = []
        self._cmd: Command | None = None
        self._walls: dict[str, PlaneWall] = {}
        self._warned_lost = False
        self._next_dump = 0
        self._next_thermo = 0
        self.on_step: Callable[[Simulation], None] | None = None
        self.last_good: Path | None = self.folder
        self.frontend = Frontend(self, folder=self.folder, log=self.log)

    # ------------------------------------------------------------------ public
    @property
    def context(self) -> ScriptRunner:
        """The state formulas see: this runner
        (:class:`~epsd3.liggghts.formula_tree.VariableContext`)."""
        return self

    def execute(self, cmd: Command) -> None:
        """Run one command as read by :func:`~epsd3.lexer.parse_script`.

        ``$`` variables are substituted first; control commands (``variable``, ``if``,
        ``include``...) go to :attr:`frontend`. Scripts with loops and jumps need
        :func:`run_script`, which reads them line by line.

        Raises
        ------
        ParseError
            With the command's file, line and text.
        """
        if cmd.triple_quoted:
            raise cmd.error("Input line quote not followed by whitespace (LIGGGHTS 3.8.0 "
                            "does not support triple quotes)")
        if cmd.substitutes:
            cmd = self._substitute(cmd)
        self.frontend.execute(cmd)

    def make_folders(self, cmd: Command, names: tuple[str, ...]) -> None:
        """``shell mkdir NAMES`` in the script's folder; a dry run only remembers them."""
        for name in names:
            path = resolve(self.folder, name)
            if self.dry_run:
                self._folders.add(os.path.normpath(path))
                continue
            with contextlib.suppress(OSError):  # mkdir(2), not recursive; failures ignored
                path.mkdir()

    def clear(self, cmd: Command) -> None:
        """``clear`` is outside the subset: a new script is a new ``epsd3 run``."""
        raise cmd.unsupported(f"clear is {_SUBSET}: split the script at the clear")

    def command(self, cmd: Command) -> None:
        """Run one substituted, non-control command (the front end's backend call).

        Raises
        ------
        ParseError
            With the command's file, line and text.
        """
        self._cmd = cmd
        try:
            if not self.dry_run:  # epsd3 check judges the words itself, before the dry run
                grammar.check_syntax(cmd, self.dimension, atom_style=self.atom_style)
            handler = getattr(self, "_c_" + cmd.name.replace("/", "_"), None)
            if handler is None or cmd.name.startswith("_"):
                why = _UNSUPPORTED.get(cmd.name, _SUBSET)
                if cmd.name == "displace_atoms" and "random" in cmd.args:
                    why = _RANDOM
                raise cmd.unsupported(f"{cmd.name}: {why}")
            handler(cmd)
        except UnsupportedError as exc:
            if exc.line is None:
                raise cmd.unsupported(str(exc)) from exc
            raise
        except ParseError as exc:
            if exc.line is None:
                raise cmd.error(str(exc)) from exc
            raise
        except (Epsd3Error, OSError) as exc:
            raise cmd.error(str(exc)) from exc

    def close(self) -> None:
        """Close every dump file."""
        for dump in self.dumps.values():
            dump.close()

    def result(self, path: str | os.PathLike[str]) -> ScriptResult:
        """The :class:`ScriptResult` so far."""
        files = list(self._files)
        for d in self.dumps.values():
            files += [f for f in d.written if f not in files]
        return ScriptResult(Path(path), self.step, tuple(self._runs),
                            tuple(self._thermo_blocks), tuple(files), self.sim)

    # ------------------------------------------------------------------ VariableContext
    def keyword(self, name: str) -> float:
        """A thermo keyword's value now (``step``, ``time``, ``atoms``, ``ke``, ``vol``...)."""
        if name not in _THERMO_NAMES:
            raise KeyError(name)
        if name not in ("step", "dt", "time"):
            self._need_state(f"the thermo keyword {name}")
        return float(self._thermo_keyword(name))

    def _need_state(self, what: str) -> None:
        """Raise :class:`CannotTell` if ``what`` reads a state that a dry run did not step."""
        if self.stale:
            raise CannotTell(f"{what} after a run that epsd3 check does not step")

    def variable(self, name: str) -> float | np.ndarray:
        """The value of variable ``name``."""
        if name not in self.variables:
            raise KeyError(name)
        return self.variables.evaluate(name, self)

    def atom_value(self, attribute: str, atom_id: int) -> float:
        """``attribute`` of the atom with ID ``atom_id``."""
        self._need_state(f"{attribute}[{atom_id}]")
        if not self.atom_map:
            raise InputError("Variable requires atom map: x[N]-style references need "
                             "`atom_modify map array` (as in LIGGGHTS)")
        if self._index_of is None:
            self._index_of = {int(a): k for k, a in enumerate(self.p.id.tolist())}
        if self._views is None:
            self._views = self._attribute_views()
        return float(self._views[attribute][self._index_of[int(atom_id)]])

    def atom_vector(self, attribute: str) -> np.ndarray:
        """``attribute`` of every atom, in creation order (views of the state)."""
        self._need_state(f"the per-atom {attribute}")
        if self._views is None:
            self._views = self._attribute_views()
        return self._views[attribute]

    def _attribute_views(self) -> dict[str, np.ndarray]:
        p = self.p
        views = {"id": p.id, "type": p.type, "mass": p.mass, "r": p.radius,
                 "radius": p.radius, "density": self.density}
        for name, arr in (("", p.x), ("v", p.v), ("f", p.force), ("omega", p.omega),
                          ("tq", p.torque)):
            for k, c in enumerate("xyz"):
                views[name + c] = arr[k]
        return views

    def compute(self, compute_id: str, index: int | tuple[int, int] | None
                ) -> float | np.ndarray:
        """``c_ID``, ``c_ID[i]`` for the computes epsd3 provides."""
        comp = self.computes.get(compute_id)
        if comp is None:
            raise KeyError(compute_id)
        self._need_state(f"c_{compute_id}")
        return self._compute_value(comp, index)

    def fix(self, fix_id: str, index: int | tuple[int, int] | None) -> float | np.ndarray:
        """No supported fix provides global or per-atom values."""
        raise KeyError(fix_id)

    def run_window(self) -> tuple[int, int] | None:
        """First and last step of the current run."""
        return self._window

    # ------------------------------------------------------------------ state helpers
    def _now(self) -> int:
        return (self.sim.step_count + self._offset) if self.sim is not None and \
            self._window is not None else self.step

    def _need_box(self, cmd: Command, what: str) -> None:
        if self.box_lo is None:
            raise cmd.error(f"{what} command before simulation box is defined")

    def _group(self, cmd: Command, name: str) -> np.ndarray:
        if name not in self.groups:
            raise cmd.error(f"Could not find group ID {name!r}")
        return self.groups[name]

    def _message(self, text: str) -> None:
        self.log.write(text + "\n")

    def _substitute(self, cmd: Command) -> Command:
        """``$x``, ``${name}``, ``$(expr)`` of a command read ahead by ``parse_script``."""
        new = parse_script(self.frontend._substituted(cmd, cmd.text), path=cmd.path)
        if len(new) != 1:
            raise cmd.error("substituted command is empty")
        return Command(new[0].name, new[0].args, cmd.line, new[0].text, cmd.path, False,
                       new[0].triple_quoted)

    def _add_atoms(self, x: np.ndarray, types: np.ndarray, ids: np.ndarray | None = None,
                   diameter: np.ndarray | None = None,
                   density: np.ndarray | None = None) -> None:
        """Append atoms (LIGGGHTS ``AtomVecSphere::create_atom`` / ``data_atom``)."""
        k = x.shape[1]
        p = self.p
        if ids is None:  # Atom::tag_extend
            start = int(p.id.max()) if p.n else 0
            ids = np.arange(start + 1, start + 1 + k, dtype=np.int64)
        radius = np.full(k, 0.5) if diameter is None else 0.5 * diameter
        rho = np.full(k, 1.0) if density is None else density.astype(np.float64)
        mass = np.where(radius == 0.0, rho, mass_from_density(radius, rho, self.dimension))
        self.p = Particles(np.concatenate([p.x, x], axis=1), np.concatenate(
            [p.v, np.zeros((3, k))], axis=1), np.concatenate([p.omega, np.zeros((3, k))], axis=1),
            np.concatenate([p.radius, radius]), np.concatenate([p.mass, mass]),
            np.concatenate([p.type, types.astype(np.int64)]),
            np.concatenate([p.id, ids.astype(np.int64)]))
        self.p.force[:, :p.n] = p.force
        self.p.torque[:, :p.n] = p.torque
        self.density = np.concatenate([self.density, rho])
        for name, mask in self.groups.items():
            self.groups[name] = np.concatenate([mask, np.full(k, name == "all")])
        self._index_of = self._views = None
        self._message(f"Created {k} atoms")

    # ------------------------------------------------------------------ setup commands
    def _c_units(self, cmd: Command) -> None:
        if self.box_lo is not None:
            raise cmd.error("Units command after simulation box is defined")
        if len(cmd.args) != 1:
            raise cmd.error("Illegal units command")
        if cmd.args[0] not in ("si", "cgs"):
            raise cmd.unsupported(f"units {cmd.args[0]} is {_SUBSET}: epsd3's contact laws use "
                                  "unit factors of 1 (use si or cgs)")
        self.units = cmd.args[0]

    def _c_dimension(self, cmd: Command) -> None:
        if self.box_lo is not None:
            raise cmd.error("Dimension command after simulation box is defined")
        if cmd.args not in (("2",), ("3",)):
            raise cmd.error("Illegal dimension command")
        self.dimension = int(cmd.args[0])

    def _c_atom_style(self, cmd: Command) -> None:
        if self.box_lo is not None:
            raise cmd.error("Atom_style command after simulation box is defined")
        if cmd.args not in (("granular",), ("sphere",)):
            raise cmd.unsupported(f"atom_style {' '.join(cmd.args)} is {_SUBSET} (use granular)")
        self.atom_style = "granular"

    def _c_boundary(self, cmd: Command) -> None:
        if self.box_lo is not None:
            raise cmd.error("Boundary command after simulation box is defined")
        if len(cmd.args) != 3 or any(len(w) not in (1, 2) for w in cmd.args):
            raise cmd.error("Illegal boundary command")
        letters = "".join(w * 2 if len(w) == 1 else w for w in cmd.args)
        if any(c not in "pfsm" for c in letters):
            raise cmd.error("Illegal boundary command")
        for d in range(3):
            pair = letters[2 * d:2 * d + 2]
            if ("p" in pair) and pair != "pp":
                raise cmd.error("Both sides of boundary must be periodic")
            if pair[0] in "sm" or pair[1] in "sm":
                raise cmd.unsupported("shrink-wrapped boundaries (s, m) are " + _SUBSET
                                      + ": use f with a box that holds the scene")
            if pair == "pp" and d < 2:
                raise cmd.unsupported("periodic boundaries are " + _SUBSET + " (epsd3's stepper "
                                      "has no periodic images); only z may be periodic, in 2D")
        self.boundary = letters

    def _c_newton(self, cmd: Command) -> None:
        if not cmd.args or len(cmd.args) > 2 or any(w not in ("on", "off") for w in cmd.args):
            raise cmd.error("Illegal newton command")
        self.newton_pair = cmd.args[0] == "on"

    def _c_communicate(self, cmd: Command) -> None:
        args = cmd.args
        if not args or args[0] not in ("single", "multi"):
            raise cmd.error("Illegal communicate command")
        i = 1
        while i < len(args):
            if i + 1 >= len(args):
                raise cmd.error("Illegal communicate command")
            if args[i] == "vel":
                if args[i + 1] not in ("yes", "no"):
                    raise cmd.error("Illegal communicate command")
                self.comm_vel = args[i + 1] == "yes"
            elif args[i] == "cutoff":
                cmd.to_float(args[i + 1])
            else:
                raise cmd.unsupported(f"communicate keyword {args[i]!r} is {_SUBSET}")
            i += 2

    def _c_atom_modify(self, cmd: Command) -> None:
        args, i = cmd.args, 0
        if not args:
            raise cmd.error("Illegal atom_modify command")
        while i < len(args):
            key = args[i]
            if key == "map" and i + 1 < len(args) and args[i + 1] in ("array", "hash"):
                self.atom_map, i = True, i + 2
            elif key == "id" and i + 1 < len(args) and args[i + 1] in ("yes", "no"):
                if args[i + 1] == "no":
                    raise cmd.unsupported("atom_modify id no is " + _SUBSET)
                i += 2
            elif key == "sort" and i + 2 < len(args):
                cmd.to_int(args[i + 1])
                cmd.to_float(args[i + 2])
                i += 3
            else:
                raise cmd.unsupported(f"atom_modify keyword {key!r} is {_SUBSET} or malformed")

    def _c_processors(self, cmd: Command) -> None:
        """One process: ``processors * * *`` or a grid of 1 x 1 x 1 (the grammar judges
        the words; any other grid is LIGGGHTS' "Specified processors != physical
        processors" at the box)."""
        grid = [w for w in cmd.args[:3] if w != "*"]
        if any(w.isdigit() and int(w) != 1 for w in grid):
            self._processors_error = cmd
        elif len(cmd.args) > 3:
            raise cmd.unsupported(f"processors keywords are {_SUBSET} (a serial run)")

    def _c_soft_particles(self, cmd: Command) -> None:
        self.soft_particles = self._yes_no(cmd)
        if self.registry is not None:
            self.registry.soft_particles = self.soft_particles

    def _c_hard_particles(self, cmd: Command) -> None:
        self.hard_particles = self._yes_no(cmd)
        if self.registry is not None:
            self.registry.hard_particles = self.hard_particles

    @staticmethod
    def _yes_no(cmd: Command) -> bool:
        if cmd.args not in (("yes",), ("no",)):
            raise cmd.error(f"Illegal {cmd.name} command")
        return cmd.args[0] == "yes"

    # ------------------------------------------------------------------ box and atoms
    def _c_region(self, cmd: Command) -> None:
        args = cmd.args
        if len(args) < 2:
            raise cmd.error("Illegal region command")
        if args[1] != "block":
            raise cmd.unsupported(f"region style {args[1]} is {_SUBSET} (use block)")
        if len(args) < 8:
            raise cmd.error("Illegal region command")
        if args[0] in self.regions:
            raise cmd.error("Reuse of region ID")
        scale, interior = False, True
        i = 8
        while i < len(args):
            if i + 1 >= len(args):
                raise cmd.error("Illegal region command")
            if args[i] == "units" and args[i + 1] in ("box", "lattice"):
                scale = args[i + 1] == "lattice"
            elif args[i] == "side" and args[i + 1] in ("in", "out"):
                interior = args[i + 1] == "in"
            else:
                raise cmd.unsupported(f"region keyword {args[i]!r} is {_SUBSET} or malformed")
            i += 2
        bounds = []
        for k, word in enumerate(args[2:8]):
            if word in ("INF", "EDGE"):
                if self.box_lo is None:
                    raise cmd.error("Cannot use region INF or EDGE when box does not exist")
                edge = (self.box_lo if k % 2 == 0 else self.box_hi)[k // 2]
                bounds.append((-_BIG if k % 2 == 0 else _BIG) if word == "INF" else edge)
            else:
                v = cmd.to_float(word)
                if scale:
                    sp = self.lattice.spacing if self.lattice is not None else np.ones(3)
                    v *= float(sp[k // 2])
                bounds.append(v)
        lo, hi = np.array(bounds[0::2]), np.array(bounds[1::2])
        if np.any(lo > hi):
            raise cmd.error("Illegal region block command")
        self.regions[args[0]] = _Region(lo, hi, interior)

    def _c_create_box(self, cmd: Command) -> None:
        if self.box_lo is not None:
            raise cmd.error("Cannot create_box after simulation box is defined")
        if not cmd.args:
            raise cmd.error("Illegal create_box command")
        if self.atom_style is None:
            raise cmd.unsupported("atom_style granular must come before create_box for epsd3 "
                                  "(LIGGGHTS' default atom style 'atomic' has no radius)")
        if len(cmd.args) == 1:  # 3.8.0 has no simulation_domain command to make that region
            raise cmd.error("Create_box did not find region created by simulation_domain "
                            "command. Ensure that the simulation_domain command preceedes the "
                            "create_box command")
        if len(cmd.args) > 2 and cmd.args[2] == "bonds":
            raise cmd.unsupported(f"create_box ... bonds is {_SUBSET}")
        n = cmd.to_int(cmd.args[0])  # words after the region are ignored, as in LIGGGHTS
        if n <= 0:
            raise cmd.error("Illegal create_box command")
        region = self.regions.get(cmd.args[1])
        if region is None:
            raise cmd.error("Create_box region ID does not exist")
        if not region.interior:  # side out: LIGGGHTS' region has no bounding box
            raise cmd.error("Create_box region does not support a bounding box")
        if np.any(np.abs(np.concatenate([region.lo, region.hi])) >= _BIG):
            raise cmd.unsupported(f"a create_box region reaching INF or EDGE is {_SUBSET}")
        self._make_box(cmd, region.lo.copy(), region.hi.copy(), n)

    def _make_box(self, cmd: Command, lo: np.ndarray, hi: np.ndarray, ntypes: int) -> None:
        if self._processors_error is not None:
            raise cmd.error("Specified processors != physical processors (the processors "
                            f"command at line {self._processors_error.line}; a serial run)")
        if ntypes > MAX_ATOM_TYPES:
            raise cmd.unsupported(f"{ntypes} atom types: epsd3 follows at most "
                                  f"{MAX_ATOM_TYPES} (its type-pair tables hold ntypes^2 values)")
        if self.dimension == 2 and self.boundary[4:6] != "pp":
            raise cmd.error("Cannot run 2d simulation with nonperiodic Z dimension")
        periodic = [d for d in range(3) if self.boundary[2 * d] == "p"]
        if periodic and (periodic != [2] or self.dimension != 2):
            raise cmd.unsupported("periodic boundaries are " + _SUBSET + " (epsd3's stepper "
                                  "has no periodic images); only z may be periodic, in 2D")
        self.box_lo, self.box_hi, self.ntypes = lo, hi, ntypes
        self.registry = PropertyRegistry(ntypes, self.units, self.soft_particles,
                                         self.hard_particles)
        self._message("Created orthogonal box = ({:g} {:g} {:g}) to ({:g} {:g} {:g})".format(
            *lo, *hi))

    def _c_lattice(self, cmd: Command) -> None:
        args = cmd.args
        if len(args) < 2:
            raise cmd.error("Illegal lattice command")
        style = args[0]
        if style == "none":
            if len(args) != 2:
                raise cmd.error("Illegal lattice command")
            self.lattice = None
            return
        if style not in _LATTICE_BASIS:
            raise cmd.unsupported(f"lattice style {style} is {_SUBSET} or illegal")
        if (self.dimension == 2) != (style in ("sq", "sq2", "hex")):
            raise cmd.error("Lattice style incompatible with simulation dimension")
        scale = cmd.to_float(args[1])
        if scale <= 0.0:
            raise cmd.error("Illegal lattice command")
        origin = np.zeros(3)
        orient = [np.array([1, 0, 0]), np.array([0, 1, 0]), np.array([0, 0, 1])]
        spacing = None
        a = np.eye(3)
        if style == "hex":
            a[1, 1] = math.sqrt(3.0)
        if style == "hcp":
            a[1, 1], a[2, 2] = math.sqrt(3.0), math.sqrt(8.0 / 3.0)
        i = 2
        while i < len(args):
            key = args[i]
            if key == "origin" and i + 3 < len(args):
                origin = np.array([cmd.to_float(w) for w in args[i + 1:i + 4]])
                if np.any((origin < 0.0) | (origin >= 1.0)):
                    raise cmd.error("Illegal lattice command: origin must be in [0, 1)")
                i += 4
            elif key == "orient" and i + 4 < len(args) and args[i + 1] in ("x", "y", "z"):
                orient["xyz".index(args[i + 1])] = np.array(
                    [cmd.to_int(w) for w in args[i + 2:i + 5]])
                i += 5
            elif key == "spacing" and i + 3 < len(args):
                spacing = np.array([cmd.to_float(w) for w in args[i + 1:i + 4]])
                if np.any(spacing <= 0.0):
                    raise cmd.error("Lattice spacings are invalid")
                i += 4
            else:
                raise cmd.unsupported(f"lattice keyword {key!r} is {_SUBSET} or malformed")
        ox, oy, oz = orient
        if ox @ oy or oy @ oz or ox @ oz:
            raise cmd.error("Lattice orient vectors are not orthogonal")
        if np.cross(ox, oy) @ oz <= 0:
            raise cmd.error("Lattice orient vectors are not right-handed")
        if self.dimension == 2 and (origin[2] != 0.0 or ox[2] or oy[2] or oz[0] or oz[1]):
            raise cmd.error("Lattice settings are not compatible with 2d simulation")
        rot = np.array([o / math.sqrt(float(o @ o)) for o in orient])
        lat = _Lattice(style, scale, np.array(_LATTICE_BASIS[style]), a, rot, origin,
                       np.zeros(3))
        if spacing is None:
            corners = np.array([[x, y, z] for z in (0.0, 1.0) for y in (0.0, 1.0)
                                for x in (0.0, 1.0)]).T
            bx, by, bz = lat.lattice2box(corners[0], corners[1], corners[2])
            lat.spacing = np.array([bx.max() - bx.min(), by.max() - by.min(),
                                    bz.max() - bz.min()])
        else:
            lat.spacing = spacing * scale
        self.lattice = lat
        self._message("Lattice spacing in x,y,z = {:g} {:g} {:g}".format(*lat.spacing))

    def _c_create_atoms(self, cmd: Command) -> None:
        self._need_box(cmd, "Create_atoms")
        args = cmd.args
        if len(args) < 2:
            raise cmd.error("Illegal create_atoms command")
        itype = cmd.to_int(args[0])
        if not 1 <= itype <= self.ntypes:
            raise cmd.error("Invalid atom type in create_atoms command")
        style = args[1]
        if style == "random":
            raise cmd.unsupported("create_atoms random: " + _RANDOM)
        if style == "single":
            if len(args) < 5:
                raise cmd.error("Illegal create_atoms command")
            xone = np.array([cmd.to_float(w) for w in args[2:5]])
            i = 5
        elif style == "region":
            if len(args) < 3 or args[2] not in self.regions:
                raise cmd.error("Create_atoms region ID does not exist")
            i = 3
        elif style == "box":
            i = 2
        else:
            raise cmd.error("Illegal create_atoms command")
        scale = False
        nbasis = 0 if self.lattice is None else len(self.lattice.basis)
        basistype = [itype] * nbasis
        while i < len(args):
            key = args[i]
            if key == "units" and i + 1 < len(args) and args[i + 1] in ("box", "lattice"):
                scale, i = args[i + 1] == "lattice", i + 2
            elif key == "basis" and i + 2 < len(args):
                b, t = cmd.to_int(args[i + 1]), cmd.to_int(args[i + 2])
                if not (1 <= b <= nbasis and 1 <= t <= self.ntypes):
                    raise cmd.error("Invalid basis setting in create_atoms command")
                basistype[b - 1] = t
                i += 3
            elif key == "remap" and i + 1 < len(args) and args[i + 1] in ("yes", "no"):
                i += 2
            else:
                raise cmd.unsupported(f"create_atoms keyword {key!r} is {_SUBSET} or malformed")
        assert self.box_lo is not None and self.box_hi is not None
        lo, hi = self.box_lo.copy(), self.box_hi.copy()
        if style == "single":
            if scale:
                if self.lattice is None:
                    raise cmd.error("Use of create_atoms with undefined lattice")
                xone = xone * self.lattice.spacing
            if np.all((xone >= lo) & (xone < hi)):
                self._add_atoms(xone[:, None], np.array([itype]))
            else:
                self._message("Created 0 atoms")
            return
        if self.lattice is None:
            raise cmd.error("Cannot create atoms with undefined lattice")
        for d in range(3):  # periodic: the insertion box is shifted by EPSILON
            if self.boundary[2 * d] == "p":
                eps = (hi[d] - lo[d]) * 1.0e-6
                lo[d] -= eps
                hi[d] -= 2.0 * eps
        x, types = self._lattice_points(style, args[2] if style == "region" else None,
                                        basistype)
        inside = np.all((x >= lo[:, None]) & (x < hi[:, None]), axis=0)
        self._add_atoms(x[:, inside], types[inside])

    def _lattice_points(self, style: str, region: str | None, basistype: list[int]
                        ) -> tuple[np.ndarray, np.ndarray]:
        """``CreateAtoms::add_lattice``: candidate points in LIGGGHTS' loop order."""
        lat = self.lattice
        assert lat is not None and self.box_lo is not None and self.box_hi is not None
        lo, hi = self.box_lo, self.box_hi
        pts = [lat.box2lattice(x, y, z) for z in (lo[2], hi[2]) for y in (lo[1], hi[1])
               for x in (lo[0], hi[0])]
        mins = [min(p[d] for p in pts) for d in range(3)]
        maxs = [max(p[d] for p in pts) for d in range(3)]
        if not all(math.isfinite(m) for m in (*mins, *maxs)):
            raise self._cmd.unsupported("the lattice spacing is too small for this box: "
                                        "the count of lattice points is not finite")
        lows = [int(m) - 1 - (m < 0.0) for m in mins]
        highs = [int(m) + 1 for m in maxs]
        count = math.prod(h - lo + 1 for lo, h in zip(lows, highs, strict=True))
        count *= len(lat.basis)
        if count > MAX_ATOMS:
            raise self._cmd.unsupported(
                f"create_atoms would try {count:.3g} lattice points; epsd3 creates at most "
                f"{MAX_ATOMS} atoms (a coarser lattice or a smaller region/box)")
        k, j, i = np.meshgrid(np.arange(lows[2], highs[2] + 1), np.arange(lows[1], highs[1] + 1),
                              np.arange(lows[0], highs[0] + 1), indexing="ij")
        cells = np.stack([i.ravel(), j.ravel(), k.ravel()]).astype(np.float64)
        lx = (cells[0][:, None] + lat.basis[:, 0][None, :]).ravel()
        ly = (cells[1][:, None] + lat.basis[:, 1][None, :]).ravel()
        lz = (cells[2][:, None] + lat.basis[:, 2][None, :]).ravel()
        types = np.tile(np.array(basistype, dtype=np.int64), cells.shape[1])
        x = np.stack(lat.lattice2box(lx, ly, lz))
        if region is not None:
            keep = self.regions[region].match(x)
            x, types = x[:, keep], types[keep]
        return x, types

    def _c_read_data(self, cmd: Command) -> None:
        if self.box_lo is not None:
            raise cmd.error("Cannot read_data after simulation box is defined")
        if self.atom_style is None:
            raise cmd.error("atom_style granular must come before read_data")
        if len(cmd.args) != 1:
            raise cmd.unsupported(f"read_data keywords are {_SUBSET}: give only the file name")
        path = resolve(self.folder, cmd.args[0])
        lines = decode_script(read_script_bytes(path, limit=MAX_DATA_BYTES, shown=cmd.path,
                                                line=cmd.line, text=cmd.text,
                                                kind="data file")).split("\n")
        name = os.fspath(path)

        def fail(number: int, message: str) -> ParseError:
            return ParseError(message, path=name, line=number, text=lines[number - 1])

        header: dict[str, float] = {}
        n = 1
        sections: list[tuple[str, int]] = []
        while n < len(lines):
            text = lines[n].split("#", 1)[0].strip()
            n += 1
            if not text:
                continue
            words = text.split()
            if re.fullmatch(r"[A-Z][A-Za-z ]*", text):
                sections.append((text, n))
                break
            tail = " ".join(w for w in words if not re.fullmatch(r"[-+.0-9eE]+", w))
            nums = [w for w in words if re.fullmatch(r"[-+.0-9eE]+", w)]
            if tail in ("atoms", "atom types") and len(nums) == 1:
                header[tail] = c_atoi(nums[0])  # sscanf("%d"): "1e400 atoms" is 1 atom
            elif tail in ("xlo xhi", "ylo yhi", "zlo zhi") and len(nums) == 2:
                header[tail.split()[0]] = float(nums[0])
                header[tail.split()[1]] = float(nums[1])
            elif tail in ("bonds", "angles", "dihedrals", "impropers", "bond types",
                          "angle types", "dihedral types", "improper types",
                          "extra bond per atom") and len(nums) == 1 and float(nums[0]) == 0:
                pass
            else:
                raise fail(n - 1, f"read_data header line {text!r} is {_SUBSET} or unknown")
        if "atom types" not in header or "atoms" not in header:
            raise ParseError("read_data: the header needs 'N atoms' and 'N atom types'",
                             path=name)
        natoms, ntypes = int(header["atoms"]), int(header["atom types"])
        if natoms > MAX_ATOMS or natoms < 0:
            raise cmd.unsupported(f"read_data: {natoms} atoms; epsd3 creates at most "
                                  f"{MAX_ATOMS} atoms")
        lo = np.array([header.get(k, -0.5) for k in ("xlo", "ylo", "zlo")])
        hi = np.array([header.get(k, 0.5) for k in ("xhi", "yhi", "zhi")])
        data: dict[str, list[tuple[int, list[str]]]] = {}
        i = sections[0][1] if sections else len(lines)
        current = sections[0][0] if sections else None
        while current is not None:
            if current not in ("Atoms", "Velocities"):
                raise fail(i - 1, f"read_data section {current!r} is {_SUBSET} (granular "
                                  "data files have Atoms and Velocities)")
            rows: list[tuple[int, list[str]]] = []
            while i < len(lines) and not lines[i].split("#", 1)[0].strip():
                i += 1
            while len(rows) < natoms:
                if i >= len(lines):
                    raise ParseError(f"Unexpected end of data file in section {current}",
                                     path=name)
                words = lines[i].split("#", 1)[0].split()
                i += 1
                if not words:
                    raise fail(i - 1, f"Unexpected empty line in section {current}")
                rows.append((i, words))
            data[current] = rows
            current = None
            while i < len(lines):
                text = lines[i].split("#", 1)[0].strip()
                i += 1
                if text:
                    current = text
                    break
        if "Atoms" not in data:
            raise ParseError("read_data: no Atoms section", path=name)
        self._make_box(cmd, lo, hi, ntypes)
        atoms = np.zeros((natoms, 7))
        for k, (number, words) in enumerate(data["Atoms"]):
            if len(words) not in (7, 10):
                raise fail(number, "Incorrect atom format in data file (granular: id type "
                                   "diameter density x y z [ix iy iz])")
            try:
                atoms[k] = [float(w) for w in words[:7]]
            except ValueError:
                raise fail(number, "Incorrect atom format in data file") from None
            if atoms[k, 0] <= 0 or atoms[k, 0] != int(atoms[k, 0]):
                raise fail(number, "Invalid atom ID in Atoms section of data file")
            if not 1 <= atoms[k, 1] <= ntypes:
                raise fail(number, "Invalid atom type in Atoms section of data file")
            if atoms[k, 2] < 0.0:
                raise fail(number, "Invalid radius in Atoms section of data file")
            if atoms[k, 3] <= 0.0:
                raise fail(number, "Invalid density in Atoms section of data file")
        ids = atoms[:, 0].astype(np.int64)
        if np.unique(ids).size != ids.size:
            raise ParseError("Duplicate atom IDs in data file", path=name)
        x = atoms[:, 4:7].T.copy()
        if not np.all((x >= lo[:, None]) & (x < hi[:, None])):
            raise ParseError("Did not assign all atoms correctly: an atom of the data file "
                             "lies outside the box", path=name)
        self._add_atoms(x, atoms[:, 1].astype(np.int64), ids, atoms[:, 2], atoms[:, 3])
        if "Velocities" in data:
            where = {int(a): k for k, a in enumerate(ids.tolist())}
            for number, words in data["Velocities"]:
                if len(words) != 7:
                    raise fail(number, "Incorrect velocity format in data file (granular: "
                                       "id vx vy vz omegax omegay omegaz)")
                try:
                    vals = [float(w) for w in words[1:]]
                    k = where[int(words[0])]
                except (ValueError, KeyError):
                    raise fail(number, "Invalid atom ID in Velocities section of data "
                                       "file") from None
                self.p.v[:, k] = vals[:3]
                self.p.omega[:, k] = vals[3:]

    def _selection(self, cmd: Command, style: str, ident: str) -> np.ndarray:
        p = self.p
        if style == "atom":
            lo, hi = type_bounds(ident, 2**31 - 1)
            return (p.id >= lo) & (p.id <= hi)
        if style == "type":
            lo, hi = type_bounds(ident, self.ntypes)
            return (p.type >= lo) & (p.type <= hi)
        if style == "group":
            if ident not in self.groups:
                raise cmd.error("Could not find set group ID")
            return self.groups[ident].copy()
        if style == "region":
            if ident not in self.regions:
                raise cmd.error("Set region ID does not exist")
            self._need_state(f"set region {ident}")
            return self.regions[ident].match(p.x)
        raise cmd.error("Illegal set command")

    def _c_set(self, cmd: Command) -> None:
        self._need_box(cmd, "Set")
        if self.p.n == 0:
            raise cmd.error("Set command with no atoms existing")
        args = cmd.args
        if len(args) < 3:
            raise cmd.error("Illegal set command")
        sel = np.flatnonzero(self._selection(cmd, args[0], args[1]))
        p = self.p
        self._message("Setting atom values ...")
        i = 2
        vectors = {"x": (p.x, 0), "y": (p.x, 1), "z": (p.x, 2), "vx": (p.v, 0), "vy": (p.v, 1),
                   "vz": (p.v, 2), "omegax": (p.omega, 0), "omegay": (p.omega, 1),
                   "omegaz": (p.omega, 2)}
        while i < len(args):
            key = args[i]
            if key in ("type/fraction", "dipole/random", "quat/random"):
                raise cmd.unsupported(f"set {key}: " + _RANDOM)
            if key not in (*vectors, "type", "mass", "diameter", "density"):
                raise cmd.unsupported(f"set keyword {key!r} is {_SUBSET}")
            if i + 1 >= len(args):
                raise cmd.error("Illegal set command")
            word = args[i + 1]
            if word.startswith("v_"):
                name = word[2:]
                if name not in self.variables:
                    raise cmd.error("Variable name for set command does not exist")
                if self.variables.style(name) != "atom":
                    raise cmd.error("Variable for set command is invalid style")
                value = np.asarray(self.variables.evaluate(name, self), dtype=np.float64)[sel]
            else:
                if key == "type":
                    value = np.full(sel.size, float(cmd.to_int(word)))
                else:
                    value = np.full(sel.size, cmd.to_float(word))
                if key == "diameter" and value.size and value[0] < 0.0:
                    raise cmd.error("Invalid diameter in set command")
                if key == "density" and value.size and value[0] <= 0.0:
                    raise cmd.error("Invalid density in set command")
            if key in vectors:
                arr, row = vectors[key]
                arr[row, sel] = value
            elif key == "type":
                ivalue = value.astype(np.int64)  # static_cast<int>
                if np.any((ivalue <= 0) | (ivalue > self.ntypes)):
                    raise cmd.error("Invalid value in set command")
                p.type[sel] = ivalue
            elif key == "mass":
                if np.any(value <= 0.0):
                    raise cmd.error("Invalid mass in set command")
                p.mass[sel] = value
            elif key == "diameter":
                if np.any(value < 0.0):
                    raise cmd.error("Invalid diameter in set command")
                r = 0.5 * value
                p.radius[sel] = r
                rho = self.density[sel]
                upd = rho > 0.0
                p.mass[sel[upd]] = mass_from_density(r, rho, self.dimension)[upd]
            else:  # density
                if np.any(value <= 0.0):
                    raise cmd.error("Invalid density in set command")
                self.density[sel] = value
                r = p.radius[sel]
                rho = self.density[sel]
                upd = r > 0.0
                p.mass[sel[upd]] = mass_from_density(r, rho, self.dimension)[upd]
            self._message(f"  {sel.size} settings made for {key}")
            i += 2
        self._index_of = None

    def _c_group(self, cmd: Command) -> None:
        self._need_box(cmd, "Group")
        args = cmd.args
        if len(args) < 2:
            raise cmd.error("Illegal group command")
        name, style = args[0], args[1]
        p = self.p
        if style == "delete":
            if name not in self.groups:
                raise cmd.error("Could not find group delete group ID")
            if name == "all":
                raise cmd.error("Cannot delete group all")
            users = [f.fix_id for f in self.fixes.values() if f.group == name] + [
                c.compute_id for c in self.computes.values() if c.group == name] + [
                d.dump_id for d in self.dumps.values() if d.group == name]
            if users:
                raise cmd.error(f"Cannot delete group currently used by {users[0]}")
            del self.groups[name]
            return
        if name not in self.groups and len(self.groups) >= 32:
            raise cmd.error("Too many groups")
        mask = self.groups.get(name, np.zeros(p.n, bool)).copy()
        if style == "region":
            if len(args) != 3:
                raise cmd.error("Illegal group command")
            if args[2] not in self.regions:
                raise cmd.error("Group region ID does not exist")
            self._need_state(f"group region {args[2]}")
            mask |= self.regions[args[2]].match(p.x)
        elif style in ("id", "type"):
            if len(args) < 3:
                raise cmd.error("Illegal group command")
            attr = p.id if style == "id" else p.type
            ops = {"<": np.less, "<=": np.less_equal, ">": np.greater,
                   ">=": np.greater_equal, "==": np.equal, "!=": np.not_equal}
            if len(args) > 3 and args[2] in (*ops, "<>"):
                b1 = cmd.to_int(args[3])
                if args[2] == "<>":
                    if len(args) != 5:
                        raise cmd.error("Illegal group command")
                    b2 = cmd.to_int(args[4])
                    mask |= (attr >= b1) & (attr <= b2)
                else:
                    if len(args) != 4:
                        raise cmd.error("Illegal group command")
                    mask |= ops[args[2]](attr, b1)
            else:
                for word in args[2:]:
                    parts = word.split(":")
                    try:
                        nums = [int(re.match(r"[+-]?\d*", w).group() or 0) for w in parts]
                    except AttributeError:
                        raise cmd.error("Illegal group command") from None
                    start, stop = nums[0], nums[1] if len(nums) > 1 else nums[0]
                    delta = nums[2] if len(nums) > 2 else 1
                    if delta == 0:
                        raise cmd.error("Illegal group command: zero stride")
                    mask |= (attr >= start) & (attr <= stop) & ((attr - start) % delta == 0)
        elif style == "variable":
            if len(args) != 3 or args[2] not in self.variables:
                raise cmd.error("Variable name for group does not exist")
            if self.variables.style(args[2]) != "atom":
                raise cmd.error("Variable for group is invalid style")
            mask |= np.asarray(self.variables.evaluate(args[2], self)) != 0.0
        elif style in ("union", "subtract", "intersect"):
            others = [self._group(cmd, g) for g in args[2:]]
            if not others or (style != "union" and len(others) < 2):
                raise cmd.error("Illegal group command")
            if style == "union":
                for o in others:
                    mask |= o
            elif style == "subtract":
                mask |= others[0]
                for o in others[1:]:
                    mask &= ~o
            else:
                both = np.logical_and.reduce(others)
                mask |= both
        else:
            raise cmd.unsupported(f"group style {style!r} is {_SUBSET}")
        self.groups[name] = mask
        self._message(f"{int(mask.sum())} atoms in group {name}")

    # ------------------------------------------------------------------ contact law
    def _c_pair_style(self, cmd: Command) -> None:
        parsed = parse_pair_style(cmd)
        self.pair_model = self._model(cmd, parsed)
        self.pair_parsed = parsed
        self.pair_generation += 1
        self.pair_coeff = False

    def _model(self, cmd: Command, parsed: ParsedModel) -> ContactModel:
        if parsed.normal not in ("hertz", "hooke"):
            raise cmd.unsupported(f"model {parsed.normal} is {_SUBSET} (use hertz or hooke)")
        if parsed.tangential not in ("history", None):
            raise cmd.unsupported(f"tangential {parsed.tangential} is {_SUBSET} (use history)")
        if parsed.cohesion is not None:
            raise cmd.unsupported(f"cohesion {parsed.cohesion} is {_SUBSET}")
        if parsed.rolling not in ("epsd3", None):
            raise cmd.unsupported(f"rolling_friction {parsed.rolling} is {_SUBSET} (use epsd3)")
        if parsed.surface != "default":
            raise cmd.unsupported(f"surface {parsed.surface} is {_SUBSET}")
        known = ("torsionTorque", "tangential_damping", "limitForce")
        for key, on in parsed.settings:
            if key not in known and on:
                raise cmd.unsupported(f"{key} on is {_SUBSET}")
        try:
            return ContactModel(parsed.normal, parsed.tangential, parsed.rolling,
                                torsion_torque=parsed.setting("torsionTorque"),
                                tangential_damping=parsed.setting("tangential_damping"),
                                limit_force=parsed.setting("limitForce"))
        except InputError as exc:
            raise cmd.error(str(exc)) from None

    def _c_pair_coeff(self, cmd: Command) -> None:
        if self.pair_model is None:
            raise cmd.error("Pair_coeff command before pair_style is defined")
        self._need_box(cmd, "Pair_coeff")
        if len(cmd.args) != 2:
            raise cmd.error("Incorrect args for pair coefficients (pair gran takes none: "
                            "pair_coeff * *)")
        lo1, hi1 = type_bounds(cmd.args[0], self.ntypes)
        lo2, hi2 = type_bounds(cmd.args[1], self.ntypes)
        if (lo1, hi1, lo2, hi2) != (1, self.ntypes, 1, self.ntypes):
            raise cmd.unsupported("pair_coeff for a subset of the type pairs is " + _SUBSET
                                  + " (use pair_coeff * *)")
        self.pair_coeff = True

    # ------------------------------------------------------------------ fixes
    def _c_fix(self, cmd: Command) -> None:
        args = cmd.args
        if len(args) < 3:
            raise cmd.error("Illegal fix command")
        self._need_box(cmd, "Fix")
        fix_id, group, style = args[0], args[1], args[2]
        self._group(cmd, group)
        old = self.fixes.get(fix_id)
        if old is not None and old.style != style:
            raise cmd.error("Replacing a fix, but new style != old style")
        rec = _Fix(fix_id, group, style, cmd)
        words = args[3:]
        if style == "property/global":
            assert self.registry is not None
            pf = parse_property_fix(cmd)
            if old is not None:
                name = old.data["name"]
                if name in self.registry:
                    self.registry.remove(name)
            self.registry.set(pf.name, pf.style, pf.values, n_cols=pf.n_cols, fix_id=fix_id,
                              line=cmd.line)
            rec.data["name"] = pf.name
        elif style == "gravity":
            if len(words) != 5 or words[1] != "vector":
                raise cmd.unsupported("fix gravity is supported as 'fix ID group gravity MAG "
                                      "vector X Y Z' (other styles and variables are "
                                      + _SUBSET + ")")
            if words[0].startswith("v_"):
                raise cmd.unsupported("fix gravity with a variable magnitude is " + _SUBSET)
            rec.data["mag"] = cmd.to_float(words[0])
            rec.data["dir"] = tuple(cmd.to_float(w) for w in words[2:5])
        elif style == "wall/gran":
            wall = parse_wall_gran(cmd, self.ntypes)
            if wall.primitive not in ("xplane", "yplane", "zplane"):
                what = wall.primitive or "mesh"
                raise cmd.unsupported(f"fix wall/gran {what} walls are {_SUBSET} (use primitive "
                                      "xplane, yplane or zplane)")
            extra = [w for w in words if w in ("store_force", "store_force_contact",
                                                "track_energy", "temperature", "contact_area")]
            if extra:
                raise cmd.unsupported(f"fix wall/gran keyword {extra[0]!r} is {_SUBSET}")
            rec.data["wall"] = wall
            rec.data["model"] = self._model(cmd, wall.model)
        elif style == "addforce":
            if len(words) < 3:
                raise cmd.error("Illegal fix addforce command")
            if len(words) > 3:
                raise cmd.unsupported(f"fix addforce keyword {words[3]!r} is {_SUBSET}")
            parts: list[tuple[str, float | str]] = []
            for w in words[:3]:
                if w.startswith("v_"):
                    parts.append(("var", w[2:]))
                else:
                    parts.append(("const", cmd.to_float(w)))
            rec.data["parts"] = parts
        elif style == "nve/sphere":
            if words:
                raise cmd.unsupported(f"fix nve/sphere keyword {words[0]!r} is {_SUBSET}")
            others = [f.fix_id for f in self.fixes.values()
                      if f.style == "nve/sphere" and f.fix_id != fix_id]
            if others:
                raise cmd.unsupported(f"a second integrator (besides fix {others[0]}) is "
                                      + _SUBSET)
        elif style == "enforce2d":
            if words:
                raise cmd.error("Illegal fix enforce2d command")
            if self.dimension != 2:
                raise cmd.error("Cannot use fix enforce2d with 3d simulation")
        elif style in ("insert/pack", "insert/stream", "insert/rate/region",
                       "particletemplate/sphere", "particledistribution/discrete"):
            raise cmd.unsupported(f"fix {style}: " + _RANDOM)
        else:
            raise cmd.unsupported(f"fix style {style} is {_SUBSET}")
        if old is not None and style == "wall/gran":
            self._wall_hist.pop(fix_id, None)
        self.fixes[fix_id] = rec

    def _c_unfix(self, cmd: Command) -> None:
        if len(cmd.args) != 1:
            raise cmd.error("Illegal unfix command")
        rec = self.fixes.pop(cmd.args[0], None)
        if rec is None:
            raise cmd.error("Could not find fix ID to delete")
        if (rec.style == "property/global" and self.registry is not None
                and rec.data["name"] in self.registry):
            self.registry.remove(rec.data["name"])
        self._wall_hist.pop(rec.fix_id, None)

    # ------------------------------------------------------------------ run control
    def _c_timestep(self, cmd: Command) -> None:
        if len(cmd.args) != 1:
            raise cmd.error("Illegal timestep command")
        dt = cmd.to_float(cmd.args[0])
        if not 0.0 < dt < math.inf:  # LIGGGHTS takes any number here, even 1e400 (inf)
            raise cmd.unsupported(f"timestep {cmd.args[0]}: epsd3 steps only with a finite "
                                  "time step > 0 (LIGGGHTS accepts the command but its run "
                                  "would not be meaningful)")
        self.atime += (self.step - self.atimestep) * self._dt()
        self.atimestep = self.step
        self.dt = dt

    def _dt(self) -> float:
        return self.dt if self.dt is not None else _DEFAULT_DT.get(self.units, 0.005)

    def _c_neighbor(self, cmd: Command) -> None:
        if len(cmd.args) != 2:
            raise cmd.error("Illegal neighbor command")
        skin = cmd.to_float(cmd.args[0])
        if skin < 0.0:
            raise cmd.error("Illegal neighbor command")
        if cmd.args[1] not in ("bin", "nsq", "multi"):
            raise cmd.error("Illegal neighbor command")
        self.skin = skin

    def _c_neigh_modify(self, cmd: Command) -> None:
        args, i = cmd.args, 0
        if not args:
            raise cmd.error("Illegal neigh_modify command")
        while i < len(args):
            key = args[i]
            if i + 1 >= len(args):
                raise cmd.error("Illegal neigh_modify command")
            value = args[i + 1]
            if key in ("delay", "every"):
                self.neigh[key] = cmd.to_int(value)
                if self.neigh["every"] <= 0 or self.neigh["delay"] < 0:
                    raise cmd.error("Illegal neigh_modify command")
            elif key == "check" and value in ("yes", "no"):
                self.neigh["check"] = value == "yes"
            elif key == "contact_distance_factor":
                cdf = cmd.to_float(value)
                if cdf < 1.0:
                    raise cmd.error("Illegal neigh_modify command: contact_distance_factor "
                                    "must be >= 1")
                self.neigh["cdf"] = cdf
            elif key in ("page", "one", "binsize"):
                cmd.to_float(value)  # memory and binning only: no effect on results
            else:
                raise cmd.unsupported(f"neigh_modify keyword {key!r} is {_SUBSET} or malformed")
            i += 2

    # ------------------------------------------------------------------ computes
    def _c_compute(self, cmd: Command) -> None:
        args = cmd.args
        if len(args) < 3:
            raise cmd.error("Illegal compute command")
        self._need_box(cmd, "Compute")
        cid, group, style = args[0], args[1], args[2]
        self._group(cmd, group)
        if cid in self.computes:
            raise cmd.error("Reuse of compute ID")
        rec = _Compute(cid, group, style, cmd)
        words = args[3:]
        if style in ("erotate/sphere", "ke"):
            if words:
                raise cmd.error(f"Illegal compute {style} command")
        elif style == "contact/atom":
            skin = 0.0
            if words:
                if len(words) != 2 or words[0] != "skin":
                    raise cmd.error("Illegal compute contact/atom command, expecting "
                                    "keyword 'skin'")
                skin = cmd.to_float(words[1])
            rec.data["skin"] = skin
        elif style == "reduce":
            if len(words) < 2 or words[0] not in ("sum", "min", "max", "ave"):
                raise cmd.error("Illegal compute reduce command")
            inputs = []
            for w in words[1:]:
                if w in ("x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz"):
                    inputs.append(("atom", w, 0))
                    continue
                m = _REF.match(w)
                if m is None:
                    raise cmd.unsupported(f"compute reduce input {w!r} is {_SUBSET} (x y z vx vy "
                                          "vz fx fy fz c_ID v_name)")
                kind, ref, idx = m.group(1), m.group(2), int(m.group(3) or 0)
                if kind == "f":
                    raise cmd.unsupported("compute reduce of a fix is " + _SUBSET)
                if kind == "c":
                    other = self.computes.get(ref)
                    if other is None:
                        raise cmd.error("Compute ID for compute reduce does not exist")
                    if other.style != "contact/atom" or idx:
                        raise cmd.error("Compute reduce compute does not calculate a per-atom "
                                        "vector")
                elif ref not in self.variables or self.variables.style(ref) != "atom":
                    raise cmd.error("Compute reduce variable is not atom-style variable")
                inputs.append((kind, ref, idx))
            rec.data["mode"], rec.data["inputs"] = words[0], inputs
        elif style == "pair/gran/local":
            if self.step > 0:
                raise cmd.error(f"Compute pair/gran/local (id {cid}): Need to define this "
                                "compute before first run")
            if any(c.style == "pair/gran/local" for c in self.computes.values()):
                raise cmd.error("only one compute pair/gran/local is allowed per pair style")
            rec.data["keys"] = self._pgl_keys(cmd, words)
        else:
            raise cmd.unsupported(f"compute style {style} is {_SUBSET}")
        self.computes[cid] = rec

    _PGL = ("pos", "vel", "id", "force", "force_normal", "force_tangential", "torque",
            "torque_normal", "torque_tangential", "history", "contactArea", "delta",
            "contactPoint")

    def _pgl_keys(self, cmd: Command, words: Sequence[str]) -> tuple[str, ...]:
        if not words:
            return ("pos", "vel", "id", "force", "torque", "history", "contactArea")
        for w in words:
            if w in ("heatFlux", "ms_id", "verbose"):
                raise cmd.unsupported(f"compute pair/gran/local keyword {w!r} is {_SUBSET}")
            if w not in self._PGL:
                raise cmd.error("Compute pair/gran/local: illegal/unrecognized keyword "
                                f"{w!r}")
        return tuple(k for k in self._PGL if k in words)

    def _c_uncompute(self, cmd: Command) -> None:
        if len(cmd.args) != 1 or cmd.args[0] not in self.computes:
            raise cmd.error("Could not find compute ID to delete")
        del self.computes[cmd.args[0]]

    def _compute_value(self, comp: _Compute, index: int | tuple[int, int] | None
                       ) -> float | np.ndarray:
        p = self.p
        mask = self.groups.get(comp.group, np.ones(p.n, bool))
        if comp.style == "erotate/sphere":
            if index is not None:
                raise KeyError(comp.compute_id)
            w = p.omega
            e = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]) * p.radius * p.radius * p.mass
            return _csum(e[mask]) * (0.5 * 0.4)
        if comp.style == "ke":
            if index is not None:
                raise KeyError(comp.compute_id)
            v = p.v
            e = p.mass * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
            return _csum(e[mask]) * 0.5
        if comp.style == "contact/atom":
            if index is not None:
                raise KeyError(comp.compute_id)
            return self._contacts_per_atom(mask, comp.data["skin"])
        if comp.style == "reduce":
            values = [self._reduce_one(comp, mask, inp) for inp in comp.data["inputs"]]
            if index is None:
                if len(values) != 1:
                    raise KeyError(comp.compute_id)
                return values[0]
            if isinstance(index, tuple) or not 1 <= index <= len(values):
                raise KeyError(comp.compute_id)
            return values[index - 1]
        raise KeyError(comp.compute_id)  # pair/gran/local: local data only

    def _reduce_one(self, comp: _Compute, mask: np.ndarray, inp: tuple[str, str, int]
                    ) -> float:
        kind, ref, _ = inp
        if kind == "atom":
            vals = self.atom_vector(ref)
        elif kind == "c":
            vals = np.asarray(self._compute_value(self.computes[ref], None))
        else:
            vals = np.asarray(self.variables.evaluate(ref, self))
        vals = np.asarray(vals, dtype=np.float64)[mask]
        mode = comp.data["mode"]
        if mode == "sum":
            return _csum(vals)
        if mode == "ave":
            return _csum(vals) / vals.size if vals.size else 0.0
        if mode == "min":
            return float(min(vals.min(), _BIG)) if vals.size else _BIG
        return float(max(vals.max(), -_BIG)) if vals.size else -_BIG

    def _contacts_per_atom(self, mask: np.ndarray, skin: float) -> np.ndarray:
        """``compute contact/atom``: touching pairs (``r <= R_i + R_j + skin``) per atom."""
        p = self.p
        out = np.zeros(p.n)
        pairs = self._current_pairs()
        if pairs is None or pairs[0].size == 0:
            return out
        i, j = pairs
        d = p.x[:, i] - p.x[:, j]
        rsq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
        radsum = p.radius[i] + p.radius[j] + skin
        touch = (rsq <= radsum * radsum) & mask[i]
        out += np.bincount(i[touch], minlength=p.n) + np.bincount(j[touch], minlength=p.n)
        return out

    def _current_pairs(self) -> tuple[np.ndarray, np.ndarray] | None:
        """The neighbor pairs now (the run's list; between runs a fresh search)."""
        if self.sim is not None and self._window is not None:
            return self.sim.pairs.i, self.sim.pairs.j
        from epsd3.dem.neighbors import find_pairs
        if self.p.n < 2:
            return None
        return find_pairs(self.p.x, self.p.radius, self.skin or 0.0)

    def _pair_local(self, comp: _Compute) -> np.ndarray:
        """``compute pair/gran/local`` rows (entries, columns), re-evaluated now."""
        sim = self.sim
        keys = comp.data["keys"]
        width = {"pos": 6, "vel": 6, "id": 3, "force": 3, "force_normal": 3,
                 "force_tangential": 3, "torque": 3, "torque_normal": 3,
                 "torque_tangential": 3, "contactArea": 1, "delta": 1, "contactPoint": 3}
        hw = self.pair_model.history_width if self.pair_model is not None else 0
        ncol = sum(hw if k == "history" else width[k] for k in keys)
        if sim is None or sim.pairs.i.size == 0:
            return np.zeros((0, ncol))
        got = sim.pair_contacts()
        mask = self.groups.get(comp.group, np.ones(self.p.n, bool))
        keep = mask[got["i"]] & mask[got["j"]]
        x_i, x_j = got["x_i"][:, keep], got["x_j"][:, keep]
        f, tq = got["force"][:, keep], got["torque"][:, keep]
        cols: list[np.ndarray] = []
        for k in keys:
            if k == "pos":
                cols += [x_i, x_j]
            elif k == "vel":
                cols += [got["v_i"][:, keep], got["v_j"][:, keep]]
            elif k == "id":
                cols.append(np.stack([got["id_i"][keep].astype(np.float64),
                                      got["id_j"][keep].astype(np.float64),
                                      np.zeros(int(keep.sum()))]))
            elif k == "force":
                cols.append(f)
            elif k == "torque":
                cols.append(tq)
            elif k in ("force_normal", "force_tangential", "torque_normal",
                       "torque_tangential"):
                nrm = x_j - x_i
                norm = np.sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2])
                inv = np.where(norm == 0.0, 0.0, 1.0 / np.where(norm == 0.0, 1.0, norm))
                nrm = nrm * inv
                vec = f if k.startswith("force") else tq
                mag = vec[0] * nrm[0] + vec[1] * nrm[1] + vec[2] * nrm[2]
                normal = nrm * mag
                cols.append(normal if k.endswith("normal") else vec - normal)
            elif k == "history":
                cols.append(got["history"][:, keep])
            elif k == "contactArea":
                cols.append(got["contact_area"][keep][None])
            elif k == "delta":
                cols.append(got["delta"][keep][None])
            else:  # contactPoint
                ri, rj = self.p.radius[got["i"][keep]], self.p.radius[got["j"][keep]]
                cols.append((x_i * rj + x_j * ri) / (ri + rj))
        return np.concatenate(cols, axis=0).T if cols else np.zeros((0, ncol))

    # ------------------------------------------------------------------ thermo
    def _c_thermo(self, cmd: Command) -> None:
        if len(cmd.args) != 1:
            raise cmd.error("Illegal thermo command")
        if cmd.args[0].startswith("v_"):
            self.thermo.every, self.thermo.every_variable = 0, cmd.args[0][2:]
        else:
            n = cmd.to_int(cmd.args[0])
            if n < 0:
                raise cmd.error("Illegal thermo command")
            self.thermo.every, self.thermo.every_variable = n, None

    def _c_thermo_style(self, cmd: Command) -> None:
        args = cmd.args
        if not args:
            raise cmd.error("Illegal thermo_style command")
        if args[0] == "one" and len(args) == 1:
            keywords: tuple[str, ...] = ("step", "atoms", "ke", "cpu")
        elif args[0] == "custom" and len(args) > 1:
            keywords = args[1:]
        elif args[0] == "multi":
            raise cmd.unsupported("thermo_style multi is " + _SUBSET + " (use one or custom)")
        else:
            raise cmd.error("Illegal thermo_style command")
        for w in keywords:
            if w in _THERMO_NAMES:
                continue
            m = re.match(r"^([cfv])_([^\[]+)(?:\[(\d+)\])?$", w)
            if m is None:
                raise cmd.unsupported(f"thermo_style keyword {w!r} is {_SUBSET} or invalid")
            kind, ref, idx = m.group(1), m.group(2), m.group(3)
            if kind == "f":
                raise cmd.error(f"thermo_style {w}: no supported fix computes thermo values")
            if kind == "c":
                comp = self.computes.get(ref)
                if comp is None:
                    raise cmd.error("Could not find thermo custom compute ID")
                scalar = comp.style in ("erotate/sphere", "ke") or (
                    comp.style == "reduce" and len(comp.data["inputs"]) == 1)
                vector = comp.style == "reduce"
                if idx is None and not scalar:
                    raise cmd.error("Thermo compute does not compute scalar")
                if idx is not None and (not vector or not 1 <= int(idx) <= len(
                        comp.data["inputs"])):
                    raise cmd.error("Thermo compute vector is accessed out-of-range or the "
                                    "compute does not compute a vector")
        self.thermo.keywords = tuple(keywords)

    def _c_thermo_modify(self, cmd: Command) -> None:
        args, i = cmd.args, 0
        if not args:
            raise cmd.error("Illegal thermo_modify command")
        th = self.thermo
        while i < len(args):
            key = args[i]
            if key == "format" and i + 2 < len(args):
                which, fmt = args[i + 1], args[i + 2]
                try:
                    if which == "int":
                        if "d" not in fmt:
                            raise cmd.error("Thermo_modify int format does not contain d "
                                            "character")
                        parse_format_word(fmt, True)
                        th.format_int = fmt
                    elif which == "float":
                        parse_format_word(fmt, False)
                        th.format_float = fmt
                    else:
                        col = c_atoi(which)  # atoi, as Thermo::modify_params
                        if not 1 <= col <= len(th.keywords):
                            raise cmd.error("Illegal thermo_modify command")
                        th.format_column[col - 1] = fmt
                except ValueError as exc:  # LIGGGHTS takes any format text here
                    raise cmd.unsupported(f"thermo_modify format: {exc}") from None
                i += 3
            elif key == "norm" and i + 1 < len(args) and args[i + 1] in ("yes", "no"):
                th.norm, i = args[i + 1] == "yes", i + 2
            elif key == "lost" and i + 1 < len(args) and args[i + 1] in ("ignore", "warn",
                                                                         "error"):
                th.lost, i = args[i + 1], i + 2
            elif key == "flush" and i + 1 < len(args) and args[i + 1] in ("yes", "no"):
                i += 2
            elif key == "line" and i + 1 < len(args) and args[i + 1] in ("one", "multi"):
                if args[i + 1] == "multi":
                    raise cmd.unsupported("thermo_modify line multi is " + _SUBSET)
                i += 2
            else:
                raise cmd.unsupported(f"thermo_modify keyword {key!r} is {_SUBSET} or malformed")

    def _thermo_keyword(self, name: str) -> float | int:
        step = self._now()
        if name == "step":
            return step
        if name in ("elapsed", "elaplong"):
            return step - self._window[0] if self._window else 0
        if name == "dt":
            return self._dt()
        if name == "time":
            return self.atime + (step - self.atimestep) * self._dt()
        if name == "cpu":
            if self._window is None or step == self._window[0]:
                return 0.0
            return time.perf_counter() - self._run_start
        if name == "atoms":
            return self.p.n
        if name == "ke":
            v = self.p.v
            return _csum(self.p.mass * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2])) * 0.5
        if self.box_lo is None or self.box_hi is None:
            raise KeyError(name)
        prd = self.box_hi - self.box_lo
        if name == "vol":
            return float(prd[0] * prd[1]) if self.dimension == 2 else float(
                prd[0] * prd[1] * prd[2])
        if name in ("lx", "ly", "lz"):
            return float(prd["xyz".index(name[1])])
        d = "xyz".index(name[0])
        return float(self.box_lo[d] if name.endswith("lo") else self.box_hi[d])

    def _thermo_fields(self) -> list[tuple[str, str, Callable[[], float | int], bool]]:
        """(header, type, value function, extensive) per thermo keyword."""
        out = []
        for w in self.thermo.keywords:
            if w in _THERMO_NAMES:
                head, kind = _THERMO_NAMES[w]
                out.append((head, kind, (lambda w=w: self._thermo_keyword(w)), w == "ke"))
                continue
            kind, ref = w[0], w[2:]
            head = ref[:8]
            m = re.match(r"^([^\[]+)(?:\[(\d+)\])?$", ref)
            assert m is not None
            name, idx = m.group(1), m.group(2)
            if kind == "c":
                comp = self.computes.get(name)
                if comp is None:
                    raise ParseError("Could not find thermo compute ID " + name)
                ext = comp.style in ("erotate/sphere", "ke") or (
                    comp.style == "reduce" and comp.data["mode"] == "sum")
                index = None if idx is None else int(idx)
                out.append((head, "float", (lambda c=comp, k=index: self._compute_value(c, k)),
                            ext))
            else:
                if name not in self.variables:
                    raise ParseError("Could not find thermo variable name " + name)
                if idx is not None:
                    out.append((head, "float", (lambda n=name, k=int(idx): float(
                        np.asarray(self.variables.evaluate(n, self))[self._index_of_id(k)])),
                        False))
                else:
                    out.append((head, "float", (lambda n=name: self.variables.evaluate(n, self)),
                                False))
        return out

    def _index_of_id(self, atom_id: int) -> int:
        hits = np.flatnonzero(self.p.id == atom_id)
        if hits.size == 0:
            raise ParseError(f"thermo: no atom with ID {atom_id}")
        return int(hits[0])

    def _thermo_formats(self, fields: list) -> list[str]:
        th, out = self.thermo, []
        for k, (_, kind, _, _) in enumerate(fields):
            if k in th.format_column:
                fmt = th.format_column[k]
            elif kind == "float":
                fmt = th.format_float or "%14.8g"
            else:
                fmt = th.format_int or "%8d"
            try:
                out.append(parse_format_word(fmt, kind != "float"))
            except ValueError as exc:  # LIGGGHTS prints whatever C makes of it
                raise UnsupportedError(f"thermo format for column {k + 1}: {exc}") from None
        return out

    # ------------------------------------------------------------------ dumps
    def _c_dump(self, cmd: Command) -> None:
        args = cmd.args
        if len(args) < 5:
            raise cmd.error("Illegal dump command")
        self._need_box(cmd, "Dump")
        did, group, style = args[0], args[1], args[2]
        self._group(cmd, group)
        if did in self.dumps:
            raise cmd.error("Reuse of dump ID")
        if style not in ("custom", "local"):
            raise cmd.unsupported(f"dump style {style} is {_SUBSET} (use custom or local)")
        every = cmd.to_int(args[3])
        if every <= 0:
            raise cmd.error("Illegal dump command: N must be > 0")
        fname = args[4]
        if "%" in fname or fname.endswith((".gz", ".bin")):
            raise cmd.unsupported(f"dump file {fname!r}: per-processor, gzipped and binary dumps "
                                  f"are {_SUBSET}")
        columns = args[5:]
        if not columns:
            raise cmd.error(f"No dump {style} arguments specified")
        ints = []
        for w in columns:
            if style == "custom":
                ints.append(self._custom_column(cmd, w))
            else:
                ints.append(self._local_column(cmd, w))
        self.dumps[did] = Dump(did, group, style, every, fname, resolve(self.folder, fname),
                               tuple(columns), tuple(ints))

    def _custom_column(self, cmd: Command, w: str) -> bool:
        if w in CUSTOM_KEYWORDS:
            return CUSTOM_KEYWORDS[w]
        m = _REF.match(w)
        if m is None:
            raise cmd.unsupported(f"dump custom attribute {w!r} is {_SUBSET} or invalid")
        kind, ref, idx = m.groups()
        if kind == "c":
            comp = self.computes.get(ref)
            if comp is None:
                raise cmd.error("Could not find dump custom compute ID")
            if comp.style != "contact/atom" or idx is not None:
                raise cmd.unsupported("Dump custom compute does not compute per-atom info "
                                      "(epsd3: compute contact/atom)")
        elif kind == "v":
            if ref not in self.variables:
                raise cmd.error("Could not find dump custom variable name")
            if self.variables.style(ref) != "atom":
                raise cmd.error("Dump custom variable is not atom-style variable")
        else:
            raise cmd.unsupported("dump custom of fix values is " + _SUBSET)
        return False

    def _local_column(self, cmd: Command, w: str) -> bool:
        if w == "index":
            return True
        m = _REF.match(w)
        if m is None or m.group(1) != "c":
            raise cmd.unsupported(f"Invalid attribute in dump local command: {w!r} ({_SUBSET} "
                                  "unless index or c_ID[N] of compute pair/gran/local)")
        comp = self.computes.get(m.group(2))
        if comp is None:
            raise cmd.error("Could not find dump local compute ID")
        if comp.style != "pair/gran/local":
            raise cmd.error("Dump local compute does not compute local info")
        if m.group(3) is None:
            raise cmd.error("Dump local compute does not calculate local vector")
        hw = self.pair_model.history_width if self.pair_model is not None else 6
        width = {"pos": 6, "vel": 6, "id": 3, "history": hw, "contactArea": 1, "delta": 1}
        ncol = sum(width.get(k, 3) for k in comp.data["keys"])
        if not 1 <= int(m.group(3)) <= ncol:
            raise cmd.error("Dump local compute vector is accessed out-of-range")
        return False

    def _c_dump_modify(self, cmd: Command) -> None:
        if len(cmd.args) < 2:
            raise cmd.error("Illegal dump_modify command")
        dump = self.dumps.get(cmd.args[0])
        if dump is None:
            raise cmd.error("Could not find dump_modify ID")
        dump.modify(cmd, cmd.args[1:])
        if dump.every_variable is not None:
            name = dump.every_variable
            if name not in self.variables or self.variables.style(name) != "equal":
                raise cmd.error("Variable name for dump every does not exist or is not "
                                "equal-style")

    def _c_undump(self, cmd: Command) -> None:
        if len(cmd.args) != 1 or cmd.args[0] not in self.dumps:
            raise cmd.error("Could not find undump ID")
        dump = self.dumps.pop(cmd.args[0])
        dump.close()
        self._files += [f for f in dump.written if f not in self._files]

    def _dump_values(self, dump: Dump) -> tuple[list[np.ndarray], np.ndarray | None]:
        p = self.p
        if dump.style == "local":
            rows: dict[str, np.ndarray] = {}
            cols = []
            n_rows = None
            for w in dump.columns:
                if w == "index":
                    cols.append(None)
                    continue
                m = _REF.match(w)
                assert m is not None
                cid = m.group(2)
                if cid not in rows:
                    comp = self.computes.get(cid)
                    if comp is None:
                        raise ParseError(f"Could not find dump local compute ID {cid}")
                    rows[cid] = self._pair_local(comp)
                table = rows[cid]
                n_rows = table.shape[0]
                cols.append(table[:, int(m.group(3)) - 1])
            n = n_rows or 0
            return [np.arange(1, n + 1) if c is None else c for c in cols], None
        sel = np.flatnonzero(self.groups[dump.group])
        assert self.box_lo is not None and self.box_hi is not None
        prd = self.box_hi - self.box_lo
        out = []
        for w in dump.columns:
            if w in ("id", "type", "mass", "density", "radius", "x", "y", "z", "vx", "vy",
                     "vz", "fx", "fy", "fz", "omegax", "omegay", "omegaz", "tqx", "tqy", "tqz"):
                out.append(self.atom_vector(w)[sel])
            elif w == "diameter":
                out.append(2.0 * p.radius[sel])
            elif w in ("xu", "yu", "zu"):
                out.append(self.atom_vector(w[0])[sel])
            elif w in ("xs", "ys", "zs", "xsu", "ysu", "zsu"):
                d = "xyz".index(w[0])
                out.append((p.x[d, sel] - self.box_lo[d]) / prd[d])
            elif w in ("ix", "iy", "iz"):
                out.append(np.zeros(sel.size, np.int64))
            else:
                m = _REF.match(w)
                assert m is not None
                if m.group(1) == "c":
                    out.append(np.asarray(self._compute_value(self.computes[m.group(2)], None))[
                        sel])
                else:
                    out.append(np.asarray(self.variables.evaluate(m.group(2), self))[sel])
        return out, p.id[sel]

    def _write_dump(self, dump: Dump, step: int) -> None:
        assert self.box_lo is not None and self.box_hi is not None
        values, ids = self._dump_values(dump)
        if self.dry_run:
            return
        dump.write(step, self.boundary, self.box_lo, self.box_hi, values, ids)

    def _dump_next(self, dump: Dump, step: int) -> int:
        """The next output step of a ``dump_modify every v_name`` dump."""
        assert dump.every_variable is not None
        value = self.variables.evaluate(dump.every_variable, self)
        nxt = int(value)  # static_cast<bigint>
        if nxt <= step:
            raise ParseError(f"Dump every variable returned a bad timestep ({nxt} at step "
                             f"{step}, dump {dump.dump_id})")
        return nxt

    # ------------------------------------------------------------------ run
    def _c_run(self, cmd: Command) -> None:
        if not cmd.args:
            raise cmd.error("Illegal run command")
        if len(cmd.args) > 1:
            raise cmd.unsupported(f"run keyword {cmd.args[1]!r} is {_SUBSET} (use plain run N)")
        n = c_atoi(cmd.args[0])  # ATOBIGINT: "foo" is 0, "1e5" is 1
        if not 0 <= n <= 2**31 - 1:
            raise cmd.error("Invalid run command N value")
        self._need_box(cmd, "Run")
        self._run(cmd, n)

    def _build(self, cmd: Command, *, mid_run: bool = False) -> Simulation:
        """Check the setup as LIGGGHTS does at a run, and build the stepper.

        ``mid_run``: a rebuild after atoms were lost during the run, where LIGGGHTS checks
        nothing again (the atom types left may no longer start from 1).
        """
        if self.pair_model is None:
            raise cmd.unsupported("pair_style gran is required for a run (epsd3 runs granular "
                                  "scenes only)")
        if not self.pair_coeff:
            raise cmd.error("All pair coeffs are not set")
        model = self.pair_model
        if model.tangential is not None and self.newton_pair:
            raise cmd.error("Pair granular with shear history requires newton pair off")
        if not self.comm_vel:
            raise cmd.error("Pair granular requires ghost atoms store velocity: add "
                            "`communicate single vel yes`")
        p, n = self.p, self.p.n
        bad = np.flatnonzero(~((p.radius > 0.0) & (p.mass > 0.0)))
        if bad.size:
            raise cmd.error(f"atom {int(p.id[bad[0]])} has radius {p.radius[bad[0]]!r} and "
                            f"mass {p.mass[bad[0]]!r}: both must be > 0")
        fixes: list = []
        integrate = np.zeros(0, np.int64)
        walls: dict[str, PlaneWall] = {}
        all_mask = np.ones(n, bool)
        for rec in self.fixes.values():
            mask = self.groups[rec.group]
            idx = np.flatnonzero(mask)
            group = None if mask.all() else tuple(idx.tolist())
            if rec.style == "gravity":
                fixes.append(Gravity.liggghts(rec.data["mag"], rec.data["dir"], group))
            elif rec.style == "wall/gran":
                wall = rec.data["wall"]
                if rec.data["model"] != model:
                    raise rec.cmd.unsupported(f"fix {rec.fix_id}: the wall's contact model "
                                              "differs from pair_style gran's; epsd3's stepper "
                                              "uses one model for pairs and walls "
                                              "(torsionTorque etc. must match)")
                if not np.array_equal(mask, all_mask):
                    raise rec.cmd.unsupported(f"fix {rec.fix_id}: a wall/gran on a group other "
                                              "than all is " + _SUBSET)
                shear = None
                if wall.shear is not None:
                    shear = ("xyz".index(wall.shear[0]), wall.shear[1])
                pw = PlaneWall(wall.primitive, wall.primitive_args[0], wall.wall_type, shear)
                walls[rec.fix_id] = pw
                fixes.append(pw)
            elif rec.style == "addforce":
                parts = []
                for kind, value in rec.data["parts"]:
                    if kind == "var":
                        name = str(value)
                        if name not in self.variables:
                            raise rec.cmd.error(f"Variable name {name} for fix addforce does "
                                                "not exist")
                        style = self.variables.style(name)
                        if style not in ("equal", "atom"):
                            raise rec.cmd.error(f"Variable {name} for fix addforce is invalid "
                                                "style")
                        parts.append((style, name))
                    else:
                        parts.append((kind, value))
                if all(k == "const" for k, _ in parts):
                    fixes.append(AddForce(tuple(float(v) for _, v in parts), group))
                else:
                    fixes.append(AddForce(_VariableForce(self, idx, n, parts)))
            elif rec.style == "enforce2d":
                fixes.append(Enforce2D())
            elif rec.style == "nve/sphere":
                integrate = idx
        used = p.type.tolist() + [w.material_type for w in walls.values()]
        if used and min(used) != 1 and not mid_run:  # LIGGGHTS checks at the run's init only
            raise cmd.error("Atom types must start from 1 for granular simulations")
        assert self.registry is not None
        skin = self.skin if self.skin is not None else _DEFAULT_SKIN.get(self.units, 0.001)
        neighbor = NeighborSettings(skin=skin, delay=self.neigh["delay"],
                                    every=self.neigh["every"], check=self.neigh["check"],
                                    contact_distance_factor=self.neigh["cdf"])
        sim = Simulation(p, self.registry, model, dt=self._dt(), fixes=fixes,
                         integrate=integrate, neighbor=neighbor, dimension=self.dimension,
                         precision=self.precision)
        old = self._pairs
        if old is not None and self._pairs_generation == self.pair_generation:
            sim.pairs.i, sim.pairs.j, sim.pairs.history = old.i, old.j, old.history
            sim.pairs.builds, sim.pairs.ago = old.builds, old.ago
            if old.x_build.shape == p.x.shape:
                sim.pairs.x_build = old.x_build
        for fid, pw in walls.items():
            saved = self._wall_hist.get(fid)
            if saved is not None and saved.shape[0] == model.history_width:
                hist = sim.wall_history[id(pw)]
                k = min(saved.shape[1], n)
                hist[:, :k] = saved[:, :k]
        sim.step_count = self.step
        self._walls = walls
        return sim

    def _run(self, cmd: Command, nsteps: int) -> None:
        if not self.stale:
            self._lose_atoms(self._outside(self.p.x), cmd)  # Verlet::setup exchanges first
        sim = self._build(cmd)
        if self.dry_run:
            names = self._variables_in_run() if nsteps > 0 else []
            if not names:
                self._dry_run(cmd, sim, nsteps)
                return
            work = nsteps * max(self.p.n, 1)
            if self.stale or work > DRY_RUN_PARTICLE_STEPS:
                raise CannotTell(
                    f"{cmd.path}:{cmd.line}: run {nsteps} evaluates {names[0]} at its steps, "
                    "and whether LIGGGHTS stops on a value there needs the run "
                    f"({work} particle-steps; check steps at most {DRY_RUN_PARTICLE_STEPS})")
            # small enough: step it for real (no file is written in a dry run)
        first, last = self.step, self.step + nsteps
        self.sim, self._window, self._offset = sim, (first, last), 0
        self._run_start = time.perf_counter()
        if self.neigh["delay"] != 0:
            self._message("WARNING: neigh_modify delay is not 0 (LIGGGHTS' pair gran wants "
                          "delay 0)")
        try:
            sim.setup()
            fields = self._thermo_fields()
            formats = self._thermo_formats(fields)
            rows: list[tuple] = []
            nxt = self._output_setup(first, last, fields, formats, rows)
            pairs, step = sim.pairs, sim.step
            builds = pairs.builds
            watch = self.on_step
            check = self._guard(sim)
            bar = ProgressBar(self.progress, first, last)
            tick = first + bar.every
            while sim.step_count < last:
                stop = min(nxt, last, tick)
                self._offset = 1
                while sim.step_count < stop:
                    step()
                    check()
                    if pairs.builds != builds:
                        builds = pairs.builds
                        out = self._outside(sim.particles.x)
                        if out.any():
                            sim = self._after_loss(sim, out, cmd)
                            pairs, step = sim.pairs, sim.step
                            check = self._guard(sim)
                    if watch is not None:
                        watch(sim)
                self._offset = 0
                now = sim.step_count
                if now == nxt:
                    nxt = self._output_write(now, last, fields, formats, rows)
                if now >= tick:
                    bar.update(now)
                    tick = now + bar.every
            bar.update(last, final=True)
        except (Epsd3Error, OSError) as exc:
            if isinstance(exc, ParseError) and exc.line is not None:
                raise
            # in a dry run only LIGGGHTS' own errors (formulas, lost atoms) are its verdict
            unsupported = isinstance(exc, UnsupportedError) or (
                self.dry_run and not isinstance(exc, ParseError))
            kind = cmd.unsupported if unsupported else cmd.error
            raise kind(f"at step {sim.step_count}: {exc}") from exc
        finally:
            self._offset = 0
            self.step = sim.step_count
            self._window = None
            self._pairs, self._pairs_generation = sim.pairs, self.pair_generation
            for fid, pw in self._walls.items():
                self._wall_hist[fid] = sim.wall_history[id(pw)]
        seconds = time.perf_counter() - self._run_start
        self._message(f"Loop time of {seconds:g} on 1 procs for {nsteps} steps with "
                      f"{self.p.n} atoms")
        self._runs.append(RunSummary(first, nsteps, seconds, sim.pairs.builds))
        self._thermo_blocks.append(ThermoBlock(self.thermo.keywords,
                                               tuple(f[0] for f in fields), tuple(rows)))

    def _guard(self, sim: Simulation) -> Callable[[], None]:
        """The check after each step: the guard, except in a dry run (LIGGGHTS has none,
        and check must see what LIGGGHTS does with an unstable run)."""
        return (lambda: None) if self.dry_run else Guard(sim, path=self.last_good).check

    def _variables_in_run(self) -> list[str]:
        """The ``v_`` names a run evaluates while it steps (each may fail at some step)."""
        names = [f"v_{v}" for rec in self.fixes.values() if rec.style == "addforce"
                 for kind, v in rec.data["parts"] if kind == "var"]
        names += [w for w in self.thermo.keywords if w.startswith("v_")]
        names += [c for dump in self.dumps.values() for c in dump.columns if c.startswith("v_")]
        names += [w for comp in self.computes.values() for w in comp.cmd.args
                  if w.startswith("v_")]
        return names  # output schedules (every v_name) are checked by _dry_schedule

    def _dry_schedule(self, cmd: Command, last: int) -> None:
        """Evaluate ``every v_name`` output schedules at each output step up to ``last``.

        Without the state: a schedule that reads positions or computes raises CannotTell;
        one of the step alone is followed to the end of the run, LIGGGHTS' errors included.
        """
        saved = self.step, self.stale, self.sim
        self.stale, self.sim = True, None
        try:
            schedules = [(d.next_step, lambda s, d=d: self._dump_next(d, s))
                         for d in self.dumps.values() if d.every_variable is not None]
            if self.thermo.every_variable is not None:
                schedules.append((self._next_thermo, self._thermo_next))
            for step, nxt in schedules:
                for _ in range(DRY_RUN_OUTPUTS):
                    if step > last:
                        break
                    self.step = step
                    step = nxt(step)
                else:
                    raise CannotTell(f"{cmd.path}:{cmd.line}: more than {DRY_RUN_OUTPUTS} "
                                     "outputs of an every-variable schedule in this run")
        finally:
            self.step, self.stale, self.sim = saved

    def _thermo_next(self, step: int) -> int:
        """The next thermo step of ``thermo_modify every v_name`` after ``step``."""
        assert self.thermo.every_variable is not None
        nxt = int(self.variables.evaluate(self.thermo.every_variable, self))
        if nxt <= step:
            raise ParseError("Thermo every variable returned a bad timestep")
        return nxt

    def _dry_run(self, cmd: Command, sim: Simulation, nsteps: int) -> None:
        """``run N`` of a dry run: the setup step's checks and output values, no steps."""
        first, last = self.step, self.step + nsteps
        self.sim, self._window, self._offset = sim, (first, last), 0
        try:
            try:
                sim.setup()  # the scene's physics: an epsd3 error here is not LIGGGHTS' verdict
            except Epsd3Error as exc:
                raise cmd.unsupported(f"at step {first}: {exc}") from exc
            fields = self._thermo_fields()
            self._output_setup(first, last, fields, self._thermo_formats(fields), [])
            self._dry_schedule(cmd, last)
        except (Epsd3Error, OSError) as exc:
            if isinstance(exc, ParseError) and exc.line is not None:
                raise
            kind = cmd.unsupported if isinstance(exc, UnsupportedError) else cmd.error
            raise kind(f"at step {first}: {exc}") from exc
        finally:
            self._window = None
        if nsteps > 0 and self.thermo.lost == "error":
            raise CannotTell(f"{cmd.path}:{cmd.line}: with thermo_modify lost error, whether "
                             "LIGGGHTS stops depends on the run, which check does not step")
        self.stale = self.stale or nsteps > 0
        self.step = last
        self._pairs, self._pairs_generation = sim.pairs, self.pair_generation

    def _outside(self, x: np.ndarray) -> np.ndarray:
        """Atoms outside the box in a non-periodic dimension (``Comm::exchange``: < lo, >= hi)."""
        assert self.box_lo is not None and self.box_hi is not None
        out = np.zeros(x.shape[1], bool)
        for d in range(3):
            if self.boundary[2 * d] != "p":
                out |= (x[d] < self.box_lo[d]) | (x[d] >= self.box_hi[d])
        return out

    def _lose_atoms(self, out: np.ndarray, cmd: Command) -> np.ndarray | None:
        """Delete the atoms ``out`` as LIGGGHTS does at a neighbor build (``lost ignore``).

        Returns the new index of every kept atom (old index order is kept), or None when
        nothing is lost. ``thermo_modify lost error`` stops, ``warn`` warns once.
        """
        if not out.any():
            return None
        n_old = self.p.n
        if self.thermo.lost == "error":
            k = int(np.flatnonzero(out)[0])
            raise ParseError(f"Lost atoms: original {n_old} current {n_old - int(out.sum())} "
                             f"(atom {int(self.p.id[k])} left the box at step {self._now()})")
        if self.thermo.lost == "warn" and not self._warned_lost:
            self._message(f"WARNING: Lost atoms: original {n_old} current "
                          f"{n_old - int(out.sum())}")
            self._warned_lost = True
        keep = ~out
        p = self.p
        q = Particles(p.x[:, keep].copy(), p.v[:, keep].copy(), p.omega[:, keep].copy(),
                      p.radius[keep].copy(), p.mass[keep].copy(), p.type[keep].copy(),
                      p.id[keep].copy())
        q.force[...] = p.force[:, keep]
        q.torque[...] = p.torque[:, keep]
        self.p = q
        self.density = self.density[keep].copy()
        for name in self.groups:
            self.groups[name] = self.groups[name][keep].copy()
        self._index_of = self._views = None
        new = np.cumsum(keep) - 1
        if self._pairs is not None and self._pairs.i.size:
            pl = self._pairs
            both = keep[pl.i] & keep[pl.j]
            pl.i, pl.j = new[pl.i[both]], new[pl.j[both]]
            pl.history = pl.history[:, both]
            if pl.x_build.shape[1] == n_old:
                pl.x_build = pl.x_build[:, keep]
        for fid, hist in list(self._wall_hist.items()):
            if hist.shape[1] == n_old:
                self._wall_hist[fid] = hist[:, keep]
        return new

    def _after_loss(self, sim: Simulation, out: np.ndarray, cmd: Command) -> Simulation:
        """Atoms left the box at this step's neighbor build: delete them, go on stepping.

        LIGGGHTS deletes them before that step's forces; here the step is complete, so the
        forces of the other atoms differ only if a lost atom was touching one of them.
        """
        self._pairs, self._pairs_generation = sim.pairs, self.pair_generation
        for fid, pw in self._walls.items():
            self._wall_hist[fid] = sim.wall_history[id(pw)]
        self._lose_atoms(out, cmd)
        step_count = sim.step_count
        new = self._build(cmd, mid_run=True)
        new.step_count = step_count
        self.sim = new
        return new

    def _output_setup(self, step: int, last: int, fields: list, formats: list[str],
                      rows: list[tuple]) -> int:
        """``Output::setup``: dumps (interval multiple or ``first yes``), thermo header."""
        nexts = []
        for dump in self.dumps.values():
            if not self.dry_run:
                dump.open()
            elif ("*" not in dump.filename and not dump.path.parent.is_dir()
                  and os.path.normpath(dump.path.parent) not in self._folders):
                raise ParseError(f"Cannot open dump file (dump {dump.dump_id}: the folder of "
                                 f"{dump.filename} does not exist)")
            write = (dump.every_variable is None and step % dump.every == 0
                     and dump.last_step != step) or (dump.last_step < 0 and dump.first)
            if write:
                self._write_dump(dump, step)
            if dump.every_variable is None:
                dump.next_step = (step // dump.every) * dump.every + dump.every
            else:
                dump.next_step = self._dump_next(dump, step)
            nexts.append(dump.next_step)
        self._next_dump = min(nexts) if nexts else last + 1
        head = "".join(("%14s " if kind == "float" else "%8s ") % h for h, kind, _, _ in fields)
        self._message(head)
        self._thermo_row(fields, formats, rows)
        th = self.thermo
        if th.every_variable is not None:
            self._next_thermo = int(self.variables.evaluate(th.every_variable, self))
            if self._next_thermo <= step:
                raise ParseError("Thermo every variable returned a bad timestep")
        elif th.every:
            self._next_thermo = min((step // th.every) * th.every + th.every, last)
        else:
            self._next_thermo = last
        return min(self._next_dump, self._next_thermo)

    def _output_write(self, step: int, last: int, fields: list, formats: list[str],
                      rows: list[tuple]) -> int:
        """``Output::write`` at a step where some output is due."""
        if self._next_dump == step:
            nexts = []
            for dump in self.dumps.values():
                if dump.next_step == step:
                    if dump.last_step != step:
                        self._write_dump(dump, step)
                    if dump.every_variable is None:
                        dump.next_step += dump.every
                    else:
                        dump.next_step = self._dump_next(dump, step)
                nexts.append(dump.next_step)
            self._next_dump = min(nexts)
        if self._next_thermo == step:
            self._thermo_row(fields, formats, rows)
            th = self.thermo
            if th.every_variable is not None:
                nxt = int(self.variables.evaluate(th.every_variable, self))
                if nxt <= step:
                    raise ParseError("Thermo every variable returned a bad timestep")
            elif th.every:
                nxt = step + th.every
            else:
                nxt = last
            self._next_thermo = min(nxt, last)
        return min(self._next_dump, self._next_thermo)

    def _thermo_row(self, fields: list, formats: list[str], rows: list[tuple]) -> None:
        norm = self.thermo.norm if self.thermo.norm is not None else False
        natoms = self.p.n
        values = []
        for (_, kind, fn, extensive) in fields:
            v = fn()
            if kind == "float":
                v = float(v)
                if norm and extensive and natoms:
                    v /= natoms
            else:
                v = int(v)
            values.append(v)
        rows.append(tuple(values))
        self._message("".join(f % v + " " for f, v in zip(formats, values, strict=True)))


def _csum(a: np.ndarray) -> float:
    """Sum in index order, as LIGGGHTS' serial loops add (NumPy's sum is pairwise)."""
    if a.size == 0:
        return 0.0
    return float(np.cumsum(a)[-1])
