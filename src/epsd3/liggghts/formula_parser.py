"""The parser of LIGGGHTS formulas: text to a :class:`~epsd3.liggghts.formula_tree.Node` tree.

Mirrors ``Variable::evaluate()`` of LIGGGHTS 3.8.0 (``src/variable.cpp``): its
operator-precedence algorithm with a stack of operands and one of operators per parenthesis
level, what a word means (``v_name``, ``c_ID``, ``f_ID`` with up to two ``[i]`` indices,
``x[ID]``, a per-atom vector, ``PI``, a math function, a thermo keyword) and its messages for
each error. LIGGGHTS recurses into every parenthesis level; here each level is a frame on an
explicit stack, so the nesting depth costs no Python recursion. The limits are checked before
anything is built (see :mod:`epsd3.liggghts.formula`).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from epsd3.cnumber import atof, atoi
from epsd3.liggghts.formula_math import (
    INVALID_MATH,
    MATH_ARGS,
    binary_operator,
    math_function,
    unary_operator,
)
from epsd3.liggghts.formula_random import DRAW_FUNCTIONS, draw_function
from epsd3.liggghts.formula_tree import (
    EvalError,
    InlineScope,
    Leaf,
    Node,
    UnsupportedEvalError,
    Value,
    VariableContext,
    as_value,
    read_atom_vector,
    read_keyword,
)

__all__ = ["ATOM_VALUES", "ATOM_VECTORS", "MAX_FORMULA_DEPTH", "MAX_FORMULA_LENGTH", "Parser"]

#: Names ``x[N]`` accepts: LIGGGHTS' ``peratom2global`` for a granular (sphere) atom style.
ATOM_VALUES = frozenset({
    "id", "mass", "type", "x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz",
    "omegax", "omegay", "omegaz", "tqx", "tqy", "tqz", "r"})
#: Bare per-atom vectors of an atom-style formula (``is_atom_vector``); ``density`` has no
#: ``density[N]`` form in LIGGGHTS 3.8.0.
ATOM_VECTORS = ATOM_VALUES | {"density"}
#: Longest formula epsd3 reads, in characters (checked before it is parsed): 1-2 s of CPU
#: for parsing and evaluating the worst case, 100000 terms.
MAX_FORMULA_LENGTH = 200_000
#: Most parentheses (groups and function calls) open at once in a formula. LIGGGHTS 3.8.0
#: evaluates 10000 and crashes (stack overflow) at 50000.
MAX_FORMULA_DEPTH = 10_000
_SPACE = " \t\n\v\f\r"
_DIGITS = "0123456789"
_ALPHA = frozenset("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz")
_WORD = _ALPHA | frozenset(_DIGITS + "_")
_PRECEDENCE = {"": 0, "||": 1, "&&": 2, "==": 3, "!=": 3, "<": 4, "<=": 4, ">": 4, ">=": 4,
               "+": 5, "-": 5, "*": 6, "/": 6, "%": 6, "^": 7, "neg": 8, "!": 8}
_GROUP_FUNCTIONS = frozenset({"count", "mass", "charge", "xcm", "vcm", "fcm", "bound", "gyration",
                              "ke", "angmom", "torque", "inertia", "omega", "countMS"})
_SPECIAL_FUNCTIONS = frozenset({"sum", "min", "max", "ave", "trap", "gmask", "rmask", "grmask",
                                "next"})
_SYNTAX = "Invalid syntax in variable formula"


@dataclass
class _Level:
    """Stack depths of one parenthesis level, as LIGGGHTS' evaluate() would have them."""

    args: int = 0
    ops: int = 0
    deepest: int = 0

    def push(self, kind: str) -> None:
        """Count one more pending operand (``kind`` "arg") or operator."""
        if kind == "arg":
            self.args += 1
        else:
            self.ops += 1
        self.deepest = max(self.deepest, self.args, self.ops)


@dataclass
class _Call:
    """A math function whose arguments are being parsed."""

    word: str
    at: int  # where the name starts
    close: int  # its ')'
    bounds: list[tuple[int, int]]
    args: list[Node]


