"""Matched divisions: counts chosen from element sizes so that every shared side conforms."""

import json
import math
import os
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
from cli_promise import assert_clean_error, run_main
from hypothesis import given, settings
from hypothesis import strategies as st
from test_model import schema_errors

from stitchmesh.conformity import check_conformity
from stitchmesh.errors import DivisionConflictError, ModelError
from stitchmesh.model import SHAPES, build_model, json_schema, load_model, parse_model
from stitchmesh.model.divisions import match_divisions, subarea_layout

ROOT = Path(__file__).parents[1]
EXAMPLES = ROOT / "examples"
DOCS = ROOT / "docs" / "model.md"


def quad(name, x0, y0, x1, y1, extra=""):
    return (f'[[subarea]]\nshape = "quadrilateral"\nname = "{name}"\n'
            f"vertices = [[{x0}, {y0}], [{x1}, {y0}], [{x1}, {y1}], [{x0}, {y1}]]\n{extra}\n")


def model_text(*subareas, size=0.25, head=""):
    options = "" if size is None else f"element_size = {size}\n"
    return f'[model]\nname = "m"\n{options}{head}\n' + "".join(subareas)


def counts(result):
    return {(row.subarea, row.division): row.count for row in result.divisions}


def built(text, **kwargs):
    result = build_model(parse_model(text), **kwargs)
    assert result.conformity.ok, result.conformity.summary()
    assert not result.warnings, result.warnings
    assert check_conformity(result.composed).ok
    return result


# -- chosen counts on assemblies checked by hand ---------------------------------------------
def test_two_rectangles_share_their_height():
    # a: 2 x 1, b: 1 x 1 beside it; h = 0.25: nx 8 and 4, the shared ny 4
    result = built(model_text(quad("a", 0, 0, 2, 1), quad("b", 2, 0, 3, 1)))
    assert counts(result) == {("a", "nx"): 8, ("a", "ny"): 4, ("b", "nx"): 4, ("b", "ny"): 4}
    row = result.divisions[0]
    assert row.field == "subarea[1].divisions[1]"
    assert math.isclose(row.target, 8.0) and math.isclose(row.element_size, 0.25)


@pytest.mark.parametrize("size", [1.5, 1e9])
def test_an_element_size_larger_than_the_sides_gives_one_element(size):
    # 1e9 made the fit prefer counts of 0 to 1 (an internal error, exit 1)
    result = built(model_text(quad("a", 0, 0, 1, 1), quad("b", 1, 0, 2, 1), size=size))
    assert set(counts(result).values()) == {1}


def test_a_class_of_sides_of_different_lengths_takes_the_least_squares_count():
    # a trapezoid: bottom 2 (target 8), top 1 (target 4): minimise (n/8-1)^2 + (n/4-1)^2
    text = model_text('[[subarea]]\nshape = "quadrilateral"\nname = "t"\n'
                      "vertices = [[0, 0], [2, 0], [1.5, 1], [0.5, 1]]\n")
    result = built(text)
    best = min(range(1, 20), key=lambda n: (n / 8 - 1) ** 2 + (n / 4 - 1) ** 2)
    assert best == 5 and counts(result)[("t", "nx")] == 5


def test_a_chain_of_rectangles_ties_one_count_through_all():
    # heights 1 (targets 4) and a strip of height 1 next to a fixed ny = 6 one
    text = model_text(quad("a", 0, 0, 1, 1), quad("b", 1, 0, 2, 1),
                      quad("c", 2, 0, 3, 1, "divisions = [4, 6]"))
    result = built(text)
    assert counts(result)[("a", "ny")] == 6 and counts(result)[("b", "ny")] == 6
    assert ("c", "ny") not in counts(result)  # given, not chosen


def test_the_arc_of_a_quarter_ellipse_matches_the_annulus_around_it():
    text = model_text(
        '[[subarea]]\nshape = "quarter_ellipse"\nname = "core"\nradii = [1.0, 1.0]\n',
        '[[subarea]]\nshape = "quarter_annulus"\nname = "ring"\ninner_radii = [1.0, 1.0]\n'
        "outer_radii = [2.0, 2.0]\n")
    result = built(text)
    chosen = counts(result)
    assert chosen[("ring", "nc")] == chosen[("core", "nx")] + chosen[("core", "ny")]
    assert chosen[("ring", "nr")] == 4


