"""The commands and styles of LIGGGHTS 3.8.0, and what each refuses on its words alone.

``epsd3 check`` and ``epsd3 run`` share this catalogue so that check never says "accept"
for a command LIGGGHTS refuses. Facts come from LIGGGHTS-PUBLIC 3.8.0 (``Input::
execute_command`` and the ``*Style(...)`` registrations) and from the Debian ``liggghts``
3.8.0 binary (``liggghts -h``), which is what users run and so wins where the two differ.
The source read is the ``3.8.0`` release tag of LIGGGHTS-PUBLIC, which the binary matches
(the repository's later commits change some parsers, e.g. the ``create_atoms random`` seed).

:func:`check_syntax` judges one command without any state (no IDs, no box, no atom
types): the command word, the style word, argument counts, keyword names and LIGGGHTS'
strict number parsing (``force->numeric`` / ``force->inumeric``). It raises
:class:`~epsd3.errors.LiggghtsRefusal` with LIGGGHTS' own message, returns True when
every word was judged, and False for a real command or style whose arguments are not
modelled here.
"""

from __future__ import annotations

import re
import string
from collections.abc import Callable
from typing import NamedTuple

from epsd3.errors import LiggghtsRefusal, ParseError
from epsd3.lexer import Command, liggghts_float
from epsd3.liggghts.cnumber import atoi
from epsd3.liggghts.deck import (
    SUBMODEL_SETTINGS,
    ContactModel,
    parse_contact_model,
    parse_pair_style,
    parse_wall_gran,
)

__all__ = [
    "COMMANDS",
    "STATE",
    "STYLES",
    "check_syntax",
    "refusal",
    "seed_words",
]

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

#: Styles compiled into the Debian binary (``liggghts -h``). The 3.8.0 source also registers
#: fix couple/pascal, nve/superquadric, particletemplate/superquadric and poems, compute
#: erotate/superquadric and voronoi/atom, and atom styles bond, granular_superquadric and
#: superquadric (packages the Debian build leaves out); the binary refuses all of them
#: ("Invalid ... style"). The upper-case internal fixes (MINIMIZE, READ_RESTART, RESPA,
#: STORE) are compiled in but not listed by ``-h``; the binary creates them when asked.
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

class _World(NamedTuple):
    """What a few validators need beyond the words: the dimension and the atom style."""

    dimension: int
    atom_style: str | None


_Validator = Callable[[Command, _World], bool]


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


#: What :func:`check_syntax` returns when every word was judged but some name state (the
#: IDs of computes, the columns of a dump...) that the dry run of ``epsd3 check`` follows.
STATE = "state"


def check_syntax(cmd: Command, dimension: int = 3, *,
                 atom_style: str | None = None) -> bool | str:
    """Judge a command by its words alone, as LIGGGHTS 3.8.0 would.

    Parameters
    ----------
    cmd : Command
        One command, variables substituted.
    dimension : int
        The ``dimension`` in force (2 or 3); a few commands take other words in 2d.
    atom_style : str, optional
        The ``atom_style`` in force, when known: with ``granular`` or ``sphere`` the
        per-atom columns of those styles (radius, diameter, density, omega, torque) are
        judged in ``dump custom`` and ``compute property/atom`` instead of giving False.

    Returns
    -------
    bool or str
        True if every word was judged, so LIGGGHTS accepts the command's syntax for
        certain; :data:`STATE` if every word was judged but some name state that the dry
        run follows (compute IDs and kinds, a dump's columns); False if the command or style
        exists but its arguments are not modelled.

    Raises
    ------
    LiggghtsRefusal
        Where LIGGGHTS stops on this command's words, with its message.
    """
    if cmd.name not in COMMANDS:
        raise refusal(cmd, f"Unknown command: {cmd.text}")
    handler = _HANDLERS[""].get(cmd.name)
    return handler(cmd, _World(dimension, atom_style)) if handler else False


def seed_words(cmd: Command) -> list[tuple[int, str]]:
    """The random seeds a command defines, for LIGGGHTS' "all seeds different" rule.

    Returns
    -------
    list of (int, str)
        Each seed (as LIGGGHTS reads it, atoi) with the id of the fix that defines it: the
        seed of ``fix insert/*`` (after ``seed``), of ``particletemplate/*`` and of
        ``particledistribution/discrete*``. Empty for other commands and for fixes too short
        to have one. LIGGGHTS requires these to be different for one insertion fix, its
        distribution and that distribution's templates.
    """
    if cmd.name != "fix" or len(cmd.args) < 4:
        return []
    style = cmd.args[2]
    if style.startswith(("particletemplate/", "particledistribution/discrete")):
        return [(atoi(cmd.args[3]), cmd.args[0])]
    if style.startswith("insert/") and len(cmd.args) > 4 and cmd.args[3] == "seed":
        return [(atoi(cmd.args[4]), cmd.args[0])]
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


#: What ``Fix::Fix`` and ``Compute::Compute`` allow in an ID: C's ``isalnum`` (ASCII) and ``_``.
_ID_CHARACTERS = frozenset(string.ascii_letters + string.digits + "_")


def _styled(cmd: Command, world: _World, kind: str, style: str, invalid: str,
            named: str | None = None) -> bool:
    """Refuse an unknown style with LIGGGHTS' ``invalid`` text, else run its validator.

    ``named`` (``"Fix"``, ``"Compute"``): the first word is an ID that the base class
    constructor checks before the style reads its arguments.
    """
    if style not in STYLES[kind]:
        raise refusal(cmd, invalid)
    if named is not None and not all(c in _ID_CHARACTERS for c in cmd.args[0]):
        raise refusal(cmd, f"{named} ID must be alphanumeric or underscore characters")
    handler = _HANDLERS[kind].get(style)
    return handler(cmd, world) if handler else False


@_judges("", "fix")
def _fix(cmd: Command, world: _World) -> bool:
    """``fix ID group style args`` (``Modify::add_fix``)."""
    if len(cmd.args) < 3:
        raise refusal(cmd, "Illegal fix command")
    style = cmd.args[2]
    if style.startswith("mesh/surface") and style not in STYLES["fix"]:
        style = "mesh/surface"  # add_fix falls back to mesh/surface for any such prefix
    return _styled(cmd, world, "fix", style, f'Invalid fix style: "{cmd.args[2]}"', "Fix")


@_judges("", "compute")
def _compute(cmd: Command, world: _World) -> bool:
    """``compute ID group style args`` (``Modify::add_compute``)."""
    if len(cmd.args) < 3:
        raise refusal(cmd, "Illegal compute command")
    return _styled(cmd, world, "compute", cmd.args[2], "Invalid compute style", "Compute")


@_judges("", "pair_style")
def _pair_style(cmd: Command, world: _World) -> bool:
    """``pair_style style args`` (``Force::new_pair``); ``none`` removes the pair style."""
    if not cmd.args:
        raise refusal(cmd, "Illegal pair_style command")
    if cmd.args[0] == "none":
        return True  # no settings are read for none
    return _styled(cmd, world, "pair", cmd.args[0], "Invalid pair style")


@_judges("", "atom_style")
def _atom_style(cmd: Command, world: _World) -> bool:
    """``atom_style style args`` (``Atom::create_avec``); only hybrid takes further words."""
    if not cmd.args:
        raise refusal(cmd, "Illegal atom_style command")
    _styled(cmd, world, "atom", cmd.args[0], "Invalid atom style")
    if cmd.args[0] == "hybrid":
        return False
    if len(cmd.args) > 1:
        raise refusal(cmd, "Invalid atom_style command")
    return True


@_judges("", "region")
def _region(cmd: Command, world: _World) -> bool:
    """``region ID style args`` or ``region ID delete`` (``Domain::add_region``)."""
    if len(cmd.args) < 2:
        raise refusal(cmd, "Illegal region command")
    if cmd.args[1] == "delete":
        if len(cmd.args) != 2:
            raise refusal(cmd, "Illegal region command")
        return True
    return _styled(cmd, world, "region", cmd.args[1], "Invalid region style")


@_judges("", "dump")
def _dump(cmd: Command, world: _World) -> bool:
    """``dump ID group style N file args`` (``Output::add_dump``)."""
    if len(cmd.args) < 5:
        raise refusal(cmd, "Illegal dump command")
    if _int(cmd, cmd.args[3]) <= 0:
        raise refusal(cmd, "Invalid dump frequency")
    return _styled(cmd, world, "dump", cmd.args[2], "Invalid dump style")


# ---------------------------------------------------------------------- numbers
def _int(cmd: Command, word: str) -> int:
    """``force->inumeric``: only digits and signs (a trailing CR is dropped), then atoi."""
    if any(c not in "0123456789+-" for c in word.removesuffix("\r")):
        raise refusal(cmd, "Expected integer parameter in input script or data file")
    return atoi(word)


def _float(cmd: Command, word: str) -> float:
    """``force->numeric``: only digits, signs, ``.``, ``e``, ``E``, then atof."""
    try:
        return liggghts_float(word.removesuffix("\r"))
    except ValueError as exc:
        raise refusal(cmd, str(exc)) from None


# ---------------------------------------------------------------------- word rules
#: A rule for the words after a keyword: "f" (``numeric``), "i" (``inumeric``), "s" (any
#: word, or read with the lenient ``atof``/``atoi``), a set of allowed words, or a callable
#: ``(cmd, word) -> None`` that raises.
_Word = str | frozenset[str] | Callable[[Command, str], None]


def _word(cmd: Command, rule: _Word, word: str, illegal: str) -> None:
    """Judge one word by its rule; a word outside a set is refused with ``illegal``."""
    if rule == "f":
        _float(cmd, word)
    elif rule == "i":
        _int(cmd, word)
    elif isinstance(rule, frozenset):
        if word not in rule:
            raise refusal(cmd, illegal)
    elif callable(rule):
        rule(cmd, word)


