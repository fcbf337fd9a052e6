"""The ``[body]`` table of a model file: a plate with holes or a block with cavities,
decomposed by :mod:`stitchmesh.bodies` instead of written as ``[[subarea]]`` tables."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from ..bodies import block_with_cavities_parts, plate_with_holes_parts
from ..errors import InputError
from ..mesh import Mesh
from .parameters import substitute
from .values import check_keys, show, suggest, type_problem

__all__ = ["BODY_KEYS", "Body", "body_schema", "read_body"]

BODY_KEYS: Mapping[str, tuple[str, str]] = {
    "kind": ("string", "'plate' or 'block'"),
    "size": ("numbers", "[w, h] (plate) or [a, b, c] (block)"),
    "element_size": ("number", "target element size"),
    "holes": ("holes", "plate: [{center = [x, y], radius = r} or {center, radii = [a, b]}]"),
    "cavities": ("holes", "block: [{center = [x, y, z], radius = r}]"),
    "origin": ("numbers", "the corner with the smallest coordinates"),
    "thickness": ("number", "plate: extruded to hexahedra of this thickness"),
    "layers": ("integer", "plate, with thickness: element layers"),
    "grading": ("number", "radial grading of the rings, > 1 compacts at the holes"),
    "order": ("integer", "1 or 2"),
    "serendipity": ("boolean", "with order = 2: quad8 / hexahedron20"),
    "name": ("string", "name of the body in the report"),
}
"""The keys of ``[body]``: (kind of value, what it is)."""

_HOLE_KINDS = {"center": "numbers", "radius": "number", "radii": "numbers"}


@dataclass(frozen=True)
class Body:
    """A checked ``[body]`` table.

    Attributes
    ----------
    kind : str
        ``"plate"`` or ``"block"``.
    params : mapping
        The other keys, with their expressions evaluated.
    name : str
        The name of the body (default its kind).
    path : str
        How messages name it: ``"body"``.
    """

    kind: str
    params: Mapping[str, object] = field(default_factory=dict)
    name: str = "body"
    path: str = "body"

    @property
    def dim(self) -> int:
        """The dimension of its cells: 3 for a block or a plate with a thickness."""
        return 3 if self.kind == "block" or "thickness" in self.params else 2

    def parts(self, error: Callable[[str, str], Exception], refine: int = 1) -> list[Mesh]:
        """The meshes of the decomposed body, in the order of stitching.

        `error(field_path, detail)` makes the model's error for a bad value (a hole
        that overlaps another, ...); `refine` divides the element size.
        """
        params = dict(self.params)
        params["element_size"] = params["element_size"] / refine
        if "layers" in params:
            params["layers"] = params["layers"] * refine
        holes = params.pop("holes" if self.kind == "plate" else "cavities")
        size, element_size = params.pop("size"), params.pop("element_size")
        try:
            if self.kind == "plate":
                return plate_with_holes_parts(size, holes, element_size, **params)
            return block_with_cavities_parts(size, holes, element_size, **params)
        except InputError as failure:
            where = failure.field or ""
            raise error(f"body.{where}" if where else "body", failure.detail) from None


def read_body(table, parameters: Mapping[str, float], fail) -> Body:
    """The ``[body]`` table checked: its keys, the types of their values (expressions
    evaluated); the values themselves are checked when the body is built."""
    if not isinstance(table, dict):
        fail("body", f"expected a table, got {show(table)}")
    check_keys(table, BODY_KEYS, "body", fail)
    kind = table.get("kind")
    if kind not in ("plate", "block"):
        fail("body.kind", f"expected 'plate' or 'block', got {show(kind)}")
    holes_key, other = ("holes", "cavities") if kind == "plate" else ("cavities", "holes")
    if other in table:
        fail(f"body.{other}", f"a {kind} has {holes_key}, not {other}")
    for key in ("size", "element_size", holes_key):
        if key not in table:
            fail("body", f"missing key {key!r}, required by a {kind} body")
    if kind == "block":
        for key in ("thickness", "layers"):
            if key in table:
                fail(f"body.{key}", "only a plate has a thickness")
    params = {}
    for key, value in table.items():
        if key == "kind":
            continue
        where = f"body.{key}"
        value_kind = BODY_KEYS[key][0]
        if value_kind == "holes":
            value = _read_holes(value, parameters, where, fail)
        else:
            value = substitute(value, value_kind, parameters, where, fail)
            problem = type_problem(value, value_kind)
            if problem:
                fail(where, problem)
        params[key] = value
    name = params.pop("name", kind)
    return Body(kind, params, name)


def _read_holes(value, parameters, where: str, fail) -> list:
    if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
        fail(where, f"expected an array of tables {{center = [...], radius = r}}, got "
                    f"{show(value)}")
    holes = []
    for k, hole in enumerate(value, start=1):
        entry = {}
        for key, item in hole.items():
            kind = _HOLE_KINDS.get(key)
            if kind is None:
                fail(f"{where}[{k}].{key}", f"unknown key{suggest(key, _HOLE_KINDS)}; "
                                            f"expected center and radius (or radii)")
            item = substitute(item, kind, parameters, f"{where}[{k}].{key}", fail)
            problem = type_problem(item, kind)
            if problem:
                fail(f"{where}[{k}].{key}", problem)
            entry[key] = item
        holes.append(entry)
    return holes


def body_schema(number: dict, integer: dict) -> dict:
    """The JSON Schema of ``[body]``, given the schemas of a number and of an integer
    (each may be an expression of the ``[parameters]``)."""
    numbers = {"type": "array", "items": number, "minItems": 2, "maxItems": 3}
    hole = {"type": "object", "properties": {"center": numbers, "radius": number,
                                             "radii": numbers},
            "required": ["center"], "additionalProperties": False}
    kinds = {"string": {"type": "string", "minLength": 1}, "numbers": numbers,
             "number": number, "integer": integer, "boolean": {"type": "boolean"},
             "holes": {"type": "array", "items": hole, "minItems": 1}}
    properties = {key: {**kinds[kind], "description": doc}
                  for key, (kind, doc) in BODY_KEYS.items()}
    properties["kind"]["enum"] = ["plate", "block"]
    return {"type": "object", "properties": properties,
            "required": ["kind", "size", "element_size"], "additionalProperties": False,
            "description": "a plate with holes or a block with cavities, decomposed by "
                           "the builder (docs/model.md, Bodies)"}
