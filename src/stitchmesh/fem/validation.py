"""Validation cases with exact answers: Kirsch's plate, Goodier's cavity, Lamé's cylinder,
patch tests, and the effectivity of the error estimate.

Each case builds its mesh from stitchmesh subareas, solves, and returns
:class:`Check` rows ``{case, computed, reference, relative_error}``, the rows
``benchmarks/validate.py --json`` prints and ``tests/test_fem.py`` and
``tests/test_fem_quadratic.py`` assert.

Every mesh builder takes ``order`` (1 or 2) and ``serendipity`` as the shapes
do, so the same cases run with ``quad8``, ``quad9``, ``hexahedron20`` and
``hexahedron27`` cells (mid nodes on the true hole and cavity). A Kirsch mesh
of order 2 with ``n`` has as many nodes (``quad9``) as the linear one with
``2 n``: ``(4 n + 1)(2 n + 1)``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..composition import compose
from ..errors import ParameterError
from ..mesh import Mesh
from ..shapes import (
    box,
    box_with_spherical_notch,
    notched_rectangle,
    quadrilateral,
    quarter_annulus,
    quarter_ellipse,
)
from ..stitch import stitch
from ..topology import boundary_nodes
from .analysis import Solution, solve
from .estimate import energy_error
from .exact import (
    goodier_concentration,
    goodier_stress,
    kirsch_displacement,
    kirsch_stress,
    lame_bore_hoop,
    lame_stress,
)
from .problem import (
    BodyForce,
    Material,
    Pressure,
    Source,
    Support,
    Symmetry,
    ThermalMaterial,
    Traction,
)
from .recovery import RECOVERIES, l2_error

__all__ = [
    "LAME_RADII",
    "Check",
    "effectivity",
    "effectivity_checks",
    "goodier",
    "goodier_mesh",
    "kirsch",
    "kirsch_convergence",
    "kirsch_mesh",
    "lame",
    "lame_bore_error",
    "lame_convergence",
    "lame_mesh",
    "lame_solution",
    "patch_meshes",
    "patch_test",
    "quadratic_patch_meshes",
    "quadratic_patch_test",
    "run_all",
    "voigt",
]

E, NU = 1.0, 0.3
"""The material of the validation cases (the answers scale with σ and not with E)."""


@dataclass(frozen=True)
class Check:
    """One validation result.

    Attributes
    ----------
    case : str
    computed, reference : float
    relative_error : float
        ``|computed - reference| / |reference|``, or ``computed`` itself when
        the reference is 0 (patch tests, whose computed value is already a
        relative deviation).
    """

    case: str
    computed: float
    reference: float
    relative_error: float

    @classmethod
    def of(cls, case: str, computed: float, reference: float) -> Check:
        """A check with the relative error filled in."""
        computed, reference = float(computed), float(reference)
        error = abs(computed - reference) / abs(reference) if reference else abs(computed)
        return cls(case, computed, reference, error)

    def to_dict(self) -> dict:
        """Plain values, the keys of ``benchmarks/validate.py --json``."""
        return asdict(self)


def _plane_nodes(mesh: Mesh, axis: int, value: float) -> np.ndarray:
    extent = float(np.ptp(mesh.points, axis=0).max())
    return np.flatnonzero(np.abs(mesh.points[:, axis] - value) <= 1e-9 * extent)


# -- Kirsch ------------------------------------------------------------------------------
def kirsch_mesh(n: int = 8, a: float = 1.0, side: float = 5.0, grading: float = 1.6,
                order: int = 1, serendipity: bool = False) -> Mesh:
    """A quarter of a square plate of side ``2 side`` with a central hole of radius `a`.

    One :func:`~stitchmesh.shapes.notched_rectangle` with the notch at its
    corner (``center=0``), ``side x side``, moved so that the hole is centred
    at the origin and the plate fills the first quadrant. Divisions
    ``(n, n, n)``: ``2 n`` elements along the outer sides, ``n`` radially,
    graded toward the hole with ``grading ** (8 / n)`` per element, so that
    doubling `n` halves every element (the meshes are nested). ``order=2``
    gives ``quad9`` cells (``quad8`` with ``serendipity=True``), mid nodes on
    the hole's circle.

    Node sets: ``hole``, ``symmetry_x`` (x = 0), ``symmetry_y`` (y = 0),
    ``outer_x`` (x = side), ``outer_y`` (y = side).
    """
    ratio = grading ** (8.0 / n)
    corner = notched_rectangle((side, side), (a, a), (n, n, n), grading=ratio, name="kirsch",
                               order=order, serendipity=serendipity, notch_x=0.0)
    plate = corner.translated((0.0, -side)).mirrored("y")
    sets = plate.node_sets
    return Mesh(plate.points, plate.cells, plate.cell_type,
                {"hole": sets["notch"], "symmetry_x": sets["left"], "symmetry_y": sets["top"],
                 "outer_x": sets["right"], "outer_y": sets["bottom"]},
                dict(plate.cell_sets), "kirsch")


def kirsch_solution(n: int = 8, a: float = 1.0, side: float = 5.0, grading: float = 1.6,
                    sigma: float = 1.0, plane: str = "strain",
                    solver: str = "banded", order: int = 1,
                    serendipity: bool = False, recovery: str = "spr") -> Solution:
    """Solve the Kirsch quarter model: symmetry supports, exact tractions outside."""
    mesh = kirsch_mesh(n, a, side, grading, order, serendipity)
    material = Material(E, NU, plane=plane)
    loads = [Traction(name, lambda x, normal: np.einsum("pij,pj->pi",
                                                       kirsch_stress(x, a, sigma), normal))
             for name in ("outer_x", "outer_y")]
    return solve(mesh, material, [Symmetry("symmetry_x"), Symmetry("symmetry_y")], loads,
                 solver=solver, recovery=recovery)


def _label(mesh: Mesh, n: int, recovery: str = "spr") -> str:
    """``n=16`` for linear cells, else ``quad9, n=8, 561 nodes``; ``, average`` appended
    for stresses averaged over the cells instead of recovered by SPR."""
    label = f"n={n}" if mesh.cell_type in ("quad", "hexahedron") else (
        f"{mesh.cell_type}, n={n}, {mesh.n} nodes")
    return label if recovery == "spr" else f"{label}, {recovery}"


def kirsch(n: int = 16, a: float = 1.0, side: float = 5.0, grading: float = 1.6,
           order: int = 1, serendipity: bool = False, recovery: str = "spr") -> Check:
    """The hoop stress σ_xx at the hole edge 90° from the load, against ``3 σ``."""
    solution = kirsch_solution(n, a, side, grading, order=order, serendipity=serendipity,
                               recovery=recovery)
    mesh = solution.mesh
    top = np.intersect1d(mesh.node_sets["hole"], mesh.node_sets["symmetry_x"])
    return Check.of(f"kirsch hoop stress at the hole, 90 deg from the load "
                    f"({_label(mesh, n, recovery)})", solution.stress[top[0], 0], 3.0)


def kirsch_convergence(levels=(8, 16, 32, 64), a: float = 1.0, side: float = 5.0,
                       grading: float = 1.6, solver: str = "sparse", order: int = 1,
                       serendipity: bool = False) -> tuple[np.ndarray, np.ndarray, Check]:
    """Relative L2 displacement errors under uniform refinement, and their slope.

    Returns
    -------
    sizes : (k,) float ndarray
        ``1 / n``, proportional to the element size.
    errors : (k,) float ndarray
        ``||u_h - u|| / ||u||`` in L2 over the plate.
    check : Check
        The least-squares slope of ``log error`` against ``log size``,
        against ``order + 1`` (2 for bilinear quads, 3 for quadratic ones).
    """
    errors = []
    cell_type = "quad"
    for n in levels:
        solution = kirsch_solution(n, a, side, grading, solver=solver, order=order,
                                   serendipity=serendipity)
        cell_type = solution.mesh.cell_type
        error, norm = l2_error(solution.mesh, solution.displacement,
                               lambda x: kirsch_displacement(x, a, 1.0, E, NU))
        errors.append(error / norm)
    sizes = 1.0 / np.asarray(levels, dtype=float)
    errors = np.asarray(errors)
    slope = np.polyfit(np.log(sizes), np.log(errors), 1)[0]
    levels_text = ",".join(str(n) for n in levels)
    kind = "" if order == 1 else f"{cell_type}, "
    return sizes, errors, Check.of(f"kirsch L2 displacement error slope ({kind}n={levels_text})",
                                   slope, order + 1.0)


# -- Goodier -----------------------------------------------------------------------------
def goodier_mesh(n: int = 6, nr: int = 6, m: int = 3, a: float = 1.0, inner: float = 2.0,
                 side: float = 5.0, grading: float = 1.5, outer_grading: float = 1.3,
                 order: int = 1, serendipity: bool = False) -> Mesh:
    """One eighth of a cube of side ``2 side`` with a central spherical cavity of radius `a`.

    A :func:`~stitchmesh.shapes.box_with_spherical_notch` ``[0, inner]^3``
    (divisions ``(n, nr)``, graded toward the cavity) and seven boxes filling
    ``[0, side]^3`` around it (``m`` elements across the layer from `inner` to
    `side`, growing by `outer_grading`), stitched with
    :func:`~stitchmesh.composition.compose`.

    Node sets: ``cavity``, ``symmetry_x``, ``symmetry_y``, ``symmetry_z`` (the
    planes through the centre) and ``outer_x``, ``outer_y``, ``outer_z`` (the
    faces at `side`). ``order=2``: ``hexahedron27`` cells (``hexahedron20``
    with ``serendipity=True``), mid nodes on the sphere.
    """
    kinds = {"order": order, "serendipity": serendipity}
    notched = box_with_spherical_notch((inner,) * 3, a, (n, nr), grading=grading, name="cavity",
                                       **kinds)
    parts = [notched]
    span, layer = (0.0, inner), (inner, side - inner)
    for corner in ((1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 0), (1, 0, 1), (0, 1, 1), (1, 1, 1)):
        origin = [layer[0] if c else span[0] for c in corner]
        size = [layer[1] if c else span[1] for c in corner]
        divisions = [m if c else n for c in corner]
        gradings = [outer_grading if c else 1.0 for c in corner]
        parts.append(box(size, divisions, origin=origin, grading=gradings, name=f"box{corner}",
                         **kinds))
    mesh, _ = compose(parts, name="goodier")
    sets = {"cavity": mesh.node_sets["notch"]}
    for axis, label in enumerate("xyz"):
        sets[f"symmetry_{label}"] = _plane_nodes(mesh, axis, 0.0)
        sets[f"outer_{label}"] = _plane_nodes(mesh, axis, side)
    return Mesh(mesh.points, mesh.cells, mesh.cell_type, sets, {}, "goodier")


def goodier_solution(n: int = 6, nr: int = 6, m: int = 3, a: float = 1.0, inner: float = 2.0,
                     side: float = 5.0, grading: float = 1.5, sigma: float = 1.0,
                     solver: str = "sparse", renumber: bool = False, order: int = 1,
                     serendipity: bool = False, recovery: str = "spr") -> Solution:
    """Solve the Goodier eighth model: symmetry planes, exact tractions on the outer faces."""
    mesh = goodier_mesh(n, nr, m, a, inner, side, grading, order=order,
                        serendipity=serendipity)
    if renumber:
        from ..renumbering import renumber as renumber_mesh

        mesh = renumber_mesh(mesh).mesh
    loads = [Traction(f"outer_{label}",
                      lambda x, normal: np.einsum("pij,pj->pi",
                                                  goodier_stress(x, a, sigma, NU), normal))
             for label in "xyz"]
    supports = [Symmetry(f"symmetry_{label}") for label in "xyz"]
    return solve(mesh, Material(E, NU), supports, loads, solver=solver, recovery=recovery)


def goodier(n: int = 6, nr: int = 6, m: int = 3, **options) -> Check:
    """The largest σ_zz on the cavity's equator, against ``(27 - 15ν) / (2 (7 - 5ν)) σ``."""
    solution = goodier_solution(n, nr, m, **options)
    mesh = solution.mesh
    equator = np.intersect1d(mesh.node_sets["cavity"], mesh.node_sets["symmetry_z"])
    label = _label(mesh, n, options.get("recovery", "spr")).replace(f"n={n}",
                                                                  f"n={n}, nr={nr}")
    return Check.of(f"goodier max stress on the cavity equator ({label})",
                    solution.stress[equator, 2].max(), goodier_concentration(NU))


