"""Tests of stitchmesh.fem: reference cells, assembly, supports and loads, solvers,
stress recovery, exact solutions, the validation cases, output and model files."""

from __future__ import annotations

import json

import meshio
import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from plate_models import plate_toml

from stitchmesh import Mesh, box, quadrilateral
from stitchmesh.errors import ConflictingSupportsError
from stitchmesh.fem import (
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
    assemble_system,
    banded_cholesky,
    l2_error,
    nodal_stresses,
    solve,
    sparse_direct,
    von_mises,
    write_solution,
)
from stitchmesh.fem.assembly import cell_geometry, elasticity_matrices, stiffness
from stitchmesh.fem.exact import (
    goodier_concentration,
    goodier_displacement,
    goodier_stress,
    kirsch_displacement,
    kirsch_stress,
)
from stitchmesh.fem.modelfile import parse_problem, solve_model
from stitchmesh.fem.reference import extrapolation, gauss, shape_functions
from stitchmesh.fem.solvers import lower_band, matrix_half_bandwidth
from stitchmesh.fem.validation import (
    goodier,
    kirsch,
    kirsch_convergence,
    kirsch_mesh,
    patch_meshes,
    patch_test,
)
from stitchmesh.model import ModelError

PATCH_MESHES = patch_meshes()


def _rigid_modes(points: np.ndarray) -> np.ndarray:
    """(n d, r) rigid-body displacement fields of the points."""
    n, d = points.shape
    modes = [np.tile(np.eye(d)[k], n) for k in range(d)]
    pairs = [(0, 1)] if d == 2 else [(0, 1), (1, 2), (0, 2)]
    for i, j in pairs:
        u = np.zeros((n, d))
        u[:, i], u[:, j] = -points[:, j], points[:, i]
        modes.append(u.ravel())
    return np.stack(modes, axis=1)


# -- reference cells ----------------------------------------------------------------------
@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("count", [1, 2, 3])
def test_gauss_integrates_polynomials_exactly(dim, count):
    points, weights = gauss(dim, count)
    assert weights.sum() == pytest.approx(1.0)
    degree = 2 * count - 1
    # ∫_0^1 x^k dx = 1 / (k + 1) in each variable
    value = np.prod(points ** degree, axis=1) @ weights
    assert value == pytest.approx((1.0 / (degree + 1)) ** dim)


@pytest.mark.parametrize("cell_type", ["line", "quad", "hexahedron"])
def test_shape_functions_are_nodal_and_sum_to_one(cell_type):
    from stitchmesh.cells import cell_type_info

    corners = cell_type_info(cell_type).reference
    values, gradients = shape_functions(cell_type, corners)
    np.testing.assert_allclose(values, np.eye(len(corners)), atol=1e-15)
    xi = np.random.default_rng(1).random((7, corners.shape[1]))
    values, gradients = shape_functions(cell_type, xi)
    np.testing.assert_allclose(values.sum(axis=1), 1.0)
    np.testing.assert_allclose(gradients.sum(axis=2), 0.0, atol=1e-14)
    # reproduces the coordinates: sum_a N_a r_a = ξ, sum_a dN_a r_a = I
    np.testing.assert_allclose(values @ corners, xi)
    np.testing.assert_allclose(np.einsum("qka,aj->qkj", gradients, corners),
                               np.broadcast_to(np.eye(corners.shape[1]), gradients.shape[:1]
                                               + (corners.shape[1],) * 2), atol=1e-14)


@pytest.mark.parametrize("cell_type", ["quad", "hexahedron"])
def test_extrapolation_reproduces_multilinear_fields(cell_type):
    from stitchmesh.cells import cell_type_info

    corners = cell_type_info(cell_type).reference
    nodal = np.random.default_rng(2).normal(size=len(corners))
    points, _ = gauss(corners.shape[1], 2)
    values, _ = shape_functions(cell_type, points)
    np.testing.assert_allclose(extrapolation(cell_type) @ (values @ nodal), nodal)


# -- assembly -----------------------------------------------------------------------------
@pytest.mark.parametrize("name", list(PATCH_MESHES))
def test_stiffness_is_symmetric_with_the_rigid_modes_as_null_space(name):
    mesh = PATCH_MESHES[name]
    lam, mu = Material(3.0, 0.25).lame(mesh.dim)
    matrix = stiffness(mesh, lambda g: elasticity_matrices(g, lam, mu), mesh.dim)
    assert abs(matrix - matrix.T).max() <= 1e-13 * abs(matrix).max()
    modes = _rigid_modes(mesh.points)
    assert np.abs(matrix @ modes).max() <= 1e-12 * abs(matrix).max() * np.abs(modes).max()
    # positive definite on the complement: a stretch has positive energy
    stretch = (mesh.points * np.arange(1, mesh.dim + 1)).ravel()
    assert stretch @ (matrix @ stretch) > 0


