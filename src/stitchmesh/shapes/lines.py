"""One-dimensional subareas: straight bars of a frame (definition 1.1 of the paper)."""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ..mesh import Mesh
from ._grid import (
    check_divisions,
    check_grading,
    check_order,
    check_points,
    check_size,
    is_numeric,
    node_parameters,
)
from .spec import GRADING, Layout, layout, param, shape_spec

__all__ = ["MODEL_SHAPES", "line", "polyline"]


def line(start, end, divisions, *, grading=None, name: str = "line", order: int = 1,
         serendipity: bool = False) -> Mesh:
    """A straight bar from `start` to `end` divided into `divisions` line cells.

    Parameters
    ----------
    start, end : (dim,) array_like of float
        End points, dim 1, 2 or 3.
    divisions : int
        Number of cells.
    grading : float, optional
        Ratio of successive cell lengths (default uniform).
    name : str
        Name of the mesh and of its cell set.
    order : int
        1 for ``line`` cells, 2 for ``line3`` cells (with a mid node at the
        parameter midpoint of each cell).
    serendipity : bool
        Accepted with ``order=2`` for symmetry with the other shapes; a line
        has no serendipity variant, the cells are ``line3`` either way.

    Returns
    -------
    Mesh
        ``divisions + 1`` nodes numbered from `start` (``2 divisions + 1``
        with ``order=2``, in order along the bar), node sets ``start`` and ``end``.
    """
    return polyline([start, end], [divisions], grading=None if grading is None else [grading],
                    name=name, order=order, serendipity=serendipity)


def polyline(points, divisions, *, grading=None, name: str = "polyline", order: int = 1,
             serendipity: bool = False) -> Mesh:
    """A chain of straight bars through `points`, each segment divided on its own.

    Parameters
    ----------
    points : (p, dim) array_like of float
        The corners of the chain, p >= 2; consecutive corners must differ.
    divisions : int or (p - 1,) sequence of int
        Cells per segment (one number for all segments).
    grading : float or (p - 1,) sequence of float, optional
        Ratio of successive cell lengths in each segment.
    name : str
        Name of the mesh and of its cell set.
    order : int
        1 for ``line`` cells, 2 for ``line3`` cells.
    serendipity : bool
        Accepted with ``order=2``; the cells are ``line3`` either way.

    Returns
    -------
    Mesh
        Line cells, node sets ``start``, ``end`` and ``corners`` (every given
        point). Nodes in order along the chain; a ``line3`` cell ``k`` is
        ``[2 k, 2 k + 2, 2 k + 1]``.
    """
    array = np.asarray(points, dtype=float) if is_numeric(points) else None
    array = array if array is not None and array.ndim == 2 else None
    if array is None or len(array) < 2 or not 1 <= array.shape[1] <= 3:
        raise ParameterError(f"expected (p, dim) coordinates with p >= 2, got {points!r}",
                             field="points")
    array = check_points(array, array.shape, "points")
    segments = len(array) - 1
    counts = check_divisions([divisions] * segments if np.isscalar(divisions) else divisions,
                             segments)
    if grading is None or np.isscalar(grading):
        grading = [1.0 if grading is None else grading] * segments

    gradings = check_grading(grading, segments)
    order, _ = check_order(order, serendipity)
    check_size(sum(counts), 1, order, "a polyline")
    if (np.linalg.norm(np.diff(array, axis=0), axis=1) == 0).any():
        raise ParameterError("consecutive points must differ", field="points")
    pieces = [
        a + node_parameters(d, g, order)[:-1, None] * (b - a)
        for a, b, d, g in zip(array[:-1], array[1:], counts, gradings, strict=True)
    ]
    nodes = np.concatenate([*pieces, array[-1:]])
    n = len(nodes)
    first = np.arange(0, n - 1, order)
    if order == 1:
        cells, cell_type = np.stack([first, first + 1], axis=1), "line"
    else:
        cells, cell_type = np.stack([first, first + 2, first + 1], axis=1), "line3"
    corners = order * np.concatenate([[0], np.cumsum(counts)])
    return Mesh(nodes, cells, cell_type, {"start": [0], "end": [n - 1], "corners": corners},
                {name: np.arange(len(cells))}, name)


def _polyline_layout(params) -> Layout:
    """One division per segment of a polyline, its target the segment's length (bars
    share only their end nodes: nothing to match)."""
    points = np.asarray(params["points"], dtype=float)
    lengths = np.linalg.norm(np.diff(points, axis=0), axis=1)
    names = tuple(f"n{k}" for k in range(1, len(lengths) + 1))
    return Layout(names, (), tuple(("divisions", k) for k in range(len(names))),
                  lengths=lambda _params: dict(enumerate(lengths.tolist())))


MODEL_SHAPES = {
    "line": shape_spec(line, {
        "start": param("numbers", required=True, doc="first end point (1 to 3 coordinates)"),
        "end": param("numbers", required=True, doc="last end point"),
        "divisions": param("integer", required=True, positive=True, doc="number of bars"),
        "grading": param("number", positive=True, doc=GRADING),
    }, 1, "a straight bar of a frame", layout=layout("n", {"": "n"}, scalar=True)),
    "polyline": shape_spec(polyline, {
        "points": param("points", required=True, doc="corners of the chain, at least 2"),
        "divisions": param("integer|integers", required=True, positive=True,
                           doc="bars per segment (one number for all)"),
        "grading": param("number|numbers", positive=True, doc="per segment, or one for all"),
    }, 1, "a chain of straight bars", layout=_polyline_layout),
}
"""The model file's shapes of this module (:mod:`stitchmesh.shapes.spec`)."""
