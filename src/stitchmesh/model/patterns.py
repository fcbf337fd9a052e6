"""Patterns: a subarea repeated along a line, about an axis or on a lattice, each copy stitched.

A ``pattern`` table on a ``[[subarea]]`` makes copies of the placed subarea
(its shape, transforms and node sets):

- **linear**: ``count`` copies, copy k (from 1) moved by ``(k - 1) * step``;
- **polar**: ``count`` copies, copy k turned by ``(k - 1) * angle`` degrees
  about ``center`` (and ``axis`` in 3D);
- **grid**: ``count = [nx, ny]`` (or ``[nx, ny, nz]``) copies on a lattice,
  copy (i, j) (from 1) moved by ``(i - 1) * step[0] + (j - 1) * step[1]``
  (``step`` one vector per axis of ``count``: ``[[dx, 0], [0, dy]]``);
- **staggered**: a grid whose even rows (j = 2, 4, ...) are shifted by half
  of ``step[0]``: a hexagonal lattice when ``dy = dx * sqrt(3) / 2``.

The copies are stitched one after the other (a lattice row by row, i fastest),
as subareas of their own, so copies that touch conform by the same rule as any
two subareas. Copy k is named ``<name>_k`` (a lattice's ``<name>_i_j``; the
parts of a composite shape ``<name>_k_<part>``); its cells are in the cell
sets ``<name>_k`` and ``<name>``; each node set is kept under its own name
(joined over the copies) and also named ``<set>_k`` (``<set>_i_j``) for the
sets in ``numbered_sets`` (default: every set). ``vary`` gives shape
parameters one value per copy (``vary = { hole_radii = [0.6, 0.9, 0.6] }``;
on a lattice in the order of stitching): copy k is meshed with the k-th.

A copy shares its template's cells, sets and boundary (they are read-only):
only its points are new.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from ..errors import ParameterError
from ..limits import check_mesh_size
from ..mesh import Mesh
from .parameters import substitute
from .spec import Param
from .values import check_keys, show, suggest, type_problem

__all__ = ["LATTICES", "PATTERN_KEYS", "Pattern", "parse_pattern", "pattern_copies",
           "pattern_schema"]

PATTERN_KEYS: Mapping[str, tuple[str, str]] = {
    "kind": ("string", '"linear" (copies along step), "polar" (copies about an axis), '
                       '"grid" (a lattice) or "staggered" (a lattice with every second row '
                       "shifted by half a step)"),
    "count": ("integer", "number of copies, the subarea itself the first; grid and "
                         "staggered: copies along each lattice vector, [nx, ny] or "
                         "[nx, ny, nz]"),
    "step": ("numbers", "linear: the vector from each copy to the next; grid and "
                        "staggered: one vector per axis of count, [[dx, 0], [0, dy]]"),
    "angle": ("number", "polar: degrees from each copy to the next, right-hand rule"),
    "center": ("numbers", "polar: a point of the axis; default the origin"),
    "axis": ("axis", 'polar, 3D: "x", "y", "z" or a vector; default "z"'),
    "numbered_sets": ("strings", "node sets also named <set>_k (a lattice: <set>_i_j) in "
                                 "copy k; default every set"),
    "vary": ("table", "shape parameters that differ between the copies: one value per copy"),
}
"""The keys of a ``pattern`` table: (kind of value, meaning)."""

LATTICES = ("grid", "staggered")
"""The pattern kinds whose copies lie on a lattice (``count`` and ``step`` per axis)."""

_REQUIRED = {"linear": ("kind", "count", "step"), "polar": ("kind", "count", "angle"),
             "grid": ("kind", "count", "step"), "staggered": ("kind", "count", "step")}
_LATTICE_KINDS = {"count": "integers", "step": "points"}


@dataclass(frozen=True)
class Pattern:
    """A checked ``pattern`` table.

    Attributes
    ----------
    kind : str
        ``"linear"``, ``"polar"``, ``"grid"`` or ``"staggered"``.
    count : int
        Number of copies, at least 1 (a lattice: the product of `counts`).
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
    counts : tuple of int or None
        A lattice's copies along each of its vectors, ``(nx, ny[, nz])``.
    steps : tuple of tuple of float or None
        A lattice's vectors, one per axis of `counts`.
    """

    kind: str
    count: int
    step: tuple[float, ...] | None = None
    angle: float | None = None
    center: tuple[float, ...] | None = None
    axis: object = "z"
    numbered_sets: tuple[str, ...] | None = None
    vary: Mapping[str, tuple] = field(default_factory=dict)
    counts: tuple[int, ...] | None = None
    steps: tuple[tuple[float, ...], ...] | None = None

    def indices(self) -> np.ndarray:
        """(count, axes) int array: the lattice index of each copy (from 0) in the order of
        stitching, the first axis fastest; ``(count, 1)`` for a linear or polar pattern."""
        counts = self.counts if self.counts is not None else (self.count,)
        grids = np.meshgrid(*[np.arange(c) for c in counts[::-1]], indexing="ij")
        return np.stack([g.ravel() for g in grids[::-1]], axis=1)

    def labels(self) -> list[str]:
        """The suffix of each copy's names: ``"k"``, or ``"i_j"`` on a lattice (from 1)."""
        if self.counts is None:
            return [str(k) for k in range(1, self.count + 1)]
        return ["_".join(str(i + 1) for i in row) for row in self.indices().tolist()]

    def offsets(self) -> np.ndarray:
        """(count, dim) float array: the translation of each copy (linear and lattices)."""
        if self.counts is None:
            return np.arange(self.count)[:, None] * np.asarray(self.step, dtype=float)
        index = self.indices().astype(float)
        vectors = np.asarray(self.steps, dtype=float)
        if self.kind == "staggered" and index.shape[1] > 1:
            index[:, 0] += 0.5 * (index[:, 1] % 2)
        return index @ vectors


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
             f"expected kind = \"linear\", \"polar\", \"grid\" or \"staggered\", got "
             f"{show(kind)}{suggest(kind, _REQUIRED) if isinstance(kind, str) else ''}")
    lattice = kind in LATTICES
    allowed = (*_REQUIRED[kind], *(("center", "axis") if kind == "polar" else ()),
               "numbered_sets", "vary")
    check_keys(raw, allowed, path, fail, f" for a {kind} pattern")
    for key in _REQUIRED[kind]:
        if key not in raw:
            fail(path, f"missing key {key!r}, required by a {kind} pattern "
                       f"({PATTERN_KEYS[key][1]})")
    given = {}
    for key, value in raw.items():
        if key in ("kind", "numbered_sets", "vary"):
            continue
        kind_of = _LATTICE_KINDS.get(key, PATTERN_KEYS[key][0]) if lattice else \
            PATTERN_KEYS[key][0]
        value = substitute(value, kind_of, values, f"{path}.{key}", fail)
        problem = type_problem(value, kind_of)
        if problem:
            fail(f"{path}.{key}", problem)
        given[key] = value
    for key in ("step", "angle", "center"):
        if key in given and not np.isfinite(np.asarray(given[key], dtype=float)).all():
            fail(f"{path}.{key}", f"expected finite numbers, got {show(given[key])}")
    counts = steps = None
    if lattice:
        counts, steps, count = _lattice(given, kind, path, fail)
    else:
        count = given["count"]
        if count < 1:
            fail(f"{path}.count", f"expected a positive integer, got {count!r}")
    for key in ("center",) + (() if lattice else ("step",)):
        if key in given and not 1 <= len(given[key]) <= 3:
            fail(f"{path}.{key}", f"expected 1 to 3 coordinates, got {show(given[key])}")
    numbered = raw.get("numbered_sets")
    if numbered is not None and not (isinstance(numbered, list) and
                                     all(isinstance(s, str) and s for s in numbered)):
        fail(f"{path}.numbered_sets", f"expected an array of node set names, got "
                                      f"{show(numbered)}")
    vary = _parse_vary(raw.get("vary", {}), int(count), f"{path}.vary", fail, values,
                       params or {})
    return Pattern(kind, int(count),
                   tuple(given["step"]) if "step" in given and not lattice else None,
                   float(given["angle"]) if "angle" in given else None,
                   tuple(given["center"]) if "center" in given else None,
                   given.get("axis", "z"),
                   None if numbered is None else tuple(numbered), MappingProxyType(vary),
                   counts, steps)


