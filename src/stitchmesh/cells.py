"""Tables of the supported cell types: local node order, edges, faces, shape functions.

Node orders are those of VTK and meshio (for the linear cells, and for
``line3``, ``quad8`` and ``quad9``, also Gmsh's; meshio converts the
hexahedra with intermediate nodes to and from Gmsh's order). Each table uses
local (0-based) node indices. The corner nodes always come first, in the order
of the linear cell of the same shape, then the mid-edge nodes in the order of
the edges, then (Lagrange cells) the face centres and the cell centre.

Line (``line``) and quadratic line (``line3``, VTK_QUADRATIC_EDGE)::

    0 ----- 1          0 -- 2 -- 1

Quadrilateral (``quad``), counter-clockwise in the (x, y) plane, and its
serendipity (``quad8``, VTK_QUADRATIC_QUAD) and Lagrange (``quad9``,
VTK_BIQUADRATIC_QUAD) versions::

    3 ----- 2          3 -- 6 -- 2
    |       |          |         |
    |       |          7    8    5      (8: quad9 only)
    0 ----- 1          |         |
                       0 -- 4 -- 1

Hexahedron (``hexahedron``), bottom face 0-1-2-3 counter-clockwise seen from
above, top face 4-5-6-7 above it::

        7 ------- 6
       /|        /|
      4 ------- 5 |
      | 3 ------|-2
      |/        |/
      0 ------- 1

Its serendipity version ``hexahedron20`` (VTK_QUADRATIC_HEXAHEDRON) adds the
mid-edge nodes 8-11 on the bottom edges 0-1, 1-2, 2-3, 3-0, 12-15 on the top
edges 4-5, 5-6, 6-7, 7-4 and 16-19 on the vertical edges 0-4, 1-5, 2-6, 3-7::

        7 --14--- 6
      15|       13|
      / 19     /  18
     4 --12--- 5   |
     |   3 --10|-- 2
    16  /     17  /
     | 11      | 9
     0 ---8--- 1

The Lagrange version ``hexahedron27`` (VTK_TRIQUADRATIC_HEXAHEDRON) adds the
face centres 20 (x = 0), 21 (x = 1), 22 (y = 0), 23 (y = 1), 24 (z = 0),
25 (z = 1) and the cell centre 26 (VTK's order; Gmsh's differs).

Faces are listed with their corner nodes counter-clockwise seen from outside
the cell, so that the face normal by the right-hand rule points outwards, then
their mid-edge nodes (the mid node of the side from corner k to corner k + 1 in
position ``4 + k``) and, for ``hexahedron27``, the face centre last. Edges of a
``quad8``/``quad9`` facet are ``[start, end, mid]``, as VTK lists them.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import cache

import numpy as np

from .errors import ParameterError

__all__ = [
    "CELL_TYPES",
    "FACET_TYPES",
    "QUADRATIC_TYPES",
    "CellType",
    "cell_type_info",
    "facet_keys",
    "facet_nodes",
    "find_boundary_facets",
    "local_facet_numbers",
    "mirrored_facets",
    "shape_functions",
    "shape_gradients",
]


@dataclass(frozen=True)
class CellType:
    """Static description of one cell type.

    Attributes
    ----------
    name : str
        meshio's name of the type.
    dim : int
        Topological dimension (1, 2 or 3).
    order : int
        Polynomial order of the geometry: 1 for the linear cells, 2 for cells
        with mid-edge nodes.
    linear : str
        Name of the linear cell with the same corners (itself when linear).
    corners : int
        Number of corner nodes; they are the first nodes of the cell.
    reference : (nu, dim) float ndarray
        Reference coordinates of the nodes, in [0, 1]^dim (VTK's parametric
        coordinates).
    edges : (n_edges, 2) int ndarray
        Local corner pairs of the edges (the straight edges of the linear cell).
    edge_nodes : (n_edges, 2 + order - 1) int ndarray
        The edges with their mid nodes: ``[start, end]`` or ``[start, end, mid]``.
    faces : (n_faces, k) int ndarray
        Local nodes of the faces of a 3D cell (empty for lower dimensions):
        corners counter-clockwise seen from outside, then mid-edge nodes, then
        the centre (``k`` is 4, 8 or 9).
    facets : (n_facets, k) int ndarray
        The (dim - 1)-dimensional sides with all their nodes: the end nodes of
        a line, the edges of a quad (``edge_nodes``), the faces of a
        hexahedron. Their first ``facet_corners`` columns are corners.
    facet_reversal : (k,) int ndarray
        Column permutation of a facet that reverses its orientation and keeps
        every mid node on its side (``[1, 0, 2]`` for a quadratic edge).
    mirror : (nu,) int ndarray
        A node permutation that reverses the orientation of the cell (a swap
        of the first two reference axes; the reversal of a line); applied
        after a reflection it makes the cell positively oriented again. Mid
        nodes stay on their edges and faces.
    """

    name: str
    dim: int
    order: int
    linear: str
    corners: int
    reference: np.ndarray
    edges: np.ndarray
    edge_nodes: np.ndarray
    faces: np.ndarray
    facets: np.ndarray
    facet_reversal: np.ndarray
    mirror: np.ndarray

    @property
    def nodes_per_cell(self) -> int:
        """Number of nodes of one cell (the paper's ``nu``)."""
        return len(self.reference)

    @property
    def facet_corners(self) -> int:
        """Number of corner nodes of a facet (1, 2 or 4): its first columns."""
        return {1: 1, 2: 2, 3: 4}[self.dim]

    @property
    def segments(self) -> np.ndarray:
        """(s, 2) int ndarray: local node pairs of the straight pieces of the edges.

        The edges themselves for linear cells; for cells with mid nodes, the
        two halves ``[start, mid]`` and ``[mid, end]`` of every edge, in order
        along it.
        """
        return _segments(self.edge_nodes)

    @property
    def facet_segments(self) -> np.ndarray:
        """(s, 2) int ndarray: pieces of a facet's rim, as pairs of facet columns.

        Consecutive nodes around the facet's boundary, in its orientation
        (``[[0, 1]]`` for a linear edge, ``[[0, 2], [2, 1]]`` for a quadratic
        one, eight half sides for a ``hexahedron20`` face). Empty for lines.
        """
        return _facet_segments(self.dim, self.order)

    @property
    def outline(self) -> np.ndarray:
        """(k,) int ndarray: the nodes around a 2D cell (along a line), in order.

        Corners and mid-edge nodes alternate counter-clockwise around a quad
        (``[0, 4, 1, 5, 2, 6, 3, 7]`` for ``quad8`` and ``quad9``; the centre is
        not on it), so that ``points[cells[:, outline]]`` are polygons that
        follow the curved sides; along a line, ``[0, 2, 1]`` for ``line3``.
        Empty for hexahedra (use the faces and ``facet_segments``).
        """
        if self.dim == 3:
            return _table(np.empty(0))
        return _table(self.segments[:, 0] if self.dim == 2 else [*self.segments[:, 0], 1])

    @property
    def is_serendipity(self) -> bool:
        """True for ``quad8`` and ``hexahedron20`` (mid-edge nodes, no centres)."""
        return self.name in ("quad8", "hexahedron20")


def _table(rows) -> np.ndarray:
    array = np.array(rows, dtype=np.intp)
    array.setflags(write=False)
    return array


def _frozen(rows) -> np.ndarray:
    array = np.array(rows, dtype=float)
    array.setflags(write=False)
    return array


def _segments(edge_nodes: np.ndarray) -> np.ndarray:
    if edge_nodes.shape[1] == 2:
        return edge_nodes
    halves = np.stack([edge_nodes[:, [0, 2]], edge_nodes[:, [2, 1]]], axis=1)
    return _table(halves.reshape(-1, 2))


def _facet_segments(dim: int, order: int) -> np.ndarray:
    if dim == 1:
        return _table(np.empty((0, 2)))
    if dim == 2:
        return _table([[0, 1]] if order == 1 else [[0, 2], [2, 1]])
    ring = np.arange(4)
    if order == 1:
        return _table(np.stack([ring, np.roll(ring, -1)], axis=1))
    around = np.stack([ring, 4 + ring], axis=1).ravel()  # corner, mid, corner, mid, ...
    return _table(np.stack([around, np.roll(around, -1)], axis=1))


_EMPTY_FACES = _table(np.empty((0, 4)))

# -- lines ---------------------------------------------------------------------------
_LINE = CellType(
    name="line", dim=1, order=1, linear="line", corners=2,
    reference=_frozen([[0.0], [1.0]]),
    edges=_table([[0, 1]]),
    edge_nodes=_table([[0, 1]]),
    faces=_EMPTY_FACES,
    facets=_table([[0], [1]]),
    facet_reversal=_table([0]),
    mirror=_table([1, 0]),
)

_LINE3 = CellType(
    name="line3", dim=1, order=2, linear="line", corners=2,
    reference=_frozen([[0.0], [1.0], [0.5]]),
    edges=_table([[0, 1]]),
    edge_nodes=_table([[0, 1, 2]]),
    faces=_EMPTY_FACES,
    facets=_table([[0], [1]]),
    facet_reversal=_table([0]),
    mirror=_table([1, 0, 2]),
)

# -- quadrilaterals ---------------------------------------------------------------------
_QUAD_EDGES = _table([[0, 1], [1, 2], [2, 3], [3, 0]])
_QUAD = CellType(
    name="quad", dim=2, order=1, linear="quad", corners=4,
    reference=_frozen([[0, 0], [1, 0], [1, 1], [0, 1]]),
    edges=_QUAD_EDGES,
    edge_nodes=_QUAD_EDGES,
    faces=_EMPTY_FACES,
    facets=_QUAD_EDGES,
    facet_reversal=_table([1, 0]),
    mirror=_table([0, 3, 2, 1]),
)

_QUAD_EDGE_NODES = _table([[0, 1, 4], [1, 2, 5], [2, 3, 6], [3, 0, 7]])
_QUAD8_REFERENCE = [[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0], [1, 0.5], [0.5, 1], [0, 0.5]]
_QUAD8 = CellType(
    name="quad8", dim=2, order=2, linear="quad", corners=4,
    reference=_frozen(_QUAD8_REFERENCE),
    edges=_QUAD_EDGES,
    edge_nodes=_QUAD_EDGE_NODES,
    faces=_EMPTY_FACES,
    facets=_QUAD_EDGE_NODES,
    facet_reversal=_table([1, 0, 2]),
    mirror=_table([0, 3, 2, 1, 7, 6, 5, 4]),
)
_QUAD9 = CellType(
    name="quad9", dim=2, order=2, linear="quad", corners=4,
    reference=_frozen([*_QUAD8_REFERENCE, [0.5, 0.5]]),
    edges=_QUAD_EDGES,
    edge_nodes=_QUAD_EDGE_NODES,
    faces=_EMPTY_FACES,
    facets=_QUAD_EDGE_NODES,
    facet_reversal=_table([1, 0, 2]),
    mirror=_table([0, 3, 2, 1, 7, 6, 5, 4, 8]),
)

# -- hexahedra --------------------------------------------------------------------------
_HEX_FACES = _table(
    [
        [0, 3, 2, 1],  # z = 0
        [4, 5, 6, 7],  # z = 1
        [0, 1, 5, 4],  # y = 0
        [2, 3, 7, 6],  # y = 1
        [0, 4, 7, 3],  # x = 0
        [1, 2, 6, 5],  # x = 1
    ]
)
_HEX_EDGES = _table(
    [[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4],
     [0, 4], [1, 5], [2, 6], [3, 7]]
)
_HEX_REFERENCE = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0],
                  [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]]