def _exact(cmd: Command, rules: tuple[_Word, ...], illegal: str, first: int = 0) -> None:
    """``narg != N`` commands: exactly ``len(rules)`` words from ``first``, each judged."""
    words = cmd.args[first:]
    if len(words) != len(rules):
        raise refusal(cmd, illegal)
    for rule, word in zip(rules, words, strict=True):
        _word(cmd, rule, word, illegal)


def _options(cmd: Command, first: int, rules: dict[str, tuple[_Word, ...]], illegal: str) -> None:
    """The ``while (iarg < narg)`` keyword loop: each keyword takes its rule's words.

    A keyword missing from ``rules``, too few words after it (``iarg+n > narg``) or a word
    that fails its rule is refused with ``illegal``.
    """
    args = cmd.args
    i = first
    while i < len(args):
        rules_of = rules.get(args[i])
        if rules_of is None or i + 1 + len(rules_of) > len(args):
            raise refusal(cmd, illegal)
        for rule, word in zip(rules_of, args[i + 1:i + 1 + len(rules_of)], strict=True):
            _word(cmd, rule, word, illegal)
        i += 1 + len(rules_of)


_YES_NO = frozenset({"yes", "no"})
_ON_OFF = frozenset({"on", "off"})


def _at_least(cmd: Command, n: int, illegal: str) -> None:
    """``narg < n`` refusal."""
    if len(cmd.args) < n:
        raise refusal(cmd, illegal)


def _illegal(cmd: Command, at_least: int = 0) -> str:
    """LIGGGHTS' ``Illegal NAME command`` text of ``cmd``, once it has ``at_least`` words.

    ``NAME`` is the command word, or ``fix STYLE`` / ``compute STYLE`` for a fix or compute
    style's own validator. Fewer than ``at_least`` words (``narg < n``) are refused with it.
    """
    name = f"{cmd.name} {cmd.args[2]}" if cmd.name in ("fix", "compute") else cmd.name
    illegal = f"Illegal {name} command"
    _at_least(cmd, at_least, illegal)
    return illegal


# ---------------------------------------------------------------------- input control
@_judges("", "variable")
def _variable(cmd: Command, world: _World) -> bool:
    """``variable`` is judged by the script front end, which evaluates it."""
    return True


@_judges("", "clear", "quit")
def _no_args(cmd: Command, world: _World) -> bool:
    """``clear`` and ``quit`` take no words (``narg > 0`` is refused)."""
    _exact(cmd, (), f"Illegal {cmd.name} command")
    return True


@_judges("", "echo")
def _echo(cmd: Command, world: _World) -> bool:
    """``echo none|screen|log|both``."""
    _exact(cmd, (frozenset({"none", "screen", "log", "both"}),), "Illegal echo command")
    return True


@_judges("", "include", "label", "timestep", "uncompute", "undump", "unfix", "dielectric",
         "suffix")
def _one_word(cmd: Command, world: _World) -> bool:
    """Commands of exactly one word; ``timestep`` and ``dielectric`` read it with numeric."""
    rule = "f" if cmd.name in ("timestep", "dielectric") else "s"
    _exact(cmd, (rule,), f"Illegal {cmd.name} command")
    return True


@_judges("", "jump")
def _jump(cmd: Command, world: _World) -> bool:
    """``jump file|SELF [label]``."""
    if not 1 <= len(cmd.args) <= 2:
        raise refusal(cmd, "Illegal jump command")
    return True


@_judges("", "log", "thermo_log")
def _log(cmd: Command, world: _World) -> bool:
    """``log file [append]`` (``thermo_log`` alike)."""
    illegal = _illegal(cmd)
    if len(cmd.args) > 2 or (len(cmd.args) == 2 and cmd.args[1] != "append"):
        raise refusal(cmd, illegal)
    return bool(cmd.args)  # a bare ``log`` reads a missing word: not modelled


@_judges("", "next")
def _next(cmd: Command, world: _World) -> bool:
    """``next var ...``: at least one name; whether they exist is the front end's."""
    _at_least(cmd, 1, "Illegal next command")
    return True


@_judges("", "if")
def _if(cmd: Command, world: _World) -> bool:
    """``if test then ...``: only the count is judged here, the front end evaluates it."""
    _at_least(cmd, 3, "Illegal if command")
    return False


@_judges("", "partition")
def _partition(cmd: Command, world: _World) -> bool:
    """``partition yes|no I cmd ...`` in a run of one partition: I must cover partition 1."""
    _at_least(cmd, 3, "Illegal partition command")
    _word(cmd, _YES_NO, cmd.args[0], "Illegal partition command")
    _bounds(cmd, cmd.args[1], 1)
    return False  # the command it runs is not judged here


@_judges("", "print")
def _print(cmd: Command, world: _World) -> bool:
    """``print text [file|append f] [screen yes|no] [newline yes|no]``."""
    _at_least(cmd, 1, "Illegal print command")
    _options(cmd, 1, {"file": ("s",), "append": ("s",), "screen": (_YES_NO,),
                      "newline": (_YES_NO,)}, "Illegal print command")
    return True


_SHELL_COUNTS = {"cd": (2, 2), "mv": (3, 3), "mkdir": (2, None), "rm": (2, None),
                 "rmdir": (2, None), "putenv": (2, None)}


@_judges("", "shell")
def _shell(cmd: Command, world: _World) -> bool:
    """``shell cd|mkdir|mv|rm|rmdir|putenv ...`` or any command line."""
    _at_least(cmd, 1, "Illegal shell command")
    low, high = _SHELL_COUNTS.get(cmd.args[0], (1, None))
    if len(cmd.args) < low or (high is not None and len(cmd.args) > high):
        raise refusal(cmd, f"Illegal shell {cmd.args[0]} command")
    return True


def _bounds(cmd: Command, word: str, nmax: int, nmin: int = 1) -> tuple[int, int]:
    """``Force::bounds``: ``*``, ``i``, ``i*``, ``*j``, ``i*j`` read with atoi, within range."""
    head, star, tail = word.partition("*")
    if not star:
        low = high = atoi(word)
    else:
        low = atoi(head) if head else nmin
        high = atoi(tail) if tail else nmax
    if low < nmin or high > nmax:
        raise refusal(cmd, "Numeric index is out of bounds")
    return low, high


# ---------------------------------------------------------------------- settings
_UNITS = frozenset({"lj", "real", "metal", "si", "cgs", "electron", "micro", "nano"})


@_judges("", "units")
def _units(cmd: Command, world: _World) -> bool:
    """``units style`` (``Update::set_units``)."""
    _exact(cmd, (_UNITS,), "Illegal units command")
    return True


@_judges("", "dimension")
def _dimension(cmd: Command, world: _World) -> bool:
    """``dimension 2|3`` read with inumeric."""
    _exact(cmd, ("i",), "Illegal dimension command")
    if _int(cmd, cmd.args[0]) not in (2, 3):
        raise refusal(cmd, "Illegal dimension command")
    return True


@_judges("", "newton")
def _newton(cmd: Command, world: _World) -> bool:
    """``newton on|off [on|off]``."""
    if len(cmd.args) not in (1, 2):
        raise refusal(cmd, "Illegal newton command")
    for word in cmd.args:
        _word(cmd, _ON_OFF, word, "Illegal newton command")
    return True


@_judges("", "modify_timing")
def _modify_timing(cmd: Command, world: _World) -> bool:
    """``modify_timing on|off|verbose``."""
    _exact(cmd, (frozenset({"on", "off", "verbose"}),), "Illegal modify_timing command")
    return True


@_judges("", "soft_particles", "hard_particles", "write_restart_on_signal")
def _yes_no(cmd: Command, world: _World) -> bool:
    """``soft_particles yes|no`` and its siblings, with their own message."""
    _exact(cmd, (_YES_NO,), f"{cmd.name} expects 'yes' or 'no'")
    return True


@_judges("", "reset_timestep")
def _reset_timestep(cmd: Command, world: _World) -> bool:
    """``reset_timestep N``, N read with atoll and >= 0."""
    _exact(cmd, ("s",), "Illegal reset_timestep command")
    match = _LEADING_INT.match(cmd.args[0])
    if match and int(match.group(1)) < 0:
        raise refusal(cmd, "Timestep must be >= 0")
    return True


@_judges("", "boundary")
def _boundary(cmd: Command, world: _World) -> bool:
    """``boundary x y z``: one or two of p f s m per dimension, p only with p."""
    if len(cmd.args) != 3:
        raise refusal(cmd, "Illegal boundary command")
    for word in cmd.args:
        sides = (word[:1], word[:1] if len(word) == 1 else word[1:2])
        if any(side not in ("p", "f", "s", "m") for side in sides):
            raise refusal(cmd, "Illegal boundary command")
        if (sides[0] == "p") != (sides[1] == "p"):
            raise refusal(cmd, "Both sides of boundary must be periodic")
    return True


@_judges("", "communicate")
def _communicate(cmd: Command, world: _World) -> bool:
    """``communicate single|multi [group g] [cutoff d] [vel yes|no]``."""
    illegal = _illegal(cmd, 1)
    _word(cmd, frozenset({"single", "multi"}), cmd.args[0], illegal)
    _options(cmd, 1, {"group": ("s",), "cutoff": (_nonnegative_cutoff,), "vel": (_YES_NO,)},
             illegal)
    # the group must exist and be atom_modify's first group: state, the checker's
    return "group" not in cmd.args[1::2]


def _nonnegative_cutoff(cmd: Command, word: str) -> None:
    """``communicate cutoff`` value: numeric and >= 0."""
    if _float(cmd, word) < 0.0:
        raise refusal(cmd, "Invalid cutoff in communicate command")


