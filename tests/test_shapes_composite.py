"""Composite shapes: a rectangle with a hole, a plate with a cylindrical hole, a box with a
spherical cavity, each the stitching of elementary subareas."""

from __future__ import annotations

import numpy as np
import pytest
from cli_promise import run_main
from hypothesis import given, settings
from hypothesis import strategies as st
from theorems import stitch_checking_theorems

import stitchmesh as sm
from stitchmesh.conformity import check_conformity
from stitchmesh.errors import ParameterError
from stitchmesh.model import build_model, parse_model
from stitchmesh.shapes.composite import (
    box_with_cylindrical_hole_parts,
    box_with_spherical_cavity_parts,
    rectangle_with_hole_parts,
)

SHAPES = [
    (sm.rectangle_with_hole, rectangle_with_hole_parts, ((3.0, 2.0), (0.6, 0.4), (6, 4, 3))),
    (sm.box_with_cylindrical_hole, box_with_cylindrical_hole_parts,
     ((3.0, 2.0, 0.5), 0.5, (6, 4, 2, 3))),
    (sm.box_with_spherical_cavity, box_with_spherical_cavity_parts,
     ((2.0, 2.0, 1.6), 0.5, (4, 3))),
]


def quad_areas(mesh) -> np.ndarray:
    """(m,) areas of straight-sided quads (shoelace over the corners)."""
    x, y = mesh.points[mesh.cells[:, :4]].transpose(2, 0, 1)
    return 0.5 * (x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y).sum(axis=1)


def polygon_area(points: np.ndarray) -> float:
    """Area of the polygon through `points` (n, 2), taken in angular order about their mean."""
    centre = points.mean(axis=0)
    order = np.argsort(np.arctan2(*(points - centre).T[::-1]))
    x, y = points[order].T
    return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


@pytest.mark.parametrize("whole, parts_of, args", SHAPES)
def test_parts_stitch_by_theorems_1_and_2_into_the_shape(whole, parts_of, args):
    parts = parts_of(*args, name="body")
    stitched = stitch_checking_theorems(list(parts))
    mesh, report = sm.compose(parts)
    np.testing.assert_array_equal(mesh.points, stitched.points)
    np.testing.assert_array_equal(mesh.cells, stitched.cells)
    # Theorem 1 over the whole composition: m = sum m_i, n = sum n_i - sum q_i
    assert mesh.m == sum(p.m for p in parts) == sum(s.elements for s in report.steps)
    assert mesh.n == sum(p.n for p in parts) - sum(s.stitched for s in report.steps)
    assert [s.subarea for s in report.steps] == [p.name for p in parts]
    one = whole(*args, name="body")
    np.testing.assert_array_equal(one.points, mesh.points)
    np.testing.assert_array_equal(one.cells, mesh.cells)
    assert check_conformity(one).ok
    assert set(one.cell_sets) == {"body", *(p.name for p in parts)}
    assert len(one.cell_sets["body"]) == one.m


def test_rectangle_with_hole_counts_sets_and_exact_area():
    nx, ny, nr = 8, 6, 3
    mesh = sm.rectangle_with_hole((4.0, 3.0), (1.0, 0.5), (nx, ny, nr), origin=(1.0, -1.0))
    assert mesh.m == 2 * nr * (nx + ny)
    assert mesh.n == 2 * (nx + ny) * (nr + 1)
    x, y = mesh.points.T
    sets = mesh.node_sets
    assert set(sets) == {"left", "right", "bottom", "top", "hole"}
    np.testing.assert_array_equal(np.sort(sets["left"]), np.flatnonzero(x == 1.0))
    np.testing.assert_array_equal(np.sort(sets["right"]), np.flatnonzero(np.isclose(x, 5.0)))
    np.testing.assert_array_equal(np.sort(sets["bottom"]), np.flatnonzero(y == -1.0))
    np.testing.assert_array_equal(np.sort(sets["top"]), np.flatnonzero(np.isclose(y, 2.0)))
    assert len(sets["left"]) == ny + 1 and len(sets["bottom"]) == nx + 1
    hole = mesh.points[sets["hole"]]
    assert len(hole) == 2 * (nx + ny)
    np.testing.assert_allclose(((hole[:, 0] - 3.0) / 1.0) ** 2 + ((hole[:, 1] - 0.5) / 0.5) ** 2,
                               1.0, atol=1e-12)
    # straight-sided cells: the area is the rectangle's less the hole's inscribed polygon
    areas = quad_areas(mesh)
    assert (areas > 0).all()
    assert areas.sum() == pytest.approx(12.0 - polygon_area(hole), rel=1e-13)
    assert set(mesh.facet_sets) == set(sets)


