"""Every solver side by side on the same systems, and the numbering's payoff.

**Solvers** (default): linear elasticity on 3D boxes of trilinear hexahedra
(``box(size=(1, 1, 2), divisions=(k, k, 2k))``, clamped at z = 0, a shear
traction at z = 2; k = 14, 21, 28: 18,900, 60,984 and 141,288 DOFs, the rows
of issue 12) and on 2D Kirsch plates of bilinear quads
(``stitchmesh.fem.validation.kirsch_mesh(n)``: one notched rectangle graded
toward the hole, symmetry supports, Kirsch's tractions; n = 70, 158, 316:
about 20k, 100k and 400k DOFs), each renumbered by ``stitchmesh.renumber``
and assembled once. The same system is solved by every solver of
``stitchmesh.fem.solvers`` -- banded Cholesky, PARDISO, AMG-CG, SuperLU
(only up to ``--superlu-max`` DOFs: at 141k it needs 224 s and 10 GB) -- and
by ``auto``, each in a fresh forked process (so that each one's peak
resident memory can be measured: the growth of VmHWM over the process's
resident size when the solve starts; the optional packages and MKL are
loaded once before, their load time reported apart), ``--repeat`` rounds with the solvers
interleaved within each round, each round starting with the next solver (a
solve right after PARDISO's was measured up to 1.5x slower), best time of
the rounds. Printed: DOFs, half
bandwidth, seconds and peak MB per solver, auto's choice, its time and its
ratio to the best solver of the row, the ratio of the chosen solver's own
time to the best (the quality of the choice, apart from the noise of auto's
own runs on a busy machine), and the largest difference of each
solver's displacements from the banded ones (relative to the largest).

Threads: every solver runs on one core. OpenBLAS (the banded factor) and
MKL (PARDISO) are limited to one thread (``OPENBLAS_NUM_THREADS``,
``MKL_NUM_THREADS``, ``OMP_NUM_THREADS`` set to 1 unless already set), and
SuperLU and pyamg are single-threaded; a multi-threaded OpenBLAS can be many
times slower on the banded factor on a busy machine.

**Numberings** (``--numberings``): one 3D model (Goodier's cavity,
``stitchmesh.fem.validation.goodier_mesh``) solved by banded Cholesky with the
nodes numbered as stitched (Theorem 2), by scipy's reverse Cuthill-McKee and
by stitchmesh's frontal renumbering, and by SuperLU on the last; half
bandwidths, storage, factor times and their ratios to the stitched numbering,
and the assembly time in-house against scikit-fem.

Run: ``python benchmarks/solve.py [--rows box:14 plate:70 ...] [--repeat 3] [--json]``
or ``python benchmarks/solve.py --numberings [--size 8 8 3] [--repeat 3] [--json]``.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", os.environ["OPENBLAS_NUM_THREADS"])
os.environ.setdefault("OMP_NUM_THREADS", os.environ["OPENBLAS_NUM_THREADS"])

import argparse
import ctypes
import json
import multiprocessing
import platform
import sys
import time
from pathlib import Path

import numpy as np
import scipy
from scipy.sparse.csgraph import reverse_cuthill_mckee

from stitchmesh import Mesh, box
from stitchmesh.fem import Material, Support, Symmetry, Traction, assemble_system
from stitchmesh.fem.exact import goodier_stress, kirsch_stress
from stitchmesh.fem.interop import to_skfem
from stitchmesh.fem.solvers import (
    OPTIONAL_PACKAGES,
    banded_cholesky,
    installed_solvers,
    solve_system,
    sparse_direct,
)
from stitchmesh.fem.validation import NU, goodier_mesh, kirsch_mesh
from stitchmesh.optional import available, require
from stitchmesh.renumber import renumber
from stitchmesh.topology import node_adjacency

ROWS = ("box:14", "box:21", "box:28", "plate:70", "plate:158", "plate:316")
"""The default rows: 3D boxes (k) and 2D plates (n)."""

SOLVER_ORDER = ("banded", "pardiso", "amg", "sparse")


def row_system(row: str):
    """The renumbered mesh and the assembled system of a row ``box:K`` or ``plate:N``."""
    kind, _, size = row.partition(":")
    size = int(size)
    if kind == "box":
        mesh = box(size=(1.0, 1.0, 2.0), divisions=(size, size, 2 * size))
        supports, loads = [Support("zmin")], [Traction("zmax", [0.1, 0.0, 0.0])]
    elif kind == "plate":
        mesh = kirsch_mesh(size)
        supports = [Symmetry("symmetry_x"), Symmetry("symmetry_y")]
        loads = [Traction(name, lambda x, n: np.einsum("pij,pj->pi",
                                                       kirsch_stress(x, 1.0, 1.0), n))
                 for name in ("outer_x", "outer_y")]
    else:
        raise SystemExit(f"--rows: expected box:K or plate:N, got {row!r}")
    mesh = renumber(mesh).mesh
    return mesh, assemble_system(mesh, Material(1.0, NU), supports, loads)


def _peak_rss_kib() -> tuple[int, int]:
    with open("/proc/self/status", encoding="ascii") as status:
        fields = dict(line.split(":", 1) for line in status)
    return int(fields["VmRSS"].split()[0]), int(fields["VmHWM"].split()[0])


def _child(connection, solver, matrix, rhs, points, free, dofs_per_node):
    try:  # give the heap's free pages back, so that what the solve allocates is counted
        ctypes.CDLL("libc.so.6").malloc_trim(0)
    except (OSError, AttributeError):
        pass
    try:
        with open("/proc/self/clear_refs", "w", encoding="ascii") as refs:
            refs.write("5")  # resets VmHWM to the current resident size
    except OSError:
        pass
    base, _ = _peak_rss_kib()
    began = time.perf_counter()
    try:
        x, report = solve_system(matrix, rhs, solver, points=points, free=free,
                                 dofs_per_node=dofs_per_node)
    except Exception as error:  # report it in the table, go on with the others
        connection.send({"error": f"{type(error).__name__}: {error}"})
        return
    seconds = time.perf_counter() - began
    _, peak = _peak_rss_kib()
    connection.send({"seconds": seconds, "peak_bytes": 1024 * (peak - base),
                     "report": report.to_dict(), "x": x})


def measure(solver, system, matrix, rhs) -> dict:
    """Run one solve in a fresh forked process: seconds, peak memory, report, solution."""
    context = multiprocessing.get_context("fork")
    receive, send = context.Pipe(duplex=False)
    process = context.Process(target=_child, args=(send, solver, matrix, rhs,
                                                   system.mesh.points, system.free,
                                                   system.dofs_per_node))
    process.start()
    send.close()
    try:
        result = receive.recv()
    except EOFError:
        result = {"error": f"the process died (exit code {process.join() or process.exitcode})"}
    process.join()
    return result


def usable_solvers() -> tuple[str, ...]:
    """The installed solvers whose packages also import (pypardiso may lack MKL's library)."""
    return tuple(name for name in installed_solvers()
                 if name not in OPTIONAL_PACKAGES or available(OPTIONAL_PACKAGES[name]))


def preload() -> dict:
    """Load the optional packages (and MKL) once, in this process, before forking.

    Every forked solve then measures the solve itself, as in a program that
    solves more than once; the seconds of the one-time load are reported apart.
    """
    seconds = {}
    if "pardiso" in usable_solvers():
        began = time.perf_counter()
        require("pypardiso", "the pardiso solver").PyPardisoSolver(mtype=2)  # loads mkl_rt
        seconds["pypardiso and MKL"] = time.perf_counter() - began
    if "amg" in usable_solvers():
        began = time.perf_counter()
        require("pyamg", "the amg solver")

        seconds["pyamg"] = time.perf_counter() - began
    return seconds


def run(rows, repeat: int, superlu_max: int, solvers=None) -> dict:
    solvers = [s for s in (solvers or SOLVER_ORDER) if s in usable_solvers()]
    loading = preload()
    out = []
    for row in rows:
        mesh, system = row_system(row)
        matrix, rhs = system.reduced()
        dofs = matrix.shape[0]
        names = [s for s in solvers if s != "sparse" or dofs <= superlu_max] + ["auto"]
        best: dict[str, dict] = {}
        for round_ in range(repeat):  # each round starts with the next solver
            shift = round_ % len(names)
            for name in names[shift:] + names[:shift]:
                result = measure(name, system, matrix, rhs)
                if "error" in result or name not in best or \
                        result["seconds"] < best[name]["seconds"]:
                    best[name] = result if name not in best or "error" not in result \
                        else best[name]
        reference = best.get("banded", {}).get("x")
        entry = {"row": row, "dim": mesh.dim, "n": mesh.n, "dofs": dofs, "nnz": matrix.nnz,
                 "solvers": {}}
        for name, result in best.items():
            item = {k: v for k, v in result.items() if k != "x"}
            if reference is not None and "x" in result:
                scale = float(np.abs(reference).max())
                item["difference_to_banded"] = float(np.abs(result["x"] - reference).max()
                                                     / scale)
            entry["solvers"][name] = item
        timed = {k: v["seconds"] for k, v in entry["solvers"].items()
                 if k != "auto" and "seconds" in v}
        auto = entry["solvers"]["auto"]
        entry["half_bandwidth"] = next(v["report"]["half_bandwidth"]
                                       for v in entry["solvers"].values() if "report" in v)
        entry["best"] = min(timed, key=timed.get)
        if "report" in auto:
            entry["auto_choice"] = auto["report"]["solver"]
            entry["auto_reason"] = auto["report"]["reason"]
            entry["auto_ratio"] = auto["seconds"] / timed[entry["best"]]
            entry["choice_ratio"] = timed.get(entry["auto_choice"], np.nan) / \
                timed[entry["best"]]
        out.append(entry)
        print(f"# {row}: {dofs} DOFs done", file=sys.stderr, flush=True)
    return {"rows": out, "repeat": repeat, "load_seconds": loading, "threads": {
        k: os.environ.get(k) for k in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                                       "OMP_NUM_THREADS")},
        "machine": f"{platform.machine()} {platform.processor() or ''}".strip(),
        "cpus": os.cpu_count(), "numpy": np.__version__, "scipy": scipy.__version__}


