"""Gmsh MSH 4.1 (``.msh``), written here, partitions included; read through meshio.

The writer writes the sections ``$MeshFormat``, ``$PhysicalNames``,
``$Entities`` (every entity with all its physical groups and its bounding box),
``$Nodes`` and ``$Elements`` (one element block per entity), binary (native
``size_t``, as meshio and Gmsh write it) or ASCII, and for a partitioned mesh
``$PartitionedEntities`` and optionally ``$GhostElements``. The layout of
physical groups and entities is :func:`stitchmesh.formats.gmsh.model`'s.

Reading: meshio reads no ``$PartitionedEntities``; :func:`read` copies such a
file with its partitioned entities as plain entities and reads the copy.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from itertools import pairwise
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import MeshFileError
from ..files import atomic_output
from ..mesh import Mesh
from .common import check_set_names, quiet_meshio, refuse_options, text_lines
from .gmsh import Block, Entities, Model, model, read_plain

if TYPE_CHECKING:
    import scipy.sparse as sp

SIZE_T = np.dtype("P")
"""The integer type of the sizes in binary Gmsh 4.1 files (the native ``size_t``)."""

GMSH_TYPES = {"vertex": 15, "line": 1, "quad": 3, "hexahedron": 5, "line3": 8, "quad9": 10,
              "hexahedron27": 12, "quad8": 16, "hexahedron20": 17}
"""Gmsh's element type number of each cell type."""

GMSH_ORDER = {
    "hexahedron20": [0, 1, 2, 3, 4, 5, 6, 7, 8, 11, 16, 9, 17, 10, 18, 19, 12, 15, 13, 14],
    "hexahedron27": [0, 1, 2, 3, 4, 5, 6, 7, 8, 11, 16, 9, 17, 10, 18, 19, 12, 15, 13, 14,
                     24, 22, 20, 21, 23, 25, 26],
}
"""Gmsh's node order as columns of stitchmesh's (VTK's), where they differ."""


def entity_tail(dim: int, low, high, physicals, binary: bool) -> bytes | str:
    """The end of one entity's record in ``$Entities`` or ``$PartitionedEntities``: its
    box, its physical tags and (above dimension 0) an empty list of bounding entities.

    Parameters
    ----------
    dim : int
        The entity's dimension; a point (0) has one corner, ``low``.
    low, high : (3,) array_like of float
        The corners of its bounding box.
    physicals : sequence of int
        Its physical tags.
    binary : bool
        Bytes in the native sizes, or the ASCII words joined by spaces.

    Returns
    -------
    bytes or str
    """
    box = low if dim == 0 else np.concatenate([low, high])
    if binary:
        parts = [np.asarray(box, dtype=np.float64).tobytes(),
                 np.array([len(physicals)], dtype=SIZE_T).tobytes(),
                 np.array(physicals, dtype=np.int32).tobytes()]
        if dim > 0:
            parts.append(np.array([0], dtype=SIZE_T).tobytes())
        return b"".join(parts)
    words = [*(f"{x:.16e}" for x in box), str(len(physicals)), *(str(p) for p in physicals)]
    return " ".join(words + (["0"] if dim > 0 else []))


def _unit(*sizes) -> np.dtype:
    """The widest unsigned type of 4, 2 or 1 bytes whose size divides all `sizes` (byte
    counts and arrays of byte offsets)."""
    return next(np.dtype(f"u{size}") for size in (4, 2, 1)
                if not any((np.asarray(s) % size).any() for s in sizes))


def _put(buffer: np.ndarray, offsets: np.ndarray, values: np.ndarray) -> None:
    """Write the bytes of row k of `values` into the uint8 `buffer` at ``offsets[k]``
    (in units of 4 bytes where rows, offsets and buffer allow: a quarter the indices)."""
    if not len(offsets):
        return
    raw = np.ascontiguousarray(values).view(np.uint8).reshape(len(offsets), -1)
    unit = _unit(raw.shape[1], len(buffer), offsets)
    raw = raw.view(unit)
    at = offsets[:, None] // unit.itemsize + np.arange(raw.shape[1])
    buffer.view(unit)[at.ravel()] = raw.ravel()


