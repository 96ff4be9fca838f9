"""Test other codes (and epsd3) against LIGGGHTS 3.8.0: assert helpers and reference cases.

The layer above :mod:`epsd3.analysis` (``docs/architecture.md``), for pytest suites outside
this project (see ``docs/testing.md``).

Reference cases
---------------
reference, cases, ReferenceCase
    The LIGGGHTS runs shipped with the package: deck, scene as epsd3 builds it, outputs
    (:mod:`epsd3.testing.reference_case`).
Table
    Named float64 columns of an output (:mod:`epsd3.testing.columns`).

Assert helpers
--------------
assert_columns_close, assert_trajectory_close, assert_dumps_close, assert_bits_equal
    In the style of :mod:`numpy.testing`: the deviation over each column's range, the first
    failing column and step in the message (:mod:`epsd3.testing.asserts`).

The names are loaded on first use (PEP 562), as in :mod:`epsd3`.
"""

from __future__ import annotations

import importlib
from typing import Any

#: Public name -> the module that defines it.
_HOME = {
    "ReferenceCase": "epsd3.testing.reference_case",
    "assert_bits_equal": "epsd3.testing.asserts",
    "assert_columns_close": "epsd3.testing.asserts",
    "assert_dumps_close": "epsd3.testing.asserts",
    "assert_trajectory_close": "epsd3.testing.asserts",
    "Table": "epsd3.testing.columns",
    "cases": "epsd3.testing.reference_case",
    "reference": "epsd3.testing.reference_case",
}

__all__ = sorted(_HOME)


def __getattr__(name: str) -> Any:
    """Import the module that defines ``name`` on first use (PEP 562)."""
    home = _HOME.get(name)
    if home is None:
        raise AttributeError(f"module 'epsd3.testing' has no attribute {name!r}")
    value = getattr(importlib.import_module(home), name)
    globals()[name] = value
    return value
