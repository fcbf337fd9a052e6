"""Structured blocks: node-index grids, spacings, transfinite maps, parameter checks.

Every elementary subarea is one or more structured blocks. A block's nodes form
a grid indexed ``[i, j]`` (2D) or ``[i, j, k]`` (3D), numbered with ``i``
fastest; its cells are shifted slices of that grid of node numbers, so there is
no loop over elements.

Cells with mid nodes (``order=2``) come from the same machinery at double
resolution: a block of ``n`` cells along a direction has ``2 n + 1`` nodes
there, at the parameters of :func:`node_parameters` (the element boundaries of
the linear mesh, and the parameter midpoints between them). Each shape
evaluates its own mapping at those parameters, so mid nodes lie on its true
curved boundaries. A cell's local node with reference coordinates ``r`` in
{0, 1/2, 1}^d is the grid slice starting at ``2 r`` with step 2. The Lagrange
cells (``quad9``, ``hexahedron27``) use every grid node; the serendipity
cells (``quad8``, ``hexahedron20``) are obtained from them by
:func:`drop_centres`.
"""

from __future__ import annotations

import numbers

import numpy as np

from ..cells import cell_type_info, local_facet_numbers
from ..errors import ParameterError
from ..limits import MAX_GRADING_RATIO, check_mesh_size
from ..mesh import Boundary, Mesh

__all__ = [
    "block_mesh",
    "check_divisions",
    "check_grading",
    "check_order",
    "check_points",
    "check_positive",
    "check_size",
    "coons_patch",
    "drop_centres",
    "finish_order",
    "is_numeric",
    "node_parameters",
    "refined",
    "spacing",
    "with_side_facets",
]


# -- parameter checks ----------------------------------------------------------------
def check_divisions(value, count: int, name: str = "divisions") -> tuple[int, ...]:
    """Return `value` as `count` positive integers or raise a ``ValueError`` naming it."""
    items = [value] if isinstance(value, numbers.Integral) and count == 1 else value
    try:
        items = list(items)
    except TypeError:
        items = None
    if (
        items is None
        or len(items) != count
        or not all(isinstance(d, numbers.Integral) and not isinstance(d, bool) for d in items)
        or not all(d > 0 for d in items)
    ):
        what = "a positive integer" if count == 1 else f"{count} positive integers"
        raise ParameterError(f"expected {what}, got {_show(value)}", field=name)
    return tuple(int(d) for d in items)


def check_size(cells: int, dim: int, order: int, what: str, field: str = "divisions") -> None:
    """Refuse, before anything is allocated, a mesh of `cells` cells that cannot fit in memory.

    Raises
    ------
    ResourceError
        With the estimate and the limit (see :mod:`stitchmesh.limits`).
    """
    check_mesh_size(cells, (order + 1) ** dim, what, field=field)


def check_grading(value, count: int, name: str = "grading") -> tuple[float, ...]:
    """Return `value` as `count` positive ratios (``None`` means uniform, all 1)."""
    if value is None:
        return (1.0,) * count
    array = np.asarray(value, dtype=float) if is_numeric(value) else None
    if array is not None and array.ndim == 0:
        array = np.full(count, float(array))
    if array is None or array.shape != (count,) or not (np.isfinite(array).all() and
                                                         (array > 0).all()):
        raise ParameterError(
            f"expected a positive ratio or {count} positive ratios, got {_show(value)}", field=name
        )
    return tuple(float(g) for g in array)


def check_positive(value, count: int, name: str) -> np.ndarray:
    """Return `value` as a (count,) float array of positive finite numbers."""
    array = np.asarray(value, dtype=float) if is_numeric(value) else None
    if array is not None and array.ndim == 0 and count > 1:
        array = np.full(count, float(array))
    if array is not None and count == 1:
        array = array.reshape(-1)
    if array is None or array.shape != (count,) or not (np.isfinite(array).all() and
                                                         (array > 0).all()):
        what = "a positive number" if count == 1 else f"{count} positive numbers"
        raise ParameterError(f"expected {what}, got {_show(value)}", field=name)
    return array


def check_points(value, shape: tuple[int, ...], name: str) -> np.ndarray:
    """Return `value` as a float array of `shape` with finite entries."""
    array = np.asarray(value, dtype=float) if is_numeric(value) else None
    if array is None or array.shape != shape or not np.isfinite(array).all():
        raise ParameterError(
            f"expected finite numbers of shape {shape}, got {_show(value)}", field=name
        )
    return array


