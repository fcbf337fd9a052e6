"""Conversion to and from scikit-fem meshes (optional: ``pip install stitchmesh[fem]``).

stitchmesh assembles its own matrices (:mod:`stitchmesh.fem.assembly`), but a
mesh can be handed to scikit-fem for other element types or forms.
scikit-fem's local node orders differ from VTK's: ``MeshQuad1`` numbers the
quad corners counter-clockwise like VTK, while ``MeshHex1`` uses::

        2---6              VTK:   7---6
       /   /|                    /   /|
      4---7 3                   4---5 2
      |   |/                    |   |/
      1---5                     0---1

i.e. reference corners (0,0,0), (0,0,1), (0,1,0), (1,0,0), (0,1,1), (1,0,1),
(1,1,0), (1,1,1). The permutations are not written out here but derived by
matching the reference coordinates of scikit-fem's local degrees of freedom
(on its one-cell default mesh) with :mod:`stitchmesh.cells`, so they follow
scikit-fem; for ``hexahedron27`` the result is scikit-fem's own meshio
mapping (``skfem.io.meshio.INV_HEX_MAPPING``).

Cells with mid nodes: ``quad9`` and ``hexahedron27`` meshes become
``MeshQuad2`` and ``MeshHex2`` (quadratic geometry, so curved cells stay
curved). scikit-fem has no serendipity meshes: a ``quad8`` or
``hexahedron20`` mesh becomes a ``MeshQuad2``/``MeshHex2`` whose face and cell
centres are the serendipity map at those points. The serendipity map lies in
the Lagrange space, so this is the same geometry, exactly. The matching
elements (:data:`SKFEM_ELEMENTS`) are ``ElementQuad1``, ``ElementQuadS2``,
``ElementQuad2``, ``ElementHex1``, ``ElementHexS2``, ``ElementHex2``. The
quadratic meshes number their nodes in scikit-fem's way (vertices, then
edges, faces, cells): :func:`skfem_dofs` maps our nodes to the degrees of
freedom of a basis.
"""

from __future__ import annotations

import numpy as np

from ..cells import cell_type_info, facet_keys
from ..cells import shape_functions as cell_shape_functions
from ..errors import ParameterError
from ..mesh import Mesh
from ..optional import require

__all__ = ["SKFEM_ELEMENTS", "from_skfem", "skfem_dofs", "skfem_permutation", "to_skfem"]

_CLASSES = {"quad": "MeshQuad1", "hexahedron": "MeshHex1", "quad8": "MeshQuad2",
            "quad9": "MeshQuad2", "hexahedron20": "MeshHex2", "hexahedron27": "MeshHex2"}
SKFEM_ELEMENTS = {"quad": "ElementQuad1", "quad8": "ElementQuadS2", "quad9": "ElementQuad2",
                  "hexahedron": "ElementHex1", "hexahedron20": "ElementHexS2",
                  "hexahedron27": "ElementHex2"}
"""The scikit-fem element class (by name) matching each cell type."""
_LAGRANGE = {"quad8": "quad9", "hexahedron20": "hexahedron27"}


def _skfem():
    return require("skfem", "the scikit-fem interface")


def _check_type(cell_type: str) -> None:
    if cell_type not in _CLASSES:
        raise ParameterError(f"cell_type: expected one of {sorted(_CLASSES)}, got {cell_type!r}")


