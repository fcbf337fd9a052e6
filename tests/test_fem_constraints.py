"""The model check before every solver (stitchmesh.fem.constraints): the supports hold
every rigid-body motion of every part, and no two supports disagree."""

from __future__ import annotations

import contextlib
import io
import json
import re
import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from plate_models import plate_toml

from stitchmesh import Mesh, box, compose, quadrilateral
from stitchmesh.cli import main
from stitchmesh.errors import ConflictingSupportsError, HingeWarning, RigidBodyModeError
from stitchmesh.fem import Material, Support, Symmetry, ThermalMaterial, Traction, solve
from stitchmesh.fem.analysis import assemble_system
from stitchmesh.fem.constraints import free_rigid_modes, prescribed_dofs
from stitchmesh.fem.solvers import SOLVERS
from stitchmesh.optional import available


def _two_parts(dim: int) -> Mesh:
    """Two unit cells (or a 2 x 1 block and a cell) that share no node."""
    if dim == 2:
        a = quadrilateral([[0, 0], [2, 0], [2, 1], [0, 1]], (2, 1))
        b = quadrilateral([[3, 0], [4, 0], [4, 1], [3, 1]], (1, 1))
    else:
        a = box((2.0, 1.0, 1.0), (2, 1, 1))
        b = box((1.0, 1.0, 1.0), (1, 1, 1), origin=(3.0, 0.0, 0.0))
    return Mesh(np.vstack([a.points, b.points]), np.vstack([a.cells, b.cells + a.n]),
                a.cell_type)


def _hinged(dim: int, offset) -> Mesh:
    """Two blocks stitched where they touch: at one node or along one edge (a hinge), or
    along a whole side (no hinge)."""
    if dim == 2:
        a = quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (2, 1))
        b = quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (2, 1)).translated(offset)
    else:
        a = box((1.0, 1.0, 1.0), (2, 1, 1))
        b = box((1.0, 1.0, 1.0), (2, 1, 1), origin=offset)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", HingeWarning)
        return compose([a, b], 1e-6)[0]


MESHES = {
    "2D": quadrilateral([[0, 0], [3, 0], [3, 1], [0, 1]], (3, 2)),
    "3D": box((2.0, 1.0, 1.0), (2, 1, 1)),
    "2D two parts": _two_parts(2),
    "3D two parts": _two_parts(3),
    "2D hinge at a node": _hinged(2, (1.0, 1.0)),
    "2D glued along a side": _hinged(2, (1.0, 0.0)),
    "3D hinge along an edge": _hinged(3, (1.0, 1.0, 0.0)),
    "3D joint at a node": _hinged(3, (1.0, 1.0, 1.0)),
    "3D glued along a face": _hinged(3, (1.0, 0.0, 0.0)),
}


def _nullity(matrix, fixed) -> int:
    """Zero eigenvalues of the stiffness of the free DOFs (dense, small meshes)."""
    free = np.setdiff1d(np.arange(matrix.shape[0]), fixed)
    if len(free) == 0:
        return 0
    eigenvalues = np.linalg.eigvalsh(matrix[free][:, free].toarray())
    return int((eigenvalues <= 1e-9 * np.abs(eigenvalues).max()).sum())


@given(name=st.sampled_from(sorted(MESHES)), heat=st.booleans(), data=st.data())
def test_the_free_motions_are_the_nullspace_of_the_supported_stiffness(name, heat, data):
    mesh = MESHES[name]
    material = ThermalMaterial(1.0) if heat else Material(1.0, 0.3)
    d = 1 if heat else mesh.dim
    matrix = assemble_system(mesh, material).matrix
    fixed = np.unique(np.array(data.draw(st.lists(st.integers(0, d * mesh.n - 1),
                                                  max_size=8)), dtype=np.intp))
    free = free_rigid_modes(mesh, fixed, d)
    assert len(free) == _nullity(matrix, fixed), free
    if "two parts" in name:
        assert all(re.match(r"part [12] of 2 \(\d+ nodes near \(", text) for text in free)


