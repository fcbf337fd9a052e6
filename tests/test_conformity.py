"""The conformity check of a finished mesh: unstitched parts and hanging nodes."""

import numpy as np
import pytest

from stitchmesh import quadrilateral
from stitchmesh.composition import compose
from stitchmesh.conformity import check_conformity
from stitchmesh.stitch import Coincidence, join


def _unit_square(x0, divisions):
    return quadrilateral([[x0, 0], [x0 + 1, 0], [x0 + 1, 1], [x0, 1]], divisions)


def test_conformity_of_a_stitched_mesh():
    mesh, _ = compose([_unit_square(0, (2, 2)), _unit_square(1, (2, 2))])
    assert check_conformity(mesh).ok


def test_conformity_finds_unstitched_parts():
    empty = np.empty(0, dtype=np.intp)
    mesh = join(_unit_square(0, (2, 2)), _unit_square(1, (2, 2)), Coincidence(empty, empty, 0))
    conformity = check_conformity(mesh)
    assert not conformity.ok
    assert conformity.to_dict()["coincident_nodes"] == 6
    assert len(conformity.coincident_facets) == 4  # two edges on each side of x = 1
    assert conformity.hanging_nodes.size == 0


def test_conformity_finds_hanging_nodes():
    coarse, fine = _unit_square(0, (2, 2)), _unit_square(1, (4, 4))
    # stitch only the two corners: the fine side's middle nodes hang on the coarse edges
    mesh = join(coarse, fine, Coincidence(np.array([2, 8]), np.array([0, 20]), 0))
    conformity = check_conformity(mesh)
    np.testing.assert_allclose(mesh.points[conformity.hanging_nodes], [[1, 0.25], [1, 0.75]])
    assert conformity.to_dict()["coincident_nodes"] == 2  # the nodes at (1, 0.5)


def test_intact_thin_and_flat_shapes_are_not_called_hanging():
    # nodes across a thin wall, along a flat ellipse, or next to a notch that nearly
    # touches a side lie near facets of the same body: none of them hangs
    from stitchmesh import box_with_spherical_notch, notched_rectangle, quarter_ellipse

    for mesh in (box_with_spherical_notch(size=(10, 0.1, 10), notch_radius=0.09, divisions=(4, 3)),
                 quarter_ellipse((100, 0.001), (2, 2, 2)),
                 quarter_ellipse((100, 0.001), (1, 8, 4)),
                 notched_rectangle((1, 1), (0.99999, 0.99999), (8, 2, 1), notch_x=0.0)):
        conformity = check_conformity(mesh)
        assert conformity.ok, (mesh.name, conformity.summary())


def test_hanging_nodes_of_boxes_stitched_at_their_corners_only():
    from stitchmesh import box

    coarse = box((1, 1, 1), (2, 2, 2), origin=(0, 0, 0))
    fine = box((1, 1, 1), (2, 4, 4), origin=(1, 0, 0))
    corners = [(i, j) for i in range(coarse.n) for j in range(fine.n)
               if np.array_equal(coarse.points[i], fine.points[j])
               and fine.points[j][1] in (0, 1) and fine.points[j][2] in (0, 1)]
    a, b = (np.array(x) for x in zip(*corners, strict=True))
    order = np.argsort(b)
    mesh = join(coarse, fine, Coincidence(a[order], b[order], 0))
    conformity = check_conformity(mesh)
    assert len(conformity.hanging_nodes) > 0 and not conformity.ok


def test_a_duplicated_hexahedron_is_not_conforming():
    from stitchmesh import Mesh, box

    block = box((1, 1, 1), (2, 2, 2), origin=(0, 0, 0))
    doubled = Mesh(block.points, np.vstack([block.cells, block.cells[3:4]]), block.cell_type)
    conformity = check_conformity(doubled)
    assert not conformity.ok
    # the two copies, and the cells whose faces they share
    assert {3, 8} <= set(conformity.overlapping_cells.tolist())
    assert "overlapping cells" in conformity.summary()
    assert check_conformity(block).overlapping_cells.size == 0


@pytest.mark.slow
def test_graded_and_stretched_meshes_cost_about_what_uniform_ones_do():
    import time

    from stitchmesh import box

    def best(mesh):
        times = []
        for _ in range(3):
            start = time.perf_counter()
            check_conformity(mesh)
            times.append(time.perf_counter() - start)
        return min(times)

    uniform = best(box((1, 1, 1), (16, 16, 16), origin=(0, 0, 0)))
    graded = best(box((1, 1, 1), (16, 16, 16), origin=(0, 0, 0), grading=1.3))
    # one search radius for all facets (the longest) made graded boxes 10-20 times
    # slower, and a strip's cost grow with the square of its length
    assert graded < 4 * uniform
    short, long = best(_unit_square(0, (1, 800))), best(_unit_square(0, (1, 3200)))
    assert long < 8 * short


@pytest.mark.parametrize("cell_type", ["quad", "hexahedron"])
def test_every_repeated_cell_is_overlapping_in_any_corner_order(cell_type):
    # cells repeated with their corners turned or mirrored: the rows are compared as sets
    from stitchmesh import Mesh, box

    block = (_unit_square(0, (5, 4)) if cell_type == "quad"
             else box((1, 1, 1), (4, 3, 2), origin=(0, 0, 0)))
    rng = np.random.default_rng(7)
    repeated = rng.choice(block.m, size=5, replace=False)
    copies = np.array([rng.permutation(row) for row in block.cells[repeated]])
    cells = np.vstack([block.cells, block.cells[repeated], copies[:2]])
    mesh = Mesh.from_trusted(block.points, cells, cell_type)
    overlapping = set(check_conformity(mesh).overlapping_cells.tolist())
    expected = {*repeated.tolist(), *range(block.m, len(cells))}
    assert expected <= overlapping
    alone = np.flatnonzero(~np.isin(np.arange(block.m), repeated))
    # a cell that repeats no other is overlapping only when a facet has three cells
    assert len(overlapping - expected) < len(alone)


@pytest.mark.parametrize("shape", [(300, 4, 3), (300, 2, 2), (200, 3, 3), (50, 2, 3)])
@pytest.mark.parametrize("scale", [1e-8, 1.0, 1e6])
def test_corner_measures_are_mean_and_norms_to_the_last_bit(shape, scale):
    from stitchmesh.conformity import _corner_measures

    rng = np.random.default_rng(shape[0])
    corners = (rng.normal(size=shape) + 10 * rng.normal(size=(1, 1, shape[2]))) * scale
    centroids, radii, sides = _corner_measures(corners)
    expected = corners.mean(axis=1)
    np.testing.assert_array_equal(centroids, expected)
    np.testing.assert_array_equal(
        radii, np.linalg.norm(corners - expected[:, None, :], axis=-1).max(axis=1))
    np.testing.assert_array_equal(
        sides, np.linalg.norm(corners - np.roll(corners, -1, axis=1), axis=-1))