def test_element_matrix_of_a_unit_square_is_the_textbook_one():
    mesh = quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (1, 1))
    E, nu = 1.0, 0.3
    lam, mu = Material(E, nu, plane="stress").lame(2)
    local = elasticity_matrices(cell_geometry(mesh), lam, mu).reshape(8, 8)
    # the classical plane stress 4-node element, e.g. Kattan, MATLAB Guide to FEM
    k = np.array([1 / 2 - nu / 6, 1 / 8 + nu / 8, -1 / 4 - nu / 12, -1 / 8 + 3 * nu / 8,
                  -1 / 4 + nu / 12, -1 / 8 - nu / 8, nu / 6, 1 / 8 - 3 * nu / 8])
    order = [[0, 1, 2, 3, 4, 5, 6, 7], [1, 0, 7, 6, 5, 4, 3, 2], [2, 7, 0, 5, 6, 3, 4, 1],
             [3, 6, 5, 0, 7, 2, 1, 4], [4, 5, 6, 7, 0, 1, 2, 3], [5, 4, 3, 2, 1, 0, 7, 6],
             [6, 3, 4, 1, 2, 7, 0, 5], [7, 2, 1, 4, 3, 6, 5, 0]]
    expected = E / (1 - nu ** 2) * k[np.array(order)]
    np.testing.assert_allclose(local, expected, atol=1e-14)


def test_assembly_does_not_depend_on_the_chunk_size(monkeypatch):
    import stitchmesh.fem.assembly as assembly

    mesh = PATCH_MESHES["notched box + slab"]
    whole = assemble_system(mesh, Material(1.0, 0.3), [], [BodyForce([0, 0, 1.0])])
    monkeypatch.setattr(assembly, "CHUNK_CELLS", 7)
    pieces = assemble_system(mesh, Material(1.0, 0.3), [], [BodyForce([0, 0, 1.0])])
    assert abs(whole.matrix - pieces.matrix).max() <= 1e-15 * abs(whole.matrix).max()
    np.testing.assert_allclose(whole.rhs, pieces.rhs, atol=1e-16)


@pytest.mark.parametrize("name", list(PATCH_MESHES))
def test_stiffness_matches_scikit_fem(name):
    skfem = pytest.importorskip("skfem")
    from skfem.models.elasticity import lame_parameters, linear_elasticity
    from skfem.models.poisson import laplace

    from stitchmesh.fem.interop import to_skfem

    mesh = PATCH_MESHES[name]
    element = skfem.ElementQuad1() if mesh.dim == 2 else skfem.ElementHex1()
    basis = skfem.Basis(to_skfem(mesh), skfem.ElementVector(element), intorder=3)
    lam, mu = lame_parameters(2.0, 0.3)
    theirs = skfem.asm(linear_elasticity(lam, mu), basis)
    # scikit-fem numbers vector DOFs node by node too: DOF d a + i
    assert (basis.nodal_dofs == mesh.dim * np.arange(mesh.n) + np.arange(mesh.dim)[:, None]).all()
    ours = assemble_system(mesh, Material(2.0, 0.3)).matrix
    assert abs(ours - theirs).max() <= 1e-12 * abs(theirs).max()
    scalar = skfem.asm(laplace, skfem.Basis(to_skfem(mesh), element, intorder=3))
    conduction = assemble_system(mesh, ThermalMaterial(1.0)).matrix
    assert abs(conduction - scalar).max() <= 1e-12 * abs(scalar).max()


def test_scikit_fem_conversion_round_trip():
    skfem = pytest.importorskip("skfem")
    from stitchmesh.fem.interop import from_skfem, skfem_permutation, to_skfem

    assert skfem_permutation("quad").tolist() == [0, 1, 2, 3]
    assert skfem_permutation("hexahedron").tolist() == [0, 4, 3, 1, 7, 5, 2, 6]
    for mesh in PATCH_MESHES.values():
        converted = to_skfem(mesh)
        back = from_skfem(converted)
        assert (back.cells == mesh.cells).all() and (back.points == mesh.points).all()
        assert sorted(back.cell_sets) == sorted(mesh.cell_sets)
        # scikit-fem's own geometry agrees: the same cell volumes
        element = skfem.ElementQuad1() if mesh.dim == 2 else skfem.ElementHex1()
        volumes = skfem.Functional(lambda w: 1.0 + 0 * w.x[0]).elemental(
            skfem.Basis(converted, element))
        ours = cell_geometry(mesh).weights.sum(axis=1)
        np.testing.assert_allclose(volumes, ours, rtol=1e-12)


