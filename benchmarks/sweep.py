"""A parameter sweep on local Dask workers against the same variants one after another.

The sweep: ``examples/plate_hole_tension.toml`` at ``n`` elements per side
(``--n``, default 64: 8,385 nodes, about a second per build and solve on
the development machine), its hole radius varied over ``--variants`` values
(default 16) from 0.5 to 3.5; each variant is built, renumbered and solved
(banded Cholesky), collecting nodes, elements, bandwidth, the largest
displacement and the largest von Mises stress. Without the cache, in one
process, ``--repeat`` rounds (default 3) of two runs of the same plan:

- ``serial``: :func:`stitchmesh.sweep.run_sweep` with ``workers=0`` (each
  variant in this process, as a shell loop would, without its start-ups);
- ``dask W``: a fresh local cluster of ``--workers`` processes
  (:func:`stitchmesh.sweep.local_cluster`; its start timed apart), then the
  sweep on it.

The rounds alternate the two so that a change of the machine's load hits
both; the best round of each is reported (and every round with ``--json``).
The speed-up is serial wall time over Dask wall time, with and without the
cluster's start; "idle" is ``(W * run - sum of task seconds) / N``, the
worker time per task not spent in tasks (scheduling, the workers' first
imports, the tail where one worker waits for the other).

The overhead of one Dask task is measured apart, with ``--tiny`` (default
64) variants that only build a 45-node mesh (milliseconds each): on a warm
one-worker cluster (one task run first, so the imports are done) against
serial, ``(dask run - serial run) / N``: submitting, pickling the resolved
model (a few kB), scheduling, sending the result back. Every BLAS runs on
one thread (as in Dask's workers). The load average (``uptime``) is printed
before and after: other processes share the cores. On Linux with
``sched_autogroup_enabled`` (printed too) the scheduler shares the CPU
between sessions, not processes: the workers, started from this session,
share its part of the machine, so on a busy machine they cannot run faster
than one process does; the sum of the tasks' CPU seconds against their wall
seconds shows how much CPU they got.

Run: ``python benchmarks/sweep.py [--variants 16] [--n 64] [--workers 2] [--repeat 3]
[--json]`` (needs the ``sweep`` extra: ``pip install -e ".[sweep]"``).
"""

from __future__ import annotations

import os

for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_name] = "1"  # before numpy is imported, as in Dask's workers

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

from stitchmesh.sweep import Range, local_cluster, plan_sweep, run_sweep  # noqa: E402

MODEL = Path(__file__).parents[1] / "examples" / "plate_hole_tension.toml"
QUANTITIES = ["nodes", "elements", "bandwidth", "max_displacement", "max_von_mises"]


def load() -> str:
    one, five, fifteen = os.getloadavg()
    return f"load average {one:.2f}, {five:.2f}, {fifteen:.2f} on {os.cpu_count()} cores"


def autogroup() -> str | None:
    try:
        return Path("/proc/sys/kernel/sched_autogroup_enabled").read_text().strip()
    except OSError:
        return None


def measure(plan, workers: int) -> dict:
    """One run of `plan`: serial (workers 0) or on a fresh local cluster of `workers`."""
    if workers == 0:
        started = time.perf_counter()
        result = run_sweep(plan, workers=0)
        run, start = time.perf_counter() - started, 0.0
    else:
        started = time.perf_counter()
        with local_cluster(workers) as cluster:
            start = time.perf_counter() - started
            begun = time.perf_counter()
            result = run_sweep(plan, scheduler=cluster.scheduler_address)
            run = time.perf_counter() - begun
    check(result)
    tasks = sum(row["seconds"] for row in result.rows)
    return {"run": "serial" if workers == 0 else f"dask {workers}", "workers": workers,
            "start_seconds": start, "run_seconds": run, "wall_seconds": start + run,
            "task_seconds": tasks,
            "task_cpu_seconds": sum(row["cpu_seconds"] for row in result.rows),
            "processes": len({r["worker"] for r in result.rows}),
            "values": [r["max_von_mises"] for r in result.rows],
            "nodes": result.rows[0]["nodes"]}


def check(result) -> None:
    bad = [r["error"] for r in result.rows if r["status"] != "ok"]
    if bad:
        raise SystemExit(f"{len(bad)} variants failed: {bad}")


