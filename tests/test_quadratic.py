"""Cells with mid nodes through the core: shapes, validation, stitching, topology, I/O."""

from __future__ import annotations

import re
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from theorems import stitch_checking_theorems

import stitchmesh as sm
from stitchmesh import Mesh, fronts, topology
from stitchmesh import io as smio
from stitchmesh.cells import cell_type_info
from stitchmesh.composition import compose
from stitchmesh.quality import node_jacobians, scaled_jacobians
from stitchmesh.stitch import (
    NonConformingInterfaceError,
    find_coincident_nodes,
    stitch,
)


# -- the shapes, each at order 1, 2 (Lagrange) and 2 (serendipity) ---------------------
def _cavity(order=1, serendipity=False):
    """Four corner-notched rectangles around an elliptic cavity (example 1 of the paper)."""
    piece = sm.notched_rectangle((2.0, 1.5), (1.0, 0.6), (3, 2, 2), grading=1.3, name="piece",
                                 order=order, serendipity=serendipity, notch_x=0.0)
    # the notch centre is (0, 1.5): move it to the origin, then mirror into the 4 quadrants
    piece = piece.translated((0.0, -1.5)).mirrored("y")
    parts = [piece, piece.mirrored("x"), piece.mirrored("y"), piece.mirrored("x").mirrored("y")]
    return compose(parts)[0]


SHAPES = {
    "quadrilateral": lambda **k: sm.quadrilateral([[0, 0], [2, 0.2], [2.5, 1.4], [0.1, 1]], (3, 2),
                                                  grading=(1.4, 0.8), **k),
    "notched_rectangle": lambda **k: sm.notched_rectangle((4.0, 2.0), (1.2, 0.7), (4, 2, 3),
                                                          grading=1.5, **k),
    "notched_corner": lambda **k: sm.notched_rectangle((3.0, 2.0), (1.2, 0.7), (3, 2, 2),
                                                       notch_x=3.0, **k),
    "quarter_annulus": lambda **k: sm.quarter_annulus((1, 0.6), (2.5, 2), (5, 3), grading=1.3,
                                                      origin=(0.5, -1), **k),
    "quarter_ellipse": lambda **k: sm.quarter_ellipse((2.0, 1.2), (2, 3, 2), grading=1.2,
                                                      origin=(0, 0), **k),
    "cavity": lambda **k: _cavity(**k),
    "box": lambda **k: sm.box((1, 2, 0.7), (3, 2, 2), origin=(0.5, -1, 2), grading=(1, 1.5, 0.7),
                              **k),
    "spherical_notch": lambda **k: sm.box_with_spherical_notch((1.0, 1.2, 0.9), 0.5, (3, 2),
                                                               grading=1.2, **k),
    "cylindrical_recess": lambda **k: sm.box_with_cylindrical_recess((2.0, 1.0, 0.8), 0.4,
                                                                     (3, 2, 2, 2), grading=1.3,
                                                                     **k),
    "cylindrical_recess_edge": lambda **k: sm.box_with_cylindrical_recess((2.0, 1.0, 0.8), 0.6,
                                                                          (3, 2, 2, 2),
                                                                          recess_x=0.0, **k),
    "extruded_annulus": lambda **k: sm.extrude(sm.quarter_annulus((1, 1), (2, 2), (3, 2), **k),
                                               0.5, 2, grading=1.5),
}
EXPECTED_TYPES = {2: ("quad9", "quad8"), 3: ("hexahedron27", "hexahedron20")}


def _build(name, order=1, serendipity=False):
    return SHAPES[name](order=order, serendipity=serendipity)


def _linear_counts(mesh: Mesh) -> tuple[int, int, int, int]:
    """Vertices, edges, faces and cells of a linear mesh (faces only in 3D)."""
    info = cell_type_info(mesh.cell_type)
    edges = np.unique(np.sort(mesh.cells[:, info.edges].reshape(-1, 2), axis=1), axis=0)
    faces = 0
    if info.dim == 3:
        faces = len(np.unique(np.sort(mesh.cells[:, info.faces].reshape(-1, 4), axis=1), axis=0))
    return mesh.n, len(edges), faces, mesh.m


