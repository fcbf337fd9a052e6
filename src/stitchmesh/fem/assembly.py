"""Vectorized assembly of stiffness matrices and load vectors on stitchmesh meshes.

Everything is computed for all cells (or a chunk of cells) at once with numpy:
Jacobians at the quadrature points, their inverses written out (no batched
LAPACK call per 2x2 or 3x3 matrix), element matrices by one batched matrix
product, and the global matrix by summing the element blocks of each node pair
with ``np.bincount`` into a block sparse row (BSR) pattern found once with one
``np.unique`` over the node pairs of the cells.

Degrees of freedom are numbered node by node: component ``i`` of node ``a``
is ``d * a + i`` (``d`` components per node), so the half bandwidth of the
matrix follows from the node numbering as in the paper's equation (15).

Cells with mid nodes (``quad8``, ``quad9``, ``hexahedron20``,
``hexahedron27``) go through the same code with their own shape functions
and the 3-point Gauss rule (:mod:`.reference`); their element matrices are
larger, so fewer of them are held at once (:func:`chunk_size`).

Why not scikit-fem: the same matrix (equal to round-off, see
``tests/test_fem.py``) assembled by ``skfem.asm(linear_elasticity(...))`` is
several times slower, because scikit-fem evaluates the form once per pair of
local basis functions (576 Python-level evaluations for a trilinear
hexahedron). The measured times are in ``docs/solve.md``.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..errors import ParameterError, ParameterTypeError
from ..mesh import Mesh
from ..topology import boundary_facets
from .reference import SOLID_TYPES, facet_type, gauss, shape_functions
from .reference import points_per_axis as rule_points

__all__ = [
    "BlockAssembler",
    "CellGeometry",
    "FacetGeometry",
    "body_load",
    "boundary_facets_in",
    "cell_geometry",
    "check_solvable_mesh",
    "chunk_size",
    "chunks",
    "conduction_matrices",
    "elasticity_matrices",
    "evaluate",
    "facet_geometry",
    "facet_load",
    "stiffness",
]

CHUNK_CELLS = 16384
"""Linear cells whose element matrices are held in memory at once (about 75 MB
for hexahedral elasticity); cells with larger element matrices are taken in
proportionally smaller chunks (:func:`chunk_size`)."""

_CHUNK_ENTRIES = 24 * 24
"""Entries of one element matrix of trilinear elasticity, the unit of CHUNK_CELLS."""


def check_solvable_mesh(mesh: Mesh) -> None:
    """Raise ``ValueError`` unless `mesh` is 2D cells in the plane or hexahedra in space.

    Accepted: ``quad``, ``quad8``, ``quad9`` with 2D points; ``hexahedron``,
    ``hexahedron20``, ``hexahedron27`` with 3D points.
    """
    if not isinstance(mesh, Mesh):
        raise ParameterTypeError(f"mesh: expected a stitchmesh.Mesh, got {type(mesh).__name__}")
    if SOLID_TYPES.get(mesh.cell_type) != mesh.dim:
        raise ParameterError(
            "mesh: expected 'quad', 'quad8' or 'quad9' cells with 2D points, or "
            "'hexahedron', 'hexahedron20' or 'hexahedron27' cells with 3D points, got "
            f"{mesh.cell_type!r} cells with {mesh.dim}D points"
        )


# -- geometry at the quadrature points -------------------------------------------------
@dataclass(frozen=True, eq=False)
class CellGeometry:
    """Shape functions and the isoparametric map at the quadrature points of some cells.

    Attributes
    ----------
    values : (q, nu) float ndarray
        Shape functions at the reference points (the same for every cell).
    gradients : (c, q, nu, d) float ndarray
        Physical gradients ``dN_a / dx_i`` at each point of each cell.
    weights : (c, q) float ndarray
        Quadrature weight times the Jacobian determinant (``dV`` of each point).
    points : (c, q, d) float ndarray
        Physical coordinates of the points.
    """

    values: np.ndarray
    gradients: np.ndarray
    weights: np.ndarray
    points: np.ndarray


def cell_geometry(mesh: Mesh, cells: np.ndarray | slice | None = None,
                  points_per_axis: int | None = None, *,
                  xi: np.ndarray | None = None) -> CellGeometry:
    """The isoparametric map of the cells of `mesh` at a Gauss rule (or at given points).

    Parameters
    ----------
    mesh : Mesh
        2D cells in the plane or hexahedra, linear or with mid nodes.
    cells : (c,) int array_like or slice, optional
        Which cells; default all.
    points_per_axis : int, optional
        Gauss points per reference axis; default
        :func:`~stitchmesh.fem.reference.points_per_axis` of the cell type (2
        for linear cells, 3 for cells with mid nodes: both integrate the
        stiffness exactly on parallelograms/parallelepipeds).
    xi : (q, d) array_like of float, optional
        Reference points to use instead of a Gauss rule; the weights are
        then the Jacobian determinants alone.

    Returns
    -------
    CellGeometry

    Raises
    ------
    ValueError
        If a Jacobian determinant is not positive at a quadrature point.
    """
    dim = mesh.dim
    if xi is None:
        if points_per_axis is None:
            points_per_axis = rule_points(mesh.cell_type)
        xi, w = gauss(dim, points_per_axis)
    else:
        xi = np.asarray(xi, dtype=float)
        w = np.ones(len(xi))
    values, dn = shape_functions(mesh.cell_type, xi)
    nodes = mesh.cells if cells is None else mesh.cells[cells]
    x = mesh.points[nodes]  # (c, nu, d)
    jac = np.einsum("qka,caj->cqkj", dn, x)  # J[k, j] = dx_j / dξ_k
    if dim == 2:
        det = jac[..., 0, 0] * jac[..., 1, 1] - jac[..., 0, 1] * jac[..., 1, 0]
        # cof[k, i] = (J^-1)[i, k] * det
        cof = np.stack([np.stack([jac[..., 1, 1], -jac[..., 1, 0]], axis=-1),
                        np.stack([-jac[..., 0, 1], jac[..., 0, 0]], axis=-1)], axis=-2)
    else:
        a0, a1, a2 = jac[..., 0, :], jac[..., 1, :], jac[..., 2, :]
        cof = np.stack([np.cross(a1, a2), np.cross(a2, a0), np.cross(a0, a1)], axis=-2)
        det = np.einsum("...i,...i->...", a0, cof[..., 0, :])
    bad = np.flatnonzero((det <= 0).any(axis=1))
    if bad.size:
        numbers = np.arange(mesh.m)[cells if cells is not None else slice(None)][bad]
        raise ParameterError(f"mesh: cells {numbers[:10].tolist()} have a non-positive Jacobian "
                             "at a quadrature point (inverted or too distorted)")
    gradients = np.einsum("qka,cqki->cqai", dn, cof) / det[..., None, None]
    return CellGeometry(values, gradients, det * w, np.einsum("qa,caj->cqj", values, x))


def chunk_size(mesh: Mesh | None = None, dofs_per_node: int | None = None) -> int:
    """How many cells of `mesh` to process at once.

    :data:`CHUNK_CELLS` for linear cells; for cells whose element matrix
    ``(nu d)^2`` has more entries than a trilinear elasticity one (576), as
    many fewer, so that a chunk holds about the same memory (1 436 cells of
    ``hexahedron27`` elasticity).

    Parameters
    ----------
    mesh : Mesh, optional
        Default: :data:`CHUNK_CELLS`.
    dofs_per_node : int, optional
        ``d``; default the space dimension of `mesh`.
    """
    if mesh is None:
        return CHUNK_CELLS
    d = mesh.dim if dofs_per_node is None else dofs_per_node
    entries = (mesh.cells.shape[1] * max(d, mesh.dim)) ** 2
    if entries <= _CHUNK_ENTRIES:
        return CHUNK_CELLS
    return max(1, CHUNK_CELLS * _CHUNK_ENTRIES // entries)


def chunks(m: int, size: int | None = None):
    """Slices of at most `size` (default :data:`CHUNK_CELLS`) cells covering ``range(m)``."""
    size = CHUNK_CELLS if size is None else size
    for start in range(0, m, size):
        yield slice(start, min(start + size, m))


# -- element matrices -------------------------------------------------------------------
def elasticity_matrices(geometry: CellGeometry, lam: float, mu: float) -> np.ndarray:
    """Element stiffness matrices of isotropic linear elasticity.

    ``K[a, i, b, j] = ∫ λ ∂_i N_a ∂_j N_b + μ ∂_j N_a ∂_i N_b + μ δ_ij ∇N_a·∇N_b``,
    the bilinear form ``∫ σ(N_b e_j) : ε(N_a e_i)``.

    Parameters
    ----------
    geometry : CellGeometry
    lam, mu : float
        Lamé parameters (for plane stress, ``lam`` is the reduced
        ``2 λ μ / (λ + 2 μ)``).

    Returns
    -------
    (c, nu, d, nu, d) float ndarray
    """
    g = geometry.gradients
    c, q, nu, d = g.shape
    scaled = (np.sqrt(geometry.weights)[..., None, None] * g).reshape(c, q, nu * d)
    products = np.matmul(scaled.transpose(0, 2, 1), scaled).reshape(c, nu, d, nu, d)
    local = lam * products + mu * products.swapaxes(2, 4)
    laplace = np.einsum("caibi->cab", products)
    idx = np.arange(d)
    local[:, :, idx, :, idx] += mu * laplace[None]
    return local


def conduction_matrices(geometry: CellGeometry, conductivity: float) -> np.ndarray:
    """Element matrices of ``∫ k ∇N_a · ∇N_b``, shape (c, nu, 1, nu, 1)."""
    g = geometry.gradients
    c, q, nu, d = g.shape
    scaled = (np.sqrt(geometry.weights)[..., None, None] * g).transpose(0, 2, 1, 3)
    scaled = scaled.reshape(c, nu, q * d)
    local = conductivity * np.matmul(scaled, scaled.transpose(0, 2, 1))
    return local[:, :, None, :, None]


# -- global assembly --------------------------------------------------------------------
UNIQUE_RANGE_ENTRIES = 2_000_000
"""Node pairs sorted at once while the pattern is found: a sort of this many takes about
0.2 s, so Ctrl-C between two of them is acted on within a second (one sort of the 25.6 M
pairs of 400 000 hexahedra took 2.4 s)."""


def _unique_in_ranges(flat: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """``np.unique(flat, return_inverse=True)`` for the keys ``row * n + col``, row range
    by row range, about :data:`UNIQUE_RANGE_ENTRIES` keys at a time."""
    pieces = max(1, -(-len(flat) // UNIQUE_RANGE_ENTRIES))
    if pieces == 1:
        keys, inverse = np.unique(flat, return_inverse=True)
        return keys, inverse.ravel()
    bounds = np.linspace(0, n, pieces + 1).astype(np.int64) * n
    inverse = np.empty(len(flat), dtype=np.intp)
    found, offset = [], 0
    for low, high in itertools.pairwise(bounds):
        where = np.flatnonzero((flat >= low) & (flat < high))
        keys, local = np.unique(flat[where], return_inverse=True)
        inverse[where] = local.ravel() + offset
        offset += len(keys)
        found.append(keys)
    return np.concatenate(found), inverse


class BlockAssembler:
    """Sums element matrices into the global matrix of `d` DOFs per node.

    The pattern (every node pair that shares a cell) is found once; each call
    to :meth:`add` then adds a chunk of element matrices with ``np.bincount``.

    Parameters
    ----------
    cells : (m, nu) int ndarray
    n : int
        Number of nodes.
    d : int
        DOFs per node.
    """

    def __init__(self, cells: np.ndarray, n: int, d: int):
        m, nu = cells.shape
        flat = (np.repeat(cells, nu, axis=1).astype(np.int64) * n
                + np.tile(cells, (1, nu)).astype(np.int64)).ravel()
        keys, inverse = _unique_in_ranges(flat, n)
        self._inverse = inverse.reshape(m, nu * nu)
        self._columns = (keys % n).astype(np.intp)
        self._indptr = np.searchsorted(keys // n, np.arange(n + 1)).astype(np.intp)
        self._blocks = np.zeros((len(keys), d, d))
        self.n, self.d = n, d

    def add(self, cells: slice | np.ndarray, local: np.ndarray) -> None:
        """Add `local`, (c, nu, d, nu, d), the matrices of the cells `cells` (c of them)."""
        inverse = self._inverse[cells].ravel()
        size = len(self._blocks)
        for i in range(self.d):
            for j in range(self.d):
                self._blocks[:, i, j] += np.bincount(
                    inverse, weights=local[:, :, i, :, j].ravel(), minlength=size)

    def matrix(self) -> sp.csr_matrix:
        """The assembled (n d, n d) matrix."""
        size = self.n * self.d
        bsr = sp.bsr_matrix((self._blocks, self._columns, self._indptr), shape=(size, size))
        return bsr.tocsr()


def stiffness(mesh: Mesh, kernel: Callable[[CellGeometry], np.ndarray], d: int) -> sp.csr_matrix:
    """Assemble the global matrix of the element matrices `kernel(geometry)`.

    Parameters
    ----------
    mesh : Mesh
    kernel : callable
        Maps the :class:`CellGeometry` of a chunk of ``c`` cells to their
        (c, nu, d, nu, d) element matrices.
    d : int
        DOFs per node.

    Returns
    -------
    (n d, n d) scipy.sparse.csr_matrix
    """
    check_solvable_mesh(mesh)
    assembler = BlockAssembler(mesh.cells, mesh.n, d)
    for chunk in chunks(mesh.m, chunk_size(mesh, d)):
        assembler.add(chunk, kernel(cell_geometry(mesh, chunk)))
    return assembler.matrix()


# -- loads ------------------------------------------------------------------------------
def evaluate(value, x: np.ndarray, width: int, what: str) -> np.ndarray:
    """`value` (a constant or a callable of the (k, d) points) as a (k, width) array."""
    k = len(x)
    if callable(value):
        result = np.asarray(value(x.copy()), dtype=float)
        if result.shape == (k,) and width == 1:
            result = result[:, None]
        if result.shape != (k, width):
            raise ParameterError(f"{what}: the function returned shape {result.shape} for "
                                 f"{k} points, expected ({k}, {width})"
                                 + (f" or ({k},)" if width == 1 else ""))
    else:
        result = np.broadcast_to(np.asarray(value, dtype=float).reshape(-1), (k, width))
    if not np.isfinite(result).all():
        raise ParameterError(f"{what}: non-finite values")
    return result


def body_load(mesh: Mesh, value, width: int, cells: np.ndarray | None = None,
              what: str = "body force") -> np.ndarray:
    """``f[a, i] = ∫ N_a b_i dV`` over `cells` (default all), summed at the nodes.

    Parameters
    ----------
    mesh : Mesh
    value : (width,) array_like or callable
        The load per unit volume, or a function of the (k, d) points
        returning (k, width) values.
    width : int
        Components of the load.
    cells : (c,) int ndarray, optional
    what : str
        Label for error messages.

    Returns
    -------
    (n, width) float ndarray
    """
    cells = np.arange(mesh.m) if cells is None else np.asarray(cells)
    total = np.zeros((mesh.n, width))
    size = chunk_size(mesh)
    for start in range(0, len(cells), size):
        chunk = cells[start:start + size]
        geometry = cell_geometry(mesh, chunk)
        c, q = geometry.weights.shape
        b = evaluate(value, geometry.points.reshape(c * q, -1), width, what).reshape(c, q, width)
        local = np.einsum("cq,qa,cqi->cai", geometry.weights, geometry.values, b)
        nodes = mesh.cells[chunk].ravel()
        for i in range(width):
            total[:, i] += np.bincount(nodes, weights=local[:, :, i].ravel(), minlength=mesh.n)
    return total


@dataclass(frozen=True, eq=False)
class FacetGeometry:
    """Boundary facets and their quadrature.

    Attributes
    ----------
    facets : (f, k) int ndarray
        Node numbers of each facet.
    values : (q, k) float ndarray
        Facet shape functions at the reference points.
    weights : (f, q) float ndarray
        Quadrature weight times the facet's length or area element.
    points : (f, q, d) float ndarray
    normals : (f, q, d) float ndarray
        Outward unit normals.
    """

    facets: np.ndarray
    values: np.ndarray
    weights: np.ndarray
    points: np.ndarray
    normals: np.ndarray


def boundary_facets_in(mesh: Mesh, nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The boundary facets whose nodes are all in `nodes`, and their owner cells."""
    facets, owners = boundary_facets(mesh)
    member = np.zeros(mesh.n, dtype=bool)
    member[nodes] = True
    chosen = member[facets].all(axis=1)
    return facets[chosen], owners[chosen]


