"""Tests of the 2D elementary subareas (Fig. 2 of the paper): stitchmesh.shapes.planar."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import stitchmesh
from stitchmesh import Mesh, compose, stitch
from stitchmesh.quality import scaled_jacobians
from stitchmesh.shapes import (
    notched_rectangle,
    quadrilateral,
    quarter_annulus,
    quarter_ellipse,
)
from stitchmesh.topology import boundary_facets, boundary_nodes

PROPERTY = settings(max_examples=40, deadline=None)
ARC_TOLERANCE = 1e-12


# -- helpers ------------------------------------------------------------------------------
def cell_areas(mesh: Mesh) -> np.ndarray:
    """Shoelace area of every quad, (m,) float."""
    x, y = mesh.points[mesh.cells, 0], mesh.points[mesh.cells, 1]
    return 0.5 * (x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y).sum(axis=1)


def ellipse_residual(points, center, radii) -> np.ndarray:
    """|((x - xc)/a)^2 + ((y - yc)/b)^2 - 1| for each point."""
    return np.abs((((points - center) / radii) ** 2).sum(axis=1) - 1.0)


def parametric_angles(points, center, radii, lower=0.0) -> np.ndarray:
    """Sorted parametric angles of points on an ellipse, in [lower, lower + 2π)."""
    u = (points - center) / radii
    slack = 1e-9  # an angle a hair below `lower` is `lower`, not `lower + 2π`
    return np.sort(lower - slack + np.mod(np.arctan2(u[:, 1], u[:, 0]) - lower + slack,
                                          2 * np.pi))


def inscribed_fan_area(angles, radii) -> float:
    """Area of the fan of triangles (centre, node k, node k + 1) over sorted angles."""
    return float(0.5 * radii[0] * radii[1] * np.sin(np.diff(angles)).sum())


def arc_nodes(mesh: Mesh, name: str) -> np.ndarray:
    return mesh.points[mesh.node_sets[name]]


def min_scaled_jacobian(mesh: Mesh) -> float:
    return float(scaled_jacobians(mesh.points, mesh.cells, mesh.cell_type).min())


def boundary_edge_count(mesh: Mesh) -> int:
    return len(boundary_facets(mesh)[0])


# -- public API -----------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["notched_rectangle", "quarter_annulus", "quarter_ellipse",
                                  "quadrilateral"])
def test_exported(name):
    assert name in stitchmesh.__all__
    assert name in stitchmesh.shapes.__all__
    assert getattr(stitchmesh, name) is getattr(stitchmesh.shapes, name)


# -- quadrilateral (Fig. 2(a)) --------------------------------------------------------------
SKEWED = [(0.0, 0.0), (4.0, 0.5), (3.5, 3.0), (-0.5, 2.0)]


def test_quadrilateral_counts_sets_and_area():
    mesh = quadrilateral(SKEWED, (5, 3))
    assert (mesh.n, mesh.m, mesh.cell_type) == (24, 15, "quad")
    assert {k: len(v) for k, v in mesh.node_sets.items()} == {
        "bottom": 6, "right": 4, "top": 6, "left": 4}
    np.testing.assert_array_equal(mesh.points[mesh.node_sets["bottom"]][[0, -1]],
                                  np.array(SKEWED)[[0, 1]])
    polygon = Mesh(np.array(SKEWED), [[0, 1, 2, 3]], "quad")
    assert cell_areas(mesh).sum() == pytest.approx(cell_areas(polygon)[0], rel=1e-13)
    every = np.unique(np.concatenate(list(mesh.node_sets.values())))
    np.testing.assert_array_equal(every, boundary_nodes(mesh))


def test_quadrilateral_grading_is_a_geometric_progression():
    mesh = quadrilateral([(0, 0), (1, 0), (1, 1), (0, 1)], (6, 2), grading=(1.5, 1.0))
    x = np.sort(mesh.points[mesh.node_sets["bottom"], 0])
    np.testing.assert_allclose(np.diff(x)[1:] / np.diff(x)[:-1], 1.5, rtol=1e-12)


def test_a_too_steep_grading_names_the_ratio_in_plain_powers_of_ten():
    with pytest.raises(stitchmesh.errors.ParameterError, match="smallest") as caught:
        quadrilateral([(0, 0), (1, 0), (1, 1), (0, 1)], (4, 2), grading=(1e6, 1.0))
    assert " 1e18 times" in str(caught.value)  # it said 10e17
    assert caught.value.field == "grading"


@pytest.mark.parametrize("vertices, message", [
    ([(0, 0), (1, 0), (1, np.nan), (0, 1)], "vertices"),
    ([(0, 0), (0, 1), (1, 1), (1, 0)], "counter-clockwise"),  # clockwise
    ([(0, 0), (2, 0), (0.5, 0.5), (0, 2)], "convex"),  # re-entrant corner
    ([(0, 0), (1, 0), (1, 1)], "vertices"),
])
def test_quadrilateral_rejects_bad_vertices(vertices, message):
    with pytest.raises(ValueError, match=message) as error:
        quadrilateral(vertices, (2, 2))
    assert "vertices" in str(error.value)


@pytest.mark.parametrize("divisions", [(0, 2), (-1, 2), (2,), (2.5, 2), "ab"])
def test_quadrilateral_rejects_bad_divisions(divisions):
    with pytest.raises(ValueError, match="divisions"):
        quadrilateral(SKEWED, divisions)


@PROPERTY
@given(st.lists(st.floats(0.0, 1.0), min_size=4, max_size=4),
       st.lists(st.floats(0.6, 1.4), min_size=4, max_size=4),
       st.integers(1, 6), st.integers(1, 6), st.floats(0.6, 1.7))
def test_quadrilateral_random_convex_is_positive(jitter, scale, nx, ny, grading):
    angles = (np.arange(4) + 0.8 * (np.array(jitter) - 0.5)) * np.pi / 2
    vertices = np.stack([np.cos(angles), np.sin(angles)], axis=1) * np.array(scale)[:, None]
    edge = np.roll(vertices, -1, axis=0) - vertices
    following = np.roll(edge, -1, axis=0)
    turn = edge[:, 0] * following[:, 1] - edge[:, 1] * following[:, 0]
    if not (turn > 1e-3).all():
        return
    mesh = quadrilateral(vertices, (nx, ny), grading=grading)
    assert min_scaled_jacobian(mesh) > 0
    polygon = Mesh(vertices, [[0, 1, 2, 3]], "quad")
    assert cell_areas(mesh).sum() == pytest.approx(cell_areas(polygon)[0], rel=1e-12)


# -- notched rectangle (Fig. 2(b)) ---------------------------------------------------------
W, H, A, B = 4.0, 2.0, 1.0, 0.8


@pytest.mark.parametrize("center, outer", [(None, 8 + 2 * 3), (1.5, 8 + 2 * 3), (0.0, 8 + 3),
                                           (W, 8 + 3)])
def test_notched_rectangle_counts(center, outer):
    nx, ny, nr = 8, 3, 4
    mesh = notched_rectangle((W, H), (A, B), (nx, ny, nr), notch_x=center)
    assert (mesh.n, mesh.m, mesh.cell_type) == ((outer + 1) * (nr + 1), outer * nr, "quad")
    assert len(mesh.node_sets["notch"]) == outer + 1
    assert len(mesh.node_sets["bottom"]) == nx + 1
    assert boundary_edge_count(mesh) == 2 * outer + 2 * nr
    assert mesh.cell_sets["notched_rectangle"].tolist() == list(range(mesh.m))


@pytest.mark.parametrize("center", [None, 1.5, 0.0, W])
def test_notched_rectangle_node_sets_are_the_named_boundary_parts(center):
    nx, ny, nr = 6, 3, 4
    origin = np.array([10.0, -3.0])
    mesh = notched_rectangle((W, H), (A, B), (nx, ny, nr), origin=origin, notch_x=center)
    xc = W / 2 if center is None else center
    local = mesh.points - origin
    sets = mesh.node_sets
    np.testing.assert_array_equal(local[sets["bottom"], 1], 0.0)
    np.testing.assert_allclose(np.sort(local[sets["bottom"], 0]), np.linspace(0, W, nx + 1),
                               atol=1e-14)
    np.testing.assert_allclose(local[sets["left"], 0], 0.0, atol=1e-14)
    np.testing.assert_allclose(local[sets["right"], 0], W, atol=1e-14)
    np.testing.assert_allclose(local[sets["top"], 1], H, atol=1e-14)
    assert ellipse_residual(arc_nodes(mesh, "notch"), origin + np.array([xc, H]), (A, B)).max() \
        < ARC_TOLERANCE
    if xc not in (0.0, W):  # the vertical sides are outer sides, uniform, ny elements
        for side in ("left", "right"):
            np.testing.assert_allclose(np.sort(local[sets[side], 1]), np.linspace(0, H, ny + 1),
                                       atol=1e-14)
        assert len(sets["top"]) == 2 * (nr + 1)
    else:  # the near side below the notch is radial, nr elements
        near = "left" if xc == 0.0 else "right"
        assert len(sets[near]) == nr + 1
        assert np.max(local[sets[near], 1]) == pytest.approx(H - B, abs=1e-14)
        assert len(sets["top"]) == nr + 1
    every = np.unique(np.concatenate(list(sets.values())))
    np.testing.assert_array_equal(every, boundary_nodes(mesh))


@pytest.mark.parametrize("center, removed", [(None, 0.5), (1.3, 0.5), (0.0, 0.25), (W, 0.25)])
def test_notched_rectangle_area_is_exact_up_to_the_chords(center, removed):
    mesh = notched_rectangle((W, H), (A, B), (8, 4, 3), grading=1.4, notch_x=center)
    xc = W / 2 if center is None else center
    assert (cell_areas(mesh) > 0).all()
    angles = parametric_angles(arc_nodes(mesh, "notch"), (xc, H), (A, B), np.pi)
    polygon_area = W * H - inscribed_fan_area(angles, (A, B))
    assert cell_areas(mesh).sum() == pytest.approx(polygon_area, rel=1e-13)
    exact = W * H - removed * np.pi * A * B
    assert cell_areas(mesh).sum() > exact  # chords cut into the notch


def test_notched_rectangle_area_converges_at_second_order():
    exact = W * H - 0.5 * np.pi * A * B
    errors = [abs(cell_areas(notched_rectangle((W, H), (A, B), (4 * k, 2 * k, 2 * k))).sum()
                  - exact) for k in (1, 2, 4, 8)]
    slopes = -np.diff(np.log(errors)) / np.log(2)
    assert errors[-1] < 2e-3
    np.testing.assert_allclose(slopes, 2.0, atol=0.25)


def test_notched_rectangle_grading_compacts_at_the_notch():
    nx, ny, nr, ratio = 6, 3, 5, 1.3
    mesh = notched_rectangle((W, H), (A, B), (nx, ny, nr), grading=ratio)
    # the radial line from the middle of the bottom goes straight up to the notch
    column = ny + nx // 2 + (nx + 2 * ny + 1) * np.arange(nr + 1)
    np.testing.assert_allclose(mesh.points[column, 0], W / 2, atol=1e-14)
    sizes = np.diff(mesh.points[column, 1])  # from the bottom (outer) up to the notch
    np.testing.assert_allclose(sizes[:-1] / sizes[1:], ratio, rtol=1e-12)
    assert mesh.points[column[-1], 1] == pytest.approx(H - B)
    uniform = notched_rectangle((W, H), (A, B), (nx, ny, nr))
    np.testing.assert_allclose(np.diff(uniform.points[column, 1]), (H - B) / nr, rtol=1e-12)


def test_notched_rectangle_stitches_to_a_quadrilateral_below():
    nx, ny, nr = 6, 3, 4
    notched = notched_rectangle((W, H), (A, B), (nx, ny, nr), origin=(0, 1))
    below = quadrilateral([(0, 0), (W, 0), (W, 1), (0, 1)], (nx, 2))
    mesh = stitch(below, notched)
    assert mesh.n == below.n + notched.n - (nx + 1)
    assert boundary_edge_count(mesh) == boundary_edge_count(below) + \
        boundary_edge_count(notched) - 2 * nx


def cavity_pieces(width, height, radii, divisions, grading=None):
    """Four corner-notched rectangles around an elliptic cavity at (width, height)."""
    bottom_left = notched_rectangle((width, height), radii, divisions, grading=grading, name="bl",
                                    notch_x=width)
    bottom_right = notched_rectangle((width, height), radii, divisions, grading=grading,
                                     origin=(width, 0.0), name="br", notch_x=0.0)
    top_left = bottom_left.mirrored("y", point=(0.0, height)).with_name("tl")
    top_right = bottom_left.rotated(180.0, center=(width, height)).with_name("tr")
    return [bottom_left, bottom_right, top_left, top_right]


@pytest.mark.parametrize("grading", [None, 1.5])
def test_four_corner_notches_form_a_rectangle_with_a_cavity(grading):
    width, height, radii, (nx, ny, nr) = 3.0, 2.0, (1.2, 0.8), (5, 3, 4)
    pieces = cavity_pieces(width, height, radii, (nx, ny, nr), grading)
    mesh, report = compose(pieces)
    per_piece = (nx + ny + 1) * (nr + 1)
    assert [s.stitched for s in report.steps] == [0, nr + 1, nr + 1, 2 * (nr + 1)]
    assert mesh.n == sum(p.n for p in pieces) - 4 * (nr + 1) == 4 * per_piece - 4 * (nr + 1)
    assert mesh.m == 4 * (nx + ny) * nr
    # conforming: the only boundary left is the outer rectangle and the cavity
    assert boundary_edge_count(mesh) == 4 * (nx + ny) + 4 * (nx + ny)
    assert min_scaled_jacobian(mesh) > 0
    cavity = arc_nodes(mesh, "notch")
    assert len(cavity) == 4 * (nx + ny)
    assert ellipse_residual(cavity, (width, height), radii).max() < ARC_TOLERANCE
    angles = parametric_angles(cavity, (width, height), radii)
    fan = inscribed_fan_area(np.append(angles, angles[0] + 2 * np.pi), radii)
    area = 4 * width * height - fan
    assert cell_areas(mesh).sum() == pytest.approx(area, rel=1e-13)
    lower, upper = mesh.bounding_box
    np.testing.assert_allclose([*lower, *upper], [0, 0, 2 * width, 2 * height], atol=1e-14)


@pytest.mark.parametrize("kwargs, message", [
    ({"notch_radii": (2.0, 0.5)}, "notch_radii"),  # a = distance to the sides
    ({"notch_radii": (1.0, 2.0)}, "notch_radii"),  # b = height
    ({"notch_radii": (1.6, 0.5), "notch_x": 1.5}, "notch_radii"),
    ({"notch_radii": (4.0, 0.5), "notch_x": 0.0}, "notch_radii"),
    ({"notch_radii": (-1.0, 0.5)}, "notch_radii"),
    ({"notch_radii": (1.0,)}, "notch_radii"),
    ({"notch_x": 4.5}, "notch_x"),
    ({"notch_x": -0.1}, "notch_x"),
    ({"notch_x": float("nan")}, "notch_x"),
    ({"size": (0.0, H)}, "size"),
    ({"size": (W, float("inf"))}, "size"),
    ({"divisions": (4, 0, 2)}, "divisions"),
    ({"divisions": (4, 2)}, "divisions"),
    ({"divisions": (-4, 2, 2)}, "divisions"),
    ({"grading": 0.0}, "grading"),
    ({"grading": (1.2, 1.3)}, "grading"),
    ({"origin": (0.0, np.nan)}, "origin"),
])
def test_notched_rectangle_rejects_bad_parameters(kwargs, message):
    arguments = {"size": (W, H), "notch_radii": (A, B), "divisions": (4, 2, 2), **kwargs}
    with pytest.raises(ValueError, match=message):
        notched_rectangle(**arguments)


@PROPERTY
@given(st.floats(0.5, 10.0), st.floats(0.5, 10.0), st.sampled_from(["middle", "left", "right"]),
       st.floats(0.05, 0.95), st.floats(0.05, 0.95), st.floats(0.05, 0.95),
       st.tuples(st.integers(1, 8), st.integers(1, 8), st.integers(1, 8)),
       st.floats(0.5, 2.0))
def test_notched_rectangle_random_parameters_give_positive_cells(
        width, height, where, position, fa, fb, divisions, grading):
    if where == "middle":
        xc = position * width
        room = min(xc, width - xc)
    else:
        xc = 0.0 if where == "left" else width
        room = width
    radii = (fa * room, fb * height)
    mesh = notched_rectangle((width, height), radii, divisions, grading=grading, notch_x=xc)
    assert min_scaled_jacobian(mesh) > 0
    assert ellipse_residual(arc_nodes(mesh, "notch"), (xc, height), radii).max() < ARC_TOLERANCE
    angles = parametric_angles(arc_nodes(mesh, "notch"), (xc, height), radii, np.pi)
    assert cell_areas(mesh).sum() == pytest.approx(
        width * height - inscribed_fan_area(angles, radii), rel=1e-11)


# -- quarter annulus (Fig. 2(c)) -----------------------------------------------------------
C = np.array([1.0, -2.0])
INNER, OUTER = np.array([1.0, 0.6]), np.array([2.5, 2.0])


def test_quarter_annulus_counts_and_sets():
    nr, nc = 4, 7
    mesh = quarter_annulus(INNER, OUTER, (nc, nr), origin=C)
    assert (mesh.n, mesh.m) == ((nr + 1) * (nc + 1), nr * nc)
    assert {k: len(v) for k, v in mesh.node_sets.items()} == {
        "inner": nc + 1, "outer": nc + 1, "start": nr + 1, "end": nr + 1}
    assert ellipse_residual(arc_nodes(mesh, "inner"), C, INNER).max() < ARC_TOLERANCE
    assert ellipse_residual(arc_nodes(mesh, "outer"), C, OUTER).max() < ARC_TOLERANCE
    np.testing.assert_array_equal(mesh.points[mesh.node_sets["start"], 1], C[1])
    np.testing.assert_array_equal(mesh.points[mesh.node_sets["end"], 0], C[0])
    # the arcs are uniform in parametric angle
    angles = parametric_angles(arc_nodes(mesh, "outer"), C, OUTER)
    np.testing.assert_allclose(np.diff(angles), np.pi / 2 / nc, rtol=1e-12)
    assert boundary_edge_count(mesh) == 2 * (nr + nc)


def test_quarter_annulus_area_exact_up_to_chords_and_converging():
    mesh = quarter_annulus(INNER, OUTER, (5, 3), grading=1.3, origin=C)
    angles = np.linspace(0, np.pi / 2, 6)
    polygon = inscribed_fan_area(angles, OUTER) - inscribed_fan_area(angles, INNER)
    assert cell_areas(mesh).sum() == pytest.approx(polygon, rel=1e-13)
    exact = np.pi / 4 * (OUTER.prod() - INNER.prod())
    errors = [abs(cell_areas(quarter_annulus(INNER, OUTER, (2 * k, k), origin=C)).sum() - exact)
              for k in (2, 4, 8, 16)]
    np.testing.assert_allclose(-np.diff(np.log(errors)) / np.log(2), 2.0, atol=0.1)


def test_quarter_annulus_grading_compacts_at_the_inner_ellipse():
    mesh = quarter_annulus(INNER, OUTER, (3, 5), grading=1.4, origin=(0, 0))
    start = mesh.points[mesh.node_sets["start"], 0]  # along the x axis, inner to outer
    sizes = np.diff(np.sort(start))
    np.testing.assert_allclose(sizes[1:] / sizes[:-1], 1.4, rtol=1e-12)


@pytest.mark.parametrize("kwargs, message", [
    ({"outer_radii": (1.0, 2.0)}, "outer_radii"),  # a2 == a1
    ({"outer_radii": (2.0, 0.5)}, "outer_radii"),  # b2 < b1
    ({"inner_radii": (0.0, 0.6)}, "inner_radii"),
    ({"inner_radii": (1.0, -0.6)}, "inner_radii"),
    ({"origin": (np.inf, 0.0)}, "origin"),
    ({"divisions": (0, 3)}, "divisions"),
    ({"divisions": (3, -3)}, "divisions"),
    ({"grading": -1.0}, "grading"),
])
def test_quarter_annulus_rejects_bad_parameters(kwargs, message):
    arguments = {"origin": C, "inner_radii": INNER, "outer_radii": OUTER, "divisions": (3, 2),
                 **kwargs}
    with pytest.raises(ValueError, match=message):
        quarter_annulus(**arguments)


@PROPERTY
@given(st.floats(0.1, 5.0), st.floats(0.1, 5.0), st.floats(0.05, 4.0), st.floats(0.05, 4.0),
       st.integers(1, 8), st.integers(1, 10), st.floats(0.5, 2.0))
def test_quarter_annulus_random_parameters_give_positive_cells(a1, b1, fa, fb, nr, nc, grading):
    inner, outer = np.array([a1, b1]), np.array([a1 * (1 + fa), b1 * (1 + fb)])
    mesh = quarter_annulus(inner, outer, (nc, nr), grading=grading, origin=(0.0, 0.0))
    assert min_scaled_jacobian(mesh) > 0
    assert ellipse_residual(arc_nodes(mesh, "inner"), (0, 0), inner).max() < ARC_TOLERANCE
    assert ellipse_residual(arc_nodes(mesh, "outer"), (0, 0), outer).max() < ARC_TOLERANCE


# -- quarter ellipse (Fig. 2(d)) -----------------------------------------------------------
RADII = np.array([2.0, 1.2])


@pytest.mark.parametrize("divisions", [(1, 1, 1), (4, 4, 3), (6, 2, 3), (2, 7, 1)])
def test_quarter_ellipse_counts_sets_and_conformity(divisions):
    nx, ny, nr = divisions
    mesh = quarter_ellipse(RADII, divisions, origin=C)
    assert mesh.n == (nx + 1) * (ny + 1) + nr * (nx + ny + 1)
    assert mesh.m == nx * ny + nr * (nx + ny)
    assert {k: len(v) for k, v in mesh.node_sets.items()} == {
        "arc": nx + ny + 1, "xaxis": nx + nr + 1, "yaxis": ny + nr + 1}
    assert mesh.cell_sets["quarter_ellipse"].tolist() == list(range(mesh.m))
    # the three blocks are stitched: no boundary left between them
    assert boundary_edge_count(mesh) == (nx + nr) + (ny + nr) + (nx + ny)
    np.testing.assert_array_equal(mesh.points[mesh.node_sets["xaxis"], 1], C[1])
    np.testing.assert_array_equal(mesh.points[mesh.node_sets["yaxis"], 0], C[0])
    assert ellipse_residual(arc_nodes(mesh, "arc"), C, RADII).max() < ARC_TOLERANCE
    angles = parametric_angles(arc_nodes(mesh, "arc"), C, RADII)
    np.testing.assert_allclose(np.diff(angles), np.pi / 2 / (nx + ny), rtol=1e-12)


def test_quarter_ellipse_area_exact_up_to_chords_and_converging():
    mesh = quarter_ellipse(RADII, (3, 5, 2), grading=1.5, origin=C)
    angles = np.linspace(0, np.pi / 2, 9)
    assert cell_areas(mesh).sum() == pytest.approx(inscribed_fan_area(angles, RADII), rel=1e-13)
    exact = np.pi / 4 * RADII.prod()
    errors = [abs(cell_areas(quarter_ellipse(RADII, (k, k, k), origin=C)).sum() - exact)
              for k in (2, 4, 8, 16)]
    np.testing.assert_allclose(-np.diff(np.log(errors)) / np.log(2), 2.0, atol=0.1)


def test_quarter_ellipse_grading_compacts_at_the_arc():
    nx, ny, nr = 3, 3, 5
    mesh = quarter_ellipse(RADII, (nx, ny, nr), grading=1.4, origin=(0, 0))
    x = np.sort(mesh.points[mesh.node_sets["xaxis"], 0])
    core, radial = np.diff(x[: nx + 1]), np.diff(x[nx:])
    np.testing.assert_allclose(core, core[0], rtol=1e-12)  # the core is uniform
    np.testing.assert_allclose(radial[:-1] / radial[1:], 1.4, rtol=1e-12)  # shrinking outward


def test_quarter_ellipse_core_parameter():
    small = quarter_ellipse((1, 1), (2, 2, 2), core=0.3, origin=(0, 0))
    large = quarter_ellipse((1, 1), (2, 2, 2), core=0.7, origin=(0, 0))
    # with nx = ny the core's far corner is at radius `core` on the diagonal
    for mesh, rho in ((small, 0.3), (large, 0.7)):
        corner = mesh.points[8]  # core node (2, 2), numbered i fastest
        np.testing.assert_allclose(corner, rho * np.sqrt(0.5) * np.ones(2), rtol=1e-12)
    for bad in (0.0, 1.0, -0.5, float("nan")):
        with pytest.raises(ValueError, match="core"):
            quarter_ellipse((1, 1), (2, 2, 2), core=bad, origin=(0, 0))


def test_quarter_ellipse_and_quarter_annulus_stitch_along_the_arc():
    nx, ny, nr = 3, 4, 2
    inside = quarter_ellipse(RADII, (nx, ny, nr), origin=C)
    ring = quarter_annulus(RADII, 1.6 * RADII, (nx + ny, 3), origin=C)
    mesh = stitch(inside, ring)
    assert mesh.n == inside.n + ring.n - (nx + ny + 1)
    assert boundary_edge_count(mesh) == (nx + nr + 3) + (ny + nr + 3) + (nx + ny)


@pytest.mark.parametrize("kwargs, message", [
    ({"radii": (0.0, 1.0)}, "radii"),
    ({"radii": (1.0, np.nan)}, "radii"),
    ({"radii": (1.0, 2.0, 3.0)}, "radii"),
    ({"origin": (0.0,)}, "origin"),
    ({"divisions": (2, 2)}, "divisions"),
    ({"divisions": (2, 0, 2)}, "divisions"),
    ({"grading": "steep"}, "grading"),
])
def test_quarter_ellipse_rejects_bad_parameters(kwargs, message):
    arguments = {"origin": C, "radii": RADII, "divisions": (2, 3, 2), **kwargs}
    with pytest.raises(ValueError, match=message):
        quarter_ellipse(**arguments)


@PROPERTY
@given(st.floats(0.1, 10.0), st.floats(0.1, 10.0),
       st.tuples(st.integers(1, 12), st.integers(1, 12), st.integers(1, 8)),
       st.floats(0.5, 2.0))
def test_quarter_ellipse_random_parameters_give_positive_cells(a, b, divisions, grading):
    mesh = quarter_ellipse((a, b), divisions, grading=grading, origin=(0.0, 0.0))
    assert min_scaled_jacobian(mesh) > 0
    assert ellipse_residual(arc_nodes(mesh, "arc"), (0, 0), (a, b)).max() < ARC_TOLERANCE
    nx, ny, nr = divisions
    assert boundary_edge_count(mesh) == 2 * (nx + ny + nr)
