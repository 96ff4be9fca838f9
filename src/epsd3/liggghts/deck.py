"""The contact model of ``pair_style gran`` and ``fix wall/gran`` commands, as data.

:func:`parse_contact_model` selects the sub-models from the model keywords both commands
share (``model hertz tangential history rolling_friction epsd3 ...``, as
``Factory::select_model``), :func:`parse_pair_style` and :func:`parse_wall_gran` read the
two commands (with the wall's own keywords and the sub-models' on/off settings) into a
:class:`ContactModel` and a :class:`WallGran`. They raise :class:`~epsd3.errors.ParseError`
with LIGGGHTS 3.8.0's own message for what LIGGGHTS refuses, including unknown keywords.
With ``epsd3=True`` (what ``epsd3 run`` reads) they also take the keywords of epsd3's own
options (the rows of :data:`epsd3.laws.options.OPTIONS` that LIGGGHTS does not know), which
LIGGGHTS refuses as unknown keywords.

The words come from the one lexer, :mod:`epsd3.lexer`.
"""

from __future__ import annotations

from dataclasses import dataclass

from epsd3.cnumber import atoi
from epsd3.errors import InputError
from epsd3.laws.options import Option, by_keyword, validated
from epsd3.lexer import Command

__all__ = [
    "LIGGGHTS_MODELS",
    "SUBMODEL_SETTINGS",
    "ContactModel",
    "WallGran",
    "parse_contact_model",
    "parse_pair_style",
    "parse_wall_gran",
]

# ---------------------------------------------------------------------- contact models
#: Sub-model keywords LIGGGHTS 3.8.0 knows (``liggghts -h``), per ``pair_style gran`` slot.
LIGGGHTS_MODELS: dict[str, frozenset[str]] = {
    "model": frozenset({"off", "hertz", "hooke", "hertz/stiffness", "hooke/stiffness",
                        "hooke/hysteresis", "edinburgh", "edinburgh/stiffness", "luding",
                        "thornton_ning"}),
    "tangential": frozenset({"off", "history", "no_history", "tan_luding"}),
    "cohesion": frozenset({"off", "sjkr", "sjkr2", "easo/capillary/viscous",
                           "washino/capillary/viscous"}),
    "rolling_friction": frozenset({"off", "cdt", "epsd", "epsd2", "epsd3", "luding"}),
    "surface": frozenset({"default", "multicontact", "superquadric"}),
}

_ENERGY = ("computeElasticPotential", "computeDissipatedEnergy")
#: The on/off settings each sub-model registers (``registerSettings``), with their defaults,
#: keyed by (slot, keyword) as in :attr:`ContactModel.submodels`. Only the sub-models whose
#: settings are known are listed: for any other, :func:`parse_pair_style` accepts every
#: ``keyword on|off`` pair unchecked and :mod:`epsd3.liggghts.grammar` leaves them unjudged.
SUBMODEL_SETTINGS: dict[tuple[str, str], dict[str, bool]] = {
    ("model", "off"): {},
    ("model", "hertz"): dict.fromkeys(
        ("limitForce", "heating_normal_hertz", "heating_tracking", *_ENERGY,
         "disableNormalWhenBonded"), False) | {"tangential_damping": True},
    ("model", "hooke"): dict.fromkeys(
        ("viscous", "limitForce", "ktToKnUser", "heating_normal_hooke", "heating_tracking",
         *_ENERGY, "disableNormalWhenBonded"), False) | {"tangential_damping": True},
    ("tangential", "off"): {},
    ("tangential", "history"): dict.fromkeys(
        ("heating_tangential_history", "heating_tracking", *_ENERGY), False),
    ("tangential", "no_history"): dict.fromkeys(
        ("disableTangentialWhenBonded", "computeDissipatedEnergy"), False),
    ("cohesion", "off"): {},
    ("rolling_friction", "off"): {},
    **{("rolling_friction", r): {"torsionTorque": False} for r in ("epsd3", "epsd", "epsd2",
                                                                   "cdt")},
    ("surface", "default"): dict.fromkeys(_ENERGY, False),
}
_SLOTS = ("model", "tangential", "cohesion", "rolling_friction", "surface")


