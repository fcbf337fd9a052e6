"""Tests of stitchmesh.fem with cells that have mid nodes: quad8, quad9, hexahedron20,
hexahedron27 (reference cells and rules, assembly against scikit-fem, patch tests,
curved facet loads, stress recovery, Kirsch against the linear cells, convergence,
output, model files and ``stitchmesh solve``)."""

from __future__ import annotations

import json

import meshio
import numpy as np
import pytest
from plate_models import plate_toml

import stitchmesh as sm
from stitchmesh import Mesh
from stitchmesh.cells import cell_type_info
from stitchmesh.cli import main
from stitchmesh.fem import (
    BodyForce,
    Flux,
    Material,
    Pressure,
    Support,
    Symmetry,
    ThermalMaterial,
    Traction,
    assemble_system,
    nodal_stresses,
    solve,
    write_solution,
)
from stitchmesh.fem.assembly import (
    CHUNK_CELLS,
    cell_geometry,
    chunk_size,
    elasticity_matrices,
    stiffness,
)
from stitchmesh.fem.modelfile import solve_model
from stitchmesh.fem.recovery import cell_node_stresses, gauss_stresses
from stitchmesh.fem.reference import (
    extrapolation,
    facet_type,
    gauss,
    points_per_axis,
    shape_functions,
)
from stitchmesh.fem.validation import (
    kirsch,
    kirsch_convergence,
    kirsch_mesh,
    patch_meshes,
    patch_test,
    quadratic_patch_meshes,
    quadratic_patch_test,
)

QUADRATIC = ["quad8", "quad9", "hexahedron20", "hexahedron27"]
FAMILIES = {"lagrange": False, "serendipity": True}
CURVED = {(family, name): mesh for family, serendipity in FAMILIES.items()
          for name, mesh in patch_meshes(2, serendipity).items()}
STRAIGHT = {(family, name): mesh for family, serendipity in FAMILIES.items()
            for name, mesh in quadratic_patch_meshes(serendipity).items()}


def _rigid_modes(points: np.ndarray) -> np.ndarray:
    n, d = points.shape
    modes = [np.tile(np.eye(d)[k], n) for k in range(d)]
    for i, j in [(0, 1)] if d == 2 else [(0, 1), (1, 2), (0, 2)]:
        u = np.zeros((n, d))
        u[:, i], u[:, j] = -points[:, j], points[:, i]
        modes.append(u.ravel())
    return np.stack(modes, axis=1)


# -- reference cells and rules -------------------------------------------------------------
@pytest.mark.parametrize("cell_type", ["line3", *QUADRATIC])
def test_quadratic_shape_functions(cell_type):
    info = cell_type_info(cell_type)
    values, gradients = shape_functions(cell_type, info.reference)
    np.testing.assert_allclose(values, np.eye(info.nodes_per_cell), atol=1e-13)
    xi = np.random.default_rng(1).random((6, info.dim))
    values, gradients = shape_functions(cell_type, xi)
    assert gradients.shape == (6, info.dim, info.nodes_per_cell)  # as cells.shape_gradients
    np.testing.assert_allclose(values.sum(axis=1), 1.0)
    np.testing.assert_allclose(values @ info.reference, xi, atol=1e-14)
    # the gradients are the derivatives of the values
    h = 1e-6
    for k in range(info.dim):
        step = np.zeros(info.dim)
        step[k] = h
        numeric = (shape_functions(cell_type, xi + step)[0]
                   - shape_functions(cell_type, xi - step)[0]) / (2 * h)
        np.testing.assert_allclose(gradients[:, k, :], numeric, atol=1e-8)


