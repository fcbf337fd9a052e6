"""Tests of the general blocks: stitchmesh.shapes.blocks (quadrilateral and hexahedron
with curved edges)."""

from __future__ import annotations

import numpy as np
import pytest
from cli_promise import assert_clean_error, run_main
from hypothesis import given, settings
from hypothesis import strategies as st

import stitchmesh
from stitchmesh import Mesh, ParameterError, ParameterTypeError, compose, stitch
from stitchmesh.conformity import check_conformity
from stitchmesh.model import build_model, load_model, parse_model
from stitchmesh.quality import scaled_jacobians
from stitchmesh.shapes import box, hexahedron, quadrilateral, quarter_annulus
from stitchmesh.shapes.blocks import curve_points

PROPERTY = settings(max_examples=40, deadline=None)
C45 = np.cos(np.pi / 4)
TOLERANCE = 1e-12

UNIT_BOX = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0],
                     [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], dtype=float)


def ring(r=1.0, big=2.0, divisions=(3, 8), **kwargs) -> Mesh:
    """A quarter of a thick ring as a quadrilateral with two arcs."""
    return quadrilateral([[r, 0], [big, 0], [0, big], [0, r]], divisions,
                         edges={"1-2": {"arc": [big * C45, big * C45]},
                                "0-3": {"arc": [r * C45, r * C45]}}, **kwargs)


def bend(r=1.0, big=1.5, t=0.5, divisions=(2, 6, 2), **kwargs) -> Mesh:
    """A 90-degree bend of a square bar as a hexahedron with four arcs."""
    vertices = [[r, 0, 0], [big, 0, 0], [0, big, 0], [0, r, 0],
                [r, 0, t], [big, 0, t], [0, big, t], [0, r, t]]
    edges = {"1-2": {"arc": [big * C45, big * C45, 0]}, "0-3": {"arc": [r * C45, r * C45, 0]},
             "5-6": {"arc": [big * C45, big * C45, t]}, "4-7": {"arc": [r * C45, r * C45, t]}}
    return hexahedron(vertices, divisions, edges=edges, **kwargs)


def radius(points) -> np.ndarray:
    return np.hypot(points[:, 0], points[:, 1])


def assert_same_mesh(a: Mesh, b: Mesh, atol=TOLERANCE):
    assert a.cell_type == b.cell_type
    np.testing.assert_allclose(a.points, b.points, rtol=0, atol=atol)
    np.testing.assert_array_equal(a.cells, b.cells)
    assert set(a.node_sets) == set(b.node_sets)
    for key in a.node_sets:
        np.testing.assert_array_equal(a.node_sets[key], b.node_sets[key])
    assert set(a.facet_sets) == set(b.facet_sets)
    for key in a.facet_sets:
        np.testing.assert_array_equal(a.facet_sets[key], b.facet_sets[key])


def assert_positive(mesh: Mesh):
    assert (scaled_jacobians(mesh.points, mesh.cells, mesh.cell_type) > 0).all()


# -- straight blocks are the blocks that existed ------------------------------------------
@pytest.mark.parametrize(("order", "serendipity"), [(1, False), (2, False), (2, True)])
def test_hexahedron_with_the_corners_of_a_box_is_that_box(order, serendipity):
    size = np.array([2.0, 1.0, 0.5])
    vertices = UNIT_BOX * size + (1.0, -1.0, 2.0)
    kwargs = dict(grading=(1.2, 1.0, 0.8), order=order, serendipity=serendipity)
    block = hexahedron(vertices, (4, 2, 3), **kwargs)
    expected = box(size, (4, 2, 3), origin=(1.0, -1.0, 2.0), **kwargs)
    assert_same_mesh(block, expected.with_name("hexahedron"))
    assert block.name == "hexahedron" and set(block.cell_sets) == {"hexahedron"}


