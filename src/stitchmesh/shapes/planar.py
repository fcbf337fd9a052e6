"""Two-dimensional elementary subareas with elliptic sides (Figs. 2(b)-(d) of the paper); the
quadrilateral of Fig. 2(a) is :func:`stitchmesh.shapes.blocks.quadrilateral`."""

from __future__ import annotations

import numpy as np

from ..checks import finite_number
from ..errors import ParameterError
from ..mesh import Mesh
from ._grid import (
    block_mesh,
    check_divisions,
    check_grading,
    check_order,
    check_points,
    check_positive,
    check_size,
    finish_order,
    node_parameters,
)
from .spec import ORIGIN, RADIAL_GRADING, SIZE, Layout, layout, param, shape_spec

__all__ = ["MODEL_SHAPES", "notched_layout", "notched_rectangle", "quarter_annulus",
           "quarter_ellipse"]

_HALF_PI = 0.5 * np.pi


# -- helpers --------------------------------------------------------------------------
def _segment(start, end, divisions: int, order: int = 1) -> np.ndarray:
    """(order * divisions + 1, 2) uniformly spaced nodes from `start` to `end`, both exact."""
    start, end = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    return start + node_parameters(divisions, 1.0, order)[:, None] * (end - start)


def _quarter_directions(divisions: int, order: int = 1) -> np.ndarray:
    """(order * divisions + 1, 2) points (cos φ, sin φ), φ uniform on [0, π/2], exact at
    both ends (with the half angles between the elements' ends for ``order=2``)."""
    phi = _HALF_PI * node_parameters(divisions, 1.0, order)
    directions = np.stack([np.cos(phi), np.sin(phi)], axis=1)
    directions[0] = (1.0, 0.0)
    directions[-1] = (0.0, 1.0)
    return directions


def _scalar(value, name: str) -> float:
    """`value` as a finite float, or an InputError naming it (a string is not a number)."""
    return finite_number(value, name)


