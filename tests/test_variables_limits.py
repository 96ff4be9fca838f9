"""LIGGGHTS variables beyond single formulas: ``$(...)``, ``${name}``, the ``variable`` styles,
``next``, and formulas as deep and as long as LIGGGHTS 3.8.0 evaluates them.

The expected texts were printed by the liggghts 3.8.0 binary (``print "$(...)"``); the tests
marked ``liggghts`` print them again when it is installed.
"""

from __future__ import annotations

import contextlib
import math
import re
import shutil
import subprocess
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

import epsd3.liggghts.formula_tree as formula_tree
import epsd3.liggghts.variables as variables
from epsd3.errors import LiggghtsCompatibilityWarning, UnsupportedError
from epsd3.liggghts.formula import Formula, FormulaError, FormulaUnsupported
from epsd3.liggghts.formula_parser import MAX_FORMULA_DEPTH, MAX_FORMULA_LENGTH
from epsd3.liggghts.variables import (
    MAX_REFERENCE_DEPTH,
    SubstitutionError,
    Variables,
)

LIGGGHTS = shutil.which("liggghts")
STDBUF = shutil.which("stdbuf")  # LIGGGHTS' error->one() text is lost in its buffer otherwise


class Ctx:
    """A VariableContext with a step and a time step, and one atom."""

    def keyword(self, name):
        return {"step": 42, "dt": 1e-5}[name]

    def variable(self, name):
        raise KeyError(name)

    def atom_value(self, attribute, atom_id):
        if atom_id != 1:
            raise KeyError(atom_id)
        return 0.25

    def atom_vector(self, attribute):
        return np.array([0.25, 0.75, -1.0])

    def compute(self, compute_id, index):
        raise KeyError(compute_id)

    def fix(self, fix_id, index):
        raise KeyError(fix_id)

    def run_window(self):
        return None


CTX = Ctx()


def refusal(call) -> FormulaError:
    with pytest.raises(FormulaError) as info:
        call()
    return info.value


# ----------------------------------------------------------------------------- $(expr)
IMMEDIATE = [  # (formula, what liggghts 3.8.0 substitutes for $(formula))
    ("1e308*10", "inf"),
    ("-1e308*10", "-inf"),
    ("1e308*10-1e308*10", "-nan"),        # the x86 default NaN has its sign bit set
    ("-(1e308*10-1e308*10)", "nan"),
    ("(-1)^0.5", "-nan"),                 # pow's domain error: C gives -nan, math raises
    ("(-8)^(1/3)", "-nan"),
    ("sin(1e308*10)", "-nan"), ("cos(1e308*10)", "-nan"), ("tan(1e308*10)", "-nan"),
    ("(1e308*10)%2", "-nan"),             # fmod(inf, y)
    ("abs(1e308*10-1e308*10)", "nan"),    # fabs clears the sign
    ("sqrt(1e308*10-1e308*10)", "-nan"),  # NaN passes the sqrt check and keeps its sign
    ("0^(-1)", "inf"), ("(-0)^(-1)", "-inf"),
    ("2^0.5", "1.4142135623730951455"),
    ("1/3", "0.33333333333333331483"),
    ("0.1", "0.10000000000000000555"),
    ("1e-320", "9.9998886718268300541e-321"),
    ("-0", "-0"),
    ("2^3^2", "64"),
]


@pytest.mark.parametrize(("text", "printed"), IMMEDIATE)
def test_immediate_is_liggghts_percent_20g(text, printed):
    assert Variables().immediate(text, CTX) == printed


def test_immediate_errors_are_liggghts_errors():
    store = Variables()
    assert refusal(lambda: store.immediate("1/0", CTX)).reason == \
        "Divide by 0 in variable formula"
    assert refusal(lambda: store.immediate("", CTX)).reason == \
        "Invalid syntax in variable formula"
    assert refusal(lambda: store.immediate("v_nope", CTX)).reason == \
        "Invalid variable name in variable formula"
    store.define("a", "equal", "1/3")
    store.define("i", "index", "2.5x")
    assert store.immediate("v_a*3+v_i", CTX) == "3.4999999999999991118"  # v_a is %.15g
    assert store.compute_equal("v_a*3", CTX) == 0.333333333333333 * 3


