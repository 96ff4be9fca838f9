"""Thermo output: ``thermo``, ``thermo_style`` and ``thermo_modify``, and the rows they make.

Mirrors LIGGGHTS 3.8.0's ``src/thermo.cpp``: the keywords (``step elapsed elaplong dt time
cpu atoms ke vol lx ly lz xlo xhi ylo yhi zlo zhi``, ``c_ID``, ``c_ID[N]``, ``f_ID[N]`` of the
fixes with a global vector, ``v_name``, ``v_name[N]``), ``thermo_style one|custom``,
``thermo_modify format|norm|lost|flush|line``,
the header and the formats (``%8d`` and ``%14.8g`` unless modified) and the ``norm`` of
extensive values. epsd3 adds the ``ledger_*`` keywords of its energy ledger
(:data:`~epsd3.liggghts.grammar.output.LEDGER_KEYWORDS`, in J: ``ledger_rolling_slip``,
``ledger_residual``, ...), which turn the ledger on for the run; LIGGGHTS refuses them.
``thermo N`` or ``thermo v_name`` sets when rows are written
(:mod:`epsd3.liggghts.commands.run` writes them).
"""

from __future__ import annotations

import re
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from epsd3.cnumber import atoi
from epsd3.errors import ParseError, UnsupportedError
from epsd3.lexer import Command
from epsd3.liggghts.commands import computes, fixes
from epsd3.liggghts.commands.common import SUBSET, Handler, csum
from epsd3.liggghts.commands.run_settings import step_size
from epsd3.liggghts.dump import parse_format_word
from epsd3.liggghts.grammar.output import LEDGER_KEYWORDS

if TYPE_CHECKING:
    from epsd3.liggghts.script import ScriptRunner

#: Thermo keyword -> (LIGGGHTS' column header, its type: "bigint" or "float").
THERMO_NAMES = {
    "step": ("Step", "bigint"), "elapsed": ("Elapsed", "bigint"),
    "elaplong": ("Elaplong", "bigint"), "dt": ("Dt", "float"), "time": ("Time", "float"),
    "cpu": ("CPU", "float"), "atoms": ("Atoms", "bigint"), "ke": ("KinEng", "float"),
    "vol": ("Volume", "float"), "lx": ("Lx", "float"), "ly": ("Ly", "float"),
    "lz": ("Lz", "float"), "xlo": ("Xlo", "float"), "xhi": ("Xhi", "float"),
    "ylo": ("Ylo", "float"), "yhi": ("Yhi", "float"), "zlo": ("Zlo", "float"),
    "zhi": ("Zhi", "float"),
}


@dataclass
class ThermoSettings:
    """What ``thermo``, ``thermo_style`` and ``thermo_modify`` set (LIGGGHTS' defaults)."""

    keywords: tuple[str, ...] = ("step", "atoms", "ke", "cpu")
    every: int = 0
    every_variable: str | None = None
    format_int: str | None = None
    format_float: str | None = None
    format_column: dict[int, str] = field(default_factory=dict)
    norm: bool | None = None
    lost: str = "ignore"


class Column(NamedTuple):
    """One thermo column: header, type ("bigint" or "float"), value now, extensive."""

    header: str
    kind: str
    value: Callable[[], float | int]
    extensive: bool


def thermo(runner: ScriptRunner, cmd: Command) -> None:
    """``thermo N`` or ``thermo v_name``: every N steps (0: first and last) or when due."""
    if len(cmd.args) != 1:
        raise cmd.error("Illegal thermo command")
    if cmd.args[0].startswith("v_"):
        runner.thermo.every, runner.thermo.every_variable = 0, cmd.args[0][2:]
    else:
        n = cmd.to_int(cmd.args[0])
        if n < 0:
            raise cmd.error("Illegal thermo command")
        runner.thermo.every, runner.thermo.every_variable = n, None


