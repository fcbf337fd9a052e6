"""Mirror and axis-swap symmetries of a mesh, and fronts that are images of each other.

A symmetry here maps the mesh's bounding box onto itself: coordinates relative to the
box's centre with their axes permuted (among axes of equal extent) and their signs
flipped. When it maps the nodes onto the nodes and the cells onto the cells, it is an
automorphism of the node graph, so a numbering from a front carried through it is a
numbering from the front's image with the same bandwidth and profile: a search need not
number an image of a front it has numbered (:mod:`.search` screens a large component so).

Positions are compared by a 64-bit hash of their coordinates rounded to about
:data:`DIGITS` digits of the mesh's size (:func:`grid_positions`, :func:`position_keys`);
a set of positions by two order-independent sums of those keys (:func:`set_signatures`).
Two positions or sets that differ but hash alike are as likely as a 64-bit collision.
"""

from __future__ import annotations

from itertools import permutations, product

import numpy as np

__all__ = ["DIGITS", "Symmetries", "grid_positions", "mesh_symmetries", "position_keys",
           "set_signatures"]

DIGITS = 6
"""Coordinates are compared to this many digits of the mesh's size (a node and its mirror
image agree to rounding errors far below that; nodes closer than that make
:func:`mesh_symmetries` find none)."""

_MIXERS = tuple(np.uint64(v) for v in (0x9E3779B97F4A7C15, 0xC2B2AE3D27D4EB4F,
                                       0x165667B19E3779F9))
"""Odd 64-bit multipliers of the hash of a position (one per coordinate)."""

_STRETCH = 0.7390851332151607
"""The rounding grid of :func:`grid_positions` is ``scale / 10**digits`` divided by this
irrational factor (the fixed point of cos), so that the round coordinates of meshes
(multiples of 1/8 or 1/40 of the size, say) do not fall half-way between grid points,
where a node and its mirror image or translate, equal but for rounding errors, would
round apart (a tube sheet of 20 x 20 holes lost its mirrors so)."""


def grid_positions(offsets: np.ndarray, scale: float, digits: int) -> np.ndarray:
    """Coordinates rounded to integers on a grid of about ``scale / 10**digits``.

    Parameters
    ----------
    offsets : float ndarray
        Coordinates relative to a reference point (a box's centre, a corner): (k, dim),
        or axis by axis (dim, k).
    scale : float
        The size of the body (positive).
    digits : int

    Returns
    -------
    int64 ndarray of the shape of `offsets`
        Equal for coordinates that differ by rounding errors, unless one lies within
        rounding errors of a point half-way between the grid's (unlikely: see
        :data:`_STRETCH`).
    """
    return np.rint(offsets * (10.0**digits * _STRETCH / scale)).astype(np.int64)


def position_keys(rounded: np.ndarray) -> np.ndarray:
    """A 64-bit hash of each row of integer coordinates.

    Parameters
    ----------
    rounded : (k, dim) int64 ndarray
        Coordinates rounded to integers, dim <= 3.

    Returns
    -------
    (k,) uint64 ndarray
    """
    return _column_keys(np.ascontiguousarray(rounded.T))


def _column_keys(columns: np.ndarray) -> np.ndarray:
    """:func:`position_keys` of coordinates given column by column: (dim, k) int64."""
    columns = columns.view(np.uint64)
    key = np.zeros(columns.shape[1], dtype=np.uint64)
    step = np.empty_like(key)
    with np.errstate(over="ignore"):
        for column, factor in zip(columns, _MIXERS, strict=False):
            np.multiply(column, factor, out=step)
            key ^= step
            key *= np.uint64(0xBF58476D1CE4E5B9)
            np.right_shift(key, np.uint64(31), out=step)
            key ^= step
    return key


