"""Matched divisions: element counts chosen from a target element size, conforming everywhere.

A model may give ``element_size`` (in ``[model]``, or in a subarea table for
that subarea and its section) instead of ``divisions``. :func:`match_divisions`
then chooses every left-out count so that all shared sides conform, as
interval matching does:

1. Each subarea is meshed once at trial divisions (the given counts, the
   others :data:`TRIAL`), placed by its transforms. Its shape's
   :class:`~stitchmesh.shapes.spec.Layout` (declared with the shape,
   :data:`stitchmesh.shapes.SHAPES`) says which divisions run along which of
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

The sides of the trial meshes are :mod:`.sides`; the classes, equations and
the solution :mod:`.counts`. A new shape joins by declaring its layout beside its
function (:func:`stitchmesh.shapes.spec.layout` spells one in a line).
"""

from __future__ import annotations

import dataclasses
import inspect
import math
from collections.abc import Sequence
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from ..mesh import Mesh
from ..shapes.spec import Layout, Side
from .counts import (
    Classes,
    Equation,
    Variable,
    conflict,
    count_text,
    equation_terms,
    field_name,
    overlap_equations,
    overlapping_sides,
    slot_table,
    solve_counts,
    target_size,
)
from .meshing import subarea_parts
from .parse import Model, Subarea
from .sides import TRIAL, Chain, glued_pairs, side_chains
from .spec import SHAPES

__all__ = ["TRIAL", "ChosenDivision", "divisions_table", "match_divisions", "needs_matching",
           "subarea_layout"]

def subarea_layout(subarea: Subarea) -> Layout | None:
    """The layout of `subarea` (with its section's), or None if its shape has none."""
    entry = SHAPES[subarea.shape].layout
    if entry is None or isinstance(entry, Layout):
        return entry
    if subarea.section is not None:
        section = subarea_layout(subarea.section)
        return None if section is None else entry(subarea.params, section)
    return entry(subarea.params)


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


def _slot_value(subarea: Subarea, slot) -> int | None:
    param, index = slot
    table = slot_table(subarea, param)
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
    table = slot_table(subarea, param)
    key = param.removeprefix("section.")
    default = inspect.signature(SHAPES[table.shape].function).parameters[key].default
    if default is inspect.Parameter.empty:
        return None
    return int(default if index is None else default[index])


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


def _trial(model: Model, subarea: Subarea, variables: list[Variable], ids: list[int]
           ) -> tuple[Mesh, ...]:
    """The subarea's meshes (its pattern's copies) at trial divisions, with the shape's
    own node sets."""
    tables = {subarea.path: dict(subarea.params)}
    if subarea.section is not None:
        tables[subarea.section.path] = dict(subarea.section.params)
    for gid in ids:
        variable = variables[gid]
        if variable.fixed is not None:
            continue
        table = slot_table(subarea, variable.slot[0])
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
    variables: list[Variable] = []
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
            table = slot_table(subarea, slot[0])
            ids.append(len(variables))
            factor = lay.factor(len(ids) - 1)
            fixed = _slot_value(subarea, slot)
            if fixed is None and sizes[table.path] is None:
                fixed = _default(subarea, slot)
            if fixed is not None:
                fixed //= factor
            variables.append(Variable(k, slot, name, fixed,
                                       None if fixed is not None else sizes[table.path],
                                       factor))
        per_subarea.append(ids)
        layouts.append(lay)

    chains: list[Chain] = []
    for k, subarea in enumerate(model.subareas):
        if not layouts[k].names:
            continue
        for part, mesh in enumerate(_trial(model, subarea, variables, per_subarea[k])):
            chains += side_chains(mesh, k, subarea, layouts[k], per_subarea[k], variables, part)

    classes = Classes(variables)
    glued = glued_pairs(chains, model.eps)
    sums = []
    for i, j in glued:
        a, b = chains[i], chains[j]
        if len(a.counts) == 1 and len(b.counts) == 1:
            clash = classes.union(a.counts[0], b.counts[0])
            if clash is not None:
                raise conflict(model, variables, a, b, clash)
        else:
            sums.append((a, b))
    roots = sorted({classes.find(g) for g in range(len(variables))})
    column = {r: k for k, r in enumerate(roots)}
    cls = np.array([column[classes.find(g)] for g in range(len(variables))], dtype=np.intp)
    equations = [Equation(equation_terms(cls, a.counts, b.counts), a, b,
                           f"{count_text(variables, a)} = {count_text(variables, b)}")
                 for a, b in sums]
    aux = len(roots)
    for overlap in overlapping_sides(model, variables, chains, glued):
        new, aux = overlap_equations(model, variables, cls, overlap, aux)
        equations += new
    fixed = np.zeros(len(roots))
    free = np.ones(len(roots), dtype=bool)
    for r in roots:
        if classes.fixed[r] is not None:
            fixed[column[r]] = classes.fixed[r][0]
            free[column[r]] = False
    chains = chains + _length_terms(model, layouts, per_subarea)
    counts = solve_counts(model, variables, cls, fixed, free, aux, equations, chains)
    counts = _at_least(counts, cls, layouts, per_subarea, variables)
    return _filled(model, variables, counts), _report(model, variables, per_subarea, chains,
                                                      counts)


