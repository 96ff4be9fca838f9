"""Regenerate the golden reference cases of :mod:`epsd3.testing.reference_case` with LIGGGHTS.

Run from the project root with ``liggghts`` (3.8.0) on PATH::

    python tests/make_golden.py

Each scene of :data:`GOLDEN` (built by ``tests/liggghts_scenes.py``) is run by LIGGGHTS;
every 10th dumped step is stored in the shipped case folder
``src/epsd3/testing/cases/<name>/golden.npz`` together with the scene (as JSON), the LIGGGHTS
version and the tolerance the test applies, and the deck LIGGGHTS ran beside it as
``in.<name>``. ``tests/test_testing.py`` compares epsd3 with these files on any machine, with
or without LIGGGHTS.
"""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import numpy as np

from epsd3.testing.reference_case import CASES as OUT

sys.path.insert(0, str(Path(__file__).parent))
import liggghts_scenes as scenes

EVERY = 10
#: Max deviation over the stored steps, relative to each column's maximum. The scenes are
#: deterministic and epsd3 follows LIGGGHTS' order of operations: measured 0.0 (identical
#: bits) when generated; 1e-9 is issue 3's contract and leaves room for summation order.
TOLERANCE = 1e-9

GOLDEN = {
    "sphere_plane_hertz": scenes.sphere_on_plane(),
    "sphere_plane_hooke_torsion": scenes.sphere_on_plane(normal="hooke", torsion=True),
    "disc_plane_2d": scenes.sphere_on_plane(dimension=2),
    "pair_plane_hertz": scenes.pair_on_plane(),
    "pair_plane_2d": scenes.pair_on_plane(dimension=2),
    "pair_plane_limitforce_no_tdamp": scenes.pair_on_plane(limit_force=True,
                                                           tangential_damping=False),
    # bounces: the wall history must be forgotten at every take-off (spec 6.2)
    "sphere_bouncing_spin": scenes.sphere_on_plane(height=0.0102, v=(0.2, 0.05, -0.3),
                                                   omega=(3.0, -40.0, 8.0), e=0.9,
                                                   steps=12000),
}


def main() -> int:
    liggghts = shutil.which("liggghts")
    if liggghts is None:
        print("liggghts is not on PATH (apt-get install liggghts)", file=sys.stderr)
        return 1
    version = scenes.liggghts_version(liggghts)
    for name, scene in GOLDEN.items():
        steps, frames = scenes.run_liggghts(scene, liggghts)
        keep = steps % EVERY == 0
        (OUT / name).mkdir(exist_ok=True)
        (OUT / name / f"in.{name}").write_text(scenes.liggghts_script(scene))
        np.savez_compressed(OUT / name / "golden.npz", steps=steps[keep], frames=frames[keep],
                            scene=np.array(json.dumps(scene)), liggghts=np.array(version.strip()),
                            tolerance=np.array(TOLERANCE))
        print(f"{name}: {int(keep.sum())} steps stored")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
