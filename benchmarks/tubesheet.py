"""A real body end to end: ``stitchmesh build`` of a tube sheet against a Gmsh script.

A tube sheet is a square plate with an N x N lattice of circular holes, pitch 1, radius
0.3: each hole cell a ``rectangle_with_hole`` (2D) or ``box_with_cylindrical_hole``
(3D, 2 layers) with 8 elements a side and 4 radially. Two other lattices, so that
nothing is tuned to one layout: ``staggered`` shifts every other row by half a pitch
(each cell's top and bottom sides are shared half with one cell, half with another),
``two-sizes`` gives every other cell (a checkerboard) a hole of radius 0.2.

Both tools run as whole processes, taking turns, best of ``--repeat``: ``stitchmesh
build MODEL -o OUT`` for each output format, and ``benchmarks/tubesheet_gmsh.py``
(the same mesh: same n and m; ``Geometry.AutoCoherence = 0`` and one
``removeAllDuplicates``, RCMK, binary ``.msh``), and Gmsh's default coherence as a
second column where it finishes in time (``--default-max``). Peak RSS is each child's
own (``os.wait4``). The load average is printed with the table. The children run with
Python's bytecode cache on (in the run's temporary directory, filled once before the
timed runs), as an installed package runs: a shell with ``PYTHONDONTWRITEBYTECODE``
set would otherwise compile every module of stitchmesh in every build (0.4-0.5 s).

    python benchmarks/tubesheet.py --dim 2 --sizes 10 20 40 80 --repeat 2
    python benchmarks/tubesheet.py --dim 3 --sizes 10 20 40 --order 2
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import stitchmesh

HERE = Path(__file__).parent
GMSH_SCRIPT = HERE / "tubesheet_gmsh.py"
FORMATS = (".vtu", ".msh", ".inp")


def model_text(dim: int, count: int, order: int = 1, lattice: str = "square",
               layers: int = 2, thickness: float = 0.2) -> str:
    """The model file of an N x N tube sheet: one ``[[subarea]]`` row pattern per row.

    The holes' node and facet sets are numbered per copy (``hole_<k>``); the cells of
    the rows keep their names (``row_<j>``)."""
    lines = ['[model]', f'name = "tube_sheet_{dim}d_{count}"', ""]
    quadratic = "order = 2\nserendipity = true\n" if order == 2 else ""
    for j in range(count):
        radii = [0.3 if lattice == "square" or (i + j) % 2 == 0 else 0.2 for i in range(count)]
        x0 = 0.5 if lattice == "staggered" and j % 2 else 0.0
        if dim == 2:
            shape = ('shape = "rectangle_with_hole"\n'
                     f'origin = [{x0}, {float(j)}]\nsize = [1.0, 1.0]\n'
                     'hole_radii = 0.3\ndivisions = [8, 8, 4]\n')
            key = "hole_radii"
        else:
            shape = ('shape = "box_with_cylindrical_hole"\n'
                     f'origin = [{x0}, {float(j)}, 0.0]\nsize = [1.0, 1.0, {thickness}]\n'
                     f'hole_radius = 0.3\ndivisions = [8, 8, {layers}, 4]\n')
            key = "hole_radius"
        vary = f", vary = {{ {key} = {radii} }}" if lattice == "two-sizes" else ""
        step = "[1.0, 0.0]" if dim == 2 else "[1.0, 0.0, 0.0]"
        lines += ["[[subarea]]", f'name = "row_{j}"', shape + quadratic.rstrip("\n"),
                  f'pattern = {{ kind = "linear", count = {count}, step = {step}, '
                  f'numbered_sets = ["hole"]{vary} }}', ""]
    return "\n".join(line for line in lines if line is not None)


def child_environment(workdir: Path) -> dict[str, str]:
    """The environment of the timed children: bytecode cached under `workdir`, filled
    with the modules of stitchmesh and those a build and the Gmsh script import."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env["PYTHONPYCACHEPREFIX"] = str(workdir / "pycache")
    subprocess.run([sys.executable, "-m", "compileall", "-q",
                    str(Path(stitchmesh.__file__).parent)], env=env, check=True)
    subprocess.run([sys.executable, "-c", "import gmsh, meshio, tqdm, stitchmesh.cli.build, "
                    "stitchmesh.model, stitchmesh.io, stitchmesh.renumber"], env=env, check=True)
    return env


def run(command: list[str], timeout: float, env=None) -> tuple[float, float, str]:
    """Wall seconds, peak RSS (MB) and stdout of one child process."""
    start = time.perf_counter()
    with tempfile.TemporaryFile("w+") as out:
        child = subprocess.Popen(command, stdout=out, stderr=subprocess.PIPE, text=True,
                                 env=env)
        deadline = start + timeout
        while True:
            pid, status, usage = os.wait4(child.pid, os.WNOHANG)
            if pid:
                break
            if time.perf_counter() > deadline:
                child.kill()
                os.wait4(child.pid, 0)
                raise TimeoutError(" ".join(command))
            time.sleep(0.005)
        seconds = time.perf_counter() - start
        child.returncode = os.waitstatus_to_exitcode(status)
        stderr = child.stderr.read()
        if child.returncode:
            raise RuntimeError(f"{' '.join(command)} exited {child.returncode}: {stderr}")
        out.seek(0)
        return seconds, usage.ru_maxrss / 1024, out.read()


