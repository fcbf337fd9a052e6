"""``stitchmesh plot``: a picture of a mesh file or a model file (PNG, SVG or PDF).

The picture is the mesh (2D: subareas coloured, node numbers for small meshes;
3D: boundary nodes and edges), or with ``--sparsity`` the node-graph sparsity
pattern before and after renumbering, with ``--renumbering`` the node numbers
before and after renumbering, with ``--node-sets`` the named node sets.
Cells with mid nodes (``line3``, ``quad8``, ``quad9``, ``hexahedron20``,
``hexahedron27``) show their curved edges through the mid nodes, and the mid
nodes as smaller dots than the corners. matplotlib is needed:
``pip install stitchmesh[plot]``.
"""

from __future__ import annotations

import argparse
import errno
from pathlib import Path

from .common import check_output_file

_COLOR_BY = {"cell-set": "cell_set", "quality": "quality", "none": None}


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "plot", help="draw a mesh or model file to a PNG, SVG or PDF picture",
        description=__doc__.splitlines()[0],
    )
    parser.add_argument("source", metavar="MESH|MODEL", type=Path,
                        help="a mesh file (any format stitchmesh.io.read knows) or a .toml "
                             "model file, built as stitchmesh build does (renumbered unless "
                             "the model says renumber = false)")
    parser.add_argument("-o", "--output", required=True, type=Path, metavar="FIG.png",
                        help="the picture to write: .png, .svg or .pdf")
    parser.add_argument("--numbers", action=argparse.BooleanOptionalAction, default=None,
                        help="write the node numbers (default: for 2D and 1D meshes of at most "
                             "150 nodes)")
    view = parser.add_mutually_exclusive_group()
    view.add_argument("--sparsity", action="store_true",
                      help="the sparsity pattern of the node graph before and after renumbering")
    view.add_argument("--renumbering", action="store_true",
                      help="the node numbers before and after renumbering, side by side")
    view.add_argument("--node-sets", action="store_true", help="the named node sets")
    parser.add_argument("--color-by", choices=sorted(_COLOR_BY), default=None,
                        help="fill of the cells: by cell set (subarea; the default, except "
                             "for --renumbering of a large mesh, whose nodes are coloured by "
                             "number), by scaled Jacobian, or none")
    parser.add_argument("--dpi", type=float, default=150.0, help="resolution of a PNG "
                        "(default 150)")
    parser.add_argument("--title", default=None, help="title of the picture (default: the mesh "
                        "name and size; '' for none)")
    parser.set_defaults(func=run)


def _check_dpi(dpi: float) -> None:
    """Refuse at once a resolution that no figure could be drawn at (before the drawing)."""
    import math

    from ..errors import ParameterError, ResourceError
    from ..limits import MAX_PIXEL_SIDE

    if not (math.isfinite(dpi) and dpi > 0):
        raise ParameterError(field="--dpi", value=dpi, expected="a positive number")
    if dpi > MAX_PIXEL_SIDE:
        raise ResourceError(f"{dpi:g} dots per inch make a picture of more than {MAX_PIXEL_SIDE} "
                            "pixels along a side from every figure of an inch or more; "
                            "expected a few hundred", field="--dpi", value=dpi,
                            estimate=dpi, limit=MAX_PIXEL_SIDE)


def load_mesh(source: Path, quiet: bool = False):
    """The mesh to draw and, for a model file, the mesh before renumbering.

    Returns
    -------
    mesh : Mesh
        The mesh of a mesh file, or the mesh a ``.toml`` model file builds (as
        ``stitchmesh build`` writes it: renumbered unless the model says
        ``renumber = false``).
    stitched : Mesh or None
        For a model that renumbers, its mesh in the numbering of the stitching
        (Theorem 2); None otherwise.
    """
    if source.suffix.lower() != ".toml":
        from .common import read_mesh

        return read_mesh(source), None
    from ..model import build_model, load_model
    from .common import progress_factory

    result = build_model(load_model(source), progress=progress_factory(quiet))
    if result.renumbered is None:
        return result.mesh, None
    return result.mesh, result.composed


def renumbered(mesh):
    """`mesh` renumbered by :func:`stitchmesh.renumber.renumber`."""
    from ..renumbering import renumber

    return renumber(mesh).mesh


def run(args) -> int:
    from .. import plot
    from ..plot import FORMATS

    check_output_file(args.output, FORMATS, "expected a .png, .svg or .pdf file",
                      [args.source])
    _check_dpi(args.dpi)
    if not args.source.exists():
        raise FileNotFoundError(errno.ENOENT, "no such file", str(args.source))
    plot.require_matplotlib()  # after the arguments and the input, before any work
    mesh, stitched = load_mesh(args.source, args.quiet)
    style = {} if args.color_by is None else {"color_by": _COLOR_BY[args.color_by]}
    if args.sparsity or args.renumbering:
        before, after = (mesh, renumbered(mesh)) if stitched is None else (stitched, mesh)
        if args.sparsity:
            figure = plot.plot_sparsity(before, after)
        else:
            figure = plot.plot_renumbering(before, after, numbers=args.numbers, **style)
        if args.title:
            figure.suptitle(args.title)
    elif args.node_sets:
        figure = plot.plot_node_sets(mesh, title=args.title).get_figure()
    else:
        figure = plot.plot_mesh(mesh, numbers=args.numbers, title=args.title,
                                **style).get_figure()
    plot.save_figure(figure, args.output, dpi=args.dpi)
    print(f"wrote {args.output}")
    return 0
