"""Draw the gallery of stitchmesh pictures (those of ``docs/images/``).

Run from the repository (matplotlib needed: ``pip install stitchmesh[plot]``)::

    python docs/gallery.py                     # writes build/gallery/*.png
    python docs/gallery.py --out docs/images   # redraws the committed pictures
    python docs/gallery.py --only revolution.png sparsity.png

Each picture is built from the elementary subareas of the paper, stitched in
order with :func:`stitchmesh.compose`:

* ``cavity_plate.png``: a plate with an elliptic cavity from four rectangles with
  an elliptic notch in a corner (the top right part of the paper's Fig. 3(b)),
  subareas coloured, node numbers in the stitched numbering;
* ``ellipse_annulus.png``: a quarter ellipse with a quarter of an elliptic ring
  around it (Figs. 2(c), 2(d));
* ``solid_composition.png``: the first four rows of the paper's Table 1, a box
  with a spherical notch, a box, and their mirror images, drawn by their visible
  boundary faces with their edges and nodes (as Fig. 4(b)), seen into the notch;
* ``renumbering.png``: the node numbers of the ellipse and ring before and after
  :func:`stitchmesh.renumber.renumber`, with the bandwidth of each;
* ``sparsity.png``: the sparsity pattern of the 3D composition before and after
  renumbering;
* ``node_sets.png``: the named node sets of a rectangle with a middle notch;
* ``composite_plate.png``: ``rectangle_with_hole``, one call, and its four parts
  (corner-notched rectangles) coloured; ``pattern_hub.png``: a polar ``pattern`` of four
  arms about a hub, each copy a subarea of its own;
* ``curved_blocks.png``: three quadrilaterals with curved sides (arcs, a spline, a
  polyline; ``edges=``), stitched; ``curved_beam.png``: ``examples/curved_beam.toml``,
  a hook-shaped bar whose bend and nose are ``hexahedron`` blocks with arcs;
* ``quadratic_notch.png``: a rectangle with an elliptic notch made of 8-node
  serendipity quads (``order=2, serendipity=True``), every node numbered, the
  mid nodes (small dots) on the true ellipse, drawn dashed;
* ``matched_divisions.png``: ``examples/plate_sized.toml``, a plate with a hole given by
  element sizes only; every division chosen by the builder so that all shared sides
  conform (the right plate asks for coarser elements, its shared side takes the block's
  nodes);
* ``revolution.png``: a flanged pipe, the full turn (:func:`stitchmesh.revolve`)
  of a section composed of the wall and the flange, beside that section and its
  axis.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from stitchmesh import (
    Mesh,
    box,
    box_with_spherical_notch,
    compose,
    notched_rectangle,
    quadrilateral,
    quarter_annulus,
    quarter_ellipse,
    rectangle_with_hole,
    revolve,
)
from stitchmesh.plot import (
    plot_mesh,
    plot_node_sets,
    plot_renumbering,
    plot_sparsity,
    require_matplotlib,
    save_figure,
)
from stitchmesh.renumber import renumber

IMAGES = Path(__file__).parent / "images"
"""The committed pictures, which ``--out docs/images`` redraws."""

OUT = Path(__file__).parents[1] / "build" / "gallery"
"""Where the pictures go by default (not tracked)."""


def subarea(mesh: Mesh, name: str) -> Mesh:
    """`mesh` named `name`, with one cell set of that name holding all its cells.

    (A transformed copy keeps its original's cell set, so a mirrored part would
    otherwise be coloured like the part it was mirrored from.)
    """
    return Mesh(mesh.points, mesh.cells, mesh.cell_type, dict(mesh.node_sets),
                {name: np.arange(mesh.m)}, name)


def cavity_plate() -> Mesh:
    """A 6 x 4 plate with a 2.4 x 1.6 elliptic cavity, from four corner-notched rectangles."""
    width, height, radii, divisions = 3.0, 2.0, (1.2, 0.8), (3, 2, 3)
    lower_left = notched_rectangle((width, height), radii, divisions, name="lower left",
                                   notch_x=width)
    lower_right = notched_rectangle((width, height), radii, divisions, origin=(width, 0.0),
                                    name="lower right", notch_x=0.0)
    upper_left = lower_left.mirrored("y", point=(0.0, height))
    upper_right = lower_left.rotated(180.0, center=(width, height))
    mesh, _ = compose([lower_left, lower_right, subarea(upper_left, "upper left"),
                       subarea(upper_right, "upper right")], name="plate with a cavity")
    return mesh


def ellipse_and_ring() -> Mesh:
    """A quarter ellipse (semi-axes 2, 1.5) inside a quarter elliptic ring."""
    ellipse = quarter_ellipse((2.0, 1.5), (3, 3, 2), name="quarter ellipse", origin=(0.0, 0.0))
    ring = quarter_annulus((2.0, 1.5), (3.5, 2.8), (6, 3), name="quarter elliptic ring",
                           origin=(0.0, 0.0))
    mesh, _ = compose([ellipse, ring], name="ellipse and ring")
    return mesh


def table1_rows_1_to_4() -> Mesh:
    """The first four subareas of the paper's Table 1 (244 + 125 + 208 + 100 = 677 nodes)."""
    notched = box_with_spherical_notch((1.0, 1.0, 1.0), 0.5, (4, 3), name="notched box")
    plain = box((1.25, 1.0, 1.0), (5, 4, 4), origin=(1.0, 0.0, 0.0), name="box")
    mesh, _ = compose([notched, plain,
                       subarea(notched.mirrored("y"), "notched box, mirrored"),
                       subarea(plain.mirrored("y"), "box, mirrored")],
                      name="Table 1, rows 1-4")
    return mesh


