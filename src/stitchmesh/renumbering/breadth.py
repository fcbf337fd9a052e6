"""Frontal numberings by scipy's compiled breadth-first search (see :mod:`.search`).

:class:`BreadthFirst` numbers a component front by front from an initial front in one
compiled call: by each node's first numbered neighbour (the screening of a large
component), or, through the cells, in the paper's order of discovery (``"found"``).
"""

from __future__ import annotations

from bisect import bisect_left

import numpy as np
import scipy.sparse as sp

from ._levels import Component, inverse_permutation, row_gather

__all__ = ["BreadthFirst"]


class BreadthFirst:
    """Frontal numberings of a component by scipy's compiled breadth-first search.

    The graph gets one more node whose only neighbours are an initial front's, in the
    front's order: the search from it numbers the front first, then front after front,
    each new front's nodes by their first numbered neighbour, then by node number. The
    arrays are made once per component; each front only writes its row.

    With `walk` (a component with cells and their incidence), the search runs on the
    graph of the nodes and the cells instead: a node's row lists its cells in increasing
    order, a cell's row its nodes in local order. Its nodes then come out in the paper's
    order (``"found"``: each new front's nodes by the first visit of the walk through the
    previous front's nodes in order, their cells in order, each cell's nodes in local
    order; see :class:`._levels.Run`), the whole walk in one compiled call.
    """

    def __init__(self, comp: Component, most: int, walk: bool = False):
        self.n, self.walk = comp.n, walk
        if walk:  # nodes 0 .. n - 1, then the cells
            indptr, flat = comp.incidence
            m, nu = comp.cells.shape
            self.size, self.nnz, entries = comp.n + m, len(flat) + m * nu, len(flat)
        else:
            self.size, self.nnz = comp.n, len(comp.indices)
        itype = np.int32 if max(self.nnz + most, self.size + 1) < 2**31 else np.int64
        self.indices = np.empty(self.nnz + most, dtype=itype)
        self.indptr = np.empty(self.size + 2, dtype=itype)
        if walk:
            np.floor_divide(flat, nu, out=self.indices[:entries], casting="unsafe")
            self.indices[:entries] += comp.n
            self.indices[entries:self.nnz] = comp.cells.ravel()
            self.indptr[:comp.n + 1] = indptr
            self.indptr[comp.n + 1:-1] = np.arange(entries + nu, self.nnz + 1, nu)
        else:
            self.indices[:self.nnz] = comp.indices
            self.indptr[:-1] = comp.indptr
        self.indptr[-1] = self.nnz
        self.data = np.ones(self.nnz + most)  # float64: scipy's search takes it without a copy
        self.widest = 0

    def number(self, comp: Component, start: np.ndarray, limit: float = np.inf):
        """The numbering from `start` (local nodes, in order): (order new -> local,
        bandwidth, profile), or None if it misses nodes; `widest` is then set to the
        number of nodes of its widest front after the first (or of its first front at
        least `limit` wide), which no numbering front by front from `start` is narrower
        than.

        A node after the front has its smallest numbered neighbour in the front before
        its own: the one the search found it from (its predecessor; in a walk, the
        predecessor of the cell that found it), so the bandwidth and profile come from
        the predecessors, and the front's own rows.
        """
        from scipy.sparse.csgraph import breadth_first_order  # (on first use: see topology)

        end = self.nnz + len(start)
        self.indices[self.nnz:end] = start
        self.indptr[-1] = end
        linked = sp.csr_matrix((self.data[:end], self.indices[:end], self.indptr),
                               shape=(self.size + 1, self.size + 1), copy=False)
        order, predecessors = breadth_first_order(linked, self.size, directed=True,
                                                  return_predecessors=True)
        order = order[1:]
        if self.walk:
            order = order[order < self.n]
        if len(order) != self.n:
            return None
        new = inverse_permutation(order)
        after = order[len(start):]
        found_by = np.take(predecessors, after)
        if self.walk:
            found_by = np.take(predecessors, found_by)
        origins = np.take(new, found_by)
        gaps = np.arange(len(start), self.n) - origins
        lengths, neighbours = row_gather(comp.graph, start)
        lowest = np.minimum.reduceat(np.take(new, neighbours), np.cumsum(lengths) - lengths)
        inner = np.maximum(np.arange(len(start)) - lowest, 0)
        band = int(max(gaps.max(initial=0), inner.max(initial=0)))
        self.widest = _widest_level(origins, len(start), limit)
        return order, band, int(gaps.sum() + inner.sum())


def _widest_level(origins: np.ndarray, first: int, limit: float) -> int:
    """The number of nodes of the widest front after the first, or of the first front
    at least `limit` wide, of a breadth-first numbering whose nodes after the first
    `first` were found from the numbers `origins` (non-decreasing).

    Front k + 1 ends where the nodes found from front k end: one bisection per front
    (on a memoryview: a few times faster than numpy's, per call, on these sizes).
    """
    view = memoryview(np.ascontiguousarray(origins, dtype=np.int64))
    end = first + len(origins)
    low, high, widest = 0, first, 0
    while high < end and widest < limit:
        low, high = high, first + bisect_left(view, high)
        widest = max(widest, high - low)
    return widest
