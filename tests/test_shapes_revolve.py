"""Tests of revolve: a 2D quad mesh turned about an axis in its plane into hexahedra."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from cli_promise import assert_clean_error, hidden_files, run_main
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.spatial import cKDTree

from stitchmesh import (
    ParameterError,
    compose,
    extrude,
    notched_rectangle,
    quadrilateral,
    quarter_annulus,
    quarter_ellipse,
    revolve,
)
from stitchmesh.cells import cell_type_info, shape_gradients
from stitchmesh.conformity import check_conformity
from stitchmesh.fem.reference import gauss
from stitchmesh.model import build_model, load_model, parse_model
from stitchmesh.quality import node_jacobians, scaled_corner_jacobians
from stitchmesh.shapes import spacing
from stitchmesh.topology import boundary_facets


# -- helpers ---------------------------------------------------------------------------
def cell_integrals(mesh, weight=None) -> np.ndarray:
    """Integral over each cell of `weight(x)` (default 1) by the isoparametric map, (m,)."""
    dim = cell_type_info(mesh.cell_type).dim
    xi, w = gauss(dim, 4)
    gradients = shape_gradients(mesh.cell_type, xi)  # (q, dim, nu)
    nodes = mesh.points[mesh.cells]  # (m, nu, d)
    jacobian = np.einsum("qik,mkd->mqid", gradients, nodes)
    from stitchmesh.cells import shape_functions

    at = np.einsum("qk,mkd->mqd", shape_functions(mesh.cell_type, xi), nodes)
    values = np.ones(at.shape[:2]) if weight is None else weight(at)
    return (np.linalg.det(jacobian) * values * w).sum(axis=1)


def first_moment(section, direction=(0.0, 1.0), center=(0.0, 0.0)) -> float:
    """The integral over `section` of the distance to the axis (Pappus: volume / angle)."""
    u = np.asarray(direction, float) / np.hypot(*direction)

    def distance(x):
        offset = x - np.asarray(center)
        return np.abs(u[0] * offset[..., 1] - u[1] * offset[..., 0])

    return float(cell_integrals(section, distance).sum())


def assert_positive(mesh) -> None:
    mesh.validate()
    if cell_type_info(mesh.cell_type).order == 1:
        assert scaled_corner_jacobians(mesh.points, mesh.cells, mesh.cell_type).min() > 0
    else:
        assert node_jacobians(mesh.points, mesh.cells, mesh.cell_type, scaled=True).min() > 0


def assert_no_duplicate_nodes(mesh) -> None:
    distance, _ = cKDTree(mesh.points).query(mesh.points, k=2)
    assert distance[:, 1].min() > 1e-6 * np.ptp(mesh.points, axis=0).max()


def ring_section(order=1, serendipity=False, divisions=(3, 2)):
    """The rectangle 1 <= x <= 2, 0 <= y <= 1: a thick ring about the y axis."""
    return quadrilateral([[1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0]], divisions,
                         order=order, serendipity=serendipity, name="ring")


def radius(points) -> np.ndarray:
    """Distance from the y axis."""
    return np.hypot(points[..., 0], points[..., 2])


# -- volume: Pappus ----------------------------------------------------------------------
@pytest.mark.parametrize("angle", [30.0, 90.0, 250.0, 360.0])
def test_linear_volume_is_pappus_times_the_chord_factor(angle):
    """A layer of linear prisms turning by d has volume sin(d) * int r dA exactly (its cells
    are the chords of the circles), so the volume is Pappus' times sin(d) / d."""
    section = notched_rectangle((2.0, 1.5), (0.5, 0.4), (4, 3, 2), origin=(0.5, -1.0))
    layers = 9
    solid = revolve(section, angle, layers)
    step = np.deg2rad(angle) / layers
    pappus = np.deg2rad(angle) * first_moment(section)
    np.testing.assert_allclose(cell_integrals(solid).sum(), pappus * np.sin(step) / step,
                               rtol=1e-12)


