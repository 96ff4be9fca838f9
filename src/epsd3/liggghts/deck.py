"""Reading LIGGGHTS input scripts and writing ``fix property/global`` lines.

The reader splits a script into commands exactly as LIGGGHTS 3.8.0 (``src/input.cpp``)
does: a line whose last non-blank character is ``&`` continues on the next line (the
``&`` is dropped, nothing is inserted, and this happens before comments are removed);
``#`` starts a comment unless it is inside single or double quotes; a word that starts
with a quote runs to the matching quote, which must be followed by a blank. Triple quotes
(``\"\"\"...\"\"\"``, possibly over several lines) are read as one word as in current LAMMPS,
and marked, because LIGGGHTS 3.8.0 refuses them. ``$x``/``${name}`` variables are not
expanded; commands that use them are marked.

On top of that, small parsers turn the commands epsd3 cares about into data:
``fix ... property/global`` (:func:`parse_property_fix`), ``pair_style gran``
(:func:`parse_pair_style`), ``fix ... wall/gran`` (:func:`parse_wall_gran`) and
:func:`parse_contact_model` for the model keywords both share. They raise
:class:`~epsd3.errors.ParseError` with LIGGGHTS' own message for what LIGGGHTS refuses,
including unknown keywords.
"""

from __future__ import annotations

import itertools
import os
import re
import stat
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from epsd3.errors import ParseError, UnsupportedError
from epsd3.material.properties import LIGGGHTS_ROLLING_STIFFNESS, STYLES, PropertyRegistry

__all__ = [
    "LIGGGHTS_MODELS",
    "MAX_ATOMS",
    "MAX_ATOM_TYPES",
    "MAX_SCRIPT_BYTES",
    "Command",
    "ContactModel",
    "PropertyFix",
    "ScriptFileError",
    "WallGran",
    "c_atoi",
    "decode_script",
    "liggghts_float",
    "liggghts_int",
    "parse_contact_model",
    "parse_pair_style",
    "parse_property_fix",
    "parse_script",
    "parse_wall_gran",
    "read_script",
    "read_script_bytes",
    "registry_from_script",
    "registry_to_text",
    "scan_script",
    "type_bounds",
]

_BLANK = " \t\n\v\f\r"
_TRIPLE = '"""'


@dataclass(frozen=True)
class Command:
    """One command of an input script.

    Attributes
    ----------
    name : str
        The command word (``"fix"``, ``"pair_style"``, ...).
    args : tuple of str
        The following words, quotes removed.
    line : int
        1-based line on which the command starts.
    text : str
        The command as LIGGGHTS sees it: continuation lines joined, comment kept out.
    path : str or None
        The script's file name.
    substitutes : bool
        The command contains ``$`` variables (outside quotes), which epsd3 does not expand.
    triple_quoted : bool
        The command uses triple quotes, which LIGGGHTS 3.8.0 does not support.
    """

    name: str
    args: tuple[str, ...]
    line: int
    text: str
    path: str | None = None
    substitutes: bool = False
    triple_quoted: bool = False

    def error(self, message: str) -> ParseError:
        """A :class:`ParseError` for this command, with path, line and text."""
        return ParseError(message, path=self.path, line=self.line, text=self.text)

    def unsupported(self, message: str) -> UnsupportedError:
        """An :class:`UnsupportedError` for this command: epsd3 does not follow it."""
        return UnsupportedError(message, path=self.path, line=self.line, text=self.text)

    def to_float(self, word: str) -> float:
        """:func:`liggghts_float` of a word of this command; ParseError if not a number."""
        try:
            return liggghts_float(word)
        except ValueError as exc:
            raise self.error(f"{exc}: {word!r}") from None

    def to_int(self, word: str) -> int:
        """:func:`liggghts_int` of a word of this command; ParseError if not an integer."""
        try:
            return liggghts_int(word)
        except ValueError as exc:
            raise self.error(f"{exc}: {word!r}") from None


