"""XDMF 3 (``.xdmf``, ``.xmf``), written and read here: data inline in the XML or in HDF5.

One uniform grid named after the mesh, its ``Geometry`` (``XY`` or ``XYZ``) and
``Topology`` (meshio's names of the cell types), and ``Attribute`` arrays as
meshio writes them: the sets as in VTU files (0/1 ``set:NAME`` arrays,
``facets:NAME`` bit masks, ``subarea``), as 32-bit integers. With
``data_format="HDF"`` the heavy data goes to a ``.h5`` file beside the
``.xdmf`` (datasets ``data0``, ``data1``, ..., gzip level 4), written with h5py
(``pip install 'stitchmesh[xdmf]'``); both files are written atomically. The
XML variant needs no h5py. Reading takes our files and XDMF 3 files of other
tools with one grid of one cell type (the grid's name is the mesh name, but
meshio's fixed ``Grid``); other layouts go through meshio.
"""

from __future__ import annotations

from contextlib import nullcontext
from pathlib import Path
from xml.etree import ElementTree

import numpy as np

from ..errors import MeshFileError, ParameterError
from ..files import atomic_output
from ..mesh import Mesh
from ..optional import require
from .common import (
    DIM_ARRAY,
    FACET_PREFIX,
    SET_PREFIX,
    check_set_names,
    facet_bitmasks,
    facet_rows,
    masks,
    padded,
    read_with_meshio,
    refuse_options,
    subarea_ids,
    text_lines,
    trimmed,
    xml_name,
)
from .meshio_mesh import read_vtk_like

DATA_FORMATS = ("XML", "HDF")

TOPOLOGY_TYPES = {"line": "Polyline", "line3": "Edge_3", "quad": "Quadrilateral",
                  "quad8": "Quadrilateral_8", "quad9": "Quadrilateral_9",
                  "hexahedron": "Hexahedron", "hexahedron20": "Hexahedron_20",
                  "hexahedron27": "Hexahedron_27"}
"""XDMF's topology type of each cell type (meshio's names)."""

_READ_TYPES = {**{v: k for k, v in TOPOLOGY_TYPES.items()},
               "Quad_8": "quad8", "Quad_9": "quad9", "Hex_20": "hexahedron20",
               "Hex_27": "hexahedron27"}
_UNNAMED = "Grid"  # the grid name meshio writes: the file is named after its stem
_TYPES = {"i": "Int", "u": "UInt", "f": "Float"}


def _check_data_format(data_format) -> str:
    if data_format not in DATA_FORMATS:
        raise ParameterError(field="data_format", value=data_format,
                             expected="'XML' (data inline) or 'HDF' (heavy data in a .h5 "
                                      "file beside the .xdmf)")
    return data_format


def _attribute_type(shape: tuple[int, ...]) -> str:
    if len(shape) == 1 or shape[1] == 1:
        return "Scalar"
    return {2: "Vector", 3: "Vector", 6: "Tensor6", 9: "Tensor"}.get(shape[1], "Matrix")


def mesh_arrays(mesh: Mesh) -> tuple[np.ndarray, dict, dict]:
    """The points (n, max(dim, 2)) and the node and cell arrays of `mesh` (its sets,
    ``subarea``, and the dimension where the points do not show it)."""
    points = padded(mesh.points, max(mesh.dim, 2))
    point_data = masks(mesh.node_sets, mesh.n, np.int32)
    cell_data = masks(mesh.cell_sets, mesh.m, np.int32)
    cell_data.update({k: v.astype(np.int32) for k, v in facet_bitmasks(mesh).items()})
    cell_data["subarea"] = subarea_ids(mesh)
    if points.shape[1] != mesh.dim:
        cell_data[DIM_ARRAY] = np.full(mesh.m, mesh.dim, dtype=np.int32)
    return points, point_data, cell_data


def write(mesh: Mesh, path: Path, data_format: str = "XML", **options) -> None:
    """Write `mesh` as XDMF, atomically (``data_format`` ``"XML"`` or ``"HDF"``)."""
    refuse_options(options, "XDMF files (they take data_format)")
    write_results(mesh, path, data_format=data_format)