_PROC_MAPS = frozenset({"cart", "cart/reorder", "xyz", "xzy", "yxz", "yzx", "zxy", "zyx"})


@_judges("", "processors")
def _processors(cmd: Command, world: _World) -> bool:
    """``processors Px Py Pz [keywords]`` in a serial run (one MPI rank, one partition)."""
    illegal = _illegal(cmd, 3)
    grid = [0 if w == "*" else _int(cmd, w) for w in cmd.args[:3]]
    if min(grid) < 0:
        raise refusal(cmd, illegal)
    if grid[0] * grid[1] * grid[2] not in (0, 1):
        raise refusal(cmd, "Specified processors != physical processors")
    args = cmd.args
    i = 3
    while i < len(args):
        key = args[i]
        if key == "grid":
            _at_least(cmd, i + 2, illegal)
            level = args[i + 1]
            if level == "twolevel":
                _at_least(cmd, i + 6, illegal)
                cores = _int(cmd, args[i + 2])
                grid = [0 if w == "*" else _int(cmd, w) for w in args[i + 3:i + 6]]
                if cores <= 0 or min(grid) < 0:
                    raise refusal(cmd, illegal)
                i += 4
            elif level not in ("onelevel", "numa"):
                raise refusal(cmd, illegal)  # grid custom is refused by a typo in 3.8.0
            i += 2
        elif key == "map":
            _at_least(cmd, i + 2, illegal)
            _word(cmd, _PROC_MAPS, args[i + 1], illegal)
            i += 2
        elif key == "part":
            _at_least(cmd, i + 4, illegal)
            raise refusal(cmd, "Cannot use processors part command without using partitions")
        elif key == "file":
            _at_least(cmd, i + 2, illegal)
            i += 2
        else:
            raise refusal(cmd, illegal)
    return True


@_judges("", "atom_modify")
def _atom_modify(cmd: Command, world: _World) -> bool:
    """``atom_modify map array|hash | first group | sort N binsize``."""
    illegal = _illegal(cmd, 1)
    args = cmd.args
    i, first = 0, False
    while i < len(args):
        key = args[i]
        if key in ("map", "first"):
            _at_least(cmd, i + 2, illegal)
            if key == "map":
                _word(cmd, frozenset({"array", "hash"}), args[i + 1], illegal)
            else:
                first = args[i + 1] != "all"
            i += 2
        elif key == "sort":
            _at_least(cmd, i + 3, illegal)
            if _int(cmd, args[i + 1]) < 0 or _float(cmd, args[i + 2]) < 0.0:
                raise refusal(cmd, illegal)
            if first:
                raise refusal(cmd, "Atom_modify sort and first options cannot be used together")
            i += 3
        else:
            raise refusal(cmd, illegal)
    return True


@_judges("", "neighbor")
def _neighbor(cmd: Command, world: _World) -> bool:
    """``neighbor skin nsq|bin|multi``, skin >= 0."""
    illegal = _illegal(cmd)
    _exact(cmd, ("f", frozenset({"nsq", "bin", "multi"})), illegal)
    if _float(cmd, cmd.args[0]) < 0.0:
        raise refusal(cmd, illegal)
    return True


def _positive_int(cmd: Command, word: str, illegal: str, low: int = 1) -> int:
    """An inumeric word that must be >= ``low``."""
    value = _int(cmd, word)
    if value < low:
        raise refusal(cmd, illegal)
    return value


@_judges("", "neigh_modify")
def _neigh_modify(cmd: Command, world: _World) -> bool:
    """``neigh_modify`` keywords (``Neighbor::modify_params``)."""
    illegal = _illegal(cmd)
    args = cmd.args
    stateless = True
    i = 0
    while i < len(args):
        key = args[i]
        if key == "cluster":
            raise refusal(cmd, "neigh_modify cluster is deprecated")
        _at_least(cmd, i + 2, illegal)
        value = args[i + 1]
        if key == "every":
            _positive_int(cmd, value, illegal)
        elif key == "delay":
            _positive_int(cmd, value, illegal, 0)
        elif key == "contact_distance_factor" and _c_atof(value) < 1.0:
            raise refusal(cmd, "Illegal neigh_modify command. Please set "
                               "contact_distance_factor value >=1")
        elif key in ("check", "once"):
            _word(cmd, _YES_NO, value, illegal)
        elif key in ("page", "one"):
            _int(cmd, value)
        elif key == "binsize":
            _float(cmd, value)
        elif key == "include":
            stateless = False  # the group and atom_modify first: state
        elif key == "exclude":
            width = {"type": 4, "group": 4, "molecule": 3, "none": 2}.get(value)
            if width is None:
                raise refusal(cmd, illegal)
            _at_least(cmd, i + width, illegal)
            if value == "type":
                _int(cmd, args[i + 2])
                _int(cmd, args[i + 3])
            stateless &= value in ("type", "none")
            i += width - 2
        elif key != "contact_distance_factor":
            raise refusal(cmd, illegal)
        i += 2
    return stateless


_MAX_STEPS = 2**31 - 1  # MAXSMALLINT


@_judges("", "run")
def _run(cmd: Command, world: _World) -> bool:
    """``run N [upto] [start N] [stop N] [pre yes|no] [post yes|no] [every M cmds]``.

    N, start and stop are read with atoll (any word; ``1e5`` is 1). ``upto``, ``start`` and
    ``stop`` are judged against the current step, which is state: False when present.
    """
    illegal = _illegal(cmd, 1)
    args = cmd.args
    upto = False
    bounds: list[int] = []
    i = 1
    while i < len(args):
        key = args[i]
        if key == "upto":
            upto, i = True, i + 1
        elif key in ("start", "stop", "pre", "post"):
            _at_least(cmd, i + 2, illegal)
            if key in ("pre", "post"):
                _word(cmd, _YES_NO, args[i + 1], illegal)
            else:
                bounds.append(_atoll(args[i + 1]))
            i += 2
        elif key == "every":
            _at_least(cmd, i + 3, illegal)
            _positive_int(cmd, args[i + 1], illegal)
            return False  # the commands it runs are not judged here
        else:
            raise refusal(cmd, illegal)
    if not upto and not 0 <= _atoll(args[0]) <= _MAX_STEPS:
        raise refusal(cmd, "Invalid run command N value")
    if any(b < 0 for b in bounds):
        raise refusal(cmd, "Invalid run command start/stop value")
    return not upto and not bounds


_LEADING_INT = re.compile(r"[ \t\n\v\f\r]*([+-]?[0-9]+)")


def _atoll(word: str) -> int:
    """C's ``atoll`` (``ATOBIGINT``): the leading integer, saturated at 64 bits."""
    match = _LEADING_INT.match(word)
    return max(min(int(match.group(1)), 2**63 - 1), -(2**63)) if match else 0


_LEADING_FLOAT = re.compile(
    r"[ \t\n\v\f\r]*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|[+-]?(?:inf|nan))",
    re.IGNORECASE | re.ASCII)


def _c_atof(word: str) -> float:
    """C's ``atof``: the leading number, 0.0 if there is none (hexadecimal not read)."""
    match = _LEADING_FLOAT.match(word)
    return float(match.group(1)) if match else 0.0


# ---------------------------------------------------------------------- seeds
_INT_MAX = 2**31 - 1
_SEED_RULE = ("Random number generation: It is required that the random seed value is > 10000 "
              "and a prime number.")


def _is_prime(value: int) -> bool:
    """Trial division, as ``MathExtraLiggghts::isPrime`` (values below 2**31)."""
    if value < 4:
        return value >= 2
    if value % 2 == 0 or value % 3 == 0:
        return False
    test = 5
    while test * test <= value:
        if value % test == 0 or value % (test + 2) == 0:
            return False
        test += 6
    return True


def _seed(cmd: Command, word: str) -> int:
    """A random seed as ``Random::Random`` reads it: an int, > 10000 and prime.

    Raises
    ------
    LiggghtsRefusal
        "Seed N is larger than INT_MAX" or LIGGGHTS' prime rule (its first line, then the
        seed used).
    """
    wide = _atoll(word)
    seed = atoi(word)
    if seed != wide:
        raise refusal(cmd, f"Seed {wide} is larger than INT_MAX ({_INT_MAX})")
    if seed < 10000 or not _is_prime(seed):
        raise refusal(cmd, f"{_SEED_RULE} The random seed used was {seed}")
    return seed


# ---------------------------------------------------------------------- regions
def _region_options(cmd: Command, first: int) -> None:
    """``Region::options`` from word ``first`` (``units``, ``side``, ``move``, ``rotate``,
    ``seed``, ``volume_limit``); the variables of move and rotate must exist (state)."""
    illegal = _illegal(cmd)
    args = cmd.args
    if first > len(args):
        raise refusal(cmd, illegal)  # options() is called with a negative count
    i = first
    rotation: list[float] = []
    while i < len(args):
        key = args[i]
        if key in ("units", "side", "seed", "volume_limit"):
            _at_least(cmd, i + 2, illegal)
            if key == "units":
                _word(cmd, frozenset({"box", "lattice"}), args[i + 1], illegal)
            elif key == "side":
                _word(cmd, frozenset({"in", "out"}), args[i + 1], illegal)
            elif key == "seed":
                _seed(cmd, args[i + 1])
            else:
                _float(cmd, args[i + 1])
            i += 2
        elif key == "move":
            _at_least(cmd, i + 4, illegal)
            if any(w != "NULL" and not w.startswith("v_") for w in args[i + 1:i + 4]):
                raise refusal(cmd, illegal)
            i += 4
        elif key == "rotate":
            _at_least(cmd, i + 8, illegal)
            if not args[i + 1].startswith("v_"):
                raise refusal(cmd, illegal)
            rotation = [_float(cmd, w) for w in args[i + 2:i + 8]]
            i += 8
        else:
            raise refusal(cmd, illegal)
    if rotation and _norm2(rotation[3:]) == 0.0:
        raise refusal(cmd, "Region cannot have 0 length rotation vector")


