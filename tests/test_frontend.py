"""The input front end shared by ``epsd3 check`` and ``epsd3 run`` (issue 16, items 2 and 3).

Each test pins a defect of the earlier reader (strict UTF-8, no ``$(expr)``, no loops, ``include``
refused, reading stopped at ``read_data``, allocation before the limits) or one rule of
LIGGGHTS' ``Input`` class. The live tests compare with the real binary where it is on PATH.
"""

from __future__ import annotations

import io
import shutil
import subprocess
from pathlib import Path

import pytest

from epsd3.analysis.check import check_script, check_text
from epsd3.errors import CannotTell, ParseError, ScriptFileError, UnsupportedError
from epsd3.lexer import (
    MAX_ATOM_TYPES,
    MAX_SCRIPT_BYTES,
    logical_lines,
    read_script,
    split_words,
    strip_comment,
)
from epsd3.liggghts.frontend import MAX_COMMANDS, Frontend, evaluate_boolean, substitute
from epsd3.liggghts.script import run_script
from epsd3.liggghts.variables import Variables

REFERENCE = Path(__file__).parent / "data" / "reference_scripts"
BASE = (REFERENCE / "in.roll_plane_base").read_text()
LIGGGHTS = shutil.which("liggghts")


class _Recorder:
    """A backend that records the commands the front end hands over."""

    def __init__(self) -> None:
        self.variables = Variables()
        self.seen: list[tuple[str, tuple[str, ...], int]] = []

    @property
    def context(self) -> _Recorder:
        return self

    def keyword(self, name: str) -> float:
        raise KeyError(name)

    def command(self, cmd) -> None:
        self.seen.append((cmd.name, cmd.args, cmd.line))

    def clear(self, cmd) -> None:
        raise cmd.unsupported("clear")


def expand(text: str, folder: Path | None = None) -> list[tuple[str, tuple[str, ...], int]]:
    rec = _Recorder()
    out = io.StringIO()
    Frontend(rec, folder=folder or Path("."), log=out).run_text(text, name="in.t")
    rec.seen.append(("<print>", tuple(out.getvalue().splitlines()), 0))
    return rec.seen


# ---------------------------------------------------------------------- lines and words
def test_continuation_comments_and_quotes_as_input_cpp():
    lines = logical_lines("units si &\n  # not a comment start &\n\nrun 1 &")
    # the blanks before the final, empty line are stripped from the joined buffer too
    assert lines == [(1, "units si   # not a comment start"), (4, "run 1 &")]
    assert strip_comment("print \"a # b\" # c") == "print \"a # b\" "
    assert strip_comment("print \"it's # x\"") == "print \"it's # x\""  # LIGGGHTS' own tracking
    assert split_words("fix  a\tall \"x y\" 'z'") == ["fix", "a", "all", "x y", "z"]
    for bad, reason in (('print "a"b', "not followed by whitespace"), ("print 'a", "Unbalanced")):
        with pytest.raises(ValueError, match=reason):
            split_words(bad)


def test_nul_byte_joins_the_next_line_as_fgets_and_strlen_do():
    assert logical_lines("units si\0garbage\nrun 1\nprint x\n") == [(1, "units sirun 1"),
                                                                    (3, "print x")]


def test_substitution_once_outside_quotes():
    values = {"a": "1", "name": "${a}", "b": "2"}
    text = substitute("x $a ${name} '$b' \"$b\" $(1+1)", values.__getitem__,
                      lambda e: f"<{e}>")
    assert text == "x 1 ${a} '$b' \"$b\" <1+1>"  # substituted text is not scanned again
    with pytest.raises(ParseError, match="Invalid variable name"):
        substitute("${a", values.__getitem__, str)
    with pytest.raises(ParseError, match="Invalid immediate variable"):
        substitute("$(1+(2)", values.__getitem__, str)


def test_boolean_conditions_as_evaluate_boolean():
    assert evaluate_boolean("1 < 2 && !(3 == 4)") == 1.0
    assert evaluate_boolean("2.5e1 >= 25 || 0") == 1.0
    assert evaluate_boolean("-1 > 0") == 0.0
    for bad in ("1 <", "a == 1", "1 = 1", "(1 < 2"):
        with pytest.raises(ParseError):
            evaluate_boolean(bad)
    with pytest.raises(CannotTell):  # LIGGGHTS' fixed stacks of four would overflow
        evaluate_boolean("1 || 1 && 1 == 1 < 1")