def write_results(mesh: Mesh, path: Path, point_data=None, cell_data=None,
                  component_names=None, data_format: str = "XML") -> None:
    """`mesh` with result arrays as XDMF (`data_format` ``"XML"``: inline, ``"HDF"``: in
    a ``.h5`` file beside it); each named component of a point array also as its own
    scalar array ``NAME_COMPONENT``."""
    check_set_names(mesh)
    _check_data_format(data_format)
    points, nodes, cells = mesh_arrays(mesh)
    extra = {k: np.asarray(v) for k, v in (point_data or {}).items()}
    for key, labels in dict(component_names or {}).items():
        extra.update({f"{key}_{label}": extra[key][:, k] for k, label in enumerate(labels)})
    nodes.update(extra)
    cells.update({k: np.asarray(v) for k, v in (cell_data or {}).items()})
    _write(path, mesh, points, nodes, cells, data_format)


def _write(path: Path, mesh: Mesh, points, nodes: dict, cells: dict, data_format: str) -> None:
    h5py = (require("h5py", "writing .xdmf with HDF5 heavy data") if data_format == "HDF"
            else None)
    h5_path = path.with_suffix(".h5")
    with (atomic_output(path) as output,
          atomic_output(h5_path) if h5py is not None else nullcontext() as heavy):
        store = h5py.File(heavy.temp, "w") if h5py is not None else None
        try:
            parts = _xml(mesh, points, nodes, cells, data_format, store, h5_path.name)
        finally:
            if store is not None:
                store.close()
        with open(output.temp, "w", encoding="utf-8", newline="\n") as stream:
            stream.writelines(parts)


def _xml(mesh: Mesh, points, nodes: dict, cells: dict, data_format: str, store,
         h5_name: str) -> list[str]:
    """The XML text of the grid, the heavy data inline or in `store` (an h5py file)."""
    counter = iter(range(1 << 62))

    def item(array: np.ndarray) -> list[str]:
        array = np.ascontiguousarray(array)
        if array.dtype.kind not in _TYPES:
            raise ParameterError(field="data", value=str(array.dtype),
                                 expected="integer or floating-point arrays")
        if array.dtype.kind == "f" and array.dtype.itemsize < 4:
            array = array.astype(np.float32)
        head = (f'<DataItem DataType="{_TYPES[array.dtype.kind]}" Dimensions="'
                f'{" ".join(str(s) for s in array.shape)}" Format="{data_format}" '
                f'Precision="{array.dtype.itemsize}">')
        if store is not None:
            name = f"data{next(counter)}"
            store.create_dataset(name, data=array, compression="gzip", compression_opts=4)
            return [head, f"{h5_name}:/{name}", "</DataItem>\n"]
        fmt = ("%.16e" if array.dtype.itemsize == 8 else "%.7e") if array.dtype.kind == "f" \
            else "%d"
        return [head, "\n", *text_lines(array.reshape(len(array), -1), fmt), "</DataItem>\n"]

    geometry = "XYZ"[:points.shape[1]]
    parts = ['<?xml version="1.0"?>\n<Xdmf Version="3.0">\n<Domain>\n',
             f'<Grid Name="{xml_name(mesh.name)}" GridType="Uniform">\n',
             f'<Geometry GeometryType="{geometry}">\n', *item(points), "</Geometry>\n",
             f'<Topology TopologyType="{TOPOLOGY_TYPES[mesh.cell_type]}" NumberOfElements='
             f'"{mesh.m}" NodesPerElement="{mesh.cells.shape[1]}">\n', *item(mesh.cells),
             "</Topology>\n"]
    for center, arrays in (("Node", nodes), ("Cell", cells)):
        for key, array in arrays.items():
            parts += [f'<Attribute Name="{xml_name(key)}" AttributeType="'
                      f'{_attribute_type(array.shape)}" Center="{center}">\n', *item(array),
                      "</Attribute>\n"]
    parts.append("</Grid>\n</Domain>\n</Xdmf>\n")
    return parts


# -- reading ------------------------------------------------------------------------
class _Unsupported(Exception):
    """A layout this reader leaves to meshio."""


