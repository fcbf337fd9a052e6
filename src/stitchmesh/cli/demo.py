"""``stitchmesh demo``: build and stitch a small 3D body and write it to a file.

The body is the first four rows of the paper's Table 1: a box with a spherical
notch at a corner, a 4x4x5 box on its far face, their mirror images on the
flat side y = 0, stitched in that order.
"""

from __future__ import annotations

from pathlib import Path


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "demo", help="build and stitch a small 3D example and write it to a file",
        description=__doc__.splitlines()[0],
    )
    parser.add_argument("-o", "--output", default="demo.vtu", type=Path,
                        help="mesh file to write (any format stitchmesh.write knows; "
                             "default demo.vtu)")
    parser.add_argument("--json", action="store_true", help="print the report as JSON")
    parser.set_defaults(func=run)


def demo_parts():
    """The four subareas of the demo, in the order of stitching."""
    from .. import box, box_with_spherical_notch

    notched = box_with_spherical_notch((1.0, 1.0, 1.0), 0.5, (4, 3), name="notched box")
    plain = box((1.25, 1.0, 1.0), (5, 4, 4), origin=(1.0, 0.0, 0.0), name="box")
    return [
        notched,
        plain,
        notched.mirrored("y").with_name("notched box, mirrored"),
        plain.mirrored("y").with_name("box, mirrored"),
    ]


def run(args) -> int:
    from .. import compose, write
    from ..files import check_outputs
    from .common import check_mesh_output

    check_mesh_output(args.output)
    check_outputs({"-o": args.output})
    mesh, report = compose(demo_parts(), name="demo")
    write(mesh, args.output)
    if args.json:
        print(report.to_json(indent=2))
    else:
        print(report.table())
        print(f"\nwrote {args.output}: n = {mesh.n} nodes, m = {mesh.m} hexahedra")
    return 0
