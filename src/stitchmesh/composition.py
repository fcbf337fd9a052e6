"""The stitching engine: p parts in one pass (Theorem 3), Ω = (((Ω1 ∪ Ω2) ∪ Ω3) ∪ ...).

:func:`compose` stitches every part onto the union of those before it, all at
once: one search over the boundary nodes of every part finds every
coincidence, and the nodes are numbered as Theorem 2's rule applied part after
part numbers them (a node takes the number of its earliest coincident node;
the others get consecutive new numbers in the order of the parts and of their
nodes). :class:`Stack` holds the parts stacked in one set of arrays; the checks
of every step (eps, non-conforming interfaces, overlaps, hinges) are functions
of it, in :mod:`stitchmesh.composition_checks`. :func:`~stitchmesh.stitch.stitch`
is the two-part case (a Stack of two parts, worded as stitching two parts).
:class:`CompositionReport` is the per-step record, the columns of the paper's
Table 1.
"""

from __future__ import annotations

import json
import warnings
from collections.abc import Iterable
from dataclasses import dataclass, field, fields

import numpy as np

from . import composition_checks as checks
from . import geometry
from .cells import cell_type_info, facet_keys, local_facet_numbers
from .checks import optional_eps
from .composition_checks import StepFailure
from .composition_inside import check_cells_inside, check_inside
from .errors import CompositionError, ParameterError, ParameterTypeError
from .mesh import Boundary, Mesh, mesh_argument
from .named_sets import merge_named_sets
from .tolerances import STITCH_EPS_RELATIVE, TOUCH_RELATIVE

__all__ = [
    "CompositionReport",
    "CompositionStep",
    "Stack",
    "compose",
    "incompatible",
    "part_boundary",
    "part_label",
    "shortest_boundary_edge",
]


def part_label(mesh: Mesh, fallback: str) -> str:
    """How stitching names a part in messages: its name quoted, or `fallback`."""
    return repr(mesh.name) if mesh.name else fallback


def part_boundary(mesh: Mesh):
    """The boundary that stitching matches: facets (f, k), owner cells (f,), nodes (b,).

    The mesh's :class:`~stitchmesh.mesh.Boundary` record; for line cells
    (frames) every node, each its own facet (k = 1, owner 0).
    """
    if cell_type_info(mesh.cell_type).dim == 1:
        # Frames: bars may be joined at any node; a node is its own facet.
        nodes = np.arange(mesh.n)
        return nodes[:, None], np.zeros(mesh.n, dtype=np.intp), nodes
    boundary = mesh.boundary
    return boundary.facets, boundary.owners, boundary.nodes


def _edge_rows(info, cells, facets):
    """The rows whose segments are a part's boundary edges: (rows, segments)."""
    if info.dim == 1:  # frames: the cell edges themselves
        return cells, info.segments
    return facets, info.facet_segments


