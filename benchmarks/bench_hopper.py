"""A conical hopper of 10,000 spheres and 5,000 triangles, run by LIGGGHTS and by ``epsd3 run``.

Run from the project root (``liggghts`` on PATH for its rows)::

    python benchmarks/bench_hopper.py                  # 1000 steps each
    python benchmarks/bench_hopper.py --steps 300      # quicker
    python benchmarks/bench_hopper.py --make           # settle the fill again (LIGGGHTS)

Both run ``benchmarks/hopper/in.bench_hopper``: the first steps of the discharge of the 10,000
spheres of ``hopper10k.data.gz`` (settled by LIGGGHTS from ``hopper/in.make_hopper`` on a plane
closing the outlet) from the hopper ``hopper5k.stl`` written by ``tests/mesh_geometry.py``
(``benchmark_hopper``) into the scratch copy. The time is each program's own "Loop time". The
contacts are counted by LIGGGHTS in a separate run of the same steps (``compute pair/gran/local``
and ``wall/gran/local``, dumped every 100 steps); the time of the mesh wall is LIGGGHTS' "Other"
time less that of the same run without the mesh wall, and epsd3's the time spent in
:class:`epsd3.dem.mesh_wall.MeshWall` (its methods timed in place), its pair cost that of
``Simulation.compute_forces`` less the mesh wall's forces. Prints ns per
particle-step, ns per pair contact and per mesh contact, and the ratios. Never asserts anything.
"""

from __future__ import annotations

import argparse
import functools
import gzip
import io
import re
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

from bench_bed import _loop
from epsd3.dem.mesh_wall import MeshWall
from epsd3.dem.simulation import Simulation
from epsd3.liggghts.script import run_script

HERE = Path(__file__).resolve().parent
HOPPER = HERE / "hopper"
sys.path.insert(0, str(HERE.parent / "tests"))
import mesh_geometry  # noqa: E402  (the generator of the test decks' meshes)

PART = re.compile(r"^(Pair|Neigh|Comm|Outpt|Modify|Other) +time \(%\) = ([0-9.eE+-]+)", re.M)
MESH_WALL = re.compile(r"^fix walls all wall/gran .* mesh n_meshes 1 &\n +meshes hopper\n",
                       re.M)
#: Dumps of the contact-counting run (LIGGGHTS): every 100 steps, one row per contact.
COUNT = """compute pairs all pair/gran/local id
compute meshc all wall/gran/local id
dump dpair all local 100 dump.pairs c_pairs[1] c_pairs[2]
dump dmesh all local 100 dump.mesh c_meshc[1] c_meshc[2]
"""


def _scratch(steps: int, edit: Callable[[str], str] | None = None) -> Path:
    """A scratch copy of the hopper: STL, data file and the script running ``steps`` steps."""
    tmp = Path(tempfile.mkdtemp(prefix="epsd3-hopper-"))
    (tmp / "hopper5k.stl").write_text(
        mesh_geometry.stl_text(mesh_geometry.benchmark_hopper(), "hopper5k"))
    (tmp / "hopper10k.data").write_bytes(gzip.decompress(
        (HOPPER / "hopper10k.data.gz").read_bytes()))
    text = (HOPPER / "in.bench_hopper").read_text()
    text = re.sub(r"^run \d+$", f"run {steps}", text, flags=re.M)
    (tmp / "in.bench_hopper").write_text(edit(text) if edit else text)
    return tmp


def _liggghts(folder: Path) -> str:
    exe = shutil.which("liggghts")
    assert exe is not None
    done = subprocess.run([exe, "-in", "in.bench_hopper", "-log", "none"], cwd=folder,
                          capture_output=True, text=True, check=True)
    return done.stdout


def time_liggghts(steps: int, edit: Callable[[str], str] | None = None
                  ) -> tuple[float, int, int, dict[str, float]]:
    """LIGGGHTS' (loop time, steps, atoms, time of each part [s])."""
    out = _liggghts(_scratch(steps, edit))
    return *_loop(out), {name: float(t) for name, t in PART.findall(out)}


def no_mesh_wall(text: str) -> str:
    """The script without its mesh wall (the mesh stays)."""
    edited = MESH_WALL.sub("", text)
    assert edited != text
    return edited


def count_contacts(steps: int) -> tuple[float, float]:
    """Mean number of pair and of mesh contacts over the dumps of ``steps`` steps (LIGGGHTS)."""
    folder = _scratch(steps, lambda t: t.replace("fix integr", COUNT + "fix integr"))
    _liggghts(folder)
    means = []
    for name in ("dump.pairs", "dump.mesh"):
        lines = (folder / name).read_text().splitlines()
        counts = [int(lines[k + 1]) for k, line in enumerate(lines)
                  if line.startswith("ITEM: NUMBER OF")]
        means.append(sum(counts) / len(counts))
    return means[0], means[1]


