"""Stitching: Theorems 1-3, the numbering rule, eps, non-conforming interfaces."""

import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from theorems import draw_lattice, stitch_checking_theorems, unique_rows

import stitchmesh as sm
from stitchmesh.composition import compose
from stitchmesh.errors import CompositionError
from stitchmesh.stitch import (
    Coincidence,
    DisconnectedWarning,
    HingeWarning,
    NonConformingInterfaceError,
    OverlappingPartsError,
    default_eps,
    find_coincident_nodes,
    join,
    stitch,
)
from stitchmesh.topology import boundary_facets


def lattice_parts(draw_cells, divisions, dim):
    """Boxes (or 2D blocks) on an integer lattice; a lattice line keeps its divisions."""
    parts = []
    for k, cell in enumerate(draw_cells):
        counts = [divisions[axis][cell[axis]] for axis in range(dim)]
        if dim == 3:
            part = sm.box(origin=cell, size=(1, 1, 1), divisions=counts, name=f"p{k}")
        else:
            x, y = cell
            part = sm.quadrilateral([[x, y], [x + 1, y], [x + 1, y + 1], [x, y + 1]], counts,
                                    name=f"p{k}")
        parts.append(part)
    return parts


@st.composite
def lattice_compositions(draw):
    dim, divisions, all_cells = draw_lattice(draw, st, 2)
    chosen = draw(st.lists(st.sampled_from(all_cells), min_size=2, max_size=len(all_cells),
                           unique=True))
    return dim, lattice_parts(chosen, divisions, dim)


@settings(max_examples=40, deadline=None)
@given(lattice_compositions())
def test_theorems_1_and_2_on_random_lattice_compositions(case):
    _, parts = case
    stitch_checking_theorems(parts)


@settings(max_examples=20, deadline=None)
@given(lattice_compositions(), st.randoms(use_true_random=False))
def test_stitching_order_changes_numbers_not_the_mesh(case, random):
    _, parts = case
    shuffled = parts[:]
    random.shuffle(shuffled)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DisconnectedWarning)  # partial unions may be apart
        warnings.simplefilter("ignore", HingeWarning)  # or touch along an edge only
        first, _ = compose(parts)
        second, report = compose(shuffled)
    assert first.n == second.n and first.m == second.m
    np.testing.assert_array_equal(unique_rows(first.points), unique_rows(second.points))
    # the same cells, as sets of coordinates
    def cell_keys(mesh):
        corners = np.round(mesh.points[mesh.cells] * 1e8).astype(np.int64)
        return sorted(map(tuple, np.sort(corners.reshape(len(corners), -1), axis=1)))
    assert cell_keys(first) == cell_keys(second)
    assert report.n == second.n and report.m == second.m


def test_two_boxes_sharing_a_face():
    a = sm.box(divisions=(4, 4, 4), name="a")
    b = sm.box(origin=(1, 0, 0), divisions=(3, 4, 4), name="b")
    mesh = stitch(a, b)
    assert (mesh.n, mesh.m) == (125 + 100 - 25, 64 + 48)
    np.testing.assert_array_equal(mesh.points[: a.n], a.points)
    np.testing.assert_array_equal(mesh.cells[: a.m], a.cells)
    assert mesh.name == "a+b"
    assert set(mesh.cell_sets) == {"a", "b"}
    np.testing.assert_array_equal(mesh.cell_sets["b"], np.arange(64, 112))
    # a set on the interface is the union of both parts' sets
    assert len(mesh.node_sets["ymin"]) == 25 + 20 - 5


def test_stitch_keeps_boundary_consistent_with_recomputation():
    a = sm.box(divisions=(2, 3, 4)).mirrored("x")
    mesh = stitch(a, sm.box(divisions=(2, 3, 4)))
    cached = {tuple(sorted(f)) for f in mesh.boundary.facets.tolist()}
    fresh = {tuple(sorted(f)) for f in boundary_facets(
        sm.Mesh(mesh.points, mesh.cells, mesh.cell_type))[0].tolist()}
    assert cached == fresh


