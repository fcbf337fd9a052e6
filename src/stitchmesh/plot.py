"""Pictures of meshes with matplotlib (an optional dependency: ``pip install stitchmesh[plot]``).

The pictures are those of the paper's figures:

* :func:`plot_mesh`: a 2D quad mesh with its subareas (cell sets) coloured and,
  for small meshes, the node numbers (Figs. 1-3); a 3D hexahedral mesh by its
  visible boundary faces, shaded, with their edges and nodes, coloured by subarea
  (as Fig. 4(b), and ParaView's "Surface With Edges"); a 1D mesh of bars.
* :func:`plot_renumbering`: node numbers before and after renumbering, side by
  side, with the bandwidth of each.
* :func:`plot_sparsity`: the sparsity pattern of the node graph (nodes sharing
  a cell) before and after renumbering.
* :func:`plot_node_sets`: the named node sets (supports, loads, interfaces).
* :func:`save_figure`: an atomic PNG, SVG or PDF write.

Cells with mid nodes (``line3``, ``quad8``, ``quad9``, ``hexahedron20``,
``hexahedron27``) are drawn with their curved edges as two straight pieces
through the mid node (``CellType.segments``, ``CellType.facet_segments``), 2D
cells as the polygon of their corners and mid nodes in turn
(``CellType.outline``), and their mid nodes (with the centres of ``quad9`` and
the face centres of ``hexahedron27``) as smaller dots than the corners, always
shown, numbered like the corners when numbers are on.

matplotlib is imported inside the functions, so ``import stitchmesh`` does not
need it. Figures are made with :class:`matplotlib.figure.Figure` and the Agg
canvas, not with ``pyplot``: nothing is shown, no global state is touched, and
a figure is freed when it is no longer referenced. Pass ``ax`` to draw into an
Axes of your own (e.g. from ``pyplot.subplots``).

Node numbers are shown 0-based, as everywhere in stitchmesh (the paper counts
from 1); ``number_base=1`` shows the paper's numbering.
"""

from __future__ import annotations

import math
from numbers import Real
from pathlib import Path

import numpy as np

from .cells import cell_type_info
from .errors import ParameterError, ParameterTypeError, ResourceError
from .files import atomic_output
from .limits import MAX_NUMBERED_NODES, MAX_PIXEL_SIDE, MAX_PIXELS
from .mesh import Mesh
from .optional import require
from .topology import boundary_facets, node_adjacency

__all__ = [
    "AUTO_NUMBERS_MAX_NODES",
    "SPY_MAX_NODES",
    "plot_mesh",
    "plot_node_sets",
    "plot_renumbering",
    "plot_sparsity",
    "require_matplotlib",
    "save_figure",
]

AUTO_NUMBERS_MAX_NODES = 150
"""With ``numbers=None``, 2D and 1D meshes of at most this many nodes show their node numbers."""

SPY_MAX_NODES = 4000
"""Above this many nodes, :func:`plot_sparsity` draws a binned image instead of one marker
per entry."""

FORMATS = {".png": "png", ".svg": "svg", ".pdf": "pdf"}
_FIG_WIDTH = 7.0  # inches, of a single panel figure
_FIG_WIDTH_3D = 8.0
_DPI = 150
_FONT_MIN, _FONT_MAX = 5.0, 10.0  # points, node numbers
_DIGIT_WIDTH, _TEXT_HEIGHT = 0.64, 1.0  # of the font size: DejaVu Sans digits, line box
_NO_SET = "(no cell set)"
_EDGE_COLOR = "0.25"
_NO_SET_COLOR = (0.8, 0.8, 0.8, 1.0)
_MID_NODE_SCALE = 0.6  # diameter of a mid node's marker over a corner node's


# -- matplotlib, imported on use --------------------------------------------------------
def require_matplotlib():
    """The matplotlib module; :class:`~stitchmesh.errors.MissingPackageError` (an
    ``ImportError`` saying how to install it) if it is not installed."""
    require("matplotlib.backends.backend_agg", "plotting")
    return require("matplotlib", "plotting")


def _new_figure(figsize):
    """A Figure on an Agg canvas, with constrained layout (no pyplot)."""
    require_matplotlib()
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=figsize, dpi=_DPI, layout="constrained")
    FigureCanvasAgg(figure)
    return figure


def _is_3d(ax) -> bool:
    return getattr(ax, "name", "") == "3d"


def _axes(ax, three_d: bool, figsize):
    """`ax`, checked against the kind the mesh needs, or a new Axes of a new Figure."""
    if ax is None:
        figure = _new_figure(figsize)
        return figure.add_subplot(projection="3d" if three_d else None)
    require_matplotlib()
    if three_d != _is_3d(ax):
        want = "a 3D Axes (projection='3d')" if three_d else "a 2D Axes"
        got = "a 3D Axes" if _is_3d(ax) else "a 2D Axes"
        raise ParameterError(f"ax: this mesh is drawn in {want}, got {got}")
    return ax


def _check_mesh(mesh, name: str = "mesh") -> Mesh:
    if not isinstance(mesh, Mesh):
        raise ParameterTypeError(f"{name}: expected a stitchmesh.Mesh, got {type(mesh).__name__}")
    return mesh


def _drawn_in_3d(mesh: Mesh) -> bool:
    return mesh.dim == 3


def _projected_ratio(extent: np.ndarray, elev: float, azim: float) -> float:
    """Height over width of a box of `extent` (3,) seen from (elev, azim) degrees."""
    corners = np.array(np.meshgrid([0, 1], [0, 1], [0, 1], indexing="ij")).reshape(3, -1).T
    x, y, z = (corners * extent / extent.max()).T
    a, e = np.deg2rad(azim), np.deg2rad(elev)
    across = -np.sin(a) * x + np.cos(a) * y
    up = -np.cos(a) * np.sin(e) * x - np.sin(a) * np.sin(e) * y + np.cos(e) * z
    return float(np.ptp(up) / max(np.ptp(across), 1e-12))


