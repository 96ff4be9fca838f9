"""The evaluation tree of a parsed formula and the context it reads.

LIGGGHTS 3.8.0 (``src/variable.cpp``) turns an atom-style formula into a ``Tree`` that
``collapse_tree()`` simplifies and ``eval_tree()`` evaluates per atom, and evaluates an
equal-style formula while it parses. epsd3 builds one tree of :class:`Node` for both styles
(:mod:`epsd3.liggghts.formula_parser`) and evaluates it once, with NumPy arrays for the
per-atom parts: :func:`evaluate` walks it with an explicit stack, so its height costs no Python
recursion; a subtree at most ``_INLINE_HEIGHT`` high is compiled into nested closures instead.

A formula reads its surroundings only through a :class:`VariableContext`. The ``care`` mask
every node gets says which atoms still count: ``&&`` and ``||`` evaluate their right side only
for the atoms whose left side does not decide the result, as C's short cut in ``eval_tree()``;
the math errors of the other atoms are not raised.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

import numpy as np

__all__ = [
    "Combine",
    "EvalError",
    "InlineScope",
    "Leaf",
    "Node",
    "UnsupportedEvalError",
    "Value",
    "VariableContext",
    "as_value",
    "evaluate",
    "read_atom_vector",
    "read_keyword",
    "read_run_window",
]

#: A formula's value: a float, or a float64 array with one entry per atom.
Value = float | np.ndarray
#: A compiled node: (context, care) -> value. ``care`` is None (every atom counts) or a boolean
#: mask of the atoms whose math errors count (the others are short-circuited by && / ||).
Leaf = Callable[["VariableContext", "np.ndarray | None"], Value]
#: A combiner computes one tree node from its operands: (context, care, *operands) -> value.
Combine = Callable[..., Value]
# Subtrees at most this high are compiled into nested closures (Python recursion bounded by
# it, with MAX_REFERENCE_DEPTH in the default recursion limit); higher ones use the stack.
_INLINE_HEIGHT = 12


class VariableContext(Protocol):
    """What a formula asks its surroundings (implemented by the stepper).

    Each method raises :class:`KeyError` for a name or atom ID it does not know; the formula
    turns that into a :class:`~epsd3.liggghts.formula.FormulaError` naming the variable.
    Values may be Python or NumPy numbers; per-atom arrays are 1-D, one entry per atom, in the
    same order for every method.
    """

    def keyword(self, name: str) -> float:
        """A thermo keyword (``step``, ``dt``, ``time``, ``elapsed``, ``atoms``, ``vol``, ...)."""
        ...

    def variable(self, name: str) -> float | np.ndarray:
        """The value of variable ``name``: a float, or an array for an atom-style variable."""
        ...

    def atom_value(self, attribute: str, atom_id: int) -> float:
        """``attribute`` of the atom with ID ``atom_id``.

        ``attribute`` is one of :data:`~epsd3.liggghts.formula_parser.ATOM_VALUES`.
        """
        ...

    def atom_vector(self, attribute: str) -> np.ndarray:
        """``attribute`` of every atom.

        ``attribute`` is one of :data:`~epsd3.liggghts.formula_parser.ATOM_VECTORS`.
        """
        ...

    def compute(self, compute_id: str, index: int | tuple[int, int] | None) -> float | np.ndarray:
        """``c_ID`` (index None), ``c_ID[i]`` or ``c_ID[i][j]``; an array for per-atom data."""
        ...

    def fix(self, fix_id: str, index: int | tuple[int, int] | None) -> float | np.ndarray:
        """``f_ID``, ``f_ID[i]`` or ``f_ID[i][j]``, as :meth:`compute`."""
        ...

    def run_window(self) -> tuple[int, int] | None:
        """First and last step of the current run (``run ... start/stop``), None between runs.

        Needed only by ``ramp``, ``vdisplace``, ``swiggle`` and ``cwiggle``.
        """
        ...


class InlineScope:
    """A context that evaluates the atom-style variables an atom-style formula refers to.

    LIGGGHTS copies the tree of an atom-style ``v_name`` into the formula that refers to it,
    so the ``&&`` / ``||`` short cut of the outer formula reaches into it. A context of this
    class gets such a bare ``v_name`` of an atom-style formula through :meth:`inline`, with
    the ``care`` mask, instead of :meth:`VariableContext.variable`.
    """

    __slots__ = ()

    def inline(self, name: str, care: np.ndarray | None) -> Value:
        """The value of variable ``name`` for the atoms of ``care`` (KeyError if undefined)."""
        raise NotImplementedError


class EvalError(Exception):
    """A formula that cannot be parsed or evaluated, at 0-based ``position`` in its text.

    Raised inside parsing and evaluation; :class:`~epsd3.liggghts.formula.Formula` turns it
    into a :class:`~epsd3.liggghts.formula.FormulaError` with the variable's name and formula.

    Parameters
    ----------
    reason : str
        LIGGGHTS' message, or epsd3's for what epsd3 refuses.
    position : int or None
        Where the problem is.
    hint : str, optional
        What is wrong in more detail and how to fix it.
    """

    def __init__(self, reason: str, position: int | None, hint: str | None = None) -> None:
        super().__init__(reason)
        self.reason, self.position, self.hint = reason, position, hint


class UnsupportedEvalError(EvalError):
    """What epsd3 refuses although LIGGGHTS evaluates it (becomes ``FormulaUnsupported``)."""


def as_value(value: object) -> Value:
    """A context's answer as a Python float or a float64 array."""
    if isinstance(value, np.ndarray) and value.ndim > 0:
        return np.asarray(value, dtype=np.float64)
    return float(value)  # type: ignore[arg-type]


