"""Model files from others: [parameters] and their expressions, paths that stay inside the
model's folder, hostile files through the library and the command line."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from stitchmesh.cli import main
from stitchmesh.errors import InputError, ModelError
from stitchmesh.model import build_model, json_schema, load_model, parse_model

ROOT = Path(__file__).parents[1]

LITERAL = """\
[model]
name = "L"
eps = 1e-6

[[subarea]]
shape = "quadrilateral"
name = "flange"
vertices = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]
divisions = [4, 2]
add_sets = { corner = { box = [[1.5, 0.5], [2.0, 1.0]] } }

[[subarea]]
shape = "quadrilateral"
name = "web"
vertices = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
divisions = [2, 2]
transforms = [{ rotate = 90.0, center = [0.5, 0.5] }, { translate = [0.0, 1.0] }]

[material]
E = 210000.0
nu = 0.3
"""

PARAMETRIC = """\
[parameters]
width = "2 * h"                  # refers to a later parameter
h = 1.0
n = 2
eps = "1e-6"
E = "2.1e5"

[model]
name = "L"
eps = "eps"

[[subarea]]
shape = "quadrilateral"
name = "flange"
vertices = [[0, 0], ["width", 0.0], ["width", "h"], [0.0, "h"]]
divisions = ["2 * n", "n"]
add_sets = { corner = { box = [["width - h / 2", "h / 2"], ["width", "h"]] } }

[[subarea]]
shape = "quadrilateral"
name = "web"
vertices = [[0.0, 0.0], ["h", 0.0], ["h", "h"], [0.0, "h"]]
divisions = ["width / h", "n"]
transforms = [{ rotate = "degrees(pi / 2)", center = ["h / 2", "h / 2"] },
              { translate = [0.0, "h"] }]

