"""Reading a model file: its TOML text checked into a :class:`Model` of :class:`Subarea` tables."""

from __future__ import annotations

import math
import os
import re
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

from ..errors import ModelError
from ..limits import MAX_PATTERN_COPIES
from .body import Body, read_body
from .locate import Locator
from .parameters import read_parameters, substitute, substitute_problem
from .paths import UnsafePathError, resolve_inside
from .patterns import Pattern, parse_pattern
from .spec import MODEL_OPTIONS, RESERVED_TABLES, SHAPES, SUBAREA_KEYS, TRANSFORMS, renumber_methods
from .values import check_keys, describe, show, suggest, type_problem

__all__ = ["Model", "Subarea", "Transform", "load_model", "parse_model", "read_model_text"]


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
        The 2D section of an ``extrude`` or a ``revolve``.
    pattern : Pattern or None
        Copies of the placed subarea (:mod:`.patterns`).
    element_size : float or None
        Target element size for the divisions it (and its section) leaves out
        (:mod:`stitchmesh.model.divisions`); ``None``: ``[model] element_size``.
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
    pattern: Pattern | None = None
    element_size: float | None = None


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
    refine : int
        Every subarea's divisions multiplied by this factor when
        built (:mod:`stitchmesh.model.refine`); default 1.
    method : str or None
        Renumbering method, ``None`` for the default of :mod:`stitchmesh.renumber`.
    output : pathlib.Path or None
        ``[model] output`` joined to the model file's folder (it lies inside
        it), or the path the caller gave instead.
    description : str
    reserved : mapping
        The ``material``, ``support`` and ``load`` tables as read, with their
        expressions evaluated.
    source : str
        The file name used in messages.
    parameters : mapping of str to float
        The values of the ``[parameters]`` (after overrides), in file order.
    element_size : float or None
        Target element size of the subareas that leave out their divisions
        (:mod:`stitchmesh.model.divisions`).
    body : Body or None
        The ``[body]`` table (:mod:`stitchmesh.model.body`), stitched after the
        subareas.
    order, serendipity : int or None, bool or None
        ``[model] order`` and ``serendipity``: the element order of every subarea
        (:func:`~stitchmesh.model.refine.with_element_order`); None leaves each
        subarea's own.
    """

    name: str
    subareas: tuple[Subarea, ...]
    eps: float | None = None
    dofs_per_node: int | None = None
    renumber: bool = True
    refine: int = 1
    method: str | None = None
    output: Path | None = None
    description: str = ""
    reserved: Mapping[str, object] = field(default_factory=dict)
    source: str = "<string>"
    parameters: Mapping[str, float] = field(default_factory=dict)
    element_size: float | None = None
    body: Body | None = None
    order: int | None = None
    serendipity: bool | None = None
    _locator: Locator | None = field(default=None, repr=False, compare=False)

    def error(self, field_path: str | None, detail: str, subject: str | None = None
              ) -> ModelError:
        """A :class:`ModelError` for `field_path`, with its line when it can be found.

        `subject` replaces the field path at the start of the message (e.g. to
        add the subarea's name).
        """
        line = self._locator.line(field_path) if self._locator and field_path else None
        return ModelError(self.source, line, field_path, detail, subject)


def load_model(path, *, parameters: Mapping[str, object] | None = None,
               output=None) -> Model:
    """Read and check a model file.

    Parameters
    ----------
    path : str or os.PathLike
        A TOML file (UTF-8).
    parameters : mapping of str to (number or str), optional
        New values of parameters of the file's ``[parameters]`` table:
        numbers or expressions (which may name other parameters).
    output : str or os.PathLike, optional
        The mesh file to write instead of ``[model] output``: the caller's own
        choice (e.g. ``build -o``), taken as given. The file's ``output`` must
        lie inside the model file's folder.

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
    return parse_model(text, source=str(path), directory=path.parent, default_name=path.stem,
                       parameters=parameters, output=output)


def read_model_text(path) -> tuple[Path, str]:
    """The path and UTF-8 text of a model file.

    Raises
    ------
    FileNotFoundError
        If `path` does not exist.
    IsADirectoryError
        If `path` is a directory.
    ModelError
        If the file is not UTF-8 text.
    """
    path = Path(os.fspath(path))
    if path.is_dir():
        raise IsADirectoryError(f"{str(path)!r}: is a directory, not a model file")
    if not path.is_file():
        raise FileNotFoundError(f"{str(path)!r}: no such model file")
    try:
        return path, path.read_text(encoding="utf-8")
    except UnicodeDecodeError as error:
        raise ModelError(str(path), None, None, f"not a UTF-8 text file ({error})") from None


def parse_model(text: str, source: str = "<string>", directory=None,
                default_name: str = "model", *,
                parameters: Mapping[str, object] | None = None, output=None) -> Model:
    """Check the TOML `text` of a model file (see :func:`load_model`).

    Parameters
    ----------
    text : str
        The file's content.
    source : str
        The name used in error messages.
    directory : str or os.PathLike, optional
        The model file's folder, which ``[model].output`` must lie in;
        default the current directory.
    default_name : str
        The model's name when ``[model].name`` is not given.
    parameters, output
        As for :func:`load_model`.
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        message = str(error)
        found = re.search(r"\(at line (\d+), column \d+\)", message)
        line_number = int(found.group(1)) if found else None
        raise ModelError(source, line_number, None, f"invalid TOML: {message}") from None
    locator = Locator(text)

    def fail(field_path, detail, subject=None):
        line = locator.line(field_path) if field_path and subject is None else None
        raise ModelError(source, line, field_path, detail, subject)

    known = ("model", "parameters", "subarea", "body", *RESERVED_TABLES)
    values = read_parameters(data.get("parameters", {}), parameters, fail)
    for key in data:
        if key not in known:
            fail(key, f"unknown top-level key{suggest(key, known)}; expected one of "
                      f"{', '.join(known)}")
    for key in RESERVED_TABLES:  # checked by stitchmesh.fem when the model is solved
        value = data.get(key, {})
        if not (isinstance(value, dict) or
                (isinstance(value, list) and all(isinstance(v, dict) for v in value))):
            fail(key, f"expected a table or an array of tables (read by the finite element "
                      f"solution), got {show(value)}")
    options = data.get("model", {})
    if not isinstance(options, dict):
        fail("model", f"expected a table, got {show(options)}")
    check_keys(options, MODEL_OPTIONS, "model", fail)
    options = {key: substitute(value, MODEL_OPTIONS[key][0], values, f"model.{key}", fail)
               for key, value in options.items()}
    for key, value in options.items():
        kind = MODEL_OPTIONS[key][0]
        problem = type_problem(value, kind)
        if problem:
            fail(f"model.{key}", problem)
    eps = options.get("eps")
    if eps is not None and not (math.isfinite(eps) and eps > 0):
        fail("model.eps", f"expected a positive finite number, got {eps!r}")
    dofs = options.get("dofs_per_node")
    if dofs is not None and dofs < 1:
        fail("model.dofs_per_node", f"expected a positive integer, got {dofs!r}")
    refine = options.get("refine", 1)
    if refine < 1:
        fail("model.refine", f"expected a positive integer, got {refine!r}")
    order = options.get("order")
    if order is not None and order not in (1, 2):
        fail("model.order", f"expected 1 (linear cells) or 2 (quadratic cells), got {order!r}")
    if options.get("serendipity") and order != 2:
        fail("model.serendipity", "serendipity = true needs order = 2 in [model] (cells "
                                  "without centre nodes are quadratic)")
    for key in ("name", "output", "method"):
        if key in options and not options[key]:
            fail(f"model.{key}", f"expected a non-empty string, got {options[key]!r}")
    method = options.get("method")
    if method is not None:
        methods = renumber_methods()
        if method not in methods:
            fail("model.method", f"unknown renumbering method {method!r}"
                                 f"{suggest(method, methods)}; expected one of "
                                 f"{', '.join(methods)}")

    body = read_body(data["body"], values, fail) if "body" in data else None
    if "subarea" not in data and body is None:
        fail(None, "no [[subarea]] table: a model needs at least one subarea (or a [body])")
    raw = data.get("subarea", [])
    if not isinstance(raw, list) or not (raw or body) or not all(isinstance(t, dict)
                                                                  for t in raw):
        fail("subarea", f"expected an array of tables ([[subarea]]), got {show(raw)}")
    element_size = options.get("element_size")
    if element_size is not None and not (math.isfinite(element_size) and element_size > 0):
        fail("model.element_size", f"expected a positive finite number, got {element_size!r}")
    subareas = tuple(_parse_subarea(table, k, f"subarea[{k}]", fail, values,
                                    sized=element_size is not None)
                     for k, table in enumerate(raw, start=1))
    _check_copies(subareas, fail)
    first = subareas[0] if subareas else None
    for s in subareas[1:]:
        if _shape_dim(s) != _shape_dim(first):
            fail(f"{s.path}.shape", f"a {_shape_dim(s)}D shape {s.shape!r} cannot be "
                                    f"stitched to the {_shape_dim(first)}D subareas "
                                    f"before it ({first.path} is a {first.shape!r})")
    if body is not None and first is not None and body.dim != _shape_dim(first):
        fail("body.kind", f"a {body.dim}D body cannot be stitched to the "
                          f"{_shape_dim(first)}D subareas ({first.path} is a {first.shape!r})")
    base = Path(directory) if directory is not None else Path()
    if output is not None:
        output = Path(os.fspath(output))
    elif options.get("output") is not None:
        try:
            output = resolve_inside(base, options["output"], "model.output")
        except UnsafePathError as error:
            fail(error.field, error.detail)
    return Model(
        name=options.get("name", default_name),
        subareas=subareas,
        eps=None if eps is None else float(eps),
        dofs_per_node=dofs,
        renumber=options.get("renumber", True),
        refine=refine,
        method=method,
        output=output,
        description=options.get("description", ""),
        reserved=MappingProxyType(substitute_problem(
            {k: data[k] for k in RESERVED_TABLES if k in data}, values, fail)),
        parameters=MappingProxyType(values),
        element_size=None if element_size is None else float(element_size),
        body=body,
        order=order,
        serendipity=options.get("serendipity"),
        source=source,
        _locator=locator,
    )


def _check_copies(subareas, fail) -> None:
    """Refuse, before anything is meshed, more pattern copies than a model may have."""
    total = 0
    for subarea in subareas:
        if subarea.pattern is None:
            continue
        total += subarea.pattern.count
        if total > MAX_PATTERN_COPIES:
            fail(f"{subarea.path}.pattern.count",
                 f"{total:,} pattern copies in the model (this pattern has "
                 f"{subarea.pattern.count:,}), more than the {MAX_PATTERN_COPIES:,} a model "
                 "may have (each copy is a step of the stitching); make each copy a larger "
                 "subarea, or split the model")


def _shape_dim(subarea: Subarea) -> int:
    return SHAPES[subarea.shape].dim


def _parse_subarea(table: dict, index: int, path: str, fail, values: Mapping[str, float],
                   section_of: str | None = None, parent: str = "",
                   sized: bool = False) -> Subarea:
    if "shape" not in table:
        fail(path, "missing key 'shape'; expected one of " + ", ".join(SHAPES))
    shape = table["shape"]
    if not isinstance(shape, str):
        fail(f"{path}.shape", f"expected a string naming the shape, got {show(shape)}")
    if shape not in SHAPES:
        fail(f"{path}.shape", f"unknown shape {shape!r}{suggest(shape, SHAPES)}; expected "
                              f"one of {', '.join(SHAPES)}")
    spec = SHAPES[shape]
    if section_of is not None and spec.dim != 2:
        article = "an" if parent[:1] in tuple("aeiou") else "a"
        fail(f"{path}.shape", f"the section of {article} {parent} must be a 2D shape "
                              f"({', '.join(k for k, s in SHAPES.items() if s.dim == 2)}), "
                              f"got {shape!r}")
    allowed = (*SUBAREA_KEYS, *spec.params)
    check_keys(table, allowed, path, fail, f" for shape {shape!r}")
    element_size = None
    if "element_size" in table:
        element_size = substitute(table["element_size"], "number", values,
                                  f"{path}.element_size", fail)
        if type_problem(element_size, "number") or not (math.isfinite(element_size) and
                                                        element_size > 0):
            fail(f"{path}.element_size", f"expected a positive finite number, got "
                                         f"{show(element_size)}")
        sized = True
    for key, param in spec.params.items():
        if param.required and key not in table and not (key == "divisions" and sized):
            fail(path, f"missing key {key!r}, required by shape {shape!r} "
                       f"({describe(param)}: {param.doc})")
    name = table.get("name", section_of if section_of is not None else f"{shape}_{index}")
    if not isinstance(name, str) or not name:
        fail(f"{path}.name", f"expected a non-empty string, got {show(name)}")
    params, section = {}, None
    for key, param in spec.params.items():
        if key not in table:
            continue
        value = table[key]
        if param.kind == "section":
            if not isinstance(value, dict):
                fail(f"{path}.{key}", f"expected a table with a 2D shape, got {show(value)}")
            section = _parse_subarea(value, index, f"{path}.{key}", fail, values,
                                     section_of=name, parent=shape,
                                     sized=sized)
            continue
        value = substitute(value, param.kind, values, f"{path}.{key}", fail)
        problem = type_problem(value, param.kind)
        if problem:
            fail(f"{path}.{key}", problem)
        params[key] = value
    transforms = _parse_transforms(table.get("transforms", []), f"{path}.transforms", fail,
                                   values)
    rename = table.get("rename_sets", {})
    if not isinstance(rename, dict):
        fail(f"{path}.rename_sets", f"expected a table of old = \"new\" names, got "
                                    f"{show(rename)}")
    for old, new in rename.items():
        if not isinstance(new, str) or not new:
            fail(f"{path}.rename_sets.{old}", f"expected a non-empty string, got {show(new)}")
    add = table.get("add_sets", {})
    if not isinstance(add, dict):
        fail(f"{path}.add_sets", f"expected a table of set definitions, got {show(add)}")
    add = {set_name: _check_selector(definition, f"{path}.add_sets.{set_name}", fail, values)
           for set_name, definition in add.items()}
    drop = table.get("drop_sets", [])
    if not isinstance(drop, list) or not all(isinstance(d, str) for d in drop):
        fail(f"{path}.drop_sets", f"expected an array of set names, got {show(drop)}")
    pattern = None
    if "pattern" in table:
        if section_of is not None:
            fail(f"{path}.pattern", "a section takes no pattern; put it on the subarea "
                                    "that extrudes or revolves the section")
        pattern = parse_pattern(table["pattern"], f"{path}.pattern", fail, values, spec.params)
    return Subarea(index, path, shape, name, MappingProxyType(params), transforms,
                   MappingProxyType(dict(rename)), MappingProxyType(dict(add)), tuple(drop),
                   section, pattern,
                   None if element_size is None else float(element_size))


def _parse_transforms(raw, path: str, fail, values: Mapping[str, float]
                      ) -> tuple[Transform, ...]:
    if not isinstance(raw, list):
        fail(path, f"expected an array of transform tables, got {show(raw)}")
    transforms = []
    for j, item in enumerate(raw, start=1):
        where = f"{path}[{j}]"
        if not isinstance(item, dict):
            fail(where, f"expected a table such as {{ translate = [1.0, 0.0] }}, got "
                        f"{show(item)}")
        ops = [key for key in item if key in TRANSFORMS]
        if len(ops) != 1:
            fail(where, f"expected exactly one of {', '.join(TRANSFORMS)}, got "
                        f"{', '.join(ops) if ops else 'none'} in {show(item)}")
        op = ops[0]
        for key in item:
            if key != op and key not in TRANSFORMS[op]:
                allowed = (op, *TRANSFORMS[op])
                fail(f"{where}.{key}", f"unknown key for {op}{suggest(key, allowed)}; "
                                       f"expected {', '.join(allowed)}")
        kinds = {"translate": "numbers", "rotate": "number", "mirror": "axis",
                 "scale": "number|numbers", "axis": "axis", "center": "numbers",
                 "point": "numbers"}
        item = {key: substitute(value, kinds[key], values, f"{where}.{key}", fail)
                for key, value in item.items()}
        for key, value in item.items():
            problem = type_problem(value, kinds[key])
            if problem:
                fail(f"{where}.{key}", problem)
        transforms.append(Transform(op, item[op], MappingProxyType(
            {k: v for k, v in item.items() if k != op})))
    return tuple(transforms)


def _check_selector(definition, path: str, fail, values: Mapping[str, float]) -> dict:
    if not isinstance(definition, dict) or len(definition) != 1 or not (
            set(definition) <= {"union", "box"}):
        fail(path, "expected a table with one key, union = [\"set\", ...] or "
                   f"box = [[min...], [max...]], got {show(definition)}")
    (kind, value), = definition.items()
    if kind == "union":
        if not isinstance(value, list) or not value or not all(isinstance(v, str) for v in value):
            fail(f"{path}.union", f"expected a non-empty array of set names, got {show(value)}")
    else:
        value = substitute(value, "points", values, f"{path}.box", fail)
        problem = type_problem(value, "points")
        if problem or len(value) != 2:
            fail(f"{path}.box", f"expected [[min coordinates], [max coordinates]], got "
                                f"{show(value)}")
    return {kind: value}