# ---------------------------------------------------------------------- control commands
def test_loops_jumps_next_and_if():
    text = "\n".join([
        "variable i loop 3",
        "label top",
        'if "$i == 2" then "print two" else "print \'not $i\'"',
        "fix f$i all nve",
        "next i",
        "jump SELF top",
        'print "done $(2*3.5)"',  # quoted: print substitutes it itself
    ])
    seen = expand(text)
    assert [s[:2] for s in seen[:-1]] == [("fix", ("f1", "all", "nve")),
                                          ("fix", ("f2", "all", "nve")),
                                          ("fix", ("f3", "all", "nve"))]
    assert seen[-1][1] == ("not 1", "two", "not 3", "done 7")


def test_include_is_read_relative_to_the_run_folder(tmp_path):
    (tmp_path / "part.inc").write_text("variable k equal 2.25\nfix m7 all nve\n")
    seen = expand("include part.inc\nprint ${k}\n", tmp_path)
    assert seen[0][:2] == ("fix", ("m7", "all", "nve"))
    assert seen[-1][1] == ("2.25",)
    with pytest.raises(ScriptFileError, match=r"Cannot open input script .*missing\.inc"):
        expand("include missing.inc\n", tmp_path)
    with pytest.raises(ParseError, match="Cannot use include command within an if"):
        expand('if "1 > 0" then "include part.inc"\n', tmp_path)


def test_label_not_found_and_endless_loops():
    with pytest.raises(ParseError, match="Label wasn't found in input script"):
        expand("jump SELF nowhere\nprint x\n")
    with pytest.raises(CannotTell, match=f"more than {MAX_COMMANDS} commands"):
        expand("label a\nfix x all nve\njump SELF a\n")


def test_quit_stops_and_errors_name_file_and_line():
    assert [s[0] for s in expand("fix a all nve\nquit\nfix b all nve\n")] == ["fix", "<print>"]
    with pytest.raises(ParseError) as info:
        expand("units si\nvariable a equal 1\nprint ${undefined}\n")
    assert "in.t:3:" in str(info.value) and "Substitution for illegal variable" in str(info.value)


# ---------------------------------------------------------------------- reading files
def test_any_byte_is_read(tmp_path):
    deck = BASE.replace("run 90000", "run 0").encode().replace(b"# LIGGGHTS", b"# \xe9t\xe9 \xff",
                                                               1)
    (tmp_path / "in.latin").write_bytes(deck)
    assert check_script(tmp_path / "in.latin").verdict == "accept"
    assert run_script(tmp_path / "in.latin", log=io.StringIO()).step == 0
    assert read_script(tmp_path / "in.latin")[0].name == "atom_style"  # tradeoff reads so


def test_oversized_and_endless_files_are_refused_before_reading(tmp_path):
    big = tmp_path / "in.big"
    with open(big, "wb") as handle:
        handle.truncate(MAX_SCRIPT_BYTES + 1)
    with pytest.raises(ScriptFileError, match="limit"):
        check_script(big)
    if Path("/dev/zero").exists():
        with pytest.raises(ScriptFileError, match="limit"):
            check_script("/dev/zero")
    with pytest.raises(ScriptFileError, match="it is a folder"):
        check_script(tmp_path)


def test_mistyped_registry_path_is_not_read_as_text():
    from epsd3.material.properties import PropertyRegistry

    with pytest.raises(FileNotFoundError, match=r"in\.mistyped"):
        PropertyRegistry.from_liggghts("in.mistyped")


# ---------------------------------------------------------------------- check and run share it
def _run_deck(tmp_path: Path, text: str):
    (tmp_path / "in.x").write_text(text)
    return run_script(tmp_path / "in.x", log=io.StringIO())


def test_run_executes_immediates_loops_and_include(tmp_path):
    (tmp_path / "steps.inc").write_text("variable n equal 5\n")
    text = BASE.replace("run 90000", 'include steps.inc\nvariable k loop 2\nlabel again\n'
                        'run $(v_n*2)\nnext k\njump SELF again')
    text = "\n".join(line for line in text.splitlines() if not line.startswith("dump"))
    result = _run_deck(tmp_path, text)
    assert [r.steps for r in result.runs] == [10, 10] and result.step == 20


