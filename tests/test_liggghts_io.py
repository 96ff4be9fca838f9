"""The LIGGGHTS script reader and the pair_style / wall/gran / property/global parsers."""

from __future__ import annotations

from pathlib import Path

import pytest

from epsd3.errors import ParseError
from epsd3.lexer import (
    liggghts_float,
    liggghts_int,
    parse_script,
    read_script,
    scan_script,
    type_bounds,
)
from epsd3.liggghts.deck import ContactModel, parse_pair_style, parse_wall_gran
from epsd3.material.liggghts_text import parse_property_fix

REFERENCE = Path(__file__).parent / "data" / "reference_scripts"


def one(text: str):
    (cmd,) = parse_script(text, path="in.x")
    return cmd


# ---------------------------------------------------------------------- splitting
def test_commands_keep_line_numbers_and_skip_blank_and_comment_lines():
    text = "# header\n\nunits si\n   \n  create_box 2 domain   # two types\nrun 1\n"
    cmds = parse_script(text, path="in.x")
    assert [(c.line, c.name, c.args) for c in cmds] == [
        (3, "units", ("si",)),
        (5, "create_box", ("2", "domain")),
        (6, "run", ("1",)),
    ]
    assert cmds[1].text == "create_box 2 domain"
    assert cmds[1].path == "in.x"


def test_continuation_joins_lines_without_separator_and_keeps_first_line_number():
    text = "units si\nfix m1 all property/global &\n  youngsModulus peratomtype 1.&\ne7\nrun 1\n"
    cmds = parse_script(text)
    assert cmds[1].line == 2
    assert cmds[1].args == ("m1", "all", "property/global", "youngsModulus", "peratomtype",
                            "1.e7")
    assert cmds[2].line == 5


def test_continuation_happens_before_comment_removal():
    # LIGGGHTS joins first, so a comment ending in & swallows the next line.
    text = "fix m7 all property/global rollingStiffness scalar 2.25 # note &\nrun 1\nunits si\n"
    cmds = parse_script(text)
    assert [c.name for c in cmds] == ["fix", "units"]
    assert cmds[1].line == 3


def test_hash_inside_quotes_is_not_a_comment():
    cmd = one('print "a # b" \'c # d\' # gone')
    assert cmd.args == ("a # b", "c # d")


def test_quote_tracking_follows_liggghts_switching_rule():
    # an apostrophe inside double quotes switches the comment scanner's quote, so the
    # first '#' after the closing double quote is still taken as quoted text
    cmd = one("print \"it's\" # x y'")
    assert cmd.args == ("it's", "#", "x", "y'")


def test_quoted_word_must_be_followed_by_blank():
    with pytest.raises(ParseError, match="Input line quote not followed by whitespace") as exc:
        parse_script('units si\nprint "a"b\n', path="in.x")
    assert exc.value.line == 2
    assert "in.x:2:" in str(exc.value)


def test_unbalanced_quotes():
    with pytest.raises(ParseError, match="Unbalanced quotes in input line"):
        parse_script("print 'abc\n")


def test_triple_quotes_span_lines_and_are_marked():
    text = 'units si\nprint """first\nsecond # kept"""\nrun 1\n'
    cmds = parse_script(text)
    assert cmds[1].args == ("first\nsecond # kept",)
    assert cmds[1].line == 2 and cmds[1].triple_quoted
    assert cmds[2].line == 4 and not cmds[2].triple_quoted


def test_scan_collects_every_malformed_line():
    cmds, errors = scan_script('print "a\nunits si\nprint \'b\nrun 1\n', path="in.x")
    assert [c.name for c in cmds] == ["units", "run"]
    assert [e.line for e in errors] == [1, 3]


def test_dollar_variables_are_marked_outside_quotes_only():
    cmds = parse_script('variable k equal 2.25\nfix m7 all property/global rollingStiffness '
                        'scalar ${k}\nprint "$k"\n')
    assert [c.substitutes for c in cmds] == [False, True, False]


