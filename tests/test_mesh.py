"""The finite-element representation Ω: validation, immutability, transforms."""

import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import stitchmesh as sm
from stitchmesh.quality import corner_jacobians, scaled_jacobians

UNIT_QUAD = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


def test_counts_and_properties():
    mesh = sm.box(size=(1, 2, 3), divisions=(2, 3, 4))
    assert (mesh.n, mesh.m, mesh.dim, mesh.nodes_per_cell) == (60, 24, 3, 8)
    assert mesh.points.dtype == np.float64 and mesh.cells.dtype == np.intp
    lower, upper = mesh.bounding_box
    np.testing.assert_array_equal(lower, [0, 0, 0])
    np.testing.assert_array_equal(upper, [1, 2, 3])
    assert "n=60" in repr(mesh)


def test_arrays_are_read_only_and_inputs_are_not_frozen():
    points = UNIT_QUAD.copy()
    cells = np.array([[0, 1, 2, 3]])
    mesh = sm.Mesh(points, cells, "quad")
    assert points.flags.writeable and cells.flags.writeable
    with pytest.raises(ValueError):
        mesh.points[0, 0] = 5.0
    points[0, 0] = 9.0  # the mesh holds its own copy
    assert mesh.points[0, 0] == 0.0
    with pytest.raises(AttributeError):
        mesh.points = points