def test_notched_rectangles_around_a_hole_and_a_strip():
    pieces = []
    for name, transform in (("ll", '{ mirror = "x", point = [0.75, 0.0] }'),
                            ("lr", '{ translate = [1.5, 0.0] }')):
        pieces.append(f'[[subarea]]\nshape = "notched_rectangle"\nname = "{name}"\n'
                      "size = [1.5, 1.5]\nnotch_radii = [0.5, 0.5]\nnotch_x = 0.0\n"
                      f"transforms = [{transform}]\n")
    text = model_text(*pieces, quad("strip", -0.6, 0, 0, 1.5))
    result = built(text)
    chosen = counts(result)
    assert chosen[("ll", "nr")] == chosen[("lr", "nr")] == 4  # radial sides: 1.0 / 0.25
    assert chosen[("strip", "ny")] == chosen[("ll", "ny")] == 6
    assert chosen[("strip", "nx")] == 2  # 0.6 / 0.25 = 2.4


def test_a_side_along_part_of_another_puts_its_nodes_on_the_others():
    # web 1 wide on a flange 3 wide, h = 0.3: flange 3k, web k; k = 3 minimises
    # 4 (3k/10 - 1)^2 for the flange's bottom and top and 2 (k/3.33 - 1)^2 for the web's
    result = built(model_text(quad("flange", 0, 0, 3, 1), quad("web", 0, 1, 1, 2), size=0.3))
    assert counts(result)[("flange", "nx")] == 9 and counts(result)[("web", "nx")] == 3
    # one long side against two short ones: 2 x 1.5 along 3
    text = model_text(quad("a", 0, 0, 1, 1.5), quad("b", 0, 1.5, 1, 3), quad("c", 1, 0, 2, 3),
                      size=0.25)
    chosen = counts(built(text))
    assert chosen[("c", "ny")] == chosen[("a", "ny")] + chosen[("b", "ny")] == 12


def test_a_side_ending_at_no_simple_fraction_of_another_is_refused():
    text = model_text(quad("flange", 0, 0, 1, 1), quad("web", 0, 1, 0.3777, 2))
    with pytest.raises(DivisionConflictError, match="no fraction p/q") as caught:
        build_model(parse_model(text))
    assert {s[1] for s in caught.value.sides} == {"flange", "web"}


def test_extrusions_share_their_layers_and_faces():
    def slab(name, x0, x1, extra=""):
        return (f'[[subarea]]\nshape = "extrude"\nname = "{name}"\nheight = 0.5\n{extra}'
                f'[subarea.section]\nshape = "quadrilateral"\n'
                f"vertices = [[{x0}, 0], [{x1}, 0], [{x1}, 1], [{x0}, 1]]\n")
    box = ('[[subarea]]\nshape = "box"\nname = "cap"\norigin = [0.0, 0.0, 0.5]\n'
           "size = [1.0, 1.0, 0.75]\n")
    result = built(model_text(slab("a", 0, 1), slab("b", 1, 3), box))
    chosen = counts(result)
    assert chosen[("a", "nz")] == chosen[("b", "nz")] == 2
    assert chosen[("b", "nx")] == 8 and chosen[("cap", "nz")] == 3
    assert chosen[("cap", "nx")] == chosen[("a", "nx")] == 4


def test_the_copies_of_a_pattern_conform_with_their_neighbours():
    row = quad("cell", 0, 0, 1, 1, 'pattern = { kind = "linear", count = 3, step = [1.0, 0.0] }')
    result = built(model_text(row, quad("lid", 0, 1, 3, 1.5)))
    chosen = counts(result)
    assert chosen[("lid", "nx")] == 3 * chosen[("cell", "nx")] == 12
    assert result.mesh.m == 3 * 16 + 12 * 2


