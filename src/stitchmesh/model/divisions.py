"""Matched divisions: element counts chosen from a target element size, conforming everywhere.

A model may give ``element_size`` (in ``[model]``, or in a subarea table for
that subarea and its section) instead of ``divisions``. :func:`match_divisions`
then chooses every left-out count so that all shared sides conform, as
interval matching does:

1. Each subarea is meshed once at trial divisions (the given counts, the
   others :data:`TRIAL`), placed by its transforms. Its shape's
   :class:`Layout` (:data:`LAYOUTS`) says which divisions run along which of
   its named sides; a side is the common nodes of one or more node sets (a
   2D side is a node set, a 3D edge the nodes two faces share), in one or
   more pieces, each a chain of nodes.
2. Two chains of different subareas are **glued** when their end points
   coincide within the stitching tolerance and their half-length points within
   ``SIDE_MATCH_RELATIVE`` of their length (:mod:`stitchmesh.tolerances`).
   Glued chains must get the same count: two sides of one division each
   unite their classes (union-find over the (subarea, division) pairs); a side
   whose count is a sum (the arc of a :func:`~stitchmesh.shapes.quarter_ellipse`,
   ``nx + ny``) gives a linear equation between classes, solved by
   elimination.
   A straight, uniformly divided side that runs along part of another
   puts its nodes on the other's: where it ends at a fraction ``p/q`` of the
   other's length, the other's count is ``q k`` (``k`` a new integer) and the
   shared stretch has the same number of elements on both.
3. One count per class: the integers ``n >= 1`` that minimise the sum, over
   every chain of every sized subarea, of the squared relative deviation
   ``(n_chain / t - 1)^2`` from its target ``t = length / element_size``.
   Sides whose nodes follow others (a notch: the projections of the outer
   side's nodes) are matched but set no target. When every side has one
   division and meets its partners end to end the classes are independent and
   this is exact (the continuous optimum of each class, rounded down or up);
   with sums or shared stretches the rounding is refined by a local search.

Given counts stay as given; two of them that must be equal and are not, an
equation that no counts ``>= 1`` meet, or a side ending at no simple fraction
of another is a :class:`~stitchmesh.errors.DivisionConflictError` naming the
two sides and their subareas.

New shapes join by adding an entry to :data:`LAYOUTS` (:func:`layout` spells
one in a line).
"""

from __future__ import annotations

import dataclasses
import inspect
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction
from types import MappingProxyType

import numpy as np
from scipy.spatial import cKDTree

from ..cells import cell_type_info
from ..errors import DivisionConflictError
from ..mesh import Mesh
from ..tolerances import SIDE_MATCH_RELATIVE, STITCH_EPS_RELATIVE
from .parse import Model, Subarea
from .spec import SHAPES

__all__ = ["LAYOUTS", "TRIAL", "ChosenDivision", "Layout", "Side", "divisions_table",
           "extruded", "layout", "match_divisions", "needs_matching", "subarea_layout"]

TRIAL = 8
"""Trial count of every left-out division, for finding the sides."""


@dataclass(frozen=True)
class Side:
    """A named side of a shape and the divisions along it.

    Attributes
    ----------
    sets : tuple of str
        Node sets whose common nodes are the side (a 2D side: one set; a 3D
        edge: two faces); it may fall into several pieces (chains).
    counts : tuple of int
        Indices of :attr:`Layout.names` whose sum is the number of elements
        along each piece (an index may repeat).
    target : bool
        Whether its length asks for a count; False for a side whose nodes
        follow other sides (a notch, whose nodes are the projections of the
        outer side's): it is matched, but its element size is not aimed at.
    """

    sets: tuple[str, ...]
    counts: tuple[int, ...]
    target: bool = True

    @property
    def label(self) -> str:
        """The side as messages name it: ``"bottom"``, ``"xmin&ymin"``."""
        return "&".join(self.sets) or "the whole line"


@dataclass(frozen=True)
class Layout:
    """Which divisions of a shape run along which side.

    Attributes
    ----------
    names : tuple of str
        One name per division, e.g. ``("nx", "ny", "nr")``.
    sides : tuple of Side
    slots : tuple of (str, int or None)
        Where each division is in the subarea table: the parameter
        (``"divisions"``, or ``"section.divisions"`` for an extrusion's
        section) and the index in it (``None`` for an integer parameter).
    factors : tuple of int
        The table's count is this times the division (a composite shape's
        parts have half its counts: the division is the half); default 1.
    lengths : callable, optional
        ``lengths(params)`` gives ``{index: length}`` for divisions that run
        along no named side (the radial count inside a composite shape): their
        target is that length over the element size.
    """

    names: tuple[str, ...]
    sides: tuple[Side, ...]
    slots: tuple[tuple[str, int | None], ...]
    factors: tuple[int, ...] = ()
    lengths: Callable[[Mapping], Mapping[int, float]] | None = None

    def factor(self, index: int) -> int:
        """What division `index` is multiplied by in the table (2 for a composite
        shape's halves)."""
        return self.factors[index] if self.factors else 1


def layout(names: str, sides: Mapping[str, str], scalar: bool = False,
           follow: Sequence[str] = (), factors: Sequence[int] = (),
           lengths: Callable[[Mapping], Mapping[int, float]] | None = None) -> Layout:
    """A :class:`Layout` from words.

    Parameters
    ----------
    names : str
        The divisions in the order of the ``divisions`` parameter,
        space-separated: ``"nx ny nr"``.
    sides : mapping of str to str
        Side (its node sets, space-separated: ``"xmin ymin"``; ``""`` for
        every node of a line) to the divisions along it (``"nx"``,
        ``"nx + 2 ny"``).
    scalar : bool
        True for a shape whose ``divisions`` is one integer.
    follow : sequence of str
        Keys of `sides` that only follow others (:attr:`Side.target` False).
    factors, lengths
        As :attr:`Layout.factors` and :attr:`Layout.lengths`.
    """
    following = set(follow)
    order = tuple(names.split())
    parsed = []
    for sets, text in sides.items():
        counts: list[int] = []
        for term in text.split("+"):
            words = term.split()
            factor, name = (int(words[0]), words[1]) if len(words) == 2 else (1, words[0])
            counts += [order.index(name)] * factor
        parsed.append(Side(tuple(sets.split()), tuple(counts), sets not in following))
    slots = (("divisions", None),) if scalar else tuple(("divisions", i)
                                                         for i in range(len(order)))
    return Layout(order, tuple(parsed), slots, tuple(factors), lengths)


