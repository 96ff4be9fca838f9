"""LIGGGHTS variable formulas (``epsd3.liggghts.variables``), against LIGGGHTS 3.8.0's semantics.

The expected values of the tables were printed by the liggghts 3.8.0 binary; the test marked
``liggghts`` re-checks them (and the error messages) against the binary when it is installed.
"""

from __future__ import annotations

import math
import re
import shutil
import subprocess
import tempfile
import warnings
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from epsd3.errors import LiggghtsCompatibilityWarning, ParseError
from epsd3.liggghts.formula import Formula, FormulaError
from epsd3.liggghts.variables import Variables

LIGGGHTS = shutil.which("liggghts")
STDBUF = shutil.which("stdbuf")  # LIGGGHTS' error->one() text is lost in its buffer otherwise


class Ctx:
    """A VariableContext over a few atoms and dictionaries of keywords, computes and fixes."""

    def __init__(self, atoms=None, keywords=None, computes=None, fixes=None, variables=None,
                 window=None):
        self.atoms = {k: np.asarray(v) for k, v in (atoms or {}).items()}
        self.keywords = {"step": 42, "dt": 1e-5, "atoms": len(self.atoms.get("id", ())),
                         **(keywords or {})}
        self.computes, self.fixes = computes or {}, fixes or {}
        self.variables = variables or {}
        self.window = window
        self.vector_calls = 0

    def keyword(self, name):
        return self.keywords[name]

    def variable(self, name):
        return self.variables[name]

    def atom_value(self, attribute, atom_id):
        where = np.flatnonzero(self.atoms["id"] == atom_id)
        if where.size == 0:
            raise KeyError(atom_id)
        return self.atoms[attribute][where[0]]

    def atom_vector(self, attribute):
        self.vector_calls += 1
        return self.atoms[attribute]

    def compute(self, compute_id, index):
        return self.computes[compute_id, index]

    def fix(self, fix_id, index):
        return self.fixes[fix_id, index]

    def run_window(self):
        return self.window


# The two atoms of the LIGGGHTS script below (atom_style sphere; mass = 4/3 pi r^3 density).
ATOMS = {
    "id": [1, 2], "type": [1, 1],
    "x": [0.25, 0.75], "y": [0.5, -0.5], "z": [-0.125, 0.375],
    "vx": [1.5, 0.0], "vy": [-2.0, 0.0], "vz": [0.25, 0.0],
    "fx": [0.0, 0.0], "fy": [0.0, 0.0], "fz": [0.0, 0.0],
    "omegax": [0.0, 0.0], "omegay": [0.0, 0.0], "omegaz": [0.0, 0.0],
    "tqx": [0.0, 0.0], "tqy": [0.0, 0.0], "tqz": [0.0, 0.0],
    "r": [0.5, 0.25], "density": [1.0, 2000.0],
    "mass": [4.0 * math.pi / 3.0 * 0.5**3, 4.0 * math.pi / 3.0 * 0.25**3 * 2000.0],
}


def ev(text, ctx=None, style="equal"):
    return Formula.parse(text, name="t", style=style).evaluate(ctx or Ctx(ATOMS))


def reason(text, ctx=None, style="equal"):
    with pytest.raises(FormulaError) as info:
        ev(text, ctx, style)
    return info.value.reason


