"""Patterns in model files: linear and polar copies of a subarea, stitched in order."""

from __future__ import annotations

import numpy as np
import pytest
from cli_promise import run_main
from hypothesis import given, settings
from hypothesis import strategies as st

import stitchmesh as sm
from stitchmesh.errors import DisconnectedWarning, ModelError
from stitchmesh.model import build_model, json_schema, parse_model
from stitchmesh.model.patterns import Pattern, pattern_copies

ROW = """\
[parameters]
w = 1.0

[[subarea]]
shape = "quadrilateral"
name = "tile"
vertices = [[0, 0], ["w", 0], ["w", 1], [0, 1]]
divisions = [2, 2]
pattern = { kind = "linear", count = 3, step = ["w", 0] }
"""

HUB = """\
[[subarea]]
shape = "quadrilateral"
name = "hub"
vertices = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]
divisions = [2, 2]

[[subarea]]
shape = "quadrilateral"
name = "arm"
vertices = [[1.0, -1.0], [3.0, -1.0], [3.0, 1.0], [1.0, 1.0]]
divisions = [4, 2]
rename_sets = { right = "end" }
pattern = { kind = "polar", count = 4, angle = 90.0, center = [0.0, 0.0], numbered_sets = ["end"] }
"""


def sorted_rows(points):
    return points[np.lexsort(np.round(points, 9).T[::-1])]


def test_linear_pattern_is_the_long_strip_with_copies_named_and_counted():
    result = build_model(parse_model(ROW))
    steps = result.report.steps
    assert [s.subarea for s in steps] == ["tile_1", "tile_2", "tile_3"]
    # Theorem 1 step by step: each copy shares its left side (3 nodes) with the one before
    assert [(s.elements, s.nodes, s.stitched) for s in steps] == [(4, 9, 0), (4, 9, 3),
                                                                  (4, 9, 3)]
    strip = sm.quadrilateral([[0, 0], [3, 0], [3, 1], [0, 1]], (6, 2))
    assert (result.mesh.n, result.mesh.m) == (strip.n, strip.m)
    np.testing.assert_allclose(sorted_rows(result.composed.points), sorted_rows(strip.points),
                               atol=1e-12)
    cells = result.composed.cell_sets
    assert len(cells["tile"]) == 12 and all(len(cells[f"tile_{k}"]) == 4 for k in (1, 2, 3))
    sets = result.composed.node_sets
    assert len(sets["bottom"]) == 7  # joined over the copies
    assert len(sets["bottom_2"]) == 3 and sets["bottom_2"].tolist() != sets["bottom_1"].tolist()
    assert result.conformity.ok and not result.warnings


def test_polar_pattern_turns_the_copies_about_the_centre():
    result = build_model(parse_model(HUB))
    names = [s.subarea for s in result.report.steps]
    assert names == ["hub", "arm_1", "arm_2", "arm_3", "arm_4"]
    mesh = result.composed
    assert mesh.m == 4 + 4 * 8
    # each arm shares its side with the hub (3 nodes; the corners it shares with the arms
    # before it are the hub's)
    assert [s.stitched for s in result.report.steps] == [0, 3, 3, 3, 3]
    assert mesh.n == 9 + 4 * (15 - 3)
    ends = {k: mesh.points[mesh.node_sets[f"end_{k}"]] for k in range(1, 5)}
    np.testing.assert_allclose(ends[1][:, 0], 3.0)
    np.testing.assert_allclose(ends[2][:, 1], 3.0, atol=1e-12)
    np.testing.assert_allclose(ends[3][:, 0], -3.0, atol=1e-12)
    np.testing.assert_allclose(ends[4][:, 1], -3.0, atol=1e-12)
    assert len(mesh.node_sets["end"]) == 12
    assert "left_1" not in mesh.node_sets  # only the sets asked for are numbered
    assert result.conformity.ok and not result.warnings