def _notched(params: Mapping) -> Layout:
    size = params.get("size")
    width = size[0] if isinstance(size, list) else size
    where = params.get("notch_x")
    if where is not None and where == 0:
        return layout("nx ny nr", {"left": "nr", "bottom": "nx", "right": "ny", "top": "nr",
                                   "notch": "nx + ny"}, follow=("notch",))
    if where is not None and where == width:
        return layout("nx ny nr", {"left": "ny", "bottom": "nx", "right": "nr", "top": "nr",
                                   "notch": "nx + ny"}, follow=("notch",))
    return layout("nx ny nr", {"left": "ny", "bottom": "nx", "right": "ny", "top": "nr",
                               "notch": "nx + 2 ny"}, follow=("notch",))


def extruded(section: Layout, names: Sequence[str] | None = None,
             rename: Mapping[str, str] | None = None, z_slot: tuple[str, int | None] =
             ("divisions", None), section_slots: Sequence | None = None,
             levels: tuple[str, str] = ("zmin", "zmax")) -> Layout:
    """The layout of `section` swept along z: each side at ``zmin`` and ``zmax``,
    and ``nz`` along the lines where two sides meet.

    Parameters
    ----------
    section : Layout
        The 2D section's layout.
    names : sequence of str, optional
        All division names, ``section.names + ("nz",)`` by default.
    rename : mapping of str to str, optional
        New names of the section's node sets in the solid.
    z_slot : (str, int or None)
        Where ``nz`` is in the table.
    section_slots : sequence, optional
        Where the section's divisions are; default ``section.divisions``.
    levels : (str, str)
        The node sets of the first and the last layer (a revolution's
        ``start`` and ``end``).
    """
    rename = rename or {}
    names = tuple(names) if names is not None else (*section.names, "nz")
    index = {name: names.index(name) for name in section.names}
    z = names.index("nz")
    sets = [tuple(rename.get(s, s) for s in side.sets) for side in section.sides]
    counts = [tuple(index[section.names[c]] for c in side.counts) for side in section.sides]
    sides = [Side((*s, level), c, side.target)
             for s, c, side in zip(sets, counts, section.sides, strict=True)
             for level in levels]
    sides += [Side((*a, *b), (z,)) for i, a in enumerate(sets) for b in sets[i + 1:]]
    slots = [None] * len(names)
    given = section_slots or [(f"section.{p}", k) for p, k in section.slots]
    for name, slot in zip(section.names, given, strict=True):
        slots[index[name]] = slot
    slots[z] = z_slot
    return Layout(names, tuple(sides), tuple(slots))


def _box_faces() -> dict[str, str]:
    sides = {}
    for axis, (u, v) in zip("xyz", ("yz", "zx", "xy"), strict=True):
        for a in ("min", "max"):
            for b in ("min", "max"):
                sides[f"{u}{a} {v}{b}"] = f"n{axis}"
    return sides


def _spherical_notch() -> Layout:
    far, flat = ("xmax", "ymax", "zmax"), ("xmin", "ymin", "zmin")
    sides = {}
    for i, a in enumerate(far):
        for b in far[i + 1:]:
            sides[f"{a} {b}"] = "n"
        for b in flat:
            if b[0] != a[0]:
                sides[f"{a} {b}"] = "n"
    for i, a in enumerate(flat):
        for b in flat[i + 1:]:
            sides[f"{a} {b}"] = "nr"
        sides[f"{a} notch"] = "2 n"
    return layout("n nr", sides, follow=[f"{a} notch" for a in flat])


def _recess(params: Mapping) -> Layout:
    section = _notched(params)
    return extruded(section, names=("nx", "ny", "nz", "nr"),
                    rename={"left": "xmin", "right": "xmax", "bottom": "ymin", "top": "ymax",
                            "notch": "recess"}, z_slot=("divisions", 2),
                    section_slots=[("divisions", 0), ("divisions", 1), ("divisions", 3)])


def _numbers(value, count: int) -> list[float]:
    """A number or an array of numbers as `count` floats."""
    if isinstance(value, list | tuple):
        return [float(v) for v in value] * (count if len(value) == 1 else 1)
    return [float(value)] * count


def _radial(radius_key: str, dim: int, index: int):
    """The mean distance from a composite shape's hole to its sides (the radial lines run
    between them), for its radial count."""
    def lengths(params: Mapping) -> dict[int, float]:
        half = [0.5 * v for v in _numbers(params.get("size", 1.0), dim)][:2]
        radii = _numbers(params.get(radius_key, 0.0), 2)
        return {index: float(np.mean([h - r for h, r in zip(half, radii, strict=True)]))}
    return lengths


def _composite_box(names: str, extra: Mapping[str, str], follow: Sequence[str],
                   factors: Sequence[int], lengths) -> Layout:
    sides = dict(_box_faces())
    if names.split()[0] == "n":  # one count along every edge of the box
        sides = {key: "n" for key in sides}
    return layout(names, {**sides, **extra}, follow=follow, factors=factors, lengths=lengths)


def _polyline(params: Mapping) -> Layout:
    """One division per segment of a polyline, its target the segment's length (bars
    share only their end nodes: nothing to match)."""
    points = np.asarray(params["points"], dtype=float)
    lengths = np.linalg.norm(np.diff(points, axis=0), axis=1)
    names = tuple(f"n{k}" for k in range(1, len(lengths) + 1))
    return Layout(names, (), tuple(("divisions", k) for k in range(len(names))),
                  lengths=lambda _params: dict(enumerate(lengths.tolist())))


LayoutEntry = Layout | Callable[..., Layout]

