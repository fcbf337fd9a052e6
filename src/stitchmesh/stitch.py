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

import warnings
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from .cells import cell_type_info
from .checks import mesh_argument, optional_eps
from .conformity import (
    check_not_inside,
    glued_facets,
    opposite,
    overlapping_facets,
    warn_hinge,
)
from .errors import (
    DisconnectedWarning,
    HingeWarning,
    NonConformingInterfaceError,
    OverlappingPartsError,
    ParameterError,
    ParameterTypeError,
)
from .mesh import Boundary, Mesh
from .named_sets import merge_named_sets
from .tolerances import STITCH_EPS_RELATIVE, TOUCH_RELATIVE
from .topology import facet_keys

__all__ = [
    "Coincidence",
    "DisconnectedWarning",
    "HingeWarning",
    "NonConformingInterfaceError",
    "OverlappingPartsError",
    "check_compatible",
    "default_eps",
    "find_coincident_nodes",
    "join",
    "part_boundary",
    "part_label",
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


def part_label(mesh: Mesh, fallback: str) -> str:
    """How stitching names a part in messages: its name quoted, or `fallback`."""
    return repr(mesh.name) if mesh.name else fallback


def part_boundary(mesh: Mesh):
    """The boundary that stitching matches: facets (f, k), owner cells (f,), nodes (b,).

    The mesh's :class:`~stitchmesh.mesh.Boundary` record; for line cells
    (frames) every node, each its own facet (k = 1, owner 0).
    """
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
    shortest, _ = _boundary_edge_range(a, part_boundary(a)[0], b, part_boundary(b)[0])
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
    check_compatible(a, b)
    eps = optional_eps(eps)
    label_a, label_b = part_label(a, "first part"), part_label(b, "second part")
    facets_a, owners_a, nodes_a = part_boundary(a)
    facets_b, owners_b, nodes_b = part_boundary(b)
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
        check_not_inside((b, facets_b, owners_b, candidates_b, np.full(b.n, -1)),
                         (a, facets_a, owners_a), (label_a, label_b), False, a.m)
        check_not_inside((a, facets_a, owners_a, candidates_a, np.full(a.n, -1)),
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
    glued_a, glued_b = glued_facets(a, facets_a, partner_a, b, facets_b, partner_b)
    part_a = (a, facets_a, owners_a, near_a, partner_a, glued_a)
    part_b = (b, facets_b, owners_b, near_b, partner_b, glued_b)
    hits_b, cells_a, gap_b = overlapping_facets(part_b, part_a, eps)
    hits_a, cells_b, gap_a = overlapping_facets(part_a, part_b, eps)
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
    check_not_inside((b, facets_b, owners_b, candidates_b, partner_b), (a, facets_a, owners_a),
                     (label_a, label_b), False, a.m)
    check_not_inside((a, facets_a, owners_a, candidates_a, partner_a), (b, facets_b, owners_b),
                     (label_a, label_b), True, a.m)
    if coincidence.q == 0:
        _warn_disconnected(label_a, label_b)
    elif facets_a.shape[1] > 1 and not glued_a.any():
        warn_hinge(label_a, label_b, coincidence.q, cell_type_info(a.cell_type).dim)
    return coincidence


def _warn_disconnected(label_a: str, label_b: str) -> None:
    warnings.warn(DisconnectedWarning(
        f"parts {label_a} and {label_b} share no node: the stitched mesh is disconnected",
        (label_a, label_b)), stacklevel=3)


def check_compatible(a: Mesh, b: Mesh) -> None:
    """Refuse parts that cannot be stitched: not meshes, or of other cell types or dimensions."""
    mesh_argument(a, "a")
    mesh_argument(b, "b")
    if a.cell_type != b.cell_type or a.dim != b.dim:
        info_a, info_b = cell_type_info(a.cell_type), cell_type_info(b.cell_type)
        hint = ""
        if info_a.linear == info_b.linear and a.cell_type != b.cell_type:
            hint = (" (the interface would mix element orders or serendipity and Lagrange "
                    "cells; build both parts with the same order= and serendipity=)")
        raise ParameterError(
            f"cannot stitch {part_label(a, 'the first part')} ({a.cell_type}, dim {a.dim}) to "
            f"{part_label(b, 'the second part')} ({b.cell_type}, dim {b.dim}): "
            f"parts must have the same cell type and space dimension{hint}"
        )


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

    Raises
    ------
    ParameterError
        If `coincidence` is not one of these two parts': its node numbers out
        of range or repeated, B not increasing, or a pair of nodes farther
        apart than its ``eps`` (L-infinity; ``eps = 0``: the same point).
    """
    check_compatible(a, b)
    _check_coincidence(a, b, coincidence)
    return _join(a, b, coincidence, name)


def _check_coincidence(a: Mesh, b: Mesh, coincidence) -> None:
    if not isinstance(coincidence, Coincidence):
        raise ParameterTypeError(f"expected a Coincidence, got {type(coincidence).__name__}",
                                 field="coincidence")
    a_nodes, b_nodes = np.asarray(coincidence.a_nodes), np.asarray(coincidence.b_nodes)
    eps = coincidence.eps

    def refuse(detail):
        raise ParameterError(detail, field="coincidence")

    if a_nodes.ndim != 1 or a_nodes.shape != b_nodes.shape:
        refuse(f"expected two node lists of one length, got shapes {a_nodes.shape} and "
               f"{b_nodes.shape}")
    if len(a_nodes) == 0:
        return
    if not (np.issubdtype(a_nodes.dtype, np.integer) and np.issubdtype(b_nodes.dtype,
                                                                      np.integer)):
        refuse("expected integer node numbers")
    if not (np.isfinite(eps) and eps >= 0):
        refuse(f"expected eps >= 0, got {eps!r}")
    for nodes, mesh, label in ((a_nodes, a, "a_nodes"), (b_nodes, b, "b_nodes")):
        bad = np.flatnonzero((nodes < 0) | (nodes >= mesh.n))
        if len(bad):
            refuse(f"{label}[{bad[0]}] = {nodes[bad[0]]} is not a node (expected 0 to "
                   f"{mesh.n - 1})")
    if (np.diff(b_nodes) <= 0).any():
        refuse("b_nodes: expected increasing node numbers (the set B in order)")
    if len(np.unique(a_nodes)) != len(a_nodes):
        refuse("a_nodes: a node of the first part has two partners")
    gap = np.abs(a.points[a_nodes] - b.points[b_nodes]).max(axis=1)
    far = np.flatnonzero(gap >= eps if eps > 0 else gap > 0)
    if len(far):
        i = far[0]
        refuse(f"nodes {a_nodes[i]} and {b_nodes[i]} do not coincide: they are {gap[i]:g} "
               f"apart (eps = {eps:g})")


def _join(a: Mesh, b: Mesh, coincidence: Coincidence, name: str | None = None) -> Mesh:
    """:func:`join` of a coincidence known to be valid."""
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
    if name is None:
        name = "+".join(x for x in (a.name, b.name) if x)
    boundary = None
    if cell_type_info(a.cell_type).dim > 1:
        facets_a, owners_a, _ = part_boundary(a)
        facets_b, owners_b, _ = part_boundary(b)
        boundary = Boundary.of(*_boundary_of_union(
            np.concatenate([facets_a, new_number[facets_b]]),
            np.concatenate([owners_a, owners_b + a.m]),
            len(points), cell_type_info(a.cell_type).facet_corners,
        ), len(points))
    node_sets, cell_sets, facet_sets = merge_named_sets(
        (a, b), np.concatenate([np.arange(n1), new_number]), (0, n1), (0, a.m), cells,
        boundary)
    return Mesh._trusted(points, cells, a.cell_type, node_sets, cell_sets, name, boundary,
                         facet_sets)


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
    overlapping = np.flatnonzero(~opposite(facets[first, :corners], facets[second, :corners]))
    if overlapping.size:
        raise OverlappingPartsError(
            f"{overlapping.size} boundary facet(s) of one part coincide with facets of the "
            "other that face the same way: the parts overlap (lie on the same side of their "
            "shared surface) instead of meeting at it",
            np.unique(owners[np.concatenate([first[overlapping], second[overlapping]])]),
        )
    keep = ~twice
    return np.ascontiguousarray(facets[keep]), owners[keep]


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
    return _join(a, b, find_coincident_nodes(a, b, eps))
