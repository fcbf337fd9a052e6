"""Element quality of cells with and without mid nodes, and as ``stitchmesh info`` reports it."""

import json

import numpy as np
import pytest

import stitchmesh as sm
from stitchmesh.cells import CELL_TYPES, QUADRATIC_TYPES, cell_type_info
from stitchmesh.cli import main
from stitchmesh.quality import corner_jacobians, edge_lengths, node_jacobians, scaled_jacobians

SOLID_TYPES = sorted(name for name, info in CELL_TYPES.items() if info.dim >= 2)
QUADRATIC = sorted(name for name in SOLID_TYPES if cell_type_info(name).order == 2)


def affine_cell(name, seed=0):
    """One cell of type `name`: its reference nodes through a random orientation-keeping affine map.

    Returns the points, the (1, nu) cells and the map's matrix.
    """
    info = cell_type_info(name)
    rng = np.random.default_rng(seed)
    while True:
        matrix = np.eye(info.dim) + 0.4 * rng.uniform(-1, 1, (info.dim, info.dim))
        if np.linalg.det(matrix) > 0.2:
            break
    points = info.reference @ matrix.T + rng.uniform(-1, 1, info.dim)
    return points, np.arange(info.nodes_per_cell)[None, :], matrix


@pytest.mark.parametrize("name", QUADRATIC)
def test_straight_cells_with_mid_nodes_have_the_jacobians_of_their_linear_cell(name):
    info = cell_type_info(name)
    points, cells, matrix = affine_cell(name)
    linear = cells[:, : info.corners]
    np.testing.assert_allclose(corner_jacobians(points, cells, name),
                               corner_jacobians(points[: info.corners], linear, info.linear))
    # an affine map: the same Jacobian at every corner and mid-edge node
    np.testing.assert_allclose(node_jacobians(points, cells, name),
                               np.linalg.det(matrix), rtol=1e-12)
    assert node_jacobians(points, cells, name).shape == (1, info.corners + len(info.edges))
    np.testing.assert_allclose(scaled_jacobians(points, cells, name),
                               scaled_jacobians(points[: info.corners], linear, info.linear))
    np.testing.assert_allclose(edge_lengths(points, cells, name),
                               edge_lengths(points[: info.corners], linear, info.linear))


@pytest.mark.parametrize("name", QUADRATIC)
def test_a_mid_node_at_a_quarter_of_its_edge_degenerates_the_cell(name):
    info = cell_type_info(name)
    points = np.array(info.reference, dtype=float)
    cells = np.arange(info.nodes_per_cell)[None, :]
    start, end, mid = info.edge_nodes[0]
    for fraction, sign in [(0.25, 0), (0.15, -1), (0.4, 1)]:
        moved = points.copy()
        moved[mid] = (1 - fraction) * points[start] + fraction * points[end]
        at_start = node_jacobians(moved, cells, name)[0, start]
        assert np.sign(np.round(at_start, 12)) == sign, (fraction, at_start)
        assert np.sign(np.round(scaled_jacobians(moved, cells, name)[0], 12)) == sign


@pytest.mark.parametrize("order_one, order_two", [
    (sm.notched_rectangle((3.0, 2.0), (1.0, 0.8), (3, 2, 2)),
     sm.notched_rectangle((3.0, 2.0), (1.0, 0.8), (3, 2, 2), order=2, serendipity=True)),
    (sm.notched_rectangle((3.0, 2.0), (1.0, 0.8), (3, 2, 2)),
     sm.notched_rectangle((3.0, 2.0), (1.0, 0.8), (3, 2, 2), order=2)),
    (sm.box_with_spherical_notch((1, 1, 1), 0.5, (2, 2)),
     sm.box_with_spherical_notch((1, 1, 1), 0.5, (2, 2), order=2, serendipity=True)),
], ids=["quad8", "quad9", "hexahedron20"])
def test_curved_meshes_are_valid_and_keep_their_corner_geometry(order_one, order_two):
    info = cell_type_info(order_two.cell_type)
    assert info.linear == order_one.cell_type and order_one.m == order_two.m
    quality = scaled_jacobians(order_two.points, order_two.cells, order_two.cell_type)
    assert quality.shape == (order_two.m,) and np.isfinite(quality).all()
    assert 0 < quality.min() <= quality.max() <= 1 + 1e-12
    # the corners of the curved cells are the nodes of the linear mesh: same chords
    chords = np.sort(edge_lengths(order_two.points, order_two.cells, order_two.cell_type).ravel())
    np.testing.assert_allclose(
        chords, np.sort(edge_lengths(order_one.points, order_one.cells, order_one.cell_type)
                        .ravel()), rtol=1e-12)


@pytest.mark.parametrize("function", [corner_jacobians, node_jacobians, scaled_jacobians])
def test_errors_name_the_bad_argument(function):
    line = sm.line((0, 0), (1, 0), 2, order=2)
    with pytest.raises(ValueError, match="cell_type: corner Jacobians need quad or hexahedron"):
        function(line.points, line.cells, line.cell_type)
    quad = sm.quadrilateral([(0, 0), (1, 0), (1, 1), (0, 1)], (2, 2), order=2, serendipity=True)
    flat = np.column_stack([quad.points, np.zeros(quad.n)])  # quads in 3D space
    with pytest.raises(ValueError, match=r"points: expected \(n, 2\) coordinates for 'quad8'.*"
                                         r"got shape \(21, 3\)"):
        function(flat, quad.cells, quad.cell_type)
    linear = sm.quadrilateral([(0, 0), (1, 0), (1, 1), (0, 1)], (2, 2))
    with pytest.raises(ValueError, match="points: expected"):
        function(np.column_stack([linear.points, np.zeros(linear.n)]), linear.cells, "quad")


