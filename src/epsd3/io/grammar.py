"""The commands and styles of LIGGGHTS 3.8.0, and what each refuses on its words alone.

``epsd3 check`` and ``epsd3 run`` share this catalogue so that check never says "accept"
for a command LIGGGHTS refuses. Facts come from LIGGGHTS-PUBLIC 3.8.0 (``Input::
execute_command`` and the ``*Style(...)`` registrations) and from the Debian ``liggghts``
3.8.0 binary (``liggghts -h``), which is what users run and so wins where the two differ.

:func:`check_syntax` judges one command without any state (no IDs, no box, no atom
types): the command word, the style word, argument counts, keyword names and LIGGGHTS'
strict number parsing (``force->numeric`` / ``force->inumeric``). It raises
:class:`~epsd3.errors.LiggghtsRefusal` with LIGGGHTS' own message, returns True when
every word was judged, and False for a real command or style whose arguments are not
modelled here.
"""

from __future__ import annotations

import re
from collections.abc import Callable

from epsd3.errors import LiggghtsRefusal
from epsd3.io.liggghts import Command, liggghts_float

__all__ = ["COMMANDS", "STYLES", "check_syntax", "refusal", "seed_words"]

#: Commands dispatched by ``Input::execute_command`` itself.
_BUILTIN = frozenset({
    # input control
    "clear", "echo", "if", "include", "jump", "label", "log", "next", "partition", "print",
    "quit", "shell", "variable",
    # setup and output
    "angle_coeff", "angle_style", "atom_modify", "atom_style", "bond_coeff", "bond_style",
    "boundary", "box", "communicate", "compute", "compute_modify", "dielectric",
    "dihedral_coeff", "dihedral_style", "dimension", "dump", "dump_modify", "fix",
    "fix_modify", "force_dt_reset", "group", "improper_coeff", "improper_style",
    "kspace_modify", "kspace_style", "lattice", "mass", "min_modify", "min_style", "neighbor",
    "newton", "package", "pair_coeff", "pair_modify", "pair_style", "pair_write",
    "processors", "region", "reset_timestep", "restart", "run_style", "soft_particles",
    "hard_particles", "write_restart_on_signal", "special_bonds", "suffix", "thermo",
    "thermo_modify", "thermo_style", "thermo_log", "timestep", "uncompute", "undump",
    "unfix", "units", "modify_timing",
})

#: ``CommandStyle`` classes (source and binary agree).
_COMMAND_STYLES = frozenset({
    "change_box", "create_atoms", "create_box", "delete_atoms", "delete_bonds",
    "displace_atoms", "info", "minimize", "neigh_modify", "read_data", "read_dump",
    "read_restart", "replicate", "rotate", "run", "run_time", "set", "velocity", "write_data",
    "write_dump", "write_restart",
})

#: Every command word LIGGGHTS 3.8.0 executes.
COMMANDS: frozenset[str] = _BUILTIN | _COMMAND_STYLES

