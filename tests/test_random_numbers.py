"""LIGGGHTS' random-number generators, number for number.

The stored numbers are LIGGGHTS 3.8.0's own, from ``tests/data/random_numbers/in.random_numbers``
(``print`` of equal-style ``random()``/``normal()``, written with ``%.15g``, and a dump of
``displace_atoms random`` positions and an atom-style ``random()``, written with ``%.17g``);
the live test re-runs that deck. Equality is exact (``%.17g`` round-trips a double) or to the
15 significant digits ``print`` writes.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from epsd3.liggghts.random_numbers import Marsaglia, ParkMiller

DECK = "in.random_numbers"

#: ``print "R ${r} ..."``: equal-style random(0,1,32452843), four evaluations.
PRINTED_R = "0.106417179107666 0.962785542011261 0.726776421070099 0.00769221782684326"
#: ``print "G ${g} ..."``: normal(0,1,49979687) after them; the equal-style generator is shared,
#: so its seed is the first random()'s and the gaussians continue the same stream.
PRINTED_G = ("0.435218241799727 0.289422062735299 -0.595790222189982 0.379355691312373 "
             "-1.83023268888259")
#: The dump: id, x y z after ``displace_atoms all random 0.01 0.02 0.03 15485863``, and the
#: atom-style ``random(0,1,67867967)`` of each atom.
DUMP = """\
1 0.10306945150395365 0.21654285389769026 0.29361818771977821 0.38182687759399414
2 0.70611816357640456 0.26595045726557748 0.49900289384136109 0.13143765926361084
3 0.39346963424397152 0.90828547685792926 0.62101432682527891 0.07227170467376709
"""
START = [(0.1, 0.2, 0.3), (0.7, 0.25, 0.5), (0.4, 0.9, 0.6)]


def _printed(values) -> str:
    return " ".join(f"{v:.15g}" for v in values)


def _expected_dump() -> str:
    park = ParkMiller(1)
    atom_random = Marsaglia(67867967)
    rows = []
    for tag, point in enumerate(START, start=1):
        park.reset_from(15485863, point)
        moved = [x + 2.0 * (park.uniform() - 0.5) * d
                 for x, d in zip(point, (0.01, 0.02, 0.03), strict=True)]
        rows.append(" ".join([str(tag), *(f"{x:.17g}" for x in moved),
                              f"{atom_random.uniform():.17g}"]))
    return "\n".join(rows) + "\n"


def test_marsaglia_uniform_and_shared_gaussian_stream():
    rng = Marsaglia(32452843)
    assert _printed(rng.uniform() for _ in range(4)) == PRINTED_R
    assert _printed(rng.gaussian() for _ in range(5)) == PRINTED_G


def test_park_miller_reset_from_point_is_liggghts_displace_atoms():
    assert _expected_dump() == DUMP


def test_park_miller_minimal_standard_check_value():
    # Park and Miller (1988): from seed 1, the 10,000th state is 1,043,618,065.
    rng = ParkMiller(1)
    for _ in range(10000):
        rng.uniform()
    assert rng.seed == 1043618065


@given(st.integers(1, 2**31 - 2))
def test_park_miller_stays_in_open_unit_interval(seed):
    rng = ParkMiller(seed)
    values = [rng.uniform() for _ in range(50)]
    assert all(0.0 < v < 1.0 for v in values)


@given(st.integers(1, 900000000))
def test_marsaglia_stays_in_unit_interval(seed):
    rng = Marsaglia(seed)
    assert all(0.0 <= rng.uniform() < 1.0 for _ in range(50))


def test_gaussian_returns_the_kept_second_deviate_then_draws_again():
    a, b = ParkMiller(15485863), ParkMiller(15485863)
    first, second = a.gaussian(), a.gaussian()
    assert (first, second) != (a.gaussian(), a.gaussian())
    # the pair is computed once: the second call draws no uniform numbers
    b.gaussian()
    state = b.seed
    b.gaussian()
    assert b.seed == state


@pytest.mark.parametrize("seed", [0, -5, 2**31 - 1])
def test_park_miller_refuses_invalid_seeds(seed):
    with pytest.raises(ValueError, match="Invalid seed for Park"):
        ParkMiller(seed)


@pytest.mark.parametrize("seed", [0, 900000001])
def test_marsaglia_refuses_invalid_seeds(seed):
    with pytest.raises(ValueError, match="Invalid seed for Marsaglia"):
        Marsaglia(seed)


@pytest.mark.liggghts
def test_live_liggghts_draws_the_same_numbers(tmp_path):
    data = Path(__file__).parent / "data" / "random_numbers"
    shutil.copy(data / DECK, tmp_path / DECK)
    out = subprocess.run([shutil.which("liggghts") or "liggghts", "-in", DECK, "-echo", "none"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=120, check=True)
    printed = dict(re.findall(r"^(R|G) (.*)$", out.stdout, flags=re.MULTILINE))
    assert printed == {"R": PRINTED_R, "G": PRINTED_G}
    rows = (tmp_path / "atoms.dump").read_text().splitlines()[9:]
    assert "\n".join(r.strip() for r in rows) + "\n" == DUMP


@pytest.mark.parametrize("seed", [1, 3012211, 15485863, 2147483646])
def test_park_miller_uniforms_and_skip_are_the_scalar_draws(seed: int) -> None:
    """``uniforms(n)`` gives the n numbers of n ``uniform()`` calls, bit for bit, and leaves
    the same state; ``skip(n)`` the state after them."""
    one, many, skipped = ParkMiller(seed), ParkMiller(seed), ParkMiller(seed)
    for n in (1, 2, 3, 7, 64, 1000):
        scalar = np.array([one.uniform() for _ in range(n)])
        assert np.array_equal(many.uniforms(n), scalar)
        skipped.skip(n)
        assert many.seed == one.seed == skipped.seed
    assert many.uniforms(0).size == 0 and many.seed == one.seed
