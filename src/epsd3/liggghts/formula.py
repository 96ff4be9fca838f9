"""LIGGGHTS ``variable`` formulas, parsed and evaluated by epsd3's own code.

:class:`Formula` reads the formula of ``variable NAME equal "..."`` or
``variable NAME atom "..."`` the way LIGGGHTS 3.8.0 (``src/variable.cpp``, LAMMPS 2013) does
(:mod:`~epsd3.liggghts.formula_parser`) and evaluates it, as often as needed
(:mod:`~epsd3.liggghts.formula_tree`, :mod:`~epsd3.liggghts.formula_math`), against a
:class:`~epsd3.liggghts.formula_tree.VariableContext` that answers for thermo keywords,
atoms, computes, fixes and other variables. The store behind the ``variable`` command is
:class:`~epsd3.liggghts.variables.Variables`.

Semantics, as in LIGGGHTS 3.8.0 (checked against the binary by ``tests/test_variables.py``):

* Precedence, highest first: unary ``-`` and ``!``; ``^``; ``* / %``; ``+ -``;
  ``< <= > >=``; ``== !=``; ``&&``; ``||``. **Every** binary operator, ``^`` included, groups
  from the left: ``2^3^2`` is 64. A unary operator binds to the operand that follows, so
  ``-2^2`` is 4 and ``2^-3^2`` is ``(2^-3)^2``. There is no unary ``+``.
* ``%`` is C's ``fmod`` (sign of the dividend); comparisons and logical operators give 1.0 or
  0.0; ``round(x)`` is ``ceil(x)`` when ``x - floor(x) >= 0.5``, else ``floor(x)``
  (halves go up: ``round(-2.5)`` is -2).
* ``x/0``, ``x%0`` and ``x^0`` (sic: LIGGGHTS 3.8.0 refuses a zero exponent), ``sqrt`` of a
  negative number, ``ln``/``log`` of a non-positive one, ``asin``/``acos`` outside [-1, 1]
  raise :class:`FormulaError` with LIGGGHTS' own message; overflow gives ``inf`` and ``pow`` of
  a negative base gives ``nan``, without error, as in C. Where :mod:`math` raises and C
  returns NaN (``pow``, ``sin``/``cos``/``tan`` of inf, ``fmod`` of inf) the NaN has its sign
  bit set, as glibc's on x86-64, so ``$((-1)^0.5)`` is ``-nan`` as LIGGGHTS prints it.
* Numbers are read as C's ``atof`` reads the digits, dots and exponent LIGGGHTS scans, so
  ``1.2.3`` is 1.2. A function name must be followed directly by ``(``, an atom ID or an
  index directly by ``[``.
* ``x[N]`` etc. is the value of the atom with ID N; in an atom-style formula the bare names
  ``id mass type x y z vx vy vz fx fy fz omegax omegay omegaz tqx tqy tqz r density`` are the
  per-atom vectors (LIGGGHTS calls the radius ``r``), and the formula is evaluated once with
  NumPy arrays. As in LIGGGHTS, ``&&`` and ``||`` do not evaluate their right side for an atom
  whose left side decides the result, whereas a part of the formula that does not depend on
  the atoms is always evaluated (so ``0 && 1/0`` is an error, also in an atom-style formula).
* A ``v_name`` reference to an equal-style variable gets its value printed with ``%.15g`` and
  read back, as LIGGGHTS does: with ``a = 1/3``, ``v_a*3`` is 0.999999999999999. An equal-style
  variable evaluated directly (:meth:`~epsd3.liggghts.variables.Variables.evaluate`) keeps full
  precision.

Scalar parts are computed with Python's :mod:`math` functions, which call the same C library as
LIGGGHTS, so an equal-style formula gives LIGGGHTS' bits; NumPy's vectorised ``exp``, ``pow``
etc. can differ from it in the last bit.

``random()`` and ``normal()`` draw from LIGGGHTS' two generators of the script's variables,
number for number (:mod:`~epsd3.liggghts.formula_random`; refused where two calls would draw
for one atom in one atom-style evaluation, whose order LIGGGHTS' compiler decides).

Refused with :class:`FormulaUnsupported` (an :class:`~epsd3.errors.UnsupportedError`:
LIGGGHTS accepts them): group, region and special functions (``count()``, ``xcm()``,
``sum()``, ``gmask()``, ...) and ``atomfile`` variables.
Accepted with a :class:`~epsd3.errors.LiggghtsCompatibilityWarning` because LIGGGHTS 3.8.0 gets
them wrong: ``!`` in an atom-style formula (LIGGGHTS: "Invalid syntax"), ``swiggle()`` in an
atom-style formula (LIGGGHTS computes ``cwiggle()``), and formulas that need more than 4
pending operands or operators at one parenthesis level (LIGGGHTS' fixed-size stacks overflow:
it reads ``0||0&&1==1<2+1`` as 1; add parentheses).

Limits
------
Parsing and evaluation use explicit stacks, not Python recursion, so the depth of a formula
costs no stack: 10000 nested parentheses and sums of 100000 terms evaluate (LIGGGHTS 3.8.0
evaluates the first and crashes at 50000). Checked before anything is built, each refusal a
:class:`FormulaUnsupported` naming the limit (LIGGGHTS may well evaluate what is beyond it):

* :data:`~epsd3.liggghts.formula_parser.MAX_FORMULA_LENGTH` (200000 characters, 1-2 s of CPU
  at most): "Formula too long".
* :data:`~epsd3.liggghts.formula_parser.MAX_FORMULA_DEPTH` (10000 parentheses open at once):
  "Formula nested too deeply".
* :data:`~epsd3.liggghts.variables.MAX_REFERENCE_DEPTH` (32 variables in a chain of ``v_``
  references): "Variable references nested too deeply" (each link still costs Python stack
  frames).
* :data:`~epsd3.liggghts.variables.MAX_VARIABLE_FILE_BYTES` (64 MiB) for a ``file``-style
  variable.

A message shows a window of 120 characters of a long formula around the caret.
"""

