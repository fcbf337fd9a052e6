"""Stitching subareas by the coincidence of boundary nodes (section 3.2, Theorems 1-3).

Two parts Ω1 = {n1, m1, K1, M1} and Ω2 = {n2, m2, K2, M2} are joined into
Ω = {n, m, K, M} with m = m1 + m2 and n = n1 + n2 - q, where q is the number of
boundary nodes of Ω2 that coincide with boundary nodes of Ω1 by criterion (2):
|x1 - x2| < eps in every coordinate (the L-infinity distance).

The numbering follows Theorem 2 exactly. Let A and B hold the local numbers of
the q coincident nodes in Ω1 and Ω2 (pairwise). Ω1's nodes and cells keep their
numbers and come first. Node i of Ω2 gets the number of its partner in A if
i is in B, and otherwise i + n1 - z, where z = |{j in B : j < i}|; the
coordinates of Ω2 without the nodes of B are appended in their order.
(Numbers here are 0-based; the rule is the same.)
"""

from __future__ import annotations

import json
import warnings
from dataclasses import asdict, dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from .cells import cell_type_info
from .errors import (
    CompositionError,
    DisconnectedWarning,
    HingeWarning,
    InputError,
    NonConformingInterfaceError,
    OverlappingPartsError,
    ParameterError,
    ParameterTypeError,
)
from .mesh import Boundary, Mesh, sorted_unique
from .tolerances import (
    CURVED_TOUCH_RELATIVE,
    FACING_COSINE,
    JOINED_FACING_COSINE,
    STITCH_EPS_RELATIVE,
    TOUCH_RELATIVE,
)
from .topology import facet_keys

__all__ = [
    "Coincidence",
    "CompositionError",
    "CompositionReport",
    "CompositionStep",
    "DisconnectedWarning",
    "HingeWarning",
    "NonConformingInterfaceError",
    "OverlappingPartsError",
    "compose",
    "default_eps",
    "find_coincident_nodes",
    "join",
    "stitch",
]


@dataclass(frozen=True)
class Coincidence:
    """The coincident boundary nodes of two parts: the paper's sets A and B.

    Attributes
    ----------
    a_nodes : (q,) int ndarray
        Local node numbers in the first part (the set A).
    b_nodes : (q,) int ndarray
        Their partners in the second part (the set B), increasing.
    eps : float
        The coincidence radius used.
    """

    a_nodes: np.ndarray
    b_nodes: np.ndarray
    eps: float

    @property
    def q(self) -> int:
        """Number of coincident nodes."""
        return len(self.b_nodes)


def _part_label(mesh: Mesh, fallback: str) -> str:
    return repr(mesh.name) if mesh.name else fallback


def _boundary(mesh: Mesh):
    """Boundary facets, their owner cells and the sorted boundary nodes."""
    if cell_type_info(mesh.cell_type).dim == 1:
        # Frames: bars may be joined at any node; a node is its own facet.
        nodes = np.arange(mesh.n)
        return nodes[:, None], np.zeros(mesh.n, dtype=np.intp), nodes
    boundary = mesh.boundary
    return boundary.facets, boundary.owners, boundary.nodes


def default_eps(a: Mesh, b: Mesh) -> float:
    """The default coincidence radius for stitching `a` and `b`.

    ``STITCH_EPS_RELATIVE`` (1e-4) times the shortest edge of the boundary
    facets of the two parts: far below any distance between distinct nodes,
    far above the round-off of computed coordinates. For cells with mid nodes
    the edges are measured from node to node (corner to mid node, half an edge).
    """
    shortest, _ = _boundary_edge_range(a, _boundary(a)[0], b, _boundary(b)[0])
    return STITCH_EPS_RELATIVE * shortest


def _boundary_edge_range(a: Mesh, facets_a, b: Mesh, facets_b) -> tuple[float, float]:
    """Shortest and longest edge of the boundary facets of two parts.

    Edges are measured between consecutive nodes (halves of the edges of cells
    with mid nodes).
    """
    shortest, longest = np.inf, 0.0
    for mesh, facets in ((a, facets_a), (b, facets_b)):
        info = cell_type_info(mesh.cell_type)
        if facets.shape[1] == 1:  # frames: the cell edges themselves
            nodes, segments = mesh.cells, info.segments
        else:
            nodes, segments = facets, info.facet_segments
        # Axis by axis: numpy gathers single values much faster than rows.
        squared = 0.0
        for axis in mesh.points.T:
            coordinates = axis[nodes]  # (f, k)
            step = coordinates[:, segments[:, 1]] - coordinates[:, segments[:, 0]]
            squared = squared + step * step
        shortest = min(shortest, float(squared.min()))
        longest = max(longest, float(squared.max()))
    return float(np.sqrt(shortest)), float(np.sqrt(longest))


def _extent(points: np.ndarray, nodes: np.ndarray, reduce) -> np.ndarray:
    """``reduce(points[nodes], axis=0)``, axis by axis (single-value gathers are faster)."""
    return np.array([reduce(axis[nodes]) for axis in points.T])


def _near_box(points: np.ndarray, lower: np.ndarray, upper: np.ndarray, pad: float) -> np.ndarray:
    return ((points >= lower - pad) & (points <= upper + pad)).all(axis=1)


