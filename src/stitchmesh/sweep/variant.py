"""One variant of a sweep: what it collects (:data:`QUANTITIES`), how it is built and
solved (:class:`VariantSettings`), and the task that runs it (:func:`run_variant`)."""

from __future__ import annotations

import difflib
import math
import os
import socket
import time
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import InputError, ParameterError

BUILD_QUANTITIES = ("nodes", "elements", "bandwidth", "half_bandwidth", "profile")
"""Quantities of the built mesh: a sweep of these alone solves nothing."""

SOLVE_QUANTITIES = ("dofs", "max_displacement", "max_von_mises", "max_temperature",
                    "max_flux", "error_estimate", "solve_seconds")
"""Quantities of the solution (:meth:`stitchmesh.fem.Solution.summary` keys)."""

QUANTITIES = (*BUILD_QUANTITIES, *SOLVE_QUANTITIES)
"""Every plain quantity name; ``stress:SET[:C]`` and ``reaction:SET[:C]`` come on top."""

_SET_QUANTITIES = ("stress", "reaction")


# -- quantities -----------------------------------------------------------------------------
def parse_quantities(items: Sequence[str], field: str = "quantity") -> tuple[str, ...]:
    """The quantity names of `items` (each may hold several, comma-separated), checked.

    Raises
    ------
    ParameterError
        For an unknown name (with the closest known one), a malformed
        ``stress:SET[:C]`` or ``reaction:SET[:C]``, or a repeated quantity.
    """
    from ..fem.convergence import Quantity

    names: list[str] = []
    for item in items:
        for name in (p.strip() for p in str(item).split(",")):
            if not name:
                raise ParameterError(f"expected quantity names separated by commas, got "
                                     f"{item!r}", field=field, value=item)
            if name.partition(":")[0] in _SET_QUANTITIES:
                try:
                    Quantity.parse(name)
                except ParameterError as error:
                    raise ParameterError(error.detail, field=field, value=name) from None
            elif name not in QUANTITIES:
                close = difflib.get_close_matches(name, QUANTITIES, n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                raise ParameterError(f"unknown quantity {name!r}{hint}; expected one of "
                                     f"{', '.join(QUANTITIES)}, stress:SET[:C] or "
                                     f"reaction:SET[:C]", field=field, value=name)
            if name in names:
                raise ParameterError(f"the quantity {name!r} is asked for twice",
                                     field=field, value=name)
            names.append(name)
    return tuple(names)


def default_quantities(model) -> tuple[str, ...]:
    """``nodes``, ``elements``, ``bandwidth``, and with a ``[material]`` table the main
    results of the solve: ``max_displacement`` and ``max_von_mises`` (elasticity) or
    ``max_temperature`` and ``max_flux`` (heat conduction)."""
    material = model.reserved.get("material")
    if not isinstance(material, Mapping):
        return ("nodes", "elements", "bandwidth")
    solved = (("max_temperature", "max_flux") if "conductivity" in material
              else ("max_displacement", "max_von_mises"))
    return ("nodes", "elements", "bandwidth", *solved)


def _needs_solve(quantities: Sequence[str]) -> bool:
    return any(q not in BUILD_QUANTITIES for q in quantities)


# -- one variant ----------------------------------------------------------------------------
@dataclass(frozen=True)
class VariantSettings:
    """How every variant of a sweep is built and solved.

    Attributes
    ----------
    quantities : tuple of str
        What to collect (:func:`parse_quantities`).
    renumber : bool or None
        Override ``[model] renumber`` (None: the file's choice).
    refine : int or None
        Override ``[model] refine``.
    solver, recovery : str
        As for :func:`stitchmesh.fem.solve`.
    """

    quantities: tuple[str, ...]
    renumber: bool | None = None
    refine: int | None = None
    solver: str = "auto"
    recovery: str = "spr"

    @property
    def solve(self) -> bool:
        """Whether a quantity needs the solution."""
        return _needs_solve(self.quantities)


def error_record(error: BaseException) -> dict:
    """The class, message and fields of `error` as plain values (JSON-ready).

    Keys: ``class``, ``message``, and for an :class:`~stitchmesh.errors.InputError`
    ``file``, ``line``, ``field``, ``value`` (as text), ``expected`` and ``step``.
    """
    record = {"class": type(error).__name__, "message": " ".join(str(error).split())}
    if isinstance(error, InputError):
        value = error.value
        record.update({"file": error.file, "line": error.line, "field": error.field,
                       "value": None if value is None else str(value),
                       "expected": error.expected, "step": error.step})
    return record


def _plain_number(value):
    if value is None:
        return None
    if isinstance(value, bool | int | np.integer):
        return int(value)
    number = float(value)
    return number if math.isfinite(number) else None


def run_variant(model, problem, text: str | None, settings: VariantSettings) -> dict:
    """Build (and solve) one resolved model; what a sweep's task runs. Never raises.

    Parameters
    ----------
    model : stitchmesh.model.Model
        The model with the variant's parameters substituted.
    problem : stitchmesh.fem.modelfile.Problem or None
        Its checked problem tables (None when nothing is solved).
    text : str or None
        The model file's text, for the lines of errors found when solving.
    settings : VariantSettings

    Returns
    -------
    dict
        ``status`` (``"ok"``, ``"failed"`` for an InputError, ``"error"`` for
        anything else), ``values`` (quantity name to number, or None where it
        does not apply), ``error`` (:func:`error_record`, or None),
        ``warnings`` (list of str), ``seconds`` (wall time of the task),
        ``cpu_seconds`` (CPU time of the thread that ran it) and ``worker``
        (``host:pid`` of the process that ran it).
    """
    started, cpu = time.perf_counter(), time.thread_time()
    values: dict[str, object] = {}
    status, failure = "ok", None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            values, build_warnings = _collect(model, problem, text, settings)
        except InputError as error:
            status, failure, build_warnings = "failed", error_record(error), []
        except Exception as error:  # a bug in one variant must not stop the others
            status, failure, build_warnings = "error", error_record(error), []
    messages = [*build_warnings, *(str(w.message) for w in caught
                                   if issubclass(w.category, UserWarning))]
    return {"status": status, "values": values, "error": failure,
            "warnings": list(dict.fromkeys(messages)),
            "seconds": time.perf_counter() - started,
            "cpu_seconds": time.thread_time() - cpu,
            "worker": f"{socket.gethostname()}:{os.getpid()}"}


def _collect(model, problem, text, settings: VariantSettings) -> tuple[dict, list[str]]:
    from ..model import build_model

    build = build_model(model, renumber=settings.renumber, refine=settings.refine)
    values: dict[str, object] = {
        "nodes": build.mesh.n,
        "elements": build.mesh.m,
        "bandwidth": build.after["bandwidth"],
        "half_bandwidth": build.after["half_bandwidth"],
        "profile": build.after["profile"],
    }
    if settings.solve:
        from ..fem.convergence import Quantity
        from ..fem.modelfile import solve_problem

        kind = "heat" if "conductivity" in model.reserved.get("material", {}) else "elasticity"
        derived = [Quantity.parse(q) for q in settings.quantities
                   if q.partition(":")[0] in _SET_QUANTITIES]
        for quantity in derived:  # a bad node set fails before the solve
            quantity.check(build.mesh, kind)
        solution = solve_problem(build.mesh, problem, settings.solver, model.source, text,
                                 recovery=settings.recovery)
        summary = solution.summary()
        values.update({q: summary.get(q) for q in SOLVE_QUANTITIES})
        values.update({q.label: q.of(solution) for q in derived})
    chosen = {q: _plain_number(values.get(q)) for q in settings.quantities}
    return chosen, list(build.warnings)
