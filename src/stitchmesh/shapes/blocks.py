"""General blocks: a quadrilateral with curved sides, a hexahedron with curved edges.

Both are one structured block given by its corners (``vertices``) and, optionally,
curved edges between them (``edges``), meshed by transfinite (Coons) interpolation
of the edges' nodes (:func:`~stitchmesh.shapes._grid.coons_patch` on each side;
:func:`transfinite_block` inside a hexahedron). An edge is straight unless
``edges`` gives it a curve, keyed ``"a-b"`` by the two vertices it joins (the
convention of OpenFOAM's blockMesh, ``arc 0 1 (x y z)``):

=============== =================================== ==========================================
curve           value                               the edge from vertex a to vertex b is
=============== =================================== ==========================================
``arc``         a point ``[x, y(, z)]``             the arc of the circle through a, the point
                                                    and b, passing through the point
``polyline``    points ``[[x, y(, z)], ...]``       the straight segments a, p1, ..., pk, b
``spline``      points ``[[x, y(, z)], ...]``       the cubic spline through a, p1, ..., pk, b
                                                    (not-a-knot ends, chord-length parameter)
=============== =================================== ==========================================

The points run from a to b: ``"1-0"`` is the edge ``"0-1"`` with its points in
the other order. Nodes are placed along every edge by arc length, at the
fractions of :func:`~stitchmesh.shapes._grid.node_parameters` (the grading of
the edge's direction; with ``order=2`` the parameter midpoints too, so mid nodes
lie on the curve). The interior blends the edges with the same parameters, so a
block whose edges are all straight is the bilinear (trilinear) block of its
corners, and two blocks that give a shared edge the same curve and divisions
conform along it.
"""

from __future__ import annotations

import numpy as np

from .. import geometry
from ..arrays import cell_boxes
from ..errors import MeshError, ParameterError
from ..mesh import Mesh
from ._grid import (
    block_mesh,
    check_divisions,
    check_grading,
    check_order,
    check_points,
    check_size,
    coons_patch,
    finish_order,
    node_parameters,
)
from .curves import CURVE_SAMPLES, EDGE_KINDS, check_edges, curve_points, edge_nodes, segments_cross
from .spec import EDGES, GRADING, box_edges, layout, param, shape_spec

__all__ = [
    "EDGE_KINDS",
    "HEXAHEDRON_EDGES",
    "MODEL_SHAPES",
    "QUADRILATERAL_EDGES",
    "check_edges",
    "check_not_overlapping",
    "curve_points",
    "hexahedron",
    "quadrilateral",
    "transfinite_block",
]

QUADRILATERAL_EDGES = ((0, 1), (3, 2), (0, 3), (1, 2))
"""The edges of a :func:`quadrilateral` as (first, last) vertex, in the block's
directions: bottom and top along ``i`` (divisions[0]), left and right along ``j``."""

HEXAHEDRON_EDGES = ((0, 1), (3, 2), (4, 5), (7, 6),
                    (0, 3), (1, 2), (4, 7), (5, 6),
                    (0, 4), (1, 5), (3, 7), (2, 6))
"""The edges of a :func:`hexahedron` as (first, last) vertex, in the block's
directions: four along ``i`` (at (j, k) = (0, 0), (1, 0), (0, 1), (1, 1)), four
along ``j`` (at (i, k) likewise), four along ``k`` (at (i, j) likewise)."""

_QUADRILATERAL_SIDES = {"j0": "bottom", "i1": "right", "j1": "top", "i0": "left"}
_HEXAHEDRON_SIDES = {"i0": "xmin", "i1": "xmax", "j0": "ymin", "j1": "ymax", "k0": "zmin",
                     "k1": "zmax"}

