"""The size of a whole build, estimated from the model before anything is meshed.

:func:`estimate_build` counts the cells, nodes and node set members of every
part the build will make (every subarea, each copy of a pattern, each part of a
composite shape, the ``[body]``), after the refinement and the element order,
from the shapes' parameters alone, and bounds the peak memory of building,
checking and renumbering them (:data:`stitchmesh.limits.BYTES_PER_CELL_NODE`). :func:`check_build`
refuses a build whose estimate exceeds :func:`stitchmesh.limits.memory_limit`
with a :class:`~stitchmesh.errors.ResourceError` naming the estimate, the limit
and the way out; ``build_model`` calls it before it meshes anything.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from ..cells import cell_type_info
from ..errors import ModelSizeError
from ..limits import (
    BASE_BYTES,
    BYTES_PER_PART,
    BYTES_PER_SEARCHED_NODE,
    format_bytes,
    memory_limit,
    mesh_bytes,
)
from ..renumbering.options import LARGE_COMPONENT
from .parse import Model, Subarea
from .refine import refined_params, with_element_order
from .spec import SHAPES

__all__ = ["BuildEstimate", "check_build", "estimate_build", "shape_cells"]

_CELL_TYPES: Mapping[tuple[int, int, bool], str] = {
    (1, 1, False): "line", (1, 2, False): "line3", (1, 2, True): "line3",
    (2, 1, False): "quad", (2, 2, False): "quad9", (2, 2, True): "quad8",
    (3, 1, False): "hexahedron", (3, 2, False): "hexahedron27", (3, 2, True): "hexahedron20",
}
"""The cell type of a shape by (dimension, order, serendipity)."""


def _nodes_per_cell(kind: tuple[int, int, bool]) -> int:
    return len(cell_type_info(_CELL_TYPES[kind]).reference)


@dataclass(frozen=True)
class BuildEstimate:
    """What a build will make, counted before it is made.

    Attributes
    ----------
    parts : int
        Meshes stitched (subareas, pattern copies, parts of composite shapes).
    cells : int
    cell_nodes : int
        Cells times their nodes, summed over the parts.
    nodes : int
        Nodes of the parts before stitching (an upper bound of the result's).
    set_members : int
        Members of the parts' node sets (an upper bound).
    peak_bytes : int
        Upper bound of the peak memory of the build.
    """

    parts: int
    cells: int
    cell_nodes: int
    nodes: int
    set_members: int
    peak_bytes: int

    def to_dict(self) -> dict:
        """The fields as a JSON-ready dict."""
        return {"parts": self.parts, "cells": self.cells, "cell_nodes": self.cell_nodes,
                "nodes": self.nodes, "set_members": self.set_members,
                "peak_bytes": self.peak_bytes}


def _integers(value, count: int, default) -> list[int]:
    value = default if value is None else value
    if isinstance(value, int | float):
        return [int(value)] * count
    return [int(v) for v in value]


_CELLS = {
    "quadrilateral": lambda c: c[0] * c[1],
    "hexahedron": math.prod,
    "box": math.prod,
    "notched_rectangle": lambda c: (c[0] + c[1]) * c[2],
    "quarter_annulus": lambda c: c[0] * c[1],
    "quarter_ellipse": lambda c: c[0] * c[1] + c[2] * (c[0] + c[1]),
    "box_with_spherical_notch": lambda c: 3 * c[0] * c[0] * c[1],
    "box_with_cylindrical_recess": lambda c: (c[0] + c[1]) * c[2] * c[3],
    "rectangle_with_hole": lambda c: 4 * (c[0] // 2 + c[1] // 2) * c[2],
    "box_with_cylindrical_hole": lambda c: 4 * (c[0] // 2 + c[1] // 2) * c[2] * c[3],
    "box_with_spherical_cavity": lambda c: 8 * 3 * (c[0] // 2) ** 2 * c[1],
}
"""Cells of each block shape from its divisions (as its function counts them); a notch
or a recess off the edges has ``ny`` more elements around it (:func:`_notch_off_edge`)."""

_PARTS = {"rectangle_with_hole": 4, "box_with_cylindrical_hole": 4,
          "box_with_spherical_cavity": 8}
_COUNTS = {"notched_rectangle": 3, "quarter_ellipse": 3, "rectangle_with_hole": 3,
           "box_with_cylindrical_recess": 4, "box_with_cylindrical_hole": 4,
           "box_with_spherical_notch": 2, "box_with_spherical_cavity": 2}
_GRIDS = ("quadrilateral", "hexahedron", "box", "line", "polyline")


def shape_cells(subarea: Subarea, refine: int = 1) -> tuple[int, int, int, int]:
    """``(cells, parts, dim, span)`` of one copy of `subarea`, refined `refine` times.

    From the parameters alone (the section's cells for an ``extrude`` or a
    ``revolve``). `span` bounds the cells on a path across it (the sum of its
    divisions; three times that for shapes bent around a hole). The shape function
    checks the parameters itself, so a value it would refuse counts as 1.
    """
    spec = SHAPES[subarea.shape]
    params = refined_params(spec, subarea.params, refine)
    shape = subarea.shape
    try:
        if shape in ("extrude", "revolve"):
            section, parts, _, span = shape_cells(subarea.section, refine)
            (layers,) = _integers(params.get("divisions"), 1, 1)
            return section * parts * layers, 1, 3, span + layers
        if shape in ("line", "polyline"):
            points = 2 if shape == "line" else len(params.get("points") or ())
            counts = _integers(params.get("divisions"), max(points - 1, 1), 1)
        else:
            counts = _integers(params.get("divisions"), _COUNTS.get(shape, spec.dim), 1)
    except (TypeError, ValueError):
        return 1, 1, spec.dim, 1
    parts = _PARTS.get(shape, 1)
    if spec.dim == 1:
        return max(sum(counts), 1), 1, 1, sum(counts)
    if len(counts) < _COUNTS.get(shape, spec.dim):
        return 1, parts, spec.dim, 1
    span = sum(counts) * (1 if shape in _GRIDS else 3)
    cells = int(_CELLS[shape](counts))
    if _notch_off_edge(shape, params):
        cells += counts[1] * math.prod(counts[2:])
    return max(cells, 1), parts, spec.dim, span


def _notch_off_edge(shape: str, params) -> bool:
    """Whether the notch of a ``notched_rectangle`` (the recess of a
    ``box_with_cylindrical_recess``) is away from the side edges: the elements of
    both vertical sides then run around it."""
    key = {"notched_rectangle": "notch_x", "box_with_cylindrical_recess": "recess_x"}.get(shape)
    if key is None:
        return False
    where = params.get(key)
    try:
        return where is None or float(where) not in (0.0, float(params["size"][0]))
    except (TypeError, ValueError, KeyError, IndexError):
        return True


def _element_order(subarea: Subarea) -> tuple[int, bool]:
    table = subarea
    while table.section is not None and "order" not in table.params:
        table = table.section
    order = table.params.get("order", 1)
    return (2, bool(table.params.get("serendipity", False))) if order == 2 else (1, False)


def _body_cells(model: Model, refine: int) -> tuple[int, int, int, tuple[int, int, bool]]:
    """``(cells, parts, dim, kind)`` of the ``[body]``: its box in elements of its size
    (rings around holes hold about as many), the layers of a plate's thickness."""
    body = model.body
    params = body.params
    h = float(params["element_size"]) / refine
    size = [float(s) for s in params["size"]]
    along = [max(1, math.ceil(s / h)) + 2 for s in size]
    cells = 3 * math.prod(along)  # rings and refined strips: 2.02x measured (cavity_block)
    if body.kind == "plate" and "thickness" in params:
        layers = params.get("layers")
        layers = (int(layers) * refine if layers is not None
                  else max(1, round(float(params["thickness"]) / h)))
        cells *= layers
    holes = params.get("holes" if body.kind == "plate" else "cavities") or ()
    order = int(params.get("order", 1))
    kind = (body.dim, order, bool(params.get("serendipity", False)) and order == 2)
    return cells, 9 * len(holes) + 4, body.dim, kind


def _part_nodes(cells: int, per_cell: int, kind: tuple[int, int, bool]) -> int:
    """An upper bound of the nodes of a structured part of `cells` cells: at most
    ``order^dim (4 cells + 2^dim)`` (a strip one cell thick has the most per cell), and
    at most its cell nodes."""
    dim, order, _ = kind
    return min(cells * per_cell, order**dim * (4 * cells + 2**dim))


def estimate_build(model: Model, refine: int = 1) -> BuildEstimate:
    """Count what building `model` (its divisions given, or chosen by matched divisions)
    with refinement `refine` will make, and bound its peak memory.

    Returns
    -------
    BuildEstimate
    """
    model = with_element_order(model)
    parts = cells = cell_nodes = nodes = members = levels = 0
    peak = BASE_BYTES
    for subarea in model.subareas:
        pattern = subarea.pattern
        copies = [subarea]
        count = 1
        if pattern is not None:
            count = pattern.count
            if pattern.vary:
                copies = [_varied(subarea, pattern.vary, k) for k in range(pattern.count)]
                count = 1
        order, serendipity = _element_order(subarea)
        for table in copies:
            made, pieces, dim, span = shape_cells(table, refine)
            kind = (dim, order, serendipity)
            per_cell = _nodes_per_cell(kind)
            n_parts = pieces * count
            n_cells = made * count
            parts += n_parts
            levels += (order * span + 1) * count
            cells += n_cells
            cell_nodes += n_cells * per_cell
            part_nodes = _part_nodes(made, per_cell, kind) * count
            nodes += part_nodes
            sets = 2 * dim + len(subarea.add_sets) + (len(pattern.numbered_sets or ())
                                                      if pattern is not None else 0)
            members += part_nodes * sets
            peak += mesh_bytes(n_cells, per_cell) + n_parts * BYTES_PER_PART
    if model.body is not None:
        made, pieces, dim, kind = _body_cells(model, refine)
        per_cell = _nodes_per_cell(kind)
        parts += pieces
        cells += made
        cell_nodes += made * per_cell
        nodes += _part_nodes(made, per_cell, kind)
        members += _part_nodes(made, per_cell, kind) * 2 * dim
        levels += 3 * kind[1] * sum(math.ceil(float(x) * refine / float(
            model.body.params["element_size"])) + 2 for x in model.body.params["size"])
        peak += mesh_bytes(made, per_cell) + pieces * BYTES_PER_PART
    peak += BYTES_PER_SEARCHED_NODE * min(levels, nodes, LARGE_COMPONENT)
    return BuildEstimate(parts, cells, cell_nodes, nodes, members, peak)


def _varied(subarea: Subarea, vary: Mapping[str, list], k: int) -> Subarea:
    import dataclasses

    params = {**subarea.params, **{key: values[k] for key, values in vary.items()}}
    return dataclasses.replace(subarea, params=params)


def check_build(model: Model, refine: int = 1) -> BuildEstimate:
    """:func:`estimate_build`, refused when its peak exceeds the memory limit.

    Raises
    ------
    ModelSizeError
        Naming ``model.refine`` (refine above 1) or the ``divisions`` of the subarea
        with the most cells, with ``estimate`` and ``limit`` in bytes; the message
        gives the cells, the estimate, the limit and the way out.
    """
    estimate = estimate_build(model, refine)
    limit = memory_limit()
    if estimate.peak_bytes <= limit:
        return estimate
    if refine > 1:
        field, way_out = "model.refine", "a smaller refine (--refine)"
    else:
        largest = max(model.subareas, key=lambda s: shape_cells(s, 1)[0], default=None)
        field = "model" if largest is None else f"{largest.path}.divisions"
        way_out = "fewer divisions or a larger element_size"
    detail = (f"building the model's {estimate.cells:,} cells in {estimate.parts:,} "
              f"part{'s' if estimate.parts != 1 else ''} needs about "
              f"{format_bytes(estimate.peak_bytes)} of memory, more than the limit of "
              f"{format_bytes(limit)} (the memory available, or STITCHMESH_MEMORY_LIMIT); "
              f"use {way_out}")
    base = model.error(field, detail)
    raise ModelSizeError(base.file, base.line, base.field, detail,
                         estimate=estimate.peak_bytes, limit=limit)