def _lattice(given, kind: str, path: str, fail):
    """A lattice's counts, vectors and number of copies, checked."""
    counts, steps = given["count"], given["step"]
    if not 2 <= len(counts) <= 3 or any(c < 1 for c in counts):
        fail(f"{path}.count", f"expected [nx, ny] or [nx, ny, nz], positive integers (copies "
                              f"along each lattice vector of a {kind} pattern), got "
                              f"{show(counts)}")
    if len(steps) != len(counts):
        fail(f"{path}.step", f"expected {len(counts)} vectors, one per axis of count = "
                             f"{show(counts)}, such as {_example(len(counts))}, got "
                             f"{show(steps)}")
    if any(len(v) != len(steps[0]) or not 2 <= len(v) <= 3 for v in steps):
        fail(f"{path}.step", f"expected vectors of 2 or 3 coordinates each, got {show(steps)}")
    vectors = np.asarray(steps, dtype=float)
    if len(counts) > vectors.shape[1] or np.linalg.matrix_rank(vectors) < len(counts):
        fail(f"{path}.step", f"expected independent vectors (copies would lie on each other), "
                             f"got {show(steps)}")
    return (tuple(int(c) for c in counts), tuple(tuple(float(x) for x in v) for v in steps),
            math.prod(int(c) for c in counts))


