"""What the supports prescribe, and whether they hold the body.

:func:`prescribed_dofs` collects the DOFs the supports fix and refuses two
supports that give one DOF different values. :func:`free_rigid_modes` is the
model check every solve runs before a solver sees the matrix: each connected
part of the mesh must have its rigid-body motions held, two translations and
a rotation in 2D (plane strain and plane stress alike), three and three in 3D,
the uniform temperature for heat conduction; a part made of blocks joined only at
nodes or edges (a hinge) must have the blocks' motions held as well. A part that is not
held makes the
system singular; direct solvers notice it (a zero pivot), an iterative solver
may not. :func:`rigid_body_modes` gives the same motions as vectors, AMG's
near-nullspace.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from ..cells import cell_type_info, facet_keys
from ..errors import ConflictingSupportsError, FieldError, ParameterError, RigidBodyModeError
from ..limits import MAX_HINGED_BLOCKS
from ..mesh import Mesh
from ..tolerances import RIGID_MODE_RELATIVE, SUPPORT_VALUE_RELATIVE
from .problem import SUPPORTS

__all__ = ["check_held", "free_rigid_modes", "prescribed_dofs", "rigid_body_modes"]

_AXES = "xyz"


def rigid_body_modes(points, dofs_per_node: int) -> np.ndarray:
    """The displacements of rigid motions, the near-nullspace of elasticity.

    Parameters
    ----------
    points : (n, d) float array_like
    dofs_per_node : int
        ``d`` for elasticity (DOF ``d a + i`` is component ``i`` of node
        ``a``); 1 for heat.

    Returns
    -------
    (n dofs_per_node, k) float ndarray
        ``k = 3`` in 2D (two translations, one rotation), 6 in 3D, 1 (the
        constant) for one DOF per node; rotations about the centroid.
    """
    points = np.asarray(points, dtype=float)
    n, dim = points.shape
    if dofs_per_node == 1:
        return np.ones((n, 1))
    if dofs_per_node != dim or dim not in (2, 3):
        raise ParameterError(f"dofs_per_node: expected 1 or the dimension {dim} of the points, "
                             f"got {dofs_per_node}")
    c = points - points.mean(axis=0)
    if dim == 2:
        modes = np.zeros((n, 2, 3))
        modes[:, 0, 0] = modes[:, 1, 1] = 1.0
        modes[:, 0, 2], modes[:, 1, 2] = -c[:, 1], c[:, 0]
        return modes.reshape(2 * n, 3)
    x, y, z = c.T
    modes = np.zeros((n, 3, 6))
    modes[:, 0, 0] = modes[:, 1, 1] = modes[:, 2, 2] = 1.0
    modes[:, 0, 3], modes[:, 1, 3] = -y, x      # about z
    modes[:, 1, 4], modes[:, 2, 4] = -z, y      # about x
    modes[:, 0, 5], modes[:, 2, 5] = z, -x      # about y
    return modes.reshape(3 * n, 6)


# -- the supports' DOFs -------------------------------------------------------------------
def _component_name(component: int, dofs_per_node: int) -> str:
    return "temperature" if dofs_per_node == 1 else _AXES[component]


def prescribed_dofs(mesh: Mesh, supports, items, dofs_per_node: int
                    ) -> tuple[np.ndarray, np.ndarray]:
    """The DOFs the supports fix and their values.

    Parameters
    ----------
    mesh : Mesh
    supports : sequence of Support or Symmetry
    items : sequence of str
        How errors name each support.
    dofs_per_node : int

    Returns
    -------
    fixed : (k,) int ndarray
        Increasing.
    values : (k,) float ndarray

    Raises
    ------
    ConflictingSupportsError
        If two supports give a DOF values that differ by more than
        :data:`~stitchmesh.tolerances.SUPPORT_VALUE_RELATIVE` of the larger
        (supports that agree may overlap).
    FieldError
        For a support that is not a Support or Symmetry, or a bad set or value.
    """
    dof_parts, value_parts, owner_parts = [], [], []
    for k, (item, support) in enumerate(zip(items, supports, strict=True)):
        if not isinstance(support, SUPPORTS):
            raise FieldError(item, "type", f"expected a Support or Symmetry, got "
                                           f"{type(support).__name__}")
        dof, value = support.resolve(mesh, dofs_per_node, item)
        dof_parts.append(dof)
        value_parts.append(value)
        owner_parts.append(np.full(len(dof), k, dtype=np.intp))
    if not dof_parts:
        return np.zeros(0, dtype=np.intp), np.zeros(0)
    dofs = np.concatenate(dof_parts)
    values = np.concatenate(value_parts).astype(float)
    owners = np.concatenate(owner_parts)
    order = np.argsort(dofs, kind="stable")
    dofs, values, owners = dofs[order], values[order], owners[order]
    first = np.ones(len(dofs), dtype=bool)
    first[1:] = dofs[1:] != dofs[:-1]
    starts = np.flatnonzero(first)
    reference = np.repeat(values[starts], np.diff(np.append(starts, len(dofs))))
    scale = np.maximum(np.abs(values), np.abs(reference))
    clash = np.abs(values - reference) > SUPPORT_VALUE_RELATIVE * scale
    if clash.any():
        at = int(np.flatnonzero(clash)[0])
        head = starts[np.searchsorted(starts, at, side="right") - 1]
        node, component = divmod(int(dofs[at]), dofs_per_node)
        pair = sorted([(int(owners[head]), float(values[head])),
                       (int(owners[at]), float(values[at]))])
        raise ConflictingSupportsError(
            (items[pair[0][0]], items[pair[1][0]]), node, mesh.points[node],
            _component_name(component, dofs_per_node), (pair[0][1], pair[1][1]),
            len(np.unique(dofs[clash])))
    return dofs[starts], values[starts]


# -- rigid-body motions -------------------------------------------------------------------
def _parts(mesh: Mesh) -> tuple[int, np.ndarray]:
    """The connected parts of the mesh: their count and each node's part."""
    cells = mesh.cells
    k = cells.shape[1]
    rows = np.repeat(cells[:, 0], k - 1)
    cols = cells[:, 1:].ravel()
    graph = sp.coo_matrix((np.ones(len(rows), dtype=np.int8), (rows, cols)),
                          shape=(mesh.n, mesh.n))
    return connected_components(graph, directed=False)


