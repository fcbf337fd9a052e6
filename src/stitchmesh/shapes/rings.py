"""Blocks from given node coordinates: a tensor-product block and a ring sector about a hole.

These are the elementary subareas of an automatically decomposed body
(:mod:`stitchmesh.bodies`), whose sides must take the nodes their neighbours
put there rather than a uniform spacing of their own:

* :func:`tensor_block`: a rectangle or box whose nodes are the tensor product
  of given coordinates along each axis (any spacing);
* :func:`radial_ring`: a whole ring of those lines about a hole in 2D, one
  block closed on itself;
* :func:`radial_block`: the block between given outer nodes (a side of a
  rectangle in 2D, a face of a box in 3D) and an ellipse (ellipsoid) inside,
  each outer node joined by a straight line to its central projection on the
  ellipse, :func:`ray_projection` — the construction of
  :func:`~stitchmesh.shapes.notched_rectangle`'s radial lines.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ..mesh import Mesh
from ._grid import block_mesh, check_size, finish_order, node_parameters

__all__ = ["radial_block", "radial_ring", "ray_projection", "tensor_block"]


def ray_projection(points: np.ndarray, center, radii) -> np.ndarray:
    """Each point moved along the ray from `center` through it onto the ellipse (ellipsoid).

    Parameters
    ----------
    points : (..., dim) float ndarray
        Points other than the centre.
    center : (dim,) array_like of float
    radii : (dim,) array_like of float
        Semi-axes along the coordinate axes.

    Returns
    -------
    (..., dim) float ndarray
        ``center + (p - center) / |(p - center) / radii|``: the point of the
        ellipse at the same normalized angle, on the segment from the centre
        to ``p`` when ``p`` lies outside the ellipse.
    """
    center = np.asarray(center, dtype=float)
    offset = points - center
    scale = np.linalg.norm(offset / np.asarray(radii, dtype=float), axis=-1, keepdims=True)
    return center + offset / scale


def tensor_block(axes: Sequence[np.ndarray], *, name: str,
                 sides: Mapping[str, str] | None = None, order: int = 1,
                 serendipity: bool = False) -> Mesh:
    """A rectangle (box) whose nodes are the tensor product of coordinates along each axis.

    Parameters
    ----------
    axes : sequence of 2 or 3 (k,) float ndarrays
        Increasing node coordinates along x, y (, z); with ``order=2`` every
        other one is a mid node (odd lengths ``2 n + 1``).
    name : str
        Name of the mesh and of its cell set.
    sides : mapping of str to str, optional
        Node (and facet) sets of the block's sides, keyed as
        :func:`~stitchmesh.shapes._grid.block_mesh` keys them (``"i0"`` the
        side at the first x, ``"j1"`` the side at the last y, ...).
    order, serendipity
        As for :func:`~stitchmesh.shapes.box`.

    Returns
    -------
    Mesh
        ``quad`` (``hexahedron``) cells, or their order-2 kinds; nodes numbered
        with x fastest.
    """
    cells = int(np.prod([(len(a) - 1) // order for a in axes]))
    check_size(cells, len(axes), order, "a block")
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    return finish_order(block_mesh(grid, name, dict(sides or {}), order), serendipity)


def radial_block(outer: np.ndarray, center, radii, layers: int, *, grading=None,
                 name: str, outer_name: str | None = None, inner_name: str | None = None,
                 order: int = 1, serendipity: bool = False) -> Mesh:
    """The block between outer nodes and their ray projections on an ellipse (ellipsoid).

    Node ``(i[, j], k)`` lies on the segment from outer node ``o`` (``(i[,
    j])``) to its :func:`ray_projection` ``q``; the lines from the
    outer nodes are rays from `center`, so they never cross. The outer nodes
    run along a straight side (a plane face) that sees the whole ellipse on
    one side.

    Parameters
    ----------
    outer : (ni, 2) or (ni, nj, 3) float ndarray
        The outer nodes (with ``order=2`` the mid nodes between them too).
    center, radii : (dim,) array_like of float
        Centre and semi-axes of the ellipse (ellipsoid), inside the side's
        half plane (half space).
    layers : int
        Elements from the outer side to the ellipse.
    grading : float, optional
        Ratio of each layer's thickness to that of its neighbour nearer the
        ellipse, the same on every line; above 1 the mesh is compacted at the
        ellipse. Default: the layers' distances from the centre grow
        geometrically along each line (uniformly in the logarithm of the
        normalized radius, from 1 at the ellipse to that of ``o``), so that the
        cells are about as wide as they are long when
        ``layers`` is about ``log(radius ratio) / angle between lines``.
    name : str
        Name of the mesh and of its cell set.
    outer_name, inner_name : str, optional
        Node (and facet) sets of the outer side and of the elliptic side.
    order, serendipity
        As for :func:`tensor_block`.

    Returns
    -------
    Mesh
        Positively oriented cells (the outer nodes are taken in the order
        that makes them so).
    """
    outer = np.asarray(outer, dtype=float)
    dim = outer.shape[-1]
    if grading is None:
        center = np.asarray(center, dtype=float)
        steps = np.arange(order * layers + 1) / (order * layers)
        ratio = np.linalg.norm((outer - center) / np.asarray(radii, dtype=float), axis=-1)
        scale = ratio[..., None] ** -steps  # (..., nk): 1 at the outer node, 1/ratio inside
        grid = center + (outer - center)[..., None, :] * scale[..., None]
        grid[..., 0, :] = outer
    else:
        t = node_parameters(layers, 1.0 / grading, order)
        inner = ray_projection(outer, center, radii)
        grid = outer[..., None, :] + t[:, None] * (inner - outer)[..., None, :]
    if _negative(grid, order):
        grid = grid[::-1]
    last = "j" if dim == 2 else "k"
    sides = {}
    if outer_name is not None:
        sides[f"{last}0"] = outer_name
    if inner_name is not None:
        sides[f"{last}1"] = inner_name
    cells = int(np.prod([(s - 1) // order for s in grid.shape[:-1]]))
    check_size(cells, dim, order, "a ring sector")
    return finish_order(block_mesh(grid, name, sides, order), serendipity)


def radial_ring(outer: np.ndarray, center, radii, layers: int, *, grading=None, name: str,
                inner_name: str, outer_sets: Mapping[str, tuple[int, int]] | None = None,
                cell_sets: Mapping[str, tuple[int, int]] | None = None, order: int = 1,
                serendipity: bool = False) -> Mesh:
    """The ring of quads between a closed polygon of outer nodes and an ellipse inside it.

    :func:`radial_block` of the closed polygon, its last line of nodes stitched onto
    its first by construction (the nodes are the same).

    Parameters
    ----------
    outer : (N, 2) float ndarray
        The outer nodes counter-clockwise, each once (with ``order=2`` every
        other one a mid node, N even).
    center, radii, layers, grading, order, serendipity
        As for :func:`radial_block`.
    name : str
        Name of the mesh.
    inner_name : str
        Node (and facet) set of the ellipse.
    outer_sets : mapping of str to (int, int), optional
        Node (and facet) sets of outer nodes ``start`` to ``stop`` (inclusive,
        ``stop`` may be ``N``: the first node again).
    cell_sets : mapping of str to (int, int), optional
        Cell sets of the cells whose outer edges run from outer node ``start``
        to ``stop``.

    Returns
    -------
    Mesh
        ``N / order`` cells around times `layers`; node ``i + N j`` is on line
        ``i`` at layer ``j`` from the outer polygon.
    """
    closed = np.concatenate([outer, outer[:1]])
    block = radial_block(closed, center, radii, layers, grading=grading, name=name,
                         order=order)
    count = len(outer)
    rows = block.n // (count + 1)
    index = np.arange(block.n).reshape(rows, count + 1)
    keep = np.ones(block.n, dtype=bool)
    keep[index[:, -1]] = False
    number = np.cumsum(keep) - 1
    number[index[:, -1]] = number[index[:, 0]]
    cells = number[block.cells]
    node_sets = {inner_name: number[index[-1]]}
    for set_name, (start, stop) in (outer_sets or {}).items():
        node_sets[set_name] = number[index[0, start:stop + 1]]
    around = count // order
    cell_index = np.arange(block.m).reshape(-1, around)
    sets = {set_name: cell_index[:, start // order:stop // order].ravel()
            for set_name, (start, stop) in (cell_sets or {}).items()}
    mesh = Mesh(block.points[keep], cells, block.cell_type, node_sets, sets, name)
    return finish_order(mesh, serendipity)


def _negative(grid: np.ndarray, order: int) -> bool:
    """Whether the first cell of the block grid is negatively oriented."""
    origin = grid[(0,) * (grid.ndim - 1)]
    edges = []
    for axis in range(grid.ndim - 1):
        index = [0] * (grid.ndim - 1)
        index[axis] = order
        edges.append(grid[tuple(index)] - origin)
    return bool(np.linalg.det(np.stack(edges)) < 0)
