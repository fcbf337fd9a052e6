"""What Gmsh 4.1 and 2.2 files share: the model of physical groups and entities, and reading.

:func:`model` lays a mesh out as Gmsh sees it. Physical groups in this order:
the cell sets (dimension d), the facet sets (d - 1, with boundary elements),
the node sets (0, with vertex elements), and last the reserved group
``stitchmesh:dim=D[:name=NAME]`` that records the space dimension (and the
mesh name), so that readers that keep one group per element (meshio's
``gmsh:physical``, scikit-fem) see the model's own sets first.

The main cells are split into maximal runs of consecutive cells in the same
cell sets, one entity per run, found from the sets' own index arrays: the cost
is that of the sets' members, never cells × sets. Reading goes through meshio
(:func:`read_plain`); partitioned files are read by :mod:`.gmsh41`.
"""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..arrays import cell_boxes, column_bounds, concatenated_ranges, sorted_unique
from ..cells import CELL_TYPES, FACET_TYPES, facet_nodes
from ..errors import FormatWarning, MeshFileError, ParameterError
from ..mesh import Mesh
from .common import MAX_LISTED, RESERVED, padded, read_with_meshio
from .meshio_mesh import Blocks, assemble

DOMAIN_RE = re.compile(r"stitchmesh:dim=([123])(?::name=(.*))?", re.DOTALL)
_BAD_NAME = re.compile(r'["\\\r\n]')


@dataclass
class Block:
    """One element block: `cells` of `cell_type` on entity (`dim`, `entity`), with the
    physical tag of each element (a scalar for all). The main cells are one block whose
    `entity` is an (m,) array: a file block per run of equal entity tags."""

    dim: int
    entity: np.ndarray | int
    cell_type: str
    cells: np.ndarray
    physical: np.ndarray | int


@dataclass(frozen=True)
class Entities:
    """Gmsh entities as arrays: entity k is (``dims[k]``, ``tags[k]``) with the bounding
    box ``lows[k]``, ``highs[k]`` (3,) and the physical tags
    ``physicals[pointer[k]:pointer[k + 1]]``."""

    dims: np.ndarray
    tags: np.ndarray
    lows: np.ndarray
    highs: np.ndarray
    pointer: np.ndarray
    physicals: np.ndarray

    @classmethod
    def from_records(cls, records) -> Entities:
        """The table of (dim, tag, low, high, physicals) records."""
        records = list(records)
        counts = [len(r[4]) for r in records]
        return cls(np.array([r[0] for r in records], dtype=np.int64),
                   np.array([r[1] for r in records], dtype=np.int64),
                   np.array([r[2] for r in records], dtype=np.float64).reshape(-1, 3),
                   np.array([r[3] for r in records], dtype=np.float64).reshape(-1, 3),
                   np.concatenate([[0], np.cumsum(counts, dtype=np.int64)]),
                   np.array([t for r in records for t in r[4]], dtype=np.int64))

    @classmethod
    def concatenate(cls, tables) -> Entities:
        """One table of `tables` in order."""
        pointers = [t.pointer[1:] + offset for t, offset in
                    zip(tables, np.cumsum([0] + [len(t.physicals) for t in tables[:-1]]),
                        strict=True)]
        return cls(*(np.concatenate([getattr(t, name) for t in tables])
                     for name in ("dims", "tags", "lows", "highs")),
                   np.concatenate([[0], *pointers]).astype(np.int64),
                   np.concatenate([t.physicals for t in tables]))

    def __len__(self) -> int:
        return len(self.tags)

    def records(self):
        """The (dim, tag, low, high, physicals) records, physicals a list of int."""
        bounds = self.pointer.tolist()
        physicals = self.physicals.tolist()
        return [(dim, tag, low, high, physicals[bounds[k]:bounds[k + 1]])
                for k, (dim, tag, low, high) in enumerate(zip(
                    self.dims.tolist(), self.tags.tolist(), self.lows, self.highs,
                    strict=True))]


