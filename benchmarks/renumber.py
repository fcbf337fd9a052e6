"""Bandwidth of the frontal renumbering against scipy's RCM, Gmsh's RCMK and the literature.

(a) Every matrix of ``../shared/data/matrices`` (DWT, CAN, BCSSTK; when that folder is
    missing, the 28 of them bundled in ``tests/data``): n, the bandwidth in the file's
    order, after scipy's ``reverse_cuthill_mckee`` (computed in this run; the
    reference table's column is shown where it differs), after
    :func:`stitchmesh.renumber_pattern`, the ratio to RCM, the "best published"
    column, and the profiles. Targets: never worse than RCM, geometric mean of
    ours / RCM <= 0.75.
(b) Hexahedral box compositions (two boxes sharing a face, stitched with
    :func:`stitchmesh.stitch.stitch`, and single boxes): ours against scipy
    RCM, Gmsh RCMK (``gmsh.model.mesh.computeRenumbering("RCMK")`` on the mesh
    loaded with ``addDiscreteEntity`` + ``addNodes`` + ``addElements``) and
    plane-by-plane numberings from the smallest and the largest face.
    Targets: compositions at most half of RCM and of RCMK; a single box no
    worse than plane by plane from its largest face.
(c) Compositions of the kind stitchmesh builds: the example models and the set of
    ``tests/compositions.py`` (perforated plates, an L bracket of holes, extruded
    plates, cavity solids, a truss and a space frame; 2D and 3D, linear and
    quadratic cells): bandwidth and profile as stitched, after scipy RCM, after
    ``method="paper"`` and after the default. Targets: never wider than RCM nor than
    the paper's method; geometric mean of ours / RCM <= 0.70.
(c') The same on compositions freshly drawn from a seed (``--fresh-seed``, default 2026;
    ``fresh_compositions`` of ``tests/compositions.py``). Same targets.
(c'') ``--held-out`` (or ``--only-held-out``): one row per seed of ``--held-out-seeds``
    (default ``HELD_OUT_SEEDS`` of ``tests/compositions.py``, the seeds the search is judged
    on and was never tuned on), ``--fresh-count`` compositions each, and one row for the
    set of (c): the geometric means of ours / RCM, paper / RCM and ours / paper, the worst
    case, how many are wider than RCM or the paper's method. Same targets on every row.
(d) The choices inside ``method="frontal"``, each switched off in turn, on
    the matrices and on the compositions (what each one is worth).
(e) ``--large``: a composition of about 1,000,000 nodes (two 79^3 boxes sharing
    a face): the whole ``renumber`` call against building the node graph
    (:func:`stitchmesh.topology.node_adjacency`) plus one scipy RCM call on it,
    measured side by side (best of three, wall and CPU time, with the load average:
    on a shared machine the CPU time is the steadier). Target: within 5x (wall).
(f) ``--tubesheets``: tube sheets, the body the tool is for (an N x N lattice of holes of
    pitch 1 and radius 0.3, each hole cell a ``rectangle_with_hole`` / 3D
    ``box_with_cylindrical_hole`` of 8 elements a side, 4 radially, 2 layers; the model
    file of ``benchmarks/tubesheet.py``, built without renumbering): the whole
    ``renumber`` call against the node graph plus scipy RCM, taking turns (best of
    ``--repeat``, wall and CPU), and the bandwidth and profile of ours, scipy RCM and
    Gmsh's RCMK (``computeRenumbering("RCMK")`` on the same mesh). Targets: within 5x,
    bandwidth no wider than Gmsh's RCMK.

Every table is markdown. A missed target is reported as such.

Run: ``python benchmarks/renumber.py [--large] [--tubesheets] [--held-out] [--skip-choices]
[--matrices DIR] [--json FILE]`` (``--only-tubesheets`` and ``--only-held-out`` skip (a) to
(e)).
(Gmsh comes with the ``bench`` extra: ``pip install -e ".[bench]"``).
"""

from __future__ import annotations

import argparse
import json
import re
import time
from pathlib import Path

import numpy as np
import scipy.io
from scipy.sparse.csgraph import reverse_cuthill_mckee

from stitchmesh import box
from stitchmesh.cells import cell_type_info
from stitchmesh.renumbering import RenumberOptions, bandwidth, profile, renumber, renumber_pattern
from stitchmesh.renumbering.metrics import cells_bandwidth_profile
from stitchmesh.topology import node_adjacency, symmetric_pattern

ROOT = Path(__file__).resolve().parents[1]
SHARED_MATRICES = ROOT / ".." / "shared" / "data" / "matrices"
"""The 46-matrix reference set, beside the repository in the project's workspace."""
BUNDLED_MATRICES = ROOT / "tests" / "data"
"""The 28 smallest of them, shipped with the tests."""
MATRICES = SHARED_MATRICES


