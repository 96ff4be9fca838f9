"""How the conformance suite calls a user's rolling law: the adapter protocol and two adapters.

The suite evaluates contact batches (:class:`epsd3.testing.strategies.RollingBatch`) through
an *adapter*: any object with

.. code-block:: python

    def __call__(self, batch: RollingBatch, *, torsion_torque: bool,
                 update_history: bool) -> tuple[torque, m_hist] | tuple[torque, m_hist, capped]

returning the torque ``M`` (N m, shape (3, m): ``-M`` acts on particle i, ``+M`` on j), the
stored spring torque after the call (N m, (3, m)) and optionally the full-mobilisation flags
((m,) bool), and an attribute ``flags``, the set of the two flags it honours (the suite holds
the others at LIGGGHTS' defaults, torsion off and history updated, and skips the tests that
need them). ``--epsd3-adapter pkg.module:Name`` names a class (or any callable) that takes
the object ``--epsd3-impl`` names and returns such an adapter.

Two are shipped: :class:`Vectorised` (the default) for a function with the signature of
:func:`epsd3.epsd3`, and :class:`PerContact` for a plain function of one contact whose
parameters are named after the batch's fields, in any order.
"""

from __future__ import annotations

import importlib
import inspect
from collections.abc import Callable
from typing import Any, ClassVar, Protocol

import numpy as np
from numpy.typing import NDArray

from epsd3.errors import InputError
from epsd3.testing.strategies import RollingBatch

__all__ = ["FLAGS", "PerContact", "RollingAdapter", "Vectorised", "load_object"]

#: The two flags of :func:`epsd3.epsd3` an adapter may honour.
FLAGS = frozenset({"torsion_torque", "update_history"})


class RollingAdapter(Protocol):
    """What the conformance suite calls (see the module docstring)."""

    flags: frozenset[str]

    def __call__(self, batch: RollingBatch, *, torsion_torque: bool,
                 update_history: bool) -> tuple[Any, ...]:
        """Torque and new history (and optionally the capped flags) of ``batch``."""
        ...


def load_object(spec: str, option: str) -> Any:
    """The object ``spec`` (``"package.module:name"``, the name may be dotted) names.

    Raises
    ------
    InputError
        Naming ``option``, when ``spec`` has no colon, the module cannot be imported or
        has no such name.
    """
    module_name, sep, attr = spec.partition(":")
    if not sep or not module_name or not attr:
        raise InputError(f"{option} {spec!r}: write it as package.module:function (a colon "
                         "between the module and the name)")
    try:
        obj: Any = importlib.import_module(module_name)
    except ImportError as exc:
        raise InputError(f"{option} {spec!r}: cannot import {module_name!r} ({exc}); is its "
                         "folder on sys.path (installed, or PYTHONPATH)?") from exc
    for part in attr.split("."):
        try:
            obj = getattr(obj, part)
        except AttributeError:
            raise InputError(f"{option} {spec!r}: module {module_name!r} has no "
                             f"{attr!r}") from None
    return obj


class Vectorised:
    """An implementation with the signature of :func:`epsd3.epsd3`.

    ``impl(w, en, m_hist, kn, fn, r_eff, i_r, rmu, eta_r, *, k_fac, dt, torsion_torque,
    update_history)`` with the arrays of :class:`~epsd3.testing.strategies.RollingBatch`
    (copies: it may write into them), returning :class:`~epsd3.RollingResult` or any
    sequence ``(torque, m_hist[, capped])``.
    """

    flags: ClassVar[frozenset[str]] = FLAGS

    def __init__(self, impl: Callable[..., Any]) -> None:
        if not callable(impl):
            raise InputError(f"--epsd3-impl names {impl!r}, which is not callable")
        self.impl = impl

    def __call__(self, batch: RollingBatch, *, torsion_torque: bool,
                 update_history: bool) -> tuple[Any, ...]:
        """``impl`` on the batch's arguments."""
        return tuple(self.impl(**batch.arguments(), torsion_torque=torsion_torque,
                               update_history=update_history))


class PerContact:
    """A plain function of one contact, called once per contact of the batch.

    Its parameters are picked by name (any order, any subset) from the fields of
    :class:`~epsd3.testing.strategies.RollingBatch` (``w``, ``en``, ``m_hist``, ``kn``,
    ``fn``, ``r_eff``, ``i_r``, ``rmu``, ``eta_r``, ``k_fac``, ``dt``, ``omega_i``,
    ``omega_j``, ``radius_i``, ``radius_j``, ``mass_i``, ``mass_j``, ``overlap``) and the
    flags ``torsion_torque`` and ``update_history``: vectors as 3-tuples of floats, the
    others as floats. It returns ``(torque, m_hist)`` or ``(torque, m_hist, capped)``, the
    vectors as 3 numbers each. A flag that is not a parameter is not honoured: the tests
    that need it are skipped.

    Example: ``def roll(m_hist, w, en, kn, fn, r_eff, i_r, rmu, eta_r, k_fac, dt)`` is a law
    without ``torsionTorque`` that always updates its history.
    """

    def __init__(self, impl: Callable[..., Any]) -> None:
        try:
            params = inspect.signature(impl).parameters
        except (TypeError, ValueError) as exc:
            raise InputError(f"--epsd3-impl names {impl!r}, whose parameters cannot be read "
                             f"({exc}); PerContact needs a Python function") from exc
        known = set(RollingBatch.__dataclass_fields__) | FLAGS
        unknown = [p for p in params if p not in known]
        if unknown:
            raise InputError(f"PerContact: {getattr(impl, '__name__', impl)!r} has the "
                             f"parameter(s) {', '.join(unknown)}, which are not fields of a "
                             f"contact; use names of: {', '.join(sorted(known))}")
        self.impl = impl
        self.names = tuple(params)
        self.flags = frozenset(self.names) & FLAGS

    def __call__(self, batch: RollingBatch, *, torsion_torque: bool,
                 update_history: bool) -> tuple[NDArray[np.float64], ...]:
        """``impl`` on each contact; the results stacked as (3, m), (3, m) and (m,)."""
        flags = {"torsion_torque": torsion_torque, "update_history": update_history}
        results = []
        for k in range(batch.m):
            kwargs = {}
            for name in self.names:
                value = flags[name] if name in flags else getattr(batch, name)
                if isinstance(value, np.ndarray):
                    value = (tuple(float(x) for x in value[:, k]) if value.ndim == 2
                             else float(value[k]))
                kwargs[name] = value
            results.append(tuple(self.impl(**kwargs)))
        if not results:
            return np.zeros((3, 0)), np.zeros((3, 0))
        width = {len(r) for r in results}
        if width - {2, 3} or len(width) > 1:
            raise InputError(f"PerContact: {getattr(self.impl, '__name__', self.impl)!r} must "
                             "return (torque, m_hist) or (torque, m_hist, capped) for every "
                             f"contact; it returned {sorted(width)} values")
        torque = np.array([r[0] for r in results], float).T
        hist = np.array([r[1] for r in results], float).T
        if width == {3}:
            return torque, hist, np.array([bool(r[2]) for r in results])
        return torque, hist