def _cell(item: dict | None) -> str:
    if item is None:
        return "-"
    if "error" in item:
        return "failed"
    return f"{item['seconds']:.3g} s, {item['peak_bytes'] / 1e6:.0f} MB"


LABELS = {"banded": "banded Cholesky", "pardiso": "PARDISO", "amg": "AMG-CG",
          "sparse": "SuperLU"}


def table(result: dict) -> str:
    threads = ", ".join(f"{k}={v}" for k, v in result["threads"].items())
    loads = ", ".join(f"{k} {v:.2g} s" for k, v in result.get("load_seconds", {}).items())
    lines = [f"best of {result['repeat']} rounds, each solver in its own process, {threads}; "
             f"loaded once before (not in the times): {loads or 'nothing'}",
             "",
             "| model | DOFs | l | " + " | ".join(LABELS.values()) +
             " | auto's choice | auto | auto / best | choice / best |",
             "|---|---:|---:|" + "---:|" * len(LABELS) + "---|---:|---:|---:|"]
    for row in result["rows"]:
        solvers = row["solvers"]
        kind, _, size = row["row"].partition(":")
        model = (f"box {size}x{size}x{2 * int(size)}" if kind == "box"
                 else f"plate n={size}")
        cells = [_cell(solvers.get(name)) for name in LABELS]
        auto = solvers["auto"]
        lines.append(f"| {model} | {row['dofs']:,} | {row['half_bandwidth']:,} | "
                     + " | ".join(cells) +
                     f" | {row.get('auto_choice', 'failed')} | {_cell(auto)} | "
                     f"{row.get('auto_ratio', float('nan')):.2f} | "
                     f"{row.get('choice_ratio', float('nan')):.2f} |")
    lines += ["", "largest difference from the banded displacements (relative to the largest):"]
    for row in result["rows"]:
        diffs = ", ".join(f"{k} {v['difference_to_banded']:.1e}"
                          for k, v in row["solvers"].items()
                          if "difference_to_banded" in v and k != "banded")
        lines.append(f"  {row['row']}: {diffs}")
    lines += ["", "auto's reasons:"]
    lines += [f"  {row['row']}: {row.get('auto_reason', '')}" for row in result["rows"]]
    return "\n".join(lines)


