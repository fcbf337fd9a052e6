"""Fingerprints of the renumberings, to show that a refactoring changes no numbering.

One line per case: the first 16 hex digits of the SHA-1 of ``new_of_old`` (int64), the
bandwidth and profile after, and a digest of the candidate rows (the report). Cases: the
example models (built, and the paper's method on the stitched mesh), the compositions of
``tests/compositions.py`` (both methods) and six random ones, the bundled matrices
(``renumber_pattern``, both methods), two box cases and 4 x 4 tube sheets in 2D and 3D.

Run: ``python benchmarks/renumber_fingerprints.py [--quick] > fingerprints.txt`` before and
after a change and ``diff`` the two; ``--quick`` is the subset that
``tests/test_renumber.py`` checks against ``tests/data/renumber_fingerprints.txt``.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import warnings
from pathlib import Path

import numpy as np
import scipy.io

import stitchmesh as sm
from stitchmesh.renumbering import renumber, renumber_pattern
from stitchmesh.topology import symmetric_pattern

ROOT = Path(__file__).resolve().parents[1]


def digest(result) -> str:
    """The fingerprint of a renumbering result (see the module docstring)."""
    numbering = hashlib.sha1(np.ascontiguousarray(result.new_of_old, dtype=np.int64).tobytes())
    rows = hashlib.sha1(json.dumps(result.to_dict()["candidates"], sort_keys=True,
                                   default=str).encode())
    return (f"{numbering.hexdigest()[:16]} {result.bandwidth_after} {result.profile_after} "
            f"rows {rows.hexdigest()[:12]}")


def tube_sheet_cells(count: int, dim: int) -> list:
    """`count` x `count` hole cells of pitch 1 (hole radius 0.3, 8 elements a side, 4
    radially; 2 layers 0.25 thick in 3D), each with its sets also named ``<set>_k`` as a
    model file's pattern names them."""
    parts = []
    for i in range(count):
        for j in range(count):
            k = count * i + j
            if dim == 2:
                cell = sm.rectangle_with_hole((1, 1), 0.3, (8, 8, 4), origin=(i, j),
                                              name=f"c{k}")
            else:
                cell = sm.box_with_cylindrical_hole((1, 1, 0.25), 0.3, (8, 8, 2, 4),
                                                    origin=(i, j, 0), name=f"c{k}")
            numbered = {f"{name}_{k}": nodes for name, nodes in cell.node_sets.items()}
            parts.append(cell.with_sets({**cell.node_sets, **numbered}))
    return parts


def tube_sheet(count: int, dim: int):
    """The composed tube sheet of :func:`tube_sheet_cells` (Theorem 2's numbering)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return sm.compose(tube_sheet_cells(count, dim))[0]


def fingerprints(quick: bool = False) -> dict[str, str]:
    sys.path.insert(0, str(ROOT / "tests"))
    from compositions import benchmark_set, random_composition

    out = {}
    if not quick:
        from stitchmesh.model import build_model, load_model

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for path in sorted((ROOT / "examples").glob("*.toml")):
                built = build_model(load_model(path))
                out[f"examples/{path.name} built"] = digest(built.renumbered)
                out[f"examples/{path.name} paper"] = digest(renumber(built.composed,
                                                                     method="paper"))
    for label, mesh in benchmark_set():
        out[label] = digest(renumber(mesh))
        out[label + " paper"] = digest(renumber(mesh, method="paper"))
    for seed in range(6):
        out[f"random {seed}"] = digest(renumber(random_composition(seed)))
    matrices = sorted((ROOT / "tests" / "data").glob("*.mtx"))
    for path in matrices[:: 4 if quick else 1]:
        graph = symmetric_pattern(scipy.io.mmread(path))
        out[path.stem] = digest(renumber_pattern(graph))
        out[path.stem + " paper"] = digest(renumber_pattern(graph, method="paper"))
    if not quick:
        out["box 20x10x6"] = digest(renumber(sm.box(size=(2, 1, 1), divisions=(20, 10, 6))))
        for dim in (2, 3):
            out[f"tube sheet {dim}D 4x4"] = digest(renumber(tube_sheet(4, dim)))
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="the subset the tests check")
    args = parser.parse_args(argv)
    for key, value in fingerprints(args.quick).items():
        print(f"{key}: {value}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