_BIG = 1.0e20


def _norm2(vector: list[float]) -> float:
    """Squared length in double precision (so 1e-200 components count as zero, as in C)."""
    return vector[0] * vector[0] + vector[1] * vector[1] + vector[2] * vector[2]


def _bound(cmd: Command, word: str, side: int) -> float | None:
    """A region bound: a number, ``INF`` (-BIG or BIG), or None for ``EDGE`` (the box's)."""
    if word == "INF":
        return _BIG * side
    if word == "EDGE":
        return None
    return _float(cmd, word)


def _ordered(pairs: list[tuple[float | None, float | None]], strict: bool) -> bool | None:
    """Whether every (lo, hi) is ordered; None when an EDGE against a number decides."""
    known = True
    for lo, hi in pairs:
        if lo is None or hi is None:
            known &= lo is None and hi is None
        elif lo > hi or (strict and lo == hi):
            return False
    return True if known else None


@_judges("region", "block", "prism")
def _region_box(cmd: Command, world: _World) -> bool:
    """``region ID block xlo xhi ylo yhi zlo zhi`` and ``prism ... xy xz yz``."""
    prism = cmd.args[1] == "prism"
    _region_options(cmd, 11 if prism else 8)
    bounds = [_bound(cmd, w, -1 if k % 2 == 0 else 1) for k, w in enumerate(cmd.args[2:8])]
    pairs = list(zip(bounds[0::2], bounds[1::2], strict=True))
    ordered = _ordered(pairs, strict=prism)
    if prism:
        tilts = [_float(cmd, w) for w in cmd.args[8:11]]
        # a tilt along a dimension that is INF on both sides is refused
        infinite = [lo == -_BIG and hi == _BIG for lo, hi in pairs]
        uses = ((0, 1), (0, 2), (1, 2))
        if ordered is False or any(t != 0.0 and (infinite[a] or infinite[b])
                                   for t, (a, b) in zip(tilts, uses, strict=True)):
            raise refusal(cmd, "Illegal region prism command")
    elif ordered is False:
        raise refusal(cmd, "Illegal region block command")
    return ordered is True


@_judges("region", "cylinder")
def _region_cylinder(cmd: Command, world: _World) -> bool:
    """``region ID cylinder x|y|z c1 c2 radius lo hi``; radius > 0 (or a variable)."""
    _region_options(cmd, 8)
    args = cmd.args
    if args[2] not in ("x", "y", "z"):
        raise refusal(cmd, "Illegal region cylinder command")
    _float(cmd, args[3])
    _float(cmd, args[4])
    radius = None if args[5].startswith("v_") else _float(cmd, args[5])
    _bound(cmd, args[6], -1)
    _bound(cmd, args[7], 1)
    if radius is not None and radius <= 0.0:
        raise refusal(cmd, "Illegal region cylinder command")
    return radius is not None  # a variable radius is judged when it is evaluated


@_judges("region", "sphere")
def _region_sphere(cmd: Command, world: _World) -> bool:
    """``region ID sphere x y z radius``; radius >= 0 (or a variable)."""
    _region_options(cmd, 6)
    for word in cmd.args[2:5]:
        _float(cmd, word)
    if cmd.args[5].startswith("v_"):
        return False  # judged when the variable is evaluated
    if _float(cmd, cmd.args[5]) < 0.0:
        raise refusal(cmd, "Illegal region sphere command")
    return True


@_judges("region", "plane")
def _region_plane(cmd: Command, world: _World) -> bool:
    """``region ID plane px py pz nx ny nz``; the normal must not be zero."""
    _region_options(cmd, 8)
    values = [_float(cmd, w) for w in cmd.args[2:8]]
    if _norm2(values[3:]) == 0.0:
        raise refusal(cmd, "Illegal region plane command")
    return True


# ---------------------------------------------------------------------- box and atoms
@_judges("", "create_box")
def _create_box(cmd: Command, world: _World) -> bool:
    """``create_box N region``: N with inumeric; words after the region are ignored except
    ``bonds``, which moved to ``atom_style bond/gran``."""
    _at_least(cmd, 1, "Illegal create_box command")
    _int(cmd, cmd.args[0])
    if len(cmd.args) > 2 and cmd.args[2] == "bonds":
        raise refusal(cmd, "Illegal create_box command, 'bonds' keyword moved to atom_style "
                           "bond/gran command")
    return True


_LATTICES_2D = frozenset({"sq", "sq2", "hex"})
_LATTICES_3D = frozenset({"sc", "bcc", "fcc", "hcp", "diamond"})


def _unit_fractions(cmd: Command, words: tuple[str, ...], illegal: str) -> list[float]:
    """Three numeric words in [0, 1)."""
    values = [_float(cmd, w) for w in words]
    if any(not 0.0 <= v < 1.0 for v in values):
        raise refusal(cmd, illegal)
    return values


def _cross(a: list[float], b: list[float]) -> list[float]:
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _dot(a: list[float], b: list[float]) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@_judges("", "lattice")
def _lattice(cmd: Command, world: _World) -> bool:
    """``lattice style scale [origin|orient|spacing|a1|a2|a3|basis ...]`` (``Lattice``)."""
    illegal = _illegal(cmd, 1)
    args = cmd.args
    style = args[0]
    if style not in _LATTICES_2D | _LATTICES_3D | {"none", "custom"}:
        raise refusal(cmd, illegal)
    if style == "none":
        _exact(cmd, ("f",), illegal, first=1)
        if _float(cmd, args[1]) <= 0.0:
            raise refusal(cmd, illegal)
        return True
    if style in (_LATTICES_3D if world.dimension == 2 else _LATTICES_2D):
        raise refusal(cmd, "Lattice style incompatible with simulation dimension")
    _at_least(cmd, 2, illegal)
    if _float(cmd, args[1]) <= 0.0:
        raise refusal(cmd, illegal)
    custom = style == "custom"
    nbasis = 0 if custom else 1
    origin = [0.0, 0.0, 0.0]
    orient = {"x": [1, 0, 0], "y": [0, 1, 0], "z": [0, 0, 1]}
    cell = {"a1": [1.0, 0.0, 0.0], "a2": [0.0, 1.0, 0.0], "a3": [0.0, 0.0, 1.0]}
    spacing: list[float] = []
    i = 2
    while i < len(args):
        key = args[i]
        width = 5 if key == "orient" else 4
        if key not in ("origin", "orient", "spacing", "a1", "a2", "a3", "basis"):
            raise refusal(cmd, illegal)
        _at_least(cmd, i + width, illegal)
        words = args[i + 1:i + width]
        if key in ("a1", "a2", "a3", "basis") and not custom:
            raise refusal(cmd, "Invalid option in lattice command for non-custom style")
        if key == "origin":
            origin = _unit_fractions(cmd, words, illegal)
        elif key == "orient":
            _word(cmd, frozenset(orient), words[0], illegal)
            orient[words[0]] = [_int(cmd, w) for w in words[1:]]
        elif key == "spacing":
            spacing = [_float(cmd, w) for w in words]
        elif key == "basis":
            _unit_fractions(cmd, words, illegal)
            nbasis += 1
        else:
            cell[key] = [_float(cmd, w) for w in words]
        i += width
    x, y, z = orient["x"], orient["y"], orient["z"]
    a1, a2, a3 = cell["a1"], cell["a2"], cell["a3"]
    if nbasis == 0:
        raise refusal(cmd, "No basis atoms in lattice")
    if _dot(x, y) or _dot(y, z) or _dot(x, z):
        raise refusal(cmd, "Lattice orient vectors are not orthogonal")
    if _dot(_cross(x, y), z) <= 0:
        raise refusal(cmd, "Lattice orient vectors are not right-handed")
    if any(_dot(v, v) == 0.0 for v in (_cross(a1, a2), _cross(a2, a3), _cross(a1, a3))):
        raise refusal(cmd, "Lattice primitive vectors are collinear")
    if world.dimension == 2 and (origin[2] != 0.0 or x[2] or y[2] or z[0] or z[1]
                           or a1[2] != 0.0 or a2[2] != 0.0 or a3[0] != 0.0 or a3[1] != 0.0):
        raise refusal(cmd, "Lattice settings are not compatible with 2d simulation")
    if spacing and min(spacing) <= 0.0:
        raise refusal(cmd, "Lattice spacings are invalid")
    return True


@_judges("", "create_atoms")
def _create_atoms(cmd: Command, world: _World) -> bool:
    """``create_atoms type box|region ID|single x y z|random N seed region [keywords]``.

    The type's upper bound, the region, the lattice and the basis count are state.
    """
    illegal = _illegal(cmd, 2)
    args = cmd.args
    if _int(cmd, args[0]) <= 0:
        raise refusal(cmd, "Invalid atom type in create_atoms command")
    style = args[1]
    first = {"box": 2, "region": 3, "single": 5, "random": 5}.get(style)
    if first is None:
        raise refusal(cmd, illegal)
    _at_least(cmd, first, illegal)
    if style == "single":
        for word in args[2:5]:
            _float(cmd, word)
    random_count = _int(cmd, args[2]) if style == "random" else 0
    all_in = False
    i = first
    while i < len(args):
        key = args[i]
        if key == "basis":
            _at_least(cmd, i + 3, illegal)
            if _int(cmd, args[i + 1]) <= 0 or _int(cmd, args[i + 2]) <= 0:
                raise refusal(cmd, "Invalid basis setting in create_atoms command")
            i += 3
            continue
        if key not in ("remap", "all_in", "units"):
            raise refusal(cmd, illegal)
        _at_least(cmd, i + 2, illegal)
        if key == "remap":
            _word(cmd, _YES_NO, args[i + 1], illegal)
        elif key == "units":
            _word(cmd, frozenset({"box", "lattice"}), args[i + 1], illegal)
        else:
            all_in = True
            if _float(cmd, args[i + 1]) <= 0.0:
                raise refusal(cmd, "Illegal create_atoms command, 'all_in' > 0 required")
        i += 2
    if random_count < 0:
        raise refusal(cmd, illegal)
    if all_in and style != "region":
        raise refusal(cmd, "Illegal create_atoms command, 'all_in' can only be used together "
                           "with region")
    if style == "random":
        _seed(cmd, args[2])  # the 3.8.0 release seeds with the count word, not the seed word
    return True