def test_polar_pattern_in_3d_about_an_axis():
    text = """\
[[subarea]]
shape = "box"
name = "sector"
origin = [0.0, 1.0, -0.5]
size = [1.0, 1.0, 1.0]
divisions = [2, 2, 2]
pattern = { kind = "polar", count = 3, angle = 90.0, axis = "x", center = [0.0, 0.0, 0.0] }
"""
    result = build_model(parse_model(text))
    boxes = [sm.box(origin=(0, 1, -0.5), size=1, divisions=(2, 2, 2)).rotated(a, axis="x")
             for a in (0, 90, 180)]
    with pytest.warns(DisconnectedWarning):  # the copies are apart: warned, not refused
        expected = sm.compose(boxes)[0].points
    np.testing.assert_allclose(result.composed.points, expected, atol=1e-12)
    assert result.warnings  # the copies are apart: reported, not refused


def test_pattern_of_a_composite_shape_names_copy_and_part():
    text = """\
[[subarea]]
shape = "rectangle_with_hole"
name = "cell"
size = [2.0, 2.0]
hole_radii = 0.5
divisions = [4, 4, 2]
pattern = { kind = "linear", count = 2, step = [2.0, 0.0], numbered_sets = ["hole"] }
"""
    result = build_model(parse_model(text))
    assert [s.subarea for s in result.report.steps] == [
        f"cell_{k}_{q}" for k in (1, 2) for q in ("ll", "lr", "ur", "ul")]
    mesh = result.composed
    assert len(mesh.node_sets["hole_1"]) == len(mesh.node_sets["hole_2"]) == 16
    assert len(mesh.cell_sets["cell_2"]) == len(mesh.cell_sets["cell"]) // 2
    assert result.conformity.ok and not result.warnings


def test_pattern_copies_refuse_a_step_of_the_wrong_dimension():
    tile = sm.quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (1, 1), name="t")
    with pytest.raises(sm.ParameterError) as caught:
        pattern_copies([tile], Pattern("linear", 2, step=(1.0, 0.0, 0.0)), "t")
    assert caught.value.field == "step"
    copies = pattern_copies([tile], Pattern("linear", 2, step=(1.0, 0.0)), "t")
    assert [c.name for c in copies] == ["t_1", "t_2"]
    assert tile.name == "t" and tile.points[:, 0].max() == 1.0  # the input is unchanged


@given(count=st.integers(1, 6), gap=st.sampled_from([0.0, 0.5]), nx=st.integers(1, 3),
       ny=st.integers(1, 3))
@settings(max_examples=20)
def test_linear_pattern_counts_follow_theorem_1(count, gap, nx, ny):
    text = ROW.replace("count = 3", f"count = {count}").replace(
        'step = ["w", 0]', f'step = ["w + {gap}", 0]').replace(
        "divisions = [2, 2]", f"divisions = [{nx}, {ny}]")
    result = build_model(parse_model(text))
    shared = ny + 1 if gap == 0.0 else 0
    tile = (nx + 1) * (ny + 1)
    assert result.mesh.m == count * nx * ny
    assert result.mesh.n == count * tile - (count - 1) * shared
    assert [s.stitched for s in result.report.steps] == [0] + [shared] * (count - 1)
    assert bool(result.warnings) == (gap > 0 and count > 1)
    assert result.conformity.ok


BAD = [
    ('step = ["w", 0]', 'step = ["w", 0, 0]',
     "subarea[1].pattern.step: expected 2 coordinates for a 2D subarea"),
    ('kind = "linear"', 'kind = "linaer"', "subarea[1].pattern.kind: expected kind"),
    ('count = 3', 'count = 0', "subarea[1].pattern.count: expected a positive integer"),
    ('count = 3', 'count = "w / 2"', "subarea[1].pattern.count: expected an integer"),
    ('step = ["w", 0]', 'stp = ["w", 0]', "subarea[1].pattern.stp: unknown key"),
    ('step = ["w", 0]', 'angle = 30', "subarea[1].pattern.angle: unknown key"),
    ('step = ["w", 0]', 'step = ["ww", 0]', "subarea[1].pattern.step: unknown name 'ww'"),
    ('count = 3', 'count = 3, numbered_sets = ["hole"]',
     "subarea[1].pattern.numbered_sets: no node set 'hole'"),
    ('count = 3', 'count = 9223372036854775807', "subarea[1].pattern.count: "),
    ('pattern = { kind = "linear", count = 3, step = ["w", 0] }', 'pattern = 3',
     "subarea[1].pattern: expected a table"),
]


