"""The named node, cell and facet sets of stitched parts, in the numbers of the result.

:func:`merge_named_sets` joins the sets of the same name over the parts that
:func:`~stitchmesh.stitch.stitch` or :func:`~stitchmesh.composition.compose`
stitch: node sets renumbered, cell sets shifted, and facet sets keeping only the
facets left on the boundary of the result.
"""

from __future__ import annotations

from itertools import permutations

import numpy as np

from .cells import cell_type_info, facet_nodes
from .mesh import sorted_unique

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
    node_sets, cell_sets, facet_sets : dict of str to int ndarray
        Sets of the same name joined (sorted, without repeats); a set of one
        part only keeps its order. A facet set keeps only the facets still on
        the boundary (glued facets are inside the body now), and its node set
        of the same name loses the nodes of the glued facets that no kept
        facet of the set holds. A facet set none of whose facets is left (it
        lay wholly on the interface) is no longer a facet set; its node set is
        kept as it was: an explicit interface set (its nodes are inside the
        body now).
    """
    node_offsets = np.asarray(node_offsets, dtype=np.intp)
    cell_offsets = np.asarray(cell_offsets, dtype=np.intp)
    node_sets = {key: _joined(entry) for key, entry
                 in _gathered(parts, "node_sets", node_offsets, numbers).items()}
    cell_sets = {key: _joined(entry) for key, entry
                 in _gathered(parts, "cell_sets", cell_offsets).items()}
    facet_sets: dict[str, np.ndarray] = {}
    if cells is None or boundary is None or not any(p.facet_sets for p in parts):
        return node_sets, cell_sets, facet_sets
    cell_type = parts[0].cell_type
    info = cell_type_info(cell_type)
    count = len(info.facets)
    # the result's boundary facets as (cell, local facet) keys
    outside = np.sort(boundary.owners * count + _local_facets(cells, info, boundary.facets,
                                                               boundary.owners))
    n = int(cells.max()) + 1 if cells.size else 0
    for key, (every, _) in _gathered(parts, "facet_sets", cell_offsets).items():
        wanted = every[:, 0] * count + every[:, 1]
        at = np.minimum(np.searchsorted(outside, wanted), len(outside) - 1)
        kept = outside[at] == wanted
        if every.size and not kept.any():  # wholly on the interface: an interface set
            continue
        facet_sets[key] = every[kept]
        if not kept.all() and key in node_sets:
            # the nodes only glued facets of the set have leave it (a mask: O(n))
            nodes = facet_nodes(cells, cell_type, every)
            glued = np.zeros(n, dtype=bool)
            glued[nodes] = True
            glued[nodes[kept]] = False
            members = node_sets[key]
            node_sets[key] = sorted_unique(members[~glued[members]])
    return node_sets, cell_sets, facet_sets


def _gathered(parts, kind: str, offsets: np.ndarray, numbers=None) -> dict[str, tuple]:
    """Each name's sets of `kind` over the parts, in part order, each shifted by its
    part's offset (node numbers then looked up in `numbers`), as one array: name ->
    (array, number of parts that have the set).

    Every set of every part is shifted in one concatenation (facet sets: their
    cell column), ordered by name; the parts' sets are listed without a Python
    step per set.
    """
    keys, pieces, per_part = [], [], []
    for part in parts:
        sets = getattr(part, kind)
        keys.extend(sets)
        pieces.extend(sets.values())
        per_part.append(len(sets))
    if not pieces:
        return {}
    index = {key: i for i, key in enumerate(dict.fromkeys(keys))}
    name = np.fromiter(map(index.__getitem__, keys), dtype=np.intp, count=len(keys))
    order = np.argsort(name, kind="stable")  # by name, in part order within a name
    pieces = [pieces[i] for i in order.tolist()]
    counts = np.fromiter(map(len, pieces), dtype=np.intp, count=len(pieces))
    every = np.concatenate(pieces).astype(np.intp, copy=False)
    owners = np.repeat(np.arange(len(parts)), per_part)[order]
    shift = np.repeat(offsets[owners], counts)
    if every.ndim == 2:
        every[:, 0] += shift
    else:
        every += shift
    if numbers is not None:
        every = numbers[every]
    sizes = np.bincount(name, minlength=len(index))
    ends = np.cumsum(np.add.reduceat(counts, np.cumsum(sizes) - sizes)).tolist()
    starts = [0, *ends[:-1]]
    return {key: (every[start:end], size) for key, start, end, size
            in zip(index, starts, ends, sizes.tolist(), strict=True)}


def _joined(entry) -> np.ndarray:
    """One name's node or cell sets joined: sorted, without repeats (one set: as it is)."""
    every, size = entry
    return every if size == 1 else sorted_unique(every)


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
