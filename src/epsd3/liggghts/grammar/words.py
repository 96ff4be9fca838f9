"""What the judges of every command group share: refusals, numbers, word rules, dispatch.

A judge (:data:`Validator`) takes a command and the :class:`World` and returns True (every
word judged), :data:`STATE` (judged, but naming state the dry run follows) or False (not
modelled), or raises :class:`~epsd3.errors.LiggghtsRefusal` (:func:`refusal`) with LIGGGHTS'
message. Each group module lists its judges as :class:`Judge` rows; the package composes them
(:data:`epsd3.liggghts.grammar.HANDLERS`). Numbers are read as ``force->numeric`` and
``force->inumeric`` read them (:func:`numeric`, :func:`inumeric`); keyword loops
(:func:`options`), exact word counts (:func:`exact`) and single words (:func:`judge_word`)
follow one rule language (:data:`Word`).
"""

from __future__ import annotations

import string
from collections.abc import Callable, Mapping
from typing import NamedTuple

from epsd3.errors import LiggghtsRefusal, ParseError
from epsd3.lexer import Command, liggghts_float, liggghts_int
from epsd3.liggghts.grammar.names import STYLES


class World(NamedTuple):
    """What a few validators need beyond the words.

    Attributes
    ----------
    dimension : int
        The ``dimension`` in force (2 or 3).
    atom_style : str or None
        The ``atom_style`` in force, when known.
    judges : Mapping
        The composed judges by kind and name (:data:`epsd3.liggghts.grammar.HANDLERS`), with
        which a styled command (``fix``, ``compute``, ``dump``...) hands its words to the
        judge of its style (:func:`styled`).
    epsd3 : bool
        Accept the keywords of epsd3's own contact-model options (``epsd3 run``); False
        refuses them as LIGGGHTS does (``epsd3 check``).
    """

    dimension: int
    atom_style: str | None
    judges: Mapping[str, Mapping[str, Validator]]
    epsd3: bool = False


#: A judge: ``(cmd, world) -> True | STATE | False``, or it raises LiggghtsRefusal.
Validator = Callable[[Command, World], bool | str]


class Judge(NamedTuple):
    """One row of a command group's table: a judge and the words it judges.

    Attributes
    ----------
    kind : str
        ``""`` for command words, else a key of
        :data:`~epsd3.liggghts.grammar.names.STYLES` (``"fix"``, ``"compute"``, ...).
    names : tuple of str
        The command words or style names.
    judge : Validator
        The function that judges them.
    """

    kind: str
    names: tuple[str, ...]
    judge: Validator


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


#: What :func:`~epsd3.liggghts.grammar.check_syntax` returns when every word was judged but
#: some name state (the IDs of computes, the columns of a dump...) that the dry run of
#: ``epsd3 check`` follows.
STATE = "state"


#: What ``Fix::Fix`` and ``Compute::Compute`` allow in an ID: C's ``isalnum`` (ASCII) and ``_``.
ID_CHARACTERS = frozenset(string.ascii_letters + string.digits + "_")


def styled(cmd: Command, world: World, kind: str, style: str, invalid: str,
           named: str | None = None) -> bool | str:
    """Refuse an unknown style with LIGGGHTS' ``invalid`` text, else run its validator.

    ``named`` (``"Fix"``, ``"Compute"``): the first word is an ID that the base class
    constructor checks before the style reads its arguments.
    """
    if style not in STYLES[kind]:
        raise refusal(cmd, invalid)
    if named is not None and not all(c in ID_CHARACTERS for c in cmd.args[0]):
        raise refusal(cmd, f"{named} ID must be alphanumeric or underscore characters")
    handler = world.judges[kind].get(style)
    return handler(cmd, world) if handler else False


def inumeric(cmd: Command, word: str) -> int:
    """``force->inumeric`` (:func:`~epsd3.lexer.liggghts_int`, a trailing CR dropped)."""
    try:
        return liggghts_int(word.removesuffix("\r"))
    except ValueError as exc:
        raise refusal(cmd, str(exc)) from None


