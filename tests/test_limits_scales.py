"""Element sizes below the coincidence tolerance are refused from the model before
stitching (stitchmesh.model.scales), and no --json output holds NaN or Infinity."""

import json
import math

import pytest
from cli_promise import assert_clean_error, hidden_files, run_cli, run_main
from hypothesis import given, settings
from hypothesis import strategies as st

from stitchmesh.errors import ModelError
from stitchmesh.limits import MIN_EDGE_LENGTH
from stitchmesh.model import build_model, parse_model
from stitchmesh.tolerances import MIN_EDGE_RELATIVE


def box(size, origin=(0.0, 0.0, 0.0), transforms=""):
    return (f'[[subarea]]\nshape = "box"\nsize = {list(size)}\norigin = {list(origin)}\n'
            f"divisions = [2, 2, 2]\n{transforms}")


def quadrilateral(h, w=1.0, x=0.0):
    return ('[[subarea]]\nshape = "quadrilateral"\n'
            f"vertices = [[{x}, 0.0], [{x + w}, 0.0], [{x + w}, {h}], [{x}, {h}]]\n"
            "divisions = [2, 2]\n")


def built_or_refused(text):
    try:
        return build_model(parse_model(text, "m.toml"))
    except ModelError as error:
        assert str(error).startswith("m.toml") and "\n" not in str(error)
        return error


@settings(max_examples=40, deadline=None, derandomize=True)
@given(shape=st.sampled_from(["box", "flat box", "quadrilateral", "scaled", "far"]),
       exponent=st.integers(-320, 20))
def test_sizes_are_built_with_a_positive_eps_and_finite_ratios_or_refused(shape, exponent):
    small = 10.0 ** exponent
    text = {"box": lambda: box([small] * 3),
            "flat box": lambda: box([small, 1.0, 1.0]),
            "quadrilateral": lambda: quadrilateral(small),
            "scaled": lambda: box([1.0, 1.0, 1.0], transforms=f"transforms = [{{ scale = "
                                                              f"{small!r} }}]\n"),
            "far": lambda: quadrilateral(1.0, x=1.0 / small if small > 1e-150 else 1e150),
            }[shape]()
    if small == 0.0 or not math.isfinite(small):
        return
    result = built_or_refused(text)
    if isinstance(result, ModelError):  # by the scales, or by the shape itself
        assert result.field != "subarea[1]" or "element edge of" in result.detail
        return
    eps = result.conformity.to_dict()["eps"]
    assert eps > 0 and math.isfinite(eps)
    edge = small / 2 if shape != "far" else 0.5
    assert edge >= MIN_EDGE_LENGTH * 0.99
    for value in result.after.values():
        assert math.isfinite(value)


@settings(max_examples=25, deadline=None, derandomize=True)
@given(dim=st.sampled_from([1, 2, 3]), order=st.sampled_from([1, 2]),
       sizes=st.lists(st.integers(-102, -98) | st.integers(-2, 2), min_size=1, max_size=3),
       offsets=st.lists(st.integers(-1, 2) | st.integers(8, 12), min_size=1, max_size=4))
def test_parts_measured_together_are_refused_as_each_alone(dim, order, sizes, offsets):
    """Copies of a part (one cells array) measured a chunk at a time are refused exactly
    when each measured alone is: cells about MIN_EDGE_LENGTH, and cells about
    1 / MIN_EDGE_RELATIVE times their size from the origin."""
    import stitchmesh as sm
    from stitchmesh.errors import InputError
    from stitchmesh.model.scales import refused_parts, scale_problem

    def made(size):
        if dim == 1:
            return sm.line([0.0], [size], 3, order=order)
        if dim == 2:
            return sm.quadrilateral([[0, 0], [size, 0], [size, size], [0, size]], (2, 3),
                                    order=order)
        return sm.box(size=(size, 1.0, size), divisions=(2, 1, 2), order=order)

    parts = []
    for exponent in sizes:
        size = 10.0 ** exponent
        try:  # shapes refuse cells that lose their precision in floating point
            base = made(size)
        except InputError:
            continue
        parts.append(base)
        for offset in offsets:
            try:
                parts.append(base.translated([0.0 if offset < 0 else size * 10.0 ** offset]
                                             * dim))
            except InputError:
                pass
    assert sorted(refused_parts(parts)) == [
        k for k, part in enumerate(parts) if scale_problem(part) is not None]