def test_straight_polyline_edges_change_nothing():
    vertices = [[0.0, 0.0], [3.0, 0.0], [2.5, 1.5], [0.0, 1.0]]
    plain = quadrilateral(vertices, (6, 3))
    lined = quadrilateral(vertices, (6, 3), edges={"0-1": {"polyline": [[1.0, 0.0], [2.9, 0.0]]},
                                                 "1-2": {"spline": [[2.75, 0.75]]}})
    assert_same_mesh(lined, plain)
    assert quadrilateral(vertices, (6, 3), edges={}).points.tobytes() == plain.points.tobytes()


def test_trilinear_block_is_not_box_shaped():
    vertices = UNIT_BOX.copy()
    vertices[6] = (1.5, 1.4, 1.3)  # a skewed, still convex block
    block = hexahedron(vertices, (3, 3, 3))
    assert_positive(block)
    corners = block.points[[0, 3, 15, 12, 48, 51, 63, 60]]
    np.testing.assert_allclose(corners, vertices[[0, 1, 2, 3, 4, 5, 6, 7]], atol=TOLERANCE)


# -- arcs ---------------------------------------------------------------------------------
@pytest.mark.parametrize(("order", "serendipity"), [(1, False), (2, False), (2, True)])
def test_quadrilateral_of_two_arcs_is_the_quarter_annulus(order, serendipity):
    kwargs = dict(order=order, serendipity=serendipity)
    block = ring(1.0, 2.0, (3, 8), **kwargs)
    annulus = quarter_annulus((1.0, 1.0), (2.0, 2.0), (8, 3), **kwargs)
    np.testing.assert_allclose(block.points, annulus.points, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(block.cells, annulus.cells)
    np.testing.assert_allclose(radius(block.points[block.node_sets["right"]]), 2.0,
                               atol=TOLERANCE)
    np.testing.assert_allclose(radius(block.points[block.node_sets["left"]]), 1.0,
                               atol=TOLERANCE)


def test_mid_nodes_lie_on_the_arc():
    block = ring(order=2, serendipity=True)
    outer = block.points[block.node_sets["right"]]
    assert len(outer) == 2 * 8 + 1
    np.testing.assert_allclose(radius(outer), 2.0, atol=TOLERANCE)
    angles = np.sort(np.arctan2(outer[:, 1], outer[:, 0]))
    np.testing.assert_allclose(np.diff(angles), np.pi / 2 / 16, atol=1e-12)


@pytest.mark.parametrize("through", [(0.0, -1.0), (0.0, 1.0), (-1.0, 0.0), (0.6, -0.8)])
def test_arcs_of_any_sweep_are_on_their_circle(through):
    start, end = np.array([C45, -C45]), np.array([C45, C45])
    points = np.array([start, through, end])
    nodes = curve_points("arc", points, np.linspace(0.0, 1.0, 33))
    np.testing.assert_allclose(np.linalg.norm(nodes, axis=1), 1.0, atol=TOLERANCE)
    np.testing.assert_array_equal(nodes[[0, -1]], [start, end])
    chords = np.linalg.norm(np.diff(nodes, axis=0), axis=1)
    np.testing.assert_allclose(chords, chords[0], rtol=1e-9)  # uniform in arc length
    # the arc passes through the given point
    assert np.linalg.norm(nodes - through, axis=1).min() < chords[0]


def test_graded_arc_has_its_ratio_in_arc_length():
    block = ring(divisions=(2, 6), grading=(1.0, 1.4))
    outer = block.points[block.node_sets["right"]]
    angles = np.arctan2(outer[:, 1], outer[:, 0])
    steps = np.diff(np.sort(angles))
    np.testing.assert_allclose(steps[1:] / steps[:-1], 1.4, rtol=1e-9)


def test_graded_polyline_has_its_ratio_in_arc_length():
    corner = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]
    edges = {"0-1": {"polyline": [[0.5, -0.5], [1.5, -0.5]]}}
    block = quadrilateral(corner, (8, 2), grading=(0.8, 1.0), edges=edges)
    bottom = block.points[block.node_sets["bottom"]]
    # node k at the fraction spacing(8, 0.8)[k] of the polyline's length from vertex 0
    polyline = np.array([[0.0, 0.0], [0.5, -0.5], [1.5, -0.5], [2.0, 0.0]])
    length = 2 * np.sqrt(0.5) + 1.0
    walked = []
    for s in stitchmesh.spacing(8, 0.8) * length:
        if s <= np.sqrt(0.5):
            walked.append(polyline[0] + s / np.sqrt(0.5) * (polyline[1] - polyline[0]))
        elif s <= np.sqrt(0.5) + 1.0:
            walked.append(polyline[1] + (s - np.sqrt(0.5)) * (polyline[2] - polyline[1]))
        else:
            walked.append(polyline[2] + (s - np.sqrt(0.5) - 1.0) / np.sqrt(0.5)
                          * (polyline[3] - polyline[2]))
    np.testing.assert_allclose(bottom, walked, atol=TOLERANCE)