#: Largest script (or included file) read, in bytes; real decks are a few kB.
MAX_SCRIPT_BYTES = 16 * 1024 * 1024
#: Most atom types epsd3 follows (its per-type-pair tables hold ntypes^2 values each).
MAX_ATOM_TYPES = 10_000
#: Most atoms epsd3 creates in one scene (checked before anything is allocated).
MAX_ATOMS = 20_000_000


class ScriptFileError(ParseError):
    """A script or included file cannot be read (missing, a folder, too large, unreadable)."""


def read_script_bytes(path: str | os.PathLike[str], *, limit: int = MAX_SCRIPT_BYTES,
                      shown: str | None = None, line: int | None = None,
                      text: str | None = None, kind: str = "input script") -> bytes:
    """The bytes of a script file, refusing what cannot be a script before reading it all.

    Parameters
    ----------
    path : path-like
        The file.
    limit : int
        Largest size in bytes (:data:`MAX_SCRIPT_BYTES`).
    shown, line, text : optional
        File, line and command that asked for the file (``include``, ``jump``), for messages.
    kind : str
        What the file is, for messages (``"input script"``, ``"data file"``).

    Raises
    ------
    ScriptFileError
        Missing, a folder, unreadable, or larger than ``limit`` (also for endless devices such
        as ``/dev/zero``, which are read only up to the limit).
    """
    name = os.fspath(path)

    def fail(reason: str) -> ScriptFileError:
        return ScriptFileError(f"Cannot open {kind} {name}: {reason}", path=shown,
                               line=line, text=text)

    try:
        info = os.stat(name)
    except OSError as exc:
        raise fail(exc.strerror or type(exc).__name__) from None
    if stat.S_ISDIR(info.st_mode):
        raise fail("it is a folder")
    if stat.S_ISREG(info.st_mode) and info.st_size > limit:
        raise fail(f"{info.st_size} bytes, more than the {limit}-byte limit of epsd3")
    try:
        with open(name, "rb") as handle:
            data = handle.read(limit + 1)
    except OSError as exc:
        raise fail(exc.strerror or type(exc).__name__) from None
    if len(data) > limit:
        raise fail(f"more than the {limit}-byte limit of epsd3 (is it a script?)")
    return data


