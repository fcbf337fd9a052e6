"""The decomposition of a body: holes checked, a box around each hole, a grid of blocks.

A body is a rectangle (a box) with elliptic holes (spherical cavities) inside
it. Its decomposition (:func:`decompose`):

1. **Checks** (:func:`check_holes`): every hole lies inside the outline with a
   gap of at least :data:`CLEARANCE` times its smaller semi-axis to each side,
   and any two holes are apart, along x or along y (or z), by a gap of at least
   :data:`CLEARANCE` times the smaller semi-axis of the smaller hole (the gap
   between their extents along that axis). Else a
   :class:`~stitchmesh.errors.BodyLayoutError` names the holes and the gap.
2. **Hole boxes**: each hole gets a box, its extent grown by one (smaller)
   radius on every side, shrunk where two boxes would overlap (along the axis
   that separates the two holes, the gap shared between them) and clipped to the
   outline; a box that comes within a quarter element of a side reaches it.
3. **Grid**: the box faces and the outline give coordinates along each axis;
   coordinates closer than :data:`SNAP` element sizes are merged (faces move
   by less than that, never into a hole), so no slab of the grid is thinner
   than that. Each interval of the grid gets ``max(1, round(length / size))``
   elements, uniformly: every block of the grid shares its node coordinates
   with its neighbours, so all shared sides conform, T-junctions included.
4. **Blocks**: the grid cells outside every box are merged greedily into
   rectangles (boxes); each hole box is one cell of the decomposition.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from ..errors import BodyLayoutError

__all__ = ["CLEARANCE", "MARGIN", "SNAP", "Layout", "check_holes", "decompose", "random_holes"]

CLEARANCE = 1.0
"""Smallest gap between two holes (along the axis that separates them) and between a
hole and the outline, in smaller radii (the smaller semi-axis of the smaller hole)."""

MARGIN = 1.0
"""Width of the ring of elements around a hole, in its smaller radius, where the
neighbours leave room."""

SNAP = 0.5
"""Grid coordinates closer than this many element sizes are merged."""

_AXES = "xyz"
_ROUNDING = 1e-12  # gaps are compared with this slack, relative to the body's coordinates


@dataclass(frozen=True)
class Layout:
    """A body cut into hole boxes and plain blocks on one grid.

    Attributes
    ----------
    coordinates : list of (k_a,) float ndarrays
        The grid's coordinates along each axis, from the outline's start to its end.
    counts : list of (k_a - 1,) int ndarrays
        Elements along each interval of the grid.
    boxes : (h, dim, 2) int ndarray
        Each hole's box as grid indices: ``[hole, axis] = (first, last)``.
    blocks : (b, dim, 2) int ndarray
        The plain blocks, likewise.
    """

    coordinates: list
    counts: list
    boxes: np.ndarray
    blocks: np.ndarray

    def nodes(self, axis: int, first: int, last: int, order: int = 1) -> np.ndarray:
        """Node coordinates along `axis` from grid index `first` to `last` (mid nodes
        between them for ``order=2``)."""
        pieces = []
        for k in range(first, last):
            start, end = self.coordinates[axis][k], self.coordinates[axis][k + 1]
            steps = order * int(self.counts[axis][k])
            t = np.arange(steps + 1) / steps
            piece = start + t * (end - start)
            piece[-1] = end
            pieces.append(piece if k == first else piece[1:])
        return np.concatenate(pieces)


def _ellipses_overlap(c1, r1, c2, r2) -> bool:
    """Whether two axis-aligned ellipses (ellipsoids) overlap: exact for circles and
    spheres, else tested on 720 points of each boundary (and the centres)."""
    if np.ptp(r1) == 0 and np.ptp(r2) == 0:
        return bool(np.linalg.norm(c1 - c2) < r1[0] + r2[0])
    if len(c1) != 2:
        raise NotImplementedError("ellipsoids")
    phi = np.linspace(0.0, 2 * np.pi, 720, endpoint=False)
    ring = np.stack([np.cos(phi), np.sin(phi)], axis=1)
    for ca, ra, cb, rb in ((c1, r1, c2, r2), (c2, r2, c1, r1)):
        points = np.vstack([ca, ca + ring * ra])
        if (np.sum(((points - cb) / rb) ** 2, axis=1) < 1.0).any():
            return True
    return False


def check_holes(origin: np.ndarray, size: np.ndarray, centers: np.ndarray,
                radii: np.ndarray, noun: str = "hole", field: str = "holes") -> None:
    """Refuse holes that overlap, cross the outline or come closer than the clearance.

    Parameters
    ----------
    origin, size : (dim,) float ndarray
        The outline: the box from `origin` to ``origin + size``.
    centers, radii : (h, dim) float ndarray
        The holes' centres and semi-axes.
    noun : str
        How messages name a hole (``"hole"``, ``"cavity"``).
    field : str
        The argument the holes came in (the errors' field).

    Raises
    ------
    BodyLayoutError
        For the first hole (pair of holes, by number from 1) at fault.
    """
    dim = len(origin)
    small = radii.min(axis=1)
    slack = _ROUNDING * float(np.abs(np.concatenate([origin, origin + size])).max())
    low = centers - radii - origin
    high = origin + size - centers - radii
    sides = [("left", "right"), ("bottom", "top")] if dim == 2 else \
        [(f"{a}min", f"{a}max") for a in _AXES]
    for k in range(len(centers)):
        for axis in range(dim):
            for gap, side in ((low[k, axis], sides[axis][0]), (high[k, axis], sides[axis][1])):
                required = CLEARANCE * small[k]
                if gap < required - slack:
                    what = (f"crosses the outline's side {side!r} (by {-gap:g})" if gap < 0 else
                            f"is {gap:g} from the outline's side {side!r}")
                    raise BodyLayoutError(
                        f"{noun} {k + 1} (centre {_show(centers[k])}) {what}; expected a gap "
                        f"of at least {required:g} ({CLEARANCE:g} x its radius "
                        f"{small[k]:g})", holes=(k + 1,), gap=float(gap), required=required,
                        kind="outline" if gap >= 0 else "crossing", field=field)
    if len(centers) < 2:
        return
    reach = 2.0 * radii.max() + CLEARANCE * small.max()
    pairs = cKDTree(centers).query_pairs(reach, p=np.inf, output_type="ndarray")
    if not len(pairs):
        return
    pairs = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]
    i, j = pairs[:, 0], pairs[:, 1]
    gaps = (np.abs(centers[i] - centers[j]) - radii[i] - radii[j]).max(axis=1)
    required = CLEARANCE * np.minimum(small[i], small[j])
    for p in np.flatnonzero(gaps < required - slack):
        a, b = int(i[p]), int(j[p])
        overlap = gaps[p] < 0 and _ellipses_overlap(centers[a], radii[a], centers[b], radii[b])
        what = "overlap" if overlap else (
            f"are {gaps[p]:g} apart (the largest gap between their extents along an axis)")
        raise BodyLayoutError(
            f"{field} {a + 1} and {b + 1} (centres {_show(centers[a])} and "
            f"{_show(centers[b])}) {what}; expected a gap of at least {required[p]:g} along "
            f"x{' or y' if dim == 2 else ', y or z'} ({CLEARANCE:g} x the smaller radius)",
            holes=(a + 1, b + 1), gap=float(gaps[p]), required=float(required[p]),
            kind="overlap" if overlap else "clearance", field=field)


def _show(point) -> str:
    return "[" + ", ".join(f"{float(v):g}" for v in point) + "]"


def _hole_boxes(origin, size, centers, radii, element_size):
    """Each hole's box (h, dim, 2): its extent grown by MARGIN radii, shrunk where boxes
    would overlap, clipped to the outline (reaching it when within a quarter element)."""
    small = radii.min(axis=1)
    margin = np.repeat((MARGIN * small)[:, None], len(origin), axis=1)
    lower = np.maximum(centers - radii - margin, origin)
    upper = np.minimum(centers + radii + margin, origin + size)
    if len(centers) > 1:
        reach = 2.0 * (radii.max() + margin.max())
        pairs = cKDTree(centers).query_pairs(reach, p=np.inf, output_type="ndarray")
        if len(pairs):
            pairs = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]
        for a, b in pairs:
            if not ((lower[a] < upper[b]) & (lower[b] < upper[a])).all():
                continue
            gaps = np.abs(centers[a] - centers[b]) - radii[a] - radii[b]
            axis = int(np.argmax(gaps))
            first, second = (a, b) if centers[a, axis] < centers[b, axis] else (b, a)
            gap = gaps[axis]
            mine = upper[first, axis] - centers[first, axis] - radii[first, axis]
            theirs = centers[second, axis] - radii[second, axis] - lower[second, axis]
            mine = min(mine, max(0.5 * gap, gap - theirs))
            theirs = min(theirs, gap - mine)
            upper[first, axis] = centers[first, axis] + radii[first, axis] + mine
            lower[second, axis] = centers[second, axis] - radii[second, axis] - theirs
    reach = 0.25 * element_size
    lower = np.where(lower - origin < reach, origin, lower)
    upper = np.where(origin + size - upper < reach, origin + size, upper)
    return np.stack([lower, upper], axis=-1)


def _snapped(values: np.ndarray, fixed: np.ndarray, floor: np.ndarray,
             ceiling: np.ndarray, tolerance: float):
    """Merge runs of values closer than `tolerance` to one value: the run's fixed value,
    or the first of its values that no member would pass its `floor` or `ceiling` to
    reach (a run with no such value stays as it is).

    Returns the merged values, in the order given.
    """
    order = np.argsort(values, kind="stable")
    result = values.copy()
    start = 0
    while start < len(order):
        stop = start + 1
        while stop < len(order) and values[order[stop]] - values[order[start]] < tolerance:
            stop += 1
        run = order[start:stop]
        anchors = run[fixed[run]]
        # the first value every member of the run may move to (else the run stays)
        for target in values[anchors[:1]] if len(anchors) else values[run]:
            if ((floor[run] <= target) & (target <= ceiling[run])).all():
                result[run] = target
                break
        start = stop
    return result


def _merge_free(free: np.ndarray) -> list[tuple[tuple[int, int], ...]]:
    """The cells marked `free` of a grid, merged greedily into boxes of cells.

    Returns each box as ``((first, last), ...)`` per axis (last exclusive).
    """
    shape = free.shape
    taken = ~free
    boxes = []
    candidates = np.flatnonzero(free.ravel(order="F"))
    for flat in candidates:
        seed = np.unravel_index(flat, shape, order="F")
        if taken[seed]:
            continue
        extent = [[s, s + 1] for s in seed]
        for axis in range(len(shape)):
            while extent[axis][1] < shape[axis]:
                probe = [slice(a, b) for a, b in extent]
                probe[axis] = slice(extent[axis][1], extent[axis][1] + 1)
                if taken[tuple(probe)].any():
                    break
                extent[axis][1] += 1
        taken[tuple(slice(a, b) for a, b in extent)] = True
        boxes.append(tuple((a, b) for a, b in extent))
    return boxes


def decompose(origin: np.ndarray, size: np.ndarray, centers: np.ndarray, radii: np.ndarray,
              element_size: float) -> Layout:
    """The grid, hole boxes and plain blocks of a body (the module's steps 2-4).

    The holes must have passed :func:`check_holes`.
    """
    dim = len(origin)
    boxes = _hole_boxes(origin, size, centers, radii, element_size)
    coordinates, counts = [], []
    index = np.empty(boxes.shape, dtype=np.intp)
    for axis in range(dim):
        ends = np.array([origin[axis], origin[axis] + size[axis]])
        values = np.concatenate([ends, boxes[:, axis, 0], boxes[:, axis, 1]])
        fixed = np.zeros(len(values), dtype=bool)
        fixed[:2] = True
        # a face may move outwards freely (the boxes keep their order along the axis)
        # and inwards by up to half its margin
        extent_low = centers[:, axis] - radii[:, axis]
        extent_high = centers[:, axis] + radii[:, axis]
        floor = np.concatenate([ends, np.full(len(centers), -np.inf),
                                extent_high + 0.5 * (boxes[:, axis, 1] - extent_high)])
        ceiling = np.concatenate([ends, extent_low - 0.5 * (extent_low - boxes[:, axis, 0]),
                                  np.full(len(centers), np.inf)])
        merged = _snapped(values, fixed, floor, ceiling, SNAP * element_size)
        grid = np.unique(merged)
        coordinates.append(grid)
        counts.append(np.maximum(1, np.rint(np.diff(grid) / element_size)).astype(np.intp))
        h = len(centers)
        index[:, axis, 0] = np.searchsorted(grid, merged[2:2 + h])
        index[:, axis, 1] = np.searchsorted(grid, merged[2 + h:])
    free = np.ones(tuple(len(c) - 1 for c in coordinates), dtype=bool)
    for box in index:
        free[tuple(slice(a, b) for a, b in box)] = False
    blocks = np.array(_merge_free(free), dtype=np.intp).reshape(-1, dim, 2)
    return Layout(coordinates, counts, index, blocks)


def random_holes(size, count: int, radii=(0.2, 0.6), *, seed: int = 0, ellipses: bool = False,
                 tries: int = 20000) -> list[dict]:
    """Holes at random positions that keep the clearance, for tests and benchmarks.

    Parameters
    ----------
    size : (dim,) sequence of float
        The body, from the origin: a plate (2 numbers) or a block (3).
    count : int
        Holes wanted.
    radii : (2,) sequence of float
        Range of the radii (each semi-axis of an ellipse).
    seed : int
        Seed of the generator: the same seed, the same holes.
    ellipses : bool
        2D only: ellipses with independent semi-axes instead of circles.
    tries : int
        Random centres tried in all before giving up.

    Returns
    -------
    list of dict
        ``{"center": [...], "radius": r}`` (or ``"radii"``), as many as fitted
        (fewer than `count` when the body is too small for them).
    """
    rng = np.random.default_rng(seed)
    size = np.asarray(size, dtype=float)
    dim = len(size)
    centers, semi = np.empty((0, dim)), np.empty((0, dim))
    low, high = radii
    for _ in range(tries):
        if len(centers) == count:
            break
        r = rng.uniform(low, high, dim if ellipses else 1) * np.ones(dim)
        c = rng.uniform(0.0, 1.0, dim) * size
        smaller = CLEARANCE * r.min()
        if ((c - r < smaller) | (size - c - r < smaller)).any():
            continue
        if len(centers):
            gaps = (np.abs(centers - c) - semi - r).max(axis=1)
            if (gaps < CLEARANCE * np.minimum(semi.min(axis=1), r.min())).any():
                continue
        centers, semi = np.vstack([centers, c]), np.vstack([semi, r])
    if ellipses:
        return [{"center": c.tolist(), "radii": r.tolist()} for c, r in zip(centers, semi,
                                                                            strict=True)]
    return [{"center": c.tolist(), "radius": float(r[0])} for c, r in zip(centers, semi,
                                                                          strict=True)]