def test_nodes_straddling_a_rounding_boundary_are_merged():
    # 0.5 - 1e-10 and 0.5 + 1e-10 round to different 10-digit decimals
    left = sm.box(size=(0.5 - 1e-10, 1, 1), divisions=(2, 2, 2))
    right = sm.box(origin=(0.5 + 1e-10, 0, 0), size=(0.5, 1, 1), divisions=(2, 2, 2))
    assert round(left.points[:, 0].max(), 10) != round(right.points[:, 0].min(), 10)
    assert stitch(left, right).n == 27 + 27 - 9


def test_default_eps_is_relative_to_the_shortest_boundary_edge():
    a = sm.box(size=(1, 1, 1), divisions=(10, 2, 2))
    b = sm.box(origin=(1, 0, 0), size=(1, 1, 1), divisions=(1, 2, 2))
    assert default_eps(a, b) == pytest.approx(1e-4 * 0.1)
    assert default_eps(a.scaled(1000), b.scaled(1000)) == pytest.approx(1e-4 * 100)


def test_eps_that_merges_nodes_of_one_part_is_an_error():
    a = sm.box(divisions=(4, 4, 4), name="a")
    b = sm.box(origin=(1, 0, 0), divisions=(4, 4, 4), name="b")
    with pytest.raises(ValueError, match=r"eps: 0.3 would merge nodes .* of the same part 'a'"):
        stitch(a, b, eps=0.3)
    with pytest.raises(ValueError, match="eps: expected a positive finite number"):
        stitch(a, b, eps=-1.0)


def test_coincident_nodes_of_one_part_are_named_even_with_the_default_eps():
    # Two quads side by side whose shared edge was not merged: a slit, with the
    # nodes (1, 0) and (1, 1) twice. The part stitched on top touches the slit.
    points = [(0, 0), (1, 0), (1, 1), (0, 1), (1, 0), (2, 0), (2, 1), (1, 1)]
    slit = sm.Mesh(points, [[0, 1, 2, 3], [4, 5, 6, 7]], "quad", name="slit")
    lid = sm.quadrilateral([(0, 1), (2, 1), (2, 2), (0, 2)], (2, 1), name="lid")
    with pytest.raises(ValueError, match=r"would merge nodes 2 and 7 of the same part 'slit' "
                                         r"\(they are 0 apart\)"):
        stitch(slit, lid)


def test_an_eps_between_half_and_one_spacing_is_caught_as_ambiguous():
    a = sm.box(divisions=(1, 4, 1), name="a")
    b = sm.box(origin=(1, 0.13, 0), divisions=(1, 4, 1), name="b")
    with pytest.raises(ValueError, match="eps: 0.2"):
        stitch(a, b, eps=0.2)


def test_non_conforming_interface_is_reported_with_names_counts_and_gap():
    a = sm.box(divisions=(4, 4, 4), name="left")
    b = sm.box(origin=(1, 0, 0), divisions=(4, 5, 4), name="right")
    with pytest.raises(NonConformingInterfaceError) as info:
        stitch(a, b)
    message = str(info.value)
    assert "'left'" in message and "'right'" in message
    assert info.value.unmatched > 0 and f"{info.value.unmatched} boundary node(s)" in message
    assert info.value.max_gap == pytest.approx(0.1)
    assert isinstance(info.value, ValueError)


def test_offset_larger_than_eps_is_reported_not_split():
    a = sm.box(divisions=(2, 2, 2), name="a")
    b = sm.box(origin=(1 + 1e-3, 0, 0), divisions=(2, 2, 2), name="b")
    with pytest.raises(NonConformingInterfaceError, match="largest gap .* 0.001"):
        stitch(a, b)
    assert stitch(a, b, eps=2e-3).n == 27 + 27 - 9


def test_curved_non_conforming_interface_is_detected():
    inner = sm.box(divisions=(4, 4, 4), name="inner")
    rotated = sm.box(origin=(1, 0, 0), divisions=(4, 4, 4), name="other").rotated(
        1.0, "x", center=(1, 0.5, 0.5))
    with pytest.raises(NonConformingInterfaceError):
        stitch(inner, rotated)


def test_anisotropic_neighbours_are_not_mistaken_for_touching():
    # thin elements next to a long face: nodes near, but not on, the other boundary
    a = sm.box(size=(1, 1, 1), divisions=(1, 1, 1), name="coarse")
    b = sm.box(origin=(1, 0, 0), size=(0.01, 1, 1), divisions=(4, 1, 1), name="thin")
    assert stitch(a, b).n == 8 + 20 - 4