def choose_matrices(folder: Path | None) -> Path:
    """The folder of .mtx files to use: `folder`, else the shared set, else the bundled one."""
    if folder is not None:
        if not folder.is_dir():
            raise SystemExit(f"--matrices: {folder} is not a folder")
        return folder
    if SHARED_MATRICES.is_dir():
        return SHARED_MATRICES
    print(f"The 46-matrix reference set is not at {SHARED_MATRICES.resolve()} (it is not part "
          f"of a clone): tables (a) and (c) use the {len(list(BUNDLED_MATRICES.glob('*.mtx')))} "
          f"bundled patterns of {BUNDLED_MATRICES.relative_to(ROOT)} instead.\n")
    return BUNDLED_MATRICES


# -- helpers -----------------------------------------------------------------------------
def geometric_mean(values) -> float:
    return float(np.exp(np.mean(np.log(np.asarray(values, dtype=float)))))


def rcm_bandwidth(graph) -> int:
    return rcm_metrics(graph)[0]


def rcm_metrics(graph) -> tuple[int, int]:
    """Bandwidth and profile after scipy's RCM of a pattern."""
    order = reverse_cuthill_mckee(graph.tocsr(), symmetric_mode=True)
    permuted = graph[order][:, order]
    return bandwidth(permuted), profile(permuted)


def rcm_mesh_metrics(mesh) -> tuple[int, int]:
    """Bandwidth and profile of a mesh numbered by scipy's RCM of its node graph."""
    order = reverse_cuthill_mckee(node_adjacency(mesh), symmetric_mode=True)
    new_of_old = np.empty(mesh.n, dtype=np.intp)
    new_of_old[order] = np.arange(mesh.n)
    return cells_bandwidth_profile(new_of_old[mesh.cells], mesh.n)


def readme_columns() -> dict[str, tuple[int, int | None]]:
    """(bw scipy RCM, best published) of the matrices README, by matrix name."""
    text = (MATRICES / "README.md").read_text()
    pattern = r"^\| (\w+) \| \d+ \| \d+ \| \d+ \| \d+ \| (\d+) \| \d+ \| (\d*) \|"
    return {m.group(1): (int(m.group(2)), int(m.group(3)) if m.group(3) else None)
            for m in re.finditer(pattern, text, re.M)}


def table(header: list[str], rows: list[list]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join("" if v is None else str(v) for v in row) + " |" for row in rows]
    return "\n".join(lines)


def verdict(ok: bool) -> str:
    return "met" if ok else "MISSED"


def matrix_order(path: Path):
    """Sort key: collection, then size (bcsstk01, ..., can_24, ..., dwt_59, ...)."""
    match = re.fullmatch(r"([a-z]+?)_?(\d+)", path.stem)
    return (match.group(1), int(match.group(2))) if match else (path.stem, 0)


# -- (a) the matrices --------------------------------------------------------------------
def matrices_section(report: dict) -> None:
    columns = readme_columns()
    rows, ratios, worse, records = [], [], [], []
    started = time.perf_counter()
    for path in sorted(MATRICES.glob("*.mtx"), key=matrix_order):
        graph = symmetric_pattern(scipy.io.mmread(path))
        rcm, rcm_profile = rcm_metrics(graph)
        result = renumber_pattern(graph)
        ours = result.bandwidth_after
        readme_rcm, published = columns.get(path.stem, (None, None))
        ratio = ours / rcm if rcm else 1.0
        ratios.append(ratio)
        if ours > rcm:
            worse.append(path.stem)
        rcm_note = f"{rcm}" if readme_rcm in (None, rcm) else f"{rcm} (README {readme_rcm})"
        rows.append([path.stem, graph.shape[0], result.bandwidth_before, rcm_note, ours,
                     f"{ratio:.2f}", published, rcm_profile, result.profile_after,
                     f"{result.seconds:.3f}"])
        records.append({"matrix": path.stem, "n": graph.shape[0],
                        "bw_original": result.bandwidth_before, "bw_rcm": rcm,
                        "bw_rcm_readme": readme_rcm, "bw_ours": ours,
                        "best_published": published, "profile_rcm": rcm_profile,
                        "profile_ours": result.profile_after,
                        "seconds": result.seconds})
    mean = geometric_mean(ratios)
    print(f"## (a) Matrices: bandwidth max |i - j| ({len(rows)} matrices of "
          f"{MATRICES.resolve()})\n")
    print(table(["matrix", "n", "bw original", "bw scipy RCM", "bw ours", "ours / RCM",
                 "best published", "profile RCM", "profile ours", "seconds"], rows))
    print(f"\nGeometric mean of profile ours / RCM: "
          f"{geometric_mean([r['profile_ours'] / r['profile_rcm'] for r in records]):.3f}.")
    print(f"\nGeometric mean of ours / RCM: **{mean:.3f}** "
          f"(target <= 0.75: {verdict(mean <= 0.75)}). "
          f"Worse than RCM on: {', '.join(worse) or 'none'} "
          f"(target none: {verdict(not worse)}). Total {time.perf_counter() - started:.1f} s.")
    published = [(r["bw_ours"], r["best_published"]) for r in records if r["best_published"]]
    if published:
        gap = geometric_mean([o / p for o, p in published])
        print(f"Against the best published bandwidths ({len(published)} matrices): geometric "
              f"mean ours / best = {gap:.3f}.")
    differ = [r["matrix"] for r in records if r["bw_rcm_readme"] not in (None, r["bw_rcm"])]
    if differ:
        print(f"scipy RCM in this run differs from the README's column on {len(differ)} "
              f"matrices ({', '.join(differ)}); the ratios use this run's values.")
    print()
    report["matrices"] = {"rows": records, "geometric_mean_ours_over_rcm": mean, "worse": worse}


