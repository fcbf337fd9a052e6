"""Tests of stitchmesh.topology: incidence, adjacency and the shape's hierarchy."""

import itertools
import time

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import stitchmesh
from stitchmesh import Mesh, shapes, topology
from stitchmesh.cells import cell_type_info, find_boundary_facets
from stitchmesh.stitch import stitch
from stitchmesh.tolerances import FEATURE_ANGLE_DEGREES


# -- meshes ----------------------------------------------------------------------------
def rectangle(nx=4, ny=3):
    return stitchmesh.quadrilateral([[0, 0], [2, 0], [2, 1], [0, 1]], (nx, ny))


def l_plate(k=3):
    """An L of three unit squares stitched: (0..2)x(0..1) and (0..1)x(1..2)."""
    a = stitchmesh.quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (k, k), name="a")
    b = a.translated([1, 0]).with_name("b")
    c = a.translated([0, 1]).with_name("c")
    return stitch(stitch(a, b), c)


def l_prism(k=2):
    a = stitchmesh.box(divisions=(k, k, k))
    return stitch(stitch(a, a.translated([1, 0, 0])),
                                a.translated([0, 1, 0]))


def ring(nc=4):
    """A full annulus of four stitched quarter annuli (no vertices at all)."""
    quarter = shapes.quarter_annulus((1, 1), (2, 2), (nc, 2), origin=(0, 0))
    mesh = quarter
    for k in (1, 2, 3):
        mesh = stitch(mesh, quarter.rotated(90 * k))
    return mesh


def hand_l_plate():
    """The same L as l_plate(1), built by hand from a 3x3 node grid minus one cell."""
    points = np.array([[x, y] for y in range(3) for x in range(3)], dtype=float)
    cells = [[0, 1, 4, 3], [1, 2, 5, 4], [3, 4, 7, 6]]
    used = np.unique(cells)
    remap = np.full(9, -1)
    remap[used] = np.arange(len(used))
    return Mesh(points[used], remap[np.array(cells)], "quad")


def brute_adjacency(mesh):
    pairs = set()
    for cell in mesh.cells.tolist():
        for a, b in itertools.permutations(cell, 2):
            if a != b:
                pairs.add((a, b))
    return pairs


# -- incidence and adjacency -----------------------------------------------------------
def test_incidence_rows_list_the_cells_of_each_node():
    mesh = rectangle()
    incidence = topology.node_cell_incidence(mesh)
    assert isinstance(incidence, sp.csr_matrix)
    assert incidence.shape == (mesh.n, mesh.m)
    dense = incidence.toarray()
    expected = np.zeros((mesh.n, mesh.m), dtype=int)
    for e, cell in enumerate(mesh.cells):
        expected[cell, e] = 1
    np.testing.assert_array_equal(dense, expected)
    np.testing.assert_array_equal(np.asarray(incidence.sum(axis=1)).ravel(),
                                  topology.node_occurrences(mesh))


def test_adjacency_interior_degrees_of_quad_and_hex_grids():
    quad = topology.node_adjacency(rectangle(5, 4))
    hexa = topology.node_adjacency(stitchmesh.box(divisions=(3, 4, 5)))
    # Interior nodes of a structured grid: 8 neighbours in 2D, 26 in 3D; corners 3 and 7.
    assert np.bincount(np.diff(quad.indptr)).nonzero()[0].tolist() == [3, 5, 8]
    assert np.diff(quad.indptr).max() == 8
    assert np.diff(hexa.indptr).max() == 26 and np.diff(hexa.indptr).min() == 7
    centre = 1 + 4 * (1 + 5 * 1)  # node (1, 1, 1)
    assert hexa[centre].nnz == 26


@settings(max_examples=20, deadline=None)
@given(st.tuples(st.integers(1, 3), st.integers(1, 3), st.integers(1, 3)),
       st.sampled_from(["box", "quad", "line"]))
