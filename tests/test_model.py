"""Model files: the examples build with their counts, the schema, and every class of bad file."""

import functools
import importlib.util
import inspect
import re
import tomllib
from pathlib import Path

import numpy as np
import pytest

from stitchmesh.cli import main
from stitchmesh.composition import compose
from stitchmesh.metrics import bandwidth, half_bandwidth, profile
from stitchmesh.model import (
    ELEMENT_ORDER_PARAMS,
    RESERVED_TABLES,
    SHAPES,
    ModelError,
    build_model,
    json_schema,
    load_model,
    mesh_subarea,
    parse_model,
)

ROOT = Path(__file__).parents[1]
EXAMPLES = ROOT / "examples"
DOCS = ROOT / "docs" / "model.md"

# (elements, nodes, stitched, new nodes) of every row of each example's report
EXPECTED_ROWS = {
    "paper_example1": [(40, 55, 0, 55), (40, 55, 5, 50), (40, 55, 5, 50), (40, 55, 10, 45),
                       (48, 61, 9, 52), (32, 45, 5, 40), (72, 91, 18, 73)],
    # the paper's Table 1, all six rows
    "paper_example2": [(144, 244, 0, 244), (80, 150, 25, 125), (144, 244, 36, 208),
                       (80, 150, 50, 100), (192, 340, 25, 315), (240, 408, 93, 315)],
    # three rectangle_with_hole blocks (a pattern, four parts each), then the two strips
    "plate_with_holes": [(48, 65, 0, 65), (48, 65, 5, 60), (48, 65, 5, 60), (48, 65, 10, 55)]
    + [(48, 65, 7, 58), (48, 65, 5, 60), (48, 65, 5, 60), (48, 65, 16, 49)] * 2
    + [(24, 39, 13, 26)] * 2,
    # the corner, the two arms (a polar pattern), the two ends (four parts each)
    "bracket": [(216, 399, 0, 399), (84, 168, 21, 147), (84, 168, 21, 147)]
    + [(36, 84, 12, 72), (36, 84, 21, 63), (36, 84, 12, 72), (36, 84, 24, 60)] * 2,
    "plate_hole_tension": [(128, 153, 0, 153)],
    "thick_cylinder": [(192, 1221, 0, 1221)],
    # divisions chosen from element sizes (stitchmesh.model.divisions)
    "plate_sized": [(24, 39, 0, 39), (36, 52, 7, 45), (30, 44, 4, 40), (30, 44, 4, 40),
                    (36, 52, 14, 38), (56, 72, 9, 63)],
    "curved_beam": [(32, 81, 0, 81), (24, 63, 9, 54), (32, 81, 9, 72), (8, 27, 9, 18)],
    # [body] tables: the blocks and rings the builder cut the body into
    "bolted_plate": [(49, 100, 0, 100), (20, 42, 21, 21), (19, 40, 20, 20), (200, 240,
        13, 227), (44, 69, 3, 66), (96, 117, 21, 96), (72, 96, 19, 77), (99, 120, 21,
        99), (44, 69, 3, 66), (72, 96, 19, 77), (42, 60, 5, 55), (65, 84, 19, 65), (312,
        364, 27, 337), (48, 63, 17, 46), (12, 21, 3, 18), (72, 96, 19, 77), (42, 60, 18,
        42), (66, 88, 17, 71), (48, 63, 18, 45), (13, 28, 18, 10), (12, 21, 6, 15), (72,
        96, 24, 72), (54, 70, 25, 45), (30, 48, 20, 28)],
    "cavity_block": [(180, 416, 0, 416), (63, 160, 20, 140), (126, 224, 28, 196), (14,
        48, 6, 42), (70, 144, 18, 126), (864, 1090, 85, 1005), (390, 528, 95, 433),
        (856, 1080, 139, 941), (768, 970, 119, 851), (600, 760, 116, 644), (36, 98, 55,
        43), (40, 90, 65, 25), (30, 84, 55, 29), (50, 108, 68, 40)],
}
EXPECTED_SIZE = {  # n, m, cell type
    "paper_example1": (365, 312, "quad"),
    "paper_example2": (1307, 880, "hexahedron"),
    "plate_with_holes": (746, 624, "quad"),
    "bracket": (1227, 672, "hexahedron"),
    "plate_hole_tension": (153, 128, "quad"),
    "thick_cylinder": (1221, 192, "hexahedron20"),
    "plate_sized": (265, 212, "quad"),
    "curved_beam": (225, 96, "hexahedron"),
    "bolted_plate": (1775, 1603, "quad"),
    "cavity_block": (4931, 4087, "hexahedron"),
}
EXPECTED_SETS = {
    "paper_example1": {"cavity": 40, "hole": 9, "support": 13},
    "paper_example2": {"cavity": 113, "hole": 170},
    "plate_with_holes": {"clamped": 13, "load": 13, "hole_1": 48, "hole_2": 48, "hole_3": 48},
    "bracket": {"fillet": 57, "bolt_hole_1": 72, "bolt_hole_2": 72, "zmin": 409, "zmax": 409},
    "plate_hole_tension": {"notch": 17, "left": 9, "top": 9, "right": 9},
    "thick_cylinder": {"bore": 101, "outside": 101, "bottom": 329, "top": 329, "start": 69,
                       "end": 69},
    "plate_sized": {"clamped": 13, "load": 9, "hole": 44},
    "curved_beam": {"clamped": 9, "inner": 21, "outer": 21, "nose": 9},
    "bolted_plate": {"left": 25, "right": 25, "hole_1": 24, "hole_5": 52},
    "cavity_block": {"xmin": 117, "zmax": 208, "cavity_1": 218, "cavity_3": 216},
}


