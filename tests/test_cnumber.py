"""C's number conversions (``epsd3.cnumber``) and the callers whose reading they changed.

epsd3 had several copies of ``atof``/``atoi`` that disagreed with glibc, and so with LIGGGHTS
3.8.0, on some words: the lexer's ``atoi`` did not wrap to 32 bits, the grammar's ``atof`` did
not read hexadecimal and the formulas' ``atof`` took non-ASCII digits for digits. Each caller
test below fails on the old copy and is checked against the ``liggghts`` binary where it
matters.
"""

from __future__ import annotations

import io
import math
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest

from epsd3.analysis.check import check_text
from epsd3.cnumber import atof, atoi, atoll, printf_g
from epsd3.lexer import Command, liggghts_int, type_bounds
from epsd3.liggghts.grammar import check_syntax
from epsd3.liggghts.script import run_script

LIGGGHTS = shutil.which("liggghts")
BASE = (Path(__file__).parent / "data" / "reference_scripts" / "in.roll_plane_base").read_text()
live = pytest.mark.skipif(LIGGGHTS is None, reason="the liggghts binary is not on PATH")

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
#: Words LIGGGHTS reads with atof: hexadecimal numbers are numbers (0x2 is 2.0).
HEX_ATOF = [
    "neigh_modify delay 0 contact_distance_factor 0x2",
    "fix pts1 all particletemplate/sphere 15485863 atom_type 1 density constant 2500 "
    "radius constant 0x1p-6",
]
ARABIC_ONE = "\u0661"  # ARABIC-INDIC DIGIT ONE: not a digit for C's isdigit
STRING_DIGIT = f'variable a string {ARABIC_ONE}\nvariable b equal v_a+1\nprint "b=$b"\n'
#: ``read_data`` reads "N atom types" with sscanf("%d"): 4294967297 is 1 type.
DATA_WRAP = """\
LIGGGHTS data file

1 atoms
4294967297 atom types

-1 1 xlo xhi
-1 1 ylo yhi
-1 1 zlo zhi

Atoms

1 1 0.02 2500 0 0 0
"""
READ_WRAP = BOX.replace("region domain block -1 1 -1 1 -1 1 units box\ncreate_box 1 domain\n",
                        'read_data data.x\nprint "read ok"\n')
THERMO_WRAP = BOX + "thermo_style custom step atoms ke\nthermo_modify format 4294967299 %.12g\n"


def liggghts(deck: str, data: str | None = None) -> str:
    """Everything LIGGGHTS prints for ``deck`` (written as UTF-8), beside ``data.x``."""
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "in.deck").write_bytes(deck.encode("utf-8"))
        if data is not None:
            (Path(tmp) / "data.x").write_text(data)
        done = subprocess.run([LIGGGHTS, "-in", "in.deck", "-log", "none", "-echo", "none"],
                              cwd=tmp, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                              timeout=60, check=False)
    return done.stdout.decode("latin-1")


def command(line: str) -> Command:
    """One command from its text."""
    name, *args = line.split()
    return Command(name, tuple(args), 1, line)


# ---------------------------------------------------------------------- the functions
@pytest.mark.parametrize(("text", "value"), [
    ("1.2.3", 1.2), ("  -4e2x", -400.0), ("", 0.0), ("e5", 0.0), ("0x10", 16.0),
    ("0x1p-6", 2.0**-6), ("-0x.8", -0.5), ("infinity", math.inf), (ARABIC_ONE, 0.0),
])
def test_atof(text, value):
    assert atof(text) == value


def test_atof_nan():
    assert math.isnan(atof("nan")) and math.isnan(atof("-NaN"))


@pytest.mark.parametrize(("text", "value"), [
    ("42abc", 42), (" -7", -7), ("x", 0), ("4294967297", 1), ("2147483648", -2**31),
    ("99999999999999999999", -1), ("-99999999999999999999", 0), (ARABIC_ONE, 0),
])
def test_atoi_wraps_as_glibc(text, value):
    assert atoi(text) == value


@pytest.mark.parametrize(("text", "value"), [
    ("1e5", 1), ("4294967297", 4294967297), ("99999999999999999999", 2**63 - 1),
    ("-99999999999999999999", -2**63), ("", 0),
])
def test_atoll_saturates(text, value):
    assert atoll(text) == value


def test_printf_g():
    assert printf_g(1 / 3, 15) == "0.333333333333333"
    assert printf_g(-math.nan, 15) == "-nan"


# ---------------------------------------------------------------------- the callers
def test_inumeric_wraps_to_32_bits():
    # force->inumeric is atoi: the lexer's own atoi gave 4294967297
    assert liggghts_int("4294967297") == 1
    assert type_bounds("4294967297*", 3) == (1, 3)


def test_thermo_modify_column_is_read_with_atoi():
    # Thermo::modify_params: atoi("4294967299") is column 3 (ke); epsd3 read column 4294967299
    # ("Illegal thermo_modify command", so check could not tell)
    deck = BASE.replace("thermo_modify format float %.12g", "thermo_modify format 4294967299 %.12g")
    assert deck != BASE
    report = check_text(deck, path="in.deck")
    assert report.verdict == "accept", report.render()


@pytest.mark.liggghts
@live
def test_thermo_modify_column_wraps_in_liggghts():
    assert "ERROR" not in liggghts(THERMO_WRAP)


def test_read_data_atom_types_wrap_to_32_bits(tmp_path):
    # epsd3 read 4294967297 types and refused more than MAX_ATOM_TYPES
    (tmp_path / "data.x").write_text(DATA_WRAP)
    (tmp_path / "in.deck").write_text(READ_WRAP)
    log = io.StringIO()
    run_script(tmp_path / "in.deck", log=log)
    assert "read ok" in log.getvalue().splitlines()


@pytest.mark.liggghts
@live
def test_read_data_atom_types_wrap_in_liggghts():
    assert "read ok" in liggghts(READ_WRAP, DATA_WRAP).splitlines()


@pytest.mark.parametrize("line", HEX_ATOF)
def test_grammar_reads_hexadecimal_as_atof(line):
    # the grammar's own atof read 0x2 as 0 and refused contact_distance_factor < 1
    assert check_syntax(command(line)) is True


@pytest.mark.liggghts
@live
def test_liggghts_reads_hexadecimal_with_atof():
    printed = liggghts(BOX + "\n".join(HEX_ATOF) + '\nprint "read"\n')
    assert "ERROR" not in printed and "read" in printed.splitlines()


def test_formula_atof_of_a_non_ascii_digit_is_zero(tmp_path):
    # a string variable's text is read with atof: the Arabic-Indic digit is not a digit in C
    deck = tmp_path / "in.deck"
    deck.write_text(STRING_DIGIT, encoding="utf-8")
    log = io.StringIO()
    run_script(deck, log=log)
    assert "b=1" in log.getvalue().splitlines()


@pytest.mark.liggghts
@live
def test_liggghts_formula_atof_of_a_non_ascii_digit():
    assert "b=1" in liggghts(STRING_DIGIT).splitlines()
