"""The named node, cell and facet sets of stitched parts, in the numbers of the result.

:func:`merge_named_sets` joins the sets of the same name over the parts that
:func:`~stitchmesh.stitch.stitch` or :func:`~stitchmesh.composition.compose`
stitch: node sets renumbered, cell sets shifted, and facet sets keeping only the
facets left on the boundary of the result.
"""

from __future__ import annotations

import numpy as np

from .cells import cell_type_info, facet_nodes
from .mesh import sorted_unique
from .topology import facet_keys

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

    def gathered(kind):
        """Each name's sets over the parts: (part indices, arrays), in part order."""
        members: dict[str, tuple[list, list]] = {}
        for i, part in enumerate(parts):
            for key, value in getattr(part, kind).items():
                owners, values = members.setdefault(key, ([], []))
                owners.append(i)
                values.append(value)
        return members

    def stacked(owners, values, offsets):
        """The sets of one name concatenated, each shifted by its part's offset."""
        if len(values) == 1:
            every, shift = values[0], offsets[owners[0]]
            if every.ndim == 2:
                return every + np.array([shift, 0])
            return every + shift
        every = np.concatenate(values)
        counts = np.fromiter(map(len, values), dtype=np.intp, count=len(values))
        shift = np.repeat(offsets[owners], counts)
        if every.ndim == 2:
            every = every.astype(np.intp)  # a new array
            every[:, 0] += shift
            return every
        return every.astype(np.intp, copy=False) + shift

    node_sets, cell_sets = {}, {}
    for key, (owners, values) in gathered("node_sets").items():
        every = numbers[stacked(owners, values, node_offsets)]
        node_sets[key] = every if len(values) == 1 else sorted_unique(every)
    for key, (owners, values) in gathered("cell_sets").items():
        every = stacked(owners, values, cell_offsets)
        cell_sets[key] = every if len(values) == 1 else sorted_unique(every)
    facet_sets: dict[str, np.ndarray] = {}
    if cells is None or boundary is None or not any(p.facet_sets for p in parts):
        return node_sets, cell_sets, facet_sets
    rows = {key: stacked(owners, values, cell_offsets)
            for key, (owners, values) in gathered("facet_sets").items()}
    cell_type = parts[0].cell_type
    corners = cell_type_info(cell_type).facet_corners
    n = int(cells.max()) + 1 if cells.size else 0
    outside = np.sort(facet_keys(boundary.facets[:, :corners], n))
    for key, every in rows.items():
        nodes = facet_nodes(cells, cell_type, every)
        wanted = facet_keys(nodes[:, :corners], n)
        at = np.minimum(np.searchsorted(outside, wanted), max(len(outside) - 1, 0))
        kept = outside[at] == wanted if len(outside) else np.zeros(len(wanted), dtype=bool)
        if every.size and not kept.any():  # wholly on the interface: an interface set
            continue
        facet_sets[key] = every[kept]
        if not kept.all() and key in node_sets:
            # the nodes only glued facets of the set have leave it (a mask: O(n))
            glued = np.zeros(n, dtype=bool)
            glued[nodes[~kept].ravel()] = True
            glued[nodes[kept].ravel()] = False
            members = node_sets[key]
            node_sets[key] = sorted_unique(members[~glued[members]])
    return node_sets, cell_sets, facet_sets
