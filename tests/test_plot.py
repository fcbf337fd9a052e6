"""Pictures: the artists each plot function draws, node-number placement, atomic saves, CLI."""

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import stitchmesh as sm
from stitchmesh import plot
from stitchmesh.cells import cell_type_info
from stitchmesh.cli import main
from stitchmesh.errors import OutputPathError
from stitchmesh.plot import (
    numbering,
    plot_mesh,
    plot_node_sets,
    plot_renumbering,
    plot_sparsity,
    save_figure,
)
from stitchmesh.plot.common import projected_points
from stitchmesh.topology import boundary_facets, boundary_nodes, node_adjacency

matplotlib = pytest.importorskip("matplotlib")  # in the test extra: present in CI

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
ROOT = Path(__file__).parents[1]


# -- meshes ---------------------------------------------------------------------------
def rectangle(nx=4, ny=3, name="plate"):
    return sm.quadrilateral([(0, 0), (2, 0), (2, 1.5), (0, 1.5)], (nx, ny), name=name)


def two_subareas():
    """A quarter ellipse inside a quarter elliptic ring: 51 nodes, two cell sets."""
    ellipse = sm.quarter_ellipse((2.0, 1.5), (3, 3, 2), name="ellipse", origin=(0, 0))
    ring = sm.quarter_annulus((2.0, 1.5), (3.5, 2.8), (6, 3), name="ring", origin=(0, 0))
    mesh, _ = sm.compose([ellipse, ring])
    return mesh


def permuted(mesh, seed=0):
    """`mesh` with its nodes in a random order: new node k is old node perm[k]."""
    perm = np.random.default_rng(seed).permutation(mesh.n)
    new_of_old = np.argsort(perm)
    return sm.Mesh(mesh.points[perm], new_of_old[mesh.cells], mesh.cell_type,
                   {k: new_of_old[v] for k, v in mesh.node_sets.items()},
                   dict(mesh.cell_sets), mesh.name)


def bandwidth(mesh):
    return int((mesh.cells.max(axis=1) - mesh.cells.min(axis=1)).max())


def labelled(ax, label):
    found = [a for a in [*ax.collections, *ax.lines] if a.get_label() == label]
    assert len(found) == 1, f"expected one artist labelled {label!r}, got {len(found)}"
    return found[0]


def legend_labels(ax):
    legend = ax.get_legend()
    return [] if legend is None else [t.get_text() for t in legend.get_texts()]


# -- plot_mesh in 2D --------------------------------------------------------------------
def test_numbers_label_every_node_once():
    mesh = rectangle()
    ax = plot_mesh(mesh, numbers=True)
    assert isinstance(ax, matplotlib.axes.Axes)
    assert len(ax.texts) == mesh.n
    assert sorted(int(t.get_text()) for t in ax.texts) == list(range(mesh.n))
    # each number is offset from its node, which it names
    for text in ax.texts:
        k = int(text.get_text())
        np.testing.assert_allclose(text.xy, mesh.points[k])
        assert np.hypot(*text.xyann) > 1.0  # points
    assert len(labelled(ax, "cells").get_paths()) == mesh.m
    assert len(labelled(ax, "nodes").get_xdata()) == mesh.n


def test_number_base_one_is_the_papers_numbering():
    mesh = rectangle(2, 2)
    ax = plot_mesh(mesh, numbers=True, number_base=1)
    assert sorted(int(t.get_text()) for t in ax.texts) == list(range(1, mesh.n + 1))


def test_numbers_automatic_below_the_threshold_and_off_on_request():
    small = rectangle(4, 3)  # 20 nodes
    large = rectangle(14, 12)  # 195 nodes
    assert small.n <= plot.AUTO_NUMBERS_MAX_NODES < large.n
    assert len(plot_mesh(small).texts) == small.n
    assert len(plot_mesh(large).texts) == 0
    assert len(plot_mesh(small, numbers=False).texts) == 0
    assert len(plot_mesh(large, numbers=True).texts) == large.n


def cavity_plate():
    """A plate with an elliptic cavity from four corner-notched rectangles (112 nodes)."""
    width, height, radii, divisions = 3.0, 2.0, (1.2, 0.8), (4, 3, 3)
    lower_left = sm.notched_rectangle((width, height), radii, divisions, notch_x=width)
    lower_right = sm.notched_rectangle((width, height), radii, divisions, origin=(width, 0.0),
                                       notch_x=0.0)
    mesh, _ = sm.compose([lower_left, lower_right,
                          lower_left.mirrored("y", point=(0.0, height)),
                          lower_left.rotated(180.0, center=(width, height))])
    return mesh


def notched(order=2, serendipity=True, name="notched"):
    """A rectangle with an elliptic notch: 61 nodes (quad8), 75 (quad9), 33 (quad)."""
    return sm.notched_rectangle((3.0, 2.0), (1.2, 0.9), (3, 2, 2), order=order,
                                serendipity=serendipity, name=name)