def permuted(mesh: Mesh, old_of_new: np.ndarray, name: str) -> Mesh:
    """`mesh` with node ``old_of_new[k]`` renumbered ``k`` (sets follow)."""
    new_of_old = np.empty_like(old_of_new)
    new_of_old[old_of_new] = np.arange(len(old_of_new))
    return Mesh(mesh.points[old_of_new], new_of_old[mesh.cells], mesh.cell_type,
                {k: new_of_old[v] for k, v in mesh.node_sets.items()}, dict(mesh.cell_sets),
                name)


def problem():
    loads = [Traction(f"outer_{c}", lambda x, n: np.einsum("pij,pj->pi",
                                                          goodier_stress(x, 1.0, 1.0, NU), n))
             for c in "xyz"]
    return Material(1.0, NU), [Symmetry(f"symmetry_{c}") for c in "xyz"], loads


def numberings(mesh: Mesh) -> dict[str, Mesh]:
    out = {"original (Theorem 2)": mesh.with_name("original")}
    graph = node_adjacency(mesh).tocsr()
    out["scipy RCM"] = permuted(mesh, reverse_cuthill_mckee(graph, symmetric_mode=True)
                                .astype(np.intp), "rcm")
    try:
        from stitchmesh.renumber import renumber
    except ImportError:  # pragma: no cover - renumber is part of the package
        return out
    out["stitchmesh renumber"] = renumber(mesh).mesh.with_name("stitchmesh")
    return out