def test_curved_interface_with_different_divisions_is_detected():
    inner = sm.quarter_annulus((1, 1), (2, 2), (4, 2), name="inner", origin=(0, 0))
    outer = sm.quarter_annulus((2, 2), (3, 3), (5, 2), name="outer", origin=(0, 0))
    with pytest.raises(NonConformingInterfaceError, match="'inner' and 'outer'"):
        stitch(inner, outer)
    matching = sm.quarter_annulus((2, 2), (3, 3), (4, 2), name="outer", origin=(0, 0))
    assert stitch(inner, matching).n == 15 + 15 - 5


def test_skewed_thin_layers_near_a_face_are_not_mistaken_for_touching():
    # regression: the notched box's flat-side nodes lie 0.03 from the face x = 0.4
    # that a box is stitched onto; they are near it but not on it
    notched = sm.box_with_spherical_notch((0.4, 3.5, 1.8), 0.3, (4, 4))
    plain = sm.box((1.0, 3.5, 1.8), (3, 4, 4), origin=(0.4, 0, 0))
    assert stitch(notched, plain).n == notched.n + plain.n - 25


def test_overlapping_parts_are_rejected():
    a = sm.box(divisions=(2, 2, 2), name="a")
    with pytest.raises(OverlappingPartsError, match="the parts overlap"):
        stitch(a, a.with_name("copy"))
    # a box stacked inside the other's space, sharing the face x = 0 the same way round
    inside = sm.box(size=(0.5, 1, 1), divisions=(1, 2, 2), name="inside")
    with pytest.raises(CompositionError, match="subarea 2 'inside' overlaps 'a'"):
        compose([a, inside])
    quad = sm.quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (2, 2), name="q")
    with pytest.raises(OverlappingPartsError):
        stitch(quad, quad.scaled((0.5, 1)))


@pytest.mark.parametrize("dim", [2, 3])
def test_a_part_on_cells_of_the_other_meeting_only_facets_between_them_is_refused(dim):
    # b lies on a's middle cell: its sides x = 1 and x = 2 coincide with facets two cells
    # of a share, its other nodes (x = 1.5) lie on a's boundary without partners (with mid
    # nodes, those of its sides lie inside a: refused as nodes inside)
    if dim == 3:
        a = sm.box((3, 1, 1), (3, 1, 1), name="a")
        b = sm.box((1, 1, 1), (2, 1, 1), origin=(1, 0, 0), name="b")
    else:
        a = sm.quadrilateral([[0, 0], [3, 0], [3, 1], [0, 1]], (3, 1), name="a")
        b = sm.quadrilateral([[1, 0], [2, 0], [2, 1], [1, 1]], (2, 1), name="b")
    with pytest.warns(HingeWarning):  # (find_coincident_nodes does not glue facets)
        coincidence = find_coincident_nodes(a, b)
    for refuse in (lambda: join(a, b, coincidence), lambda: stitch(a, b)):
        with pytest.raises(OverlappingPartsError, match="b' lies on cells of 'a'") as info:
            refuse()
        assert (info.value.parts, info.value.facets, info.value.nodes) == (("'a'", "'b'"), 2, 0)
        # a's cells on either side of those facets, and b's cells at them
        assert info.value.cells.tolist() == [0, 1, 2, 3, 4]
    with pytest.raises(CompositionError, match="subarea 2 'b' overlaps 'a'") as info:
        compose([a, b])
    assert info.value.cause.facets == 2 and info.value.touched == (0,)


def test_parts_that_do_not_touch_warn():
    a = sm.box(name="a")
    b = sm.box(origin=(5, 0, 0), name="b")
    with pytest.warns(DisconnectedWarning, match="share no node"):
        mesh = stitch(a, b)
    assert mesh.n == 16


def test_incompatible_parts_are_rejected():
    quad = sm.quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (1, 1), name="plate")
    with pytest.raises(ValueError, match="cannot stitch 'plate' .quad, dim 2. to 'box'"):
        stitch(quad, sm.box())
    with pytest.raises(TypeError, match="expected a stitchmesh.Mesh"):
        stitch(quad, "box")