def test_adjacency_equals_brute_force_and_is_symmetric(divisions, kind):
    if kind == "box":
        mesh = stitchmesh.box(divisions=divisions)
    elif kind == "quad":
        mesh = rectangle(*divisions[:2])
    else:
        mesh = stitchmesh.polyline([[0, 0], [1, 0], [1, 1]], list(divisions[:2]))
    adjacency = topology.node_adjacency(mesh)
    assert isinstance(adjacency, sp.csr_matrix)
    assert adjacency.shape == (mesh.n, mesh.n)
    assert adjacency.diagonal().sum() == 0
    assert (adjacency != adjacency.T).nnz == 0
    assert set(adjacency.data.tolist()) == {1}
    assert adjacency.has_sorted_indices
    coo = adjacency.tocoo()
    assert set(zip(coo.row.tolist(), coo.col.tolist(), strict=True)) == brute_adjacency(mesh)


def test_symmetric_pattern_of_one_triangle():
    lower = sp.coo_matrix(([1.0, 2.0, 0.0, 5.0], ([1, 2, 3, 3], [0, 1, 2, 3])), shape=(4, 4))
    pattern = topology.symmetric_pattern(lower)
    dense = pattern.toarray()
    expected = np.zeros((4, 4), dtype=int)
    for i, j in [(1, 0), (2, 1), (3, 2)]:  # the stored zero belongs to the pattern
        expected[i, j] = expected[j, i] = 1
    np.testing.assert_array_equal(dense, expected)
    with pytest.raises(ValueError, match="square"):
        topology.symmetric_pattern(sp.eye(3, 4))


# -- vertices --------------------------------------------------------------------------
def test_vertices_are_nodes_of_one_element():
    mesh = rectangle(4, 3)
    np.testing.assert_array_equal(topology.vertices(mesh), [0, 4, 15, 19])
    box = stitchmesh.box(divisions=(2, 3, 4))
    assert len(topology.vertices(box)) == 8
    assert set(map(tuple, box.points[topology.vertices(box)].tolist())) == set(
        itertools.product([0.0, 1.0], repeat=3))
    # The re-entrant corner of an L lies in three elements: not a vertex.
    plate = hand_l_plate()
    assert len(topology.vertices(plate)) == 5
    assert [1.0, 1.0] not in plate.points[topology.vertices(plate)].tolist()


# -- boundary edges --------------------------------------------------------------------
def consecutive_share_a_cell(mesh, chain):
    adjacency = topology.node_adjacency(mesh)
    return bool(np.all(np.asarray(adjacency[chain[:-1], chain[1:]]).ravel() == 1))


def test_rectangle_edges_run_counter_clockwise_between_its_corners():
    mesh = rectangle(4, 3)
    edges = topology.boundary_edges(mesh)
    assert [e.tolist() for e in edges] == [
        [0, 1, 2, 3, 4], [4, 9, 14, 19], [15, 10, 5, 0], [19, 18, 17, 16, 15]]
    for edge in edges:
        assert consecutive_share_a_cell(mesh, edge)


def test_box_has_twelve_straight_edges_and_six_surfaces():
    mesh = stitchmesh.box(divisions=(2, 3, 4), size=(1, 2, 3))
    edges = topology.boundary_edges(mesh)
    assert sorted(len(e) for e in edges) == [3] * 4 + [4] * 4 + [5] * 4
    corners = set(topology.vertices(mesh).tolist())
    for edge in edges:
        assert {int(edge[0]), int(edge[-1])} <= corners
        assert not set(edge[1:-1].tolist()) & corners
        assert consecutive_share_a_cell(mesh, edge)
        p = mesh.points[edge]
        assert np.linalg.matrix_rank(p - p[0], tol=1e-12) == 1  # a straight line
        assert edge[0] < edge[-1]  # open 3D chains start at their smaller end
    surfaces = topology.side_surfaces(mesh)
    assert len(surfaces) == 6
    named = {name: nodes.tolist() for name, nodes in mesh.node_sets.items()}
    assert sorted(s.tolist() for s in surfaces) == sorted(named.values())
    for surface in surfaces:
        assert np.all(np.diff(surface) > 0)


def test_single_cells():
    quad = stitchmesh.quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (1, 1))
    assert len(topology.vertices(quad)) == 4
    # nodes 0 (0, 0), 1 (1, 0), 2 (0, 1), 3 (1, 1); counter-clockwise
    assert [e.tolist() for e in topology.boundary_edges(quad)] == [[0, 1], [1, 3], [2, 0],
                                                                  [3, 2]]
    hexa = stitchmesh.box()
    h = topology.shape_hierarchy(hexa)
    assert (len(h.vertices), len(h.edges), len(h.surfaces)) == (8, 12, 6)