def test_spline_passes_through_its_points_and_is_spaced_by_arc_length():
    points = np.array([[0.0, 0.0], [1.0, 0.4], [2.0, 0.1], [3.0, 0.5], [4.0, 0.0]])
    nodes = curve_points("spline", points, np.linspace(0.0, 1.0, 401))
    for p in points:
        assert np.linalg.norm(nodes - p, axis=1).min() < 0.02
    chords = np.linalg.norm(np.diff(nodes, axis=0), axis=1)
    assert chords.max() / chords.min() < 1.01
    reverse = curve_points("spline", points[::-1], np.linspace(0.0, 1.0, 401))
    np.testing.assert_allclose(reverse[::-1], nodes, atol=1e-9)


def test_reversed_key_is_the_same_edge():
    vertices = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]
    points = [[1.5, 1.2], [0.8, 1.3], [0.3, 1.1]]  # from vertex 2 to vertex 3
    forward = quadrilateral(vertices, (4, 2), edges={"2-3": {"spline": points}})
    backward = quadrilateral(vertices, (4, 2), edges={"3-2": {"spline": points[::-1]}})
    assert_same_mesh(forward, backward, atol=1e-9)


# -- the hexahedron -----------------------------------------------------------------------
@pytest.mark.parametrize(("order", "serendipity"), [(1, False), (2, False), (2, True)])
def test_bend_nodes_lie_on_its_arcs(order, serendipity):
    block = bend(order=order, serendipity=serendipity)
    r = radius(block.points)
    assert r.min() > 1.0 - TOLERANCE and r.max() < 1.5 + TOLERANCE
    np.testing.assert_allclose(r[block.node_sets["xmax"]], 1.5, atol=TOLERANCE)
    np.testing.assert_allclose(r[block.node_sets["xmin"]], 1.0, atol=TOLERANCE)
    assert_positive(block)
    assert set(block.node_sets) == set(block.facet_sets) == {"xmin", "xmax", "ymin", "ymax",
                                                             "zmin", "zmax"}
    if not serendipity:
        assert block.n == (order * 2 + 1) * (order * 6 + 1) * (order * 2 + 1)


def test_hexahedron_face_is_the_coons_patch_of_its_edges():
    """A hexahedron with curved edges and the quadrilateral of one face agree on it."""
    edges = {"0-1": {"arc": [0.5, -0.2, 0.0]}, "1-2": {"spline": [[1.1, 0.5, 0.0]]},
             "3-2": {"polyline": [[0.5, 1.1, 0.0]]}}
    block = hexahedron(UNIT_BOX, (4, 3, 2), edges=edges)
    face = quadrilateral(UNIT_BOX[:4, :2], (4, 3),
                         edges={k: {kind: np.asarray(p)[..., :2].tolist()
                                    for kind, p in v.items()} for k, v in edges.items()})
    bottom = block.points[block.node_sets["zmin"]]
    np.testing.assert_allclose(bottom[:, :2], face.points, atol=TOLERANCE)
    np.testing.assert_allclose(bottom[:, 2], 0.0, atol=TOLERANCE)