# ----------------------------------------------------------------------------- tables
# (formula, value printed by liggghts 3.8.0)
PRECEDENCE = [
    ("2^3^2", 64.0),            # ^ groups from the left
    ("-2^2", 4.0),              # unary minus binds tighter than ^
    ("-(2^2)", -4.0),
    ("2^-3^2", 0.015625),       # (2^-3)^2
    ("2*-3^2", 18.0),
    ("10-4-3", 3.0),
    ("2/4/8", 0.0625),
    ("1+2*3-4/2", 5.0),
    ("(1+2)*3", 9.0),
    ("7%3", 1.0),
    ("-7%3", -1.0),             # fmod: sign of the dividend
    ("7.5%-2", 1.5),
    ("2*7%4", 2.0),             # * and % share a level, left to right
    ("1+7%4", 4.0),
    ("1<2==1", 1.0),            # < binds tighter than ==
    ("2==2<1", 0.0),
    ("1||0&&0", 1.0),           # && binds tighter than ||
    ("!0+1", 2.0),              # ! binds tighter than +
    ("!!5-!0", 0.0),
    ("2 - - 3", 5.0),
    ("3>=3&&2!=2||!0", 1.0),
    ("1+2<4", 1.0),
    ("1+2*3^2", 19.0),
]
FUNCTIONS = [
    ("sqrt(16)", 4.0), ("exp(0)", 1.0), ("ln(1)", 0.0), ("log(1000)", 3.0), ("abs(-3.5)", 3.5),
    ("sin(0)", 0.0), ("cos(0)", 1.0), ("tan(0)", 0.0), ("asin(1)", math.pi / 2),
    ("acos(1)", 0.0), ("atan(1)", math.pi / 4), ("atan2(1,-1)", 3 * math.pi / 4),
    ("ceil(-1.5)", -1.0), ("floor(-1.5)", -2.0),
    ("round(2.5)", 3.0), ("round(-2.5)", -2.0), ("round(1.4999)", 1.0), ("round(-0.4)", -0.0),
    ("PI", math.pi), ("1.2.3+0", 1.2), (".5+5.", 5.5), ("2E+3+1e-5", 2000.00001),
    ("sqrt((3))*sqrt(3)", 2.9999999999999996), ("atan2(0, -1)", math.pi),
    ("stagger(10,3)", 43.0), ("logfreq(1,2,10)", 100.0), ("stride(10,100,7)", 45.0),
    ("stride(10,40,7)", 9.0e18),
]


@pytest.mark.parametrize(("text", "value"), PRECEDENCE + FUNCTIONS)
def test_value_table(text, value):
    result = ev(text)
    assert type(result) is float
    assert result == value and math.copysign(1, result) == math.copysign(1, value)


def test_overflow_and_nan_are_not_errors():
    assert ev("10^400") == math.inf
    assert ev("-10^401") == -math.inf   # (-10)^401
    assert math.isnan(ev("(-8)^(1/3)"))
    assert ev("exp(1000)") == math.inf
    assert ev("0^-1") == math.inf
    assert math.isnan(ev("sin(10^400)"))


def test_v_reference_of_equal_variable_is_rounded_to_15_digits():
    store = Variables()
    store.define("third", "equal", "1/3")
    store.define("b", "equal", "v_third*3")
    assert store.evaluate("third", Ctx()) == 1 / 3           # direct use: full precision
    assert store.evaluate("b", Ctx()) == 0.333333333333333 * 3  # v_third read as %.15g
    assert store.retrieve("third", Ctx()) == "0.333333333333333"


# ----------------------------------------------------------------------------- atoms
def test_atom_values_and_keywords():
    ctx = Ctx(ATOMS, keywords={"time": 42 * 1e-5, "vol": 8.0})
    assert ev("x[1]+vx[1]*dt", ctx) == 0.25 + 1.5 * 1e-5
    assert ev("r[2]*2 + type[2] + id[2]", ctx) == 0.5 + 1 + 2
    assert ev("mass[2]/mass[1]", ctx) == ATOMS["mass"][1] / ATOMS["mass"][0]
    assert ev("step+atoms+vol", ctx) == 52.0
    assert ev("time/dt", ctx) == 42 * 1e-5 / 1e-5


def test_computes_fixes_and_brackets():
    ctx = Ctx(ATOMS, computes={("t", None): 2.0, ("t", 3): 5.0, ("a", (2, 1)): 7.0},
              fixes={("f", 1): 0.5})
    assert ev("c_t + c_t[3]*c_a[2][1] + f_f[1]", ctx) == 2.0 + 35.0 + 0.5
    assert reason("c_nope", ctx) == "Invalid compute ID in variable formula"
    assert reason("f_f", ctx) == "Invalid fix ID in variable formula"
    per_atom = Ctx(ATOMS, computes={("pa", None): np.array([1.0, 2.0])})
    assert reason("c_pa", per_atom) == "Per-atom compute in equal-style variable formula"
    assert ev("c_pa*x", per_atom, "atom").tolist() == [0.25, 1.5]


