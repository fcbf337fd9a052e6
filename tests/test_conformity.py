"""The conformity check of a finished mesh: unstitched parts and hanging nodes."""

import numpy as np

from stitchmesh import quadrilateral
from stitchmesh.conformity import check_conformity
from stitchmesh.stitch import Coincidence, compose, join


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
