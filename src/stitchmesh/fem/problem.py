"""Materials, supports and loads of a finite element problem, on named node sets.

A problem is a material and two lists: supports (prescribed values of
degrees of freedom) and loads. Supports and surface loads refer to the named
node sets of the mesh (``mesh.node_sets``). A surface load acts on the
boundary facets whose nodes are all in the set (edges of quads in 2D, faces of
hexahedra in 3D; for cells with mid nodes, the mid nodes and face centres
too, as the node sets of the shapes hold them). Values are constants or
functions of the points.

Elasticity (:class:`Material`): :class:`Support` fixes displacement
components, :class:`Symmetry` the normal component on a symmetry plane;
:class:`Traction`, :class:`Pressure` and :class:`BodyForce` load the body.
Heat conduction (:class:`ThermalMaterial`): :class:`Support` prescribes the
temperature; :class:`Flux` (heat flowing in through the boundary) and
:class:`Source` (heat generated per unit volume) load it.

Errors are :class:`~stitchmesh.errors.FieldError`, a ``ValueError`` that also
records which item and field was at fault, so that a model file can report its line.
"""

from __future__ import annotations

import inspect
import math
from dataclasses import dataclass

import numpy as np

from ..errors import FieldError
from ..mesh import Mesh
from ..tolerances import PLANE_RELATIVE
from .assembly import boundary_facets_in, evaluate, facet_geometry

__all__ = [
    "BodyForce",
    "FieldError",
    "Flux",
    "Material",
    "Pressure",
    "Source",
    "Support",
    "Symmetry",
    "ThermalMaterial",
    "Traction",
]

_AXES = "xyz"
PLANES = ("strain", "stress")


def _positive(value, item: str, field: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.number) or not (
            math.isfinite(value) and value > 0):
        raise FieldError(item, field, f"expected a positive finite number, got {value!r}")
    return float(value)


# -- materials --------------------------------------------------------------------------
@dataclass(frozen=True)
class Material:
    """An isotropic linear elastic material.

    Parameters
    ----------
    E : float
        Young's modulus, positive.
    nu : float
        Poisson's ratio, in (-1, 0.5).
    plane : {"strain", "stress"}
        For 2D meshes: plane strain (default) or plane stress. Ignored in 3D.
    thickness : float
        For 2D meshes: the thickness that multiplies the stiffness and every
        load given per unit volume or area (default 1). Ignored in 3D.
    """

    E: float
    nu: float
    plane: str = "strain"
    thickness: float = 1.0

    def __post_init__(self):
        self.check()

    def check(self, item: str = "material") -> None:
        """Raise :class:`FieldError` for a bad parameter."""
        _positive(self.E, item, "E")
        nu = self.nu
        if isinstance(nu, bool) or not isinstance(nu, int | float | np.number) or not (
                -1.0 < nu < 0.5):
            raise FieldError(item, "nu", f"expected a number in (-1, 0.5), got {nu!r}")
        if self.plane not in PLANES:
            raise FieldError(item, "plane", f"expected one of {list(PLANES)}, got "
                                            f"{self.plane!r}")
        _positive(self.thickness, item, "thickness")

    def lame(self, dim: int) -> tuple[float, float]:
        """The Lamé parameters ``(λ, μ)`` of the in-plane (2D) or 3D stress law.

        For plane stress ``λ`` is the reduced ``2 λ μ / (λ + 2 μ) = E ν / (1 - ν²)``.
        """
        E, nu = float(self.E), float(self.nu)
        mu = E / (2.0 * (1.0 + nu))
        lam = E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
        if dim == 2 and self.plane == "stress":
            lam = E * nu / (1.0 - nu * nu)
        return lam, mu

    def scale(self, dim: int) -> float:
        """The factor of 2D integrals (the thickness), 1 in 3D."""
        return float(self.thickness) if dim == 2 else 1.0


