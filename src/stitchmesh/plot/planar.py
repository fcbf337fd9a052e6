"""Meshes drawn in the plane: quads filled by subarea, bars, nodes, and the node numbers,
each placed in the widest free wedge between its node's edges at a size that fits."""

from __future__ import annotations

import numpy as np

from ..cells import cell_type_info
from ..mesh import Mesh
from .common import (
    EDGE_COLOR,
    MID_NODE_SCALE,
    NO_SET_COLOR,
    add_legend,
    cell_groups,
    cell_set_handles,
    corner_mask,
    mesh_edges,
    palette,
    planar_points,
    points_per_unit,
    typical_length,
)

_FONT_MIN, _FONT_MAX = 5.0, 10.0  # points, node numbers
_DIGIT_WIDTH, _TEXT_HEIGHT = 0.64, 1.0  # of the font size: DejaVu Sans digits, line box


# -- node numbers ------------------------------------------------------------------------
def _label_edges(mesh: Mesh, segments: np.ndarray) -> np.ndarray:
    """Node pairs that the node numbers keep clear of, (e, 2).

    The drawn `segments`; for ``quad9`` also the (undrawn) links from the cell
    centre to its four mid-edge nodes, so that the centre's number sits in a
    corner of its cell like the others, not on an arbitrary side.
    """
    if mesh.cell_type != "quad9":
        return segments
    links = mesh.cells[:, [[8, 4], [8, 5], [8, 6], [8, 7]]].reshape(-1, 2)
    return np.concatenate([segments, links])


def _label_directions(xy: np.ndarray, edges: np.ndarray, n: int):
    """For each node, the direction of the widest free wedge between its edges.

    Returns
    -------
    angle : (n,) float ndarray
        Direction of the wedge's bisector, radians.
    half : (n,) float ndarray
        Half the wedge's opening, radians, at most pi / 2.
    """
    ends = np.concatenate([edges[:, 0], edges[:, 1]])
    others = np.concatenate([edges[:, 1], edges[:, 0]])
    delta = xy[others] - xy[ends]
    theta = np.arctan2(delta[:, 1], delta[:, 0])
    order = np.lexsort((theta, ends))
    ends, theta = ends[order], theta[order]
    count = np.bincount(ends, minlength=n)
    start = np.concatenate([[0], np.cumsum(count)[:-1]])
    following = np.arange(len(ends)) + 1
    last = start + count - 1
    following[last[count > 0]] = start[count > 0]
    gap = theta[following] - theta
    gap[gap <= 0] += 2 * np.pi  # the wrap-around gap (and a lone edge: 2 pi)
    middle = theta + 0.5 * gap
    # widest gap; among equal ones (a structured grid), the one nearest up-right
    score = np.round(gap, 6) + 1e-3 * np.cos(middle - np.pi / 4)
    best = np.lexsort((score, ends))
    angle = np.full(n, 0.25 * np.pi)  # a node on no edge: up-right, all room
    half = np.full(n, 0.5 * np.pi)
    has = count > 0
    chosen = best[last[has]]
    angle[has] = middle[chosen]
    half[has] = np.minimum(0.5 * gap[chosen], 0.5 * np.pi)
    return angle, half


def _label_room(digits) -> np.ndarray:
    """Edge length, in font sizes, that a label of `digits` digits needs.

    Two neighbouring nodes of a structured grid put their labels in the same
    quarter, so a label must fit within an edge: about
    ``0.5 hypot(w, h) + w / 2`` plus a gap, w and h the label's width and height.
    """
    width = _DIGIT_WIDTH * np.asarray(digits, dtype=float)
    return 0.5 * np.hypot(width, _TEXT_HEIGHT) + 0.5 * width + 0.25


def _font_sizes(shortest: np.ndarray, typical: float, digits: np.ndarray) -> np.ndarray:
    """Font sizes (points) of the node labels, (n,) float ndarray.

    One size for the mesh, set by its short edges on screen (the 10th
    percentile of their lengths), and smaller only at nodes whose own shortest
    edge leaves no room for it.
    """
    common = np.clip(typical / _label_room(digits.max()), _FONT_MIN, _FONT_MAX)
    return np.clip(shortest / _label_room(digits), _FONT_MIN, common)


