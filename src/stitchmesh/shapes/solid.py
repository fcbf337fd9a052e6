"""Three-dimensional elementary subareas meshed with hexahedra (section 5 of the paper)."""

from __future__ import annotations

import numpy as np

from ..cells import cell_type_info
from ..checks import is_finite_real
from ..errors import ParameterError
from ..limits import MAX_COORDINATE
from ..mesh import Mesh
from ..stitch import Coincidence, join
from ._grid import (
    block_mesh,
    check_divisions,
    check_grading,
    check_order,
    check_points,
    check_positive,
    check_size,
    finish_order,
    node_parameters,
    with_side_facets,
)
from .layers import layered, solid_type_of
from .planar import notched_layout, notched_rectangle
from .spec import (
    GRADING,
    ORIGIN,
    RADIAL_GRADING,
    SIZE,
    Layout,
    box_edges,
    extruded,
    layout,
    param,
    shape_spec,
)

__all__ = ["MODEL_SHAPES", "box", "box_with_cylindrical_recess", "box_with_spherical_notch",
           "extrude"]

_BOX_FACES = {"i0": "xmin", "i1": "xmax", "j0": "ymin", "j1": "ymax", "k0": "zmin", "k1": "zmax"}


def box(size=(1.0, 1.0, 1.0), divisions=(1, 1, 1), *, origin=(0.0, 0.0, 0.0), grading=None,
        name: str = "box", order: int = 1, serendipity: bool = False) -> Mesh:
    """A rectangular box (the paper's rectangular prism) meshed with hexahedra.

    Parameters
    ----------
    size : (3,) array_like of float
        Edge lengths along x, y and z, all positive.
    divisions : (3,) sequence of int
        Elements along x, y and z.
    origin : (3,) array_like of float
        The corner with the smallest coordinates; default ``(0, 0, 0)``.
    grading : float or (3,) sequence of float, optional
        Ratio of successive element sizes along each axis, from `origin`
        (see :func:`stitchmesh.shapes.spacing`); default uniform.
    name : str
        Name of the mesh and of its cell set.
    order : int
        1 for ``hexahedron`` cells, 2 for cells with mid nodes:
        ``hexahedron27`` (Lagrange), or ``hexahedron20`` with
        ``serendipity=True``. Mid nodes are placed by the shape's own mapping
        at the parameter midpoints of the elements.
    serendipity : bool
        With ``order=2``, ``hexahedron20`` cells (no face or cell centres)
        instead of ``hexahedron27``.

    Returns
    -------
    Mesh
        ``(nx+1)(ny+1)(nz+1)`` nodes numbered with x fastest, ``nx ny nz``
        hexahedra, node sets ``xmin``, ``xmax``, ``ymin``, ``ymax``, ``zmin``,
        ``zmax``. With ``order=2``, the ``(2nx+1)(2ny+1)(2nz+1)`` nodes of
        the doubled grid (``hexahedron27``), without the face and cell centres
        for ``hexahedron20``.
    """
    origin = check_points(origin, (3,), "origin")
    size = check_positive(size, 3, "size")
    counts = check_divisions(divisions, 3)
    gradings = check_grading(grading, 3)
    order, serendipity = check_order(order, serendipity)
    check_size(counts[0] * counts[1] * counts[2], 3, order, "a box")
    axes = [o + s * node_parameters(d, g, order)
            for o, s, d, g in zip(origin, size, counts, gradings, strict=True)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    return finish_order(block_mesh(grid, name, _BOX_FACES, order), serendipity)


_AXES = "xyz"

MAX_NOTCH_FRACTION = 0.95
"""Largest ratio of the notch radius to the smallest edge of the box: the thinnest
layer of elements (on the axes, between the sphere and a far face) is then at least
5 % of that edge thick."""


def _notch_block(size: np.ndarray, radius: float, n: int, t: np.ndarray,
                 axis: int, order: int = 1) -> np.ndarray:
    """Node grid of the block of the notched box that ends on the far face normal to `axis`.

    The block's frame is (tangential axis 1, tangential axis 2, `axis`), a cyclic
    permutation of (x, y, z) and so right-handed. Its sphere side is the
    equiangular projection of the face ``x[axis] = 1`` of the unit cube; its far
    side is the uniform grid of the box face ``x[axis] = size[axis]``. With
    ``order=2`` the patch parameters include the midpoints, whose projections
    are on the sphere too.

    Returns
    -------
    (order n + 1, order n + 1, len(t), 3) float ndarray
    """
    first, second = (axis + 1) % 3, (axis + 2) % 3
    s = node_parameters(n, 1.0, order)
    u = np.tan(0.25 * np.pi * s)
    u[-1] = 1.0  # exact, so that neighbouring blocks' edge nodes agree to the bit
    count = len(s)
    cube = np.zeros((count, count, 3))
    cube[..., axis] = 1.0
    cube[..., first] = u[:, None]
    cube[..., second] = u[None, :]
    sphere = radius * cube / np.linalg.norm(cube, axis=-1, keepdims=True)
    far = np.zeros((count, count, 3))
    far[..., axis] = size[axis]
    far[..., first] = (size[first] * s)[:, None]
    far[..., second] = (size[second] * s)[None, :]
    t = t[None, None, :, None]
    # (1 - t) p + t q reproduces both ends exactly: the far face is the box's grid to the bit
    return (1.0 - t) * sphere[:, :, None, :] + t * far[:, :, None, :]


def box_with_spherical_notch(size, notch_radius, divisions, *, origin=(0.0, 0.0, 0.0),
                             grading=None, name: str = "box_with_spherical_notch",
                             order: int = 1, serendipity: bool = False) -> Mesh:
    r"""A box with a sphere octant cut away at a corner (the paper's prism with a
    spherical notch at the apex, subarea type 2 of section 5).

    The body is the box ``[0, a] x [0, b] x [0, c]`` without the ball of
    radius `notch_radius` centred at its corner ``(0, 0, 0)``, shifted by
    `origin`. It is meshed by three structured blocks,
    stitched by Theorem 2's rule (:func:`stitchmesh.stitch.join`); block X runs from
    the sphere patch nearest the x axis to the face x = a, Y to y = b, Z to
    z = c. The section z = 0 (block Z lies above it)::

          y
        b +-------------+
          |  Y        / |
          |         /   |
          |       /     |
          |--.  /    X  |
          |   \/        |
          o----+--------+-- x
        notch  r        a

    The sphere octant is split into three patches like a cubed sphere: the
    patch of block X is the central projection of the face x = 1 of the unit
    cube, with the equiangular map ``u = tan(pi/4 s)`` for even angles. Each
    patch has ``n x n`` elements. Block X's far side is the whole face
    ``x = a`` with the uniform ``(n + 1) x (n + 1)`` node grid that
    ``box(..., divisions=(., n, n))`` has there (and so for Y and Z), so a box
    of matching divisions stitches onto each far face. Nodes between the sphere
    and the far face lie on straight lines, ``nr`` elements radially.

    Parameters
    ----------
    size : (3,) array_like of float
        Edge lengths ``a, b, c`` of the box, all positive.
    notch_radius : float
        Radius of the notch, below ``MAX_NOTCH_FRACTION`` (0.95) times the
        smallest edge length.
    divisions : (2,) sequence of int
        ``(n, nr)``: elements along each edge of a sphere patch (and of a far
        face), and elements from the sphere to the far faces.
    origin : (3,) array_like of float
        The corner with the smallest coordinates, the centre of the sphere;
        default ``(0, 0, 0)``.
    grading : float, optional
        Ratio of successive radial element sizes from the sphere outwards
        (see :func:`stitchmesh.shapes.spacing`); above 1 the mesh is compacted
        toward the notch. Default uniform.
    name : str
        Name of the mesh and of its cell set.
    order : int
        1 for ``hexahedron`` cells, 2 for cells with mid nodes:
        ``hexahedron27`` (Lagrange), or ``hexahedron20`` with
        ``serendipity=True``. Mid nodes are placed by the shape's own mapping
        at the parameter midpoints of the elements (the mid nodes of the notch
        are on the sphere, those of the far faces at the midpoints of their
        uniform grids).
    serendipity : bool
        With ``order=2``, ``hexahedron20`` cells (no face or cell centres)
        instead of ``hexahedron27``.

    Returns
    -------
    Mesh
        ``3 n^2 nr`` hexahedra and ``(3 n^2 + 3 n + 1)(nr + 1)`` nodes
        (``(4, 3)``: 144 and 244, rows 1 and 3 of Table 1); block X's nodes
        and cells first, then Y's and Z's new ones. Node sets: ``notch`` (the
        ``3 n^2 + 3 n + 1`` nodes on the sphere), ``xmin``, ``ymin``, ``zmin``
        (the flat parts on the planes x = 0, y = 0, z = 0, ``(2 n + 1)(nr + 1)``
        nodes each: 36 for ``(4, 3)``) and ``xmax``, ``ymax``, ``zmax`` (the
        far faces, ``(n + 1)^2`` nodes each). With ``order=2`` and
        ``hexahedron27`` cells, these counts for the doubled divisions
        ``(2 n, 2 nr)``; ``hexahedron20`` cells leave out the face and cell
        centres.

    Raises
    ------
    ValueError
        If a size is not positive, `notch_radius` is not positive or too large,
        `divisions` are not two positive integers, or `grading` is not a
        positive ratio.
    """
    size = check_positive(size, 3, "size")
    radius = float(check_positive(notch_radius, 1, "notch_radius")[0])
    n, nr = check_divisions(divisions, 2)
    origin = check_points(origin, (3,), "origin")
    (ratio,) = check_grading(grading, 1)
    order, serendipity = check_order(order, serendipity)
    check_size(3 * n * n * nr, 3, order, "a box with a spherical notch")
    limit = MAX_NOTCH_FRACTION * float(size.min())
    if radius >= limit:
        raise ParameterError(
            f"expected a positive number below {MAX_NOTCH_FRACTION} * min(size) = "
            f"{limit:g} (the notch must leave room for the elements), got {radius:g}",
            field="notch_radius"
        )
    t = node_parameters(nr, ratio, order)
    blocks = []
    for axis in range(3):
        first, second = _AXES[(axis + 1) % 3], _AXES[(axis + 2) % 3]
        sides = {"i0": f"{first}min", "j0": f"{second}min", "k0": "notch",
                 "k1": f"{_AXES[axis]}max"}
        blocks.append(block_mesh(_notch_block(size, radius, n, t, axis, order), name, sides,
                                 order))
    joined = _join_notch_blocks(blocks, order * n, order * nr).with_name(name)
    return _placed(finish_order(joined, serendipity), origin)


def _placed(mesh: Mesh, origin: np.ndarray) -> Mesh:
    """`mesh`, built with its smallest corner at 0, moved to `origin`."""
    return mesh.translated(origin) if origin.any() else mesh


def _join_notch_blocks(blocks: list[Mesh], n: int, nr: int) -> Mesh:
    """Stitch the blocks X, Y, Z of the notched box by Theorem 2's rule.

    The coincident nodes (the paper's sets A and B) are known from the block
    structure, so they are passed to :func:`stitchmesh.stitch.join` rather
    than searched for: with grid ``[i, j, k]`` of frames (y, z, x), (z, x, y)
    and (x, y, z), ``X[n, j, k] = Y[j, n, k]``, ``X[i, n, k] = Z[n, i, k]`` and
    ``Y[n, j, k] = Z[j, n, k]`` (the three ruled interfaces). `n` and `nr`
    count node intervals of the grids (twice the cells with mid nodes).
    """
    index = np.arange((n + 1) ** 2 * (nr + 1)).reshape((n + 1, n + 1, nr + 1), order="F")
    block_x, block_y, block_z = blocks

    def coincidence(a_nodes, b_nodes):
        b_nodes, first = np.unique(np.concatenate(b_nodes), return_index=True)
        return Coincidence(np.concatenate(a_nodes)[first], b_nodes, 0.0)

    xy = coincidence([index[n].ravel()], [index[:, n].ravel()])
    joined = join(block_x, block_y, xy)
    # numbers of Y's nodes in the joined mesh (Theorem 2: i -> i + n1 - z, or the partner)
    local = np.arange(block_y.n)
    number_y = local + block_x.n - np.searchsorted(xy.b_nodes, local)
    number_y[xy.b_nodes] = xy.a_nodes
    xyz = coincidence([index[:, n].ravel(), number_y[index[n].ravel()]],
                      [index[n].ravel(), index[:, n].ravel()])
    return join(joined, block_z, xyz)


def extrude(section: Mesh, height, divisions, *, grading=None, name: str | None = None
            ) -> Mesh:
    """Quadrangular prisms (hexahedra) swept from a 2D quad mesh along z.

    Parameters
    ----------
    section : Mesh
        A ``"quad"``, ``"quad8"`` or ``"quad9"`` mesh with dim 2 points,
        positively oriented (every :class:`~stitchmesh.Mesh` of quads in the
        plane is). The order of the prisms follows it: ``hexahedron``,
        ``hexahedron20`` or ``hexahedron27``.
    height : float
        Thickness of the extrusion, positive; the prisms fill
        ``0 <= z <= height``.
    divisions : int
        Number of element layers along z.
    grading : float, optional
        Ratio of successive layer thicknesses (see
        :func:`stitchmesh.shapes.spacing`); default uniform. With mid nodes,
        the mid level of each layer is halfway through it.
    name : str, optional
        Name of the mesh; default the name of `section`.

    Returns
    -------
    Mesh
        For linear quads, ``n2d (nz + 1)`` nodes (``nz = divisions``) numbered
        layer by layer (node ``i`` of layer ``k`` is ``i + k n2d``) and ``m2d nz``
        hexahedra likewise (cell ``j`` of layer ``k`` is ``j + k m2d``),
        bottom face the 2D quad. With mid nodes there are ``2 nz + 1``
        node levels, numbered level by level; a ``quad9`` mesh is copied whole
        to every level, a ``quad8`` mesh keeps only its corner nodes at the
        mid levels (the mid nodes of the vertical edges). Each 2D node set
        becomes the set of its nodes on every level (a lateral face), each 2D
        cell set the set of its prisms; ``zmin`` and ``zmax`` hold the nodes of
        the first and last level (replacing 2D sets of those names).

    Raises
    ------
    ValueError
        If `section` is not a 2D quad mesh, `height` is not positive,
        `divisions` is not a positive integer or `grading` is not a positive ratio.
    """
    solid_type_of(section)
    height = float(check_positive(height, 1, "height")[0])
    if height > MAX_COORDINATE:
        raise ParameterError(field="height", value=height,
                             expected=f"at most {MAX_COORDINATE:g} (distances would overflow)")
    (nz,) = check_divisions(divisions, 1)
    (ratio,) = check_grading(grading, 1)
    order = cell_type_info(section.cell_type).order
    check_size(section.m * nz, 3, order, "an extrusion", field="divisions")
    z = height * node_parameters(nz, ratio, order)
    levels = np.empty((len(z), section.n, 3))
    levels[..., :2] = section.points
    levels[..., 2] = z[:, None]
    # Positive by construction: a counter-clockwise quad below its copy shifted up (with
    # mid nodes: the 2D map, positive at the corner and mid-edge nodes, times dz/dzeta > 0).
    return layered(section, levels, level_sets={"zmin": 0, "zmax": -1}, name=name)




_RECESS_SETS = {"left": "xmin", "right": "xmax", "bottom": "ymin", "top": "ymax",
                "notch": "recess"}


def box_with_cylindrical_recess(size, recess_radius, divisions, *, recess_x=None,
                                origin=(0.0, 0.0, 0.0), grading=None,
                                name: str = "box_with_cylindrical_recess", order: int = 1,
                                serendipity: bool = False) -> Mesh:
    r"""A box with a cylindrical recess along z cut into its top face (the paper's
    rectangular prism with a lateral cylindrical recess, subarea type 3 of section 5).

    The body is the box ``[0, a] x [0, b] x [0, c]`` (shifted by `origin`)
    without the cylinder of radius `recess_radius` whose axis is the line
    ``x = recess_x, y = b`` parallel to z: a half cylinder along the middle of
    the face y = b, or, with `recess_x` 0 or ``a``, a quarter cylinder along
    that lateral edge. It is one structured
    block, the extrusion (:func:`extrude`) of the 2D C-grid
    :func:`~stitchmesh.shapes.notched_rectangle` of the section z = 0::

          y                    half cylinder             quarter cylinder (recess_x=0)
          |
        b +------.     .------+          .------------+
          |       `---'       |           `--.        |
          |     (radial       |               \       |
          |       lines)      |               |       |
          o-------------------+-- x       o---+-------+

    Parameters
    ----------
    size : (3,) array_like of float
        Edge lengths ``a, b, c`` of the box, all positive.
    recess_radius : float
        Radius of the recess, positive, below ``b`` and below the distance
        from the axis to both faces x = 0 and x = a (to the far one for an
        edge recess).
    divisions : (4,) sequence of int
        ``(nx, ny, nz, nr)``: elements along the bottom (y = 0), along each
        side face (x = 0, x = a) that is not cut by the recess, along z, and
        radially between those faces and the recess. The outer faces have
        uniform node grids, so they conform to a :func:`box`.
    recess_x : float, optional
        x of the recess axis relative to `origin`, in ``[0, a]``; default
        ``a / 2`` (half cylinder); 0 or ``a`` put a quarter cylinder along that
        edge.
    origin : (3,) array_like of float
        The corner with the smallest coordinates; default ``(0, 0, 0)``.
    grading : float, optional
        Radial grading as in :func:`~stitchmesh.shapes.notched_rectangle`:
        above 1 the mesh is compacted toward the recess. The z layers are
        uniform.
    name : str
        Name of the mesh and of its cell set.
    order : int
        1 for ``hexahedron`` cells, 2 for ``hexahedron27`` (or
        ``hexahedron20`` with ``serendipity=True``): the extruded ``quad9``
        (``quad8``) section, whose mid nodes on the recess are on the cylinder.
    serendipity : bool
        With ``order=2``, ``hexahedron20`` cells instead of ``hexahedron27``.

    Returns
    -------
    Mesh
        ``N nr nz`` hexahedra and ``(N + 1)(nr + 1)(nz + 1)`` nodes, with
        ``N = nx + 2 ny`` (half cylinder) or ``N = nx + ny`` (quarter
        cylinder), numbered layer by layer as by :func:`extrude` (level by
        level with mid nodes, ``(2 N + 1)(2 nr + 1)(2 nz + 1)`` nodes for
        ``hexahedron27``). Node sets: ``recess`` (the cylindrical surface),
        ``xmin``, ``xmax``, ``ymin``, ``ymax`` (the flat parts of the faces
        x = 0, x = a, y = 0 and the strips of y = b beside the recess),
        ``zmin``, ``zmax``.

    Raises
    ------
    ValueError
        Naming the parameter: non-positive sizes, a radius that does not fit
        (``recess_radius``), an axis outside ``[0, a]`` (``recess_x``), bad
        divisions or grading.
    """
    a, b, c = (float(s) for s in check_positive(size, 3, "size"))
    radius = float(check_positive(recess_radius, 1, "recess_radius")[0])
    nx, ny, nz, nr = check_divisions(divisions, 4)
    origin = check_points(origin, (3,), "origin")
    xc = 0.5 * a if recess_x is None else recess_x
    if not (is_finite_real(xc) and 0.0 <= xc <= a):
        raise ParameterError(field="recess_x", value=recess_x,
                             expected=f"a number in [0, size[0]] = [0, {a:g}]")
    room = a - xc if xc == 0.0 else xc if xc == a else min(xc, a - xc)
    if not (radius < room and radius < b):
        raise ParameterError(
            f"expected a recess that fits in the box (radius < {min(room, b):g}: "
            f"below b = {b:g} and the distance {room:g} from the axis to the "
            f"{'far side face' if xc in (0.0, a) else 'side faces'}), got {radius:g}",
            field="recess_radius"
        )
    section = notched_rectangle((a, b), (radius, radius), (nx, ny, nr), notch_x=recess_x,
                                grading=grading, name=name, order=order,
                                serendipity=serendipity)
    solid = extrude(section, c, nz, name=name)
    node_sets = {_RECESS_SETS.get(k, k): v for k, v in solid.node_sets.items()}
    return _placed(with_side_facets(Mesh.from_trusted(solid.points, solid.cells, solid.cell_type,
                                                  node_sets, dict(solid.cell_sets), name)),
                   origin)


def _spherical_notch_layout() -> Layout:
    far, flat = ("xmax", "ymax", "zmax"), ("xmin", "ymin", "zmin")
    sides = {}
    for i, a in enumerate(far):
        for b in far[i + 1:]:
            sides[f"{a} {b}"] = "n"
        for b in flat:
            if b[0] != a[0]:
                sides[f"{a} {b}"] = "n"
    for i, a in enumerate(flat):
        for b in flat[i + 1:]:
            sides[f"{a} {b}"] = "nr"
        sides[f"{a} notch"] = "2 n"
    return layout("n nr", sides, follow=[f"{a} notch" for a in flat])


def _recess_layout(params) -> Layout:
    return extruded(notched_layout(params), names=("nx", "ny", "nz", "nr"),
                    rename={"left": "xmin", "right": "xmax", "bottom": "ymin", "top": "ymax",
                            "notch": "recess"}, z_slot=("divisions", 2),
                    section_slots=[("divisions", 0), ("divisions", 1), ("divisions", 3)])


MODEL_SHAPES = {
    "box": shape_spec(box, {
        "size": param("number|numbers", 3, positive=True, doc=SIZE + "; default [1, 1, 1]"),
        "divisions": param("integers", 3, positive=True, doc="(nx, ny, nz): elements along "
                                                             "x, y, z; default [1, 1, 1]"),
        "origin": param("numbers", 3, doc=ORIGIN),
        "grading": param("number|numbers", 3, positive=True, doc=GRADING),
    }, 3, "a rectangular prism (type 1 of section 5)", layout=layout("nx ny nz", box_edges())),
    "box_with_spherical_notch": shape_spec(box_with_spherical_notch, {
        "size": param("number|numbers", 3, True, True, doc=SIZE),
        "notch_radius": param("number", required=True, positive=True,
                              doc="radius of the sphere octant cut away at origin"),
        "divisions": param("integers", 2, True, True, doc="(n, nr): per patch edge, "
                                                          "radially"),
        "origin": param("numbers", 3, doc=ORIGIN + " (the centre of the sphere)"),
        "grading": param("number", positive=True, doc=RADIAL_GRADING),
    }, 3, "a prism with a spherical notch at the apex (type 2 of section 5)",
        layout=_spherical_notch_layout()),
    "box_with_cylindrical_recess": shape_spec(box_with_cylindrical_recess, {
        "size": param("number|numbers", 3, True, True, doc=SIZE),
        "recess_radius": param("number", required=True, positive=True,
                               doc="radius of the recess"),
        "divisions": param("integers", 4, True, True,
                           doc="(nx, ny, nz, nr): along the bottom, each outer side face, z, "
                               "radially"),
        "recess_x": param("number", doc="x of the recess axis relative to origin, in "
                                        "[0, size[0]]; default size[0]/2; 0 or size[0]: a "
                                        "quarter cylinder along that edge"),
        "origin": param("numbers", 3, doc=ORIGIN),
        "grading": param("number", positive=True, doc=RADIAL_GRADING),
    }, 3, "a prism with a lateral cylindrical recess (type 3 of section 5)",
        layout=_recess_layout),
    "extrude": shape_spec(extrude, {
        "section": param("section", required=True,
                         doc="a 2D subarea table (shape, parameters, transforms, sets)"),
        "height": param("number", required=True, positive=True, doc="thickness along z"),
        "divisions": param("integer", required=True, positive=True,
                           doc="element layers along z"),
        "grading": param("number", positive=True, doc="ratio of successive layer "
                                                      "thicknesses"),
    }, 3, "hexahedra swept along z from a 2D section",
        layout=lambda _params, section: extruded(section)),
}
"""The model file's shapes of this module (:mod:`stitchmesh.shapes.spec`)."""
