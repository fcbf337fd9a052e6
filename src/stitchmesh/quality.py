"""Element geometry checks: corner Jacobians, scaled Jacobians, edge lengths.

For cells with mid nodes (``quad8``, ``quad9``, ``hexahedron20``,
``hexahedron27``) the Jacobian is that of the curved (isoparametric) map of the
cell, evaluated at its corner and mid-edge nodes; for linear cells it is the
Jacobian of the bilinear or trilinear map at the corners, which equals the
determinant of the edge vectors there.
"""

from __future__ import annotations

from functools import cache

import numpy as np

from .cells import cell_type_info, shape_gradients
from .errors import ParameterError

__all__ = [
    "corner_jacobians",
    "edge_lengths",
    "node_jacobians",
    "scaled_corner_jacobians",
    "scaled_jacobians",
]

# For each hexahedron corner, its three neighbours along the local +xi, +eta,
# +zeta directions (Verdict's convention): det > 0 at every corner of a
# positively oriented cell.
_HEX_CORNER_NEIGHBOURS = np.array(
    [[1, 3, 4], [2, 0, 5], [3, 1, 6], [0, 2, 7], [7, 5, 0], [4, 6, 1], [5, 7, 2], [6, 4, 3]]
)
_QUAD_CORNER_NEIGHBOURS = np.array([[1, 3], [2, 0], [3, 1], [0, 2]])


_CHUNK = 1 << 16
"""Cells per block of the corner Jacobians: bounded temporaries, cache-sized work."""


def scaled_corner_jacobians(points: np.ndarray, cells: np.ndarray, cell_type: str
                            ) -> np.ndarray:
    """Scaled Jacobian at each corner of linear quads (2D) or hexahedra.

    The determinant of the edge vectors from each corner to its neighbours
    along the local axes, divided by the product of their lengths: 1 at a
    right angle, 0 at a degenerate corner, negative at an inverted one.
    Written out per cell type and computed in blocks of :data:`_CHUNK` cells
    (bounded temporaries): this is the check every :class:`~stitchmesh.Mesh`
    runs in its constructor.

    Parameters
    ----------
    points : (n, dim) float ndarray
        dim 2 for quads, 3 for hexahedra.
    cells : (m, 4) or (m, 8) int ndarray
    cell_type : str
        ``"quad"`` or ``"hexahedron"``.

    Returns
    -------
    (m, corners) float ndarray
    """
    if len(cells) <= _CHUNK:
        return _block_corner_jacobians(points, cells, cell_type)
    return np.concatenate([_block_corner_jacobians(points, cells[k:k + _CHUNK], cell_type)
                           for k in range(0, len(cells), _CHUNK)])


def _block_corner_jacobians(points: np.ndarray, cells: np.ndarray,
                            cell_type: str) -> np.ndarray:
    def edges(table, corners):
        corner = points[cells[:, :corners]]
        for k in range(table.shape[1]):  # each edge divided by its largest component first,
            edge = points[cells[:, table[:, k]]] - corner  # so that no product over- or
            yield edge / np.abs(edge).max(axis=-1, keepdims=True)  # underflows

    with np.errstate(divide="ignore", invalid="ignore", over="ignore", under="ignore"):
        if cell_type == "quad":
            e1, e2 = edges(_QUAD_CORNER_NEIGHBOURS, 4)
            det = e1[..., 0] * e2[..., 1] - e1[..., 1] * e2[..., 0]
            scale = np.linalg.norm(e1, axis=-1) * np.linalg.norm(e2, axis=-1)
        else:
            e1, e2, e3 = edges(_HEX_CORNER_NEIGHBOURS, 8)
            det = np.einsum("...i,...i->...", e1, np.cross(e2, e3))
            scale = (np.linalg.norm(e1, axis=-1) * np.linalg.norm(e2, axis=-1)
                     * np.linalg.norm(e3, axis=-1))
        scaled = det / scale
    scaled[~np.isfinite(scaled)] = 0.0
    return scaled


