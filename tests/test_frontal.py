"""Tests of the numpy pieces of the frontal search (stitchmesh.renumbering._levels)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from stitchmesh.renumbering import _levels
from stitchmesh.topology import symmetric_pattern


@settings(max_examples=30, deadline=None)
@given(st.integers(1, 30), st.floats(0.0, 0.3), st.integers(0, 2**32 - 1),
       st.lists(st.integers(0, 29), min_size=1, max_size=12))
def test_row_gather_is_scipys_row_indexing(n, density, seed, rows):
    upper = sp.random(n, n, density=density, random_state=seed, format="csr")
    graph = symmetric_pattern(upper + upper.T)
    rows = np.array([r % n for r in rows], dtype=np.intp)
    expected = graph[rows]
    lengths, neighbours = _levels.row_gather(graph, rows)
    np.testing.assert_array_equal(lengths, np.diff(expected.indptr))
    np.testing.assert_array_equal(neighbours, expected.indices)


@pytest.mark.parametrize("dim", [2, 3])
def test_packed_squared_distances_are_the_float32_ones(dim):
    # of the points scaled by the power of two that brings the largest below 1
    rng = np.random.default_rng(dim)
    points = rng.normal(size=(50, dim)) * 1e3
    scaled = np.ldexp(points, -int(np.frexp(np.abs(points).max())[1]))
    graph = sp.csr_matrix(np.ones((50, 50), dtype=np.int8))
    component = _levels.Component(np.arange(50), graph, points)
    nodes, front = rng.integers(0, 50, 200), rng.integers(0, 50, 7)
    rows = rng.integers(0, 7, 200)
    got = component.squared_distances(nodes, front, rows).view(np.float32)
    step = scaled.astype(np.float32)[nodes] - scaled.astype(np.float32)[front[rows]]
    expected = (step * step).sum(axis=1, dtype=np.float32)
    np.testing.assert_allclose(got, expected, rtol=1e-6)


def test_nothing_private_of_another_package_is_imported_by_the_renumbering():
    import ast
    from pathlib import Path

    for path in Path(_levels.__file__).parent.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.level == 0:
                names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            else:
                continue
            for name in names:
                assert not any(part.startswith("_") and not part.endswith("__")
                               for part in name.split(".")), (
                    f"{path.name} imports {name}")