# -- Lamé ---------------------------------------------------------------------------------
LAME_RADII = (1.0, 3.0)
"""Inner and outer radius of the thick cylinder of the validation cases."""


def lame_mesh(nr: int = 14, nc: int = 8, a: float = LAME_RADII[0], b: float = LAME_RADII[1],
              order: int = 1, serendipity: bool = False) -> Mesh:
    """Half of a thick cylinder's cross-section: two stitched quarter rings.

    :func:`~stitchmesh.shapes.quarter_annulus` with radii `a` and `b` and
    divisions ``(nr, nc)`` (radial, along each quarter), and its mirror image
    in x = 0, stitched: ``nr x 2 nc`` cells over the upper half plane.

    Node sets: ``bore`` (r = a), ``outer`` (r = b), ``symmetry_y`` (y = 0, both
    ends), ``symmetry_x`` (x = 0, the seam between the two rings).
    """
    quarter = quarter_annulus((a, a), (b, b), (nc, nr), name="ring", order=order,
                              serendipity=serendipity, origin=(0.0, 0.0))
    half = stitch(quarter, quarter.mirrored("x").with_name("ring 2"))
    sets = half.node_sets
    return Mesh(half.points, half.cells, half.cell_type,
                {"bore": sets["inner"], "outer": sets["outer"], "symmetry_y": sets["start"],
                 "symmetry_x": sets["end"]}, dict(half.cell_sets), "lame")


