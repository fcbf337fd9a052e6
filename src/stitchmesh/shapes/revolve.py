"""Solids of revolution: a 2D quad mesh turned about an axis in its plane into hexahedra."""

from __future__ import annotations

import dataclasses

import numpy as np

from ..cells import cell_type_info
from ..checks import finite_number
from ..errors import ParameterError
from ..limits import MAX_COORDINATE
from ..mesh import Mesh
from ..stitch import default_eps, find_coincident_nodes, join
from ._grid import check_divisions, check_grading, check_points, check_size, node_parameters
from .layers import layered, solid_type_of
from .spec import Layout, extruded, param, shape_spec

__all__ = ["FULL_TURN", "MAX_LAYER_ANGLE", "MODEL_SHAPES", "revolve"]

FULL_TURN = 360.0
"""The angle, in degrees, of a revolution that closes on itself."""

MAX_LAYER_ANGLE = 180.0
"""Every layer of elements around the axis turns by less than this many degrees: the
straight edges of linear cells are chords of the circles their nodes turn on, and at
180 degrees the chords pass through the axis and the cells are flat. A full turn
therefore needs at least 3 divisions."""

_SHOWN = 5  # nodes named in an error message


def revolve(section: Mesh, angle, divisions, *, axis="y", center=(0.0, 0.0), grading=None,
            name: str | None = None) -> Mesh:
    r"""Hexahedra swept from a 2D quad mesh turned about an axis in its plane.

    The section lies in the plane z = 0 of space. The axis is the line
    through `center` along `axis`, both in that plane; each section node
    turns about it by the right-hand rule. About the default axis (the y axis
    of the section, as Gmsh's ``Extrude {{0, 1, 0}, {0, 0, 0}, angle}``), the
    section's x becomes the radius and its y the height along the axis: the
    node ``(x, y)`` at angle ``theta`` is ``(x cos theta, y, -x sin theta)``::

            y (axis)                     y
            |  +--+                      |   _.-+--+-._
            |  |  |  section             |  (  |  |   )  the section swept
            |  +--+                      |   `-+--+-'    about y
            +---------- x                +---------- x
                                        /
                                       z

    Parameters
    ----------
    section : Mesh
        A ``"quad"``, ``"quad8"`` or ``"quad9"`` mesh with dim 2 points
        (any :class:`~stitchmesh.Mesh` of quads in the plane, e.g. a
        composed section), wholly on one side of the axis and off it. The
        order of the hexahedra follows it: ``hexahedron``, ``hexahedron20``
        or ``hexahedron27``.
    angle : float
        Degrees to turn, ``0 < angle <= 360``. 360 closes the solid on
        itself (see Returns).
    divisions : int
        Number of element layers around the axis, each turning by less than
        ``MAX_LAYER_ANGLE`` (180) degrees: at least 3 for a full turn.
    axis : {"x", "y"} or (2,) array_like of float
        Direction of the axis in the section's plane; default ``"y"``.
    center : (2,) array_like of float
        A point of the axis; default ``(0, 0)``.
    grading : float, optional
        Ratio of successive layer angles from the start (see
        :func:`stitchmesh.shapes.spacing`); default uniform. With mid nodes,
        the mid level of each layer is at its middle angle, so mid nodes lie
        on the true circles.
    name : str, optional
        Name of the mesh; default the name of `section`.

    Returns
    -------
    Mesh
        Node levels at the angles ``angle * t`` (``t`` the node parameters of
        :func:`~stitchmesh.shapes.spacing`), numbered level by level as by
        :func:`~stitchmesh.shapes.extrude`: node ``i`` of level ``k`` is
        ``i + k n2d`` for ``quad`` and ``quad9`` sections (a ``quad8``
        section keeps only its corner nodes on the mid levels), cell ``j`` of
        layer ``k`` is ``j + k m2d``. Each 2D node set becomes the surface of
        revolution of its nodes, each 2D cell set the set of its prisms.
        A partial turn has ``n2d (nr + 1)`` nodes (``nr = divisions``,
        linear cells) and node sets ``start`` and ``end``, the section at
        angle 0 and at `angle` (replacing 2D sets of those names). A full turn
        is closed by the stitching rule: its last layer is stitched to the
        others by criterion (2), so the nodes of the last level take the
        numbers of the first level's (Theorem 2) and the seam leaves no
        duplicate node and no facet in the boundary: ``n2d nr`` nodes
        (``2 n2d nr`` for ``quad9``, ``(n2d + c2d) nr`` for ``quad8`` with
        ``c2d`` corner nodes), ``m2d nr`` cells, no ``start`` or ``end``.

    Raises
    ------
    ParameterError
        If `section` is not a 2D quad mesh, or touches the axis (naming its
        nodes there: degenerate hexahedra are not valid cells; leave a small
        inner radius, or mesh the core around the axis separately, e.g. an
        extruded :func:`~stitchmesh.shapes.quarter_ellipse`, and stitch it on),
        or lies on both sides of it (naming a node on each side); if `angle`
        is not in ``(0, 360]``, `divisions` not a positive integer or too few
        for the angle, `axis` not a non-zero direction in the plane, `center`
        not two finite numbers, or `grading` not a positive ratio.
    """
    solid_type_of(section)
    angle = finite_number(angle, "angle", positive=True)
    if angle > FULL_TURN:
        raise ParameterError(field="angle", value=angle,
                             expected=f"degrees in (0, {FULL_TURN:g}] (a full turn at most)")
    full = angle == FULL_TURN
    (count,) = check_divisions(divisions, 1)
    (ratio,) = check_grading(grading, 1)
    direction = _in_plane_axis(axis)
    center = check_points(center, (2,), "center")
    order = cell_type_info(section.cell_type).order
    check_size(section.m * count, 3, order, "a revolution", field="divisions")
    t = node_parameters(count, ratio, order)
    widest = angle * float(np.diff(t[::order]).max())
    if widest >= MAX_LAYER_ANGLE:
        least = int(np.floor(angle / MAX_LAYER_ANGLE)) + 1
        raise ParameterError(
            f"expected layers of less than {MAX_LAYER_ANGLE:g} degrees, got {count} "
            f"division(s) of {angle:g} degrees with a layer of {widest:g} (at least {least} "
            f"divisions{', uniform' if ratio != 1.0 else ''})", field="divisions",
            value=divisions)
    side = _side_of_axis(section, direction, center)
    theta = np.deg2rad(angle) * t
    levels = _turned(section.points, direction, center, theta)
    if np.abs(levels).max() > MAX_COORDINATE:
        raise ParameterError(field="center", value=center.tolist(), expected=(
            f"an axis whose turned section stays within {MAX_COORDINATE:g} of the origin "
            "(distances would overflow)"))
    # Prisms from level k to k + 1 are positive when the sweep moves the section towards
    # +z (its normal): it does where the section lies left of the axis (right-hand rule).
    reverse = side < 0
    _check_layers(section, direction, center, theta if ratio != 1.0 else theta[:order + 1],
                  order, reverse)
    if not full:
        return layered(section, levels, reverse=reverse, level_sets={"start": 0, "end": -1},
                       name=name)
    last = len(t) - 1 - order  # the first level of the last layer
    first_layers = layered(section, levels[: last + 1], reverse=reverse, name=name)
    last_layer = layered(section, levels[last:], reverse=reverse, name=name)
    seam = find_coincident_nodes(first_layers, last_layer)
    return join(first_layers, last_layer, seam, name=section.name if name is None else name)