@pytest.mark.parametrize("name", list(SHAPES))
def test_counts_corners_and_types(name):
    linear = _build(name)
    lagrange = _build(name, order=2)
    serendipity = _build(name, order=2, serendipity=True)
    vertices, edges, faces, cells = _linear_counts(linear)
    info = cell_type_info(linear.cell_type)
    assert (lagrange.cell_type, serendipity.cell_type) == EXPECTED_TYPES[info.dim]
    assert lagrange.m == serendipity.m == linear.m
    # a node per vertex and per edge; Lagrange cells add one per face and per cell
    assert serendipity.n == vertices + edges
    assert lagrange.n == vertices + edges + faces + cells
    # the corners are the linear mesh's nodes, bit for bit, cell by cell
    for mesh in (lagrange, serendipity):
        corners = mesh.points[mesh.cells[:, : info.corners]]
        np.testing.assert_array_equal(corners, linear.points[linear.cells])
        assert set(mesh.node_sets) == set(linear.node_sets)
        assert set(mesh.cell_sets) == set(linear.cell_sets)
        # the sets hold the linear sets' nodes and the mid nodes between them
        for set_name, members in linear.node_sets.items():
            assert _coordinate_keys(linear.points[members]) <= _coordinate_keys(
                mesh.points[mesh.node_sets[set_name]])
            assert len(mesh.node_sets[set_name]) > len(members)
        # valid as a fresh mesh, and the cached boundary is the recomputed one
        fresh = Mesh(mesh.points, mesh.cells, mesh.cell_type)
        assert _facet_set(topology.boundary_facets(mesh)[0]) == _facet_set(
            topology.boundary_facets(fresh)[0])


def _coordinate_keys(points):
    return set(map(tuple, np.round(points * 1e9).astype(np.int64).tolist()))


def _facet_set(facets):
    """Facets as hashable rows, up to the rotation of their corners (orientation kept)."""
    keys = set()
    corners = {1: 1, 3: 2, 8: 4, 9: 4, 4: 4, 2: 2}[facets.shape[1]]
    for facet in facets.tolist():
        ring = facet[:corners]
        start = ring.index(min(ring))
        if corners == 4:
            rotated = ring[start:] + ring[:start]
            mids = facet[4:8]
            mids = mids[start:] + mids[:start] if mids else []
            keys.add(tuple(rotated + mids + facet[8:]))
        else:
            keys.add(tuple(facet))
    return keys


@pytest.mark.parametrize("name", ["quadrilateral", "box", "extruded_annulus"])
def test_mid_nodes_of_straight_edges_are_at_the_parameter_midpoints(name):
    for mesh in (_build(name, order=2), _build(name, order=2, serendipity=True)):
        info = cell_type_info(mesh.cell_type)
        pieces = mesh.points[mesh.cells[:, info.edge_nodes]]  # (m, e, 3, dim)
        midpoint = 0.5 * (pieces[:, :, 0] + pieces[:, :, 1])
        if name == "extruded_annulus":  # only the vertical edges are straight
            pieces, midpoint = pieces[:, 8:], midpoint[:, 8:]
        np.testing.assert_allclose(pieces[:, :, 2], midpoint, rtol=0, atol=1e-15)


def test_graded_mid_nodes_are_halfway_in_parameter_not_in_length():
    bar = sm.line([0.0], [1.0], 3, grading=2.0, order=2)
    x = bar.points[:, 0]
    ends = sm.line([0.0], [1.0], 3, grading=2.0).points[:, 0]
    np.testing.assert_array_equal(x[::2], ends)
    np.testing.assert_allclose(x[1::2], 0.5 * (ends[:-1] + ends[1:]))
    assert bar.cells.tolist() == [[0, 2, 1], [2, 4, 3], [4, 6, 5]]
    assert bar.cell_type == "line3" and bar.node_sets["end"].tolist() == [6]


def test_polyline_corners_and_line3_for_both_serendipity_choices():
    for serendipity in (False, True):
        chain = sm.polyline([[0, 0], [1, 0], [1, 2]], [2, 3], order=2, serendipity=serendipity)
        assert (chain.cell_type, chain.n, chain.m) == ("line3", 11, 5)
        assert chain.node_sets["corners"].tolist() == [0, 4, 10]


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"order": 3}, "order: expected 1 (linear cells) or 2 (cells with mid nodes), got 3"),
    ({"order": True}, "order: expected 1"),
    ({"order": 2.0}, "order: expected 1"),
    ({"serendipity": "yes", "order": 2}, "serendipity: expected True or False, got 'yes'"),
    ({"serendipity": True}, "serendipity: serendipity cells (quad8, hexahedron20) need order=2"),
])
def test_order_parameters_are_checked(kwargs, message):
    for build in (lambda: sm.box(**kwargs),
                  lambda: sm.quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (1, 1), **kwargs),
                  lambda: sm.line([0], [1], 2, **kwargs)):
        with pytest.raises(ValueError, match=re.escape(message)):
            build()