@pytest.mark.parametrize("mesh", [rectangle(6, 4), two_subareas(), cavity_plate(), notched(),
                                  notched(serendipity=False)],
                         ids=["grid", "stitched", "cavity", "quad8", "quad9"])
def test_numbers_neither_overlap_nor_cover_nodes_nor_lie_on_edges(mesh):
    ax = plot_mesh(mesh, numbers=True)
    figure = ax.get_figure()
    figure.draw_without_rendering()
    renderer = figure.canvas.get_renderer()
    boxes = np.array([t.get_window_extent(renderer).extents for t in ax.texts])  # x0 y0 x1 y1
    shrink = 0.5  # pixels of tolerance for antialiased glyph edges
    x0, y0, x1, y1 = (boxes[:, k] for k in range(4))
    overlap = ((x0[:, None] + shrink < x1[None, :]) & (x0[None, :] + shrink < x1[:, None])
               & (y0[:, None] + shrink < y1[None, :]) & (y0[None, :] + shrink < y1[:, None]))
    np.fill_diagonal(overlap, False)
    assert not overlap.any(), f"{overlap.sum() // 2} pairs of node numbers overlap"
    nodes = ax.transData.transform(mesh.points)
    covered = ((nodes[None, :, 0] > x0[:, None] + shrink) & (nodes[None, :, 0] < x1[:, None])
               & (nodes[None, :, 1] > y0[:, None] + shrink) & (nodes[None, :, 1] < y1[:, None]))
    assert not covered.any(), "a node number covers a node"
    # the drawn pieces of the edges: corner to corner, or corner to mid node
    segments = cell_type_info(mesh.cell_type).segments
    edges = np.unique(np.sort(mesh.cells[:, segments].reshape(-1, 2), axis=1), axis=0)
    t = np.linspace(0.0, 1.0, 25)[:, None, None]
    samples = ((1 - t) * nodes[edges[:, 0]] + t * nodes[edges[:, 1]]).reshape(-1, 2)
    pad = 1.5  # pixels: the white halo around the digits may touch an edge
    crossed = ((samples[None, :, 0] > x0[:, None] + pad) & (samples[None, :, 0] < x1[:, None] - pad)
               & (samples[None, :, 1] > y0[:, None] + pad)
               & (samples[None, :, 1] < y1[:, None] - pad))
    assert crossed.any(axis=1).sum() == 0, (
        f"{crossed.any(axis=1).sum()} node numbers lie on an edge")
    sizes = np.array([t.get_fontsize() for t in ax.texts])
    assert sizes.min() >= 5.0  # readable at 150 dpi


def test_font_size_follows_the_edges_on_screen():
    from matplotlib.figure import Figure

    sizes = []
    for divisions in [(3, 2), (12, 10)]:
        ax = Figure(figsize=(4, 3)).add_subplot()
        plot_mesh(rectangle(*divisions), ax=ax, numbers=True)
        sizes.append(max(t.get_fontsize() for t in ax.texts))
    assert sizes[1] < sizes[0]


def test_subareas_are_coloured_by_cell_set_with_a_legend():
    mesh = two_subareas()
    ax = plot_mesh(mesh)
    faces = labelled(ax, "cells").get_facecolors()
    assert len(faces) == mesh.m
    ellipse, ring = mesh.cell_sets["ellipse"], mesh.cell_sets["ring"]
    assert len(np.unique(faces[ellipse], axis=0)) == 1
    assert len(np.unique(faces[ring], axis=0)) == 1
    assert not np.allclose(faces[ellipse[0]], faces[ring[0]])
    assert legend_labels(ax) == ["ellipse", "ring"]
    assert ax.get_aspect() == 1.0


def test_overlapping_cell_sets_colour_by_the_smallest():
    mesh = rectangle(4, 2).with_sets(cell_sets={"all": np.arange(8), "corner": [0]})
    faces = labelled(plot_mesh(mesh, legend=True), "cells").get_facecolors()
    assert not np.allclose(faces[0], faces[1])
    assert len(np.unique(faces[1:], axis=0)) == 1


def test_mesh_without_cell_sets_is_grey():
    plain = rectangle()
    plain = sm.Mesh(plain.points, plain.cells, plain.cell_type)
    ax = plot_mesh(plain, numbers=False)
    faces = labelled(ax, "cells").get_facecolors()
    np.testing.assert_allclose(faces[:, :3], 0.8)
    assert ax.get_legend() is None


def test_single_cell_set_has_no_legend_unless_asked():
    assert plot_mesh(rectangle()).get_legend() is None
    assert legend_labels(plot_mesh(rectangle(), legend=True)) == ["plate"]


def test_quality_colouring_adds_a_colour_bar():
    ax = plot_mesh(two_subareas(), color_by="quality")
    assert len(ax.get_figure().axes) == 2
    values = labelled(ax, "cells").get_array()
    assert values.shape == (two_subareas().m,) and 0 < values.min() <= values.max() <= 1 + 1e-12


