"""The frontal search of the renumbering (sections 3.4 and 3.5 of the paper).

From each candidate initial front (:mod:`.fronts`) the nodes are numbered
front by front: the nodes of the first front get 0..k-1; the unnumbered neighbours of the
current front make the next front, numbered after it. Because the paper's "previous,
current and forming" fronts are consecutive breadth-first levels, "in none of them" is
"not numbered yet". The levels are the same sets whatever order their nodes get, so the
breadth-first search from a front is done once for all its orders (:class:`Sweep`): each
level's rows are gathered once, which gives the next level and, for each node, its
neighbours in the level before; each order then numbers the level from those alone (see
:class:`Run`). Everything is done a level at a time with numpy, never node by node.

How the nodes of a new front are ordered (:data:`.options.ORDERS`): ``"found"``, as the paper walks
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
runs up to :data:`.options.LOOKAHEAD` levels ahead of its runs to find wide levels before they are
numbered. The bounds only decide how soon a loser stops, never which candidate wins.
Options can add scipy's
reverse Cuthill-McKee numbering of each component as a finished candidate, start nodes at
both ends of it, reversal (when it lowers the profile) and midpoint sweeps of the best
finished candidates (each sorts all the nodes by the midpoint of their smallest and
largest neighbour numbers; kept only when they lower the bandwidth, or the profile at
equal bandwidth); with ``combined``, the winner and each finalist from another front are
also renumbered from combined level structures (:mod:`.combined`) and swept, and kept
when narrower. Disconnected graphs are numbered one component after the other, in the
order of their smallest node. Memory is linear in the size of the graph.

The initial fronts are put in order (a frontal numbering of the front itself) only when a
run first numbers them, so a front abandoned on its bounds costs no ordering. A component
of more than ``options.large_component`` nodes is screened rather than searched
(:func:`_screen`): each front numbered once by scipy's compiled breadth-first search
(:class:`BreadthFirst`, order ``"bfs"``), scored from the search's predecessors, unless
its first new front is already as wide as the best bandwidth found; then the paper's walk
(order ``"found"``, one compiled search through the nodes and the cells each) runs from
each front whose widest level is narrower than the best bandwidth (:func:`_walks`), so a
screened component is never wider than the paper's method either.
"""

from __future__ import annotations

import heapq
from collections.abc import Sequence

import numpy as np
import scipy.sparse as sp

from ..arrays import sorted_unique
from ..topology import cell_positions, pattern_components, stable_argsort
from ._levels import (
    Component,
    DeferredStart,
    Run,
    Sweep,
    inverse_permutation,
    local_stats,
    row_gather,
)
from .breadth import BreadthFirst
from .combined import combined_numberings
from .fronts import Front, rooted_levels
from .options import (
    COMBINED_SLACK,
    FRONT_BLOCK,
    LARGE_COMPONENT,
    LEVEL_STEPS,
    PERIPHERAL_STARTS,
    SearchOptions,
)
from .symmetry import Symmetries, mesh_symmetries

__all__ = ["BreadthFirst", "inverse_permutation", "number_components"]


def _refine(comp: Component, order: np.ndarray, sweeps: int, best: tuple[int, int],
            patience: int | None = None, extremes=None):
    """Midpoint sweeps: renumber the nodes in order of the midpoint of their neighbours.

    Each sweep sorts all the nodes of the component by ``low + high`` (the
    smallest and largest neighbour numbers, the node itself included), ties
    by the current number; the numbering and its reversal are both scored.
    At most `sweeps` sweeps, and none after `patience` sweeps in a row that
    beat nothing. `extremes` are ``(low, high)`` of `order` when known. Returns the
    best ``(bandwidth, profile, order)`` seen, or None when no sweep beats `best`
    ``(bandwidth, profile)``.
    """
    new = inverse_permutation(order)
    low, high = comp.extremes(new) if extremes is None else extremes
    found = None
    idle = 0
    for _ in range(sweeps):
        # The nodes in their current order, sorted stably by low + high: the permutation
        # of np.lexsort((new, low + high)) by one value sort, several times faster.
        permutation = order = np.take(order, stable_argsort(np.take(low + high, order),
                                                            2 * comp.n))
        new = inverse_permutation(permutation)
        low, high = comp.extremes(new)
        band, forward, backward = local_stats(comp, new, (low, high))
        idle += 1
        for prof, flip in ((forward, False), (backward, True)):
            if (band, prof) < best:
                best = (band, prof)
                found = (band, prof, permutation[::-1] if flip else permutation)
                idle = 0
        if patience is not None and idle >= patience:
            break
    return found


