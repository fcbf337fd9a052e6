"""VTK XML unstructured grids (``.vtu``), written and read here (other tools' files
through meshio).

The file is laid out as meshio 5.3 writes it (the same XML, zlib blocks of
32 KiB), so every VTU reader reads it; the writer is ours so that a named set
costs what it holds. Node sets and cell sets are 0/1 ``UInt8`` arrays
``set:NAME``, facet sets bit masks ``facets:NAME``; such an array is made
block by block, and a block is compressed once per file for each content (as
runs of values) it has: every all-zero block is the same, and the parts of a
pattern repeat the same blocks. The blocks of all sets are found at once, as one
sorted list of members: a set of k members costs O(k) plus a few bytes per
32 KiB block, never a dense array of the mesh's size per set. Set blocks are
compressed with zlib's run-length strategy (3x faster than the default on 0/1
data, and smaller), the others at zlib's level 1 (on coordinates and connectivity
4-5x faster than the default level 6, the blocks some 8 % larger); the blocks are
listed first and then compressed all together on two threads (zlib releases the GIL).

Reading: a file this module wrote (it says so in a comment) is read here. The set
arrays of the whole file are decoded at once: every distinct compressed block
(the all-zero blocks are one) is decompressed once, in batches on two threads,
and the nonzero bytes of a batch found by one scan; each set's members are then
gathered from its blocks' in one vectorised step, so a set costs a few
dictionary look-ups plus what it holds, and no dense array per set is made.
Files of other tools, and layouts this reader does not know (appended data,
several pieces or cell types), are read through meshio.
"""

from __future__ import annotations

import base64
import binascii
import lzma
import os
import struct
import sys
import zlib
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from functools import partial
from itertools import accumulate, pairwise
from pathlib import Path

import numpy as np

