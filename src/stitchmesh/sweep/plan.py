"""The plan of a sweep: the ranges of the varied parameters (:class:`Range`) and every
combination of their values resolved into a variant (:func:`plan_sweep`)."""

from __future__ import annotations

import difflib
import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError, ParameterError, ResourceError
from .cache import variant_key
from .variant import QUANTITIES, VariantSettings, default_quantities, error_record, parse_quantities

MAX_VARIANTS = 100_000
"""The most variants one sweep runs (the product of the ranges' counts)."""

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
    from ..model import read_model_text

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
    from ..model import parse_model

    return parse_model(text, source=str(path), directory=path.parent, default_name=path.stem,
                       parameters=parameters)


def _problem_of(model, text: str):
    from ..fem.modelfile import PROBLEM_TABLES, parse_problem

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
