"""``stitchmesh solve``: build a model file and solve its finite element problem.

Builds the mesh of the model (``docs/model.md``; renumbered to narrow the band
unless ``--no-renumber`` or ``[model] renumber = false``), reads its
``[material]``, ``[[support]]`` and ``[[load]]`` tables (``docs/solve.md``),
solves (``--solver auto``, the default, picks banded Cholesky, PARDISO or AMG by
estimated time and memory and says why; see ``docs/solve.md``) and writes the
mesh with displacements, nodal stresses and von Mises stress (or temperatures
and heat fluxes) as ``.vtu`` point data, atomically. ``--json`` prints the
report as JSON: ``dofs``, ``half_bandwidth``, ``band_bytes``, ``solve_seconds``
(factorization plus substitution), ``max_displacement``, ``max_von_mises`` and
more (see :meth:`stitchmesh.fem.Solution.summary`), with the Zienkiewicz-Zhu
error estimate ``error_estimate`` (relative, energy norm), ``estimated_error``
and ``energy_norm``, and ``stages``: the seconds and peak memory
(``peak_bytes``) of each stage, ``build`` (reading the model, meshing,
stitching, checking), ``renumber``, ``assemble``, ``solve``, ``recover``
(stresses and the error estimate) and ``write``; the result file has the
estimate of each cell as cell data ``error_estimate``. ``--recovery average``
averages the cells' stresses at the nodes instead of recovering them by
superconvergent patch recovery. ``--no-renumber`` keeps the numbering of the
stitching (Theorem 2), for comparison: its band is usually far wider.
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

from ..files import check_outputs
from .common import SOLVERS, add_file_options, add_order_options, add_set_option, check_output_file


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "solve", help="build a model file and solve it: elasticity or heat conduction",
        description=__doc__.splitlines()[0],
    )
    parser.add_argument("model", type=Path, metavar="MODEL.toml", help="the model file")
    parser.add_argument("-o", "--output", type=Path, required=True, metavar="RESULT.vtu",
                        help="the result file (.vtu or .xdmf, for ParaView)")
    parser.add_argument("--solver", choices=SOLVERS, default="auto",
                        help="auto (default: by estimated time and memory, for one BLAS "
                             "thread), banded Cholesky, sparse (SuperLU), pardiso or amg "
                             "(extra stitchmesh[solvers]). The banded solver runs BLAS on one "
                             "thread when threadpoolctl is installed (it is in "
                             "stitchmesh[solvers]); without it, set OPENBLAS_NUM_THREADS=1 on "
                             "a busy machine, where OpenBLAS threads can make it 100x slower")
    parser.add_argument("--no-renumber", action="store_true",
                        help="keep the numbering of the stitching (Theorem 2): no "
                             "renumbering, usually a much wider band (for comparison)")
    parser.add_argument("--refine", type=int, default=None, metavar="K",
                        help="multiply every subarea's divisions by K (overrides "
                             "[model] refine)")
    parser.add_argument("--recovery", choices=("spr", "average"), default="spr",
                        help="nodal stresses by superconvergent patch recovery (default) or "
                             "by averaging the cells' values")
    parser.add_argument("--json", action="store_true", help="print the report as JSON")
    add_order_options(parser)
    add_set_option(parser)
    add_file_options(parser, versions=(), ascii=False)
    parser.set_defaults(func=run)


def _megabytes(count: int) -> str:
    return f"{count / 1e6:.3g} MB"


def run(args) -> int:
    from ..fem.modelfile import load_problem, solve_problem
    from ..fem.output import write_solution
    from ..formats import RESULT_FORMATS
    from ..stages import Stages
    from .common import (
        file_options,
        heavy_data_path,
        json_text,
        order_options,
        parameter_overrides,
        progress_factory,
        require_output_packages,
    )

    check_output_file(args.output, RESULT_FORMATS,
                      f"results are written as {', '.join(RESULT_FORMATS)}", [args.model])
    options = file_options(args, args.output)
    check_outputs({"--hdf5": heavy_data_path(options, args.output)},
                  inputs=[args.model, args.output])
    require_output_packages(options, args.output)
    order = order_options(args)
    progress = progress_factory(args.quiet)
    stages = Stages()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with stages("build"):
            build, problem = load_problem(
                args.model, renumber=False if args.no_renumber else None, refine=args.refine,
                progress=stages.progress(progress, {"renumbering": "renumber"}),
                parameters=parameter_overrides(args.parameters), **order)
        with progress("solving", None):
            solution = solve_problem(build.mesh, problem, args.solver, build.model.source,
                                     Path(args.model).read_text(encoding="utf-8"),
                                     recovery=args.recovery, stages=stages)
        with progress("writing", None), stages("write"):
            write_solution(solution, args.output, data_format=options.get("data_format"))
    report = {"model": build.model.name, **solution.summary(),
              "renumbered": build.renumbered is not None, "output": str(args.output),
              "stages": stages.to_dict(), "stage_peaks_own": stages.own_peaks}
    for message in [*build.warnings, *(str(w.message) for w in caught
                                       if issubclass(w.category, UserWarning))]:
        print(f"stitchmesh solve: warning: {message}", file=sys.stderr)
    if args.json:
        print(json_text(report), end="")
        return 0
    numbering = "renumbered" if report["renumbered"] else "not renumbered"
    lines = [
        f"{report['model']}: {report['kind']}, n = {report['n']} nodes, m = {report['m']} "
        f"elements ({numbering})",
        f"{report['dofs']} DOFs, half bandwidth {report['half_bandwidth']}, band "
        f"{_megabytes(report['band_bytes'])}",
        f"{report['solver']} solver: factor {report['factor_seconds']:.3g} s, substitution "
        f"{report['substitution_seconds']:.3g} s, factor storage "
        f"{_megabytes(report['factor_bytes'])}",
    ]
    if report["requested"] == "auto":
        lines.append(f"auto chose {report['reason']}")
    if report["kind"] == "elasticity":
        lines.append(f"max displacement {report['max_displacement']:.6g}, max von Mises "
                     f"{report['max_von_mises']:.6g}")
    else:
        lines.append(f"temperature {report['min_temperature']:.6g} .. "
                     f"{report['max_temperature']:.6g}, max heat flux {report['max_flux']:.6g}")
    lines.append(f"error estimate (Zienkiewicz-Zhu, energy norm, {report['recovery']} "
                 f"stresses): {100 * report['error_estimate']:.3g} %")
    lines.append(f"wrote {args.output}")
    print("\n".join(lines))
    return 0
