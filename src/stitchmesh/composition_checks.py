"""The checks of every step of a one-pass composition.

Each step of a composition (:func:`~stitchmesh.composition.compose`)
stitches one part onto the union of the parts before it; these functions run
:func:`~stitchmesh.stitch.stitch`'s checks for every step at once on a
:class:`~stitchmesh.composition.Stack` of the parts, and only where parts come
near each other: :func:`eps_failure` (an eps that
merges nodes of one part, or pairs nodes ambiguously), :func:`glue_failures`
(glued facets that face the same way: overlapping parts), :func:`check_touching`
(facets lying against another part's without partners: a non-conforming
interface, the test of :func:`~stitchmesh.conformity.overlapping_facets`),
and :func:`step_warnings` (a part that shares no node, or nodes but no
facet, with those before it).

A failure is ``(step, order, StepFailure)``: the composition reports the
failure of the first step, and at that step the one with the smallest order,
the error that :func:`~stitchmesh.stitch.stitch` would raise first.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_array
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from . import geometry
from .arrays import member, row_max, sorted_unique
from .cells import facet_keys
from .errors import (
    DisconnectedWarning,
    HingeWarning,
    NonConformingInterfaceError,
    OverlappingPartsError,
    ParameterError,
)
from .tolerances import (
    CURVED_TOUCH_RELATIVE,
    FACING_COSINE,
    JOINED_FACING_COSINE,
    TOUCH_RELATIVE,
)

__all__ = [
    "StepFailure",
    "check_touching",
    "describe_mismatch",
    "eps_failure",
    "facet_geometry",
    "glue_failures",
    "interior_failures",
    "member",
    "mismatch_failure",
    "near",
    "opposite",
    "overlap_failure",
    "step_warnings",
    "take_geometry",
    "touching",
]


class StepFailure(Exception):
    """Step `step` of a composition failed with `error` (a CompositionError).

    Raised and caught inside :func:`~stitchmesh.composition.compose`, which
    raises `error` itself.
    """

    def __init__(self, step: int, error: Exception):
        super().__init__(str(error))
        self.step = step
        self.error = error


def opposite(f: np.ndarray, g: np.ndarray) -> np.ndarray:
    """Whether each facet of `f` runs the other way round from the same facet of `g`.

    `f` and `g` are (k, c) corner nodes of facets with the same node sets; two
    cells meeting at a facet see it with opposite orientations (cells lying on
    the same side of it see it the same way round). Returns (k,) bool.
    """
    if f.shape[1] == 2:
        return f[:, 0] == g[:, 1]
    position = np.argmax(g == f[:, :1], axis=1)
    before = g[np.arange(len(g)), (position - 1) % g.shape[1]]
    return before == f[:, 1]


def facet_geometry(points: np.ndarray, cells: np.ndarray, info, facets: np.ndarray,
                    owners: np.ndarray):
    """Corners, centroids, unit outward normals, sizes, radii and lengths of boundary facets.

    `points` (n, dim) and `cells` (m, nu) hold the facets' nodes and their owner
    cells; `info` is the cell type's :class:`~stitchmesh.cells.CellType`. The
    size is the smaller of the facet's shortest side and the thickness of its
    cell (twice the distance from the facet's centroid to the cell's centroid
    along the normal): the finest local length. The length is the facet's
    longest side (along a curved surface, the side that spans the curvature).
    Only the corner nodes of facets and cells with mid nodes are used (the
    straight facet).
    """
    corners = points[facets[:, : info.facet_corners]]  # (f, k, dim)
    centroids = corners.mean(axis=1)
    if corners.shape[2] == 2:  # edges of counter-clockwise quads: outward is to the right
        side = corners[:, 1] - corners[:, 0]
        normals = np.stack([side[:, 1], -side[:, 0]], axis=1)
    else:  # counter-clockwise seen from outside
        normals = np.cross(corners[:, 2] - corners[:, 0], corners[:, 3] - corners[:, 1])
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)
    cell_centroids = points[cells[owners][:, : info.corners]].mean(axis=1)
    heights = 2 * np.abs(np.einsum("ij,ij->i", centroids - cell_centroids, normals))
    all_sides = np.linalg.norm(np.roll(corners, -1, axis=1) - corners, axis=-1)
    sides = all_sides.min(axis=1)
    radii = np.linalg.norm(corners - centroids[:, None, :], axis=-1).max(axis=1)
    return corners, centroids, normals, np.minimum(heights, sides), radii, all_sides.max(axis=1)


def touching(mine, theirs, joined, eps):
    """Which pairs of facets lie against each other.

    `mine` and `theirs` are the :func:`facet_geometry` tuples of the two facets
    of each pair, row by row (p rows each); `joined` (p,) bool says whether the
    two share a node; `eps` is a float or (p,) floats. Returns (p,) bool.
    """
    my_corners, centroids, normals, heights, _, lengths = mine
    corners, other_centroids, other_normals, other_heights, _, other_lengths = theirs
    cosine = np.einsum("ij,ij->i", normals, other_normals)
    facing = cosine < -np.where(joined, JOINED_FACING_COSINE, FACING_COSINE)
    on = np.zeros(len(joined), dtype=bool)
    rows = np.flatnonzero(facing)
    if len(rows) == 0:
        return on
    joined = joined[rows]
    distance = geometry.point_facet_distance(centroids[rows], corners[rows])
    limit = TOUCH_RELATIVE * np.minimum(heights[rows], other_heights[rows])
    shorter = np.minimum(lengths[rows], other_lengths[rows])
    # The wide limit only for a facet lying over the other (its centroid projects into
    # it): not for facets side by side in one plane, as where two parts meet at an edge.
    offset = np.abs(np.einsum("ij,ij->i", centroids[rows] - other_centroids[rows],
                              other_normals[rows]))
    over = distance**2 - offset**2 <= (TOUCH_RELATIVE * shorter) ** 2
    # ... and lying along it: every corner within CURVED_TOUCH_RELATIVE of the longer
    # facet's length. Chords of one arc divided in two ways do (the arc's nodes are
    # within a fifth of a chord spanning up to 90 degrees of it); the two sides of a
    # wedge opening from the shared node do not, unless it is thinner than about 17
    # degrees (its far corner is sin(angle) of a length away).
    longer = np.maximum(lengths[rows], other_lengths[rows])
    along = np.ones(len(rows), dtype=bool)
    for k in range(my_corners.shape[1]):
        along &= (geometry.point_facet_distance(my_corners[rows, k], corners[rows])
                  <= CURVED_TOUCH_RELATIVE * longer)
    wide = joined & over & along
    limit = np.where(wide, np.maximum(limit, CURVED_TOUCH_RELATIVE * shorter), limit)
    eps = eps[rows] if np.ndim(eps) else eps
    on[rows] = distance < np.maximum(limit, eps)
    return on


def take_geometry(geometry, index):
    return tuple(array[index] for array in geometry)


def describe_mismatch(names: str, error: NonConformingInterfaceError) -> str:
    """How a composition words a non-conforming interface with the parts `names`."""
    return (f"does not conform to {names}: {error.unmatched} boundary node(s) lie on the "
            f"other's boundary with no partner within eps={error.eps:g} (largest gap "
            f"{error.max_gap:g}); use the same divisions and grading on the shared side")


def _eps_error(stack, step, order, message) -> tuple:
    error = ParameterError(message, field="eps", value=float(stack.eps[step]))
    return (step, order, stack.failure(step, f"{stack.subject(step)}: {error}", (), error))


def eps_failure(stack, low, high, other, first, joined, bnumbers, chained: bool):
    """The first step whose eps merges nodes of one part, or pairs nodes ambiguously.

    Parameters
    ----------
    stack : Stack
    low, high : (p,) int ndarrays
        The pairs of boundary nodes (rows of ``stack.bnodes``) within their
        step's eps, ``low < high``, in any order.
    other : (p,) bool ndarray
        Whether the two nodes of a pair belong to different parts.
    first : (B,) int ndarray
        Each boundary node's earliest coincident node (itself if none).
    joined : (j,) int ndarray
        The boundary nodes that take an earlier node's number, increasing.
    bnumbers : (B,) int ndarray
        Each boundary node's number in the result.
    chained : bool
        Whether some node's earliest coincident node is not one of its pairs
        (only then can a node be merged with one eps or more away).

    Returns
    -------
    StepFailure or None
        When several pairs fail alike, the one of the earliest step and the
        smallest node numbers is named.
    """
    part, bnodes, points = stack.bnode_part, stack.bnodes, stack.points
    failures = []
    if not other.all():
        same_low, same_high = low[~other], high[~other]
        step = np.maximum(part[same_high], 1)
        gap = np.abs(points[bnodes[same_low]] - points[bnodes[same_high]]).max(axis=1)
        i = np.lexsort((same_high, gap, same_low, step))[0]  # the first node, its nearest
        s, owner = int(step[i]), int(part[same_low[i]])
        label = stack.labels_of(owner, s)
        nodes = bnodes[[same_low[i], same_high[i]]]
        a, b = nodes - stack.node_offset[owner]
        failures.append(_eps_error(
            stack, s, 0 if owner < s else 1,
            f"{stack.eps[s]:g} would merge nodes {a} and {b} of the same part {label} "
            f"(they are {np.abs(points[nodes[0]] - points[nodes[1]]).max():g} apart); "
            "choose a smaller eps"))
        low, high = low[other], high[other]
    # a node of the part being added within eps of two nodes of the union
    differ = np.flatnonzero(bnumbers[low] != bnumbers[high])
    # a node of the union within eps of two nodes of the part being added: the first
    # step's, the union's first such node, its two nearest. Where every node takes the
    # number of each union node it pairs with (no `differ`), such a union node gives two
    # nodes of one part its number: none does when the parts' joined nodes keep
    # distinct numbers, and the search is skipped.
    twice = []
    if len(differ) or _numbers_repeat(part[joined], bnumbers[joined], len(points) + 1):
        keys = part[high] * (len(points) + 1) + bnumbers[low]
        ordered = np.sort(keys)
        repeats = ordered[1:][ordered[1:] == ordered[:-1]]
        repeated = np.flatnonzero(member(keys, repeats)) if len(repeats) else repeats
        pair_low, pair_high, keys = low[repeated], high[repeated], keys[repeated]
        # (a union node in several earlier parts pairs with a node once)
        _, once = np.unique(keys * len(bnodes) + pair_high, return_index=True)
        pair_low, pair_high, keys = pair_low[once], pair_high[once], keys[once]
        gap = np.abs(points[bnodes[pair_low]] - points[bnodes[pair_high]]).max(axis=1)
        order = np.lexsort((pair_high, gap, keys))
        twice = np.flatnonzero(keys[order][1:] == keys[order][:-1])
    if len(twice):
        j = twice[0]
        s = int(part[pair_high[order[j]]])
        a, b = bnodes[pair_high[order[[j, j + 1]]]] - stack.node_offset[s]
        failures.append(_eps_error(
            stack, s, 2, f"{stack.eps[s]:g} is too large: node {bnumbers[pair_low[order[j]]]} of "
            f"{stack.union_label(s)} is within eps of both nodes {a} and {b} of "
            f"{stack.labels_of(s, s)}; choose a smaller eps"))
    if len(differ):
        i = differ[np.lexsort((low[differ], high[differ], part[high[differ]]))[0]]
        s = int(part[high[i]])
        a, b = sorted((int(bnumbers[low[i]]), int(bnumbers[high[i]])))
        node = bnodes[high[i]] - stack.node_offset[s]
        failures.append(_eps_error(
            stack, s, 3, f"{stack.eps[s]:g} is too large: nodes {a} and {b} of "
            f"{stack.union_label(s)} are both within eps of node {node} of "
            f"{stack.labels_of(s, s)}; choose a smaller eps"))
    # a chain: a node merged with an earlier node eps or more away
    if chained:
        gap = np.abs(points[bnodes[joined]] - points[bnodes[first[joined]]]).max(axis=1)
        far = gap >= stack.eps[part[joined]]
        if far.any():
            i = joined[np.flatnonzero(far)[np.argmin(part[joined[far]])]]
            s = int(part[i])
            failures.append(_eps_error(
                stack, s, 3, f"{stack.eps[s]:g} is too large: it chains node "
                f"{bnodes[i] - stack.node_offset[s]} of {stack.labels_of(s, s)} to node "
                f"{bnumbers[i]} of {stack.union_label(s)} through nodes within eps "
                "of each other; choose a smaller eps"))
    return min(failures, key=lambda f: (f[0], f[1]))[2] if failures else None


def _numbers_repeat(parts: np.ndarray, numbers: np.ndarray, size: int) -> bool:
    """Whether two of the nodes with these `parts` and `numbers` (below `size`) share both."""
    keys = np.sort(parts * size + numbers)
    return bool((keys[1:] == keys[:-1]).any())


def glue_failures(stack, facets, first, second, order, same) -> list:
    """Overlaps among the glued facets: two that coincide facing the same way, or three
    facets with the same nodes.

    `facets` (F, nf) are the stacked facets in the result's numbers; `first`
    and `second` (g,) the pairs with the same corner nodes, the earlier facet
    first; `order` sorts the facets by their corner nodes (facets alike in
    increasing order) and `same` (F - 1,) bool marks the sorted neighbours
    with the same corners.
    """
    corners = stack.info.facet_corners
    bad = ~opposite(facets[first, :corners], facets[second, :corners])
    triple = np.flatnonzero(same[1:] & same[:-1])  # three facets with the same nodes
    if not (bad.any() or len(triple)):
        return []
    facet_part = stack.facet_part
    steps = np.concatenate([facet_part[second[bad]], facet_part[order[triple + 2]]])
    s = int(steps.min())
    chosen = bad & (facet_part[second] == s)
    cells = np.unique(stack.owners[np.concatenate([first[chosen], second[chosen]])])
    at_step = triple[facet_part[order[triple + 2]] == s]
    third = order[at_step + 2]
    # the cells of the three facets alike: the two that share one and the third's
    alike = np.concatenate([order[at_step], order[at_step + 1], third])
    cells = np.unique(np.concatenate([cells, stack.owners[alike]]))
    if chosen.any():
        message = (f"{int(chosen.sum())} boundary facet(s) of one part coincide with "
                   "facets of the other that face the same way: the parts overlap (lie "
                   "on the same side of their shared surface) instead of meeting at it")
    else:
        message = (f"{len(third)} boundary facet(s) of it coincide with facets that two "
                   "cells of the parts before it already share: the parts overlap")
    count = int(chosen.sum()) or len(third)
    error = OverlappingPartsError(message, cells, _pair_labels(stack, s), facets=count)
    return [(s, 4, overlap_failure(stack, s, error))]


def _pair_labels(stack, step) -> tuple[str, str]:
    return stack.union_label(step), stack.labels_of(step, step)


def interior_failures(stack, numbers, facets, glued_to) -> list:
    """Facets of a part that coincide with facets between two cells of a part before it.

    A boundary facet of a part whose nodes all coincide with nodes of the
    parts before it, and that is not glued to one of their boundary facets,
    is tested against the facets of their cells: if it is one (a facet that
    two cells of an earlier part share), the part lies on those cells. Only
    such facets are tested, against the cells at their first corners.
    `numbers` (N,) are the stacked nodes' numbers in the result, `facets`
    (F, nf) the stacked boundary facets in them and `glued_to` (F,) each
    one's glued partner or -1.
    """
    k, part = stack.k, stack.facet_part
    if k == 1 or len(facets) == 0:
        return []
    # the result's numbers below before[s] are the nodes of the parts before part s
    last = np.maximum.accumulate(np.maximum.reduceat(numbers, stack.node_offset[:-1]))
    before = np.concatenate([[0], last[:-1] + 1])
    partner_part = np.where(glued_to >= 0, part[np.maximum(glued_to, 0)], k)
    highest = row_max(facets)
    candidates = np.flatnonzero((part > 0) & (partner_part > part) & (highest < before[part]))
    if len(candidates) == 0:
        return []
    corners = stack.info.facet_corners
    wanted = facets[candidates, :corners]
    local = stack.info.facets[:, :corners]
    limit = int(stack.cell_offset[int(part[candidates].max())])
    # the cells at a wanted facet's first corner: a mask of those nodes, column by column
    holds = np.zeros(int(numbers.max()) + 1, dtype=bool)
    holds[wanted[:, 0]] = True
    holds = holds[numbers]  # over the stacked nodes
    columns = stack.cells[:limit].T
    hit = holds[columns[0]]
    for column in columns[1:]:
        hit |= holds[column]
    near = np.flatnonzero(hit)
    cell_facets = numbers[stack.cells[near]][:, local].reshape(-1, corners)
    cell_part = np.repeat(stack.part_of_cells(near), len(local))
    n = int(facets.max()) + 1
    _, ids = np.unique(np.concatenate([facet_keys(wanted, n), facet_keys(cell_facets, n)]),
                       return_inverse=True)
    wanted_ids, cell_ids = ids[: len(wanted)], ids[len(wanted):]
    earliest = np.full(len(wanted) + len(cell_ids), k)
    np.minimum.at(earliest, cell_ids, cell_part)
    hit = earliest[wanted_ids] < part[candidates]
    if not hit.any():
        return []
    s = int(part[candidates[hit]].min())
    chosen = candidates[hit & (part[candidates] == s)]
    matched = np.flatnonzero(member(cell_ids, wanted_ids[hit & (part[candidates] == s)])
                             & (cell_part < s))
    cells_hit = np.unique(np.concatenate([stack.owners[chosen],
                                          near[matched // len(local)]]))
    union, added = _pair_labels(stack, s)
    error = OverlappingPartsError(
        f"{len(chosen)} boundary facet(s) of {added} coincide with facets that two cells "
        f"of {union} share: the parts overlap ({added} lies on cells of {union})",
        cells_hit, (union, added), facets=len(chosen))
    return [(s, 5, overlap_failure(stack, s, error))]


def overlap_failure(stack, step, error) -> StepFailure:
    touched = tuple(int(i) for i in np.unique(stack.part_of_cells(error.cells)) if i < step)
    names = ", ".join(repr(stack.labels[i]) for i in touched)
    return stack.failure(step, f"{stack.subject(step)} overlaps {names}: {error}", touched,
                        error)


def check_touching(stack, numbers, new, glued_to) -> list:
    """The non-conforming interfaces of every step.

    A facet of one part that is not glued overlaps another part's when it
    faces it (normals opposite within ``FACING_COSINE``) and its centroid is
    closer to it than ``TOUCH_RELATIVE`` times the finest local length of the
    two (facet sides, cell thickness) or, when the two facets share a node,
    ``CURVED_TOUCH_RELATIVE`` times the shorter of their longest sides, with
    normals opposite within ``JOINED_FACING_COSINE``, if the centroid projects
    into the other facet (not beside it): the parts then share a surface whose
    node grids differ (:func:`touching`).

    A facet pair of two parts is checked at the step of the later part when
    neither is glued by then, with the search boxes of that step; the pairs
    come from one search for facing facets within each facet's own reach.
    """
    k, info, part = stack.k, stack.info, stack.facet_part
    partner_part = np.where(glued_to >= 0, part[np.maximum(glued_to, 0)], k)
    active = np.flatnonzero(partner_part > part)  # not glued to an earlier part
    if len(active) < 2:
        return []
    corners = info.facet_corners
    centroids, normals = geometry.facet_normals(stack.points, stack.facets[active, :corners])
    # the touching test's reach: the facet's radius (its corners lie within its longest
    # side of its centroid) and its limit, at most CURVED_TOUCH_RELATIVE of the longest
    # side (the size, TOUCH_RELATIVE of the finest length, is smaller)
    reach = (1 + CURVED_TOUCH_RELATIVE) * stack.side_bound[active]
    pairs = geometry.facing_pairs(centroids, normals, reach, float(stack.eps[1:].max()))
    f, g = active[pairs[:, 0]], active[pairs[:, 1]]
    later = part[g] > part[f]
    union = np.where(later, f, g)  # the facet of the earlier part
    added = np.where(later, g, f)
    step = part[added]
    kept = (part[f] != part[g]) & (partner_part[union] > step)
    union, added, step = union[kept], added[kept], step[kept]
    if len(step) == 0:
        return []
    involved = np.unique(np.concatenate([union, added]))
    facet_data = facet_geometry(stack.points, stack.cells, info, stack.facets[involved],
                               stack.owners[involved])
    position = np.empty(len(stack.facets), dtype=np.intp)
    position[involved] = np.arange(len(involved))
    near_union, near_added = near(stack, union, step), near(stack, added, step)
    forward = near_added.all(axis=1) & near_union.any(axis=1)  # the added part's facets
    backward = near_union.all(axis=1) & near_added.any(axis=1)  # the union's facets
    mine = np.concatenate([added[forward], union[backward]])
    theirs = np.concatenate([union[forward], added[backward]])
    steps = np.concatenate([step[forward], step[backward]])
    corners = info.facet_corners
    joined = (numbers[stack.facets[mine, :corners]][:, :, None]
              == numbers[stack.facets[theirs, :corners]][:, None, :]).any(axis=(1, 2))
    on = touching(take_geometry(facet_data, position[mine]),
                   take_geometry(facet_data, position[theirs]), joined, stack.eps[steps])
    if not on.any():
        return []
    s = int(steps[on].min())
    here = on & (steps == s)
    forward_rows = here.copy()
    forward_rows[np.count_nonzero(forward):] = False
    backward_rows = here & ~forward_rows
    return [(s, 1, mismatch_failure(stack, s, numbers, new, glued_to, partner_part,
                                         mine, theirs, forward_rows, backward_rows))]


def near(stack, facets, steps) -> np.ndarray:
    """Which nodes of each facet lie in the search box of its step: (p, nf) bool."""
    coordinates = stack.points[stack.facets[facets]]  # (p, nf, dim)
    lower = stack.near_lower[steps][:, None, :]
    upper = stack.near_upper[steps][:, None, :]
    return ((coordinates >= lower) & (coordinates <= upper)).all(axis=2)


def mismatch_failure(stack, s, numbers, new, glued_to, partner_part, mine, theirs,
                     forward, backward) -> StepFailure:
    """The NonConformingInterfaceError of step `s`, as
    :func:`~stitchmesh.stitch.find_coincident_nodes` words it, wrapped for
    :func:`~stitchmesh.composition.compose`."""
    first, last = stack.node_offset[s], stack.node_offset[s + 1]
    # the union's boundary nodes at step s, and the added part's
    on_union = (stack.facet_part < s) & (partner_part >= s)
    union_nodes = np.unique(stack.facets[on_union])
    part_nodes = stack.bnodes[stack.bnode_part == s]
    gaps = []
    # forward: nodes of the added part without partner, against the union's nodes
    nodes = sorted_unique(stack.facets[mine[forward]])
    nodes = nodes[new[nodes]]
    hits_b = len(nodes)
    if hits_b:
        distance, _ = cKDTree(stack.points[union_nodes]).query(stack.points[nodes])
        gaps.append(float(distance.max()))
    # backward: nodes of the union without partner in the added part
    nodes = sorted_unique(stack.facets[mine[backward]])
    _, unique = np.unique(numbers[nodes], return_index=True)
    nodes = nodes[unique]
    nodes = nodes[~np.isin(numbers[nodes], numbers[first:last])]
    hits_a = len(nodes)
    if hits_a:
        distance, _ = cKDTree(stack.points[part_nodes]).query(stack.points[nodes])
        gaps.append(float(distance.max()))
    cells_a = sorted_unique(stack.owners[theirs[forward]])
    cells_b = sorted_unique(stack.owners[theirs[backward]]) - stack.cell_offset[s]
    unmatched = hits_a + hits_b
    gap = max(gaps, default=0.0)
    eps = float(stack.eps[s])
    if unmatched:
        what = (f"{unmatched} boundary node(s) lie on the other part's boundary but have "
                f"no partner within eps={eps:g}; the largest gap to the nearest node of "
                f"the other part is {gap:g}")
    else:
        what = ("boundary facets lie against the other part's with partnered corners "
                "that make no facet of the other part")
    error = NonConformingInterfaceError(
        f"parts {stack.union_label(s)} and {stack.labels_of(s, s)} do not conform: {what}. "
        "Use the same divisions on shared faces (or a larger eps if the gap is round-off).",
        unmatched, gap, cells_a, cells_b, eps)
    touched = tuple(int(i) for i in np.unique(stack.part_of_cells(cells_a)))
    names = ", ".join(repr(stack.labels[i]) for i in touched) or "the parts before it"
    return stack.failure(s, f"{stack.subject(s)} {describe_mismatch(names, error)}",
                        touched, error)


def step_warnings(stack, q, glued_to, numbers) -> list:
    """The warnings of the finished mesh, each at a step: ``(step, category, warning)``
    in step order.

    The parts joined by glued facets (`glued_to` (F,): each facet's glued partner or -1)
    form groups, and the groups joined by shared nodes (`numbers` (N,): each stacked
    node's number in the result) form the mesh's pieces. A piece other than the first
    is disconnected, warned at its first part (which shares no node, ``q`` (k,) = 0,
    with the parts before it); two groups sharing nodes meet at a hinge, warned at the
    first part of either that shares nodes with the other (once per pair of groups).
    So a part that meets the parts before it only at a corner is not warned of when a
    later part joins it to them by facets, as in a lattice of staggered rows. Worded as
    steps of a composition, or as two parts stitched (``stack.pairwise``).
    """
    k, facet_part = stack.k, stack.facet_part
    glued = np.flatnonzero(glued_to >= 0)
    later, earlier = facet_part[glued], facet_part[glued_to[glued]]
    found = []
    if stack.pairwise:  # two parts: worded as stitching them
        labels = (stack.union_label(1), stack.labels_of(1, 1))
        if k == 2 and q[1] == 0:
            found.append((1, DisconnectedWarning, DisconnectedWarning(
                f"parts {labels[0]} and {labels[1]} share no node: the stitched mesh is "
                "disconnected", labels)))
        elif k == 2 and not stack.frame and not (earlier < later).any():
            side = "edge" if stack.info.dim == 2 else "face"
            found.append((1, HingeWarning, HingeWarning(
                f"parts {labels[0]} and {labels[1]} share {q[1]} node(s) but no {side}: "
                "they are joined only at those nodes (a hinge or a point contact); check "
                "that the parts are placed as intended", labels, int(q[1]))))
        return found
    joined_early = np.zeros(k, dtype=bool)  # glued to (frames: sharing nodes with) an earlier part
    if stack.frame:
        joined_early[1:] = q[1:] > 0
    else:
        joined_early[later[earlier < later]] = True
    if joined_early[1:].all():  # by induction one group, one piece: nothing to warn of
        return found
    parts = np.arange(k)
    if stack.frame:  # frames: no facets to glue, each part is its own group
        later, earlier = parts[:0], parts[:0]
    group = _components(k, later, earlier)
    # each stacked node against the first part that has it
    node_part = np.repeat(parts, np.diff(stack.node_offset))
    first_part = np.full(int(numbers.max()) + 1, k, dtype=np.int64)
    np.minimum.at(first_part, numbers, node_part)
    owner = first_part[numbers]
    shared = owner < node_part
    piece = _components(k, np.concatenate([later, node_part[shared]]),
                        np.concatenate([earlier, owner[shared]]))
    steps = {int(step): None for step in _firsts(piece)[1:]}  # step: (other part, nodes)
    across = shared & (group[owner] != group[node_part])
    if not stack.frame and across.any():
        first, second = group[owner[across]], group[node_part[across]]
        pair = np.minimum(first, second) * k + np.maximum(first, second)
        at, met, node = node_part[across], owner[across], numbers[across]
        order = np.lexsort((at, pair))
        starts = np.flatnonzero(np.r_[True, pair[order][1:] != pair[order][:-1]])
        # the distinct nodes the two groups of each pair share
        size = int(numbers.max()) + 1
        pair_node = sorted_unique(pair.astype(np.int64) * size + node) // size
        first_pair = pair[order][starts]
        shared_nodes = (np.searchsorted(pair_node, first_pair, side="right")
                        - np.searchsorted(pair_node, first_pair, side="left"))
        for keep, count in zip(order[starts], shared_nodes, strict=True):
            steps[int(at[keep])] = (int(met[keep]), int(count))
    for step in sorted(steps):
        if steps[step] is None:
            found.append((step, DisconnectedWarning, DisconnectedWarning(
                f"{stack.subject(step)} shares no node with the parts before it: the mesh "
                "is disconnected", (stack.labels[step],), 0, step)))
        else:
            other, count = steps[step]
            found.append((step, HingeWarning, HingeWarning(
                f"{stack.subject(step)} shares {count} node(s) but no facet with "
                f"{stack.subject(other)}, nor do the parts glued to either by facets: a hinge",
                (stack.labels[step], stack.labels[other]), count, step, other)))
    return found


def _components(k: int, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """The connected component (k,) of each of `k` parts joined by the pairs (rows, cols)."""
    graph = coo_array((np.ones(len(rows), dtype=np.int8), (rows, cols)), shape=(k, k))
    return connected_components(graph, directed=False)[1]


def _firsts(component: np.ndarray) -> np.ndarray:
    """The first part of each component (sorted), from each part's `component`."""
    first = np.full(component.max() + 1, len(component), dtype=np.int64)
    np.minimum.at(first, component, np.arange(len(component)))
    return np.sort(first)