@dataclass(frozen=True)
class ThermalMaterial:
    """An isotropic heat conductor (or any scalar Poisson problem, ``-∇·(k ∇u) = f``).

    Parameters
    ----------
    conductivity : float
        ``k``, positive.
    thickness : float
        For 2D meshes, the factor of every integral (default 1).
    """

    conductivity: float = 1.0
    thickness: float = 1.0

    def __post_init__(self):
        self.check()

    def check(self, item: str = "material") -> None:
        """Raise :class:`FieldError` for a bad parameter."""
        _positive(self.conductivity, item, "conductivity")
        _positive(self.thickness, item, "thickness")

    def scale(self, dim: int) -> float:
        """The factor of 2D integrals (the thickness), 1 in 3D."""
        return float(self.thickness) if dim == 2 else 1.0


# -- resolving sets -----------------------------------------------------------------------
def known_sets(sets) -> str:
    """A short listing of set names for messages."""
    names = sorted(sets)
    return ", ".join(names) if names else "none"


def set_nodes(mesh: Mesh, name, item: str, field: str = "set") -> np.ndarray:
    """The nodes of the node set `name`, or a :class:`FieldError` listing the known ones."""
    if not isinstance(name, str):
        raise FieldError(item, field, f"expected the name of a node set, got {name!r}")
    if name not in mesh.node_sets:
        raise FieldError(item, field, f"unknown node set {name!r} "
                                      f"(known: {known_sets(mesh.node_sets)})")
    nodes = mesh.node_sets[name]
    if nodes.size == 0:
        raise FieldError(item, field, f"node set {name!r} is empty")
    return nodes


def set_cells(mesh: Mesh, name, item: str, field: str = "cells") -> np.ndarray | None:
    """The cells of the cell set `name` (None for all cells)."""
    if name is None:
        return None
    if not isinstance(name, str) or name not in mesh.cell_sets:
        raise FieldError(item, field, f"unknown cell set {name!r} "
                                      f"(known: {known_sets(mesh.cell_sets)})")
    return mesh.cell_sets[name]


def _facets(mesh: Mesh, name: str, item: str):
    nodes = set_nodes(mesh, name, item)
    facets, owners = boundary_facets_in(mesh, nodes)
    if len(facets) == 0:
        kind = "edge" if mesh.dim == 2 else "face"
        raise FieldError(item, "set", f"node set {name!r} holds no boundary {kind} (a surface "
                                      f"load acts on the boundary {kind}s whose nodes are all "
                                      "in the set)")
    return facet_geometry(mesh, facets, owners)


# -- supports -----------------------------------------------------------------------------
def _components(components, dim: int, scalar: bool, item: str) -> np.ndarray:
    if scalar:
        if components not in (None, "all"):
            raise FieldError(item, "components", "a heat conduction problem has one unknown "
                                                 f"per node: leave components out, got "
                                                 f"{components!r}")
        return np.zeros(1, dtype=np.intp)
    if components is None or components == "all":
        return np.arange(dim)
    listed = [components] if isinstance(components, str | int) else components
    try:
        listed = list(listed)
    except TypeError:
        listed = [components]
    chosen = []
    for c in listed:
        if isinstance(c, str) and len(c) == 1 and c.lower() in _AXES[:dim]:
            chosen.append(_AXES.index(c.lower()))
        elif isinstance(c, int | np.integer) and not isinstance(c, bool) and 0 <= c < dim:
            chosen.append(int(c))
        else:
            raise FieldError(item, "components",
                             f"expected 'all' or some of {list(_AXES[:dim])} (or 0..{dim - 1}), "
                             f"got {components!r}")
    if not chosen or len(set(chosen)) != len(chosen):
        raise FieldError(item, "components", f"expected distinct components, got "
                                             f"{components!r}")
    return np.array(chosen, dtype=np.intp)


