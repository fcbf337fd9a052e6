"""Validation cases with exact answers: Kirsch's plate, Goodier's cavity, patch tests.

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
from ..stitch import compose, stitch
from ..topology import boundary_nodes
from .analysis import Solution, solve
from .exact import (
    goodier_concentration,
    goodier_stress,
    kirsch_displacement,
    kirsch_stress,
)
from .problem import BodyForce, Material, Source, Support, Symmetry, ThermalMaterial, Traction
from .recovery import l2_error

__all__ = [
    "Check",
    "goodier",
    "goodier_mesh",
    "kirsch",
    "kirsch_convergence",
    "kirsch_mesh",
    "patch_meshes",
    "patch_test",
    "quadratic_patch_meshes",
    "quadratic_patch_test",
    "run_all",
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
    corner = notched_rectangle(side, side, (a, a), (n, n, n), center=0.0, grading=ratio,
                               name="kirsch", order=order, serendipity=serendipity)
    plate = corner.translated((0.0, -side)).mirrored("y")
    sets = plate.node_sets
    return Mesh(plate.points, plate.cells, plate.cell_type,
                {"hole": sets["notch"], "symmetry_x": sets["left"], "symmetry_y": sets["top"],
                 "outer_x": sets["right"], "outer_y": sets["bottom"]},
                dict(plate.cell_sets), "kirsch")


def kirsch_solution(n: int = 8, a: float = 1.0, side: float = 5.0, grading: float = 1.6,
                    sigma: float = 1.0, plane: str = "strain",
                    solver: str = "banded", order: int = 1,
                    serendipity: bool = False) -> Solution:
    """Solve the Kirsch quarter model: symmetry supports, exact tractions outside."""
    mesh = kirsch_mesh(n, a, side, grading, order, serendipity)
    material = Material(E, NU, plane=plane)
    loads = [Traction(name, lambda x, normal: np.einsum("pij,pj->pi",
                                                       kirsch_stress(x, a, sigma), normal))
             for name in ("outer_x", "outer_y")]
    return solve(mesh, material, [Symmetry("symmetry_x"), Symmetry("symmetry_y")], loads,
                 solver=solver)


def _label(mesh: Mesh, n: int) -> str:
    """``n=16`` for linear cells (the original case names), else ``quad9, n=8, 561 nodes``."""
    if mesh.cell_type in ("quad", "hexahedron"):
        return f"n={n}"
    return f"{mesh.cell_type}, n={n}, {mesh.n} nodes"


def kirsch(n: int = 16, a: float = 1.0, side: float = 5.0, grading: float = 1.6,
           order: int = 1, serendipity: bool = False) -> Check:
    """The hoop stress σ_xx at the hole edge 90° from the load, against ``3 σ``."""
    solution = kirsch_solution(n, a, side, grading, order=order, serendipity=serendipity)
    mesh = solution.mesh
    top = np.intersect1d(mesh.node_sets["hole"], mesh.node_sets["symmetry_x"])
    return Check.of(f"kirsch hoop stress at the hole, 90 deg from the load "
                    f"({_label(mesh, n)})", solution.stress[top[0], 0], 3.0)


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
    :func:`~stitchmesh.stitch.compose`.

    Node sets: ``cavity``, ``symmetry_x``, ``symmetry_y``, ``symmetry_z`` (the
    planes through the centre) and ``outer_x``, ``outer_y``, ``outer_z`` (the
    faces at `side`). ``order=2``: ``hexahedron27`` cells (``hexahedron20``
    with ``serendipity=True``), mid nodes on the sphere.
    """
    kinds = {"order": order, "serendipity": serendipity}
    notched = box_with_spherical_notch((inner,) * 3, a, (n, nr), grading=grading,
                                       name="cavity", **kinds)
    parts = [notched]
    span, layer = (0.0, inner), (inner, side - inner)
    for corner in ((1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 0), (1, 0, 1), (0, 1, 1), (1, 1, 1)):
        origin = [layer[0] if c else span[0] for c in corner]
        size = [layer[1] if c else span[1] for c in corner]
        divisions = [m if c else n for c in corner]
        gradings = [outer_grading if c else 1.0 for c in corner]
        parts.append(box(origin, size, divisions, gradings, name=f"box{corner}", **kinds))
    mesh, _ = compose(parts, name="goodier")
    sets = {"cavity": mesh.node_sets["notch"]}
    for axis, label in enumerate("xyz"):
        sets[f"symmetry_{label}"] = _plane_nodes(mesh, axis, 0.0)
        sets[f"outer_{label}"] = _plane_nodes(mesh, axis, side)
    return Mesh(mesh.points, mesh.cells, mesh.cell_type, sets, {}, "goodier")


