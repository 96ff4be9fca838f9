"""Judges of ``region`` and its styles.

``region ID style ...`` or ``region ID delete`` (``Domain::add_region``), the keywords of
``Region::options`` and the styles ``block``, ``prism``, ``cylinder``, ``sphere``, ``cone``
and ``plane`` (their bounds read as LIGGGHTS reads them: numbers, ``INF``, ``EDGE``).
"""

from __future__ import annotations

from typing import NamedTuple

from epsd3.lexer import Command
from epsd3.liggghts.grammar.seeds import random_seed
from epsd3.liggghts.grammar.words import (
    Judge,
    World,
    at_least,
    illegal_text,
    judge_word,
    numeric,
    refusal,
    styled,
)

__all__ = ["DEFAULT_SEED", "JUDGES", "RegionOptions", "region_options"]

#: The seed of a region's ``RanPark`` without ``seed`` (``Region::options``).
DEFAULT_SEED = 3012211


def _region(cmd: Command, world: World) -> bool:
    """``region ID style args`` or ``region ID delete`` (``Domain::add_region``)."""
    if len(cmd.args) < 2:
        raise refusal(cmd, "Illegal region command")
    if cmd.args[1] == "delete":
        if len(cmd.args) != 2:
            raise refusal(cmd, "Illegal region command")
        return True
    return styled(cmd, world, "region", cmd.args[1], "Invalid region style")


class RegionOptions(NamedTuple):
    """The keywords of ``Region::options`` as LIGGGHTS reads them.

    Attributes
    ----------
    interior : bool
        ``side in`` (the default) or ``side out``.
    lattice_units : bool
        ``units lattice`` (the bounds scaled by the lattice spacings) or ``units box`` (the
        default in LIGGGHTS 3.8.0).
    seed : int
        The seed of the region's own ``RanPark`` (``seed S``; 3012211 by default).
    volume_limit : float
        ``volume_limit V`` (m^3): the least volume ``Region::volume_mc`` accepts (1e-10).
    dynamic : bool
        Whether ``move`` or ``rotate`` was given.
    """

    interior: bool = True
    lattice_units: bool = False
    seed: int = DEFAULT_SEED
    volume_limit: float = 1.0e-10
    dynamic: bool = False


def region_options(cmd: Command, first: int) -> RegionOptions:
    """``Region::options`` from word ``first`` (``units``, ``side``, ``move``, ``rotate``,
    ``seed``, ``volume_limit``); the variables of move and rotate must exist (state)."""
    illegal = illegal_text(cmd)
    args = cmd.args
    if first > len(args):
        raise refusal(cmd, illegal)  # options() is called with a negative count
    i = first
    rotation: list[float] = []
    found: dict[str, bool | int | float] = {}
    while i < len(args):
        key = args[i]
        if key in ("units", "side", "seed", "volume_limit"):
            at_least(cmd, i + 2, illegal)
            if key == "units":
                judge_word(cmd, frozenset({"box", "lattice"}), args[i + 1], illegal)
                found["lattice_units"] = args[i + 1] == "lattice"
            elif key == "side":
                judge_word(cmd, frozenset({"in", "out"}), args[i + 1], illegal)
                found["interior"] = args[i + 1] == "in"
            elif key == "seed":
                found["seed"] = random_seed(cmd, args[i + 1])
            else:
                found["volume_limit"] = numeric(cmd, args[i + 1])
            i += 2
        elif key == "move":
            at_least(cmd, i + 4, illegal)
            if any(w != "NULL" and not w.startswith("v_") for w in args[i + 1:i + 4]):
                raise refusal(cmd, illegal)
            found["dynamic"] = True
            i += 4
        elif key == "rotate":
            at_least(cmd, i + 8, illegal)
            if not args[i + 1].startswith("v_"):
                raise refusal(cmd, illegal)
            rotation = [numeric(cmd, w) for w in args[i + 2:i + 8]]
            found["dynamic"] = True
            i += 8
        else:
            raise refusal(cmd, illegal)
    if rotation and _norm2(rotation[3:]) == 0.0:
        raise refusal(cmd, "Region cannot have 0 length rotation vector")
    return RegionOptions()._replace(**found)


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
    return numeric(cmd, word)


def _ordered(pairs: list[tuple[float | None, float | None]], strict: bool) -> bool | None:
    """Whether every (lo, hi) is ordered; None when an EDGE against a number decides."""
    known = True
    for lo, hi in pairs:
        if lo is None or hi is None:
            known &= lo is None and hi is None
        elif lo > hi or (strict and lo == hi):
            return False
    return True if known else None