def test_draws_into_a_given_axes():
    from matplotlib.figure import Figure

    figure = Figure()
    ax = figure.add_subplot()
    assert plot_mesh(rectangle(), ax=ax) is ax
    with pytest.raises(ValueError, match="3D Axes"):
        plot_mesh(sm.box(divisions=(1, 1, 1)), ax=ax)
    ax3d = figure.add_subplot(projection="3d")
    with pytest.raises(ValueError, match="2D Axes"):
        plot_mesh(rectangle(), ax=ax3d)


@pytest.mark.parametrize("kwargs, message", [
    ({"color_by": "colour"}, "color_by"),
    ({"color_by": "quality", "mesh": sm.line((0, 0), (1, 0), 3)}, "color_by"),
    ({"mesh": "not a mesh"}, "Mesh"),
])
def test_bad_arguments_are_named(kwargs, message):
    mesh = kwargs.pop("mesh", rectangle())
    with pytest.raises((ValueError, TypeError), match=message):
        plot_mesh(mesh, **kwargs)


# -- plot_mesh in 1D and 3D ---------------------------------------------------------------
@pytest.mark.parametrize("dim", [1, 2])
def test_line_mesh_draws_bars_and_nodes(dim):
    corners = [(0.0,), (1.0,), (2.0,)] if dim == 1 else [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)]
    mesh = sm.polyline(corners, [3, 2])
    ax = plot_mesh(mesh)
    assert len(labelled(ax, "edges").get_segments()) == mesh.m
    assert len(labelled(ax, "nodes").get_xdata()) == mesh.n
    assert len(ax.texts) == mesh.n


def test_line_mesh_in_space_is_3d():
    mesh = sm.polyline([(0, 0, 0), (1, 0, 0), (1, 1, 1)], [3, 2])
    ax = plot_mesh(mesh)
    assert ax.name == "3d"
    assert len(labelled(ax, "nodes").get_offsets()) == mesh.n


def front_nodes(mesh):
    """The nodes of a box on its faces the default view sees: x = max, y = min, z = max."""
    lower, upper = mesh.bounding_box
    x, y, z = mesh.points.T
    return np.flatnonzero(np.isclose(x, upper[0]) | np.isclose(y, lower[1])
                          | np.isclose(z, upper[2]))


def drawn_faces(ax):
    faces = labelled(ax, "boundary faces")
    ax.get_figure().draw_without_rendering()  # projects the 3D polygons
    return faces, [path.vertices for path in faces.get_paths()]


@pytest.mark.parametrize("mesh, faces", [
    (sm.box((3.0, 2.0, 1.0), (3, 3, 3), origin=(0, 0, 0)), 27),
    (sm.box((3.0, 2.0, 1.0), (3, 3, 3), origin=(0, 0, 0), order=2, serendipity=True), 27),
], ids=["box", "hexahedron20 box"])
def test_3d_shows_the_visible_boundary_faces_shaded_with_their_edges(mesh, faces):
    ax = plot_mesh(mesh)
    assert ax.name == "3d"
    collection, polygons = drawn_faces(ax)
    assert len(polygons) == faces  # the three faces towards the viewer: 3 x 9
    assert all(len(p) == 4 * cell_type_info(mesh.cell_type).order + 1 for p in polygons)
    assert collection.get_linewidths().min() > 0  # each face with its edges
    assert len(np.unique(collection.get_facecolor().round(3), axis=0)) == 3  # three lights
    shown = labelled(ax, "boundary nodes").get_offsets()
    mids = ([] if cell_type_info(mesh.cell_type).order == 1
            else labelled(ax, "boundary mid nodes").get_offsets())
    assert len(shown) + len(mids) == len(front_nodes(mesh))
    assert len(ax.texts) == 0  # no numbers in 3D unless asked
    extent = np.ptp(mesh.points, axis=0)
    np.testing.assert_allclose(ax.get_box_aspect() / ax.get_box_aspect()[0],
                               extent / extent[0], rtol=1e-6)


@pytest.mark.parametrize("azim", [-58.0, 30.0, 150.0])
def test_3d_hides_the_faces_and_nodes_behind_others(azim):
    # a cavity inside a box: its faces that face the viewer are behind the box's faces
    mesh = sm.box_with_spherical_cavity((2.0, 2.0, 2.0), 0.6, (4, 3))
    ax = plot_mesh(mesh, numbers=True, azim=azim)
    _, polygons = drawn_faces(ax)
    outer = np.flatnonzero(np.isclose(np.abs(mesh.points - 1.0).max(axis=1), 1.0))
    shown = {int(t.get_text()) for t in ax.texts}
    assert shown and shown <= set(outer.tolist())  # no node of the cavity
    towards = np.array([np.cos(np.deg2rad(22.0)) * np.cos(np.deg2rad(azim)),
                        np.cos(np.deg2rad(22.0)) * np.sin(np.deg2rad(azim)),
                        np.sin(np.deg2rad(22.0))])
    # the box's faces towards the viewer, and all their nodes, are shown; nothing else
    facing = np.zeros(mesh.n, dtype=bool)
    for axis in range(3):
        facing |= np.isclose(mesh.points[:, axis], 2.0 if towards[axis] > 0 else 0.0)
    assert shown == set(np.flatnonzero(facing).tolist())
    facets, _ = boundary_facets(mesh)
    assert len(polygons) == facing[facets].all(axis=1).sum()


