"""C library number conversions as LIGGGHTS 3.8.0 gets them from glibc on x86-64.

The one set of them in epsd3, a foundation below the lexer (it imports nothing of epsd3).
LIGGGHTS reads words with ``atof``, ``atoi`` and ``atoll`` (``ATOBIGINT``): behind
``force->numeric`` and ``force->inumeric`` (``src/force.cpp``), in ``Force::bounds``, in the
parsers that call them directly (``neigh_modify contact_distance_factor``, ``fix
particletemplate/sphere``, ``run N``, ``thermo_modify format N``...) and in formulas
(``src/variable.cpp``); it writes values with ``printf("%.15g")`` (``Variable::retrieve``) or
``"%.20g"`` (``Input::substitute`` of ``$(expr)``). These functions give the same results
for every input text, including the lenient cases: ``atof("1.2.3")`` is 1.2, ``atof("0x10")``
is 16.0, ``atoi("99999999999")`` wraps to a 32-bit int (and ``static_cast<int>`` of a
double out of range is ``INT_MIN``, :func:`int_cast`), ``atoll`` saturates at 64 bits, only
ASCII digits are digits (C's ``isdigit``) and a negative NaN prints as ``-nan``.
"""

from __future__ import annotations

import math
import re

__all__ = ["atof", "atoi", "atoll", "int_cast", "printf_g"]

_ATOF = re.compile(
    r"[ \t\n\v\f\r]*([+-]?(?:0[xX](?:[0-9a-fA-F]+\.?[0-9a-fA-F]*|\.[0-9a-fA-F]+)(?:[pP][+-]?\d+)?"
    r"|(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|inf(?:inity)?|nan))", re.IGNORECASE | re.ASCII)
_ATOI = re.compile(r"[ \t\n\v\f\r]*([+-]?)([0-9]*)")


def atof(text: str) -> float:
    """C's ``atof``: the longest leading number of ``text``, 0.0 if there is none.

    Parameters
    ----------
    text : str
        Any text; leading white space is skipped, decimal, hexadecimal (``0x1p3``), ``inf``
        and ``nan`` numbers are read as ``strtod`` reads them.

    Returns
    -------
    float
        The number, or 0.0 when ``text`` does not start with one.
    """
    match = _ATOF.match(text)
    if not match:
        return 0.0
    number = match.group(1)
    if "x" in number.lower():
        sign = -1.0 if number.startswith("-") else 1.0
        body = number.lstrip("+-")
        return sign * float.fromhex(body if "p" in body.lower() else body + "p0")
    return float(number)


def atoll(digits: str) -> int:
    """C's ``atoll`` (``strtoll``, LIGGGHTS' ``ATOBIGINT``) of ``[+-]digits``, saturating.

    Parameters
    ----------
    digits : str
        Any text; leading white space is skipped, then an optional sign and digits are read.

    Returns
    -------
    int
        The leading integer saturated at the 64-bit range; 0 when there are no digits
        (``atoll("1e5")`` is 1).
    """
    match = _ATOI.match(digits)
    sign, body = match.groups() if match else ("", "")
    body = body.lstrip("0") or "0"
    value = int(body) if len(body) <= 19 else 1 << 63  # beyond strtoll's range either way
    return min(value, (1 << 63) - 1) if sign != "-" else -min(value, 1 << 63)


def atoi(digits: str) -> int:
    """C's ``atoi`` (glibc: ``(int) strtol``) of ``[+-]digits``, saturating and wrapping.

    Parameters
    ----------
    digits : str
        Any text, read as :func:`atoll` reads it.

    Returns
    -------
    int
        ``strtol``'s value (:func:`atoll`: saturated at the 64-bit range) cast to a 32-bit
        signed int; 0 when there are no digits.
    """
    return (atoll(digits) + (1 << 31)) % (1 << 32) - (1 << 31)


def int_cast(value: float) -> int:
    """C++'s ``static_cast<int>(double)`` as x86-64 computes it (``cvttsd2si``).

    Truncation toward zero; a value outside the 32-bit range, inf or NaN gives
    ``INT_MIN`` (-2147483648), the "integer indefinite" of the instruction.
    """
    if not math.isfinite(value) or not -2147483649.0 < value < 2147483648.0:
        return -(1 << 31)
    return int(value)


def printf_g(value: float, digits: int) -> str:
    """C's ``printf("%.<digits>g", value)`` as glibc writes it (``-nan`` for a negative NaN).

    Parameters
    ----------
    value : float
        The number to write.
    digits : int
        The precision: significant digits (15 for ``Variable::retrieve``, 20 for ``$(...)``).

    Returns
    -------
    str
        The text, e.g. ``"0.333333333333333"``, ``"inf"``, ``"-nan"``.
    """
    if math.isnan(value):
        return "-nan" if math.copysign(1.0, value) < 0.0 else "nan"
    return f"{value:.{digits}g}"