@contextmanager
def timed_methods(cls: type, names: tuple[str, ...]) -> Iterator[list[float]]:
    """Time every call of the methods ``names`` of ``cls`` (not nested) into a one-item list."""
    total = [0.0]
    saved = {name: getattr(cls, name) for name in names}

    def wrap(method):
        @functools.wraps(method)
        def timed(*args, **kwargs):
            start = time.perf_counter()
            try:
                return method(*args, **kwargs)
            finally:
                total[0] += time.perf_counter() - start
        return timed

    for name, method in saved.items():
        setattr(cls, name, wrap(method))
    try:
        yield total
    finally:
        for name, method in saved.items():
            setattr(cls, name, method)


def time_epsd3(steps: int) -> tuple[float, int, int, dict[str, float]]:
    """epsd3's (loop time, steps, atoms, time of each part [s]): ``forces`` (all of
    ``Simulation.compute_forces``), ``mesh`` (``MeshWall.contact_forces``, inside it) and
    ``mesh build`` (``MeshWall.build`` and ``decide``: the candidate triangles)."""
    folder = _scratch(steps)
    out = io.StringIO()
    with (timed_methods(Simulation, ("compute_forces",)) as forces,
          timed_methods(MeshWall, ("contact_forces",)) as mesh,
          timed_methods(MeshWall, ("build", "decide")) as build):
        run_script(folder / "in.bench_hopper", log=out)
    return *_loop(out.getvalue()), {"forces": forces[0], "mesh": mesh[0],
                                    "mesh build": build[0]}


def make() -> int:
    """Settle the fill again with LIGGGHTS and store ``hopper/hopper10k.data.gz``."""
    folder = _scratch(0)
    shutil.copy(HOPPER / "in.make_hopper", folder)
    exe = shutil.which("liggghts")
    if exe is None:
        print("liggghts is not on PATH (apt-get install liggghts)", file=sys.stderr)
        return 1
    subprocess.run([exe, "-in", "in.make_hopper", "-log", "none"], cwd=folder,
                   capture_output=True, text=True, check=True)
    data = (folder / "hopper10k.data").read_bytes()
    (HOPPER / "hopper10k.data.gz").write_bytes(gzip.compress(data, mtime=0))
    print(f"stored {HOPPER / 'hopper10k.data.gz'}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--repeat", type=int, default=1,
                        help="runs per program, alternating; the best is kept (default 1)")
    parser.add_argument("--no-epsd3", action="store_true", help="LIGGGHTS' rows only")
    parser.add_argument("--make", action="store_true", help="settle the fill again and exit")
    args = parser.parse_args(argv)
    if args.make:
        return make()
    have_liggghts = shutil.which("liggghts") is not None
    lig = lig_bare = eps = None
    for _ in range(args.repeat):  # alternate, so that both see the same machine load
        if have_liggghts:
            run = time_liggghts(args.steps)
            lig = run if lig is None or run[0] < lig[0] else lig
            run = time_liggghts(args.steps, no_mesh_wall)
            lig_bare = run if lig_bare is None or run[0] < lig_bare[0] else lig_bare
        if not args.no_epsd3:
            run = time_epsd3(args.steps)
            eps = run if eps is None or run[0] < eps[0] else eps
    atoms = (lig or eps)[2]
    print(f"hopper: {atoms} spheres, 5000 triangles, {args.steps} steps, best of "
          f"{args.repeat}")
    if not have_liggghts:
        print("liggghts: not on PATH, its rows and the contact counts are skipped")
        pairs = mesh = None
    else:
        pairs, mesh = count_contacts(args.steps)
        print(f"contacts (LIGGGHTS, mean of the dumps every 100 steps): {pairs:.0f} pair, "
              f"{mesh:.0f} mesh")
    print("| program | loop time [s] | ns per particle-step | ns per pair contact-step "
          "| ns per mesh contact-step |")
    print("|---|---:|---:|---:|---:|")
    per_step = {}
    if lig is not None:
        seconds, steps, atoms, parts = lig
        mesh_s = parts["Other"] - lig_bare[3]["Other"]
        per_step["LIGGGHTS"] = seconds / steps / atoms * 1e9
        print(f"| LIGGGHTS 3.8.0 (serial) | {seconds:.3f} | {per_step['LIGGGHTS']:.0f} | "
              f"{parts['Pair'] / steps / pairs * 1e9:.0f} (Pair time) | "
              f"{mesh_s / steps / mesh * 1e9:.0f} (Other time less the run without the "
              f"mesh wall) |")
    if eps is not None:
        seconds, steps, atoms, parts = eps
        per_step["epsd3"] = seconds / steps / atoms * 1e9
        pair_s = parts["forces"] - parts["mesh"]
        print(f"| epsd3 run | {seconds:.3f} | {per_step['epsd3']:.0f} | "
              + (f"{pair_s / steps / pairs * 1e9:.0f} (compute_forces less the mesh wall) | "
                 f"{(parts['mesh'] + parts['mesh build']) / steps / mesh * 1e9:.0f} "
                 f"(MeshWall: {parts['mesh'] / steps / mesh * 1e9:.0f} forces, "
                 f"{parts['mesh build'] / steps / mesh * 1e9:.0f} candidate builds) |"
                 if pairs else "n/a | n/a |"))
    if len(per_step) == 2:
        ratio = per_step["epsd3"] / per_step["LIGGGHTS"]
        print(f"\nepsd3 / LIGGGHTS per particle-step = {ratio:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