def _check_layers(section: Mesh, direction: np.ndarray, center: np.ndarray,
                  theta: np.ndarray, order: int, reverse: bool) -> None:
    """Validate (as the Mesh constructor does: positive Jacobians) one layer of each angle.

    A layer's cells are the cells of the turn of the section by that layer's
    angle, turned further as a rigid body, which keeps every Jacobian; so one
    layer per distinct angle stands for all (one for uniform layers).

    Parameters
    ----------
    theta : (order * k + 1,) float ndarray
        Node level angles, radians, of the layers to check.
    """
    steps = theta[order::order] - theta[:-order:order]
    for step in steps:
        local = step * np.linspace(0.0, 1.0, order + 1)
        layered(section, _turned(section.points, direction, center, local),
                reverse=reverse).validate()


def _in_plane_axis(axis) -> np.ndarray:
    """`axis` as a (2,) unit vector in the section's plane."""
    if isinstance(axis, str):
        if axis.lower() in ("x", "y"):
            return np.eye(2)["xy".index(axis.lower())]
        raise ParameterError(field="axis", value=axis, expected=(
            "'x', 'y' or a direction [dx, dy] in the section's plane (the axis of a "
            "revolution lies in that plane; about 'z' the section would turn in itself)"))
    try:
        vector = check_points(axis, (2,), "axis")
    except ParameterError:
        raise ParameterError(field="axis", value=axis, expected=(
            "'x', 'y' or a direction [dx, dy] in the section's plane")) from None
    norm = float(np.hypot(*vector))
    if norm == 0.0:
        raise ParameterError(field="axis", value=axis, expected="a non-zero direction [dx, dy]")
    return vector / norm


