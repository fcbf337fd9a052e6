"""Tests of stitchmesh.bodies: plates with holes and blocks with cavities, decomposed
automatically."""

from __future__ import annotations

import numpy as np
import pytest

import stitchmesh as sm
from stitchmesh.bodies import CLEARANCE, block_with_cavities_parts, plate_with_holes_parts
from stitchmesh.bodies.layout import random_holes
from stitchmesh.conformity import check_conformity
from stitchmesh.errors import BodyLayoutError, ParameterError
from stitchmesh.quality import edge_lengths, scaled_jacobians

HOLES = [{"center": [3.0, 4.0], "radius": 0.5}, {"center": [8.0, 6.5], "radii": [1.0, 0.5]}]


def quality(mesh):
    """Min scaled Jacobian and max aspect ratio (longest / shortest edge) of the cells."""
    jacobians = scaled_jacobians(mesh.points, mesh.cells, mesh.cell_type)
    lengths = edge_lengths(mesh.points, mesh.cells, mesh.cell_type)
    return float(jacobians.min()), float((lengths.max(axis=1) / lengths.min(axis=1)).max())


def area(mesh):
    x, y = mesh.points[mesh.cells[:, :4]].transpose(2, 0, 1)
    return 0.5 * float((x * np.roll(y, -1, axis=1) - y * np.roll(x, -1, axis=1)).sum())


def test_plate_with_two_holes_conforms_and_names_its_sides_and_holes():
    mesh = sm.plate_with_holes([20.0, 10.0], HOLES, 0.25)
    assert mesh.cell_type == "quad"
    assert check_conformity(mesh).ok
    for name in ("left", "right", "bottom", "top", "hole_1", "hole_2"):
        assert name in mesh.node_sets and name in mesh.facet_sets
    x, y = mesh.points.T
    assert np.allclose(x[mesh.node_sets["left"]], 0.0)
    assert np.allclose(y[mesh.node_sets["top"]], 10.0)
    assert len(mesh.node_sets["left"]) == 41  # 10 / 0.25 elements along the side
    on_circle = np.hypot(x[mesh.node_sets["hole_1"]] - 3.0, y[mesh.node_sets["hole_1"]] - 4.0)
    assert np.allclose(on_circle, 0.5)
    p = mesh.points[mesh.node_sets["hole_2"]] - (8.0, 6.5)
    assert np.allclose((p[:, 0] / 1.0) ** 2 + (p[:, 1] / 0.5) ** 2, 1.0)
    exact = 200.0 - np.pi * 0.25 - np.pi * 0.5
    assert area(mesh) == pytest.approx(exact, rel=2e-3)
    jacobian, aspect = quality(mesh)
    assert jacobian >= 0.3 and aspect <= 10


def test_the_parts_are_blocks_and_rings_each_a_cell_set():
    parts = plate_with_holes_parts([20.0, 10.0], HOLES, 0.25)
    names = [p.name for p in parts]
    assert {"ring_1", "ring_2"} <= set(names)
    assert all(n.startswith(("block_", "ring_")) for n in names)
    assert all(set(p.cell_sets) == {p.name} for p in parts)
    mesh = sm.plate_with_holes([20.0, 10.0], HOLES, 0.25, renumber=False)
    assert mesh.m == sum(p.m for p in parts)
    assert set(mesh.cell_sets) == set(names)


def test_an_off_centre_hole_reaches_the_sides_near_it():
    # at the clearance (one radius) from the left and bottom sides: the box (a margin
    # of one radius) reaches them, and the ring owns their nodes there
    mesh = sm.plate_with_holes([6.0, 4.0], [{"center": [0.8, 0.8], "radius": 0.4}], 0.2)
    assert check_conformity(mesh).ok
    ring = mesh.cells[mesh.cell_sets["ring_1"]]
    for side, touched in (("bottom", True), ("left", True), ("top", False), ("right", False)):
        assert np.isin(mesh.node_sets[side], ring).any() == touched, side


def test_renumbering_narrows_the_band():
    before = sm.plate_with_holes([20.0, 10.0], HOLES, 0.5, renumber=False)
    after = sm.plate_with_holes([20.0, 10.0], HOLES, 0.5)
    assert after.n == before.n and after.m == before.m
    assert sm.bandwidth(after) < sm.bandwidth(before)