@dataclass
class Model:
    """A mesh as Gmsh files hold it.

    Attributes
    ----------
    points : (n, 3) float ndarray
    physical_names : dict of str to (tag, dim)
    blocks : list of Block
        The main cells first, in the mesh's order.
    entities : Entities
        Every entity with its bounding box and its physical tags (Gmsh 4.1 only).
    dim_tags : (n, 2) int ndarray or None
        The entity each node is listed on (Gmsh 4.1 only).
    """

    points: np.ndarray
    physical_names: dict[str, tuple[int, int]] = field(default_factory=dict)
    blocks: list[Block] = field(default_factory=list)
    entities: Entities | None = None
    dim_tags: np.ndarray | None = None


def check_names(mesh: Mesh) -> None:
    """Refuse set names Gmsh cannot spell, and a node set and a cell set of one name."""
    for what, sets in (("node_sets", mesh.node_sets), ("cell_sets", mesh.cell_sets)):
        for set_name in sets:
            if set_name.startswith(RESERVED) or _BAD_NAME.search(set_name):
                raise ParameterError(
                    f"{what}[{set_name!r}]: Gmsh physical names may not start with "
                    f"{RESERVED!r} or contain '\"', '\\\\' or line breaks; rename it with "
                    "Mesh.with_sets"
                )
    shared = sorted(set(mesh.node_sets) & set(mesh.cell_sets))
    if shared:
        raise ParameterError(
            f"node_sets and cell_sets: {shared} name both a node set and a cell set, but a "
            "Gmsh physical name can only be used once; rename one of them with Mesh.with_sets"
        )


def domain_name(mesh: Mesh) -> str:
    """The reserved group of every main cell: the space dimension and the mesh name."""
    name = f"{RESERVED}dim={mesh.dim}"
    if mesh.name and not _BAD_NAME.search(mesh.name):
        name += f":name={mesh.name}"
    return name