# ----------------------------------------------------------------------------- ${name}
def test_retrieve_texts_and_illegal_substitution():
    store = Variables()
    store.define("a", "equal", "1/3")
    store.define("n", "equal", "1e308*10-1e308*10")
    store.define("s", "string", "text with spaces")
    store.define("x", "atom", "x")
    assert store.retrieve("a", CTX) == "0.333333333333333"
    assert store.retrieve("n", CTX) == "-nan"  # as C's %.15g
    assert store.retrieve("s", CTX) == "text with spaces"
    for name, hint in [("nope", "not defined"), ("x", "atom-style")]:
        error = refusal(lambda name=name: store.retrieve(name, CTX))
        assert isinstance(error, SubstitutionError)
        assert error.reason == "Substitution for illegal variable" and hint in str(error)
    store.define("b", "equal", "1/0")
    error = refusal(lambda: store.retrieve("b", CTX))  # the formula's error, not illegal
    assert not isinstance(error, SubstitutionError)
    assert error.reason == "Divide by 0 in variable formula"


def test_memoized_retrieve_keeps_the_text():
    store = Variables()
    store.define("a", "equal", "step/7")
    store.define("b", "equal", "v_a*7")
    plain = (store.retrieve("a", CTX), store.evaluate("b", CTX))
    with store.memoized():
        assert (store.retrieve("a", CTX), store.evaluate("b", CTX)) == plain
        assert (store.retrieve("a", CTX), store.evaluate("b", CTX)) == plain


# ----------------------------------------------------------------------------- styles
def test_one_partition_world_universe_uloop_and_next(tmp_path):
    """The sequence liggghts 3.8.0 prints for the script of ``UNIVERSE_SCRIPT``."""
    store, printed = Variables(), []
    store.define("w", "world", "abc")
    printed.append(store.retrieve("w", CTX))
    store.define("u", "universe", "a", "b", "c")
    store.define("l", "uloop", "3", "pad")
    printed.append(store.retrieve("u", CTX) + " " + store.retrieve("l", CTX))
    assert store.next(["u", "l"], echo=printed.append) is False
    printed.append(store.retrieve("u", CTX) + " " + store.retrieve("l", CTX))
    store.define("u2", "universe", "x", "y", "z")  # resets LIGGGHTS' shared counter
    store.next(["u2"], echo=printed.append)
    printed.append(store.retrieve("u2", CTX) + " " + store.retrieve("u", CTX))
    store.next(["u"], echo=printed.append)
    printed.append(store.retrieve("u", CTX) + " " + store.retrieve("l", CTX))
    assert printed == UNIVERSE_PRINTED
    assert store.next(["u"], echo=printed.append) is True and "u" not in store
    assert refusal(lambda: store.define("w2", "world", "a", "b")).reason == \
        "World variable count doesn't match # of partitions"
    assert refusal(lambda: store.define("u3", "universe", "a", "b")).reason == \
        "All universe/uloop variables must have same # of values"
    assert refusal(lambda: store.define("u4", "uloop", "0")).reason == \
        "Universe/uloop variable count < # of partitions"


UNIVERSE_SCRIPT = """\
variable w world abc
print "${w}"
variable u universe a b c
variable l uloop 3 pad
print "${u} ${l}"
next u l
print "${u} ${l}"
variable u2 universe x y z
next u2
print "${u2} ${u}"
next u
print "${u} ${l}"
"""
UNIVERSE_PRINTED = ["abc", "a 1", "Increment via next: value 2 on partition 0", "b 2",
                    "Increment via next: value 2 on partition 0", "y b",
                    "Increment via next: value 3 on partition 0", "c 2"]