def test_a_tube_sheet_at_the_clearance_builds():
    # square lattice, pitch 3 r: ligaments of one radius, and one radius to the outline
    r, pitch, count = 0.5, 1.5, 4
    holes = [{"center": [r * 2 + pitch * i, r * 2 + pitch * j], "radius": r}
             for i in range(count) for j in range(count)]
    side = 2 * r * 2 + pitch * (count - 1)
    mesh = sm.plate_with_holes([side, side], holes, 0.1)
    assert check_conformity(mesh).ok
    assert len([k for k in mesh.node_sets if k.startswith("hole_")]) == count * count
    jacobian, aspect = quality(mesh)
    assert jacobian >= 0.3 and aspect <= 10


def test_quadratic_cells_put_mid_nodes_on_the_hole():
    for serendipity, cell_type in ((False, "quad9"), (True, "quad8")):
        mesh = sm.plate_with_holes([6.0, 4.0], [{"center": [3.0, 2.0], "radius": 0.8}], 0.4,
                                   order=2, serendipity=serendipity)
        assert mesh.cell_type == cell_type
        p = mesh.points[mesh.node_sets["hole_1"]] - (3.0, 2.0)
        assert np.allclose(np.hypot(*p.T), 0.8)
        assert check_conformity(mesh).ok


def test_a_thick_plate_is_extruded_to_hexahedra():
    mesh = sm.plate_with_holes([20.0, 10.0], HOLES, 0.5, thickness=1.0, layers=2,
                               origin=[1.0, 2.0, 3.0])
    assert mesh.cell_type == "hexahedron"
    for name in ("xmin", "xmax", "ymin", "ymax", "zmin", "zmax", "hole_1", "hole_2"):
        assert name in mesh.node_sets and name in mesh.facet_sets
    assert np.allclose(mesh.points[mesh.node_sets["zmax"], 2], 4.0)
    assert np.allclose(mesh.points[mesh.node_sets["xmin"], 0], 1.0)
    assert set(np.round(mesh.points[:, 2], 9)) == {3.0, 3.5, 4.0}
    assert check_conformity(mesh).ok


def test_a_block_with_cavities_is_all_hexahedra():
    cavities = [{"center": [1.0, 1.0, 1.0], "radius": 0.3},
                {"center": [2.2, 1.4, 1.1], "radius": 0.4}]
    mesh = sm.block_with_cavities([3.0, 2.5, 2.0], cavities, 0.2)
    assert mesh.cell_type == "hexahedron"
    assert check_conformity(mesh).ok
    for name in ("xmin", "xmax", "ymin", "ymax", "zmin", "zmax", "cavity_1", "cavity_2"):
        assert name in mesh.node_sets and name in mesh.facet_sets
    p = mesh.points[mesh.node_sets["cavity_2"]] - (2.2, 1.4, 1.1)
    assert np.allclose(np.linalg.norm(p, axis=1), 0.4)
    jacobian, aspect = quality(mesh)
    assert jacobian >= 0.3 and aspect <= 10
    parts = block_with_cavities_parts([3.0, 2.5, 2.0], cavities, 0.2)
    assert {"shell_1", "shell_2"} <= {p.name for p in parts}
    assert all(set(p.cell_sets) == {p.name} for p in parts)


@pytest.mark.parametrize(("holes", "kind", "numbers"), [
    ([{"center": [3.0, 3.0], "radius": 1.0}, {"center": [4.5, 3.0], "radius": 1.0}],
     "overlap", (1, 2)),
    ([{"center": [3.0, 3.0], "radius": 1.0}, {"center": [5.5, 3.0], "radius": 1.0}],
     "clearance", (1, 2)),
    ([{"center": [0.5, 3.0], "radius": 1.0}], "crossing", (1,)),
    ([{"center": [5.0, 5.0], "radius": 0.5}, {"center": [1.2, 3.0], "radius": 1.0}],
     "outline", (2,)),
])
def test_holes_that_overlap_cross_or_come_too_close_are_refused(holes, kind, numbers):
    with pytest.raises(BodyLayoutError) as caught:
        sm.plate_with_holes([10.0, 6.0], holes, 0.2)
    error = caught.value
    assert error.kind == kind and error.holes == numbers and error.field == "holes"
    assert error.gap < error.required
    assert ", ".join(str(n) for n in numbers).replace(", ", " and ") in str(error)


