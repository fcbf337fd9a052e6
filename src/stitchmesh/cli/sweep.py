"""``stitchmesh sweep``: build (and solve) a model over ranges of its parameters, on Dask.

Every combination of the ``--vary NAME=START:STOP:COUNT`` ranges (parameters
of the model's ``[parameters]`` table; COUNT values evenly spaced from START
to STOP) is one variant, built, renumbered (unless ``--no-renumber``) and,
when a ``--quantity`` needs it, solved, as one task on a local Dask cluster
of ``--workers`` processes (default 2; 0 runs them one after another in this
process, without Dask), or on an existing cluster with ``--scheduler
ADDRESS``. ``--quantity`` (repeatable, or comma-separated) chooses what is
collected: nodes, elements, bandwidth, half_bandwidth, profile, dofs,
max_displacement, max_von_mises, max_temperature, max_flux, error_estimate,
solve_seconds, stress:SET[:C], reaction:SET[:C] (default: nodes, elements,
bandwidth and, with a [material] table, the largest displacement and von Mises
stress, or temperature and heat flux). A variant that fails (a notch that does
not fit at some radius) is recorded with its error and the others go on.
Results are cached per variant (``--cache DIR``, default ``.stitchmesh-cache``
in the current directory; ``--no-cache``), so a sweep that was stopped resumes
where it stopped. ``-o RESULTS.csv`` (or ``.parquet``, with pyarrow) writes
the table, ``--plot FIG.png`` each quantity against each varied parameter;
``--json`` prints the rows as JSON. Needs ``pip install 'stitchmesh[sweep]'``
(dask[distributed]) unless ``--workers 0``.
"""

from __future__ import annotations

import sys
from pathlib import Path

from .common import SOLVERS, add_set_option

DEFAULT_WORKERS = 2
SCHEDULER_TIMEOUT = 5.0
"""``stitchmesh.sweep.SCHEDULER_TIMEOUT``, written out so that ``--help`` imports no numpy."""
DEFAULT_CACHE = ".stitchmesh-cache"
_LISTED_FAILURES = 10


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "sweep", help="build and solve a model over ranges of its parameters, on Dask",
        description=__doc__.splitlines()[0],
    )
    parser.add_argument("model", type=Path, metavar="MODEL.toml", help="the model file")
    parser.add_argument("--vary", action="append", default=[], required=True,
                        metavar="NAME=START:STOP:COUNT",
                        help="a parameter of [parameters] and its COUNT values from START "
                             "to STOP; repeatable (every combination is run)")
    parser.add_argument("--quantity", action="append", default=None, metavar="Q",
                        help="what to collect (repeatable or comma-separated): nodes, "
                             "elements, bandwidth, half_bandwidth, profile, dofs, "
                             "max_displacement, max_von_mises, max_temperature, max_flux, "
                             "error_estimate, solve_seconds, stress:SET[:C], "
                             "reaction:SET[:C]")
    parser.add_argument("-o", "--output", type=Path, default=None, metavar="RESULTS.csv",
                        help="the result table (.csv, or .parquet with pyarrow)")
    parser.add_argument("--plot", type=Path, default=None, metavar="FIG.png",
                        help="each quantity against each varied parameter (.png, .svg, "
                             ".pdf; needs matplotlib)")
    parser.add_argument("--workers", type=int, default=DEFAULT_WORKERS, metavar="N",
                        help=f"worker processes of the local Dask cluster (default "
                             f"{DEFAULT_WORKERS}, at most 4 per core); 0 runs the variants in this "
                             f"process")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="use the Dask cluster of this scheduler (tcp://host:8786) "
                             "instead of a local one (--workers is then ignored)")
    parser.add_argument("--scheduler-timeout", type=float, default=SCHEDULER_TIMEOUT,
                        metavar="S", help=f"seconds to wait for the scheduler to answer "
                                          f"(default {SCHEDULER_TIMEOUT:g})")
    parser.add_argument("--cache", type=Path, default=Path(DEFAULT_CACHE), metavar="DIR",
                        help=f"the cache of finished variants (default {DEFAULT_CACHE})")
    parser.add_argument("--no-cache", action="store_true",
                        help="neither read nor write the cache")
    parser.add_argument("--solver", choices=SOLVERS, default="auto",
                        help="as for stitchmesh solve (default auto)")
    parser.add_argument("--recovery", choices=("spr", "average"), default="spr",
                        help="nodal stresses by patch recovery (default) or averaging")
    parser.add_argument("--no-renumber", action="store_true",
                        help="keep the numbering of the stitching")
    parser.add_argument("--refine", type=int, default=None, metavar="K",
                        help="multiply every subarea's divisions by K (overrides "
                             "[model] refine)")
    parser.add_argument("--json", action="store_true", help="print the sweep as JSON")
    add_set_option(parser)
    parser.set_defaults(func=run)