@dataclass(frozen=True)
class ContactModel:
    """The contact model of a ``pair_style gran`` or ``fix wall/gran`` command.

    Attributes
    ----------
    normal, tangential, cohesion, rolling : str or None
        Sub-model keywords (``"hertz"``, ``"history"``, ``None`` when off or absent, ...).
    surface : str
        Surface model, ``"default"`` unless given.
    settings : tuple of (str, bool)
        The on/off keywords given, in order (a later one wins, as in LIGGGHTS).
    options : tuple of (str, bool or float)
        The keywords of epsd3's own options given (only read with ``epsd3=True``), in order,
        with their values (a later one wins).
    """

    normal: str | None
    tangential: str | None
    cohesion: str | None
    rolling: str | None
    surface: str = "default"
    settings: tuple[tuple[str, bool], ...] = ()
    options: tuple[tuple[str, bool | float], ...] = ()

    @property
    def submodels(self) -> tuple[tuple[str, str], ...]:
        """(slot, keyword) of every sub-model that is on, in LIGGGHTS' order."""
        chosen = (self.normal, self.tangential, self.cohesion, self.rolling, self.surface)
        return tuple((s, k) for s, k in zip(_SLOTS, chosen, strict=True) if k is not None)

    def setting(self, name: str) -> bool:
        """Value of an on/off setting (given, else the sub-model's default, else False)."""
        given = dict(self.settings)
        if name in given:
            return given[name]
        return any(SUBMODEL_SETTINGS.get(sm, {}).get(name, False) for sm in self.submodels)

    def describe(self) -> str:
        """The model words as they would be written in a script."""
        words = [f"{s} {k}" for s, k in self.submodels if (s, k) != ("surface", "default")]
        words += [f"{k} {'on' if v else 'off'}" for k, v in self.settings]
        words += [f"{k} {('on' if v else 'off') if isinstance(v, bool) else f'{v:g}'}"
                  for k, v in self.options]
        return " ".join(words)


def parse_contact_model(cmd: Command, words: tuple[str, ...]) -> tuple[ContactModel, int]:
    """Select the sub-models as ``Factory::select_model`` does.

    Parameters
    ----------
    cmd : Command
        For error messages.
    words : tuple of str
        The words after the style (``model hertz tangential history ...``).

    Returns
    -------
    model : ContactModel
        Without settings (see :func:`_parse_settings`).
    used : int
        Number of words consumed; each of ``model``, ``tangential``, ``cohesion``,
        ``rolling_friction``, ``surface`` is optional but must come in this order.

    Raises
    ------
    ParseError
        "Invalid model specified (check for typos and enable at least one model)" for an
        unknown keyword or when every model is off.
    """
    chosen: dict[str, str] = {}
    i = 0
    for slot in _SLOTS:
        if len(words) - i > 1 and words[i] == slot:
            chosen[slot] = words[i + 1]
            i += 2
    bad = [f"{s} {k}" for s, k in chosen.items() if k not in LIGGGHTS_MODELS[s]]
    on = [k for s, k in chosen.items() if s != "surface" and k != "off"]
    if bad or not on:
        why = f"unknown {', '.join(bad)}" if bad else "no model is on"
        raise cmd.error(
            f"Invalid model specified (check for typos and enable at least one model): {why}"
        )

    def pick(slot: str) -> str | None:
        k = chosen.get(slot, "off")
        return None if k == "off" else k

    model = ContactModel(pick("model"), pick("tangential"), pick("cohesion"),
                         pick("rolling_friction"), chosen.get("surface", "default"))
    return model, i