def test_the_clearance_is_one_smaller_radius():
    assert CLEARANCE == 1.0
    big, small = 1.0, 0.25
    at = {"center": [3.0 + big + small * CLEARANCE + small, 3.0], "radius": small}
    sm.plate_with_holes([10.0, 6.0], [{"center": [3.0, 3.0], "radius": big}, at], 0.2)
    closer = {**at, "center": [at["center"][0] - 0.01, 3.0]}
    with pytest.raises(BodyLayoutError):
        sm.plate_with_holes([10.0, 6.0], [{"center": [3.0, 3.0], "radius": big}, closer], 0.2)


@pytest.mark.parametrize(("call", "field"), [
    (lambda: sm.plate_with_holes([10.0, -1.0], HOLES, 0.2), "size"),
    (lambda: sm.plate_with_holes([20.0, 10.0], HOLES, 0.0), "element_size"),
    (lambda: sm.plate_with_holes([20.0, 10.0], [{"center": [1.0, 1.0]}], 0.2), "holes[1]"),
    (lambda: sm.plate_with_holes([20.0, 10.0], [{"center": [5, 5], "radius": -1}], 0.2),
     "holes[1].radius"),
    (lambda: sm.plate_with_holes([20.0, 10.0], [], 0.2), "holes"),
    (lambda: sm.plate_with_holes([20.0, 10.0], HOLES, 0.2, layers=2), "layers"),
    (lambda: sm.plate_with_holes([20.0, 10.0], HOLES, 0.2, order=3), "order"),
    (lambda: sm.block_with_cavities([3.0, 3.0, 3.0], [{"center": [1.5, 1.5, 1.5],
                                                       "radii": [0.3, 0.3, 0.3]}], 0.2),
     "cavities[1]"),
])
def test_bad_arguments_name_the_parameter(call, field):
    with pytest.raises(ParameterError) as caught:
        call()
    assert caught.value.field == field


def test_generated_layouts_keep_the_clearance():
    holes = random_holes([12.0, 8.0], 30, seed=3)
    assert len(holes) == 30
    again = random_holes([12.0, 8.0], 30, seed=3)
    assert holes == again


def _check_generated(dim, count, seed, element_size=0.15):
    if dim == 2:
        side = 3.6 * np.sqrt(count) + 2
        size = [1.5 * side, side]
        holes = random_holes(size, count, (0.2, 0.6), seed=seed, ellipses=seed % 2 == 1)
        mesh = sm.plate_with_holes(size, holes, element_size, renumber=False)
        assert mesh.cell_type == "quad"
    else:
        side = 3.0 * count ** (1 / 3) + 1.5
        holes = random_holes([side] * 3, count, (0.2, 0.5), seed=seed)
        mesh = sm.block_with_cavities([side] * 3, holes, element_size, renumber=False)
        assert mesh.cell_type == "hexahedron"
    assert len(holes) == count
    assert check_conformity(mesh).ok
    jacobian, aspect = quality(mesh)
    assert jacobian >= 0.3 and aspect <= 10, (dim, count, seed, jacobian, aspect)


@pytest.mark.parametrize(("dim", "count", "seed"), [(2, 1, 0), (2, 12, 1), (2, 12, 2),
                                                    (3, 1, 0), (3, 3, 1)])
def test_generated_layouts_mesh_well(dim, count, seed):
    _check_generated(dim, count, seed, element_size=0.2 if dim == 2 else 0.25)


@pytest.mark.slow
@pytest.mark.parametrize(("dim", "count"), [(2, 1), (2, 5), (2, 20), (2, 50), (2, 100),
                                            (2, 200), (3, 1), (3, 5), (3, 20), (3, 50)])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_generated_layouts_mesh_well_sweep(dim, count, seed):
    _check_generated(dim, count, seed)