@dataclass(frozen=True)
class Support:
    """Prescribed values of some components on the nodes of a node set.

    Parameters
    ----------
    set : str
        A node set of the mesh.
    components : "all", str or sequence of str or int, optional
        Which displacement components: ``"x"``, ``"y"``, ``"z"`` or 0, 1, 2,
        e.g. ``("x", "z")``; default all. Leave it out for heat conduction.
    value : float, sequence of float, or callable, optional
        The prescribed value (default 0): one number for all the chosen
        components, one per component, or a function of the (k, d) node
        coordinates returning (k, c) values (or (k,) for one component).

    Notes
    -----
    Several supports may fix one DOF if they give it the same value; different
    values are a :class:`~stitchmesh.errors.ConflictingSupportsError`.
    """

    set: str
    components: object = None
    value: object = 0.0

    def resolve(self, mesh: Mesh, dofs_per_node: int, item: str):
        """The fixed DOFs and their values: two (k,) arrays."""
        nodes = set_nodes(mesh, self.set, item)
        comps = _components(self.components, mesh.dim, dofs_per_node == 1, item)
        value = self.value
        if not callable(value):
            array = np.asarray(value, dtype=float) if _is_numeric(value) else None
            if array is None or array.ndim > 1 or array.size not in (1, len(comps)):
                raise FieldError(item, "value", f"expected a number or {len(comps)} numbers "
                                                f"(one per component), got {value!r}")
        try:
            values = _values_at(value, mesh.points[nodes], len(comps))
        except ValueError as error:
            raise FieldError(item, "value", str(error)) from None
        dofs = (dofs_per_node * nodes[:, None] + comps[None, :]).ravel()
        return dofs, values.ravel()


def _arity(function) -> int:
    """Number of positional parameters `function` accepts (1 if unknown)."""
    try:
        parameters = inspect.signature(function).parameters.values()
    except (TypeError, ValueError):
        return 1
    kinds = (inspect.Parameter.POSITIONAL_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)
    if any(p.kind == inspect.Parameter.VAR_POSITIONAL for p in parameters):
        return 2
    return sum(1 for p in parameters if p.kind in kinds)


def _is_numeric(value) -> bool:
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return False
    return bool(np.isfinite(array).all())


def _values_at(value, x: np.ndarray, width: int) -> np.ndarray:
    return evaluate(value, x, width, "value")


@dataclass(frozen=True)
class Symmetry:
    """A symmetry plane: the displacement normal to the plane of a node set is zero.

    Parameters
    ----------
    set : str
        A node set whose nodes lie on a plane normal to a coordinate axis
        (x = const, y = const or z = const).
    """

    set: str

    def axis(self, mesh: Mesh, item: str) -> int:
        """The coordinate axis normal to the set's plane."""
        nodes = set_nodes(mesh, self.set, item)
        spread = np.ptp(mesh.points[nodes], axis=0)
        extent = float(np.ptp(mesh.points, axis=0).max())
        flat = np.flatnonzero(spread <= PLANE_RELATIVE * extent)
        if len(flat) != 1 or len(nodes) < mesh.dim:
            shown = ", ".join(f"{_AXES[k]}: {spread[k]:.3g}" for k in range(mesh.dim))
            raise FieldError(item, "set", f"node set {self.set!r} does not lie on one plane "
                                          f"normal to a coordinate axis (spread {shown}); "
                                          "use a Support with components instead")
        return int(flat[0])

    def resolve(self, mesh: Mesh, dofs_per_node: int, item: str):
        """The fixed DOFs (normal component) and their zero values."""
        if dofs_per_node == 1:
            raise FieldError(item, "symmetry", "a symmetry plane of a heat conduction problem "
                                               "is an insulated boundary: just leave it free")
        nodes = set_nodes(mesh, self.set, item)
        dofs = dofs_per_node * nodes + self.axis(mesh, item)
        return dofs, np.zeros(len(dofs))


