"""``stitchmesh build``: build a model file into a mesh file.

Reads the model (``docs/model.md``), meshes and stitches its subareas in order,
checks the result for unstitched or non-conforming interfaces, renumbers the
nodes to minimize the bandwidth (unless ``--no-renumber`` or ``[model]
renumber = false``) and writes the mesh. It prints the composition report (the
paper's Table 1) and the bandwidth before and after renumbering; ``--report``
also writes them as JSON. Nothing is written unless the whole build succeeds,
and every file is written atomically.
"""

from __future__ import annotations

import warnings
from pathlib import Path

from ..errors import OutputPathError
from ..files import check_outputs, output_transaction, write_text
from .common import add_format_options, add_order_options, add_set_option

IMPORTS = ("stitchmesh.model", "stitchmesh.formats")  # run's imports: see cli


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "build", help="build a model file: compose, check, renumber, write",
        description=__doc__.splitlines()[0],
    )
    parser.add_argument("model", type=Path, metavar="MODEL.toml", help="the model file")
    parser.add_argument("-o", "--output", type=Path, metavar="OUT",
                        help="mesh file to write, format from the extension (.vtu, .msh, "
                             ".inp, .xdmf); default [model] output")
    parser.add_argument("--report", type=Path, metavar="REPORT.json",
                        help="also write the report as JSON")
    parser.add_argument("--no-renumber", action="store_true",
                        help="keep the numbering of the stitching (Theorem 2)")
    parser.add_argument("--refine", type=int, default=None, metavar="K",
                        help="multiply every subarea's divisions by K (overrides "
                             "[model] refine)")
    add_order_options(parser)
    parser.add_argument("--json", action="store_true",
                        help="print the JSON report instead of the table")
    add_set_option(parser)
    add_format_options(parser)
    parser.set_defaults(func=run)


def run(args) -> int:
    from ..formats import write
    from ..model import build_model, load_model
    from ..stages import Stages
    from .common import (
        check_mesh_output,
        format_options,
        heavy_data_path,
        json_text,
        library_warnings,
        order_options,
        parameter_overrides,
        print_warnings,
        progress_factory,
        require_output_packages,
    )

    order = order_options(args)
    clock = Stages()
    with clock("load"):
        model = load_model(args.model, parameters=parameter_overrides(args.parameters),
                           output=args.output)
    output = model.output
    if output is None:
        raise OutputPathError(f"{str(args.model)!r}: no output file: give -o OUT or "
                              "output = \"...\" in [model]")
    try:
        check_mesh_output(output)
        options = format_options(args, output)
        check_outputs({"-o": output, "--report": args.report,
                       "--hdf5": heavy_data_path(options, output)}, inputs=[args.model])
    except OutputPathError as error:
        if args.output is not None or error.field != "-o":
            raise
        # the path is the model file's, not one of the command line: blame its field
        raise model.error("model.output", f"{str(output)!r}: {error.detail}") from None
    require_output_packages(options, output)
    progress = progress_factory(args.quiet)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = build_model(model, renumber=False if args.no_renumber else None,
                             refine=args.refine, progress=progress, clock=clock, **order)
        report = result.to_dict()
        report["output"] = str(output)
        with progress("writing", None), output_transaction():  # both files or neither
            with clock("write"):
                write(result.mesh, output, **options)
            report["stages"] = clock.to_dict()
            if args.report is not None:
                write_text(args.report, json_text(report))
    print_warnings("build", [*result.warnings, *library_warnings(caught)])
    if args.json:
        print(json_text(report), end="")
        return 0
    print(result.report.table())
    print()
    if result.divisions:
        from ..model.divisions import divisions_table

        print("divisions chosen from the element sizes (all shared sides conform):")
        print(divisions_table(result.divisions))
        print()
    print(summary(result))
    print(clock.line())
    print(f"wrote {output}")
    return 0


def summary(result) -> str:
    """The lines after the table: size, bandwidth, half bandwidth, profile, conformity."""
    data = result.to_dict()
    dofs = data["dofs_per_node"]
    lines = [f"n = {data['n']} nodes, m = {data['m']} elements ({data['cell_type']})"]
    if data["renumbered"]:
        seconds = result.renumbered.seconds
        lines += [
            f"bandwidth max(n_max - n_min): {data['bandwidth_before']} before, "
            f"{data['bandwidth_after']} after renumbering ({data['method']}, {seconds:.2g} s)",
            f"half bandwidth (bandwidth + 1) * V, V = {dofs}: {data['half_bandwidth_before']} "
            f"before, {data['half_bandwidth_after']} after",
            f"profile: {data['profile_before']} before, {data['profile_after']} after",
        ]
    else:
        lines += [
            f"bandwidth max(n_max - n_min): {data['bandwidth_before']} (not renumbered)",
            f"half bandwidth (bandwidth + 1) * V, V = {dofs}: {data['half_bandwidth_before']}",
            f"profile: {data['profile_before']}",
        ]
    lines.append(f"check: {result.conformity.summary()}")
    return "\n".join(lines)
