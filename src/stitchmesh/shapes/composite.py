"""Composite shapes: bodies the paper builds from several elementary subareas, in one call.

Each composite shape is a set of elementary subareas placed around a hole or
cavity at the centre of a rectangle or box and stitched by the one rule of
Theorems 1-3 (:func:`stitchmesh.composition.compose`):

=============================== ========================================================
shape                           parts, in the order of stitching
=============================== ========================================================
:func:`rectangle_with_hole`     four :func:`~stitchmesh.shapes.notched_rectangle` with a
                                quarter-elliptic notch in a corner (example 1's cavity)
:func:`box_with_spherical_cavity` eight :func:`~stitchmesh.shapes.box_with_spherical_notch`
:func:`box_with_cylindrical_hole` four :func:`~stitchmesh.shapes.box_with_cylindrical_recess`
                                with a quarter-cylinder recess along an edge
=============================== ========================================================

``<shape>(...)`` returns the stitched :class:`~stitchmesh.Mesh`;
``<shape>_parts(...)`` (same parameters) returns the parts, so that
``compose(rectangle_with_hole_parts(...))`` gives the composition report with
one row per part, as a model file's build does. The parts are the quarters
(octants) of the body, named ``<name>_ll``, ``<name>_lr``, ``<name>_ur``,
``<name>_ul`` (lower/upper, left/right; in 3D with ``_b`` or ``_t`` for the
bottom and top half in z). Each part's cells are in the cell set of its own
name and in the cell set `name`; the node and facet sets are the outer sides of
the whole body (``left``, ``right``, ``bottom``, ``top`` in 2D; ``xmin`` ...
``zmax`` in 3D) and the surface of the hole (``hole``) or cavity
(``cavity``); the sides the parts share are in no set.

``divisions`` count the elements along each whole side of the rectangle or
box (so the counts along x and y, and along z for the cavity, are even: each
part takes half), with the radial count last, as for the elementary shapes.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from contextlib import contextmanager

import numpy as np

from ..errors import InputError, ParameterError
from ..mesh import Mesh
from ._grid import check_divisions, check_points, check_positive
from .planar import notched_rectangle
from .solid import box_with_cylindrical_recess, box_with_spherical_notch
from .spec import (
    ORIGIN,
    RADIAL_GRADING,
    SIZE,
    Layout,
    box_edges,
    layout,
    param,
    radial_length,
    shape_spec,
)

__all__ = [
    "MODEL_SHAPES",
    "box_with_cylindrical_hole",
    "box_with_cylindrical_hole_parts",
    "box_with_spherical_cavity",
    "box_with_spherical_cavity_parts",
    "rectangle_with_hole",
    "rectangle_with_hole_parts",
]

# the quarters around the hole, in the order of stitching (each shares a side with the one
# before it): (suffix, mirror in x, mirror in y)
_QUARTERS = (("ll", True, False), ("lr", False, False), ("ur", False, True),
             ("ul", True, True))


@contextmanager
def _fields(names: Mapping[str, str]):
    """Errors of a part's parameters re-raised naming the composite's parameters."""
    try:
        yield
    except InputError as error:
        if error.field not in names:
            raise
        raise type(error)(error.detail, field=names[error.field], value=error.value,
                          expected=error.expected) from None


def _even(divisions: tuple[int, ...], axes: int, name: str = "divisions") -> None:
    if any(d % 2 for d in divisions[:axes]):
        raise ParameterError(f"expected even counts along the {'xyz'[:axes]} sides (each "
                             f"half of the body takes half of them), got {list(divisions)}",
                             field=name)


def _fits(radii: np.ndarray, half: np.ndarray, name: str, what: str) -> None:
    if not (radii < half).all():
        raise ParameterError(f"the {what} must fit inside the body: expected radii below "
                             f"half the size {half.tolist()}, got {radii.tolist()}",
                             field=name)


def _key(value):
    """`value` as a key that tells apart what the shapes may treat apart (1, 1.0 and True;
    0.0 and -0.0): lists and arrays as tuples, numbers by type and repr."""
    if isinstance(value, (list, tuple, np.ndarray)):
        return tuple(_key(v) for v in value)
    if value is None or isinstance(value, (bool, int, float, str, np.generic)):
        return type(value).__name__, repr(value)
    raise TypeError(f"no key for {type(value).__name__}")


_PIECES: dict = {}
"""The pieces of the last :data:`_KEPT` composites made, by their arguments (of those
with at most :data:`_KEPT_CELLS` cells: a big composite's meshing costs little beside
its size, and is not held after the build)."""
_KEPT = 4
_KEPT_CELLS = 100_000


def _pieces(make: Callable[..., tuple[Mesh, ...]], *args) -> tuple[Mesh, ...]:
    """``make(*args)``: a composite's pieces before they are placed, each named by its
    suffix; the same pieces (read-only meshes) again for the same arguments, so that the
    rows of a body, one subarea each, mesh their pieces once."""
    try:
        key = (make, _key(args))
    except TypeError:  # not a number or a list of them: make names the bad parameter
        return make(*args)
    pieces = _PIECES.pop(key, None)
    if pieces is None:
        pieces = make(*args)
    if sum(piece.m for piece in pieces) > _KEPT_CELLS:
        return pieces
    _PIECES[key] = pieces  # the most recent last
    while len(_PIECES) > _KEPT:
        _PIECES.pop(next(iter(_PIECES)))
    return pieces


def _named(piece: Mesh, name: str) -> Mesh:
    return piece.with_name(f"{name}_{piece.name}")


def _part(mesh: Mesh, renames: Mapping[str, str], whole: str) -> Mesh:
    """`mesh` with only the sets in `renames` (old: new name) and its cells also in the
    cell set `whole`."""
    nodes, facets = {}, {}
    joined = False  # two sets under one name: checked and sorted again
    for old, new in renames.items():
        joined |= new in nodes
        nodes[new] = np.union1d(nodes[new], mesh.node_sets[old]) if new in nodes \
            else mesh.node_sets[old]
        if old in mesh.facet_sets:
            facets[new] = (np.concatenate([facets[new], mesh.facet_sets[old]])
                           if new in facets else mesh.facet_sets[old])
    everything = np.arange(mesh.m, dtype=np.intp)
    everything.setflags(write=False)
    cells = {**mesh.cell_sets, whole: everything}
    if joined:
        return mesh.with_sets(nodes, cells, facets, replace=True)
    return Mesh.from_trusted(mesh.points, mesh.cells, mesh.cell_type, nodes, cells, mesh.name,
                             mesh.boundary, facets, frozen_sets=True)


def _composed(parts: tuple[Mesh, ...], name: str) -> Mesh:
    from ..composition import compose

    mesh, _ = compose(parts, name=name)
    return mesh


def rectangle_with_hole_parts(size, hole_radii, divisions, *, origin=(0.0, 0.0),
                              grading=None, name: str = "rectangle_with_hole",
                              order: int = 1, serendipity: bool = False) -> tuple[Mesh, ...]:
    """The four parts of :func:`rectangle_with_hole`, in the order of stitching.

    Returns
    -------
    tuple of 4 Mesh
        Corner-notched rectangles ``(w/2, h/2)``, named ``<name>_ll``,
        ``_lr``, ``_ur``, ``_ul``.
    """
    size = check_positive(size, 2, "size")
    radii = check_positive(hole_radii, 2, "hole_radii")
    nx, ny, nr = check_divisions(divisions, 3)
    _even((nx, ny), 2)
    origin = check_points(origin, (2,), "origin")
    half = size / 2
    _fits(radii, half, "hole_radii", "hole")
    centre = origin + half
    pieces = _pieces(_notched_quarters, half, radii, (nx // 2, ny // 2, nr), grading, order,
                     serendipity)
    parts = []
    for piece, (_, flip_x, flip_y) in zip(pieces, _QUARTERS, strict=True):
        piece = _named(piece, name).translated(centre - (0.0, half[1]))
        parts.append(_part(piece, {"notch": "hole", "bottom": "top" if flip_y else "bottom",
                                   "right": "left" if flip_x else "right"}, name))
    return tuple(parts)


def _notched_quarters(half, radii, divisions, grading, order, serendipity):
    pieces = []
    for suffix, flip_x, flip_y in _QUARTERS:
        with _fields({"notch_radii": "hole_radii"}):
            piece = notched_rectangle(half, radii, divisions, notch_x=0.0, grading=grading,
                                      name=suffix, order=order, serendipity=serendipity)
        # the notch is at the piece's top-left corner (0, h/2): turn it onto the centre
        # mirrors, not a turn by 180 degrees: exact coordinates (sin(pi) is not 0)
        if flip_x:
            piece = piece.mirrored("x")
        if flip_y:
            piece = piece.mirrored("y", point=(0.0, half[1]))
        pieces.append(piece)
    return tuple(pieces)


def rectangle_with_hole(size, hole_radii, divisions, *, origin=(0.0, 0.0), grading=None,
                        name: str = "rectangle_with_hole", order: int = 1,
                        serendipity: bool = False) -> Mesh:
    """A rectangle with an elliptic hole at its centre, from four corner-notched rectangles.

    The rectangle is ``[0, w] x [0, h]`` (``size = (w, h)``) shifted by
    `origin`; the hole is the ellipse with semi-axes ``hole_radii = (a, b)``
    centred in it. Each quarter is a :func:`notched_rectangle` ``w/2 x h/2``
    with the notch in the corner at the centre (the paper's example 1 builds
    its cavity so), placed by mirrors and stitched in the order
    lower left, lower right, upper right, upper left::

        +--------top--------+
        |  ul     |    ur   |
        left   ( hole )   right
        |  ll     |    lr   |
        +-------bottom------+

    Parameters
    ----------
    size : float or (2,) array_like of float
        Sides ``(w, h)``, positive.
    hole_radii : float or (2,) array_like of float
        Semi-axes ``(a, b)`` of the hole (one number: a circle), ``a < w/2``,
        ``b < h/2``.
    divisions : (3,) sequence of int
        ``(nx, ny, nr)``: elements along the bottom and top (nx, even), along
        the left and right sides (ny, even), and radially from the outer side
        to the hole (nr). The hole has ``2 (nx + ny)`` elements.
    origin : (2,) array_like of float
        The bottom-left corner; default ``(0, 0)``.
    grading : float, optional
        Radial grading; above 1 the mesh is compacted at the hole.
    name : str
        Name of the mesh and of the cell set of all its cells (the parts' cells
        are also in ``<name>_ll`` ...).
    order, serendipity
        As for :func:`notched_rectangle`.

    Returns
    -------
    Mesh
        ``2 nr (nx + ny)`` quads, with node and facet sets ``left``, ``right``,
        ``bottom``, ``top`` and ``hole``.

    Raises
    ------
    ParameterError
        Naming the parameter: sizes or radii not positive, a hole that does not
        fit, odd divisions along a side.
    """
    return _composed(rectangle_with_hole_parts(
        size, hole_radii, divisions, origin=origin, grading=grading, name=name, order=order,
        serendipity=serendipity), name)


def box_with_cylindrical_hole_parts(size, hole_radius, divisions, *,
                                    origin=(0.0, 0.0, 0.0), grading=None,
                                    name: str = "box_with_cylindrical_hole", order: int = 1,
                                    serendipity: bool = False) -> tuple[Mesh, ...]:
    """The four parts of :func:`box_with_cylindrical_hole`, in the order of stitching.

    Returns
    -------
    tuple of 4 Mesh
        Boxes ``(a/2, b/2, c)`` with a quarter-cylinder recess along an edge,
        named ``<name>_ll``, ``_lr``, ``_ur``, ``_ul``.
    """
    size = check_positive(size, 3, "size")
    radius = float(check_positive(hole_radius, 1, "hole_radius")[0])
    nx, ny, nz, nr = check_divisions(divisions, 4)
    _even((nx, ny), 2)
    origin = check_points(origin, (3,), "origin")
    half = size / 2
    _fits(np.array([radius, radius]), half[:2], "hole_radius", "hole")
    corner = origin + (half[0], 0.0, 0.0)
    pieces = _pieces(_recessed_quarters, (half[0], half[1], size[2]), radius,
                     (nx // 2, ny // 2, nz, nr), grading, order, serendipity)
    parts = []
    for piece, (_, flip_x, flip_y) in zip(pieces, _QUARTERS, strict=True):
        piece = _named(piece, name).translated(corner)
        parts.append(_part(piece, {"recess": "hole", "ymin": "ymax" if flip_y else "ymin",
                                   "xmax": "xmin" if flip_x else "xmax", "zmin": "zmin",
                                   "zmax": "zmax"}, name))
    return tuple(parts)


def _recessed_quarters(size, radius, divisions, grading, order, serendipity):
    pieces = []
    for suffix, flip_x, flip_y in _QUARTERS:
        with _fields({"recess_radius": "hole_radius"}):
            piece = box_with_cylindrical_recess(size, radius, divisions, recess_x=0.0,
                                                grading=grading, name=suffix, order=order,
                                                serendipity=serendipity)
        # mirrors, not a turn by 180 degrees: exact coordinates (sin(pi) is not 0)
        if flip_x:
            piece = piece.mirrored("x")
        if flip_y:
            piece = piece.mirrored("y", point=(0.0, size[1], 0.0))
        pieces.append(piece)
    return tuple(pieces)


def box_with_cylindrical_hole(size, hole_radius, divisions, *, origin=(0.0, 0.0, 0.0),
                              grading=None, name: str = "box_with_cylindrical_hole",
                              order: int = 1, serendipity: bool = False) -> Mesh:
    """A plate (box) with a cylindrical hole through it along z, from four recessed boxes.

    The box is ``[0, a] x [0, b] x [0, c]`` (``size = (a, b, c)``) shifted by
    `origin`; the hole is the cylinder of radius `hole_radius` whose axis is
    the line through the centre of the faces z = 0 and z = c. Each quarter is
    a :func:`box_with_cylindrical_recess` ``a/2 x b/2 x c`` with a quarter
    cylinder along its edge at the axis (the paper's type 3), placed as the
    quarters of :func:`rectangle_with_hole`: it is that shape's section,
    extruded.

    Parameters
    ----------
    size : float or (3,) array_like of float
        Edge lengths ``(a, b, c)``, positive.
    hole_radius : float
        Radius of the hole, below ``a/2`` and ``b/2``.
    divisions : (4,) sequence of int
        ``(nx, ny, nz, nr)``: elements along x (even), along y (even), along z
        (the layers) and radially from the outer faces to the hole.
    origin : (3,) array_like of float
        The corner with the smallest coordinates; default ``(0, 0, 0)``.
    grading : float, optional
        Radial grading; above 1 the mesh is compacted at the hole.
    name, order, serendipity
        As for :func:`rectangle_with_hole`.

    Returns
    -------
    Mesh
        ``2 nz nr (nx + ny)`` hexahedra, with node and facet sets ``xmin``,
        ``xmax``, ``ymin``, ``ymax``, ``zmin``, ``zmax`` and ``hole``.

    Raises
    ------
    ParameterError
        Naming the parameter, as for :func:`rectangle_with_hole`.
    """
    return _composed(box_with_cylindrical_hole_parts(
        size, hole_radius, divisions, origin=origin, grading=grading, name=name, order=order,
        serendipity=serendipity), name)


# the octants around the cavity, each sharing a face with the one before (a Gray code):
# (suffix, mirror in x, mirror in y, mirror in z)
_OCTANTS = (("ll_b", True, False, True), ("lr_b", False, False, True),
            ("ur_b", False, True, True), ("ul_b", True, True, True),
            ("ul_t", True, True, False), ("ur_t", False, True, False),
            ("lr_t", False, False, False), ("ll_t", True, False, False))


def box_with_spherical_cavity_parts(size, cavity_radius, divisions, *,
                                    origin=(0.0, 0.0, 0.0), grading=None,
                                    name: str = "box_with_spherical_cavity", order: int = 1,
                                    serendipity: bool = False) -> tuple[Mesh, ...]:
    """The eight parts of :func:`box_with_spherical_cavity`, in the order of stitching.

    Returns
    -------
    tuple of 8 Mesh
        Boxes ``(a/2, b/2, c/2)`` with a sphere octant cut away at the corner at
        the centre, named ``<name>_ll_b`` ... ``<name>_ll_t``.
    """
    size = check_positive(size, 3, "size")
    radius = float(check_positive(cavity_radius, 1, "cavity_radius")[0])
    n, nr = check_divisions(divisions, 2)
    if n % 2:
        raise ParameterError(f"expected an even count along each edge (each half of the box "
                             f"takes half of it), got {list(divisions)}", field="divisions")
    origin = check_points(origin, (3,), "origin")
    half = size / 2
    centre = origin + half
    pieces = _pieces(_notched_octants, half, radius, (n // 2, nr), grading, order, serendipity)
    parts = []
    for piece, (_, *flips) in zip(pieces, _OCTANTS, strict=True):
        renames = {"notch": "cavity"}
        for axis, flip in zip("xyz", flips, strict=True):
            renames[f"{axis}max"] = f"{axis}min" if flip else f"{axis}max"
        parts.append(_part(_named(piece, name).translated(centre), renames, name))
    return tuple(parts)


def _notched_octants(half, radius, divisions, grading, order, serendipity):
    pieces = []
    for suffix, *flips in _OCTANTS:
        with _fields({"notch_radius": "cavity_radius"}):
            piece = box_with_spherical_notch(half, radius, divisions, grading=grading,
                                             name=suffix, order=order,
                                             serendipity=serendipity)
        for axis, flip in zip("xyz", flips, strict=True):
            if flip:
                piece = piece.mirrored(axis)
        pieces.append(piece)
    return tuple(pieces)


def box_with_spherical_cavity(size, cavity_radius, divisions, *, origin=(0.0, 0.0, 0.0),
                              grading=None, name: str = "box_with_spherical_cavity",
                              order: int = 1, serendipity: bool = False) -> Mesh:
    """A box with a spherical cavity at its centre, from eight spherically notched boxes.

    The box is ``[0, a] x [0, b] x [0, c]`` (``size = (a, b, c)``) shifted by
    `origin`; the cavity is the ball of radius `cavity_radius` at its centre.
    Each octant is a :func:`box_with_spherical_notch` ``a/2 x b/2 x c/2`` (the
    paper's type 2, three cubed-sphere blocks) with the notch at the centre,
    placed by mirrors; they are stitched half by half, each sharing a face with
    the one before it.

    Parameters
    ----------
    size : float or (3,) array_like of float
        Edge lengths ``(a, b, c)``, positive.
    cavity_radius : float
        Radius of the cavity, below 0.95 times the smallest half edge.
    divisions : (2,) sequence of int
        ``(n, nr)``: elements along each edge of the box (n, even: each octant
        has ``n/2`` along each edge of its sphere patches) and radially from
        the outer faces to the cavity.
    origin : (3,) array_like of float
        The corner with the smallest coordinates; default ``(0, 0, 0)``.
    grading : float, optional
        Radial grading; above 1 the mesh is compacted at the cavity.
    name, order, serendipity
        As for :func:`rectangle_with_hole`.

    Returns
    -------
    Mesh
        ``6 n^2 nr`` hexahedra, with node and facet sets ``xmin``,
        ``xmax``, ``ymin``, ``ymax``, ``zmin``, ``zmax`` and ``cavity``.

    Raises
    ------
    ParameterError
        Naming the parameter: sizes or radius not positive, a cavity that does
        not fit, an odd count of divisions.
    """
    return _composed(box_with_spherical_cavity_parts(
        size, cavity_radius, divisions, origin=origin, grading=grading, name=name,
        order=order, serendipity=serendipity), name)



def _composite_box(names: str, extra, follow, factors, lengths) -> Layout:
    sides = dict(box_edges())
    if names.split()[0] == "n":  # one count along every edge of the box
        sides = {key: "n" for key in sides}
    return layout(names, {**sides, **extra}, follow=follow, factors=factors, lengths=lengths)


# each part (a quarter or an eighth) has half the counts: the layouts' factors are 2
MODEL_SHAPES = {
    "rectangle_with_hole": shape_spec(rectangle_with_hole_parts, {
        "size": param("number|numbers", 2, True, True, doc=SIZE),
        "hole_radii": param("number|numbers", 2, True, True,
                            doc="semi-axes (a, b) of the hole at the centre (one number: a "
                                "circle)"),
        "divisions": param("integers", 3, True, True,
                           doc="(nx, ny, nr): along the bottom/top and left/right sides "
                               "(even), radially"),
        "origin": param("numbers", 2, doc=ORIGIN),
        "grading": param("number", positive=True, doc=RADIAL_GRADING),
    }, 2, "a rectangle with an elliptic hole: four corner-notched rectangles", True,
        layout("nx ny nr", {"bottom": "nx", "top": "nx", "left": "ny", "right": "ny",
                            "hole": "nx + ny"}, follow=("hole",), factors=(2, 2, 1),
               lengths=radial_length("hole_radii", 2, 2))),
    "box_with_cylindrical_hole": shape_spec(box_with_cylindrical_hole_parts, {
        "size": param("number|numbers", 3, True, True, doc=SIZE),
        "hole_radius": param("number", required=True, positive=True,
                             doc="radius of the hole along z through the centre"),
        "divisions": param("integers", 4, True, True,
                           doc="(nx, ny, nz, nr): along x and y (even), z, radially"),
        "origin": param("numbers", 3, doc=ORIGIN),
        "grading": param("number", positive=True, doc=RADIAL_GRADING),
    }, 3, "a plate with a cylindrical hole through it: four recessed boxes", True,
        _composite_box("nx ny nz nr", {"hole zmin": "nx + ny", "hole zmax": "nx + ny"},
                       ("hole zmin", "hole zmax"), (2, 2, 1, 1),
                       radial_length("hole_radius", 3, 3))),
    "box_with_spherical_cavity": shape_spec(box_with_spherical_cavity_parts, {
        "size": param("number|numbers", 3, True, True, doc=SIZE),
        "cavity_radius": param("number", required=True, positive=True,
                               doc="radius of the spherical cavity at the centre"),
        "divisions": param("integers", 2, True, True,
                           doc="(n, nr): along each edge of the box (even), radially"),
        "origin": param("numbers", 3, doc=ORIGIN),
        "grading": param("number", positive=True, doc=RADIAL_GRADING),
    }, 3, "a box with a spherical cavity: eight spherically notched boxes", True,
        _composite_box("n nr", {}, (), (2, 1), radial_length("cavity_radius", 3, 1))),
}
"""The model file's shapes of this module (:mod:`stitchmesh.shapes.spec`)."""
