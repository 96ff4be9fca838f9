"""The contact law: ``pair_style gran`` and ``pair_coeff``.

Mirrors LIGGGHTS 3.8.0's ``src/pair_gran.cpp`` (``PairGran::settings`` and ``coeff``: the
model words of ``pair_style gran model ... tangential ... rolling_friction ...`` and
``pair_coeff * *``) and turns the parsed words into the stepper's
:class:`~epsd3.dem.model.ContactModel`; :func:`contact_model` serves ``fix wall/gran`` too.
The material tables come from ``fix property/global`` (:mod:`epsd3.liggghts.commands.fixes`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from epsd3.dem.model import ContactModel
from epsd3.errors import InputError
from epsd3.laws.options import OPTIONS, by_keyword
from epsd3.laws.registry import keywords
from epsd3.lexer import Command, type_bounds
from epsd3.liggghts.commands.common import SUBSET, Handler
from epsd3.liggghts.deck import ContactModel as ParsedModel
from epsd3.liggghts.deck import parse_pair_style

if TYPE_CHECKING:
    from epsd3.liggghts.script import ScriptRunner


def pair_style(runner: ScriptRunner, cmd: Command) -> None:
    """``pair_style gran model ... [tangential ...] [rolling_friction ...] [settings]``."""
    parsed = parse_pair_style(cmd, epsd3=True)
    runner.pair_model = contact_model(cmd, parsed)
    runner.pair_parsed = parsed
    runner.pair_generation += 1
    runner.pair_coeff = False


def contact_model(cmd: Command, parsed: ParsedModel) -> ContactModel:
    """The stepper's contact model of parsed model words (``pair_style`` or ``fix wall/gran``):
    the sub-models and every option of :data:`~epsd3.laws.options.OPTIONS` (LIGGGHTS'
    settings and epsd3's own keywords)."""
    for word, slot, keyword in (("model", "normal", parsed.normal),
                                ("tangential", "tangential", parsed.tangential),
                                ("cohesion", "cohesion", parsed.cohesion),
                                ("rolling_friction", "rolling", parsed.rolling)):
        runs = keywords(slot)  # the rows of the sub-model registry (no cohesion slot yet)
        if (keyword is not None or slot == "normal") and keyword not in runs:
            use = f" (use {' or '.join(runs)})" if runs else ""
            raise cmd.unsupported(f"{word} {keyword} is {SUBSET}{use}")
    if parsed.surface != "default":
        raise cmd.unsupported(f"surface {parsed.surface} is {SUBSET}")
    known = {opt.keyword: opt.name for opt in OPTIONS.values() if opt.liggghts}
    for key, on in parsed.settings:
        if key not in known and on:
            raise cmd.unsupported(f"{key} on is {SUBSET}")
    options = {name: parsed.setting(key) for key, name in known.items()}
    options.update((by_keyword(key).name, value) for key, value in parsed.options)
    try:
        return ContactModel(parsed.normal, parsed.tangential, parsed.rolling, **options)
    except InputError as exc:
        raise cmd.error(str(exc)) from None


def pair_coeff(runner: ScriptRunner, cmd: Command) -> None:
    """``pair_coeff * *`` (pair gran takes no coefficients: the tables are fixes)."""
    if runner.pair_model is None:
        raise cmd.error("Pair_coeff command before pair_style is defined")
    runner.need_box(cmd, "Pair_coeff")
    if len(cmd.args) != 2:
        raise cmd.error("Incorrect args for pair coefficients (pair gran takes none: "
                        "pair_coeff * *)")
    lo1, hi1 = type_bounds(cmd.args[0], runner.ntypes)
    lo2, hi2 = type_bounds(cmd.args[1], runner.ntypes)
    if (lo1, hi1, lo2, hi2) != (1, runner.ntypes, 1, runner.ntypes):
        raise cmd.unsupported("pair_coeff for a subset of the type pairs is " + SUBSET
                              + " (use pair_coeff * *)")
    runner.pair_coeff = True


COMMANDS: dict[str, Handler] = {"pair_style": pair_style, "pair_coeff": pair_coeff}
