"""Bodies described, not decomposed: stitchmesh.plate_with_holes / block_with_cavities
against Gmsh on the same random layouts.

Layouts come from :func:`stitchmesh.bodies.layout.random_holes` (seeded; circles of
radii 0.2 to 0.6 at the documented clearance, in a plate about 3.6 sqrt(N) + 2 high and
1.5 times as wide; spheres of radii 0.2 to 0.5 in a cube). For each layout, in turn:

* stitchmesh: the whole call (decomposition, stitching, renumbering) at the element
  size `--size`;
* Gmsh (OpenCASCADE: the rectangle minus the disks, ``Mesh.MeshSizeMin = Max`` = the
  element size), ``Mesh.Algorithm`` 8 (frontal-Delaunay for quads) and 11
  (quasi-structured quads), both with ``Mesh.RecombineAll = 1``; a thick plate
  (``--thickness``) by extruding the surface in layers, recombined (hexahedra);
* a block with cavities: Gmsh meshes the box minus the balls with tetrahedra only
  (its hexahedral options are subdivisions of tetrahedra or hex-dominant meshes), so
  only its count and time are given.

Columns: cells at the same element size (Gmsh's triangles left by recombination
counted apart), min / mean scaled Jacobian (corner Jacobians of the linear cells), the
share of interior nodes of irregular valence (not 4 quads, not 8 hexahedra), the time.

Gmsh's algorithm 11 runs up to `--quasi-max` holes only: it refines far below the
element size and takes minutes beyond a few holes.

Run: ``python benchmarks/bodies.py [--counts 1 5 20 50 200] [--size 0.15] [--json]
[--blocks 1 5 20] [--thickness 0.5 --thick-counts 1 20] [--quasi-max 5]``.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from functools import partial

import numpy as np

import stitchmesh
from stitchmesh.bodies.layout import random_holes
from stitchmesh.quality import scaled_jacobians
from stitchmesh.topology import boundary_facets


def plate_layout(count: int, seed: int):
    side = 3.6 * np.sqrt(count) + 2
    size = [1.5 * side, side]
    return size, random_holes(size, count, (0.2, 0.6), seed=seed)


def block_layout(count: int, seed: int):
    side = 3.0 * count ** (1 / 3) + 1.5
    return [side] * 3, random_holes([side] * 3, count, (0.2, 0.5), seed=seed)


def statistics(points, cells, cell_type):
    """Min and mean scaled Jacobian, share of interior nodes of irregular valence."""
    jacobians = scaled_jacobians(points, cells, cell_type)
    mesh = stitchmesh.Mesh(points, cells, cell_type)
    boundary = np.zeros(mesh.n, dtype=bool)
    boundary[boundary_facets(mesh)[0]] = True
    valence = np.bincount(cells.ravel(), minlength=mesh.n)
    regular = 4 if cell_type == "quad" else 8
    interior = ~boundary
    irregular = float(np.mean(valence[interior] != regular)) if interior.any() else 0.0
    return float(jacobians.min()), float(jacobians.mean()), irregular


def ours(size, holes, element_size, thickness=None, block=False):
    start = time.perf_counter()
    if block:
        mesh = stitchmesh.block_with_cavities(size, holes, element_size)
    elif thickness:
        mesh = stitchmesh.plate_with_holes(size, holes, element_size, thickness=thickness)
    else:
        mesh = stitchmesh.plate_with_holes(size, holes, element_size)
    seconds = time.perf_counter() - start
    low, mean, irregular = statistics(mesh.points, mesh.cells, mesh.cell_type)
    return {"tool": "stitchmesh", "cells": mesh.m, "other_cells": 0, "nodes": mesh.n,
            "sj_min": low, "sj_mean": mean, "irregular": irregular, "seconds": seconds}


def gmsh_mesh(size, holes, element_size, algorithm=None, thickness=None, block=False):
    import gmsh

    gmsh.initialize(["-noenv"])
    gmsh.option.setNumber("General.Terminal", 0)
    try:
        start = time.perf_counter()
        occ = gmsh.model.occ
        gmsh.model.add("body")
        if block:
            body = occ.addBox(0, 0, 0, *size)
            tools = [(3, occ.addSphere(*h["center"], h["radius"])) for h in holes]
            occ.cut([(3, body)], tools)
        else:
            body = occ.addRectangle(0, 0, 0, *size)
            tools = [(2, occ.addDisk(*h["center"], 0, h["radius"], h["radius"]))
                     for h in holes]
            occ.cut([(2, body)], tools)
        occ.synchronize()
        gmsh.option.setNumber("Mesh.MeshSizeMin", element_size)
        gmsh.option.setNumber("Mesh.MeshSizeMax", element_size)
        if not block:
            gmsh.option.setNumber("Mesh.Algorithm", algorithm)
            gmsh.option.setNumber("Mesh.RecombineAll", 1)
        if thickness:
            surfaces = gmsh.model.getEntities(2)
            layers = max(1, round(thickness / element_size))
            occ.extrude(surfaces, 0, 0, thickness, [layers], recombine=True)
            occ.synchronize()
        gmsh.model.mesh.generate(3 if (block or thickness) else 2)
        seconds = time.perf_counter() - start
        tags, coordinates, _ = gmsh.model.mesh.getNodes()
        points = np.zeros((int(tags.max()) + 1, 3))
        points[tags.astype(int)] = coordinates.reshape(-1, 3)
        wanted = {2: (3, "quad", 4), 3: (5, "hexahedron", 8)}[3 if (block or thickness) else 2]
        types, _, nodes = gmsh.model.mesh.getElements(3 if (block or thickness) else 2)
        counts = {int(t): len(n) // gmsh.model.mesh.getElementProperties(int(t))[3]
                  for t, n in zip(types, nodes, strict=True)}
        row = {"cells": counts.get(wanted[0], 0),
               "other_cells": sum(c for t, c in counts.items() if t != wanted[0]),
               "nodes": len(tags), "seconds": seconds,
               "sj_min": None, "sj_mean": None, "irregular": None}
        if row["cells"] and not row["other_cells"]:
            cells = nodes[list(types).index(wanted[0])].astype(int).reshape(-1, wanted[2])
            used, cells = np.unique(cells, return_inverse=True)
            cells = cells.reshape(-1, wanted[2])
            xyz = points[used][:, :2] if wanted[1] == "quad" else points[used]
            if wanted[1] == "quad":  # Gmsh orients by the surface normal: make them positive
                a, b = xyz[cells[:, 1]] - xyz[cells[:, 0]], xyz[cells[:, 3]] - xyz[cells[:, 0]]
                area = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
                cells[area < 0] = cells[area < 0][:, ::-1]
            row["sj_min"], row["sj_mean"], row["irregular"] = statistics(xyz, cells,
                                                                         wanted[1])
        return row
    finally:
        gmsh.finalize()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--counts", type=int, nargs="*", default=[1, 5, 20, 50, 200])
    parser.add_argument("--blocks", type=int, nargs="*", default=[1, 5, 20])
    parser.add_argument("--size", type=float, default=0.15)
    parser.add_argument("--thickness", type=float, default=0.0,
                        help="also thick plates, extruded (0: none)")
    parser.add_argument("--thick-counts", type=int, nargs="*", default=[1, 20],
                        help="hole counts of the thick plates")
    parser.add_argument("--quasi-max", type=int, default=5,
                        help="Gmsh's algorithm 11 only up to this many holes (it is slow)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    try:
        import gmsh  # noqa: F401
        have_gmsh = True
    except ImportError:
        have_gmsh = False
    rows = []
    cases = [("plate", c) for c in args.counts]
    if args.thickness:
        cases += [("thick plate", c) for c in args.thick_counts]
    cases += [("block", c) for c in args.blocks]
    if not args.json:
        print(f"element size {args.size}, seed {args.seed}")
        print("| body | holes | tool | cells | other cells | min SJ | mean SJ | irregular "
              "nodes | time (s) | time / stitchmesh |")
        print("|---|---:|---|---:|---:|---:|---:|---:|---:|---:|", flush=True)
    for body, count in cases:
        block = body == "block"
        size, holes = (block_layout if block else plate_layout)(count, args.seed)
        thickness = args.thickness if body == "thick plate" else None
        peers = [("stitchmesh", partial(ours, size, holes, args.size, thickness, block))]
        if have_gmsh:
            if block:
                peers.append(("gmsh tetrahedra", partial(gmsh_mesh, size, holes, args.size,
                                                         block=True)))
            else:
                for algorithm in (8, 11) if count <= args.quasi_max else (8,):
                    peers.append((f"gmsh {algorithm}", partial(
                        gmsh_mesh, size, holes, args.size, algorithm, thickness)))
        reference = None
        for tool, run in peers:
            try:
                row = run()
            except Exception as error:  # a peer's failure is a result
                row = {"cells": None, "error": f"{type(error).__name__}: {error}"}
            row.update(body=body, holes=len(holes), tool=tool)
            rows.append(row)
            if tool == "stitchmesh":
                reference = row.get("seconds")
            if not args.json:
                print(_line(row, reference), flush=True)
    load = os.getloadavg()
    if args.json:
        print(json.dumps({"size": args.size, "load_average": load, "rows": rows}, indent=1))
    else:
        print(f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    return 0


def _line(row, reference) -> str:
    def number(value, form):
        return "" if value is None else format(value, form)

    if row.get("cells") is None:
        return (f"| {row['body']} | {row['holes']} | {row['tool']} | failed: "
                f"{row.get('error', '')[:60]} | | | | | | |")
    ratio = row["seconds"] / reference if reference else None
    irregular = "" if row["irregular"] is None else f"{100 * row['irregular']:.1f} %"
    return (f"| {row['body']} | {row['holes']} | {row['tool']} | {row['cells']:,} | "
            f"{row['other_cells']:,} | {number(row['sj_min'], '.3f')} | "
            f"{number(row['sj_mean'], '.3f')} | {irregular} | {row['seconds']:.2f} | "
            f"{number(ratio, '.2f')} |")


if __name__ == "__main__":
    raise SystemExit(main())