from __future__ import annotations

import warnings

import numpy as np

from epsd3.errors import InputError, LiggghtsCompatibilityWarning, ParseError, UnsupportedError
from epsd3.liggghts.formula_parser import Parser
from epsd3.liggghts.formula_tree import (
    EvalError,
    Node,
    UnsupportedEvalError,
    Value,
    VariableContext,
    evaluate,
)

__all__ = ["Formula", "FormulaError", "FormulaUnsupported"]

_MAXLEVEL = 4  # LIGGGHTS' stack size per parenthesis level (variable.cpp MAXLEVEL)
_EXCERPT = 60  # characters shown on each side of the position in a long formula


class FormulaError(ParseError):
    """A variable formula cannot be parsed or evaluated.

    Parameters
    ----------
    reason : str
        LIGGGHTS' own message (e.g. ``"Divide by 0 in variable formula"``), or epsd3's for
        what epsd3 refuses.
    variable : str, optional
        The variable's name.
    formula : str, optional
        The formula as written; shown with a caret under ``position``.
    position : int, optional
        0-based index in ``formula`` where the problem is.
    hint : str, optional
        What is wrong in more detail and how to fix it.

    Attributes
    ----------
    reason, variable, formula, position : as above
    """

    def __init__(self, reason: str, *, variable: str | None = None, formula: str | None = None,
                 position: int | None = None, hint: str | None = None) -> None:
        where = f"variable {variable}: " if variable else ""
        message = f"{where}{reason}" + (f": {hint}" if hint else "")
        if formula is not None:
            shown, caret = _excerpt(formula, position)
            message += f"\n    {shown}"
            if caret is not None:
                message += "\n    " + " " * caret + "^"
        super().__init__(message)
        self.reason, self.variable, self.formula, self.position = (reason, variable, formula,
                                                                   position)


class FormulaUnsupported(FormulaError, UnsupportedError):  # noqa: N818 (an UnsupportedError)
    """A formula or variable style LIGGGHTS accepts but epsd3 does not evaluate.

    Group and special functions, ``atomfile`` variables: ``epsd3 check`` makes
    "cannot tell" of it, never "LIGGGHTS would refuse".
    """


def _excerpt(formula: str, position: int | None) -> tuple[str, int | None]:
    """The formula as shown in a message and the caret's column: a window if it is long."""
    if len(formula) <= 3 * _EXCERPT:
        return formula, position
    at = 0 if position is None else min(max(position, 0), len(formula))
    start, stop = max(0, at - _EXCERPT), min(len(formula), at + _EXCERPT)
    head, tail = ("..." if start else ""), ("..." if stop < len(formula) else "")
    shown = head + formula[start:stop] + tail
    return shown, None if position is None else len(head) + at - start


def _failure(failure: EvalError, name: str | None, text: str) -> FormulaError:
    """The public error of ``failure`` in formula ``text`` of variable ``name``."""
    error = FormulaUnsupported if isinstance(failure, UnsupportedEvalError) else FormulaError
    return error(failure.reason, variable=name, formula=text, position=failure.position,
                 hint=failure.hint)


