"""Assemble and solve a linear elastic or heat conduction problem on a stitchmesh mesh."""

from __future__ import annotations

import time
from contextlib import nullcontext
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..errors import FieldError, ParameterError, ParameterTypeError
from ..mesh import Mesh
from .assembly import (
    body_load,
    check_solvable_mesh,
    conduction_matrices,
    elasticity_matrices,
    facet_load,
    stiffness,
)
from .constraints import check_held, prescribed_dofs
from .estimate import ErrorEstimate, zz_estimate
from .problem import (
    ELASTIC_LOADS,
    THERMAL_LOADS,
    BodyForce,
    Material,
    Source,
    ThermalMaterial,
    set_cells,
)
from .recovery import nodal_fluxes, nodal_stresses, von_mises
from .solvers import SolverReport, solve_system

__all__ = ["Solution", "System", "assemble_system", "solve"]


@dataclass(frozen=True, eq=False)
class System:
    """The assembled system before the supports are applied.

    Attributes
    ----------
    mesh : Mesh
    material : Material or ThermalMaterial
    dofs_per_node : int
        ``d`` (the space dimension) for elasticity, 1 for heat; DOF
        ``d a + i`` is component ``i`` of node ``a``.
    matrix : (N, N) scipy.sparse.csr_matrix
        The stiffness (or conductivity) matrix of all ``N = d n`` DOFs.
    rhs : (N,) float ndarray
        The load vector.
    fixed : (k,) int ndarray
        The DOFs the supports prescribe, increasing.
    fixed_values : (k,) float ndarray
        Their values.
    assembly_seconds : float
    """

    mesh: Mesh
    material: Material | ThermalMaterial
    dofs_per_node: int
    matrix: sp.csr_matrix
    rhs: np.ndarray
    fixed: np.ndarray
    fixed_values: np.ndarray
    assembly_seconds: float

    @property
    def free(self) -> np.ndarray:
        """The DOFs that are not prescribed, increasing: (N - k,) int ndarray."""
        mask = np.ones(len(self.rhs), dtype=bool)
        mask[self.fixed] = False
        return np.flatnonzero(mask)

    def reduced(self) -> tuple[sp.csr_matrix, np.ndarray]:
        """The system of the free DOFs, in their order: ``K_ff`` and ``f_f - K_fc u_c``.

        Removing rows and columns never widens the band.
        """
        free = self.free
        lifted = self.rhs - self.matrix[:, self.fixed] @ self.fixed_values
        return self.matrix[free][:, free].tocsr(), lifted[free]

    def expand(self, free_values: np.ndarray) -> np.ndarray:
        """All DOF values from the free ones: (N,) float ndarray."""
        full = np.empty(len(self.rhs))
        full[self.fixed] = self.fixed_values
        full[self.free] = free_values
        return full


def _labels(labels, count: int, default: str) -> list[str]:
    if labels is None:
        return [f"{default}[{k}]" for k in range(count)]
    labels = list(labels)
    if len(labels) != count:
        raise ParameterError(f"labels: expected {count} labels, got {len(labels)}")
    return labels


