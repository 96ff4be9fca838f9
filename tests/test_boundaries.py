"""``boundary p|f|s|m`` as LIGGGHTS 3.8.0 has them (issue 10, item 2).

A periodic shear cell (x and y periodic, 64 spheres, a moving lid) and the 400-sphere pile
in shrink-wrapped boxes (``s s s``, ``m m m``) are compared with LIGGGHTS' dumps, stored
(``tests/make_boundary_data.py``) and live: the contract is 1e-12 of each column's range
(float64 round-off of a chaotic granular run over 6000 steps; measured: 0, identical bits).
The rules themselves (``Domain::pbc``, ``reset_box``, ``Comm::borders``) are checked on
small cases.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from epsd3.dem.checkpoint import load_checkpoint, save_checkpoint
from epsd3.dem.domain import Domain
from epsd3.dem.model import ContactModel
from epsd3.dem.neighbors import NeighborSettings
from epsd3.dem.ordering import LocalOrder
from epsd3.dem.particles import Particles
from epsd3.dem.simulation import Simulation
from epsd3.errors import InputError, ParseError
from epsd3.liggghts.script import run_script
from epsd3.material.properties import PropertyRegistry
from epsd3.testing.reference_case import reference
from make_boundary_data import (
    OUT,
    SHEAR_DECK,
    pile_deck,
    read_boxes,
    run_liggghts,
    shear_local_deck,
)
from make_order_data import OUT as ORDER
from make_order_data import read_dump

LIGGGHTS = shutil.which("liggghts")
#: Largest deviation from LIGGGHTS per column, relative to the column's range.
TOLERANCE = 1e-12
CASES = {"shear_cell": (SHEAR_DECK, (), "shear.dump"),
         "pile_sss": (pile_deck("s s s"), (ORDER / "pile.data",), "pile.dump"),
         "pile_mmm": (pile_deck("m m m"), (ORDER / "pile.data",), "pile.dump")}


def _epsd3(tmp_path: Path, case: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    deck, files, dump = CASES[case]
    for f in files:
        shutil.copy(f, tmp_path)
    (tmp_path / "in.deck").write_text(deck)
    with open(tmp_path / "log.txt", "w") as log:
        run_script(tmp_path / "in.deck", log=log)
    return (*read_dump(tmp_path / dump), read_boxes(tmp_path / dump))


def _deviation(got: np.ndarray, want: np.ndarray) -> float:
    scale = np.ptp(want, axis=(0, 1))
    scale[scale == 0] = 1.0
    return float((np.abs(got - want).max(axis=(0, 1)) / scale).max())


@pytest.mark.parametrize("case", sorted(CASES))
def test_matches_stored_liggghts_dumps(tmp_path: Path, case: str) -> None:
    with np.load(OUT / f"{case}.npz") as ref:
        step, frames = ref["step"], ref["frames"]
        boxes = ref.get("boxes")
    got_step, got, got_boxes = _epsd3(tmp_path, case)
    assert np.array_equal(got_step, step)
    assert _deviation(got, frames) <= TOLERANCE
    if boxes is not None:  # the shrink-wrapped box, as the dump prints it (%g)
        assert np.allclose(got_boxes, boxes, rtol=1e-5, atol=0.0)


def test_contact_dump_across_the_periodic_boundary_is_liggghts_file(tmp_path: Path) -> None:
    """``dump local`` of ``compute pair/gran/local`` and an unsorted ``dump custom`` of the
    shear cell: LIGGGHTS' files byte for byte (one row per contact across the boundary,
    positions remapped into the box, the images' half-step velocities in the forces)."""
    (tmp_path / "in.deck").write_text(shear_local_deck())
    with open(tmp_path / "log.txt", "w") as log:
        run_script(tmp_path / "in.deck", log=log)
    for name in ("shear_local.dump", "shear_unsorted.dump"):
        assert (tmp_path / name).read_text() == (OUT / name).read_text(), name
    rows = [line.split() for line in (OUT / "shear_local.dump").read_text().splitlines()]
    assert any(len(r) == 18 and r[8] == "1" for r in rows)  # contacts across the boundary


def test_the_shear_cell_crosses_the_periodic_boundary() -> None:
    """The stored run is a test of periodic images: atoms wrap and contacts cross."""
    with np.load(OUT / "shear_cell.npz") as ref:
        frames = ref["frames"]
    ix = frames[-1][:, 16]
    assert np.abs(ix).sum() >= 1
    xu = frames[-1][:, 19]
    assert np.array_equal(xu, frames[-1][:, 1] + ix * 0.0196)


@pytest.mark.liggghts
@pytest.mark.skipif(LIGGGHTS is None, reason="liggghts is not on PATH")
@pytest.mark.parametrize("case", ["shear_cell", "pile_sss"])
@pytest.mark.slow  # a live rerun of what a stored twin checks in the default suite
def test_matches_liggghts_live(tmp_path: Path, case: str) -> None:
    assert LIGGGHTS is not None
    deck, files, dump = CASES[case]
    step, want, boxes = run_liggghts(LIGGGHTS, deck, files, dump)
    got_step, got, got_boxes = _epsd3(tmp_path, case)
    assert np.array_equal(got_step, step)
    assert _deviation(got, want) <= TOLERANCE
    assert np.allclose(got_boxes, boxes, rtol=1e-5, atol=0.0)


