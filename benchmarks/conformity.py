"""The conformity check of a finished mesh on uniform, graded and stretched meshes.

``check_conformity`` searches each boundary facet only within its own reach, so
a graded or stretched mesh should cost what a uniform one of the same size
costs. Each row is the best of `--repeat` runs, all in one run.

Run: ``python benchmarks/conformity.py [--repeat 3] [--json]``.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

import stitchmesh as sm
from stitchmesh.conformity import check_conformity

SQUARE = [[0, 0], [1, 0], [1, 1], [0, 1]]
CASES = [
    ("box 30x30x30, uniform", lambda: sm.box((1, 1, 1), (30, 30, 30))),
    ("box 30x30x30, grading 1.3", lambda: sm.box((1, 1, 1), (30, 30, 30),
                                                   grading=1.3)),
    ("box 50x50x50, uniform", lambda: sm.box((1, 1, 1), (50, 50, 50))),
    ("box 50x50x50, grading 1.15", lambda: sm.box((1, 1, 1), (50, 50, 50),
                                                    grading=1.15)),
    ("quadrilateral [141, 141], uniform", lambda: sm.quadrilateral(SQUARE, (141, 141))),
    ("quadrilateral [1, 10000]", lambda: sm.quadrilateral(SQUARE, (1, 10000))),
]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    rows = []
    for name, make in CASES:
        mesh = make()
        best, result = np.inf, None
        for _ in range(args.repeat):
            start = time.perf_counter()
            result = check_conformity(mesh)
            best = min(best, time.perf_counter() - start)
        rows.append({"mesh": name, "nodes": mesh.n, "seconds": best, "conforming": result.ok})
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    print("| mesh | nodes | check | result |\n|---|---:|---:|---|")
    for row in rows:
        print(f"| {row['mesh']} | {row['nodes']:,} | {row['seconds']:.2f} s | "
              f"{'conforming' if row['conforming'] else 'NOT conforming'} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