@pytest.fixture(scope="module")
def built():
    return {name: build_model(load_model(EXAMPLES / f"{name}.toml")) for name in EXPECTED_ROWS}


# -- a small JSON Schema checker (the subset json_schema() uses) ---------------------------
def schema_errors(value, schema, root=None, path="$"):
    """Messages of the ways `value` breaks `schema` (empty when it is valid)."""
    root = schema if root is None else root
    if "$ref" in schema:
        target = root
        for part in schema["$ref"].removeprefix("#/").split("/"):
            target = target[part]
        return schema_errors(value, target, root, path)
    errors = []
    kind = schema.get("type")
    checks = {"object": lambda v: isinstance(v, dict), "array": lambda v: isinstance(v, list),
              "string": lambda v: isinstance(v, str), "boolean": lambda v: isinstance(v, bool),
              "integer": lambda v: isinstance(v, int) and not isinstance(v, bool),
              "number": lambda v: isinstance(v, int | float) and not isinstance(v, bool)}
    kinds = [kind] if isinstance(kind, str) else kind  # JSON Schema allows a list of types
    if kinds is not None and not any(checks[k](value) for k in kinds):
        return [f"{path}: expected {kind}, got {value!r}"]
    if "const" in schema and value != schema["const"]:
        errors.append(f"{path}: expected {schema['const']!r}")
    if "enum" in schema and value not in schema["enum"]:
        errors.append(f"{path}: {value!r} not in {schema['enum']}")
    if "minimum" in schema and value < schema["minimum"]:
        errors.append(f"{path}: {value} < {schema['minimum']}")
    if "exclusiveMinimum" in schema and value <= schema["exclusiveMinimum"]:
        errors.append(f"{path}: {value} <= {schema['exclusiveMinimum']}")
    if "minLength" in schema and len(value) < schema["minLength"]:
        errors.append(f"{path}: too short")
    if kind == "array":
        if len(value) < schema.get("minItems", 0) or len(value) > schema.get("maxItems", 1e9):
            errors.append(f"{path}: {len(value)} items")
        for k, item in enumerate(value):
            errors += schema_errors(item, schema.get("items", {}), root, f"{path}[{k}]")
    if kind == "object":
        properties = schema.get("properties", {})
        for key in schema.get("required", []):
            if key not in value:
                errors.append(f"{path}: missing {key}")
        for key, item in value.items():
            if key in properties:
                errors += schema_errors(item, properties[key], root, f"{path}.{key}")
            elif schema.get("additionalProperties") is False:
                errors.append(f"{path}: unknown key {key}")
            elif isinstance(schema.get("additionalProperties"), dict):
                errors += schema_errors(item, schema["additionalProperties"], root,
                                        f"{path}.{key}")
    for combinator in ("anyOf", "oneOf"):
        if combinator in schema:
            passing = sum(not schema_errors(value, s, root, path) for s in schema[combinator])
            if passing == 0 or (combinator == "oneOf" and passing > 1):
                errors.append(f"{path}: {passing} of the {combinator} alternatives match")
    return errors