def test_atom_style_is_vectorised():
    n = 1000
    rng = np.random.default_rng(5)
    atoms = {"id": np.arange(1, n + 1), "x": rng.uniform(-1, 1, n), "vx": rng.uniform(-1, 1, n),
             "type": rng.integers(1, 3, n), "r": rng.uniform(0.1, 0.2, n)}
    ctx = Ctx(atoms)
    formula = Formula.parse("(x > 0)*vx^2 + (type == 2)*r - x%0.3 + 2*PI", style="atom")
    result = formula.evaluate(ctx)
    assert ctx.vector_calls == 5  # once per atom vector in the formula, not per atom
    expected = ((atoms["x"] > 0) * atoms["vx"] ** 2 + (atoms["type"] == 2) * atoms["r"]
                - np.fmod(atoms["x"], 0.3) + 2 * np.pi)
    np.testing.assert_allclose(result, expected, rtol=1e-15)
    assert result.dtype == np.float64 and result.shape == (n,)
    # a result independent of the atoms is spread over them; a copy, never the context's array
    assert Formula.parse("2*3", style="atom").evaluate(ctx).tolist() == [6.0] * n
    x = Formula.parse("x", style="atom").evaluate(ctx)
    x[0] = 99.0
    assert atoms["x"][0] != 99.0


def test_atom_style_group_and_atom_references():
    ctx = Ctx(ATOMS)
    formula = Formula.parse("1/(x-0.25)", style="atom")
    assert formula.evaluate(ctx, group=np.array([False, True])).tolist() == [0.0, 2.0]
    with pytest.raises(FormulaError, match="Divide by 0"):
        formula.evaluate(ctx)
    store = Variables()
    store.define("a", "atom", "(x-0.25)*2")
    store.define("b", "equal", "v_a[2] + 1")
    store.define("c", "equal", "v_a")
    store.define("d", "atom", "v_a + v_b")
    assert store.evaluate("b", ctx) == 2.0
    assert store.evaluate("d", ctx).tolist() == [2.0, 3.0]
    with pytest.raises(FormulaError) as info:
        store.evaluate("c", ctx)
    assert info.value.reason == "Atom-style variable in equal-style variable formula"
    store.define("e", "equal", "v_b[1]")
    with pytest.raises(FormulaError, match="Mismatched variable"):
        store.evaluate("e", ctx)


def test_atom_style_logical_operators_skip_decided_atoms():
    # as LIGGGHTS 3.8.0 (checked): the right side is not evaluated where the left decides ...
    assert ev("(x>0.5)&&(1/(x-0.25)>0)", style="atom").tolist() == [0.0, 1.0]
    assert ev("(x<0.5)||(1/(x-0.25)>0)", style="atom").tolist() == [1.0, 1.0]
    assert ev("(x>0.5)&&sqrt(x-0.6)", style="atom").tolist() == [0.0, 1.0]
    # ... but * has no short cut, and parts that do not depend on the atoms are always evaluated
    assert reason("(x>0.5)*(1/(x-0.25))", style="atom") == "Divide by 0 in variable formula"
    assert reason("0&&(1/(1-1)+x)", style="atom") == "Divide by 0 in variable formula"
    assert reason("0&&1/0") == "Divide by 0 in variable formula"
    # an inlined atom-style variable takes part in the short cut
    store = Variables()
    store.define("inv", "atom", "1/(x-0.25)")
    store.define("safe", "atom", "(x>0.5)&&v_inv")
    assert store.evaluate("safe", Ctx(ATOMS)).tolist() == [0.0, 1.0]


# ----------------------------------------------------------------------------- the store
def test_references_and_cycles():
    store = Variables()
    store.define("a", "equal", "v_b + 1")
    store.define("b", "equal", "2*v_c")
    store.define("c", "equal", "3")
    assert store.formula("a").references == frozenset({"b"})
    assert store.evaluate("a", Ctx()) == 7.0
    store.define("c", "equal", "v_a")  # equal-style variables can be redefined
    with pytest.raises(FormulaError) as info:
        store.evaluate("a", Ctx())
    assert info.value.reason == "Variable has circular dependency"
    assert "v_a -> v_b -> v_c -> v_a" in str(info.value)
    store.define("self", "atom", "x + v_self")
    with pytest.raises(FormulaError, match="v_self -> v_self"):
        store.evaluate("self", Ctx(ATOMS))
    store.define("u", "equal", "v_undefined")
    with pytest.raises(FormulaError, match="Invalid variable name in variable formula"):
        store.evaluate("u", Ctx())


