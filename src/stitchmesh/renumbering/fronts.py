"""Candidate initial fronts for the frontal renumbering (sections 3.3 and 3.5 of the paper).

The paper runs the frontal numbering once from each initial front and keeps the
one with the smallest half bandwidth; its fronts are the vertices, the boundary
edges and the side surfaces of the shape (see :mod:`stitchmesh.topology`).
"Since for any construction the number of vertices, edges and side surfaces is
limited, the number of searches q is also limited": a box gives 8 + 12 + 6 = 26
fronts whatever its number of elements.

A mesh could still have very many of one kind (a frame with thousands of free
bar ends, a mesh of separate cells), so each kind is capped at
``max_per_kind`` fronts (default :data:`MAX_FRONTS_PER_KIND`) by this rule:

* vertices: farthest-point sampling in space, starting from the vertex
  farthest from the vertices' centroid, so that the kept ones spread over the
  shape;
* edges and surfaces: the ones with the most nodes;
* node sets: the first ones in name order;
* pattern fronts: :func:`pattern_fronts` bounds its own count per component.

Before the cap, fronts of one kind that are translates of each other (the hole of every
copy of a pattern, the same side of every cell of a lattice) are one group; a group of
more fronts than the cap keeps only ``max_translates`` (default :data:`MAX_TRANSLATES`):
the ones farthest apart, starting from the one farthest from the group's centre. A
numbering from a translate in the middle of a body meets wider fronts than one from its
ends, and each front kept costs a search, so the cost follows the shapes, not the number
of copies.

Ties are always broken by the smaller node number (or earlier position), so
the fronts are deterministic. :func:`find_fronts` reports how many of each kind
were found and kept; :func:`candidate_fronts` returns the fronts alone.

For a bare sparsity pattern with no elements (graph mode), there are no
vertices or surfaces; :func:`pattern_fronts` gives pseudo-peripheral nodes
(George and Liu's algorithm) and low-degree nodes instead.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np
import scipy.sparse as sp

from ..arrays import sorted_unique
from ..errors import ParameterError
from ..mesh import Mesh
from ..topology import (
    float_pattern,
    node_adjacency,
    pattern_components,
    shape_hierarchy,
    unit_pattern,
)
from .symmetry import grid_positions, position_keys, set_signatures

__all__ = [
    "FRONT_KINDS",
    "MAX_FRONTS_PER_KIND",
    "MAX_PATTERN_FRONTS",
    "MAX_TRANSLATES",
    "Front",
    "FrontSearch",
    "candidate_fronts",
    "find_fronts",
    "pattern_fronts",
    "pseudo_peripheral_pair",
    "rooted_levels",
]

FRONT_KINDS = ("vertex", "edge", "surface", "node_set", "peripheral", "low_degree")
"""Every kind of front, in the order :func:`find_fronts` lists them by default."""

MESH_KINDS = ("vertex", "edge", "surface", "node_set")
"""The paper's kinds (plus named node sets): the default of :func:`candidate_fronts`."""

MAX_FRONTS_PER_KIND = 32
"""Default cap on the number of fronts of one kind taken from a mesh."""

MAX_PATTERN_FRONTS = 8
"""Default cap on the number of pattern fronts per connected component."""

MAX_TRANSLATES = 2
"""Default number of fronts kept of a group of more translates of one another than the
cap per kind."""

_TRANSLATE_DIGITS = 9
"""Coordinates relative to a front's lowest corner are compared to this many digits of
the mesh's size (two fronts are translates when they agree so)."""