def read_keyword(ctx: VariableContext, name: str, position: int) -> float:
    """Thermo keyword ``name``; a KeyError of the context becomes LIGGGHTS' error."""
    try:
        return float(ctx.keyword(name))
    except KeyError:
        raise EvalError("Invalid thermo keyword in variable formula", position,
                          f"{name!r} is not a thermo keyword this run provides") from None


def read_atom_vector(ctx: VariableContext, attribute: str, position: int) -> np.ndarray:
    """Per-atom vector ``attribute`` as float64; a KeyError becomes LIGGGHTS' error."""
    try:
        return np.asarray(ctx.atom_vector(attribute), dtype=np.float64)
    except KeyError:
        raise EvalError("Invalid atom vector in variable formula", position,
                          f"this run has no per-atom {attribute}") from None


def read_run_window(ctx: VariableContext, name: str, position: int) -> tuple[int, int]:
    """First and last step of the run, for function ``name``; refused between runs."""
    window = ctx.run_window()
    if window is None:
        raise EvalError(f"Cannot use {name} in variable formula between runs", position)
    return int(window[0]), int(window[1])


def _right_care(op: str, a: Value, care: np.ndarray | None) -> np.ndarray | None:
    """The atoms whose ``a && b`` / ``a || b`` the right side still decides (C's short cut)."""
    a_true = a != 0.0
    open_ = a_true if op == "&&" else np.logical_not(a_true)
    return open_ if care is None else care & open_


class Node:
    """One node of a parsed formula.

    ``kids`` are the operands, ``combine`` computes the node from their values, ``logical``
    is ``"&&"`` or ``"||"`` for the operators whose right side sees only the atoms it still
    decides. A node at most ``_INLINE_HEIGHT`` high also gets ``fn``, the whole subtree
    compiled into nested closures (fast, with a Python recursion depth bounded by that
    height); higher nodes are evaluated by :func:`evaluate` with an explicit stack.

    Parameters
    ----------
    fn : callable, optional
        A leaf: (context, care) -> value.
    combine : callable, optional
        For an inner node: (context, care, *operands) -> value.
    kids : tuple of Node
        The operands of an inner node.
    logical : {"&&", "||"}, optional
        For the logical operators.
    """

    __slots__ = ("combine", "fn", "height", "kids", "logical")

    def __init__(self, fn: Leaf | None = None, combine: Combine | None = None,
                 kids: tuple[Node, ...] = (), logical: str | None = None) -> None:
        self.kids, self.combine, self.logical = kids, combine, logical
        height = 0
        for kid in kids:
            height = kid.height if kid.height > height else height
        self.height = height + 1
        if fn is None and self.height <= _INLINE_HEIGHT:
            fn = _compiled(combine, tuple(kid.fn for kid in kids), logical)  # type: ignore[arg-type]
        self.fn = fn


def _compiled(combine: Combine, fns: tuple[Leaf, ...], logical: str | None) -> Leaf:
    """``combine`` applied to the values of ``fns``, as one closure."""
    if logical is not None:
        left, right = fns

        def logical_node(ctx: VariableContext, care: np.ndarray | None) -> Value:
            a = left(ctx, care)
            return combine(ctx, care, a, right(ctx, _right_care(logical, a, care)))

        return logical_node
    if len(fns) == 1:
        (only,) = fns
        return lambda ctx, care: combine(ctx, care, only(ctx, care))
    if len(fns) == 2:
        left, right = fns
        return lambda ctx, care: combine(ctx, care, left(ctx, care), right(ctx, care))
    return lambda ctx, care: combine(ctx, care, *[fn(ctx, care) for fn in fns])


def evaluate(root: Node, ctx: VariableContext, care: np.ndarray | None) -> Value:
    """The value of ``root``: a post-order walk with an explicit stack (no recursion).

    Operands are evaluated left to right, as the compiled closures do, so both give the same
    values and raise the same first error.

    Parameters
    ----------
    root : Node
        The tree.
    ctx : VariableContext
        What the leaves read.
    care : ndarray of bool or None
        The atoms whose math errors count (None: all).

    Returns
    -------
    float or ndarray
        A float where nothing depends on the atoms.
    """
    if root.fn is not None:
        return root.fn(ctx, care)
    values: list[Value] = []
    stack: list[tuple[Node, np.ndarray | None, int]] = [(root, care, 0)]
    while stack:
        node, node_care, k = stack.pop()
        if k < len(node.kids):
            stack.append((node, node_care, k + 1))
            kid, kid_care = node.kids[k], node_care
            if k == 1 and node.logical is not None:
                kid_care = _right_care(node.logical, values[-1], node_care)
            if kid.fn is not None:
                values.append(kid.fn(ctx, kid_care))
            else:
                stack.append((kid, kid_care, 0))
            continue
        n = len(node.kids)
        operands = values[len(values) - n:]
        del values[len(values) - n:]
        values.append(node.combine(ctx, node_care, *operands))  # type: ignore[misc]
    return values[0]