# -- supports, loads and their errors -----------------------------------------------------
def _bar(n=(8, 2)):
    return quadrilateral([[0, 0], [4, 0], [4, 1], [0, 1]], n)


def test_unknown_set_is_named_with_the_known_ones():
    with pytest.raises(FieldError, match=r"supports\[1\]\.set: unknown node set 'bottm' "
                                         r"\(known: bottom, left, right, top\)"):
        solve(_bar(), Material(1, 0.3), [Support("left"), Support("bottm")])
    with pytest.raises(FieldError, match=r"loads\[0\]\.set: unknown node set 'rigth'"):
        solve(_bar(), Material(1, 0.3), [Support("left")], [Traction("rigth", [1, 0])])


@pytest.mark.parametrize(("support", "match"), [
    (Support("left", components=["x", "w"]), r"components: expected 'all' or some of"),
    (Support("left", components=["x", "x"]), r"components: expected distinct"),
    (Support("left", value=[1, 2, 3]), r"value: expected a number or 2 numbers"),
    (Support("left", value=lambda x: np.zeros((len(x), 3))), r"value: the function returned"),
    (Symmetry("left"), None),
])
def test_support_errors(support, match):
    mesh = _bar()
    if match is None:
        solve(mesh, Material(1, 0.3), [support, Support("bottom", "y")])
        return
    with pytest.raises(FieldError, match=match):
        solve(mesh, Material(1, 0.3), [support])


def test_symmetry_needs_a_plane_normal_to_an_axis():
    from stitchmesh import quarter_annulus

    ring = quarter_annulus((1, 1), (2, 2), (4, 2), origin=(0, 0))
    with pytest.raises(FieldError, match=r"node set 'inner' does not lie on one plane"):
        solve(ring, Material(1, 0.3), [Symmetry("inner")])
    assert Symmetry("start").axis(ring, "s") == 1 and Symmetry("end").axis(ring, "s") == 0


def test_load_errors():
    mesh = _bar()
    supports = [Support("left")]
    with pytest.raises(FieldError, match=r"loads\[0\]\.type: an elasticity problem takes"):
        solve(mesh, Material(1, 0.3), supports, [Flux("right", 1.0)])
    with pytest.raises(FieldError, match=r"loads\[0\]\.type: a heat conduction problem"):
        solve(mesh, ThermalMaterial(1.0), supports, [Traction("right", [1, 0])])
    with pytest.raises(FieldError, match=r"loads\[0\]\.value: expected 2 number"):
        solve(mesh, Material(1, 0.3), supports, [Traction("right", [1, 0, 0])])
    with pytest.raises(FieldError, match=r"loads\[0\]\.cells: unknown cell set 'web'"):
        solve(mesh, Material(1, 0.3), supports, [BodyForce([0, 1], cells="web")])
    corner = mesh.with_sets({"corner": [0]})
    with pytest.raises(FieldError, match=r"holds no boundary edge"):
        solve(corner, Material(1, 0.3), supports, [Pressure("corner", 1.0)])
    with pytest.raises(FieldError, match=r"material.nu: expected a number in \(-1, 0.5\)"):
        Material(1.0, 0.5)
    with pytest.raises(ValueError, match=r"rigid-body motion"):
        solve(mesh, Material(1, 0.3), [Support("left", "x")])
    with pytest.raises(ValueError, match=r"rigid-body motion"):
        solve(mesh, Material(1, 0.3), [Support("left", "x")], solver="sparse")


def test_unsupported_meshes_are_refused():
    from stitchmesh import line

    with pytest.raises(ValueError, match=r"expected 'quad', 'quad8' or 'quad9' cells with 2D "
                                         r"points, or 'hexahedron', .* got 'line' cells"):
        solve(line([0, 0], [1, 0], 4), Material(1, 0.3))
    with pytest.raises(ValueError, match=r"got 'quad9' cells with 3D points"):
        square = quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (1, 1), order=2)
        flat = Mesh(np.column_stack([square.points, np.zeros(square.n)]), square.cells, "quad9")
        solve(flat, Material(1, 0.3))