def decode_script(data: bytes) -> str:
    """Script bytes as text: UTF-8 if valid, else Latin-1 (one character per byte)."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return data.decode("latin-1")


def read_script(path: str | os.PathLike[str]) -> list[Command]:
    """Read the commands of a script file.

    Raises
    ------
    ParseError
        At the first malformed line (unbalanced quotes, quote not followed by a blank).
    """
    return parse_script(decode_script(read_script_bytes(path)), path=os.fspath(path))


def parse_script(text: str, *, path: str | None = None) -> list[Command]:
    """Split script text into commands; raise the first :class:`ParseError`."""
    commands, errors = scan_script(text, path=path)
    if errors:
        raise errors[0]
    return commands


def scan_script(text: str, *, path: str | None = None) -> tuple[list[Command], list[ParseError]]:
    """Split script text into commands, collecting malformed lines instead of raising.

    Parameters
    ----------
    text : str
        The script.
    path : str, optional
        File name for messages.

    Returns
    -------
    commands : list of Command
        Every well-formed, non-empty command in order.
    errors : list of ParseError
        One per malformed command (LIGGGHTS would stop at the first).
    """
    commands: list[Command] = []
    errors: list[ParseError] = []
    pending: tuple[int, str] | None = None  # an open triple quote waiting for more lines
    for start, logical in _logical_lines(text):
        if pending is not None:
            start, logical = pending[0], pending[1] + "\n" + logical
        stripped, open_triple, substitutes = _strip_comment(logical)
        if open_triple:
            pending = (start, logical)
            continue
        pending = None
        try:
            words = _split_words(stripped)
        except ValueError as exc:
            errors.append(ParseError(str(exc), path=path, line=start, text=logical))
            continue
        if words:
            commands.append(Command(
                words[0], tuple(words[1:]), start, stripped.strip(_BLANK), path,
                substitutes, _TRIPLE in stripped,
            ))
    if pending is not None:
        errors.append(ParseError("Unbalanced quotes in input line", path=path, line=pending[0],
                                 text=pending[1]))
    return commands, errors


def _logical_lines(text: str) -> Iterator[tuple[int, str]]:
    """Physical lines joined at trailing ``&`` (``Input::file``), with starting line number."""
    buf, start = "", 0
    physical = text.split("\n")
    if physical and physical[-1] == "":
        physical.pop()
    for number, raw in enumerate(physical, 1):
        if not buf:
            start = number
        line = raw.rstrip(_BLANK)
        if line.endswith("&") and number < len(physical):
            buf += line[:-1]
            continue
        yield start, buf + line
        buf = ""


def _strip_comment(line: str) -> tuple[str, bool, bool]:
    """Remove a ``#`` comment as ``Input::parse`` does.

    Returns the text before the comment, whether a triple quote is left open, and whether a
    ``$`` occurs outside quotes. The quote tracking is LIGGGHTS' own: any quote character
    outside the current quote switches to it (so ``"it's # x"`` keeps the ``#``).
    """
    quote = ""
    dollar = False
    i = 0
    while i < len(line):
        if line.startswith(_TRIPLE, i) and quote in ("", _TRIPLE):
            quote = "" if quote else _TRIPLE
            i += 3
            continue
        c = line[i]
        if quote == _TRIPLE:
            pass
        elif c == "#" and not quote:
            return line[:i], False, dollar
        elif c == quote:
            quote = ""
        elif c in "\"'":
            quote = c
        elif c == "$" and not quote:
            dollar = True
        i += 1
    return line, quote == _TRIPLE, dollar


def _split_words(line: str) -> list[str]:
    """Words of a comment-free line, as ``Input::nextword`` (plus triple quotes)."""
    words = []
    i, n = 0, len(line)
    while True:
        while i < n and line[i] in _BLANK:
            i += 1
        if i == n:
            return words
        if line.startswith(_TRIPLE, i):
            close, width = line.find(_TRIPLE, i + 3), 3
        elif line[i] in "\"'":
            close, width = line.find(line[i], i + 1), 1
        else:
            j = i
            while j < n and line[j] not in _BLANK:
                j += 1
            words.append(line[i:j])
            i = j
            continue
        if close < 0:
            raise ValueError("Unbalanced quotes in input line")
        end = close + width
        if end < n and line[end] not in _BLANK:
            raise ValueError("Input line quote not followed by whitespace")
        words.append(line[i + width:close])
        i = end


# ---------------------------------------------------------------------- numbers
_ATOF = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_ATOI = re.compile(r"[+-]?\d+")


def liggghts_float(word: str) -> float:
    """Read a number as LIGGGHTS' ``force->numeric`` does.

    Only digits, ``+ - . e E`` are allowed; the value is what C's ``atof`` reads, i.e. the
    longest leading number (``"0.5.3"`` is 0.5; ``"e"`` and ``""`` are 0.0).

    Raises
    ------
    ValueError
        With LIGGGHTS' message, for any other character.
    """
    if any(c not in "0123456789+-.eE" for c in word):
        raise ValueError("Expected floating point parameter in input script or data file")
    match = _ATOF.match(word)
    return float(match.group()) if match else 0.0


def liggghts_int(word: str) -> int:
    """Read an integer as LIGGGHTS' ``force->inumeric`` (``atoi`` of digits and signs).

    Raises
    ------
    ValueError
        With LIGGGHTS' message, for any other character.
    """
    if any(c not in "0123456789+-" for c in word):
        raise ValueError("Expected integer parameter in input script or data file")
    return c_atoi(word)


def c_atoi(word: str) -> int:
    """C's ``atoi``: the leading integer, 0 if there is none."""
    match = _ATOI.match(word.lstrip(_BLANK))
    return int(match.group()) if match else 0


def type_bounds(word: str, ntypes: int) -> tuple[int, int]:
    """Type range ``(lo, hi)`` of ``*``, ``i``, ``i*``, ``*j`` or ``i*j`` (``Force::bounds``).

    Not range-checked; LIGGGHTS requires ``1 <= lo`` and ``hi <= ntypes``.
    """
    if "*" not in word:
        return c_atoi(word), c_atoi(word)
    head, tail = word.split("*", 1)
    return (c_atoi(head) if head else 1), (c_atoi(tail) if tail else ntypes)


def _is_plain_number(word: str) -> bool:
    """True if ``word`` is a whole number token (``atof`` reads all of it)."""
    match = _ATOF.fullmatch(word)
    return match is not None


# ---------------------------------------------------------------------- property/global
@dataclass(frozen=True)
class PropertyFix:
    """The words of ``fix ID group property/global NAME STYLE [nCols] v1 v2 ...``.

    Attributes
    ----------
    fix_id, name, style : str
        ``style`` as written (possibly an alias or unknown; the registry judges it).
    n_cols : int or None
        For matrix styles.
    values : tuple of float
        As LIGGGHTS reads them (empty for an unknown style, which LIGGGHTS refuses first).
    line : int
    inexact : tuple of str
        Value words LIGGGHTS reads only partly (``"0.5.3"`` -> 0.5).
    """

    fix_id: str
    name: str
    style: str
    n_cols: int | None
    values: tuple[float, ...]
    line: int
    inexact: tuple[str, ...] = ()


def parse_property_fix(cmd: Command) -> PropertyFix:
    """Parse a ``fix ... property/global`` command (``FixPropertyGlobal`` constructor).

    Raises
    ------
    ParseError
        Too few words, or a value / nCols that is not a number.
    """
    args = cmd.args
    if len(args) < 6:
        raise cmd.error("Illegal fix property/global command, not enough arguments")
    fix_id, name, style = args[0], args[3], args[4]
    canonical = STYLES.get(style)
    if canonical is None:
        return PropertyFix(fix_id, name, style, None, (), cmd.line)
    matrix = canonical in ("matrix", "peratomtypepair")
    words = args[6:] if matrix else args[5:]
    values = tuple(cmd.to_float(w) for w in words)
    n_cols = cmd.to_int(args[5]) if matrix else None
    inexact = tuple(w for w in words if not _is_plain_number(w))
    return PropertyFix(fix_id, name, style, n_cols, values, cmd.line, inexact)


_HEADER = re.compile(r"^#\s*epsd3 property registry: create_box (\d+), units (\w+)", re.M)


def registry_to_text(registry: PropertyRegistry, *, liggghts_names: bool = False) -> str:
    """LIGGGHTS text of a registry; see :meth:`PropertyRegistry.to_liggghts`."""
    lines = [
        f"# epsd3 property registry: create_box {registry.ntypes}, units {registry.units}"
    ]
    lines += ["soft_particles yes"] * registry.soft_particles
    lines += ["hard_particles yes"] * registry.hard_particles
    used = {p.fix_id for p in registry if p.fix_id}
    free = (f"m{k}" for k in itertools.count(1) if f"m{k}" not in used)
    for prop in registry:
        name = prop.name
        if liggghts_names and name == "coeffRollingStiffness" and prop.layout == "scalar":
            if LIGGGHTS_ROLLING_STIFFNESS in registry:
                registry.rolling_stiffness()  # raises PropertyError if the two differ
                continue
            name = LIGGGHTS_ROLLING_STIFFNESS
        lines.append(prop.fix_line(prop.fix_id or next(free), name))
    return "\n".join(lines) + "\n"


def registry_from_script(source: str | os.PathLike[str]) -> PropertyRegistry:
    """A registry from script text or file; see :meth:`PropertyRegistry.from_liggghts`.

    ``source`` is a file name if it is path-like, names an existing file, or is one word
    without blanks or newlines (a mistyped file name then raises :class:`ScriptFileError`
    instead of being read as script text); anything else is script text.
    """
    if isinstance(source, os.PathLike) or ("\n" not in source and (
            Path(source).is_file() or not any(c in _BLANK for c in source.strip()))):
        path: str | None = os.fspath(source)
        text = decode_script(read_script_bytes(source))
    else:
        path, text = None, source
    commands = parse_script(text, path=path)
    boxes = [c for c in commands if c.name == "create_box"]
    units = [c for c in commands if c.name == "units"]
    header = _HEADER.search(text)
    if boxes:
        ntypes = boxes[0].to_int(boxes[0].args[0]) if boxes[0].args else 0
    elif header:
        ntypes = int(header.group(1))
    else:
        raise ParseError(
            "no create_box command, so the number of atom types is unknown; add "
            "`create_box N region` (or the header line written by to_liggghts())",
            path=path,
        )
    unit = units[0].args[0] if units and units[0].args else (header.group(2) if header else "lj")
    registry = PropertyRegistry(ntypes, unit)
    for cmd in commands:
        if cmd.name in ("soft_particles", "hard_particles") and cmd.args:
            setattr(registry, cmd.name, cmd.args[0] == "yes")
        elif cmd.name == "fix" and len(cmd.args) > 2 and cmd.args[2] == "property/global":
            if cmd.substitutes:
                raise cmd.error("epsd3 does not expand $ variables in property values")
            pf = parse_property_fix(cmd)
            registry.set(pf.name, pf.style, pf.values, n_cols=pf.n_cols, fix_id=pf.fix_id,
                         line=pf.line)
        elif cmd.name == "unfix" and cmd.args:
            for prop in registry:
                if prop.fix_id == cmd.args[0]:
                    registry.remove(prop.name)
    return registry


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
#: on/off settings each sub-model registers (``registerSettings``), with their defaults.
_SETTINGS: dict[tuple[str, str], dict[str, bool]] = {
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
    """

    normal: str | None
    tangential: str | None
    cohesion: str | None
    rolling: str | None
    surface: str = "default"
    settings: tuple[tuple[str, bool], ...] = ()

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
        return any(_SETTINGS.get(sm, {}).get(name, False) for sm in self.submodels)

    def describe(self) -> str:
        """The model words as they would be written in a script."""
        words = [f"{s} {k}" for s, k in self.submodels if (s, k) != ("surface", "default")]
        words += [f"{k} {'on' if v else 'off'}" for k, v in self.settings]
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
    cmd: Command, model: ContactModel, words: tuple[str, ...], prefix: str = ""
) -> ContactModel:
    """Parse on/off keywords as ``Settings::parseArguments``.

    When a sub-model is not tabulated here (a LIGGGHTS model epsd3 does not implement),
    any ``keyword on|off`` pair is accepted unchecked.
    """
    known: dict[str, bool] = {}
    complete = True
    for sm in model.submodels:
        table = _SETTINGS.get(sm)
        complete &= table is not None
        known |= table or {}
    out = []
    i = 0
    while i < len(words):
        key = words[i]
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
                        model.surface, tuple(out))


def parse_pair_style(cmd: Command) -> ContactModel:
    """The contact model of ``pair_style gran ...``.

    Raises
    ------
    ParseError
        For anything LIGGGHTS refuses: invalid model, unknown keyword or value.
    """
    if not cmd.args or cmd.args[0] != "gran":
        raise cmd.error(f"pair_style {' '.join(cmd.args[:1])} is not 'gran'")
    words = cmd.args[1:]
    model, used = parse_contact_model(cmd, words)
    return _parse_settings(cmd, model, words[used:])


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


def parse_wall_gran(cmd: Command, ntypes: int) -> WallGran:
    """Parse ``fix ID group wall/gran <model words> <wall words> <settings>``.

    Follows ``FixWallGran::FixWallGran``: model words, then wall keywords (``primitive type T
    STYLE args``, ``mesh n_meshes N meshes ...``, ``shear dim v``, ``store_force yes|no``,
    ...), then the model's on/off settings.

    Parameters
    ----------
    cmd : Command
    ntypes : int
        The ``create_box`` count, for the wall type check.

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
            n_meshes = c_atoi(words[i + 1])
            i += 2
        elif key == "meshes":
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
    model = _parse_settings(cmd, model, words[i:], prefix)
    if primitive is None and not mesh:
        raise cmd.error(f"{prefix}Need to use define style 'mesh' or 'primitive'")
    if mesh and not meshes:
        raise cmd.error(f"{prefix}Need to provide the number and a list of meshes by using "
                        f"'n_meshes' and 'meshes'")
    return WallGran(fix_id, model, wall_type, primitive, prim_args, meshes, shear, cmd.line)