@dataclass(frozen=True)
class Front:
    """One initial front: a set of nodes to number first.

    Attributes
    ----------
    name : str
        E.g. ``"vertex 17"``, ``"edge 3 (12 nodes)"``, ``"surface 2 (121 nodes)"``,
        ``"set 'notch'"``, ``"peripheral 40"``.
    kind : str
        One of :data:`FRONT_KINDS`.
    nodes : (k,) int ndarray
        Sorted node numbers, without repetitions (read-only).
    path : (p,) int ndarray or None
        For an edge, its nodes in order along the line (see
        :func:`stitchmesh.topology.boundary_edges`); None for other kinds.
    """

    name: str
    kind: str
    nodes: np.ndarray
    path: np.ndarray | None = None

    def __post_init__(self):
        if self.kind not in FRONT_KINDS:
            raise ParameterError(f"kind: expected one of {list(FRONT_KINDS)}, got {self.kind!r}")
        nodes = np.asarray(self.nodes)
        if nodes.size == 0 or not np.issubdtype(nodes.dtype, np.integer):
            raise ParameterError(
                f"nodes of front {self.name!r}: expected a non-empty integer array, "
                f"got {nodes.size} values of dtype {nodes.dtype}"
            )
        nodes = sorted_unique(nodes.astype(np.intp, copy=False)).copy()
        nodes.setflags(write=False)
        object.__setattr__(self, "nodes", nodes)
        if self.path is not None:
            path = np.array(self.path, dtype=np.intp).ravel()
            path.setflags(write=False)
            object.__setattr__(self, "path", path)

    @property
    def size(self) -> int:
        """Number of nodes of the front."""
        return len(self.nodes)

    def __eq__(self, other):
        if not isinstance(other, Front):
            return NotImplemented
        return (self.name, self.kind) == (other.name, other.kind) and np.array_equal(
            self.nodes, other.nodes)

    def __hash__(self):
        return hash((self.name, self.kind, self.nodes.tobytes()))

    def __repr__(self) -> str:
        return f"Front({self.name!r}, kind={self.kind!r}, size={self.size})"


@dataclass(frozen=True)
class FrontSearch:
    """The candidate fronts of a mesh and how many of each kind were found.

    Attributes
    ----------
    fronts : tuple of Front
        The candidates, by kind in the requested order, duplicates removed.
    found : mapping of str to int
        How many fronts of each requested kind the mesh has.
    kept : mapping of str to int
        How many of each kind are in `fronts` (after the cap and after
        removing fronts whose node set an earlier front already has).
    cap : int or None
        The cap per kind that was applied (None: no cap).
    dropped : mapping of str to int
        How many of each kind were dropped as duplicates of an earlier front.
    translates : mapping of str to int
        How many of each kind were left out as translates of kept fronts.
    """

    fronts: tuple[Front, ...]
    found: Mapping[str, int] = field(default_factory=dict)
    kept: Mapping[str, int] = field(default_factory=dict)
    cap: int | None = None
    dropped: Mapping[str, int] = field(default_factory=dict)
    translates: Mapping[str, int] = field(default_factory=dict)

    @property
    def duplicates(self) -> int:
        """Number of fronts dropped because an earlier front has the same nodes."""
        return int(sum(self.dropped.values()))

    @property
    def capped(self) -> dict[str, int]:
        """The kinds that had more fronts than the cap (after leaving out translates),
        with the number found."""
        return {kind: count for kind, count in self.found.items()
                if self.cap is not None and count - self.translates.get(kind, 0) > self.cap}

    def summary(self) -> str:
        """One line of counts.

        E.g. ``"26 fronts: 8 vertex, 12 edge, 6 surface, 0 node_set (of 6: 6 duplicates)"``.
        """
        parts = []
        for kind, count in self.found.items():
            kept = self.kept.get(kind, 0)
            notes = []
            if kind in self.capped:
                notes.append(f"capped at {self.cap}")
            dropped = self.dropped.get(kind, 0)
            if dropped:
                notes.append(f"{dropped} duplicate{'s' if dropped > 1 else ''}")
            moved = self.translates.get(kind, 0)
            if moved:
                notes.append(f"{moved} translate{'s' if moved > 1 else ''}")
            parts.append(f"{kept} {kind}" + (f" (of {count}: {', '.join(notes)})" if notes else ""))
        return f"{len(self.fronts)} fronts: " + ", ".join(parts)


# -- capping rules ---------------------------------------------------------------------
def _farthest_points(points: np.ndarray, count: int) -> np.ndarray:
    """Indices of `count` of `points` ((k, dim) floats) chosen by farthest-point sampling."""
    centroid = points.mean(axis=0)
    chosen = [int(np.argmax(np.linalg.norm(points - centroid, axis=1)))]
    distance = np.linalg.norm(points - points[chosen[0]], axis=1)
    for _ in range(count - 1):
        nxt = int(np.argmax(distance))  # first maximum: the smallest index on ties
        chosen.append(nxt)
        distance = np.minimum(distance, np.linalg.norm(points - points[nxt], axis=1))
    return np.sort(np.array(chosen))


def _largest(groups: list[np.ndarray], count: int) -> list[int]:
    sizes = np.array([len(g) for g in groups])
    return sorted(np.argsort(-sizes, kind="stable")[:count].tolist())