from ..arrays import split_at
from ..errors import InputError, MeshFileError
from ..files import atomic_output
from ..mesh import Mesh
from .common import (
    DIM_ARRAY,
    FACET_PREFIX,
    SET_PREFIX,
    SUBAREA_ARRAY,
    apparent_dim,
    check_set_names,
    facet_rows,
    padded,
    read_with_meshio,
    refuse_options,
    subarea_ids,
    trimmed,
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

WORKERS = 2
"""Threads compressing the data blocks, the writing one among them (at most the cores)."""

_COMPRESSORS = {"zlib": ("vtkZLibDataCompressor", partial(zlib.compress, level=1)),
                "lzma": ("vtkLZMADataCompressor", lzma.compress)}  # zlib level 1: see above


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


def _rle(level: int = 6):
    """zlib with the run-length strategy: as any zlib stream to readers, 3x faster and
    smaller on the 0/1 blocks of sets than the default strategy."""
    def compress(data) -> bytes:
        stream = zlib.compressobj(level, zlib.DEFLATED, zlib.MAX_WBITS, 8, zlib.Z_RLE)
        return stream.compress(data) + stream.flush()
    return compress


def _block_of(size: int, dtype: np.dtype, local: np.ndarray, values) -> np.ndarray:
    """A block of a set array: `size` bytes of `dtype`, zero but at `local` (`values`)."""
    block = np.zeros(size // dtype.itemsize, dtype=dtype)
    block[local] = values
    return block


class _Encoder:
    """The text of the data arrays: base64 of a block header and the compressed blocks.

    :meth:`text` returns a callable that gives the text. The blocks are listed
    first (each distinct block of the sets once: every all-zero block is the
    same, and the parts of a pattern repeat the same blocks) and compressed all
    together when the first text is asked for, while no other Python code runs
    that would keep the threads waiting for the GIL: the pool's threads take the
    data arrays' blocks, this thread the sets' small ones, then helps them (zlib
    releases the GIL).
    """

    def __init__(self, binary: bool, compression: str | None, pool=None, helpers: int = 0):
        self.binary, self.pool, self.helpers = binary, pool, helpers if pool is not None else 0
        self.compress = _COMPRESSORS[compression][1] if compression else None
        self.compress_sets = _rle() if compression == "zlib" else self.compress
        self.blocks: dict = {}  # compressed blocks of sets: by size (zeros) or by runs
        self.prepared: dict = {}  # id of a Sparse array -> (its blocks, its bytes)
        self.tasks: list = []  # (compress, buffer or the arguments of _block_of): to do
        self.done: list[bytes] = []  # the compressed blocks, by number

    def _submit(self, compress, data) -> int:
        """List `data` for `compress`; its number for :meth:`_result`."""
        self.tasks.append((compress, data))
        return len(self.done) + len(self.tasks) - 1

    def _result(self, number: int) -> bytes:
        if number >= len(self.done):
            self._compress_listed()
        return self.done[number]

    def _compress_listed(self) -> None:
        tasks, self.tasks = self.tasks, []
        out: list = [None] * len(tasks)
        small = [k for k, (_, data) in enumerate(tasks) if isinstance(data, tuple)]
        large = [k for k, (_, data) in enumerate(tasks) if not isinstance(data, tuple)]
        # the helpers take the data arrays' blocks (a thread switch per block costs little
        # beside their compression), this thread the sets' small blocks, then helps them
        shared = iter(large)

        def run(numbers) -> None:
            for k in numbers:
                compress, data = tasks[k]
                out[k] = compress(_block_of(*data) if isinstance(data, tuple) else data)

        helpers = [self.pool.submit(run, shared) for _ in range(min(self.helpers, len(large)))]
        run(small)
        run(shared)
        for helper in helpers:
            helper.result()
        self.done.extend(out)

    def _set_block(self, key, raw) -> int:
        if key not in self.blocks:
            self.blocks[key] = self._submit(self.compress_sets, raw)
        return self.blocks[key]

    def prepare(self, arrays) -> None:
        """List the blocks of all the :class:`Sparse` `arrays` at once: the arrays of one
        length and type are handled as one sorted list of (array, index, value) rows, so
        an array costs its members, not numpy calls."""
        groups: dict = {}
        for array in arrays:
            groups.setdefault((array.length, array.dtype.str), []).append(array)
        for (length, _), group in groups.items():
            self._prepare_group(group, length, group[0].dtype)

    def _prepare_group(self, group, length: int, dtype: np.dtype) -> None:
        itemsize = dtype.itemsize
        total = length * itemsize
        per_block = BLOCK_SIZE // itemsize
        count = -(-total // BLOCK_SIZE)
        last = total - (count - 1) * BLOCK_SIZE
        zeros = ([self._set_block(BLOCK_SIZE, bytes(BLOCK_SIZE))] * (count - 1)
                 + [self._set_block(last, bytes(last))]) if count else []
        outs = []
        for array in group:
            outs.append(list(zeros))
            self.prepared[id(array)] = (outs[-1], total)
        sizes = [len(a.index) for a in group]
        if not count or not sum(sizes):
            return
        owner = np.repeat(np.arange(len(group)), sizes)
        index = np.concatenate([a.index for a in group]).astype(np.intp, copy=False)
        values = np.repeat(np.array([0 if np.ndim(a.values) else a.values for a in group],
                                    dtype=dtype), sizes)
        ends = np.cumsum(sizes).tolist()
        for k in [k for k, a in enumerate(group) if np.ndim(a.values)]:  # facet bit masks
            values[ends[k] - sizes[k]:ends[k]] = group[k].values
        if not ((owner[1:] > owner[:-1]) | (index[1:] > index[:-1])).all():
            order = np.lexsort((index, owner))  # (sets are sorted: rarely needed)
            owner, index, values = owner[order], index[order], values[order]
        block_of = index // per_block
        local = index - block_of * per_block
        new_block = np.r_[True, (block_of[1:] != block_of[:-1]) | (owner[1:] != owner[:-1])]
        # the content of each touched block as runs of equal values at consecutive places
        heads = np.flatnonzero(new_block | np.r_[True, (local[1:] != local[:-1] + 1)
                                                 | (values[1:] != values[:-1])])
        lengths = np.diff(np.append(heads, index.size))
        firsts = np.flatnonzero(new_block)
        bounds = np.append(firsts, index.size).tolist()
        head_bounds = np.searchsorted(heads, np.append(firsts, index.size)).tolist()
        runs = np.rec.fromarrays([local[heads], lengths, values[heads]]).view(np.ndarray)
        for j, (k, b) in enumerate(zip(owner[firsts].tolist(), block_of[firsts].tolist(),
                                       strict=True)):
            size = BLOCK_SIZE if b < count - 1 else last
            key = (size, dtype.str, runs[head_bounds[j]:head_bounds[j + 1]].tobytes())
            if key not in self.blocks:
                self.blocks[key] = self._submit(self.compress_sets, (
                    size, dtype, local[bounds[j]:bounds[j + 1]], values[bounds[j]:bounds[j + 1]]))
            outs[k][b] = self.blocks[key]

    def text(self, array):
        """A callable giving the base64 text of `array` (an ndarray or a :class:`Sparse`)."""
        if isinstance(array, Sparse) and self.binary and self.compress is not None:
            if id(array) not in self.prepared:
                self.prepare([array])
            blocks, total = self.prepared.pop(id(array))
        else:
            if isinstance(array, Sparse):
                dense = np.zeros(array.length, dtype=array.dtype)
                dense[array.index] = array.values
                array = dense
            if not self.binary:
                fmt = "{:.11e}\n" if array.dtype.kind == "f" else "{:d}\n"
                text = "".join(fmt.format(item) for item in array.reshape(-1))
                return lambda: text
            raw = memoryview(np.ascontiguousarray(array)).cast("B")
            if self.compress is None:
                header = np.array(len(raw), dtype=np.uint32)
                text = base64.b64encode(header.tobytes() + raw).decode()
                return lambda: text
            total = len(raw)
            blocks = [self._submit(self.compress, raw[k:k + BLOCK_SIZE])
                      for k in range(0, total, BLOCK_SIZE)]

        def finish() -> str:
            done = [self._result(block) for block in blocks]
            count = len(done)
            last = total - (count - 1) * BLOCK_SIZE
            header = struct.pack(f"={count + 3}I", count, BLOCK_SIZE, last, *map(len, done))
            return (base64.b64encode(header).decode()
                    + base64.b64encode(b"".join(done)).decode())
        return finish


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
    workers = min(WORKERS, os.cpu_count() or 1)
    parts: list = []  # the file: text, and callables giving the text of data arrays

    def data_array(name, array, labels=()):
        dtype = array.dtype
        shape = (array.length,) if isinstance(array, Sparse) else array.shape
        components = f' NumberOfComponents="{shape[1]}"' if len(shape) == 2 else ""
        labelled = "".join(f' ComponentName{k}="{xml_name(label)}"'
                           for k, label in enumerate(labels))
        parts.append(f'<DataArray type="{_vtu_type(np.dtype(dtype))}" '
                     f'Name="{xml_name(name)}"{labelled}{components} '
                     f'format="{"binary" if binary else "ascii"}">\n')
        parts.append(encoder.text(array if isinstance(array, Sparse)
                                  else np.ascontiguousarray(array)))
        parts.append("\n</DataArray>\n")

    helpers = workers - 1 if compressed else 0  # threads besides this one
    with atomic_output(path) as output, ThreadPoolExecutor(max(1, helpers)) as pool:
        encoder = _Encoder(binary, compression, pool, helpers)
        if compressed:
            encoder.prepare([a for arrays in (point_data, cell_data) for a in arrays.values()
                             if isinstance(a, Sparse)])
        order = "LittleEndian" if sys.byteorder == "little" else "BigEndian"
        compressor = f' compressor="{_COMPRESSORS[compression][0]}"' if compressed else ""
        parts.append('<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid" '
                     f'version="0.1" byte_order="{order}"{compressor}>\n'
                     "<!--This file was written by stitchmesh-->\n<UnstructuredGrid>\n")
        if name:
            parts.append("<FieldData>\n")
            data_array(NAME_ARRAY, np.frombuffer(name.encode(), dtype=np.uint8))
            parts.append("</FieldData>\n")
        parts.append(f'<Piece NumberOfPoints="{len(points)}" NumberOfCells="{m}">\n<Points>\n')
        data_array("Points", np.asarray(points, dtype=np.float64))
        parts.append("</Points>\n<Cells>\n")
        data_array("connectivity", connectivity)
        data_array("offsets", offsets)
        data_array("types", types)
        parts.append("</Cells>\n")
        for section, arrays in (("PointData", point_data), ("CellData", cell_data)):
            if arrays:
                parts.append(f"<{section}>\n")
                for array_name, array in arrays.items():
                    data_array(array_name, array, names.get(array_name, ())
                               if section == "PointData" else ())
                parts.append(f"</{section}>\n")
        parts.append("</Piece>\n</UnstructuredGrid>\n</VTKFile>\n")
        with open(output.temp, "w", encoding="utf-8", newline="\n") as stream:
            for part in parts:
                stream.write(part if isinstance(part, str) else part())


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


# -- reading ------------------------------------------------------------------------
_SIGNATURE = b"<!--This file was written by stitchmesh-->"
_NUMPY_TYPES = {f"{kind}{bits}": np.dtype(f"{code}{bits // 8}")
                for kind, code in (("Float", "f"), ("Int", "i"), ("UInt", "u"))
                for bits in (8, 16, 32, 64) if not (kind == "Float" and bits < 32)}


_DECOMPRESSORS = {"vtkZLibDataCompressor": zlib.decompress,
                  "vtkLZMADataCompressor": lzma.decompress}


class _Unsupported(Exception):
    """A file this reader does not read (meshio does)."""


_SCAN_BYTES = 1 << 18
"""Raw bytes of distinct blocks decompressed and scanned per task of the thread pool (at
least one block): what a thread holds at once."""


class _Decoder:
    """The data arrays of a VTU file as this module writes it; the 0/1 set arrays all at
    once (:meth:`sparse`, as the module docstring says)."""

    def __init__(self, root_attributes: dict):
        compressor = root_attributes.get("compressor")
        if compressor is not None and compressor not in _DECOMPRESSORS:
            raise _Unsupported(compressor)
        if root_attributes.get("header_type", "UInt32") != "UInt32":
            raise _Unsupported("header_type")
        self.decompress = _DECOMPRESSORS[compressor] if compressor else None
        self.order = "<" if root_attributes.get("byte_order", "LittleEndian") == \
            "LittleEndian" else ">"

    def _blocks(self, text: str) -> tuple[bytes, list[int], int, int]:
        """The compressed data of a data array's text, the compressed size of each of its
        blocks, the raw size of a block and that of the last block."""
        text = text.strip()
        if any(space in text for space in " \n\t\r"):
            text = "".join(text.split())
        count = struct.unpack(self.order + "I", binascii.a2b_base64(text[:8])[:4])[0]
        size = 4 * (3 + count)
        header_chars = 4 * (-(-size // 3))
        header = binascii.a2b_base64(text[:header_chars])
        if len(header) < size:
            raise ValueError(f"a data array's header holds {len(header)} bytes, "
                             f"{size} expected")
        head = struct.unpack_from(f"{self.order}{3 + count}I", header)
        sizes = list(head[3:])
        data = binascii.a2b_base64(text[header_chars:])
        if len(data) != sum(sizes):
            raise ValueError(f"a data array holds {len(data)} bytes, its header says "
                             f"{sum(sizes)}")
        last = head[2] if head[2] or not count else head[1]
        return data, sizes, head[1], last

    def dense(self, text: str, dtype: np.dtype, fmt: str) -> np.ndarray:
        """The whole array."""
        dtype = dtype.newbyteorder(self.order)
        if fmt == "ascii":
            return np.array(text.split(), dtype=np.float64 if dtype.kind == "f" else np.int64
                            ).astype(dtype)
        if fmt != "binary":
            raise _Unsupported(fmt)
        if self.decompress is None:
            raw = base64.b64decode("".join(text.split()))
            length = int(np.frombuffer(raw[:4], dtype=self.order + "u4")[0])
            return np.frombuffer(raw[4:4 + length], dtype=dtype)
        data, sizes, _, _ = self._blocks(text)
        view = memoryview(data)
        bounds = [0, *accumulate(sizes)]
        return np.frombuffer(b"".join(self.decompress(view[a:b]) for a, b in
                                      pairwise(bounds)), dtype=dtype)

    def sparse(self, arrays: list[tuple[str, np.dtype, str, int]], pool
               ) -> list[tuple[np.ndarray, np.ndarray]]:
        """The places and values of the nonzero entries of each ``(text, dtype, format,
        length)`` array: compressed binary UInt8 arrays in bulk, others one by one."""
        bulk = [number for number, (_, dtype, fmt, _) in enumerate(arrays) if fmt == "binary"
                and self.decompress is not None and dtype.itemsize == 1]
        out = dict(zip(bulk, self._sparse_uint8([arrays[k] for k in bulk], pool), strict=True))
        for number, (text, dtype, fmt, length) in enumerate(arrays):
            if number not in out:
                values = self.dense(text, dtype, fmt)
                if len(values) != length:
                    raise ValueError(f"a data array holds {len(values)} values, {length} "
                                     "expected")
                where = np.flatnonzero(values)
                where.setflags(write=False)
                out[number] = (where, values[where])
        return [out[number] for number in range(len(arrays))]

    def _sparse_uint8(self, arrays, pool) -> list[tuple[np.ndarray, np.ndarray]]:
        if not arrays:
            return []
        table: dict[bytes, int] = {}  # compressed block -> its number among the distinct
        ids: list[int] = []  # the distinct block of each block of each array
        offsets: list[int] = []  # the place of each block's first value in its array
        raw_sizes: list[int] = []  # the raw size the header gives each block
        per_array: list[int] = []  # blocks per array
        for text, dtype, _, length in arrays:
            data, sizes, block_size, last = self._blocks(text)
            total = (len(sizes) - 1) * block_size + last if sizes else 0
            if total != length * dtype.itemsize:
                raise ValueError(f"a data array holds {total} bytes, "
                                 f"{length * dtype.itemsize} expected")
            bounds = list(accumulate(sizes, initial=0))
            ids.extend([table.setdefault(block, len(table)) for block in
                        map(data.__getitem__, map(slice, bounds, bounds[1:]))])
            offsets.extend(range(0, len(sizes) * block_size, block_size))
            raw_sizes.extend([block_size] * (len(sizes) - 1) + [last] * bool(sizes))
            per_array.append(len(sizes))
        distinct = list(table)
        ids = np.array(ids, dtype=np.intp)
        raw_sizes = np.array(raw_sizes, dtype=np.int64)
        expected = np.zeros(len(distinct), dtype=np.int64)
        expected[ids] = raw_sizes
        batch = np.cumsum(expected) // _SCAN_BYTES  # the batch of each distinct block
        bounds = [0, *(np.flatnonzero(np.diff(batch)) + 1).tolist(), len(distinct)]
        batches = [distinct[a:b] for a, b in pairwise(bounds)]
        scanned = (list(pool.map(self._scan, batches)) if pool is not None and len(batches) > 1
                   else [self._scan(batch) for batch in batches])
        lengths, counts, places, values = (np.concatenate(part)
                                           for part in zip(*scanned, strict=True))
        wrong = np.flatnonzero(lengths[ids] != raw_sizes)
        if wrong.size:
            raise ValueError(f"a compressed block holds {lengths[ids[wrong[0]]]} bytes, its "
                             f"header says {raw_sizes[wrong[0]]}")
        # the nonzero entries of every block of every array, in order: the entries of
        # its distinct block, moved to the block's place in its array
        hits = counts[ids]
        block_of_hit = np.repeat(np.arange(len(ids)), hits)
        entry = ((np.cumsum(counts) - counts)[ids] - np.cumsum(hits) + hits)[block_of_hit] \
            + np.arange(int(hits.sum()))
        members = places[entry] + np.array(offsets, dtype=np.intp)[block_of_hit]
        member_values = values[entry]
        for array in (members, member_values):
            array.setflags(write=False)
        array_of_block = np.repeat(np.arange(len(per_array)), per_array)
        cuts = np.cumsum(np.bincount(array_of_block, weights=hits, minlength=len(per_array))
                         ).astype(np.intp)[:-1]
        return list(zip(split_at(members, cuts), split_at(member_values, cuts), strict=True))

    def _scan(self, blocks: list[bytes]) -> tuple[np.ndarray, ...]:
        """The (k,) raw sizes and numbers of nonzero bytes of `blocks`, and the places (in
        their block) and values of those bytes, block after block."""
        raws = [self.decompress(block) for block in blocks]
        lengths = np.fromiter(map(len, raws), dtype=np.int64, count=len(raws))
        joined = np.frombuffer(b"".join(raws), dtype=np.uint8)
        del raws
        whole = len(joined) // 8 * 8  # 8 bytes at a time, then the rest
        words = np.flatnonzero(joined[:whole].view(np.uint64))
        candidates = (words[:, None] * 8 + np.arange(8)).ravel()
        hits = np.concatenate([candidates[joined[candidates] != 0],
                               whole + np.flatnonzero(joined[whole:])])
        ends = np.cumsum(lengths)
        owner = np.searchsorted(ends, hits, side="right")
        counts = np.bincount(owner, minlength=len(blocks)).astype(np.int64)
        return lengths, counts, (hits - (ends - lengths)[owner]).astype(np.intp), joined[hits]


def _written_here(path: Path) -> bool:
    with open(path, "rb") as stream:
        return _SIGNATURE in stream.read(512)


def _read_own(path: Path) -> Mesh:
    """Read a VTU file this module wrote (raises _Unsupported for other layouts)."""
    from xml.etree import ElementTree  # reading only: a build imports no XML parser

    decoder = None
    section = None
    sizes = {}
    dense: dict[str, np.ndarray] = {}
    sparse: list[tuple[str, str, tuple]] = []  # (kind, set name, (text, dtype, format, section))
    name = None
    dim = None
    for event, element in ElementTree.iterparse(path, events=("start", "end")):
        tag = element.tag
        if event == "start":
            if tag == "VTKFile":
                if element.get("type") != "UnstructuredGrid":
                    raise _Unsupported("type")
                decoder = _Decoder(element.attrib)
            elif tag in ("FieldData", "Points", "Cells", "PointData", "CellData"):
                section = tag
            elif tag == "Piece":
                if sizes:
                    raise _Unsupported("several pieces")
                sizes = {"n": int(element.get("NumberOfPoints")),
                         "m": int(element.get("NumberOfCells"))}
            elif tag == "AppendedData":
                raise _Unsupported("appended data")
            continue
        if tag != "DataArray":
            if tag in ("FieldData", "Points", "Cells", "PointData", "CellData"):
                section = None
            continue
        key, fmt = element.get("Name", ""), element.get("format", "ascii")
        dtype = _NUMPY_TYPES.get(element.get("type", ""))
        if dtype is None or decoder is None:
            raise _Unsupported(element.get("type"))
        text = element.text or ""
        element.clear()
        if section == "FieldData" and key == NAME_ARRAY:
            try:
                name = bytes(decoder.dense(text, dtype, fmt).astype(np.uint8)).decode()
            except UnicodeDecodeError:
                name = None
        elif section in ("Points", "Cells"):
            dense[key] = decoder.dense(text, dtype, fmt)
        elif section in ("PointData", "CellData") and key.startswith(SET_PREFIX) and \
                len(key) > len(SET_PREFIX):
            kind = "node" if section == "PointData" else "cell"
            sparse.append((kind, key[len(SET_PREFIX):], (text, dtype, fmt, section)))
        elif section == "CellData" and key.startswith(FACET_PREFIX) and \
                len(key) > len(FACET_PREFIX):
            sparse.append(("facet", key[len(FACET_PREFIX):], (text, dtype, fmt, section)))
        elif section == "CellData" and key == DIM_ARRAY:
            dim = int(decoder.dense(text, dtype, fmt)[0])
    if not sizes or decoder is None:
        raise MeshFileError("cannot read it as a VTK XML unstructured grid: no Piece",
                            file=str(path))
    arrays = [(text, dtype, fmt, sizes["n" if where == "PointData" else "m"])
              for _, _, (text, dtype, fmt, where) in sparse]
    # the sets are decoded on the threads (zlib releases the GIL)
    with ThreadPoolExecutor(min(WORKERS, os.cpu_count() or 1)) as pool:
        found = decoder.sparse(arrays, pool)
    sets: dict[str, dict] = {"node": {}, "cell": {}, "facet": {}}
    for (kind, set_name, _), result in zip(sparse, found, strict=True):
        sets[kind][set_name] = result if kind == "facet" else result[0]
    return _assemble_own(path, sizes, dense, sets, name or path.stem, dim)


def _facet_sets(facet_bits: dict, cell_type: str, path: Path) -> dict[str, np.ndarray]:
    """The (k, 2) sorted, read-only (cell, local facet) rows of every facet set from its
    cells' bit masks, all sets at once."""
    if not facet_bits:
        return {}
    where = np.concatenate([w for w, _ in facet_bits.values()])
    rows = facet_rows(np.concatenate([b for _, b in facet_bits.values()]), cell_type, path)
    ends = np.cumsum([len(w) for w, _ in facet_bits.values()])
    owner = np.searchsorted(ends, rows[:, 0], side="right")
    rows = np.column_stack([where[rows[:, 0]], rows[:, 1]]).astype(np.intp)
    rows.setflags(write=False)
    ends = np.cumsum(np.bincount(owner, minlength=len(facet_bits)))
    return dict(zip(facet_bits, split_at(rows, ends[:-1]), strict=True))


def _assemble_own(path, sizes, dense, sets, name, dim) -> Mesh:
    missing = sorted({"Points", "connectivity", "offsets", "types"} - set(dense))
    if missing:
        raise MeshFileError(f"cannot read it as a VTK XML unstructured grid: no "
                            f"{missing[0]}", file=str(path))
    n, m = sizes["n"], sizes["m"]
    types = np.unique(dense["types"])
    kinds = {number: kind for kind, number in VTK_TYPES.items()}
    if len(types) != 1 or int(types[0]) not in kinds:
        raise _Unsupported("cell types")  # meshio names them
    cell_type = kinds[int(types[0])]
    connectivity, offsets = dense["connectivity"], dense["offsets"]
    nu = len(connectivity) // m if m else 0
    if (m == 0 or len(dense["types"]) != m or len(offsets) != m or nu * m != len(connectivity)
            or (offsets != nu * np.arange(1, m + 1)).any()):
        raise _Unsupported("cell layout")
    points = dense["Points"]
    if points.size != 3 * n:
        raise MeshFileError(f"cannot read it as a VTK XML unstructured grid: {points.size} "
                            f"point coordinates for {n} points", file=str(path))
    points = points.reshape(n, 3).astype(np.float64)
    points = trimmed(points, dim if dim is not None else apparent_dim(points, cell_type), path)
    cells = connectivity.reshape(m, nu).astype(np.intp)
    facet_sets = _facet_sets(sets["facet"], cell_type, path)
    try:
        # every set is sorted, unique, read-only and intp as decoded (its members are
        # places in arrays of the mesh's sizes); validate() checks the rest
        mesh = Mesh.from_trusted(points, cells, cell_type, sets["node"], sets["cell"], name,
                                 facet_sets=facet_sets, frozen_sets=True)
        mesh.validate()
    except ValueError as error:
        raise MeshFileError(f"{str(path)!r}: {error}") from error
    return mesh


def read(path: Path) -> Mesh:
    """Read a VTU file: files this module wrote by its own reader (the set arrays decoded
    all at once), others through meshio."""
    from xml.etree import ElementTree

    if _written_here(path):
        try:
            return _read_own(path)
        except _Unsupported:
            pass
        except (ElementTree.ParseError, binascii.Error, zlib.error, lzma.LZMAError, ValueError,
                IndexError, struct.error) as error:
            if isinstance(error, MeshFileError):
                raise
            raise MeshFileError(f"cannot read it as VTK XML unstructured grid: "
                                f"{type(error).__name__}: {error}", file=str(path)) from None
    return read_meshio(path)


def read_meshio(path: Path) -> Mesh:
    """Read any VTU file through meshio (one dense array per set)."""
    import meshio

    data = read_with_meshio(meshio.vtu.read, path, "VTK XML unstructured grid")
    name = data.field_data.get(NAME_ARRAY)
    try:
        name = bytes(np.asarray(name, dtype=np.uint8)).decode() if name is not None else None
    except UnicodeDecodeError:
        name = None
    return read_vtk_like(data, path, name or path.stem)