# -- checks of the whole block -----------------------------------------------------------
def _meshed(grid: np.ndarray, name: str, sides: dict, order: int, field: str,
            what: str) -> Mesh:
    """:func:`block_mesh` of `grid`, an inverted or degenerate cell an error naming `field`."""
    try:
        return block_mesh(grid, name, sides, order)
    except MeshError as error:
        if error.field != "cells":
            raise
        found = error.detail.split(" (check")[0]
        raise ParameterError(f"the {what} folds over: {found}; expected {field} that keep "
                             f"every cell positively oriented", field=field) from None


# -- the quadrilateral ------------------------------------------------------------------
def quadrilateral(vertices, divisions, *, edges=None, grading=None,
                  name: str = "quadrilateral", order: int = 1,
                  serendipity: bool = False) -> Mesh:
    """A quadrilateral with straight or curved sides, one structured block (Fig. 2(a)).

    With straight sides (no `edges`) the block is the bilinear map of a grid
    onto a convex quadrilateral. With curved sides the nodes of each side are
    placed along its curve by arc length, and the interior by transfinite
    (Coons) interpolation of the four sides::

        3 ---- top ---- 2
        |               |         i: vertex 0 to 1 (divisions[0], grading[0])
        left          right       j: vertex 0 to 3 (divisions[1], grading[1])
        |               |
        0 --- bottom -- 1

    Parameters
    ----------
    vertices : (4, 2) array_like of float
        Corners, counter-clockwise. The edge from vertex 0 to 1 is ``bottom``,
        1 to 2 ``right``, 2 to 3 ``top`` and 3 to 0 ``left``.
    divisions : (2,) sequence of int
        Elements along the bottom/top edges and along the left/right edges.
    edges : mapping of str to mapping, optional
        Curved sides, keyed ``"a-b"`` by their vertices (``"0-1"`` is the
        bottom, ``"1-2"`` the right, ``"3-2"`` or ``"2-3"`` the top, ``"0-3"``
        or ``"3-0"`` the left), each ``{"arc": point}``, ``{"polyline":
        points}`` or ``{"spline": points}`` with points from a to b (see
        :mod:`stitchmesh.shapes.blocks`). Sides not named are straight.
    grading : float or (2,) sequence of float, optional
        Ratio of successive element sizes along each direction of `divisions`,
        from vertex 0 (see :func:`stitchmesh.shapes.spacing`); default uniform.
        On a curved side the sizes are arc lengths.
    name : str
        Name of the mesh and of its cell set.
    order : int
        1 for ``quad`` cells, 2 for cells with mid nodes: ``quad9``
        (Lagrange), or ``quad8`` with ``serendipity=True``. Mid nodes are
        placed by the shape's own mapping at the parameter midpoints of the
        elements, so they lie on the curved sides.
    serendipity : bool
        With ``order=2``, ``quad8`` cells (no centre node) instead of ``quad9``.

    Returns
    -------
    Mesh
        ``(nx + 1) * (ny + 1)`` nodes and ``nx * ny`` quads, with node sets
        ``bottom``, ``right``, ``top`` and ``left`` (and facet sets of the same
        names). With ``order=2``, ``(2 nx + 1)(2 ny + 1)`` nodes (``quad9``),
        or ``nx ny`` fewer (``quad8``), numbered along the rows of the doubled grid.

    Raises
    ------
    ParameterError
        Naming the parameter: vertices not finite, not counter-clockwise or
        (with straight sides) not convex (``vertices``); a bad curve, curved
        sides that cross each other, turn the boundary clockwise or fold a cell
        over (``edges``); bad divisions, grading or order. With curved sides
        the corners need not make a convex quadrilateral (a ring of 340
        degrees is one block).
    """
    vertices = check_points(vertices, (4, 2), "vertices")
    nx, ny = check_divisions(divisions, 2)
    gx, gy = check_grading(grading, 2)
    order, serendipity = check_order(order, serendipity)
    check_size(nx * ny, 2, order, "a quadrilateral")
    curves = check_edges(edges, vertices, QUADRILATERAL_EDGES)
    edge = np.roll(vertices, -1, axis=0) - vertices
    following = np.roll(edge, -1, axis=0)
    turn = edge[:, 0] * following[:, 1] - edge[:, 1] * following[:, 0]
    if not curves and not (turn > 0).all():
        raise ParameterError(
            f"expected a convex quadrilateral with counter-clockwise corners, "
            f"got {vertices.tolist()}", field="vertices"
        )
    u, v = node_parameters(nx, gx, order), node_parameters(ny, gy, order)
    rows = [edge_nodes(vertices, curves, pair, t)
            for pair, t in zip(QUADRILATERAL_EDGES, (u, u, v, v), strict=True)]
    bottom, top, left, right = rows
    if curves:  # the sides as curves (densely sampled), whatever the divisions
        dense = [edge_nodes(vertices, curves, pair, np.linspace(
            0.0, 1.0, CURVE_SAMPLES + 1 if pair in curves else 2))
            for pair in QUADRILATERAL_EDGES]
        d_bottom, d_top, d_left, d_right = dense
        outline = np.concatenate([d_bottom[:-1], d_right[:-1], d_top[::-1][:-1],
                                  d_left[::-1][:-1]])
        crossing = segments_cross(outline)
        if crossing is not None:
            counts = [len(d_bottom) - 1, len(d_right) - 1, len(d_top) - 1, len(d_left) - 1]
            names = ["bottom (0-1)", "right (1-2)", "top (2-3)", "left (3-0)"]
            first, second = (names[int(np.searchsorted(np.cumsum(counts), k, side="right"))]
                             for k in crossing[:2])
            where = np.round(crossing[2], 6)
            what = (f"the side {first} crosses itself" if first == second else
                    f"the sides {first} and {second} cross each other")
            raise ParameterError(f"{what} near {where.tolist()}; expected curved sides that "
                                 f"bound one region", field="edges")
        if _area(outline) <= 0:
            if _area(vertices) <= 0:
                raise ParameterError(f"expected counter-clockwise corners, got "
                                     f"{vertices.tolist()}", field="vertices")
            raise ParameterError(f"the curved sides turn the boundary clockwise (vertices "
                                 f"{vertices.tolist()}); expected curves that keep it "
                                 f"counter-clockwise", field="edges")
    grid = coons_patch(bottom=bottom, right=right, top=top, left=left, u=u, v=v)
    mesh = _meshed(grid, name, _QUADRILATERAL_SIDES, order, "edges" if curves else "vertices",
                   "quadrilateral")
    return finish_order(mesh, serendipity)