def _match(a_nodes, a_points, b_nodes, b_points, eps: float, label_a: str, label_b: str):
    """The pairs of criterion (2) among two parts' candidate nodes: (A, B), B increasing.

    One KD-tree holds the candidates of both parts; each point's three nearest
    within `eps` (itself and up to two more) tell everything: two nodes of one
    part within eps (the eps would merge them), a node of `a` within eps of two
    of `b`, or two of `a` within eps of one of `b`, are errors, checked in
    that order; otherwise each node has at most one partner.
    """
    count_a = len(a_nodes)
    points = np.concatenate([a_points, b_points])
    nodes = np.concatenate([a_nodes, b_nodes])
    # Unbalanced trees build three times faster and query these small sets as fast.
    tree = cKDTree(points, balanced_tree=False)
    distance, index = tree.query(points, k=min(3, len(points)), p=np.inf,
                                 distance_upper_bound=eps)
    rows = np.arange(len(points))[:, None]
    found = np.isfinite(distance) & (index != rows)
    in_a = index < count_a
    same = found & (in_a == (rows < count_a))
    other = found & ~same
    for first, last, label in ((0, count_a, label_a), (count_a, len(points), label_b)):
        merged = first + np.flatnonzero(same[first:last].any(axis=1))
        if len(merged):
            i = merged[0]
            j = index[i, np.argmax(same[i])]
            raise ParameterError(
                f"{eps:g} would merge nodes {nodes[i]} and {nodes[j]} of the same part "
                f"{label} (they are {np.abs(points[i] - points[j]).max():g} apart); choose a "
                "smaller eps", field="eps", value=eps)
    partners = other.sum(axis=1)
    ambiguous = np.flatnonzero(partners[:count_a] > 1)
    if len(ambiguous):
        i = ambiguous[0]
        j, k = nodes[index[i][other[i]][:2]]
        raise ParameterError(
            f"{eps:g} is too large: node {nodes[i]} of {label_a} is within eps of both "
            f"nodes {j} and {k} of {label_b}; choose a smaller eps", field="eps", value=eps)
    shared = count_a + np.flatnonzero(partners[count_a:] > 1)
    if len(shared):
        i = shared[0]
        j, k = np.sort(nodes[index[i][other[i]]])[:2]
        raise ParameterError(
            f"{eps:g} is too large: nodes {j} and {k} of {label_a} are both within eps "
            f"of node {nodes[i]} of {label_b}; choose a smaller eps", field="eps", value=eps)
    matched = np.flatnonzero(partners[:count_a] == 1)
    partner = index[matched, np.argmax(other[matched], axis=1)] - count_a
    order = np.argsort(b_nodes[partner], kind="stable")
    return a_nodes[matched[order]], b_nodes[partner[order]]


def find_coincident_nodes(a: Mesh, b: Mesh, eps: float | None = None) -> Coincidence:
    """The coincident boundary nodes of `a` and `b` by criterion (2).

    Parameters
    ----------
    a, b : Mesh
        Parts of the same cell type and space dimension.
    eps : float, optional
        Coincidence radius (L-infinity distance, strict), default
        :func:`default_eps`.

    Returns
    -------
    Coincidence

    Raises
    ------
    ValueError
        If `eps` is not positive, or so large that it would merge two nodes of
        the same part.
    NonConformingInterfaceError
        If the parts touch but some boundary node of one lies on the other's
        boundary with no partner (different divisions on a shared face, or an
        `eps` smaller than the offset of the nodes).
    """
    _check_compatible(a, b)
    if eps is not None and not (np.isfinite(eps) and eps > 0):
        raise ParameterError(field="eps", value=eps, expected="a positive finite number")
    label_a, label_b = _part_label(a, "first part"), _part_label(b, "second part")
    facets_a, owners_a, nodes_a = _boundary(a)
    facets_b, owners_b, nodes_b = _boundary(b)
    shortest, longest = _boundary_edge_range(a, facets_a, b, facets_b)
    eps = STITCH_EPS_RELATIVE * shortest if eps is None else float(eps)
    # Candidates: boundary nodes near the overlap of the two boundaries' boxes,
    # with room for the touching test of non-conforming interfaces.
    points_a, points_b = a.points[nodes_a], b.points[nodes_b]
    lower = np.maximum(_extent(a.points, nodes_a, np.min), _extent(b.points, nodes_b, np.min))
    upper = np.minimum(_extent(a.points, nodes_a, np.max), _extent(b.points, nodes_b, np.max))
    pad = max(eps, TOUCH_RELATIVE * longest)
    candidates_a = nodes_a[_near_box(points_a, lower, upper, pad)]
    candidates_b = nodes_b[_near_box(points_b, lower, upper, pad)]
    empty = np.empty(0, dtype=np.intp)
    if candidates_a.size == 0 or candidates_b.size == 0:
        # No node in common; but one part may still lie inside the other.
        _check_not_inside((b, facets_b, owners_b, candidates_b, np.full(b.n, -1)),
                          (a, facets_a, owners_a), (label_a, label_b), False, a.m)
        _check_not_inside((a, facets_a, owners_a, candidates_a, np.full(a.n, -1)),
                          (b, facets_b, owners_b), (label_a, label_b), True, a.m)
        _warn_disconnected(label_a, label_b)
        return Coincidence(empty, empty, eps)

    a_nodes, b_nodes = _match(candidates_a, a.points[candidates_a], candidates_b,
                              b.points[candidates_b], eps, label_a, label_b)
    coincidence = Coincidence(a_nodes, b_nodes, eps)

    partner_a = np.full(a.n, -1, dtype=np.intp)  # a's node -> its partner in b, or -1
    partner_a[a_nodes] = b_nodes
    partner_b = np.full(b.n, -1, dtype=np.intp)
    partner_b[b_nodes] = a_nodes
    near_a = np.zeros(a.n, dtype=bool)
    near_a[candidates_a] = True
    near_b = np.zeros(b.n, dtype=bool)
    near_b[candidates_b] = True
    glued_a, glued_b = _glued_facets(a, facets_a, partner_a, b, facets_b, partner_b)
    part_a = (a, facets_a, owners_a, near_a, partner_a, glued_a)
    part_b = (b, facets_b, owners_b, near_b, partner_b, glued_b)
    hits_b, cells_a, gap_b = _overlaps(part_b, part_a, eps)
    hits_a, cells_b, gap_a = _overlaps(part_a, part_b, eps)
    unmatched = hits_a + hits_b
    if unmatched or len(cells_a) or len(cells_b):
        gap = max((g for g in (gap_a, gap_b) if g is not None), default=0.0)
        if unmatched:
            what = (f"{unmatched} boundary node(s) lie on the other part's boundary but have "
                    f"no partner within eps={eps:g}; the largest gap to the nearest node of "
                    f"the other part is {gap:g}")
        else:  # every corner has a partner, but they make other facets
            what = ("boundary facets lie against the other part's with partnered corners "
                    "that make no facet of the other part")
        raise NonConformingInterfaceError(
            f"parts {label_a} and {label_b} do not conform: {what}. Use the same divisions "
            "on shared faces (or a larger eps if the gap is round-off).",
            unmatched, gap, cells_a, cells_b, eps,
        )
    _check_not_inside((b, facets_b, owners_b, candidates_b, partner_b), (a, facets_a, owners_a),
                      (label_a, label_b), False, a.m)
    _check_not_inside((a, facets_a, owners_a, candidates_a, partner_a), (b, facets_b, owners_b),
                      (label_a, label_b), True, a.m)
    if coincidence.q == 0:
        _warn_disconnected(label_a, label_b)
    elif facets_a.shape[1] > 1 and not glued_a.any():
        side = "edge" if cell_type_info(a.cell_type).dim == 2 else "face"
        warnings.warn(HingeWarning(
            f"parts {label_a} and {label_b} share {coincidence.q} node(s) but no {side}: "
            "they are joined only at those nodes (a hinge or a point contact); check that "
            "the parts are placed as intended",
            (label_a, label_b), coincidence.q), stacklevel=3,
        )
    return coincidence