def _side_of_axis(section: Mesh, direction: np.ndarray, center: np.ndarray) -> int:
    """+1 if `section` lies left of the axis (seen along `direction`), -1 if right.

    A node closer to the axis than the coincidence radius of criterion (2)
    (:func:`~stitchmesh.stitch.default_eps`) is on it: turned, it would
    coincide with its own copies.
    """
    offset = section.points - center
    distance = direction[0] * offset[:, 1] - direction[1] * offset[:, 0]  # signed
    tolerance = default_eps(section, section)
    on_axis = np.flatnonzero(np.abs(distance) < tolerance)
    if len(on_axis):
        boundary = section.boundary.facets[:, :2]
        edges = np.sort(boundary[np.isin(boundary, on_axis).all(axis=1)], axis=1)
        along = (f", along its edge{'s' if len(edges) > 1 else ''} "
                 f"{_listing([f'{a}-{b}' for a, b in edges])}" if len(edges) else "")
        raise ParameterError(
            f"the section {section.name!r} touches the axis of revolution at "
            f"node{'s' if len(on_axis) > 1 else ''} {_nodes(section, on_axis)}{along}, "
            "where the hexahedra would be degenerate; leave a small inner radius (move the "
            "section off the axis), or mesh the core around the axis separately (e.g. an "
            "extruded quarter_ellipse) and stitch it on", field="section")
    left, right = np.flatnonzero(distance > 0), np.flatnonzero(distance < 0)
    if len(left) and len(right):
        raise ParameterError(
            f"the section {section.name!r} crosses the axis of revolution: node "
            f"{_nodes(section, left[:1])} lies on one side, node {_nodes(section, right[:1])} "
            "on the other; the turned cells would overlap. Keep the section on one side of "
            "the axis (check axis and center)", field="section")
    return 1 if len(left) else -1


def _nodes(section: Mesh, nodes: np.ndarray) -> str:
    shown = [f"{i} {tuple(round(float(c), 6) for c in section.points[i])}"
             for i in nodes[:_SHOWN]]
    return _listing(shown, len(nodes))


def _listing(items, total: int | None = None) -> str:
    total = len(items) if total is None else total
    text = ", ".join(str(item) for item in items[:_SHOWN])
    return text + (f" and {total - _SHOWN} more" if total > _SHOWN else "")


def _turned(points: np.ndarray, direction: np.ndarray, center: np.ndarray,
            theta: np.ndarray) -> np.ndarray:
    """The section's points turned by each of the angles `theta` about the axis.

    Parameters
    ----------
    points : (n2d, 2) float ndarray
    direction : (2,) float ndarray
        Unit direction of the axis.
    center : (2,) float ndarray
    theta : (levels,) float ndarray
        Radians.

    Returns
    -------
    (levels, n2d, 3) float ndarray
        Level 0 is the section itself at z = 0, bit for bit when ``theta[0] = 0``.
    """
    u = np.array([direction[0], direction[1], 0.0])
    offset = np.zeros((len(points), 3))
    offset[:, :2] = points - center
    along = (offset @ u)[:, None] * u  # the part on the axis, which stays
    radial = offset - along
    normal = np.cross(u, radial)  # radial turned by 90 degrees (right-hand rule)
    c, s = np.cos(theta)[:, None, None], np.sin(theta)[:, None, None]
    levels = along + c * radial + s * normal
    levels[..., :2] += center
    if theta[0] == 0.0:
        levels[0, :, :2], levels[0, :, 2] = points, 0.0
    return levels



def _revolve_layout(params, section: Layout) -> Layout:
    """The section's layout swept about the axis; its layers each below
    :data:`MAX_LAYER_ANGLE` (a full turn takes at least 3)."""
    swept = extruded(section, levels=("start", "end"))
    angle = params.get("angle")
    if not isinstance(angle, int | float) or not 0 < angle <= FULL_TURN:
        return swept
    least = int(angle // MAX_LAYER_ANGLE) + 1
    if least <= 1:
        return swept
    return dataclasses.replace(swept, minimums={swept.names.index("nz"): least})

MODEL_SHAPES = {
    "revolve": shape_spec(revolve, {
        "section": param("section", required=True,
                         doc="a 2D subarea table (shape, parameters, transforms, sets), on "
                             "one side of the axis and off it"),
        "angle": param("number", required=True, positive=True,
                       doc="degrees to turn about the axis, at most 360 (a closed full "
                           "turn)"),
        "divisions": param("integer", required=True, positive=True,
                           doc="element layers around the axis, each below 180 degrees"),
        "axis": param("axis", doc="direction of the axis in the section's plane: 'x', 'y' "
                                  "or [dx, dy]; default 'y' (the section's x becomes the "
                                  "radius)"),
        "center": param("numbers", 2, doc="a point [x, y] of the axis; default [0, 0]"),
        "grading": param("number", positive=True, doc="ratio of successive layer angles"),
    }, 3, "hexahedra swept about an axis in the plane of a 2D section",
        layout=lambda params, section: _revolve_layout(params, section)),
}
"""The model file's shapes of this module (:mod:`stitchmesh.shapes.spec`)."""
