"""Generated compositions of the kind stitchmesh is for, for the renumbering tests and benchmark.

Each function stitches elementary subareas with :func:`stitchmesh.compose` and returns
the composed mesh in the numbering of Theorem 2 (before any renumbering):

* :func:`perforated_plate`: a grid of square cells, each one plain (a quadrilateral), a hole
  (four corner-notched rectangles around a quarter-elliptic notch each, the C-grid blocks
  of the paper's example 1) or missing; flat or extruded, linear or quadratic;
* :func:`cavity_solid`: boxes with a spherical notch mirrored into a cavity, followed by a
  row of plain boxes (the paper's example 2 kind);
* :func:`frame`: a 2D or 3D frame of bars on a grid, with a diagonal in some panels.

:func:`random_composition` draws one of them from a seed, :func:`fresh_compositions` a
set of them; :data:`HELD_OUT_SEEDS` are the seeds of the sets the renumbering is judged on
and was never tuned on.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

import stitchmesh as sm

HELD_OUT_SEEDS = (11, 303, 1729, 5150, 8128, 65537, 90210, 314159)
"""Seeds of :func:`fresh_compositions` (20 each) on which the renumbering is judged: fixed
before its search was changed for them, and never tuned on (the search is tuned on
:func:`tuning_set` and on :data:`TUNING_SEEDS`)."""

TUNING_SEEDS = (2026, 4242, 777, 123456, 2718, 55555)
"""Seeds of :func:`fresh_compositions` that the search may be tuned on."""


def _compose(parts, name):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # disconnected or hinged cells of a random body
        return sm.compose(parts, name=name)[0]


def _hole_pieces(cx, cy, a, radii, n, nr, grading, order, serendipity):
    """Four corner-notched rectangles (a x a each) around an elliptic hole centred at (cx, cy)."""
    piece = sm.notched_rectangle((a, a), radii, (n, n, nr), grading=grading, order=order,
                                 serendipity=serendipity, notch_x=0.0)
    return [piece.translated((cx, cy - a)),
            piece.mirrored("x", (a / 2, 0.0)).translated((cx - a, cy - a)),
            piece.mirrored("y", (0.0, a)).translated((cx, cy - a)),
            piece.rotated(180.0, center=(a / 2, a)).translated((cx - a, cy - a))]


def perforated_plate(kinds, n=3, nr=3, radius=0.5, grading=1.2, order=1, serendipity=False,
                     layers=0, name="perforated plate"):
    """A plate of square cells of side 2: ``kinds[r][c]`` is "hole", "plain" or "missing".

    Parameters
    ----------
    kinds : sequence of sequence of str
        One row of cell kinds per row of the plate, from the bottom.
    n, nr : int
        Elements along each half side of a cell and radially around a hole.
    radius : float or (2,) floats
        Semi-axes of the holes, below 1.
    layers : int
        0 for a flat plate (quads), else the number of element layers of an extrusion
        0.5 thick (hexahedra).
    """
    a = 1.0
    radii = np.broadcast_to(np.asarray(radius, dtype=float), (2,))
    parts = []
    for r, row in enumerate(kinds):
        for c, kind in enumerate(row):
            x0, y0 = 2 * a * c, 2 * a * r
            if kind == "hole":
                parts += _hole_pieces(x0 + a, y0 + a, a, radii, n, nr, grading, order,
                                      serendipity)
            elif kind == "plain":
                parts.append(sm.quadrilateral(
                    [(x0, y0), (x0 + 2 * a, y0), (x0 + 2 * a, y0 + 2 * a), (x0, y0 + 2 * a)],
                    (2 * n, 2 * n), order=order, serendipity=serendipity))
    if not parts:
        raise ValueError("kinds: expected at least one cell that is not missing")
    if layers:
        parts = [sm.extrude(p, 0.5, layers) for p in parts]
    return _compose(parts, name)


def cavity_solid(n=3, nr=2, boxes=1, order=1, serendipity=False, mirror_z=False,
                 name="cavity solid"):
    """A unit box with a spherical notch, mirrored into a cavity, then `boxes` plain boxes."""
    notched = sm.box_with_spherical_notch((1.0, 1.0, 1.0), 0.5, (n, nr), order=order,
                                          serendipity=serendipity)
    pieces = [notched, notched.mirrored("y")]
    if mirror_z:
        pieces += [p.mirrored("z") for p in pieces]
    parts = list(pieces)
    for k in range(boxes):
        for p in pieces:
            lo = p.points.min(axis=0)
            size = p.points.max(axis=0) - lo
            parts.append(sm.box((1.0, size[1], size[2]), (n, n, n), origin=(1.0 + k, lo[1], lo[2]),
                                order=order, serendipity=serendipity))
    return _compose(parts, name)


def frame(nx=4, ny=3, nz=0, divisions=2, diagonals=(), order=1, name="frame"):
    """Bars along the edges of an nx x ny (x nz) grid of unit panels, plus diagonals.

    `diagonals` lists the panels (i, j) of the plane z = 0 that get a diagonal bar.
    """
    dim = 3 if nz else 2
    bars = []
    corners = np.stack(np.meshgrid(*[np.arange(k + 1) for k in (nx, ny, nz)[:dim]],
                                   indexing="ij"), axis=-1).reshape(-1, dim).astype(float)
    for p in corners:
        for axis in range(dim):
            q = p.copy()
            q[axis] += 1
            if q[axis] <= (nx, ny, nz)[axis]:
                bars.append(sm.line(p, q, divisions, order=order))
    for i, j in diagonals:
        start = np.zeros(dim)
        start[:2] = (i, j)
        end = start.copy()
        end[:2] += 1
        bars.append(sm.line(start, end, divisions + 1, order=order))
    return _compose(bars, name)


def random_composition(seed: int):
    """One composition drawn from `seed`: a perforated plate (2D or extruded), a cavity
    solid or a frame, linear or quadratic, with some cells missing."""
    rng = np.random.default_rng(seed)
    kind = rng.choice(["plate", "plate", "solid plate", "cavity", "frame"])
    order = int(rng.choice([1, 1, 2]))
    serendipity = order == 2 and bool(rng.integers(2))
    if kind in ("plate", "solid plate"):
        rows, cols = int(rng.integers(1, 4)), int(rng.integers(1, 6))
        kinds = rng.choice(["hole", "hole", "plain", "missing"], size=(rows, cols))
        if (kinds == "missing").all():
            kinds[0, 0] = "hole"
        radius = rng.uniform(0.3, 0.7, size=2)
        layers = int(rng.integers(1, 3)) if kind == "solid plate" else 0
        n = int(rng.integers(2, 5 if layers else 6))
        return perforated_plate(kinds.tolist(), n=n, nr=int(rng.integers(2, 5)),
                                radius=radius, grading=float(rng.uniform(1.0, 1.4)),
                                order=order, serendipity=serendipity, layers=layers,
                                name=f"random {kind} {seed}")
    if kind == "cavity":
        return cavity_solid(n=int(rng.integers(2, 4)), nr=int(rng.integers(1, 3)),
                            boxes=int(rng.integers(0, 3)), order=order, serendipity=serendipity,
                            mirror_z=bool(rng.integers(2)), name=f"random cavity {seed}")
    nx, ny = int(rng.integers(1, 6)), int(rng.integers(1, 5))
    nz = int(rng.choice([0, 0, 1, 2]))
    panels = [(i, j) for i in range(nx) for j in range(ny) if rng.random() < 0.4]
    return frame(nx, ny, nz, int(rng.integers(1, 4)), panels, order=order,
                 name=f"random frame {seed}")


def benchmark_set():
    """The compositions of ``benchmarks/renumber.py``: (label, mesh) pairs."""
    H, P, M = "hole", "plain", "missing"
    return [
        ("plate, 1 x 5 holes (quad)", perforated_plate([[H] * 5], n=4, nr=3)),
        ("plate, 3 x 3, holes and gaps (quad)",
         perforated_plate([[H, P, H], [H, M, H], [P, H, P]], n=3, nr=3, radius=(0.6, 0.4))),
        ("plate, 2 x 4 holes (quad8)",
         perforated_plate([[H, H, P, H], [H, P, H, H]], n=3, nr=2, order=2, serendipity=True)),
        ("L bracket of holes (quad9)",
         perforated_plate([[H, H, H], [H, M, M], [H, M, M]], n=3, nr=3, order=2)),
        ("plate, 2 x 3 holes, extruded (hexahedron)",
         perforated_plate([[H, P, H], [P, H, P]], n=3, nr=2, layers=2)),
        ("plate, 1 x 4 holes, extruded (hexahedron20)",
         perforated_plate([[H, H, M, H]], n=3, nr=2, order=2, serendipity=True, layers=2)),
        ("cavity and 2 boxes (hexahedron)", cavity_solid(n=4, nr=2, boxes=2)),
        ("cavity, 4 pieces, and a box (hexahedron20)",
         cavity_solid(n=3, nr=2, boxes=1, order=2, serendipity=True, mirror_z=True)),
        ("cavity, 4 pieces (hexahedron27)", cavity_solid(n=3, nr=2, boxes=0, order=2,
                                                         mirror_z=True)),
        ("2D truss 10 x 4, diagonals (line)",
         frame(10, 4, 0, 3, [(i, j) for i in range(10) for j in range(4) if (i + j) % 2])),
        ("space frame 4 x 3 x 2 (line3)", frame(4, 3, 2, 2, [(0, 0), (3, 2)], order=2)),
    ]


def tuning_set():
    """The set the renumbering was tuned on: the example models of ``examples/`` as stitched
    (before renumbering), then :func:`benchmark_set`; (label, mesh) pairs."""
    from stitchmesh.model import build_model, load_model

    cases = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for path in sorted((Path(__file__).parents[1] / "examples").glob("*.toml")):
            cases.append((f"examples/{path.name}", build_model(load_model(path)).composed))
    return cases + benchmark_set()


def fresh_compositions(seed: int, count: int) -> list[tuple[str, object]]:
    """`count` compositions drawn from `seed`: (label, mesh) pairs, the same for the same seed.

    Perforated plates of up to 4 x 6 cells (holes, plain cells and gaps; flat or
    extruded; linear or quadratic), cavity solids and frames, of sizes and mixes other
    than :func:`benchmark_set`'s.
    """
    rng = np.random.default_rng(seed)
    cases = []
    for k in range(count):
        kind = rng.choice(["plate", "plate", "plate", "solid plate", "cavity", "frame"])
        order = int(rng.choice([1, 1, 2]))
        serendipity = order == 2 and bool(rng.integers(2))
        cells = {1: "quad", 2: "quad8" if serendipity else "quad9"}[order]
        if kind in ("plate", "solid plate"):
            rows, cols = int(rng.integers(1, 5)), int(rng.integers(2, 7))
            kinds = rng.choice(["hole", "hole", "hole", "plain", "missing"], size=(rows, cols))
            kinds[0, 0] = "hole"
            layers = int(rng.integers(1, 3)) if kind == "solid plate" else 0
            if layers:
                cells = {1: "hexahedron", 2: "hexahedron20" if serendipity
                         else "hexahedron27"}[order]
            mesh = perforated_plate(kinds.tolist(), n=int(rng.integers(2, 4 if layers else 6)),
                                    nr=int(rng.integers(2, 4)),
                                    radius=rng.uniform(0.25, 0.75, size=2),
                                    grading=float(rng.uniform(1.0, 1.5)), order=order,
                                    serendipity=serendipity, layers=layers)
            label = f"{k}: plate {rows} x {cols}{', extruded' if layers else ''} ({cells})"
        elif kind == "cavity":
            cells = {1: "hexahedron", 2: "hexahedron20" if serendipity else "hexahedron27"}[order]
            boxes = int(rng.integers(0, 4))
            mesh = cavity_solid(n=int(rng.integers(2, 4)), nr=int(rng.integers(1, 3)),
                                boxes=boxes, order=order, serendipity=serendipity,
                                mirror_z=bool(rng.integers(2)))
            label = f"{k}: cavity and {boxes} boxes ({cells})"
        else:
            nx, ny, nz = int(rng.integers(2, 8)), int(rng.integers(2, 6)), int(
                rng.choice([0, 0, 1, 2]))
            panels = [(i, j) for i in range(nx) for j in range(ny) if rng.random() < 0.5]
            mesh = frame(nx, ny, nz, int(rng.integers(1, 4)), panels, order=order)
            label = f"{k}: frame {nx} x {ny} x {nz} ({'line3' if order == 2 else 'line'})"
        cases.append((label, mesh))
    return cases