@functools.cache
def _validator():
    """jsonschema's validator of json_schema(), or None when jsonschema is not installed."""
    try:
        import jsonschema
    except ImportError:
        return None
    schema = json_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


def assert_valid(data):
    assert schema_errors(data, json_schema()) == []
    validator = _validator()
    if validator is not None:
        assert [error.message for error in validator.iter_errors(data)] == []


def doc_models() -> list[str]:
    return re.findall(r"```toml\n(.*?)```", DOCS.read_text(encoding="utf-8"), re.S)


# -- the examples -----------------------------------------------------------------------
LATTICE_EXAMPLES = {"tube_sheet", "tube_sheet_staggered", "tube_sheet_3d"}
"""Tested in tests/test_patterns.py (counts at several N, the same mesh as rows of linear
patterns)."""


def test_every_example_model_is_tested():
    assert {p.stem for p in EXAMPLES.glob("*.toml")} == set(EXPECTED_ROWS) | LATTICE_EXAMPLES


@pytest.mark.parametrize("name", sorted(EXPECTED_ROWS))
def test_example_builds_with_its_counts(built, name):
    result = built[name]
    rows = [(s.elements, s.nodes, s.stitched, s.new_nodes) for s in result.report.steps]
    assert rows == EXPECTED_ROWS[name]
    n, m, cell_type = EXPECTED_SIZE[name]
    assert (result.mesh.n, result.mesh.m, result.mesh.cell_type) == (n, m, cell_type)
    assert (result.composed.n, result.composed.m) == (n, m)
    assert result.report.n == n and result.report.m == m
    assert result.conformity.ok and result.warnings == ()
    sizes = {k: v.size for k, v in result.mesh.node_sets.items()}
    assert {k: sizes[k] for k in EXPECTED_SETS[name]} == EXPECTED_SETS[name]
    # a cell set per subarea, and per part or copy of a composite shape or a pattern
    assert set(result.mesh.cell_sets) == ({s.name for s in result.model.subareas}
                                          | {step.subarea for step in result.report.steps}
                                          | {name for name in result.mesh.cell_sets
                                             if re.fullmatch(r".+_\d+", name)})
    # renumbering narrows the band, and the report's numbers are those of the meshes
    report = result.to_dict()
    assert report["bandwidth_after"] < report["bandwidth_before"]
    assert report["bandwidth_before"] == bandwidth(result.composed)
    assert report["bandwidth_after"] == bandwidth(result.mesh)
    assert report["half_bandwidth_after"] == half_bandwidth(result.mesh,
                                                            report["dofs_per_node"])
    assert report["profile_after"] == profile(result.mesh)


@pytest.mark.parametrize("name", sorted(EXPECTED_ROWS))
@pytest.mark.parametrize("suffix", [".vtu", ".msh", ".inp"])
def test_example_writes_every_documented_format(built, name, suffix, tmp_path):
    # curved_beam and plate_sized named a subarea (a cell set) as a node set: no .msh
    from stitchmesh.io import read, write

    mesh = built[name].mesh
    write(mesh, tmp_path / f"{name}{suffix}")
    back = read(tmp_path / f"{name}{suffix}")
    assert (back.n, back.m) == (mesh.n, mesh.m)