def skfem_permutation(cell_type: str) -> np.ndarray:
    """The local node permutation from VTK to the order of scikit-fem's matching element.

    ``skfem_cells = cells[:, perm]`` and ``cells = skfem_cells[:, argsort(perm)]``.

    Parameters
    ----------
    cell_type : {"quad", "quad8", "quad9", "hexahedron", "hexahedron20", "hexahedron27"}

    Returns
    -------
    (nu,) int ndarray
        Local degree of freedom ``k`` of :data:`SKFEM_ELEMENTS` ``[cell_type]``
        sits at our local node ``perm[k]``.
    """
    _check_type(cell_type)
    skfem = _skfem()
    mesh = getattr(skfem, _CLASSES[cell_type])()
    basis = skfem.Basis(mesh, getattr(skfem, SKFEM_ELEMENTS[cell_type])())
    reference = basis.doflocs[:, basis.element_dofs[:, 0]].T  # (nu, d), local DOF order
    ours = cell_type_info(cell_type).reference
    match = np.all(np.isclose(reference[:, None, :], ours[None, :, :]), axis=2)
    if not (match.sum(axis=1) == 1).all():  # pragma: no cover - a scikit-fem change
        raise RuntimeError(f"scikit-fem's reference {cell_type} has unexpected nodes "
                           f"{reference.tolist()}")
    return np.argmax(match, axis=1)


def _lagrange(mesh: Mesh) -> tuple[np.ndarray, np.ndarray]:
    """Points and cells of the Lagrange mesh with the geometry of a serendipity `mesh`.

    New nodes (face centres once per face, then cell centres) are appended
    after the existing ones, at the serendipity map of their reference points.
    """
    target = cell_type_info(_LAGRANGE[mesh.cell_type])
    nu = mesh.cells.shape[1]
    extra = target.reference[nu:]  # the centres, (e, dim)
    values = cell_shape_functions(mesh.cell_type, extra)  # (e, nu)
    new = np.einsum("ea,caj->cej", values, mesh.points[mesh.cells])  # (m, e, d)
    m = mesh.m
    if target.dim == 2:
        points = np.vstack([mesh.points, new[:, 0]])
        cells = np.column_stack([mesh.cells, mesh.n + np.arange(m)])
        return points, cells
    # the corners of the face of each centre node nu, ..., nu + 5
    rows = np.argsort(target.faces[:, 8])
    faces = mesh.cells[:, target.faces[rows, :4]].reshape(-1, 4)
    keys = facet_keys(faces, mesh.n)
    unique, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    face_points = new[:, :6].reshape(-1, new.shape[-1])[first]
    face_nodes = mesh.n + inverse.reshape(m, 6)
    centre_nodes = mesh.n + len(unique) + np.arange(m)
    points = np.vstack([mesh.points, face_points, new[:, 6]])
    return points, np.column_stack([mesh.cells, face_nodes, centre_nodes])


def to_skfem(mesh: Mesh):
    """`mesh` as a scikit-fem ``MeshQuad1``, ``MeshHex1``, ``MeshQuad2`` or ``MeshHex2``.

    Linear meshes keep their node and cell numbers. Meshes with mid nodes
    become quadratic scikit-fem meshes (serendipity ones completed with their
    face and cell centres, see the module notes), numbered by scikit-fem;
    cell numbers are kept. Cell sets become scikit-fem ``subdomains``, facet
    sets its ``boundaries`` (indices into ``facets``); node sets have no
    counterpart there and are left out.
    """
    skfem = _skfem()
    if mesh.cell_type not in _CLASSES or mesh.dim != cell_type_info(mesh.cell_type).dim:
        raise ParameterError(f"mesh: expected cells of {sorted(_CLASSES)} with points of their "
                             f"dimension, got {mesh.cell_type!r} cells with {mesh.dim}D points")
    cls = getattr(skfem, _CLASSES[mesh.cell_type])
    points, cells, cell_type = mesh.points, mesh.cells, mesh.cell_type
    if cell_type in _LAGRANGE:
        points, cells = _lagrange(mesh)
        cell_type = _LAGRANGE[cell_type]
    cells = cells[:, skfem_permutation(cell_type)]
    converted = cls(np.ascontiguousarray(points.T), np.ascontiguousarray(cells.T))
    if mesh.cell_sets:
        converted = converted.with_subdomains(
            {name: np.asarray(c, dtype=np.int64) for name, c in mesh.cell_sets.items()})
    if mesh.facet_sets:
        converted = converted.with_boundaries(_skfem_boundaries(mesh, converted, cells))
    return converted


