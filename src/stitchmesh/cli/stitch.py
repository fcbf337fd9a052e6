"""``stitchmesh stitch``: stitch mesh files in order into one mesh file.

Each file is read with :func:`stitchmesh.io.read` (VTU, Gmsh 2.2/4.1, Abaqus,
XDMF), or, for any other format meshio reads (``.vtk``, ``.med``, ``.mesh``,
``.bdf``, ...), by meshio and then as :func:`stitchmesh.io.read` reads a VTU
file (points and cells of the highest dimension; named sets are kept only by
the formats of :mod:`stitchmesh.io`). The meshes are stitched in the order
given (Theorem 3: each onto the union of those before it), with the
coincidence radius ``--eps`` or the default of each step, and the result is
written atomically. The composition report is printed; node and cell sets of
the same name are joined.
"""

from __future__ import annotations

import warnings
from pathlib import Path

from ..errors import ParameterError
from .common import add_format_options

IMPORTS = ("stitchmesh.composition", "stitchmesh.formats")  # run's imports: see cli


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "stitch", help="stitch mesh files in order into one mesh file",
        description=__doc__.splitlines()[0],
    )
    parser.add_argument("inputs", nargs="+", type=Path, metavar="MESH",
                        help="mesh files, in the order of stitching (at least two)")
    parser.add_argument("-o", "--output", type=Path, required=True, metavar="OUT",
                        help="mesh file to write, format from the extension")
    parser.add_argument("--eps", type=float, default=None,
                        help="coincidence radius (L-infinity distance); default 1e-4 times "
                             "the shortest boundary edge of the two parts of each step")
    parser.add_argument("--report", type=Path, metavar="REPORT.json",
                        help="also write the composition report as JSON")
    parser.add_argument("--json", action="store_true",
                        help="print the report as JSON instead of the table")
    add_format_options(parser)
    parser.set_defaults(func=run)


def run(args) -> int:
    from ..composition import compose
    from ..files import check_outputs, output_transaction, write_text
    from ..formats import write
    from .common import (
        check_mesh_output,
        format_options,
        json_text,
        library_warnings,
        print_warnings,
        progress_factory,
        read_mesh,
    )

    if len(args.inputs) < 2:
        raise ParameterError(f"expected at least two mesh files to stitch, got {len(args.inputs)}")
    check_mesh_output(args.output)
    options = format_options(args, args.output)
    check_outputs({"-o": args.output, "--report": args.report}, inputs=args.inputs)
    progress = progress_factory(args.quiet)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        parts = []
        with progress("reading", len(args.inputs), unit="file") as bar:
            for path in args.inputs:
                parts.append(read_mesh(path))
                bar.update(1)
        with progress("stitching", None):
            mesh, report = compose(parts, eps=args.eps, name=args.output.stem)
        data = {**report.to_dict(), "inputs": [str(p) for p in args.inputs],
                "output": str(args.output), "cell_type": mesh.cell_type}
        with progress("writing", None), output_transaction():  # both files or neither
            write(mesh, args.output, **options)
            if args.report is not None:
                write_text(args.report, json_text(data))
    print_warnings("stitch", library_warnings(caught))
    if args.json:
        print(json_text(data), end="")
        return 0
    print(report.table())
    print(f"\nwrote {args.output}: n = {mesh.n} nodes, m = {mesh.m} elements ({mesh.cell_type})")
    return 0