@pytest.mark.parametrize("name", sorted(EXPECTED_ROWS))
def test_example_validates_against_the_schema(name):
    with open(EXAMPLES / f"{name}.toml", "rb") as stream:
        assert_valid(tomllib.load(stream))


def test_example2_is_the_geometry_of_table1_py(built):
    spec = importlib.util.spec_from_file_location("table1", EXAMPLES / "table1.py")
    table1 = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(table1)
    mesh, _ = compose(table1.subareas("edge"))
    composed = built["paper_example2"].composed
    np.testing.assert_array_equal(composed.cells, mesh.cells)
    np.testing.assert_allclose(composed.points, mesh.points, rtol=0, atol=1e-12)


def test_build_report_equals_compose_of_the_same_parts(built):
    model = built["paper_example1"].model
    parts = [mesh_subarea(model, s) for s in model.subareas]
    mesh, report = compose(parts)
    assert built["paper_example1"].report.to_dict() == report.to_dict()
    np.testing.assert_array_equal(built["paper_example1"].composed.cells, mesh.cells)


def test_no_renumber_keeps_the_stitching_numbering():
    model = load_model(EXAMPLES / "paper_example1.toml")
    result = build_model(model, renumber=False)
    assert result.renumbered is None and result.mesh is result.composed
    report = result.to_dict()
    assert report["bandwidth_after"] == report["bandwidth_before"]
    assert report["renumbered"] is False and report["method"] is None


def test_output_is_relative_to_the_model_file():
    model = load_model(EXAMPLES / "paper_example1.toml")
    assert model.output == EXAMPLES / "paper_example1.vtu"
    assert model.name == "paper_example1"


def test_progress_is_called_for_each_stage():
    calls = []

    class Bar:
        def __init__(self, desc, total):
            self.desc, self.total, self.count = desc, total, 0

        def __enter__(self):
            calls.append(self)
            return self

        def __exit__(self, *exc):
            return False

        def update(self, n=1):
            self.count += n

    model = load_model(EXAMPLES / "paper_example1.toml")
    build_model(model, progress=Bar)
    assert [(b.desc, b.total, b.count) for b in calls] == [
        ("meshing", 7, 7), ("stitching", 7, 7), ("renumbering", None, 0)]


# -- the reference page -------------------------------------------------------------------
def test_every_doc_example_builds_and_validates():
    models = doc_models()
    assert len(models) >= 12
    for text in models:
        assert_valid(tomllib.loads(text))
        result = build_model(parse_model(text, "docs/model.md"))
        assert result.conformity.ok and not result.warnings


def test_doc_describes_every_shape_and_parameter():
    text = DOCS.read_text(encoding="utf-8")
    sections = re.split(r"\n### ", text)
    common = next(s for s in sections if s.startswith("Cells with mid nodes"))
    for parameter in ELEMENT_ORDER_PARAMS:
        assert f"`{parameter}`" in common
    for name, spec in SHAPES.items():
        section = next((s for s in sections if f"`{name}`" in s.splitlines()[0]), None)
        assert section is not None, f"docs/model.md has no section for {name}"
        for parameter in spec.params:
            if parameter not in ELEMENT_ORDER_PARAMS:
                assert f"`{parameter}`" in section, f"{name}.{parameter} is not documented"
    for key in ("eps", "dofs_per_node", "renumber", "method", "output", *RESERVED_TABLES,
                "rename_sets", "add_sets", "drop_sets", "translate", "rotate", "mirror",
                "scale"):
        assert f"`{key}`" in text


def test_shape_parameters_match_the_functions():
    for name, spec in SHAPES.items():
        signature = inspect.signature(spec.function).parameters
        given = {k: p for k, p in signature.items() if k != "name"}
        assert set(spec.params) == set(given), name
        for key, parameter in given.items():
            required = parameter.default is inspect.Parameter.empty
            assert spec.params[key].required == required, f"{name}.{key}"


