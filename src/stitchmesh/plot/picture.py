"""The picture of one mesh: :func:`plot_mesh` (its cells, edges, nodes and numbers) and
:func:`plot_node_sets` (its named node sets over it)."""

from __future__ import annotations

import numpy as np

from ..cells import cell_type_info
from ..errors import ParameterError
from ..mesh import Mesh
from .common import (
    FIG_WIDTH,
    add_legend,
    auto_numbers,
    check_mesh,
    checked_axes,
    drawn_in_3d,
    figure_size,
    is_3d,
    palette,
    planar_points,
    points_per_unit,
    projected_points,
    root_figure,
    typical_length,
)
from .planar import draw_planar
from .spatial import draw_spatial

_FIG_WIDTH_3D = 8.0


def _title(ax, title, mesh: Mesh) -> None:
    if title is None:
        label = f"{mesh.name}: " if mesh.name else ""
        title = f"{label}n = {mesh.n} nodes, m = {mesh.m} {mesh.cell_type} cells"
    _set_title(ax, title)


def _set_title(ax, title: str) -> None:
    """The title; in 3D just above the drawn box, not at the top of the Axes' square."""
    if not title:
        return
    if not is_3d(ax):
        ax.set_title(title, fontsize="medium")
        return
    where = 1.0
    ax.set_title(title, fontsize="medium", y=where / 0.92)
    for _ in range(4):  # the title changes the layout, which changes the projection a little
        root_figure(ax).draw_without_rendering()  # projects the scene
        points = projected_points(ax)
        if not len(points):
            break
        top = ax.transAxes.inverted().transform(ax.transData.transform(points))[:, 1].max()
        previous, where = where, float(np.clip(top + 0.03, 0.3, 1.0))
        # an explicit y: no automatic moves; Axes3D.set_title lowers it by 8 %
        ax.set_title(title, fontsize="medium", y=where / 0.92)
        if abs(where - previous) < 0.005:
            break


def plot_mesh(mesh: Mesh, ax=None, numbers: bool | None = None, color_by: str | None = "cell_set",
              *, legend: bool | None = None, title: str | None = None, number_base: int = 0,
              fontsize: float | None = None, elev: float = 22.0, azim: float = -58.0):
    """Draw a mesh as in the paper's figures.

    Parameters
    ----------
    mesh : Mesh
        A quad mesh in the plane: cell edges, cells filled by subarea. A
        hexahedral mesh: the boundary faces that face the viewer (the others
        are hidden), shaded by a light beside the viewer, with their edges
        and nodes, as Fig. 4(b) ("only boundary (visible) nodes are shown")
        and ParaView's "Surface With Edges", in a 3D Axes with equal aspect;
        quads and bars in 3D space: their edges. A line mesh: its bars and
        nodes. Cells with mid nodes: each edge as the two
        pieces through its mid node, the mid nodes as small dots.
    ax : matplotlib Axes, optional
        Where to draw (a 3D Axes for a mesh in 3D space); default a new Figure.
    numbers : bool, optional
        Write the node numbers next to the nodes. Default: yes for 2D and 1D
        meshes of at most :data:`AUTO_NUMBERS_MAX_NODES` nodes, no otherwise
        (in 3D only the boundary nodes are numbered, when asked). The font size
        follows the edge lengths on screen; each number sits in the widest
        free angle between the node's edges.
    color_by : {"cell_set", "quality", None}
        Fill of 2D cells (3D boundary faces): by cell set, i.e. by
        subarea (each subarea's name is a cell set; where sets overlap the
        smallest wins), by scaled Jacobian (with a colour bar), or none.
    legend : bool, optional
        Show the cell sets' legend; default when there are two or more.
    title : str, optional
        Default: the mesh name, n and m; ``""`` for none.
    number_base : int
        Number of the first node in the labels: 0 (stitchmesh's numbering,
        default) or 1 (the paper's).
    fontsize : float, optional
        Font size of the node numbers in points (default: adapted).
    elev, azim : float
        View angles of a 3D picture, degrees.

    Returns
    -------
    matplotlib.axes.Axes
        The Axes drawn into (its ``figure`` holds the picture). Node numbers are
        its ``texts``; the cells, edges and nodes its ``collections`` and
        ``lines``, with labels ``"cells"`` (one polygon per cell),
        ``"edges"`` (one segment per distinct edge, or edge half for cells
        with mid nodes), ``"boundary faces"`` (3D solids: the visible faces,
        with their edges), ``"nodes"`` and ``"boundary nodes"`` (the corner
        nodes; in 3D those of the visible faces), ``"mid nodes"`` and
        ``"boundary mid nodes"`` (the other nodes of cells with mid nodes).

    Raises
    ------
    ImportError
        If matplotlib is not installed.
    ValueError
        On an unknown `color_by`, ``color_by="quality"`` for lines or for quads
        in 3D space, or an `ax` of the wrong kind (2D or 3D).
    """
    mesh = check_mesh(mesh)
    if color_by not in ("cell_set", "quality", None):
        raise ParameterError(f"color_by: expected 'cell_set', 'quality' or None, got {color_by!r}")
    info = cell_type_info(mesh.cell_type)
    if color_by == "quality" and (info.dim == 1 or info.dim != mesh.dim):
        where = "" if info.dim == 1 else f" in {mesh.dim}D space"
        raise ParameterError("color_by: 'quality' needs quad cells in the plane or hexahedra "
                             f"(with or without mid nodes), got {mesh.cell_type!r} cells{where}")
    show_numbers = auto_numbers(numbers, mesh)
    width = _FIG_WIDTH_3D if drawn_in_3d(mesh) else FIG_WIDTH
    if show_numbers and not drawn_in_3d(mesh):  # room for the numbers
        width = float(np.clip(0.7 * np.sqrt(mesh.n), FIG_WIDTH, 1.5 * FIG_WIDTH))
    ax = checked_axes(ax, drawn_in_3d(mesh), figure_size(mesh, width, elev, azim))
    if drawn_in_3d(mesh):
        draw_spatial(ax, mesh, show_numbers, color_by, legend, number_base, fontsize, elev, azim)
    else:
        draw_planar(ax, mesh, show_numbers, color_by, legend, number_base, fontsize)
    _title(ax, title, mesh)
    return ax


