"""``epsd3.dem.memory``: freed temporaries are reused instead of page-faulted again."""

from __future__ import annotations

import subprocess
import sys

import pytest

from epsd3.dem.memory import retain_freed_memory

# 200 cycles of what a step does: temporaries of a few hundred kB, created and freed, with
# a smaller block that outlives them; prints the minor page faults the cycles cost
_CYCLES = """
import resource, sys
import numpy as np
if sys.argv[1] == "retain":
    from epsd3.dem.memory import retain_freed_memory
    assert retain_freed_memory()
def cycle():
    a = np.ones((3, 20000))
    b = np.ones(60000)
    c = a.ravel() + b
    del a
    d = c * b
    e = np.ones(5000)
    del b, c, d
    return e
cycle()
before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
for _ in range(200):
    cycle()
print(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before)
"""


def _faults(mode: str) -> int:
    done = subprocess.run([sys.executable, "-c", _CYCLES, mode], capture_output=True,
                          text=True, check=True)
    return int(done.stdout)


@pytest.mark.skipif(not retain_freed_memory(), reason="needs glibc's mallopt (Linux/glibc)")
def test_freed_blocks_are_reused() -> None:
    # glibc's defaults map the 480 kB blocks afresh or trim them off the heap top: about
    # 330 faults a cycle (65,900 measured); with the raised thresholds they are reused (0
    # measured). A factor of 20 leaves room for interpreter noise of a few hundred faults.
    default, retained = _faults("default"), _faults("retain")
    assert default > 20 * max(retained, 1), (default, retained)


def test_idempotent() -> None:
    assert retain_freed_memory() is retain_freed_memory()