def runs(mesh: Mesh, tags) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Maximal runs of consecutive cells in the same cell sets.

    Parameters
    ----------
    mesh : Mesh
    tags : (len(mesh.cell_sets),) int array_like
        The tag of each cell set, in the order of the sets.

    Returns
    -------
    edges : (r + 1,) intp ndarray
        Run k holds the cells ``edges[k]`` to ``edges[k + 1] - 1``.
    pointer : (r + 1,) intp ndarray
    values : intp ndarray
        The tags of run k are ``values[pointer[k]:pointer[k + 1]]``, in the
        order of the sets.

    Found from the sets' members (sorted and unique in a Mesh): a run starts
    where some set's membership changes, i.e. at the start or just after the
    end of a run of its members. The cost is that of the members, never
    cells x sets.
    """
    tags = np.asarray(tags, dtype=np.intp)
    sets = list(mesh.cell_sets.values())
    lengths = np.array([len(s) for s in sets], dtype=np.intp)
    members = np.concatenate([np.empty(0, dtype=np.intp), *sets])
    owner = np.repeat(np.arange(len(sets)), lengths)
    going_on = (owner[1:] == owner[:-1]) & (members[1:] == members[:-1] + 1)
    firsts = members[np.r_[True, ~going_on]] if members.size else members
    last = np.r_[~going_on, True] if members.size else np.zeros(0, dtype=bool)
    stops, set_of = members[last] + 1, owner[last]
    # the run edges: the distinct starts and stops, each start's and stop's place among them
    keys = np.concatenate([[0, mesh.m], firsts, stops]).astype(np.intp)
    order = np.argsort(keys, kind="stable")
    new = np.r_[True, keys[order[1:]] != keys[order[:-1]]]
    edges = keys[order[new]]
    place = np.empty(len(keys), dtype=np.intp)
    place[order] = np.cumsum(new) - 1
    lo = place[2:2 + len(firsts)]
    count = place[2 + len(firsts):] - lo
    run_of = concatenated_ranges(lo, count)
    order = np.argsort(run_of, kind="stable")
    values = np.repeat(tags[set_of], count)[order]
    pointer = np.searchsorted(run_of[order], np.arange(len(edges))).astype(np.intp)
    return edges, pointer, values


def model(mesh: Mesh, path: Path, version: str) -> Model:
    """The physical groups, entities and element blocks of `mesh` for Gmsh ``"gmsh"`` (4.1)
    or ``"gmsh22"``."""
    check_names(mesh)
    dim = CELL_TYPES[mesh.cell_type].dim
    out = Model(padded(mesh.points, 3))

    def group(set_name, group_dim):
        out.physical_names[set_name] = (len(out.physical_names) + 1, group_dim)
        return len(out.physical_names)

    cell_tags = [group(set_name, dim) for set_name in mesh.cell_sets]
    facet_type = FACET_TYPES.get(mesh.cell_type)
    facet_sets = {k: v for k, v in mesh.facet_sets.items() if facet_type is not None}
    facet_tags = {set_name: group(set_name, dim - 1) for set_name in facet_sets}
    # a node set named like a facet set is read back as the nodes of its facets
    node_sets = {k: v for k, v in mesh.node_sets.items() if k not in facet_sets}
    differ = [k for k in mesh.node_sets if k in facet_sets and not np.array_equal(
        mesh.node_sets[k], sorted_unique(facet_nodes(mesh.cells, mesh.cell_type, facet_sets[k])))]
    if differ:
        warnings.warn(f"{str(path)!r}: node sets {differ} are not the nodes of the facet sets of "
                      "the same names; a Gmsh physical name is used once, so they are written "
                      "as the facet sets (and read back as their nodes)", FormatWarning,
                      stacklevel=4)
    node_tags = {set_name: group(set_name, 0) for set_name in node_sets}
    edges, pointer, values = runs(mesh, cell_tags)
    count = np.diff(pointer)
    # 4.1: the reserved group holds the main cells in no cell set (meshio reads no file
    # with entities outside every group), or else one vertex of its own, so that readers
    # that make a subdomain of every group (scikit-fem) see no subdomain of every cell
    vertex_domain = version != "gmsh22" and bool(count.all())
    domain = group(domain_name(mesh), 0 if vertex_domain else dim)
    points = out.points
    sizes = np.diff(edges)
    first_tag = np.where(count > 0, values[np.minimum(pointer[:-1], len(values) - 1)]
                         if len(values) else 0, domain)
    entity_of = np.repeat(np.arange(1, len(sizes) + 1), sizes)
    out.blocks.append(Block(dim, entity_of, mesh.cell_type, mesh.cells,
                            np.repeat(first_tag, sizes)))
    if version == "gmsh22":
        # one physical tag per element: each cell once, in its first cell set (or the
        # domain group); elements in the same sets share an elementary entity
        check_unique_cells(mesh, path)
        later = np.ones(len(values), dtype=bool)
        later[pointer[:-1][count > 0]] = False
        if later.any():
            names = list(mesh.cell_sets)
            several = sorted(names[t - 1] for t in np.unique(values[later]).tolist())
            more = (f" and {len(several) - MAX_LISTED} more" if len(several) > MAX_LISTED
                    else "")
            warnings.warn(f"{str(path)!r}: Gmsh 2.2 keeps one physical group per element; "
                          f"cells that are also in the cell sets {several[:MAX_LISTED]}{more} "
                          "keep only their first set (use Gmsh 4.1, VTU or XDMF to keep "
                          "overlapping sets)", FormatWarning, stacklevel=4)
        entity = len(sizes)
    else:
        low, high = cell_boxes(points, mesh.cells)
        starts = edges[:-1]
        lows = np.minimum.reduceat(low, starts)
        highs = np.maximum.reduceat(high, starts)
        # a run in no cell set is in the domain group
        held = np.where(count > 0, count, 1)
        physicals = np.full(held.sum(), domain, dtype=np.int64)
        pointer_out = np.concatenate([[0], np.cumsum(held)])
        shift = np.repeat(pointer_out[:-1] - pointer[:-1], count)
        physicals[np.arange(len(values)) + shift] = values
        main = Entities(np.full(len(sizes), dim), np.arange(1, len(sizes) + 1), lows, highs,
                        pointer_out, physicals)
        entity = 0
    records = []
    for set_name, rows in facet_sets.items():
        if not len(rows):
            continue
        entity += 1
        nodes = facet_nodes(mesh.cells, mesh.cell_type, rows)
        out.blocks.append(Block(dim - 1, entity, facet_type, nodes, facet_tags[set_name]))
        records.append((dim - 1, entity, *column_bounds(points[nodes.ravel()]),
                        [facet_tags[set_name]]))
    entity = entity if version == "gmsh22" else 0
    for set_name, members in node_sets.items():
        if not members.size:
            continue
        entity += 1
        out.blocks.append(Block(0, entity, "vertex", members[:, None], node_tags[set_name]))
        records.append((0, entity, points[members[0]], points[members[0]],
                        [node_tags[set_name]]))
    if vertex_domain:
        entity += 1
        out.blocks.append(Block(0, entity, "vertex", np.zeros((1, 1), dtype=np.intp), domain))
        records.append((0, entity, points[0], points[0], [domain]))
    if version != "gmsh22":
        out.entities = Entities.concatenate([main, Entities.from_records(records)])
        out.dim_tags = node_entities(mesh.n, out.entities)
    return out


def node_entities(n: int, entities: Entities) -> np.ndarray:
    """(n, 2) int: the (dim, tag) of the entity each node is listed on in ``$Nodes``.

    Readers (meshio) number the nodes in block order, and meshio writes again
    (when a file it read is written) only the entities that hold nodes. So every
    entity gets nodes, as consecutive runs of node numbers in (dim, tag) order:
    one node on each entity but the last (a block of main cells), which takes
    the rest. The numbering survives, and so does a meshio read/write round trip.
    """
    pairs = np.column_stack([entities.dims, entities.tags])
    pairs = pairs[np.lexsort((entities.tags, entities.dims))]
    if len(pairs) > n:  # more entities than nodes: all nodes on the first block
        top = pairs[pairs[:, 0] == pairs[:, 0].max()]
        pairs = top[:1]
    counts = np.ones(len(pairs), dtype=np.intp)
    counts[-1] = n - (len(pairs) - 1)
    return np.repeat(pairs, counts, axis=0)


def check_unique_cells(mesh: Mesh, path: Path) -> None:
    """Gmsh 2.2 stores an element once per physical group: refuse identical cells."""
    _, first, inverse = np.unique(mesh.cells, axis=0, return_index=True, return_inverse=True)
    repeated = np.flatnonzero(first[inverse.ravel()] != np.arange(mesh.m))
    if repeated.size:
        shown = ", ".join(str(int(i)) for i in repeated[:MAX_LISTED])
        raise ParameterError(
            f"{str(path)!r}: cells [{shown}{', ...' if repeated.size > MAX_LISTED else ''}] "
            "repeat earlier cells node for node; Gmsh 2.2 stores an element once per physical "
            "group, so identical cells would be merged on reading (use Gmsh 4.1 or VTU)"
        )


# -- reading ------------------------------------------------------------------------
_VERSION_RE = re.compile(rb"\$MeshFormat[ \t]*\r?\n[ \t]*([0-9.]+)")


def msh_version(path: Path, default: str = "4.1") -> str:
    """The MSH version the file's ``$MeshFormat`` states (`default` if none)."""
    try:
        with open(path, "rb") as f:
            head = f.read(1 << 16)
    except OSError:
        return default
    found = _VERSION_RE.search(head)
    return found.group(1).decode() if found else default