LAYOUTS: Mapping[str, LayoutEntry] = MappingProxyType({
    "quadrilateral": layout("nx ny", {"bottom": "nx", "top": "nx", "left": "ny",
                                      "right": "ny"}),
    "notched_rectangle": _notched,
    "quarter_annulus": layout("nc nr", {"inner": "nc", "outer": "nc", "start": "nr",
                                        "end": "nr"}),
    "quarter_ellipse": layout("nx ny nr", {"xaxis": "nx + nr", "yaxis": "ny + nr",
                                           "arc": "nx + ny"}),
    "box": layout("nx ny nz", _box_faces()),
    "box_with_spherical_notch": _spherical_notch(),
    "box_with_cylindrical_recess": _recess,
    "extrude": lambda _params, section: extruded(section),
    "line": layout("n", {"": "n"}, scalar=True),
    "polyline": _polyline,
    "hexahedron": layout("nx ny nz", _box_faces()),
    "revolve": lambda _params, section: extruded(section, levels=("start", "end")),
    # composite shapes: each part (a quarter or an eighth) has half the counts
    "rectangle_with_hole": layout(
        "nx ny nr", {"bottom": "nx", "top": "nx", "left": "ny", "right": "ny",
                     "hole": "nx + ny"}, follow=("hole",), factors=(2, 2, 1),
        lengths=_radial("hole_radii", 2, 2)),
    "box_with_cylindrical_hole": _composite_box(
        "nx ny nz nr", {"hole zmin": "nx + ny", "hole zmax": "nx + ny"},
        ("hole zmin", "hole zmax"), (2, 2, 1, 1), _radial("hole_radius", 3, 3)),
    "box_with_spherical_cavity": _composite_box("n nr", {}, (), (2, 1),
                                                _radial("cavity_radius", 3, 1)),
})
"""Each shape's :class:`Layout`, or a function of the subarea's parameters
(and, for a shape with a ``section``, of the section's layout) returning it."""


def subarea_layout(subarea: Subarea) -> Layout | None:
    """The layout of `subarea` (with its section's), or None if its shape has none."""
    entry = LAYOUTS.get(subarea.shape)
    if entry is None or isinstance(entry, Layout):
        return entry
    if subarea.section is not None:
        section = subarea_layout(subarea.section)
        return None if section is None else entry(subarea.params, section)
    return entry(subarea.params)


# -- what the model asks for ----------------------------------------------------------------
def _sizes(model: Model, subarea: Subarea, inherited: float | None):
    own = subarea.element_size if subarea.element_size is not None else inherited
    yield subarea, own
    if subarea.section is not None:
        yield from _sizes(model, subarea.section, own)


def _missing(subarea: Subarea) -> bool:
    return "divisions" not in subarea.params


def needs_matching(model: Model) -> bool:
    """Whether a subarea of `model` (or its section) leaves its divisions to an element size."""
    return any(_missing(table) and size is not None
               for subarea in model.subareas
               for table, size in _sizes(model, subarea, model.element_size))


@dataclass(frozen=True)
class ChosenDivision:
    """One division chosen from an element size.

    Attributes
    ----------
    subarea : str
        The subarea's name.
    field : str
        The field it fills, e.g. ``"subarea[3].divisions[2]"`` (from 1).
    division : str
        Its name in the shape's layout (``"nx"``, ``"nr"``, ``"nz"``).
    target : float
        The count the subarea alone would choose: its sides' lengths over the
        element size (a least-squares mean when sides differ).
    count : int
        The count chosen (times the refinement factor, when refined).
    element_size : float
        The resulting mean element size along it: ``size * target / count``.
    """

    subarea: str
    field: str
    division: str
    target: float
    count: int
    element_size: float

    def to_dict(self) -> dict:
        """The fields as a dict (the JSON report)."""
        return dataclasses.asdict(self)

    def refined(self, factor: int) -> ChosenDivision:
        """The same division refined `factor` times."""
        return dataclasses.replace(self, target=self.target * factor, count=self.count * factor,
                                   element_size=self.element_size / factor)


def divisions_table(rows: Sequence[ChosenDivision]) -> str:
    """The chosen divisions as a text table, one row per division."""
    header = ("subarea", "field", "division", "target", "chosen", "element size")
    body = [(r.subarea, r.field, r.division, f"{r.target:.3g}", str(r.count),
             f"{r.element_size:.4g}") for r in rows]
    widths = [max(len(h), *(len(b[i]) for b in body)) for i, h in enumerate(header)]
    lines = ["  ".join(h.ljust(w) if i < 3 else h.rjust(w)
                       for i, (h, w) in enumerate(zip(header, widths, strict=True)))]
    lines.append("  ".join("-" * w for w in widths))
    lines += ["  ".join(c.ljust(w) if i < 3 else c.rjust(w)
                        for i, (c, w) in enumerate(zip(b, widths, strict=True))) for b in body]
    return "\n".join(lines)


# -- the variables: one per (subarea, division) ----------------------------------------------
@dataclass
class _Variable:
    subarea: int           # index in model.subareas
    slot: tuple[str, int | None]
    name: str
    fixed: int | None      # the given count, or None
    size: float | None     # the element size it is chosen from
    factor: int = 1        # the table's count is factor * the variable


def _slot_table(subarea: Subarea, param: str) -> Subarea:
    return subarea.section if param.startswith("section.") else subarea


def _slot_value(subarea: Subarea, slot) -> int | None:
    param, index = slot
    table = _slot_table(subarea, param)
    key = param.removeprefix("section.")
    value = table.params.get(key)
    if value is None:
        return None
    if index is None:
        return int(value)
    if isinstance(value, list | tuple):
        return int(value[index]) if index < len(value) else None
    return int(value)


def _default(subarea: Subarea, slot) -> int | None:
    """The shape function's default of a division left out without an element size."""
    param, index = slot
    table = _slot_table(subarea, param)
    key = param.removeprefix("section.")
    default = inspect.signature(SHAPES[table.shape].function).parameters[key].default
    if default is inspect.Parameter.empty:
        return None
    return int(default if index is None else default[index])


def _field(subarea: Subarea, slot) -> str:
    param, index = slot
    return f"{subarea.path}.{param}" + ("" if index is None else f"[{index + 1}]")


