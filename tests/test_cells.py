"""Cell tables: node order, edges, faces facing outwards, the mirror permutation."""

import numpy as np
import pytest

from stitchmesh.cells import CELL_TYPES, cell_type_info
from stitchmesh.quality import corner_jacobians, edge_lengths, scaled_jacobians


def test_hexahedron_faces_point_outwards():
    hexahedron = cell_type_info("hexahedron")
    reference = hexahedron.reference
    centre = reference.mean(axis=0)
    for face in hexahedron.faces:
        corners = reference[face]
        normal = np.cross(corners[1] - corners[0], corners[2] - corners[0])
        assert normal @ (corners.mean(axis=0) - centre) > 0, face
    # every edge of the cell lies on exactly two faces
    face_edges = [tuple(sorted((f[k], f[(k + 1) % 4]))) for f in hexahedron.faces
                  for k in range(4)]
    for edge in hexahedron.edges:
        assert face_edges.count(tuple(sorted(edge))) == 2


@pytest.mark.parametrize("name", ["quad", "hexahedron"])
def test_reference_cells_are_positive_and_mirror_reverses_them(name):
    info = cell_type_info(name)
    cells = np.arange(info.nodes_per_cell)[None, :]
    assert (corner_jacobians(info.reference, cells, name) > 0).all()
    mirrored_points = info.reference * np.r_[-1.0, np.ones(info.dim - 1)]
    assert (corner_jacobians(mirrored_points, cells, name) < 0).all()
    assert (corner_jacobians(mirrored_points, cells[:, info.mirror], name) > 0).all()
    np.testing.assert_allclose(scaled_jacobians(info.reference, cells, name), 1.0)


def test_edge_counts_and_lengths():
    assert [len(CELL_TYPES[n].edges) for n in ("line", "quad", "hexahedron")] == [1, 4, 12]
    hexahedron = cell_type_info("hexahedron")
    cells = np.arange(8)[None, :]
    np.testing.assert_allclose(edge_lengths(hexahedron.reference * 2, cells, "hexahedron"), 2.0)


def test_unknown_cell_type():
    with pytest.raises(ValueError, match="cell_type: expected one of .* got 'tetra'"):
        cell_type_info("tetra")
    with pytest.raises(ValueError, match="corner Jacobians need quad or hexahedron"):
        corner_jacobians(np.zeros((2, 1)), np.array([[0, 1]]), "line")


# -- cells with mid nodes -------------------------------------------------------------------
QUADRATIC = ["line3", "quad8", "quad9", "hexahedron20", "hexahedron27"]
ALL_TYPES = sorted(CELL_TYPES)

_VTK_CLASSES = {
    "line": "vtkLine", "quad": "vtkQuad", "hexahedron": "vtkHexahedron",
    "line3": "vtkQuadraticEdge", "quad8": "vtkQuadraticQuad", "quad9": "vtkBiQuadraticQuad",
    "hexahedron20": "vtkQuadraticHexahedron", "hexahedron27": "vtkTriQuadraticHexahedron",
}
# Gmsh's element type numbers (gmsh.model.mesh.getElementProperties)
_GMSH_TYPES = {"line": 1, "quad": 3, "hexahedron": 5, "line3": 8, "quad8": 16, "quad9": 10,
               "hexahedron20": 17, "hexahedron27": 12}


def _vtk_cell(name):
    vtk = pytest.importorskip("vtkmodules.all")
    cell = getattr(vtk, _VTK_CLASSES[name])()
    count = cell.GetNumberOfPoints()
    coords = cell.GetParametricCoords()
    reference = np.array([coords[3 * i: 3 * i + 3] for i in range(count)])
    for i in range(count):
        cell.GetPointIds().SetId(i, i)
        cell.GetPoints().SetPoint(i, *reference[i])
    return cell, reference


@pytest.mark.parametrize("name", ALL_TYPES)
def test_reference_coordinates_are_vtks(name):
    cell, reference = _vtk_cell(name)
    info = cell_type_info(name)
    np.testing.assert_array_equal(info.reference, reference[:, : info.dim])
    assert (reference[:, info.dim:] == 0).all()
    assert cell.GetCellType() in range(1, 40)


@pytest.mark.parametrize("name", ["quad8", "quad9", "hexahedron20", "hexahedron27"])
def test_edges_and_faces_are_vtks(name):
    cell, _ = _vtk_cell(name)
    info = cell_type_info(name)

    def ids(sub):
        return [sub.GetPointIds().GetId(k) for k in range(sub.GetNumberOfPoints())]

    vtk_edges = {(frozenset(e[:2]), e[2]) for e in (ids(cell.GetEdge(k))
                                                    for k in range(cell.GetNumberOfEdges()))}
    assert {(frozenset(e[:2]), e[2]) for e in info.edge_nodes.tolist()} == vtk_edges
    if info.dim == 3:
        vtk_faces = [ids(cell.GetFace(k)) for k in range(cell.GetNumberOfFaces())]
        for face in info.faces.tolist():
            match = [f for f in vtk_faces if set(f[:4]) == set(face[:4])]
            assert len(match) == 1 and set(match[0]) == set(face)
            # the same cyclic order of corners (so the same outward orientation)
            start = match[0].index(face[0])
            assert match[0][start:4] + match[0][:start] == face[:4]