def thermo_style(runner: ScriptRunner, cmd: Command) -> None:
    """``thermo_style one`` or ``thermo_style custom KEYWORDS``."""
    args = cmd.args
    if not args:
        raise cmd.error("Illegal thermo_style command")
    if args[0] == "one" and len(args) == 1:
        keywords: tuple[str, ...] = ("step", "atoms", "ke", "cpu")
    elif args[0] == "custom" and len(args) > 1:
        keywords = args[1:]
    elif args[0] == "multi":
        raise cmd.unsupported("thermo_style multi is " + SUBSET + " (use one or custom)")
    else:
        raise cmd.error("Illegal thermo_style command")
    for w in keywords:
        if w in THERMO_NAMES or w in LEDGER_KEYWORDS:
            continue
        m = re.match(r"^([cfv])_([^\[]+)(?:\[(\d+)\])?$", w)
        if m is None:
            raise cmd.unsupported(f"thermo_style keyword {w!r} is {SUBSET} or invalid")
        kind, ref, idx = m.group(1), m.group(2), m.group(3)
        if kind == "f":
            rec = runner.fixes.get(ref)
            if rec is None:
                raise cmd.error("Could not find thermo custom fix ID")
            size = len(rec.data.get("vector", ()))
            if idx is None or not 1 <= int(idx) <= size:
                raise cmd.unsupported(f"thermo_style {w}: fix {ref} offers no such value in "
                                      "epsd3 (f_ID[i] of fix check/timestep/gran only)")
        if kind == "c":
            comp = computes.find(runner, ref)
            if comp is None:
                raise cmd.error("Could not find thermo custom compute ID")
            offers = computes.style_of(comp)
            if idx is None and not offers.scalar(comp):
                raise cmd.error("Thermo compute does not compute scalar")
            if idx is not None and not 1 <= int(idx) <= offers.vector(comp):
                raise cmd.error("Thermo compute vector is accessed out-of-range or the "
                                "compute does not compute a vector")
    runner.thermo.keywords = tuple(keywords)


def thermo_modify(runner: ScriptRunner, cmd: Command) -> None:
    """``thermo_modify format int|float|N F``, ``norm``, ``lost``, ``flush``, ``line one``."""
    args, i = cmd.args, 0
    if not args:
        raise cmd.error("Illegal thermo_modify command")
    th = runner.thermo
    while i < len(args):
        key = args[i]
        if key == "format" and i + 2 < len(args):
            which, fmt = args[i + 1], args[i + 2]
            try:
                if which == "int":
                    if "d" not in fmt:
                        raise cmd.error("Thermo_modify int format does not contain d "
                                        "character")
                    parse_format_word(fmt, True)
                    th.format_int = fmt
                elif which == "float":
                    parse_format_word(fmt, False)
                    th.format_float = fmt
                else:
                    col = atoi(which)  # atoi, as Thermo::modify_params
                    if not 1 <= col <= len(th.keywords):
                        raise cmd.error("Illegal thermo_modify command")
                    th.format_column[col - 1] = fmt
            except ValueError as exc:  # LIGGGHTS takes any format text here
                raise cmd.unsupported(f"thermo_modify format: {exc}") from None
            i += 3
        elif key == "norm" and i + 1 < len(args) and args[i + 1] in ("yes", "no"):
            th.norm, i = args[i + 1] == "yes", i + 2
        elif key == "lost" and i + 1 < len(args) and args[i + 1] in ("ignore", "warn",
                                                                     "error"):
            th.lost, i = args[i + 1], i + 2
        elif key == "flush" and i + 1 < len(args) and args[i + 1] in ("yes", "no"):
            i += 2
        elif key == "line" and i + 1 < len(args) and args[i + 1] in ("one", "multi"):
            if args[i + 1] == "multi":
                raise cmd.unsupported("thermo_modify line multi is " + SUBSET)
            i += 2
        else:
            raise cmd.unsupported(f"thermo_modify keyword {key!r} is {SUBSET} or malformed")


def keyword_value(runner: ScriptRunner, name: str) -> float | int:
    """The value of a :data:`THERMO_NAMES` keyword now (SI units; KeyError without a box)."""
    step = runner.now()
    if name == "step":
        return step
    if name in ("elapsed", "elaplong"):
        return step - runner.window[0] if runner.window else 0
    if name == "dt":
        return step_size(runner)
    if name == "time":
        return runner.atime + (step - runner.atimestep) * step_size(runner)
    if name == "cpu":
        if runner.window is None or step == runner.window[0]:
            return 0.0
        return time.perf_counter() - runner.run_start
    if name == "atoms":
        return runner.p.n
    if name == "ke":
        v = runner.p.v
        return csum(runner.p.mass * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2])) * 0.5
    if runner.box_lo is None or runner.box_hi is None:
        raise KeyError(name)
    prd = runner.box_hi - runner.box_lo
    if name == "vol":
        return float(prd[0] * prd[1]) if runner.dimension == 2 else float(
            prd[0] * prd[1] * prd[2])
    if name in ("lx", "ly", "lz"):
        return float(prd["xyz".index(name[1])])
    d = "xyz".index(name[0])
    return float(runner.box_lo[d] if name.endswith("lo") else runner.box_hi[d])


