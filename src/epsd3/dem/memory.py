"""Keep freed NumPy temporaries in the process instead of returning them to the system.

A step of the stepper creates and frees a few hundred temporaries of one to a few hundred
kB each. With glibc's defaults, blocks above 128 kB are mapped fresh from the kernel and
unmapped when freed, and the top of the heap is trimmed back to the system as soon as it
is free, so the next step pays a page fault for every 4 kB it touches again. On the
10,000-sphere bed benchmark that is about half a million page faults per 200 steps and a
third of the run time spent in the kernel (``docs/performance.md``).

:func:`retain_freed_memory` raises glibc's mmap and trim thresholds with ``mallopt``, so
freed blocks are reused by the next step. The process's memory then stays at its peak
instead of shrinking between steps; nothing else changes (the arithmetic, and so every
result, is the same to the bit). It is a no-op on other C libraries.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import sys

__all__ = ["MMAP_THRESHOLD", "TRIM_THRESHOLD", "retain_freed_memory"]

#: Blocks up to this size come from the heap and are reused (glibc's maximum, 32 MiB).
MMAP_THRESHOLD = 32 * 1024 * 1024
#: Free memory at the top of the heap is given back only above this size (256 MiB).
TRIM_THRESHOLD = 256 * 1024 * 1024

_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3  # glibc <malloc.h>
_done: bool | None = None


def retain_freed_memory() -> bool:
    """Raise glibc's malloc thresholds once per process (see the module notes).

    Returns
    -------
    bool
        True when the thresholds are set (now or by an earlier call), False on a C
        library without glibc's ``mallopt``.
    """
    global _done
    if _done is None:
        _done = False
        if sys.platform.startswith("linux"):
            try:
                libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
                mallopt = libc.mallopt
            except (OSError, AttributeError):  # musl and friends have no mallopt
                return False
            mallopt.argtypes = (ctypes.c_int, ctypes.c_int)
            mallopt.restype = ctypes.c_int
            _done = bool(mallopt(_M_MMAP_THRESHOLD, MMAP_THRESHOLD)
                         and mallopt(_M_TRIM_THRESHOLD, TRIM_THRESHOLD))
    return _done
