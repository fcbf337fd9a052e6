"""What the supports prescribe, and whether they hold the body.

:func:`prescribed_dofs` collects the DOFs the supports fix and refuses two
supports that give one DOF different values. :func:`free_rigid_modes` is the
model check every solve runs before a solver sees the matrix: each connected
part of the mesh must have its rigid-body motions held, two translations and
a rotation in 2D (plane strain and plane stress alike), three and three in 3D,
the uniform temperature for heat conduction. A part that is not held makes the
system singular; direct solvers notice it (a zero pivot), an iterative solver
may not. :func:`rigid_body_modes` gives the same motions as vectors, AMG's
near-nullspace.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from ..errors import ConflictingSupportsError, FieldError, ParameterError, RigidBodyModeError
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
    :data:`~stitchmesh.tolerances.RIGID_MODE_RELATIVE` is free.
    """
    fixed = np.asarray(fixed, dtype=np.intp)
    count, part = _parts(mesh)
    nodes, components = np.divmod(fixed, dofs_per_node)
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
        if dofs_per_node == 1:
            free = [] if len(chosen) else ["uniform temperature"]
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


def check_held(mesh: Mesh, fixed, dofs_per_node: int, file=None) -> None:
    """Raise :class:`~stitchmesh.errors.RigidBodyModeError` naming the free motions
    unless the supports fixing `fixed` hold every part of `mesh`
    (:func:`free_rigid_modes`)."""
    free = free_rigid_modes(mesh, fixed, dofs_per_node)
    if free:
        raise RigidBodyModeError(free, file=file)