@dataclass
class _Frame:
    """One parenthesis level (or function argument) ``text[start:end]`` being parsed."""

    start: int
    end: int
    then: _Call | int | None  # what gets the result: a call, the ')' of a group, the caller
    i: int = -1
    expect_arg: bool = True
    args: list[Node] = field(default_factory=list)
    ops: list[tuple[str, int]] = field(default_factory=list)
    depth: _Level = field(default_factory=_Level)

    def __post_init__(self) -> None:
        self.i = self.start

    def push_arg(self, node: Node, after: int) -> None:
        """Push operand ``node`` and go on after it, at ``after``, expecting an operator."""
        self.args.append(node)
        self.depth.push("arg")
        self.i, self.expect_arg = after, False




class Parser:
    """Operator-precedence parser with LIGGGHTS' algorithm, emitting tree nodes.

    LIGGGHTS recurses into every parenthesis level; here each level is a frame on an explicit
    stack, so the nesting depth costs no Python recursion.

    Parameters
    ----------
    text : str
        The formula; its length and nesting are checked here (:data:`MAX_FORMULA_LENGTH`,
        :data:`MAX_FORMULA_DEPTH`).
    atom : bool
        An atom-style formula (the bare per-atom vectors are allowed).

    Attributes
    ----------
    references : set of str
        After :meth:`parse`: the variables the formula refers to with ``v_``.
    deepest : int
        The most operands or operators pending at one parenthesis level (LIGGGHTS' stacks
        hold 4).
    not_at, swiggle_at : int or None
        Where an atom-style formula first uses ``!`` and ``swiggle()``.
    draws : int
        The ``random()`` and ``normal()`` calls in the formula.

    Raises
    ------
    UnsupportedEvalError
        For a formula beyond the limits.
    """

    def __init__(self, text: str, atom: bool) -> None:
        self.text = text
        self.atom = atom
        self.references: set[str] = set()
        self.deepest = 0
        self.not_at: int | None = None
        self.swiggle_at: int | None = None
        self.draws = 0
        self.match: dict[int, int] = {}  # '(' -> its ')'
        self.commas: dict[int, list[int]] = {}  # '(' -> the first two commas at its level
        self.scan()

    def fail(self, reason: str, position: int, hint: str | None = None) -> EvalError:
        """The error to raise for ``reason`` at ``position``."""
        return EvalError(reason, position, hint)

    def scan(self) -> None:
        """Check the limits, then pair the parentheses once (LIGGGHTS rescans per level)."""
        text = self.text
        if len(text) > MAX_FORMULA_LENGTH:
            raise UnsupportedEvalError("Formula too long", 0,
                                       f"{len(text)} characters; epsd3 reads at most "
                                       f"MAX_FORMULA_LENGTH = {MAX_FORMULA_LENGTH}")
        open_: list[int] = []
        for found in re.finditer(r"[(),]", text):
            c, k = found.group(), found.start()
            if c == "(":
                open_.append(k)
                if len(open_) > MAX_FORMULA_DEPTH:
                    raise UnsupportedEvalError("Formula nested too deeply", k, "more than "
                                               f"MAX_FORMULA_DEPTH = {MAX_FORMULA_DEPTH} open "
                                               "parentheses")
            elif c == ")":
                if open_:
                    self.match[open_.pop()] = k
            elif open_:
                commas = self.commas.setdefault(open_[-1], [])
                if len(commas) < 2:
                    commas.append(k)

    def parse(self) -> Node:
        """The tree of the whole formula; an :class:`EvalError` with LIGGGHTS' message."""
        frames = [_Frame(0, len(self.text), None)]
        while True:
            frame = frames[-1]
            child = self.run(frame)
            if child is not None:
                frames.append(child)
                continue
            frames.pop()
            node = self.finish(frame)
            then = frame.then
            if then is None:
                return node
            parent = frames[-1]
            if isinstance(then, int):  # a parenthesised group
                parent.push_arg(node, then + 1)
                continue
            then.args.append(node)
            if len(then.args) < len(then.bounds):
                start, end = then.bounds[len(then.args)]
                frames.append(_Frame(start, end, then))
                continue
            parent.push_arg(self.call(then), then.close + 1)

    def finish(self, frame: _Frame) -> Node:
        """The one node a finished level leaves (its stack depths noted for the warning)."""
        self.deepest = max(self.deepest, frame.depth.deepest)
        if len(frame.args) != 1:  # cannot happen: every binary operator follows an operand
            raise self.fail(_SYNTAX, frame.start)
        return frame.args[0]

    def run(self, frame: _Frame) -> _Frame | None:
        """Parse on in ``frame``; a new frame for a level to parse first, or None when done."""
        text, end = self.text, frame.end
        args, ops, depth = frame.args, frame.ops, frame.depth
        i = frame.i
        while True:
            c = text[i] if i < end else ""
            if c and c in _SPACE:
                i += 1
                continue
            if c == "(":
                if not frame.expect_arg:
                    raise self.fail(_SYNTAX, i, "'(' follows a value; an operator is missing")
                close = self.matching(i, end)
                return _Frame(i + 1, close, close)
            if c and (c in _DIGITS or c == "."):
                if not frame.expect_arg:
                    raise self.fail(_SYNTAX, i, "a number follows a value; an operator is "
                                                "missing")
                j = i
                while j < end and (text[j] in _DIGITS or text[j] == "."):
                    j += 1
                if j < end and text[j] in "eE":
                    j += 1
                    if j < end and text[j] in "+-":
                        j += 1
                    while j < end and text[j] in _DIGITS:
                        j += 1
                try:  # a well-formed number: what atof reads is the whole of it
                    value = float(text[i:j])
                except ValueError:  # 1.2.3, 1e, .
                    value = atof(text[i:j])
                frame.push_arg(Node(lambda ctx, care, v=value: v), j)
                i = j
            elif c in _ALPHA:
                if not frame.expect_arg:
                    raise self.fail(_SYNTAX, i, "a name follows a value; an operator is missing")
                node, after = self.word(i, end)
                if isinstance(node, _Call):
                    start, stop = node.bounds[0]
                    return _Frame(start, stop, node)
                frame.push_arg(node, after)
                i = after
            elif c == "" or c in "+-*/^<>=!&|%":
                op, at = self.operator(i, end)
                i = at + len(op)
                if op == "-" and frame.expect_arg:
                    op = "neg"
                if op in ("neg", "!") and frame.expect_arg:
                    ops.append((op, at))
                    depth.push("op")
                    if op == "!" and self.atom and self.not_at is None:
                        self.not_at = at
                    continue
                if frame.expect_arg:
                    what = "the formula is empty" if not args and not ops and c == "" \
                        else "an operand is missing" if c == "" \
                        else f"{op!r} has no left operand"
                    raise self.fail(_SYNTAX, at, what)
                if op == "!":
                    raise self.fail(_SYNTAX, at, "'!' follows a value (only '!=' can)")
                frame.expect_arg = True
                while ops and _PRECEDENCE[ops[-1][0]] >= _PRECEDENCE[op]:
                    top, top_at = ops.pop()
                    depth.ops -= 1
                    if top in ("neg", "!"):
                        args.append(Node(combine=unary_operator(top), kids=(args.pop(),)))
                    else:
                        right = args.pop()
                        args.append(Node(combine=binary_operator(top, top_at),
                                         kids=(args.pop(), right),
                                         logical=top if top in ("&&", "||") else None))
                        depth.args -= 1
                if op == "":
                    return None
                ops.append((op, at))
                depth.push("op")
            else:
                raise self.fail(_SYNTAX, i, f"unexpected {c!r}")

    def operator(self, i: int, end: int) -> tuple[str, int]:
        """The operator at ``i`` ("" at the end of the level)."""
        if i >= end:
            return "", i
        text = self.text
        c, nxt = text[i], text[i + 1] if i + 1 < end else ""
        if c in "=&|":
            if nxt != c:
                raise self.fail(_SYNTAX, i, f"{c!r} must be doubled ({c * 2!r})")
            return c * 2, i
        if c in "!<>" and nxt == "=":
            return c + "=", i
        return c, i

    def matching(self, i: int, end: int) -> int:
        """Index of the ')' that closes the '(' at ``i`` inside the level ending at ``end``."""
        close = self.match.get(i)
        if close is None or close >= end:
            raise self.fail(_SYNTAX, i, "this '(' is never closed")
        return close

    def brackets(self, i: int, end: int) -> tuple[int, int]:
        """The index in ``[...]`` at ``i`` and the position after it (int_between_brackets)."""
        j = i + 1
        while j < end and self.text[j] != "]":
            if self.text[j] not in _DIGITS:
                raise self.fail("Non digit character between brackets in variable", j)
            j += 1
        if j >= end:
            raise self.fail("Mismatched brackets in variable", i)
        if j == i + 1:
            raise self.fail("Empty brackets in variable", i)
        index = atoi(self.text[i + 1:j])
        if index == 0:
            raise self.fail("Index between variable brackets must be positive", i)
        return index, j + 1

    def word(self, i: int, end: int) -> tuple[Node | _Call, int]:
        """The name at ``i``: a leaf and the position after it, or a function call to parse."""
        text = self.text
        j = i
        while j < end and text[j] in _WORD:
            j += 1
        word = text[i:j]
        after = text[j] if j < end else ""
        if word[:2] in ("c_", "f_", "v_"):
            return self.reference(word, i, j, end)
        if after == "(":
            return self.function(word, i, j, end), -1
        if after == "[":
            atom_id, after_index = self.brackets(j, end)
            if word not in ATOM_VALUES:
                hint = ("LIGGGHTS 3.8.0 has no density[N]" if word == "density" else
                        f"{word}[N] is not an atom value; use one of " + " ".join(
                            sorted(ATOM_VALUES)))
                raise self.fail("Invalid atom vector in variable formula", i, hint)
            return Node(self.atom_value(word, atom_id, i)), after_index
        if word in ATOM_VECTORS:
            if not self.atom:
                hint = ("with a granular atom style LIGGGHTS reads density as the per-atom "
                        "vector, not the thermo keyword" if word == "density" else
                        f"{word!r} is a per-atom vector; use {word}[ID] for one atom or an "
                        "atom-style variable")
                raise self.fail("Atom vector in equal-style variable formula", i, hint)
            return Node(self.atom_vector(word, i)), j
        if word == "PI":
            return Node(lambda ctx, care: math.pi), j
        if word == "radius":
            raise self.fail("Invalid thermo keyword in variable formula", i,
                            "LIGGGHTS calls the radius r (r, r[ID])")
        if word in MATH_ARGS or word in DRAW_FUNCTIONS:
            raise self.fail("Invalid thermo keyword in variable formula", i,
                            f"write {word}(...) with nothing between the name and '('")
        return Node(self.keyword(word, i)), j

    def reference(self, word: str, i: int, j: int, end: int) -> tuple[Node, int]:
        """``c_ID``, ``f_ID`` (up to two ``[i]``) or ``v_name`` (one ``[ID]``) at ``i``."""
        kind, name = word[0], word[2:]
        if not name:
            raise self.fail({"c": "Invalid compute ID in variable formula",
                             "f": "Invalid fix ID in variable formula",
                             "v": "Invalid variable name in variable formula"}[kind], i)
        index: tuple[int, ...] = ()
        limit = 1 if kind == "v" else 2
        while len(index) < limit and j < end and self.text[j] == "[":
            value, j = self.brackets(j, end)
            index += (value,)
        if kind == "v":
            self.references.add(name)
            return Node(self.variable(name, index[0] if index else None, i)), j
        key = None if not index else index[0] if len(index) == 1 else index
        return Node(self.producer(kind, name, key, i)), j

    def function(self, word: str, i: int, j: int, end: int) -> _Call:
        """Math function ``word`` at ``i`` (its '(' at ``j``), its arguments still to parse."""
        close = self.matching(j, end)
        if word not in MATH_ARGS and word not in DRAW_FUNCTIONS:
            if word in _GROUP_FUNCTIONS or word in _SPECIAL_FUNCTIONS:
                kind = "group/region" if word in _GROUP_FUNCTIONS else "special"
                raise UnsupportedEvalError(f"{word}() is not supported by epsd3", i,
                                           f"epsd3 evaluates no {kind} functions; compute the "
                                           "value with a compute and use c_ID")
            raise self.fail("Invalid math/group/special function in variable formula", i,
                            f"unknown function {word}()")
        # up to 3 arguments split at top-level commas, the rest going to the third (as LIGGGHTS)
        begin, bounds = j + 1, []
        for comma in self.commas.get(j, ()):
            bounds.append((begin, comma))
            begin = comma + 1
        bounds.append((begin, close))
        return _Call(word, i, close, bounds, [])

    def call(self, call: _Call) -> Node:
        """The node of a math function whose arguments are parsed."""
        word, args = call.word, call.args
        wanted = DRAW_FUNCTIONS.get(word) or MATH_ARGS[word]
        if len(args) != wanted:
            raise self.fail(INVALID_MATH, call.at, f"{word}() takes {wanted} "
                                                    f"argument(s), not {len(args)}")
        if word in DRAW_FUNCTIONS:
            self.draws += 1
            return Node(combine=draw_function(word, call.at, self.atom), kids=tuple(args))
        if word == "swiggle" and self.atom and self.swiggle_at is None:
            self.swiggle_at = call.at
        return Node(combine=math_function(word, call.at), kids=tuple(args))

    # leaves ------------------------------------------------------------------------------
    def keyword(self, word: str, pos: int) -> Leaf:
        """The leaf of thermo keyword ``word``."""
        return lambda ctx, care: read_keyword(ctx, word, pos)

    def atom_value(self, attribute: str, atom_id: int, pos: int) -> Leaf:
        """The leaf of ``attribute[atom_id]``."""
        def atom_value(ctx: VariableContext, care: np.ndarray | None) -> Value:
            try:
                return float(ctx.atom_value(attribute, atom_id))
            except KeyError:
                raise UnsupportedEvalError(  # not LIGGGHTS' error: it reads what is there
                    "Invalid atom ID in variable formula", pos,
                    f"there is no atom with ID {atom_id} (LIGGGHTS 3.8.0 would read an "
                    "undefined value)") from None

        return atom_value

    def atom_vector(self, attribute: str, pos: int) -> Leaf:
        """The leaf of per-atom vector ``attribute`` (atom-style formulas)."""
        return lambda ctx, care: read_atom_vector(ctx, attribute, pos)

    def producer(self, kind: str, name: str, index: int | tuple[int, int] | None,
                 pos: int) -> Leaf:
        """The leaf of ``c_ID`` (``kind`` "c") or ``f_ID`` (``kind`` "f") with its index."""
        what = "compute" if kind == "c" else "fix"
        atom = self.atom

        def producer(ctx: VariableContext, care: np.ndarray | None) -> Value:
            method = ctx.compute if kind == "c" else ctx.fix
            try:
                value = as_value(method(name, index))
            except KeyError:
                raise EvalError(f"Invalid {what} ID in variable formula", pos,
                                f"no {what} {name!r} provides this value") from None
            if type(value) is np.ndarray and not atom:
                raise EvalError(f"Per-atom {what} in equal-style variable formula", pos)
            return value

        return producer

    def variable(self, name: str, index: int | None, pos: int) -> Leaf:
        """The leaf of ``v_name`` or ``v_name[index]``."""
        atom = self.atom

        def variable(ctx: VariableContext, care: np.ndarray | None) -> Value:
            try:
                if atom and index is None and isinstance(ctx, InlineScope):
                    return ctx.inline(name, care)  # the atom-style && / || short cut reaches in
                value = as_value(ctx.variable(name))
            except KeyError:
                raise EvalError("Invalid variable name in variable formula", pos,
                                f"variable {name!r} is not defined") from None
            if index is None:
                if type(value) is np.ndarray and not atom:
                    raise EvalError("Atom-style variable in equal-style variable formula", pos,
                                    f"use v_{name}[ID] for the value of one atom")
                return value
            if type(value) is not np.ndarray:
                raise EvalError("Mismatched variable in variable formula", pos,
                                f"v_{name}[{index}] needs an atom-style variable")
            ids = read_atom_vector(ctx, "id", pos)
            where = np.flatnonzero(ids == index)
            if where.size == 0:
                raise EvalError("Invalid atom ID in variable formula", pos,
                                f"there is no atom with ID {index}")
            return float(value[where[0]])

        return variable