def test_index_loop_next_and_exhaustion():
    store = Variables()
    store.define("i", "index", "p", "q")
    store.define("j", "index", "1", "2", "3")
    store.define("lp", "loop", "3", "12", "pad")
    store.define("neg", "loop", "-2", "1", "pad")
    assert [store.retrieve(n, CTX) for n in ("i", "lp", "neg")] == ["p", "03", "-2"]
    assert store.next(["i", "j"]) is False
    assert (store.retrieve("i", CTX), store.retrieve("j", CTX)) == ("q", "2")
    assert store.next(["i", "j"]) is True  # i ran out: deleted, j advanced all the same
    assert "i" not in store and store.retrieve("j", CTX) == "3"
    store.define("i", "index", "new")  # can be defined anew
    assert store.retrieve("i", CTX) == "new"
    store.next(["lp"])
    assert store.retrieve("lp", CTX) == "04"
    store.define("z", "loop", "0", "0")
    assert store.retrieve("z", CTX) == "0" and store.next(["z"]) is True


NEXT_ERRORS = [
    ([], "Illegal next command"),
    (["nope"], "Invalid variable in next command"),
    (["i", "lp"], "All variables in next command must be same style"),
    (["s"], "Invalid variable style with next command"),
    (["e"], "Invalid variable style with next command"),
    (["g"], "Invalid variable style with next command"),
]


@pytest.mark.parametrize(("names", "message"), NEXT_ERRORS)
def test_next_errors(names, message):
    store = Variables(environ={})
    store.define("i", "index", "1", "2")
    store.define("lp", "loop", "2")
    store.define("s", "string", "x")
    store.define("e", "equal", "1")
    store.define("g", "getenv", "HOME")
    assert refusal(lambda: store.next(names)).reason == message
    assert store.retrieve("i", CTX) == "1"  # nothing advanced


DEFINE_ERRORS = [  # checked against liggghts 3.8.0 by test_define_errors_agree_with_liggghts
    (("a", "index"), "Illegal variable command"),
    (("a", "loop"), "Illegal variable command"),
    (("a", "loop", "0"), "Illegal variable command"),
    (("a", "loop", "5", "3"), "Illegal variable command"),
    (("a", "loop", "1", "2", "3"), "Illegal variable command"),
    (("a", "loop", "3x"), "Expected integer parameter in input script or data file"),
    (("a", "loop", "99999999999999999999"), "Illegal variable command"),  # atoi: -1
    (("a", "uloop", "2", "zap"), "Illegal variable command"),
    (("a", "world"), "Illegal variable command"),
    (("a", "string", "x", "y"), "Illegal variable command"),
    (("a", "equal"), "Illegal variable command"),
    (("a", "getenv"), "Illegal variable command"),
    (("a", "file", "x", "y"), "Illegal variable command"),
    (("a", "internal", "1"), "Illegal variable command"),  # not in LIGGGHTS 3.8.0
    (("a", "delete", "x"), "Illegal variable command"),
    (("a-b", "equal", "1"), "Variable name must be alphanumeric or underscore characters"),
    (("a-b", "index", "1"), "Variable name must be alphanumeric or underscore characters"),
    (("a-b", "bogus", "1"), "Illegal variable command"),  # the name is checked last
    (("s", "equal", "1"), "Cannot redefine variable as a different style"),
    (("e", "string", "1"), "Cannot redefine variable as a different style"),
    (("a", "file", "no_such_file"), "Cannot open file variable file no_such_file"),
    (("a", "file", "empty.txt"), "File variable could not read value"),
]


@pytest.mark.parametrize(("args", "message"), DEFINE_ERRORS)
def test_define_errors(args, message, tmp_path):
    (tmp_path / "empty.txt").write_text("# nothing\n\n   \n")
    store = Variables(directory=tmp_path)
    store.define("s", "string", "x")
    store.define("e", "equal", "1")
    assert refusal(lambda: store.define(*args)).reason == message


def test_kept_and_replaced_definitions(tmp_path):
    (tmp_path / "v.txt").write_text("1\n2\n")
    store = Variables(directory=tmp_path, environ={"A": "1", "B": "2"})
    store.define("i", "index", "a")
    for style, args in [("index", ("b",)), ("loop", ()), ("loop", ("x",)), ("world", ("w",)),
                        ("universe", ("u",)), ("file", ("missing",))]:
        store.define("i", style, *args)  # an existing name: LIGGGHTS returns before checking
    assert store.style("i") == "index" and store.retrieve("i", CTX) == "a"
    store.define("g", "getenv", "A")
    store.define("g", "getenv", "B")
    assert store.retrieve("g", CTX) == "2"
    store.define("f", "file", "v.txt")
    store.define("f", "file", "other.txt")  # kept
    assert store.retrieve("f", CTX) == "1" and store.names() == ["i", "g", "f"]
    store.define("", "string", "empty name")  # LIGGGHTS accepts it (its loop sees no char)
    assert store.retrieve("", CTX) == "empty name"