# -- (b) box compositions ----------------------------------------------------------------
GMSH_ELEMENT_TYPES = {"line": 1, "quad": 3, "hexahedron": 5, "line3": 8, "quad9": 10,
                      "hexahedron27": 12, "quad8": 16, "hexahedron20": 17}
"""Gmsh's element type numbers of the cell types (Gmsh's node orders are not needed: the
bandwidth depends only on which nodes share a cell)."""


def gmsh_rcmk_metrics(mesh) -> tuple[int, int] | None:
    """Bandwidth and profile of `mesh` renumbered by Gmsh's RCMK (None without gmsh)."""
    try:
        import gmsh
    except ImportError:
        return None
    dim = cell_type_info(mesh.cell_type).dim
    points = np.zeros((mesh.n, 3))
    points[:, :mesh.points.shape[1]] = mesh.points
    gmsh.initialize(["-noenv"])
    gmsh.option.setNumber("General.Terminal", 0)
    try:
        gmsh.model.add("renumbering")
        gmsh.model.addDiscreteEntity(dim, 1)
        gmsh.model.mesh.addNodes(dim, 1, np.arange(1, mesh.n + 1), points.ravel())
        gmsh.model.mesh.addElements(dim, 1, [GMSH_ELEMENT_TYPES[mesh.cell_type]],
                                    [np.arange(1, mesh.m + 1)], [(mesh.cells + 1).ravel()])
        old, new = gmsh.model.mesh.computeRenumbering("RCMK")
        new_of_old = np.empty(mesh.n, dtype=np.intp)
        new_of_old[np.asarray(old, dtype=np.intp) - 1] = np.asarray(new, dtype=np.intp) - 1
    finally:
        gmsh.finalize()
    return cells_bandwidth_profile(new_of_old[mesh.cells], mesh.n)


def gmsh_rcmk_bandwidth(mesh) -> int | None:
    metrics = gmsh_rcmk_metrics(mesh)
    return None if metrics is None else metrics[0]


def plane_by_plane(divisions) -> tuple[int, int]:
    """Bandwidths of the numbering plane by plane from the smallest and the largest face.

    Planes of an (a+1)(b+1)(c+1)-node box numbered one after the other, each row
    by row along its shorter side: a node sees the next plane up to one row and
    one node further.
    """
    a, b, c = np.sort(np.asarray(divisions) + 1)
    return int(a * b + a + 1), int(b * c + b + 1)


def composition(size: int, count: int = 2):
    from stitchmesh.stitch import stitch

    mesh = box((size, size, size), (size, size, size), origin=(0, 0, 0), name="box 0")
    for k in range(1, count):
        mesh = stitch(mesh, box((size, size, size), (size, size, size), origin=(k * size, 0, 0),
                                name=f"box {k}"))
    return mesh