def test_memoized_block_evaluates_each_equal_variable_once():
    store = Variables()
    store.define("dx", "equal", "step*2")
    store.define("f", "equal", "v_dx/3 + v_dx")
    ctx = Ctx()
    plain = store.evaluate("f", ctx)
    with store.memoized():
        assert store.evaluate("f", ctx) == plain  # the same bits
        assert store.evaluate("dx", ctx) == 84.0
        ctx.keywords["step"] = 1000  # inside the block the state is taken as fixed
        assert store.evaluate("f", ctx) == plain
        assert store.evaluate("dx", ctx) == 84.0
    assert store.evaluate("dx", ctx) == 2000.0  # nothing is kept after the block


def test_styles_and_redefinition():
    store = Variables()
    store.define("i", "index", "7", "8")
    store.define("i", "index", "9")  # ignored: index variables are not redefined
    store.define("s", "string", "2.5e1xyz")
    store.define("s", "string", "2.5")
    store.define("l", "loop", "5", "12", "pad")
    store.define("n", "loop", "3")
    store.define("e", "equal", "v_i + v_s + v_l + v_n")
    assert store.evaluate("e", Ctx()) == 7 + 2.5 + 5 + 1
    assert [store.retrieve(k, Ctx()) for k in "isl"] == ["7", "2.5", "05"]
    assert store.style("l") == "loop" and store.names() == ["i", "s", "l", "n", "e"]
    with pytest.raises(ParseError, match="Cannot redefine variable as a different style"):
        store.define("e", "atom", "x")
    with pytest.raises(ParseError, match="Cannot redefine variable as a different style"):
        store.define("s", "equal", "1")
    store.define("e", "delete")
    store.define("e", "atom", "x")
    assert store.style("e") == "atom"
    with pytest.raises(FormulaError, match="Substitution for illegal variable"):
        store.retrieve("e", Ctx())
    with pytest.raises(ParseError, match="not equal-style or atom-style"):
        store.evaluate("s", Ctx())
    for bad in [("a-b", "equal", "1"), ("a", "equal", "1", "+", "2"), ("a", "loop", "0"),
                ("a", "loop", "5", "3"), ("a", "loop", "x"), ("a", "bogus", "1"),
                ("a", "index")]:
        with pytest.raises(ParseError):
            store.define(*bad)
    with pytest.raises(ParseError, match="atomfile-style variables are not supported by epsd3"):
        store.define("f", "atomfile", "values.txt")


def test_a_bad_formula_is_reported_when_used():
    store = Variables()
    store.define("bad", "equal", "1+")  # LIGGGHTS parses a formula only when it evaluates it
    with pytest.raises(FormulaError, match="Invalid syntax"):
        store.evaluate("bad", Ctx())
    with pytest.raises(FormulaError, match="Invalid syntax"):
        store.formula("bad")


