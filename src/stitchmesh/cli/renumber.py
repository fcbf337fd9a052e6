"""``stitchmesh renumber``: renumber a mesh or a sparsity pattern to minimize the bandwidth.

IN is a mesh file (any format :func:`stitchmesh.io.read` knows; OUT is written
with :func:`stitchmesh.io.write`) or a MatrixMarket ``.mtx`` file (graph mode:
OUT is the input matrix with its rows and columns permuted, in the input's
field and symmetry). The frontal search of :mod:`stitchmesh.renumber` tries
every candidate initial front and keeps the numbering of the smallest half
bandwidth; the summary (or, with ``--json``, one JSON object) gives the
bandwidth, half bandwidth and profile before and after, the winning front and
every candidate.
"""

from __future__ import annotations

import json
from pathlib import Path

from ..errors import InputError, MeshFileError, OutputPathError, ParameterError
from ..files import atomic_output, check_outputs
from .common import RENUMBER_METHODS as METHODS

IMPORTS = ("stitchmesh.formats", "stitchmesh.renumbering")  # run's imports: see cli

_SHOWN_CANDIDATES = 12

ORDER_NAMES = {
    "found": "each new front's nodes as the paper finds them",
    "cm": "Cuthill-McKee (by first numbered neighbour, then degree)",
    "nearest": "by the nearest numbered neighbour in space",
    "bfs": "breadth-first (by first numbered neighbour, then node number)",
    "rcm": "scipy's reverse Cuthill-McKee of the whole component",
    "image": "the mirror image of a screened front's numbering (same bandwidth and profile)",
}
"""What each ``order`` of a candidate row means, for the table's legend."""


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "renumber", help="renumber a mesh or a .mtx pattern to minimize the bandwidth",
        description=__doc__.splitlines()[0],
    )
    parser.add_argument("input", type=Path, metavar="IN", help="a mesh file or a .mtx pattern")
    parser.add_argument("-o", "--output", type=Path, required=True, metavar="OUT",
                        help="where to write the renumbered mesh (or permuted matrix)")
    parser.add_argument("--method", choices=METHODS, default="frontal",
                        help="'paper': fronts numbered in the order found (section 3.4); "
                             "'frontal' (default): Cuthill-McKee order within fronts, reversal, "
                             "refinement on patterns")
    parser.add_argument("--dofs-per-node", type=int, default=None, metavar="V",
                        help="degrees of freedom per node of the half bandwidth "
                             "l = (max h + 1) V; default the space dimension (1 for a .mtx)")
    parser.add_argument("--json", action="store_true", help="print the statistics as JSON")
    parser.set_defaults(func=run)


def _is_matrix_market(path: Path) -> bool:
    return path.suffix.lower() == ".mtx"


def _check_output(args) -> None:
    """A pattern is written as a pattern (``.mtx``), a mesh as a mesh file; never over IN."""
    from .common import check_mesh_output

    if _is_matrix_market(args.input):
        if not _is_matrix_market(args.output):
            raise OutputPathError(
                f"a renumbered .mtx pattern is written as a .mtx "
                f"file, got the extension {args.output.suffix or '(none)'!r}",
                field="-o", value=str(args.output), file=str(args.output))
    else:
        check_mesh_output(args.output)
    check_outputs({"-o": args.output}, inputs=[args.input])


def _write_matrix(path: Path, matrix, field: str, symmetry: str, comment: str) -> None:
    """Write `matrix` with ``scipy.io.mmwrite`` to a temporary file, then move it to `path`."""
    import scipy.io

    with atomic_output(path) as output, open(output.temp, "wb") as stream:
        scipy.io.mmwrite(stream, matrix, comment=comment, field=field, symmetry=symmetry)


def _check_pattern_size(path: Path, rows: int, columns: int, entries: int, layout: str) -> None:
    """Refuse, from the header alone, a pattern that is empty or too large to renumber here."""
    from ..limits import BYTES_PER_MATRIX_ENTRY, BYTES_PER_MATRIX_ROW, check_memory

    if rows == 0 or columns == 0:
        raise MeshFileError(f"the matrix is {rows} x {columns}: there are no rows to renumber",
                            file=path)
    stored = rows * columns if layout != "coordinate" else entries
    check_memory(rows * BYTES_PER_MATRIX_ROW + 2 * stored * BYTES_PER_MATRIX_ENTRY,
                 f"renumbering a {rows:,} x {columns:,} pattern with {stored:,} entries")


