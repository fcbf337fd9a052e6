"""k-way partitions: stitchmesh.partition (pymetis) against Gmsh's own METIS partitioning.

For each mesh and each k, the same mesh is partitioned twice in one run:

- ``stitchmesh``: :func:`stitchmesh.partition.metis_parts` on the dual graph
  (:func:`stitchmesh.partition.dual_graph`, built inside the timed call): the
  best of METIS k-way (contiguous when possible) and recursive bisection, each
  with seeds 1 to 5 (ten METIS runs); also timed: one k-way run alone
  (``pymetis.part_graph`` on the same graph), the cost of each try;
- Gmsh: the mesh written by ``stitchmesh.write`` is opened in Gmsh, then
  ``gmsh.model.mesh.partition(k)`` is timed (Gmsh's defaults, with
  ``Mesh.PartitionCreateTopology = 0`` so that it builds no partition
  boundaries and does little besides METIS).

Both partitions are scored the same way: the edge cut of the dual graph (cells
sharing a facet) and the imbalance ``max part cells / mean - 1``. The pass
criteria are ratios: edge cut / Gmsh's <= 1 and imbalance <= 3 %. The last
columns give the whole ``partition()`` (METIS, per-part frontal renumbering,
statistics) and its worst per-part interior bandwidth.

Run: ``python benchmarks/partition.py [--ks 2 4 8 16] [--quick] [--json]``
(needs gmsh and pymetis: ``pip install -e ".[bench,partition]"``).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import stitchmesh as sm
from stitchmesh.partition import dual_graph, edge_cut, imbalance, metis_parts, partition

ROOT = Path(__file__).resolve().parent.parent


def model_mesh(name: str, refine: int = 1):
    from stitchmesh.model import build_model, load_model

    return build_model(load_model(ROOT / "examples" / name), renumber=False,
                       refine=refine).mesh


def quadratic_solid(refine: int):
    """Rows 1-4 of Table 1 (README) with hexahedron20 cells."""
    r = refine
    notched = sm.box_with_spherical_notch(size=(1, 1, 1), notch_radius=0.5,
                                          divisions=(4 * r, 3 * r), order=2, serendipity=True)
    plain = sm.box(origin=(1, 0, 0), size=(1.25, 1, 1), divisions=(5 * r, 4 * r, 4 * r),
                   order=2, serendipity=True)
    mesh, _ = sm.compose([notched, plain, notched.mirrored("y").with_name("notched, mirrored"),
                          plain.mirrored("y").with_name("box, mirrored")])
    return mesh


def quadratic_plate(refine: int):
    """A plate with an elliptic cavity from four notched rectangles with quad9 cells."""
    r = refine
    piece = sm.notched_rectangle((2, 2), (1, 1), (8 * r, 8 * r, 6 * r), notch_x=0, order=2,
                                 name="piece")
    mirrored = piece.mirrored("x").with_name("piece_x")
    parts = [piece, mirrored, piece.mirrored("y", point=(0, 2)).with_name("piece_y"),
             mirrored.mirrored("y", point=(0, 2)).with_name("piece_xy")]
    return sm.compose(parts)[0]


def meshes(quick: bool):
    """(label, mesh) of the meshes the tool is for."""
    out = [
        ("paper_example2 (hex8)", lambda: model_mesh("paper_example2.toml")),
        ("bracket (hex8)", lambda: model_mesh("bracket.toml")),
        ("plate_with_holes x4 (quad4)", lambda: model_mesh("plate_with_holes.toml", 4)),
        ("Table 1 rows 1-4 x2 (hex20)", lambda: quadratic_solid(2)),
        ("cavity plate x4 (quad9)", lambda: quadratic_plate(4)),
    ]
    if not quick:
        out += [
            ("plate_with_holes x12 (quad4)", lambda: model_mesh("plate_with_holes.toml", 12)),
            ("bracket x3 (hex8)", lambda: model_mesh("bracket.toml", 3)),
            ("paper_example2 x2 (hex8)", lambda: model_mesh("paper_example2.toml", 2)),
        ]
    return out


def gmsh_parts(path: Path, k: int, m: int) -> tuple[np.ndarray, float]:
    """Gmsh's partition of the main cells of the file at `path`, and its time."""
    import gmsh

    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(path))
        gmsh.option.setNumber("Mesh.PartitionCreateTopology", 0)
        began = time.perf_counter()
        gmsh.model.mesh.partition(k)
        seconds = time.perf_counter() - began
        dim = max(d for d, _ in gmsh.model.getEntities())
        parts = np.full(m, -1, dtype=np.intp)
        for d, tag in gmsh.model.getEntities(dim):
            owners = gmsh.model.getPartitions(d, tag)
            if len(owners) != 1:
                continue
            for tags in gmsh.model.mesh.getElements(d, tag)[1]:
                parts[np.asarray(tags, dtype=np.intp) - 1] = owners[0] - 1
        if (parts < 0).any():
            raise RuntimeError(f"Gmsh left {(parts < 0).sum()} cells without a partition")
        return parts, seconds
    finally:
        gmsh.finalize()


