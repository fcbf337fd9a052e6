"""Superconvergent patch recovery (Zienkiewicz and Zhu, 1992) of nodal stresses and fluxes.

A *patch* is the set of cells around one vertex (corner node) ``a`` of the
mesh. The values of a field sampled at the superconvergent points of those
cells (the centre of linear cells, the 2-point Gauss rule of cells with mid
nodes) are fitted, component by component and in the least-squares sense, by
one polynomial ``σ*(x) = P((x - x_a) / h_a) c_a`` (linear for linear cells,
biquadratic or triquadratic for cells with mid nodes; ``h_a`` the patch's radius, so
the fit is well conditioned at any scale). Each node then takes:

* an interior vertex: the value of its own patch's polynomial;
* every other node (boundary vertices, mid nodes, centres): the mean of the
  polynomials of the patches of the *interior* vertices whose cells contain
  it, evaluated there (Zienkiewicz and Zhu's treatment of boundary nodes: a
  boundary patch, sampled on one side only, is not used while an interior one
  reaches the node);
* a node that no interior patch reaches (a mesh one cell thick): the mean of
  the polynomials of the valid patches of boundary vertices containing it;
* a node no valid patch reaches: the value of the fallback (the average of
  the cells' extrapolated values).

A patch is valid when its normal matrix, scaled to a unit diagonal, is well
conditioned (reciprocal condition above :data:`RCOND`): it has enough sample points, not all on a
line or a plane. Everything is vectorized: the normal matrices of all patches
are summed block by block of cells (``np.add.reduceat`` over the cells'
corners sorted by vertex), solved as one batch, and evaluated at all (patch,
node) pairs, found by one sparse product, block by block.

A field in the span of the patch polynomial (a linear field sampled on linear
cells, a quadratic one on cells with mid nodes) is recovered exactly at every
node, boundary nodes included.
"""

from __future__ import annotations

from functools import cache

import numpy as np
import scipy.sparse as sp

from ..cells import cell_type_info
from ..mesh import Mesh
from ..topology import boundary_nodes, node_cell_incidence
from .assembly import chunks
from .reference import gauss, shape_functions

__all__ = ["RCOND", "patch_basis", "patch_recovery", "sample_points"]

_BLOCK = 1 << 22
"""Floats of the temporary arrays of one block of cells or (patch, node) pairs."""

RCOND = 1e-8
"""Smallest reciprocal condition number (smallest over largest eigenvalue) of a
patch's normal matrix for the patch to be used."""


@cache
def sample_points(cell_type: str) -> np.ndarray:
    """The superconvergent sampling points of `cell_type` on ``[0, 1]^d``: (s, d) float.

    The centre for linear cells, the 2-point Gauss rule (``2^d`` points, order
    of :func:`stitchmesh.fem.reference.gauss`) for cells with mid nodes.
    """
    info = cell_type_info(cell_type)
    if info.order == 1:
        points = np.full((1, info.dim), 0.5)
    else:
        points, _ = gauss(info.dim, 2)
    points.setflags(write=False)
    return points


@cache
def patch_basis(cell_type: str) -> np.ndarray:
    """Exponents of the monomials of the patch polynomial: (t, d) int.

    Complete of degree 1 for linear cells (``1, x, y(, z)``, sampled at the
    cell centres), of degree 2 in each variable for cells with mid nodes
    (biquadratic, 9 terms; triquadratic, 27 terms; sampled at the 2-point
    Gauss rule: Zienkiewicz and Zhu's choice for Lagrange cells, used for the
    serendipity ones too).
    """
    info = cell_type_info(cell_type)
    d, degree = info.dim, info.order
    grids = np.meshgrid(*([np.arange(degree + 1)] * d), indexing="ij")
    exponents = np.stack([g.ravel() for g in grids], axis=1)
    if degree == 1:
        exponents = exponents[exponents.sum(axis=1) <= 1]
    order = np.lexsort((*exponents.T[::-1], exponents.sum(axis=1)))
    exponents = exponents[order]
    exponents.setflags(write=False)
    return exponents


def _monomials(z: np.ndarray, exponents: np.ndarray) -> np.ndarray:
    """``prod_k z_k^e_tk``: (..., d) points, (t, d) exponents -> (..., t).

    The powers of each coordinate are formed by repeated products and picked
    by index (``**`` with an integer array is many times slower).
    """
    degree = int(exponents.max())
    powers = np.empty((*z.shape, degree + 1))
    powers[..., 0] = 1.0
    for e in range(1, degree + 1):
        powers[..., e] = powers[..., e - 1] * z
    out = powers[..., 0, exponents[:, 0]]
    for k in range(1, z.shape[-1]):
        out = out * powers[..., k, exponents[:, k]]
    return out


