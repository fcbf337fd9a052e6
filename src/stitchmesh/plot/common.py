"""What every picture shares: matplotlib on use, the figure and its Axes, the mesh's
coordinates and edges as drawn, the cell-set colours and legend, screen scales.

matplotlib is imported inside the functions (:func:`require_matplotlib`), so importing
this module does not need it.
"""

from __future__ import annotations

import numpy as np

from ..cells import cell_type_info
from ..errors import ParameterError, ParameterTypeError, ResourceError
from ..limits import MAX_NUMBERED_NODES
from ..mesh import Mesh
from ..optional import require

AUTO_NUMBERS_MAX_NODES = 150
"""With ``numbers=None``, 2D and 1D meshes of at most this many nodes show their node numbers."""

FIG_WIDTH = 7.0  # inches, of a single panel figure
DPI = 150
EDGE_COLOR = "0.25"
NO_SET_COLOR = (0.8, 0.8, 0.8, 1.0)
MID_NODE_SCALE = 0.6  # diameter of a mid node's marker over a corner node's
_NO_SET = "(no cell set)"


# -- matplotlib, imported on use --------------------------------------------------------
def require_matplotlib():
    """The matplotlib module; :class:`~stitchmesh.errors.MissingPackageError` (an
    ``ImportError`` saying how to install it) if it is not installed."""
    require("matplotlib.backends.backend_agg", "plotting")
    return require("matplotlib", "plotting")


def new_figure(figsize):
    """A Figure on an Agg canvas, with constrained layout (no pyplot)."""
    require_matplotlib()
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=figsize, dpi=DPI, layout="constrained")
    FigureCanvasAgg(figure)
    return figure


def is_3d(ax) -> bool:
    """Whether `ax` is a 3D Axes (``projection="3d"``)."""
    return getattr(ax, "name", "") == "3d"


def checked_axes(ax, three_d: bool, figsize):
    """`ax`, checked against the kind the mesh needs, or a new Axes of a new Figure."""
    if ax is None:
        figure = new_figure(figsize)
        return figure.add_subplot(projection="3d" if three_d else None)
    require_matplotlib()
    if three_d != is_3d(ax):
        want = "a 3D Axes (projection='3d')" if three_d else "a 2D Axes"
        got = "a 3D Axes" if is_3d(ax) else "a 2D Axes"
        raise ParameterError(f"ax: this mesh is drawn in {want}, got {got}")
    return ax


def check_mesh(mesh, name: str = "mesh") -> Mesh:
    """`mesh` if it is a :class:`~stitchmesh.Mesh`; a ``TypeError`` naming `name` if not."""
    if not isinstance(mesh, Mesh):
        raise ParameterTypeError(f"{name}: expected a stitchmesh.Mesh, got {type(mesh).__name__}")
    return mesh


def drawn_in_3d(mesh: Mesh) -> bool:
    """Whether `mesh` is drawn in a 3D Axes: its points are in 3D space."""
    return mesh.dim == 3


def _projected_ratio(extent: np.ndarray, elev: float, azim: float) -> float:
    """Height over width of a box of `extent` (3,) seen from (elev, azim) degrees."""
    corners = np.array(np.meshgrid([0, 1], [0, 1], [0, 1], indexing="ij")).reshape(3, -1).T
    x, y, z = (corners * extent / extent.max()).T
    a, e = np.deg2rad(azim), np.deg2rad(elev)
    across = -np.sin(a) * x + np.cos(a) * y
    up = -np.cos(a) * np.sin(e) * x - np.sin(a) * np.sin(e) * y + np.cos(e) * z
    return float(np.ptp(up) / max(np.ptp(across), 1e-12))


def figure_size(mesh: Mesh, width: float = FIG_WIDTH, elev: float = 22.0,
                azim: float = -58.0) -> tuple[float, float]:
    """(width, height) in inches of a figure of `mesh`, after the shape of its bounding box
    (in 3D as seen from `elev`, `azim` degrees)."""
    if drawn_in_3d(mesh):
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
def planar_points(mesh: Mesh) -> np.ndarray:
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


def mesh_edges(mesh: Mesh):
    """Straight pieces of the cell edges, (e, 2), and the cell each comes from, (e,).

    The edges themselves for linear cells; the two halves through the mid node
    of every edge for cells with mid nodes (``CellType.segments``), so that a
    curved edge is drawn through its mid node, not as its chord.
    """
    return _unique_edges(mesh.cells, cell_type_info(mesh.cell_type).segments, mesh.n)


