"""Tests of stitchmesh.composition_inside: the search for parts whose boxes overlap."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from stitchmesh.composition_inside import overlapping_boxes


def _brute_force(lower, upper):
    return {(i, j) for i in range(len(lower)) for j in range(i + 1, len(lower))
            if ((lower[i] < upper[j]) & (lower[j] < upper[i])).all()}


@settings(max_examples=80, deadline=None)
@given(st.integers(2, 3).flatmap(lambda dim: st.tuples(
    arrays(np.int64, st.tuples(st.integers(1, 40), st.just(dim)), elements=st.integers(0, 6)),
    arrays(np.int64, st.tuples(st.integers(1, 40), st.just(dim)), elements=st.integers(-1, 5)),
    st.sampled_from([1.0, 1e-3, 0.37]), st.sampled_from([0.0, 1e5]))))
def test_overlapping_boxes_are_the_pairs_whose_interiors_overlap(case):
    # boxes on a grid (touching, sharing faces, nested, of many sizes, some empty),
    # scaled and moved far from the origin
    corners, extents, scale, shift = case
    count = min(len(corners), len(extents))
    lower = corners[:count] * scale + shift
    upper = (corners[:count] + extents[:count]) * scale + shift
    pairs = overlapping_boxes(lower, upper)
    assert pairs.shape[1] == 2 and pairs.dtype.kind == "i"
    assert [tuple(pair) for pair in pairs.tolist()] == sorted(_brute_force(lower, upper))


def test_a_grid_of_touching_boxes_has_no_overlapping_pair():
    cells = np.stack(np.meshgrid(*[np.arange(n) for n in (10, 10, 20)], indexing="ij"),
                     axis=-1).reshape(-1, 3).astype(float)
    shrink = 1e-3
    assert len(overlapping_boxes(cells + shrink, cells + 1 - shrink)) == 0
    # grown a little, each box overlaps its 26 neighbours (fewer at the sides)
    grown = overlapping_boxes(cells - shrink, cells + 1 + shrink)
    apart = np.abs(cells[:, None] - cells[None]).max(axis=2)
    expected = np.argwhere(np.triu(apart == 1))
    assert np.array_equal(grown, expected)