def _combined(comp: Component, start: np.ndarray, order: np.ndarray, best: tuple[int, int],
              options: SearchOptions):
    """The numberings of the combined levels of `start` and the far end (see
    :func:`.combined.combined_numberings`), each with midpoint sweeps unless it is wider
    than :data:`.options.COMBINED_SLACK` times the best bandwidth: the best ``(bandwidth,
    profile, order)`` that beats `best`, or None."""
    found = None
    for numbering, band, prof, extremes in combined_numberings(comp, start, order):
        if (band, prof) < best:
            best = (band, prof)
            found = (band, prof, numbering)
        if band > COMBINED_SLACK * best[0]:
            continue
        improved = _refine(comp, numbering, options.refine, best, options.patience, extremes)
        if improved is not None:
            best, found = improved[:2], improved
    return found


def _rcm_candidate(comp: Component) -> tuple[np.ndarray, int, int, bool]:
    """scipy's reverse Cuthill-McKee numbering of a component: (order, bandwidth, profile,
    reversed), reversed back to Cuthill-McKee when that has the smaller profile."""
    from scipy.sparse.csgraph import reverse_cuthill_mckee  # (on first use: see topology)

    order = reverse_cuthill_mckee(comp.graph, symmetric_mode=True).astype(np.intp)
    band, forward, backward = local_stats(comp, inverse_permutation(order, np.int32))
    if backward < forward:
        return order[::-1], band, backward, True
    return order, band, forward, False


def _peripheral_starts(comp: Component, rcm: np.ndarray, count: int) -> list[int]:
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