_HEX = CellType(
    name="hexahedron", dim=3, order=1, linear="hexahedron", corners=8,
    reference=_frozen(_HEX_REFERENCE),
    edges=_HEX_EDGES,
    edge_nodes=_HEX_EDGES,
    faces=_HEX_FACES,
    facets=_HEX_FACES,
    facet_reversal=_table([3, 2, 1, 0]),
    mirror=_table([0, 3, 2, 1, 4, 7, 6, 5]),
)

_HEX20_REFERENCE = [
    *_HEX_REFERENCE,
    [0.5, 0, 0], [1, 0.5, 0], [0.5, 1, 0], [0, 0.5, 0],  # 8-11: bottom edges
    [0.5, 0, 1], [1, 0.5, 1], [0.5, 1, 1], [0, 0.5, 1],  # 12-15: top edges
    [0, 0, 0.5], [1, 0, 0.5], [1, 1, 0.5], [0, 1, 0.5],  # 16-19: vertical edges
]
_HEX_EDGE_NODES = _table(np.column_stack([_HEX_EDGES, np.arange(8, 20)]))
_HEX20_FACES = _table(
    [
        [0, 3, 2, 1, 11, 10, 9, 8],  # z = 0
        [4, 5, 6, 7, 12, 13, 14, 15],  # z = 1
        [0, 1, 5, 4, 8, 17, 12, 16],  # y = 0
        [2, 3, 7, 6, 10, 19, 14, 18],  # y = 1
        [0, 4, 7, 3, 16, 15, 19, 11],  # x = 0
        [1, 2, 6, 5, 9, 18, 13, 17],  # x = 1
    ]
)
_HEX20 = CellType(
    name="hexahedron20", dim=3, order=2, linear="hexahedron", corners=8,
    reference=_frozen(_HEX20_REFERENCE),
    edges=_HEX_EDGES,
    edge_nodes=_HEX_EDGE_NODES,
    faces=_HEX20_FACES,
    facets=_HEX20_FACES,
    facet_reversal=_table([3, 2, 1, 0, 6, 5, 4, 7]),
    mirror=_table([0, 3, 2, 1, 4, 7, 6, 5, 11, 10, 9, 8, 15, 14, 13, 12, 16, 19, 18, 17]),
)

