"""Running LIGGGHTS input scripts: ``epsd3 run SCRIPT``.

:func:`run_script` executes a LIGGGHTS 3.8.0 input script of the subset the reference scenes
use, in the script's folder, and writes the files its ``dump`` commands ask for with
LIGGGHTS' layout, columns, formats and steps, so that they can be compared line by line with
LIGGGHTS' own (:mod:`epsd3.liggghts.dump`). The physics is
:class:`~epsd3.dem.simulation.Simulation`;
this module holds the interpreter's state and dispatch (:class:`ScriptRunner`, the
``Input::execute_command`` of ``src/input.cpp``); each group of commands is a module of
:mod:`epsd3.liggghts.commands`, ``run`` with LIGGGHTS' output bookkeeping
(:mod:`epsd3.liggghts.commands.run`, after ``src/output.cpp``: dumps at setup only on a
multiple of their interval or with ``first yes``, thermo at setup, every N steps and on the
last step of each run).

Supported commands (anything else stops with the file name, line, command and reason):

=====================  ============================================================
setup                  ``units si|cgs``, ``dimension 2|3``, ``atom_style granular|sphere``,
                       ``boundary p|f|s|m`` per side (periodic images, shrink-wrap),
                       ``newton off|on``,
                       ``communicate single|multi [vel yes|no] [cutoff X]``,
                       ``atom_modify map|sort N binsize|id``, ``soft_particles``,
                       ``hard_particles``
box and atoms          ``region ID block|cylinder|sphere|cone ... [units box|lattice]
                       [side in|out] [seed S] [volume_limit V]`` (bounds ``INF``, ``EDGE``;
                       not ``move``, ``rotate``, ``v_`` radii), ``region ID delete``,
                       ``create_box N region``, ``lattice STYLE SCALE [origin|orient|
                       spacing]``, ``create_atoms T single|box|region|random ... [units]
                       [basis] [all_in D]``, ``read_data FILE`` (Atoms and Velocities sections of
                       atom style granular), ``set atom|type|group|region`` (``type x y z vx vy vz
                       omegax omegay omegaz mass diameter density``, constants or atom-style
                       ``v_name``; ``type/fraction``), ``group`` (``id type region variable
                       union subtract intersect delete``), ``displace_atoms move|ramp|random|
                       rotate [units box|lattice]``, ``velocity set|ramp|zero [sum] [units]``
                       (3.8.0 has no ``create``), ``delete_atoms group|region|overlap|porosity
                       [compress yes|no]``
contact law            ``fix property/global``, ``pair_style gran``, ``pair_coeff * *``
fixes                  ``fix ID group wall/gran ... primitive type T x|y|zplane P`` or
                       ``x|y|zcylinder R C1 C2``, ``[shear D V]`` (any group),
                       ``fix gravity MAG vector X Y Z``, ``fix addforce FX FY FZ``
                       (constants, equal- or atom-style ``v_name``), ``fix nve/sphere``,
                       ``fix enforce2d``, ``fix check/timestep/gran N fR fH [warn|error
                       yes|no] [vmax V]`` (its warnings, ``f_ID[1..3]``), ``fix print N
                       STRING [file|append F] [screen] [title]``, ``fix move/mesh mesh M
                       linear|linear/variable|wiggle|viblin|rotate|rotate/variable|riggle|
                       vibrot ...`` (LIGGGHTS' order and arithmetic, stacked movers),
                       ``unfix``
insertion              ``fix particletemplate/sphere SEED atom_type T density constant RHO
                       radius constant R [additional_group G]``, ``fix
                       particledistribution/discrete[/massbased|/numberbased]``, ``fix
                       insert/pack`` and ``insert/rate/region`` (every keyword of 3.8.0 but
                       ``set_property``; bit for bit, see ``docs/fidelity.md``),
                       ``insert/stream ... insertion_face MESH extrude_length L|duration N
                       [parallel] [ntry_mc]`` through a ``fix mesh/surface`` (held at
                       ``v_normal`` until released; not ``save_template yes``, periodic
                       boundaries)
meshes                 ``fix mesh/surface|mesh/surface/planar file F type T`` (ASCII or
                       binary STL; ``scale``, ``move``, ``rotate``, ``curvature``,
                       ``curvature_tolerant``, ``precision``, ``heal``, ``region``,
                       ``element_exclusion_list read``, ``verbose``, ``temperature``:
                       :mod:`~epsd3.liggghts.commands.fix_mesh`), ``fix wall/gran ... mesh
                       n_meshes N meshes ...``, ``dump mesh/stl`` and ``mesh/vtk``
                       (:mod:`~epsd3.liggghts.dump_mesh`)
run control            ``timestep``, ``neighbor SKIN bin|nsq``, ``neigh_modify delay every
                       check contact_distance_factor``, ``variable``, ``run N [upto]
                       [start N] [stop N] [pre no|yes] [post no|yes] [every M cmds|NULL]``,
                       ``label``/``jump``/``next``/``if``, ``print [file|append]``, ``echo``
output                 ``compute erotate/sphere|ke|temp|contact/atom|reduce|pair/gran/local``
                       (``thermo_temp`` and ``thermo_kin_eng`` predefined),
                       ``compute_modify ID extra|dynamic|thermo``, ``uncompute``,
                       ``thermo``, ``thermo_style custom|one``, ``thermo_modify
                       format|norm|lost|flush|line one``, ``dump custom``, ``dump local``,
                       ``dump custom/vtk`` and ``atom/vtk`` (:mod:`epsd3.liggghts.dump_vtk`),
                       ``dump_modify``, ``undump``, ``write_data``
=====================  ============================================================

The same list with every option, and the refused commands with their reasons, is
``docs/commands.md``.

``$x`` / ``${name}`` are substituted as LIGGGHTS does. The commands that draw random numbers
(``random()`` and ``normal()`` of variables, ``displace_atoms random``, ``set type/fraction``,
``create_atoms random``, ``delete_atoms porosity``) draw LIGGGHTS' numbers
(:mod:`~epsd3.liggghts.random_numbers`), so such a scene is LIGGGHTS' bits. What depends on
LIGGGHTS' local atom order (atom-style draws, ``delete_atoms`` with ``compress yes``,
``overlap`` and ``porosity``) follows that order (:mod:`epsd3.dem.ordering`) between runs; an
atom-style draw within a run is refused.

Atoms that leave a non-periodic box are deleted at the next neighbor build, as LIGGGHTS does
(``thermo_modify lost ignore`` is LIGGGHTS 3.8.0's default; ``lost error`` stops, ``lost warn``
warns once); LIGGGHTS deletes them before that step's forces, epsd3 after, which differs only
if the leaving atom still touched another one.

Atoms are summed, listed and dumped in LIGGGHTS' local order (``atom_modify sort``, deletions
by moving the last atom into the hole; :mod:`epsd3.dem.ordering`): dumps without
``dump_modify sort`` list the rows LIGGGHTS lists, in its order, and ``dump local`` lists the
contacts in its pair order, ``i`` first in the local order.
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

import numpy as np

from epsd3.dem.domain import Domain
from epsd3.dem.model import ContactModel
from epsd3.dem.neighbors import PairList
from epsd3.dem.ordering import LocalOrder, SortSettings
from epsd3.dem.particles import Particles, mass_from_density
from epsd3.dem.simulation import Simulation
from epsd3.dem.walls import Wall
from epsd3.errors import CannotTell, Epsd3Error, InputError, ParseError, UnsupportedError
from epsd3.lexer import Command, parse_script, read_script
from epsd3.liggghts import grammar
from epsd3.liggghts.commands import COMMANDS, computes, fix_print, fixes, thermo
from epsd3.liggghts.commands.box import Lattice
from epsd3.liggghts.commands.common import SUBSET
from epsd3.liggghts.commands.computes import ComputeRecord
from epsd3.liggghts.commands.fixes import FixRecord
from epsd3.liggghts.commands.run import RunSummary, ThermoBlock
from epsd3.liggghts.commands.thermo import ThermoSettings
from epsd3.liggghts.deck import ContactModel as ParsedModel
from epsd3.liggghts.dump import Dump, resolve
from epsd3.liggghts.frontend import CONTROL_COMMANDS, Frontend
from epsd3.liggghts.regions import Region
from epsd3.liggghts.variables import Variables
from epsd3.material.properties import PropertyRegistry

__all__ = ["RunSummary", "ScriptResult", "ScriptRunner", "ThermoBlock", "outside_subset",
           "run_script"]

#: Reasons for LIGGGHTS commands epsd3 knows but does not run.
_UNSUPPORTED = {
    **{c: "LIGGGHTS' binary restart files are outside the subset of epsd3: to continue a "
          "scene in another script, write_data FILE here and read_data FILE there "
          "(positions and velocities to the bit, contacts start afresh), or in Python "
          "save_checkpoint and load_checkpoint of epsd3.dem.checkpoint, which resume bit "
          "for bit (Simulation.run(..., setup=False))"
       for c in ("write_restart", "read_restart", "restart")},
    "reset_timestep": "outside the subset of epsd3: the timestep runs on across runs",
}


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


def outside_subset(path: str | os.PathLike[str]) -> list[str]:
    """The lines of a script that ``epsd3 run`` refuses whenever it reaches them, found by
    reading the script's own lines before it runs (``file:line: what``, in script order).

    These are the commands epsd3 has no handler for (``write_restart``, ``read_restart``,
    ``reset_timestep``...) and the ``fix`` and ``compute`` styles it does not run, written out
    (a name made of ``$`` substitutions is not judged). Whether a run reaches such a line
    (through ``if``, ``jump`` or ``include``) is not decided here; the runs before it are
    done and their dumps written. ``epsd3 run`` prints them as notes before it starts, so
    that a long run does not end in a refusal that could have been seen at once.

    Raises
    ------
    ParseError, OSError
        As :func:`run_script` does for a malformed or unreadable script.
    """
    found = []
    for cmd in read_script(path):
        name, args = cmd.name, cmd.args
        if "$" in name or name in CONTROL_COMMANDS or name not in grammar.COMMANDS:
            continue  # the front end's, substituted, or LIGGGHTS' "Unknown command"
        if name.replace("/", "_") not in COMMANDS:
            what = f"{name}: {_UNSUPPORTED.get(name, SUBSET)}"
        elif name in ("fix", "compute") and len(args) > 2 and "$" not in args[2]:
            style, table = args[2], fixes.FIX_STYLES if name == "fix" else computes.COMPUTE_STYLES
            known = grammar.STYLES.get(name, frozenset())
            if style in table or style not in known or style.startswith("mesh/surface"):
                continue  # runs, LIGGGHTS' "Invalid style", or judged by its fix (modules)
            what = f"{name} style {style} is {SUBSET}"
        else:
            continue
        found.append(f"{cmd.path or os.fspath(path)}:{cmd.line}: {what}")
    return found


def run_script(path: str | os.PathLike[str], *, progress: bool = False,
               log: TextIO | None = None, precision: str = "float64",
               variables: Mapping[str, Sequence[str]] | None = None) -> ScriptResult:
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
    variables : mapping of str to sequence of str, optional
        Index-style variables set before the script is read, as ``liggghts -var NAME VALUE
        ...`` sets them (:meth:`ScriptRunner.define_variables`).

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
    >>> result = run_script("src/epsd3/testing/cases/roll_plane_base/in.roll_plane_base")
    ... # doctest: +SKIP
    >>> result.files, result.thermo[0].column("c_rke")  # doctest: +SKIP
    """
    runner = ScriptRunner(Path(path).parent, name=os.fspath(path), progress=progress, log=log,
                          precision=precision)
    runner.define_variables(variables or {})
    return runner.run_file(path)


