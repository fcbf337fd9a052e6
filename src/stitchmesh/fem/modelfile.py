"""The ``[material]``, ``[[support]]`` and ``[[load]]`` tables of a model file.

:mod:`stitchmesh.model` reads the geometry (``[model]``, ``[[subarea]]``) and
keeps these three tables, unread, in ``Model.reserved``; this module checks
them and turns them into the objects of :mod:`stitchmesh.fem.problem`::

    [material]               # elasticity ...
    E = 210e3
    nu = 0.3
    plane = "stress"         # 2D only: "strain" (default) or "stress"
    thickness = 2.0          # 2D only, default 1
    # ... or heat conduction: conductivity = 45.0 (and thickness)

    [[support]]              # fixed components (default all, value 0)
    set = "left"
    components = ["x", "y"]
    value = 0.0              # or one number per component

    [[support]]              # a symmetry plane: the normal component is zero
    set = "bottom"
    symmetry = true

    [[load]]
    type = "traction"        # traction | pressure | body_force | flux | source
    set = "right"            # a node set (not for body_force and source)
    value = [10.0, 0.0]      # a vector for traction and body_force, else a number
    # cells = "web"          # body_force and source: only this cell set

Errors are :class:`stitchmesh.model.ModelError` naming the file, the line
where it can be found, and the field, with supports and loads counted from 1
as the subareas are: ``plate.toml:31: support[2].set: unknown node set 'bottm'
(known: bottom, left, notch, right, top)``.
"""

from __future__ import annotations

import copy
import difflib
import math
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError
from ..mesh import Mesh
from .analysis import Solution, solve
from .problem import (
    PLANES,
    BodyForce,
    FieldError,
    Flux,
    Material,
    Pressure,
    Source,
    Support,
    Symmetry,
    ThermalMaterial,
    Traction,
)

__all__ = ["LOAD_TYPES", "Problem", "load_problem", "parse_problem", "read_problem",
           "solve_model", "solve_problem"]

ELASTIC_KEYS = ("E", "nu", "plane", "thickness")
THERMAL_KEYS = ("conductivity", "thickness")
SUPPORT_KEYS = ("set", "components", "value", "symmetry")
LOAD_KEYS = ("type", "set", "value", "cells")
LOAD_TYPES = {
    "traction": Traction,
    "pressure": Pressure,
    "body_force": BodyForce,
    "flux": Flux,
    "source": Source,
}
"""The ``type`` of a ``[[load]]`` and the class it makes."""
PROBLEM_TABLES = ("material", "support", "load")
"""The top-level tables this module reads."""
_VECTOR_LOADS = ("traction", "body_force")
_VOLUME_LOADS = ("body_force", "source")
_ELASTIC_LOADS = ("traction", "pressure", "body_force")


@dataclass(frozen=True)
class Problem:
    """The checked tables: what :func:`stitchmesh.fem.solve` takes.

    Attributes
    ----------
    material : Material or ThermalMaterial
    supports : tuple of Support or Symmetry
    loads : tuple of loads
    support_labels, load_labels : tuple of str
        ``support[1]``, ... and ``load[1]``, ...: how errors name them.
    """

    material: Material | ThermalMaterial
    supports: tuple
    loads: tuple
    support_labels: tuple[str, ...]
    load_labels: tuple[str, ...]


# -- lines ------------------------------------------------------------------------------
_HEADER = re.compile(r"^\s*(\[\[?)\s*([A-Za-z0-9_.\-]+)\s*\]\]?\s*(?:#.*)?$")
_FIELD = re.compile(r"^([A-Za-z_]+)(?:\[(\d+)\])?(?:\.([A-Za-z_]+))?$")