def _region_box(cmd: Command, world: World) -> bool:
    """``region ID block xlo xhi ylo yhi zlo zhi`` and ``prism ... xy xz yz``."""
    prism = cmd.args[1] == "prism"
    region_options(cmd, 11 if prism else 8)
    bounds = [_bound(cmd, w, -1 if k % 2 == 0 else 1) for k, w in enumerate(cmd.args[2:8])]
    pairs = list(zip(bounds[0::2], bounds[1::2], strict=True))
    ordered = _ordered(pairs, strict=prism)
    if prism:
        tilts = [numeric(cmd, w) for w in cmd.args[8:11]]
        # a tilt along a dimension that is INF on both sides is refused
        infinite = [lo == -_BIG and hi == _BIG for lo, hi in pairs]
        uses = ((0, 1), (0, 2), (1, 2))
        if ordered is False or any(t != 0.0 and (infinite[a] or infinite[b])
                                   for t, (a, b) in zip(tilts, uses, strict=True)):
            raise refusal(cmd, "Illegal region prism command")
    elif ordered is False:
        raise refusal(cmd, "Illegal region block command")
    return ordered is True


def _region_cylinder(cmd: Command, world: World) -> bool:
    """``region ID cylinder x|y|z c1 c2 radius lo hi``; radius > 0 (or a variable)."""
    region_options(cmd, 8)
    args = cmd.args
    if args[2] not in ("x", "y", "z"):
        raise refusal(cmd, "Illegal region cylinder command")
    numeric(cmd, args[3])
    numeric(cmd, args[4])
    radius = None if args[5].startswith("v_") else numeric(cmd, args[5])
    _bound(cmd, args[6], -1)
    _bound(cmd, args[7], 1)
    if radius is not None and radius <= 0.0:
        raise refusal(cmd, "Illegal region cylinder command")
    return radius is not None  # a variable radius is judged when it is evaluated


def _region_sphere(cmd: Command, world: World) -> bool:
    """``region ID sphere x y z radius``; radius >= 0 (or a variable)."""
    region_options(cmd, 6)
    for word in cmd.args[2:5]:
        numeric(cmd, word)
    if cmd.args[5].startswith("v_"):
        return False  # judged when the variable is evaluated
    if numeric(cmd, cmd.args[5]) < 0.0:
        raise refusal(cmd, "Illegal region sphere command")
    return True


def _region_cone(cmd: Command, world: World) -> bool:
    """``region ID cone x|y|z c1 c2 radlo radhi lo hi`` (``RegCone``): its axis message is
    the cylinder's; the upper end is read as INF/EDGE whenever the lower one is EDGE. The
    radius and length checks are judged here in box units with the ends given as numbers
    (else the dry run judges them: they come after the box check and the scaling)."""
    options = region_options(cmd, 9)
    args = cmd.args
    if args[2] not in ("x", "y", "z"):
        raise refusal(cmd, "Illegal region cylinder command")
    numeric(cmd, args[3])
    numeric(cmd, args[4])
    radiuslo, radiushi = numeric(cmd, args[5]), numeric(cmd, args[6])
    lo = _bound(cmd, args[7], -1)
    hi = None if args[8] == "INF" or args[7] == "EDGE" else numeric(cmd, args[8])
    if options.lattice_units or "INF" in args[7:9] or "EDGE" in args[7:9]:
        return False
    if radiuslo < 0.0 or radiushi < 0.0 or (radiuslo == 0.0 and radiushi == 0.0):
        raise refusal(cmd, "Illegal radius in region cone command")
    if hi == lo:
        raise refusal(cmd, "Illegal cone length in region cone command")
    return True


def _region_plane(cmd: Command, world: World) -> bool:
    """``region ID plane px py pz nx ny nz``; the normal must not be zero."""
    region_options(cmd, 8)
    values = [numeric(cmd, w) for w in cmd.args[2:8]]
    if _norm2(values[3:]) == 0.0:
        raise refusal(cmd, "Illegal region plane command")
    return True


#: The judges of ``region`` and its styles.
JUDGES: tuple[Judge, ...] = (
    Judge("", ("region",), _region),
    Judge("region", ("block", "prism"), _region_box),
    Judge("region", ("cylinder",), _region_cylinder),
    Judge("region", ("sphere",), _region_sphere),
    Judge("region", ("cone",), _region_cone),
    Judge("region", ("plane",), _region_plane),
)
