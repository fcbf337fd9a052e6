"""Parameter sweeps: every combination of a model's parameters built (and solved) as one task.

A sweep varies parameters of a model file's ``[parameters]`` table over
ranges (:class:`Range`, ``NAME=START:STOP:COUNT``); every combination of the
ranges' values is one *variant*. :func:`plan_sweep` reads the model once,
checks the names, and resolves each variant's model (the parameters
substituted into every field) on the calling side; :func:`run_sweep` runs the
variants as independent tasks (:func:`run_variant`: build, renumber unless
switched off, solve when a quantity needs it, collect the quantities) on
Dask distributed — a local cluster of worker processes, or an existing
cluster by its scheduler's address — or one after another in this process
(``workers=0``, no Dask needed).

What a variant collects (:data:`QUANTITIES`; ``stress:SET[:C]`` and
``reaction:SET[:C]`` as in :mod:`stitchmesh.fem.convergence`):

==================== =================================================================
``nodes``            nodes of the built mesh (``n``)
``elements``         elements (``m``)
``bandwidth``        max(n_max - n_min) after renumbering (before, with renumbering off)
``half_bandwidth``   (bandwidth + 1) · V
``profile``          the profile of the final numbering
``dofs``             degrees of freedom of the solve
``max_displacement`` largest nodal displacement magnitude (elasticity)
``max_von_mises``    largest nodal von Mises stress (elasticity)
``max_temperature``  largest temperature (heat conduction)
``max_flux``         largest heat flux magnitude (heat conduction)
``error_estimate``   the Zienkiewicz-Zhu estimate of the relative error, energy norm
``solve_seconds``    factorization plus substitution
==================== =================================================================

Only the first five need no solve; a sweep of those builds only.

A variant that fails with an :class:`~stitchmesh.errors.InputError` (a notch
that no longer fits the plate at some radius, an integer field given 6.5) is
recorded with the error's class, message and fields, and the others go on.
Any other exception in a variant (a bug, a worker that died) is recorded the
same way with status ``"error"`` instead of ``"failed"``.

Results are cached per variant in a directory, one JSON file named by the
SHA-256 of the resolved model (its subareas, options and problem tables, not
its file name or unused parameters), the collected quantities, the solve
options and the stitchmesh version: a sweep that stops (Ctrl-C, a lost
cluster) resumes where it stopped, and computes no variant twice. Failures
of bad input are cached too; errors are not (they run again next time).
Cache files are written atomically (:mod:`stitchmesh.files`) by the calling
side, so workers need no shared file system.

The worker processes of a local cluster ignore SIGINT: Ctrl-C stops the
caller, which then closes the cluster. Workers of an existing cluster need
stitchmesh (of the same version) installed.
"""

from __future__ import annotations

import dataclasses
import difflib
import hashlib
import itertools
import json
import logging
import math
import os
import signal
import socket
import threading
import time
import warnings
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import InputError, ParameterError, ResourceError
from .optional import require

__all__ = [
    "BUILD_QUANTITIES",
    "MAX_VARIANTS",
    "QUANTITIES",
    "SCHEDULER_TIMEOUT",
    "SOLVE_QUANTITIES",
    "TABLE_FORMATS",
    "Counts",
    "Range",
    "SweepPlan",
    "SweepRequest",
    "SweepResult",
    "Variant",
    "VariantSettings",
    "check_cache",
    "check_scheduler",
    "check_workers",
    "default_quantities",
    "error_record",
    "local_cluster",
    "max_local_workers",
    "parse_quantities",
    "plan_sweep",
    "prepare_sweep",
    "require_distributed",
    "require_pyarrow",
    "run_sweep",
    "run_variant",
    "sweep_figure",
    "table_columns",
    "variant_key",
    "write_table",
]

BUILD_QUANTITIES = ("nodes", "elements", "bandwidth", "half_bandwidth", "profile")
"""Quantities of the built mesh: a sweep of these alone solves nothing."""

SOLVE_QUANTITIES = ("dofs", "max_displacement", "max_von_mises", "max_temperature",
                    "max_flux", "error_estimate", "solve_seconds")
"""Quantities of the solution (:meth:`stitchmesh.fem.Solution.summary` keys)."""

QUANTITIES = (*BUILD_QUANTITIES, *SOLVE_QUANTITIES)
"""Every plain quantity name; ``stress:SET[:C]`` and ``reaction:SET[:C]`` come on top."""

SCHEDULER_TIMEOUT = 5.0
"""Seconds to wait for a Dask scheduler (``--scheduler``) to answer."""