def _area(polygon: np.ndarray) -> float:
    """Signed area of a closed (n, 2) polygon, positive counter-clockwise."""
    x, y = polygon[:, 0], polygon[:, 1]
    return 0.5 * float(x @ np.roll(y, -1) - y @ np.roll(x, -1))


_TETRAHEDRA = np.array([[0, 1, 2, 6], [0, 2, 3, 6], [0, 3, 7, 6], [0, 7, 4, 6],
                        [0, 4, 5, 6], [0, 5, 1, 6]])  # a hexahedron's corners as six tetrahedra
_INSIDE = 1e-6  # barycentric slack: a point on a tetrahedron's face is in it


def check_not_overlapping(mesh: Mesh) -> None:
    """Refuse a hexahedral block that covers some of its space twice.

    A block whose cells all have positive Jacobians can still overlap itself
    (edges that wind more than a turn): then the boundary of the doubly covered
    part is boundary of the block, so a cell at the boundary has its centre
    inside another cell. Each boundary cell's centre (the mean of its corners)
    is tested against the six corner tetrahedra of the cells whose bounding
    boxes hold it.

    Raises
    ------
    ParameterError
        With ``field="edges"``, naming the two cells and the point.
    """
    lower, upper = cell_boxes(mesh.points, mesh.cells[:, :8])
    owners = np.unique(mesh.boundary.owners)
    centres = mesh.points[mesh.cells[owners, :8]].mean(axis=1)
    point, cell = geometry.boxes_holding(centres, lower, upper)
    other = owners[point] != cell
    point, cell = point[other], cell[other]
    if not len(point):
        return
    tetrahedra = mesh.points[mesh.cells[cell, :8]][:, _TETRAHEDRA]  # (p, 6, 4, 3)
    base = tetrahedra[:, :, 0]
    frame = np.swapaxes(tetrahedra[:, :, 1:] - base[:, :, None], -1, -2)  # edges as columns
    usable = np.abs(np.linalg.det(frame)) > 1e-300
    frame = np.where(usable[..., None, None], frame, np.eye(3))
    weights = np.linalg.solve(frame, (centres[point][:, None, :] - base)[..., None])[..., 0]
    inside = usable & (weights > -_INSIDE).all(axis=-1) & (weights.sum(axis=-1) < 1 + _INSIDE)
    hit = np.flatnonzero(inside.any(axis=1))
    if len(hit):
        first = hit[0]
        where = np.round(centres[point[first]], 6).tolist()
        raise ParameterError(
            f"the hexahedron overlaps itself: the centre {where} of cell "
            f"{int(owners[point[first]])} lies in cell {int(cell[first])} too "
            f"({len(np.unique(point[hit]))} boundary cells so); expected edges that bound "
            f"one region", field="edges")


