"""k-way partitions of a mesh's elements for distributed solvers, numbered for substructuring.

:func:`partition` splits the cells of a mesh into `k` parts with METIS (through
pymetis, ``pip install 'stitchmesh[partition]'``) on the *dual graph*
(:func:`dual_graph`: two cells are adjacent when they share a facet, for bars a
node), and renumbers the nodes for substructuring:

* **Interior nodes** (in the cells of one part only) are numbered part after
  part: part ``p``'s are the contiguous range ``interior_offsets[p] ..
  interior_offsets[p + 1] - 1``, in the order the frontal method
  (:func:`stitchmesh.renumber.renumber`) gives the part's own mesh.
* **Interface nodes** (shared by two or more parts) come last,
  ``interior_offsets[k] .. n - 1``, ordered by their *owner* (the lowest part
  that holds them) and, within it, by the owner's frontal order.
* **Part p's local numbering** is its nodes (those of its cells) in increasing
  global number: its interior nodes first, in frontal order, then its
  interface nodes. A solver reads it off the global numbering (sort the part's
  node numbers) — no other array is needed; :meth:`PartitionResult.local_nodes`
  returns it.
* The cells are ordered by part, then by their first cell set (subarea), then
  by their smallest node number; the named sets follow the renumbering.

:func:`write_partitioned` writes the result: Gmsh 4.1 (``.msh``) with a
``$PartitionedEntities`` section (every entity split into one partitioned
entity per part, elements grouped by them, partition tags ``1 .. k``; interior
nodes on an entity of their part, interface nodes on an entity of their owner
that holds nodes only, as Gmsh's partition boundaries do; optionally each
partition's ghost cells, :func:`ghost_cells`), which Gmsh reads
back with its partitions and :func:`read_partitioned` (and so
:func:`stitchmesh.io.read`) as the same mesh; or VTU/XDMF with the integer cell array
``partition`` (``1 .. k``, beside ``subarea``) and the point arrays
``partition_owner`` (``1 .. k``) and ``partition_shared`` (how many parts hold
the node: 1 inside a part, 2 or more on an interface).

Measured figures (edge cut, imbalance and time against Gmsh's own METIS
partitioning): ``benchmarks/partition.py`` and ``docs/scale.md``.
"""

from __future__ import annotations

import itertools
import os
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from .cells import cell_type_info
from .errors import OutputPathError, ParameterError, ParameterTypeError, ResourceError
from .formats import write_results
from .formats.common import subarea_ids
from .formats.gmsh41 import is_partitioned, read_partitioned
from .formats.gmsh41 import write_partitioned as write_partitioned_msh
from .mesh import Mesh, mesh_argument, remap_facet_sets
from .optional import require
from .progress import silent
from .renumbering.metrics import cell_extremes, cells_bandwidth_profile

__all__ = [
    "IMBALANCE_TOLERANCE",
    "MAX_TRIES",
    "METIS_SEEDS",
    "OWNER_ARRAY",
    "PARTITION_ARRAY",
    "PARTITION_FORMATS",
    "SHARED_ARRAY",
    "PartitionResult",
    "check_seeds",
    "dual_graph",
    "edge_cut",
    "ghost_cells",
    "imbalance",
    "is_partitioned",
    "largest_balanced",
    "metis_parts",
    "partition",
    "read_partitioned",
    "require_pymetis",
    "write_partitioned",
]

IMBALANCE_TOLERANCE = 0.03
"""The largest imbalance ``max part cells / mean part cells - 1`` METIS is asked for."""

PARTITION_ARRAY = "partition"
"""The cell array of VTU/XDMF files: each cell's part, ``1 .. k``."""

OWNER_ARRAY = "partition_owner"
"""The point array of VTU/XDMF files: each node's owner, the lowest part holding it."""

SHARED_ARRAY = "partition_shared"
"""The point array of VTU/XDMF files: how many parts hold each node (> 1: interface)."""

PARTITION_FORMATS = {".msh": "gmsh", ".vtu": "vtu", ".xdmf": "xdmf", ".xmf": "xdmf"}
"""The formats :func:`write_partitioned` writes, by extension."""

METIS_SEEDS = (1, 2, 3, 4, 5)
"""The METIS seeds :func:`metis_parts` runs each algorithm with (seed 0 repeats seed 1)."""

MAX_TRIES = 100
"""The most seeds :func:`metis_parts` runs each algorithm with (``--tries``)."""


