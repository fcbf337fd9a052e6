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

:func:`stitch` and :func:`find_coincident_nodes` are the two-part case of the
one stitching engine, :class:`~stitchmesh.composition.Stack` (the search, the
numbering and the checks of :func:`~stitchmesh.compose`, worded for two parts);
:func:`join` applies a given coincidence.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .checks import optional_eps
from .composition import (
    Stack,
    incompatible,
    part_boundary,
    part_label,
    shortest_boundary_edge,
)
from .composition_checks import StepFailure
from .composition_inside import check_cells_inside
from .errors import (
    DisconnectedWarning,
    HingeWarning,
    NonConformingInterfaceError,
    OverlappingPartsError,
    ParameterError,
    ParameterTypeError,
)
from .mesh import Mesh, mesh_argument
from .tolerances import STITCH_EPS_RELATIVE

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


def default_eps(a: Mesh, b: Mesh) -> float:
    """The default coincidence radius for stitching `a` and `b`.

    ``STITCH_EPS_RELATIVE`` (1e-4) times the shortest edge of the boundary
    facets of the two parts: far below any distance between distinct nodes,
    far above the round-off of computed coordinates. For cells with mid nodes
    the edges are measured from node to node (corner to mid node, half an edge).
    """
    shortest = shortest_boundary_edge(a)
    if b is not a:
        shortest = min(shortest, shortest_boundary_edge(b))
    return STITCH_EPS_RELATIVE * shortest


def check_compatible(a: Mesh, b: Mesh) -> None:
    """Refuse parts that cannot be stitched: not meshes, or of other cell types or dimensions."""
    mesh_argument(a, "a")
    mesh_argument(b, "b")
    error = incompatible(a, part_label(a, "the first part"), b)
    if error is not None:
        raise error


def _pair(a: Mesh, b: Mesh, eps: float | None) -> Stack:
    """The engine's stack of two parts, named as stitching names them."""
    return Stack([a, b], [part_label(a, "first part"), part_label(b, "second part")], eps,
                 pairwise=True)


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
    OverlappingPartsError
        If a boundary node of one part without partner lies inside the other.

    Warns
    -----
    DisconnectedWarning
        If the parts share no node.
    HingeWarning
        If they share nodes but no facet (they touch at points or along a line).
    """
    check_compatible(a, b)
    stack = _pair(a, b, optional_eps(eps))
    try:
        numbers, new, *_ = stack.check(glue_checked=False)  # join checks the glued facets
    except StepFailure as failure:
        raise failure.error.cause from None
    stack.warn(2)
    b_nodes = np.flatnonzero(~new[a.n:])
    return Coincidence(numbers[a.n + b_nodes], b_nodes, float(stack.eps[1]))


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
    OverlappingPartsError
        If facets the coincidence glues face the same way, or a facet of `b` whose
        nodes all coincide with nodes of `a` is a facet between two cells of `a`
        (the parts overlap), or the centroid of a cell of one lies inside the other.
    """
    check_compatible(a, b)
    _check_coincidence(a, b, coincidence)
    a_nodes, b_nodes = coincidence.a_nodes, coincidence.b_nodes
    kept = np.ones(b.n, dtype=bool)
    kept[b_nodes] = False
    # Node i of b that is not in B becomes n1 + i - |{j in B : j < i}|: the kept
    # nodes in their order after a's; node j of B becomes its partner in A.
    numbers = np.empty(a.n + b.n, dtype=np.intp)
    numbers[:a.n] = np.arange(a.n)
    numbers[a.n:][kept] = np.arange(a.n, a.n + b.n - len(b_nodes))
    numbers[a.n + b_nodes] = a_nodes
    stack = _pair(a, b, None)
    facets, glued_to, failures = stack.glue(numbers)
    if not failures:
        failures = check_cells_inside(stack)
    if failures:
        raise min(failures, key=lambda f: (f[0], f[1]))[2].error.cause
    if name is None:
        name = "+".join(x for x in (a.name, b.name) if x)
    return stack.assemble(numbers, np.concatenate([np.ones(a.n, dtype=bool), kept]), facets,
                          glued_to, name)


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


def stitch(a: Mesh, b: Mesh, eps: float | None = None) -> Mesh:
    """Stitch part `b` onto part `a` (Theorems 1 and 2).

    The two-part case of :func:`~stitchmesh.compose`, with the errors and
    warnings worded for two parts.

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
    OverlappingPartsError
        If the parts overlap.
    ValueError
        If the parts are incompatible or `eps` would merge nodes of one part.

    Warns
    -----
    DisconnectedWarning
        If the parts share no node.
    HingeWarning
        If they share nodes but no facet (they touch at points or along a line).
    """
    check_compatible(a, b)
    stack = _pair(a, b, optional_eps(eps))
    try:
        mesh, _ = stack.run(None, "+".join(x for x in (a.name, b.name) if x))
    except StepFailure as failure:
        raise failure.error.cause from None
    stack.warn(2)
    return mesh