# -- rectangle with an elliptic notch at the top (Fig. 2(b)) ------------------------------
def notched_rectangle(size, notch_radii, divisions, *, notch_x=None, origin=(0.0, 0.0),
                      grading=None, name: str = "notched_rectangle", order: int = 1,
                      serendipity: bool = False) -> Mesh:
    """A rectangle with an elliptic notch in its top edge, as one C-grid block (Fig. 2(b)).

    The rectangle is ``[0, w] x [0, h]`` with ``size = (w, h)``, shifted by
    `origin`; the notch is the part inside the rectangle of the ellipse
    centred at ``(notch_x, h)`` with semi-axes ``notch_radii = (a, b)``. The block's
    inner side is the notch arc, its outer side the rest of the rectangle's
    boundary, its two radial sides straight::

        notch in the middle               notch in the top-left corner (notch_x=0)

        +--top--.         .--top--+       .          .--top--+
        |        `-notch-'        |        `-notch-'         |
        left       (radial       right    left (radial)     right
        |            lines)       |       |                  |
        +---------bottom----------+       +-----bottom-------+

    Block index ``i`` runs counter-clockwise along the outer side (down the
    left side, along the bottom, up the right side); ``j`` runs from the outer
    side (``j = 0``) to the notch (``j = nr``). Each outer node is joined by a
    straight radial line to the point of the ellipse at the same normalized
    angle, ``atan2((y - yc) / b, (x - xc) / a)``, so the radial lines of the
    grid are the rays of the ellipse's normalized frame and every cell is
    convex.

    With the centre at a top corner (`notch_x` 0 or ``w``) the notch is a
    quarter ellipse in that corner, the outer side is the bottom and the far
    vertical side, and the part of the near vertical side below the notch is a
    radial side. Four such corner pieces, rotated or mirrored, form a
    rectangle with an elliptic cavity in its centre (example 1 of the paper).

    Parameters
    ----------
    size : (2,) array_like of float
        Sides ``(w, h)`` of the rectangle along x and y, positive.
    notch_radii : (2,) array_like of float
        Semi-axes ``(a, b)`` of the notch along x and y, positive; the notch
        must fit: ``b < h``, and ``a`` smaller than the distances from the
        centre to both vertical sides (to the far side for a corner notch).
    divisions : (3,) sequence of int
        ``(nx, ny, nr)``: elements along the bottom, along each vertical side
        that is part of the outer side, and radially between the outer side
        and the notch. The outer sides have uniform node spacing, so they
        conform to a :func:`quadrilateral` with the same divisions.
    notch_x : float, optional
        x of the notch centre relative to `origin`, in ``[0, w]``; default
        ``w / 2``. 0 or ``w`` put the notch in a corner.
    origin : (2,) array_like of float
        Position of the rectangle's bottom-left corner; default ``(0, 0)``.
    grading : float, optional
        Radial grading: ratio of each radial element's size to that of its
        neighbour nearer the notch (a geometric progression along every radial
        line). Above 1 the mesh is compacted at the notch (section 3.1 of the
        paper), below 1 at the outer side; default 1, uniform. The outer side
        is always uniform.
    name : str
        Name of the mesh and of its cell set.
    order : int
        1 for ``quad`` cells, 2 for cells with mid nodes: ``quad9``
        (Lagrange), or ``quad8`` with ``serendipity=True``. Mid nodes are
        placed by the shape's own mapping at the parameter midpoints of the
        elements, so they lie on the curved boundaries.
    serendipity : bool
        With ``order=2``, ``quad8`` cells (no centre node) instead of ``quad9``.
        The mid nodes of the notch are the projections of the outer side's
        midpoints, on the ellipse.

    Returns
    -------
    Mesh
        ``(N + 1) * (nr + 1)`` nodes numbered with ``i`` fastest and
        ``N * nr`` quads, where ``N = nx + 2 * ny`` (middle notch) or
        ``N = nx + ny`` (corner notch); with ``order=2``, ``(2 N + 1)(2 nr + 1)``
        nodes (``quad9``) or ``N nr`` fewer (``quad8``). Node sets: ``notch`` (the arc),
        ``bottom``, ``left``, ``right`` and ``top`` (the straight top-edge
        segments), each the nodes of the mesh on that part of the boundary.

    Raises
    ------
    ValueError
        Naming the parameter: non-positive sizes or radii, a notch that does
        not fit (``notch_radii``), a centre outside ``[0, w]`` (``notch_x``),
        bad divisions or grading.
    """
    width, height = (float(s) for s in check_positive(size, 2, "size"))
    a, b = (float(r) for r in check_positive(notch_radii, 2, "notch_radii"))
    nx, ny, nr = check_divisions(divisions, 3)
    (ratio,) = check_grading(grading, 1)
    origin = check_points(origin, (2,), "origin")
    order, serendipity = check_order(order, serendipity)
    check_size((nx + 2 * ny) * nr, 2, order, "a notched rectangle")
    xc = 0.5 * width if notch_x is None else _scalar(notch_x, "notch_x")
    if not 0.0 <= xc <= width:
        raise ParameterError(field="notch_x", value=xc,
                             expected=f"a number in [0, size[0]] = [0, {width:g}]")
    corner_left, corner_right = xc == 0.0, xc == width
    room = width if corner_left or corner_right else min(xc, width - xc)
    if not (a < room and b < height):
        where = "the far side" if corner_left or corner_right else "both vertical sides"
        raise ParameterError(
            f"expected a notch that fits in the rectangle (a < {room:g}, the "
            f"distance from the centre to {where}, and b < size[1] = {height:g}), "
            f"got {[a, b]}", field="notch_radii"
        )

    # the outer side, counter-clockwise, with uniform spacing on each straight piece
    pieces, labels = [], []
    if not corner_left:
        pieces.append(_segment((0.0, height), (0.0, 0.0), ny, order))
        labels.append("left")
    pieces.append(_segment((0.0, 0.0), (width, 0.0), nx, order))
    labels.append("bottom")
    if not corner_right:
        pieces.append(_segment((width, 0.0), (width, height), ny, order))
        labels.append("right")
    outer = np.concatenate([pieces[0], *(p[1:] for p in pieces[1:])])
    count = len(outer) - 1

    # the notch: the outer nodes projected on the ellipse in its normalized frame
    normalized = (outer - (xc, height)) / (a, b)
    direction = normalized / np.linalg.norm(normalized, axis=1, keepdims=True)
    notch = (xc, height) + direction * (a, b)

    t = node_parameters(nr, 1.0 / ratio, order)  # from the outer side (0) to the notch (1)
    grid = outer[:, None, :] + t[None, :, None] * (notch - outer)[:, None, :] + origin

    index = np.arange(grid.shape[0] * grid.shape[1]).reshape(grid.shape[:2], order="F")
    node_sets: dict[str, np.ndarray] = {"notch": index[:, -1]}
    start = 0
    for piece, label in zip(pieces, labels, strict=True):
        node_sets[label] = index[start:start + len(piece), 0]
        start += len(piece) - 1
    first, last = index[0, :], index[count, :]
    node_sets["left" if corner_left else "top"] = first
    if corner_right:
        node_sets["right"] = last
    else:
        node_sets["top"] = np.union1d(node_sets.get("top", []), last).astype(np.intp)
    mesh = block_mesh(grid, name, order=order)
    mesh = mesh.with_sets(node_sets, replace=True)
    return finish_order(mesh, serendipity)