def test_3d_numbers_on_request_label_the_visible_nodes():
    mesh = sm.box(divisions=(2, 2, 2))
    ax = plot_mesh(mesh, numbers=True)
    assert sorted(int(t.get_text()) for t in ax.texts) == front_nodes(mesh).tolist()


def test_3d_numbers_do_not_grow_the_picture(tmp_path):
    from PIL import Image

    mesh = sm.box((2.0, 1.0, 1.0), (6, 3, 3), origin=(0, 0, 0))
    sizes = []
    for numbers in (False, True):
        path = save_figure(plot_mesh(mesh, numbers=numbers), tmp_path / f"{numbers}.png")
        with Image.open(path) as image:
            sizes.append(image.size)
    (width, height), (numbered_width, numbered_height) = sizes
    assert numbered_width <= 1.2 * width and numbered_height <= 1.2 * height


def test_3d_composition_legend_names_each_subarea():
    notched = sm.box_with_spherical_notch((1, 1, 1), 0.5, (2, 2), name="notched")
    plain = sm.box((1, 1, 1), (2, 2, 2), origin=(1, 0, 0), name="plain")
    mesh, _ = sm.compose([notched, plain])
    assert legend_labels(plot_mesh(mesh)) == ["notched", "plain"]


# -- renumbering and sparsity -----------------------------------------------------------
def test_plot_renumbering_two_panels_with_bandwidths():
    after = two_subareas()
    before = permuted(after)
    figure = plot_renumbering(before, after)
    left, right = figure.axes
    assert left.get_title() == f"before: bandwidth {bandwidth(before)}"
    assert right.get_title() == f"after: bandwidth {bandwidth(after)}"
    assert len(left.texts) == len(right.texts) == after.n
    # the numbers are those of each numbering: node at the same place, its own number
    place = {tuple(np.round(after.points[int(t.get_text())], 9)): t.get_text() for t in right.texts}
    assert {tuple(np.round(before.points[int(t.get_text())], 9)) for t in left.texts} == set(place)
    assert [t.get_text() for t in figure.legends[0].get_texts()] == ["ellipse", "ring"]


def test_plot_renumbering_uses_renumber_when_after_is_missing():
    renumber = pytest.importorskip("stitchmesh.renumber")
    mesh = permuted(rectangle(5, 4))
    figure = plot_renumbering(mesh)
    expected = renumber.renumber(mesh).bandwidth_after
    assert figure.axes[1].get_title() == f"after: bandwidth {expected}"
    assert sm.bandwidth(mesh) == bandwidth(mesh)  # stitchmesh.metrics's


@pytest.mark.parametrize("mesh", [
    two_subareas(), sm.box(divisions=(3, 2, 2)), notched(),
    sm.box(divisions=(2, 2, 1), order=2, serendipity=True),
], ids=["2D", "3D", "quad8", "hexahedron20"])
def test_plot_renumbering_without_numbers_colours_the_nodes_by_number(mesh):
    before = permuted(mesh)
    figure = plot_renumbering(before, mesh, numbers=False)
    *panels, colour_bar = figure.axes
    assert colour_bar.get_ylabel() == "node number"
    for ax, drawn in zip(panels, (before, mesh), strict=True):
        shown = np.arange(drawn.n) if drawn.dim == 2 else front_nodes(drawn)
        assert len(ax.texts) == 0
        dots = labelled(ax, "node numbers")
        np.testing.assert_array_equal(dots.get_array(), shown)
        assert len(dots.get_offsets()) == len(shown)
        assert dots.get_clim() == (0, mesh.n - 1)
        # mid nodes are smaller dots (a 3D scatter sorts its sizes by depth: count them)
        sizes = np.broadcast_to(dots.get_sizes(), (len(shown),))
        corner = np.isin(shown, drawn.cells[:, :cell_type_info(drawn.cell_type).corners])
        assert (sizes < sizes.max()).sum() == (~corner).sum()
        assert len(np.unique(sizes)) == (1 if corner.all() else 2)
        # the black dots of plot_mesh are hidden
        hidden = [a for a in [*ax.collections, *ax.lines] if "nodes" in a.get_label()
                  and a.get_label() != "node numbers"]
        assert not any(a.get_visible() for a in hidden)


def test_3d_title_sits_just_above_the_drawn_box():
    mesh = sm.box((4.0, 2.0, 1.0), (4, 2, 1), origin=(0, 0, 0))
    ax = plot_mesh(mesh, title="a long flat box")
    figure = ax.get_figure()
    figure.draw_without_rendering()
    title = ax.title.get_window_extent(figure.canvas.get_renderer())
    top = ax.transData.transform(projected_points(ax))[:, 1].max()
    assert top <= title.y0 <= top + 0.08 * ax.bbox.height


def test_plot_renumbering_rejects_different_meshes():
    with pytest.raises(ValueError, match="after: expected a renumbering"):
        plot_renumbering(rectangle(4, 3), rectangle(3, 3))