def lame_solution(nr: int = 14, nc: int = 8, a: float = LAME_RADII[0],
                  b: float = LAME_RADII[1], pressure: float = 1.0, order: int = 1,
                  serendipity: bool = False, solver: str = "sparse",
                  recovery: str = "spr") -> Solution:
    """Solve the half cylinder in plane strain: symmetry on x = 0 and y = 0, the
    pressure on the bore."""
    mesh = lame_mesh(nr, nc, a, b, order, serendipity)
    return solve(mesh, Material(E, NU), [Symmetry("symmetry_x"), Symmetry("symmetry_y")],
                 [Pressure("bore", pressure)], solver=solver, recovery=recovery)


def _lame_label(mesh: Mesh, nr: int, nc: int, recovery: str) -> str:
    kind = "" if mesh.cell_type == "quad" else f"{mesh.cell_type}, "
    return f"{kind}{nr}x{2 * nc}, {mesh.n} nodes, {recovery}"


def lame_bore_error(solution: Solution, a: float = LAME_RADII[0],
                    b: float = LAME_RADII[1]) -> float:
    """The hoop stress at the bore on the seam (σ_xx at (0, a)), relative to the exact one."""
    mesh = solution.mesh
    top = np.intersect1d(mesh.node_sets["bore"], mesh.node_sets["symmetry_x"])[0]
    exact = lame_bore_hoop(a, b)
    return float(solution.stress[top, 0] - exact) / exact


