"""Convergence studies: one quantity at refine = 1, 2, 4, ..., its order and extrapolation.

A study solves the same model with every subarea's divisions multiplied by
``K`` (:mod:`stitchmesh.model.refine`; the meshes are nested, each element
size halves when ``K`` doubles), reads one :class:`Quantity` from each
solution, and from the last three values ``f1, f2, f3`` (refinement ratio
``r``) estimates:

* the observed order ``p = log(|f2 - f1| / |f3 - f2|) / log r``;
* the Richardson-extrapolated value ``f∞ = f3 + (f3 - f2) / (r^p - 1)``;
* its uncertainty, Roache's grid convergence index of the finest mesh in
  absolute terms: ``1.25 |f3 - f2| / (r^p - 1)``.

When the differences change sign (oscillatory convergence) or do not shrink,
there is no order; the value of the finest mesh is reported with the largest
of the last two differences as its uncertainty. With a tolerance the study
goes on doubling ``K`` until the uncertainty is at most that fraction of
``|f∞|``; the size limit stops it before a level whose predicted node count
(``n`` times ``(K'/K)^d``) would exceed it.

Quantities (:meth:`Quantity.parse`):

=========================== ===================================================
``max_von_mises``           the largest nodal von Mises stress
``max_displacement``        the largest nodal displacement magnitude
``max_temperature``         the largest temperature (heat conduction)
``stress:SET``              the largest von Mises stress on the node set SET
``stress:SET:C``            stress component C (``xx``, ``yy``, ``zz``, ``xy``,
                            ``yz``, ``xz``) of largest magnitude on SET, signed
``reaction:SET``            the magnitude of the total support reaction on SET
``reaction:SET:C``          its component C (``x``, ``y``, ``z``)
=========================== ===================================================
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass

import numpy as np

from ..errors import ParameterError
from ..optional import require
from ..progress import silent
from .analysis import Solution
from .problem import ThermalMaterial
from .recovery import VOIGT

__all__ = [
    "QUANTITIES",
    "ConvergenceStudy",
    "Extrapolation",
    "Level",
    "Quantity",
    "convergence_figure",
    "convergence_study",
    "model_study",
    "richardson",
]

QUANTITIES = ("max_von_mises", "max_displacement", "max_temperature", "stress", "reaction")
"""The kinds of quantity a study follows (``stress`` and ``reaction`` name a node set)."""

SAFETY_FACTOR = 1.25
"""Roache's factor of safety of the grid convergence index with three grids."""

MAX_NODES = 250_000
"""Default size limit of a study: no level with more nodes (predicted) is solved."""

MAX_LEVELS = 6
"""With a tolerance, at most this many levels (refine up to 2^5 = 32)."""

_AXES = ("x", "y", "z")
_SET_KINDS = ("stress", "reaction")