def _figsize(mesh: Mesh, width: float = _FIG_WIDTH, elev: float = 22.0,
             azim: float = -58.0) -> tuple[float, float]:
    if _drawn_in_3d(mesh):
        extent = np.ptp(mesh.points, axis=0)
        extent = np.maximum(extent, 1e-3 * extent.max())
        ratio = _projected_ratio(extent, elev, azim)
        return (width, float(np.clip(0.62 * width * ratio + 1.2, 3.2, 1.1 * width)))
    extent = np.ptp(mesh.points, axis=0)
    if mesh.dim == 1 or extent[1] <= 1e-12 * max(extent[0], 1e-300):
        return (width, 0.4 * width)
    ratio = float(extent[1] / max(extent[0], 1e-300))
    return (width, float(np.clip(0.8 * width * ratio + 0.8, 2.5, 1.4 * width)))


# -- geometry of the picture -----------------------------------------------------------
def _xy(mesh: Mesh) -> np.ndarray:
    """(n, 2) coordinates in the plane of the picture (y = 0 for a 1D mesh)."""
    if mesh.dim == 1:
        return np.column_stack([mesh.points[:, 0], np.zeros(mesh.n)])
    return np.asarray(mesh.points[:, :2])


def _unique_edges(cells: np.ndarray, local_edges: np.ndarray, n: int):
    """Distinct edges of `cells`, (e, 2) sorted node pairs, and the first cell of each."""
    pairs = np.sort(cells[:, local_edges].reshape(-1, 2), axis=1)
    keys = pairs[:, 0].astype(np.int64) * n + pairs[:, 1]
    _, first = np.unique(keys, return_index=True)
    return pairs[first], first // len(local_edges)


def _mesh_edges(mesh: Mesh):
    """Straight pieces of the cell edges, (e, 2), and the cell each comes from, (e,).

    The edges themselves for linear cells; the two halves through the mid node
    of every edge for cells with mid nodes (``CellType.segments``), so that a
    curved edge is drawn through its mid node, not as its chord.
    """
    return _unique_edges(mesh.cells, cell_type_info(mesh.cell_type).segments, mesh.n)


def _typical_length(xy: np.ndarray, mesh: Mesh) -> float:
    """Median corner-to-corner length of the cell edges (chords), in data units."""
    edges = cell_type_info(mesh.cell_type).edges
    chords = np.linalg.norm(xy[mesh.cells[:, edges[:, 1]]] - xy[mesh.cells[:, edges[:, 0]]],
                            axis=-1)
    return float(np.median(chords))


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


def _corner_mask(mesh: Mesh) -> np.ndarray:
    """(n,) bool: the nodes that are a corner of some cell (all nodes of linear cells)."""
    corners = cell_type_info(mesh.cell_type).corners
    mask = np.zeros(mesh.n, dtype=bool)
    mask[mesh.cells[:, :corners]] = True
    return mask


def _cell_groups(mesh: Mesh) -> tuple[np.ndarray, list[str]]:
    """Which cell set colours each cell: (m,) index into the names (-1: none), and the names.

    Where sets overlap, a cell takes the colour of the smallest set holding it
    (the most specific one); names are in the mesh's order.
    """
    names = [name for name, cells in mesh.cell_sets.items() if cells.size]
    label = np.full(mesh.m, -1, dtype=np.intp)
    sizes = [mesh.cell_sets[name].size for name in names]
    for index in sorted(range(len(names)), key=lambda k: -sizes[k]):  # one pass per set
        label[mesh.cell_sets[names[index]]] = index
    used = np.unique(label[label >= 0])
    renumbered = np.full(len(names) + 1, -1, dtype=np.intp)
    renumbered[used] = np.arange(len(used))
    return renumbered[label], [names[k] for k in used]


def _lightened(rgb: np.ndarray) -> np.ndarray:
    """The colours of the faces of a solid: the palette's, a little lighter."""
    return 0.75 * np.asarray(rgb) + 0.25


def _palette(count: int) -> np.ndarray:
    """(count, 4) RGBA colours, distinct for up to 20."""
    import matplotlib as mpl

    table = mpl.colormaps["tab10" if count <= 10 else "tab20"]
    return np.array([table(k % table.N) for k in range(count)])


def _points_per_unit(ax) -> float:
    """Length in points of one data unit along x, after the layout (equal aspect)."""
    figure = _root_figure(ax)
    figure.draw_without_rendering()
    origin, unit = ax.transData.transform([[0.0, 0.0], [1.0, 0.0]])
    return float(np.hypot(*(unit - origin))) * 72.0 / figure.dpi


def _root_figure(artist):
    """The top-level Figure of an Axes or (Sub)Figure."""
    figure = artist if hasattr(artist, "savefig") else artist.figure
    while getattr(figure, "figure", figure) is not figure:  # a SubFigure's parent
        figure = figure.figure
    return figure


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
    _, _, reach = _place_labels(xy * _points_per_unit(ax), edges, digits, fontsize)
    reach /= _points_per_unit(ax)
    lower, upper = xy.min(axis=0) - reach, xy.max(axis=0) + reach
    ax.set_xlim(lower[0], upper[0])
    ax.set_ylim(lower[1], upper[1])
    size, offsets, _ = _place_labels(xy * _points_per_unit(ax), edges, digits, fontsize)
    stroke = [patheffects.withStroke(linewidth=max(1.5, 0.3 * float(size.max())),
                                     foreground="white", alpha=0.85)]
    for k in range(n):  # one Text artist per node: small meshes only
        text = ax.annotate(labels[k], xy[k], xytext=offsets[k], textcoords="offset points",
                           ha="center", va="center", fontsize=size[k], color="black",
                           path_effects=stroke, gid=f"node-{k}", annotation_clip=False)
        text.set_in_layout(False)
    return float(size.max())


def _auto_numbers(numbers, mesh: Mesh) -> bool:
    if numbers is None:
        return not _drawn_in_3d(mesh) and mesh.n <= AUTO_NUMBERS_MAX_NODES
    if numbers and mesh.n > MAX_NUMBERED_NODES:
        raise ResourceError(
            f"{mesh.n:,} node numbers would take minutes to draw and could not be read; "
            f"expected a mesh of at most {MAX_NUMBERED_NODES:,} nodes (draw it without "
            "numbers, or a part of it)", field="numbers", estimate=mesh.n,
            limit=MAX_NUMBERED_NODES)
    return bool(numbers)


