"""The meshes of a decomposed body: plain blocks and the ring sectors around each hole."""

from __future__ import annotations

import numbers
from collections.abc import Mapping, Sequence

import numpy as np

from ..checks import finite_number
from ..composition import compose
from ..errors import ParameterError, ParameterTypeError
from ..mesh import Mesh
from ..shapes.rings import radial_block, radial_ring, tensor_block
from ..shapes.solid import extrude
from .layout import Layout, check_holes, decompose

__all__ = ["SIDES_2D", "SIDES_3D", "body_parts", "check_count", "check_order", "extruded_parts",
           "numbers_of", "read_holes"]

SIDES_2D = (("left", "right"), ("bottom", "top"))
"""The outline's sides of a plate along x and y (first, last)."""

SIDES_3D = (("xmin", "xmax"), ("ymin", "ymax"), ("zmin", "zmax"))
"""The outline's faces of a block along x, y and z (first, last)."""

_INDEX = "ijk"


# -- arguments ------------------------------------------------------------------------
def numbers_of(value, dim: int, field: str, positive: bool = False) -> np.ndarray:
    if isinstance(value, str | bytes) or not isinstance(value, Sequence | np.ndarray):
        raise ParameterTypeError(f"expected {dim} numbers, got {value!r}", field=field,
                                 value=value)
    if len(value) != dim:
        raise ParameterError(f"expected {dim} numbers, got {list(value)!r}", field=field,
                             value=value)
    return np.array([finite_number(v, field, positive=positive) for v in value])


def read_holes(holes, dim: int, field: str) -> tuple[np.ndarray, np.ndarray]:
    """Centres and semi-axes, each (h, dim), of holes given as mappings ``{center,
    radius}`` or ``{center, radii}`` (2D: an axis-aligned ellipse; 3D: a sphere).

    Raises
    ------
    ParameterError
        Naming the entry, e.g. ``holes[2].radius``.
    """
    if isinstance(holes, str | bytes | Mapping) or not isinstance(holes, Sequence):
        raise ParameterTypeError(f"expected a list of {{center, radius}} tables, got "
                                 f"{holes!r}", field=field, value=holes)
    if not len(holes):
        raise ParameterError("expected at least one", field=field, value=holes)
    centers, radii = [], []
    keys = {"center", "radius", "radii"} if dim == 2 else {"center", "radius"}
    for k, hole in enumerate(holes, start=1):
        where = f"{field}[{k}]"
        if not isinstance(hole, Mapping):
            raise ParameterTypeError(f"expected a table {{center = [...], radius = r}}, got "
                                     f"{hole!r}", field=where, value=hole)
        unknown = sorted(set(hole) - keys)
        if unknown or "center" not in hole or ("radius" in hole) == ("radii" in hole):
            allowed = "'center' and one of 'radius', 'radii'" if dim == 2 else \
                "'center' and 'radius'"
            raise ParameterError(f"expected the keys {allowed}, got {sorted(hole)}",
                                 field=where, value=hole)
        centers.append(numbers_of(hole["center"], dim, f"{where}.center"))
        if "radius" in hole:
            radius = finite_number(hole["radius"], f"{where}.radius", positive=True)
            radii.append(np.full(dim, radius))
        else:
            radii.append(numbers_of(hole["radii"], dim, f"{where}.radii", positive=True))
    return np.array(centers), np.array(radii)


def check_order(order, serendipity) -> None:
    if isinstance(order, bool) or order not in (1, 2):
        raise ParameterError(field="order", value=order, expected="1 or 2")
    if not isinstance(serendipity, bool):
        raise ParameterTypeError(field="serendipity", value=serendipity, expected="True or False")


# -- the parts ------------------------------------------------------------------------
def _layers(outer: np.ndarray, center, radii, angle: float) -> int:
    """Radial layers of a hole's ring whose lines are `angle` apart (radians, on
    average): about ``log(radius ratio) / angle``, so that the cells are about square."""
    ratio = np.linalg.norm((outer - center) / radii, axis=-1)
    return max(1, round(float(np.log(ratio).mean()) / angle))