@_judges("", "read_data")
def _read_data(cmd: Command, world: _World) -> bool:
    """``read_data file [add] [fix ID header section]...``; the file is read elsewhere."""
    illegal = _illegal(cmd, 1)
    args = cmd.args
    i = 1
    while i < len(args):
        if args[i] == "fix":
            _at_least(cmd, i + 4, illegal)
            i += 4
        elif args[i] == "add":
            i += 1
        else:
            raise refusal(cmd, illegal)
    return True


# ---------------------------------------------------------------------- dumps
#: ``dump custom`` columns any atom style has.
_DUMP_ALWAYS = frozenset({
    "id", "type", "element", "mass", "x", "y", "z", "xs", "ys", "zs", "xu", "yu", "zu", "xsu",
    "ysu", "zsu", "ix", "iy", "iz", "vx", "vy", "vz", "fx", "fy", "fz",
})
#: Columns that need an atom property (refused as "Dumping an atom property/quantity that
#: isn't allocated" by atom styles without it): which style is in force is state.
_DUMP_ALLOCATED = frozenset({
    "mol", "id_multisphere", "q", "density", "p", "rho", "mu", "mux", "muy", "muz", "radius",
    "diameter", "omegax", "omegay", "omegaz", "angmomx", "angmomy", "angmomz", "tqx", "tqy",
    "tqz", "spin", "eradius", "ervel", "erforce", "shapex", "shapey", "shapez", "roundness1",
    "roundness2", "blockiness1", "blockiness2", "inertiax", "inertiay", "inertiaz", "quat1",
    "quat2", "quat3", "quat4",
})


#: Per-atom properties of atom styles granular and sphere (``AtomVecSphere``).
_SPHERE_COLUMNS = frozenset({"radius", "diameter", "density", "omegax", "omegay", "omegaz",
                             "tqx", "tqy", "tqz"})


def _allocated(world: _World) -> frozenset[str]:
    """The per-style columns known to exist under the atom style in force."""
    return _SPHERE_COLUMNS if world.atom_style in ("granular", "sphere") else frozenset()


@_judges("dump", "custom")
def _dump_custom(cmd: Command, world: _World) -> bool:
    """``dump ID group custom N file columns``: every column a known attribute.

    ``c_``/``f_``/``v_`` columns depend on what they name, per-style properties on the atom
    style (judged for granular and sphere): False where not known.
    """
    columns = cmd.args[5:]
    if not columns:
        raise refusal(cmd, "No dump custom arguments specified")
    known = _DUMP_ALWAYS | _DUMP_ALLOCATED
    if any(c not in known and not c.startswith(("c_", "f_", "v_")) for c in columns):
        raise refusal(cmd, "Invalid attribute in dump custom command")
    plain = [c for c in columns if not c.startswith(("c_", "v_"))]
    if not all(c in _DUMP_ALWAYS | _allocated(world) for c in plain):
        return False
    return STATE if len(plain) < len(columns) else True


@_judges("dump", "local")
def _dump_local(cmd: Command, world: _World) -> bool:
    """``dump ID group local N file index|c_ID|f_ID ...``; the computes are state (STATE)."""
    columns = cmd.args[5:]
    if not columns:
        raise refusal(cmd, "No dump local arguments specified")
    if any(c != "index" and not c.startswith(("c_", "f_")) for c in columns):
        raise refusal(cmd, "Invalid attribute in dump local command")
    if all(c == "index" for c in columns):
        raise refusal(cmd, "Dump local attributes contain no compute or fix")
    return False if any(c.startswith("f_") for c in columns) else STATE


@_judges("dump", "custom/vtk")
def _dump_custom_vtk(cmd: Command, world: _World) -> bool:
    """``dump ID group custom/vtk N file columns``: at least one column (not judged)."""
    if len(cmd.args) == 5:
        raise refusal(cmd, "No dump custom/vtk arguments specified")
    return False


@_judges("dump", "mesh/stl")
def _dump_mesh_stl(cmd: Command, world: _World) -> bool:
    """``dump ID group mesh/stl N file [binary*] [region ID] [all|local|ghost] [mesh IDs]``.

    Any other word must name a ``fix mesh/surface`` or a ``region mesh/tet``: state.
    """
    args = cmd.args
    i = 5
    while i < len(args):
        if args[i] == "region":
            if len(args) < i + 2:
                raise refusal(cmd, "Illegal dump mesh/stl command, not enough arguments")
            i += 2
        else:
            i += 1
    return True


# ---------------------------------------------------------------------- pair
def _bare(exc: ParseError, cmd: Command) -> str:
    """The message of a ParseError made by ``cmd.error``, without its place and text."""
    text = str(exc)
    where = f"{cmd.path or '<string>'}:{cmd.line}: "
    shown = f"\n    {cmd.text.strip()}" if cmd.text else ""
    return text.removeprefix(where).removesuffix(shown)


@_judges("pair", "gran")
def _pair_gran(cmd: Command, world: _World) -> bool:
    """``pair_style gran model ... [settings]``, judged by :func:`parse_pair_style`.

    True only when every sub-model's on/off settings are tabulated there (otherwise that
    parser accepts any ``keyword on|off`` pair unchecked, and its refusals of such settings
    may not be LIGGGHTS': False).
    """
    try:
        model = parse_pair_style(cmd)
    except ParseError as exc:
        message = _bare(exc, cmd)
        try:
            chosen, _ = parse_contact_model(cmd, cmd.args[1:])
        except ParseError:
            raise refusal(cmd, message) from None
        if not _tabulated(chosen):
            return False
        # a keyword without its value: LIGGGHTS reads the empty word after it
        message = message.replace("missing value 'on' or 'off'",
                                  "unknown option or wrong keyword order: ''")
        raise refusal(cmd, message) from None
    return _tabulated(model)


def _tabulated(model: ContactModel) -> bool:
    """Every sub-model's settings are known to :func:`parse_pair_style`."""
    return all(sub in SUBMODEL_SETTINGS for sub in model.submodels)


def _type_word(cmd: Command, word: str) -> None:
    """A type range of ``Force::bounds``; a lower end below 1 is refused (the upper is state)."""
    head, star, tail = word.partition("*")
    low = (atoi(head) if head else 1) if star else atoi(word)
    if low < 1:
        raise refusal(cmd, "Numeric index is out of bounds")
    if star and tail and atoi(tail) < 1:
        raise refusal(cmd, "Numeric index is out of bounds")


@_judges("", "pair_coeff")
def _pair_coeff(cmd: Command, world: _World) -> bool:
    """``pair_coeff I J`` as ``PairGran::coeff`` reads it (granular decks' pair style).

    Judged for ``pair_style gran``, the only pair style epsd3 follows; its two words are type
    ranges (upper bounds are state).
    """
    args = cmd.args
    if len(args) > 2:
        raise refusal(cmd, "Incorrect args for pair coefficients")
    if len(args) < 2:
        raise refusal(cmd, "Numeric index is out of bounds")  # a missing word reads as 0
    for word in args:
        _type_word(cmd, word)
    if "*" not in args[0] + args[1] and atoi(args[0]) > atoi(args[1]):
        raise refusal(cmd, "Incorrect args for pair coefficients")  # no pair i <= j is set
    return True


# ---------------------------------------------------------------------- fixes
def _fix_error(cmd: Command, message: str, style: str | None = None) -> LiggghtsRefusal:
    """``error->fix_error``: ``Fix STYLE (id ID): message``."""
    return refusal(cmd, f"Fix {style or cmd.args[2]} (id {cmd.args[0]}): {message}")


def _float_or_variable(cmd: Command, word: str) -> None:
    """A value that is ``v_name`` (an equal-style variable, state) or numeric."""
    if not word.startswith("v_"):
        _float(cmd, word)


_PROPERTY_STYLES = {"scalar": False, "vector": False, "peratomtype": False,
                    "atomtype": False, "matrix": True, "peratomtypepair": True,
                    "atomtypepair": True}


@_judges("fix", "property/global", "custom_property/global")
def _fix_property_global(cmd: Command, world: _World) -> bool:
    """``fix ID group property/global name style [nCols] values`` (``FixPropertyGlobal``)."""
    args = cmd.args
    if len(args) < 6:
        raise refusal(cmd, "Illegal fix property/global command, not enough arguments")
    style = args[4]
    if style not in _PROPERTY_STYLES:
        raise _fix_error(cmd, "Unknown style. Valid styles are scalar, vector, "
                              "atomtype/peratomtype, matrix, or atomtypepair/peratomtypepair",
                         "property/global")
    matrix = _PROPERTY_STYLES[style]
    values = [_float(cmd, w) for w in args[5 + matrix:]]
    if not matrix:
        return True
    cols = _int(cmd, args[5])
    if cols == 0 or len(values) % abs(cols):
        raise _fix_error(cmd, "the number of default values must be a multiple of nCols.",
                         "property/global")
    rows = int(len(values) / cols)
    if style != "matrix":
        if rows != cols:
            raise _fix_error(cmd, "per-atomtype property matrix must be symmetric, i.e. N atom "
                                  "types require you to define N columns and N rows with N*N "
                                  "total values", "property/global")
        if any(values[i * cols + j] != values[j * cols + i]
               for i in range(rows) for j in range(cols)):
            raise _fix_error(cmd, "per-atomtype property matrix must be symmetric",
                             "property/global")
    return True


