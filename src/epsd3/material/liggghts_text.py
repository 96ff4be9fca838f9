"""The property/global tables as LIGGGHTS text, both ways.

:func:`registry_to_text` writes a :class:`~epsd3.material.properties.PropertyRegistry` as the
``fix ... property/global`` lines of a LIGGGHTS script, and :func:`registry_from_script` reads
one back from script text or a file (the two behind
:meth:`~epsd3.material.properties.PropertyRegistry.to_liggghts` and
:meth:`~epsd3.material.properties.PropertyRegistry.from_liggghts`). :func:`parse_property_fix`
reads the words of one ``fix ... property/global`` command as LIGGGHTS'
``FixPropertyGlobal`` constructor does; the script runner and ``epsd3 check`` use it too.

The text is split by the one lexer, :mod:`epsd3.lexer`.
"""

from __future__ import annotations

import itertools
import os
import re
from dataclasses import dataclass
from pathlib import Path

from epsd3.errors import ParseError
from epsd3.laws.rolling import LIGGGHTS_ROLLING_STIFFNESS
from epsd3.lexer import (
    BLANK,
    Command,
    decode_script,
    is_exact_float,
    parse_script,
    read_script_bytes,
)
from epsd3.material.properties import PropertyRegistry
from epsd3.material.table import STYLES

__all__ = ["PropertyFix", "parse_property_fix", "registry_from_script", "registry_to_text"]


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
    inexact = tuple(w for w in words if not is_exact_float(w))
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
    without blanks or newlines (a mistyped file name then raises
    :class:`~epsd3.errors.ScriptFileError` instead of being read as script text); anything
    else is script text.
    """
    if isinstance(source, os.PathLike) or ("\n" not in source and (
            Path(source).is_file() or not any(c in BLANK for c in source.strip()))):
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