def _at_least(counts: np.ndarray, cls: np.ndarray, layouts: list[Layout],
              per_subarea: list[list[int]], variables: list[Variable]) -> np.ndarray:
    """`counts` with each class raised to the least count a shape accepts for one of its
    chosen divisions (:attr:`~stitchmesh.shapes.spec.Layout.minimums`)."""
    least = np.ones(int(cls.max(initial=-1)) + 1, dtype=int)
    for lay, ids in zip(layouts, per_subarea, strict=True):
        for index, count in lay.minimums.items():
            gid = ids[index]
            if variables[gid].fixed is None:
                least[cls[gid]] = max(least[cls[gid]], int(count))
    return np.maximum(counts, least[cls])


def _length_terms(model: Model, layouts: list[Layout], per_subarea: list[list[int]]
                  ) -> list[Chain]:
    """Targets of divisions along no named side (:attr:`Layout.lengths`), as chains
    that take part in the objective only."""
    terms = []
    nowhere = np.zeros((2, 1))
    for k, lay in enumerate(layouts):
        if lay.lengths is None:
            continue
        for index, length in lay.lengths(model.subareas[k].params).items():
            side = Side((lay.names[index],), (index,))
            terms.append(Chain(k, side, 1, (per_subarea[k][index],), nowhere, nowhere[0],
                                float(length), nowhere))
    return terms


def _filled(model: Model, variables: list[Variable], counts: np.ndarray) -> Model:
    """The model with the chosen counts written into the subareas' parameters."""
    tables: dict[str, dict] = {}
    for gid, v in enumerate(variables):
        if v.fixed is not None:
            continue
        subarea = model.subareas[v.subarea]
        table = slot_table(subarea, v.slot[0])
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


def _report(model: Model, variables: list[Variable], per_subarea: list[list[int]],
            chains: list[Chain], counts: np.ndarray) -> tuple[ChosenDivision, ...]:
    rows = []
    by_subarea: dict[int, list[Chain]] = {}
    for chain in chains:
        by_subarea.setdefault(chain.subarea, []).append(chain)
    for k, ids in enumerate(per_subarea):
        own = by_subarea.get(k, [])
        local = {g: j for j, g in enumerate(ids)}
        matrix, rhs = [], []
        for chain in own:
            size = target_size(chain, variables)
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
            rows.append(ChosenDivision(subarea.name, field_name(subarea, v.slot), v.name,
                                       float(alone[j]) * v.factor, count * v.factor,
                                       v.size * float(alone[j]) / count))
    return tuple(rows)