_HEX27_FACES = _table(np.column_stack([_HEX20_FACES, [24, 25, 22, 23, 20, 21]]))
_HEX27 = CellType(
    name="hexahedron27", dim=3, order=2, linear="hexahedron", corners=8,
    reference=_frozen([
        *_HEX20_REFERENCE,
        [0, 0.5, 0.5], [1, 0.5, 0.5], [0.5, 0, 0.5], [0.5, 1, 0.5],  # 20-23: x, y faces
        [0.5, 0.5, 0], [0.5, 0.5, 1],  # 24, 25: z faces
        [0.5, 0.5, 0.5],  # 26: centre
    ]),
    edges=_HEX_EDGES,
    edge_nodes=_HEX_EDGE_NODES,
    faces=_HEX27_FACES,
    facets=_HEX27_FACES,
    facet_reversal=_table([3, 2, 1, 0, 6, 5, 4, 7, 8]),
    mirror=_table([0, 3, 2, 1, 4, 7, 6, 5, 11, 10, 9, 8, 15, 14, 13, 12, 16, 19, 18, 17,
                   22, 23, 20, 21, 24, 25, 26]),
)

CELL_TYPES: dict[str, CellType] = {
    c.name: c for c in (_LINE, _QUAD, _HEX, _LINE3, _QUAD8, _QUAD9, _HEX20, _HEX27)
}
"""The supported cell types by meshio name."""

