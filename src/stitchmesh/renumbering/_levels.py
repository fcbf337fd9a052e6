"""The level structures and runs of the frontal search (see :mod:`.search`).

:class:`Component` holds one connected component in local numbers; :class:`Sweep` is
the breadth-first level structure from one initial front, shared by its runs in every
order; :class:`Run` numbers the levels of a sweep in one order, one front at a time.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..arrays import concatenated_ranges
from .fronts import Front
from .options import LOOKAHEAD, SearchOptions

__all__ = ["Component", "DeferredStart", "Run", "Sweep", "inverse_permutation", "local_stats",
           "row_gather"]

_UNSEEN = np.iinfo(np.int64).max // 64
"""A cell not visited yet by the paper's walk (times the nodes per cell, still an int64)."""




def row_gather(graph: sp.csr_matrix, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The concatenated rows `rows` of a CSR matrix: (len(rows),) lengths and their indices.

    What ``graph[rows]`` gives as ``(diff(indptr), indices)``, without building the
    matrix (and its checks): the neighbour lists of every front are gathered so.
    """
    starts = np.take(graph.indptr, rows)
    lengths = np.take(graph.indptr, rows + 1) - starts
    return lengths, np.take(graph.indices, concatenated_ranges(starts, lengths))


def _pack(points) -> np.ndarray:
    """Coordinates as float32, one record per node: (n,) complex64 or complex128.

    The records are 2 or 4 float32 (zero padded), viewed as one complex number
    so that numpy gathers each node's coordinates in one step. The coordinates are
    first scaled by the power of two that brings the largest below 1 (exactly, so
    distances compare as they do unscaled), so float32 and their squared distances
    neither overflow nor vanish on bodies far from the origin or very large or small.
    """
    points = np.asarray(points, dtype=np.float64)
    largest = float(np.abs(points).max(initial=0.0))
    if 0.0 < largest < np.inf:
        points = np.ldexp(points, -int(np.frexp(largest)[1]))
    width = 2 if points.shape[1] <= 2 else 4
    packed = np.zeros((len(points), width), dtype=np.float32)
    packed[:, : points.shape[1]] = points
    return packed.view(np.complex64 if width == 2 else np.complex128).ravel()


class Component:
    """One connected component in local numbering: its graph and, for meshes, cells.

    `points` (optional, (nc, dim) floats) are the nodes' coordinates, for the
    ``"nearest"`` order (kept as float32, enough to rank the neighbours of a
    node by distance, and packed so that one gather fetches a node's
    coordinates: see :func:`_pack`); `cells` and `incidence` (optional, see
    :func:`_incidence`) give the paper's order of discovery through the elements.
    """

    def __init__(self, nodes, graph, points=None, cells=None, incidence=None):
        self.nodes = nodes  # (nc,) old node numbers, increasing
        self.n = len(nodes)
        self.graph = graph  # (nc, nc) CSR adjacency, sorted indices
        self.indptr, self.indices = graph.indptr, graph.indices
        self.degree = np.diff(self.indptr)
        # no numbering is narrower than half the largest degree (a node's neighbours
        # take distinct numbers)
        self.narrowest = (int(self.degree.max()) + 1) // 2 if self.n else 0
        self.points = points
        self._packed = None
        self.cells = cells
        self.cell_columns = None if cells is None else np.ascontiguousarray(cells.T)
        self.incidence = incidence
        self.tag = np.empty(self.n, dtype=np.intp)  # scratch of the level searches
        self.visits = None  # (m,) int64 scratch of the paper's order, _UNSEEN between uses
        self.most_cells = 1
        if incidence is not None:
            self.visits = np.full(len(cells), _UNSEEN, dtype=np.int64)
            self.most_cells = max(int(np.diff(incidence[0]).max(initial=0)), 1)

    @property
    def packed(self):
        """The coordinates packed by :func:`_pack` (made on first use: the screening of a
        large component never needs them), or None without points."""
        if self._packed is None and self.points is not None:
            self._packed = _pack(self.points)
        return self._packed

    def squared_distances(self, nodes, front, rows):
        """Squared distance from each of `nodes` to ``front[rows]``, as float32 bits.

        Returns (k,) uint32 (the bits of non-negative floats sort like the floats).
        """
        width = 2 * self.packed.itemsize // 8  # float32 columns
        step = (np.take(self.packed, nodes).view(np.float32).reshape(-1, width)
                - np.take(np.take(self.packed, front), rows).view(np.float32).reshape(-1, width))
        step *= step
        total = step[:, 0] + step[:, 1]
        for column in range(2, width):
            total += step[:, column]  # the padding column adds zeros
        return total.view(np.uint32)

    def extremes(self, new, lowest: bool = True):
        """The smallest and largest number in each node's row: two (nc,) arrays.

        `new` ((nc,) ints) is a local numbering; a row holds the node and its
        neighbours. Through the cells when there are (each cell's smallest and
        largest number scattered onto its nodes by ``np.minimum.at`` /
        ``np.maximum.at``, one local node at a time from `cell_columns`, the (nu, m)
        transpose of the cells: nu entries per cell, about a third of the graph's on
        hexahedra), else through the graph. Without `lowest`, the smallest is None.
        """
        if self.cells is not None:
            # (nu, m): the cells' local nodes column by column, gathered contiguous
            numbers = np.take(new, self.cell_columns)
            highest = new.copy()
            high = np.maximum.reduce(numbers, axis=0)
            for column in self.cell_columns:
                np.maximum.at(highest, column, high)
            if not lowest:
                return None, highest
            smallest = new.copy()
            low = np.minimum.reduce(numbers, axis=0)
            for column in self.cell_columns:
                np.minimum.at(smallest, column, low)
            return smallest, highest
        values = new[self.indices]
        offsets = self.indptr[:-1]
        return (np.minimum(np.minimum.reduceat(values, offsets), new) if lowest else None,
                np.maximum(np.maximum.reduceat(values, offsets), new))

    def reversed_profile(self, new):
        """The profile of the reversal of the local numbering `new` ((nc,) ints)."""
        return int((self.extremes(new, lowest=False)[1] - new).sum())


class Sweep:
    """The level structure from one initial front, shared by its runs in every order.

    The levels of the breadth-first search from a front (the fronts of the frontal
    numbering) are the same sets whatever order their nodes are numbered in, so they
    are found once per front: ``levels[k]`` holds the nodes of level k in increasing
    order. Gathering the rows of level k once gives both the next level (its unseen
    neighbours) and, for each of its nodes, the positions of its neighbours in level
    k - 1 (`back`), from which each order numbers level k (see :class:`Run`). The
    data of a level are dropped once every live run of the front is past it.
    """

    def __init__(self, comp: Component, nodes: np.ndarray):
        self.comp = comp
        # Each node's place in the search (the levels one after the other), -1 before
        # it is reached; level k holds places firsts[k] .. firsts[k + 1] - 1.
        self.place = np.full(comp.n, -1, dtype=np.int32)
        nodes = np.sort(nodes)
        self.place[nodes] = np.arange(len(nodes), dtype=np.int32)
        self.firsts = [0, len(nodes)]
        self.levels: list[np.ndarray | None] = [nodes]
        self.back: list = []  # k -> (positions in level k - 1, offsets) or, k = 0, inner
        self.distances: dict[int, np.ndarray] = {}
        self.cell_entries: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        self.exhausted = False  # the last level is known
        self.bound = 0  # the widest level after the first: no run of it can be narrower
        self.freed = 0  # levels before this one are freed (see tidy)
        self.runs: list[Run] = []

    def gather(self, k: int) -> None:
        """Gather the rows of the levels up to `k` (and so find level k + 1)."""
        comp = self.comp
        while len(self.back) <= k and not self.exhausted:
            depth = len(self.back)
            nodes = self.levels[depth]
            lengths, found = row_gather(comp.graph, nodes)
            reached = np.take(self.place, found)
            # The row of a node of level k holds nodes of levels k - 1, k and unreached
            # ones (-1, the largest as unsigned): before firsts[k] is level k - 1.
            first = self.firsts[max(depth - 1, 0)]
            chosen = np.flatnonzero(reached.view(np.uint32) < self.firsts[depth + (depth == 0)])
            positions = np.take(reached, chosen) - first
            if depth == 0:  # the initial front's rows: their neighbours in the front
                rows = np.repeat(np.arange(len(nodes)), lengths)[chosen]
                self.back.append((rows, positions))
            else:  # every node of a level has a neighbour in the one before
                starts = np.cumsum(lengths) - lengths
                self.back.append((positions, np.searchsorted(chosen, starts)))
            unseen = np.compress(reached < 0, found)
            # Each unreached node once: the entry whose index its tag keeps.
            entries = np.arange(len(unseen))
            np.put(comp.tag, unseen, entries)
            following = np.sort(np.compress(np.take(comp.tag, unseen) == entries, unseen))
            if len(following) == 0:
                self.exhausted = True
                return
            np.put(self.place, following,
                   np.arange(self.firsts[-1], self.firsts[-1] + len(following), dtype=np.int32))
            self.firsts.append(self.firsts[-1] + len(following))
            self.levels.append(following)
            self.bound = max(self.bound, len(following))

    def look_ahead(self, depth: int, key: int) -> None:
        """Find the levels ahead of a run at `depth`, while none is wider than `key`.

        At most :data:`LOOKAHEAD` levels beyond the next one. A level wider
        than the run's key raises its lower bound, so the run waits (or is
        dropped) without numbering the levels before it.
        """
        while (not self.exhausted and self.bound <= key
               and len(self.back) < depth + 2 + LOOKAHEAD):
            self.gather(len(self.back))

    def last(self, k: int) -> bool:
        """Whether level `k` is the last one."""
        self.gather(k)
        return len(self.levels) == k + 1

    def back_distances(self, k: int) -> np.ndarray:
        """Squared distances (float32 bits) of the `back` entries of level `k` >= 1."""
        if k not in self.distances:
            positions, offsets = self.back[k]
            counts = np.diff(offsets, append=len(positions))
            self.distances[k] = self.comp.squared_distances(
                np.repeat(self.levels[k], counts), self.levels[k - 1], positions)
        return self.distances[k]

    def cells_of(self, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The incidence entries of level `k`'s nodes: (flat positions, counts, offsets)."""
        if k not in self.cell_entries:
            indptr, flat = self.comp.incidence
            nodes = self.levels[k]
            starts = np.take(indptr, nodes)
            counts = np.take(indptr, nodes + 1) - starts
            offsets = np.cumsum(counts) - counts
            cells = np.take(flat, concatenated_ranges(starts, counts))
            self.cell_entries[k] = (cells, counts, offsets)
        return self.cell_entries[k]

    def drop(self, run: Run) -> None:
        """`run` no longer needs the sweep; free what no live run needs."""
        self.runs.remove(run)
        self.tidy()

    def tidy(self) -> None:
        """Free the levels every live run is past (a run at depth d next numbers
        level d + 1 from levels d and d + 1)."""
        if not self.runs:
            self.place = None
            self.levels, self.back = [], []
            self.distances, self.cell_entries = {}, {}
            return
        least = min(run.depth for run in self.runs)
        for k in range(max(self.freed - 1, 0), least + 1):  # what earlier calls left
            if k < len(self.back):
                self.back[k] = None
            self.distances.pop(k, None)
            if k < least:
                self.levels[k] = None
                self.cell_entries.pop(k, None)
        self.freed = max(self.freed, least + 1)