class ScriptRunner:
    """The interpreter behind :func:`run_script`; one command at a time.

    It implements the :class:`~epsd3.liggghts.formula_tree.VariableContext` protocol, so
    formulas see the current state. Each command goes to its handler in
    :data:`epsd3.liggghts.commands.COMMANDS`, which reads and changes the state below.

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
    pause_at_run : bool
        If set, the first ``run`` that needs no per-step work but its steps (no dump, no
        end-of-step fix, thermo values of the state alone) stops the script before its
        setup with :class:`~epsd3.liggghts.commands.run.RunPaused`, carrying the stepper
        it would step (used by :mod:`epsd3.analysis.sweep` to step such runs of many points
        as one ensemble; :func:`~epsd3.liggghts.commands.run.finish_paused` ends it). The
        flag is cleared at the first ``run``.
    pause_refusal : str or None
        Why that first ``run`` was not paused (and ran here), or None.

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
        self.processors_error: Command | None = None
        self.folders: set[str] = set()  # made by shell mkdir in a dry run (normalised)
        self.stale = False  # a dry run skipped steps: the state is not LIGGGHTS' any more
        #: Set by epsd3 check when its dry run stops following the script (the command it
        #: could not follow): from then on this state is not LIGGGHTS' at all
        self.unfollowed: str | None = None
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
        self.regions: dict[str, Region] = {}
        self.lattice: Lattice | None = None
        self.registry: PropertyRegistry | None = None
        self.soft_particles = False
        self.hard_particles = False
        self.p = Particles(np.zeros((3, 0)), np.zeros((3, 0)), np.zeros((3, 0)), np.zeros(0),
                           np.zeros(0), np.zeros(0, np.int64), np.zeros(0, np.int64))
        self.density = np.zeros(0)
        self.order = LocalOrder(0)  # LIGGGHTS' local order of the atoms (dem.ordering)
        self.domain: Domain | None = None  # the box and its boundaries, from create_box
        self.sort = SortSettings()  # atom_modify sort
        self.groups: dict[str, np.ndarray] = {"all": np.zeros(0, bool)}
        self.index_of: dict[int, int] | None = None
        self.views: dict[str, np.ndarray] | None = None
        self.pair_model: ContactModel | None = None
        self.pair_parsed: ParsedModel | None = None
        self.pair_generation = 0
        self.pair_coeff = False
        self.fixes: dict[str, FixRecord] = {}
        self.computes: dict[str, ComputeRecord] = {}
        self.variables = Variables(self.folder)
        # LIGGGHTS may have drawn in the steps a dry run skipped
        self.variables.random.before_draw = lambda: self.need_state("random() or normal()")
        self.dt: float | None = None
        self.atime = 0.0
        self.atimestep = 0
        self.skin: float | None = None
        self.neigh = {"delay": 10, "every": 1, "check": True, "cdf": 1.0, "style": "bin"}
        self.thermo = ThermoSettings()
        self.dumps: dict[str, Dump] = {}
        self.step = 0
        self.sim: Simulation | None = None
        self.offset = 0  # +1 while forces of the next step are computed (LIGGGHTS' ntimestep)
        self.window: tuple[int, int] | None = None
        self.bounds: tuple[int, int] | None = None  # start and stop of the current run
        self.first_update = False  # a run has been set up (LIGGGHTS' update->first_update)
        self.run_start = 0.0
        self.pairs: PairList | None = None
        self.pairs_generation = -1
        self.wall_history: dict[str, np.ndarray] = {}
        self.runs: list[RunSummary] = []
        self.thermo_blocks: list[ThermoBlock] = []
        self.files: list[Path] = []
        self.walls: dict[str, Wall] = {}
        self.warned_lost = False
        self.next_dump = 0
        self.next_thermo = 0
        self.on_step: Callable[[Simulation], None] | None = None
        self.last_good: Path | None = self.folder
        self.pause_at_run = False
        self.pause_refusal: str | None = None
        self.frontend = Frontend(self, folder=self.folder, log=self.log,
                                 writes_files=not dry_run)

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

    def define_variables(self, variables: Mapping[str, Sequence[str]]) -> None:
        """Index-style variables of the command line (``liggghts -var NAME VALUE ...``).

        Defined before the script is read, so that the script's own ``variable NAME index
        ...`` is ignored, as LIGGGHTS ignores a new definition of an index variable.

        Raises
        ------
        FormulaError
            LIGGGHTS' message for a name that is not letters, digits and underscores, or a
            variable without a value.
        """
        for name, values in variables.items():
            self.variables.define(name, "index", *values)

    def run_file(self, path: str | os.PathLike[str]) -> ScriptResult:
        """Execute the script ``path`` (as :func:`run_script`), then close the runner."""
        script = Path(path)
        try:
            self.frontend.run_file(script, name=os.fspath(path))
        except CannotTell as exc:  # what check calls "cannot tell" is outside what run does
            raise UnsupportedError(str(exc)) from None
        finally:
            self.close()
        return self.result(script)

    def make_folders(self, cmd: Command, names: tuple[str, ...]) -> None:
        """``shell mkdir NAMES`` in the script's folder; a dry run only remembers them."""
        for name in names:
            path = resolve(self.folder, name)
            if self.dry_run:
                self.folders.add(os.path.normpath(path))
                continue
            with contextlib.suppress(OSError):  # mkdir(2), not recursive; failures ignored
                path.mkdir()

    def clear(self, cmd: Command) -> None:
        """``clear`` is outside the subset: a new script is a new ``epsd3 run``."""
        raise cmd.unsupported(f"clear is {SUBSET}: split the script at the clear")

    def command(self, cmd: Command) -> None:
        """Run one substituted, non-control command (the front end's backend call).

        Raises
        ------
        ParseError
            With the command's file, line and text.
        """
        try:
            if not self.dry_run:  # epsd3 check judges the words itself, before the dry run
                grammar.check_syntax(cmd, self.dimension, atom_style=self.atom_style,
                                     epsd3=True)
            # a name with "/" finds the command spelt with "_", as the runner always did
            # (LIGGGHTS refuses it as unknown; epsd3 check reports that and follows on)
            handler = COMMANDS.get(cmd.name.replace("/", "_"))
            if handler is None:
                why = _UNSUPPORTED.get(cmd.name, SUBSET)
                raise cmd.unsupported(f"{cmd.name}: {why}")
            # per-atom draws follow LIGGGHTS' local order, known between runs
            self.variables.random.order_known = cmd.name != "run"
            self.variables.random.local_order = self.order.index
            handler(self, cmd)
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
        """Close every dump file and the files of the print fixes."""
        for dump in self.dumps.values():
            dump.close()
        fix_print.close_all(self)

    def result(self, path: str | os.PathLike[str]) -> ScriptResult:
        """The :class:`ScriptResult` so far."""
        files = list(self.files)
        for d in self.dumps.values():
            files += [f for f in d.written if f not in files]
        return ScriptResult(Path(path), self.step, tuple(self.runs),
                            tuple(self.thermo_blocks), tuple(files), self.sim)

    # ------------------------------------------------------------------ VariableContext
    def keyword(self, name: str) -> float:
        """A thermo keyword's value now (``step``, ``time``, ``atoms``, ``ke``, ``vol``...)."""
        if name not in thermo.THERMO_NAMES:
            raise KeyError(name)
        if name not in ("step", "dt", "time") or self.unfollowed:
            self.need_state(f"the thermo keyword {name}")
        return float(thermo.keyword_value(self, name))

    def need_state(self, what: str) -> None:
        """Raise :class:`CannotTell` if ``what`` reads a state that a dry run did not step,
        or did not follow at all (:attr:`unfollowed`)."""
        if self.unfollowed:
            raise CannotTell(f"{what} after {self.unfollowed}, which epsd3 check does not "
                             "follow")
        if self.stale:
            raise CannotTell(f"{what} after a run that epsd3 check does not step")

    def variable(self, name: str) -> float | np.ndarray:
        """The value of variable ``name``."""
        if name not in self.variables:
            raise KeyError(name)
        return self.variables.evaluate(name, self)

    def atom_value(self, attribute: str, atom_id: int) -> float:
        """``attribute`` of the atom with ID ``atom_id``."""
        self.need_state(f"{attribute}[{atom_id}]")
        if not self.atom_map:
            raise InputError("Variable requires atom map: x[N]-style references need "
                             "`atom_modify map array` (as in LIGGGHTS)")
        if self.index_of is None:
            self.index_of = {int(a): k for k, a in enumerate(self.p.id.tolist())}
        if self.views is None:
            self.views = self._attribute_views()
        return float(self.views[attribute][self.index_of[int(atom_id)]])

    def atom_vector(self, attribute: str) -> np.ndarray:
        """``attribute`` of every atom, in creation order (views of the state)."""
        self.need_state(f"the per-atom {attribute}")
        if self.views is None:
            self.views = self._attribute_views()
        return self.views[attribute]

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
        if self.unfollowed:  # which computes exist is not known either
            self.need_state(f"c_{compute_id}")
        comp = computes.find(self, compute_id)
        if comp is None:
            raise KeyError(compute_id)
        self.need_state(f"c_{compute_id}")
        return computes.value(self, comp, index)

    def fix(self, fix_id: str, index: int | tuple[int, int] | None) -> float | np.ndarray:
        """``f_ID[i]`` of the fixes with a global vector (``check/timestep/gran``)."""
        if self.unfollowed:
            self.need_state(f"f_{fix_id}")
        if isinstance(index, tuple):
            raise KeyError(fix_id)
        return fixes.fix_vector(self, fix_id, index)

    def run_window(self) -> tuple[int, int] | None:
        """First and last step of the current run (``run ... start N stop M``: N and M)."""
        return self.bounds

    # ------------------------------------------------------------------ state helpers
    def now(self) -> int:
        """The current step (during a run's force computation, the step being made)."""
        return (self.sim.step_count + self.offset) if self.sim is not None and \
            self.window is not None else self.step

    def need_box(self, cmd: Command, what: str) -> None:
        """Stop with LIGGGHTS' message if ``what`` (a command) comes before the box."""
        if self.box_lo is None:
            raise cmd.error(f"{what} command before simulation box is defined")

    def group_mask(self, cmd: Command, name: str) -> np.ndarray:
        """The atoms (boolean mask) of group ``name``; stop if there is no such group."""
        if name not in self.groups:
            raise cmd.error(f"Could not find group ID {name!r}")
        return self.groups[name]

    def message(self, text: str) -> None:
        """Write one line to the log."""
        self.log.write(text + "\n")

    def _substitute(self, cmd: Command) -> Command:
        """``$x``, ``${name}``, ``$(expr)`` of a command read ahead by ``parse_script``."""
        new = parse_script(self.frontend._substituted(cmd, cmd.text), path=cmd.path)
        if len(new) != 1:
            raise cmd.error("substituted command is empty")
        return Command(new[0].name, new[0].args, cmd.line, new[0].text, cmd.path, False,
                       new[0].triple_quoted)

    def add_atoms(self, x: np.ndarray, types: np.ndarray, ids: np.ndarray | None = None,
                  diameter: np.ndarray | None = None,
                  density: np.ndarray | None = None) -> None:
        """Append atoms (LIGGGHTS ``AtomVecSphere::create_atom`` / ``data_atom``).

        Parameters
        ----------
        x : numpy.ndarray, shape (3, k)
            Positions in m.
        types : numpy.ndarray of int, shape (k,)
        ids : numpy.ndarray of int, optional
            Atom IDs (the next free ones by default, ``Atom::tag_extend``).
        diameter, density : numpy.ndarray, optional
            In m and kg/m^3 (1 and 1 by default, as LIGGGHTS); the mass follows.
        """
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
        self.p.image[:, :p.n] = p.image
        self.density = np.concatenate([self.density, rho])
        self.order.append(k)
        for name, mask in self.groups.items():
            self.groups[name] = np.concatenate([mask, np.full(k, name == "all")])
        self.index_of = self.views = None
        self.message(f"Created {k} atoms")

    def keep_atoms(self, keep: np.ndarray, passes: tuple[np.ndarray, ...] | None = None
                   ) -> None:
        """Delete the atoms where ``keep`` (boolean, per atom) is False; the others keep
        their creation order, groups and values.

        LIGGGHTS' local order loses them as its deletion ``passes`` do (boolean masks,
        :meth:`LocalOrder.delete <epsd3.dem.ordering.LocalOrder.delete>`; by default one
        pass over the deleted atoms, as ``delete_atoms``).
        """
        self.order.delete(*((~keep,) if passes is None else passes))
        p = self.p
        q = Particles(p.x[:, keep].copy(), p.v[:, keep].copy(), p.omega[:, keep].copy(),
                      p.radius[keep].copy(), p.mass[keep].copy(), p.type[keep].copy(),
                      p.id[keep].copy())
        q.force[...] = p.force[:, keep]
        q.torque[...] = p.torque[:, keep]
        q.image[...] = p.image[:, keep]
        self.p = q
        self.density = self.density[keep].copy()
        for name in self.groups:
            self.groups[name] = self.groups[name][keep].copy()
        self.index_of = self.views = None

    def delete_atoms(self, keep: np.ndarray, passes: tuple[np.ndarray, ...] | None = None
                     ) -> np.ndarray:
        """:meth:`keep_atoms`, and the listed pairs and wall histories follow the atoms kept.

        Returns
        -------
        ndarray of int, shape (n_old,)
            The new index of each old atom, -1 for a deleted one.
        """
        n_old = self.p.n
        self.keep_atoms(keep, passes)
        new = np.where(keep, np.cumsum(keep) - 1, -1)
        if self.pairs is not None:
            self.pairs.remap(new)
        for fid, hist in list(self.wall_history.items()):
            if hist.shape[1] == n_old:
                self.wall_history[fid] = hist[:, keep]
        return new
