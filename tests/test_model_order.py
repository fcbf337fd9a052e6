"""A whole model linear or quadratic at once ([model] order, build --order), and the stage
record of a build (seconds and peak memory per stage)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from cli_promise import run_main

from stitchmesh.model import ModelError, build_model, load_model, parse_model
from stitchmesh.model.refine import with_element_order

EXAMPLES = Path(__file__).parents[1] / "examples"

CASES = [  # (example, dimension): patterns, composites, matched divisions, extrusion, revolve
    ("plate_with_holes.toml", 2), ("paper_example1.toml", 2), ("bracket.toml", 3),
    ("paper_example2.toml", 3), ("curved_beam.toml", 3),
]
TYPES = {(2, False): "quad9", (2, True): "quad8", (3, False): "hexahedron27",
         (3, True): "hexahedron20"}


@pytest.mark.parametrize("name, dim", CASES)
@pytest.mark.parametrize("serendipity", [False, True])
def test_every_subarea_of_a_model_becomes_quadratic(name, dim, serendipity):
    model = load_model(EXAMPLES / name)
    linear = build_model(with_element_order(model, 1), renumber=False)
    quadratic = build_model(model, renumber=False, order=2, serendipity=serendipity)
    assert quadratic.mesh.cell_type == TYPES[dim, serendipity]
    assert quadratic.mesh.m == linear.mesh.m and quadratic.conformity.ok
    # the corners are the linear mesh's nodes: the same stitching, more nodes per cell
    corners = np.unique(quadratic.mesh.cells[:, :linear.mesh.nodes_per_cell])
    assert len(corners) == linear.mesh.n
    np.testing.assert_allclose(np.sort(quadratic.mesh.points[corners], axis=0),
                               np.sort(linear.mesh.points, axis=0), atol=1e-12)
    assert not quadratic.warnings


def test_model_order_in_the_file_and_its_errors():
    text = ('[model]\norder = 2\nserendipity = true\n\n[[subarea]]\nshape = "quadrilateral"\n'
            "vertices = [[0, 0], [1, 0], [1, 1], [0, 1]]\ndivisions = [2, 2]\norder = 1\n")
    result = build_model(parse_model(text))
    assert result.mesh.cell_type == "quad8" and result.mesh.n == 21
    assert build_model(parse_model(text), order=1).mesh.cell_type == "quad"
    assert build_model(parse_model(text), order=2, serendipity=False).mesh.n == 25
    with pytest.raises(ModelError, match=r"model.order: expected 1 \(linear cells\) or 2"):
        parse_model(text.replace("order = 2", "order = 3"))
    with pytest.raises(ModelError, match="model.serendipity: serendipity = true needs order"):
        parse_model(text.replace("order = 2\n", ""))
    with pytest.raises(ModelError, match="model.order: expected an integer"):
        parse_model(text.replace("order = 2", "order = true"))


def test_build_order_from_the_command_line(tmp_path):
    out = tmp_path / "sheet.vtu"
    status, text, err = run_main("build", EXAMPLES / "tube_sheet_3d.toml", "--set", "N=1",
                                 "-o", out, "--order", "2", "--serendipity", "--json")
    assert status == 0, err
    report = json.loads(text)
    assert report["cell_type"] == "hexahedron20" and out.exists()
    for bad, message in ((["--serendipity"], "--serendipity: needs --order 2"),
                         (["--order", "3"], "argument --order: invalid choice: 3")):
        target = tmp_path / "bad.vtu"
        status, _, err = run_main("build", EXAMPLES / "tube_sheet.toml", "-o", target, *bad)
        assert status == 2 and message in err.strip().splitlines()[-1], err
        assert not target.exists()


STAGES = ["load", "divisions", "shapes", "compose", "check", "renumber", "write"]


def test_build_reports_seconds_and_peak_memory_per_stage(tmp_path):
    status, text, err = run_main("build", EXAMPLES / "plate_sized.toml", "-o",
                                 tmp_path / "a.vtu", "--json", "--report", tmp_path / "r.json")
    assert status == 0, err
    stages = json.loads(text)["stages"]
    assert list(stages) == STAGES
    for record in stages.values():
        assert record["seconds"] >= 0.0 and record["peak_bytes"] > 0
    assert list(json.loads((tmp_path / "r.json").read_text())["stages"]) == STAGES
    status, text, err = run_main("build", EXAMPLES / "plate_sized.toml", "-o",
                                 tmp_path / "b.vtu")
    lines = [line for line in text.splitlines() if line.startswith("time: ")]
    assert status == 0 and len(lines) == 1
    assert all(f" {stage} " in lines[0] for stage in STAGES) and "peak memory" in lines[0]


def test_the_library_returns_the_stages_and_prints_nothing(capsys):
    result = build_model(load_model(EXAMPLES / "paper_example1.toml"))
    assert list(result.stages.rows) == STAGES[1:-1]
    assert list(result.to_dict()["stages"]) == STAGES[1:-1]
    assert capsys.readouterr() == ("", "")