# -- the hexahedron ---------------------------------------------------------------------
def transfinite_block(edges_i, edges_j, edges_k, u, v, w) -> np.ndarray:
    """Transfinite interpolation of a hexahedral block from its twelve edges.

    Parameters
    ----------
    edges_i : (2, 2, nu, 3) float ndarray
        The four edges along ``i``, indexed by the (j, k) end they lie at.
    edges_j : (2, 2, nv, 3) float ndarray
        The four edges along ``j``, indexed by (i, k).
    edges_k : (2, 2, nw, 3) float ndarray
        The four edges along ``k``, indexed by (i, j).
    u, v, w : (nu,), (nv,), (nw,) float ndarray
        Blending parameters in [0, 1] along ``i``, ``j``, ``k``.

    Returns
    -------
    (nu, nv, nw, 3) float ndarray
        ``sum over the edges of (linear blends in the other two directions)
        times the edge, minus twice the trilinear map of the corners``. Each
        face is the :func:`~stitchmesh.shapes._grid.coons_patch` of its four
        edges (computed so, to the bit), each edge the given nodes.
    """
    phi_u = np.stack([1.0 - u, u])  # (2, nu)
    phi_v = np.stack([1.0 - v, v])
    phi_w = np.stack([1.0 - w, w])
    corners = edges_i[:, :, [0, -1]]  # (j, k, i-end, 3)
    grid = (np.einsum("bv,cw,bcux->uvwx", phi_v, phi_w, edges_i)
            + np.einsum("au,cw,acvx->uvwx", phi_u, phi_w, edges_j)
            + np.einsum("au,bv,abwx->uvwx", phi_u, phi_v, edges_k)
            - 2.0 * np.einsum("au,bv,cw,bcax->uvwx", phi_u, phi_v, phi_w, corners))
    for c, end in ((0, 0), (1, -1)):  # faces k = 0 and k = end: edges i at (j, c), j at (i, c)
        grid[:, :, end] = coons_patch(edges_i[0, c], edges_j[1, c], edges_i[1, c],
                                      edges_j[0, c], u, v)
    for b, end in ((0, 0), (1, -1)):  # faces j = const: edges i at (b, k), k at (i, b)
        grid[:, end, :] = coons_patch(edges_i[b, 0], edges_k[1, b], edges_i[b, 1],
                                      edges_k[0, b], u, w)
    for a, end in ((0, 0), (1, -1)):  # faces i = const: edges j at (a, k), k at (a, j)
        grid[end, :, :] = coons_patch(edges_j[a, 0], edges_k[a, 1], edges_j[a, 1],
                                      edges_k[a, 0], v, w)
    return grid


_CORNER_INDEX = np.array([[[0, 4], [3, 7]], [[1, 5], [2, 6]]])  # vertex at (i, j, k) ends


