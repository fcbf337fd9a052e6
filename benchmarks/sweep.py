"""A parameter sweep on local Dask workers against the same variants one after another.

The sweep: ``examples/plate_hole_tension.toml`` at ``n`` elements per side
(``--n``, default 64: 8,385 nodes, about a second per build and solve on
the development machine), its hole radius varied over ``--variants`` values
(default 16) from 0.5 to 3.5; each variant is built, renumbered and solved
(banded Cholesky), collecting nodes, elements, bandwidth, the largest
displacement and the largest von Mises stress. Three runs of the same plan,
in one process, one after another, without the cache:

- ``serial``: :func:`stitchmesh.sweep.run_sweep` with ``workers=0`` (each
  variant in this process, as a shell loop would, without the start-up);
- ``dask W``: a local cluster of ``--workers`` processes
  (:func:`stitchmesh.sweep.local_cluster`, timed apart as *start*), then the
  sweep on it (*run*);
- ``dask 1`` (unless ``--no-single``): the same with one worker, whose run
  time less the serial time, per task, is the overhead of a Dask task
  (submitting, pickling the resolved model, the worker's first imports,
  collecting the result).

Reported: wall seconds, the sum of the tasks' own seconds, the speed-up of
each run over ``serial`` (with and without the cluster's start), and the
overhead per task two ways: ``(W * run - sum of task seconds) / N`` (worker
time not spent in tasks, including the idle tail) and, for ``dask 1``,
``(run - serial) / N``. Every BLAS runs on one thread (as Dask's workers do).
The machine's load average (``uptime``) is printed before and after, since
other processes share the cores.

Run: ``python benchmarks/sweep.py [--variants 16] [--n 64] [--workers 2] [--json]``
(needs the ``sweep`` extra: ``pip install -e ".[sweep]"``).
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
    ok = result.count("ok")
    if ok != len(plan.variants):
        raise SystemExit(f"{len(plan.variants) - ok} variants failed: "
                         f"{[r['error'] for r in result.rows if r['status'] != 'ok']}")
    tasks = sum(row["seconds"] for row in result.rows)
    return {"run": "serial" if workers == 0 else f"dask {workers}", "workers": workers,
            "start_seconds": start, "run_seconds": run, "wall_seconds": start + run,
            "task_seconds": tasks, "processes": len({r["worker"] for r in result.rows}),
            "values": [r["max_von_mises"] for r in result.rows],
            "nodes": result.rows[0]["nodes"]}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variants", type=int, default=16, help="hole radii (default 16)")
    parser.add_argument("--n", type=int, default=64, help="elements per side (default 64)")
    parser.add_argument("--workers", type=int, default=2, help="Dask workers (default 2)")
    parser.add_argument("--no-single", action="store_true",
                        help="skip the run on one Dask worker")
    parser.add_argument("--json", action="store_true", help="print the rows as JSON")
    args = parser.parse_args(argv)

    before = load()
    plan = plan_sweep(MODEL, [Range("radius", 0.5, 3.5, args.variants)], QUANTITIES,
                      fixed={"n": args.n})
    runs = [measure(plan, 0), measure(plan, args.workers)]
    if not args.no_single and args.workers != 1:
        runs.append(measure(plan, 1))
    after = load()
    serial = runs[0]
    count, nodes = len(plan.variants), serial["nodes"]
    for row in runs:
        if row["values"] != serial["values"]:
            raise SystemExit(f"{row['run']} gives other results than the serial run")
    for row in runs:
        row["speedup"] = serial["wall_seconds"] / row["wall_seconds"]
        row["speedup_without_start"] = serial["wall_seconds"] / row["run_seconds"]
        row["idle_per_task"] = (None if row["workers"] == 0 else
                                (row["workers"] * row["run_seconds"] - row["task_seconds"])
                                / count)
        row["overhead_per_task"] = (None if row["workers"] != 1 else
                                    (row["run_seconds"] - serial["run_seconds"]) / count)
        del row["values"], row["nodes"]
    command = "python benchmarks/sweep.py " + " ".join(sys.argv[1:] if argv is None else argv)
    if args.json:
        print(json.dumps({"command": command.strip(), "variants": count, "n": args.n,
                          "nodes": nodes, "load_before": before, "load_after": after,
                          "rows": runs}, indent=2))
        return 0
    print(f"{count} variants (hole radius 0.5 .. 3.5), n = {args.n} ({nodes:,} nodes), "
          f"build + renumber + solve each")
    print(f"before: {before}; after: {after}")
    print()
    print("| run | processes | cluster start | run | wall | sum of task seconds | speed-up "
          "| speed-up without start | idle worker s / task | overhead / task |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")

    def seconds(value):
        return "" if value is None else f"{value:.3f} s"

    for row in runs:
        print(f"| {row['run']} | {row['processes']} | {seconds(row['start_seconds'])} | "
              f"{seconds(row['run_seconds'])} | {seconds(row['wall_seconds'])} | "
              f"{seconds(row['task_seconds'])} | {row['speedup']:.2f}x | "
              f"{row['speedup_without_start']:.2f}x | {seconds(row['idle_per_task'])} | "
              f"{seconds(row['overhead_per_task'])} |")
    print()
    print(f"command: {command.strip()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
