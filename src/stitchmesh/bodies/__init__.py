"""Bodies described, not decomposed: a plate with holes, a block with cavities.

:func:`plate_with_holes` and :func:`block_with_cavities` cut the body into
elementary subareas themselves (:mod:`.layout` says how and which layouts are
covered): a ring of :func:`~stitchmesh.shapes.rings.radial_block` sectors
around each hole, plain :func:`~stitchmesh.shapes.rings.tensor_block` blocks
elsewhere, every division chosen from the element size so that all shared
sides conform. The parts are stitched with :func:`~stitchmesh.compose` and the
result renumbered.
"""

from __future__ import annotations

from ..checks import finite_number
from ..composition import compose
from ..errors import ParameterError
from ..mesh import Mesh
from ..renumbering import renumber as renumbered
from .layout import CLEARANCE, MARGIN, SNAP
from .parts import (
    body_parts,
    check_count,
    check_order,
    extruded_parts,
    numbers_of,
    read_holes,
)

__all__ = ["CLEARANCE", "MARGIN", "SNAP", "block_with_cavities", "block_with_cavities_parts",
           "plate_with_holes", "plate_with_holes_parts"]


def plate_with_holes_parts(size, holes, element_size, *, origin=None, thickness=None,
                           layers=None, grading=None, order: int = 1,
                           serendipity: bool = False) -> list[Mesh]:
    """The parts of :func:`plate_with_holes`, in the order of stitching."""
    size = numbers_of(size, 2, "size", positive=True)
    h = finite_number(element_size, "element_size", positive=True)
    origin = [0.0, 0.0] if origin is None else origin
    three = thickness is not None and hasattr(origin, "__len__") and len(origin) == 3
    origin = numbers_of(origin, 3 if three else 2, "origin")
    centers, radii = read_holes(holes, 2, "holes")
    check_order(order, serendipity)
    if grading is not None:
        grading = finite_number(grading, "grading", positive=True)
    if thickness is None and layers is not None:
        raise ParameterError(f"layers goes with thickness; got {layers!r} without it",
                             field="layers", value=layers)
    parts = body_parts(origin[:2], size, centers, radii, h, noun="hole", field="holes",
                       grading=grading,
                       order=order, serendipity=serendipity)
    if thickness is None:
        return parts
    thickness = finite_number(thickness, "thickness", positive=True)
    layers = max(1, round(thickness / h)) if layers is None else check_count(layers, "layers")
    z = float(origin[2]) if len(origin) == 3 else 0.0
    return extruded_parts(parts, thickness, layers, z)


