"""The frontal search of the renumbering (sections 3.4 and 3.5 of the paper).

From each candidate initial front (:mod:`stitchmesh.fronts`) the nodes are numbered
front by front: the nodes of the first front get 0..k-1; the unnumbered neighbours of the
current front make the next front, numbered after it. Because the paper's "previous,
current and forming" fronts are consecutive breadth-first levels, "in none of them" is
"not numbered yet". The levels are the same sets whatever order their nodes get, so the
breadth-first search from a front is done once for all its orders (:class:`_Sweep`): each
level's rows are gathered once, which gives the next level and, for each node, its
neighbours in the level before; each order then numbers the level from those alone (see
:class:`_Run`). Everything is done a level at a time with numpy, never node by node.

How the nodes of a new front are ordered (:data:`ORDERS`): ``"found"``, as the paper walks
them (the current front's nodes in order, each node's elements in element order, each
element's nodes in local order); ``"cm"``, as Cuthill and McKee do (by the number of the
discovering neighbour, then by degree); ``"nearest"`` (meshes), by the number of the
nearest numbered neighbour in space, which copies the order of a front to the next on a
structured block (plane-by-plane numbering).

The candidates (front, order) are advanced level by level, always the one with the
smallest lower bound of its bandwidth first, and one is abandoned as soon as that bound
exceeds (for meshes: reaches) the best finished bandwidth, so the first to finish has the
smallest bandwidth and the others stop as early as possible. The bound is the running
bandwidth or the width of the widest level after the first (the last node of a level is
that far from its smallest numbered neighbour), whichever is larger; the search of a front
runs up to :data:`LOOKAHEAD` levels ahead of its runs to find wide levels before they are
numbered. The bounds only decide how soon a loser stops, never which candidate wins.
Options can add scipy's
reverse Cuthill-McKee numbering of each component as a finished candidate, start nodes at
both ends of it, reversal (when it lowers the profile) and midpoint sweeps of the best
finished candidates (each sorts all the nodes by the midpoint of their smallest and
largest neighbour numbers; kept only when they lower the bandwidth, or the profile at
equal bandwidth). Disconnected graphs are numbered one component after the other, in the
order of their smallest node. Memory is linear in the size of the graph.
"""

from __future__ import annotations

import heapq
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import reverse_cuthill_mckee

from .errors import ParameterError
from .fronts import Front
from .metrics import cell_extremes
from .topology import cell_positions, pattern_components

__all__ = [
    "LARGE_COMPONENT",
    "LOOKAHEAD",
    "MESH_FINALISTS",
    "MESH_ORDERS",
    "MESH_REFINE_PATIENCE",
    "MESH_REFINE_SWEEPS",
    "METHODS",
    "ORDERS",
    "PATTERN_FINALISTS",
    "PATTERN_MAX_FRONTS",
    "PERIPHERAL_STARTS",
    "REFINE_SWEEPS",
    "SearchOptions",
    "inverse_permutation",
    "number_components",
    "search_options",
]

METHODS = ("paper", "frontal")
"""The renumbering methods: the paper's procedure as written, and the default (see
:func:`search_options`)."""

ORDERS = ("found", "cm", "nearest")
"""How the nodes of a new front are ordered: ``"found"``, as found (the paper);
``"cm"``, Cuthill-McKee: by the number of the smallest numbered neighbour, then
by degree; ``"nearest"`` (meshes only), by the number of the nearest numbered
neighbour (in space; the smallest number on ties), then by degree."""

PATTERN_MAX_FRONTS = 64
"""Default number of start nodes per component tried by
:func:`stitchmesh.renumber.renumber_pattern`."""

PATTERN_FINALISTS = 16
"""Default number of best finished candidates that
:func:`stitchmesh.renumber.renumber_pattern` refines."""

REFINE_SWEEPS = 40
"""Default number of midpoint sweeps applied to each finalist of a pattern."""

MESH_ORDERS = ("nearest", "cm", "found")
"""The orders each initial front is run with by the default method on a mesh."""