def check_msh22_tags(path: Path) -> None:
    """Refuse node tags (and element node references) below 1 in an ASCII MSH 2 file.

    meshio subtracts one and indexes with the result, so tag 0 or a negative
    tag silently becomes another node.
    """
    with open(path, "rb") as f:
        head = f.read(1 << 12)
    found = re.search(rb"\$MeshFormat[ \t]*\r?\n[ \t]*(2[0-9.]*)[ \t]+0", head)
    if not found:
        return  # not MSH 2 in ASCII (meshio checks binary MSH 2 node tags itself)
    version = found.group(1).decode()
    text = path.read_bytes()

    def section(word: bytes) -> list[bytes]:
        start = text.find(b"$" + word)
        stop = text.find(b"$End" + word, start)
        if start < 0 or stop < 0:
            return []
        return text[start:stop].splitlines()[2:]

    def fail(detail):
        return MeshFileError(f"cannot read it as Gmsh MSH {version}: {detail}", file=str(path))

    for number, line in enumerate(section(b"Nodes"), start=1):
        words = line.split()
        try:
            tag = int(words[0])
        except (ValueError, IndexError):
            raise fail(f"node entry {number}: expected a node tag and 3 coordinates, got "
                       f"{line[:60].decode(errors='replace')!r}") from None
        if tag < 1:
            raise fail(f"node entry {number}: node tags must be positive, got {tag}")
    for number, line in enumerate(section(b"Elements"), start=1):
        words = line.split()
        try:
            fields = [int(w) for w in words]
            nodes = fields[3 + fields[2]:]
        except (ValueError, IndexError):
            raise fail(f"element entry {number}: expected integers, got "
                       f"{line[:60].decode(errors='replace')!r}") from None
        if nodes and min(nodes) < 1:
            raise fail(f"element {fields[0]}: node tags must be positive, got {min(nodes)}")