def assemble_system(mesh: Mesh, material, supports=(), loads=(), *,
                    support_labels=None, load_labels=None) -> System:
    """Assemble the matrix and load vector and collect the prescribed DOFs.

    Parameters
    ----------
    mesh : Mesh
        Quads in the plane (plane strain, plane stress, 2D heat) or hexahedra:
        ``quad``, ``quad8``, ``quad9``, ``hexahedron``, ``hexahedron20``,
        ``hexahedron27``.
    material : Material or ThermalMaterial
        Decides the problem: elasticity or heat conduction.
    supports : sequence of Support or Symmetry
    loads : sequence of Traction, Pressure, BodyForce (elasticity) or Flux,
        Source (heat)
    support_labels, load_labels : sequence of str, optional
        How errors name each item (default ``supports[0]``, ``loads[0]``, ...).

    Returns
    -------
    System

    Raises
    ------
    FieldError
        A ``ValueError`` naming the item and field at fault: an unknown set,
        a set without boundary facets for a surface load, a bad value, a load
        of the wrong kind for the material; a
        :class:`~stitchmesh.errors.ConflictingSupportsError` for two supports
        that give one DOF different values.
    """
    began = time.perf_counter()
    check_solvable_mesh(mesh)
    if isinstance(material, Material):
        thermal, dofs, allowed = False, mesh.dim, ELASTIC_LOADS
    elif isinstance(material, ThermalMaterial):
        thermal, dofs, allowed = True, 1, THERMAL_LOADS
    else:
        raise ParameterTypeError(f"material: expected a Material or ThermalMaterial, got "
                                 f"{type(material).__name__}")
    material.check()
    supports, loads = list(supports), list(loads)
    support_items = _labels(support_labels, len(supports), "supports")
    load_items = _labels(load_labels, len(loads), "loads")
    scale = material.scale(mesh.dim)

    fixed, fixed_values = prescribed_dofs(mesh, supports, support_items, dofs)

    rhs = np.zeros((mesh.n, dofs))
    for item, load in zip(load_items, loads, strict=True):
        if not isinstance(load, allowed):
            kinds = ", ".join(k.__name__ for k in allowed)
            problem = "a heat conduction" if thermal else "an elasticity"
            raise FieldError(item, "type", f"{problem} problem takes {kinds}, got "
                                           f"{type(load).__name__}")
        if isinstance(load, BodyForce | Source):
            cells = set_cells(mesh, load.cells, item)
            value = load.value if callable(load.value) else _constant(load.value, dofs, item)
            try:
                rhs += body_load(mesh, value, dofs, cells)
            except ValueError as error:
                raise FieldError(item, "value", str(error)) from None
        else:
            geometry, density = load.density(mesh, item)
            rhs += facet_load(mesh, geometry, density)

    if thermal:
        k = float(material.conductivity)
        matrix = stiffness(mesh, lambda g: conduction_matrices(g, k), 1)
    else:
        lam, mu = material.lame(mesh.dim)
        matrix = stiffness(mesh, lambda g: elasticity_matrices(g, lam, mu), mesh.dim)
    if scale != 1.0:
        matrix = matrix * scale
        rhs = rhs * scale
    return System(mesh, material, dofs, matrix.tocsr(), rhs.ravel(), fixed, fixed_values,
                  time.perf_counter() - began)


def _constant(value, width: int, item: str) -> np.ndarray:
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        array = None
    if array is None or array.size != width or array.ndim > 1 or not np.isfinite(array).all():
        raise FieldError(item, "value", f"expected {width} finite number(s) or a function of "
                                        f"the points, got {value!r}")
    return array.reshape(width)