@pytest.mark.parametrize("after", [sm.box(divisions=(3, 2, 2)), notched(),
                                   sm.box(divisions=(2, 1, 1), order=2)],
                         ids=["hexahedron", "quad8", "hexahedron27"])
def test_plot_sparsity_marks_every_node_pair_sharing_a_cell(after):
    before = permuted(after)
    figure = plot_sparsity(before, after)
    assert len(figure.axes) == 2
    for ax, mesh, label in zip(figure.axes, (before, after), ("before", "after"), strict=True):
        assert ax.get_title().startswith(f"{label}: bandwidth {bandwidth(mesh)}\n")
        spy = ax.lines[0]
        rows, cols = np.asarray(spy.get_ydata()), np.asarray(spy.get_xdata())
        pattern = node_adjacency(mesh).tocoo()
        expected = {*zip(pattern.row.tolist(), pattern.col.tolist(), strict=True),
                    *((i, i) for i in range(mesh.n))}
        found = zip(rows.astype(int).tolist(), cols.astype(int).tolist(), strict=True)
        assert set(found) == expected


def test_plot_sparsity_of_a_large_mesh_is_an_image(monkeypatch):
    monkeypatch.setattr(numbering, "SPY_MAX_NODES", 10)  # where it is read
    mesh = sm.box(divisions=(4, 4, 4))
    figure = plot_sparsity(permuted(mesh), mesh)
    assert all(len(ax.images) == 1 for ax in figure.axes)


# -- plot_node_sets ---------------------------------------------------------------------
@pytest.mark.parametrize("mesh", [rectangle(), sm.box(divisions=(2, 2, 2)), notched(),
                                  sm.box(divisions=(2, 1, 1), order=2, serendipity=True)],
                         ids=["2D", "3D", "quad8", "hexahedron20"])
def test_plot_node_sets_one_marker_per_member(mesh):
    ax = plot_node_sets(mesh)
    names = list(mesh.node_sets)
    assert legend_labels(ax) == [f"{k} ({mesh.node_sets[k].size})" for k in names]
    for name in names:
        scatter = labelled(ax, f"{name} ({mesh.node_sets[name].size})")
        assert len(scatter.get_offsets()) == mesh.node_sets[name].size


def test_plot_node_sets_subset_and_unknown_name():
    ax = plot_node_sets(rectangle(), sets=["left"])
    assert legend_labels(ax) == ["left (4)"]
    with pytest.raises(ValueError, match=r"sets: \['nowhere'\]"):
        plot_node_sets(rectangle(), sets=["nowhere"])


# -- cells with mid nodes ---------------------------------------------------------------
def crossing(p, q, r, s):
    """True where segments p-q and r-s (arrays (..., 2)) cross at a point inside both."""
    def side(a, b, c):
        return np.sign((b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1])
                       - (b[..., 1] - a[..., 1]) * (c[..., 0] - a[..., 0]))
    return ((side(p, q, r) * side(p, q, s) < 0) & (side(r, s, p) * side(r, s, q) < 0))


def self_intersecting(polygons):
    """(m,) bool: polygons (m, k, 2) two of whose non-adjacent sides cross."""
    k = polygons.shape[1]
    ends = np.roll(polygons, -1, axis=1)
    found = np.zeros(len(polygons), dtype=bool)
    for i in range(k):
        for j in range(i + 2, k):
            if (j + 1) % k == i:
                continue
            found |= crossing(polygons[:, i], ends[:, i], polygons[:, j], ends[:, j])
    return found


def bent_quad8():
    """Two quad8 cells whose mid nodes are off the chords (a curved shared side)."""
    mesh = sm.quadrilateral([(0, 0), (2, 0), (2, 1), (0, 1)], (2, 1), order=2, serendipity=True)
    points = mesh.points.copy()
    shared = np.intersect1d(mesh.cells[0, 4:], mesh.cells[1, 4:])  # the mid node of x = 1
    points[shared, 0] += 0.2
    return sm.Mesh(points, mesh.cells, mesh.cell_type)


@pytest.mark.parametrize("mesh", [notched(), notched(serendipity=False), bent_quad8()],
                         ids=["quad8", "quad9", "bent quad8"])
def test_cells_are_polygons_through_their_mid_nodes(mesh):
    info = cell_type_info(mesh.cell_type)
    polygons = [path.vertices for path in labelled(plot_mesh(mesh), "cells").get_paths()]
    assert len(polygons) == mesh.m
    # a closed path: its vertices, then the first again
    assert {len(vertices) for vertices in polygons} <= {len(info.outline), len(info.outline) + 1}
    drawn = np.array([vertices[: len(info.outline)] for vertices in polygons])
    np.testing.assert_allclose(drawn, mesh.points[mesh.cells[:, info.outline]])
    assert not self_intersecting(drawn).any()
    # the cells' nodes in their own order do make crossed polygons: the test can fail
    assert self_intersecting(mesh.points[mesh.cells[:, :8]]).all()


