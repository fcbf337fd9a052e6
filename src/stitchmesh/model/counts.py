"""The counts of matched divisions: classes of glued sides, their equations, the solution.

Every (subarea, division) pair is a :class:`Variable`. Glued sides of one
division unite their classes (:class:`Classes`); sums and shared stretches
give linear :class:`Equation` s between classes, eliminated by
:func:`solve_counts`, which then picks integers ``>= 1`` nearest the targets
(least squares, refined by a local search). Conflicts are
:class:`~stitchmesh.errors.DivisionConflictError` naming both sides.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..errors import DivisionConflictError
from .parse import Model, Subarea
from .sides import Chain, collinear_pairs, straight_uniform

__all__ = ["FRACTION_RELATIVE", "MAX_DENOMINATOR", "Classes", "Equation", "Variable",
           "conflict", "conflict_error", "count_text", "equation_terms", "field_name",
           "overlap_equations", "overlapping_sides", "side_text", "slot_table",
           "solve_counts", "target_size"]


@dataclass
class Variable:
    subarea: int           # index in model.subareas
    slot: tuple[str, int | None]
    name: str
    fixed: int | None      # the given count, or None
    size: float | None     # the element size it is chosen from
    factor: int = 1        # the table's count is factor * the variable


def slot_table(subarea: Subarea, param: str) -> Subarea:
    return subarea.section if param.startswith("section.") else subarea


def field_name(subarea: Subarea, slot) -> str:
    param, index = slot
    return f"{subarea.path}.{param}" + ("" if index is None else f"[{index + 1}]")


class Classes:
    """Union-find over the variables, keeping each class's given count and its source."""

    def __init__(self, variables: list[Variable]):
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


@dataclass(frozen=True)
class Equation:
    """``sum(coefficient * value of column) = 0`` between the counts of two sides."""

    terms: Mapping[int, int]
    a: Chain
    b: Chain
    text: str


def equation_terms(cls: np.ndarray, plus, minus) -> dict[int, int]:
    terms: dict[int, int] = {}
    for gids, sign in ((plus, 1), (minus, -1)):
        for g in gids:
            terms[int(cls[g])] = terms.get(int(cls[g]), 0) + sign
    return {k: v for k, v in terms.items() if v}


def overlapping_sides(model: Model, variables, chains: list[Chain], glued):
    """Straight sides of different subareas that run along parts of each other.

    Yields ``(a, b, (s_a, e_a), (s_b, e_b))``: the shared stretch as fractions
    of each side's length from its first end.
    """
    shape = [straight_uniform(c) for c in chains]
    straight = [i for i, (s, _) in enumerate(shape) if s]
    if len(straight) < 2:
        return
    same = {tuple(p) for p in glued}
    starts = np.array([chains[i].ends[0] for i in straight])
    ends = np.array([chains[i].ends[1] for i in straight])
    lengths = np.array([chains[i].length for i in straight])
    units = (ends - starts) / lengths[:, None]
    owner = np.array([(chains[i].subarea, chains[i].part) for i in straight])
    pairs = collinear_pairs(chains, straight, starts, ends, lengths, units, owner, model.eps)
    for p, q, low, high in pairs:
        i, j = straight[p], straight[q]
        if (i, j) in same or (j, i) in same:
            continue
        a, b = chains[i], chains[j]
        if all(variables[g].fixed is not None for g in (*a.counts, *b.counts)):
            continue  # both given: stitching checks them
        for index, chain in ((i, a), (j, b)):
            if not shape[index][1] or len(chain.counts) != 1:
                raise conflict_error(
                    model, variables[chain.counts[0]], a, b,
                    f"{side_text(model, a)} runs along part of {side_text(model, b)}: "
                    f"matched divisions can put their nodes together only on straight, "
                    f"uniformly divided sides of one division, and {side_text(model, chain)} "
                    "is not one (a grading or a sum of divisions); give their divisions, or "
                    "let the sides meet end to end")
        s_a, e_a = low / lengths[p], high / lengths[p]
        point_s = starts[p] + low * units[p]
        point_e = starts[p] + high * units[p]
        along_b = sorted(float((x - starts[q]) @ units[q]) / lengths[q]
                         for x in (point_s, point_e))
        yield a, b, (float(s_a), float(e_a)), tuple(along_b)


