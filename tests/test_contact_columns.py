"""``epsd3.dem.contacts.put_cols`` and ``add_cols``: NumPy's ``a[:, idx] = v`` and
``a[:, idx] += v``, element for element, on either side of the row-by-row threshold; and
``accumulate_cols``: segments of repeating columns added one after the other."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from epsd3.dem.contacts import ROWWISE_COLUMNS, accumulate_cols, add_cols, put_cols


@given(n=st.integers(1, 3 * ROWWISE_COLUMNS), rows=st.integers(1, 7),
       seed=st.integers(0, 2**32 - 1), data=st.data())
def test_same_elements_as_the_2d_fancy_forms(n: int, rows: int, seed: int,
                                            data: st.DataObject) -> None:
    rng = np.random.default_rng(seed)
    m = data.draw(st.integers(0, n))
    a = rng.normal(size=(rows, n))
    idx = np.sort(rng.choice(n, m, replace=False))
    v = rng.normal(size=(rows, m))
    want, got = a.copy(), a.copy()
    want[:, idx] = v
    put_cols(got, idx, v)
    assert np.array_equal(want.view(np.int64), got.view(np.int64))
    want[:, idx] += v
    add_cols(got, idx, v)
    assert np.array_equal(want.view(np.int64), got.view(np.int64))


@pytest.mark.parametrize("m", [ROWWISE_COLUMNS - 1, ROWWISE_COLUMNS])
def test_a_view_of_a_larger_array_is_written_in_place(m: int) -> None:
    base = np.zeros((4, 3 * m))
    put_cols(base[1:4], np.arange(m), np.ones((3, m)))
    assert base[0].sum() == 0.0 and base[1:, :m].all() and not base[1:, m:].any()


@given(n=st.integers(1, 2 * ROWWISE_COLUMNS), walls=st.integers(1, 6),
       seed=st.integers(0, 2**32 - 1))
def test_accumulate_adds_segment_after_segment(n: int, walls: int, seed: int) -> None:
    """Each wall's distinct particles, the walls' segments one after the other (a particle
    at two walls repeats): the bits of one ``add_cols`` per segment, in segment order."""
    rng = np.random.default_rng(seed)
    segments = [np.sort(rng.choice(n, rng.integers(0, n + 1), replace=False))
                for _ in range(walls)]
    values = [rng.normal(size=(3, t.size)) * 10.0 ** rng.integers(-8, 8) for t in segments]
    a = rng.normal(size=(3, n))
    want, got = a.copy(), a.copy()
    for t, v in zip(segments, values, strict=True):
        add_cols(want, t, v)
    accumulate_cols(got, np.concatenate(segments), np.concatenate(values, axis=1))
    assert np.array_equal(want.view(np.int64), got.view(np.int64))