def _place_labels(at: np.ndarray, edges: np.ndarray, digits: np.ndarray, fontsize=None):
    """Font sizes and offsets of the node labels.

    Parameters
    ----------
    at : (n, 2) float ndarray
        Node positions in points (equal aspect).
    edges : (e, 2) int ndarray
    digits : (n,) int ndarray
        Characters of each label.
    fontsize : float, optional
        A fixed size; by default :func:`_font_sizes`, then reduced where two
        labels would still overlap (labels in a concave row, e.g. inside a
        cavity, converge).

    Returns
    -------
    size : (n,) float ndarray
    offsets : (n, 2) float ndarray
        From each node to its label's centre, in points.
    reach : float
        How far (points) the farthest label extends from its node.
    """
    from scipy.spatial import cKDTree

    n = len(at)
    lengths = np.linalg.norm(at[edges[:, 1]] - at[edges[:, 0]], axis=1)
    shortest = np.full(n, np.inf)
    np.minimum.at(shortest, edges.ravel(), np.repeat(lengths, 2))
    if fontsize is None:
        size = _font_sizes(shortest, float(np.percentile(lengths, 10)), digits)
    else:
        size = np.full(n, float(fontsize))
    angle, half = _label_directions(at, edges, n)
    direction = np.column_stack([np.cos(angle), np.sin(angle)])

    def overlaps(offsets, width, height):
        """Pairs of labels whose boxes (with a small gap) overlap, and by how much."""
        centre = at + offsets
        reach = float(np.hypot(width, height).max())
        pairs = cKDTree(centre).query_pairs(reach, output_type="ndarray").reshape(-1, 2)
        i, j = pairs[:, 0], pairs[:, 1]
        gap = 0.1 * np.maximum(size[i], size[j])
        apart = centre[i] - centre[j]
        short = np.column_stack([0.5 * (width[i] + width[j]), 0.5 * (height[i] + height[j])])
        short = short + gap[:, None] - np.abs(apart)
        both = (short > 0).all(axis=1)
        return pairs[both], apart[both], short[both]

    for _ in range(8):  # shrink the crowded labels
        width, height = _DIGIT_WIDTH * size * digits, _TEXT_HEIGHT * size
        diagonal = np.hypot(width, height)
        # far enough along the bisector to clear both edges of the wedge, but not
        # past the middle of the node's shortest edge
        clear = 0.5 * diagonal / np.sin(np.maximum(half, 0.2)) + 0.2 * size
        distance = np.minimum(clear, np.maximum(0.55 * shortest, 0.5 * diagonal))
        offsets = distance[:, None] * direction
        if fontsize is not None:
            break
        pairs, _, _ = overlaps(offsets, width, height)
        crowded = np.unique(pairs)
        crowded = crowded[size[crowded] > _FONT_MIN]
        if not len(crowded):
            break
        size[crowded] = np.maximum(0.88 * size[crowded], _FONT_MIN)
    for _ in range(8):  # at the smallest size: push still overlapping labels apart
        pairs, apart, short = overlaps(offsets, width, height)
        if not len(pairs):
            break
        # along the axis where they overlap least, half the overlap each
        axis = np.argmin(short, axis=1)
        rows = np.arange(len(pairs))
        push = np.zeros((len(pairs), 2))
        push[rows, axis] = 0.5 * short[rows, axis] * np.where(apart[rows, axis] >= 0, 1.0, -1.0)
        np.add.at(offsets, pairs[:, 0], push)
        np.add.at(offsets, pairs[:, 1], -push)
    reach = float((np.hypot(*offsets.T) + 0.5 * np.hypot(width, height)).max())
    return size, offsets, reach


