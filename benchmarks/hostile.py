"""Issue 24's hostile inputs, re-run: each must exit 0 (a correct result) or 2 (one line
naming the problem, nothing written) within 20 s and 6 GB.

    python benchmarks/hostile.py [--only NAME ...] [--timeout 60]

Each case runs ``stitchmesh`` in a fresh directory; the peak resident memory is sampled
from ``/proc`` every 20 ms (``/usr/bin/time`` cannot be used: the stages reset Linux's
high-water mark). Prints one row per case and the load average; exits 1 if a case breaks
the promise.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

LIMIT_BYTES = 6e9
LIMIT_SECONDS = 20.0

SQUARE = "vertices = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]"
PLATE = f"""[[subarea]]
shape = "quadrilateral"
{SQUARE}
divisions = [4, 4]

[material]
E = 1000.0
nu = 0.3
"""
SWEPT = ("[parameters]\nstiff = 1000.0\n\n" + PLATE.replace("E = 1000.0", 'E = "stiff"')
         + '\n[[support]]\nset = "left"\n')
BOX = '[[subarea]]\nshape = "box"\ndivisions = [{n}, {n}, {n}]\n'


def chain(depth: int) -> str:
    lines = ["[parameters]", "p0 = 1.0"] + [f'p{k} = "p{k - 1} + 1"' for k in range(1, depth)]
    return "\n".join(lines) + f'\n\n[[subarea]]\nshape = "box"\nsize = "p{depth - 1}"\n'


def generate_inp(lines: int, count: int) -> str:
    text = "*NODE\n1, 0, 0\n2, 1, 0\n3, 1, 1\n4, 0, 1\n*ELEMENT, TYPE=CPS4\n1, 1, 2, 3, 4\n"
    return text + "".join(f"*NSET, NSET=s{k}, GENERATE\n1, {count}, 1\n" for k in range(lines))


SPLINE = """[[subarea]]
shape = "quadrilateral"
vertices = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
divisions = [2, 2]
edges = { "0-1" = { spline = [[0.8, -0.5], [0.2, -0.5], [0.2, 0.3], [0.8, 0.3]] } }
"""

CASES = {
    # name: (files {name: text}, argv)
    "amg on a body held in x only": (
        {"m.toml": PLATE + '\n[[support]]\nset = "left"\ncomponents = ["x"]\n\n[[load]]\n'
                           'type = "traction"\nset = "right"\nvalue = [1.0, 0.0]\n'},
        ["solve", "m.toml", "-o", "r.vtu", "--solver", "amg"]),
    "supports that disagree": (
        {"m.toml": PLATE + '\n[[support]]\nset = "left"\n\n[[support]]\nset = "left"\n'
                           'components = ["x"]\nvalue = 1.0\n'},
        ["solve", "m.toml", "-o", "r.vtu"]),
    "a spline edge that loops at 2 divisions": ({"m.toml": SPLINE},
                                                ["build", "m.toml", "-o", "m.vtu"]),
    "a size of 1e-300": ({"m.toml": '[[subarea]]\nshape = "box"\nsize = [1e-300, 1.0, 1.0]\n'},
                         ["build", "m.toml", "-o", "m.vtu", "--json"]),
    "*SURFACE naming a missing element": (
        {"m.inp": "*NODE\n1, 0, 0\n2, 1, 0\n3, 1, 1\n4, 0, 1\n*ELEMENT, TYPE=CPS4\n"
                  "1, 1, 2, 3, 4\n*SURFACE, NAME=s, TYPE=ELEMENT\n99, S1\n"},
        ["info", "m.inp"]),
    "converge --levels 1 3": ({"m.toml": PLATE + '\n[[support]]\nset = "left"\n'},
                              ["converge", "m.toml", "--levels", "1", "3"]),
    "a 1D line: build": ({"m.toml": '[[subarea]]\nshape = "line"\nstart = [0.0]\nend = [1.0]\n'
                                   'divisions = 10\n'},
                        ["build", "m.toml", "-o", "m.vtu"]),
    "a 1M-element 1D line build": (
        {"m.toml": '[[subarea]]\nshape = "line"\nstart = [0.0]\nend = [1.0]\n'
                   'divisions = 1000000\n'},
        ["build", "m.toml", "-o", "m.vtu"]),
    "a parameter chain 3000 deep": ({"m.toml": chain(3000)}, ["build", "m.toml", "-o", "m.vtu"]),
    "an .xdmf whose data item is not HDF5": (
        {"m.xdmf": '<?xml version="1.0"?>\n<Xdmf Version="3.0"><Domain><Grid Name="g">'
                   '<Topology TopologyType="Quadrilateral" NumberOfElements="1"><DataItem '
                   'Dimensions="1 4" NumberType="Int" Format="HDF">m.h5:/cells</DataItem>'
                   '</Topology><Geometry GeometryType="XY"><DataItem Dimensions="4 2" '
                   'Format="HDF">m.h5:/points</DataItem></Geometry></Grid></Domain></Xdmf>\n',
         "m.h5": "not hdf5 at all\n"},
        ["info", "m.xdmf"]),
    "a box of 300^3 hexahedra": ({"m.toml": BOX.format(n=300)},
                                 ["build", "m.toml", "-o", "m.vtu"]),
    "60 *NSET GENERATE lines of 20 M nodes": ({"m.inp": generate_inp(60, 20_000_000)},
                                               ["info", "m.inp"]),
    "partition --tries 100000000": ({"m.toml": BOX.format(n=4)},
                                    ["partition", "m.toml", "--parts", "2", "-o", "p.vtu",
                                     "--tries", "100000000"]),
    "sweep --workers 100000": ({"m.toml": SWEPT}, ["sweep", "m.toml", "--vary", "stiff=1:2:2",
                                                   "--workers", "100000"]),
    "sweep --scheduler at an address that swallows packets": (
        {"m.toml": SWEPT},
        ["sweep", "m.toml", "--vary", "stiff=1:2:2", "--scheduler",
         "tcp://10.255.255.1:8786"]),
    "a linear pattern of 15,000 copies": (
        {"m.toml": f'[[subarea]]\nshape = "quadrilateral"\n{SQUARE}\ndivisions = [2, 2]\n'
                   'pattern = { kind = "linear", count = 15000, step = [1.0, 0.0] }\n'},
        ["build", "m.toml", "-o", "m.vtu"]),
    "a directory as a mesh": ({"d/x": ""}, ["info", "d"]),
    "/dev/zero as a mesh": ({}, ["info", "/dev/zero"]),
    "an unwritable target": ({"m.toml": BOX.format(n=2)},
                             ["build", "m.toml", "-o", "/proc/m.vtu"]),
    "a full-turn revolve under [model] element_size": (
        {"m.toml": '[model]\nelement_size = 0.5\n\n[[subarea]]\nshape = "revolve"\n'
                   'angle = 360.0\n[subarea.section]\nshape = "quadrilateral"\n'
                   'vertices = [[1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0]]\n'},
        ["build", "m.toml", "-o", "m.vtu"]),
}


def peak_rss(pid: int, stop: threading.Event, peak: list) -> None:
    """Sample the resident memory of `pid` and its children until `stop`."""
    while not stop.is_set():
        total = 0
        for task in [pid, *_children(pid)]:
            try:
                with open(f"/proc/{task}/status", encoding="ascii") as status:
                    for line in status:
                        if line.startswith("VmRSS:"):
                            total += int(line.split()[1]) * 1024
            except OSError:
                pass
        peak[0] = max(peak[0], total)
        stop.wait(0.02)


def _children(pid: int) -> list[int]:
    try:
        with open(f"/proc/{pid}/task/{pid}/children", encoding="ascii") as children:
            return [int(p) for p in children.read().split()]
    except OSError:
        return []


def run_case(name: str, files: dict, argv: list, timeout: float) -> tuple[bool, str]:
    with tempfile.TemporaryDirectory() as directory:
        root = Path(directory)
        for relative, text in files.items():
            (root / relative).parent.mkdir(parents=True, exist_ok=True)
            (root / relative).write_text(text)
        before = sorted(p.relative_to(root) for p in root.rglob("*"))
        start = time.perf_counter()
        process = subprocess.Popen([sys.executable, "-m", "stitchmesh.cli", "-q", *argv],
                                   cwd=root, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                   text=True)
        stop, peak = threading.Event(), [0]
        sampler = threading.Thread(target=peak_rss, args=(process.pid, stop, peak))
        sampler.start()
        try:
            _, err = process.communicate(timeout=timeout)
            status = process.returncode
        except subprocess.TimeoutExpired:
            process.kill()
            _, err = process.communicate()
            status = None
        stop.set()
        sampler.join()
        seconds = time.perf_counter() - start
        after = sorted(p.relative_to(root) for p in root.rglob("*"))
    lines = err.strip().splitlines()
    problems = []
    if status is None:
        problems.append(f"no answer within {timeout:g} s")
    elif status not in (0, 2):
        problems.append(f"exit {status}")
    if status == 2 and (len(lines) != 1 or after != before):
        problems.append("not one line" if len(lines) != 1 else "wrote files")
    if "Traceback" in err:
        problems.append("traceback")
    if status is not None and seconds > LIMIT_SECONDS:
        problems.append(f"took over {LIMIT_SECONDS:g} s")
    if peak[0] > LIMIT_BYTES:
        problems.append(f"peak {peak[0] / 1e9:.1f} GB")
    said = lines[-1] if lines else ""
    row = (f"{name[:52]:52s} exit {status!s:4s} {seconds:6.2f} s {peak[0] / 1e6:7.0f} MB  "
           f"{'OK' if not problems else 'FAIL: ' + ', '.join(problems)}\n    {said[:200]}")
    return not problems, row


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="*", help="names (substrings) of the cases to run")
    parser.add_argument("--timeout", type=float, default=60.0,
                        help="seconds after which a case is killed (over 20 s fails anyway)")
    args = parser.parse_args(argv)
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores", flush=True)
    failed = 0
    for name, (files, command) in CASES.items():
        if args.only and not any(word in name for word in args.only):
            continue
        ok, row = run_case(name, files, command, args.timeout)
        failed += not ok
        print(row, flush=True)
    print(f"{failed} case(s) broke the promise; load average {os.getloadavg()[0]:.2f}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