def _rows(x: np.ndarray, components: np.ndarray, dim: int) -> np.ndarray:
    """(k, modes) values of the motions ``t + ω × x`` at the DOFs: component
    `components` of points `x` (centred and scaled), coefficients ``(t, ω)``."""
    k = len(x)
    if dim == 2:
        rows = np.zeros((k, 3))
        rows[np.arange(k), components] = 1.0
        rows[:, 2] = np.where(components == 0, -x[:, 1], x[:, 0])
        return rows
    rows = np.zeros((k, 6))
    rows[np.arange(k), components] = 1.0
    # (ω × x)_i: i = 0: ω_y z - ω_z y; i = 1: ω_z x - ω_x z; i = 2: ω_x y - ω_y x
    coefficients = np.array([[0, 3, -2], [-3, 0, 1], [2, -1, 0]])  # ±(axis + 1), 0: none
    chosen = coefficients[components]
    for j in range(3):
        axis = np.abs(chosen[:, j]) - 1
        sign = np.sign(chosen[:, j])
        rows[:, 3 + j] = np.where(axis >= 0, sign * x[np.arange(k), np.maximum(axis, 0)], 0.0)
    return rows


def _format(values) -> str:
    return "(" + ", ".join(f"{v:.4g}" for v in np.where(np.abs(values) < 5e-13, 0.0, values)) \
        + ")"