def hexahedron(vertices, divisions, *, edges=None, grading=None, name: str = "hexahedron",
               order: int = 1, serendipity: bool = False) -> Mesh:
    """A hexahedral block from 8 vertices with straight or curved edges.

    The vertices are numbered as in OpenFOAM's blockMesh: 0, 1, 2, 3 the face
    ``zmin`` of the block, counter-clockwise seen from the side of 4, 5, 6, 7
    (the face ``zmax``), vertex 4 above 0, 5 above 1, and so on::

              7 --------- 6
             /|          /|        i: vertex 0 to 1 (divisions[0], grading[0])
            4 --------- 5 |        j: vertex 0 to 3 (divisions[1], grading[1])
            | 3 --------|-2        k: vertex 0 to 4 (divisions[2], grading[2])
            |/          |/
            0 --------- 1

    so that (0->1, 0->3, 0->4) is right-handed. With straight edges the block
    is the trilinear map of a grid onto the corners; with curved edges the
    nodes of each edge are placed along its curve by arc length, each face is
    the Coons patch of its four edges and the inside their transfinite
    interpolation (:func:`transfinite_block`). Two blocks that share a face
    with the same edges and divisions conform.

    Parameters
    ----------
    vertices : (8, 3) array_like of float
        Corners in the order above.
    divisions : (3,) sequence of int
        Elements along ``i``, ``j`` and ``k``.
    edges : mapping of str to mapping, optional
        Curved edges, keyed ``"a-b"`` by the vertices they join (any of the
        twelve: ``0-1``, ``1-2``, ``2-3``, ``3-0``, ``4-5``, ``5-6``, ``6-7``,
        ``7-4``, ``0-4``, ``1-5``, ``2-6``, ``3-7``, in either order), each
        ``{"arc": point}``, ``{"polyline": points}`` or ``{"spline": points}``
        with points from a to b (see :mod:`stitchmesh.shapes.blocks`). Edges
        not named are straight.
    grading : float or (3,) sequence of float, optional
        Ratio of successive element sizes along each direction, from vertex 0
        (see :func:`stitchmesh.shapes.spacing`); default uniform. On a curved
        edge the sizes are arc lengths.
    name : str
        Name of the mesh and of its cell set.
    order : int
        1 for ``hexahedron`` cells, 2 for cells with mid nodes:
        ``hexahedron27`` (Lagrange), or ``hexahedron20`` with
        ``serendipity=True``; the mid nodes of a curved edge lie on it.
    serendipity : bool
        With ``order=2``, ``hexahedron20`` cells (no face or cell centres)
        instead of ``hexahedron27``.

    Returns
    -------
    Mesh
        ``(ni + 1)(nj + 1)(nk + 1)`` nodes numbered with ``i`` fastest,
        ``ni nj nk`` hexahedra, node (and facet) sets named as :func:`box`'s
        in the block's frame: ``xmin`` (i = 0, vertices 0, 3, 7, 4), ``xmax``
        (1, 2, 6, 5), ``ymin`` (j = 0: 0, 1, 5, 4), ``ymax`` (3, 2, 6, 7),
        ``zmin`` (k = 0: 0, 1, 2, 3), ``zmax`` (4, 5, 6, 7). With ``order=2``,
        the ``(2ni+1)(2nj+1)(2nk+1)`` nodes of the doubled grid
        (``hexahedron27``), without the face and cell centres for
        ``hexahedron20``. With the corners of a box, the mesh is that
        :func:`box` (to rounding).

    Raises
    ------
    ParameterError
        Naming the parameter: vertices not finite or not in the order above
        (a corner of the straight block with a non-positive Jacobian,
        ``vertices``; with curved edges only if the block's cells fold too, so
        that a ring of 340 degrees is one block); a bad curve, curved edges that
        fold a cell over, or edges that make the block overlap itself (wind
        beyond a turn; :func:`check_not_overlapping`) (``edges``); bad
        divisions, grading or order.
    """
    vertices = check_points(vertices, (8, 3), "vertices")
    counts = check_divisions(divisions, 3)
    gradings = check_grading(grading, 3)
    order, serendipity = check_order(order, serendipity)
    check_size(counts[0] * counts[1] * counts[2], 3, order, "a hexahedron")
    curves = check_edges(edges, vertices, HEXAHEDRON_EDGES)
    corners = vertices[_CORNER_INDEX]  # (2, 2, 2, 3) at (i, j, k) ends
    jacobians = np.linalg.det(np.stack([
        np.broadcast_to(corners[1] - corners[0], (2, 2, 2, 3)),
        np.broadcast_to((corners[:, 1] - corners[:, 0])[:, None], (2, 2, 2, 3)),
        np.broadcast_to((corners[:, :, 1] - corners[:, :, 0])[:, :, None], (2, 2, 2, 3)),
    ], axis=-2))
    order_error = None
    if not (jacobians > 0).all():
        bad = sorted(int(k) for k in _CORNER_INDEX[jacobians <= 0])
        order_error = ParameterError(
            f"the corners {bad} of the block have a non-positive Jacobian, got "
            f"{vertices.tolist()}; expected blockMesh's order: 0, 1, 2, 3 counter-clockwise "
            f"seen from 4, 5, 6, 7, with 4 above 0, and a convex block", field="vertices")
        if not curves:  # with curved edges the straight block may fold (a ring of 340°)
            raise order_error
    u, v, w = (node_parameters(d, g, order) for d, g in zip(counts, gradings, strict=True))
    nodes = [edge_nodes(vertices, curves, pair, t)
             for pair, t in zip(HEXAHEDRON_EDGES, [u] * 4 + [v] * 4 + [w] * 4, strict=True)]
    edges_i = np.stack(nodes[0:4]).reshape(2, 2, len(u), 3, order="F")
    edges_j = np.stack(nodes[4:8]).reshape(2, 2, len(v), 3, order="F")
    edges_k = np.stack(nodes[8:12]).reshape(2, 2, len(w), 3, order="F")
    grid = transfinite_block(edges_i, edges_j, edges_k, u, v, w)
    try:
        mesh = _meshed(grid, name, _HEXAHEDRON_SIDES, order, "edges" if curves else "vertices",
                       "hexahedron")
    except ParameterError:
        if order_error is not None:
            raise order_error from None
        raise
    if curves:
        check_not_overlapping(mesh)
    return finish_order(mesh, serendipity)