FACET_TYPES: dict[str, str] = {
    "quad": "line", "quad8": "line3", "quad9": "line3",
    "hexahedron": "quad", "hexahedron20": "quad8", "hexahedron27": "quad9",
}
"""The cell type of the facets (``CellType.facets`` columns in that type's node order)."""

QUADRATIC_TYPES: dict[tuple[str, bool], str] = {
    ("line", False): "line3", ("line", True): "line3",
    ("quad", False): "quad9", ("quad", True): "quad8",
    ("hexahedron", False): "hexahedron27", ("hexahedron", True): "hexahedron20",
}
"""The order-2 type of each linear type, Lagrange (``False``) or serendipity (``True``)."""


def cell_type_info(name: str) -> CellType:
    """Return the table of cell type `name`.

    Raises
    ------
    ValueError
        If the type is not supported.
    """
    try:
        return CELL_TYPES[name]
    except KeyError:
        raise ParameterError(
            f"expected one of {sorted(CELL_TYPES)}, got {name!r}", field="cell_type"
        ) from None


# -- shape functions ----------------------------------------------------------------------
@cache
def _basis(name: str) -> tuple[np.ndarray, np.ndarray]:
    """Monomial exponents (p, dim) and coefficients (p, nu) of the nodal basis of `name`.

    The basis spans the monomials ``x^a y^b z^c`` with exponents in {0, 1}
    (linear cells), in {0, 1, 2} (``line3``, Lagrange cells) or in {0, 1, 2}
    with at most one 2 (serendipity cells); the coefficients solve the
    interpolation conditions ``N_k(node_l) = delta_kl``.
    """
    info = cell_type_info(name)
    top = info.order
    exponents = np.array(list(itertools.product(range(top + 1), repeat=info.dim)))
    if info.is_serendipity:
        exponents = exponents[(exponents == 2).sum(axis=1) <= 1]
    exponents = exponents[:, ::-1]  # x varies fastest: 1, x, x^2, y, ...
    vandermonde = np.prod(info.reference[:, None, :] ** exponents[None, :, :], axis=-1)
    coefficients = np.linalg.inv(vandermonde)
    coefficients[np.abs(coefficients) < 1e-12] = 0.0
    for array in (exponents, coefficients):
        array.setflags(write=False)
    return exponents, coefficients