def test_rules_and_facet_types():
    assert [points_per_axis(t) for t in ("quad", "hexahedron", *QUADRATIC)] == [2, 2, 3, 3, 3, 3]
    assert [facet_type(t) for t in ("quad", "quad8", "quad9", "hexahedron", "hexahedron20",
                                    "hexahedron27")] == ["line", "line3", "line3", "quad",
                                                         "quad8", "quad9"]
    with pytest.raises(ValueError, match=r"cell_type: expected one of .* got 'line3'"):
        facet_type("line3")
    # the facet columns of the cells are in the node order of the facet type
    for cell_type in QUADRATIC:
        info = cell_type_info(cell_type)
        facet = cell_type_info(facet_type(cell_type))
        for row in info.facets:
            corners = info.reference[row[:facet.corners]]
            # map the facet's reference nodes through its corners (multilinear): the cell's
            # nodes of that facet sit there
            values, _ = shape_functions(facet.linear, facet.reference)
            np.testing.assert_allclose(values @ corners, info.reference[row], atol=1e-15)


@pytest.mark.parametrize("cell_type", QUADRATIC)
def test_three_point_rule_integrates_an_affine_cell_exactly(cell_type):
    dim = cell_type_info(cell_type).dim
    square = [[0, 0], [1, 0], [1, 1], [0, 1]]
    serendipity = cell_type in ("quad8", "hexahedron20")
    cell = (sm.quadrilateral(square, (1, 1), order=2, serendipity=serendipity) if dim == 2
            else sm.box(divisions=(1, 1, 1), order=2, serendipity=serendipity))
    shear = np.array([[2.0, 0.4, 0.1], [0.3, 1.5, -0.2], [0.0, 0.2, 1.2]])[:dim, :dim]
    cell = Mesh(cell.points @ shear.T, cell.cells, cell.cell_type)
    assert cell.cell_type == cell_type
    lam, mu = Material(1.0, 0.3).lame(dim)
    three = elasticity_matrices(cell_geometry(cell), lam, mu)
    five = elasticity_matrices(cell_geometry(cell, points_per_axis=5), lam, mu)
    two = elasticity_matrices(cell_geometry(cell, points_per_axis=2), lam, mu)
    np.testing.assert_allclose(three, five, atol=1e-14 * np.abs(five).max())
    assert np.abs(two - five).max() > 1e-3 * np.abs(five).max()  # 2 points are not enough


@pytest.mark.parametrize("cell_type", QUADRATIC)
def test_extrapolation_evaluates_the_bilinear_field_at_every_node(cell_type):
    info = cell_type_info(cell_type)
    matrix = extrapolation(cell_type)
    assert matrix.shape == (info.nodes_per_cell, 2 ** info.dim)
    coefficients = np.random.default_rng(2).normal(size=info.dim + 1)

    def field(x):
        return coefficients[0] + x @ coefficients[1:] + 0.7 * x[:, 0] * x[:, 1]

    points, _ = gauss(info.dim, 2)
    np.testing.assert_allclose(matrix @ field(points), field(info.reference), atol=1e-13)


# -- assembly --------------------------------------------------------------------------------
@pytest.mark.parametrize("key", list(CURVED), ids=lambda k: f"{k[0]}-{k[1]}")
def test_quadratic_stiffness_is_symmetric_with_the_rigid_modes_as_null_space(key):
    mesh = CURVED[key]
    lam, mu = Material(3.0, 0.25).lame(mesh.dim)
    matrix = stiffness(mesh, lambda g: elasticity_matrices(g, lam, mu), mesh.dim)
    assert abs(matrix - matrix.T).max() <= 1e-13 * abs(matrix).max()
    modes = _rigid_modes(mesh.points)
    assert np.abs(matrix @ modes).max() <= 1e-12 * abs(matrix).max() * np.abs(modes).max()