#: Styles compiled into the Debian binary (``liggghts -h``). The source also registers fix
#: couple/pascal, nve/superquadric, particletemplate/superquadric, poems,
#: sph/density/drift/corr, sph/integrity, sph/mixidx, sph/velgrad, wall/sph/general,
#: wall/sph/general/gap, compute erotate/superquadric and voronoi/atom, pair
#: sph/morris/tensCorr and atom styles bond, granular_superquadric and superquadric; the
#: binary refuses all of them ("Invalid ... style"). The upper-case internal fixes (MINIMIZE,
#: READ_RESTART, RESPA, STORE) are compiled in but not listed by ``-h``; the binary creates
#: them when a script asks.
STYLES: dict[str, frozenset[str]] = {
    "atom": frozenset({
        "atomic", "charge", "ellipsoid", "full", "hybrid", "line", "molecular", "sph",
        "sph/var", "sphere", "granular", "tri",
    }),
    "pair": frozenset({
        "gran", "bubble", "gran_bubble", "hybrid", "hybrid/overlay", "line/lj", "soft",
        "sph/artVisc/tensCorr",
    }),
    "fix": frozenset({
        "MINIMIZE", "READ_RESTART", "RESPA", "STORE",
        "adapt", "addforce", "ave/atom", "ave/correlate", "ave/euler", "ave/euler/stress",
        "ave/histo", "ave/spatial", "ave/time", "aveforce", "box/relax", "buoyancy",
        "couple/cfd", "couple/cfd/convection", "couple/cfd/radiation",
        "couple/cfd/convectiveImpl", "couple/cfd/speciesConvection", "couple/cfd/force",
        "couple/cfd/dragforce", "couple/cfd/force/implicit", "check/timestep/gran",
        "check/timestep/sph", "contacthistory", "contacthistory/mesh", "contactproperty/atom",
        "contactproperty/atom/wall", "continuum/weighted", "deform", "deform/check",
        "diam/max", "drag", "dt/reset", "efield", "enforce2d", "external",
        "fiber/spring/simple", "freeze", "gravity", "heat/gran/conduction", "heat/gran",
        "insert/pack", "insert/rate/region", "insert/stream", "couple/lb/onetoone",
        "lineforce", "massflow/mesh", "massflow/mesh/sieve", "mesh/surface",
        "mesh/surface/planar", "momentum", "move", "move/mesh", "move/mesh/gran",
        "move/mesh/file", "multicontact/halfspace", "multisphere", "multisphere/nointegration",
        "concave", "multisphere/break", "neighlist/mesh", "nve", "nve/asphere",
        "nve/asphere/noforce", "nve/limit", "nve/line", "nve/noforce", "nve/sph",
        "nve/sph/stationary", "nve/sphere", "particledistribution/discrete",
        "particledistribution/discrete/numberbased", "particledistribution/discrete/massbased",
        "planeforce", "print", "property/atom", "property/atom/timetracer",
        "property/atom/regiontracer/time", "property/atom/tracer",
        "property/atom/tracer/stream", "property/global", "custom_property/global",
        "property/atomtype", "property/atomtypepair", "region/variable", "rigid",
        "transportequation/scalar", "setforce", "sph/density/continuity", "sph/density/corr",
        "sph/density/summation", "sph/pressure", "spring", "spring/rg", "spring/self",
        "store/force", "store/state", "particletemplate/multiplespheres",
        "particletemplate/multisphere", "particletemplate/sphere", "viscous", "wall/gran",
        "wall/region", "wall/region/sph", "wall/sph",
    }),
    "compute": frozenset({
        "atom/molecule", "bond/local", "centro/atom", "cluster/atom", "cna/atom", "com",
        "com/molecule", "contact/atom", "contact/atom/gran", "coord/atom", "displace/atom",
        "erotate", "erotate/asphere", "erotate/multisphere", "erotate/sphere",
        "erotate/sphere/atom", "group/group", "gyration", "gyration/molecule",
        "inertia/molecule", "ke", "ke/atom", "ke/multisphere", "msd", "msd/molecule",
        "nparticles/tracer/region", "pair/gran/local", "wall/gran/local", "pe", "pe/atom",
        "pressure", "property/atom", "property/local", "property/molecule", "rdf", "reduce",
        "reduce/sph", "reduce/region", "rigid", "multisphere", "multisphere/single", "slice",
        "stress/atom", "temp",
    }),
    "region": frozenset({
        "block", "cone", "cylinder", "intersect", "mesh/tet", "plane", "prism", "sphere",
        "union", "wedge",
    }),
    # LIGGGHTS 3.8.0 has no ``dump atom`` (nor ``dcd``, ``xtc``, ``cfg``): "Invalid dump style".
    "dump": frozenset({
        "atom/vtk", "custom", "custom/vtk", "custom/vtm", "decomposition/vtk", "euler/vtk",
        "image", "local", "local/gran/vtk", "mesh/stl", "stl", "mesh/vtk", "mesh/gran/VTK",
        "mesh/vtm", "movie", "xyz",
    }),
}

_Validator = Callable[[Command, int], bool]


def refusal(cmd: Command, message: str) -> LiggghtsRefusal:
    """The error LIGGGHTS prints for ``cmd``, with the command's path, line and text.

    Parameters
    ----------
    cmd : Command
        The refused command.
    message : str
        LIGGGHTS' ``ERROR:`` text, verbatim (without its ``(file.cpp:line)`` tail).
    """
    return LiggghtsRefusal(message, path=cmd.path, line=cmd.line, text=cmd.text)


def check_syntax(cmd: Command, dimension: int = 3) -> bool:
    """Judge a command by its words alone, as LIGGGHTS 3.8.0 would.

    Parameters
    ----------
    cmd : Command
        One command, variables substituted.
    dimension : int
        The ``dimension`` in force (2 or 3); a few commands take other words in 2d.

    Returns
    -------
    bool
        True if every word was judged, so LIGGGHTS accepts the command's syntax for
        certain; False if the command or style exists but its arguments are not modelled.

    Raises
    ------
    LiggghtsRefusal
        Where LIGGGHTS stops on this command's words, with its message.
    """
    if cmd.name not in COMMANDS:
        raise refusal(cmd, f"Unknown command: {cmd.text}")
    handler = _HANDLERS[""].get(cmd.name)
    return handler(cmd, dimension) if handler else False


def seed_words(cmd: Command) -> list[tuple[int, str]]:
    """The random seeds a command defines, for LIGGGHTS' "all seeds different" rule.

    Returns
    -------
    list of (int, str)
        Each seed with the fix id (and style) that defines it; empty for other commands.
    """
    return []


