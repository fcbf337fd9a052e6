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
"""

from __future__ import annotations

import difflib
import inspect
import math
import os
import re
import tomllib
import warnings
from collections.abc import Callable, Mapping
from contextlib import nullcontext
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

import numpy as np

from .errors import (
    CompositionError,
    DisconnectedWarning,
    HingeWarning,
    InputError,
    ModelError,
    NonConformingInterfaceError,
    ParameterError,
)
from .mesh import Mesh
from .shapes import (
    box,
    box_with_cylindrical_recess,
    box_with_spherical_notch,
    extrude,
    line,
    notched_rectangle,
    polyline,
    quadrilateral,
    quarter_annulus,
    quarter_ellipse,
)
from .stitch import (
    CompositionReport,
    compose,
    default_eps,
    describe_mismatch,
)
from .tolerances import TOUCH_RELATIVE
from .topology import boundary_facets

__all__ = [
    "ELEMENT_ORDER_PARAMS",
    "MODEL_OPTIONS",
    "RESERVED_TABLES",
    "SHAPES",
    "TRANSFORMS",
    "BuildResult",
    "Conformity",
    "Model",
    "ModelError",
    "Param",
    "ShapeSpec",
    "Subarea",
    "Transform",
    "build_model",
    "check_conformity",
    "json_schema",
    "load_model",
    "mesh_metrics",
    "parse_model",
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
        ``"points"`` (an array of arrays of numbers), ``"boolean"`` or
        ``"section"`` (a subarea table).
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


def _p(kind, count=None, required=False, positive=False, doc=""):
    return Param(kind, count, required, positive, doc)


_GRADING = "ratio of successive element sizes (geometric progression); default uniform"
_RADIAL_GRADING = ("radial grading: ratio of each radial element's size to that of its "
                   "neighbour nearer the curved side; above 1 compacts the mesh there")

SHAPES: Mapping[str, ShapeSpec] = MappingProxyType({
    "quadrilateral": ShapeSpec(quadrilateral, {
        "vertices": _p("points", 4, True, doc="4 corners [x, y], counter-clockwise, convex"),
        "divisions": _p("integers", 2, True, True, doc="elements along bottom/top, left/right"),
        "grading": _p("number|numbers", 2, positive=True, doc=_GRADING),
    }, 2, "an arbitrary convex quadrilateral (Fig. 2(a))"),
    "notched_rectangle": ShapeSpec(notched_rectangle, {
        "width": _p("number", required=True, positive=True, doc="side along x"),
        "height": _p("number", required=True, positive=True, doc="side along y"),
        "notch_radii": _p("numbers", 2, True, True, doc="semi-axes (a, b) of the notch"),
        "divisions": _p("integers", 3, True, True,
                        doc="(nx, ny, nr): along the bottom, each outer vertical side, radially"),
        "center": _p("number", doc="x of the notch centre in [0, width]; default width/2; "
                                   "0 or width: a corner notch"),
        "grading": _p("number", positive=True, doc=_RADIAL_GRADING),
        "origin": _p("numbers", 2, doc="bottom-left corner; default [0, 0]"),
    }, 2, "a rectangle with an elliptic notch in its top edge (Fig. 2(b))"),
    "quarter_annulus": ShapeSpec(quarter_annulus, {
        "center": _p("numbers", 2, True, doc="centre of both ellipses"),
        "inner_radii": _p("numbers", 2, True, True, doc="semi-axes of the inner ellipse"),
        "outer_radii": _p("numbers", 2, True, True, doc="semi-axes of the outer ellipse"),
        "divisions": _p("integers", 2, True, True, doc="(nr, nc): radially, along each arc"),
        "grading": _p("number", positive=True, doc=_RADIAL_GRADING),
    }, 2, "a quarter of an elliptic ring, the paper's 1/4 torus (Fig. 2(c))"),
    "quarter_ellipse": ShapeSpec(quarter_ellipse, {
        "center": _p("numbers", 2, True, doc="centre of the ellipse"),
        "radii": _p("numbers", 2, True, True, doc="semi-axes (a, b)"),
        "divisions": _p("integers", 3, True, True,
                        doc="(nx, ny, nr): core nx x ny, nr radially to the arc"),
        "grading": _p("number", positive=True, doc=_RADIAL_GRADING),
        "core": _p("number", doc="relative size of the core in (0, 1)"),
    }, 2, "a quarter of an ellipse as an O-grid of three blocks (Fig. 2(d))"),
    "box": ShapeSpec(box, {
        "origin": _p("numbers", 3, doc="corner with the smallest coordinates; default [0, 0, 0]"),
        "size": _p("number|numbers", 3, positive=True, doc="edge lengths; default [1, 1, 1]"),
        "divisions": _p("integers", 3, positive=True, doc="elements along x, y, z; "
                                                          "default [1, 1, 1]"),
        "grading": _p("number|numbers", 3, positive=True, doc=_GRADING),
    }, 3, "a rectangular prism (type 1 of section 5)"),
    "box_with_spherical_notch": ShapeSpec(box_with_spherical_notch, {
        "size": _p("number|numbers", 3, True, True, doc="edge lengths of the box at the origin"),
        "radius": _p("number", required=True, positive=True,
                     doc="radius of the sphere octant cut away at the origin"),
        "divisions": _p("integers", 2, True, True, doc="(n, nr): per patch edge, radially"),
        "grading": _p("number", positive=True, doc="ratio of successive radial sizes from "
                                                   "the sphere outwards"),
    }, 3, "a prism with a spherical notch at the apex (type 2 of section 5)"),
    "box_with_cylindrical_recess": ShapeSpec(box_with_cylindrical_recess, {
        "size": _p("number|numbers", 3, True, True, doc="edge lengths of the box at the origin"),
        "radius": _p("number", required=True, positive=True, doc="radius of the recess"),
        "divisions": _p("integers", 4, True, True, doc="(nx, ny, nr, nz)"),
        "center": _p("number", doc="x of the recess axis in [0, a]; default a/2; "
                                   "0 or a: a quarter cylinder along that edge"),
        "grading": _p("number", positive=True, doc=_RADIAL_GRADING),
    }, 3, "a prism with a lateral cylindrical recess (type 3 of section 5)"),
    "extrude": ShapeSpec(extrude, {
        "section": _p("section", required=True,
                      doc="a 2D subarea table (shape, parameters, transforms, sets)"),
        "height": _p("number", required=True, positive=True, doc="thickness along z"),
        "layers": _p("integer", required=True, positive=True, doc="element layers along z"),
        "grading": _p("number", positive=True, doc="ratio of successive layer thicknesses"),
    }, 3, "hexahedra swept along z from a 2D section"),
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
    return ShapeSpec(spec.function, {**spec.params, **extra}, spec.dim, spec.doc) if extra \
        else spec


SHAPES = MappingProxyType({k: _with_element_order(v) for k, v in SHAPES.items()})

SUBAREA_KEYS = ("shape", "name", "transforms", "rename_sets", "add_sets", "drop_sets")
"""Keys every subarea table may have besides its shape's parameters."""

