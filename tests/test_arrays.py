"""stitchmesh.arrays: each step equals the numpy expression it stands for."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from stitchmesh.arrays import (
    cell_boxes,
    column_bounds,
    concatenated_ranges,
    member,
    row_max,
    sorted_unique,
    split_at,
)

integers = arrays(np.int64, st.integers(0, 40), elements=st.integers(-20, 20))
tall = arrays(np.float64, st.tuples(st.integers(1, 30), st.integers(1, 4)),
              elements=st.floats(-1e6, 1e6))


@settings(max_examples=60, deadline=None)
@given(integers)
def test_sorted_unique_is_np_unique(values):
    assert np.array_equal(sorted_unique(values), np.unique(values))


@settings(max_examples=60, deadline=None)
@given(integers, arrays(np.int64, st.integers(1, 40), elements=st.integers(-20, 20)))
def test_member_is_np_isin(values, pool):
    assert np.array_equal(member(values, pool), np.isin(values, pool))


def test_member_of_packed_keys():
    keys = np.array([(1, 2), (3, 4)], dtype=[("a", "<i8"), ("b", "<i8")]).view("V16").ravel()
    assert member(keys, keys[:1]).tolist() == [True, False]


@settings(max_examples=60, deadline=None)
@given(integers, st.lists(st.integers(0, 40), max_size=6))
def test_split_at_is_np_split(values, cuts):
    cuts = np.sort(np.minimum(cuts, len(values))).astype(np.intp)
    pieces, expected = split_at(values, cuts), np.split(values, cuts)
    assert len(pieces) == len(expected)
    assert all(np.array_equal(a, b) for a, b in zip(pieces, expected, strict=True))


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.integers(-50, 50), st.integers(0, 6)), max_size=8))
def test_concatenated_ranges_are_the_aranges(runs):
    starts = np.array([s for s, _ in runs], dtype=np.int64)
    lengths = np.array([length for _, length in runs], dtype=np.int64)
    expected = [i for s, length in runs for i in range(s, s + length)]
    assert concatenated_ranges(starts, lengths).tolist() == expected


@settings(max_examples=60, deadline=None)
@given(tall)
def test_column_bounds_and_row_max_are_the_reductions(values):
    low, high = column_bounds(values)
    assert np.array_equal(low, values.min(axis=0))
    assert np.array_equal(high, values.max(axis=0))
    assert np.array_equal(row_max(values), values.max(axis=1))


@settings(max_examples=40, deadline=None)
@given(tall, st.data())
def test_cell_boxes_are_the_boxes_of_the_cells_nodes(points, data):
    cells = data.draw(arrays(np.intp, st.tuples(st.integers(0, 10), st.integers(1, 8)),
                             elements=st.integers(0, len(points) - 1)))
    lower, upper = cell_boxes(points, cells)
    assert lower.shape == upper.shape == (len(cells), points.shape[1])
    assert np.array_equal(lower, points[cells].min(axis=1))
    assert np.array_equal(upper, points[cells].max(axis=1))