def test_atomfile_is_unsupported_not_refused():
    error = refusal(lambda: Variables().define("a", "atomfile", "f.txt"))
    assert isinstance(error, FormulaUnsupported) and isinstance(error, UnsupportedError)
    error = refusal(lambda: Formula.parse("count(all)"))
    assert isinstance(error, FormulaUnsupported)
    assert not isinstance(refusal(lambda: Formula.parse("1+")), UnsupportedError)


FILE_BYTES = b"  first second # c\n\n# only\n\r\n" + b"x" * 300 + b"\nab\0cd\nlast"


def test_file_variable_reads_as_fgets(tmp_path):
    """LIGGGHTS' 256-byte fgets: a long line is cut, and each piece loses its last byte."""
    (tmp_path / "vals.txt").write_bytes(FILE_BYTES)
    store = Variables(directory=tmp_path)
    store.define("f", "file", "vals.txt")
    seen = [store.retrieve("f", CTX)]
    while not store.next(["f"]):
        seen.append(store.retrieve("f", CTX))
    assert seen == FILE_VALUES and "f" not in store


FILE_VALUES = ["  first", "x" * 254, "x" * 45, "a", "las"]  # C strings end at a NUL byte


def test_file_variable_size_limit(tmp_path, monkeypatch):
    monkeypatch.setattr(variables, "MAX_VARIABLE_FILE_BYTES", 10)
    (tmp_path / "big.txt").write_text("1\n" * 6)
    error = refusal(lambda: Variables(directory=tmp_path).define("f", "file", "big.txt"))
    assert isinstance(error, FormulaUnsupported)  # LIGGGHTS reads it: check cannot tell
    assert error.reason == "File of file-style variable too large"
    assert "MAX_VARIABLE_FILE_BYTES = 10 bytes" in str(error)


# ----------------------------------------------------------------------------- limits
@pytest.mark.parametrize("depth", [1000, 5000, MAX_FORMULA_DEPTH])
def test_deep_parentheses(depth):
    assert Formula.parse("(" * depth + "1.5" + ")" * depth).evaluate(CTX) == 1.5
    nested = "sqrt(" * depth + "1" + ")" * depth
    assert Formula.parse(nested).evaluate(CTX) == 1.0
    right = "".join("1-(" for _ in range(depth)) + "0" + ")" * depth  # 1-(1-(1-...))
    assert Formula.parse(right).evaluate(CTX) == float(depth % 2)


def test_too_deep_and_too_long_are_refused_before_parsing():
    deep = "(" * (MAX_FORMULA_DEPTH + 1) + "1" + ")" * (MAX_FORMULA_DEPTH + 1)
    error = refusal(lambda: Formula.parse(deep))
    assert error.reason == "Formula nested too deeply" and error.position == MAX_FORMULA_DEPTH
    assert "MAX_FORMULA_DEPTH = 10000" in str(error) and isinstance(error, UnsupportedError)
    assert len(str(error)) < 400  # the message shows a window around the position
    long = "1" * (MAX_FORMULA_LENGTH + 1)
    error = refusal(lambda: Formula.parse(long))
    assert error.reason == "Formula too long" and isinstance(error, UnsupportedError)
    assert f"MAX_FORMULA_LENGTH = {MAX_FORMULA_LENGTH}" in str(error)