def test_uniaxial_tension_plane_stress_and_strain_and_thickness():
    mesh = quadrilateral([[0, 0], [3, 0], [3, 1], [0, 1]], (6, 2))
    E, nu, s = 200.0, 0.3, 2.0
    for plane, strain_x, strain_y in (("stress", s / E, -nu * s / E),
                                      ("strain", s * (1 - nu ** 2) / E, -nu * (1 + nu) * s / E)):
        for thickness in (1.0, 0.25):
            solution = solve(mesh, Material(E, nu, plane, thickness),
                             [Symmetry("left"), Symmetry("bottom")],
                             [Traction("right", [s, 0.0])])
            np.testing.assert_allclose(solution.displacement,
                                       mesh.points * [strain_x, strain_y], atol=1e-13)
            expected = [s, 0, 0 if plane == "stress" else nu * s, 0, 0, 0]
            np.testing.assert_allclose(solution.stress, np.broadcast_to(expected, (mesh.n, 6)),
                                       atol=1e-12)
            # the reactions balance the applied force (times the thickness)
            assert solution.reactions[:, 0].sum() == pytest.approx(-s * 1.0 * thickness)


def test_pressure_body_force_and_reactions_3d():
    mesh = box(size=(2.0, 1.0, 3.0), divisions=(2, 2, 3), grading=(1.0, 1.3, 0.8))
    p, rho_g = 5.0, 0.7
    solution = solve(mesh, Material(100.0, 0.25), [Support("zmin")],
                     [Pressure("zmax", p), BodyForce([0, 0, -rho_g])], solver="sparse")
    total = solution.reactions.sum(axis=0)
    np.testing.assert_allclose(total, [0, 0, p * 2.0 + rho_g * 6.0], atol=1e-10)
    # a pressure as a function of the points: a linear profile, resultant by hand
    solution = solve(mesh, Material(100.0, 0.25), [Support("zmin")],
                     [Pressure("zmax", lambda x: x[:, 0])])
    assert solution.reactions[:, 2].sum() == pytest.approx(2.0 * 1.0 * 1.0)


def test_heat_slab_with_flux_and_source():
    mesh = quadrilateral([[0, 0], [2, 0], [2, 1], [0, 1]], (8, 2), grading=(1.4, 1.0))
    k, q = 3.0, 6.0
    # flux in at x = 2, temperature 1 at x = 0: T = 1 + q x / k
    solution = solve(mesh, ThermalMaterial(k), [Support("left", value=1.0)],
                     [Flux("right", q)])
    np.testing.assert_allclose(solution.temperature, 1 + q * mesh.points[:, 0] / k, atol=1e-12)
    np.testing.assert_allclose(solution.flux, np.broadcast_to([-q, 0], (mesh.n, 2)), atol=1e-11)
    # the heat put in leaves through the support
    assert solution.reactions.sum() == pytest.approx(-q * 1.0)
    # a uniform source in a slab held at 0 on both ends: the 1D nodal values are exact
    both = mesh.with_sets({"ends": np.union1d(mesh.node_sets["left"], mesh.node_sets["right"])})
    solution = solve(both, ThermalMaterial(k), [Support("ends")], [Source(4.0)])
    x = mesh.points[:, 0]
    np.testing.assert_allclose(solution.temperature, 4.0 * x * (2 - x) / (2 * k), atol=1e-12)


def test_agreeing_supports_overlap_and_conflicting_ones_are_refused():
    mesh = _bar()
    solution = solve(mesh, Material(1.0, 0.3),
                     [Support("left"), Support("right", "x", 0.25), Support("right", "x", 0.25),
                      Support("bottom", "y")])
    assert np.allclose(solution.displacement[mesh.node_sets["right"], 0], 0.25)
    with pytest.raises(ConflictingSupportsError, match=r"supports\[2\]\.value: 0\.25 conflicts "
                       r"with supports\[1\]'s 0\.5") as caught:
        solve(mesh, Material(1.0, 0.3), [Support("left"), Support("right", "x", 0.5),
                                          Support("right", "x", 0.25)])
    assert caught.value.items == ("supports[1]", "supports[2]")
    assert caught.value.values == (0.5, 0.25) and caught.value.component == "x"