def test_chunks_are_sized_by_the_element_matrix(monkeypatch):
    import stitchmesh.fem.assembly as assembly

    linear = sm.box(divisions=(1, 1, 1))
    square = sm.quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (1, 1), order=2)
    assert chunk_size(linear) == CHUNK_CELLS == chunk_size(square)
    assert chunk_size(sm.box(divisions=(1, 1, 1), order=2)) == CHUNK_CELLS * 576 // 81 ** 2
    mesh = CURVED[("lagrange", "notched box + slab")]
    whole = assemble_system(mesh, Material(1.0, 0.3), [], [BodyForce([0, 0, 1.0])])
    monkeypatch.setattr(assembly, "CHUNK_CELLS", 20)
    assert chunk_size(mesh) == 1
    pieces = assemble_system(mesh, Material(1.0, 0.3), [], [BodyForce([0, 0, 1.0])])
    assert abs(whole.matrix - pieces.matrix).max() <= 1e-15 * abs(whole.matrix).max()
    np.testing.assert_allclose(whole.rhs, pieces.rhs, atol=1e-16)


@pytest.mark.parametrize("key", list(CURVED), ids=lambda k: f"{k[0]}-{k[1]}")
def test_quadratic_stiffness_matches_scikit_fem(key):
    skfem = pytest.importorskip("skfem")
    from skfem.models.elasticity import lame_parameters, linear_elasticity
    from skfem.models.poisson import laplace

    from stitchmesh.fem.interop import SKFEM_ELEMENTS, skfem_dofs, to_skfem

    mesh = CURVED[key]
    if mesh.m > 60:  # keep scikit-fem's part short: the first cells only
        mesh = _first_cells(mesh, 60)
    element = getattr(skfem, SKFEM_ELEMENTS[mesh.cell_type])()
    assert type(element).__name__ in {"ElementQuadS2", "ElementQuad2", "ElementHexS2",
                                      "ElementHex2"}
    converted = to_skfem(mesh)  # curved: MeshQuad2 / MeshHex2 geometry
    # intorder 5: the same 3-point tensor Gauss rule as ours
    basis = skfem.Basis(converted, skfem.ElementVector(element), intorder=5)
    nodes = skfem_dofs(mesh, basis)
    assert np.unique(nodes).size == mesh.n
    d = mesh.dim
    np.testing.assert_allclose(basis.doflocs[:, d * nodes].T, mesh.points, atol=1e-14)
    lam, mu = lame_parameters(2.0, 0.3)
    theirs = skfem.asm(linear_elasticity(lam, mu), basis)
    order = (d * nodes[:, None] + np.arange(d)).ravel()
    theirs = theirs[order][:, order]
    ours = assemble_system(mesh, Material(2.0, 0.3)).matrix
    assert abs(ours - theirs).max() <= 1e-12 * abs(theirs).max()
    scalar_basis = skfem.Basis(converted, element, intorder=5)
    scalar = skfem.asm(laplace, scalar_basis)[skfem_dofs(mesh, scalar_basis)][
        :, skfem_dofs(mesh, scalar_basis)]
    conduction = assemble_system(mesh, ThermalMaterial(1.0)).matrix
    assert abs(conduction - scalar).max() <= 1e-12 * abs(scalar).max()


def _first_cells(mesh: Mesh, count: int) -> Mesh:
    cells = mesh.cells[:count]
    used, inverse = np.unique(cells, return_inverse=True)
    return Mesh(mesh.points[used], inverse.reshape(cells.shape), mesh.cell_type, {}, {},
                mesh.name)


def test_scikit_fem_conversion_of_quadratic_meshes():
    pytest.importorskip("skfem")
    from skfem.io.meshio import INV_HEX_MAPPING

    from stitchmesh.fem.interop import from_skfem, skfem_permutation, to_skfem

    assert skfem_permutation("hexahedron27").tolist() == list(INV_HEX_MAPPING)
    assert skfem_permutation("hexahedron20").tolist() == list(INV_HEX_MAPPING[:20])
    assert skfem_permutation("quad9").tolist() == list(range(9))
    for (family, _), mesh in CURVED.items():
        back = from_skfem(to_skfem(mesh))
        lagrange = {"quad8": "quad9", "hexahedron20": "hexahedron27"}.get(mesh.cell_type,
                                                                          mesh.cell_type)
        assert back.cell_type == lagrange and back.m == mesh.m
        # every node is where it was; serendipity meshes gain their face and cell centres
        corners = back.points[back.cells[:, :mesh.cells.shape[1]]]
        np.testing.assert_allclose(corners, mesh.points[mesh.cells], atol=1e-14)
        # the same volumes: the completion keeps the serendipity geometry
        np.testing.assert_allclose(cell_geometry(back).weights.sum(axis=1),
                                   cell_geometry(mesh).weights.sum(axis=1), rtol=1e-12)
        if family == "lagrange":
            assert back.n == mesh.n