def test_longest_formula_is_parsed():
    text = "+".join(["1"] * (MAX_FORMULA_LENGTH // 2))
    assert Formula.parse(text).evaluate(CTX) == MAX_FORMULA_LENGTH // 2


def test_long_sums_and_unary_chains():
    terms = [float(k % 7) / 8.0 + k for k in range(10000)]
    total = 0.0
    for term in terms:  # left to right, as LIGGGHTS
        total += term
    assert Formula.parse("+".join(repr(t) for t in terms)).evaluate(CTX) == total
    assert Formula.parse("+".join(["0.1"] * 10000)).evaluate(CTX) == 1000.0000000001588
    with pytest.warns(LiggghtsCompatibilityWarning):  # LIGGGHTS overflows its stack here
        assert Formula.parse("-" * 1001 + "2").evaluate(CTX) == -2.0
    atom = Formula.parse("+".join(["x"] * 5000) + "&&1/x[1]", style="atom").evaluate(CTX)
    np.testing.assert_array_equal(atom, [1.0, 1.0, 1.0])


def test_reference_chains_up_to_the_limit():
    store = Variables()
    store.define("v0", "equal", "1")
    for k in range(1, MAX_REFERENCE_DEPTH + 1):
        store.define(f"v{k}", "equal", f"{'(' * 30}v_v{k - 1}+1{')' * 30}")
    assert store.evaluate(f"v{MAX_REFERENCE_DEPTH - 1}", CTX) == MAX_REFERENCE_DEPTH
    error = refusal(lambda: store.evaluate(f"v{MAX_REFERENCE_DEPTH}", CTX))
    assert error.reason == "Variable references nested too deeply"
    assert isinstance(error, FormulaUnsupported)


def test_reference_chain_fits_the_default_recursion_limit():
    """The deepest chain works with little of Python's recursion limit left."""
    store = Variables()
    store.define("v0", "equal", "1")
    for k in range(1, MAX_REFERENCE_DEPTH):
        inner = "+".join(["1"] * 3) + "+" + "sqrt(" * 11 + f"v_v{k - 1}" + ")" * 11
        store.define(f"v{k}", "equal", inner)
    limit = sys.getrecursionlimit()
    try:
        sys.setrecursionlimit(900)
        value = store.evaluate(f"v{MAX_REFERENCE_DEPTH - 1}", CTX)
    finally:
        sys.setrecursionlimit(limit)
    assert math.isfinite(value)


def test_huge_bracket_index_is_c_atoi():
    error = refusal(lambda: Formula.parse("x[99999999999999999999]").evaluate(CTX))
    assert error.reason == "Invalid atom ID in variable formula"  # atoi gives -1
    assert Formula.parse("x[0000001]").evaluate(CTX) == 0.25


# ----------------------------------------------------------------------------- oracle
PREC = {"||": 1, "&&": 2, "==": 3, "!=": 3, "<": 4, "<=": 4, ">": 4, ">=": 4, "+": 5, "-": 5,
        "*": 6, "/": 6, "%": 6, "^": 7}


def reference(tree):
    """A recursive evaluation of a tree with LIGGGHTS' equal-style semantics: the oracle."""
    kind = tree[0]
    if kind == "num":
        return tree[1]
    if kind == "fn":
        a = reference(tree[2])
        return {"abs": math.fabs, "floor": math.floor, "sqrt": lambda v: math.sqrt(abs(v))}[
            tree[1]](a) * 1.0
    if kind in ("neg", "!"):
        a = reference(tree[1])
        return -a if kind == "neg" else float(a == 0.0)
    a, b = reference(tree[1]), reference(tree[2])
    if kind in "/%^" and b == 0.0:
        raise ZeroDivisionError({"/": "Divide by 0", "%": "Modulo 0", "^": "Power by 0"}[kind]
                                + " in variable formula")
    with np.errstate(all="ignore"):
        return {
            "+": lambda: a + b, "-": lambda: a - b, "*": lambda: a * b, "/": lambda: a / b,
            "%": lambda: float(np.fmod(a, b)),
            "^": lambda: float(np.float64(a) ** np.float64(b)),
            "<": lambda: float(a < b), "<=": lambda: float(a <= b), ">": lambda: float(a > b),
            ">=": lambda: float(a >= b), "==": lambda: float(a == b),
            "!=": lambda: float(a != b), "&&": lambda: float(a != 0 and b != 0),
            "||": lambda: float(a != 0 or b != 0),
        }[kind]()


def render(tree, extra):
    """The formula, every operand wrapped in ``extra`` more parentheses."""
    kind = tree[0]
    if kind == "num":
        inner = repr(tree[1])
    elif kind == "fn":
        arg = render(tree[2], extra)
        inner = f"{tree[1]}({arg if tree[1] != 'sqrt' else f'abs({arg})'})"
    elif kind in ("neg", "!"):
        inner = f"{'-' if kind == 'neg' else '!'}({render(tree[1], extra)})"
    else:
        inner = f"({render(tree[1], extra)}){kind}({render(tree[2], extra)})"
    return "(" * extra + inner + ")" * extra


numbers = st.sampled_from([0.0, 1.0, 2.0, 3.0, 0.5, 10.0, 1e-3, 7.25])
deep_trees = st.recursive(
    numbers.map(lambda v: ("num", v)),
    lambda sub: st.one_of(
        st.tuples(st.sampled_from(["neg", "!"]), sub),
        st.tuples(st.just("fn"), st.sampled_from(["abs", "floor", "sqrt"]), sub),
        st.tuples(st.sampled_from(sorted(PREC)), sub, sub)),
    max_leaves=40)


def outcome(fn):
    try:
        return fn()
    except FormulaError as error:
        return error.reason
    except ZeroDivisionError as refused:
        return str(refused)


def same(a, b):
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a):
        return math.isnan(b)
    return a == b


@pytest.mark.filterwarnings("ignore::epsd3.errors.LiggghtsCompatibilityWarning")
@settings(max_examples=60, deadline=None)
@given(tree=deep_trees, extra=st.integers(0, 3), inline=st.sampled_from([0, 3, 12]))
def test_deep_trees_evaluate_as_the_recursive_oracle(tree, extra, inline):
    """The explicit-stack walk, compiled closures and their mix agree with the oracle."""
    text = render(tree, extra)
    expected = outcome(lambda: reference(tree))
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(formula_tree, "_INLINE_HEIGHT", inline)
        assert same(outcome(lambda: Formula.parse(text).evaluate(CTX)), expected), text


ATOM_X = np.array([0.0, 1.0, -2.0, 0.5, 3.0, 0.0])


class AtomCtx(Ctx):
    def atom_value(self, attribute, atom_id):
        return float(ATOM_X[atom_id - 1])

    def atom_vector(self, attribute):
        return np.arange(1.0, 7.0) if attribute == "id" else ATOM_X


def per_atom_reference(tree):
    """The oracle of an atom-style formula over ``ATOM_X``, as LIGGGHTS computes it.

    ``collapse_tree`` first evaluates every part that does not depend on the atoms, in full
    (so its errors are raised whatever the atoms); ``eval_tree`` then evaluates the rest per
    atom with C's ``&&`` / ``||``, whose right side is skipped when the left decides.
    """

    def depends(tree):
        return tree[0] == "x" or any(depends(kid) for kid in tree[1:] if isinstance(kid, tuple))

    def collapse(tree):
        if not depends(tree):
            reference(tree)
        elif tree[0] != "x":
            for kid in tree[1:]:
                collapse(kid)

    def one(tree, x):
        kind = tree[0]
        if kind == "x":
            return x
        if not depends(tree):
            return reference(tree)
        a = one(tree[1], x)
        if kind == "&&" and a == 0.0:
            return 0.0
        if kind == "||" and a != 0.0:
            return 1.0
        b = one(tree[2], x)
        return reference((kind, ("num", a), ("num", b)))

    collapse(tree)
    return [one(tree, float(x)) for x in ATOM_X]


@pytest.mark.filterwarnings("ignore::epsd3.errors.LiggghtsCompatibilityWarning")
@settings(max_examples=80, deadline=None)
@given(tree=st.recursive(
    st.one_of(numbers.map(lambda v: ("num", v)), st.just(("x",))),
    lambda sub: st.tuples(st.sampled_from(["+", "*", "/", "&&", "||", "<"]), sub, sub),
    max_leaves=30), inline=st.sampled_from([0, 2, 12]))
@example(tree=("&&", ("x",), ("/", ("num", 1.0), ("x",))), inline=0)
@example(tree=("&&", ("x",), ("/", ("num", 1.0), ("x",))), inline=12)
@example(tree=("||", ("<", ("x",), ("num", 1.0)), ("/", ("num", 1.0), ("x",))), inline=0)
@example(tree=("&&", ("num", 0.0), ("/", ("num", 1.0), ("num", 0.0))), inline=0)
def test_atom_style_walk_matches_the_per_atom_oracle(tree, inline):
    """The && / || short cut per atom survives the explicit-stack walk."""

    def text(tree):
        if tree[0] == "num":
            return repr(tree[1])
        if tree[0] == "x":
            return "x"
        return f"({text(tree[1])}){tree[0]}({text(tree[2])})"

    expected = outcome(lambda: per_atom_reference(tree))
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(formula_tree, "_INLINE_HEIGHT", inline)
        vector = outcome(lambda: Formula.parse(text(tree), style="atom").evaluate(AtomCtx()))
    if isinstance(expected, str):
        assert vector == expected, text(tree)
    else:
        np.testing.assert_array_equal(vector, expected, err_msg=text(tree))


@settings(max_examples=300, deadline=None)
@given(text=st.text(st.sampled_from(list("()[],+-*/^%<>=!&|. 019eExv_PIsqrtamp")),
                    max_size=40))
def test_any_text_gives_a_value_or_a_formula_error(text):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LiggghtsCompatibilityWarning)
        with contextlib.suppress(FormulaError):
            Variables().immediate(text, CTX)