@pytest.mark.parametrize(("name", "fixed", "expected"), [
    ("2D", "x of left", ("translation in y",)),
    ("2D", "nothing", ("rotation about (1.5, 0.5)", "translation in x", "translation in y")),
    ("2D", "node 0", ("rotation about (0, 0)",)),
    ("3D", "x of xmin", ("rotation about an axis parallel to x through (1, 0.5, 0.5)",
                         "translation in y", "translation in z")),
])
def test_the_free_motions_are_named(name, fixed, expected):
    mesh = MESHES[name]
    d = mesh.dim
    sets = mesh.node_sets
    dofs = {"x of left": d * sets.get("left", np.zeros(0, dtype=int)),
            "x of xmin": d * sets.get("xmin", np.zeros(0, dtype=int)),
            "nothing": np.zeros(0, dtype=int), "node 0": np.arange(d)}[fixed]
    assert free_rigid_modes(mesh, dofs, d) == expected


@pytest.mark.parametrize(("name", "expected"), [
    ("2D hinge at a node", ("a mechanism (2 blocks joined at nodes or edges only): the 2 cells "
                            "near (1.5, 1.5): rotation about (1, 1)",)),
    ("3D hinge along an edge", ("a mechanism (2 blocks joined at nodes or edges only): the 2 "
                                "cells near (1.5, 1.5, 0.5): rotation about an axis parallel "
                                "to z through (1, 1, 0.5)",)),
    ("2D glued along a side", ()),
    ("3D glued along a face", ()),
])
def test_a_block_held_on_one_side_of_a_hinge_names_the_free_block(name, expected):
    mesh = MESHES[name]
    d = mesh.dim
    held = np.flatnonzero(mesh.points[:, 0] == 0.0)  # the face x = 0 of the first block
    fixed = (d * held[:, None] + np.arange(d)).ravel()
    assert free_rigid_modes(mesh, fixed, d) == expected


@pytest.mark.parametrize("solver", [
    pytest.param(name, marks=pytest.mark.skipif(
        name == "amg" and not available("pyamg"), reason="pyamg is not installed"))
    for name in ("amg", "banded", "sparse", "auto")])