@pytest.mark.parametrize("old, new, message", BAD)
def test_bad_patterns_exit_2_with_one_line_naming_the_field(tmp_path, old, new, message):
    model = tmp_path / "bad.toml"
    model.write_text(ROW.replace(old, new))
    status, _, err = run_main("build", model, "-o", tmp_path / "out.vtu")
    assert status == 2, err
    assert len(err.strip().splitlines()) == 1
    assert message in err
    assert not (tmp_path / "out.vtu").exists()


def test_polar_axis_in_2d_and_a_pattern_in_a_section_are_refused():
    with pytest.raises(ModelError, match=r"subarea\[2\].pattern.axis: a 2D subarea turns"):
        build_model(parse_model(HUB.replace("center = [0.0, 0.0]", 'axis = "x"')))
    text = """\
[[subarea]]
shape = "extrude"
height = 1.0
divisions = 1

[subarea.section]
shape = "quadrilateral"
vertices = [[0, 0], [1, 0], [1, 1], [0, 1]]
divisions = [1, 1]
pattern = { kind = "linear", count = 2, step = [1, 0] }
"""
    with pytest.raises(ModelError, match=r"subarea\[1\].section.pattern: a section takes no"):
        parse_model(text)


def test_schema_knows_patterns():
    import tomllib

    jsonschema = pytest.importorskip("jsonschema")
    validator = jsonschema.Draft202012Validator(json_schema())
    for text in (ROW, HUB):
        assert list(validator.iter_errors(tomllib.loads(text))) == []
    bad = tomllib.loads(ROW.replace('step = ["w", 0]', 'angle = 3'))
    assert not validator.is_valid(bad)


VARIED = """\
[parameters]
r = 0.5

[[subarea]]
shape = "rectangle_with_hole"
name = "block"
size = 2.0
hole_radii = "r"
divisions = [4, 4, 2]

[subarea.pattern]
kind = "linear"
count = 3
step = [2.0, 0.0]
vary = { hole_radii = ["r", "r + 0.3", [0.4, 0.6]] }
numbered_sets = ["hole"]
"""


def test_vary_gives_each_copy_its_own_parameter_value():
    result = build_model(parse_model(VARIED))
    mesh = result.composed
    for k, (a, b, cx) in enumerate([(0.5, 0.5, 1.0), (0.8, 0.8, 3.0), (0.4, 0.6, 5.0)], 1):
        hole = mesh.points[mesh.node_sets[f"hole_{k}"]]
        np.testing.assert_allclose(((hole[:, 0] - cx) / a) ** 2 + ((hole[:, 1] - 1) / b) ** 2,
                                   1.0, atol=1e-12)
    assert [s.subarea for s in result.report.steps][4:6] == ["block_2_ll", "block_2_lr"]
    assert result.conformity.ok and not result.warnings
    refined = build_model(parse_model(VARIED), refine=2)
    assert refined.mesh.m == 4 * result.mesh.m and refined.conformity.ok


@pytest.mark.parametrize("old, new, message", [
    ('[0.4, 0.6]] }', '[0.4, 0.6], 0.7] }',
     "subarea[1].pattern.vary.hole_radii: expected an array of 3 values (one per copy)"),
    ('vary = { hole_radii', 'vary = { hole_radius',
     "subarea[1].pattern.vary.hole_radius: not a parameter of the shape (did you mean"),
    ('"r + 0.3"', '"r + 0.6"', "subarea[1].pattern.vary.hole_radii: the hole must fit"),
    ('"r + 0.3"', '"rr"', "subarea[1].pattern.vary.hole_radii: unknown name 'rr'"),
    ('"r + 0.3"', 'true', "subarea[1].pattern.vary.hole_radii: expected a number or an array"),
])
def test_bad_vary_names_the_field(tmp_path, old, new, message):
    model = tmp_path / "bad.toml"
    model.write_text(VARIED.replace(old, new))
    status, _, err = run_main("build", model, "-o", tmp_path / "out.vtu")
    assert status == 2, err
    assert len(err.strip().splitlines()) == 1
    assert message in err