def test_hexahedron_edges_follow_each_direction():
    edges = {"0-4": {"arc": [-0.2, 0.0, 0.5]}, "2-6": {"arc": [1.2, 1.0, 0.5]}}
    block = hexahedron(UNIT_BOX, (2, 2, 8), edges=edges)
    assert_positive(block)
    k_edge = block.points[np.arange(9) * 9]  # nodes (0, 0, k)
    # the circle through (0, 0, 0), (-0.2, 0, 0.5), (0, 0, 1) has its centre at
    # (x0, 0, 0.5) with x0^2 + 0.25 = (x0 + 0.2)^2
    centre = np.array([0.21 / 0.4, 0.0, 0.5])
    distances = np.linalg.norm(k_edge - centre, axis=1)
    np.testing.assert_allclose(distances, distances[0], atol=TOLERANCE)


# -- stitching a curved block --------------------------------------------------------------
def test_two_quadrilaterals_sharing_an_arc_conform():
    """The arc given by each block from its own vertices (reversed) stitches node to node."""
    arc = [1.0, 0.3]
    lower = quadrilateral([[0, -1], [2, -1], [2, 0], [0, 0]], (6, 3),
                          edges={"3-2": {"arc": arc}}, name="lower")
    upper = quadrilateral([[0, 0], [2, 0], [2, 1], [0, 1]], (6, 2),
                          edges={"1-0": {"arc": arc}}, name="upper")
    mesh, report = compose([lower, upper])
    assert [step.stitched for step in report.steps] == [0, 7]
    assert mesh.n == lower.n + upper.n - 7 and mesh.m == lower.m + upper.m
    assert check_conformity(mesh).ok


def test_ring_block_stitches_to_a_quarter_annulus():
    block = ring(1.0, 2.0, (3, 8))
    outside = quarter_annulus((2.0, 2.0), (3.0, 3.0), (8, 2))
    joined = stitch(block, outside)
    assert joined.n == block.n + outside.n - 9
    assert check_conformity(joined).ok


def test_bend_composes_with_two_boxes():
    arm_x = box(origin=(1.0, -2.0, 0.0), size=(0.5, 2.0, 0.5), divisions=(2, 8, 2), order=2,
                name="arm_x")
    arm_y = box(origin=(-2.0, 1.0, 0.0), size=(2.0, 0.5, 0.5), divisions=(8, 2, 2), order=2,
                name="arm_y")
    block = bend(order=2, name="bend")
    mesh, report = compose([arm_x, block, arm_y])
    face = (2 * 2 + 1) ** 2
    assert [s.stitched for s in report.steps] == [0, face, face]
    assert mesh.m == 32 + 24 + 32
    assert check_conformity(mesh).ok
    assert_positive(mesh)


# -- bad input ------------------------------------------------------------------------------
SQUARE = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]


@pytest.mark.parametrize(("edges", "words"), [
    ({"0-2": {"arc": [1.0, 0.5]}}, "not an edge of the block"),
    ({"0-1": {"arc": [1.0, -0.5]}, "1-0": {"arc": [1.0, -0.5]}}, "given twice"),
    ({"0-1": {"arc": [1.0, 0.0]}}, "on the straight line"),
    ({"0-1": {"arc": [1.0, -0.5, 0.0]}}, "a point of 2 numbers"),
    ({"0-1": {"circle": [1.0, -0.5]}}, "expected one curve"),
    ({"0-1": {"arc": [1.0, -0.5], "spline": [[1.0, -0.5]]}}, "expected one curve"),
    ({"0-1": {"polyline": []}}, "at least one"),
    ({"0-1": {"polyline": [[1.0, -0.1], [1.0, -0.1]]}}, "coincide"),
    ({"0-1": {"spline": [[0.0, 0.0]]}}, "coincide"),
    ({"0-1": {"arc": [1.0, float("nan")]}}, "expected a point"),
    ({"0-1": {"arc": [1.0, 1.5]}}, "cross each other"),
    ({"0-1": {"polyline": [[1.5, 0.5], [0.5, 0.5], [1.0, -1.0]]}}, "crosses itself"),
])
def test_bad_edges_are_refused_naming_edges(edges, words):
    with pytest.raises(ParameterError, match=words) as caught:
        quadrilateral(SQUARE, (4, 2), edges=edges)
    assert caught.value.field == "edges"