# ---------------------------------------------------------------------- registry
#: Validators by kind ("" for command words, else a key of STYLES) and name.
_HANDLERS: dict[str, dict[str, _Validator]] = {"": {}, **{kind: {} for kind in STYLES}}


def _judges(kind: str, *names: str) -> Callable[[_Validator], _Validator]:
    """Register a validator for command words (``kind=""``) or styles of ``kind``."""
    def register(func: _Validator) -> _Validator:
        for name in names:
            _HANDLERS[kind][name] = func
        return func
    return register


def _styled(cmd: Command, dimension: int, kind: str, style: str, invalid: str) -> bool:
    """Refuse an unknown style with LIGGGHTS' ``invalid`` text, else run its validator."""
    if style not in STYLES[kind]:
        raise refusal(cmd, invalid)
    handler = _HANDLERS[kind].get(style)
    return handler(cmd, dimension) if handler else False


@_judges("", "fix")
def _fix(cmd: Command, dimension: int) -> bool:
    """``fix ID group style args`` (``Modify::add_fix``)."""
    if len(cmd.args) < 3:
        raise refusal(cmd, "Illegal fix command")
    style = cmd.args[2]
    if style.startswith("mesh/surface") and style not in STYLES["fix"]:
        style = "mesh/surface"  # add_fix falls back to mesh/surface for any such prefix
    return _styled(cmd, dimension, "fix", style, f'Invalid fix style: "{cmd.args[2]}"')


@_judges("", "compute")
def _compute(cmd: Command, dimension: int) -> bool:
    """``compute ID group style args`` (``Modify::add_compute``)."""
    if len(cmd.args) < 3:
        raise refusal(cmd, "Illegal compute command")
    return _styled(cmd, dimension, "compute", cmd.args[2], "Invalid compute style")


@_judges("", "pair_style")
def _pair_style(cmd: Command, dimension: int) -> bool:
    """``pair_style style args`` (``Force::new_pair``); ``none`` removes the pair style."""
    if not cmd.args:
        raise refusal(cmd, "Illegal pair_style command")
    if cmd.args[0] == "none":
        return True  # no settings are read for none
    return _styled(cmd, dimension, "pair", cmd.args[0], "Invalid pair style")


@_judges("", "atom_style")
def _atom_style(cmd: Command, dimension: int) -> bool:
    """``atom_style style args`` (``Atom::create_avec``)."""
    if not cmd.args:
        raise refusal(cmd, "Illegal atom_style command")
    return _styled(cmd, dimension, "atom", cmd.args[0], "Invalid atom style")


@_judges("", "region")
def _region(cmd: Command, dimension: int) -> bool:
    """``region ID style args`` or ``region ID delete`` (``Domain::add_region``)."""
    if len(cmd.args) < 2:
        raise refusal(cmd, "Illegal region command")
    if cmd.args[1] == "delete":
        if len(cmd.args) != 2:
            raise refusal(cmd, "Illegal region command")
        return True
    return _styled(cmd, dimension, "region", cmd.args[1], "Invalid region style")


@_judges("", "dump")
def _dump(cmd: Command, dimension: int) -> bool:
    """``dump ID group style N file args`` (``Output::add_dump``)."""
    if len(cmd.args) < 5:
        raise refusal(cmd, "Illegal dump command")
    if _int(cmd, cmd.args[3]) <= 0:
        raise refusal(cmd, "Invalid dump frequency")
    return _styled(cmd, dimension, "dump", cmd.args[2], "Invalid dump style")


# ---------------------------------------------------------------------- numbers
_LEADING_INT = re.compile(r"[ \t\n\v\f\r]*([+-]?\d+)")


def _c_atoi(word: str) -> int:
    """C's ``atoi`` on glibc: ``strtol`` (saturating at 64 bits) cast to a 32-bit int."""
    match = _LEADING_INT.match(word)
    value = max(min(int(match.group(1)), 2**63 - 1), -(2**63)) if match else 0
    return (value + 2**31) % 2**32 - 2**31


def _int(cmd: Command, word: str) -> int:
    """``force->inumeric``: only digits and signs (a trailing CR is dropped), then atoi."""
    if any(c not in "0123456789+-" for c in word.removesuffix("\r")):
        raise refusal(cmd, "Expected integer parameter in input script or data file")
    return _c_atoi(word)


def _float(cmd: Command, word: str) -> float:
    """``force->numeric``: only digits, signs, ``.``, ``e``, ``E``, then atof."""
    try:
        return liggghts_float(word.removesuffix("\r"))
    except ValueError as exc:
        raise refusal(cmd, str(exc)) from None