# -- quarter of an elliptic ring (Fig. 2(c)) ----------------------------------------------
def quarter_annulus(inner_radii, outer_radii, divisions, *, origin=(0.0, 0.0), grading=None,
                    name: str = "quarter_annulus", order: int = 1,
                    serendipity: bool = False) -> Mesh:
    """A quarter of an elliptic ring, angles 0 to 90 degrees (the paper's 1/4 torus, Fig. 2(c)).

    The region between the ellipses ``((x - xc) / a1)^2 + ((y - yc) / b1)^2 = 1`` and
    ``((x - xc) / a2)^2 + ((y - yc) / b2)^2 = 1`` with ``x >= xc`` and ``y >= yc``,
    where ``(xc, yc)`` is `origin`. Block index ``i`` runs radially from the inner to
    the outer ellipse, ``j`` counter-clockwise from the x axis to the y axis. The nodes
    lie on straight radial lines at parametric angles ``φ_j = (π/2) j / nc``, node ``(i,
    j)`` at ``(xc + A_i cos φ_j, yc + B_i sin φ_j)`` with ``A_i`` and ``B_i`` going from
    the inner to the outer radii, so both arcs' nodes lie on the true ellipses and match
    the arc of a :func:`quarter_ellipse` with ``nx + ny = nc`` and the same radii.

    Parameters
    ----------
    inner_radii, outer_radii : (2,) array_like of float
        Semi-axes ``(a1, b1)`` and ``(a2, b2)`` along x and y, positive, with
        ``a1 < a2`` and ``b1 < b2``.
    divisions : (2,) sequence of int
        ``(nc, nr)``: elements along each arc, then radially.
    origin : (2,) array_like of float
        Centre of both ellipses (the corner of the quarter with the smallest
        coordinates); default ``(0, 0)``.
    grading : float, optional
        Radial grading: ratio of each radial element's size to that of its
        neighbour nearer the inner ellipse. Above 1 the mesh is compacted at
        the inner ellipse (the cavity, section 3.1 of the paper), below 1 at
        the outer one; default 1, uniform. The arcs are always uniform in
        parametric angle.
    name : str
        Name of the mesh and of its cell set.
    order : int
        1 for ``quad`` cells, 2 for cells with mid nodes: ``quad9``
        (Lagrange), or ``quad8`` with ``serendipity=True``. Mid nodes are
        placed by the shape's own mapping at the parameter midpoints of the
        elements, so they lie on the curved boundaries.
    serendipity : bool
        With ``order=2``, ``quad8`` cells (no centre node) instead of ``quad9``.
        The mid nodes of the arcs are at the half parametric angles, on the
        ellipses.

    Returns
    -------
    Mesh
        ``(nr + 1) * (nc + 1)`` nodes numbered with ``i`` fastest and
        ``nr * nc`` quads; node sets ``inner``, ``outer``, ``start`` (the side
        on the x axis) and ``end`` (on the y axis). With ``order=2``,
        ``(2 nr + 1)(2 nc + 1)`` nodes (``quad9``) or ``nr nc`` fewer (``quad8``).

    Raises
    ------
    ValueError
        Naming the parameter: a non-finite origin, non-positive radii, an outer
        ellipse not enclosing the inner one (``outer_radii``), bad divisions or
        grading.
    """
    center = check_points(origin, (2,), "origin")
    inner = check_positive(inner_radii, 2, "inner_radii")
    outer = check_positive(outer_radii, 2, "outer_radii")
    if not (outer > inner).all():
        raise ParameterError(
            f"expected both radii greater than inner_radii {inner.tolist()}, "
            f"got {outer.tolist()}", field="outer_radii"
        )
    nc, nr = check_divisions(divisions, 2)
    (ratio,) = check_grading(grading, 1)
    order, serendipity = check_order(order, serendipity)
    check_size(nr * nc, 2, order, "a quarter annulus")
    radii = inner + node_parameters(nr, ratio, order)[:, None] * (outer - inner)  # (., 2)
    grid = center + radii[:, None, :] * _quarter_directions(nc, order)[None, :, :]
    mesh = block_mesh(grid, name, {"i0": "inner", "i1": "outer", "j0": "start", "j1": "end"},
                      order)
    return finish_order(mesh, serendipity)