def test_hexahedra_and_revolutions_take_element_sizes():
    hexahedron = ('[[subarea]]\nshape = "hexahedron"\nname = "block"\n'
                  "vertices = [[0, 0, 0], [2, 0, 0], [2, 1, 0], [0, 1, 0], [0, 0, 1], [2, 0, 1], "
                  "[2, 1, 1], [0, 1, 1]]\n")
    box = ('[[subarea]]\nshape = "box"\nname = "cap"\norigin = [0.0, 0.0, 1.0]\n'
           "size = [2.0, 1.0, 0.5]\n")
    chosen = counts(built(model_text(hexahedron, box)))
    assert chosen[("block", "nx")] == chosen[("cap", "nx")] == 8
    assert chosen[("cap", "nz")] == 2
    ring = ('[[subarea]]\nshape = "revolve"\nname = "ring"\nangle = 90.0\naxis = "y"\n'
            '[subarea.section]\nshape = "quadrilateral"\n'
            "vertices = [[1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0]]\n")
    chosen = counts(built(model_text(ring)))
    assert chosen[("ring", "nx")] == chosen[("ring", "ny")] == 4
    # the layers run along two arcs of radius 1 and two of radius 2 (targets 2 pi, 4 pi)
    best = min(range(1, 30), key=lambda n: 2 * (n / (2 * math.pi) - 1) ** 2
               + 2 * (n / (4 * math.pi) - 1) ** 2)
    assert chosen[("ring", "nz")] == best == 8


@pytest.mark.parametrize(("shape", "extra", "neighbour"), [
    ("rectangle_with_hole", "size = [2.0, 1.5]\nhole_radii = [0.4, 0.3]\n",
     'shape = "quadrilateral"\nvertices = [[2.0, 0.0], [3.0, 0.0], [3.0, 1.5], [2.0, 1.5]]\n'),
    ("box_with_cylindrical_hole", "size = [2.0, 1.5, 0.5]\nhole_radius = 0.4\n",
     'shape = "box"\norigin = [2.0, 0.0, 0.0]\nsize = [1.0, 1.5, 0.5]\n'),
    ("box_with_spherical_cavity", "size = [2.0, 1.5, 1.0]\ncavity_radius = 0.3\n",
     'shape = "box"\norigin = [2.0, 0.0, 0.0]\nsize = [1.0, 1.5, 1.0]\n'),
])
def test_composite_shapes_are_matched_part_by_part(shape, extra, neighbour):
    text = model_text(f'[[subarea]]\nshape = "{shape}"\nname = "c"\n{extra}',
                      f'[[subarea]]\nname = "q"\n{neighbour}')
    chosen = counts(built(text))
    sides = [(d, c) for (name, d), c in chosen.items() if name == "c" and d != "nr"]
    assert all(c % 2 == 0 for _, c in sides)  # each part has half
    assert 1 <= chosen[("c", "nr")] <= 3  # from the mean distance of the hole to the sides
    if shape == "rectangle_with_hole":
        assert chosen[("c", "nx")] == 8 and chosen[("c", "ny")] == chosen[("q", "ny")] == 6


def test_a_subarea_element_size_overrides_the_models():
    text = model_text(quad("a", 0, 0, 1, 1, "element_size = 0.5"), size=None)
    assert counts(built(text)) == {("a", "nx"): 2, ("a", "ny"): 2}


def test_parameters_set_and_refine():
    text = model_text(quad("a", 0, 0, 1, 1), size='"h"', head="[parameters]\nh = 0.25\n")
    assert counts(built(text))[("a", "nx")] == 4
    model = parse_model(text, parameters={"h": 0.1})
    assert counts(build_model(model))[("a", "nx")] == 10
    refined = build_model(parse_model(text), refine=2)
    assert counts(refined)[("a", "nx")] == 8 and refined.mesh.m == 64


def test_the_json_report_lists_the_chosen_divisions():
    data = built(model_text(quad("a", 0, 0, 1, 1))).to_dict()
    assert data["divisions"][0] == {"subarea": "a", "field": "subarea[1].divisions[1]",
                                    "division": "nx", "target": pytest.approx(4.0),
                                    "count": 4, "element_size": pytest.approx(0.25)}


# -- conflicts and bad input --------------------------------------------------------------------
def test_given_divisions_that_differ_on_glued_sides_are_a_conflict_naming_them():
    text = model_text(quad("a", 0, 0, 1, 1, "divisions = [4, 4]"),
                      quad("b", 1, 0, 2, 1, "divisions = [4, 3]"), quad("c", 2, 0, 3, 1))
    with pytest.raises(DivisionConflictError) as caught:
        build_model(parse_model(text))
    error = caught.value
    assert isinstance(error, ModelError)
    assert {s[:3] for s in error.sides} == {("subarea[1]", "a", "right"),
                                            ("subarea[2]", "b", "left")}
    assert "'right'" in str(error) and "'left'" in str(error)
    assert "subarea[1].divisions[2] = 4" in error.detail
    assert "subarea[2].divisions[2] = 3" in error.detail