def _radii(mesh: Mesh, corners: int) -> np.ndarray:
    """Per vertex, the largest distance to a corner of its cells (n,); 0 off vertices."""
    radius = np.zeros(mesh.n)
    for chunk in chunks(mesh.m, max(1, _BLOCK // (corners * corners * mesh.dim))):
        x = mesh.points[mesh.cells[chunk, :corners]]  # (cells, c, d)
        spans = np.linalg.norm(x[:, :, None, :] - x[:, None, :, :], axis=-1).max(axis=2)
        np.maximum.at(radius, mesh.cells[chunk, :corners].ravel(), spans.ravel())
    return radius


def patch_recovery(mesh: Mesh, values: np.ndarray, fallback,
                   points: np.ndarray | None = None) -> np.ndarray:
    """Recover nodal values from values at the superconvergent points of the cells.

    Parameters
    ----------
    mesh : Mesh
        Quads in the plane or hexahedra, linear or with mid nodes.
    values : (m, s, k) float ndarray
        The field at the points :func:`sample_points` of each cell.
    fallback : callable
        Called without arguments, only if some node is reached by no valid
        patch (see the module's notes); returns (n, k) values for them.
    points : (m, s, d) float ndarray, optional
        The physical coordinates of the sample points (computed when not given).

    Returns
    -------
    (n, k) float ndarray
    """
    info = cell_type_info(mesh.cell_type)
    nc = info.corners
    xi = sample_points(mesh.cell_type)
    values = np.asarray(values, dtype=float)
    m, s, k = values.shape
    if (m, s) != (mesh.m, len(xi)):
        raise ValueError(f"values: expected shape ({mesh.m}, {len(xi)}, k), got {values.shape}")
    if points is None:
        n_values, _ = shape_functions(mesh.cell_type, xi)
        points = np.einsum("sa,mad->msd", n_values, mesh.points[mesh.cells])
    exponents = patch_basis(mesh.cell_type)
    t = len(exponents)
    radius = _radii(mesh, nc)

    # normal equations of every patch: sum over its (cell, sample) of P^T P and P^T v
    vertex = np.flatnonzero(np.bincount(mesh.cells[:, :nc].ravel(), minlength=mesh.n))
    slot = np.full(mesh.n, -1)
    slot[vertex] = np.arange(len(vertex))
    normal = np.zeros((len(vertex), t, t))
    rhs = np.zeros((len(vertex), t, k))
    for chunk in chunks(m, max(1, _BLOCK // (nc * s * t * max(t, k)))):
        cell = np.repeat(np.arange(chunk.start, chunk.stop), nc)
        owner = mesh.cells[chunk, :nc].ravel()
        order = np.argsort(owner, kind="stable")  # (cell, corner) pairs grouped by vertex
        cell, owner = cell[order], owner[order]
        z = (points[cell] - mesh.points[owner][:, None, :]) / radius[owner][:, None, None]
        basis = _monomials(z, exponents)  # (p, s, t)
        first = np.flatnonzero(np.r_[True, np.diff(owner) != 0])
        where = slot[owner[first]]
        normal[where] += np.add.reduceat(np.einsum("psi,psj->pij", basis, basis), first, axis=0)
        rhs[where] += np.add.reduceat(np.einsum("psi,psk->pik", basis, values[cell]), first,
                                      axis=0)
    # equilibrated (unit diagonal) normal matrices: their condition is the patch's own
    diagonal = np.sqrt(np.einsum("vii->vi", normal))
    diagonal[diagonal == 0.0] = 1.0
    normal /= diagonal[:, :, None] * diagonal[:, None, :]
    good = np.zeros(len(vertex), dtype=bool)
    coefficients = np.zeros((mesh.n, t, k))
    for block in chunks(len(vertex), max(1, _BLOCK // (t * max(t, k)))):  # a few at a time:
        eig = np.linalg.eigvalsh(normal[block])  # a signal waits for the end of a call
        good[block] = eig[:, 0] > RCOND * eig[:, -1]
        where = np.arange(block.start, block.stop)[good[block]]
        scaled = np.linalg.solve(normal[where], rhs[where] / diagonal[where][:, :, None])
        coefficients[vertex[where]] = scaled / diagonal[where][:, :, None]
    valid = np.zeros(mesh.n, dtype=bool)
    valid[vertex[good]] = True
    interior = valid.copy()
    interior[boundary_nodes(mesh)] = False

    # (patch vertex a, node b) pairs: b is a node of a cell of a's patch
    corner_incidence = sp.csr_matrix(
        (np.ones(m * nc), (mesh.cells[:, :nc].ravel(), np.repeat(np.arange(m), nc))),
        shape=(mesh.n, m))
    pairs = (corner_incidence @ node_cell_incidence(mesh).T.astype(float)).tocoo()
    a, b = pairs.row, pairs.col
    keep = valid[a]
    a, b = a[keep], b[keep]
    own = (a == b) & interior[a]
    has_own = np.bincount(b[own], minlength=mesh.n) > 0
    inner = interior[a] & ~has_own[b]
    has_inner = np.bincount(b[inner], minlength=mesh.n) > 0
    outer = ~has_own[b] & ~has_inner[b]
    chosen = own | inner | outer
    a, b = a[chosen], b[chosen]
    total = np.zeros((mesh.n, k))
    for block in chunks(len(a), max(1, _BLOCK // (t * k))):
        pa, pb = a[block], b[block]
        z = (mesh.points[pb] - mesh.points[pa]) / radius[pa][:, None]
        at_nodes = np.einsum("pt,ptk->pk", _monomials(z, exponents), coefficients[pa])
        for j in range(k):
            total[:, j] += np.bincount(pb, weights=at_nodes[:, j], minlength=mesh.n)
    count = np.bincount(b, minlength=mesh.n).astype(float)
    reached = count > 0
    if reached.all():
        return total / count[:, None]
    out = np.array(fallback(), dtype=float)
    out[reached] = total[reached] / count[reached, None]
    return out