def _reference_points(name: str, xi) -> np.ndarray:
    info = cell_type_info(name)
    xi = np.asarray(xi, dtype=float)
    if xi.ndim != 2 or xi.shape[1] != info.dim:
        raise ParameterError(f"expected reference points of shape (q, {info.dim}) for "
                             f"{name!r}, got {xi.shape}", field="xi")
    return xi


def shape_functions(name: str, xi) -> np.ndarray:
    """Values of the nodal shape functions of cell type `name` at reference points.

    Parameters
    ----------
    name : str
        A cell type of :data:`CELL_TYPES`.
    xi : (q, dim) array_like of float
        Points of the reference cell [0, 1]^dim.

    Returns
    -------
    (q, nu) float ndarray
        ``N[p, k]``: shape function of local node ``k`` at point ``p``. The
        isoparametric map of a cell with nodes ``x`` (nu, d) is ``N @ x``.
    """
    xi = _reference_points(name, xi)
    exponents, coefficients = _basis(name)
    return np.prod(xi[:, None, :] ** exponents[None, :, :], axis=-1) @ coefficients


def shape_gradients(name: str, xi) -> np.ndarray:
    """Derivatives of the nodal shape functions with respect to the reference coordinates.

    Parameters
    ----------
    name : str
        A cell type of :data:`CELL_TYPES`.
    xi : (q, dim) array_like of float
        Points of the reference cell [0, 1]^dim.

    Returns
    -------
    (q, dim, nu) float ndarray
        ``G[p, i, k] = dN_k / dxi_i`` at point ``p``; the Jacobian matrix of
        the map of a cell with nodes ``x`` (nu, d) is ``G[p] @ x`` (dim, d),
        row ``i`` the derivative along ``xi_i``.
    """
    xi = _reference_points(name, xi)
    exponents, coefficients = _basis(name)
    dim = exponents.shape[1]
    gradients = np.empty((len(xi), dim, len(exponents)))
    for axis in range(dim):
        lowered = exponents.copy()
        lowered[:, axis] = np.maximum(lowered[:, axis] - 1, 0)
        factor = exponents[:, axis].astype(float)
        gradients[:, axis, :] = factor * np.prod(xi[:, None, :] ** lowered[None, :, :], axis=-1)
    return gradients @ coefficients