def numeric(cmd: Command, word: str) -> float:
    """``force->numeric`` (:func:`~epsd3.lexer.liggghts_float`, a trailing CR dropped)."""
    try:
        return liggghts_float(word.removesuffix("\r"))
    except ValueError as exc:
        raise refusal(cmd, str(exc)) from None


#: A rule for the words after a keyword: "f" (``numeric``), "i" (``inumeric``), "s" (any
#: word, or read with the lenient ``atof``/``atoi``), a set of allowed words, or a callable
#: ``(cmd, word) -> None`` that raises.
Word = str | frozenset[str] | Callable[[Command, str], None]


def judge_word(cmd: Command, rule: Word, word: str, illegal: str) -> None:
    """Judge one word by its rule; a word outside a set is refused with ``illegal``."""
    if rule == "f":
        numeric(cmd, word)
    elif rule == "i":
        inumeric(cmd, word)
    elif isinstance(rule, frozenset):
        if word not in rule:
            raise refusal(cmd, illegal)
    elif callable(rule):
        rule(cmd, word)


def exact(cmd: Command, rules: tuple[Word, ...], illegal: str, first: int = 0) -> None:
    """``narg != N`` commands: exactly ``len(rules)`` words from ``first``, each judged."""
    words = cmd.args[first:]
    if len(words) != len(rules):
        raise refusal(cmd, illegal)
    for rule, word in zip(rules, words, strict=True):
        judge_word(cmd, rule, word, illegal)


def options(cmd: Command, first: int, rules: dict[str, tuple[Word, ...]], illegal: str) -> None:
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
            judge_word(cmd, rule, word, illegal)
        i += 1 + len(rules_of)


YES_NO = frozenset({"yes", "no"})


def at_least(cmd: Command, n: int, illegal: str) -> None:
    """``narg < n`` refusal."""
    if len(cmd.args) < n:
        raise refusal(cmd, illegal)


def illegal_text(cmd: Command, minimum: int = 0) -> str:
    """LIGGGHTS' ``Illegal NAME command`` text of ``cmd``, once it has ``minimum`` words.

    ``NAME`` is the command word, or ``fix STYLE`` / ``compute STYLE`` for a fix or compute
    style's own validator. Fewer than ``minimum`` words (``narg < n``) are refused with it.
    """
    name = f"{cmd.name} {cmd.args[2]}" if cmd.name in ("fix", "compute") else cmd.name
    illegal = f"Illegal {name} command"
    at_least(cmd, minimum, illegal)
    return illegal


def positive_int(cmd: Command, word: str, illegal: str, low: int = 1) -> int:
    """An inumeric word that must be >= ``low``."""
    value = inumeric(cmd, word)
    if value < low:
        raise refusal(cmd, illegal)
    return value


def float_or_variable(cmd: Command, word: str) -> None:
    """A value that is ``v_name`` (an equal-style variable, state) or numeric."""
    if not word.startswith("v_"):
        numeric(cmd, word)


def fix_error(cmd: Command, message: str, style: str | None = None) -> LiggghtsRefusal:
    """``error->fix_error``: ``Fix STYLE (id ID): message``."""
    return refusal(cmd, f"Fix {style or cmd.args[2]} (id {cmd.args[0]}): {message}")


def bare(exc: ParseError, cmd: Command) -> str:
    """The message of a ParseError made by ``cmd.error``, without its place and text."""
    text = str(exc)
    where = f"{cmd.path or '<string>'}:{cmd.line}: "
    shown = f"\n    {cmd.text.strip()}" if cmd.text else ""
    return text.removeprefix(where).removesuffix(shown)


#: Per-atom properties of atom styles granular and sphere (``AtomVecSphere``).
SPHERE_COLUMNS = frozenset({"radius", "diameter", "density", "omegax", "omegay", "omegaz",
                            "tqx", "tqy", "tqz"})


def allocated(world: World) -> frozenset[str]:
    """The per-style columns known to exist under the atom style in force."""
    return SPHERE_COLUMNS if world.atom_style in ("granular", "sphere") else frozenset()