def _check_solid_type(cell_type: str, points: np.ndarray):
    info = cell_type_info(cell_type)
    if info.dim < 2:
        raise ParameterError(
            f"corner Jacobians need quad or hexahedron cells (with or without mid "
            f"nodes), got {cell_type!r}", field="cell_type"
        )
    if np.ndim(points) != 2 or np.shape(points)[1] != info.dim:
        raise ParameterError(
            f"expected (n, {info.dim}) coordinates for {cell_type!r} cells (the "
            f"Jacobian of a {info.dim}D cell needs {info.dim}D points), got shape "
            f"{np.shape(points)}", field="points"
        )
    return info


def _corner_edge_vectors(points: np.ndarray, cells: np.ndarray, cell_type: str):
    table = _HEX_CORNER_NEIGHBOURS if cell_type == "hexahedron" else _QUAD_CORNER_NEIGHBOURS
    corner = points[cells[:, : len(table)]]  # (m, k, dim)
    # (m, k, d, dim): edge vectors from each corner to its d neighbours
    return points[cells[:, table]] - corner[:, :, None, :]


@cache
def _node_gradients(cell_type: str, corners_only: bool) -> np.ndarray:
    """(q * dim, nu) shape gradients at the corner and mid-edge nodes (or corners only)."""
    info = cell_type_info(cell_type)
    count = info.corners if corners_only or info.order == 1 else info.corners + len(info.edges)
    gradients = shape_gradients(cell_type, info.reference[:count])  # (q, dim, nu)
    gradients = np.ascontiguousarray(gradients.reshape(-1, info.nodes_per_cell))
    gradients.setflags(write=False)
    return gradients


def _map_jacobians(points: np.ndarray, cells: np.ndarray, cell_type: str,
                   corners_only: bool = False) -> np.ndarray:
    """Jacobian matrices of the cells' maps at their nodes, (m, q, dim, dim).

    Row ``i`` of each matrix is the derivative of the map along reference axis
    ``i``; the points are the corners, then the mid-edge nodes (unless
    `corners_only`).
    """
    info = cell_type_info(cell_type)
    gradients = _node_gradients(cell_type, corners_only)
    # one batched product: (q dim, nu) @ (m, nu, dim) -> (m, q dim, dim)
    jacobians = np.matmul(gradients, points[cells])
    return jacobians.reshape(len(cells), -1, info.dim, points.shape[1])


def _determinants(jacobians: np.ndarray) -> np.ndarray:
    """det of (..., d, d) matrices, d 2 or 3, written out (faster than LAPACK here)."""
    if jacobians.shape[-1] == 2:
        return (jacobians[..., 0, 0] * jacobians[..., 1, 1]
                - jacobians[..., 0, 1] * jacobians[..., 1, 0])
    a, b, c = jacobians[..., 0, :], jacobians[..., 1, :], jacobians[..., 2, :]
    return (a[..., 0] * (b[..., 1] * c[..., 2] - b[..., 2] * c[..., 1])
            - a[..., 1] * (b[..., 0] * c[..., 2] - b[..., 2] * c[..., 0])
            + a[..., 2] * (b[..., 0] * c[..., 1] - b[..., 1] * c[..., 0]))


