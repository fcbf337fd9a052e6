"""Bandwidth, half bandwidth and profile of a mesh's numbering."""

from stitchmesh import quadrilateral
from stitchmesh.metrics import mesh_metrics, profile


def _unit_square(x0, divisions):
    return quadrilateral([[x0, 0], [x0 + 1, 0], [x0 + 1, 1], [x0, 1]], divisions)


def test_metrics_default_dofs_is_the_dimension():
    mesh = _unit_square(0, (2, 2))
    metrics = mesh_metrics(mesh)
    assert metrics == {"bandwidth": 4, "half_bandwidth": 10, "profile": profile(mesh),
                       "dofs_per_node": 2}