@pytest.mark.parametrize("mesh", [notched(), notched(serendipity=False), bent_quad8(),
                                  sm.polyline([(0, 0), (1, 0), (1, 1)], [3, 2], order=2)],
                         ids=["quad8", "quad9", "bent quad8", "line3"])
def test_edges_are_drawn_through_their_mid_nodes(mesh):
    info = cell_type_info(mesh.cell_type)
    segments = labelled(plot_mesh(mesh, numbers=False), "edges").get_segments()
    pieces = {tuple(sorted(map(int, cell[list(pair)]))) for cell in mesh.cells
              for pair in info.segments}
    assert len(segments) == len(pieces) == 2 * len({tuple(sorted(map(int, cell[list(pair)])))
                                                   for cell in mesh.cells for pair in info.edges})
    corner = np.isin(np.arange(mesh.n), mesh.cells[:, : info.corners])
    index = {tuple(np.round(p, 12)): k for k, p in enumerate(mesh.points)}
    drawn = {tuple(sorted(index[tuple(np.round(end, 12))] for end in segment))
             for segment in segments}
    assert drawn == pieces
    # every piece joins a corner to a mid node: no chord between two corners
    assert all(corner[a] != corner[b] for a, b in drawn)


def test_mid_nodes_are_smaller_dots_and_numbered():
    mesh = notched()
    ax = plot_mesh(mesh, numbers=True)
    corner = np.isin(np.arange(mesh.n), mesh.cells[:, :4])
    corners, mids = labelled(ax, "nodes"), labelled(ax, "mid nodes")
    np.testing.assert_array_equal(corners.get_xdata(), mesh.points[corner, 0])
    np.testing.assert_array_equal(mids.get_xdata(), mesh.points[~corner, 0])
    assert mids.get_markersize() < corners.get_markersize()
    assert sorted(int(t.get_text()) for t in ax.texts) == list(range(mesh.n))
    # shown without numbers too: they are what tells a quadratic mesh from a finer linear one
    ax = plot_mesh(mesh, numbers=False)
    assert len(labelled(ax, "mid nodes").get_xdata()) == (~corner).sum()
    assert len(ax.texts) == 0


def test_quad9_centres_are_numbered_inside_their_cells():
    mesh = notched(serendipity=False)
    ax = plot_mesh(mesh, numbers=True)
    ax.get_figure().draw_without_rendering()
    renderer = ax.get_figure().canvas.get_renderer()
    from matplotlib.path import Path as Polygon

    outline = cell_type_info("quad9").outline
    for cell in mesh.cells:
        text = next(t for t in ax.texts if t.get_text() == str(cell[8]))
        box = text.get_window_extent(renderer)
        centre = ax.transData.inverted().transform(
            [[0.5 * (box.x0 + box.x1), 0.5 * (box.y0 + box.y1)]])[0]
        assert Polygon(mesh.points[cell[outline]]).contains_point(centre)


def test_quality_colouring_of_curved_cells():
    mesh = notched()
    values = labelled(plot_mesh(mesh, color_by="quality"), "cells").get_array()
    from stitchmesh.quality import scaled_jacobians

    np.testing.assert_allclose(values, scaled_jacobians(mesh.points, mesh.cells, "quad8"))
    flat = sm.Mesh(np.column_stack([mesh.points, np.zeros(mesh.n)]), mesh.cells, "quad8")
    with pytest.raises(ValueError, match="quad8.*3D space"):
        plot_mesh(flat, color_by="quality")


@pytest.mark.parametrize("order_one, order_two", [
    (sm.box(divisions=(3, 2, 2)), sm.box(divisions=(3, 2, 2), order=2, serendipity=True)),
    (sm.box_with_spherical_notch((1, 1, 1), 0.5, (2, 2)),
     sm.box_with_spherical_notch((1, 1, 1), 0.5, (2, 2), order=2, serendipity=True)),
    (sm.box(divisions=(2, 2, 1)), sm.box(divisions=(2, 2, 1), order=2)),
], ids=["hexahedron20 box", "hexahedron20 notched box", "hexahedron27 box"])
def test_3d_faces_of_cells_with_mid_nodes(order_one, order_two):
    linear = plot_mesh(order_one)
    quadratic = plot_mesh(order_two, color_by="quality")
    _, straight = drawn_faces(linear)
    _, curved = drawn_faces(quadratic)
    assert len(straight) == len(curved)  # the same faces, each through its mid nodes
    assert {len(p) for p in straight} == {5} and {len(p) for p in curved} == {9}
    corners = labelled(quadratic, "boundary nodes")
    mids = labelled(quadratic, "boundary mid nodes")
    assert len(corners.get_offsets()) == len(labelled(linear, "boundary nodes").get_offsets())
    assert mids.get_sizes().max() < corners.get_sizes().min()
    ax = plot_mesh(order_two, numbers=True)
    numbered = sorted(int(t.get_text()) for t in ax.texts)
    assert len(numbered) == len(corners.get_offsets()) + len(mids.get_offsets())
    assert set(numbered) <= set(boundary_nodes(order_two).tolist())