@pytest.mark.parametrize("name", ALL_TYPES)
def test_gmsh_order_mapped_by_meshio_is_ours(name):
    gmsh = pytest.importorskip("gmsh")
    from meshio.gmsh.common import _gmsh_to_meshio_order

    info = cell_type_info(name)
    gmsh.initialize(["-noenv"], readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        _, dim, _, count, coords, _ = gmsh.model.mesh.getElementProperties(_GMSH_TYPES[name])
    finally:
        gmsh.finalize()
    gmsh_reference = (np.reshape(coords, (count, dim)) + 1) / 2  # [-1, 1] -> [0, 1]
    order = _gmsh_to_meshio_order(name, np.arange(count)[None, :])[0]
    np.testing.assert_array_equal(gmsh_reference[order], info.reference)


@pytest.mark.parametrize("name", QUADRATIC)
def test_mid_nodes_are_midpoints_of_edges_and_faces(name):
    info = cell_type_info(name)
    reference = info.reference
    assert info.order == 2 and info.corners == len(cell_type_info(info.linear).reference)
    np.testing.assert_array_equal(info.edges, cell_type_info(info.linear).edges)
    np.testing.assert_array_equal(info.edge_nodes[:, :2], info.edges)
    np.testing.assert_array_equal(reference[info.edge_nodes[:, 2]],
                                  reference[info.edges].mean(axis=1))
    np.testing.assert_array_equal(info.facets[:, : info.facet_corners],
                                  cell_type_info(info.linear).facets)
    if info.dim == 3:
        corners = info.faces[:, :4]
        np.testing.assert_array_equal(
            reference[info.faces[:, 4:8]],
            0.5 * (reference[corners] + reference[np.roll(corners, -1, axis=1)]))
        if info.faces.shape[1] == 9:
            np.testing.assert_array_equal(reference[info.faces[:, 8]],
                                          reference[corners].mean(axis=1))
    # every node is a corner, on an edge, on a face or the centre, each once
    seen = np.concatenate([np.arange(info.corners), info.edge_nodes[:, 2:].ravel(),
                           info.faces[:, 8:].ravel() if info.dim == 3 else []]).astype(int)
    rest = np.setdiff1d(np.arange(info.nodes_per_cell), seen)
    assert len(np.unique(seen)) == len(seen)
    np.testing.assert_array_equal(reference[rest], np.full((len(rest), info.dim), 0.5))


@pytest.mark.parametrize("name", ALL_TYPES)
def test_mirror_is_the_swap_of_two_reference_axes_and_reverses_orientation(name):
    info = cell_type_info(name)
    reference = info.reference
    if info.dim == 1:
        np.testing.assert_array_equal(reference[info.mirror], 1 - reference)
        return
    swapped = reference[:, [1, 0, *range(2, info.dim)]]
    np.testing.assert_array_equal(reference[info.mirror], swapped)
    cells = np.arange(info.nodes_per_cell)[None, :]
    reflected = reference * np.r_[-1.0, np.ones(info.dim - 1)]
    assert (corner_jacobians(reference, cells, name) > 0).all()
    assert (corner_jacobians(reflected, cells, name) < 0).all()
    assert (corner_jacobians(reflected, cells[:, info.mirror], name) > 0).all()
    np.testing.assert_allclose(scaled_jacobians(reflected, cells[:, info.mirror], name), 1.0)


@pytest.mark.parametrize("name", ALL_TYPES)
def test_facet_reversal_reverses_and_keeps_mid_nodes_on_their_sides(name):
    info = cell_type_info(name)
    if info.dim == 1:
        return
    reference = np.column_stack([info.reference, np.zeros((info.nodes_per_cell, 3 - info.dim))])
    centre = reference[: info.corners].mean(axis=0)
    for facet in info.facets:
        for nodes in (facet, facet[info.facet_reversal]):
            points = reference[nodes]
            # the mid node of each side lies halfway along it
            if info.order == 2:
                corner = np.arange(info.facet_corners)
                mids = info.facet_corners + corner if info.dim == 3 else [2]
                following = np.roll(corner, -1) if info.dim == 3 else [1]
                np.testing.assert_array_equal(
                    points[mids], 0.5 * (points[corner if info.dim == 3 else [0]]
                                         + points[following]))
        # orientation: outward before the reversal, inward after it
        if info.dim == 3:
            c = reference[facet[:4]]
            normal = np.cross(c[2] - c[0], c[3] - c[1])
            r = reference[facet[info.facet_reversal][:4]]
            reversed_normal = np.cross(r[2] - r[0], r[3] - r[1])
        else:
            side = reference[facet[1]] - reference[facet[0]]
            normal = np.array([side[1], -side[0], 0.0])
            back = facet[info.facet_reversal]
            side = reference[back[1]] - reference[back[0]]
            reversed_normal = np.array([side[1], -side[0], 0.0])
        outward = reference[facet].mean(axis=0) - centre
        assert normal @ outward > 0 > reversed_normal @ outward


@pytest.mark.parametrize("name", ALL_TYPES)
def test_shape_functions_interpolate_and_sum_to_one(name):
    from stitchmesh.cells import shape_functions, shape_gradients

    info = cell_type_info(name)
    np.testing.assert_allclose(shape_functions(name, info.reference), np.eye(info.nodes_per_cell),
                               atol=1e-13)
    xi = np.random.default_rng(1).random((7, info.dim))
    np.testing.assert_allclose(shape_functions(name, xi).sum(axis=1), 1.0)
    gradients = shape_gradients(name, xi)
    np.testing.assert_allclose(gradients.sum(axis=2), 0.0, atol=1e-12)
    # the map of the reference cell is the identity; a quadratic field is reproduced
    np.testing.assert_allclose(gradients @ info.reference, np.broadcast_to(
        np.eye(info.dim), (7, info.dim, info.dim)), atol=1e-12)
    if info.order == 2:
        field = (info.reference**2).sum(axis=1)
        np.testing.assert_allclose(shape_functions(name, xi) @ field, (xi**2).sum(axis=1))
    # derivatives agree with central differences
    h = 1e-6
    for axis in range(info.dim):
        step = np.zeros(info.dim)
        step[axis] = h
        numeric = (shape_functions(name, xi + step) - shape_functions(name, xi - step)) / (2 * h)
        np.testing.assert_allclose(gradients[:, axis, :], numeric, atol=1e-7)
    with pytest.raises(ValueError, match=r"xi: expected reference points of shape"):
        shape_functions(name, np.zeros((2, info.dim + 1)))


def test_segments_split_each_edge_at_its_mid_node():
    info = cell_type_info("hexahedron20")
    assert info.segments.shape == (24, 2)
    np.testing.assert_array_equal(info.segments[:2], [[0, 8], [8, 1]])
    assert cell_type_info("line3").segments.tolist() == [[0, 2], [2, 1]]
    assert cell_type_info("quad").segments.tolist() == cell_type_info("quad").edges.tolist()
    assert cell_type_info("quad9").facet_segments.tolist() == [[0, 2], [2, 1]]


@pytest.mark.parametrize("name", ["quad", "quad8", "quad9"])
def test_outline_runs_counter_clockwise_through_the_mid_nodes(name):
    info = cell_type_info(name)
    ring = info.reference[info.outline]
    assert len(ring) == 4 * info.order
    # the shoelace area of the reference square, positive: counter-clockwise
    x, y = ring.T
    assert 0.5 * (x @ np.roll(y, -1) - y @ np.roll(x, -1)) == pytest.approx(1.0)
    assert cell_type_info("line3").outline.tolist() == [0, 2, 1]
    assert cell_type_info("hexahedron27").outline.size == 0


@pytest.mark.parametrize("name", sorted(CELL_TYPES))
def test_local_facet_numbers_find_each_facet_in_any_corner_order_and_only_its_owners(name):
    from stitchmesh.cells import local_facet_numbers

    info = cell_type_info(name)
    rng = np.random.default_rng(7)
    cells = np.array([rng.permutation(60)[: info.facets.max() + 1] for _ in range(40)])
    owners = rng.integers(0, len(cells), 300)
    number = rng.integers(0, len(info.facets), 300)
    facets = cells[owners[:, None], info.facets[number]]
    for row in facets:  # the corners in any order
        row[: info.facet_corners] = rng.permutation(row[: info.facet_corners])
    others = rng.integers(0, len(cells), 300)  # mostly not their owners
    degenerate = facets.copy()
    degenerate[:, info.facet_corners - 1] = degenerate[:, 0]
    np.testing.assert_array_equal(local_facet_numbers(cells, name, facets, owners), number)
    # the definition: the owner's facet with the same corner nodes, or -1
    for rows, cell in ((facets, others), (degenerate, owners)):
        expected = np.full(len(rows), -1)
        for k, (row, owner) in enumerate(zip(rows, cell, strict=True)):
            corners = sorted(row[: info.facet_corners].tolist())
            for j, local in enumerate(info.facets):
                if sorted(cells[owner, local[: info.facet_corners]].tolist()) == corners:
                    expected[k] = j
        np.testing.assert_array_equal(local_facet_numbers(cells, name, rows, cell), expected)
