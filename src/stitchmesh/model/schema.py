"""The model file format as a JSON Schema, from the tables of :mod:`.spec`."""

from __future__ import annotations

from .body import body_schema
from .expressions import CONSTANTS, FUNCTIONS, MAX_LENGTH, NAME
from .patterns import pattern_schema
from .spec import (
    ELEMENT_SIZE_PARAM,
    MODEL_OPTIONS,
    RESERVED_TABLES,
    SHAPES,
    Param,
    ShapeSpec,
    renumber_methods,
)

__all__ = ["json_schema"]


_EXPRESSION = {"$ref": "#/$defs/expression"}


def _numeric(schema: dict) -> dict:
    """`schema`, or an expression of the ``[parameters]`` (a string)."""
    return {"anyOf": [schema, _EXPRESSION]}


_NUMBER = _numeric({"type": "number"})


def _number(positive: bool) -> dict:
    return _numeric({"type": "number", "exclusiveMinimum": 0} if positive
                    else {"type": "number"})


def _array(items: dict, count: int | None, minimum: int | None = None,
           maximum: int | None = None) -> dict:
    schema = {"type": "array", "items": items}
    if count is not None:
        schema["minItems"] = schema["maxItems"] = count
    else:
        if minimum is not None:
            schema["minItems"] = minimum
        if maximum is not None:
            schema["maxItems"] = maximum
    return schema


def _param_schema(param: Param, dim: int) -> dict:
    integer = _numeric({"type": "integer", "minimum": 1} if param.positive
                       else {"type": "integer"})
    number = _number(param.positive)
    coordinates = _array(_NUMBER, None, 1, 3)
    kind = param.kind
    if kind == "number":
        schema = number
    elif kind == "integer":
        schema = integer
    elif kind == "numbers":
        schema = coordinates if param.count is None else _array(number, param.count)
    elif kind == "integers":
        schema = _array(integer, param.count)
    elif kind == "number|numbers":
        schema = {"anyOf": [number, _array(number, param.count, 1)]}
    elif kind == "boolean":
        schema = {"type": "boolean"}
    elif kind == "integer|integers":
        schema = {"anyOf": [integer, _array(integer, param.count, 1)]}
    elif kind == "points":
        schema = _array(coordinates if param.count is None else
                        _array(_NUMBER, dim), param.count, 2)
    elif kind == "axis":
        schema = {"anyOf": [{"enum": ["x", "y", "z", "X", "Y", "Z"]},
                            coordinates if param.count is None else _array(number, param.count)]}
    elif kind == "edges":
        point = _array(_NUMBER, dim)
        curves = [{"type": "object", "properties": {curve: value}, "required": [curve],
                   "additionalProperties": False, "title": curve}
                  for curve, value in (("arc", point), ("polyline", _array(point, None, 1)),
                                       ("spline", _array(point, None, 1)))]
        schema = {"type": "object", "propertyNames": {"pattern": r"^\s*\d+\s*-\s*\d+\s*$"},
                  "additionalProperties": {"oneOf": curves}}
    else:
        schema = {"$ref": "#/$defs/section"}
    return {**schema, "description": param.doc}


def _subarea_schema(name: str, spec: ShapeSpec) -> dict:
    properties = {
        "shape": {"const": name, "description": spec.doc},
        "name": {"type": "string", "minLength": 1,
                 "description": "name of the subarea's mesh and cell set"},
        "transforms": {"$ref": "#/$defs/transforms"},
        "rename_sets": {"type": "object", "additionalProperties": {"type": "string",
                                                                   "minLength": 1},
                        "description": "old = \"new\" node set names"},
        "add_sets": {"type": "object", "additionalProperties": {"$ref": "#/$defs/selector"},
                     "description": "new node sets"},
        "drop_sets": {"type": "array", "items": {"type": "string"},
                      "description": "node sets to remove"},
        "pattern": {"$ref": "#/$defs/pattern"},
    }
    properties.update({key: _param_schema(param, spec.dim) for key, param in spec.params.items()})
    # divisions may be left to an element size (here or in [model]): not required
    if "divisions" in spec.params:
        properties["element_size"] = _param_schema(ELEMENT_SIZE_PARAM, spec.dim)
    required = ["shape", *(k for k, p in spec.params.items()
                           if p.required and k != "divisions")]
    return {"type": "object", "title": name, "properties": properties, "required": required,
            "additionalProperties": False}