# -- quantities -----------------------------------------------------------------------------
@dataclass(frozen=True)
class Quantity:
    """What a study follows.

    Attributes
    ----------
    kind : str
        One of :data:`QUANTITIES`.
    set : str or None
        The node set of ``stress`` and ``reaction``.
    component : str or None
        ``xx`` ... ``xz`` (stress), ``x``/``y``/``z`` (reaction), or None.
    """

    kind: str
    set: str | None = None
    component: str | None = None

    @classmethod
    def parse(cls, text: str) -> Quantity:
        """``max_von_mises``, ``stress:SET[:C]``, ``reaction:SET[:C]``, ... (see the module).

        Raises
        ------
        ParameterError
            Naming the field ``quantity`` and what was expected.
        """
        def fail(detail):
            raise ParameterError(f"{detail}, got {text!r}", field="quantity", value=text)

        if not isinstance(text, str) or not text:
            fail("expected a quantity name")
        kind, *rest = text.split(":")
        if kind not in QUANTITIES:
            fail(f"expected one of {', '.join(QUANTITIES)} (stress and reaction as "
                 f"stress:SET[:COMPONENT], reaction:SET[:COMPONENT])")
        if kind not in _SET_KINDS:
            if rest:
                fail(f"{kind} takes no node set")
            return cls(kind)
        if not rest or not rest[0] or len(rest) > 2:
            fail(f"expected {kind}:SET or {kind}:SET:COMPONENT")
        component = rest[1] if len(rest) == 2 else None
        allowed = VOIGT if kind == "stress" else _AXES
        if component is not None and component not in allowed:
            fail(f"expected a {kind} component among {', '.join(allowed)}")
        return cls(kind, rest[0], component)

    @property
    def label(self) -> str:
        """The quantity as :meth:`parse` reads it."""
        return ":".join(p for p in (self.kind, self.set, self.component) if p is not None)

    def check(self, mesh, kind: str) -> None:
        """Raise unless the quantity applies to `mesh` and a problem of `kind`.

        Raises
        ------
        ParameterError
            For a node set the mesh does not have, a quantity of the other
            kind of problem (``max_temperature`` of an elasticity solution),
            or a component the space dimension lacks.
        """
        heat = kind == "heat"
        if (heat and self.kind in ("max_von_mises", "max_displacement", "stress")) or (
                not heat and self.kind == "max_temperature"):
            raise ParameterError(f"{self.label!r} is not a quantity of a {kind} problem",
                                 field="quantity", value=self.label)
        if self.set is not None and self.set not in mesh.node_sets:
            raise ParameterError(f"unknown node set {self.set!r} (known: "
                                 f"{', '.join(sorted(mesh.node_sets)) or 'none'})",
                                 field="quantity", value=self.label)
        if (self.kind == "reaction" and self.component is not None
                and _AXES.index(self.component) >= mesh.dim):
            raise ParameterError(f"a {mesh.dim}D model has no component {self.component!r}",
                                 field="quantity", value=self.label)

    def of(self, solution: Solution) -> float:
        """The value of the quantity in `solution` (checked first, :meth:`check`)."""
        self.check(solution.mesh, solution.kind)
        heat = solution.kind == "heat"
        if self.kind == "max_von_mises":
            return float(solution.von_mises.max())
        if self.kind == "max_displacement":
            return float(np.linalg.norm(solution.displacement, axis=1).max())
        if self.kind == "max_temperature":
            return float(solution.temperature.max())
        sets = solution.mesh.node_sets
        nodes = np.asarray(sets[self.set])
        if self.kind == "stress":
            if self.component is None:
                return float(solution.von_mises[nodes].max())
            values = solution.stress[nodes, VOIGT.index(self.component)]
            return float(values[np.argmax(np.abs(values))])
        total = np.asarray(solution.reactions)[nodes].sum(axis=0)
        if heat:
            return float(total)
        if self.component is None:
            return float(np.linalg.norm(total))
        return float(total[_AXES.index(self.component)])


# -- Richardson extrapolation -------------------------------------------------------------
@dataclass(frozen=True)
class Extrapolation:
    """The observed order and the extrapolated value of a sequence of refinements.

    Attributes
    ----------
    order : float or None
        The observed order ``p`` (None without a monotone sequence of three).
    value : float
        ``f∞`` (the finest value when there is no order).
    uncertainty : float or None
        ``1.25 |f3 - f2| / (r^p - 1)``, or the largest of the last two
        differences without an order; None with a single value.
    note : str
        ``"monotone"``, ``"oscillatory"``, ``"diverging"``, ``"converged"``
        (the last two values equal), ``"two levels"``, ``"one level"`` or ``"no
        finite extrapolation"`` (it would overflow).
    """

    order: float | None
    value: float
    uncertainty: float | None
    note: str