def require_pymetis():
    """The ``pymetis`` module, or a :class:`~stitchmesh.errors.MissingPackageError`
    (an ImportError) saying how to install it."""
    return require("pymetis", "partitioning")


def check_seeds(seeds, field: str = "seeds") -> tuple[int, ...]:
    """`seeds` as a tuple of ints, checked: 1 to :data:`MAX_TRIES` of them.

    Raises
    ------
    ParameterError
        No seed, or one that is not an integer.
    ResourceError
        More than :data:`MAX_TRIES` (naming the bound and the default).
    """
    if isinstance(seeds, str) or not hasattr(seeds, "__iter__"):
        raise ParameterError(field=field, value=seeds, expected="a sequence of integer seeds")
    count = len(seeds) if hasattr(seeds, "__len__") else None
    if count is None:  # an iterator: look at no more than the bound and one
        seeds = tuple(itertools.islice(seeds, MAX_TRIES + 1))
    if (count if count is not None else len(seeds)) > MAX_TRIES:
        many = count if count is not None else f"more than {MAX_TRIES}"
        raise ResourceError(f"{many} METIS runs of each algorithm asked for; at most "
                            f"{MAX_TRIES} (each run is a whole partition of the mesh; the "
                            f"default is {len(METIS_SEEDS)})", estimate=count,
                            limit=MAX_TRIES, field=field)
    seeds = tuple(seeds)
    if not seeds or any(isinstance(s, bool) or not isinstance(s, int | np.integer)
                        for s in seeds):
        raise ParameterError(field=field, value=seeds, expected="1 or more integer seeds")
    return tuple(int(s) for s in seeds)


# -- the dual graph and the measures of a partition --------------------------------------
def dual_graph(mesh: Mesh) -> sp.csr_matrix:
    """The dual graph of `mesh`: cells adjacent when they share a facet.

    Facets are matched by their corner nodes (:func:`stitchmesh.cells.facet_keys`),
    so cells with mid nodes give the graph of their linear counterparts; the
    facets of bars are their end nodes, so bars meeting at a joint are all
    adjacent to each other.

    Returns
    -------
    (m, m) scipy.sparse.csr_matrix of int32
        Symmetric, 1 where two cells share a facet, no diagonal.
    """
    from .cells import facet_keys

    mesh_argument(mesh, "mesh")
    info = cell_type_info(mesh.cell_type)
    local = info.facets[:, : info.facet_corners]
    facets = mesh.cells[:, local].reshape(-1, local.shape[1])
    _, facet = np.unique(facet_keys(facets, mesh.n), return_inverse=True)
    facet = facet.ravel()
    owner = np.repeat(np.arange(mesh.m), local.shape[0])
    incidence = sp.csr_matrix((np.ones(len(owner), dtype=np.int32), (owner, facet)),
                              shape=(mesh.m, int(facet.max()) + 1 if len(facet) else 0))
    graph = (incidence @ incidence.T).tocsr()
    graph.setdiag(0)
    graph.eliminate_zeros()
    graph.data[:] = 1
    return graph.astype(np.int32)


def edge_cut(graph: sp.csr_matrix, parts) -> int:
    """The number of edges of `graph` (each counted once) between cells of different parts.

    Parameters
    ----------
    graph : (m, m) sparse matrix
        Symmetric, e.g. :func:`dual_graph`.
    parts : (m,) int array_like
    """
    graph = sp.coo_matrix(graph)
    parts = np.asarray(parts)
    upper = graph.row < graph.col
    return int((parts[graph.row[upper]] != parts[graph.col[upper]]).sum())


def imbalance(parts, k: int) -> float:
    """``max part size / mean part size - 1`` of (m,) part numbers ``0 .. k - 1``."""
    parts = np.asarray(parts)
    counts = np.bincount(parts, minlength=k)
    return float(counts.max() * k / len(parts) - 1) if len(parts) else 0.0


def _check_k(k, m: int) -> int:
    if isinstance(k, bool) or not isinstance(k, int | np.integer):
        raise ParameterTypeError(field="k", value=k, expected="an integer number of parts")
    if not 1 <= k <= m:
        raise ParameterError(field="k", value=int(k),
                             expected=f"a number of parts from 1 to the number of cells, {m}")
    return int(k)