def _describe(vector: np.ndarray, dim: int, center: np.ndarray, scale: float) -> str:
    """One free motion ``(t, ω)`` (scaled coordinates) in words."""
    t, omega = vector[:dim], vector[dim:]
    tiny = 1e-9 * max(np.abs(vector).max(), 1e-300)
    if np.abs(omega).max() <= tiny:
        direction = t / np.linalg.norm(t)
        axis = np.flatnonzero(np.abs(direction) > 1e-9)
        if len(axis) == 1:
            return f"translation in {_AXES[axis[0]]}"
        return f"translation along {_format(direction)}"
    if dim == 2:
        point = center + scale * np.array([-t[1], t[0]]) / omega[0]
        return f"rotation about {_format(point)}"
    norm2 = float(omega @ omega)
    point = center + scale * np.cross(omega, t) / norm2
    direction = omega / np.sqrt(norm2)
    axis = np.flatnonzero(np.abs(direction) > 1e-9)
    about = (f"an axis parallel to {_AXES[axis[0]]}" if len(axis) == 1
             else f"the axis along {_format(direction)}")
    text = f"rotation about {about} through {_format(point)}"
    pitch = float(t @ omega) / norm2
    if abs(pitch) * np.sqrt(norm2) > tiny:
        text += f" with a translation of {pitch * scale:.4g} per radian along it"
    return text


def _canonical(basis: np.ndarray, dim: int) -> np.ndarray:
    """Rows spanning the same space as `basis` (r, modes), reduced to echelon form with
    the rotations first, so that pure translations come out as such."""
    order = np.r_[dim:basis.shape[1], 0:dim]
    rows = basis[:, order].copy()
    pivot_row = 0
    for column in range(rows.shape[1]):
        if pivot_row == len(rows):
            break
        best = pivot_row + int(np.argmax(np.abs(rows[pivot_row:, column])))
        if abs(rows[best, column]) <= 1e-8:
            continue
        rows[[pivot_row, best]] = rows[[best, pivot_row]]
        rows[pivot_row] /= rows[pivot_row, column]
        others = np.arange(len(rows)) != pivot_row
        rows[others] -= np.outer(rows[others, column], rows[pivot_row])
        pivot_row += 1
    back = np.empty_like(order)
    back[order] = np.arange(len(order))
    return rows[:, back]


def _rigid_clusters(mesh: Mesh) -> tuple[int, np.ndarray]:
    """The cells' clusters joined through whole facets (a side in 2D, a face in 3D): their
    count and each cell's cluster. Clusters that share only nodes or edges (a hinge)
    can turn against each other."""
    info = cell_type_info(mesh.cell_type)
    corners = info.facets[:, :info.facet_corners]
    keys = facet_keys(mesh.cells[:, corners].reshape(-1, corners.shape[1]), mesh.n)
    order = np.argsort(keys, kind="stable")
    same = keys[order[1:]] == keys[order[:-1]]
    a, b = order[:-1][same] // len(corners), order[1:][same] // len(corners)
    graph = sp.coo_matrix((np.ones(len(a), dtype=np.int8), (a, b)), shape=(mesh.m, mesh.m))
    return connected_components(graph, directed=False)