class DeferredStart:
    """The nodes of an initial front, put in order only when a run first numbers them.

    Ordering a front (a frontal numbering of the front itself) can cost more than the
    runs from it, which are often abandoned before they start: `nodes` ((k,) ints, in
    any order) are the front's nodes, `order` a function that returns them in order.
    """

    def __init__(self, nodes: np.ndarray, order):
        self.nodes = nodes
        self._order = order
        self._ordered = None

    def __len__(self) -> int:
        return len(self.nodes)

    def resolve(self) -> np.ndarray:
        """The nodes in order (computed once)."""
        if self._ordered is None:
            self._ordered, self._order = self._order(), None
        return self._ordered


class Run:
    """The frontal numbering from one initial front in one order, one front at a time.

    The levels come from the front's :class:`Sweep`. A node of level k >= 1 is
    numbered from its neighbours in level k - 1 (`back`): its smallest numbered
    one (where its row of the matrix starts, so the running `bandwidth` and
    `profile` grow by each new node's distance to it) and, by the order:
    ``"cm"``, sorted by that neighbour, then by degree; ``"nearest"``, by the
    nearest of them in space (the smaller number on ties), then by degree;
    ``"found"``, by the first visit of the paper's walk (the previous level's
    nodes in order, each node's cells in order, each cell's nodes in local
    order) that meets it. Ties go to the smaller node number. `backward`, the
    profile of the reversed numbering, is computed once the run is done.
    """

    def __init__(self, index: int, front: Front, start: np.ndarray | DeferredStart,
                 rule: str, sweep: Sweep):
        self.index = index
        self.front = front
        self.rule = rule  # one of ORDERS
        self.start = start  # initial front in local numbers, in its order
        self.sweep = sweep
        sweep.runs.append(self)
        self.parts: list[np.ndarray] = []
        self.rank = None  # numbers - base of the last numbered level, in level order
        self.depth = -1  # the last numbered level
        self.base = 0  # the number of its first node
        self.count = 0
        self.bandwidth = 0
        self.profile = 0
        self.backward = None
        self.done = False
        self.abandoned = False

    def lower(self) -> int:
        """A lower bound of the run's final bandwidth: the running bandwidth, or the
        width of a level after the first (its last node is that far from its
        smallest numbered neighbour, in the level before)."""
        if self.sweep is None:
            return self.bandwidth
        return max(self.bandwidth, self.sweep.bound)

    def _score(self, gap: np.ndarray) -> None:
        if len(gap):
            self.bandwidth = max(self.bandwidth, int(gap.max()))
            self.profile += int(gap.sum())

    def advance(self, comp: Component, options: SearchOptions) -> None:
        """Number the next front (the initial one and the next on the first call)."""
        sweep = self.sweep
        if self.depth < 0:
            if isinstance(self.start, DeferredStart):
                self.start = self.start.resolve()
            sweep.gather(0)
            rank = np.empty(len(self.start), dtype=np.int64)
            rank[sweep.place[self.start]] = np.arange(len(self.start))
            rows, positions = sweep.back[0]
            lowest = rank.copy()
            np.minimum.at(lowest, rows, rank[positions])
            self._score(rank - lowest)
            self.parts.append(self.start)
            self.rank, self.depth, self.count = rank, 0, len(self.start)
        if sweep.last(self.depth):
            self.done = True
            if options.reverse:
                self.backward = comp.reversed_profile(inverse_permutation(self.order(), np.int32))
            return
        self._number_next(comp)
        sweep.tidy()

    def _number_next(self, comp: Component) -> None:
        sweep = self.sweep
        k = self.depth + 1
        sweep.gather(k)
        nodes = sweep.levels[k]
        positions, offsets = sweep.back[k]
        # (numpy's take, compress and put: several times faster than indexing on
        # these sizes.)
        if self.rule == "found" and comp.incidence is not None:
            permutation, smallest = self._walk_order(comp, k)
        else:
            numbers = np.take(self.rank, positions)
            smallest = np.minimum.reduceat(numbers, offsets)
            if self.rule == "nearest" and comp.packed is not None:
                key = (sweep.back_distances(k).astype(np.int64) << 32) | numbers
                parent = np.minimum.reduceat(key, offsets) & 0xFFFFFFFF
                permutation = np.lexsort((np.take(comp.degree, nodes), parent))
            elif self.rule == "found":  # a pattern: by the discoverer, then the node number
                permutation = np.argsort(smallest, kind="stable")
            else:  # Cuthill-McKee: by the discoverer, then by degree
                permutation = np.lexsort((np.take(comp.degree, nodes), smallest))
            smallest = np.take(smallest, permutation)
        width = len(nodes)
        self._score(np.arange(self.count, self.count + width) - (self.base + smallest))
        rank = np.empty(width, dtype=np.int64)
        np.put(rank, permutation, np.arange(width))
        self.parts.append(np.take(nodes, permutation))
        self.rank, self.depth, self.base = rank, k, self.count
        self.count += width

    def _walk_order(self, comp: Component, k: int):
        """The paper's order of level `k`: (permutation of the level, smallest numbered
        neighbour of each node in that order, as a position in level k - 1)."""
        sweep = self.sweep
        nu = comp.cells.shape[1]
        spread = comp.most_cells * nu
        flat, counts, offsets = sweep.cells_of(k - 1)
        # Each cell's first visit: (position of the visiting node, rank of the cell in
        # the node's list), for the cells of the previous level's nodes.
        visit = (np.repeat(self.rank, counts) * comp.most_cells
                 + (np.arange(len(flat)) - np.repeat(offsets, counts)))
        cells = flat // nu
        np.minimum.at(comp.visits, cells, visit)
        flat_new, _, offsets_new = sweep.cells_of(k)
        key = np.take(comp.visits, flat_new // nu) * nu + flat_new % nu
        np.put(comp.visits, cells, _UNSEEN)
        first = np.minimum.reduceat(key, offsets_new)
        permutation = np.argsort(first)
        return permutation, np.take(first, permutation) // spread

    def order(self) -> np.ndarray:
        """Local nodes in new order (new -> old local)."""
        return np.concatenate(self.parts)

    def release(self) -> None:
        self.parts = []
        self.rank = None
        if self.sweep is not None:
            self.sweep.drop(self)
            self.sweep = None


def local_stats(comp: Component, new: np.ndarray, extremes=None) -> tuple[int, int, int]:
    """Bandwidth, profile and profile of the reversed numbering, of a local numbering
    (`extremes`: its ``comp.extremes(new)``, when known)."""
    low, high = comp.extremes(new) if extremes is None else extremes
    band = int(max((new - low).max(), (high - new).max()))
    return band, int((new - low).sum()), int((high - new).sum())


def inverse_permutation(order: np.ndarray, dtype=np.intp) -> np.ndarray:
    """The inverse of a permutation: (n,) ints (of `dtype`)."""
    inverse = np.empty(len(order), dtype=dtype)
    inverse[order] = np.arange(len(order), dtype=dtype)
    return inverse