@dataclass(frozen=True, eq=False)
class Solution:
    """The solution of :func:`solve`.

    Attributes
    ----------
    mesh : Mesh
    material : Material or ThermalMaterial
    values : (n, d) or (n,) float ndarray
        Displacements (elasticity) or temperatures (heat) at the nodes.
    reactions : (n, d) or (n,) float ndarray
        ``K u - f``: the forces (or heat flows) the supports exert, zero at
        free DOFs up to round-off.
    stress : (n, 6) float ndarray or None
        Nodal stresses (Voigt order ``xx, yy, zz, xy, yz, xz``), elasticity only.
    von_mises : (n,) float ndarray or None
    flux : (n, d) float ndarray or None
        Nodal heat fluxes ``-k ∇u``, heat only.
    report : SolverReport
    assembly_seconds, recovery_seconds : float
    estimate : ErrorEstimate or None
        The Zienkiewicz-Zhu error estimate (:mod:`.estimate`) of the recovered
        stresses (fluxes).
    recovery : str
        How the nodal stresses were recovered (``"spr"`` or ``"average"``).
    """

    mesh: Mesh
    material: Material | ThermalMaterial
    values: np.ndarray
    reactions: np.ndarray
    stress: np.ndarray | None
    von_mises: np.ndarray | None
    flux: np.ndarray | None
    report: SolverReport
    assembly_seconds: float
    recovery_seconds: float
    estimate: ErrorEstimate | None = None
    recovery: str = "spr"

    @property
    def kind(self) -> str:
        """``"elasticity"`` or ``"heat"``."""
        return "heat" if isinstance(self.material, ThermalMaterial) else "elasticity"

    @property
    def displacement(self) -> np.ndarray:
        """(n, d) nodal displacements (elasticity only)."""
        if self.kind != "elasticity":
            raise AttributeError("displacement: this is a heat conduction solution "
                                 "(see .temperature)")
        return self.values

    @property
    def temperature(self) -> np.ndarray:
        """(n,) nodal temperatures (heat only)."""
        if self.kind != "heat":
            raise AttributeError("temperature: this is an elasticity solution "
                                 "(see .displacement)")
        return self.values

    def summary(self) -> dict:
        """Plain values for reports (what ``stitchmesh solve --json`` prints).

        Keys: ``kind``, ``n``, ``m``, ``solver``, ``dofs``, ``half_bandwidth``,
        ``band_bytes``, ``factor_bytes``, ``assembly_seconds``,
        ``factor_seconds``, ``substitution_seconds``, ``solve_seconds``
        (factor plus substitution), ``max_displacement`` (largest nodal
        displacement magnitude) and ``max_von_mises`` (None for heat),
        ``max_temperature``, ``min_temperature`` and ``max_flux`` (None for
        elasticity), ``recovery``, and the error estimate: ``error_estimate``
        (relative), ``estimated_error`` and ``energy_norm``
        (:meth:`ErrorEstimate.to_dict`).
        """
        report = self.report.to_dict()
        elastic = self.kind == "elasticity"
        return {
            "kind": self.kind,
            "n": self.mesh.n,
            "m": self.mesh.m,
            **report,
            "assembly_seconds": self.assembly_seconds,
            "recovery_seconds": self.recovery_seconds,
            "max_displacement": float(np.linalg.norm(self.values, axis=1).max())
            if elastic else None,
            "max_von_mises": float(self.von_mises.max()) if elastic else None,
            "max_temperature": None if elastic else float(self.values.max()),
            "min_temperature": None if elastic else float(self.values.min()),
            "max_flux": None if elastic else float(np.linalg.norm(self.flux, axis=1).max()),
            "recovery": self.recovery,
            **(self.estimate.to_dict() if self.estimate is not None else {}),
        }


def solve(mesh: Mesh, material, supports=(), loads=(), solver: str = "auto", *,
          support_labels=None, load_labels=None, recovery: str = "spr",
          stages=None) -> Solution:
    """Solve a linear elastic or heat conduction problem.

    The DOFs are numbered in the node order of `mesh` (renumber it first, e.g.
    with :func:`stitchmesh.renumber.renumber`, to narrow the band).

    Parameters
    ----------
    mesh : Mesh
        Quads with 2D points or hexahedra, linear or with mid nodes.
    material : Material or ThermalMaterial
    supports : sequence of Support or Symmetry
    loads : sequence of loads (see :func:`assemble_system`)
    solver : {"auto", "banded", "sparse", "pardiso", "amg"}
        See :mod:`stitchmesh.fem.solvers`; ``auto`` picks by estimated time
        and memory and the report says why.
    support_labels, load_labels : sequence of str, optional
        How errors name the items.
    recovery : {"spr", "average"}
        Nodal stresses (fluxes) by superconvergent patch recovery or by
        averaging the cells' values (:func:`~stitchmesh.fem.recovery.nodal_stresses`);
        the error estimate uses them.
    stages : callable, optional
        ``stages(name)`` gives a context manager around each stage:
        ``"assemble"``, ``"solve"``, ``"recover"`` (stresses and the error
        estimate), e.g. a :class:`stitchmesh.stages.Stages`.

    Returns
    -------
    Solution

    Raises
    ------
    ValueError
        A :class:`~stitchmesh.errors.FieldError` for bad input, a
        :class:`~stitchmesh.errors.RigidBodyModeError` naming the rigid-body
        motions the supports leave free (checked before any solver runs), or
        a singular system.
    """
    with np.errstate(over="ignore", invalid="ignore", divide="ignore", under="ignore"):
        solution = _solve(mesh, material, supports, loads, solver, support_labels,
                          load_labels, recovery, stages or _no_stages)
    elastic = isinstance(material, Material)
    fields = [("displacements", solution.values)]
    fields += [("stresses", solution.stress)] if elastic else [("heat fluxes", solution.flux)]
    for what, values in fields:
        _require_finite(values, material, f"the {what}", "too small for the loads")
    return solution