def test_extrude_follows_the_order_of_the_section():
    for serendipity, solid in ((False, "hexahedron27"), (True, "hexahedron20")):
        section = sm.quarter_annulus((1, 1), (2, 2), (3, 2), order=2, serendipity=serendipity,
                                     origin=(0, 0))
        prism = sm.extrude(section, 1.0, 3)
        assert prism.cell_type == solid and prism.m == 3 * section.m
        levels = np.unique(prism.points[:, 2])
        np.testing.assert_allclose(levels, np.linspace(0, 1, 7))
        # every node set is the section's set on every level (the corners only at mid levels)
        np.testing.assert_array_equal(prism.node_sets["zmin"], np.arange(section.n))
        assert len(prism.node_sets["zmax"]) == section.n
    with pytest.raises(ValueError, match="section: expected a 'quad', 'quad8' or 'quad9' mesh"):
        sm.extrude(sm.box(order=2), 1.0, 1)


# -- curved geometry: mid nodes on the true surfaces ---------------------------------------
def _ellipse_gap(points, center, radii):
    """Upper bound of the distance from points to the ellipse: |rho - 1| max(radii)."""
    rho = np.linalg.norm((points - center) / radii, axis=1)
    return np.abs(rho - 1) * max(radii)


CURVED = {
    # name: (builder, node set, gap function, scale)
    "notched_rectangle": (lambda **k: sm.notched_rectangle((4.0, 2.0), (1.2, 0.7), (4, 2, 3),
                                                           origin=(1, 1), **k),
                          "notch", lambda p: _ellipse_gap(p, (3.0, 3.0), (1.2, 0.7))),
    "notched_corner": (lambda **k: sm.notched_rectangle((3.0, 2.0), (1.2, 0.7), (3, 2, 2),
                                                        notch_x=0.0, **k),
                       "notch", lambda p: _ellipse_gap(p, (0.0, 2.0), (1.2, 0.7))),
    "quarter_annulus_inner": (lambda **k: sm.quarter_annulus((1, 0.6), (2.5, 2), (5, 3),
                                                             origin=(0.5, -1), **k),
                              "inner", lambda p: _ellipse_gap(p, (0.5, -1), (1, 0.6))),
    "quarter_annulus_outer": (lambda **k: sm.quarter_annulus((1, 0.6), (2.5, 2), (5, 3),
                                                             origin=(0.5, -1), **k),
                              "outer", lambda p: _ellipse_gap(p, (0.5, -1), (2.5, 2))),
    "quarter_ellipse": (lambda **k: sm.quarter_ellipse((2.0, 1.2), (2, 3, 2), origin=(1, 2), **k),
                        "arc", lambda p: _ellipse_gap(p, (1.0, 2.0), (2.0, 1.2))),
    "spherical_notch": (lambda **k: sm.box_with_spherical_notch((1.0, 1.2, 0.9), 0.5, (3, 2), **k),
                        "notch", lambda p: np.abs(np.linalg.norm(p, axis=1) - 0.5)),
    "cylindrical_recess": (lambda **k: sm.box_with_cylindrical_recess((2.0, 1.0, 0.8), 0.4,
                                                                      (3, 2, 2, 2), **k),
                           "recess",
                           lambda p: np.abs(np.hypot(p[:, 0] - 1.0, p[:, 1] - 1.0) - 0.4)),
    "cylindrical_recess_edge": (lambda **k: sm.box_with_cylindrical_recess((2.0, 1.0, 0.8), 0.6,
                                                                           (3, 2, 2, 2),
                                                                           recess_x=2.0, **k),
        "recess", lambda p: np.abs(np.hypot(p[:, 0] - 2.0, p[:, 1] - 1.0) - 0.6)),
}


@pytest.mark.parametrize("name", list(CURVED))
@pytest.mark.parametrize("serendipity", [False, True])
def test_mid_nodes_lie_on_the_true_curved_surface(name, serendipity):
    build, set_name, gap = CURVED[name]
    linear = build()
    mesh = build(order=2, serendipity=serendipity)
    info = cell_type_info(mesh.cell_type)
    on_surface = np.zeros(mesh.n, dtype=bool)
    on_surface[mesh.node_sets[set_name]] = True
    facets, _ = topology.boundary_facets(mesh)
    curved = facets[on_surface[facets].all(axis=1)]
    assert len(curved) == len(topology.boundary_facets(linear)[0][
        np.isin(topology.boundary_facets(linear)[0], linear.node_sets[set_name]).all(axis=1)])
    mids = np.unique(curved[:, info.facet_corners:])
    assert len(mids) > len(curved) // 2  # mid-edge nodes (and face centres) were tested
    largest = gap(mesh.points[np.unique(curved)]).max()
    assert largest < 5e-16 * 8  # round-off of coordinates of order 1
    # the straight chords are far from it: the test would see mid nodes placed on them
    corners = mesh.points[curved[:, : info.facet_corners]]
    chord_middles = corners.mean(axis=1)
    assert gap(chord_middles).max() > 1e-3


