"""``random(lo,hi,seed)`` and ``normal(mu,sigma,seed)`` of LIGGGHTS formulas, draw for draw.

LIGGGHTS 3.8.0's ``Variable`` class (``src/variable.cpp``) owns two
:class:`~epsd3.liggghts.random_numbers.Marsaglia` generators, kept for the whole script:

- ``randomequal`` for equal-style formulas, created by the first ``random()`` or ``normal()``
  evaluated with its seed (later seeds are ignored); every evaluation of such a formula draws
  again, in the order LIGGGHTS' parser meets the calls (left to right, arguments first);
- ``randomatom`` for atom-style formulas, created when the first atom-style tree is collapsed,
  with the seed plus the process rank (0 in a serial run); ``compute_atom`` then evaluates the
  tree atom after atom, in the local order, for the atoms of the group only, and an ``&&`` /
  ``||`` draws on its right side only for the atoms its left side does not decide.

epsd3 evaluates an atom-style formula once, with arrays: a call draws for the atoms it is
evaluated for, in index order. That is LIGGGHTS' sequence as long as the draws of one
evaluation go to the atoms in increasing order; where two calls would draw for the same atom
(``random(0,1,s)+random(0,1,s)``, or a nested call) the order of the two draws depends on the
order in which the C++ compiler evaluates the operands, so epsd3 refuses it
(:class:`~epsd3.liggghts.formula_tree.UnsupportedEvalError`) rather than guess.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from epsd3.liggghts.formula_math import INVALID_MATH
from epsd3.liggghts.formula_tree import (
    Combine,
    EvalError,
    UnsupportedEvalError,
    Value,
    VariableContext,
    read_atom_vector,
)
from epsd3.liggghts.grammar.seeds import INT_MAX, SEED_RULE, is_prime
from epsd3.liggghts.random_numbers import Marsaglia

__all__ = ["DRAW_FUNCTIONS", "FormulaRandom", "draw_function"]

#: The formula functions that draw random numbers, with their argument count.
DRAW_FUNCTIONS = {"random": 3, "normal": 3}


class FormulaRandom:
    """The generators of a script's variables: ``randomequal`` and ``randomatom``.

    Attributes
    ----------
    equal, atom : Marsaglia or None
        Made by the first draw of their style.
    atom_order_known : bool
        Whether the atoms' index order is LIGGGHTS' local order (set by the script runner);
        if not, an atom-style draw for more than one atom is refused, since which atom gets
        which number follows that order.
    before_draw : callable or None
        Called before every draw; the dry run of ``epsd3 check`` raises
        :class:`~epsd3.errors.CannotTell` there once it has skipped steps, in which LIGGGHTS
        may have drawn.
    """

    __slots__ = ("_last", "atom", "atom_order_known", "before_draw", "equal")

    def __init__(self) -> None:
        self.equal: Marsaglia | None = None
        self.atom: Marsaglia | None = None
        self.atom_order_known = True
        self.before_draw: Callable[[], None] | None = None
        self._last = -1  # the highest atom index drawn for in this atom-style evaluation

    def begin_atom_pass(self) -> None:
        """Start one atom-style evaluation (``Variable::compute_atom``)."""
        self._last = -1

    def generator(self, atom: bool, seed: Value, pos: int) -> Marsaglia:
        """The generator of the style, made from ``seed`` if it is the first draw.

        ``seed`` goes through ``static_cast<int>``, ``sprintf("%d")`` and ``Random::Random``
        (the prime rule, always an error in LIGGGHTS 3.8.0) as in LIGGGHTS.
        """
        if self.before_draw is not None:
            self.before_draw()
        made = self.atom if atom else self.equal
        if made is not None:
            return made
        # an atom-style seed is read by collapse_tree(), which gives 0 for a per-atom value
        value = 0.0 if type(seed) is np.ndarray else float(seed)
        if not -INT_MAX - 1 < value < INT_MAX + 1:
            raise UnsupportedEvalError(INVALID_MATH, pos, f"the seed {value!r} does not fit a C "
                                       "int (LIGGGHTS' static_cast<int> is undefined there)")
        number = int(value)
        if number <= 0:
            raise EvalError(INVALID_MATH, pos, f"the seed {number} is not positive")
        if number < 10000 or not is_prime(number):
            raise EvalError(SEED_RULE, pos, f"The random seed used was {number}")
        if number > 900000000:
            raise EvalError("Invalid seed for Marsaglia random # generator", pos,
                            f"the seed {number} is above 900000000")
        made = Marsaglia(number)
        if atom:
            self.atom = made
        else:
            self.equal = made
        return made

    def claim(self, first: int, last: int, pos: int) -> None:
        """Record that one call draws for the atoms ``first`` to ``last`` (indices)."""
        if first <= self._last:
            raise UnsupportedEvalError(
                "random()/normal() drawing twice for one atom", pos,
                "LIGGGHTS' order of two draws for the same atom depends on how its compiler "
                "orders the operands; use one random()/normal() per atom-style formula and "
                "evaluation")
        self._last = last


def _state(ctx: VariableContext, pos: int) -> FormulaRandom:
    state = getattr(ctx, "random_state", None)
    if state is None:
        raise UnsupportedEvalError("random() and normal() need a script's variables", pos,
                                   "evaluate the formula through epsd3.liggghts.variables."
                                   "Variables, which keeps LIGGGHTS' generators")
    return state()


def draw_function(name: str, pos: int, atom: bool) -> Combine:
    """The combiner of ``random`` or ``normal`` at ``pos``, equal- or atom-style."""
    gaussian = name == "normal"

    def scalar(ctx: VariableContext, care: np.ndarray | None, a: Value, b: Value,
               seed: Value) -> Value:
        if gaussian and b < 0.0:
            raise EvalError(INVALID_MATH, pos, "normal() needs sigma >= 0")
        gen = _state(ctx, pos).generator(False, seed, pos)
        return a + b * gen.gaussian() if gaussian else gen.uniform() * (b - a) + a

    def per_atom(ctx: VariableContext, care: np.ndarray | None, a: Value, b: Value,
                 seed: Value) -> Value:
        state = _state(ctx, pos)
        if gaussian and type(b) is not np.ndarray and b < 0.0:  # collapse_tree's check
            raise EvalError(INVALID_MATH, pos, "normal() needs sigma >= 0")
        gen = state.generator(True, seed, pos)
        n = read_atom_vector(ctx, "id", pos).size
        where = np.arange(n) if care is None else np.flatnonzero(care)
        lo = a[where] if type(a) is np.ndarray else a
        hi = b[where] if type(b) is np.ndarray else b
        if gaussian and np.any(np.asarray(hi) < 0.0):
            raise EvalError(INVALID_MATH, pos, "normal() needs sigma >= 0")
        out = np.zeros(n)
        if where.size > 1 and not state.atom_order_known:
            raise UnsupportedEvalError(
                f"{name}() in an atom-style formula here", pos,
                "LIGGGHTS draws for the atoms in its local order, which it sorts spatially at "
                "each run's setup (atom_modify sort); epsd3 follows that order only before "
                "the first run")
        if where.size:
            state.claim(int(where[0]), int(where[-1]), pos)
            draw = gen.gaussian if gaussian else gen.uniform
            values = np.array([draw() for _ in range(where.size)])
            out[where] = lo + hi * values if gaussian else values * (hi - lo) + lo
        return out

    return per_atom if atom else scalar