def test_schema_rejects_what_the_reader_rejects():
    good = tomllib.loads(doc_models()[0])
    assert schema_errors(good, json_schema()) == []
    for bad in (
        {**good, "foo": {}},
        {**good, "subarea": [{**good["subarea"][0], "divisons": [4, 2]}]},
        {**good, "subarea": [{**good["subarea"][0], "divisions": "4x2"}]},
        {**good, "subarea": [{**good["subarea"][0], "shape": "circle"}]},
        {**good, "subarea": [{k: v for k, v in good["subarea"][0].items() if k != "vertices"}]},
        {**good, "model": {"eps": -1.0}},
    ):
        assert schema_errors(bad, json_schema()) != []
        if _validator() is not None:
            assert not _validator().is_valid(bad)


# -- bad model files: one class each, message and exit status -------------------------------
BASE = """\
[model]
name = "L"

[[subarea]]
shape = "quadrilateral"
name = "flange"
vertices = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]
divisions = [4, 2]

[[subarea]]
shape = "quadrilateral"
name = "web"
vertices = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
divisions = [2, 2]
transforms = [{ translate = [0.0, 1.0] }]
"""

NOTCHED = """\
[[subarea]]
shape = "notched_rectangle"
name = "web"
size = [2.0, 1.0]
notch_radii = [0.5, 0.4]
notch_x = 1.0
divisions = [4, 0, 2]
"""

BAD_MODELS = {
    # class: (text, line, exact start of the message after "FILE:LINE: ")
    "missing_field": (BASE.replace('vertices = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], '
                                   '[0.0, 1.0]]\n', ""), 10,
                      "subarea[2]: missing key 'vertices', required by shape 'quadrilateral'"),
    "missing_subarea": ('[model]\nname = "empty"\n', None,
                        "no [[subarea]] table: a model needs at least one subarea"),
    "wrong_type": (BASE.replace("divisions = [2, 2]", 'divisions = { n = 2 }'), 14,
                   "subarea[2].divisions: expected an array of integers, got {'n': 2} (a "
                   "table)"),
    "wrong_type_model_option": (BASE.replace('name = "L"', 'name = "L"\neps = true'), 3,
                                "model.eps: expected a number, got True (a boolean)"),
    "bad_value": (NOTCHED, 7, "subarea[1].divisions: expected 3 positive integers, "
                              "got [4, 0, 2] (subarea 'web')"),
    "unknown_shape": (BASE.replace('shape = "quadrilateral"\nname = "web"',
                                   'shape = "circle"\nname = "web"'), 11,
                      "subarea[2].shape: unknown shape 'circle'; expected one of quadrilateral"),
    "unknown_key": (BASE.replace("divisions = [4, 2]", "divisons = [4, 2]"), 8,
                    "subarea[1].divisons: unknown key for shape 'quadrilateral' (did you mean "
                    "'divisions'?)"),
    "unknown_table": (BASE + "\n[materials]\nE = 1.0\n", 17,
                      "materials: unknown top-level key (did you mean 'material'?)"),
    "unknown_model_option": (BASE.replace('name = "L"', 'name = "L"\nrenumbering = false'), 3,
                             "model.renumbering: unknown key (did you mean 'renumber'?)"),
    "bad_transform": (BASE.replace("translate = [0.0, 1.0]", "translate = [0.0, 1.0, 2.0]"),
                      15, "subarea[2].transforms[1].translate: expected 2 finite numbers, got "
                          "[0.0, 1.0, 2.0] (subarea 'web')"),
    "two_operations": (BASE.replace("{ translate = [0.0, 1.0] }",
                                    "{ translate = [0.0, 1.0], rotate = 90.0 }"), 15,
                       "subarea[2].transforms[1]: expected exactly one of translate, rotate, "
                       "mirror, scale, got translate, rotate"),
    "missing_set": (BASE.replace('name = "web"', 'name = "web"\nrename_sets = { botom = "b" }'),
                    13, "subarea[2].rename_sets.botom: no node set 'botom' in subarea 'web'"),
    "mixed_dimensions": (BASE + '\n[[subarea]]\nshape = "box"\n', 18,
                         "subarea[3].shape: a 3D shape 'box' cannot be stitched to the 2D "
                         "subareas before it"),
    "non_conforming_interface": (BASE.replace("divisions = [2, 2]", "divisions = [3, 2]"), 10,
                                 "subarea[2] ('web'): does not conform to subarea[1] "
                                 "('flange'): 3 boundary node(s)"),
    "eps_too_large": (BASE.replace('name = "L"', 'name = "L"\neps = 0.6'), 3,
                      "model.eps: 0.6 would merge nodes"),
    "invalid_toml": (BASE.replace("divisions = [4, 2]", "divisions = [4, 2"), 10,
                     "invalid TOML: "),
}