@pytest.mark.parametrize("edges", [[("0-1", {"arc": [1, 1]})], {(0, 1): {"arc": [1, 1]}},
                                   {"a-b": {"arc": [1, 1]}}])
def test_edges_of_the_wrong_type_are_type_errors(edges):
    with pytest.raises(ParameterTypeError) as caught:
        quadrilateral(SQUARE, (4, 2), edges=edges)
    assert caught.value.field == "edges"


def test_a_fold_inside_the_block_names_edges():
    """Sides that bound one region but leave a cell inverted: the Jacobian check, as a
    ParameterError naming edges instead of a MeshError about cells."""
    edges = {"0-1": {"arc": [1.0, 0.95]}}  # the bottom bulges up to just below the top
    with pytest.raises(ParameterError, match="folds over: 2 inverted quad") as caught:
        quadrilateral(SQUARE, (4, 1), edges=edges)
    assert caught.value.field == "edges"


def test_clockwise_and_concave_quadrilaterals_name_vertices():
    for vertices in (SQUARE[::-1], [[0, 0], [2, 0], [0.5, 0.5], [0, 2]]):
        with pytest.raises(ParameterError) as caught:
            quadrilateral(vertices, (2, 2))
        assert caught.value.field == "vertices"
    with pytest.raises(ParameterError) as caught:  # clockwise, with a curved side
        quadrilateral(SQUARE[::-1], (2, 2), edges={"0-1": {"arc": [1.0, 1.2]}})
    assert caught.value.field == "vertices"


def test_curved_sides_may_make_a_nonconvex_block():
    """A concave side is not a concave corner: the corners' polygon is convex or not, the
    block is refused only if a cell folds."""
    block = quadrilateral(SQUARE, (8, 4), edges={"3-2": {"arc": [1.0, 0.7]}})
    assert_positive(block)
    assert block.points[:, 1].max() <= 1.0 + TOLERANCE


@pytest.mark.parametrize("order", [[1, 0, 3, 2, 5, 4, 7, 6], [4, 5, 6, 7, 0, 1, 2, 3],
                                   [0, 3, 2, 1, 4, 7, 6, 5]])
def test_hexahedron_vertices_out_of_order_are_refused(order):
    with pytest.raises(ParameterError, match="blockMesh's order") as caught:
        hexahedron(UNIT_BOX[order], (2, 2, 2))
    assert caught.value.field == "vertices"


def test_hexahedron_folded_by_an_edge_names_edges():
    edges = {"0-1": {"arc": [0.5, 1.8, 0.0]}}  # the bottom front edge bulges past the back
    with pytest.raises(ParameterError) as caught:
        hexahedron(UNIT_BOX, (2, 2, 2), edges=edges)
    assert caught.value.field == "edges"


def test_hexahedron_checks_its_other_parameters():
    for kwargs, field in (({"divisions": (2, 2)}, "divisions"),
                          ({"grading": (1, 1)}, "grading"),
                          ({"order": 3}, "order"),
                          ({"vertices": UNIT_BOX[:, :2]}, "vertices"),
                          ({"edges": {"0-1": {"arc": [0.5, 0.5]}}}, "edges")):
        arguments = {"vertices": UNIT_BOX, "divisions": (2, 2, 2), **kwargs}
        with pytest.raises(ParameterError) as caught:
            hexahedron(**arguments)
        assert caught.value.field == field


# -- model files ------------------------------------------------------------------------------
RING_MODEL = """\
[parameters]
r = 1.0
R = 2.0

[[subarea]]
shape = "quadrilateral"
name = "ring"
vertices = [["r", 0], ["R", 0], [0, "R"], [0, "r"]]
divisions = [3, 8]
edges.1-2.arc = ["R * cos(pi / 4)", "R * sin(pi / 4)"]
edges.0-3.arc = ["r / sqrt(2)", "r / sqrt(2)"]
"""