def task_overhead(count: int) -> dict:
    """Seconds per task of Dask over serial, on `count` build-only variants of 45 nodes."""
    plan = plan_sweep(MODEL, [Range("radius", 0.5, 3.5, count)], ["nodes"], fixed={"n": 4})
    warm = plan_sweep(MODEL, [Range("radius", 1.0, 1.0, 1)], ["nodes"], fixed={"n": 4})
    started = time.perf_counter()
    check(run_sweep(plan, workers=0))
    serial = time.perf_counter() - started
    with local_cluster(1) as cluster:
        check(run_sweep(warm, scheduler=cluster.scheduler_address))
        started = time.perf_counter()
        check(run_sweep(plan, scheduler=cluster.scheduler_address))
        dask = time.perf_counter() - started
    return {"variants": count, "serial_seconds": serial, "dask_seconds": dask,
            "overhead_per_task": (dask - serial) / count}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variants", type=int, default=16, help="hole radii (default 16)")
    parser.add_argument("--n", type=int, default=64, help="elements per side (default 64)")
    parser.add_argument("--workers", type=int, default=2, help="Dask workers (default 2)")
    parser.add_argument("--repeat", type=int, default=3, help="rounds (default 3)")
    parser.add_argument("--tiny", type=int, default=64,
                        help="build-only variants for the overhead per task (default 64; "
                             "0: skip)")
    parser.add_argument("--json", action="store_true", help="print the rows as JSON")
    args = parser.parse_args(argv)

    before = load()
    plan = plan_sweep(MODEL, [Range("radius", 0.5, 3.5, args.variants)], QUANTITIES,
                      fixed={"n": args.n})
    rounds = []
    for k in range(args.repeat):
        order = (0, args.workers) if k % 2 == 0 else (args.workers, 0)
        rounds.extend(measure(plan, workers) for workers in order)
    overhead = task_overhead(args.tiny) if args.tiny > 0 else None
    after = load()
    values = rounds[0]["values"]
    if any(row["values"] != values for row in rounds):
        raise SystemExit("the Dask runs give other results than the serial runs")
    count, nodes = len(plan.variants), rounds[0]["nodes"]
    runs = [min((r for r in rounds if r["workers"] == w), key=lambda r: r["wall_seconds"])
            for w in (0, args.workers)]
    serial = runs[0]
    for row in rounds:
        row["speedup"] = serial["wall_seconds"] / row["wall_seconds"]
        row["speedup_without_start"] = serial["wall_seconds"] / row["run_seconds"]
        row["idle_per_task"] = (None if row["workers"] == 0 else
                                (row["workers"] * row["run_seconds"] - row["task_seconds"])
                                / count)
        del row["values"], row["nodes"]
    command = "python benchmarks/sweep.py " + " ".join(sys.argv[1:] if argv is None else argv)
    if args.json:
        print(json.dumps({"command": command.strip(), "variants": count, "n": args.n,
                          "nodes": nodes, "load_before": before, "load_after": after,
                          "sched_autogroup_enabled": autogroup(),
                          "best": runs, "rounds": rounds, "task_overhead": overhead},
                         indent=2))
        return 0
    print(f"{count} variants (hole radius 0.5 .. 3.5), n = {args.n} ({nodes:,} nodes), "
          f"build + renumber + solve each; best of {args.repeat} alternating rounds")
    print(f"before: {before}; after: {after}; sched_autogroup_enabled: {autogroup()}")
    print()
    print("| run | processes | cluster start | run | wall | sum of task seconds | sum of task "
          "CPU seconds | speed-up | speed-up without start | idle worker time / task |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")

    def seconds(value):
        return "" if value is None else f"{value:.3f} s"

    for row in runs:
        print(f"| {row['run']} | {row['processes']} | {seconds(row['start_seconds'])} | "
              f"{seconds(row['run_seconds'])} | {seconds(row['wall_seconds'])} | "
              f"{seconds(row['task_seconds'])} | {seconds(row['task_cpu_seconds'])} | "
              f"{row['speedup']:.2f}x | "
              f"{row['speedup_without_start']:.2f}x | {seconds(row['idle_per_task'])} |")
    if overhead is not None:
        print()
        print(f"overhead per Dask task: {1000 * overhead['overhead_per_task']:.1f} ms "
              f"({overhead['variants']} build-only variants of 45 nodes: serial "
              f"{overhead['serial_seconds']:.3f} s, one warm Dask worker "
              f"{overhead['dask_seconds']:.3f} s)")
    print()
    print(f"command: {command.strip()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