def boxes_section(report: dict) -> None:
    cases = [("two 20^3 boxes sharing a face", composition(20), (40, 20, 20)),
             ("three 12^3 boxes in a row", composition(12, 3), (36, 12, 12)),
             ("two 30^3 boxes sharing a face", composition(30), (60, 30, 30)),
             ("single box 40x20x20", box(size=(40, 20, 20), divisions=(40, 20, 20)),
              (40, 20, 20)),
             ("single box 30x25x10", box(size=(30, 25, 10), divisions=(30, 25, 10)),
              (30, 25, 10)),
             ("single box 24^3", box(size=(24, 24, 24), divisions=(24, 24, 24)),
              (24, 24, 24))]
    rows, records, ok_all = [], [], True
    for label, mesh, grid in cases:
        graph = node_adjacency(mesh)
        rcm = rcm_bandwidth(graph)
        rcm_profile = rcm_mesh_metrics(mesh)[1]
        rcmk = gmsh_rcmk_bandwidth(mesh)
        result = renumber(mesh)
        smallest, largest = plane_by_plane(grid)
        ours = result.bandwidth_after
        if label.startswith("single"):
            ok = ours <= largest
            target = f"<= {largest} (largest face): {verdict(ok)}"
        else:
            limit = min(rcm, rcmk if rcmk is not None else rcm) / 2
            ok = ours <= limit
            target = f"<= {limit:g} (half of RCM and RCMK): {verdict(ok)}"
        ok_all &= ok
        rows.append([label, mesh.n, result.bandwidth_before, rcm, rcmk, ours,
                     f"{ours / rcm:.2f}", smallest, largest, rcm_profile, result.profile_after,
                     result.front.name, f"{result.seconds:.2f}", target])
        records.append({"case": label, "n": mesh.n, "bw_input": result.bandwidth_before,
                        "bw_rcm": rcm, "bw_gmsh_rcmk": rcmk, "bw_ours": ours,
                        "plane_smallest_face": smallest, "plane_largest_face": largest,
                        "profile_rcm": rcm_profile, "profile_ours": result.profile_after,
                        "front": result.front.name, "seconds": result.seconds, "ok": ok})
    print("## (b) Hexahedral boxes and compositions: bandwidth max h_i\n")
    print(table(["mesh", "n", "bw as built", "scipy RCM", "Gmsh RCMK", "ours", "ours / RCM",
                 "plane by plane (smallest face)", "plane by plane (largest face)",
                 "profile RCM", "profile ours", "winning front", "seconds", "target"], rows))
    print(f"\nAll box targets: {verdict(ok_all)}.\n")
    report["boxes"] = records


# -- (c) compositions -------------------------------------------------------------------
def compositions_module():
    """``tests/compositions.py``, the generated compositions (from the tests folder)."""
    import sys

    sys.path.insert(0, str(ROOT / "tests"))
    import compositions

    return compositions


def composition_cases() -> list[tuple[str, object]]:
    """The example models (as stitched) and the set of tests/compositions.py: its
    :func:`tuning_set`."""
    return compositions_module().tuning_set()


def fresh_compositions(seed: int, count: int) -> list[tuple[str, object]]:
    """``tests/compositions.py``'s :func:`fresh_compositions`."""
    return compositions_module().fresh_compositions(seed, count)


def composition_records(cases) -> list[dict]:
    """Bandwidth and profile of each (label, mesh): as given, scipy RCM, the paper's
    method and the default."""
    records = []
    for label, mesh in cases:
        rcm, rcm_profile = rcm_mesh_metrics(mesh)
        paper = renumber(mesh, method="paper")
        ours = renumber(mesh)
        records.append({"case": label, "cell_type": mesh.cell_type, "n": mesh.n,
                        "bw_input": ours.bandwidth_before, "profile_input": ours.profile_before,
                        "bw_rcm": rcm, "profile_rcm": rcm_profile,
                        "bw_paper": paper.bandwidth_after, "profile_paper": paper.profile_after,
                        "bw_ours": ours.bandwidth_after, "profile_ours": ours.profile_after,
                        "seconds": ours.seconds})
    return records


def wider(records: list[dict]) -> list[str]:
    """The cases where ours is wider than RCM or than the paper's method."""
    return [r["case"] for r in records if r["bw_ours"] > min(r["bw_rcm"], r["bw_paper"])]