def test_graded_linear_volume_sums_the_sines_of_the_layers():
    section = ring_section()
    solid = revolve(section, 180.0, 5, grading=1.4)
    layers = np.deg2rad(180.0) * np.diff(spacing(5, 1.4))
    np.testing.assert_allclose(cell_integrals(solid).sum(),
                               np.sin(layers).sum() * first_moment(section), rtol=1e-12)
    assert np.all(np.diff(layers) > 0)  # grading > 1: the layers grow


@pytest.mark.parametrize(("order", "serendipity"), [(2, False), (2, True)])
def test_quadratic_volume_converges_at_fourth_order(order, serendipity):
    """Mid nodes on the circles: the error falls 16-fold when the layers are halved."""
    section = ring_section(order, serendipity)
    exact = 2.0 * np.pi * first_moment(section)
    errors = [abs(cell_integrals(revolve(section, 360.0, n)).sum() / exact - 1)
              for n in (6, 12)]
    assert errors[1] < 2e-4
    assert 14.0 < errors[0] / errors[1] < 18.0
    linear = abs(cell_integrals(revolve(ring_section(), 360.0, 12)).sum() / exact - 1)
    assert errors[1] < linear / 100


# -- closing the full turn by the stitching rule --------------------------------------------
@pytest.mark.parametrize(("order", "serendipity", "per_layer"),
                         [(1, False, lambda s: s.n), (2, False, lambda s: 2 * s.n),
                          (2, True, lambda s: s.n + 12)])  # quad8 (3, 2): 12 corner nodes
def test_full_turn_has_no_duplicate_nodes_and_no_seam(order, serendipity, per_layer):
    section = ring_section(order, serendipity)
    layers = 8
    solid = revolve(section, 360.0, layers)
    assert solid.n == per_layer(section) * layers  # n = n1 + n2 - q (Theorem 1's count)
    assert solid.m == section.m * layers
    assert solid.cell_type == {"quad": "hexahedron", "quad8": "hexahedron20",
                               "quad9": "hexahedron27"}[section.cell_type]
    assert_no_duplicate_nodes(solid)
    assert_positive(solid)
    assert check_conformity(solid).ok
    assert "start" not in solid.node_sets and "end" not in solid.node_sets
    # the boundary: the inner and outer cylinders and the two annuli, no seam faces
    facets, _ = boundary_facets(solid)
    assert len(facets) == layers * 2 * (3 + 2)
    corners = solid.points[facets[:, :4]]
    on_seam = (np.abs(corners[..., 2]) < 1e-9).all(axis=1) & (corners[..., 0] > 0).all(axis=1)
    assert not on_seam.any()


def test_full_turn_numbering_follows_theorem_2():
    """Levels in order; the last layer's closing level takes the first level's numbers."""
    section = ring_section()
    layers = 6
    solid = revolve(section, 360.0, layers)
    n2d = section.n
    theta = np.deg2rad(60.0) * np.arange(layers)
    levels = solid.points.reshape(layers, n2d, 3)
    x, y = section.points.T
    np.testing.assert_allclose(levels[..., 0], np.cos(theta)[:, None] * x, atol=1e-15)
    np.testing.assert_allclose(levels[..., 2], -np.sin(theta)[:, None] * x, atol=1e-15)
    np.testing.assert_array_equal(levels[..., 1], np.broadcast_to(y, (layers, n2d)))
    np.testing.assert_array_equal(levels[0, :, :2], section.points)  # bit for bit
    cells = solid.cells.reshape(layers, section.m, 8)
    last = cells[-1]
    assert set(np.unique(last)) == set(range((layers - 1) * n2d, layers * n2d)) | set(
        np.unique(section.cells))
    # the same mesh as the open turn with its last level's nodes renumbered to the first's
    open_turn = revolve(section, 359.0, layers)
    number = np.arange(open_turn.n)
    number[layers * n2d:] = np.arange(n2d)
    np.testing.assert_array_equal(number[open_turn.cells], solid.cells)