def test_a_pattern_with_renamed_numbered_sets_takes_matched_divisions():
    text = """\
[model]
element_size = 0.5

[[subarea]]
shape = "rectangle_with_hole"
name = "cell"
size = 2.0
hole_radii = 0.5
rename_sets = { hole = "bore" }
pattern = { kind = "linear", count = 2, step = [2.0, 0.0], numbered_sets = ["bore"] }
"""
    result = build_model(parse_model(text))
    sets = result.composed.node_sets
    assert len(sets["bore_1"]) == len(sets["bore_2"]) == len(sets["bore"]) // 2 > 0
    assert "hole" not in sets and result.conformity.ok and not result.warnings


# -- lattices: grid and staggered patterns ------------------------------------------------
ROOT = __import__("pathlib").Path(__file__).parents[1]

GRID = """\
[parameters]
N = 3

[[subarea]]
shape = "rectangle_with_hole"
name = "cell"
size = [1.0, 1.0]
hole_radii = 0.3
divisions = [4, 4, 2]
pattern = { kind = "grid", count = ["N", "N - 1"], step = [[1.0, 0.0], [0.0, 1.0]], \
numbered_sets = ["hole"] }
"""


def rows_model(nx: int, ny: int, shift: float = 0.0) -> str:
    """The same lattice as GRID, one linear pattern per row (what a grid replaces)."""
    rows = []
    for j in range(ny):
        x0 = shift if j % 2 else 0.0
        rows.append(f'[[subarea]]\nshape = "rectangle_with_hole"\nname = "row_{j + 1}"\n'
                    f"size = [1.0, 1.0]\nhole_radii = 0.3\ndivisions = [4, 4, 2]\n"
                    f"origin = [{x0}, {float(j)}]\n"
                    f'pattern = {{ kind = "linear", count = {nx}, step = [1.0, 0.0] }}\n')
    return "\n".join(rows)


def test_grid_pattern_is_the_lattice_of_rows_with_copies_and_sets_numbered_i_j():
    result = build_model(parse_model(GRID))
    rows = build_model(parse_model(rows_model(3, 2)))
    assert (result.mesh.n, result.mesh.m) == (rows.mesh.n, rows.mesh.m)
    np.testing.assert_array_equal(sorted_rows(result.composed.points),
                                  sorted_rows(rows.composed.points))
    steps = [s.subarea for s in result.report.steps]
    assert steps[:5] == ["cell_1_1_ll", "cell_1_1_lr", "cell_1_1_ur", "cell_1_1_ul",
                         "cell_2_1_ll"]
    assert steps[-1] == "cell_3_2_ul" and len(steps) == 4 * 6
    mesh = result.composed
    for i in range(1, 4):
        for j in range(1, 3):
            hole = mesh.points[mesh.node_sets[f"hole_{i}_{j}"]]
            np.testing.assert_allclose(np.hypot(hole[:, 0] - (i - 0.5), hole[:, 1] - (j - 0.5)),
                                       0.3, atol=1e-12)
            assert len(mesh.cell_sets[f"cell_{i}_{j}"]) == result.mesh.m // 6
            assert f"hole_{i}_{j}" in mesh.facet_sets
    assert "hole_4_1" not in mesh.node_sets and "hole_1_3" not in mesh.node_sets
    assert len(mesh.cell_sets["cell"]) == mesh.m
    assert result.conformity.ok and not result.warnings


def test_staggered_pattern_shifts_every_second_row_by_half_a_step():
    text = GRID.replace('kind = "grid"', 'kind = "staggered"').replace('"N - 1"', "3")
    result = build_model(parse_model(text))
    rows = build_model(parse_model(rows_model(3, 3, shift=0.5)))
    assert (result.mesh.n, result.mesh.m) == (rows.mesh.n, rows.mesh.m)
    mesh = result.composed
    for (i, j), centre in {(1, 1): (0.5, 0.5), (1, 2): (1.0, 1.5), (3, 2): (3.0, 1.5),
                           (2, 3): (1.5, 2.5)}.items():
        hole = mesh.points[mesh.node_sets[f"hole_{i}_{j}"]]
        np.testing.assert_allclose(hole.mean(axis=0), centre, atol=1e-12)
    # the first quarter of each unshifted row above a shifted one meets it at a corner only
    # when it is stitched, but the row's next part joins it by sides: the finished mesh has
    # no hinge, so nothing is warned
    assert result.conformity.ok and result.warnings == ()


