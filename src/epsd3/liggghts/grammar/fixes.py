"""Judges of ``fix`` and its styles.

``fix ID group style ...`` (``Modify::add_fix``, the ID checked by ``Fix::Fix``) and the
styles epsd3 models: ``property/global``, ``gravity``, ``nve``, ``nve/sphere``,
``enforce2d``, ``freeze``, ``viscous``, ``addforce``, ``setforce``, the insertion fixes
(``particletemplate/sphere``, ``particledistribution/discrete*``, ``insert/*``: their seeds),
``check/timestep/gran``, ``print``, ``mesh/surface`` and ``move/mesh`` (their leading words).
``fix wall/gran`` is judged with the contact model (:mod:`~epsd3.liggghts.grammar.contact`).
"""

from __future__ import annotations

from collections.abc import Sequence

from epsd3.cnumber import atof, atoi
from epsd3.lexer import Command
from epsd3.liggghts.grammar.names import STYLES
from epsd3.liggghts.grammar.seeds import random_seed
from epsd3.liggghts.grammar.words import (
    STATE,
    YES_NO,
    Judge,
    World,
    at_least,
    exact,
    fix_error,
    float_or_variable,
    illegal_text,
    inumeric,
    numeric,
    options,
    refusal,
    styled,
)

__all__ = ["JUDGES", "template_atom_type"]


def _fix_print(cmd: Command, world: World) -> bool | str:
    """``fix ID group print N string [file|append F] [screen yes|no] [title T]``
    (``FixPrint``); whether the file can be opened is judged by the dry run."""
    illegal = "Illegal fix print command"
    at_least(cmd, 5, illegal)
    if inumeric(cmd, cmd.args[3]) <= 0:
        raise refusal(cmd, illegal)
    options(cmd, 5, {"file": ("s",), "append": ("s",), "screen": (YES_NO,),
                     "title": ("s",)}, illegal)
    return STATE if {"file", "append"} & set(cmd.args[5::2]) else True


def _fix(cmd: Command, world: World) -> bool:
    """``fix ID group style args`` (``Modify::add_fix``)."""
    if len(cmd.args) < 3:
        raise refusal(cmd, "Illegal fix command")
    style = cmd.args[2]
    if style.startswith("mesh/surface") and style not in STYLES["fix"]:
        style = "mesh/surface"  # add_fix falls back to mesh/surface for any such prefix
    return styled(cmd, world, "fix", style, f'Invalid fix style: "{cmd.args[2]}"', "Fix")


_PROPERTY_STYLES = {"scalar": False, "vector": False, "peratomtype": False,
                    "atomtype": False, "matrix": True, "peratomtypepair": True,
                    "atomtypepair": True}


def _fix_property_global(cmd: Command, world: World) -> bool:
    """``fix ID group property/global name style [nCols] values`` (``FixPropertyGlobal``)."""
    args = cmd.args
    if len(args) < 6:
        raise refusal(cmd, "Illegal fix property/global command, not enough arguments")
    style = args[4]
    if style not in _PROPERTY_STYLES:
        raise fix_error(cmd, "Unknown style. Valid styles are scalar, vector, "
                             "atomtype/peratomtype, matrix, or atomtypepair/peratomtypepair",
                        "property/global")
    matrix = _PROPERTY_STYLES[style]
    values = [numeric(cmd, w) for w in args[5 + matrix:]]
    if not matrix:
        return True
    cols = inumeric(cmd, args[5])
    if cols == 0 or len(values) % abs(cols):
        raise fix_error(cmd, "the number of default values must be a multiple of nCols.",
                        "property/global")
    rows = int(len(values) / cols)
    if style != "matrix":
        if rows != cols:
            raise fix_error(cmd, "per-atomtype property matrix must be symmetric, i.e. N atom "
                                 "types require you to define N columns and N rows with N*N "
                                 "total values", "property/global")
        if any(values[i * cols + j] != values[j * cols + i]
               for i in range(rows) for j in range(cols)):
            raise fix_error(cmd, "per-atomtype property matrix must be symmetric",
                            "property/global")
    return True


def _fix_gravity(cmd: Command, world: World) -> bool:
    """``fix ID group gravity G chute|spherical|vector ...`` (values numeric or ``v_``)."""
    illegal = illegal_text(cmd, 5)
    args = cmd.args
    float_or_variable(cmd, args[3])
    count = {"chute": 6, "spherical": 7, "vector": 8}.get(args[4])
    if count is None or len(args) != count:
        raise refusal(cmd, illegal)
    for word in args[5:]:
        float_or_variable(cmd, word)
    return True