def _check_sizes(model: Model) -> None:
    if model.element_size is not None:
        _check_size(model, "model.element_size", model.element_size)
    for subarea in model.subareas:
        for table, _ in _sizes(model, subarea, None):
            if table.element_size is None:
                continue
            field = f"{table.path}.element_size"
            _check_size(model, field, table.element_size)
            tables = [table] + ([table.section] if table.section is not None else [])
            if not any(_missing(t) for t in tables):
                raise model.error(field, f"nothing to size: subarea {table.name!r} gives its "
                                         "divisions; leave out divisions or element_size")


def _check_size(model: Model, field: str, value) -> None:
    if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
        raise model.error(field, f"expected a positive finite number, got {value!r}")


# -- the sides of the trial meshes ------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class _Chain:
    subarea: int
    side: Side
    piece: int
    counts: tuple[int, ...]   # global variable ids
    ends: np.ndarray          # (2, dim)
    middle: np.ndarray        # (dim,) the point at half the length
    length: float
    points: np.ndarray        # (k, dim) its trial nodes in order
    part: int = 0             # the copy of a pattern


def _trial(model: Model, subarea: Subarea, variables: list[_Variable], ids: list[int]
           ) -> tuple[Mesh, ...]:
    """The subarea's meshes (its pattern's copies) at trial divisions, with the shape's
    own node sets."""
    from .build import subarea_parts

    tables = {subarea.path: dict(subarea.params)}
    if subarea.section is not None:
        tables[subarea.section.path] = dict(subarea.section.params)
    for gid in ids:
        variable = variables[gid]
        if variable.fixed is not None:
            continue
        table = _slot_table(subarea, variable.slot[0])
        params = tables[table.path]
        key, index = variable.slot[0].removeprefix("section."), variable.slot[1]
        if index is None:
            params[key] = TRIAL * variable.factor
        else:
            current = params.get(key)
            values = list(current) if isinstance(current, list | tuple) else []
            values += [TRIAL] * (index + 1 - len(values))
            values[index] = TRIAL * variable.factor
            params[key] = values
    for params in tables.values():
        params.pop("order", None)
        params.pop("serendipity", None)
    section = None
    if subarea.section is not None:
        section = dataclasses.replace(subarea.section,
                                      params=MappingProxyType(tables[subarea.section.path]))
    trial = dataclasses.replace(subarea, params=MappingProxyType(tables[subarea.path]),
                                section=section)
    return subarea_parts(model, trial, node_sets=False)


def _chains(mesh: Mesh, subarea_index: int, subarea: Subarea, lay: Layout, ids: list[int],
            variables: list[_Variable], part: int = 0) -> list[_Chain]:
    edges = mesh.cells[:, cell_type_info(mesh.cell_type).edges].reshape(-1, 2)
    out = []
    for side in lay.sides:
        if any(s not in mesh.node_sets for s in side.sets):
            continue  # not there in this case (the ends of a full revolution)
        member = np.ones(mesh.n, dtype=bool)
        for name in side.sets:
            inside = np.zeros(mesh.n, dtype=bool)
            inside[mesh.node_sets[name]] = True
            member &= inside
        along = edges[member[edges].all(axis=1)]
        along = np.unique(np.sort(along, axis=1), axis=0)
        expected = sum(variables[ids[c]].fixed or TRIAL for c in side.counts)
        for piece, nodes in enumerate(_paths(along), start=1):
            if len(nodes) - 1 != expected:
                raise RuntimeError(
                    f"layout of shape {subarea.shape!r}: side {side.label!r} has "
                    f"{len(nodes) - 1} elements at trial divisions, expected {expected}")
            points = mesh.points[nodes]
            step = np.linalg.norm(np.diff(points, axis=0), axis=1)
            cumulative = np.concatenate([[0.0], np.cumsum(step)])
            half = 0.5 * cumulative[-1]
            k = min(int(np.searchsorted(cumulative, half, side="right")) - 1, len(step) - 1)
            fraction = (half - cumulative[k]) / step[k]
            middle = points[k] + fraction * (points[k + 1] - points[k])
            out.append(_Chain(subarea_index, side, piece,
                              tuple(ids[c] for c in side.counts),
                              points[[0, -1]], middle, float(cumulative[-1]), points,
                              part))
    return out


def _paths(edges: np.ndarray) -> list[np.ndarray]:
    """The node chains of a set of (k, 2) edges that form paths, each in order."""
    if len(edges) == 0:
        return []
    neighbours: dict[int, list[int]] = {}
    for a, b in edges.tolist():
        neighbours.setdefault(a, []).append(b)
        neighbours.setdefault(b, []).append(a)
    if any(len(v) > 2 for v in neighbours.values()):
        raise RuntimeError("a side of the layout is not a chain of nodes")
    seen: set[int] = set()
    paths = []
    for start in sorted(n for n, v in neighbours.items() if len(v) == 1):
        if start in seen:
            continue
        path, previous, node = [start], None, start
        while True:
            seen.add(node)
            following = [m for m in neighbours[node] if m != previous]
            if not following:
                break
            previous, node = node, following[0]
            path.append(node)
        paths.append(np.array(path))
    return paths


def _glued(chains: list[_Chain], eps: float | None) -> list[tuple[int, int]]:
    """Pairs (i, j), i < j, of chains of different subareas that are the same curve."""
    if len(chains) < 2:
        return []
    middles = np.array([c.middle for c in chains])
    lengths = np.array([c.length for c in chains])
    tree = cKDTree(middles)
    radius = SIDE_MATCH_RELATIVE * float(lengths.max())
    pairs = []
    for i, j in sorted(tree.query_pairs(radius)):
        a, b = chains[i], chains[j]
        if (a.subarea, a.part) == (b.subarea, b.part):
            continue
        if np.linalg.norm(a.middle - b.middle) > SIDE_MATCH_RELATIVE * max(a.length, b.length):
            continue
        tolerance = eps if eps is not None else STITCH_EPS_RELATIVE * min(a.length, b.length)
        same = np.abs(a.ends - b.ends).max() < tolerance
        swapped = np.abs(a.ends - b.ends[::-1]).max() < tolerance
        if same or swapped:
            pairs.append((i, j))
    return pairs