def test_a_grid_in_3d_with_three_counts():
    text = """\
[[subarea]]
shape = "box"
name = "brick"
size = [1.0, 2.0, 0.5]
divisions = [2, 3, 1]
pattern = { kind = "grid", count = [2, 3, 4], step = [[1, 0, 0], [0, 2, 0], [0, 0, 0.5]] }
"""
    result = build_model(parse_model(text))
    assert result.mesh.m == 24 * 6 and result.mesh.n == 5 * 10 * 5
    assert "brick_2_3_4" in result.composed.cell_sets
    assert "xmin_1_1_1" in result.composed.node_sets and result.conformity.ok


@given(nx=st.integers(1, 4), ny=st.integers(1, 4), a=st.integers(1, 3), b=st.integers(1, 3),
       staggered=st.booleans())
@settings(max_examples=20)
def test_lattice_counts_follow_theorem_1(nx, ny, a, b, staggered):
    text = (f'[[subarea]]\nshape = "quadrilateral"\nname = "t"\n'
            f"vertices = [[0, 0], [2, 0], [2, 1], [0, 1]]\ndivisions = [{2 * a}, {b}]\n"
            f'pattern = {{ kind = "{"staggered" if staggered else "grid"}", '
            f"count = [{nx}, {ny}], step = [[2, 0], [0, 1]] }}\n")
    result = build_model(parse_model(text))
    assert result.mesh.m == nx * ny * 2 * a * b
    if not staggered:  # one structured block of (2 a nx) x (b ny) cells
        assert result.mesh.n == (2 * a * nx + 1) * (b * ny + 1)
    else:  # each row as a strip; a row shares the a nx + ... nodes its neighbour overlaps
        strip = (2 * a * nx + 1) * (b + 1)
        shared = 2 * a * nx + 1 - a  # the rows overlap by all but half a step
        assert result.mesh.n == ny * strip - (ny - 1) * shared
    assert result.conformity.ok and not result.warnings


LATTICE_BAD = [
    ('count = ["N", "N - 1"]', "count = [3]",
     "subarea[1].pattern.count: expected [nx, ny] or [nx, ny, nz]"),
    ('count = ["N", "N - 1"]', "count = [3, 0]",
     "subarea[1].pattern.count: expected [nx, ny] or [nx, ny, nz]"),
    ('count = ["N", "N - 1"]', "count = 3", "subarea[1].pattern.count: expected an array"),
    ("step = [[1.0, 0.0], [0.0, 1.0]]", "step = [[1.0, 0.0]]",
     "subarea[1].pattern.step: expected 2 vectors, one per axis"),
    ("step = [[1.0, 0.0], [0.0, 1.0]]", "step = [[1.0, 0.0], [2.0, 0.0]]",
     "subarea[1].pattern.step: expected independent vectors"),
    ("step = [[1.0, 0.0], [0.0, 1.0]]", "step = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]",
     "subarea[1].pattern.step: expected vectors of 2 coordinates for a 2D subarea"),
    ('count = ["N", "N - 1"]', "count = [2, 2, 2]",
     "subarea[1].pattern.step: expected 3 vectors"),
    ("step = [[1.0, 0.0], [0.0, 1.0]]", "angle = 3.0",
     "subarea[1].pattern.angle: unknown key for a grid pattern"),
    ('count = ["N", "N - 1"]', 'count = ["N", 100000]',
     "subarea[1].pattern.count: 300,000 pattern copies in the model (this pattern has "
     "300,000), more than the 100,000 a model may have"),
]


@pytest.mark.parametrize("old, new, message", LATTICE_BAD)
def test_bad_lattices_exit_2_with_one_line_naming_the_field(tmp_path, old, new, message):
    model = tmp_path / "bad.toml"
    model.write_text(GRID.replace(old, new))
    status, _, err = run_main("build", model, "-o", tmp_path / "out.vtu")
    assert status == 2, err
    assert len(err.strip().splitlines()) == 1
    assert message in err
    assert not (tmp_path / "out.vtu").exists()