def _outer_faces(layout: Layout, box: np.ndarray, order: int):
    """The outer nodes of each side (face) of a hole box, with the side's axis and end.

    Yields ``(axis, end, nodes)``: nodes (k, 2) along a 2D side, (k, l, 3) on a 3D face.
    """
    dim = len(box)
    axes = [layout.nodes(a, box[a, 0], box[a, 1], order) for a in range(dim)]
    for axis in range(dim):
        for end in (0, 1):
            level = layout.coordinates[axis][box[axis, end]]
            lists = [axes[a] if a != axis else np.array([level]) for a in range(dim)]
            grid = np.stack(np.meshgrid(*lists, indexing="ij"), axis=-1)
            yield axis, end, np.squeeze(grid, axis=axis)


def body_parts(origin: np.ndarray, size: np.ndarray, centers: np.ndarray, radii: np.ndarray,
               element_size: float, *, noun: str, field: str, grading=None, order: int = 1,
               serendipity: bool = False) -> list[Mesh]:
    """The parts of a body in the order of stitching: plain blocks and, for each hole,
    the ring of sectors around it (one per side of its box, stitched), each part
    sharing a side with one before it.

    Node (and facet) sets: the outline's sides (:data:`SIDES_2D`, :data:`SIDES_3D`)
    and ``<noun>_<k>`` (each hole, from 1); each part's cells are a cell set of
    its name (``block_<k>``; ``ring_<k>`` around hole k of a plate, ``shell_<k>``
    around cavity k of a block).
    """
    dim = len(origin)
    check_holes(origin, size, centers, radii, noun, field)
    layout = decompose(origin, size, centers, radii, element_size)
    names = SIDES_2D if dim == 2 else SIDES_3D
    last = [len(c) - 1 for c in layout.coordinates]
    parts = []
    for kind, k in _stitching_order(layout):
        if kind == "block":
            parts.append(_block(layout, k, names, last, order, serendipity))
        elif dim == 2:
            parts.append(_ring(layout, k, centers[k], radii[k], names, last, noun, grading,
                               order, serendipity))
        else:
            sectors = _sectors(layout, k, centers[k], radii[k], names, last, noun, grading,
                               order, serendipity)
            shell = compose(sectors, name=f"shell_{k + 1}")[0]
            parts.append(shell.with_sets(cell_sets={shell.name: np.arange(shell.m)},
                                         replace=True))
    return parts


def _stitching_order(layout: Layout):
    """The blocks and hole boxes, each sharing a side with one before it (a breadth-first
    walk over the grid): ``(kind, index)``."""
    items = np.concatenate([layout.blocks, layout.boxes])
    count, dim = len(items), items.shape[1]
    neighbours: list[list] = [[] for _ in range(count)]
    for axis in range(dim):
        others = [a for a in range(dim) if a != axis]
        lows: dict[int, list[int]] = {}
        for k in range(count):
            lows.setdefault(int(items[k, axis, 0]), []).append(k)
        for k in range(count):
            for other in lows.get(int(items[k, axis, 1]), ()):
                a, b = items[k, others], items[other, others]
                if ((a[:, 0] < b[:, 1]) & (b[:, 0] < a[:, 1])).all():
                    neighbours[k].append(other)
                    neighbours[other].append(k)
    seen = np.zeros(count, dtype=bool)
    order = []
    for start in range(count):
        if seen[start]:
            continue
        seen[start] = True
        queue, head = [start], 0
        while head < len(queue):
            k = queue[head]
            head += 1
            order.append(("block", k) if k < len(layout.blocks) else
                         ("hole", k - len(layout.blocks)))
            for other in neighbours[k]:
                if not seen[other]:
                    seen[other] = True
                    queue.append(other)
    return order


def _block(layout: Layout, k: int, names, last, order: int, serendipity: bool) -> Mesh:
    block = layout.blocks[k]
    dim = len(block)
    sides = {}
    for axis in range(dim):
        if block[axis, 0] == 0:
            sides[f"{_INDEX[axis]}0"] = names[axis][0]
        if block[axis, 1] == last[axis]:
            sides[f"{_INDEX[axis]}1"] = names[axis][1]
    axes = [layout.nodes(a, block[a, 0], block[a, 1], order) for a in range(dim)]
    return tensor_block(axes, name=f"block_{k + 1}", sides=sides, order=order,
                        serendipity=serendipity)