def test_a_sum_the_given_counts_do_not_meet_is_a_conflict():
    text = model_text(
        '[[subarea]]\nshape = "quarter_ellipse"\nname = "core"\nradii = [1.0, 1.0]\n'
        "divisions = [2, 2, 1]\n",
        '[[subarea]]\nshape = "quarter_annulus"\nname = "ring"\ninner_radii = [1.0, 1.0]\n'
        "outer_radii = [2.0, 2.0]\ndivisions = [3, 3]\n", quad("far", 5, 5, 6, 6))
    with pytest.raises(DivisionConflictError) as caught:
        build_model(parse_model(text))
    assert {s[2] for s in caught.value.sides} == {"arc", "inner"}


def test_a_graded_side_along_part_of_another_is_refused():
    text = model_text(quad("flange", 0, 0, 3, 1, "grading = [1.2, 1.0]"),
                      quad("web", 0, 1, 1, 2))
    with pytest.raises(DivisionConflictError, match="uniformly divided") as caught:
        build_model(parse_model(text))
    assert {s[2] for s in caught.value.sides} == {"top", "bottom"}


def test_a_shape_without_a_layout_needs_its_divisions(monkeypatch):
    import dataclasses

    from stitchmesh.model import divisions

    monkeypatch.setattr(divisions, "SHAPES", {**SHAPES, "quadrilateral": dataclasses.replace(
        SHAPES["quadrilateral"], layout=None)})
    with pytest.raises(ModelError, match="no division layout") as caught:
        build_model(parse_model(model_text(quad("a", 0, 0, 1, 1))))
    assert caught.value.field == "subarea[1]"


def test_bars_take_their_counts_from_their_lengths():
    text = model_text('[[subarea]]\nshape = "polyline"\nname = "p"\n'
                      "points = [[0, 0], [1, 0], [1, 0.6]]\n",
                      '[[subarea]]\nshape = "line"\nname = "l"\nstart = [1, 0.6]\n'
                      "end = [2, 0.6]\n")
    result = build_model(parse_model(text))
    assert counts(result) == {("p", "n1"): 4, ("p", "n2"): 2, ("l", "n"): 4}
    assert result.mesh.m == 10


def test_cli_set_changes_the_element_size(tmp_path):
    path = tmp_path / "m.toml"
    path.write_text(model_text(quad("a", 0, 0, 1, 1), size='"h"', head="[parameters]\nh = 0.25\n"))
    status, out, _ = run_main("build", path, "-o", tmp_path / "m.vtu", "--set", "h=0.5",
                              "--json", "-q")
    assert status == 0
    assert [row["count"] for row in json.loads(out)["divisions"]] == [2, 2]


@pytest.mark.parametrize(("extra", "size", "field"), [
    ("element_size = -1.0", None, "subarea[1].element_size"),
    ('element_size = "x"', None, "subarea[1].element_size"),
    ("", 0.0, "model.element_size"),
    ("divisions = [2, 2]\nelement_size = 0.5", None, "subarea[1].element_size"),
])
def test_bad_element_sizes_name_their_field(extra, size, field):
    text = model_text(quad("a", 0, 0, 1, 1, extra), size=size)
    with pytest.raises(ModelError) as caught:
        build_model(parse_model(text))
    assert caught.value.field == field


def test_divisions_stay_required_without_an_element_size():
    with pytest.raises(ModelError, match="missing key 'divisions'"):
        parse_model(model_text(quad("a", 0, 0, 1, 1), size=None))


def test_cli_prints_the_chosen_divisions_and_exits_2_on_a_conflict(tmp_path):
    good = tmp_path / "good.toml"
    good.write_text(model_text(quad("a", 0, 0, 2, 1), quad("b", 2, 0, 3, 1)))
    status, out, _ = run_main("build", good, "-o", tmp_path / "good.vtu", "-q")
    assert status == 0 and "divisions chosen from the element sizes" in out
    assert "subarea[2].divisions[1]" in out
    bad = tmp_path / "bad.toml"
    bad.write_text(model_text(quad("a", 0, 0, 1, 1, "divisions = [4, 4]"),
                              quad("b", 1, 0, 2, 1, "divisions = [4, 3]"),
                              quad("c", 2, 0, 3, 1)))
    status, _, err = run_main("build", bad, "-o", tmp_path / "bad.vtu")
    assert_clean_error(status, err, match="same number of elements")
    assert not (tmp_path / "bad.vtu").exists()


