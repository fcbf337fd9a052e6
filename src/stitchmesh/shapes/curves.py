"""Curved edges of blocks: arcs, polylines and splines, placed by arc length and checked as
curves (:mod:`stitchmesh.shapes.blocks` explains the ``edges`` table)."""

from __future__ import annotations

import re
from collections.abc import Mapping

import numpy as np

from ..errors import ParameterError, ParameterTypeError
from ._grid import is_numeric

__all__ = ["CURVE_SAMPLES", "EDGE_KINDS", "check_edges", "curve_points", "edge_nodes",
           "segments_cross"]

EDGE_KINDS = ("arc", "polyline", "spline")
"""The curves an edge may follow."""

_KEY = re.compile(r"\s*(\d+)\s*-\s*(\d+)\s*")
_SPLINE_SAMPLES = 64  # per spline segment (and 16 per node), for its arc length
_STRAIGHT = 1e-9  # an arc point closer than this (relative) to the chord is on it


# -- curves along an edge --------------------------------------------------------------
def curve_points(kind: str, points: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Points of an edge curve at fractions `t` of its arc length.

    Parameters
    ----------
    kind : str
        ``"arc"``, ``"polyline"`` or ``"spline"`` (:data:`EDGE_KINDS`).
    points : (k + 2, dim) float ndarray
        The first end, the curve's points, the last end. For an arc, ``k = 1``:
        the point the arc passes through. Checked by the caller (distinct
        consecutive points; an arc point off the chord).
    t : (m,) float ndarray
        Increasing fractions of the arc length in [0, 1].

    Returns
    -------
    (m, dim) float ndarray
        On the curve; the ends (``t`` 0 and 1) are ``points[0]`` and
        ``points[-1]`` exactly.
    """
    t = np.asarray(t, dtype=float)
    start, end = points[0], points[-1]
    if kind == "arc":
        result = _arc(start, points[1], end, t)
    elif kind == "polyline":
        lengths = np.linalg.norm(np.diff(points, axis=0), axis=1)
        along = np.concatenate([[0.0], np.cumsum(lengths)])
        result = np.stack([np.interp(t * along[-1], along, points[:, d])
                           for d in range(points.shape[1])], axis=1)
    else:
        result = _spline(points, t)
    result[t == 0.0] = start
    result[t == 1.0] = end
    return result


def _arc(start, through, end, t):
    """The arc from `start` through `through` to `end`, at fractions `t` of its angle."""
    chord = end - start
    length = np.linalg.norm(chord)
    e1 = chord / length
    offset = through - start
    px = offset @ e1
    perpendicular = offset - px * e1
    py = np.linalg.norm(perpendicular)
    e2 = perpendicular / py
    cy = (px * px + py * py - length * px) / (2.0 * py)  # the centre is (length / 2, cy)
    radius = np.hypot(0.5 * length, cy)
    first = np.arctan2(-cy, -0.5 * length)
    sweep = (first - np.arctan2(-cy, 0.5 * length)) % (2.0 * np.pi)
    phi = first - t * sweep
    x = 0.5 * length + radius * np.cos(phi)
    y = cy + radius * np.sin(phi)
    return start + x[:, None] * e1 + y[:, None] * e2


def _spline(points, t):
    from scipy.interpolate import CubicSpline

    knots = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    spline = CubicSpline(knots, points, bc_type="not-a-knot")  # 3 points: a parabola
    samples = max(_SPLINE_SAMPLES * (len(points) - 1), 16 * len(t))
    dense = np.linspace(0.0, knots[-1], samples + 1)
    along = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(spline(dense), axis=0),
                                                            axis=1))])
    return spline(np.interp(t * along[-1], along, dense))


def _show(value) -> str:
    if isinstance(value, np.ndarray):
        value = value.tolist()
    text = repr(list(value) if isinstance(value, tuple) else value)
    return text if len(text) <= 80 else text[:77] + "..."


def _edge_key(key, allowed) -> tuple[tuple[int, int], bool]:
    """The (first, last) vertex of the edge named `key` and whether it is given reversed."""
    listing = ", ".join(f"{a}-{b}" for a, b in allowed)
    match = _KEY.fullmatch(key) if isinstance(key, str) else None
    if match is None:
        raise ParameterTypeError(f"expected edge keys 'a-b' naming two vertices ({listing}), "
                                 f"got {_show(key)}", field="edges", value=key)
    pair = (int(match[1]), int(match[2]))
    if pair in allowed:
        return pair, False
    if pair[::-1] in allowed:
        return pair[::-1], True
    raise ParameterError(f"{key!r} is not an edge of the block; expected one of {listing}",
                         field="edges", value=key)


def check_edges(edges, vertices: np.ndarray, allowed) -> dict:
    """The curved edges of a block, checked, in the block's directions.

    Parameters
    ----------
    edges : mapping or None
        ``{"a-b": {kind: value}}`` as the shape takes it (module docstring).
    vertices : (corners, dim) float ndarray
    allowed : sequence of (int, int)
        The block's edges, (first, last) in its directions.

    Returns
    -------
    dict of (int, int) to (str, ndarray)
        For each curved edge of `allowed`, its kind and its (k + 2, dim)
        points from the edge's first vertex to its last (see :func:`curve_points`).

    Raises
    ------
    ParameterError
        With ``field="edges"``, naming the edge: a key that is no edge, an edge
        given twice, not exactly one curve kind, points of the wrong shape, two
        consecutive points that coincide, an arc point on the straight line
        through the edge's ends.
    """
    if edges is None:
        return {}
    if not isinstance(edges, Mapping):
        raise ParameterTypeError(f"expected a mapping of edges 'a-b' to curves, got "
                                 f"{_show(edges)}", field="edges", value=edges)
    dim = vertices.shape[1]
    curves: dict = {}
    for key, curve in edges.items():
        pair, backwards = _edge_key(key, allowed)
        if pair in curves:
            raise ParameterError(f"edge {key!r} is given twice (as {pair[0]}-{pair[1]} and "
                                 f"{pair[1]}-{pair[0]}); expected each edge once",
                                 field="edges", value=key)
        if not (isinstance(curve, Mapping) and len(curve) == 1 and next(iter(curve)) in
                EDGE_KINDS):
            raise ParameterError(f"edge {key}: expected one curve, {{arc = point}}, "
                                 f"{{polyline = points}} or {{spline = points}}, got "
                                 f"{_show(curve)}", field="edges", value=curve)
        (kind, value), = curve.items()
        array = np.asarray(value, dtype=float) if is_numeric(value) else None
        if kind == "arc":
            good = array is not None and array.shape == (dim,)
            array = None if not good else array[None, :]
            expected = f"a point of {dim} numbers"
        else:
            good = array is not None and array.ndim == 2 and array.shape[1] == dim and len(array)
            expected = f"an array of points of {dim} numbers each, at least one"
        if not good or not np.isfinite(array).all():
            raise ParameterError(f"edge {key}: {kind}: expected {expected}, got {_show(value)}",
                                 field="edges", value=value)
        if backwards:
            array = array[::-1]
        points = np.concatenate([vertices[pair[0]][None], array, vertices[pair[1]][None]])
        steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
        scale = np.ptp(vertices, axis=0).max()
        if (steps <= _STRAIGHT * scale).any():
            raise ParameterError(f"edge {key}: {kind}: two consecutive points (the vertices "
                                 f"{pair[0]}, {pair[1]} included) coincide, got "
                                 f"{_show(value)}; expected distinct points",
                                 field="edges", value=value)
        if kind == "arc":
            chord = points[2] - points[0]
            offset = points[1] - points[0]
            off = offset - (offset @ chord) / (chord @ chord) * chord
            if np.linalg.norm(off) <= _STRAIGHT * np.linalg.norm(chord):
                raise ParameterError(f"edge {key}: arc: the point {_show(value)} is on the "
                                     f"straight line through vertices {pair[0]} and "
                                     f"{pair[1]}; expected a point off it (or leave the edge "
                                     f"straight)", field="edges", value=value)
        if kind != "arc":  # an arc (less than a turn) never meets itself
            _check_simple(kind, points, key, value)
        curves[pair] = (kind, points)
    return curves


CURVE_SAMPLES = 256
"""Samples per segment of a spline for the check that it does not meet itself."""


def _check_simple(kind: str, points: np.ndarray, key, value) -> None:
    """Refuse a polyline or spline that crosses or touches itself, as a curve: its own
    segments (a polyline) or a dense sampling (a spline), whatever the divisions."""
    chain = points if kind == "polyline" else curve_points(
        kind, points, np.linspace(0.0, 1.0, CURVE_SAMPLES * (len(points) - 1) + 1))
    if points.shape[1] == 2:
        crossing = segments_cross(chain, closed=False)
        where, what = (None if crossing is None else crossing[2]), "crosses itself"
    else:
        where, what = _comes_back(chain), "comes back onto itself (a loop)"
    if where is not None:
        raise ParameterError(f"edge {key}: {kind}: the curve {what} near "
                             f"{np.round(where, 6).tolist()}, got {_show(value)}; expected a "
                             f"curve that does not cross or loop over itself",
                             field="edges", value=value)


def _comes_back(chain: np.ndarray):
    """A point where the (k, 3) chain comes back within a step of itself after running
    away from it (a loop in space), or None."""
    from scipy.spatial import cKDTree

    steps = np.linalg.norm(np.diff(chain, axis=0), axis=1)
    along = np.concatenate([[0.0], np.cumsum(steps)])
    reach = float(steps.max())
    pairs = cKDTree(chain).query_pairs(reach, output_type="ndarray")
    if not len(pairs):
        return None
    i, j = pairs.min(axis=1), pairs.max(axis=1)
    far = np.flatnonzero(along[j] - along[i] > 4.0 * reach)
    return None if not far.size else chain[i[far[0]]]


def edge_nodes(vertices: np.ndarray, curves: dict, pair: tuple[int, int],
                t: np.ndarray) -> np.ndarray:
    """(len(t), dim) nodes of the edge `pair` at arc-length fractions `t`."""
    start, end = vertices[pair[0]], vertices[pair[1]]
    if pair not in curves:
        nodes = start + t[:, None] * (end - start)
        nodes[t == 1.0] = end
        return nodes
    kind, points = curves[pair]
    return curve_points(kind, points, t)


def segments_cross(polygon: np.ndarray, closed: bool = True):
    """Two non-adjacent edges of the closed `polygon` ((n, 2)) that meet, or None (with
    ``closed=False``: of the open chain through its points).

    Returns
    -------
    tuple (int, int, (2,) float ndarray) or None
        The numbers of the two edges (edge k from vertex k to k + 1) and a
        point where they meet.
    """
    from scipy.spatial import cKDTree

    a, b = (polygon, np.roll(polygon, -1, axis=0)) if closed else (polygon[:-1], polygon[1:])
    n = len(a)
    lengths = np.linalg.norm(b - a, axis=1)
    pairs = cKDTree(0.5 * (a + b)).query_pairs(float(lengths.max()) * (1 + 1e-9),
                                               output_type="ndarray")
    i, j = pairs.min(axis=1), pairs.max(axis=1)
    keep = (j - i > 1) & ~((i == 0) & (j == n - 1) & closed)
    i, j = i[keep], j[keep]

    def orient(p, q, r):
        return (q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0])

    d1, d2 = orient(a[j], b[j], a[i]), orient(a[j], b[j], b[i])
    d3, d4 = orient(a[i], b[i], a[j]), orient(a[i], b[i], b[j])
    low_i, high_i = np.minimum(a[i], b[i]), np.maximum(a[i], b[i])
    low_j, high_j = np.minimum(a[j], b[j]), np.maximum(a[j], b[j])
    boxes = ((low_i <= high_j) & (low_j <= high_i)).all(axis=1)
    meet = np.flatnonzero((d1 * d2 <= 0) & (d3 * d4 <= 0) & boxes)
    if not meet.size:
        return None
    k = meet[0]
    share = d1[k] / (d1[k] - d2[k]) if d1[k] != d2[k] else 0.0
    return int(i[k]), int(j[k]), a[i[k]] + share * (b[i[k]] - a[i[k]])
