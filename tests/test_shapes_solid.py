"""Tests of the 3D elementary subareas: box, notched box, extrusion, box with a recess."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.spatial import cKDTree

import stitchmesh
from stitchmesh import Mesh, compose, stitch
from stitchmesh.quality import scaled_jacobians
from stitchmesh.shapes import (
    box,
    box_with_cylindrical_recess,
    box_with_spherical_notch,
    extrude,
    notched_rectangle,
    quadrilateral,
)
from stitchmesh.topology import boundary_facets

# -- helpers ---------------------------------------------------------------------------
_GAUSS = 0.5 + np.array([-0.5, 0.5]) / np.sqrt(3.0)


def hex_volumes(mesh: Mesh) -> np.ndarray:
    """Exact volumes of trilinear hexahedra, (m,): 2x2x2 Gauss points integrate det J exactly."""
    corners = mesh.points[mesh.cells]  # (m, 8, 3), VTK order
    ref = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0],
                    [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], dtype=float)
    total = np.zeros(len(corners))
    for xi in _GAUSS:
        for eta in _GAUSS:
            for zeta in _GAUSS:
                point = np.array([xi, eta, zeta])
                factors = np.where(ref == 1, point, 1 - point)  # (8, 3)
                sign = np.where(ref == 1, 1.0, -1.0)
                grads = np.empty((8, 3))
                for d in range(3):
                    others = np.prod(np.delete(factors, d, axis=1), axis=1)
                    grads[:, d] = sign[:, d] * others
                jacobian = np.einsum("mni,nd->mid", corners, grads)
                total += np.linalg.det(jacobian) / 8.0
    return total


def assert_positive(mesh: Mesh) -> None:
    mesh.validate()
    assert scaled_jacobians(mesh.points, mesh.cells, "hexahedron").min() > 0


def assert_no_duplicate_nodes(mesh: Mesh) -> None:
    distance, _ = cKDTree(mesh.points).query(mesh.points, k=2)
    assert distance[:, 1].min() > 1e-9 * np.ptp(mesh.points, axis=0).max()


def sorted_rows(points: np.ndarray) -> np.ndarray:
    return points[np.lexsort(points.T[::-1])]


def notched_volume(size, radius) -> float:
    return float(np.prod(size)) - np.pi * radius**3 / 6.0


# -- box_with_spherical_notch ----------------------------------------------------------
def test_notched_box_counts_of_table_1():
    mesh = box_with_spherical_notch((1.0, 1.0, 1.0), 0.5, (4, 3))
    assert (mesh.m, mesh.n) == (144, 244)
    assert mesh.cell_type == "hexahedron"
    sizes = {k: len(v) for k, v in mesh.node_sets.items()}
    assert sizes == {"notch": 61, "xmin": 36, "ymin": 36, "zmin": 36,
                     "xmax": 25, "ymax": 25, "zmax": 25}
    assert list(mesh.cell_sets) == ["box_with_spherical_notch"]
    assert_no_duplicate_nodes(mesh)


@settings(max_examples=25, deadline=None)
@given(n=st.integers(1, 6), nr=st.integers(1, 5))
def test_notched_box_counts_formula(n, nr):
    mesh = box_with_spherical_notch((1.0, 2.0, 1.5), 0.6, (n, nr))
    assert mesh.m == 3 * n * n * nr
    assert mesh.n == (3 * n * n + 3 * n + 1) * (nr + 1)
    assert len(mesh.node_sets["notch"]) == 3 * n * n + 3 * n + 1
    facets, _ = boundary_facets(mesh)  # no interior face left unmatched
    assert len(facets) == 3 * n * n + 3 * n * n + 6 * n * nr
    assert_no_duplicate_nodes(mesh)


@pytest.mark.parametrize(
    ("size", "radius", "divisions", "grading"),
    [((1.0, 1.0, 1.0), 0.5, (4, 3), None), ((1.0, 2.0, 3.0), 0.5, (3, 2), 1.5),
     ((0.8, 1.1, 0.9), 0.7, (5, 4), 0.7)],
)
def test_notched_box_equals_the_searched_stitch_of_its_blocks(size, radius, divisions, grading):
    # the structural sets A, B give the same mesh as the KD-tree search of stitch()
    from stitchmesh.shapes._grid import block_mesh, spacing
    from stitchmesh.shapes.solid import _notch_block

    t = spacing(divisions[1], 1.0 if grading is None else grading)
    blocks = [block_mesh(_notch_block(np.asarray(size), radius, divisions[0], t, axis), "b")
              for axis in range(3)]
    searched = stitch(stitch(blocks[0], blocks[1]), blocks[2])
    mesh = box_with_spherical_notch(size, radius, divisions, grading=grading)
    np.testing.assert_array_equal(mesh.points, searched.points)
    np.testing.assert_array_equal(mesh.cells, searched.cells)


def test_notched_box_sets_lie_on_their_surfaces():
    size, radius = np.array([1.2, 0.9, 1.5]), 0.55
    mesh = box_with_spherical_notch(size, radius, (5, 4), grading=1.4)
    notch = mesh.points[mesh.node_sets["notch"]]
    np.testing.assert_allclose(np.linalg.norm(notch, axis=1), radius, rtol=1e-12)
    for axis, letter in enumerate("xyz"):
        np.testing.assert_array_equal(mesh.points[mesh.node_sets[f"{letter}min"], axis], 0.0)
        np.testing.assert_array_equal(mesh.points[mesh.node_sets[f"{letter}max"], axis],
                                      size[axis])
        on_plane = np.flatnonzero(mesh.points[:, axis] == 0.0)
        on_sphere = np.isclose(np.linalg.norm(mesh.points[on_plane], axis=1), radius)
        assert set(on_plane) == set(mesh.node_sets[f"{letter}min"])
        assert on_sphere.sum() == 2 * 5 + 1  # the arc where the plane cuts the sphere
    # every node is outside the ball (up to round-off) and inside the box
    assert (np.linalg.norm(mesh.points, axis=1) >= radius * (1 - 1e-12)).all()
    assert (mesh.points >= 0).all() and (mesh.points <= size * (1 + 1e-15)).all()


def test_notched_box_radial_grading_compacts_toward_the_sphere():
    uniform = box_with_spherical_notch((1, 1, 1), 0.4, (2, 6))
    graded = box_with_spherical_notch((1, 1, 1), 0.4, (2, 6), grading=1.5)
    # node 0 is on the sphere, node 9 the next one along the same radial line (block X)
    assert np.linalg.norm(graded.points[9] - graded.points[0]) < np.linalg.norm(
        uniform.points[9] - uniform.points[0])
    assert np.isclose(np.linalg.norm(graded.points[0]), 0.4)


def test_notched_box_volume_converges_at_second_order():
    size, radius = (1.0, 1.3, 0.8), 0.6
    exact = notched_volume(size, radius)
    errors = []
    for n in (2, 4, 8, 16):
        mesh = box_with_spherical_notch(size, radius, (n, n))
        volumes = hex_volumes(mesh)
        assert (volumes > 0).all()
        errors.append(volumes.sum() - exact)
    errors = np.array(errors)
    # bilinear facets on the sphere cut off less than the ball: the mesh is larger
    assert (errors > 0).all()
    assert errors[-1] < 2e-3 * exact
    rates = np.log2(errors[:-1] / errors[1:])
    assert np.all(rates > 1.8), rates


@settings(max_examples=40, deadline=None)
@given(
    size=st.tuples(*(st.floats(0.2, 5.0) for _ in range(3))),
    fraction=st.floats(0.02, 0.949),
    n=st.integers(1, 6),
    nr=st.integers(1, 5),
    grading=st.floats(0.3, 3.0),
)
def test_notched_box_cells_positive_for_valid_parameters(size, fraction, n, nr, grading):
    radius = fraction * min(size)
    mesh = box_with_spherical_notch(size, radius, (n, nr), grading=grading)
    assert_positive(mesh)
    assert (hex_volumes(mesh) > 0).all()


def test_notched_box_far_faces_match_box_faces_node_for_node():
    size, n = np.array([1.0, 1.2, 0.9]), 4
    notched = box_with_spherical_notch(size, 0.5, (n, 3))
    for axis, letter in enumerate("xyz"):
        origin = np.zeros(3)
        origin[axis] = size[axis]
        extent = size.copy()
        extent[axis] = 0.7
        divisions = [n, n, n]
        divisions[axis] = 5
        neighbour = box(extent, divisions, origin=origin)
        far = notched.points[notched.node_sets[f"{letter}max"]]
        face = neighbour.points[neighbour.node_sets[f"{letter}min"]]
        np.testing.assert_array_equal(sorted_rows(far), sorted_rows(face))
        joined = stitch(notched, neighbour)
        assert joined.n == notched.n + neighbour.n - (n + 1) ** 2
        assert_positive(joined)


@pytest.mark.parametrize("axis", ["x", "y", "z"])
def test_mirrored_notched_boxes_stitch_on_flat_sides(axis):
    n, nr = 4, 3
    mesh = box_with_spherical_notch((1.0, 1.1, 0.9), 0.5, (n, nr))
    mirror = mesh.mirrored(axis)
    flat = mesh.points[mesh.node_sets[f"{axis}min"]]
    flat_mirror = mirror.points[mirror.node_sets[f"{axis}min"]]
    np.testing.assert_array_equal(sorted_rows(flat), sorted_rows(flat_mirror))
    joined = stitch(mesh, mirror)
    assert joined.m == 2 * mesh.m
    assert joined.n == 2 * mesh.n - (2 * n + 1) * (nr + 1)
    assert_positive(joined)
    assert_no_duplicate_nodes(joined)


@pytest.mark.parametrize(
    ("kwargs", "parameter"),
    [
        ({"notch_radius": 0.96}, "notch_radius"),
        ({"notch_radius": 1.5}, "notch_radius"),
        ({"notch_radius": -0.1}, "notch_radius"),
        ({"notch_radius": float("nan")}, "notch_radius"),
        ({"size": (1.0, 0.0, 1.0)}, "size"),
        ({"size": (1.0, 1.0)}, "size"),
        ({"divisions": (4, 0)}, "divisions"),
        ({"divisions": (4,)}, "divisions"),
        ({"divisions": (4.0, 3)}, "divisions"),
        ({"grading": 0.0}, "grading"),
        ({"grading": (1.0, 2.0)}, "grading"),
    ],
)
def test_notched_box_bad_parameters(kwargs, parameter):
    arguments = {"size": (1.0, 1.0, 1.0), "notch_radius": 0.5, "divisions": (4, 3), **kwargs}
    with pytest.raises(ValueError, match=rf"^{parameter}:"):
        box_with_spherical_notch(**arguments)


def test_notched_box_radius_limit_is_relative_to_the_smallest_size():
    box_with_spherical_notch((2.0, 1.0, 3.0), 0.94, (2, 2))
    with pytest.raises(ValueError, match=r"^notch_radius: .*0\.95"):
        box_with_spherical_notch((2.0, 1.0, 3.0), 0.951, (2, 2))


# -- extrude ---------------------------------------------------------------------------
@st.composite
def quad_meshes(draw):
    """A quadrilateral block: a perturbed, rotated rectangle, random divisions and grading."""
    width, height = draw(st.floats(0.2, 3.0)), draw(st.floats(0.2, 3.0))
    shift = draw(st.lists(st.floats(-0.2, 0.2), min_size=8, max_size=8))
    vertices = np.array([[0, 0], [width, 0], [width, height], [0, height]])
    vertices = vertices + min(width, height) * np.reshape(shift, (4, 2))
    angle = draw(st.floats(0.0, 2 * np.pi))
    rotation = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    vertices = vertices @ rotation.T + draw(st.tuples(st.floats(-5, 5), st.floats(-5, 5)))
    assume(_is_convex(vertices))
    divisions = (draw(st.integers(1, 5)), draw(st.integers(1, 5)))
    return quadrilateral(vertices, divisions, grading=draw(st.floats(0.5, 2.0)))


def _is_convex(vertices):
    edge = np.roll(vertices, -1, axis=0) - vertices
    following = np.roll(edge, -1, axis=0)
    return bool((edge[:, 0] * following[:, 1] - edge[:, 1] * following[:, 0] > 0).all())


def _areas(mesh2d: Mesh) -> np.ndarray:
    x, y = mesh2d.points[mesh2d.cells].transpose(2, 0, 1)
    return 0.5 * (x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y).sum(axis=1)


@settings(max_examples=30, deadline=None)
@given(mesh2d=quad_meshes(), height=st.floats(0.1, 3.0), layers=st.integers(1, 6),
       grading=st.floats(0.5, 2.0))
def test_extrude_random_block(mesh2d, height, layers, grading):
    solid = extrude(mesh2d, height, layers, grading=grading)
    n2d, m2d = mesh2d.n, mesh2d.m
    assert (solid.n, solid.m, solid.cell_type, solid.dim) == (
        n2d * (layers + 1), m2d * layers, "hexahedron", 3)
    assert solid.name == mesh2d.name
    # node i of layer k is i + k n2d
    layered = solid.points.reshape(layers + 1, n2d, 3)
    np.testing.assert_array_equal(layered[..., :2], np.broadcast_to(mesh2d.points,
                                                                   (layers + 1, n2d, 2)))
    z = layered[:, :, 2]
    assert (z == z[:, :1]).all() and z[0, 0] == 0.0 and z[-1, 0] == height
    assert np.all(np.diff(z[:, 0]) > 0)
    # cell j of layer k is j + k m2d: the bottom face is the 2D quad shifted by k n2d
    cells = solid.cells.reshape(layers, m2d, 8)
    offsets = (n2d * np.arange(layers))[:, None, None]
    np.testing.assert_array_equal(cells[..., :4], mesh2d.cells[None] + offsets)
    np.testing.assert_array_equal(cells[..., 4:], mesh2d.cells[None] + offsets + n2d)
    # sets: lateral sides in every layer, zmin/zmax, prism sets
    for key, members in mesh2d.node_sets.items():
        expected = (members[None, :] + n2d * np.arange(layers + 1)[:, None]).ravel()
        np.testing.assert_array_equal(solid.node_sets[key], np.sort(expected))
    np.testing.assert_array_equal(solid.node_sets["zmin"], np.arange(n2d))
    np.testing.assert_array_equal(solid.node_sets["zmax"], np.arange(n2d) + layers * n2d)
    np.testing.assert_array_equal(solid.cell_sets[mesh2d.name], np.arange(m2d * layers))
    assert_positive(solid)
    np.testing.assert_allclose(hex_volumes(solid).sum(), _areas(mesh2d).sum() * height,
                               rtol=1e-12)


def test_extrude_name_and_cell_sets():
    base = quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (2, 1))
    base = base.with_sets(cell_sets={"left": [0]})
    solid = extrude(base, 1.0, 3, name="slab")
    assert solid.name == "slab"
    np.testing.assert_array_equal(solid.cell_sets["left"], [0, 2, 4])


@pytest.mark.parametrize(
    ("arguments", "parameter"),
    [
        ((box((1, 1, 1), (1, 1, 1), origin=(0, 0, 0)), 1.0, 1), "section"),
        (("not a mesh", 1.0, 1), "section"),
        ((stitchmesh.line([0, 0], [1, 0], 2), 1.0, 1), "section"),
        ((None, 0.0, 1), "height"),
        ((None, -1.0, 1), "height"),
        ((None, 1.0, 0), "divisions"),
        ((None, 1.0, 2.5), "divisions"),
    ],
)
def test_extrude_bad_parameters(arguments, parameter):
    base = quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (1, 1))
    mesh2d, height, layers = arguments
    with pytest.raises(ValueError, match=rf"^{parameter}:"):
        extrude(base if mesh2d is None else mesh2d, height, layers)
    with pytest.raises(ValueError, match=r"^grading:"):
        extrude(base, 1.0, 1, grading=-2.0)


# -- box_with_cylindrical_recess ---------------------------------------------------------
@pytest.mark.parametrize(
    ("center", "count"), [(None, 4 + 2 * 6), (0.0, 4 + 6), (2.0, 4 + 6), (0.8, 4 + 2 * 6)]
)
def test_recess_counts_and_surfaces(center, count):
    size, radius = np.array([2.0, 1.5, 1.2]), 0.6
    nx, ny, nr, nz = 4, 6, 3, 5
    mesh = box_with_cylindrical_recess(size, radius, (nx, ny, nz, nr), recess_x=center)
    assert (mesh.m, mesh.n) == (count * nr * nz, (count + 1) * (nr + 1) * (nz + 1))
    xc = size[0] / 2 if center is None else center
    recess = mesh.points[mesh.node_sets["recess"]]
    assert len(recess) == (count + 1) * (nz + 1)
    np.testing.assert_allclose(np.hypot(recess[:, 0] - xc, recess[:, 1] - size[1]), radius,
                               rtol=1e-12)
    for axis, letter in enumerate("xyz"):
        for end, suffix in ((0.0, "min"), (size[axis], "max")):
            members = mesh.node_sets.get(f"{letter}{suffix}")
            if members is None:  # the edge recess removes the side face at its centre
                continue
            np.testing.assert_allclose(mesh.points[members, axis], end, atol=1e-15)
    assert set(mesh.node_sets) == {"recess", "xmin", "xmax", "ymin", "ymax", "zmin", "zmax"}
    assert_positive(mesh)


def test_recess_is_the_extruded_notched_rectangle():
    section = notched_rectangle((2.0, 1.5), (0.6, 0.6), (4, 6, 3), grading=1.3)
    mesh = box_with_cylindrical_recess((2.0, 1.5, 1.2), 0.6, (4, 6, 5, 3), grading=1.3)
    expected = extrude(section, 1.2, 5)
    np.testing.assert_array_equal(mesh.points, expected.points)
    np.testing.assert_array_equal(mesh.cells, expected.cells)
    np.testing.assert_array_equal(mesh.node_sets["recess"], expected.node_sets["notch"])


def test_recess_outer_faces_match_boxes():
    size, (nx, ny, nr, nz) = np.array([2.0, 1.5, 1.2]), (4, 6, 3, 5)
    mesh = box_with_cylindrical_recess(size, 0.6, (nx, ny, nz, nr))
    below = box((2.0, 0.5, 1.2), (nx, 2, nz), origin=(0.0, -0.5, 0.0))
    beside = box((0.7, 1.5, 1.2), (3, ny, nz), origin=(2.0, 0.0, 0.0))
    for other, shared in ((below, (nx + 1) * (nz + 1)), (beside, (ny + 1) * (nz + 1))):
        joined = stitch(mesh, other)
        assert joined.n == mesh.n + other.n - shared
        assert_positive(joined)


def test_recess_volume_converges():
    size, radius = (2.0, 1.5, 1.2), 0.6
    exact = np.prod(size) - 0.5 * np.pi * radius**2 * size[2]
    errors = []
    for k in (1, 2, 4, 8):
        mesh = box_with_cylindrical_recess(size, radius, (2 * k, 2 * k, 1, k))
        errors.append(hex_volumes(mesh).sum() - exact)
    errors = np.array(errors)
    assert (errors > 0).all()  # chords of the circle cut off less than the cylinder
    rates = np.log2(errors[:-1] / errors[1:])
    assert np.all(rates > 1.8), rates


@settings(max_examples=40, deadline=None)
@given(
    size=st.tuples(st.floats(0.3, 4.0), st.floats(0.3, 4.0), st.floats(0.1, 4.0)),
    where=st.sampled_from(["middle", "left", "right", "off"]),
    fraction=st.floats(0.05, 0.95),
    divisions=st.tuples(st.integers(1, 5), st.integers(1, 5), st.integers(1, 4),
                        st.integers(1, 3)),
    grading=st.floats(0.5, 2.0),
)
def test_recess_cells_positive_for_valid_parameters(size, where, fraction, divisions, grading):
    a, b, _ = size
    center = {"middle": None, "left": 0.0, "right": a, "off": 0.35 * a}[where]
    xc = a / 2 if center is None else center
    room = a if where in ("left", "right") else min(xc, a - xc)
    radius = fraction * min(room, b)
    mesh = box_with_cylindrical_recess(size, radius, divisions, recess_x=center, grading=grading)
    assert_positive(mesh)


@pytest.mark.parametrize(
    ("kwargs", "parameter"),
    [
        ({"recess_radius": 1.0}, "recess_radius"),  # wider than the distance to the side faces
        ({"recess_radius": 1.6}, "recess_radius"),  # deeper than the box
        ({"recess_radius": 1.6, "recess_x": 0.0}, "recess_radius"),
        ({"recess_radius": 0.0}, "recess_radius"),
        ({"recess_x": 2.5}, "recess_x"),
        ({"recess_x": -0.1}, "recess_x"),
        ({"size": (2.0, -1.5, 1.0)}, "size"),
        ({"divisions": (4, 6, 3)}, "divisions"),
        ({"divisions": (4, 6, 3, 0)}, "divisions"),
        ({"grading": 0.0}, "grading"),
    ],
)
def test_recess_bad_parameters(kwargs, parameter):
    arguments = {"size": (2.0, 1.5, 1.2), "recess_radius": 0.6, "divisions": (4, 6, 5, 3), **kwargs}
    with pytest.raises(ValueError, match=rf"^{parameter}:"):
        box_with_cylindrical_recess(**arguments)


# -- Table 1 of the paper -----------------------------------------------------------------
def test_table_1_rows_1_to_4():
    notched = box_with_spherical_notch((1.0, 1.0, 1.0), 0.5, (4, 3), name="notched box")
    prism = box((1.25, 1.0, 1.0), (5, 4, 4), origin=(1.0, 0.0, 0.0), name="box")
    parts = [notched, prism, notched.mirrored("y"), prism.mirrored("y")]
    mesh, report = compose(parts)
    rows = [(s.elements, s.nodes, s.stitched, s.new_nodes, s.total_nodes) for s in report.steps]
    assert rows == [
        (144, 244, 0, 244, 244),
        (80, 150, 25, 125, 369),
        (144, 244, 36, 208, 577),
        (80, 150, 50, 100, 677),
    ]
    assert (mesh.m, mesh.n) == (448, 677)
    assert_positive(mesh)
    assert_no_duplicate_nodes(mesh)


@pytest.mark.parametrize("layout", ["edge", "top"])
def test_table_1_all_rows_with_the_example_geometry(layout):
    from importlib.util import module_from_spec, spec_from_file_location
    from pathlib import Path

    path = Path(__file__).parents[1] / "examples" / "table1.py"
    spec = spec_from_file_location("table1_example", path)
    module = module_from_spec(spec)
    spec.loader.exec_module(module)
    mesh, report = compose(module.subareas(layout))
    rows = [(s.elements, s.nodes, s.stitched, s.new_nodes) for s in report.steps]
    assert rows == [
        (144, 244, 0, 244),
        (80, 150, 25, 125),
        (144, 244, 36, 208),
        (80, 150, 50, 100),
        (192, 340, 25, 315),
        (240, 408, 93, 315),
    ]
    assert (mesh.m, mesh.n) == (880, 1307)
    assert sum(s.stitched for s in report.steps) == 229
    assert_positive(mesh)
    assert_no_duplicate_nodes(mesh)