@pytest.mark.parametrize("mesh, name", [
    (notched(), "notched.vtu"),
    (sm.box_with_spherical_notch((1, 1, 1), 0.5, (2, 2), order=2, serendipity=True), "h20.inp"),
    (sm.polyline([(0, 0), (1, 0), (1, 1)], [3, 2], order=2), "frame.msh"),
], ids=["quad8", "hexahedron20", "line3"])
def test_cli_draws_a_quadratic_mesh_file(tmp_path, capsys, mesh, name):
    from stitchmesh.io import write

    source = tmp_path / name
    write(mesh, source)
    output = tmp_path / "picture.png"
    for options in ([], ["--numbers"], ["--renumbering"], ["--sparsity"], ["--node-sets"],
                    ["--color-by", "quality"]):
        output.unlink(missing_ok=True)
        expected = 2 if mesh.cell_type == "line3" and "quality" in options else 0
        assert main(["plot", str(source), "-o", str(output), *options]) == expected
        assert output.exists() == (expected == 0)
        if expected:
            assert "'quality' needs quad cells" in capsys.readouterr().err
        else:
            assert output.read_bytes().startswith(PNG_SIGNATURE)
    capsys.readouterr()


# -- save_figure ------------------------------------------------------------------------
@pytest.mark.parametrize("suffix, magic", [(".png", PNG_SIGNATURE), (".svg", b"<?xml"),
                                           (".pdf", b"%PDF")])
def test_save_figure_formats(tmp_path, suffix, magic):
    path = tmp_path / f"mesh{suffix}"
    assert save_figure(plot_mesh(rectangle(2, 2)), path) == path  # an Axes is accepted
    assert path.read_bytes().startswith(magic)
    assert [p.name for p in tmp_path.iterdir()] == [path.name]


def test_save_figure_palette_png_is_smaller(tmp_path):
    from PIL import Image

    figure = plot_mesh(two_subareas()).get_figure()
    full, palette = tmp_path / "full.png", tmp_path / "palette.png"
    save_figure(figure, full)
    save_figure(figure, palette, colors=256)
    with Image.open(palette) as image:
        assert image.mode == "P"
    assert palette.stat().st_size < full.stat().st_size
    with pytest.raises(ValueError, match="colors"):
        save_figure(figure, tmp_path / "x.svg", colors=16)


def test_save_figure_3d_is_trimmed_to_its_content(tmp_path):
    from PIL import Image

    mesh = sm.box((4.0, 1.0, 0.5), (8, 2, 1), origin=(0, 0, 0))  # long and flat
    path = save_figure(plot_mesh(mesh, legend=False), tmp_path / "flat.png")
    with Image.open(path) as image:
        width, height = image.size
        pixels = np.asarray(image.convert("L"))
    assert height < 0.75 * width
    ink = np.flatnonzero((pixels < 200).any(axis=1))
    assert ink[0] < 0.1 * height and ink[-1] > 0.85 * height  # no wide empty bands


def test_save_figure_rejects_bad_paths(tmp_path):
    figure = plot_mesh(rectangle(2, 2)).get_figure()
    with pytest.raises(ValueError, match=r"\.gif"):
        save_figure(figure, tmp_path / "mesh.gif")
    with pytest.raises(OutputPathError, match="does not exist"):
        save_figure(figure, tmp_path / "missing" / "mesh.png")
    assert list(tmp_path.iterdir()) == []


def test_failed_save_leaves_the_old_file_and_no_temporary(tmp_path, monkeypatch):
    path = tmp_path / "mesh.png"
    path.write_bytes(b"old picture")
    figure = plot_mesh(rectangle(2, 2)).get_figure()

    def broken(stream, **kwargs):
        stream.write(b"half a picture")
        raise RuntimeError("disk full")

    monkeypatch.setattr(figure, "savefig", broken)
    with pytest.raises(RuntimeError, match="disk full"):
        save_figure(figure, path)
    assert path.read_bytes() == b"old picture"
    assert [p.name for p in tmp_path.iterdir()] == ["mesh.png"]


# -- matplotlib is optional -------------------------------------------------------------
def test_missing_matplotlib_says_how_to_install(monkeypatch, tmp_path, capsys):
    from stitchmesh.errors import MissingPackageError
    from stitchmesh.io import write

    monkeypatch.setitem(sys.modules, "matplotlib", None)
    with pytest.raises(MissingPackageError, match=r"pip install 'stitchmesh\[plot\]'"):
        plot_mesh(rectangle())
    write(rectangle(), tmp_path / "in.vtu")
    monkeypatch.chdir(tmp_path)
    assert main(["plot", "in.vtu", "-o", "out.png"]) == 2
    assert capsys.readouterr().err == ("stitchmesh plot: error: plotting needs matplotlib: "
                                       "pip install 'stitchmesh[plot]'\n")
    assert main(["plot", "missing.vtu", "-o", "out.png"]) == 2  # the input is checked first
    assert "missing.vtu" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.vtu"]