MODEL_SHAPES = {
    "quadrilateral": shape_spec(quadrilateral, {
        "vertices": param("points", 4, True, doc="4 corners [x, y], counter-clockwise (convex "
                                                 "when every side is straight)"),
        "divisions": param("integers", 2, True, True, doc="elements along bottom/top, "
                                                          "left/right"),
        "grading": param("number|numbers", 2, positive=True, doc=GRADING),
        "edges": param("edges", doc=EDGES),
    }, 2, "a quadrilateral with straight or curved sides (Fig. 2(a))",
        layout=layout("nx ny", {"bottom": "nx", "top": "nx", "left": "ny", "right": "ny"})),
    "hexahedron": shape_spec(hexahedron, {
        "vertices": param("points", 8, True, doc="8 corners [x, y, z] in blockMesh's order: "
                                                 "0-3 counter-clockwise seen from 4-7, 4 "
                                                 "above 0"),
        "divisions": param("integers", 3, True, True,
                           doc="(ni, nj, nk): elements along 0->1, 0->3, 0->4"),
        "grading": param("number|numbers", 3, positive=True,
                         doc="ratio of successive element sizes along each direction of "
                             "divisions, from vertex 0; default uniform"),
        "edges": param("edges", doc=EDGES),
    }, 3, "a hexahedral block from 8 vertices with straight or curved edges",
        layout=layout("nx ny nz", box_edges())),
}
"""The model file's shapes of this module (:mod:`stitchmesh.shapes.spec`)."""