def _check_outputs(args) -> None:
    from ..errors import OutputPathError
    from ..files import check_outputs
    from ..plot import FORMATS
    from ..sweep import TABLE_FORMATS
    from .common import check_output_file

    if args.output is not None:
        check_output_file(args.output, TABLE_FORMATS,
                          f"the table is written as {', '.join(TABLE_FORMATS)}", [args.model])
    if args.plot is not None and args.plot.suffix.lower() not in FORMATS:
        raise OutputPathError(f"the plot is written as {', '.join(FORMATS)}, got the "
                              f"extension {args.plot.suffix or '(none)'!r}", field="--plot",
                              value=str(args.plot), file=str(args.plot))
    check_outputs({"-o": args.output, "--plot": args.plot}, inputs=[args.model])
    if not args.no_cache:
        from ..sweep import check_cache

        check_cache(args.cache, field="--cache")


def _value(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def _table(result) -> list[str]:
    plan = result.plan
    names = [*plan.names, "status", *plan.settings.quantities]
    lines = ["| " + " | ".join(names) + " |", "|" + "---:|" * len(names)]
    for row in result.rows:
        lines.append("| " + " | ".join(_value(row[n]) for n in names) + " |")
    return lines


def _failures(result) -> list[str]:
    lines = []
    bad = [row for row in result.rows if row["status"] != "ok"]
    for row in bad[:_LISTED_FAILURES]:
        where = ", ".join(f"{n}={_value(row[n])}" for n in result.plan.names)
        error = row["error"] or {}
        lines.append(f"{row['status']}: variant {row['index']} ({where}): "
                     f"{error.get('class')}: {error.get('message')}")
    if len(bad) > _LISTED_FAILURES:
        lines.append(f"... and {len(bad) - _LISTED_FAILURES} more (see the table)")
    return lines


def run(args) -> int:
    from ..files import output_transaction
    from ..optional import require
    from ..sweep import (
        Range,
        check_scheduler,
        check_workers,
        prepare_sweep,
        require_distributed,
        require_pyarrow,
        run_sweep,
        sweep_figure,
        write_table,
    )
    from .common import json_text, parameter_overrides, print_warnings, progress_factory

    ranges = [Range.parse(text, field="--vary") for text in args.vary]
    check_workers(args.workers, field="--workers", way_out="--scheduler")
    if not (0 < args.scheduler_timeout < float("inf")):
        from ..errors import ParameterError

        raise ParameterError(field="--scheduler-timeout", value=args.scheduler_timeout,
                             expected="a positive number of seconds")
    _check_outputs(args)
    request = prepare_sweep(args.model, ranges, args.quantity,
                            fixed=parameter_overrides(args.parameters),
                            renumber=False if args.no_renumber else None, refine=args.refine,
                            solver=args.solver, recovery=args.recovery)
    # the optional packages: after the arguments and the model file, before any work
    if args.output is not None and args.output.suffix.lower() == ".parquet":
        require_pyarrow()
    if args.workers > 0 or args.scheduler is not None:
        require_distributed("a sweep on Dask (--workers 0 runs it in this process, without "
                            "Dask)")
    if args.plot is not None:
        require("matplotlib.backends.backend_agg", "sweep --plot")
    if args.scheduler is not None:
        check_scheduler(args.scheduler, args.scheduler_timeout, field="--scheduler")
    plan = request.plan()
    result = run_sweep(plan, workers=args.workers, scheduler=args.scheduler,
                       cache=None if args.no_cache else args.cache,
                       progress=progress_factory(args.quiet), timeout=args.scheduler_timeout)
    with output_transaction():
        if args.output is not None:
            write_table(result, args.output)
        if args.plot is not None:
            from ..plot import save_figure

            save_figure(sweep_figure(result, args.model.stem), args.plot)
    warned = [f"variant {row['index']}: {message}" for row in result.rows
              for message in row["warnings"]]
    print_warnings("sweep", dict.fromkeys(warned))
    report = {**result.to_dict(),
              "output": None if args.output is None else str(args.output),
              "plot": None if args.plot is None else str(args.plot),
              "cache": None if args.no_cache else str(args.cache)}
    status = 1 if result.count("error") else 0
    if status:
        print(f"stitchmesh sweep: {result.count('error')} variant(s) ended in an internal "
              "error (a bug, or a worker that died); the table records them", file=sys.stderr)
    if args.json:
        print(json_text(report), end="")
        return status
    varied = ", ".join(f"{r.name} ({r.count})" for r in plan.ranges)
    lines = [f"{args.model.stem}: {len(result.rows)} variants of {varied}: "
             f"{result.count('ok')} ok, {len(result.rows) - result.count('ok')} failed; "
             f"{result.computed} computed, {result.cached} from the cache; "
             f"{result.seconds:.3g} s, {result.where}"]
    if args.output is None:
        lines.extend(_table(result))
    lines.extend(_failures(result))
    written = [str(p) for p in (args.output, args.plot) if p is not None]
    if written:
        lines.append(f"wrote {', '.join(written)}")
    print("\n".join(lines))
    return status


def main(argv: list[str] | None = None) -> int:
    """``stitchmesh sweep ARGS``: the exit status of the command line with `argv`."""
    from . import main as stitchmesh_main

    return stitchmesh_main(["sweep", *(sys.argv[1:] if argv is None else argv)])