def set_signatures(keys: np.ndarray, offsets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two order-independent sums of the keys of each group of consecutive entries.

    Parameters
    ----------
    keys : (k,) uint64 ndarray
        The keys of the members, group after group.
    offsets : (g,) int ndarray
        Where each (non-empty) group starts in `keys`.

    Returns
    -------
    first, second : (g,) uint64 ndarrays
        The sums of ``key`` and of ``key * (key | 1)`` (modulo 2**64).
    """
    with np.errstate(over="ignore"):
        return (np.add.reduceat(keys, offsets),
                np.add.reduceat(keys * (keys | np.uint64(1)), offsets))


def _signature(keys: np.ndarray) -> tuple[int, int, int]:
    first, second = set_signatures(keys, np.zeros(1, dtype=np.intp))
    return len(keys), int(first[0]), int(second[0])


class Symmetries:
    """The symmetries of one mesh (see the module docstring) found by :func:`mesh_symmetries`.

    Attributes
    ----------
    columns : (dim, n) int64 ndarray
        The nodes' coordinates relative to the box's centre, rounded, axis by axis.
    keys : (n,) uint64 ndarray
        The key of each node's position.
    elements : tuple of (axes, signs)
        Every symmetry but the identity: a node's image has the coordinates
        ``columns[axes] * signs`` (signs as a column).
    """

    def __init__(self, columns: np.ndarray, keys: np.ndarray, elements: tuple):
        self.columns = columns
        self.keys = keys
        self.elements = elements
        self._axes = np.array([axes for axes, _ in elements], dtype=np.intp)
        self._signs = np.array([signs for _, signs in elements], dtype=np.int64)

    def signature(self, nodes: np.ndarray) -> tuple[int, int, int]:
        """The signature (size and two sums) of a set of distinct nodes."""
        return _signature(np.take(self.keys, nodes))

    def image_keys(self, nodes: np.ndarray, which=None) -> np.ndarray:
        """The keys of the images of `nodes` under symmetries, hashed in one call.

        Parameters
        ----------
        nodes : (k,) int ndarray
        which : sequence of int, optional
            Indices into `elements`; default all of them.

        Returns
        -------
        (len(which), k) uint64 ndarray
            Row ``i``: the keys of the images under ``elements[which[i]]``.
        """
        which = np.arange(len(self.elements)) if which is None else np.asarray(which)
        own = np.take(self.columns, nodes, axis=1)  # (dim, k)
        images = own[self._axes[which]] * self._signs[which][:, :, None]  # (s, dim, k)
        flat = np.ascontiguousarray(images.transpose(1, 0, 2)).reshape(len(own), -1)
        return _column_keys(flat).reshape(len(which), len(nodes))

    def moments(self, nodes: np.ndarray) -> np.ndarray:
        """The sums of the rounded coordinates of `nodes` and of their pairwise products.

        Returns
        -------
        (dim + dim**2,) int64 ndarray
            The first moments, then the second ones row by row, modulo 2**64 (exact in
            that arithmetic, so an image's are the set's with axes permuted and signs
            flipped).
        """
        own = np.take(self.columns, nodes, axis=1)
        return np.concatenate([own.sum(axis=1), (own @ own.T).ravel()])

    def image_moments(self, moments: np.ndarray) -> np.ndarray:
        """The :meth:`moments` of a set's image under each symmetry: (symmetries, d)."""
        dim = len(self.columns)
        axes, signs = self._axes, self._signs
        first = moments[:dim][axes] * signs
        second = (moments[dim:].reshape(dim, dim)[axes[:, :, None], axes[:, None, :]]
                  * (signs[:, :, None] * signs[:, None, :]))
        return np.concatenate([first, second.reshape(len(axes), -1)], axis=1)

    def image_of(self, nodes: np.ndarray, earlier: list) -> int | None:
        """Which of some sets a symmetry maps onto `nodes`: the first such, or None.

        Parameters
        ----------
        nodes : (k,) int ndarray
            Distinct nodes.
        earlier : list of [object, (k,) int ndarray, ndarray or None]
            Sets of as many nodes, each with a label (returned) and its
            :meth:`image_moments` (filled in here when None).

        Notes
        -----
        A symmetry is tried on a set only when it maps the set's moments onto those of
        `nodes` (a necessary condition, exact); then the signature of its image is
        compared with that of `nodes`. So a set that is no image costs a comparison of
        a few sums, and an image about one hash of its nodes, not one per symmetry.
        """
        moments = self.moments(nodes)
        signature = None
        for entry in earlier:
            label, other, images = entry
            if images is None:
                images = entry[2] = self.image_moments(self.moments(other))
            for e in np.flatnonzero((images == moments).all(axis=1)).tolist():
                if signature is None:
                    signature = self.signature(nodes)
                if _signature(self.image_keys(other, [e])[0]) == signature:
                    return label
        return None


def _compose(a, b):
    """The signed axis permutation `a` followed by `b` (each ``(axes, signs)``)."""
    axes_a, signs_a = a
    axes_b, signs_b = b
    return (tuple(axes_a[i] for i in axes_b),
            tuple(signs_a[i] * s for i, s in zip(axes_b, signs_b, strict=True)))


def _closure(generators: list) -> set:
    group = {generators[0]} if generators else set()
    frontier = list(group)
    while frontier:
        element = frontier.pop()
        for generator in generators:
            made = _compose(element, generator)
            if made not in group:
                group.add(made)
                frontier.append(made)
    return group


def mesh_symmetries(points: np.ndarray, cells: np.ndarray) -> Symmetries | None:
    """The mirror and axis-swap symmetries of a mesh.

    Parameters
    ----------
    points : (n, dim) float ndarray
    cells : (m, nu) int ndarray

    Returns
    -------
    Symmetries or None
        None when the mesh has no symmetry but the identity, or two nodes at one
        position (then positions do not name nodes).
    """
    points = np.asarray(points, dtype=float)
    n, dim = points.shape
    if n < 2 or dim > len(_MIXERS):
        return None
    # Axis by axis ((dim, n), contiguous): numpy reduces and gathers the narrow axis of
    # a tall (n, dim) array slowly.
    coordinates = np.ascontiguousarray(points.T)
    low, high = coordinates.min(axis=1), coordinates.max(axis=1)
    scale = float((high - low).max()) or 1.0
    columns = grid_positions(coordinates - ((low + high) / 2)[:, None], scale, DIGITS)
    keys = _column_keys(columns)
    ordered = np.sort(keys)
    if (ordered[1:] == ordered[:-1]).any():
        return None
    reach = np.abs(columns).max(axis=1)
    identity = (tuple(range(dim)), (1,) * dim)
    cell_columns = np.ascontiguousarray(cells.T)

    def sums(point_keys: np.ndarray) -> tuple[int, int, int, int]:
        """Signatures of the node positions and of the cells' sets of positions."""
        cell_sums = np.add.reduce(np.take(point_keys, cell_columns), axis=0)  # mod 2**64
        cell_keys = _column_keys(cell_sums[None])
        return _signature(point_keys)[1:] + _signature(cell_keys)[1:]

    own = sums(keys)
    accepted, group = [identity], {identity}
    # Swaps of two axes, then mirrors of one axis, first: the others are mostly their
    # compositions (a swap and a mirror make a square's eight), and each one accepted
    # costs a hash of every node and cell.
    def rank(element):
        moved = sum(a != i for i, a in enumerate(element[0]))
        return element[1].count(-1) + (moved + 1) // 2, -moved

    candidates = sorted(((axes, signs) for axes in permutations(range(dim))
                         for signs in product((1, -1), repeat=dim)), key=rank)
    sample = columns[:, ::max(n // 1024, 1)]  # rules out most candidates cheaply
    for element in candidates:
        axes, signs = element
        if element in group or not np.array_equal(reach[list(axes)], reach):
            continue
        flips = np.array(signs)[:, None]
        some = _column_keys(sample[list(axes)] * flips)
        if not (ordered[np.minimum(np.searchsorted(ordered, some), n - 1)] == some).all():
            continue
        image = _column_keys(columns[list(axes)] * flips)
        if _signature(image)[1:] != own[:2] or sums(image) != own:
            continue
        accepted.append(element)
        group = _closure(accepted)
    if len(group) == 1:
        return None
    return Symmetries(columns, keys, tuple(sorted(group - {identity})))