# -- patch tests -----------------------------------------------------------------------------
@pytest.mark.parametrize("kind", ["displacement", "traction", "heat"])
@pytest.mark.parametrize("key", list(CURVED), ids=lambda k: f"{k[0]}-{k[1]}")
def test_linear_fields_on_curved_quadratic_meshes(key, kind):
    mesh = CURVED[key]
    assert mesh.cell_type in QUADRATIC
    check = patch_test(mesh, kind)
    assert check.computed < 1e-12, check


@pytest.mark.parametrize("kind", ["displacement", "traction", "stress", "heat"])
@pytest.mark.parametrize("key", list(STRAIGHT), ids=lambda k: f"{k[0]}-{k[1]}")
def test_quadratic_fields_are_reproduced(key, kind):
    check = quadratic_patch_test(STRAIGHT[key], kind, solver="sparse" if kind == "heat"
                                 else "banded")
    assert check.computed < 1e-11, check


def test_quadratic_patch_tests_can_fail():
    # serendipity cells are not quadratically complete on distorted quadrilaterals, and
    # linear cells never are: the tests detect it
    from stitchmesh.shapes._grid import drop_centres

    as_quad8 = drop_centres(quadratic_patch_meshes(serendipity=False)["quadrilaterals"])
    assert as_quad8.cell_type == "quad8"
    assert quadratic_patch_test(as_quad8, "displacement").computed > 1e-7
    linear = patch_meshes()["quadrilaterals"]
    assert quadratic_patch_test(linear, "displacement").computed > 1e-4


# -- supports and loads on sets with mid nodes, curved facets -------------------------------
@pytest.mark.parametrize("serendipity", [False, True])
def test_consistent_loads_on_quadratic_edges_and_supports_on_mid_nodes(serendipity):
    mesh = sm.quadrilateral([[0, 0], [4, 0], [4, 1], [0, 1]], (4, 1), order=2,
                            serendipity=serendipity)
    right = mesh.node_sets["right"]
    assert len(right) == 3  # two corners and the mid node
    solution = solve(mesh, Material(100.0, 0.3, "stress"), [Support("left")],
                     [Traction("right", [0.0, 3.0])])
    # a uniform traction on a quadratic edge of length 1: 1/6, 2/3, 1/6 of the force
    system = assemble_system(mesh, Material(100.0, 0.3, "stress"), [Support("left")],
                             [Traction("right", [0.0, 3.0])])
    forces = system.rhs.reshape(mesh.n, 2)[right, 1]
    np.testing.assert_allclose(np.sort(forces), [0.5, 0.5, 2.0], atol=1e-14)
    left = mesh.node_sets["left"]
    assert len(left) == 3 and np.all(solution.displacement[left] == 0.0)
    np.testing.assert_allclose(solution.reactions[:, 1].sum(), -3.0)


@pytest.mark.parametrize("order", [1, 2])
def test_flux_through_a_curved_hole_sees_the_arc_length(order):
    radius, q = 1.0, 2.0
    errors = []
    for serendipity in (False, True) if order == 2 else (False,):
        ring = sm.quarter_annulus((radius, radius), (3, 3), (4, 2), order=order,
                                  serendipity=serendipity, origin=(0, 0))
        solution = solve(ring, ThermalMaterial(1.0), [Support("outer")], [Flux("inner", q)])
        # the heat put in through the quarter circle leaves through the outer side
        errors.append(abs(-solution.reactions.sum() / (q * np.pi * radius / 2) - 1.0))
    if order == 1:
        assert max(errors) > 5e-3  # four chords: 6.4e-3 short
    else:
        assert max(errors) < 5e-5  # four parabolic arcs


