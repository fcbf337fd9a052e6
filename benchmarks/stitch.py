"""Stitching two hex boxes that share a face: stitchmesh against Gmsh and PyVista.

Two 60x60x60 boxes (226,981 nodes each) share the face x = 1 (3,721 nodes); the
stitched mesh has 450,241 nodes. Every tool gets the same two meshes, already
in its own data structure; only the merge itself is timed (best of `--repeat`
runs). stitchmesh gets freshly built parts each run; its time includes the
boundary nodes, the default eps, the KD-tree search, the conformity check and
building the new mesh (the boundary facets of a structured block are recorded
by the block builder, as a generator knows them, and are not timed).

Run: ``python benchmarks/stitch.py [--divisions 60] [--repeat 3] [--json]``
(needs the ``bench`` extra: ``pip install -e ".[bench]"``).
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
from compose import time_gmsh  # this folder: the same Gmsh merge, timed
from timing import best_time  # this folder

import stitchmesh


def with_pyvista(a, b, repeat: int, tolerance: float):
    import pyvista as pv

    points = np.concatenate([a.points, b.points])
    cells = np.concatenate([a.cells, b.cells + a.n])
    grid = pv.UnstructuredGrid({pv.CellType.HEXAHEDRON: cells}, points)
    seconds, cleaned = best_time(
        lambda: grid.clean(tolerance=tolerance, produce_merge_map=False), repeat
    )
    return seconds, cleaned.n_points


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--divisions", type=int, default=60)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    d = args.divisions
    a = stitchmesh.box((1, 1, 1), (d, d, d), origin=(0, 0, 0), name="left")
    b = stitchmesh.box((1, 1, 1), (d, d, d), origin=(1, 0, 0), name="right")
    expected = 2 * (d + 1) ** 3 - (d + 1) ** 2

    # Fresh parts for every run, so that nothing a previous run cached helps;
    # the boundary facets that `box` records while building count as input.
    ours, mesh = np.inf, None
    for _ in range(args.repeat):
        fresh_a = stitchmesh.box((1, 1, 1), (d, d, d), origin=(0, 0, 0), name="left")
        fresh_b = stitchmesh.box((1, 1, 1), (d, d, d), origin=(1, 0, 0), name="right")
        start = time.perf_counter()
        mesh = stitchmesh.stitch(fresh_a, fresh_b)
        ours = min(ours, time.perf_counter() - start)
    rows = [{"tool": "stitchmesh.stitch", "seconds": ours, "nodes": mesh.n}]
    tolerance = 1e-4 / d
    for tool, run in (("gmsh removeDuplicateNodes", lambda: time_gmsh([a, b], args.repeat)),
                      ("pyvista clean", lambda: with_pyvista(a, b, args.repeat, tolerance))):
        try:
            seconds, nodes = run()
        except ImportError as error:
            rows.append({"tool": tool, "seconds": None, "nodes": None, "error": str(error)})
            continue
        rows.append({"tool": tool, "seconds": seconds, "nodes": nodes})
    for row in rows:
        row["ratio_to_stitchmesh"] = None if row["seconds"] is None else row["seconds"] / ours
        row["same_node_count"] = row["nodes"] == expected

    if args.json:
        print(json.dumps({"divisions": d, "expected_nodes": expected, "rows": rows}, indent=2))
        return 0
    print(f"Two {d}x{d}x{d} hex boxes sharing a face: {expected:,} nodes after stitching "
          f"(best of {args.repeat})\n")
    print("| tool | seconds | nodes | time / stitchmesh |")
    print("|---|---|---|---|")
    for row in rows:
        if row["seconds"] is None:
            print(f"| {row['tool']} | not installed | | |")
            continue
        print(f"| {row['tool']} | {row['seconds']:.3f} | {row['nodes']:,} | "
              f"{row['ratio_to_stitchmesh']:.1f}x |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