def _draw_numbers_2d(ax, xy: np.ndarray, edges: np.ndarray, number_base: int, fontsize=None):
    """Node numbers next to the nodes, in the widest free wedge of each; returns the size."""
    from matplotlib import patheffects

    n = len(xy)
    labels = [str(k + number_base) for k in range(n)]
    digits = np.array([len(label) for label in labels])
    # room for the labels outside the mesh, then the placement at the final scale
    _, _, reach = _place_labels(xy * points_per_unit(ax), edges, digits, fontsize)
    reach /= points_per_unit(ax)
    lower, upper = xy.min(axis=0) - reach, xy.max(axis=0) + reach
    ax.set_xlim(lower[0], upper[0])
    ax.set_ylim(lower[1], upper[1])
    size, offsets, _ = _place_labels(xy * points_per_unit(ax), edges, digits, fontsize)
    stroke = [patheffects.withStroke(linewidth=max(1.5, 0.3 * float(size.max())),
                                     foreground="white", alpha=0.85)]
    for k in range(n):  # one Text artist per node: small meshes only
        text = ax.annotate(labels[k], xy[k], xytext=offsets[k], textcoords="offset points",
                           ha="center", va="center", fontsize=size[k], color="black",
                           path_effects=stroke, gid=f"node-{k}", annotation_clip=False)
        text.set_in_layout(False)
    return float(size.max())


# -- the mesh --------------------------------------------------------------------------
def draw_planar(ax, mesh: Mesh, numbers: bool, color_by, legend, number_base, fontsize) -> None:
    """Draw a mesh in the plane (quads, or bars in 1D or 2D space) into the 2D Axes `ax`,
    as :func:`~stitchmesh.plot.plot_mesh` describes."""
    from matplotlib.collections import LineCollection, PolyCollection

    info = cell_type_info(mesh.cell_type)
    xy = planar_points(mesh)
    edges, edge_cell = mesh_edges(mesh)
    ax.set_aspect("equal", adjustable="datalim" if mesh.dim == 1 else "box")
    pad = 0.04 * float(np.ptp(xy, axis=0).max())
    lower, upper = xy.min(axis=0) - pad, xy.max(axis=0) + pad
    ax.set_xlim(lower[0], upper[0])
    ax.set_ylim(lower[1], upper[1])
    handles = []
    groups, names = cell_groups(mesh)
    colors = palette(max(len(names), 1))  # one spare colour: np.where indexes it
    if info.dim == 2:
        # corners and mid nodes in turn around each cell: polygons along the curved sides
        polygons = xy[mesh.cells[:, info.outline]]
        cells = PolyCollection(polygons, label="cells", edgecolors="none")
        if color_by == "cell_set":
            face = np.where(groups[:, None] >= 0, colors[groups], NO_SET_COLOR)
            face[:, 3] = 0.45
            cells.set_facecolor(face)
        elif color_by == "quality":
            from ..quality import scaled_jacobians

            cells.set_array(scaled_jacobians(mesh.points, mesh.cells, mesh.cell_type))
            cells.set_cmap("viridis")
            cells.set_clim(0.0, 1.0)
            ax.get_figure().colorbar(cells, ax=ax, label="scaled Jacobian", shrink=0.8)
        else:
            cells.set_facecolor("none")
        ax.add_collection(cells)
        edge_colors = EDGE_COLOR
    else:  # bars: coloured by cell set
        edge_colors = (np.where(groups[edge_cell, None] >= 0, colors[groups[edge_cell]],
                                (0.25, 0.25, 0.25, 1.0)) if color_by == "cell_set"
                       else EDGE_COLOR)
    if color_by == "cell_set":
        handles = cell_set_handles(mesh, three_d=False)
    typical = typical_length(xy, mesh) * points_per_unit(ax)  # an edge, corner to corner
    width = float(np.clip(0.05 * typical, 0.25, 1.2 if info.dim == 2 else 2.5))
    ax.add_collection(LineCollection(xy[edges], colors=edge_colors, linewidths=width,
                                     label="edges"))
    if numbers or info.dim == 1 or info.order > 1:  # mid nodes are always shown
        size = float(np.clip(0.12 * typical / info.order, 1.0, 4.0))  # diameter, points
        corner = corner_mask(mesh)
        ax.plot(xy[corner, 0], xy[corner, 1], "o", color="black", markersize=size,
                linestyle="none", label="nodes")
        if not corner.all():
            ax.plot(xy[~corner, 0], xy[~corner, 1], "o", color="black",
                    markersize=MID_NODE_SCALE * size, linestyle="none", label="mid nodes")
    if numbers:
        _draw_numbers_2d(ax, xy, _label_edges(mesh, edges), number_base, fontsize)
    if mesh.dim == 1:
        ax.set_yticks([])
    add_legend(ax, handles, legend, "cell sets")