def compositions_section(report: dict, cases=None, title: str = "(c) Compositions",
                         key: str = "compositions") -> None:
    records = composition_records(composition_cases() if cases is None else cases)
    rows = [[r["case"], r["cell_type"], r["n"], f"{r['bw_input']} / {r['profile_input']}",
             f"{r['bw_rcm']} / {r['profile_rcm']}", f"{r['bw_paper']} / {r['profile_paper']}",
             f"**{r['bw_ours']}** / {r['profile_ours']}", f"{r['bw_ours'] / r['bw_rcm']:.2f}",
             f"{r['bw_ours'] / r['bw_paper']:.2f}", f"{r['seconds']:.2f}"] for r in records]
    mean = geometric_mean([r["bw_ours"] / r["bw_rcm"] for r in records])
    paper_mean = geometric_mean([r["bw_paper"] / r["bw_rcm"] for r in records])
    profile_mean = geometric_mean([r["profile_ours"] / r["profile_rcm"] for r in records])
    worse = wider(records)
    print(f"## {title}: bandwidth max h_i / profile\n")
    print(table(["composition", "cells", "n", "as stitched", "scipy RCM", "method=paper",
                 "ours (default)", "ours / RCM", "ours / paper", "seconds"], rows))
    print(f"\nGeometric mean of bandwidth ours / RCM: **{mean:.3f}** (target <= 0.70: "
          f"{verdict(mean <= 0.70)}; method=\"paper\": {paper_mean:.3f}); of profile ours / "
          f"RCM: {profile_mean:.3f}. Wider than RCM or the paper's method "
          f"on: {', '.join(worse) or 'none'} (target none: {verdict(not worse)}).\n")
    report[key] = {"rows": records, "geometric_mean_ours_over_rcm": mean, "worse": worse}


def held_out_section(report: dict, seeds, count: int) -> None:
    """(c'') One row per seed of fresh compositions, and one for the tuning set (c)."""
    rows, records = [], []
    sets = [(f"seed {seed}", fresh_compositions(seed, count)) for seed in seeds]
    for name, cases in sets + [("the set of (c), tuned on", composition_cases())]:
        found = composition_records(cases)
        ours_rcm = [r["bw_ours"] / r["bw_rcm"] for r in found]
        ours_paper = [r["bw_ours"] / r["bw_paper"] for r in found]
        worst = int(np.argmax(ours_rcm))
        mean = geometric_mean(ours_rcm)
        worse = wider(found)
        rows.append([name, len(found), f"**{mean:.3f}**",
                     f"{geometric_mean([r['bw_paper'] / r['bw_rcm'] for r in found]):.3f}",
                     f"{geometric_mean(ours_paper):.3f}",
                     f"{ours_rcm[worst]:.2f} ({found[worst]['case']})", f"{max(ours_paper):.2f}",
                     len(worse), f"{sum(r['seconds'] for r in found):.1f}",
                     f"{verdict(mean <= 0.70)} / {verdict(not worse)}"])
        records.append({"set": name, "geometric_mean_ours_over_rcm": mean,
                        "geometric_mean_ours_over_paper": geometric_mean(ours_paper),
                        "worst_ours_over_rcm": ours_rcm[worst],
                        "worst_ours_over_paper": max(ours_paper), "worse": worse,
                        "rows": found})
    print(f"## (c'') Fresh compositions, {count} per seed: bandwidth against scipy RCM and "
          f"method=\"paper\"\n")
    print(table(["set", "compositions", "gm ours / RCM", "gm paper / RCM", "gm ours / paper",
                 "worst ours / RCM", "worst ours / paper", "wider than RCM or paper",
                 "renumber() s", "target gm <= 0.70 / never wider"], rows))
    print()
    report["held_out"] = records


# -- (d) the choices inside the frontal method -------------------------------------------
CHOICES = [
    ("default", {}),
    ("paper method", {"method": "paper"}),
    ("orders: nearest only (meshes)", {"order": "nearest"}),
    ("orders: Cuthill-McKee only", {"order": "cm"}),
    ("orders: as found only", {"order": "found"}),
    ("no initial-front ordering", {"order_fronts": False}),
    ("no reversal", {"reverse": False}),
    ("no RCM candidate nor peripheral starts (meshes)", {"peripheral": False}),
    ("no refinement", {"refine": 0}),
    ("no combined level structures", {"combined": False}),
    ("1 finalist", {"finalists": 1}),
    ("8 start nodes (patterns)", {"max_fronts": 8}),
]