def free_rigid_modes(mesh: Mesh, fixed, dofs_per_node: int) -> tuple[str, ...]:
    """The rigid-body motions that fixing the DOFs `fixed` leaves free, in words.

    Parameters
    ----------
    mesh : Mesh
    fixed : (k,) int array_like
        Prescribed DOFs (DOF ``d a + i`` is component ``i`` of node ``a``).
    dofs_per_node : int
        The space dimension (elasticity) or 1 (heat conduction).

    Returns
    -------
    tuple of str
        Empty when every part is held; else e.g. ``"translation in y"``,
        ``"rotation about (0, 0.5)"``, ``"rotation about an axis parallel to x
        through (0, 0, 1)"``, ``"uniform temperature"``, prefixed with ``"part
        2 of 3 (40 nodes near (1, 2)): "`` when the mesh has several parts.

    Notes
    -----
    For each connected part, with coordinates centred at its centroid and
    divided by its extent, the Gram matrices of the rigid motions over the
    part's DOFs (``G``) and over its fixed DOFs (``F``) give the generalized
    eigenvalues ``F v = λ G v``: the share of a motion's size at the fixed
    DOFs. A motion with ``λ`` at most
    :data:`~stitchmesh.tolerances.RIGID_MODE_RELATIVE` is free. A part whose cells
    fall into several blocks joined through whole facets (a hinge: blocks that share
    only nodes, or edges in 3D) has one rigid motion per block as unknowns, the blocks'
    displacements equal at the nodes they share, up to
    :data:`~stitchmesh.limits.MAX_HINGED_BLOCKS` blocks (beyond, it is checked as one).
    """
    fixed = np.asarray(fixed, dtype=np.intp)
    count, part = _parts(mesh)
    nodes, components = np.divmod(fixed, dofs_per_node)
    info = cell_type_info(mesh.cell_type)
    clusters, cluster = (_rigid_clusters(mesh) if dofs_per_node > 1 and info.dim == mesh.dim
                         and info.dim > 1 else (count, None))
    fixed_part = part[nodes]
    found = []
    order = np.argsort(fixed_part, kind="stable")
    bounds = np.searchsorted(fixed_part[order], np.arange(count + 1))
    sizes = np.bincount(part, minlength=count)
    for index in range(count):
        chosen = order[bounds[index]:bounds[index + 1]]
        members = np.flatnonzero(part == index) if count > 1 else np.arange(mesh.n)
        points = mesh.points[members]
        center = points.mean(axis=0)
        hinged = (None if clusters == count else
                  np.unique(cluster[part[mesh.cells[:, 0]] == index]))
        if dofs_per_node == 1:
            free = [] if len(chosen) else ["uniform temperature"]
        elif hinged is not None and 1 < len(hinged) <= MAX_HINGED_BLOCKS:
            free = _free_mechanisms(mesh, hinged, cluster, nodes[chosen], components[chosen])
        else:
            free = _free_motions(points, center, nodes[chosen], components[chosen], mesh)
        if free and count > 1:
            free = [f"part {index + 1} of {count} ({sizes[index]} nodes near "
                    f"{_format(center)}): {text}" for text in free]
        found.extend(free)
    return tuple(found)


def _free_motions(points, center, nodes, components, mesh) -> list[str]:
    dim = mesh.dim
    scale = float(np.ptp(points, axis=0).max()) or 1.0
    x = (points - center) / scale
    whole = np.zeros((len(x[0]) + (1 if dim == 2 else 3),) * 2)
    whole[:dim, :dim] = len(x) * np.eye(dim)  # the centred translations and rotations are
    squares = x.T @ x                          # orthogonal; the rotations' block: inertia
    whole[dim:, dim:] = (np.trace(squares) if dim == 2
                         else np.trace(squares) * np.eye(3) - squares)
    at_fixed = _rows((mesh.points[nodes] - center) / scale, components, dim)
    held = at_fixed.T @ at_fixed
    shares, vectors = la.eigh(held, whole)
    free = vectors[:, shares <= RIGID_MODE_RELATIVE]
    if free.shape[1] == 0:
        return []
    return [_describe(row, dim, center, scale) for row in _canonical(free.T, dim)]