def _fix_nve(cmd: Command, world: World) -> bool:
    """``fix ID group nve``: ``FixNVE`` reads no further words (extra ones are ignored)."""
    return True


def _fix_nve_sphere(cmd: Command, world: World) -> bool:
    """``fix ID group nve/sphere [update dipole]``; dipole needs atom attribute mu (state)."""
    illegal = illegal_text(cmd)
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


def _fix_no_args(cmd: Command, world: World) -> bool:
    """``fix ID group enforce2d`` and ``freeze`` take no further words."""
    exact(cmd, (), f"Illegal fix {cmd.args[2]} command", first=3)
    return True


def _fix_viscous(cmd: Command, world: World) -> bool:
    """``fix ID group viscous gamma [scale type factor]...``; type >= 1 (its maximum is state)."""
    illegal = illegal_text(cmd, 4)
    numeric(cmd, cmd.args[3])
    args = cmd.args
    i = 4
    while i < len(args):
        if args[i] != "scale" or i + 3 > len(args):
            raise refusal(cmd, illegal)
        atom_type = inumeric(cmd, args[i + 1])
        numeric(cmd, args[i + 2])
        if atom_type <= 0:
            raise refusal(cmd, illegal)
        i += 3
    return True


def _fix_force(cmd: Command, world: World) -> bool:
    """``fix ID group addforce|setforce fx fy fz [region ID] [energy v_name]``.

    Components are numeric or ``v_name``; ``setforce`` also takes ``NULL``; only
    ``addforce`` has ``energy``.
    """
    style = cmd.args[2]
    illegal = illegal_text(cmd, 6)
    for word in cmd.args[3:6]:
        if not (style == "setforce" and word == "NULL"):
            float_or_variable(cmd, word)
    args = cmd.args
    i = 6
    while i < len(args):
        key = args[i]
        if key not in ("region", "energy") or (key == "energy" and style == "setforce"):
            raise refusal(cmd, illegal)
        at_least(cmd, i + 2, illegal)
        if key == "energy" and not args[i + 1].startswith("v_"):
            raise refusal(cmd, illegal)
        i += 2
    return True


def _fix_template_sphere(cmd: Command, world: World) -> bool:
    """``fix ID group particletemplate/sphere seed [atom_type T] [density constant rho]
    [radius constant r] [volume_limit V] [relative yes|no] [region R] ...``.

    3.8.0 knows only the ``constant`` random style for radius and density.
    """
    args = cmd.args
    if world.dimension != 3:
        raise fix_error(cmd, "this fix is for 3D simulations only")
    if len(args) < 4:
        raise fix_error(cmd, "not enough arguments")
    random_seed(cmd, args[3])
    short = "Illegal fix particletemplate/sphere command, not enough arguments"
    have: set[str] = set()
    i = 4
    while i < len(args):
        key = args[i]
        width = 3 if key in ("radius", "density") else 2
        if key not in ("atom_type", "region", "relative", "region_variable", "volume_limit",
                       "radius", "density", "additional_group"):
            raise fix_error(cmd, "unrecognized keyword")
        if i + width > len(args):
            if key == "radius":
                raise refusal(cmd, short)
            if key in ("relative", "volume_limit", "additional_group"):
                raise fix_error(cmd, f"not enough arguments for '{key}'")
            raise fix_error(cmd, "not enough arguments")
        value = args[i + 1]
        if key == "atom_type" and atoi(value) < 1:
            raise fix_error(cmd, "invalid atom type (must be >=1)")
        if key == "relative" and value not in YES_NO:
            raise fix_error(cmd, "expecting 'yes' or 'no' after 'relative'")
        if key == "volume_limit" and atof(value) <= 0:
            raise fix_error(cmd, "volume_limit > 0 required")
        if key in ("radius", "density"):
            if value != "constant":
                raise fix_error(cmd, f"invalid {key} random style")
            if atof(args[i + 2]) <= 0.0:
                if key == "radius":
                    raise refusal(cmd, "Illegal fix particletemplate/sphere command, radius "
                                       "must be >= 0")
                raise fix_error(cmd, "density must be >= 0")
        have.add(key)
        i += width
    if "density" not in have:
        raise fix_error(cmd, "have to define 'density'")
    if "radius" not in have:
        raise fix_error(cmd, "have to define 'radius'")
    return True


def template_atom_type(args: Sequence[str]) -> int:
    """The ``atom_type`` of ``fix ID group particletemplate/sphere seed ...`` words that
    :func:`_fix_template_sphere` accepted: the last one given (``atoi``), 1 by default."""
    atom_type, i = 1, 4
    while i + 1 < len(args):
        key = args[i]
        if key == "atom_type":
            atom_type = atoi(args[i + 1])
        i += 3 if key in ("radius", "density") else 2
    return atom_type


