"""Flat geometry of points, segments and straight facets: distances, rays, searches.

Pure array functions with no mesh in them: the distance from points to
segments, triangles and straight facets (segments in 2D, quads as two
triangles in 3D), ray parity against facets, the shape of straight facets,
and the spatial searches of stitching and of the conformity checks (pairs of
close points, points within each centre's own radius, boxes holding points,
facets that face each other).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .arrays import column_bounds
from .tolerances import JOINED_FACING_COSINE

__all__ = [
    "ball_pairs",
    "boxes_holding",
    "close_pairs",
    "distance_to_facets",
    "facet_normals",
    "facet_shape",
    "facing_pairs",
    "pairs_within",
    "point_facet_distance",
    "point_segment_distance",
    "point_triangle_distance",
    "ray_crossings",
    "rotated",
    "segment_range",
    "shortest_edge_at_nodes",
    "size_classes",
]

# How many next neighbours along its sweep close_pairs compares each point with, whole
# arrays at a time, before it lists the candidates instead.
SWEEP_NEIGHBOURS = 16

# Facets per block of the blocked computations: their temporaries stay in cache.
BLOCK = 4096

# Facets per block of the computations done axis by axis (a few arrays of this length).
AXIS_BLOCK = 8192

# Centres per KD-tree search of pairs_within: a search holds the interpreter (about 0.1 s
# for 50,000 facet centroids), and a signal is acted on only after it.
SEARCH_CENTERS = 50_000

# Two facets face each other at most this far apart in normals: |n1 + n2| below it.
_FACING_NORMAL_GAP = float(np.sqrt(2 - 2 * JOINED_FACING_COSINE)) * (1 + 1e-9)


# A generic direction for the rays of the inside test: never along a grid line or plane.
_RAY = np.array([0.8143, 0.3727, 0.4451])
_RAY /= np.linalg.norm(_RAY)
_ACROSS = np.linalg.svd(_RAY[None])[2][1:]  # two unit vectors normal to it


def ray_crossings(points: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """How often a ray from each point crosses the straight facets: (k,) ints.

    `points` (k, dim), `corners` (f, c, dim): segments in 2D, quads (two
    triangles) in 3D. The rays run in one generic direction, so that they meet
    no edge or vertex but by chance. Only the facets in the tube that the rays
    sweep are kept, and for each point only those whose extent across the ray
    holds it are intersected, all at once.
    """
    dim = points.shape[1]
    direction = _RAY[:dim] / np.linalg.norm(_RAY[:dim])
    if dim == 2:
        across = np.array([[-direction[1], direction[0]]])
    else:
        across = _ACROSS  # two unit vectors normal to the ray
    seen = points @ across.T  # (k, dim - 1)
    # The facets in the tube: some corner ahead of the points, and across the ray
    # overlapping their extent (corner by corner: numpy reduces short axes slowly).
    flat = corners.reshape(-1, dim)  # a 2D product is much faster than a stacked one
    ahead = (flat @ direction).reshape(len(corners), -1) > (points @ direction).min()
    tube = ahead[:, 0].copy()
    for k in range(1, corners.shape[1]):
        tube |= ahead[:, k]
    for axis, lowest, highest in zip(across, *column_bounds(seen), strict=True):
        values = (flat @ axis).reshape(len(corners), -1)  # (f, c)
        below, above = values[:, 0] < lowest, values[:, 0] > highest
        for k in range(1, corners.shape[1]):
            below &= values[:, k] < lowest
            above &= values[:, k] > highest
        tube &= ~below & ~above
    corners = corners[tube]
    pieces = corners if dim == 2 else np.concatenate([corners[:, [0, 1, 2]],
                                                      corners[:, [0, 2, 3]]])
    projected = pieces @ across.T
    low, high = projected.min(axis=1), projected.max(axis=1)  # (t, dim - 1)
    counts = np.zeros(len(points), dtype=np.intp)
    chunk = max(1, 4_000_000 // max(len(pieces), 1))
    for first in range(0, len(points), chunk):
        part = seen[first:first + chunk, None, :]
        point_index, piece_index = np.nonzero(((low <= part) & (high >= part)).all(axis=2))
        hits = _ray_hits(points[first + point_index], direction, pieces[piece_index])
        counts[first:first + chunk] = np.bincount(point_index[hits],
                                                  minlength=len(part))
    return counts


def _ray_hits(points, direction, pieces) -> np.ndarray:
    """Whether the ray from each point crosses its segment (2D) or triangle (3D).

    `points` (p, dim), `pieces` (p, 2 or 3, dim): one piece per point.
    """
    origin = pieces[:, 0]
    offset = origin - points
    if points.shape[1] == 2:
        side = pieces[:, 1] - origin
        det = side[:, 0] * direction[1] - side[:, 1] * direction[0]
        usable = np.abs(det) > 1e-300
        det = np.where(usable, det, 1.0)
        t = (side[:, 0] * offset[:, 1] - side[:, 1] * offset[:, 0]) / det  # along the ray
        u = (direction[0] * offset[:, 1] - direction[1] * offset[:, 0]) / det  # along the side
        return usable & (t > 0) & (u >= 0) & (u < 1)
    edge1, edge2 = pieces[:, 1] - origin, pieces[:, 2] - origin  # Moller-Trumbore
    pvec = np.cross(direction, edge2)
    det = np.einsum("ij,ij->i", edge1, pvec)
    usable = np.abs(det) > 1e-300
    inverse = 1.0 / np.where(usable, det, 1.0)
    tvec = -offset
    u = np.einsum("ij,ij->i", tvec, pvec) * inverse
    qvec = np.cross(tvec, edge1)
    v = (qvec @ direction) * inverse
    t = np.einsum("ij,ij->i", qvec, edge2) * inverse
    return usable & (u >= 0) & (v >= 0) & (u + v < 1) & (t > 0)


def ball_pairs(tree: cKDTree, points: np.ndarray, radius) -> tuple[np.ndarray, np.ndarray]:
    """The tree's points within `radius` of each of `points`, as flat pairs.

    Returns ``counts`` (k,), how many each point has, and ``index`` (counts.sum(),),
    the tree's indices of all of them, point after point.
    """
    near = tree.query_ball_point(points, r=radius)
    counts = np.fromiter((len(x) for x in near), dtype=np.intp, count=len(points))
    if counts.sum() == 0:
        return counts, np.empty(0, dtype=np.intp)
    return counts, np.concatenate([np.asarray(x, dtype=np.intp) for x in near])


def shortest_edge_at_nodes(n: int, ends: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """Each node's shortest edge: (n,) floats, inf for nodes on no edge.

    `ends` (..., 2) are the edges' node pairs and `lengths` (...) their lengths.
    """
    shortest = np.full(n, np.inf)
    np.minimum.at(shortest, ends[..., 0].ravel(), lengths.ravel())
    np.minimum.at(shortest, ends[..., 1].ravel(), lengths.ravel())
    return shortest


def distance_to_facets(points: np.ndarray, corners: np.ndarray):
    """Distance from each point to the nearest straight facet, and that facet: (k,), (k,)."""
    centroids = corners.mean(axis=1)
    radius = float(np.linalg.norm(corners - centroids[:, None], axis=-1).max())
    tree = cKDTree(centroids)
    closest, _ = tree.query(points)
    counts, index = ball_pairs(tree, points, closest + 2 * radius)
    distance = point_facet_distance(np.repeat(points, counts, axis=0), corners[index])
    starts = np.cumsum(counts) - counts
    best = np.minimum.reduceat(distance, starts)
    # the facet that attains it, for the error's cells
    is_best = distance == np.repeat(best, counts)
    first = np.maximum.reduceat(np.where(is_best, np.arange(len(index)), -1), starts)
    return best, index[first]


def segment_range(points: np.ndarray, rows: np.ndarray, segments: np.ndarray):
    """The shortest and longest of each row's segments, squared: two (f,) arrays.

    `points` (n, dim); `rows` (f, c) node numbers; `segments` (s, 2) pairs of
    columns of `rows`. Computed axis by axis (a gather of one coordinate is
    several times faster than one of whole points), in blocks of rows; segments
    that run round a closed loop (the sides of a facet, each ending where the next
    starts) as differences of neighbouring columns taken in the loop's order.
    """
    f = len(rows)
    shortest, longest = np.empty(f), np.empty(f)
    axes = np.ascontiguousarray(points.T)
    loop = len(segments) > 1 and np.array_equal(segments[:, 1], np.roll(segments[:, 0], -1))
    columns = segments[:, 0] if loop else slice(None)
    for start in range(0, f, AXIS_BLOCK):
        block = np.ascontiguousarray(rows[start:start + AXIS_BLOCK, columns].T)  # (c, b)
        squared = np.zeros((len(segments), block.shape[1]))
        for axis in axes:
            values = axis[block]
            if loop:  # segment j runs from loop node j to loop node j + 1
                step = np.empty_like(values)
                np.subtract(values[1:], values[:-1], out=step[:-1])
                np.subtract(values[0], values[-1], out=step[-1])
            else:
                step = values[segments[:, 1]] - values[segments[:, 0]]  # (s, b)
            step *= step
            squared += step
        squared.min(axis=0, out=shortest[start:start + AXIS_BLOCK])
        squared.max(axis=0, out=longest[start:start + AXIS_BLOCK])
    return shortest, longest


def facet_shape(points: np.ndarray, corners: np.ndarray):
    """Centroids (f, dim), unit normals (f, dim), radii (f,) and longest sides (f,) of
    straight facets with corner nodes `corners` (f, c), in order round each facet
    (see :func:`facet_normals`). Computed in blocks whose temporaries stay in cache.
    """
    f = len(corners)
    centroids, normals = facet_normals(points, corners)
    radii, lengths = np.zeros(f), np.zeros(f)
    for start in range(0, f, BLOCK):
        block = slice(start, start + BLOCK)
        xyz = points[corners[block]]  # (b, c, dim)
        far = xyz - centroids[block, None, :]
        radii[block] = np.einsum("ijk,ijk->ij", far, far).max(axis=1)
        side = np.roll(xyz, -1, axis=1) - xyz
        lengths[block] = np.einsum("ijk,ijk->ij", side, side).max(axis=1)
    return centroids, normals, np.sqrt(radii), np.sqrt(lengths)


def facet_normals(points: np.ndarray, corners: np.ndarray):
    """Centroids (f, dim) and unit normals (f, dim) of straight facets with corner
    nodes `corners` (f, c), in order round each facet.

    Normals are outward for the edges of counter-clockwise quads and for quads
    counter-clockwise seen from outside; zero for segments in space, which have
    no normal. Computed axis by axis, in blocks of facets.
    """
    f, count = corners.shape
    dim = points.shape[1]
    centroids, normals = np.empty((dim, f)), np.zeros((dim, f))
    axes = np.ascontiguousarray(points.T)
    for start in range(0, f, AXIS_BLOCK):
        block = slice(start, start + AXIS_BLOCK)
        nodes = np.ascontiguousarray(corners[block].T)  # (c, b)
        values = [axis[nodes] for axis in axes]  # dim of (c, b)
        for coordinate, value in zip(centroids, values, strict=True):
            total = value[0].copy()
            for k in range(1, count):
                total += value[k]
            coordinate[block] = total / count
        normal = normals[:, block]
        if dim == 2:
            normal[0] = values[1][1] - values[1][0]
            normal[1] = values[0][0] - values[0][1]
        elif count > 2:  # (segments in space, the edges of shells, have no normal)
            a = [value[2] - value[0] for value in values]
            b = [value[3] - value[1] for value in values]
            normal[0] = a[1] * b[2] - a[2] * b[1]
            normal[1] = a[2] * b[0] - a[0] * b[2]
            normal[2] = a[0] * b[1] - a[1] * b[0]
        size = normal[0] * normal[0]
        for k in range(1, dim):
            size += normal[k] * normal[k]
        normal /= np.maximum(np.sqrt(size), 1e-300)
    return np.ascontiguousarray(centroids.T), np.ascontiguousarray(normals.T)


def point_segment_distance(p, a, b):
    ab = b - a
    t = np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    t = np.clip(t, 0.0, 1.0)
    return np.linalg.norm(p - (a + t[:, None] * ab), axis=1)


def point_triangle_distance(p, a, b, c):
    normal = np.cross(b - a, c - a)
    area2 = np.maximum(np.linalg.norm(normal, axis=1), 1e-300)
    normal = normal / area2[:, None]
    height = np.einsum("ij,ij->i", p - a, normal)
    foot = p - height[:, None] * normal
    # barycentric signs of the foot point: inside when all three sub-areas agree
    inside = np.ones(len(p), dtype=bool)
    for u, v in ((a, b), (b, c), (c, a)):
        inside &= np.einsum("ij,ij->i", np.cross(v - u, foot - u), normal) >= 0
    edge = np.minimum.reduce([
        point_segment_distance(p, a, b),
        point_segment_distance(p, b, c),
        point_segment_distance(p, c, a),
    ])
    return np.where(inside, np.abs(height), edge)


def point_facet_distance(points, corners):
    """Distance from each point to its facet: (f, dim) and (f, k, dim) -> (f,)."""
    if corners.shape[1] == 2:
        return point_segment_distance(points, corners[:, 0], corners[:, 1])
    # a quad face as two triangles (exact for planar faces)
    return np.minimum(
        point_triangle_distance(points, corners[:, 0], corners[:, 1], corners[:, 2]),
        point_triangle_distance(points, corners[:, 0], corners[:, 2], corners[:, 3]),
    )


def boxes_holding(points: np.ndarray, lower: np.ndarray, upper: np.ndarray):
    """Which boxes hold which points, strictly inside: two (p,) int arrays.

    `points` (n, dim); `lower`, `upper` (k, dim) the boxes' corners (a box with
    a lower corner above its upper one is empty). The boxes are registered in
    the cells of a grid as fine as a typical box, and each point meets only the
    boxes of its own cell.
    """
    nothing = (np.empty(0, dtype=np.intp), np.empty(0, dtype=np.intp))
    valid = np.flatnonzero((upper > lower).all(axis=1))
    if len(valid) == 0 or len(points) == 0:
        return nothing
    lower, upper = lower[valid], upper[valid]
    # an odd cell size, so that the cells' sides do not fall on the grid lines of blocks
    size = float(np.median((upper - lower).max(axis=1))) * 1.0737
    point_low, point_high = column_bounds(points)
    origin = np.minimum(column_bounds(lower)[0], point_low) - 0.5 * size
    first = np.floor((lower - origin) / size).astype(np.int64)
    last = np.floor((upper - origin) / size).astype(np.int64)
    span = last - first + 1  # (k, dim) cells per axis
    top = int(max(last.max(), np.floor((point_high - origin) / size).max())) + 2
    bits = max(top.bit_length(), 1)
    if bits * points.shape[1] > 62:
        return _boxes_holding_directly(points, lower, upper, valid)
    count = span.prod(axis=1)
    big = count > 4096  # boxes over thousands of cells: each against every point
    if big.any():
        near = boxes_holding(points, lower[~big], upper[~big])
        far = _boxes_holding_directly(points, lower[big], upper[big], np.flatnonzero(big))
        kept = np.flatnonzero(~big)
        return (np.concatenate([near[0], far[0]]),
                valid[np.concatenate([kept[near[1]], far[1]])])
    box = np.repeat(np.arange(len(lower)), count)
    local = np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count)
    key = np.zeros(len(box), dtype=np.int64)
    for axis in range(points.shape[1]):
        digit = local % span[box, axis]
        local //= span[box, axis]
        key = (key << bits) | (first[box, axis] + digit)
    order = np.argsort(key, kind="stable")
    key, box = key[order], box[order]
    cell = np.floor((points - origin) / size).astype(np.int64)
    point_key = np.zeros(len(points), dtype=np.int64)
    for axis in range(points.shape[1]):
        point_key = (point_key << bits) | cell[:, axis]
    start = np.searchsorted(key, point_key, side="left")
    stop = np.searchsorted(key, point_key, side="right")
    hits = stop - start
    point = np.repeat(np.arange(len(points)), hits)
    at = np.arange(int(hits.sum())) - np.repeat(np.cumsum(hits) - hits, hits) + np.repeat(
        start, hits)
    candidate = box[at]
    for axis in range(points.shape[1]):  # axis by axis, keeping the candidates left
        coordinate = points[point, axis]
        inside = (coordinate > lower[candidate, axis]) & (coordinate < upper[candidate, axis])
        point, candidate = point[inside], candidate[inside]
    return point, valid[candidate]


def _boxes_holding_directly(points, lower, upper, valid):
    """:func:`boxes_holding` box by box, for boxes too unlike in size to share a grid."""
    point, box = [], []
    for b in range(len(lower)):
        inside = np.flatnonzero(((points > lower[b]) & (points < upper[b])).all(axis=1))
        point.append(inside)
        box.append(np.full(len(inside), valid[b]))
    return np.concatenate(point), np.concatenate(box)


def size_classes(sizes: np.ndarray) -> list[np.ndarray]:
    """Indices grouped by size within factors of two, smallest first."""
    scale = float(sizes[sizes > 0].min()) if (sizes > 0).any() else 1.0
    level = np.floor(np.log2(np.maximum(sizes, scale) / scale)).astype(np.intp)
    order = np.argsort(level, kind="stable")
    cuts = np.flatnonzero(np.diff(level[order])) + 1
    return np.split(order, cuts)


def _generic_rotation(dim: int) -> np.ndarray:
    """A fixed rotation that puts no grid line or plane along a coordinate axis: (dim, dim).

    KD-trees split at coordinates; the nodes of structured blocks sit on those
    splits by the thousand, which makes every query search both sides.
    Euclidean distances do not change.
    """
    if dim == 1:
        return np.ones((1, 1))
    if dim == 2:
        angle = 0.6154797
        return np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    axis = np.array([0.3, 0.5, 0.7]) / np.linalg.norm([0.3, 0.5, 0.7])
    cross = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    angle = 0.9121
    return np.eye(3) + np.sin(angle) * cross + (1 - np.cos(angle)) * cross @ cross


def rotated(points: np.ndarray) -> np.ndarray:
    """`points` (n, dim) turned by :func:`_generic_rotation` (column by column: a
    product with so short an inner dimension is slow in BLAS on a busy machine)."""
    rotation = _generic_rotation(points.shape[1])
    out = np.zeros(points.shape)
    for i in range(points.shape[1]):
        for j in range(points.shape[1]):
            out[:, i] += rotation[i, j] * points[:, j]
    return out


def close_pairs(points: np.ndarray, radius: float, ordered: bool = True):
    """Pairs of points less than `radius` apart in the L-infinity distance: (p, 2) ints,
    each pair once, the smaller index first (in increasing order unless `ordered`
    is False; then in no particular order).

    A sweep along one generic direction (no grid line of a block lies across
    it): the points whose projections lie within ``sqrt(dim) * radius`` of each
    other are compared, in the order of their projections, each with its next
    1, 2, ... neighbours (whole arrays at once) while any of them lies that close.
    Where more than a few lie that close together the candidates are listed
    instead, and a KD-tree does the search when there are too many.
    """
    dim = points.shape[1]
    reach = radius * np.sqrt(dim)  # the L-infinity ball lies in this Euclidean ball
    axes = np.ascontiguousarray(points.T)  # (dim, n)
    direction = _generic_rotation(dim)[0]
    projection = direction[0] * axes[0]
    for weight, axis in zip(direction[1:], axes[1:], strict=True):
        projection += weight * axis
    order = np.argsort(projection)  # ties in any order: each pair is sorted below
    along = projection[order]
    swept = np.take(axes, order, axis=1)  # the coordinates in the order of the sweep
    found = []
    # the points with a next neighbour within reach; those with a second one are
    # among them, and so on
    first = np.flatnonzero(along[1:] - along[:-1] <= reach)
    step = 1
    while len(first):
        if step > SWEEP_NEIGHBOURS:  # a crowd: list every candidate
            return _close_pairs_listed(points, radius, reach, order, along, ordered)
        close = np.ones(len(first), dtype=bool)
        for axis in swept:
            close &= np.abs(axis[first + step] - axis[first]) < radius
        found.append((order[first[close]], order[first[close] + step]))
        step += 1
        first = first[first + step < len(along)]
        first = first[along[first + step] - along[first] <= reach]
    if not found:
        return np.empty((0, 2), dtype=np.intp)
    a = np.concatenate([pair[0] for pair in found])
    b = np.concatenate([pair[1] for pair in found])
    pairs = np.stack([np.minimum(a, b), np.maximum(a, b)], axis=1)
    return pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))] if ordered else pairs


def _close_pairs_listed(points, radius, reach, order, along, ordered):
    """:func:`close_pairs` from every pair of points whose projections lie within
    `reach` (`order` sorts the points along the sweep, `along` holds their sorted
    projections), or by a KD-tree when there are too many."""
    stop = np.searchsorted(along, along + reach, side="right")
    count = stop - np.arange(1, len(along) + 1)
    if count.sum() > 8 * len(points) + 1000:
        tree = cKDTree(rotated(points), balanced_tree=False, compact_nodes=False)
        pairs = tree.query_pairs(reach, output_type="ndarray")
        if len(pairs) == 0:
            return np.empty((0, 2), dtype=np.intp)
        low, high = pairs[:, 0], pairs[:, 1]
    else:
        total = int(count.sum())
        first = np.repeat(np.arange(len(along)), count)
        second = np.arange(total) - np.repeat(np.cumsum(count) - count, count)
        second += first + 1
        a, b = order[first], order[second]
        low, high = np.minimum(a, b), np.maximum(a, b)
    close = np.ones(len(low), dtype=bool)
    for axis in np.ascontiguousarray(points.T):
        close &= np.abs(axis[low] - axis[high]) < radius
    pairs = np.stack([low[close], high[close]], axis=1)
    return pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))] if ordered else pairs


def _normal_groups(normals: np.ndarray, spread: float) -> tuple[np.ndarray, np.ndarray]:
    """Each unit normal's group (its largest component's axis and sign, 2 * dim groups),
    and which groups hold some direction within `spread` radians of the reversed
    normal (where the normal of a facet facing it may lie).

    Returns ``group`` (f,) ints and ``wanted`` (f, 2 * dim) bool.
    """
    f, dim = normals.shape
    # the largest component, column by column (numpy reduces the narrow axis slowly);
    # the first of equal ones, as np.argmax
    columns = np.ascontiguousarray(normals.T)
    axis = np.zeros(f, dtype=np.intp)
    dominant = np.abs(columns[0])
    value = columns[0].copy()
    for other in range(1, dim):
        larger = np.abs(columns[other]) > dominant
        axis[larger] = other
        dominant[larger] = np.abs(columns[other][larger])
        value[larger] = columns[other][larger]
    limit = np.sqrt(2) * np.sin(spread)
    wanted = np.zeros((f, 2 * dim), dtype=bool)
    for other in range(dim):
        # the angle of the reversed normal to the boundary plane between two groups
        beside = axis != other
        component = columns[other]
        wanted[:, 2 * other] = (dominant + component < limit) & beside
        wanted[:, 2 * other + 1] = (dominant - component < limit) & beside
    wanted[np.arange(f), 2 * axis + (value > 0)] = True  # the reversed normal's own group
    return 2 * axis + (value < 0), wanted


def facing_pairs(centroids, normals, reach, eps: float) -> np.ndarray:
    """Pairs of facets whose centroids lie within the larger reach (plus `eps`) of each
    other and whose normals may be opposite within ``JOINED_FACING_COSINE``: (p, 2)
    ints, each pair once, the smaller index first (a superset of the facing pairs:
    callers test the normals).

    Facets are grouped by the direction of their normals and by reach (within
    factors of two); each facet is looked for only among the facets of the
    groups that hold the reverse of a normal facing it, within the larger reach
    of the two classes, and only where their boxes come that close. A facing pair
    is seen from both of its facets, so each group is searched only against facets
    of its own or a later group; a set of facets searched twice (the facets facing
    group +x are those of group -x on a mesh of blocks) gets one tree.
    """
    dim = centroids.shape[1]
    columns = np.ascontiguousarray(centroids.T)
    spread = float(np.arccos(JOINED_FACING_COSINE)) + 1e-6
    group, wanted = _normal_groups(normals, spread)  # wanted: where facing normals lie
    classes = size_classes(reach)
    size_class = np.empty(len(reach), dtype=np.intp)
    for level, members in enumerate(classes):
        size_class[members] = level
    largest = [float(reach[members].max()) for members in classes]
    trees: dict = {}

    def tree(members):
        key = (len(members), int(members[0]), int(members[-1]))
        for known, built in trees.get(key, ()):
            if np.array_equal(known, members):
                return built
        built = cKDTree(rotated(centroids[members]), balanced_tree=False, compact_nodes=False)
        trees.setdefault(key, []).append((members, built))
        return built

    def by_class(mask):
        members = np.flatnonzero(mask)
        return [members[size_class[members] == level] for level in range(len(classes))]

    found = []
    for g in range(2 * dim):
        query_classes = by_class(group == g)
        target_classes = by_class(wanted[:, g] & (group >= g))
        for a, queries in enumerate(query_classes):
            if len(queries) == 0:
                continue
            for b, targets in enumerate(target_classes):
                if len(targets) == 0:
                    continue
                radius = max(largest[a], largest[b]) + eps
                near, near_targets = _near_boxes(columns, queries, targets, radius, g // 2)
                if len(near) == 0 or len(near_targets) == 0:
                    continue
                pairs = tree(near).sparse_distance_matrix(tree(near_targets), radius,
                                                         output_type="ndarray")
                if len(pairs):
                    found.append(np.stack([near[pairs["i"]], near_targets[pairs["j"]]], axis=1))
    if not found:
        return np.empty((0, 2), dtype=np.intp)
    pairs = np.concatenate(found)
    low, high = np.minimum(pairs[:, 0], pairs[:, 1]), np.maximum(pairs[:, 0], pairs[:, 1])
    keep = low != high
    keys = np.unique(low[keep] * len(reach) + high[keep])
    return np.stack([keys // len(reach), keys % len(reach)], axis=1)


def _near_boxes(columns: np.ndarray, first: np.ndarray, second: np.ndarray, radius: float,
                axis: int):
    """The members of `first` (of the points whose coordinates are the rows of `columns`,
    (dim, n)) within `radius` of the box of those of `second` on every axis, and the
    members of `second` within it of the box of those kept; then, along `axis` (the
    normals' axis), those within `radius` of one of the others: a superset of the
    members of pairs closer than `radius` (as the search in turned coordinates
    measures it: the radius is widened by their round-off)."""
    near = [column[first] for column in columns]
    other = [column[second] for column in columns]
    kept = np.ones(len(first), dtype=bool)
    for a, b in zip(near, other, strict=True):
        kept &= (a >= b.min() - radius) & (a <= b.max() + radius)
    if not kept.any():
        return first[:0], second[:0]
    near = [a[kept] for a in near]
    held = np.ones(len(second), dtype=bool)
    for a, b in zip(near, other, strict=True):
        held &= (b >= a.min() - radius) & (b <= a.max() + radius)
    first, second = first[kept], second[held]
    other = [b[held] for b in other]
    # facets facing each other across a gap along their normals (the two faces of a
    # plate) have no partner there
    scale = max(max(float(np.abs(a).max()) for a in near),
                max((float(np.abs(b).max()) for b in other if len(b)), default=0.0))
    reach = radius * (1 + 1e-9) + 64 * np.finfo(float).eps * scale
    a, b = near[axis], other[axis]
    ordered = np.sort(b)
    close = (np.searchsorted(ordered, a + reach, side="right")
             > np.searchsorted(ordered, a - reach, side="left"))
    if not close.any():
        return first[:0], second[:0]
    ordered = np.sort(a[close])
    held = (np.searchsorted(ordered, b + reach, side="right")
            > np.searchsorted(ordered, b - reach, side="left"))
    return first[close], second[held]


def pairs_within(centers: np.ndarray, radii: np.ndarray, points: np.ndarray,
                 besides: np.ndarray | None = None):
    """Every point closer to a centre than that centre's own radius (Euclidean).

    Parameters
    ----------
    centers : (c, dim) float ndarray
    radii : (c,) float ndarray
    points : (n, dim) float ndarray
    besides : (c, k) int ndarray, optional
        Rows of `points` to leave out of each centre's pairs (its own nodes).

    Returns
    -------
    center, point : (p,) int ndarrays
        The pairs, centre by centre.

    Notes
    -----
    One search per class of radii (within factors of two), so that a few large
    radii do not widen the search around every centre. With `besides`, each
    centre first asks for its k + 1 nearest points: only a centre whose k + 1
    nearest all lie within its radius is searched in full (the points left out
    are most of what a search of facets for nodes near them finds).
    """
    if besides is not None and len(centers) and len(points):
        return _pairs_within_besides(centers, radii, points, besides)
    center, point = [], []
    if len(centers) and len(points):
        tree = cKDTree(rotated(points), balanced_tree=False, compact_nodes=False)
        turned = rotated(centers)
        for group in size_classes(radii):
            # a bounded number of centres per search: a signal waits for its end
            for members in np.array_split(group, -(-len(group) // SEARCH_CENTERS)):
                found = cKDTree(turned[members], balanced_tree=False, compact_nodes=False
                                ).sparse_distance_matrix(tree, float(radii[members].max()),
                                                         output_type="ndarray")
                close = found["v"] < radii[members[found["i"]]]
                center.append(members[found["i"][close]])
                point.append(found["j"][close])
    if not center:
        return np.empty(0, dtype=np.intp), np.empty(0, dtype=np.intp)
    center, point = np.concatenate(center), np.concatenate(point)
    order = np.argsort(center, kind="stable")
    return center[order], point[order]


def _pairs_within_besides(centers, radii, points, besides):
    """:func:`pairs_within` without the pairs of each centre with its rows of `besides`."""
    tree = cKDTree(rotated(points), balanced_tree=False, compact_nodes=False)
    turned = rotated(centers)
    count = min(besides.shape[1] + 1, len(points))
    upper = float(radii.max())
    distance = np.empty((len(centers), count))
    index = np.empty((len(centers), count), dtype=np.intp)
    for start in range(0, len(centers), SEARCH_CENTERS):  # a signal waits for a search
        block = slice(start, start + SEARCH_CENTERS)
        found = tree.query(turned[block], k=count, distance_upper_bound=upper)
        distance[block] = found[0].reshape(-1, count)
        index[block] = found[1].reshape(-1, count)
    kept = distance < radii[:, None]  # (missing neighbours are at infinity)
    for column in besides.T:
        kept &= index != column[:, None]
    # the k + 1 nearest all within the radius: there may be more, found by a full search
    crowded = np.flatnonzero(distance[:, -1] < radii) if count < len(points) else \
        np.empty(0, dtype=np.intp)
    kept[crowded] = False
    center, point = np.nonzero(kept)
    point = index[center, point]
    if len(crowded):
        more_center, more_point = pairs_within(centers[crowded], radii[crowded], points)
        other = (besides[crowded][more_center] != more_point[:, None]).all(axis=1)
        center = np.concatenate([center, crowded[more_center[other]]])
        point = np.concatenate([point, more_point[other]])
    order = np.argsort(center, kind="stable")
    return center[order], point[order]