def _free_mechanisms(mesh: Mesh, hinged: np.ndarray, cluster: np.ndarray, nodes,
                     components) -> list[str]:
    """The free motions of a connected part made of several clusters (`hinged`) of cells
    joined by whole facets: each cluster moves rigidly, the clusters' motions agree at
    the nodes they share, the supported DOFs do not move."""
    dim = mesh.dim
    modes = 3 if dim == 2 else 6
    local = np.full(cluster.max() + 1, -1)
    local[hinged] = np.arange(len(hinged))
    cells = np.flatnonzero(local[cluster] >= 0)
    members = np.unique(mesh.cells[cells].ravel() * len(hinged)
                        + np.repeat(local[cluster[cells]], mesh.cells.shape[1]))
    node, owner = np.divmod(members, len(hinged))  # each (node, cluster) once, by node
    points = mesh.points[node]
    scale = float(np.ptp(points, axis=0).max()) or 1.0
    size = len(hinged) * modes
    whole = np.zeros((size, size))
    held = np.zeros((size, size))
    centers = np.zeros((len(hinged), dim))
    for k in range(len(hinged)):
        x = points[owner == k]
        centers[k] = x.mean(axis=0)
        block = slice(k * modes, (k + 1) * modes)
        for axis in range(dim):
            rows = _rows((x - centers[k]) / scale, np.full(len(x), axis), dim)
            whole[block, block] += rows.T @ rows
    # supports: on every cluster that holds the node
    at = np.searchsorted(node, nodes, side="left")
    ends = np.searchsorted(node, nodes, side="right")
    spans = ends - at
    rows_of = np.repeat(at, spans) + _ranks(spans)
    k_of = owner[rows_of]
    support_rows = _rows((points[rows_of] - centers[k_of]) / scale,
                         np.repeat(components, spans), dim)
    for k in np.unique(k_of):
        block = slice(k * modes, (k + 1) * modes)
        chosen = support_rows[k_of == k]
        held[block, block] += chosen.T @ chosen
    # joints: a node of several clusters moves alike in each
    first = np.r_[True, node[1:] != node[:-1]]
    lead = np.maximum.accumulate(np.where(first, np.arange(len(node)), 0))
    joint = np.flatnonzero(~first)
    for axis in range(dim):
        components_here = np.full(len(joint), axis)
        a_rows = _rows((points[joint] - centers[owner[lead[joint]]]) / scale,
                       components_here, dim)
        b_rows = _rows((points[joint] - centers[owner[joint]]) / scale, components_here, dim)
        full = np.zeros((len(joint), size))
        for j, (ka, kb) in enumerate(zip(owner[lead[joint]], owner[joint], strict=True)):
            full[j, ka * modes:(ka + 1) * modes] = a_rows[j]
            full[j, kb * modes:(kb + 1) * modes] -= b_rows[j]
        held += full.T @ full
    shares, vectors = la.eigh(held, whole)
    free = vectors[:, shares <= RIGID_MODE_RELATIVE]
    words = []
    for vector in free.T:
        blocks = vector.reshape(len(hinged), modes)
        sizes = np.sqrt(np.einsum("km,kmn,kn->k", blocks, whole.reshape(
            len(hinged), modes, len(hinged), modes)[np.arange(len(hinged)), :,
                                                    np.arange(len(hinged))], blocks))
        moving = np.flatnonzero(sizes > 1e-6 * sizes.max())
        cells_in = np.bincount(local[cluster[cells]], minlength=len(hinged))
        text = "; ".join(
            f"the {cells_in[k]} cells near {_format(centers[k])}: "
            f"{_describe(blocks[k], dim, centers[k], scale)}" for k in moving)
        words.append(f"a mechanism ({len(hinged)} blocks joined at nodes or edges only): "
                     f"{text}" if len(moving) < len(hinged) else text)
    return words


def _ranks(spans: np.ndarray) -> np.ndarray:
    """0, 1, ..., spans[i] - 1 for each i, concatenated."""
    starts = np.repeat(np.cumsum(spans) - spans, spans)
    return np.arange(int(spans.sum())) - starts


def check_held(mesh: Mesh, fixed, dofs_per_node: int, file=None) -> None:
    """Raise :class:`~stitchmesh.errors.RigidBodyModeError` naming the free motions
    unless the supports fixing `fixed` hold every part of `mesh`
    (:func:`free_rigid_modes`)."""
    free = free_rigid_modes(mesh, fixed, dofs_per_node)
    if free:
        raise RigidBodyModeError(free, file=file)