NOTCH = {"size": (3.6, 2.0), "notch_radii": (1.1, 1.0), "divisions": (2, 1, 2)}


def quadratic_notch():
    """A quad8 rectangle with an elliptic notch, numbered, with the true ellipse dashed."""
    mesh = notched_rectangle(order=2, serendipity=True, name="quadratic notch", **NOTCH)
    ax = plot_mesh(mesh, numbers=True,
                   title=f"order=2, serendipity: n = {mesh.n} nodes, m = {mesh.m} quad8 cells, "
                         "mid nodes on the notch")
    a, b = NOTCH["notch_radii"]
    width, height = NOTCH["size"]
    angle = np.linspace(np.pi, 2.0 * np.pi, 400)
    ellipse, = ax.plot(0.5 * width + a * np.cos(angle),
                       height + b * np.sin(angle), "--", color="tab:red",
                       linewidth=0.9, zorder=1.5)
    corners, mids = (next(line for line in ax.lines if line.get_label() == label)
                     for label in ("nodes", "mid nodes"))
    ax.legend([corners, mids, ellipse], ["corner nodes", "mid nodes", "the ellipse"],
              loc="upper center", bbox_to_anchor=(0.5, -0.06), frameon=False,
              fontsize="small", ncols=3)
    return ax


def composite_plate() -> Mesh:
    """``rectangle_with_hole``: a 4 x 3 plate with an elliptic hole, its four parts coloured."""
    return rectangle_with_hole((4.0, 3.0), (1.1, 0.7), (8, 6, 4), grading=1.2,
                               name="rectangle_with_hole")


HUB_MODEL = """\
[[subarea]]
shape = "quadrilateral"
name = "hub"
vertices = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]
divisions = [4, 4]

[[subarea]]
shape = "rectangle_with_hole"
name = "arm"
origin = [1.0, -1.0]
size = [2.0, 2.0]
hole_radii = 0.5
divisions = [4, 4, 2]
pattern = { kind = "polar", count = 4, angle = 90.0 }
"""


def pattern_hub() -> Mesh:
    """A hub and a polar pattern of four arms, each a ``rectangle_with_hole``."""
    from stitchmesh.model import build_model, parse_model

    return build_model(parse_model(HUB_MODEL, default_name="polar pattern"),
                       renumber=False).composed


def revolution():
    """A flanged pipe: a section of two quadrilaterals turned a full turn about its y axis."""
    require_matplotlib()
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    wall = quadrilateral([[1.0, 0.0], [1.25, 0.0], [1.25, 2.0], [1.0, 2.0]], (2, 10),
                         name="wall")
    flange = quadrilateral([[1.25, 0.0], [2.0, 0.0], [2.0, 0.4], [1.25, 0.4]], (3, 2),
                           name="flange")
    section, _ = compose([wall, flange], name="section")
    layers = 24
    solid = revolve(section, 360.0, layers, name="flanged pipe")
    figure = Figure(figsize=(11.0, 5.2), layout="constrained")
    FigureCanvasAgg(figure)
    left = figure.add_subplot(1, 2, 1)
    plot_mesh(section, ax=left, numbers=False, legend=False,
              title=f"the section: n2d = {section.n}, m2d = {section.m}")
    left.axvline(0.0, color="tab:red", linestyle="-.", linewidth=1.0)
    left.annotate("axis", (0.04, 1.0), color="tab:red", rotation=90.0, va="center")
    left.set_xlim(-0.3, 2.2)
    right = figure.add_subplot(1, 2, 2, projection="3d")
    plot_mesh(solid.rotated(90.0, axis="x"), ax=right, elev=28.0, azim=-60.0,
              title=f"revolve(section, 360, {layers}), axis upright: n = {solid.n} = "
                    f"{layers} n2d, m = {solid.m}")
    return figure