def test_check_follows_read_data_and_what_comes_after(tmp_path):
    (tmp_path / "one.data").write_text(
        "one grain\n\n1 atoms\n1 atom types\n-1 1 xlo xhi\n-1 1 ylo yhi\n-0.1 0.5 zlo zhi\n\n"
        "Atoms\n\n1 1 0.02 2500 0 0 0.00997\n")
    text = BASE.replace("region domain block -1.0 1.0 -1.0 1.0 -0.1 0.5 units box\n"
                        "create_box 1 domain\n", "read_data one.data\n")
    text = text.replace("create_atoms 1 single 0.0 0.0 0.009973008924843728 units box\n", "")
    text = text.replace("rollingStiffness scalar", "coeffRollingStiffness scalar")
    report = check_text(text, path="in.x", folder=tmp_path)
    assert report.refused, report.render()  # the trap after read_data is found
    assert any("rollingStiffness" in p.message for p in report.problems)


@pytest.mark.parametrize(("old", "new", "error", "reason"), [
    ("create_box 1 domain", f"create_box {MAX_ATOM_TYPES + 1} domain", UnsupportedError,
     "atom types"),
    ("create_atoms 1 single 0.0 0.0 0.009973008924843728 units box",
     "lattice sc 1e-6\ncreate_atoms 1 box", UnsupportedError, "lattice points"),
    ("timestep 1e-05", "timestep 1e400", UnsupportedError, "timestep 1e400"),
    ("run 90000", "run 3000000000", ParseError, "Invalid run command N value"),
])
def test_limits_stop_at_the_line_that_sets_them(tmp_path, old, new, error, reason):
    text = BASE.replace(old, new)
    with pytest.raises(error, match=reason) as info:
        _run_deck(tmp_path, text)
    number = next(k for k, line in enumerate(text.splitlines(), 1)
                  if line.startswith(new.splitlines()[-1]))
    assert f"in.x:{number}:" in str(info.value)


def test_data_file_counts_read_as_sscanf_reads_them(tmp_path):
    (tmp_path / "huge.data").write_text("x\n\n1e400 atoms\n1 atom types\n-1 1 xlo xhi\n"
                                        "-1 1 ylo yhi\n-1 1 zlo zhi\n\nAtoms\n\n"
                                        "1 1 0.02 2500 0 0 0\n")
    text = BASE.replace("region domain block -1.0 1.0 -1.0 1.0 -0.1 0.5 units box\n"
                        "create_box 1 domain\n", "read_data huge.data\n")
    text = text.replace("create_atoms 1 single 0.0 0.0 0.009973008924843728 units box\n", "")
    report = check_text(text.replace("run 90000", "run 0"), path="in.x", folder=tmp_path)
    assert report.verdict != "refuse", report.render()  # "1e400 atoms" is 1 atom


@pytest.mark.liggghts
@pytest.mark.skipif(LIGGGHTS is None, reason="the liggghts 3.8.0 binary is not on PATH")
def test_print_of_immediates_and_loops_matches_liggghts(tmp_path):
    text = ('variable i loop 2\nlabel l\nprint "i=$i $(sqrt(2)) $(1e300*10) $(-0.0)"\nnext i\n'
            'jump SELF l\nif "2 > 1 && 0" then "print yes" elif "1" "print elif" else '
            '"print no"\n')
    (tmp_path / "in.p").write_text(text)
    done = subprocess.run([LIGGGHTS, "-in", "in.p", "-log", "none", "-echo", "none"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=60, check=True)
    theirs = done.stdout.splitlines()[1:]
    assert expand(text)[-1][1] == tuple(theirs)


def test_shell_mkdir_is_followed_and_other_shell_commands_are_not(tmp_path):
    text = BASE.replace("run 90000", "fix p all print 10 x file post/p.txt\nrun 0").replace(
        "dump.traj", "post/dump.traj")  # Dump::Dump makes post/, FixPrint only fopens
    report = check_text(text, path="in.x", folder=tmp_path)
    assert report.refused  # LIGGGHTS cannot open the print file: post/ does not exist
    assert any("Cannot open fix print file" in p.message for p in report.problems)
    assert check_text(text.replace(" file post/p.txt", ""), path="in.x",
                      folder=tmp_path).verdict == "accept"  # the dump alone makes post/
    made = text.replace("units si", "units si\nshell mkdir post")
    assert check_text(made, path="in.x", folder=tmp_path).verdict == "accept"
    assert not (tmp_path / "post").exists()  # check writes nothing, not even a folder
    other = check_text(made.replace("shell mkdir post", "shell mkdir post\nshell rm x"),
                       folder=tmp_path)
    assert other.verdict == "cannot tell" and "shell rm" in other.cannot_tell[0]
    (tmp_path / "in.x").write_text(made)
    run_script(tmp_path / "in.x", log=io.StringIO())
    assert (tmp_path / "post" / "dump.traj").exists()