def test_loads_on_a_spherical_cavity_use_curved_quad8_and_quad9_faces():
    a, p = 0.9, 1.5
    for serendipity in (False, True):
        notched = sm.box_with_spherical_notch((2.0, 2.0, 2.0), a, (3, 2), order=2,
                                              serendipity=serendipity)
        heat = solve(notched, ThermalMaterial(1.0), [Support("xmax")], [Flux("notch", p)],
                     solver="sparse")
        # an eighth of the sphere: area π a² / 2
        assert -heat.reactions.sum() == pytest.approx(p * np.pi * a * a / 2, rel=2e-4)
        solution = solve(notched, Material(10.0, 0.3), [Symmetry(s) for s in
                                                        ("xmin", "ymin", "zmin")],
                         [Pressure("notch", p)], solver="sparse")
        # the resultant of the pressure is p π a² / 4 along each axis
        np.testing.assert_allclose(solution.reactions.sum(axis=0), -p * np.pi * a * a / 4,
                                   rtol=2e-4)


# -- stress recovery -------------------------------------------------------------------------
def test_quadratic_stresses_are_evaluated_at_the_nodes():
    mesh = STRAIGHT[("lagrange", "quadrilaterals")]
    u = np.random.default_rng(3).normal(size=(mesh.n, 2)) * 1e-3
    material = Material(10.0, 0.25)
    per_cell = cell_node_stresses(mesh, material, u)
    assert per_cell.shape == (mesh.m, 9, 6)
    assert gauss_stresses(mesh, material, u).shape == (mesh.m, 4, 6)
    # at a node of one cell only (a corner of the mesh) the nodal stress is that cell's
    corner = 0
    cells = np.flatnonzero((mesh.cells == corner).any(axis=1))
    assert len(cells) == 1
    local = int(np.flatnonzero(mesh.cells[cells[0]] == corner)[0])
    np.testing.assert_allclose(nodal_stresses(mesh, material, u, "average")[corner],
                               per_cell[cells[0], local])
    # the centre node of a quad9 belongs to one cell: its stress is the cell's own field there
    centre = mesh.cells[0, 8]
    geometry = cell_geometry(mesh, [0], xi=[[0.5, 0.5]])
    grad = np.einsum("ai,aj->ij", u[mesh.cells[0]], geometry.gradients[0, 0])
    lam, mu = material.lame(2)
    strain = 0.5 * (grad + grad.T)
    expected_xx = lam * np.trace(strain) + 2 * mu * strain[0, 0]
    assert nodal_stresses(mesh, material, u, "average")[centre, 0] == pytest.approx(expected_xx)


# -- Kirsch and convergence ------------------------------------------------------------------
def test_kirsch_quadratic_cells_beat_linear_ones_at_the_same_node_count():
    linear, lagrange = kirsch_mesh(16), kirsch_mesh(8, order=2)
    serendipity = kirsch_mesh(8, order=2, serendipity=True)
    assert linear.n == lagrange.n == 561 and serendipity.n == 433
    # the same recovery for both: the cells' values averaged at the nodes
    bilinear = kirsch(16, recovery="average")
    biquadratic = kirsch(8, order=2, recovery="average")
    quad8 = kirsch(8, order=2, serendipity=True, recovery="average")
    assert "quad9, n=8, 561 nodes, average" in biquadratic.case
    assert biquadratic.relative_error < 0.02 and quad8.relative_error < 0.02
    # closer to 3σ: measured 9.8e-4 (quad9) and 7.9e-4 (quad8, fewer nodes) against 7.6e-3
    assert biquadratic.relative_error < 0.3 * bilinear.relative_error, (biquadratic, bilinear)
    assert quad8.relative_error < 0.3 * bilinear.relative_error, (quad8, bilinear)