# ----------------------------------------------------------------------------- errors
ERRORS = [  # (formula, LIGGGHTS' message); all but the last five checked against the binary
    ("1/0", "Divide by 0 in variable formula"),
    ("5%(2-2)", "Modulo 0 in variable formula"),
    ("2^0", "Power by 0 in variable formula"),  # sic, LIGGGHTS 3.8.0
    ("sqrt(-1)", "Sqrt of negative value in variable formula"),
    ("ln(0)", "Log of zero/negative value in variable formula"),
    ("log(-1)", "Log of zero/negative value in variable formula"),
    ("asin(2)", "Arcsin of invalid value in variable formula"),
    ("acos(-1.5)", "Arccos of invalid value in variable formula"),
    ("(1+2", "Invalid syntax in variable formula"),
    ("1+2)", "Invalid syntax in variable formula"),
    ("1+", "Invalid syntax in variable formula"),
    ("+1", "Invalid syntax in variable formula"),
    ("2 3", "Invalid syntax in variable formula"),
    ("1 ! 2", "Invalid syntax in variable formula"),
    ("1=1", "Invalid syntax in variable formula"),
    ("1&2", "Invalid syntax in variable formula"),
    ("()", "Invalid syntax in variable formula"),
    ("", "Invalid syntax in variable formula"),
    ("atan2(1,)", "Invalid syntax in variable formula"),
    ("sqrt(1,2)", "Invalid math function in variable formula"),
    ("stagger(3,10)", "Invalid math function in variable formula"),
    ("foo(1)", "Invalid math/group/special function in variable formula"),
    ("sqrt (2)", "Invalid thermo keyword in variable formula"),
    ("nosuchkeyword", "Invalid thermo keyword in variable formula"),
    ("x[0]", "Index between variable brackets must be positive"),
    ("x[1", "Mismatched brackets in variable"),
    ("x[]", "Empty brackets in variable"),
    ("x[ 1]", "Non digit character between brackets in variable"),
    ("radius[1]", "Invalid atom vector in variable formula"),
    ("x", "Atom vector in equal-style variable formula"),
    ("density", "Atom vector in equal-style variable formula"),
    ("ramp(0,1)", "Cannot use ramp in variable formula between runs"),
    ("v_nosuch", "Invalid variable name in variable formula"),
    ("c_nosuch", "Invalid compute ID in variable formula"),
    # epsd3's own refusals and checks (LIGGGHTS evaluates these or reads garbage)
    # LIGGGHTS' seed rule for the generator random() and normal() make (12345 = 3*5*823)
    ("random(0,1,12345)", "Random number generation: It is required that the random seed "
                          "value is > 10000 and a prime number."),
    ("normal(0,1,-3)", "Invalid math function in variable formula"),
    ("normal(0,-1,10007)", "Invalid math function in variable formula"),
    ("count(all)", "count() is not supported by epsd3"),
    ("sum(c_t)", "sum() is not supported by epsd3"),
    ("x[7]", "Invalid atom ID in variable formula"),
]


@pytest.mark.parametrize(("text", "message"), ERRORS)
def test_error_messages(text, message):
    store = Variables()
    store.define("e", "equal", text)
    with pytest.raises(FormulaError) as info:
        store.evaluate("e", Ctx(ATOMS))
    assert info.value.reason == message
    assert info.value.variable == "e" and str(info.value).startswith(f"variable e: {message}")
    assert text in str(info.value)


def test_error_positions_and_hints():
    with pytest.raises(FormulaError) as info:
        Formula.parse("1 + (2*3", name="v")
    assert info.value.position == 4 and "never closed" in str(info.value)
    assert str(info.value).endswith("\n    1 + (2*3\n        ^")
    with pytest.raises(FormulaError) as info:
        ev("2 + 1/(x[1]-0.25)")
    assert info.value.position == 5 and info.value.formula == "2 + 1/(x[1]-0.25)"
    with pytest.raises(FormulaError, match="The random seed used was 5"):
        Variables().compute_equal("random(0,1,5)", Ctx(ATOMS))
    with pytest.raises(FormulaError, match="LIGGGHTS calls the radius r"):
        Formula.parse("radius", style="atom")
    with pytest.raises(FormulaError, match="takes 2 argument"):
        Formula.parse("atan2(1)")
    assert isinstance(info.value, ParseError) and isinstance(info.value, ValueError)


def test_run_functions():
    ctx = Ctx(keywords={"step": 45}, window=(40, 60))
    assert ev("ramp(0,1)", ctx) == 0.25
    assert ev("vdisplace(1,2)", ctx) == 1 + 2 * 5.0 * 1e-5
    omega = 2.0 * math.pi / 1e-4
    assert ev("swiggle(0.5,1,1e-4)", ctx) == 0.5 + math.sin(omega * 5.0 * 1e-5)
    assert ev("cwiggle(0.5,1,1e-4)", ctx) == 0.5 + (1.0 - math.cos(omega * 5.0 * 1e-5))
    assert reason("swiggle(0,1,0)", ctx) == "Invalid math function in variable formula"
    assert reason("vdisplace(0,1)", Ctx()) == "Cannot use vdisplace in variable formula " \
                                             "between runs"