def test_plate_with_cylindrical_hole_is_the_extruded_rectangle_with_hole():
    plate = sm.box_with_cylindrical_hole((3.0, 2.0, 0.5), 0.6, (6, 4, 2, 3))
    section = sm.rectangle_with_hole((3.0, 2.0), 0.6, (6, 4, 3))
    extruded = sm.compose([sm.extrude(p, 0.5, 2) for p in
                           rectangle_with_hole_parts((3.0, 2.0), 0.6, (6, 4, 3))])[0]
    np.testing.assert_allclose(np.unique(np.round(plate.points, 12), axis=0),
                               np.unique(np.round(extruded.points, 12), axis=0), atol=1e-12)
    assert plate.m == 2 * section.m and plate.n == 3 * section.n
    assert set(plate.node_sets) == {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax", "hole"}
    z = plate.points[:, 2]
    np.testing.assert_array_equal(np.sort(plate.node_sets["zmax"]),
                                  np.flatnonzero(np.isclose(z, 0.5)))
    hole = plate.points[plate.node_sets["hole"]]
    np.testing.assert_allclose(np.hypot(hole[:, 0] - 1.5, hole[:, 1] - 1.0), 0.6, atol=1e-12)
    # prisms of the section: the volume is the section's area times the thickness, exactly
    from test_shapes_solid import hex_volumes

    volume = hex_volumes(plate).sum()
    assert volume == pytest.approx(0.5 * quad_areas(section).sum(), rel=1e-12)


def test_box_with_spherical_cavity_sets_and_volume_converge():
    mesh = sm.box_with_spherical_cavity((2.0, 2.0, 2.0), 0.5, (4, 3), origin=(-1, -1, -1))
    assert set(mesh.node_sets) == {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax", "cavity"}
    cavity = mesh.points[mesh.node_sets["cavity"]]
    np.testing.assert_allclose(np.linalg.norm(cavity, axis=1), 0.5, atol=1e-12)
    for axis in range(3):
        for side, value in (("min", -1.0), ("max", 1.0)):
            members = np.sort(mesh.node_sets["xyz"[axis] + side])
            np.testing.assert_array_equal(
                members, np.flatnonzero(np.isclose(mesh.points[:, axis], value)))
            assert len(members) == 5 * 5
    from test_shapes_solid import hex_volumes

    exact = 8.0 - 4.0 / 3.0 * np.pi * 0.5 ** 3
    errors = []
    for n in (4, 8):
        fine = sm.box_with_spherical_cavity(2.0, 0.5, (n, n // 2))
        assert check_conformity(fine).ok
        errors.append(abs(hex_volumes(fine).sum() - exact))
    assert errors[1] < errors[0] / 3  # second order in the element size


def test_quadratic_rectangle_with_hole_has_mid_nodes_on_the_ellipse():
    mesh = sm.rectangle_with_hole((3.0, 2.0), (0.8, 0.5), (6, 4, 2), order=2,
                                  serendipity=True)
    assert mesh.cell_type == "quad8"
    hole = mesh.points[mesh.node_sets["hole"]]
    assert len(hole) == 2 * 2 * (6 + 4)
    np.testing.assert_allclose(((hole[:, 0] - 1.5) / 0.8) ** 2 + ((hole[:, 1] - 1) / 0.5) ** 2,
                               1.0, atol=1e-12)
    assert check_conformity(mesh).ok


@given(w=st.floats(0.5, 5.0), ratio=st.floats(0.5, 2.0), fa=st.floats(0.3, 0.8),
       fb=st.floats(0.3, 0.8), nx=st.integers(2, 4), ny=st.integers(2, 4),
       nr=st.integers(1, 4), grading=st.floats(0.7, 1.5))
@settings(max_examples=25)
def test_rectangle_with_hole_properties(w, ratio, fa, fb, nx, ny, nr, grading):
    # (compose's touching check refuses some very coarse, slender ones that do conform:
    # a known limit of that check, outside these ranges)
    h = w * ratio
    radii = (fa * w / 2, fb * h / 2)
    mesh = sm.rectangle_with_hole((w, h), radii, (2 * nx, 2 * ny, nr), grading=grading)
    assert mesh.m == 4 * nr * (nx + ny)
    assert mesh.n == 4 * (nx + ny) * (nr + 1)
    assert (quad_areas(mesh) > 0).all()
    hole = mesh.points[mesh.node_sets["hole"]]
    assert quad_areas(mesh).sum() == pytest.approx(w * h - polygon_area(hole), rel=1e-9)
    assert check_conformity(mesh).ok


@pytest.mark.parametrize("call, field", [
    (lambda: sm.rectangle_with_hole((3, 2), (0.5, 0.5), (5, 4, 2)), "divisions"),
    (lambda: sm.rectangle_with_hole((3, 2), (1.6, 0.5), (6, 4, 2)), "hole_radii"),
    (lambda: sm.rectangle_with_hole((3, -2), (0.5, 0.5), (6, 4, 2)), "size"),
    (lambda: sm.box_with_cylindrical_hole((3, 2, 1), 1.0, (6, 4, 2, 2)), "hole_radius"),
    (lambda: sm.box_with_cylindrical_hole((3, 2, 1), 0.5, (6, 3, 2, 2)), "divisions"),
    (lambda: sm.box_with_spherical_cavity((2, 2, 2), 0.99, (4, 2)), "cavity_radius"),
    (lambda: sm.box_with_spherical_cavity((2, 2, 2), 0.5, (3, 2)), "divisions"),
])
def test_bad_parameters_name_the_composite_parameter(call, field):
    with pytest.raises(ParameterError) as caught:
        call()
    assert caught.value.field == field


MODEL = """\
[parameters]
r = 0.4

[[subarea]]
shape = "rectangle_with_hole"
name = "plate"
size = [3.0, 2.0]
hole_radii = ["r", "r"]
divisions = [6, 4, 3]
rename_sets = { hole = "bore" }
add_sets = { edge = { union = ["left", "bottom"] }, corner = { box = [[3, 2], [3, 2]] } }

[[subarea]]
shape = "quadrilateral"
name = "strip"
vertices = [[3.0, 0.0], [4.0, 0.0], [4.0, 2.0], [3.0, 2.0]]
divisions = [2, 4]
"""


def test_model_reports_the_parts_and_applies_sets_to_all_of_them():
    result = build_model(parse_model(MODEL))
    names = [s.subarea for s in result.report.steps]
    assert names == ["plate_ll", "plate_lr", "plate_ur", "plate_ul", "strip"]
    sets = result.composed.node_sets
    assert len(sets["bore"]) == 20 and "hole" not in sets
    assert len(sets["edge"]) == 5 + 7 - 1
    assert len(sets["corner"]) == 1
    assert result.conformity.ok and not result.warnings
    assert "bore" in result.composed.facet_sets and "edge" in result.composed.facet_sets
    refined = build_model(parse_model(MODEL), refine=2)
    assert refined.mesh.m == 4 * result.mesh.m and refined.conformity.ok


def test_model_extrudes_a_composite_section_part_by_part():
    text = """\
[[subarea]]
shape = "extrude"
name = "slab"
height = 0.5
divisions = 2
section = { shape = "rectangle_with_hole", size = [3, 2], hole_radii = 0.6, divisions = [6, 4, 3] }
"""
    result = build_model(parse_model(text))
    assert [s.subarea for s in result.report.steps] == [f"slab_{q}" for q in
                                                         ("ll", "lr", "ur", "ul")]
    plate = sm.box_with_cylindrical_hole((3.0, 2.0, 0.5), 0.6, (6, 4, 2, 3))
    assert (result.mesh.n, result.mesh.m) == (plate.n, plate.m)
    assert {"hole", "zmin", "zmax", "left"} <= set(result.mesh.node_sets)


@pytest.mark.parametrize("change, field", [
    (("divisions = [6, 4, 3]", "divisions = [5, 4, 3]"), "subarea[1].divisions"),
    (('hole_radii = ["r", "r"]', "hole_radii = [2.0, 0.5]"), "subarea[1].hole_radii"),
    (("rename_sets = { hole = \"bore\" }", "rename_sets = { notch = \"bore\" }"),
     "subarea[1].rename_sets.notch"),
])
def test_cli_bad_composite_exits_2_with_one_line(tmp_path, change, field):
    model = tmp_path / "bad.toml"
    model.write_text(MODEL.replace(*change))
    status, _, err = run_main("build", model, "-o", tmp_path / "out.vtu")
    assert status == 2
    assert len(err.strip().splitlines()) == 1
    assert f": {field}: " in err
    assert not (tmp_path / "out.vtu").exists()


@pytest.mark.parametrize("parts_of, args", [
    (rectangle_with_hole_parts, ((2.0, 1.0), (0.4, 0.3), (4, 2, 2))),
    (box_with_cylindrical_hole_parts, ((2.0, 1.0, 0.5), 0.3, (4, 2, 1, 2))),
    (box_with_spherical_cavity_parts, ((1.0, 1.0, 1.0), 0.3, (2, 2))),
])
def test_a_composite_made_again_elsewhere_is_named_and_placed_as_if_made_first(parts_of, args):
    # the pieces of a repeated argument set are made once: the second body, under another
    # name and origin, is the one a first call makes there
    dim = len(args[0])
    first = parts_of(*args, name="a")
    again = parts_of(*args, name="b", origin=(3.0,) * dim)
    alone = parts_of(*args[:2], tuple(args[2]), name="b", origin=[3.0] * dim, grading=1.0)
    for a, b, c in zip(first, again, alone, strict=True):
        assert b.name == c.name == a.name.replace("a", "b", 1)
        assert np.array_equal(b.points, c.points) and np.array_equal(b.cells, a.cells)
        assert {k: v.tolist() for k, v in b.cell_sets.items()} == \
            {k: v.tolist() for k, v in c.cell_sets.items()}
        assert set(b.node_sets) == set(a.node_sets) and set(b.facet_sets) == set(a.facet_sets)
    with pytest.raises(ParameterError, match="order: expected 1"):
        parts_of(*args, name="a", order=True)  # not the pieces of order=1
