"""Argument checks of the public API: wrong types and values are InputErrors naming the argument."""

import numpy as np
import pytest

import stitchmesh as sm
from stitchmesh.checks import finite_number, optional_eps
from stitchmesh.conformity import check_conformity
from stitchmesh.errors import InputError, MeshError, ParameterError, ParameterTypeError
from stitchmesh.mesh import mesh_argument

BOX = sm.box(divisions=(2, 2, 2))
NEXT = sm.box(origin=(1, 0, 0), divisions=(2, 2, 2))


def test_finite_number():
    assert finite_number(np.float32(2), "x") == 2.0
    assert finite_number(np.array(3), "x") == 3.0
    for bad in ("1", None, True, [1.0], np.array([1.0, 2.0])):
        with pytest.raises(ParameterTypeError, match="^x: expected a number"):
            finite_number(bad, "x")
    with pytest.raises(ParameterError, match="positive finite"):
        finite_number(0.0, "x", positive=True)
    with pytest.raises(ParameterError, match="finite"):
        finite_number(float("inf"), "x")
    assert optional_eps(None) is None


@pytest.mark.parametrize("call, error, field, words", [
    (lambda: sm.compose([BOX, None]), ParameterTypeError, "parts[1]", "got NoneType"),
    (lambda: sm.compose("ab"), ParameterTypeError, "parts", "got str"),
    (lambda: sm.compose(5), ParameterTypeError, "parts", "got int"),
    (lambda: sm.renumber(None), ParameterTypeError, "mesh", "got NoneType"),
    (lambda: sm.Mesh(BOX.points, BOX.cells, BOX.cell_type, node_sets=[1, 2]), MeshError,
     "node_sets", "expected a mapping"),
    (lambda: sm.Mesh(BOX.points, BOX.cells, BOX.cell_type, node_sets={"a": [[0, 1], [2, 3]]}),
     MeshError, None, "flat sequence"),
    (lambda: sm.Mesh(BOX.points, BOX.cells, BOX.cell_type, cell_sets={"a": [[0], [1]]}),
     MeshError, None, "flat sequence"),
    (lambda: sm.Mesh(BOX.points, BOX.cells, BOX.cell_type, name=5), ParameterTypeError,
     "name", "expected a string"),
    (lambda: sm.box(name=5), ParameterTypeError, "name", "expected a string"),
    (lambda: BOX.with_name(None), ParameterTypeError, "name", "expected a string"),
    (lambda: sm.box(size=["1", "1", "1"]), ParameterError, "size", "positive numbers"),
    (lambda: sm.box(divisions=["2", 2, 2]), ParameterError, "divisions", "positive integers"),
    (lambda: sm.stitch(BOX, NEXT, eps="1e-3"), ParameterTypeError, "eps", "'1e-3' (str)"),
    (lambda: sm.stitch(BOX, NEXT, eps=np.array([1e-3, 1e-3])), ParameterTypeError, "eps",
     "array of shape (2,)"),
    (lambda: sm.compose([BOX, NEXT], eps="x"), ParameterTypeError, "eps", "'x'"),
    (lambda: check_conformity(BOX, eps=[1e-3]), ParameterTypeError, "eps", "list"),
    (lambda: check_conformity(None), ParameterTypeError, "mesh", "NoneType"),
    (lambda: BOX.rotated("30"), ParameterTypeError, "angle", "'30' (str)"),
    (lambda: BOX.scaled("2"), ParameterTypeError, "factor", "'2'"),
    (lambda: BOX.scaled([1, 2]), ParameterError, "factor", "3 numbers"),
    (lambda: BOX.translated("abc"), ParameterTypeError, "vector", "'abc'"),
    (lambda: sm.polyline([[0, 0], [1, 0, 3], [2, 1]], 2), ParameterError, "points",
     "(p, dim) coordinates"),
    # found by tests/test_fuzz.py: integers beyond the float range, numbers as strings
    (lambda: sm.box_with_cylindrical_recess((1, 1, 1), 0.2, (2, 2, 2, 2),
                                            recess_x=99999999999999999999),
     ParameterError, "recess_x", "[0, size[0]]"),
    (lambda: sm.notched_rectangle((2, 1), (0.5, 0.5), (2, 2, 2), notch_x=10**400),
     ParameterError, "notch_x", "finite number"),
    (lambda: sm.notched_rectangle((2, 1), (0.5, 0.5), (2, 2, 2), notch_x="1"),
     ParameterTypeError, "notch_x", "'1' (str)"),
    (lambda: sm.extrude(sm.quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (1, 1)), 1e308, 2),
     ParameterError, "height", "at most 1e+150"),
    (lambda: sm.box(size=[1e308, 1, 1]), MeshError, "points", "beyond 1e+150"),
])
def test_bad_arguments_are_input_errors_naming_the_argument(call, error, field, words):
    with pytest.raises(error) as caught:
        call()
    assert isinstance(caught.value, InputError)
    assert words in str(caught.value)
    if field is not None:
        assert caught.value.field == field


def test_numpy_scalars_are_numbers():
    assert sm.stitch(BOX, NEXT, eps=np.float64(1e-3)).n == 45
    assert BOX.rotated(np.float32(30)).n == BOX.n
    assert BOX.scaled(np.array([1, 2, 3])).points.max() == 3


def test_mesh_argument():
    assert mesh_argument(BOX, "m") is BOX
    with pytest.raises(ParameterTypeError, match="^m: expected a stitchmesh.Mesh, got str"):
        mesh_argument("box.vtu", "m")
