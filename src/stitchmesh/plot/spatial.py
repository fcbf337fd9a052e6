"""Meshes drawn in 3D space: a solid by the boundary faces the viewer sees (hidden ones
left out), shaded, with their edges and nodes; surfaces and frames by their edges."""

from __future__ import annotations

import numpy as np

from ..cells import cell_type_info
from ..mesh import Mesh
from ..topology import boundary_facets
from .common import (
    EDGE_COLOR,
    MID_NODE_SCALE,
    NO_SET_COLOR,
    add_legend,
    cell_groups,
    cell_set_handles,
    corner_mask,
    lightened,
    mesh_edges,
    palette,
)


# -- visibility --------------------------------------------------------------------------
def _view_vectors(elev: float, azim: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unit vectors towards the viewer, to the right and up on the screen, for (elev, azim)."""
    a, e = np.deg2rad(azim), np.deg2rad(elev)
    towards = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
    right = np.array([-np.sin(a), np.cos(a), 0.0])
    return towards, right, np.cross(towards, right)


def visible_faces(mesh: Mesh, elev: float, azim: float):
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


# -- the mesh --------------------------------------------------------------------------
def draw_spatial(ax, mesh: Mesh, numbers: bool, color_by, legend, number_base, fontsize,
                 elev, azim) -> None:
    """Draw a mesh in 3D space into the 3D Axes `ax`, seen from `elev`, `azim` degrees,
    as :func:`~stitchmesh.plot.plot_mesh` describes."""
    from matplotlib.ticker import MaxNLocator

    info = cell_type_info(mesh.cell_type)
    points = mesh.points
    ax.computed_zorder = False  # nodes and numbers over the faces, faces sorted by depth
    ax.set_proj_type("ortho")  # a parallel projection, as the visibility test assumes
    if info.dim == 3:
        nodes = _draw_solid(ax, mesh, color_by, elev, azim)
        node_label = "boundary nodes"
        handles = cell_set_handles(mesh, three_d=True) if color_by == "cell_set" else []
    else:  # a surface or a frame in space: everything is visible
        handles = _draw_lines_3d(ax, mesh, color_by)
        nodes, node_label = np.arange(mesh.n), "nodes"
    count = len(nodes)
    size = float(np.clip(400.0 / np.sqrt(max(count, 1)), 0.5, 12.0))  # marker area, points^2
    if info.dim == 3:  # dots on shaded faces: small, the edges show the mesh
        size = float(np.clip(2000.0 / max(count, 1), 0.3, 4.0))
    corner = corner_mask(mesh)[nodes]
    ax.scatter(*points[nodes[corner]].T, s=size, c="black", depthshade=False,
               label=node_label, linewidths=0, zorder=3)
    if not corner.all():
        ax.scatter(*points[nodes[~corner]].T, s=MID_NODE_SCALE**2 * size, c="black",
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
    add_legend(ax, handles, legend, "cell sets")


def _draw_solid(ax, mesh: Mesh, color_by, elev: float, azim: float) -> np.ndarray:
    """The boundary faces that face the viewer, shaded, with their edges, as ParaView's
    "Surface With Edges"; returns their nodes (the visible boundary nodes)."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    faces, owners, brightness, nodes = visible_faces(mesh, elev, azim)
    if color_by == "cell_set":
        groups, names = cell_groups(mesh)
        colors = palette(max(len(names), 1))
        base = np.where(groups[owners, None] >= 0, colors[groups[owners]], NO_SET_COLOR)
    elif color_by == "quality":
        import matplotlib as mpl

        from ..quality import scaled_jacobians

        quality = scaled_jacobians(mesh.points, mesh.cells, mesh.cell_type)
        base = mpl.colormaps["viridis"](np.clip(quality[owners], 0.0, 1.0))
        mappable = mpl.cm.ScalarMappable(norm=mpl.colors.Normalize(0.0, 1.0), cmap="viridis")
        ax.get_figure().colorbar(mappable, ax=ax, label="scaled Jacobian", shrink=0.6)
    else:
        base = np.tile(NO_SET_COLOR, (len(faces), 1))
    face_colors = np.array(base, dtype=float)
    if color_by == "cell_set":
        face_colors[:, :3] = lightened(face_colors[:, :3])
    face_colors[:, :3] = np.clip(face_colors[:, :3] * brightness[:, None], 0.0, 1.0)
    face_colors[:, 3] = 1.0
    width = float(np.clip(12.0 / np.sqrt(max(len(faces), 1)), 0.15, 0.6))
    collection = Poly3DCollection(mesh.points[faces], facecolors=face_colors,
                                  edgecolors=EDGE_COLOR, linewidths=width, zsort="average",
                                  label="boundary faces", zorder=1)
    ax.add_collection3d(collection)
    return nodes


def _draw_lines_3d(ax, mesh: Mesh, color_by) -> list:
    """The cells of a surface or a frame in space as lines coloured by cell set."""
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    edges, edge_cell = mesh_edges(mesh)
    handles = []
    line_colors = (0.35, 0.35, 0.35, 1.0)
    if color_by == "cell_set":
        groups, names = cell_groups(mesh)
        colors = palette(max(len(names), 1))  # one spare colour: np.where indexes it
        line_colors = np.where(groups[edge_cell, None] >= 0, colors[groups[edge_cell]],
                               (0.35, 0.35, 0.35, 1.0))
        handles = cell_set_handles(mesh, three_d=True)
    width = float(np.clip(6.0 / np.sqrt(max(len(edges), 1)) * 4, 0.25, 1.0))
    ax.add_collection3d(Line3DCollection(mesh.points[edges], colors=line_colors,
                                         linewidths=width, label="edges", zorder=1))
    return handles
