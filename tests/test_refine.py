"""Global refinement of model files: divisions times K, gradings' K-th roots, nested and
conforming meshes, from [model] refine and from --refine."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

from stitchmesh.cli import main
from stitchmesh.errors import ModelError, ParameterError
from stitchmesh.model import SHAPES, build_model, load_model, parse_model
from stitchmesh.model.refine import refined_params

EXAMPLES = Path(__file__).parent.parent / "examples"


@pytest.mark.parametrize("name", ["paper_example1", "plate_with_holes", "bracket",
                                  "plate_hole_tension"])
def test_refined_examples_are_conforming_nested_and_k_to_the_d_times_larger(name):
    model = load_model(EXAMPLES / f"{name}.toml")
    coarse = build_model(model, renumber=False)
    fine = build_model(model, renumber=False, refine=2)
    assert fine.conformity.ok, fine.conformity.summary()
    assert fine.mesh.m == coarse.mesh.m * 2 ** coarse.mesh.dim
    assert set(fine.mesh.node_sets) == set(coarse.mesh.node_sets)
    distance, _ = cKDTree(fine.mesh.points).query(coarse.mesh.points)
    extent = np.ptp(coarse.mesh.points, axis=0).max()
    assert distance.max() < 1e-9 * extent  # every coarse node is a fine node


def test_refined_params_use_the_shape_specs():
    spec = SHAPES["notched_rectangle"]
    params = {"size": [5.0, 4.0], "notch_radii": [1.0, 1.0], "divisions": [4, 3, 5],
              "grading": 1.44, "order": 2}
    out = refined_params(spec, params, 2)
    assert out["divisions"] == [8, 6, 10]
    assert out["grading"] == pytest.approx(1.2)
    assert out["order"] == 2 and out["size"] == [5.0, 4.0]
    assert params["divisions"] == [4, 3, 5]  # not changed in place
    # a left-out division takes the shape's default: a box has [1, 1, 1]
    assert refined_params(SHAPES["box"], {"size": 1.0}, 3)["divisions"] == [3, 3, 3]
    # the layers of an extrusion are divisions too
    assert refined_params(SHAPES["extrude"], {"height": 1.0, "divisions": 2}, 2)["divisions"] == 4
    assert refined_params(spec, params, 1) == params
    with pytest.raises(ParameterError, match="refine: expected a positive integer, got 0"):
        refined_params(spec, params, 0)


MODEL = """
[model]
refine = {refine}

[[subarea]]
shape = "quadrilateral"
vertices = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]
divisions = [4, 2]
grading = [1.5, 1.0]
"""


def test_model_file_refine_and_its_override(tmp_path):
    model = parse_model(MODEL.format(refine=2), source="m.toml")
    assert model.refine == 2
    assert build_model(model).mesh.m == 32
    assert build_model(model, refine=1).mesh.m == 8
    with pytest.raises(ModelError, match=r"m.toml:3: model.refine: expected a positive "
                                         r"integer, got 0") as caught:
        parse_model(MODEL.format(refine=0), source="m.toml")
    assert caught.value.field == "model.refine"
    with pytest.raises(ModelError, match="model.refine"):
        parse_model(MODEL.format(refine=1.5), source="m.toml")


def test_cli_build_and_solve_refine(tmp_path, capsys):
    out = tmp_path / "plate.vtu"
    model = str(EXAMPLES / "plate_hole_tension.toml")
    assert main(["-q", "build", model, "-o", str(out), "--refine", "2", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["m"] == 4 * 128
    assert main(["-q", "solve", model, "-o", str(out), "--refine", "2", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["m"] == 4 * 128
    assert main(["-q", "build", model, "-o", str(tmp_path / "x.vtu"), "--refine", "0"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "refine: expected a positive integer, got 0" in err
    assert not (tmp_path / "x.vtu").exists()