def _example(axes: int) -> str:
    return "[[1.0, 0.0], [0.0, 1.0]]" if axes == 2 else \
        "[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]"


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


def _copy_name(part: str, name: str, label: str) -> str:
    if part == name:
        return f"{name}_{label}"
    if part.startswith(name + "_"):
        return f"{name}_{label}_{part[len(name) + 1:]}"
    return f"{part}_{label}"


def _check_dimension(pattern: Pattern, dim: int) -> None:
    if pattern.kind == "linear" and len(pattern.step) != dim:
        raise ParameterError(f"expected {dim} coordinates for a {dim}D subarea, got "
                             f"{list(pattern.step)}", field="step", value=list(pattern.step))
    if pattern.steps is not None and len(pattern.steps[0]) != dim:
        steps = [list(v) for v in pattern.steps]
        raise ParameterError(f"expected vectors of {dim} coordinates for a {dim}D subarea, "
                             f"got {steps}", field="step", value=steps)
    if pattern.counts is not None and len(pattern.counts) > dim:
        raise ParameterError(f"expected at most {dim} counts for a {dim}D subarea, got "
                             f"{list(pattern.counts)}", field="count",
                             value=list(pattern.counts))
    if pattern.center is not None and len(pattern.center) != dim:
        raise ParameterError(f"expected {dim} coordinates for a {dim}D subarea, got "
                             f"{list(pattern.center)}", field="center",
                             value=list(pattern.center))
    if pattern.kind == "polar" and dim == 2 and pattern.axis not in ("z", "Z"):
        raise ParameterError(f"a 2D subarea turns in its plane; omit axis or give 'z', got "
                             f"{pattern.axis!r}", field="axis", value=pattern.axis)


def pattern_copies(parts: Sequence[Mesh], pattern: Pattern, name: str,
                   copies: Sequence[int] | None = None) -> list[Mesh]:
    """The copies of a placed subarea's `parts` (one mesh, or a composite's parts).

    Parameters
    ----------
    parts : sequence of Mesh
        The subarea's meshes after its transforms and node set changes.
    pattern : Pattern
    name : str
        The subarea's name.
    copies : sequence of int, optional
        Make only these copies (numbered from 1 in the order of stitching) of
        `parts`: those a pattern that varies parameters makes with these meshes.

    Returns
    -------
    list of Mesh
        ``pattern.count * len(parts)`` meshes, copy after copy (``len(copies) *
        len(parts)`` with `copies`).

    Raises
    ------
    ParameterError
        With ``field`` the pattern's key at fault: ``"step"``, ``"count"`` or
        ``"center"`` of the wrong dimension, ``"axis"`` in 2D,
        ``"numbered_sets"`` naming a set no part has, or a numbered name the
        subarea already uses; :class:`~stitchmesh.errors.ResourceError`
        (``field="count"``) for more copies than the memory holds.
    """
    dim = parts[0].dim
    check_mesh_size(pattern.count * sum(p.m for p in parts), parts[0].nodes_per_cell,
                    f"a pattern of {pattern.count} copies", field="count")
    for copy in copies or ():
        if not 1 <= copy <= pattern.count:
            raise ParameterError(field="copy", value=copy, expected=f"1 to {pattern.count}")
    names = set().union(*(p.node_sets for p in parts))
    numbered = sorted(names) if pattern.numbered_sets is None else pattern.numbered_sets
    for set_name in numbered:
        if set_name not in names:
            raise ParameterError(f"no node set {set_name!r} in subarea {name!r} (it has: "
                                 f"{', '.join(sorted(names)) or 'none'})",
                                 field="numbered_sets", value=set_name)
    _check_dimension(pattern, dim)
    labels = pattern.labels()
    chosen = range(pattern.count) if copies is None else [copy - 1 for copy in copies]
    offsets = pattern.offsets() if pattern.kind != "polar" else None
    templates = [_Template(part, name, numbered) for part in parts]
    if offsets is None:
        moved = [[template.bare.rotated(pattern.angle * k, axis=pattern.axis,
                                        center=pattern.center).points for k in chosen]
                 for template in templates]
    else:
        moved = [template.part.translated_points(offsets[list(chosen)])
                 for template in templates]
    return [template.copy(points[i], labels[k]) for i, k in enumerate(chosen)
            for template, points in zip(templates, moved, strict=True)]