# A generic direction for the rays of the inside test: never along a grid line or plane.
_RAY = np.array([0.8143, 0.3727, 0.4451])
_RAY /= np.linalg.norm(_RAY)
_ACROSS = np.linalg.svd(_RAY[None])[2][1:]  # two unit vectors normal to it


def _check_not_inside(inner, outer, labels: tuple[str, str], inner_is_a: bool,
                      cells_of_a: int) -> None:
    """Raise if a boundary node of one part without partner lies inside the other part.

    `inner` is ``(mesh, facets, owners, candidates, partner)`` of the part whose nodes are
    tested (its boundary nodes near the other part that found no partner),
    `outer` is ``(mesh, facets, owners)`` of the part they may lie in; `labels`
    names the two parts in the order of stitching. A node is inside when a ray
    from it crosses the outer part's boundary (the straight facets through
    their corners) an odd number of times, deeper than ``TOUCH_RELATIVE`` times
    its own shortest boundary edge: a node on the other part's boundary, or
    within round-off of it, is not inside. Such a node means that the parts
    overlap (a subarea placed wrongly), which stitching would turn into
    overlapping cells.
    """
    mesh, facets, owners, candidates, partner = inner
    other, other_facets, other_owners = outer
    if cell_type_info(mesh.cell_type).dim != mesh.dim:  # frames, shells: no inside
        return
    tested = candidates[partner[candidates] < 0]
    if len(tested) == 0:
        return
    corners = other.points[other_facets[:, : cell_type_info(other.cell_type).facet_corners]]
    points = mesh.points[tested]
    inside = np.flatnonzero(_ray_crossings(points, corners) % 2 == 1)
    if len(inside) == 0:
        return
    # Deeper than a tenth of the node's own boundary edges: not merely touching.
    segments = facets[:, cell_type_info(mesh.cell_type).facet_segments]  # (f, s, 2)
    lengths = np.linalg.norm(mesh.points[segments[..., 1]] - mesh.points[segments[..., 0]],
                             axis=-1)
    node_size = _shortest_edge_at_nodes(mesh.n, segments, lengths)
    depth, nearest = _distance_to_facets(points[inside], corners)
    deep = np.flatnonzero(depth > TOUCH_RELATIVE * node_size[tested[inside]])
    if len(deep) == 0:
        return
    node, first = int(tested[inside[deep[0]]]), deep[0]
    # The cells of the union on either side: the node's own and the other part's nearest.
    own_cell = int(owners[np.flatnonzero((facets == node).any(axis=1))[0]])
    other_cell = int(other_owners[nearest[first]])
    cells = [own_cell, other_cell + cells_of_a] if inner_is_a else [other_cell,
                                                                     own_cell + cells_of_a]
    inner_label, outer_label = labels if inner_is_a else labels[::-1]
    raise OverlappingPartsError(
        f"parts {labels[0]} and {labels[1]} overlap: {len(deep)} boundary node(s) of "
        f"{inner_label} lie inside {outer_label} (node {node} at "
        f"{np.round(mesh.points[node], 6).tolist()}, {float(depth[first]):g} deep); place "
        "the parts so that they only share boundaries", np.array(cells))