def test_full_turn_at_three_layers_and_refusal_at_two():
    solid = revolve(ring_section(), 360.0, 3)
    assert solid.n == 3 * 12 and check_conformity(solid).ok
    with pytest.raises(ParameterError, match=r"^divisions: .*at least 3 divisions"):
        revolve(ring_section(), 360.0, 2)
    with pytest.raises(ParameterError, match=r"^divisions: .*180"):
        revolve(ring_section(), 200.0, 1)


def test_full_turn_stitches_to_a_composite_core():
    """The advice for a section that reaches the axis: a core around it, stitched on."""
    quarter = quarter_ellipse((1.0, 1.0), (2, 2, 2), name="core")
    disk, _ = compose([quarter, quarter.mirrored("x"), quarter.rotated(180.0),
                       quarter.mirrored("y")], name="core")
    core = extrude(disk, 1.0, 2).rotated(-90.0, axis="x")  # its axis along y
    ring = revolve(ring_section(divisions=(3, 2)), 360.0, 16, name="ring")
    solid, report = compose([core, ring], name="cylinder")
    assert report.steps[1].stitched == 16 * 3
    assert check_conformity(solid).ok
    assert_no_duplicate_nodes(solid)


# -- partial turns ---------------------------------------------------------------------------
@pytest.mark.parametrize("angle", [15.0, 90.0, 179.0, 345.0])
def test_partial_turn_counts_and_end_faces(angle):
    section = ring_section()
    layers = 4 if angle < 300 else 5
    solid = revolve(section, angle, layers)
    assert (solid.n, solid.m) == (section.n * (layers + 1), section.m * layers)
    np.testing.assert_array_equal(solid.node_sets["start"], np.arange(section.n))
    np.testing.assert_array_equal(solid.node_sets["end"],
                                  np.arange(layers * section.n, (layers + 1) * section.n))
    np.testing.assert_array_equal(solid.points[: section.n, :2], section.points)
    assert (solid.points[: section.n, 2] == 0).all()
    end = solid.points[solid.node_sets["end"]]
    np.testing.assert_allclose(np.arctan2(-end[:, 2], end[:, 0]) % (2 * np.pi),
                               np.deg2rad(angle), atol=1e-12)
    assert {"start", "end"} <= set(solid.facet_sets)
    assert len(solid.facet_sets["start"]) == len(solid.facet_sets["end"]) == section.m
    assert_positive(solid)
    assert check_conformity(solid).ok


def test_quadratic_mid_nodes_lie_on_the_circles():
    """Every node turns on its circle; the mid levels are at the middle angles (a chord's
    midpoint would be nearer the axis by the factor cos(d / 2))."""
    for serendipity in (False, True):
        section = ring_section(2, serendipity)
        solid = revolve(section, 90.0, 3)
        mids = solid.cells[:, 16:20]  # mid nodes of the edges along the sweep (VTK order)
        ends = solid.cells[:, :4], solid.cells[:, 4:8]
        np.testing.assert_allclose(radius(solid.points[mids]), radius(solid.points[ends[0]]),
                                   rtol=1e-14)
        middle = 0.5 * (np.arctan2(-solid.points[ends[0]][..., 2], solid.points[ends[0]][..., 0])
                        + np.arctan2(-solid.points[ends[1]][..., 2],
                                     solid.points[ends[1]][..., 0]))
        found = np.arctan2(-solid.points[mids][..., 2], solid.points[mids][..., 0])
        np.testing.assert_allclose(found, middle, atol=1e-13)
        assert_positive(solid)


