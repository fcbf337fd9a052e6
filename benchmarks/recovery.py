"""Time of the nodal stress recoveries: superconvergent patch recovery against averaging.

Both recoveries of the same displacement field (smooth, the same for both) on
the same meshes, one after the other in one run, best of ``--repeat``; the
ratio SPR / average is the figure to read (absolute times depend on the
machine's load). Both include computing the cells' stresses.

Run: ``python benchmarks/recovery.py [--size N] [--repeat R] [--json]``:
a square of ``N x N`` quads, a cube of hexahedra with about as many nodes,
and a cube of ``hexahedron27`` cells with half its divisions (about as
many nodes again).
Default ``N = 316``: 100 489 nodes in 2D.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # see benchmarks/solve.py

import argparse
import json
import time

import numpy as np

from stitchmesh.fem import Material
from stitchmesh.fem.recovery import nodal_stresses
from stitchmesh.shapes import box, quadrilateral


def _meshes(size: int):
    side = max(2, round((size + 1) ** (2 / 3)) - 1)
    quadratic = max(1, side // 2)
    return [quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (size, size)),
            box((1, 1, 1), (side,) * 3, origin=(0, 0, 0)),
            box((1, 1, 1), (quadratic,) * 3, origin=(0, 0, 0), order=2)]


def _best(function, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        began = time.perf_counter()
        function()
        times.append(time.perf_counter() - began)
    return min(times)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=316, help="quads per side in 2D")
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    rows = []
    material = Material(1.0, 0.3)
    for mesh in _meshes(args.size):
        x = mesh.points
        u = 1e-3 * np.stack([np.sin(x[:, (k + 1) % mesh.dim] + k) for k in range(mesh.dim)],
                            axis=1)
        seconds = {method: _best(lambda m=method, mesh=mesh, u=u:
                                 nodal_stresses(mesh, material, u, m), args.repeat)
                   for method in ("average", "spr")}
        rows.append({"cell_type": mesh.cell_type, "n": mesh.n, "m": mesh.m,
                     "average_seconds": seconds["average"], "spr_seconds": seconds["spr"],
                     "ratio": seconds["spr"] / seconds["average"]})
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    print("| cells | nodes | elements | average s | SPR s | SPR / average |")
    print("|---|---:|---:|---:|---:|---:|")
    for r in rows:
        print(f"| {r['cell_type']} | {r['n']} | {r['m']} | {r['average_seconds']:.3g} | "
              f"{r['spr_seconds']:.3g} | {r['ratio']:.2f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
