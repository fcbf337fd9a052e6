"""Combined level structures (Gibbs, Poole and Stockmeyer): numberings that refine the search's.

The levels of a frontal numbering are the breadth-first levels from its initial front;
the widest of them bounds how narrow the numbering can be. Gibbs, Poole and Stockmeyer
(1976) combine the levels from the two ends of a body: each node has a level counted from
the front (`down`) and one counted back from the far end (`up`); nodes on which the two
agree keep it, and each connected piece of the others takes, as a whole, the levels from
whichever end makes the widest level narrower (largest pieces first). Every edge still
joins nodes of the same or adjacent levels, and the widest level is often narrower than
either end's. The nodes are then numbered level by level, each level by the smallest
number among a node's neighbours (Cuthill and McKee's rule), then by degree, then by the
numbering being refined; :mod:`.search` improves the result by midpoint sweeps.

Everything is done a level, or a piece, at a time with numpy.
"""

from __future__ import annotations

import numpy as np

from ..topology import float_pattern, pattern_components
from ._levels import Component, inverse_permutation, local_stats, row_gather

__all__ = ["combined_levels", "combined_numberings", "distances", "free_pieces",
           "level_numbering"]


def distances(comp: Component, start: np.ndarray) -> np.ndarray:
    """The breadth-first level of each node from the nodes `start` (local numbers): (nc,)
    int64, -1 where not reached."""
    from scipy.sparse.csgraph import dijkstra  # (on first use: see topology)

    found = dijkstra(float_pattern(comp.graph), directed=True,
                     indices=np.asarray(start, dtype=np.intp), unweighted=True, min_only=True)
    return np.where(np.isinf(found), -1, found).astype(np.int64)


def free_pieces(comp: Component, down: np.ndarray, up: np.ndarray) -> list[np.ndarray]:
    """The connected pieces of the nodes where ``down != down.max() - up`` (local nodes),
    largest first (then in the order of their smallest node): those of
    :func:`combined_levels`, which are the same with `down` and `up` swapped when both
    reach as far."""
    free = np.flatnonzero(down != int(down.max()) - up)
    if len(free) == 0:
        return []
    count, labels = pattern_components(comp.graph[free][:, free].tocsr())
    members = np.argsort(labels, kind="stable")
    bounds = np.searchsorted(labels[members], np.arange(count + 1))
    return [free[members[bounds[piece]:bounds[piece + 1]]]
            for piece in np.argsort(-np.diff(bounds), kind="stable").tolist()]


def combined_levels(comp: Component, down: np.ndarray, up: np.ndarray,
                    pieces: list[np.ndarray] | None = None) -> np.ndarray:
    """The combined level of each node: (nc,) int64, from 0.

    `down` and `up` ((nc,) ints) are breadth-first levels from a front and from the far
    end (:func:`distances`). With ``h = down.max()``, a node where ``down == h - up`` keeps
    that level; each connected piece of the other nodes (`pieces`, default
    :func:`free_pieces`) takes all its levels from `down` or all from ``h - up``,
    whichever makes the widest level (with the pieces placed before it) narrower, `down`
    on ties; the largest pieces are placed first. A piece costs its own nodes and levels.
    """
    mirrored = int(down.max()) - up
    level = down.copy()
    if pieces is None:
        pieces = free_pieces(comp, down, up)
    if not pieces:
        return level
    lowest = min(int(down.min()), int(mirrored.min()))
    size = max(int(down.max()), int(mirrored.max())) - lowest + 1
    kept = down == mirrored
    width = np.bincount(down[kept] - lowest, minlength=size)
    widest = int(width.max(initial=0))
    for nodes in pieces:
        # The widest level with the piece placed either way: it only adds to the
        # levels it spans.
        tried = []
        for levels in (down[nodes] - lowest, mirrored[nodes] - lowest):
            first = int(levels.min())
            added = width[first:int(levels.max()) + 1] + np.bincount(levels - first)
            tried.append((max(widest, int(added.max())), first, added))
        (down_widest, *_), (up_widest, *_) = tried
        chosen = tried[1] if up_widest < down_widest else tried[0]
        if chosen is tried[1]:
            level[nodes] = mirrored[nodes]
        widest, first, added = chosen
        width[first:first + len(added)] = added
    return level - level.min()


def level_numbering(comp: Component, level: np.ndarray, rank: np.ndarray) -> np.ndarray:
    """A numbering level by level: (nc,) local nodes in new order.

    Level 0 in the order of `rank` ((nc,) ints, e.g. an earlier numbering); each later
    level by the smallest number among a node's neighbours numbered before it (nodes
    without one last), then by degree, then by `rank`. The rows of all the nodes are
    gathered once, level after level.
    """
    order = np.lexsort((rank, level))
    bounds = np.searchsorted(level[order], np.arange(int(level.max()) + 2))
    lengths, found = row_gather(comp.graph, order)
    ends = np.cumsum(lengths)
    offsets = ends - lengths
    ties = np.take(comp.degree, order).astype(np.int64) * comp.n + np.take(rank, order)
    new = np.full(comp.n, comp.n, dtype=np.int64)  # comp.n: not numbered yet
    for k in range(len(bounds) - 1):
        low, high = int(bounds[k]), int(bounds[k + 1])
        if k and high > low:
            first = offsets[low]
            smallest = np.minimum.reduceat(np.take(new, found[first:ends[high - 1]]),
                                           offsets[low:high] - first)
            order[low:high] = order[low:high][np.lexsort((ties[low:high], smallest))]
        np.put(new, order[low:high], np.arange(low, high))
    return order


def combined_numberings(comp: Component, start: np.ndarray, order: np.ndarray):
    """The level numberings of the combined levels of `start` and the far end, both ways:
    a list of two (order, bandwidth, profile, extremes), each order new -> local,
    reversed when that lowers the profile, and ``(low, high)`` its
    ``comp.extremes``.

    `start` are local nodes (the initial front of the numbering `order`, new -> local,
    whose positions break ties); the far end is the last breadth-first level from
    `start`. The levels are combined once from each end (``down`` from `start`, then from
    the far end).
    """
    rank = inverse_permutation(order)
    down = distances(comp, start)
    up = distances(comp, np.flatnonzero(down == down.max()))
    pieces = free_pieces(comp, down, up)
    swapped = pieces if up.max() == down.max() else None
    found = []
    for levels in (combined_levels(comp, down, up, pieces),
                   combined_levels(comp, up, down, swapped)):
        numbering = level_numbering(comp, levels, rank)
        new = inverse_permutation(numbering)
        low, high = comp.extremes(new)
        band, forward, backward = local_stats(comp, new, (low, high))
        if backward < forward:
            last = comp.n - 1
            found.append((numbering[::-1], band, backward, (last - high, last - low)))
        else:
            found.append((numbering, band, forward, (low, high)))
    return found