def _ring(layout: Layout, k: int, center, radii, names, last, noun: str, grading,
          order: int, serendipity: bool) -> Mesh:
    """The ring of quads around hole `k` of a plate: one block closed on itself, named
    (and its cells' set) ``ring_<k>``."""
    box = layout.boxes[k]
    xs = layout.nodes(0, box[0, 0], box[0, 1], order)
    ys = layout.nodes(1, box[1, 0], box[1, 1], order)
    x0, x1 = layout.coordinates[0][box[0]]
    y0, y1 = layout.coordinates[1][box[1]]
    runs = [(1, 0, np.column_stack([xs, np.full_like(xs, y0)])),
            (0, 1, np.column_stack([np.full_like(ys, x1), ys])),
            (1, 1, np.column_stack([xs[::-1], np.full_like(xs, y1)])),
            (0, 0, np.column_stack([np.full_like(ys, x0), ys[::-1]]))]
    outer, outer_sets, start = [], {}, 0
    for axis, end, nodes in runs:
        label = names[axis][end]
        stop = start + len(nodes) - 1
        if box[axis, end] == (0 if end == 0 else last[axis]):
            outer_sets[label] = (start, stop)
        outer.append(nodes[:-1])
        start = stop
    outer = np.concatenate(outer)
    angle = 2 * np.pi * order / len(outer)
    return radial_ring(outer, center, radii, _layers(outer, center, radii, angle),
                       grading=grading, name=f"ring_{k + 1}", inner_name=f"{noun}_{k + 1}",
                       outer_sets=outer_sets, cell_sets={f"ring_{k + 1}": (0, len(outer))},
                       order=order,
                       serendipity=serendipity)


def _sectors(layout: Layout, k: int, center, radii, names, last, noun: str, grading,
             order: int, serendipity: bool) -> list[Mesh]:
    """The ring sectors of hole `k`, each sharing a side with one before it."""
    box = layout.boxes[k]
    dim = len(box)
    faces = list(_outer_faces(layout, box, order))
    cells = sum(int(np.prod([(n - 1) // order for n in f.shape[:-1]])) for *_, f in faces)
    angle = 2 * np.pi / cells if dim == 2 else np.sqrt(4 * np.pi / cells)
    ring = np.concatenate([f.reshape(-1, dim) for *_, f in faces])
    layers = _layers(ring, center, radii, angle)
    faces.sort(key=lambda face: (face[1], face[0]))  # (x, 0), (y, 0), ..., (x, 1), ...
    sectors = []
    for axis, end, outer in faces:
        on_outline = box[axis, end] == (0 if end == 0 else last[axis])
        label = names[axis][end]
        sectors.append(radial_block(
            outer, center, radii, layers, grading=grading, name=f"{noun}_{k + 1}_{label}",
            outer_name=label if on_outline else None, inner_name=f"{noun}_{k + 1}",
            order=order, serendipity=serendipity))
    return sectors


def extruded_parts(parts: list[Mesh], thickness: float, layers: int, z: float) -> list[Mesh]:
    """2D parts of a plate extruded to `thickness` in `layers` layers from ``z``, the
    outline's sides renamed as a block's faces (``left`` to ``xmin`` ...)."""
    renames = {two: three for pair2, pair3 in zip(SIDES_2D, SIDES_3D, strict=False)
               for two, three in zip(pair2, pair3, strict=True)}
    solids = []
    for part in parts:
        solid = extrude(part, thickness, layers, name=part.name)
        if z:
            solid = solid.translated((0.0, 0.0, z))
        solid = solid.with_sets({renames.get(k, k): v for k, v in solid.node_sets.items()},
                                facet_sets={renames.get(k, k): v
                                            for k, v in solid.facet_sets.items()},
                                replace=True)
        solids.append(solid)
    return solids


def check_count(value, field: str) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 1:
        raise ParameterError(field=field, value=value, expected="a positive integer")
    return int(value)