def node_jacobians(points: np.ndarray, cells: np.ndarray, cell_type: str,
                   scaled: bool = False) -> np.ndarray:
    """Jacobian determinants of each cell's map at its corner and mid-edge nodes.

    Parameters
    ----------
    points : (n, dim) float ndarray
        Node coordinates; dim must equal the cell dimension.
    cells : (m, nu) int ndarray
        Connectivity.
    cell_type : str
        A quad or hexahedron type (``quad``, ``quad8``, ``quad9``,
        ``hexahedron``, ``hexahedron20``, ``hexahedron27``).
    scaled : bool
        Divide each determinant by the product of the lengths of the
        Jacobian's rows (1 for a right angle, 0 for a degenerate point).

    Returns
    -------
    (m, q) float ndarray
        At the ``corners`` corner nodes, then (cells with mid nodes) the
        mid-edge nodes in the order of the edges. Positive everywhere for a
        valid, positively oriented cell; a mid node moved to a quarter of its
        edge makes the value at the nearer corner zero, further out negative.

    Raises
    ------
    ValueError
        For line cells, or points of another dimension than the cells.
    """
    _check_solid_type(cell_type, points)
    jacobians = _map_jacobians(points, cells, cell_type)
    det = _determinants(jacobians)
    if not scaled:
        return det
    lengths = np.prod(np.linalg.norm(jacobians, axis=-1), axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        det = det / lengths
    det[~np.isfinite(det)] = 0.0
    return det


def corner_jacobians(points: np.ndarray, cells: np.ndarray, cell_type: str) -> np.ndarray:
    """Jacobian determinants at the corners of each cell.

    Parameters
    ----------
    points : (n, dim) float ndarray
        Node coordinates; dim must equal the cell dimension (2 for quads,
        3 for hexahedra).
    cells : (m, nu) int ndarray
        Connectivity.
    cell_type : str
        A quad or hexahedron type.

    Returns
    -------
    (m, k) float ndarray
        Determinant at each of the k corners; all positive for positively
        oriented cells. For linear cells, the determinant of the edge vectors
        at the corner; for cells with mid nodes, of the curved map's Jacobian
        (reference cell [0, 1]^dim), the same value when the edges are straight
        with their mid nodes at the midpoints.

    Raises
    ------
    ValueError
        For line cells, or points of another dimension than the cells.
    """
    info = _check_solid_type(cell_type, points)
    if info.order == 1:
        return np.linalg.det(_corner_edge_vectors(points, cells, cell_type))
    return _determinants(_map_jacobians(points, cells, cell_type, corners_only=True))


def scaled_jacobians(points: np.ndarray, cells: np.ndarray, cell_type: str) -> np.ndarray:
    """Smallest scaled Jacobian of each cell.

    The determinant divided by the lengths of the edge vectors (linear cells,
    at the corners) or of the Jacobian's rows (cells with mid nodes, at the
    corner and mid-edge nodes). 1 for a rectangle or rectangular box, 0 for a
    degenerate corner, negative for an inverted one.

    Parameters
    ----------
    points : (n, dim) float ndarray
        Node coordinates; dim must equal the cell dimension.
    cells : (m, nu) int ndarray
        Connectivity.
    cell_type : str
        A quad or hexahedron type, with or without mid nodes.

    Returns
    -------
    (m,) float ndarray

    Raises
    ------
    ValueError
        For line cells, or points of another dimension than the cells (quads
        in 3D space).
    """
    info = _check_solid_type(cell_type, points)
    if info.order == 2:
        return node_jacobians(points, cells, cell_type, scaled=True).min(axis=1)
    return scaled_corner_jacobians(points, cells, cell_type).min(axis=1)


def edge_lengths(points: np.ndarray, cells: np.ndarray, cell_type: str) -> np.ndarray:
    """Length of every edge of every cell: the straight distance between its corners.

    For cells with mid nodes this is the chord of each (possibly curved) edge,
    so a cell has as many edge lengths as the linear cell with its corners.

    Parameters
    ----------
    points : (n, d) float ndarray
        Node coordinates, in any space dimension.
    cells : (m, nu) int ndarray
        Connectivity.
    cell_type : str
        Any supported cell type.

    Returns
    -------
    (m, n_edges) float ndarray
    """
    edges = cell_type_info(cell_type).edges
    return np.linalg.norm(points[cells[:, edges[:, 1]]] - points[cells[:, edges[:, 0]]], axis=-1)
