"""The named node, cell and facet sets of stitched parts, in the numbers of the result.

:func:`merge_named_sets` joins the sets of the same name over the parts that
:func:`~stitchmesh.stitch.stitch` or :func:`~stitchmesh.composition.compose`
stitch: node sets renumbered, cell sets shifted, and facet sets keeping only the
facets left on the boundary of the result. The sets of every name are sorted and
joined in one step (one sort of all their members), so that a set costs what it
holds, however many sets there are.
"""

from __future__ import annotations

from itertools import permutations

import numpy as np

from .cells import cell_type_info, facet_nodes

__all__ = ["merge_named_sets"]


def merge_named_sets(parts, numbers, node_offsets, cell_offsets, cells=None, boundary=None):
    """The named node, cell and facet sets of stitched parts, in the numbers of the result.

    Parameters
    ----------
    parts : sequence of Mesh
    numbers : (sum n_i,) int ndarray
        The result's number of every node of the parts, part after part (part
        i's node j is ``numbers[node_offsets[i] + j]``).
    node_offsets : sequence of int
        Where each part's nodes start in `numbers`.
    cell_offsets : sequence of int
        Where each part's cells start in the result.
    cells : (m, nu) int ndarray, optional
        The result's cells, and
    boundary : Boundary, optional
        its boundary record: needed to merge facet sets (without them, facet
        sets are left out).

    Returns
    -------
    node_sets, cell_sets, facet_sets : dict of str to intp ndarray
        Sets of the same name joined, as a :class:`~stitchmesh.mesh.Mesh` stores
        them: sorted (facet rows by cell, then local facet), without repeats,
        read-only (views of one array per kind). A facet set keeps only the
        facets still on the boundary (glued facets are inside the body now), and
        its node set of the same name loses the nodes of the glued facets that no
        kept facet of the set holds. A facet set none of whose facets is left (it
        lay wholly on the interface) is no longer a facet set; its node set is
        kept as it was: an explicit interface set (its nodes are inside the body
        now).
    """
    node_offsets = np.asarray(node_offsets, dtype=np.intp)
    cell_offsets = np.asarray(cell_offsets, dtype=np.intp)
    node_size = int(numbers.max()) + 1 if len(numbers) else 1
    node_names, node_keys = _gathered(parts, "node_sets", node_offsets, node_size, numbers)
    cell_size = max(sum(part.m for part in parts), 1)
    cell_names, cell_keys = _gathered(parts, "cell_sets", cell_offsets, cell_size)
    facet_sets: dict[str, np.ndarray] = {}
    if cells is not None and boundary is not None and any(p.facet_sets for p in parts):
        facet_names, facet_keys, node_keys = _merged_facet_sets(
            parts, cell_offsets, cells, boundary, node_names, node_keys, node_size)
        count = len(cell_type_info(parts[0].cell_type).facets)
        rows = np.stack([facet_keys % (cell_size * count) // count, facet_keys % count],
                        axis=1)
        facet_sets = _split(facet_names, facet_keys // (cell_size * count), rows)
    node_sets = _split(node_names, node_keys // node_size, node_keys % node_size)
    cell_sets = _split(cell_names, cell_keys // cell_size, cell_keys % cell_size)
    return node_sets, cell_sets, facet_sets


def _gathered(parts, kind: str, offsets: np.ndarray, size: int, numbers=None,
              facets: int = 0) -> tuple[list[str], np.ndarray]:
    """Every set of `kind` of every part in the result's numbers, as sorted keys without
    repeats: ``name * size + member`` (facet sets: ``name * size * facets + cell *
    facets + local facet``), and the names in the order they first appear.

    Each part's sets are shifted by its offset (node numbers then looked up in
    `numbers`) in one concatenation; no Python step per set but the listing.
    """
    keys, pieces = [], []
    per_part = []
    for part in parts:
        sets = getattr(part, kind)
        keys.extend(sets)
        pieces.extend(sets.values())
        per_part.append(len(sets))
    names = list(dict.fromkeys(keys))
    if not pieces:
        return names, np.empty(0, dtype=np.int64)
    index = {key: i for i, key in enumerate(names)}
    name = np.fromiter(map(index.__getitem__, keys), dtype=np.int64, count=len(keys))
    counts = np.fromiter(map(len, pieces), dtype=np.intp, count=len(pieces))
    every = np.concatenate(pieces).astype(np.int64, copy=False)
    shift = np.repeat(np.repeat(offsets[:len(parts)], per_part), counts)
    if facets:
        member = (every[:, 0] + shift) * facets + every[:, 1]
        size *= facets
    else:
        member = every + shift
        if numbers is not None:
            member = numbers[member]
    return names, _unique_keys(np.repeat(name, counts), member, size)


def _unique_keys(name: np.ndarray, member: np.ndarray, size: int, flags=None) -> np.ndarray:
    """The sorted distinct keys ``name * size + member`` (int64); with boolean `flags`,
    ``2 * (name * size + member) + flag``."""
    bound = np.iinfo(np.int64).max // (size if flags is None else 2 * size)
    if len(member) and int(name.max()) >= bound:
        raise OverflowError(f"too many named sets ({int(name.max()) + 1}) for members "
                            f"below {size}")
    keys = name * size + member
    if flags is not None:
        keys = 2 * keys + flags
    keys = np.sort(keys)
    keep = np.ones(len(keys), dtype=bool)
    keep[1:] = keys[1:] != keys[:-1]
    return keys[keep]


def _split(names: list[str], name: np.ndarray, members: np.ndarray) -> dict[str, np.ndarray]:
    """``{name: its members}``, each a read-only view of `members` (sorted by name)."""
    members = np.ascontiguousarray(members, dtype=np.intp)
    members.setflags(write=False)
    ends = np.searchsorted(name, np.arange(1, len(names) + 1)).tolist()
    starts = [0, *ends[:-1]] if names else []
    return {key: members[start:end] for key, start, end in zip(names, starts, ends, strict=True)}


def _merged_facet_sets(parts, cell_offsets, cells, boundary, node_names, node_keys,
                       node_size):
    """The facet sets' names and keys (the facets still on the boundary, and no set whose
    facets all lie on the interface), and the node set keys without the nodes only
    glued facets of their facet set held."""
    cell_type = parts[0].cell_type
    info = cell_type_info(cell_type)
    count = len(info.facets)
    cell_size = len(cells)
    names, keys = _gathered(parts, "facet_sets", cell_offsets, cell_size, facets=count)
    # the result's boundary facets as (cell, local facet) keys
    outside = np.sort(boundary.owners * count + _local_facets(cells, info, boundary.facets,
                                                               boundary.owners))
    size = cell_size * count
    name, facet = keys // size, keys % size
    at = np.minimum(np.searchsorted(outside, facet), len(outside) - 1)
    kept = (outside[at] == facet) if len(outside) else np.zeros(len(facet), dtype=bool)
    members = np.bincount(name, minlength=len(names))
    left = np.bincount(name[kept], minlength=len(names))
    named = (members == 0) | (left > 0)  # not wholly on the interface
    glued = ~kept & named[name]
    if glued.any():
        # each node of the glued facets of a set leaves its node set of the same name,
        # unless a kept facet of the set holds it
        node_index = {key: i for i, key in enumerate(node_names)}
        as_node_name = np.array([node_index.get(key, -1) for key in names], dtype=np.int64)

        owner = as_node_name[name]
        glued &= owner >= 0
        holding = kept & (owner >= 0) & (members != left)[name]
        chosen = np.flatnonzero(glued | holding)
        nodes = facet_nodes(cells, cell_type, np.stack([facet[chosen] // count,
                                                        facet[chosen] % count], axis=1))
        # one sort of (node set, node, glued) keys: a pair whose first key is glued leaves
        pair = _unique_keys(np.repeat(owner[chosen], nodes.shape[1]), nodes.ravel(),
                            node_size, flags=np.repeat(glued[chosen], nodes.shape[1]))
        first = np.ones(len(pair), dtype=bool)
        first[1:] = (pair[1:] >> 1) != (pair[:-1] >> 1)
        leaving = pair[first & (pair & 1 == 1)] >> 1
        if len(leaving):
            at = np.minimum(np.searchsorted(leaving, node_keys), len(leaving) - 1)
            node_keys = node_keys[leaving[at] != node_keys]
    kept &= named[name]
    number = np.cumsum(named) - 1  # the kept names renumbered in order
    kept_names = [key for key, keep in zip(names, named.tolist(), strict=True) if keep]
    return kept_names, number[name[kept]] * size + facet[kept], node_keys


def _local_facets(cells: np.ndarray, info, facets: np.ndarray, owners: np.ndarray):
    """The local number of each facet within its owner cell: (f,) ints.

    `facets` (f, k) hold corner nodes first, in any order round the facet. The
    positions of its first corners (three at most: they fix a face) among its
    owner's corners are looked up in a table of the cell type's facets.
    """
    corners = min(info.facet_corners, 3)
    own = cells[owners, : info.corners]  # (f, c)
    position = tuple(np.argmax(own == facets[:, j, None], axis=1) for j in range(corners))
    table = np.full((info.corners,) * corners, -1, dtype=np.intp)
    for number, row in enumerate(info.facets):
        for chosen in permutations(row[: info.facet_corners].tolist(), corners):
            table[chosen] = number
    return table[position]