def _legend(ax, handles, legend, title=None) -> None:
    if legend is False or not handles or (legend is None and len(handles) < 2):
        return
    columns = 1 if len(handles) <= 14 else 2
    box = ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0),
                    borderaxespad=0.0, frameon=False, fontsize="small", ncols=columns,
                    title=title, title_fontsize="small")
    box.set_in_layout(True)


def _title(ax, title, mesh: Mesh) -> None:
    if title is None:
        label = f"{mesh.name}: " if mesh.name else ""
        title = f"{label}n = {mesh.n} nodes, m = {mesh.m} {mesh.cell_type} cells"
    _set_title(ax, title)


def _set_title(ax, title: str) -> None:
    """The title; in 3D just above the drawn box, not at the top of the Axes' square."""
    if not title:
        return
    if not _is_3d(ax):
        ax.set_title(title, fontsize="medium")
        return
    where = 1.0
    ax.set_title(title, fontsize="medium", y=where / 0.92)
    for _ in range(4):  # the title changes the layout, which changes the projection a little
        _root_figure(ax).draw_without_rendering()  # projects the scene
        points = _projected_points(ax)
        if not len(points):
            break
        top = ax.transAxes.inverted().transform(ax.transData.transform(points))[:, 1].max()
        previous, where = where, float(np.clip(top + 0.03, 0.3, 1.0))
        # an explicit y: no automatic moves; Axes3D.set_title lowers it by 8 %
        ax.set_title(title, fontsize="medium", y=where / 0.92)
        if abs(where - previous) < 0.005:
            break


def _projected_points(ax) -> np.ndarray:
    """(k, 2) projected vertices of the visible collections of a drawn 3D Axes."""
    from matplotlib.collections import PolyCollection

    found = [np.empty((0, 2))]
    for collection in ax.collections:  # projected by the draw (hidden ones are not)
        if not collection.get_visible():
            continue
        segments = collection.get_segments() if hasattr(collection, "get_segments") else []
        if isinstance(collection, PolyCollection):  # faces: their projected polygons
            segments = [path.vertices for path in collection.get_paths()]
        if len(segments):
            found.append(np.concatenate(segments))
        elif len(collection.get_offsets()):
            found.append(np.asarray(collection.get_offsets()))
    found = np.concatenate(found)
    return found[np.isfinite(found).all(axis=1)]


def _cell_set_handles(mesh: Mesh, three_d: bool) -> list:
    """Legend entries of the cell sets as :func:`plot_mesh` colours them."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    groups, names = _cell_groups(mesh)
    colors = _palette(len(names))
    if cell_type_info(mesh.cell_type).dim == 3:  # shaded faces
        handles = [Patch(facecolor=_lightened(colors[k, :3]), edgecolor=_EDGE_COLOR,
                         linewidth=0.5, label=name) for k, name in enumerate(names)]
    elif three_d or cell_type_info(mesh.cell_type).dim == 1:
        handles = [Line2D([], [], color=colors[k], linewidth=2.0, label=name)
                   for k, name in enumerate(names)]
    else:
        handles = [Patch(facecolor=colors[k], alpha=0.6, label=name)
                   for k, name in enumerate(names)]
    if (groups < 0).any() and handles:
        handles.append(Patch(facecolor=(0.8, 0.8, 0.8), label=_NO_SET))
    return handles


# -- plot_mesh -------------------------------------------------------------------------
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
    mesh = _check_mesh(mesh)
    if color_by not in ("cell_set", "quality", None):
        raise ParameterError(f"color_by: expected 'cell_set', 'quality' or None, got {color_by!r}")
    info = cell_type_info(mesh.cell_type)
    if color_by == "quality" and (info.dim == 1 or info.dim != mesh.dim):
        where = "" if info.dim == 1 else f" in {mesh.dim}D space"
        raise ParameterError("color_by: 'quality' needs quad cells in the plane or hexahedra "
                             f"(with or without mid nodes), got {mesh.cell_type!r} cells{where}")
    show_numbers = _auto_numbers(numbers, mesh)
    width = _FIG_WIDTH_3D if _drawn_in_3d(mesh) else _FIG_WIDTH
    if show_numbers and not _drawn_in_3d(mesh):  # room for the numbers
        width = float(np.clip(0.7 * np.sqrt(mesh.n), _FIG_WIDTH, 1.5 * _FIG_WIDTH))
    ax = _axes(ax, _drawn_in_3d(mesh), _figsize(mesh, width, elev, azim))
    if _drawn_in_3d(mesh):
        _plot_3d(ax, mesh, show_numbers, color_by, legend, number_base, fontsize, elev, azim)
    else:
        _plot_2d(ax, mesh, show_numbers, color_by, legend, number_base, fontsize)
    _title(ax, title, mesh)
    return ax


def _plot_2d(ax, mesh: Mesh, numbers: bool, color_by, legend, number_base, fontsize) -> None:
    from matplotlib.collections import LineCollection, PolyCollection

    info = cell_type_info(mesh.cell_type)
    xy = _xy(mesh)
    edges, edge_cell = _mesh_edges(mesh)
    ax.set_aspect("equal", adjustable="datalim" if mesh.dim == 1 else "box")
    pad = 0.04 * float(np.ptp(xy, axis=0).max())
    lower, upper = xy.min(axis=0) - pad, xy.max(axis=0) + pad
    ax.set_xlim(lower[0], upper[0])
    ax.set_ylim(lower[1], upper[1])
    handles = []
    groups, names = _cell_groups(mesh)
    colors = _palette(max(len(names), 1))  # one spare colour: np.where indexes it
    if info.dim == 2:
        # corners and mid nodes in turn around each cell: polygons along the curved sides
        polygons = xy[mesh.cells[:, info.outline]]
        cells = PolyCollection(polygons, label="cells", edgecolors="none")
        if color_by == "cell_set":
            face = np.where(groups[:, None] >= 0, colors[groups], (0.8, 0.8, 0.8, 1.0))
            face[:, 3] = 0.45
            cells.set_facecolor(face)
        elif color_by == "quality":
            from .quality import scaled_jacobians

            cells.set_array(scaled_jacobians(mesh.points, mesh.cells, mesh.cell_type))
            cells.set_cmap("viridis")
            cells.set_clim(0.0, 1.0)
            ax.get_figure().colorbar(cells, ax=ax, label="scaled Jacobian", shrink=0.8)
        else:
            cells.set_facecolor("none")
        ax.add_collection(cells)
        edge_colors = _EDGE_COLOR
    else:  # bars: coloured by cell set
        edge_colors = (np.where(groups[edge_cell, None] >= 0, colors[groups[edge_cell]],
                                (0.25, 0.25, 0.25, 1.0)) if color_by == "cell_set"
                       else _EDGE_COLOR)
    if color_by == "cell_set":
        handles = _cell_set_handles(mesh, three_d=False)
    typical = _typical_length(xy, mesh) * _points_per_unit(ax)  # an edge, corner to corner
    width = float(np.clip(0.05 * typical, 0.25, 1.2 if info.dim == 2 else 2.5))
    ax.add_collection(LineCollection(xy[edges], colors=edge_colors, linewidths=width,
                                     label="edges"))
    if numbers or info.dim == 1 or info.order > 1:  # mid nodes are always shown
        size = float(np.clip(0.12 * typical / info.order, 1.0, 4.0))  # diameter, points
        corner = _corner_mask(mesh)
        ax.plot(xy[corner, 0], xy[corner, 1], "o", color="black", markersize=size,
                linestyle="none", label="nodes")
        if not corner.all():
            ax.plot(xy[~corner, 0], xy[~corner, 1], "o", color="black",
                    markersize=_MID_NODE_SCALE * size, linestyle="none", label="mid nodes")
    if numbers:
        _draw_numbers_2d(ax, xy, _label_edges(mesh, edges), number_base, fontsize)
    if mesh.dim == 1:
        ax.set_yticks([])
    _legend(ax, handles, legend, "cell sets")


def _view_vectors(elev: float, azim: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unit vectors towards the viewer, to the right and up on the screen, for (elev, azim)."""
    a, e = np.deg2rad(azim), np.deg2rad(elev)
    towards = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
    right = np.array([-np.sin(a), np.cos(a), 0.0])
    return towards, right, np.cross(towards, right)