def facet_geometry(mesh: Mesh, facets: np.ndarray, owners: np.ndarray,
                   points_per_axis: int | None = None) -> FacetGeometry:
    """Quadrature on boundary facets (edges of 2D cells, faces of hexahedra).

    The facets are of the type :func:`~stitchmesh.fem.reference.facet_type`
    (``line``, ``line3``, ``quad``, ``quad8`` or ``quad9``), with their nodes
    in the columns of ``CellType.facets``; curved facets of cells with mid
    nodes are integrated on their curved geometry (normals and length or
    area element at each point). The default rule has the points per axis of
    the cell type (2 linear, 3 quadratic). The normals are made to point away
    from the owner cell's centroid, whatever the facet's node order.
    """
    x = mesh.points[facets]  # (f, k, d)
    centre = mesh.points[mesh.cells[owners]].mean(axis=1)
    if points_per_axis is None:
        points_per_axis = rule_points(mesh.cell_type)
    xi, w = gauss(mesh.dim - 1, points_per_axis)
    values, dn = shape_functions(facet_type(mesh.cell_type), xi)
    tangents = np.einsum("qka,faj->fqkj", dn, x)  # (f, q, dim - 1, d)
    if mesh.dim == 2:
        tangent = tangents[:, :, 0]
        size = np.linalg.norm(tangent, axis=-1)
        normals = np.stack([tangent[..., 1], -tangent[..., 0]], axis=-1) / size[..., None]
    else:
        area = np.cross(tangents[:, :, 0], tangents[:, :, 1])
        size = np.linalg.norm(area, axis=-1)
        normals = area / size[..., None]
    weights = size * w[None, :]
    outward = np.einsum("fqi,fi->f", normals, x.mean(axis=1) - centre)
    normals = normals * np.where(outward < 0, -1.0, 1.0)[:, None, None]
    points = np.einsum("qa,faj->fqj", values, x)
    return FacetGeometry(facets, values, weights, points, normals)


def facet_load(mesh: Mesh, geometry: FacetGeometry, density: np.ndarray) -> np.ndarray:
    """``f[a, i] = ∫ N_a t_i dS`` summed at the nodes.

    Parameters
    ----------
    mesh : Mesh
    geometry : FacetGeometry
    density : (f, q, width) float ndarray
        The load per unit length or area at each facet point.

    Returns
    -------
    (n, width) float ndarray
    """
    width = density.shape[-1]
    local = np.einsum("fq,qa,fqi->fai", geometry.weights, geometry.values, density)
    nodes = geometry.facets.ravel()
    total = np.zeros((mesh.n, width))
    for i in range(width):
        total[:, i] = np.bincount(nodes, weights=local[:, :, i].ravel(), minlength=mesh.n)
    return total