def choices_section(report: dict) -> None:
    graphs = []
    for path in sorted(MATRICES.glob("*.mtx"), key=matrix_order):
        graph = symmetric_pattern(scipy.io.mmread(path))
        graphs.append((graph, rcm_bandwidth(graph)))
    cases = [(mesh, rcm_mesh_metrics(mesh)[0]) for _, mesh in composition_cases()]
    boxes = [composition(20), composition(12, 3),
             box(size=(30, 25, 10), divisions=(30, 25, 10))]
    rows, records = [], []
    for label, options in CHOICES:
        method = {"method": options["method"]} if "method" in options else {}
        fronts = {"max_fronts": options["max_fronts"]} if "max_fronts" in options else {}
        tuning = RenumberOptions(**{k: v for k, v in options.items()
                                    if k not in ("method", "max_fronts")})
        pattern_options = {**method, **fronts, "options": tuning}
        mesh_options = {**method, "options": tuning}
        gm = profile_sum = seconds = comp_gm = None
        if not label.endswith("(meshes)"):
            started = time.perf_counter()
            results = [renumber_pattern(g, **pattern_options) for g, _ in graphs]
            seconds = time.perf_counter() - started
            gm = geometric_mean([r.bandwidth_after / rcm
                                 for r, (_, rcm) in zip(results, graphs, strict=True)])
            profile_sum = sum(r.profile_after for r in results)
        box_bands = None
        if not label.endswith("(patterns)"):
            comp_gm = geometric_mean([renumber(m, **mesh_options).bandwidth_after / rcm
                                      for m, rcm in cases])
            box_bands = " / ".join(str(renumber(m, **mesh_options).bandwidth_after)
                                   for m in boxes)
        rows.append([label, None if gm is None else f"{gm:.3f}", profile_sum,
                     None if seconds is None else f"{seconds:.1f}",
                     None if comp_gm is None else f"{comp_gm:.3f}", box_bands])
        records.append({"choice": label, "options": options, "matrices_gm": gm,
                        "matrices_profile_sum": profile_sum, "matrices_seconds": seconds,
                        "compositions_gm": comp_gm, "box_bandwidths": box_bands})
    print("## (d) What each choice is worth\n")
    print(f"Matrices: geometric mean of bandwidth / scipy RCM over the {len(graphs)} matrices, "
          "sum of the profiles, total time. Compositions: geometric mean of bandwidth / RCM "
          f"over the {len(cases)} of table (c). Boxes: bandwidths of two 20^3 boxes, three "
          "12^3 boxes in a row, a 30x25x10 box.\n")
    print(table(["choice", "matrices: gm bw / RCM", "matrices: sum of profiles",
                 "matrices: seconds", "compositions: gm bw / RCM", "boxes: bandwidth"], rows))
    print()
    report["choices"] = records