def lame(nr: int = 14, nc: int = 8, order: int = 1, serendipity: bool = False,
         recovery: str = "spr") -> Check:
    """The hoop stress at the bore, against ``p (b² + a²) / (b² - a²)`` (1.25 p)."""
    solution = lame_solution(nr, nc, order=order, serendipity=serendipity, recovery=recovery)
    top = np.intersect1d(solution.mesh.node_sets["bore"],
                         solution.mesh.node_sets["symmetry_x"])[0]
    return Check.of(f"lame hoop stress at the bore "
                    f"({_lame_label(solution.mesh, nr, nc, recovery)})",
                    solution.stress[top, 0], lame_bore_hoop(*LAME_RADII))


def lame_convergence(levels=((14, 8), (28, 16), (56, 32)), recovery: str = "spr",
                     order: int = 1) -> tuple[np.ndarray, np.ndarray, Check]:
    """The error of the hoop stress at the bore under uniform refinement, and its order.

    Returns
    -------
    sizes : (k,) float ndarray
        ``1 / nr``.
    errors : (k,) float ndarray
        ``|σ_h - σ| / σ`` at the bore.
    check : Check
        The least-squares slope of ``log error`` against ``log size``,
        against 2 (``"spr"``) or 1 (``"average"``), the orders the two
        recoveries reach at a boundary with linear cells.
    """
    errors = np.array([abs(lame_bore_error(lame_solution(nr, nc, order=order,
                                                          recovery=recovery)))
                       for nr, nc in levels])
    sizes = 1.0 / np.array([nr for nr, _ in levels], dtype=float)
    slope = np.polyfit(np.log(sizes), np.log(errors), 1)[0]
    text = ",".join(f"{nr}x{2 * nc}" for nr, nc in levels)
    kind = "" if order == 1 else "quad9, "
    return sizes, errors, Check.of(f"lame bore hoop stress error order ({kind}{text}, "
                                   f"{recovery})", slope, 2.0 if recovery == "spr" else 1.0)