TRANSFORMS: Mapping[str, tuple[str, ...]] = MappingProxyType({
    "translate": (),
    "rotate": ("axis", "center"),
    "mirror": ("point",),
    "scale": ("center",),
})
"""The transform operations and the optional keys each allows besides its own."""

# the parameter names of Mesh's transform methods, as the model file spells them
_TRANSFORM_ERRORS = {
    "translate": {"vector": "translate"},
    "rotate": {"angle": "rotate", "axis": "axis", "center": "center"},
    "mirror": {"axis": "mirror", "point": "point"},
    "scale": {"factor": "scale", "center": "center"},
}

MODEL_OPTIONS: Mapping[str, tuple[str, str]] = MappingProxyType({
    "name": ("string", "name of the composed mesh; default the file's stem"),
    "description": ("string", "free text"),
    "eps": ("number", "coincidence radius of criterion (2), positive; default 1e-4 times "
                      "the shortest boundary edge of the two parts of each step"),
    "dofs_per_node": ("integer", "degrees of freedom per node V of eq. (15); default the "
                                 "space dimension"),
    "renumber": ("boolean", "renumber the nodes after stitching; default true"),
    "method": ("string", "renumbering method of stitchmesh.renumber, \"frontal\" (default) "
                         "or \"paper\""),
    "output": ("string", "mesh file to write, relative to the model file; `build -o` "
                         "overrides it"),
})
"""The keys of the ``[model]`` table: (TOML type, description)."""


# -- the parsed model ----------------------------------------------------------------------
@dataclass(frozen=True)
class Transform:
    """One placement step: ``op`` is a key of :data:`TRANSFORMS`."""

    op: str
    value: object
    options: Mapping[str, object] = field(default_factory=dict)


@dataclass(frozen=True)
class Subarea:
    """One ``[[subarea]]`` table, checked.

    Attributes
    ----------
    index : int
        Position in the order of stitching, from 1.
    path : str
        How error messages name it: ``"subarea[3]"`` or ``"subarea[3].section"``.
    shape : str
        A key of :data:`SHAPES`.
    name : str
        Name of the subarea's mesh and cell set; default ``"<shape>_<index>"``.
    params : mapping
        The shape's parameters as given (without ``section``).
    transforms : tuple of Transform
        Applied in order after the shape is meshed.
    rename_sets, add_sets, drop_sets
        Changes to the node sets, applied after the transforms in that order.
    section : Subarea or None
        The 2D section of an ``extrude``.
    """

    index: int
    path: str
    shape: str
    name: str
    params: Mapping[str, object]
    transforms: tuple[Transform, ...] = ()
    rename_sets: Mapping[str, str] = field(default_factory=dict)
    add_sets: Mapping[str, Mapping[str, object]] = field(default_factory=dict)
    drop_sets: tuple[str, ...] = ()
    section: Subarea | None = None


@dataclass(frozen=True)
class Model:
    """A checked model file.

    Attributes
    ----------
    name : str
    subareas : tuple of Subarea
        In the order of stitching.
    eps : float or None
        Coincidence radius, ``None`` for the default of each step.
    dofs_per_node : int or None
        ``None``: the space dimension.
    renumber : bool
    method : str or None
        Renumbering method, ``None`` for the default of :mod:`stitchmesh.renumber`.
    output : pathlib.Path or None
        Resolved against the model file's directory.
    description : str
    reserved : mapping
        The raw ``material``, ``support`` and ``load`` tables.
    source : str
        The file name used in messages.
    """

    name: str
    subareas: tuple[Subarea, ...]
    eps: float | None = None
    dofs_per_node: int | None = None
    renumber: bool = True
    method: str | None = None
    output: Path | None = None
    description: str = ""
    reserved: Mapping[str, object] = field(default_factory=dict)
    source: str = "<string>"
    _locator: _Locator | None = field(default=None, repr=False, compare=False)

    def error(self, field_path: str | None, detail: str, subject: str | None = None
              ) -> ModelError:
        """A :class:`ModelError` for `field_path`, with its line when it can be found.

        `subject` replaces the field path at the start of the message (e.g. to
        add the subarea's name).
        """
        line = self._locator.line(field_path) if self._locator and field_path else None
        return ModelError(self.source, line, field_path, detail, subject)


# -- finding lines in the text (tomllib gives no positions) ----------------------------
_HEADER = re.compile(r"^\s*(\[\[?)\s*([A-Za-z0-9_.\-]+)\s*\]\]?\s*(?:#.*)?$")
_PATH_PART = re.compile(r"([A-Za-z0-9_\-]+)(?:\[(\d+)\])?")
_OPS = "|".join(TRANSFORMS)