def _skfem_boundaries(mesh: Mesh, converted, cells: np.ndarray) -> dict[str, np.ndarray]:
    """The facet sets as indices into scikit-fem's ``facets`` (its ``boundaries``)."""
    from ..cells import facet_nodes

    t = np.asarray(converted.t).T  # (m, corners) in scikit-fem's vertex numbers
    vertex = np.full(int(cells.max()) + 1, -1, dtype=np.int64)
    vertex[cells[:, :t.shape[1]]] = t  # the first columns of the permuted cells are corners
    corners = cell_type_info(mesh.cell_type).facet_corners
    count = int(t.max()) + 1
    keys = facet_keys(np.asarray(converted.facets).T, count)
    order = np.argsort(keys, kind="stable")
    out = {}
    for name, rows in mesh.facet_sets.items():
        ours = vertex[facet_nodes(mesh.cells, mesh.cell_type, rows)[:, :corners]]
        wanted = facet_keys(ours, count)
        where = order[np.searchsorted(keys, wanted, sorter=order)]
        out[name] = where.astype(np.int64)
    return out


def skfem_dofs(mesh: Mesh, basis) -> np.ndarray:
    """The scalar degree of freedom of a scikit-fem basis at each node of `mesh`.

    Parameters
    ----------
    mesh : Mesh
        The mesh that :func:`to_skfem` converted for the basis.
    basis : skfem.CellBasis
        On ``to_skfem(mesh)``, with the element :data:`SKFEM_ELEMENTS`
        ``[mesh.cell_type]`` (scalar, or wrapped in ``ElementVector``, whose
        component ``i`` of scalar DOF ``s`` is DOF ``d s + i``).

    Returns
    -------
    (n,) int ndarray
        Node ``a`` carries the scalar DOF ``dofs[a]``.
    """
    dofs = np.asarray(basis.element_dofs)
    d = dofs.shape[0] // mesh.cells.shape[1]
    if dofs.shape != (d * mesh.cells.shape[1], mesh.m):
        raise ParameterError(f"basis: expected {mesh.cells.shape[1]} (or a multiple) DOFs on each "
                             f"of {mesh.m} cells, got element_dofs of shape {dofs.shape}")
    perm = skfem_permutation(mesh.cell_type)
    out = np.empty(mesh.n, dtype=np.intp)
    out[mesh.cells[:, perm].T] = dofs[::d] // d
    return out


def from_skfem(skmesh, name: str = "") -> Mesh:
    """A stitchmesh :class:`~stitchmesh.Mesh` from a scikit-fem mesh.

    ``MeshQuad1``, ``MeshHex1`` (the same node numbers), ``MeshQuad2`` and
    ``MeshHex2`` (``quad9`` and ``hexahedron27`` cells, nodes numbered as
    scikit-fem's degrees of freedom). The ``subdomains`` become cell sets;
    boundaries are not converted.
    """
    skfem = _skfem()
    found = [t for t in ("quad9", "hexahedron27", "quad", "hexahedron")
             if isinstance(skmesh, getattr(skfem, _CLASSES[t]))]
    if not found:
        raise ParameterError(f"skmesh: expected a MeshQuad1, MeshHex1, MeshQuad2 or MeshHex2, got "
                             f"{type(skmesh).__name__}")
    cell_type = found[0]
    inverse = np.argsort(skfem_permutation(cell_type))
    if cell_type_info(cell_type).order == 1:
        points, cells = np.asarray(skmesh.p).T, np.asarray(skmesh.t).T[:, inverse]
    else:
        points = np.asarray(skmesh.doflocs).T
        cells = np.asarray(skmesh.dofs.element_dofs).T[:, inverse]
    subdomains = getattr(skmesh, "subdomains", None) or {}
    return Mesh(points, cells, cell_type, {},
                {k: np.asarray(v) for k, v in subdomains.items()}, name)