def _translate_representatives(points: np.ndarray, groups: list[np.ndarray],
                                count: int | None, crowd: int | None) -> list[int]:
    """Indices of the `groups` (node arrays) to keep, in index order: `count` of each set
    of more than `crowd` groups that are translates of each other (None: all of them)."""
    if count is None or crowd is None or len(groups) <= crowd:
        return list(range(len(groups)))
    sizes = np.array([len(g) for g in groups])
    # Only groups of a size that more than `crowd` groups have can be such translates.
    busy = np.bincount(sizes)[sizes] > crowd
    crowded, kept = np.flatnonzero(busy), np.flatnonzero(~busy).tolist()
    if len(crowded) == 0:
        return kept
    groups, sizes = [groups[i] for i in crowded.tolist()], sizes[crowded]
    offsets = np.concatenate(([0], np.cumsum(sizes)))[:-1]
    members = np.concatenate(groups)
    owner = np.repeat(np.arange(len(groups)), sizes)
    # Column by column: numpy gathers and reduces a tall (k, dim) array along axis 0 slowly.
    columns = [np.take(column, members) for column in points.T]
    scale = max(float(np.ptp(column)) for column in points.T) or 1.0
    corner = np.column_stack([np.minimum.reduceat(c, offsets) for c in columns])
    centres = np.column_stack([np.add.reduceat(c, offsets) for c in columns]) / sizes[:, None]
    relative = grid_positions(np.column_stack(columns) - np.take(corner, owner, axis=0),
                              scale, _TRANSLATE_DIGITS)
    # A group's signature: its size and two sums of a hash of each node's relative
    # position (the same for translates in any node order; equal signatures of shapes
    # that are not translates are as likely as a 64-bit collision).
    first, second = set_signatures(position_keys(relative), offsets)
    classes: dict[tuple[int, int, int], list[int]] = {}
    for i, signature in enumerate(zip(sizes.tolist(), first.tolist(), second.tolist(),
                                      strict=True)):
        classes.setdefault(signature, []).append(i)
    for members in classes.values():
        if len(members) <= crowd:
            kept += crowded[members].tolist()
        else:
            members = np.array(members)
            kept += crowded[members[_farthest_points(centres[members], count)]].tolist()
    return sorted(kept)


def _check_cap(value, name: str) -> int | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        raise ParameterError(f"{name}: expected a positive integer or None, got {value!r}")
    return int(value)


def _check_kinds(kinds) -> tuple[str, ...]:
    kinds = (kinds,) if isinstance(kinds, str) else tuple(kinds)
    bad = [k for k in kinds if k not in FRONT_KINDS]
    if bad or len(set(kinds)) != len(kinds):
        raise ParameterError(
            f"kinds: expected distinct names from {list(FRONT_KINDS)}, got {list(kinds)}"
        )
    return kinds


def _named_sets(mesh: Mesh, node_sets) -> dict[str, np.ndarray]:
    if node_sets is None:  # the mesh's own: sorted, distinct and in range already
        return {name: mesh.node_sets[name] for name in sorted(mesh.node_sets)
                if len(mesh.node_sets[name])}
    sets = node_sets
    result = {}
    for name in sorted(sets):
        members = sorted_unique(np.asarray(sets[name]))
        if members.size == 0:
            continue
        if not np.issubdtype(members.dtype, np.integer) or members[0] < 0 or (
                members[-1] >= mesh.n):
            raise ParameterError(
                f"node_sets[{name!r}]: expected node numbers in [0, {mesh.n}), got "
                f"{members.size} values from {members[0]!r} to {members[-1]!r}"
            )
        result[name] = members.astype(np.intp)
    return result