def _visible_faces(mesh: Mesh, elev: float, azim: float):
    """The boundary faces of a solid mesh that the viewer sees, their shading and nodes.

    A face is seen if it faces the viewer and some of it (a node or its centre) is not
    behind another such face (:func:`_hidden`): the faces of a cavity are left out.

    Returns
    -------
    faces : (f, k) int ndarray
        Nodes around each visible boundary face (corners and mid-edge nodes in
        turn), outward, in the order of :func:`~stitchmesh.topology.boundary_facets`.
    owners : (f,) int ndarray
        The cell of each face.
    light : (f,) float ndarray
        Brightness in [0.45, 1]: a light above and to the left of the viewer.
    nodes : (b,) int ndarray
        The nodes of the visible faces that no face hides (with the face centres of
        ``hexahedron27``).
    """
    facets, owners = boundary_facets(mesh)
    rim = cell_type_info(mesh.cell_type).facet_segments
    corners = mesh.points[facets[:, :4]]
    normals = np.cross(corners[:, 2] - corners[:, 0], corners[:, 3] - corners[:, 1])
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)
    towards, right, up = _view_vectors(elev, azim)
    front = normals @ towards > 1e-9  # the back faces are hidden by the front ones
    facets, owners, normals = facets[front], owners[front], normals[front]
    faces = facets[:, rim[:, 0]]
    view = np.column_stack([right, up, towards])
    projected = mesh.points @ view  # (n, 3): screen x, screen y, nearness
    centres = projected[faces].mean(axis=1)
    candidates = np.unique(facets)
    hidden_node = np.zeros(mesh.n, dtype=bool)
    hidden_node[candidates] = _hidden(projected[candidates], projected, faces, centres)
    seen = ~(hidden_node[faces].all(axis=1) & _hidden(centres, projected, faces, centres))
    light = towards + 0.45 * up - 0.35 * right
    brightness = 0.45 + 0.55 * np.clip(normals[seen] @ (light / np.linalg.norm(light)), 0, 1)
    nodes = np.unique(facets[seen])
    return faces[seen], owners[seen], brightness, nodes[~hidden_node[nodes]]


def _hidden(where: np.ndarray, projected: np.ndarray, faces: np.ndarray,
            centres: np.ndarray) -> np.ndarray:
    """Which of the points `where` (q, 3) lie behind one of the `faces`, seen along z.

    Each face (its nodes' `projected` coordinates: screen x, y and nearness z) is
    the fan of triangles from its centre (`centres`, (f, 3)) to its rim. The
    triangles are put in the cells of a grid over the screen, so that a point is
    tested against the few triangles of its cell only.
    """
    k = faces.shape[1]
    a = np.repeat(centres, k, axis=0)
    b = projected[faces].reshape(-1, 3)
    c = projected[np.roll(faces, -1, axis=1)].reshape(-1, 3)
    size = np.ptp(projected, axis=0).max() or 1.0
    tolerance = 1e-6 * size
    lower = np.minimum(a[:, :2], np.minimum(b[:, :2], c[:, :2]))
    upper = np.maximum(a[:, :2], np.maximum(b[:, :2], c[:, :2]))
    origin = projected[:, :2].min(axis=0) - tolerance
    cells = int(np.clip(np.sqrt(len(a)) / 2, 1, 1024))
    step = (projected[:, :2].max(axis=0) + tolerance - origin) / cells

    def cell(xy):
        return np.clip(((xy - origin) / step).astype(np.intp), 0, cells - 1)

    first, last = cell(lower - tolerance), cell(upper + tolerance)
    span = last - first + 1
    counts = span[:, 0] * span[:, 1]
    triangle = np.repeat(np.arange(len(a)), counts)
    local = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
    column = first[triangle, 0] + local % span[triangle, 0]
    row = first[triangle, 1] + local // span[triangle, 0]
    key = row * cells + column
    order = np.argsort(key, kind="stable")
    starts = np.searchsorted(key[order], np.arange(cells * cells + 1))
    point_cell = cell(where[:, :2])
    point_key = point_cell[:, 1] * cells + point_cell[:, 0]
    begin, count = starts[point_key], starts[point_key + 1] - starts[point_key]
    point = np.repeat(np.arange(len(where)), count)
    pair = triangle[order][np.repeat(begin, count) + np.arange(count.sum())
                           - np.repeat(np.cumsum(count) - count, count)]
    e1, e2 = (b - a)[pair], (c - a)[pair]
    d = where[point] - a[pair]
    det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    usable = np.abs(det) > 1e-12 * size * size
    det = np.where(usable, det, 1.0)
    u = (d[:, 0] * e2[:, 1] - d[:, 1] * e2[:, 0]) / det
    v = (e1[:, 0] * d[:, 1] - e1[:, 1] * d[:, 0]) / det
    inside = usable & (u >= -1e-9) & (v >= -1e-9) & (u + v <= 1 + 1e-9)
    nearness = a[pair, 2] + u * e1[:, 2] + v * e2[:, 2]
    behind = inside & (nearness > where[point, 2] + 1e-4 * size)
    hidden = np.zeros(len(where), dtype=bool)
    hidden[point[behind]] = True
    return hidden