def test_frames_join_at_any_node():
    beam = sm.line((0, 0), (2, 0), 4, name="beam")
    column = sm.line((1, 0), (1, 1), 2, name="column")
    frame = stitch(beam, column)
    assert frame.n == 5 + 3 - 1 and frame.m == 6


def test_join_with_an_explicit_coincidence():
    a = sm.quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (2, 2))
    b = sm.quadrilateral([[1, 0], [2, 0], [2, 1], [1, 1]], (2, 2))
    coincidence = find_coincident_nodes(a, b)
    assert coincidence.q == 3
    np.testing.assert_array_equal(coincidence.b_nodes, [0, 3, 6])
    np.testing.assert_array_equal(coincidence.a_nodes, [2, 5, 8])
    mesh = join(a, b, Coincidence(coincidence.a_nodes, coincidence.b_nodes, 0.0))
    # i -> i + n1 - z for b's other nodes: 1 -> 1 + 9 - 1 = 9, 2 -> 10, 4 -> 4 + 9 - 2 = 11
    np.testing.assert_array_equal(mesh.cells[4], [2, 9, 11, 5])


# -- curved interfaces divided differently on their two sides ----------------------------
@pytest.mark.parametrize("extruded", [False, True])
@pytest.mark.parametrize("inner, outer", [(2, 3), (3, 2), (2, 4), (4, 2), (1, 2), (2, 1),
                                          (1, 3), (1, 4), (3, 5), (5, 6)])
def test_a_curved_interface_divided_differently_is_not_stitched(inner, outer, extruded):
    # Two quarter rings sharing the arc r = 2. The chords of an arc divided in two ways
    # lie apart by up to a fifth of their length: coarse divisions went undetected
    # (stitched with hanging nodes) before the check of facets that share a node.
    a = sm.quarter_annulus((1, 1), (2, 2), (inner, 2), name="inner", origin=(0, 0))
    b = sm.quarter_annulus((2, 2), (3, 3), (outer, 2), name="outer", origin=(0, 0))
    if extruded:
        a, b = sm.extrude(a, 1.0, 3), sm.extrude(b, 1.0, 3)
    with pytest.raises(NonConformingInterfaceError, match="'inner' and 'outer' do not conform"):
        stitch(a, b)


@pytest.mark.parametrize("divisions", [1, 2, 5])
def test_a_curved_interface_divided_alike_is_stitched(divisions):
    a = sm.quarter_annulus((1, 1), (2, 2), (divisions, 2), name="inner", order=2, origin=(0, 0))
    b = sm.quarter_annulus((2, 2), (3, 3), (divisions, 3), name="outer", order=2, origin=(0, 0))
    assert stitch(a, b).n == a.n + b.n - (2 * divisions + 1)


def test_the_far_side_of_a_thin_part_is_not_taken_for_a_mismatch():
    # A flat quarter ellipse in one element per block: the arc block's chord and the
    # core's bottom edge face each other across the part, closer than 0.3 of their
    # length; they share no node, so the wide limit does not apply.
    mesh = sm.quarter_ellipse((2.0, 0.25), (1, 1, 1), origin=(0.0, 0.0))
    assert mesh.m == 3


def test_a_coarse_deep_notch_cavity_is_not_taken_for_a_mismatch():
    # Four notched rectangles around a narrow elliptic cavity (0.87 x 4.7) with four
    # chords per quarter: the chords of two neighbours leave a 28-degree wedge at the
    # cavity's ends. It was refused as a mismatch until the wide test asked that the
    # facets also lie along each other (found by a random sweep).
    width, height, radii = 1.9195914062702017, 2.9489041073831945, (0.43486834393593543,
                                                                    2.343074488803006)
    p = sm.notched_rectangle((width, height), radii, (1, 3, 5), grading=1.418539375017731,
                             name="p", notch_x=0.0)
    q = p.mirrored("x", point=(0.0, 0.0)).with_name("q")
    r = p.mirrored("y", point=(0.0, height)).with_name("r")
    s = q.mirrored("y", point=(0.0, height)).with_name("s")
    mesh, _ = compose([p, q, r, s])
    assert mesh.m == 4 * p.m


@pytest.mark.parametrize("degrees, refused", [(10, True), (15, True), (20, False), (30, False),
                                               (60, False)])