def largest_balanced(m: int, k: int, tolerance: float = IMBALANCE_TOLERANCE) -> int:
    """The most cells a part of a balanced partition of `m` cells into `k` parts may hold:
    ``(1 + tolerance) m / k`` rounded down, but at least ``ceil(m / k)`` (which some
    part must hold)."""
    return max(-(-m // k), int(np.floor((1 + tolerance) * m / k + 1e-9)))


def metis_parts(graph: sp.csr_matrix, k: int, *, tolerance: float = IMBALANCE_TOLERANCE,
                seeds=METIS_SEEDS) -> tuple[np.ndarray, str]:
    """A k-way partition of the vertices of `graph` by METIS: the best of several runs.

    METIS runs k-way (with contiguous parts when the graph is connected) and by
    recursive bisection, each with every seed in `seeds` (so the edge cut does
    not hang on one seed's luck: it varies by about 10 % between seeds on the
    example meshes). Of the balanced runs (no part larger than
    :func:`largest_balanced`, none empty) the one with the smallest edge cut is
    kept (ties: the first). If no run is balanced (METIS leaves parts empty
    on very small graphs), the most balanced one is repaired by moving
    vertices from the largest part to its lightest neighbouring part (or, with
    none below the bound, to the smallest part) until it is.

    Parameters
    ----------
    graph : (m, m) sparse matrix
        Symmetric, no diagonal.
    k : int
        1 <= k <= m.
    tolerance : float
        The imbalance allowed, ``max part / mean part - 1``.
    seeds : sequence of int
        METIS seeds.

    Returns
    -------
    parts : (m,) intp ndarray
        The part of each vertex, ``0 .. k - 1``.
    method : str
        Which run won, e.g. ``"metis k-way contiguous, seed 1"`` (with
        ``", rebalanced"`` when it was repaired).
    """
    seeds = check_seeds(seeds)
    graph = sp.csr_matrix(graph)
    m = graph.shape[0]
    k = _check_k(k, m)
    if k == 1:
        return np.zeros(m, dtype=np.intp), "one part"
    pymetis = require_pymetis()
    adjacency = pymetis.CSRAdjacency(graph.indptr.astype(np.int32),
                                     graph.indices.astype(np.int32))
    connected = connected_components(graph, directed=False)[0] == 1
    ufactor = max(1, round(1000 * tolerance))
    cap = largest_balanced(m, k, tolerance)
    runs = [("k-way contiguous" if connected else "k-way", False, connected),
            ("recursive bisection", True, False)]
    best = None
    for name, recursive, contiguous in runs:
        for seed in seeds:
            options = pymetis.Options(ufactor=ufactor, seed=seed)
            if contiguous:
                options.contig = 1
            _, membership = pymetis.part_graph(k, adjacency, recursive=recursive,
                                               options=options)
            parts = np.asarray(membership, dtype=np.intp)
            counts = np.bincount(parts, minlength=k)
            balanced = counts.max() <= cap and counts.min() > 0
            score = (not balanced, edge_cut(graph, parts) if balanced else counts.max(),
                     -counts.min())
            if best is None or score < best[0]:
                best = (score, parts, f"metis {name}, seed {seed}")
    _, parts, method = best
    if best[0][0]:
        parts, method = _rebalanced(graph, parts, k, cap), method + ", rebalanced"
    return parts, method


def _rebalanced(graph: sp.csr_matrix, parts: np.ndarray, k: int, cap: int) -> np.ndarray:
    """`parts` with no part above `cap` cells and none empty, by single moves."""
    parts = parts.copy()
    counts = np.bincount(parts, minlength=k)
    while counts.max() > cap or counts.min() == 0:
        source = int(np.argmax(counts))
        members = np.flatnonzero(parts == source)
        sub = graph[members]
        rows = np.repeat(np.arange(len(members)), np.diff(sub.indptr))
        targets = parts[sub.indices]
        usable = (targets != source) & (counts[targets] < cap) & (counts[targets] + 1
                                                                   < counts[source])
        if counts.min() == 0 or not usable.any():  # fill the smallest part from the largest
            target = int(np.argmin(counts))
            outside = np.bincount(rows, weights=targets != source, minlength=len(members))
            vertex = members[int(np.argmax(outside))]
        else:
            lightest = np.flatnonzero(usable)[np.argmin(counts[targets[usable]])]
            vertex, target = members[rows[lightest]], int(targets[lightest])
        parts[vertex] = target
        counts[source] -= 1
        counts[target] += 1
    return parts


# -- the result ----------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class PartitionResult:
    """The outcome of :func:`partition`.

    Attributes
    ----------
    mesh : Mesh
        The mesh in the substructuring numbering (see the module docstring):
        ``mesh.points == old.points[old_of_new]``, ``mesh.cells ==
        new_of_old[old.cells[cell_old_of_new]]``, sets mapped the same way.
    k : int
        The number of parts.
    parts : (m,) intp ndarray
        The part ``0 .. k - 1`` of each cell of `mesh`, non-decreasing.
    owner : (n,) intp ndarray
        The lowest part holding each node of `mesh`.
    shared : (n,) intp ndarray
        How many parts hold each node (1: interior, > 1: interface).
    interior_offsets : (k + 1,) intp ndarray
        Part p's interior nodes are ``interior_offsets[p] .. interior_offsets[p + 1] - 1``;
        the interface nodes are ``interior_offsets[k] .. n - 1``.
    new_of_old, old_of_new : (n,) intp ndarray
        The node permutation and its inverse.
    cell_new_of_old, cell_old_of_new : (m,) intp ndarray
        The cell permutation and its inverse.
    edge_cut : int
        Edges of the dual graph (:func:`dual_graph`) between cells of different parts.
    imbalance : float
        ``max part cells / mean part cells - 1``.
    method : str
        The METIS run that won (:func:`metis_parts`).
    parts_table : tuple of dict
        One row per part: ``part`` (1 .. k), ``cells``, ``nodes``, ``interior``,
        ``interface``, ``interior_first``, ``interior_last`` (its global range,
        or None), ``components`` (connected pieces of the part's cells in the
        dual graph), ``bandwidth`` (of the part's local numbering, interface
        nodes last), ``interior_bandwidth`` (among its interior nodes: the band
        of the matrix block the part factorizes), ``frontal_bandwidth`` (the
        frontal renumbering of the whole part, before its interface nodes were
        moved last).
    seconds_partition, seconds_renumber, seconds : float
        Wall time of METIS (all runs), of the per-part renumbering, of the whole call.
    """

    mesh: Mesh
    k: int
    parts: np.ndarray
    owner: np.ndarray
    shared: np.ndarray
    interior_offsets: np.ndarray
    new_of_old: np.ndarray
    old_of_new: np.ndarray
    cell_new_of_old: np.ndarray
    cell_old_of_new: np.ndarray
    edge_cut: int
    imbalance: float
    method: str
    parts_table: tuple
    seconds_partition: float
    seconds_renumber: float
    seconds: float

    @property
    def interface(self) -> np.ndarray:
        """(n,) bool: the nodes shared by two or more parts."""
        return self.shared > 1

    def local_nodes(self, part: int) -> np.ndarray:
        """The global numbers of part `part`'s nodes (0-based part) in its local order:
        (n_p,) intp ndarray, increasing, interior nodes first."""
        if not 0 <= part < self.k:
            raise ParameterError(field="part", value=part, expected=f"0 .. {self.k - 1}")
        return np.unique(self.mesh.cells[self.parts == part])

    def to_dict(self) -> dict:
        """The report as plain Python values (what ``--json`` prints)."""
        counts = np.bincount(self.parts, minlength=self.k)
        return {
            "k": self.k,
            "n": int(self.mesh.n),
            "m": int(self.mesh.m),
            "cell_type": self.mesh.cell_type,
            "method": self.method,
            "edge_cut": self.edge_cut,
            "imbalance": self.imbalance,
            "largest_part": int(counts.max()),
            "smallest_part": int(counts.min()),
            "interface_nodes": int(self.interface.sum()),
            "interface_first": int(self.interior_offsets[-1]),
            "disconnected_parts": sum(1 for row in self.parts_table if row["components"] > 1),
            "parts": [dict(row) for row in self.parts_table],
            "seconds_partition": self.seconds_partition,
            "seconds_renumber": self.seconds_renumber,
            "seconds": self.seconds,
        }


def _node_parts(cells: np.ndarray, parts: np.ndarray, n: int, k: int) -> sp.csr_matrix:
    """(n, k) bool CSR: which parts hold each node."""
    rows = cells.ravel()
    cols = np.repeat(parts, cells.shape[1])
    incidence = sp.csr_matrix((np.ones(len(rows), dtype=bool), (rows, cols)), shape=(n, k))
    incidence.sum_duplicates()
    return incidence


def _interior_bandwidth(local_cells: np.ndarray, interior: int) -> int:
    """The bandwidth among local nodes ``< interior`` of (c, nu) local cells."""
    low = np.where(local_cells < interior, local_cells, np.iinfo(local_cells.dtype).max).min(1)
    high = np.where(local_cells < interior, local_cells, -1).max(1)
    inside = high >= 0
    return int((high[inside] - low[inside]).max()) if inside.any() else 0


def partition(mesh: Mesh, k: int, *, tolerance: float = IMBALANCE_TOLERANCE,
              seeds=METIS_SEEDS, progress=None) -> PartitionResult:
    """Split the cells of `mesh` into `k` parts and number the nodes for substructuring.

    Parameters
    ----------
    mesh : Mesh
    k : int
        The number of parts, 1 <= k <= mesh.m.
    tolerance : float
        The imbalance METIS is asked to keep (default 3 %).
    seeds : sequence of int
        The METIS seeds of :func:`metis_parts`.
    progress : callable, optional
        ``progress(desc, total, unit)`` (:mod:`stitchmesh.progress`): the stages
        "partitioning" (``total`` None) and "renumbering parts" (``total`` k).

    Returns
    -------
    PartitionResult

    Raises
    ------
    ParameterError
        If `k` is not in ``1 .. mesh.m`` or `tolerance` not in ``[0, 1)``.
    ImportError
        If pymetis is not installed (``pip install 'stitchmesh[partition]'``).
    """
    from .renumbering import renumber

    began = time.perf_counter()
    mesh_argument(mesh, "mesh")
    k = _check_k(k, mesh.m)
    seeds = check_seeds(seeds)
    if not 0 <= tolerance < 1:
        raise ParameterError(field="tolerance", value=tolerance,
                             expected="an imbalance from 0 (exact) to below 1")
    progress = silent if progress is None else progress
    with progress("partitioning", None):
        graph = dual_graph(mesh)
        parts, method = metis_parts(graph, k, tolerance=tolerance, seeds=seeds)
    seconds_partition = time.perf_counter() - began

    incidence = _node_parts(mesh.cells, parts, mesh.n, k)
    shared = np.diff(incidence.indptr).astype(np.intp)
    owner = incidence.indices[incidence.indptr[:-1]].astype(np.intp)
    interface = shared > 1

    began_renumber = time.perf_counter()
    orders, rows = [], []
    with progress("renumbering parts", k, unit="part") as bar:
        for p in range(k):
            members = np.flatnonzero(parts == p)
            nodes, local = np.unique(mesh.cells[members], return_inverse=True)
            sub = Mesh(mesh.points[nodes], local.reshape(len(members), -1), mesh.cell_type)
            result = renumber(sub)
            orders.append(nodes[result.old_of_new])
            pieces = connected_components(graph[members][:, members], directed=False)[0]
            rows.append({"part": p + 1, "cells": len(members), "nodes": len(nodes),
                         "components": int(pieces),
                         "frontal_bandwidth": int(result.bandwidth_after)})
            bar.update()
    seconds_renumber = time.perf_counter() - began_renumber

    interiors = [order[~interface[order]] for order in orders]
    offsets = np.concatenate([[0], np.cumsum([len(i) for i in interiors])]).astype(np.intp)
    boundary = [order[interface[order] & (owner[order] == p)] for p, order in enumerate(orders)]
    old_of_new = np.concatenate([*interiors, *boundary]).astype(np.intp)
    new_of_old = np.empty(mesh.n, dtype=np.intp)
    new_of_old[old_of_new] = np.arange(mesh.n)

    new_cells = new_of_old[mesh.cells]
    low, high = cell_extremes(new_cells)
    cell_old_of_new = np.lexsort((np.arange(mesh.m), high, low, subarea_ids(mesh), parts))
    cell_new_of_old = np.empty(mesh.m, dtype=np.intp)
    cell_new_of_old[cell_old_of_new] = np.arange(mesh.m)
    renumbered = Mesh(
        mesh.points[old_of_new], new_cells[cell_old_of_new], mesh.cell_type,
        {name: np.sort(new_of_old[nodes]) for name, nodes in mesh.node_sets.items()},
        {name: np.sort(cell_new_of_old[c]) for name, c in mesh.cell_sets.items()}, mesh.name,
        remap_facet_sets(mesh.facet_sets, cell_new_of_old))
    new_parts = parts[cell_old_of_new]

    for p, row in enumerate(rows):
        cells = renumbered.cells[new_parts == p]
        nodes, local = np.unique(cells, return_inverse=True)
        local = local.reshape(cells.shape)
        inside = int(offsets[p + 1] - offsets[p])
        row.update(interior=inside, interface=len(nodes) - inside,
                   interior_first=int(offsets[p]) if inside else None,
                   interior_last=int(offsets[p + 1]) - 1 if inside else None,
                   bandwidth=cells_bandwidth_profile(local, len(nodes))[0],
                   interior_bandwidth=_interior_bandwidth(local, inside))
    order = ("part", "cells", "nodes", "interior", "interface", "interior_first",
             "interior_last", "components", "bandwidth", "interior_bandwidth",
             "frontal_bandwidth")
    return PartitionResult(
        mesh=renumbered, k=k, parts=new_parts, owner=owner[old_of_new],
        shared=shared[old_of_new], interior_offsets=offsets, new_of_old=new_of_old,
        old_of_new=old_of_new, cell_new_of_old=cell_new_of_old,
        cell_old_of_new=cell_old_of_new, edge_cut=edge_cut(graph, parts),
        imbalance=imbalance(parts, k), method=method,
        parts_table=tuple({key: row[key] for key in order} for row in rows),
        seconds_partition=seconds_partition, seconds_renumber=seconds_renumber,
        seconds=time.perf_counter() - began)


# -- writing ------------------------------------------------------------------------------
def write_partitioned(result: PartitionResult, path, *, binary: bool = True,
                      ghosts: bool = False, data_format: str | None = None) -> None:
    """Write a partitioned mesh, atomically, in the format of `path`'s extension.

    ``.msh``: Gmsh 4.1 with partitioned entities (Gmsh reads the partitions:
    ``gmsh.model.getNumberOfPartitions()``, ``gmsh.model.getPartitions(dim,
    tag)``), with the physical groups :func:`stitchmesh.io.write` writes.
    ``.vtu``, ``.xdmf``: the mesh as :func:`stitchmesh.io.write_results` writes it,
    with the cell array ``partition`` and the point arrays ``partition_owner``
    and ``partition_shared``. In every format the node order is the
    substructuring numbering of `result`.

    Parameters
    ----------
    result : PartitionResult
    path : str or os.PathLike
    binary : bool
        Gmsh only: binary (default) or ASCII.
    data_format : {"XML", "HDF"}, optional
        XDMF only: the heavy data inline (the default) or in a ``.h5`` file beside it.
    ghosts : bool
        Gmsh only: also write the ghost cells of each partition (the cells of
        other partitions that share a node with it) in a ``$GhostElements``
        section, as Gmsh does with ``Mesh.PartitionCreateGhostCells``.

    Raises
    ------
    OutputPathError
        If the extension is not one of :data:`PARTITION_FORMATS` or the
        directory does not exist.
    """
    if not isinstance(result, PartitionResult):
        raise ParameterTypeError(field="result", value=type(result).__name__,
                                 expected="a PartitionResult")
    path = Path(os.fspath(path))
    name = PARTITION_FORMATS.get(path.suffix.lower())
    if name is None:
        raise OutputPathError(f"partitioned meshes are written as {', '.join(PARTITION_FORMATS)}"
                              f", got the extension {path.suffix or '(none)'!r}",
                              file=str(path), value=str(path))
    if name == "gmsh":
        mesh = result.mesh
        write_partitioned_msh(mesh, path, result.parts, result.k, result.owner,
                              result.interior_offsets,
                              _node_parts(mesh.cells, result.parts, mesh.n, result.k),
                              binary=binary, ghosts=ghost_cells(result) if ghosts else None)
        return
    write_results(result.mesh, path,
                  point_data={OWNER_ARRAY: (result.owner + 1).astype(np.int32),
                              SHARED_ARRAY: result.shared.astype(np.int32)},
                  cell_data={PARTITION_ARRAY: (result.parts + 1).astype(np.int32)},
                  data_format=data_format)


def ghost_cells(result: PartitionResult) -> sp.csr_matrix:
    """(m, k) bool CSR: the partitions each cell is a ghost of, i.e. the other parts
    whose cells share a node with it."""
    mesh = result.mesh
    rows = np.repeat(np.arange(mesh.m), mesh.cells.shape[1])
    incidence = sp.csr_matrix((np.ones(mesh.cells.size, dtype=np.int32),
                               (rows, mesh.cells.ravel())), shape=(mesh.m, mesh.n))
    touching = (incidence @ _node_parts(mesh.cells, result.parts, mesh.n,
                                        result.k).astype(np.int32)).tocoo()
    other = touching.col != result.parts[touching.row]
    return sp.csr_matrix((np.ones(int(other.sum()), dtype=bool),
                          (touching.row[other], touching.col[other])),
                         shape=(mesh.m, result.k))