def _plot_3d(ax, mesh: Mesh, numbers: bool, color_by, legend, number_base, fontsize,
             elev, azim) -> None:
    from matplotlib.ticker import MaxNLocator

    info = cell_type_info(mesh.cell_type)
    points = mesh.points
    ax.computed_zorder = False  # nodes and numbers over the faces, faces sorted by depth
    ax.set_proj_type("ortho")  # a parallel projection, as the visibility test assumes
    if info.dim == 3:
        nodes = _draw_solid(ax, mesh, color_by, elev, azim)
        node_label = "boundary nodes"
        handles = _cell_set_handles(mesh, three_d=True) if color_by == "cell_set" else []
    else:  # a surface or a frame in space: everything is visible
        handles = _draw_lines_3d(ax, mesh, color_by)
        nodes, node_label = np.arange(mesh.n), "nodes"
    count = len(nodes)
    size = float(np.clip(400.0 / np.sqrt(max(count, 1)), 0.5, 12.0))  # marker area, points^2
    if info.dim == 3:  # dots on shaded faces: small, the edges show the mesh
        size = float(np.clip(2000.0 / max(count, 1), 0.3, 4.0))
    corner = _corner_mask(mesh)[nodes]
    ax.scatter(*points[nodes[corner]].T, s=size, c="black", depthshade=False,
               label=node_label, linewidths=0, zorder=3)
    if not corner.all():
        ax.scatter(*points[nodes[~corner]].T, s=_MID_NODE_SCALE**2 * size, c="black",
                   depthshade=False, zorder=3,
                   label=node_label.replace("nodes", "mid nodes"), linewidths=0)
    lower, upper = mesh.bounding_box
    extent = np.maximum(upper - lower, 1e-3 * float((upper - lower).max()))
    ax.set_xlim(lower[0], lower[0] + extent[0])
    ax.set_ylim(lower[1], lower[1] + extent[1])
    ax.set_zlim(lower[2], lower[2] + extent[2])
    ax.set_box_aspect(extent, zoom=0.95)
    ax.view_init(elev=elev, azim=azim)
    ax.grid(False)  # grid lines would read as mesh edges
    for axis, label, length in zip((ax.xaxis, ax.yaxis, ax.zaxis), "xyz", extent, strict=True):
        bins = int(np.clip(round(5.0 * length / extent.max()), 2, 4))  # short axes: few ticks
        axis.set_major_locator(MaxNLocator(nbins=bins, steps=[1, 2, 2.5, 5, 10]))
        axis.set_label_text(label)
    ax.tick_params(labelsize="x-small", pad=0)
    if numbers:
        size = 6.0 if fontsize is None else float(fontsize)
        for k in nodes:
            text = ax.text(*points[k], f" {k + number_base}", fontsize=size, gid=f"node-{k}",
                           zorder=4)
            text.set_in_layout(False)
    _legend(ax, handles, legend, "cell sets")


