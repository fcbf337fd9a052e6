"""The finite-element representation Ω = {n, m, K, M} of the paper (definition 3)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from .arrays import column_bounds, sorted_unique, split_at
from .cells import cell_type_info, find_boundary_facets, mirrored_facets
from .checks import finite_number, type_name
from .errors import MeshError, ParameterError, ParameterTypeError
from .limits import MAX_COORDINATE
from .quality import node_jacobians, scaled_corner_jacobians
from .tolerances import MIN_SCALED_JACOBIAN

__all__ = ["Boundary", "Mesh"]

_MAX_LISTED = 10


def _listing(indices: np.ndarray) -> str:
    shown = ", ".join(str(int(i)) for i in indices[:_MAX_LISTED])
    more = f", ... ({len(indices)} in all)" if len(indices) > _MAX_LISTED else ""
    return f"[{shown}{more}]"


def _frozen_array(array: np.ndarray, copy: bool = True) -> np.ndarray:
    """A read-only C-contiguous version of `array`: copied when it is writeable (the caller
    may still hold it), unless `copy` is False (internal code that owns the array)."""
    if not array.flags.c_contiguous or (copy and array.flags.writeable):
        array = np.array(array, order="C")
    if array.flags.writeable:
        array.setflags(write=False)
    return array


def _scaled_jacobians(points: np.ndarray, cells: np.ndarray, cell_type: str) -> np.ndarray:
    """The scaled Jacobians the cell check tests, (m, q): at the corners of linear cells, at
    the corners and mid-edge nodes of cells with mid nodes (planar quads and hexahedra)."""
    if cell_type_info(cell_type).order == 1:
        return scaled_corner_jacobians(points, cells, cell_type)
    return node_jacobians(points, cells, cell_type, scaled=True)


def _check_name(name) -> None:
    if not isinstance(name, str):
        raise ParameterTypeError(f"expected a string, got {type(name).__name__} {name!r:.60}",
                                 field="name", value=name)


def _freeze_sets(sets: Mapping[str, np.ndarray] | None, what: str) -> Mapping[str, np.ndarray]:
    frozen = {}
    if sets is not None and not isinstance(sets, Mapping):
        raise MeshError(f"expected a mapping of set names to node or cell numbers, got "
                        f"{type(sets).__name__} {sets!r:.60}", field=what)
    for name, members in (sets or {}).items():
        if not isinstance(name, str) or not name:
            raise MeshError(f"set names must be non-empty strings, got {name!r}", field=what)
        try:
            members = np.asarray(members)
        except ValueError:  # ragged
            members = np.asarray(members, dtype=object)
        if members.size and not np.issubdtype(members.dtype, np.integer):
            raise MeshError(
                f"{what}[{name!r}]: expected integer indices, got dtype {members.dtype}"
            )
        if members.ndim != 1 and members.size:
            raise MeshError(f"{what}[{name!r}]: expected a flat sequence of numbers, got "
                            f"shape {members.shape}")
        frozen[name] = _frozen_array(sorted_unique(members.astype(np.intp, copy=False)))
    return MappingProxyType(frozen)


def _freeze_facet_sets(sets, what: str = "facet_sets") -> Mapping[str, np.ndarray]:
    """Facet sets as read-only (k, 2) intp arrays of (cell, local facet) rows, sorted, unique."""
    frozen = {}
    for name, members in (sets or {}).items():
        if not isinstance(name, str) or not name:
            raise MeshError(f"set names must be non-empty strings, got {name!r}", field=what)
        members = np.asarray(members)
        if members.size == 0:
            members = np.empty((0, 2), dtype=np.intp)
        if not np.issubdtype(members.dtype, np.integer) or members.ndim != 2 or (
                members.shape[1] != 2):
            raise MeshError(f"{what}[{name!r}]: expected (k, 2) integer rows of (cell, local "
                            f"facet), got shape {members.shape} and dtype {members.dtype}")
        members = members.astype(np.intp, copy=False)
        order = np.lexsort((members[:, 1], members[:, 0]))
        members = members[order]
        keep = np.ones(len(members), dtype=bool)
        keep[1:] = (members[1:] != members[:-1]).any(axis=1)
        frozen[name] = _frozen_array(members[keep], copy=False)
    return MappingProxyType(frozen)


def remap_facet_sets(facet_sets: Mapping[str, np.ndarray], cell_new_of_old: np.ndarray,
                     local_new_of_old: np.ndarray | None = None, *,
                     sort: bool = False) -> dict[str, np.ndarray]:
    """Facet sets after the cells are renumbered (and their local facets permuted).

    All the sets are mapped together; with `sort`, each is also sorted by row as a mesh
    stores it, all in one sort of ``(set index, new cell, local facet)`` keys.

    Parameters
    ----------
    facet_sets : mapping of str to (k, 2) int ndarray
        ``(cell, local facet)`` rows.
    cell_new_of_old : (m,) int ndarray
        The new number of each old cell.
    local_new_of_old : (f,) int ndarray, optional
        The new local number of each local facet (after a node permutation of
        every cell, e.g. :func:`stitchmesh.cells.mirrored_facets`).
    sort : bool
        Sort each set's rows.

    Returns
    -------
    dict of str to (k, 2) intp ndarray
        Read-only slices of one array.
    """
    if not facet_sets:
        return {}
    names = list(facet_sets)
    sizes = np.fromiter((len(facet_sets[name]) for name in names), dtype=np.int64,
                        count=len(names))
    rows = np.concatenate([np.asarray(facet_sets[name]).reshape(-1, 2) for name in names]
                          ).astype(np.int64)
    rows[:, 0] = np.take(np.asarray(cell_new_of_old), rows[:, 0])
    if local_new_of_old is not None:
        rows[:, 1] = np.take(np.asarray(local_new_of_old), rows[:, 1])
    if sort:
        locals_ = int(rows[:, 1].max(initial=0)) + 1
        span = (int(rows[:, 0].max(initial=0)) + 1) * locals_
        owner = np.repeat(np.arange(len(names), dtype=np.int64) * span, sizes)
        keys = np.sort(owner + rows[:, 0] * locals_ + rows[:, 1]) - owner
        rows = np.column_stack(np.divmod(keys, locals_))
    members = rows.astype(np.intp, copy=False)
    members.setflags(write=False)
    return dict(zip(names, split_at(members, np.cumsum(sizes)[:-1]), strict=True))


_PRECISION_GROWTH = 16.0
"""A transform that changes the largest coordinate by at most this factor keeps the
rounding errors within 4 bits of those of the mesh it transforms."""

@dataclass(frozen=True, eq=False)
class Boundary:
    """The boundary of a mesh: the facets that belong to exactly one cell.

    One record per mesh (:attr:`Mesh.boundary`), computed from the cells on
    first use, or handed to :meth:`Mesh.from_trusted` by code that knows it
    already (structured blocks, stitching, transforms). Every array is
    read-only.

    Attributes
    ----------
    facets : (f, k) intp ndarray
        Node numbers of each boundary facet, all of them, in the order of the
        cell type's ``facets`` table (outward orientation for hexahedron
        faces, the cell's own direction for quad edges): the corners first,
        then the mid-edge nodes and face centre of cells with mid nodes. For
        line cells, k = 1: the end nodes (nodes of one cell only).
    owners : (f,) intp ndarray
        The cell each facet belongs to.
    nodes : (b,) intp ndarray
        The distinct nodes of the facets, increasing.

    Notes
    -----
    The facets come in no particular order: a structured block lists them
    side by side, a stitched mesh in the order of its parts.
    """

    facets: np.ndarray
    owners: np.ndarray
    nodes: np.ndarray

    def __post_init__(self):
        for name in ("facets", "owners", "nodes"):
            array = np.asarray(getattr(self, name)).astype(np.intp, copy=False)
            object.__setattr__(self, name, _frozen_array(array, copy=False))

    @classmethod
    def of(cls, facets: np.ndarray, owners: np.ndarray, n: int) -> Boundary:
        """The record of `facets` and their `owners` in a mesh of `n` nodes."""
        on_boundary = np.zeros(n, dtype=bool)
        on_boundary[np.asarray(facets).ravel()] = True
        return cls(facets, owners, np.flatnonzero(on_boundary))

    def mirrored(self, facet_reversal: np.ndarray) -> Boundary:
        """The record after the cells were mirrored: each facet's nodes reordered by
        `facet_reversal` (the cell type's table), so that it faces outwards again."""
        return Boundary(np.ascontiguousarray(self.facets[:, facet_reversal]), self.owners,
                        self.nodes)


@dataclass(frozen=True, eq=False, repr=False)
class Mesh:
    """An immutable finite element mesh of one cell type.

    This is the paper's Ω = {n, m, K, M}: `points` is K, `cells` is M, and
    ``n``/``m`` are their lengths. Node and cell numbers are 0-based.

    Parameters
    ----------
    points : (n, dim) array_like of float
        Node coordinates, dim 1, 2 or 3.
    cells : (m, nu) array_like of int
        Node numbers of each cell, in VTK/meshio local order (see
        :mod:`stitchmesh.cells`).
    cell_type : str
        meshio's name of the cell type: ``"line"``, ``"quad"`` or
        ``"hexahedron"``, or one with mid-edge nodes: ``"line3"``, ``"quad8"``
        and ``"hexahedron20"`` (serendipity), ``"quad9"`` and
        ``"hexahedron27"`` (Lagrange, with face and cell centres).
    node_sets, cell_sets : mapping of str to array_like of int, optional
        Named groups of node or cell numbers (e.g. ``"bottom"``, ``"notch"``).
        Stored sorted and without repetitions.
    name : str, optional
        A label used in reports and error messages.
    facet_sets : mapping of str to (k, 2) array_like of int, optional
        Named groups of boundary facets (edges of quads, faces of hexahedra,
        end points of lines), each row ``(cell, local facet)`` with the local
        facet numbered as in ``cell_type_info(cell_type).facets``. Stored
        sorted by row and without repetitions. Cell-local, so they survive
        node renumbering unchanged; cell renumbering and stitching remap the
        cells, mirroring permutes the local facets. The shapes name their
        sides both as facet sets and as node sets (the nodes of those facets).

    Raises
    ------
    ValueError
        On a wrong shape or dtype, a node number out of range, a node that no
        cell uses, a non-finite coordinate, or a degenerate or inverted cell
        (quads in the plane and hexahedra must have positive Jacobians at
        every corner). The message names the offending value.

        Cells with mid nodes in the plane (quads) or in space (hexahedra) are
        checked on their curved (isoparametric) map: its scaled Jacobian must
        be positive at every corner and every mid-edge node. This orients the
        cell by its corners and also rejects mid nodes that are too far from
        the middle of their edge (a mid node at a quarter of a straight edge
        makes the Jacobian at the nearer corner zero) or too far off it
        sideways (the edge folds). The check samples the nodes, so it is
        necessary but not sufficient: a serendipity cell whose mid node is
        pushed toward the opposite side passes until it reaches it (the
        shapes never make such cells). Lines, and quads in 3D space, are only
        checked for zero-length edges (edge halves for ``line3``/``quad8``/``quad9``).

    Notes
    -----
    Every array is read-only; the transforms (`translated`, `rotated`,
    `mirrored`, `scaled`) return new meshes.
    """

    points: np.ndarray
    cells: np.ndarray
    cell_type: str
    node_sets: Mapping[str, np.ndarray] = field(default_factory=dict)
    cell_sets: Mapping[str, np.ndarray] = field(default_factory=dict)
    name: str = ""
    facet_sets: Mapping[str, np.ndarray] = field(default_factory=dict)
    # the Boundary record: computed by the boundary property on first use, or handed
    # to from_trusted by whoever built the mesh knowing it
    _boundary: Boundary | None = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self):
        self._set_fields(self.points, self.cells, self.cell_type)
        self.validate()

    # -- construction -----------------------------------------------------------------
    def _set_fields(self, points, cells, cell_type, copy=True, frozen_sets=False):
        info = cell_type_info(cell_type)
        points = np.asarray(points)
        if points.dtype.kind not in "fiu":  # floats or integers
            raise MeshError(f"expected a float array, got dtype {points.dtype}", field="points")
        points = points.astype(np.float64, copy=False)
        if points.ndim != 2 or not 1 <= points.shape[1] <= 3:
            raise MeshError(
                f"expected shape (n, dim) with dim 1, 2 or 3, got {points.shape}",
                field="points"
            )
        cells = np.asarray(cells)
        if cells.size and cells.dtype.kind not in "iu":
            raise MeshError(f"expected an integer array, got dtype {cells.dtype}", field="cells")
        cells = cells.astype(np.intp, copy=False)
        if cells.ndim != 2 or cells.shape[1] != info.nodes_per_cell:
            raise MeshError(
                f"expected shape (m, {info.nodes_per_cell}) for {cell_type!r}, "
                f"got {cells.shape}",
                field="cells"
            )
        _check_name(self.name)
        object.__setattr__(self, "points", _frozen_array(points, copy))
        object.__setattr__(self, "cells", _frozen_array(cells, copy))
        if frozen_sets:  # the arrays of other meshes' sets: stored as they are
            for kind in ("node_sets", "cell_sets", "facet_sets"):
                object.__setattr__(self, kind, MappingProxyType(dict(getattr(self, kind))))
            return
        object.__setattr__(self, "node_sets", _freeze_sets(self.node_sets, "node_sets"))
        object.__setattr__(self, "cell_sets", _freeze_sets(self.cell_sets, "cell_sets"))
        object.__setattr__(self, "facet_sets", _freeze_facet_sets(self.facet_sets))

    @classmethod
    def from_trusted(cls, points, cells, cell_type, node_sets=None, cell_sets=None, name="",
                 boundary=None, facet_sets=None, frozen_sets=False):
        """Build without checks, from arrays the caller owns and has made valid.

        `boundary` is the mesh's :class:`Boundary` when the caller knows it
        (structured blocks, stitched parts); otherwise it is computed on first
        use. With `frozen_sets`, every set's array is already one that a mesh
        stores (taken from another mesh's sets: sorted, unique, read-only, intp)
        and is kept as it is. Callers that did not check the arrays call
        :meth:`validate`.
        """
        if boundary is not None and not isinstance(boundary, Boundary):
            raise TypeError(f"boundary: expected a Boundary record, got {type(boundary).__name__}")
        mesh = object.__new__(cls)
        object.__setattr__(mesh, "cell_type", cell_type)
        object.__setattr__(mesh, "node_sets", node_sets or {})
        object.__setattr__(mesh, "cell_sets", cell_sets or {})
        object.__setattr__(mesh, "name", name)
        object.__setattr__(mesh, "_boundary", boundary)
        object.__setattr__(mesh, "facet_sets", facet_sets or {})
        mesh._set_fields(points, cells, cell_type, copy=False, frozen_sets=frozen_sets)
        return mesh

    @property
    def boundary(self) -> Boundary:
        """The facets that belong to one cell, their owners and their nodes (read-only)."""
        if self._boundary is None:
            facets, owners = find_boundary_facets(self.cells, self.cell_type, self.n)
            object.__setattr__(self, "_boundary", Boundary.of(facets, owners, self.n))
        return self._boundary

    def validate(self) -> None:
        """Check every invariant of the representation; raise :class:`MeshError` if one fails."""
        info = cell_type_info(self.cell_type)
        points, cells = self.points, self.cells
        n, dim = points.shape
        if n == 0 or len(cells) == 0:
            raise MeshError(f"mesh {self.name!r}: expected at least one node and one cell, "
                            f"got n={n}, m={len(cells)}")
        if dim < info.dim:
            raise MeshError(
                f"{self.cell_type!r} cells need dim >= {info.dim}, got dim {dim}",
                field="points"
            )
        bad = np.flatnonzero(~np.isfinite(points).all(axis=1))
        if bad.size:
            raise MeshError(f"non-finite coordinates at nodes {_listing(bad)}", field="points")
        bad = np.flatnonzero((np.abs(points) > MAX_COORDINATE).any(axis=1))
        if bad.size:
            raise MeshError(f"coordinates beyond {MAX_COORDINATE:g} in magnitude at nodes "
                            f"{_listing(bad)}: distances and areas would overflow; use "
                            "another unit of length", field="points")
        out = np.flatnonzero(((cells < 0) | (cells >= n)).any(axis=1))
        if out.size:
            raise MeshError(
                f"node numbers must be in [0, {n}), cells {_listing(out)} are not",
                field="cells"
            )
        used = np.zeros(n, dtype=bool)
        used[cells.ravel()] = True
        if not used.all():
            raise MeshError(f"nodes {_listing(np.flatnonzero(~used))} belong to no cell",
                            field="points")
        self._check_sets()
        self._check_cell_geometry()

    def _check_sets(self) -> None:
        info = cell_type_info(self.cell_type)
        n, cells = self.n, self.cells
        for what, sets, size in (("node_sets", self.node_sets, n),
                                 ("cell_sets", self.cell_sets, len(cells))):
            for set_name, members in sets.items():
                if members.size and (members[0] < 0 or members[-1] >= size):
                    raise MeshError(
                        f"{what}[{set_name!r}]: indices must be in [0, {size}), "
                        f"got range [{members[0]}, {members[-1]}]"
                    )
        facets = len(info.facets)
        for set_name, rows in self.facet_sets.items():
            bad = np.flatnonzero((rows[:, 0] < 0) | (rows[:, 0] >= len(cells)) |
                                 (rows[:, 1] < 0) | (rows[:, 1] >= facets))
            if bad.size:
                raise MeshError(
                    f"facet_sets[{set_name!r}]: rows must be (cell in [0, {len(cells)}), local "
                    f"facet in [0, {facets})), rows {_listing(bad)} are not"
                )

    def _check_cell_geometry(self) -> None:
        ctype = self.cell_type
        info = cell_type_info(ctype)
        if info.dim >= 2 and self.dim == info.dim:
            scaled = _scaled_jacobians(self.points, self.cells, ctype)
            where = ("corner Jacobian" if info.order == 1
                     else "Jacobian at a corner or mid-edge node")
            bad = np.flatnonzero((scaled <= MIN_SCALED_JACOBIAN).any(axis=1))
            if bad.size:
                inverted = np.flatnonzero((scaled < -MIN_SCALED_JACOBIAN).any(axis=1))
                kind = "inverted" if inverted.size else "degenerate"
                hint = "" if info.order == 1 else (
                    ", and that the mid nodes lie near the middles of their edges")
                raise MeshError(
                    f"{bad.size} {kind} {ctype} cell(s) with a non-positive {where}, "
                    f"cells {_listing(bad)} (check the vertices and parameters{hint})",
                    field="cells"
                )
        else:
            segments = info.segments
            ends = self.points[self.cells[:, segments]]
            length = np.linalg.norm(ends[:, :, 1] - ends[:, :, 0], axis=-1)
            extent = np.ptp(self.points, axis=0).max()
            bad = np.flatnonzero((length <= MIN_SCALED_JACOBIAN * max(extent, 1e-300)).any(axis=1))
            if bad.size:
                what = "edge" if info.order == 1 else "edge half (corner to mid node)"
                raise MeshError(
                    f"{bad.size} degenerate {ctype} cell(s) with a zero-length {what}, "
                    f"cells {_listing(bad)}",
                    field="cells"
                )

    # -- the set Ω --------------------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of nodes."""
        return len(self.points)

    @property
    def m(self) -> int:
        """Number of cells (finite elements)."""
        return len(self.cells)

    @property
    def dim(self) -> int:
        """Dimension of the space the nodes live in."""
        return self.points.shape[1]

    @property
    def nodes_per_cell(self) -> int:
        """Number of nodes of each cell (the paper's ``nu``)."""
        return self.cells.shape[1]

    @property
    def bounding_box(self) -> tuple[np.ndarray, np.ndarray]:
        """The lower and upper corners, two (dim,) float arrays."""
        return column_bounds(self.points)

    def __repr__(self) -> str:
        label = f" {self.name!r}" if self.name else ""
        return (
            f"<Mesh{label}: n={self.n}, m={self.m}, {self.cell_type}, dim={self.dim}, "
            f"node_sets={sorted(self.node_sets)}, cell_sets={sorted(self.cell_sets)}>"
        )

    # -- transforms -------------------------------------------------------------------
    def _with_points(self, points: np.ndarray, field: str, flip: bool = False,
                     uniform: bool = True) -> Mesh:
        """The transformed copy, checked: finite points and cells that stay valid.

        Rounding can break a valid mesh: a translation far larger than the mesh
        merges its nodes, a scaling overflows to infinity or underflows to 0.
        The cells are checked again unless the transform is `uniform` (a
        rigid motion or a uniform scaling) and the largest coordinate changes
        by at most a factor :data:`_PRECISION_GROWTH`. The error names the
        transform's parameter `field`.
        """
        bad = np.flatnonzero(~(np.abs(points) <= MAX_COORDINATE).all(axis=1))
        if bad.size:
            raise ParameterError(f"the transformed mesh has coordinates beyond "
                                 f"{MAX_COORDINATE:g} in magnitude (or not finite) at nodes "
                                 f"{_listing(bad)}", field=field)
        mesh = self._unchecked_with_points(points, flip)
        before, after = np.abs(self.points).max(), np.abs(points).max()
        if (uniform and before / _PRECISION_GROWTH <= after <= _PRECISION_GROWTH * before
                and after > _PRECISION_GROWTH * np.finfo(float).tiny):
            return mesh  # rounding errors grew by at most 4 bits: the cells stay valid
        try:
            mesh._check_cell_geometry()
        except MeshError as error:
            raise ParameterError(f"the transformed mesh is invalid in floating point (its "
                                 f"coordinates lose the precision of its cells): "
                                 f"{error.detail}", field=field) from None
        return mesh

    def _unchecked_with_points(self, points: np.ndarray, flip: bool = False) -> Mesh:
        cells, boundary = self.cells, self._boundary
        facet_sets = dict(self.facet_sets)
        if flip:
            info = cell_type_info(self.cell_type)
            cells = cells[:, info.mirror]
            facet_sets = remap_facet_sets(facet_sets, np.arange(self.m),
                                          mirrored_facets(self.cell_type))
            if boundary is not None:  # reversed facets face outwards again
                boundary = boundary.mirrored(info.facet_reversal)
        return Mesh.from_trusted(points, cells, self.cell_type, self.node_sets, self.cell_sets,
                                 self.name, boundary, facet_sets, frozen_sets=not flip)

    def with_name(self, name: str) -> Mesh:
        """A copy labelled `name` (the arrays are shared, being read-only).

        A subarea's cells form a cell set named after it; if this mesh has a
        cell set of its current name holding every cell, that set is renamed
        too, so that ``box.mirrored("y").with_name("box 2")`` is a subarea of
        its own once stitched.
        """
        cell_sets = dict(self.cell_sets)
        _check_name(name)
        own = cell_sets.get(self.name)
        if name != self.name and own is not None and len(own) == self.m:
            cell_sets[name] = cell_sets.pop(self.name)
        return Mesh.from_trusted(self.points, self.cells, self.cell_type, self.node_sets,
                                 cell_sets, name, self._boundary, self.facet_sets,
                                 frozen_sets=True)

    def with_sets(self, node_sets=None, cell_sets=None, facet_sets=None, *,
                  replace: bool = False) -> Mesh:
        """A copy with `node_sets`, `cell_sets` and `facet_sets` added (or replacing sets
        of the same name).

        With ``replace=True`` each mapping given replaces all the sets of its
        kind (a kind given as None is kept). Points, cells and the boundary are
        shared; only the sets are checked.
        """
        if replace:
            nodes = self.node_sets if node_sets is None else node_sets
            cells = self.cell_sets if cell_sets is None else cell_sets
            facets = self.facet_sets if facet_sets is None else facet_sets
        else:
            nodes = {**self.node_sets, **(node_sets or {})}
            cells = {**self.cell_sets, **(cell_sets or {})}
            facets = {**self.facet_sets, **(facet_sets or {})}
        mesh = Mesh.from_trusted(self.points, self.cells, self.cell_type, dict(nodes), dict(cells),
                             self.name, self._boundary, dict(facets))
        mesh._check_sets()
        return mesh

    def translated(self, vector) -> Mesh:
        """A copy moved by `vector`, a (dim,) sequence of floats."""
        vector = _vector(vector, self.dim, "vector")
        with np.errstate(over="ignore", invalid="ignore"):
            points = self.points + vector
        return self._with_points(points, "vector")

    def translated_points(self, vectors) -> np.ndarray:
        """The points of the copies moved by each of `vectors`, a (k, dim) array of floats:
        (k, n, dim) floats, made and checked in one step, the points of
        ``[self.translated(v) for v in vectors]`` (raising its error for the first copy
        it refuses). The copies share the mesh's cells, sets and boundary."""
        vectors = _numbers(vectors, "vector")
        if vectors.ndim != 2 or vectors.shape[1] != self.dim or not np.isfinite(vectors).all():
            raise ParameterError(f"expected (k, {self.dim}) finite numbers, got shape "
                                 f"{vectors.shape}", field="vector")
        with np.errstate(over="ignore", invalid="ignore"):
            points = self.points[None] + vectors[:, None]
        after = np.abs(points).max(axis=(1, 2))
        before = np.abs(self.points).max()
        within = after <= MAX_COORDINATE
        # the copies whose rounding errors grew by at most 4 bits need no check (as in
        # translated); the cells of the others are checked all at once
        plain = (within & (before / _PRECISION_GROWTH <= after)
                 & (after <= _PRECISION_GROWTH * before)
                 & (after > _PRECISION_GROWTH * np.finfo(float).tiny))
        info = cell_type_info(self.cell_type)
        checked = np.flatnonzero(within & ~plain)
        if len(checked) and info.dim >= 2 and self.dim == info.dim:
            cells = (self.cells[None] + (self.n * np.arange(len(checked)))[:, None, None])
            scaled = _scaled_jacobians(points[checked].reshape(-1, self.dim),
                                       cells.reshape(-1, self.cells.shape[1]), self.cell_type)
            valid = ~(scaled <= MIN_SCALED_JACOBIAN).any(axis=1).reshape(len(checked), -1)
            plain[checked[valid.all(axis=1)]] = True
        for k in np.flatnonzero(~plain):  # the others by translated: it names the fault
            points[k] = self.translated(vectors[k]).points
        return points

    def scaled(self, factor, center=None) -> Mesh:
        """A copy scaled by `factor` about `center` (default the origin).

        `factor` is a number or one number per axis; a negative product of the
        factors reflects the mesh, and the cells are reordered to stay
        positively oriented.
        """
        factor = _numbers(factor, "factor")
        if factor.ndim > 1 or factor.size not in (1, self.dim):
            raise ParameterError(f"expected a number or {self.dim} numbers, got "
                                 f"{factor.tolist()}", field="factor")
        factor = np.broadcast_to(factor, (self.dim,))
        if not np.isfinite(factor).all() or (factor == 0).any():
            raise ParameterError(f"expected finite non-zero numbers, got {factor.tolist()}",
                                 field="factor")
        center = np.zeros(self.dim) if center is None else _vector(center, self.dim, "center")
        with np.errstate(over="ignore", under="ignore", invalid="ignore"):
            points = (self.points - center) * factor + center
        return self._with_points(points, "factor", flip=bool(np.prod(np.sign(factor)) < 0),
                                 uniform=bool((np.abs(factor) == np.abs(factor[0])).all()))

    def rotated(self, angle: float, axis="z", center=None) -> Mesh:
        """A copy rotated by `angle` degrees about `axis` through `center`.

        In 2D the rotation is in the plane (counter-clockwise for a positive
        angle) and `axis` is ignored. In 3D, `axis` is ``"x"``, ``"y"``, ``"z"``
        or a (3,) vector (right-hand rule).
        """
        theta = np.deg2rad(finite_number(angle, "angle"))
        c, s = np.cos(theta), np.sin(theta)
        if self.dim == 1:
            raise ParameterError("a mesh in 1D space cannot be rotated", field="rotated")
        if self.dim == 2:
            matrix = np.array([[c, -s], [s, c]])
        else:
            u = _axis_vector(axis, "axis")
            ux = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
            matrix = c * np.eye(3) + s * ux + (1 - c) * np.outer(u, u)
        center = np.zeros(self.dim) if center is None else _vector(center, self.dim, "center")
        return self._with_points((self.points - center) @ matrix.T + center, "angle")

    def mirrored(self, axis="x", point=None) -> Mesh:
        """A copy reflected in the plane (line in 2D) through `point` normal to `axis`.

        `axis` is ``"x"``, ``"y"``, ``"z"`` or a normal vector. The cells are
        reordered so that they stay positively oriented.
        """
        normal = _axis_vector(axis, "axis", self.dim)
        point = np.zeros(self.dim) if point is None else _vector(point, self.dim, "point")
        distance = (self.points - point) @ normal
        return self._with_points(self.points - 2 * distance[:, None] * normal, "axis",
                                 flip=True)