def check_order(order, serendipity) -> tuple[int, bool]:
    """Return `order` (1 or 2) and `serendipity` (a bool) or raise a ``ValueError`` naming them.

    ``serendipity=True`` asks for ``quad8``/``hexahedron20`` cells instead of
    ``quad9``/``hexahedron27`` and is only meaningful with ``order=2``.
    """
    if isinstance(order, bool) or not isinstance(order, numbers.Integral) or order not in (1, 2):
        raise ParameterError(f"expected 1 (linear cells) or 2 (cells with mid nodes), "
                             f"got {_show(order)}", field="order")
    if not isinstance(serendipity, (bool, np.bool_)):
        raise ParameterError(f"expected True or False, got {_show(serendipity)}",
                             field="serendipity")
    if serendipity and order == 1:
        raise ParameterError("serendipity cells (quad8, hexahedron20) need order=2, "
                             "got order=1", field="serendipity")
    return int(order), bool(serendipity)


def is_numeric(value) -> bool:
    """Whether `value` converts to a float array (not ragged, no strings or objects)."""
    try:
        array = np.asarray(value)
    except (TypeError, ValueError):  # ragged
        return False
    return array.dtype.kind in "iuf"


def _show(value) -> str:
    if isinstance(value, np.ndarray):
        return repr(value.tolist())
    if isinstance(value, tuple):
        return repr(list(value))
    return repr(value)