@pytest.mark.parametrize("dim", [2, 3])
def test_cli_refuses_a_hinged_block_for_every_solver(tmp_path, capsys, solver, dim):
    second = ('shape = "quadrilateral"\nvertices = [[1.0, 1.0], [2.0, 1.0], [2.0, 2.0], '
              '[1.0, 2.0]]\ndivisions = [2, 2]' if dim == 2 else
              'shape = "box"\norigin = [1.0, 1.0, 0.0]\ndivisions = [2, 2, 2]')
    first = ('shape = "quadrilateral"\nvertices = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], '
             '[0.0, 1.0]]\ndivisions = [2, 2]\nrename_sets = { left = "held" }' if dim == 2
             else 'shape = "box"\ndivisions = [2, 2, 2]\nrename_sets = { xmin = "held" }')
    model = tmp_path / "hinge.toml"
    model.write_text(f'[[subarea]]\n{first}\n\n[[subarea]]\n{second}\n\n[material]\n'
                     'E = 1000.0\nnu = 0.3\n\n[[support]]\nset = "held"\n')
    out = tmp_path / "result.vtu"
    assert main(["-q", "solve", str(model), "-o", str(out), "--solver", solver]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.count("\n") == 1, captured.err
    assert "1 rigid-body motion is left free: a mechanism (2 blocks joined" in captured.err
    assert "rotation about" in captured.err and "(1, 1" in captured.err
    assert list(tmp_path.iterdir()) == [model]


def test_heat_needs_a_temperature_in_every_part():
    mesh = MESHES["2D two parts"]
    assert free_rigid_modes(mesh, [0], 1) == (
        "part 2 of 2 (4 nodes near (3.5, 0.5)): uniform temperature",)


def test_every_solver_refuses_a_mechanism_before_it_runs():
    mesh = quadrilateral([[0, 0], [10, 0], [10, 1], [0, 1]], (10, 2))
    for solver in SOLVERS:
        with pytest.raises(RigidBodyModeError, match="translation in y") as caught:
            solve(mesh, Material(1.0, 0.3), [Support("left", "x")],
                  [Traction("right", [1.0, 0.0])], solver)
        assert caught.value.modes == ("translation in y",)


@pytest.mark.parametrize("solver", [
    pytest.param(name, marks=pytest.mark.skipif(
        name == "amg" and not available("pyamg"), reason="pyamg is not installed"))
    for name in ("amg", "banded", "sparse", "auto")])
def test_cli_refuses_a_body_held_in_x_only(tmp_path, capsys, solver):
    model = tmp_path / "plate.toml"
    model.write_text(plate_toml(divisions=4).replace(
        '[[support]]\nset = "top"\nsymmetry = true\n', ""))
    out = tmp_path / "result.vtu"
    assert main(["-q", "solve", str(model), "-o", str(out), "--solver", solver]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.count("\n") == 1
    assert captured.err == (f"stitchmesh solve: error: {model}: supports: singular system: 1 "
                            "rigid-body motion is left free: translation in y (add supports "
                            "or symmetry planes that hold it)\n")
    assert list(tmp_path.iterdir()) == [model]


VALUES = st.sampled_from([0.0, 1.0, -2.5, 1e-3])


@given(first=VALUES, second=VALUES, symmetry=st.booleans(),
       components=st.sampled_from([None, "x", ("x", "y"), "y"]))
def test_supports_on_one_set_agree_or_are_refused_naming_both(first, second, symmetry,
                                                               components):
    mesh = quadrilateral([[0, 0], [2, 0], [2, 1], [0, 1]], (2, 1))
    one = Symmetry("left") if symmetry else Support("left", None, first)
    other = Support("left", components, second)
    items = ["support[1]", "support[2]"]
    mine = ({0} if symmetry else {0, 1})
    theirs = {0, 1} if components is None else {"xy".index(c) for c in components}
    own_value = 0.0 if symmetry else first
    clash = bool(mine & theirs) and own_value != second
    if clash:
        with pytest.raises(ConflictingSupportsError) as caught:
            prescribed_dofs(mesh, [one, other], items, 2)
        error = caught.value
        assert error.items == ("support[1]", "support[2]")
        assert error.values == (own_value, second)
        assert "support[1]" in str(error) and "support[2]" in str(error)
        return
    fixed, values = prescribed_dofs(mesh, [one, other], items, 2)
    assert len(fixed) == len(np.unique(fixed)) == len(values)
    expected = set()
    for component in mine | theirs:
        expected |= {2 * node + component for node in mesh.node_sets["left"].tolist()}
    assert set(fixed.tolist()) == expected


def test_cli_refuses_conflicting_supports_naming_both(tmp_path, capsys):
    model = tmp_path / "plate.toml"
    model.write_text(plate_toml(divisions=4) + '\n[[support]]\nset = "left"\n'
                     'components = ["x"]\nvalue = 1.0\n')
    assert main(["-q", "solve", str(model), "-o", str(tmp_path / "r.vtu")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert re.match(rf"stitchmesh solve: error: {re.escape(str(model))}:\d+: support\[3\]\.value: "
                    r"1 conflicts with support\[1\]'s 0 at \d+ DOFs \(the first: x of node", err)
    model.write_text(plate_toml(divisions=4) + '\n[[support]]\nset = "left"\n'
                     'components = ["x"]\nvalue = 0.0\n')  # agrees with the symmetry plane
    assert main(["-q", "solve", str(model), "-o", str(tmp_path / "r.vtu")]) == 0


def _strict(text: str):
    def refuse(constant):
        raise AssertionError(f"{constant} in JSON output")
    return json.loads(text, parse_constant=refuse)


@given(E=st.sampled_from([1e-300, 1e-30, 1.0, 1e30, 1e300]),
       load=st.sampled_from([0.0, 1e-300, 1.0, 1e200, 1e300]))
def test_solve_json_is_json_or_the_input_is_refused(tmp_path_factory, E, load):
    folder = tmp_path_factory.mktemp("json")
    model = folder / "plate.toml"
    model.write_text(plate_toml(divisions=2, E=E, load=load))
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main(["-q", "solve", str(model), "-o", str(folder / "r.vtu"), "--json",
                       "--solver", "sparse"])
    assert status in (0, 2), err.getvalue()
    if status == 0:
        report = _strict(out.getvalue())
        assert report["dofs"] > 0