# -- mesh fronts -----------------------------------------------------------------------
def find_fronts(mesh: Mesh, node_sets: Mapping[str, np.ndarray] | None = None,
                kinds=MESH_KINDS, max_per_kind: int | None = MAX_FRONTS_PER_KIND,
                feature_angle: float | None = None,
                adjacency: sp.spmatrix | None = None,
                max_translates: int | None = MAX_TRANSLATES) -> FrontSearch:
    """The candidate initial fronts of a mesh, with a count of each kind.

    Parameters
    ----------
    mesh : Mesh
    node_sets : mapping of str to (k,) int array_like, optional
        Named node sets to add as fronts; default the mesh's own node sets.
        Empty sets are skipped.
    kinds : sequence of str
        Which kinds to collect, in this order (see :data:`FRONT_KINDS`);
        ``"peripheral"`` and ``"low_degree"`` come from :func:`pattern_fronts`
        on the node adjacency.
    max_per_kind : int or None
        Cap on the fronts of each kind (rule in the module docstring); None
        keeps them all.
    feature_angle : float, optional
        Degrees, for the edges and surfaces (see :mod:`stitchmesh.topology`).
    adjacency : (n, n) sparse matrix, optional
        The node adjacency, if already computed; only used by the pattern kinds.
    max_translates : int or None
        Edges, surfaces and node sets kept of a group of more than `max_per_kind`
        translates of one another (rule in the module docstring); None keeps them all.

    Returns
    -------
    FrontSearch
        Fronts in the order of `kinds`; within a kind, vertices by node number,
        edges and surfaces in the order of
        :func:`~stitchmesh.topology.boundary_edges` and
        :func:`~stitchmesh.topology.side_surfaces`, sets by name. A front whose
        node set equals an earlier front's is dropped.

    Raises
    ------
    ValueError
        On an unknown kind, a bad cap, or a node set with numbers out of range.
    """
    kinds = _check_kinds(kinds)
    cap = _check_cap(max_per_kind, "max_per_kind")
    translates_cap = _check_cap(max_translates, "max_translates")
    translates: dict[str, int] = {}
    limit = cap if cap is not None else np.iinfo(np.intp).max
    need_shape = any(k in kinds for k in ("vertex", "edge", "surface"))
    shape = shape_hierarchy(mesh, feature_angle) if need_shape else None
    by_kind: dict[str, list[Front]] = {}
    found: dict[str, int] = {}
    for kind in kinds:
        fronts: list[Front] = []
        if kind == "vertex":
            chosen = shape.vertices
            if len(chosen) > limit:
                chosen = chosen[_farthest_points(mesh.points[chosen], limit)]
            fronts = [Front(f"vertex {v}", "vertex", np.array([v])) for v in chosen.tolist()]
            found[kind] = len(shape.vertices)
        elif kind in ("edge", "surface"):
            lines = list(shape.edges if kind == "edge" else shape.surfaces)
            shown = _translate_representatives(mesh.points, lines, translates_cap, cap)
            chosen = [shown[i] for i in _largest([lines[i] for i in shown], limit)]
            if kind == "edge":
                fronts = [Front(f"edge {i} ({len(np.unique(lines[i]))} nodes)", "edge",
                                lines[i], path=lines[i]) for i in chosen]
            else:
                fronts = [Front(f"surface {i} ({len(lines[i])} nodes)", "surface", lines[i])
                          for i in chosen]
            found[kind], translates[kind] = len(lines), len(lines) - len(shown)
        elif kind == "node_set":
            sets = list(_named_sets(mesh, node_sets).items())
            shown = _translate_representatives(mesh.points, [m for _, m in sets],
                                               translates_cap, cap)
            fronts = [Front(f"set {sets[i][0]!r}", "node_set", sets[i][1])
                      for i in shown[:limit]]
            found[kind], translates[kind] = len(sets), len(sets) - len(shown)
        else:
            continue
        by_kind[kind] = fronts
    pattern_kinds = [k for k in kinds if k in ("peripheral", "low_degree")]
    if pattern_kinds:
        graph = node_adjacency(mesh) if adjacency is None else _check_pattern(adjacency)
        if graph.shape[0] != mesh.n:
            raise ParameterError(
                f"adjacency: expected shape ({mesh.n}, {mesh.n}) for this mesh, got {graph.shape}"
            )
        pattern = _pattern_fronts(graph, None if cap is None else max(2, cap))
        for kind in pattern_kinds:
            by_kind[kind] = [f for f in pattern if f.kind == kind][:limit]
            found[kind] = sum(f.kind == kind for f in pattern)
    seen: set[bytes] = set()
    kept: dict[str, int] = {}
    result: list[Front] = []
    dropped: dict[str, int] = {}
    for kind in kinds:
        kept[kind] = dropped[kind] = 0
        for front in by_kind[kind]:
            key = front.nodes.tobytes()
            if key in seen:
                dropped[kind] += 1
                continue
            seen.add(key)
            result.append(front)
            kept[kind] += 1
    found = {kind: found[kind] for kind in kinds}
    translates = {kind: translates.get(kind, 0) for kind in kinds}
    return FrontSearch(tuple(result), MappingProxyType(found), MappingProxyType(kept), cap,
                       MappingProxyType(dropped), MappingProxyType(translates))