def _ray_crossings(points: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """How often a ray from each point crosses the straight facets: (k,) ints.

    `points` (k, dim), `corners` (f, c, dim): segments in 2D, quads (two
    triangles) in 3D. The rays run in one generic direction, so that they meet
    no edge or vertex but by chance. Only the facets in the tube that the rays
    sweep are kept, and for each point only those whose extent across the ray
    holds it are intersected, all at once.
    """
    dim = points.shape[1]
    direction = _RAY[:dim] / np.linalg.norm(_RAY[:dim])
    if dim == 2:
        across = np.array([[-direction[1], direction[0]]])
    else:
        across = _ACROSS  # two unit vectors normal to the ray
    seen = points @ across.T  # (k, dim - 1)
    # The facets in the tube: some corner ahead of the points, and across the ray
    # overlapping their extent (corner by corner: numpy reduces short axes slowly).
    flat = corners.reshape(-1, dim)  # a 2D product is much faster than a stacked one
    ahead = (flat @ direction).reshape(len(corners), -1) > (points @ direction).min()
    tube = ahead[:, 0].copy()
    for k in range(1, corners.shape[1]):
        tube |= ahead[:, k]
    for axis, lowest, highest in zip(across, seen.min(axis=0), seen.max(axis=0), strict=True):
        values = (flat @ axis).reshape(len(corners), -1)  # (f, c)
        below, above = values[:, 0] < lowest, values[:, 0] > highest
        for k in range(1, corners.shape[1]):
            below &= values[:, k] < lowest
            above &= values[:, k] > highest
        tube &= ~below & ~above
    corners = corners[tube]
    pieces = corners if dim == 2 else np.concatenate([corners[:, [0, 1, 2]],
                                                      corners[:, [0, 2, 3]]])
    projected = pieces @ across.T
    low, high = projected.min(axis=1), projected.max(axis=1)  # (t, dim - 1)
    counts = np.zeros(len(points), dtype=np.intp)
    chunk = max(1, 4_000_000 // max(len(pieces), 1))
    for first in range(0, len(points), chunk):
        part = seen[first:first + chunk, None, :]
        point_index, piece_index = np.nonzero(((low <= part) & (high >= part)).all(axis=2))
        hits = _ray_hits(points[first + point_index], direction, pieces[piece_index])
        counts[first:first + chunk] = np.bincount(point_index[hits],
                                                  minlength=len(part))
    return counts


def _ray_hits(points, direction, pieces) -> np.ndarray:
    """Whether the ray from each point crosses its segment (2D) or triangle (3D).

    `points` (p, dim), `pieces` (p, 2 or 3, dim): one piece per point.
    """
    origin = pieces[:, 0]
    offset = origin - points
    if points.shape[1] == 2:
        side = pieces[:, 1] - origin
        det = side[:, 0] * direction[1] - side[:, 1] * direction[0]
        usable = np.abs(det) > 1e-300
        det = np.where(usable, det, 1.0)
        t = (side[:, 0] * offset[:, 1] - side[:, 1] * offset[:, 0]) / det  # along the ray
        u = (direction[0] * offset[:, 1] - direction[1] * offset[:, 0]) / det  # along the side
        return usable & (t > 0) & (u >= 0) & (u < 1)
    edge1, edge2 = pieces[:, 1] - origin, pieces[:, 2] - origin  # Moller-Trumbore
    pvec = np.cross(direction, edge2)
    det = np.einsum("ij,ij->i", edge1, pvec)
    usable = np.abs(det) > 1e-300
    inverse = 1.0 / np.where(usable, det, 1.0)
    tvec = -offset
    u = np.einsum("ij,ij->i", tvec, pvec) * inverse
    qvec = np.cross(tvec, edge1)
    v = (qvec @ direction) * inverse
    t = np.einsum("ij,ij->i", qvec, edge2) * inverse
    return usable & (u >= 0) & (v >= 0) & (u + v < 1) & (t > 0)


def _ball_pairs(tree: cKDTree, points: np.ndarray, radius) -> tuple[np.ndarray, np.ndarray]:
    """The tree's points within `radius` of each of `points`, as flat pairs.

    Returns ``counts`` (k,), how many each point has, and ``index`` (counts.sum(),),
    the tree's indices of all of them, point after point.
    """
    near = tree.query_ball_point(points, r=radius)
    counts = np.fromiter((len(x) for x in near), dtype=np.intp, count=len(points))
    if counts.sum() == 0:
        return counts, np.empty(0, dtype=np.intp)
    return counts, np.concatenate([np.asarray(x, dtype=np.intp) for x in near])


def _shortest_edge_at_nodes(n: int, ends: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """Each node's shortest edge: (n,) floats, inf for nodes on no edge.

    `ends` (..., 2) are the edges' node pairs and `lengths` (...) their lengths.
    """
    shortest = np.full(n, np.inf)
    np.minimum.at(shortest, ends[..., 0].ravel(), lengths.ravel())
    np.minimum.at(shortest, ends[..., 1].ravel(), lengths.ravel())
    return shortest


def _distance_to_facets(points: np.ndarray, corners: np.ndarray):
    """Distance from each point to the nearest straight facet, and that facet: (k,), (k,)."""
    centroids = corners.mean(axis=1)
    radius = float(np.linalg.norm(corners - centroids[:, None], axis=-1).max())
    tree = cKDTree(centroids)
    closest, _ = tree.query(points)
    counts, index = _ball_pairs(tree, points, closest + 2 * radius)
    distance = _point_facet_distance(np.repeat(points, counts, axis=0), corners[index])
    starts = np.cumsum(counts) - counts
    best = np.minimum.reduceat(distance, starts)
    # the facet that attains it, for the error's cells
    is_best = distance == np.repeat(best, counts)
    first = np.maximum.reduceat(np.where(is_best, np.arange(len(index)), -1), starts)
    return best, index[first]


def _glued_facets(a: Mesh, facets_a, partner_a, b: Mesh, facets_b, partner_b):
    """Which boundary facets of each part the coincidence glues to a facet of the other.

    A facet is glued when all its corners have partners (`partner_a`, `partner_b`:
    each node's partner in the other part, or -1) and the partners are the
    corners of a boundary facet of the other part. Returns two (f,) bool
    arrays (all False for frames, whose joints are nodes).
    """
    glued_a = np.zeros(len(facets_a), dtype=bool)
    glued_b = np.zeros(len(facets_b), dtype=bool)
    if facets_a.shape[1] == 1:
        return glued_a, glued_b
    corners = cell_type_info(a.cell_type).facet_corners
    full_a = np.flatnonzero((partner_a[facets_a[:, :corners]] >= 0).all(axis=1))
    full_b = np.flatnonzero((partner_b[facets_b[:, :corners]] >= 0).all(axis=1))
    if len(full_a) == 0 or len(full_b) == 0:
        return glued_a, glued_b
    keys_a = facet_keys(partner_a[facets_a[full_a, :corners]], b.n)
    keys_b = facet_keys(facets_b[full_b, :corners], b.n)
    glued_a[full_a] = _member(keys_a, keys_b)
    glued_b[full_b] = _member(keys_b, keys_a)
    return glued_a, glued_b


def _member(values: np.ndarray, pool: np.ndarray) -> np.ndarray:
    """``np.isin(values, pool)`` by a sort of `pool` and a binary search (faster here)."""
    if values.dtype.kind == "V":  # the packed keys of very large meshes
        return np.isin(values, pool)
    ordered = np.sort(pool)
    at = np.minimum(np.searchsorted(ordered, values), len(ordered) - 1)
    return ordered[at] == values


def _warn_disconnected(label_a: str, label_b: str) -> None:
    warnings.warn(DisconnectedWarning(
        f"parts {label_a} and {label_b} share no node: the stitched mesh is disconnected",
        (label_a, label_b)), stacklevel=3)


def _facet_geometry(mesh: Mesh, facets: np.ndarray, owners: np.ndarray):
    """Corners, centroids, unit outward normals, sizes, radii and lengths of boundary facets.

    The size is the smaller of the facet's shortest side and the thickness of
    its cell (twice the distance from the facet's centroid to the cell's
    centroid along the normal): the finest local length. The length is the
    facet's longest side (along a curved surface, the side that spans the
    curvature). Only the corner nodes of facets and cells with mid nodes are
    used (the straight facet).
    """
    info = cell_type_info(mesh.cell_type)
    corners = mesh.points[facets[:, : info.facet_corners]]  # (f, k, dim)
    centroids = corners.mean(axis=1)
    if corners.shape[2] == 2:  # edges of counter-clockwise quads: outward is to the right
        side = corners[:, 1] - corners[:, 0]
        normals = np.stack([side[:, 1], -side[:, 0]], axis=1)
    else:  # counter-clockwise seen from outside
        normals = np.cross(corners[:, 2] - corners[:, 0], corners[:, 3] - corners[:, 1])
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)
    cell_centroids = mesh.points[mesh.cells[owners][:, : info.corners]].mean(axis=1)
    heights = 2 * np.abs(np.einsum("ij,ij->i", centroids - cell_centroids, normals))
    all_sides = np.linalg.norm(np.roll(corners, -1, axis=1) - corners, axis=-1)
    sides = all_sides.min(axis=1)
    radii = np.linalg.norm(corners - centroids[:, None, :], axis=-1).max(axis=1)
    return corners, centroids, normals, np.minimum(heights, sides), radii, all_sides.max(axis=1)


def _overlaps(own, other, eps):
    """Boundary facets of one part lying on the other's boundary without partners.

    `own` and `other` are ``(mesh, facets, owners, near, partner, glued)``,
    with `near` marking the nodes close to the overlap of the two parts,
    `partner` each node's partner in the other part (or -1) and `glued` the
    facets glued to a facet of the other part. A facet of `own` that is not
    glued overlaps the other part when it faces a facet of the other part
    (normals opposite within ``FACING_COSINE``) and its centroid is closer to
    it than ``TOUCH_RELATIVE`` times the finest local length of the two (facet
    sides, cell thickness) or, when the two facets share a node (one of them
    has a node whose partner is a node of the other), ``CURVED_TOUCH_RELATIVE``
    times the shorter of their longest sides, with normals opposite within
    ``JOINED_FACING_COSINE``, if the centroid projects into the other facet (not
    beside it): the parts then share a surface whose node grids differ.

    Returns
    -------
    count : int
        Unpartnered nodes of the overlapping facets.
    cells : (k,) int ndarray
        Cells of `other` that own the facets overlapped.
    gap : float or None
        Largest distance from those nodes to the nearest boundary node of `other`.
    """
    nothing = (0, np.empty(0, dtype=np.intp), None)
    mesh, facets, owners, near, partner, glued = own
    other_mesh, other_facets, other_owners, other_near, _, other_glued = other
    if facets.shape[1] == 1:  # frames: joints are nodes, and coinciding is all there is
        return nothing
    mine = np.flatnonzero(near[facets].all(axis=1) & ~glued)
    theirs = np.flatnonzero(other_near[other_facets].any(axis=1) & ~other_glued)
    if len(mine) == 0 or len(theirs) == 0:
        return nothing
    my_corners, centroids, normals, heights, _, lengths = _facet_geometry(
        mesh, facets[mine], owners[mine])
    corners, other_centroids, other_normals, other_heights, radii, other_lengths = (
        _facet_geometry(other_mesh, other_facets[theirs], other_owners[theirs]))
    reach = float(radii.max() + eps
                  + max(TOUCH_RELATIVE * heights.max(), CURVED_TOUCH_RELATIVE * lengths.max()))
    counts, their_index = _ball_pairs(cKDTree(other_centroids), centroids, reach)
    if len(their_index) == 0:
        return nothing
    mine_index = np.repeat(np.arange(len(mine)), counts)
    # Pairs of facets that share a node: where the parts are already joined.
    corners_count = cell_type_info(mesh.cell_type).facet_corners
    partners = partner[facets[mine[mine_index], :corners_count]]
    their_nodes = other_facets[theirs[their_index], :corners_count]
    joined = (partners[:, :, None] == their_nodes[:, None, :]).any(axis=(1, 2))
    cosine = np.einsum("ij,ij->i", normals[mine_index], other_normals[their_index])
    facing = cosine < -np.where(joined, JOINED_FACING_COSINE, FACING_COSINE)
    mine_index, their_index, joined = mine_index[facing], their_index[facing], joined[facing]
    distance = _point_facet_distance(centroids[mine_index], corners[their_index])
    limit = TOUCH_RELATIVE * np.minimum(heights[mine_index], other_heights[their_index])
    shorter = np.minimum(lengths[mine_index], other_lengths[their_index])
    # The wide limit only for a facet lying over the other (its centroid projects into
    # it): not for facets side by side in one plane, as where two parts meet at an edge.
    offset = np.abs(np.einsum("ij,ij->i", centroids[mine_index] - other_centroids[their_index],
                              other_normals[their_index]))
    over = distance**2 - offset**2 <= (TOUCH_RELATIVE * shorter) ** 2
    # ... and lying along it: every corner within CURVED_TOUCH_RELATIVE of the longer
    # facet's length. Chords of one arc divided in two ways do (the arc's nodes are
    # within a fifth of a chord spanning up to 90 degrees of it); the two sides of a
    # wedge opening from the shared node do not, unless it is thinner than about 17
    # degrees (its far corner is sin(angle) of a length away).
    longer = np.maximum(lengths[mine_index], other_lengths[their_index])
    along = np.ones(len(mine_index), dtype=bool)
    for k in range(my_corners.shape[1]):
        along &= (_point_facet_distance(my_corners[mine_index, k], corners[their_index])
                  <= CURVED_TOUCH_RELATIVE * longer)
    wide = joined & over & along
    limit = np.where(wide, np.maximum(limit, CURVED_TOUCH_RELATIVE * shorter), limit)
    on = distance < np.maximum(limit, eps)
    if not on.any():
        return nothing
    nodes = sorted_unique(facets[mine[mine_index[on]]])
    nodes = nodes[partner[nodes] < 0]
    cells = sorted_unique(other_owners[theirs[their_index[on]]])
    if len(nodes) == 0:  # facets whose corners all have partners, glued to nothing
        return 0, cells, None
    gaps, _ = cKDTree(other_mesh.points[sorted_unique(other_facets)]).query(mesh.points[nodes])
    return len(nodes), cells, float(gaps.max())


def _point_segment_distance(p, a, b):
    ab = b - a
    t = np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    t = np.clip(t, 0.0, 1.0)
    return np.linalg.norm(p - (a + t[:, None] * ab), axis=1)


def _point_triangle_distance(p, a, b, c):
    normal = np.cross(b - a, c - a)
    area2 = np.maximum(np.linalg.norm(normal, axis=1), 1e-300)
    normal = normal / area2[:, None]
    height = np.einsum("ij,ij->i", p - a, normal)
    foot = p - height[:, None] * normal
    # barycentric signs of the foot point: inside when all three sub-areas agree
    inside = np.ones(len(p), dtype=bool)
    for u, v in ((a, b), (b, c), (c, a)):
        inside &= np.einsum("ij,ij->i", np.cross(v - u, foot - u), normal) >= 0
    edge = np.minimum.reduce([
        _point_segment_distance(p, a, b),
        _point_segment_distance(p, b, c),
        _point_segment_distance(p, c, a),
    ])
    return np.where(inside, np.abs(height), edge)


def _point_facet_distance(points, corners):
    """Distance from each point to its facet: (f, dim) and (f, k, dim) -> (f,)."""
    if corners.shape[1] == 2:
        return _point_segment_distance(points, corners[:, 0], corners[:, 1])
    # a quad face as two triangles (exact for planar faces)
    return np.minimum(
        _point_triangle_distance(points, corners[:, 0], corners[:, 1], corners[:, 2]),
        _point_triangle_distance(points, corners[:, 0], corners[:, 2], corners[:, 3]),
    )


def _check_compatible(a: Mesh, b: Mesh) -> None:
    for label, mesh in (("a", a), ("b", b)):
        if not isinstance(mesh, Mesh):
            raise ParameterTypeError(f"expected a stitchmesh.Mesh, got {type(mesh).__name__}",
                                     field=label)
    if a.cell_type != b.cell_type or a.dim != b.dim:
        info_a, info_b = cell_type_info(a.cell_type), cell_type_info(b.cell_type)
        hint = ""
        if info_a.linear == info_b.linear and a.cell_type != b.cell_type:
            hint = (" (the interface would mix element orders or serendipity and Lagrange "
                    "cells; build both parts with the same order= and serendipity=)")
        raise ParameterError(
            f"cannot stitch {_part_label(a, 'the first part')} ({a.cell_type}, dim {a.dim}) to "
            f"{_part_label(b, 'the second part')} ({b.cell_type}, dim {b.dim}): "
            f"parts must have the same cell type and space dimension{hint}"
        )


def _merge_sets(first: dict, second: dict) -> dict:
    merged = dict(first)
    for name, members in second.items():
        merged[name] = (sorted_unique(np.concatenate([merged[name], members]))
                        if name in merged else members)
    return merged


def join(a: Mesh, b: Mesh, coincidence: Coincidence, name: str | None = None) -> Mesh:
    """Apply Theorem 2's numbering rule to `a`, `b` and their coincident nodes.

    Parameters
    ----------
    a, b : Mesh
    coincidence : Coincidence
        The sets A and B, e.g. from :func:`find_coincident_nodes`.
    name : str, optional
        Name of the result; default ``"<a.name>+<b.name>"``.

    Returns
    -------
    Mesh
        n = n1 + n2 - q nodes and m = m1 + m2 cells; `a`'s nodes and cells
        first and unchanged. Node and cell sets of the same name are joined.
    """
    n1 = a.n
    a_nodes, b_nodes = coincidence.a_nodes, coincidence.b_nodes
    kept = np.ones(b.n, dtype=bool)
    kept[b_nodes] = False
    # Node i of b that is not in B becomes n1 + i - |{j in B : j < i}|: the kept
    # nodes in their order after a's; node j of B becomes its partner in A.
    new_number = np.empty(b.n, dtype=np.intp)
    new_number[kept] = np.arange(n1, n1 + b.n - len(b_nodes))
    new_number[b_nodes] = a_nodes
    points = np.empty((n1 + b.n - len(b_nodes), a.dim))
    points[:n1] = a.points
    np.compress(kept, b.points, axis=0, out=points[n1:])
    cells = np.empty((a.m + b.m, a.cells.shape[1]), dtype=np.result_type(a.cells, new_number))
    cells[: a.m] = a.cells
    np.take(new_number, b.cells, out=cells[a.m:], mode="clip")  # valid indices: no checks
    node_sets = _merge_sets(dict(a.node_sets),
                            {k: new_number[v] for k, v in b.node_sets.items()})
    cell_sets = _merge_sets(dict(a.cell_sets), {k: v + a.m for k, v in b.cell_sets.items()})
    if name is None:
        name = "+".join(x for x in (a.name, b.name) if x)
    boundary = None
    if cell_type_info(a.cell_type).dim > 1:
        facets_a, owners_a, _ = _boundary(a)
        facets_b, owners_b, _ = _boundary(b)
        boundary = Boundary.of(*_boundary_of_union(
            np.concatenate([facets_a, new_number[facets_b]]),
            np.concatenate([owners_a, owners_b + a.m]),
            len(points), cell_type_info(a.cell_type).facet_corners,
        ), len(points))
    return Mesh._trusted(points, cells, a.cell_type, node_sets, cell_sets, name, boundary)


def _boundary_of_union(facets: np.ndarray, owners: np.ndarray, n: int, corners: int):
    """The boundary of a union from its parts' boundaries: drop facets met twice.

    Facets are matched by their first `corners` columns (their corner nodes).
    """
    keys = facet_keys(facets[:, :corners], n)
    order = np.argsort(keys, kind="stable")
    ordered = keys[order]
    twice = np.zeros(len(keys), dtype=bool)
    same = ordered[1:] == ordered[:-1]
    first, second = order[:-1][same], order[1:][same]
    twice[first] = True
    twice[second] = True
    overlapping = np.flatnonzero(~_opposite(facets[first, :corners], facets[second, :corners]))
    if overlapping.size:
        raise OverlappingPartsError(
            f"{overlapping.size} boundary facet(s) of one part coincide with facets of the "
            "other that face the same way: the parts overlap (lie on the same side of their "
            "shared surface) instead of meeting at it",
            np.unique(owners[np.concatenate([first[overlapping], second[overlapping]])]),
        )
    keep = ~twice
    return np.ascontiguousarray(facets[keep]), owners[keep]


def _opposite(f: np.ndarray, g: np.ndarray) -> np.ndarray:
    """Whether each facet of `f` runs the other way round from the same facet of `g`.

    `f` and `g` are (k, c) corner nodes of facets with the same node sets; two
    cells meeting at a facet see it with opposite orientations.
    """
    if f.shape[1] == 2:
        return f[:, 0] == g[:, 1]
    position = np.argmax(g == f[:, :1], axis=1)
    before = g[np.arange(len(g)), (position - 1) % g.shape[1]]
    return before == f[:, 1]


def stitch(a: Mesh, b: Mesh, eps: float | None = None) -> Mesh:
    """Stitch part `b` onto part `a` (Theorems 1 and 2).

    Parameters
    ----------
    a, b : Mesh
        Parts of the same cell type and space dimension.
    eps : float, optional
        Coincidence radius of criterion (2), default :func:`default_eps`.

    Returns
    -------
    Mesh
        With ``m = a.m + b.m`` and ``n = a.n + b.n - q``; see :func:`join`.

    Raises
    ------
    NonConformingInterfaceError
        If the parts touch but their boundary node grids differ.
    ValueError
        If the parts are incompatible or `eps` would merge nodes of one part.

    Warns
    -----
    DisconnectedWarning
        If the parts share no node.
    HingeWarning
        If they share nodes but no facet (they touch at points or along a line).
    """
    return join(a, b, find_coincident_nodes(a, b, eps))


@dataclass(frozen=True)
class CompositionStep:
    """One row of the composition report (the columns of the paper's Table 1)."""

    subarea: str
    elements: int
    nodes: int
    stitched: int
    new_nodes: int
    total_nodes: int
    total_elements: int


@dataclass(frozen=True)
class CompositionReport:
    """The per-step record of :func:`compose`."""

    steps: list[CompositionStep] = field(default_factory=list)

    @property
    def n(self) -> int:
        """Nodes of the composed mesh."""
        return self.steps[-1].total_nodes if self.steps else 0

    @property
    def m(self) -> int:
        """Cells of the composed mesh."""
        return self.steps[-1].total_elements if self.steps else 0

    def to_dict(self) -> dict:
        """A JSON-ready dictionary: ``steps`` (list of rows), ``n``, ``m``."""
        return {"steps": [asdict(s) for s in self.steps], "n": self.n, "m": self.m}

    def to_json(self, **kwargs) -> str:
        """The report as a JSON string (`kwargs` go to :func:`json.dumps`)."""
        return json.dumps(self.to_dict(), **kwargs)

    def table(self) -> str:
        """The report as a plain-text table like the paper's Table 1, with a total row."""
        header = ("No", "subarea", "elements", "nodes", "stitched", "new nodes", "total nodes")
        rows = [
            (str(k), s.subarea, str(s.elements), str(s.nodes),
             str(s.stitched) if k > 1 else "-", str(s.new_nodes), str(s.total_nodes))
            for k, s in enumerate(self.steps, start=1)
        ]
        rows.append(("total", "", str(sum(s.elements for s in self.steps)),
                     str(sum(s.nodes for s in self.steps)),
                     str(sum(s.stitched for s in self.steps)), str(self.n), str(self.n)))
        widths = [max(len(r[c]) for r in [header, *rows]) for c in range(len(header))]
        lines = ["  ".join(h.rjust(w) if c != 1 else h.ljust(w)
                           for c, (h, w) in enumerate(zip(row, widths, strict=True)))
                 for row in [header, *rows]]
        lines.insert(1, "  ".join("-" * w for w in widths))
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.table()


def describe_mismatch(names: str, error: NonConformingInterfaceError) -> str:
    return (f"does not conform to {names}: {error.unmatched} boundary node(s) lie on the "
            f"other's boundary with no partner within eps={error.eps:g} (largest gap "
            f"{error.max_gap:g}); use the same divisions and grading on the shared side")


def compose(parts, eps: float | None = None, name: str | None = None, progress=None):
    """Stitch p parts in order (Theorem 3): Ω = (((Ω1 ∪ Ω2) ∪ Ω3) ∪ ...).

    Parameters
    ----------
    parts : sequence of Mesh
        The subareas, in the order of stitching; each is stitched onto the
        union of those before it.
    eps : float, optional
        Coincidence radius for every step, default :func:`default_eps` of
        each step's two operands.
    name : str, optional
        Name of the result (default: the parts' names joined by ``+``).
    progress : object with ``update(n)``, optional
        Told of each part stitched (e.g. a ``tqdm`` bar of ``len(parts)``).

    Returns
    -------
    mesh : Mesh
    report : CompositionReport
        One row per part: its elements and nodes, the stitched nodes q, the
        new nodes n_i - q and the running totals.

    Raises
    ------
    CompositionError
        Naming the subarea being added (its number from 1 and its name) and,
        for a non-conforming interface, the earlier subareas it fails to
        conform to; ``step``, ``touched`` and ``cause`` say the same for code.

    Warns
    -----
    DisconnectedWarning
        For a part that shares no node with those before it.
    HingeWarning
        For a part that shares nodes but no facet with those before it.
    """
    parts = list(parts)
    if not parts:
        raise ParameterError("expected at least one mesh, got none", field="parts")
    labels = [p.name or f"part {k}" for k, p in enumerate(parts, start=1)]
    mesh = parts[0]
    steps = [CompositionStep(labels[0], mesh.m, mesh.n, 0, mesh.n, mesh.n, mesh.m)]
    cell_offsets = [0, mesh.m]
    if progress is not None:
        progress.update(1)
    for k, part in enumerate(parts[1:], start=1):
        subject = f"subarea {k + 1} {labels[k]!r}"
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", DisconnectedWarning)
                warnings.simplefilter("always", HingeWarning)
                coincidence = find_coincident_nodes(mesh, part, eps)
            joined = join(mesh, part, coincidence, name="")
        except NonConformingInterfaceError as error:
            owners = np.searchsorted(cell_offsets, error.cells_a, side="right") - 1
            touched = tuple(int(i) for i in np.unique(owners))
            names = ", ".join(repr(labels[i]) for i in touched) or "the parts before it"
            raise CompositionError(f"{subject} {describe_mismatch(names, error)}", k, touched,
                                   error) from None
        except OverlappingPartsError as error:
            owners = np.searchsorted(cell_offsets, error.cells, side="right") - 1
            touched = tuple(int(i) for i in np.unique(owners) if i < k)
            names = ", ".join(repr(labels[i]) for i in touched)
            raise CompositionError(f"{subject} overlaps {names}: {error}", k, touched,
                                   error) from None
        except InputError as error:
            raise CompositionError(f"{subject}: {error}", k, (), error) from None
        for warning in caught:
            if issubclass(warning.category, DisconnectedWarning):
                warnings.warn(DisconnectedWarning(
                    f"{subject} shares no node with the parts before it: the mesh is "
                    "disconnected", (labels[k],), 0, k), stacklevel=2)
            elif issubclass(warning.category, HingeWarning):
                warnings.warn(HingeWarning(
                    f"{subject} shares {coincidence.q} node(s) but no facet with the parts "
                    "before it: a hinge", (labels[k],), coincidence.q, k), stacklevel=2)
            else:
                warnings.warn(warning.message, warning.category, stacklevel=2)
        mesh = joined
        cell_offsets.append(mesh.m)
        steps.append(CompositionStep(labels[k], part.m, part.n, coincidence.q,
                                     part.n - coincidence.q, mesh.n, mesh.m))
        if progress is not None:
            progress.update(1)
    final_name = name if name is not None else "+".join(p.name for p in parts if p.name)
    named = Mesh._trusted(mesh.points, mesh.cells, mesh.cell_type, dict(mesh.node_sets),
                          dict(mesh.cell_sets), final_name, mesh.boundary)
    return named, CompositionReport(steps)