def entities_section(entities: Entities, binary: bool = True) -> bytes:
    """A ``$Entities`` section of `entities`, in (dim, tag) order."""
    order = np.lexsort((entities.tags, entities.dims))
    dims, tags = entities.dims[order], entities.tags[order]
    counts = np.bincount(dims, minlength=4)
    held = np.diff(entities.pointer)[order]
    first = np.repeat(entities.pointer[:-1][order] - (np.cumsum(held) - held), held)
    physicals = entities.physicals[np.arange(held.sum()) + first]
    if not binary:
        lines = ["$Entities", " ".join(str(int(c)) for c in counts)]
        bounds = np.concatenate([[0], np.cumsum(held)]).tolist()
        listed = physicals.tolist()
        for k, (dim, tag) in enumerate(zip(dims.tolist(), tags.tolist(), strict=True)):
            lines.append(f"{tag} " + entity_tail(dim, entities.lows[order[k]],
                                                 entities.highs[order[k]],
                                                 listed[bounds[k]:bounds[k + 1]], False))
        lines.append("$EndEntities\n")
        return "\n".join(lines).encode()
    # a record: int32 tag, 3 (a point) or 6 float64, size_t count, int32 tags,
    # size_t 0 (no bounding entities) above dimension 0
    box = np.where(dims == 0, 24, 48)
    size_t = SIZE_T.itemsize
    lengths = 4 + box + size_t + 4 * held + np.where(dims == 0, 0, size_t)
    offsets = np.cumsum(lengths) - lengths
    buffer = np.zeros(int(lengths.sum()), dtype=np.uint8)
    _put(buffer, offsets, tags.astype(np.int32)[:, None])
    point = dims == 0
    _put(buffer, offsets[point] + 4, entities.lows[order[point]])
    _put(buffer, offsets[~point] + 4, np.hstack([entities.lows[order[~point]],
                                                 entities.highs[order[~point]]]))
    _put(buffer, offsets + 4 + box, held.astype(SIZE_T)[:, None])
    if held.sum():
        record = np.repeat(np.arange(len(held)), held)
        place = np.arange(held.sum()) - np.repeat(np.cumsum(held) - held, held)
        _put(buffer, (offsets + 4 + box + size_t)[record] + 4 * place,
             physicals.astype(np.int32)[:, None])
    return b"".join([b"$Entities\n", counts.astype(SIZE_T).tobytes(), buffer.tobytes(),
                     b"\n$EndEntities\n"])


_BLOCK_HEAD = np.dtype([("dim", np.int32), ("tag", np.int32), ("kind", np.int32),
                        ("count", SIZE_T)])  # packed: a block's header in binary files

CHUNK_BYTES = 1 << 22
"""Bytes of small blocks framed in one vectorised step (bounds the memory it takes)."""


def _block_heads(dims, tags, kinds, counts) -> np.ndarray:
    """(blocks, 20) uint8: the binary header of each block."""
    heads = np.empty(len(counts), dtype=_BLOCK_HEAD)
    heads["dim"], heads["tag"], heads["kind"], heads["count"] = dims, tags, kinds, counts
    return heads.view(np.uint8).reshape(len(counts), _BLOCK_HEAD.itemsize)


def _runs_of(values: np.ndarray) -> np.ndarray:
    """(r + 1,) bounds of the runs of equal values of the (count,) or (count, k) array."""
    change = (values[1:] != values[:-1])
    if change.ndim > 1:
        change = change.any(axis=1)
    return np.concatenate([[0], np.flatnonzero(change) + 1, [len(values)]])


def _chunks(bounds: np.ndarray):
    """(first, stop) ranges of the blocks whose data runs from ``bounds[j]`` to
    ``bounds[j + 1]``: about :data:`CHUNK_BYTES` bytes each, or one larger block."""
    j, count = 0, len(bounds) - 1
    while j < count:
        stop = max(j + 1, int(np.searchsorted(bounds, bounds[j] + CHUNK_BYTES, "right")) - 1)
        yield j, stop
        j = stop


