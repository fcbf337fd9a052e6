"""Array steps that numpy offers only slowly here: sorted distinct values, membership,
ranges, views of pieces, and reductions along a short axis.

numpy reduces the short axis of a tall array, ``a.min(axis=0)`` of (n, 3) points or
``a.max(axis=1)`` of (k, 4) facets, some 10x slower than a loop over its few columns;
``np.unique`` and ``np.isin`` hash or sort more than a sort-based step needs.
"""

from __future__ import annotations

from itertools import pairwise

import numpy as np

__all__ = ["cell_boxes", "column_bounds", "concatenated_ranges", "member", "row_max",
           "sorted_unique", "split_at"]


def sorted_unique(values: np.ndarray) -> np.ndarray:
    """The distinct values of an integer array, increasing (a sort, no hashing)."""
    values = np.asarray(values).ravel()
    if values.size < 2 or (values[1:] > values[:-1]).all():
        return values
    ordered = np.sort(values)
    keep = np.ones(len(ordered), dtype=bool)
    keep[1:] = ordered[1:] != ordered[:-1]
    return ordered[keep]


def member(values: np.ndarray, pool: np.ndarray) -> np.ndarray:
    """``np.isin(values, pool)`` by a sort of `pool` and a binary search (faster here)."""
    if values.dtype.kind == "V":  # the packed keys of very large meshes
        return np.isin(values, pool)
    ordered = np.sort(pool)
    at = np.minimum(np.searchsorted(ordered, values), len(ordered) - 1)
    return ordered[at] == values


def split_at(values: np.ndarray, cuts: np.ndarray) -> list[np.ndarray]:
    """``np.split(values, cuts)`` ((k, ...) array, (p,) increasing cuts): the p + 1 pieces
    as views, without numpy's per-piece overhead (more than thousands of small pieces cost)."""
    bounds = [0, *np.asarray(cuts).tolist(), len(values)]
    return [values[low:high] for low, high in pairwise(bounds)]


def concatenated_ranges(starts: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """The concatenation of ``arange(s, s + l)`` for each start and length: (sum(l),) ints."""
    ends = np.cumsum(lengths)
    return np.arange(int(lengths.sum())) - np.repeat(ends - lengths - starts, lengths)


def column_bounds(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``values.min(axis=0), values.max(axis=0)`` of a tall (k, c) array with few columns
    (k > 0), a column at a time: two (c,) arrays."""
    return (np.array([column.min() for column in values.T]),
            np.array([column.max() for column in values.T]))


def row_max(values: np.ndarray) -> np.ndarray:
    """``values.max(axis=1)`` of a (k, c) array (c > 0), a column at a time: (k,)."""
    highest = values[:, 0].copy()
    for column in values.T[1:]:
        np.maximum(highest, column, out=highest)
    return highest


def cell_boxes(points: np.ndarray, cells: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The lower and upper corners of the box of each cell's nodes, node by node.

    Parameters
    ----------
    points : (n, d) float ndarray
    cells : (m, c) int ndarray
        The nodes whose box is wanted (c > 0), e.g. a cell's corners.

    Returns
    -------
    lower, upper : (m, d) float ndarrays
    """
    lower = points[cells[:, 0]]
    upper = lower.copy()
    for column in cells.T[1:]:
        node = points[column]
        np.minimum(lower, node, out=lower)
        np.maximum(upper, node, out=upper)
    return lower, upper