# -- sets, names, axes ------------------------------------------------------------------------
def test_section_sets_become_surfaces_of_revolution():
    section = ring_section()
    section = section.with_sets(cell_sets={"inner_cells": [0, 3]})
    solid = revolve(section, 120.0, 4, name="pipe")
    assert solid.name == "pipe"
    np.testing.assert_allclose(radius(solid.points[solid.node_sets["left"]]), 1.0)
    np.testing.assert_allclose(radius(solid.points[solid.node_sets["right"]]), 2.0)
    np.testing.assert_allclose(solid.points[solid.node_sets["bottom"], 1], 0.0)
    np.testing.assert_allclose(solid.points[solid.node_sets["top"], 1], 1.0)
    for key in ("left", "right", "bottom", "top"):
        assert solid.node_sets[key].size == 5 * section.node_sets[key].size
        assert len(solid.facet_sets[key]) == 4 * {"left": 2, "right": 2}.get(key, 3)
    np.testing.assert_array_equal(solid.cell_sets["inner_cells"],
                                  np.sort(np.add.outer(6 * np.arange(4), [0, 3]).ravel()))
    np.testing.assert_array_equal(solid.cell_sets["ring"], np.arange(solid.m))
    assert revolve(section, 120.0, 4).name == "ring"
    closed = revolve(section, 360.0, 4)
    assert closed.node_sets["left"].size == 4 * section.node_sets["left"].size
    assert len(closed.facet_sets["right"]) == 4 * 2


@pytest.mark.parametrize(("axis", "center"), [("x", (0.0, -0.5)), ((1.0, 1.0), (0.0, -3.0)),
                                              ((0.0, -1.0), (0.0, 0.0)), ("Y", (3.0, 0.0))])
def test_any_axis_in_the_plane_on_either_side(axis, center):
    section = ring_section()
    solid = revolve(section, 360.0, 12, axis=axis, center=center)
    assert_positive(solid)
    assert check_conformity(solid).ok and solid.n == 12 * section.n
    direction = {"x": (1.0, 0.0), "Y": (0.0, 1.0)}.get(axis, axis)
    exact = 2 * np.pi * first_moment(section, direction, center)
    step = 2 * np.pi / 12
    np.testing.assert_allclose(cell_integrals(solid).sum(), exact * np.sin(step) / step,
                               rtol=1e-12)


def test_right_hand_rule_about_the_y_axis():
    """As Gmsh's Extrude {{0, 1, 0}, {0, 0, 0}, angle}: (x, y) to (x cos t, y, -x sin t)."""
    solid = revolve(ring_section(), 90.0, 1)
    end = solid.points[solid.node_sets["end"]]
    np.testing.assert_allclose(end[:, 0], 0.0, atol=1e-15)
    np.testing.assert_allclose(end[:, 2], -ring_section().points[:, 0])


# -- refusals ------------------------------------------------------------------------------
def test_section_on_the_axis_is_refused_naming_its_nodes_and_edges():
    section = quadrilateral([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]], (2, 2))
    with pytest.raises(ParameterError) as caught:
        revolve(section, 360.0, 8)
    error = caught.value
    assert error.field == "section"
    message = str(error)
    assert "touches the axis of revolution at nodes 0 (0.0, 0.0), 3 (0.0, 0.5), 6 (0.0, 1.0)" \
        in message
    assert "along its edges 0-3, 3-6" in message
    assert "leave a small inner radius" in message and "core" in message
    # one corner on the axis: a node, no edge
    corner = quarter_annulus((0.5, 0.5), (1.0, 1.0), (2, 2), origin=(-1.0, 0.0))
    with pytest.raises(ParameterError, match=r"at node \d+ \(0\.0, 0\.0\), where"):
        revolve(corner, 90.0, 4)
    # within the coincidence radius of the axis counts as on it
    near = quadrilateral([[1e-9, 0.0], [1.0, 0.0], [1.0, 1.0], [1e-9, 1.0]], (2, 2))
    with pytest.raises(ParameterError, match="touches the axis"):
        revolve(near, 90.0, 4)
    off = quadrilateral([[1e-3, 0.0], [1.0, 0.0], [1.0, 1.0], [1e-3, 1.0]], (2, 2))
    assert_positive(revolve(off, 360.0, 16))


