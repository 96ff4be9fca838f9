"""Judges of the contact model: ``pair_style``, ``pair_coeff`` and ``fix wall/gran``.

The granular model's words are judged by the deck parser
(:func:`~epsd3.liggghts.deck.parse_pair_style`, :func:`~epsd3.liggghts.deck.parse_wall_gran`),
whose messages are LIGGGHTS'; a model whose sub-model settings that parser does not tabulate
gives False.
"""

from __future__ import annotations

from epsd3.cnumber import atoi
from epsd3.errors import ParseError
from epsd3.lexer import Command
from epsd3.liggghts.deck import (
    SUBMODEL_SETTINGS,
    ContactModel,
    parse_contact_model,
    parse_pair_style,
    parse_wall_gran,
)
from epsd3.liggghts.grammar.seeds import INT_MAX
from epsd3.liggghts.grammar.words import (
    Judge,
    World,
    bare,
    refusal,
    styled,
)

__all__ = ["JUDGES"]


def _pair_style(cmd: Command, world: World) -> bool:
    """``pair_style style args`` (``Force::new_pair``); ``none`` removes the pair style."""
    if not cmd.args:
        raise refusal(cmd, "Illegal pair_style command")
    if cmd.args[0] == "none":
        return True  # no settings are read for none
    return styled(cmd, world, "pair", cmd.args[0], "Invalid pair style")


def _pair_gran(cmd: Command, world: World) -> bool:
    """``pair_style gran model ... [settings]``, judged by :func:`parse_pair_style`.

    True only when every sub-model's on/off settings are tabulated there (otherwise that
    parser accepts any ``keyword on|off`` pair unchecked, and its refusals of such settings
    may not be LIGGGHTS': False).
    """
    try:
        model = parse_pair_style(cmd, epsd3=world.epsd3)
    except ParseError as exc:
        message = bare(exc, cmd)
        try:
            chosen, _ = parse_contact_model(cmd, cmd.args[1:])
        except ParseError:
            raise refusal(cmd, message) from None
        if not tabulated(chosen):
            return False
        # a keyword without its value: LIGGGHTS reads the empty word after it
        message = message.replace("missing value 'on' or 'off'",
                                  "unknown option or wrong keyword order: ''")
        raise refusal(cmd, message) from None
    return tabulated(model)


def tabulated(model: ContactModel) -> bool:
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


def _pair_coeff(cmd: Command, world: World) -> bool:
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


def _fix_wall_gran(cmd: Command, world: World) -> bool:
    """``fix ID group wall/gran model ... primitive type T style args | mesh n_meshes N
    meshes ...`` judged by :func:`parse_wall_gran` (the wall type's maximum is state)."""
    try:
        wall = parse_wall_gran(cmd, INT_MAX, epsd3=world.epsd3)
    except ParseError as exc:
        message = bare(exc, cmd)
        if "max type as defined in create_box" in message:
            message = message.split(" (type ", 1)[0]
        if message.startswith("Invalid model specified"):  # fix_error names the fix
            message = f"Fix wall/gran (id {cmd.args[0]}): {message}"
        raise refusal(cmd, message) from None
    return tabulated(wall.model)


#: The judges of the contact-model commands and styles.
JUDGES: tuple[Judge, ...] = (
    Judge("", ("pair_style",), _pair_style),
    Judge("pair", ("gran",), _pair_gran),
    Judge("", ("pair_coeff",), _pair_coeff),
    Judge("fix", ("wall/gran",), _fix_wall_gran),
)