def _power_of_ten(natural_log: float) -> str:
    exponent = natural_log / np.log(10.0)
    mantissa, power = 10 ** (exponent % 1), int(exponent // 1)
    if float(f"{mantissa:.3g}") >= 10.0:  # 17.999...: 1e18, not 10e17
        mantissa, power = mantissa / 10.0, power + 1
    return f"{mantissa:.3g}e{power}"


# -- spacings and maps -------------------------------------------------------------------
def spacing(divisions: int, grading: float = 1.0) -> np.ndarray:
    """Parameters of the nodes along one grid direction.

    Parameters
    ----------
    divisions : int
        Number of elements.
    grading : float
        Ratio of each element's length to the previous one's (a geometric
        progression). 1 is uniform; below 1 the elements shrink along the
        direction (the mesh is compacted at its end), above 1 they grow (the
        mesh is compacted at its start).

    Returns
    -------
    (divisions + 1,) float ndarray
        Increasing from exactly 0 to exactly 1.
    """
    if grading == 1.0:
        t = np.linspace(0.0, 1.0, divisions + 1)
    else:
        spread = (divisions - 1) * abs(np.log(grading))
        if spread > np.log(MAX_GRADING_RATIO):
            raise ParameterError(
                f"{grading:g} over {divisions} divisions makes the largest element "
                f"{_power_of_ten(spread)} times the smallest; expected at most "
                f"{MAX_GRADING_RATIO:g} (a grading closer to 1, or fewer divisions)",
                field="grading", value=grading)
        sizes = grading ** np.arange(divisions, dtype=float)
        t = np.concatenate([[0.0], np.cumsum(sizes)]) / sizes.sum()
    t[-1] = 1.0
    return t


def refined(t: np.ndarray) -> np.ndarray:
    """Node parameters with the midpoint of every interval inserted.

    Parameters
    ----------
    t : (k + 1,) float ndarray
        Increasing parameters of the nodes of k elements.

    Returns
    -------
    (2 k + 1,) float ndarray
        ``t[0], (t[0] + t[1]) / 2, t[1], ...``; the even entries are `t`
        itself, bit for bit.
    """
    fine = np.empty(2 * len(t) - 1)
    fine[::2] = t
    fine[1::2] = 0.5 * (t[:-1] + t[1:])
    return fine


def node_parameters(divisions: int, grading: float = 1.0, order: int = 1) -> np.ndarray:
    """Parameters of the nodes along one grid direction, with mid nodes for ``order=2``.

    Returns
    -------
    (order * divisions + 1,) float ndarray
        :func:`spacing` for ``order=1``; for ``order=2`` the same element
        boundaries with the parameter midpoint of each element between them
        (:func:`refined`), so graded elements get their mid nodes halfway in
        parameter.
    """
    t = spacing(divisions, grading)
    return refined(t) if order == 2 else t


def coons_patch(bottom, right, top, left, u, v) -> np.ndarray:
    """Transfinite (Coons) interpolation of four boundary node rows.

    Parameters
    ----------
    bottom, top : (nu + 1, dim) float ndarray
        Boundary nodes at ``j = 0`` and ``j = nv``, in the direction of ``i``.
    left, right : (nv + 1, dim) float ndarray
        Boundary nodes at ``i = 0`` and ``i = nu``, in the direction of ``j``.
    u : (nu + 1,) float ndarray
        Blending parameters in [0, 1] along ``i``.
    v : (nv + 1,) float ndarray
        Blending parameters in [0, 1] along ``j``.

    Returns
    -------
    (nu + 1, nv + 1, dim) float ndarray
        Grid of nodes; the boundary rows are reproduced exactly.
    """
    u = np.asarray(u)[:, None, None]
    v = np.asarray(v)[None, :, None]
    bottom, top = bottom[:, None, :], top[:, None, :]
    left, right = left[None, :, :], right[None, :, :]
    p00, p10 = bottom[0, 0], bottom[-1, 0]
    p01, p11 = top[0, 0], top[-1, 0]
    grid = (
        (1 - v) * bottom + v * top + (1 - u) * left + u * right
        - ((1 - u) * (1 - v) * p00 + u * (1 - v) * p10 + (1 - u) * v * p01 + u * v * p11)
    )
    grid[0, :] = left[0]
    grid[-1, :] = right[0]
    grid[:, 0] = bottom[:, 0]
    grid[:, -1] = top[:, 0]
    return grid


def _sides(shape: tuple[int, ...]) -> dict[str, tuple]:
    sides = {}
    for axis, letter in enumerate("ijk"[: len(shape)]):
        for end, label in ((0, "0"), (-1, "1")):
            index = [slice(None)] * len(shape)
            index[axis] = end
            sides[letter + label] = tuple(index)
    return sides


def block_mesh(grid: np.ndarray, name: str, side_names: dict[str, str] | None = None,
               order: int = 1) -> Mesh:
    """A mesh of one structured block of nodes.

    Parameters
    ----------
    grid : (ni, nj, dim) or (ni, nj, nk, 3) float ndarray
        Node coordinates on the block's index grid. For ``order=2`` every
        size is odd, ``2 n + 1`` for ``n`` cells, and the grid holds the mid
        nodes between the corner nodes.
    name : str
        Name of the mesh and of its cell set holding every cell.
    side_names : dict of str to str, optional
        Node sets of the grid sides: keys ``"i0"``, ``"i1"``, ``"j0"``, ``"j1"``
        (and ``"k0"``, ``"k1"`` in 3D), the side where that index is at its
        first or last value; values are the set names. Sides mapped to the same
        name are joined.
    order : int
        1 for quads or hexahedra, 2 for ``quad9`` or ``hexahedron27`` cells.

    Returns
    -------
    Mesh
        Quads (``quad9``) for a 2D grid, hexahedra (``hexahedron27``) for a
        3D grid; nodes numbered with ``i`` fastest, cells likewise. The grid's
        (i, j[, k]) frame must be right-handed for the cells to be positively
        oriented.
    """
    shape = grid.shape[:-1]
    if order == 2 and any(size % 2 == 0 or size < 3 for size in shape):
        raise ParameterError(f"expected odd sizes 2 n + 1 for order 2, got {shape}", field="grid")
    index = np.arange(int(np.prod(shape))).reshape(shape, order="F")
    cell_shape = tuple((size - 1) // order for size in shape)
    linear = "quad" if len(shape) == 2 else "hexahedron"
    cell_type = linear if order == 1 else {"quad": "quad9", "hexahedron": "hexahedron27"}[linear]
    info = cell_type_info(cell_type)
    # local node k with reference r: the grid slice from order * r with step order
    offsets = np.rint(order * info.reference).astype(int)
    columns = []
    for offset in offsets:
        where = tuple(slice(o, o + order * c, order)
                      for o, c in zip(offset, cell_shape, strict=True))
        columns.append(index[where].ravel(order="F"))
    cells = np.stack(columns, axis=1)
    points = grid.reshape(-1, grid.shape[-1], order="F")
    node_sets: dict[str, np.ndarray] = {}
    sides = _sides(shape)
    for side, set_name in (side_names or {}).items():
        members = index[sides[side]].ravel()
        node_sets[set_name] = (
            np.union1d(node_sets[set_name], members) if set_name in node_sets else members
        )
    facet_sets = _side_facet_sets(cell_shape, side_names or {})
    boundary = Boundary.of(*_block_boundary(cells, cell_shape, cell_type), len(points))
    mesh = Mesh.from_trusted(points, cells, cell_type, node_sets, {name: np.arange(len(cells))},
                         name, boundary, facet_sets)
    mesh.validate()
    return mesh


# The local facet of a cell on each grid side, in cells.py's facet tables.
_SIDE_FACET = {
    2: {"j0": 0, "i1": 1, "j1": 2, "i0": 3},
    3: {"k0": 0, "k1": 1, "j0": 2, "j1": 3, "i0": 4, "i1": 5},
}


def _side_facet_sets(cell_shape: tuple[int, ...], side_names: dict[str, str]):
    """Facet sets ``{name: (k, 2) (cell, local facet)}`` of the named grid sides."""
    cell_index = np.arange(int(np.prod(cell_shape))).reshape(cell_shape, order="F")
    sides = _sides(cell_shape)
    pieces: dict[str, list] = {}
    for side, set_name in side_names.items():
        owner = cell_index[sides[side]].ravel()
        local = np.full(len(owner), _SIDE_FACET[len(cell_shape)][side])
        pieces.setdefault(set_name, []).append(np.column_stack([owner, local]))
    return {key: np.concatenate(rows) for key, rows in pieces.items()}


def _block_boundary(cells: np.ndarray, cell_shape: tuple[int, ...], cell_type: str):
    """Boundary facets and owner cells of a structured block, read off its sides."""
    cell_index = np.arange(int(np.prod(cell_shape))).reshape(cell_shape, order="F")
    local = cell_type_info(cell_type).facets
    facets, owners = [], []
    for side, where in _sides(cell_shape).items():
        owner = cell_index[where].ravel()
        facets.append(cells[owner][:, local[_SIDE_FACET[len(cell_shape)][side]]])
        owners.append(owner)
    return np.concatenate(facets), np.concatenate(owners)


_SERENDIPITY = {"quad9": "quad8", "hexahedron27": "hexahedron20"}


def drop_centres(mesh: Mesh) -> Mesh:
    """The serendipity mesh of a Lagrange one: ``quad9`` to ``quad8``, ``hexahedron27``
    to ``hexahedron20``.

    The cells keep their first 8 or 20 nodes (corners and mid-edge nodes, the
    same in both orders); the face and cell centres, now unused, are removed
    and the other nodes renumbered in their order. Node sets lose the removed
    nodes; cell sets, facet sets, the name and the cached boundary are kept.
    """
    target = _SERENDIPITY[mesh.cell_type]
    info = cell_type_info(target)
    cells = mesh.cells[:, : info.nodes_per_cell]
    used = np.zeros(mesh.n, dtype=bool)
    used[cells.ravel()] = True
    number = np.cumsum(used) - 1
    node_sets = {key: number[nodes[used[nodes]]] for key, nodes in mesh.node_sets.items()}
    facets = mesh.boundary.facets[:, : info.facets.shape[1]]
    boundary = Boundary.of(number[facets], mesh.boundary.owners, int(used.sum()))
    result = Mesh.from_trusted(mesh.points[used], number[cells], target, node_sets,
                           dict(mesh.cell_sets), mesh.name, boundary, dict(mesh.facet_sets))
    result.validate()
    return result


def finish_order(mesh: Mesh, serendipity: bool) -> Mesh:
    """`mesh` itself, or its serendipity version (:func:`drop_centres`) when asked for,
    with the facet sets of its named sides (:func:`with_side_facets`)."""
    mesh = with_side_facets(mesh)
    return drop_centres(mesh) if serendipity and mesh.cell_type in _SERENDIPITY else mesh


def with_side_facets(mesh: Mesh) -> Mesh:
    """`mesh` with a facet set for each node set that is not one yet.

    The facet set of a node set is the boundary facets whose nodes all lie in
    it (the rule :class:`stitchmesh.fem.Pressure` uses); node sets that hold
    no whole boundary facet (a corner, a box of nodes) stay node sets only.
    """
    from ..topology import boundary_facets

    missing = [k for k in mesh.node_sets if k not in mesh.facet_sets]
    if not missing or cell_type_info(mesh.cell_type).dim == 1:
        return mesh
    facets, owners = boundary_facets(mesh)
    rows = np.column_stack([owners, local_facet_numbers(mesh.cells, mesh.cell_type, facets,
                                                        owners)])
    found = dict(mesh.facet_sets)
    for set_name in missing:
        inside = np.zeros(mesh.n, dtype=bool)
        inside[mesh.node_sets[set_name]] = True
        whole = inside[facets].all(axis=1)
        if whole.any():
            found[set_name] = rows[whole]
    return mesh.with_sets(facet_sets=found)
