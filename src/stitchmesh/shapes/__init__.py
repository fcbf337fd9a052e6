"""Elementary subareas: each function returns the :class:`~stitchmesh.Mesh` of one shape.

Every shape takes the keyword arguments ``order=1`` (linear cells: ``line``,
``quad``, ``hexahedron``) or ``order=2`` (cells with mid-edge nodes: ``line3``,
``quad9``, ``hexahedron27``), and with ``order=2`` ``serendipity=True`` for
``quad8`` and ``hexahedron20`` (no face or cell centres). The corner nodes of an
order-2 mesh are the nodes of the order-1 mesh with the same parameters, bit for
bit; the mid nodes come from the shape's own mapping at the parameter midpoints,
so they lie on its curved boundaries (ellipse, sphere, cylinder).
:func:`extrude` and :func:`revolve` follow the order of the 2D mesh they are given.

:data:`SHAPES` is the registry model files read: each shape module declares, next to
its functions, their model-file parameters and side layouts (:mod:`.spec`).
"""

from collections.abc import Mapping
from types import MappingProxyType

from . import blocks, composite, lines, planar, solid
from . import revolve as revolution
from ._grid import spacing
from .blocks import hexahedron, quadrilateral
from .composite import box_with_cylindrical_hole, box_with_spherical_cavity, rectangle_with_hole
from .lines import line, polyline
from .planar import notched_rectangle, quarter_annulus, quarter_ellipse
from .revolve import revolve
from .solid import box, box_with_cylindrical_recess, box_with_spherical_notch, extrude
from .spec import Layout, Param, ShapeSpec, Side

SHAPES: Mapping[str, ShapeSpec] = MappingProxyType({
    name: spec for module in (blocks, planar, solid, revolution, lines, composite)
    for name, spec in module.MODEL_SHAPES.items()})
"""Every shape a model file may name, by its ``shape`` value: the ``MODEL_SHAPES`` of the
shape modules (:mod:`stitchmesh.shapes.spec`), in this order."""

__all__ = [
    "SHAPES",
    "Layout",
    "Param",
    "ShapeSpec",
    "Side",
    "box",
    "box_with_cylindrical_hole",
    "box_with_cylindrical_recess",
    "box_with_spherical_cavity",
    "box_with_spherical_notch",
    "extrude",
    "hexahedron",
    "line",
    "notched_rectangle",
    "polyline",
    "quadrilateral",
    "quarter_annulus",
    "quarter_ellipse",
    "rectangle_with_hole",
    "revolve",
    "spacing",
]
