"""Element sizes a build can stitch: each part's shortest edge against its coordinates.

:func:`check_scales` refuses, before any stitching, a part whose elements are so
small that the coincidence radius of criterion (2) underflows or drowns in the
rounding of the coordinates (a ``size`` of ``1e-300`` built with ``eps = 0`` and
infinite aspect ratios), naming the subarea, the shortest edge and the bound.
"""

from __future__ import annotations

import numpy as np

from ..arrays import row_max
from ..cells import cell_type_info
from ..errors import MeshFileError
from ..limits import MIN_EDGE_LENGTH
from ..mesh import Mesh
from ..tolerances import MIN_EDGE_RELATIVE
from .parse import Model

__all__ = ["check_mesh_scale", "check_scales", "refused_parts", "scale_problem", "shortest_edge"]

_CHUNK = 1 << 16


def shortest_edge(mesh: Mesh) -> float:
    """The shortest distance between two corners joined by an edge of a cell of `mesh`,
    measured as criterion (2) measures (the largest coordinate difference: no squares
    to underflow); 0.0 for a degenerate cell."""
    edges = cell_type_info(mesh.cell_type).edges
    if len(edges) == 0 or mesh.m == 0:
        return float("inf")
    shortest = np.inf
    for start in range(0, mesh.m, _CHUNK):
        cells = mesh.cells[start:start + _CHUNK]
        gaps = mesh.points[cells[:, edges[:, 1]]] - mesh.points[cells[:, edges[:, 0]]]
        shortest = min(shortest, float(_lengths(gaps).min()))
    return shortest


def _lengths(gaps: np.ndarray) -> np.ndarray:
    """The largest absolute coordinate of each (..., dim) difference, a coordinate at a
    time (numpy reduces the short last axis slowly): (...) floats."""
    return row_max(np.abs(gaps).reshape(-1, gaps.shape[-1])).reshape(gaps.shape[:-1])


def scale_problem(mesh: Mesh) -> str | None:
    """Why the elements of `mesh` are too small to stitch or measure, or None: its
    shortest edge below :data:`~stitchmesh.limits.MIN_EDGE_LENGTH`, or below
    :data:`~stitchmesh.tolerances.MIN_EDGE_RELATIVE` times its largest coordinate or
    extent."""
    if mesh.m == 0:
        return None
    edge = shortest_edge(mesh)
    low, high = mesh.bounding_box
    scale = float(max(np.abs(low).max(), np.abs(high).max(), (high - low).max()))
    if edge < MIN_EDGE_LENGTH:
        bound = f"below {MIN_EDGE_LENGTH:g}: its powers (areas, volumes, the stiffness) underflow"
    elif edge < MIN_EDGE_RELATIVE * scale:
        bound = (f"below {MIN_EDGE_RELATIVE:g} times the size or coordinates ({scale:.3g}): "
                 "the coincidence radius would drown in their rounding and the cells would "
                 "have aspect ratios beyond any use")
    else:
        return None
    return f"an element edge of {edge:.3g} in {mesh.name!r} is {bound}"


def check_mesh_scale(mesh: Mesh, path) -> Mesh:
    """`mesh` (read from `path`), or a :class:`~stitchmesh.errors.MeshFileError` naming
    the file when its elements are too small (:func:`scale_problem`)."""
    problem = scale_problem(mesh)
    if problem is not None:
        raise MeshFileError(f"{problem}; use another unit of length", file=path,
                            field="points")
    return mesh


def check_scales(model: Model, parts: list[Mesh], owners: list) -> None:
    """Refuse a part of the build whose elements are too small (:func:`scale_problem`).

    The parts that share one cells array (the copies of a pattern) are measured
    together, a chunk of copies at a time.

    Raises
    ------
    ModelError
        Naming the subarea (``owners[k].path``) of the first such part.
    """
    refused = refused_parts(parts)
    if refused:
        first = min(refused)
        problem = scale_problem(parts[first])
        raise model.error(owners[first].path, f"{problem}; use larger sizes or another unit "
                                              "of length")


def refused_parts(parts: list[Mesh]) -> list[int]:
    """The indices of the `parts` that :func:`scale_problem` refuses, in no set order.

    Parts that share one cells array of at most ``_CHUNK`` cells (the copies of a
    pattern) are measured together: each edge of the cells once, for a chunk of
    copies at a time."""
    groups: dict = {}
    for k, part in enumerate(parts):
        key = (id(part.cells), part.cell_type, part.points.shape)
        groups.setdefault(key, []).append(k)
    refused = []
    for members in groups.values():
        first = parts[members[0]]
        if len(members) == 1 or first.m > _CHUNK:
            refused += [k for k in members if scale_problem(parts[k]) is not None]
            continue
        if first.m == 0:
            continue
        edges = cell_type_info(first.cell_type).edges
        # each edge once (|a - b| is |b - a| exactly)
        pairs = np.unique(np.sort(first.cells[:, edges].reshape(-1, 2), axis=1), axis=0)
        step = max(1, _CHUNK // first.m)
        for start in range(0, len(members), step):
            chosen = members[start:start + step]
            points = np.stack([parts[k].points for k in chosen], axis=1)  # (n, copies, dim)
            low, high = points.min(axis=0), points.max(axis=0)
            scale = np.maximum(np.maximum(np.abs(low).max(axis=1), np.abs(high).max(axis=1)),
                               (high - low).max(axis=1))
            if len(pairs):
                gaps = points[pairs[:, 1]] - points[pairs[:, 0]]  # (edges, copies, dim)
                edge = _lengths(gaps).min(axis=0)
            else:
                edge = np.full(len(chosen), np.inf)
            bad = (edge < MIN_EDGE_LENGTH) | (edge < MIN_EDGE_RELATIVE * scale)
            refused += [chosen[i] for i in np.flatnonzero(bad).tolist()]
    return refused