def test_largest_gaps_of_the_curved_shapes(record_property):
    """Record the measured largest distances (reported, and bounded above)."""
    for name, (build, set_name, gap) in CURVED.items():
        mesh = build(order=2)
        largest = float(gap(mesh.points[mesh.node_sets[set_name]]).max())
        record_property(name, largest)
        assert largest < 4e-15


# -- validation and transforms -------------------------------------------------------------
@pytest.mark.parametrize("name", ["quad8", "quad9", "hexahedron20", "hexahedron27"])
def test_mid_nodes_too_far_from_the_middle_are_rejected(name):
    info = cell_type_info(name)
    cells = np.arange(info.nodes_per_cell)[None, :]
    points = info.reference * 2.0
    Mesh(points, cells, name)
    first_mid = info.edge_nodes[0, 2]  # on the edge from corner 0 to corner 1 (along x)
    for fraction, accepted in ((0.3, True), (0.25, False), (0.1, False), (0.7, True),
                               (0.8, False)):
        moved = points.copy()
        moved[first_mid, 0] = 2.0 * fraction
        if accepted:
            Mesh(moved, cells, name)
            continue
        with pytest.raises(ValueError, match=rf"cells: 1 (degenerate|inverted) {name} cell\(s\) "
                           r"with a non-positive Jacobian at a corner or mid-edge node, "
                           r"cells \[0\].*mid nodes"):
            Mesh(moved, cells, name)
    # a mid node pushed sideways beyond the opposite side folds the cell
    folded = points.copy()
    folded[first_mid, 1] = 3.0
    with pytest.raises(ValueError, match="inverted"):
        Mesh(folded, cells, name)
    # curved but valid: the mid node off the chord by a tenth of the edge
    bent = points.copy()
    bent[first_mid, 1] = -0.2
    assert (node_jacobians(bent, cells, name) > 0).all()
    Mesh(bent, cells, name)


def test_inverted_quadratic_cells_are_listed():
    mesh = sm.box(divisions=(3, 1, 1), order=2, serendipity=True)
    cells = mesh.cells.copy()
    cells[[0, 2]] = cells[[0, 2]][:, cell_type_info("hexahedron20").mirror]
    with pytest.raises(ValueError, match=r"2 inverted hexahedron20 cell\(s\).*cells \[0, 2\]"):
        Mesh(mesh.points, cells, "hexahedron20")


def test_degenerate_line3_and_quad8_in_space():
    with pytest.raises(ValueError, match=r"zero-length edge half \(corner to mid node\)"):
        Mesh([[0.0, 0], [1, 0], [1, 0]], [[0, 1, 2]], "line3")
    flat = sm.quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (1, 1), order=2, serendipity=True)
    lifted = np.column_stack([flat.points, flat.points[:, 0]])
    Mesh(lifted, flat.cells, "quad8")  # a tilted plane in 3D: checked for lengths only


@pytest.mark.parametrize("name", ["notched_rectangle", "quarter_ellipse", "spherical_notch",
                                  "cylindrical_recess", "box"])
@pytest.mark.parametrize("serendipity", [False, True])
def test_mirrored_quadratic_meshes_are_valid(name, serendipity):
    mesh = _build(name, order=2, serendipity=serendipity)
    info = cell_type_info(mesh.cell_type)
    topology.boundary_facets(mesh)  # cache the boundary, which mirroring then reverses
    for mirrored in (mesh.mirrored("x"), mesh.mirrored("y", point=np.ones(mesh.dim)),
                     mesh.scaled(-1.0), mesh.mirrored(np.arange(1.0, mesh.dim + 1))):
        mirrored.validate()
        assert (scaled_jacobians(mirrored.points, mirrored.cells, mirrored.cell_type) > 0).all()
        # the mid nodes stayed on their edges
        pieces = mirrored.points[mirrored.cells[:, info.edge_nodes]]
        ends = np.linalg.norm(pieces[:, :, 1] - pieces[:, :, 0], axis=-1)
        halves = (np.linalg.norm(pieces[:, :, 2] - pieces[:, :, 0], axis=-1)
                  + np.linalg.norm(pieces[:, :, 1] - pieces[:, :, 2], axis=-1))
        assert (halves < 1.1 * ends).all()
        # the reversed cached boundary faces outwards like a recomputed one
        fresh = Mesh(mirrored.points, mirrored.cells, mirrored.cell_type)
        assert _facet_set(mirrored.boundary.facets) == _facet_set(
            topology.boundary_facets(fresh)[0])
    twice = mesh.mirrored("x").mirrored("x")
    np.testing.assert_array_equal(twice.cells, mesh.cells)
    np.testing.assert_allclose(twice.points, mesh.points, atol=1e-15)


