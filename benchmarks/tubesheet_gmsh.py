"""The peer of benchmarks/tubesheet.py: a Gmsh Python script making the same tube sheet.

One transfinite hole cell (four quarter cells, each a quarter-circle notch in a square:
the arc and the two outer sides opposite it, the two radial sides) is built with the
built-in kernel and copied to every lattice position; the duplicates are removed once
(``Geometry.AutoCoherence = 0`` and one ``removeAllDuplicates``, the tuned script), or
by Gmsh's default coherence at every step (``--default``). The mesh is recombined into
quadrangles, extruded into hexahedra in 3D, optionally made quadratic (incomplete:
quad8 / hex20, or complete), renumbered by RCMK and written as binary ``.msh`` 4.1.

Run as ``python benchmarks/tubesheet_gmsh.py --dim 2 -N 10 -o out.msh``; it prints one
JSON line: nodes, elements, bandwidth after renumbering, seconds inside Gmsh.
"""

from __future__ import annotations

import argparse
import json
import math
import time

import gmsh

RADIUS = 0.3
SIDE = 8  # elements along a cell side
RADIAL = 4  # elements from the outer side to the hole


def hole_cell(x0: float, y0: float, radius: float, h: float = 1.0) -> list[int]:
    """The four transfinite quarter surfaces of the hole cell with corner (x0, y0)."""
    geo = gmsh.model.geo
    cx, cy, half = x0 + h / 2, y0 + h / 2, h / 2
    centre = geo.addPoint(cx, cy, 0.0)
    # points on the circle and on the outer square, counter-clockwise from +x
    angles = [0, math.pi / 2, math.pi, 3 * math.pi / 2]
    on_circle = [geo.addPoint(cx + radius * math.cos(a), cy + radius * math.sin(a), 0.0)
                 for a in angles]
    on_side = [geo.addPoint(cx + half * round(math.cos(a)), cy + half * round(math.sin(a)),
                            0.0) for a in angles]
    corners = [geo.addPoint(cx + sx * half, cy + sy * half, 0.0)
               for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))]
    arcs = [geo.addCircleArc(on_circle[k], centre, on_circle[(k + 1) % 4]) for k in range(4)]
    radial = [geo.addLine(on_circle[k], on_side[k]) for k in range(4)]
    surfaces = []
    for k in range(4):
        nxt = (k + 1) % 4
        to_corner = geo.addLine(on_side[k], corners[k])
        from_corner = geo.addLine(corners[k], on_side[nxt])
        loop = geo.addCurveLoop([arcs[k], radial[nxt], -from_corner, -to_corner, -radial[k]])
        surface = geo.addPlaneSurface([loop])
        for curve, count in ((arcs[k], SIDE), (radial[k], RADIAL),
                             (radial[nxt], RADIAL), (to_corner, SIDE // 2),
                             (from_corner, SIDE // 2)):
            geo.mesh.setTransfiniteCurve(abs(curve), count + 1)
        geo.mesh.setTransfiniteSurface(surface, cornerTags=[
            on_circle[k], on_circle[nxt], on_side[nxt], on_side[k]])
        geo.mesh.setRecombine(2, surface)
        surfaces.append(surface)
    return surfaces


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dim", type=int, choices=(2, 3), default=2)
    parser.add_argument("-N", type=int, default=10, help="holes along each side")
    parser.add_argument("--order", type=int, choices=(1, 2), default=1)
    parser.add_argument("--complete", action="store_true",
                        help="complete quadratic cells (quad9/hex27); default quad8/hex20")
    parser.add_argument("--lattice", choices=("square", "staggered", "two-sizes"),
                        default="square")
    parser.add_argument("--layers", type=int, default=2)
    parser.add_argument("--thickness", type=float, default=0.2)
    parser.add_argument("--default", action="store_true",
                        help="Gmsh's default Geometry.AutoCoherence = 1 (not the tuned script)")
    parser.add_argument("-o", "--output", required=True)
    args = parser.parse_args(argv)

    start = time.perf_counter()
    gmsh.initialize(readConfigFiles=False)
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.option.setNumber("General.NumThreads", 1)
    gmsh.model.add("tube_sheet")
    if not args.default:
        gmsh.option.setNumber("Geometry.AutoCoherence", 0)
    surfaces = []
    for j in range(args.N):
        for i in range(args.N):
            radius = 0.2 if args.lattice == "two-sizes" and (i + j) % 2 else RADIUS
            shift = 0.5 if args.lattice == "staggered" and j % 2 else 0.0
            surfaces += hole_cell(i + shift, float(j), radius)
    if not args.default:
        gmsh.model.geo.removeAllDuplicates()
    if args.dim == 3:
        extruded = gmsh.model.geo.extrude([(2, s) for s in surfaces], 0, 0, args.thickness,
                                          numElements=[args.layers], recombine=True)
        volumes = [tag for dim, tag in extruded if dim == 3]
        if not args.default:
            gmsh.model.geo.removeAllDuplicates()  # the lateral faces of neighbouring cells
    gmsh.model.geo.synchronize()
    if args.dim == 3:
        gmsh.model.addPhysicalGroup(3, volumes, name="tube_sheet")
    else:
        gmsh.model.addPhysicalGroup(2, surfaces, name="tube_sheet")
    if args.order == 2:
        gmsh.option.setNumber("Mesh.ElementOrder", 2)
        gmsh.option.setNumber("Mesh.SecondOrderIncomplete", 0 if args.complete else 1)
    gmsh.model.mesh.generate(args.dim)
    old, new = gmsh.model.mesh.computeRenumbering("RCMK")
    gmsh.model.mesh.renumberNodes(old, new)
    gmsh.option.setNumber("Mesh.Binary", 1)
    gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
    gmsh.write(args.output)
    seconds = time.perf_counter() - start

    group = (args.dim, 1)
    tags, _ = gmsh.model.mesh.getNodesForPhysicalGroup(*group)
    types, elements, nodes = gmsh.model.mesh.getElements(args.dim)
    cells = sum(len(e) for e in elements)
    bandwidth = 0
    for etype, connectivity in zip(types, nodes, strict=True):
        per = gmsh.model.mesh.getElementProperties(etype)[3]
        rows = connectivity.reshape(-1, per).astype("int64")
        bandwidth = max(bandwidth, int((rows.max(axis=1) - rows.min(axis=1)).max()))
    gmsh.finalize()
    print(json.dumps({"nodes": len(tags), "elements": int(cells),
                      "bandwidth": bandwidth, "seconds": seconds}))


if __name__ == "__main__":
    main()