def richardson(values: Sequence[float], ratio: float = 2.0) -> Extrapolation:
    """Richardson extrapolation of the last three of `values` (coarse to fine).

    Parameters
    ----------
    values : sequence of float
        The quantity on meshes refined by `ratio` from one to the next.
    ratio : float
        The refinement ratio ``r > 1``.

    Returns
    -------
    Extrapolation
    """
    values = [float(v) for v in values]
    if not values:
        raise ParameterError(field="values", value=values, expected="at least one value")
    if len(values) == 1:
        return Extrapolation(None, values[0], None, "one level")
    if len(values) == 2:
        return Extrapolation(None, values[1], abs(values[1] - values[0]), "two levels")
    f1, f2, f3 = values[-3:]
    e21, e32 = f2 - f1, f3 - f2
    if e32 == 0.0:
        return Extrapolation(None, f3, 0.0, "converged")
    if e21 * e32 < 0.0:
        return Extrapolation(None, f3, max(abs(e21), abs(e32)), "oscillatory")
    if abs(e32) >= abs(e21):
        return Extrapolation(None, f3, abs(e32), "diverging")
    none = Extrapolation(None, f3, abs(e32), "no finite extrapolation")
    if not all(math.isfinite(v) for v in (e21, e32, abs(e21) / abs(e32))):  # overflow
        return none
    order = math.log(abs(e21) / abs(e32)) / math.log(ratio)
    try:
        gain = ratio ** order - 1.0
    except OverflowError:
        return none
    value, uncertainty = f3 + e32 / gain, SAFETY_FACTOR * abs(e32) / gain
    if not (math.isfinite(value) and math.isfinite(uncertainty)):
        return none
    return Extrapolation(order, value, uncertainty, "monotone")


# -- the study ------------------------------------------------------------------------------
@dataclass(frozen=True)
class Level:
    """One solve of a study: its refine factor, size, value and error estimate."""

    refine: int
    n: int
    m: int
    dofs: int
    value: float
    error_estimate: float | None
    seconds: float


@dataclass(frozen=True)
class ConvergenceStudy:
    """The result of :func:`convergence_study`.

    Attributes
    ----------
    quantity : str
    levels : tuple of Level
        Coarse to fine.
    extrapolation : Extrapolation
    stopped : str
        Why the study ended: ``"levels"`` (all requested levels solved),
        ``"tolerance"`` (met), ``"size limit"`` or ``"max levels"``.
    tolerance : float or None
    """

    quantity: str
    levels: tuple[Level, ...]
    extrapolation: Extrapolation
    stopped: str
    tolerance: float | None = None

    @property
    def relative_uncertainty(self) -> float | None:
        """``uncertainty / |f∞|`` (None without an uncertainty or with ``f∞ = 0``)."""
        ex = self.extrapolation
        if ex.uncertainty is None or ex.value == 0.0:
            return None
        return ex.uncertainty / abs(ex.value)

    def to_dict(self) -> dict:
        """Plain values: what ``stitchmesh converge --json`` prints.

        Keys: ``quantity``, ``levels`` (``refine``, ``n``, ``m``, ``dofs``,
        ``value``, ``error_estimate``, ``seconds``), ``order``,
        ``extrapolated`` (None without an order: nothing was extrapolated),
        ``finest`` (the value of the finest level), ``uncertainty``,
        ``relative_uncertainty``, ``note``, ``stopped``, ``tolerance``.
        """
        ex = self.extrapolation
        return {
            "quantity": self.quantity,
            "levels": [asdict(level) for level in self.levels],
            "order": ex.order,
            "extrapolated": ex.value if ex.order is not None else None,
            "finest": self.levels[-1].value if self.levels else None,
            "uncertainty": ex.uncertainty,
            "relative_uncertainty": self.relative_uncertainty,
            "note": ex.note,
            "stopped": self.stopped,
            "tolerance": self.tolerance,
        }


def _check_levels(levels) -> tuple[int, ...]:
    levels = tuple(levels)
    if (not levels or any(isinstance(k, bool) or not isinstance(k, int | np.integer) or k < 1
                          for k in levels) or list(levels) != sorted(set(levels))):
        raise ParameterError(field="levels", value=list(levels),
                             expected="increasing positive integers")
    if any(b != 2 * a for a, b in itertools.pairwise(levels)):
        raise ParameterError(field="levels", value=[int(k) for k in levels],
                             expected="refine factors each twice the one before, e.g. 1 2 4 "
                                      "(the extrapolation assumes the element size halves "
                                      "from one level to the next)")
    return tuple(int(k) for k in levels)


