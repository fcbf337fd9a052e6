"""Validation of the finite element solution against exact answers.

Cases (``stitchmesh.fem.validation``): Kirsch's plate with a hole (hoop stress
at the hole, 90° from the load, against 3σ, with bilinear quads and with
quad9/quad8 cells at the same or a smaller node count, and the slope of the
L2 displacement error under refinement against 2 for bilinear and 3 for
biquadratic cells), Lamé's thick cylinder under internal pressure (two
stitched quarter rings, plane strain, b = 3a: the hoop stress at the bore and
the order of its error under refinement), Goodier's spherical cavity (the
largest σ_zz on the equator against (27 - 15ν)/(2(7 - 5ν)) σ, with trilinear
and hexahedron20 cells): every boundary stress twice, recovered by SPR (the
default) and averaged over the cells (``, average``); the effectivity index of
the Zienkiewicz-Zhu error estimate on Kirsch, Lamé and Goodier; and patch
tests on stitched, graded, distorted meshes (a linear field reproduced to
round-off by every cell type, curved quadratic cells included; a quadratic
field by quad9/hexahedron27 on straight-sided distorted meshes and by
quad8/hexahedron20 on affine ones). The same checks run in
``tests/test_fem.py`` and ``tests/test_fem_quadratic.py``.

Run: ``python benchmarks/validate.py [--json] [--fine] [--plots DIR]``;
``--json`` prints one JSON list of ``{case, computed, reference,
relative_error}``, otherwise a markdown table. ``--fine`` adds finer meshes
(slower). ``--plots DIR`` also draws the stress fields near the hole and the
cavity (``solve_kirsch.png``, ``solve_goodier.png``), the error of the bore
stress under refinement with both recoveries (``solve_recovery.png``) and the
convergence plot of ``stitchmesh converge examples/plate_hole_tension.toml``
(``converge_plate.png``); needs matplotlib.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # see benchmarks/solve.py

import argparse
import json
import time

import numpy as np

from stitchmesh.fem.validation import goodier_solution, kirsch_solution, run_all
from stitchmesh.optional import require
from stitchmesh.topology import boundary_facets

PLOTS = "the validation figures"


def _triangles(quads: np.ndarray) -> np.ndarray:
    return np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])


def _panel(ax, xy, quads, values, title, xlabel, ylabel, levels):
    PolyCollection = require("matplotlib.collections", PLOTS).PolyCollection
    Triangulation = require("matplotlib.tri", PLOTS).Triangulation

    triangulation = Triangulation(xy[:, 0], xy[:, 1], _triangles(quads))
    filled = ax.tricontourf(triangulation, values, levels=levels, cmap="RdYlBu_r")
    ax.add_collection(PolyCollection(xy[quads], facecolors="none", edgecolors="k",
                                     linewidths=0.2, alpha=0.4))
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=9)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    return filled


def plots(directory) -> list:
    """Draw σ_xx of the Kirsch plate and σ_zz of the Goodier cavity; return the paths."""
    from pathlib import Path

    Figure = require("matplotlib.figure", PLOTS).Figure

    from stitchmesh.plot import save_figure

    directory = Path(directory)
    paths = []
    kirsch = kirsch_solution(16)
    mesh = kirsch.mesh
    figure = Figure(figsize=(9.0, 4.2))
    axes = figure.subplots(1, 2)
    levels = np.linspace(-1.0, 3.05, 28)
    for ax, limit, title in ((axes[0], 5.0, "whole quarter plate"),
                             (axes[1], 2.0, "near the hole")):
        filled = _panel(ax, mesh.points, mesh.cells, kirsch.stress[:, 0],
                        title, "x / a", "y / a", levels)
        ax.set_xlim(0, limit)
        ax.set_ylim(0, limit)
    figure.colorbar(filled, ax=axes, label="σ_xx / σ (3 at the hole, 90° from the load)")
    top = np.intersect1d(mesh.node_sets["hole"], mesh.node_sets["symmetry_x"])[0]
    figure.suptitle(f"Kirsch: plate with a hole, tension σ along x, n = 16 (hoop stress "
                    f"at x = 0, y = a: {kirsch.stress[top, 0]:.3f} σ)", fontsize=10)
    paths.append(save_figure(figure, directory / "solve_kirsch.png", colors=256))

    goodier = goodier_solution(8, 8, 3, renumber=True, solver="banded")
    mesh = goodier.mesh
    facets, _ = boundary_facets(mesh)
    figure = Figure(figsize=(9.0, 4.2))
    axes = figure.subplots(1, 2)
    levels = np.linspace(-0.3, 2.1, 25)
    for ax, plane, (i, j), title in (
            (axes[0], "symmetry_z", (0, 1), "plane z = 0 (the equator is the arc)"),
            (axes[1], "symmetry_x", (1, 2), "plane x = 0 (load along z)")):
        member = np.zeros(mesh.n, dtype=bool)
        member[mesh.node_sets[plane]] = True
        on_plane = facets[member[facets].all(axis=1)]
        filled = _panel(ax, mesh.points[:, [i, j]], on_plane,
                        goodier.stress[:, 2], title, "xyz"[i] + " / a", "xyz"[j] + " / a",
                        levels)
    figure.colorbar(filled, ax=axes, label="σ_zz / σ (2.045 on the equator for ν = 0.3)")
    figure.suptitle("Goodier: spherical cavity, tension σ along z, one eighth modelled",
                    fontsize=10)
    paths.append(save_figure(figure, directory / "solve_goodier.png", colors=256))
    paths.append(save_figure(recovery_figure(), directory / "solve_recovery.png", colors=256))

    from stitchmesh.fem.convergence import convergence_figure, model_study

    model = Path(__file__).resolve().parent.parent / "examples" / "plate_hole_tension.toml"
    study, _ = model_study(model, "max_von_mises", solver="sparse")
    figure = convergence_figure(study, "stitchmesh converge examples/plate_hole_tension.toml "
                                       "--quantity max_von_mises")
    paths.append(save_figure(figure, directory / "converge_plate.png", colors=256))
    return paths


RECOVERY_LEVELS = ((14, 8), (28, 16), (56, 32), (112, 64))
"""The Lamé meshes of :func:`recovery_figure` (radial x circumferential per quarter)."""


def recovery_figure():
    """The error of the bore hoop stress of Lamé's cylinder against the element size,
    SPR and cell averaging, linear and quad9 cells."""
    Figure = require("matplotlib.figure", PLOTS).Figure

    from stitchmesh.fem.validation import lame_bore_error, lame_solution

    figure = Figure(figsize=(5.6, 4.0))
    ax = figure.subplots()
    sizes = 1.0 / np.array([nr for nr, _ in RECOVERY_LEVELS], dtype=float)
    styles = {("spr", 1): ("o-", "C0"), ("average", 1): ("s--", "C0"),
              ("spr", 2): ("o-", "C3"), ("average", 2): ("s--", "C3")}
    for (recovery, order), (marker, color) in styles.items():
        levels = RECOVERY_LEVELS if order == 1 else [(nr // 2, nc // 2)
                                                    for nr, nc in RECOVERY_LEVELS[:3]]
        errors = [abs(lame_bore_error(lame_solution(nr, nc, order=order, recovery=recovery)))
                  for nr, nc in levels]
        kind = "quad" if order == 1 else "quad9 (same nodes)"
        ax.loglog(sizes[:len(errors)], errors, marker, color=color,
                  label=f"{kind}, {recovery}")
    NullLocator = require("matplotlib.ticker", PLOTS).NullLocator

    ax.set_xticks(sizes, [f"{nr}x{2 * nc}" for nr, nc in RECOVERY_LEVELS])
    ax.xaxis.set_minor_locator(NullLocator())
    ax.set_xlabel("linear quads, radial x circumferential (quad9: the same nodes)")
    ax.set_ylabel("relative error of the hoop stress at the bore")
    ax.invert_xaxis()
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    ax.set_title("Lamé's cylinder (b = 3a), plane strain, two stitched quarter rings",
                 fontsize=9)
    return figure


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print a JSON list")
    parser.add_argument("--fine", action="store_true", help="also the finer meshes")
    parser.add_argument("--plots", metavar="DIR", help="draw the stress fields into DIR")
    args = parser.parse_args(argv)
    if args.plots:
        for path in plots(args.plots):
            print(f"wrote {path}")
    start = time.perf_counter()
    checks = run_all(fine=args.fine)
    if args.json:
        print(json.dumps([c.to_dict() for c in checks], indent=2))
        return 0
    print("| case | computed | reference | relative error |")
    print("|---|---:|---:|---:|")
    for c in checks:
        print(f"| {c.case} | {c.computed:.6g} | {c.reference:.6g} | {c.relative_error:.2e} |")
    print(f"\n({time.perf_counter() - start:.1f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