# -- quarter of an ellipse (Fig. 2(d)) ----------------------------------------------------
def quarter_ellipse(radii, divisions, *, origin=(0.0, 0.0), grading=None,
                    name: str = "quarter_ellipse", core=None, order: int = 1,
                    serendipity: bool = False) -> Mesh:
    """A quarter of an ellipse meshed with quads only, as an O-grid quarter (Fig. 2(d)).

    The region ``((x - xc) / a)^2 + ((y - yc) / b)^2 <= 1`` with ``x >= xc`` and ``y >=
    yc``, where ``(xc, yc)`` is `origin`, split into three structured blocks with no
    degenerate cell::

        yaxis
          |
          +-._
          | top `-.  arc
          +------+ `.
          |      |   \\         core:  nx x ny, a rectangle at the centre
          | core |right|        right: nr (radial) x ny (along the arc)
          |      |     |        top:   nr (radial) x nx (along the arc)
          +------+-----+ xaxis

    In the normalized frame ``((x - xc) / a, (y - yc) / b)`` (a unit quarter
    disc) the arc is split at the parametric angle ``θ = (π/2) ny / (nx + ny)``,
    so that its ``nx + ny`` elements are all uniform in parametric angle
    (they match the inner arc of a :func:`quarter_annulus` with
    ``nx + ny`` arc elements). The core is a rectangle with uniform nodes; its far
    corner ``Q`` lies on the 45-degree line through the split point
    ``S = (cos θ, sin θ)``, ``Q = S - (1 - core) min(cos θ, sin θ) (1, 1)``,
    so that the segment QS bisects the corner (for ``nx = ny``, ``Q`` is the
    point at radius `core` on the diagonal). The right and top blocks join the
    core's sides to the arc by straight radial lines. The blocks are joined
    with :func:`stitchmesh.stitch.stitch` in the order core, right, top.

    Parameters
    ----------
    radii : (2,) array_like of float
        Semi-axes ``(a, b)`` along x and y, positive.
    divisions : (3,) sequence of int
        ``(nx, ny, nr)``: the core is ``nx`` by ``ny`` elements, the arc has
        ``ny`` elements on the right block and ``nx`` on the top block, and
        there are ``nr`` elements radially between the core and the arc. The
        side on the x axis has ``nx + nr`` elements, the one on the y axis
        ``ny + nr``.
    origin : (2,) array_like of float
        Centre of the ellipse (the corner of the quarter with the smallest
        coordinates); default ``(0, 0)``.
    grading : float, optional
        Radial grading between the core and the arc: ratio of each radial
        element's size to that of its neighbour nearer the arc. Above 1 the
        mesh is compacted at the arc (the curved boundary, section 3.1 of the
        paper), below 1 at the core; default 1, uniform. The core and the arc
        are always uniform.
    name : str
        Name of the mesh and of its cell set.
    core : float, optional
        Relative size of the core, in ``(0, 1)`` (see above). By default
        ``1 / (1 + nr h)`` with ``h = (π/2) / (nx + ny)`` the arc's element
        angle (so that the radial elements are about as long as the elements
        along the arc), clipped to ``[0.35, 0.75]``.
    order : int
        1 for ``quad`` cells, 2 for cells with mid nodes: ``quad9``
        (Lagrange), or ``quad8`` with ``serendipity=True``. Mid nodes are
        placed by the shape's own mapping at the parameter midpoints of the
        elements, so they lie on the curved boundaries.
    serendipity : bool
        With ``order=2``, ``quad8`` cells (no centre node) instead of ``quad9``.
        The mid nodes of the arc are at the half parametric angles, on the
        ellipse.

    Returns
    -------
    Mesh
        ``(nx + 1)(ny + 1) + nr (nx + ny + 1)`` nodes and
        ``nx ny + nr (nx + ny)`` quads; node sets ``arc``, ``xaxis`` and
        ``yaxis``. With ``order=2``, the node count of the doubled divisions
        ``(2 nx, 2 ny, 2 nr)`` (``quad9``), less one per cell for ``quad8``.

    Raises
    ------
    ValueError
        Naming the parameter: a non-finite origin, non-positive radii, bad
        divisions, grading or core.
    """
    from ..stitch import stitch

    center = check_points(origin, (2,), "origin")
    radii = check_positive(radii, 2, "radii")
    nx, ny, nr = check_divisions(divisions, 3)
    (ratio,) = check_grading(grading, 1)
    order, serendipity = check_order(order, serendipity)
    check_size(nx * ny + nr * (nx + ny), 2, order, "a quarter ellipse")
    if core is None:
        rho = float(np.clip(1.0 / (1.0 + nr * _HALF_PI / (nx + ny)), 0.35, 0.75))
    else:
        rho = _scalar(core, "core")
        if not 0.0 < rho < 1.0:
            raise ParameterError(f"expected a number in (0, 1), got {core!r}", field="core")

    arc = _quarter_directions(nx + ny, order)  # normalized frame, counter-clockwise
    split = order * ny  # the arc's node at the split point
    # the core's far corner: on the 45-degree line through the split point of the arc,
    # so that the line joining them bisects the corner (135 degrees on either side)
    qx, qy = arc[split] - (1.0 - rho) * arc[split].min()
    t = node_parameters(nr, 1.0 / ratio, order)[:, None, None]  # from the core (0) to the arc
    sx, sy = node_parameters(nx, 1.0, order), node_parameters(ny, 1.0, order)

    x, y = np.meshgrid(qx * sx, qy * sy, indexing="ij")
    core_grid = np.stack([x, y], axis=-1)
    right_inner = np.stack([np.full(len(sy), qx), qy * sy], axis=1)
    right_grid = right_inner + t * (arc[: split + 1] - right_inner)
    top_inner = np.stack([qx * sx[::-1], np.full(len(sx), qy)], axis=1)
    top_grid = top_inner + t * (arc[split:] - top_inner)

    blocks = [
        block_mesh(center + radii * core_grid, name, {"j0": "xaxis", "i0": "yaxis"}, order),
        block_mesh(center + radii * right_grid, name, {"i1": "arc", "j0": "xaxis"}, order),
        block_mesh(center + radii * top_grid, name, {"i1": "arc", "j1": "yaxis"}, order),
    ]
    mesh = stitch(stitch(blocks[0], blocks[1]), blocks[2])
    return finish_order(mesh.with_name(name), serendipity)