def test_a_thin_wedge_next_to_a_shared_node_is_refused(degrees, refused):
    # The documented price of the wider test where parts are joined (README, decisions).
    angle = np.deg2rad(degrees)
    along, across = np.array([np.cos(angle), np.sin(angle)]), np.array([-np.sin(angle),
                                                                        np.cos(angle)])
    a = sm.quadrilateral([(0, -1), (1, -1), (1, 0), (0, 0)], (1, 1), name="a")
    b = sm.quadrilateral([(0, 0), along, along + across, across], (1, 1), name="b")
    if refused:
        with pytest.raises(NonConformingInterfaceError):
            stitch(a, b)
    else:
        with pytest.warns(HingeWarning):  # they share one node
            assert stitch(a, b).n == 7


# -- parts that touch only along a line or at a point -------------------------------------
def test_parts_sharing_an_edge_but_no_face_are_stitched_with_a_hinge_warning():
    a = sm.box((1, 1, 1), (2, 2, 2), origin=(0, 0, 0), name="a")
    b = sm.box((1, 1, 1), (2, 2, 2), origin=(1, 1, 0), name="b")  # touches a along x = y = 1
    with pytest.warns(HingeWarning, match=r"'a' and 'b' share 3 node\(s\) but no face"):
        mesh = stitch(a, b)
    assert mesh.n == a.n + b.n - 3
    with pytest.warns(HingeWarning, match="subarea 2 'b' shares 3 node.* no facet with "
                                          "subarea 1 'a'") as record:
        compose([a, b])
    assert (record[0].message.step, record[0].message.other) == (1, 0)
    assert record[0].message.parts == ("b", "a") and record[0].message.nodes == 3


def test_the_hinge_warning_points_at_the_code_that_called_stitch():
    a = sm.box((1, 1, 1), (2, 2, 2), origin=(0, 0, 0), name="a")
    b = sm.box((1, 1, 1), (2, 2, 2), origin=(1, 1, 0), name="b")
    with pytest.warns(HingeWarning) as record:
        stitch(a, b)
    assert [Path(w.filename).name for w in record] == [Path(__file__).name]


def test_quads_meeting_at_a_corner_warn_and_quads_sharing_a_side_do_not():
    a = sm.quadrilateral([(0, 0), (1, 0), (1, 1), (0, 1)], (2, 2), name="a")
    corner = sm.quadrilateral([(1, 1), (2, 1), (2, 2), (1, 2)], (2, 2), name="corner")
    side = sm.quadrilateral([(1, 0), (2, 0), (2, 1), (1, 1)], (2, 2), name="side")
    with pytest.warns(HingeWarning, match="share 1 node.* but no edge"):
        stitch(a, corner)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert stitch(a, side).n == 9 + 9 - 3


# -- parts that overlap without sharing facets ---------------------------------------------
def unit_square(x, y, size=1.0, divisions=(2, 2), name="q"):
    return sm.quadrilateral([(x, y), (x + size, y), (x + size, y + size), (x, y + size)],
                            divisions, name=name)


@pytest.mark.parametrize("a, b, inner, outer", [
    (sm.box((1, 1, 1), (2, 2, 2), origin=(0, 0, 0), name="a"),
     sm.box((1, 1, 1), (2, 2, 2), origin=(0.3, 0, 0), name="b"), "'b'", "'a'"),
    (sm.box((3, 3, 3), (3, 3, 3), origin=(0, 0, 0), name="a"),  # b wholly inside, no common node
     sm.box((1, 1, 1), (1, 1, 1), origin=(1, 1, 1), name="b"), "'b'", "'a'"),
    (sm.box((1, 1, 1), (1, 1, 1), origin=(1, 1, 1), name="a"),  # a wholly inside b
     sm.box((3, 3, 3), (3, 3, 3), origin=(0, 0, 0), name="b"), "'a'", "'b'"),
    (unit_square(0, 0, name="a"), unit_square(0.5, 0.5, name="b"), "'b'", "'a'"),
    (unit_square(0, 0, name="a"), unit_square(0.3, 0.3, name="b"), "'b'", "'a'"),
    (sm.box((1, 1, 1), (2, 2, 2), origin=(0, 0, 0), name="a", order=2, serendipity=True),
     sm.box((1, 1, 1), (2, 2, 2), origin=(0.3, 0, 0), name="b", order=2, serendipity=True),
     "'b'", "'a'"),
])
def test_parts_that_overlap_without_common_facets_are_refused(a, b, inner, outer):
    # Stitched before (with only a warning), giving overlapping cells.
    with pytest.raises(OverlappingPartsError,
                       match=rf"parts 'a' and 'b' overlap: .* of {inner} lie inside {outer}"):
        stitch(a, b)