def _data(element, path: Path, handles: dict) -> np.ndarray:
    """The array of a ``DataItem`` (inline XML or an HDF5 dataset beside `path`)."""
    shape = tuple(int(s) for s in element.get("Dimensions", "").split())
    kind = element.get("DataType", element.get("NumberType", "Float"))
    precision = int(element.get("Precision", "4"))
    codes = {"Float": "f", "Int": "i", "UInt": "u", "Char": "i", "UChar": "u"}
    if kind not in codes or not shape:
        raise _Unsupported(kind)
    dtype = np.dtype(f"{codes[kind]}{precision}")
    fmt = element.get("Format", "XML")
    text = (element.text or "").strip()
    if fmt == "XML":
        values = np.array(text.split(), dtype=np.float64 if dtype.kind == "f" else np.int64)
        if values.size != int(np.prod(shape)):
            raise MeshFileError(f"a DataItem of dimensions {shape} holds {values.size} "
                                "numbers", file=str(path))
        return values.astype(dtype).reshape(shape)
    if fmt != "HDF":
        raise _Unsupported(fmt)
    file_name, _, dataset = text.partition(":")
    h5py = require("h5py", "reading .xdmf with HDF5 heavy data")
    heavy = path.parent / file_name
    try:
        if heavy not in handles:
            handles[heavy] = h5py.File(heavy, "r")
        values = np.asarray(handles[heavy][dataset])
    except (OSError, KeyError, ValueError) as error:
        raise MeshFileError(f"cannot read it as XDMF: its heavy data {text!r} ({heavy}) is "
                            f"no HDF5 data set: {type(error).__name__}: {error}",
                            file=str(path)) from None
    if values.shape != shape:
        raise MeshFileError(f"the heavy data {text!r} has the shape {values.shape}, the "
                            f"DataItem says {shape}", file=str(path))
    return values


def _read_own(path: Path) -> Mesh:
    try:
        root = ElementTree.parse(path).getroot()
    except ElementTree.ParseError as error:
        raise MeshFileError(f"cannot read it as XDMF: {error}", file=str(path)) from None
    grids = root.findall("./Domain/Grid")
    if root.tag != "Xdmf" or root.get("Version", "3")[:1] != "3" or len(grids) != 1:
        raise _Unsupported("layout")
    grid = grids[0]
    handles: dict = {}
    points = cells = cell_type = None
    node_sets, cell_sets, facet_bits = {}, {}, {}
    dim = None
    try:
        for child in grid:
            items = list(child)
            if child.tag in ("Geometry", "Topology", "Attribute") and len(items) != 1:
                raise _Unsupported("data items")
            if child.tag == "Geometry":
                if child.get("GeometryType", "XYZ") not in ("XY", "XYZ"):
                    raise _Unsupported("geometry")
                points = _data(items[0], path, handles).astype(np.float64)
            elif child.tag == "Topology":
                cell_type = _READ_TYPES.get(child.get("TopologyType", ""))
                if cell_type is None:
                    raise _Unsupported("topology")
                cells = _data(items[0], path, handles).astype(np.intp)
            elif child.tag == "Attribute":
                key, center = child.get("Name", ""), child.get("Center", "Node")
                if key.startswith(SET_PREFIX) and len(key) > len(SET_PREFIX):
                    found = np.flatnonzero(_data(items[0], path, handles).ravel())
                    (node_sets if center == "Node" else cell_sets)[key[len(SET_PREFIX):]] = \
                        found
                elif key.startswith(FACET_PREFIX) and len(key) > len(FACET_PREFIX):
                    facet_bits[key[len(FACET_PREFIX):]] = _data(items[0], path, handles)
                elif key == DIM_ARRAY:
                    dim = int(_data(items[0], path, handles).ravel()[0])
            elif child.tag not in ("Information", "Time"):
                raise _Unsupported(child.tag)
    finally:
        for handle in handles.values():
            handle.close()
    if points is None or cells is None or points.ndim != 2 or cells.ndim != 2:
        raise MeshFileError("cannot read it as XDMF: no geometry or no topology",
                            file=str(path))
    name = grid.get("Name") or _UNNAMED
    facet_sets = {k: facet_rows(v.ravel(), cell_type, path) for k, v in facet_bits.items()}
    try:
        return Mesh(trimmed(points, dim if dim is not None else points.shape[1], path), cells,
                    cell_type, node_sets, cell_sets, path.stem if name == _UNNAMED else name,
                    facet_sets)
    except ValueError as error:
        raise MeshFileError(f"{str(path)!r}: {error}") from error


def read(path: Path) -> Mesh:
    """Read an XDMF file (the space dimension is the file's); layouts this reader does not
    take (several grids, mixed cells, XDMF 2) through meshio."""
    try:
        return _read_own(path)
    except _Unsupported:
        pass
    import meshio

    require("h5py", "reading .xdmf")  # meshio's XDMF module imports h5py
    data = read_with_meshio(meshio.xdmf.read, path, "XDMF 3")
    return read_vtk_like(data, path, path.stem, native_dim=True)
