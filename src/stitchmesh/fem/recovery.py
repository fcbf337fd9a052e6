"""Stresses and fluxes at the nodes, von Mises stress, and error norms.

Nodal stresses (and heat fluxes) come by default from superconvergent patch
recovery (``method="spr"``, :mod:`stitchmesh.fem.spr`). With
``method="average"`` they are the mean, over the cells that share a node, of
each cell's value at that node:

* linear cells (``quad``, ``hexahedron``): the values at the 2-point Gauss
  rule of the cell, extrapolated to its corners by the multilinear field
  through them (:func:`stitchmesh.fem.reference.extrapolation`);
* cells with mid nodes (``quad8``, ``quad9``, ``hexahedron20``,
  ``hexahedron27``): the values of the cell's own (polynomial) stress field
  evaluated at its nodes. On the Kirsch plate this is 3 to 4 times closer
  to the exact hoop stress at the hole than the bilinear extrapolation from
  the 2 x 2 Gauss (Barlow) points.

Stress tensors are stored in Voigt order
``xx, yy, zz, xy, yz, xz`` (the order ParaView reads a 6-component array as a
symmetric tensor), also in 2D: there ``zz`` is zero in plane stress and
``λ (ε_xx + ε_yy)`` in plane strain, and ``yz = xz = 0``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..cells import cell_type_info
from ..errors import ParameterError
from ..mesh import Mesh
from .assembly import cell_geometry, chunk_size, chunks
from .problem import Material, ThermalMaterial
from .reference import extrapolation, gauss
from .spr import patch_recovery, sample_points

__all__ = [
    "RECOVERIES",
    "VOIGT",
    "cell_fluxes",
    "cell_node_fluxes",
    "cell_node_stresses",
    "cell_stresses",
    "gauss_stresses",
    "l2_error",
    "nodal_fluxes",
    "nodal_stresses",
    "node_average",
    "von_mises",
]

VOIGT = ("xx", "yy", "zz", "xy", "yz", "xz")
"""The order of the six stress components."""

RECOVERIES = ("spr", "average")
"""Nodal stress (and flux) recoveries: superconvergent patch recovery, cell average."""


def _points(mesh: Mesh, at) -> np.ndarray:
    """The reference points `at` names: ``"gauss"`` (2-point rule), ``"nodes"``, an array."""
    if isinstance(at, str):
        if at == "nodes":
            return cell_type_info(mesh.cell_type).reference
        return gauss(mesh.dim, 2)[0]
    return np.asarray(at, dtype=float)


def _gradients(mesh: Mesh, values: np.ndarray, chunk, xi: np.ndarray) -> np.ndarray:
    """``∂v_i/∂x_j`` at the reference points `xi` (q, d) of the cells `chunk`: (c, q, k, d)."""
    geometry = cell_geometry(mesh, chunk, xi=xi)
    local = values[mesh.cells[chunk]]  # (c, nu, k)
    return np.einsum("cai,cqaj->cqij", local, geometry.gradients)


def _stresses(mesh: Mesh, material: Material, u: np.ndarray, at) -> np.ndarray:
    d = mesh.dim
    lam, mu = material.lame(d)
    xi = _points(mesh, at)
    out = np.zeros((mesh.m, len(xi), 6))
    for chunk in chunks(mesh.m, chunk_size(mesh)):
        grad = _gradients(mesh, u, chunk, xi)
        strain = 0.5 * (grad + grad.swapaxes(-1, -2))
        trace = np.einsum("...ii->...", strain)
        block = out[chunk]
        for k in range(d):
            block[..., k] = lam * trace + 2.0 * mu * strain[..., k, k]
        block[..., 3] = 2.0 * mu * strain[..., 0, 1]
        if d == 3:
            block[..., 4] = 2.0 * mu * strain[..., 1, 2]
            block[..., 5] = 2.0 * mu * strain[..., 0, 2]
        elif material.plane == "strain":
            block[..., 2] = lam * trace
    return out


def _fluxes(mesh: Mesh, material: ThermalMaterial, u: np.ndarray, at) -> np.ndarray:
    xi = _points(mesh, at)
    out = np.zeros((mesh.m, len(xi), mesh.dim))
    for chunk in chunks(mesh.m, chunk_size(mesh)):
        out[chunk] = -float(material.conductivity) * _gradients(mesh, u, chunk, xi)[:, :, 0, :]
    return out


def _linear(mesh: Mesh) -> bool:
    return cell_type_info(mesh.cell_type).order == 1


def _check_values(mesh: Mesh, values, width: int, what: str) -> np.ndarray:
    values = np.asarray(values, dtype=float)
    if width == 1 and values.shape == (mesh.n,):
        values = values[:, None]
    if values.shape != (mesh.n, width):
        raise ParameterError(f"{what}: expected shape ({mesh.n}, {width}), got {values.shape}")
    return values


def cell_stresses(mesh: Mesh, material: Material, displacement, xi) -> np.ndarray:
    """Each cell's stresses at the reference points `xi`, (q, d): (m, q, 6), Voigt order."""
    u = _check_values(mesh, displacement, mesh.dim, "displacement")
    return _stresses(mesh, material, u, np.asarray(xi, dtype=float))


