"""Flat geometry: distances, ray parity and the spatial searches, against brute force."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from stitchmesh import geometry
from stitchmesh.tolerances import JOINED_FACING_COSINE


def test_point_distances_to_a_segment_and_a_square():
    points = np.array([[0.5, 1.0], [2.0, 0.0], [-1.0, -1.0]])
    a, b = np.zeros((3, 2)), np.tile([1.0, 0.0], (3, 1))
    np.testing.assert_allclose(geometry.point_segment_distance(points, a, b),
                               [1.0, 1.0, np.sqrt(2)])
    square = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=float)
    corners = np.tile(square, (3, 1, 1))
    points = np.array([[0.5, 0.5, 2.0], [0.5, 0.5, -0.25], [2.0, 0.5, 0.0]])
    np.testing.assert_allclose(geometry.point_facet_distance(points, corners), [2, 0.25, 1])


def test_ray_parity_inside_and_outside_a_square():
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    corners = np.stack([square, np.roll(square, -1, axis=0)], axis=1)  # its four sides
    points = np.array([[0.5, 0.5], [0.1, 0.9], [1.5, 0.5], [-0.5, -0.5]])
    np.testing.assert_array_equal(geometry.ray_crossings(points, corners) % 2, [1, 1, 0, 0])


coordinates = arrays(np.float64, st.tuples(st.integers(2, 40), st.sampled_from([2, 3])),
                     elements=st.sampled_from([0.0, 0.5 - 1e-10, 0.5 + 1e-10, 0.5, 1.0, 0.3]))


@settings(max_examples=60, deadline=None)
@given(coordinates)
def test_close_pairs_are_every_pair_within_the_radius(points):
    # many repeated coordinates, and pairs straddling 0.5 by 2e-10
    radius = 1e-9
    found = {tuple(p) for p in geometry.close_pairs(points, radius).tolist()}
    expected = {(i, j) for i in range(len(points)) for j in range(i + 1, len(points))
                if np.abs(points[i] - points[j]).max() < radius}
    assert found == expected


@settings(max_examples=60, deadline=None)
@given(arrays(np.float64, st.tuples(st.integers(1, 30), st.just(2)),
              elements=st.floats(0, 4, width=32)),
       arrays(np.float64, st.tuples(st.integers(1, 8), st.just(2)),
              elements=st.floats(0, 3, width=32)),
       st.floats(0.1, 2))
def test_boxes_holding_are_the_boxes_strictly_around_each_point(points, lower, size):
    upper = lower + size * np.linspace(0.5, 1.5, len(lower))[:, None]
    point, box = geometry.boxes_holding(points, lower, upper)
    found = set(zip(point.tolist(), box.tolist(), strict=True))
    expected = {(i, b) for i in range(len(points)) for b in range(len(lower))
                if ((points[i] > lower[b]) & (points[i] < upper[b])).all()}
    assert found == expected


@settings(max_examples=60, deadline=None)
@given(arrays(np.float64, st.tuples(st.integers(2, 30), st.just(3)),
              elements=st.floats(-1, 1, width=32)),
       arrays(np.float64, st.tuples(st.integers(2, 30), st.just(3)),
              elements=st.floats(-1, 1, width=32)),
       st.floats(0.05, 1))
def test_facing_pairs_hold_every_facing_pair_within_reach(centroids, normals, scale):
    count = min(len(centroids), len(normals))
    centroids, normals = centroids[:count], normals[:count]
    normals = normals + np.array([1e-3, 0, 0])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    reach = scale * np.linspace(0.2, 1.0, count)
    found = {tuple(p) for p in geometry.facing_pairs(centroids, normals, reach, 0.0).tolist()}
    for i in range(count):
        for j in range(i + 1, count):
            close = np.linalg.norm(centroids[i] - centroids[j]) < max(reach[i], reach[j])
            facing = normals[i] @ normals[j] < -JOINED_FACING_COSINE
            if close and facing:
                assert (i, j) in found


@settings(max_examples=60, deadline=None, derandomize=True)
@given(st.integers(1, 3), st.integers(1, 60), st.integers(1, 60), st.integers(1, 5),
       st.integers(0, 2**32 - 1))
def test_pairs_within_besides_are_the_pairs_without_each_centres_own_points(dim, c, n, k,
                                                                           seed):
    # clustered and repeated points, so that some centres have more than k + 1 neighbours
    rng = np.random.default_rng(seed)
    points = np.round(rng.random((n, dim)) * 3) / 3 + rng.random((n, dim)) * 0.01
    centers = points[rng.integers(0, n, c)] + rng.normal(0, 0.05, (c, dim))
    radii = rng.random(c) * 0.6
    besides = rng.integers(0, n, (c, k))
    full = set(zip(*(a.tolist() for a in geometry.pairs_within(centers, radii, points)),
                   strict=True))
    own = {(i, int(j)) for i, row in enumerate(besides) for j in row}
    center, point = geometry.pairs_within(centers, radii, points, besides)
    assert (np.diff(center) >= 0).all()
    assert set(zip(center.tolist(), point.tolist(), strict=True)) == full - own
    assert len(center) == len(full - own)  # each pair once


@settings(max_examples=30, deadline=None)
@given(st.sampled_from(["quad", "quad8", "hexahedron", "hexahedron20", "hexahedron27", "line"]),
       st.integers(0, 2**32 - 1), st.integers(1, 40))
def test_segment_range_is_each_rows_shortest_and_longest_segment(cell_type, seed, count):
    # the sides of facets (a closed loop of segments, taken as neighbouring columns) and
    # other segment tables alike: the squared lengths summed axis after axis
    from stitchmesh.cells import cell_type_info

    info = cell_type_info(cell_type)
    segments = info.facet_segments if len(info.facet_segments) else info.segments
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(60, 3)) * 10.0 ** rng.integers(-3, 4)
    rows = rng.integers(0, len(points), size=(count, int(segments.max()) + 1))
    shortest, longest = geometry.segment_range(points, rows, segments)
    squared = ((points[rows[:, segments[:, 1]]] - points[rows[:, segments[:, 0]]]) ** 2).sum(axis=2)
    assert np.array_equal(shortest, squared.min(axis=1))
    assert np.array_equal(longest, squared.max(axis=1))
