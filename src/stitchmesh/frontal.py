"""The frontal search of the renumbering (sections 3.4 and 3.5 of the paper).

From each candidate initial front (:mod:`stitchmesh.fronts`) the nodes are numbered
front by front: the nodes of the first front get 0..k-1; the unnumbered neighbours of the
current front make the next front, numbered after it. Because the paper's "previous,
current and forming" fronts are consecutive breadth-first levels, "in none of them" is
"not numbered yet", which is what the code tests. Each front is processed as a whole with
numpy (one gather of the front's neighbour lists, one ``minimum.at`` for each new node's
discoverer, one sort), never node by node; the running bandwidth and profile come from the
entries that discover the new front (see :class:`_Run`).

How the nodes of a new front are ordered (:data:`ORDERS`): ``"found"``, as the paper walks
them (the current front's nodes in order, each node's elements in element order, each
element's nodes in local order); ``"cm"``, as Cuthill and McKee do (by the number of the
discovering neighbour, then by degree); ``"nearest"`` (meshes), by the number of the
nearest numbered neighbour in space, which copies the order of a front to the next on a
structured block (plane-by-plane numbering).

The candidates (front, order) are advanced level by level, always the one with the
smallest running bandwidth first, and one is abandoned as soon as its running bandwidth
exceeds (for meshes: reaches) the best finished one, so the first to finish has the
smallest bandwidth and the others stop as early as possible. Options can add scipy's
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
from .topology import pattern_components

__all__ = [
    "LARGE_COMPONENT",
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

MESH_FINALISTS = 1
"""Default number of best finished candidates that :func:`stitchmesh.renumber.renumber`
refines (candidates
are abandoned as soon as they cannot beat the best one, so only it is sure to finish)."""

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

_NONE64 = np.iinfo(np.int64).max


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
        starts = graph.indptr[rows]
        lengths = graph.indptr[rows + 1] - starts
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
    coordinates: see :func:`_pack`); `cells` and `incidence` (optional)
    give the paper's order of discovery through the elements.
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

    def neighbours(self, front, by_cells: bool = False):
        """The neighbour lists of `front`, concatenated: (lengths, neighbours).

        `by_cells` (needs the cells): the lists in the paper's order, each
        node's cells in order, each cell's nodes in local order, the node
        itself included.
        """
        if by_cells:
            starts = self.incidence[0][front]
            counts = self.incidence[0][front + 1] - starts
            around = self.incidence[1][_ranges(starts, counts)]
            return counts * self.cells.shape[1], self.cells[around].ravel()
        return _row_gather(self.graph, front)

    def squared_distances(self, nodes, front, rows):
        """Squared distance from each of `nodes` to ``front[rows]``, as float32 bits.

        Returns (k,) uint32 (the bits of non-negative floats sort like the floats).
        """
        width = 2 * self.packed.itemsize // 8  # float32 columns
        step = (self.packed[nodes].view(np.float32).reshape(-1, width)
                - self.packed[front][rows].view(np.float32).reshape(-1, width))
        step *= step
        total = step[:, 0] + step[:, 1]
        for column in range(2, width):
            total += step[:, column]  # the padding column adds zeros
        return total.view(np.uint32)

    def reversed_profile(self, new):
        """The profile of the reversal of the local numbering `new` ((nc,) ints)."""
        highest = np.maximum.reduceat(new[self.indices], self.indptr[:-1])
        return int((np.maximum(highest, new) - new).sum())


class _Run:
    """The frontal numbering from one initial front, advanced one front at a time.

    The running `bandwidth` and `profile` cover the rows of the nodes numbered
    so far; both only grow. A node's row starts at its smallest numbered
    neighbour: for the nodes of the initial front, one in that front; for
    every later node, the first node of the previous front that discovered it
    (fronts are levels of a breadth-first search, so nothing numbered later is
    smaller). So each new front is scored from the entries that found it, and
    the lists are scanned once per front, only to find the unnumbered nodes.
    `backward`, the profile of the reversed numbering, needs every row's
    largest neighbour and is computed once the run is done.
    """

    def __init__(self, index: int, front: Front, start: np.ndarray, rule: str):
        self.index = index
        self.front = front
        self.rule = rule  # one of ORDERS
        self.start = start  # initial front in local numbers, in its order
        self.new = None  # (nc,) int32 new local numbers, -1 = not numbered
        self.parts: list[np.ndarray] = []
        self.current = None
        self.count = 0
        self.bandwidth = 0
        self.profile = 0
        self.backward = None
        self.done = False
        self.abandoned = False

    def _score(self, gap: np.ndarray) -> None:
        if len(gap):
            self.bandwidth = max(self.bandwidth, int(gap.max()))
            self.profile += int(gap.sum())

    def advance(self, comp: _Component, scratch: np.ndarray, options: SearchOptions) -> None:
        """Number the next front (the initial one on the first call)."""
        first_call = self.new is None
        if first_call:
            self.new = np.full(comp.n, -1, dtype=np.int32)
            self.current = self.start
            self.new[self.start] = np.arange(len(self.start), dtype=np.int32)
            self.parts.append(self.start)
            self.count = len(self.start)
        front = self.current
        base = self.count - len(front)  # numbers of `front` are base .. base + w - 1
        lengths, found = comp.neighbours(front, self.rule == "found" and comp.cells is not None)
        ends = np.cumsum(lengths)
        numbers = self.new[found]
        if first_call:
            # The initial front's rows: their numbered neighbours are in the front.
            lowest = np.minimum.reduceat(numbers.view(np.uint32), ends - lengths)
            own = np.arange(len(front))
            self._score(own - np.minimum(lowest.astype(np.int64), own))
        fresh = np.flatnonzero(numbers < 0)
        if len(fresh) == 0:
            self.done = True
            if options.reverse:
                self.backward = comp.reversed_profile(self.new)
            return
        candidates = found[fresh]
        # Each new node's first entry in the found order: its smallest numbered neighbour.
        np.minimum.at(scratch, candidates, fresh)
        smallest = scratch[candidates]
        scratch[candidates] = _NONE64
        nearest = self.rule == "nearest" and comp.packed is not None
        if nearest:
            # The nearest numbered neighbour in space, the smaller number on ties: one
            # minimum.at on the float32 bits of the squared distance above the position.
            rows = np.repeat(np.arange(len(front)), lengths)[fresh]
            distance = comp.squared_distances(candidates, front, rows)
            key = (distance.astype(np.int64) << 32) | fresh
            np.minimum.at(scratch, candidates, key)
            first = scratch[candidates] == key
            scratch[candidates] = _NONE64
        else:
            first = smallest == fresh
        new_front = candidates[first]
        lowest = np.searchsorted(ends, smallest[first], side="right")
        if self.rule != "found":
            # Cuthill-McKee: by the number of the discoverer, then by degree.
            parent = np.searchsorted(ends, fresh[first], side="right") if nearest else lowest
            permutation = np.lexsort((comp.degree[new_front], parent))
            new_front, lowest = new_front[permutation], lowest[permutation]
        numbered = np.arange(self.count, self.count + len(new_front))
        self.new[new_front] = numbered
        self._score(numbered - (base + lowest))
        self.count += len(new_front)
        self.parts.append(new_front)
        self.current = new_front

    def order(self) -> np.ndarray:
        """Local nodes in new order (new -> old local)."""
        return np.concatenate(self.parts)

    def release(self) -> None:
        self.new = None
        self.parts = []
        self.current = None


def _local_stats(comp: _Component, new: np.ndarray) -> tuple[int, int, int]:
    """Bandwidth, profile and profile of the reversed numbering, of a local numbering."""
    values = new[comp.indices]
    offsets = comp.indptr[:-1]
    low = np.minimum(np.minimum.reduceat(values, offsets), new)
    high = np.maximum(np.maximum.reduceat(values, offsets), new)
    band = int(max((new - low).max(), (high - new).max()))
    return band, int((new - low).sum()), int((high - new).sum())


def inverse_permutation(order: np.ndarray) -> np.ndarray:
    """The inverse of a permutation: (n,) ints."""
    inverse = np.empty(len(order), dtype=np.intp)
    inverse[order] = np.arange(len(order))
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
    offsets = comp.indptr[:-1]
    found = None
    idle = 0
    for _ in range(sweeps):
        values = new[comp.indices]
        low = np.minimum(np.minimum.reduceat(values, offsets), new)
        high = np.maximum(np.maximum.reduceat(values, offsets), new)
        permutation = np.lexsort((new, low + high))
        new = inverse_permutation(permutation)
        band, forward, backward = _local_stats(comp, new)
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
    band, forward, backward = _local_stats(comp, inverse_permutation(order))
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
    `options.finalists`-th best finished one. `rcm`, optional, is a finished
    candidate of its own: (front, order, bandwidth, profile, reversed).
    """
    runs = [_Run(i, front, start, rule) for i, (front, start, rule) in enumerate(runs_of)]
    scratch = np.full(comp.n, _NONE64, dtype=np.int64)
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
        if len(finished) >= options.finalists:
            limit = finished[options.finalists - 1][0]
            for key, (b, p, f, o) in results.items():
                if b > limit and o is not None:  # can no longer be a finalist
                    results[key] = (b, p, f, None)

    if rcm is not None:
        front, order, band, prof, flipped = rcm
        fronts[len(runs)] = (front, "rcm")
        finish(len(runs), band, prof, flipped, order)

    def beaten(band: int) -> bool:
        return band > limit if options.profile_ties else band >= limit

    while heap:
        _, _, index = heapq.heappop(heap)
        run = runs[index]
        if beaten(run.bandwidth):
            run.abandoned = True
            run.release()
            continue
        run.advance(comp, scratch, options)
        if run.done:
            order = run.order()
            band, prof, flipped = run.bandwidth, run.profile, False
            if options.reverse and run.backward < run.profile:
                prof, flipped, order = run.backward, True, order[::-1]
            run.release()
            finish(index, band, prof, flipped, order)
        elif beaten(run.bandwidth):
            run.abandoned = True
            run.release()
        else:
            heapq.heappush(heap, (run.bandwidth, len(run.start), index))

    finalists = finished[:options.finalists]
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
                       cells: np.ndarray | None, points: np.ndarray | None):
    """Search every component.

    Returns (old_of_new, winners, rows, critical front, bandwidth, profile), the
    last two of the whole numbering.

    `graph` is the symmetric adjacency without diagonal; `cells` (for the
    order "found") and `points` (for "nearest") come from the mesh.
    """
    n = graph.shape[0]
    count, labels = pattern_components(graph)
    members = np.argsort(labels, kind="stable")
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
        comp = _component(nodes, sub, local_points, local_cells)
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
    inner = graph[start][:, start].tocsr()
    inner.sort_indices()
    position = np.full(graph.shape[0], -1)
    position[start] = np.arange(len(start))
    sides = [Front(name, "edge", position[path], path=position[path])
             for name, path in edges if bool((position[path] >= 0).all())]
    rule = "nearest" if "nearest" in options.orders else options.orders[0]
    plain = SearchOptions((rule,) if rule != "found" else ("cm",), False, False, 0, 1, False,
                     profile_ties=False)
    order, *_ = number_components(inner, sides, plain, None,
                                   None if points is None else points[start])
    return start[order]


def _component(nodes, graph: sp.csr_matrix, points, cells) -> _Component:
    incidence = None if cells is None else _incidence(cells, len(nodes))
    return _Component(nodes, graph, points, cells, incidence)


def _incidence(cells: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(indptr, indices) of node -> cells, cells in increasing order in each row."""
    nu = cells.shape[1]
    flat = cells.ravel()
    order = np.argsort(flat, kind="stable")  # stable: cells in order within each node
    indptr = np.zeros(n + 1, dtype=np.intp)
    np.cumsum(np.bincount(flat, minlength=n), out=indptr[1:])
    incident = order // nu
    # A cell that repeats a node lists it twice: keep each (node, cell) pair once.
    node = flat[order]
    keep = np.ones(len(order), dtype=bool)
    keep[1:] = (node[1:] != node[:-1]) | (incident[1:] != incident[:-1])
    if not keep.all():
        np.cumsum(np.bincount(node[keep], minlength=n), out=indptr[1:])
        incident = incident[keep]
    return indptr, incident
