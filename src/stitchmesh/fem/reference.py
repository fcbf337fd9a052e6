"""Reference cells: Gauss-Legendre rules and shape functions in VTK order.

Every rule and shape function here lives on the unit reference cell ``[0, 1]^d``
of :mod:`stitchmesh.cells` (``reference`` gives the node coordinates), so the
local node order is the mesh's own (VTK/meshio) and no permutation is needed
anywhere in the solver.

Linear cells (``line``, ``quad``, ``hexahedron``): node ``a`` with reference
corner ``r_a`` has the shape function ``N_a(ξ) = prod_k (r_ak ξ_k + (1 - r_ak)(1 - ξ_k))``.
Cells with mid nodes (``line3``, ``quad8``, ``quad9``, ``hexahedron20``,
``hexahedron27``) take their nodal bases from :func:`stitchmesh.cells.shape_functions`
and :func:`stitchmesh.cells.shape_gradients` (serendipity for ``quad8`` and
``hexahedron20``, tensor-product Lagrange for the others).

The Gauss rule of a cell type (:func:`points_per_axis`) has 2 points per axis
for linear cells and 3 for quadratic ones: the stiffness of a cell whose map
is affine is then integrated exactly (degree 2 and 4 per variable), and so
is, on the bilinear/trilinear maps of straight-sided cells, every term a
patch test with a linear (linear cells) or quadratic (Lagrange cells)
displacement needs.
"""

from __future__ import annotations

from functools import cache

import numpy as np

from ..cells import FACET_TYPES, cell_type_info
from ..cells import shape_functions as _cell_values
from ..cells import shape_gradients as _cell_gradients
from ..errors import ParameterError

__all__ = [
    "FACET_TYPES",
    "SOLID_TYPES",
    "extrapolation",
    "facet_type",
    "gauss",
    "points_per_axis",
    "shape_functions",
]

_LINEAR = ("line", "quad", "hexahedron")
_SUPPORTED = (*_LINEAR, "line3", "quad8", "quad9", "hexahedron20", "hexahedron27")

SOLID_TYPES: dict[str, int] = {
    "quad": 2, "quad8": 2, "quad9": 2,
    "hexahedron": 3, "hexahedron20": 3, "hexahedron27": 3,
}
"""The cell types the solver takes, with the space dimension their points must have."""


@cache
def _gauss_1d(count: int) -> tuple[np.ndarray, np.ndarray]:
    points, weights = np.polynomial.legendre.leggauss(count)
    return 0.5 * (points + 1.0), 0.5 * weights


def gauss(dim: int, points_per_axis: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """The tensor-product Gauss-Legendre rule on ``[0, 1]^dim``.

    Parameters
    ----------
    dim : int
        1, 2 or 3.
    points_per_axis : int
        Points along each axis; the rule integrates polynomials of degree
        ``2 points_per_axis - 1`` in each variable exactly.

    Returns
    -------
    points : (q, dim) float ndarray
        ``q = points_per_axis ** dim`` points, the first axis fastest.
    weights : (q,) float ndarray
        They sum to 1, the measure of the reference cell.
    """
    if dim not in (1, 2, 3):
        raise ParameterError(f"dim: expected 1, 2 or 3, got {dim!r}")
    if not isinstance(points_per_axis, int | np.integer) or points_per_axis < 1:
        raise ParameterError(field="points_per_axis", value=points_per_axis,
                             expected="a positive integer")
    nodes, weights = _gauss_1d(int(points_per_axis))
    grids = np.meshgrid(*([nodes] * dim), indexing="ij")
    points = np.stack([g.ravel(order="F") for g in grids], axis=1)
    products = np.meshgrid(*([weights] * dim), indexing="ij")
    return points, np.prod([w.ravel(order="F") for w in products], axis=0)


def _check_type(cell_type: str) -> None:
    if cell_type not in _SUPPORTED:
        raise ParameterError(f"cell_type: expected one of {list(_SUPPORTED)}, got {cell_type!r}")


def points_per_axis(cell_type: str) -> int:
    """Gauss points per reference axis of the stiffness and load rules of `cell_type`.

    2 for the linear cells (2 x 2, 2 x 2 x 2), 3 for cells with mid nodes
    (3 x 3, 3 x 3 x 3; 3 points on their ``line3``, ``quad8`` and ``quad9`` facets).
    """
    _check_type(cell_type)
    return 2 if cell_type_info(cell_type).order == 1 else 3


def facet_type(cell_type: str) -> str:
    """The cell type of the facets of `cell_type` (``"line3"`` for ``"quad8"``, ...)."""
    if cell_type not in FACET_TYPES:
        raise ParameterError(f"cell_type: expected one of {list(FACET_TYPES)}, got {cell_type!r}")
    return FACET_TYPES[cell_type]


def shape_functions(cell_type: str, xi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Values and reference gradients of the shape functions of `cell_type` at `xi`.

    Parameters
    ----------
    cell_type : {"line", "quad", "hexahedron", "line3", "quad8", "quad9", \
"hexahedron20", "hexahedron27"}
    xi : (q, d) array_like of float
        Points of the reference cell ``[0, 1]^d``.

    Returns
    -------
    values : (q, nu) float ndarray
        ``N_a(ξ_g)``, in the cell's local node order.
    gradients : (q, d, nu) float ndarray
        ``dN_a / dξ_k`` at each point, as :func:`stitchmesh.cells.shape_gradients`
        gives them.
    """
    _check_type(cell_type)
    nodes = cell_type_info(cell_type).reference  # (nu, d)
    xi = np.asarray(xi, dtype=float)
    if xi.ndim != 2 or xi.shape[1] != nodes.shape[1]:
        raise ParameterError(f"xi: expected shape (q, {nodes.shape[1]}), got {xi.shape}")
    if cell_type not in _LINEAR:
        return _cell_values(cell_type, xi), _cell_gradients(cell_type, xi)
    factors = np.where(nodes[None] == 1.0, xi[:, None, :], 1.0 - xi[:, None, :])
    signs = 2.0 * nodes - 1.0  # d/dξ of each factor
    values = factors.prod(axis=2)
    d = nodes.shape[1]
    gradients = np.empty((len(xi), d, len(nodes)))
    for k in range(d):
        others = np.delete(factors, k, axis=2).prod(axis=2)
        gradients[:, k, :] = signs[None, :, k] * others
    return values, gradients


@cache
def extrapolation(cell_type: str) -> np.ndarray:
    """The matrix that extrapolates values at the 2-point Gauss rule to the nodes.

    The values at the ``2^d`` points of :func:`gauss` ``(d, 2)`` define a unique
    multilinear (bilinear, trilinear) field on the reference cell; row ``a``
    of the matrix gives its value at node ``a``. For linear cells this is
    ``E = inv(N(ξ_g))``; for cells with mid nodes the same field is evaluated
    at the corners, the mid-edge nodes and the centres. (For quadratic cells
    the 2-point Gauss points are the Barlow points, where the stresses of the
    displacement solution are most accurate.)

    Returns
    -------
    (nu, q) float ndarray, read-only
        ``nodal = E @ at_points``, with the points in the order of
        :func:`gauss` ``(d, 2)``.
    """
    info = cell_type_info(cell_type)
    points, _ = gauss(info.dim, 2)
    values, _ = shape_functions(info.linear, points)
    matrix = np.linalg.inv(values)
    if info.order != 1:
        corners, _ = shape_functions(info.linear, info.reference)
        matrix = corners @ matrix
    matrix.setflags(write=False)
    return matrix