def test_parts_side_by_side_or_apart_are_not_taken_for_overlaps():
    with pytest.warns(DisconnectedWarning):
        assert stitch(unit_square(0, 0), unit_square(1.5, 0)).n == 18
    assert stitch(unit_square(0, 0), unit_square(1, 0)).n == 15
    ring = sm.quarter_annulus((1, 1), (3, 3), (4, 2), name="ring", origin=(0, 0))
    core = sm.quarter_ellipse((1, 1), (2, 2, 2), name="core", origin=(0, 0))  # in the ring's hole
    assert stitch(ring, core).n == ring.n + core.n - 5  # the 5 nodes of the arc


# -- facet sets through stitching ------------------------------------------------------------
def test_stitching_removes_glued_facets_from_boundary_sets():
    from stitchmesh.cells import facet_nodes

    a = sm.box(divisions=(2, 2, 2)).with_sets(facet_sets={"glue": sm.box(
        divisions=(2, 2, 2)).facet_sets["xmax"]}, node_sets={"glue": sm.box(
            divisions=(2, 2, 2)).node_sets["xmax"]})
    b = sm.box(origin=(1, 0, 0), divisions=(2, 2, 2)).with_name("b")
    for mesh in (sm.compose([a, b])[0], sm.stitch(a, b)):
        assert len(mesh.facet_sets["xmax"]) == 4 and len(mesh.facet_sets["ymin"]) == 8
        np.testing.assert_array_equal(mesh.node_sets["xmax"], np.flatnonzero(
            mesh.points[:, 0] == 2.0))
        for name, rows in mesh.facet_sets.items():
            np.testing.assert_array_equal(
                np.unique(facet_nodes(mesh.cells, mesh.cell_type, rows)), mesh.node_sets[name])
        # a set wholly on the interface stays a node set (the interface's nodes) only
        assert "glue" not in mesh.facet_sets
        np.testing.assert_array_equal(mesh.node_sets["glue"], np.flatnonzero(
            mesh.points[:, 0] == 1.0))


@pytest.mark.parametrize("folder, sets, name, size", [
    ("examples", {"outside", "fillet", "bolt_hole_1", "xmin"}, "outside", 57),
    ("tests/models_before", {"left", "right", "top", "bottom"}, "left", 51),  # docs/io.md
])
def test_boundary_sets_of_the_bracket_hold_no_interior_node(folder, sets, name, size):
    from stitchmesh.model import build_model, load_model

    mesh = build_model(load_model(Path(__file__).parents[1] / folder / "bracket.toml")).mesh
    on_boundary = np.zeros(mesh.n, dtype=bool)
    on_boundary[mesh.boundary.nodes] = True
    assert sets <= set(mesh.facet_sets)
    for facet_set in mesh.facet_sets:
        assert on_boundary[mesh.node_sets[facet_set]].all(), facet_set
    assert len(mesh.node_sets[name]) == size


def test_join_refuses_a_coincidence_it_did_not_compute_when_it_is_wrong():
    from stitchmesh.errors import ParameterError

    a = sm.quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (2, 2))
    b = sm.quadrilateral([[1, 0], [2, 0], [2, 1], [1, 1]], (2, 2))
    right = find_coincident_nodes(a, b)
    for made_up, words in [
        (Coincidence(np.array([0, 5, 8]), right.b_nodes, right.eps), "do not coincide"),
        (Coincidence(right.a_nodes, right.b_nodes[::-1], right.eps), "increasing"),
        (Coincidence(np.array([2, 2, 8]), right.b_nodes, right.eps), "two partners"),
        (Coincidence(right.a_nodes, np.array([0, 3, 9]), right.eps), "is not a node"),
        (Coincidence(right.a_nodes[:2], right.b_nodes, right.eps), "one length"),
    ]:
        with pytest.raises(ParameterError, match=words) as info:
            join(a, b, made_up)
        assert info.value.field == "coincidence"
    assert join(a, b, right).n == 15