def matched_divisions() -> Mesh:
    """``examples/plate_sized.toml``: no subarea gives its divisions, the builder chose them."""
    from stitchmesh.model import build_model, load_model

    model = load_model(Path(__file__).parents[1] / "examples" / "plate_sized.toml")
    return build_model(model, renumber=False).composed


C45 = np.cos(np.pi / 4)


def curved_blocks() -> Mesh:
    """A ring of two arcs, with a block of a spline side below it and one of a polyline
    side beside it: quadrilaterals with curved sides (``edges=``), stitched."""
    ring = quadrilateral([[1, 0], [2, 0], [0, 2], [0, 1]], (3, 8), name="ring: two arcs",
                         edges={"1-2": {"arc": [2 * C45, 2 * C45]}, "0-3": {"arc": [C45, C45]}})
    below = quadrilateral([[1, -1.5], [2, -1.5], [2, 0], [1, 0]], (3, 6), grading=(1.0, 0.8),
                          name="spline and arc, graded",
                          edges={"3-0": {"spline": [[0.8, -0.5], [0.7, -1.0]]},
                                 "0-1": {"arc": [1.5, -1.7]}})
    beside = quadrilateral([[-1.5, 1], [0, 1], [0, 2], [-1.5, 2]], (6, 3),
                           name="polyline and arc",
                           edges={"3-2": {"polyline": [[-1.0, 2.3], [-0.5, 2.0]]},
                                  "0-3": {"arc": [-1.7, 1.5]}})
    mesh, _ = compose([ring, below, beside], name="curved blocks")
    return mesh


def curved_beam() -> Mesh:
    """examples/curved_beam.toml: arms, a bend and a nose of hexahedra with arcs."""
    from stitchmesh.model import build_model, load_model

    example = Path(__file__).parents[1] / "examples" / "curved_beam.toml"
    return build_model(load_model(example), renumber=False).composed


def pictures() -> dict:
    """{file name: a function drawing the picture (a Figure or an Axes)}."""
    plate, ring, solid = cavity_plate, ellipse_and_ring, table1_rows_1_to_4
    return {
        "cavity_plate.png": lambda: plot_mesh(plate(), numbers=True),
        "ellipse_annulus.png": lambda: plot_mesh(ring(), numbers=True),
        "solid_composition.png": lambda: plot_mesh(solid(), azim=-125.0),
        "renumbering.png": lambda: plot_renumbering(ring(), renumber(ring()).mesh,
                                                    labels=("stitched", "renumbered")),
        "sparsity.png": lambda: plot_sparsity(solid(), renumber(solid()).mesh,
                                              labels=("stitched", "renumbered")),
        "node_sets.png": lambda: plot_node_sets(notched_rectangle((3.0, 2.0), (1.0, 0.8),
                                                                  (6, 4, 4))),
        "quadratic_notch.png": quadratic_notch,
        "composite_plate.png": lambda: plot_mesh(composite_plate(), numbers=False),
        "pattern_hub.png": lambda: plot_mesh(pattern_hub(), numbers=False),
        "revolution.png": revolution,
        "matched_divisions.png": lambda: plot_mesh(matched_divisions(), numbers=False),
        "curved_blocks.png": lambda: plot_mesh(curved_blocks(), numbers=False, title=""),
        "curved_beam.png": lambda: plot_mesh(curved_beam(), title="", elev=60.0, azim=-75.0),
    }


def main(argv=None) -> int:
    drawings = pictures()
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=OUT,
                        help=f"directory of the pictures (default {OUT}; docs/images to "
                             "update the committed ones)")
    parser.add_argument("--only", nargs="+", choices=list(drawings), metavar="NAME",
                        help="draw only these pictures")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    for name in args.only or drawings:
        path = save_figure(drawings[name](), args.out / name, colors=256)
        print(f"{path}: {path.stat().st_size / 1024:.0f} KB")  # noqa: T201
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