def timed(solver, matrix, rhs, repeat: int):
    best = None
    for _ in range(repeat):
        x, report = solver(matrix, rhs)
        if best is None or report.factor_seconds < best[1].factor_seconds:
            best = (x, report)
    return best


def assembly_times(mesh: Mesh, repeat: int) -> dict:
    """Seconds to assemble the stiffness matrix, in-house and with scikit-fem."""
    material = Material(1.0, NU)
    times = {"stitchmesh": min(_seconds(lambda: assemble_system(mesh, material))
                               for _ in range(repeat))}
    if not available("skfem"):
        return times
    skfem = require("skfem", "the scikit-fem comparison")
    elasticity = require("skfem.models.elasticity", "the scikit-fem comparison")
    lame_parameters, linear_elasticity = elasticity.lame_parameters, elasticity.linear_elasticity

    def with_skfem():
        basis = skfem.Basis(to_skfem(mesh), skfem.ElementVector(skfem.ElementHex1()),
                            intorder=3)
        return skfem.asm(linear_elasticity(*lame_parameters(1.0, NU)), basis)

    times["scikit-fem"] = min(_seconds(with_skfem) for _ in range(repeat))
    times["scikit-fem version"] = skfem.__version__
    return times


def _seconds(function) -> float:
    start = time.perf_counter()
    function()
    return time.perf_counter() - start