@_judges("fix", "gravity")
def _fix_gravity(cmd: Command, world: _World) -> bool:
    """``fix ID group gravity G chute|spherical|vector ...`` (values numeric or ``v_``)."""
    illegal = _illegal(cmd, 5)
    args = cmd.args
    _float_or_variable(cmd, args[3])
    count = {"chute": 6, "spherical": 7, "vector": 8}.get(args[4])
    if count is None or len(args) != count:
        raise refusal(cmd, illegal)
    for word in args[5:]:
        _float_or_variable(cmd, word)
    return True


@_judges("fix", "nve")
def _fix_nve(cmd: Command, world: _World) -> bool:
    """``fix ID group nve``: ``FixNVE`` reads no further words (extra ones are ignored)."""
    return True


@_judges("fix", "nve/sphere")
def _fix_nve_sphere(cmd: Command, world: _World) -> bool:
    """``fix ID group nve/sphere [update dipole]``; dipole needs atom attribute mu (state)."""
    illegal = _illegal(cmd)
    args = cmd.args
    i = 3
    while i < len(args):
        if args[i] != "update" or i + 2 > len(args):
            raise refusal(cmd, illegal)
        if args[i + 1] != "dipole":
            if args[i + 1] == "CAddRhoFluid":
                return False  # its word counting is irregular: not modelled
            raise refusal(cmd, illegal)
        i += 2
    return "dipole" not in args


@_judges("fix", "enforce2d", "freeze")
def _fix_no_args(cmd: Command, world: _World) -> bool:
    """``fix ID group enforce2d`` and ``freeze`` take no further words."""
    _exact(cmd, (), f"Illegal fix {cmd.args[2]} command", first=3)
    return True


@_judges("fix", "viscous")
def _fix_viscous(cmd: Command, world: _World) -> bool:
    """``fix ID group viscous gamma [scale type factor]...``; type >= 1 (its maximum is state)."""
    illegal = _illegal(cmd, 4)
    _float(cmd, cmd.args[3])
    args = cmd.args
    i = 4
    while i < len(args):
        if args[i] != "scale" or i + 3 > len(args):
            raise refusal(cmd, illegal)
        atom_type = _int(cmd, args[i + 1])
        _float(cmd, args[i + 2])
        if atom_type <= 0:
            raise refusal(cmd, illegal)
        i += 3
    return True


@_judges("fix", "addforce", "setforce")
def _fix_force(cmd: Command, world: _World) -> bool:
    """``fix ID group addforce|setforce fx fy fz [region ID] [energy v_name]``.

    Components are numeric or ``v_name``; ``setforce`` also takes ``NULL``; only
    ``addforce`` has ``energy``.
    """
    style = cmd.args[2]
    illegal = _illegal(cmd, 6)
    for word in cmd.args[3:6]:
        if not (style == "setforce" and word == "NULL"):
            _float_or_variable(cmd, word)
    args = cmd.args
    i = 6
    while i < len(args):
        key = args[i]
        if key not in ("region", "energy") or (key == "energy" and style == "setforce"):
            raise refusal(cmd, illegal)
        _at_least(cmd, i + 2, illegal)
        if key == "energy" and not args[i + 1].startswith("v_"):
            raise refusal(cmd, illegal)
        i += 2
    return True


# ---------------------------------------------------------------------- output
@_judges("", "thermo")
def _thermo(cmd: Command, world: _World) -> bool:
    """``thermo N`` (inumeric, >= 0) or ``thermo v_name``."""
    _exact(cmd, ("s",), "Illegal thermo command")
    if not cmd.args[0].startswith("v_") and _int(cmd, cmd.args[0]) < 0:
        raise refusal(cmd, "Illegal thermo command")
    return True


#: ``Thermo::parse_fields`` keywords of LIGGGHTS 3.8.0 (no pe, temp or press).
THERMO_KEYWORDS = frozenset({
    "step", "elapsed", "elaplong", "dt", "time", "cpu", "tpcpu", "spcpu", "cpuremain", "part",
    "cu", "atoms", "ke", "erotate", "vol", "density", "lx", "ly", "lz", "xlo", "xhi", "ylo",
    "yhi", "zlo", "zhi", "xy", "xz", "yz", "xlat", "ylat", "zlat", "fmax", "fnorm", "cella",
    "cellb", "cellc", "cellalpha", "cellbeta", "cellgamma",
})


@_judges("", "thermo_style")
def _thermo_style(cmd: Command, world: _World) -> bool:
    """``thermo_style one|multi`` (later words ignored) or ``custom keywords``.

    ``c_``/``f_`` columns depend on what the compute or fix computes: False. ``v_name``
    must be an equal-style variable (state) and cannot be indexed.
    """
    _at_least(cmd, 1, "Illegal thermo_style command")
    style = cmd.args[0]
    if style in ("one", "multi"):
        return True
    if style != "custom":
        raise refusal(cmd, "Illegal thermo style command")
    words = " ".join(cmd.args[1:]).split(" ")  # Thermo re-splits the joined line at blanks
    if len(cmd.args) == 1:
        raise refusal(cmd, "Illegal thermo style custom command")
    judged = True
    for word in filter(None, words):
        if word.startswith(("c_", "f_")):
            judged = judged and STATE
        elif word.startswith("v_"):
            if "[" in word:
                raise refusal(cmd, "Thermo custom variable cannot be indexed")
        elif word not in THERMO_KEYWORDS:
            raise refusal(cmd, "Invalid keyword in thermo_style custom command")
    return judged


@_judges("", "thermo_modify")
def _thermo_modify(cmd: Command, world: _World) -> bool:
    """``thermo_modify lost|norm|flush|line|format ...`` (``Thermo::modify_params``)."""
    illegal = _illegal(cmd, 1)
    args = cmd.args
    choices = {"lost": frozenset({"ignore", "warn", "error"}), "norm": _YES_NO,
               "flush": _YES_NO, "line": frozenset({"one", "multi"})}
    judged = True
    i = 0
    while i < len(args):
        key = args[i]
        if key in choices:
            _at_least(cmd, i + 2, illegal)
            _word(cmd, choices[key], args[i + 1], illegal)
            i += 2
        elif key == "format":
            _at_least(cmd, i + 3, illegal)
            kind = args[i + 1]
            if kind == "int" and "d" not in args[i + 2]:
                raise refusal(cmd, "Thermo_modify int format does not contain d character")
            if kind not in ("int", "float"):
                if atoi(kind) < 1:
                    raise refusal(cmd, illegal)
                judged = judged and STATE  # the column must exist in the thermo style
            i += 3
        else:
            raise refusal(cmd, illegal)
    return judged


@_judges("", "restart")
def _restart(cmd: Command, world: _World) -> bool:
    """``restart 0`` or ``restart N|v_name file [file2]``."""
    illegal = _illegal(cmd, 1)
    every = None if cmd.args[0].startswith("v_") else _int(cmd, cmd.args[0])
    if every == 0:
        if len(cmd.args) != 1:
            raise refusal(cmd, illegal)
    elif len(cmd.args) not in (2, 3):
        raise refusal(cmd, illegal)
    return True


@_judges("", "write_restart")
def _write_restart(cmd: Command, world: _World) -> bool:
    """``write_restart file [region ID]``."""
    if len(cmd.args) not in (1, 3):
        raise refusal(cmd, "Illegal write_restart command")
    if len(cmd.args) == 3 and cmd.args[1] != "region":
        raise refusal(cmd, "Write_restart expects keyword 'region'")
    return True


@_judges("", "write_data")
def _write_data(cmd: Command, world: _World) -> bool:
    """``write_data file [pair ii|ij] [tag_offset N]``."""
    illegal = _illegal(cmd, 1)
    _options(cmd, 1, {"pair": (frozenset({"ii", "ij"}),), "tag_offset": ("s",)}, illegal)
    return True


# ---------------------------------------------------------------------- insertion
@_judges("fix", "particletemplate/sphere")
def _fix_template_sphere(cmd: Command, world: _World) -> bool:
    """``fix ID group particletemplate/sphere seed [atom_type T] [density constant rho]
    [radius constant r] [volume_limit V] [relative yes|no] [region R] ...``.

    3.8.0 knows only the ``constant`` random style for radius and density.
    """
    args = cmd.args
    if world.dimension != 3:
        raise _fix_error(cmd, "this fix is for 3D simulations only")
    if len(args) < 4:
        raise _fix_error(cmd, "not enough arguments")
    _seed(cmd, args[3])
    short = "Illegal fix particletemplate/sphere command, not enough arguments"
    have: set[str] = set()
    i = 4
    while i < len(args):
        key = args[i]
        width = 3 if key in ("radius", "density") else 2
        if key not in ("atom_type", "region", "relative", "region_variable", "volume_limit",
                       "radius", "density", "additional_group"):
            raise _fix_error(cmd, "unrecognized keyword")
        if i + width > len(args):
            if key == "radius":
                raise refusal(cmd, short)
            if key in ("relative", "volume_limit", "additional_group"):
                raise _fix_error(cmd, f"not enough arguments for '{key}'")
            raise _fix_error(cmd, "not enough arguments")
        value = args[i + 1]
        if key == "atom_type" and atoi(value) < 1:
            raise _fix_error(cmd, "invalid atom type (must be >=1)")
        if key == "relative" and value not in _YES_NO:
            raise _fix_error(cmd, "expecting 'yes' or 'no' after 'relative'")
        if key == "volume_limit" and _c_atof(value) <= 0:
            raise _fix_error(cmd, "volume_limit > 0 required")
        if key in ("radius", "density"):
            if value != "constant":
                raise _fix_error(cmd, f"invalid {key} random style")
            if _c_atof(args[i + 2]) <= 0.0:
                if key == "radius":
                    raise refusal(cmd, "Illegal fix particletemplate/sphere command, radius "
                                       "must be >= 0")
                raise _fix_error(cmd, "density must be >= 0")
        have.add(key)
        i += width
    if "density" not in have:
        raise _fix_error(cmd, "have to define 'density'")
    if "radius" not in have:
        raise _fix_error(cmd, "have to define 'radius'")
    return True