def convergence_study(solve_at: Callable[[int], Solution], quantity, *,
                      levels: Sequence[int] = (1, 2, 4), tolerance: float | None = None,
                      max_nodes: int | None = MAX_NODES, progress=None) -> ConvergenceStudy:
    """Solve at increasing refinement and extrapolate one quantity.

    Parameters
    ----------
    solve_at : callable
        ``solve_at(K)`` returns the :class:`~stitchmesh.fem.Solution` of the
        model refined `K` times.
    quantity : str or Quantity
    levels : sequence of int
        The refine factors, increasing, each twice the one before (default 1,
        2, 4): the extrapolation assumes the element size halves. With a `tolerance`, the
        first one starts the doubling (1, 2, 4, 8, ...).
    tolerance : float, optional
        Stop as soon as the uncertainty is at most this fraction of ``|f∞|``
        (at least three levels), at most :data:`MAX_LEVELS` levels.
    max_nodes : int, optional
        Skip (and stop before) a level whose predicted node count exceeds it.
    progress : callable, optional
        ``progress(desc, total, unit)`` giving a context manager with
        ``update()`` (the CLI's bars); called once for all the solves.

    Returns
    -------
    ConvergenceStudy

    Raises
    ------
    ParameterError
        For a bad quantity, levels (not doubling), tolerance or size limit.
    """
    quantity = quantity if isinstance(quantity, Quantity) else Quantity.parse(quantity)
    levels = _check_levels(levels)
    if tolerance is not None:
        if not (isinstance(tolerance, int | float) and 0.0 < tolerance < 1.0):
            raise ParameterError(field="tolerance", value=tolerance,
                                 expected="a number in (0, 1)")
        levels = tuple(levels[0] * 2 ** j for j in range(MAX_LEVELS))
    if max_nodes is not None and (isinstance(max_nodes, bool) or
                                  not isinstance(max_nodes, int | np.integer) or max_nodes < 1):
        raise ParameterError(field="max_nodes", value=max_nodes, expected="a positive integer")
    done: list[Level] = []
    stopped = "max levels" if tolerance is not None else "levels"
    with (progress or silent)("solving", len(levels), "solve") as bar:
        for refine in levels:
            if done and max_nodes is not None:
                last = done[-1]
                predicted = last.n * (refine / last.refine) ** _dim_of(last)
                if predicted > max_nodes:
                    stopped = "size limit"
                    break
            began = time.perf_counter()
            solution = solve_at(refine)
            value = quantity.of(solution)
            estimate = solution.estimate.relative if solution.estimate is not None else None
            done.append(_Level(refine, solution, value, estimate,
                               time.perf_counter() - began))
            bar.update(1)
            if tolerance is not None and len(done) >= 3:
                study = richardson([lv.value for lv in done], 2.0)
                if study.uncertainty is not None and (
                        study.uncertainty <= tolerance * abs(study.value)):
                    stopped = "tolerance"
                    break
    extrapolation = richardson([lv.value for lv in done], 2.0)
    return ConvergenceStudy(quantity.label, tuple(lv.level for lv in done), extrapolation,
                            stopped, tolerance)


@dataclass(frozen=True)
class _Level:
    refine: int
    solution: Solution
    value: float
    estimate: float | None
    seconds: float

    @property
    def n(self) -> int:
        return self.solution.mesh.n

    @property
    def level(self) -> Level:
        mesh = self.solution.mesh
        return Level(self.refine, mesh.n, mesh.m, int(self.solution.report.dofs), self.value,
                     self.estimate, self.seconds)


def _dim_of(level: _Level) -> int:
    return level.solution.mesh.dim