[material]
E = "E"
nu = "3 / 10"
"""


def write(directory: Path, text: str, name: str = "model.toml") -> Path:
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / name
    path.write_text(text, encoding="utf-8")
    return path


def cli(argv, capsys):
    code = main(argv)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


# -- [parameters] ----------------------------------------------------------------------
def test_parameters_give_the_same_model_as_the_numbers():
    literal, parametric = parse_model(LITERAL), parse_model(PARAMETRIC)
    assert parametric.subareas == literal.subareas
    assert parametric.eps == literal.eps
    assert dict(parametric.reserved["material"]) == dict(literal.reserved["material"])
    assert dict(parametric.parameters) == {"width": 2.0, "h": 1.0, "n": 2, "eps": 1e-6,
                                           "E": 2.1e5}
    a, b = build_model(literal), build_model(parametric)
    assert (a.mesh.points == b.mesh.points).all() and (a.mesh.cells == b.mesh.cells).all()
    assert b.mesh.node_sets["corner"].size == 4
    assert b.to_dict()["parameters"] == dict(parametric.parameters)


def test_overrides_move_everything_that_depends_on_them():
    model = parse_model(PARAMETRIC, parameters={"h": 2, "n": "h + 1"})
    assert model.parameters["width"] == 4.0
    flange = model.subareas[0].params
    assert flange["vertices"][2] == [4.0, 2.0]
    assert flange["divisions"] == [6, 3]
    assert all(isinstance(d, int) for d in flange["divisions"])
    assert build_model(model).mesh.m == 6 * 3 + 3 * 2


def test_schema_describes_parameters_and_expressions():
    jsonschema = pytest.importorskip("jsonschema")
    import tomllib

    validator = jsonschema.Draft202012Validator(json_schema())
    assert not list(validator.iter_errors(tomllib.loads(PARAMETRIC)))
    bad = tomllib.loads(PARAMETRIC)
    bad["parameters"]["1x"] = 2.0
    assert list(validator.iter_errors(bad))
    bad = tomllib.loads(PARAMETRIC)
    bad["parameters"]["h"] = [1.0]
    assert list(validator.iter_errors(bad))


PARAMETER_ERRORS = {
    "cycle": (PARAMETRIC.replace('h = 1.0', 'h = "width / 2"'), 2, "parameters.width",
              "parameters refer to each other in a cycle: width -> h -> width at column 5 "
              "of '2 * h'"),
    "unknown_name": (PARAMETRIC.replace('"2 * n", "n"', '"2 * nn", "n"'), 16,
                     "subarea[1].divisions",
                     "unknown name 'nn' (did you mean 'n'?) (parameters: width, h, n, eps, "
                     "E) at column 5 of '2 * nn'"),
    "unknown_in_parameter": (PARAMETRIC.replace('"2 * h"', '"2 * hh"'), 2, "parameters.width",
                             "unknown name 'hh' (did you mean 'h'?) (parameters: width, h, "
                             "n, eps, E) at column 5 of '2 * hh'"),
    "not_an_integer": (PARAMETRIC.replace('"2 * n", "n"', '"n / 3", "n"'), 16,
                       "subarea[1].divisions", "expected an integer, got 'n / 3' = 0.666667"),
    "bad_syntax": (PARAMETRIC.replace('E = "2.1e5"', 'E = "2.1e5 *"'), 6, "parameters.E",
                   "expected a number, a name or '(', found the end at column 8 of '2.1e5 *'"),
    "in_transform": (PARAMETRIC.replace('"degrees(pi / 2)"', '"degrees(pi / 0)"'), 24,
                     "subarea[2].transforms[1].rotate",
                     "division by zero at column 12 of 'degrees(pi / 0)'"),
    "in_material": (PARAMETRIC.replace('nu = "3 / 10"', 'nu = "sqrt(-1)"'), 29,
                    "material.nu",
                    "sqrt(-1) is outside the domain of sqrt at column 1 of 'sqrt(-1)'"),
    "in_model": (PARAMETRIC.replace('eps = "eps"', 'eps = "eps * 10^400"'), 10, "model.eps",
                 "result of 10 ^ 400 is too large at column 9 of 'eps * 10^400'"),
    "reserved_name": (PARAMETRIC.replace("n = 2", "pi = 2"), 4, "parameters.pi",
                      "'pi' is the name of a constant; choose another name at column 1 of "
                      "'pi'"),
    "not_a_number": (PARAMETRIC.replace("n = 2", "n = true"), 4, "parameters.n",
                     "expected a finite number or an expression (a string), got True at "
                     "column 1 of 'True'"),
    "not_a_table": ("parameters = 3\n" + LITERAL, None, "parameters",
                    "expected a table of name = number or \"expression\", got 3"),  # no line
}


@pytest.mark.parametrize("case", sorted(PARAMETER_ERRORS))
def test_parameter_errors_name_the_parameter_or_field(case):
    text, line, field, detail = PARAMETER_ERRORS[case]
    with pytest.raises(ModelError) as caught:
        parse_model(text, "m.toml")
    error = caught.value
    assert (error.file, error.line, error.field, error.detail) == ("m.toml", line, field,
                                                                   detail)
    assert str(error) == f"m.toml{'' if line is None else f':{line}'}: {field}: {detail}"


def test_expressions_pass_the_same_checks_as_numbers():
    # a value from an expression meets exactly the check the same number meets
    literal = PARAMETRIC.replace('["2 * n", "n"]', "[0, 2]")
    parametric = PARAMETRIC.replace('["2 * n", "n"]', '["n - 2", "n"]')
    messages = []
    for text in (literal, parametric):
        with pytest.raises(ModelError) as caught:
            build_model(parse_model(text, "m.toml"))
        messages.append((caught.value.field, caught.value.detail))
    assert messages[0] == messages[1]
    assert messages[0][0] == "subarea[1].divisions"


def test_bad_overrides():
    with pytest.raises(ModelError) as caught:
        parse_model(PARAMETRIC, "m.toml", parameters={"hh": 2})
    assert caught.value.field == "parameters.hh" and caught.value.line is None
    assert str(caught.value) == ("m.toml: parameter override 'hh': no parameter 'hh' to set "
                                 "in this model (it has: width, h, n, eps, E)")
    with pytest.raises(ModelError, match=r"^m\.toml: parameter override 'h': division by "
                                         r"zero at column 2 of '1/0'$"):
        parse_model(PARAMETRIC, "m.toml", parameters={"h": "1/0"})
    with pytest.raises(ModelError, match=r"^m\.toml: parameter override 'h': parameters refer "
                                         "to each other in a cycle: width -> h -> width"):
        parse_model(PARAMETRIC, "m.toml", parameters={"h": "width"})


# -- paths -------------------------------------------------------------------------------
def test_output_inside_the_folder(tmp_path):
    path = write(tmp_path / "models", LITERAL.replace('name = "L"',
                                                      'name = "L"\noutput = "out/l.vtu"'))
    assert load_model(path).output == tmp_path / "models" / "out" / "l.vtu"


@pytest.mark.parametrize("output, reason", [
    ("../../../../../../tmp/stitchmesh-escaped.vtu", "climbs out of the folder with '..'"),
    ("../escaped.vtu", "climbs out of the folder with '..'"),
    ("/tmp/stitchmesh-escaped.vtu", "is an absolute path"),
    ("link/escaped.vtu", "leads out of the folder through a symbolic link"),
    ("precious.vtu", "leads out of the folder through a symbolic link"),
])
def test_output_that_leaves_the_folder_is_refused(tmp_path, output, reason):
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "precious.vtu").write_text("keep")
    models = tmp_path / "models"
    path = write(models, LITERAL.replace('name = "L"', f'name = "L"\noutput = "{output}"'))
    os.symlink(outside, models / "link")
    os.symlink(outside / "precious.vtu", models / "precious.vtu")
    with pytest.raises(ModelError) as caught:
        load_model(path)
    error = caught.value
    assert (error.line, error.field) == (3, "model.output")
    assert error.detail.startswith(f"{output!r} {reason}: a model file may name only files")
    # the user's own path on the command line is not limited
    assert load_model(path, output=outside / "mine.vtu").output == outside / "mine.vtu"


def hostile(tmp_path, case: str) -> Path:
    old, new = HOSTILE[case]
    assert old in LITERAL
    return write(tmp_path / "models", LITERAL.replace(old, new, 1), "hostile.toml")


def listing(root: Path) -> list[str]:
    return sorted(str(p.relative_to(root)) for p in root.rglob("*"))


HOSTILE = {
    "traversal": ('name = "L"', 'name = "L"\noutput = "../../../../../../tmp/'
                                'stitchmesh-escaped.vtu"'),
    "traversal_near": ('name = "L"', 'name = "L"\noutput = "../escaped.vtu"'),
    "absolute": ('name = "L"', 'name = "L"\noutput = "/tmp/stitchmesh-escaped.vtu"'),
    "symlink": ('name = "L"', 'name = "L"\noutput = "link/escaped.vtu"'),
    "import": ("divisions = [4, 2]", "divisions = [\"__import__('os').system('touch "
                                     "pwned')\", 2]"),
    "attribute": ("divisions = [4, 2]", "divisions = [\"().__class__.__base__\", 2]"),
    "lambda": ("divisions = [4, 2]", "divisions = [\"(lambda: 4)()\", 2]"),
    "string": ("E = 210000.0", "E = \"'210' * 1000\""),
    "huge_exponent": ("divisions = [4, 2]", "divisions = [\"10**10**10\", 2]"),
    "huge_exponent_parameter": ("[model]", "[parameters]\nn = \"9^9^9\"\n\n[model]"),
    "deep_nesting": ("divisions = [4, 2]", "divisions = [\"" + "(" * 100 + "4" + ")" * 100
                                           + "\", 2]"),
    "long": ("divisions = [4, 2]", "divisions = [\"" + "+".join(["1"] * 600) + "\", 2]"),
    "cycle": ("[model]", "[parameters]\na = \"b\"\nb = \"a\"\n\n[model]"),
}


@pytest.mark.parametrize("case", sorted(HOSTILE))
def test_hostile_model_through_the_cli(tmp_path, case, capsys, monkeypatch):
    outside = tmp_path / "outside"
    outside.mkdir()
    path = hostile(tmp_path, case)
    os.symlink(outside, tmp_path / "models" / "link")
    text = path.read_text()
    if "output" not in text:
        text = text.replace('name = "L"', 'name = "L"\noutput = "l.vtu"')
        path.write_text(text)
    monkeypatch.chdir(tmp_path / "models")
    before = listing(tmp_path)
    escaped = Path("/tmp/stitchmesh-escaped.vtu")
    existed = escaped.exists()
    code, out, err = cli(["build", "hostile.toml", "--report", "r.json"], capsys)
    assert code == 2, err
    assert err.startswith("stitchmesh build: error: hostile.toml:") and err.count("\n") == 1
    assert out == ""
    assert listing(tmp_path) == before  # nothing written, nothing run ('pwned')
    assert escaped.exists() == existed


def test_cli_set_and_output(tmp_path, capsys, monkeypatch):
    path = write(tmp_path / "models", PARAMETRIC.replace('name = "L"',
                                                         'name = "L"\noutput = "l.vtu"'))
    monkeypatch.chdir(tmp_path)
    code, out, err = cli(["build", str(path), "--set", "n=3", "--set", "h = 0.5",
                          "--json"], capsys)
    assert code == 0, err
    report = json.loads(out)
    assert report["parameters"] == {"width": 1.0, "h": 0.5, "n": 3, "eps": 1e-6, "E": 2.1e5}
    assert report["m"] == 6 * 3 + 3 * 2
    assert (tmp_path / "models" / "l.vtu").exists()
    for bad, message in [("n", "--set: expected NAME=VALUE (e.g. hole_d=0.5), got 'n'"),
                         ("=3", "--set: expected NAME=VALUE"),
                         ("nn=3", "parameter override 'nn': no parameter 'nn' to set"),
                         ("n=__import__('os')", "parameter override 'n': unexpected "
                                                "character '_' at column 1")]:
        code, out, err = cli(["build", str(path), "--set", bad], capsys)
        assert code == 2 and message in err and err.count("\n") == 1, err


def test_cli_output_outside_is_the_users_choice(tmp_path, capsys):
    path = hostile(tmp_path, "traversal_near")
    target = tmp_path / "escaped.vtu"
    code, _, err = cli(["-q", "build", str(path)], capsys)
    assert code == 2 and "model.output" in err and not target.exists()
    code, _, err = cli(["-q", "build", str(path), "-o", str(target)], capsys)
    assert code == 0, err
    assert target.exists()


def test_injection_is_never_run(tmp_path):
    # a subprocess, so that a successful injection would show as a file in its folder
    path = hostile(tmp_path, "import")
    result = subprocess.run([sys.executable, "-m", "stitchmesh.cli", "build", path.name,
                             "-o", "x.vtu"], cwd=path.parent, capture_output=True, text=True,
                            env={**os.environ, "PYTHONPATH": str(ROOT / "src")}, check=False)
    assert result.returncode == 2
    assert "unexpected character '_'" in result.stderr
    assert sorted(p.name for p in path.parent.iterdir()) == ["hostile.toml"]


# -- size limits apply to values from parameters -----------------------------------------
BIG = """\
[parameters]
n = 4

