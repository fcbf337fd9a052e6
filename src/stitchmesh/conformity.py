"""Conformity checks: of a finished mesh, and of the interface of two parts being stitched.

:func:`check_conformity` finds the unstitched parts and hanging nodes of a
finished mesh. The checks that :mod:`stitchmesh.stitch` runs on the parts it
joins live here too: :func:`glued_facets` (the facets a coincidence glues),
:func:`overlapping_facets` and :func:`touching` (boundary facets that lie on the
other part's boundary without partners: a non-conforming interface, built on
:func:`facet_geometry`), and :func:`check_not_inside` (a part whose boundary
nodes lie inside the other: overlapping parts); :func:`warn_hinge` warns of
parts that share nodes but no facet.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from . import geometry
from .cells import cell_type_info
from .checks import mesh_argument, optional_eps
from .errors import HingeWarning, OverlappingPartsError
from .geometry import (
    close_pairs,
    facet_shape,
    pairs_within,
    point_facet_distance,
    shortest_edge_at_nodes,
)
from .mesh import Mesh, sorted_unique
from .tolerances import (
    CURVED_TOUCH_RELATIVE,
    FACING_COSINE,
    JOINED_FACING_COSINE,
    TOUCH_RELATIVE,
)
from .topology import boundary_facets, facet_keys

__all__ = [
    "Conformity",
    "check_conformity",
    "check_not_inside",
    "facet_geometry",
    "glued_facets",
    "member",
    "opposite",
    "overlapping_facets",
    "take_geometry",
    "touching",
    "warn_hinge",
]


@dataclass(frozen=True)
class Conformity:
    """Signs of parts that were not stitched, from :func:`check_conformity`.

    Attributes
    ----------
    eps : float
        The coincidence radius used.
    coincident_pairs : (p, 2) int ndarray
        Pairs of distinct boundary nodes within `eps` of each other (L-infinity).
    coincident_facets : (f,) int ndarray
        Boundary facets (rows of :func:`~stitchmesh.topology.boundary_facets`)
        all of whose nodes have such a partner: faces of two parts that touch
        but were not stitched.
    hanging_nodes : (h,) int ndarray
        Boundary nodes lying on a boundary facet they are not a node of (a
        T-junction of a non-conforming interface).
    overlapping_cells : (c,) int ndarray
        Cells with the same corner nodes as another cell (a duplicated cell), or
        with a facet that more than two cells share: cells lying on each other.
    """

    eps: float
    coincident_pairs: np.ndarray
    coincident_facets: np.ndarray
    hanging_nodes: np.ndarray
    overlapping_cells: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=np.intp))

    @property
    def ok(self) -> bool:
        """True when no sign of an unstitched, non-conforming or overlapping part was found."""
        return not (len(self.coincident_pairs) or len(self.hanging_nodes)
                    or len(self.overlapping_cells))

    def to_dict(self) -> dict:
        """JSON-ready counts."""
        return {
            "eps": self.eps,
            "conforming": self.ok,
            "coincident_nodes": int(np.unique(self.coincident_pairs).size),
            "coincident_facets": len(self.coincident_facets),
            "hanging_nodes": len(self.hanging_nodes),
            "overlapping_cells": len(self.overlapping_cells),
        }

    def summary(self) -> str:
        """One line for the command line."""
        if self.ok:
            return f"conforming (no coincident or hanging boundary nodes, eps = {self.eps:g})"
        counts = self.to_dict()
        overlapping = (f", {counts['overlapping_cells']} overlapping cells"
                       if counts["overlapping_cells"] else "")
        return (f"NOT conforming: {counts['coincident_nodes']} coincident boundary nodes "
                f"({counts['coincident_facets']} facets), {counts['hanging_nodes']} hanging "
                f"nodes{overlapping} (eps = {self.eps:g})")


def check_conformity(mesh: Mesh, eps: float | None = None) -> Conformity:
    """Look for unstitched parts and hanging nodes in `mesh`.

    Parameters
    ----------
    mesh : Mesh
    eps : float, optional
        Coincidence radius (L-infinity); default
        :func:`~stitchmesh.stitch.default_eps` of the mesh with itself.

    Returns
    -------
    Conformity

    Notes
    -----
    A node is hanging when its distance to a boundary facet it is not a node
    of is below ``TOUCH_RELATIVE`` (0.1) times the shorter of the facet's
    shortest edge and the node's shortest boundary edge, it coincides with
    none of that facet's nodes, and it does not lie behind the facet (inside
    the facet's own cell's side by more than `eps`): a node across a thin
    wall or a thin wedge of the same body is not hanging, and its own facets
    face that facet (the sum of their normals points against it): a node of
    the same surface near a skewed neighbour is not hanging. Each facet is
    searched only within its own reach (its radius plus that limit), so graded
    and stretched meshes cost what uniform ones do. Frames (line cells) are
    only checked for coincident nodes. Facets of cells with mid nodes are
    taken as the straight facets through their corners.
    """
    mesh_argument(mesh, "mesh")
    eps = optional_eps(eps)
    if eps is None:
        from .stitch import default_eps  # stitch.py imports this module

        eps = default_eps(mesh, mesh)
    info = cell_type_info(mesh.cell_type)
    if info.dim == 1:
        facets = np.arange(mesh.n)[:, None]
        nodes = np.arange(mesh.n)
    else:
        facets, _ = boundary_facets(mesh)
        nodes = np.unique(facets)
    points = mesh.points
    pairs = nodes[close_pairs(points[nodes], eps * (1 - 1e-12))]
    partnered = np.zeros(mesh.n, dtype=bool)
    partnered[pairs.ravel()] = True
    coincident_facets = np.flatnonzero(partnered[facets].all(axis=1)) if len(pairs) \
        else np.empty(0, dtype=np.intp)
    hanging = np.empty(0, dtype=np.intp)
    if info.dim > 1 and len(facets):
        # the straight facet through its corners (mid nodes are nodes of it all the same)
        corner_facets = facets[:, :info.facet_corners]
        corners = points[corner_facets]
        centroids = corners.mean(axis=1)
        radii = np.linalg.norm(corners - centroids[:, None, :], axis=-1).max(axis=1)
        edges = np.linalg.norm(corners - np.roll(corners, -1, axis=1), axis=-1)  # (f, k)
        sizes = edges.min(axis=1)
        # each node's shortest boundary edge: on curved or graded boundaries nodes
        # are close to the facets next to theirs, but never within a tenth of that
        ends = np.stack([corner_facets, np.roll(corner_facets, -1, axis=1)], axis=-1)
        node_size = shortest_edge_at_nodes(mesh.n, ends, edges)
        shape_centroids, normals, _, _ = facet_shape(points, corner_facets)
        facet_index, node_index = pairs_within(centroids, radii + TOUCH_RELATIVE * sizes,
                                               points[nodes])
        node_index = nodes[node_index]
        # Behind the facet (on its cell's side, as across a thin wall of one body) or
        # not facing it (a T-junction's node lies on facets that face the facet it
        # hangs on; a node of the same surface near a skewed neighbour does not):
        # not hanging. These cheap tests first.
        height = np.einsum("ij,ij->i", points[node_index] - shape_centroids[facet_index],
                           normals[facet_index])
        facing = np.zeros((mesh.n, points.shape[1]))
        for column in range(corner_facets.shape[1]):
            np.add.at(facing, corner_facets[:, column], normals)
        against = np.einsum("ij,ij->i", facing[node_index], normals[facet_index])
        has_normal = (normals[facet_index] != 0).any(axis=1)  # not the edges of shells
        keep = ((height >= -eps) & (against < 0)) | ~has_normal
        node_index, facet_index = node_index[keep], facet_index[keep]
        own = (facets[facet_index] == node_index[:, None]).any(axis=1)
        near = np.abs(points[facets[facet_index]] - points[node_index][:, None, :]).max(axis=2)
        keep = ~own & ~(near < eps).any(axis=1)
        node_index, facet_index = node_index[keep], facet_index[keep]
        distance = point_facet_distance(points[node_index], corners[facet_index])
        limit = TOUCH_RELATIVE * np.minimum(sizes[facet_index], node_size[node_index])
        hanging = np.unique(node_index[distance < limit])
    return Conformity(float(eps), pairs, coincident_facets, hanging, _overlapping_cells(mesh))


def _overlapping_cells(mesh: Mesh) -> np.ndarray:
    """Cells that repeat another cell's corners or share a facet with two other cells."""
    info = cell_type_info(mesh.cell_type)
    if info.dim == 1:
        ends = np.sort(mesh.cells[:, :2], axis=1)
        keys = facet_keys(ends, mesh.n)
        _, inverse, counts = np.unique(keys, return_inverse=True, return_counts=True)
        return np.flatnonzero(counts[inverse] > 1)
    corners = np.sort(mesh.cells[:, :info.corners], axis=1)
    _, inverse, counts = np.unique(corners, axis=0, return_inverse=True, return_counts=True)
    repeated = counts[inverse.ravel()] > 1
    local = info.facets[:, :info.facet_corners]
    facets = mesh.cells[:, local].reshape(-1, local.shape[1])
    _, inverse, counts = np.unique(facet_keys(facets, mesh.n), return_inverse=True,
                                   return_counts=True)
    crowded = (counts[inverse.ravel()] > 2).reshape(mesh.m, -1).any(axis=1)
    return np.flatnonzero(repeated | crowded)