# -- stitching: Theorems 1 and 2 ---------------------------------------------------------
@st.composite
def quadratic_lattice_compositions(draw):
    dim = draw(st.sampled_from([2, 3]))
    serendipity = draw(st.booleans())
    extent = 2
    divisions = [draw(st.lists(st.integers(1, 2), min_size=extent, max_size=extent))
                 for _ in range(dim)]
    all_cells = [tuple(int(c) for c in np.unravel_index(i, (extent,) * dim))
                 for i in range(extent**dim)]
    chosen = draw(st.lists(st.sampled_from(all_cells), min_size=2, max_size=len(all_cells),
                           unique=True))
    mirror = draw(st.lists(st.booleans(), min_size=len(chosen), max_size=len(chosen)))
    parts = []
    for k, (cell, flip) in enumerate(zip(chosen, mirror, strict=True)):
        counts = [divisions[axis][cell[axis]] for axis in range(dim)]
        if dim == 3:
            part = sm.box(origin=cell, size=(1, 1, 1), divisions=counts, name=f"p{k}", order=2,
                          serendipity=serendipity)
        else:
            x, y = cell
            part = sm.quadrilateral([[x, y], [x + 1, y], [x + 1, y + 1], [x, y + 1]], counts,
                                    name=f"p{k}", order=2, serendipity=serendipity)
        if flip:  # a mirrored part: other node and cell orders, same nodes
            centre = np.asarray(cell, dtype=float) + 0.5
            part = part.mirrored("x", point=centre)
        parts.append(part)
    return parts


@settings(max_examples=30, deadline=None)
@given(quadratic_lattice_compositions())
def test_theorems_1_and_2_for_quadratic_parts(parts):
    mesh = stitch_checking_theorems(parts)  # mid nodes and centres count as coordinates
    # the cached boundary is the recomputed one
    fresh = Mesh(mesh.points, mesh.cells, mesh.cell_type)
    assert _facet_set(mesh.boundary.facets) == _facet_set(topology.boundary_facets(fresh)[0])


@pytest.mark.parametrize(("serendipity", "q"), [(False, 9 * 5), (True, 9 * 5 - 4 * 2)])
def test_boxes_sharing_a_face_stitch_every_face_node(serendipity, q):
    a = sm.box(divisions=(3, 4, 2), order=2, serendipity=serendipity, name="a")
    b = sm.box(origin=(1, 0, 0), divisions=(2, 4, 2), order=2, serendipity=serendipity, name="b")
    coincidence = find_coincident_nodes(a, b)
    assert coincidence.q == q  # (2*4+1)(2*2+1) face nodes, less the face centres for hex20
    mesh = stitch(a, b)
    assert (mesh.n, mesh.m) == (a.n + b.n - q, a.m + b.m)
    assert len(mesh.node_sets["ymin"]) == (len(a.node_sets["ymin"]) + len(b.node_sets["ymin"])
                                           - (2 * 2 + 1))


@pytest.mark.parametrize(("first", "second"), [
    ({"order": 2}, {"order": 2, "serendipity": True}),
    ({"order": 1}, {"order": 2}),
    ({"order": 2, "serendipity": True}, {"order": 1}),
])
def test_mixing_orders_across_an_interface_is_a_clear_error(first, second):
    for build in (
        lambda name, k: sm.box(divisions=(2, 2, 2), name=name, **k),
        lambda name, k: sm.quadrilateral([[1, 0], [2, 0], [2, 1], [1, 1]], (2, 2), name=name, **k),
    ):
        a, b = build("left", first), build("right", second)
        expected = (rf"cannot stitch 'left' \({a.cell_type}, dim {a.dim}\) to 'right' "
                    rf"\({b.cell_type}, dim {b.dim}\).*mix element orders or serendipity "
                    r"and Lagrange")
        with pytest.raises(ValueError, match=expected):
            stitch(a, b)
        with pytest.raises(ValueError, match=expected):
            compose([a, b])


def test_non_conforming_quadratic_interface_is_detected():
    a = sm.box(divisions=(2, 2, 2), order=2, name="left")
    b = sm.box(origin=(1, 0, 0), divisions=(2, 3, 2), order=2, name="right")
    with pytest.raises(NonConformingInterfaceError, match="'left' and 'right' do not conform"):
        stitch(a, b)
    curved_a = sm.quarter_annulus((1, 1), (2, 2), (4, 2), order=2, name="inner", origin=(0, 0))
    curved_b = sm.quarter_annulus((2, 2), (3, 3), (5, 2), order=2, name="outer", origin=(0, 0))
    with pytest.raises(NonConformingInterfaceError):
        stitch(curved_a, curved_b)


