"""The named node, cell and facet sets of stitched parts, in the numbers of the result.

:func:`merge_named_sets` joins the sets of the same name over the parts that
:func:`~stitchmesh.composition.compose` stitches: node sets renumbered, cell
sets shifted, and facet sets keeping only the facets left on the boundary of
the result. Every set of every part is listed in one concatenation and the
sets of each kind are sorted in one step, so that a set costs what it holds,
however many sets there are. The work on a facet set's nodes is done once per
distinct set (the copies of a pattern share their arrays), not once per copy.
"""

from __future__ import annotations

import numpy as np

from .arrays import concatenated_ranges, sorted_unique, split_at
from .cells import cell_type_info, facet_nodes

__all__ = ["merge_named_sets"]

DENSE_KEYS = 4
"""A kind's merged sets are found by a mask over every (name, node) key, not by a sort of
their members, where the keys are at most this many times the members."""


def merge_named_sets(parts, numbers, node_offsets, cell_offsets, cells=None, boundary=None,
                     boundary_local=None):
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
    boundary_local : (f,) int ndarray, optional
        The local number of each of the boundary's facets in its owner cell: needed
        with `boundary` when a part has facet sets.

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
    node_listing = _Listing(parts, "node_sets")
    node_name = node_listing.member_name
    node_member = numbers[node_listing.members + node_listing.shift(node_offsets)]
    cell_size = max(sum(part.m for part in parts), 1)
    cell_listing = _Listing(parts, "cell_sets")
    # a part's cells lie above those of the parts before it: each name's members come
    # sorted and distinct in part order, and only the names need sorting
    cell_keys = sorted_unique(_keys(cell_listing.member_name,
                              cell_listing.members + cell_listing.shift(cell_offsets),
                              cell_size))
    facet_sets: dict[str, np.ndarray] = {}
    leaving, extra = None, None
    if cells is not None and boundary is not None and any(p.facet_sets for p in parts):
        facet_names, facet_keys, leaving, extra = _merged_facet_sets(
            parts, numbers, node_offsets, cell_offsets, cells, boundary, boundary_local,
            node_listing, node_size)
        count = len(cell_type_info(parts[0].cell_type).facets)
        rows = np.stack([facet_keys % (cell_size * count) // count, facet_keys % count],
                        axis=1)
        facet_sets = _split(facet_names, facet_keys // (cell_size * count), rows)
    node_keys = _node_keys(node_name, node_member, node_size, leaving, extra)
    node_sets = _split(node_listing.names, node_keys // node_size, node_keys % node_size)
    cell_sets = _split(cell_listing.names, cell_keys // cell_size, cell_keys % cell_size)
    return node_sets, cell_sets, facet_sets


class _Listing:
    """Every set of one kind (`kind`: ``"node_sets"``...) of every part, part after part:
    piece by piece (a piece is one set of one part), members in one array.

    Attributes
    ----------
    names : list of str
        The names, in the order they first appear.
    pieces : list of ndarray
        Each piece's members, in the part's own numbers.
    piece_name, piece_part : (P,) int ndarrays
        Each piece's name (index in `names`) and part.
    starts : (P + 1,) int ndarray
        Where each piece's members start in `members`.
    members : (E,) or (E, 2) int ndarray
        Every piece's members, piece after piece.
    member_name : (E,) int64 ndarray
        The name of each member.
    """

    def __init__(self, parts, kind: str):
        keys, pieces, per_part = [], [], []
        for part in parts:  # no Python step per set but the listing
            sets = getattr(part, kind)
            keys.extend(sets)
            pieces.extend(sets.values())
            per_part.append(len(sets))
        self.names = list(dict.fromkeys(keys))
        index = {key: i for i, key in enumerate(self.names)}
        self.pieces = pieces
        self.piece_name = np.fromiter(map(index.__getitem__, keys), dtype=np.int64,
                                      count=len(keys))
        self.piece_part = np.repeat(np.arange(len(parts)), per_part)
        counts = np.fromiter(map(len, pieces), dtype=np.intp, count=len(pieces))
        self.counts = counts
        self.starts = np.concatenate([[0], np.cumsum(counts)]).astype(np.intp)
        width = (0, 2) if kind == "facet_sets" else (0,)
        self.members = (np.concatenate(pieces).astype(np.int64, copy=False) if pieces
                        else np.empty(width, dtype=np.int64))
        self.member_name = np.repeat(self.piece_name, counts)

    def shift(self, offsets: np.ndarray) -> np.ndarray:
        """Each member's part's entry of `offsets`: (E,) ints."""
        return np.repeat(offsets[self.piece_part], self.counts)


def _keys(name: np.ndarray, member: np.ndarray, size: int, bits: int = 0) -> np.ndarray:
    """``(name * size + member) << bits`` (int64), refusing names too many to fit."""
    bound = np.iinfo(np.int64).max // (size << bits)
    if len(member) and int(name.max()) >= bound:
        raise OverflowError(f"too many named sets ({int(name.max()) + 1}) for members "
                            f"below {size}")
    keys = name * size + member
    return keys << bits if bits else keys


def _node_keys(name, member, size: int, leaving=None, extra=None) -> np.ndarray:
    """The sorted distinct node set keys ``name * size + node``, without the keys that
    leave: those of members flagged `leaving` (E,) bool, and the keys `extra`.

    By a mask over every key where there are at most ``DENSE_KEYS`` times as many
    keys as members (the sets then cost what they hold), else by one sort.
    """
    bound = int(name.max()) + 1 if len(name) else 0
    if extra is not None and len(extra):
        bound = max(bound, int(extra.max()) // size + 1)
    if len(member) and bound * size <= DENSE_KEYS * len(member):
        keys = _keys(name, member, size)
        held = np.zeros(bound * size, dtype=bool)
        held[keys] = True
        if leaving is not None:
            held[keys[leaving]] = False
            held[extra] = False
        return np.flatnonzero(held)
    if leaving is None:
        return sorted_unique(_keys(name, member, size))
    # one sort of 4 * key + (2: a member) + (1: it leaves); each key's group sorts
    # 01 (leaves, not a member), then 10 (a member), then 11 (a member that leaves)
    coded = _keys(name, member, size, bits=2) + 2 + leaving
    if len(extra):
        coded = np.concatenate([coded, (extra << 2) + 1])
    coded = np.sort(coded)
    group = coded >> 2
    last = np.ones(len(coded), dtype=bool)
    last[:-1] = group[1:] != group[:-1]
    first = np.ones(len(coded), dtype=bool)
    first[1:] = last[:-1]
    kept = (coded[last] & 3) == 2
    kept &= (coded[first] & 3) != 1
    return group[last][kept]


def _split(names: list[str], name: np.ndarray, members: np.ndarray) -> dict[str, np.ndarray]:
    """``{name: its members}``, each a read-only view of `members` (sorted by name)."""
    members = np.ascontiguousarray(members, dtype=np.intp)
    members.setflags(write=False)
    cuts = np.searchsorted(name, np.arange(1, len(names)))
    pieces = split_at(members, cuts) if names else []
    return dict(zip(names, pieces, strict=True))


def _identity(values: np.ndarray) -> np.ndarray:
    """Each value's rank among the distinct `values` (small ints, equal for equal values)."""
    return np.unique(values, return_inverse=True)[1].ravel()


def _merged_facet_sets(parts, numbers, node_offsets, cell_offsets, cells, boundary, local,
                       node_listing, node_size):
    """The facet sets' names and keys (the facets still on the boundary, and no set whose
    facets all lie on the interface), and the node set members that leave their set
    ((E,) bool over `node_listing`'s members, and keys of no member; None if none)."""
    cell_type = parts[0].cell_type
    count = len(cell_type_info(cell_type).facets)
    size = len(cells) * count
    listing = _Listing(parts, "facet_sets")
    rows = listing.members
    facet = (rows[:, 0] + listing.shift(cell_offsets)) * count + rows[:, 1]
    # the result's boundary facets, as (cell, local facet) slots
    outside = np.zeros(size, dtype=bool)
    outside[boundary.owners * count + local] = True
    kept = outside[facet]
    name = listing.member_name
    names = listing.names
    members = np.bincount(name, minlength=len(names))
    left = np.bincount(name[kept], minlength=len(names))
    named = (members == 0) | (left > 0)  # not wholly on the interface
    number = np.cumsum(named) - 1  # the kept names renumbered in order
    kept_names = [key for key, keep in zip(names, named.tolist(), strict=True) if keep]
    chosen = kept & named[name]
    # a part's cells lie above those of the parts before it: only the names need sorting
    keys = sorted_unique(_keys(number[name[chosen]], facet[chosen], size))
    node_index = {key: i for i, key in enumerate(node_listing.names)}
    owner = np.array([node_index.get(key, -1) for key in names], dtype=np.int64)
    glued = ~kept & named[name] & (owner[name] >= 0)
    if not glued.any():
        return kept_names, keys, None, None
    leaving, extra = _leaving_nodes(parts, numbers, node_offsets, boundary, node_listing,
                                    node_size, listing, owner, kept, glued)
    return kept_names, keys, leaving, extra


def _leaving_nodes(parts, numbers, node_offsets, boundary, node_listing, node_size,
                   listing, owner, kept, glued):
    """Which node set members leave their set: a node of a glued facet of the facet set
    of the same name that no kept facet of that set holds.

    Returns ``leaving`` (E,) bool over the members of `node_listing`, and ``extra``,
    the keys ``name * node_size + node`` that leave a set from a part whose own
    node set of that name does not hold them.

    The nodes of each piece of a facet set are found once per distinct piece
    (its array, the part's node set of its name and the part's cells; the copies
    of a pattern share them). A node inside the result leaves at once (no kept
    facet holds it); only those on the result's boundary are matched against the
    kept facets' nodes of every part.
    """
    cell_type = parts[0].cell_type
    names = len(node_listing.names)
    # the pieces whose facets may free or hold nodes: of names with glued facets
    freeing = np.bincount(listing.member_name[glued], minlength=len(listing.names)) > 0
    pieces = np.flatnonzero(freeing[listing.piece_name] & (owner[listing.piece_name] >= 0))
    part_of = listing.piece_part[pieces]
    set_of = owner[listing.piece_name[pieces]]  # the node set's name
    # each piece's node set of the same name in its part (-1: none)
    node_piece_keys = node_listing.piece_part * names + node_listing.piece_name
    order = np.argsort(node_piece_keys)
    wanted = part_of * names + set_of
    at = order[np.minimum(np.searchsorted(node_piece_keys, wanted, sorter=order),
                          len(order) - 1)]
    node_piece = np.where(node_piece_keys[at] == wanted, at, -1)
    # the distinct pieces, by the identity of the arrays that fix their nodes
    identity = _identity(np.fromiter(map(id, listing.pieces), dtype=np.int64,
                                     count=len(listing.pieces))[pieces])
    node_ids = np.fromiter(map(id, node_listing.pieces), dtype=np.int64,
                           count=len(node_listing.pieces))
    identity = identity * (len(node_ids) + 1) + _identity(
        np.where(node_piece >= 0, node_ids[node_piece], 0))
    cells_ids = np.fromiter((id(part.cells) for part in parts), dtype=np.int64,
                            count=len(parts))
    identity = identity * len(parts) + _identity(cells_ids[part_of])
    _, first, kind = np.unique(identity, return_index=True, return_inverse=True)
    distinct, inverse, in_node = [], [], []
    for i in first.tolist():
        local = facet_nodes(parts[part_of[i]].cells, cell_type, listing.pieces[pieces[i]])
        nodes, where = np.unique(local, return_inverse=True)
        distinct.append(nodes)
        inverse.append(where.reshape(local.shape))
        held = node_listing.pieces[node_piece[i]] if node_piece[i] >= 0 else nodes[:0]
        position = np.minimum(np.searchsorted(held, nodes), max(len(held) - 1, 0))
        found = (held[position] == nodes) if len(held) else np.zeros(len(nodes), dtype=bool)
        in_node.append(np.where(found, position, -1))
    node_count = np.fromiter(map(len, distinct), dtype=np.intp, count=len(distinct))
    distinct, in_node = np.concatenate(distinct), np.concatenate(in_node)
    # every piece's distinct nodes (its "slots"), in the result's numbers
    lengths = node_count[kind]
    slot_start = np.cumsum(lengths) - lengths
    slots = concatenated_ranges((np.cumsum(node_count) - node_count)[kind], lengths)
    node = numbers[distinct[slots] + np.repeat(node_offsets[part_of], lengths)]
    # glued facets free their nodes, kept facets hold them: a piece's facets are
    # mostly all glued or all kept; the facets of the others are looked at one by one
    start, stop = listing.starts[pieces], listing.starts[pieces + 1]
    total = np.concatenate([[0], np.cumsum(kept)])
    holding = total[stop] - total[start]
    freeing = holding < stop - start
    whole = holding == 0
    freed = np.repeat(whole & freeing, lengths)
    held = np.repeat(holding == stop - start, lengths)
    for i in np.flatnonzero(~whole & freeing).tolist():
        facets = slice(start[i], stop[i])
        rows = inverse[kind[i]] + slot_start[i]
        freed[rows[glued[facets]].ravel()] = True
        held[rows[kept[facets]].ravel()] = True
    on_boundary = np.zeros(node_size, dtype=bool)
    on_boundary[boundary.nodes] = True
    inside = ~on_boundary[node]
    key = np.repeat(set_of, lengths) * node_size + node
    # inside: no kept facet holds the node; it leaves, through the part's own node set
    # where that holds it
    free = freed & inside
    member = in_node[slots]
    extra = [key[free & (member < 0)]]
    own = free & (member >= 0)
    member += np.repeat(node_listing.starts[node_piece], lengths)
    leaving = np.zeros(len(node_listing.members), dtype=bool)
    leaving[member[own]] = True
    # on the boundary: it leaves unless a kept facet of the set holds it, in any part
    rim = (freed | held) & ~inside
    if rim.any():
        pairs = np.sort(2 * key[rim] + (freed & ~held)[rim])
        first_of = np.ones(len(pairs), dtype=bool)
        first_of[1:] = (pairs[1:] >> 1) != (pairs[:-1] >> 1)
        extra.append(pairs[first_of & (pairs & 1 == 1)] >> 1)
    return leaving, np.concatenate(extra)
