"""Mirror and axis-swap symmetries of meshes (stitchmesh.renumbering.symmetry)."""

from __future__ import annotations

import numpy as np
import pytest

import stitchmesh as sm
from stitchmesh import Mesh, box
from stitchmesh.renumbering.symmetry import grid_positions, mesh_symmetries
from stitchmesh.topology import node_adjacency


def _node_maps(mesh, symmetries):
    """Each symmetry as a node permutation: image[i] is the node at node i's image."""
    order = np.argsort(symmetries.keys)
    ordered = symmetries.keys[order]
    maps = []
    for image in symmetries.image_keys(np.arange(mesh.n)):
        at = np.searchsorted(ordered, image)
        assert (ordered[np.minimum(at, mesh.n - 1)] == image).all()  # a node is there
        maps.append(order[at])
    return maps


@pytest.mark.parametrize(("mesh", "count"), [
    (box((3, 2, 1), (3, 2, 1)), 8),  # three mirrors
    (box((2, 1, 1), (4, 2, 2)), 16),  # and the swap of the two equal axes
    (box((1, 1, 1), (2, 2, 2)), 48),  # the cube's group
    (sm.rectangle_with_hole((2.0, 1.0), 0.3, (8, 4, 3)), 4),
])
def test_the_symmetries_found_are_automorphisms_of_the_node_graph(mesh, count):
    symmetries = mesh_symmetries(mesh.points, mesh.cells)
    assert len(symmetries.elements) == count - 1
    graph = node_adjacency(mesh).tocsr()
    for image in _node_maps(mesh, symmetries):
        assert sorted(image.tolist()) == list(range(mesh.n))
        assert not np.array_equal(image, np.arange(mesh.n))
        moved = graph[np.argsort(image)][:, np.argsort(image)]
        assert (moved != graph).nnz == 0


def test_image_of_names_the_first_set_a_symmetry_maps_onto_the_nodes():
    mesh = sm.rectangle_with_hole((2.0, 1.0), 0.3, (8, 4, 3))
    symmetries = mesh_symmetries(mesh.points, mesh.cells)
    sets = mesh.node_sets
    earlier = [["left", sets["left"], None], ["bottom", sets["bottom"], None]]
    assert symmetries.image_of(sets["top"], earlier) == "bottom"
    assert earlier[1][2] is not None  # the moments, kept for the next call
    assert symmetries.image_of(sets["right"], earlier) == "left"
    assert symmetries.image_of(sets["hole"], [["hole", sets["hole"], None]]) == "hole"
    corners = np.flatnonzero(np.isin(mesh.points[:, 0], (0.0, 2.0))
                             & np.isin(mesh.points[:, 1], (0.0, 1.0)))
    assert len(corners) == 4
    singles = [[int(c), np.array([c]), None] for c in corners[1:]]
    assert symmetries.image_of(corners[:1], singles) == int(corners[1])
    inner = np.array([int(sets["bottom"][1])])  # next to a corner: no corner's image
    assert symmetries.image_of(inner, singles) is None
    arc = sets["hole"][:len(sets["top"])]  # as many nodes as the top, not its image
    assert symmetries.image_of(arc, [["top", sets["top"], None]]) is None


def test_no_symmetry_when_a_node_moves_or_the_cells_break_it():
    mesh = box((3, 2, 1), (3, 2, 1))
    points = mesh.points.copy()
    points[0] += 0.01  # a corner moved inwards: every mirror moves it onto a true corner
    assert mesh_symmetries(points, mesh.cells) is None
    # A 3 x 3 grid of nodes (symmetric) joined by bars that are not.
    grid = np.array([(x, y) for y in range(3) for x in range(3)], dtype=float)
    bars = np.array([(0, 1), (1, 2), (0, 3), (3, 6), (4, 5), (7, 8), (5, 8)])
    frame = Mesh(grid, bars, "line")
    assert mesh_symmetries(frame.points, frame.cells) is None
    assert mesh_symmetries(grid, np.array([(0, 1), (1, 2), (2, 5), (5, 8), (8, 7), (7, 6),
                                           (6, 3), (3, 0), (1, 4)])) is not None
    # two nodes at one position: positions do not name nodes
    assert mesh_symmetries(np.vstack([grid, grid[:1]]), np.vstack([bars, [(9, 4)]])) is None


def _strip_of_holes_rims(count: int):
    """A strip of quads whose nodes lie at i + 0.5 -/+ 0.32625, as the rims of a row of
    holes do: round coordinates that 10**6 / 20 puts half-way between integers."""
    xs = np.sort(np.concatenate([[0.0, float(count)], np.arange(count) + 0.5 - 0.32625,
                                 np.arange(count) + 0.5 + 0.32625]))
    k = len(xs)
    points = np.column_stack([np.tile(xs, 2), np.repeat([0.0, 1.0], k)])
    cells = np.array([(i, i + 1, k + i + 1, k + i) for i in range(k - 1)])
    return points, cells


@pytest.mark.parametrize("count", [10, 20, 40, 80])
@pytest.mark.parametrize("shift", [0.0, 3.0, -1e3])
def test_mirrors_are_found_when_round_coordinates_fall_half_way_on_the_grid(count, shift):
    points, cells = _strip_of_holes_rims(count)
    symmetries = mesh_symmetries(points + shift, cells)
    assert symmetries is not None and len(symmetries.elements) == 3  # x, y and both


@pytest.mark.parametrize("digits", [6, 9])
@pytest.mark.parametrize("size", [1.0, 20.0, 40.0, 0.125, 1e4])
def test_grid_positions_of_a_node_and_its_mirror_image_are_opposite(digits, size):
    # Round coordinates (decimals of one digit more than the grid's, times the size) and
    # their mirror images in the middle, each computed in floating point as a mesh would.
    step = 40 * 10**(digits - 6) - 1  # odd, not a multiple of 5: some end in 5
    decimals = np.arange(0, 10**(digits + 1) + 1, step) * (size * 10.0**-(digits + 1))
    centre = size / 2
    rounded = grid_positions((decimals - centre)[:, None], size, digits)
    mirrored = grid_positions(((size - decimals) - centre)[:, None], size, digits)
    assert np.array_equal(rounded, -mirrored)
