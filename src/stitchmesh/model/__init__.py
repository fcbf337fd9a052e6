"""Model files: a body described in TOML as the ordered list of its subareas.

A model file lists the elementary subareas of a body (section 3.1 of the paper)
in the order of stitching (Theorem 3). Each ``[[subarea]]`` table gives a shape,
the shape's parameters, the transforms that place it and changes to its named
node sets; a ``[model]`` table holds the global options::

    [model]
    name = "L plate"
    renumber = true

    [[subarea]]
    shape = "quadrilateral"
    name = "flange"
    vertices = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]
    divisions = [4, 2]

    [[subarea]]
    shape = "quadrilateral"
    name = "web"
    vertices = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    divisions = [2, 2]
    transforms = [{ translate = [0.0, 1.0] }]

:func:`load_model` reads and checks a file into a :class:`Model`;
:func:`build_model` builds the subareas, stitches them, checks the result and
renumbers it (:class:`BuildResult`). Every field is described in
``docs/model.md``; :func:`json_schema` gives the same schema as a JSON Schema.

Errors are :class:`ModelError` (a ``ValueError``). The message starts with the
file and, where it can be found, the line, then names the field and the value
at fault: ``plate.toml:14: subarea[3].divisions: expected 3 positive integers,
got [4, 0, 2] (subarea 'web')``. Subareas are counted from 1, as the rows of
the composition report. Unknown keys are errors, so that a misspelt key does
not pass silently; the top-level tables ``material``, ``support`` and ``load``
describe the finite element problem: ``build`` keeps them aside and
``stitchmesh solve`` checks and uses them (docs/solve.md).

The package has one module per step: :mod:`.spec` (the vocabulary: shapes,
parameters, transforms, options), :mod:`.locate` (the line of a field),
:mod:`.values` (type checks of TOML values), :mod:`.parameters` (the
``[parameters]`` and the expressions in numeric fields), :mod:`.parse` (text to
:class:`Model`), :mod:`.build` (:class:`Model` to mesh) and :mod:`.schema`
(the JSON Schema).
"""


from ..errors import ModelError
from .build import BuildResult, build_model, mesh_subarea
from .parse import Model, Subarea, Transform, load_model, parse_model, read_model_text
from .schema import json_schema
from .spec import (
    ELEMENT_ORDER_PARAMS,
    MODEL_OPTIONS,
    RESERVED_TABLES,
    SHAPES,
    SUBAREA_KEYS,
    TRANSFORMS,
    Param,
    ShapeSpec,
)

__all__ = [
    "ELEMENT_ORDER_PARAMS",
    "MODEL_OPTIONS",
    "RESERVED_TABLES",
    "SHAPES",
    "SUBAREA_KEYS",
    "TRANSFORMS",
    "BuildResult",
    "Model",
    "ModelError",
    "Param",
    "ShapeSpec",
    "Subarea",
    "Transform",
    "build_model",
    "json_schema",
    "load_model",
    "mesh_subarea",
    "parse_model",
    "read_model_text",
]