# -- the assignment ------------------------------------------------------------------------------
class _Classes:
    """Union-find over the variables, keeping each class's given count and its source."""

    def __init__(self, variables: list[_Variable]):
        self.parent = list(range(len(variables)))
        self.fixed = [(v.fixed, gid) if v.fixed is not None else None
                      for gid, v in enumerate(variables)]

    def find(self, i: int) -> int:
        while self.parent[i] != i:
            self.parent[i] = self.parent[self.parent[i]]
            i = self.parent[i]
        return i

    def union(self, i: int, j: int):
        """Unite the classes of i and j; the two given counts if they differ, else None."""
        a, b = self.find(i), self.find(j)
        if a == b:
            return None
        fa, fb = self.fixed[a], self.fixed[b]
        if fa is not None and fb is not None and fa[0] != fb[0]:
            return fa, fb
        self.parent[b] = a
        self.fixed[a] = fa if fa is not None else fb
        return None


def match_divisions(model: Model) -> tuple[Model, tuple[ChosenDivision, ...]]:
    """The model with every left-out division chosen from its element size.

    Parameters
    ----------
    model : Model

    Returns
    -------
    model : Model
        `model` itself when nothing is to be sized; else a copy whose
        subareas give all their divisions.
    chosen : tuple of ChosenDivision
        One row per chosen division, in the order of the subareas.

    Raises
    ------
    ModelError
        A bad or unused ``element_size``; a subarea without divisions and
        without an element size; a shape without a layout.
    DivisionConflictError
        Glued sides whose counts cannot be equal: given counts that differ,
        or an equation that no counts ``>= 1`` meet.
    """
    _check_sizes(model)
    if not needs_matching(model):
        return model, ()
    variables: list[_Variable] = []
    per_subarea: list[list[int]] = []
    layouts: list[Layout] = []
    for k, subarea in enumerate(model.subareas):
        lay = subarea_layout(subarea)
        sizes = {t.path: size for t, size in _sizes(model, subarea, model.element_size)}
        tables = [subarea] + ([subarea.section] if subarea.section is not None else [])
        if lay is None:
            sized = [t for t in tables if _missing(t) and sizes[t.path] is not None]
            if sized:
                raise model.error(f"{subarea.path}.element_size" if subarea.element_size
                                  is not None else subarea.path,
                                  f"shape {subarea.shape!r} cannot choose its divisions from "
                                  "an element size (it has no division layout); give "
                                  "divisions")
            lay = Layout((), (), ())
        ids = []
        for name, slot in zip(lay.names, lay.slots, strict=True):
            table = _slot_table(subarea, slot[0])
            ids.append(len(variables))
            factor = lay.factor(len(ids) - 1)
            fixed = _slot_value(subarea, slot)
            if fixed is None and sizes[table.path] is None:
                fixed = _default(subarea, slot)
            if fixed is not None:
                fixed //= factor
            variables.append(_Variable(k, slot, name, fixed,
                                       None if fixed is not None else sizes[table.path],
                                       factor))
        per_subarea.append(ids)
        layouts.append(lay)

    chains: list[_Chain] = []
    for k, subarea in enumerate(model.subareas):
        if not layouts[k].names:
            continue
        for part, mesh in enumerate(_trial(model, subarea, variables, per_subarea[k])):
            chains += _chains(mesh, k, subarea, layouts[k], per_subarea[k], variables, part)

    classes = _Classes(variables)
    glued = _glued(chains, model.eps)
    sums = []
    for i, j in glued:
        a, b = chains[i], chains[j]
        if len(a.counts) == 1 and len(b.counts) == 1:
            clash = classes.union(a.counts[0], b.counts[0])
            if clash is not None:
                raise _conflict(model, variables, a, b, clash)
        else:
            sums.append((a, b))
    roots = sorted({classes.find(g) for g in range(len(variables))})
    column = {r: k for k, r in enumerate(roots)}
    cls = np.array([column[classes.find(g)] for g in range(len(variables))], dtype=np.intp)
    equations = [_Equation(_terms(cls, a.counts, b.counts), a, b,
                           f"{_count_text(variables, a)} = {_count_text(variables, b)}")
                 for a, b in sums]
    aux = len(roots)
    for overlap in _overlaps(model, variables, chains, glued):
        new, aux = _overlap_equations(model, variables, cls, overlap, aux)
        equations += new
    fixed = np.zeros(len(roots))
    free = np.ones(len(roots), dtype=bool)
    for r in roots:
        if classes.fixed[r] is not None:
            fixed[column[r]] = classes.fixed[r][0]
            free[column[r]] = False
    chains = chains + _length_terms(model, layouts, per_subarea)
    counts = _solve(model, variables, cls, fixed, free, aux, equations, chains)
    return _filled(model, variables, counts), _report(model, variables, per_subarea, chains,
                                                      counts)


def _length_terms(model: Model, layouts: list[Layout], per_subarea: list[list[int]]
                  ) -> list[_Chain]:
    """Targets of divisions along no named side (:attr:`Layout.lengths`), as chains
    that take part in the objective only."""
    terms = []
    nowhere = np.zeros((2, 1))
    for k, lay in enumerate(layouts):
        if lay.lengths is None:
            continue
        for index, length in lay.lengths(model.subareas[k].params).items():
            side = Side((lay.names[index],), (index,))
            terms.append(_Chain(k, side, 1, (per_subarea[k][index],), nowhere, nowhere[0],
                                float(length), nowhere))
    return terms


@dataclass(frozen=True)
class _Equation:
    """``sum(coefficient * value of column) = 0`` between the counts of two sides."""

    terms: Mapping[int, int]
    a: _Chain
    b: _Chain
    text: str


def _terms(cls: np.ndarray, plus, minus) -> dict[int, int]:
    terms: dict[int, int] = {}
    for gids, sign in ((plus, 1), (minus, -1)):
        for g in gids:
            terms[int(cls[g])] = terms.get(int(cls[g]), 0) + sign
    return {k: v for k, v in terms.items() if v}


