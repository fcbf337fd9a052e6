"""General blocks with curved edges against the straight blocks of the same grids.

A `hexahedron` bend (a quarter of a thick ring about z: four arcs, inner radius
1, outer 1.5, 0.5 thick) in `--size`^3 hexahedra is timed against `box` with
the same divisions (its peer: the same grid, no curves), and a straight
`hexahedron` with a box's corners; the bend's self-overlap check
(``blocks.check_not_overlapping``, run for every curved hexahedron) is timed
alone as well. In 2D, a `quadrilateral` quarter ring with two arcs and one with
two splines in `--size2d`^2 quads are timed against the straight quadrilateral
of the same corners. Each time is the best of `--repeat` runs; the ratios are to
the peer measured in the same run.

Run: ``python benchmarks/blocks.py [--size 40] [--size2d 300] [--repeat 3] [--json]``
"""

from __future__ import annotations

import argparse
import json

import numpy as np
from timing import best_time  # this folder

import stitchmesh
from stitchmesh.shapes import blocks

C45 = np.cos(np.pi / 4)
BOX = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0],
                [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], dtype=float)
BEND = [[1, 0, 0], [1.5, 0, 0], [0, 1.5, 0], [0, 1, 0],
        [1, 0, 0.5], [1.5, 0, 0.5], [0, 1.5, 0.5], [0, 1, 0.5]]
BEND_EDGES = {"1-2": {"arc": [1.5 * C45, 1.5 * C45, 0]}, "0-3": {"arc": [C45, C45, 0]},
              "5-6": {"arc": [1.5 * C45, 1.5 * C45, 0.5]}, "4-7": {"arc": [C45, C45, 0.5]}}
RING = [[1, 0], [2, 0], [0, 2], [0, 1]]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=40, help="hexahedra per direction")
    parser.add_argument("--size2d", type=int, default=300, help="quads per direction")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    n, k, repeat = args.size, args.size2d, args.repeat
    cases = [
        ("3D", "box (peer)", lambda: stitchmesh.box((1, 1, 1), (n, n, n))),
        ("3D", "hexahedron, straight", lambda: stitchmesh.hexahedron(BOX, (n, n, n))),
        ("3D", "hexahedron, four arcs",
         lambda: stitchmesh.hexahedron(BEND, (n, n, n), edges=BEND_EDGES)),
        ("2D", "quadrilateral, straight (peer)", lambda: stitchmesh.quadrilateral(RING, (k, k))),
        ("2D", "quadrilateral, two arcs", lambda: stitchmesh.quadrilateral(
            RING, (k, k), edges={"1-2": {"arc": [2 * C45, 2 * C45]}, "0-3": {"arc": [C45, C45]}})),
        ("2D", "quadrilateral, two splines", lambda: stitchmesh.quadrilateral(
            RING, (k, k), edges={"1-2": {"spline": [[2 * C45, 2 * C45]]},
                                 "0-3": {"spline": [[C45, C45]]}})),
    ]
    rows, peers, bend = [], {}, None
    for dim, what, build in cases:
        seconds, mesh = best_time(build, repeat)
        peers.setdefault(dim, seconds)
        rows.append({"dim": dim, "case": what, "seconds": seconds, "n": mesh.n, "m": mesh.m,
                     "ratio_to_peer": seconds / peers[dim]})
        if what == "hexahedron, four arcs":
            bend = mesh
    seconds, _ = best_time(lambda: blocks.check_not_overlapping(bend), repeat)
    rows.append({"dim": "3D", "case": "overlap check of the bend alone", "seconds": seconds,
                 "n": bend.n, "m": bend.m, "ratio_to_peer": seconds / peers["3D"]})
    if args.json:
        print(json.dumps({"size": n, "size2d": k, "rows": rows}, indent=2))
        return 0
    for row in rows:
        print(f"{row['dim']}  {row['case']:<34} {row['seconds']:8.3f} s  "
              f"{row['ratio_to_peer']:5.2f}x  m = {row['m']:,}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