def measure(dim: int, count: int, order: int, lattice: str, repeat: int, formats,
            default_max: int, timeout: float, workdir: Path, env=None) -> dict:
    """One row: every tool's best time and peak RSS, taking turns."""
    model = workdir / f"tube_{dim}_{count}_{order}_{lattice}.toml"
    model.write_text(model_text(dim, count, order, lattice), encoding="utf-8")
    gmsh_base = [sys.executable, str(GMSH_SCRIPT), "--dim", str(dim), "-N", str(count),
                 "--order", str(order), "--lattice", lattice]
    tools = {f"stitchmesh {fmt}": [sys.executable, "-m", "stitchmesh.cli", "build",
                                   str(model), "-o", str(workdir / f"out{fmt}"), "--json"]
             for fmt in formats}
    tools["gmsh"] = [*gmsh_base, "-o", str(workdir / "gmsh.msh")]
    if count <= default_max:
        tools["gmsh default"] = [*gmsh_base, "--default", "-o", str(workdir / "gmsh_d.msh")]
    best = {name: (float("inf"), 0.0) for name in tools}
    info = {}
    for _ in range(repeat):
        for name, command in tools.items():
            try:
                seconds, rss, out = run(command, timeout, env)
            except TimeoutError:
                best[name] = (float("nan"), float("nan"))
                continue
            best[name] = (min(best[name][0], seconds), max(best[name][1], rss))
            info[name] = json.loads(out.strip().splitlines()[-1] if name.startswith("gmsh")
                                    else out)
    row = {"dim": dim, "N": count, "order": order, "lattice": lattice, "tools": best}
    ours = next(v for k, v in info.items() if k.startswith("stitchmesh"))
    peer = info["gmsh"]
    row.update(n=ours["n"], m=ours["m"], gmsh_n=peer["nodes"], gmsh_m=peer["elements"],
               bandwidth=ours["bandwidth_after"], profile=ours["profile_after"],
               gmsh_bandwidth=peer["bandwidth"])
    return row


def table(rows: list[dict], formats) -> str:
    head = ["dim", "N", "cell", "n", "Gmsh n", *[f"{f} s / MB" for f in formats],
            "Gmsh s / MB", "Gmsh default s", *[f"{f} / Gmsh" for f in formats],
            "RSS / Gmsh", "bandwidth", "Gmsh RCMK", "profile"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---:|" * len(head)]
    for row in rows:
        tools = row["tools"]
        gmsh_s, gmsh_mb = tools["gmsh"]
        ours = [tools[f"stitchmesh {f}"] for f in formats]
        default = tools.get("gmsh default", (float("nan"), 0))[0]
        cells = {1: "quad" if row["dim"] == 2 else "hex",
                 2: "quad8" if row["dim"] == 2 else "hex20"}[row["order"]]
        lines.append("| " + " | ".join([
            f"{row['dim']}D", str(row["N"]), cells, f"{row['n']:,}", f"{row['gmsh_n']:,}",
            *[f"{s:.2f} / {mb:,.0f}" for s, mb in ours], f"{gmsh_s:.2f} / {gmsh_mb:,.0f}",
            "–" if default != default else f"{default:.2f}",
            *[f"{s / gmsh_s:.2f}" for s, _ in ours],
            f"{max(mb for _, mb in ours) / gmsh_mb:.2f}",
            str(row["bandwidth"]), str(row["gmsh_bandwidth"]), f"{row['profile']:,}"]) + " |")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dim", type=int, nargs="+", default=[2, 3])
    parser.add_argument("--sizes", type=int, nargs="+", default=[5, 10, 20])
    parser.add_argument("--order", type=int, nargs="+", default=[1])
    parser.add_argument("--lattice", nargs="+", default=["square"],
                        choices=("square", "staggered", "two-sizes"))
    parser.add_argument("--formats", nargs="+", default=list(FORMATS))
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--default-max", type=int, default=10,
                        help="run Gmsh's default coherence up to this N")
    parser.add_argument("--timeout", type=float, default=600.0)
    parser.add_argument("--json", help="also write the rows to this file")
    args = parser.parse_args(argv)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        env = child_environment(Path(tmp))
        for lattice in args.lattice:
            for dim in args.dim:
                for order in args.order:
                    for count in args.sizes:
                        load = os.getloadavg()[0]
                        row = measure(dim, count, order, lattice, args.repeat, args.formats,
                                      args.default_max, args.timeout, Path(tmp), env)
                        row["load"] = load
                        rows.append(row)
                        print(f"{lattice} {dim}D order {order} N={count}: load {load:.1f}, "
                              + ", ".join(f"{k} {s:.2f} s {mb:.0f} MB"
                                          for k, (s, mb) in row["tools"].items()),
                              file=sys.stderr, flush=True)
    loads = [row["load"] for row in rows]
    print(f"load average {min(loads):.1f}-{max(loads):.1f} on {os.cpu_count()} cores, "
          f"best of {args.repeat}, tools taking turns\n")
    for lattice in args.lattice:
        print(f"lattice: {lattice}\n")
        print(table([r for r in rows if r["lattice"] == lattice], args.formats))
        print()
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1), encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