def test_model_expressions_and_set_reach_the_edges(tmp_path):
    path = tmp_path / "ring.toml"
    path.write_text(RING_MODEL, encoding="utf-8")
    mesh = build_model(load_model(path, parameters={"R": "3 * r"}), renumber=False).mesh
    outer = mesh.points[mesh.node_sets["right"]]
    np.testing.assert_allclose(radius(outer), 3.0, atol=TOLERANCE)
    status, _, err = run_main("build", path, "-o", tmp_path / "ring.vtu", "--set", "R=4")
    assert status == 0, err
    assert stitchmesh.read(tmp_path / "ring.vtu").points[:, 0].max() == pytest.approx(4.0)


def test_refined_curved_beam_keeps_its_arcs_and_conforms():
    """[model] refine multiplies the divisions and leaves the edges: the refined bend's
    nodes are still on its arcs, and the refined parts still conform."""
    from pathlib import Path

    example = Path(__file__).parents[1] / "examples" / "curved_beam.toml"
    coarse = build_model(load_model(example), renumber=False)
    fine = build_model(load_model(example), renumber=False, refine=2)
    assert fine.mesh.m == 8 * coarse.mesh.m and fine.conformity.ok
    bend = fine.mesh.cell_sets["bend"]
    nodes = np.unique(fine.mesh.cells[bend])
    r = radius(fine.mesh.points[nodes])
    assert r.min() > 1.0 - TOLERANCE and r.max() < 1.5 + TOLERANCE
    np.testing.assert_allclose(radius(fine.mesh.points[fine.mesh.node_sets["outer"]]), 1.5,
                               atol=TOLERANCE)


def test_model_hexahedron_builds():
    text = """\
[[subarea]]
shape = "hexahedron"
vertices = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]]
divisions = [2, 3, 4]
grading = [1.0, 1.2, 0.9]
edges.0-4.spline = [[-0.1, 0, 0.5]]
order = 2
"""
    result = build_model(parse_model(text))
    assert result.mesh.cell_type == "hexahedron27"
    assert result.mesh.m == 24


@pytest.mark.parametrize(("edges", "words"), [
    ('{ 0-2 = { arc = [1.0, 0.5] } }', "subarea[1].edges: '0-2' is not an edge"),
    ('{ 0-1 = { arc = [1.0, "h"] } }', "subarea[1].edges: unknown name 'h'"),
    ('{ 0-1 = { arc = [1.0, 1.5] } }', "subarea[1].edges: the sides bottom (0-1) and "),
    ('{ 0-1 = { arc = 2 } }', "subarea[1].edges: expected a table of edges"),
    ('[1, 2]', "subarea[1].edges: expected a table of edges"),
])
def test_bad_edges_in_a_model_exit_2_with_one_line(tmp_path, edges, words):
    path = tmp_path / "bad.toml"
    path.write_text(f"""\
[[subarea]]
shape = "quadrilateral"
vertices = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]
divisions = [4, 2]
edges = {edges}
""", encoding="utf-8")
    status, _, err = run_main("build", path, "-o", tmp_path / "bad.vtu")
    line = assert_clean_error(status, err, match=words)
    assert f"{path}:5: subarea[1].edges: " in line
    assert not (tmp_path / "bad.vtu").exists()


# -- properties -------------------------------------------------------------------------------
@st.composite
def convex_quadrilaterals(draw):
    """Four corners on an ellipse of axes ratio at most 2, at increasing angles, each gap
    at least 50 degrees (no sliver corners: a 7-degree sliver cell beside the shared side
    of two parts trips stitching's touching test)."""
    weights = np.array(draw(st.lists(st.floats(0.1, 1.0), min_size=4, max_size=4)))
    least = np.radians(50.0)
    gaps = least + (2 * np.pi - 4 * least) * weights / weights.sum()
    angles = draw(st.floats(0.0, 2 * np.pi)) + np.concatenate([[0.0], np.cumsum(gaps[:3])])
    a, b = draw(st.floats(1.0, 2.0)), draw(st.floats(1.0, 2.0))
    return np.stack([a * np.cos(angles), b * np.sin(angles)], axis=1)


