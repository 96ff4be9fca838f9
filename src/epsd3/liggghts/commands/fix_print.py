"""``fix ID group print N string [file|append F] [screen yes|no] [title T]``.

Mirrors LIGGGHTS 3.8.0's ``src/fix_print.cpp``: the file is opened (``file``: truncated,
``append``: appended to) when the fix is defined, and gets the title line then (``title T``;
``# Fix print output for fix ID`` by default, nothing for ``title none``). At the end of
every step that is a multiple of N, after the step's final integration and before the
step's dumps and thermo (``FixPrint::end_of_step``), the string is substituted (``$x``,
``${name}``, ``$(expr)``, as the ``print`` command does) and written, with a newline, to the
screen (``screen yes``, the default) and to the file. The run loop calls :func:`end_of_step`
through the fix style's ``end_of_step`` (:class:`epsd3.liggghts.commands.fixes.FixStyle`).
A dry run (``epsd3 check``) opens no file.
"""

from __future__ import annotations

import os
import re
from collections.abc import Sequence
from typing import TYPE_CHECKING, TextIO

from epsd3.cnumber import atoi
from epsd3.liggghts.dump import resolve

if TYPE_CHECKING:
    from epsd3.dem.simulation import Simulation
    from epsd3.liggghts.commands.fixes import FixRecord
    from epsd3.liggghts.script import ScriptRunner

__all__ = ["close", "close_all", "define", "end_of_step", "variables"]

#: ``$x``, ``${name}`` and ``$(expr)`` in the string: what it evaluates at each output.
_SUBSTITUTED = re.compile(r"\$\{[^}]*\}|\$\([^)]*\)|\$[A-Za-z0-9_]")


def define(runner: ScriptRunner, rec: FixRecord, words: Sequence[str]) -> None:
    """Check the words after ``print`` as ``FixPrint::FixPrint`` and open the file."""
    cmd = rec.cmd
    if len(words) < 2:
        raise cmd.error("Illegal fix print command")
    every = atoi(words[0])  # force->inumeric
    if every <= 0:
        raise cmd.error("Illegal fix print command")
    screen, title, target = True, None, None
    k = 2
    while k < len(words):
        key = words[k]
        if key not in ("file", "append", "screen", "title") or k + 2 > len(words):
            raise cmd.error("Illegal fix print command")
        value = words[k + 1]
        if key in ("file", "append"):
            target = (value, "w" if key == "file" else "a")
        elif key == "screen":
            if value not in ("yes", "no"):
                raise cmd.error("Illegal fix print command")
            screen = value == "yes"
        else:
            title = value
        k += 2
    stream: TextIO | None = None
    if target is not None and runner.dry_run:  # fopen fails only where there is no folder
        folder = resolve(runner.folder, target[0]).parent
        if not folder.is_dir() and os.path.normpath(folder) not in runner.folders:
            raise cmd.error(f"Cannot open fix print file {target[0]}")
    elif target is not None:
        try:
            stream = open(resolve(runner.folder, target[0]), target[1])  # noqa: SIM115
        except OSError:
            raise cmd.error(f"Cannot open fix print file {target[0]}") from None
        if title is None:
            stream.write(f"# Fix print output for fix {rec.fix_id}\n")
        elif title != "none":
            stream.write(title + "\n")
    old = runner.fixes.get(rec.fix_id)
    if old is not None:  # a fix given again replaces the old one, which closes its file
        close(runner, old)
    rec.data.update(every=every, text=words[1], screen=screen, stream=stream)


def variables(rec: FixRecord) -> list[str]:
    """The substitutions of the string, which it evaluates at each output."""
    return _SUBSTITUTED.findall(rec.data["text"])


def close(runner: ScriptRunner, rec: FixRecord) -> None:
    """Close the file of a fix that is deleted, replaced, or at the end of the script."""
    stream = rec.data.get("stream")
    if stream is not None:
        stream.close()
        rec.data["stream"] = None


def end_of_step(runner: ScriptRunner, rec: FixRecord, sim: Simulation) -> None:
    """``FixPrint::end_of_step``: write the string, substituted now (the step just made)."""
    offset, runner.offset = runner.offset, 0  # formulas see the step that ended
    try:
        text = runner.frontend._substituted(rec.cmd, rec.data["text"])
    finally:
        runner.offset = offset
    if rec.data["screen"]:
        runner.message(text)
    stream = rec.data["stream"]
    if stream is not None:
        stream.write(text + "\n")
        stream.flush()


def close_all(runner: ScriptRunner) -> None:
    """Close the files of every print fix (at the end of the script)."""
    for rec in runner.fixes.values():
        if rec.style == "print":
            close(runner, rec)