def _draw_solid(ax, mesh: Mesh, color_by, elev: float, azim: float) -> np.ndarray:
    """The boundary faces that face the viewer, shaded, with their edges, as ParaView's
    "Surface With Edges"; returns their nodes (the visible boundary nodes)."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    faces, owners, brightness, nodes = _visible_faces(mesh, elev, azim)
    if color_by == "cell_set":
        groups, names = _cell_groups(mesh)
        colors = _palette(max(len(names), 1))
        base = np.where(groups[owners, None] >= 0, colors[groups[owners]], _NO_SET_COLOR)
    elif color_by == "quality":
        import matplotlib as mpl

        from .quality import scaled_jacobians

        quality = scaled_jacobians(mesh.points, mesh.cells, mesh.cell_type)
        base = mpl.colormaps["viridis"](np.clip(quality[owners], 0.0, 1.0))
        mappable = mpl.cm.ScalarMappable(norm=mpl.colors.Normalize(0.0, 1.0), cmap="viridis")
        ax.get_figure().colorbar(mappable, ax=ax, label="scaled Jacobian", shrink=0.6)
    else:
        base = np.tile(_NO_SET_COLOR, (len(faces), 1))
    face_colors = np.array(base, dtype=float)
    if color_by == "cell_set":
        face_colors[:, :3] = _lightened(face_colors[:, :3])
    face_colors[:, :3] = np.clip(face_colors[:, :3] * brightness[:, None], 0.0, 1.0)
    face_colors[:, 3] = 1.0
    width = float(np.clip(12.0 / np.sqrt(max(len(faces), 1)), 0.15, 0.6))
    collection = Poly3DCollection(mesh.points[faces], facecolors=face_colors,
                                  edgecolors=_EDGE_COLOR, linewidths=width, zsort="average",
                                  label="boundary faces", zorder=1)
    ax.add_collection3d(collection)
    return nodes


def _draw_lines_3d(ax, mesh: Mesh, color_by) -> list:
    """The cells of a surface or a frame in space as lines coloured by cell set."""
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    edges, edge_cell = _mesh_edges(mesh)
    handles = []
    line_colors = (0.35, 0.35, 0.35, 1.0)
    if color_by == "cell_set":
        groups, names = _cell_groups(mesh)
        colors = _palette(max(len(names), 1))  # one spare colour: np.where indexes it
        line_colors = np.where(groups[edge_cell, None] >= 0, colors[groups[edge_cell]],
                               (0.35, 0.35, 0.35, 1.0))
        handles = _cell_set_handles(mesh, three_d=True)
    width = float(np.clip(6.0 / np.sqrt(max(len(edges), 1)) * 4, 0.25, 1.0))
    ax.add_collection3d(Line3DCollection(mesh.points[edges], colors=line_colors,
                                         linewidths=width, label="edges", zorder=1))
    return handles


# -- bandwidth -------------------------------------------------------------------------
def _bandwidth(mesh: Mesh) -> int:
    """max |i - j| over the node pairs that share a cell (max over cells of n_max - n_min)."""
    try:
        from .metrics import bandwidth
    except ImportError:
        cells = mesh.cells
        return int((cells.max(axis=1) - cells.min(axis=1)).max())
    return int(bandwidth(mesh))


def _check_pair(before, after) -> tuple[Mesh, Mesh]:
    before = _check_mesh(before, "before")
    if after is None:
        from .renumber import renumber

        after = renumber(before).mesh
    after = _check_mesh(after, "after")
    if (after.n, after.m, after.cell_type) != (before.n, before.m, before.cell_type):
        raise ParameterError(
            f"after: expected a renumbering of `before` (n={before.n}, m={before.m}, "
            f"{before.cell_type}), got n={after.n}, m={after.m}, {after.cell_type}"
        )
    return before, after


def _two_panels(axes, three_d: bool, figsize):
    if axes is None:
        figure = _new_figure(figsize)
        kind = "3d" if three_d else None
        return figure, [figure.add_subplot(1, 2, k, projection=kind) for k in (1, 2)]
    require_matplotlib()
    axes = list(np.ravel(np.asarray(axes, dtype=object)))
    if len(axes) != 2:
        raise ParameterError(f"axes: expected two Axes (before, after), got {len(axes)}")
    return axes[0].get_figure(), axes


def _nodes_by_number(ax, mesh: Mesh):
    """Nodes (the visible boundary nodes of a solid) as dots coloured by their number; returns
    the collection."""
    n = mesh.n
    info = cell_type_info(mesh.cell_type)
    for artist in [*ax.collections, *ax.lines]:  # the black nodes are replaced
        if artist.get_label() in ("boundary nodes", "nodes", "boundary mid nodes", "mid nodes"):
            artist.set_visible(False)
    # marker areas: mid nodes smaller than corners
    scale = np.where(_corner_mask(mesh), 1.0, _MID_NODE_SCALE**2)
    if _is_3d(ax):
        nodes = (np.arange(n) if info.dim != 3 else
                 _visible_faces(mesh, ax.elev, ax.azim)[3])
        size = float(np.clip(600.0 / np.sqrt(len(nodes)), 2.0, 20.0))
        return ax.scatter(*mesh.points[nodes].T, c=nodes, cmap="viridis", vmin=0, vmax=n - 1,
                          s=size * scale[nodes], linewidths=0, depthshade=False, zorder=3,
                          label="node numbers")
    xy = _xy(mesh)
    spacing = _typical_length(xy, mesh) / info.order  # between neighbouring nodes
    size = float(np.clip((0.35 * spacing * _points_per_unit(ax)) ** 2, 2.0, 60.0))
    return ax.scatter(xy[:, 0], xy[:, 1], c=np.arange(n), cmap="viridis", vmin=0, vmax=n - 1,
                      s=size * scale, linewidths=0, zorder=3, label="node numbers")


def plot_renumbering(before: Mesh, after: Mesh | None = None, axes=None,
                     numbers: bool | None = None, *, labels=("before", "after"), **kwargs):
    """Node numbers before and after renumbering, side by side, with each bandwidth.

    Parameters
    ----------
    before, after : Mesh
        The same mesh in two numberings, with equal n, m and cell type; `after`
        defaults to ``stitchmesh.renumber.renumber(before).mesh``.
    axes : pair of matplotlib Axes, optional
        Where to draw; default a new Figure with two panels.
    numbers : bool, optional
        Write the node numbers (default: for 2D meshes of at most
        :data:`AUTO_NUMBERS_MAX_NODES` nodes). Otherwise the nodes (in 3D the
        boundary nodes) are dots coloured by their number, with a colour bar:
        the fronts of the renumbering show as bands of colour.
    labels : (str, str)
        The panels' titles start with these.
    **kwargs
        Passed to :func:`plot_mesh` (``color_by``, ``number_base``, ...).

    Returns
    -------
    matplotlib.figure.Figure
        With the two Axes, titled ``"before: bandwidth B"`` and ``"after: bandwidth B"``,
        B = max |i - j| over the node pairs sharing a cell.

    Raises
    ------
    ValueError
        If the meshes are not the same size, or `axes` is not two Axes.
    """
    before, after = _check_pair(before, after)
    show_numbers = _auto_numbers(numbers, before)
    width, height = _figsize(before, _FIG_WIDTH)
    if _drawn_in_3d(before):  # a 3D Axes draws in a square: as wide as its panel
        width, height = 6.0, 6.6
    figure, panels = _two_panels(axes, _drawn_in_3d(before), (2 * width, height))
    legend = kwargs.pop("legend", None)
    if not show_numbers:
        kwargs.setdefault("color_by", None)  # the colours are the numbers'
    dots = None
    for mesh, ax, label in zip((before, after), panels, labels, strict=True):
        title = f"{label}: bandwidth {_bandwidth(mesh)}"
        plot_mesh(mesh, ax=ax, numbers=show_numbers, title=title, legend=False, **kwargs)
        if not show_numbers:
            dots = _nodes_by_number(ax, mesh)
    if dots is not None:
        shrink = 0.45 if _drawn_in_3d(before) else 0.8  # 3D: within the drawn band
        figure.colorbar(dots, ax=panels, label="node number", shrink=shrink, pad=0.02)
    if kwargs.get("color_by", "cell_set") == "cell_set" and axes is None:
        # one legend for both panels, under them
        handles = _cell_set_handles(before, three_d=_drawn_in_3d(before))
        if handles and (legend or (legend is None and len(handles) >= 2)):
            figure.legend(handles=handles, loc="outside lower center", frameon=False,
                          fontsize="small", ncols=min(len(handles), 6))
    return figure


# -- plot_sparsity ---------------------------------------------------------------------
def _pattern(mesh: Mesh):
    import scipy.sparse as sp

    graph = node_adjacency(mesh)
    return (graph + sp.identity(mesh.n, dtype=np.int8, format="csr")).tocoo()


def _spy(ax, mesh: Mesh, markersize, title: str) -> None:
    pattern = _pattern(mesh)
    n = mesh.n
    if n <= SPY_MAX_NODES:
        panel = 0.45 * _FIG_WIDTH * 72.0  # points across a panel
        size = float(np.clip(1.6 * panel / n, 0.2, 6.0)) if markersize is None else markersize
        ax.spy(pattern, markersize=size, marker="s", color="#1f3b73", markeredgewidth=0)
    else:  # one pixel per bin, black where any entry falls
        bins = 900
        rows = (pattern.row.astype(np.int64) * bins) // n
        cols = (pattern.col.astype(np.int64) * bins) // n
        image = np.zeros((bins, bins), dtype=bool)
        image[rows, cols] = True
        ax.imshow(image, cmap="Greys", interpolation="nearest", vmin=0, vmax=1,
                  extent=(-0.5, n - 0.5, n - 0.5, -0.5))
        ax.xaxis.tick_top()
    band = _bandwidth(mesh)
    ax.plot([0, n - 1 - band], [band, n - 1], color="tab:red", linewidth=0.8, linestyle="--")
    ax.plot([band, n - 1], [0, n - 1 - band], color="tab:red", linewidth=0.8, linestyle="--",
            label=f"|i - j| = {band}")
    ax.set_xlim(-0.5, n - 0.5)
    ax.set_ylim(n - 0.5, -0.5)
    ax.set_title(f"{title}: bandwidth {band}\n(n = {n}, {pattern.nnz} entries)",
                 fontsize="medium")
    ax.set_xlabel("node j")
    ax.set_ylabel("node i")
    ax.tick_params(labelsize="small")


def plot_sparsity(before: Mesh, after: Mesh | None = None, axes=None, *,
                  markersize: float | None = None, labels=("before", "after")):
    """Sparsity pattern of the node graph before and after renumbering, side by side.

    Entry ``(i, j)`` is marked when nodes i and j share a cell (and on the
    diagonal): the pattern of the assembled stiffness matrix with one degree of
    freedom per node. Dashed lines bound the band ``|i - j| <= B``.

    Parameters
    ----------
    before, after : Mesh
        The same mesh in two numberings, with equal n, m and cell type; `after`
        defaults to ``stitchmesh.renumber.renumber(before).mesh``.
    axes : pair of matplotlib Axes, optional
        Where to draw; default a new Figure with two panels.
    markersize : float, optional
        Marker size in points (default: about one row's height). Above
        :data:`SPY_MAX_NODES` nodes the pattern is drawn as a binned image.
    labels : (str, str)
        The panels' titles start with these.

    Returns
    -------
    matplotlib.figure.Figure
        Its two Axes are titled with the bandwidth of each numbering.
    """
    before, after = _check_pair(before, after)
    figure, panels = _two_panels(axes, False, (2 * 0.5 * _FIG_WIDTH + 0.6, 0.5 * _FIG_WIDTH + 0.9))
    for mesh, ax, label in zip((before, after), panels, labels, strict=True):
        _spy(ax, mesh, markersize, label)
    return figure


# -- plot_node_sets --------------------------------------------------------------------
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
    mesh = _check_mesh(mesh)
    names = list(mesh.node_sets) if sets is None else list(sets)
    missing = [name for name in names if name not in mesh.node_sets]
    if missing:
        raise ParameterError(f"sets: {missing} are not node sets of the mesh "
                             f"(it has {sorted(mesh.node_sets)})")
    three_d = _drawn_in_3d(mesh)
    ax = _axes(ax, three_d, _figsize(mesh, elev=elev, azim=azim))
    if three_d:
        _plot_3d(ax, mesh, False, None, False, 0, None, elev, azim)
        for collection in ax.collections:  # the mesh as a light backdrop
            collection.set_alpha(0.25)
    else:
        _plot_2d(ax, mesh, False, None, False, 0, None)
        for collection in ax.collections:
            collection.set_alpha(0.5)
        for line in ax.lines:
            line.set_alpha(0.3)
    colors = _palette(max(len(names), 1))
    markers = "osD^vP*Xph<>"
    points = mesh.points if three_d else _xy(mesh)
    if three_d:
        largest = 40.0
    else:  # markers about half the distance between neighbouring nodes across
        order = cell_type_info(mesh.cell_type).order
        typical = _typical_length(points, mesh) / order * _points_per_unit(ax)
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
    _legend(ax, handles, True, "node sets")
    return ax


# -- save_figure -----------------------------------------------------------------------
def _palette_png(figure, stream, colors: int, dpi: float, savefig_kwargs) -> None:
    """Write `figure` as a PNG of at most `colors` colours (a palette image) to `stream`."""
    import io

    from PIL import Image  # a dependency of matplotlib

    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=dpi, **savefig_kwargs)
    buffer.seek(0)
    with Image.open(buffer) as image:
        image.load()
        if image.mode == "RGBA" and image.getextrema()[3][0] == 255:  # opaque
            image = image.convert("RGB")
        method = Image.Quantize.MEDIANCUT if image.mode == "RGB" else Image.Quantize.FASTOCTREE
        image.quantize(colors=colors, method=method).save(stream, format="png", optimize=True)


def _content_bbox_3d(ax, renderer):
    """Window extent of what a 3D Axes shows (scene, axis labels, title, legend), or None.

    A 3D Axes occupies a square, most of which is empty for a wide or tall
    body; ``bbox_inches="tight"`` keeps the whole square.
    """
    from matplotlib.transforms import Bbox
    from mpl_toolkits.mplot3d import proj3d

    boxes = [axis.get_tightbbox(renderer) for axis in (ax.xaxis, ax.yaxis, ax.zaxis)]
    if ax.title.get_text():
        boxes.append(ax.title.get_window_extent(renderer))
    legend = ax.get_legend()
    if legend is not None and legend.get_visible():
        boxes.append(legend.get_window_extent(renderer))
    corners = _projected_points(ax)
    if len(corners):
        pixels = ax.transData.transform(corners)
        boxes.append(Bbox([pixels.min(axis=0), pixels.max(axis=0)]))
    for text in ax.texts:  # a 3D text's own position is not where the draw put it
        box = text.get_window_extent(renderer)
        if hasattr(text, "get_position_3d"):
            x, y, _ = proj3d.proj_transform(*text.get_position_3d(), ax.get_proj())
            x, y = ax.transData.transform((x, y))
            box = Bbox.from_bounds(x, y - 0.5 * box.height, box.width, box.height)
        boxes.append(box)
    boxes = [box for box in boxes if box is not None and box.width > 0 and np.isfinite(box.x0)]
    return Bbox.union(boxes) if boxes else None


def _tight_bbox(figure, pad: float):
    """The picture's extent in inches, trimming the empty parts of 3D Axes; None if no 3D."""
    from matplotlib.transforms import Bbox

    if not any(_is_3d(ax) for ax in figure.axes):
        return None
    figure.draw_without_rendering()
    renderer = figure.canvas.get_renderer()
    boxes = []
    for ax in figure.axes:
        box = _content_bbox_3d(ax, renderer) if _is_3d(ax) else ax.get_tightbbox(renderer)
        if box is not None:
            boxes.append(box)
    boxes += [text.get_window_extent(renderer) for text in figure.texts if text.get_text()]
    box = Bbox.union(boxes).transformed(figure.dpi_scale_trans.inverted())
    return box.padded(pad)


def _check_resolution(figure, dpi, file_format: str) -> None:
    """Refuse a `dpi` that is not a positive number, or that makes a raster too large."""
    if isinstance(dpi, bool) or not isinstance(dpi, Real) or not (
            math.isfinite(dpi) and dpi > 0):
        raise ParameterError(field="dpi", value=dpi, expected="a positive number")
    if file_format != "png":
        return
    width, height = (float(v) * dpi for v in figure.get_size_inches())
    pixels = width * height
    if max(width, height) > MAX_PIXEL_SIDE or pixels > MAX_PIXELS:
        raise ResourceError(
            f"{dpi:g} dots per inch make a picture of {width:.0f} x {height:.0f} pixels; "
            f"expected at most {MAX_PIXEL_SIDE} along a side and {MAX_PIXELS:,} in all "
            f"(at most about {_largest_dpi(figure):.0f} dpi for this figure)",
            field="dpi", value=dpi, estimate=pixels, limit=MAX_PIXELS)


def _largest_dpi(figure) -> float:
    width, height = (float(v) for v in figure.get_size_inches())
    return min(MAX_PIXEL_SIDE / max(width, height), math.sqrt(MAX_PIXELS / (width * height)))


def save_figure(figure, path, *, dpi: float = _DPI, colors: int | None = None,
                **savefig_kwargs) -> Path:
    """Write a figure to a PNG, SVG or PDF file atomically.

    The picture is written to a temporary file in the same directory and moved
    over `path` with :func:`os.replace`, so `path` is either the old file or
    the complete new one; the temporary file is removed if writing fails.

    Parameters
    ----------
    figure : matplotlib Figure or Axes
        The picture (an Axes stands for its figure).
    path : str or os.PathLike
        ``.png``, ``.svg`` or ``.pdf``; the directory must exist.
    dpi : float
        Resolution of a PNG.
    colors : int, optional
        Write a PNG as a palette image of at most this many colours (2 to 256),
        typically 3 to 4 times smaller; 256 is indistinguishable for these
        pictures. Default: full colour.
    **savefig_kwargs
        Passed to :meth:`matplotlib.figure.Figure.savefig` (default
        ``bbox_inches="tight"``, so that no label is cut).

    Returns
    -------
    pathlib.Path
        `path`.

    Raises
    ------
    ParameterError
        If the extension is not one of ``.png``, ``.svg``, ``.pdf``, or `dpi`
        is not a positive number.
    ResourceError
        If `dpi` makes a PNG larger than :data:`stitchmesh.limits.MAX_PIXELS`
        pixels (or :data:`~stitchmesh.limits.MAX_PIXEL_SIDE` along a side).
    OutputPathError
        If the directory does not exist.
    """
    require_matplotlib()
    path = Path(path)
    file_format = FORMATS.get(path.suffix.lower())
    if file_format is None:
        raise ParameterError(f"{str(path)!r}: expected a .png, .svg or .pdf file, "
                             f"got the extension {path.suffix or '(none)'!r}")
    figure = _root_figure(figure)
    if colors is not None and (file_format != "png" or not 2 <= int(colors) <= 256
                               or int(colors) != colors):
        raise ParameterError(f"colors: expected an integer in [2, 256] for a .png file, got "
                             f"{colors!r} for {str(path)!r}")
    _check_resolution(figure, dpi, file_format)
    savefig_kwargs.setdefault("pad_inches", 0.08)
    with atomic_output(path) as output:
        if "bbox_inches" not in savefig_kwargs:
            box = _tight_bbox(figure, savefig_kwargs["pad_inches"])
            savefig_kwargs["bbox_inches"] = "tight" if box is None else box
        with open(output.temp, "wb") as stream:
            if colors is None:
                figure.savefig(stream, format=file_format, dpi=dpi, **savefig_kwargs)
            else:
                _palette_png(figure, stream, int(colors), dpi, savefig_kwargs)
    return path
