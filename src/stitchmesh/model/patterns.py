"""Patterns: a subarea repeated along a line or about an axis, each copy stitched in order.

A ``pattern`` table on a ``[[subarea]]`` makes ``count`` copies of the placed
subarea (its shape, transforms and node sets): a **linear** pattern moves copy
k (from 1) by ``(k - 1) * step``, a **polar** one turns it by ``(k - 1) *
angle`` degrees about ``center`` (and ``axis`` in 3D). The copies are stitched
one after the other, as subareas of their own, so copies that touch conform by
the same rule as any two subareas. Copy k is named ``<name>_k`` (the parts of a
composite shape ``<name>_k_<part>``); its cells are in the cell sets
``<name>_k`` and ``<name>``; each node set is kept under its own name (joined
over the copies) and also named ``<set>_k`` for the sets in ``numbered_sets``
(default: every set). ``vary`` gives shape parameters one value per copy
(``vary = { hole_radii = [0.6, 0.9, 0.6] }``): copy k is meshed with the k-th.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from ..errors import ParameterError
from ..limits import check_mesh_size
from ..mesh import Mesh
from .parameters import substitute
from .spec import Param
from .values import show, suggest, type_problem

__all__ = ["PATTERN_KEYS", "Pattern", "parse_pattern", "pattern_copies", "pattern_schema"]

PATTERN_KEYS: Mapping[str, tuple[str, str]] = {
    "kind": ("string", '"linear" (copies along step) or "polar" (copies about an axis)'),
    "count": ("integer", "number of copies, the subarea itself the first"),
    "step": ("numbers", "linear: the vector from each copy to the next"),
    "angle": ("number", "polar: degrees from each copy to the next, right-hand rule"),
    "center": ("numbers", "polar: a point of the axis; default the origin"),
    "axis": ("axis", 'polar, 3D: "x", "y", "z" or a vector; default "z"'),
    "numbered_sets": ("strings", "node sets also named <set>_k in copy k; default every set"),
    "vary": ("table", "shape parameters that differ between the copies: one value per copy"),
}
"""The keys of a ``pattern`` table: (kind of value, meaning)."""

_REQUIRED = {"linear": ("kind", "count", "step"), "polar": ("kind", "count", "angle")}


@dataclass(frozen=True)
class Pattern:
    """A checked ``pattern`` table.

    Attributes
    ----------
    kind : str
        ``"linear"`` or ``"polar"``.
    count : int
        Number of copies, at least 1.
    step : tuple of float or None
        The linear pattern's vector.
    angle : float or None
        The polar pattern's angle between successive copies, in degrees.
    center : tuple of float or None
        A point of the polar pattern's axis (None: the origin).
    axis : str or tuple of float
        The polar pattern's axis in 3D.
    numbered_sets : tuple of str or None
        The node sets named ``<set>_k`` in copy k; None for every set.
    vary : mapping of str to tuple
        Shape parameters with one value per copy (``count`` values each).
    """

    kind: str
    count: int
    step: tuple[float, ...] | None = None
    angle: float | None = None
    center: tuple[float, ...] | None = None
    axis: object = "z"
    numbered_sets: tuple[str, ...] | None = None
    vary: Mapping[str, tuple] = field(default_factory=dict)


def parse_pattern(raw, path: str, fail, values: Mapping[str, float],
                  params: Mapping[str, Param] | None = None) -> Pattern:
    """Check the ``pattern`` table `raw` of the subarea at `path`.

    Numbers may be expressions of the ``[parameters]`` (`values`); `fail(field,
    detail)` raises the model's error naming ``<path>.<key>``; `params` are the
    shape's parameters, which ``vary`` may name.
    """
    if not isinstance(raw, dict):
        fail(path, 'expected a table such as { kind = "linear", count = 3, step = [1.0, 0.0] }, '
                   f"got {show(raw)}")
    kind = raw.get("kind")
    if kind not in _REQUIRED:
        fail(f"{path}.kind" if "kind" in raw else path,
             f"expected kind = \"linear\" or \"polar\", got {show(kind)}"
             f"{suggest(kind, _REQUIRED) if isinstance(kind, str) else ''}")
    allowed = (*_REQUIRED[kind], *(("center", "axis") if kind == "polar" else ()),
               "numbered_sets", "vary")
    for key in raw:
        if key not in allowed:
            fail(f"{path}.{key}", f"unknown key for a {kind} pattern{suggest(key, allowed)}; "
                                  f"expected one of {', '.join(allowed)}")
    for key in _REQUIRED[kind]:
        if key not in raw:
            fail(path, f"missing key {key!r}, required by a {kind} pattern "
                       f"({PATTERN_KEYS[key][1]})")
    given = {}
    for key, value in raw.items():
        if key in ("kind", "numbered_sets", "vary"):
            continue
        kind_of = PATTERN_KEYS[key][0]
        value = substitute(value, kind_of, values, f"{path}.{key}", fail)
        problem = type_problem(value, kind_of)
        if problem:
            fail(f"{path}.{key}", problem)
        given[key] = value
    for key in ("step", "angle", "center"):
        if key in given and not np.isfinite(given[key]).all():
            fail(f"{path}.{key}", f"expected finite numbers, got {show(given[key])}")
    if given["count"] < 1:
        fail(f"{path}.count", f"expected a positive integer, got {given['count']!r}")
    for key in ("step", "center"):
        if key in given and not 1 <= len(given[key]) <= 3:
            fail(f"{path}.{key}", f"expected 1 to 3 coordinates, got {show(given[key])}")
    numbered = raw.get("numbered_sets")
    if numbered is not None and not (isinstance(numbered, list) and
                                     all(isinstance(s, str) and s for s in numbered)):
        fail(f"{path}.numbered_sets", f"expected an array of node set names, got "
                                      f"{show(numbered)}")
    vary = _parse_vary(raw.get("vary", {}), int(given["count"]), f"{path}.vary", fail, values,
                       params or {})
    return Pattern(kind, int(given["count"]),
                   tuple(given["step"]) if "step" in given else None,
                   float(given["angle"]) if "angle" in given else None,
                   tuple(given["center"]) if "center" in given else None,
                   given.get("axis", "z"),
                   None if numbered is None else tuple(numbered), MappingProxyType(vary))


def _parse_vary(raw, count: int, path: str, fail, values, params) -> dict:
    if not isinstance(raw, dict):
        fail(path, f"expected a table of shape parameters, each an array of {count} values, "
                   f"got {show(raw)}")
    allowed = [k for k, p in params.items() if p.kind != "section"]
    vary = {}
    for key, items in raw.items():
        where = f"{path}.{key}"
        if key not in allowed:
            fail(where, f"not a parameter of the shape{suggest(key, allowed)}; expected one "
                        f"of {', '.join(allowed)}")
        if not isinstance(items, list) or len(items) != count:
            fail(where, f"expected an array of {count} values (one per copy), got "
                        f"{show(items)}")
        kind_of = params[key].kind
        checked = []
        for item in items:
            item = substitute(item, kind_of, values, where, fail)
            problem = type_problem(item, kind_of)
            if problem:
                fail(where, problem)
            checked.append(item)
        vary[key] = tuple(checked)
    return vary


def _copy_name(part: str, name: str, k: int) -> str:
    if part == name:
        return f"{name}_{k}"
    if part.startswith(name + "_"):
        return f"{name}_{k}_{part[len(name) + 1:]}"
    return f"{part}_{k}"


def pattern_copies(parts: Sequence[Mesh], pattern: Pattern, name: str,
                   copy: int | None = None) -> list[Mesh]:
    """The copies of a placed subarea's `parts` (one mesh, or a composite's parts).

    Parameters
    ----------
    parts : sequence of Mesh
        The subarea's meshes after its transforms and node set changes.
    pattern : Pattern
    name : str
        The subarea's name.
    copy : int, optional
        Make copy `copy` (from 1) of `parts` only (its own meshes, for a
        pattern that varies parameters).

    Returns
    -------
    list of Mesh
        ``pattern.count * len(parts)`` meshes, copy after copy (``len(parts)``
        with `copy`).

    Raises
    ------
    ParameterError
        With ``field`` the pattern's key at fault: ``"step"`` or ``"center"`` of
        the wrong dimension, ``"axis"`` in 2D, ``"numbered_sets"`` naming a set
        no part has, or a numbered name the subarea already uses;
        :class:`~stitchmesh.errors.ResourceError` (``field="count"``) for more
        copies than the memory holds.
    """
    dim = parts[0].dim
    check_mesh_size(pattern.count * sum(p.m for p in parts), parts[0].nodes_per_cell,
                    f"a pattern of {pattern.count} copies", field="count")
    if copy is not None and not 1 <= copy <= pattern.count:
        raise ParameterError(field="copy", value=copy, expected=f"1 to {pattern.count}")
    names = set().union(*(p.node_sets for p in parts))
    numbered = sorted(names) if pattern.numbered_sets is None else pattern.numbered_sets
    for set_name in numbered:
        if set_name not in names:
            raise ParameterError(f"no node set {set_name!r} in subarea {name!r} (it has: "
                                 f"{', '.join(sorted(names)) or 'none'})",
                                 field="numbered_sets", value=set_name)
    if pattern.kind == "linear" and len(pattern.step) != dim:
        raise ParameterError(f"expected {dim} coordinates for a {dim}D subarea, got "
                             f"{list(pattern.step)}", field="step", value=list(pattern.step))
    if pattern.center is not None and len(pattern.center) != dim:
        raise ParameterError(f"expected {dim} coordinates for a {dim}D subarea, got "
                             f"{list(pattern.center)}", field="center",
                             value=list(pattern.center))
    if pattern.kind == "polar" and dim == 2 and pattern.axis not in ("z", "Z"):
        raise ParameterError(f"a 2D subarea turns in its plane; omit axis or give 'z', got "
                             f"{pattern.axis!r}", field="axis", value=pattern.axis)
    copies = []
    for k in range(1, pattern.count + 1) if copy is None else (copy,):
        for part in parts:
            if pattern.kind == "linear":
                moved = part.translated(np.asarray(pattern.step, dtype=float) * (k - 1))
            else:
                moved = part.rotated(pattern.angle * (k - 1), axis=pattern.axis,
                                     center=pattern.center)
            copies.append(_numbered(moved, name, k, numbered))
    return copies


def _numbered(part: Mesh, name: str, k: int, numbered: Sequence[str]) -> Mesh:
    nodes, facets = dict(part.node_sets), dict(part.facet_sets)
    for set_name in numbered:
        if set_name not in part.node_sets:
            continue
        new = f"{set_name}_{k}"
        if new in part.node_sets:
            raise ParameterError(f"copy {k} of subarea {name!r} has a node set {new!r} "
                                 f"already; rename {set_name!r} or {new!r}",
                                 field="numbered_sets", value=set_name)
        nodes[new] = part.node_sets[set_name]
        if set_name in part.facet_sets:
            facets[new] = part.facet_sets[set_name]
    label = _copy_name(part.name, name, k)
    everything = np.arange(part.m)
    cells = {s: v for s, v in part.cell_sets.items() if s != part.name}
    cells.update({label: everything, f"{name}_{k}": everything, name: everything})
    return part.with_name(label).with_sets(nodes, cells, facets, replace=True)


def pattern_schema(number: dict, integer: dict, vector: dict, axis: dict) -> dict:
    """The JSON Schema of a ``pattern`` table, from the schemas of its kinds of value."""
    common = {"count": integer, "numbered_sets": {"type": "array", "items": {
        "type": "string", "minLength": 1}, "description": PATTERN_KEYS["numbered_sets"][1]},
        "vary": {"type": "object", "additionalProperties": {"type": "array"},
                 "description": PATTERN_KEYS["vary"][1]}}
    described = {key: {**schema, "description": PATTERN_KEYS[key][1]}
                 for key, schema in (("step", vector), ("angle", number), ("center", vector),
                                     ("axis", axis))}
    return {"oneOf": [
        {"type": "object", "title": "linear pattern", "additionalProperties": False,
         "required": list(_REQUIRED["linear"]),
         "properties": {"kind": {"const": "linear"}, **common, "step": described["step"]}},
        {"type": "object", "title": "polar pattern", "additionalProperties": False,
         "required": list(_REQUIRED["polar"]),
         "properties": {"kind": {"const": "polar"}, **common,
                        **{k: described[k] for k in ("angle", "center", "axis")}}},
    ], "description": "copies of the subarea, stitched in order (docs/model.md, Patterns)"}