def columns(runner: ScriptRunner) -> list[Column]:
    """The columns of ``thermo_style``, whose values are read at each output."""
    out = []
    for w in runner.thermo.keywords:
        if w in LEDGER_KEYWORDS:  # the value accumulated since the run's setup, J
            name = w.removeprefix("ledger_")
            out.append(Column(w, "float", (lambda n=name: runner.sim.energy.value(n)), True))
            continue
        if w in THERMO_NAMES:
            head, kind = THERMO_NAMES[w]
            out.append(Column(head, kind, (lambda w=w: keyword_value(runner, w)), w == "ke"))
            continue
        kind, ref = w[0], w[2:]
        head = ref[:8]
        m = re.match(r"^([^\[]+)(?:\[(\d+)\])?$", ref)
        assert m is not None
        name, idx = m.group(1), m.group(2)
        if kind == "c":
            comp = computes.find(runner, name)
            if comp is None:
                raise ParseError("Could not find thermo compute ID " + name)
            ext = computes.style_of(comp).extensive(comp)
            index = None if idx is None else int(idx)
            out.append(Column(head, "float",
                              (lambda c=comp, k=index: computes.value(runner, c, k)), ext))
        elif kind == "f":  # extensive, as fix check/timestep/gran's extvector = 1
            rec = runner.fixes.get(name)
            if rec is None or "vector" not in rec.data:  # unfixed or replaced since
                raise ParseError("Could not find thermo fix ID " + name)
            out.append(Column(head, "float", (lambda n=name, k=int(idx): fixes.fix_vector(
                runner, n, k)), True))
        else:
            if name not in runner.variables:
                raise ParseError("Could not find thermo variable name " + name)
            if idx is not None:
                out.append(Column(head, "float", (lambda n=name, k=int(idx): float(
                    np.asarray(runner.variables.evaluate(n, runner))[_index_of_id(runner, k)])),
                    False))
            else:
                out.append(Column(head, "float",
                                  (lambda n=name: runner.variables.evaluate(n, runner)), False))
    return out


def uses_ledger(runner: ScriptRunner) -> bool:
    """True when ``thermo_style`` asks for a ``ledger_*`` keyword (the run keeps the ledger)."""
    return any(w in LEDGER_KEYWORDS for w in runner.thermo.keywords)


def _index_of_id(runner: ScriptRunner, atom_id: int) -> int:
    hits = np.flatnonzero(runner.p.id == atom_id)
    if hits.size == 0:
        raise ParseError(f"thermo: no atom with ID {atom_id}")
    return int(hits[0])


def column_formats(runner: ScriptRunner, fields: list[Column]) -> list[str]:
    """The C format of each column (``thermo_modify format`` or the defaults)."""
    th, out = runner.thermo, []
    for k, (_, kind, _, _) in enumerate(fields):
        if k in th.format_column:
            fmt = th.format_column[k]
        elif kind == "float":
            fmt = th.format_float or "%14.8g"
        else:
            fmt = th.format_int or "%8d"
        try:
            out.append(parse_format_word(fmt, kind != "float"))
        except ValueError as exc:  # LIGGGHTS prints whatever C makes of it
            raise UnsupportedError(f"thermo format for column {k + 1}: {exc}") from None
    return out


def write_row(runner: ScriptRunner, fields: list[Column], formats: list[str],
              rows: list[tuple]) -> None:
    """Append the values now to ``rows`` and write them to the log (``norm`` applied)."""
    norm = runner.thermo.norm if runner.thermo.norm is not None else False
    natoms = runner.p.n
    values = []
    for (_, kind, fn, extensive) in fields:
        v = fn()
        if kind == "float":
            v = float(v)
            if norm and extensive and natoms:
                v /= natoms
        else:
            v = int(v)
        values.append(v)
    rows.append(tuple(values))
    runner.message("".join(f % v + " " for f, v in zip(formats, values, strict=True)))


def next_step(runner: ScriptRunner, step: int) -> int:
    """The next thermo step of ``thermo_modify every v_name`` after ``step``."""
    assert runner.thermo.every_variable is not None
    nxt = int(runner.variables.evaluate(runner.thermo.every_variable, runner))
    if nxt <= step:
        raise ParseError("Thermo every variable returned a bad timestep")
    return nxt


COMMANDS: dict[str, Handler] = {
    "thermo": thermo,
    "thermo_style": thermo_style,
    "thermo_modify": thermo_modify,
}
