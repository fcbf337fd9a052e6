"""Two numberings of a mesh side by side: :func:`plot_renumbering` (the node numbers, or
dots coloured by number) and :func:`plot_sparsity` (the pattern of the node graph), each
panel with its bandwidth."""

from __future__ import annotations

import numpy as np

from ..cells import cell_type_info
from ..errors import ParameterError
from ..mesh import Mesh
from ..topology import node_adjacency
from .common import (
    FIG_WIDTH,
    MID_NODE_SCALE,
    auto_numbers,
    cell_set_handles,
    check_mesh,
    corner_mask,
    drawn_in_3d,
    figure_size,
    is_3d,
    new_figure,
    planar_points,
    points_per_unit,
    require_matplotlib,
    typical_length,
)
from .picture import plot_mesh
from .spatial import visible_faces

SPY_MAX_NODES = 4000
"""Above this many nodes, :func:`plot_sparsity` draws a binned image instead of one marker
per entry."""


# -- plot_renumbering -------------------------------------------------------------------
def _bandwidth(mesh: Mesh) -> int:
    """max |i - j| over the node pairs that share a cell (max over cells of n_max - n_min)."""
    from ..renumbering.metrics import bandwidth

    return int(bandwidth(mesh))


def _check_pair(before, after) -> tuple[Mesh, Mesh]:
    before = check_mesh(before, "before")
    if after is None:
        from ..renumbering import renumber

        after = renumber(before).mesh
    after = check_mesh(after, "after")
    if (after.n, after.m, after.cell_type) != (before.n, before.m, before.cell_type):
        raise ParameterError(
            f"after: expected a renumbering of `before` (n={before.n}, m={before.m}, "
            f"{before.cell_type}), got n={after.n}, m={after.m}, {after.cell_type}"
        )
    return before, after


def _two_panels(axes, three_d: bool, figsize):
    if axes is None:
        figure = new_figure(figsize)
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
    scale = np.where(corner_mask(mesh), 1.0, MID_NODE_SCALE**2)
    if is_3d(ax):
        nodes = (np.arange(n) if info.dim != 3 else
                 visible_faces(mesh, ax.elev, ax.azim)[3])
        size = float(np.clip(600.0 / np.sqrt(len(nodes)), 2.0, 20.0))
        return ax.scatter(*mesh.points[nodes].T, c=nodes, cmap="viridis", vmin=0, vmax=n - 1,
                          s=size * scale[nodes], linewidths=0, depthshade=False, zorder=3,
                          label="node numbers")
    xy = planar_points(mesh)
    spacing = typical_length(xy, mesh) / info.order  # between neighbouring nodes
    size = float(np.clip((0.35 * spacing * points_per_unit(ax)) ** 2, 2.0, 60.0))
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
    show_numbers = auto_numbers(numbers, before)
    width, height = figure_size(before, FIG_WIDTH)
    if drawn_in_3d(before):  # a 3D Axes draws in a square: as wide as its panel
        width, height = 6.0, 6.6
    figure, panels = _two_panels(axes, drawn_in_3d(before), (2 * width, height))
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
        shrink = 0.45 if drawn_in_3d(before) else 0.8  # 3D: within the drawn band
        figure.colorbar(dots, ax=panels, label="node number", shrink=shrink, pad=0.02)
    if kwargs.get("color_by", "cell_set") == "cell_set" and axes is None:
        # one legend for both panels, under them
        handles = cell_set_handles(before, three_d=drawn_in_3d(before))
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
        panel = 0.45 * FIG_WIDTH * 72.0  # points across a panel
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
    figure, panels = _two_panels(axes, False, (2 * 0.5 * FIG_WIDTH + 0.6, 0.5 * FIG_WIDTH + 0.9))
    for mesh, ax, label in zip((before, after), panels, labels, strict=True):
        _spy(ax, mesh, markersize, label)
    return figure