def _search(comp: Component, runs_of: list[tuple[Front, np.ndarray, str]], options: SearchOptions,
            rows: list[dict], component: int, rcm=None):
    """The best numbering of one component: (order (new -> local), bandwidth, profile, front).

    Best-first: the unfinished candidate with the smallest running bandwidth
    is advanced by one front. Running bandwidths never decrease, so the first
    candidate to finish has the smallest bandwidth of all; a candidate is
    dropped as soon as its running bandwidth exceeds the bandwidth of the
    `options.finalists`-th best finished one (the best one on a component of more
    than `options.large_component` nodes). `rcm`, optional, is a finished
    candidate of its own: (front, order, bandwidth, profile, reversed).
    """
    large = options.large_component is not None and comp.n > options.large_component
    keep = 1 if large else options.finalists  # a large component: no sweeps, nothing to refine
    sweeps: dict[bytes, Sweep] = {}
    runs, start_keys = [], []
    for i, (front, start, rule) in enumerate(runs_of):
        nodes = start.nodes if isinstance(start, DeferredStart) else start
        key = np.sort(nodes).tobytes()
        if key not in sweeps:
            sweeps[key] = Sweep(comp, nodes)
        runs.append(Run(i, front, start, rule, sweeps[key]))
        start_keys.append(key)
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

    def drop(run: Run, lower: int) -> None:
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
            if large:
                break  # no sweeps
            improved = _refine(comp, results[index][3], options.refine, target,
                               options.patience)
            if improved is not None:
                refined[index] = improved[:2]
                target = improved[:2]
                best_order, winner = improved[2], index
        # A winner as narrow as comp.narrowest is not renumbered again.
        if options.combined and not large and target[0] > comp.narrowest:
            # The winner, then each finalist from another initial front, renumbered from
            # combined level structures and swept (see .combined).
            sources = [(winner, best_order)]
            seen = {start_keys[winner] if winner < len(runs) else None}
            for _, _, index in finalists:
                key = start_keys[index] if index < len(runs) else None
                if key not in seen:
                    seen.add(key)
                    sources.append((index, results[index][3]))
            for index, numbering in sources:
                start = runs[index].start if index < len(runs) else numbering[:1]
                start = start.nodes if isinstance(start, DeferredStart) else start
                found = _combined(comp, start, numbering, target, options)
                if found is not None:
                    target, best_order, winner = found[:2], found[2], index
                    refined[index] = target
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
    front_labels = ([np.zeros(1, dtype=labels.dtype)] * len(fronts) if count == 1 else
                    [sorted_unique(labels[front.nodes]) for front in fronts])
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
        if _screened(comp, chosen + extra, options):
            screened: list[dict] = []
            symmetries = None
            if points is not None and cells is not None:
                symmetries = mesh_symmetries(points if count == 1 else points[nodes],
                                             cells if count == 1 else local_of[
                                                 cells[labels[cells[:, 0]] == c]])
            widths: list[float] = []
            order, band, prof, front = _screen(comp, chosen + extra, options, screened, widths,
                                               int(c), rcm, symmetries)
            start = next((start for f, start in chosen if f is front), None)
            # A screened numbering as narrow as comp.narrowest is kept as it is.
            if start is not None and len(start) > 1 and band > comp.narrowest and (
                    comp.n <= LEVEL_STEPS * len(start)):
                # A front of several nodes (a face) is also run by the level search in
                # every order, which copies its line-by-line order from front to front:
                # only a numbering narrower than the screened one is kept.
                edges = [(f.name, local_of[f.path]) for f in fronts
                         if f.kind == "edge" and f.path is not None and bool(mask[f.path].all())]
                ordered = start if len(start) < 3 or front.kind == "edge" else DeferredStart(
                    start, _ordering(sub, start, local_points, edges, options))
                runs = [(front, start if rule == "found" else ordered, rule)
                        for rule in options.orders]
                more: list[dict] = []
                order, band, prof, front = _search(comp, runs, options, more, int(c),
                                                   (front, order, band, prof, False))
                if not more.pop()["winner"]:  # the screened numbering, passed as finished
                    for row in screened:
                        row["winner"] = False
                screened += more
            elif start is not None and len(start) > 1 and band > comp.narrowest and options.refine:
                # A face whose level search would take more than LEVEL_STEPS numpy steps
                # (a long strip numbered from its end): midpoint sweeps of the screened
                # numbering and of RCM's instead.
                tries = [(next(r for r in screened if r["winner"]), order, front)]
                if rcm is not None:
                    tries.append((screened[0], rcm[1], rcm[0]))
                for row, numbering, origin in tries:
                    improved = _refine(comp, numbering, options.refine, (band, prof),
                                       options.patience)
                    if improved is not None:
                        band, prof, order = improved
                        front = origin
                        row.update(refined_bandwidth=band, refined_profile=prof)
                        for other in screened:
                            other["winner"] = other is row
            if comp.incidence is not None and band > comp.narrowest:  # the paper's walk
                walked = _walks(comp, chosen, widths[:len(chosen)], (band, prof), options,
                                screened, int(c))
                if walked is not None:
                    order, band, prof, front = walked
            rows += screened
            total_profile += prof
            parts.append(nodes[order])
            winners.append(front)
            if band > critical_band:
                critical, critical_band = front, band
            continue
        # Extra starts run in Cuthill-McKee's order only, unless they are all there is.
        extra_rules = ("cm",) if chosen and "cm" in options.orders else options.orders
        ordered = chosen
        if options.order_fronts:
            edges = [(front.name, local_of[front.path]) for front in fronts
                     if front.kind == "edge" and front.path is not None
                     and bool(mask[front.path].all())]
            ordered = [(front, start if len(start) < 3 or front.kind == "edge" else
                        DeferredStart(start, _ordering(sub, start, local_points, edges, options)))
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


def _screened(comp: Component, starts: list, options: SearchOptions) -> bool:
    """Whether a component is screened (:func:`_screen`) rather than searched level by
    level: it has more than ``options.large_component`` nodes, or its level search would
    take more than ``options.level_steps`` numpy steps (one per run and level: `starts`
    times the orders, times the levels of the breadth-first search from the first node
    of the first start, which are found only up to that bound)."""
    if options.large_component is not None and comp.n > options.large_component:
        return True
    if options.level_steps is None or not starts:
        return False
    most = options.level_steps // (len(starts) * len(options.orders)) + 1
    _, pointers = rooted_levels(comp.graph, int(starts[0][1][0]), most)
    return len(pointers) > most


def _next_front_size(comp: Component, start: np.ndarray, limit: float) -> int:
    """The number of unnumbered neighbours of an initial front's nodes (its next front),
    or, once that reaches `limit`, the count so far.

    Either is a lower bound of the bandwidth of a numbering from `start`: the last node
    of the next front is that far from its smallest numbered neighbour. The count is
    taken after every `limit` nodes of the front, so a large front (a whole face) that
    cannot win costs about `limit` rows, not all of its own. The rows are gathered in
    blocks of at least :data:`FRONT_BLOCK` nodes, each counted by what it adds, so a
    front that never reaches a small `limit` (a whole line) costs its own rows once;
    only the block where the count reaches `limit` is walked `limit` nodes at a time,
    on the rows already gathered.
    """
    seen = np.zeros(comp.n, dtype=bool)  # the front and the neighbours counted
    seen[start] = True
    step = len(start) if limit >= len(start) else max(int(limit), 1)
    block = step * -(-FRONT_BLOCK // step)  # the multiple of step from FRONT_BLOCK up
    count = 0

    def add(found: np.ndarray) -> tuple[np.ndarray, int]:
        """Mark the nodes of `found` not seen yet: them, and how many distinct ones."""
        fresh = np.compress(~np.take(seen, found), found)
        entries = np.arange(len(fresh))
        np.put(comp.tag, fresh, entries)  # each node keeps one entry's index
        seen[fresh] = True
        return fresh, int(np.count_nonzero(np.take(comp.tag, fresh) == entries))

    for low in range(0, len(start), block):
        lengths, found = row_gather(comp.graph, start[low:low + block])
        fresh, added = add(found)
        if count + added < limit:
            count += added
            continue
        seen[fresh] = False  # the same rows again, `step` nodes at a time
        ends = np.cumsum(lengths)[step - 1::step].tolist()
        for first, last in zip([0, *ends], [*ends, len(found)], strict=True):
            count += add(found[first:last])[1]
            if count >= limit:
                break
        break
    return count


def _screen(comp: Component, starts: list[tuple[Front, np.ndarray]], options: SearchOptions,
            rows: list[dict], widths: list, component: int, rcm=None,
            symmetries: Symmetries | None = None):
    """The best numbering of a large component: (order, bandwidth, profile, front).

    Each initial front is numbered once, by :class:`BreadthFirst` (order ``"bfs"``),
    unless the first front it meets (the unnumbered neighbours of its nodes) is at
    least as wide as the best bandwidth so far: its last node is that far from its
    smallest numbered neighbour. `rcm` (see :func:`_search`) is the first candidate.
    With the component's `symmetries`, a front that is the mirror image of one numbered
    before is not numbered again: its candidate is that numbering's image (order
    ``"image"``, the same bandwidth and profile, row ``image_of`` the front's name); the
    image of a front dropped on its first front is dropped on the same bound, uncounted.
    The smallest bandwidth wins, then the smallest profile, then the first; the winner
    is reversed when that lowers its profile. Each of `starts` gets, in `widths`, the
    number of nodes of its widest breadth-first level after the first, or of its first
    front when that is at least the best bandwidth found before it (so at least the
    final one): no numbering front by front from it is narrower.
    """
    best = None  # (bandwidth, profile, index, order)
    found: list[tuple[Front, str, int, int | None, bool]] = []
    widest: list[float] = [np.inf] * (rcm is not None)  # per row of found
    earlier: dict[int, list] = {}  # size -> [index, nodes, moments] of numbered or dropped
    image_of: dict[int, int] = {}
    search = BreadthFirst(comp, max((len(start) for _, start in starts), default=0))
    if rcm is not None:
        front, order, band, prof, flipped = rcm
        found.append((front, "rcm", band, prof, flipped))
        best = (band, prof, 0, order)
    for front, start in starts:
        if symmetries is not None and len(start) in earlier:
            original = symmetries.image_of(start, earlier[len(start)])
            if original is not None:
                image_of[len(found)] = original
                widest.append(widest[original])  # a symmetry maps levels onto levels
                found.append((front, "image", *found[original][2:4], False))
                continue
        first = _next_front_size(comp, start, np.inf if best is None else best[0])
        if best is not None and first >= best[0]:
            # Its images meet as wide a first front: they are dropped on this bound too
            # (the best bandwidth only narrows).
            earlier.setdefault(len(start), []).append([len(found), start, None])
            widest.append(first)
            found.append((front, "bfs", first, None, False))
            continue
        numbered = search.number(comp, start, np.inf if best is None else best[0])
        widest.append(np.inf if numbered is None else search.widest)
        if numbered is None:
            found.append((front, "bfs", first, None, False))
            continue
        order, band, prof = numbered
        earlier.setdefault(len(start), []).append([len(found), start, None])
        found.append((front, "bfs", band, prof, False))
        if best is None or (band, prof) < best[:2]:
            best = (band, prof, len(found) - 1, order)
    band, prof, winner, order = best
    front, rule, _, _, flipped = found[winner]
    if rule == "bfs" and options.reverse:  # reversed when that lowers the profile
        backward = comp.reversed_profile(inverse_permutation(order, np.int32))
        if backward < prof:
            prof, order = backward, order[::-1]
            found[winner] = (front, rule, band, prof, True)
    for index, (front, rule, b, p, flipped) in enumerate(found):
        rows.append({"component": component, "front": front.name, "kind": front.kind,
                     "size": int(front.size), "order": rule,
                     "start_size": len(starts[index - (rcm is not None)][1])
                     if rule != "rcm" else 1,
                     "bandwidth": int(b), "profile": None if p is None else int(p),
                     "abandoned": p is None, "reversed": bool(flipped),
                     "refined_bandwidth": None, "refined_profile": None,
                     "winner": index == winner})
        if index in image_of:
            rows[-1]["image_of"] = found[image_of[index]][0].name
    widths[:] = widest[rcm is not None:]
    return order, band, prof, found[winner][0]


def _walks(comp: Component, starts: list[tuple[Front, np.ndarray]], widths: list,
           best: tuple[int, int], options: SearchOptions, rows: list[dict], component: int):
    """The paper's walk (order ``"found"``, one compiled search each: see
    :class:`BreadthFirst`) from each of `starts` whose widest level (`widths`, see
    :func:`_screen`) is narrower than the bandwidth of `best` ``(bandwidth, profile)``:
    the best ``(order, bandwidth, profile, front)`` that beats `best`, reversed when that
    lowers its profile, or None. Each walk adds its row to `rows`; a winner takes the
    ``winner`` flag from the others.
    """
    walk, winner = None, None
    for (front, start), width in zip(starts, widths, strict=True):
        if width >= best[0]:
            continue
        if walk is None:
            walk = BreadthFirst(comp, max(len(s) for _, s in starts), walk=True)
        numbered = walk.number(comp, start, 0)  # (its widest level is known)
        if numbered is None:
            continue
        order, band, prof = numbered
        flipped = False
        if options.reverse and band <= best[0]:
            backward = comp.reversed_profile(inverse_permutation(order, np.int32))
            if backward < prof:
                prof, order, flipped = backward, order[::-1], True
        rows.append({"component": component, "front": front.name, "kind": front.kind,
                     "size": int(front.size), "order": "found", "start_size": len(start),
                     "bandwidth": band, "profile": prof, "abandoned": False,
                     "reversed": flipped, "refined_bandwidth": None,
                     "refined_profile": None, "winner": False})
        if (band, prof) < best:
            best, winner = (band, prof), (order, band, prof, front, rows[-1])
    if winner is None:
        return None
    for row in rows:
        row["winner"] = row is winner[4]
    return winner[:4]


def _ordering(graph, start, points, edges, options):
    """A function that returns :func:`_ordered_start` of these arguments."""
    return lambda: _ordered_start(graph, start, points, edges, options)


def _ordered_start(graph: sp.csr_matrix, start: np.ndarray, points, edges, options):
    """The nodes of an initial front, ordered by a frontal numbering of the front itself.

    A side surface is numbered line by line from the best of the boundary
    edges (`edges`: (name, local path) pairs) that lie in it, the way the
    front will be copied from level to level; a front without such edges
    starts from a pseudo-peripheral node of its own graph.
    """
    position = np.full(graph.shape[0], -1, dtype=np.intp)
    position[start] = np.arange(len(start))
    lengths, found = row_gather(graph, start)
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


def _component(nodes, graph: sp.csr_matrix, points, cells, positions=None) -> Component:
    if cells is None:
        positions = None
    elif positions is None:
        positions = cell_positions(cells, len(nodes))
    return Component(nodes, graph, points, cells, positions)