def _numbers(value, name: str) -> np.ndarray:
    """`value` as a float array; strings, None and ragged lists are a ParameterTypeError."""
    try:
        array = np.asarray(value)
    except ValueError:  # ragged
        array = np.asarray(value, dtype=object)
    if array.dtype.kind not in "iuf":
        raise ParameterTypeError(f"expected numbers, got {value!r:.80}", field=name,
                                 value=value)
    return array.astype(float)


def _vector(value, dim: int, name: str) -> np.ndarray:
    array = _numbers(value, name)
    if array.shape != (dim,) or not np.isfinite(array).all():
        raise ParameterError(f"expected {dim} finite numbers, got {value!r}", field=name)
    return array


def _axis_vector(axis, name: str, dim: int = 3) -> np.ndarray:
    if isinstance(axis, str):
        index = "xyz".find(axis.lower())
        if len(axis) != 1 or index < 0 or index >= dim:
            raise ParameterError(
                f"expected one of {list('xyz'[:dim])} or a vector, got {axis!r}",
                field=name
            )
        vector = np.zeros(dim)
        vector[index] = 1.0
        return vector
    vector = _vector(axis, dim, name)
    norm = np.linalg.norm(vector)
    if norm == 0:
        raise ParameterError(f"expected a non-zero vector, got {axis!r}", field=name)
    return vector / norm


def mesh_argument(value, field: str) -> Mesh:
    """`value` if it is a :class:`Mesh`, else a ParameterTypeError naming `field`."""
    if not isinstance(value, Mesh):
        raise ParameterTypeError(f"expected a stitchmesh.Mesh, got {type_name(value)}",
                                 field=field, value=None if value is None else repr(value)[:80])
    return value