FRACTION_RELATIVE = 1e-9
"""How close (as a fraction of a side's length) the end of another side must
lie to a fraction p/q of it: the end points come from the same numbers, so
they agree to rounding."""


MAX_DENOMINATOR = 64
"""Where a side runs along part of another, its ends must fall on nodes of the
other: at fractions p/q of its length with q at most this, its count then a
multiple of q."""


def overlap_equations(model: Model, variables, cls: np.ndarray, overlap, aux: int):
    """Equations that put the nodes of the shared stretch of two uniform sides together."""
    from fractions import Fraction  # here: builds with given divisions never need it

    a, b, stretch_a, stretch_b = overlap
    equations = []
    nodes = []
    for chain, (start, end) in ((a, b), stretch_a), ((b, a), stretch_b):
        own, other = chain
        fractions = []
        for value in (start, end):
            fraction = Fraction(value).limit_denominator(MAX_DENOMINATOR)
            if abs(float(fraction) - value) > FRACTION_RELATIVE:
                raise conflict_error(
                    model, variables[own.counts[0]], a, b,
                    f"{side_text(model, other)} ends at {value:.6g} of the length of "
                    f"{side_text(model, own)}, no fraction p/q with q <= {MAX_DENOMINATOR}: "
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
        equations.append(Equation({column: 1, aux: -denominator}, a, b,
                                   f"{variables[own.counts[0]].name} = {denominator} k"))
        nodes.append((aux, span))
        aux += 1
    (ka, ma), (kb, mb) = nodes
    terms: dict[int, int] = {}
    terms[ka] = terms.get(ka, 0) + ma
    terms[kb] = terms.get(kb, 0) - mb
    text = (f"the elements of {count_text(variables, a)} and {count_text(variables, b)} "
            "along their shared stretch")
    equations.append(Equation({k: v for k, v in terms.items() if v}, a, b, text))
    return equations, aux


def target_size(chain: Chain, variables: list[Variable]) -> float | None:
    """The element size `chain` aims at: that of its first count left to a size; None when
    it sets no target (it follows other sides, or all its counts are given)."""
    if not chain.side.target:
        return None
    return next((variables[g].size for g in chain.counts
                 if variables[g].fixed is None and variables[g].size is not None), None)


def solve_counts(model: Model, variables: list[Variable], cls: np.ndarray, fixed: np.ndarray,
           free: np.ndarray, aux: int, equations: list[Equation],
           chains: list[Chain]) -> np.ndarray:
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
        size = target_size(chain, variables)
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


def _unmet(model: Model, variables, equation: Equation, why: str) -> DivisionConflictError:
    a, b = equation.a, equation.b
    detail = (f"{side_text(model, a)} meets {side_text(model, b)}, so their nodes must "
              f"coincide: {equation.text}, but {why}; change the divisions, or leave them "
              "out and give an element_size")
    return conflict_error(model, variables[a.counts[0]], a, b, detail)


def count_text(variables: list[Variable], chain: Chain) -> str:
    names = [variables[g].name if variables[g].fixed is None
             else f"{variables[g].name} = {variables[g].fixed}" for g in chain.counts]
    return " + ".join(names)


def side_text(model: Model, chain: Chain) -> str:
    subarea = model.subareas[chain.subarea]
    piece = f" (piece {chain.piece})" if chain.piece > 1 else ""
    copy = f" copy {chain.part + 1}" if getattr(subarea, "pattern", None) is not None else ""
    return f"side {chain.side.label!r}{piece} of {subarea.path}{copy} ({subarea.name!r})"


def conflict(model: Model, variables, a: Chain, b: Chain, clash) -> DivisionConflictError:
    (_, source_a), (_, source_b) = clash
    fields = []
    for gid in (source_a, source_b):
        v = variables[gid]
        fields.append(f"{field_name(model.subareas[v.subarea], v.slot)} = {v.fixed}")
    detail = (f"{side_text(model, a)} is glued to {side_text(model, b)}, so they need the "
              f"same number of elements, but the given divisions differ: {fields[0]} and "
              f"{fields[1]}; change one, or leave one out and give an element_size")
    return conflict_error(model, variables[source_a], a, b, detail)


def conflict_error(model: Model, variable: Variable, a: Chain, b: Chain,
                    detail: str) -> DivisionConflictError:
    subarea = model.subareas[variable.subarea]
    base = model.error(field_name(subarea, variable.slot), detail)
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