def _framed(heads: np.ndarray, data: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """The uint8 `data` with row j of the (blocks, w) uint8 `heads` inserted before
    byte ``starts[j]`` (increasing): the binary blocks of one chunk, framed in one step
    (in units of 4 bytes where the sizes allow)."""
    unit = _unit(heads.shape[1], len(data), starts)
    heads, data, starts = heads.view(unit), data.view(unit), starts // unit.itemsize
    width = heads.shape[1]
    out = np.empty(len(data) + heads.size, dtype=unit)
    head = np.zeros(len(out), dtype=bool)
    where = ((starts + width * np.arange(len(starts)))[:, None] + np.arange(width)).ravel()
    head[where] = True
    out[where] = heads.ravel()
    out[~head] = data
    return out.view(np.uint8)


def _node_data(numbers: np.ndarray, points: np.ndarray, bounds: np.ndarray) -> np.ndarray:
    """The uint8 data of the node blocks ``bounds[j]`` to ``bounds[j + 1]`` - 1: each
    block its node numbers (`numbers`, SIZE_T) then their (n, 3) float64 `points`."""
    unit = np.dtype(f"u{SIZE_T.itemsize}")  # coordinates are whole units
    per_point = 24 // unit.itemsize
    a, b = int(bounds[0]), int(bounds[-1])
    counts = np.diff(bounds)
    block = np.repeat(np.arange(len(counts)), counts)
    start = bounds[:-1][block] - a
    local = np.arange(b - a) - start
    base = (1 + per_point) * start
    out = np.empty((b - a) * (1 + per_point), dtype=unit)
    out[base + local] = numbers[a:b]
    out[(base + counts[block] + per_point * local)[:, None] + np.arange(per_point)] = \
        points[a:b].view(unit)
    return out.view(np.uint8)


def write_model(out: Model, stream, binary: bool = True, float_fmt: str = ".16e") -> None:
    """Write `out` as a Gmsh 4.1 file to the binary `stream` (no ``$Entities``: the
    caller writes it between :func:`head` and this).

    A node block per entity of ``out.dim_tags``, an element block per run of equal
    entity tags of each block; the cost is that of the nodes, cells and blocks.
    """
    n = len(out.points)
    order = np.lexsort((out.dim_tags[:, 1], out.dim_tags[:, 0]))
    listed = out.dim_tags[order]
    bounds = _runs_of(listed)
    heads, counts = listed[bounds[:-1]], np.diff(bounds)
    stream.write(b"$Nodes\n")
    if binary:
        stream.write(np.array([len(counts), n, 1, n], dtype=SIZE_T).tobytes())
        numbers = (order + 1).astype(SIZE_T)
        points = np.ascontiguousarray(out.points[order], dtype=np.float64)
        node_heads = _block_heads(heads[:, 0], heads[:, 1], 0, counts)
        offsets = (SIZE_T.itemsize + 24) * bounds
        for first, stop in _chunks(offsets):
            if stop == first + 1:  # a large block as it stands
                a, b = bounds[first], bounds[stop]
                stream.writelines((node_heads[first].data, numbers[a:b].data,
                                   memoryview(points[a:b]).cast("B")))
                continue
            stream.write(_framed(node_heads[first:stop],
                                 _node_data(numbers, points, bounds[first:stop + 1]),
                                 offsets[first:stop] - offsets[first]).data)
        stream.write(b"\n$EndNodes\n")
    else:
        stream.write(f"{len(counts)} {n} 1 {n}\n".encode())
        numbers = [f"{v}\n" for v in (order + 1).tolist()]
        where = text_lines(out.points[order], "%" + float_fmt)
        for (dim, tag), a, b in zip(heads.tolist(), bounds[:-1].tolist(), bounds[1:].tolist(),
                                    strict=True):
            stream.write((f"{dim} {tag} 0 {b - a}\n" + "".join(numbers[a:b])
                          + "".join(where[a:b])).encode())
        stream.write(b"$EndNodes\n")
    pieces = []  # (block, run bounds, entity of each run)
    for block in out.blocks:
        cells = np.asarray(block.cells)
        entity = np.broadcast_to(np.asarray(block.entity), (len(cells),))
        edges = _runs_of(entity) if len(cells) else np.array([0, 0])
        pieces.append((block, cells, edges, entity[edges[:-1]] if len(cells) else
                       np.zeros(1, dtype=np.int64)))
    total = sum(len(cells) for _, cells, _, _ in pieces)
    stream.write(b"$Elements\n")
    runs = sum(len(tags) for *_, tags in pieces)
    if binary:
        stream.write(np.array([runs, total, 1, total], dtype=SIZE_T).tobytes())
    else:
        stream.write(f"{runs} {total} 1 {total}\n".encode())
    first = 1
    for block, cells, edges, tags in pieces:
        if block.cell_type in GMSH_ORDER:
            cells = cells[:, GMSH_ORDER[block.cell_type]]
        count = len(cells)
        rows = np.empty((count, cells.shape[1] + 1), dtype=SIZE_T)
        rows[:, 0] = np.arange(first, first + count)
        rows[:, 1:] = cells + 1
        kind, sizes = GMSH_TYPES[block.cell_type], np.diff(edges)
        if binary:
            data = rows.reshape(-1).view(np.uint8)
            block_heads = _block_heads(block.dim, tags, kind, sizes)
            offsets = rows.shape[1] * SIZE_T.itemsize * edges
            for a, b in _chunks(offsets):
                part = data[offsets[a]:offsets[b]]
                stream.writelines((block_heads[a].data, part.data) if b == a + 1 else
                                  (_framed(block_heads[a:b], part,
                                           offsets[a:b] - offsets[a]).data,))
        else:
            lines = text_lines(rows, "%d")
            for tag, a, b in zip(tags.tolist(), edges[:-1].tolist(), edges[1:].tolist(),
                                 strict=True):
                stream.write((f"{block.dim} {tag} {kind} {b - a}\n"
                              + "".join(lines[a:b])).encode())
        first += count
    stream.write(b"\n$EndElements\n" if binary else b"$EndElements\n")


def head(out: Model, binary: bool) -> bytes:
    """``$MeshFormat`` and ``$PhysicalNames``."""
    parts = [b"$MeshFormat\n", f"4.1 {int(binary)} {SIZE_T.itemsize}\n".encode()]
    if binary:
        parts.append(np.array([1], dtype=np.int32).tobytes() + b"\n")
    parts.append(b"$EndMeshFormat\n")
    names = sorted((dim, tag, name) for name, (tag, dim) in out.physical_names.items())
    if names:
        parts += [b"$PhysicalNames\n", f"{len(names)}\n".encode(),
                  *(f'{dim} {tag} "{name}"\n'.encode() for dim, tag, name in names),
                  b"$EndPhysicalNames\n"]
    return b"".join(parts)


def write_file(out: Model, path: Path, sections: bytes, binary: bool = True,
               tail: bytes = b"", float_fmt: str = ".16e") -> None:
    """Write `out` with `sections` (``$Entities`` and maybe ``$PartitionedEntities``)
    and `tail` (e.g. ``$GhostElements``) at the end, atomically."""
    with atomic_output(path) as output:
        with open(output.temp, "wb") as stream:
            stream.write(head(out, binary))
            stream.write(sections)
            write_model(out, stream, binary, float_fmt)
            stream.write(tail)


def write(mesh: Mesh, path: Path, binary: bool = True, float_fmt: str = ".16e",
          **options) -> None:
    """Write `mesh` as Gmsh 4.1, atomically (see :func:`stitchmesh.formats.gmsh.model`)."""
    refuse_options(options, "Gmsh files (they take binary and float_fmt)")
    check_set_names(mesh)
    out = model(mesh, path, "gmsh")
    binary = bool(binary)
    write_file(out, path, entities_section(out.entities, binary), binary, float_fmt=float_fmt)


# -- partitions ---------------------------------------------------------------------
def _entity_blocks(blocks: list[Block]) -> list[Block]:
    """`blocks` with the main block split into one block per entity."""
    out = []
    for block in blocks:
        entity = np.asarray(block.entity)
        if entity.ndim == 0:
            out.append(block)
            continue
        physical = np.broadcast_to(block.physical, entity.shape)
        out += [Block(block.dim, int(entity[a]), block.cell_type, block.cells[a:b],
                      int(physical[a])) for a, b in pairwise(_runs_of(entity).tolist())]
    return out


def _element_parts(blocks: list[Block], mesh: Mesh, parts: np.ndarray,
                   node_parts: sp.csr_matrix):
    """The part of each element of each block, and whether the block holds main cells.

    The main cells (the first blocks, in the mesh's order) keep their own part;
    a lower element (a facet, a vertex) goes to the lowest part whose cells
    hold all its nodes.
    """
    import scipy.sparse as sp  # partitions only: plain writes need no scipy

    incidence = node_parts.astype(np.int32)
    found, start = [], 0
    for block in blocks:
        data = np.asarray(block.cells)
        if start < mesh.m:
            found.append((parts[start:start + len(data)], True))
            start += len(data)
            continue
        rows = np.repeat(np.arange(len(data)), data.shape[1])
        elements = sp.csr_matrix((np.ones(data.size, dtype=np.int32), (rows, data.ravel())),
                                 shape=(len(data), mesh.n))
        counts = (elements @ incidence).toarray()
        found.append((np.argmax(counts == data.shape[1], axis=1), False))
    return found


def _ghost_section(ghosts: sp.csr_matrix, parts: np.ndarray, binary: bool) -> bytes:
    """The ``$GhostElements`` section: each main cell that is a ghost somewhere, with its
    partition and the partitions it is a ghost of (element tags are cell number + 1)."""
    counts = np.diff(ghosts.indptr)
    cells = np.flatnonzero(counts)
    if binary:
        chunks = [b"$GhostElements\n", np.array([len(cells)], dtype=SIZE_T).tobytes()]
        for c in cells:
            others = ghosts.indices[ghosts.indptr[c]:ghosts.indptr[c + 1]] + 1
            chunks += [np.array([c + 1], dtype=SIZE_T).tobytes(),
                       np.array([parts[c] + 1], dtype=np.int32).tobytes(),
                       np.array([len(others)], dtype=SIZE_T).tobytes(),
                       others.astype(np.int32).tobytes()]
        chunks.append(b"\n$EndGhostElements\n")
        return b"".join(chunks)
    lines = ["$GhostElements", str(len(cells))]
    for c in cells:
        others = ghosts.indices[ghosts.indptr[c]:ghosts.indptr[c + 1]] + 1
        lines.append(" ".join(str(int(v)) for v in (c + 1, parts[c] + 1, len(others), *others)))
    lines.append("$EndGhostElements\n")
    return "\n".join(lines).encode()


def _partitioned_section(split, k: int, binary: bool, ghost_tags) -> bytes:
    """The ``$PartitionedEntities`` section: `k` partitions, the ghost entities (tag
    ``ghost_tags[p]`` for partition p + 1), and every (dim, tag, parent tag, part, low,
    high, physical tags) of `split`."""
    ghost = np.column_stack([np.asarray(ghost_tags, dtype=np.int32),
                             np.arange(1, len(ghost_tags) + 1, dtype=np.int32)])
    split = sorted(split, key=lambda e: (e[0], e[1]))
    counts = np.bincount([e[0] for e in split], minlength=4)
    if binary:
        chunks = [b"$PartitionedEntities\n", np.array([k, len(ghost)], dtype=SIZE_T).tobytes(),
                  ghost.tobytes(), counts.astype(SIZE_T).tobytes()]
        for dim, tag, parent_tag, part, low, high, physicals in split:
            chunks += [np.array([tag, dim, parent_tag], dtype=np.int32).tobytes(),
                       np.array([1], dtype=SIZE_T).tobytes(),
                       np.array([part + 1], dtype=np.int32).tobytes(),
                       entity_tail(dim, low, high, physicals, binary)]
        chunks.append(b"\n$EndPartitionedEntities\n")
        return b"".join(chunks)
    lines = ["$PartitionedEntities", str(k), str(len(ghost)),
             *(f"{tag} {part}" for tag, part in ghost), " ".join(str(int(c)) for c in counts)]
    for dim, tag, parent_tag, part, low, high, physicals in split:
        lines.append(f"{tag} {dim} {parent_tag} 1 {part + 1} "
                     + entity_tail(dim, low, high, physicals, binary))
    lines.append("$EndPartitionedEntities\n")
    return "\n".join(lines).encode()


def write_partitioned(mesh: Mesh, path: Path, parts: np.ndarray, k: int, owner: np.ndarray,
                      interior_offsets: np.ndarray, node_parts: sp.csr_matrix, *,
                      binary: bool = True, ghosts: sp.csr_matrix | None = None) -> None:
    """Gmsh 4.1 with partitioned entities: each entity of :func:`.gmsh.model` split by part.

    Parameters
    ----------
    mesh : Mesh
        In the substructuring numbering: the interior nodes of part p are
        ``interior_offsets[p] .. interior_offsets[p + 1] - 1``, the interface
        nodes come last.
    parts : (m,) int ndarray
        The part ``0 .. k - 1`` of each cell.
    owner : (n,) int ndarray
        The owning part of each node.
    node_parts : (n, k) bool CSR
        Which parts hold each node.
    ghosts : (m, k) bool CSR, optional
        The partitions each cell is a ghost of, written as ``$GhostElements``.

    Interior nodes lie on their part's first entity of main cells; the
    interface nodes of each owner on an entity of the owner's partition that
    holds nodes only (as the partition boundaries of Gmsh's own files do), of
    the main dimension and tagged after the others: so the node blocks, in
    (dim, tag) order, list the nodes in increasing number, which keeps the
    numbering for readers that number nodes in file order (meshio).
    """
    check_set_names(mesh)
    out = model(mesh, path, "gmsh")
    records = out.entities.records()
    last_tag = {}
    for dim, tag, *_ in records:
        last_tag[dim] = max(last_tag.get(dim, 0), tag)
    physical_of = {(e[0], e[1]): e[4] for e in records}
    entity_blocks = _entity_blocks(out.blocks)
    blocks = []
    split = []  # (dim, tag, parent tag, part, low, high, physicals) of each new entity
    first = {}  # part -> the split row of its first entity of main cells
    for block, (element_part, main) in zip(entity_blocks, _element_parts(
            entity_blocks, mesh, parts, node_parts), strict=True):
        order = np.argsort(element_part, kind="stable")
        data, element_part = np.asarray(block.cells)[order], element_part[order]
        for piece in np.split(np.arange(len(data)), np.flatnonzero(np.diff(element_part)) + 1):
            dim, part = block.dim, int(element_part[piece[0]])
            last_tag[dim] += 1
            where = out.points[data[piece].ravel()]
            split.append((dim, last_tag[dim], block.entity, part, where.min(0), where.max(0),
                          physical_of[(dim, block.entity)]))
            blocks.append(Block(dim, last_tag[dim], block.cell_type, data[piece],
                                block.physical))
            if main:
                first.setdefault(part, split[-1])
    top = split[0][0]
    dim_tags = np.empty((mesh.n, 2), dtype=np.int64)
    dim_tags[:, 0] = top
    for p in range(k):
        dim_tags[interior_offsets[p]:interior_offsets[p + 1], 1] = first[p][1]
    interface = np.arange(interior_offsets[-1], mesh.n)
    owners = owner[interface]
    for p in np.unique(owners):
        last_tag[top] += 1
        nodes = interface[owners == p]
        where = out.points[nodes]
        split.append((top, last_tag[top], first[p][2], int(p), where.min(0), where.max(0), []))
        dim_tags[nodes, 1] = last_tag[top]
    partitioned = Model(out.points, out.physical_names, blocks, out.entities, dim_tags)
    ghost_tags = (last_tag[top] + 1 + np.arange(k)) if ghosts is not None else np.empty(0, int)
    sections = (entities_section(out.entities, binary)
                + _partitioned_section(split, k, binary, ghost_tags))
    write_file(partitioned, path, sections, binary,
               tail=_ghost_section(ghosts, parts, binary) if ghosts is not None else b"")


_BEGIN, _END = b"\n$PartitionedEntities\n", b"\n$EndPartitionedEntities\n"
_HEAD_LIMIT = 1 << 26


def _msh_head(path: Path) -> bytes:
    """The bytes of a Gmsh file up to its ``$Nodes`` section (at most about 64 MB)."""
    found = b""
    with open(path, "rb") as stream:
        while b"\n$Nodes" not in found and len(found) < _HEAD_LIMIT:
            chunk = stream.read(1 << 20)
            if not chunk:
                break
            found += chunk
    return found


def is_partitioned(path) -> bool:
    """Whether the Gmsh 4.1 file at `path` has a ``$PartitionedEntities`` section."""
    return _BEGIN in _msh_head(Path(os.fspath(path)))


def _partitioned_entities(body: bytes, binary: bool, size_t: np.dtype, path: Path):
    """``(entities, partition of each (dim, tag))`` of a ``$PartitionedEntities`` body."""
    if binary:
        offset = 0

        def take(dtype, count=1):
            nonlocal offset
            values = np.frombuffer(body, dtype=dtype, count=count, offset=offset)
            offset += values.nbytes
            return values
    else:
        words = body.split()
        position = 0

        def take(dtype, count=1):
            nonlocal position
            values = np.array(words[position:position + count], dtype=np.float64
                              if np.dtype(dtype).kind == "f" else np.int64)
            position += count
            return values
    try:
        take(size_t)  # the number of partitions
        take(np.int32, 2 * int(take(size_t)[0]))  # ghost entities: (tag, partition) pairs
        counts = take(size_t, 4)
        entities, owner = [], {}
        for dim in range(4):
            for _ in range(int(counts[dim])):
                tag = int(take(np.int32)[0])
                take(np.int32, 2)  # the parent's dim and tag
                partitions = take(np.int32, int(take(size_t)[0]))
                box = take(np.float64, 3 if dim == 0 else 6)
                physicals = take(np.int32, int(take(size_t)[0])).tolist()
                if dim > 0:
                    take(np.int32, int(take(size_t)[0]))  # bounding entities
                entities.append((dim, tag, box[:3], box[3:] if dim else box[:3], physicals))
                owner[(dim, tag)] = int(partitions[0]) - 1 if len(partitions) == 1 else -1
    except (ValueError, IndexError) as error:
        raise MeshFileError(f"cannot read its $PartitionedEntities section ({error})",
                            file=str(path)) from None
    return entities, owner


def read_partitioned(path) -> tuple[Mesh, np.ndarray | None]:
    """Read a Gmsh 4.1 file with partitioned entities (written here or by Gmsh).

    meshio reads no ``$PartitionedEntities`` section: the file is copied to a
    temporary folder with its partitioned entities as plain entities, and the
    copy read as a plain Gmsh file.

    Returns
    -------
    mesh : Mesh
        As :func:`stitchmesh.io.read` reads it.
    parts : (m,) intp ndarray or None
        The partition ``0 .. k - 1`` of each cell; None for a file without
        partitions.
    """
    import meshio

    path = Path(os.fspath(path))
    found = _msh_head(path)
    start, stop = found.find(_BEGIN), found.find(_END)
    if start < 0:
        return read_plain(path), None
    words = found.split(b"$MeshFormat", 1)[-1].split(None, 3)
    binary, size = (words[1] == b"1", int(words[2])) if len(words) > 2 else (False, 8)
    if stop < start:
        raise MeshFileError("its $PartitionedEntities section does not end", file=str(path))
    size_t = np.dtype(f"u{size}")
    entities, owner = _partitioned_entities(found[start + len(_BEGIN):stop], binary, size_t,
                                            path)
    begin = found.find(b"\n$Entities\n")
    with tempfile.TemporaryDirectory() as folder:
        copy = Path(folder) / path.name
        with open(path, "rb") as source, open(copy, "wb") as target:
            keep = found[:begin + 1] if begin >= 0 else found[:start + 1]
            target.write(keep + entities_section(Entities.from_records(entities), binary))
            target.write(found[stop + len(_END):])
            source.seek(len(found))
            shutil.copyfileobj(source, target)
        try:
            mesh = read_plain(copy)
            with quiet_meshio():
                data = meshio.gmsh.read(str(copy))
        except MeshFileError as error:
            raise MeshFileError(error.detail.replace(str(copy), str(path)),
                                file=str(path)) from None
    top = max(block.dim for block in data.cells)
    parts = np.concatenate([np.full(len(block), owner.get((block.dim, int(tags[0])), -1))
                            for block, tags in zip(data.cells, data.cell_data["gmsh:geometrical"],
                                                   strict=True) if block.dim == top])
    return mesh, parts.astype(np.intp)


def read(path: Path) -> Mesh:
    """Read a Gmsh file of any version (partitioned 4.1 files included)."""
    return read_partitioned(path)[0]
