"""A full turn of a quad section into hexahedra: stitchmesh.revolve against Gmsh.

The section is the rectangle 1 <= x <= 2, 0 <= y <= 1 in `--divisions` x
`--divisions` quads, turned a full turn about the y axis in `--layers` layers
(default 60 x 60 in 100 layers: 360,000 hexahedra, 372,100 nodes, the seam
closed). stitchmesh builds it with ``revolve(section, 360, layers)`` (the
seam stitched by criterion (2)); Gmsh meshes the same rectangle as a
transfinite, recombined surface and revolves it by its built-in kernel in four
quarter turns (``Extrude {{0, 1, 0}, {0, 0, 0}, Pi/2} {...; Layers{...};
Recombine;}``, as a .geo file would: one revolve must turn less than Pi), the
last quarter's end merged with the first's start. Each time is the best of
`--repeat` runs of the whole construction from the section's description;
extrude of the same section by as many layers is timed as a peer as well.

Run: ``python benchmarks/revolve.py [--divisions 60] [--layers 100] [--repeat 3] [--json]``
(Gmsh from the ``bench`` extra; without it its row says so).
"""

from __future__ import annotations

import argparse
import json

import numpy as np
from timing import best_time  # this folder

import stitchmesh


def section(divisions: int):
    return stitchmesh.quadrilateral([[1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0]],
                                    (divisions, divisions))


def gmsh_revolve(divisions: int, layers: int) -> tuple[int, int]:
    """Nodes and hexahedra of Gmsh's full turn (four quarter turns of layers / 4)."""
    import gmsh

    gmsh.initialize(["-noenv"])
    gmsh.option.setNumber("General.Terminal", 0)
    try:
        geo = gmsh.model.geo
        gmsh.model.add("ring")
        corners = [geo.addPoint(x, y, 0.0) for x, y in ((1, 0), (2, 0), (2, 1), (1, 1))]
        sides = [geo.addLine(corners[k], corners[(k + 1) % 4]) for k in range(4)]
        surface = geo.addPlaneSurface([geo.addCurveLoop(sides)])
        for side in sides:
            geo.mesh.setTransfiniteCurve(side, divisions + 1)
        geo.mesh.setTransfiniteSurface(surface)
        geo.mesh.setRecombine(2, surface)
        current = [(2, surface)]
        for _ in range(4):
            out = geo.revolve(current, 0, 0, 0, 0, 1, 0, np.pi / 2, [layers // 4], [],
                              recombine=True)
            current = [out[0]]
        geo.removeAllDuplicates()
        geo.synchronize()
        gmsh.model.mesh.generate(3)
        gmsh.model.mesh.removeDuplicateNodes()
        tags, nodes = gmsh.model.mesh.getElementsByType(5)[:2]
        # the nodes of the hexahedra (the arcs' centre points on the axis are nodes too)
        hexahedra, nodes = len(tags), len(np.unique(nodes))
    finally:
        gmsh.finalize()
    return nodes, hexahedra


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--divisions", type=int, default=60)
    parser.add_argument("--layers", type=int, default=100, help="a multiple of 4")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    d, layers = args.divisions, args.layers
    if layers % 4:
        parser.error(f"--layers: expected a multiple of 4 (Gmsh turns in quarters), got {layers}")
    expected = (d + 1) ** 2 * layers, d * d * layers
    rows = []
    seconds, mesh = best_time(lambda: stitchmesh.revolve(section(d), 360.0, layers),
                              args.repeat)
    rows.append({"tool": "stitchmesh.revolve", "seconds": seconds, "n": mesh.n, "m": mesh.m})
    seconds, mesh = best_time(lambda: stitchmesh.extrude(section(d), 1.0, layers),
                              args.repeat)
    rows.append({"tool": "stitchmesh.extrude (open, peer)", "seconds": seconds, "n": mesh.n,
                 "m": mesh.m})
    try:
        import gmsh  # noqa: F401
    except ImportError:
        rows.append({"tool": "gmsh", "seconds": None, "n": None, "m": None,
                     "note": "gmsh is not installed (pip install -e '.[bench]')"})
    else:
        seconds, (n, m) = best_time(lambda: gmsh_revolve(d, layers), args.repeat)
        rows.append({"tool": "gmsh (geo revolve)", "seconds": seconds, "n": n, "m": m})
    ours = rows[0]["seconds"]
    open_counts = (d + 1) ** 2 * (layers + 1), expected[1]  # extrude's: no seam to close
    for row in rows:
        want = open_counts if row["tool"].startswith("stitchmesh.extrude") else expected
        row["same_counts"] = (row["n"], row["m"]) == want if row["n"] is not None else None
        row["ratio_to_revolve"] = None if row["seconds"] is None else row["seconds"] / ours
    if args.json:
        print(json.dumps({"expected_n": expected[0], "expected_m": expected[1],
                          "rows": rows}, indent=2))
        return 0
    print(f"section {d} x {d} quads, full turn in {layers} layers: "
          f"n = {expected[0]:,} (closed), m = {expected[1]:,}")
    for row in rows:
        time_text = "-" if row["seconds"] is None else f"{row['seconds']:.3f} s"
        ratio = "" if row["ratio_to_revolve"] is None else f"  {row['ratio_to_revolve']:.2f}x"
        counts = "" if row["n"] is None else f"  n = {row['n']:,}, m = {row['m']:,}"
        print(f"  {row['tool']:<32} {time_text:>9}{ratio}{counts}"
              f"{'  ' + row['note'] if 'note' in row else ''}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
