"""Regenerate the meshes and the LIGGGHTS 3.8.0 runs of the mesh-wall decks in
``tests/data/mesh_decks``.

Run from the project root with ``liggghts`` (3.8.0) on PATH::

    python tests/make_mesh_decks.py            # the STL files and every deck's dump
    python tests/make_mesh_decks.py edge drum  # only these decks

The decks ``tests/data/mesh_decks/in.<case>`` are epsd3's own scenes, written after reading the
mesh tutorials of LIGGGHTS-PUBLIC (meshGran, movingMeshGran; not copied): :data:`CASES` says
what each one shows. Their STL files (``meshes/``) are made by ``tests/mesh_geometry.py``.
LIGGGHTS runs each deck in a scratch folder; its trajectory dump (``dump custom`` sorted by id,
17 digits, every 200 or 250 steps) is stored gzip-compressed as ``<case>/dump.traj.gz``.
``tests/test_mesh_decks.py`` runs the same decks with ``epsd3 run`` and compares with them.
"""

from __future__ import annotations

import gzip
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import mesh_geometry

ROOT = Path(__file__).parent
OUT = ROOT / "data" / "mesh_decks"
MESHES = OUT / "meshes"

#: deck -> what it shows.
CASES = {
    "plane_mesh": "a sphere rolling with slip across the diagonal of a flat two-triangle mesh "
                  "(6,000 steps)",
    "plane_primitive": "the same sphere on a primitive zplane: LIGGGHTS gives the bits of "
                       "plane_mesh",
    "edge": "two spheres rolling over a convex edge of two folded triangles, one square to "
            "it, one oblique (6,000 steps)",
    "corner": "a sphere dropped just off the apex of a three-sided pyramid and one moving over "
              "the apex of a four-sided one, a primitive floor below (6,000 steps)",
    "hopper": "60 spheres inserted by insert/pack into a conical hopper of 288 triangles, "
              "discharging onto a primitive floor (10,000 steps)",
    "drum": "30 spheres in a closed drum of 192 triangles turned by fix move/mesh rotate, "
            "rolling friction epsd3 (10,000 steps)",
}


def write_meshes(folder: Path = MESHES) -> list[str]:
    """Write the decks' STL files into ``folder``; returns their names."""
    folder.mkdir(parents=True, exist_ok=True)
    for name, triangles in mesh_geometry.meshes().items():
        (folder / name).write_text(mesh_geometry.stl_text(triangles, name.removesuffix(".stl")))
    return sorted(mesh_geometry.meshes())


def case_folder(case: str, folder: Path) -> Path:
    """Copy deck ``case`` and the meshes into ``folder``; returns the deck's path there."""
    shutil.copytree(MESHES, folder / "meshes", dirs_exist_ok=True)
    shutil.copy(OUT / f"in.{case}", folder)
    return folder / f"in.{case}"


def stored(case: str, file: str = "dump.traj") -> str:
    """The text of a stored LIGGGHTS dump of deck ``case``."""
    return gzip.decompress((OUT / case / f"{file}.gz").read_bytes()).decode()


def run_liggghts(liggghts: str, case: str, folder: Path) -> subprocess.CompletedProcess:
    """Run deck ``case`` with LIGGGHTS in ``folder`` (made by :func:`case_folder`)."""
    deck = case_folder(case, folder)
    return subprocess.run([liggghts, "-in", deck.name, "-log", "log.liggghts"], cwd=folder,
                          capture_output=True, text=True, timeout=600)


def main(argv: list[str]) -> int:
    liggghts = shutil.which("liggghts")
    if liggghts is None:
        print("liggghts is not on PATH (apt-get install liggghts)", file=sys.stderr)
        return 1
    unknown = set(argv) - set(CASES)
    if unknown:
        print(f"unknown cases {sorted(unknown)}; the cases are {list(CASES)}", file=sys.stderr)
        return 1
    print("meshes:", ", ".join(write_meshes()))
    for case in argv or CASES:
        with tempfile.TemporaryDirectory() as tmp:
            done = run_liggghts(liggghts, case, Path(tmp))
            if done.returncode != 0 or "ERROR" in done.stdout:
                print(done.stdout[-2000:], file=sys.stderr)
                return 1
            (OUT / case).mkdir(exist_ok=True)
            dumps = sorted(p.name for p in Path(tmp).glob("dump.*"))
            for dump in dumps:
                data = (Path(tmp) / dump).read_bytes()
                (OUT / case / f"{dump}.gz").write_bytes(gzip.compress(data, mtime=0))
        print(f"{case}: stored {', '.join(dumps)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