def goodier_solution(n: int = 6, nr: int = 6, m: int = 3, a: float = 1.0, inner: float = 2.0,
                     side: float = 5.0, grading: float = 1.5, sigma: float = 1.0,
                     solver: str = "sparse", renumber: bool = False, order: int = 1,
                     serendipity: bool = False) -> Solution:
    """Solve the Goodier eighth model: symmetry planes, exact tractions on the outer faces."""
    mesh = goodier_mesh(n, nr, m, a, inner, side, grading, order=order,
                        serendipity=serendipity)
    if renumber:
        from ..renumber import renumber as renumber_mesh

        mesh = renumber_mesh(mesh).mesh
    loads = [Traction(f"outer_{label}",
                      lambda x, normal: np.einsum("pij,pj->pi",
                                                  goodier_stress(x, a, sigma, NU), normal))
             for label in "xyz"]
    supports = [Symmetry(f"symmetry_{label}") for label in "xyz"]
    return solve(mesh, Material(E, NU), supports, loads, solver=solver)


def goodier(n: int = 6, nr: int = 6, m: int = 3, **options) -> Check:
    """The largest σ_zz on the cavity's equator, against ``(27 - 15ν) / (2 (7 - 5ν)) σ``."""
    solution = goodier_solution(n, nr, m, **options)
    mesh = solution.mesh
    equator = np.intersect1d(mesh.node_sets["cavity"], mesh.node_sets["symmetry_z"])
    label = _label(mesh, n).replace(f"n={n}", f"n={n}, nr={nr}")
    return Check.of(f"goodier max stress on the cavity equator ({label})",
                    solution.stress[equator, 2].max(), goodier_concentration(NU))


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
    ellipse = quarter_ellipse((0.5, -0.3), (1.5, 0.8), (3, 2, 3), grading=1.4, **kinds)
    ring = quarter_annulus((0.5, -0.3), (1.5, 0.8), (2.6, 2.0), (4, 5), grading=1.3, **kinds)
    oval = stitch(ellipse, ring)
    notched = box_with_spherical_notch((2.0, 1.5, 1.8), 0.9, (3, 3), grading=1.4, **kinds)
    slab = box((2.0, 0.0, 0.0), (1.2, 1.5, 1.8), (3, 3, 3), grading=(1.5, 1.0, 1.0), **kinds)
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
    quads = stitch(quadrilateral(left_corners, (3, 3), grading=(1.3, 0.8), name="left",
                                 **kinds),
                   quadrilateral(right_corners, (3, 3), grading=(0.7, 0.8), name="right",
                                 **kinds))
    boxes = stitch(box((0.0, 0.0, 0.0), (0.5, 1.0, 1.0), (2, 2, 3), grading=(1.4, 1.0, 0.7),
                       name="left", **kinds),
                   box((0.5, 0.0, 0.0), (0.5, 1.0, 1.0), (2, 2, 3), grading=(0.8, 1.0, 0.7),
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
    checks = [kirsch(16)]
    if fine:
        checks.append(kirsch(32))
    for serendipity in (False, True):
        checks.append(kirsch(QUADRATIC_KIRSCH_N, order=2, serendipity=serendipity))
    checks.append(kirsch_convergence()[2])
    checks.append(kirsch_convergence((4, 8, 16, 32), order=2)[2])
    checks.append(goodier(6, 6, 3))
    checks.append(goodier(4, 4, 2, grading=2.0, order=2, serendipity=True))
    if fine:
        checks.append(goodier(12, 12, 4, grading=1.5, renumber=True, solver="banded"))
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