MAX_VARIANTS = 100_000
"""The most variants one sweep runs (the product of the ranges' counts)."""

CACHE_FORMAT = 1
"""Version of the cache files' content; part of every key."""

TABLE_FORMATS = {".csv": "csv", ".parquet": "parquet"}
"""Result table extensions and their formats (Parquet needs pyarrow)."""

_SET_QUANTITIES = ("stress", "reaction")
_COLUMNS = ("index", "status", "error", "error_class", "error_field", "error_value",
            "warnings", "seconds", "cpu_seconds", "worker", "cached", "key")
_INTEGER_SNAP = 1e-12


# -- ranges -------------------------------------------------------------------------------
@dataclass(frozen=True)
class Range:
    """The values of one varied parameter: `count` evenly spaced from `start` to `stop`.

    Attributes
    ----------
    name : str
        A parameter of the model's ``[parameters]``.
    start, stop : float
    count : int
        At least 1; with 1 the only value is `start`.
    """

    name: str
    start: float
    stop: float
    count: int

    @classmethod
    def parse(cls, text: str, field: str = "vary") -> Range:
        """Read ``NAME=START:STOP:COUNT`` (e.g. ``radius=0.5:2.5:9``).

        Raises
        ------
        ParameterError
            Naming `field` and the text: a missing part, a number that is not
            one (or not finite), a COUNT that is not an integer of at least 1.
        """
        def fail(detail):
            raise ParameterError(f"{detail}, got {text!r}", field=field, value=text)

        name, sep, spec = str(text).partition("=")
        name = name.strip()
        if not sep or not name:
            fail("expected NAME=START:STOP:COUNT (e.g. radius=0.5:2.5:9)")
        parts = [p.strip() for p in spec.split(":")]
        if len(parts) != 3 or not all(parts):
            fail(f"expected START:STOP:COUNT after {name}=")
        try:
            start, stop = float(parts[0]), float(parts[1])
        except ValueError:
            fail("expected START and STOP to be numbers")
        if not (math.isfinite(start) and math.isfinite(stop)):
            fail("expected finite START and STOP")
        try:
            count = int(parts[2])
        except ValueError:
            fail("expected COUNT to be a whole number")
        if count < 1:
            fail("expected COUNT to be at least 1")
        return cls(name, start, stop, count)

    @property
    def values(self) -> tuple[float | int, ...]:
        """The `count` values; those within 1e-12 (relative) of a whole number are ints,
        so that an integer parameter (divisions) takes them."""
        raw = np.linspace(self.start, self.stop, self.count) if self.count > 1 else [self.start]
        return tuple(_snapped(float(v)) for v in raw)

    def __str__(self) -> str:
        return f"{self.name}={self.start:g}:{self.stop:g}:{self.count}"


def _snapped(value: float) -> float | int:
    whole = round(value)
    if abs(value - whole) <= _INTEGER_SNAP * max(1.0, abs(value)):
        return int(whole)
    return value


# -- quantities -----------------------------------------------------------------------------
def parse_quantities(items: Sequence[str], field: str = "quantity") -> tuple[str, ...]:
    """The quantity names of `items` (each may hold several, comma-separated), checked.

    Raises
    ------
    ParameterError
        For an unknown name (with the closest known one), a malformed
        ``stress:SET[:C]`` or ``reaction:SET[:C]``, or a repeated quantity.
    """
    from .fem.convergence import Quantity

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
    from .model import build_model

    build = build_model(model, renumber=settings.renumber, refine=settings.refine)
    values: dict[str, object] = {
        "nodes": build.mesh.n,
        "elements": build.mesh.m,
        "bandwidth": build.after["bandwidth"],
        "half_bandwidth": build.after["half_bandwidth"],
        "profile": build.after["profile"],
    }
    if settings.solve:
        from .fem.convergence import Quantity
        from .fem.modelfile import solve_problem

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


# -- the cache key --------------------------------------------------------------------------
_UNHASHED_MODEL_FIELDS = ("source", "output", "description", "parameters", "_locator")