[[subarea]]
shape = "quadrilateral"
vertices = [[0, 0], [1, 0], [1, 1], [0, 1]]
divisions = ["n", "n"]
"""


def test_size_limits_apply_to_parameter_values(tmp_path, capsys):
    parametric = write(tmp_path, BIG, "big.toml")
    literal = write(tmp_path, BIG.replace('["n", "n"]', "[100000, 100000]"), "literal.toml")
    messages = []
    for argv in (["build", str(parametric), "--set", "n=1e5", "-o", str(tmp_path / "b.vtu")],
                 ["build", str(literal), "-o", str(tmp_path / "b.vtu")]):
        code, out, err = cli(argv, capsys)
        assert code == 2 and out == "" and err.count("\n") == 1, err
        messages.append(err.split(": ", 3)[-1])
    assert messages[0] == messages[1] and "memory" in messages[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["big.toml", "literal.toml"]


def test_solve_takes_parameters(tmp_path, capsys):
    text = (ROOT / "examples" / "plate_hole_tension.toml").read_text(encoding="utf-8")
    text = text.replace("[parameters]", "[parameters]\nstress = 100.0\nE = 210000.0\n", 1)
    text = text.replace("value = [100.0, 0.0]", 'value = ["stress", 0]')
    text = text.replace("E = 210000.0              # MPa (steel)", 'E = "E"')
    path = write(tmp_path, text, "plate.toml")
    peaks = []
    for stress in ("100", "2 * 100"):
        code, out, err = cli(["solve", str(path), "-o", str(tmp_path / "r.vtu"), "--json",
                              "--set", f"stress={stress}"], capsys)
        assert code == 0, err
        peaks.append(json.loads(out))
    for key in ("max_displacement", "max_von_mises"):  # linear in the load
        assert peaks[1][key] == pytest.approx(2 * peaks[0][key], rel=1e-9), key


def test_integer_beyond_64_bits_is_refused_as_toml_would():
    for value in ("1e300", "2^63", "-2^64"):
        with pytest.raises(ModelError, match="expected an integer of at most 64 bits") as caught:
            parse_model(BIG, "m.toml", parameters={"n": value})
        assert (caught.value.line, caught.value.field) == (7, "subarea[1].divisions")


_VALUES = st.one_of(
    st.integers(-3, 40).map(str),
    st.sampled_from(["1e12", "2^40", "1e300", "-1e300", "0.5", "1/3", "n / 0", "n^n^n",
                     "sqrt(-n)", "exp(n * 1000)", "2^-1074", "1e-320", "nan", "inf"]),
    st.text("0123456789n.+-*/^() e", max_size=12),
)


# coordinates are drawn below 1e150: larger ones (from an expression or written out)
# overflow the squared distances of the conformity check, test_huge_coordinates below
_COORDINATES = st.one_of(
    st.integers(-3, 40).map(str),
    st.sampled_from(["1e12", "2^40", "0.5", "1/3", "1 / 0", "sqrt(-1)", "exp(1000)",
                     "2^-1074", "1e-320", "nan", "inf", "1e300", "9^9^9"]),
    st.text("0123456789.+-*/() ", max_size=8),
)


@settings(max_examples=150, deadline=None)
@given(_VALUES, _COORDINATES, _VALUES)
def test_any_expression_in_a_model_is_built_or_refused_as_bad_input(divisions, width, n):
    text = BIG.replace('["n", "n"]', f'["{divisions}", 2]').replace(
        "[1, 0], [1, 1]", f'["{width}", 0], ["{width}", 1]').replace("n = 4", f'n = "{n}"')
    limit = os.environ.get("STITCHMESH_MEMORY_LIMIT")
    os.environ["STITCHMESH_MEMORY_LIMIT"] = "2e7"  # a few thousand cells, not the machine
    try:
        result = build_model(parse_model(text, "m.toml"))
    except InputError as error:
        assert str(error).startswith("m.toml") and "\n" not in str(error)
        return
    finally:
        if limit is None:
            del os.environ["STITCHMESH_MEMORY_LIMIT"]
        else:
            os.environ["STITCHMESH_MEMORY_LIMIT"] = limit
    assert result.mesh.m > 0


def test_huge_coordinates_are_bad_input():
    # Coordinates near 1e154 overflowed the squared distances of check_conformity (a scipy
    # ValueError, exit 1); Mesh now refuses coordinates beyond limits.MAX_COORDINATE.
    text = BIG.replace("[1, 0], [1, 1]", "[1e154, 0], [1e154, 1]")
    with pytest.raises(InputError):
        build_model(parse_model(text, "m.toml"))
