"""Finite element solution on stitchmesh meshes: linear elasticity and heat conduction.

Bilinear quadrilaterals (plane strain or plane stress, 2D heat) and trilinear
hexahedra (3D), and their quadratic versions with mid nodes (``quad8``,
``quad9``, ``hexahedron20``, ``hexahedron27``, isoparametric, so curved
sides stay curved), assembled with vectorized numpy (:mod:`.assembly`); supports
and loads on the named node sets of the mesh (:mod:`.problem`); a banded
Cholesky solver that stores only the band of the numbering and a sparse
direct solver (:mod:`.solvers`); nodal stresses by superconvergent patch
recovery (:mod:`.spr`) or averaging, and von Mises stress (:mod:`.recovery`);
the Zienkiewicz-Zhu error estimate (:mod:`.estimate`); convergence studies
with Richardson extrapolation (:mod:`.convergence`); results as VTU point
data (:mod:`.output`); the ``[material]``, ``[[support]]`` and ``[[load]]`` tables of model files
(:mod:`.modelfile`); exact solutions for validation (:mod:`.exact`,
:mod:`.validation`). Only numpy, scipy and meshio are needed; scikit-fem is
optional (:mod:`.interop`). See ``docs/solve.md``.

Example::

    from stitchmesh import quadrilateral
    from stitchmesh.fem import Material, Support, Traction, solve

    mesh = quadrilateral([[0, 0], [10, 0], [10, 1], [0, 1]], (40, 4))
    solution = solve(mesh, Material(E=200e3, nu=0.3, plane="stress"),
                     [Support("left")], [Traction("right", [0.0, -1.0])])
    solution.displacement.shape, solution.report.half_bandwidth
"""

from .analysis import Solution, System, assemble_system, solve
from .estimate import ErrorEstimate, zz_estimate
from .output import write_solution
from .problem import (
    BodyForce,
    FieldError,
    Flux,
    Material,
    Pressure,
    Source,
    Support,
    Symmetry,
    ThermalMaterial,
    Traction,
)
from .recovery import RECOVERIES, VOIGT, l2_error, nodal_fluxes, nodal_stresses, von_mises
from .solvers import SOLVERS, SolverReport, banded_cholesky, sparse_direct

__all__ = [
    "RECOVERIES",
    "SOLVERS",
    "VOIGT",
    "BodyForce",
    "ErrorEstimate",
    "FieldError",
    "Flux",
    "Material",
    "Pressure",
    "Solution",
    "SolverReport",
    "Source",
    "Support",
    "Symmetry",
    "System",
    "ThermalMaterial",
    "Traction",
    "assemble_system",
    "banded_cholesky",
    "l2_error",
    "nodal_fluxes",
    "nodal_stresses",
    "solve",
    "sparse_direct",
    "von_mises",
    "write_solution",
    "zz_estimate",
]