@pytest.mark.parametrize("case", sorted(BAD_MODELS))
def test_bad_model_file(case, tmp_path, capsys):
    text, line, message = BAD_MODELS[case]
    path = tmp_path / "bad.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ModelError) as raised:
        build_model(load_model(path), renumber=False)
    where = f"{path}:{line}: " if line is not None else f"{path}: "
    assert str(raised.value).startswith(where + message), str(raised.value)
    assert raised.value.line == line and raised.value.file == str(path)
    # through the command line: exit status 2, one line on stderr, nothing written
    output = tmp_path / "out.vtu"
    assert main(["build", str(path), "-o", str(output), "--report",
                 str(tmp_path / "r.json")]) == 2
    captured = capsys.readouterr()
    assert captured.err.count("\n") == 1 and message in captured.err
    assert captured.err.startswith("stitchmesh build: error: ")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]


def test_reserved_tables_are_accepted_and_kept():
    text = BASE + '\n[material]\nE = 210e9\nnu = 0.3\n\n[support]\nfixed = ["left"]\n'
    model = parse_model(text)
    assert model.reserved["material"] == {"E": 210e9, "nu": 0.3}
    assert build_model(model, renumber=False).mesh.n == 21


def test_section_of_extrude_must_be_2d():
    text = ('[[subarea]]\nshape = "extrude"\nheight = 1.0\ndivisions = 1\n\n'
            '[subarea.section]\nshape = "box"\n')
    with pytest.raises(ModelError, match=r"^m.toml:7: subarea\[1\]\.section\.shape: the "
                                         "section of an extrude must be a 2D shape"):
        parse_model(text, "m.toml")


def test_error_in_a_section_names_the_section_field():
    text = ('[[subarea]]\nshape = "extrude"\nheight = 1.0\ndivisions = 1\n\n'
            '[subarea.section]\nshape = "quadrilateral"\n'
            "vertices = [[0, 0], [1, 0], [1, 1], [0, 1]]\ndivisions = [0, 1]\n")
    with pytest.raises(ModelError, match=r"^m.toml:9: subarea\[1\]\.section\.divisions: "
                                         r"expected 2 positive integers, got \[0, 1\]"):
        build_model(parse_model(text, "m.toml"))


def test_lines_of_transforms_in_both_spellings():
    inline = BASE.replace("{ translate = [0.0, 1.0] }",
                          "{ mirror = 'x' },\n  { rotate = 'a' }")
    with pytest.raises(ModelError) as raised:
        parse_model(inline, "m.toml")
    assert raised.value.line == 16 and raised.value.field == "subarea[2].transforms[2].rotate"
    tables = BASE.replace("transforms = [{ translate = [0.0, 1.0] }]\n",
                          "\n[[subarea.transforms]]\nmirror = 'x'\n\n"
                          "[[subarea.transforms]]\nrotate = 90.0\naxis = 'y'\n")
    with pytest.raises(ModelError) as raised:
        build_model(parse_model(tables, "m.toml"))
    assert raised.value.line == 19 and raised.value.field == "subarea[2].transforms[2].axis"
    assert "a 2D subarea turns in its plane" in str(raised.value)


