"""The vocabulary of model files: shapes and their parameters, transforms, ``[model]`` options.

:data:`SHAPES` maps each ``shape`` value to the function that meshes it and
the parameters the file may give it (:class:`Param`); :data:`TRANSFORMS` and
:data:`MODEL_OPTIONS` list the transforms and the keys of ``[model]``. The
parser (:mod:`.parse`), the builder (:mod:`.build`), the JSON Schema
(:mod:`.schema`) and the reference in ``docs/model.md`` all read these tables.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType

from ..mesh import Mesh
from ..shapes import (
    box,
    box_with_cylindrical_recess,
    box_with_spherical_notch,
    extrude,
    hexahedron,
    line,
    notched_rectangle,
    polyline,
    quadrilateral,
    quarter_annulus,
    quarter_ellipse,
    revolve,
)
from ..shapes.composite import PARTS as COMPOSITE_PARTS

__all__ = [
    "ELEMENT_ORDER_PARAMS",
    "ELEMENT_SIZE_PARAM",
    "MODEL_OPTIONS",
    "RESERVED_TABLES",
    "SHAPES",
    "SUBAREA_KEYS",
    "TRANSFORMS",
    "TRANSFORM_PARAMETERS",
    "Param",
    "ShapeSpec",
    "renumber_methods",
]

RESERVED_TABLES = ("material", "support", "load")
"""Top-level tables of the finite element problem: stored raw in
:attr:`Model.reserved` and checked by :mod:`stitchmesh.fem` when the model is
solved (``stitchmesh solve``); building ignores them."""


# -- the vocabulary: shapes, parameters, transforms, options -----------------------------
@dataclass(frozen=True)
class Param:
    """One parameter of a shape as the model file spells it.

    Attributes
    ----------
    kind : str
        The TOML type: ``"number"``, ``"integer"``, ``"numbers"`` (an array of
        numbers), ``"integers"``, ``"number|numbers"``, ``"integer|integers"``,
        ``"points"`` (an array of arrays of numbers), ``"axis"`` (a letter or an
        array of numbers), ``"edges"`` (a table of curved edges,
        :mod:`stitchmesh.shapes.blocks`), ``"boolean"`` or ``"section"`` (a subarea table).
    count : int or None
        Length of the arrays, if fixed.
    required : bool
    positive : bool
        Whether the numbers must be positive (integers: at least 1).
    doc : str
        One line for the reference.
    """

    kind: str
    count: int | None = None
    required: bool = False
    positive: bool = False
    doc: str = ""


@dataclass(frozen=True)
class ShapeSpec:
    """A shape of the model file: the function that meshes it and its parameters."""

    function: Callable[..., Mesh]
    params: Mapping[str, Param]
    dim: int
    doc: str
    composite: bool = False
    """Whether `function` returns the shape's elementary parts (a tuple of meshes),
    each stitched as a step of its own, so that the report shows them."""


def _p(kind, count=None, required=False, positive=False, doc=""):
    return Param(kind, count, required, positive, doc)


_GRADING = ("ratio of successive element sizes along each axis, from origin (geometric "
            "progression); default uniform")
_RADIAL_GRADING = ("radial grading: ratio of successive element sizes going away from the "
                   "curved side; above 1 compacts the mesh there; default uniform")
_SIZE = "edge lengths along x, y[, z]"
_EDGES = ("curved edges keyed \"a-b\" by the vertices they join, each {arc = point on it}, "
          "{polyline = points} or {spline = points}, the points from a to b; default straight")
_ORIGIN = "the corner with the smallest coordinates; default 0"

SHAPES: Mapping[str, ShapeSpec] = MappingProxyType({
    "quadrilateral": ShapeSpec(quadrilateral, {
        "vertices": _p("points", 4, True, doc="4 corners [x, y], counter-clockwise (convex "
                                              "when every side is straight)"),
        "divisions": _p("integers", 2, True, True, doc="elements along bottom/top, left/right"),
        "grading": _p("number|numbers", 2, positive=True, doc=_GRADING),
        "edges": _p("edges", doc=_EDGES),
    }, 2, "a quadrilateral with straight or curved sides (Fig. 2(a))"),
    "notched_rectangle": ShapeSpec(notched_rectangle, {
        "size": _p("number|numbers", 2, True, True, doc=_SIZE),
        "notch_radii": _p("numbers", 2, True, True, doc="semi-axes (a, b) of the notch"),
        "divisions": _p("integers", 3, True, True,
                        doc="(nx, ny, nr): along the bottom, each outer vertical side, radially"),
        "notch_x": _p("number", doc="x of the notch centre relative to origin, in [0, size[0]]; "
                                    "default size[0]/2; 0 or size[0]: a corner notch"),
        "origin": _p("numbers", 2, doc=_ORIGIN),
        "grading": _p("number", positive=True, doc=_RADIAL_GRADING),
    }, 2, "a rectangle with an elliptic notch in its top edge (Fig. 2(b))"),
    "quarter_annulus": ShapeSpec(quarter_annulus, {
        "inner_radii": _p("numbers", 2, True, True, doc="semi-axes of the inner ellipse"),
        "outer_radii": _p("numbers", 2, True, True, doc="semi-axes of the outer ellipse"),
        "divisions": _p("integers", 2, True, True, doc="(nc, nr): along each arc, radially"),
        "origin": _p("numbers", 2, doc=_ORIGIN + " (the centre of both ellipses)"),
        "grading": _p("number", positive=True, doc=_RADIAL_GRADING),
    }, 2, "a quarter of an elliptic ring, the paper's 1/4 torus (Fig. 2(c))"),
    "quarter_ellipse": ShapeSpec(quarter_ellipse, {
        "radii": _p("numbers", 2, True, True, doc="semi-axes (a, b)"),
        "divisions": _p("integers", 3, True, True,
                        doc="(nx, ny, nr): core nx x ny, nr radially to the arc"),
        "origin": _p("numbers", 2, doc=_ORIGIN + " (the centre of the ellipse)"),
        "grading": _p("number", positive=True, doc=_RADIAL_GRADING),
        "core": _p("number", doc="relative size of the core in (0, 1)"),
    }, 2, "a quarter of an ellipse as an O-grid of three blocks (Fig. 2(d))"),
    "box": ShapeSpec(box, {
        "size": _p("number|numbers", 3, positive=True, doc=_SIZE + "; default [1, 1, 1]"),
        "divisions": _p("integers", 3, positive=True, doc="(nx, ny, nz): elements along x, y, "
                                                          "z; default [1, 1, 1]"),
        "origin": _p("numbers", 3, doc=_ORIGIN),
        "grading": _p("number|numbers", 3, positive=True, doc=_GRADING),
    }, 3, "a rectangular prism (type 1 of section 5)"),
    "hexahedron": ShapeSpec(hexahedron, {
        "vertices": _p("points", 8, True, doc="8 corners [x, y, z] in blockMesh's order: 0-3 "
                                              "counter-clockwise seen from 4-7, 4 above 0"),
        "divisions": _p("integers", 3, True, True,
                        doc="(ni, nj, nk): elements along 0->1, 0->3, 0->4"),
        "grading": _p("number|numbers", 3, positive=True,
                      doc="ratio of successive element sizes along each direction of "
                          "divisions, from vertex 0; default uniform"),
        "edges": _p("edges", doc=_EDGES),
    }, 3, "a hexahedral block from 8 vertices with straight or curved edges"),
    "box_with_spherical_notch": ShapeSpec(box_with_spherical_notch, {
        "size": _p("number|numbers", 3, True, True, doc=_SIZE),
        "notch_radius": _p("number", required=True, positive=True,
                           doc="radius of the sphere octant cut away at origin"),
        "divisions": _p("integers", 2, True, True, doc="(n, nr): per patch edge, radially"),
        "origin": _p("numbers", 3, doc=_ORIGIN + " (the centre of the sphere)"),
        "grading": _p("number", positive=True, doc=_RADIAL_GRADING),
    }, 3, "a prism with a spherical notch at the apex (type 2 of section 5)"),
    "box_with_cylindrical_recess": ShapeSpec(box_with_cylindrical_recess, {
        "size": _p("number|numbers", 3, True, True, doc=_SIZE),
        "recess_radius": _p("number", required=True, positive=True,
                            doc="radius of the recess"),
        "divisions": _p("integers", 4, True, True,
                        doc="(nx, ny, nz, nr): along the bottom, each outer side face, z, "
                            "radially"),
        "recess_x": _p("number", doc="x of the recess axis relative to origin, in "
                                     "[0, size[0]]; default size[0]/2; 0 or size[0]: a "
                                     "quarter cylinder along that edge"),
        "origin": _p("numbers", 3, doc=_ORIGIN),
        "grading": _p("number", positive=True, doc=_RADIAL_GRADING),
    }, 3, "a prism with a lateral cylindrical recess (type 3 of section 5)"),
    "extrude": ShapeSpec(extrude, {
        "section": _p("section", required=True,
                      doc="a 2D subarea table (shape, parameters, transforms, sets)"),
        "height": _p("number", required=True, positive=True, doc="thickness along z"),
        "divisions": _p("integer", required=True, positive=True,
                        doc="element layers along z"),
        "grading": _p("number", positive=True, doc="ratio of successive layer thicknesses"),
    }, 3, "hexahedra swept along z from a 2D section"),
    "revolve": ShapeSpec(revolve, {
        "section": _p("section", required=True,
                      doc="a 2D subarea table (shape, parameters, transforms, sets), on one "
                          "side of the axis and off it"),
        "angle": _p("number", required=True, positive=True,
                    doc="degrees to turn about the axis, at most 360 (a closed full turn)"),
        "divisions": _p("integer", required=True, positive=True,
                        doc="element layers around the axis, each below 180 degrees"),
        "axis": _p("axis", doc="direction of the axis in the section's plane: 'x', 'y' or "
                               "[dx, dy]; default 'y' (the section's x becomes the radius)"),
        "center": _p("numbers", 2, doc="a point [x, y] of the axis; default [0, 0]"),
        "grading": _p("number", positive=True, doc="ratio of successive layer angles"),
    }, 3, "hexahedra swept about an axis in the plane of a 2D section"),
    "line": ShapeSpec(line, {
        "start": _p("numbers", required=True, doc="first end point (1 to 3 coordinates)"),
        "end": _p("numbers", required=True, doc="last end point"),
        "divisions": _p("integer", required=True, positive=True, doc="number of bars"),
        "grading": _p("number", positive=True, doc=_GRADING),
    }, 1, "a straight bar of a frame"),
    "polyline": ShapeSpec(polyline, {
        "points": _p("points", required=True, doc="corners of the chain, at least 2"),
        "divisions": _p("integer|integers", required=True, positive=True,
                        doc="bars per segment (one number for all)"),
        "grading": _p("number|numbers", positive=True, doc="per segment, or one for all"),
    }, 1, "a chain of straight bars"),
    # -- composite shapes: elementary subareas around a hole, one report row each
    "rectangle_with_hole": ShapeSpec(COMPOSITE_PARTS["rectangle_with_hole"], {
        "size": _p("number|numbers", 2, True, True, doc=_SIZE),
        "hole_radii": _p("number|numbers", 2, True, True,
                         doc="semi-axes (a, b) of the hole at the centre (one number: a "
                             "circle)"),
        "divisions": _p("integers", 3, True, True,
                        doc="(nx, ny, nr): along the bottom/top and left/right sides (even), "
                            "radially"),
        "origin": _p("numbers", 2, doc=_ORIGIN),
        "grading": _p("number", positive=True, doc=_RADIAL_GRADING),
    }, 2, "a rectangle with an elliptic hole: four corner-notched rectangles", True),
    "box_with_cylindrical_hole": ShapeSpec(COMPOSITE_PARTS["box_with_cylindrical_hole"], {
        "size": _p("number|numbers", 3, True, True, doc=_SIZE),
        "hole_radius": _p("number", required=True, positive=True,
                          doc="radius of the hole along z through the centre"),
        "divisions": _p("integers", 4, True, True,
                        doc="(nx, ny, nz, nr): along x and y (even), z, radially"),
        "origin": _p("numbers", 3, doc=_ORIGIN),
        "grading": _p("number", positive=True, doc=_RADIAL_GRADING),
    }, 3, "a plate with a cylindrical hole through it: four recessed boxes", True),
    "box_with_spherical_cavity": ShapeSpec(COMPOSITE_PARTS["box_with_spherical_cavity"], {
        "size": _p("number|numbers", 3, True, True, doc=_SIZE),
        "cavity_radius": _p("number", required=True, positive=True,
                            doc="radius of the spherical cavity at the centre"),
        "divisions": _p("integers", 2, True, True,
                        doc="(n, nr): along each edge of the box (even), radially"),
        "origin": _p("numbers", 3, doc=_ORIGIN),
        "grading": _p("number", positive=True, doc=_RADIAL_GRADING),
    }, 3, "a box with a spherical cavity: eight spherically notched boxes", True),
})
"""Every shape a model file may name, by its ``shape`` value."""

ELEMENT_ORDER_PARAMS: Mapping[str, Param] = MappingProxyType({
    "order": _p("integer", positive=True,
                doc="1: linear cells; 2: cells with mid nodes (quadratic); default 1"),
    "serendipity": _p("boolean", doc="with order = 2, cells without centre nodes; "
                                     "default false"),
})
"""Parameters a shape has when its function takes them (the element order)."""


def _with_element_order(spec: ShapeSpec) -> ShapeSpec:
    accepted = inspect.signature(spec.function).parameters
    extra = {k: v for k, v in ELEMENT_ORDER_PARAMS.items() if k in accepted}
    return ShapeSpec(spec.function, {**spec.params, **extra}, spec.dim, spec.doc,
                     spec.composite) if extra else spec


SHAPES = MappingProxyType({k: _with_element_order(v) for k, v in SHAPES.items()})

SUBAREA_KEYS = ("shape", "name", "transforms", "rename_sets", "add_sets", "drop_sets",
                "pattern", "element_size")
"""Keys every subarea table may have besides its shape's parameters."""