def test_liggghts_compatibility_warnings():
    with pytest.warns(LiggghtsCompatibilityWarning, match="overflows its stack"):
        assert Formula.parse("0||0&&1==1<2+1").evaluate(Ctx()) == 0.0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Formula.parse("1+2*3^-2")  # 4 operands and 4 operators: fits
        Formula.parse("(0||0)&&(1==(1<2+1))")
        Formula.parse("!x[1]")  # ! is fine in an equal-style formula
    with pytest.warns(LiggghtsCompatibilityWarning, match="'!' in an atom-style"):
        assert ev("!(x-0.25)", style="atom").tolist() == [1.0, 0.0]
    with pytest.warns(LiggghtsCompatibilityWarning, match="cwiggle"):
        Formula.parse("swiggle(x,1,2)", style="atom")


# ----------------------------------------------------------------------------- hypothesis
BINARY = ["+", "-", "*", "/", "%", "^", "<", "<=", ">", ">=", "==", "!=", "&&", "||"]
PREC = {"||": 1, "&&": 2, "==": 3, "!=": 3, "<": 4, "<=": 4, ">": 4, ">=": 4, "+": 5, "-": 5,
        "*": 6, "/": 6, "%": 6, "^": 7}


class RefusedError(Exception):
    pass


def reference(tree):
    """Evaluate a tree directly with LIGGGHTS' equal-style semantics (no short cuts)."""
    kind = tree[0]
    if kind == "num":
        return tree[1]
    if kind in ("neg", "!"):
        a = reference(tree[1])
        return -a if kind == "neg" else float(a == 0.0)
    a, b = reference(tree[1]), reference(tree[2])
    if kind in "/%^" and b == 0.0:
        raise RefusedError({"/": "Divide by 0", "%": "Modulo 0", "^": "Power by 0"}[kind]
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


def render(tree, atom_text=None):
    """Tokens of the tree with the fewest parentheses LIGGGHTS' precedence allows."""
    kind = tree[0]
    if kind == "num":
        return [repr(tree[1])]
    if kind == "atom":
        name = "xyz"[tree[1]]
        return [name if atom_text is None else f"{name}[{atom_text}]"]
    if kind in ("neg", "!"):
        inner = render(tree[1], atom_text)
        if tree[1][0] in PREC:
            inner = ["(", *inner, ")"]
        return ["-" if kind == "neg" else "!", *inner]
    left, right = render(tree[1], atom_text), render(tree[2], atom_text)
    if tree[1][0] in PREC and PREC[tree[1][0]] < PREC[kind]:
        left = ["(", *left, ")"]
    if tree[2][0] in PREC and PREC[tree[2][0]] <= PREC[kind]:  # every operator groups left
        right = ["(", *right, ")"]
    return [*left, kind, *right]


numbers = st.one_of(st.sampled_from([0.0, 1.0, 2.0, 3.0, 0.5, 10.0]),
                    st.floats(0, 1e6, allow_nan=False, allow_infinity=False).map(abs))
leaves = numbers.map(lambda v: ("num", v))


def trees(leaf, ops=BINARY):
    return st.recursive(
        leaf, lambda sub: st.one_of(
            st.tuples(st.sampled_from(["neg", "!"]), sub),
            st.tuples(st.sampled_from(ops), sub, sub)),
        max_leaves=12)


def outcome(fn):
    """A value, or the error message."""
    try:
        return fn()
    except FormulaError as error:
        return error.reason
    except RefusedError as refused:
        return str(refused)


def same(a, b):
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a):
        return math.isnan(b)
    return a == b


@pytest.mark.filterwarnings("ignore::epsd3.errors.LiggghtsCompatibilityWarning")
@given(tree=trees(leaves), data=st.data())
def test_rendered_trees_evaluate_as_the_tree(tree, data):
    tokens = render(tree)
    gaps = data.draw(st.lists(st.sampled_from(["", " ", "\t "]), min_size=len(tokens),
                              max_size=len(tokens)))
    text = "".join(g + t for g, t in zip(gaps, tokens, strict=True))
    ours = outcome(lambda: Formula.parse(text).evaluate(Ctx()))
    assert same(ours, outcome(lambda: reference(tree))), text
    full = parenthesised(tree)
    assert same(outcome(lambda: Formula.parse(full).evaluate(Ctx())), ours), full