def model_study(path, quantity, *, levels: Sequence[int] = (1, 2, 4),
                tolerance: float | None = None, max_nodes: int | None = MAX_NODES,
                solver: str = "auto", recovery: str = "spr", renumber: bool | None = None,
                progress=None, parameters=None, order: int | None = None,
                serendipity: bool | None = None) -> tuple[ConvergenceStudy, tuple[str, ...]]:
    """A convergence study of a model file (geometry, material, supports, loads).

    Level ``K`` builds the model with ``refine = K`` times its own ``[model]
    refine``. The quantity is checked against the first mesh before it is solved.
    `parameters` gives new values of the model's ``[parameters]``; `order` and
    `serendipity` the element order of every subarea (as for ``build_model``).

    Returns
    -------
    study : ConvergenceStudy
    warnings : tuple of str
        The build warnings of the coarsest level.
    """
    from ..model import build_model
    from .modelfile import read_problem, solve_problem

    quantity = quantity if isinstance(quantity, Quantity) else Quantity.parse(quantity)
    model, problem, text = read_problem(path, parameters=parameters)
    messages: list[str] = []

    def solve_at(refine: int) -> Solution:
        build = build_model(model, renumber=renumber, refine=model.refine * refine,
                            order=order, serendipity=serendipity)
        quantity.check(build.mesh, "heat" if isinstance(problem.material, ThermalMaterial)
                       else "elasticity")
        if not messages:
            messages.extend(build.warnings)
            messages.append("")
        return solve_problem(build.mesh, problem, solver, model.source, text,
                             recovery=recovery)

    study = convergence_study(solve_at, quantity, levels=levels, tolerance=tolerance,
                              max_nodes=max_nodes, progress=progress)
    return study, tuple(m for m in messages if m)


# -- the plot -------------------------------------------------------------------------------
def convergence_figure(study: ConvergenceStudy, title: str | None = None):
    """The convergence plot of a study: a matplotlib Figure (matplotlib required here).

    Left: the quantity against the relative element size ``1 / K``, with the
    extrapolated value and its uncertainty band. Right (with an order):
    ``|f - f∞|`` against ``1 / K`` on logarithmic axes, with the observed slope.
    """
    Figure = require("matplotlib.figure", "the convergence plot").Figure
    NullLocator = require("matplotlib.ticker", "the convergence plot").NullLocator

    ex = study.extrapolation
    sizes = np.array([1.0 / lv.refine for lv in study.levels])
    values = np.array([lv.value for lv in study.levels])
    panels = 2 if ex.order is not None else 1
    figure = Figure(figsize=(4.2 * panels + 0.6, 3.6))
    axes = figure.subplots(1, panels, squeeze=False)[0]
    ax = axes[0]
    ax.plot(sizes, values, "o-", color="C0", label="computed")
    if ex.uncertainty is not None and len(values) >= 3:
        ax.axhline(ex.value, color="C3", lw=1.0,
                   label=f"extrapolated {ex.value:.6g} ± {ex.uncertainty:.2g}")
        ax.axhspan(ex.value - ex.uncertainty, ex.value + ex.uncertainty, color="C3",
                   alpha=0.15, lw=0)
    ticks = [f"1/{lv.refine}" if lv.refine > 1 else "1" for lv in study.levels]
    ax.set_xscale("log", base=2)
    ax.set_xticks(sizes, ticks)
    ax.xaxis.set_minor_locator(NullLocator())
    ax.invert_xaxis()
    ax.set_xlabel("element size (relative): 1 / refine")
    ax.set_ylabel(study.quantity)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    if panels == 2:
        ax = axes[1]
        distance = np.abs(values - ex.value)
        keep = distance > 0
        ax.plot(sizes[keep], distance[keep], "o-", color="C0", label="|f - f∞|")
        reference = distance[keep][0] * (sizes[keep] / sizes[keep][0]) ** ex.order
        ax.plot(sizes[keep], reference, "--", color="gray", lw=1.0,
                label=f"slope {ex.order:.2f} (observed order)")
        ax.set_xscale("log", base=2)
        ax.set_yscale("log")
        ax.set_xticks(sizes, ticks)
        ax.xaxis.set_minor_locator(NullLocator())
        ax.invert_xaxis()
        ax.set_xlabel("element size (relative): 1 / refine")
        ax.set_ylabel("distance to the extrapolated value")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3, which="both")
    if title:
        figure.suptitle(title, fontsize=10)
    figure.tight_layout()
    return figure
