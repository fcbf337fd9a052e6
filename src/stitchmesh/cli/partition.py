"""``stitchmesh partition``: split a mesh into K parts for a distributed solver.

MESH|MODEL is a mesh file (any format :func:`stitchmesh.io.read` knows) or a
``.toml`` model file, built as ``stitchmesh build`` does. The cells are split
by METIS (pymetis: ``pip install 'stitchmesh[partition]'``) on the dual graph,
each part's nodes are renumbered by the frontal method with its interface
nodes last, and OUT is written: ``.msh`` (Gmsh 4.1 with partitioned entities,
with ``--ghosts`` also each partition's ghost cells),
``.vtu`` or ``.xdmf`` (with the cell array ``partition``). The report gives the
edge cut, the imbalance and, per part, the cells, nodes (interior and
interface) and bandwidths; ``--json`` prints it as one JSON object.
:mod:`stitchmesh.partition` says how the numbering is laid out.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import OutputPathError, ParameterError
from .common import add_file_options, add_set_option


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "partition", help="split a mesh or model into K parts (METIS) for distributed solvers",
        description=__doc__.splitlines()[0],
    )
    parser.add_argument("source", metavar="MESH|MODEL", type=Path,
                        help="a mesh file or a .toml model file")
    parser.add_argument("-n", "--parts", type=int, required=True, metavar="K",
                        help="the number of parts, 1 to the number of cells")
    parser.add_argument("-o", "--output", type=Path, required=True, metavar="OUT",
                        help="the partitioned mesh: .msh (Gmsh 4.1), .vtu or .xdmf")
    parser.add_argument("--tries", type=int, default=None, metavar="T",
                        help="METIS runs of each algorithm (k-way, recursive bisection), with "
                             "seeds 1 .. T; the smallest balanced edge cut is kept (default 5, at "
                             "most 100)")
    parser.add_argument("--ghosts", action="store_true",
                        help="a .msh file also lists each partition's ghost cells (the cells "
                             "of other parts that share a node with it)")
    parser.add_argument("--json", action="store_true", help="print the report as JSON")
    add_set_option(parser)
    add_file_options(parser)
    parser.set_defaults(func=run)


def load(source: Path, parameters: dict, progress):
    """The mesh of a mesh file, or of a model file built without renumbering."""
    if source.suffix.lower() != ".toml":
        from .common import read_mesh

        with progress("reading", None):
            return read_mesh(source)
    from ..model import build_model, load_model

    return build_model(load_model(source, parameters=parameters), renumber=False,
                       progress=progress).mesh


def run(args) -> int:
    from ..files import check_outputs
    from ..partition import (
        METIS_SEEDS,
        PARTITION_FORMATS,
        check_seeds,
        partition,
        require_pymetis,
        write_partitioned,
    )
    from .common import (
        check_output_file,
        file_options,
        heavy_data_path,
        json_text,
        parameter_overrides,
        progress_factory,
        require_output_packages,
    )

    if args.parts < 1:
        raise ParameterError(field="-n", value=args.parts,
                             expected="a positive number of parts")
    if args.tries is not None and args.tries < 1:
        raise ParameterError(field="--tries", value=args.tries, expected="a positive integer")
    seeds = check_seeds(METIS_SEEDS if args.tries is None else range(1, args.tries + 1),
                        field="--tries")
    if args.ghosts and args.output.suffix.lower() != ".msh":
        raise OutputPathError(f"--ghosts applies to Gmsh files (.msh) only, not to "
                              f"{str(args.output)!r}", field="--ghosts", file=str(args.output))
    options = file_options(args, args.output)
    if options.get("file_format") == "gmsh22":
        raise OutputPathError("partitioned meshes are written as Gmsh 4.1: MSH 2.2 has no "
                              "partitioned entities (drop --format gmsh22, or write .vtu or "
                              ".xdmf)", field="--format", file=str(args.output))
    check_output_file(args.output, PARTITION_FORMATS, "expected a .msh, .vtu or .xdmf file",
                      [args.source])
    check_outputs({"--hdf5": heavy_data_path(options, args.output)},
                  inputs=[args.source, args.output])
    parameters = parameter_overrides(args.parameters)
    if parameters and args.source.suffix.lower() != ".toml":
        raise ParameterError("--set applies to model files (.toml) only", field="--set",
                             value=next(iter(parameters)))
    if not args.source.exists():
        raise FileNotFoundError(f"{str(args.source)!r}: no such file")
    require_output_packages(options, args.output)
    require_pymetis()  # after the arguments and the input, before any work: exit 2
    progress = progress_factory(args.quiet)
    mesh = load(args.source, parameters, progress)
    if args.parts > mesh.m:
        raise ParameterError(field="-n", value=args.parts,
                             expected=f"at most the number of cells, {mesh.m}")
    result = partition(mesh, args.parts, seeds=seeds, progress=progress)
    with progress("writing", None):
        write_partitioned(result, args.output, binary=options.get("binary", True),
                          ghosts=args.ghosts, data_format=options.get("data_format"))
    report = result.to_dict()
    report.update(input=str(args.source), output=str(args.output))
    if args.json:
        print(json_text(report), end="")
        return 0
    print(summary(report))
    print(f"wrote {args.output}")
    return 0


def summary(report: dict) -> str:
    """The text report: sizes, edge cut, imbalance, and one row per part."""
    lines = [
        f"{report['input']}: n = {report['n']} nodes, m = {report['m']} elements "
        f"({report['cell_type']})",
        f"{report['k']} parts ({report['method']}): edge cut {report['edge_cut']} (facets "
        f"between parts), imbalance {100 * report['imbalance']:.1f} % (cells per part "
        f"{report['smallest_part']} to {report['largest_part']})",
        f"interface: {report['interface_nodes']} nodes, numbered last "
        f"({report['interface_first']} to {report['n'] - 1}); part p's local numbering is its "
        "nodes in increasing number",
        "",
        f"{'part':>4} {'cells':>8} {'nodes':>8} {'interior':>9} {'interface':>9} "
        f"{'interior numbers':>17} {'pieces':>6} {'bandwidth':>9} {'interior bw':>11} "
        f"{'frontal bw':>10}",
    ]
    for row in report["parts"]:
        numbers = ("-" if row["interior_first"] is None
                   else f"{row['interior_first']}-{row['interior_last']}")
        lines.append(
            f"{row['part']:>4} {row['cells']:>8} {row['nodes']:>8} {row['interior']:>9} "
            f"{row['interface']:>9} {numbers:>17} {row['components']:>6} "
            f"{row['bandwidth']:>9} {row['interior_bandwidth']:>11} "
            f"{row['frontal_bandwidth']:>10}")
    if report["disconnected_parts"]:
        lines.append(f"{report['disconnected_parts']} parts are in more than one piece "
                     "(pieces > 1)")
    lines.append(f"METIS {report['seconds_partition']:.2f} s, renumbering "
                 f"{report['seconds_renumber']:.2f} s")
    return "\n".join(lines)