def candidate_fronts(mesh: Mesh, node_sets: Mapping[str, np.ndarray] | None = None,
                     kinds=MESH_KINDS, max_per_kind: int | None = MAX_FRONTS_PER_KIND,
                     feature_angle: float | None = None) -> list[Front]:
    """Every vertex, boundary edge, side surface and named node set, as fronts.

    The fronts of :func:`find_fronts` (see it for the parameters), without the
    counts: 4 vertices and 4 edges for a rectangle, 8 vertices, 12 edges and
    6 surfaces for a box (its six named face sets equal the surfaces, so they
    are not repeated).

    Returns
    -------
    list of Front
    """
    return list(find_fronts(mesh, node_sets, kinds, max_per_kind, feature_angle).fronts)


# -- graph mode ------------------------------------------------------------------------
def rooted_levels(graph: sp.csr_matrix, root: int,
                  most: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The rooted level structure of `root`: nodes in breadth-first order and level pointers.

    Level ``l`` is ``order[pointers[l]:pointers[l + 1]]``. A FIFO breadth-first
    order lists the levels one after the other, and the parents' positions do
    not decrease along it, so each level ends where the parents leave the
    previous one. With `most`, only the first `most` levels are delimited (the
    pointers of a structure that has more stop there).

    Parameters
    ----------
    graph : (n, n) scipy.sparse.csr_matrix
        A symmetric pattern.
    root : int
    most : int, optional

    Returns
    -------
    order : (k,) int ndarray
        The nodes of `root`'s component.
    pointers : (levels + 1,) int ndarray
    """
    # The pattern is symmetric: following out-edges is the undirected traversal, and
    # spares scipy a transposition.
    from scipy.sparse.csgraph import breadth_first_order  # (on first use: see topology)

    order, parents = breadth_first_order(float_pattern(graph), root, directed=True,
                                         return_predecessors=True)
    position = np.empty(graph.shape[0], dtype=np.intp)
    position[order] = np.arange(len(order))
    parent_position = position[parents[order[1:]]]
    pointers = [0, 1]
    while pointers[-1] < len(order) and (most is None or len(pointers) <= most):
        pointers.append(1 + int(np.searchsorted(parent_position, pointers[-1], side="left")))
    return order, np.array(pointers)


def pseudo_peripheral_pair(adjacency, start: int) -> tuple[int, int, int]:
    """George and Liu's pseudo-peripheral node finder.

    From `start`, build the rooted level structure, take a node of the last
    level with the smallest degree (the smallest number on ties) and repeat
    from it while the eccentricity grows.

    Parameters
    ----------
    adjacency : (n, n) sparse matrix
        A symmetric pattern (the diagonal is ignored).
    start : int
        A node of the component to search.

    Returns
    -------
    node : int
        A pseudo-peripheral node of `start`'s component.
    far : int
        A node at the far end: the last level's smallest-degree node seen from `node`.
    eccentricity : int
        Number of levels minus one seen from `node` (the pseudo-diameter).
    """
    graph = sp.csr_matrix(adjacency)
    if not 0 <= start < graph.shape[0]:
        raise ParameterError(f"start: expected a node in [0, {graph.shape[0]}), got {start!r}")
    degree = np.diff(graph.indptr)
    node, far, eccentricity, _, _ = _george_liu(graph, degree, int(start))
    return node, far, eccentricity


def _george_liu(graph, degree, start):
    root = start
    order, pointers = rooted_levels(graph, root)
    while True:
        eccentricity = len(pointers) - 2
        last = order[pointers[-2]:pointers[-1]]
        lowest = last[degree[last] == degree[last].min()]
        candidate = int(lowest.min())
        if candidate == root:  # a single node
            return root, root, 0, order, pointers
        new_order, new_pointers = rooted_levels(graph, candidate)
        if len(new_pointers) - 2 <= eccentricity:
            return root, candidate, eccentricity, order, pointers
        root, order, pointers = candidate, new_order, new_pointers


def _check_pattern(adjacency) -> sp.csr_matrix:
    if not sp.issparse(adjacency):
        raise ParameterError(
            f"adjacency: expected a scipy sparse matrix, got {type(adjacency).__name__}"
        )
    graph = sp.csr_matrix(adjacency)
    if graph.shape[0] != graph.shape[1]:
        raise ParameterError(f"adjacency: expected a square matrix, got shape {graph.shape}")
    graph = unit_pattern(sp.csr_matrix(
        (np.ones(graph.nnz, dtype=np.int8), graph.indices, graph.indptr), shape=graph.shape))
    mirror = graph.T.tocsr()
    if not (np.array_equal(graph.indptr, mirror.indptr)
            and np.array_equal(graph.indices, mirror.indices)):
        asymmetric = (graph != mirror).nnz
        raise ParameterError(
            f"adjacency: expected a symmetric pattern, got {asymmetric} entries without a "
            "mirror (for a matrix that holds one triangle, use "
            "stitchmesh.topology.symmetric_pattern)"
        )
    return graph


def pattern_fronts(adjacency, max_fronts: int | None = MAX_PATTERN_FRONTS) -> list[Front]:
    """Candidate fronts of a bare sparsity pattern (graph mode), one node each.

    For each connected component with at least two nodes (in the order of
    their smallest node):

    * ``"peripheral"``: the two ends of a pseudo-diameter, from
      :func:`pseudo_peripheral_pair` started at the component's node of
      smallest degree;
    * ``"low_degree"``: further nodes in order of increasing degree, and
      of decreasing distance from the first peripheral node among nodes of
      the same degree, up to `max_fronts` fronts for the component.

    Isolated nodes get no front: they can take any number without changing
    the bandwidth.

    Parameters
    ----------
    adjacency : (n, n) scipy sparse matrix
        Symmetric pattern; the diagonal is ignored.
    max_fronts : int or None
        At most this many fronts per component (at least the peripheral
        ones, so at most 2 when it is 1 or 2); None keeps every node of the
        smallest degree.

    Returns
    -------
    list of Front
        Named ``"peripheral 40"`` or ``"low-degree 7 (degree 3)"``, with
        ``" (component c)"`` appended when there are several components.
        At most ``max(max_fronts, 2)`` per component.

    Raises
    ------
    ValueError
        If `adjacency` is not square, sparse and symmetric.
    """
    return _pattern_fronts(_check_pattern(adjacency), _check_cap(max_fronts, "max_fronts"))


def _pattern_fronts(graph: sp.csr_matrix, cap: int | None) -> list[Front]:
    """:func:`pattern_fronts` on a checked symmetric pattern without diagonal."""
    degree = np.diff(graph.indptr)
    count, labels = pattern_components(graph)
    order = np.argsort(labels, kind="stable")
    bounds = np.searchsorted(labels[order], np.arange(count + 1))
    if count > 1:
        graph = graph[order][:, order].tocsr()
    fronts: list[Front] = []
    for component in range(count):
        lo, hi = int(bounds[component]), int(bounds[component + 1])
        if hi - lo < 2:
            continue
        block = graph if count == 1 else sp.csr_matrix(
            (graph.data[graph.indptr[lo]:graph.indptr[hi]],
             graph.indices[graph.indptr[lo]:graph.indptr[hi]] - lo,
             graph.indptr[lo:hi + 1] - graph.indptr[lo]), shape=(hi - lo, hi - lo))
        members = order[lo:hi]  # increasing node numbers
        local_degree = degree[members]
        start = int(np.argmin(local_degree))
        node, far, _, bfs, pointers = _george_liu(block, local_degree, start)
        suffix = f" (component {component})" if count > 1 else ""
        chosen = [node, far]
        fronts += [Front(f"peripheral {members[c]}{suffix}", "peripheral", members[[c]])
                   for c in chosen]
        room = max(cap - 2, 0) if cap is not None else hi - lo
        if room:
            level = np.empty(hi - lo, dtype=np.intp)
            level[bfs] = np.repeat(np.arange(len(pointers) - 1), np.diff(pointers))
            if cap is None:
                pool = np.flatnonzero(local_degree == local_degree.min())
            else:
                rank = min(room + 2, hi - lo) - 1
                pool = np.flatnonzero(local_degree <= np.partition(local_degree, rank)[rank])
            ranked = pool[np.lexsort((pool, -level[pool], local_degree[pool]))]
            ranked = ranked[~np.isin(ranked, chosen)][:room]
            fronts += [Front(f"low-degree {members[c]} (degree {local_degree[c]}){suffix}",
                             "low_degree", members[[c]]) for c in ranked.tolist()]
    return fronts