def test_l_plate_hand_built_and_stitched():
    for mesh in (hand_l_plate(), l_plate(3)):
        h = topology.shape_hierarchy(mesh)
        assert (len(h.vertices), len(h.corners), len(h.edges), len(h.surfaces)) == (5, 6, 6, 0)
        assert [1.0, 1.0] in mesh.points[h.corners].tolist()
        assert sum(len(e) - 1 for e in h.edges) == len(topology.boundary_facets(mesh)[0])
        for edge in h.edges:
            assert consecutive_share_a_cell(mesh, edge)


def test_l_prism_stitched():
    mesh = l_prism(2)
    h = topology.shape_hierarchy(mesh)
    assert (len(h.vertices), len(h.corners), len(h.edges), len(h.surfaces)) == (10, 12, 18, 8)
    # Every boundary node lies on a side surface; the surfaces overlap only on edges.
    on_edges = np.unique(np.concatenate(h.edges))
    assert np.array_equal(np.unique(np.concatenate(h.surfaces)), topology.boundary_nodes(mesh))
    counts = np.bincount(np.concatenate(h.surfaces), minlength=mesh.n)
    assert np.array_equal(np.flatnonzero(counts > 1), on_edges)


def test_ring_has_two_closed_edges_with_the_domain_on_the_left():
    mesh = ring(4)
    h = topology.shape_hierarchy(mesh)
    assert len(h.vertices) == 0 and len(h.corners) == 0
    assert len(h.edges) == 2
    areas = []
    for edge in h.edges:
        assert edge[0] == edge[-1] and edge[0] == edge[:-1].min()
        assert len(np.unique(edge)) == len(edge) - 1 == 16
        assert consecutive_share_a_cell(mesh, edge)
        p = mesh.points[edge]
        areas.append(0.5 * np.sum(p[:-1, 0] * p[1:, 1] - p[1:, 0] * p[:-1, 1]))
    radii = [np.linalg.norm(mesh.points[e[0]]) for e in h.edges]
    outer, inner = (0, 1) if radii[0] > radii[1] else (1, 0)
    assert areas[outer] > 0 > areas[inner]  # outer counter-clockwise, hole clockwise


def test_quarter_annulus_and_the_feature_angle():
    fine = shapes.quarter_annulus((1, 1), (2, 2), (8, 3), origin=(0, 0))
    h = topology.shape_hierarchy(fine)
    assert (len(h.vertices), len(h.edges), len(h.surfaces)) == (4, 4, 0)
    assert sorted(len(e) for e in h.edges) == [4, 4, 9, 9]
    # Two segments per arc turn by 45 degrees at the arc's middle: a corner there ...
    coarse = shapes.quarter_annulus((1, 1), (2, 2), (2, 3), origin=(0, 0))
    assert len(topology.boundary_edges(coarse)) == 6
    # ... unless the feature angle is larger.
    assert len(topology.boundary_edges(coarse, feature_angle=60)) == 4
    assert FEATURE_ANGLE_DEGREES == 30


@pytest.mark.parametrize("angle", [0, 180, -5, float("nan"), "wide"])
def test_bad_feature_angle(angle):
    with pytest.raises(ValueError, match="feature_angle"):
        topology.boundary_edges(rectangle(), feature_angle=angle)


def test_notched_shapes():
    notch = shapes.notched_rectangle((4, 2), (1, 0.5), (8, 4, 3))
    h = topology.shape_hierarchy(notch)
    # left, bottom, right, two pieces of the top, and the notch arc
    assert (len(h.vertices), len(h.edges), len(h.surfaces)) == (4, 6, 0)
    assert sorted(len(e) for e in h.edges) == [4, 4, 5, 5, 9, 17]
    sphere = shapes.box_with_spherical_notch((2, 2, 2), 1.0, (4, 3))
    h = topology.shape_hierarchy(sphere)
    # 9 whole box edges, 3 cut by the notch, 3 arcs; 6 faces and the sphere octant
    assert (len(h.corners), len(h.edges), len(h.surfaces)) == (10, 15, 7)
    radius = np.linalg.norm(sphere.points, axis=1)
    on_sphere = [s for s in h.surfaces if np.allclose(radius[s], 1.0)]
    assert len(on_sphere) == 1 and len(on_sphere[0]) == 3 * 25 - 3 * 5 + 1