class _Locator:
    """The line of a field, by a light scan of the text for table headers and keys.

    It recognizes ``[[subarea]]`` headers, their sub-tables (``[subarea.section]``,
    ``[[subarea.transforms]]``) and ``key =`` lines; a model written as inline
    arrays only gets no line, which is allowed ("where possible").
    """

    def __init__(self, text: str):
        self.lines = text.splitlines()
        self.headers = []  # (index, name, is_array)
        for number, content in enumerate(self.lines):
            match = _HEADER.match(content)
            if match:
                self.headers.append((number, match.group(2), match.group(1) == "[["))

    def _key_line(self, start: int, stop: int, key: str) -> int | None:
        pattern = re.compile(rf'^\s*["\']?{re.escape(key)}["\']?\s*=')
        for number in range(start, stop):
            if pattern.match(self.lines[number]):
                return number
        return None

    def _table(self, name: str, occurrence: int = 1, array: bool = False):
        """(header line, end, first child header) of a table and its sub-tables."""
        seen = 0
        for position, (number, header, is_array) in enumerate(self.headers):
            if header == name and is_array == array:
                seen += 1
                if seen == occurrence:
                    end, child = len(self.lines), None
                    for later, header2, _ in self.headers[position + 1:]:
                        if header2.startswith(name + "."):
                            child = later if child is None else child
                            continue
                        end = later
                        break
                    return number, end, end if child is None else child
        return None

    def line(self, field_path: str) -> int | None:
        """1-based line of `field_path` (``"model.eps"``, ``"subarea[2].transforms[1]"``)."""
        parts = [(m.group(1), m.group(2)) for m in _PATH_PART.finditer(field_path)]
        if not parts:
            return None
        top, index = parts[0]
        if top == "model":
            found = self._table("model")
            if found is None:
                return None
            start, _, own_end = found
            if len(parts) > 1:
                key = self._key_line(start + 1, own_end, parts[1][0])
                return (start if key is None else key) + 1
            return start + 1
        if top != "subarea" or index is None:
            found = self._table(top) or self._table(top, array=True)
            return None if found is None else found[0] + 1
        found = self._table("subarea", int(index), array=True)
        if found is None:
            return None
        return self._within("subarea", found, parts[1:]) + 1

    def _within(self, name: str, table, rest) -> int:
        start, end, own_end = table
        if not rest:
            return start
        key, index = rest[0]
        if key == "transforms" and index is not None:
            return self._transform_line(name, start, end, own_end, int(index))
        sub = self._sub_table(f"{name}.{key}", start, end)
        if sub is not None:
            return self._within(f"{name}.{key}", sub, rest[1:])
        found = self._key_line(start + 1, own_end, key)
        if found is None:
            return start
        if len(rest) > 1:  # a key of an inline table on the following lines
            inner = self._key_line(found + 1, own_end, rest[1][0])
            pattern = re.compile(rf"\b{re.escape(rest[1][0])}\s*=")
            if pattern.search(self.lines[found]) or inner is None:
                return found
            return inner
        return found

    def _sub_table(self, name: str, start: int, end: int):
        for position, (number, header, _) in enumerate(self.headers):
            if start < number < end and header == name:
                stop = end
                child = None
                for later, header2, _ in self.headers[position + 1:]:
                    if later >= end:
                        break
                    if header2.startswith(name + "."):
                        child = later if child is None else child
                        continue
                    stop = later
                    break
                return number, stop, stop if child is None else child
        return None

    def _transform_line(self, name, start, end, own_end, index: int) -> int:
        arrays = [number for number, header, is_array in self.headers
                  if start < number < end and is_array and header == f"{name}.transforms"]
        if len(arrays) >= index:
            return arrays[index - 1]
        listed = self._key_line(start + 1, own_end, "transforms")
        if listed is None:
            return start
        pattern = re.compile(rf"\b({_OPS})\s*=")
        seen = 0
        for number in range(listed, own_end):
            for _ in pattern.finditer(self.lines[number]):
                seen += 1
                if seen == index:
                    return number
        return listed


# -- reading ------------------------------------------------------------------------------
def load_model(path) -> Model:
    """Read and check a model file.

    Parameters
    ----------
    path : str or os.PathLike
        A TOML file (UTF-8).

    Returns
    -------
    Model

    Raises
    ------
    FileNotFoundError
        If `path` does not exist.
    ModelError
        On a TOML syntax error, an unknown or missing key, a value of the wrong
        type, an unknown shape; the message gives the file, the line where it
        can be found and the field.
    """
    path, text = read_model_text(path)
    return parse_model(text, source=str(path), directory=path.parent, default_name=path.stem)


def read_model_text(path) -> tuple[Path, str]:
    """The path and UTF-8 text of a model file.

    Raises
    ------
    FileNotFoundError
        If `path` does not exist.
    ModelError
        If the file is not UTF-8 text.
    """
    path = Path(os.fspath(path))
    if not path.is_file():
        raise FileNotFoundError(f"{str(path)!r}: no such model file")
    try:
        return path, path.read_text(encoding="utf-8")
    except UnicodeDecodeError as error:
        raise ModelError(str(path), None, None, f"not a UTF-8 text file ({error})") from None