class _Lines:
    """Lines of ``material.E``, ``support[2].set``, ``load[1]`` in the text (when written
    as ``[material]``, ``[[support]]`` and ``[[load]]`` headers)."""

    def __init__(self, text: str | None):
        self.lines = (text or "").splitlines()
        self.headers = [(k, m.group(2), m.group(1) == "[[")
                        for k, line in enumerate(self.lines) if (m := _HEADER.match(line))]

    def __call__(self, field: str) -> int | None:
        match = _FIELD.match(field)
        if not match:
            return None
        table, index, key = match.group(1), match.group(2), match.group(3)
        starts = [k for k, name, is_array in self.headers
                  if name == table and is_array == (index is not None)]
        position = int(index) - 1 if index is not None else 0
        if position >= len(starts):
            return None
        start = starts[position]
        later = [k for k, _, _ in self.headers if k > start]
        end = later[0] if later else len(self.lines)
        if key is not None:
            pattern = re.compile(rf"^\s*{re.escape(key)}\s*=")
            for k in range(start + 1, end):
                if pattern.match(self.lines[k]):
                    return k + 1
        return start + 1


def _error(source: str, lines: _Lines, field: str, detail: str):
    from ..model import ModelError

    return ModelError(source, lines(field), field, detail)


def _suggest(word: str, choices) -> str:
    close = difflib.get_close_matches(str(word), list(choices), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _is_number(value) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(
        value)


def _show(value) -> str:
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
        return "an array of tables"
    return repr(value)


# -- parsing ----------------------------------------------------------------------------
def parse_problem(tables: Mapping, source: str = "<string>", text: str | None = None
                  ) -> Problem:
    """Check the ``material``, ``support`` and ``load`` tables of a model file.

    Parameters
    ----------
    tables : mapping
        The raw tables by name, e.g. :attr:`stitchmesh.model.Model.reserved`.
    source : str
        The file name for messages.
    text : str, optional
        The file's text, to give line numbers.

    Returns
    -------
    Problem

    Raises
    ------
    stitchmesh.model.ModelError
        A missing ``[material]``, an unknown key or load type, a value of the
        wrong type or out of range. Set names are checked against the mesh by
        :func:`solve_model`.
    """
    lines = _Lines(text)

    def fail(field, detail):
        raise _error(source, lines, field, detail)

    material = _material(tables.get("material"), fail)
    thermal = isinstance(material, ThermalMaterial)
    supports = _array(tables.get("support"), "support", fail)
    loads = _array(tables.get("load"), "load", fail)
    parsed_supports = tuple(_support(t, f"support[{k}]", thermal, fail)
                            for k, t in enumerate(supports, start=1))
    parsed_loads = tuple(_load(t, f"load[{k}]", thermal, fail)
                         for k, t in enumerate(loads, start=1))
    return Problem(material, parsed_supports, parsed_loads,
                   tuple(f"support[{k}]" for k in range(1, len(supports) + 1)),
                   tuple(f"load[{k}]" for k in range(1, len(loads) + 1)))


def _array(raw, name: str, fail) -> list:
    if raw is None:
        return []
    if not isinstance(raw, list) or not all(isinstance(t, dict) for t in raw):
        fail(name, f"expected an array of tables ([[{name}]]), got {_show(raw)}")
    return raw


def _unknown_keys(table: dict, known, path: str, fail) -> None:
    for key in table:
        if key not in known:
            fail(f"{path}.{key}", f"unknown key{_suggest(key, known)}; expected one of "
                                  f"{', '.join(known)}")


def _material(raw, fail):
    if raw is None:
        fail("material", "no [material] table: a solve needs E and nu (elasticity) or "
                         "conductivity (heat conduction)")
    if not isinstance(raw, dict):
        fail("material", f"expected a table, got {_show(raw)}")
    thermal = "conductivity" in raw
    if thermal and ("E" in raw or "nu" in raw):
        fail("material.conductivity", "a material is either elastic (E, nu) or a heat "
                                      "conductor (conductivity), not both")
    known = THERMAL_KEYS if thermal else ELASTIC_KEYS
    _unknown_keys(raw, known, "material", fail)
    for key, value in raw.items():
        if key != "plane" and not _is_number(value):
            fail(f"material.{key}", f"expected a number, got {_show(value)}")
    if not thermal:
        for key in ("E", "nu"):
            if key not in raw:
                fail(f"material.{key}", "missing: an elastic material needs E and nu (or "
                                        "give conductivity for heat conduction)")
        plane = raw.get("plane", "strain")
        if plane not in PLANES:
            fail("material.plane", f"expected one of {', '.join(map(repr, PLANES))}, "
                                   f"got {_show(plane)}")
    try:
        if thermal:
            return ThermalMaterial(raw["conductivity"], raw.get("thickness", 1.0))
        return Material(raw["E"], raw["nu"], raw.get("plane", "strain"),
                        raw.get("thickness", 1.0))
    except FieldError as error:
        fail(f"material.{error.field}", error.detail)


def _numbers(value, path: str, fail, count: int | None = None, what: str = "") -> object:
    if _is_number(value) and count in (None, 1):
        return float(value)
    if isinstance(value, list) and value and all(_is_number(v) for v in value) and (
            count is None or len(value) == count):
        return [float(v) for v in value]
    expected = what or ("a number" if count == 1 else "a number or a list of numbers")
    fail(path, f"expected {expected}, got {_show(value)}")


def _support(table: dict, path: str, thermal: bool, fail):
    _unknown_keys(table, SUPPORT_KEYS, path, fail)
    if "set" not in table:
        fail(f"{path}.set", "missing: a support needs the name of a node set")
    name = table["set"]
    if not isinstance(name, str) or not name:
        fail(f"{path}.set", f"expected the name of a node set, got {_show(name)}")
    symmetry = table.get("symmetry", False)
    if not isinstance(symmetry, bool):
        fail(f"{path}.symmetry", f"expected true or false, got {_show(symmetry)}")
    if symmetry:
        for key in ("components", "value"):
            if key in table:
                fail(f"{path}.{key}", "a symmetry plane fixes the normal component to 0: "
                                      f"leave {key} out")
        if thermal:
            fail(f"{path}.symmetry", "a symmetry plane of a heat conduction problem is an "
                                     "insulated boundary: leave it free")
        return Symmetry(name)
    components = table.get("components")
    if thermal and components is not None:
        fail(f"{path}.components", "a heat conduction problem has one unknown per node: "
                                   "leave components out")
    if components is not None:
        ok = isinstance(components, str) or (
            isinstance(components, list) and components
            and all(isinstance(c, str) for c in components))
        if not ok:
            fail(f"{path}.components", f"expected \"all\" or a list such as [\"x\", \"z\"], "
                                       f"got {_show(components)}")
    value = _numbers(table.get("value", 0.0), f"{path}.value", fail)
    return Support(name, components, value)


def _load(table: dict, path: str, thermal: bool, fail):
    _unknown_keys(table, LOAD_KEYS, path, fail)
    kind = table.get("type")
    if kind is None:
        fail(f"{path}.type", f"missing: one of {', '.join(LOAD_TYPES)}")
    if kind not in LOAD_TYPES:
        fail(f"{path}.type", f"unknown load type {_show(kind)}{_suggest(kind, LOAD_TYPES)}; "
                             f"expected one of {', '.join(LOAD_TYPES)}")
    if thermal == (kind in _ELASTIC_LOADS):
        allowed = "flux, source" if thermal else "traction, pressure, body_force"
        problem = ("a heat conduction ([material] conductivity)" if thermal
                   else "an elasticity")
        fail(f"{path}.type", f"{problem} problem takes {allowed}, got {kind!r}")
    if "value" not in table:
        fail(f"{path}.value", "missing: the load's magnitude")
    vector = kind in _VECTOR_LOADS
    value = _numbers(table["value"], f"{path}.value", fail, None if vector else 1,
                     "a list of numbers (one per coordinate)" if vector else "a number")
    if vector and not isinstance(value, list):
        fail(f"{path}.value", f"expected a list of numbers (one per coordinate), got "
                              f"{table['value']!r}")
    if kind in _VOLUME_LOADS:
        if "set" in table:
            fail(f"{path}.set", f"a {kind} acts on cells: use cells = \"<cell set>\" "
                                "(or nothing, for the whole body)")
        cells = table.get("cells")
        if cells is not None and (not isinstance(cells, str) or not cells):
            fail(f"{path}.cells", f"expected the name of a cell set, got {_show(cells)}")
        return LOAD_TYPES[kind](value, cells)
    if "cells" in table:
        fail(f"{path}.cells", f"a {kind} acts on a boundary: give set = \"<node set>\"")
    name = table.get("set")
    if not isinstance(name, str) or not name:
        fail(f"{path}.set", f"expected the name of a node set, got {_show(name)}"
             if name is not None else "missing: a surface load needs the name of a node set")
    return LOAD_TYPES[kind](name, value)


# -- building and solving ---------------------------------------------------------------
def read_problem(path, parameters=None):
    """Read a model file and check its geometry and problem tables, building nothing.

    `parameters` gives new values of the model's ``[parameters]`` (see
    :func:`stitchmesh.model.load_model`).

    Returns
    -------
    model : stitchmesh.model.Model
    problem : Problem
    text : str
        The file's text (for the lines of later errors).
    """
    from ..model import parse_model, read_model_text

    path, text = read_model_text(path)
    model = parse_model(text, source=str(path), directory=path.parent, default_name=path.stem,
                        parameters=parameters)
    # the tables as parse_model read them, with the expressions of [parameters] evaluated
    problem = parse_problem({k: v for k, v in model.reserved.items() if k in PROBLEM_TABLES},
                            model.source, text)
    return model, problem, text


def load_problem(path, *, renumber: bool | None = None, refine: int | None = None,
                 progress=None, parameters=None, order: int | None = None,
                 serendipity: bool | None = None):
    """Read a model file, build its mesh and check its problem tables.

    Parameters
    ----------
    path : str or os.PathLike
    renumber : bool, optional
        Override ``[model] renumber`` (see :func:`stitchmesh.model.build_model`).
    refine : int, optional
        Override ``[model] refine``.
    progress : callable, optional
        Passed to :func:`stitchmesh.model.build_model`.
    parameters : mapping, optional
        New values of the model's ``[parameters]`` (see
        :func:`stitchmesh.model.load_model`).
    order, serendipity : optional
        The element order of every subarea (see :func:`stitchmesh.model.build_model`).

    Returns
    -------
    build : stitchmesh.model.BuildResult
        ``build.mesh`` is the (renumbered) mesh.
    problem : Problem
    """
    from ..model import build_model

    model, problem, _ = read_problem(path, parameters=parameters)
    build = build_model(model, renumber=renumber, refine=refine, progress=progress,
                        order=order, serendipity=serendipity)
    return build, problem


def solve_problem(mesh: Mesh, problem: Problem, solver: str = "auto",
                  source: str = "<string>", text: str | None = None, *,
                  recovery: str = "spr", stages=None) -> Solution:
    """Solve `problem` on `mesh`, reporting bad set names as model file errors
    (`stages` as for :func:`stitchmesh.fem.solve`)."""
    try:
        return solve(mesh, problem.material, problem.supports, problem.loads, solver,
                     support_labels=problem.support_labels, load_labels=problem.load_labels,
                     recovery=recovery, stages=stages)
    except FieldError as error:
        field = f"{error.item}.{error.field}" if error.item else error.field
        raise _error(source, _Lines(text), field, error.detail) from None
    except InputError as error:  # a singular system, a mesh the solver cannot take
        if error.file is not None:
            raise
        raise _naming_file(error, source) from None


def _naming_file(error: InputError, source: str) -> InputError:
    """A copy of `error` (same class and attributes) whose message starts with `source`."""
    named = copy.copy(error)
    named.file = source
    named.args = (f"{source}: {error}", *error.args[1:])
    return named


def solve_model(path, solver: str = "auto", *, renumber: bool | None = None, progress=None):
    """Build and solve a model file: :func:`load_problem`, then :func:`stitchmesh.fem.solve`.

    Returns
    -------
    build : stitchmesh.model.BuildResult
    solution : Solution
    """
    path = Path(os.fspath(path))
    build, problem = load_problem(path, renumber=renumber, progress=progress)
    solution = solve_problem(build.mesh, problem, solver, build.model.source,
                             path.read_text(encoding="utf-8"))
    return build, solution