def test_frames():
    bent = stitchmesh.polyline([[0, 0], [1, 0], [1, 1], [2, 1.1]], [2, 3, 2])
    np.testing.assert_array_equal(topology.vertices(bent), [0, 7])
    assert [e.tolist() for e in topology.boundary_edges(bent)] == [[0, 1, 2], [2, 3, 4, 5],
                                                                  [5, 6, 7]]
    # A turn of 6 degrees is no corner.
    gentle = stitchmesh.polyline([[0, 0], [1, 0], [2, 0.1]], [2, 2])
    assert [e.tolist() for e in topology.boundary_edges(gentle)] == [[0, 1, 2, 3, 4]]
    assert topology.side_surfaces(bent) == []
    assert topology.side_surfaces(rectangle()) == []


def test_disconnected_parts_and_a_pinch_node():
    a = stitchmesh.quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (2, 2))
    far = a.translated([3, 0])
    two = Mesh(np.vstack([a.points, far.points]), np.vstack([a.cells, far.cells + a.n]), "quad")
    h = topology.shape_hierarchy(two)
    assert (len(h.vertices), len(h.edges)) == (8, 8)
    # Two squares touching at one corner node: that node is a corner of 4 boundary facets.
    points = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [2, 1], [2, 2], [1, 2]], dtype=float)
    pinch = Mesh(points, [[0, 1, 2, 3], [2, 4, 5, 6]], "quad")
    h = topology.shape_hierarchy(pinch)
    assert 2 in h.corners.tolist() and len(h.edges) == 8


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from(["box", "l_plate", "l_prism", "ring"]))
def test_hierarchy_does_not_depend_on_the_cell_order(seed, which):
    mesh = {"box": lambda: stitchmesh.box(divisions=(2, 3, 2)), "l_plate": l_plate,
            "l_prism": l_prism, "ring": ring}[which]()
    rng = np.random.default_rng(seed)
    info = cell_type_info(mesh.cell_type)
    order = rng.permutation(mesh.m)
    shuffled = Mesh(mesh.points, mesh.cells[order], mesh.cell_type)
    a, b = topology.shape_hierarchy(mesh), topology.shape_hierarchy(shuffled)
    assert info.dim == a.dim == b.dim
    np.testing.assert_array_equal(a.vertices, b.vertices)
    np.testing.assert_array_equal(a.corners, b.corners)
    assert [e.tolist() for e in a.edges] == [e.tolist() for e in b.edges]
    assert [s.tolist() for s in a.surfaces] == [s.tolist() for s in b.surfaces]


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 10**6), st.sampled_from([None, 10.0, 60.0]))
def test_boundary_edges_are_the_chains_of_the_feature_edges_by_their_definition(seed, angle):
    # Each chain walks along segments from corner to corner (or round a loop without a
    # corner, closed by its first node, the smallest), every segment in one chain once;
    # 2D chains follow the segments' direction, others start at their smaller end or go
    # to the smaller neighbour; sorted by the first two nodes.
    from compositions import random_composition

    mesh = random_composition(seed)
    shape = topology.shape_hierarchy(mesh, angle)
    oriented = shape.dim == 2
    segments = {tuple(s) for s in shape.feature_edges.tolist()}
    corner = set(shape.corners.tolist())
    walked = []
    for chain in shape.edges:
        nodes = chain.tolist()
        steps = list(itertools.pairwise(nodes))
        walked += [s if oriented else tuple(sorted(s)) for s in steps]
        assert not set(nodes[1:-1]) & corner
        if nodes[0] == nodes[-1] and nodes[0] not in corner:  # a loop
            assert nodes[0] == min(nodes) and (oriented or nodes[1] < nodes[-2])
        else:
            assert {nodes[0], nodes[-1]} <= corner and (oriented or nodes[0] <= nodes[-1])
    canonical = segments if oriented else {tuple(sorted(s)) for s in segments}
    assert sorted(walked) == sorted(canonical) and len(walked) == len(set(walked))
    firsts = [(int(c[0]), int(c[1])) for c in shape.edges]
    assert firsts == sorted(firsts)