def plot_node_sets(mesh: Mesh, ax=None, sets=None, *, title: str | None = None,
                   elev: float = 22.0, azim: float = -58.0):
    """The mesh in grey with its named node sets highlighted (supports, loads, interfaces).

    Parameters
    ----------
    mesh : Mesh
    ax : matplotlib Axes, optional
        Where to draw (3D for a mesh in 3D space); default a new Figure.
    sets : sequence of str, optional
        Names of the node sets to show, default all, in the mesh's order.
        Earlier sets are drawn with larger markers, so that a node in several
        sets shows as concentric rings.
    title : str, optional
        Default: the mesh name and the number of sets; ``""`` for none.
    elev, azim : float
        View angles of a 3D picture, degrees.

    Returns
    -------
    matplotlib.axes.Axes
        One scatter collection per set, labelled ``"NAME (count)"``, in the legend.

    Raises
    ------
    ValueError
        If a name in `sets` is not a node set of the mesh.
    """
    mesh = check_mesh(mesh)
    names = list(mesh.node_sets) if sets is None else list(sets)
    missing = [name for name in names if name not in mesh.node_sets]
    if missing:
        raise ParameterError(f"sets: {missing} are not node sets of the mesh "
                             f"(it has {sorted(mesh.node_sets)})")
    three_d = drawn_in_3d(mesh)
    ax = checked_axes(ax, three_d, figure_size(mesh, elev=elev, azim=azim))
    if three_d:
        draw_spatial(ax, mesh, False, None, False, 0, None, elev, azim)
        for collection in ax.collections:  # the mesh as a light backdrop
            collection.set_alpha(0.25)
    else:
        draw_planar(ax, mesh, False, None, False, 0, None)
        for collection in ax.collections:
            collection.set_alpha(0.5)
        for line in ax.lines:
            line.set_alpha(0.3)
    colors = palette(max(len(names), 1))
    markers = "osD^vP*Xph<>"
    points = mesh.points if three_d else planar_points(mesh)
    if three_d:
        largest = 40.0
    else:  # markers about half the distance between neighbouring nodes across
        order = cell_type_info(mesh.cell_type).order
        typical = typical_length(points, mesh) / order * points_per_unit(ax)
        largest = float(np.clip((0.5 * typical) ** 2, 12.0, 80.0))
    handles = []
    for k, name in enumerate(names):
        members = mesh.node_sets[name]
        size = largest * (1.0 - 0.6 * k / max(len(names), 1))
        coords = [points[members, axis] for axis in range(points.shape[1])]
        handles.append(ax.scatter(*coords, s=size, marker=markers[k % len(markers)],
                                  label=f"{name} ({members.size})",
                                  facecolors="none" if k % 2 else colors[k],
                                  edgecolors=colors[k], linewidths=1.2, zorder=3 + k))
    if title is None:
        label = f"{mesh.name}: " if mesh.name else ""
        title = f"{label}{len(names)} node sets" if names else f"{label}no node sets"
    _set_title(ax, title)
    add_legend(ax, handles, True, "node sets")
    return ax