class Formula:
    """A parsed ``equal``- or ``atom``-style formula, evaluated as often as needed.

    Build it with :meth:`parse`. Attributes: ``text`` (the formula), ``name`` (the variable,
    for messages), ``style`` (``"equal"`` or ``"atom"``), ``references``, the names of the
    variables it refers to with ``v_``, and ``draws``, its ``random()`` and ``normal()`` calls.
    """

    __slots__ = ("_root", "draws", "name", "references", "style", "text")

    def __init__(self) -> None:  # use Formula.parse
        self.text = ""
        self.name: str | None = None
        self.style = "equal"
        self.references: frozenset[str] = frozenset()
        self.draws = 0
        self._root = Node(lambda ctx, care: 0.0)

    @classmethod
    def parse(cls, text: str, *, name: str | None = None, style: str = "equal") -> Formula:
        """Parse ``text`` as LIGGGHTS 3.8.0 does.

        Parameters
        ----------
        text : str
            The formula, quotes removed (``"x[1] + 0.5*vol"``).
        name : str, optional
            The variable's name, used in messages.
        style : {"equal", "atom"}
            ``"atom"`` allows the bare per-atom vectors and gives an array.

        Returns
        -------
        Formula

        Raises
        ------
        FormulaError
            With LIGGGHTS' message (``"Invalid syntax in variable formula"``, ...), the
            variable's name and a caret under the position; also for what epsd3 refuses
            (group functions).

        Warns
        -----
        LiggghtsCompatibilityWarning
            For formulas LIGGGHTS 3.8.0 refuses or computes wrongly while epsd3 evaluates them
            as documented (see the module docstring).
        """
        if style not in ("equal", "atom"):
            raise InputError(f"`style` must be 'equal' or 'atom', not {style!r}")
        try:
            parser = Parser(text, style == "atom")
            root = parser.parse()
        except EvalError as failure:
            raise _failure(failure, name, text) from None
        formula = cls()
        formula.text, formula.name, formula.style = text, name, style
        formula.references = frozenset(parser.references)
        formula.draws = parser.draws
        formula._root = root
        who = f"variable {name}" if name else "formula"
        if parser.deepest > _MAXLEVEL:
            warnings.warn(f"{who} {text!r}: LIGGGHTS 3.8.0 keeps at most {_MAXLEVEL} pending "
                          "operands and operators per parenthesis level and overflows its "
                          "stack here, which can change the result; add parentheses",
                          LiggghtsCompatibilityWarning, stacklevel=2)
        if parser.not_at is not None:
            warnings.warn(f"{who} {text!r}: LIGGGHTS 3.8.0 stops with 'Invalid syntax in "
                          "variable formula' on '!' in an atom-style formula; epsd3 evaluates "
                          "it as documented", LiggghtsCompatibilityWarning, stacklevel=2)
        if parser.swiggle_at is not None:
            warnings.warn(f"{who} {text!r}: LIGGGHTS 3.8.0 computes cwiggle() for swiggle() "
                          "in an atom-style formula; epsd3 computes swiggle()",
                          LiggghtsCompatibilityWarning, stacklevel=2)
        return formula

    def __repr__(self) -> str:
        return f"Formula({self.text!r}, name={self.name!r}, style={self.style!r})"

    def evaluate(self, ctx: VariableContext, *, group: np.ndarray | None = None) -> Value:
        """The formula's value now.

        Parameters
        ----------
        ctx : VariableContext
            Answers for keywords, atoms, computes, fixes and variables.
        group : ndarray of bool, optional
            Atom-style only: the atoms the variable is evaluated for (LIGGGHTS' group); the
            others get 0.0 and cannot raise math errors.

        Returns
        -------
        float or ndarray
            A float for an equal-style formula; a new float64 array, one value per atom of
            ``ctx.atom_vector("id")``, for an atom-style one.

        Raises
        ------
        FormulaError
            With LIGGGHTS' message (``"Divide by 0 in variable formula"``, ...).
        """
        care = None if group is None else np.asarray(group, dtype=bool)
        value = self.raw_value(ctx, care)
        if self.style == "equal":
            return float(value)
        if type(value) is not np.ndarray:
            value = np.full(np.shape(ctx.atom_vector("id")), value, dtype=np.float64)
        else:
            value = np.array(value, dtype=np.float64)
        if care is not None:
            value[~care] = 0.0
        return value

    def raw_value(self, ctx: VariableContext, care: np.ndarray | None) -> Value:
        """The value for the atoms of ``care``, as the tree gives it: a scalar stays a scalar.

        What :meth:`evaluate` builds on, and what a formula that refers to this atom-style
        one with ``v_`` uses (the ``&&`` / ``||`` short cut of the outer formula reaches in).

        Parameters
        ----------
        ctx : VariableContext
            Answers for keywords, atoms, computes, fixes and variables.
        care : ndarray of bool or None
            The atoms whose math errors count (None: all); the others are not zeroed.

        Returns
        -------
        float or ndarray

        Raises
        ------
        FormulaError
            As :meth:`evaluate`.
        """
        try:
            with np.errstate(all="ignore"):
                return evaluate(self._root, ctx, care)
        except EvalError as failure:
            raise _failure(failure, self.name, self.text) from None
