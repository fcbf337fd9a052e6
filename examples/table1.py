"""Reproduce Table 1 of the paper: the composition of example 2 (section 5).

A quarter of a prism with a spherical cavity and a cylindrical recess, stitched
from six subareas of three types (1 box, 2 box with a spherical notch, 3 box
with a lateral cylindrical recess). The geometry is described, with where it
departs from the paper, in ``table1.md`` next to this file.

Run::

    python examples/table1.py            # the table
    python examples/table1.py --json     # the report as JSON
    python examples/table1.py --output table1.vtu   # also write the mesh (meshio)
    python examples/table1.py --layout top          # the other placement of rows 5-6
"""

from __future__ import annotations

import argparse

from stitchmesh import Mesh, box, box_with_cylindrical_recess, box_with_spherical_notch, compose

# Dimensions (any consistent unit). Every element edge on a shared face is 0.25 long.
A = B = C = 1.0  # the notched box [0, A] x [0, B] x [0, C]
NOTCH_RADIUS = 0.5  # the cavity: a sphere centred at the origin
LENGTH = 1.25  # the plain box continuing the notched box along x
RECESS_WIDTH = 3.0  # the recess boxes stand on the face y = B: y in [B, B + RECESS_WIDTH]
RECESS_RADIUS = 0.6  # radius of the cylindrical recess, its axis parallel to x
LAYOUTS = ("edge", "top")


def _recess_part(layout: str, depth: float, layers: int, x0: float, name: str) -> Mesh:
    """A type-3 subarea over x in [x0, x0 + depth], with the recess axis along x.

    ``"edge"``: on the face y = B of the notched box (or plain box), over
    z in [0, C], with a quarter cylinder along its edge y = B + RECESS_WIDTH,
    z = 0 (a half cylinder once the quarter model is mirrored in z = 0). The
    recess box is built in its own frame (recess axis along z, recess in the
    corner x = 0 of its face y = height) and turned by -90 degrees about y:
    its x, y, z axes become the global z, y, -x axes.

    ``"top"``: on the top face z = C over y in [0, B], with a half cylinder
    along the middle of its top face. Its frame is turned by 120 degrees about
    (1, 1, 1): its x, y, z axes become the global y, z, x axes.
    """
    if layout == "edge":
        local = box_with_cylindrical_recess((C, RECESS_WIDTH, depth), RECESS_RADIUS,
                                            (4, 12, layers, 3), name=name, recess_x=0.0)
        return local.rotated(-90.0, axis="y").translated((x0 + depth, B, 0.0))
    local = box_with_cylindrical_recess((B, 1.5, depth), 0.35, (4, 6, layers, 3), name=name)
    return local.rotated(120.0, axis=(1.0, 1.0, 1.0)).translated((x0, 0.0, C))


def subareas(layout: str = "edge") -> list[Mesh]:
    """The six subareas of Table 1, in the order of stitching.

    `layout` places the two recess boxes (rows 5 and 6), see ``table1.md``:
    ``"edge"`` (default) beside the notched box and the plain box, ``"top"``
    on top of them. Both give the paper's counts.
    """
    if layout not in LAYOUTS:
        raise ValueError(f"layout: expected one of {list(LAYOUTS)}, got {layout!r}")
    notched = box_with_spherical_notch((A, B, C), NOTCH_RADIUS, (4, 3), name="2: notched box")
    plain = box((LENGTH, B, C), (5, 4, 4), origin=(A, 0.0, 0.0), name="1: box")
    return [
        notched,  # row 1
        plain,  # row 2: on the notched box's far face x = A
        notched.mirrored("y").with_name("2: notched box, mirrored"),  # row 3: on y = 0
        plain.mirrored("y").with_name("1: box, mirrored"),  # row 4: on rows 2 and 3
        _recess_part(layout, A, 4, 0.0, "3: recess box"),  # row 5: on row 1
        _recess_part(layout, LENGTH, 5, A, "3: recess box"),  # row 6: on rows 2 and 5
    ]


PAPER = [  # (elements, nodes, stitched, new nodes) of Table 1
    (144, 244, 0, 244),
    (80, 150, 25, 125),
    (144, 244, 36, 208),
    (80, 150, 50, 100),
    (192, 340, 25, 315),
    (240, 408, 93, 315),
]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print the report as JSON")
    parser.add_argument("--output", help="write the composed mesh to this file (meshio)")
    parser.add_argument("--layout", choices=LAYOUTS, default="edge",
                        help="where the recess boxes go (default: edge)")
    args = parser.parse_args(argv)

    mesh, report = compose(subareas(args.layout), name="table1")
    ours = [(s.elements, s.nodes, s.stitched, s.new_nodes) for s in report.steps]
    same = sum(row == paper for row, paper in zip(ours, PAPER, strict=True))
    if args.json:
        print(report.to_json(indent=2))
    else:
        print(report.table())
        print(f"\nrows equal to the paper's Table 1: {same} of {len(PAPER)}; "
              f"composed mesh: n = {mesh.n}, m = {mesh.m} (paper: 1307, 880)")
    if args.output:
        import meshio

        meshio.Mesh(mesh.points, [(mesh.cell_type, mesh.cells)]).write(args.output)
    return 0 if same == len(PAPER) else 1


if __name__ == "__main__":
    raise SystemExit(main())
