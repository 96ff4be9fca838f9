"""The registry of contact-model options: one row per named switch of a contact model.

Every option is a keyword argument of :class:`epsd3.dem.model.ContactModel` and an attribute
of it (the :class:`~epsd3.laws.base.Options` the laws read), and a script keyword of
``pair_style gran`` and ``fix wall/gran``: :data:`OPTIONS` is the one table that
``ContactModel``, the script parser (:mod:`epsd3.liggghts.deck`) and ``epsd3 check`` read.
A new option is one row here and its implementation (in a law's kernel, which then lists
the option in its :attr:`~epsd3.laws.base.SubModel.honours`, or, for an option on a law's
frame-vector history, in the model composition).

The first rows are LIGGGHTS 3.8.0's own switches. The others are epsd3's: each is off by
default (LIGGGHTS' behaviour, bit for bit), removes one known flaw of LIGGGHTS' contact laws
(``liggghts_contact_spec.md`` sections 5.4 and 10), and LIGGGHTS refuses its keyword
("Unknown argument or wrong keyword order"), which ``epsd3 check`` reports as an epsd3 option.
"""

from __future__ import annotations

from numbers import Real
from typing import NamedTuple

import numpy as np

from epsd3.errors import InputError
from epsd3.validate import finite_float

__all__ = ["OPTIONS", "Option", "by_keyword", "defaults", "validated"]


class Option(NamedTuple):
    """One named option of a contact model.

    Attributes
    ----------
    name : str
        Python name: the keyword argument and attribute of ``ContactModel``.
    keyword : str
        Script keyword of ``pair_style gran`` and ``fix wall/gran``, followed by ``on|off``
        (bool) or a number (float).
    default : bool or float
        The value when not given: LIGGGHTS' behaviour. Its type is the option's type.
    bounds : tuple of (float, float) or None
        Closed interval of a float option's values.
    slot : str
        The slot whose sub-model the option changes (``"normal"``, ``"tangential"``,
        ``"rolling"``).
    liggghts : bool
        LIGGGHTS 3.8.0 knows the keyword. False: an epsd3 option, refused by LIGGGHTS.
    frame : bool
        True: the model composition carries out the option on the slot's history, which must
        be a frame vector (:attr:`~epsd3.laws.base.SubModel.frame_history`); False: the
        slot's law honours it (:attr:`~epsd3.laws.base.SubModel.honours`).
    reason : str
        Why the option exists: what it changes and which flaw it removes.
    """

    name: str
    keyword: str
    default: bool | float
    bounds: tuple[float, float] | None
    slot: str
    liggghts: bool
    frame: bool
    reason: str


#: Python name -> option, LIGGGHTS' switches first.
OPTIONS: dict[str, Option] = {o.name: o for o in (
    Option("torsion_torque", "torsionTorque", False, None, "rolling", True, False,
           "LIGGGHTS' own: keep the normal (torsion) part of the relative rotation in the "
           "rolling spring and dashpot"),
    Option("tangential_damping", "tangential_damping", True, None, "normal", True, False,
           "LIGGGHTS' own: off gives gammat = 0 (no tangential dashpot)"),
    Option("limit_force", "limitForce", False, None, "normal", True, False,
           "LIGGGHTS' own: a tensile normal force is set to 0"),
    Option("objective_rolling_history", "objectiveRollingHistory", False, None, "rolling",
           False, True,
           "the stored rolling spring torque is carried with the contact frame (rotated by the "
           "rotation that takes the previous normal to the current one) and, with torsion "
           "off, its normal part is removed: LIGGGHTS keeps it fixed in space, so it is not "
           "objective (a rigidly rotated loaded pair turns it into a twist) and torsion "
           "leaks into it when the normal turns (spec 5.4, 10 item 4)"),
    Option("objective_tangential_history", "objectiveTangentialHistory", False, None,
           "tangential", False, True,
           "the stored shear displacement is carried with the contact frame before LIGGGHTS' "
           "projection: LIGGGHTS only projects it onto the new tangent plane, which shortens "
           "it and does not turn it with the pair (spec 4, 10 item 4)"),
    Option("capped_rolling_damping", "cappedRollingDamping", False, None, "rolling", False,
           False,
           "the rolling spring plus dashpot never exceeds the mobilisation torque "
           "M_max = rmu |Fn| R_r: LIGGGHTS adds the dashpot uncapped below full mobilisation, "
           "so while the spring winds up the total may be many times M_max and the stop of a "
           "rolling sphere depends on dt (spec 10 item 8)"),
    Option("rolling_damping_factor", "rollingDampingFactor", 0.0, (0.0, 1.0), "rolling", False,
           False,
           "Ai et al. (2011)'s factor f of the rolling dashpot at full mobilisation "
           "(M_d = -f C_r w_t there; f = 0 is LIGGGHTS', which switches the dashpot off "
           "there, a discontinuity; f = 1 keeps it on, spec 10 item 7)"),
    Option("capped_tangential_damping", "cappedTangentialDamping", False, None, "tangential",
           False, False,
           "the damped tangential force never exceeds mu |Fn|: LIGGGHTS adds the tangential "
           "dashpot uncapped while the contact sticks (spec 4 item 4, 10 item 8)"),
)}


def by_keyword(keyword: str) -> Option | None:
    """The option whose script keyword is ``keyword``, None if there is none."""
    return next((o for o in OPTIONS.values() if o.keyword == keyword), None)


def defaults() -> dict[str, bool | float]:
    """Every option's default, by Python name, in the order of :data:`OPTIONS`."""
    return {name: o.default for name, o in OPTIONS.items()}


def validated(option: Option, value: object) -> bool | float:
    """``value`` as the type of ``option``, checked against its bounds.

    Raises
    ------
    InputError
        For a value of the wrong type (a bool option takes True or False only) or out of
        the option's bounds, naming the option.
    """
    if isinstance(option.default, bool):
        if not isinstance(value, (bool, np.bool_)):
            raise InputError(f"`{option.name}` must be True or False, got {value!r}")
        return bool(value)
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, Real):
        raise InputError(f"`{option.name}` must be a number, got {value!r}")
    lo, hi = option.bounds if option.bounds is not None else (-float("inf"), float("inf"))
    number = finite_float(option.name, value)
    if not lo <= number <= hi:
        raise InputError(f"`{option.name}` must be in [{lo:g}, {hi:g}], got {number!r}")
    return number