def _stacked(pieces, shifts: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """The k integer arrays `pieces` ((n_i, ...) each) one after another, piece i plus
    ``shifts[i]``; `counts` (k,) are the n_i. Copies of one array (the parts of a
    pattern share their cells and boundary) are shifted all at once."""
    first = pieces[0]
    if all(piece is first for piece in pieces):
        shape = (-1,) + (1,) * first.ndim
        return (first[None] + shifts.reshape(shape)).reshape((-1, *first.shape[1:]))
    stacked = np.concatenate(pieces)
    stacked += np.repeat(shifts, counts).reshape((-1,) + (1,) * (first.ndim - 1))
    return stacked


def shortest_boundary_edge(mesh: Mesh) -> float:
    """The shortest edge of `mesh`'s boundary facets (of its cells, for frames).

    Edges are measured between consecutive nodes (halves of the edges of cells
    with mid nodes).
    """
    rows, segments = _edge_rows(cell_type_info(mesh.cell_type), mesh.cells,
                                part_boundary(mesh)[0])
    shortest, _ = geometry.segment_range(mesh.points, rows, segments)
    return float(np.sqrt(shortest.min()))


def incompatible(first: Mesh, first_label: str, part: Mesh) -> ParameterError | None:
    """Why `part` cannot be stitched to `first` (named `first_label`), or None.

    Parts must have the same cell type and space dimension.
    """
    if part.cell_type == first.cell_type and part.dim == first.dim:
        return None
    info_a, info_b = cell_type_info(first.cell_type), cell_type_info(part.cell_type)
    hint = ""
    if info_a.linear == info_b.linear and first.cell_type != part.cell_type:
        hint = (" (the interface would mix element orders or serendipity and Lagrange "
                "cells; build both parts with the same order= and serendipity=)")
    return ParameterError(
        f"cannot stitch {first_label} ({first.cell_type}, dim {first.dim}) to "
        f"{part_label(part, 'the second part')} ({part.cell_type}, dim {part.dim}): "
        f"parts must have the same cell type and space dimension{hint}"
    )


@dataclass(frozen=True)
class CompositionStep:
    """One row of the composition report (the columns of the paper's Table 1)."""

    subarea: str
    elements: int
    nodes: int
    stitched: int
    new_nodes: int
    total_nodes: int
    total_elements: int


@dataclass(frozen=True)
class CompositionReport:
    """The per-step record of :func:`compose`."""

    steps: list[CompositionStep] = field(default_factory=list)

    @property
    def n(self) -> int:
        """Nodes of the composed mesh."""
        return self.steps[-1].total_nodes if self.steps else 0

    @property
    def m(self) -> int:
        """Cells of the composed mesh."""
        return self.steps[-1].total_elements if self.steps else 0

    def to_dict(self) -> dict:
        """A JSON-ready dictionary: ``steps`` (list of rows), ``n``, ``m``."""
        # not dataclasses.asdict: it deep-copies, 10x slower (0.7 s for 32,000 steps)
        names = [column.name for column in fields(CompositionStep)]
        return {"steps": [{name: getattr(s, name) for name in names} for s in self.steps],
                "n": self.n, "m": self.m}

    def to_json(self, **kwargs) -> str:
        """The report as a JSON string (`kwargs` go to :func:`json.dumps`)."""
        return json.dumps(self.to_dict(), **kwargs)

    def table(self) -> str:
        """The report as a plain-text table like the paper's Table 1, with a total row."""
        header = ("No", "subarea", "elements", "nodes", "stitched", "new nodes", "total nodes")
        rows = [
            (str(k), s.subarea, str(s.elements), str(s.nodes),
             str(s.stitched) if k > 1 else "-", str(s.new_nodes), str(s.total_nodes))
            for k, s in enumerate(self.steps, start=1)
        ]
        rows.append(("total", "", str(sum(s.elements for s in self.steps)),
                     str(sum(s.nodes for s in self.steps)),
                     str(sum(s.stitched for s in self.steps)), str(self.n), str(self.n)))
        widths = [max(len(r[c]) for r in [header, *rows]) for c in range(len(header))]
        lines = ["  ".join(h.rjust(w) if c != 1 else h.ljust(w)
                           for c, (h, w) in enumerate(zip(row, widths, strict=True)))
                 for row in [header, *rows]]
        lines.insert(1, "  ".join("-" * w for w in widths))
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.table()


def compose(parts, eps: float | None = None, name: str | None = None, progress=None):
    """Stitch p parts in order (Theorem 3): Ω = (((Ω1 ∪ Ω2) ∪ Ω3) ∪ ...).

    All parts are stitched in one pass: one KD-tree over the boundary nodes of
    every part finds every coincidence, and the nodes are numbered as the
    paper's rule applied part after part numbers them: a node takes the number
    of its earliest coincident node, the others get consecutive new numbers in
    the order of the parts and of their nodes. The checks of :func:`~stitchmesh.stitch.stitch`
    (eps, non-conforming interfaces, overlaps, hinges) run for every step on
    the parts that come near each other only.

    Parameters
    ----------
    parts : sequence of Mesh
        The subareas, in the order of stitching; each is stitched onto the
        union of those before it.
    eps : float, optional
        Coincidence radius for every step. Default: ``STITCH_EPS_RELATIVE``
        times the shortest boundary edge of the parts up to and including the
        one being added.
    name : str, optional
        Name of the result (default: the parts' names joined by ``+``).
    progress : object with ``update(n)``, optional
        Told of the parts done (e.g. a ``tqdm`` bar of ``len(parts)``).

    Returns
    -------
    mesh : Mesh
    report : CompositionReport
        One row per part: its elements and nodes, the stitched nodes q, the
        new nodes n_i - q and the running totals.

    Raises
    ------
    CompositionError
        Naming the subarea being added (its number from 1 and its name) and,
        for a non-conforming interface or an overlap, the earlier subareas
        involved; ``step``, ``touched`` and ``cause`` say the same for code.
        The first step that fails is reported, with the error that
        :func:`stitch` would raise first at that step.

    Warns
    -----
    DisconnectedWarning
        For a part that shares no node with those before it.
    HingeWarning
        For a part that shares nodes but no facet with those before it.
    """
    if isinstance(parts, str | bytes) or not isinstance(parts, Iterable):
        raise ParameterTypeError(f"expected a sequence of meshes, got {type(parts).__name__}",
                                 field="parts")
    parts = list(parts)
    for k, part in enumerate(parts):
        if not isinstance(part, Mesh):
            mesh_argument(part, f"parts[{k}]")  # raises, naming it
    if not parts:
        raise ParameterError("expected at least one mesh, got none", field="parts")
    eps = optional_eps(eps)
    labels = [p.name or f"part {k}" for k, p in enumerate(parts, start=1)]
    final_name = name if name is not None else "+".join(p.name for p in parts if p.name)
    stack = None
    try:
        stack = Stack(parts, labels, eps)
        mesh, steps = stack.run(progress, final_name)
    except StepFailure as failure:
        if stack is not None:
            stack.warn(failure.step)
        raise failure.error from None
    stack.warn(len(parts))
    return mesh, CompositionReport(steps)


class Stack:
    """The parts of :func:`compose`, stacked: every node, cell and boundary facet of
    every part in one array, part after part (a part's "stacked" node i is
    ``node_offset[part] + i``).

    Attributes
    ----------
    parts : list of Mesh
    labels : list of str
        The parts' names in messages (``"part K"`` for a part without a name).
    k : int
        Number of parts.
    info : CellType
        The parts' cell type.
    frame : bool
        Line cells: every node is a joint.
    node_offset, cell_offset, facet_offset : (k + 1,) int ndarrays
        Where each part's nodes, cells and boundary facets start.
    points : (N, dim) float ndarray
        Every part's nodes, part after part.
    cells : (M, nu) int ndarray
        Every part's cells, in stacked node numbers.
    facets : (F, nf) int ndarray
        Every part's boundary facets (:func:`~stitchmesh.stitch.part_boundary`),
        in stacked node numbers; `owners` (F,) their cells, `facet_part` (F,)
        their parts.
    bnodes : (B,) int ndarray
        Every part's boundary nodes (stacked numbers); `bnode_part` (B,) their parts.
    side_bound : (F,) float ndarray
        At least the longest side of each boundary facet (twice its longest
        piece between nodes for cells with mid nodes).
    shortest, longest : (k,) float ndarrays
        Each part's shortest and longest boundary edge (cell edge for frames).
    eps : (k,) float ndarray
        The coincidence radius of each step (step 0 unused).
    lower, upper : (k, dim) float ndarrays
        Each part's box.
    near_lower, near_upper : (k, dim) float ndarrays
        The search box of each step, as :func:`~stitchmesh.stitch.find_coincident_nodes`
        draws it: the overlap of the added part's box and the union's, padded.
    warnings : list of (step, category, warning)
        The warnings of the steps found so far.
    pairwise : bool
        Two parts stitched by :func:`~stitchmesh.stitch.stitch`: warnings are
        worded as for two parts, not as steps of a composition.

    Raises
    ------
    StepFailure
        For the first part whose cell type or space dimension differs from the
        first part's.
    """

    def __init__(self, parts, labels, eps: float | None, pairwise: bool = False):
        self.parts, self.labels, self.pairwise = parts, labels, pairwise
        self.k = k = len(parts)
        self.warnings: list = []  # (step, category, message)
        first = parts[0]
        kinds = [(p.cell_type, p.dim) for p in parts]
        if kinds.count(kinds[0]) < k:
            step = next(i for i, kind in enumerate(kinds) if kind != kinds[0])
            # the union of the parts before a step is unnamed after the first step
            error = incompatible(first, self.union_label(step, "the first part"), parts[step])
            raise self.failure(step, f"{self.subject(step)}: {error}", (), error)
        self.info = info = cell_type_info(first.cell_type)
        self.frame = info.dim == 1
        n = np.array([p.n for p in parts])
        m = np.array([p.m for p in parts])
        self.node_offset = np.concatenate([[0], np.cumsum(n)])
        self.cell_offset = np.concatenate([[0], np.cumsum(m)])
        self.points = np.concatenate([p.points for p in parts])
        self.cells = _stacked([p.cells for p in parts], self.node_offset[:-1], m)
        facets, owners, nodes = zip(*map(part_boundary, parts), strict=True)
        counts = np.fromiter(map(len, facets), dtype=np.intp, count=k)
        self.facet_offset = np.concatenate([[0], np.cumsum(counts)])
        self.facets = _stacked(facets, self.node_offset[:-1], counts)
        self.owners = _stacked(owners, self.cell_offset[:-1], counts)
        self.facet_part = np.repeat(np.arange(k), counts)
        node_counts = np.fromiter(map(len, nodes), dtype=np.intp, count=k)
        self.bnodes = _stacked(nodes, self.node_offset[:-1], node_counts)
        self.bnode_part = np.repeat(np.arange(k), node_counts)
        # Shortest and longest boundary edge of each part (of the cells, for frames).
        rows, segments = _edge_rows(info, self.cells, self.facets)
        row_offset = self.cell_offset if self.frame else self.facet_offset
        shortest, longest = geometry.segment_range(self.points, rows, segments)
        # a bound on each facet's longest side (of a side through a mid node: two pieces)
        self.side_bound = info.order * np.sqrt(longest)
        self.shortest = np.sqrt(np.minimum.reduceat(shortest, row_offset[:-1]))
        self.longest = np.sqrt(np.maximum.reduceat(longest, row_offset[:-1]))
        if eps is None:
            self.eps = STITCH_EPS_RELATIVE * np.minimum.accumulate(self.shortest)
        else:
            self.eps = np.full(k, float(eps))
        # Each part's box, and the box of the union of the parts before it.
        self.lower = np.minimum.reduceat(self.points, self.node_offset[:-1], axis=0)
        self.upper = np.maximum.reduceat(self.points, self.node_offset[:-1], axis=0)
        union_lower = np.minimum.accumulate(self.lower, axis=0)
        union_upper = np.maximum.accumulate(self.upper, axis=0)
        union_longest = np.maximum.accumulate(self.longest)
        pad = np.maximum(self.eps, TOUCH_RELATIVE * union_longest)[1:, None]
        # the search box of each step (of find_coincident_nodes), step 0 unused
        self.near_lower = np.concatenate([self.lower[:1],
                                          np.maximum(union_lower[:-1], self.lower[1:]) - pad])
        self.near_upper = np.concatenate([self.upper[:1],
                                          np.minimum(union_upper[:-1], self.upper[1:]) + pad])

    # -- how the steps' parts are named ---------------------------------------------------
    def subject(self, step: int) -> str:
        """The part added at `step`, as messages name it: ``subarea N 'name'``."""
        return f"subarea {step + 1} {self.labels[step]!r}"

    def failure(self, step, message, touched, cause) -> StepFailure:
        """Step `step` failed: a CompositionError naming it and the parts `touched`."""
        return StepFailure(step, CompositionError(message, step, tuple(touched), cause))

    def union_label(self, step: int, fallback: str = "first part") -> str:
        """How :func:`~stitchmesh.stitch.stitch` names the union of the parts before `step`
        (`fallback` when it has no name)."""
        return part_label(self.parts[0], fallback) if step == 1 else fallback

    def labels_of(self, owner: int, step: int) -> str:
        """How :func:`~stitchmesh.stitch.stitch` names part `owner` at `step` (the
        union's parts unnamed)."""
        if owner == step:
            return part_label(self.parts[owner], "second part")
        return self.union_label(step)

    def part_of_cells(self, cells) -> np.ndarray:
        """The part of each stacked cell number."""
        return np.searchsorted(self.cell_offset, cells, side="right") - 1

    def warn(self, before: int, stacklevel: int = 3) -> None:
        """Emit the warnings of the steps before `before`, in order, pointing at the
        caller's caller (`stacklevel` 3: the code that called compose or stitch)."""
        for step, category, message in self.warnings:
            if step < before:
                warnings.warn(message, category, stacklevel=stacklevel)

    # -- the pass ---------------------------------------------------------------------------
    def check(self, tick=None, glue_checked: bool = True):
        """Number the nodes, glue the facets and run every step's checks.

        Returns ``numbers`` (N,) and ``new`` (N,) bool over the stacked nodes,
        the facets in the result's numbers, each facet's glued partner (or -1)
        and each step's shared nodes q (k,); records the steps' warnings.
        Raises StepFailure for the first step that fails: at a step, an eps
        failure first, then in the order of :mod:`~stitchmesh.composition_checks`
        (`glue_checked` False: not the overlaps among glued facets, nor the cells of
        one part inside another: :func:`~stitchmesh.stitch.join` checks those).
        """
        k = self.k
        numbers, new, eps_failure = self.number()
        # an eps failure comes before the other failures of its step
        failures = [] if eps_failure is None else [(eps_failure.step, -1, eps_failure)]
        if tick:
            tick(k // 3)
        facets, glued_to, glue_failures = self.glue(numbers)
        if glue_checked:
            failures += glue_failures
        if k > 1 and not self.frame:
            failures += checks.check_touching(self, numbers, new, glued_to)
            if self.info.dim == self.points.shape[1]:
                failures += check_inside(self, numbers, new)
                if glue_checked:
                    failures += check_cells_inside(self)
        if tick:
            tick(k // 3)
        q = np.bincount(self.bnode_part[~new[self.bnodes]], minlength=k)
        self.warnings += checks.step_warnings(self, q, glued_to, numbers)
        if failures:
            raise min(failures, key=lambda f: (f[0], f[1]))[2]
        return numbers, new, facets, glued_to, q

    def run(self, progress, name: str = ""):
        """Number, check and join; return the mesh (named `name`) and the report's steps.

        Raises StepFailure for the first step that fails.
        """
        tick = (lambda count: progress.update(count)) if progress is not None else None
        k = self.k
        numbers, new, facets, glued_to, q = self.check(tick)
        mesh = self.assemble(numbers, new, facets, glued_to, name)
        if tick:
            tick(k - 2 * (k // 3))
        n = np.diff(self.node_offset)
        columns = (np.diff(self.cell_offset), n, q, n - q, np.cumsum(n - q), self.cell_offset[1:])
        rows = zip(self.labels[:k], *(c.tolist() for c in columns), strict=True)
        steps = [CompositionStep(*row) for row in rows]
        return mesh, steps

    def number(self):
        """Every node's number in the result, which nodes are new, and the first eps failure.

        Returns ``numbers`` (N,) and ``new`` (N,) bool over the stacked nodes, and
        a StepFailure or None.
        """
        k, part = self.k, self.bnode_part
        total = len(self.points)
        new = np.ones(total, dtype=bool)
        if k == 1:
            return np.arange(total), new, None
        bpoints = self.points[self.bnodes]
        largest = float(self.eps[1:].max())
        searched = self.searched(bpoints)
        if len(searched) == len(bpoints):  # every node (touching parts): no gathers
            pairs = geometry.close_pairs(bpoints, largest, ordered=False)
        else:
            pairs = searched[geometry.close_pairs(bpoints[searched], largest, ordered=False)]
        low, high = pairs[:, 0], pairs[:, 1]  # low < high: low's part comes first
        if (self.eps[1:] < largest).any():  # the pairs are within the largest eps only
            step = np.maximum(part[high], 1)
            distance = np.abs(bpoints[low] - bpoints[high]).max(axis=1)
            kept = distance < self.eps[step]
            low, high = low[kept], high[kept]
        other = part[low] != part[high]
        # each boundary node's earliest coincident node (itself if none)
        first = np.arange(len(self.bnodes))
        np.minimum.at(first, high[other], low[other])
        chained = False  # some node's earliest coincident node is not its own partner
        while True:
            further = first[first]
            if np.array_equal(further, first):
                break
            first, chained = further, True
        joined = np.flatnonzero(first != np.arange(len(first)))
        new[self.bnodes[joined]] = False
        numbers = np.empty(total, dtype=np.intp)
        numbers[new] = np.arange(int(new.sum()))
        numbers[self.bnodes[joined]] = numbers[self.bnodes[first[joined]]]
        failure = checks.eps_failure(self, low, high, other, first, joined,
                                     numbers[self.bnodes], chained)
        return numbers, new, failure

    def searched(self, bpoints) -> np.ndarray:
        """The boundary nodes (rows of `bnodes`) that some step's search box holds.

        A node takes part in the step of its own part (in that step's box) and
        in later steps (in the box around their boxes), as stitching part after
        part would search it; returns their rows, increasing.
        """
        part = self.bnode_part
        # the box around the search boxes of the steps after each part's
        after_lower = np.minimum.accumulate(self.near_lower[::-1], axis=0)[::-1]
        after_upper = np.maximum.accumulate(self.near_upper[::-1], axis=0)[::-1]
        after_lower = np.concatenate([after_lower[1:], np.full((1, bpoints.shape[1]), np.inf)])
        after_upper = np.concatenate([after_upper[1:], np.full((1, bpoints.shape[1]), -np.inf)])
        # parts whose box lies in the box after them: every node searched, none tested
        whole = ((self.lower >= after_lower) & (self.upper <= after_upper)).all(axis=1)
        tested = np.flatnonzero(~whole[part])
        points, part = bpoints[tested], part[tested]
        own = ((points >= self.near_lower[part]) & (points <= self.near_upper[part])).all(axis=1)
        own &= part > 0
        later = ((points >= after_lower[part]) & (points <= after_upper[part])).all(axis=1)
        kept = np.ones(len(bpoints), dtype=bool)
        kept[tested] = own | later
        return np.flatnonzero(kept)

    def glue(self, numbers):
        """The facets in the result's numbers, each one's glued partner (or -1), and the
        overlaps found among the glued facets (:func:`.composition_checks.glue_failures`)
        and between unglued facets and earlier parts' cells
        (:func:`.composition_checks.interior_failures`)."""
        glued_to = np.full(len(self.facets), -1, dtype=np.intp)
        if self.frame:
            return None, glued_to, []
        corners = self.info.facet_corners
        facets = numbers[self.facets]
        keys = facet_keys(facets[:, :corners], int(numbers.max()) + 1)
        order = np.argsort(keys)
        ordered = keys[order]
        same = ordered[1:] == ordered[:-1]
        if (same[1:] & same[:-1]).any():  # three facets alike (an overlap): in facet order
            order = np.argsort(keys, kind="stable")
            same = keys[order][1:] == keys[order][:-1]
        first, second = order[:-1][same], order[1:][same]
        first, second = np.minimum(first, second), np.maximum(first, second)
        glued_to[first] = second
        glued_to[second] = first
        failures = checks.glue_failures(self, facets, first, second, order, same)
        return facets, glued_to, failures + checks.interior_failures(self, numbers, facets,
                                                                     glued_to)

    def local_facets(self) -> np.ndarray:
        """The local number of each stacked boundary facet in its owner cell: (F,) ints.

        Found once per distinct part boundary (the copies of a pattern share theirs).
        """
        found: dict = {}
        pieces = []
        for part in self.parts:
            boundary = part.boundary
            key = (id(boundary.facets), id(part.cells))
            local = found.get(key)
            if local is None:
                local = found[key] = local_facet_numbers(part.cells, part.cell_type,
                                                         boundary.facets, boundary.owners)
            pieces.append(local)
        return np.concatenate(pieces)

    def assemble(self, numbers, new, facets, glued_to, name: str = "") -> Mesh:
        """The composed mesh: new nodes in order, cells renumbered, sets merged."""
        points = self.points[new]
        cells = numbers[self.cells]
        boundary = None
        if not self.frame:
            unglued = glued_to < 0
            boundary = Boundary.of(np.ascontiguousarray(facets[unglued]), self.owners[unglued],
                                   len(points))
        local = None
        if boundary is not None and any(part.facet_sets for part in self.parts):
            local = self.local_facets()[unglued]
        node_sets, cell_sets, facet_sets = merge_named_sets(
            self.parts, numbers, self.node_offset, self.cell_offset, cells, boundary, local)
        return Mesh.from_trusted(points, cells, self.parts[0].cell_type, node_sets, cell_sets, name,
                                 boundary, facet_sets, frozen_sets=True)
