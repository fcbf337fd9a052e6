"""Matched divisions: the time to choose the counts against the time to build the mesh.

A lattice of k x k rectangles of random widths and heights, given by an element size
only, is matched (:func:`stitchmesh.model.divisions.match_divisions`: trial meshes,
sides, classes, counts) and then built with the chosen counts (meshing, stitching,
checks; no renumbering). Both are timed in the same run; the ratio is what counts.

    python benchmarks/divisions.py                 # k = 5, 10, 20
    python benchmarks/divisions.py --sizes 4 --json
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from stitchmesh.model import build_model, parse_model
from stitchmesh.model.divisions import match_divisions


def lattice(k: int, size: float, seed: int = 1) -> str:
    """The model text of a k x k lattice of rectangles of random sides in [0.3, 2]."""
    rng = np.random.default_rng(seed)
    xs = np.concatenate([[0.0], np.cumsum(rng.uniform(0.3, 2.0, k))])
    ys = np.concatenate([[0.0], np.cumsum(rng.uniform(0.3, 2.0, k))])
    tables = [f'[model]\nname = "lattice"\nelement_size = {size}\n']
    for j in range(k):
        for i in range(k):
            x0, x1, y0, y1 = xs[i], xs[i + 1], ys[j], ys[j + 1]
            tables.append(f'[[subarea]]\nshape = "quadrilateral"\nname = "q{i}_{j}"\n'
                          f"vertices = [[{x0}, {y0}], [{x1}, {y0}], [{x1}, {y1}], "
                          f"[{x0}, {y1}]]\n")
    return "\n".join(tables)


def measure(k: int, size: float) -> dict:
    model = parse_model(lattice(k, size))
    start = time.perf_counter()
    filled, chosen = match_divisions(model)
    matching = time.perf_counter() - start
    start = time.perf_counter()
    result = build_model(filled, renumber=False)
    building = time.perf_counter() - start
    return {"subareas": k * k, "divisions": len(chosen), "n": result.mesh.n,
            "m": result.mesh.m, "conforming": result.conformity.ok,
            "match_seconds": matching, "build_seconds": building,
            "ratio": matching / building}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[5, 10, 20],
                        help="lattice sides k (k x k rectangles)")
    parser.add_argument("--element-size", type=float, default=0.2)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    rows = [measure(k, args.element_size) for k in args.sizes]
    if args.json:
        print(json.dumps({"rows": rows}, indent=2))
        return 0
    print(f"{'subareas':>8} {'n':>7} {'match s':>8} {'build s':>8} {'match/build':>11}")
    for r in rows:
        print(f"{r['subareas']:>8} {r['n']:>7} {r['match_seconds']:>8.2f} "
              f"{r['build_seconds']:>8.2f} {r['ratio']:>11.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