def typical_length(xy: np.ndarray, mesh: Mesh) -> float:
    """Median corner-to-corner length of the cell edges (chords), in data units."""
    edges = cell_type_info(mesh.cell_type).edges
    chords = np.linalg.norm(xy[mesh.cells[:, edges[:, 1]]] - xy[mesh.cells[:, edges[:, 0]]],
                            axis=-1)
    return float(np.median(chords))


def corner_mask(mesh: Mesh) -> np.ndarray:
    """(n,) bool: the nodes that are a corner of some cell (all nodes of linear cells)."""
    corners = cell_type_info(mesh.cell_type).corners
    mask = np.zeros(mesh.n, dtype=bool)
    mask[mesh.cells[:, :corners]] = True
    return mask


def cell_groups(mesh: Mesh) -> tuple[np.ndarray, list[str]]:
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


def lightened(rgb: np.ndarray) -> np.ndarray:
    """The colours of the faces of a solid: the palette's, a little lighter."""
    return 0.75 * np.asarray(rgb) + 0.25


def palette(count: int) -> np.ndarray:
    """(count, 4) RGBA colours, distinct for up to 20."""
    import matplotlib as mpl

    table = mpl.colormaps["tab10" if count <= 10 else "tab20"]
    return np.array([table(k % table.N) for k in range(count)])


def points_per_unit(ax) -> float:
    """Length in points of one data unit along x, after the layout (equal aspect)."""
    figure = root_figure(ax)
    figure.draw_without_rendering()
    origin, unit = ax.transData.transform([[0.0, 0.0], [1.0, 0.0]])
    return float(np.hypot(*(unit - origin))) * 72.0 / figure.dpi


def root_figure(artist):
    """The top-level Figure of an Axes or (Sub)Figure."""
    figure = artist if hasattr(artist, "savefig") else artist.figure
    while getattr(figure, "figure", figure) is not figure:  # a SubFigure's parent
        figure = figure.figure
    return figure


def auto_numbers(numbers, mesh: Mesh) -> bool:
    """Whether to write the node numbers: `numbers`, or by default for a small mesh in
    the plane; a :class:`~stitchmesh.errors.ResourceError` for too many to draw."""
    if numbers is None:
        return not drawn_in_3d(mesh) and mesh.n <= AUTO_NUMBERS_MAX_NODES
    if numbers and mesh.n > MAX_NUMBERED_NODES:
        raise ResourceError(
            f"{mesh.n:,} node numbers would take minutes to draw and could not be read; "
            f"expected a mesh of at most {MAX_NUMBERED_NODES:,} nodes (draw it without "
            "numbers, or a part of it)", field="numbers", estimate=mesh.n,
            limit=MAX_NUMBERED_NODES)
    return bool(numbers)


def add_legend(ax, handles, legend, title=None) -> None:
    """The legend of `handles` to the right of `ax`: if `legend`, or by default for two or more."""
    if legend is False or not handles or (legend is None and len(handles) < 2):
        return
    columns = 1 if len(handles) <= 14 else 2
    box = ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0),
                    borderaxespad=0.0, frameon=False, fontsize="small", ncols=columns,
                    title=title, title_fontsize="small")
    box.set_in_layout(True)


def projected_points(ax) -> np.ndarray:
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


def cell_set_handles(mesh: Mesh, three_d: bool) -> list:
    """Legend entries of the cell sets as :func:`plot_mesh` colours them."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    groups, names = cell_groups(mesh)
    colors = palette(len(names))
    if cell_type_info(mesh.cell_type).dim == 3:  # shaded faces
        handles = [Patch(facecolor=lightened(colors[k, :3]), edgecolor=EDGE_COLOR,
                         linewidth=0.5, label=name) for k, name in enumerate(names)]
    elif three_d or cell_type_info(mesh.cell_type).dim == 1:
        handles = [Line2D([], [], color=colors[k], linewidth=2.0, label=name)
                   for k, name in enumerate(names)]
    else:
        handles = [Patch(facecolor=colors[k], alpha=0.6, label=name)
                   for k, name in enumerate(names)]
    if (groups < 0).any() and handles:
        handles.append(Patch(facecolor=NO_SET_COLOR, label=_NO_SET))
    return handles
