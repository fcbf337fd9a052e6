"""VTK XML unstructured grids (``.vtu``), written here and read through meshio.

The file is laid out as meshio 5.3 writes it (the same XML, zlib blocks of
32 KiB), so every VTU reader reads it; the writer is ours so that a named set
costs what it holds. Node sets and cell sets are 0/1 ``UInt8`` arrays
``set:NAME``, facet sets bit masks ``facets:NAME``; such an array is made
block by block, and a block is compressed once per file for each content (as
runs of values) it has: every all-zero block is the same, and the parts of a
pattern repeat the same blocks. A set of k members costs O(k) plus a few bytes
per 32 KiB block, never a dense array of the mesh's size per set. The compressed
blocks of the large arrays (points, connectivity) are compressed on a thread
pool (zlib releases the GIL).
"""

from __future__ import annotations

import base64
import lzma
import os
import sys
import zlib
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..files import atomic_output
from ..mesh import Mesh
from .common import (
    DIM_ARRAY,
    FACET_PREFIX,
    SET_PREFIX,
    SUBAREA_ARRAY,
    apparent_dim,
    check_set_names,
    padded,
    read_with_meshio,
    refuse_options,
    subarea_ids,
    xml_name,
)
from .meshio_mesh import read_vtk_like

VTK_TYPES = {"vertex": 1, "line": 3, "quad": 9, "hexahedron": 12, "line3": 21, "quad8": 23,
             "hexahedron20": 25, "quad9": 28, "hexahedron27": 29}
"""VTK's cell type number of each cell type."""

NAME_ARRAY = "stitchmesh:name"
"""The field data array holding the mesh name (UTF-8 bytes)."""

BLOCK_SIZE = 32768
"""Bytes per compressed block (meshio's and VTK's default)."""

_COMPRESSORS = {"zlib": ("vtkZLibDataCompressor", zlib.compress),
                "lzma": ("vtkLZMADataCompressor", lzma.compress)}
_PARALLEL_BYTES = 1 << 22  # arrays from this size are compressed on the thread pool


@dataclass(frozen=True)
class Sparse:
    """A (length,) array of `dtype` that is zero but at `index` (where it is `values`)."""

    length: int
    index: np.ndarray
    values: np.ndarray | int
    dtype: np.dtype


def set_array(length: int, members) -> Sparse:
    """The 0/1 UInt8 array of a set."""
    return Sparse(length, np.asarray(members, dtype=np.intp), 1, np.dtype(np.uint8))


def facet_array(mesh: Mesh, rows: np.ndarray) -> Sparse:
    """The (m,) UInt8 bit mask of a facet set: bit k of a cell for its local facet k."""
    cells, first = np.unique(rows[:, 0], return_inverse=True)
    bits = np.zeros(len(cells), dtype=np.uint8)
    np.bitwise_or.at(bits, first.ravel(), (1 << rows[:, 1]).astype(np.uint8))
    return Sparse(mesh.m, cells, bits, np.dtype(np.uint8))


def _vtu_type(dtype: np.dtype) -> str:
    kind = {"f": "Float", "i": "Int", "u": "UInt"}[dtype.kind]
    return f"{kind}{8 * dtype.itemsize}"