# -- solvers ------------------------------------------------------------------------------
def _banded_spd(n=60, width=7, seed=3):
    rng = np.random.default_rng(seed)
    dense = np.zeros((n, n))
    for offset in range(1, width):
        values = rng.normal(size=n - offset)
        dense += np.diag(values, -offset) + np.diag(values, offset)
    dense += np.diag(np.abs(dense).sum(axis=1) + 1.0)
    return sp.csr_matrix(dense), dense


def test_banded_and_sparse_solvers_agree_with_dense():
    matrix, dense = _banded_spd()
    rhs = np.arange(60.0)
    x1, r1 = banded_cholesky(matrix, rhs)
    x2, r2 = sparse_direct(matrix, rhs)
    expected = np.linalg.solve(dense, rhs)
    np.testing.assert_allclose(x1, expected, rtol=1e-12)
    np.testing.assert_allclose(x2, expected, rtol=1e-12)
    assert r1.half_bandwidth == r2.half_bandwidth == 7 == matrix_half_bandwidth(matrix)
    assert r1.band_bytes == 8 * 7 * 60 == r1.factor_bytes
    assert r1.dofs == 60 and r1.solve_seconds >= r1.factor_seconds >= 0
    # several right-hand sides at once
    x3, _ = banded_cholesky(matrix, np.stack([rhs, 2 * rhs], axis=1))
    np.testing.assert_allclose(x3[:, 1], 2 * expected, rtol=1e-12)


def test_lower_band_layout():
    matrix, dense = _banded_spd(n=9, width=3)
    band = lower_band(matrix)
    assert band.shape == (3, 9)
    for i in range(9):
        for j in range(max(0, i - 2), i + 1):
            assert band[i - j, j] == dense[i, j]
    with pytest.raises(ValueError, match="half_bandwidth"):
        lower_band(matrix, 2)


def test_half_bandwidth_follows_the_node_numbering():
    # nodes numbered x fastest: a bar along x has a wide band, one along z a narrow one
    for divisions, size in (((8, 2, 2), (4.0, 1.0, 1.0)), ((2, 2, 8), (1.0, 1.0, 4.0))):
        mesh = box(size=size, divisions=divisions)
        h = int((mesh.cells.max(axis=1) - mesh.cells.min(axis=1)).max())
        system = assemble_system(mesh, Material(1.0, 0.3))
        assert matrix_half_bandwidth(system.matrix) == (h + 1) * 3  # the paper's (15)
    long = solve(box(size=(4.0, 1, 1), divisions=(8, 2, 2)), Material(1.0, 0.3),
                 [Support("xmin")], [Traction("xmax", [0, 0, 1])])
    short = solve(box(size=(1, 1, 4.0), divisions=(2, 2, 8)), Material(1.0, 0.3),
                  [Support("zmin")], [Traction("zmax", [1, 0, 0])])
    assert long.report.dofs == short.report.dofs == 3 * 9 * 8
    assert long.report.half_bandwidth > 2 * short.report.half_bandwidth
    assert long.report.band_bytes == 8 * long.report.half_bandwidth * long.report.dofs


def test_solvers_give_the_same_solution_on_a_stitched_mesh():
    mesh = kirsch_mesh(8)
    args = (Material(1.0, 0.3), [Symmetry("symmetry_x"), Symmetry("symmetry_y")],
            [Traction("outer_x", [1.0, 0.0])])
    a = solve(mesh, *args, solver="banded")
    b = solve(mesh, *args, solver="sparse")
    np.testing.assert_allclose(a.displacement, b.displacement, rtol=1e-9,
                               atol=1e-12 * np.abs(a.displacement).max())
    with pytest.raises(ValueError, match=r"solver: expected one of \[.auto., .banded."):
        solve(mesh, *args, solver="cg")


# -- recovery -----------------------------------------------------------------------------
def test_von_mises_of_simple_states():
    assert von_mises([1, 0, 0, 0, 0, 0]) == pytest.approx(1.0)
    assert von_mises([0, 0, 0, 1, 0, 0]) == pytest.approx(np.sqrt(3))
    assert von_mises([2, 2, 2, 0, 0, 0]) == pytest.approx(0.0)
    with pytest.raises(ValueError, match="6 Voigt components"):
        von_mises([1, 2, 3])