def test_inline_subareas_get_no_line():
    text = ('subarea = [{ shape = "quadrilateral", vertices = [[0, 0], [1, 0], [1, 1], [0, 1]], '
            'divisions = [1, -1] }]\n')
    with pytest.raises(ModelError) as raised:
        build_model(parse_model(text, "m.toml"))
    assert raised.value.line is None
    assert str(raised.value).startswith("m.toml: subarea[1].divisions: expected 2 positive")


def test_add_sets_box_and_union():
    text = BASE.replace('name = "web"', 'name = "web"\nadd_sets = { corner = { box = [[0, 2], '
                                        '[0, 2]] }, sides = { union = ["left", "right"] } }')
    mesh = build_model(parse_model(text), renumber=False).mesh
    np.testing.assert_array_equal(mesh.points[mesh.node_sets["corner"]], [[0.0, 2.0]])
    sides = mesh.points[mesh.node_sets["sides"]]  # the web's left and right sides
    assert len(sides) == 6 and set(sides[:, 0]) == {0.0, 1.0} and (sides[:, 1] >= 1).all()
    empty = text.replace("[[0, 2], [0, 2]]", "[[5, 5], [6, 6]]")
    with pytest.raises(ModelError, match="add_sets.corner.box: selects no node"):
        build_model(parse_model(empty), renumber=False)


@pytest.mark.parametrize("translate, warning", [
    ("[5.0, 5.0]", "shares no node with the subareas before it: the mesh is disconnected"),
    ("[2.0, 1.0]", "touches subarea[1] ('flange') only at 1 node(s), sharing no side with it, "
                   "nor do the subareas joined to either by sides: a hinge"),
])
def test_a_subarea_apart_or_touching_at_a_corner_is_a_warning(translate, warning):
    text = BASE.replace("translate = [0.0, 1.0]", f"translate = {translate}")
    result = build_model(parse_model(text), renumber=False)
    assert result.warnings == (f"subarea[2] ('web') {warning}",)


def test_subarea_overlapping_another_is_an_error_naming_it():
    text = BASE.replace("translate = [0.0, 1.0]", "translate = [0.25, 0.5]")
    with pytest.raises(ModelError, match=r"subarea\[2\] \('web'\): parts .* overlap: .* "
                                         r"of 'web' lie inside 'flange'"):
        build_model(parse_model(text), renumber=False)


def test_method_is_checked():
    with pytest.raises(ModelError, match=r"model\.method: unknown renumbering method 'papr' "
                                         r"\(did you mean 'paper'\?\)"):
        parse_model(BASE.replace('name = "L"', 'name = "L"\nmethod = "papr"'))
    model = parse_model(BASE.replace('name = "L"', 'name = "L"\nmethod = "paper"'))
    assert build_model(model).to_dict()["method"] == "paper"


def test_cells_with_mid_nodes():
    if "order" not in SHAPES["quarter_ellipse"].params:
        pytest.skip("the shapes of this version have no order parameter")
    text = ('[[subarea]]\nshape = "quarter_ellipse"\norigin = [0, 0]\nradii = [1, 1]\n'
            'divisions = [2, 2, 2]\norder = 2\n\n[[subarea]]\nshape = "quarter_annulus"\n'
            'origin = [0, 0]\ninner_radii = [1, 1]\nouter_radii = [2, 2]\ndivisions = [4, 2]\n'
            'order = 2\n')
    result = build_model(parse_model(text))
    assert result.mesh.cell_type == "quad9" and result.mesh.m == 20
    assert result.report.steps[1].stitched == 9 and result.conformity.ok
    mixed = text.replace("divisions = [4, 2]\norder = 2", "divisions = [4, 2]")
    with pytest.raises(ModelError, match=r"subarea\[2\] \('quarter_annulus_2'\): cannot "
                                         "stitch"):
        build_model(parse_model(mixed))
