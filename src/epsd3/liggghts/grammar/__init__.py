"""The commands and styles of LIGGGHTS 3.8.0, and what each refuses on its words alone.

``epsd3 check`` and ``epsd3 run`` share this catalogue so that check never says "accept"
for a command LIGGGHTS refuses. Facts come from LIGGGHTS-PUBLIC 3.8.0 (``Input::
execute_command`` and the ``*Style(...)`` registrations) and from the Debian ``liggghts``
3.8.0 binary (``liggghts -h``), which is what users run and so wins where the two differ.
The source read is the ``3.8.0`` release tag of LIGGGHTS-PUBLIC, which the binary matches
(the repository's later commits change some parsers, e.g. the ``create_atoms random`` seed).

:func:`check_syntax` judges one command without any state (no IDs, no box, no atom
types): the command word, the style word, argument counts, keyword names and LIGGGHTS'
strict number parsing (``force->numeric`` / ``force->inumeric``). It raises
:class:`~epsd3.errors.LiggghtsRefusal` with LIGGGHTS' own message, returns True when
every word was judged, and False for a real command or style whose arguments are not
modelled here.

The judges live in one module per command group, each with a table of
:class:`~epsd3.liggghts.grammar.words.Judge` rows (``JUDGES``); this package composes the
tables into :data:`HANDLERS`:

- :mod:`~epsd3.liggghts.grammar.names`: the command words and styles (:data:`COMMANDS`,
  :data:`STYLES`);
- :mod:`~epsd3.liggghts.grammar.control`: input control (``print``, ``log``, ``shell``...);
- :mod:`~epsd3.liggghts.grammar.setup`: settings (``units``, ``boundary``, ``neighbor``...);
- :mod:`~epsd3.liggghts.grammar.regions`: ``region`` and its styles;
- :mod:`~epsd3.liggghts.grammar.atoms`: box, lattice, atoms and groups;
- :mod:`~epsd3.liggghts.grammar.contact`: ``pair_style gran``, ``pair_coeff``, ``fix
  wall/gran``;
- :mod:`~epsd3.liggghts.grammar.fixes` and :mod:`~epsd3.liggghts.grammar.computes`: ``fix``,
  ``compute`` and their styles;
- :mod:`~epsd3.liggghts.grammar.output` and :mod:`~epsd3.liggghts.grammar.dumps`: thermo,
  restart files and dumps;
- :mod:`~epsd3.liggghts.grammar.run`: ``run``;
- :mod:`~epsd3.liggghts.grammar.seeds` (the prime-seed rule) and
  :mod:`~epsd3.liggghts.grammar.words` (what every judge shares).

A new command is one judge function in its group module and one row in that module's
``JUDGES``.
"""

from __future__ import annotations

from collections.abc import Iterable

from epsd3.lexer import Command
from epsd3.liggghts.grammar import (
    atoms,
    computes,
    contact,
    control,
    dumps,
    fixes,
    output,
    regions,
    run,
    setup,
)
from epsd3.liggghts.grammar.names import COMMANDS, STYLES
from epsd3.liggghts.grammar.seeds import seed_words
from epsd3.liggghts.grammar.words import STATE, Judge, Validator, World, refusal

__all__ = [
    "COMMANDS",
    "HANDLERS",
    "STATE",
    "STYLES",
    "check_syntax",
    "refusal",
    "seed_words",
]


def _compose(tables: Iterable[tuple[Judge, ...]]) -> dict[str, dict[str, Validator]]:
    """The judges by kind (``""`` for command words, else a key of STYLES) and name.

    Raises
    ------
    ValueError
        A name judged twice, or a style name LIGGGHTS 3.8.0 does not have.
    """
    composed: dict[str, dict[str, Validator]] = {"": {}, **{kind: {} for kind in STYLES}}
    for table in tables:
        for kind, names, judge in table:
            for name in names:
                known = COMMANDS if kind == "" else STYLES[kind]
                if name in composed[kind] or name not in known:
                    raise ValueError(f"grammar: {kind or 'command'} {name!r} judged twice "
                                     "or unknown")
                composed[kind][name] = judge
    return composed


#: Validators by kind ("" for command words, else a key of STYLES) and name, composed from
#: the ``JUDGES`` tables of the group modules.
HANDLERS: dict[str, dict[str, Validator]] = _compose(
    group.JUDGES for group in (control, setup, regions, atoms, contact, fixes, computes,
                               output, dumps, run))


def check_syntax(cmd: Command, dimension: int = 3, *,
                 atom_style: str | None = None, epsd3: bool = False) -> bool | str:
    """Judge a command by its words alone, as LIGGGHTS 3.8.0 would.

    Parameters
    ----------
    cmd : Command
        One command, variables substituted.
    dimension : int
        The ``dimension`` in force (2 or 3); a few commands take other words in 2d.
    atom_style : str, optional
        The ``atom_style`` in force, when known: with ``granular`` or ``sphere`` the
        per-atom columns of those styles (radius, diameter, density, omega, torque) are
        judged in ``dump custom`` and ``compute property/atom`` instead of giving False.
    epsd3 : bool, default False
        Accept the keywords of epsd3's own contact-model options (:mod:`epsd3.laws.options`)
        in ``pair_style gran`` and ``fix wall/gran``, as ``epsd3 run`` does; without, they are
        refused with LIGGGHTS' message.

    Returns
    -------
    bool or str
        True if every word was judged, so LIGGGHTS accepts the command's syntax for
        certain; :data:`STATE` if every word was judged but some name state that the dry
        run follows (compute IDs and kinds, a dump's columns); False if the command or style
        exists but its arguments are not modelled.

    Raises
    ------
    LiggghtsRefusal
        Where LIGGGHTS stops on this command's words, with its message.
    """
    if cmd.name not in COMMANDS:
        raise refusal(cmd, f"Unknown command: {cmd.text}")
    handler = HANDLERS[""].get(cmd.name)
    return handler(cmd, World(dimension, atom_style, HANDLERS, epsd3)) if handler else False