class _Template:
    """A part's sets, computed once for all its copies: each copy adds its numbered names
    for the same (read-only) arrays."""

    def __init__(self, part: Mesh, name: str, numbered: Sequence[str]):
        self.part, self.name = part, name
        self.numbered = [s for s in numbered if s in part.node_sets]
        self.nodes = dict(part.node_sets)
        self.facets = dict(part.facet_sets)
        self.cells = {s: v for s, v in part.cell_sets.items() if s != part.name}
        self.everything = np.arange(part.m, dtype=np.intp)
        self.everything.setflags(write=False)  # stored as it is by every copy
        part.boundary  # noqa: B018 -- computed once, shared by every copy
        # moved without its sets (the copy gets them once, with its numbered names)
        self.bare = part.with_sets({}, {}, {}, replace=True)

    def copy(self, points: np.ndarray, label: str) -> Mesh:
        part, name = self.part, self.name
        nodes, facets = dict(self.nodes), dict(self.facets)
        for set_name in self.numbered:
            new = f"{set_name}_{label}"
            if new in part.node_sets:
                raise ParameterError(f"copy {label} of subarea {name!r} has a node set "
                                     f"{new!r} already; rename {set_name!r} or {new!r}",
                                     field="numbered_sets", value=set_name)
            nodes[new] = part.node_sets[set_name]
            if set_name in part.facet_sets:
                facets[new] = part.facet_sets[set_name]
        title = _copy_name(part.name, name, label)
        cells = dict(self.cells)
        cells.update({title: self.everything, f"{name}_{label}": self.everything,
                      name: self.everything})
        return Mesh.from_trusted(points, part.cells, part.cell_type, nodes, cells, title,
                                 part.boundary, facets, frozen_sets=True)


def pattern_schema(number: dict, integer: dict, vector: dict, axis: dict) -> dict:
    """The JSON Schema of a ``pattern`` table, from the schemas of its kinds of value."""
    common = {"numbered_sets": {"type": "array", "items": {
        "type": "string", "minLength": 1}, "description": PATTERN_KEYS["numbered_sets"][1]},
        "vary": {"type": "object", "additionalProperties": {"type": "array"},
                 "description": PATTERN_KEYS["vary"][1]}}
    described = {key: {**schema, "description": PATTERN_KEYS[key][1]}
                 for key, schema in (("step", vector), ("angle", number), ("center", vector),
                                     ("axis", axis), ("count", integer))}
    lattice = {
        "count": {"type": "array", "items": integer, "minItems": 2, "maxItems": 3,
                  "description": PATTERN_KEYS["count"][1]},
        "step": {"type": "array", "items": vector, "minItems": 2, "maxItems": 3,
                 "description": PATTERN_KEYS["step"][1]},
    }
    return {"oneOf": [
        {"type": "object", "title": "linear pattern", "additionalProperties": False,
         "required": list(_REQUIRED["linear"]),
         "properties": {"kind": {"const": "linear"}, "count": integer, **common,
                        "step": described["step"]}},
        {"type": "object", "title": "polar pattern", "additionalProperties": False,
         "required": list(_REQUIRED["polar"]),
         "properties": {"kind": {"const": "polar"}, "count": integer, **common,
                        **{k: described[k] for k in ("angle", "center", "axis")}}},
        *({"type": "object", "title": f"{kind} pattern", "additionalProperties": False,
           "required": list(_REQUIRED[kind]),
           "properties": {"kind": {"const": kind}, **lattice, **common}}
          for kind in LATTICES),
    ], "description": "copies of the subarea, stitched in order (docs/model.md, Patterns)"}