@pytest.mark.parametrize("deck", ["in.periodic_lattice", "in.processors_two"])
def test_public_pattern_decks_run_or_stop_as_liggghts(tmp_path: Path, deck: str) -> None:
    src = Path(__file__).parent / "data" / "decks" / deck
    shutil.copy(src, tmp_path)
    with open(tmp_path / "log", "w") as log:
        if deck == "in.processors_two":  # boundary m m m is read; the processor grid stops
            with pytest.raises(ParseError, match="Specified processors != physical"):
                run_script(tmp_path / deck, log=log)
            return
        result = run_script(tmp_path / deck, log=log)
    assert result.step == 100
    if LIGGGHTS is not None:  # the thermo rows are LIGGGHTS' own
        done = subprocess.run([LIGGGHTS, "-in", deck, "-log", "none"], cwd=tmp_path,
                              capture_output=True, text=True, check=True)
        ke = [float(line.split()[2]) for line in done.stdout.splitlines()
              if line.split()[:1] in (["0"], ["50"], ["100"]) and len(line.split()) == 4]
        assert ke == [float(f"{v:.8g}") for v in result.thermo[0].column("ke")]  # %.8g


# ----------------------------------------------------------------------------- the rules
def test_pbc_wraps_with_image_flags_and_clamps_at_lo() -> None:
    dom = Domain.create(np.zeros(3), np.ones(3), "ppppff")
    x = np.array([[-0.25, 1.0, 0.5, -1e-17], [0.5, 1.5, -0.5, 0.5], [2.0, 0.5, 0.5, 0.5]])
    image = np.zeros((3, 4), np.int64)
    dom.pbc(x, image)
    assert x[0].tolist()[:3] == [0.75, 0.0, 0.5] and x[1].tolist()[:3] == [0.5, 0.5, 0.5]
    assert image[0].tolist() == [-1, 1, 0, 0] and image[1].tolist() == [0, 1, -1, 0]
    assert 0.0 <= x[0, 3] < 1.0  # -1e-17 + 1 rounds to 1.0 = hi: back to lo (MAX(x, lo))
    assert x[2, 0] == 2.0 and image[2, 0] == 0  # z is fixed: nothing wraps there


def test_shrink_wrap_follows_the_atoms_and_m_keeps_the_initial_box() -> None:
    x = np.array([[0.2, 0.4], [0.2, 0.4], [-1.0, 3.0]])
    s = Domain.create(np.zeros(3), np.ones(3), "ssssss")
    assert s.lo[0] == -1e-4 and s.hi[0] == 1.0 + 1e-4  # set_initial_box: out by small
    s.reset_box(x)
    assert s.lo.tolist() == [0.2 - 1e-4, 0.2 - 1e-4, -1.0 - 1e-4]
    assert s.hi.tolist() == [0.4 + 1e-4, 0.4 + 1e-4, 3.0 + 1e-4]
    m = Domain.create(np.zeros(3), np.ones(3), "mmmmmm")
    m.reset_box(x)
    assert m.lo.tolist() == [0.0, 0.0, -1.0 - 1e-4] and m.hi.tolist() == [1.0, 1.0, 3.0 + 1e-4]
    assert not m.lost(x).any() and Domain.create(np.zeros(3), np.ones(3)).lost(x)[2].all()


def test_ghosts_follow_comm_borders() -> None:
    dom = Domain.create(np.zeros(3), np.full(3, 10.0), "ppppff")
    x = np.array([[0.5, 9.5, 5.0], [0.5, 5.0, 9.6], [5.0, 5.0, 5.0]])
    radius = np.full(3, 0.5)
    g = dom.ghosts(x, radius, cutghost=1.0, skin=0.1)  # slab 0.55 + R from each side
    # x: atom 0 near lo (image +x), atom 1 near hi (image -x); y: atoms 0 and 2, then the
    # x image of atom 0 near lo (+y), atom 2 near hi (-y)
    assert g.owner.tolist() == [0, 1, 0, 0, 2]
    assert g.shift.T.tolist() == [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [1, 1, 0], [0, -1, 0]]
    assert np.array_equal(g.positions(x, dom.prd)[:, 3], [10.5, 10.5, 5.0])
    with pytest.raises(InputError, match="periodic box length"):
        dom.ghosts(x, radius, cutghost=10.0, skin=0.1)


def _periodic_cube() -> Simulation:
    """27 overlapping spheres moving about in a box periodic in x, y and z."""
    rng = np.random.default_rng(7)
    grid = (np.arange(3) + 0.5) * 0.0049
    x = np.array(np.meshgrid(grid, grid, grid, indexing="ij")).reshape(3, -1)
    p = Particles.spheres(x, rng.uniform(0.0024, 0.0026, 27), density=2500.0,
                          v=rng.normal(0.0, 0.1, (3, 27)) + np.array([[0.8], [0.5], [0.0]]))
    reg = PropertyRegistry.from_liggghts(reference("pile_small_epsd3").deck_path)
    dom = Domain.create(np.zeros(3), np.full(3, 3 * 0.0049), "pppppp")
    return Simulation(p, reg, ContactModel(), dt=1e-5, neighbor=NeighborSettings(skin=0.0005),
                      order=LocalOrder(27), domain=dom)


def test_a_periodic_run_resumes_from_a_checkpoint_bit_for_bit(tmp_path: Path) -> None:
    whole = _periodic_cube()
    whole.run(600, guard=False)
    first = _periodic_cube()
    first.run(300, guard=False)
    save_checkpoint(first, tmp_path / "half.npz")
    second = _periodic_cube()
    load_checkpoint(second, tmp_path / "half.npz")
    second.run(300, setup=False, guard=False)
    assert whole.pairs.ghost.size and np.abs(whole.particles.image).sum()  # it crossed
    for name in ("x", "v", "omega", "force", "torque", "image"):
        assert np.array_equal(getattr(second.particles, name), getattr(whole.particles, name))
