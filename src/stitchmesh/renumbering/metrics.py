"""Numbers that describe a node numbering: bandwidth, half bandwidth and profile.

Each takes a :class:`~stitchmesh.Mesh` (node pairs that share a cell) or a sparse
matrix (its stored entries and their mirrors).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..errors import ParameterError
from ..mesh import Mesh
from ..topology import symmetric_pattern

__all__ = [
    "as_pattern",
    "bandwidth",
    "cell_extremes",
    "cells_bandwidth_profile",
    "check_dofs_per_node",
    "half_bandwidth",
    "mesh_metrics",
    "pattern_bandwidth_profile",
    "profile",
]


def as_pattern(matrix) -> sp.csr_matrix:
    """The symmetric pattern of ``A + A.T`` (CSR, int8, no diagonal) of a sparse or dense matrix.
    """
    if not sp.issparse(matrix):
        matrix = np.asarray(matrix)
        if matrix.dtype == object:
            raise ParameterError(f"matrix: expected a sparse or dense 2D array, got {matrix!r}")
    return symmetric_pattern(matrix)


def cell_extremes(cells: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The smallest and largest node number of each cell: two (m,) arrays.

    Through a transposed copy of the table: numpy reduces the short rows of an
    (m, nu) table along axis 1, or its strided columns one by one, several
    times more slowly than the contiguous rows of the (nu, m) transpose.
    """
    columns = np.ascontiguousarray(cells.T)
    return np.minimum.reduce(columns, axis=0), np.maximum.reduce(columns, axis=0)


def cells_bandwidth_profile(cells: np.ndarray, n: int) -> tuple[int, int]:
    """Bandwidth ``max_i h_i`` and profile of an (m, nu) cell table of `n` nodes."""
    low, high = cell_extremes(cells)
    band = int((high - low).max()) if len(cells) else 0
    row_min = np.arange(n, dtype=cells.dtype)
    np.minimum.at(row_min, cells.ravel(), np.repeat(low, cells.shape[1]))
    return band, int((np.arange(n) - row_min).sum())


def pattern_bandwidth_profile(graph: sp.csr_matrix) -> tuple[int, int]:
    """Bandwidth and profile of a symmetric pattern (CSR, no diagonal needed)."""
    n = graph.shape[0]
    if graph.nnz == 0:
        return 0, 0
    rows = np.repeat(np.arange(n), np.diff(graph.indptr))
    cols = graph.indices
    band = int(np.abs(rows - cols).max())
    row_min = np.arange(n)
    lower = cols < rows
    np.minimum.at(row_min, rows[lower], cols[lower])
    return band, int((np.arange(n) - row_min).sum())


def bandwidth(mesh_or_matrix) -> int:
    """The bandwidth ``max |i - j|`` of a mesh or a sparse matrix, in its own numbering.

    Parameters
    ----------
    mesh_or_matrix : Mesh or (n, n) sparse matrix or array_like
        For a mesh, the pairs ``(i, j)`` are the node pairs that share a cell,
        so the bandwidth is the paper's ``max_i h_i`` with
        ``h_i = n_max - n_min`` over the nodes of element ``i``. For a matrix,
        they are the stored entries of ``A`` and ``A.T`` (the definition of
        Gibbs, Poole and Stockmeyer).

    Returns
    -------
    int
    """
    if isinstance(mesh_or_matrix, Mesh):
        cells = mesh_or_matrix.cells
        low, high = cell_extremes(cells)
        return int((high - low).max())
    return pattern_bandwidth_profile(as_pattern(mesh_or_matrix))[0]


def half_bandwidth(mesh_or_matrix, dofs_per_node: int | None = None) -> int:
    """The paper's half bandwidth ``l = (max_i h_i + 1) * V`` (its equation 15).

    Parameters
    ----------
    mesh_or_matrix : Mesh or (n, n) sparse matrix or array_like
    dofs_per_node : int, optional
        ``V``, the degrees of freedom per node: default the mesh's space
        dimension, or 1 for a matrix.

    Returns
    -------
    int
        The number of stored entries per row of the half band, diagonal
        included, of the system of equations.
    """
    default = mesh_or_matrix.dim if isinstance(mesh_or_matrix, Mesh) else 1
    dofs = check_dofs_per_node(dofs_per_node, default)
    return (bandwidth(mesh_or_matrix) + 1) * dofs


def profile(mesh_or_matrix) -> int:
    """The profile (envelope size) ``sum_i (i - f_i)`` of a mesh or a sparse matrix.

    ``f_i`` is the smallest column ``j <= i`` of row ``i`` in the lower triangle
    (``f_i = i`` for a row with no entry left of the diagonal), so the profile
    counts the entries between the first one of each row and the diagonal,
    diagonal excluded. For a mesh, row ``i`` holds the nodes that share a cell
    with node ``i``.

    Parameters
    ----------
    mesh_or_matrix : Mesh or (n, n) sparse matrix or array_like

    Returns
    -------
    int
    """
    if isinstance(mesh_or_matrix, Mesh):
        return cells_bandwidth_profile(mesh_or_matrix.cells, mesh_or_matrix.n)[1]
    return pattern_bandwidth_profile(as_pattern(mesh_or_matrix))[1]


def check_dofs_per_node(value, default: int) -> int:
    """`value` as a positive int, `default` for None; anything else is a ParameterError."""
    if value is None:
        return default
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        raise ParameterError(f"dofs_per_node: expected a positive integer, got {value!r}")
    return int(value)


def mesh_metrics(mesh: Mesh, dofs_per_node: int | None = None) -> dict:
    """Bandwidth, half bandwidth and profile of the node numbering of `mesh`.

    Returns
    -------
    dict
        ``bandwidth`` (max over cells of n_max - n_min, eq. 14),
        ``half_bandwidth`` ((bandwidth + 1) * dofs_per_node, eq. 15),
        ``profile`` and ``dofs_per_node`` (default the space dimension).
    """
    dofs = mesh.dim if dofs_per_node is None else int(dofs_per_node)
    return {"bandwidth": bandwidth(mesh), "half_bandwidth": half_bandwidth(mesh, dofs),
            "profile": profile(mesh), "dofs_per_node": dofs}