def parenthesised(tree):
    kind = tree[0]
    if kind == "num":
        return repr(tree[1])
    if kind in ("neg", "!"):
        return f"({'-' if kind == 'neg' else '!'}{parenthesised(tree[1])})"
    return f"({parenthesised(tree[1])}{kind}{parenthesised(tree[2])})"


ATOM_POOL = np.array([[0.0, 1.0, -2.0, 0.5, 3.0, 0.0],
                      [1.0, 0.0, 0.5, -1.5, 0.0, 2.0],
                      [2.0, 2.0, 0.0, 0.25, -1.0, 1.0]])
atom_leaves = st.one_of(leaves, st.integers(0, 2).map(lambda k: ("atom", k)))


@pytest.mark.filterwarnings("ignore::epsd3.errors.LiggghtsCompatibilityWarning")
@given(tree=trees(atom_leaves, [op for op in BINARY if op != "^"]))
def test_atom_style_matches_per_atom_evaluation(tree):
    """One vectorised evaluation equals the equal-style evaluation with x[N] for each atom."""
    n = ATOM_POOL.shape[1]
    ctx = Ctx({"id": np.arange(1, n + 1), "x": ATOM_POOL[0], "y": ATOM_POOL[1],
               "z": ATOM_POOL[2]})
    per_atom = [outcome(lambda i=i: Formula.parse(" ".join(render(tree, str(i + 1))))
                        .evaluate(ctx)) for i in range(n)]
    vector = outcome(lambda: Formula.parse(" ".join(render(tree)), style="atom").evaluate(ctx))
    if all(isinstance(v, float) for v in per_atom):
        np.testing.assert_array_equal(vector, per_atom)
    if isinstance(vector, str):  # then some atom fails (the && / || short cut may avoid some)
        assert any(isinstance(v, str) for v in per_atom)


# ----------------------------------------------------------------------------- LIGGGHTS 3.8.0
BASE = """\
atom_style sphere
atom_modify map array sort 0 0
boundary f f f
newton off
communicate single vel yes
units si
region reg block -1 1 -1 1 -1 1 units box
create_box 1 reg
create_atoms 1 single 0.25 0.5 -0.125 units box
create_atoms 1 single 0.75 -0.5 0.375 units box
set atom 1 vx 1.5 vy -2.0 vz 0.25
set atom 2 diameter 0.5 density 2000
timestep 1e-5
reset_timestep 42
"""
SETUP = """\
variable third equal 1/3
variable s string 2.5
variable l loop 5 12 pad
variable ix index 7 8
variable va atom "(x-0.25)*2+r*vx"
"""
DIFFERENTIAL = [text for text, _ in PRECEDENCE + FUNCTIONS] + [
    "sqrt(2)", "exp(1.5)", "ln(10)", "log(7)", "sin(1)", "cos(1)", "tan(1)", "asin(0.3)",
    "acos(0.3)", "atan(3)", "2^0.5", "1.5^-2.25", "0.1+0.2", "1/3*3", "(-8)^(1/3)", "10^400",
    "round(0.49999999999999994)", "x[1]+vx[1]*dt", "r[2]*2", "mass[2]/mass[1]",
    "type[2]+id[2]", "step+atoms", "time/dt", "omegax[1]+fz[2]+tqy[1]",
    "exp(-((x[2]-x[1])^2+(y[2]-y[1])^2)/r[1])", "v_third*3", "v_s*2+v_l+v_ix",
    "v_va[1]", "v_va[2]",
]
DURING_RUN = ["step", "ramp(0,1)", "vdisplace(1,2)", "swiggle(0.5,1,1e-4)",
              "cwiggle(0.5,1,1e-4)", "elapsed", "time", "stagger(10,3)", "logfreq(1,2,10)"]


def run_liggghts(script: str) -> str:
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "in.case").write_text(script)
        command = [LIGGGHTS, "-in", "in.case", "-log", "none", "-echo", "none"]
        done = subprocess.run([STDBUF, "-o0", *command] if STDBUF else command, cwd=tmp,
                              capture_output=True, timeout=30)
    return (done.stdout + done.stderr).decode("utf-8", "replace")