def test_crlf_line_endings():
    cmds = parse_script("units si\r\ncreate_box 1 domain\r\n")
    assert cmds[1].args == ("1", "domain")


def test_reference_scripts_read():
    cmds = read_script(REFERENCE / "in.pair_mixed_on")
    fixes = [c for c in cmds if c.name == "fix" and c.args[2] == "property/global"]
    assert [c.line for c in fixes] == list(range(13, 20))


# ---------------------------------------------------------------------- numbers
@pytest.mark.parametrize(("word", "value"), [
    ("2.25", 2.25), ("1e-05", 1e-05), ("-0.0", -0.0), ("+.5", 0.5), ("0.5.3", 0.5),
    ("1e", 1.0), ("e", 0.0), ("", 0.0), ("1E+3", 1000.0),
])
def test_liggghts_float_reads_like_atof(word, value):
    assert liggghts_float(word) == value


@pytest.mark.parametrize("word", ["0.5x", "inf", "nan", "1_0", " 1", "0x10"])
def test_liggghts_float_rejects_other_characters(word):
    with pytest.raises(ValueError, match="Expected floating point parameter"):
        liggghts_float(word)


def test_liggghts_int():
    assert liggghts_int("12") == 12
    assert liggghts_int("-3") == -3
    with pytest.raises(ValueError, match="Expected integer parameter"):
        liggghts_int("1.0")


@pytest.mark.parametrize(("word", "bounds"), [
    ("*", (1, 3)), ("2", (2, 2)), ("2*", (2, 3)), ("*2", (1, 2)), ("1*2", (1, 2)),
])
def test_type_bounds(word, bounds):
    assert type_bounds(word, 3) == bounds


# ---------------------------------------------------------------------- property/global
def test_parse_property_fix_matrix_and_scalar():
    pf = parse_property_fix(one("fix m4 all property/global coefficientFriction "
                                "peratomtypepair 2 0.5 0.4 0.4 0.3"))
    assert (pf.fix_id, pf.name, pf.style, pf.n_cols) == ("m4", "coefficientFriction",
                                                         "peratomtypepair", 2)
    assert pf.values == (0.5, 0.4, 0.4, 0.3)
    pf = parse_property_fix(one("fix m7 all property/global rollingStiffness scalar 2.25"))
    assert (pf.n_cols, pf.values) == (None, (2.25,))


def test_parse_property_fix_errors():
    with pytest.raises(ParseError, match="Illegal fix property/global command, not enough "
                                         "arguments"):
        parse_property_fix(one("fix m7 all property/global rollingStiffness scalar"))
    with pytest.raises(ParseError, match="Expected floating point parameter"):
        parse_property_fix(one("fix m4 all property/global mu peratomtypepair 1 0.5x"))
    with pytest.raises(ParseError, match="Expected integer parameter"):
        parse_property_fix(one("fix m4 all property/global mu peratomtypepair 1.0 0.5"))


def test_parse_property_fix_leaves_unknown_style_to_the_registry():
    pf = parse_property_fix(one("fix m1 all property/global youngsModulus pertype 1e7"))
    assert (pf.style, pf.values) == ("pertype", ())


def test_parse_property_fix_notes_partly_read_numbers():
    pf = parse_property_fix(one("fix m4 all property/global mu peratomtypepair 1 0.5.3"))
    assert pf.values == (0.5,) and pf.inexact == ("0.5.3",)


# ---------------------------------------------------------------------- pair_style gran
def test_parse_pair_style_models_and_settings():
    model = parse_pair_style(one("pair_style gran model hertz tangential history "
                                 "rolling_friction epsd3 torsionTorque on limitForce on"))
    assert model == ContactModel("hertz", "history", None, "epsd3", "default",
                                 (("torsionTorque", True), ("limitForce", True)))
    assert model.setting("torsionTorque") and model.setting("limitForce")
    assert model.setting("tangential_damping")  # hertz default: on
    assert model.describe() == ("model hertz tangential history rolling_friction epsd3 "
                                "torsionTorque on limitForce on")