def test_nodal_stresses_of_a_linear_field_are_exact():
    mesh = PATCH_MESHES["notched box + slab"]
    gradient = np.array([[1.0, 2.0, 0.0], [0.0, -1.0, 0.5], [0.3, 0.0, 2.0]]) * 1e-3
    material = Material(10.0, 0.2)
    stress = nodal_stresses(mesh, material, mesh.points @ gradient.T)
    lam, mu = material.lame(3)
    eps = 0.5 * (gradient + gradient.T)
    sigma = lam * np.trace(eps) * np.eye(3) + 2 * mu * eps
    expected = sigma[[0, 1, 2, 0, 1, 0], [0, 1, 2, 1, 2, 2]]
    np.testing.assert_allclose(stress, np.broadcast_to(expected, stress.shape), atol=1e-15)


def test_l2_error_of_the_interpolant_converges_at_order_two():
    errors = []
    for n in (4, 8, 16):
        mesh = quadrilateral([[0, 0], [1, 0], [1.2, 1], [0, 0.8]], (n, n))
        def exact(x):
            return np.sin(x[:, 0]) * np.cos(2 * x[:, 1])
        error, norm = l2_error(mesh, exact(mesh.points), exact)
        errors.append(error / norm)
    slopes = np.diff(np.log(errors)) / np.log(0.5)
    assert np.all((slopes > 1.9) & (slopes < 2.1))


# -- exact solutions ----------------------------------------------------------------------
def _finite_difference_stress(displacement, x, lam, mu, h=1e-6):
    d = x.shape[1]
    grad = np.zeros((len(x), d, d))
    for j in range(d):
        step = np.zeros(d)
        step[j] = h
        grad[:, :, j] = (displacement(x + step) - displacement(x - step)) / (2 * h)
    eps = 0.5 * (grad + grad.transpose(0, 2, 1))
    return lam * np.einsum("pii->p", eps)[:, None, None] * np.eye(d) + 2 * mu * eps


def _divergence(stress, x, h=1e-5):
    d = x.shape[1]
    total = np.zeros((len(x), d))
    for j in range(d):
        step = np.zeros(d)
        step[j] = h
        total += (stress(x + step)[:, :, j] - stress(x - step)[:, :, j]) / (2 * h)
    return total


@pytest.mark.parametrize("plane", ["strain", "stress"])
def test_kirsch_solution_is_consistent(plane):
    rng = np.random.default_rng(4)
    angle = rng.uniform(0, 2 * np.pi, 20)
    radius = rng.uniform(1.2, 6.0, 20)
    x = np.stack([radius * np.cos(angle), radius * np.sin(angle)], axis=1)
    E, nu, a = 3.0, 0.3, 1.0
    lam, mu = Material(E, nu, plane).lame(2)
    fd = _finite_difference_stress(lambda p: kirsch_displacement(p, a, 1.0, E, nu, plane),
                                   x, lam, mu)
    np.testing.assert_allclose(fd, kirsch_stress(x, a), atol=1e-8)
    assert np.abs(_divergence(lambda p: kirsch_stress(p, a), x)).max() < 1e-8
    hole = np.stack([np.cos(angle), np.sin(angle)], axis=1)
    assert np.abs(np.einsum("pij,pj->pi", kirsch_stress(hole, a), hole)).max() < 1e-14
    np.testing.assert_allclose(kirsch_stress([[0.0, 1.0]], a)[0], [[3, 0], [0, 0]], atol=1e-15)
    np.testing.assert_allclose(kirsch_stress([[1e4, 2e4]], a)[0], [[1, 0], [0, 0]], atol=1e-7)
    on_axes = kirsch_displacement([[0.0, 2.0], [3.0, 0.0]], a, 1.0, E, nu, plane)
    assert on_axes[0, 0] == pytest.approx(0, abs=1e-15)
    assert on_axes[1, 1] == pytest.approx(0, abs=1e-15)


