"""Between ``meshio.Mesh`` and :class:`~stitchmesh.Mesh`: the main cells, helper cells and sets.

The readers that go through meshio (VTU, XDMF, Gmsh, any other format meshio
reads) hand what meshio read to :class:`Blocks`, collect the sets their format
holds, and make the mesh with :func:`assemble`. :func:`to_meshio` and
:func:`from_meshio` are the public conversions.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from ..cells import CELL_TYPES, cell_type_info, facet_keys, local_facet_numbers
from ..errors import FormatWarning, MeshFileError, ParameterTypeError
from ..mesh import Mesh
from .common import (
    DIM_ARRAY,
    FACET_PREFIX,
    SET_PREFIX,
    SUBAREA_ARRAY,
    apparent_dim,
    facet_bitmasks,
    facet_rows,
    masks,
    padded,
    subarea_ids,
    trimmed,
    xml_name,
)


def main_blocks(blocks, path: Path) -> list[int]:
    """Indices of the blocks of main cells (the highest topological dimension)."""
    if not blocks or not any(len(b) for b in blocks):
        raise MeshFileError(f"{str(path)!r}: the file has no cells")
    blocks_with_cells = [k for k, b in enumerate(blocks) if len(b)]
    top = max(blocks[k].dim for k in blocks_with_cells)
    main = [k for k in blocks_with_cells if blocks[k].dim == top]
    types = sorted({blocks[k].type for k in main})
    if len(types) != 1 or types[0] not in CELL_TYPES:
        found = {}
        for block in blocks:
            found[block.type] = found.get(block.type, 0) + len(block)
        listing = ", ".join(f"{t} ({count})" for t, count in found.items())
        problem = (f"several main ({top}D) cell types {types}" if len(types) > 1 else
                   f"main ({top}D) cells of the unsupported type {types[0]!r}")
        raise MeshFileError(f"{str(path)!r}: {problem}; stitchmesh reads meshes of one cell type "
                            f"out of {sorted(CELL_TYPES)} (cell types found: {listing})")
    return main


class Blocks:
    """The cell blocks meshio read: the main cells (one type) and the lower helper cells.

    Sets come per block, as meshio gives them (a list with one array of local
    indices, or None, per block); :meth:`gather` turns them into main-cell
    numbers, :meth:`helper_nodes` and :meth:`helper_rows` into what the helper
    cells hold.
    """

    def __init__(self, data, path: Path):
        self.data = data
        self.path = path
        self.main = main_blocks(data.cells, path)
        self.cell_type = data.cells[self.main[0]].type
        self.main_dim = data.cells[self.main[0]].dim
        self.cells = np.concatenate([np.asarray(data.cells[k].data) for k in self.main])
        self.offsets = np.cumsum([0] + [len(data.cells[k]) for k in self.main])
        self.helpers = sorted(set(range(len(data.cells))) - set(self.main))

    def gather(self, per_block) -> np.ndarray:
        """Global main-cell indices from per-block local indices."""
        pieces = [self.offsets[i] + np.asarray(per_block[k], dtype=np.intp).ravel()
                  for i, k in enumerate(self.main) if per_block[k] is not None]
        return np.concatenate(pieces) if pieces else np.empty(0, dtype=np.intp)

    def _picked(self, per_block):
        return [np.asarray(self.data.cells[k].data)[np.asarray(per_block[k], dtype=np.intp)]
                for k in self.helpers if per_block[k] is not None and len(per_block[k])]

    def helper_rows(self, per_block) -> list[np.ndarray]:
        """The helper cells picked by `per_block`, one array per block."""
        return self._picked(per_block)

    def helper_nodes(self, per_block) -> np.ndarray:
        """The nodes of the helper cells picked by `per_block` (with repeats)."""
        pieces = [rows.ravel() for rows in self._picked(per_block)]
        return np.concatenate(pieces) if pieces else np.empty(0, dtype=np.intp)

    def main_array(self, per_block) -> np.ndarray:
        """A per-block cell data array of the main cells, as one (m,) array."""
        return np.concatenate([np.asarray(per_block[k]).ravel() for k in self.main])


def assemble(blocks: Blocks, dim: int | None, mesh_name: str, node_sets, cell_sets,
             facet_sets=None, facet_groups=None, cells=None) -> Mesh:
    """The Mesh of what meshio read: `dim` None means the apparent dimension."""
    path = blocks.path
    cells = blocks.cells if cells is None else cells
    points = np.asarray(blocks.data.points, dtype=np.float64)
    points = trimmed(points, dim if dim is not None else apparent_dim(points, blocks.cell_type),
                     path)
    try:
        mesh = Mesh(points, cells, blocks.cell_type, node_sets, cell_sets, mesh_name,
                    facet_sets or {})
    except ValueError as error:
        raise MeshFileError(f"{str(path)!r}: {error}") from error
    if facet_groups:
        mesh = with_facet_groups(mesh, facet_groups, path)
    return mesh


def with_facet_groups(mesh: Mesh, groups: dict[str, list[np.ndarray]], path: Path) -> Mesh:
    """`mesh` with facet sets from groups of (d - 1)-dimensional elements on its boundary.

    A group whose elements are not all boundary facets of the mesh stays a
    node set only (with a warning naming it).
    """
    from ..topology import boundary_facets  # reading facet groups only: scipy

    info = cell_type_info(mesh.cell_type)
    corners = info.facet_corners
    facets, owners = boundary_facets(mesh)
    keys = facet_keys(facets[:, :corners], mesh.n)
    order = np.argsort(keys, kind="stable")
    rows = np.column_stack([owners, local_facet_numbers(mesh.cells, mesh.cell_type, facets,
                                                        owners)])
    found = {}
    for set_name, pieces in groups.items():
        elements = [p for p in pieces if p.shape[1] >= corners]
        if not elements:
            continue
        wanted = facet_keys(np.concatenate([p[:, :corners] for p in elements]), mesh.n)
        where = np.minimum(np.searchsorted(keys, wanted, sorter=order), len(keys) - 1)
        hit = keys[order[where]] == wanted
        if not hit.all():
            warnings.warn(f"{str(path)!r}: group {set_name!r} has elements that are not boundary "
                          "facets of the mesh; it is read as a node set only",
                          FormatWarning, stacklevel=4)
            continue
        found[set_name] = rows[order[where]]
    return mesh.with_sets(facet_sets=found)


def read_vtk_like(data, path: Path, mesh_name: str, native_dim: bool = False) -> Mesh:
    """The Mesh of a VTU or XDMF file (or any file meshio read): sets from ``point_sets``,
    ``cell_sets`` and the ``set:``/``facets:`` data arrays.

    With `native_dim`, the number of coordinates in the file is the space
    dimension unless the file records it (XDMF).
    """
    blocks = Blocks(data, path)
    dim = None
    node_sets: dict[str, np.ndarray] = {}
    cell_sets: dict[str, np.ndarray] = {}
    facet_sets: dict[str, np.ndarray] = {}
    facet_groups: dict[str, list[np.ndarray]] = {}
    for key, values in (getattr(data, "point_sets", None) or {}).items():
        node_sets[key] = np.asarray(values, dtype=np.intp).ravel()
    for key, per_block in (getattr(data, "cell_sets", None) or {}).items():
        per_block = list(per_block) + [None] * (len(data.cells) - len(per_block))
        members = blocks.gather(per_block)
        if members.size or not blocks.helpers:
            cell_sets[key] = members
        else:
            node_sets[key] = np.unique(blocks.helper_nodes(per_block))
            if blocks.main_dim >= 2:
                facet_groups[key] = blocks.helper_rows(per_block)
    for key, values in data.point_data.items():
        if key.startswith(SET_PREFIX) and len(key) > len(SET_PREFIX):
            node_sets[key[len(SET_PREFIX):]] = np.flatnonzero(np.asarray(values).ravel())
    for key, per_block in data.cell_data.items():
        if key.startswith(SET_PREFIX) and len(key) > len(SET_PREFIX):
            cell_sets[key[len(SET_PREFIX):]] = np.flatnonzero(blocks.main_array(per_block))
        elif key.startswith(FACET_PREFIX) and len(key) > len(FACET_PREFIX):
            facet_sets[key[len(FACET_PREFIX):]] = facet_rows(blocks.main_array(per_block),
                                                             blocks.cell_type, path)
        elif key == DIM_ARRAY:
            dim = int(np.asarray(per_block[blocks.main[0]]).ravel()[0])
    if dim is None and native_dim:
        dim = data.points.shape[1]
    return assemble(blocks, dim, mesh_name, node_sets, cell_sets, facet_sets, facet_groups)


def to_vtk_like(mesh: Mesh, width: int, dtype, native: bool, escape: bool = False):
    """The meshio mesh of VTU and XDMF files: sets as 0/1 data arrays, the dimension only
    if padding hides it.

    With `native`, the reader takes the number of coordinates in the file as
    the dimension (XDMF), otherwise it guesses it from the zero columns (VTU).
    With `escape`, the array names are escaped for XML (meshio writes VTU names
    verbatim).
    """
    import meshio

    points = padded(mesh.points, width)
    cell_data = {key: [mask] for key, mask in masks(mesh.cell_sets, mesh.m, dtype).items()}
    cell_data.update({key: [bits.astype(dtype)] for key, bits in facet_bitmasks(mesh).items()})
    cell_data[SUBAREA_ARRAY] = [subarea_ids(mesh)]
    shown = width if native else apparent_dim(points, mesh.cell_type)
    if shown != mesh.dim:
        cell_data[DIM_ARRAY] = [np.full(mesh.m, mesh.dim, dtype=np.int32)]
    point_data = masks(mesh.node_sets, mesh.n, dtype)
    if escape:
        point_data = {xml_name(k): v for k, v in point_data.items()}
        cell_data = {xml_name(k): v for k, v in cell_data.items()}
    return meshio.Mesh(points, [(mesh.cell_type, mesh.cells)], point_data=point_data,
                       cell_data=cell_data)


def from_meshio(data, name: str = "mesh") -> Mesh:
    """A :class:`~stitchmesh.Mesh` from a ``meshio.Mesh``.

    The main cells are the cells of the highest dimension (one supported type);
    node sets come from ``point_sets`` and 0/1 ``point_data`` arrays
    ``set:NAME``, cell sets from ``cell_sets`` (of the main cells) and 0/1
    ``cell_data`` arrays ``set:NAME``, facet sets from ``cell_data`` bit masks
    ``facets:NAME`` (see :func:`to_meshio`); a ``cell_sets`` entry of lower
    dimensional cells becomes a node set (and a facet set when its cells are
    boundary facets). The space dimension is read as for VTU files.

    Raises
    ------
    MeshFileError
        Naming the types found when the main cells are not of one supported type,
        or what makes the mesh invalid.
    """
    return read_vtk_like(data, Path(name), name)


def to_meshio(mesh: Mesh):
    """The ``meshio.Mesh`` of `mesh`, as :func:`stitchmesh.io.write` writes VTU files.

    Points (n, dim) as they are, one cell block, ``point_sets`` and
    ``cell_sets`` (meshio's own set fields, which formats such as Abaqus and
    MED write), and the data arrays of the VTU form: 0/1 ``set:NAME`` arrays,
    the facet bit masks ``facets:NAME`` and the integer ``subarea`` array.
    :func:`from_meshio` reads it back as the same mesh.
    """
    import meshio

    if not isinstance(mesh, Mesh):
        raise ParameterTypeError(field="mesh", value=type(mesh).__name__,
                                 expected="a stitchmesh.Mesh")
    out = to_vtk_like(mesh, width=mesh.dim, dtype=np.uint8, native=True)
    return meshio.Mesh(out.points, out.cells, point_data=out.point_data,
                       cell_data=out.cell_data,
                       point_sets={k: np.asarray(v) for k, v in mesh.node_sets.items()},
                       cell_sets={k: [np.asarray(v)] for k, v in mesh.cell_sets.items()})