@PROPERTY
@given(convex_quadrilaterals(), st.lists(st.floats(-0.12, 0.12), min_size=4, max_size=4),
       st.integers(1, 6), st.integers(1, 6), st.sampled_from([1, 2]))
def test_random_curved_block_is_valid_or_refused_naming_edges(vertices, sags, nx, ny, order):
    """Each side an arc whose sagitta is a fraction of its chord: the block has positive
    Jacobians and Theorem 1's counts, or it is refused naming edges, never a MeshError."""
    straight = quadrilateral(vertices, (nx, ny), order=order)
    assert_positive(straight)
    edges = {}
    for (a, b), sag in zip(((0, 1), (1, 2), (2, 3), (3, 0)), sags, strict=True):
        if abs(sag) < 0.01:
            continue
        chord = vertices[b] - vertices[a]
        normal = np.array([chord[1], -chord[0]])  # outward for a counter-clockwise block
        edges[f"{a}-{b}"] = {"arc": (0.5 * (vertices[a] + vertices[b]) + sag * normal).tolist()}
    try:
        block = quadrilateral(vertices, (nx, ny), edges=edges, order=order)
    except ParameterError as error:
        assert error.field == "edges"
        return
    assert_positive(block)
    assert block.m == nx * ny and block.n == (order * nx + 1) * (order * ny + 1)
    # stitched to its mirror image across the left side: n = n1 + n2 - q (Theorem 1)
    if "3-0" not in edges:
        a, b = vertices[3], vertices[0]
        direction = (b - a) / np.linalg.norm(b - a)
        mirrored = block.mirrored(np.array([-direction[1], direction[0]]), point=a)
        joined = stitch(block, mirrored.with_name("mirror"))
        assert joined.m == 2 * block.m
        assert joined.n == 2 * block.n - (order * ny + 1)


@PROPERTY
@given(st.lists(st.floats(-0.2, 0.2), min_size=24, max_size=24), st.integers(1, 3),
       st.sampled_from([1, 2]))
def test_random_perturbed_hexahedron_is_valid(shifts, n, order):
    vertices = UNIT_BOX + np.reshape(shifts, (8, 3))
    block = hexahedron(vertices, (n, n + 1, 2), order=order)
    assert_positive(block)
    assert block.m == n * (n + 1) * 2
    assert block.n == (order * n + 1) * (order * (n + 1) + 1) * (order * 2 + 1)
    np.testing.assert_allclose(block.points.min(axis=0), vertices.min(axis=0), atol=1e-12)


# -- blocks whose straight corners fold, blocks that wind onto themselves ---------------------
def ring_segment(degrees, order=1):
    """A ring of radii 1 and 1.5 from 0 to `degrees` about z, 0.4 thick, as one hexahedron:
    the edges along the ring polylines of 40 points (any angle, even beyond a turn)."""
    turn = np.radians(degrees)
    angles = np.linspace(0.0, turn, 42)[1:-1]

    def at(r, angle, z):
        return [r * np.cos(angle), r * np.sin(angle), z]

    def along(r, z):
        return {"polyline": [at(r, a, z) for a in angles]}

    vertices = [at(1.5, 0, 0), at(1.5, turn, 0), at(1.0, turn, 0), at(1.0, 0, 0),
                at(1.5, 0, 0.4), at(1.5, turn, 0.4), at(1.0, turn, 0.4), at(1.0, 0, 0.4)]
    edges = {"0-1": along(1.5, 0), "3-2": along(1.0, 0), "4-5": along(1.5, 0.4),
             "7-6": along(1.0, 0.4)}
    return hexahedron(vertices, (40, 2, 2), edges=edges, order=order)


