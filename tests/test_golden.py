"""epsd3 against golden files made by the real LIGGGHTS (``tests/make_golden.py``).

The scenes cover what the shared reference runs do not: 2D discs on a ``yplane`` with
``enforce2d``, Hooke with ``torsionTorque on`` on a wall, two types on a wall, and
``limitForce on`` with ``tangential_damping off``, and a spinning sphere bouncing (the wall
history forgotten at each take-off). Each file stores its own tolerance.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from liggghts_scenes import deviation, run_epsd3

GOLDEN = sorted((Path(__file__).parent / "data" / "golden").glob("*.npz"))


def test_golden_files_exist() -> None:
    assert len(GOLDEN) >= 7


@pytest.mark.parametrize("path", GOLDEN, ids=lambda p: p.stem)
def test_matches_liggghts_golden_file(path: Path) -> None:
    with np.load(path, allow_pickle=False) as data:
        scene = json.loads(str(data["scene"]))
        steps, frames, tol = data["steps"], data["frames"], float(data["tolerance"])
    got_steps, got = run_epsd3(scene)
    index = np.searchsorted(got_steps, steps)
    assert np.array_equal(got_steps[index], steps)
    err = deviation(frames, got[index])
    print(f"{path.stem}: deviation {err:.1e} (tolerance {tol:g})")
    assert err <= tol