def _renumber_matrix(args, progress):
    import scipy.io
    import scipy.sparse as sp

    from ..renumbering import renumber_pattern

    if not args.input.is_file():
        raise FileNotFoundError(f"{str(args.input)!r}: no such file")
    try:
        with progress("reading", None):
            rows, columns, entries, layout, field, symmetry = scipy.io.mminfo(args.input)
            _check_pattern_size(args.input, rows, columns, entries, layout)
            matrix = scipy.io.mmread(args.input)
    except (OSError, ValueError, TypeError, OverflowError) as error:
        if isinstance(error, InputError):
            raise
        raise MeshFileError(f"not a readable MatrixMarket file ({error})", file=args.input) \
            from None
    if layout != "coordinate":
        matrix = sp.csr_matrix(matrix)
    with progress("renumbering", None):
        result = renumber_pattern(matrix, method=args.method, dofs_per_node=args.dofs_per_node)
    # A symmetric permutation keeps the symmetry: mmwrite stores one triangle again.
    permuted = result.permuted(matrix).tocoo()
    comment = (f"renumbered by stitchmesh ({args.method}): bandwidth {result.bandwidth_before}"
               f" -> {result.bandwidth_after}, from {args.input.name}")
    with progress("writing", None):
        _write_matrix(args.output, permuted, field, symmetry, comment)
    return result


def _renumber_mesh(args, progress):
    from ..formats import write
    from ..renumbering import renumber
    from .common import read_mesh

    with progress("reading", None):
        mesh = read_mesh(args.input)
    with progress("renumbering", None):
        result = renumber(mesh, dofs_per_node=args.dofs_per_node, method=args.method)
    with progress("writing", None):
        write(result.mesh, args.output)
    return result


def run(args) -> int:
    from .common import progress_factory

    if args.dofs_per_node is not None and args.dofs_per_node < 1:
        raise ParameterError(field="--dofs-per-node", value=args.dofs_per_node,
                             expected="a positive integer")
    _check_output(args)
    progress = progress_factory(args.quiet)
    if _is_matrix_market(args.input):
        result = _renumber_matrix(args, progress)
    else:
        result = _renumber_mesh(args, progress)
    facts = result.to_dict()
    facts.update(input=str(args.input), output=str(args.output))
    if args.json:
        print(json.dumps(facts, allow_nan=False))
        return 0
    print(_summary(facts))
    return 0


def _winning_order(facts: dict) -> str:
    orders = [row["order"] for row in facts["candidates"]
              if row["winner"] and row["front"] == facts["front"]["name"]]
    return f", order {orders[0]}" if orders else ""


def _summary(facts: dict) -> str:
    what = f"n = {facts['n']}" + (f", m = {facts['m']}" if "m" in facts else "")
    lines = [
        f"{facts['input']} ({facts['mode']}, {what}) -> {facts['output']}",
        f"method {facts['method']}, {len(facts['candidates'])} candidate fronts, "
        f"{facts['seconds']:.3f} s",
        f"bandwidth       {facts['bandwidth_before']:>12} -> {facts['bandwidth_after']}",
        f"half bandwidth  {facts['half_bandwidth_before']:>12} -> "
        f"{facts['half_bandwidth_after']}  (V = {facts['dofs_per_node']})",
        f"profile         {facts['profile_before']:>12} -> {facts['profile_after']}",
        f"winning front   {facts['front']['name']} ({facts['front']['kind']}, "
        f"{facts['front']['size']} nodes{_winning_order(facts)})",
        "",
        f"{'front':<40} {'order':<8} {'kind':<11} {'size':>7} {'l':>9} {'bandwidth':>10} "
        f"{'profile':>12} refined",
    ]
    ranked = sorted(facts["candidates"],
                    key=lambda row: (row["abandoned"], row["bandwidth"], row["profile"] or 0))
    for row in ranked[:_SHOWN_CANDIDATES]:
        band = (">" if row["abandoned"] else "") + str(row["bandwidth"])
        prof = "abandoned" if row["abandoned"] else str(row["profile"])
        refined = "" if row["refined_bandwidth"] is None else (
            f" {row['refined_bandwidth']} / {row['refined_profile']}")
        mark = " (winner)" if row["winner"] else ""
        lines.append(f"{row['front'][:40]:<40} {row['order']:<8} {row['kind']:<11} "
                     f"{row['size']:>7} {row['l']:>9} {band:>10} {prof:>12}{refined}{mark}")
    if len(ranked) > _SHOWN_CANDIDATES:
        lines.append(f"... {len(ranked) - _SHOWN_CANDIDATES} more (see --json)")
    shown = dict.fromkeys(row["order"] for row in ranked[:_SHOWN_CANDIDATES])
    lines.append("order: " + "; ".join(f"{name} = {ORDER_NAMES.get(name, name)}"
                                       for name in shown))
    return "\n".join(lines)