def test_importing_stitchmesh_does_not_import_matplotlib():
    code = ("import sys, stitchmesh, stitchmesh.plot, stitchmesh.cli; "
            "sys.exit('matplotlib' in sys.modules)")
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0


# -- the command line ---------------------------------------------------------------------
@pytest.fixture
def mesh_files(tmp_path):
    from stitchmesh.io import write

    files = {"2d": tmp_path / "ellipse.vtu", "3d": tmp_path / "notched.vtu"}
    write(two_subareas(), files["2d"])
    write(sm.box_with_spherical_notch((1, 1, 1), 0.5, (3, 2)), files["3d"])
    return files


@pytest.mark.parametrize("kind, options", [
    ("2d", []), ("2d", ["--numbers"]), ("2d", ["--no-numbers", "--color-by", "quality"]),
    ("2d", ["--sparsity"]), ("2d", ["--renumbering"]), ("2d", ["--node-sets"]), ("3d", []),
    ("3d", ["--sparsity"]),
])
def test_cli_writes_a_png(mesh_files, tmp_path, capsys, kind, options):
    output = tmp_path / "picture.png"
    assert main(["plot", str(mesh_files[kind]), "-o", str(output), *options]) == 0
    data = output.read_bytes()
    assert data.startswith(PNG_SIGNATURE) and len(data) > 1000
    assert f"wrote {output}" in capsys.readouterr().out


def test_cli_plots_a_model_file_before_and_after_renumbering(monkeypatch, tmp_path):
    from stitchmesh.model import build_model, load_model

    model = ROOT / "examples" / "paper_example1.toml"
    built = build_model(load_model(model))
    calls = []

    def recorder(before, after, *args, **kwargs):
        calls.append((before, after))
        return plot_mesh(before).get_figure()

    monkeypatch.setattr(plot, "plot_sparsity", recorder)
    output = tmp_path / "model.png"
    assert main(["plot", str(model), "-o", str(output), "--sparsity"]) == 0
    (before, after), = calls
    assert bandwidth(before) == bandwidth(built.composed) > bandwidth(after)
    np.testing.assert_array_equal(after.cells, built.mesh.cells)
    assert output.read_bytes().startswith(PNG_SIGNATURE)


def test_cli_model_file_errors_exit_2(tmp_path, capsys):
    model = tmp_path / "bad.toml"
    model.write_text('[model]\nname = "bad"\n\n[[subarea]]\nshape = "hexagon"\n')
    assert main(["plot", str(model), "-o", str(tmp_path / "bad.png")]) == 2
    assert "hexagon" in capsys.readouterr().err
    assert not (tmp_path / "bad.png").exists()


def test_installed_executable_writes_a_png(mesh_files, tmp_path):
    output = tmp_path / "exe.png"
    result = subprocess.run([sys.executable, "-m", "stitchmesh.cli", "plot",
                             str(mesh_files["2d"]), "-o", str(output)],
                            capture_output=True, text=True, check=False)
    assert result.returncode == 0, result.stderr
    assert output.read_bytes().startswith(PNG_SIGNATURE)


@pytest.mark.parametrize("arguments, message", [
    (["-o", "{tmp}/picture.gif"], "expected a .png, .svg or .pdf"),
    (["-o", "{tmp}/missing/picture.png"], "does not exist"),
])
def test_cli_bad_output_exits_2_and_writes_nothing(mesh_files, tmp_path, capsys, arguments,
                                                   message):
    arguments = [a.format(tmp=tmp_path) for a in arguments]
    before = sorted(tmp_path.iterdir())
    assert main(["plot", str(mesh_files["2d"]), *arguments]) == 2
    error = capsys.readouterr().err
    assert error.startswith("stitchmesh plot: error:") and message in error
    assert error.count("\n") == 1
    assert sorted(tmp_path.iterdir()) == before


def test_cli_missing_input_exits_2(tmp_path, capsys):
    assert main(["plot", str(tmp_path / "nothing.vtu"), "-o", str(tmp_path / "p.png")]) == 2
    assert "nothing.vtu" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_cli_views_are_exclusive(mesh_files, tmp_path):
    output = str(tmp_path / "p.png")
    assert main(["plot", str(mesh_files["2d"]), "-o", output, "--sparsity", "--node-sets"]) == 2


# -- the gallery ------------------------------------------------------------------------
@pytest.mark.slow
def test_gallery_script_writes_every_picture(tmp_path):
    result = subprocess.run([sys.executable, str(ROOT / "docs" / "gallery.py"), "--out",
                             str(tmp_path)], capture_output=True, text=True, check=False)
    assert result.returncode == 0, result.stderr
    written = sorted(p.name for p in tmp_path.iterdir())
    # the pictures its docstring lists, each committed (docs/images holds others' too)
    listed = re.findall(r"``(\w+\.png)``", (ROOT / "docs" / "gallery.py").read_text())
    assert written == sorted(listed)
    assert set(written) <= {p.name for p in (ROOT / "docs" / "images").glob("*.png")}
    for path in tmp_path.iterdir():
        assert path.read_bytes().startswith(PNG_SIGNATURE)
        assert path.stat().st_size < 200_000