@_judges("fix", "particledistribution/discrete", "particledistribution/discrete/numberbased",
         "particledistribution/discrete/massbased")
def _fix_distribution(cmd: Command, world: _World) -> bool:
    """``fix ID group particledistribution/discrete seed N template1 weight1 ...``.

    The templates must be ``particletemplate/*`` fixes (state); weights are read with atof.
    """
    args = cmd.args
    if len(args) < 7:
        raise _fix_error(cmd, "not enough arguments")
    _seed(cmd, args[3])
    count = atoi(args[4])
    if count < 1:
        raise _fix_error(cmd, "illegal number of templates")
    if len(args) != 5 + 2 * count:
        raise _fix_error(cmd, "# of templates does not match # of arguments")
    templates = args[5::2]
    for weight in args[6::2]:
        if _c_atof(weight) < 0:
            raise _fix_error(cmd, "invalid weight")
    if len(set(templates)) != len(templates):
        raise _fix_error(cmd, "cannot use the same template twice")
    return True


@_judges("fix", "insert/pack", "insert/rate/region", "insert/stream")
def _fix_insert(cmd: Command, world: _World) -> bool:
    """``fix ID group insert/... seed S keywords``: the count, ``seed`` and the seed only."""
    args = cmd.args
    if len(args) < 7:
        raise _fix_error(cmd, "not enough arguments")
    if args[3] != "seed":
        raise _fix_error(cmd, "expecting keyword 'seed'")
    _seed(cmd, args[4])
    return False  # the insertion keywords are not modelled here


# ---------------------------------------------------------------------- atoms and groups
#: ``set`` keywords judged here (one numeric value each), and the others LIGGGHTS knows.
_SET_REAL = frozenset({"x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz", "mass",
                       "diameter", "density"})
_SET_OTHER = frozenset({
    "type/fraction", "mol", "inertiax", "inertiay", "inertiaz", "charge", "shape", "blockiness",
    "roundness", "aspect_ratio", "length", "dipole", "dipole/random", "quat", "quat_direct",
    "quat/random", "theta", "angmom", "volume", "image", "bond", "angle", "dihedral", "improper",
    "meso_e", "meso_cv", "meso_rho", "smd/mass/density", "smd/contact/radius", "add", "until",
    "sphkernel",
})


@_judges("", "set")
def _set(cmd: Command, world: _World) -> bool:
    """``set atom|mol|type|group|region ID keyword value ...``.

    ``type``, positions, velocities, spins, ``mass``, ``diameter`` (>= 0) and ``density``
    (> 0) are judged; a ``v_`` value or any other keyword gives False.
    """
    illegal = _illegal(cmd, 3)
    args = cmd.args
    _word(cmd, frozenset({"atom", "mol", "type", "group", "region"}), args[0], illegal)
    judged = True
    i = 2
    while i < len(args):
        key = args[i]
        if key in _SET_OTHER or key.startswith(("i_", "d_", "property/atom")):
            return False
        if key != "type" and key not in _SET_REAL:
            raise refusal(cmd, illegal)
        _at_least(cmd, i + 2, illegal)
        value = args[i + 1]
        if value.startswith("v_"):
            judged = False
        elif key == "type":
            _int(cmd, value)
        else:
            number = _float(cmd, value)
            if key == "diameter" and number < 0.0:
                raise refusal(cmd, "Invalid diameter in set command")
            if key == "density" and number <= 0.0:
                raise refusal(cmd, "Invalid density in set command")
        i += 2
    return judged


_GROUP_CONDITIONS = frozenset({"<", ">", "<=", ">=", "<>"})


@_judges("", "group")
def _group(cmd: Command, world: _World) -> bool:
    """``group ID region|type|molecule|id|variable|subtract|union|intersect|delete|
    initialize ...`` (``Group::assign``); the IDs it names are state."""
    illegal = _illegal(cmd, 2)
    args = cmd.args
    style = args[1]
    if style == "delete":
        return True
    if style == "region":
        _exact(cmd, ("s",), illegal, first=2)
    elif style in ("type", "molecule", "id"):
        _at_least(cmd, 3, illegal)
        if len(args) > 3 and args[2] in _GROUP_CONDITIONS:
            _int(cmd, args[3])
            if len(args) != (5 if args[2] == "<>" else 4):
                raise refusal(cmd, illegal)
            if args[2] == "<>":
                _int(cmd, args[4])
        # otherwise a list of values and ranges a:b[:c], read with atoi: anything goes
    elif style in ("subtract", "intersect"):
        _at_least(cmd, 4, illegal)
    elif style == "union":
        _at_least(cmd, 3, illegal)
    elif style == "initialize":
        _exact(cmd, (), illegal, first=2)
    elif style != "variable":
        raise refusal(cmd, illegal)
    return True


_VELOCITY_OPTIONS: dict[str, tuple[_Word, ...]] = {
    "dist": (frozenset({"uniform", "gaussian"}),), "sum": (_YES_NO,), "mom": (_YES_NO,),
    "rot": (_YES_NO,), "loop": (frozenset({"all", "local", "geom"}),), "rigid": ("s",),
    "units": (frozenset({"box", "lattice"}),),
}


@_judges("", "velocity")
def _velocity(cmd: Command, world: _World) -> bool:
    """``velocity group set vx vy vz [options]`` or ``velocity group zero linear|angular``.

    3.8.0 has no ``create``; ``setAngular``, ``ramp`` and ``zero angularIndividual`` are not
    modelled (False).
    """
    illegal = _illegal(cmd, 2)
    args = cmd.args
    style = args[1]
    first = {"set": 5, "setAngular": 5, "ramp": 8, "zero": 3}.get(style)
    if first is None:
        raise refusal(cmd, illegal)
    if first > len(args):
        raise refusal(cmd, illegal)  # options() is called with a negative count
    _options(cmd, first, _VELOCITY_OPTIONS, illegal)
    if style == "zero":
        if args[2] not in ("linear", "angular", "angularIndividual"):
            raise refusal(cmd, illegal)
        return args[2] != "angularIndividual"
    if style != "set":
        return False
    for word in args[2:5]:
        if word != "NULL":
            _float_or_variable(cmd, word)
    if world.dimension == 2 and args[4].startswith("v_"):
        raise refusal(cmd, "Cannot set variable z velocity for 2d simulation")
    if world.dimension == 2 and args[4] != "NULL" and _float(cmd, args[4]) != 0.0:
        raise refusal(cmd, "Cannot set non-zero z velocity for 2d simulation")
    return True


@_judges("", "displace_atoms")
def _displace_atoms(cmd: Command, world: _World) -> bool:
    """``displace_atoms group move dx dy dz | random dx dy dz seed [units box|lattice]``;
    ramp and rotate give False."""
    illegal = _illegal(cmd, 2)
    args = cmd.args
    first = {"move": 5, "ramp": 8, "random": 6, "rotate": 9}.get(args[1])
    if first is None or first > len(args):
        raise refusal(cmd, illegal)
    _options(cmd, first, {"units": (frozenset({"box", "lattice"}),)}, illegal)
    if args[1] not in ("move", "random"):
        return False
    for word in args[2:5]:
        _float(cmd, word)
    if args[1] == "random":
        _seed(cmd, args[5])
    return True


@_judges("", "delete_atoms")
def _delete_atoms(cmd: Command, world: _World) -> bool:
    """``delete_atoms group|region ID [compress yes|no] [mol yes|no]``; overlap, porosity: False."""
    illegal = _illegal(cmd, 1)
    args = cmd.args
    if args[0] in ("overlap", "porosity"):
        return False
    if args[0] not in ("group", "region"):
        raise refusal(cmd, illegal)
    _at_least(cmd, 2, illegal)
    _options(cmd, 2, {"compress": (_YES_NO,), "mol": (_YES_NO,)}, illegal)
    return True


# ---------------------------------------------------------------------- computes
def _compute_words(cmd: Command) -> int:
    """Index of a compute's own words: ``Compute::Compute`` first reads an optional
    ``update_on_run_end yes|no`` after the style."""
    args = cmd.args
    if len(args) >= 4 and args[3] == "update_on_run_end":
        if len(args) < 5:
            raise refusal(cmd, "Not enough arguments for keyword 'update_on_run_end'")
        if args[4] not in _YES_NO:
            raise refusal(cmd, "Value for keyword 'update_on_run_end' must be either 'yes' or "
                               "'no'")
        return 5
    return 3


@_judges("compute", "ke", "erotate/sphere")
def _compute_energy(cmd: Command, world: _World) -> bool:
    """``compute ID group ke|erotate/sphere [halfstep]``."""
    first = _compute_words(cmd)
    words = cmd.args[first:]
    style = cmd.args[2]
    if len(words) > 1:
        raise refusal(cmd, f"Illegal compute {style} command")
    if words and words[0] != "halfstep":
        raise refusal(cmd, f"Illegal compute {style} option")
    return True


