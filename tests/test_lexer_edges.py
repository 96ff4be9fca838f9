"""Edges of LIGGGHTS' input reading that epsd3 follows, each checked against the binary.

Three behaviours of LIGGGHTS 3.8.0's ``Input::file`` / ``Fix::Fix`` that epsd3 once read
otherwise (each test here fails on that older code):

- a Fix ID with a non-ASCII letter (``fé``): C's ``isalnum`` is ASCII, so LIGGGHTS refuses it;
  Python's ``str.isalnum`` took ``é`` for a letter and ``epsd3 check`` accepted the fix;
- a last line ending in ``&``: ``fgets`` finds the end of the file and the ``&`` stays, so
  ``print "x" &`` is an ``Illegal print command``; epsd3 dropped the ``&`` and printed x;
- a NUL byte inside a line: ``strlen`` stops there, the rest of the physical line is lost and
  the next line is read onto it; the old ``parse_script`` kept the NUL and split the lines.
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest

from epsd3.analysis.check import check_text
from epsd3.lexer import Command, logical_lines, parse_script

LIGGGHTS = shutil.which("liggghts")
#: error->one aborts MPI before the screen buffer is flushed; unbuffered output keeps its text
UNBUFFERED = ["stdbuf", "-o0", "-e0"] if shutil.which("stdbuf") else []
live = pytest.mark.skipif(LIGGGHTS is None, reason="the liggghts binary is not on PATH")

#: A box and nothing else: what a fix needs before LIGGGHTS reads its ID.
BOX = """\
atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region domain block -1 1 -1 1 -1 1 units box
create_box 1 domain
"""
NON_ASCII_ID = BOX + "fix fé all nve/sphere\n"
TRAILING_AMPERSAND = 'print "x" &\n'
NUL_INSIDE = 'print x\0ignored\ny\n'


def liggghts(deck: str) -> str:
    """Everything LIGGGHTS prints (screen, unbuffered) for ``deck``, written as UTF-8."""
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "in.deck").write_bytes(deck.encode("utf-8"))
        done = subprocess.run([*UNBUFFERED, LIGGGHTS, "-in", "in.deck", "-log", "none",
                               "-echo", "none"],
                              cwd=tmp, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                              timeout=60, check=False)
    return done.stdout.decode("latin-1")


def refusals(deck: str) -> list[str]:
    """The messages of the problems ``epsd3 check`` finds in ``deck``, which it must refuse."""
    report = check_text(deck, path="in.deck")
    assert report.refused, report.render()
    return [p.message for p in report.problems]


# ---------------------------------------------------------------------- (a) non-ASCII ID
def test_non_ascii_fix_id_is_refused_by_check():
    assert "Fix ID must be alphanumeric or underscore characters" in refusals(NON_ASCII_ID)


@pytest.mark.liggghts
@live
def test_non_ascii_fix_id_is_refused_by_liggghts():
    assert "ERROR: Fix ID must be alphanumeric or underscore characters" in \
        liggghts(NON_ASCII_ID)


# ---------------------------------------------------------------------- (b) last line '&'
def test_last_line_keeps_its_ampersand():
    assert logical_lines(TRAILING_AMPERSAND) == [(1, 'print "x" &')]
    assert parse_script(TRAILING_AMPERSAND) == [
        Command("print", ("x", "&"), 1, 'print "x" &')]
    assert "Illegal print command" in refusals(TRAILING_AMPERSAND)


@pytest.mark.liggghts
@live
def test_last_line_ampersand_is_refused_by_liggghts():
    assert "ERROR: Illegal print command" in liggghts(TRAILING_AMPERSAND)


# ---------------------------------------------------------------------- (c) NUL in a line
def test_nul_ends_the_line_and_joins_the_next():
    assert parse_script(NUL_INSIDE) == [Command("print", ("xy",), 1, "print xy")]
    report = check_text(NUL_INSIDE, path="in.deck")
    assert not report.refused, report.render()


@pytest.mark.liggghts
@live
def test_nul_joins_the_next_line_in_liggghts():
    printed = liggghts(NUL_INSIDE).splitlines()
    assert "xy" in printed
    assert not any("ERROR" in line for line in printed)
