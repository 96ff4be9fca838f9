"""``benchmarks/bench_scaling.py``: its piles, its scratch decks and a tiny run, without timing.

The table means something only if each pile is the settled pile it claims (that many spheres
of R = 2 mm inside the box of walls the deck sets up, resting), the deck of each size reads
its own pile with its own walls, and the script runs through; how fast is never asserted.
"""

from __future__ import annotations

import re
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import bench_scaling

R = 0.002  # the spheres' radius (m), in.make_pile


def _atoms(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Positions (n, 3) and velocities (n, 3) of a LIGGGHTS data file."""
    lines = path.read_text().splitlines()
    start, stop = lines.index("Atoms") + 2, lines.index("Velocities")
    x = np.array([[float(w) for w in line.split()[4:7]] for line in lines[start:stop]
                  if line.strip()])
    v = np.array([[float(w) for w in line.split()[1:4]] for line in lines[stop + 2:]
                  if line.strip()])
    return x, v


@pytest.mark.parametrize(("spheres", "nx", "ny", "nz"), bench_scaling.PILES)
def test_pile_is_settled_inside_its_walls(spheres: int, nx: int, ny: int, nz: int) -> None:
    size = bench_scaling.SIZES[spheres]
    x, v = _atoms(size.files[0])
    assert x.shape == v.shape == (spheres, 3)
    walls = dict(size.variables)
    xw, yw = (float(walls[k].split()[1]) for k in ("xw", "yw"))
    assert (xw, yw) == pytest.approx(((nx + 1) * bench_scaling.LATTICE,
                                      (ny + 1) * bench_scaling.LATTICE), abs=1e-12)
    # every centre about R or more from each wall (the overlaps under the pile's weight are
    # below 1 % of R), and below its lattice height: the spheres fell and rest
    assert x.min(axis=0) == pytest.approx(x.min(axis=0).clip(0.99 * R))
    assert x[:, 0].max() < xw - 0.99 * R and x[:, 1].max() < yw - 0.99 * R
    assert x[:, 2].max() < (nz + 0.5) * bench_scaling.LATTICE
    # resting: they fell at up to 0.5 m/s; now the median sphere moves below 0.1 mm/s and
    # none faster than 5 cm/s (a rattler of the 1,000 pile still moves at 1 cm/s)
    speed = np.sqrt((v * v).sum(axis=1))
    assert np.median(speed) < 1e-4 and speed.max() < 0.05


def test_scratch_deck_sets_its_pile_and_steps() -> None:
    size = bench_scaling.SIZES[1000]
    folder = bench_scaling.scratch(size, 7)
    try:
        text = (folder / size.deck.name).read_text()
        assert re.findall(r"^run (\d+)$", text, flags=re.M) == ["7"]
        assert "variable data string pile1000.data" in text.splitlines()
        assert "variable xw equal 0.0528" in text.splitlines()
        assert (folder / "pile1000.data").exists()
    finally:
        shutil.rmtree(folder)


def test_script_runs_on_tiny_settings(capsys: pytest.CaptureFixture[str]) -> None:
    """Two sizes, a few steps, epsd3 only: one table row each with the contacts counted."""
    assert bench_scaling.main(["--sizes", "1,10", "--steps-scale", "0.0005",
                               "--no-liggghts"]) == 0
    rows = [line for line in capsys.readouterr().out.splitlines()
            if re.match(r"\| \d+ \|", line)]
    assert [row.split("|")[1:4] for row in rows] == [[" 1 ", " 10 ", " 1 "],
                                                       [" 10 ", " 5 ", " 21 "]]


@pytest.mark.parametrize("sizes", ["9513", "ten", "1,3"])
def test_an_unknown_size_is_refused_with_the_sizes(sizes: str,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    """A usage error naming the sizes there are, not a KeyError traceback."""
    with pytest.raises(SystemExit) as stop:
        bench_scaling.main(["--sizes", sizes, "--no-liggghts"])
    assert stop.value.code == 2
    assert "is not one of the sizes 1, 10, 100, 1000, 10000" in capsys.readouterr().err