def plate_with_holes(size, holes, element_size, *, origin=None, thickness=None, layers=None,
                     grading=None, order: int = 1, serendipity: bool = False,
                     renumber: bool = True, name: str = "plate_with_holes") -> Mesh:
    """A rectangular plate with elliptic holes at any positions, decomposed automatically.

    Each hole gets a box around it, meshed as one ring of quads between the box
    and the hole (four sectors, one per side of the box, compacted toward the
    hole); the rest of the plate is cut into rectangles along the boxes' sides.
    Every side's divisions follow `element_size`, so all shared sides conform.

    Parameters
    ----------
    size : (2,) sequence of float
        The plate's sides ``(w, h)``.
    holes : sequence of mapping
        Each ``{"center": (x, y), "radius": r}`` (a circle) or ``{"center": (x, y),
        "radii": (a, b)}`` (an ellipse with semi-axes along x and y), in absolute
        coordinates. Holes must keep the clearance: a gap of at least
        :data:`CLEARANCE` (1) times the smaller semi-axis of the smaller hole
        between two holes, along x or along y, and between a hole and the outline.
    element_size : float
        Target element size: every straight side of a part gets
        ``max(1, round(length / element_size))`` elements; the rings' radial
        layers grow from the hole's spacing to this size.
    origin : sequence of float, optional
        The plate's corner with the smallest coordinates (2 numbers, or 3 with
        `thickness`); default 0.
    thickness : float, optional
        Extrude the plate along z to hexahedra of this thickness.
    layers : int, optional
        Element layers through the thickness; default ``round(thickness /
        element_size)``, at least 1.
    grading : float, optional
        Ratio of each ring layer's thickness to the next one's toward the hole;
        default a progression from the hole's element spacing to
        `element_size`.
    order, serendipity
        As for the shapes: ``order=2`` gives ``quad9`` (``quad8``) cells whose
        mid nodes lie on the holes (``hexahedron27``/``hexahedron20`` extruded).
    renumber : bool
        Renumber the stitched mesh for the least half-bandwidth (default).
    name : str
        Name of the mesh.

    Returns
    -------
    Mesh
        Quads (hexahedra with `thickness`). Node and facet sets: ``left``,
        ``right``, ``bottom``, ``top`` (with `thickness`: ``xmin``, ``xmax``,
        ``ymin``, ``ymax``, ``zmin``, ``zmax``) and ``hole_1``, ``hole_2``, ...
        in the order given; a cell set per part (``block_<k>``, ``ring_<k>``
        around hole k).

    Raises
    ------
    BodyLayoutError
        Holes that overlap, cross the outline or keep less than the clearance,
        naming them and the gap.
    ParameterError
        A bad argument, naming it (``holes[2].radius``).
    """
    parts = plate_with_holes_parts(size, holes, element_size, origin=origin,
                                   thickness=thickness, layers=layers, grading=grading,
                                   order=order, serendipity=serendipity)
    return _finished(parts, name, renumber)


def block_with_cavities_parts(size, cavities, element_size, *, origin=None, grading=None,
                              order: int = 1, serendipity: bool = False) -> list[Mesh]:
    """The parts of :func:`block_with_cavities`, in the order of stitching."""
    size = numbers_of(size, 3, "size", positive=True)
    h = finite_number(element_size, "element_size", positive=True)
    origin = numbers_of([0.0, 0.0, 0.0] if origin is None else origin, 3, "origin")
    centers, radii = read_holes(cavities, 3, "cavities")
    check_order(order, serendipity)
    if grading is not None:
        grading = finite_number(grading, "grading", positive=True)
    return body_parts(origin, size, centers, radii, h, noun="cavity", field="cavities",
                      grading=grading,
                      order=order, serendipity=serendipity)


def block_with_cavities(size, cavities, element_size, *, origin=None, grading=None,
                        order: int = 1, serendipity: bool = False, renumber: bool = True,
                        name: str = "block_with_cavities") -> Mesh:
    """A rectangular block with spherical cavities at any positions, all hexahedra.

    Each cavity gets a box around it, meshed as one shell of hexahedra between
    the box and the sphere (six sectors, one per face of the box, each face's
    nodes projected from the centre onto the sphere); the rest of the block is
    cut into boxes along a grid of the boxes' faces.

    Parameters
    ----------
    size : (3,) sequence of float
        Edge lengths ``(a, b, c)``.
    cavities : sequence of mapping
        Each ``{"center": (x, y, z), "radius": r}``, in absolute coordinates, with
        the clearance of :func:`plate_with_holes`.
    element_size, origin, grading, order, serendipity, renumber
        As for :func:`plate_with_holes`.
    name : str
        Name of the mesh.

    Returns
    -------
    Mesh
        Hexahedra; node and facet sets ``xmin`` ... ``zmax`` and ``cavity_1``,
        ``cavity_2``, ...; a cell set per part (``block_<k>``, ``shell_<k>``
        around cavity k).

    Raises
    ------
    BodyLayoutError, ParameterError
        As for :func:`plate_with_holes`.
    """
    parts = block_with_cavities_parts(size, cavities, element_size, origin=origin,
                                      grading=grading, order=order, serendipity=serendipity)
    return _finished(parts, name, renumber)


def _finished(parts, name: str, renumber: bool) -> Mesh:
    mesh, _ = compose(parts, name=name)
    return renumbered(mesh).mesh if renumber else mesh