@pytest.mark.parametrize(
    ("points", "cells", "cell_type", "message"),
    [
        (UNIT_QUAD.T, [[0, 1, 2, 3]], "quad", "points: expected shape"),
        (UNIT_QUAD, [[0, 1, 2]], "quad", "cells: expected shape (m, 4)"),
        (UNIT_QUAD, [[0.0, 1.0, 2.0, 3.0]], "quad", "cells: expected an integer array"),
        (UNIT_QUAD, [[0, 1, 2, 4]], "quad", "cells [0] are not"),
        (UNIT_QUAD, [[0, 1, 2, -1]], "quad", "node numbers must be in [0, 4)"),
        (np.vstack([UNIT_QUAD, [[2, 2]]]), [[0, 1, 2, 3]], "quad", "nodes [4] belong to no cell"),
        (np.where(UNIT_QUAD == 1, np.nan, UNIT_QUAD), [[0, 1, 2, 3]], "quad", "non-finite"),
        (UNIT_QUAD, [[0, 3, 2, 1]], "quad", "inverted quad cell(s)"),
        ([[0, 0], [1, 0], [1, 0], [0, 1]], [[0, 1, 2, 3]], "quad", "degenerate quad"),
        (UNIT_QUAD, [[0, 1, 2, 3]], "triangle", "cell_type: expected one of"),
        (UNIT_QUAD[:, :1], [[0, 1, 2, 3]], "quad", "need dim >= 2"),
        (np.zeros((2, 2)), [[0, 1]], "line", "zero-length edge"),
        (UNIT_QUAD, np.empty((0, 4), dtype=int), "quad", "at least one node and one cell"),
    ],
)
def test_constructor_rejects_bad_input(points, cells, cell_type, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        sm.Mesh(points, cells, cell_type)


def test_inverted_cells_are_listed_by_number():
    mesh = sm.box(divisions=(3, 1, 1))
    cells = mesh.cells.copy()
    cells[[0, 2]] = cells[[0, 2]][:, [0, 3, 2, 1, 4, 7, 6, 5]]
    with pytest.raises(ValueError, match=r"2 inverted hexahedron cell\(s\).*cells \[0, 2\]"):
        sm.Mesh(mesh.points, cells, "hexahedron")


def test_sets_are_sorted_unique_and_checked():
    mesh = sm.Mesh(UNIT_QUAD, [[0, 1, 2, 3]], "quad", node_sets={"edge": [3, 0, 3]})
    np.testing.assert_array_equal(mesh.node_sets["edge"], [0, 3])
    with pytest.raises(ValueError, match=r"node_sets\['far'\]: indices must be in \[0, 4\)"):
        sm.Mesh(UNIT_QUAD, [[0, 1, 2, 3]], "quad", node_sets={"far": [7]})
    with pytest.raises(ValueError, match=r"cell_sets\['x'\]: expected integer indices"):
        sm.Mesh(UNIT_QUAD, [[0, 1, 2, 3]], "quad", cell_sets={"x": [0.5]})
    with pytest.raises(ValueError, match="set names must be non-empty strings"):
        sm.Mesh(UNIT_QUAD, [[0, 1, 2, 3]], "quad", node_sets={"": [0]})


def _assert_positive(mesh):
    assert (corner_jacobians(mesh.points, mesh.cells, mesh.cell_type) > 0).all()


@pytest.mark.parametrize("axis", ["x", "y", "z", (1.0, 2.0, -0.5)])
def test_mirrored_box_stays_positive_and_reflects(axis):
    mesh = sm.box(origin=(0.5, 0, 0), size=(1, 2, 3), divisions=(2, 3, 4))
    mirrored = mesh.mirrored(axis)
    mirrored.validate()
    _assert_positive(mirrored)
    twice = mirrored.mirrored(axis)
    np.testing.assert_allclose(twice.points, mesh.points, atol=1e-12)
    np.testing.assert_array_equal(twice.cells, mesh.cells)
    assert mesh.cells.flags.writeable is False  # the original is untouched


def test_mirrored_quad_and_negative_scaling():
    quad = sm.quadrilateral([[0, 0], [2, 0], [2.5, 1], [0, 1.2]], (3, 2))
    for result in (quad.mirrored("y"), quad.mirrored("x", point=(1, 0)), quad.scaled((1, -2)),
                   quad.scaled(-1.0)):
        result.validate()
        _assert_positive(result)
    np.testing.assert_allclose(quad.scaled(-1.0).points, -quad.points)


@settings(max_examples=25, deadline=None)
@given(angle=st.floats(-360, 360), axis=st.sampled_from(["x", "y", "z", (1, 1, 1)]))
def test_rotation_keeps_distances_and_orientation(angle, axis):
    mesh = sm.box(size=(1, 2, 3), divisions=(2, 2, 2))
    rotated = mesh.rotated(angle, axis, center=(0.5, 0.5, 0.5))
    rotated.validate()
    before = np.linalg.norm(mesh.points[:, None] - mesh.points[None], axis=-1)
    after = np.linalg.norm(rotated.points[:, None] - rotated.points[None], axis=-1)
    np.testing.assert_allclose(after, before, atol=1e-12)


def test_rotation_in_the_plane():
    quad = sm.quadrilateral(UNIT_QUAD, (1, 1))
    np.testing.assert_allclose(quad.rotated(90).points, [[0, 0], [0, 1], [-1, 0], [-1, 1]],
                               atol=1e-15)


def test_translated_scaled_and_bad_transform_arguments():
    mesh = sm.box(divisions=(1, 1, 1))
    np.testing.assert_allclose(mesh.translated((1, 2, 3)).points, mesh.points + [1, 2, 3])
    np.testing.assert_allclose(mesh.scaled(2, center=(1, 1, 1)).points, 2 * mesh.points - 1)
    with pytest.raises(ValueError, match="vector: expected 3 finite numbers"):
        mesh.translated((1, 2))
    with pytest.raises(ValueError, match="factor: expected finite non-zero"):
        mesh.scaled(0)
    with pytest.raises(ValueError, match="axis: expected one of"):
        mesh.mirrored("w")
    with pytest.raises(ValueError, match="axis: expected a non-zero vector"):
        mesh.rotated(10, (0, 0, 0))
    with pytest.raises(ValueError, match="angle: expected a finite number"):
        mesh.rotated(float("nan"))


@pytest.mark.parametrize("mesh", [sm.box(divisions=(2, 1, 1)),
                                  sm.quadrilateral(UNIT_QUAD, (2, 3), order=2)],
                         ids=["hexahedron", "quad9"])
def test_translated_points_are_those_of_the_translated_meshes(mesh):
    # near the mesh (no check), far from it (the cells checked at once), and far enough
    # to merge its nodes (translated names the fault)
    vectors = np.zeros((4, mesh.dim))
    vectors[:, 0] = [0.0, 1.5, 3e3, -7e6]
    points = mesh.translated_points(vectors)
    assert points.shape == (4, mesh.n, mesh.dim)
    for moved, vector in zip(points, vectors, strict=True):
        assert np.array_equal(moved, mesh.translated(vector).points)
    vectors[2, 0] = 1e17
    with pytest.raises(ValueError, match="vector: the transformed mesh is invalid") as caught:
        mesh.translated_points(vectors)
    with pytest.raises(ValueError) as alone:
        mesh.translated(vectors[2])
    assert str(caught.value) == str(alone.value)
    vectors[2, 0] = 1e200
    with pytest.raises(ValueError, match="vector: the transformed mesh has coordinates"):
        mesh.translated_points(vectors)
    with pytest.raises(ValueError, match="vector: expected"):
        mesh.translated_points([[1.0, float("nan"), 0.0][: mesh.dim]])


def test_scaled_jacobian_of_a_box_is_one():
    mesh = sm.box(size=(1, 2, 3), divisions=(2, 2, 2))
    np.testing.assert_allclose(scaled_jacobians(mesh.points, mesh.cells, "hexahedron"), 1.0)


def test_with_sets_and_with_name_return_new_meshes():
    mesh = sm.box(divisions=(1, 1, 1))
    named = mesh.with_name("block")
    assert named.name == "block" and mesh.name == "box"
    assert set(named.cell_sets) == {"block"} and set(mesh.cell_sets) == {"box"}
    composed = sm.compose([mesh, mesh.translated((1, 0, 0)).with_name("other")])[0]
    assert set(composed.cell_sets) == {"box", "other"}
    tagged = mesh.with_sets(node_sets={"corner": [0]})
    assert "corner" in tagged.node_sets and "corner" not in mesh.node_sets


# -- facet sets -------------------------------------------------------------------------
def _facet_set_nodes(mesh, name):
    from stitchmesh.cells import facet_nodes

    return np.unique(facet_nodes(mesh.cells, mesh.cell_type, mesh.facet_sets[name]))


@pytest.mark.parametrize("make", [
    lambda: sm.box(divisions=(2, 3, 4)),
    lambda: sm.box(divisions=(2, 2, 2), order=2, serendipity=True),
    lambda: sm.notched_rectangle((2, 2), (0.5, 0.5), (4, 4, 4), order=2),
    lambda: sm.quarter_ellipse((1, 1), (4, 4, 2), origin=(0, 0)),
    lambda: sm.box_with_spherical_notch((1, 1, 1), 0.5, (4, 3)),
    lambda: sm.box_with_cylindrical_recess((2, 2, 1), 0.5, (4, 4, 2, 3)),
])
def test_shapes_name_their_sides_as_facet_sets_through_transforms(make):
    mesh = make()
    assert set(mesh.facet_sets) == set(mesh.node_sets)
    for changed in (mesh, mesh.mirrored("x"), mesh.rotated(30, "y" if mesh.dim == 3 else "z"),
                    mesh.scaled(-1.5), sm.renumber(mesh.mirrored("y")).mesh):
        for name in changed.facet_sets:
            np.testing.assert_array_equal(_facet_set_nodes(changed, name),
                                          changed.node_sets[name])


def test_facet_sets_are_validated_and_sorted():
    mesh = sm.box(divisions=(2, 1, 1))
    with pytest.raises(ValueError, match=r"facet_sets\['bad'\].*rows \[0\]"):
        mesh.with_sets(facet_sets={"bad": [[2, 0]]})
    with pytest.raises(ValueError, match=r"local facet in \[0, 6\)"):
        mesh.with_sets(facet_sets={"bad": [[0, 6]]})
    with pytest.raises(ValueError, match=r"expected \(k, 2\) integer rows"):
        mesh.with_sets(facet_sets={"bad": [0, 1, 2]})
    rows = mesh.with_sets(facet_sets={"s": [[1, 3], [0, 2], [1, 3]]}).facet_sets["s"]
    assert rows.tolist() == [[0, 2], [1, 3]] and not rows.flags.writeable


def test_with_sets_adds_or_replaces_and_checks_only_the_sets():
    mesh = sm.box(size=(1, 1, 1), divisions=(1, 1, 1))
    boundary = mesh.boundary
    added = mesh.with_sets({"corner": [0]})
    assert set(added.node_sets) == {*mesh.node_sets, "corner"}
    assert added.boundary is boundary and added.points is mesh.points  # shared, not copied
    replaced = mesh.with_sets({"corner": [0]}, replace=True)
    assert set(replaced.node_sets) == {"corner"}
    assert set(replaced.cell_sets) == set(mesh.cell_sets)  # kinds not given are kept
    with pytest.raises(sm.MeshError, match=r"node_sets\['far'\]: indices must be in \[0, 8\)"):
        mesh.with_sets({"far": [8]})


def test_boundary_record_is_one_layout_for_frames_too():
    frame = sm.polyline([[0, 0], [1, 0], [1, 1]], divisions=2)
    boundary = frame.boundary
    assert boundary.facets.shape == (2, 1)  # the two end nodes, of one bar each
    np.testing.assert_array_equal(boundary.nodes, [0, 4])


# -- transforms check their result (rounding can break a valid mesh) --------------------------
@pytest.mark.parametrize("transform, field", [
    (lambda m: m.scaled(1e308).scaled(1e308), "factor"),
    (lambda m: m.scaled(1e200), "factor"),
    (lambda m: m.scaled(1e-200).scaled(1e-200), "factor"),
    (lambda m: m.translated([1e17, 0, 0]), "vector"),
    (lambda m: m.rotated(45, axis="x").scaled([1, 1, 1e-300]), "factor"),
])
def test_a_transform_that_breaks_the_mesh_in_floating_point_names_its_parameter(transform,
                                                                                field):
    from stitchmesh.errors import ParameterError

    with pytest.raises(ParameterError) as caught:
        transform(sm.box(divisions=(2, 2, 2)))
    assert caught.value.field == field


def test_extreme_but_representable_transforms_are_kept():
    mesh = sm.box(divisions=(2, 2, 2))
    for moved in (mesh.scaled(1e150), mesh.scaled(1e-200), mesh.translated([1e12, 0, 0])):
        assert np.isfinite(moved.points).all()
        moved.validate()