def cell_fluxes(mesh: Mesh, material: ThermalMaterial, temperature, xi) -> np.ndarray:
    """Each cell's heat fluxes ``-k ∇u`` at the reference points `xi`, (q, d): (m, q, d)."""
    u = _check_values(mesh, temperature, 1, "temperature")
    return _fluxes(mesh, material, u, np.asarray(xi, dtype=float))


def gauss_stresses(mesh: Mesh, material: Material, displacement) -> np.ndarray:
    """Stresses at the 2-point Gauss rule of every cell.

    Parameters
    ----------
    mesh : Mesh
    material : Material
    displacement : (n, d) array_like of float

    Returns
    -------
    (m, q, 6) float ndarray
        Voigt order :data:`VOIGT`, ``q = 2^d`` points in the order of
        :func:`stitchmesh.fem.reference.gauss`.
    """
    u = _check_values(mesh, displacement, mesh.dim, "displacement")
    return _stresses(mesh, material, u, "gauss")


def cell_node_stresses(mesh: Mesh, material: Material, displacement) -> np.ndarray:
    """Each cell's stresses at its own nodes, before averaging: (m, nu, 6), Voigt order.

    Extrapolated from the 2-point Gauss rule for linear cells, evaluated at
    the nodes for cells with mid nodes (see the module's notes).
    """
    u = _check_values(mesh, displacement, mesh.dim, "displacement")
    if _linear(mesh):
        return _extrapolated(mesh, _stresses(mesh, material, u, "gauss"))
    return _stresses(mesh, material, u, "nodes")


def cell_node_fluxes(mesh: Mesh, material: ThermalMaterial, temperature) -> np.ndarray:
    """Each cell's heat fluxes at its own nodes, before averaging: (m, nu, d)."""
    u = _check_values(mesh, temperature, 1, "temperature")
    if _linear(mesh):
        return _extrapolated(mesh, _fluxes(mesh, material, u, "gauss"))
    return _fluxes(mesh, material, u, "nodes")


def _extrapolated(mesh: Mesh, at_points: np.ndarray) -> np.ndarray:
    return np.einsum("aq,mqk->mak", extrapolation(mesh.cell_type), at_points)


def node_average(mesh: Mesh, at_nodes: np.ndarray) -> np.ndarray:
    """The mean at each node of the values the cells that contain it give there.

    Parameters
    ----------
    mesh : Mesh
    at_nodes : (m, nu, k) float ndarray
        Values of each cell at its local nodes.

    Returns
    -------
    (n, k) float ndarray
    """
    nodes = mesh.cells.ravel()
    count = np.bincount(nodes, minlength=mesh.n).astype(float)
    total = np.stack([np.bincount(nodes, weights=at_nodes[:, :, k].ravel(), minlength=mesh.n)
                      for k in range(at_nodes.shape[-1])], axis=1)
    return total / count[:, None]