def test_parse_pair_style_off_models():
    model = parse_pair_style(one("pair_style gran model hertz tangential off cohesion off "
                                 "rolling_friction off surface default"))
    assert model.submodels == (("model", "hertz"), ("surface", "default"))


@pytest.mark.parametrize(("line", "message"), [
    ("pair_style gran model hertzz tangential history",
     "Invalid model specified (check for typos and enable at least one model)"),
    ("pair_style gran model off", "Invalid model specified"),
    ("pair_style gran model hertz tangential history rolling_friction epsd3 foo on",
     "Unknown argument or wrong keyword order: 'foo'"),
    ("pair_style gran model hertz rolling_friction epsd3 tangential history",
     "Unknown argument or wrong keyword order: 'tangential'"),
    ("pair_style gran model hertz tangential history rolling_friction epsd3 torsionTorque yes",
     "while parsing 'torsionTorque' argument: unknown option or wrong keyword order: 'yes'"),
    ("pair_style gran model hertz tangential history ktToKnUser on",
     "Unknown argument or wrong keyword order: 'ktToKnUser'"),
    ("pair_style gran model hertz tangential history torsionTorque on",
     "Unknown argument or wrong keyword order: 'torsionTorque'"),
    ("pair_style gran model hertz limitForce", "while parsing 'limitForce' argument: missing"),
])
def test_parse_pair_style_errors(line, message):
    with pytest.raises(ParseError) as exc:
        parse_pair_style(one(line))
    assert message in str(exc.value)
    assert exc.value.line == 1


def test_parse_pair_style_accepts_unchecked_settings_of_models_epsd3_lacks():
    model = parse_pair_style(one("pair_style gran model hertz tangential history cohesion sjkr "
                                 "whatever on"))
    assert model.cohesion == "sjkr" and model.settings == (("whatever", True),)


# ---------------------------------------------------------------------- fix wall/gran
def test_parse_wall_gran_primitive():
    wall = parse_wall_gran(one("fix zwall all wall/gran model hertz tangential history "
                               "rolling_friction epsd3 primitive type 1 zplane 0.0 shear x 0.2 "
                               "torsionTorque on"), ntypes=1)
    assert (wall.fix_id, wall.wall_type, wall.primitive, wall.primitive_args) == (
        "zwall", 1, "zplane", (0.0,))
    assert wall.shear == ("x", 0.2)
    assert wall.model.rolling == "epsd3" and wall.model.setting("torsionTorque")


def test_parse_wall_gran_mesh():
    wall = parse_wall_gran(one("fix w all wall/gran model hertz tangential history mesh "
                               "n_meshes 2 meshes cad1 cad2"), ntypes=1)
    assert wall.wall_type is None and wall.meshes == ("cad1", "cad2")


@pytest.mark.parametrize(("tail", "message"), [
    ("primitive type 2 zplane 0.0",
     "Fix wall/gran (id zw): 1 <= type <= max type as defined in create_box'"),
    ("primitive type 0 zplane 0.0", "1 <= type <= max type as defined in create_box'"),
    ("torsionTorque on primitive type 1 zplane 0.0",
     "Fix wall/gran (id zw): Unknown argument or wrong keyword order: 'primitive'"),
    ("primitive type 1 wplane 0.0", "unknown primitive wall style"),
    ("primitive type 1 zplane abc", "Expected floating point parameter"),
    ("primitive type 1.0 zplane 0.0", "Expected integer parameter"),
    ("", "Need to use define style 'mesh' or 'primitive'"),
    ("mesh", "Need to provide the number and a list of meshes"),
])
def test_parse_wall_gran_errors(tail, message):
    text = f"fix zw all wall/gran model hertz tangential history rolling_friction epsd3 {tail}"
    with pytest.raises(ParseError) as exc:
        parse_wall_gran(one(text), ntypes=1)
    assert message in str(exc.value)
