"""``stitchmesh converge``: solve a model file at refine = 1, 2, 4, ... and extrapolate.

Solves the model with every subarea's divisions multiplied by each level
(``--levels``, default 1 2 4, times the file's own ``[model] refine``), or,
with ``--tolerance T``, doubling until the uncertainty of the extrapolated
value is at most ``T`` of it; ``--max-nodes`` skips levels predicted larger.
Prints one row per level (nodes, DOFs, the quantity, its change, the ZZ error
estimate), the observed order, the Richardson-extrapolated value and its
uncertainty (:mod:`stitchmesh.fem.convergence`); ``--json`` prints the same as
JSON. ``-o PLOT.png`` (or ``--plot``: ``MODEL-convergence.png`` in the current
directory) draws the convergence plot (needs matplotlib).
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

from .common import MAX_STUDY_NODES as MAX_NODES
from .common import SOLVERS, add_order_options, add_set_option, check_output_file


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "converge", help="solve a model at refine = 1, 2, 4: order, extrapolated value, plot",
        description=__doc__.splitlines()[0],
    )
    parser.add_argument("model", type=Path, metavar="MODEL.toml", help="the model file")
    parser.add_argument("--quantity", default="max_von_mises", metavar="Q",
                        help="max_von_mises (default), max_displacement, max_temperature, "
                             "stress:SET[:xx|yy|zz|xy|yz|xz], reaction:SET[:x|y|z]")
    parser.add_argument("--levels", type=int, nargs="+", default=[1, 2, 4], metavar="K",
                        help="refine factors, each twice the one before (default 1 2 4); "
                             "others are refused")
    parser.add_argument("--tolerance", type=float, default=None, metavar="T",
                        help="double the refinement until the uncertainty is at most T "
                             "(relative) of the extrapolated value")
    parser.add_argument("--max-nodes", type=int, default=MAX_NODES, metavar="N",
                        help=f"solve no level predicted to have more nodes (default "
                             f"{MAX_NODES})")
    parser.add_argument("--solver", choices=SOLVERS, default="auto",
                        help="as for stitchmesh solve (default auto)")
    parser.add_argument("--recovery", choices=("spr", "average"), default="spr",
                        help="nodal stresses by patch recovery (default) or averaging")
    parser.add_argument("--no-renumber", action="store_true",
                        help="keep the numbering of the stitching")
    parser.add_argument("-o", "--output", type=Path, default=None, metavar="PLOT.png",
                        help="draw the convergence plot (.png, .svg, .pdf)")
    parser.add_argument("--plot", action="store_true",
                        help="draw the plot to MODEL-convergence.png in the current directory")
    parser.add_argument("--json", action="store_true", help="print the study as JSON")
    add_order_options(parser)
    add_set_option(parser)
    parser.set_defaults(func=run)


def _plot_path(args) -> Path | None:
    from ..plot import FORMATS

    path = args.output
    if path is None and args.plot:
        path = Path(f"{args.model.stem}-convergence.png")
    if path is not None:
        check_output_file(path, FORMATS, f"the plot is written as {', '.join(FORMATS)}",
                          [args.model])
    return path


def _table(study) -> list[str]:
    rows = ["| refine | nodes | elements | DOFs | value | change | ZZ estimate | seconds |",
            "|---:|---:|---:|---:|---:|---:|---:|---:|"]
    previous = None
    for level in study.levels:
        change = "" if previous is None else f"{level.value - previous:+.4g}"
        estimate = "" if level.error_estimate is None else f"{100 * level.error_estimate:.3g} %"
        rows.append(f"| {level.refine} | {level.n} | {level.m} | {level.dofs} | "
                    f"{level.value:.6g} | {change} | {estimate} | {level.seconds:.3g} |")
        previous = level.value
    return rows


def run(args) -> int:
    from ..fem.convergence import Quantity, convergence_figure, model_study
    from ..files import check_outputs
    from ..optional import require
    from .common import (
        json_text,
        library_warnings,
        order_options,
        parameter_overrides,
        print_warnings,
        progress_factory,
    )

    order = order_options(args)
    quantity = Quantity.parse(args.quantity)
    plot = _plot_path(args)
    check_outputs({"-o": plot}, inputs=[args.model])
    if plot is not None:  # before the solves, not after them
        require("matplotlib", "the convergence plot (-o, --plot)")
    progress = progress_factory(args.quiet)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        study, messages = model_study(
            args.model, quantity, levels=args.levels, tolerance=args.tolerance,
            max_nodes=args.max_nodes, solver=args.solver, recovery=args.recovery,
            renumber=False if args.no_renumber else None, progress=progress,
            parameters=parameter_overrides(args.parameters), **order)
    print_warnings("converge", [*messages, *dict.fromkeys(library_warnings(caught))])
    if plot is not None:
        from ..plot import save_figure

        figure = convergence_figure(study, f"{args.model.stem}: {study.quantity}")
        save_figure(figure, plot)
    report = {"model": str(args.model), **study.to_dict(),
              "plot": None if plot is None else str(plot)}
    if args.json:
        print(json_text(report), end="")
        return 0
    ex = study.extrapolation
    lines = [f"{args.model.stem}: {study.quantity}", *_table(study)]
    if ex.order is not None:
        lines.append(f"observed order {ex.order:.3g}; extrapolated {ex.value:.6g} ± "
                     f"{ex.uncertainty:.2g} ({100 * study.relative_uncertainty:.2g} %)")
    else:
        spread = "" if ex.uncertainty is None else f" ± {ex.uncertainty:.2g}"
        lines.append(f"no observed order ({ex.note}); finest value {ex.value:.6g}{spread}")
    lines.append(f"stopped: {study.stopped}" + (f" (tolerance {args.tolerance:g})"
                                               if args.tolerance is not None else ""))
    if plot is not None:
        lines.append(f"wrote {plot}")
    print("\n".join(lines))
    return 0


def main(argv: list[str] | None = None) -> int:
    """``stitchmesh converge ARGS``: the exit status of the command line with `argv`."""
    from . import main as stitchmesh_main

    return stitchmesh_main(["converge", *(sys.argv[1:] if argv is None else argv)])