def _straight_uniform(chain: _Chain) -> tuple[bool, bool]:
    """Whether the chain's trial nodes lie on its chord, and at equal spacing."""
    points = chain.points
    ends = chain.ends
    chord = ends[1] - ends[0]
    length = float(np.linalg.norm(chord))
    if length == 0.0:
        return False, False
    offset = points - ends[0]
    along = offset @ chord / length
    across = np.linalg.norm(offset - np.outer(along, chord / length), axis=1)
    straight = bool(across.max() <= STITCH_EPS_RELATIVE * length)
    steps = np.diff(along)
    uniform = bool(np.abs(steps - length / len(steps)).max() <= 1e-6 * length)
    return straight, uniform


def _overlaps(model: Model, variables, chains: list[_Chain], glued):
    """Straight sides of different subareas that run along parts of each other.

    Yields ``(a, b, (s_a, e_a), (s_b, e_b))``: the shared stretch as fractions
    of each side's length from its first end.
    """
    shape = [_straight_uniform(c) for c in chains]
    straight = [i for i, (s, _) in enumerate(shape) if s]
    if len(straight) < 2:
        return
    same = {tuple(p) for p in glued}
    starts = np.array([chains[i].ends[0] for i in straight])
    ends = np.array([chains[i].ends[1] for i in straight])
    lengths = np.array([chains[i].length for i in straight])
    units = (ends - starts) / lengths[:, None]
    owner = np.array([(chains[i].subarea, chains[i].part) for i in straight])
    pairs = _collinear(chains, straight, starts, ends, lengths, units, owner, model.eps)
    for p, q, low, high in pairs:
        i, j = straight[p], straight[q]
        if (i, j) in same or (j, i) in same:
            continue
        a, b = chains[i], chains[j]
        if all(variables[g].fixed is not None for g in (*a.counts, *b.counts)):
            continue  # both given: stitching checks them
        for index, chain in ((i, a), (j, b)):
            if not shape[index][1] or len(chain.counts) != 1:
                raise _conflict_error(
                    model, variables[chain.counts[0]], a, b,
                    f"{_side_text(model, a)} runs along part of {_side_text(model, b)}: "
                    f"matched divisions can put their nodes together only on straight, "
                    f"uniformly divided sides of one division, and {_side_text(model, chain)} "
                    "is not one (a grading or a sum of divisions); give their divisions, or "
                    "let the sides meet end to end")
        s_a, e_a = low / lengths[p], high / lengths[p]
        point_s = starts[p] + low * units[p]
        point_e = starts[p] + high * units[p]
        along_b = sorted(float((x - starts[q]) @ units[q]) / lengths[q]
                         for x in (point_s, point_e))
        yield a, b, (float(s_a), float(e_a)), tuple(along_b)


def _collinear(chains, straight, starts, ends, lengths, units, owner, eps):
    """Pairs (p, q, low, high), p < q indexing `straight`, of straight sides of different
    owners on one line sharing a stretch of positive length: from ``low`` to ``high``
    along p.

    Candidates are the pairs where an end of one lies within a step of a node of the
    other (a KD-tree of the sides' nodes), so the cost grows with the number of
    sides, not its square."""
    points = [chains[i].points for i in straight]
    owners = np.repeat(np.arange(len(straight)), [len(x) for x in points])
    points = np.concatenate(points)
    step = max(float(np.linalg.norm(np.diff(chains[i].points, axis=0), axis=1).max())
               for i in straight)
    tree = cKDTree(points)
    tips = np.concatenate([starts, ends])
    near = tree.query_ball_point(tips, step)
    candidates = set()
    for tip, found in enumerate(near):
        a = tip % len(straight)
        for b in {int(owners[f]) for f in found}:
            if a != b:
                candidates.add((min(a, b), max(a, b)))
    if not candidates:
        return []
    p, q = np.array(sorted(candidates)).T
    first = starts[q] - starts[p]
    last = ends[q] - starts[p]
    unit = units[p]
    t0 = (first * unit).sum(axis=1)
    t1 = (last * unit).sum(axis=1)
    d0 = np.linalg.norm(first - t0[:, None] * unit, axis=1)
    d1 = np.linalg.norm(last - t1[:, None] * unit, axis=1)
    small = np.minimum(lengths[p], lengths[q])
    tolerance = eps if eps is not None else STITCH_EPS_RELATIVE * small
    low = np.maximum(np.minimum(t0, t1), 0.0)
    high = np.minimum(np.maximum(t0, t1), lengths[p])
    keep = (d0 < tolerance) & (d1 < tolerance) & (high - low > tolerance)
    keep &= (owner[p] != owner[q]).any(axis=1)
    return list(zip(p[keep].tolist(), q[keep].tolist(), low[keep].tolist(),
                    high[keep].tolist(), strict=True))


FRACTION_RELATIVE = 1e-9
"""How close (as a fraction of a side's length) the end of another side must
lie to a fraction p/q of it: the end points come from the same numbers, so
they agree to rounding."""

MAX_DENOMINATOR = 64
"""Where a side runs along part of another, its ends must fall on nodes of the
other: at fractions p/q of its length with q at most this, its count then a
multiple of q."""