def _groups(data, path: Path):
    """``{name: (dim, per-block local indices)}`` of the named physical groups, and
    whether the file is MSH 2 (where an element is repeated for each of its groups)."""
    version = msh_version(path, default="")
    if not version:  # meshio's 4.1 reader records node entities, its 2.2 reader does not
        version = "4.1" if "gmsh:dim_tags" in data.point_data else "2.2"
    per_element = not version.startswith("4.1") and version != "4"
    if version.startswith("4.0") and data.field_data:
        warnings.warn(f"{str(path)!r}: in an MSH 4.0 file meshio reads only the first physical "
                      "group of each entity; groups sharing an entity may be incomplete",
                      FormatWarning, stacklevel=4)
    nblocks = len(data.cells)
    physical = data.cell_data.get("gmsh:physical")
    if physical is not None and len(physical) != nblocks:
        physical = None
    groups = {}
    named = set()
    for group, value in data.field_data.items():
        value = np.asarray(value).ravel()
        if value.size != 2:
            continue
        tag, group_dim = int(value[0]), int(value[1])
        named.add((tag, group_dim))
        if per_element:
            per_block = [
                np.flatnonzero(np.asarray(physical[k]) == tag)
                if physical is not None and data.cells[k].dim == group_dim else None
                for k in range(nblocks)
            ]
        else:
            per_block = list(data.cell_sets.get(group, [None] * nblocks))
        groups[group] = (group_dim, per_block)
    if physical is not None:
        unnamed = sorted({(int(t), data.cells[k].dim) for k in range(nblocks)
                          for t in np.unique(physical[k]) if t != 0} - named)
        if unnamed:
            warnings.warn(f"{str(path)!r}: physical groups without a name are ignored: "
                          f"(tag, dim) {unnamed}", FormatWarning, stacklevel=4)
    return groups, version.startswith("2")


def merge_repeated(cells: np.ndarray):
    """Merge identical cells (Gmsh 2.2 repeats an element for each of its groups).

    Returns the distinct cells in order of first appearance and, for every
    input row, the index of its distinct cell (None if nothing repeats).
    """
    _, first, inverse = np.unique(cells, axis=0, return_index=True, return_inverse=True)
    if len(first) == len(cells):
        return cells, None
    order = np.argsort(first)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return cells[first[order]], rank[inverse.ravel()]


def read_plain(path: Path) -> Mesh:
    """Read a Gmsh file without partitioned entities through meshio."""
    import meshio

    check_msh22_tags(path)
    data = read_with_meshio(meshio.gmsh.read, path, f"Gmsh MSH {msh_version(path)}", {
        "Incompatible cell data 'gmsh:physical'":
            " (meshio cannot read MSH 4.1 files in which only some entities belong to physical "
            "groups, as Gmsh writes with Mesh.SaveAll=1; save without SaveAll or as MSH 2.2)"})
    blocks = Blocks(data, path)
    groups, repeated = _groups(data, path)
    dim, mesh_name = None, path.stem
    node_sets: dict[str, np.ndarray] = {}
    cell_sets: dict[str, np.ndarray] = {}
    facet_groups: dict[str, list[np.ndarray]] = {}
    for group, (group_dim, per_block) in groups.items():
        marker = DOMAIN_RE.fullmatch(group)
        if marker:
            dim = int(marker.group(1))
            mesh_name = marker.group(2) if marker.group(2) is not None else mesh_name
        elif group.startswith(RESERVED):
            continue
        elif group_dim >= blocks.main_dim:
            cell_sets[group] = blocks.gather(per_block)
        else:
            node_sets[group] = blocks.helper_nodes(per_block)
            if group_dim == blocks.main_dim - 1 >= 1:
                facet_groups[group] = blocks.helper_rows(per_block)
    cells = blocks.cells
    if repeated:
        cells, renumber = merge_repeated(cells)
        if renumber is not None:
            cell_sets = {s: renumber[v] for s, v in cell_sets.items()}
    return assemble(blocks, dim, mesh_name, node_sets, cell_sets, None, facet_groups, cells)