def parse_model(text: str, source: str = "<string>", directory=None,
                default_name: str = "model") -> Model:
    """Check the TOML `text` of a model file (see :func:`load_model`).

    Parameters
    ----------
    text : str
        The file's content.
    source : str
        The name used in error messages.
    directory : str or os.PathLike, optional
        Where ``[model].output`` is relative to; default the current directory.
    default_name : str
        The model's name when ``[model].name`` is not given.
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        message = str(error)
        found = re.search(r"\(at line (\d+), column \d+\)", message)
        line_number = int(found.group(1)) if found else None
        raise ModelError(source, line_number, None, f"invalid TOML: {message}") from None
    locator = _Locator(text)

    def fail(field_path, detail):
        raise ModelError(source, locator.line(field_path) if field_path else None,
                         field_path, detail)

    known = ("model", "subarea", *RESERVED_TABLES)
    for key in data:
        if key not in known:
            fail(key, f"unknown top-level key{_suggest(key, known)}; expected one of "
                      f"{', '.join(known)}")
    for key in RESERVED_TABLES:  # checked by stitchmesh.fem when the model is solved
        value = data.get(key, {})
        if not (isinstance(value, dict) or
                (isinstance(value, list) and all(isinstance(v, dict) for v in value))):
            fail(key, f"expected a table or an array of tables (read by the finite element "
                      f"solution), got {_show(value)}")
    options = data.get("model", {})
    if not isinstance(options, dict):
        fail("model", f"expected a table, got {_show(options)}")
    for key in options:
        if key not in MODEL_OPTIONS:
            fail(f"model.{key}", f"unknown key{_suggest(key, MODEL_OPTIONS)}; expected one of "
                                 f"{', '.join(MODEL_OPTIONS)}")
    for key, value in options.items():
        kind = MODEL_OPTIONS[key][0]
        problem = _type_problem(value, kind)
        if problem:
            fail(f"model.{key}", problem)
    eps = options.get("eps")
    if eps is not None and not (math.isfinite(eps) and eps > 0):
        fail("model.eps", f"expected a positive finite number, got {eps!r}")
    dofs = options.get("dofs_per_node")
    if dofs is not None and dofs < 1:
        fail("model.dofs_per_node", f"expected a positive integer, got {dofs!r}")
    for key in ("name", "output", "method"):
        if key in options and not options[key]:
            fail(f"model.{key}", f"expected a non-empty string, got {options[key]!r}")
    method = options.get("method")
    if method is not None:
        methods = _renumber_methods()
        if method not in methods:
            fail("model.method", f"unknown renumbering method {method!r}"
                                 f"{_suggest(method, methods)}; expected one of "
                                 f"{', '.join(methods)}")

    if "subarea" not in data:
        fail(None, "no [[subarea]] table: a model needs at least one subarea")
    raw = data["subarea"]
    if not isinstance(raw, list) or not raw or not all(isinstance(t, dict) for t in raw):
        fail("subarea", f"expected an array of tables ([[subarea]]), got {_show(raw)}")
    subareas = tuple(_parse_subarea(table, k, f"subarea[{k}]", fail)
                     for k, table in enumerate(raw, start=1))
    first = subareas[0]
    for s in subareas[1:]:
        if _shape_dim(s) != _shape_dim(first):
            fail(f"{s.path}.shape", f"a {_shape_dim(s)}D shape {s.shape!r} cannot be "
                                    f"stitched to the {_shape_dim(first)}D subareas "
                                    f"before it ({first.path} is a {first.shape!r})")
    output = options.get("output")
    base = Path(directory) if directory is not None else Path()
    return Model(
        name=options.get("name", default_name),
        subareas=subareas,
        eps=None if eps is None else float(eps),
        dofs_per_node=dofs,
        renumber=options.get("renumber", True),
        method=method,
        output=None if output is None else base / output,
        description=options.get("description", ""),
        reserved=MappingProxyType({k: data[k] for k in RESERVED_TABLES if k in data}),
        source=source,
        _locator=locator,
    )


def _shape_dim(subarea: Subarea) -> int:
    return SHAPES[subarea.shape].dim


def _parse_subarea(table: dict, index: int, path: str, fail, section_of: str | None = None
                   ) -> Subarea:
    if "shape" not in table:
        fail(path, "missing key 'shape'; expected one of " + ", ".join(SHAPES))
    shape = table["shape"]
    if not isinstance(shape, str):
        fail(f"{path}.shape", f"expected a string naming the shape, got {_show(shape)}")
    if shape not in SHAPES:
        fail(f"{path}.shape", f"unknown shape {shape!r}{_suggest(shape, SHAPES)}; expected "
                              f"one of {', '.join(SHAPES)}")
    spec = SHAPES[shape]
    if section_of is not None and spec.dim != 2:
        fail(f"{path}.shape", f"the section of an extrude must be a 2D shape "
                              f"({', '.join(k for k, s in SHAPES.items() if s.dim == 2)}), "
                              f"got {shape!r}")
    allowed = (*SUBAREA_KEYS, *spec.params)
    for key in table:
        if key not in allowed:
            fail(f"{path}.{key}", f"unknown key for shape {shape!r}{_suggest(key, allowed)}; "
                                  f"expected one of {', '.join(allowed)}")
    for key, param in spec.params.items():
        if param.required and key not in table:
            fail(path, f"missing key {key!r}, required by shape {shape!r} "
                       f"({_describe(param)}: {param.doc})")
    name = table.get("name", section_of if section_of is not None else f"{shape}_{index}")
    if not isinstance(name, str) or not name:
        fail(f"{path}.name", f"expected a non-empty string, got {_show(name)}")
    params, section = {}, None
    for key, param in spec.params.items():
        if key not in table:
            continue
        value = table[key]
        if param.kind == "section":
            if not isinstance(value, dict):
                fail(f"{path}.{key}", f"expected a table with a 2D shape, got {_show(value)}")
            section = _parse_subarea(value, index, f"{path}.{key}", fail, section_of=name)
            continue
        problem = _type_problem(value, param.kind)
        if problem:
            fail(f"{path}.{key}", problem)
        params[key] = value
    transforms = _parse_transforms(table.get("transforms", []), f"{path}.transforms", fail)
    rename = table.get("rename_sets", {})
    if not isinstance(rename, dict):
        fail(f"{path}.rename_sets", f"expected a table of old = \"new\" names, got "
                                    f"{_show(rename)}")
    for old, new in rename.items():
        if not isinstance(new, str) or not new:
            fail(f"{path}.rename_sets.{old}", f"expected a non-empty string, got {_show(new)}")
    add = table.get("add_sets", {})
    if not isinstance(add, dict):
        fail(f"{path}.add_sets", f"expected a table of set definitions, got {_show(add)}")
    for set_name, definition in add.items():
        _check_selector(definition, f"{path}.add_sets.{set_name}", fail)
    drop = table.get("drop_sets", [])
    if not isinstance(drop, list) or not all(isinstance(d, str) for d in drop):
        fail(f"{path}.drop_sets", f"expected an array of set names, got {_show(drop)}")
    return Subarea(index, path, shape, name, MappingProxyType(params), transforms,
                   MappingProxyType(dict(rename)), MappingProxyType(dict(add)), tuple(drop),
                   section)


def _parse_transforms(raw, path: str, fail) -> tuple[Transform, ...]:
    if not isinstance(raw, list):
        fail(path, f"expected an array of transform tables, got {_show(raw)}")
    transforms = []
    for j, item in enumerate(raw, start=1):
        where = f"{path}[{j}]"
        if not isinstance(item, dict):
            fail(where, f"expected a table such as {{ translate = [1.0, 0.0] }}, got "
                        f"{_show(item)}")
        ops = [key for key in item if key in TRANSFORMS]
        if len(ops) != 1:
            fail(where, f"expected exactly one of {', '.join(TRANSFORMS)}, got "
                        f"{', '.join(ops) if ops else 'none'} in {_show(item)}")
        op = ops[0]
        for key in item:
            if key != op and key not in TRANSFORMS[op]:
                allowed = (op, *TRANSFORMS[op])
                fail(f"{where}.{key}", f"unknown key for {op}{_suggest(key, allowed)}; "
                                       f"expected {', '.join(allowed)}")
        kinds = {"translate": "numbers", "rotate": "number", "mirror": "axis",
                 "scale": "number|numbers", "axis": "axis", "center": "numbers",
                 "point": "numbers"}
        for key, value in item.items():
            problem = _type_problem(value, kinds[key])
            if problem:
                fail(f"{where}.{key}", problem)
        transforms.append(Transform(op, item[op], MappingProxyType(
            {k: v for k, v in item.items() if k != op})))
    return tuple(transforms)


def _check_selector(definition, path: str, fail) -> None:
    if not isinstance(definition, dict) or len(definition) != 1 or not (
            set(definition) <= {"union", "box"}):
        fail(path, "expected a table with one key, union = [\"set\", ...] or "
                   f"box = [[min...], [max...]], got {_show(definition)}")
    (kind, value), = definition.items()
    if kind == "union":
        if not isinstance(value, list) or not value or not all(isinstance(v, str) for v in value):
            fail(f"{path}.union", f"expected a non-empty array of set names, got {_show(value)}")
    else:
        problem = _type_problem(value, "points")
        if problem or len(value) != 2:
            fail(f"{path}.box", f"expected [[min coordinates], [max coordinates]], got "
                                f"{_show(value)}")


# -- type checks of TOML values -------------------------------------------------------
def _is_number(value) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _is_integer(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


_KIND_TEXT = {
    "number": "a number",
    "integer": "an integer",
    "numbers": "an array of numbers",
    "integers": "an array of integers",
    "number|numbers": "a number or an array of numbers",
    "integer|integers": "an integer or an array of integers",
    "points": "an array of arrays of numbers",
    "axis": "'x', 'y', 'z' or an array of numbers",
    "string": "a string",
    "boolean": "true or false",
    "section": "a table",
}


def _matches(value, kind: str) -> bool:
    if kind == "number":
        return _is_number(value)
    if kind == "integer":
        return _is_integer(value)
    if kind == "numbers":
        return isinstance(value, list) and all(_is_number(v) for v in value)
    if kind == "integers":
        return isinstance(value, list) and all(_is_integer(v) for v in value)
    if kind == "points":
        return isinstance(value, list) and all(_matches(v, "numbers") for v in value)
    if kind == "axis":
        return isinstance(value, str) or _matches(value, "numbers")
    if kind == "string":
        return isinstance(value, str)
    if kind == "boolean":
        return isinstance(value, bool)
    return any(_matches(value, part) for part in kind.split("|"))


def _type_problem(value, kind: str) -> str | None:
    if _matches(value, kind):
        return None
    return f"expected {_KIND_TEXT[kind]}, got {_show(value)}"


def _toml_type(value) -> str:
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, int):
        return "an integer"
    if isinstance(value, float):
        return "a float"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "an array"
    if isinstance(value, dict):
        return "a table"
    return f"a {type(value).__name__}"


def _show(value) -> str:
    """`value` as the message shows it: its repr, and its TOML type unless obvious."""
    text = repr(value)
    if len(text) > 80:
        text = text[:77] + "..."
    if isinstance(value, str | bool | dict):
        return f"{text} ({_toml_type(value)})"
    return text


def _describe(param: Param) -> str:
    if param.count and param.kind in ("numbers", "integers"):
        return f"an array of {param.count} {param.kind}"
    if param.count and param.kind == "points":
        return f"an array of {param.count} points"
    return _KIND_TEXT[param.kind]


def _suggest(word: str, choices) -> str:
    close = difflib.get_close_matches(str(word), list(choices), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _renumber_methods() -> tuple[str, ...]:
    from .renumber import METHODS

    return tuple(METHODS)


# -- building ----------------------------------------------------------------------------
def _field_error(model: Model, subarea: Subarea, error: Exception,
                 fields: Mapping[str, str], prefix: str) -> ModelError:
    """Re-raise a library error as a ModelError naming the field it is about.

    The shape functions and transforms start their messages with the name of the
    parameter at fault (``"divisions: expected ..."``); when that name is a key
    of the file (`fields` maps parameter names to keys) the key becomes the
    field, otherwise the message is kept whole under `prefix`.
    """
    message = str(error)
    head, sep, rest = message.partition(": ")
    key = fields.get(head) if sep else None
    if key is not None:
        return model.error(f"{prefix}.{key}", f"{rest} (subarea {subarea.name!r})")
    return model.error(prefix, message,
                       subject=f"{prefix} ({subarea.name!r}, shape {subarea.shape!r})")


def _mesh_subarea(model: Model, subarea: Subarea) -> Mesh:
    """The mesh of one subarea: the shape, then its transforms, then its node sets."""
    spec = SHAPES[subarea.shape]
    kwargs = dict(subarea.params)
    if subarea.section is not None:
        kwargs["mesh2d"] = _mesh_subarea(model, subarea.section)
    try:
        mesh = spec.function(**kwargs, name=subarea.name)
    except (ValueError, TypeError) as error:
        raise _field_error(model, subarea, error, {k: k for k in spec.params},
                           subarea.path) from None
    for j, transform in enumerate(subarea.transforms, start=1):
        mesh = _transformed(model, subarea, mesh, transform, f"{subarea.path}.transforms[{j}]")
    return _with_node_sets(model, subarea, mesh)


def _transformed(model: Model, subarea: Subarea, mesh: Mesh, transform: Transform,
                 where: str) -> Mesh:
    options = transform.options
    try:
        if transform.op == "translate":
            return mesh.translated(transform.value)
        if transform.op == "rotate":
            axis = options.get("axis", "z")
            if mesh.dim == 2 and axis not in ("z", "Z"):
                raise ParameterError(f"axis: a {mesh.dim}D subarea turns in its plane; omit "
                                     f"axis or give 'z', got {axis!r}")
            return mesh.rotated(transform.value, axis=axis, center=options.get("center"))
        if transform.op == "mirror":
            return mesh.mirrored(transform.value, point=options.get("point"))
        return mesh.scaled(transform.value, center=options.get("center"))
    except (ValueError, TypeError) as error:
        raise _field_error(model, subarea, error, _TRANSFORM_ERRORS[transform.op],
                           where) from None


def _with_node_sets(model: Model, subarea: Subarea, mesh: Mesh) -> Mesh:
    if not (subarea.rename_sets or subarea.add_sets or subarea.drop_sets):
        return mesh
    sets = dict(mesh.node_sets)

    def missing(where, name):
        have = ", ".join(sorted(sets)) or "none"
        return model.error(where, f"no node set {name!r} in subarea {subarea.name!r} "
                                  f"(it has: {have})")

    renamed: dict[str, np.ndarray] = {}
    for old in subarea.rename_sets:
        if old not in sets:
            raise missing(f"{subarea.path}.rename_sets.{old}", old)
    for name, members in sets.items():
        target = subarea.rename_sets.get(name, name)
        renamed[target] = (np.union1d(renamed[target], members) if target in renamed
                           else members)
    sets = renamed
    for set_name, definition in subarea.add_sets.items():
        where = f"{subarea.path}.add_sets.{set_name}"
        if set_name in sets:
            raise model.error(where, f"subarea {subarea.name!r} already has a node set "
                                     f"{set_name!r}; choose another name or rename it first")
        (kind, value), = definition.items()
        if kind == "union":
            for member in value:
                if member not in sets:
                    raise missing(f"{where}.union", member)
            sets[set_name] = np.unique(np.concatenate([sets[m] for m in value]))
        else:
            lower, upper = (np.asarray(v, dtype=float) for v in value)
            if lower.shape != (mesh.dim,) or upper.shape != (mesh.dim,):
                raise model.error(f"{where}.box", f"expected two corners of {mesh.dim} "
                                                  f"coordinates, got {value!r}")
            tolerance = default_eps(mesh, mesh)
            inside = ((mesh.points >= lower - tolerance) &
                      (mesh.points <= upper + tolerance)).all(axis=1)
            if not inside.any():
                low, high = mesh.bounding_box
                raise model.error(f"{where}.box", f"selects no node of subarea "
                                                  f"{subarea.name!r} (its bounding box is "
                                                  f"{low.tolist()} to {high.tolist()})")
            sets[set_name] = np.flatnonzero(inside)
    for name in subarea.drop_sets:
        if name not in sets:
            raise missing(f"{subarea.path}.drop_sets", name)
        del sets[name]
    return Mesh._trusted(mesh.points, mesh.cells, mesh.cell_type, sets, dict(mesh.cell_sets),
                         mesh.name, mesh._boundary)


@dataclass(frozen=True)
class Conformity:
    """Signs of parts that were not stitched, from :func:`check_conformity`.

    Attributes
    ----------
    eps : float
        The coincidence radius used.
    coincident_pairs : (p, 2) int ndarray
        Pairs of distinct boundary nodes within `eps` of each other (L-infinity).
    coincident_facets : (f,) int ndarray
        Boundary facets (rows of :func:`~stitchmesh.topology.boundary_facets`)
        all of whose nodes have such a partner: faces of two parts that touch
        but were not stitched.
    hanging_nodes : (h,) int ndarray
        Boundary nodes lying on a boundary facet they are not a node of (a
        T-junction of a non-conforming interface).
    """

    eps: float
    coincident_pairs: np.ndarray
    coincident_facets: np.ndarray
    hanging_nodes: np.ndarray

    @property
    def ok(self) -> bool:
        """True when no sign of an unstitched or non-conforming interface was found."""
        return not (len(self.coincident_pairs) or len(self.hanging_nodes))

    def to_dict(self) -> dict:
        """JSON-ready counts."""
        return {
            "eps": self.eps,
            "conforming": self.ok,
            "coincident_nodes": int(np.unique(self.coincident_pairs).size),
            "coincident_facets": len(self.coincident_facets),
            "hanging_nodes": len(self.hanging_nodes),
        }

    def summary(self) -> str:
        """One line for the command line."""
        if self.ok:
            return f"conforming (no coincident or hanging boundary nodes, eps = {self.eps:g})"
        counts = self.to_dict()
        return (f"NOT conforming: {counts['coincident_nodes']} coincident boundary nodes "
                f"({counts['coincident_facets']} facets), {counts['hanging_nodes']} hanging "
                f"nodes (eps = {self.eps:g})")


def check_conformity(mesh: Mesh, eps: float | None = None) -> Conformity:
    """Look for unstitched parts and hanging nodes in `mesh`.

    Parameters
    ----------
    mesh : Mesh
    eps : float, optional
        Coincidence radius (L-infinity); default
        :func:`~stitchmesh.stitch.default_eps` of the mesh with itself.

    Returns
    -------
    Conformity

    Notes
    -----
    A node is hanging when its distance to a boundary facet it is not a node
    of is below ``TOUCH_RELATIVE`` (0.1) times the shorter of the facet's
    shortest edge and the node's shortest boundary edge, and it coincides with
    none of that facet's nodes. Frames (line cells) are only
    checked for coincident nodes. Facets of cells with mid nodes are taken as
    the straight facets through their corners.
    """
    from scipy.spatial import cKDTree

    from .cells import cell_type_info
    from .stitch import _ball_pairs, _point_facet_distance, _shortest_edge_at_nodes

    if eps is None:
        eps = default_eps(mesh, mesh)
    elif not (np.isfinite(eps) and eps > 0):
        raise ParameterError(f"eps: expected a positive finite number, got {eps!r}")
    info = cell_type_info(mesh.cell_type)
    if info.dim == 1:
        facets = np.arange(mesh.n)[:, None]
        nodes = np.arange(mesh.n)
    else:
        facets, _ = boundary_facets(mesh)
        nodes = np.unique(facets)
    points = mesh.points
    pairs = cKDTree(points[nodes]).query_pairs(eps * (1 - 1e-12), p=np.inf,
                                               output_type="ndarray")
    pairs = nodes[pairs] if len(pairs) else np.empty((0, 2), dtype=np.intp)
    partnered = np.zeros(mesh.n, dtype=bool)
    partnered[pairs.ravel()] = True
    coincident_facets = np.flatnonzero(partnered[facets].all(axis=1)) if len(pairs) \
        else np.empty(0, dtype=np.intp)
    hanging = np.empty(0, dtype=np.intp)
    if info.dim > 1 and len(facets):
        # the straight facet through its corners (mid nodes are nodes of it all the same)
        corner_facets = facets[:, :info.facet_corners]
        corners = points[corner_facets]
        centroids = corners.mean(axis=1)
        radii = np.linalg.norm(corners - centroids[:, None, :], axis=-1).max(axis=1)
        edges = np.linalg.norm(corners - np.roll(corners, -1, axis=1), axis=-1)  # (f, k)
        sizes = edges.min(axis=1)
        # each node's shortest boundary edge: on curved or graded boundaries nodes
        # are close to the facets next to theirs, but never within a tenth of that
        ends = np.stack([corner_facets, np.roll(corner_facets, -1, axis=1)], axis=-1)
        node_size = _shortest_edge_at_nodes(mesh.n, ends, edges)
        counts, facet_index = _ball_pairs(cKDTree(centroids), points[nodes],
                                          float((radii * (1 + TOUCH_RELATIVE)).max()))
        node_index = np.repeat(nodes, counts)
        own = (facets[facet_index] == node_index[:, None]).any(axis=1)
        near = np.abs(points[facets[facet_index]] - points[node_index][:, None, :]).max(axis=2)
        keep = ~own & ~(near < eps).any(axis=1)
        node_index, facet_index = node_index[keep], facet_index[keep]
        distance = _point_facet_distance(points[node_index], corners[facet_index])
        limit = TOUCH_RELATIVE * np.minimum(sizes[facet_index], node_size[node_index])
        hanging = np.unique(node_index[distance < limit])
    return Conformity(float(eps), pairs, coincident_facets, hanging)


def mesh_metrics(mesh: Mesh, dofs_per_node: int | None = None) -> dict:
    """Bandwidth, half bandwidth and profile of the node numbering of `mesh`.

    The metrics of :mod:`stitchmesh.renumber`.

    Returns
    -------
    dict
        ``bandwidth`` (max over cells of n_max - n_min, eq. 14),
        ``half_bandwidth`` ((bandwidth + 1) * dofs_per_node, eq. 15),
        ``profile`` and ``dofs_per_node`` (default the space dimension).
    """
    from .renumber import bandwidth, half_bandwidth, profile

    dofs = mesh.dim if dofs_per_node is None else int(dofs_per_node)
    return {"bandwidth": bandwidth(mesh), "half_bandwidth": half_bandwidth(mesh, dofs),
            "profile": profile(mesh), "dofs_per_node": dofs}


@dataclass(frozen=True)
class BuildResult:
    """What :func:`build_model` made.

    Attributes
    ----------
    model : Model
    mesh : Mesh
        The result: stitched, and renumbered unless renumbering was off.
    composed : Mesh
        The stitched mesh in the numbering of Theorem 2 (before renumbering).
    report : CompositionReport
        One row per subarea (the paper's Table 1).
    renumbered : object or None
        The :class:`stitchmesh.renumber.RenumberResult`, or ``None``.
    conformity : Conformity
        The check of the composed mesh.
    before, after : dict
        :func:`mesh_metrics` of `composed` and `mesh`.
    warnings : tuple of str
        One line each: subareas that share no node with those before them, a
        failed conformity check.
    """

    model: Model
    mesh: Mesh
    composed: Mesh
    report: CompositionReport
    renumbered: object | None
    conformity: Conformity
    before: Mapping[str, int]
    after: Mapping[str, int]
    warnings: tuple[str, ...] = ()

    def to_dict(self) -> dict:
        """The JSON report of ``stitchmesh build``.

        Keys: ``model``, ``steps`` (``subarea``, ``elements``, ``nodes``,
        ``stitched``, ``new_nodes``, ``total_nodes``, ``total_elements``), ``n``,
        ``m``, ``cell_type``, ``dofs_per_node``, ``renumbered``, ``method``,
        ``bandwidth_before``, ``bandwidth_after``, ``half_bandwidth_before``,
        ``half_bandwidth_after``, ``profile_before``, ``profile_after``,
        ``conformity``, ``warnings``.
        """
        report = self.report.to_dict()
        renumbered = self.renumbered
        return {
            "model": self.model.name,
            "steps": report["steps"],
            "n": self.mesh.n,
            "m": self.mesh.m,
            "cell_type": self.mesh.cell_type,
            "dofs_per_node": self.before["dofs_per_node"],
            "renumbered": renumbered is not None,
            "method": None if renumbered is None else renumbered.method,
            "bandwidth_before": self.before["bandwidth"],
            "bandwidth_after": self.after["bandwidth"],
            "half_bandwidth_before": self.before["half_bandwidth"],
            "half_bandwidth_after": self.after["half_bandwidth"],
            "profile_before": self.before["profile"],
            "profile_after": self.after["profile"],
            "conformity": self.conformity.to_dict(),
            "warnings": list(self.warnings),
        }


def _no_progress(desc: str, total: int | None = None):
    return nullcontext(_Ticker())


class _Ticker:
    def update(self, n: int = 1) -> None:
        pass


def build_model(model: Model, *, renumber: bool | None = None, progress=None) -> BuildResult:
    """Build, stitch, check and renumber the subareas of `model`.

    Parameters
    ----------
    model : Model
    renumber : bool, optional
        Override ``model.renumber``.
    progress : callable, optional
        ``progress(desc, total)`` returning a context manager whose value has
        ``update(n=1)`` (e.g. ``tqdm``); called for the stages "meshing",
        "stitching" (``total`` the number of subareas) and "renumbering"
        (``total`` None). Default: silent.

    Returns
    -------
    BuildResult

    Raises
    ------
    ModelError
        Naming the subarea (and the field) at fault: a bad parameter value, a
        transform or set that does not apply, a non-conforming interface, an
        `eps` so large that it would merge nodes of one part.
    """
    progress = progress or _no_progress
    do_renumber = model.renumber if renumber is None else bool(renumber)
    messages: list[str] = []
    parts = []
    with progress("meshing", len(model.subareas)) as bar:
        for subarea in model.subareas:
            parts.append(_mesh_subarea(model, subarea))
            bar.update(1)
    with progress("stitching", len(parts)) as bar:
        composed, report = _compose(model, parts, bar, messages)
    conformity = check_conformity(composed, model.eps)
    if not conformity.ok:
        messages.append(f"the stitched mesh is {conformity.summary()}")
    before = mesh_metrics(composed, model.dofs_per_node)
    renumbered, final, after = None, composed, before
    if do_renumber:
        from .renumber import renumber as renumber_mesh

        kwargs = {} if model.method is None else {"method": model.method}
        with progress("renumbering", None):
            try:
                renumbered = renumber_mesh(composed, dofs_per_node=before["dofs_per_node"],
                                           **kwargs)
            except InputError as error:
                field_path = "model.method" if model.method is not None else "model"
                raise model.error(field_path, f"renumbering failed: {error}") from None
        final = renumbered.mesh
        after = mesh_metrics(final, before["dofs_per_node"])
    return BuildResult(model, final, composed, report, renumbered, conformity,
                       MappingProxyType(before), MappingProxyType(after), tuple(messages))


def _compose(model: Model, parts: list[Mesh], bar, messages: list[str]):
    """:func:`stitch.compose` with its errors and warnings naming the model's subareas."""
    subareas = model.subareas
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", DisconnectedWarning)
            warnings.simplefilter("always", HingeWarning)
            composed, report = compose(parts, model.eps, name=model.name, progress=bar)
    except CompositionError as error:
        subarea = subareas[error.step]
        subject = f"{subarea.path} ({subarea.name!r})"
        cause = error.cause
        if isinstance(cause, NonConformingInterfaceError):
            touched = ", ".join(f"{subareas[i].path} ({subareas[i].name!r})"
                                for i in error.touched) or "the subareas before it"
            detail = describe_mismatch(touched, cause)
            raise model.error(subarea.path, subject=subject, detail=detail) from None
        if getattr(cause, "field", None) == "eps" and model.eps is not None:
            raise model.error("model.eps", f"{cause.detail} (stitching {subject})") from None
        raise model.error(subarea.path, str(cause), subject=subject) from None
    for warning in caught:
        if issubclass(warning.category, DisconnectedWarning):
            step = warning.message.step
            messages.append(f"{subareas[step].path} ({subareas[step].name!r}) shares no node "
                            "with the subareas before it: the mesh is disconnected")
        elif issubclass(warning.category, HingeWarning):
            step = warning.message.step
            messages.append(f"{subareas[step].path} ({subareas[step].name!r}) touches the "
                            "subareas before it only at nodes, sharing no side: a hinge")
        else:
            warnings.warn(warning.message, warning.category, stacklevel=3)
    return composed, report


# -- JSON Schema --------------------------------------------------------------------------
def _number(positive: bool) -> dict:
    return {"type": "number", "exclusiveMinimum": 0} if positive else {"type": "number"}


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


def _param_schema(param: Param) -> dict:
    integer = {"type": "integer", "minimum": 1} if param.positive else {"type": "integer"}
    number = _number(param.positive)
    coordinates = _array({"type": "number"}, None, 1, 3)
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
                        _array({"type": "number"}, 2), param.count, 2)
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
    }
    properties.update({key: _param_schema(param) for key, param in spec.params.items()})
    required = ["shape", *(k for k, p in spec.params.items() if p.required)]
    return {"type": "object", "title": name, "properties": properties, "required": required,
            "additionalProperties": False}


