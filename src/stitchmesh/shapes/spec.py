"""What a shape module declares about each of its shapes, beside the function that meshes it.

Every shape module ends with a ``MODEL_SHAPES`` mapping: the ``shape`` value a
model file names, and a :class:`ShapeSpec` holding

- the function (a composite shape's ``*_parts`` function, whose parts the
  model stitches as steps of their own),
- the parameters a model file may give it (:class:`Param`), and
- its side layout (:class:`Layout`): which of its divisions run along which of
  its named sides, read by matched divisions (:mod:`stitchmesh.model.divisions`)
  to choose counts from an element size so that all shared sides conform.

:data:`stitchmesh.shapes.SHAPES` joins the modules' mappings; the model
parser, builder, JSON Schema and ``docs/model.md`` read it. A new shape is its
function and its ``MODEL_SHAPES`` entry in one module (and its test).
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from ..mesh import Mesh

__all__ = [
    "EDGES",
    "ELEMENT_ORDER_PARAMS",
    "GRADING",
    "ORIGIN",
    "RADIAL_GRADING",
    "SIZE",
    "Layout",
    "LayoutEntry",
    "Param",
    "ShapeSpec",
    "Side",
    "box_edges",
    "extruded",
    "layout",
    "numbers",
    "param",
    "radial_length",
    "shape_spec",
]


# -- parameters ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Param:
    """One parameter of a shape as the model file spells it.

    Attributes
    ----------
    kind : str
        The TOML type: ``"number"``, ``"integer"``, ``"numbers"`` (an array of
        numbers), ``"integers"``, ``"number|numbers"``, ``"integer|integers"``,
        ``"points"`` (an array of arrays of numbers), ``"axis"`` (a letter or an
        array of numbers), ``"edges"`` (a table of curved edges,
        :mod:`stitchmesh.shapes.blocks`), ``"boolean"`` or ``"section"`` (a subarea table).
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


def param(kind, count=None, required=False, positive=False, doc="") -> Param:
    """A :class:`Param` in one line (positional, as the shape modules write them)."""
    return Param(kind, count, required, positive, doc)


ELEMENT_ORDER_PARAMS: Mapping[str, Param] = MappingProxyType({
    "order": param("integer", positive=True,
                   doc="1: linear cells; 2: cells with mid nodes (quadratic); default 1"),
    "serendipity": param("boolean", doc="with order = 2, cells without centre nodes; "
                                        "default false"),
})
"""Parameters a shape has when its function takes them (the element order)."""

GRADING = ("ratio of successive element sizes along each axis, from origin (geometric "
           "progression); default uniform")
RADIAL_GRADING = ("radial grading: ratio of successive element sizes going away from the "
                  "curved side; above 1 compacts the mesh there; default uniform")
SIZE = "edge lengths along x, y[, z]"
EDGES = ("curved edges keyed \"a-b\" by the vertices they join, each {arc = point on it}, "
         "{polyline = points} or {spline = points}, the points from a to b; default straight")
ORIGIN = "the corner with the smallest coordinates; default 0"
"""Descriptions several shapes' parameters share."""


# -- side layouts ---------------------------------------------------------------------------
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
    minimums : mapping of int to int
        The least count of a division the shape accepts (the layers of a full
        turn of :func:`~stitchmesh.shapes.revolve`), when more than 1.
    """

    names: tuple[str, ...]
    sides: tuple[Side, ...]
    slots: tuple[tuple[str, int | None], ...]
    factors: tuple[int, ...] = ()
    lengths: Callable[[Mapping], Mapping[int, float]] | None = None
    minimums: Mapping[int, int] = field(default_factory=dict)

    def factor(self, index: int) -> int:
        """What division `index` is multiplied by in the table (2 for a composite
        shape's halves)."""
        return self.factors[index] if self.factors else 1


LayoutEntry = Layout | Callable[..., Layout]
"""A shape's layout, or a function of the subarea's parameters (and, for a shape with a
``section``, of the section's layout) returning it."""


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


def box_edges() -> dict[str, str]:
    """The twelve edges of a box (two faces each, ``"ymin zmax"``) and the division along
    each (``"nx"``), for :func:`layout`."""
    sides = {}
    for axis, (u, v) in zip("xyz", ("yz", "zx", "xy"), strict=True):
        for a in ("min", "max"):
            for b in ("min", "max"):
                sides[f"{u}{a} {v}{b}"] = f"n{axis}"
    return sides


def numbers(value, count: int) -> list[float]:
    """A number or an array of numbers as `count` floats."""
    if isinstance(value, list | tuple):
        return [float(v) for v in value] * (count if len(value) == 1 else 1)
    return [float(value)] * count


def radial_length(radius_key: str, dim: int, index: int):
    """``lengths(params)`` of :attr:`Layout.lengths` for a composite shape's radial count:
    the mean distance from its hole to its sides (the radial lines run between them)."""
    def lengths(params: Mapping) -> dict[int, float]:
        half = [0.5 * v for v in numbers(params.get("size", 1.0), dim)][:2]
        radii = numbers(params.get(radius_key, 0.0), 2)
        return {index: float(np.mean([h - r for h, r in zip(half, radii, strict=True)]))}
    return lengths


# -- the shape as the model file sees it ---------------------------------------------------------
@dataclass(frozen=True)
class ShapeSpec:
    """A shape of the model file: the function that meshes it, its parameters, its layout."""

    function: Callable[..., Mesh]
    params: Mapping[str, Param]
    dim: int
    doc: str
    composite: bool = False
    """Whether `function` returns the shape's elementary parts (a tuple of meshes),
    each stitched as a step of its own, so that the report shows them."""
    layout: LayoutEntry | None = None
    """Its side layout for matched divisions (None: it cannot choose its divisions from
    an element size)."""


def shape_spec(function: Callable[..., Mesh], params: Mapping[str, Param], dim: int, doc: str,
               composite: bool = False, layout: LayoutEntry | None = None) -> ShapeSpec:
    """A :class:`ShapeSpec`, with the element order parameters
    (:data:`ELEMENT_ORDER_PARAMS`) that `function` takes added to `params`."""
    accepted = inspect.signature(function).parameters
    extra = {k: v for k, v in ELEMENT_ORDER_PARAMS.items() if k in accepted}
    return ShapeSpec(function, MappingProxyType({**params, **extra}), dim, doc, composite,
                     layout)
