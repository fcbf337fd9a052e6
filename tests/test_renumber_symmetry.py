"""Mirror and axis-swap symmetries of meshes (stitchmesh.renumbering.symmetry)."""

from __future__ import annotations

import numpy as np
import pytest

import stitchmesh as sm
from stitchmesh import Mesh, box
from stitchmesh.renumbering.symmetry import mesh_symmetries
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


def test_a_front_and_its_mirror_image_share_a_signature():
    mesh = sm.rectangle_with_hole((2.0, 1.0), 0.3, (8, 4, 3))
    symmetries = mesh_symmetries(mesh.points, mesh.cells)
    sets = mesh.node_sets
    assert symmetries.signature(sets["top"]) in symmetries.image_signatures(sets["bottom"])
    assert symmetries.signature(sets["right"]) in symmetries.image_signatures(sets["left"])
    assert symmetries.signature(sets["hole"]) in symmetries.image_signatures(sets["hole"])
    assert symmetries.signature(sets["top"]) not in symmetries.image_signatures(sets["left"])
    corner = np.array([np.argmin(mesh.points.sum(axis=1))])
    images = symmetries.image_signatures(corner)  # the other three corners
    assert len(images) == 3 and symmetries.signature(corner) not in images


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