def test_vary_on_a_grid_gives_each_copy_in_stitching_order_its_value():
    text = GRID.replace("numbered_sets", 'vary = { hole_radii = [0.1, 0.2, 0.3, 0.3, 0.2, '
                                         '0.1] }, numbered_sets')
    mesh = build_model(parse_model(text)).composed
    for (i, j), radius in {(1, 1): 0.1, (2, 1): 0.2, (3, 1): 0.3, (1, 2): 0.3,
                           (3, 2): 0.1}.items():
        hole = mesh.points[mesh.node_sets[f"hole_{i}_{j}"]]
        np.testing.assert_allclose(np.hypot(hole[:, 0] - (i - 0.5), hole[:, 1] - (j - 0.5)),
                                   radius, atol=1e-12)


def test_tube_sheet_examples_are_short_and_build_for_any_n(tmp_path):
    import tomllib

    jsonschema = pytest.importorskip("jsonschema")
    validator = jsonschema.Draft202012Validator(json_schema())
    for name, n, cells, nodes in (("tube_sheet", 3, 9 * 4 * 8 * 4, 1336),
                                  ("tube_sheet_staggered", 2, 4 * 4 * 8 * 4, 609),
                                  ("tube_sheet_3d", 2, 4 * 4 * 8 * 4 * 2, 1815)):
        path = ROOT / "examples" / f"{name}.toml"
        assert len(path.read_text().splitlines()) <= 15
        assert list(validator.iter_errors(tomllib.loads(path.read_text()))) == []
        status, out, err = run_main("build", path, "--set", f"N={n}", "-o",
                                    tmp_path / f"{name}.vtu", "--json")
        assert status == 0, err
        report = __import__("json").loads(out)
        assert (report["m"], report["n"]) == (cells, nodes)
        assert report["conformity"]["conforming"]


def test_pattern_copies_are_bounded_over_the_whole_model_before_meshing():
    import time

    from stitchmesh.limits import MAX_PATTERN_COPIES

    half = MAX_PATTERN_COPIES // 2 + 1
    text = "\n".join(ROW.split("\n\n")[1:]).replace("count = 3", f"count = {half}")
    start = time.perf_counter()
    with pytest.raises(ModelError, match=r"subarea\[2\].pattern.count: 100,002 pattern copies"):
        parse_model("[parameters]\nw = 1.0\n\n" + text + "\n" + text.replace('"tile"', '"b"'))
    assert time.perf_counter() - start < 5.0  # refused from the file, nothing meshed


@settings(max_examples=15, deadline=None)
@given(st.lists(st.sampled_from([0.1, 0.2, 0.3]), min_size=2, max_size=6))
def test_varied_copies_with_equal_values_are_meshed_once_and_stitched_in_order(radii):
    import dataclasses

    from stitchmesh.model import meshing

    text = GRID.replace('count = ["N", "N - 1"], step = [[1.0, 0.0], [0.0, 1.0]]',
                        f'count = [{len(radii)}, 1], step = [[1.0, 0.0], [0.0, 1.0]], '
                        f'vary = {{ hole_radii = {radii} }}')
    spec, calls = meshing.SHAPES["rectangle_with_hole"], []

    def counted(*args, **kwargs):
        calls.append(kwargs["hole_radii"])
        return spec.function(*args, **kwargs)

    table = meshing.SHAPES
    meshing.SHAPES = {**table, "rectangle_with_hole": dataclasses.replace(spec, function=counted)}
    try:
        result = build_model(parse_model(text))
    finally:
        meshing.SHAPES = table
    mesh = result.composed
    for i, radius in enumerate(radii, 1):
        hole = mesh.points[mesh.node_sets[f"hole_{i}_1"]]
        np.testing.assert_allclose(np.hypot(hole[:, 0] - (i - 0.5), hole[:, 1] - 0.5),
                                   radius, atol=1e-12)
    assert [s.subarea for s in result.report.steps][::4] == [
        f"cell_{i}_1_ll" for i in range(1, len(radii) + 1)]
    assert sorted(calls) == sorted(set(radii))