def json_schema() -> dict:
    """The model file format as a JSON Schema (draft 2020-12) of the parsed TOML.

    Returns
    -------
    dict
        Ready for :func:`json.dumps`. It states the structure and types;
        the values are checked by the shape functions when the model is built
        (e.g. that a notch fits in its rectangle).
    """
    vector = _array({"type": "number"}, None, 1, 3)
    axis = {"anyOf": [{"enum": ["x", "y", "z", "X", "Y", "Z"]}, vector]}
    transform_schemas = [
        {"type": "object", "properties": {"translate": vector}, "required": ["translate"],
         "additionalProperties": False, "title": "translate"},
        {"type": "object", "properties": {"rotate": {"type": "number"}, "axis": axis,
                                          "center": vector},
         "required": ["rotate"], "additionalProperties": False, "title": "rotate",
         "description": "rotate degrees (counter-clockwise in 2D) about axis through center"},
        {"type": "object", "properties": {"mirror": axis, "point": vector},
         "required": ["mirror"], "additionalProperties": False, "title": "mirror",
         "description": "reflect in the plane through point normal to the mirror axis"},
        {"type": "object", "properties": {"scale": {"anyOf": [
            {"type": "number"}, vector]}, "center": vector},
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
                    "number": {"type": "number", "exclusiveMinimum": 0},
                    "integer": {"type": "integer", "minimum": 1},
                    "boolean": {"type": "boolean"}}
    options = {key: {**option_types[kind], "description": doc}
               for key, (kind, doc) in MODEL_OPTIONS.items()}
    options["description"] = {"type": "string", "description": MODEL_OPTIONS["description"][1]}
    options["method"]["enum"] = list(_renumber_methods())
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": "https://stitchmesh.invalid/model.schema.json",
        "title": "stitchmesh model file",
        "description": "A body as the ordered list of its subareas (TOML, read with tomllib).",
        "type": "object",
        "properties": {
            "model": {"type": "object", "properties": options, "additionalProperties": False},
            "subarea": {"type": "array", "minItems": 1,
                        "items": {"oneOf": [_subarea_schema(k, s) for k, s in SHAPES.items()]}},
            **{k: {"type": ["object", "array"],
                   "description": "the finite element problem, read by `stitchmesh solve` "
                                  "(docs/solve.md); `build` ignores it"}
               for k in RESERVED_TABLES},
        },
        "required": ["subarea"],
        "additionalProperties": False,
        "$defs": {
            "transforms": {"type": "array", "items": {"oneOf": transform_schemas},
                           "description": "applied in order"},
            "selector": selector,
            "section": {"oneOf": [_subarea_schema(k, s)
                                  for k, s in SHAPES.items() if s.dim == 2]},
        },
    }