def test_goodier_solution_is_consistent():
    rng = np.random.default_rng(5)
    direction = rng.normal(size=(20, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    x = direction * rng.uniform(1.2, 6.0, (20, 1))
    E, nu, a = 2.0, 0.3, 1.0
    lam, mu = Material(E, nu).lame(3)
    fd = _finite_difference_stress(lambda p: goodier_displacement(p, a, 1.0, E, nu), x, lam, mu)
    np.testing.assert_allclose(fd, goodier_stress(x, a, 1.0, nu), atol=1e-8)
    assert np.abs(_divergence(lambda p: goodier_stress(p, a, 1.0, nu), x)).max() < 1e-8
    cavity = goodier_stress(direction * a, a, 1.0, nu)
    assert np.abs(np.einsum("pij,pj->pi", cavity, direction)).max() < 1e-14
    far = goodier_stress([[300.0, 200.0, 400.0]], a, 1.0, nu)[0]
    np.testing.assert_allclose(far, np.diag([0, 0, 1.0]), atol=1e-6)
    equator = goodier_stress([[a, 0, 0], [0, a, 0]], a, 1.0, nu)[:, 2, 2]
    np.testing.assert_allclose(equator, goodier_concentration(nu))
    assert goodier_concentration(0.3) == pytest.approx(2.0454545)


# -- validation ---------------------------------------------------------------------------
def test_kirsch_hoop_stress_within_two_percent():
    check = kirsch(16)
    assert check.reference == 3.0
    assert check.relative_error < 0.02, check


def test_kirsch_l2_error_converges_at_order_two():
    _, errors, check = kirsch_convergence((8, 16, 32, 64))
    assert np.all(np.diff(errors) < 0)
    assert 1.7 <= check.computed <= 2.3, check


def test_goodier_equator_stress_within_five_percent():
    check = goodier(6, 6, 3)
    assert check.relative_error < 0.05, check


@pytest.mark.slow
def test_goodier_fine_mesh():
    check = goodier(12, 12, 4, grading=1.5, renumber=True, solver="banded")
    assert check.relative_error < 0.01, check


@pytest.mark.parametrize("kind", ["displacement", "traction", "heat"])
@pytest.mark.parametrize("name", list(PATCH_MESHES))
def test_patch_test_to_round_off(name, kind):
    check = patch_test(PATCH_MESHES[name], kind)
    assert check.computed < 1e-12, check


@settings(max_examples=25, deadline=None)
@given(corners=st.lists(st.floats(-0.25, 0.25), min_size=8, max_size=8),
       gx=st.floats(0.6, 1.6), gy=st.floats(0.6, 1.6),
       nx=st.integers(1, 5), ny=st.integers(1, 5))
def test_patch_test_on_random_graded_quadrilaterals(corners, gx, gy, nx, ny):
    base = np.array([[0, 0], [2, 0], [2, 1.5], [0, 1.5]], dtype=float)
    vertices = base + np.reshape(corners, (4, 2))
    mesh = quadrilateral(vertices, (nx, ny), grading=(gx, gy))
    assert patch_test(mesh.with_sets({"boundary": np.unique(
        np.concatenate([mesh.node_sets[s] for s in ("bottom", "right", "top", "left")]))}),
        "traction").computed < 1e-11


# -- output -------------------------------------------------------------------------------
def test_write_solution_round_trip(tmp_path):
    from stitchmesh.io import read

    mesh = kirsch_mesh(4)
    solution = solve(mesh, Material(1.0, 0.3), [Symmetry("symmetry_x"), Symmetry("symmetry_y")],
                     [Traction("outer_x", [1.0, 0.0])])
    path = tmp_path / "kirsch.vtu"
    write_solution(solution, path)
    data = meshio.read(path)
    np.testing.assert_allclose(data.point_data["displacement"][:, :2], solution.displacement)
    assert data.point_data["stress"].shape == (mesh.n, 6)
    np.testing.assert_allclose(data.point_data["von_mises"], solution.von_mises)
    back = read(path)
    assert back.dim == 2 and (back.cells == mesh.cells).all()
    assert sorted(back.node_sets) == sorted(mesh.node_sets)
    heat = solve(mesh, ThermalMaterial(1.0), [Support("hole", value=1.0)])
    write_solution(heat, path)
    assert set(meshio.read(path).point_data) >= {"temperature", "heat_flux", "reaction"}
    with pytest.raises(ValueError, match=r"results are written as .vtu"):
        write_solution(heat, tmp_path / "x.msh")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["kirsch.vtu"]


def test_write_solution_leaves_the_old_file_on_failure(tmp_path, monkeypatch):
    mesh = _bar()
    solution = solve(mesh, Material(1, 0.3), [Support("left")])
    path = tmp_path / "out.vtu"
    path.write_text("old")

    def broken(*args, **kwargs):
        raise OSError("disk full")

    from stitchmesh.formats import vtu

    monkeypatch.setattr(vtu._Encoder, "text", broken)  # stitchmesh's VTU writer, midway
    with pytest.raises(OSError, match="disk full"):
        write_solution(solution, path)
    assert path.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["out.vtu"]


# -- model files --------------------------------------------------------------------------
PLATE = plate_toml(divisions=8, E=1.0, load=1.0)


def test_model_file_solves_like_the_python_api(tmp_path):
    path = tmp_path / "plate.toml"
    path.write_text(PLATE)
    build, solution = solve_model(path)
    mesh = build.mesh
    expected = solve(mesh, Material(1.0, 0.3, "stress"), [Symmetry("left"), Symmetry("top")],
                     [Traction("right", [1.0, 0.0])])
    np.testing.assert_allclose(solution.displacement, expected.displacement)
    assert build.renumbered is not None
    # renumbering narrowed the band of the composed mesh
    composed = solve(build.composed, Material(1.0, 0.3, "stress"),
                     [Symmetry("left"), Symmetry("top")], [Traction("right", [1.0, 0.0])])
    assert solution.report.half_bandwidth <= composed.report.half_bandwidth


@pytest.mark.parametrize(("old", "new", "match"), [
    ('set = "right"', 'set = "rigth"',
     r"plate.toml:28: load\[1\]\.set: unknown node set 'rigth' \(known: bottom, left, notch, "
     r"right, top\)"),
    ('set = "top"', 'set = "tpo"', r"plate.toml:23: support\[2\]\.set: unknown node set 'tpo'"),
    ("nu = 0.3", "nu = 0.6", r"plate.toml:15: material\.nu: expected a number in \(-1, 0.5\)"),
    ("nu = 0.3", "nu = 0.3\nyoung = 2", r"plate.toml:16: material\.young: unknown key"),
    ('type = "traction"', 'type = "tractoin"',
     r"plate.toml:27: load\[1\]\.type: unknown load type 'tractoin' \(did you mean "
     r"'traction'\?\)"),
    ('value = [1.0, 0.0]', 'value = 1.0', r"load\[1\]\.value: expected a list of numbers"),
    ("symmetry = true\n\n[[support]]", "symmetry = true\ncomponents = [\"x\"]\n\n[[support]]",
     r"support\[1\]\.components: a symmetry plane fixes"),
    ('type = "traction"', 'type = "flux"', r"load\[1\]\.type: an elasticity problem takes"),
])
def test_model_file_errors_name_field_and_line(tmp_path, old, new, match):
    path = tmp_path / "plate.toml"
    assert old in PLATE
    path.write_text(PLATE.replace(old, new, 1))
    with pytest.raises(ModelError, match=match):
        solve_model(path)


def test_model_file_heat_problem(tmp_path):
    text = PLATE.split("[material]")[0] + """
[material]
conductivity = 2.0

[[support]]
set = "notch"
value = 10.0

[[load]]
type = "flux"
set = "right"
value = -1.0
"""
    path = tmp_path / "heat.toml"
    path.write_text(text)
    _, solution = solve_model(path, solver="sparse")
    assert solution.kind == "heat"
    assert solution.temperature.max() == pytest.approx(10.0)
    assert solution.reactions.sum() == pytest.approx(5.0)  # the heat drawn out at x = 5


def test_parse_problem_requires_a_material():
    with pytest.raises(ModelError, match=r"material: no \[material\] table"):
        parse_problem({"support": [{"set": "a"}]})
    problem = parse_problem({"material": {"E": 1.0, "nu": 0.25},
                             "support": [{"set": "a", "components": ["x"], "value": 0.5}],
                             "load": [{"type": "body_force", "value": [0, 0, -1]}]})
    assert problem.supports[0] == Support("a", ["x"], 0.5)
    assert problem.load_labels == ("load[1]",)
    assert json.dumps(problem.support_labels)


def test_mesh_is_not_changed_by_solving():
    mesh = _bar()
    before = (mesh.points.copy(), mesh.cells.copy())
    solve(mesh, Material(1, 0.3), [Support("left")], [BodyForce(lambda x: np.ones_like(x))])
    assert (mesh.points == before[0]).all() and (mesh.cells == before[1]).all()
    assert isinstance(mesh, Mesh)


@pytest.mark.parametrize("cells", [(3, 2, 2), (1, 1, 5)])
def test_the_pattern_found_range_by_range_is_the_same_matrix(monkeypatch, cells):
    import stitchmesh.fem.assembly as assembly

    mesh = box((1.0, 1.0, 1.0), cells, order=2)
    material = Material(1.0, 0.3)

    def kernel(geometry):
        return elasticity_matrices(geometry, *material.lame(3))

    whole = stiffness(mesh, kernel, 3)
    monkeypatch.setattr(assembly, "UNIQUE_RANGE_ENTRIES", 97)  # many ranges, some empty
    ranged = stiffness(mesh, kernel, 3)
    assert (whole != ranged).nnz == 0 and whole.nnz == ranged.nnz
