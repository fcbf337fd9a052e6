"""The sides of trial meshes as chains of nodes, and which of them are one curve.

Matched divisions (:mod:`.divisions`) mesh each subarea at trial divisions and
read, from its shape's side layout, the chains of nodes along its named sides
(:func:`side_chains`). Two chains of different subareas are glued when their
ends coincide and their half-length points nearly do (:func:`glued_pairs`);
straight sides that run along parts of each other are found by
:func:`collinear_pairs`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from ..cells import cell_type_info
from ..mesh import Mesh
from ..shapes.spec import Layout, Side
from ..tolerances import SIDE_MATCH_RELATIVE, STITCH_EPS_RELATIVE
from .parse import Subarea

__all__ = ["TRIAL", "Chain", "collinear_pairs", "glued_pairs", "node_paths", "side_chains",
           "straight_uniform"]

TRIAL = 8
"""Trial count of every left-out division, for finding the sides."""


@dataclass(frozen=True, eq=False)
class Chain:
    subarea: int
    side: Side
    piece: int
    counts: tuple[int, ...]   # global variable ids
    ends: np.ndarray          # (2, dim)
    middle: np.ndarray        # (dim,) the point at half the length
    length: float
    points: np.ndarray        # (k, dim) its trial nodes in order
    part: int = 0             # the copy of a pattern


def side_chains(mesh: Mesh, subarea_index: int, subarea: Subarea, lay: Layout, ids: list[int],
                variables: Sequence, part: int = 0) -> list[Chain]:
    """The chains of `mesh` (a trial mesh of subarea `subarea_index`, copy `part`) along the
    sides of `lay`; `ids` are the subarea's variables (items of `variables`, each with the
    given count ``fixed`` or None), whose trial counts each chain must have."""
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
        for piece, nodes in enumerate(node_paths(along), start=1):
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
            out.append(Chain(subarea_index, side, piece,
                              tuple(ids[c] for c in side.counts),
                              points[[0, -1]], middle, float(cumulative[-1]), points,
                              part))
    return out


def node_paths(edges: np.ndarray) -> list[np.ndarray]:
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


def glued_pairs(chains: list[Chain], eps: float | None) -> list[tuple[int, int]]:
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


def straight_uniform(chain: Chain) -> tuple[bool, bool]:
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


def collinear_pairs(chains, straight, starts, ends, lengths, units, owner, eps):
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