def notched_layout(params) -> Layout:
    """The side layout of :func:`notched_rectangle` with a subarea's parameters: where the
    notch is decides which sides the radial count runs along (a recessed box sweeps it)."""
    size = params.get("size")
    width = size[0] if isinstance(size, list) else size
    where = params.get("notch_x")
    if where is not None and where == 0:
        return layout("nx ny nr", {"left": "nr", "bottom": "nx", "right": "ny", "top": "nr",
                                   "notch": "nx + ny"}, follow=("notch",))
    if where is not None and where == width:
        return layout("nx ny nr", {"left": "ny", "bottom": "nx", "right": "nr", "top": "nr",
                                   "notch": "nx + ny"}, follow=("notch",))
    return layout("nx ny nr", {"left": "ny", "bottom": "nx", "right": "ny", "top": "nr",
                               "notch": "nx + 2 ny"}, follow=("notch",))

MODEL_SHAPES = {
    "notched_rectangle": shape_spec(notched_rectangle, {
        "size": param("number|numbers", 2, True, True, doc=SIZE),
        "notch_radii": param("numbers", 2, True, True, doc="semi-axes (a, b) of the notch"),
        "divisions": param("integers", 3, True, True,
                           doc="(nx, ny, nr): along the bottom, each outer vertical side, "
                               "radially"),
        "notch_x": param("number", doc="x of the notch centre relative to origin, in "
                                       "[0, size[0]]; default size[0]/2; 0 or size[0]: a "
                                       "corner notch"),
        "origin": param("numbers", 2, doc=ORIGIN),
        "grading": param("number", positive=True, doc=RADIAL_GRADING),
    }, 2, "a rectangle with an elliptic notch in its top edge (Fig. 2(b))",
        layout=notched_layout),
    "quarter_annulus": shape_spec(quarter_annulus, {
        "inner_radii": param("numbers", 2, True, True, doc="semi-axes of the inner ellipse"),
        "outer_radii": param("numbers", 2, True, True, doc="semi-axes of the outer ellipse"),
        "divisions": param("integers", 2, True, True, doc="(nc, nr): along each arc, "
                                                          "radially"),
        "origin": param("numbers", 2, doc=ORIGIN + " (the centre of both ellipses)"),
        "grading": param("number", positive=True, doc=RADIAL_GRADING),
    }, 2, "a quarter of an elliptic ring, the paper's 1/4 torus (Fig. 2(c))",
        layout=layout("nc nr", {"inner": "nc", "outer": "nc", "start": "nr", "end": "nr"})),
    "quarter_ellipse": shape_spec(quarter_ellipse, {
        "radii": param("numbers", 2, True, True, doc="semi-axes (a, b)"),
        "divisions": param("integers", 3, True, True,
                           doc="(nx, ny, nr): core nx x ny, nr radially to the arc"),
        "origin": param("numbers", 2, doc=ORIGIN + " (the centre of the ellipse)"),
        "grading": param("number", positive=True, doc=RADIAL_GRADING),
        "core": param("number", doc="relative size of the core in (0, 1)"),
    }, 2, "a quarter of an ellipse as an O-grid of three blocks (Fig. 2(d))",
        layout=layout("nx ny nr", {"xaxis": "nx + nr", "yaxis": "ny + nr",
                                   "arc": "nx + ny"})),
}
"""The model file's shapes of this module (:mod:`stitchmesh.shapes.spec`)."""