@_judges("compute", "contact/atom")
def _compute_contact_atom(cmd: Command, world: _World) -> bool:
    """``compute ID group contact/atom [skin d]`` (d read with atof; later words ignored)."""
    words = cmd.args[_compute_words(cmd):]
    if words:
        if len(words) < 2:
            raise refusal(cmd, "Illegal compute contact/atom command")
        if words[0] != "skin":
            raise refusal(cmd, "Illegal compute contact/atom command, expecting keyword 'skin'")
    return True


_GRAN_LOCAL = frozenset({
    "pos", "vel", "id", "force", "force_normal", "force_tangential", "torque", "torque_normal",
    "torque_tangential", "history", "contactArea", "delta", "heatFlux", "contactPoint", "ms_id",
    "verbose",
})


@_judges("compute", "pair/gran/local", "wall/gran/local")
def _compute_gran_local(cmd: Command, world: _World) -> bool:
    """``compute ID group pair/gran/local|wall/gran/local [columns]``.

    Defining it after the first run is refused (state); wall/gran/local also needs an
    earlier mesh ``fix wall/gran``, so it gives False.
    """
    for word in cmd.args[_compute_words(cmd):]:
        if word == "extraSurfDistance":
            raise refusal(cmd, "this keyword is deprecated; neighbor->contactDistanceFactor is "
                               "now used directly")
        if word not in _GRAN_LOCAL:
            raise refusal(cmd, f"Compute {cmd.args[2]} (id {cmd.args[0]}): "
                               "illegal/unrecognized keyword")
    return cmd.args[2] == "pair/gran/local"


_PROPERTY_ATOM_ALWAYS = frozenset({
    "id", "type", "mass", "x", "y", "z", "xs", "ys", "zs", "xu", "yu", "zu", "ix", "iy", "iz",
    "vx", "vy", "vz", "fx", "fy", "fz",
})
#: Keywords that need an atom property (or a custom vector) of the atom style: state.
_PROPERTY_ATOM_ALLOCATED = frozenset({
    "mol", "volume", "eqradius", "q", "mux", "muy", "muz", "mu", "radius", "diameter",
    "omegax", "omegay", "omegaz", "angmomx", "angmomy", "angmomz", "shapex", "shapey", "shapez",
    "quatw", "quati", "quatj", "quatk", "tqx", "tqy", "tqz", "end1x", "end1y", "end1z", "end2x",
    "end2y", "end2z",
})


@_judges("compute", "property/atom")
def _compute_property_atom(cmd: Command, world: _World) -> bool:
    """``compute ID group property/atom keywords`` (per-style ones as in ``dump custom``)."""
    words = cmd.args[_compute_words(cmd):]
    if not words:
        raise refusal(cmd, "Illegal compute property/atom command")
    judged = True
    for word in words:
        if word in _allocated(world):
            continue
        if word in _PROPERTY_ATOM_ALLOCATED or word.startswith(("i_", "d_")):
            judged = False
        elif word not in _PROPERTY_ATOM_ALWAYS:
            raise refusal(cmd, "Invalid keyword in compute property/atom command")
    return judged


@_judges("fix", "wall/gran")
def _fix_wall_gran(cmd: Command, world: _World) -> bool:
    """``fix ID group wall/gran model ... primitive type T style args | mesh n_meshes N
    meshes ...`` judged by :func:`parse_wall_gran` (the wall type's maximum is state)."""
    try:
        wall = parse_wall_gran(cmd, _INT_MAX)
    except ParseError as exc:
        message = _bare(exc, cmd)
        if "max type as defined in create_box" in message:
            message = message.split(" (type ", 1)[0]
        if message.startswith("Invalid model specified"):  # fix_error names the fix
            message = f"Fix wall/gran (id {cmd.args[0]}): {message}"
        raise refusal(cmd, message) from None
    return _tabulated(wall.model)


def _positive_or_variable(cmd: Command, word: str) -> None:
    """``dump_modify every``: ``v_name`` or an inumeric > 0."""
    if not word.startswith("v_"):
        _positive_int(cmd, word, "Illegal dump_modify command")


def _non_negative(cmd: Command, word: str) -> None:
    """``dump_modify pad``: an inumeric >= 0."""
    _positive_int(cmd, word, "Illegal dump_modify command", 0)


_DUMP_MODIFY: dict[str, tuple[_Word, ...]] = {
    "append": (_YES_NO,), "first": (_YES_NO,), "flush": (_YES_NO,),
    "every": (_positive_or_variable,), "pad": (_non_negative,),
}


@_judges("", "dump_modify")
def _dump_modify(cmd: Command, world: _World) -> bool:
    """``dump_modify ID keyword value ...``: the keywords every dump style reads, and sort.

    Other keywords go to the dump style's own parser (which style the ID has is state):
    False from the first of them on, as for ``format`` (its fields must match the columns).
    """
    illegal = _illegal(cmd, 1)
    args = cmd.args
    if len(args) == 1:
        raise refusal(cmd, illegal)
    judged = True
    i = 1
    while i < len(args):
        key = args[i]
        if key == "sort":  # read by the sort buffer after the dump style declines it
            if i + 2 > len(args):
                raise refusal(cmd, "Illegal sort buffer command")
            if args[i + 1] not in ("off", "id") and _int(cmd, args[i + 1]) == 0:
                raise refusal(cmd, illegal)
        elif key == "format":
            _at_least(cmd, i + 2, illegal)
            judged = judged and STATE  # one field per dump column: the dump's columns
        elif key in _DUMP_MODIFY:
            _at_least(cmd, i + 2, illegal)
            _word(cmd, _DUMP_MODIFY[key][0], args[i + 1], illegal)
        else:
            return False
        i += 2
    return judged


@_judges("fix", "check/timestep/gran")
def _fix_check_timestep(cmd: Command, world: _World) -> bool:
    """``fix ID group check/timestep/gran [check_every_time] N fR fH [warn|error yes|no]
    [vmax v]`` (N, fR, fH read with atoi/atof).

    An unknown keyword makes LIGGGHTS 3.8.0 loop forever (its parser neither refuses nor
    advances): False, as for ``check_every_time`` without its third number.
    """
    args = cmd.args
    if len(args) < 6:
        raise refusal(cmd, "Illegal fix check/timestep/gran command, not enough arguments")
    first = 7 if args[3] == "check_every_time" else 6
    if first > len(args):
        return False
    i = first
    while i < len(args):
        key = args[i]
        if key not in ("warn", "error", "vmax"):
            return False
        if i + 2 > len(args):
            raise _fix_error(cmd, f"not enough arguments for '{key}'")
        if key == "vmax":
            _float(cmd, args[i + 1])
        elif args[i + 1] not in _YES_NO:
            raise _fix_error(cmd, f"expecting 'yes' or 'no' after '{key}'")
        i += 2
    return True


@_judges("fix", "mesh/surface")
def _fix_mesh_surface(cmd: Command, world: _World) -> bool:
    """``fix ID group mesh/surface file F ...``: the leading words only (the keywords and
    the file are not modelled here)."""
    if len(cmd.args) < 5:
        raise _fix_error(cmd, "not enough arguments - at least keyword 'file' and a filename "
                              "are required.")
    if cmd.args[3] not in ("file", "fix"):
        raise _fix_error(cmd, "expecting keyword 'file' or 'fix'")
    return False


_REDUCE_ATTRIBUTES = frozenset({"x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz"})


@_judges("compute", "reduce")
def _compute_reduce(cmd: Command, world: _World) -> bool:
    """``compute ID group reduce sum|min|max|ave inputs [replace i j]...``.

    Inputs are atom attributes (rho and p need an SPH atom style) or ``c_``/``f_``/``v_``
    names, whose kind is state: False.
    """
    illegal = _illegal(cmd)
    args = cmd.args
    first = _compute_words(cmd)
    if len(args) < first + 2:
        raise refusal(cmd, illegal)
    mode = args[first]
    if mode not in ("sum", "min", "max", "ave"):
        raise refusal(cmd, illegal)
    i = first + 1
    judged = True
    while i < len(args) and (args[i] in _REDUCE_ATTRIBUTES | {"rho", "p"}
                             or args[i].startswith(("c_", "f_", "v_"))):
        if args[i] not in _REDUCE_ATTRIBUTES:
            judged = judged and (STATE if args[i].startswith(("c_", "v_")) else False)
        i += 1
    count = i - first - 1
    replaced: set[int] = set()
    while i < len(args):
        if args[i] != "replace" or i + 3 > len(args):
            raise refusal(cmd, illegal)
        if mode not in ("min", "max"):
            raise refusal(cmd, "Compute reduce replace requires min or max mode")
        col1, col2 = atoi(args[i + 1]) - 1, atoi(args[i + 2]) - 1
        if not (0 <= col1 < count and 0 <= col2 < count) or col1 == col2:
            raise refusal(cmd, illegal)
        if col1 in replaced or col2 in replaced:
            raise refusal(cmd, "Invalid replace values in compute reduce")
        replaced.add(col1)
        i += 3
    return judged


@_judges("", "mass")
def _mass(cmd: Command, world: _World) -> bool:
    """``mass I value``: per-type masses, which granular and sphere atoms do not have."""
    _exact(cmd, ("s", "s"), "Illegal mass command")
    if world.atom_style in ("granular", "sphere"):
        raise refusal(cmd, "Cannot set mass for this atom style")
    return False  # the type range and the value are judged against the atom style's types


@_judges("fix", "move/mesh")
def _fix_move_mesh(cmd: Command, world: _World) -> bool:
    """``fix ID group move/mesh mesh MESH style args``: the leading words only (the mesh is
    state, the movement styles are not modelled here)."""
    if len(cmd.args) < 6:
        raise refusal(cmd, "Illegal fix move/mesh command, you need to specify a mesh")
    if cmd.args[3] != "mesh":
        raise refusal(cmd, "Illegal fix move/mesh command, expecting keyword 'mesh'")
    return False