def test_quarter_ellipse_and_annulus_stitch_along_the_curved_arc():
    for serendipity in (False, True):
        core = sm.quarter_ellipse((1.0, 0.8), (2, 3, 2), order=2, serendipity=serendipity,
                                  name="core", origin=(0, 0))
        ring = sm.quarter_annulus((1.0, 0.8), (2.0, 1.5), (5, 2), order=2, serendipity=serendipity,
                                  name="ring", origin=(0, 0))
        coincidence = find_coincident_nodes(core, ring)
        assert coincidence.q == 2 * 5 + 1  # corners and mid nodes of the arc
        stitch(core, ring).validate()


def test_table_1_composition_with_mid_nodes():
    """The first rows of Table 1 with hexahedron20: notched box, box, mirrored notched box."""
    size = (1.0, 1.0, 1.0)
    notched = sm.box_with_spherical_notch(size, 0.5, (4, 3), order=2, serendipity=True,
                                          name="notched")
    on_far_face = sm.box((1, 1, 1), (4, 4, 4), origin=(1, 0, 0), order=2, serendipity=True,
                         name="box")
    mirrored = notched.mirrored("x").with_name("mirrored")
    mesh, report = compose([notched, on_far_face, mirrored])
    face = (2 * 4 + 1) ** 2 - 4 * 4  # a 4x4 face of hexahedron20 cells
    flat_side = notched.node_sets["xmin"].size
    stitched = [s.stitched for s in report.steps]
    assert stitched == [0, face, flat_side]
    assert mesh.m == 2 * notched.m + on_far_face.m
    assert mesh.n == notched.n + on_far_face.n - face + mirrored.n - flat_side
    mesh.validate()


def test_the_cavity_of_four_quadratic_notches():
    for serendipity in (False, True):
        cavity = _cavity(order=2, serendipity=serendipity)
        linear = _cavity()
        assert cavity.m == linear.m
        # the hole is an ellipse: its boundary nodes (corners and mids) are on it
        nodes = topology.boundary_nodes(cavity)
        inner = nodes[np.linalg.norm(cavity.points[nodes], axis=1) < 1.2]
        assert _ellipse_gap(cavity.points[inner], (0, 0), (1.0, 0.6)).max() < 1e-15
        linear_nodes = topology.boundary_nodes(linear)
        linear_inner = linear_nodes[np.linalg.norm(linear.points[linear_nodes], axis=1) < 1.2]
        assert len(inner) == 2 * len(linear_inner)  # a closed curve: one mid node per edge
        # the outer rectangle's 4 sides and the hole's rim (the coarse linear mesh, with
        # 30-degree chords, also breaks the rim at its turning nodes)
        assert len(topology.boundary_edges(cavity)) == 5
        assert len(topology.boundary_edges(linear)) > 5


# -- topology ---------------------------------------------------------------------------
@pytest.mark.parametrize("serendipity", [False, True])
def test_box_topology_with_mid_nodes(serendipity):
    linear = sm.box(divisions=(2, 3, 4))
    mesh = sm.box(divisions=(2, 3, 4), order=2, serendipity=serendipity)
    facets, _ = topology.boundary_facets(mesh)
    assert facets.shape == (len(topology.boundary_facets(linear)[0]),
                            8 if serendipity else 9)
    nodes = topology.boundary_nodes(mesh)
    on_box_surface = np.flatnonzero(((mesh.points == 0) | (mesh.points == 1)).any(axis=1))
    np.testing.assert_array_equal(nodes, on_box_surface)
    hierarchy = topology.shape_hierarchy(mesh)
    np.testing.assert_array_equal(mesh.points[hierarchy.vertices],
                                  linear.points[topology.vertices(linear)])
    np.testing.assert_array_equal(hierarchy.corners, hierarchy.vertices)
    assert len(hierarchy.edges) == 12
    lengths = sorted(len(e) for e in hierarchy.edges)
    assert lengths == sorted([2 * 2 + 1] * 4 + [2 * 3 + 1] * 4 + [2 * 4 + 1] * 4)
    for edge in hierarchy.edges:  # straight lines of the box, through the mid nodes
        steps = np.diff(mesh.points[edge], axis=0)
        assert (np.count_nonzero(steps, axis=1) == 1).all()
    assert len(hierarchy.surfaces) == 6
    expected = [(2 * a + 1) * (2 * b + 1) - (a * b if serendipity else 0)
                for a, b in ((2, 3), (2, 3), (2, 4), (2, 4), (3, 4), (3, 4))]
    assert sorted(len(s) for s in hierarchy.surfaces) == sorted(expected)
    assert counts_of(fronts.candidate_fronts(mesh)) == (8, 12, 6)


def counts_of(found):
    return tuple(sum(f.kind == kind for f in found) for kind in ("vertex", "edge", "surface"))


