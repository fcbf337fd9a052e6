"""Topology of a mesh: incidence, adjacency, boundary, and the shape's hierarchy.

The paper (section 3.3) starts the frontal renumbering from the *vertices* and
*boundary edges* of the finite element model, and section 3.5 adds the *side
surfaces*. This module finds them from the cell table alone, which realizes the
hierarchy of volumes, surfaces, lines and points of the shape:

volumes
    The cells themselves (each connected component of the mesh is one body).
surfaces (3D only)
    The boundary faces (facets of one cell only), grouped into *side surfaces*:
    connected patches of faces that meet at smooth edges. Two boundary faces
    sharing an edge belong to the same patch unless their outward normals
    differ by more than :data:`~stitchmesh.tolerances.FEATURE_ANGLE_DEGREES`.
    A box has 6 side surfaces.
lines
    The *feature edges* where the boundary folds: in 3D, the face edges between
    two side surfaces (or shared by other than two boundary faces); in 2D, every
    edge of the boundary polygon; for a frame of bars, the bars. They are
    chained into *boundary edges* (polylines) that run from corner to corner:
    a box has 12, a rectangle 4.
points
    The *corners* where lines end: the paper's *vertices* (corner nodes that
    occur in exactly one element), nodes where other than two feature edges meet, and
    nodes where a line turns by more than the feature angle. A box has 8
    corners, all of them vertices; an L-shaped plate has 6 corners, of which
    the 5 convex ones are vertices (its re-entrant corner node lies in three
    elements).

The paper's own search (section 3.3) walks node by node from a node of two elements; it
finds the same chains on a 2D mesh. Here they come from one depth-first traversal of the
feature-edge graph in compiled code (:mod:`scipy.sparse.csgraph`), without Python loops.

Cells with mid nodes have the topology of their linear counterparts: facets are matched
by their corners, every node of a cell is adjacent to every other, only corner nodes can
be vertices or corners, and the boundary edges and side surfaces include the mid nodes (a
boundary edge runs corner, mid, corner, mid, ...; its segments are edge halves).
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import groupby

import numpy as np
import scipy.sparse as sp

# scipy.sparse.csgraph (a quarter of a second of start-up) is imported by the functions
# that use it: the file formats import this module for the boundary alone.
from .arrays import member, sorted_unique, split_at
from .cells import cell_type_info
from .errors import ParameterError
from .mesh import Mesh
from .tolerances import FEATURE_ANGLE_DEGREES

__all__ = [
    "ShapeHierarchy",
    "boundary_edges",
    "boundary_facets",
    "boundary_nodes",
    "cell_positions",
    "corners",
    "feature_edges",
    "float_pattern",
    "node_adjacency",
    "node_cell_incidence",
    "node_graphs",
    "node_occurrences",
    "shape_hierarchy",
    "side_surfaces",
    "stable_argsort",
    "symmetric_pattern",
    "unit_pattern",
    "vertices",
]


def boundary_facets(mesh: Mesh) -> tuple[np.ndarray, np.ndarray]:
    """Facets that belong to exactly one cell: ``mesh.boundary``'s facets and owners.

    Parameters
    ----------
    mesh : Mesh

    Returns
    -------
    facets : (f, k) int ndarray, read-only
        Node numbers of each boundary facet, all of them, in the order of the
        cell type's ``facets`` table (outward orientation for hexahedron faces,
        the cell's own direction for quad edges): the corners first, then the
        mid-edge nodes and face centre of cells with mid nodes.
    owners : (f,) int ndarray, read-only
        The cell each facet belongs to.

    Notes
    -----
    For line cells the facets are the end nodes (a boundary node is the paper's vertex).
    The arrays are those of the mesh's :class:`~stitchmesh.mesh.Boundary` record,
    computed once (:func:`~stitchmesh.cells.find_boundary_facets`) or recorded by the code
    that built the mesh (structured blocks, stitching), possibly in another order.
    """
    boundary = mesh.boundary
    return boundary.facets, boundary.owners


def boundary_nodes(mesh: Mesh) -> np.ndarray:
    """Sorted node numbers on the boundary, (b,) int ndarray.

    For line meshes (frames), every node is returned: bars may be joined at any
    of their nodes.
    """
    if cell_type_info(mesh.cell_type).dim == 1:
        return np.arange(mesh.n)
    return mesh.boundary.nodes.copy()


# -- incidence and adjacency -----------------------------------------------------------
def _index_dtype(size: int):
    return np.int32 if size < np.iinfo(np.int32).max else np.int64


def node_cell_incidence(mesh: Mesh) -> sp.csr_matrix:
    """The node-element incidence matrix: (n, m) scipy.sparse.csr_matrix of int8.

    Entry ``(i, e)`` is 1 when node ``i`` is a node of cell ``e`` (the number of times it
    occurs there, for a cell that repeats a node); the column indices of each row are
    sorted. Row ``i`` lists the cells of node ``i``; its sum is the node's occurrence count.
    """
    incidence = _incidence_csr(mesh.cells, mesh.n, None)
    incidence.sum_duplicates()
    return incidence.astype(np.int8)


def node_adjacency(mesh: Mesh) -> sp.csr_matrix:
    """Node adjacency: two nodes are adjacent when they share a cell.

    Parameters
    ----------
    mesh : Mesh

    Returns
    -------
    (n, n) scipy.sparse.csr_matrix of int8
        Symmetric pattern with unit entries, sorted indices and no diagonal.
        An interior node of a structured quad grid has 8 neighbours, of a hex
        grid 26.

    Notes
    -----
    The sparse product ``B @ B.T`` of the incidence :func:`node_cell_incidence` with the
    diagonal removed: faster, in a fraction of the memory, than a COO matrix of all
    ``nu (nu - 1)`` node pairs of each cell, whose duplicates must then be summed.
    """
    return _adjacency(_incidence_csr(mesh.cells, mesh.n, None))


def node_graphs(mesh: Mesh) -> tuple[sp.csr_matrix, tuple[np.ndarray, np.ndarray]]:
    """The node adjacency and the node -> cell positions, built together.

    Returns
    -------
    adjacency : (n, n) scipy.sparse.csr_matrix of int8
        :func:`node_adjacency`.
    positions : ((n + 1,) int ndarray, (k,) int ndarray)
        :func:`cell_positions` of the cells, from the same transposition.
    """
    incidence = _incidence_csr(mesh.cells, mesh.n, True)
    positions = _deduplicated_positions(incidence)
    incidence.data = np.ones(len(incidence.data), dtype=np.int32)  # positions keeps its own
    return _adjacency(incidence), positions


def cell_positions(cells: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Where each node occurs in an (m, nu) cell table: node -> cells as CSR arrays.

    Returns
    -------
    indptr : (n + 1,) int ndarray
    flat : (k,) int ndarray
        Row ``i`` (``flat[indptr[i]:indptr[i + 1]]``) holds ``c * nu + j`` for
        each cell ``c`` that has node ``i`` as its local node ``j``, cells in
        increasing order; a cell that repeats a node is listed once, at its
        first local position.
    """
    return _deduplicated_positions(_incidence_csr(np.asarray(cells), n, True))


def _incidence_csr(cells: np.ndarray, n: int, positions) -> sp.csr_matrix:
    """(n, m) node -> cell CSR; values int32 ones, or (`positions`) the flat positions."""
    m, nu = cells.shape
    itype = _index_dtype(max(n, m * nu))
    # Column e of the incidence is the node list of cell e: build it as CSC without
    # sorting anything, then let scipy transpose it into CSR (a stable counting sort).
    data = np.arange(m * nu, dtype=itype) if positions else np.ones(m * nu, dtype=np.int32)
    return sp.csc_matrix(
        (data, cells.ravel().astype(itype), np.arange(0, m * nu + 1, nu, dtype=itype)),
        shape=(n, m),
    ).tocsr()


def _deduplicated_positions(incidence: sp.csr_matrix) -> tuple[np.ndarray, np.ndarray]:
    """(indptr, flat positions) of a positions incidence, each (node, cell) pair once."""
    indptr, flat, cells = incidence.indptr, incidence.data, incidence.indices
    again = np.zeros(len(cells), dtype=bool)
    again[1:] = cells[1:] == cells[:-1]  # a cell that repeats a node, or a row boundary
    if not again.any():
        return indptr, flat
    again[indptr[:-1][np.diff(indptr) > 0]] = False
    if not again.any():
        return indptr, flat
    n = len(indptr) - 1
    rows = np.repeat(np.arange(n), np.diff(indptr))
    keep = ~again
    indptr = np.zeros(n + 1, dtype=indptr.dtype)
    np.cumsum(np.bincount(rows[keep], minlength=n), out=indptr[1:])
    return indptr, flat[keep]


def _adjacency(incidence: sp.csr_matrix) -> sp.csr_matrix:
    # int32 values: the count of shared cells cannot wrap around to zero.
    adjacency = (incidence @ incidence.T).tocsr()
    adjacency.sort_indices()
    # Every node of a mesh is in a cell, so the diagonal is stored and this is in place.
    adjacency.setdiag(0)
    adjacency.eliminate_zeros()
    adjacency.data = np.ones(adjacency.nnz, dtype=np.int8)
    return adjacency


def pattern_components(graph: sp.csr_matrix) -> tuple[int, np.ndarray]:
    """Connected components of a symmetric sparsity pattern.

    Parameters
    ----------
    graph : (n, n) scipy.sparse.csr_matrix
        Symmetric pattern (the values are not read).

    Returns
    -------
    count : int
    labels : (n,) int ndarray
        The component of each node.

    Notes
    -----
    A breadth-first search from node 0 first: when it reaches every node (the usual case)
    nothing else is needed; otherwise the strong components of the symmetric graph (its
    components, without a transpose).
    """
    from scipy.sparse.csgraph import breadth_first_order, connected_components

    pattern = float_pattern(graph)
    n = graph.shape[0]
    if n and len(breadth_first_order(pattern, 0, directed=True,
                                     return_predecessors=False)) == n:
        return 1, np.zeros(n, dtype=np.int32)
    return connected_components(pattern, directed=True, connection="strong")


def float_pattern(graph: sp.csr_matrix) -> sp.csr_matrix:
    """`graph`'s pattern with float64 values for scipy's csgraph, without a copy (one
    float64 broadcast over the entries; csgraph would convert them), sharing its indices."""
    ones = np.broadcast_to(np.float64(1.0), (graph.nnz,))
    return sp.csr_matrix((ones, graph.indices, graph.indptr), shape=graph.shape, copy=False)


def unit_pattern(matrix: sp.csr_matrix) -> sp.csr_matrix:
    """`matrix` (square CSR) as unit int8 entries, canonical, without its diagonal."""
    matrix.sum_duplicates()  # sorts the indices too
    n = matrix.shape[0]
    rows = np.repeat(np.arange(n, dtype=matrix.indices.dtype), np.diff(matrix.indptr))
    off = matrix.indices != rows
    indptr = np.zeros(n + 1, dtype=matrix.indptr.dtype)
    np.cumsum(np.bincount(rows[off], minlength=n), out=indptr[1:])
    pattern = sp.csr_matrix((np.ones(int(off.sum()), dtype=np.int8), matrix.indices[off], indptr),
                            shape=matrix.shape)
    pattern.has_sorted_indices = True
    return pattern


def symmetric_pattern(matrix) -> sp.csr_matrix:
    """The graph of a sparse matrix: the pattern of ``A + A.T`` without the diagonal.

    Parameters
    ----------
    matrix : (n, n) sparse matrix or array_like
        Any square matrix, e.g. one that holds a single triangle of a
        symmetric one. (``scipy.io.mmread`` already mirrors the triangle of a
        MatrixMarket ``symmetric`` file; this also drops the diagonal.)

    Returns
    -------
    (n, n) scipy.sparse.csr_matrix of int8
        Symmetric, unit entries, sorted indices, no diagonal. Explicitly stored
        zeros count as entries (they belong to the pattern).

    Raises
    ------
    ValueError
        If `matrix` is not square.
    """
    pattern = sp.csr_matrix(matrix)
    if pattern.ndim != 2 or pattern.shape[0] != pattern.shape[1]:
        raise ParameterError(f"expected a square matrix, got shape {pattern.shape}", field="matrix")
    pattern = sp.csr_matrix(
        (np.ones(pattern.nnz, dtype=np.int8), pattern.indices, pattern.indptr),
        shape=pattern.shape,
    )
    return unit_pattern((pattern + pattern.T).tocsr())


# -- points: vertices and corners ------------------------------------------------------
def node_occurrences(mesh: Mesh) -> np.ndarray:
    """Number of cells each node occurs in, (n,) int ndarray."""
    return np.bincount(mesh.cells.ravel(), minlength=mesh.n)


def _corner_nodes(mesh: Mesh) -> np.ndarray:
    """(n,) bool: nodes that are a corner of some cell (every node of linear cells)."""
    corners = cell_type_info(mesh.cell_type).corners
    if corners == mesh.cells.shape[1]:
        return np.ones(mesh.n, dtype=bool)
    mask = np.zeros(mesh.n, dtype=bool)
    mask[mesh.cells[:, :corners].ravel()] = True
    return mask


def _vertex_mask(mesh: Mesh) -> np.ndarray:
    return (node_occurrences(mesh) == 1) & _corner_nodes(mesh)


def vertices(mesh: Mesh) -> np.ndarray:
    """The paper's vertices: corner nodes that occur in exactly one element.

    Returns
    -------
    (k,) int ndarray
        Sorted node numbers: the 4 corners of a structured quadrilateral, the
        8 corners of a box, the free ends of a frame. Mid-edge nodes and face
        centres on the boundary, which also lie in one element, are not
        vertices.
    """
    return np.flatnonzero(_vertex_mask(mesh))


def _check_angle(feature_angle) -> float:
    angle = FEATURE_ANGLE_DEGREES if feature_angle is None else feature_angle
    try:
        angle = float(angle)
    except (TypeError, ValueError):
        angle = float("nan")
    if not 0.0 < angle < 180.0:
        raise ParameterError(
            f"expected degrees in (0, 180), got {feature_angle!r}", field="feature_angle"
        )
    return angle


def _unit(vectors: np.ndarray) -> np.ndarray:
    length = np.sqrt(np.einsum("ij,ij->i", vectors, vectors))[:, None]
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = vectors / length
    unit[~np.isfinite(unit)] = 0.0
    return unit


def stable_argsort(keys: np.ndarray, bound: int) -> np.ndarray:
    """``np.argsort(keys, kind="stable")`` of (k,) integer keys in [0, bound), a (k,) int64
    ndarray: one value sort of ``key * k + index`` when that fits in 63 bits (several
    times faster)."""
    count = len(keys)
    if count < 2 or bound * count >= 2**62:
        return np.argsort(keys, kind="stable")
    return np.sort(keys.astype(np.int64) * count + np.arange(count, dtype=np.int64)) % count


# -- lines and surfaces ----------------------------------------------------------------
@dataclass(frozen=True)
class _Surface:
    """Boundary faces of a hexahedral mesh, their edges and how they fold."""

    faces: np.ndarray  # (f, k) boundary faces, outward, corners first
    edges: np.ndarray  # (e, 2) face edges (halves for mid nodes), sorted node pairs, unique
    feature: np.ndarray  # (e,) bool: the edge is a feature edge
    labels: np.ndarray  # (f,) side surface of each face


def _is_solid(mesh: Mesh) -> bool:
    return cell_type_info(mesh.cell_type).dim == 3


def _surface(mesh: Mesh, angle: float) -> _Surface:
    from scipy.sparse.csgraph import connected_components

    faces, _ = boundary_facets(mesh)
    n = mesh.n
    # The cross product of the diagonals is normal to a (possibly warped) quad; axis by
    # axis (numpy gathers and reduces the narrow axis of (f, 3) arrays slowly).
    coordinates = np.ascontiguousarray(mesh.points.T)
    corners = np.ascontiguousarray(faces[:, :4].T)
    ax, ay, az = (np.take(c, corners[2]) - np.take(c, corners[0]) for c in coordinates)
    bx, by, bz = (np.take(c, corners[3]) - np.take(c, corners[1]) for c in coordinates)
    normals = [ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx]
    length = np.sqrt(normals[0] * normals[0] + normals[1] * normals[1]
                     + normals[2] * normals[2])
    with np.errstate(invalid="ignore", divide="ignore"):
        normals = [c / length for c in normals]
    for c in normals:  # a degenerate face has no normal
        c[~np.isfinite(c)] = 0.0
    # the pieces of each face's rim: its 4 sides, or their 8 halves with mid nodes
    rim = cell_type_info(mesh.cell_type).facet_segments
    ends = faces[:, rim].reshape(-1, 2)
    low, high = np.minimum(ends[:, 0], ends[:, 1]), np.maximum(ends[:, 0], ends[:, 1])
    keys = low.astype(np.int64) * n + high
    # The pieces by key, each key's in the order of the faces (one stable sort).
    order = stable_argsort(keys, n * n)
    ordered = keys[order]
    new = np.ones(len(keys), dtype=bool)
    new[1:] = ordered[1:] != ordered[:-1]
    start = np.flatnonzero(new)
    counts = np.diff(np.append(start, len(keys)))
    first = order[start]
    edges = np.column_stack([low[first], high[first]])
    face_of = order // len(rim)
    two = np.flatnonzero(counts == 2)
    f1, f2 = face_of[start[two]], face_of[start[two] + 1]
    x, y, z = ((np.take(c, f1), np.take(c, f2)) for c in normals)
    cosine = x[0] * x[1] + y[0] * y[1] + z[0] * z[1]
    smooth = cosine >= np.cos(np.deg2rad(angle))
    feature = np.ones(len(edges), dtype=bool)  # non-manifold edges are features too
    feature[two[smooth]] = False
    # (each smooth edge once: the components of a directed graph's undirected version)
    graph = sp.csr_matrix(
        (np.ones(int(smooth.sum())), (f1[smooth], f2[smooth])), shape=(len(faces), len(faces)))
    _, labels = connected_components(graph, directed=True, connection="weak")
    return _Surface(faces, edges, feature, labels)


def _line_segments(mesh: Mesh, surface: _Surface | None) -> tuple[np.ndarray, bool]:
    """The segments the boundary edges are made of, and whether they are oriented.

    Straight pieces between consecutive nodes: with mid nodes, each edge gives
    its two halves, in order along it.
    """
    info = cell_type_info(mesh.cell_type)
    if info.dim == 1:
        return (mesh.cells if info.order == 1
                else np.ascontiguousarray(mesh.cells[:, info.segments].reshape(-1, 2))), False
    if info.dim == 2:
        facets, _ = boundary_facets(mesh)
        if info.order == 1:
            return facets, True
        return np.ascontiguousarray(facets[:, info.facet_segments].reshape(-1, 2)), True
    return surface.edges[surface.feature], False


def _corner_mask(mesh: Mesh, segments: np.ndarray, angle: float, vertex=None) -> np.ndarray:
    """(n,) bool: nodes where the lines made of `segments` end or break (`vertex`: the
    mesh's :func:`_vertex_mask`, if known)."""
    n = mesh.n
    ends = segments.ravel()
    degree = np.bincount(ends, minlength=n)
    corner = (degree > 0) & ((degree != 2) | (_vertex_mask(mesh) if vertex is None else vertex))
    # The two neighbours of each node of degree 2 along the lines, and the turn there.
    others = segments[:, ::-1].ravel()
    order = stable_argsort(ends, n)
    start = np.concatenate([[0], np.cumsum(degree)[:-1]])
    middle = np.flatnonzero(degree == 2)
    before = others[order[start[middle]]]
    after = others[order[start[middle] + 1]]
    points = mesh.points
    cosine = np.einsum("ij,ij->i", _unit(points[middle] - points[before]),
                       _unit(points[after] - points[middle]))
    # a line may break at a corner node, never inside a curved edge at its mid node
    turned = middle[cosine < np.cos(np.deg2rad(angle))]
    corner[turned[_corner_nodes(mesh)[turned]]] = True
    return corner


def _chains(segments: np.ndarray, corner: np.ndarray, oriented: bool) -> list[np.ndarray]:
    """Chain `segments` into polylines that run from corner to corner.

    Every corner end of a segment gets a private copy of the node, so the
    chains become disjoint paths (and, where no corner lies on a loop, cycles);
    one depth-first traversal from an extra source linked to one start per
    chain then lists each chain's nodes contiguously and in order.
    """
    from scipy.sparse.csgraph import depth_first_order

    if len(segments) == 0:
        return []
    n = len(corner)
    ends = segments.copy()
    copies = np.flatnonzero(corner[ends].ravel())
    ends.ravel()[copies] = n + np.arange(len(copies))
    original = np.concatenate([np.arange(n), segments.ravel()[copies]])
    # The nodes the segments use, increasing, and each end's place among them.
    used = np.bincount(ends.ravel(), minlength=n + len(copies)) > 0
    nodes = np.flatnonzero(used)
    local = (np.cumsum(used) - 1)[ends]
    k = len(nodes)
    tails, heads = local[:, 0], local[:, 1]
    both = sp.csr_matrix((np.ones(2 * len(local), dtype=np.int8),  # (a symmetric pattern)
                          (np.concatenate([tails, heads]), np.concatenate([heads, tails]))),
                         shape=(k, k))
    count, labels = pattern_components(both)
    # One start per chain: a corner copy of the smallest node, else (a loop) the smallest.
    is_copy = nodes >= n
    ranking = np.lexsort((nodes, original[nodes], ~is_copy, labels))
    starts = ranking[np.diff(labels[ranking], prepend=-1) != 0]
    linked = sp.csr_matrix((np.broadcast_to(1.0, (both.nnz + count,)),
                            np.concatenate([both.indices, starts]),
                            np.append(both.indptr, both.nnz + count)), shape=(k + 1, k + 1))
    walk = depth_first_order(linked, k, directed=True, return_predecessors=False)[1:]
    offsets = np.flatnonzero(np.diff(labels[walk], prepend=-1))  # where each chain starts
    closed = ~is_copy[walk[offsets]]
    named = original[nodes[walk]]  # the walk in the segments' node numbers
    if oriented:
        # Keep the direction of the oriented segments (domain on the left).
        steps = walk[offsets].astype(np.int64) * k + walk[offsets + 1]
        forward = member(steps, tails.astype(np.int64) * k + heads)
    else:
        # Open chains start at their smaller end; closed ones go to the smaller neighbour.
        last = np.append(offsets[1:], len(walk)) - 1
        forward = ~closed | (named[offsets + 1] < named[last])
    # Place i of a chain read from i, or turned from length - 1 - i (open) or -i (a loop).
    lengths = np.diff(np.append(offsets, len(walk)))
    chain_of = np.repeat(np.arange(len(offsets)), lengths)
    place = np.arange(len(walk)) - np.repeat(offsets, lengths)
    size = np.take(lengths, chain_of)
    source = np.where(np.take(forward, chain_of), place,
                      (size - place - ~np.take(closed, chain_of)) % size)
    ordered = named[np.repeat(offsets, lengths) + source]
    # A loop repeats its first node at its end.
    out_offsets = np.concatenate(([0], np.cumsum(lengths + closed)[:-1]))
    flat = np.empty(len(ordered) + int(closed.sum()), dtype=named.dtype)
    flat[np.repeat(out_offsets, lengths) + place] = ordered
    flat[(out_offsets + lengths)[closed]] = ordered[offsets[closed]]
    pieces = split_at(flat, out_offsets[1:])
    return [pieces[i] for i in np.lexsort((flat[out_offsets + 1], flat[out_offsets])).tolist()]


def _patches(faces: np.ndarray, labels: np.ndarray, n: int) -> list[np.ndarray]:
    """Sorted node sets of the face groups `labels`, in lexicographic order."""
    # (a sort: numpy's unique hashes, several times slower on large integer arrays)
    codes = sorted_unique(np.repeat(labels.astype(np.int64), faces.shape[1]) * n
                          + faces.ravel())
    owner, nodes = np.divmod(codes, n)
    cuts = np.flatnonzero(owner[1:] != owner[:-1]) + 1
    patches = [p.astype(np.intp) for p in split_at(nodes, cuts)] if len(nodes) else []
    # Lexicographic: by the smallest node, whole lists compared only where that is shared.
    firsts = [int(p[0]) for p in patches]
    ranked = sorted(range(len(patches)), key=firsts.__getitem__)
    groups = [[patches[i] for i in g] for _, g in groupby(ranked, key=firsts.__getitem__)]
    return [p for g in groups for p in (sorted(g, key=lambda p: p.tolist()) if g[1:] else g)]


@dataclass(frozen=True, eq=False)
class ShapeHierarchy:
    """Points, lines and surfaces of a mesh's shape (see the module docstring).

    Attributes
    ----------
    dim : int
        Topological dimension of the cells (1 bars, 2 quads, 3 hexahedra).
    vertices : (k,) int ndarray
        The paper's vertices: nodes of exactly one element, sorted.
    corners : (c,) int ndarray
        Sorted nodes where boundary edges end (includes the vertices on lines).
    feature_edges : (s, 2) int ndarray
        The segments the boundary edges are made of: 3D feature edges (sorted
        node pairs), 2D boundary polygon edges (oriented with the domain on the
        left), or bars; for cells with mid nodes, the halves of those edges.
    edges : tuple of (p,) int ndarrays
        The boundary edges, each ordered along its line from corner to corner;
        a closed line without a corner repeats its first node at the end. In
        2D they run with the domain on their left (counter-clockwise around
        the outer boundary).
    surfaces : tuple of (q,) int ndarrays
        Sorted node sets of the side surfaces (3D only; empty otherwise).
    feature_angle : float
        The angle in degrees used to find folds and corners.
    """

    dim: int
    vertices: np.ndarray
    corners: np.ndarray
    feature_edges: np.ndarray
    edges: tuple[np.ndarray, ...]
    surfaces: tuple[np.ndarray, ...]
    feature_angle: float


def _lines(mesh: Mesh, angle: float, surface: _Surface | None, vertex=None):
    segments, oriented = _line_segments(mesh, surface)
    corner = _corner_mask(mesh, segments, angle, vertex)
    return segments, corner, _chains(segments, corner, oriented)


def shape_hierarchy(mesh: Mesh, feature_angle: float | None = None) -> ShapeHierarchy:
    """Find the vertices, corners, boundary edges and side surfaces in one pass.

    Parameters
    ----------
    mesh : Mesh
    feature_angle : float, optional
        Degrees, default :data:`~stitchmesh.tolerances.FEATURE_ANGLE_DEGREES`.

    Returns
    -------
    ShapeHierarchy
    """
    angle = _check_angle(feature_angle)
    surface = _surface(mesh, angle) if _is_solid(mesh) else None
    vertex = _vertex_mask(mesh)
    segments, corner, chains = _lines(mesh, angle, surface, vertex)
    surfaces = () if surface is None else tuple(
        _patches(surface.faces, surface.labels, mesh.n))
    return ShapeHierarchy(
        dim=cell_type_info(mesh.cell_type).dim,
        vertices=np.flatnonzero(vertex),
        corners=np.flatnonzero(corner),
        feature_edges=segments,
        edges=tuple(chains),
        surfaces=surfaces,
        feature_angle=angle,
    )


def feature_edges(mesh: Mesh, feature_angle: float | None = None) -> np.ndarray:
    """The segments of the shape's lines, (s, 2) int ndarray.

    In 3D, the edges of boundary faces whose two faces' normals differ by more
    than `feature_angle` degrees (or that are shared by other than two boundary
    faces), as sorted node pairs; in 2D, the boundary polygon's edges (domain
    on the left); for bars, the cells.
    """
    angle = _check_angle(feature_angle)
    surface = _surface(mesh, angle) if _is_solid(mesh) else None
    return _line_segments(mesh, surface)[0]


def corners(mesh: Mesh, feature_angle: float | None = None) -> np.ndarray:
    """Sorted nodes where boundary edges end, (c,) int ndarray.

    A node of the lines is a corner when it is a vertex, when other than two
    line segments meet there, or when the line turns there by more than
    `feature_angle` degrees.
    """
    angle = _check_angle(feature_angle)
    surface = _surface(mesh, angle) if _is_solid(mesh) else None
    segments, _ = _line_segments(mesh, surface)
    return np.flatnonzero(_corner_mask(mesh, segments, angle))


def boundary_edges(mesh: Mesh, feature_angle: float | None = None) -> list[np.ndarray]:
    """The paper's boundary edges: chains of boundary nodes between two corners.

    Parameters
    ----------
    mesh : Mesh
    feature_angle : float, optional
        Degrees, default :data:`~stitchmesh.tolerances.FEATURE_ANGLE_DEGREES`.

    Returns
    -------
    list of (p,) int ndarrays
        Each chain lists its nodes in order along the line (consecutive nodes
        share a cell), from one corner to the next; a closed line with no
        corner (a hole's rim) starts at its smallest node and repeats it at the
        end. 2D chains run with the domain on their left. Sorted by their first
        two nodes. A rectangle has 4, a box 12 (its feature edges), a single
        straight bar 1.
    """
    angle = _check_angle(feature_angle)
    surface = _surface(mesh, angle) if _is_solid(mesh) else None
    return _lines(mesh, angle, surface)[2]


def side_surfaces(mesh: Mesh, feature_angle: float | None = None) -> list[np.ndarray]:
    """Node sets of the boundary face patches bounded by feature edges (3D only).

    Parameters
    ----------
    mesh : Mesh
    feature_angle : float, optional
        Degrees, default :data:`~stitchmesh.tolerances.FEATURE_ANGLE_DEGREES`.

    Returns
    -------
    list of (q,) int ndarrays
        Sorted node numbers of each connected group of boundary faces that
        meet across non-feature edges, in lexicographic order: 6 for a box.
        Empty for quad and line meshes.
    """
    angle = _check_angle(feature_angle)
    if not _is_solid(mesh):
        return []
    surface = _surface(mesh, angle)
    return _patches(surface.faces, surface.labels, mesh.n)