# ----------------------------------------------------------------------------- LIGGGHTS 3.8.0
def run_liggghts(script: str, files: dict[str, bytes] | None = None) -> str:
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "in.case").write_text(script)
        for name, data in (files or {}).items():
            (Path(tmp) / name).write_bytes(data)
        command = [LIGGGHTS, "-in", "in.case", "-log", "none", "-echo", "none"]
        done = subprocess.run([STDBUF, "-o0", *command] if STDBUF else command, cwd=tmp,
                              capture_output=True, timeout=60)
    return (done.stdout + done.stderr).decode("utf-8", "replace")


def printed_lines(out: str) -> list[str]:
    return re.findall(r"^P (.*)$", out, re.M)


needs_liggghts = pytest.mark.skipif(LIGGGHTS is None or STDBUF is None,
                                    reason="the liggghts 3.8.0 binary (and stdbuf) not on PATH")


@pytest.mark.liggghts
@needs_liggghts
def test_immediate_and_styles_agree_with_liggghts():
    lines = [f'print "P $({text})"' for text, _ in IMMEDIATE]
    universe = UNIVERSE_SCRIPT.replace('print "', 'print "P ')
    loop = 'label more\nprint "P ${f}"\nnext f\njump SELF more\n'
    files = 'variable f file vals.txt\n' + loop
    out = run_liggghts("\n".join(lines) + "\n" + universe + files, {"vals.txt": FILE_BYTES})
    got = printed_lines(out)
    assert got[:len(IMMEDIATE)] == [printed for _, printed in IMMEDIATE]
    echoed = [line for line in UNIVERSE_PRINTED if not line.startswith("Increment")]
    assert got[len(IMMEDIATE):len(IMMEDIATE) + len(echoed)] == echoed
    assert re.findall(r"^Increment via next.*$", out, re.M) == [
        line for line in UNIVERSE_PRINTED if line.startswith("Increment")]
    assert got[len(IMMEDIATE) + len(echoed):] == FILE_VALUES


@pytest.mark.liggghts
@needs_liggghts
def test_define_errors_agree_with_liggghts():
    for args, message in DEFINE_ERRORS:
        words = " ".join(args)
        out = run_liggghts(f"variable s string x\nvariable e equal 1\nvariable {words}\n",
                           {"empty.txt": b"# nothing\n\n   \n"})
        match = re.search(r"ERROR(?: on proc \d+)?: (.*?) \(", out)
        assert match is not None and match.group(1) == message, words


@pytest.mark.liggghts
@needs_liggghts
def test_next_errors_agree_with_liggghts():
    setup = ("variable i index 1 2\nvariable lp loop 2\nvariable s string x\n"
             "variable e equal 1\nvariable g getenv HOME\n")
    for names, message in NEXT_ERRORS:
        out = run_liggghts(setup + f"next {' '.join(names)}\n".replace("next \n", "next\n"))
        match = re.search(r"ERROR(?: on proc \d+)?: (.*?) \(", out)
        assert match is not None and match.group(1) == message, names
