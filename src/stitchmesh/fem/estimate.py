"""The Zienkiewicz-Zhu error estimate: the energy norm of recovered minus computed stresses.

The recovered nodal stresses ``σ*`` (:func:`stitchmesh.fem.recovery.nodal_stresses`,
superconvergent patch recovery by default) are interpolated over each cell by
its own shape functions; the estimate of the error of cell ``e`` is::

    η_e² = ∫_e (σ* - σ_h) : C⁻¹ : (σ* - σ_h) dV

with ``C⁻¹`` the isotropic 3D compliance on all six Voigt components (right for
plane strain, where ``σ_zz = ν (σ_xx + σ_yy)`` in both fields, and for plane
stress, where ``σ_zz = 0``), times the thickness in 2D. For heat conduction the
same with fluxes and ``1 / k``. The total is ``η = (Σ η_e²)^½``; the relative
estimate is ``η / (‖u_h‖² + η²)^½`` with ``‖u_h‖² = ∫ σ_h : C⁻¹ : σ_h``
(Zienkiewicz and Zhu's percentage error). :func:`energy_error` gives the true
error ``‖σ - σ_h‖`` in the same norm from an exact stress field; the ratio
``η / ‖σ - σ_h‖`` is the effectivity index (1 is a perfect estimate).

Integrals use the Gauss rule with 3 points per axis for linear cells and 4 for
cells with mid nodes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..cells import cell_type_info
from ..mesh import Mesh
from .assembly import cell_geometry, chunk_size, chunks
from .problem import Material, ThermalMaterial
from .recovery import cell_fluxes, cell_stresses
from .reference import gauss

__all__ = ["ErrorEstimate", "energy_error", "zz_estimate"]


@dataclass(frozen=True, eq=False)
class ErrorEstimate:
    """The Zienkiewicz-Zhu estimate of a solution's error in the energy norm.

    Attributes
    ----------
    cell_errors : (m,) float ndarray
        ``η_e`` of every cell.
    error : float
        ``η``, the estimated energy norm of the error over the whole mesh.
    norm : float
        ``‖u_h‖``, the energy norm of the computed field.
    """

    cell_errors: np.ndarray
    error: float
    norm: float

    @property
    def relative(self) -> float:
        """``η / (‖u_h‖² + η²)^½``, in [0, 1): 0.05 means 5 %."""
        total = np.hypot(self.norm, self.error)
        return float(self.error / total) if total > 0 else 0.0

    def to_dict(self) -> dict:
        """``{"error_estimate": relative, "estimated_error": η, "energy_norm": ‖u_h‖}``."""
        return {"error_estimate": self.relative, "estimated_error": float(self.error),
                "energy_norm": float(self.norm)}


def _rule(mesh: Mesh) -> int:
    return 3 if cell_type_info(mesh.cell_type).order == 1 else 4


def _energy_density(material, difference: np.ndarray) -> np.ndarray:
    """``s : C⁻¹ : s`` of (..., 6) Voigt stresses, or ``q·q / k`` of (..., d) fluxes."""
    if isinstance(material, ThermalMaterial):
        return np.einsum("...i,...i->...", difference, difference) / float(material.conductivity)
    E, nu = float(material.E), float(material.nu)
    s = difference
    squares = np.einsum("...i,...i->...", s[..., :3], s[..., :3]) + 2.0 * np.einsum(
        "...i,...i->...", s[..., 3:], s[..., 3:])
    trace = s[..., 0] + s[..., 1] + s[..., 2]
    return ((1.0 + nu) * squares - nu * trace ** 2) / E


def _computed(mesh: Mesh, material, values, xi) -> np.ndarray:
    if isinstance(material, ThermalMaterial):
        return cell_fluxes(mesh, material, values, xi)
    return cell_stresses(mesh, material, values, xi)


def _cell_integrals(mesh: Mesh, material, values, other) -> tuple[np.ndarray, np.ndarray]:
    """Per cell, ``∫ (f - f_h) C⁻¹ (f - f_h)`` and ``∫ f_h C⁻¹ f_h``; `other(geometry,
    chunk)` gives ``f`` at the rule's points, (c, q, k)."""
    xi, _ = gauss(mesh.dim, _rule(mesh))
    computed = _computed(mesh, material, values, xi)
    errors = np.zeros(mesh.m)
    norms = np.zeros(mesh.m)
    scale = material.scale(mesh.dim)
    for chunk in chunks(mesh.m, chunk_size(mesh)):
        geometry = cell_geometry(mesh, chunk, _rule(mesh))
        here = computed[chunk]
        errors[chunk] = scale * np.einsum(
            "cq,cq->c", geometry.weights, _energy_density(material, other(geometry, chunk) - here))
        norms[chunk] = scale * np.einsum("cq,cq->c", geometry.weights,
                                         _energy_density(material, here))
    return errors, norms


def zz_estimate(mesh: Mesh, material: Material | ThermalMaterial, values,
                recovered) -> ErrorEstimate:
    """The Zienkiewicz-Zhu error estimate of a solution.

    Parameters
    ----------
    mesh : Mesh
    material : Material or ThermalMaterial
    values : (n, d) or (n,) array_like of float
        Displacements (elasticity) or temperatures (heat).
    recovered : (n, 6) or (n, d) array_like of float
        Recovered nodal stresses (Voigt order) or heat fluxes.

    Returns
    -------
    ErrorEstimate
    """
    recovered = np.asarray(recovered, dtype=float)
    width = mesh.dim if isinstance(material, ThermalMaterial) else 6
    if recovered.shape != (mesh.n, width):
        raise ValueError(f"recovered: expected shape ({mesh.n}, {width}), got {recovered.shape}")

    def interpolated(geometry, chunk):
        return np.einsum("qa,cak->cqk", geometry.values, recovered[mesh.cells[chunk]])

    errors, norms = _cell_integrals(mesh, material, values, interpolated)
    return ErrorEstimate(np.sqrt(errors), float(np.sqrt(errors.sum())),
                         float(np.sqrt(norms.sum())))


def energy_error(mesh: Mesh, material: Material | ThermalMaterial, values,
                 exact: Callable[[np.ndarray], np.ndarray]) -> tuple[float, float]:
    """The true error ``‖σ - σ_h‖`` in the energy norm, and ``‖u_h‖``.

    Parameters
    ----------
    mesh, material, values
        As for :func:`zz_estimate`.
    exact : callable
        Maps (p, d) points to the exact (p, 6) Voigt stresses (or (p, d) fluxes).

    Returns
    -------
    error, norm : float
    """
    def reference(geometry, chunk):
        c, q, d = geometry.points.shape
        return np.asarray(exact(geometry.points.reshape(c * q, d)), dtype=float).reshape(c, q, -1)

    errors, norms = _cell_integrals(mesh, material, values, reference)
    return float(np.sqrt(errors.sum())), float(np.sqrt(norms.sum()))