def _overlap_equations(model: Model, variables, cls: np.ndarray, overlap, aux: int):
    """Equations that put the nodes of the shared stretch of two uniform sides together."""
    a, b, stretch_a, stretch_b = overlap
    equations = []
    nodes = []
    for chain, (start, end) in ((a, b), stretch_a), ((b, a), stretch_b):
        own, other = chain
        fractions = []
        for value in (start, end):
            fraction = Fraction(value).limit_denominator(MAX_DENOMINATOR)
            if abs(float(fraction) - value) > FRACTION_RELATIVE:
                raise _conflict_error(
                    model, variables[own.counts[0]], a, b,
                    f"{_side_text(model, other)} ends at {value:.6g} of the length of "
                    f"{_side_text(model, own)}, no fraction p/q with q <= {MAX_DENOMINATOR}: "
                    "no count puts a node there; give their divisions, or let the sides "
                    "meet end to end")
            fractions.append(fraction)
        denominator = math.lcm(fractions[0].denominator, fractions[1].denominator)
        span = int((fractions[1] - fractions[0]) * denominator)
        column = int(cls[own.counts[0]])
        if denominator == 1:
            nodes.append((column, span))
            continue
        # count = denominator * k, k a new integer
        equations.append(_Equation({column: 1, aux: -denominator}, a, b,
                                   f"{variables[own.counts[0]].name} = {denominator} k"))
        nodes.append((aux, span))
        aux += 1
    (ka, ma), (kb, mb) = nodes
    terms: dict[int, int] = {}
    terms[ka] = terms.get(ka, 0) + ma
    terms[kb] = terms.get(kb, 0) - mb
    text = (f"the elements of {_count_text(variables, a)} and {_count_text(variables, b)} "
            "along their shared stretch")
    equations.append(_Equation({k: v for k, v in terms.items() if v}, a, b, text))
    return equations, aux


def _solve(model: Model, variables: list[_Variable], cls: np.ndarray, fixed: np.ndarray,
           free: np.ndarray, aux: int, equations: list[_Equation],
           chains: list[_Chain]) -> np.ndarray:
    """The count of every variable.

    Every column (a class of variables, or an integer introduced by an
    equation) has the value ``constant + coefficients @ z`` over the free
    columns ``z``; each equation eliminates one column with a coefficient
    of +-1 (after dividing by the coefficients' common divisor), or, between
    two columns ``p z_i = q z_j``, replaces both by multiples of a new one.
    """
    n = len(fixed)
    width = aux + len(equations)
    constant = np.zeros(width)
    constant[:n] = fixed
    coefficients = np.zeros((width, width))
    live = np.zeros(width, dtype=bool)
    live[:n] = free
    live[n:aux] = True
    coefficients[live, live] = 1.0
    spare = aux
    for equation in equations:
        row = np.zeros(width)
        for k, v in equation.terms.items():
            row[k] += v
        lhs = np.rint(row @ coefficients).astype(np.int64)
        rhs = int(np.rint(-(row @ constant)))
        nonzero = np.flatnonzero(lhs)
        if len(nonzero) == 0:
            if rhs == 0:
                continue
            raise _unmet(model, variables, equation, "the given divisions do not meet it")
        divisor = math.gcd(*(int(v) for v in lhs[nonzero]))
        if rhs % divisor:
            raise _unmet(model, variables, equation, "no whole counts meet it")
        lhs, rhs = lhs // divisor, rhs // divisor
        pivots = np.flatnonzero(np.abs(lhs) == 1)
        if len(pivots):
            p = pivots[0]
            expression = -lhs / lhs[p]
            expression[p] = 0.0
            constant = constant + coefficients[:, p] * (rhs / lhs[p])
            coefficients = coefficients + np.outer(coefficients[:, p], expression)
            coefficients[:, p] = 0.0
            continue
        if len(nonzero) != 2 or rhs != 0 or np.sign(lhs[nonzero[0]]) == np.sign(
                lhs[nonzero[1]]):
            raise _unmet(model, variables, equation, "it cannot be solved for one count")
        i, j = nonzero
        # lhs_i z_i + lhs_j z_j = 0, coprime, opposite signs: z_i = |lhs_j| t, z_j = |lhs_i| t
        coefficients[:, spare] = (abs(lhs[j]) * coefficients[:, i] +
                                  abs(lhs[i]) * coefficients[:, j])
        coefficients[:, i] = 0.0
        coefficients[:, j] = 0.0
        spare += 1
    independent = np.flatnonzero(np.abs(coefficients).sum(axis=0) > 0)
    c_matrix = coefficients[:, independent]
    rows = []
    for chain in chains:
        if not chain.side.target:
            continue
        size = next((variables[g].size for g in chain.counts
                     if variables[g].fixed is None and variables[g].size is not None), None)
        if size is None:
            continue
        vector = np.zeros(width)
        np.add.at(vector, cls[list(chain.counts)], 1.0)
        rows.append(vector * min(size, chain.length) / chain.length)  # >= 1 element
    if rows:
        rows_array = np.array(rows)
        a_matrix = rows_array @ c_matrix
        b_vector = 1.0 - rows_array @ constant
    else:
        a_matrix, b_vector = np.zeros((0, len(independent))), np.zeros(0)
    z = _integer_least_squares(a_matrix, b_vector, c_matrix, constant)
    values = constant + c_matrix @ z
    low = np.flatnonzero(values[:n] < 1.0 - 1e-9)
    if len(low):
        equation = next((e for e in equations if int(low[0]) in e.terms), None)
        if equation is None:
            raise RuntimeError("a count below 1 with no equation")
        raise _unmet(model, variables, equation, "no counts of at least 1 meet it with the "
                                                 "given divisions")
    return np.rint(values[cls]).astype(int)


def _unmet(model: Model, variables, equation: _Equation, why: str) -> DivisionConflictError:
    a, b = equation.a, equation.b
    detail = (f"{_side_text(model, a)} meets {_side_text(model, b)}, so their nodes must "
              f"coincide: {equation.text}, but {why}; change the divisions, or leave them "
              "out and give an element_size")
    return _conflict_error(model, variables[a.counts[0]], a, b, detail)


def _count_text(variables: list[_Variable], chain: _Chain) -> str:
    names = [variables[g].name if variables[g].fixed is None
             else f"{variables[g].name} = {variables[g].fixed}" for g in chain.counts]
    return " + ".join(names)


def _side_text(model: Model, chain: _Chain) -> str:
    subarea = model.subareas[chain.subarea]
    piece = f" (piece {chain.piece})" if chain.piece > 1 else ""
    copy = f" copy {chain.part + 1}" if getattr(subarea, "pattern", None) is not None else ""
    return f"side {chain.side.label!r}{piece} of {subarea.path}{copy} ({subarea.name!r})"


