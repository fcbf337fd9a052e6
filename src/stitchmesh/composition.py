"""Composing p parts in one pass (Theorem 3): Ω = (((Ω1 ∪ Ω2) ∪ Ω3) ∪ ...).

:func:`compose` stitches every part onto the union of those before it, all at
once: one search over the boundary nodes of every part finds every
coincidence, and the nodes are numbered as Theorem 2's rule applied part after
part numbers them (a node takes the number of its earliest coincident node;
the others get consecutive new numbers in the order of the parts and of their
nodes). :class:`Stack` holds the parts stacked in one set of arrays; the checks
of every step (eps, non-conforming interfaces, overlaps, hinges) are in
:mod:`stitchmesh.composition_checks`. :class:`CompositionReport` is the per-step
record, the columns of the paper's Table 1.
"""

from __future__ import annotations

import json
import warnings
from collections.abc import Iterable
from dataclasses import asdict, dataclass, field

import numpy as np

from . import composition_checks as checks
from . import geometry
from .cells import cell_type_info
from .checks import mesh_argument, optional_eps
from .composition_checks import StepFailure
from .errors import CompositionError, ParameterError, ParameterTypeError
from .mesh import Boundary, Mesh
from .named_sets import merge_named_sets
from .stitch import check_compatible, part_boundary, part_label
from .tolerances import STITCH_EPS_RELATIVE, TOUCH_RELATIVE
from .topology import facet_keys

__all__ = ["CompositionReport", "CompositionStep", "Stack", "compose"]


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
        return {"steps": [asdict(s) for s in self.steps], "n": self.n, "m": self.m}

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
    plan = Stack(parts, labels, eps)
    try:
        mesh, steps = plan.run(progress, final_name)
    except StepFailure as failure:
        plan.warn(failure.step)
        raise failure.error from None
    plan.warn(len(parts))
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
    """

    def __init__(self, parts, labels, eps):
        self.parts, self.labels = parts, labels
        self.k = k = len(parts)
        self.warnings: list = []  # (step, category, message)
        self.given_eps = eps
        first = parts[0]
        for step, part in enumerate(parts[1:], start=1):
            if part.cell_type != first.cell_type or part.dim != first.dim:
                try:
                    union = Mesh._trusted(first.points, first.cells, first.cell_type,
                                          name=first.name if step == 1 else "")
                    check_compatible(union, part)
                except ValueError as error:
                    raise self.failure(step, f"{self.subject(step)}: {error}", (),
                                       error).error from None
        if eps is not None and not (np.isfinite(eps) and eps > 0):
            error = ParameterError(field="eps", value=eps, expected="a positive finite number")
            raise self.failure(1, f"{self.subject(1)}: {error}", (), error).error
        self.info = info = cell_type_info(first.cell_type)
        self.frame = info.dim == 1
        n = np.array([p.n for p in parts])
        m = np.array([p.m for p in parts])
        self.node_offset = np.concatenate([[0], np.cumsum(n)])
        self.cell_offset = np.concatenate([[0], np.cumsum(m)])
        self.points = np.concatenate([p.points for p in parts])
        self.cells = np.concatenate([p.cells for p in parts])
        self.cells += np.repeat(self.node_offset[:-1], m)[:, None]
        boundaries = [part_boundary(p) for p in parts]
        counts = np.array([len(b[0]) for b in boundaries])
        self.facet_offset = np.concatenate([[0], np.cumsum(counts)])
        self.facets = np.concatenate([b[0] for b in boundaries])
        self.facets += np.repeat(self.node_offset[:-1], counts)[:, None]
        self.owners = np.concatenate([b[1] for b in boundaries])
        self.owners += np.repeat(self.cell_offset[:-1], counts)
        self.facet_part = np.repeat(np.arange(k), counts)
        node_counts = np.array([len(b[2]) for b in boundaries])
        self.bnodes = np.concatenate([b[2] for b in boundaries])
        self.bnodes += np.repeat(self.node_offset[:-1], node_counts)
        self.bnode_part = np.repeat(np.arange(k), node_counts)
        # Shortest and longest boundary edge of each part (of the cells, for frames).
        if self.frame:
            rows, segments, row_offset = self.cells, info.segments, self.cell_offset
        else:
            rows, segments, row_offset = self.facets, info.facet_segments, self.facet_offset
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

    def union_label(self, step: int) -> str:
        """How :func:`~stitchmesh.stitch.stitch` names the union of the parts before `step`."""
        return part_label(self.parts[0], "first part") if step == 1 else "first part"

    def labels_of(self, owner: int, step: int) -> str:
        """How :func:`~stitchmesh.stitch.stitch` names part `owner` at `step` (the
        union's parts unnamed)."""
        if owner == step:
            return part_label(self.parts[owner], "second part")
        return self.union_label(step)

    def part_of_cells(self, cells) -> np.ndarray:
        """The part of each stacked cell number."""
        return np.searchsorted(self.cell_offset, cells, side="right") - 1

    def warn(self, before: int) -> None:
        """Emit the warnings of the steps before `before`, in order."""
        for step, category, message in self.warnings:
            if step < before:
                warnings.warn(message, category, stacklevel=3)

    # -- the pass ---------------------------------------------------------------------------
    def run(self, progress, name: str = ""):
        """Number, check and join; return the mesh (named `name`) and the report's steps.

        Raises StepFailure for the first step that fails.
        """
        tick = (lambda count: progress.update(count)) if progress is not None else None
        k = self.k
        numbers, new, eps_failure = self.number()
        if eps_failure is not None:
            # the steps before it must pass first; then the eps error is the first
            before = Stack(self.parts[: eps_failure.step], self.labels, self.given_eps)
            try:
                before.run(None)
            finally:
                self.warnings = before.warnings
            raise eps_failure
        if tick:
            tick(k // 3)
        facets, glued_to, failures = self.glue(numbers)
        if k > 1 and not self.frame:
            failures += checks.check_touching(self, numbers, new, glued_to)
            if self.info.dim == self.points.shape[1]:
                failures += checks.check_inside(self, numbers, new)
        if tick:
            tick(k // 3)
        q = np.bincount(self.bnode_part[~new[self.bnodes]], minlength=k)
        self.warnings += checks.step_warnings(self, q, glued_to)
        if failures:
            raise min(failures, key=lambda f: (f[0], f[1]))[2]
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
        pairs = geometry.close_pairs(bpoints, largest, ordered=False)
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

    def glue(self, numbers):
        """The facets in the result's numbers, each one's glued partner (or -1), and the
        overlaps found among the glued facets (:func:`.composition_checks.glue_failures`)."""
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
        return facets, glued_to, checks.glue_failures(self, facets, first, second, order, same)

    def assemble(self, numbers, new, facets, glued_to, name: str = "") -> Mesh:
        """The composed mesh: new nodes in order, cells renumbered, sets merged."""
        points = self.points[new]
        cells = numbers[self.cells]
        boundary = None
        if not self.frame:
            unglued = glued_to < 0
            boundary = Boundary.of(np.ascontiguousarray(facets[unglued]), self.owners[unglued],
                                   len(points))
        node_sets, cell_sets, facet_sets = merge_named_sets(
            self.parts, numbers, self.node_offset, self.cell_offset, cells, boundary)
        return Mesh._trusted(points, cells, self.parts[0].cell_type, node_sets, cell_sets, name,
                             boundary, facet_sets)
