"""The vocabulary of model files: shapes and their parameters, transforms, ``[model]`` options.

:data:`SHAPES` maps each ``shape`` value to the function that meshes it, the
parameters the file may give it (:class:`Param`) and its side layout: the shape
modules declare them (:mod:`stitchmesh.shapes.spec`). :data:`TRANSFORMS` and
:data:`MODEL_OPTIONS` list the transforms and the keys of ``[model]``. The
parser (:mod:`.parse`), the builder (:mod:`.build`), the JSON Schema
(:mod:`.schema`) and the reference in ``docs/model.md`` all read these tables.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

from ..shapes import SHAPES
from ..shapes.spec import ELEMENT_ORDER_PARAMS, Param, ShapeSpec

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
:attr:`Model.reserved` and checked by :mod:`stitchmesh.fem` when the model is solved
(``stitchmesh solve``); building ignores them."""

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
    "order": ("integer", "element order of every subarea, replacing their own: 1 linear "
                         "cells, 2 cells with mid nodes (quad9, hexahedron27; line3); `build "
                         "--order` overrides it; default each subarea's own"),
    "serendipity": ("boolean", "with order = 2, cells without centre nodes (quad8, "
                               "hexahedron20) in every subarea; default false"),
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
    from ..renumbering import METHODS

    return tuple(METHODS)