def _require_finite(values, material, what: str, cause: str) -> None:
    """Raise a FieldError naming the material's modulus if `values` overflowed."""
    values = np.asarray(values)
    if np.isfinite(values).all() and np.isfinite(np.square(values).sum()):
        return
    field, value = (("E", material.E) if isinstance(material, Material)
                    else ("conductivity", material.conductivity))
    largest = np.abs(values[np.isfinite(values)]).max(initial=0.0)
    raise FieldError("material", field,
                     f"{what} are not finite in floating point (largest finite value "
                     f"{largest:.3g}): {field} = {value!r} is {cause}; give it (and the "
                     "loads) in other units")


def _load_at_fault(mesh, material, supports, loads, load_labels) -> tuple[str, str]:
    """The item and field of the first load whose right-hand side alone is not finite."""
    for k, load in enumerate(loads):
        system = assemble_system(mesh, material, supports, [load])
        if not np.isfinite(system.rhs).all():
            return (load_labels[k] if load_labels is not None else f"loads[{k}]"), "value"
    return "loads", "value"


def _no_stages(name: str):
    return nullcontext()


def _solve(mesh, material, supports, loads, solver, support_labels, load_labels,
           recovery, stages) -> Solution:
    with stages("assemble"):
        system = assemble_system(mesh, material, supports, loads,
                                 support_labels=support_labels, load_labels=load_labels)
    if not np.isfinite(system.matrix.data).all():
        _require_finite(system.matrix.data, material, "the stiffness matrix entries",
                        "too large")
    if not np.isfinite(system.rhs).all():
        item, field = _load_at_fault(mesh, material, supports, loads, load_labels)
        raise FieldError(item, field, "the load vector is not finite in floating point "
                                      "(the loads overflow); give them in other units")
    if len(system.fixed) == len(system.rhs):
        raise ParameterError("supports: every DOF is prescribed, there is nothing to solve")
    check_held(mesh, system.fixed, system.dofs_per_node)
    matrix, rhs = system.reduced()
    with stages("solve"):
        x, report = solve_system(matrix, rhs, solver, points=mesh.points, free=system.free,
                                 dofs_per_node=system.dofs_per_node)
    with stages("recover"):
        return _recovered(mesh, material, system, x, report, recovery)


def _recovered(mesh, material, system, x, report, recovery) -> Solution:
    began = time.perf_counter()
    full = system.expand(x)
    reactions = system.matrix @ full - system.rhs
    d = system.dofs_per_node
    if isinstance(material, Material):
        u = full.reshape(mesh.n, d)
        stress = nodal_stresses(mesh, material, u, recovery)
        return Solution(mesh, material, u, reactions.reshape(mesh.n, d), stress,
                        von_mises(stress), None, report, system.assembly_seconds,
                        time.perf_counter() - began, zz_estimate(mesh, material, u, stress),
                        recovery)
    flux = nodal_fluxes(mesh, material, full, recovery)
    return Solution(mesh, material, full, reactions, None, None, flux, report,
                    system.assembly_seconds, time.perf_counter() - began,
                    zz_estimate(mesh, material, full, flux), recovery)
