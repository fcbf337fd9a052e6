"""Where a sweep runs: a local Dask cluster of worker processes, or an existing one by its
scheduler's address (checked to answer first); one task per variant."""

from __future__ import annotations

import asyncio
import logging
import math
import os
import signal
import struct
import threading
from collections.abc import Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager

from ..errors import ParameterError, ResourceError
from ..optional import require
from .variant import error_record, run_variant

SCHEDULER_TIMEOUT = 5.0
"""Seconds to wait for a Dask scheduler (``--scheduler``) to answer."""

NOT_DASK_PROTOCOL = (MemoryError, EOFError, KeyError, TypeError, ValueError, struct.error)
"""What Dask raises reading bytes that are not its protocol (an HTTP server's answer, say):
a message length read from them (MemoryError: "Unable to allocate 3.07 EiB"), frames that
are not msgpack (msgpack's errors are ValueErrors), a handshake that is not a mapping."""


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
    distributed = require_distributed()
    if not (isinstance(timeout, int | float) and not isinstance(timeout, bool)
            and 0 < timeout < math.inf):
        raise ParameterError(field="scheduler_timeout", value=timeout,
                             expected="a positive number of seconds")

    def fail(reason):
        raise ParameterError(f"cannot reach the scheduler at {address!r}: {reason}",
                             field=field, value=address) from None

    try:  # the address itself: a scheme Dask knows, a host and a port
        scheme = distributed.comm.parse_address(address)[0]
        distributed.comm.registry.get_backend(scheme)
        if scheme in ("tcp", "tls"):
            distributed.comm.get_address_host_port(address)
    except (ValueError, TypeError) as error:
        fail(" ".join(str(error).split()) or type(error).__name__)

    async def identity():
        async with asyncio.timeout(timeout):
            comm = await distributed.comm.connect(address, timeout=timeout)
            try:
                await comm.write({"op": "identity", "reply": True})
                return await comm.read()
            finally:
                await comm.close()

    quiet = logging.getLogger("distributed")
    level = quiet.level
    quiet.setLevel(logging.CRITICAL + 1)  # Dask logs bytes it cannot decode, with a traceback
    try:  # in a thread of its own: the caller may run an event loop (Jupyter)
        with ThreadPoolExecutor(1) as thread:
            answer = thread.submit(asyncio.run, identity()).result()
    except TimeoutError:
        fail(f"no answer within {timeout:g} s")
    except OSError as error:  # nothing listens, the connection closed, ...
        fail(" ".join(str(error).split()) or type(error).__name__)
    except NOT_DASK_PROTOCOL:
        fail("what answers there is not a Dask scheduler (its bytes are not Dask's protocol)")
    finally:
        quiet.setLevel(level)
    if not (isinstance(answer, Mapping) and answer.get("type") == "Scheduler"):
        fail("what answers there is not a Dask scheduler")


@contextmanager
def dask_client(workers: int, scheduler: str | None, timeout: float):
    """A Dask client of the scheduler at `scheduler` (checked to answer within `timeout`),
    or of a local cluster of `workers` processes; with a description of where it runs."""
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


def run_on_dask(client, plan, pending: Sequence, finished) -> None:
    """Submit a task per variant of `pending`; call ``finished(variant, record)`` as each
    ends (a task that could not run is recorded as an error)."""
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