@pytest.mark.parametrize("serendipity", [False, True])
def test_planar_topology_with_mid_nodes(serendipity):
    plate = sm.quadrilateral([[0, 0], [2, 0], [2, 1], [0, 1]], (4, 3), order=2,
                             serendipity=serendipity)
    hierarchy = topology.shape_hierarchy(plate)
    assert len(hierarchy.vertices) == 4 and len(hierarchy.edges) == 4
    assert sorted(len(e) for e in hierarchy.edges) == [7, 7, 9, 9]
    # counter-clockwise with the domain on the left, through the mid nodes
    bottom = next(e for e in hierarchy.edges if (plate.points[e, 1] == 0).all())
    assert (np.diff(plate.points[bottom, 0]) > 0).all()
    assert counts_of(fronts.candidate_fronts(plate)) == (4, 4, 0)
    # a ring of four quarter annuli: two closed rims, no vertex
    quarter = sm.quarter_annulus((1, 1), (2, 2), (4, 2), order=2, serendipity=serendipity,
                                 origin=(0, 0))
    ring = quarter
    for k in (1, 2, 3):
        ring = stitch(ring, quarter.rotated(90 * k))
    rims = topology.boundary_edges(ring)
    assert len(topology.vertices(ring)) == 0
    assert sorted(len(r) for r in rims) == [2 * 16 + 1, 2 * 16 + 1]
    assert all(r[0] == r[-1] for r in rims)


def test_coarse_quadratic_arcs_break_only_at_corner_nodes():
    # 2 elements on a quarter arc: 45 degrees each, more than the feature angle, so the
    # linear mesh's chords break the arcs at their middle node; with mid nodes the
    # half chords turn by 22.5 degrees and the arcs stay whole: the true 4 corners
    annulus = sm.quarter_annulus((1, 1), (2, 2), (2, 1), order=2, origin=(0, 0))
    found = topology.corners(annulus)
    assert np.isin(found, np.unique(annulus.cells[:, :4])).all()
    assert len(found) == 4 and len(topology.boundary_edges(annulus)) == 4
    linear = sm.quarter_annulus((1, 1), (2, 2), (2, 1), origin=(0, 0))
    assert len(topology.corners(linear)) == 6
    # a single element on a quarter arc: the half chords turn by 45 degrees at the mid
    # node, which is inside the curved edge and never a corner
    single = sm.quarter_annulus((1, 1), (2, 2), (1, 1), order=2, origin=(0, 0))
    assert len(topology.corners(single)) == 4


def test_frames_of_line3_bars():
    beam = sm.line((0, 0), (2, 0), 4, order=2, name="beam")
    column = sm.line((1, 0), (1, 1), 2, order=2, name="column")
    frame = stitch(beam, column)
    assert frame.n == 9 + 5 - 1 and frame.m == 6
    ends = frame.points[topology.vertices(frame)]
    assert _coordinate_keys(ends) == _coordinate_keys(np.array([[0, 0], [2, 0], [1, 1.0]]))
    np.testing.assert_array_equal(topology.boundary_nodes(frame), np.arange(frame.n))


@pytest.mark.parametrize("name", ["quad8", "quad9", "hexahedron20", "line3"])
def test_adjacency_joins_every_node_of_a_cell(name):
    builders = {
        "quad8": lambda: sm.quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (2, 2), order=2,
                                          serendipity=True),
        "quad9": lambda: sm.quarter_annulus((1, 1), (2, 2), (2, 2), order=2, origin=(0, 0)),
        "hexahedron20": lambda: sm.box(divisions=(2, 1, 2), order=2, serendipity=True),
        "line3": lambda: sm.polyline([[0, 0], [1, 0], [1, 1]], [2, 1], order=2),
    }
    mesh = builders[name]()
    adjacency = topology.node_adjacency(mesh)
    pairs = {(a, b) for cell in mesh.cells.tolist() for a in cell for b in cell if a != b}
    coo = adjacency.tocoo()
    assert set(zip(coo.row.tolist(), coo.col.tolist(), strict=True)) == pairs


# -- reading and writing ------------------------------------------------------------------
IO_MESHES = {
    "line3": lambda: sm.polyline([[0, 0], [1, 0], [1, 1]], [2, 3], grading=1.3, order=2),
    "line3_3d": lambda: sm.line([0, 0, 0], [1, 2, 3], 3, order=2),
    "quad8": lambda: sm.quarter_annulus((1, 2), (2, 3), (3, 2), order=2, serendipity=True,
                                        origin=(0, 0)),
    "quad9": lambda: sm.notched_rectangle((4, 2), (1, 0.5), (3, 2, 2), order=2),
    "hexahedron20": lambda: sm.box_with_spherical_notch((1, 1, 1), 0.4, (2, 2), order=2,
                                                        serendipity=True),
    "hexahedron27": lambda: sm.box_with_cylindrical_recess((2, 1, 1), 0.4, (2, 1, 2, 2), order=2),
}
FORMATS = [("vtu", ".vtu"), ("gmsh", ".msh"), ("gmsh22", ".msh"), ("abaqus", ".inp"),
           ("xdmf", ".xdmf")]