def _method(method: str) -> str:
    if method not in RECOVERIES:
        raise ParameterError(field="recovery", value=method,
                             expected=f"one of {', '.join(RECOVERIES)}")
    return method


def nodal_stresses(mesh: Mesh, material: Material, displacement,
                   method: str = "spr") -> np.ndarray:
    """Stresses at the nodes: (n, 6), Voigt order.

    ``method="spr"`` (default): superconvergent patch recovery
    (:func:`stitchmesh.fem.spr.patch_recovery`) from the stresses at the
    cells' superconvergent points. ``"average"``: the mean over the cells at
    each node of :func:`cell_node_stresses` (extrapolated from the Gauss
    points for linear cells, evaluated at the nodes for cells with mid nodes).
    """
    u = _check_values(mesh, displacement, mesh.dim, "displacement")

    def average():
        return node_average(mesh, cell_node_stresses(mesh, material, u))

    if _method(method) == "average":
        return average()
    samples = _stresses(mesh, material, u, sample_points(mesh.cell_type))
    return patch_recovery(mesh, samples, average)


def nodal_fluxes(mesh: Mesh, material: ThermalMaterial, temperature,
                 method: str = "spr") -> np.ndarray:
    """Heat fluxes at the nodes: (n, d) (recovered as :func:`nodal_stresses`)."""
    u = _check_values(mesh, temperature, 1, "temperature")

    def average():
        return node_average(mesh, cell_node_fluxes(mesh, material, u))

    if _method(method) == "average":
        return average()
    samples = _fluxes(mesh, material, u, sample_points(mesh.cell_type))
    return patch_recovery(mesh, samples, average)


def von_mises(stress) -> np.ndarray:
    """The von Mises equivalent stress of (..., 6) Voigt stresses: shape (...)."""
    s = np.asarray(stress, dtype=float)
    if s.shape[-1] != 6:
        raise ParameterError(f"stress: expected a last axis of 6 Voigt components, got {s.shape}")
    xx, yy, zz, xy, yz, xz = np.moveaxis(s, -1, 0)
    return np.sqrt(0.5 * ((xx - yy) ** 2 + (yy - zz) ** 2 + (zz - xx) ** 2)
                   + 3.0 * (xy ** 2 + yz ** 2 + xz ** 2))


def l2_error(mesh: Mesh, values, exact: Callable[[np.ndarray], np.ndarray],
             points_per_axis: int | None = None) -> tuple[float, float]:
    """The L2 norm of ``u_h - u`` for a nodal field `values` and an exact field `exact`.

    Parameters
    ----------
    mesh : Mesh
    values : (n,) or (n, k) array_like of float
        Nodal values of the finite element field ``u_h``.
    exact : callable
        Maps (p, d) points to (p, k) (or (p,)) exact values.
    points_per_axis : int, optional
        Gauss points per axis of the rule (default 3 for linear cells, exact
        for the square of a multilinear field, and 4 for cells with mid
        nodes).

    Returns
    -------
    error : float
        ``||u_h - u||_L2``.
    norm : float
        ``||u||_L2``, to form the relative error.
    """
    values = np.asarray(values, dtype=float)
    if values.ndim == 1:
        values = values[:, None]
    if values.shape[0] != mesh.n:
        raise ParameterError(f"values: expected {mesh.n} rows, got shape {values.shape}")
    if points_per_axis is None:
        points_per_axis = 3 if _linear(mesh) else 4
    error = norm = 0.0
    for chunk in chunks(mesh.m, chunk_size(mesh)):
        geometry = cell_geometry(mesh, chunk, points_per_axis)
        approx = np.einsum("qa,cak->cqk", geometry.values, values[mesh.cells[chunk]])
        c, q, d = geometry.points.shape
        reference = np.asarray(exact(geometry.points.reshape(c * q, d)), dtype=float)
        reference = reference.reshape(c, q, -1)
        error += float(np.einsum("cq,cqk->", geometry.weights, (approx - reference) ** 2))
        norm += float(np.einsum("cq,cqk->", geometry.weights, reference ** 2))
    return float(np.sqrt(error)), float(np.sqrt(norm))