def test_every_linear_type_has_an_order_two_type():
    assert {cell_type_info(v).linear for v in QUADRATIC_TYPES.values()} == {
        name for name, info in CELL_TYPES.items() if info.order == 1}


# -- as stitchmesh info reports it ---------------------------------------------------------
@pytest.mark.parametrize("mesh, suffix, counts", [
    (sm.notched_rectangle((3.0, 2.0), (1.0, 0.8), (3, 2, 2), order=2, serendipity=True),
     ".vtu", (24, 37, 8, True)),
    (sm.notched_rectangle((3.0, 2.0), (1.0, 0.8), (3, 2, 2), order=2), ".msh", (24, 51, 9, False)),
    (sm.box(divisions=(2, 1, 1), order=2, serendipity=True), ".inp", (12, 20, 20, True)),
    (sm.box(divisions=(2, 1, 1), order=2), ".vtu", (12, 33, 27, False)),
    (sm.polyline([(0, 0), (1, 0), (1, 1)], [3, 2], order=2), ".msh", (6, 5, 3, False)),
], ids=["quad8", "quad9", "hexahedron20", "hexahedron27", "line3"])
def test_info_of_cells_with_mid_nodes(tmp_path, capsys, mesh, suffix, counts):
    path = tmp_path / f"mesh{suffix}"
    sm.write(mesh, path)
    assert main(["info", str(path), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    corners, mids, nodes_per_cell, serendipity = counts
    assert (data["cell_type"], data["order"], data["nodes_per_cell"]) == (
        mesh.cell_type, 2, nodes_per_cell)
    assert (data["corner_nodes"], data["mid_nodes"], data["serendipity"]) == (
        corners, mids, serendipity)
    assert corners + mids == mesh.n == data["n"]
    quality = data["quality"]
    if cell_type_info(mesh.cell_type).dim == 1:
        assert set(quality.values()) == {None}
    else:
        expected = scaled_jacobians(mesh.points, mesh.cells, mesh.cell_type)
        assert quality["scaled_jacobian_min"] == pytest.approx(expected.min())
        assert quality["scaled_jacobian_max"] == pytest.approx(expected.max())
        assert quality["aspect_ratio_min"] >= 1.0
    assert data["conformity"]["conforming"] is True and data["components"] == 1
    assert main(["info", str(path)]) == 0
    text = capsys.readouterr().out
    kind = ", serendipity" if serendipity else ""
    assert f"{mesh.m} {mesh.cell_type} ({nodes_per_cell} nodes, order 2{kind})" in text
    assert f"{mesh.n} ({corners} corner nodes, {mids} mid" in text


def test_info_of_quads_in_space_has_no_jacobian(tmp_path, capsys):
    quad = sm.quadrilateral([(0, 0), (4, 0), (4, 1), (0, 1)], (2, 1), order=2, serendipity=True)
    flat = sm.Mesh(np.column_stack([quad.points, np.zeros(quad.n)]), quad.cells, "quad8")
    path = tmp_path / "flat.msh"  # Gmsh files written by stitchmesh keep the space dimension
    sm.write(flat, path)
    assert main(["info", str(path), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["dim"] == 3
    assert data["quality"]["scaled_jacobian_min"] is None
    assert data["quality"]["aspect_ratio_max"] == pytest.approx(2.0)


def test_info_of_linear_cells_says_nothing_of_mid_nodes(tmp_path, capsys):
    path = tmp_path / "plate.vtu"
    mesh = sm.quadrilateral([(0, 0), (2, 0), (2, 1), (0, 1)], (2, 1))
    sm.write(mesh, path)
    assert main(["info", str(path), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert (data["order"], data["corner_nodes"], data["mid_nodes"]) == (1, mesh.n, 0)
    assert main(["info", str(path)]) == 0
    text = capsys.readouterr().out
    assert "mid nodes" not in text and "order" not in text
    assert f"elements m       {mesh.m} quad, space dimension 2" in text


def test_scaled_corner_jacobians_in_blocks_equal_one_block(monkeypatch):
    from stitchmesh import quality

    mesh = sm.box(size=(1, 2, 3), divisions=(3, 2, 2)).rotated(30, axis=(1, 1, 0))
    whole = quality.scaled_corner_jacobians(mesh.points, mesh.cells, mesh.cell_type)
    monkeypatch.setattr(quality, "_CHUNK", 5)
    blocks = quality.scaled_corner_jacobians(mesh.points, mesh.cells, mesh.cell_type)
    np.testing.assert_array_equal(blocks, whole)
    np.testing.assert_allclose(whole, 1.0)  # right angles stay right angles
    np.testing.assert_allclose(scaled_jacobians(mesh.points, mesh.cells, mesh.cell_type),
                               whole.min(axis=1))