def _plain(value):
    """`value` as JSON-ready data that says exactly what it is (floats by their repr)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {"@": type(value).__name__,
                **{f.name: _plain(getattr(value, f.name)) for f in dataclasses.fields(value)}}
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in sorted(value.items(), key=lambda kv: str(kv[0]))}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return _plain(value.item())
    if isinstance(value, float):
        return {"float": repr(value)}
    if value is None or isinstance(value, bool | int | str):
        return value
    return {type(value).__name__: str(value)}


def variant_key(model, settings: VariantSettings) -> str:
    """The SHA-256 (hex) naming a variant's cache file: the resolved model (not its file
    name, description, output or parameter values), `settings` and the version."""
    from . import __version__

    plain = _plain(model)
    for name in _UNHASHED_MODEL_FIELDS:
        plain.pop(name, None)
    data = {"format": CACHE_FORMAT, "version": __version__, "model": plain,
            "settings": _plain(settings)}
    text = json.dumps(data, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


# -- the plan -------------------------------------------------------------------------------
@dataclass(frozen=True)
class Variant:
    """One combination of the varied parameters.

    Attributes
    ----------
    index : int
        0-based position in the sweep (the last range varies fastest).
    parameters : dict of str to number
        The varied parameters' values.
    key : str or None
        The cache key (:func:`variant_key`); None if the model did not resolve.
    model, problem
        The resolved model and its problem tables (None if not solved or not resolved).
    failure : dict or None
        :func:`error_record` of the error that kept the model from resolving.
    """

    index: int
    parameters: Mapping[str, float | int]
    key: str | None
    model: object = field(default=None, repr=False)
    problem: object = field(default=None, repr=False)
    failure: Mapping | None = None


@dataclass(frozen=True)
class SweepPlan:
    """What :func:`plan_sweep` made: the checked sweep, ready to run.

    Attributes
    ----------
    source : str
        The model file.
    text : str
        Its text.
    ranges : tuple of Range
    settings : VariantSettings
    variants : tuple of Variant
    fixed : dict
        Parameters set to one value for every variant (``--set``).
    """

    source: str
    text: str
    ranges: tuple[Range, ...]
    settings: VariantSettings
    variants: tuple[Variant, ...]
    fixed: Mapping[str, object] = field(default_factory=dict)

    @property
    def names(self) -> tuple[str, ...]:
        """The varied parameters, in the order of the ranges."""
        return tuple(r.name for r in self.ranges)


def plan_sweep(path, ranges: Sequence[Range], quantities: Sequence[str] | None = None, *,
               fixed: Mapping[str, object] | None = None, renumber: bool | None = None,
               refine: int | None = None, solver: str = "auto", recovery: str = "spr"
               ) -> SweepPlan:
    """Read a model file and resolve every combination of `ranges` into a variant.

    The same as ``prepare_sweep(...).plan()`` (:func:`prepare_sweep`).

    Parameters
    ----------
    path : str or os.PathLike
        The model file; it must have a ``[parameters]`` table naming every range.
    ranges : sequence of Range
        One per varied parameter, each name once.
    quantities : sequence of str, optional
        What to collect (:func:`parse_quantities` names); default
        :func:`default_quantities` of the model.
    fixed : mapping, optional
        Other parameters given one new value for every variant (numbers or
        expressions, as ``--set``).
    renumber, refine, solver, recovery
        As :class:`VariantSettings`.

    Returns
    -------
    SweepPlan

    Raises
    ------
    FileNotFoundError, IsADirectoryError
        If `path` is not a file.
    ModelError
        If the model file as written (with `fixed`) does not read, or a
        quantity needs a solve and the problem tables do not check.
    ParameterError
        No range, a name given twice, a name the ``[parameters]`` lack (or
        also in `fixed`), a bad quantity.
    ResourceError
        More than :data:`MAX_VARIANTS` combinations.
    """
    return prepare_sweep(path, ranges, quantities, fixed=fixed, renumber=renumber,
                         refine=refine, solver=solver, recovery=recovery).plan()


def prepare_sweep(path, ranges: Sequence[Range], quantities: Sequence[str] | None = None, *,
                  fixed: Mapping[str, object] | None = None, renumber: bool | None = None,
                  refine: int | None = None, solver: str = "auto", recovery: str = "spr"
                  ) -> SweepRequest:
    """Read a model file and check a sweep of it, without resolving its variants.

    Every check of :func:`plan_sweep` but those of the single variants: the
    file, the names of the ranges, the number of variants, the quantities and
    (when solved) the problem tables. The command line checks its optional
    packages between this and :meth:`SweepRequest.plan`, which does the work.
    Parameters, returns and errors as :func:`plan_sweep`, but a
    :class:`SweepRequest`.
    """
    from .model import read_model_text

    path, text = read_model_text(path)
    fixed = dict(fixed or {})
    ranges = tuple(ranges)
    if not ranges:
        raise ParameterError("expected at least one parameter to vary (NAME=START:STOP:COUNT)",
                             field="vary")
    base = _parse_variant(path, text, fixed)
    names = [r.name for r in ranges]
    for r in ranges:
        if names.count(r.name) > 1:
            raise ParameterError(f"the parameter {r.name!r} is varied twice", field="vary",
                                 value=str(r), file=str(path))
        if r.name in fixed:
            raise ParameterError(f"the parameter {r.name!r} is both varied and set",
                                 field="vary", value=str(r), file=str(path))
        if r.name in _COLUMNS or r.name in QUANTITIES:
            raise ParameterError(f"the parameter {r.name!r} has the name of a column of the "
                                 f"result table; rename it to vary it", field="vary",
                                 value=str(r), file=str(path))
        if r.name not in base.parameters:
            have = ", ".join(base.parameters) or "none: the model has no [parameters] table"
            close = difflib.get_close_matches(r.name, list(base.parameters), n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise ParameterError(f"no parameter {r.name!r} in the model{hint} (it has: "
                                 f"{have})", field="vary", value=str(r), file=str(path))
    total = math.prod(r.count for r in ranges)
    if total > MAX_VARIANTS:
        raise ResourceError(f"{total} variants asked for; a sweep runs at most "
                            f"{MAX_VARIANTS}", estimate=total, limit=MAX_VARIANTS,
                            field="vary")
    chosen = (default_quantities(base) if quantities is None
              else parse_quantities(quantities))
    if not chosen:
        raise ParameterError("expected at least one quantity to collect", field="quantity")
    settings = VariantSettings(tuple(chosen), renumber, refine, solver, recovery)
    if settings.solve:
        _problem_of(base, text)  # a file that cannot be solved at all is bad input
    return SweepRequest(str(path), text, ranges, settings, fixed)


def _parse_variant(path: Path, text: str, parameters):
    from .model import parse_model

    return parse_model(text, source=str(path), directory=path.parent, default_name=path.stem,
                       parameters=parameters)


def _problem_of(model, text: str):
    from .fem.modelfile import PROBLEM_TABLES, parse_problem

    return parse_problem({k: v for k, v in model.reserved.items() if k in PROBLEM_TABLES},
                         model.source, text)


@dataclass(frozen=True)
class SweepRequest:
    """A checked sweep (:func:`prepare_sweep`) whose variants are not resolved yet.

    Attributes
    ----------
    source, text, ranges, settings, fixed
        As :class:`SweepPlan`.
    """

    source: str
    text: str
    ranges: tuple[Range, ...]
    settings: VariantSettings
    fixed: Mapping[str, object] = field(default_factory=dict)

    def plan(self) -> SweepPlan:
        """Resolve every combination of the ranges into a variant (the model with its
        parameters substituted, its problem tables, its cache key); a variant that does
        not resolve keeps its error (:class:`Variant`'s ``failure``)."""
        path, settings, fixed = Path(self.source), self.settings, dict(self.fixed)
        names = [r.name for r in self.ranges]
        variants = []
        for index, combination in enumerate(itertools.product(*(r.values
                                                                for r in self.ranges))):
            parameters = dict(zip(names, combination, strict=True))
            try:
                model = _parse_variant(path, self.text, {**fixed, **parameters})
                problem = _problem_of(model, self.text) if settings.solve else None
            except InputError as error:
                variants.append(Variant(index, parameters, None, failure=error_record(error)))
                continue
            variants.append(Variant(index, parameters, variant_key(model, settings), model,
                                    problem))
        return SweepPlan(self.source, self.text, self.ranges, settings, tuple(variants),
                         fixed)


# -- running --------------------------------------------------------------------------------
@dataclass
class SweepResult:
    """The outcome of a sweep, one row per variant, in the order of the plan.

    Attributes
    ----------
    plan : SweepPlan
    rows : list of dict
        Per variant: ``index``, the varied parameters, ``status``, the
        quantities, ``error`` (or None), ``warnings``, ``seconds`` and
        ``cpu_seconds`` (of the task, when it ran), ``worker`` (``host:pid``
        that ran it), ``cached`` (taken from the cache this time) and ``key``.
    seconds : float
        Wall time of :func:`run_sweep` (cluster start included).
    where : str
        ``"this process"``, ``"local Dask cluster (N workers)"`` or the
        scheduler's address.
    tasks : int
        Builds (and solves) run this time: one per distinct resolved model not
        in the cache.
    """

    plan: SweepPlan
    rows: list[dict]
    seconds: float = 0.0
    where: str = ""
    tasks: int = 0

    def count(self, status: str) -> int:
        """Rows of `status` (``"ok"``, ``"failed"``, ``"error"``)."""
        return sum(row["status"] == status for row in self.rows)

    @property
    def computed(self) -> int:
        """Tasks run this time (:attr:`tasks`)."""
        return self.tasks

    @property
    def cached(self) -> int:
        """Variants taken from the cache."""
        return sum(row["cached"] for row in self.rows)

    def to_dict(self) -> dict:
        """The JSON report: the sweep's settings, counts and rows."""
        plan = self.plan
        return {
            "model": plan.source,
            "vary": {r.name: list(r.values) for r in plan.ranges},
            "set": dict(plan.fixed),
            "quantities": list(plan.settings.quantities),
            "solved": plan.settings.solve,
            "variants": len(self.rows),
            "ok": self.count("ok"),
            "failed": self.count("failed"),
            "errors": self.count("error"),
            "computed": self.computed,
            "cached": self.cached,
            "seconds": self.seconds,
            "where": self.where,
            "rows": self.rows,
        }


class Counts:
    """Done, failed and remaining variants while a sweep runs (what its bar shows)."""

    def __init__(self, total: int):
        self.total = total
        self.done = 0
        self.failed = 0

    @property
    def remaining(self) -> int:
        return self.total - self.done - self.failed

    def add(self, status: str) -> None:
        if status == "ok":
            self.done += 1
        else:
            self.failed += 1

    def __str__(self) -> str:
        return f"done {self.done}, failed {self.failed}, remaining {self.remaining}"


def _row(plan: SweepPlan, variant: Variant, record: dict, cached: bool) -> dict:
    values = record.get("values") or {}
    return {"index": variant.index, **variant.parameters, "status": record["status"],
            **{q: values.get(q) for q in plan.settings.quantities},
            "error": record.get("error"), "warnings": list(record.get("warnings", ())),
            "seconds": record.get("seconds"), "cpu_seconds": record.get("cpu_seconds"),
            "worker": record.get("worker"),
            "cached": cached, "key": variant.key}


def _read_cached(cache: Path | None, key: str | None, quantities) -> dict | None:
    if cache is None or key is None:
        return None
    try:
        record = json.loads((cache / f"{key}.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    ok = (isinstance(record, dict) and record.get("key") == key
          and record.get("status") in ("ok", "failed")
          and isinstance(record.get("values"), dict)
          and (record["status"] == "failed" or set(quantities) <= set(record["values"])))
    return record if ok else None


def _write_cached(cache: Path | None, key: str | None, record: dict) -> None:
    from .files import write_text

    if cache is None or key is None or record["status"] == "error":
        return
    cache.mkdir(parents=True, exist_ok=True)
    write_text(cache / f"{key}.json",
               json.dumps({**record, "key": key}, allow_nan=False, indent=1) + "\n")


@contextmanager
def _interrupts_ignored():
    """SIGINT ignored while worker processes start, so that they inherit it (main thread
    only); Ctrl-C then reaches the caller alone, which closes the cluster."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def require_distributed(feature: str = "a sweep on Dask (workers=0 runs it in this process, "
                                       "without Dask)"):
    """The ``distributed`` module, or a :class:`~stitchmesh.errors.MissingPackageError`
    naming `feature` and the pip command."""
    return require("distributed", feature)


MAX_WORKERS_PER_CORE = 4
"""A local cluster runs at most this many worker processes per core (at least 8 in all)."""


def max_local_workers() -> int:
    """The most worker processes a local cluster may start on this machine."""
    return max(8, MAX_WORKERS_PER_CORE * (os.cpu_count() or 1))


def check_workers(workers, field: str = "workers", way_out: str = "scheduler") -> int:
    """`workers` checked: an integer from 0 (in this process) to :func:`max_local_workers`.

    Raises
    ------
    ParameterError
        If `workers` is not an integer >= 0.
    ResourceError
        If it is above the bound (naming it and `way_out`, the option or argument
        that runs a sweep on a cluster of other machines).
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 0:
        raise ParameterError(f"expected a number of workers >= 0 (0: in this process), got "
                             f"{workers!r}", field=field, value=workers)
    limit = max_local_workers()
    if workers > limit:
        raise ResourceError(f"{workers} local worker processes asked for; at most {limit} "
                            f"({MAX_WORKERS_PER_CORE} per core) run on this machine; for "
                            f"more, start a Dask cluster on several machines and pass its "
                            f"address with {way_out}", estimate=workers, limit=limit,
                            field=field)
    return workers


def local_cluster(workers: int = 2):
    """A Dask LocalCluster as sweeps start it: `workers` processes of one thread on the
    loopback interface, no dashboard, quiet logs, SIGINT ignored in the workers (use it
    as a context manager; pass its ``scheduler_address`` to :func:`run_sweep`).

    The workers get Dask's environment (one BLAS thread each) without its
    ``MALLOC_TRIM_THRESHOLD_=65536``, with which glibc maps and unmaps every
    large array anew (slower tasks: docs/scale.md).
    """
    distributed = require_distributed()
    import dask

    environ = dict(dask.config.get("distributed.nanny.pre-spawn-environ", {}))
    environ.pop("MALLOC_TRIM_THRESHOLD_", None)  # one set in os.environ is inherited
    with _interrupts_ignored(), dask.config.set(
            {"distributed.nanny.pre-spawn-environ": environ}):
        return distributed.LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
            dashboard_address=None, silence_logs=logging.ERROR,
            # the scheduler's HTTP server (health, metrics) on any free loopback port,
            # not 8787 with a warning when another cluster has it
            scheduler_kwargs={"dashboard_address": "127.0.0.1:0"})


def check_scheduler(address: str, timeout: float = SCHEDULER_TIMEOUT,
                    field: str = "scheduler") -> None:
    """Check that a Dask scheduler answers at `address` within `timeout` seconds.

    One connection, one ``identity`` request; Dask's own client waits without
    a bound for an answer that does not come, and reads whatever answers (a
    web server, say) as the length of a message.

    Raises
    ------
    ParameterError
        ``cannot reach the scheduler at ...``: a bad address, nothing
        listening, no answer within `timeout`, or an answer that is not a Dask
        scheduler's.
    MissingPackageError
        If dask[distributed] is not installed.
    """
    import asyncio

    distributed = require_distributed()
    if not (isinstance(timeout, int | float) and not isinstance(timeout, bool)
            and 0 < timeout < math.inf):
        raise ParameterError(field="scheduler_timeout", value=timeout,
                             expected="a positive number of seconds")

    async def identity():
        async with asyncio.timeout(timeout):
            comm = await distributed.comm.connect(address, timeout=timeout)
            try:
                await comm.write({"op": "identity", "reply": True})
                return await comm.read()
            finally:
                await comm.close()

    def fail(reason):
        raise ParameterError(f"cannot reach the scheduler at {address!r}: {reason}",
                             field=field, value=address) from None

    try:  # in a thread of its own: the caller may run an event loop (Jupyter)
        with ThreadPoolExecutor(1) as thread:
            answer = thread.submit(asyncio.run, identity()).result()
    except TimeoutError:
        fail(f"no answer within {timeout:g} s")
    except (OSError, ValueError, TypeError) as error:
        fail(" ".join(str(error).split()) or type(error).__name__)
    except Exception:  # what answered sent bytes that are not Dask's protocol
        fail("what answers there is not a Dask scheduler")
    if not (isinstance(answer, Mapping) and answer.get("type") == "Scheduler"):
        fail("what answers there is not a Dask scheduler")


@contextmanager
def _dask_client(workers: int, scheduler: str | None, timeout: float):
    distributed = require_distributed()
    quiet = logging.getLogger("distributed")
    level = quiet.level
    quiet.setLevel(logging.ERROR)
    try:
        if scheduler is not None:
            check_scheduler(scheduler, timeout)
            try:
                client = distributed.Client(scheduler, timeout=timeout)
            except (OSError, TimeoutError, ValueError) as error:
                raise ParameterError(f"cannot reach the scheduler at {scheduler!r}: "
                                     f"{' '.join(str(error).split()) or type(error).__name__}",
                                     field="scheduler", value=scheduler) from None
            with client:
                yield client, f"Dask scheduler {scheduler}"
            return
        with local_cluster(workers) as cluster, distributed.Client(cluster) as client:
            yield client, f"local Dask cluster ({workers} worker{'s' * (workers != 1)})"
    finally:
        quiet.setLevel(level)


def run_sweep(plan: SweepPlan, *, workers: int = 2, scheduler: str | None = None,
              cache=None, progress: Callable | None = None,
              timeout: float = SCHEDULER_TIMEOUT
              ) -> SweepResult:
    """Run the variants of `plan` not in the cache; cache and return every outcome.

    Parameters
    ----------
    plan : SweepPlan
    workers : int
        Worker processes of the local Dask cluster (one thread each); 0 runs
        the variants one after another in this process, without Dask.
        Ignored with `scheduler`.
    scheduler : str, optional
        The address of an existing Dask scheduler (``tcp://host:8786``).
    cache : str or os.PathLike, optional
        The cache directory (created if missing); None caches nothing.
    progress : callable, optional
        ``progress(desc, total, unit)`` returning a context manager whose value
        has ``update(n=1)``, and, if it has ``set_postfix_str`` (tqdm), shows
        the done, failed and remaining counts there (the CLI's bars).
    timeout : float
        Seconds to wait for `scheduler` to answer.

    Returns
    -------
    SweepResult

    Raises
    ------
    ParameterError
        Dask is not installed (with `workers` > 0 or a scheduler), the
        scheduler cannot be reached, `workers` is negative.
    OutputPathError
        The cache directory cannot be made (it is made at the first write).
    """
    started = time.perf_counter()
    check_workers(workers)
    if workers > 0 or scheduler is not None:
        require_distributed()
    cache = None if cache is None else check_cache(cache)
    settings = plan.settings
    rows: dict[int, dict] = {}
    same: dict[str, list[Variant]] = {}  # variants by key: each model is computed once
    for variant in plan.variants:
        if variant.failure is not None:
            rows[variant.index] = _row(plan, variant, {"status": "failed",
                                                       "error": variant.failure}, False)
            continue
        record = _read_cached(cache, variant.key, settings.quantities)
        if record is not None:
            rows[variant.index] = _row(plan, variant, record, True)
        else:
            same.setdefault(variant.key, []).append(variant)
    pending = [group[0] for group in same.values()]
    counts = Counts(len(plan.variants))
    for row in rows.values():
        counts.add(row["status"])
    bar_context = (progress("sweep", len(plan.variants), unit="variant") if progress
                   else nullcontext(None))
    where = "this process"
    with bar_context as bar:
        def finished(variant: Variant, record: dict) -> None:
            _write_cached(cache, variant.key, record)
            for twin in same[variant.key]:
                rows[twin.index] = _row(plan, twin, record, False)
                counts.add(record["status"])
            _advance(bar, counts, len(same[variant.key]))

        _advance(bar, counts, len(rows))
        if not pending:
            where = "nothing to run (every variant cached)"
        elif workers > 0 or scheduler is not None:
            with _dask_client(workers, scheduler, timeout) as (client, where):
                _run_on_dask(client, plan, pending, finished)
        else:
            for variant in pending:
                finished(variant, run_variant(variant.model, variant.problem, plan.text,
                                              settings))
    ordered = [rows[v.index] for v in plan.variants]
    return SweepResult(plan, ordered, time.perf_counter() - started, where, len(pending))


def _advance(bar, counts: Counts, n: int) -> None:
    if bar is None:
        return
    if n:
        bar.update(n)
    show = getattr(bar, "set_postfix_str", None)
    if show is not None:
        show(str(counts))


def _run_on_dask(client, plan: SweepPlan, pending: Sequence[Variant], finished) -> None:
    from distributed import as_completed

    futures = {}
    for variant in pending:
        future = client.submit(run_variant, variant.model, variant.problem, plan.text,
                               plan.settings, key=f"stitchmesh-variant-{variant.key}",
                               pure=False)
        futures[future] = variant
    try:
        for future in as_completed(futures):
            variant = futures[future]
            try:
                record = future.result()
            except Exception as error:  # the task could not run: a worker died, ...
                record = {"status": "error", "values": {}, "error": error_record(error),
                          "warnings": [], "seconds": None, "cpu_seconds": None,
                          "worker": None}
            finished(variant, record)
    finally:
        client.cancel(list(futures))


def check_cache(path, field: str = "cache") -> Path:
    """`path`, checked to be a directory that exists or can be made (it is made by the
    first cache write, so that a sweep that fails at once leaves nothing behind)."""
    from .errors import OutputPathError

    def fail(detail):
        raise OutputPathError(detail, field=field, file=path, value=str(path))

    path = Path(os.fspath(path))
    if path.exists() and not path.is_dir():
        fail("exists and is not a directory")
    existing = next(p for p in (path, *path.absolute().parents) if p.exists())
    if not existing.is_dir():
        fail(f"{str(existing)!r} is not a directory")
    if not os.access(existing, os.W_OK | os.X_OK):
        fail(f"the directory {str(existing)!r} is not writable")
    return path


# -- the table ------------------------------------------------------------------------------
def table_columns(result: SweepResult) -> dict[str, list]:
    """The result table by column: ``index``, the varied parameters, ``status``, the
    quantities, ``error_class``, ``error``, ``error_field``, ``error_value``,
    ``seconds``, ``cpu_seconds``, ``worker``, ``cached``, ``key``; None where a value is
    missing."""
    plan = result.plan
    names = ["index", *plan.names, "status", *plan.settings.quantities]
    columns: dict[str, list] = {name: [row[name] for row in result.rows] for name in names}
    errors = [row["error"] or {} for row in result.rows]
    columns["error_class"] = [e.get("class") for e in errors]
    columns["error"] = [e.get("message") for e in errors]
    columns["error_field"] = [e.get("field") for e in errors]
    columns["error_value"] = [e.get("value") for e in errors]
    for name in ("seconds", "cpu_seconds", "worker", "cached", "key"):
        columns[name] = [row[name] for row in result.rows]
    return columns


def require_pyarrow():
    """The ``pyarrow.parquet`` module, or a :class:`~stitchmesh.errors.MissingPackageError`
    saying how to install it."""
    return require("pyarrow.parquet", "writing Parquet")


def write_table(result: SweepResult, path) -> Path:
    """Write the result table (:func:`table_columns`) to a ``.csv`` or ``.parquet`` file,
    atomically. Parquet needs pyarrow; its columns are typed, with nulls."""
    import csv

    from .files import atomic_output

    path = Path(os.fspath(path))
    kind = TABLE_FORMATS.get(path.suffix.lower())
    if kind is None:
        raise ParameterError(f"expected a table file ending in {', '.join(TABLE_FORMATS)}, "
                             f"got {str(path)!r}", field="output", value=str(path))
    columns = table_columns(result)
    if kind == "parquet":
        parquet = require_pyarrow()
        import pyarrow

        table = pyarrow.table({name: pyarrow.array(values) for name, values in columns.items()})
        with atomic_output(path) as out:
            parquet.write_table(table, out.temp)
        return path
    with atomic_output(path) as out, open(out.temp, "w", encoding="utf-8", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(columns)
        for values in zip(*columns.values(), strict=True):
            writer.writerow(["" if v is None else repr(v) if isinstance(v, float) else v
                             for v in values])
    return path


# -- the plot -------------------------------------------------------------------------------
def sweep_figure(result: SweepResult, title: str | None = None):
    """Each quantity against each varied parameter: a matplotlib Figure (imported here).

    One row of panels per quantity, one column per varied parameter; with
    several parameters, one line per combination of the others (a legend up to
    eight lines). Failed variants leave gaps, and a red cross on the parameter's
    axis marks each value at which one failed.
    """
    FigureCanvasAgg = require("matplotlib.backends.backend_agg", "plotting a sweep",
                              extra="plot").FigureCanvasAgg
    Figure = require("matplotlib.figure", "plotting a sweep", extra="plot").Figure

    plan = result.plan
    names, quantities = plan.names, plan.settings.quantities
    figure = Figure(figsize=(4.0 * len(names) + 0.6, 2.8 * len(quantities) + 0.6),
                    layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.subplots(len(quantities), len(names), squeeze=False)
    for j, name in enumerate(names):
        others = [n for n in names if n != name]
        groups: dict[tuple, list[dict]] = {}
        for row in result.rows:
            groups.setdefault(tuple(row[n] for n in others), []).append(row)
        for i, quantity in enumerate(quantities):
            ax = axes[i][j]
            shown = {k: rows for k, rows in groups.items()
                     if any(r[quantity] is not None for r in rows)}
            for label, rows in shown.items():
                rows = sorted(rows, key=lambda r: r[name])
                x = [r[name] for r in rows]
                y = [np.nan if r[quantity] is None else r[quantity] for r in rows]
                text = ", ".join(f"{n} = {v:g}" for n, v in zip(others, label, strict=True))
                ax.plot(x, y, "o-", ms=3.5, lw=1.2, label=text or None)
            failed_at = sorted({r[name] for r in result.rows if r["status"] != "ok"})
            if failed_at:  # where variants failed: crosses on the parameter's axis
                ax.plot(failed_at, [0.0] * len(failed_at), "x", color="C3", ms=6,
                        transform=ax.get_xaxis_transform(), clip_on=False,
                        label="failed" if i == 0 else None)
            if i == 0 and (failed_at or (others and 1 < len(shown) <= 8)):
                ax.legend(fontsize=7)
            ax.set_xlabel(name)
            ax.set_ylabel(quantity)
            ax.grid(alpha=0.3)
    failed = len(result.rows) - result.count("ok")
    heading = title or Path(plan.source).stem
    figure.suptitle(f"{heading}: {len(result.rows)} variants"
                    + (f", {failed} failed" if failed else ""), fontsize=10)
    return figure