@pytest.mark.parametrize("text, words", [
    (box([1e-300, 1.0, 1.0]), f"below {MIN_EDGE_LENGTH:g}"),
    (box([1e-20, 1.0, 1.0]), f"below {MIN_EDGE_RELATIVE:g} times"),
    (box([1e-300] * 3), f"below {MIN_EDGE_LENGTH:g}"),
    (quadrilateral(1.0, x=1e14), f"below {MIN_EDGE_RELATIVE:g} times"),
])
def test_the_command_refuses_sizes_below_the_tolerance_in_one_line(tmp_path, text, words):
    (tmp_path / "m.toml").write_text(text)
    if "1e-300, 1.0" in text:  # the issue's example, from outside
        status, out, err = run_cli("build", "m.toml", "-o", "m.vtu", "--json", cwd=tmp_path)
    else:
        status, out, err = run_main("build", tmp_path / "m.toml", "-o", tmp_path / "m.vtu",
                                    "--json")
    line = assert_clean_error(status, err, match=words)
    assert "m.toml:1: subarea[1]: an element edge" in line
    assert out == "" and sorted(p.name for p in tmp_path.iterdir()) == ["m.toml"]
    assert hidden_files(tmp_path) == []


DEGENERATE_INP = """*NODE
1, 0.0, 0.0
2, 1.0, 0.0
3, 1.0, 1.0
4, 1.0, 1.0
5, 2.0, 0.0
*ELEMENT, TYPE=CPS4, ELSET=all
1, 1, 2, 3, 4
2, 2, 5, 3, 3
"""


def strict_json(text):
    def refuse(constant):
        raise AssertionError(f"{constant} in the JSON output")

    return json.loads(text, parse_constant=refuse)


@pytest.mark.parametrize("command", [
    [*words, mesh, *rest]
    for words, rest in [(["info"], ["--json"]), (["renumber"], ["-o", "r.inp", "--json"]),
                        (["stitch", "d.inp"], ["-o", "s.inp", "--json"]),
                        (["partition"], ["--parts", "2", "-o", "p.vtu", "--json"])]
    for mesh in ("d.inp", "thin.vtu", "tiny.vtu", "far.vtu")
] + [
    ["build", "tiny.toml", "-o", "t.vtu", "--json"],
    ["solve", "tiny.toml", "-o", "t.vtu", "--json"],
    ["converge", "tiny.toml", "--levels", "1", "2", "--json"],
])
def test_no_json_output_holds_nan_or_infinity_on_degenerate_input(tmp_path, command):
    import stitchmesh as sm

    (tmp_path / "d.inp").write_text(DEGENERATE_INP)
    # valid cells whose sizes underflow (squares of 5e-301 are 0) or drown in the coordinates
    sm.write(sm.box(size=(1e-300, 1.0, 1.0), divisions=(2, 2, 2)), tmp_path / "thin.vtu")
    sm.write(sm.box(size=(1e-200,) * 3, divisions=(2, 2, 2)), tmp_path / "tiny.vtu")
    sm.write(sm.box(size=(1.0,) * 3, origin=(1e14, 0.0, 0.0), divisions=(2, 2, 2)),
             tmp_path / "far.vtu")
    (tmp_path / "tiny.toml").write_text(
        box([1e-300, 1.0, 1.0]) + '\n[material]\nE = 1.0\nnu = 0.3\n\n[[support]]\n'
                                  'set = "xmin"\n')
    status, out, err = run_main(*(tmp_path / word if "." in word else word
                                  for word in command))
    assert status in (0, 2), err
    if status == 2:
        assert_clean_error(status, err)
        assert out == ""
        return
    strict_json(out)