@cache
def mirrored_facets(name: str) -> np.ndarray:
    """(f,) int ndarray: the local number of each facet after the cell's ``mirror``.

    A cell whose nodes are reordered by ``mirror`` (``cells[:, mirror]``) has
    the same facets under other local numbers: facet ``f`` of the old cell is
    facet ``mirrored_facets(name)[f]`` of the new one.
    """
    info = cell_type_info(name)
    corners = info.facet_corners
    old = [frozenset(row[:corners].tolist()) for row in info.facets]
    new = [frozenset(info.mirror[row[:corners]].tolist()) for row in info.facets]
    return _table([new.index(face) for face in old])


def facet_nodes(cells: np.ndarray, cell_type: str, rows: np.ndarray) -> np.ndarray:
    """(k, nf) int ndarray: the nodes of facets given as ``(cell, local facet)`` rows.

    In the order of the cell type's ``facets`` table (corners first, outward
    for hexahedron faces).
    """
    rows = np.asarray(rows, dtype=np.intp).reshape(-1, 2)
    local = cell_type_info(cell_type).facets
    cells = np.ascontiguousarray(cells)
    # one flat gather (several times faster than a broadcast pair of index arrays)
    return cells.ravel()[rows[:, :1] * cells.shape[1] + local[rows[:, 1]]]


@cache
def _facet_lookup(cell_type: str) -> tuple[np.ndarray, np.ndarray]:
    """The cell type's facet number at any order of a facet's first three (at most)
    corners, ``table`` (c, c[, c]) (-1: none), and which corners each facet holds,
    ``holds`` (facets + 1, c) bool (the last row: none); both read-only."""
    info = cell_type_info(cell_type)
    corners = min(info.facet_corners, 3)
    table = np.full((info.corners,) * corners, -1, dtype=np.intp)
    holds = np.zeros((len(info.facets) + 1, info.corners), dtype=bool)
    for number, row in enumerate(info.facets):
        holds[number, row[: info.facet_corners]] = True
        for chosen in itertools.permutations(row[: info.facet_corners].tolist(), corners):
            table[chosen] = number
    table.setflags(write=False)
    holds.setflags(write=False)
    return table, holds


def local_facet_numbers(cells: np.ndarray, cell_type: str, facets: np.ndarray,
                        owners: np.ndarray) -> np.ndarray:
    """(f,) int ndarray: the local number of each facet within its owner cell.

    Parameters
    ----------
    cells : (m, nu) int ndarray
    cell_type : str
    facets : (f, k) int ndarray
        Facet nodes, corners first (any corner order).
    owners : (f,) int ndarray
        The cell of each facet.

    Returns
    -------
    (f,) intp ndarray
        Rows of ``cell_type_info(cell_type).facets``; -1 where the facet is not
        one of its owner's.
    """
    info = cell_type_info(cell_type)
    # the positions of a facet's corners among its owner's corners; the first three (at
    # most: they fix a face) looked up in a table of the cell type's facets
    facets = np.asarray(facets)
    own = np.asarray(cells)[owners, : info.corners]  # (f, c)
    position, found = [], np.ones(len(own), dtype=bool)
    for j in range(info.facet_corners):
        same = own == facets[:, j, None]
        position.append(np.argmax(same, axis=1))
        found &= same.any(axis=1)
    table, holds = _facet_lookup(cell_type)
    local = table[tuple(position[:table.ndim])]
    for j, at in enumerate(position):  # every corner a distinct corner of that facet
        found &= holds[local, at]
        for before in position[:j]:
            found &= before != at
    return np.where(found, local, -1)