def one_run(graph, k: int) -> float:
    """Seconds of one METIS k-way run on `graph` (seed 1, contiguous parts)."""
    import pymetis

    began = time.perf_counter()
    adjacency = pymetis.CSRAdjacency(graph.indptr.astype(np.int32), graph.indices.astype(np.int32))
    pymetis.part_graph(k, adjacency, options=pymetis.Options(ufactor=30, seed=1, contig=1))
    return time.perf_counter() - began


def measure(label: str, mesh, ks, folder: Path) -> list[dict]:
    path = folder / "mesh.msh"
    sm.write(mesh, path)
    graph = dual_graph(mesh)
    rows = []
    for k in ks:
        began = time.perf_counter()
        parts, method = metis_parts(dual_graph(mesh), k)
        ours = time.perf_counter() - began
        one = one_run(graph, k)
        theirs_parts, theirs = gmsh_parts(path, k, mesh.m)
        began = time.perf_counter()
        result = partition(mesh, k)
        whole = time.perf_counter() - began
        cut, their_cut = edge_cut(graph, parts), edge_cut(graph, theirs_parts)
        rows.append({
            "mesh": label, "cell_type": mesh.cell_type, "m": mesh.m, "n": mesh.n, "k": k,
            "edge_cut": cut, "gmsh_edge_cut": their_cut,
            "cut_ratio": cut / their_cut if their_cut else 1.0,
            "imbalance": imbalance(parts, k), "gmsh_imbalance": imbalance(theirs_parts, k),
            "seconds": ours, "gmsh_seconds": theirs, "time_ratio": ours / theirs,
            "one_run_seconds": one, "one_run_ratio": one / theirs,
            "method": method, "partition_seconds": whole,
            "max_interior_bandwidth": max(r["interior_bandwidth"] for r in result.parts_table),
        })
    return rows


def table(rows: list[dict]) -> str:
    head = ("| mesh | m | k | edge cut | Gmsh edge cut | cut / Gmsh | imbalance | Gmsh imbalance "
            "| METIS s (10 runs) | Gmsh s | time / Gmsh | 1 run / Gmsh | partition() s "
            "| max interior bandwidth |\n"
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    lines = [head]
    for r in rows:
        lines.append(
            f"| {r['mesh']} | {r['m']:,} | {r['k']} | {r['edge_cut']:,} | {r['gmsh_edge_cut']:,} "
            f"| {r['cut_ratio']:.3f} | {100 * r['imbalance']:.1f} % "
            f"| {100 * r['gmsh_imbalance']:.1f} % | {r['seconds']:.3f} | {r['gmsh_seconds']:.3f} "
            f"| {r['time_ratio']:.2f} | {r['one_run_ratio']:.2f} | {r['partition_seconds']:.2f} "
            f"| {r['max_interior_bandwidth']} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ks", type=int, nargs="+", default=[2, 4, 8, 16])
    parser.add_argument("--quick", action="store_true", help="the small meshes only")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        for label, build in meshes(args.quick):
            rows += measure(label, build(), args.ks, Path(folder))
            print(f"measured {label}", file=sys.stderr)
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    print(f"python benchmarks/partition.py {' '.join(argv if argv is not None else sys.argv[1:])}")
    print(table(rows))
    worst_cut = max(r["cut_ratio"] for r in rows)
    worst_off = max(r["imbalance"] for r in rows)
    print(f"\nworst edge cut / Gmsh's: {worst_cut:.3f} (goal <= 1); worst imbalance: "
          f"{100 * worst_off:.2f} % (goal <= 3 %)")
    return 0 if worst_cut <= 1 and worst_off <= 0.03 else 1


if __name__ == "__main__":
    sys.exit(main())