MESH_FINALISTS = 8
"""Default number of best finished candidates that :func:`stitchmesh.renumber.renumber`
refines on a component of at most :data:`LARGE_COMPONENT` nodes (candidates are
abandoned as soon as they cannot beat the last of them). Candidates that tie on the
bandwidth differ in how far the midpoint sweeps narrow them, so refining several of
them and keeping the narrowest beats refining the first to finish. A larger component
gets no sweeps, and so keeps one finalist."""

MESH_REFINE_SWEEPS = 40
"""Default largest number of midpoint sweeps applied to each finalist of a mesh."""

MESH_REFINE_PATIENCE = 10
"""Refinement of a mesh's finalist stops after this many sweeps that gain nothing."""

LARGE_COMPONENT = 50_000
"""Components of more nodes get 2 peripheral starts (the ends of RCM) and no midpoint
sweeps on a mesh: there each extra run or sweep costs about as much as RCM itself."""

PERIPHERAL_STARTS = 8
"""Start nodes added per component when ``peripheral`` is on: the two ends of scipy's
RCM numbering (its pseudo-peripheral start and the far end) and low-degree nodes near
either end."""

LOOKAHEAD = 32
"""Levels of an initial front's breadth-first search found ahead of its runs, for the
lower bound of their bandwidth (the widest level)."""

_UNSEEN = np.iinfo(np.int64).max // 64
"""A cell not visited yet by the paper's walk (times the nodes per cell, still an int64)."""


@dataclass
class SearchOptions:
    """How :func:`number_components` searches (see :func:`search_options` for the defaults)."""

    orders: tuple[str, ...]  # each initial front is run once per order
    reverse: bool
    peripheral: bool
    refine: int
    finalists: int
    order_fronts: bool = False
    profile_ties: bool = True  # run ties in bandwidth to the end to compare profiles
    rcm: bool = False  # scipy's RCM of each component is a finished candidate
    patience: int | None = None  # stop refining after this many sweeps without a gain


def search_options(method, graph_mode, order, reverse, peripheral, refine, finalists,
                   order_fronts=None) -> SearchOptions:
    """The options of a search: the method's defaults, with every argument that is not
    None in their place (the tuning arguments of :func:`stitchmesh.renumber.renumber`).

    `graph_mode` is True for a pattern without elements. `peripheral` switches the
    extra start nodes and the RCM candidate together.

    Raises
    ------
    ParameterError
        On an unknown method or order, or a bad `refine` or `finalists`.
    """
    if method not in METHODS:
        raise ParameterError(f"method: expected one of {list(METHODS)}, got {method!r}")
    if method == "paper":
        defaults = SearchOptions(("found",), False, False, 0, 1)
    elif graph_mode:
        defaults = SearchOptions(("cm",), True, False, REFINE_SWEEPS, PATTERN_FINALISTS)
    else:
        # Ties in bandwidth are not run to the end to compare profiles: a tie (the other
        # end face of a box) costs a whole run.
        defaults = SearchOptions(MESH_ORDERS, True, True, MESH_REFINE_SWEEPS, MESH_FINALISTS,
                                 True, profile_ties=False, rcm=True,
                                 patience=MESH_REFINE_PATIENCE)
    if order is not None:
        orders = (order,) if isinstance(order, str) else tuple(order)
        allowed = [o for o in ORDERS if not (graph_mode and o == "nearest")]
        if not orders or any(o not in allowed for o in orders) or len(set(orders)) < len(
                orders):
            raise ParameterError(
                f"order: expected one or more distinct of {allowed}, got {order!r}")
        defaults.orders = orders
    if reverse is not None:
        defaults.reverse = bool(reverse)
    if peripheral is not None:
        defaults.peripheral = defaults.rcm = bool(peripheral)
    if order_fronts is not None:
        defaults.order_fronts = bool(order_fronts)
    for name, value in (("refine", refine), ("finalists", finalists)):
        if value is None:
            continue
        least = 1 if name == "finalists" else 0
        if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < least:
            what = "positive" if least else "non-negative"
            raise ParameterError(f"{name}: expected a {what} integer, got {value!r}")
        setattr(defaults, name, int(value))
    return defaults