class _Encoder:
    """The text of the data arrays: base64 of a block header and the compressed blocks."""

    def __init__(self, binary: bool, compression: str | None, pool):
        self.binary, self.pool = binary, pool
        self.compress = _COMPRESSORS[compression][1] if compression else None
        self.blocks: dict = {}  # compressed blocks of sets: by size (zeros) or by runs

    def _compressed(self, raw: bytes) -> list[bytes]:
        chunks = [raw[k:k + BLOCK_SIZE] for k in range(0, len(raw), BLOCK_SIZE)]
        if self.pool is not None and len(raw) >= _PARALLEL_BYTES:
            return list(self.pool.map(self.compress, chunks))
        return [self.compress(chunk) for chunk in chunks]

    def _zero_block(self, size: int) -> bytes:
        if size not in self.blocks:
            self.blocks[size] = self.compress(bytes(size))
        return self.blocks[size]

    def _sparse_blocks(self, array: Sparse) -> tuple[list[bytes], int]:
        itemsize = array.dtype.itemsize
        total = array.length * itemsize
        per_block = BLOCK_SIZE // itemsize
        count = -(-total // BLOCK_SIZE)
        if not count:
            return [], total
        last = total - (count - 1) * BLOCK_SIZE
        out = [self._zero_block(BLOCK_SIZE)] * (count - 1) + [self._zero_block(last)]
        order = np.argsort(array.index, kind="stable")
        index = array.index[order]
        values = (np.broadcast_to(array.values, array.index.shape)[order]
                  .astype(array.dtype, copy=False))
        touched, firsts = np.unique(index // per_block, return_index=True)
        bounds = np.append(firsts, len(index))
        for b, lo, hi in zip(touched.tolist(), bounds[:-1].tolist(), bounds[1:].tolist(),
                             strict=True):
            local, value = index[lo:hi] - b * per_block, values[lo:hi]
            # the block's content as runs of equal values at consecutive places
            heads = np.flatnonzero(np.r_[True, (local[1:] != local[:-1] + 1)
                                         | (value[1:] != value[:-1])])
            size = BLOCK_SIZE if b < count - 1 else last
            key = (size, array.dtype.str, local[heads].tobytes(),
                   np.diff(np.append(heads, hi - lo)).tobytes(), value[heads].tobytes())
            if key not in self.blocks:
                block = np.zeros(size // itemsize, dtype=array.dtype)
                block[local] = value
                self.blocks[key] = self.compress(block.tobytes())
            out[b] = self.blocks[key]
        return out, total

    def text(self, array) -> str:
        """The base64 text of `array` (an ndarray or a :class:`Sparse`)."""
        if isinstance(array, Sparse) and self.binary and self.compress is not None:
            blocks, total = self._sparse_blocks(array)
        else:
            if isinstance(array, Sparse):
                dense = np.zeros(array.length, dtype=array.dtype)
                dense[array.index] = array.values
                array = dense
            if not self.binary:
                fmt = "{:.11e}\n" if array.dtype.kind == "f" else "{:d}\n"
                return "".join(fmt.format(item) for item in array.reshape(-1))
            raw = array.tobytes()
            if self.compress is None:
                header = np.array(len(raw), dtype=np.uint32)
                return base64.b64encode(header.tobytes() + raw).decode()
            blocks, total = self._compressed(raw), len(raw)
        count = len(blocks)
        last = total - (count - 1) * BLOCK_SIZE
        header = np.array([count, BLOCK_SIZE, last] + [len(b) for b in blocks], dtype=np.uint32)
        return (base64.b64encode(header.tobytes()).decode()
                + base64.b64encode(b"".join(blocks)).decode())


def write_grid(path: Path, points: np.ndarray, cell_type: str, cells: np.ndarray,
               point_data: dict, cell_data: dict, *, binary: bool = True,
               compression: str | None = "zlib", component_names=None,
               name: str = "") -> None:
    """Write one unstructured grid of one cell type as VTU, atomically.

    Parameters
    ----------
    points : (n, 3) float ndarray
    cells : (m, nu) int ndarray
    point_data, cell_data : dict of str to ndarray or Sparse
        (n,) / (n, k) and (m,) / (m, k) arrays, by name (written verbatim
        after XML escaping).
    component_names : dict of str to sequence of str, optional
        ``ComponentName<k>`` attributes of named point arrays.
    name : str
        The mesh name, as the grid's field data array ``stitchmesh:name`` (its UTF-8
        bytes), if not empty.
    """
    if compression is not None and compression not in _COMPRESSORS:
        raise InputError("unknown VTU compression", field="compression", value=compression,
                         expected=f"one of {sorted(_COMPRESSORS)} or None")
    names = dict(component_names or {})
    m, nu = cells.shape
    connectivity = cells.ravel()
    offsets = nu * np.arange(1, m + 1, dtype=connectivity.dtype)
    types = np.full(m, VTK_TYPES[cell_type])
    compressed = binary and compression is not None
    workers = min(2, os.cpu_count() or 1)
    with atomic_output(path) as output, ThreadPoolExecutor(workers) as pool:
        encoder = _Encoder(binary, compression, pool if compressed and workers > 1 else None)
        with open(output.temp, "w", encoding="utf-8", newline="\n") as stream:
            order = "LittleEndian" if sys.byteorder == "little" else "BigEndian"
            compressor = f' compressor="{_COMPRESSORS[compression][0]}"' if compressed else ""
            stream.write('<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid" '
                         f'version="0.1" byte_order="{order}"{compressor}>\n'
                         "<!--This file was written by stitchmesh-->\n<UnstructuredGrid>\n")

            def data_array(name, array, labels=()):
                dtype = array.dtype
                shape = (array.length,) if isinstance(array, Sparse) else array.shape
                components = f' NumberOfComponents="{shape[1]}"' if len(shape) == 2 else ""
                labelled = "".join(f' ComponentName{k}="{xml_name(label)}"'
                                   for k, label in enumerate(labels))
                stream.write(f'<DataArray type="{_vtu_type(np.dtype(dtype))}" '
                             f'Name="{xml_name(name)}"{labelled}{components} '
                             f'format="{"binary" if binary else "ascii"}">\n')
                stream.write(encoder.text(array if isinstance(array, Sparse)
                                          else np.ascontiguousarray(array)))
                stream.write("\n</DataArray>\n")

            if name:
                stream.write("<FieldData>\n")
                data_array(NAME_ARRAY, np.frombuffer(name.encode(), dtype=np.uint8))
                stream.write("</FieldData>\n")
            stream.write(f'<Piece NumberOfPoints="{len(points)}" NumberOfCells="{m}">\n<Points>\n')
            data_array("Points", np.asarray(points, dtype=np.float64))
            stream.write("</Points>\n<Cells>\n")
            data_array("connectivity", connectivity)
            data_array("offsets", offsets)
            data_array("types", types)
            stream.write("</Cells>\n")
            for section, arrays in (("PointData", point_data), ("CellData", cell_data)):
                if arrays:
                    stream.write(f"<{section}>\n")
                    for name, array in arrays.items():
                        data_array(name, array, names.get(name, ()) if section == "PointData"
                                   else ())
                    stream.write(f"</{section}>\n")
            stream.write("</Piece>\n</UnstructuredGrid>\n</VTKFile>\n")


def set_arrays(mesh: Mesh) -> tuple[dict, dict]:
    """The point and cell arrays of `mesh`'s sets, ``subarea`` and (if padding hides it)
    the dimension, as the VTU file holds them."""
    cell_data = {SET_PREFIX + k: set_array(mesh.m, v) for k, v in mesh.cell_sets.items()}
    cell_data.update({FACET_PREFIX + k: facet_array(mesh, rows)
                      for k, rows in mesh.facet_sets.items()})
    cell_data[SUBAREA_ARRAY] = subarea_ids(mesh)
    if apparent_dim(padded(mesh.points, 3), mesh.cell_type) != mesh.dim:
        cell_data[DIM_ARRAY] = np.full(mesh.m, mesh.dim, dtype=np.int32)
    point_data = {SET_PREFIX + k: set_array(mesh.n, v) for k, v in mesh.node_sets.items()}
    return point_data, cell_data


def write(mesh: Mesh, path: Path, binary: bool = True, compression: str | None = "zlib",
          **options) -> None:
    """Write `mesh` as VTU (see the module docstring), atomically."""
    refuse_options(options, "VTU files (they take binary and compression)")
    check_set_names(mesh)
    point_data, cell_data = set_arrays(mesh)
    write_grid(path, padded(mesh.points, 3), mesh.cell_type, mesh.cells, point_data, cell_data,
               binary=bool(binary), compression=compression, name=mesh.name)


def write_results(mesh: Mesh, path: Path, point_data=None, cell_data=None,
                  component_names=None) -> None:
    """`mesh` with result arrays as VTU (:func:`stitchmesh.io.write_results`)."""
    check_set_names(mesh)
    points, cells = set_arrays(mesh)
    points.update({k: np.asarray(v) for k, v in (point_data or {}).items()})
    cells.update({k: np.asarray(v) for k, v in (cell_data or {}).items()})
    write_grid(path, padded(mesh.points, 3), mesh.cell_type, mesh.cells, points, cells,
               component_names=component_names, name=mesh.name)


def read(path: Path) -> Mesh:
    """Read a VTU file (written here or by another tool) through meshio."""
    import meshio

    data = read_with_meshio(meshio.vtu.read, path, "VTK XML unstructured grid")
    name = data.field_data.get(NAME_ARRAY)
    try:
        name = bytes(np.asarray(name, dtype=np.uint8)).decode() if name is not None else None
    except UnicodeDecodeError:
        name = None
    return read_vtk_like(data, path, name or path.stem)
