"""The property checker of ``epsd3 check``: tables, contact models and atom types of a deck.

:class:`PropertyChecker` follows the commands of a script that decide LIGGGHTS' property
checks: ``units``, ``create_box`` and ``read_data``, ``soft_particles``/``hard_particles``,
``fix ... property/global``, ``pair_style gran`` and ``pair_coeff``, ``fix wall/gran`` and the
``fix mesh/surface`` of its meshes, ``unfix``, the atom types of ``create_atoms`` and ``set``,
``atom_modify sort``, ``processors`` and ``run``. Unlike LIGGGHTS, which stops at the first
problem, it collects every problem, with LIGGGHTS' message and a remedy, and at each ``run``
(or after the last line) it makes LIGGGHTS' run-init checks of the tables against the contact
models in use. :mod:`epsd3.analysis.check.session` feeds it every command of the script.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import numpy as np

from epsd3.analysis.check.report import CheckReport, ContactUse, PairTables, Problem, bare_message
from epsd3.errors import CannotTell, ParseError
from epsd3.laws.options import OPTIONS, by_keyword
from epsd3.lexer import MAX_ATOM_TYPES, Command, type_bounds
from epsd3.liggghts.deck import SUBMODEL_SETTINGS, ContactModel, parse_pair_style, parse_wall_gran
from epsd3.liggghts.grammar.fixes import template_atom_type
from epsd3.material.issue import PropertyIssue
from epsd3.material.liggghts_text import parse_property_fix
from epsd3.material.properties import UNIT_STYLES, PropertyRegistry
from epsd3.material.requirements import model_spec

__all__ = ["PropertyChecker"]

#: Settings whose effect epsd3 reproduces (LIGGGHTS' rows of the options registry, and
#: ``ktToKnUser``); any other non-default setting is reported.
_SUPPORTED_SETTINGS = frozenset({*(o.keyword for o in OPTIONS.values() if o.liggghts),
                                 "ktToKnUser"})


class PropertyChecker:
    """Follows the relevant commands of one script, collecting problems.

    Parameters
    ----------
    path : str or None
        The script, named in every :class:`~epsd3.analysis.check.report.Problem`.
    folder : pathlib.Path, optional
        Where LIGGGHTS would run: ``read_data`` files are found here (default: the current
        folder).
    """

    def __init__(self, path: str | None, folder: Path | None = None) -> None:
        self.path = path
        self.folder = folder if folder is not None else Path(".")
        self.problems: dict[tuple[int | None, str], Problem] = {}
        self.units = "lj"
        self.units_given = False
        self.registry: PropertyRegistry | None = None
        self.soft = self.hard = False
        self.fixes: dict[str, str] = {}  # fix id -> style
        self.pair: ContactUse | None = None
        self.coeffs = np.zeros((0, 0), bool)  # [i-1, j-1]: pair_coeff set for i <= j
        self.walls: dict[str, ContactUse] = {}
        self.mesh_types: dict[str, int] = {}
        self.template_types: dict[str, int | None] = {}  # particletemplate id -> atom_type
        self.fix_types: dict[str, set[int]] = {}  # distribution id -> its templates' types
        self.stepped_walls: set[str] = set()  # walls defined before a run (forces evaluated)
        self.atom_types: set[int] = set()
        self.types_unknown: str | None = None
        self.unknown: dict[str, None] = {}  # what this checker could not follow, in order
        self.unchecked: set[str] = set()  # properties with $ variables or a refused fix
        self.ran = False
        self.sort_binning = True  # atom_modify sort: bins sized from the neighbor cutoff
        self.handlers: dict[str, Callable[[Command], None]] = {
            "units": self._units, "create_box": self._create_box,
            "soft_particles": self._particles_flag, "hard_particles": self._particles_flag,
            "fix": self._fix, "unfix": self._unfix, "pair_style": self._pair_style,
            "pair_coeff": self._pair_coeff, "create_atoms": self._create_atoms,
            "set": self._set, "run": self._run, "atom_modify": self._atom_modify,
            "read_data": self._read_data, "read_restart": self._read_restart,
            "processors": self._processors,
        }

    # ------------------------------------------------------------------ reporting
    def report(self, severity: str, line: int | None, message: str, remedy: str = "",
               liggghts_refuses: bool = False) -> None:
        key = (line, message)
        if key not in self.problems:
            self.problems[key] = Problem(severity, line, message, remedy, self.path,
                                         liggghts_refuses)

    def refuse(self, cmd: Command, message: str, remedy: str = "") -> None:
        """An error LIGGGHTS 3.8.0 stops on."""
        self.report("error", cmd.line, message, remedy, True)

    def warn(self, line: int | None, message: str, remedy: str = "") -> None:
        self.report("warning", line, message, remedy)

    def issue(self, issue: PropertyIssue, line: int | None, at_run: bool = True) -> None:
        self.report(issue.severity, issue.line or line, issue.message, issue.remedy,
                    issue.liggghts_refuses and at_run)

    # ------------------------------------------------------------------ main loop
    def handle(self, cmd: Command) -> None:
        """Follow one substituted command (those without a handler change nothing here)."""
        handler = self.handlers.get(cmd.name)
        if handler is None:
            return
        try:
            handler(cmd)
        except ParseError as err:
            self.report("error", cmd.line, bare_message(err), "", True)

    def finish(self) -> CheckReport:
        """The report after the last command."""
        if not self.ran and self.registry is not None:
            self.warn(None, "the script has no run command, so LIGGGHTS would not check the "
                      "properties; they were checked as if a run followed the last line")
            self._run_init(None, at_run=False)
        return self._result()

    # ------------------------------------------------------------------ commands
    def _units(self, cmd: Command) -> None:
        if self.registry is not None:
            self.refuse(cmd, "Units command after simulation box is defined",
                        "move `units` before create_box")
        elif not cmd.args or cmd.args[0] not in UNIT_STYLES:
            self.refuse(cmd, "Illegal units command", f"use one of {', '.join(UNIT_STYLES)}")
        else:
            self.units, self.units_given = cmd.args[0], True

    def _create_box(self, cmd: Command) -> None:
        if self.registry is not None:
            self.refuse(cmd, "Cannot create_box after simulation box is defined")
            return
        n = cmd.to_int(cmd.args[0]) if cmd.args else 0
        if n < 1:
            self.refuse(cmd, "Illegal create_box command", "create_box N region-ID, N >= 1")
            return
        if n > MAX_ATOM_TYPES:
            raise CannotTell(f"{cmd.path or '<script>'}:{cmd.line}: {n} atom types: epsd3 "
                             f"follows at most {MAX_ATOM_TYPES}")
        self.registry = PropertyRegistry(n, self.units, self.soft, self.hard)
        if not self.units_given:
            self.warn(cmd.line, "no units command before create_box: LAMMPS uses units lj, so "
                      "the SI sanity checks of LIGGGHTS do not apply",
                      "add `units si` at the top if the values are SI")

    def _read_data(self, cmd: Command) -> None:
        if self.registry is not None:
            self.refuse(cmd, "Cannot read_data after simulation box is defined")
            return
        if not cmd.args:
            return  # the grammar refuses it
        path = Path(self.folder) / cmd.args[0]
        ntypes = _data_atom_types(path)
        if ntypes is None:
            return  # the dry run says why (missing file, unknown header)
        self.registry = PropertyRegistry(max(ntypes, 1), self.units, self.soft, self.hard)
        self.types_unknown = f"read_data at line {cmd.line}"

    def _read_restart(self, cmd: Command) -> None:
        """``ReadRestart::command``: its two argument checks and the opening of the file are
        certain; what the file holds (box, atom types, styles, atoms) is not followed."""
        if len(cmd.args) != 1:
            self.refuse(cmd, "Illegal read_restart command", "read_restart FILE")
            return
        if self.registry is not None:
            self.refuse(cmd, "Cannot read_restart after simulation box is defined",
                        "read_restart instead of create_box or read_data, not after them")
            return
        name = cmd.args[0]
        # "*" is the latest of several files, "%" a base file beside per-processor files
        if "*" not in name and "%" not in name and not (self.folder / name).exists():
            self.refuse(cmd, f"Cannot open restart file {name}",
                        "run the script that writes it (write_restart) first, here, or "
                        "correct the path (relative to the folder LIGGGHTS runs in)")
            # LIGGGHTS stops here; what follows would only repeat that the box is missing
            raise CannotTell(f"{cmd.path or '<script>'}:{cmd.line}: the commands after a "
                             "read_restart that fails are not judged")
        raise CannotTell(f"{cmd.path or '<script>'}:{cmd.line}: read_restart {name}: the box, "
                         "atom types, styles and atoms come from LIGGGHTS' binary restart "
                         "file, which epsd3 does not read, so nothing after it can be judged")

    def types_read(self, types: set[int]) -> None:
        """The atom types of the data file, once the dry run has read it."""
        self.atom_types |= types
        self.types_unknown = None

    def _processors(self, cmd: Command) -> None:
        counts = [w for w in cmd.args[:3]]
        if len(counts) == 3 and all(w.isdigit() for w in counts):
            total = int(counts[0]) * int(counts[1]) * int(counts[2])
            if total != 1:
                self.refuse(cmd, "Specified processors != physical processors (LIGGGHTS "
                            f"runs serially here: {' x '.join(counts)} = {total})",
                            "processors * * * (or 1 1 1) for a serial run")

    def _particles_flag(self, cmd: Command) -> None:
        if not cmd.args or cmd.args[0] not in ("yes", "no"):
            self.refuse(cmd, f"{cmd.name} expects 'yes' or 'no'")
            return
        on = cmd.args[0] == "yes"
        if cmd.name == "soft_particles":
            self.soft = on
        else:
            self.hard = on
        if self.registry is not None:
            self.registry.soft_particles, self.registry.hard_particles = self.soft, self.hard

    def _fix(self, cmd: Command) -> None:
        if len(cmd.args) < 3:
            self.refuse(cmd, "Illegal fix command")
            return
        if self.registry is None:
            self.refuse(cmd, "Fix command before simulation box is defined",
                        "move the fix after create_box")
            return
        fix_id, style = cmd.args[0], cmd.args[2]
        old = self.fixes.get(fix_id)
        if old is not None and old != style:
            self.refuse(cmd, f"Replacing a fix, but new style != old style (fix {fix_id} is "
                        f"{old}, now {style})", "use a new fix id, or unfix the old one first")
            return
        self.walls.pop(fix_id, None)
        if style == "property/global":
            self._property(cmd)
        elif style.startswith("wall/gran"):
            self._wall(cmd)
        elif style.startswith("mesh/surface"):
            self._mesh(cmd)
        elif style.startswith("particletemplate/"):
            self.template_types[fix_id] = (template_atom_type(cmd.args)
                                           if style == "particletemplate/sphere" else None)
        elif style.startswith("particledistribution/discrete"):
            self._distribution(cmd)
        elif style == "pour":
            self.types_unknown = f"fix {style} at line {cmd.line}"
        self.fixes[fix_id] = style

    def _distribution(self, cmd: Command) -> None:
        """A distribution reports its templates' types to LIGGGHTS' ``Properties::max_type``
        (``FixParticledistributionDiscrete::min_type``/``max_type``), inserted or not; an
        insertion fix reports the same types, its distribution's."""
        types = [self.template_types.get(t) for t in cmd.args[5::2]]
        if any(t is None for t in types):  # a template style not followed, or the grammar's
            self.types_unknown = f"fix {cmd.args[2]} at line {cmd.line}"
            return
        self.fix_types[cmd.args[0]] = {t for t in types if t is not None}

    def _property(self, cmd: Command) -> None:
        assert self.registry is not None
        pf = parse_property_fix(cmd)
        if pf.inexact:
            self.warn(cmd.line, f"LIGGGHTS reads only the leading number of "
                      f"{', '.join(map(repr, pf.inexact))} (like C's atof)",
                      "write plain numbers")
        for found in self.registry.try_set(pf.name, pf.style, pf.values, n_cols=pf.n_cols,
                                           fix_id=pf.fix_id, line=cmd.line):
            self.issue(found, cmd.line)
            if found.epsd3_refuses and pf.name not in self.registry:
                self.unchecked.add(pf.name)  # reported here; "missing" at run would be noise

    def _wall(self, cmd: Command) -> None:
        assert self.registry is not None
        if cmd.args[2] != "wall/gran":
            self.warn(cmd.line, f"fix {cmd.args[2]} is not checked by epsd3 (only wall/gran)")
            return
        wall = parse_wall_gran(cmd, self.registry.ntypes, epsd3=True)
        self._epsd3_options(cmd, wall.model, lambda: parse_wall_gran(cmd, self.registry.ntypes))
        for mesh in wall.meshes:
            style = self.fixes.get(mesh)
            if style is None or not style.startswith("mesh/surface"):
                what = ("could not find fix mesh id you provided" if style is None else
                        "the fix belonging to the id you provided is not of type mesh")
                self.refuse(cmd, f"Fix wall/gran (id {wall.fix_id}): {what} ({mesh!r})",
                            "define it first with fix ID all mesh/surface file FILE type T")
                return
        use = ContactUse(f"fix {wall.fix_id} wall/gran", cmd.line, wall.model, wall)
        self._model_notes(use)
        self.walls[wall.fix_id] = use

    def _mesh(self, cmd: Command) -> None:
        args = cmd.args
        self.mesh_types[args[0]] = (cmd.to_int(args[args.index("type", 3) + 1])
                                    if "type" in args[3:-1] else 1)  # FixMesh::max_type

    def _unfix(self, cmd: Command) -> None:
        fix_id = cmd.args[0] if cmd.args else ""
        if fix_id not in self.fixes:
            self.refuse(cmd, f"Could not find fix ID to delete ({fix_id!r})")
            return
        if fix_id in self.fix_types:  # insertion fixes made from it go on reporting its types
            self.types_unknown = f"unfix {fix_id} at line {cmd.line}"
        del self.fixes[fix_id]
        self.walls.pop(fix_id, None)
        self.stepped_walls.discard(fix_id)
        self.mesh_types.pop(fix_id, None)
        self.template_types.pop(fix_id, None)
        assert self.registry is not None
        for prop in self.registry:
            if prop.fix_id == fix_id:
                self.registry.remove(prop.name)

    def _pair_style(self, cmd: Command) -> None:
        if not cmd.args or cmd.args[0] != "gran":
            self.pair = None
            self.warn(cmd.line, f"pair_style {' '.join(cmd.args[:1])} is not checked by epsd3 "
                      f"(only pair_style gran)")
            return
        self.pair = ContactUse("pair_style gran", cmd.line, parse_pair_style(cmd, epsd3=True))
        self._epsd3_options(cmd, self.pair.model, lambda: parse_pair_style(cmd))
        self._model_notes(self.pair)

    def _epsd3_options(self, cmd: Command, model: ContactModel,
                       liggghts_parse: Callable[[], object]) -> None:
        """Report the first epsd3 option of a contact model: LIGGGHTS refuses its keyword.

        The message is what the parse as LIGGGHTS reads the words gives (LIGGGHTS stops at
        the first unknown keyword); certain when every sub-model's settings are tabulated,
        otherwise an earlier keyword LIGGGHTS does not know may be named first (a warning).
        """
        if not model.options:
            return
        keyword = model.options[0][0]
        option = by_keyword(keyword)
        assert option is not None
        try:
            liggghts_parse()
        except ParseError as err:
            message = bare_message(err)
        else:  # the parse as LIGGGHTS refuses every epsd3 keyword
            raise AssertionError(f"{keyword} was accepted as a LIGGGHTS keyword")
        remedy = (f"`{keyword}` is an epsd3 option (ContactModel `{option.name}`): `epsd3 run` "
                  "honours it, LIGGGHTS 3.8.0 has no such keyword; remove it to run the deck "
                  "with LIGGGHTS")
        if all(sub in SUBMODEL_SETTINGS for sub in model.submodels):
            self.refuse(cmd, message, remedy)
        else:
            self.warn(cmd.line, f"LIGGGHTS 3.8.0 refuses `{keyword}`, an epsd3 option", remedy)

    def _model_notes(self, use: ContactUse) -> None:
        """Warnings for what epsd3 does not reproduce of a contact model."""
        model = use.model
        for slot, keyword in model.submodels:
            if model_spec(keyword) is None and (slot, keyword) != ("surface", "default"):
                self.warn(use.line, f"{slot} {keyword} is not implemented by epsd3; the "
                          f"properties it needs are not checked")
        if model.normal is None:
            self.warn(use.line, f"{use.source} has no normal model (`model` missing or off): "
                      "contacts get no normal force, so no friction or rolling resistance")
        if model.normal == "hooke" and model.setting("viscous"):
            self.warn(use.line, "model hooke viscous on is not implemented by epsd3; the "
                      "properties of model hooke are not checked")
        for key, value in model.settings:
            if key not in _SUPPORTED_SETTINGS | {"viscous"} and value:
                self.warn(use.line, f"{key} on is not reproduced by epsd3")

    def _pair_coeff(self, cmd: Command) -> None:
        if self.pair is None:
            self.refuse(cmd, "Pair_coeff command before pair_style is defined")
            return
        if len(cmd.args) > 2:
            self.refuse(cmd, "Incorrect args for pair coefficients", "pair_coeff * *")
            return
        if self.registry is None or len(cmd.args) < 2:
            self.refuse(cmd, "Incorrect args for pair_coeff command", "pair_coeff * *")
            return
        n = self.registry.ntypes
        (ilo, ihi), (jlo, jhi) = (type_bounds(w, n) for w in cmd.args)
        if min(ilo, jlo) < 1 or max(ihi, jhi) > n:
            self.refuse(cmd, f"Numeric index is out of bounds (atom types are 1..{n})",
                        "pair_coeff * *")
            return
        rows = np.arange(1, n + 1)
        new = (((rows >= ilo) & (rows <= ihi))[:, None] & ((rows >= jlo) & (rows <= jhi))[None, :]
               & (rows[:, None] <= rows[None, :]))
        if not new.any():
            self.refuse(cmd, "Incorrect args for pair coefficients (no pair i <= j)",
                        "write the smaller type first, or pair_coeff * *")
        if self.coeffs.shape != new.shape:
            self.coeffs = np.zeros_like(new)
        self.coeffs |= new

    def _create_atoms(self, cmd: Command) -> None:
        if self.registry is None:
            self.refuse(cmd, "Create_atoms command before simulation box is defined")
            return
        t = cmd.to_int(cmd.args[0]) if cmd.args else 0
        if not 1 <= t <= self.registry.ntypes:
            self.refuse(cmd, f"Invalid atom type in create_atoms command (type {t}, "
                        f"create_box {self.registry.ntypes})")
            return
        self.atom_types.add(t)

    def _set(self, cmd: Command) -> None:
        args = cmd.args
        keys = [k for k in range(2, len(args) - 1) if args[k] in ("type", "type/fraction")]
        if not keys or self.registry is None:
            return
        value = args[keys[0] + 1]
        if value.startswith("v_"):
            self.types_unknown = f"set ... type {value} at line {cmd.line}"
            return
        t = cmd.to_int(value)
        if not 1 <= t <= self.registry.ntypes:
            self.refuse(cmd, f"Invalid value in set command (type {t}, create_box "
                        f"{self.registry.ntypes})")
            return
        if args[keys[0]] == "type" and args[:2] == ("group", "all"):
            self.atom_types = {t}
        elif args[keys[0]] == "type" and args[0] == "type":
            lo, hi = type_bounds(args[1], self.registry.ntypes)
            self.atom_types = {u for u in self.atom_types if not lo <= u <= hi} | {t}
        else:
            self.atom_types.add(t)

    def _atom_modify(self, cmd: Command) -> None:
        args = cmd.args
        if "sort" in args[:-2]:
            k = args.index("sort")
            self.sort_binning = cmd.to_int(args[k + 1]) != 0 and cmd.to_float(args[k + 2]) <= 0

    def _run(self, cmd: Command) -> None:
        if self.registry is None:
            self.refuse(cmd, "Run command before simulation box is defined")
            return
        self.ran = True
        self._run_init(cmd.line, at_run=True)
        self.stepped_walls |= set(self.walls)  # their forces are evaluated at this run's setup

    # ------------------------------------------------------------------ run init
    def _uses(self) -> list[ContactUse]:
        return ([self.pair] if self.pair else []) + list(self.walls.values())

    def _types_used(self) -> set[int]:
        """The types ``Properties::max_type`` and ``min_type`` see at a run's init: the atoms'
        and those every fix reports. A primitive wall reports its type; a mesh wall 1 until
        its first force evaluation (``atom_type_wall_`` starts at 1), then its last mesh's;
        every ``fix mesh/surface`` its type (1 without one), a wall's or not (an insertion
        face); a distribution its templates'."""
        walls = set()
        for fix_id, use in self.walls.items():
            assert use.wall is not None
            if use.wall.wall_type is not None:
                walls.add(use.wall.wall_type)
            elif use.wall.meshes:
                last = use.wall.meshes[-1]
                walls.add(self.mesh_types.get(last, 1) if fix_id in self.stepped_walls else 1)
        return (self.atom_types | walls | set(self.mesh_types.values())
                | set().union(*self.fix_types.values()))

    def _run_init(self, line: int | None, *, at_run: bool) -> None:
        reg = self.registry
        assert reg is not None
        uses = self._uses()

        def fail(message: str, remedy: str) -> None:
            self.report("error", line, message, remedy, at_run)

        # the bins are half the neighbor cutoff, from the largest radius of the atoms and of
        # the distributions (Properties::max_radius: a distribution reports its templates')
        sized = self.atom_types or self.types_unknown or self.fix_types
        if self.sort_binning and (self.pair is None or not sized):
            fail("Atom sorting has bin size = 0.0 (without pair_style gran or atoms there is no "
                 "neighbor cutoff to size the sort bins)",
                 "define pair_style gran and atoms, or add `atom_modify sort 0 0.0`")
        if not uses:
            self.warn(line, "no pair_style gran and no fix wall/gran: no contact model to check")
            return

        if self.pair is not None:
            if self.units in ("metal", "real"):
                fail("Cannot use a non-consistent unit system with pair gran. Please use si,cgs "
                     "or lj.", "units si")
            n = reg.ntypes
            done = self.coeffs if self.coeffs.shape == (n, n) else np.zeros((n, n), bool)
            i, j = np.nonzero(np.triu(~done))
            unset = [f"{a}-{b}" for a, b in zip(i[:20] + 1, j[:20] + 1, strict=True)]
            if unset:
                more = f" and {i.size - 20} more" if i.size > 20 else ""
                fail(f"All pair coeffs are not set (type pairs {', '.join(unset)}{more})",
                     "add `pair_coeff * *` after pair_style")
        used = self._types_used()
        if self.types_unknown:
            self.unknown.setdefault(f"{self.path or '<script>'}:{line or '?'}: the atom types "
                                    f"of {self.types_unknown} are not followed by epsd3", None)
            max_type = reg.ntypes
        else:
            inserts = any(style.startswith("insert/") for style in self.fixes.values())
            if not self.atom_types and not inserts:
                self.warn(line, "no atoms are created before this run")
            if not used or min(used) != 1:
                fail("Atom types must start from 1 for granular simulations (types in use: "
                     f"{', '.join(map(str, sorted(used))) or 'none'})",
                     "give some atoms or a wall type 1")
            max_type = max(used, default=reg.ntypes)
            if max_type > reg.ntypes:  # Properties::max_type, e.g. a template's atom_type
                fail("Please increase the number of atom types in the 'create_box' command to "
                     "match the number of atom types you use in the simulation (types in use: "
                     f"{', '.join(map(str, sorted(used)))}; create_box {reg.ntypes})",
                     f"create_box {max_type} (and property tables for {max_type} types), or "
                     f"use types up to {reg.ntypes}")
                return
        models: list[str] = []
        first_line: dict[str, int] = {}
        for use in uses:
            for _slot, keyword in use.model.submodels:
                if model_spec(keyword) is not None and not (
                    keyword == "hooke" and use.model.setting("viscous")
                ):
                    models.append(keyword)
                    first_line.setdefault(keyword, use.line)
        found = reg.issues(models, max_type=max_type, fix_ids_in_use=self.fixes)
        certain = None
        if self.types_unknown:  # refusals that hold for any largest type in use, 1..ntypes
            low = reg.issues(models, max_type=1, fix_ids_in_use=self.fixes)
            certain = {(i.name, i.missing) for i in low if i.liggghts_refuses}
        for issue in found:
            if issue.name in self.unchecked:
                continue
            if certain is not None and (issue.name, issue.missing) not in certain:
                issue = replace(issue, liggghts_refuses=False)
            self.issue(issue, first_line.get(issue.model or "", line), at_run)

    # ------------------------------------------------------------------ result
    def _result(self) -> CheckReport:
        reg = self.registry
        problems = sorted(self.problems.values(), key=lambda p: (p.line or 0, p.severity))
        return CheckReport(
            self.path, tuple(problems), self.units, reg.ntypes if reg else None,
            tuple(sorted(self._types_used())), tuple(self._uses()),
            PairTables.from_registry(reg) if reg else None, reg,
        )


def _data_atom_types(path: Path) -> int | None:
    """``N atom types`` from a data file's header (C's ``sscanf`` of the count), or None."""
    try:
        with open(path, "rb") as handle:
            head = handle.read(1 << 16).decode("latin-1").split("\n")[1:]
    except OSError:
        return None
    for raw in head:
        words = raw.split("#", 1)[0].split()
        if words[1:] == ["atom", "types"]:
            digits = len(words[0]) - len(words[0].lstrip("+-0123456789"))
            try:
                return int(words[0][:digits])
            except ValueError:
                return None
    return None