def _ranges(starts: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """The concatenation of ``arange(s, s + l)`` for each start and length."""
    ends = np.cumsum(lengths)
    total = int(ends[-1]) if len(ends) else 0
    return np.arange(total) - np.repeat(ends - lengths - starts, lengths)


def _public_row_gather(graph: sp.csr_matrix, rows: np.ndarray):
    gathered = graph[rows]
    return np.diff(gathered.indptr), gathered.indices


def _choose_row_gather():
    """The row gather of scipy's CSR indexing, called without its per-call checks.

    The neighbour lists of every front are gathered this way (about 2,000 calls
    on a million nodes, where the checks and the new matrix of ``graph[rows]``
    cost 0.5 s). The compiled routine is private to scipy, so it is checked on
    a small matrix first, and ``graph[rows]`` is used when it is missing or
    gives something else.
    """
    try:
        from scipy.sparse._sparsetools import csr_row_index
    except ImportError:
        return _public_row_gather

    def compiled_row_gather(graph: sp.csr_matrix, rows: np.ndarray):
        starts = np.take(graph.indptr, rows)
        lengths = np.take(graph.indptr, rows + 1) - starts
        out = np.empty(int(lengths.sum()), dtype=graph.indices.dtype)
        csr_row_index(len(rows), rows.astype(graph.indptr.dtype, copy=False), graph.indptr,
                      graph.indices, graph.data, out, np.empty(len(out), dtype=graph.data.dtype))
        return lengths, out

    probe = sp.csr_matrix(np.array([[0, 1, 1], [1, 0, 0], [1, 0, 1]], dtype=np.int8))
    rows = np.array([2, 0], dtype=np.intp)
    try:
        got = compiled_row_gather(probe, rows)
    except Exception:  # a private routine that changed: use the public one
        return _public_row_gather
    expected = _public_row_gather(probe, rows)
    same = all(np.array_equal(e, g) for e, g in zip(expected, got, strict=True))
    return compiled_row_gather if same else _public_row_gather


_row_gather = _choose_row_gather()


def _pack(points) -> np.ndarray:
    """Coordinates as float32, one record per node: (n,) complex64 or complex128.

    The records are 2 or 4 float32 (zero padded), viewed as one complex number
    so that numpy gathers each node's coordinates in one step.
    """
    points = np.asarray(points)
    width = 2 if points.shape[1] <= 2 else 4
    packed = np.zeros((len(points), width), dtype=np.float32)
    packed[:, : points.shape[1]] = points
    return packed.view(np.complex64 if width == 2 else np.complex128).ravel()


class _Component:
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
        self.packed = None if points is None else _pack(points)
        self.cells = cells
        self.incidence = incidence
        self.tag = np.empty(self.n, dtype=np.intp)  # scratch of the level searches
        self.visits = None  # (m,) int64 scratch of the paper's order, _UNSEEN between uses
        self.most_cells = 1
        self.cell_of = None  # the cell of each incidence entry, when needed
        if incidence is not None:
            self.visits = np.full(len(cells), _UNSEEN, dtype=np.int64)
            self.most_cells = max(int(np.diff(incidence[0]).max(initial=0)), 1)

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
        neighbours. Through the cells when there are (nu numbers per cell, then
        one per node and cell, about a third of the graph's entries on
        hexahedra), else through the graph. Without `lowest`, the smallest is None.
        """
        if self.incidence is not None:
            if self.cell_of is None:
                self.cell_of = self.incidence[1] // self.cells.shape[1]
            low, high = cell_extremes(new[self.cells])
            offsets = self.incidence[0][:-1]
            return (np.minimum.reduceat(low[self.cell_of], offsets) if lowest else None,
                    np.maximum.reduceat(high[self.cell_of], offsets))
        values = new[self.indices]
        offsets = self.indptr[:-1]
        return (np.minimum(np.minimum.reduceat(values, offsets), new) if lowest else None,
                np.maximum(np.maximum.reduceat(values, offsets), new))

    def reversed_profile(self, new):
        """The profile of the reversal of the local numbering `new` ((nc,) ints)."""
        return int((self.extremes(new, lowest=False)[1] - new).sum())


class _Sweep:
    """The level structure from one initial front, shared by its runs in every order.

    The levels of the breadth-first search from a front (the fronts of the frontal
    numbering) are the same sets whatever order their nodes are numbered in, so they
    are found once per front: ``levels[k]`` holds the nodes of level k in increasing
    order. Gathering the rows of level k once gives both the next level (its unseen
    neighbours) and, for each of its nodes, the positions of its neighbours in level
    k - 1 (`back`), from which each order numbers level k (see :class:`_Run`). The
    data of a level are dropped once every live run of the front is past it.
    """

    def __init__(self, comp: _Component, nodes: np.ndarray):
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
        self.runs: list[_Run] = []

    def gather(self, k: int) -> None:
        """Gather the rows of the levels up to `k` (and so find level k + 1)."""
        comp = self.comp
        while len(self.back) <= k and not self.exhausted:
            depth = len(self.back)
            nodes = self.levels[depth]
            lengths, found = _row_gather(comp.graph, nodes)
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
            self.cell_entries[k] = (np.take(flat, _ranges(starts, counts)), counts, offsets)
        return self.cell_entries[k]

    def drop(self, run: _Run) -> None:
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


class _Run:
    """The frontal numbering from one initial front in one order, one front at a time.

    The levels come from the front's :class:`_Sweep`. A node of level k >= 1 is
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

    def __init__(self, index: int, front: Front, start: np.ndarray, rule: str,
                 sweep: _Sweep):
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

    def advance(self, comp: _Component, options: SearchOptions) -> None:
        """Number the next front (the initial one and the next on the first call)."""
        sweep = self.sweep
        if self.depth < 0:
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

    def _number_next(self, comp: _Component) -> None:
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

    def _walk_order(self, comp: _Component, k: int):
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


def _local_stats(comp: _Component, new: np.ndarray) -> tuple[int, int, int]:
    """Bandwidth, profile and profile of the reversed numbering, of a local numbering."""
    low, high = comp.extremes(new)
    band = int(max((new - low).max(), (high - new).max()))
    return band, int((new - low).sum()), int((high - new).sum())


def inverse_permutation(order: np.ndarray, dtype=np.intp) -> np.ndarray:
    """The inverse of a permutation: (n,) ints (of `dtype`)."""
    inverse = np.empty(len(order), dtype=dtype)
    inverse[order] = np.arange(len(order), dtype=dtype)
    return inverse


def _refine(comp: _Component, order: np.ndarray, sweeps: int, best: tuple[int, int],
            patience: int | None = None):
    """Midpoint sweeps: renumber the nodes in order of the midpoint of their neighbours.

    Each sweep sorts all the nodes of the component by ``low + high`` (the
    smallest and largest neighbour numbers, the node itself included), ties
    by the current number; the numbering and its reversal are both scored.
    At most `sweeps` sweeps, and none after `patience` sweeps in a row that
    beat nothing. Returns the best ``(bandwidth, profile, order)`` seen, or
    None when no sweep beats `best` ``(bandwidth, profile)``.
    """
    new = inverse_permutation(order)
    low, high = comp.extremes(new)
    found = None
    idle = 0
    for _ in range(sweeps):
        permutation = np.lexsort((new, low + high))
        new = inverse_permutation(permutation)
        low, high = comp.extremes(new)
        band = int(max((new - low).max(), (high - new).max()))
        forward, backward = int((new - low).sum()), int((high - new).sum())
        idle += 1
        for prof, flip in ((forward, False), (backward, True)):
            if (band, prof) < best:
                best = (band, prof)
                found = (band, prof, permutation[::-1] if flip else permutation)
                idle = 0
        if patience is not None and idle >= patience:
            break
    return found


def _rcm_candidate(comp: _Component) -> tuple[np.ndarray, int, int, bool]:
    """scipy's reverse Cuthill-McKee numbering of a component: (order, bandwidth, profile,
    reversed), reversed back to Cuthill-McKee when that has the smaller profile."""
    order = reverse_cuthill_mckee(comp.graph, symmetric_mode=True).astype(np.intp)
    band, forward, backward = _local_stats(comp, inverse_permutation(order, np.int32))
    if backward < forward:
        return order[::-1], band, backward, True
    return order, band, forward, False


def _peripheral_starts(comp: _Component, rcm: np.ndarray, count: int) -> list[int]:
    """Up to `count` start nodes: both ends of an RCM numbering, then the nodes of the
    smallest degrees nearest either end (in that numbering), alternately."""
    ends = [int(rcm[-1]), int(rcm[0])]
    position = inverse_permutation(rcm)
    degree = comp.degree
    low = np.flatnonzero(degree <= np.partition(degree, min(4 * count, comp.n - 1))[
        min(4 * count, comp.n - 1)])
    distance = np.minimum(position[low], comp.n - 1 - position[low])
    ranked = low[np.lexsort((low, distance, degree[low]))]
    chosen = list(dict.fromkeys(ends))
    for node in ranked.tolist():
        if len(chosen) >= count:
            break
        if node not in chosen:
            chosen.append(node)
    return chosen[:count]


def _search(comp: _Component, runs_of: list[tuple[Front, np.ndarray, str]], options: SearchOptions,
            rows: list[dict], component: int, rcm=None):
    """The best numbering of one component: (order (new -> local), bandwidth, profile, front).

    Best-first: the unfinished candidate with the smallest running bandwidth
    is advanced by one front. Running bandwidths never decrease, so the first
    candidate to finish has the smallest bandwidth of all; a candidate is
    dropped as soon as its running bandwidth exceeds the bandwidth of the
    `options.finalists`-th best finished one (the best one on a mesh's component of
    more than :data:`LARGE_COMPONENT` nodes). `rcm`, optional, is a finished
    candidate of its own: (front, order, bandwidth, profile, reversed).
    """
    keep = options.finalists
    if options.patience is not None and comp.n > LARGE_COMPONENT:
        keep = 1  # a mesh's large component gets no sweeps: nothing to refine
    sweeps: dict[bytes, _Sweep] = {}
    runs = []
    for i, (front, start, rule) in enumerate(runs_of):
        key = np.sort(start).tobytes()
        if key not in sweeps:
            sweeps[key] = _Sweep(comp, start)
        runs.append(_Run(i, front, start, rule, sweeps[key]))
    del sweeps
    heap = [(0, len(run.start), run.index) for run in runs]
    heapq.heapify(heap)
    finished: list[tuple[int, int, int]] = []  # (bandwidth, profile, index), sorted
    results: dict[int, tuple[int, int, bool, np.ndarray | None]] = {}
    limit = np.inf
    fronts = {run.index: (run.front, run.rule) for run in runs}

    def finish(index, band, prof, flipped, order):
        nonlocal limit
        results[index] = (band, prof, flipped, order)
        finished.append((band, prof, index))
        finished.sort()
        if len(finished) >= keep:
            limit = finished[keep - 1][0]
            for key, (b, p, f, o) in results.items():
                if b > limit and o is not None:  # can no longer be a finalist
                    results[key] = (b, p, f, None)

    if rcm is not None:
        front, order, band, prof, flipped = rcm
        fronts[len(runs)] = (front, "rcm")
        finish(len(runs), band, prof, flipped, order)

    def beaten(band: int) -> bool:
        return band > limit if options.profile_ties else band >= limit

    def drop(run: _Run, lower: int) -> None:
        run.abandoned, run.bandwidth = True, lower
        run.release()

    # Keys are lower bounds of the final bandwidths that only grow, so the first
    # candidate to finish has the smallest bandwidth whatever the bounds are.
    while heap:
        key, _, index = heapq.heappop(heap)
        run = runs[index]
        run.sweep.look_ahead(run.depth, key)
        lower = run.lower()
        if beaten(lower):
            drop(run, lower)
            continue
        if lower > key:  # a wide level ahead: wait behind the others
            heapq.heappush(heap, (lower, len(run.start), index))
            continue
        run.advance(comp, options)
        if run.done:
            order = run.order()
            band, prof, flipped = run.bandwidth, run.profile, False
            if options.reverse and run.backward < run.profile:
                prof, flipped, order = run.backward, True, order[::-1]
            run.release()
            finish(index, band, prof, flipped, order)
        elif beaten(run.lower()):
            drop(run, run.lower())
        else:
            heapq.heappush(heap, (run.lower(), len(run.start), index))

    finalists = finished[:keep]
    band, prof, winner = finalists[0]
    best_order = results[winner][3]
    refined: dict[int, tuple[int, int]] = {}
    if options.refine:
        target = (band, prof)
        for _, _, index in finalists:
            if options.patience is not None and comp.n > LARGE_COMPONENT:
                break  # a mesh's large component: no sweeps
            improved = _refine(comp, results[index][3], options.refine, target,
                               options.patience)
            if improved is not None:
                refined[index] = improved[:2]
                target = improved[:2]
                best_order, winner = improved[2], index
        band, prof = target
    for index, (front, rule) in fronts.items():
        row = {"component": component, "front": front.name, "kind": front.kind,
               "size": int(front.size), "order": rule,
               "start_size": len(runs[index].start) if index < len(runs) else 1}
        if index in results:
            b, p, flipped, _ = results[index]
            row.update(bandwidth=int(b), profile=int(p), abandoned=False, reversed=flipped)
        else:
            row.update(bandwidth=int(runs[index].bandwidth), profile=None, abandoned=True,
                       reversed=False)
        r = refined.get(index)
        row.update(refined_bandwidth=None if r is None else int(r[0]),
                   refined_profile=None if r is None else int(r[1]),
                   winner=index == winner)
        rows.append(row)
    return best_order, band, prof, fronts[winner][0]


def _start_order(front: Front, local_of: np.ndarray, members_mask: np.ndarray) -> np.ndarray:
    """The initial front's nodes that lie in a component, in local numbers, in order."""
    nodes = front.path if front.path is not None else front.nodes
    nodes = nodes[members_mask[nodes]]
    if front.path is not None and len(nodes):
        _, first = np.unique(nodes, return_index=True)
        nodes = nodes[np.sort(first)]
    return local_of[nodes]


def number_components(graph: sp.csr_matrix, fronts: Sequence[Front], options: SearchOptions,
                       cells: np.ndarray | None, points: np.ndarray | None, positions=None):
    """Search every component.

    Returns (old_of_new, winners, rows, critical front, bandwidth, profile), the
    last two of the whole numbering.

    `graph` is the symmetric adjacency without diagonal; `cells` (for the
    order "found") and `points` (for "nearest") come from the mesh;
    `positions`, optional, are :func:`~stitchmesh.topology.cell_positions` of
    `cells` when already known.
    """
    n = graph.shape[0]
    count, labels = pattern_components(graph)
    members = np.argsort(labels, kind="stable") if count > 1 else np.arange(n)
    bounds = np.searchsorted(labels[members], np.arange(count + 1))
    # Components in the order of their smallest node.
    component_order = np.argsort(members[bounds[:-1]], kind="stable")
    local_of = np.empty(n, dtype=np.intp)
    local_of[members] = np.arange(n) - np.repeat(bounds[:-1], np.diff(bounds))
    front_labels = [np.unique(labels[front.nodes]) for front in fronts]
    by_cells = cells is not None and "found" in options.orders
    cell_labels = labels[cells[:, 0]] if by_cells and count > 1 else None
    nearest = points is not None and "nearest" in options.orders
    parts, winners, rows = [], [], []
    critical, critical_band, total_profile = None, -1, 0
    for c in component_order.tolist():
        nodes = members[bounds[c]:bounds[c + 1]]
        if len(nodes) == 1:
            parts.append(nodes)
            continue
        if count == 1:
            sub = graph
            local_cells = cells if by_cells else None
        else:
            sub = graph[nodes][:, nodes].tocsr()
            sub.sort_indices()
            local_cells = local_of[cells[cell_labels == c]] if by_cells else None
        local_points = None
        if nearest:
            local_points = points if count == 1 else points[nodes]
        comp = _component(nodes, sub, local_points, local_cells,
                          positions if count == 1 else None)
        mask = labels == c
        chosen = [(front, _start_order(front, local_of, mask))
                  for front, touched in zip(fronts, front_labels, strict=True)
                  if c in touched]
        rcm = None
        extra: list[tuple[Front, np.ndarray]] = []
        if options.rcm or options.peripheral or not chosen:
            order, band, prof, flipped = _rcm_candidate(comp)
            if options.rcm:
                rcm = (Front(f"scipy RCM from {nodes[order[0 if flipped else -1]]}",
                             "peripheral", nodes[[order[0 if flipped else -1]]]),
                       order, band, prof, flipped)
            count_starts = 1 if not options.peripheral else (
                PERIPHERAL_STARTS if comp.n <= LARGE_COMPONENT else 2)
            singles = {int(start[0]) for _, start in chosen if len(start) == 1}
            extra = [(Front(f"peripheral {nodes[s]}", "peripheral", nodes[[s]]), np.array([s]))
                     for s in _peripheral_starts(comp, order[::-1] if flipped else order,
                                                 count_starts) if s not in singles]
        # Extra starts run in Cuthill-McKee's order only, unless they are all there is.
        extra_rules = ("cm",) if chosen and "cm" in options.orders else options.orders
        ordered = chosen
        if options.order_fronts:
            edges = [(front.name, local_of[front.path]) for front in fronts
                     if front.kind == "edge" and front.path is not None
                     and bool(mask[front.path].all())]
            ordered = [(front, start if len(start) < 3 or front.kind == "edge" else
                        _ordered_start(sub, start, local_points, edges, options))
                       for front, start in chosen]
        # The paper's order runs from the fronts as given, the others from ordered fronts.
        runs = [(front, start, rule) for rule in options.orders
                for front, start in (chosen if rule == "found" else ordered)]
        runs += [(front, start, rule) for rule in extra_rules for front, start in extra]
        del sub
        order, band, prof, front = _search(comp, runs, options, rows, int(c), rcm)
        total_profile += prof
        parts.append(nodes[order])
        winners.append(front)
        if band > critical_band:
            critical, critical_band = front, band
    return (np.concatenate(parts), tuple(winners), rows, critical, max(critical_band, 0),
            total_profile)


def _ordered_start(graph: sp.csr_matrix, start: np.ndarray, points, edges, options):
    """The nodes of an initial front, ordered by a frontal numbering of the front itself.

    A side surface is numbered line by line from the best of the boundary
    edges (`edges`: (name, local path) pairs) that lie in it, the way the
    front will be copied from level to level; a front without such edges
    starts from a pseudo-peripheral node of its own graph.
    """
    position = np.full(graph.shape[0], -1, dtype=np.intp)
    position[start] = np.arange(len(start))
    lengths, found = _row_gather(graph, start)
    local = position[found]
    inside = local >= 0
    indptr = np.zeros(len(start) + 1, dtype=np.intp)
    np.cumsum(np.bincount(np.repeat(np.arange(len(start)), lengths)[inside],
                          minlength=len(start)), out=indptr[1:])
    inner = sp.csr_matrix((np.ones(int(inside.sum()), dtype=np.int8), local[inside], indptr),
                          shape=(len(start), len(start)))
    inner.sort_indices()
    sides = [Front(name, "edge", position[path], path=position[path])
             for name, path in edges if bool((position[path] >= 0).all())]
    rule = "nearest" if "nearest" in options.orders else options.orders[0]
    plain = SearchOptions((rule,) if rule != "found" else ("cm",), False, False, 0, 1, False,
                     profile_ties=False)
    order, *_ = number_components(inner, sides, plain, None,
                                   None if points is None else points[start])
    return start[order]


def _component(nodes, graph: sp.csr_matrix, points, cells, positions=None) -> _Component:
    if cells is None:
        positions = None
    elif positions is None:
        positions = cell_positions(cells, len(nodes))
    return _Component(nodes, graph, points, cells, positions)