def liggghts_number(word: str) -> float:
    return math.nan if word.lstrip("-") == "nan" else float(word)


@pytest.mark.liggghts
@pytest.mark.skipif(LIGGGHTS is None, reason="the liggghts 3.8.0 binary is not on PATH")
def test_formulas_agree_with_liggghts():
    lines = [f'print "R{k} $({text})"' for k, text in enumerate(DIFFERENTIAL)]
    probe = "$(mass[1]) $(mass[2]) $(time)"
    during = " ".join(f"$({text})" for text in DURING_RUN)
    script = (BASE + SETUP + f'print "M {probe}"\n' + "\n".join(lines) + "\n"
              + f'fix p all print 5 "P {during}"\nrun 10 start 40 stop 60\n')
    out = run_liggghts(script)
    assert "ERROR" not in out, out[-2000:]
    mass1, mass2, time = map(float, re.search(r"^M (\S+) (\S+) (\S+)$", out, re.M).groups())
    atoms = {**ATOMS, "mass": [mass1, mass2]}
    store = Variables()
    for line in SETUP.splitlines():
        _, name, style, *args = line.replace('"', "").split(" ", 3)
        store.define(name, style, *(args[0].split() if style in ("loop", "index") else args))
    printed = dict(re.findall(r"^R(\d+) (\S+)$", out, re.M))
    assert len(printed) == len(DIFFERENTIAL)
    ctx = Ctx(atoms, keywords={"time": time})
    for k, text in enumerate(DIFFERENTIAL):
        store.define("probe", "equal", text)
        check(store.evaluate("probe", ctx), liggghts_number(printed[str(k)]), text)
    for row in re.findall(r"^P (.*)$", out, re.M):
        values = [liggghts_number(w) for w in row.split()]
        step = int(values[0])
        run = Ctx(atoms, keywords={"step": step, "elapsed": step - 42, "time": values[6]},
                  window=(40, 60))
        for text, value in zip(DURING_RUN, values, strict=True):
            check(ev(text, run), value, text)


def check(ours: float, theirs: float, text: str) -> None:
    if math.isnan(theirs):
        assert math.isnan(ours), text
    else:  # the same C library computes both: the same bits
        assert ours == theirs, text


LIGGGHTS_ERRORS = [case for case in ERRORS if "epsd3" not in case[1] and case[0] != "x[7]"]
ATOM_ERRORS = [("(x>0.5)*(1/(x-0.25))", "Divide by 0 in variable formula"),
               ("0&&(1/(1-1)+x)", "Divide by 0 in variable formula"),
               ("2^(x-x)", "Power by 0 in variable formula"),
               ("x%(x-0.25)", "Modulo 0 in variable formula"),
               ("!(x-0.25)", "Invalid syntax in variable formula")]  # epsd3 warns, evaluates


def liggghts_error(case: tuple[str, str, str]) -> str | None:
    text, _, style = case
    use = '"E $(v_e[1])"' if style == "atom" else '"E ${e}"'
    out = run_liggghts(BASE + f'variable e {style} "{text}"\nprint {use}\n')
    match = re.search(r"ERROR(?: on proc \d+)?: (.*?) \(", out, re.DOTALL)
    # the seed rule's message runs over several lines: its first one is compared
    return match.group(1).split("\n")[0] if match else ("refused" if "E " not in out else None)


@pytest.mark.liggghts
@pytest.mark.skipif(LIGGGHTS is None, reason="the liggghts 3.8.0 binary is not on PATH")
def test_errors_agree_with_liggghts():
    cases = [(t, m, "equal") for t, m in LIGGGHTS_ERRORS] + [(t, m, "atom")
                                                             for t, m in ATOM_ERRORS]
    with ThreadPoolExecutor(4) as pool:
        verdicts = list(pool.map(liggghts_error, cases))
    for (text, message, style), verdict in zip(cases, verdicts, strict=True):
        if not (verdict == "refused" and not STDBUF):  # error->one() text is lost without it
            assert verdict == message, text
        if style == "atom" and "!" not in text:
            assert reason(text, style="atom") == message, text
