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
from collections.abc import Iterable
from dataclasses import asdict, dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from . import geometry
from .cells import cell_type_info, facet_nodes
from .checks import mesh_argument, optional_eps
from .conformity import (
    check_not_inside,
    facet_geometry,
    glued_facets,
    member,
    overlapping_facets,
    take_geometry,
    touching,
    warn_hinge,
)
from .errors import (
    CompositionError,
    DisconnectedWarning,
    HingeWarning,
    NonConformingInterfaceError,
    OverlappingPartsError,
    ParameterError,
    ParameterTypeError,
)
from .mesh import Boundary, Mesh, sorted_unique
from .tolerances import (
    CURVED_TOUCH_RELATIVE,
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
    eps = optional_eps(eps)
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


def _check_compatible(a: Mesh, b: Mesh) -> None:
    mesh_argument(a, "a")
    mesh_argument(b, "b")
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
    _check_compatible(a, b)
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
        facets_a, owners_a, _ = _boundary(a)
        facets_b, owners_b, _ = _boundary(b)
        boundary = Boundary.of(*_boundary_of_union(
            np.concatenate([facets_a, new_number[facets_b]]),
            np.concatenate([owners_a, owners_b + a.m]),
            len(points), cell_type_info(a.cell_type).facet_corners,
        ), len(points))
    node_sets, cell_sets, facet_sets = _merge_named_sets(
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
    return _join(a, b, find_coincident_nodes(a, b, eps))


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

    All parts are stitched in one pass: one KD-tree over the boundary nodes of
    every part finds every coincidence, and the nodes are numbered as the
    paper's rule applied part after part numbers them: a node takes the number
    of its earliest coincident node, the others get consecutive new numbers in
    the order of the parts and of their nodes. The checks of :func:`stitch`
    (eps, non-conforming interfaces, overlaps, hinges) run for every step on
    the parts that come near each other only.

    Parameters
    ----------
    parts : sequence of Mesh
        The subareas, in the order of stitching; each is stitched onto the
        union of those before it.
    eps : float, optional
        Coincidence radius for every step. Default: ``STITCH_EPS_RELATIVE``
        times the shortest boundary edge of the parts up to and including the
        one being added.
    name : str, optional
        Name of the result (default: the parts' names joined by ``+``).
    progress : object with ``update(n)``, optional
        Told of the parts done (e.g. a ``tqdm`` bar of ``len(parts)``).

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
        for a non-conforming interface or an overlap, the earlier subareas
        involved; ``step``, ``touched`` and ``cause`` say the same for code.
        The first step that fails is reported, with the error that
        :func:`stitch` would raise first at that step.

    Warns
    -----
    DisconnectedWarning
        For a part that shares no node with those before it.
    HingeWarning
        For a part that shares nodes but no facet with those before it.
    """
    if isinstance(parts, str | bytes) or not isinstance(parts, Iterable):
        raise ParameterTypeError(f"expected a sequence of meshes, got {type(parts).__name__}",
                                 field="parts")
    parts = [mesh_argument(part, f"parts[{k}]") for k, part in enumerate(parts)]
    if not parts:
        raise ParameterError("expected at least one mesh, got none", field="parts")
    eps = optional_eps(eps)
    labels = [p.name or f"part {k}" for k, p in enumerate(parts, start=1)]
    final_name = name if name is not None else "+".join(p.name for p in parts if p.name)
    plan = _Composition(parts, labels, eps)
    try:
        mesh, steps = plan.run(progress, final_name)
    except _StepFailure as failure:
        plan.warn(failure.step)
        raise failure.error from None
    plan.warn(len(parts))
    return mesh, CompositionReport(steps)


class _StepFailure(Exception):
    """Internal: step `step` of a composition failed with `error` (a CompositionError)."""

    def __init__(self, step: int, error: Exception):
        super().__init__(str(error))
        self.step = step
        self.error = error


class _Composition:
    """The parts of :func:`compose`, stacked: every node, cell and boundary facet of
    every part in one array, part after part (a part's "stacked" node i is
    ``node_offset[part] + i``)."""

    def __init__(self, parts, labels, eps):
        self.parts, self.labels = parts, labels
        self.k = k = len(parts)
        self.warnings: list = []  # (step, category, message)
        self.given_eps = eps
        first = parts[0]
        for step, part in enumerate(parts[1:], start=1):
            if part.cell_type != first.cell_type or part.dim != first.dim:
                try:
                    union = Mesh._trusted(first.points, first.cells, first.cell_type,
                                          name=first.name if step == 1 else "")
                    _check_compatible(union, part)
                except ValueError as error:
                    raise self.failure(step, f"{self.subject(step)}: {error}", (),
                                       error).error from None
        if eps is not None and not (np.isfinite(eps) and eps > 0):
            error = ParameterError(field="eps", value=eps, expected="a positive finite number")
            raise self.failure(1, f"{self.subject(1)}: {error}", (), error).error
        self.info = info = cell_type_info(first.cell_type)
        self.frame = info.dim == 1
        n = np.array([p.n for p in parts])
        m = np.array([p.m for p in parts])
        self.node_offset = np.concatenate([[0], np.cumsum(n)])
        self.cell_offset = np.concatenate([[0], np.cumsum(m)])
        self.points = np.concatenate([p.points for p in parts])
        self.cells = np.concatenate([p.cells for p in parts])
        self.cells += np.repeat(self.node_offset[:-1], m)[:, None]
        boundaries = [_boundary(p) for p in parts]
        counts = np.array([len(b[0]) for b in boundaries])
        self.facet_offset = np.concatenate([[0], np.cumsum(counts)])
        self.facets = np.concatenate([b[0] for b in boundaries])
        self.facets += np.repeat(self.node_offset[:-1], counts)[:, None]
        self.owners = np.concatenate([b[1] for b in boundaries])
        self.owners += np.repeat(self.cell_offset[:-1], counts)
        self.facet_part = np.repeat(np.arange(k), counts)
        node_counts = np.array([len(b[2]) for b in boundaries])
        self.bnodes = np.concatenate([b[2] for b in boundaries])
        self.bnodes += np.repeat(self.node_offset[:-1], node_counts)
        self.bnode_part = np.repeat(np.arange(k), node_counts)
        # Shortest and longest boundary edge of each part (of the cells, for frames).
        if self.frame:
            rows, segments, row_offset = self.cells, info.segments, self.cell_offset
        else:
            rows, segments, row_offset = self.facets, info.facet_segments, self.facet_offset
        squared = np.zeros((len(rows), len(segments)))
        for axis in self.points.T:
            coordinates = axis[rows]
            for j, (start, end) in enumerate(segments):  # column by column: plain slices
                step = coordinates[:, end] - coordinates[:, start]
                squared[:, j] += step * step
        self.shortest = np.sqrt(np.minimum.reduceat(squared.min(axis=1), row_offset[:-1]))
        self.longest = np.sqrt(np.maximum.reduceat(squared.max(axis=1), row_offset[:-1]))
        if eps is None:
            self.eps = STITCH_EPS_RELATIVE * np.minimum.accumulate(self.shortest)
        else:
            self.eps = np.full(k, float(eps))
        # Each part's box, and the box of the union of the parts before it.
        self.lower = np.minimum.reduceat(self.points, self.node_offset[:-1], axis=0)
        self.upper = np.maximum.reduceat(self.points, self.node_offset[:-1], axis=0)
        union_lower = np.minimum.accumulate(self.lower, axis=0)
        union_upper = np.maximum.accumulate(self.upper, axis=0)
        union_longest = np.maximum.accumulate(self.longest)
        pad = np.maximum(self.eps, TOUCH_RELATIVE * union_longest)[1:, None]
        # the search box of each step (of find_coincident_nodes), step 0 unused
        self.near_lower = np.concatenate([self.lower[:1],
                                          np.maximum(union_lower[:-1], self.lower[1:]) - pad])
        self.near_upper = np.concatenate([self.upper[:1],
                                          np.minimum(union_upper[:-1], self.upper[1:]) + pad])

    # -- messages -------------------------------------------------------------------------
    def subject(self, step: int) -> str:
        return f"subarea {step + 1} {self.labels[step]!r}"

    def failure(self, step, message, touched, cause) -> _StepFailure:
        return _StepFailure(step, CompositionError(message, step, tuple(touched), cause))

    def warn(self, before: int) -> None:
        """Emit the warnings of the steps before `before`, in order."""
        for step, category, message in self.warnings:
            if step < before:
                warnings.warn(message, category, stacklevel=3)

    # -- the pass ---------------------------------------------------------------------------
    def run(self, progress, name: str = ""):
        """Number, check and join; return the mesh (named `name`) and the report's steps.

        Raises _StepFailure for the first step that fails.
        """
        tick = (lambda count: progress.update(count)) if progress is not None else None
        k = self.k
        numbers, new, eps_failure = self.number()
        if eps_failure is not None:
            # the steps before it must pass first; then the eps error is the first
            before = _Composition(self.parts[: eps_failure.step], self.labels, self.given_eps)
            try:
                before.run(None)
            finally:
                self.warnings = before.warnings
            raise eps_failure
        if tick:
            tick(k // 3)
        facets, glued_to = self.glue(numbers)
        failures = list(self.glue_failures)
        if k > 1 and not self.frame:
            failures += self.check_touching(numbers, new, glued_to)
            if self.info.dim == self.points.shape[1]:
                failures += self.check_inside(numbers, new)
        if tick:
            tick(k // 3)
        q = np.bincount(self.bnode_part[~new[self.bnodes]], minlength=k)
        glued_early = np.zeros(k, dtype=bool)
        if not self.frame:
            later = self.facet_part[glued_to >= 0]
            earlier = self.facet_part[glued_to[glued_to >= 0]]
            glued_early[later[earlier < later]] = True
        for step in range(1, k):
            if q[step] == 0:
                self.warnings.append((step, DisconnectedWarning, DisconnectedWarning(
                    f"{self.subject(step)} shares no node with the parts before it: the mesh "
                    "is disconnected", (self.labels[step],), 0, step)))
            elif not self.frame and not glued_early[step]:
                self.warnings.append((step, HingeWarning, HingeWarning(
                    f"{self.subject(step)} shares {q[step]} node(s) but no facet with the "
                    "parts before it: a hinge", (self.labels[step],), int(q[step]), step)))
        if failures:
            raise min(failures, key=lambda f: (f[0], f[1]))[2]
        mesh = self.assemble(numbers, new, facets, glued_to, name)
        if tick:
            tick(k - 2 * (k // 3))
        steps, total = [], 0
        for step, part in enumerate(self.parts):
            added = part.n - int(q[step])
            total += added
            steps.append(CompositionStep(self.labels[step], part.m, part.n, int(q[step]), added,
                                         total, int(self.cell_offset[step + 1])))
        return mesh, steps

    def union_label(self, step: int) -> str:
        """How :func:`stitch` names the union of the parts before `step`."""
        return _part_label(self.parts[0], "first part") if step == 1 else "first part"

    def eps_failure(self, step, order, message) -> tuple:
        error = ParameterError(message, field="eps", value=float(self.eps[step]))
        return (step, order, self.failure(step, f"{self.subject(step)}: {error}", (), error))

    def number(self):
        """Every node's number in the result, which nodes are new, and the first eps failure.

        Returns ``numbers`` (N,) and ``new`` (N,) bool over the stacked nodes, and
        a _StepFailure or None.
        """
        k, part = self.k, self.bnode_part
        total = len(self.points)
        new = np.ones(total, dtype=bool)
        bpoints = self.points[self.bnodes]
        if k == 1:
            return np.arange(total), new, None
        largest = float(self.eps[1:].max())
        pairs = geometry.close_pairs(bpoints, largest, ordered=False)
        low, high = pairs[:, 0], pairs[:, 1]  # low < high: low's part comes first
        step = np.maximum(part[high], 1)
        if (self.eps[1:] < largest).any():  # the pairs are within the largest eps only
            distance = np.abs(bpoints[low] - bpoints[high]).max(axis=1)
            kept = distance < self.eps[step]
            low, high, step = low[kept], high[kept], step[kept]
        failures = []
        same = part[low] == part[high]
        if same.any():
            order = np.lexsort((low[same], step[same]))
            i = np.flatnonzero(same)[order[0]]
            s, owner = int(step[i]), int(part[low[i]])
            label = self.labels_of(owner, s)
            a, b = self.bnodes[[low[i], high[i]]] - self.node_offset[owner]
            failures.append(self.eps_failure(
                s, 0 if owner < s else 1,
                f"{self.eps[s]:g} would merge nodes {a} and {b} of the same part {label} "
                f"(they are {np.abs(bpoints[low[i]] - bpoints[high[i]]).max():g} apart); "
                "choose a smaller eps"))
        low, high = low[~same], high[~same]
        first = np.arange(len(self.bnodes))
        np.minimum.at(first, high, low)
        while True:
            further = first[first]
            if np.array_equal(further, first):
                break
            first = further
        joined = np.flatnonzero(first != np.arange(len(first)))
        new[self.bnodes[joined]] = False
        numbers = np.empty(total, dtype=np.intp)
        numbers[new] = np.arange(int(new.sum()))
        numbers[self.bnodes[joined]] = numbers[self.bnodes[first[joined]]]
        # a node of the union within eps of two nodes of the part being added
        union_number = numbers[self.bnodes[joined]]
        keys = part[joined] * (total + 1) + union_number
        order = np.argsort(keys, kind="stable")
        twice = np.flatnonzero(keys[order][1:] == keys[order][:-1])
        if len(twice):
            steps_twice = part[joined[order[twice]]]
            j = twice[np.argmin(steps_twice)]
            s = int(part[joined[order[j]]])
            a, b = self.bnodes[joined[order[[j, j + 1]]]] - self.node_offset[s]
            failures.append(self.eps_failure(
                s, 2, f"{self.eps[s]:g} is too large: node {union_number[order[j]]} of "
                f"{self.union_label(s)} is within eps of both nodes {a} and {b} of "
                f"{self.labels_of(s, s)}; choose a smaller eps"))
        # a node of the part being added within eps of two nodes of the union
        differ = np.flatnonzero(numbers[self.bnodes[low]] != numbers[self.bnodes[high]])
        if len(differ):
            i = differ[np.argmin(part[high[differ]])]
            s = int(part[high[i]])
            a, b = sorted((int(numbers[self.bnodes[low[i]]]), int(numbers[self.bnodes[high[i]]])))
            node = self.bnodes[high[i]] - self.node_offset[s]
            failures.append(self.eps_failure(
                s, 3, f"{self.eps[s]:g} is too large: nodes {a} and {b} of "
                f"{self.union_label(s)} are both within eps of node {node} of "
                f"{self.labels_of(s, s)}; choose a smaller eps"))
        # a chain: a node merged with an earlier node eps or more away
        far = np.abs(bpoints[joined] - bpoints[first[joined]]).max(axis=1) >= self.eps[
            part[joined]]
        if far.any():
            i = joined[np.flatnonzero(far)[np.argmin(part[joined[far]])]]
            s = int(part[i])
            failures.append(self.eps_failure(
                s, 3, f"{self.eps[s]:g} is too large: it chains node "
                f"{self.bnodes[i] - self.node_offset[s]} of {self.labels_of(s, s)} to node "
                f"{numbers[self.bnodes[i]]} of {self.union_label(s)} through nodes within eps "
                "of each other; choose a smaller eps"))
        failure = min(failures, key=lambda f: (f[0], f[1]))[2] if failures else None
        return numbers, new, failure

    def labels_of(self, owner: int, step: int) -> str:
        """How :func:`stitch` names part `owner` at `step` (the union's parts unnamed)."""
        if owner == step:
            return _part_label(self.parts[owner], "second part")
        return self.union_label(step)

    def glue(self, numbers):
        """The facets in the result's numbers and each one's glued partner (or -1).

        Records the overlaps found (facets that coincide facing the same way, or
        three facets with the same nodes) in ``self.glue_failures``.
        """
        glued_to = np.full(len(self.facets), -1, dtype=np.intp)
        self.glue_failures = []
        if self.frame:
            return None, glued_to
        corners = self.info.facet_corners
        facets = numbers[self.facets]
        keys = facet_keys(facets[:, :corners], int(numbers.max()) + 1)
        order = np.argsort(keys, kind="stable")
        ordered = keys[order]
        same = ordered[1:] == ordered[:-1]
        first, second = order[:-1][same], order[1:][same]
        glued_to[first] = second
        glued_to[second] = first
        bad = ~_opposite(facets[first, :corners], facets[second, :corners])
        triple = np.flatnonzero(same[1:] & same[:-1])  # three facets with the same nodes
        if bad.any() or len(triple):
            steps = np.concatenate([self.facet_part[second[bad]],
                                    self.facet_part[order[triple + 2]]])
            s = int(steps.min())
            chosen = bad & (self.facet_part[second] == s)
            cells = np.unique(self.owners[np.concatenate([first[chosen], second[chosen]])])
            third = order[triple + 2][self.facet_part[order[triple + 2]] == s]
            cells = np.unique(np.concatenate([cells, self.owners[third]]))
            if chosen.any():
                message = (f"{int(chosen.sum())} boundary facet(s) of one part coincide with "
                           "facets of the other that face the same way: the parts overlap (lie "
                           "on the same side of their shared surface) instead of meeting at it")
            else:
                message = (f"{len(third)} boundary facet(s) of it coincide with facets that two "
                           "cells of the parts before it already share: the parts overlap")
            error = OverlappingPartsError(message, cells)
            self.glue_failures.append((s, 4, self.overlap_failure(s, error)))
        return facets, glued_to

    def part_of_cells(self, cells) -> np.ndarray:
        return np.searchsorted(self.cell_offset, cells, side="right") - 1

    def overlap_failure(self, step, error) -> _StepFailure:
        touched = tuple(int(i) for i in np.unique(self.part_of_cells(error.cells)) if i < step)
        names = ", ".join(repr(self.labels[i]) for i in touched)
        return self.failure(step, f"{self.subject(step)} overlaps {names}: {error}", touched,
                            error)

    def check_touching(self, numbers, new, glued_to) -> list:
        """The non-conforming interfaces of every step.

        The test of :func:`~stitchmesh.conformity.overlapping_facets`, on all steps at once.

        A facet pair of two parts is checked at the step of the later part when
        neither is glued by then, with the search boxes of that step; the pairs
        come from one search for facing facets within each facet's own reach.
        """
        k, info, part = self.k, self.info, self.facet_part
        partner_part = np.where(glued_to >= 0, part[np.maximum(glued_to, 0)], k)
        active = np.flatnonzero(partner_part > part)  # not glued to an earlier part
        if len(active) < 2:
            return []
        centroids, normals, radii, lengths = geometry.facet_shape(self.points,
                                                          self.facets[active, :info.facet_corners])
        # the touching test's reach: its limit is at most CURVED_TOUCH_RELATIVE of the
        # longest side (the size, TOUCH_RELATIVE of the finest length, is smaller)
        reach = radii + CURVED_TOUCH_RELATIVE * lengths
        pairs = geometry.facing_pairs(centroids, normals, reach, float(self.eps[1:].max()))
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
        facet_data = facet_geometry(self.points, self.cells, info, self.facets[involved],
                                   self.owners[involved])
        position = np.empty(len(self.facets), dtype=np.intp)
        position[involved] = np.arange(len(involved))
        near_union, near_added = self.near(union, step), self.near(added, step)
        forward = near_added.all(axis=1) & near_union.any(axis=1)  # the added part's facets
        backward = near_union.all(axis=1) & near_added.any(axis=1)  # the union's facets
        mine = np.concatenate([added[forward], union[backward]])
        theirs = np.concatenate([union[forward], added[backward]])
        steps = np.concatenate([step[forward], step[backward]])
        corners = info.facet_corners
        joined = (numbers[self.facets[mine, :corners]][:, :, None]
                  == numbers[self.facets[theirs, :corners]][:, None, :]).any(axis=(1, 2))
        on = touching(take_geometry(facet_data, position[mine]),
                       take_geometry(facet_data, position[theirs]), joined, self.eps[steps])
        if not on.any():
            return []
        s = int(steps[on].min())
        here = on & (steps == s)
        forward_rows = here.copy()
        forward_rows[np.count_nonzero(forward):] = False
        backward_rows = here & ~forward_rows
        return [(s, 1, self.mismatch_failure(s, numbers, new, glued_to, partner_part,
                                             mine, theirs, forward_rows, backward_rows))]

    def near(self, facets, steps) -> np.ndarray:
        """Which nodes of each facet lie in the search box of its step: (p, nf) bool."""
        coordinates = self.points[self.facets[facets]]  # (p, nf, dim)
        lower = self.near_lower[steps][:, None, :]
        upper = self.near_upper[steps][:, None, :]
        return ((coordinates >= lower) & (coordinates <= upper)).all(axis=2)

    def mismatch_failure(self, s, numbers, new, glued_to, partner_part, mine, theirs,
                         forward, backward) -> _StepFailure:
        """The NonConformingInterfaceError of step `s`, as :func:`find_coincident_nodes`
        words it, wrapped for :func:`compose`."""
        first, last = self.node_offset[s], self.node_offset[s + 1]
        # the union's boundary nodes at step s, and the added part's
        on_union = (self.facet_part < s) & (partner_part >= s)
        union_nodes = np.unique(self.facets[on_union])
        part_nodes = self.bnodes[self.bnode_part == s]
        gaps = []
        # forward: nodes of the added part without partner, against the union's nodes
        nodes = sorted_unique(self.facets[mine[forward]])
        nodes = nodes[new[nodes]]
        hits_b = len(nodes)
        if hits_b:
            distance, _ = cKDTree(self.points[union_nodes]).query(self.points[nodes])
            gaps.append(float(distance.max()))
        # backward: nodes of the union without partner in the added part
        nodes = sorted_unique(self.facets[mine[backward]])
        _, unique = np.unique(numbers[nodes], return_index=True)
        nodes = nodes[unique]
        nodes = nodes[~np.isin(numbers[nodes], numbers[first:last])]
        hits_a = len(nodes)
        if hits_a:
            distance, _ = cKDTree(self.points[part_nodes]).query(self.points[nodes])
            gaps.append(float(distance.max()))
        cells_a = sorted_unique(self.owners[theirs[forward]])
        cells_b = sorted_unique(self.owners[theirs[backward]]) - self.cell_offset[s]
        unmatched = hits_a + hits_b
        gap = max(gaps, default=0.0)
        eps = float(self.eps[s])
        if unmatched:
            what = (f"{unmatched} boundary node(s) lie on the other part's boundary but have "
                    f"no partner within eps={eps:g}; the largest gap to the nearest node of "
                    f"the other part is {gap:g}")
        else:
            what = ("boundary facets lie against the other part's with partnered corners "
                    "that make no facet of the other part")
        error = NonConformingInterfaceError(
            f"parts {self.union_label(s)} and {self.labels_of(s, s)} do not conform: {what}. "
            "Use the same divisions on shared faces (or a larger eps if the gap is round-off).",
            unmatched, gap, cells_a, cells_b, eps)
        touched = tuple(int(i) for i in np.unique(self.part_of_cells(cells_a)))
        names = ", ".join(repr(self.labels[i]) for i in touched) or "the parts before it"
        return self.failure(s, f"{self.subject(s)} {describe_mismatch(names, error)}",
                            touched, error)

    def check_inside(self, numbers, new) -> list:
        """Boundary nodes of one part without partner in another, deep inside it.

        Each boundary node is tested against the parts whose boxes hold it
        (shrunk by a tenth of its part's shortest boundary edge), at the step of
        the later of its first part and that part, by ray parity against that
        part's boundary and the depth of
        :func:`~stitchmesh.conformity.check_not_inside`.
        """
        k, info = self.k, self.info
        if k == 1:
            return []
        # Nodes with a partner lie on another part's boundary: their parts meet there
        # (a part that covers them is found through its own nodes or its facets).
        number_count = np.bincount(numbers[self.bnodes])
        lonely = np.flatnonzero(number_count[numbers[self.bnodes]] == 1)
        shrink = TOUCH_RELATIVE * float(self.shortest.min())
        node, owner = geometry.boxes_holding(self.points[self.bnodes[lonely]], self.lower + shrink,
                                     self.upper - shrink)
        if len(node) == 0:
            return []
        node = lonely[node]
        bnode_part = self.bnode_part
        x = self.points[self.bnodes[node]]
        delta = TOUCH_RELATIVE * self.shortest[bnode_part[node]][:, None]
        kept = ((x > self.lower[owner] + delta) & (x < self.upper[owner] - delta)).all(axis=1)
        kept &= bnode_part[node] != owner
        node, owner = node[kept], owner[kept]
        if len(node) == 0:
            return []
        # one test per node of the result and part; none where the node is one of its own
        number = numbers[self.bnodes[node]]
        members = np.unique(numbers[self.bnodes] * k + bnode_part)
        kept = ~member(number * k + owner, members)
        pair = np.unique((number * k + owner)[kept])
        if len(pair) == 0:
            return []
        number, owner = pair // k, pair % k
        first = self.bnodes[new[self.bnodes]]  # the first stacked node of each number
        by_number = np.empty(int(numbers.max()) + 1, dtype=np.intp)
        by_number[numbers[first]] = first
        stacked = by_number[number]
        node_part = np.searchsorted(self.node_offset, stacked, side="right") - 1
        failures = []
        segments = info.facet_segments
        corners = info.facet_corners
        for b in np.unique(owner):
            rows = np.flatnonzero(owner == b)
            facets = self.facets[self.facet_offset[b]:self.facet_offset[b + 1]]
            facet_corners = self.points[facets[:, :corners]]
            points = self.points[stacked[rows]]
            odd = np.flatnonzero(geometry.ray_crossings(points, facet_corners) % 2 == 1)
            if len(odd) == 0:
                continue
            rows = rows[odd]
            # each tested node's shortest boundary edge in its own part
            size = np.empty(len(rows))
            for i, row in enumerate(rows):
                p = node_part[row]
                own = self.facets[self.facet_offset[p]:self.facet_offset[p + 1]]
                ends = own[:, segments]  # (f, s, 2)
                at = (ends == stacked[row]).any(axis=2)
                lengths = np.linalg.norm(self.points[ends[..., 1]] - self.points[ends[..., 0]],
                                         axis=-1)
                size[i] = lengths[at].min()
            depth, nearest = geometry.distance_to_facets(points[odd], facet_corners)
            deep = depth > TOUCH_RELATIVE * size
            for row, d, facet in zip(rows[deep], depth[deep], nearest[deep], strict=True):
                p = int(node_part[row])
                failures.append((max(p, int(b)), 2 if p > b else 3, row, float(d),
                                 int(self.owners[self.facet_offset[b] + facet])))
        if not failures:
            return []
        s, order = min((f[0], f[1]) for f in failures)
        chosen = [f for f in failures if (f[0], f[1]) == (s, order)]
        _, _, row, depth, other_cell = min(chosen, key=lambda f: (f[2]))
        p = int(node_part[row])
        own_facets = self.facets[self.facet_offset[p]:self.facet_offset[p + 1]]
        own_cell = int(self.owners[self.facet_offset[p]
                                   + np.flatnonzero((own_facets == stacked[row]).any(axis=1))[0]])
        union_label, part_label = self.union_label(s), self.labels_of(s, s)
        if order == 2:  # a node of the added part inside the union
            shown, inner, outer = stacked[row] - self.node_offset[s], part_label, union_label
            cells = [other_cell, own_cell]
        else:
            shown, inner, outer = number[row], union_label, part_label
            cells = [own_cell, other_cell]
        error = OverlappingPartsError(
            f"parts {union_label} and {part_label} overlap: {len(chosen)} boundary node(s) of "
            f"{inner} lie inside {outer} (node {shown} at "
            f"{np.round(self.points[stacked[row]], 6).tolist()}, {depth:g} deep); place "
            "the parts so that they only share boundaries", np.array(cells))
        return [(s, order, self.overlap_failure(s, error))]

    def assemble(self, numbers, new, facets, glued_to, name: str = "") -> Mesh:
        """The composed mesh: new nodes in order, cells renumbered, sets merged."""
        points = self.points[new]
        cells = numbers[self.cells]
        boundary = None
        if not self.frame:
            unglued = glued_to < 0
            boundary = Boundary.of(np.ascontiguousarray(facets[unglued]), self.owners[unglued],
                                   len(points))
        node_sets, cell_sets, facet_sets = _merge_named_sets(
            self.parts, numbers, self.node_offset, self.cell_offset, cells, boundary)
        return Mesh._trusted(points, cells, self.parts[0].cell_type, node_sets, cell_sets, name,
                             boundary, facet_sets)


def _merge_named_sets(parts, numbers, node_offsets, cell_offsets, cells=None, boundary=None):
    """The named node, cell and facet sets of stitched parts, in the numbers of the result.

    Parameters
    ----------
    parts : sequence of Mesh
    numbers : (sum n_i,) int ndarray
        The result's number of every node of the parts, part after part (part
        i's node j is ``numbers[node_offsets[i] + j]``).
    node_offsets : sequence of int
        Where each part's nodes start in `numbers`.
    cell_offsets : sequence of int
        Where each part's cells start in the result.
    cells : (m, nu) int ndarray, optional
        The result's cells, and
    boundary : Boundary, optional
        its boundary record: needed to merge facet sets (without them, facet
        sets are left out).

    Returns
    -------
    node_sets, cell_sets, facet_sets : dict of str to int ndarray
        Sets of the same name joined (sorted, without repeats); a set of one
        part only keeps its order. A facet set keeps only the facets still on
        the boundary (glued facets are inside the body now), and its node set
        of the same name loses the nodes of the glued facets that no kept
        facet of the set holds. A facet set none of whose facets is left (it
        lay wholly on the interface) is no longer a facet set; its node set is
        kept as it was: an explicit interface set (its nodes are inside the
        body now).
    """
    node_offsets = np.asarray(node_offsets, dtype=np.intp)
    cell_offsets = np.asarray(cell_offsets, dtype=np.intp)

    def gathered(kind):
        """Each name's sets over the parts: (part indices, arrays), in part order."""
        members: dict[str, tuple[list, list]] = {}
        for i, part in enumerate(parts):
            for key, value in getattr(part, kind).items():
                owners, values = members.setdefault(key, ([], []))
                owners.append(i)
                values.append(value)
        return members

    def stacked(owners, values, offsets):
        """The sets of one name concatenated, each shifted by its part's offset."""
        if len(values) == 1:
            every, shift = values[0], offsets[owners[0]]
            if every.ndim == 2:
                return every + np.array([shift, 0])
            return every + shift
        every = np.concatenate(values)
        counts = np.fromiter(map(len, values), dtype=np.intp, count=len(values))
        shift = np.repeat(offsets[owners], counts)
        if every.ndim == 2:
            every = every.astype(np.intp)  # a new array
            every[:, 0] += shift
            return every
        return every.astype(np.intp, copy=False) + shift

    node_sets, cell_sets = {}, {}
    for key, (owners, values) in gathered("node_sets").items():
        every = numbers[stacked(owners, values, node_offsets)]
        node_sets[key] = every if len(values) == 1 else sorted_unique(every)
    for key, (owners, values) in gathered("cell_sets").items():
        every = stacked(owners, values, cell_offsets)
        cell_sets[key] = every if len(values) == 1 else sorted_unique(every)
    facet_sets: dict[str, np.ndarray] = {}
    if cells is None or boundary is None or not any(p.facet_sets for p in parts):
        return node_sets, cell_sets, facet_sets
    rows = {key: stacked(owners, values, cell_offsets)
            for key, (owners, values) in gathered("facet_sets").items()}
    cell_type = parts[0].cell_type
    corners = cell_type_info(cell_type).facet_corners
    n = int(cells.max()) + 1 if cells.size else 0
    outside = np.sort(facet_keys(boundary.facets[:, :corners], n))
    for key, every in rows.items():
        nodes = facet_nodes(cells, cell_type, every)
        wanted = facet_keys(nodes[:, :corners], n)
        at = np.minimum(np.searchsorted(outside, wanted), max(len(outside) - 1, 0))
        kept = outside[at] == wanted if len(outside) else np.zeros(len(wanted), dtype=bool)
        if every.size and not kept.any():  # wholly on the interface: an interface set
            continue
        facet_sets[key] = every[kept]
        if not kept.all() and key in node_sets:
            # the nodes only glued facets of the set have leave it (a mask: O(n))
            glued = np.zeros(n, dtype=bool)
            glued[nodes[~kept].ravel()] = True
            glued[nodes[kept].ravel()] = False
            members = node_sets[key]
            node_sets[key] = sorted_unique(members[~glued[members]])
    return node_sets, cell_sets, facet_sets