# -- effectivity of the error estimate -----------------------------------------------------
def voigt(tensors: np.ndarray, nu: float | None = None) -> np.ndarray:
    """(p, d, d) stress tensors as (p, 6) Voigt rows ``xx, yy, zz, xy, yz, xz``.

    In 2D, ``zz = ν (xx + yy)`` (plane strain) when `nu` is given, else 0.
    """
    tensors = np.asarray(tensors, dtype=float)
    out = np.zeros((len(tensors), 6))
    d = tensors.shape[1]
    for column, (i, j) in enumerate(((0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (0, 2))):
        if i < d and j < d:
            out[:, column] = tensors[:, i, j]
    if d == 2 and nu is not None:
        out[:, 2] = nu * (out[:, 0] + out[:, 1])
    return out


def effectivity(solution: Solution, exact_stress) -> tuple[float, float]:
    """The effectivity index ``η / ‖σ - σ_h‖`` of the solution's ZZ estimate, and the
    true relative error ``‖σ - σ_h‖ / (‖u_h‖² + ‖σ - σ_h‖²)^½``.

    `exact_stress` maps (p, d) points to (p, 6) Voigt stresses.
    """
    error, norm = energy_error(solution.mesh, solution.material, solution.displacement,
                               exact_stress)
    return solution.estimate.error / error, error / float(np.hypot(error, norm))


def effectivity_checks(recovery: str = "spr") -> list[Check]:
    """The effectivity index of the ZZ estimate on Kirsch (n = 16, and quad9 n = 8),
    Lamé (14 x 16) and Goodier ((6, 6)), against 1."""
    a, b = LAME_RADII
    cases = [
        ("kirsch, n=16", kirsch_solution(16, solver="sparse", recovery=recovery),
         lambda x: voigt(kirsch_stress(x, 1.0), NU)),
        ("kirsch, quad9, n=8", kirsch_solution(8, solver="sparse", order=2,
                                               recovery=recovery),
         lambda x: voigt(kirsch_stress(x, 1.0), NU)),
        ("lame, 14x16", lame_solution(14, 8, recovery=recovery),
         lambda x: voigt(lame_stress(x, a, b), NU)),
        ("goodier, n=6, nr=6", goodier_solution(6, 6, 3, recovery=recovery),
         lambda x: voigt(goodier_stress(x, 1.0, 1.0, NU))),
    ]
    checks = []
    for name, solution, exact in cases:
        index, _ = effectivity(solution, exact)
        checks.append(Check.of(f"ZZ error estimate effectivity index ({name}, {recovery})",
                               index, 1.0))
    return checks


# -- patch tests -------------------------------------------------------------------------
def patch_meshes(order: int = 1, serendipity: bool = False) -> dict[str, Mesh]:
    """Stitched, graded, distorted meshes for patch tests, each with a ``boundary`` set.

    With ``order=2`` the same meshes with mid nodes (on the ellipse and the
    sphere, then warped with the rest): linear fields are reproduced exactly
    on them, quadratic ones are not (the cells are curved).
    """
    kinds = {"order": order, "serendipity": serendipity}
    left = quadrilateral([[0.0, 0.0], [2.0, 0.0], [2.3, 1.6], [-0.2, 1.2]], (6, 5),
                         grading=(1.3, 0.8), name="left", **kinds)
    right = quadrilateral([[2.0, 0.0], [4.1, 0.4], [3.9, 2.0], [2.3, 1.6]], (5, 5),
                          grading=(0.7, 0.8), name="right", **kinds)
    quads = stitch(left, right)
    ellipse = quarter_ellipse((1.5, 0.8), (3, 2, 3), grading=1.4, origin=(0.5, -0.3), **kinds)
    ring = quarter_annulus((1.5, 0.8), (2.6, 2.0), (5, 4), grading=1.3, origin=(0.5, -0.3),
                           **kinds)
    oval = stitch(ellipse, ring)
    notched = box_with_spherical_notch((2.0, 1.5, 1.8), 0.9, (3, 3), grading=1.4, **kinds)
    slab = box((1.2, 1.5, 1.8), (3, 3, 3), origin=(2.0, 0.0, 0.0), grading=(1.5, 1.0, 1.0),
               **kinds)
    solid = stitch(notched, slab)
    # a smooth distortion that keeps the cells valid but makes every face warped
    p = solid.points
    warped = p + 0.04 * np.stack([np.sin(2 * p[:, 1] + p[:, 2]), np.sin(3 * p[:, 2] + p[:, 0]),
                                  np.sin(2 * p[:, 0] + p[:, 1])], axis=1)
    solid = Mesh(warped, solid.cells, solid.cell_type, dict(solid.node_sets),
                 dict(solid.cell_sets), "notched box + slab, warped")
    meshes = {"quadrilaterals": quads, "ellipse + ring": oval, "notched box + slab": solid}
    return {name: mesh.with_sets({"boundary": boundary_nodes(mesh)})
            for name, mesh in meshes.items()}


_GRADIENT = np.array([[0.3, -0.2, 0.1], [0.15, 0.25, -0.05], [-0.1, 0.2, 0.4]]) * 1e-3
_OFFSET = np.array([1e-3, -2e-3, 0.5e-3])


def _linear(x: np.ndarray) -> np.ndarray:
    d = x.shape[1]
    return x @ _GRADIENT[:d, :d].T + _OFFSET[:d]


def patch_test(mesh: Mesh, kind: str = "displacement", solver: str = "banded") -> Check:
    """Reproduce a linear field on `mesh` to round-off.

    ``kind="displacement"``: the displacement ``u = G x + c`` prescribed on
    every boundary node; ``"traction"``: the tractions of its constant stress
    on the whole boundary and the exact displacement on one side (the
    ``bottom``/``xaxis``/``zmin`` set); ``"heat"``: a linear temperature on
    the boundary. The computed value is the largest nodal deviation from the
    exact field, relative to the field's largest value; the reference is 0.
    """
    d = mesh.dim
    if kind == "heat":
        def exact(x):
            return x @ np.array([0.3, -0.7, 0.2])[:d] + 1.0

        solution = solve(mesh, ThermalMaterial(2.5), [Support("boundary", value=exact)],
                         solver=solver)
        values, target = solution.temperature, exact(mesh.points)
    else:
        material = Material(200.0, 0.3, plane="stress")
        if kind == "displacement":
            supports, loads = [Support("boundary", value=_linear)], []
        elif kind == "traction":
            strain = 0.5 * (_GRADIENT[:d, :d] + _GRADIENT[:d, :d].T)
            lam, mu = material.lame(d)
            sigma = lam * np.trace(strain) * np.eye(d) + 2 * mu * strain
            side = next(s for s in ("bottom", "xaxis", "zmin") if s in mesh.node_sets)
            supports = [Support(side, value=_linear)]
            loads = [Traction("boundary", lambda x, normal: normal @ sigma)]
        else:
            raise ParameterError(f"kind: expected 'displacement', 'traction' or 'heat', "
                                 f"got {kind!r}")
        solution = solve(mesh, material, supports, loads, solver=solver)
        values, target = solution.displacement, _linear(mesh.points)
    deviation = np.abs(values - target).max() / np.abs(target).max()
    return Check.of(f"patch test ({kind}) on {mesh.name or 'mesh'}", deviation, 0.0)


# -- quadratic patch tests ----------------------------------------------------------------
def _trilinear_map(points: np.ndarray, corners) -> np.ndarray:
    """The image of `points` of [0, 1]^d under the multilinear map with these corners."""
    from .reference import shape_functions

    cell_type = "quad" if points.shape[1] == 2 else "hexahedron"
    values, _ = shape_functions(cell_type, points)
    return values @ np.asarray(corners, dtype=float)


def quadratic_patch_meshes(serendipity: bool = False) -> dict[str, Mesh]:
    """Straight-sided meshes with mid nodes on which a quadratic field is exact.

    A ``quad9``/``hexahedron27`` mesh reproduces every quadratic polynomial
    when each cell is the bilinear/trilinear image of a square/cube with the
    mid nodes at the images of the mid points: the Lagrange space contains
    ``x_i x_j`` under such a map. The serendipity spaces (``quad8``,
    ``hexahedron20``) lack the ``ξ² η²`` terms this needs, so they reproduce
    quadratic fields on affine images only (parallelograms, parallelepipeds).

    Lagrange: two stitched, graded, distorted quadrilaterals; two stitched
    graded boxes mapped by one trilinear map of their union (straight edges,
    warped faces). Serendipity: two stitched graded parallelograms; the two
    boxes mapped by a shear. Each mesh has a ``boundary`` set.
    """
    kinds = {"order": 2, "serendipity": serendipity}
    if serendipity:
        left_corners = [[0.0, 0.0], [2.0, 0.0], [2.6, 1.5], [0.6, 1.5]]
        right_corners = [[2.0, 0.0], [4.0, 0.0], [4.6, 1.5], [2.6, 1.5]]
    else:
        left_corners = [[0.0, 0.0], [2.0, 0.0], [2.3, 1.6], [-0.2, 1.2]]
        right_corners = [[2.0, 0.0], [4.1, 0.4], [3.9, 2.0], [2.3, 1.6]]
    quads = stitch(quadrilateral(left_corners, (3, 3), grading=(1.3, 0.8), name="left", **kinds),
                   quadrilateral(right_corners, (3, 3), grading=(0.7, 0.8), name="right", **kinds))
    boxes = stitch(box((0.5, 1.0, 1.0), (2, 2, 3), origin=(0.0, 0.0, 0.0), grading=(1.4, 1.0, 0.7),
                       name="left", **kinds),
                   box((0.5, 1.0, 1.0), (2, 2, 3), origin=(0.5, 0.0, 0.0), grading=(0.8, 1.0, 0.7),
                       name="right", **kinds))
    if serendipity:
        shear = np.array([[2.0, 0.3, 0.1], [0.2, 1.5, -0.2], [0.1, 0.25, 1.8]])
        points = boxes.points @ shear.T
    else:
        points = _trilinear_map(boxes.points, [
            [0, 0, 0], [2, 0.2, 0], [2.3, 1.8, 0.2], [-0.1, 1.5, 0],
            [0.1, 0, 1.7], [2.1, 0.1, 2.0], [2.2, 1.6, 1.9], [0.2, 1.7, 1.6]])
    solid = Mesh(points, boxes.cells, boxes.cell_type, dict(boxes.node_sets),
                 dict(boxes.cell_sets), "two boxes, mapped")
    meshes = {"quadrilaterals": quads, "two boxes, mapped": solid}
    return {name: mesh.with_sets({"boundary": boundary_nodes(mesh)})
            for name, mesh in meshes.items()}


_CURVATURE = np.random.default_rng(20240607).normal(size=(3, 3, 3)) * 1e-3
_CURVATURE = 0.5 * (_CURVATURE + _CURVATURE.transpose(0, 2, 1))  # H_ijk = H_ikj


def _quadratic(x: np.ndarray) -> np.ndarray:
    """``u_i = G_ij x_j + H_ijk x_j x_k + c_i``."""
    d = x.shape[1]
    return _linear(x) + np.einsum("ijk,pj,pk->pi", _CURVATURE[:d, :d, :d], x, x)


def _quadratic_gradient(x: np.ndarray) -> np.ndarray:
    """``∂u_i/∂x_j``, (p, d, d)."""
    d = x.shape[1]
    return _GRADIENT[None, :d, :d] + 2.0 * np.einsum("ijk,pk->pij", _CURVATURE[:d, :d, :d], x)


def quadratic_patch_test(mesh: Mesh, kind: str = "displacement",
                         solver: str = "banded") -> Check:
    """Reproduce a quadratic field on `mesh` (see :func:`quadratic_patch_meshes`).

    ``kind="displacement"``: ``u = G x + H x x + c`` on every boundary node and
    the constant body force ``b = -div σ(u)``; ``"traction"``: the tractions
    ``σ(u) n`` on the whole boundary, the body force, and the exact
    displacement on one side only (``bottom`` or ``zmin``); ``"heat"``: a
    quadratic temperature on the boundary and the source ``-k Δu``. The
    computed value is the largest nodal deviation from the exact field
    relative to its largest value, or (``kind="stress"``) the largest
    deviation of the nodal stresses of the ``"traction"`` solution from the
    exact linear stress field, relative to its largest value.
    """
    d = mesh.dim
    if kind == "heat":
        k = 2.5
        hessian = np.array([[0.4, -0.3, 0.2], [-0.3, 0.5, 0.1], [0.2, 0.1, -0.6]])[:d, :d]

        def exact(x):
            return 0.5 * np.einsum("pi,ij,pj->p", x, hessian, x) + x @ np.array(
                [0.3, -0.7, 0.2])[:d] + 1.0

        solution = solve(mesh, ThermalMaterial(k), [Support("boundary", value=exact)],
                         [Source(-k * np.trace(hessian))], solver=solver)
        values, target = solution.temperature, exact(mesh.points)
        deviation = np.abs(values - target).max() / np.abs(target).max()
        return Check.of(f"quadratic patch test ({kind}) on {mesh.name or 'mesh'}",
                        deviation, 0.0)
    if kind not in ("displacement", "traction", "stress"):
        raise ParameterError(f"kind: expected 'displacement', 'traction', 'stress' or 'heat', "
                             f"got {kind!r}")
    material = Material(200.0, 0.3, plane="stress")
    lam, mu = material.lame(d)

    def sigma(x):
        grad = _quadratic_gradient(x)
        strain = 0.5 * (grad + grad.transpose(0, 2, 1))
        return (lam * np.einsum("pii->p", strain)[:, None, None] * np.eye(d)
                + 2.0 * mu * strain)

    # ∂_l ε_ij = (H_ijl + H_jil), so div σ_i = λ ∂_i ε_kk + 2 μ ∂_j ε_ij
    curvature = _CURVATURE[:d, :d, :d]
    d_strain = curvature + curvature.transpose(1, 0, 2)
    force = -(lam * np.einsum("kki->i", d_strain) + 2.0 * mu * np.einsum("ijj->i", d_strain))
    if kind == "displacement":
        supports = [Support("boundary", value=_quadratic)]
        loads = [BodyForce(force)]
    else:
        side = next(s for s in ("bottom", "zmin") if s in mesh.node_sets)
        supports = [Support(side, value=_quadratic)]
        loads = [Traction("boundary", lambda x, normal: np.einsum("pij,pj->pi", sigma(x),
                                                                 normal)),
                 BodyForce(force)]
    solution = solve(mesh, material, supports, loads, solver=solver)
    if kind == "stress":
        exact = sigma(mesh.points)
        voigt = np.zeros((mesh.n, 6))
        for column, (i, j) in enumerate(((0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (0, 2))):
            if i < d and j < d:
                voigt[:, column] = exact[:, i, j]
        deviation = np.abs(solution.stress - voigt).max() / np.abs(voigt).max()
    else:
        target = _quadratic(mesh.points)
        deviation = np.abs(solution.displacement - target).max() / np.abs(target).max()
    return Check.of(f"quadratic patch test ({kind}) on {mesh.name or 'mesh'}", deviation, 0.0)


QUADRATIC_KIRSCH_N = 8
"""Kirsch with quadratic cells: ``n = 8`` has the nodes of the linear ``n = 16`` (quad9)."""


def run_all(fine: bool = False) -> list[Check]:
    """Every validation case (``fine``: also the finer, slower meshes)."""
    checks = []
    for recovery in RECOVERIES:
        checks.append(kirsch(16, recovery=recovery))
        if fine:
            checks.append(kirsch(32, recovery=recovery))
        for serendipity in (False, True):
            checks.append(kirsch(QUADRATIC_KIRSCH_N, order=2, serendipity=serendipity,
                                 recovery=recovery))
    checks.append(kirsch_convergence()[2])
    checks.append(kirsch_convergence((4, 8, 16, 32), order=2)[2])
    for recovery in RECOVERIES:
        checks.append(lame(14, 8, recovery=recovery))
        checks.append(lame(28, 16, recovery=recovery))
        checks.append(lame(7, 4, order=2, recovery=recovery))
        checks.append(lame_convergence(recovery=recovery)[2])
    for recovery in RECOVERIES:
        checks.append(goodier(6, 6, 3, recovery=recovery))
        checks.append(goodier(4, 4, 2, grading=2.0, order=2, serendipity=True,
                              recovery=recovery))
    if fine:
        checks.append(goodier(12, 12, 4, grading=1.5, renumber=True, solver="banded"))
    checks.extend(effectivity_checks())
    for name, mesh in patch_meshes().items():
        mesh = mesh.with_name(name)
        for kind in ("displacement", "traction", "heat"):
            checks.append(patch_test(mesh, kind))
    for serendipity in (False, True):
        for name, mesh in patch_meshes(2, serendipity).items():
            mesh = mesh.with_name(f"{name} ({mesh.cell_type})")
            for kind in ("displacement", "traction", "heat"):
                checks.append(patch_test(mesh, kind))
        for name, mesh in quadratic_patch_meshes(serendipity).items():
            mesh = mesh.with_name(f"{name} ({mesh.cell_type})")
            for kind in ("displacement", "traction", "stress", "heat"):
                checks.append(quadratic_patch_test(mesh, kind))
    return checks