def check_not_inside(inner, outer, labels: tuple[str, str], inner_is_a: bool,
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
    inside = np.flatnonzero(geometry.ray_crossings(points, corners) % 2 == 1)
    if len(inside) == 0:
        return
    # Deeper than a tenth of the node's own boundary edges: not merely touching.
    segments = facets[:, cell_type_info(mesh.cell_type).facet_segments]  # (f, s, 2)
    lengths = np.linalg.norm(mesh.points[segments[..., 1]] - mesh.points[segments[..., 0]],
                             axis=-1)
    node_size = geometry.shortest_edge_at_nodes(mesh.n, segments, lengths)
    depth, nearest = geometry.distance_to_facets(points[inside], corners)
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


def glued_facets(a: Mesh, facets_a, partner_a, b: Mesh, facets_b, partner_b):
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
    glued_a[full_a] = member(keys_a, keys_b)
    glued_b[full_b] = member(keys_b, keys_a)
    return glued_a, glued_b


def member(values: np.ndarray, pool: np.ndarray) -> np.ndarray:
    """``np.isin(values, pool)`` by a sort of `pool` and a binary search (faster here)."""
    if values.dtype.kind == "V":  # the packed keys of very large meshes
        return np.isin(values, pool)
    ordered = np.sort(pool)
    at = np.minimum(np.searchsorted(ordered, values), len(ordered) - 1)
    return ordered[at] == values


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
    """Which pairs of facets lie against each other (the test of :func:`overlapping_facets`).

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


def overlapping_facets(own, other, eps):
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
    info = cell_type_info(mesh.cell_type)
    my_geometry = facet_geometry(mesh.points, mesh.cells, info, facets[mine], owners[mine])
    their_geometry = facet_geometry(other_mesh.points, other_mesh.cells, info,
                                     other_facets[theirs], other_owners[theirs])
    _, centroids, _, heights, _, lengths = my_geometry
    radii = their_geometry[4]
    reach = float(radii.max() + eps
                  + max(TOUCH_RELATIVE * heights.max(), CURVED_TOUCH_RELATIVE * lengths.max()))
    counts, their_index = geometry.ball_pairs(cKDTree(their_geometry[1]), centroids, reach)
    if len(their_index) == 0:
        return nothing
    mine_index = np.repeat(np.arange(len(mine)), counts)
    # Pairs of facets that share a node: where the parts are already joined.
    partners = partner[facets[mine[mine_index], :info.facet_corners]]
    their_nodes = other_facets[theirs[their_index], :info.facet_corners]
    joined = (partners[:, :, None] == their_nodes[:, None, :]).any(axis=(1, 2))
    on = touching(take_geometry(my_geometry, mine_index),
                   take_geometry(their_geometry, their_index), joined, eps)
    if not on.any():
        return nothing
    nodes = sorted_unique(facets[mine[mine_index[on]]])
    nodes = nodes[partner[nodes] < 0]
    cells = sorted_unique(other_owners[theirs[their_index[on]]])
    if len(nodes) == 0:  # facets whose corners all have partners, glued to nothing
        return 0, cells, None
    gaps, _ = cKDTree(other_mesh.points[sorted_unique(other_facets)]).query(mesh.points[nodes])
    return len(nodes), cells, float(gaps.max())


def warn_hinge(label_a: str, label_b: str, q: int, dim: int) -> None:
    """Warn (:class:`~stitchmesh.errors.HingeWarning`) that two parts share only nodes.

    `label_a` and `label_b` name the parts, `q` is the number of nodes they
    share and `dim` the dimension of their cells (2: they share no edge, 3: no
    face). The warning points at the caller of the function that called
    :func:`~stitchmesh.stitch.find_coincident_nodes`.
    """
    side = "edge" if dim == 2 else "face"
    warnings.warn(HingeWarning(
        f"parts {label_a} and {label_b} share {q} node(s) but no {side}: "
        "they are joined only at those nodes (a hinge or a point contact); check that "
        "the parts are placed as intended",
        (label_a, label_b), q), stacklevel=4,
    )
