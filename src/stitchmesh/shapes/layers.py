"""Hexahedra between copies of a 2D quad section: the layers of an extrusion or a revolution.

A sweep places the section's nodes at a sequence of node levels (copies of the
section moved along z, or turned about an axis); the prism of a section cell in
one layer has the cell's nodes on the layer's first level as its bottom face and
on its last level as its top face. :func:`~stitchmesh.shapes.extrude` and
:func:`~stitchmesh.shapes.revolve` differ only in where they put the levels.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ..cells import cell_type_info
from ..errors import ParameterError
from ..mesh import Mesh
from ._grid import with_side_facets

__all__ = ["SOLID_OF_SECTION", "layered", "solid_type_of"]

SOLID_OF_SECTION: Mapping[str, str] = {"quad": "hexahedron", "quad8": "hexahedron20",
                                       "quad9": "hexahedron27"}
"""The cell type of the prisms swept from each 2D cell type."""


def solid_type_of(section) -> str:
    """The cell type of the prisms swept from `section`, checked to be a 2D quad mesh.

    Raises
    ------
    ParameterError
        With ``field="section"``, unless `section` is a ``"quad"``, ``"quad8"``
        or ``"quad9"`` :class:`~stitchmesh.Mesh` with dim 2 points.
    """
    solid_type = SOLID_OF_SECTION.get(section.cell_type) if isinstance(section, Mesh) else None
    if solid_type is None or section.dim != 2:
        got = (f"a {section.cell_type!r} mesh with dim {section.dim} points"
               if isinstance(section, Mesh) else type(section).__name__)
        raise ParameterError(f"expected a 'quad', 'quad8' or 'quad9' mesh with dim 2 "
                             f"points, got {got}", field="section")
    return solid_type


def layered(section: Mesh, levels: np.ndarray, *, reverse: bool = False,
            level_sets: Mapping[str, int] | None = None, name: str | None = None) -> Mesh:
    """The prisms between successive copies of `section` placed at node levels.

    Parameters
    ----------
    section : Mesh
        A 2D quad mesh (see :func:`solid_type_of`); the prisms have its order.
    levels : (order * layers + 1, n2d, 3) float ndarray
        The section's nodes on every node level: one level per layer boundary,
        and with mid nodes (``quad8``, ``quad9``) also one in the middle of each
        layer, in sweep order.
    reverse : bool
        False: a prism's bottom face (the section cell, counter-clockwise)
        is on the layer's first level, its top face on the last. True: the
        other way round, for sweeps that move the section against its normal
        (+z), so that the prisms stay positively oriented.
    level_sets : mapping of str to int, optional
        Node sets holding every node of one level (e.g. ``{"zmin": 0, "zmax":
        -1}``); they replace 2D sets of the same name.
    name : str, optional
        Name of the mesh; default the name of `section`.

    Returns
    -------
    Mesh
        ``n2d`` nodes per level, numbered level by level (node ``i`` of
        level ``k`` is ``i + k n2d``), cells layer by layer (cell ``j`` of
        layer ``k`` is ``j + k m2d``). A ``quad8`` section keeps only its
        corner nodes on the mid levels (the mid nodes of the edges along the
        sweep), the other nodes renumbered in order. Each 2D node set becomes
        the set of its nodes on every level, each 2D cell set the set of its
        prisms; facet sets of the node sets that hold whole boundary facets.
        Not validated: the caller knows its levels make positive prisms.
    """
    solid = cell_type_info(solid_type_of(section))
    order = cell_type_info(section.cell_type).order
    count, n2d = levels.shape[:2]
    layers = (count - 1) // order
    # local node k of the prism: the 2D node at its (xi, eta), on level order * zeta
    flat = cell_type_info(section.cell_type).reference
    planar = solid.reference[:, :2]
    source = np.argmax((planar[:, None, :] == flat[None, :, :]).all(axis=-1), axis=1)
    level = np.rint(order * solid.reference[:, 2]).astype(np.intp)
    if reverse:
        level = order - level
    first_level = order * np.arange(layers)[:, None, None]  # (layers, 1, 1)
    cells = (section.cells[None, :, source] + (first_level + level) * n2d
             ).reshape(-1, len(level))
    points = levels.reshape(-1, 3)
    shift = (n2d * np.arange(count))[:, None]
    node_sets = {k: (v[None, :] + shift).ravel() for k, v in section.node_sets.items()}
    for set_name, k in (level_sets or {}).items():
        k = k % count
        node_sets[set_name] = np.arange(k * n2d, (k + 1) * n2d)
    used = np.zeros(len(points), dtype=bool)
    used[cells.ravel()] = True
    if not used.all():  # quad8: the mid levels hold only the corner nodes
        number = np.cumsum(used) - 1
        points, cells = points[used], number[cells]
        node_sets = {k: number[v[used[v]]] for k, v in node_sets.items()}
    layer_cells = (section.m * np.arange(layers))[:, None]
    cell_sets = {k: (v[None, :] + layer_cells).ravel() for k, v in section.cell_sets.items()}
    return with_side_facets(Mesh.from_trusted(points, cells, solid.name, node_sets, cell_sets,
                                          section.name if name is None else name))