# -- (e) speed on a million nodes --------------------------------------------------------
def large_section(report: dict, size: int = 79, repeat: int = 3) -> None:
    import os

    started = time.perf_counter()
    mesh = composition(size)
    built = time.perf_counter() - started
    # Wall and CPU (process) time of each, side by side, alternately: on a shared
    # machine the CPU time is the steadier of the two.
    clocks = {"wall": time.perf_counter, "cpu": time.process_time}
    peer_times = {k: [] for k in clocks}
    graph_times, ours_times = [], {k: [] for k in clocks}
    load_before = os.getloadavg()[0]
    for _ in range(repeat):
        started = {k: c() for k, c in clocks.items()}
        graph = node_adjacency(mesh)
        graph_times.append(time.perf_counter() - started["wall"])
        order = reverse_cuthill_mckee(graph, symmetric_mode=True)
        for k, c in clocks.items():
            peer_times[k].append(c() - started[k])
        nnz = graph.nnz
        del graph
        started = {k: c() for k, c in clocks.items()}
        result = renumber(mesh)
        for k, c in clocks.items():
            ours_times[k].append(c() - started[k])
    load = (load_before + os.getloadavg()[0]) / 2
    peer, ours = min(peer_times["wall"]), min(ours_times["wall"])
    ratio = ours / peer
    cpu_ratio = min(ours_times["cpu"]) / min(peer_times["cpu"])
    new_of_old = np.empty(mesh.n, dtype=np.intp)
    new_of_old[order] = np.arange(mesh.n)
    rcm_band, rcm_profile = cells_bandwidth_profile(new_of_old[mesh.cells], mesh.n)
    finished = sum(not row["abandoned"] for row in result.candidates)
    rows = [
        ["mesh", f"{mesh.n:,} nodes, {mesh.m:,} hexahedra (two {size}^3 boxes), "
                 f"{nnz:,} adjacency entries, built in {built:.1f} s"],
        [f"peer: node graph (node_adjacency) + scipy reverse_cuthill_mckee (best of {repeat})",
         f"{peer:.2f} s wall, {min(peer_times['cpu']):.2f} s CPU (graph "
         f"{min(graph_times):.2f} s); bandwidth {rcm_band}, profile {rcm_profile:,}"],
        [f"whole renumber(mesh) call (best of {repeat})",
         f"{ours:.2f} s wall = **{ratio:.1f}x the peer** (target <= 5x: {verdict(ratio <= 5)}); "
         f"{min(ours_times['cpu']):.2f} s CPU = {cpu_ratio:.1f}x; "
         f"{finished} of {len(result.candidates)} candidates ran to the end"],
        ["machine", f"{os.cpu_count()} cores, load average {load:.1f} during the runs"],
        ["bandwidth / profile", f"{result.bandwidth_after} / {result.profile_after:,} "
                                f"(plane by plane from the smallest face: "
                                f"{plane_by_plane((2 * size, size, size))[0]})"],
    ]
    memory = []
    for side in (size // 2, size):
        part = mesh if side == size else composition(side)
        peak = traced_peak(lambda part=part: renumber(part))
        memory.append((side, part.n, peak))
    rows.append(["peak memory of renumber() (numpy arrays, tracemalloc)",
                 "; ".join(f"{n:,} nodes: {peak / 2**20:.0f} MiB = {peak / n:.0f} bytes/node"
                           for _, n, peak in memory)])
    print("## (e) Speed on a million nodes\n")
    print(table(["what", "measured"], rows))
    print()
    report["large"] = {"memory": memory, "n": mesh.n, "nnz": nnz, "peer_seconds": peer_times,
                       "renumber_seconds": ours_times, "ratio": ratio, "cpu_ratio": cpu_ratio,
                       "load_average": load,
                       "rcm_bandwidth": rcm_band, "bandwidth": result.bandwidth_after,
                       "profile": result.profile_after, "finished": finished,
                       "candidates": len(result.candidates)}


# -- (f) tube sheets --------------------------------------------------------------------
def tube_sheet(dim: int, count: int, order: int = 1, lattice: str = "square"):
    """The stitched tube sheet of ``benchmarks/tubesheet.py``'s model file (not renumbered)."""
    import sys
    import warnings

    from stitchmesh.model import build_model, parse_model

    sys.path.insert(0, str(Path(__file__).parent))
    from tubesheet import model_text

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = parse_model(model_text(dim, count, order, lattice),
                            source=f"tube_sheet_{dim}d_{count}.toml")
        return build_model(model, renumber=False).mesh


def tube_sizes(specs: list[str]) -> list[tuple[int, int, int, str]]:
    """``dim:N[:order[:lattice]]`` specs as (dim, N, order, lattice) tuples."""
    sizes = []
    for spec in specs:
        parts = spec.split(":")
        if not 2 <= len(parts) <= 4:
            raise SystemExit(f"--tube-sizes: expected dim:N[:order[:lattice]], got {spec!r}")
        order = int(parts[2]) if len(parts) > 2 else 1
        lattice = parts[3] if len(parts) > 3 else "square"
        if lattice not in ("square", "staggered", "two-sizes") or order not in (1, 2):
            raise SystemExit(f"--tube-sizes: bad order or lattice in {spec!r}")
        sizes.append((int(parts[0]), int(parts[1]), order, lattice))
    return sizes


def tubesheets_section(report: dict, sizes: list[tuple[int, int, int, str]],
                       repeat: int = 2) -> None:
    import os

    rows, records = [], []
    for dim, count, order, lattice in sizes:
        mesh = tube_sheet(dim, count, order, lattice)
        clocks = {"wall": time.perf_counter, "cpu": time.process_time}
        peer = {k: [] for k in clocks}
        ours = {k: [] for k in clocks}
        loads = [os.getloadavg()[0]]
        for _ in range(repeat):  # taking turns
            started = {k: c() for k, c in clocks.items()}
            order = reverse_cuthill_mckee(node_adjacency(mesh), symmetric_mode=True)
            for k, c in clocks.items():
                peer[k].append(c() - started[k])
            started = {k: c() for k, c in clocks.items()}
            result = renumber(mesh)
            for k, c in clocks.items():
                ours[k].append(c() - started[k])
        loads.append(os.getloadavg()[0])
        new_of_old = np.empty(mesh.n, dtype=np.intp)
        new_of_old[order] = np.arange(mesh.n)
        rcm = cells_bandwidth_profile(new_of_old[mesh.cells], mesh.n)
        gmsh_metrics = gmsh_rcmk_metrics(mesh)
        ratio = min(ours["wall"]) / min(peer["wall"])
        cpu_ratio = min(ours["cpu"]) / min(peer["cpu"])
        band = result.bandwidth_after
        narrow = gmsh_metrics is None or band <= gmsh_metrics[0]
        rows.append([f"{dim}D", count, mesh.cell_type, lattice, f"{mesh.n:,}",
                     f"{min(peer['wall']):.2f}",
                     f"{min(ours['wall']):.2f}", f"**{ratio:.1f}x** ({cpu_ratio:.1f}x CPU)",
                     band, rcm[0], None if gmsh_metrics is None else gmsh_metrics[0],
                     None if gmsh_metrics is None else f"{band / gmsh_metrics[0]:.3f}",
                     f"{result.profile_after:,}", f"{rcm[1]:,}",
                     None if gmsh_metrics is None else f"{gmsh_metrics[1]:,}",
                     f"{result.front.name}", f"{verdict(ratio <= 5)} / {verdict(narrow)}",
                     f"{sum(loads) / len(loads):.1f}"])
        records.append({"dim": dim, "count": count, "cell_type": mesh.cell_type,
                        "lattice": lattice, "n": mesh.n, "peer_seconds": peer,
                        "renumber_seconds": ours, "ratio": ratio, "cpu_ratio": cpu_ratio,
                        "bw_ours": band, "bw_rcm": rcm[0],
                        "bw_gmsh_rcmk": None if gmsh_metrics is None else gmsh_metrics[0],
                        "profile_ours": result.profile_after, "profile_rcm": rcm[1],
                        "profile_gmsh_rcmk": None if gmsh_metrics is None else gmsh_metrics[1],
                        "front": result.front.name, "load_average": sum(loads) / len(loads)})
        del mesh, result
    print("## (f) Tube sheets: the whole renumber() against node graph + scipy RCM\n")
    print(f"{os.cpu_count()} cores; best of {repeat}, the two taking turns; load average "
          "(1 min) before and after each row, averaged, in the last column.\n")
    print(table(["dim", "N", "cells", "lattice", "nodes", "graph + RCM s", "renumber() s", "ratio",
                 "bw ours", "bw scipy RCM", "bw Gmsh RCMK", "ours / Gmsh", "profile ours",
                 "profile RCM", "profile Gmsh RCMK", "winning front",
                 "target <= 5x / <= Gmsh", "load"], rows))
    print()
    report["tubesheets"] = records


def traced_peak(function) -> int:
    """Peak bytes of Python and numpy allocations while `function` runs."""
    import gc
    import tracemalloc

    gc.collect()
    tracemalloc.start()
    try:
        function()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--large", action="store_true", help="also the 1,000,000-node speed test")
    parser.add_argument("--large-size", type=int, default=79,
                        help="cells along each edge of the two cubes of the large test")
    parser.add_argument("--skip-choices", action="store_true", help="skip table (d)")
    parser.add_argument("--tubesheets", action="store_true",
                        help="also table (f), tube sheets (2D N = 20, 40, 80; 3D N = 20, 40)")
    parser.add_argument("--only-tubesheets", action="store_true",
                        help="table (f) alone")
    parser.add_argument("--tube-sizes", nargs="+", default=["2:20", "2:40", "2:80", "3:20",
                                                            "3:40"], metavar="DIM:N",
                        help="the tube sheets of table (f), as dim:N[:order[:lattice]] "
                             "(order 1 or 2, lattice square, staggered or two-sizes)")
    parser.add_argument("--repeat", type=int, default=2, help="best of this many, table (f)")
    parser.add_argument("--fresh-seed", type=int, default=2026,
                        help="seed of the fresh compositions of table (c')")
    parser.add_argument("--fresh-count", type=int, default=20,
                        help="number of fresh compositions per seed in tables (c') and (c'')")
    parser.add_argument("--held-out", action="store_true",
                        help="also table (c''), the held-out seeds")
    parser.add_argument("--only-held-out", action="store_true", help="table (c'') alone")
    parser.add_argument("--held-out-seeds", type=int, nargs="+", default=None, metavar="SEED",
                        help="the seeds of table (c'') (default HELD_OUT_SEEDS of "
                             "tests/compositions.py)")
    parser.add_argument("--json", type=Path, default=None, help="also write the numbers here")
    parser.add_argument("--matrices", type=Path, default=None,
                        help="folder of .mtx files (default ../shared/data/matrices when it is "
                             "there, else tests/data)")
    args = parser.parse_args(argv)
    global MATRICES
    MATRICES = choose_matrices(args.matrices)
    report: dict = {}
    if not (args.only_tubesheets or args.only_held_out):
        matrices_section(report)
        boxes_section(report)
        compositions_section(report)
        compositions_section(report, fresh_compositions(args.fresh_seed, args.fresh_count),
                             f"(c') {args.fresh_count} fresh compositions (seed "
                             f"{args.fresh_seed})", "fresh_compositions")
        if not args.skip_choices:
            choices_section(report)
        if args.large:
            large_section(report, args.large_size)
    if args.held_out or args.only_held_out:
        seeds = args.held_out_seeds or compositions_module().HELD_OUT_SEEDS
        held_out_section(report, seeds, args.fresh_count)
    if args.tubesheets or args.only_tubesheets:
        tubesheets_section(report, tube_sizes(args.tube_sizes), args.repeat)
    if args.json is not None:
        args.json.write_text(json.dumps(report, indent=2, default=str))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