def test_feature_edges_and_corners_of_a_box():
    mesh = stitchmesh.box(divisions=(2, 2, 2))
    segments = topology.feature_edges(mesh)
    assert segments.shape == (24, 2)
    assert np.all(segments[:, 0] < segments[:, 1])
    np.testing.assert_array_equal(topology.corners(mesh), topology.vertices(mesh))


@pytest.mark.slow
def test_big_box_timing(record_property):
    mesh = stitchmesh.box(divisions=(100, 100, 100))
    start = time.perf_counter()
    adjacency = topology.node_adjacency(mesh)
    record_property("node_adjacency_seconds", time.perf_counter() - start)
    assert adjacency.nnz == 26240600
    start = time.perf_counter()
    h = topology.shape_hierarchy(mesh)
    record_property("shape_hierarchy_seconds", time.perf_counter() - start)
    assert (len(h.vertices), len(h.edges), len(h.surfaces)) == (8, 12, 6)


# -- components of a pattern -------------------------------------------------------------
@settings(max_examples=30, deadline=None)
@given(st.integers(1, 40), st.floats(0.0, 0.2), st.integers(0, 2**32 - 1))
def test_pattern_components_are_scipys_components(n, density, seed):
    from scipy.sparse.csgraph import connected_components

    upper = sp.random(n, n, density=density, random_state=seed, format="csr")
    graph = topology.symmetric_pattern(upper + upper.T)
    count, labels = topology.pattern_components(graph)
    expected_count, expected = connected_components(graph, directed=False)
    assert count == expected_count

    def canonical(x):  # labels renamed in order of first appearance: the partition
        _, first, inverse = np.unique(x, return_index=True, return_inverse=True)
        return np.argsort(np.argsort(first))[inverse]

    np.testing.assert_array_equal(canonical(labels), canonical(expected))
    assert graph.data.dtype != np.float64  # the pattern was not converted in place


@pytest.mark.parametrize("make", [
    lambda: shapes.box(size=(1, 1, 1), divisions=(2, 2, 2)),  # a block records its boundary
    lambda: Mesh([[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1, 2, 3]], "quad"),  # computed
    lambda: stitch(shapes.box(size=(1, 1, 1), divisions=(1, 1, 1)),
                   shapes.box(size=(1, 1, 1), divisions=(1, 1, 1)).translated((1, 0, 0))),
])
def test_boundary_facets_are_read_only(make):
    mesh = make()
    facets, owners = topology.boundary_facets(mesh)
    with pytest.raises(ValueError, match="read-only"):
        facets[0, 0] = 3
    with pytest.raises(ValueError, match="read-only"):
        owners[0] = 3
    with pytest.raises(ValueError, match="read-only"):
        mesh.boundary.nodes[0] = 3
    assert topology.boundary_facets(mesh)[0] is facets  # one record, computed once


@pytest.mark.parametrize("mesh", [
    shapes.box(size=(1, 2, 1), divisions=(2, 3, 2)),
    shapes.box(size=(1, 2, 1), divisions=(2, 3, 2), order=2, serendipity=True),
    shapes.notched_rectangle((4, 2), (1, 1), (4, 2, 2)).mirrored("x"),
    stitch(shapes.box(size=(1, 1, 1), divisions=(2, 2, 2)),
           shapes.box(size=(1, 1, 1), divisions=(2, 2, 2)).translated((0, 1, 0))),
])
def test_recorded_boundary_equals_the_one_found_from_the_cells(mesh):
    facets, owners = find_boundary_facets(mesh.cells, mesh.cell_type, mesh.n)
    recorded = mesh.boundary
    assert sorted(map(tuple, recorded.facets)) == sorted(map(tuple, facets))
    assert sorted(zip(map(tuple, recorded.facets), recorded.owners, strict=True)) == sorted(
        zip(map(tuple, facets), owners, strict=True))
    np.testing.assert_array_equal(recorded.nodes, np.unique(facets))


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2000), st.sampled_from([1, 2, 7, 1000, 2**40, 2**62]), st.integers(0, 99))
def test_stable_argsort_is_numpys_stable_argsort(count, bound, seed):
    keys = np.random.default_rng(seed).integers(0, bound, count)
    np.testing.assert_array_equal(topology.stable_argsort(keys, bound),
                                  np.argsort(keys, kind="stable"))