def test_section_across_the_axis_is_refused():
    with pytest.raises(ParameterError, match=r"^section: .*crosses the axis.*node 0 .* node 2 "):
        revolve(ring_section(), 90.0, 4, center=(1.5, 0.0))
    with pytest.raises(ParameterError, match=r"crosses the axis"):
        revolve(ring_section(), 90.0, 4, axis="x", center=(0.0, 0.4))


@pytest.mark.parametrize(
    ("kwargs", "parameter"),
    [
        ({"angle": 0.0}, "angle"), ({"angle": -10.0}, "angle"), ({"angle": 360.5}, "angle"),
        ({"angle": float("nan")}, "angle"), ({"angle": "90"}, "angle"),
        ({"divisions": 0}, "divisions"), ({"divisions": 2.5}, "divisions"),
        ({"axis": "z"}, "axis"), ({"axis": (0.0, 0.0)}, "axis"), ({"axis": (0, 1, 0)}, "axis"),
        ({"axis": "w"}, "axis"), ({"center": (0.0,)}, "center"),
        ({"center": (np.inf, 0.0)}, "center"), ({"grading": -1.0}, "grading"),
        ({"section": extrude(ring_section(), 1.0, 1)}, "section"),
        ({"section": "ring"}, "section"),
    ],
)
def test_bad_parameters_name_themselves(kwargs, parameter):
    arguments = {"section": ring_section(), "angle": 90.0, "divisions": 4, **kwargs}
    with pytest.raises(ValueError, match=rf"^{parameter}:"):
        revolve(**arguments)


def test_an_axis_so_far_that_coordinates_would_overflow_is_refused():
    section = quadrilateral([[1e149, 0.0], [2e149, 0.0], [2e149, 1e149], [1e149, 1e149]],
                            (1, 1))
    with pytest.raises(ParameterError, match=r"^center: .*within 1e\+150"):
        revolve(section, 90.0, 2, center=(-1e150, 0.0))


# -- a property: any convex section, any axis it stays off ---------------------------------
@st.composite
def sections_and_axes(draw):
    """A perturbed quadrilateral block and an axis beside it, at a gap."""
    width, height = draw(st.floats(0.2, 3.0)), draw(st.floats(0.2, 3.0))
    shift = draw(st.lists(st.floats(-0.2, 0.2), min_size=8, max_size=8))
    vertices = np.array([[0, 0], [width, 0], [width, height], [0, height]], dtype=float)
    vertices = vertices + min(width, height) * np.reshape(shift, (4, 2))
    edge = np.roll(vertices, -1, axis=0) - vertices
    following = np.roll(edge, -1, axis=0)
    assume((edge[:, 0] * following[:, 1] - edge[:, 1] * following[:, 0] > 0).all())
    order = draw(st.sampled_from([(1, False), (2, False), (2, True)]))
    section = quadrilateral(vertices, (draw(st.integers(1, 3)), draw(st.integers(1, 3))),
                            order=order[0], serendipity=order[1])
    angle = draw(st.floats(0.0, 2 * np.pi))
    direction = np.array([np.cos(angle), np.sin(angle)])
    normal = np.array([-direction[1], direction[0]])
    offset = (section.points - section.points.mean(axis=0)) @ normal
    side = draw(st.sampled_from([-1.0, 1.0]))
    gap = draw(st.floats(0.05, 2.0))
    # the axis runs beside the section at `gap`, on the side `side`
    reach = offset.max() if side > 0 else -offset.min()
    center = section.points.mean(axis=0) + side * (reach + gap) * normal
    return section, direction, center


@settings(max_examples=30, deadline=None)
@given(case=sections_and_axes(), angle=st.one_of(st.just(360.0), st.floats(5.0, 300.0)),
       layers=st.integers(3, 9), grading=st.floats(0.8, 1.25))