def numbering_run(size, repeat: int) -> dict:
    mesh = goodier_mesh(*size)
    material, supports, loads = problem()
    rows, reference, solutions, systems = [], None, {}, {}
    for label, numbered in numberings(mesh).items():
        system = assemble_system(numbered, material, supports, loads)
        matrix, rhs = system.reduced()
        systems[label] = (matrix, rhs)
        # the original numbering's band is wide: one run is enough (and long)
        x, report = timed(banded_cholesky, matrix, rhs,
                          1 if label.startswith("original") else repeat)
        displacement = np.empty((mesh.n, 3))
        displacement[_original_nodes(mesh, numbered)] = system.expand(x).reshape(-1, 3)
        solutions[label] = displacement
        rows.append({"numbering": label, **report.to_dict(), "solver": "banded Cholesky"})
        reference = reference or report
    label = list(systems)[-1]
    _, report = timed(sparse_direct, *systems[label], repeat)
    rows.append({"numbering": label, **report.to_dict(), "solver": "SuperLU (splu)"})
    for row in rows:
        row["storage_ratio"] = row["factor_bytes"] / reference.factor_bytes
        row["factor_time_ratio"] = row["factor_seconds"] / reference.factor_seconds
    values = list(solutions.values())
    agreement = max(float(np.abs(v - values[0]).max()) for v in values)
    return {
        "model": f"goodier_mesh{tuple(size)}", "n": mesh.n, "m": mesh.m,
        "blas_threads": os.environ.get("OPENBLAS_NUM_THREADS"),
        "machine": f"{platform.machine()} {platform.processor() or ''}".strip(),
        "numpy": np.__version__, "scipy": scipy.__version__,
        "rows": rows, "max_difference_between_numberings": agreement,
        "assembly_seconds": assembly_times(mesh, repeat),
    }


def _original_nodes(original: Mesh, numbered: Mesh) -> np.ndarray:
    """For each node of `numbered`, the node of `original` at the same place."""
    from scipy.spatial import cKDTree

    _, index = cKDTree(original.points).query(numbered.points)
    return index


def numbering_table(result: dict) -> str:
    lines = [
        f"{result['model']}: {result['n']} nodes, {result['m']} hexahedra, "
        f"{result['rows'][0]['dofs']} DOFs; BLAS threads {result['blas_threads']}",
        "",
        "| numbering | solver | half bandwidth l | factor storage | factor s | "
        "substitution s | storage / original | factor time / original |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for row in result["rows"]:
        lines.append(
            f"| {row['numbering']} | {row['solver']} | {row['half_bandwidth']} | "
            f"{row['factor_bytes'] / 1e6:.1f} MB | {row['factor_seconds']:.3g} | "
            f"{row['substitution_seconds']:.3g} | {row['storage_ratio']:.3f} | "
            f"{row['factor_time_ratio']:.3f} |")
    assembly = result["assembly_seconds"]
    lines += ["", f"largest difference between the numberings' displacements: "
                  f"{result['max_difference_between_numberings']:.2e}", "",
              "| assembly of K | seconds |", "|---|---:|"]
    lines += [f"| {k} | {v:.3g} |" for k, v in assembly.items() if isinstance(v, float)]
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", nargs="+", default=ROWS, metavar="ROW",
                        help="box:K (3D, K x K x 2K hexahedra) or plate:N (2D Kirsch plate)")
    parser.add_argument("--solvers", nargs="+", default=SOLVER_ORDER, choices=SOLVER_ORDER)
    parser.add_argument("--superlu-max", type=int, default=70_000, metavar="DOFS",
                        help="run SuperLU only up to this many DOFs")
    parser.add_argument("--numberings", action="store_true",
                        help="the numbering's payoff on Goodier's mesh instead")
    parser.add_argument("--size", type=int, nargs=3, default=(8, 8, 3),
                        metavar=("N", "NR", "M"),
                        help="--numberings: goodier_mesh divisions (sphere patch, radial, "
                             "outer layer)")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--table", type=Path, metavar="RESULT.json",
                        help="print the table of a saved --json result instead of measuring")
    args = parser.parse_args(argv)
    if args.table:
        print(table(json.loads(args.table.read_text(encoding="utf-8"))))
        return 0
    if args.numberings:
        result = numbering_run(args.size, args.repeat)
        print(json.dumps(result, indent=2) if args.json else numbering_table(result))
        return 0
    result = run(args.rows, args.repeat, args.superlu_max, args.solvers)
    print(json.dumps(result, indent=2) if args.json else table(result))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