def _section_schema(name: str, spec: ShapeSpec) -> dict:
    schema = _subarea_schema(name, spec)
    del schema["properties"]["pattern"]  # a section is extruded once
    return schema


def json_schema() -> dict:
    """The model file format as a JSON Schema (draft 2020-12) of the parsed TOML.

    Returns
    -------
    dict
        Ready for :func:`json.dumps`. It states the structure and types;
        the values are checked by the shape functions when the model is built
        (e.g. that a notch fits in its rectangle).
    """
    vector = _array(_NUMBER, None, 1, 3)
    axis = {"anyOf": [{"enum": ["x", "y", "z", "X", "Y", "Z"]}, vector]}
    transform_schemas = [
        {"type": "object", "properties": {"translate": vector}, "required": ["translate"],
         "additionalProperties": False, "title": "translate"},
        {"type": "object", "properties": {"rotate": _NUMBER, "axis": axis,
                                          "center": vector},
         "required": ["rotate"], "additionalProperties": False, "title": "rotate",
         "description": "rotate degrees (counter-clockwise in 2D) about axis through center"},
        {"type": "object", "properties": {"mirror": axis, "point": vector},
         "required": ["mirror"], "additionalProperties": False, "title": "mirror",
         "description": "reflect in the plane through point normal to the mirror axis"},
        {"type": "object", "properties": {"scale": {"anyOf": [
            _NUMBER, vector]}, "center": vector},
         "required": ["scale"], "additionalProperties": False, "title": "scale"},
    ]
    selector = {"oneOf": [
        {"type": "object", "properties": {"union": {"type": "array", "minItems": 1,
                                                    "items": {"type": "string"}}},
         "required": ["union"], "additionalProperties": False},
        {"type": "object", "properties": {"box": _array(vector, 2)},
         "required": ["box"], "additionalProperties": False},
    ]}
    option_types = {"string": {"type": "string", "minLength": 1},
                    "number": _number(True),
                    "integer": _numeric({"type": "integer", "minimum": 1}),
                    "boolean": {"type": "boolean"}}
    options = {key: {**option_types[kind], "description": doc}
               for key, (kind, doc) in MODEL_OPTIONS.items()}
    options["description"] = {"type": "string", "description": MODEL_OPTIONS["description"][1]}
    options["method"]["enum"] = list(renumber_methods())
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": "https://stitchmesh.invalid/model.schema.json",
        "title": "stitchmesh model file",
        "description": "A body as the ordered list of its subareas (TOML, read with tomllib).",
        "type": "object",
        "properties": {
            "model": {"type": "object", "properties": options, "additionalProperties": False},
            "parameters": {
                "type": "object", "propertyNames": {"pattern": f"^{NAME.pattern}$"},
                "additionalProperties": _NUMBER,
                "description": "named numbers and expressions, usable in every numeric field"},
            "subarea": {"type": "array", "minItems": 1,
                        "items": {"oneOf": [_subarea_schema(k, s) for k, s in SHAPES.items()]}},
            "body": body_schema(_NUMBER, _numeric({"type": "integer", "minimum": 1})),
            **{k: {"type": ["object", "array"],
                   "description": "the finite element problem, read by `stitchmesh solve` "
                                  "(docs/solve.md); `build` ignores it"}
               for k in RESERVED_TABLES},
        },
        "anyOf": [{"required": ["subarea"]}, {"required": ["body"]}],
        "additionalProperties": False,
        "$defs": {
            "expression": {
                "type": "string", "minLength": 1, "maxLength": MAX_LENGTH,
                "description": "an arithmetic expression of the [parameters]: numbers, names, "
                               "+ - * /, ^, parentheses, " + ", ".join(FUNCTIONS) + ", "
                               + ", ".join(CONSTANTS) + " (docs/model.md)"},
            "transforms": {"type": "array", "items": {"oneOf": transform_schemas},
                           "description": "applied in order"},
            "selector": selector,
            "pattern": pattern_schema(_NUMBER, _numeric({"type": "integer", "minimum": 1}),
                                      vector, axis),
            "section": {"oneOf": [_section_schema(k, s)
                                  for k, s in SHAPES.items() if s.dim == 2]},
        },
    }

