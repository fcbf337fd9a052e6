"""Composing k parts in a grid: stitchmesh.compose against PyVista and Gmsh.

k blocks of d x d x d hexahedra (3D) or d x d quads (2D) in a grid of unit
cells, each touching its neighbours, stitched into one mesh. Every tool gets
the same parts, already in its own data structure; only the merge is timed
(best of `--repeat` runs):

- ``stitchmesh.compose``: the whole composition (coincidence, numbering by
  Theorem 2, the conformity, overlap and hinge checks, the report, the mesh),
  on fresh parts each run;
- PyVista: ``pyvista.merge(grids, merge_points=False)`` (append the parts),
  then ``clean(tolerance)`` (merge duplicate points), timed apart and summed;
- Gmsh: all parts' nodes and elements in one discrete entity, then
  ``gmsh.model.mesh.removeDuplicateNodes()``.

The tools take turns in each of the runs, so that the load of a shared machine
falls on all of them alike.

The exponent is the slope of log(time) against log(k) over the sizes run
(least squares), for stitchmesh and for PyVista.

Run: ``python benchmarks/compose.py [--dim 3] [--sizes 64 512 2000] [--json]``
(needs the ``bench`` extra: ``pip install -e ".[bench]"``).
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

import stitchmesh


def grid_shape(k: int, dim: int) -> tuple[int, ...]:
    """The most nearly cubic (square) grid with k cells."""
    best = None
    for a in range(1, k + 1):
        if k % a:
            continue
        if dim == 2:
            shape = (a, k // a)
        else:
            for b in range(a, k // a + 1):
                if (k // a) % b == 0 and k // a // b >= b:
                    shape = (a, b, k // a // b)
                    if best is None or shape[-1] / shape[0] < best[-1] / best[0]:
                        best = shape
            continue
        if shape[0] <= shape[1] and (best is None or shape[1] / shape[0] < best[1] / best[0]):
            best = shape
    return best


def make_parts(k: int, dim: int, d: int) -> list:
    """k blocks in a grid, row by row, from translated copies of one block."""
    shape = grid_shape(k, dim)
    if dim == 3:
        base = stitchmesh.box(origin=(0, 0, 0), size=(1, 1, 1), divisions=(d, d, d))
    else:
        base = stitchmesh.quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (d, d))
    cells = np.stack(np.unravel_index(np.arange(k), shape[::-1]), axis=1)[:, ::-1]
    return [base.translated(tuple(float(c) for c in cell)).with_name(f"block {i}")
            for i, cell in enumerate(cells)]


def expected_nodes(k: int, dim: int, d: int) -> int:
    return int(np.prod([s * d + 1 for s in grid_shape(k, dim)]))


def time_compose(k, dim, d, repeat):
    best, mesh = np.inf, None
    for _ in range(repeat):
        parts = make_parts(k, dim, d)
        start = time.perf_counter()
        mesh, _ = stitchmesh.compose(parts)
        best = min(best, time.perf_counter() - start)
    return best, mesh.n


def time_pyvista(parts, repeat, tolerance):
    import pyvista as pv

    kind = pv.CellType.HEXAHEDRON if parts[0].dim == 3 else pv.CellType.QUAD
    grids = []
    for part in parts:
        points = part.points if part.dim == 3 else np.column_stack(
            [part.points, np.zeros(part.n)])
        grids.append(pv.UnstructuredGrid({kind: part.cells}, points))
    merge, clean, count = np.inf, np.inf, None
    for _ in range(repeat):
        start = time.perf_counter()
        merged = pv.merge(grids, merge_points=False)
        middle = time.perf_counter()
        cleaned = merged.clean(tolerance=tolerance, produce_merge_map=False)
        end = time.perf_counter()
        merge, clean = min(merge, middle - start), min(clean, end - middle)
        count = cleaned.n_points
    return merge, clean, count


def time_gmsh(parts, repeat):
    import gmsh

    dim = parts[0].dim
    offsets = np.cumsum([0] + [p.n for p in parts])
    points = np.concatenate([p.points if dim == 3 else np.column_stack([p.points,
                                                                        np.zeros(p.n)])
                             for p in parts])
    cells = np.concatenate([p.cells + o for p, o in zip(parts, offsets, strict=False)])
    element_type = 5 if dim == 3 else 3
    times, count = [], None
    gmsh.initialize(["-noenv"])
    gmsh.option.setNumber("General.Terminal", 0)
    try:
        for _ in range(repeat):
            gmsh.clear()
            gmsh.model.add("grid")
            gmsh.model.addDiscreteEntity(dim, 1)
            gmsh.model.mesh.addNodes(dim, 1, np.arange(1, len(points) + 1), points.ravel())
            gmsh.model.mesh.addElementsByType(1, element_type, np.arange(1, len(cells) + 1),
                                              (cells + 1).ravel())
            start = time.perf_counter()
            gmsh.model.mesh.removeDuplicateNodes()
            times.append(time.perf_counter() - start)
            count = len(gmsh.model.mesh.getNodes()[0])
    finally:
        gmsh.finalize()
    return min(times), count


def slope(ks, seconds) -> float | None:
    pairs = [(np.log(k), np.log(s)) for k, s in zip(ks, seconds, strict=True)
             if s is not None and s > 0]
    if len(pairs) < 2:
        return None
    x, y = np.array(pairs).T
    return float(np.polyfit(x, y, 1)[0])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dim", type=int, choices=(2, 3), default=3)
    parser.add_argument("--divisions", type=int, default=4)
    parser.add_argument("--sizes", type=int, nargs="+", default=None)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--no-gmsh", action="store_true")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    dim, d = args.dim, args.divisions
    sizes = args.sizes or ([64, 512, 2000] if dim == 3 else [64, 1024, 10000])
    load_before = os.getloadavg()[0]
    rows = []
    for k in sizes:
        parts = make_parts(k, dim, d)
        row = {"k": k, "nodes": expected_nodes(k, dim, d), "stitchmesh": np.inf,
               "pyvista_merge": np.inf, "pyvista_clean": np.inf, "gmsh": None,
               "gmsh_nodes": None}
        # the tools take turns, run after run, so that a change of load on a shared
        # machine falls on all of them alike
        for _ in range(args.repeat):
            seconds, row["stitchmesh_nodes"] = time_compose(k, dim, d, 1)
            row["stitchmesh"] = min(row["stitchmesh"], seconds)
            if "pyvista_error" not in row:
                try:
                    merge, clean, row["pyvista_nodes"] = time_pyvista(parts, 1, 1e-4 / d)
                    row["pyvista_merge"] = min(row["pyvista_merge"], merge)
                    row["pyvista_clean"] = min(row["pyvista_clean"], clean)
                except ImportError as error:
                    row["pyvista_error"] = str(error)
            if not args.no_gmsh and "gmsh_error" not in row:
                try:
                    seconds, row["gmsh_nodes"] = time_gmsh(parts, 1)
                    row["gmsh"] = seconds if row["gmsh"] is None else min(row["gmsh"], seconds)
                except ImportError as error:
                    row["gmsh_error"] = str(error)
        if "pyvista_error" in row:
            row["pyvista"] = row["ratio_to_pyvista"] = None
            row["pyvista_merge"] = row["pyvista_clean"] = None
        else:
            row["pyvista"] = row["pyvista_merge"] + row["pyvista_clean"]
            row["ratio_to_pyvista"] = row["stitchmesh"] / row["pyvista"]
        rows.append(row)
    ks = [r["k"] for r in rows]
    result = {
        "dim": dim, "divisions": d, "repeat": args.repeat, "rows": rows,
        "load_average": [load_before, os.getloadavg()[0]],
        "exponent_stitchmesh": slope(ks, [r["stitchmesh"] for r in rows]),
        "exponent_pyvista": slope(ks, [r["pyvista"] for r in rows]),
    }
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    block = f"{d}x{d}x{d} hexahedra" if dim == 3 else f"{d}x{d} quads"
    print(f"k blocks of {block} in a grid (best of {args.repeat}; load average "
          f"{result['load_average'][0]:.2f} before, {result['load_average'][1]:.2f} after)\n")
    print("| k | nodes | stitchmesh.compose | pyvista merge | pyvista clean | "
          "compose / (merge + clean) | gmsh removeDuplicateNodes |")
    print("|---:|---:|---:|---:|---:|---:|---:|")

    def seconds(value):
        return "-" if value is None else f"{value:.3f} s"

    for r in rows:
        ratio = "-" if r["ratio_to_pyvista"] is None else f"{r['ratio_to_pyvista']:.2f}"
        same = "" if r["stitchmesh_nodes"] == r["nodes"] else " (node count differs!)"
        print(f"| {r['k']:,} | {r['nodes']:,}{same} | {seconds(r['stitchmesh'])} | "
              f"{seconds(r.get('pyvista_merge'))} | {seconds(r.get('pyvista_clean'))} | "
              f"{ratio} | {seconds(r['gmsh'])} |")
    for tool in ("stitchmesh", "pyvista"):
        value = result[f"exponent_{tool}"]
        if value is not None:
            print(f"\n{tool}: time ~ k^{value:.2f}", end="")
    print()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
