"""The checks of a composition for parts inside each other: nodes and cells.

Run for every step of a composition (:func:`~stitchmesh.composition.compose`)
at once, on a :class:`~stitchmesh.composition.Stack` of the parts, beside the
checks of :mod:`stitchmesh.composition_checks`: :func:`check_inside` finds
boundary nodes of one part without partner deep inside another,
:func:`check_cells_inside` cells of one part whose centroids lie deep inside
another. Either means that the parts overlap; the second also where no
boundary says so (a block repeating another's cells with other divisions
shares no facet with it and may have no boundary node inside it). Only the
cells of parts whose boxes overlap with some volume are looked at, and of those
only the ones whose centroids lie in the other part's box, so that parts that
merely touch cost nothing. A failure is a ``(step, order, StepFailure)`` as in
:mod:`stitchmesh.composition_checks`.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from . import geometry
from .arrays import column_bounds, member, row_max, sorted_unique
from .composition_checks import overlap_failure
from .errors import OverlappingPartsError
from .tolerances import TOUCH_RELATIVE

__all__ = [
    "CELLS_INSIDE_ORDER",
    "check_cells_inside",
    "check_inside",
    "inside_parts",
    "overlapping_boxes",
]

CELLS_INSIDE_ORDER = 6
"""The rank of this check's failure among the failures of one step: after every
check of :mod:`stitchmesh.composition_checks` (those name the cause more closely)."""


def overlapping_boxes(lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Pairs of boxes whose interiors overlap: (p, 2) ints, the smaller index first, in
    increasing order.

    `lower`, `upper` (k, dim) are the boxes' corners; boxes that only touch are no
    pair. Two boxes overlap when their centres lie closer on every axis than their
    half-extents summed. The boxes are taken in classes of like size
    (:func:`~stitchmesh.geometry.size_classes`); for each two classes, a KD-tree
    over the centres scaled by the classes' largest half-extents summed finds the
    pairs less than one apart (in the largest coordinate difference), and every
    candidate is tested.
    """
    k = len(lower)
    centres, halves = (lower + upper) / 2, (upper - lower) / 2
    largest = row_max(halves)
    magnitude = float(np.abs(centres).max(initial=0.0)) + float(np.abs(halves).max(initial=0.0))
    classes = geometry.size_classes(largest)
    reach = [column_bounds(halves[members])[1] for members in classes]
    found = []
    for i, first in enumerate(classes):
        for j in range(i, len(classes)):
            scale = reach[i] + reach[j]
            if not (scale > 0).all():  # no box of the two overlaps another
                continue
            # a margin far above the round-off of the centres, in scaled units
            radius = 1 + 1e-6 + 1e-12 * magnitude / float(scale.min())
            tree = _tree(centres[first] / scale)
            if i == j:
                pairs = tree.query_pairs(radius, p=np.inf, output_type="ndarray")
                found.append((first[pairs[:, 0]], first[pairs[:, 1]]))
            else:
                second = classes[j]
                pairs = tree.sparse_distance_matrix(_tree(centres[second] / scale), radius,
                                                    p=np.inf, output_type="ndarray")
                found.append((first[pairs["i"]], second[pairs["j"]]))
    if not found:
        return np.empty((0, 2), dtype=np.intp)
    a = np.concatenate([pair[0] for pair in found]).astype(np.intp, copy=False)
    b = np.concatenate([pair[1] for pair in found]).astype(np.intp, copy=False)
    keep = ((lower[a] < upper[b]) & (lower[b] < upper[a])).all(axis=1)
    a, b = a[keep], b[keep]
    pairs = sorted_unique(np.minimum(a, b) * k + np.maximum(a, b))
    return np.stack([pairs // k, pairs % k], axis=1)


def _tree(points: np.ndarray) -> cKDTree:
    """A KD-tree over `points` built for few queries (unbalanced, leaves of 16: the
    fastest here on grids of boxes)."""
    return cKDTree(points, leafsize=16, balanced_tree=False, compact_nodes=False)


def inside_parts(stack, points: np.ndarray, parts: np.ndarray):
    """Which of `points` lie inside the part each is tested against, by ray parity.

    `points` (p, dim) are tested against the parts `parts` (p,): against each
    part's boundary (its straight facets through their corners). Returns the
    rows of the points inside (r,), their depths (r,) (distance to that
    boundary) and the cells (r,) that own the nearest facets, part by part.
    """
    corners = stack.info.facet_corners
    found = []
    for b in np.unique(parts):
        rows = np.flatnonzero(parts == b)
        facets = stack.facets[stack.facet_offset[b]:stack.facet_offset[b + 1]]
        facet_corners = stack.points[facets[:, :corners]]
        odd = np.flatnonzero(geometry.ray_crossings(points[rows], facet_corners) % 2 == 1)
        if len(odd):
            depth, nearest = geometry.distance_to_facets(points[rows[odd]], facet_corners)
            found.append((rows[odd], depth, stack.owners[stack.facet_offset[b] + nearest]))
    if not found:
        return np.empty(0, dtype=np.intp), np.empty(0), np.empty(0, dtype=np.intp)
    return tuple(np.concatenate(column) for column in zip(*found, strict=True))


def check_inside(stack, numbers, new) -> list:
    """Boundary nodes of one part without partner in another, deep inside it.

    Each boundary node is tested against the parts whose boxes hold it
    (shrunk by a tenth of its part's shortest boundary edge), at the step of
    the later of its first part and that part, by ray parity against that
    part's boundary (its straight facets through their corners). A node is
    inside when it is deeper than ``TOUCH_RELATIVE`` times its own shortest
    boundary edge: a node on the other part's boundary, or within round-off of
    it, is not inside. Such a node means that the parts overlap (a subarea
    placed wrongly), which stitching would turn into overlapping cells.
    """
    k, info = stack.k, stack.info
    if k == 1:
        return []
    # Nodes with a partner lie on another part's boundary: their parts meet there
    # (a part that covers them is found through its own nodes or its facets).
    number_count = np.bincount(numbers[stack.bnodes])
    lonely = np.flatnonzero(number_count[numbers[stack.bnodes]] == 1)
    shrink = TOUCH_RELATIVE * float(stack.shortest.min())
    node, owner = geometry.boxes_holding(stack.points[stack.bnodes[lonely]], stack.lower + shrink,
                                 stack.upper - shrink)
    if len(node) == 0:
        return []
    node = lonely[node]
    bnode_part = stack.bnode_part
    x = stack.points[stack.bnodes[node]]
    delta = TOUCH_RELATIVE * stack.shortest[bnode_part[node]][:, None]
    kept = ((x > stack.lower[owner] + delta) & (x < stack.upper[owner] - delta)).all(axis=1)
    kept &= bnode_part[node] != owner
    node, owner = node[kept], owner[kept]
    if len(node) == 0:
        return []
    # one test per node of the result and part; none where the node is one of its own
    number = numbers[stack.bnodes[node]]
    members = np.unique(numbers[stack.bnodes] * k + bnode_part)
    kept = ~member(number * k + owner, members)
    pair = np.unique((number * k + owner)[kept])
    if len(pair) == 0:
        return []
    number, owner = pair // k, pair % k
    first = stack.bnodes[new[stack.bnodes]]  # the first stacked node of each number
    by_number = np.empty(int(numbers.max()) + 1, dtype=np.intp)
    by_number[numbers[first]] = first
    stacked = by_number[number]
    node_part = np.searchsorted(stack.node_offset, stacked, side="right") - 1
    segments = info.facet_segments
    rows, depth, other_cells = inside_parts(stack, stack.points[stacked], owner)
    # each node's shortest boundary edge in its own part
    size = np.empty(len(rows))
    for i, row in enumerate(rows):
        p = node_part[row]
        own = stack.facets[stack.facet_offset[p]:stack.facet_offset[p + 1]]
        ends = own[:, segments]  # (f, s, 2)
        at = (ends == stacked[row]).any(axis=2)
        lengths = np.linalg.norm(stack.points[ends[..., 1]] - stack.points[ends[..., 0]],
                                 axis=-1)
        size[i] = lengths[at].min()
    deep = depth > TOUCH_RELATIVE * size
    failures = []
    for row, d, cell in zip(rows[deep], depth[deep], other_cells[deep], strict=True):
        p, b = int(node_part[row]), int(owner[row])
        failures.append((max(p, b), 2 if p > b else 3, row, float(d), int(cell)))
    if not failures:
        return []
    s, order = min((f[0], f[1]) for f in failures)
    chosen = [f for f in failures if (f[0], f[1]) == (s, order)]
    _, _, row, depth, other_cell = min(chosen, key=lambda f: (f[2]))
    p = int(node_part[row])
    own_facets = stack.facets[stack.facet_offset[p]:stack.facet_offset[p + 1]]
    own_cell = int(stack.owners[stack.facet_offset[p]
                               + np.flatnonzero((own_facets == stacked[row]).any(axis=1))[0]])
    union_label, part_label = stack.union_label(s), stack.labels_of(s, s)
    if order == 2:  # a node of the added part inside the union
        shown, inner, outer = stacked[row] - stack.node_offset[s], part_label, union_label
        cells = [other_cell, own_cell]
    else:
        shown, inner, outer = number[row], union_label, part_label
        cells = [own_cell, other_cell]
    error = OverlappingPartsError(
        f"parts {union_label} and {part_label} overlap: {len(chosen)} boundary node(s) of "
        f"{inner} lie inside {outer} (node {shown} at "
        f"{np.round(stack.points[stacked[row]], 6).tolist()}, {depth:g} deep); place "
        "the parts so that they only share boundaries", np.array(cells),
        (union_label, part_label), nodes=len(chosen))
    return [(s, order, overlap_failure(stack, s, error))]


def check_cells_inside(stack) -> list:
    """Cells of one part whose centroids lie inside another part: the parts overlap.

    Each pair of parts whose boxes (shrunk by ``TOUCH_RELATIVE`` times their
    shortest boundary edges) overlap is tested both ways, at the step of the
    later part: the cells of one at its boundary (owning a boundary facet) whose
    centroids (of their corners) lie in the other's shrunk box are tested by
    ray parity against the other's boundary
    (its straight facets through their corners), and one that lies deeper
    than ``TOUCH_RELATIVE`` times its own part's shortest boundary edge is
    inside. The centroid of a cell lies inside its own part, half a cell from
    its boundary; parts that meet only at their boundaries have none inside
    each other. None for frames and shells (cells of a lower dimension than
    the space).
    """
    k, info = stack.k, stack.info
    if k == 1 or stack.frame or info.dim != stack.points.shape[1]:
        return []
    shrink = (TOUCH_RELATIVE * stack.shortest)[:, None]
    lower, upper = stack.lower + shrink, stack.upper - shrink
    pairs = overlapping_boxes(lower, upper)
    if len(pairs) == 0:
        return []
    # directed: the cells of `tested` against the part `against`
    tested = np.concatenate([pairs[:, 0], pairs[:, 1]])
    against = np.concatenate([pairs[:, 1], pairs[:, 0]])
    # the cells at the boundaries of the parts tested (a part overlapping another
    # without a boundary node inside it has them inside it too)
    offset = stack.cell_offset
    cells = sorted_unique(stack.owners[np.isin(stack.facet_part, tested)])
    centroids = stack.points[stack.cells[cells, :info.corners]].mean(axis=1)
    row, box = geometry.boxes_holding(centroids, lower, upper)
    cell_part = stack.part_of_cells(cells[row])
    wanted = np.unique(tested * k + against)
    keep = np.isin(cell_part * k + box, wanted)
    row, box, cell_part = row[keep], box[keep], cell_part[keep]
    rows, depth, other_cells = inside_parts(stack, centroids[row], box)
    deep = depth > TOUCH_RELATIVE * stack.shortest[cell_part[rows]]
    failures = [(max(int(cell_part[r]), int(box[r])), int(cell_part[r]), int(cells[row[r]]),
                 float(d), int(other))
                for r, d, other in zip(rows[deep], depth[deep], other_cells[deep], strict=True)]
    if not failures:
        return []
    s = min(f[0] for f in failures)
    chosen = [f for f in failures if f[0] == s]
    # the added part's cells first, then the earliest cell
    _, p, cell, depth, other_cell = min(chosen, key=lambda f: (f[1] != s, f[2]))
    union_label, part_label = stack.union_label(s), stack.labels_of(s, s)
    inner, outer = (part_label, union_label) if p == s else (union_label, part_label)
    shown = cell - offset[p] if p == s else cell
    count = sum(1 for f in chosen if (f[1] == s) == (p == s))  # of the one side
    centroid = stack.points[stack.cells[cell, :info.corners]].mean(axis=0)
    error = OverlappingPartsError(
        f"parts {union_label} and {part_label} overlap: {count} cell(s) of {inner} lie "
        f"inside {outer} (cell {shown}, its centroid at {np.round(centroid, 6).tolist()}, "
        f"{depth:g} deep); place the parts so that they only share boundaries",
        np.array([other_cell, cell] if p == s else [cell, other_cell]),
        (union_label, part_label), cells_inside=count)
    return [(s, CELLS_INSIDE_ORDER, overlap_failure(stack, s, error))]
