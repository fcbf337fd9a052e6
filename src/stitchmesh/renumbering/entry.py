"""The entry points of the renumbering (sections 3.4 and 3.5 of the paper).

:func:`renumber` numbers a mesh, :func:`renumber_pattern` a sparsity pattern with no
elements (graph mode), both by the frontal search of :mod:`.search` from every
candidate initial front (:mod:`.fronts`); the numbering with the smallest half
bandwidth ``l = (max_i h_i + 1) * V`` (V degrees of freedom per node) is kept.

Two methods are offered:

``"paper"``
    The paper's procedure as written: from every candidate front, each new front's nodes
    numbered in the order they are found; ties in bandwidth go to the smaller profile.
``"frontal"`` (default)
    A superset of the paper's candidates, so never wider than it. On a mesh: every front
    in three orders (the paper's, Cuthill-McKee's, and by the nearest numbered neighbour
    in space, which gives plane-by-plane numbering on structured blocks), with surface
    fronts ordered line by line from their own edges; start nodes at both ends of scipy's
    reverse Cuthill-McKee numbering, and that numbering itself, so never wider than RCM;
    the winner improved by midpoint sweeps, and by numberings of combined level structures
    from the fronts of the finalists (:mod:`.combined`), reversed when that lowers the
    profile; and
    the input numbering kept when it is better still. A component of more than
    :data:`~.options.LARGE_COMPONENT` nodes is screened instead: each front (and the two
    ends of RCM) numbered once by scipy's compiled breadth-first search, RCM among them,
    so never wider than RCM there (a front that a symmetry of the mesh maps onto one
    numbered before is not numbered again), and the paper's element walk from each front
    whose widest breadth-first level is narrower than the best, so never wider than the
    paper's method either. On a
    pattern: Cuthill-McKee order from 64 start nodes per component, midpoint sweeps of
    the 16 best, and combined level structures from their start nodes.

Disconnected meshes and patterns are numbered one connected component after the other
(in the order of their smallest node), each with the best of the fronts that touch it.
The metrics (:func:`~stitchmesh.metrics.bandwidth`, ``half_bandwidth``, ``profile``)
live in :mod:`.metrics`; the tuning of the search is one :class:`~.options.RenumberOptions`.
Measured figures: ``benchmarks/renumber.py`` and the
README.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..arrays import split_at
from ..errors import ParameterError
from ..mesh import Mesh, mesh_argument, remap_facet_sets
from ..topology import node_adjacency, node_graphs, stable_argsort
from ._levels import inverse_permutation
from .fronts import Front, candidate_fronts, pattern_fronts
from .metrics import (
    as_pattern,
    cell_extremes,
    cells_bandwidth_profile,
    check_dofs_per_node,
    pattern_bandwidth_profile,
)
from .options import METHODS, PATTERN_MAX_FRONTS, RenumberOptions, resolve_options
from .search import number_components

__all__ = [
    "METHODS",
    "PatternRenumberResult",
    "RenumberOptions",
    "RenumberResult",
    "renumber",
    "renumber_pattern",
]


# -- results -----------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class _Statistics:
    new_of_old: np.ndarray
    old_of_new: np.ndarray
    front: Front
    fronts: tuple[Front, ...]
    candidates: tuple[dict, ...]
    dofs_per_node: int
    bandwidth_before: int
    bandwidth_after: int
    half_bandwidth_before: int
    half_bandwidth_after: int
    profile_before: int
    profile_after: int
    method: str
    seconds: float

    def to_dict(self) -> dict:
        """The statistics as plain Python values (what ``--json`` prints)."""
        return {
            "method": self.method,
            "n": len(self.new_of_old),
            "dofs_per_node": self.dofs_per_node,
            "bandwidth_before": self.bandwidth_before,
            "bandwidth_after": self.bandwidth_after,
            "half_bandwidth_before": self.half_bandwidth_before,
            "half_bandwidth_after": self.half_bandwidth_after,
            "profile_before": self.profile_before,
            "profile_after": self.profile_after,
            "front": _front_dict(self.front),
            "fronts": [_front_dict(f) for f in self.fronts],
            "candidates": [dict(row) for row in self.candidates],
            "seconds": self.seconds,
        }


def _front_dict(front: Front) -> dict:
    return {"name": front.name, "kind": front.kind, "size": front.size}


@dataclass(frozen=True, eq=False)
class RenumberResult(_Statistics):
    """The outcome of :func:`renumber`.

    Attributes
    ----------
    mesh : Mesh
        The renumbered mesh: ``mesh.points == old.points[old_of_new]``,
        ``mesh.cells == new_of_old[old.cells[cell_old_of_new]]``, node and cell
        sets mapped the same way.
    new_of_old : (n,) int ndarray
        ``new_of_old[i]`` is the new number of old node ``i``.
    old_of_new : (n,) int ndarray
        The inverse: ``old_of_new[k]`` is the old number of new node ``k``.
    cell_new_of_old, cell_old_of_new : (m,) int ndarray
        The same for the cells, which are sorted by their smallest new node
        number (then their largest, then their old number).
    front : Front
        The winning initial front (for several components: the one of the
        component that sets the bandwidth).
    fronts : tuple of Front
        The winning front of each connected component, in numbering order.
    candidates : tuple of dict
        One row per candidate front and component: ``component``, ``front``
        (name), ``kind``, ``size``, ``l``, ``bandwidth``, ``profile``,
        ``abandoned``, ``reversed``, ``refined_bandwidth``, ``refined_profile``,
        ``winner``. For an abandoned candidate ``bandwidth`` and ``l`` are the
        lower bounds it was dropped at (its running bandwidth, or the width of
        a level of its front's breadth-first search, if larger) and
        ``profile`` is None. A row of order ``"image"`` (a large component's
        front that is the mirror image of one screened before it, see
        :mod:`.symmetry`) has that front's name as ``image_of``, and its
        numbering's bandwidth and profile (or, when that front was dropped on the
        width of its first front, the same bound, abandoned).
    dofs_per_node : int
        ``V`` of the half bandwidth.
    bandwidth_before, bandwidth_after : int
        ``max_i h_i`` before and after.
    half_bandwidth_before, half_bandwidth_after : int
        The paper's ``l`` (equation 15) before and after.
    profile_before, profile_after : int
        See :func:`profile`.
    method : str
    seconds : float
        Wall time of the whole call.
    kept_original : bool
        True when the given numbering was already better (smaller bandwidth,
        then profile) than every candidate's, so the frontal method kept it:
        the permutations are then the identity and `mesh` is the input.
    """

    mesh: Mesh | None = None
    cell_new_of_old: np.ndarray | None = None
    cell_old_of_new: np.ndarray | None = None
    kept_original: bool = False

    def to_dict(self) -> dict:
        """The statistics as plain Python values (what ``--json`` prints)."""
        return {**super().to_dict(), "m": int(self.mesh.m), "mode": "mesh",
                "kept_original": self.kept_original}


@dataclass(frozen=True, eq=False)
class PatternRenumberResult(_Statistics):
    """The outcome of :func:`renumber_pattern`.

    Attributes
    ----------
    pattern : (n, n) scipy.sparse.csr_matrix of int8
        The renumbered symmetric pattern (both triangles, no diagonal):
        ``pattern[new_of_old[i], new_of_old[j]]`` is entry ``(i, j)`` of the
        input.
    new_of_old, old_of_new, front, fronts, candidates, dofs_per_node,
    bandwidth_before, bandwidth_after, half_bandwidth_before,
    half_bandwidth_after, profile_before, profile_after, method, seconds
        As in :class:`RenumberResult`; bandwidths are ``max |i - j|`` over the
        entries, ``dofs_per_node`` defaults to 1.
    """

    pattern: sp.csr_matrix | None = None

    def permuted(self, matrix) -> sp.csr_matrix:
        """`matrix` (the input, with its values) with rows and columns renumbered."""
        matrix = sp.csr_matrix(matrix)
        return matrix[self.old_of_new][:, self.old_of_new].tocsr()

    def to_dict(self) -> dict:
        """The statistics as plain Python values (what ``--json`` prints)."""
        return {**super().to_dict(), "mode": "pattern"}


def _mapped_sets(sets: Mapping[str, np.ndarray], new_of_old: np.ndarray) -> dict[str, np.ndarray]:
    """Named sets of node (or cell) numbers after a renumbering, each sorted.

    All the sets are mapped and sorted in one step: a (sets, size) CSR table of the new
    numbers, transposed twice by scipy (two counting sorts, linear in the members: each
    set's numbers come out increasing), and each set is a read-only slice of the result,
    so the cost follows the members, not the number of sets.

    Parameters
    ----------
    sets : mapping of str to (k,) int ndarray
        Sorted sets without repeats.
    new_of_old : (size,) int ndarray
        A permutation: ``new_of_old[i]`` is the new number of ``i``.

    Returns
    -------
    dict of str to (k,) intp ndarray
    """
    if not sets:
        return {}
    names = list(sets)
    offsets = np.zeros(len(names) + 1, dtype=np.int64)
    np.cumsum(np.fromiter((len(sets[name]) for name in names), dtype=np.int64,
                          count=len(names)), out=offsets[1:])
    size = max(len(new_of_old), 1)
    itype = np.int32 if max(size, int(offsets[-1])) < 2**31 else np.int64
    numbers = np.take(new_of_old, np.concatenate([sets[name] for name in names]))
    table = sp.csr_matrix((np.ones(len(numbers), dtype=np.int8), numbers.astype(itype),
                           offsets.astype(itype)), shape=(len(names), size))
    members = table.tocsc().tocsr().indices.astype(np.intp)
    members.setflags(write=False)
    return dict(zip(names, split_at(members, offsets[1:-1]), strict=True))


# -- public entry points -----------------------------------------------------------------
def _check_fronts(fronts, n: int) -> list[Front]:
    if isinstance(fronts, Mapping):
        fronts = [Front(f"set {name!r}", "node_set", np.asarray(nodes))
                  for name, nodes in sorted(fronts.items())]
    elif isinstance(fronts, Front):
        fronts = [fronts]
    fronts = list(fronts)
    if not fronts:
        raise ParameterError("fronts: expected at least one Front, got an empty sequence")
    for front in fronts:
        if not isinstance(front, Front):
            raise ParameterError(f"fronts: expected Front objects, got {type(front).__name__}")
        if front.nodes[0] < 0 or front.nodes[-1] >= n:
            raise ParameterError(
                f"fronts: front {front.name!r} has nodes outside [0, {n}): "
                f"{int(front.nodes[0])} .. {int(front.nodes[-1])}"
            )
    return fronts


def renumber(mesh: Mesh, *, method: str = "frontal", dofs_per_node: int | None = None,
             fronts=None, options: RenumberOptions | None = None) -> RenumberResult:
    """Renumber the nodes and cells of a mesh to minimize its half bandwidth.

    Parameters
    ----------
    mesh : Mesh
    method : {"frontal", "paper"}
        See the module docstring.
    dofs_per_node : int, optional
        ``V`` of the half bandwidth ``l = (max_i h_i + 1) * V``; default the
        space dimension ``mesh.dim``. It scales ``l`` and does not change the
        numbering.
    fronts : sequence of Front, or mapping of str to (k,) int array_like, optional
        The candidate initial fronts; default every vertex, boundary edge,
        side surface and named node set
        (:func:`~.fronts.candidate_fronts`). A mapping names node sets.
    options : RenumberOptions, optional
        Tuning of the search, for measurements (the orders of the nodes of each
        new front, reversal, the peripheral starts and RCM candidate, midpoint
        sweeps, finalists, ordered initial fronts); default the method's own.

    Returns
    -------
    RenumberResult

    Raises
    ------
    ParameterError
        On an unknown method, a bad `dofs_per_node` or `options`, or a front
        with node numbers out of range.
    """
    began = time.perf_counter()
    mesh_argument(mesh, "mesh")
    dofs = check_dofs_per_node(dofs_per_node, mesh.dim)
    options = resolve_options(method, False, options)
    fronts = candidate_fronts(mesh) if fronts is None else _check_fronts(fronts, mesh.n)
    cells = mesh.cells if "found" in options.orders else None
    graph, positions = node_graphs(mesh) if cells is not None else (node_adjacency(mesh), None)
    # The search scores the numbering it returns: its bandwidth and profile are those
    # of the renumbered mesh (tests recompute them from the output).
    old_of_new, winners, rows, critical, band_after, prof_after = number_components(
        graph, fronts, options, cells, mesh.points, positions)
    del graph, positions
    new_of_old = inverse_permutation(old_of_new)
    new_cells = np.take(new_of_old, mesh.cells)
    low, high = cell_extremes(new_cells)
    # By the smallest new node, then the largest, then the old number (one stable sort).
    cell_old_of_new = stable_argsort(low.astype(np.int64) * max(mesh.n, 1) + high,
                                     max(mesh.n, 1) ** 2)
    cell_new_of_old = inverse_permutation(cell_old_of_new)
    renumbered = Mesh.from_trusted(
        np.take(mesh.points, old_of_new, axis=0), np.take(new_cells, cell_old_of_new, axis=0),
        mesh.cell_type,
        _mapped_sets(mesh.node_sets, new_of_old), _mapped_sets(mesh.cell_sets, cell_new_of_old),
        mesh.name, facet_sets=remap_facet_sets(mesh.facet_sets, cell_new_of_old, sort=True),
        frozen_sets=True)
    band_before, prof_before = cells_bandwidth_profile(mesh.cells, mesh.n)
    kept_original = method == "frontal" and (band_before, prof_before) < (band_after, prof_after)
    if kept_original:  # never make a numbering worse
        old_of_new = new_of_old = np.arange(mesh.n)
        cell_old_of_new = cell_new_of_old = np.arange(mesh.m)
        renumbered, band_after, prof_after = mesh, band_before, prof_before
    for row in rows:
        row["l"] = (row["bandwidth"] + 1) * dofs
    return RenumberResult(
        kept_original=kept_original,
        new_of_old=new_of_old, old_of_new=old_of_new, front=critical, fronts=winners,
        candidates=tuple(rows), dofs_per_node=dofs, bandwidth_before=band_before,
        bandwidth_after=band_after, half_bandwidth_before=(band_before + 1) * dofs,
        half_bandwidth_after=(band_after + 1) * dofs, profile_before=prof_before,
        profile_after=prof_after, method=method, seconds=time.perf_counter() - began,
        mesh=renumbered, cell_new_of_old=cell_new_of_old, cell_old_of_new=cell_old_of_new)


def renumber_pattern(matrix, *, method: str = "frontal", dofs_per_node: int | None = None,
                     fronts=None, max_fronts: int | None = PATTERN_MAX_FRONTS,
                     options: RenumberOptions | None = None) -> PatternRenumberResult:
    """Renumber the rows and columns of a sparse matrix to minimize its bandwidth (graph mode).

    The same frontal search as :func:`renumber` on the graph of the pattern of
    ``A + A.T`` (there are no elements: "the elements that contain a front
    node" become the front node's neighbours), from pseudo-peripheral and
    low-degree start nodes (:func:`~.fronts.pattern_fronts`).

    Parameters
    ----------
    matrix : (n, n) sparse matrix or array_like
        E.g. a MatrixMarket file read with ``scipy.io.mmread``; only its
        pattern matters.
    method : {"frontal", "paper"}
    dofs_per_node : int, optional
        ``V`` of the half bandwidth; default 1.
    fronts : sequence of Front, or mapping of str to (k,) int array_like, optional
        Initial fronts; default ``pattern_fronts(pattern, max_fronts)``.
    max_fronts : int or None
        Start nodes per component for the default fronts (None: every node of
        the smallest degree, plus the two peripheral ones).
    options : RenumberOptions, optional
        Tuning, as in :func:`renumber`; for the frontal method the defaults are
        ``"cm"``, reversal on, :data:`~.options.REFINE_SWEEPS` sweeps on the
        :data:`~.options.PATTERN_FINALISTS` best finished candidates.

    Returns
    -------
    PatternRenumberResult

    Raises
    ------
    ParameterError
        If the matrix is not square, or on a bad option.
    """
    began = time.perf_counter()
    dofs = check_dofs_per_node(dofs_per_node, 1)
    options = resolve_options(method, True, options)
    graph = as_pattern(matrix)
    n = graph.shape[0]
    if fronts is None:
        fronts = pattern_fronts(graph, max_fronts) if graph.nnz else []
    else:
        fronts = _check_fronts(fronts, n)
    if n and not fronts:  # no edges: any numbering will do
        fronts = [Front("node 0", "low_degree", np.array([0]))]
    old_of_new, winners, rows, critical, *_ = number_components(
        graph, fronts, options, None, None)
    new_of_old = inverse_permutation(old_of_new)
    permuted = graph[old_of_new][:, old_of_new].tocsr()
    permuted.sort_indices()
    band_before, prof_before = pattern_bandwidth_profile(graph)
    band_after, prof_after = pattern_bandwidth_profile(permuted)
    for row in rows:
        row["l"] = (row["bandwidth"] + 1) * dofs
    if critical is None:
        critical = fronts[0]
    return PatternRenumberResult(
        new_of_old=new_of_old, old_of_new=old_of_new, front=critical, fronts=winners,
        candidates=tuple(rows), dofs_per_node=dofs, bandwidth_before=band_before,
        bandwidth_after=band_after, half_bandwidth_before=(band_before + 1) * dofs,
        half_bandwidth_after=(band_after + 1) * dofs, profile_before=prof_before,
        profile_after=prof_after, method=method, seconds=time.perf_counter() - began,
        pattern=permuted)