def _parse_settings(
    cmd: Command, model: ContactModel, words: tuple[str, ...], prefix: str = "",
    epsd3: bool = False,
) -> ContactModel:
    """Parse on/off keywords as ``Settings::parseArguments``.

    When a sub-model is not tabulated here (a LIGGGHTS model epsd3 does not implement),
    any ``keyword on|off`` pair is accepted unchecked. With ``epsd3`` the keywords of
    epsd3's own options are read too (``on|off`` or a number); without, they are unknown
    keywords, as for LIGGGHTS (which knows none of them), tabulated sub-models or not.
    """
    known: dict[str, bool] = {}
    complete = True
    for sm in model.submodels:
        table = SUBMODEL_SETTINGS.get(sm)
        complete &= table is not None
        known |= table or {}
    out = []
    extra: list[tuple[str, bool | float]] = []
    i = 0
    while i < len(words):
        key = words[i]
        option = by_keyword(key)
        if option is not None and not option.liggghts:
            if not epsd3:
                raise cmd.error(f"{prefix}Unknown argument or wrong keyword order: '{key}'")
            extra.append((key, _option_value(cmd, option, words[i + 1:i + 2], prefix)))
            i += 2
            continue
        if complete and key not in known:
            raise cmd.error(f"{prefix}Unknown argument or wrong keyword order: '{key}'")
        if i + 1 == len(words):
            raise cmd.error(f"{prefix}while parsing '{key}' argument: missing value 'on' or 'off'")
        value = words[i + 1]
        if value not in ("on", "off"):
            raise cmd.error(f"{prefix}while parsing '{key}' argument: unknown option or wrong "
                            f"keyword order: '{value}'")
        out.append((key, value == "on"))
        i += 2
    return ContactModel(model.normal, model.tangential, model.cohesion, model.rolling,
                        model.surface, tuple(out), tuple(extra))


def _option_value(cmd: Command, option: Option, value: tuple[str, ...],
                  prefix: str) -> bool | float:
    """The value word of an epsd3 option: ``on|off`` or a number in its bounds."""
    what = f"{prefix}while parsing '{option.keyword}' argument: "
    if isinstance(option.default, bool):
        if not value or value[0] not in ("on", "off"):
            raise cmd.error(f"{what}expected 'on' or 'off', got {' '.join(value)!r} (epsd3 "
                            f"option `{option.name}`)")
        return value[0] == "on"
    if not value:
        raise cmd.error(f"{what}missing value (epsd3 option `{option.name}`, a number)")
    try:
        return validated(option, cmd.to_float(value[0]))
    except InputError as exc:
        raise cmd.error(f"{what}{exc}") from None


def parse_pair_style(cmd: Command, *, epsd3: bool = False) -> ContactModel:
    """The contact model of ``pair_style gran ...``.

    ``epsd3``: also read the keywords of epsd3's own options (``epsd3 run``); without,
    they are refused as LIGGGHTS refuses them.

    Raises
    ------
    ParseError
        For anything LIGGGHTS refuses: invalid model, unknown keyword or value.
    """
    if not cmd.args or cmd.args[0] != "gran":
        raise cmd.error(f"pair_style {' '.join(cmd.args[:1])} is not 'gran'")
    words = cmd.args[1:]
    model, used = parse_contact_model(cmd, words)
    return _parse_settings(cmd, model, words[used:], epsd3=epsd3)


@dataclass(frozen=True)
class WallGran:
    """A ``fix ID group wall/gran ...`` command.

    Attributes
    ----------
    fix_id : str
    model : ContactModel
    wall_type : int or None
        ``primitive type T`` (None for mesh walls: their type is the mesh's).
    primitive : str or None
        ``xplane``, ..., ``zcylinder`` with its numbers in ``primitive_args``.
    primitive_args : tuple of float
    meshes : tuple of str
        Ids of the ``fix mesh/surface`` of a mesh wall.
    shear : tuple of (str, float) or None
        ``shear x 0.2``.
    line : int
    """

    fix_id: str
    model: ContactModel
    wall_type: int | None
    primitive: str | None
    primitive_args: tuple[float, ...]
    meshes: tuple[str, ...]
    shear: tuple[str, float] | None
    line: int


_PRIMITIVES = {"xplane": 1, "yplane": 1, "zplane": 1, "xcylinder": 3, "ycylinder": 3,
               "zcylinder": 3}
_YES_NO_WALL = ("store_force", "store_force_contact", "allow_special_domain_periodic",
                "store_force_contact_stress")