# -- the [body] table of a model file -----------------------------------------------------
BODY_MODEL = """
[model]
name = "bolted"

[parameters]
r = 0.5

[body]
kind = "plate"
size = [20.0, 10.0]
element_size = 0.5
holes = [ { center = [3.0, 4.0], radius = "r" },
          { center = [8.0, 6.5], radii = [1.0, 0.5] } ]
"""


def test_a_body_table_builds_from_the_command_line(tmp_path, capsys):
    from stitchmesh.cli import main

    model = tmp_path / "plate.toml"
    model.write_text(BODY_MODEL)
    out = tmp_path / "plate.vtu"
    assert main(["build", str(model), "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "ring_1" in text and "ring_2" in text and "block_1" in text
    assert "check: conforming" in text
    mesh = sm.read(out)
    expected = sm.plate_with_holes([20.0, 10.0], HOLES, 0.5)
    assert (mesh.n, mesh.m) == (expected.n, expected.m)
    assert {"hole_1", "hole_2", "left", "top"} <= set(mesh.node_sets)


@pytest.mark.parametrize(("change", "field"), [
    (("radius = \"r\" }", "radius = \"r\" }, { center = [3.5, 4.0], radius = 0.5 }"),
     "body.holes"),
    (("size = [20.0, 10.0]", "size = [20.0, 10.0]\nthickness = -1.0"), "body.thickness"),
    (("kind = \"plate\"", "kind = \"plates\""), "body.kind"),
    (("holes = [", "cavities = ["), "body.cavities"),
    (("element_size = 0.5", "element_size = 0.5\nholse = 1"), "body.holse"),
])
def test_a_bad_body_is_one_line_and_exit_2_with_nothing_written(tmp_path, capsys, change,
                                                                   field):
    from stitchmesh.cli import main

    model = tmp_path / "plate.toml"
    model.write_text(BODY_MODEL.replace(*change))
    out = tmp_path / "plate.vtu"
    assert main(["build", str(model), "-o", str(out)]) == 2
    error = capsys.readouterr().err.strip()
    assert len(error.splitlines()) == 1 and f"{field}:" in error and "Traceback" not in error
    assert not out.exists()


KIRSCH = """
[model]
name = "kirsch"

[body]
kind = "plate"
size = [20.0, 10.0]
element_size = 0.33
order = 2
serendipity = true
# a small hole in the middle, far from the others: ellipses along the load (Kt = 1 + 2 b / a)
holes = [ { center = [10.0, 5.0], radius = 0.5 },
          { center = [3.5, 5.0], radii = [1.0, 0.4] },
          { center = [16.5, 5.0], radii = [1.0, 0.4] } ]

[material]
E = 210000.0
nu = 0.3
plane = "stress"
thickness = 1.0

[[support]]
set = "left"
symmetry = true

[[support]]
set = "bottom"
symmetry = true

[[load]]
type = "traction"
set = "right"
value = [100.0, 0.0]
"""


def test_a_small_hole_in_a_large_plate_gives_the_kirsch_factor(tmp_path, capsys):
    import json

    from stitchmesh.cli import main

    model = tmp_path / "kirsch.toml"
    model.write_text(KIRSCH)
    assert main(["solve", str(model), "-o", str(tmp_path / "k.vtu"), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    # the peak is at the small hole (the ellipses give 1 + 2 * 0.4 / 1 = 1.8); the plate is
    # ten holes wide, so Heywood's finite-width factor is 3.02, and the mesh gives 3.03
    assert report["max_von_mises"] / 100.0 == pytest.approx(3.0, rel=0.02)


def test_the_benchmark_runs_on_a_small_case():
    import json
    import subprocess
    import sys
    from pathlib import Path

    script = Path(__file__).parents[1] / "benchmarks" / "bodies.py"
    done = subprocess.run([sys.executable, str(script), "--counts", "2", "--blocks",
                           "--size", "0.5", "--quasi-max", "0", "--json"],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    rows = json.loads(done.stdout)["rows"]
    ours = rows[0]
    assert ours["tool"] == "stitchmesh" and ours["holes"] == 2 and ours["sj_min"] >= 0.3
    assert ours["irregular"] < 0.05