def _fix_distribution(cmd: Command, world: World) -> bool:
    """``fix ID group particledistribution/discrete seed N template1 weight1 ...``.

    The templates must be ``particletemplate/*`` fixes (state); weights are read with atof.
    """
    args = cmd.args
    if len(args) < 7:
        raise fix_error(cmd, "not enough arguments")
    random_seed(cmd, args[3])
    count = atoi(args[4])
    if count < 1:
        raise fix_error(cmd, "illegal number of templates")
    if len(args) != 5 + 2 * count:
        raise fix_error(cmd, "# of templates does not match # of arguments")
    templates = args[5::2]
    for weight in args[6::2]:
        if atof(weight) < 0:
            raise fix_error(cmd, "invalid weight")
    if len(set(templates)) != len(templates):
        raise fix_error(cmd, "cannot use the same template twice")
    return True


def _fix_insert(cmd: Command, world: World) -> bool | str:
    """``fix ID group insert/... seed S keywords``: the count, ``seed`` and the seed here;
    the keywords, which name a distribution, a region or a mesh, are state: the dry run reads
    them with :func:`epsd3.liggghts.insert_settings.parse_insert`, which follows the
    constructors of ``FixInsert`` and of each style, errors and order included."""
    args = cmd.args
    if len(args) < 7:
        raise fix_error(cmd, "not enough arguments")
    if args[3] != "seed":
        raise fix_error(cmd, "expecting keyword 'seed'")
    random_seed(cmd, args[4])
    return STATE


def _fix_check_timestep(cmd: Command, world: World) -> bool:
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
            raise fix_error(cmd, f"not enough arguments for '{key}'")
        if key == "vmax":
            numeric(cmd, args[i + 1])
        elif args[i + 1] not in YES_NO:
            raise fix_error(cmd, f"expecting 'yes' or 'no' after '{key}'")
        i += 2
    return True


def _fix_mesh_surface(cmd: Command, world: World) -> bool | str:
    """``fix ID group mesh/surface file F ...``: the leading words here; the keywords and
    the file are state, which the dry run reads as ``epsd3 run`` does
    (:mod:`epsd3.liggghts.commands.fix_mesh`)."""
    if len(cmd.args) < 5:
        raise fix_error(cmd, "not enough arguments - at least keyword 'file' and a filename "
                             "are required.")
    if cmd.args[3] not in ("file", "fix"):
        raise fix_error(cmd, "expecting keyword 'file' or 'fix'")
    return STATE


def _fix_move_mesh(cmd: Command, world: World) -> bool | str:
    """``fix ID group move/mesh mesh MESH style args``: the leading words here; the mesh is
    state, and the movement style's words are judged by the dry run as ``epsd3 run`` reads
    them (:mod:`epsd3.liggghts.commands.fix_move_mesh`, LIGGGHTS' texts)."""
    if len(cmd.args) < 6:
        raise refusal(cmd, "Illegal fix move/mesh command, you need to specify a mesh")
    if cmd.args[3] != "mesh":
        raise refusal(cmd, "Illegal fix move/mesh command, expecting keyword 'mesh'")
    return STATE


#: The judges of ``fix`` and its styles.
JUDGES: tuple[Judge, ...] = (
    Judge("", ("fix",), _fix),
    Judge("fix", ("property/global", "custom_property/global"), _fix_property_global),
    Judge("fix", ("gravity",), _fix_gravity),
    Judge("fix", ("nve",), _fix_nve),
    Judge("fix", ("nve/sphere",), _fix_nve_sphere),
    Judge("fix", ("enforce2d", "freeze"), _fix_no_args),
    Judge("fix", ("viscous",), _fix_viscous),
    Judge("fix", ("addforce", "setforce"), _fix_force),
    Judge("fix", ("particletemplate/sphere",), _fix_template_sphere),
    Judge("fix", ("particledistribution/discrete", "particledistribution/discrete/numberbased",
                  "particledistribution/discrete/massbased"),
          _fix_distribution),
    Judge("fix", ("insert/pack", "insert/rate/region", "insert/stream"), _fix_insert),
    Judge("fix", ("check/timestep/gran",), _fix_check_timestep),
    Judge("fix", ("print",), _fix_print),
    Judge("fix", ("mesh/surface",), _fix_mesh_surface),
    Judge("fix", ("move/mesh",), _fix_move_mesh),
)