# -- loads --------------------------------------------------------------------------------
def _at_facet_points(value, geometry, width: int, item: str) -> np.ndarray:
    """(f, q, width) values of a load at the quadrature points of its facets.

    `value` is a constant or a function of the (k, d) points (see
    :func:`_values_at`); a bad value is a :class:`FieldError` of `item`'s
    ``value``.
    """
    f, q, d = geometry.points.shape
    try:
        values = _values_at(value, geometry.points.reshape(f * q, d), width)
    except ValueError as error:
        raise FieldError(item, "value", str(error)) from None
    return values.reshape(f, q, width)


def _vector_value(value, width: int, item: str):
    if callable(value):
        return value
    if not _is_numeric(value):
        raise FieldError(item, "value", f"expected {width} finite number(s) or a function of "
                                        f"the points, got {value!r}")
    array = np.asarray(value, dtype=float)
    if array.size != width or array.ndim > 1:
        raise FieldError(item, "value", f"expected {width} number(s), got {value!r}")
    return array.reshape(width)


@dataclass(frozen=True)
class Traction:
    """A surface force per unit area (per unit length times thickness in 2D).

    Parameters
    ----------
    set : str
        A node set; the load acts on the boundary facets whose nodes are all
        in it.
    value : (d,) array_like or callable
        The traction vector, or a function of the (k, d) points returning
        (k, d) vectors. A function of two arguments also gets the (k, d)
        outward unit normals: ``lambda x, n: n @ sigma`` applies the
        tractions of a constant stress ``sigma``.
    """

    set: str
    value: object

    def density(self, mesh: Mesh, item: str):
        """(FacetGeometry, (f, q, d) traction at the facet points)."""
        value = _vector_value(self.value, mesh.dim, item)
        geometry = _facets(mesh, self.set, item)
        if callable(value) and _arity(value) >= 2:
            f, q, d = geometry.points.shape
            normals = geometry.normals.reshape(f * q, d).copy()
            function = value

            def value(x):
                return function(x, normals)
        return geometry, _at_facet_points(value, geometry, mesh.dim, item)


@dataclass(frozen=True)
class Pressure:
    """A pressure on a boundary: the traction ``-p n`` (``n`` the outward normal).

    Parameters
    ----------
    set : str
        A node set (see :class:`Traction`).
    value : float or callable
        ``p`` (positive pushes into the body), or a function of the (k, d)
        points returning (k,) values.
    """

    set: str
    value: object

    def density(self, mesh: Mesh, item: str):
        """(FacetGeometry, (f, q, d) traction at the facet points)."""
        geometry = _facets(mesh, self.set, item)
        p = _at_facet_points(_vector_value(self.value, 1, item), geometry, 1, item)
        return geometry, -p * geometry.normals


@dataclass(frozen=True)
class BodyForce:
    """A force per unit volume.

    Parameters
    ----------
    value : (d,) array_like or callable
        The force density, or a function of the (k, d) points returning (k, d).
    cells : str, optional
        A cell set it acts on; default the whole mesh.
    """

    value: object
    cells: str | None = None


@dataclass(frozen=True)
class Flux:
    """Heat flowing into the body through a boundary, per unit area.

    Parameters
    ----------
    set : str
        A node set (see :class:`Traction`).
    value : float or callable
        ``q = k ∂u/∂n`` (positive heats the body), or a function of the (k, d)
        points returning (k,) values.
    """

    set: str
    value: object

    def density(self, mesh: Mesh, item: str):
        """(FacetGeometry, (f, q, 1) flux at the facet points)."""
        geometry = _facets(mesh, self.set, item)
        return geometry, _at_facet_points(_vector_value(self.value, 1, item), geometry, 1, item)


@dataclass(frozen=True)
class Source:
    """Heat generated per unit volume (the right-hand side ``f`` of Poisson's equation).

    Parameters
    ----------
    value : float or callable
        A number or a function of the (k, d) points returning (k,) values.
    cells : str, optional
        A cell set it acts on; default the whole mesh.
    """

    value: object
    cells: str | None = None


ELASTIC_LOADS = (Traction, Pressure, BodyForce)
THERMAL_LOADS = (Flux, Source)
SUPPORTS = (Support, Symmetry)
