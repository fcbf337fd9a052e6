"""Conformity of a finished mesh: unstitched parts, hanging nodes, overlapping cells.

:func:`check_conformity` looks at a mesh as it is; the checks of parts being
stitched are those of the stitching engine
(:mod:`stitchmesh.composition_checks`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .cells import cell_type_info, facet_keys
from .checks import optional_eps
from .geometry import (
    close_pairs,
    facet_shape,
    pairs_within,
    point_facet_distance,
    shortest_edge_at_nodes,
)
from .mesh import Mesh, mesh_argument
from .stitch import default_eps
from .tolerances import TOUCH_RELATIVE
from .topology import boundary_facets

__all__ = ["Conformity", "check_conformity"]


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
        eps = default_eps(mesh, mesh)
    info = cell_type_info(mesh.cell_type)
    if info.dim == 1:
        facets = np.arange(mesh.n)[:, None]
        nodes = np.arange(mesh.n)
    else:
        facets, _ = boundary_facets(mesh)
        nodes = mesh.boundary.nodes  # the facets' distinct nodes, increasing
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
        centroids, radii, edges = _corner_measures(corners)
        sizes = edges.min(axis=1)
        # each node's shortest boundary edge: on curved or graded boundaries nodes
        # are close to the facets next to theirs, but never within a tenth of that
        ends = np.stack([corner_facets, np.roll(corner_facets, -1, axis=1)], axis=-1)
        node_size = shortest_edge_at_nodes(mesh.n, ends, edges)
        shape_centroids, normals, _, _ = facet_shape(points, corner_facets)
        # (a facet's own nodes are not hanging on it: left out of the search)
        facet_index, node_index = pairs_within(centroids, radii + TOUCH_RELATIVE * sizes,
                                               points[nodes], np.searchsorted(nodes, facets))
        node_index = nodes[node_index]
        # Behind the facet (on its cell's side, as across a thin wall of one body) or
        # not facing it (a T-junction's node lies on facets that face the facet it
        # hangs on; a node of the same surface near a skewed neighbour does not):
        # not hanging. These cheap tests first.
        height = np.einsum("ij,ij->i", points[node_index] - shape_centroids[facet_index],
                           normals[facet_index])
        # the sum of the normals of each node's facets, column after column (the order
        # of np.add.at over the columns, by a bincount per axis)
        ends = corner_facets.T.ravel()
        repeats = corner_facets.shape[1]
        facing = np.stack([np.bincount(ends, weights=np.tile(normals[:, axis], repeats),
                                       minlength=mesh.n)
                           for axis in range(points.shape[1])], axis=1)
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


def _corner_measures(corners: np.ndarray):
    """Centroids (f, dim), radii (f,) and sides (f, k) of the facets with corners
    `corners` (f, k, dim): the mean corner, the largest distance of a corner from it and
    the distance from each corner to the next.

    Computed a corner and an axis at a time (numpy reduces the narrow axes of such
    arrays slowly), the same sums in the same order as ``mean`` and ``norm`` over them.
    """
    _, k, dim = corners.shape
    coordinates = [[np.ascontiguousarray(corners[:, j, axis]) for axis in range(dim)]
                   for j in range(k)]

    def length(a, b):
        total = (a[0] - b[0]) ** 2
        for axis in range(1, dim):
            total += (a[axis] - b[axis]) ** 2
        return np.sqrt(total)

    centroids = []
    for axis in range(dim):
        total = coordinates[0][axis].copy()
        for j in range(1, k):
            total += coordinates[j][axis]
        centroids.append(total / k)
    radii = length(coordinates[0], centroids)
    for j in range(1, k):
        np.maximum(radii, length(coordinates[j], centroids), out=radii)
    sides = np.stack([length(coordinates[j], coordinates[(j + 1) % k]) for j in range(k)],
                     axis=1)
    return np.stack(centroids, axis=1), radii, sides


def _overlapping_cells(mesh: Mesh) -> np.ndarray:
    """Cells that repeat another cell's corners or share a facet with two other cells."""
    info = cell_type_info(mesh.cell_type)
    if info.dim == 1:
        ends = np.sort(mesh.cells[:, :2], axis=1)
        keys = facet_keys(ends, mesh.n)
        _, inverse, counts = np.unique(keys, return_inverse=True, return_counts=True)
        return np.flatnonzero(counts[inverse] > 1)
    repeated = _repeated_rows(np.sort(mesh.cells[:, :info.corners], axis=1))
    local = info.facets[:, :info.facet_corners]
    facets = mesh.cells[:, local].reshape(-1, local.shape[1])
    keys = facet_keys(facets, mesh.n)
    ordered = np.sort(keys)
    thrice = ordered[2:][ordered[2:] == ordered[:-2]]  # keys of facets of three cells
    if len(thrice) == 0:
        return np.flatnonzero(repeated)
    crowded = np.isin(keys, thrice).reshape(mesh.m, -1).any(axis=1)
    return np.flatnonzero(repeated | crowded)


_ROW_WEIGHTS = (np.arange(1, 33, dtype=np.uint64) * np.uint64(0x9E3779B97F4A7C15)) | np.uint64(1)
"""Odd 64-bit multipliers of the row hashes of :func:`_repeated_rows` (Fibonacci hashing;
a collision only costs a whole-row comparison)."""


def _repeated_rows(rows: np.ndarray) -> np.ndarray:
    """(m,) bool: the rows of the (m, k) int array `rows` that equal another row.

    Rows are hashed (a sum of products wrapping at 64 bits) and only rows whose hash
    repeats are compared whole: one sort of m numbers, not of m rows.
    """
    weights = _ROW_WEIGHTS[np.arange(rows.shape[1]) % len(_ROW_WEIGHTS)]
    hashes = (rows.astype(np.uint64) * weights).sum(axis=1, dtype=np.uint64)
    ordered = np.sort(hashes)
    twice = ordered[1:][ordered[1:] == ordered[:-1]]
    repeated = np.zeros(len(rows), dtype=bool)
    candidates = np.flatnonzero(np.isin(hashes, twice)) if len(twice) else twice
    if len(candidates):
        _, inverse, counts = np.unique(rows[candidates], axis=0, return_inverse=True,
                                       return_counts=True)
        repeated[candidates[counts[inverse.ravel()] > 1]] = True
    return repeated