def _sets(sets):
    return {name: members.tolist() for name, members in sets.items()}


@pytest.mark.parametrize("mesh_name", list(IO_MESHES))
@pytest.mark.parametrize(("file_format", "suffix"), FORMATS, ids=[f for f, _ in FORMATS])
def test_round_trips_keep_every_node_where_it_was(tmp_path, mesh_name, file_format, suffix):
    mesh = IO_MESHES[mesh_name]()
    path = tmp_path / f"mesh{suffix}"
    if file_format == "abaqus" and mesh.cell_type == "hexahedron27":
        with pytest.raises(ValueError, match="have no element for 'hexahedron27'"):
            smio.write(mesh, path, file_format)
        assert not path.exists()
        return
    options = {}
    if file_format == "abaqus" and mesh.cell_type == "quad9":  # no default element
        with pytest.raises(ValueError, match="no 9-node plane element"):
            smio.write(mesh, path, file_format)
        assert not path.exists()
        options = {"element_type": "S9R5"}
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        smio.write(mesh, path, file_format, **options)
        back = smio.read(path, file_format)
    assert back.cell_type == mesh.cell_type
    np.testing.assert_array_equal(back.points, mesh.points)
    np.testing.assert_array_equal(back.cells, mesh.cells)
    assert _sets(back.node_sets) == _sets(mesh.node_sets)
    assert _sets(back.cell_sets) == _sets(mesh.cell_sets)


def test_abaqus_three_node_lines_list_the_mid_node_second(tmp_path):
    bar = sm.line([0.0, 0.0], [2.0, 0.0], 1, order=2)  # nodes 0 (x=0), 1 (x=1), 2 (x=2)
    np.testing.assert_array_equal(bar.cells, [[0, 2, 1]])
    path = tmp_path / "bar.inp"
    smio.write(bar, path)
    text = path.read_text()
    assert re.search(r"\*ELEMENT, TYPE=T2D3.*\n\s*1\s*,\s*1\s*,\s*2\s*,\s*3\s*\n", text,
                     re.IGNORECASE), text
    np.testing.assert_array_equal(smio.read(path).cells, bar.cells)


_GMSH_TYPES = {"line3": 8, "quad8": 16, "quad9": 10, "hexahedron20": 17, "hexahedron27": 12}


@pytest.mark.parametrize("mesh_name", list(IO_MESHES))
@pytest.mark.parametrize("version", ["gmsh", "gmsh22"])
def test_gmsh_reads_our_files_with_every_node_in_its_place(tmp_path, mesh_name, version):
    gmsh = pytest.importorskip("gmsh")
    mesh = IO_MESHES[mesh_name]()
    path = tmp_path / "mesh.msh"
    smio.write(mesh, path, version)
    info = cell_type_info(mesh.cell_type)
    gmsh.initialize(["-noenv"], readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(path))
        gmsh_type = _GMSH_TYPES[mesh.cell_type]
        _, dim, _, count, local, _ = gmsh.model.mesh.getElementProperties(gmsh_type)
        tags, nodes = gmsh.model.mesh.getElementsByType(gmsh_type)
        node_tags, coords, _ = gmsh.model.mesh.getNodes()
    finally:
        gmsh.finalize()
    order = np.argsort(tags, kind="stable")[: mesh.m]  # 2.2 repeats cells per group
    element_nodes = np.asarray(nodes, dtype=np.int64).reshape(-1, count)[order]
    position = np.empty(int(max(node_tags)) + 1, dtype=np.intp)
    position[np.asarray(node_tags, dtype=np.int64)] = np.arange(len(node_tags))
    xyz = np.asarray(coords).reshape(-1, 3)[position[element_nodes]]  # (m, count, 3)
    # Gmsh's local node k sits at reference point local[k] in [-1, 1]^d: find ours there
    gmsh_reference = (np.reshape(local, (count, dim)) + 1) / 2
    ours = [int(np.flatnonzero((info.reference == r).all(axis=1))[0]) for r in gmsh_reference]
    expected = np.zeros((mesh.m, count, 3))
    expected[..., : mesh.dim] = mesh.points[mesh.cells[:, ours]]
    np.testing.assert_array_equal(xyz, expected)
    if mesh.cell_type.startswith("hexahedron"):  # the orders really differ there
        assert ours != list(range(count))