def test_kirsch_l2_error_of_quadratic_cells_converges_at_order_three():
    _, errors, check = kirsch_convergence((4, 8, 16, 32), order=2)
    assert np.all(np.diff(errors) < 0)
    assert check.reference == 3.0
    assert 2.7 <= check.computed <= 3.3, check
    _, _, check8 = kirsch_convergence((4, 8, 16), order=2, serendipity=True)
    assert 2.7 <= check8.computed <= 3.3, check8
    # and at equal element counts, far below the bilinear error
    _, linear, _ = kirsch_convergence((8, 16))
    assert np.all(errors[1:3] < 0.2 * linear)


# -- output, model files, CLI ----------------------------------------------------------------
@pytest.mark.parametrize("key", [("lagrange", "ellipse + ring"),
                                 ("serendipity", "notched box + slab")],
                         ids=lambda k: f"{k[0]}-{k[1]}")
def test_write_quadratic_solution(tmp_path, key):
    from stitchmesh.io import read

    mesh = CURVED[key]
    solution = solve(mesh, Material(1.0, 0.3), [Support("boundary", value=lambda x: 1e-3 * x)])
    path = tmp_path / "result.vtu"
    write_solution(solution, path)
    data = meshio.read(path)
    assert [block.type for block in data.cells] == [mesh.cell_type]
    np.testing.assert_array_equal(data.cells[0].data, mesh.cells)
    np.testing.assert_allclose(data.point_data["displacement"][:, :mesh.dim],
                               solution.displacement)
    assert data.point_data["stress"].shape == (mesh.n, 6)
    back = read(path)
    assert back.cell_type == mesh.cell_type and (back.cells == mesh.cells).all()
    np.testing.assert_array_equal(back.points[:, :mesh.dim], mesh.points)


def quadratic_model(serendipity: str) -> str:
    """The plate in quadratic cells; `serendipity` is the TOML word, "true" or "false"."""
    return plate_toml(divisions=4, subarea_extra=f"order = 2\nserendipity = {serendipity}")


@pytest.mark.parametrize("serendipity", ["false", "true"])
def test_model_file_with_order_two(tmp_path, capsys, serendipity):
    path = tmp_path / "plate.toml"
    path.write_text(quadratic_model(serendipity))
    build, solution = solve_model(path)
    mesh = build.mesh
    assert mesh.cell_type == ("quad8" if serendipity == "true" else "quad9")
    expected = solve(mesh, Material(1000.0, 0.3, "stress"),
                     [Symmetry("left"), Symmetry("top")], [Traction("right", [10.0, 0.0])])
    np.testing.assert_allclose(solution.displacement, expected.displacement)
    out = tmp_path / "plate.vtu"
    assert main(["solve", str(path), "-o", str(out), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["n"] == mesh.n and report["dofs"] == 2 * mesh.n - len(
        np.union1d(mesh.node_sets["left"], mesh.node_sets["top"]))
    assert report["max_von_mises"] == pytest.approx(float(expected.von_mises.max()))
    assert meshio.read(out).cells[0].type == mesh.cell_type


def test_validation_list_has_the_quadratic_cases():
    from stitchmesh.fem.validation import run_all

    checks = {c.case: c for c in run_all()}
    linear = checks["kirsch hoop stress at the hole, 90 deg from the load (n=16, average)"]
    quad9 = checks["kirsch hoop stress at the hole, 90 deg from the load (quad9, n=8, 561 nodes, "
                   "average)"]
    assert quad9.relative_error < linear.relative_error
    slope = checks["kirsch L2 displacement error slope (quad9, n=4,8,16,32)"]
    assert slope.reference == 3.0 and slope.relative_error < 0.1
    patches = [c for c in checks.values() if "patch test" in c.case]
    assert len(patches) == 9 + 2 * (9 + 8)
    assert all(c.computed < 1e-11 for c in patches), [c for c in patches if c.computed >= 1e-11]
    assert any("hexahedron20" in c.case and "goodier" in c.case for c in checks.values())