TRANSFORMS: Mapping[str, tuple[str, ...]] = MappingProxyType({
    "translate": (),
    "rotate": ("axis", "center"),
    "mirror": ("point",),
    "scale": ("center",),
})
"""The transform operations and the optional keys each allows besides its own."""

# the parameter names of Mesh's transform methods, as the model file spells them
TRANSFORM_PARAMETERS: Mapping[str, Mapping[str, str]] = MappingProxyType({
    "translate": {"vector": "translate"},
    "rotate": {"angle": "rotate", "axis": "axis", "center": "center"},
    "mirror": {"axis": "mirror", "point": "point"},
    "scale": {"factor": "scale", "center": "center"},
})
"""For each transform, the parameter names of the :class:`~stitchmesh.Mesh` method
that does it, mapped to the keys the model file spells them with."""

MODEL_OPTIONS: Mapping[str, tuple[str, str]] = MappingProxyType({
    "name": ("string", "name of the composed mesh; default the file's stem"),
    "description": ("string", "free text"),
    "eps": ("number", "coincidence radius of criterion (2), positive; default 1e-4 times "
                      "the shortest boundary edge of the two parts of each step"),
    "dofs_per_node": ("integer", "degrees of freedom per node V of eq. (15); default the "
                                 "space dimension"),
    "renumber": ("boolean", "renumber the nodes after stitching; default true"),
    "refine": ("integer", "multiply every subarea's divisions by this factor, "
                          "gradings becoming their roots, so that the meshes nest and stay "
                          "conforming; default 1"),
    "method": ("string", "renumbering method of stitchmesh.renumber, \"frontal\" (default) "
                         "or \"paper\""),
    "output": ("string", "mesh file to write, relative to the model file; `build -o` "
                         "overrides it"),
    # matched divisions (stitchmesh.model.divisions)
    "element_size": ("number", "target element size of every subarea that leaves out its "
                               "divisions: they are chosen so that all shared sides conform"),
})
"""The keys of the ``[model]`` table: (TOML type, description)."""



ELEMENT_SIZE_PARAM = Param("number", positive=True, doc=(
    "target element size of this subarea (and its section): the divisions it leaves out are "
    "chosen so that all shared sides conform; default [model] element_size"))
"""The ``element_size`` key every subarea table may have (matched divisions)."""


def renumber_methods() -> tuple[str, ...]:
    """The renumbering methods ``[model].method`` may name."""
    from ..renumber import METHODS

    return tuple(METHODS)
