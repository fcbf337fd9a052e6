"""Tests of the compiled pieces of the frontal search (stitchmesh.frontal)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from stitchmesh import frontal
from stitchmesh.topology import symmetric_pattern


# -- the compiled pieces of the search ---------------------------------------------------
@settings(max_examples=30, deadline=None)
@given(st.integers(1, 30), st.floats(0.0, 0.3), st.integers(0, 2**32 - 1),
       st.lists(st.integers(0, 29), min_size=1, max_size=12))
def test_row_gather_is_scipys_row_indexing(n, density, seed, rows):
    module = frontal
    upper = sp.random(n, n, density=density, random_state=seed, format="csr")
    graph = symmetric_pattern(upper + upper.T)
    rows = np.array([r % n for r in rows], dtype=np.intp)
    expected = graph[rows]
    for gather in (module._row_gather, module._public_row_gather):  # chosen, fallback
        lengths, neighbours = gather(graph, rows)
        np.testing.assert_array_equal(lengths, np.diff(expected.indptr))
        np.testing.assert_array_equal(neighbours, expected.indices)


@pytest.mark.parametrize("dim", [2, 3])
def test_packed_squared_distances_are_the_float32_ones(dim):
    module = frontal
    rng = np.random.default_rng(dim)
    points = rng.normal(size=(50, dim)) * 1e3
    graph = sp.csr_matrix(np.ones((50, 50), dtype=np.int8))
    component = module._Component(np.arange(50), graph, points)
    nodes, front = rng.integers(0, 50, 200), rng.integers(0, 50, 7)
    rows = rng.integers(0, 7, 200)
    got = component.squared_distances(nodes, front, rows).view(np.float32)
    step = points.astype(np.float32)[nodes] - points.astype(np.float32)[front[rows]]
    expected = (step * step).sum(axis=1, dtype=np.float32)
    np.testing.assert_allclose(got, expected, rtol=1e-6)