def _conflict(model: Model, variables, a: _Chain, b: _Chain, clash) -> DivisionConflictError:
    (_, source_a), (_, source_b) = clash
    fields = []
    for gid in (source_a, source_b):
        v = variables[gid]
        fields.append(f"{_field(model.subareas[v.subarea], v.slot)} = {v.fixed}")
    detail = (f"{_side_text(model, a)} is glued to {_side_text(model, b)}, so they need the "
              f"same number of elements, but the given divisions differ: {fields[0]} and "
              f"{fields[1]}; change one, or leave one out and give an element_size")
    return _conflict_error(model, variables[source_a], a, b, detail)


def _conflict_error(model: Model, variable: _Variable, a: _Chain, b: _Chain,
                    detail: str) -> DivisionConflictError:
    subarea = model.subareas[variable.subarea]
    base = model.error(_field(subarea, variable.slot), detail)
    sides = tuple((model.subareas[c.subarea].path, model.subareas[c.subarea].name, c.side.label)
                  for c in (a, b))
    return DivisionConflictError(base.file, base.line, base.field, detail, sides=sides)


def _integer_least_squares(a_matrix: np.ndarray, b_vector: np.ndarray, c_matrix: np.ndarray,
                           constant: np.ndarray) -> np.ndarray:
    """Integers z minimising ``|A z - b|^2`` with every ``constant + C z >= 1``.

    The continuous least-squares solution, rounded, then improved one step at a
    time: the best move of one component by one (all of them weighed at once),
    or, when the classes are coupled (sums, shared stretches) and few, of two,
    while the objective (with a steep penalty below 1) decreases. For a
    diagonal problem (independent classes) this ends at the exact integer
    optimum.
    """
    m = a_matrix.shape[1]
    if m == 0:
        return np.zeros(0)
    z = np.linalg.lstsq(a_matrix, b_vector, rcond=None)[0] if len(b_vector) else np.ones(m)
    z = np.maximum(np.rint(z), 1.0)
    steep = 1e6

    def cost(z):
        values = constant + c_matrix @ z
        below = np.minimum(values - 1.0, 0.0)
        residual = a_matrix @ z - b_vector
        return float(residual @ residual) + steep * float(below @ below)

    norms = (a_matrix * a_matrix).sum(axis=0)
    coupled = np.count_nonzero(c_matrix, axis=1).max(initial=0) > 1 and m <= 40
    pairs = [np.eye(m)[i] * s - np.eye(m)[j] * t for i in range(m) for j in range(i + 1, m)
             for s in (1.0, -1.0) for t in (1.0, -1.0)] if coupled else []
    best = cost(z)
    for _ in range(100_000):
        residual = a_matrix @ z - b_vector
        gradient = a_matrix.T @ residual
        values = constant + c_matrix @ z
        fit = float(residual @ residual)
        choices = []
        for sign in (1.0, -1.0):
            below = np.minimum(values[:, None] + sign * c_matrix - 1.0, 0.0)
            choices.append(fit + 2.0 * sign * gradient + norms
                           + steep * (below * below).sum(axis=0))
        choices = np.array(choices)
        k = int(np.argmin(choices))
        sign, i = (1.0, -1.0)[k // m], k % m
        if choices.flat[k] < best - 1e-12:
            z[i] += sign
            best = cost(z)
            continue
        moves = [(cost(z + move), move) for move in pairs]
        value, move = min(moves, key=lambda pair: pair[0], default=(best, None))
        if value >= best - 1e-12:
            break
        z, best = z + move, value
    return z


def _filled(model: Model, variables: list[_Variable], counts: np.ndarray) -> Model:
    """The model with the chosen counts written into the subareas' parameters."""
    tables: dict[str, dict] = {}
    for gid, v in enumerate(variables):
        if v.fixed is not None:
            continue
        subarea = model.subareas[v.subarea]
        table = _slot_table(subarea, v.slot[0])
        params = tables.setdefault(table.path, dict(table.params))
        key, index = v.slot[0].removeprefix("section."), v.slot[1]
        if index is None:
            params[key] = int(counts[gid]) * v.factor
        else:
            current = params.get(key)
            values = list(current) if isinstance(current, list | tuple) else []
            values += [0] * (index + 1 - len(values))
            values[index] = int(counts[gid]) * v.factor
            params[key] = values

    def rebuilt(table: Subarea) -> Subarea:
        section = rebuilt(table.section) if table.section is not None else None
        params = tables.get(table.path, table.params)
        return dataclasses.replace(table, params=MappingProxyType(dict(params)),
                                   section=section)

    return dataclasses.replace(model, subareas=tuple(rebuilt(s) for s in model.subareas))


def _report(model: Model, variables: list[_Variable], per_subarea: list[list[int]],
            chains: list[_Chain], counts: np.ndarray) -> tuple[ChosenDivision, ...]:
    rows = []
    by_subarea: dict[int, list[_Chain]] = {}
    for chain in chains:
        by_subarea.setdefault(chain.subarea, []).append(chain)
    for k, ids in enumerate(per_subarea):
        own = by_subarea.get(k, [])
        local = {g: j for j, g in enumerate(ids)}
        matrix, rhs = [], []
        for chain in own:
            if not chain.side.target:
                continue
            size = next((variables[g].size for g in chain.counts
                         if variables[g].fixed is None and variables[g].size is not None), None)
            if size is None:
                continue
            target = chain.length / size
            row = np.zeros(len(ids))
            fixed = 0.0
            for g in chain.counts:
                if variables[g].fixed is None:
                    row[local[g]] += 1.0
                else:
                    fixed += variables[g].fixed
            matrix.append(row / target)
            rhs.append(1.0 - fixed / target)
        alone = (np.linalg.lstsq(np.array(matrix), np.array(rhs), rcond=None)[0] if matrix
                 else np.zeros(len(ids)))
        subarea = model.subareas[k]
        for j, g in enumerate(ids):
            v = variables[g]
            if v.fixed is not None:
                continue
            count = int(counts[g])
            rows.append(ChosenDivision(subarea.name, _field(subarea, v.slot), v.name,
                                       float(alone[j]) * v.factor, count * v.factor,
                                       v.size * float(alone[j]) / count))
    return tuple(rows)

