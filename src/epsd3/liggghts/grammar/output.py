"""Judges of thermo output and restart files.

``thermo``, ``thermo_style``, ``thermo_modify`` (``src/thermo.cpp``), ``restart``,
``write_restart``, ``read_restart`` and ``write_data``. A thermo column that names a compute
or fix is state.
"""

from __future__ import annotations

from epsd3.cnumber import atoi
from epsd3.dem.energy import VALUE_NAMES
from epsd3.lexer import Command
from epsd3.liggghts.grammar.words import (
    STATE,
    YES_NO,
    Judge,
    World,
    at_least,
    exact,
    illegal_text,
    inumeric,
    judge_word,
    options,
    refusal,
)

__all__ = ["JUDGES", "LEDGER_KEYWORDS", "THERMO_KEYWORDS"]

#: ``thermo_style custom`` keywords of epsd3's energy ledger (``docs/energy.md``): ``epsd3
#: run`` prints them, LIGGGHTS 3.8.0 refuses them.
LEDGER_KEYWORDS = frozenset(f"ledger_{name}" for name in VALUE_NAMES)


def _thermo(cmd: Command, world: World) -> bool:
    """``thermo N`` (inumeric, >= 0) or ``thermo v_name``."""
    exact(cmd, ("s",), "Illegal thermo command")
    if not cmd.args[0].startswith("v_") and inumeric(cmd, cmd.args[0]) < 0:
        raise refusal(cmd, "Illegal thermo command")
    return True


#: ``Thermo::parse_fields`` keywords of LIGGGHTS 3.8.0 (no pe, temp or press).
THERMO_KEYWORDS = frozenset({
    "step", "elapsed", "elaplong", "dt", "time", "cpu", "tpcpu", "spcpu", "cpuremain", "part",
    "cu", "atoms", "ke", "erotate", "vol", "density", "lx", "ly", "lz", "xlo", "xhi", "ylo",
    "yhi", "zlo", "zhi", "xy", "xz", "yz", "xlat", "ylat", "zlat", "fmax", "fnorm", "cella",
    "cellb", "cellc", "cellalpha", "cellbeta", "cellgamma",
})


def _thermo_style(cmd: Command, world: World) -> bool:
    """``thermo_style one|multi`` (later words ignored) or ``custom keywords``.

    ``c_``/``f_`` columns depend on what the compute or fix computes: False. ``v_name``
    must be an equal-style variable (state) and cannot be indexed. The ``ledger_*``
    keywords of epsd3's energy ledger are refused as LIGGGHTS refuses them, with a note,
    unless the world is epsd3's (``epsd3 run``).
    """
    at_least(cmd, 1, "Illegal thermo_style command")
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
        elif word in LEDGER_KEYWORDS and not world.epsd3:
            raise refusal(cmd, f"Invalid keyword in thermo_style custom command ({word} is a "
                               "keyword of epsd3's energy ledger: `epsd3 run` prints it, "
                               "LIGGGHTS 3.8.0 does not know it)")
        elif word not in THERMO_KEYWORDS and word not in LEDGER_KEYWORDS:
            raise refusal(cmd, "Invalid keyword in thermo_style custom command")
    return judged


def _thermo_modify(cmd: Command, world: World) -> bool:
    """``thermo_modify lost|norm|flush|line|format ...`` (``Thermo::modify_params``)."""
    illegal = illegal_text(cmd, 1)
    args = cmd.args
    choices = {"lost": frozenset({"ignore", "warn", "error"}), "norm": YES_NO,
               "flush": YES_NO, "line": frozenset({"one", "multi"})}
    judged = True
    i = 0
    while i < len(args):
        key = args[i]
        if key in choices:
            at_least(cmd, i + 2, illegal)
            judge_word(cmd, choices[key], args[i + 1], illegal)
            i += 2
        elif key == "format":
            at_least(cmd, i + 3, illegal)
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


def _restart(cmd: Command, world: World) -> bool:
    """``restart 0`` or ``restart N|v_name file [file2]``."""
    illegal = illegal_text(cmd, 1)
    every = None if cmd.args[0].startswith("v_") else inumeric(cmd, cmd.args[0])
    if every == 0:
        if len(cmd.args) != 1:
            raise refusal(cmd, illegal)
    elif len(cmd.args) not in (2, 3):
        raise refusal(cmd, illegal)
    return True


def _write_restart(cmd: Command, world: World) -> bool:
    """``write_restart file [region ID]``."""
    if len(cmd.args) not in (1, 3):
        raise refusal(cmd, "Illegal write_restart command")
    if len(cmd.args) == 3 and cmd.args[1] != "region":
        raise refusal(cmd, "Write_restart expects keyword 'region'")
    return True


def _read_restart(cmd: Command, world: World) -> bool:
    """``read_restart file`` (one word; the file itself is the checker's)."""
    if len(cmd.args) != 1:
        raise refusal(cmd, "Illegal read_restart command")
    return True


def _write_data(cmd: Command, world: World) -> bool:
    """``write_data file [pair ii|ij] [tag_offset N]``."""
    illegal = illegal_text(cmd, 1)
    options(cmd, 1, {"pair": (frozenset({"ii", "ij"}),), "tag_offset": ("s",)}, illegal)
    return True


#: The judges of the thermo and restart commands.
JUDGES: tuple[Judge, ...] = (
    Judge("", ("thermo",), _thermo),
    Judge("", ("thermo_style",), _thermo_style),
    Judge("", ("thermo_modify",), _thermo_modify),
    Judge("", ("restart",), _restart),
    Judge("", ("write_restart",), _write_restart),
    Judge("", ("read_restart",), _read_restart),
    Judge("", ("write_data",), _write_data),
)