def test_a_ring_of_340_degrees_is_one_block():
    """Its corners alone make an inverted block; its curved edges make a valid one."""
    block = ring_segment(340.0)
    assert_positive(block)
    outer = radius(block.points[block.node_sets["ymin"]])  # on the polyline's chords
    assert (outer <= 1.5 + TOLERANCE).all() and (outer > 1.5 * np.cos(np.pi / 41)).all()
    s, c = np.sin(np.radians(340.0)), np.cos(np.radians(340.0))
    h, hc = np.sin(np.radians(170.0)), np.cos(np.radians(170.0))
    flat = quadrilateral([[1.0, 0.0], [1.5, 0.0], [1.5 * c, 1.5 * s], [c, s]], (2, 16),
                         edges={"1-2": {"arc": [1.5 * hc, 1.5 * h]}, "0-3": {"arc": [hc, h]}})
    assert_positive(flat)
    np.testing.assert_allclose(radius(flat.points[flat.node_sets["right"]]), 1.5,
                               atol=TOLERANCE)


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("degrees", [370.0, 450.0])
def test_a_block_that_winds_onto_itself_is_refused_naming_edges(degrees, order):
    """Every cell positively oriented, but beyond a full turn the block covers its start
    again: the overlap check, not the Jacobians, finds it (or, first, the check of its
    polyline edges as curves, which come back onto themselves)."""
    with pytest.raises(ParameterError, match="overlaps itself|comes back onto itself") as caught:
        ring_segment(degrees, order)
    assert caught.value.field == "edges"


def test_vertices_out_of_order_with_curved_edges_still_name_vertices():
    with pytest.raises(ParameterError, match="blockMesh's order") as caught:
        hexahedron(UNIT_BOX[[1, 0, 3, 2, 5, 4, 7, 6]], (2, 2, 2),
                   edges={"0-1": {"arc": [0.5, -0.2, 0.0]}})
    assert caught.value.field == "vertices"


def test_blocks_benchmark_runs_on_small_sizes():
    import json
    import subprocess
    import sys
    from pathlib import Path

    script = Path(__file__).parents[1] / "benchmarks" / "blocks.py"
    done = subprocess.run([sys.executable, str(script), "--size", "4", "--size2d", "6",
                           "--repeat", "1", "--json"], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    rows = json.loads(done.stdout)["rows"]
    assert [r["m"] for r in rows] == [64, 64, 64, 36, 36, 36, 64]
    assert all(r["seconds"] > 0 and r["ratio_to_peer"] > 0 for r in rows)


# -- curves checked as curves, whatever the divisions --------------------------------------
_LOOP_2D = [[0.7, 0.4], [0.5, 0.7], [0.3, 0.4], [0.6, 0.1]]  # circles back over its start


@given(divisions=st.tuples(st.integers(1, 16), st.integers(1, 16)),
       kind=st.sampled_from(["spline", "polyline"]), shift=st.floats(0.0, 0.2))
@settings(max_examples=30, deadline=None)
def test_a_curve_that_crosses_itself_is_refused_at_any_division_count(divisions, kind, shift):
    points = [[x + shift, y] for x, y in _LOOP_2D]
    with pytest.raises(ParameterError, match=f"edge 0-1: {kind}: the curve crosses itself"):
        quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], divisions, edges={"0-1": {kind: points}})


@given(divisions=st.tuples(st.integers(1, 8), st.integers(1, 8), st.integers(1, 8)),
       lift=st.floats(0.0, 0.3))
@settings(max_examples=20, deadline=None)
def test_a_spline_edge_that_loops_in_space_is_refused_at_any_division_count(divisions, lift):
    loop = [[x, y + lift, 0.0] for x, y in _LOOP_2D]
    with pytest.raises(ParameterError, match="edge 0-1: spline: the curve comes back"):
        hexahedron(UNIT_BOX, divisions, edges={"0-1": {"spline": loop}})


def test_a_gentle_spline_still_builds_at_two_divisions():
    mesh = quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (2, 2),
                         edges={"0-1": {"spline": [[0.5, -0.2]]}})
    assert mesh.m == 4
