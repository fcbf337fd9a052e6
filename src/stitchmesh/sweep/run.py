"""Running a sweep: the variants not in the cache, in this process or on Dask; the outcome
one row per variant (:class:`SweepResult`)."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

from ..progress import show_status, silent
from .cache import check_cache, read_cached, write_cached
from .cluster import SCHEDULER_TIMEOUT, check_workers, dask_client, require_distributed, run_on_dask
from .plan import SweepPlan, Variant
from .variant import run_variant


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
        record = read_cached(cache, variant.key, settings.quantities)
        if record is not None:
            rows[variant.index] = _row(plan, variant, record, True)
        else:
            same.setdefault(variant.key, []).append(variant)
    pending = [group[0] for group in same.values()]
    counts = Counts(len(plan.variants))
    for row in rows.values():
        counts.add(row["status"])
    bar_context = (progress or silent)("sweep", len(plan.variants), unit="variant")
    where = "this process"
    with bar_context as bar:
        def finished(variant: Variant, record: dict) -> None:
            write_cached(cache, variant.key, record)
            for twin in same[variant.key]:
                rows[twin.index] = _row(plan, twin, record, False)
                counts.add(record["status"])
            _advance(bar, counts, len(same[variant.key]))

        _advance(bar, counts, len(rows))
        if not pending:
            where = "nothing to run (every variant cached)"
        elif workers > 0 or scheduler is not None:
            with dask_client(workers, scheduler, timeout) as (client, where):
                run_on_dask(client, plan, pending, finished)
        else:
            for variant in pending:
                finished(variant, run_variant(variant.model, variant.problem, plan.text,
                                              settings))
    ordered = [rows[v.index] for v in plan.variants]
    return SweepResult(plan, ordered, time.perf_counter() - started, where, len(pending))


def _advance(bar, counts: Counts, n: int) -> None:
    if n:
        bar.update(n)
    show_status(bar, str(counts))