# -- facets of cell arrays ---------------------------------------------------------------
def facet_keys(facets: np.ndarray, n: int) -> np.ndarray:
    """One integer key per facet that is equal for facets with the same nodes.

    Parameters
    ----------
    facets : (f, k) int ndarray
        Node numbers of each facet, in any order.
    n : int
        Number of nodes (bounds the node numbers).

    Returns
    -------
    (f,) int64 ndarray, or (f,) void ndarray for meshes too large to pack
        Keys built from the sorted node numbers. A quad facet is identified by
        its three smallest node numbers: two distinct faces of a conforming
        mesh share at most an edge.

    Notes
    -----
    Pass only the corner columns of facets with mid nodes (the first
    ``CellType.facet_corners``): two faces of quadratic cells that share an
    edge share three nodes, its mid node among them.
    """
    used = _smallest_three(facets).astype(np.int64, copy=False)
    bits = max(int(n - 1).bit_length(), 1)
    if bits * used.shape[1] <= 63:
        key = used[:, 0].copy()
        for column in range(1, used.shape[1]):
            key <<= bits
            key |= used[:, column]
        return key
    used = np.ascontiguousarray(used)
    return used.view(np.dtype((np.void, used.dtype.itemsize * used.shape[1]))).ravel()


def _smallest_three(facets: np.ndarray) -> np.ndarray:
    """The (at most) three smallest numbers of each row, increasing: (f, min(k, 3)).

    Rows of up to four by a sorting network on whole columns (faster than
    sorting each short row); longer rows by a sort.
    """
    if facets.shape[1] > 4 or facets.shape[1] < 2:
        return np.sort(facets, axis=1)[:, :3]
    columns = [facets[:, j].copy() for j in range(facets.shape[1])]
    pairs = [(0, 1)] if len(columns) == 2 else (
        [(0, 1), (1, 2), (0, 1)] if len(columns) == 3 else [(0, 1), (2, 3), (0, 2), (1, 3),
                                                            (1, 2)])
    for i, j in pairs:
        low = np.minimum(columns[i], columns[j])
        np.maximum(columns[i], columns[j], out=columns[j])
        columns[i] = low
    return np.stack(columns[:3], axis=1)


def find_boundary_facets(cells: np.ndarray, cell_type: str, n: int
                         ) -> tuple[np.ndarray, np.ndarray]:
    """The facets of `cells` that belong to one cell, and their owners, from scratch.

    Parameters
    ----------
    cells : (m, nu) int ndarray
    cell_type : str
    n : int
        The number of nodes.

    Returns
    -------
    facets : (f, k) int ndarray
    owners : (f,) int ndarray
        As :func:`stitchmesh.topology.boundary_facets`, in the order of the cells. Facets are
        matched by their corner nodes (:func:`facet_keys`), so cells with mid
        nodes are handled like their linear counterparts.
    """
    info = cell_type_info(cell_type)
    local = info.facets
    all_facets = cells[:, local].reshape(-1, local.shape[1])
    keys = facet_keys(all_facets[:, : info.facet_corners], n)
    order = np.argsort(keys, kind="stable")
    ordered = keys[order]
    same_as_next = ordered[1:] == ordered[:-1]
    once = np.ones(len(ordered), dtype=bool)
    once[1:] &= ~same_as_next
    once[:-1] &= ~same_as_next
    chosen = np.sort(order[once])
    return all_facets[chosen], chosen // local.shape[0]