# -- the table and the existing examples --------------------------------------------------------
def test_the_plate_with_holes_from_sizes_is_the_plate_given_by_hand():
    text = DOCS.read_text(encoding="utf-8")
    section = text[text.index("## Matched divisions"):text.index("\n## Shapes")]
    sized = next(block for block in re.findall(r"```toml\n(.*?)```", section, re.S)
                 if "rectangle_with_hole" in block)
    ours = built(sized)
    # the counts given by hand in the 151 lines of examples/plate_with_holes.toml
    assert (ours.mesh.n, ours.mesh.m, ours.after["bandwidth"]) == (746, 624, 26)
    lines = [line for line in sized.splitlines() if line.strip() and not line.startswith("#")]
    assert len(lines) <= 30


def test_the_bracket_from_sizes_is_the_bracket_given_by_hand():
    text = DOCS.read_text(encoding="utf-8")
    section = text[text.index("## Matched divisions"):text.index("\n## Shapes")]
    sized = next(block for block in re.findall(r"```toml\n(.*?)```", section, re.S)
                 if "box_with_cylindrical_hole" in block)
    ours = built(sized)
    # the counts given by hand in the 147 lines of examples/bracket.toml
    assert (ours.mesh.n, ours.mesh.m, ours.after["bandwidth"]) == (1227, 672, 55)
    lines = [line for line in sized.splitlines() if line.strip() and not line.startswith("#")]
    assert len(lines) <= 49  # a third of bracket.toml's 147


def test_every_layout_covers_its_divisions():
    assert all(spec.layout is not None for spec in SHAPES.values())
    for shape in ("quadrilateral", "notched_rectangle", "quarter_annulus", "quarter_ellipse",
                  "box", "box_with_spherical_notch", "box_with_cylindrical_recess",
                  "hexahedron"):
        text = {"notched_rectangle": "size = [2.0, 1.0]\nnotch_radii = [0.5, 0.5]\n",
                "quarter_annulus": "inner_radii = [1, 1]\nouter_radii = [2, 2]\n",
                "quarter_ellipse": "radii = [1, 1]\n",
                "box_with_spherical_notch": "size = [1, 1, 1]\nnotch_radius = 0.5\n",
                "box_with_cylindrical_recess": "size = [2, 1, 1]\nrecess_radius = 0.5\n",
                "quadrilateral": "vertices = [[0, 0], [1, 0], [1, 1], [0, 1]]\n",
                "hexahedron": "vertices = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], "
                              "[0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]]\n",
                "box": ""}[shape]
        model = parse_model(model_text(f'[[subarea]]\nshape = "{shape}"\n{text}'))
        lay = subarea_layout(model.subareas[0])
        used = {c for side in lay.sides for c in side.counts}
        assert used == set(range(len(lay.names))), shape
        filled, chosen = match_divisions(model)
        assert len(chosen) == len(lay.names)
        build_model(filled)


def test_models_that_give_their_divisions_are_left_alone():
    for path in sorted(EXAMPLES.glob("*.toml")):
        model = load_model(path)
        if model.element_size is None and "element_size" not in path.read_text():
            assert match_divisions(model) == (model, ()), path.name


def test_the_schema_knows_element_size():
    schema = json_schema()
    assert "element_size" in schema["properties"]["model"]["properties"]
    quadrilateral = next(s for s in schema["properties"]["subarea"]["items"]["oneOf"]
                         if s["title"] == "quadrilateral")
    assert "element_size" in quadrilateral["properties"]
    assert "divisions" not in quadrilateral["required"]
    assert schema_errors(tomllib.loads(model_text(quad("a", 0, 0, 1, 1))), schema) == []


@settings(max_examples=20, deadline=None)
@given(st.lists(st.integers(1, 4), min_size=2, max_size=4), st.floats(0.1, 0.4),
       st.floats(0.2, 1.0))