def test_random_sections_turn_into_valid_conforming_solids(case, angle, layers, grading):
    section, direction, center = case
    solid = revolve(section, angle, layers, axis=direction, center=center, grading=grading)
    assert_positive(solid)
    assert check_conformity(solid).ok
    order = cell_type_info(section.cell_type).order
    levels = order * layers + (angle < 360.0)
    if section.cell_type == "quad8":
        corners = len(np.unique(section.cells[:, :4]))
        expected = (levels // 2 + levels % 2) * section.n + (levels // 2) * corners
    else:
        expected = levels * section.n
    assert (solid.n, solid.m) == (expected, section.m * layers)
    assert_no_duplicate_nodes(solid)
    if order == 1:
        steps = np.deg2rad(angle) * np.diff(spacing(layers, grading))
        np.testing.assert_allclose(cell_integrals(solid).sum(),
                                   np.sin(steps).sum() * first_moment(section, direction,
                                                                      center), rtol=1e-10)


# -- model files and the command line ---------------------------------------------------------
PIPE = """\
[parameters]
r = 1.0
t = "r / 4"
turn = "90 * 4"

[[subarea]]
shape = "revolve"
name = "pipe"
angle = "turn"
divisions = "2 * 4"
axis = "y"
center = [0.0, "-r"]
grading = 1.0

[subarea.section]
shape = "quadrilateral"
vertices = [["r", 0.0], ["r + t", 0.0], ["r + t", 2.0], ["r", 2.0]]
divisions = [2, 4]
rename_sets = { left = "inner" }
"""


def test_model_file_revolve_with_parameters():
    result = build_model(parse_model(PIPE))
    mesh = result.mesh
    assert (mesh.n, mesh.m, mesh.cell_type) == (15 * 8, 8 * 8, "hexahedron")
    assert result.conformity.ok and not result.warnings
    np.testing.assert_allclose(radius(mesh.points[mesh.node_sets["inner"]]), 1.0)
    assert "start" not in mesh.node_sets
    refined = build_model(parse_model(PIPE), refine=2).mesh
    assert (refined.n, refined.m) == (45 * 16, 8 * 8 * 8)


def test_model_file_revolve_of_a_composite_section():
    """Each part of a composite section turns and closes on its own; they stitch."""
    text = """\
[[subarea]]
shape = "revolve"
name = "hollow_ring"
angle = 360
divisions = 24

[subarea.section]
shape = "rectangle_with_hole"
origin = [1.0, 0.0]
size = [2.0, 2.0]
hole_radii = 0.5
divisions = [4, 4, 2]
"""
    result = build_model(parse_model(text))
    assert [s.stitched for s in result.report.steps] == [0, 72, 72, 144]
    assert result.mesh.n == 24 * 48 and result.conformity.ok and not result.warnings
    assert_no_duplicate_nodes(result.mesh)


def test_model_file_flanged_pipe_of_two_full_turns():
    """docs/model.md: the wall and the flange as two revolve subareas, stitched."""
    turn = "shape = \"revolve\"\nangle = 360\ndivisions = 24\n"
    text = f"""\
[[subarea]]
{turn}name = "wall"
section = {{ shape = "quadrilateral", divisions = [2, 10], vertices = [[1.0, 0.0], \
[1.25, 0.0], [1.25, 2.0], [1.0, 2.0]] }}

[[subarea]]
{turn}name = "flange"
section = {{ shape = "quadrilateral", divisions = [3, 2], vertices = [[1.25, 0.0], \
[2.0, 0.0], [2.0, 0.4], [1.25, 0.4]] }}
"""
    result = build_model(parse_model(text))  # the backslashes join the lines
    assert [s.stitched for s in result.report.steps] == [0, 24 * 3]
    assert result.mesh.n == 24 * 42 and result.conformity.ok and not result.warnings


def test_model_file_section_of_a_revolve_must_be_2d(tmp_path):
    text = PIPE.replace('shape = "quadrilateral"', 'shape = "box"')
    with pytest.raises(Exception, match=r"the section of a revolve must be a 2D shape"):
        parse_model(text)


@pytest.mark.parametrize(("change", "match"), [
    (("vertices = [[\"r\"", "vertices = [[0.0"), "touches the axis of revolution"),
    (("angle = \"turn\"", "angle = 400"), "subarea[1].angle: expected degrees in (0, 360]"),
    (("axis = \"y\"", "axis = \"z\""), "subarea[1].axis:"),
    (("divisions = \"2 * 4\"", "divisions = 2"), "subarea[1].divisions: expected layers"),
    (("center = [0.0, \"-r\"]", "center = [1.1, 0.0]"), "crosses the axis"),
])
def test_bad_revolve_through_the_cli_exits_2_with_one_line(tmp_path, change, match):
    model = tmp_path / "pipe.toml"
    model.write_text(PIPE.replace(*change), encoding="utf-8")
    assert PIPE.replace(*change) != PIPE
    out = tmp_path / "pipe.vtu"
    status, _, stderr = run_main("build", model, "-o", out, "--quiet")
    assert_clean_error(status, stderr, match=match)
    assert not out.exists() and hidden_files(tmp_path) == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["pipe.toml"]


# -- the example: Lamé's thick cylinder -------------------------------------------------------
CYLINDER = Path(__file__).parents[1] / "examples" / "thick_cylinder.toml"


def lame_radial_displacement(r, a=50.0, b=100.0, p=100.0, E=210e3, nu=0.3):
    """Lamé's radial displacement of a thick cylinder under internal pressure, plane strain."""
    return (1 + nu) * p * a**2 / (E * (b**2 - a**2)) * ((1 - 2 * nu) * r + b**2 / r)


def test_thick_cylinder_example_matches_lame_at_every_node():
    from stitchmesh.fem.modelfile import solve_model

    build, solution = solve_model(CYLINDER)
    mesh = build.mesh
    x = mesh.points
    r = radius(x)
    u = solution.displacement
    radial = (u[:, 0] * x[:, 0] + u[:, 2] * x[:, 2]) / r
    hoop = (u[:, 0] * x[:, 2] - u[:, 2] * x[:, 0]) / r
    exact = lame_radial_displacement(r)
    assert np.abs(radial - exact).max() < 1e-4 * exact.max()
    assert np.abs(hoop).max() < 1e-6 * exact.max() and np.abs(u[:, 1]).max() < 1e-12


def test_thick_cylinder_example_solves_through_the_cli(tmp_path):
    import json

    out = tmp_path / "cylinder.vtu"
    status, stdout, stderr = run_main("solve", CYLINDER, "-o", out, "--json", "--quiet")
    assert status == 0, stderr
    report = json.loads(stdout)
    assert (report["n"], report["m"]) == (1221, 192)
    assert abs(report["max_displacement"] / lame_radial_displacement(50.0) - 1) < 1e-5
    # von Mises at the bore, plane strain: sigma_r = -p, sigma_t = 5/3 p, sigma_z = nu (sum)
    sr, st_, sz = -100.0, 500.0 / 3.0, 0.3 * (500.0 / 3.0 - 100.0)
    exact = np.sqrt(0.5 * ((sr - st_) ** 2 + (st_ - sz) ** 2 + (sz - sr) ** 2))
    assert abs(report["max_von_mises"] / exact - 1) < 0.01
    assert out.is_file()


CCX_LAME = """*INCLUDE, INPUT=mesh.inp
*MATERIAL, NAME=STEEL
*ELASTIC
210000.0, 0.3
*SOLID SECTION, ELSET=EALL, MATERIAL=STEEL
*STEP
*STATIC
*BOUNDARY
start, 3, 3
end, 1, 1
bottom, 2, 2
top, 2, 2
*DLOAD
bore, P, 100.0
*NODE PRINT, NSET=NALL
U
*END STEP
"""


@pytest.mark.skipif(shutil.which("ccx") is None, reason="CalculiX (ccx) is not installed "
                    "(Debian: apt-get install calculix-ccx)")
def test_ccx_solves_the_revolved_cylinder_as_lame_does(tmp_path):
    """CalculiX reads the revolved hexahedron20 mesh, its node sets and the bore's *SURFACE."""
    import subprocess

    import stitchmesh

    mesh = build_model(load_model(CYLINDER)).mesh
    stitchmesh.write(mesh, tmp_path / "mesh.inp")
    assert "*SURFACE, NAME=bore" in (tmp_path / "mesh.inp").read_text()
    (tmp_path / "lame.inp").write_text(CCX_LAME)
    done = subprocess.run([shutil.which("ccx"), "-i", "lame"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0 and "*ERROR" not in done.stdout, done.stdout[-3000:]
    rows = [line.split() for line in (tmp_path / "lame.dat").read_text().splitlines()]
    u = np.array([[float(v) for v in row[1:]] for row in rows if len(row) == 4
                  and row[0].isdigit()])
    assert u.shape == (mesh.n, 3)
    x = mesh.points
    radial = (u[:, 0] * x[:, 0] + u[:, 2] * x[:, 2]) / radius(x)
    exact = lame_radial_displacement(radius(x))
    assert np.abs(radial - exact).max() < 1e-4 * exact.max()


def test_the_revolve_benchmark_runs_on_a_small_section():
    import json
    import subprocess
    import sys

    script = Path(__file__).parents[1] / "benchmarks" / "revolve.py"
    done = subprocess.run([sys.executable, str(script), "--divisions", "4", "--layers", "8",
                           "--repeat", "1", "--json"], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    assert (data["expected_n"], data["expected_m"]) == (25 * 8, 16 * 8)
    for row in data["rows"]:  # Gmsh, when installed, makes the same closed mesh
        assert row["seconds"] is None or row["same_counts"], row


def test_the_same_nodes_as_gmsh_revolving_about_its_y_axis():
    """The documented convention: Gmsh's Extrude {{0, 1, 0}, {0, 0, 0}, Pi/2} of the same
    transfinite section puts its nodes where revolve(section, 90, 5) puts ours."""
    gmsh = pytest.importorskip("gmsh")
    gmsh.initialize(["-noenv"])
    gmsh.option.setNumber("General.Terminal", 0)
    try:
        geo = gmsh.model.geo
        corners = [geo.addPoint(x, y, 0.0) for x, y in ((1, 0), (2, 0), (2, 1), (1, 1))]
        sides = [geo.addLine(corners[k], corners[(k + 1) % 4]) for k in range(4)]
        surface = geo.addPlaneSurface([geo.addCurveLoop(sides)])
        for side in sides:
            geo.mesh.setTransfiniteCurve(side, 4)
        geo.mesh.setTransfiniteSurface(surface)
        geo.mesh.setRecombine(2, surface)
        geo.revolve([(2, surface)], 0, 0, 0, 0, 1, 0, np.pi / 2, [5], [], recombine=True)
        geo.synchronize()
        gmsh.model.mesh.generate(3)
        tags, nodes = gmsh.model.mesh.getElementsByType(5)[:2]
        all_tags, xyz, _ = gmsh.model.mesh.getNodes()
        theirs = xyz.reshape(-1, 3)[np.isin(all_tags, np.unique(nodes))]
    finally:
        gmsh.finalize()
    ours = revolve(quadrilateral([[1, 0], [2, 0], [2, 1], [1, 1]], (3, 3)), 90.0, 5)
    assert len(tags) == ours.m and len(theirs) == ours.n
    distance, _ = cKDTree(ours.points).query(theirs)
    assert distance.max() < 1e-10
