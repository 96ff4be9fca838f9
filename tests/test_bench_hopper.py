"""``benchmarks/bench_hopper.py``: its fill, its script variants and its timers, without timing.

The benchmark's numbers mean something only if the fill is the settled hopper it claims (10,000
spheres inside the cone and bin, on the plane that closed the outlet), the variant without the
mesh wall differs by exactly that wall, and the timers leave the timed methods as they were.
"""

from __future__ import annotations

import gzip
import io
import itertools
import shutil
import sys
from pathlib import Path

import numpy as np

from epsd3.liggghts.script import run_script

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import bench_hopper

R = 0.002  # the spheres' radius (m), in.make_hopper


def _fill() -> np.ndarray:
    """Positions (n, 3) of the stored fill (the ``Atoms`` section of the data file)."""
    lines = gzip.decompress((bench_hopper.HOPPER / "hopper10k.data.gz").read_bytes()
                            ).decode().splitlines()
    start = lines.index("Atoms") + 2
    stop = lines.index("Velocities")
    rows = [line.split() for line in lines[start:stop] if line.strip()]
    return np.array([[float(w) for w in r[4:7]] for r in rows])


def test_fill_is_10000_spheres_settled_inside_the_hopper() -> None:
    x = _fill()
    assert x.shape == (10000, 3)
    rz = np.stack([np.hypot(x[:, 0], x[:, 1]), x[:, 2]], axis=1)
    # the wall of benchmark_hopper in the (r, z) plane: the cone from (0.02, 0) to
    # (0.08, 0.07), the bin up to z = 0.16, each radius times cos(pi/100) (the middle of a
    # side of the 100-gon: no centre is closer to the facets than to this surface)
    inner = np.cos(np.pi / 100)
    corners = np.array([[0.02 * inner, 0.0], [0.08 * inner, 0.07], [0.08 * inner, 0.16]])
    gaps = []
    for a, b in itertools.pairwise(corners):
        s = np.clip((rz - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
        gaps.append(np.linalg.norm(rz - (a + s[:, None] * (b - a)), axis=1))
    # a centre sits about R from the wall and above the plug z = 0: the largest overlap under
    # the weight of the fill is 4e-5 m (2 % of R), a sphere outside would be far off
    assert np.all(rz[:, 0] < np.interp(rz[:, 1], corners[:, 1], corners[:, 0]))  # inside
    assert np.minimum(*gaps).min() > 0.97 * R
    assert rz[:, 1].min() > 0.97 * R
    assert rz[:, 1].max() < 0.07 + 0.09  # below the top of the bin


def test_variant_without_the_mesh_wall_differs_by_that_wall_only() -> None:
    text = (bench_hopper.HOPPER / "in.bench_hopper").read_text()
    bare = bench_hopper.no_mesh_wall(text)
    removed = [line for line in text.splitlines() if line not in bare.splitlines()]
    assert removed == ["fix walls all wall/gran model hertz tangential history "
                       "rolling_friction epsd3 mesh n_meshes 1 &", "    meshes hopper"]


def test_timers_count_and_restore() -> None:
    class Probe:
        def work(self, k: int) -> int:
            return 2 * k

    original = Probe.work
    with bench_hopper.timed_methods(Probe, ("work",)) as total:
        assert Probe().work(3) == 6
        assert Probe.work is not original
    assert Probe.work is original
    assert total[0] > 0.0


def test_scratch_deck_runs_in_epsd3(tmp_path: Path) -> None:
    """Two steps of the benchmark's own scratch copy (STL written, fill unpacked)."""
    folder = bench_hopper._scratch(2)
    try:
        log = io.StringIO()
        run_script(folder / "in.bench_hopper", log=log)
        seconds, steps, atoms = bench_hopper._loop(log.getvalue())
        assert (steps, atoms) == (2, 10000) and seconds > 0.0
    finally:
        shutil.rmtree(folder)