def test_a_row_of_rectangles_under_one_long_one_conforms(units, size, unit):
    xs = [0.0]
    for w in units:
        xs.append(xs[-1] + w * unit)
    pieces = [quad(f"q{i}", xs[i], 0.0, xs[i + 1], 1.0) for i in range(len(units))]
    pieces.append(quad("top", 0.0, 1.0, xs[-1], 2.0))
    result = built(model_text(*pieces, size=size))
    chosen = counts(result)
    assert chosen[("top", "nx")] == sum(chosen[(f"q{i}", "nx")] for i in range(len(units)))
    for i, w in enumerate(units):  # equal spacing along the shared side
        assert chosen[(f"q{i}", "nx")] * units[0] == chosen[("q0", "nx")] * w


# -- property: random lattices of rectangles ------------------------------------------------------
@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(0.3, 2.0), min_size=1, max_size=4),
       st.lists(st.floats(0.3, 2.0), min_size=1, max_size=3),
       st.floats(0.1, 0.5))
def test_lattices_of_rectangles_conform_with_counts_near_the_target(widths, heights, size):
    xs = [0.0]
    for w in widths:
        xs.append(xs[-1] + w)
    ys = [0.0]
    for h in heights:
        ys.append(ys[-1] + h)
    pieces = [quad(f"q{i}_{j}", xs[i], ys[j], xs[i + 1], ys[j + 1])
              for j in range(len(heights)) for i in range(len(widths))]
    result = built(model_text(*pieces, size=size))
    chosen = counts(result)
    for j in range(len(heights)):
        for i in range(len(widths)):
            nx, ny = chosen[(f"q{i}_{j}", "nx")], chosen[(f"q{i}_{j}", "ny")]
            # a column shares nx, a row ny: each exactly the rounded target
            assert nx == chosen[(f"q{i}_0", "nx")] and ny == chosen[(f"q0_{j}", "ny")]
            for count, length in ((nx, widths[i]), (ny, heights[j])):
                target = length / size
                assert count >= 1 and abs(count - target) <= 0.5 + 1e-9


def test_the_benchmark_script_runs_on_a_small_lattice():
    done = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "divisions.py"), "--sizes",
                           "3", "--json"], capture_output=True, text=True, timeout=300,
                          env={**os.environ, "PYTHONPATH": str(ROOT / "src")})
    assert done.returncode == 0, done.stderr
    row = json.loads(done.stdout)["rows"][0]
    assert row["subareas"] == 9 and row["conforming"] and row["ratio"] > 0


@settings(max_examples=8, deadline=None)
@given(st.lists(st.floats(0.3, 1.5), min_size=5, max_size=5), st.floats(0.15, 0.4))
def test_lattices_of_boxes_conform(lengths, size):
    # a 2 x 2 lattice of boxes in the xz plane: widths a, b along x, heights c, d along z,
    # all of depth e along y
    a, b, c, d, e = lengths
    boxes = [f'[[subarea]]\nshape = "box"\nname = "b{i}{k}"\n'
             f"origin = [{x0}, 0.0, {z0}]\nsize = [{w}, {e}, {h}]\n"
             for k, (z0, h) in enumerate(((0.0, c), (c, d)))
             for i, (x0, w) in enumerate(((0.0, a), (a, b)))]
    chosen = counts(built(model_text(*boxes, size=size)))
    assert chosen[("b00", "nx")] == chosen[("b01", "nx")]  # a column shares nx
    assert chosen[("b00", "nz")] == chosen[("b10", "nz")]  # a layer shares nz
    assert len({chosen[(f"b{i}{k}", "ny")] for i in range(2) for k in range(2)}) == 1
    for (name, division), count in chosen.items():
        length = {"nx": (a, b), "ny": (e, e), "nz": (c, d)}[division]
        target = length[int(name[1 if division == "nx" else 2])] / size
        assert abs(count - target) <= 0.5 + 1e-9


@pytest.mark.parametrize("angle, least", [(360.0, 3), (270.0, 2), (180.0, 2), (90.0, 1)])
def test_a_revolve_under_an_element_size_takes_layers_below_half_a_turn(angle, least):
    text = ('[model]\nelement_size = 5.0\n\n[[subarea]]\nshape = "revolve"\n'
            f"angle = {angle}\n\n[subarea.section]\nshape = \"quadrilateral\"\n"
            "vertices = [[1, 0], [2, 0], [2, 1], [1, 1]]\n")
    result = build_model(parse_model(text))  # a full turn picked 1 layer, then refused it
    layers = {row.division: row.count for row in result.divisions}["nz"]
    assert layers >= least and angle / layers < 180.0
    assert result.conformity.ok