def parse_wall_gran(cmd: Command, ntypes: int, *, epsd3: bool = False) -> WallGran:
    """Parse ``fix ID group wall/gran <model words> <wall words> <settings>``.

    Follows ``FixWallGran::FixWallGran``: model words, then wall keywords (``primitive type T
    STYLE args``, ``mesh n_meshes N meshes ...``, ``shear dim v``, ``store_force yes|no``,
    ...), then the model's on/off settings.

    Parameters
    ----------
    cmd : Command
    ntypes : int
        The ``create_box`` count, for the wall type check.
    epsd3 : bool, default False
        Also read the keywords of epsd3's own options, as :func:`parse_pair_style`.

    Raises
    ------
    ParseError
        With LIGGGHTS' message (prefixed ``Fix wall/gran (id ID):``) for what it refuses.
    """
    fix_id = cmd.args[0]
    prefix = f"Fix wall/gran (id {fix_id}): "
    words = cmd.args[3:]
    model, i = parse_contact_model(cmd, words)
    wall_type: int | None = None
    primitive: str | None = None
    prim_args: tuple[float, ...] = ()
    mesh = False
    n_meshes = 0
    meshes: tuple[str, ...] = ()
    shear: tuple[str, float] | None = None

    def need(k: int, what: str) -> None:
        if i + k > len(words):
            raise cmd.error(f"{prefix}not enough arguments for {what}")

    while i < len(words):
        key = words[i]
        if key == "primitive":
            need(4, "'primitive'")
            if words[i + 1] != "type":
                raise cmd.error(f"{prefix}expecting keyword 'type'")
            wall_type = cmd.to_int(words[i + 2])
            if not 1 <= wall_type <= ntypes:
                raise cmd.error(f"{prefix}1 <= type <= max type as defined in create_box' "
                                f"(type {wall_type}, create_box {ntypes})")
            primitive = words[i + 3]
            if primitive not in _PRIMITIVES:
                raise cmd.error(f"{prefix}unknown primitive wall style '{primitive}'")
            i += 4
            need(_PRIMITIVES[primitive], "primitive wall")
            prim_args = tuple(cmd.to_float(w) for w in words[i:i + _PRIMITIVES[primitive]])
            i += _PRIMITIVES[primitive]
        elif key == "mesh":
            mesh, i = True, i + 1
        elif key == "track_energy":
            i += 1
        elif key in _YES_NO_WALL:
            need(2, f"'{key}'")
            if words[i + 1] not in ("yes", "no"):
                raise cmd.error(f"{prefix}expecting 'yes' or 'no' after keyword '{key}'")
            i += 2
        elif key == "store_force_contact_every":  # read with atoi: anything goes
            need(2, f"'{key}'")
            i += 2
        elif key == "temperature":
            need(2, f"'{key}'")
            cmd.to_float(words[i + 1])
            i += 2
        elif key == "n_meshes":
            need(2, f"'{key}'")
            if not mesh:
                raise cmd.error(f"{prefix}have to use keyword 'mesh' before using 'n_meshes'")
            n_meshes = atoi(words[i + 1])
            if n_meshes < 1:
                raise cmd.error(f"{prefix}'n_meshes' > 0 required")
            i += 2
        elif key == "meshes":
            if not mesh:
                raise cmd.error(f"{prefix}have to use keyword 'mesh' before using 'meshes'")
            if not n_meshes:
                raise cmd.error(f"{prefix}have to define 'n_meshes' before 'meshes'")
            need(1 + n_meshes, f"'{key}'")
            meshes = tuple(words[i + 1:i + 1 + n_meshes])
            i += 1 + n_meshes
        elif key == "shear":
            need(3, f"'{key}'")
            if primitive is None:
                raise cmd.error(f"{prefix}have to define primitive wall before 'shear'")
            if words[i + 1] not in ("x", "y", "z"):
                raise cmd.error(f"{prefix}illegal 'shear' dim")
            shear = (words[i + 1], cmd.to_float(words[i + 2]))
            i += 3
        elif key == "contact_area":
            need(2, f"'{key}'")
            i += 3 if words[i + 1] == "constant" else 2
        else:
            break
    model = _parse_settings(cmd, model, words[i:], prefix, epsd3)
    if primitive is None and not mesh:
        raise cmd.error(f"{prefix}Need to use define style 'mesh' or 'primitive'")
    if mesh and not meshes:
        raise cmd.error(f"{prefix}Need to provide the number and a list of meshes by using "
                        f"'n_meshes' and 'meshes'")
    return WallGran(fix_id, model, wall_type, primitive, prim_args, meshes, shear, cmd.line)
